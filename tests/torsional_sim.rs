//! The hybrid torsional simulation (issue 5): closed forms, conservation laws, the
//! two integrators against each other, DTC bands, bad input.
use gearflex::integrate::implicit::TrapezoidSettings;
use gearflex::torsional::sim::{simulate, Integrator, SimSettings};
use gearflex::torsional::{TorsionalModel, TorsionalSpec};
use std::f64::consts::PI;

fn spec(text: &str) -> TorsionalSpec {
    TorsionalSpec::parse(text, "test.toml").unwrap()
}

#[test]
fn step_torque_on_two_inertias_closed_form() {
    // undamped: shaft torque T J_b/(J_a+J_b) (1 - cos w t), w^2 = k (1/J_a + 1/J_b)
    let s = spec(
        r#"
name = "two"
inertias = [{ name = "a", inertia_kg_m2 = 0.2 }, { name = "b", inertia_kg_m2 = 0.05 }]
shafts = [{ name = "s", between = ["a", "b"], stiffness_nm_per_rad = 1.0e4 }]
loads = [{ kind = "constant", inertia = "a", torque_nm = 10.0 }]
"#,
    );
    let r = simulate(&s, &SimSettings::dopri(0.2, 1e-3, 1e-10)).unwrap();
    let w = (1.0e4f64 * (1.0 / 0.2 + 1.0 / 0.05)).sqrt();
    let tq = r.column("torque:s").unwrap();
    let mut worst: f64 = 0.0;
    for (k, &t) in r.time_s.iter().enumerate() {
        let exact = 10.0 * 0.05 / 0.25 * (1.0 - (w * t).cos());
        worst = worst.max((tq[k] - exact).abs());
    }
    assert!(worst < 1e-6 * 4.0, "worst {worst}");
    // rigid-body speed T t / (J_a + J_b) at the end, from the mean of the two speeds
    let (wa, wb) = (r.column("speed:a").unwrap(), r.column("speed:b").unwrap());
    let k = r.time_s.len() - 1;
    let mean = (0.2 * wa[k] + 0.05 * wb[k]) / 0.25;
    assert!((mean - 10.0 * 0.2 / 0.25).abs() < 1e-8, "{mean}");
}

#[test]
fn closing_clutch_conserves_angular_momentum() {
    // rigid clutch: common speed J_a w_a / (J_a + J_b) at once, the relative kinetic
    // energy J_a J_b / (J_a + J_b) dw^2 / 2 lost; a friction clutch of capacity T_k
    // slips for dw / (T_k (1/J_a + 1/J_b)) and loses the same energy in friction
    for (capacity, name) in [("", "rigid"), ("kinetic_nm = 2.0,", "friction")] {
        let s = spec(&format!(
            r#"
name = "clutch"
inertias = [{{ name = "a", inertia_kg_m2 = 0.3, initial_speed_rad_s = 10.0 }}, {{ name = "b", inertia_kg_m2 = 0.1 }}]
clutches = [{{ name = "c", between = ["a", "b"], {capacity} schedule = [{{ at_s = 0.1, closed = true }}] }}]
"#
        ));
        let r = simulate(&s, &SimSettings::dopri(1.0, 1e-3, 1e-10)).unwrap();
        let (wa, wb) = (r.column("speed:a").unwrap(), r.column("speed:b").unwrap());
        let k = r.time_s.len() - 1;
        let common = 0.3 * 10.0 / 0.4;
        assert!(
            (wa[k] - common).abs() < 1e-9 && (wb[k] - common).abs() < 1e-9,
            "{name}: {} {}",
            wa[k],
            wb[k]
        );
        let lost = 0.5 * 0.3 * 0.1 / 0.4 * 100.0;
        let e = r.energy;
        let total = e.dissipated_j + e.impact_loss_j;
        assert!(
            (total - lost).abs() < 1e-8 * lost,
            "{name}: lost {total} vs {lost}"
        );
        if name == "friction" {
            let t_lock = 0.1 + 10.0 / (2.0 * (1.0 / 0.3 + 1.0 / 0.1));
            let stick = r
                .events
                .iter()
                .find(|(_, s)| s.contains("sticks"))
                .expect("the clutch sticks");
            assert!(
                (stick.0 - t_lock).abs() < 1e-8,
                "locked at {} vs {t_lock}",
                stick.0
            );
        }
    }
}

fn stick_slip_run(amplitude: f64) -> gearflex::torsional::sim::SimResult {
    let s = spec(&format!(
        r#"
name = "stickslip"
inertias = [{{ name = "a", inertia_kg_m2 = 0.5 }}]
frictions = [{{ name = "f", inertia = "a", kinetic_nm = 4.0, static_nm = 5.0 }}]
loads = [{{ kind = "sines", inertia = "a", components = [{{ amplitude_nm = {amplitude}, frequency_hz = 1.0 }}] }}]
"#
    ));
    simulate(&s, &SimSettings::dopri(1.0, 1e-3, 1e-11)).unwrap()
}

