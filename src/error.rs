//! The crate's error type: every failure names the file, the field (or line and
//! column) and what is allowed, so the CLI can print it and exit non-zero.

use std::path::PathBuf;

/// Everything that can go wrong between a world file and a written report.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A file could not be read.
    #[error("{}: cannot read: {source}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// What the system said.
        source: std::io::Error,
    },
    /// An output could not be written.
    #[error("{}: cannot write: {source}", path.display())]
    Write {
        /// The file or directory.
        path: PathBuf,
        /// What the system said.
        source: std::io::Error,
    },
    /// The file is not well-formed RON, or does not match the schema.
    #[error("{}:{line}:{col}: {msg}", path.display())]
    Parse {
        /// The file.
        path: PathBuf,
        /// Line, from 1.
        line: usize,
        /// Column, from 1.
        col: usize,
        /// What is wrong and what is allowed.
        msg: String,
    },
    /// A field holds a value outside what is allowed.
    #[error("{}: {field}: {msg}", path.display())]
    Invalid {
        /// The file.
        path: PathBuf,
        /// The field, as a path into the file (`robots.count`).
        field: String,
        /// What is wrong and what is allowed.
        msg: String,
    },
    /// The simulation could not continue (step size underflow away from any
    /// safety-radius event, non-finite state).
    #[error("simulation failed at t = {t} s: {msg}")]
    Simulation {
        /// Simulated time (s).
        t: f64,
        /// What happened.
        msg: String,
    },
    /// A log for identification does not excite some terms of the vessel model
    /// (`platoon identify`): each is named, with why.
    #[error("{}: the log does not excite {}: {msg}", path.display(), terms.join(", "))]
    NotExcited {
        /// The log file.
        path: PathBuf,
        /// The terms, `l1` … `l7`.
        terms: Vec<String>,
        /// Why each is not identified, and what log would be.
        msg: String,
    },
    /// A model built in code (not from a file, whose errors are [`Error::Invalid`])
    /// was refused: a hull shape or a waypoint spline; the typed errors of those
    /// constructors convert into it.
    #[error("{0}")]
    Model(String),
    /// A command given to a [`crate::Simulation`] from outside was refused (unknown
    /// robot, a kind the plant does not take, a non-finite value).
    #[error("command refused: {0}")]
    Command(String),
}

/// Shorthand used throughout the crate.
pub type Result<T> = std::result::Result<T, Error>;

impl Error {
    /// A `Parse` error at `line`:`col` (from 1) of the file at `path`.
    pub fn parse(path: &std::path::Path, line: usize, col: usize, msg: impl Into<String>) -> Self {
        Error::Parse {
            path: path.to_path_buf(),
            line,
            col,
            msg: msg.into(),
        }
    }

    /// An `Invalid` error for `field` of the file at `path`.
    pub fn invalid(path: &std::path::Path, field: impl Into<String>, msg: impl Into<String>) -> Self {
        Error::Invalid {
            path: path.to_path_buf(),
            field: field.into(),
            msg: msg.into(),
        }
    }
}

/// A number as error messages print it: [`crate::number::text`] in
/// [`Style::MESSAGE`](crate::number::Style::MESSAGE) (plain for everyday magnitudes,
/// scientific notation for very large or very small ones).
pub fn num(x: f64) -> String {
    crate::number::text(x, crate::number::Style::MESSAGE)
}

/// A measured value with four decimals, or four significant digits in scientific
/// notation when fixed point would print 0.0000 or a long run of digits.
pub fn num4(x: f64) -> String {
    fixed(x, 4)
}

/// `x` with `prec` decimals, or in scientific notation when fixed point would hide it.
pub fn fixed(x: f64, prec: usize) -> String {
    let a = x.abs();
    if x == 0.0 || !x.is_finite() || (10f64.powi(-(prec as i32) + 1)..1e6).contains(&a) {
        format!("{x:.prec$}")
    } else {
        format!("{x:.prec$e}")
    }
}

