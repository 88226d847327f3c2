//! Seed 000's shearer test rig: a DTC induction motor, two parallel stages, a
//! planetary stage and a 30 kg m^2 flywheel, under a shock load (window 0.9-3.4 s) and
//! a step load (0.5-6 s), as in seed 000 section 4. Prints the paper's observations
//! beside our numbers: stator RMS current and its delay, the input torques of the two
//! reducers, their spectra, the energy-based equivalent damping of Eq. 7, the DTC
//! torque ripple, the natural frequencies. Writes `out/seed000/`.
//!
//! Run: `cargo run --release --example seed000_shearer [model.toml]`
//! (default `models/seed000_shearer.toml`; its header lists every assumption);
//! `--quick` runs the shock case to 2.0 s only, into `out/quick/seed000/`.

#[path = "common/args.rs"]
mod args;

use gearflex::signal::plot::{line_plot, Series};
use gearflex::signal::spectrum::{amplitude_near, amplitude_spectrum, peaks};
use gearflex::torsional::equivalent_damping::energy_equivalent_damping;
use gearflex::torsional::load::LoadSpec;
use gearflex::torsional::sim::{simulate, SimResult, SimSettings};
use gearflex::torsional::{TorsionalModel, TorsionalSpec};
use std::path::PathBuf;

const DT: f64 = 1e-4;

fn window<'a>(r: &'a SimResult, name: &str, a: f64, b: f64) -> Vec<f64> {
    let c = r.column(name).expect("channel");
    r.time_s
        .iter()
        .zip(c)
        .filter(|(t, _)| **t >= a && **t < b)
        .map(|(_, v)| *v)
        .collect()
}

fn mean(x: &[f64]) -> f64 {
    x.iter().sum::<f64>() / x.len() as f64
}

fn moving_average(x: &[f64], n: usize) -> Vec<f64> {
    let mut out = vec![0.0; x.len()];
    let mut s = 0.0;
    for i in 0..x.len() {
        s += x[i];
        if i >= n {
            s -= x[i - n];
        }
        out[i] = s / (i + 1).min(n) as f64;
    }
    out
}

