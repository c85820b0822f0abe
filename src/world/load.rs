//! Loading a world: one [`LoadOptions`] (seed, work limits, whether to require the
//! paper's conditions) and its three sources, a file on disk ([`LoadOptions::load`]),
//! world text ([`LoadOptions::parse`]) and a parsed [`WorldFile`]
//! ([`LoadOptions::from_file`]). [`load`] is the short form for the common case.
//!
//! Not covered: the checks themselves (`validate`, `conditions`).

use super::validate::Validator;
use super::{World, WorldFile};
use crate::config::WorkLimits;
use crate::error::Result;
use std::path::Path as FsPath;

/// How to load a world. Every source is parsed and validated alike (unknown fields,
/// ranges, the work limits); the options say what else happens.
///
/// ```
/// use platoon::{LoadOptions, WorkLimits};
/// let path = std::path::Path::new("worlds/si-circle.ron");
/// // as `platoon run`: the paper's conditions C1–C5 required, the file's seed
/// let world = LoadOptions::new().load(path)?;
/// // as `platoon check --seed 7`: conditions reported later, not required here
/// let other = LoadOptions::new().seed(7).check(false).limits(WorkLimits::unlimited()).load(path)?;
/// assert_eq!(other.seed, 7);
/// # let _ = world;
/// # Ok::<(), platoon::Error>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LoadOptions {
    /// Overrides the file's seed when set. Default: none (the file's seed).
    pub seed: Option<u64>,
    /// The work and memory one run may take, refused at load. Default:
    /// [`WorkLimits::default`], as for `run`.
    pub limits: WorkLimits,
    /// Require the paper's conditions C1–C5 ([`super::assess`]), the first failure
    /// being the error. Default: true. `platoon check` and tools that report the
    /// conditions themselves turn it off.
    pub check: bool,
}

impl Default for LoadOptions {
    fn default() -> Self {
        LoadOptions {
            seed: None,
            limits: WorkLimits::default(),
            check: true,
        }
    }
}

impl LoadOptions {
    /// The defaults: the file's seed, the default work limits, conditions required.
    pub fn new() -> Self {
        Self::default()
    }

    /// Override the file's seed (`None` keeps it).
    pub fn seed(mut self, seed: impl Into<Option<u64>>) -> Self {
        self.seed = seed.into();
        self
    }

    /// Judge the world against these work limits.
    pub fn limits(mut self, limits: WorkLimits) -> Self {
        self.limits = limits;
        self
    }

    /// Whether to require the paper's conditions C1–C5.
    pub fn check(mut self, check: bool) -> Self {
        self.check = check;
        self
    }

    /// Read, parse and validate the world file at `path`.
    pub fn load(&self, path: &FsPath) -> Result<World> {
        let text = crate::config::read_text(path)?;
        self.parse(&text, path)
    }

    /// Parse and validate world text; `path` resolves relative files and names errors.
    pub fn parse(&self, text: &str, path: &FsPath) -> Result<World> {
        let file: WorldFile = crate::config::parse_ron(text, path)?;
        self.from_file(file, path)
    }

    /// Validate a world file already in memory; `path` resolves relative files and
    /// names errors.
    pub fn from_file(&self, file: WorldFile, path: &FsPath) -> Result<World> {
        let world = Validator {
            path,
            sample_rate: file.time.sample_rate_hz,
            limits: self.limits,
        }
        .world(file, self.seed)?;
        if self.check {
            super::conditions::assess(&world).require()?;
        }
        Ok(world)
    }
}

/// Load the world file at `path` as `platoon run` does: validated, the paper's
/// conditions required, the default work limits; `seed` overrides the file's seed.
/// The same as `LoadOptions::new().seed(seed).load(path)`.
pub fn load(path: &FsPath, seed: Option<u64>) -> Result<World> {
    LoadOptions::new().seed(seed).load(path)
}
