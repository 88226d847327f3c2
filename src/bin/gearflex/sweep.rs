//! `gearflex sweep`: a model run for every point of a parameter grid
//! (`gearflex::sweep`), one tidy table out.

use gearflex::api::{Model, RunOptions};
use gearflex::error::{Error, Result};
use gearflex::sweep::{run_local, table_csv, Grid};
use std::path::Path;

/// Options of one sweep (see `gearflex sweep --help`).
pub struct Args<'a> {
    pub model: &'a str,
    pub grid: &'a [String],
    pub out: &'a Path,
    pub duration_s: Option<f64>,
    pub output_step_s: Option<f64>,
    pub step_s: Option<f64>,
    pub jobs: usize,
    pub signals: bool,
    pub quiet: bool,
}

pub fn run(a: &Args) -> Result<()> {
    let model = Model::open(a.model)?;
    let grid = Grid::parse(a.grid)?;
    let opts = RunOptions {
        duration_s: a.duration_s,
        output_step_s: a.output_step_s,
        step_s: a.step_s,
        ..Default::default()
    };
    std::fs::create_dir_all(a.out).map_err(|e| Error::Io {
        path: a.out.display().to_string(),
        source: e,
    })?;
    println!(
        "{}: {} variants of {} ({})",
        model.name(),
        grid.len(),
        model.file(),
        grid.axes
            .iter()
            .map(|ax| format!("{} x{}", ax.path, ax.values.len()))
            .collect::<Vec<_>>()
            .join(", ")
    );
    let out = a.out.to_path_buf();
    let signals = a.signals;
    let rows = run_local(
        &model,
        &grid,
        &opts,
        a.jobs,
        &gearflex::io::Reporter::terminal_if(!a.quiet),
        &move |i, r| {
            if signals {
                let p = out.join(format!("variant_{i}.csv"));
                gearflex::io::write_atomic(&p, |w| w.write_all(r.to_csv().as_bytes()))?;
            }
            Ok(())
        },
    )?;
    let p = a.out.join("sweep.csv");
    gearflex::io::write_atomic(&p, |w| w.write_all(table_csv(&grid, &rows).as_bytes()))?;
    let failed: Vec<&gearflex::sweep::Row> = rows.iter().filter(|r| r.outcome.is_err()).collect();
    for r in &failed {
        eprintln!(
            "variant {} failed: {}",
            r.variant,
            r.outcome.as_ref().unwrap_err()
        );
    }
    println!(
        "wrote {} ({} variants, {} failed){}",
        p.display(),
        rows.len(),
        failed.len(),
        if signals {
            format!("; signals in {}/variant_<n>.csv", a.out.display())
        } else {
            String::new()
        }
    );
    if failed.len() == rows.len() {
        return Err(Error::param("sweep", "every variant failed (see above)"));
    }
    Ok(())
}