fn main() -> gearflex::error::Result<()> {
    let args = args::ExampleArgs::parse();
    let path = args.nth(0).map(PathBuf::from).unwrap_or_else(|| {
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("models/seed000_shearer.toml")
    });
    let shock = TorsionalSpec::load(&path)?;
    let out = args.out_dir("seed000");
    std::fs::create_dir_all(&out).map_err(|e| gearflex::error::Error::Io {
        path: out.display().to_string(),
        source: e,
    })?;
    // the step variant: the shock pulse replaced by a step of -1500 N m at 2.5 s
    let mut step = shock.clone();
    step.name = format!("{}_step", shock.name);
    step.loads.retain(|l| !matches!(l, LoadSpec::Pulse { .. }));
    step.loads.push(LoadSpec::Step {
        inertia: "flywheel".into(),
        before_nm: 0.0,
        after_nm: -1500.0,
        at_s: 2.5,
        rise_s: 0.0,
    });

    let modes = TorsionalModel::new(&shock)?.modes()?.0;
    let elastic: Vec<f64> = modes.iter().copied().filter(|f| *f > 1.0).take(6).collect();
    println!(
        "natural frequencies (meshes at mean stiffness) [Hz]: {}",
        elastic
            .iter()
            .map(|f| format!("{f:.1}"))
            .collect::<Vec<_>>()
            .join(", ")
    );

    let cases = if args.quick {
        // through the shock's peak (1.75 s) and 0.25 s after it
        vec![(&shock, 2.0, (0.9, 2.0), (1.8, 2.0), "shock")]
    } else {
        vec![
            (&shock, 3.5, (0.9, 3.4), (2.4, 3.4), "shock"),
            (&step, 6.0, (0.5, 6.0), (3.0, 6.0), "step"),
        ]
    };
    for (spec, duration, win, stable, what) in cases {
        let mut settings = SimSettings::dopri(duration, DT, 1e-8);
        settings.progress = gearflex::io::Reporter::terminal();
        let wall = std::time::Instant::now();
        let r = simulate(spec, &settings)?;
        let wall = wall.elapsed().as_secs_f64();
        println!("\n== {what} load: {duration} s simulated in {wall:.2} s ({} steps, {} rejected, {} DTC vector changes)", r.stats.accepted, r.stats.rejected, r.switchings.first().map_or(0, |s| s.1));
        // stator current, 20 Hz-ish smoothing (50 ms moving average) as the paper filters
        let cur = r.column("current:dtc")?;
        let smooth = moving_average(cur, (0.05 / DT) as usize);
        let at = |t: f64| smooth[((t / DT).round() as usize).min(smooth.len() - 1)];
        let (t_ev, t_peak_load) = if what == "shock" {
            (1.5, 1.75)
        } else {
            (2.5, 2.5)
        };
        let before = at(t_ev - 0.05);
        let (mut t_peak, mut peak) = (0.0, f64::MIN);
        for (k, &t) in r.time_s.iter().enumerate() {
            if t > t_ev && t < t_ev + 1.0 && smooth[k] > peak {
                peak = smooth[k];
                t_peak = t;
            }
        }
        println!("stator RMS current (50 ms average): {before:.1} A before, {peak:.1} A at its maximum, {:.3} s after the load's {}", t_peak - t_peak_load, if what == "shock" { "peak" } else { "step" });
        println!("  paper: rises with the load 'with a little delay'; simulation a little above the test");
        let w = (win.0, win.1);
        for (name, label) in [
            ("torque:motor_g1", "parallel reducer input"),
            ("torque:g4_sun", "planetary reducer input"),
        ] {
            let x = window(&r, name, w.0, w.1);
            let m = mean(&x);
            let sd = (x.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / x.len() as f64).sqrt();
            let s = window(&r, name, stable.0, stable.1);
            let (f, a) = amplitude_spectrum(&s, DT);
            let top = peaks(&f, &a, 8, 2.0, 3.0);
            let g3 = mean(&window(&r, "speed:g3", stable.0, stable.1));
            let f_mesh2 = g3 * 19.0 / std::f64::consts::TAU;
            println!(
                "{label} torque, {}-{} s: mean {m:.1} N m, sd {sd:.2} N m",
                w.0, w.1
            );
            println!(
                "  spectrum {}-{} s, largest lines [Hz (N m)]: {}",
                stable.0,
                stable.1,
                top.iter()
                    .map(|(f, a)| format!("{f:.1} ({a:.3})"))
                    .collect::<Vec<_>>()
                    .join(", ")
            );
            println!(
                "  at the paper's lines: 9.9 Hz {:.3}, 48.3 Hz {:.3}, 30 Hz {:.3} (our first mode {:.1} Hz: {:.3}), stage-2 mesh {:.1} Hz {:.3} (paper 188.7 Hz)",
                amplitude_near(&f, &a, 9.9, 0.5),
                amplitude_near(&f, &a, 48.3, 0.5),
                amplitude_near(&f, &a, 30.0, 0.5),
                elastic[0],
                amplitude_near(&f, &a, elastic[0], 0.5),
                f_mesh2,
                amplitude_near(&f, &a, f_mesh2, 1.0)
            );
        }
        // Eq. 7 on our simulated torques and speeds
        let (a, b) = stable;
        let c_par = energy_equivalent_damping(
            &window(&r, "torque:motor_g1", a, b),
            &window(&r, "speed:g1", a, b),
            &window(&r, "torque:g4_sun", a, b),
            &window(&r, "speed:g4", a, b),
            None,
        )?;
        let c_pl = energy_equivalent_damping(
            &window(&r, "torque:g4_sun", a, b),
            &window(&r, "speed:sun", a, b),
            &window(&r, "torque:carrier_flywheel", a, b),
            &window(&r, "speed:carrier", a, b),
            None,
        )?;
        println!("Eq. 7 equivalent damping from our signals: parallel reducer {c_par:.3} N m s/rad (model c_tm1 0.996), planetary {c_pl:.3} N m s/rad (model c_t4p 21.1)");
        let te = window(&r, "torque:dtc", a, b);
        let (f, amp) = amplitude_spectrum(&te, DT);
        let m = mean(&te);
        let sd = (te.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / te.len() as f64).sqrt();
        println!(
            "DTC electromagnetic torque {a}-{b} s: mean {m:.1} N m, ripple sd {sd:.2} N m; lines [Hz (N m)]: {}",
            peaks(&f, &amp, 6, 2.0, 3.0).iter().map(|(f, a)| format!("{f:.1} ({a:.3})")).collect::<Vec<_>>().join(", ")
        );
        let p = out.join(format!("{what}_torques.png"));
        let t = &r.time_s;
        let t1 = r.column("torque:motor_g1")?;
        let t2: Vec<f64> = r
            .column("torque:g4_sun")?
            .iter()
            .map(|v| v / 10.0)
            .collect();
        gearflex::io::plot_atomic(&p, |tmp| {
            line_plot(
                tmp,
                &format!("seed 000, {what} load"),
                "time [s]",
                "torque [N m] / current [A]",
                &[
                    Series {
                        label: "parallel reducer input torque",
                        x: t,
                        y: t1,
                    },
                    Series {
                        label: "planetary reducer input torque / 10",
                        x: t,
                        y: &t2,
                    },
                    Series {
                        label: "stator RMS current (50 ms avg)",
                        x: t,
                        y: &smooth,
                    },
                ],
            )
        })?;
        let s = window(&r, "torque:motor_g1", stable.0, stable.1);
        let (f, a) = amplitude_spectrum(&s, DT);
        let keep: Vec<usize> = (0..f.len()).filter(|&k| f[k] <= 1200.0).collect();
        let (fx, ay): (Vec<f64>, Vec<f64>) = keep.iter().map(|&k| (f[k], a[k])).unzip();
        let ps = out.join(format!("{what}_spectrum.png"));
        gearflex::io::plot_atomic(&ps, |tmp| {
            line_plot(
                tmp,
                &format!(
                    "seed 000, {what}: parallel reducer input torque, {}-{} s",
                    stable.0, stable.1
                ),
                "frequency [Hz]",
                "amplitude [N m]",
                &[Series {
                    label: "gearflex",
                    x: &fx,
                    y: &ay,
                }],
            )
        })?;
        gearflex::io::write_atomic(&out.join(format!("{what}.csv")), |w| {
            w.write_all(r.to_csv().as_bytes())
        })?;
        println!("wrote {}, {}", p.display(), ps.display());
    }
    Ok(())
}
