//! Design studies over a grid of parameter values: the variants of a model, each run
//! as an independent task, and one tidy table (one row per variant: its inputs, then
//! the run's summary figures).
//!
//! A grid is a list of axes `path = [v1, v2, ...]` ([`crate::model::path`]); its
//! variants are the Cartesian product, the first axis varying slowest, numbered from 0
//! in that order. `gearflex sweep`, the Python package's local sweep and its Dask
//! sweep all take their variants from [`Grid::variants`] and run each one with
//! [`run_variant`], so the three give the same table for the same grid.
//!
//! A variant that fails (the schema refuses a value, the run diverges) does not stop
//! the sweep: its row carries the error text and no figures.

use crate::api::{Figure, Model, RunOptions};
use crate::error::{Error, Result};
use crate::io::Reporter;

/// The most variants a grid may have (a typo such as a list of 10^6 values is refused
/// before any work).
pub const MAX_VARIANTS: usize = 100_000;

/// One axis of a grid: a parameter path and its values.
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    /// Parameter path (`fe_bodies.housing.housing.wall_m`).
    pub path: String,
    /// Its values, in order.
    pub values: Vec<toml::Value>,
}

/// A grid of parameter values.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Grid {
    /// The axes; the first varies slowest.
    pub axes: Vec<Axis>,
}

/// The parameter changes of one variant.
pub type Variant = Vec<(String, toml::Value)>;

/// Split a comma-separated list of TOML values at its top-level commas (commas inside
/// `[...]`, `{...}` or quotes belong to the value).
fn split_values(s: &str) -> Vec<String> {
    let (mut out, mut cur, mut depth, mut quote) = (Vec::new(), String::new(), 0i32, None);
    for ch in s.chars() {
        match (ch, quote) {
            ('"' | '\'', None) => quote = Some(ch),
            (c, Some(q)) if c == q => quote = None,
            ('[' | '{', None) => depth += 1,
            (']' | '}', None) => depth -= 1,
            (',', None) if depth == 0 => {
                out.push(std::mem::take(&mut cur));
                continue;
            }
            _ => {}
        }
        cur.push(ch);
    }
    out.push(cur);
    out
}

impl Grid {
    /// A grid from `path=v1,v2,...` arguments (values as in `--set`: TOML, a bare word
    /// taken as a string). Empty values and a path given twice are refused.
    pub fn parse(args: &[String]) -> Result<Grid> {
        let mut axes: Vec<Axis> = Vec::new();
        for a in args {
            let Some((path, list)) = a.split_once('=') else {
                return Err(Error::param(
                    "--grid",
                    format!("`{a}`: give path=v1,v2,..."),
                ));
            };
            let path = path.trim().to_string();
            let mut values = Vec::new();
            for v in split_values(list) {
                if v.trim().is_empty() {
                    return Err(Error::param(
                        "--grid",
                        format!("`{a}`: an empty value in the list"),
                    ));
                }
                values.push(crate::model::path::parse_assignment(&format!("{path}={v}"))?.1);
            }
            axes.push(Axis { path, values });
        }
        Grid::new(axes)
    }

    /// A grid from its axes, checked (no empty axis, no path twice, not more than
    /// [`MAX_VARIANTS`] variants).
    pub fn new(axes: Vec<Axis>) -> Result<Grid> {
        let mut n: usize = 1;
        for (i, ax) in axes.iter().enumerate() {
            if ax.path.is_empty() {
                return Err(Error::param("grid", "an axis without a parameter path"));
            }
            if ax.values.is_empty() {
                return Err(Error::param(
                    &ax.path,
                    "a grid axis needs at least one value",
                ));
            }
            if axes[..i].iter().any(|b| b.path == ax.path) {
                return Err(Error::param(&ax.path, "given twice in the grid"));
            }
            n = n.saturating_mul(ax.values.len());
        }
        if n > MAX_VARIANTS {
            return Err(Error::param(
                "grid",
                format!("{n} variants; at most {MAX_VARIANTS}"),
            ));
        }
        Ok(Grid { axes })
    }

