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

    /// As CSV text with a header row (`time` first), full precision.
    pub fn to_csv(&self) -> String {
        csv_text(&self.time_s, &self.names, &self.columns)
    }

    /// The samples with `t0_s <= t <= t1_s` (an error if fewer than two).
    pub fn window(&self, t0_s: f64, t1_s: f64) -> Result<Bundle> {
        let keep: Vec<usize> = (0..self.time_s.len())
            .filter(|&i| self.time_s[i] >= t0_s && self.time_s[i] <= t1_s)
            .collect();
        if keep.len() < 2 {
            return Err(Error::param(
                format!("window {t0_s}..{t1_s} s"),
                format!(
                    "holds {} samples of {} (its time runs {} to {} s)",
                    keep.len(),
                    self.source,
                    self.time_s[0],
                    self.time_s[self.time_s.len() - 1]
                ),
            ));
        }
        Ok(Bundle {
            source: self.source.clone(),
            time_s: keep.iter().map(|&i| self.time_s[i]).collect(),
            names: self.names.clone(),
            columns: self
                .columns
                .iter()
                .map(|c| keep.iter().map(|&i| c[i]).collect())
                .collect(),
        })
    }

    /// Resampled at `t_0 + k dt_s` by linear interpolation (no anti-alias filter:
    /// downsample only signals without content above the new Nyquist frequency).
    pub fn resample(&self, dt_s: f64) -> Result<Bundle> {
        if !(dt_s > 0.0 && dt_s.is_finite()) {
            return Err(Error::param(
                "dt_s",
                format!("must be positive, got {dt_s}"),
            ));
        }
        let (t0, t1) = (self.time_s[0], self.time_s[self.time_s.len() - 1]);
        let n = ((t1 - t0) / dt_s + 1e-9).floor() as usize + 1;
        let time_s: Vec<f64> = (0..n).map(|k| t0 + k as f64 * dt_s).collect();
        let columns = self
            .columns
            .iter()
            .map(|c| {
                let mut hint = 0;
                time_s
                    .iter()
                    .map(|&t| interpolate(&self.time_s, c, t, &mut hint))
                    .collect()
            })
            .collect();
        Ok(Bundle {
            source: self.source.clone(),
            time_s,
            names: self.names.clone(),
            columns,
        })
    }

    /// Channel `name` with its least-squares line `a + b t` removed (`linear`), or
    /// its mean.
    pub fn detrended(&self, name: &str, linear: bool) -> Result<Vec<f64>> {
        let x = self.column(name)?;
        Ok(detrend(&self.time_s, x, linear))
    }

    /// Channel `name` shifted `lag_s` earlier: the returned value at `t` is the
    /// channel at `t + lag_s` (end values held), aligning a sensor that lags.
    pub fn advanced(&self, name: &str, lag_s: f64) -> Result<Vec<f64>> {
        let x = self.column(name)?;
        let mut hint = 0;
        Ok(self
            .time_s
            .iter()
            .map(|&t| interpolate(&self.time_s, x, t + lag_s, &mut hint))
            .collect())
    }

    /// Every channel named `<quantity>:<element>` with a known quantity (`speed`,
    /// `angle`, `torque`, `force`, `accel`, `current`, `flux`) and an element that
    /// `known(element)` accepts; the first that is not, named with the reason.
    pub fn check_channels(&self, known: impl Fn(&str, &str) -> bool) -> Result<()> {
        const QUANTITIES: [&str; 7] = [
            "speed", "angle", "torque", "force", "accel", "current", "flux",
        ];
        for (i, n) in self.names.iter().enumerate() {
            let col = i + 2;
            let Some((q, e)) = n.split_once(':') else {
                return Err(Error::ModelFile {
                    file: self.source.clone(),
                    reason: format!("column {col} `{n}`: expected `<quantity>:<element>`"),
                });
            };
            if !QUANTITIES.contains(&q) {
                return Err(Error::ModelFile {
                    file: self.source.clone(),
                    reason: format!(
                        "column {col} `{n}`: unknown quantity `{q}` (known: {})",
                        QUANTITIES.join(", ")
                    ),
                });
            }
            if !known(q, e) {
                return Err(Error::ModelFile {
                    file: self.source.clone(),
                    reason: format!("column {col} `{n}`: the model has no element `{e}` for `{q}`"),
                });
            }
        }
        Ok(())
    }
}

/// CSV text of channels sampled at `time_s`: a header row `time,<names>`, then one row
/// per sample, every value in full precision (`{:e}`).
pub fn csv_text(time_s: &[f64], names: &[String], columns: &[Vec<f64>]) -> String {
    use std::fmt::Write as _;
    let mut s = String::from("time");
    for n in names {
        s.push(',');
        s.push_str(n);
    }
    s.push('\n');
    for (i, t) in time_s.iter().enumerate() {
        let _ = write!(s, "{t:e}");
        for c in columns {
            let _ = write!(s, ",{:e}", c[i]);
        }
        s.push('\n');
    }
    s
}

