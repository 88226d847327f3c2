//! Writing an identify [`Report`]: `report.json`, a readable `report.md`, and plots
//! (measured against the model before and after, per channel; residual spectra before
//! and after with the lines the added effects explain marked). Every file is written
//! through a temporary name and renamed, so no partial file looks complete.

use super::Report;
use crate::error::{Error, Result};
use crate::io::{plot_atomic, write_atomic};
use crate::signal::plot::{line_plot, Series};
use crate::signal::spectrum::amplitude_spectrum;
use std::fmt::Write as _;
use std::path::Path;

/// Write `report` into `dir` (created if missing).
pub fn write_report(report: &Report, dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| Error::Io {
        path: dir.display().to_string(),
        source: e,
    })?;
    let json = serde_json::to_string_pretty(report)
        .map_err(|e| Error::param("report", format!("cannot serialise: {e}")))?;
    write_atomic(&dir.join("report.json"), |w| w.write_all(json.as_bytes()))?;
    let t = &report.series.time_s;
    let mut plots = Vec::new();
    for (c, ch) in report.channels.iter().enumerate() {
        // axis labels with the channel's unit, from its quantity (`torque:input` -> N m)
        let unit = crate::io::manifest::quantity_unit(ch).unwrap_or("-");
        let value_label = format!("{ch} [{unit}]");
        let amplitude_label = format!("amplitude [{unit}]");
        let file = format!("channel_{}.png", ch.replace(':', "_"));
        plot_atomic(&dir.join(&file), |p| {
            line_plot(
                p,
                &format!("{ch}: measured and model"),
                "time [s]",
                &value_label,
                &[
                    Series {
                        label: "measured",
                        x: t,
                        y: &report.series.measured[c],
                    },
                    Series {
                        label: "nominal model",
                        x: t,
                        y: &report.series.before[c],
                    },
                    Series {
                        label: "identified model",
                        x: t,
                        y: &report.series.after[c],
                    },
                ],
            )
        })?;
        let dt = t[1] - t[0];
        let res = |m: &[f64]| -> Vec<f64> {
            m.iter()
                .zip(&report.series.measured[c])
                .map(|(a, b)| a - b)
                .collect()
        };
        let (mut f0, mut a0) = amplitude_spectrum(&res(&report.series.before[c]), dt);
        let (mut f1, mut a1) = amplitude_spectrum(&res(&report.series.after[c]), dt);
        // show the band holding 99 % of the nominal residual's spectral energy, x 1.5
        let total: f64 = a0.iter().map(|a| a * a).sum();
        let mut acc = 0.0;
        let k99 = a0
            .iter()
            .position(|a| {
                acc += a * a;
                acc >= 0.99 * total
            })
            .unwrap_or(a0.len());
        let keep = ((k99 as f64 * 1.5) as usize).clamp(8.min(a0.len()), a0.len());
        for v in [&mut f0, &mut a0, &mut f1, &mut a1] {
            v.truncate(keep);
        }
        // the lines the effects explain, as vertical marks at the before amplitude
        let marks: Vec<(String, Vec<f64>, Vec<f64>)> = report
            .effects
            .iter()
            .flat_map(|e| e.explained_lines.iter().filter(|l| &l.channel == ch))
            .map(|l| {
                (
                    format!("explained: {:.2} Hz", l.frequency_hz),
                    vec![l.frequency_hz, l.frequency_hz],
                    vec![0.0, l.amplitude],
                )
            })
            .collect();
        let spec_file = format!("residual_spectrum_{}.png", ch.replace(':', "_"));
        plot_atomic(&dir.join(&spec_file), |p| {
            let mut series = vec![
                Series {
                    label: "residual, nominal",
                    x: &f0,
                    y: &a0,
                },
                Series {
                    label: "residual, identified",
                    x: &f1,
                    y: &a1,
                },
            ];
            for (label, x, y) in &marks {
                series.push(Series { label, x, y });
            }
            line_plot(
                p,
                &format!("{ch}: residual amplitude spectrum"),
                "frequency [Hz]",
                &amplitude_label,
                &series,
            )
        })?;
        plots.push((file, spec_file));
    }
    let md = markdown(report, &plots);
    write_atomic(&dir.join("report.md"), |w| w.write_all(md.as_bytes()))
}

