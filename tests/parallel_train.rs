//! Seed 002's simplified modelling of parallel-shaft trains (issue 7, item 5):
//! the complete and the simplified lumped models against closed-form limits, and
//! against each other on the built-in scenario.

use gearflex::train::simplify::{simplified_model, SimplifyOptions};
use gearflex::train::{Train, TrainSpec};

/// The built-in spec with every mesh and support made stiff by `factor`.
fn stiffened(factor: f64) -> TrainSpec {
    let mut spec = TrainSpec::builtin();
    for s in &mut spec.shafts {
        s.bearing_stiffness_n_per_m *= factor;
        s.housing_stiffness_n_per_m = s.housing_stiffness_n_per_m.map(|k| k * factor);
    }
    for m in &mut spec.meshes {
        m.mean_stiffness_n_per_m = Some(1.5e9 * factor);
    }
    spec
}

/// Teeth of the built-in train, motor side first, by hand from models/parallel_train.toml.
const TEETH: [(u32, u32); 5] = [(19, 31), (31, 43), (21, 33), (33, 47), (23, 53)];

#[test]
fn rigid_train_limit_is_the_three_inertia_chain() {
    let spec = stiffened(1e5);
    let train = Train::new(&spec).unwrap();
    // speed ratios per shaft by hand: S1, I1, S2, I2, S3, S4
    let mut rho = vec![1.0];
    for (za, zb) in TEETH {
        let last = *rho.last().unwrap();
        rho.push(last * za as f64 / zb as f64);
    }
    for (s, r) in train.shafts.iter().zip(&rho) {
        assert!(
            (s.speed_ratio - r).abs() < 1e-14,
            "{} {}",
            s.name,
            s.speed_ratio
        );
    }
    // the train's inertia referred to the motor, J = sum J_s rho_s^2
    let j_train: f64 = train
        .shafts
        .iter()
        .zip(&rho)
        .map(|(s, r)| s.inertia_kg_m2 * r * r)
        .sum();
    let r_out = rho[5];
    let j1 = spec.motor.inertia_kg_m2;
    let j3 = spec.output.load_inertia_kg_m2 * r_out * r_out;
    let k1 = spec.motor.shaft_stiffness_nm_per_rad;
    let k2 = spec.output.connecting_stiffness_nm_per_rad * r_out * r_out;
    // free-free chain J1 -k1- J2 -k2- J3: J1 J2 J3 w^4 - (k1 J3 (J1+J2) + k2 J1 (J2+J3)) w^2
    //   + k1 k2 (J1+J2+J3) = 0
    let (a, b, c) = (
        j1 * j_train * j3,
        k1 * j3 * (j1 + j_train) + k2 * j1 * (j_train + j3),
        k1 * k2 * (j1 + j_train + j3),
    );
    let disc = (b * b - 4.0 * a * c).sqrt();
    let f = |w2: f64| w2.sqrt() / std::f64::consts::TAU;
    let expected = [f((b - disc) / (2.0 * a)), f((b + disc) / (2.0 * a))];
    let complete = train
        .complete_model()
        .unwrap()
        .system
        .natural_frequencies_hz()
        .unwrap();
    let simplified = simplified_model(&train, &SimplifyOptions::default())
        .unwrap()
        .system
        .natural_frequencies_hz()
        .unwrap();
    println!(
        "expected {expected:?}\ncomplete {:?}\nsimplified {:?}",
        &complete[..4],
        &simplified[..4]
    );
    for (i, e) in expected.iter().enumerate() {
        assert!(
            (complete[i + 1] / e - 1.0).abs() < 1e-4,
            "complete mode {}: {} vs {e}",
            i + 1,
            complete[i + 1]
        );
        assert!(
            (simplified[i + 1] / e - 1.0).abs() < 1e-4,
            "simplified mode {}: {} vs {e}",
            i + 1,
            simplified[i + 1]
        );
    }
}

