//! Reduced vs full: the seed-004 pair with the thin-web driven gear as a full,
//! unreduced solid body (sparse factor-once Newmark with the low-rank mesh update)
//! and reduced by Guyan, Craig-Bampton with the 5, 10, 20, 40 lowest
//! fixed-interface modes, and Craig-Bampton with 10 or 20 modes chosen by
//! effective interface mass (`cb-eim:N`), on the same
//! windows of the run-up. Prints one table per window and writes
//! `out/reduced_vs_full/` (CSV of the table, mesh-force plot of the sweep).
//!
//!     cargo run --release --example reduced_vs_full
//!
//! `-- --quick`: the sweep window only, 1 ms long, Guyan, `cb:10` and `cb-eim:10`
//! (into `out/quick/reduced_vs_full/`).
//!
//! The full model takes ~45 ms per step here (24 000 DOF), so the five
//! 2000-step windows take about 12 minutes; the reduced models take milliseconds
//! per window (their set-up, mostly the fixed-interface eigenproblem, seconds).
#[path = "common/args.rs"]
mod args;
#[path = "common/machine.rs"]
mod machine;
use machine::*;

use gearflex::analysis::runup::{run_modal, RunOutput};
use gearflex::analysis::sparse_runup::run_sparse;
use gearflex::system::builder::GearSystem;
use gearflex::system::full_body::full_system;
use gearflex::system::model::{
    ModelFile, SEED004_FE_THIN_TOML, SEED004_FE_TVMS_LINE, SEED004_TVMS_LINE,
};
use std::fmt::Write as _;
use std::time::Instant;

struct Row {
    name: String,
    dofs: usize,
    setup_s: f64,
    per_step_s: f64,
    rss_mib: f64,
    out: RunOutput,
    freqs: Vec<f64>,
}

fn net(o: &RunOutput) -> Vec<f64> {
    o.drive_force_n[0]
        .iter()
        .zip(&o.coast_force_n[0])
        .map(|(d, c)| d - c)
        .collect()
}

/// RMS of the error relative to the full model's mean (static) level.
fn err_vs_mean(full: &[f64], red: &[f64]) -> f64 {
    let mean = full.iter().sum::<f64>() / full.len() as f64;
    let rms = (full
        .iter()
        .zip(red)
        .map(|(a, b)| (b - a).powi(2))
        .sum::<f64>()
        / full.len() as f64)
        .sqrt();
    rms / mean.abs()
}

/// (RMS error / RMS of the full model's dynamic part, peak error / peak dynamic part)
fn errors(full: &[f64], red: &[f64]) -> (f64, f64) {
    let mean = full.iter().sum::<f64>() / full.len() as f64;
    let dyn_rms = (full.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / full.len() as f64).sqrt();
    let dyn_pk = full.iter().map(|x| (x - mean).abs()).fold(0.0, f64::max);
    let e: Vec<f64> = full.iter().zip(red).map(|(a, b)| b - a).collect();
    let rms = (e.iter().map(|x| x * x).sum::<f64>() / e.len() as f64).sqrt();
    let pk = e.iter().map(|x| x.abs()).fold(0.0, f64::max);
    (rms / dyn_rms, pk / dyn_pk)
}

/// Share [%] of the error signal's power (mean removed) in the bands
/// 0-2, 2-4, 4-6, 6-8 and above 8 kHz (rustfft).
fn error_bands(e: &[f64], dt_s: f64) -> [f64; 5] {
    use rustfft::{num_complex::Complex, FftPlanner};
    let mean = e.iter().sum::<f64>() / e.len() as f64;
    let mut buf: Vec<Complex<f64>> = e.iter().map(|x| Complex::new(x - mean, 0.0)).collect();
    let n = buf.len();
    FftPlanner::new().plan_fft_forward(n).process(&mut buf);
    let mut bands = [0.0; 5];
    for (k, c) in buf.iter().enumerate().take(n / 2 + 1).skip(1) {
        let f_hz = k as f64 / (n as f64 * dt_s);
        bands[((f_hz / 2000.0) as usize).min(4)] += c.norm_sqr();
    }
    let total: f64 = bands.iter().sum();
    bands.map(|b| if total > 0.0 { 100.0 * b / total } else { 0.0 })
}

/// Lowest system modes of the full model compared with the nearest reduced ones.
const N_FREQ: usize = 24;

