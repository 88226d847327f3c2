//! Cross-experiment validation on the Aalto test bench (issue 20, item 10): the loop
//! identifies the published model on one experiment (default `impulse`), and the
//! model it returns is then run, unchanged, on every other experiment, whose data no
//! decision of the loop saw. Prints per experiment and channel the NRMSE [% of the
//! measured range] of the published and of the identified model, over each whole
//! record, and the sums; beside them the published model with only its amplitude
//! changed (each channel's fluctuation shrunk about its own mean by the gain in [0, 1]
//! that fits the fit set's training window best, then applied unchanged to every
//! record: how much a smaller amplitude alone gives) and the whole-record correlation
//! of the published model and of the model with the best refused candidate (blind to
//! gain and offset: what a change of shape raises). Same data handling as `aalto_identify` (speed drive: the
//! measured speed 1 imposed on J6, the motor torques on J0 and J21).
//!
//! Run: `cargo run --release --example aalto_cross_validation [fit_set]` (about 4
//! minutes with `impulse`); `--quick`: the first 3 s of each set, viscous damping as
//! the only kind. SKIPPED without the data bundle.

#[path = "common/args.rs"]
mod args;
#[path = "aalto/common.rs"]
mod common;

use gearflex::identify::effects::Effect;
use gearflex::identify::{identify, IdentifySettings, Problem};
use gearflex::signal::bundle::nrmse_percent;

const SETS: [&str; 4] = ["impulse", "sin", "step", "ice_2000"];

fn main() -> gearflex::error::Result<()> {
    let args = args::ExampleArgs::parse();
    let fit_set = args.nth(0).unwrap_or_else(|| "impulse".into());
    if !SETS.contains(&fit_set.as_str()) {
        return Err(gearflex::error::Error::param(
            "fit_set (first argument)",
            format!("`{fit_set}`: one of {SETS:?}"),
        ));
    }
    let Some((dir, published)) = common::open()? else {
        return Ok(());
    };
    let (t_max, kinds) = common::size(args.quick);
    let (inputs, outputs) = common::drive_channels("speed")?;
    let (data, spec, t_fit, _) = common::experiment(
        &dir, &published, &fit_set, "speed", inputs, outputs, kinds, t_max,
    )?;
    let r = identify(
        &spec,
        &data,
        &IdentifySettings {
            progress: gearflex::io::Reporter::terminal(),
        },
    )?;
    // the identified model: its calibrations and effects, in the order found
    let found: Vec<Effect> = r.found_effects()?;
    println!(
        "identified on `{fit_set}` ({t_fit:.1} s, {} simulations, {:.1} s):",
        r.simulations, r.wall_s
    );
    for e in &found {
        println!("  {} at {}: {:?}", e.kind.name(), e.location, e.parameters);
    }
    if found.is_empty() {
        println!("  nothing added");
    }
    println!("  stop: {}", r.stop_reason);
    if let Some(last) = r.rounds.last() {
        // the last round's best candidates and the tests they met
        for c in last.iter().take(3) {
            println!(
                "  candidate {} at {} {:?}: BIC gain {:.0} (effective {}), held-out {} (vs rescaled {}){}",
                c.effect.kind.name(),
                c.effect.location,
                c.effect.parameters,
                c.delta_bic,
                c.delta_bic_effective
                    .map_or("-".into(), |v| format!("{v:.1}")),
                c.holdout_improvement
                    .map_or("-".into(), |v| format!("{:+.1} %", -100.0 * v)),
                c.holdout_over_rescaled
                    .map_or("-".into(), |v| format!("{:+.1} %", -100.0 * v)),
                if c.at_bound.is_empty() {
                    String::new()
                } else {
                    format!(", at its bound: {:?}", c.at_bound)
                }
            );
        }
    }
    if let Some(st) = &r.step {
        println!("  step: {:e} s", st.step_s);
    }
    // the last round's best candidate, rejected by the acceptance tests: applied to
    // the other experiments too, as evidence on the tests themselves (does what they
    // refused generalise?)
    let rejected: Option<Effect> = r
        .rounds
        .last()
        .and_then(|round| round.first())
        .filter(|c| c.at_bound.is_empty())
        .map(|c| c.effect.clone());
    let mut with_rejected = found.clone();
    with_rejected.extend(rejected.clone());
    if let Some(e) = &rejected {
        println!(
            "  column `+rejected`: the identified model plus the rejected {} at {} {:?}",
            e.kind.name(),
            e.location,
            e.parameters
        );
    }
    // the amplitude control: per channel, the gain in [0, 1] that shrinks the published
    // model's fluctuation about its own mean to fit the fit set's training window best
    // (the rescaled control of the acceptance test restricted to a shrink); applied
    // unchanged to every record, it says how much of a candidate's gain there a
    // smaller amplitude alone gives
    let shrink: Vec<f64> = {
        let pb = Problem::new(&spec, &data)?;
        let nominal = pb.simulate(&[])?;
        (0..nominal.len())
            .map(|c| shrink_gain(&nominal[c], &pb.measured[c], &pb.train))
            .collect()
    };
    println!(
        "{:<14} {:<12} {:>10} {:>9} {:>11} {:>10}   (NRMSE, % of the measured range, whole record)   correlation: published  +rejected",
        "set", "channel", "published", "shrunk", "identified", "+rejected"
    );
    let (mut sum_pub, mut sum_shr, mut sum_id, mut sum_rej) = (0.0, 0.0, 0.0, 0.0);
    for set in SETS {
        let (d, s, _, _) = common::experiment(
            &dir, &published, set, "speed", inputs, outputs, kinds, t_max,
        )?;
        // the step and the servo of the speed input are chosen on this record's own
        // nominal model, as identify would; nothing is fitted here
        let pb = Problem::new(&s, &d)?;
        let nominal = pb.simulate(&[])?;
        let identified = pb.simulate(&found)?;
        let plus = pb.simulate(&with_rejected)?;
        let tag = if set == fit_set { " (fit)" } else { "" };
        for (c, ch) in pb.config.outputs.iter().enumerate() {
            let measured = d.column(ch)?;
            let mean = nominal[c].iter().sum::<f64>() / nominal[c].len() as f64;
            let shrunk: Vec<f64> = nominal[c]
                .iter()
                .map(|y| mean + shrink[c] * (y - mean))
                .collect();
            let (a, h, b, x) = (
                nrmse_percent(&nominal[c], measured),
                nrmse_percent(&shrunk, measured),
                nrmse_percent(&identified[c], measured),
                nrmse_percent(&plus[c], measured),
            );
            if set != fit_set {
                sum_pub += a;
                sum_shr += h;
                sum_id += b;
                sum_rej += x;
            }
            println!(
                "{:<14} {ch:<12} {a:>10.2} {h:>9.2} {b:>11.2} {x:>10.2}   {:>33.3} {:>10.3}",
                format!("{set}{tag}"),
                correlation(&nominal[c], measured),
                correlation(&plus[c], measured)
            );
        }
    }
    let pct = |x: f64| 100.0 * (x / sum_pub - 1.0);
    println!(
        "sum over the experiments not fitted: published {sum_pub:.1}, shrunk {sum_shr:.1} ({:+.0} %; gains {shrink:.3?}), identified {sum_id:.1} ({:+.0} %), +rejected {sum_rej:.1} ({:+.0} %)",
        pct(sum_shr),
        pct(sum_id),
        pct(sum_rej)
    );
    Ok(())
}

