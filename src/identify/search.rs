//! The closed loop itself: rounds of residual analysis, candidate screening, full fits,
//! acceptance and the joint refit (see the module doc of [`crate::identify`]).

use super::effects::{Effect, EffectKind};
use super::fitting::Bounds;
use super::problem::{ssr, Problem};
use super::{residual, CandidateScore, FoundEffect, Report, ReportSeries};
use crate::error::{Error, Result};
use crate::signal::bundle::Bundle;
use crate::torsional::TorsionalSpec;
use rayon::prelude::*;

/// Settings of a run (besides the model's `[identify]`).
#[derive(Debug, Clone, Default)]
pub struct IdentifySettings {
    /// Where the screened candidates of each round are reported.
    pub progress: crate::io::Reporter,
}

/// The full closed loop on a model and data (see the module doc).
pub fn identify(
    spec: &TorsionalSpec,
    data: &Bundle,
    settings: &IdentifySettings,
) -> Result<Report> {
    let wall = std::time::Instant::now();
    let mut pb = Problem::new(spec, data)?;
    let n_all = pb.data.time_s.len();
    let split = pb.hold[0];
    let kinds: Vec<EffectKind> = match &pb.config.kinds {
        Some(k) => k.clone(),
        None => EffectKind::DEFAULT.to_vec(),
    };

    // declared equivalent parameters
    // effects in the model with the bounds they were fitted in (kept, so that a
    // joint refit stays in the box the candidate was screened in)
    let mut accepted: Vec<Effect> = Vec::new();
    let mut accepted_boxes: Vec<Bounds> = Vec::new();
    let mut calibrated_effects: Vec<Effect> = Vec::new();
    let mut calibrated_boxes: Vec<Bounds> = Vec::new();
    let mut calibrated: Vec<FoundEffect> = Vec::new();
    if !pb.config.calibrate.is_empty() {
        let mut free = Vec::new();
        let mut boxes = Vec::new();
        for p in &pb.config.calibrate {
            let kind = p.kind;
            if matches!(kind, EffectKind::TorqueRipple | EffectKind::ExtraMode) {
                return Err(Error::param(
                    format!("identify.calibrate `{}` at `{}`", p.kind.name(), p.location),
                    "needs a frequency: leave ripples and modes to the search",
                ));
            }
            let b = pb.parameter_box(kind, &p.location, 0.0)?;
            free.push(Effect {
                kind,
                location: p.location.clone(),
                parameters: b.start.clone(),
            });
            boxes.push(b);
        }
        // one-parameter kinds start from their best grid point (the others held at
        // their starts), as the search's candidates do; then all together by LM
        for i in 0..free.len() {
            if boxes[i].grid.is_empty() {
                continue;
            }
            let others: Vec<Effect> = free
                .iter()
                .enumerate()
                .filter(|(k, _)| *k != i)
                .map(|(_, e)| e.clone())
                .collect();
            let coarse = boxes[i]
                .grid
                .iter()
                .chain(&boxes[i].start)
                .filter_map(|v| {
                    let trial = Effect {
                        parameters: vec![*v],
                        ..free[i].clone()
                    };
                    let mut with = others.clone();
                    with.push(trial.clone());
                    pb.train_cost(&with).map(|c| (trial, c))
                })
                .min_by(|a, b| a.1.total_cmp(&b.1));
            if let Some((best, _)) = coarse {
                free[i] = pb.refine_on_grids(&others, &best, &boxes[i], 2);
            }
        }
        let (mut fitted, mut fit) = pb.fit(&[], &free, &boxes, 20)?;
        // the step checked again against the residual the fit leaves (refitted from
        // where the parameters are at each finer step)
        let refit = |p: &Problem, start: &[Effect]| p.fit(&[], start, &boxes, 20);
        if let Some(r) = super::step::after_fit(&mut pb, &fitted, refit)? {
            (fitted, fit) = r;
        }
        let mut k = 0;
        for (e, b) in fitted.iter().zip(&boxes) {
            let n = e.parameters.len();
            let mut f = found(e, &fit.sd[k..k + n], 0.0, 0.0, vec![]);
            f.at_bound = b.at_bound(&e.parameters, e.kind.parameter_names());
            calibrated.push(f);
            k += n;
        }
        calibrated_effects = fitted;
        calibrated_boxes = boxes;
    }
    // nominal (at the step the calibration settled on)
    let sim0 = pb.simulate(&[])?;
    let nrmse_before = pb.nrmse(&sim0, 0, n_all);
    let nrmse_holdout_before = pb.nrmse(&sim0, split, pb.seen);
    let analyse = |sim: &[Vec<f64>],
                   effects: &[Effect]|
     -> Result<(
        Vec<residual::ResidualLine>,
        Vec<residual::Signature>,
        Vec<residual::Unexplained>,
    )> {
        let model = pb.model_with(effects)?;
        let mean_speed = |name: &str| -> Option<f64> {
            let c = pb
                .config
                .outputs
                .iter()
                .position(|o| o == &format!("speed:{name}"))?;
            Some(pb.measured[c][..split].iter().sum::<f64>() / split as f64)
        };
        let kin = residual::Kinematics::new(&model, &mean_speed);
        let res: Vec<Vec<f64>> = (0..sim.len())
            .map(|c| (0..split).map(|i| sim[c][i] - pb.measured[c][i]).collect())
            .collect();
        let mut lines = residual::residual_lines(&pb.config.outputs, &res, pb.dt_s, &kin, 4, 0.5);
        let df = 1.0 / pb.data.time_s[split - 1];
        for l in &mut lines {
            let tol = (2.0 * df).max(0.02 * l.frequency_hz);
            if let Some(f) = pb
                .input_lines_hz
                .iter()
                .find(|f| (*f - l.frequency_hz).abs() <= tol)
            {
                l.label = format!("input line {f:.2} Hz ({})", l.label);
            }
        }
        let sigs = (0..sim.len())
            .map(|c| {
                residual::signature(
                    &pb.config.outputs[c],
                    &pb.data.time_s[..split],
                    &sim[c][..split],
                    &pb.measured[c][..split],
                )
            })
            .collect();
        let unexplained = residual::unexplained(&lines, &kin);
        Ok((lines, sigs, unexplained))
    };
    let (lines_before, signatures_before, _) = analyse(&sim0, &[])?;

    let mut current = pb.simulate(&calibrated_effects)?;
    let mut rounds = Vec::new();
    let mut found_effects: Vec<FoundEffect> = Vec::new();
    let n_res = (pb.train.len() * pb.config.outputs.len()) as f64;
    let mut predictability: Vec<[f64; 2]> = Vec::new();
    let mut not_screened: Vec<Vec<String>> = Vec::new();
    let mut stop_reason = format!("max_effects ({}) reached", pb.config.max_effects);
    for _round in 0..pb.config.max_effects {
        let base: Vec<Effect> = calibrated_effects
            .iter()
            .chain(&accepted)
            .cloned()
            .collect();
        let r_train = pb.residuals(&current, &pb.train);
        let r_hold = pb.residuals(&current, &pb.hold);
        let (ssr0, hold0) = (ssr(&r_train), ssr(&r_hold));
        // the model's own predictability: the same model at half the step
        let half = pb.simulate_at_step(&base, 0.5 * pb.step_s)?;
        let change = |other: &[Vec<f64>]| {
            ssr(&r_train
                .iter()
                .zip(pb.residuals(other, &pb.train))
                .map(|(a, b)| a - b)
                .collect::<Vec<_>>())
        };
        let floor_step = change(&half);
        // and its reduction: Guyan-reduced FE bodies against their Craig-Bampton
        // reduction with BODY_CHECK_MODES modes (the reduction's error is as
        // deterministic as the step's, and a parameter that absorbs it is no effect)
        let floor_body = match pb.simulate_with_body_modes(&base, BODY_CHECK_MODES)? {
            Some(finer) => change(&finer),
            None => 0.0,
        };
        let per = |x: f64| (x / r_train.len() as f64).sqrt();
        let (rms_res, rms_floor) = (per(ssr0), per(floor_step + floor_body));
        predictability.push([rms_res, rms_floor]);
        if rms_res < PREDICTABILITY_FACTOR * rms_floor {
            stop_reason = format!(
                "the residual (rms {rms_res:.3e} of the channels' sd) is within \
                 {PREDICTABILITY_FACTOR} x the model's own unpredictability (rms {rms_floor:.3e}: the \
                 change of its outputs when the step is halved, {:.3e}{}): what is left cannot be \
                 matched sample by sample (a chaotic response such as a rattling backlash, \
                 integration or reduction error), so no further effect is tried",
                per(floor_step),
                if floor_body > 0.0 {
                    format!(
                        ", and when its Guyan-reduced FE bodies get {BODY_CHECK_MODES} \
                         fixed-interface modes, {:.3e}",
                        per(floor_body)
                    )
                } else {
                    String::new()
                }
            );
            break;
        }
        let hold0_rescaled = pb.rescaled_holdout_ssr(&current);
        let (lines, _, _) = analyse(&current, &base)?;
        // candidates
        let mut cands: Vec<(Effect, Bounds)> = Vec::new();
        let mut ripple_f: Vec<f64> = Vec::new();
        let mut by_prominence = lines.clone();
        by_prominence.sort_by(|a, b| b.prominence.total_cmp(&a.prominence));
        // torque ripples at the strongest lines that neither the kinematics nor the
        // inputs explain
        let df_train = 1.0 / pb.data.time_s[pb.train_len() - 1].max(1e-9);
        for l in by_prominence
            .iter()
            .filter(|l| l.label == "fixed line")
            .filter(|l| l.frequency_hz >= super::problem::MIN_RIPPLE_PERIODS * df_train)
        {
            if ripple_f.iter().all(|f| (f - l.frequency_hz).abs() > 0.5) && ripple_f.len() < 2 {
                ripple_f.push(l.frequency_hz);
            }
        }
        // the default catalogue screens the added mode, whose scan costs 42
        // simulations per inertia, only when a residual line that no rotation or mesh
        // order explains stands GATE_PROMINENCE x above its spectrum's median
        // (EffectKind::gated)
        let gating = pb.config.kinds.is_none();
        let unexplained_line = lines.iter().any(|l| {
            l.prominence >= GATE_PROMINENCE
                && (l.label == "fixed line" || l.label.starts_with("natural frequency"))
        });
        let mut not_screened_round: Vec<String> = Vec::new();
        for kind in &kinds {
            let locations: Vec<(String, f64)> = super::places::places(&pb, *kind, &ripple_f);
            let locations: Vec<(String, f64)> = if gating && kind.gated() && !unexplained_line {
                for (loc, _) in locations {
                    not_screened_round.push(format!(
                        "{} at {loc}: no residual line away from the rotation and mesh orders stands {GATE_PROMINENCE} x above its spectrum's median",
                        kind.name()
                    ));
                }
                Vec::new()
            } else {
                locations
            };
            for (loc, f) in locations {
                // an effect already in at the same place is not a new candidate
                if base.iter().any(|e| {
                    e.kind == *kind && e.location == loc && *kind != EffectKind::TorqueRipple
                }) {
                    continue;
                }
                let b = pb.parameter_box(*kind, &loc, f)?;
                cands.push((
                    Effect {
                        kind: *kind,
                        location: loc,
                        parameters: b.start.clone(),
                    },
                    b,
                ));
            }
        }
        not_screened.push(not_screened_round);
        settings.progress.stage(
            &format!("round {}", rounds.len() + 1),
            cands.len() as u64,
            "candidates",
        );
        // screening: one-parameter effects on their grid, torque ripples (linear in
        // their amplitudes) by two Levenberg-Marquardt iterations
        let mut screened: Vec<(Effect, Bounds, f64)> = cands
            .par_iter()
            .filter_map(|(e, b)| {
                let out = if b.grid.is_empty() {
                    // a scanned parameter starts from its best scan value
                    let start = b
                        .scan
                        .par_iter()
                        .filter_map(|v| {
                            let trial = Effect {
                                parameters: v.clone(),
                                ..e.clone()
                            };
                            let mut with = base.clone();
                            with.push(trial.clone());
                            pb.train_cost(&with).map(|c| (trial, c))
                        })
                        .min_by(|a, b| a.1.total_cmp(&b.1))
                        .map_or_else(|| e.clone(), |(t, _)| t);
                    pb.fit(
                        &base,
                        std::slice::from_ref(&start),
                        std::slice::from_ref(b),
                        2,
                    )
                    .ok()
                    .map(|(fe, fit)| (fe[0].clone(), fit.cost))
                } else {
                    b.grid
                        .par_iter()
                        .filter_map(|v| {
                            let trial = Effect {
                                parameters: vec![*v],
                                ..e.clone()
                            };
                            let mut with = base.clone();
                            with.push(trial.clone());
                            pb.train_cost(&with).map(|c| (trial, c))
                        })
                        .min_by(|a, b| a.1.total_cmp(&b.1))
                };
                settings.progress.inc();
                out.map(|(fe, cost)| (fe, b.clone(), cost))
            })
            .collect();
        settings.progress.finish();
        screened.sort_by(|a, b| a.2.total_cmp(&b.2));
        // full fits in the screening's order, a batch at a time, until a batch holds a
        // candidate that passes the acceptance tests (issue 20 item 2: a correct
        // candidate ranked fourth is fitted when the three before it fail)
        let full_fit = |(e, b, _): &(Effect, Bounds, f64)| -> Option<CandidateScore> {
            // one-parameter effects: two finer grids around the best point first
            // (a rattling model's cost is rough in its backlash or friction, and
            // Levenberg-Marquardt alone stalls in the nearest dip), then the
            // Levenberg-Marquardt polish
            let e = if b.grid.is_empty() {
                e.clone()
            } else {
                pb.refine_on_grids(&base, e, b, 2)
            };
            let (fe, fit) = pb
                .fit(&base, std::slice::from_ref(&e), std::slice::from_ref(b), 15)
                .ok()?;
            let mut with = base.clone();
            with.push(fe[0].clone());
            let sim = pb.simulate(&with).ok()?;
            let h1 = ssr(&pb.residuals(&sim, &pb.hold));
            let k = fe[0].parameters.len() as f64;
            let dbic = n_res * (ssr0 / (2.0 * fit.cost).max(1e-300)).ln() - k * n_res.ln();
            // the same with the residuals' effective count after the fit
            let n_eff = pb.effective_samples(&sim).max(1.0);
            let dbic_eff = n_eff * (ssr0 / (2.0 * fit.cost).max(1e-300)).ln() - k * n_eff.ln();
            Some(CandidateScore {
                effect: fe[0].clone(),
                cost: fit.cost,
                delta_bic: dbic,
                holdout_improvement: Some(1.0 - h1 / hold0.max(1e-300)),
                holdout_over_rescaled: Some(1.0 - h1 / hold0_rescaled.max(1e-300)),
                effective_samples: Some(n_eff),
                delta_bic_effective: Some(dbic_eff),
                at_bound: b.at_bound(&fe[0].parameters, fe[0].kind.parameter_names()),
                bounds: b.clone(),
                sd: fit.sd.clone(),
            })
        };
        let passes = |s: &CandidateScore| {
            s.delta_bic > ACCEPT_DELTA_BIC
                && s.at_bound.is_empty()
                && s.delta_bic_effective.unwrap_or(0.0) > ACCEPT_DELTA_BIC
                && s.holdout_improvement.unwrap_or(0.0) >= pb.config.min_holdout_improvement
                && s.holdout_over_rescaled.unwrap_or(0.0) >= pb.config.min_holdout_improvement
        };
        let screened_dbic: Vec<f64> = screened
            .iter()
            .map(|(e, _, cost)| {
                n_res * (ssr0 / (2.0 * cost).max(1e-300)).ln()
                    - e.parameters.len() as f64 * n_res.ln()
            })
            .collect();
        let mut fitted = vec![false; screened.len()];
        let mut scores: Vec<CandidateScore> = Vec::new();
        for batch in full_fit_batches(&screened_dbic, FULL_FIT_BATCH, ACCEPT_DELTA_BIC) {
            let batch_scores: Vec<CandidateScore> = batch
                .par_iter()
                .filter_map(|&i| full_fit(&screened[i]))
                .collect();
            for &i in &batch {
                fitted[i] = true;
            }
            // (a candidate whose full fit fails, a simulation failing on the way, is
            // left out of the round's scores)
            let done = batch_scores.iter().any(passes);
            scores.extend(batch_scores);
            if done {
                break;
            }
        }
        // the other places of the best passing kind compete on full fits too: the
        // screening grid's error is alike at every place of a kind, so it cannot order
        // the places (measured: a 0.2 N m friction at the flywheel screened fourth,
        // behind a friction at the pinion that passed in the first batch; fitted fully,
        // the flywheel's explains the test window 3-10 x better)
        let best_kind = scores
            .iter()
            .filter(|s| passes(s))
            .max_by(|a, b| a.delta_bic.total_cmp(&b.delta_bic))
            .map(|s| s.effect.kind);
        if let Some(kind) = best_kind {
            let places: Vec<usize> = (0..screened.len())
                .filter(|&i| {
                    !fitted[i] && screened[i].0.kind == kind && screened_dbic[i] > ACCEPT_DELTA_BIC
                })
                .collect();
            let more: Vec<CandidateScore> = places
                .par_iter()
                .filter_map(|&i| full_fit(&screened[i]))
                .collect();
            for &i in &places {
                fitted[i] = true;
            }
            scores.extend(more);
        }
        scores.sort_by(|a, b| b.delta_bic.total_cmp(&a.delta_bic));
        for (i, (e, b, cost)) in screened.iter().enumerate() {
            if fitted[i] {
                continue;
            }
            scores.push(CandidateScore {
                effect: e.clone(),
                cost: *cost,
                delta_bic: screened_dbic[i],
                holdout_improvement: None,
                holdout_over_rescaled: None,
                effective_samples: None,
                delta_bic_effective: None,
                at_bound: vec![],
                bounds: b.clone(),
                sd: vec![],
            });
        }
        let best = scores.iter().find(|s| passes(s)).cloned();
        rounds.push(scores);
        let Some(best) = best else {
            stop_reason = "no candidate passed the acceptance tests".into();
            break;
        };
        let best_box = best.bounds.clone();
        // refit everything found so far with the new effect (the calibrated
        // parameters too), each in its own box, then keep the refit values
        let mut free: Vec<Effect> = calibrated_effects.clone();
        free.extend(accepted.iter().cloned());
        free.push(best.effect.clone());
        let mut boxes: Vec<Bounds> = calibrated_boxes.clone();
        boxes.extend(accepted_boxes.iter().cloned());
        boxes.push(best_box.clone());
        // (if the joint refit fails, a simulation or a subproblem failing on the way,
        // the effects keep their one-by-one values and the new one its own fit's
        // standard deviations: nothing is repeated)
        let (refit, sd) = match pb.fit(&[], &free, &boxes, 10) {
            Ok((refit, fit)) => {
                let offset: usize = refit[..refit.len() - 1]
                    .iter()
                    .map(|e| e.parameters.len())
                    .sum();
                let k = refit.last().map_or(0, |e| e.parameters.len());
                let sd = fit.sd[offset..offset + k].to_vec();
                (refit, sd)
            }
            Err(_) => (free, best.sd.clone()),
        };
        accepted_boxes.push(best_box);
        let nc = calibrated_effects.len();
        calibrated_effects = refit[..nc].to_vec();
        accepted = refit[nc..].to_vec();
        let new = refit.last().unwrap();
        let explained: Vec<residual::ResidualLine> = lines
            .iter()
            .filter(|l| match new.kind {
                // a gear's run-out or defect acts at its rotation orders
                EffectKind::Eccentricity | EffectKind::ToothDefect => {
                    l.label.starts_with("order ")
                        && l.label.contains(&format!(" of {} (", new.location))
                }
                _ => new
                    .frequency_hz()
                    .is_some_and(|f| (l.frequency_hz - f).abs() < (0.02 * f).max(1.0)),
            })
            .cloned()
            .collect();
        let mut f = found(
            new,
            &sd,
            best.delta_bic,
            best.holdout_improvement.unwrap_or(0.0),
            explained,
        );
        f.alternatives = rounds
            .last()
            .into_iter()
            .flatten()
            .filter(|c| {
                c.effect != best.effect
                    && c.holdout_improvement.is_some()
                    && c.delta_bic > 0.99 * best.delta_bic
            })
            .cloned()
            .collect();
        found_effects.push(f);
        // the refit values of earlier effects replace theirs
        for (f, e) in found_effects.iter_mut().zip(&accepted) {
            f.parameters = e.named_parameters().into_iter().collect();
        }
        for (c, e) in calibrated.iter_mut().zip(&calibrated_effects) {
            c.parameters = e.named_parameters().into_iter().collect();
        }
        current = pb.simulate(
            &calibrated_effects
                .iter()
                .chain(&accepted)
                .cloned()
                .collect::<Vec<_>>(),
        )?;
    }
    let all: Vec<Effect> = calibrated_effects
        .iter()
        .chain(&accepted)
        .cloned()
        .collect();
    let (lines_after, signatures_after, unexplained) = analyse(&current, &all)?;
    Ok(Report {
        model: spec.name.clone(),
        data: data.source.clone(),
        channels: pb.config.outputs.clone(),
        nrmse_before,
        nrmse_after: pb.nrmse(&current, 0, n_all),
        nrmse_holdout_before,
        nrmse_holdout_after: pb.nrmse(&current, split, pb.seen),
        test_window: (pb.seen < n_all).then(|| super::TestWindow {
            from_s: pb.data.time_s[pb.seen],
            to_s: pb.data.time_s[n_all - 1],
            nrmse_before: pb.nrmse(&sim0, pb.seen, n_all),
            nrmse_after: pb.nrmse(&current, pb.seen, n_all),
        }),
        calibrated,
        effects: found_effects,
        rounds,
        not_screened,
        lines_before,
        lines_after,
        signatures_before,
        signatures_after,
        damping_estimates: pb.damping_estimates.clone(),
        step: pb.step.clone(),
        unexplained,
        predictability,
        stop_reason,
        simulations: pb.simulations(),
        wall_s: wall.elapsed().as_secs_f64(),
        tests: Vec::new(),
        series: ReportSeries {
            time_s: pb.data.time_s.clone(),
            measured: pb.measured.clone(),
            before: sim0,
            after: current,
        },
    })
}