/// (max over the full model's lowest [`N_FREQ`] modes of the relative error of
/// the nearest reduced frequency, number of those modes with none within 1 %).
fn freq_errors(full: &[f64], red: &[f64]) -> (f64, usize) {
    let mut worst = 0.0f64;
    let mut missed = 0;
    for f in full {
        let e = red
            .iter()
            .map(|x| ((x - f) / f).abs())
            .fold(f64::INFINITY, f64::min);
        worst = worst.max(e);
        if e > 0.01 {
            missed += 1;
        }
    }
    (worst, missed)
}

fn df_max(o: &RunOutput) -> f64 {
    gearflex::signal::dynamic_factor::per_cycle(
        &o.mesh_position[0],
        &o.speed_rpm,
        &net(o),
        o.static_force_n[0],
    )
    .iter()
    .map(|c| c.dynamic_factor)
    .fold(0.0, f64::max)
}

fn main() -> Result<(), gearflex::error::Error> {
    let args = args::ExampleArgs::parse();
    let out_dir = &args.out_dir("reduced_vs_full");
    std::fs::create_dir_all(out_dir).map_err(|e| gearflex::error::Error::Io {
        path: out_dir.display().to_string(),
        source: e,
    })?;
    let mut windows = vec![
        ("steady 1000 rpm (mesh 317 Hz)", 1000.0, 1000.0),
        (
            "steady 2000 rpm (mesh 633 Hz, on the 636/651 Hz system modes)",
            2000.0,
            2000.0,
        ),
        ("steady 4000 rpm (mesh 1267 Hz)", 4000.0, 4000.0),
        ("steady 6000 rpm (mesh 1900 Hz)", 6000.0, 6000.0),
        (
            "sweep 7500 -> 8100 rpm (contact-loss resonance)",
            7500.0,
            8100.0,
        ),
    ];
    // the window's length [s]
    let duration = if args.quick { "0.001" } else { "0.02" };
    if args.quick {
        windows.retain(|w| w.1 != w.2);
    }
    // the two Craig-Bampton variants of the sweep plot and the time-step check
    let (cb, cb_eim) = if args.quick {
        ("cb:10", "cb-eim:10")
    } else {
        ("cb:20", "cb-eim:20")
    };
    let quick_methods = ["guyan", cb, cb_eim];
    let all_methods = [
        "guyan",
        "cb:5",
        "cb:10",
        "cb:20",
        "cb:40",
        "cb-eim:10",
        "cb-eim:20",
        "cb-eim:40",
    ];
    let methods: &[&str] = if args.quick {
        &quick_methods
    } else {
        &all_methods
    };
    let mut err_series: Vec<(String, Vec<(f64, f64)>)> = Vec::new();
    let mut csv = String::from("window,model,dofs,setup_s,time_per_step_s,peak_rss_mib,mesh_force_rms_err_vs_static,mesh_force_rms_err,mesh_force_peak_err,bearing_force_rms_err,bearing_force_peak_err,df_max,df_max_full,f1_hz,freq_err_max,freq_missed\n");
    for (wname, n0, n1) in windows {
        // Rayleigh beta 5e-6 s and the full pair table, the inputs the tables in
        // docs/reduced_vs_full.md were measured with: with the built-in model's own
        // (seed 004's) damping the run-up is chaotic (tests/sparse_runup.rs), and two
        // models compared step by step must be compared where round-off does not grow
        let text = SEED004_FE_THIN_TOML
            .replace("rayleigh_beta_s = 1.5e-8", "rayleigh_beta_s = 5e-6")
            .replace(SEED004_FE_TVMS_LINE, SEED004_TVMS_LINE)
            .replace("duration_s = 5.0", &format!("duration_s = {duration}"))
            .replace(
                "speed_start_rpm = 1000.0",
                &format!("speed_start_rpm = {n0:.1}"),
            )
            .replace(
                "speed_end_rpm = 10000.0",
                &format!("speed_end_rpm = {n1:.1}"),
            );
        let mut rows: Vec<Row> = Vec::new();
        let mut dt_sensitivity = f64::NAN;
        for &m in methods {
            let model = ModelFile::parse(
                &text.replace("method = \"guyan\"", &format!("method = \"{m}\"")),
                m,
            )?;
            let t = Instant::now();
            let sys = GearSystem::build(&model)?;
            let setup = t.elapsed().as_secs_f64();
            let (cfg, _) = gearflex::job::run_config(&model)?;
            let t = Instant::now();
            let out = run_modal(&sys, &cfg, None)?;
            let run = t.elapsed().as_secs_f64();
            let freqs = sys.natural_frequencies_hz()?;
            if m == cb_eim {
                // the time-step error of the shared scheme, for scale: the same
                // reduced model at dt/2, compared on the dt grid
                let mut half = cfg.clone();
                half.dt_s *= 0.5;
                let fine = net(&run_modal(&sys, &half, None)?);
                let coarse = net(&out);
                let fine_on_grid: Vec<f64> = (0..coarse.len()).map(|i| fine[2 * i]).collect();
                dt_sensitivity = err_vs_mean(&fine_on_grid, &coarse);
            }
            rows.push(Row {
                name: m.into(),
                dofs: sys.ndof(),
                setup_s: setup,
                per_step_s: run / cfg.steps() as f64,
                rss_mib: peak_rss_mib(),
                out,
                freqs,
            });
        }
        let model = ModelFile::parse(&text, "full")?;
        let t = Instant::now();
        let full = full_system(&model)?;
        let build = t.elapsed().as_secs_f64();
        let (cfg, _) = gearflex::job::run_config(&model)?;
        let (out, tm) = run_sparse(&full.system, &cfg)?;
        let freqs = full.system.natural_frequencies_hz(N_FREQ)?;
        let full_row = Row {
            name: "full".into(),
            dofs: full.system.ndof(),
            setup_s: build + tm.setup_s,
            per_step_s: tm.stepping_s / cfg.steps() as f64,
            rss_mib: peak_rss_mib(),
            out,
            freqs,
        };
        let f_full = net(&full_row.out);
        let b_full = &full_row.out.probes[1];
        let df_full = df_max(&full_row.out);
        println!("\n{wname}: {} steps of {} s", cfg.steps(), cfg.dt_s);
        println!("F/Fs: mesh-force RMS error / static force; F, B err: RMS and peak error / the full model's dynamic part (x - mean) of mesh force and B1,1 radial force; f err: worst relative error of the nearest reduced frequency over the full model's lowest {N_FREQ} system modes, miss: how many of those have none within 1 %");
        let header = format!(
            "{:<10} {:>6} {:>8} {:>10} {:>7} {:>7} {:>8} {:>8} {:>8} {:>8} {:>6} {:>7} {:>7} {:>4}",
            "model",
            "DOF",
            "setup s",
            "s/step",
            "RSS MiB",
            "F/Fs",
            "F rms",
            "F pk",
            "B rms",
            "B pk",
            "DF",
            "f1 Hz",
            "f err",
            "miss"
        );
        println!("{header}");
        let line = |r: &Row, es: f64, e: (f64, f64), eb: (f64, f64), fe: (f64, usize)| {
            format!(
                "{:<10} {:>6} {:>8.2} {:>10.3e} {:>7.0} {:>7.4} {:>8.4} {:>8.4} {:>8.4} {:>8.4} {:>6.3} {:>7.1} {:>7.4} {:>4}",
                r.name, r.dofs, r.setup_s, r.per_step_s, r.rss_mib, es, e.0, e.1, eb.0, eb.1,
                df_max(&r.out), r.freqs[0], fe.0, fe.1
            )
        };
        println!("{}", line(&full_row, 0.0, (0.0, 0.0), (0.0, 0.0), (0.0, 0)));
        let mut lowest = vec![];
        let mut eim = vec![];
        for r in &rows {
            let e = errors(&f_full, &net(&r.out));
            let es = err_vs_mean(&f_full, &net(&r.out));
            let eb = errors(b_full, &r.out.probes[1]);
            let fe = freq_errors(&full_row.freqs, &r.freqs);
            println!("{}", line(r, es, e, eb, fe));
            if let Some(k) = r.name.strip_prefix("cb-eim:") {
                eim.push((k.parse::<f64>().unwrap_or(0.0), 100.0 * es));
            } else {
                let k = r
                    .name
                    .strip_prefix("cb:")
                    .and_then(|x| x.parse::<f64>().ok())
                    .unwrap_or(0.0);
                lowest.push((k, 100.0 * es));
                if k == 0.0 {
                    eim.push((0.0, 100.0 * es));
                }
            }
            let _ = writeln!(
                csv,
                "\"{wname}\",{},{},{:.4},{:.4e},{:.0},{:.5},{:.5},{:.5},{:.5},{:.5},{:.4},{:.4},{:.2},{:.5},{}",
                r.name, r.dofs, r.setup_s, r.per_step_s, r.rss_mib, es, e.0, e.1, eb.0, eb.1,
                df_max(&r.out), df_full, r.freqs[0], fe.0, fe.1
            );
        }
        let _ = writeln!(
            csv,
            "\"{wname}\",full,{},{:.4},{:.4e},{:.0},0,0,0,0,0,{:.4},{:.4},{:.2},0,0",
            full_row.dofs,
            full_row.setup_s,
            full_row.per_step_s,
            full_row.rss_mib,
            df_full,
            df_full,
            full_row.freqs[0]
        );
        let short = wname.split(" (").next().unwrap_or(wname).to_string();
        err_series.push((format!("{short}, lowest modes"), lowest));
        err_series.push((format!("{short}, EIM-selected"), eim));
        for r in rows
            .iter()
            .filter(|r| r.name == "guyan" || r.name == cb_eim)
        {
            let e: Vec<f64> = net(&r.out)
                .iter()
                .zip(&f_full)
                .map(|(a, b)| a - b)
                .collect();
            let bands = error_bands(&e, cfg.dt_s);
            println!(
                "{} error power by band 0-2 / 2-4 / 4-6 / 6-8 / >8 kHz [%]: {:.1} / {:.1} / {:.1} / {:.1} / {:.1}",
                r.name, bands[0], bands[1], bands[2], bands[3], bands[4]
            );
        }
        println!("time-step error for scale: {cb_eim} at dt vs dt/2, RMS / static force = {dt_sensitivity:.4}");
        println!("per-step ratio full / guyan: {:.0}x; full model vs seed 004's ~7 s per time instant: {:.0}x faster", full_row.per_step_s / rows[0].per_step_s, 7.0 / full_row.per_step_s);
        if n0 != n1 {
            let t: Vec<f64> = full_row.out.time_s.clone();
            let by_name = |name: &str| {
                rows.iter()
                    .find(|r| r.name == name)
                    .map(|r| net(&r.out))
                    .expect("the method is in the list")
            };
            let g = by_name("guyan");
            let c20 = by_name(cb);
            let e20 = by_name(cb_eim);
            let n_modes = cb.trim_start_matches("cb:");
            let (label_lowest, label_eim) =
                (format!("CB {n_modes} lowest"), format!("CB {n_modes} EIM"));
            let p = out_dir.join("sweep_mesh_force.png");
            gearflex::signal::plot::line_plot(
                &p,
                &format!("Mesh force in the sweep window: full body vs Guyan vs CB {n_modes} (lowest, EIM) [potential-energy TVMS]"),
                "time [s]",
                "mesh force [N]",
                &[
                    gearflex::signal::plot::Series {
                        label: "full",
                        x: &t,
                        y: &f_full,
                    },
                    gearflex::signal::plot::Series {
                        label: "Guyan",
                        x: &t,
                        y: &g,
                    },
                    gearflex::signal::plot::Series {
                        label: &label_lowest,
                        x: &t,
                        y: &c20,
                    },
                    gearflex::signal::plot::Series {
                        label: &label_eim,
                        x: &t,
                        y: &e20,
                    },
                ],
            )?;
            println!("wrote {}", p.display());
        }
    }
    let p = out_dir.join("mesh_force_error_vs_modes.png");
    let ser: Vec<(&str, &[(f64, f64)])> = err_series
        .iter()
        .map(|(n, v)| (n.as_str(), v.as_slice()))
        .collect();
    gearflex::signal::plot::log_points_plot(
        &p,
        "Mesh-force RMS error vs the full body (0 = Guyan; thin: lowest modes, thick + dots: EIM-selected)",
        "fixed-interface modes",
        "RMS error / static mesh force [%]",
        &ser,
    )?;
    println!("wrote {}", p.display());
    let p = out_dir.join("table.csv");
    gearflex::io::write_text_atomic(&p, &csv)?;
    println!("wrote {}", p.display());
    Ok(())
}
