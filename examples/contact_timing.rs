//! Timing of the contact path: microseconds per step and per tooth-pair query for one
//! seed-001 gear pair (18/90 teeth, module 0.25 mm) at steady speed, and for the whole
//! two-stage seed-001 chain. One process, one run each; the machine is shared, so read
//! the ratios more than the absolute numbers.
//!
//! Run: `cargo run --release --example contact_timing`; `-- --quick` simulates
//! 0.01 s instead of 0.2 s per case.

#[path = "common/args.rs"]
mod args;

use gearflex::contact::{run, Chain, ChainSpec, DriveSpec, RunSettings};

fn report(label: &str, chain: &Chain, duration_s: f64) -> gearflex::error::Result<()> {
    let r = run(
        chain,
        &RunSettings {
            dt_s: 2e-6,
            duration_s,
            sample_every: 100,
        },
        |_| {},
    )?;
    let per_step = 1e6 * r.wall_s / r.steps as f64;
    let contact = 1e6 * r.contact_wall_s / r.steps as f64;
    println!(
        "{label:<34} {:>8} steps {per_step:>8.2} us/step  (contact queries {contact:.2} us, rapier + rest {:.2} us)  {:.2} queries/step ({:.2} skipped)  {:.3} us/query  per pair {:.2} us/step",
        r.steps,
        per_step - contact,
        r.queries as f64 / r.steps as f64,
        r.skipped_queries as f64 / r.steps as f64,
        1e6 * r.contact_wall_s / r.queries.max(1) as f64,
        per_step / chain.meshes.len() as f64,
    );
    Ok(())
}

fn main() -> gearflex::error::Result<()> {
    let args = args::ExampleArgs::parse();
    // simulated per case [s]
    let span_s = if args.quick { 0.01 } else { 0.2 };
    let mut one = ChainSpec::seed001();
    one.stages.truncate(1);
    one.shafts.truncate(2);
    one.load = gearflex::contact::LoadSpec {
        inertia_kg_m2: 1e-5,
        torque_nm: 0.2,
    };
    one.drive = DriveSpec::Speed {
        speed_rad_s: 30.0,
        ramp_s: 0.01,
        brake_at_s: None,
    };
    report(
        "one pair (seed-001 stage 1), 30 rad/s",
        &Chain::new(&one)?,
        span_s,
    )?;
    let mut two = ChainSpec::seed001();
    two.drive = DriveSpec::Speed {
        speed_rad_s: 30.0,
        ramp_s: 0.01,
        brake_at_s: None,
    };
    two.load.torque_nm = 1.0;
    report(
        "seed-001 two-stage chain, 30 rad/s",
        &Chain::new(&two)?,
        span_s,
    )?;
    Ok(())
}
