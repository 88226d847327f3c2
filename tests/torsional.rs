//! Torsional model graphs (issue 5, first part): natural frequencies against closed
//! forms and OpenTorsion 0.3.2 (`tests/reference/opentorsion/make_opentorsion_reference.py`
//! -> `opentorsion.json`), and bad graphs.

use gearflex::torsional::{TorsionalModel, TorsionalSpec};

fn reference() -> serde_json::Value {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/reference/opentorsion/opentorsion.json"
    ))
    .unwrap();
    serde_json::from_str(&text).unwrap()
}

fn freqs(v: &serde_json::Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

#[test]
fn two_inertias_closed_form() {
    let spec = TorsionalSpec::parse(
        r#"
name = "two"
inertias = [{ name = "a", inertia_kg_m2 = 0.2 }, { name = "b", inertia_kg_m2 = 0.05 }]
shafts = [{ name = "s", between = ["a", "b"], stiffness_nm_per_rad = 1.0e4 }]
"#,
        "two.toml",
    )
    .unwrap();
    let (f, shapes) = TorsionalModel::new(&spec).unwrap().modes().unwrap();
    let w = (1.0e4f64 * (1.0 / 0.2 + 1.0 / 0.05)).sqrt();
    assert!(f[0].abs() < 1e-6);
    assert!((f[1] / (w / std::f64::consts::TAU) - 1.0).abs() < 1e-12);
    // the elastic mode: the inertias move against each other in the ratio -J_b/J_a
    assert!((shapes[(0, 1)] / shapes[(1, 1)] + 0.05 / 0.2).abs() < 1e-10);
}

#[test]
fn geared_chain_matches_opentorsion() {
    // disk J0 -k1- gear J1 (R 20 mm) => gear J2 (R 60 mm) -k2- disk J3, as in the script
    let spec = TorsionalSpec::parse(
        r#"
name = "chain4"
inertias = [
  { name = "d0", inertia_kg_m2 = 0.02 },
  { name = "g1", inertia_kg_m2 = 0.005 },
  { name = "g2", inertia_kg_m2 = 0.03 },
  { name = "d3", inertia_kg_m2 = 0.1 },
]
shafts = [
  { name = "k1", between = ["d0", "g1"], stiffness_nm_per_rad = 2.0e4 },
  { name = "k2", between = ["g2", "d3"], stiffness_nm_per_rad = 5.0e4 },
]
gears = [{ name = "mesh", driver = "g1", driven = "g2", ratio = 0.3333333333333333 }]
"#,
        "chain4.toml",
    )
    .unwrap();
    let (f, _) = TorsionalModel::new(&spec).unwrap().modes().unwrap();
    let ot = freqs(&reference()["chain4_hz"]);
    assert_eq!(f.len(), ot.len());
    for (a, b) in f.iter().zip(&ot).skip(1) {
        assert!((a / b - 1.0).abs() < 1e-3, "{a} vs OpenTorsion {b}");
    }
    println!("gearflex {f:?}\nOpenTorsion {ot:?}");
}

#[test]
fn aalto_bench_matches_opentorsion() {
    // the published 22-inertia model, read from the shared measured-data bundle (not
    // in the repository); geared shafts twist by r theta_i - theta_(i+1)
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../shared/measured/aalto_testbench/parameters.toml"
    );
    let Ok(text) = std::fs::read_to_string(path) else {
        eprintln!("SKIPPED: {path} is absent (the Aalto bundle lives outside the repository)");
        return;
    };
    let p: toml::Value = toml::from_str(&text).unwrap();
    let arr = |k: &str| -> Vec<f64> {
        p[k].as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_float().or(x.as_integer().map(|i| i as f64)).unwrap())
            .collect()
    };
    let j = arr("inertia_kgm2");
    let k = arr("shaft_stiffness_Nm_per_rad");
    let ratio: Vec<f64> = p["gear_ratio"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| {
            let s = r.as_str().unwrap();
            match s.split_once('/') {
                Some((a, b)) => a.parse::<f64>().unwrap() / b.parse::<f64>().unwrap(),
                None => s.parse().unwrap(),
            }
        })
        .collect();
    let mut toml = String::from("name = \"aalto\"\n");
    for (i, ji) in j.iter().enumerate() {
        toml.push_str(&format!(
            "[[inertias]]\nname = \"J{i}\"\ninertia_kg_m2 = {ji:e}\n"
        ));
    }
    for (i, ki) in k.iter().enumerate() {
        toml.push_str(&format!(
            "[[shafts]]\nname = \"k{i}\"\nbetween = [\"J{i}\", \"J{}\"]\nstiffness_nm_per_rad = {ki:e}\nratio = {:e}\n",
            i + 1,
            ratio[i]
        ));
    }
    let spec = TorsionalSpec::parse(&toml, "aalto (generated)").unwrap();
    let (f, _) = TorsionalModel::new(&spec).unwrap().modes().unwrap();
    let ot = freqs(&reference()["aalto_hz"]);
    assert_eq!(f.len(), 22);
    let mut worst: f64 = 0.0;
    for (a, b) in f.iter().zip(&ot).skip(1) {
        worst = worst.max((a / b - 1.0).abs());
    }
    println!(
        "first elastic modes {:?} Hz; worst relative difference to OpenTorsion {worst:e}",
        &f[1..5]
    );
    assert!(worst < 1e-3, "{worst}");
}