/// A round's search stops when the residual's rms is below this many times the
/// model's own unpredictability (its outputs' change when the step is halved): for a
/// chaotic response, two runs of the same model at two steps differ as much as the
/// model and the data do, each a realisation of the same statistics (measured on
/// the backlash case of `tests/identify.rs` with the verified step: residual
/// 0.05-0.10 of the sd, halving change 0.05-0.07), so an effect fitted there takes up
/// chaos; the factor 2 leaves room for the scatter of both estimates.
const PREDICTABILITY_FACTOR: f64 = 2.0;

/// Fixed-interface modes given to a model's Guyan-reduced FE bodies for the
/// reduction part of its own unpredictability (search step 5): what a Guyan body
/// leaves out of the structure's response in the data's band.
const BODY_CHECK_MODES: usize = 20;

/// How far above the median of its residual spectrum a line must stand for the
/// default catalogue to screen the added mode ([`EffectKind::gated`]). The top line of
/// white noise's amplitude spectrum stands about `sqrt(ln N / ln 2)` above the median
/// (3.6 for 10 000 bins): 10 is a line, not the floor.
pub const GATE_PROMINENCE: f64 = 10.0;

/// Candidates fitted fully at a time (after the screening; two cores each fit one).
const FULL_FIT_BATCH: usize = 3;

