//! Seed 001's two-stage space drive as a torsional model (its Eqs. 1-8: motor, four
//! gears, load, three shafts, two meshes with backlash) on the hybrid torsional
//! simulation: start-up through the backlash under a constant motor torque, steady
//! running at 0.10472 rad/s, and braking with and without backlash, first from steady
//! running, then in the paper's own protocol (from rest, braking at 35 s; running on
//! to 50 s for its steady fluctuation), with the load as one damped oscillator in
//! closed form beside it. Prints the paper's numbers beside ours and writes
//! `out/seed001_space_drive/` (CSV and plots).
//!
//! Run: `cargo run --release --example seed001_space_drive [model.toml]`
//! (default `models/seed001_space_drive.toml`, whose header lists every assumption;
//! about 6.5 min on two cores, most of it the protocol's 42 s and 50 s runs with
//! backlash: Dormand-Prince steps at the tooth contacts' time scale, ~0.3 us, because
//! it is the integrator that keeps the rattle through the backlash right; see
//! docs/drivetrains.md). `--quick`: start-up 0.25 s, steady 0.5 s, 0.5 s after
//! braking, the protocol braking at 0.2 s (numbers that only exercise the code), into
//! `out/quick/seed001_space_drive/`.

#[path = "common/args.rs"]
mod args;

use gearflex::integrate::implicit::TrapezoidSettings;
use gearflex::signal::plot::{line_plot, Series};
use gearflex::torsional::drive::DriveSpec;
use gearflex::torsional::sim::{simulate, Integrator, SimResult, SimSettings};
use gearflex::torsional::TorsionalSpec;
use std::path::PathBuf;

/// The motor speed of the steady and braking runs [rad/s] (seed 001 section 4.2).
const W0: f64 = 0.10472;
/// The braking time [s] (the paper brakes at 35 s after a start-up; we start in steady
/// running, so the 35 s of it are left out).
const BRAKE_S: f64 = 0.5;
/// Simulated after braking [s] (`--quick`: 0.5 s).
const AFTER_S: f64 = 6.5;
/// The steady run [s] (`--quick`: 0.5 s, statistics after 0.25 s instead of 1 s).
const STEADY_S: f64 = 4.0;
/// The start-up run [s] (`--quick`: 0.25 s, past the negative peak at 0.1948 s).
const STARTUP_S: f64 = 1.0;
/// The paper's protocol from rest: braking at [s] (`--quick`: 0.2 s) ...
const PROTOCOL_BRAKE_S: f64 = 35.0;
/// ... simulated after it [s] (`--quick`: 0.2 s) ...
const PROTOCOL_AFTER_S: f64 = 7.0;
/// ... and the run without braking [s] (the paper's 50 s; `--quick`: 0.4 s).
const PROTOCOL_RUN_S: f64 = 50.0;

/// The motor's servo stiffness [N m/rad]: 1e4 rad/s on the 1e-5 kg m^2 motor ...
const SERVO_NM_PER_RAD: f64 = 1e3;
/// ... and its damping [N m s/rad], 0.7 of critical.
const SERVO_NM_S_PER_RAD: f64 = 0.14;

/// The paper's speed drive on the motor: 0 -> 0.10472 rad/s over `ramp_s` [s], with
/// `brake_at_s` back to 0 over 0.01 s (its STEP functions), held by the servo.
fn servo(ramp_s: f64, brake_at_s: Option<f64>) -> DriveSpec {
    DriveSpec::Speed {
        name: "servo".into(),
        inertia: "motor".into(),
        speed_rad_s: W0,
        ramp_s,
        stiffness_nm_per_rad: SERVO_NM_PER_RAD,
        damping_nm_s_per_rad: SERVO_NM_S_PER_RAD,
        stop_at_s: brake_at_s,
        stop_ramp_s: 0.01,
    }
}