/// The documented range of a numeric field, with the reason for its limits.
///
/// `lo` / `hi` are inclusive unless `lo_open` / `hi_open`; `sym` is the name used in
/// "allowed 0 < c ≤ 1000"; `why` says what breaks outside the range.
#[derive(Clone, Copy, Debug)]
pub struct Bound {
    /// Lower end.
    pub lo: f64,
    /// Whether `lo` itself is excluded.
    pub lo_open: bool,
    /// Upper end.
    pub hi: f64,
    /// Whether `hi` itself is excluded.
    pub hi_open: bool,
    /// The field's symbol in messages.
    pub sym: &'static str,
    /// Unit and what breaks outside the range.
    pub why: &'static str,
}

impl Bound {
    /// lo ≤ x ≤ hi
    pub const fn closed(lo: f64, hi: f64, sym: &'static str, why: &'static str) -> Bound {
        Bound {
            lo,
            lo_open: false,
            hi,
            hi_open: false,
            sym,
            why,
        }
    }
    /// lo < x ≤ hi
    pub const fn above(lo: f64, hi: f64, sym: &'static str, why: &'static str) -> Bound {
        Bound {
            lo,
            lo_open: true,
            hi,
            hi_open: false,
            sym,
            why,
        }
    }
    /// lo ≤ x < hi
    pub const fn below(lo: f64, hi: f64, sym: &'static str, why: &'static str) -> Bound {
        Bound {
            lo,
            lo_open: false,
            hi,
            hi_open: true,
            sym,
            why,
        }
    }
    /// −m ≤ x ≤ m
    pub const fn sym(m: f64, sym: &'static str, why: &'static str) -> Bound {
        Bound::closed(-m, m, sym, why)
    }
    /// The same range under another symbol.
    pub const fn named(self, sym: &'static str) -> Bound {
        Bound { sym, ..self }
    }

    /// Whether `x` lies in the range (NaN never does).
    pub fn contains(&self, x: f64) -> bool {
        let lo = if self.lo_open { x > self.lo } else { x >= self.lo };
        let hi = if self.hi_open { x < self.hi } else { x <= self.hi };
        lo && hi
    }

    /// "0 < c ≤ 1000", or "|ω| ≤ 1e6" for a symmetric closed range.
    pub fn describe(&self) -> String {
        if !self.lo_open && !self.hi_open && self.lo == -self.hi && self.hi > 0.0 {
            return format!("|{}| ≤ {}", self.sym, num(self.hi));
        }
        format!(
            "{} {} {} {} {}",
            num(self.lo),
            if self.lo_open { "<" } else { "≤" },
            self.sym,
            if self.hi_open { "<" } else { "≤" },
            num(self.hi)
        )
    }

    /// Why `x` is refused ("1e308 is out of range; allowed 0 < c ≤ 1000 (why)"), or None.
    pub fn complaint(&self, x: f64) -> Option<String> {
        if self.contains(x) {
            return None;
        }
        let what = if x.is_finite() {
            format!("{} is out of range", num(x))
        } else {
            format!("{x} is not a finite number")
        };
        Some(format!("{what}; allowed {} ({})", self.describe(), self.why))
    }

    /// `x` if inside the range, else an [`Error::Invalid`] for `field` of `path`.
    pub fn check(&self, path: &std::path::Path, field: &str, x: f64) -> Result<f64> {
        match self.complaint(x) {
            None => Ok(x),
            Some(m) => Err(Error::invalid(path, field, m)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_print_short() {
        assert_eq!(num(1e308), "1e308");
        assert_eq!(num(-2.5e-300), "-2.5e-300");
        assert_eq!(num(0.7), "0.7");
        assert_eq!(num(1000.0), "1000");
        assert_eq!(num(0.0), "0");
        assert_eq!(num4(0.25), "0.2500");
        assert_eq!(num4(2.5e-9), "2.5000e-9");
        assert_eq!(num4(4e19), "4.0000e19");
    }

    #[test]
    fn bounds_describe_and_refuse() {
        let b = Bound::above(0.0, 1e3, "c", "why");
        assert!(b.contains(1e3) && !b.contains(0.0) && !b.contains(f64::NAN));
        let m = b.complaint(1e308).unwrap();
        assert_eq!(m, "1e308 is out of range; allowed 0 < c ≤ 1000 (why)");
        assert_eq!(Bound::sym(1e6, "ω", "w").describe(), "|ω| ≤ 1e6");
        assert!(b
            .complaint(f64::INFINITY)
            .unwrap()
            .starts_with("inf is not a finite number"));
    }
}