#[test]
fn stick_slip_under_a_sine_torque() {
    // J = 0.5 with T_s 5, T_k 4 to ground, T(t) = A sin(2 pi t): stuck until
    // A sin(2 pi t_b) = 5, then J w' = A sin(2 pi t) - 4 until w = 0; there it sticks
    // if |T| < 5, else it slips back with J w' = A sin(2 pi t) + 4
    for amplitude in [10.0, 6.0] {
        let r = stick_slip_run(amplitude);
        let tb = (5.0 / amplitude as f64).asin() / (2.0 * PI);
        let brk = r
            .events
            .iter()
            .find(|(_, s)| s.contains("breaks loose"))
            .unwrap()
            .0;
        assert!(
            (brk - tb).abs() < 1e-8,
            "A {amplitude}: break-away at {brk} vs {tb}"
        );
        let w = |t: f64, t0: f64, tk: f64| {
            (((2.0 * PI * t0).cos() - (2.0 * PI * t).cos()) * amplitude / (2.0 * PI)
                - tk * (t - t0))
                / 0.5
        };
        let sp = r.column("speed:a").unwrap();
        let t_zero = bisect(|t| w(t, tb, 4.0), tb + 0.05, 0.99);
        for (k, &t) in r.time_s.iter().enumerate() {
            if t > tb && t < t_zero {
                assert!(
                    (sp[k] - w(t, tb, 4.0)).abs() < 1e-7,
                    "t {t}: {} vs {}",
                    sp[k],
                    w(t, tb, 4.0)
                );
            }
        }
        let load = amplitude * (2.0 * PI * t_zero).sin();
        let (tz, what) = r.events.iter().find(|(t, _)| *t > brk + 1e-6).unwrap();
        assert!(
            (tz - t_zero).abs() < 1e-7,
            "A {amplitude}: w = 0 at {tz} vs {t_zero}"
        );
        if load.abs() < 5.0 {
            assert!(
                what.contains("sticks"),
                "A {amplitude}: {what} with load {load}"
            );
        } else {
            assert!(
                what.contains("reverses"),
                "A {amplitude}: {what} with load {load}"
            );
            for (k, &t) in r.time_s.iter().enumerate() {
                if t > t_zero + 1e-3 && t < 0.95 {
                    let exact = w(t, t_zero, -4.0);
                    assert!(
                        (sp[k] - exact).abs() < 1e-7,
                        "back: t {t}: {} vs {exact}",
                        sp[k]
                    );
                }
            }
        }
        // the work of the load goes into friction and kinetic energy
        let e = r.energy;
        assert!(
            e.residual_j().abs() < 1e-8 * e.input_j.abs().max(1.0),
            "{e:?}"
        );
    }
}

fn bisect(f: impl Fn(f64) -> f64, mut a: f64, mut b: f64) -> f64 {
    let fa = f(a);
    for _ in 0..200 {
        let m = 0.5 * (a + b);
        if f(m) * fa > 0.0 {
            a = m;
        } else {
            b = m;
        }
    }
    0.5 * (a + b)
}

const GEARED: &str = r#"
name = "geared"
inertias = [
  { name = "motor", inertia_kg_m2 = 0.02 },
  { name = "pinion", inertia_kg_m2 = 0.002 },
  { name = "wheel", inertia_kg_m2 = 0.01 },
  { name = "load", inertia_kg_m2 = 0.2, damping_nm_s_per_rad = 0.05 },
]
shafts = [
  { name = "input", between = ["motor", "pinion"], stiffness_nm_per_rad = 2.0e3, damping_nm_s_per_rad = 0.05 },
  { name = "output", between = ["wheel", "load"], stiffness_nm_per_rad = 5.0e3, damping_nm_s_per_rad = 0.1 },
]
meshes = [{ name = "m", driver = "pinion", driven = "wheel", driver_base_radius_m = 0.02,
            driven_base_radius_m = 0.05, stiffness_n_per_m = 2.0e7, damping_n_s_per_m = 300.0, backlash_m = 2.0e-5 }]
frictions = [{ name = "bearing", inertia = "load", kinetic_nm = 0.5, static_nm = 0.6, viscous_nm_s_per_rad = 0.01 }]
loads = [
  { kind = "step", inertia = "motor", before_nm = 0.0, after_nm = 2.0, at_s = 0.0 },
  { kind = "sines", inertia = "motor", components = [{ amplitude_nm = 1.5, frequency_hz = 3.0 }] },
]
"#;

#[test]
fn energy_balance_of_a_damped_geared_run() {
    let s = spec(GEARED);
    let r = simulate(&s, &SimSettings::dopri(1.0, 1e-3, 1e-10)).unwrap();
    let e = r.energy;
    assert!(e.input_j > 1.0, "{e:?}");
    assert!(
        e.residual_j().abs() < 1e-6 * e.input_j,
        "{e:?} residual {}",
        e.residual_j()
    );
    assert!(
        r.stats.events_s.len() > 2,
        "backlash and friction events expected"
    );
}