/// The BIC gain an effect needs to be accepted (on the raw and on the effective
/// sample count): 10, "very strong" evidence on Kass and Raftery's scale.
const ACCEPT_DELTA_BIC: f64 = 10.0;

/// The order of the full fits: batches of `batch` candidate indices. The first batch
/// is the screening's best `batch` whatever their gain; later batches hold only
/// candidates whose screening alone already gains more than `min_delta_bic` (a full
/// fit starts from the screening's best point and only lowers the cost further), in
/// the screening's order. The caller stops at the first batch with an accepted
/// candidate, so the count of full fits follows the data, not a fixed cut-off.
pub(crate) fn full_fit_batches(
    screened_delta_bic: &[f64],
    batch: usize,
    min_delta_bic: f64,
) -> Vec<Vec<usize>> {
    let batch = batch.max(1);
    let n = screened_delta_bic.len();
    let mut out: Vec<Vec<usize>> = vec![(0..n.min(batch)).collect()];
    let rest: Vec<usize> = (n.min(batch)..n)
        .filter(|&i| screened_delta_bic[i] > min_delta_bic)
        .collect();
    out.extend(rest.chunks(batch).map(<[usize]>::to_vec));
    out.retain(|b| !b.is_empty());
    out
}

fn found(
    e: &Effect,
    sd: &[f64],
    delta_bic: f64,
    hold: f64,
    lines: Vec<residual::ResidualLine>,
) -> FoundEffect {
    let names = e.named_parameters();
    FoundEffect {
        kind: e.kind,
        location: e.location.clone(),
        parameters: names.iter().cloned().collect(),
        sd: e
            .kind
            .parameter_names()
            .iter()
            .zip(sd)
            .map(|(n, s)| (n.to_string(), *s))
            .collect(),
        delta_bic,
        holdout_improvement: hold,
        explained_lines: lines,
        at_bound: vec![],
        alternatives: vec![],
    }
}

#[cfg(test)]
mod tests {
    use super::full_fit_batches;

    #[test]
    fn full_fits_go_past_the_first_batch_only_for_significant_screening_gains() {
        // the screening's order: gains 80, 40, 30 (first batch, fitted whatever
        // they gain), then 25 and 12 (significant), 3 (not), 11 (significant, after
        // a weak one: the screening's order is by cost, and the penalty depends on
        // the parameter count)
        let dbic = [80.0, 40.0, 30.0, 25.0, 12.0, 3.0, 11.0];
        assert_eq!(
            full_fit_batches(&dbic, 3, 10.0),
            vec![vec![0, 1, 2], vec![3, 4, 6]]
        );
        assert_eq!(
            full_fit_batches(&dbic, 2, 10.0),
            vec![vec![0, 1], vec![2, 3], vec![4, 6]]
        );
        // a weak round: only the first batch
        assert_eq!(
            full_fit_batches(&[5.0, 4.0, 3.0, 2.0], 3, 10.0),
            vec![vec![0, 1, 2]]
        );
        // fewer candidates than a batch, and none
        assert_eq!(full_fit_batches(&[50.0], 3, 10.0), vec![vec![0]]);
        assert!(full_fit_batches(&[], 3, 10.0).is_empty());
    }
}
