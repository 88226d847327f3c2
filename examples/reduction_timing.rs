//! Timings and peak memory of the solid-FE pipeline on a refined thin-web gear
//! body (>= 100 000 DOF): assembly, Guyan reduction, Craig-Bampton with 20
//! modes, and the thin-web run-up (500 000 steps) with the default body.
//!
//!     cargo run --release --example reduction_timing [REFINE] [N_THETA]
//!
//! Defaults: refine 2, 48 elements around (about 130 000 DOF, hex20). `--quick`:
//! refine 1, 24 elements around, and a 0.05 s run-up.
use gearflex::fe::assembly::SolidAssembly;
use gearflex::fe::material::Isotropic;
use gearflex::mesh::generate::{seed004_gear_body, Resolution, Web};
use gearflex::reduction::{craig_bampton, guyan, CouplingKind, Master};
use std::time::Instant;

#[path = "common/args.rs"]
mod args;
#[path = "common/machine.rs"]
mod machine;
use machine::*;

fn main() -> Result<(), gearflex::error::Error> {
    let args = args::ExampleArgs::parse();
    let number = |i: usize, name: &str, default: usize| -> Result<usize, gearflex::error::Error> {
        match args.nth(i) {
            Some(s) => s.parse().map_err(|_| {
                gearflex::error::Error::param(name, format!("`{s}` is not a whole number"))
            }),
            None => Ok(default),
        }
    };
    let refine = number(0, "REFINE (first argument)", if args.quick { 1 } else { 2 })?;
    let n_theta = number(
        1,
        "N_THETA (second argument)",
        if args.quick { 24 } else { 48 },
    )?;
    let t = Instant::now();
    let mesh = seed004_gear_body(
        Web::Thin,
        Resolution {
            n_theta,
            refine,
            quadratic: true,
        },
    )?;
    let t_mesh = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let asm = SolidAssembly::new(&mesh, &Isotropic::STEEL)?;
    let t_asm = t.elapsed().as_secs_f64();
    println!("mesh: {} nodes, {} hex20, {} DOF, {} nonzeros in K (generated in {t_mesh:.2} s, assembled in {t_asm:.2} s)", mesh.nodes.len(), mesh.elements.len(), mesh.ndof(), asm.stiffness.values.len());
    let masters = vec![
        Master::on_set(&mesh, "B2_1", "seat_1", CouplingKind::Rbe2)?,
        Master::on_set(&mesh, "B2_2", "seat_2", CouplingKind::Rbe2)?,
        Master::on_set(&mesh, "O2", "base_circle", CouplingKind::Rbe3)?,
    ];
    let t = Instant::now();
    let g = guyan(&asm, &mesh, &masters)?;
    let t_g = t.elapsed().as_secs_f64();
    println!(
        "guyan: {} -> {} DOF in {t_g:.2} s (peak RSS so far {:.0} MiB)",
        mesh.ndof(),
        g.ndof(),
        peak_rss_mib()
    );
    let t = Instant::now();
    let cb = craig_bampton(&asm, &mesh, &masters, 20)?;
    let t_cb = t.elapsed().as_secs_f64();
    println!("craig-bampton 20 modes: -> {} DOF in {t_cb:.2} s (peak RSS so far {:.0} MiB); fixed-interface modes {:.0} .. {:.0} Hz",
        cb.ndof(), peak_rss_mib(), cb.fixed_interface_hz[0], cb.fixed_interface_hz[19]);
    // thin-web run-up with the default body, as the web_flexibility example runs it
    let text = if args.quick {
        gearflex::system::model::SEED004_FE_THIN_TOML
            .replace("duration_s = 5.0", "duration_s = 0.05")
    } else {
        gearflex::system::model::SEED004_FE_THIN_TOML.to_string()
    };
    let model = gearflex::system::model::ModelFile::parse(&text, "thin")?;
    let t = Instant::now();
    let sys = gearflex::system::builder::GearSystem::build(&model)?;
    let t_build = t.elapsed().as_secs_f64();
    let (cfg, _) = gearflex::job::run_config(&model)?;
    let t = Instant::now();
    let out = gearflex::analysis::runup::run_modal(&sys, &cfg, None)?;
    let t_run = t.elapsed().as_secs_f64();
    println!("thin-web run-up: {} steps on {} DOF in {t_run:.2} s (system build incl. mesh + Guyan {t_build:.2} s)", out.time_s.len() - 1, sys.ndof());
    println!("peak RSS {:.0} MiB", peak_rss_mib());
    Ok(())
}