#[test]
fn dopri_and_trapezoid_agree() {
    let s = spec(GEARED);
    let a = simulate(&s, &SimSettings::dopri(0.5, 1e-3, 1e-10)).unwrap();
    let mut set = SimSettings::dopri(0.5, 1e-3, 1e-10);
    set.integrator = Integrator::Trapezoid(TrapezoidSettings {
        h_s: 2e-6,
        ..TrapezoidSettings::default()
    });
    let b = simulate(&s, &set).unwrap();
    for ch in ["speed:motor", "speed:load", "torque:output"] {
        let (x, y) = (a.column(ch).unwrap(), b.column(ch).unwrap());
        let scale = x.iter().map(|v| v.abs()).fold(0.0, f64::max);
        let worst = x
            .iter()
            .zip(y)
            .map(|(p, q)| (p - q).abs())
            .fold(0.0, f64::max);
        eprintln!("{ch}: worst difference {worst:.3e} of {scale:.3e}");
        assert!(worst < 2e-5 * scale, "{ch}: {worst} of {scale}");
    }
}

#[test]
fn free_flight_across_the_backlash_takes_the_kinematic_time() {
    // at rest the teeth touch on the drive flank (delta = 0); a negative torque on the
    // pinion carries it across the gap to the coast flank, the angle b / r_b, in
    // t = sqrt(2 (b / r_b) J / |T|)
    let s = spec(
        r#"
name = "flight"
inertias = [{ name = "p", inertia_kg_m2 = 0.001 }, { name = "w", inertia_kg_m2 = 0.1 }]
meshes = [{ name = "m", driver = "p", driven = "w", driver_base_radius_m = 0.01,
            driven_base_radius_m = 0.04, stiffness_n_per_m = 1.0e8, backlash_m = 5.0e-5 }]
loads = [{ kind = "constant", inertia = "p", torque_nm = -0.2 }]
"#,
    );
    let r = simulate(&s, &SimSettings::dopri(0.1, 1e-3, 1e-11)).unwrap();
    // the first event after leaving the drive flank: the coast flank reached
    let first = r
        .stats
        .events_s
        .iter()
        .copied()
        .find(|&t| t > 1e-9)
        .unwrap();
    let exact = (2.0 * (5.0e-5 / 0.01) * 0.001 / 0.2f64).sqrt();
    assert!((first - exact).abs() < 1e-8, "{first} vs {exact}");
}

#[test]
fn pi_speed_control_removes_the_steady_error() {
    let s = spec(
        r#"
name = "pi"
inertias = [{ name = "m", inertia_kg_m2 = 0.05 }, { name = "l", inertia_kg_m2 = 0.5 }]
shafts = [{ name = "s", between = ["m", "l"], stiffness_nm_per_rad = 5.0e3, damping_nm_s_per_rad = 1.0 }]
drives = [{ kind = "pi_speed", name = "drive", inertia = "m", speed_rad_s = 100.0, ramp_s = 0.5,
            kp = 5.0, ki = 20.0, torque_limit_nm = 50.0 }]
loads = [{ kind = "constant", inertia = "l", torque_nm = -10.0 }]
"#,
    );
    let r = simulate(&s, &SimSettings::dopri(5.0, 1e-3, 1e-8)).unwrap();
    let k = r.time_s.len() - 1;
    let w = r.column("speed:m").unwrap()[k];
    assert!((w - 100.0).abs() < 1e-3, "{w}");
    // the drive carries the load in steady state
    let tq = r.column("torque:drive").unwrap()[k];
    assert!((tq - 10.0).abs() < 1e-2, "{tq}");
}

