//! Issue 5's performance targets, one run each, side by side in one process:
//! - seed 000's electromechanical model (DTC induction motor, parallel and planetary
//!   stages, flywheel; `models/seed000_shearer.toml`), 6 s simulated with the DTC
//!   switching at 25 us: target < 10 s;
//! - a torsional-lateral parallel train of 22 shafts and 21 meshes (68 DOF: x, y and
//!   theta per shaft plus the motor and the load, the nearest our layout comes to
//!   seed 002's 66-DOF complete model, which took more than 25 h), 10 s simulated:
//!   target < 30 s; the implicit Newmark-Newton path at dt 2e-5 s and 4e-5 s, and how
//!   far apart the two runs are.
//!
//! Run: `cargo run --release --example torsional_timing` (about a minute).
//! `-- --quick` simulates 0.5 s of each (the targets are then not checked).
//! `cargo bench --bench torsional` repeats the seed-000 case ten times.

#[path = "common/args.rs"]
mod args;

use gearflex::torsional::sim::{simulate, SimSettings};
use gearflex::torsional::TorsionalSpec;
use gearflex::train::compare::{run_model, Scenario};
use gearflex::train::{Train, TrainSpec};
use std::time::Instant;

/// A 22-shaft chain in the format of `models/parallel_train.toml`.
fn chain_train(shafts: usize) -> TrainSpec {
    let mut s = String::from(
        r#"name = "chain"
[motor]
inertia_kg_m2 = 1.2
synchronous_speed_rpm = 1500.0
rated_speed_rpm = 1480.0
rated_torque_nm = 600.0
shaft = "S1"
shaft_stiffness_nm_per_rad = 4.0e4
shaft_damping_nm_s_per_rad = 5.0
[output]
connecting_stiffness_nm_per_rad = 1.2e6
connecting_damping_nm_s_per_rad = 20.0
load_inertia_kg_m2 = 60.0
[damping]
mesh_ratio = 0.05
support_ratio = 0.02
"#,
    );
    s = s.replace("[output]", &format!("[output]\nshaft = \"S{shafts}\""));
    for k in 1..=shafts {
        s.push_str(&format!(
            "[[shafts]]\nname = \"S{k}\"\nmass_kg = 10.0\ninertia_kg_m2 = 0.03\nbearing_stiffness_n_per_m = 6.0e8\nhousing_stiffness_n_per_m = 2.0e9\n"
        ));
        let (zin, zout) = if k % 2 == 0 { (31, 25) } else { (25, 31) };
        if k > 1 {
            s.push_str(&format!("[[gears]]\nname = \"G{k}in\"\nshaft = \"S{k}\"\nteeth = {zin}\nmodule_m = 0.006\nface_width_m = 0.08\n"));
        }
        if k < shafts {
            s.push_str(&format!("[[gears]]\nname = \"G{k}out\"\nshaft = \"S{k}\"\nteeth = {zout}\nmodule_m = 0.006\nface_width_m = 0.08\n"));
        }
    }
    for k in 1..shafts {
        s.push_str(&format!(
            "[[meshes]]\nname = \"M{k}\"\ndriver = \"G{k}out\"\ndriven = \"G{}in\"\ncentre_line_angle_deg = {}\nbacklash_m = 1.0e-4\n",
            k + 1,
            if k % 2 == 0 { 30.0 } else { -30.0 }
        ));
    }
    TrainSpec::parse(&s, "chain.toml").expect("chain train")
}

fn main() -> gearflex::error::Result<()> {
    let quick = args::ExampleArgs::parse().quick;
    // simulated [s]: seed 000, the chain
    let (span_000, span_chain) = if quick { (0.5, 0.5) } else { (6.0, 10.0) };
    let spec = TorsionalSpec::load(
        &std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("models/seed000_shearer.toml"),
    )?;
    let t = Instant::now();
    let r = simulate(&spec, &SimSettings::dopri(span_000, 1e-4, 1e-8))?;
    let w000 = t.elapsed().as_secs_f64();
    println!(
        "seed 000, {span_000} s with DTC: {w000:.2} s wall (target < 10 s for 6 s): {} steps, {} rejected, {} voltage-vector changes",
        r.stats.accepted,
        r.stats.rejected,
        r.switchings.first().map_or(0, |s| s.1)
    );

    let train = Train::new(&chain_train(22))?;
    let model = train.complete_model()?;
    let n = model.system.n_dofs();
    let sc = Scenario {
        duration_s: span_chain,
        sample_every: 50,
        ..Scenario::default()
    };
    let t = Instant::now();
    let fine = run_model(&train, &model, &sc)?;
    let w_fine = t.elapsed().as_secs_f64();
    let coarse_sc = Scenario {
        dt_s: 2.0 * sc.dt_s,
        sample_every: sc.sample_every / 2,
        ..sc.clone()
    };
    let t = Instant::now();
    let coarse = run_model(&train, &model, &coarse_sc)?;
    let w_coarse = t.elapsed().as_secs_f64();
    let diff = |a: &[f64], b: &[f64]| {
        let scale = a.iter().map(|v| v.abs()).fold(0.0, f64::max);
        let d = a
            .iter()
            .zip(b)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max);
        (d, d / scale)
    };
    let (dw, dw_rel) = diff(&fine.motor_speed_rad_s, &coarse.motor_speed_rad_s);
    let (dt, dt_rel) = diff(&fine.connecting_torque_nm, &coarse.connecting_torque_nm);
    println!("torsional-lateral chain, {n} DOF, {span_chain} s simulated (target < 30 s for 10 s), implicit Newmark-Newton:");
    println!(
        "  dt {:e} s: {w_fine:.2} s wall, {} Newton iterations",
        sc.dt_s, fine.newton_iterations
    );
    println!(
        "  dt {:e} s: {w_coarse:.2} s wall, {} Newton iterations",
        coarse_sc.dt_s, coarse.newton_iterations
    );
    println!(
        "  coarse vs fine on the same 1 ms grid: motor speed within {dw:.2e} rad/s ({dw_rel:.1e} of its peak), connecting torque within {dt:.2e} N m ({dt_rel:.1e})"
    );
    Ok(())
}