/// A model in steady running at the paper's motor speed: every inertia at its
/// kinematic speed (ratio 5 x 20), the meshes on their drive flanks, the motor on the
/// speed drive (0.10472 rad/s from t = 0; with `brake_at_s`, back to 0 over 0.01 s,
/// the paper's STEP), and `load_nm` on the load with the shafts and meshes pre-set to
/// its static deflection (so that the run starts in equilibrium). `backlash` false
/// sets both backlashes to 0.
fn steady_state(
    spec: &TorsionalSpec,
    backlash: bool,
    load_nm: f64,
    brake_at_s: Option<f64>,
) -> gearflex::error::Result<TorsionalSpec> {
    let mut s = spec.clone();
    s.torques.clear();
    s.drives.push(servo(0.0, brake_at_s));
    if !backlash {
        for m in &mut s.meshes {
            m.backlash_m = 0.0;
        }
    }
    let r1 = s.meshes[0].driver_base_radius_m / s.meshes[0].driven_base_radius_m;
    let r2 = s.meshes[1].driver_base_radius_m / s.meshes[1].driven_base_radius_m;
    let speeds = [W0, W0, W0 * r1, W0 * r1, W0 * r1 * r2, W0 * r1 * r2];
    for (j, w) in s.inertias.iter_mut().zip(speeds) {
        j.initial_speed_rad_s = w;
    }
    // static deflection: (K_shafts + K_meshes + servo) theta = f
    let model = gearflex::torsional::TorsionalModel::new(&s)?;
    let n = model.names.len();
    let k = gearflex::linalg::Matrix::from_fn(n, n, |i, j| {
        model.stiffness[(i, j)]
            + model.mesh_stiffness[(i, j)]
            + if i == 0 && j == 0 {
                SERVO_NM_PER_RAD
            } else {
                0.0
            }
    });
    let mut f = gearflex::linalg::Matrix::zeros(n, 1);
    f[(n - 1, 0)] = load_nm;
    use faer::linalg::solvers::Solve;
    let theta = k.partial_piv_lu().solve(&f);
    for (i, j) in s.inertias.iter_mut().enumerate() {
        j.initial_angle_rad = theta[(i, 0)];
    }
    if load_nm != 0.0 {
        s.loads.push(gearflex::torsional::load::LoadSpec::Constant {
            inertia: "load".into(),
            torque_nm: load_nm,
        });
    }
    Ok(s)
}

/// The paper's protocol (seed 001 section 4.3): the model file's state at rest (both
/// meshes on their coast flanks), its constant torque replaced by the speed drive
/// `step(time,0,0,0.01,0.10472) + step(time,35,0,35.01,-0.10472)` on the motor (our
/// ramps are linear where ADAMS's STEP is cubic; over 0.01 s of a 7.7 s load period
/// that is immaterial), braking at `brake_at_s` (None: running on). `backlash` false
/// sets both backlashes to 0 and starts the teeth in contact, unstrained.
fn paper_protocol(spec: &TorsionalSpec, backlash: bool, brake_at_s: Option<f64>) -> TorsionalSpec {
    let mut s = spec.clone();
    s.torques.clear();
    s.drives.push(servo(0.01, brake_at_s));
    if !backlash {
        for m in &mut s.meshes {
            m.backlash_m = 0.0;
        }
        for j in &mut s.inertias {
            j.initial_angle_rad = 0.0;
        }
    }
    s
}

/// The load on its output shaft as one damped oscillator (no backlash; the gear side
/// follows the motor's reference): the relative angle `e = theta_ref/i - theta_load`
/// obeys `J e'' + c e' + k e = J a_ref(t)`, `a_ref` two rectangular pulses (the ramps
/// up at 0 and down at `brake_s`, each `ramp_s` long) of `+-v / ramp_s`. Superposing
/// the four step responses, `e'(t) = v / (ramp_s w_d) [g(t) - g(t - ramp_s) - g(t -
/// brake_s) + g(t - brake_s - ramp_s)]` with `g(x) = exp(-sigma x) sin(w_d x)` for
/// `x > 0`, `sigma = c / 2J`, `w_d = sqrt(k/J - sigma^2)`; the load speed is
/// `v_ref(t) - e'(t)` [rad/s]. `j` [kg m^2], `k` [N m/rad], `c` [N m s/rad], `v` the
/// load's steady speed [rad/s].
fn load_oscillator_speed(t: f64, j: f64, k: f64, c: f64, v: f64, ramp_s: f64, brake_s: f64) -> f64 {
    let sigma = c / (2.0 * j);
    let wd = (k / j - sigma * sigma).sqrt();
    let g = |x: f64| {
        if x > 0.0 {
            (-sigma * x).exp() * (wd * x).sin()
        } else {
            0.0
        }
    };
    let r = |x: f64| (x / ramp_s).clamp(0.0, 1.0);
    v * (r(t) - r(t - brake_s))
        - v / (ramp_s * wd) * (g(t) - g(t - ramp_s) - g(t - brake_s) + g(t - brake_s - ramp_s))
}