#[test]
fn dtc_keeps_torque_and_flux_in_their_bands() {
    // the machine of seed 000 Table 1 on a viscous load at a fixed torque reference
    let s = spec(
        r#"
name = "dtc"
inertias = [{ name = "rotor", inertia_kg_m2 = 0.0918, damping_nm_s_per_rad = 0.5 }]
[[drives]]
kind = "induction_dtc"
name = "motor"
rotor = "rotor"
stator_resistance_ohm = 0.1846
rotor_resistance_ohm = 0.2153
stator_leakage_h = 0.0018
rotor_leakage_h = 0.0018
magnetizing_h = 0.0653
torque_limit_nm = 200.0
torque_ref_nm = 50.0
"#,
    );
    let r = simulate(&s, &SimSettings::dopri(0.6, 25e-6, 1e-7)).unwrap();
    let (tq, fl) = (
        r.column("torque:motor").unwrap(),
        r.column("flux:motor").unwrap(),
    );
    // bound on the excursion beyond a band over one 25 us sample: flux |u| T_s,
    // torque 3/2 p L_m/D |psi_r| |u| T_s plus the speed term (an over-estimate)
    let u = 2.0 / 3.0 * 540.0;
    let (ls, lr, lm) = (0.0671, 0.0671, 0.0653);
    let d = ls * lr - lm * lm;
    let ts = 25e-6;
    let dflux = u * ts;
    let dtorque = 1.5 * 2.0 * lm / d * 1.0 * u * ts * 1.5;
    let mut count = 0usize;
    for (k, &t) in r.time_s.iter().enumerate() {
        if t < 0.3 {
            continue;
        }
        count += 1;
        assert!(
            (fl[k] - 0.95).abs() <= 0.01 + dflux,
            "flux {} at {t}",
            fl[k]
        );
        assert!(
            (tq[k] - 50.0).abs() <= 2.0 + dtorque,
            "torque {} at {t}",
            tq[k]
        );
    }
    assert!(count > 10000);
    let mean = tq
        .iter()
        .zip(&r.time_s)
        .filter(|(_, t)| **t >= 0.3)
        .map(|(v, _)| v)
        .sum::<f64>()
        / count as f64;
    assert!((mean - 50.0).abs() < 2.0, "mean torque {mean}");
}

#[test]
fn flexible_planetary_matches_the_moving_frame_formulation() {
    // our meshes in absolute angles against seed 000 Eq. 1's form: sun, ring and planet
    // angles relative to the carrier; built here by hand from the energies
    let (zs, zr) = (24.0, 72.0);
    let zp = 0.5 * (zr - zs);
    let (rbs, rbr) = (0.03, 0.09);
    let (ksp, krp) = (4.0e8, 5.0e8);
    let (js, jr, jc, jp) = (0.01, 0.2, 0.1, 0.002);
    let s = spec(&format!(
        r#"
name = "planetary"
inertias = [
  {{ name = "s", inertia_kg_m2 = {js} }}, {{ name = "r", inertia_kg_m2 = {jr} }},
  {{ name = "c", inertia_kg_m2 = {jc} }}, {{ name = "p1", inertia_kg_m2 = {jp} }},
  {{ name = "p2", inertia_kg_m2 = {jp} }}, {{ name = "p3", inertia_kg_m2 = {jp} }},
  {{ name = "in", inertia_kg_m2 = 0.05 }},
]
shafts = [{{ name = "in", between = ["in", "s"], stiffness_nm_per_rad = 2.0e4 }},
          {{ name = "ring", between = ["r", "in"], stiffness_nm_per_rad = 1.0e6 }}]
[[planetary]]
name = "ps"
sun = "s"
ring = "r"
carrier = "c"
planets = ["p1", "p2", "p3"]
sun_teeth = {zs}
ring_teeth = {zr}
mesh = {{ sun_base_radius_m = {rbs}, ring_base_radius_m = {rbr}, sun_planet_stiffness_n_per_m = {ksp}, ring_planet_stiffness_n_per_m = {krp} }}
"#
    ));
    let ours = TorsionalModel::new(&s).unwrap().modes().unwrap().0;
    // moving frame: u = (theta_s - theta_c, theta_r - theta_c, theta_p_n - theta_c, theta_c, theta_in)
    let (rps, rpr) = (rbs * zp / zs, rbr * zp / zr);
    let nd = 7;
    let mut m = gearflex::linalg::Matrix::zeros(nd, nd);
    let mut k = gearflex::linalg::Matrix::zeros(nd, nd);
    // theta = B u; full order (s, r, c, p1, p2, p3, in), u = (u_s, u_r, u_p1..3, theta_c, theta_in)
    let mut bm = gearflex::linalg::Matrix::zeros(7, nd);
    bm[(0, 0)] = 1.0;
    bm[(1, 1)] = 1.0;
    for n in 0..3 {
        bm[(3 + n, 2 + n)] = 1.0;
    }
    for i in [0, 1, 2, 3, 4, 5] {
        bm[(i, 5)] = 1.0;
    }
    bm[(6, 6)] = 1.0;
    let inert = [js, jr, jc, jp, jp, jp, 0.05];
    for i in 0..7 {
        for p in 0..nd {
            for q in 0..nd {
                m[(p, q)] += bm[(i, p)] * inert[i] * bm[(i, q)];
            }
        }
    }
    // meshes in relative coordinates (Eq. 1: F r_b on sun, ring, planet, and the
    // carrier terms r_c cos(alpha) drop out of the relative compressions)
    let mut add = |c: &[(usize, f64)], kk: f64| {
        for &(i, a) in c {
            for &(j, bb) in c {
                k[(i, j)] += kk * a * bb;
            }
        }
    };
    for n in 0..3 {
        add(&[(0, rbs), (2 + n, rps)], ksp);
        add(&[(1, rbr), (2 + n, -rpr)], krp);
    }
    // shafts: in -> sun (theta_s = u0 + u5), ring to input (theta_r = u1 + u5)
    add(&[(6, 1.0), (0, -1.0), (5, -1.0)], 2.0e4);
    add(&[(1, 1.0), (5, 1.0), (6, -1.0)], 1.0e6);
    let theirs = gearflex::linalg::generalized_eigen(&k, &m)
        .unwrap()
        .frequencies_hz();
    for (a, b) in ours.iter().zip(&theirs).skip(1) {
        assert!((a / b - 1.0).abs() < 1e-9, "{ours:?} vs {theirs:?}");
    }
}

