//! The Aalto marine-thruster test bench as a gearflex model file, written from the
//! authors' published parameters: `out/aalto_testbench/aalto_testbench.toml`, then its
//! natural frequencies (as `gearflex modes FILE --json` prints them) beside
//! OpenTorsion 0.3.2's on the same model (`tests/reference/opentorsion`).
//!
//! The parameters are read from the measured-data bundle
//! (`../shared/measured/aalto_testbench/parameters.toml` or `$GEARFLEX_AALTO`), whose
//! terms forbid copying it into the repository: the model file is therefore made
//! here, on demand, and not committed. The example says SKIPPED without the bundle.
//!
//! Run: `cargo run --release --example aalto_model`, then for instance
//! `gearflex modes out/aalto_testbench/aalto_testbench.toml --json`.

#[path = "common/args.rs"]
mod args;
#[path = "aalto/common.rs"]
mod common;

use std::path::PathBuf;

/// What the written file says about itself (names, conventions, sensors).
const HEADER: &str = "\
# The Aalto marine-thruster test bench: the lumped torsional model its authors published
# with their data (the `parameters()` set), written by `cargo run --example aalto_model`
# from the data bundle (not part of the gearflex repository). 22 inertias in series,
# J0 (the driving motor) to J21 (the loading motor), joined by 21 shafts; shaft k<i>
# joins J<i> and J<i+1>. Two gear stages, k11 (1:3) and k16 (1:4): `ratio` is
# omega_(i+1) / omega_i, so a geared shaft twists by ratio * theta_i - theta_(i+1).
# Sensors, by the names gearflex's measured bundles use: the motors' torques
# `torque:J0` and `torque:J21`, the encoders `speed:J6` and `speed:J7`, the torque
# transducers `torque:k8` (5400 N m/rad) and `torque:k18` (20000 N m/rad).
# Units: inertia [kg m^2], stiffness [N m/rad], damping [N m s/rad].
";

fn main() -> gearflex::error::Result<()> {
    // `--quick` is the whole job (it takes milliseconds); it writes under out/quick/
    let args = args::ExampleArgs::parse();
    let Some((_, published)) = common::open()? else {
        return Ok(());
    };
    let out: PathBuf = args.out_dir("aalto_testbench");
    let file = out.join("aalto_testbench.toml");
    let text = format!("{HEADER}{}", published.model_toml("aalto_testbench", 0.0));
    std::fs::create_dir_all(&out).map_err(|e| gearflex::error::Error::Io {
        path: out.display().to_string(),
        source: e,
    })?;
    gearflex::io::atomic::write_text_atomic(&file, &text)?;
    let model = gearflex::api::Model::load(&file)?;
    let sets = model.modes(None)?;
    let f = &sets[0].frequencies_hz;
    let reference: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/tests/reference/opentorsion/opentorsion.json"
        ))
        .map_err(|e| gearflex::error::Error::Io {
            path: "tests/reference/opentorsion/opentorsion.json".into(),
            source: e,
        })?,
    )
    .map_err(|e| gearflex::error::Error::param("opentorsion.json", e.to_string()))?;
    let ot: Vec<f64> = reference["aalto_hz"]
        .as_array()
        .map(|a| a.iter().filter_map(|x| x.as_f64()).collect())
        .unwrap_or_default();
    println!("wrote {}", file.display());
    println!(
        "{:>4} {:>14} {:>14} {:>10}",
        "mode", "gearflex [Hz]", "OpenTorsion", "rel. diff"
    );
    for (i, (a, b)) in f.iter().zip(&ot).enumerate() {
        // the rigid mode (0 Hz in both) has no relative difference
        let d = if i == 0 {
            "-".to_string()
        } else {
            format!("{:.1e}", a / b - 1.0)
        };
        println!("{i:>4} {a:>14.6} {b:>14.6} {d:>10}");
    }
    Ok(())
}