/// The least-squares gain `a` of `(d - mean d)` on `(y - mean y)` over the indices
/// `idx`, clamped to [0, 1]: how far the model's fluctuation shrunk alone fits.
fn shrink_gain(y: &[f64], d: &[f64], idx: &[usize]) -> f64 {
    let n = idx.len() as f64;
    let (my, md) = idx
        .iter()
        .fold((0.0, 0.0), |(a, b), &i| (a + y[i] / n, b + d[i] / n));
    let (syy, syd) = idx.iter().fold((0.0, 0.0), |(a, b), &i| {
        (a + (y[i] - my).powi(2), b + (y[i] - my) * (d[i] - md))
    });
    if syy > 0.0 {
        (syd / syy).clamp(0.0, 1.0)
    } else {
        1.0
    }
}

/// Pearson's correlation of the model and the measured signal over the whole record
/// (blind to gain and offset: what a change of shape, not of amplitude, raises).
fn correlation(y: &[f64], d: &[f64]) -> f64 {
    let n = y.len().min(d.len());
    let (my, md) = (
        y[..n].iter().sum::<f64>() / n as f64,
        d[..n].iter().sum::<f64>() / n as f64,
    );
    let (syy, sdd, syd) = (0..n).fold((0.0, 0.0, 0.0), |(a, b, e), i| {
        (
            a + (y[i] - my).powi(2),
            b + (d[i] - md).powi(2),
            e + (y[i] - my) * (d[i] - md),
        )
    });
    if syy > 0.0 && sdd > 0.0 {
        syd / (syy * sdd).sqrt()
    } else {
        0.0
    }
}
