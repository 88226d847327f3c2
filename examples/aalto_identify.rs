//! The closed loop on real data: the Aalto test bench's published 22-inertia model,
//! driven by the measured motor torques, identified against the measured speeds and
//! torques (`gearflex::identify`). Prints the error before and after and the effects
//! found with their evidence; writes the report (`report.md`, `report.json`, plots) to
//! `out/aalto_identify/<set>/`. The data stay outside the repository (read from
//! `../shared/measured/aalto_testbench/` or `$GEARFLEX_AALTO`); the example says
//! SKIPPED without them. Channel mapping, drive scaling and the sensor lag are those
//! of `examples/aalto_baseline.rs`.
//!
//! Run: `cargo run --release --example aalto_identify [set] [drive]` (set: impulse,
//! sin, step, ice_2000; default step; drive: `speed` (default), the measured speed 1
//! imposed on J6 by a servo and the motor torque on J0, or `torque`, the motor torque
//! alone driving the model open loop). `--quick` identifies the first 3 s, with
//! viscous damping as the only kind.
//!
//! Why the speed drive: the driving motor's torque is the output of the bench's own
//! speed controller. Fed open loop, every small bias of the model (a loss it lacks, a
//! torque scale) integrates into a speed drift that swamps the rest; with the measured
//! speed imposed the model need only explain the dynamics between J6 and the load.

#[path = "common/args.rs"]
mod args;
#[path = "aalto/common.rs"]
mod common;

use gearflex::identify::{identify, report::write_report, IdentifySettings};
use std::path::PathBuf;

use common::DT;

fn main() -> gearflex::error::Result<()> {
    let args = args::ExampleArgs::parse();
    let set = args.nth(0).unwrap_or_else(|| "step".into());
    let drive = args.nth(1).unwrap_or_else(|| "speed".into());
    let (inputs, outputs) = common::drive_channels(&drive)?;
    let Some((dir, published)) = common::open()? else {
        return Ok(());
    };
    let (t_max, kinds) = common::size(args.quick);
    let (data, spec, t_end, lag) = common::experiment(
        &dir, &published, &set, &drive, inputs, outputs, kinds, t_max,
    )?;
    let r = identify(
        &spec,
        &data,
        &IdentifySettings {
            progress: gearflex::io::Reporter::terminal(),
        },
    )?;
    let out: PathBuf = args
        .out_dir("aalto_identify")
        .join(format!("{set}_{drive}"));
    write_report(&r, &out)?;
    println!(
        "Aalto bench, set {set}, {drive} drive: {} s at {} ms, sensor lag {lag:.3} s",
        t_end,
        DT * 1e3
    );
    println!(
        "{:<14} {:>10} {:>10} {:>16} {:>16}",
        "NRMSE [%]", "published", "identified", "held-out publ.", "held-out ident."
    );
    for ch in &r.channels {
        println!(
            "{:<14} {:>10.3} {:>10.3} {:>16.3} {:>16.3}",
            ch,
            r.nrmse_before[ch],
            r.nrmse_after[ch],
            r.nrmse_holdout_before[ch],
            r.nrmse_holdout_after[ch]
        );
    }
    for e in &r.effects {
        println!(
            "effect: {} at {}: {:?} (BIC gain {:.0}, held-out squared error {:+.1} %)",
            e.kind.name(),
            e.location,
            e.parameters,
            e.delta_bic,
            -100.0 * e.holdout_improvement
        );
    }
    println!(
        "{} simulations, {:.1} s; report in {}",
        r.simulations,
        r.wall_s,
        out.display()
    );
    Ok(())
}