/// The first time at which `x` exceeds `level`.
fn first_above(t: &[f64], x: &[f64], level: f64) -> f64 {
    t.iter()
        .zip(x)
        .find(|(_, v)| **v > level)
        .map_or(f64::NAN, |(t, _)| *t)
}

/// Centred moving average over `width_s` (the impact rattle removed).
fn smoothed(t: &[f64], x: &[f64], width_s: f64) -> Vec<f64> {
    let dt = t[1] - t[0];
    let h = ((0.5 * width_s / dt).round() as usize).max(1);
    (0..x.len())
        .map(|i| {
            let (a, b) = (i.saturating_sub(h), (i + h + 1).min(x.len()));
            x[a..b].iter().sum::<f64>() / (b - a) as f64
        })
        .collect()
}

/// The minimum of `x` over `[t0, t1]`: (value, time).
fn min_in(t: &[f64], x: &[f64], t0: f64, t1: f64) -> (f64, f64) {
    t.iter()
        .zip(x)
        .filter(|(t, _)| **t >= t0 && **t <= t1)
        .fold((f64::INFINITY, f64::NAN), |m, (t, v)| {
            if *v < m.0 {
                (*v, *t)
            } else {
                m
            }
        })
}

fn main() -> gearflex::error::Result<()> {
    let args = args::ExampleArgs::parse();
    // the steady run's statistics start at settle_s [s]
    let (startup_s, steady_s, settle_s, after_s) = if args.quick {
        (0.25, 0.5, 0.25, 0.5)
    } else {
        (STARTUP_S, STEADY_S, 1.0, AFTER_S)
    };
    let (p_brake_s, p_after_s, p_run_s) = if args.quick {
        (0.2, 0.2, 0.4)
    } else {
        (PROTOCOL_BRAKE_S, PROTOCOL_AFTER_S, PROTOCOL_RUN_S)
    };
    let path = args.nth(0).map(PathBuf::from).unwrap_or_else(|| {
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("models/seed001_space_drive.toml")
    });
    let spec = TorsionalSpec::load(&path)?;
    let out = args.out_dir("seed001_space_drive");
    std::fs::create_dir_all(&out).map_err(|e| gearflex::error::Error::Io {
        path: out.display().to_string(),
        source: e,
    })?;
    let wall = std::time::Instant::now();
    let timed = |f: &(dyn Fn() -> gearflex::error::Result<SimResult> + Sync)| {
        let w = std::time::Instant::now();
        f().map(|r| (r, w.elapsed().as_secs_f64()))
    };
    // steady running: 1 N m on the load (the paper's section 4.3 load), the meshes'
    // single/double-contact waves (ASSUMED: 18-tooth drivers, contact ratio 1.6, double
    // contact twice the single-contact stiffness)
    let mut steady_spec = steady_state(&spec, true, -1.0, None)?;
    for m in &mut steady_spec.meshes {
        m.driver_teeth = Some(18);
        m.contact_ratio = Some(1.6);
        m.double_contact_stiffness_n_per_m = Some(2.0 * m.stiffness_n_per_m);
    }
    let with_spec = steady_state(&spec, true, 0.0, Some(BRAKE_S))?;
    let without_spec = steady_state(&spec, false, 0.0, Some(BRAKE_S))?;
    // the paper's protocol: braking with and without backlash, and running on
    let p_with = paper_protocol(&spec, true, Some(p_brake_s));
    let p_without = paper_protocol(&spec, false, Some(p_brake_s));
    let p_run = paper_protocol(&spec, true, None);
    let p_run_without = paper_protocol(&spec, false, None);
    // without backlash the teeth never separate and the implicit trapezoidal rule at
    // 0.1 ms follows the 7.7 s load mode (checked against the closed form in
    // tests/torsional_sim.rs); with backlash the rattle needs Dormand-Prince
    let implicit = |duration_s: f64| {
        let mut set = SimSettings::dopri(duration_s, 1e-3, 1e-6);
        set.integrator = Integrator::Trapezoid(TrapezoidSettings {
            h_s: 1e-4,
            rtol: 1e-8,
            atol: 1e-12,
            ..TrapezoidSettings::default()
        });
        set
    };
    let protocol = std::thread::scope(|sc| {
        let a = sc.spawn(|| {
            timed(&|| {
                simulate(
                    &p_with,
                    &SimSettings::dopri(p_brake_s + p_after_s, 1e-3, 1e-6),
                )
            })
        });
        let b = sc.spawn(|| timed(&|| simulate(&p_run, &SimSettings::dopri(p_run_s, 1e-3, 1e-6))));
        let c = timed(&|| simulate(&p_without, &implicit(p_brake_s + p_after_s)));
        let d = timed(&|| simulate(&p_run_without, &implicit(p_run_s)));
        [a.join().unwrap(), b.join().unwrap(), c, d]
    });
    let runs = std::thread::scope(|sc| {
        let a = sc.spawn(|| timed(&|| simulate(&spec, &SimSettings::dopri(startup_s, 1e-5, 1e-7))));
        let b = sc.spawn(|| {
            timed(&|| {
                simulate(
                    &with_spec,
                    &SimSettings::dopri(BRAKE_S + after_s, 1e-3, 1e-6),
                )
            })
        });
        let c = sc.spawn(|| {
            timed(&|| {
                simulate(
                    &without_spec,
                    &SimSettings::dopri(BRAKE_S + after_s, 1e-3, 1e-6),
                )
            })
        });
        let d = timed(&|| simulate(&steady_spec, &SimSettings::dopri(steady_s, 1e-3, 1e-6)));
        [a.join().unwrap(), b.join().unwrap(), c.join().unwrap(), d]
    });
    let [up, with, without, steady] = runs;
    let ((up, w_up), (with, w_with), (without, w_without), (steady, w_steady)) =
        (up?, with?, without?, steady?);
    println!(
        "seed 001 space drive, torsional model ({}; assumptions in its header)",
        path.display()
    );
    println!(
        "wall time {:.1} s in all; the steady start's four runs on two threads (start-up {startup_s} s: {w_up:.1} s; steady {steady_s} s: {w_steady:.1} s; braking {} s: {w_with:.1} / {w_without:.1} s)",
        wall.elapsed().as_secs_f64(),
        BRAKE_S + after_s
    );

    // start-up
    let t = &up.time_s;
    let g1 = up.column("speed:gear1")?;
    let a1 = up.column("angle:gear1")?;
    let f1 = up.column("force:pair1")?;
    let g2 = up.column("speed:gear2")?;
    let torque = spec.torques[0].torque_nm;
    let j_m = spec.inertias[0].inertia_kg_m2 + spec.inertias[1].inertia_kg_m2;
    let b1 = spec.meshes[0].backlash_m / spec.meshes[0].driver_base_radius_m;
    let t_kin = (2.0 * b1 * j_m / torque).sqrt();
    let t_hit = first_above(t, f1, 0.0);
    let k_hit = t.iter().position(|&x| x >= t_hit).unwrap_or(0);
    let g2_start = first_above(t, g2, 1e-4);
    let g1s = smoothed(t, g1, 2e-3);
    let (neg, t_neg) = min_in(t, &g1s, t_hit, startup_s);
    println!(
        "\nstart-up: {torque:e} N m on the motor, both meshes on their coast flanks, {startup_s} s"
    );
    println!("{:<56} {:>12} {:>12}", "", "paper", "gearflex");
    println!(
        "{:<56} {:>12} {:>12.5}",
        "gear 1 crosses the backlash, first contact [s]", "0.0387", t_hit
    );
    println!(
        "{:<56} {:>12} {:>12.5}",
        "  kinematics sqrt(2 b J / T), motor + gear 1 [s]", "", t_kin
    );
    println!(
        "{:<56} {:>12} {:>12.4}",
        "  kinematic speed there, T t / J [rad/s]",
        "",
        torque * t_kin / j_m
    );
    println!(
        "{:<56} {:>12} {:>12.3e}",
        "gear 1 angle crossed [rad]",
        "6.88e-3",
        a1[k_hit] - a1[0]
    );
    println!(
        "{:<56} {:>12} {:>12.4}",
        "gear 1 speed just before first contact [rad/s]",
        "0.3381",
        g1[k_hit.saturating_sub(1)]
    );
    println!(
        "{:<56} {:>12} {:>12.5}",
        "gear 2 starts to turn (> 1e-4 rad/s) [s]", "0.0389", g2_start
    );
    println!(
        "{:<56} {:>12} {:>12.4}",
        "gear 1 negative peak (2 ms average) [rad/s]", "-0.0878", neg
    );
    println!("{:<56} {:>12} {:>12.4}", "  at [s]", "0.1948", t_neg);
    println!(
        "{:<56} {:>12} {:>12.2e}",
        "energy residual / input [-]",
        "",
        up.energy.residual_j() / up.energy.input_j
    );
    // the motor inertia is not printed (the file's 1e-5 kg m^2 is assumed): the
    // negative peak for other inertias, the torque scaled with J_m + J_1 so that gear
    // 1 keeps the paper's free acceleration (and its 0.0387 s and 0.3381 rad/s)
    let inertias = [2e-6, 3e-6, 4.3e-6, 6e-6];
    let sweep: Vec<gearflex::error::Result<(f64, f64)>> = std::thread::scope(|sc| {
        let handles: Vec<_> = inertias
            .iter()
            .map(|&jm| {
                let spec = &spec;
                sc.spawn(move || {
                    let mut s = spec.clone();
                    s.inertias[0].inertia_kg_m2 = jm;
                    s.torques[0].torque_nm *= (jm + s.inertias[1].inertia_kg_m2) / j_m;
                    let r = simulate(&s, &SimSettings::dopri(startup_s, 1e-5, 1e-7))?;
                    let f = r.column("force:pair1")?;
                    let hit = first_above(&r.time_s, f, 0.0);
                    let w = smoothed(&r.time_s, r.column("speed:gear1")?, 2e-3);
                    Ok(min_in(&r.time_s, &w, hit, startup_s))
                })
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    for (jm, res) in inertias.iter().zip(sweep) {
        let (v, at) = res?;
        println!(
            "{:<56} {:>12} {:>12}",
            format!("  motor inertia {jm:.1e} kg m^2: peak [rad/s], at [s]"),
            "-0.0878 0.1948",
            format!("{v:.4} {at:.4}")
        );
    }

    // steady running
    let ts = &steady.time_s;
    let stats = |x: &[f64]| {
        let (mut sum, mut sq, mut cnt, mut hi, mut lo) = (0.0, 0.0, 0.0, f64::MIN, f64::MAX);
        for (tt, w) in ts.iter().zip(x) {
            if *tt >= settle_s {
                sum += w;
                sq += w * w;
                cnt += 1.0;
                hi = hi.max(*w);
                lo = lo.min(*w);
            }
        }
        let mean = sum / cnt;
        (mean, (sq / cnt - mean * mean).max(0.0).sqrt(), lo, hi)
    };
    let (mean, sd, _, hi) = stats(steady.column("speed:load")?);
    let (f2, _, _, _) = stats(steady.column("force:pair2")?);
    let (f1m, _, _, _) = stats(steady.column("force:pair1")?);
    let (rb2, rb3, rb4) = (
        spec.meshes[0].driven_base_radius_m,
        spec.meshes[1].driver_base_radius_m,
        spec.meshes[1].driven_base_radius_m,
    );
    println!(
        "\nsteady running: motor at {W0} rad/s, 1 N m on the load, mesh stiffness waves, {steady_s} s (statistics after {settle_s} s)"
    );
    println!("{:<56} {:>12} {:>12}", "", "paper", "gearflex");
    println!(
        "{:<56} {:>12} {:>12.5e}",
        "load mean speed [rad/s] (kinematic 1.0472e-3)", "1.0472e-3", mean
    );
    println!(
        "{:<56} {:>12} {:>12.5e}",
        "load maximum speed [rad/s]", "1.078e-3", hi
    );
    println!(
        "{:<56} {:>12} {:>12.3}",
        "  above the mean [%]",
        "2.94",
        100.0 * (hi / mean - 1.0)
    );
    println!("{:<56} {:>12} {:>12.3e}", "load speed sd [rad/s]", "", sd);
    println!(
        "{:<56} {:>12.4} {:>12.4}",
        "pair 2 mean tooth force [N] (left: statics 1 N m / r_b4)",
        1.0 / rb4,
        f2
    );
    println!(
        "{:<56} {:>12.4} {:>12.4}",
        "pair 1 mean tooth force [N] (left: statics r_b3/(r_b2 r_b4))",
        rb3 / rb2 / rb4,
        f1m
    );

    // braking
    println!(
        "\nbraking from steady running (no load) at {BRAKE_S} s over 0.01 s (paper: at 35 s); load reverse peak = first minimum of its speed"
    );
    println!("{:<56} {:>12} {:>12}", "", "paper", "gearflex");
    let mut peaks = Vec::new();
    for (label, r, paper) in [
        ("with backlash", &with, "4.755"),
        ("without backlash", &without, "3.83"),
    ] {
        let w = r.column("speed:load")?;
        let (v, at) = min_in(&r.time_s, w, BRAKE_S, BRAKE_S + after_s);
        peaks.push(at);
        println!(
            "{:<56} {:>12} {:>12.3}",
            format!("{label}: reverse peak, time after braking [s]"),
            paper,
            at - BRAKE_S
        );
        println!(
            "{:<56} {:>12} {:>12.3e}",
            "  value [rad/s]",
            if label == "with backlash" {
                "-8.76e-4"
            } else {
                ""
            },
            v
        );
        println!(
            "{:<56} {:>12} {:>12.2e}",
            "  energy residual / input [-]",
            "",
            r.energy.residual_j() / r.energy.input_j.abs().max(1e-300)
        );
    }
    println!(
        "{:<56} {:>12.3} {:>12.3}",
        "delay by the backlash [s]",
        39.755 - 38.83,
        peaks[0] - peaks[1]
    );
    // the kinematic part of that delay: the load coasting at its speed across both
    // backlashes, referred to its angle: (b1 r_b3 / r_b2 + b2) / r_b4
    let lag = (spec.meshes[0].backlash_m / rb2 * rb3 + spec.meshes[1].backlash_m)
        / rb4
        / (W0 * spec.meshes[0].driver_base_radius_m / rb2 * rb3 / rb4);
    println!(
        "{:<56} {:>12} {:>12.3}",
        "  free coasting across both backlashes at 1.047e-3 rad/s [s]", "", lag
    );

    // the paper's protocol
    let [pw, pr, pwo, prwo] = protocol;
    let ((pw, w_pw), (pr, w_pr), (pwo, w_pwo), (prwo, w_prwo)) = (pw?, pr?, pwo?, prwo?);
    let v = W0 * spec.meshes[0].driver_base_radius_m / rb2 * rb3 / rb4;
    // the one-oscillator reference: the load on the output shaft in series with the
    // gear side referred to the load (shafts, meshes, servo), the load's own inertia
    let (i1, i2) = (spec.meshes[0].driver_base_radius_m / rb2, rb3 / rb4);
    let shaft = |name: &str| spec.shafts.iter().find(|x| x.name == name);
    let (k_in, k_mid, k_out, c_out) = match (shaft("input"), shaft("intermediate"), shaft("output"))
    {
        (Some(a), Some(b), Some(c)) => (
            a.stiffness_nm_per_rad,
            b.stiffness_nm_per_rad,
            c.stiffness_nm_per_rad,
            c.damping_nm_s_per_rad,
        ),
        _ => {
            return Err(gearflex::error::Error::ModelFile {
                file: path.display().to_string(),
                reason: "the paper's protocol needs the shafts input, intermediate and output"
                    .into(),
            })
        }
    };
    let k_eff = 1.0
        / (1.0 / k_out
            + i2 * i2 / k_mid
            + (i1 * i2).powi(2) / k_in
            + (i1 * i2).powi(2) / SERVO_NM_PER_RAD
            + 1.0 / (spec.meshes[1].stiffness_n_per_m * rb4 * rb4)
            + i2 * i2 / (spec.meshes[0].stiffness_n_per_m * rb2 * rb2));
    let j_load = spec.inertias[spec.inertias.len() - 1].inertia_kg_m2;
    let period = 2.0 * std::f64::consts::PI * (j_load / k_eff).sqrt();
    // the largest speed above the mean over the last load period of a run [%]
    let above = |t: &[f64], w: &[f64], end: f64| {
        let hi = t
            .iter()
            .zip(w)
            .filter(|(t, _)| **t >= end - period && **t <= end)
            .fold(f64::MIN, |m, (_, w)| m.max(*w));
        100.0 * (hi / v - 1.0)
    };
    let closed_above = |c: f64, end: f64| {
        let n = 2000;
        let hi = (0..=n)
            .map(|i| {
                let t = end - period + period * i as f64 / n as f64;
                load_oscillator_speed(t, j_load, k_eff, c, v, 0.01, f64::INFINITY)
            })
            .fold(f64::MIN, f64::max);
        100.0 * (hi / v - 1.0)
    };
    // the output-shaft damping at which the closed form leaves the paper's 2.94 %
    let (mut lo_c, mut hi_c) = (0.0, 50.0);
    for _ in 0..60 {
        let mid = 0.5 * (lo_c + hi_c);
        if closed_above(mid, p_run_s) > 2.94 {
            lo_c = mid;
        } else {
            hi_c = mid;
        }
    }
    println!(
        "\nthe paper's protocol: from rest (teeth on their coast flanks), the motor's speed drive 0 -> {W0} rad/s over 0.01 s, braking at {p_brake_s} s over 0.01 s; output shaft {k_out} N m/rad, {c_out} N m s/rad (the model file's)"
    );
    println!(
        "wall time: braking {} s with / without backlash {w_pw:.1} / {w_pwo:.1} s, running {p_run_s} s {w_pr:.1} / {w_prwo:.1} s",
        p_brake_s + p_after_s
    );
    println!("{:<56} {:>12} {:>12}", "", "paper", "gearflex");
    let rt = &pr.time_s;
    println!(
        "{:<56} {:>12} {:>12.2}",
        format!("load speed above the mean, last period to {p_run_s} s [%]"),
        "2.94",
        above(rt, pr.column("speed:load")?, p_run_s)
    );
    println!(
        "{:<56} {:>12} {:>12.2}",
        "  without backlash [%]",
        "",
        above(&prwo.time_s, prwo.column("speed:load")?, p_run_s)
    );
    println!(
        "{:<56} {:>12} {:>12.2}",
        "  one damped oscillator, closed form [%]",
        "",
        closed_above(c_out, p_run_s)
    );
    println!(
        "{:<56} {:>12} {:>12.3}",
        "  output-shaft damping that leaves 2.94 % [N m s/rad]", "", hi_c
    );
    let mut p_peaks = Vec::new();
    for (label, r, paper, value) in [
        ("with backlash", &pw, "4.755", "-8.76e-4"),
        ("without backlash", &pwo, "3.83", ""),
    ] {
        let (val, at) = min_in(
            &r.time_s,
            r.column("speed:load")?,
            p_brake_s,
            p_brake_s + p_after_s,
        );
        p_peaks.push(at);
        println!(
            "{:<56} {:>12} {:>12.3}",
            format!("{label}: reverse peak, time after braking [s]"),
            paper,
            at - p_brake_s
        );
        println!("{:<56} {:>12} {:>12.3e}", "  value [rad/s]", value, val);
    }
    let (cv, ct) = (0..=20000)
        .map(|i| {
            let t = p_brake_s + p_after_s * i as f64 / 20000.0;
            (
                load_oscillator_speed(t, j_load, k_eff, c_out, v, 0.01, p_brake_s),
                t,
            )
        })
        .fold(
            (f64::INFINITY, f64::NAN),
            |m, x| if x.0 < m.0 { x } else { m },
        );
    println!(
        "{:<56} {:>12} {:>12.3}",
        "  one damped oscillator, closed form [s]",
        "",
        ct - p_brake_s
    );
    println!("{:<56} {:>12} {:>12.3e}", "  value [rad/s]", "", cv);
    // how strongly that peak depends on the phase of the start-up ringing at braking:
    // the closed form's reverse peak with the load's stiffness 5 % and 10 % off
    let shifted: Vec<String> = [0.9, 0.95, 1.05, 1.1]
        .iter()
        .map(|f| {
            let (_, t) = (0..=20000)
                .map(|i| {
                    let t = p_brake_s + p_after_s * i as f64 / 20000.0;
                    (
                        load_oscillator_speed(t, j_load, f * k_eff, c_out, v, 0.01, p_brake_s),
                        t,
                    )
                })
                .fold(
                    (f64::INFINITY, f64::NAN),
                    |m, x| if x.0 < m.0 { x } else { m },
                );
            format!("{:.2}", t - p_brake_s)
        })
        .collect();
    println!(
        "{:<56} {:>12} {:>12}",
        "  closed form, stiffness x0.9/0.95/1.05/1.1 [s]",
        "",
        shifted.join("/")
    );
    println!(
        "{:<56} {:>12.3} {:>12.3}",
        "delay by the backlash [s]",
        39.755 - 38.83,
        p_peaks[0] - p_peaks[1]
    );
    println!(
        "{:<56} {:>12} {:>12.1}",
        format!("  start-up ringing left at braking, closed form [% of v]"),
        "",
        100.0 * (-c_out / (2.0 * j_load) * p_brake_s).exp()
    );

    // files
    for (name, r) in [
        ("startup.csv", &up),
        ("steady.csv", &steady),
        ("braking_backlash.csv", &with),
        ("braking_no_backlash.csv", &without),
        ("protocol_braking_backlash.csv", &pw),
        ("protocol_braking_no_backlash.csv", &pwo),
        ("protocol_running_backlash.csv", &pr),
    ] {
        let p = out.join(name);
        std::fs::write(&p, r.to_csv()).map_err(|e| gearflex::error::Error::Io {
            path: p.display().to_string(),
            source: e,
        })?;
    }
    line_plot(
        &out.join("startup_gear1.png"),
        "start-up: gear 1 speed (2 ms average)",
        "time [s]",
        "speed [rad/s]",
        &[Series {
            label: "gear 1",
            x: t,
            y: &g1s,
        }],
    )?;
    // the load speed with and without backlash, one plot per braking case
    let braking_plot = |file: &str, title: &str, with: &SimResult, without: &SimResult| {
        line_plot(
            &out.join(file),
            title,
            "time [s]",
            "speed [rad/s]",
            &[
                Series {
                    label: "with backlash",
                    x: &with.time_s,
                    y: with.column("speed:load")?,
                },
                Series {
                    label: "without backlash",
                    x: &without.time_s,
                    y: without.column("speed:load")?,
                },
            ],
        )
    };
    braking_plot(
        "braking_load.png",
        "braking at 0.5 s: load speed",
        &with,
        &without,
    )?;
    braking_plot(
        "protocol_braking_load.png",
        &format!("the paper's protocol: from rest, braking at {p_brake_s} s: load speed"),
        &pw,
        &pwo,
    )?;
    println!("\nwrote {}", out.display());
    Ok(())
}
