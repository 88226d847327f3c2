//! The Aalto marine-thruster test bench: the published 22-inertia model driven by the
//! measured motor torques, against the measured speeds and torques. This is the
//! baseline the closed loop (issue 8) must improve. The data stay outside the
//! repository: they are read from `../shared/measured/aalto_testbench/` (or
//! `$GEARFLEX_AALTO`); when absent the example says so and stops.
//!
//! Channel mapping (established from the data and the authors' state-space model; the
//! evidence is printed):
//! - the authors' `C` matrix reads the speeds of inertias 6 and 7 (0-based) and the
//!   twist of shaft 8 (5400 N m/rad): sensor speed 1 -> `speed:J6`, speed 2 ->
//!   `speed:J7`, torque 1 -> `torque:k8`;
//! - torque 2 averages 4.3-7.2 times torque 1 and the speeds of both sensors are the
//!   motor's: it sits behind both gear stages (x12), on the other 'standing-out'
//!   shaft, k18 = 20000 N m/rad -> `torque:k18`;
//! - inputs: motor column 3 (the driving motor; its set-point column is zero: it runs
//!   under its own speed control) on J0, column 5 (the loading motor, equal on average
//!   to its set point) braking J21. Both are taken in N m (scale 1): with the published
//!   external dampings the driving motor's mean torque balances the mean transducer
//!   torque 1 to within 3-6 % (printed), and torque 2 follows the loading motor with a
//!   slope of about 0.98;
//! - the motor and sensor logs are on different clocks (sample intervals 1.004-1.017 ms
//!   and 0.996 ms) with different starts: the model runs on the motor log's clock,
//!   and the sensor log is shifted by the lag that maximises the correlation of the
//!   sensor's torque 2 with the loading motor's torque (printed: 0.18, 0.47 and
//!   0.67 s for the impulse, step and ice sets; for the sine set the correlation
//!   keeps rising to the edge of the search, so its lag is not identified this way).
//!
//! Error measure: NRMSE = rms(model - measured) / (max - min of measured), per channel.
//!
//! Run: `cargo run --release --example aalto_baseline`; `-- --quick` runs the
//! first 3 s of the `impulse` set only.

#[path = "common/args.rs"]
mod args;
#[path = "aalto/common.rs"]
mod common;

use common::best_lag;
use gearflex::signal::plot::{line_plot, Series};
use gearflex::torsional::sim::{simulate, SimSettings};
use gearflex::torsional::TorsionalSpec;
use std::path::PathBuf;

/// The span of a quick run [s].
const QUICK_SPAN_S: f64 = 3.0;

