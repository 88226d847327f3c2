//! One model across the worlds (`models/mixed_dtc_fe_housing.toml`): the seed-000 induction
//! motor under DTC, a coupling and a friction clutch drive the seed-004 pair whose
//! driven gear is the reduced thin-web FE body, on ball bearings in series with the
//! reduced housing, against a load inertia. Prints the natural frequencies with the
//! clutch open and closed, then simulates the start-up: the motor runs up, the clutch
//! closes at 0.05 s, slips and sticks, the load steps at 0.2 s; prints the clutch's
//! history, the speeds, the mesh force and the bearing forces, and writes
//! `out/mixed_drivetrain/` (CSV and plots).
//!
//! Run: `cargo run --release --example mixed_drivetrain [model.toml] [duration_s]`
//! (default `models/mixed_dtc_fe_housing.toml`, 0.35 s); `--quick` simulates 0.07 s
//! (the clutch closes and slips) into `out/quick/mixed_drivetrain/`.

#[path = "common/args.rs"]
mod args;

use gearflex::signal::plot::{line_plot, Series};
use gearflex::torsional::sim::{simulate, SimResult, SimSettings};
use gearflex::torsional::{TorsionalModel, TorsionalSpec};
use std::path::PathBuf;

/// Output interval [s] (the implicit step of a structure model, `STRUCTURE_STEP_S`).
const DT: f64 = 2e-5;

fn mean_std(r: &SimResult, name: &str, a: f64, b: f64) -> (f64, f64) {
    let c = r.column(name).expect("channel");
    let v: Vec<f64> = r
        .time_s
        .iter()
        .zip(c)
        .filter(|(t, _)| **t >= a && **t < b)
        .map(|(_, v)| *v)
        .collect();
    let m = v.iter().sum::<f64>() / v.len() as f64;
    let s = (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / v.len() as f64).sqrt();
    (m, s)
}

fn main() -> gearflex::error::Result<()> {
    let args = args::ExampleArgs::parse();
    let path = PathBuf::from(
        args.nth(0)
            .unwrap_or_else(|| "models/mixed_dtc_fe_housing.toml".into()),
    );
    let duration: f64 = match args.nth(1) {
        Some(s) => s.parse().map_err(|_| {
            gearflex::error::Error::param(
                "duration_s (second argument)",
                format!("`{s}` is not a number"),
            )
        })?,
        None if args.quick => 0.07,
        None => 0.35,
    };
    let wall = std::time::Instant::now();
    let spec = TorsionalSpec::load(&path)?;
    let block = spec
        .structure_block()?
        .expect("the model has a [structure]");
    println!(
        "{}: {} inertias + structure of {} free DOFs condensed to {} coordinates ({:.1} s to assemble and reduce)",
        spec.name,
        spec.inertias.len(),
        block.system.ndof(),
        block.ndof(),
        wall.elapsed().as_secs_f64()
    );
    for (states, f) in TorsionalModel::modes_per_clutch_state(&spec)? {
        let first: Vec<String> = f
            .iter()
            .filter(|x| **x > 1e-3)
            .take(8)
            .map(|x| format!("{x:.1}"))
            .collect();
        println!(
            "clutch {}: natural frequencies [Hz] {}",
            if states[0] { "closed" } else { "open" },
            first.join(", ")
        );
    }
    let mut settings = SimSettings::for_model(&spec, duration, DT, None);
    settings.progress = gearflex::io::Reporter::terminal();
    let wall = std::time::Instant::now();
    let r = simulate(&spec, &settings)?;
    let wall = wall.elapsed().as_secs_f64();
    println!(
        "\n{duration} s simulated in {wall:.1} s wall: {} steps ({} rejected), {} Newton iterations, {} Jacobians",
        r.stats.accepted, r.stats.rejected, r.stats.newton_iterations, r.stats.jacobians
    );
    for (t, e) in &r.events {
        println!("  {t:.4} s  {e}");
    }
    let (t0, t1) = (0.8 * duration, duration);
    let (wm, _) = mean_std(&r, "speed:motor", t0, t1);
    let (wp, _) = mean_std(&r, "speed:O1.rz", t0, t1);
    let (wg, _) = mean_std(&r, "speed:O2.rz", t0, t1);
    let (fm, fs) = mean_std(&r, "force:mesh1", t0, t1);
    let (tm, _) = mean_std(&r, "torque:dtc", t0, t1);
    println!(
        "{t0:.3}-{t1:.3} s: motor {wm:.2} rad/s, pinion {wp:.2} rad/s, gear {wg:.2} rad/s (ratio {:.4}, 100/19 = {:.4})",
        -wp / wg,
        100.0 / 19.0
    );
    println!(
        "  motor torque {tm:.1} N m; mesh force {fm:.0} N mean, {fs:.0} N standard deviation; mesh frequency {:.1} Hz",
        wp * 19.0 / (2.0 * std::f64::consts::PI)
    );
    for b in ["B1_1", "B1_2", "B2_1", "B2_2"] {
        let (m, sd) = mean_std(&r, &format!("force:{b}"), t0, t1);
        println!("  bearing {b}: radial force {m:.0} N mean, {sd:.0} N standard deviation");
    }
    let out = args.out_dir("mixed_drivetrain");
    std::fs::create_dir_all(&out).map_err(|e| gearflex::error::Error::Io {
        path: out.display().to_string(),
        source: e,
    })?;
    gearflex::io::write_text_atomic(&out.join("signals.csv"), &r.to_csv())?;
    let t = &r.time_s;
    for (file, title, ylabel, cols) in [
        (
            "speeds.png",
            "Speeds",
            "speed [rad/s]",
            vec!["speed:motor", "speed:O1.rz", "speed:O2.rz"],
        ),
        (
            "mesh_force.png",
            "Mesh force",
            "force [N]",
            vec!["force:mesh1"],
        ),
        (
            "torques.png",
            "Motor and clutch torque",
            "torque [N m]",
            vec!["torque:dtc", "torque:clutch"],
        ),
    ] {
        let series: Vec<Series> = cols
            .iter()
            .map(|c| Series {
                label: c,
                x: t,
                y: r.column(c).expect("channel"),
            })
            .collect();
        line_plot(&out.join(file), title, "time [s]", ylabel, &series)?;
    }
    println!("wrote {}", out.display());
    Ok(())
}
