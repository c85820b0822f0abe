//! The field paths that errors and verdicts name in the plant sections of a world file
//! (`plant.Pool.physics_hz`, `plant.Tank.currents[0]`, …), spelled once here: a path
//! is a [`Section`]'s prefix and one of the field names below, so the pool's and the
//! tank's checks, which share most fields, name them alike.
//!
//! Not covered: the other sections' paths (`time.…`, `metrics.…`, …), each named where
//! its one check is.

/// A plant section of the world file, named `plant.<Name>` in paths.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Section(&'static str);

/// `plant.Pool`: surface vessels in a pool.
pub(crate) const POOL: Section = Section("Pool");
/// `plant.Tank`: underwater vehicles in a basin.
pub(crate) const TANK: Section = Section("Tank");

impl Section {
    /// The name in the file, "Pool" or "Tank".
    pub(crate) fn name(self) -> &'static str {
        self.0
    }

    /// The section itself, `plant.<Name>`.
    pub(crate) fn path(self) -> String {
        format!("plant.{}", self.0)
    }

    /// `plant.<Name>.<field>`, for a field named in one place only.
    pub(crate) fn field(self, field: &str) -> String {
        format!("plant.{}.{field}", self.0)
    }

    /// Component `j` (0 x, 1 y, 2 z) of the box's size, `plant.<Name>.size.<j>`.
    pub(crate) fn size(self, j: usize) -> String {
        self.field(&format!("size.{j}"))
    }

    /// Component `j` of the box's center, `plant.<Name>.center.<j>`.
    pub(crate) fn center(self, j: usize) -> String {
        self.field(&format!("center.{j}"))
    }

    /// `plant.<Name>.physics_hz`.
    pub(crate) fn physics_hz(self) -> String {
        self.field("physics_hz")
    }

    /// `plant.<Name>.guidance_hz`.
    pub(crate) fn guidance_hz(self) -> String {
        self.field("guidance_hz")
    }

    /// A motion-capture setting, `plant.<Name>.mocap.<setting>`.
    pub(crate) fn mocap(self, setting: &str) -> String {
        self.field(&format!("mocap.{setting}"))
    }

    /// The list of currents, `plant.<Name>.currents`.
    pub(crate) fn currents(self) -> String {
        self.field("currents")
    }

    /// Current `k` of the list, `plant.<Name>.currents[<k>]`.
    pub(crate) fn current(self, k: usize) -> String {
        format!("{}[{k}]", self.currents())
    }
}
