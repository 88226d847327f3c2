//! Seed 001's two-stage space drive on the contact path (rapier/parry, IMPACT
//! contact between 3D involute teeth) and on the spring model, side by side, with the
//! paper's numbers beside ours: start-up through the backlash, steady running at
//! 0.10472 rad/s, braking with and without backlash, and the gear materials of its
//! Table 4. Writes `out/seed001_contact/` (CSV and plots).
//!
//! Run: `cargo run --release --example seed001_contact [startup|steady|braking|materials|all] [implicit]`
//! (about 2.5 minutes for `all` on this machine; `implicit` runs the contact column
//! with implicit steps of 2e-5 s, `contact::run_implicit`, instead of rapier's 2e-6 s; the paper's 50 s steady run and 35 s
//! braking are shortened to 4 s and braking at 1 s, with the model file's output shaft
//! stiffened so that they settle; see the printed settings). `--quick` runs the
//! start-up to 0.25 s only.

#[path = "common/args.rs"]
mod args;

use gearflex::contact::cross_check::{
    backlash_crossing_time, contact_signals, implicit_signals, reverse_peak, speed_ratio,
    spring_signals, spring_signals_at, window_stats, Signals,
};
use gearflex::contact::{Chain, ChainSpec, DriveSpec, RunSettings};
use gearflex::signal::plot::{line_plot, Series};

const DT: f64 = 2e-6;

fn first_max(s: &Signals, member: usize) -> (f64, f64) {
    // first local maximum of the member's speed after it started
    let w = &s.speeds_rad_s[member];
    for i in 1..w.len() - 1 {
        if w[i] > 0.0 && w[i] >= w[i - 1] && w[i] > w[i + 1] {
            return (w[i], s.t_s[i]);
        }
    }
    (f64::NAN, f64::NAN)
}

/// Moving average over `width_s` (the impact rattle removed) of a member's speed.
fn smoothed(s: &Signals, member: usize, width_s: f64) -> Signals {
    let dt = s.t_s[1] - s.t_s[0];
    let h = ((0.5 * width_s / dt).round() as usize).max(1);
    let w = &s.speeds_rad_s[member];
    let mut out = s.clone();
    out.speeds_rad_s[member] = (0..w.len())
        .map(|i| {
            let (a, b) = (i.saturating_sub(h), (i + h + 1).min(w.len()));
            w[a..b].iter().sum::<f64>() / (b - a) as f64
        })
        .collect();
    out
}

fn plot(
    dir: &std::path::Path,
    name: &str,
    title: &str,
    c: &Signals,
    s: &Signals,
    member: usize,
) -> gearflex::error::Result<()> {
    line_plot(
        &dir.join(name),
        title,
        "time [s]",
        "speed [rad/s]",
        &[
            Series {
                label: &c.label,
                x: &c.t_s,
                y: &c.speeds_rad_s[member],
            },
            Series {
                label: &s.label,
                x: &s.t_s,
                y: &s.speeds_rad_s[member],
            },
        ],
    )
}

