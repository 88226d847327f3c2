//! `gearflex sweep`: a model run for every point of a parameter grid
//! (`gearflex::sweep`), one tidy table out.

use gearflex::api::{Model, RunOptions};
use gearflex::error::{Error, Result};
use gearflex::sweep::{run_local, table_csv, Grid};
use std::path::PathBuf;

/// `gearflex sweep`: run a model for every point of a parameter grid and write one
/// tidy table, DIR/sweep.csv: `variant`, one column per grid path, the run's summary
/// figures (`name [unit]`), `error`. Variants run in parallel on this machine; the
/// Python package runs the same variants on a Dask cluster.
#[derive(clap::Args)]
pub struct Args {
    /// Model file (TOML) or `builtin:NAME` (`builtin:seed004_housing`, ...).
    model: String,
    /// `PATH=V1,V2,...`: a parameter path and its values (TOML values, a bare word
    /// taken as a string; commas inside [..] or quotes belong to the value).
    /// Repeatable: the variants are the product, the first grid varying slowest.
    #[arg(long = "grid", value_name = "PATH=V1,V2,...", required = true)]
    grid: Vec<String>,
    /// Output directory.
    #[arg(long, default_value = "out/sweep")]
    pub out: PathBuf,
    /// Drivetrain and train models: simulated time [s] (default 0.2).
    #[arg(long)]
    duration_s: Option<f64>,
    /// Drivetrain models: output interval [s] (default 1e-4).
    #[arg(long)]
    output_step_s: Option<f64>,
    /// Drivetrain models: implicit trapezoidal step [s]; train models: Newmark step [s].
    #[arg(long)]
    step_s: Option<f64>,
    /// Variants run at once (0: one per core).
    #[arg(long, default_value_t = 0)]
    jobs: usize,
    /// Also write each variant's signals to DIR/variant_<n>.csv.
    #[arg(long)]
    signals: bool,
}

pub fn run(a: &Args, quiet: bool) -> Result<()> {
    let model = Model::open(&a.model)?;
    let grid = Grid::parse(&a.grid)?;
    let opts = RunOptions {
        duration_s: a.duration_s,
        output_step_s: a.output_step_s,
        step_s: a.step_s,
        ..Default::default()
    };
    std::fs::create_dir_all(&a.out).map_err(|e| Error::Io {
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
        &gearflex::io::Reporter::terminal_if(!quiet),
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