#[test]
fn bad_simulation_input_is_named() {
    let base = r#"
name = "bad"
inertias = [{ name = "a", inertia_kg_m2 = 0.2 }]
"#;
    let e = simulate(
        &spec(&format!("{base}frictions = [{{ name = \"f\", inertia = \"a\", kinetic_nm = 2.0, static_nm = 1.0 }}]")),
        &SimSettings::dopri(0.1, 1e-3, 1e-8),
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("frictions[0] (f)") && e.contains("static_nm"),
        "{e}"
    );
    let e = simulate(
        &spec(&format!(
            "{base}clutches = [{{ name = \"c\", between = [\"a\", \"x\"] }}]"
        )),
        &SimSettings::dopri(0.1, 1e-3, 1e-8),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("`x`"), "{e}");
    let dir = std::env::temp_dir().join(format!("gearflex_sim_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("load.csv"), "time,torque:a\n0,1\n1,2\n").unwrap();
    std::fs::write(
        dir.join("m.toml"),
        format!("{base}loads = [{{ kind = \"csv\", inertia = \"a\", file = \"load.csv\", column = \"torque:b\" }}]"),
    )
    .unwrap();
    let s = TorsionalSpec::load(&dir.join("m.toml")).unwrap();
    let e = simulate(&s, &SimSettings::dopri(0.5, 1e-3, 1e-8))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("loads[0].column") && e.contains("torque:b") && e.contains("torque:a"),
        "{e}"
    );
    // a csv load read from the model's directory, interpolated
    std::fs::write(
        dir.join("m.toml"),
        format!("{base}loads = [{{ kind = \"csv\", inertia = \"a\", file = \"load.csv\", column = \"torque:a\" }}]"),
    )
    .unwrap();
    let s = TorsionalSpec::load(&dir.join("m.toml")).unwrap();
    let r = simulate(&s, &SimSettings::dopri(1.0, 1e-2, 1e-10)).unwrap();
    // w = int (1 + t) dt / J = (t + t^2/2) / 0.2
    let w = *r.column("speed:a").unwrap().last().unwrap();
    assert!((w - 1.5 / 0.2).abs() < 1e-8, "{w}");
    let e = simulate(&s, &SimSettings::dopri(2.0, 1e-2, 1e-10))
        .unwrap_err()
        .to_string();
    assert!(e.contains("covers"), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_tvms_table_file_drives_the_mesh_stiffness() {
    // a ste.json table k(p) = k0 (1 + 0.2 sin 2 pi p) at two torques: its mean is k0,
    // so the modes equal those of a constant k0 mesh; the run reads the table
    let dir = std::env::temp_dir().join(format!("gearflex_tvms_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let k0 = 2.0e8;
    let n = 40;
    let row: Vec<String> = (0..n)
        .map(|i| {
            format!(
                "{:e}",
                k0 * (1.0 + 0.2 * (2.0 * PI * i as f64 / n as f64).sin())
            )
        })
        .collect();
    let pos: Vec<String> = (0..n).map(|i| format!("{}", i as f64 / n as f64)).collect();
    std::fs::write(
        dir.join("ste.json"),
        format!(
            r#"{{"format": "gearflex-ste-1", "positions": [{}], "per_torque": [{{"torque_nm": 0.0, "k_n_per_m": [{}]}}, {{"torque_nm": 100.0, "k_n_per_m": [{}]}}]}}"#,
            pos.join(","),
            row.join(","),
            row.join(",")
        ),
    )
    .unwrap();
    let model = |mesh: &str| {
        format!(
            r#"
name = "table"
inertias = [{{ name = "p", inertia_kg_m2 = 0.002 }}, {{ name = "w", inertia_kg_m2 = 0.02 }}, {{ name = "l", inertia_kg_m2 = 0.5 }}]
shafts = [{{ name = "s", between = ["w", "l"], stiffness_nm_per_rad = 1.0e4 }}]
meshes = [{{ name = "m", driver = "p", driven = "w", driver_base_radius_m = 0.02, driven_base_radius_m = 0.05, stiffness_n_per_m = {k0:e}{mesh} }}]
loads = [{{ kind = "constant", inertia = "p", torque_nm = 5.0 }}]
"#
        )
    };
    std::fs::write(
        dir.join("m.toml"),
        model(", tvms_table = \"ste.json\", driver_teeth = 20"),
    )
    .unwrap();
    let with_table = TorsionalSpec::load(&dir.join("m.toml")).unwrap();
    let constant = spec(&model(""));
    let a = TorsionalModel::new(&with_table).unwrap().modes().unwrap().0;
    let b = TorsionalModel::new(&constant).unwrap().modes().unwrap().0;
    for (x, y) in a.iter().zip(&b).skip(1) {
        assert!((x / y - 1.0).abs() < 1e-9, "{a:?} vs {b:?}");
    }
    let r = simulate(&with_table, &SimSettings::dopri(0.2, 1e-3, 1e-8)).unwrap();
    let f = r.column("force:m").unwrap();
    // the wave modulates the mesh force: its range exceeds the constant mesh's
    let c = simulate(&constant, &SimSettings::dopri(0.2, 1e-3, 1e-8)).unwrap();
    let range = |v: &[f64]| {
        v[50..].iter().fold(f64::MIN, |m, x| m.max(*x))
            - v[50..].iter().fold(f64::MAX, |m, x| m.min(*x))
    };
    assert!(
        range(f) > range(c.column("force:m").unwrap()),
        "{} vs {}",
        range(f),
        range(c.column("force:m").unwrap())
    );
    std::fs::write(dir.join("m.toml"), model(", tvms_table = \"ste.json\"")).unwrap();
    let e = TorsionalModel::new(&TorsionalSpec::load(&dir.join("m.toml")).unwrap())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("tvms_table") && e.contains("driver_teeth"),
        "{e}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// A pinion and a wheel on a stiff mesh, the teeth started on the coast flank by the
/// wheel's initial angle, a constant torque on the pinion.
const COAST_START: &str = r#"
name = "coast_start"
inertias = [{ name = "p", inertia_kg_m2 = 1.0e-6 }, { name = "w", inertia_kg_m2 = 1.0e-4, initial_angle_rad = 1.249999999e-3 }]
meshes = [{ name = "m", driver = "p", driven = "w", driver_base_radius_m = 0.005,
            driven_base_radius_m = 0.02, stiffness_n_per_m = 5.0e8, damping_n_s_per_m = 5.0, backlash_m = 2.5e-5 }]
loads = [{ kind = "constant", inertia = "p", torque_nm = 1.0e-3 }]
"#;

#[test]
fn initial_angles_start_a_mesh_on_its_coast_flank() {
    // delta(0) = -r_w theta_w = -b (1 - 4e-10): the pinion crosses the whole backlash,
    // the angle b / r_p, in sqrt(2 (b / r_p) J_p / T)
    let s = spec(COAST_START);
    let r = simulate(&s, &SimSettings::dopri(0.02, 1e-4, 1e-9)).unwrap();
    let first = r.stats.events_s[0];
    let exact = (2.0 * (2.5e-5 / 0.005) * 1.0e-6 / 1.0e-3f64).sqrt();
    assert!((first - exact).abs() < 1e-8, "{first} vs {exact}");
}

#[test]
fn trapezoid_shortens_steps_through_rebounding_impacts() {
    // seed 001's first impact: the tooth contact lasts ~1 us, far shorter than
    // h_s = 1e-5 s. Newton fails where the impact rebounds inside a step; the step is
    // retried shorter instead of stopping the run (it used to stop at 0.0397 s)
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("models/seed001_space_drive.toml");
    let s = TorsionalSpec::load(&path).unwrap();
    let mut set = SimSettings::dopri(0.045, 1e-5, 1e-9);
    set.integrator = Integrator::Trapezoid(TrapezoidSettings {
        h_s: 1e-5,
        ..TrapezoidSettings::default()
    });
    let b = simulate(&s, &set).unwrap();
    assert!(b.stats.rejected > 0, "no step was retried");
    let a = simulate(&s, &SimSettings::dopri(0.045, 1e-5, 1e-9)).unwrap();
    // the first contact by event location, the same in both
    assert!((a.stats.events_s[0] - b.stats.events_s[0]).abs() < 1e-8);
    // the geared momentum J_m w_m + J_1 w_1 + i_1 (J_2 w_2 + J_3 w_3) + i_1 i_2 (J_4 w_4
    // + J_L w_L), i the base-radius ratios: its rate is the motor torque whatever the
    // shafts and meshes do, exactly for both integrators (a linear invariant)
    let i1 = s.meshes[0].driver_base_radius_m / s.meshes[0].driven_base_radius_m;
    let i2 = s.meshes[1].driver_base_radius_m / s.meshes[1].driven_base_radius_m;
    let weights = [1.0, 1.0, i1, i1, i1 * i2, i1 * i2];
    let k = a.time_s.len() - 1;
    let exact = s.torques[0].torque_nm * a.time_s[k];
    for (name, r) in [("dopri", &a), ("trapezoid", &b)] {
        let g: f64 = s
            .inertias
            .iter()
            .zip(weights)
            .map(|(j, w)| w * j.inertia_kg_m2 * r.column(&format!("speed:{}", j.name)).unwrap()[k])
            .sum();
        assert!((g - exact).abs() < 1e-6 * exact, "{name}: {g} vs {exact}");
    }
}

#[test]
fn a_braking_speed_drive_holds_the_closed_form_angle() {
    // ramp 0 -> 10 rad/s over 0.1 s, brake at 1 s over 0.2 s: the reference angle ends
    // at 10 (1 - 0.1/2 + 0.2/2) = 10.5 rad; the stiff servo holds the motor there
    let s = spec(
        r#"
name = "brake"
inertias = [{ name = "m", inertia_kg_m2 = 0.01 }, { name = "l", inertia_kg_m2 = 0.1 }]
shafts = [{ name = "s", between = ["m", "l"], stiffness_nm_per_rad = 100.0, damping_nm_s_per_rad = 0.5 }]
drives = [{ kind = "speed", name = "servo", inertia = "m", speed_rad_s = 10.0, ramp_s = 0.1,
            stiffness_nm_per_rad = 1.0e6, damping_nm_s_per_rad = 200.0, stop_at_s = 1.0, stop_ramp_s = 0.2 }]
"#,
    );
    let r = simulate(&s, &SimSettings::dopri(3.0, 1e-3, 1e-9)).unwrap();
    let k = r.time_s.len() - 1;
    let th = r.column("angle:m").unwrap()[k];
    // servo error: the shaft torque over the servo stiffness, < 100 * 1 rad / 1e6
    assert!((th - 10.5).abs() < 1e-3, "{th}");
    assert!(r.column("speed:m").unwrap()[k].abs() < 1e-2);
    let at_half = r.time_s.iter().position(|&t| t >= 0.5).unwrap();
    assert!((r.column("speed:m").unwrap()[at_half] - 10.0).abs() < 0.1);
}

#[test]
fn seed001_model_file_crosses_its_backlash_in_the_kinematic_time() {
    // models/seed001_space_drive.toml starts both meshes on their coast flanks: gear 1
    // and the motor accelerate freely across pair 1's backlash (6.88e-3 rad)
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("models/seed001_space_drive.toml");
    let s = TorsionalSpec::load(&path).unwrap();
    let r = simulate(&s, &SimSettings::dopri(0.045, 1e-5, 1e-7)).unwrap();
    let f = r.column("force:pair1").unwrap();
    let k = f.iter().position(|&v| v > 0.0).unwrap();
    let j = s.inertias[0].inertia_kg_m2 + s.inertias[1].inertia_kg_m2;
    let angle = s.meshes[0].backlash_m / s.meshes[0].driver_base_radius_m;
    let exact = (2.0 * angle * j / s.torques[0].torque_nm).sqrt();
    // the gear oscillates on its 20 N m/rad shaft; the sample grid is 1e-5 s
    assert!(
        (r.time_s[k] - exact).abs() < 2e-3 * exact,
        "{} vs {exact}",
        r.time_s[k]
    );
    // the paper's 6.88e-3 rad and 0.0387 s
    assert!((angle - 6.88e-3).abs() < 1e-5);
    assert!((exact - 0.0387).abs() < 0.03 * 0.0387);
}

/// The torsional model's own Jacobian on seed 000's shearer (induction machine under
/// DTC, meshes with backlash and efficiency, clutch-free): the trapezoidal runs with it
/// and with differences of the right-hand side agree, and where it is formed it is the
/// differenced one.
#[test]
fn seed000_structured_jacobian_matches_differences() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("models/seed000_shearer.toml");
    let s = TorsionalSpec::load(&path).unwrap();
    let run = |fd: bool, verify: bool| {
        let mut set = SimSettings::dopri(0.05, 1e-4, 1e-8);
        set.integrator = Integrator::Trapezoid(TrapezoidSettings {
            h_s: 2e-5,
            rtol: 1e-9,
            atol: 1e-12,
            finite_difference_jacobian: fd,
            verify_jacobian: verify,
            ..TrapezoidSettings::default()
        });
        simulate(&s, &set).unwrap()
    };
    let (a, b, c) = (run(false, false), run(true, false), run(false, true));
    println!(
        "Jacobians {} / {}, Newton iterations {} / {}, largest deviation {:.2e}",
        a.stats.jacobians,
        b.stats.jacobians,
        a.stats.newton_iterations,
        b.stats.newton_iterations,
        c.stats.jacobian_deviation
    );
    assert!(
        c.stats.jacobians > 0 && c.stats.jacobian_deviation < 1e-4,
        "{}",
        c.stats.jacobian_deviation
    );
    let mut worst = (0.0f64, String::new());
    for (name, x) in a.names.iter().zip(&a.columns) {
        let y = b.column(name).unwrap();
        let scale = y.iter().fold(0.0f64, |s, v| s.max(v.abs())).max(1e-30);
        let d = x
            .iter()
            .zip(y)
            .fold(0.0f64, |s, (p, q)| s.max((p - q).abs()))
            / scale;
        if d > worst.0 {
            worst = (d, name.clone());
        }
    }
    println!("largest output deviation {:.2e} ({})", worst.0, worst.1);
    assert!(worst.0 < 1e-8, "{worst:?}");
}

#[test]
fn seed001_protocol_without_backlash_is_the_damped_load_oscillator() {
    // seed 001's drive from rest (the speed reference ramps to 0.10472 rad/s over
    // 0.01 s, brakes at 6 s over 0.01 s) without backlash, on the implicit rule at
    // 0.1 ms as the example's protocol runs it. Reference: the load as one damped
    // oscillator on the output shaft in series with the gear side referred to it
    // (J e'' + c e' + k e = J a_ref, e the load's lag behind the reference), solved by
    // superposing the step responses of the four ramp corners
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("models/seed001_space_drive.toml");
    let mut s = TorsionalSpec::load(&path).unwrap();
    s.torques.clear();
    for m in &mut s.meshes {
        m.backlash_m = 0.0;
    }
    for j in &mut s.inertias {
        j.initial_angle_rad = 0.0;
    }
    let (w0, ramp, brake, servo) = (0.10472, 0.01, 6.0, 1e3);
    s.drives.push(gearflex::torsional::drive::DriveSpec::Speed {
        name: "servo".into(),
        inertia: "motor".into(),
        speed_rad_s: w0,
        ramp_s: ramp,
        stiffness_nm_per_rad: servo,
        damping_nm_s_per_rad: 0.14,
        stop_at_s: Some(brake),
        stop_ramp_s: ramp,
    });
    // to past the reverse peak, 3.6 s after braking
    let mut set = SimSettings::dopri(10.0, 1e-3, 1e-6);
    set.integrator = Integrator::Trapezoid(TrapezoidSettings {
        h_s: 1e-4,
        rtol: 1e-8,
        atol: 1e-12,
        ..TrapezoidSettings::default()
    });
    let r = simulate(&s, &set).unwrap();
    let (m1, m2) = (&s.meshes[0], &s.meshes[1]);
    let i1 = m1.driver_base_radius_m / m1.driven_base_radius_m;
    let i2 = m2.driver_base_radius_m / m2.driven_base_radius_m;
    let k = |n: usize| s.shafts[n].stiffness_nm_per_rad;
    // series compliance at the load [rad/(N m)]: output shaft, the meshes, the
    // intermediate and input shafts and the servo through the ratios
    let flex = 1.0 / k(2)
        + 1.0 / (m2.stiffness_n_per_m * m2.driven_base_radius_m.powi(2))
        + i2 * i2 / (m1.stiffness_n_per_m * m1.driven_base_radius_m.powi(2))
        + i2 * i2 / k(1)
        + (i1 * i2).powi(2) * (1.0 / k(0) + 1.0 / servo);
    let (j, kk, c, v) = (
        s.inertias[5].inertia_kg_m2,
        1.0 / flex,
        s.shafts[2].damping_nm_s_per_rad,
        w0 * i1 * i2,
    );
    let sigma = c / (2.0 * j);
    let wd = (kk / j - sigma * sigma).sqrt();
    let g = |x: f64| {
        if x > 0.0 {
            (-sigma * x).exp() * (wd * x).sin()
        } else {
            0.0
        }
    };
    let reference = |t: f64| {
        let up = |x: f64| (x / ramp).clamp(0.0, 1.0);
        v * (up(t) - up(t - brake))
            - v / (ramp * wd) * (g(t) - g(t - ramp) - g(t - brake) + g(t - brake - ramp))
    };
    let w = r.column("speed:load").unwrap();
    let worst = r
        .time_s
        .iter()
        .zip(w)
        .map(|(t, w)| (w - reference(*t)).abs())
        .fold(0.0, f64::max);
    assert!(
        worst < 1e-3 * v,
        "largest difference {:e} of {v:e} rad/s",
        worst
    );
    // the reverse peak after braking: the paper's measure, on both
    let peak =
        |f: &dyn Fn(usize) -> f64| {
            (0..r.time_s.len()).filter(|&i| r.time_s[i] > brake).fold(
                (f64::INFINITY, 0.0),
                |m, i| if f(i) < m.0 { (f(i), r.time_s[i]) } else { m },
            )
        };
    let (ours, at) = peak(&|i| w[i]);
    let (exact, at_exact) = peak(&|i| reference(r.time_s[i]));
    assert!((at - at_exact).abs() <= 2e-3, "{at} vs {at_exact}");
    assert!((ours - exact).abs() < 1e-3 * v, "{ours} vs {exact}");
}
