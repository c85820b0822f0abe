//! The text of a floating-point number: one function, [`write()`] (and [`text`]), for
//! every message and output file. The styles differ on purpose, each keeping the bytes
//! its files and messages have always had; nothing else here.

use std::fmt::Write as _;

/// How [`write()`] spells an `f64`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Style {
    /// Messages: Rust's `{}` for 1e-4 ≤ |x| < `sci_from`, 0, ±inf and NaN; `{:e}`
    /// otherwise, so 1e308 prints as `1e308`, not 309 digits. Errors use
    /// [`Style::MESSAGE`] (1e6), sweep messages [`Style::SWEEP_MESSAGE`] (1e7).
    Message {
        /// Smallest |x| written in scientific notation.
        sci_from: f64,
    },
    /// Output files (CSV columns, labels): the shortest text that reads back to the
    /// same f64 (ryu), always with a decimal point or an exponent (`0.0`, `-0.0`,
    /// `1e-7`), so a float column never looks like an integer one; `inf`, `-inf`,
    /// `NaN` when not finite.
    RoundTrip,
    /// JSON in replays: rounded to 4 decimals where that stays finite, else the
    /// round-trip form (`1e308`); `null` when not finite (bare `inf` is invalid JSON).
    Json4,
}

impl Style {
    /// Error messages.
    pub const MESSAGE: Style = Style::Message { sci_from: 1e6 };
    /// Sweep messages (validation of a sweep file, its cases).
    pub const SWEEP_MESSAGE: Style = Style::Message { sci_from: 1e7 };
}

/// Append `x` to `o` in `style`.
pub fn write(o: &mut String, x: f64, style: Style) {
    // writing into a String cannot fail
    match style {
        Style::Message { sci_from } => {
            if x == 0.0 || !x.is_finite() || (1e-4..sci_from).contains(&x.abs()) {
                let _ = write!(o, "{x}");
            } else {
                let _ = write!(o, "{x:e}");
            }
        }
        Style::RoundTrip => {
            if x.is_finite() {
                o.push_str(ryu::Buffer::new().format_finite(x));
            } else {
                let _ = write!(o, "{x}");
            }
        }
        Style::Json4 => {
            let r = (x * 1e4).round() / 1e4;
            if r.is_finite() {
                let _ = write!(o, "{r}");
            } else if x.is_finite() {
                o.push_str(ryu::Buffer::new().format_finite(x));
            } else {
                o.push_str("null");
            }
        }
    }
}

/// [`write()`] into a new string.
pub fn text(x: f64, style: Style) -> String {
    let mut o = String::new();
    write(&mut o, x, style);
    o
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_style_keeps_its_rules() {
        assert_eq!(text(1e308, Style::MESSAGE), "1e308");
        assert_eq!(text(2e6, Style::MESSAGE), "2e6");
        assert_eq!(text(2e6, Style::SWEEP_MESSAGE), "2000000");
        assert_eq!(text(1e-5, Style::SWEEP_MESSAGE), "1e-5");
        assert_eq!(text(1.0, Style::MESSAGE), "1");
        assert_eq!(text(1.0, Style::RoundTrip), "1.0");
        assert_eq!(text(-0.0, Style::RoundTrip), "-0.0");
        assert_eq!(text(1e-7, Style::RoundTrip), "1e-7");
        assert_eq!(text(f64::INFINITY, Style::RoundTrip), "inf");
        assert_eq!(text(0.123456, Style::Json4), "0.1235");
        assert_eq!(text(1e308, Style::Json4), "1e308");
        assert_eq!(text(f64::NAN, Style::Json4), "null");
    }
}