fn markdown(r: &Report, plots: &[(String, String)]) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "# identify: `{}` on {}\n", r.model, r.data);
    let _ = writeln!(
        s,
        "{} simulations, {:.1} s wall.\n\n## Error before and after (NRMSE, % of the measured range)\n",
        r.simulations, r.wall_s
    );
    if let Some(st) = &r.step {
        let _ = writeln!(s, "Integration: {}.\n", st.summary());
    }
    let _ = writeln!(s, "Search stopped: {}.\n", r.stop_reason);
    let _ = writeln!(
        s,
        "| channel | nominal | identified | held out: nominal | held out: identified |\n|---|---|---|---|---|"
    );
    for ch in &r.channels {
        let _ = writeln!(
            s,
            "| {ch} | {:.3} | {:.3} | {:.3} | {:.3} |",
            r.nrmse_before[ch],
            r.nrmse_after[ch],
            r.nrmse_holdout_before[ch],
            r.nrmse_holdout_after[ch]
        );
    }
    if let Some(w) = &r.test_window {
        let _ = writeln!(
            s,
            "\nOn the record's test window, {:.3}-{:.3} s (`identify.test_fraction`), which no \
             decision saw:\n\n| channel | nominal | identified |\n|---|---|---|",
            w.from_s, w.to_s
        );
        for ch in &r.channels {
            let _ = writeln!(
                s,
                "| {ch} | {:.3} | {:.3} |",
                w.nrmse_before[ch], w.nrmse_after[ch]
            );
        }
    }
    let effect_table = |s: &mut String, list: &[super::FoundEffect]| {
        for e in list {
            let params: Vec<String> = e
                .parameters
                .iter()
                .map(|(k, v)| match e.sd.get(k) {
                    Some(sd) => format!("{k} = {v:.4e} (sd {sd:.2e})"),
                    None => format!("{k} = {v:.4e}"),
                })
                .collect();
            let _ = writeln!(
                s,
                "- **{}** at `{}`: {}; evidence: BIC gain {:.1}, held-out squared error {:+.1} %",
                e.kind.name(),
                e.location,
                params.join(", "),
                e.delta_bic,
                -100.0 * e.holdout_improvement
            );
            if !e.at_bound.is_empty() {
                let _ = writeln!(
                    s,
                    "  - **on the bound of its box:** {} (the data ask for a value the box excludes)",
                    e.at_bound.join(", ")
                );
            }
            for l in &e.explained_lines {
                let _ = writeln!(
                    s,
                    "  - explains the residual line at {:.2} Hz in {} ({})",
                    l.frequency_hz, l.channel, l.label
                );
            }
            for a in &e.alternatives {
                let _ = writeln!(
                    s,
                    "  - nearly as good: {} at `{}` {:?} (BIC gain {:.1}): the data hardly tell them apart",
                    a.effect.kind.name(),
                    a.effect.location,
                    a.effect.parameters,
                    a.delta_bic
                );
            }
        }
    };
    if !r.calibrated.is_empty() {
        let _ = writeln!(s, "\n## Calibrated equivalent parameters\n");
        effect_table(&mut s, &r.calibrated);
    }
    let _ = writeln!(s, "\n## Effects added\n");
    if r.effects.is_empty() {
        let _ = writeln!(s, "None: {}.", r.stop_reason);
    }
    effect_table(&mut s, &r.effects);
    let _ = writeln!(s, "\n## What stays unexplained\n");
    let _ = writeln!(
        s,
        "The identified model's strongest residual lines:\n\n| channel | line [Hz] | amplitude | above the floor | label | nearest natural frequency [Hz] | nearest order |\n|---|---|---|---|---|---|---|"
    );
    for u in &r.unexplained {
        let _ = writeln!(
            s,
            "| {} | {:.2} | {:.3e} | {:.0} x | {} | {} | {} |",
            u.line.channel,
            u.line.frequency_hz,
            u.line.amplitude,
            u.line.prominence,
            u.line.label,
            u.nearest_natural_hz
                .map_or("-".into(), |f| format!("{f:.2}")),
            u.nearest_order
                .as_ref()
                .map_or("-".into(), |(n, k)| format!("{k:.2} of {n}"))
        );
    }
    let _ = writeln!(s, "\n## Candidate rankings\n");
    for (i, round) in r.rounds.iter().enumerate() {
        let _ = writeln!(s, "Round {}:\n", i + 1);
        for c in round.iter().take(6) {
            let _ = writeln!(
                s,
                "- {} at `{}`: BIC gain {:.1}, held out {}",
                c.effect.kind.name(),
                c.effect.location,
                c.delta_bic,
                c.holdout_improvement
                    .map_or("not fitted fully".into(), |h| format!(
                        "squared error {:+.1} %",
                        -100.0 * h
                    ))
            );
        }
        if let Some(left) = r.not_screened.get(i).filter(|l| !l.is_empty()) {
            let _ = writeln!(s, "\nNot screened (the residual does not point at them):");
            for l in left {
                let _ = writeln!(s, "- {l}");
            }
        }
        let _ = writeln!(s);
    }
    if !r.damping_estimates.is_empty() {
        let _ = writeln!(
            s,
            "## Energy-balance estimates of a viscous loss (seed 000 Eqs. 2-7, mean-power form; the candidates' starts)\n"
        );
        for (j, c) in &r.damping_estimates {
            let _ = writeln!(s, "- {j}: {c:.4e} N m s/rad");
        }
        let _ = writeln!(s);
    }
    let _ = writeln!(s, "## Residual lines (nominal model)\n");
    for l in &r.lines_before {
        let _ = writeln!(
            s,
            "- {}: {:.2} Hz, {:.3e} ({:.0} x the median): {}",
            l.channel, l.frequency_hz, l.amplitude, l.prominence, l.label
        );
    }
    let _ = writeln!(s, "\n## Residual signatures (nominal -> identified)\n");
    for (a, b) in r.signatures_before.iter().zip(&r.signatures_after) {
        let _ = writeln!(
            s,
            "- {}: lag-1 autocorrelation {:.3} -> {:.3}; amplitude dependence {:.2} -> {:.2}{}",
            a.channel,
            a.autocorrelation,
            b.autocorrelation,
            a.amplitude_dependence,
            b.amplitude_dependence,
            match (a.reversal_delay_s, b.reversal_delay_s) {
                (Some(x), Some(y)) => format!("; delay at reversals {x:.2e} -> {y:.2e} s"),
                _ => String::new(),
            }
        );
    }
    let _ = writeln!(s, "\n## Plots\n");
    for (a, b) in plots {
        let _ = writeln!(s, "![{a}]({a})\n![{b}]({b})\n");
    }
    s
}