/// Static twist [rad] between motor and load of a model under the rated torque: the
/// motor angle held at zero, the rated motor torque at the motor and the matching
/// output torque at the load.
fn static_twist(train: &Train, model: &gearflex::train::Model) -> f64 {
    let n = model.n_dofs();
    let mut f = vec![0.0; n];
    f[model.motor_dof] = train.spec.motor.rated_torque_nm;
    f[model.load_dof] = -train.rated_output_torque_nm();
    let q = model.system.static_deflection(&f, model.motor_dof).unwrap();
    // load angle referred to the motor (positive: the load lags)
    -q[model.load_dof] / train.shafts.last().unwrap().speed_ratio
}

#[test]
fn static_compliance_of_the_chain() {
    // supports made rigid, constant mesh stiffness: the motor-to-load compliance
    // referred to the motor is 1/k_m + sum_j 1 / (k_j (r_b,j rho_j)^2) + 1 / (k_cs rho_out^2)
    // (a mesh of stiffness k at base-circle speed v per unit motor speed acts on the
    // motor as a torsional spring k v^2).
    // Motor and connecting shafts stiff too, so that the meshes dominate the sum.
    let mut spec = TrainSpec::builtin();
    for s in &mut spec.shafts {
        s.bearing_stiffness_n_per_m = 1e16;
        s.housing_stiffness_n_per_m = None;
    }
    spec.motor.shaft_stiffness_nm_per_rad = 1e12;
    spec.output.connecting_stiffness_nm_per_rad = 1e12;
    let k_mesh = [1.1e9, 1.3e9, 1.6e9, 1.7e9, 2.2e9];
    for (m, k) in spec.meshes.iter_mut().zip(k_mesh) {
        m.mean_stiffness_n_per_m = Some(k);
    }
    let train = Train::new(&spec).unwrap();
    // driver base radii by hand: r_b = z m cos(20 deg) / 2, driver speed ratios by hand
    let c20 = 20f64.to_radians().cos();
    let drivers = [
        (19u32, 0.005, 1.0),
        (31, 0.005, 19.0 / 31.0),
        (21, 0.006, 19.0 / 43.0),
        (33, 0.006, 19.0 / 43.0 * 21.0 / 33.0),
        (23, 0.008, 19.0 / 43.0 * 21.0 / 47.0),
    ];
    let rho_out = 19.0 / 43.0 * 21.0 / 47.0 * 23.0 / 53.0;
    let mut compliance = 1.0 / spec.motor.shaft_stiffness_nm_per_rad
        + 1.0 / (spec.output.connecting_stiffness_nm_per_rad * rho_out * rho_out);
    for ((z, m, rho), k) in drivers.iter().zip(k_mesh) {
        let rb = 0.5 * *z as f64 * m * c20;
        compliance += 1.0 / (k * (rb * rho).powi(2));
    }
    let expected = spec.motor.rated_torque_nm * compliance;
    let complete = static_twist(&train, &train.complete_model().unwrap());
    // the supports still add ~1e-7 of the mesh compliance
    assert!(
        (complete / expected - 1.0).abs() < 1e-6,
        "complete {complete} vs {expected}"
    );
    // the energy-equivalent mesh keeps it exactly, for every reserved pair
    for m in &train.meshes {
        let opts = SimplifyOptions {
            reserved_mesh: Some(m.name.clone()),
            ..Default::default()
        };
        let s = static_twist(&train, &simplified_model(&train, &opts).unwrap());
        assert!(
            (s / expected - 1.0).abs() < 1e-6,
            "reserved {}: {s} vs {expected}",
            m.name
        );
    }
}

#[test]
fn support_energy_keeps_the_static_compliance_with_flexible_supports() {
    // real (flexible) supports: the support strain energy of the removed meshes is what
    // Eq. 6 alone loses; with it the simplified model has the complete one's static
    // twist; without it the twist is too small
    let spec = TrainSpec::builtin();
    let train = Train::new(&spec).unwrap();
    let complete = static_twist(&train, &train.complete_model().unwrap());
    for m in &train.meshes {
        let with = SimplifyOptions {
            reserved_mesh: Some(m.name.clone()),
            support_energy: true,
            ..Default::default()
        };
        let without = SimplifyOptions {
            support_energy: false,
            ..with.clone()
        };
        let s = static_twist(&train, &simplified_model(&train, &with).unwrap());
        let s0 = static_twist(&train, &simplified_model(&train, &without).unwrap());
        // the mesh stiffness is read at mesh position 0 in both models; the support
        // share is exact to round-off
        assert!(
            (s / complete - 1.0).abs() < 1e-9,
            "reserved {}: {s} vs {complete}",
            m.name
        );
        assert!(
            s0 < 0.9 * complete,
            "reserved {}: Eq. 6 alone {s0} vs {complete}",
            m.name
        );
    }
}