/// `x` with its least-squares line over `t` removed (`linear`), or its mean.
pub fn detrend(t: &[f64], x: &[f64], linear: bool) -> Vec<f64> {
    let n = x.len() as f64;
    let mx = x.iter().sum::<f64>() / n;
    if !linear {
        return x.iter().map(|v| v - mx).collect();
    }
    let mt = t.iter().sum::<f64>() / n;
    let (mut stt, mut stx) = (0.0, 0.0);
    for (ti, xi) in t.iter().zip(x) {
        stt += (ti - mt) * (ti - mt);
        stx += (ti - mt) * (xi - mx);
    }
    let b = if stt > 0.0 { stx / stt } else { 0.0 };
    t.iter()
        .zip(x)
        .map(|(ti, xi)| xi - mx - b * (ti - mt))
        .collect()
}

/// Normalised root-mean-square error `100 rms(model - measured) / (max - min of
/// measured)` [%] (0 if the measured channel is constant and matched; `inf` if it is
/// constant and not).
pub fn nrmse_percent(model: &[f64], measured: &[f64]) -> f64 {
    let n = model.len().min(measured.len());
    let rms = ((0..n)
        .map(|i| (model[i] - measured[i]).powi(2))
        .sum::<f64>()
        / n as f64)
        .sqrt();
    let (lo, hi) = measured[..n]
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), v| (a.min(*v), b.max(*v)));
    let range = hi - lo;
    if range > 0.0 {
        100.0 * rms / range
    } else if rms == 0.0 {
        0.0
    } else {
        f64::INFINITY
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
    let inside = |i: usize| time_s[i] <= t && t < time_s[i + 1];
    let mut i = (*hint).min(n - 2);
    if !inside(i) {
        // a time stepper moves on by at most an interval between calls
        i = if i + 2 < n && inside(i + 1) {
            i + 1
        } else if i > 0 && inside(i - 1) {
            i - 1
        } else {
            match time_s.binary_search_by(|x| x.total_cmp(&t)) {
                Ok(k) => k.min(n - 2),
                Err(k) => k - 1,
            }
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
    fn window_resample_detrend_advance() {
        let text: String = std::iter::once("time,speed:a,torque:s".to_string())
            .chain((0..=100).map(|i| {
                let t = i as f64 * 0.01;
                format!("{t},{},{}", 1.0 + 2.0 * t, (t * 3.0).sin())
            }))
            .collect::<Vec<_>>()
            .join("\n");
        let b = Bundle::parse(&text, "x.csv", true).unwrap();
        let w = b.window(0.2, 0.5).unwrap();
        assert_eq!(w.time_s.len(), 31);
        assert!((w.column("speed:a").unwrap()[0] - 1.4).abs() < 1e-12);
        assert!(b.window(2.0, 3.0).is_err());
        // a line is resampled exactly
        let r = b.resample(0.003).unwrap();
        for (t, v) in r.time_s.iter().zip(r.column("speed:a").unwrap()) {
            assert!((v - (1.0 + 2.0 * t)).abs() < 1e-12);
        }
        assert!(b
            .detrended("speed:a", true)
            .unwrap()
            .iter()
            .all(|v| v.abs() < 1e-12));
        let m = b.detrended("speed:a", false).unwrap();
        assert!((m[0] + 1.0).abs() < 1e-12 && (m[100] - 1.0).abs() < 1e-12);
        let a = b.advanced("speed:a", 0.05).unwrap();
        assert!((a[10] - (1.0 + 2.0 * 0.15)).abs() < 1e-12);
        assert!((a[100] - 3.0).abs() < 1e-12);
        // channel names against a model
        b.check_channels(|q, e| (q == "speed" && e == "a") || (q == "torque" && e == "s"))
            .unwrap();
        let e = b
            .check_channels(|q, e| q == "speed" && e == "a")
            .unwrap_err()
            .to_string();
        assert!(e.contains("column 3") && e.contains("torque:s"), "{e}");
        let c = Bundle::parse("time,spd:a\n0,1\n1,2\n", "y.csv", true).unwrap();
        assert!(c
            .check_channels(|_, _| true)
            .unwrap_err()
            .to_string()
            .contains("spd"));
        assert!(
            (nrmse_percent(&[1.0, 2.0], &[1.0, 3.0]) - 100.0 * 0.5f64.sqrt() / 2.0).abs() < 1e-12
        );
    }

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
