//! Plumbing shared by every stage: files written atomically, TOML loading with line
//! and column in its errors, and progress reporting through a callback.
//!
//! Domain code never talks to a terminal: a long computation takes a
//! [`progress::Reporter`] and tells it what it is doing; the terminal bar (indicatif on
//! a TTY, one line every few seconds otherwise) lives here and only here.

pub mod atomic;
pub mod manifest;
pub mod memory;
pub mod progress;
pub mod toml_file;

pub use atomic::{plot_atomic, write_atomic, write_text_atomic};
pub use progress::{Progress, Reporter};
pub use toml_file::{load_toml, parse_toml};

/// `x` in four significant digits for a table cell or a message: fixed below 1e7 in
/// magnitude (`0.6990`, `102382`), in exponent form beyond (`3.515e21`).
pub fn four_digits(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    if x.abs() >= 1e7 {
        return format!("{x:.3e}");
    }
    let d = (3 - x.abs().log10().floor() as i32).max(0) as usize;
    format!("{x:.d$}")
}

/// Refuse output that holds inf or NaN before it is written: `what` names the run, the
/// error names the first column with a non-finite value and its row. A diverged run or
/// an out-of-range load then exits with an error instead of writing a CSV of infs.
pub fn ensure_finite<'a>(
    what: &str,
    columns: impl IntoIterator<Item = (&'a str, &'a [f64])>,
) -> crate::error::Result<()> {
    for (name, values) in columns {
        if let Some(i) = values.iter().position(|v| !v.is_finite()) {
            return Err(crate::error::Error::param(
                what,
                format!(
                    "the run produced {} in `{name}` at row {i} of {}: it diverged or a load \
                     or parameter is out of range; nothing was written",
                    values[i],
                    values.len()
                ),
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    #[test]
    fn four_digits_keeps_four_significant_digits() {
        assert_eq!(super::four_digits(0.69904), "0.6990");
        assert_eq!(super::four_digits(14.5), "14.50");
        assert_eq!(super::four_digits(102382.4), "102382");
        assert_eq!(super::four_digits(3.5148e21), "3.515e21");
        assert_eq!(super::four_digits(0.0), "0");
    }
}