use gearflex::train::compare::{amplitude_at, compare, Scenario};

#[test]
fn simplified_model_converges_as_the_removed_parts_stiffen() {
    // meshes and supports 100 x stiffer: the compliance seed 002 redistributes becomes
    // negligible against the motor and connecting shafts, so both simplifications must
    // reproduce the complete model's low-frequency response
    let mut spec = TrainSpec::builtin();
    for s in &mut spec.shafts {
        s.bearing_stiffness_n_per_m *= 100.0;
        s.housing_stiffness_n_per_m = s.housing_stiffness_n_per_m.map(|k| k * 100.0);
    }
    for m in &mut spec.meshes {
        m.mean_stiffness_n_per_m = Some(1.5e11);
    }
    let train = Train::new(&spec).unwrap();
    let sc = Scenario {
        duration_s: 0.8,
        ..Scenario::default()
    };
    let variants = [
        SimplifyOptions::default(),
        SimplifyOptions {
            support_energy: true,
            ..Default::default()
        },
    ];
    let cmp = compare(&train, &variants, &sc).unwrap();
    println!("{}", cmp.table());
    for v in &cmp.variants {
        assert!(
            v.connecting_torque.dynamic_rms < 0.01,
            "{}: {:?}",
            v.result.label,
            v.connecting_torque
        );
        assert!(
            v.motor_speed.dynamic_rms < 0.01,
            "{}: {:?}",
            v.result.label,
            v.motor_speed
        );
        let f = (v.result.natural_frequencies_hz[1] / cmp.complete.natural_frequencies_hz[1] - 1.0)
            .abs();
        assert!(f < 2e-3, "{}: first mode off by {f}", v.result.label);
    }
}

#[test]
fn built_in_train_complete_vs_simplified() {
    // the documented comparison (README, examples/parallel_simplification.rs)
    let train = Train::new(&TrainSpec::builtin()).unwrap();
    let variants = [
        SimplifyOptions::default(),
        SimplifyOptions {
            support_energy: true,
            ..Default::default()
        },
    ];
    let cmp = compare(&train, &variants, &Scenario::default()).unwrap();
    println!("{}", cmp.table());
    let (seed, ours) = (&cmp.variants[0], &cmp.variants[1]);
    assert_eq!(cmp.complete.dofs, 20);
    assert_eq!(seed.result.dofs, 8);
    let f1 = |v: &gearflex::train::compare::Variant| {
        v.result.natural_frequencies_hz[1] / cmp.complete.natural_frequencies_hz[1] - 1.0
    };
    // power balance: the mean connecting torque is the mean load in every model
    for v in &cmp.variants {
        assert!(
            v.connecting_torque.mean.abs() < 1e-3,
            "{:?}",
            v.connecting_torque
        );
    }
    // seed 002 as written loses the removed pairs' support compliance: first mode too high
    assert!(f1(seed) > 0.05, "seed 002 first mode error {}", f1(seed));
    // with the support energy the first mode and the low-frequency signals are kept
    assert!(f1(ours).abs() < 0.01, "first mode error {}", f1(ours));
    assert!(
        ours.connecting_torque.dynamic_rms < 0.10,
        "{:?}",
        ours.connecting_torque
    );
    assert!(
        ours.motor_speed.dynamic_rms < 0.05,
        "{:?}",
        ours.motor_speed
    );
    assert!(ours.connecting_torque.dynamic_rms < seed.connecting_torque.dynamic_rms);
}