    /// Number of variants.
    pub fn len(&self) -> usize {
        if self.axes.is_empty() {
            return 0;
        }
        self.axes.iter().map(|a| a.values.len()).product()
    }

    /// True for a grid without axes.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The variants: the Cartesian product, the first axis slowest.
    pub fn variants(&self) -> Vec<Variant> {
        let n = self.len();
        (0..n)
            .map(|mut k| {
                let mut v: Variant =
                    vec![(String::new(), toml::Value::Boolean(false)); self.axes.len()];
                for (i, ax) in self.axes.iter().enumerate().rev() {
                    let j = k % ax.values.len();
                    k /= ax.values.len();
                    v[i] = (ax.path.clone(), ax.values[j].clone());
                }
                v
            })
            .collect()
    }
}

/// One row of a sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// Variant number.
    pub variant: usize,
    /// Its parameter changes.
    pub sets: Variant,
    /// Its summary figures, or the error that stopped it.
    pub outcome: std::result::Result<Vec<Figure>, String>,
}

/// Run one variant: `model` with `sets`, run with `opts`.
pub fn run_variant(model: &Model, sets: &Variant, opts: &RunOptions) -> Result<crate::api::Run> {
    model.with_changes(sets).and_then(|m| m.run(opts))
}

/// Run every variant of `grid` on this machine, `jobs` at a time (0: one per core),
/// reporting finished variants to `progress`; the runs themselves report nothing.
/// `on_run` sees each variant's whole run (to write its signals) before it is dropped;
/// an error it returns becomes the variant's error.
pub fn run_local(
    model: &Model,
    grid: &Grid,
    opts: &RunOptions,
    jobs: usize,
    progress: &Reporter,
    on_run: &(dyn Fn(usize, &crate::api::Run) -> Result<()> + Sync),
) -> Result<Vec<Row>> {
    use rayon::prelude::*;
    let variants = grid.variants();
    let quiet = RunOptions {
        progress: Reporter::silent(),
        ..opts.clone()
    };
    progress.stage("sweep", variants.len() as u64, "variants");
    let done = std::sync::atomic::AtomicU64::new(0);
    let work = || {
        variants
            .par_iter()
            .enumerate()
            .map(|(i, sets)| {
                let outcome = run_variant(model, sets, &quiet)
                    .and_then(|r| on_run(i, &r).map(|_| r.summary))
                    .map_err(|e| e.to_string());
                let d = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
                progress.set(d);
                Row {
                    variant: i,
                    sets: sets.clone(),
                    outcome,
                }
            })
            .collect::<Vec<Row>>()
    };
    let rows = if jobs == 0 {
        work()
    } else {
        rayon::ThreadPoolBuilder::new()
            .num_threads(jobs)
            .build()
            .map_err(|e| Error::param("jobs", e.to_string()))?
            .install(work)
    };
    progress.finish();
    Ok(rows)
}

