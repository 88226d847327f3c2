//! `gearflex simplify`: seed 002's simplified model of a parallel train against the
//! complete one.

use super::common::busy;
use gearflex::error::Result;
use gearflex::train::simplify::{MergedHoles, SimplifyOptions};
use gearflex::train::{compare, Train, TrainSpec};
use std::path::{Path, PathBuf};

/// Compare the complete and the simplified models of `train` (default: built in).
pub fn run(
    train: &Option<PathBuf>,
    reserved: &Option<String>,
    energy_transmission: f64,
    duration_s: f64,
    dt_s: f64,
    out: &Path,
    quiet: bool,
) -> Result<()> {
    let spec = match &train {
        Some(p) => TrainSpec::load(p)?,
        None => TrainSpec::builtin(),
    };
    let t = Train::new(&spec)?;
    println!(
        "{}: {} shafts, {} meshes, ratio {:.4}, {:.1} N m out at the rated point",
        spec.name,
        t.shafts.len(),
        t.meshes.len(),
        t.overall_ratio(),
        t.rated_output_torque_nm()
    );
    let base = SimplifyOptions {
        reserved_mesh: reserved.clone(),
        energy_transmission,
        support_energy: false,
        merged_holes: MergedHoles::Eq6,
    };
    let mut variants = vec![
        base.clone(),
        SimplifyOptions {
            support_energy: true,
            ..base.clone()
        },
    ];
    if let Some(h) = &t.housing {
        println!(
            "FE housing: {} nodes, {} hex20, {:.0} mm walls; holes merged by Eq. 6 and tied on the housing",
            h.nodes,
            h.elements,
            h.geometry.wall_m * 1e3
        );
        variants.push(SimplifyOptions {
            merged_holes: MergedHoles::Housing,
            ..base
        });
    }
    let sc = compare::Scenario {
        duration_s,
        dt_s,
        ..compare::Scenario::default()
    };
    let bar = busy("running the complete and the simplified models", quiet);
    let cmp = compare::compare(&t, &variants, &sc);
    bar.finish();
    let cmp = cmp?;
    print!("{}", cmp.table());
    for f in cmp.write(out)? {
        println!("wrote {}", f.display());
    }
    Ok(())
}