fn main() -> gearflex::error::Result<()> {
    let args = args::ExampleArgs::parse();
    let Some((dir, published)) = common::open()? else {
        return Ok(());
    };
    let ce = published.external.clone();
    let out: PathBuf = args.out_dir("aalto_baseline");
    std::fs::create_dir_all(&out).map_err(|e| gearflex::error::Error::Io {
        path: out.display().to_string(),
        source: e,
    })?;
    println!(
        "{:<10} {:>10} {:>10} {:>10} {:>10}   mean balance: 1 - (T1 + c0 w)/M",
        "set", "speed 1", "speed 2", "torque 1", "torque 2"
    );
    let sets: &[&str] = if args.quick {
        &["impulse"]
    } else {
        &["impulse", "sin", "step", "ice_2000"]
    };
    for &set in sets {
        let (sensor, motor) = common::logs(&dir, set)?;
        let rows = sensor.time_s.len();
        // the model, starting in rigid rotation at the first measured speed
        let w0 = sensor.column("c2")?[0];
        let mut toml = published.model_toml(&format!("aalto_{set}"), w0);
        // lag of the sensor log behind the motor log: the best correlation of torque 2
        // with the loading motor's torque, over +-1 s in 1 ms steps
        let lag = best_lag(
            &motor.time_s,
            motor.column("c5")?,
            &sensor.time_s,
            sensor.column("c5")?,
        );
        let mut t_end =
            (motor.time_s[motor.time_s.len() - 1]).min(sensor.time_s[rows - 1] - lag) - 1e-3;
        if args.quick {
            t_end = t_end.min(QUICK_SPAN_S);
        }
        let mfile = dir.join(format!("{set}_motor.csv"));
        toml.push_str(&format!(
            "[[loads]]\nkind = \"csv\"\ninertia = \"J0\"\nfile = \"{f}\"\ncolumn = \"c3\"\nheaderless = true\n[[loads]]\nkind = \"csv\"\ninertia = \"J21\"\nfile = \"{f}\"\ncolumn = \"c5\"\nheaderless = true\nscale = -1.0\n",
            f = mfile.display()
        ));
        let spec = TorsionalSpec::parse(&toml, "aalto (generated)")?;
        let dt = 2.5e-4;
        let r = simulate(&spec, &SimSettings::dopri(t_end, dt, 1e-7))?;
        let at = |name: &str, t: f64| -> f64 {
            let col = r.column(name).expect("channel");
            let x = (t / dt).clamp(0.0, (col.len() - 1) as f64);
            let i = (x.floor() as usize).min(col.len() - 2);
            col[i] + (x - i as f64) * (col[i + 1] - col[i])
        };
        // the sensor rows inside the simulated span
        let keep: Vec<usize> = (0..rows)
            .filter(|&i| sensor.time_s[i] - lag >= 0.0 && sensor.time_s[i] - lag <= t_end)
            .collect();
        let mut nrmse = Vec::new();
        let mut series = Vec::new();
        for (meas, model) in [
            ("c2", "speed:J6"),
            ("c3", "speed:J7"),
            ("c4", "torque:k8"),
            ("c5", "torque:k18"),
        ] {
            let col = sensor.column(meas)?;
            let m: Vec<f64> = keep.iter().map(|&i| col[i]).collect();
            let sim: Vec<f64> = keep
                .iter()
                .map(|&i| at(model, sensor.time_s[i] - lag))
                .collect();
            let (lo, hi) = m
                .iter()
                .fold((f64::MAX, f64::MIN), |(a, b), v| (a.min(*v), b.max(*v)));
            let e = (sim
                .iter()
                .zip(&m)
                .map(|(a, b)| (a - b) * (a - b))
                .sum::<f64>()
                / m.len() as f64)
                .sqrt();
            nrmse.push(e / (hi - lo));
            series.push((model, m, sim));
        }
        let mean = |x: &[f64]| x.iter().sum::<f64>() / x.len() as f64;
        let w = mean(sensor.column("c2")?);
        let bal = 1.0 - (mean(sensor.column("c4")?) + ce[0] * w) / mean(motor.column("c3")?);
        println!(
            "{set:<10} {:>10.3} {:>10.3} {:>10.3} {:>10.3}   {bal:+.3}   (sensor lag {lag:.3} s)",
            nrmse[0], nrmse[1], nrmse[2], nrmse[3]
        );
        for (name, meas, sim) in &series {
            let p = out.join(format!("{set}_{}.png", name.replace(':', "_")));
            let t: Vec<f64> = keep.iter().map(|&i| sensor.time_s[i] - lag).collect();
            let t = &t;
            gearflex::io::plot_atomic(&p, |tmp| {
                line_plot(
                    tmp,
                    &format!("Aalto bench, {set}: {name}, published model vs measured"),
                    "time [s]",
                    if name.starts_with("speed") {
                        "speed [rad/s]"
                    } else {
                        "torque [N m]"
                    },
                    &[
                        Series {
                            label: "measured",
                            x: t,
                            y: meas,
                        },
                        Series {
                            label: "published model",
                            x: t,
                            y: sim,
                        },
                    ],
                )
            })?;
        }
    }
    println!("plots in {}", out.display());
    Ok(())
}