#[test]
fn bad_graphs_are_refused_by_name() {
    let err = |text: &str| {
        TorsionalSpec::parse(text, "t.toml")
            .and_then(|s| TorsionalModel::new(&s))
            .unwrap_err()
            .to_string()
    };
    let e = err(r#"
name = "x"
inertias = [{ name = "a", inertia_kg_m2 = 0.0 }]
"#);
    assert!(e.contains("inertias[0] (a).inertia_kg_m2"), "{e}");
    let e = err(r#"
name = "x"
inertias = [{ name = "a", inertia_kg_m2 = 1.0 }, { name = "b", inertia_kg_m2 = 1.0 }, { name = "c", inertia_kg_m2 = 1.0 }]
gears = [
  { name = "ab", driver = "a", driven = "b", ratio = 2.0 },
  { name = "bc", driver = "b", driven = "c", ratio = 3.0 },
  { name = "ca", driver = "c", driven = "a", ratio = 0.2 },
]
"#);
    assert!(
        e.contains("gears[2] (ca)") && e.contains("inconsistent"),
        "{e}"
    );
    // the same loop with consistent ratios is accepted (one independent coordinate)
    let spec = TorsionalSpec::parse(r#"
name = "x"
inertias = [{ name = "a", inertia_kg_m2 = 1.0 }, { name = "b", inertia_kg_m2 = 1.0 }, { name = "c", inertia_kg_m2 = 1.0 }]
gears = [
  { name = "ab", driver = "a", driven = "b", ratio = 2.0 },
  { name = "bc", driver = "b", driven = "c", ratio = 3.0 },
  { name = "ca", driver = "c", driven = "a", ratio = 0.16666666666666666 },
]
"#, "t.toml").unwrap();
    assert_eq!(TorsionalModel::new(&spec).unwrap().independent.len(), 1);
    let e = err(r#"
name = "x"
inertias = [{ name = "a", inertia_kg_m2 = 1.0 }]
shafts = [{ name = "s", between = ["a", "z"], stiffness_nm_per_rad = 1.0 }]
"#);
    assert!(e.contains("`z`") && e.contains("shafts[0] (s)"), "{e}");
    let e = err(r#"
name = "x"
inertias = [{ name = "a", inertia_kg_m2 = 1.0 }]
shaft = []
"#);
    assert!(e.contains("t.toml") && e.contains("shaft"), "{e}");
}

#[test]
fn clutch_states_change_the_modes_and_closing_conserves_momentum() {
    let text = r#"
name = "clutch"
inertias = [
  { name = "a", inertia_kg_m2 = 0.2 },
  { name = "b", inertia_kg_m2 = 0.05 },
  { name = "c", inertia_kg_m2 = 0.15 },
]
shafts = [{ name = "s", between = ["a", "b"], stiffness_nm_per_rad = 1.0e4 }]
clutches = [
  { name = "bc", between = ["b", "c"] },
  { name = "brake", between = ["b", "b"], ground = true },
]
"#;
    let spec = TorsionalSpec::parse(text, "clutch.toml").unwrap();
    let tau = std::f64::consts::TAU;
    let states = TorsionalModel::modes_per_clutch_state(&spec).unwrap();
    assert_eq!(states.len(), 4);
    for (state, f) in &states {
        let elastic: Vec<f64> = f.iter().cloned().filter(|x| *x > 1e-3).collect();
        let expected = match (state[0], state[1]) {
            // open: a-b two-inertia mode, c free
            (false, false) => (1.0e4f64 * (1.0 / 0.2 + 1.0 / 0.05)).sqrt() / tau,
            // clutch closed: b and c turn together
            (true, false) => (1.0e4f64 * (1.0 / 0.2 + 1.0 / 0.2)).sqrt() / tau,
            // brake closed: a on the shaft to ground (c free when the clutch is open)
            (false, true) | (true, true) => (1.0e4f64 / 0.2).sqrt() / tau,
        };
        assert_eq!(elastic.len(), 1, "{state:?}: {f:?}");
        assert!(
            (elastic[0] / expected - 1.0).abs() < 1e-10,
            "{state:?}: {} vs {expected}",
            elastic[0]
        );
    }
    // closing the clutch with b at 100 rad/s and c at 20 rad/s: common speed by
    // momentum, energy lost = J_b J_c / (J_b + J_c) dw^2 / 2
    let closed = TorsionalModel::in_state(&spec, &[true, false]).unwrap();
    let v = [50.0, 100.0, 20.0];
    let after = closed.project_velocities(&v);
    let w = (0.05 * 100.0 + 0.15 * 20.0) / 0.2;
    assert!(
        (after[1] - w).abs() < 1e-12 && (after[2] - w).abs() < 1e-12,
        "{after:?}"
    );
    assert!((after[0] - 50.0).abs() < 1e-12);
    let e = |v: &[f64]| 0.5 * (0.2 * v[0] * v[0] + 0.05 * v[1] * v[1] + 0.15 * v[2] * v[2]);
    let lost = e(&v) - e(&after);
    assert!(
        (lost - 0.5 * 0.05 * 0.15 / 0.2 * 80.0f64.powi(2)).abs() < 1e-9,
        "{lost}"
    );
    let momentum = |v: &[f64]| 0.2 * v[0] + 0.05 * v[1] + 0.15 * v[2];
    assert!((momentum(&after) - momentum(&v)).abs() < 1e-12);
    // a clutch that would lock a geared pair is refused by name in that state only
    let locked = r#"
name = "lock"
inertias = [{ name = "a", inertia_kg_m2 = 1.0 }, { name = "b", inertia_kg_m2 = 1.0 }]
gears = [{ name = "ab", driver = "a", driven = "b", ratio = 2.0 }]
clutches = [{ name = "direct", between = ["a", "b"] }]
"#;
    let spec = TorsionalSpec::parse(locked, "lock.toml").unwrap();
    let e = TorsionalModel::in_state(&spec, &[true])
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("clutches[0] (direct)") && e.contains("locks"),
        "{e}"
    );
    let states = TorsionalModel::modes_per_clutch_state(&spec).unwrap();
    assert!(states[1].1.is_empty() && !states[0].1.is_empty());
}

/// A planetary set (sun 36, ring 60 teeth: seed 003's first set, 1 + z_r/z_s = 2.667)
/// with three planets, a motor on the sun and a load on the carrier, and brakes on
/// the ring, the carrier and the sun.
fn planetary_text() -> String {
    r#"
name = "planetary"
inertias = [
  { name = "motor", inertia_kg_m2 = 0.01 },
  { name = "sun", inertia_kg_m2 = 0.002 },
  { name = "ring", inertia_kg_m2 = 0.05 },
  { name = "carrier", inertia_kg_m2 = 0.03 },
  { name = "p1", inertia_kg_m2 = 0.0004 },
  { name = "p2", inertia_kg_m2 = 0.0004 },
  { name = "p3", inertia_kg_m2 = 0.0004 },
  { name = "load", inertia_kg_m2 = 0.5 },
]
shafts = [
  { name = "input", between = ["motor", "sun"], stiffness_nm_per_rad = 2.0e4 },
  { name = "output", between = ["carrier", "load"], stiffness_nm_per_rad = 1.0e5 },
]
planetary = [{ name = "set1", sun = "sun", ring = "ring", carrier = "carrier", planets = ["p1", "p2", "p3"], sun_teeth = 36, ring_teeth = 60 }]
clutches = [
  { name = "ring brake", between = ["ring", "ring"], ground = true },
  { name = "carrier brake", between = ["carrier", "carrier"], ground = true },
  { name = "sun brake", between = ["sun", "sun"], ground = true },
]
"#
    .to_string()
}

#[test]
fn planetary_kinematics_is_willis_with_each_member_fixed() {
    let spec = TorsionalSpec::parse(&planetary_text(), "planetary.toml").unwrap();
    let (zs, zr) = (36.0, 60.0);
    let zp = 0.5 * (zr - zs);
    let col = |state: [bool; 3]| {
        let m = TorsionalModel::in_state(&spec, &state).unwrap();
        // motor, load and one set coordinate: the set's column moves sun/ring/carrier
        let t = &m.transform;
        let j = (0..t.ncols())
            .max_by(|&a, &b| {
                t[(3, a)]
                    .abs()
                    .max(t[(1, a)].abs())
                    .total_cmp(&t[(3, b)].abs().max(t[(1, b)].abs()))
            })
            .unwrap();
        (0..8).map(|i| t[(i, j)]).collect::<Vec<f64>>()
    };
    // ring fixed: carrier / sun = z_s / (z_s + z_r) (seed 003: 2.67:1)
    let v = col([true, false, false]);
    assert!(v[2].abs() < 1e-12);
    assert!(
        (v[1] / v[3] - (1.0 + zr / zs)).abs() < 1e-10,
        "ratio {}",
        v[1] / v[3]
    );
    assert!((v[1] / v[3] - 2.6667).abs() < 1e-4);
    // planets spin relative to the carrier: (w_p - w_c) z_p = -(w_s - w_c) z_s
    assert!(((v[4] - v[3]) * zp + (v[1] - v[3]) * zs).abs() < 1e-10 * v[1].abs());
    // carrier fixed: ring / sun = -z_s / z_r
    let v = col([false, true, false]);
    assert!(v[3].abs() < 1e-12);
    assert!((v[2] / v[1] + zs / zr).abs() < 1e-10);
    // sun fixed: carrier / ring = z_r / (z_s + z_r)
    let v = col([false, false, true]);
    assert!(v[1].abs() < 1e-12);
    assert!((v[3] / v[2] - zr / (zs + zr)).abs() < 1e-10);
    // seed 003's second set: sun 24, ring 72 gives 4:1 with the ring fixed
    let text = planetary_text().replace(
        "sun_teeth = 36, ring_teeth = 60",
        "sun_teeth = 24, ring_teeth = 72",
    );
    let spec2 = TorsionalSpec::parse(&text, "p2.toml").unwrap();
    let m = TorsionalModel::in_state(&spec2, &[true, false, false]).unwrap();
    let t = &m.transform;
    let j = (0..t.ncols()).find(|&j| t[(1, j)].abs() > 1e-9).unwrap();
    assert!((t[(1, j)] / t[(3, j)] - 4.0).abs() < 1e-10);
    // bad tooth counts
    let bad = planetary_text().replace("ring_teeth = 60", "ring_teeth = 61");
    let e = TorsionalSpec::parse(&bad, "b.toml")
        .and_then(|s| TorsionalModel::new(&s))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("planetary[0] (set1)") && e.contains("even"),
        "{e}"
    );
}

#[test]
fn planetary_modes_with_the_ring_fixed_are_the_reflected_chain() {
    // ring braked: sun, planets and carrier turn as one body; referred to the sun,
    // J_eq = J_s + J_c g^2 + 3 J_p h^2 with g = z_s/(z_s+z_r), h = planet/sun speed;
    // motor -k1- J_eq -(k2 g^2)- J_L g^2 is the free-free three-inertia chain
    let spec = TorsionalSpec::parse(&planetary_text(), "planetary.toml").unwrap();
    let m = TorsionalModel::in_state(&spec, &[true, false, false]).unwrap();
    let (f, _) = m.modes().unwrap();
    let (zs, zr): (f64, f64) = (36.0, 60.0);
    let g = zs / (zs + zr);
    let zp = 0.5 * (zr - zs);
    let h = g - (zs / zp) * (1.0 - g); // w_p / w_s from (w_p - w_c) z_p = -(w_s - w_c) z_s
    let (j1, j2, j3) = (
        0.01,
        0.002 + 0.03 * g * g + 3.0 * 0.0004 * h * h,
        0.5 * g * g,
    );
    let (k1, k2) = (2.0e4, 1.0e5 * g * g);
    let (a, b, c) = (
        j1 * j2 * j3,
        k1 * j3 * (j1 + j2) + k2 * j1 * (j2 + j3),
        k1 * k2 * (j1 + j2 + j3),
    );
    let d = (b * b - 4.0 * a * c).sqrt();
    let tau = std::f64::consts::TAU;
    let expected = [
        ((b - d) / (2.0 * a)).sqrt() / tau,
        ((b + d) / (2.0 * a)).sqrt() / tau,
    ];
    assert_eq!(f.len(), 3, "{f:?}");
    assert!(f[0].abs() < 1e-3);
    for i in 0..2 {
        assert!(
            (f[i + 1] / expected[i] - 1.0).abs() < 1e-9,
            "{} vs {}",
            f[i + 1],
            expected[i]
        );
    }
}

/// Motor -k- pinion => (flexible mesh with backlash) => gear -k- load.
fn meshed(backlash: f64, damping: f64) -> TorsionalSpec {
    TorsionalSpec::parse(
        &format!(
            r#"
name = "meshed"
inertias = [
  {{ name = "motor", inertia_kg_m2 = 0.01 }},
  {{ name = "pinion", inertia_kg_m2 = 0.001 }},
  {{ name = "gear", inertia_kg_m2 = 0.02 }},
  {{ name = "load", inertia_kg_m2 = 0.2 }},
]
shafts = [
  {{ name = "in", between = ["motor", "pinion"], stiffness_nm_per_rad = 5.0e3, damping_nm_s_per_rad = {damping} }},
  {{ name = "out", between = ["gear", "load"], stiffness_nm_per_rad = 2.0e4, damping_nm_s_per_rad = {damping} }},
]
meshes = [{{ name = "m", driver = "pinion", driven = "gear", driver_base_radius_m = 0.02, driven_base_radius_m = 0.06, stiffness_n_per_m = 1.0e8, damping_n_s_per_m = {}, backlash_m = {backlash} }}]
torques = [{{ inertia = "motor", torque_nm = 2.0 }}, {{ inertia = "load", torque_nm = -1.0 }}]
"#,
            10.0 * damping
        ),
        "meshed.toml",
    )
    .unwrap()
}

#[test]
fn backlash_free_flight_takes_the_kinematic_time() {
    // from rest on the coast flank (delta = -b): the motor torque turns motor and pinion
    // through b / r_p before the drive flanks meet: t = sqrt(2 (b / r_p) J / T), with
    // J = motor + pinion (their shaft barely twists at this acceleration)
    let b = 50e-6;
    let spec = meshed(b, 0.0);
    let model = TorsionalModel::new(&spec).unwrap();
    let sys = model.lumped_system(&spec).unwrap();
    let n = sys.n_dofs();
    // start with the pinion turned back by b / r_p: delta = -b; the motor with it
    let mut q0 = vec![0.0; n];
    q0[0] = -b / 0.02;
    q0[1] = -b / 0.02;
    assert!((sys.meshes[0].delta(&q0) + b).abs() < 1e-15);
    // the load torque would turn the gear backwards: hold it out of this check by
    // giving the motor torque only
    let mut sys = sys;
    sys.constant_load = vec![2.0, 0.0, 0.0, 0.0];
    let dt = 1e-6;
    let mut t_contact = None;
    sys.integrate(q0, vec![0.0; n], 0.0, dt, 20_000, |_, s| {
        if t_contact.is_none() && s.mesh_force_n[0] > 0.0 {
            t_contact = Some(s.t_s);
        }
    })
    .unwrap();
    let expected = (2.0 * (b / 0.02) * 0.011 / 2.0f64).sqrt();
    let t = t_contact.expect("drive flanks never met");
    println!("contact at {t:.6} s, kinematic {expected:.6} s");
    assert!((t / expected - 1.0).abs() < 0.01, "{t} vs {expected}");
}

#[test]
fn energy_balance_of_a_damped_run() {
    // linear mesh (no backlash), damped shafts and mesh: for Newmark's average
    // acceleration the work of the torques equals the change of kinetic + strain
    // energy plus the dissipated energy step by step (the discrete identity)
    let mut spec = meshed(0.0, 20.0);
    // damping to ground on the load: the spinning train dissipates
    spec.inertias[3].damping_nm_s_per_rad = 0.5;
    let model = TorsionalModel::new(&spec).unwrap();
    let sys = model.lumped_system(&spec).unwrap();
    let n = sys.n_dofs();
    let f = sys.constant_load.clone();
    let (mut work, mut lost) = (0.0, 0.0);
    let mut prev: Option<(Vec<f64>, Vec<f64>)> = None;
    let e0 = 0.0;
    let mut e_end = 0.0;
    sys.integrate(vec![0.0; n], vec![0.0; n], 0.0, 1e-5, 20_000, |_, s| {
        if let Some((q, v)) = &prev {
            let dq: Vec<f64> = (0..n).map(|i| s.q[i] - q[i]).collect();
            let vbar: Vec<f64> = (0..n).map(|i| 0.5 * (s.v[i] + v[i])).collect();
            work += gearflex::linalg::dot(&f, &dq);
            let cv = gearflex::linalg::matvec(&sys.damping, &vbar);
            lost += gearflex::linalg::dot(&cv, &dq);
            // the mesh damping force c delta' over the step
            let m = &sys.meshes[0];
            lost += m.damping_n_s_per_m * m.delta(&vbar) * m.delta(&dq);
        }
        prev = Some((s.q.clone(), s.v.clone()));
        e_end = sys.energy_j(&s.q, &s.v);
    })
    .unwrap();
    let err = (work - (e_end - e0) - lost) / work;
    println!("work {work:.6e} J, stored {e_end:.6e} J, dissipated {lost:.6e} J, balance {err:e}");
    assert!(lost > 0.01 * work);
    assert!(err.abs() < 1e-6, "{err}");
}

#[test]
fn a_stiff_flexible_mesh_tends_to_the_rigid_gear_pair() {
    // the geared 4-inertia chain with the rigid pair replaced by a mesh spring of base
    // radii 20 / 60 mm: as k grows its two lowest elastic modes tend to OpenTorsion's
    let text = |k: f64| {
        format!(
            r#"
name = "chain4 flexible"
inertias = [
  {{ name = "d0", inertia_kg_m2 = 0.02 }},
  {{ name = "g1", inertia_kg_m2 = 0.005 }},
  {{ name = "g2", inertia_kg_m2 = 0.03 }},
  {{ name = "d3", inertia_kg_m2 = 0.1 }},
]
shafts = [
  {{ name = "k1", between = ["d0", "g1"], stiffness_nm_per_rad = 2.0e4 }},
  {{ name = "k2", between = ["g2", "d3"], stiffness_nm_per_rad = 5.0e4 }},
]
meshes = [{{ name = "m", driver = "g1", driven = "g2", driver_base_radius_m = 0.02, driven_base_radius_m = 0.06, stiffness_n_per_m = {k:e} }}]
"#
        )
    };
    let ot = freqs(&reference()["chain4_hz"]);
    let mut last = f64::MAX;
    for k in [1e9, 1e10, 1e11] {
        let spec = TorsionalSpec::parse(&text(k), "f.toml").unwrap();
        let (f, _) = TorsionalModel::new(&spec).unwrap().modes().unwrap();
        assert_eq!(f.len(), 4);
        let err = (f[1] / ot[1] - 1.0).abs().max((f[2] / ot[2] - 1.0).abs());
        assert!(err < last, "k {k:e}: {err} not below {last}");
        last = err;
    }
    assert!(last < 1e-4, "{last}");
}

#[test]
fn dormand_prince_with_events_agrees_with_newmark() {
    // the backlash model from rest on the coast flank, motor torque only, 30 ms:
    // free flight, impact, rattle in the backlash. The explicit adaptive path (events at
    // every flank contact) and the implicit Newmark path must agree
    use gearflex::integrate::dopri::DopriSettings;
    use gearflex::train::lumped_dopri::integrate_dopri;
    let b = 50e-6;
    let spec = meshed(b, 0.0);
    let model = TorsionalModel::new(&spec).unwrap();
    let mut sys = model.lumped_system(&spec).unwrap();
    sys.constant_load = vec![2.0, 0.0, 0.0, 0.0];
    let n = sys.n_dofs();
    let mut q0 = vec![0.0; n];
    q0[0] = -b / 0.02;
    q0[1] = -b / 0.02;
    let t_end = 0.03;
    let mut dp_end = (vec![], vec![]);
    let settings = DopriSettings {
        rtol: 1e-10,
        atol: 1e-14,
        ..DopriSettings::default()
    };
    let stats = integrate_dopri(
        &sys,
        &q0,
        &vec![0.0; n],
        0.0,
        t_end,
        &settings,
        |_, q, v| {
            dp_end = (q.to_vec(), v.to_vec());
        },
    )
    .unwrap();
    let expected = (2.0 * (b / 0.02) * 0.011 / 2.0f64).sqrt();
    let first = stats.events_s[0];
    println!(
        "DP: {} accepted, {} rejected, {} events, first at {first:.7} s (kinematic {expected:.7} s)",
        stats.accepted,
        stats.rejected,
        stats.events_s.len()
    );
    // the first event is the drive flanks meeting (the coast flanks part at t = 0+ too,
    // exactly on the kink, which is not a sign change)
    assert!(
        (first / expected - 1.0).abs() < 2e-3,
        "{first} vs {expected}"
    );
    let dt = 2e-7;
    let mut nm_end = (vec![], vec![]);
    sys.integrate(
        q0.clone(),
        vec![0.0; n],
        0.0,
        dt,
        (t_end / dt).round() as usize,
        |_, s| {
            nm_end = (s.q.clone(), s.v.clone());
        },
    )
    .unwrap();
    for i in 0..n {
        let (a, b) = (dp_end.1[i], nm_end.1[i]);
        println!("speed {i}: DP {a:.6} Newmark {b:.6} rad/s");
        assert!(
            (a - b).abs() < 2e-3 * (a.abs() + b.abs()).max(1.0),
            "dof {i}: {a} vs {b}"
        );
    }
}