#[test]
fn single_bin_amplitude_of_a_sinusoid() {
    let t: Vec<f64> = (0..20000).map(|i| i as f64 * 1e-4).collect();
    let x: Vec<f64> = t
        .iter()
        .map(|&t| {
            5.0 + 3.0 * (2.0 * std::f64::consts::PI * 112.0 * t + 0.4).sin()
                + 0.5 * (2.0 * std::f64::consts::PI * 229.0 * t).cos()
        })
        .collect();
    assert!((amplitude_at(&t, &x, 112.0) - 3.0).abs() < 1e-3);
    assert!((amplitude_at(&t, &x, 229.0) - 0.5).abs() < 1e-3);
    assert!(amplitude_at(&t, &x, 170.0) < 1e-3);
}

fn err_of(edit: impl FnOnce(&mut TrainSpec)) -> String {
    let mut spec = TrainSpec::builtin();
    edit(&mut spec);
    match Train::new(&spec) {
        Ok(_) => panic!("accepted"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn bad_trains_are_refused_with_the_culprit_named() {
    let e = err_of(|s| s.gears[3].shaft = "S9".into());
    assert!(e.contains("S9") && e.contains("gears[3]"), "{e}");
    let e = err_of(|s| s.meshes[3].driver = "G55".into());
    assert!(
        e.contains("G55") && e.contains("meshes[3] (M4).driver"),
        "{e}"
    );
    let e = err_of(|s| s.meshes[2].driven = "G3".into());
    assert!(e.contains("meshes[2]") && e.contains("same shaft"), "{e}");
    let e = err_of(|s| s.meshes[1].driven = "G1".into());
    assert!(e.contains("meshes[1]") && e.contains("loop"), "{e}");
    let e = err_of(|s| s.gears[4].module_m = 0.007);
    assert!(e.contains("meshes[2]") && e.contains("modules"), "{e}");
    let e = err_of(|s| {
        s.meshes.remove(4);
    });
    assert!(e.contains("S3") && e.contains("does not reach"), "{e}");
    let e = err_of(|s| s.motor.synchronous_speed_rpm = 1400.0);
    assert!(e.contains("motor.synchronous_speed_rpm"), "{e}");
    let e = err_of(|s| s.shafts[2].bearing_stiffness_n_per_m = -1.0);
    assert!(
        e.contains("shafts[2] (S2).bearing_stiffness_n_per_m"),
        "{e}"
    );
    let e = err_of(|s| s.meshes[0].backlash_m = f64::NAN);
    assert!(e.contains("meshes[0] (M1).backlash_m"), "{e}");
    let e = err_of(|s| {
        let mut extra = s.shafts[1].clone();
        extra.name = "X".into();
        s.shafts.push(extra);
    });
    assert!(
        e.contains("(X)") && e.contains("not on the power path"),
        "{e}"
    );
    let e = err_of(|s| {
        let mut m = s.meshes[0].clone();
        m.name = "M1b".into();
        m.driven = "G5".into();
        s.meshes.push(m);
    });
    assert!(e.contains("M1b") && e.contains("two meshes"), "{e}");
    // unknown keys in a file, with the line
    let text = gearflex::train::DEFAULT_TRAIN_TOML.replace(
        "rated_torque_nm = 600.0",
        "rated_torque_nm = 600.0\nrated_power_kw = 93.0",
    );
    let e = TrainSpec::parse(&text, "t.toml").unwrap_err().to_string();
    assert!(
        e.contains("t.toml") && e.contains("rated_power_kw") && e.contains("line"),
        "{e}"
    );
    // options
    let train = Train::new(&TrainSpec::builtin()).unwrap();
    let e = simplified_model(
        &train,
        &SimplifyOptions {
            reserved_mesh: Some("M9".into()),
            ..Default::default()
        },
    );
    assert!(e.err().unwrap().to_string().contains("M9"));
    let e = simplified_model(
        &train,
        &SimplifyOptions {
            energy_transmission: 1.5,
            ..Default::default()
        },
    );
    assert!(e.err().unwrap().to_string().contains("energy_transmission"));
    let e = compare(
        &train,
        &[SimplifyOptions::default()],
        &Scenario {
            dt_s: 0.0,
            ..Scenario::default()
        },
    );
    assert!(e.err().unwrap().to_string().contains("dt_s"));
}

/// A train mesh that gives no stiffness carries the potential-energy table of its
/// standard spur teeth (since 2026-12-24; the ISO 6336 stand-in before). Checked
/// against ISO 6336-1's closed-form mean mesh stiffness `c_gamma_alpha b` of the same
/// gears (an independent formula) with `C_M = 1`: the theoretical stiffness of solid
/// gears, which is what a potential-energy model computes (ISO's `C_M = 0.8` is its
/// correction towards measured gears; against `c'` with it the gaps are +17 to +22 %,
/// the bound below was set before that was measured). Every mesh within 15 %
/// (measured -2.8 to -6.5 %), the table varying over the mesh cycle (single and
/// double contact), and the same teeth computed at 0.1x and 10x the torque giving the
/// same mean to 1e-9 (the STE of unrelieved teeth is linear in the torque, which the
/// table's one torque row relies on).
#[test]
fn train_meshes_carry_the_potential_energy_stiffness_of_their_teeth() {
    use gearflex::tooth::involute::{GearSpec, PairSpec};
    use gearflex::tooth::iso6336::Iso6336Pair;
    let spec = TrainSpec::builtin();
    assert!(spec
        .meshes
        .iter()
        .all(|m| m.mean_stiffness_n_per_m.is_none()));
    let train = Train::new(&spec).unwrap();
    let mut gaps = vec![];
    for (j, m) in train.meshes.iter().enumerate() {
        assert_eq!((m.teeth[0], m.teeth[1]), TEETH[j]);
        assert!(
            m.table.label.starts_with("potential-energy"),
            "{}",
            m.table.label
        );
        let gear = |i: usize| {
            let name = [&spec.meshes[j].driver, &spec.meshes[j].driven][i];
            spec.gears.iter().find(|g| &g.name == name).unwrap()
        };
        let b = gear(0).face_width_m.min(gear(1).face_width_m);
        let iso = Iso6336Pair::new(
            &PairSpec {
                module_m: gear(0).module_m,
                pressure_angle_deg: gear(0).pressure_angle_deg,
                helix_angle_deg: 0.0,
                face_width_m: b,
                centre_distance_m: None,
                pinion: GearSpec::standard(m.teeth[0]),
                gear: GearSpec::standard(m.teeth[1]),
            },
            [None, None],
            None,
        )
        .unwrap();
        let c_m = iso.factors().c_m;
        assert_eq!(c_m, 0.8);
        let iso_theoretical = iso.mean_mesh_stiffness_n_per_m() / c_m;
        let t = 1.0e5 * b * m.base_radii_m[0];
        let pe = m.table.mean_stiffness(t);
        eprintln!(
            "{}: potential energy {pe:.4e} N/m, ISO 6336 with C_M = 1 {iso_theoretical:.4e} N/m ({:+.1} %; {:+.1} % against C_M = 0.8)",
            m.name,
            100.0 * (pe / iso_theoretical - 1.0),
            100.0 * (pe / (c_m * iso_theoretical) - 1.0)
        );
        gaps.push((m.name.clone(), pe / iso_theoretical - 1.0));
        let ks: Vec<f64> = (0..50)
            .map(|i| m.table.stiffness(i as f64 / 50.0, t))
            .collect();
        let (lo, hi) = ks
            .iter()
            .fold((f64::INFINITY, 0.0f64), |(a, b), &k| (a.min(k), b.max(k)));
        assert!(hi > 1.2 * lo, "{}: {lo} .. {hi}", m.name);
        // the one torque row holds at every load: the same teeth computed at 0.1x and
        // 10x that torque give the same mean stiffness
        let pf = gearflex::tooth::tables::standard_pair_file(
            m.teeth[0],
            m.teeth[1],
            gear(0).module_m,
            gear(0).pressure_angle_deg,
            0.0,
            b,
        );
        let (_, other) = pf.compute(&[0.1 * t, 10.0 * t]).unwrap();
        for i in 0..2 {
            let k = other.mean_stiffness(i);
            assert!(
                (k / pe - 1.0).abs() < 1e-9,
                "{}: {k} at row {i} vs {pe}",
                m.name
            );
        }
    }
    for (name, gap) in &gaps {
        assert!(gap.abs() < 0.15, "{name}: {gap:+.3}");
    }
}