/// A value as a table cell: numbers and booleans as TOML writes them, strings bare.
pub fn cell(v: &toml::Value) -> String {
    match v {
        toml::Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

/// The figure columns of `rows` in first-seen order: (name, unit).
pub fn figure_columns(rows: &[Row]) -> Vec<(String, String)> {
    let mut cols: Vec<(String, String)> = Vec::new();
    for r in rows {
        if let Ok(figs) = &r.outcome {
            for f in figs {
                if !cols.iter().any(|(n, _)| *n == f.name) {
                    cols.push((f.name.clone(), f.unit.clone()));
                }
            }
        }
    }
    cols
}

fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// The tidy table as CSV: `variant`, one column per grid path, one per summary figure
/// (headed `name [unit]`), then `error` (empty for a variant that ran). No comment
/// lines: pandas, numpy and the csv module read it as it is.
pub fn table_csv(grid: &Grid, rows: &[Row]) -> String {
    let figs = figure_columns(rows);
    let mut s = String::from("variant");
    for ax in &grid.axes {
        s.push(',');
        s.push_str(&csv_field(&ax.path));
    }
    for (n, u) in &figs {
        s.push(',');
        s.push_str(&csv_field(&format!("{n} [{u}]")));
    }
    s.push_str(",error\n");
    for r in rows {
        s.push_str(&r.variant.to_string());
        for (_, v) in &r.sets {
            s.push(',');
            s.push_str(&csv_field(&cell(v)));
        }
        match &r.outcome {
            Ok(f) => {
                for (n, _) in &figs {
                    s.push(',');
                    if let Some(x) = f.iter().find(|x| x.name == *n) {
                        s.push_str(&format!("{:.10e}", x.value));
                    }
                }
                s.push_str(",\n");
            }
            Err(e) => {
                s.push_str(&",".repeat(figs.len()));
                s.push(',');
                s.push_str(&csv_field(e));
                s.push('\n');
            }
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn variants_are_the_product_first_axis_slowest() {
        let g = Grid::parse(&["a.x=1,2".to_string(), "b.y=\"p,q\",r,[1, 2]".to_string()]).unwrap();
        assert_eq!(g.len(), 6);
        let v = g.variants();
        assert_eq!(v.len(), 6);
        assert_eq!(v[0][0].1, toml::Value::Integer(1));
        assert_eq!(v[0][1].1, toml::Value::String("p,q".into()));
        assert_eq!(v[1][1].1, toml::Value::String("r".into()));
        assert_eq!(v[2][1].1.as_array().map(|a| a.len()), Some(2));
        assert_eq!(v[3][0].1, toml::Value::Integer(2));
        // every pair of values appears exactly once
        let mut seen: Vec<String> = v.iter().map(|s| format!("{:?}", s)).collect();
        seen.sort();
        seen.dedup();
        assert_eq!(seen.len(), 6);
    }

    #[test]
    fn bad_grids_are_refused_by_name() {
        for (args, needle) in [
            (vec!["a.x"], "path=v1"),
            (vec!["a.x=1,,2"], "empty value"),
            (vec!["a.x=1", "a.x=2"], "twice"),
        ] {
            let a: Vec<String> = args.iter().map(|s| s.to_string()).collect();
            let e = Grid::parse(&a).unwrap_err().to_string();
            assert!(e.contains(needle), "{e}");
        }
        let big = Grid::new(vec![
            Axis {
                path: "a".into(),
                values: vec![toml::Value::Integer(0); 1000],
            },
            Axis {
                path: "b".into(),
                values: vec![toml::Value::Integer(0); 1000],
            },
        ])
        .unwrap_err()
        .to_string();
        assert!(big.contains("1000000 variants"), "{big}");
    }

    #[test]
    fn a_failing_variant_keeps_its_row_and_the_table_reads_back() {
        // the train's mesh damping: a valid value and one the schema refuses
        let m = Model::builtin("seed001_space_drive").unwrap();
        let g = Grid::parse(&["inertias.motor.inertia_kg_m2=1e-4,-1.0".to_string()]).unwrap();
        let opts = RunOptions {
            duration_s: Some(0.01),
            ..Default::default()
        };
        let rows = run_local(&m, &g, &opts, 1, &Reporter::silent(), &|_, _| Ok(())).unwrap();
        assert!(rows[0].outcome.is_ok(), "{:?}", rows[0].outcome);
        let e = rows[1].outcome.as_ref().unwrap_err();
        assert!(e.contains("motor"), "{e}");
        let csv = table_csv(&g, &rows);
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(lines.len(), 3);
        let width = lines[0].split(',').count();
        assert!(lines[0].starts_with("variant,inertias.motor.inertia_kg_m2,"));
        assert!(lines[0].contains("max:speed:motor [rad/s]"), "{}", lines[0]);
        assert_eq!(lines[1].split(',').count(), width);
        assert!(lines[1].ends_with(','));
    }
}