fn main() -> gearflex::error::Result<()> {
    let args = args::ExampleArgs::parse();
    let implicit = args.positional.iter().any(|a| a == "implicit");
    let what = args
        .positional
        .iter()
        .find(|a| *a != "implicit")
        .cloned()
        .unwrap_or_else(|| {
            if args.quick {
                "startup".into()
            } else {
                "all".into()
            }
        });
    if !["startup", "steady", "braking", "materials", "all"].contains(&what.as_str()) {
        eprintln!("error: `{what}`: say startup, steady, braking, materials or all (and `implicit` for implicit steps)");
        std::process::exit(2);
    }
    let dir = &args.out_dir("seed001_contact");
    std::fs::create_dir_all(dir).map_err(|e| gearflex::error::Error::Io {
        path: dir.display().to_string(),
        source: e,
    })?;
    let mut base = ChainSpec::seed001();
    // The model file's output shaft (17.4 N m/rad, 1 N m s/rad, fitted to the paper's
    // 3.83 s braking period) rings for ~50 s (damping ratio 0.024 on a 7.7 s period):
    // the paper ran 35-50 s, about 2 h per case on the contact path here. These
    // shortened runs (4 s steady, braking at 1 s) stiffen it to 500 N m/rad with
    // 10 N m s/rad so that they settle; the braking times are then not the paper's
    // (its 35 s runs are left to the torsional path, `examples/seed001_space_drive.rs`).
    let out_shaft = base.shafts.len() - 1;
    base.shafts[out_shaft].stiffness_nm_per_rad = 500.0;
    base.shafts[out_shaft].damping_nm_s_per_rad = 10.0;
    println!("output shaft stiffened to 500 N m/rad, 10 N m s/rad for the shortened runs (see the source)");
    let all = what == "all";
    // the contact column: rapier's explicit step, or the implicit step at the same
    // output interval
    let contact_signals = |chain: &Chain, s: &RunSettings| {
        if implicit {
            let dt = gearflex::contact::IMPLICIT_DEFAULT_DT_S;
            implicit_signals(
                chain,
                &RunSettings {
                    dt_s: dt,
                    sample_every: ((s.sample_every as f64 * s.dt_s / dt).round() as usize).max(1),
                    ..s.clone()
                },
            )
        } else {
            contact_signals(chain, s)
        }
    };
    let contact_settings = |d: f64| RunSettings {
        dt_s: DT,
        duration_s: d,
        sample_every: 50,
    };
    let spring_settings = |d: f64| RunSettings {
        dt_s: 1e-5,
        duration_s: d,
        sample_every: 10,
    };
    println!(
        "seed 001 chain: {} (contact dt {} s{}, spring dt 1e-5 s)",
        base.name,
        if implicit {
            gearflex::contact::IMPLICIT_DEFAULT_DT_S
        } else {
            DT
        },
        if implicit { ", implicit" } else { "" }
    );
    // the start-up run [s]; the quick one ends after the negative peak (0.1948 s)
    let startup_s = if args.quick { 0.25 } else { 0.4 };
    if all || what == "startup" {
        let chain = Chain::new(&base)?;
        let c = contact_signals(
            &chain,
            &RunSettings {
                sample_every: 5,
                ..contact_settings(startup_s)
            },
        )?;
        let (s, _) = spring_signals(
            &chain,
            &RunSettings {
                sample_every: 1,
                ..spring_settings(startup_s)
            },
        )?;
        println!("\nstart-up, torque drive {:?}:", base.drive);
        println!(
            "{:<46} {:>12} {:>12} {:>12}",
            "", "paper", "contact", "spring"
        );
        let (tc, ts) = (
            backlash_crossing_time(&c, 0)?,
            backlash_crossing_time(&s, 0)?,
        );
        println!(
            "{:<46} {:>12} {:>12.5} {:>12.5}",
            "gear 1 meets gear 2 [s]", "0.0387", tc, ts
        );
        let (w1c, t1c) = first_max(&c, 1);
        let (w1s, t1s) = first_max(&s, 1);
        println!(
            "{:<46} {:>12} {:>12.4} {:>12.4}",
            "gear 1 first speed maximum [rad/s]", "0.3381", w1c, w1s
        );
        println!(
            "{:<46} {:>12} {:>12.5} {:>12.5}",
            "  at [s]", "0.0387", t1c, t1s
        );
        println!(
            "{:<46} {:>12} {:>12.3e} {:>12.3e}",
            "gear 1 angle at first contact [rad]",
            "6.88e-3",
            c.angles_rad[1][c.t_s.iter().position(|&t| t >= tc).unwrap()],
            s.angles_rad[1][s.t_s.iter().position(|&t| t >= ts).unwrap()] - s.angles_rad[1][0]
        );
        let (nc, tnc) = reverse_peak(&smoothed(&c, 1, 2e-3), 1, 0.0);
        let (ns, tns) = reverse_peak(&smoothed(&s, 1, 2e-3), 1, 0.0);
        println!(
            "{:<46} {:>12} {:>12.4} {:>12.4}",
            "gear 1 negative peak (2 ms average) [rad/s]", "-0.0878", nc, ns
        );
        // no reverse motion at all: no time to print
        let when = |t: f64| {
            if t.is_finite() {
                format!("{t:.4}")
            } else {
                "none".into()
            }
        };
        println!(
            "{:<46} {:>12} {:>12} {:>12}",
            "  at [s]",
            "0.1948",
            when(tnc),
            when(tns)
        );
        println!(
            "{:<46} {:>12} {:>12.2} {:>12.2}",
            "wall time [s]", "", c.wall_s, s.wall_s
        );
        plot(
            dir,
            "startup_gear1.png",
            "start-up: gear 1 speed",
            &c,
            &s,
            1,
        )?;
    }
    if all || what == "steady" || what == "materials" {
        let steady = |k1: f64, k2: f64, d: f64| -> gearflex::error::Result<(Signals, Signals)> {
            let mut spec = base.clone();
            spec.drive = DriveSpec::Speed {
                speed_rad_s: 0.10472,
                ramp_s: 0.01,
                brake_at_s: None,
            };
            spec.load.torque_nm = 1.0;
            spec.stages[0].impact.stiffness = k1;
            spec.stages[1].impact.stiffness = k2;
            let chain = Chain::new(&spec)?;
            Ok((
                contact_signals(&chain, &contact_settings(d))?,
                spring_signals(&chain, &spring_settings(d))?.0,
            ))
        };
        if all || what == "steady" {
            let (c, s) = steady(4.7e9, 7.11e9, 4.0)?;
            let load = 5;
            println!(
                "\nsteady running, motor at 0.10472 rad/s, 1 N m on the load, 4 s (paper: 50 s):"
            );
            let (mc, _, sdc) = window_stats(&c.t_s, &c.speeds_rad_s[load], 1.0, 4.0);
            let (ms, _, sds) = window_stats(&s.t_s, &s.speeds_rad_s[load], 1.0, 4.0);
            println!(
                "{:<46} {:>12} {:>12} {:>12}",
                "", "paper", "contact", "spring"
            );
            println!(
                "{:<46} {:>12} {:>12.6} {:>12.6}",
                "load mean speed [rad/s]", "", mc, ms
            );
            let max_dev = |x: &Signals| {
                x.t_s
                    .iter()
                    .zip(&x.speeds_rad_s[load])
                    .filter(|(t, _)| **t >= 1.0)
                    .map(|(_, w)| (w - 0.0010472).abs())
                    .fold(0.0, f64::max)
            };
            println!(
                "{:<46} {:>12} {:>12.3e} {:>12.3e}",
                "load speed: max deviation from 1.0472e-3 [rad/s]",
                "1.078e-3*",
                max_dev(&c),
                max_dev(&s)
            );
            println!(
                "{:<46} {:>12} {:>12.3e} {:>12.3e}",
                "load speed: standard deviation [rad/s]", "", sdc, sds
            );
            println!(
                "{:<46} {:>12} {:>12.6} {:>12.6}",
                "speed ratio gear 4 / motor",
                "0.01",
                speed_ratio(&c, 0, 4, 1.0, 4.0),
                speed_ratio(&s, 0, 4, 1.0, 4.0)
            );
            for st in 0..2 {
                let (a, b, sd) = window_stats(&c.t_s, &c.mesh_force_n[st], 1.0, 4.0);
                let (d, e, f) = window_stats(&s.t_s, &s.mesh_force_n[st], 1.0, 4.0);
                println!(
                    "{:<46} {:>12} {:>12.3} {:>12.3}",
                    format!("stage {} tooth force mean [N]", st + 1),
                    "",
                    a,
                    d
                );
                println!(
                    "{:<46} {:>12} {:>12} {:>12}",
                    format!("stage {} tooth force rms / sd [N]", st + 1),
                    "",
                    format!("{b:.3}/{sd:.3}"),
                    format!("{e:.3}/{f:.3}")
                );
            }
            println!("(* the paper's fluctuation is about its 0.10472 rad/s output, with bearing friction we do not model)");
            plot(
                dir,
                "steady_load.png",
                "steady running: load speed",
                &c,
                &s,
                load,
            )?;
        }
        if all || what == "materials" {
            // Table 4's seven combinations, each stage's impact stiffness from Eq. 12 on
            // the materials of Table 1 (stainless steel E 2e11 Pa, nu 0.27; titanium
            // alloy 1.1e11 Pa, 0.33) and the stage's pitch radii; the paper's printed
            // values beside them (they follow from 204.9 / 115.1 GPa; docs/contact_path.md)
            use gearflex::parts::impact::{hertz_impact_stiffness, Elastic};
            let steel = Elastic {
                youngs_modulus_pa: 2e11,
                poisson: 0.27,
            };
            let ti = Elastic {
                youngs_modulus_pa: 1.1e11,
                poisson: 0.33,
            };
            let pairs = [
                ("steel/Ti", steel, ti),
                ("steel/steel", steel, steel),
                ("Ti/Ti", ti, ti),
            ];
            let table4 = [[4.7e9, 6.38e9, 3.73e9], [7.11e9, 9.65e9, 5.63e9]];
            let k_eq12 = |stage: usize, pair: usize| {
                let st = &base.stages[stage];
                let r = |teeth: u32| 0.5 * st.module_m * teeth as f64;
                hertz_impact_stiffness(
                    r(st.pinion.teeth),
                    r(st.gear.teeth),
                    pairs[pair].1,
                    pairs[pair].2,
                )
            };
            println!("\nTable 4 materials, impact stiffness by Eq. 12 from E and nu (Table 1), steady run as above but 2 s, sd over 1-2 s:");
            let table = [(0, 0), (1, 0), (2, 0), (0, 1), (0, 2), (1, 1), (2, 2)];
            let mut combos = Vec::new();
            for (p1, p2) in table {
                combos.push((k_eq12(0, p1)?, k_eq12(1, p2)?));
                println!(
                    "  {} / {}: Eq. 12 {:.3e} / {:.3e}, Table 4 {:.3e} / {:.3e} N/m",
                    pairs[p1].0,
                    pairs[p2].0,
                    combos.last().unwrap().0,
                    combos.last().unwrap().1,
                    table4[0][p1],
                    table4[1][p2]
                );
            }
            for (i, (k1, k2)) in combos.iter().enumerate() {
                let (c, s) = steady(*k1, *k2, 2.0)?;
                let (_, _, sdc) = window_stats(&c.t_s, &c.speeds_rad_s[5], 1.0, 2.0);
                let (_, _, sds) = window_stats(&s.t_s, &s.speeds_rad_s[5], 1.0, 2.0);
                let (_, _, fc) = window_stats(&c.t_s, &c.mesh_force_n[1], 1.0, 2.0);
                let (_, _, fs) = window_stats(&s.t_s, &s.mesh_force_n[1], 1.0, 2.0);
                println!(
                    "  {}: k1 {k1:.3e}, k2 {k2:.3e}: load-speed sd contact {sdc:.3e} / spring {sds:.3e} rad/s; stage-2 force sd {fc:.3} / {fs:.3} N",
                    i + 1
                );
            }
        }
    }
    if all || what == "braking" {
        println!(
            "\nbraking: motor at 0.10472 rad/s, stopped at 1 s (paper: 35 s), load free, 6 s:"
        );
        println!(
            "{:<46} {:>12} {:>12} {:>12}",
            "", "paper", "contact", "spring"
        );
        for (label, scale, paper) in [
            ("with backlash", 1.0, "4.755 s"),
            ("without backlash", 0.0, "3.83 s"),
        ] {
            let mut spec = base.clone();
            spec.drive = DriveSpec::Speed {
                speed_rad_s: 0.10472,
                ramp_s: 0.01,
                brake_at_s: Some(1.0),
            };
            for st in &mut spec.stages {
                st.backlash_m *= scale;
                st.start_on_coast_flank = false;
            }
            let chain = Chain::new(&spec)?;
            let c = contact_signals(&chain, &contact_settings(6.0))?;
            // no steady load: the spring model is linearised at the contact path's rms
            // tooth forces
            let rms: Vec<f64> = (0..2)
                .map(|st| window_stats(&c.t_s, &c.mesh_force_n[st], 0.0, 6.0).1)
                .collect();
            let (s, _) = spring_signals_at(&chain, &spring_settings(6.0), &rms)?;
            let (pc, tc) = reverse_peak(&smoothed(&c, 5, 2e-3), 5, 1.0);
            let (ps, ts) = reverse_peak(&smoothed(&s, 5, 2e-3), 5, 1.0);
            println!(
                "{:<46} {:>12} {:>12.3} {:>12.3}",
                format!("{label}: load reverse peak, time after braking [s]"),
                paper,
                tc - 1.0,
                ts - 1.0
            );
            println!(
                "{:<46} {:>12} {:>12.3e} {:>12.3e}",
                "  value [rad/s]", "-8.76e-4", pc, ps
            );
            plot(
                dir,
                &format!(
                    "braking_{}.png",
                    if scale > 0.0 {
                        "backlash"
                    } else {
                        "no_backlash"
                    }
                ),
                &format!("braking {label}: load speed"),
                &c,
                &s,
                5,
            )?;
        }
    }
    println!("\nplots in {}", dir.display());
    Ok(())
}
