//! Time-series bundles read from CSV (the measured-data bundles of the design notes,
//! section 3): a header row, a first column of time [s], then one column per channel
//! named `<quantity>:<element>` (any name is accepted here; the model decides what it
//! means). Files without a header (the Aalto test-bench files) are read with
//! [`Bundle::read_headerless`], which names the columns `c1`, `c2`, ...
//!
//! Every value must parse as a finite number, the time must increase strictly; an
//! error names the file, the row (1-based, as an editor shows it) and the column.

use crate::error::{Error, Result};
use std::path::Path;

/// A set of channels sampled at common times.
#[derive(Debug, Clone)]
pub struct Bundle {
    /// Where it came from (for messages).
    pub source: String,
    /// Sample times [s], strictly increasing.
    pub time_s: Vec<f64>,
    /// Channel names (without the time column).
    pub names: Vec<String>,
    /// Channel values, one vector per name.
    pub columns: Vec<Vec<f64>>,
}

impl Bundle {
    /// Read a CSV file with a header row.
    pub fn read(path: &Path) -> Result<Self> {
        let text = read_text(path)?;
        Self::parse(&text, &path.display().to_string(), true)
    }

    /// Read a CSV file without a header row (columns named `c1`, `c2`, ...; the first
    /// is the time).
    pub fn read_headerless(path: &Path) -> Result<Self> {
        let text = read_text(path)?;
        Self::parse(&text, &path.display().to_string(), false)
    }

    /// Parse CSV text; `source` names it in errors.
    pub fn parse(text: &str, source: &str, header: bool) -> Result<Self> {
        let bad = |row: usize, what: String| Error::ModelFile {
            file: source.to_string(),
            reason: format!("row {row}: {what}"),
        };
        let mut lines = text
            .lines()
            .enumerate()
            .filter(|(_, l)| !l.trim().is_empty());
        let mut names: Vec<String> = Vec::new();
        if header {
            let (row, h) = lines
                .next()
                .ok_or_else(|| bad(1, "empty file: expected a header row".into()))?;
            let cols: Vec<String> = h.split(',').map(|c| c.trim().to_string()).collect();
            if cols.len() < 2 {
                return Err(bad(
                    row + 1,
                    "the header needs a time column and at least one channel".into(),
                ));
            }
            for (i, c) in cols.iter().enumerate() {
                if c.is_empty() {
                    return Err(bad(row + 1, format!("column {} has an empty name", i + 1)));
                }
                if cols[..i].contains(c) {
                    return Err(bad(row + 1, format!("column `{c}` appears twice")));
                }
            }
            names = cols[1..].to_vec();
        }
        let mut time_s = Vec::new();
        let mut columns: Vec<Vec<f64>> = vec![Vec::new(); names.len()];
        for (row, line) in lines {
            let cells: Vec<&str> = line.split(',').map(str::trim).collect();
            if names.is_empty() {
                if cells.len() < 2 {
                    return Err(bad(row + 1, "need a time and at least one channel".into()));
                }
                names = (1..cells.len()).map(|i| format!("c{}", i + 1)).collect();
                columns = vec![Vec::new(); names.len()];
            }
            if cells.len() != names.len() + 1 {
                return Err(bad(
                    row + 1,
                    format!("{} values, expected {}", cells.len(), names.len() + 1),
                ));
            }
            let mut vals = Vec::with_capacity(cells.len());
            for (c, cell) in cells.iter().enumerate() {
                let col = if c == 0 { "time" } else { &names[c - 1] };
                let v: f64 = cell.parse().map_err(|_| {
                    bad(row + 1, format!("column `{col}`: `{cell}` is not a number"))
                })?;
                if !v.is_finite() {
                    return Err(bad(row + 1, format!("column `{col}`: {cell} (not finite)")));
                }
                vals.push(v);
            }
            if let Some(&last) = time_s.last() {
                if vals[0] <= last {
                    return Err(bad(
                        row + 1,
                        format!(
                            "time {} s does not increase (previous row {} s)",
                            vals[0], last
                        ),
                    ));
                }
            }
            time_s.push(vals[0]);
            for (c, v) in vals[1..].iter().enumerate() {
                columns[c].push(*v);
            }
        }
        if time_s.len() < 2 {
            return Err(bad(1, "need at least two rows of data".into()));
        }
        Ok(Bundle {
            source: source.to_string(),
            time_s,
            names,
            columns,
        })
    }

    /// The values of channel `name`, or an error listing the channels there are.
    pub fn column(&self, name: &str) -> Result<&[f64]> {
        named_column(&self.names, &self.columns, name, &self.source)
    }
}

/// Column `name` of `columns` (named by `names`), or an error listing the columns of
/// `what` (a file, a run).
pub fn named_column<'a>(
    names: &[String],
    columns: &'a [Vec<f64>],
    name: &str,
    what: &str,
) -> Result<&'a [f64]> {
    names
        .iter()
        .position(|n| n == name)
        .map(|i| columns[i].as_slice())
        .ok_or_else(|| {
            Error::param(
                format!("column `{name}`"),
                format!("not in {what} (its columns: time, {})", names.join(", ")),
            )
        })
}

/// Linear interpolation in a sampled signal; outside `[t_0, t_last]` the end values
/// hold. `hint` caches the last interval (sequential calls are O(1)).
pub fn interpolate(time_s: &[f64], values: &[f64], t: f64, hint: &mut usize) -> f64 {
    let n = time_s.len();
    if t <= time_s[0] {
        return values[0];
    }
    if t >= time_s[n - 1] {
        return values[n - 1];
    }
    let mut i = (*hint).min(n - 2);
    if !(time_s[i] <= t && t < time_s[i + 1]) {
        i = match time_s.binary_search_by(|x| x.total_cmp(&t)) {
            Ok(k) => k.min(n - 2),
            Err(k) => k - 1,
        };
    }
    *hint = i;
    let w = (t - time_s[i]) / (time_s[i + 1] - time_s[i]);
    values[i] + w * (values[i + 1] - values[i])
}

fn read_text(path: &Path) -> Result<String> {
    std::fs::read_to_string(path).map_err(|e| Error::Io {
        path: path.display().to_string(),
        source: e,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_rows_are_named() {
        let e = Bundle::parse("time,speed:a\n0,1\n0,2\n", "x.csv", true).unwrap_err();
        assert!(
            e.to_string().contains("x.csv") && e.to_string().contains('3'),
            "{e}"
        );
        let e = Bundle::parse("time,speed:a\n0,1\n1,nan\n", "x.csv", true).unwrap_err();
        assert!(e.to_string().contains("speed:a"), "{e}");
        let e = Bundle::parse("time,speed:a\n0,1\n1,2,3\n", "x.csv", true).unwrap_err();
        assert!(e.to_string().contains("3 values"), "{e}");
        let b = Bundle::parse("time,speed:a\n0,1\n1,3\n", "x.csv", true).unwrap();
        assert!(b
            .column("speed:b")
            .unwrap_err()
            .to_string()
            .contains("speed:a"));
        let mut h = 0;
        assert_eq!(
            interpolate(&b.time_s, b.column("speed:a").unwrap(), 0.25, &mut h),
            1.5
        );
    }
}
