//! The rapier/parry contact path (issue 6): tooth solids against the exact involute
//! geometry, free flight across the backlash, steady ratio, energy balance.

use gearflex::contact::gear_solid::{GearSolid, MeshGeometry};

fn stage1(thinning: f64, segments: usize) -> MeshGeometry {
    let a = 20f64.to_radians();
    let g1 = GearSolid::new(18, 0.25e-3, a, 3e-3, thinning, segments).unwrap();
    let g2 = GearSolid::new(90, 0.25e-3, a, 3e-3, thinning, segments).unwrap();
    MeshGeometry::new(g1, g2, [0.0, 0.0], 0.3, 0.0)
}

#[test]
fn contact_depth_is_the_involute_overlap() {
    // zero backlash at the standard centre distance: both flanks touch. Turning the
    // pinion by d_theta on top of the kinematic rotation pushes every engaged flank
    // pair in by r_b1 d_theta along the line of action (conjugate involutes): the exact
    // 2D overlap, wherever the contact point lies on the path of contact. Beyond the
    // path's ends (tip corner on flank) that formula does not hold and is not tested.
    let segments = 96;
    let mesh = stage1(0.0, segments);
    let (g1, g2) = (&mesh.gears[0], &mesh.gears[1]);
    let rb1 = g1.base_radius_m;
    let a = g1.pitch_radius_m + g2.pitch_radius_m;
    let alpha = 20f64.to_radians();
    // path of contact along the line of action, measured from gear 1's tangent point
    let s_a = a * alpha.sin() - (g2.tip_radius_m.powi(2) - g2.base_radius_m.powi(2)).sqrt();
    let s_e = (g1.tip_radius_m.powi(2) - rb1.powi(2)).sqrt();
    // the ends of the path (within 20 % of its length) are left out: there the polygon's
    // tip corner, not the conjugate flank point, makes the first contact
    let margin = 0.2 * (s_e - s_a);
    let ratio = 18.0 / 90.0;
    let mut worst: f64 = 0.0;
    let mut tested = 0;
    let mut two = 0;
    for depth in [0.5e-6, 1e-6, 3e-6] {
        for i in 0..60 {
            let phi = i as f64 / 60.0 * g1.pitch_angle_rad();
            let theta = [phi + depth / rb1, -phi * ratio];
            let (cs, _) = mesh.contacts(theta);
            assert!(!cs.is_empty(), "no contact at phi {phi}");
            for c in &cs {
                let r = (c.point_m[0].powi(2) + c.point_m[1].powi(2)).sqrt();
                let s = (r * r - rb1 * rb1).max(0.0).sqrt();
                if s < s_a + margin || s > s_e - margin {
                    continue;
                }
                tested += 1;
                worst = worst.max((c.depth_m / depth - 1.0).abs());
                // the normal is the line of action: 70 deg from the centre line
                let cos = c.normal[0] * 0.3f64.cos() + c.normal[1] * 0.3f64.sin();
                assert!((cos.abs().acos() - (90f64 - 20.0).to_radians()).abs() < 0.01, "normal {:?} s {s:e} range {s_a:e}..{s_e:e} depth {:e} of {depth:e} teeth {:?} phi {phi}", c.normal, c.depth_m, c.teeth);
            }
            if cs.iter().filter(|c| c.depth_m > 0.9 * depth).count() >= 2 {
                two += 1;
            }
        }
    }
    println!("{tested} contacts tested, worst relative depth error {worst:e}, {two} positions in double contact");
    assert!(tested > 100, "{tested}");
    assert!(worst < 0.01, "depth error {worst}");
    // contact ratio 1.6: about 60 % of the positions have two pairs engaged
    assert!(two > 80 && two < 160, "{two}");
}

use gearflex::contact::{run, Chain, ChainSpec, RunSettings};

/// One stage of seed 001 (gears 1 and 2) between a motor and a load, torque drive.
fn one_stage(torque_nm: f64, load_torque_nm: f64, damping: f64) -> ChainSpec {
    let text = format!(
        r#"
name = "one stage"
motor_inertia_kg_m2 = 1e-5
[drive]
kind = "torque"
torque_nm = {torque_nm}
[[stages]]
module_m = 0.25e-3
backlash_m = 15.48e-6
start_on_coast_flank = true
impact = {{ stiffness = 4.7e9, exponent = 1.5, max_damping_n_s_per_m = {damping}, damping_depth_m = 1e-7 }}
pinion = {{ name = "gear1", teeth = 18, face_width_m = 3e-3, density_kg_per_m3 = 7900.0 }}
gear = {{ name = "gear2", teeth = 90, face_width_m = 3e-3, density_kg_per_m3 = 4500.0 }}
[[shafts]]
stiffness_nm_per_rad = 20.0
[[shafts]]
stiffness_nm_per_rad = 50.0
[load]
inertia_kg_m2 = 1e-5
torque_nm = {load_torque_nm}
"#
    );
    ChainSpec::parse(&text, "one_stage.toml").unwrap()
}

#[test]
fn free_flight_across_the_backlash_takes_the_kinematic_time() {
    // from rest with the coast flanks touching, the motor torque T turns motor + gear 1
    // (J) freely through the circular backlash angle j / r_p1; first contact at
    // t = sqrt(2 dtheta J / T)
    let spec = one_stage(8.74e-5, 0.0, 20.0);
    let chain = Chain::new(&spec).unwrap();
    let j = chain.inertias_kg_m2[0] + chain.inertias_kg_m2[1];
    // the circular backlash angle less the start clearance
    let dtheta = (1.0 - gearflex::contact::COAST_START_CLEARANCE) * 15.48e-6 / 2.25e-3;
    let t_expected = (2.0 * dtheta * j / 8.74e-5).sqrt();
    let r = run(
        &chain,
        &RunSettings {
            dt_s: 2e-6,
            duration_s: 1.2 * t_expected,
            sample_every: 1,
        },
        |_| {},
    )
    .unwrap();
    // the coast flanks touch at t = 0 (zero depth); the drive flanks meet after the
    // first stretch without contact
    let free = r.mesh_pairs[0]
        .iter()
        .position(|&p| p == 0)
        .expect("never free");
    let k = free
        + r.mesh_pairs[0][free..]
            .iter()
            .position(|&p| p > 0)
            .expect("no contact");
    assert!(r.t_s[free] < 0.05 * t_expected);
    let t_contact = r.t_s[k];
    println!("first contact {t_contact:.6} s, kinematic {t_expected:.6} s (J = {j:e})");
    assert!(
        (t_contact / t_expected - 1.0).abs() < 0.01,
        "{t_contact} vs {t_expected}"
    );
}

#[test]
fn energy_balance_of_a_run() {
    // torque drive against half its ratio-matched load torque, from rest through the
    // backlash impact: the work of drive and load = kinetic + springs + contact elastic
    // energy + contact and shaft damping losses
    let ratio = 18.0 / 90.0;
    let spec = one_stage(2e-3, 0.5 * 2e-3 / ratio, 20.0);
    let chain = Chain::new(&spec).unwrap();
    let r = run(
        &chain,
        &RunSettings {
            dt_s: 1e-6,
            duration_s: 0.06,
            sample_every: 10,
        },
        |_| {},
    )
    .unwrap();
    let stored = r.final_energy_j;
    let lost = r.contact_dissipation_j + r.shaft_dissipation_j;
    let err = (r.input_work_j - stored - lost) / r.input_work_j;
    println!(
        "work {:e} J, stored {stored:e}, contact damping {:e}, shaft damping {:e}, balance {err:e}",
        r.input_work_j, r.contact_dissipation_j, r.shaft_dissipation_j
    );
    assert!(r.contact_dissipation_j > 0.0);
    assert!(err.abs() < 1e-3, "energy balance off by {err}");
}

/// The stage driven at a prescribed speed [rad/s] against a load torque [N m].
fn one_stage_speed(speed: f64, load_torque_nm: f64) -> ChainSpec {
    let mut spec = one_stage(0.0, load_torque_nm, 20.0);
    spec.drive = gearflex::contact::DriveSpec::Speed {
        speed_rad_s: speed,
        ramp_s: 0.01,
        brake_at_s: None,
    };
    spec
}

#[test]
fn steady_speed_ratio_is_the_tooth_ratio() {
    // 30 rad/s in, 0.2 N m on the load (the teeth stay in contact): over 0.2 s (17 mesh cycles) the mean speed
    // ratio gear 2 / gear 1 is the tooth ratio
    let ratio = 18.0 / 90.0;
    let chain = Chain::new(&one_stage_speed(30.0, 0.2)).unwrap();
    let r = run(
        &chain,
        &RunSettings {
            dt_s: 1e-6,
            duration_s: 0.25,
            sample_every: 10,
        },
        |_| {},
    )
    .unwrap();
    // over a whole number of mesh cycles (17 at 30 rad/s), so that the periodic
    // transmission error is the same at both ends
    let k0 = r.t_s.iter().position(|&t| t >= 0.05).unwrap();
    let mesh_period = 2.0 * std::f64::consts::PI / 18.0 / 30.0;
    let k1 = k0 + (17.0 * mesh_period / (r.t_s[1] - r.t_s[0])).round() as usize;
    let d1 = r.angles_rad[1][k1] - r.angles_rad[1][k0];
    let d2 = r.angles_rad[2][k1] - r.angles_rad[2][k0];
    let measured = -d2 / d1;
    println!("ratio {measured:.8} (tooth ratio {ratio}), gear 1 turned {d1:.4} rad");
    assert!(d1 > 5.0, "{d1}");
    assert!((measured / ratio - 1.0).abs() < 1e-4, "{measured}");
}

use gearflex::contact::cross_check::{
    backlash_crossing_time, contact_signals, spring_signals, window_stats,
};

#[test]
fn spring_model_and_contact_path_agree() {
    // (1) start-up from the coast flank under a torque: the backlash crossing time
    let chain = Chain::new(&one_stage(8.74e-5, 0.0, 20.0)).unwrap();
    let settings = RunSettings {
        dt_s: 2e-6,
        duration_s: 0.045,
        sample_every: 1,
    };
    let c = contact_signals(&chain, &settings).unwrap();
    let (s, _) = spring_signals(
        &chain,
        &RunSettings {
            dt_s: 5e-6,
            duration_s: 0.045,
            sample_every: 1,
        },
    )
    .unwrap();
    let (tc, ts) = (
        backlash_crossing_time(&c, 0).unwrap(),
        backlash_crossing_time(&s, 0).unwrap(),
    );
    println!("backlash crossing: contact {tc:.6} s, spring {ts:.6} s");
    assert!((tc / ts - 1.0).abs() < 0.02, "{tc} vs {ts}");
    // (2) steady speed against a load: mesh-force rms
    let chain = Chain::new(&one_stage_speed(30.0, 0.2)).unwrap();
    let c = contact_signals(
        &chain,
        &RunSettings {
            dt_s: 1e-6,
            duration_s: 0.15,
            sample_every: 10,
        },
    )
    .unwrap();
    let (s, model) = spring_signals(
        &chain,
        &RunSettings {
            dt_s: 5e-6,
            duration_s: 0.15,
            sample_every: 2,
        },
    )
    .unwrap();
    let (mc, rc, sc) = window_stats(&c.t_s, &c.mesh_force_n[0], 0.05, 0.15);
    let (ms, rs, ss) = window_stats(&s.t_s, &s.mesh_force_n[0], 0.05, 0.15);
    println!("stiffness {:?}", model.stiffness);
    println!("mesh force mean/rms/sd: contact {mc:.4} {rc:.4} {sc:.4} N, spring {ms:.4} {rs:.4} {ss:.4} N");
    // the static force: 0.2 N m on gear 2 over its base radius
    let f_static = 0.2 / (0.5 * 90.0 * 0.25e-3 * 20f64.to_radians().cos());
    assert!((mc / f_static - 1.0).abs() < 0.02, "{mc} vs {f_static}");
    assert!((rc / rs - 1.0).abs() < 0.05, "rms {rc} vs {rs}");
}

/// The seed-001 chain file as it stood before the drivetrain file took over the
/// contact path (output shaft 500 N m/rad, 10 N m s/rad; the drivetrain file's is
/// 17.4 N m/rad, 1 N m s/rad, fitted to the paper's braking period).
const OLD_SEED001_CHAIN: &str = r#"
name = "seed001_space_drive"
description = "seed 001 two-stage space drive, contact path; assumptions in the file header"
motor_inertia_kg_m2 = 1e-5
flank_segments = 96

[drive]
kind = "torque"
torque_nm = 8.74e-5

[[stages]]
module_m = 0.25e-3
backlash_m = 15.48e-6
start_on_coast_flank = true
impact = { stiffness = 4.7e9, exponent = 1.5, max_damping_n_s_per_m = 20.0, damping_depth_m = 1e-7 }
pinion = { name = "gear1", teeth = 18, face_width_m = 3e-3, density_kg_per_m3 = 7900.0 }
gear = { name = "gear2", teeth = 90, face_width_m = 3e-3, density_kg_per_m3 = 4500.0 }

[[stages]]
module_m = 0.5e-3
backlash_m = 19.02e-6
start_on_coast_flank = true
centre_line_angle_deg = 30.0
impact = { stiffness = 7.11e9, exponent = 1.5, max_damping_n_s_per_m = 60.0, damping_depth_m = 1e-7 }
pinion = { name = "gear3", teeth = 18, face_width_m = 6e-3, density_kg_per_m3 = 7900.0 }
gear = { name = "gear4", teeth = 360, face_width_m = 6e-3, density_kg_per_m3 = 4500.0 }

[[shafts]]
stiffness_nm_per_rad = 20.0
damping_nm_s_per_rad = 1e-5

[[shafts]]
stiffness_nm_per_rad = 50.0
damping_nm_s_per_rad = 1e-5

[[shafts]]
stiffness_nm_per_rad = 500.0
damping_nm_s_per_rad = 10.0

[load]
inertia_kg_m2 = 25.8
torque_nm = 0.0
"#;

#[test]
fn bad_chains_are_refused_by_name() {
    let base = OLD_SEED001_CHAIN;
    let err = |text: &str| match ChainSpec::parse(text, "c.toml").and_then(|s| Chain::new(&s)) {
        Ok(_) => panic!("accepted"),
        Err(e) => e.to_string(),
    };
    // a missing shaft
    let t = base.replacen(
        "[[shafts]]\nstiffness_nm_per_rad = 20.0\ndamping_nm_s_per_rad = 1e-5\n",
        "",
        1,
    );
    assert!(err(&t).contains("stages + 1 = 3 shafts"), "{}", err(&t));
    // a backlash that leaves no tooth
    let t = base.replace("backlash_m = 15.48e-6", "backlash_m = 4e-4");
    let e = err(&t);
    assert!(
        e.contains("stages[0].pinion (gear1)") && e.contains("pointed"),
        "{e}"
    );
    // a negative impact stiffness
    let t = base.replace("stiffness = 4.7e9", "stiffness = -4.7e9");
    assert!(
        err(&t).contains("stages[0].impact.stiffness"),
        "{}",
        err(&t)
    );
    // an unknown key, with its line
    let t = base.replace(
        "motor_inertia_kg_m2 = 1e-5",
        "motor_inertia_kg_m2 = 1e-5\nmotor_mass = 1.0",
    );
    let e = err(&t);
    assert!(
        e.contains("c.toml") && e.contains("motor_mass") && e.contains("line"),
        "{e}"
    );
    // too few teeth
    let t = base.replace(
        "teeth = 18, face_width_m = 3e-3",
        "teeth = 5, face_width_m = 3e-3",
    );
    assert!(err(&t).contains("teeth"), "{}", err(&t));
}

use gearflex::torsional::TorsionalSpec;

fn seed001_drivetrain(text: &str) -> gearflex::error::Result<ChainSpec> {
    TorsionalSpec::parse(text, "seed001_space_drive.toml")
        .and_then(|s| ChainSpec::from_drivetrain(&s))
}

#[test]
fn the_drivetrain_file_gives_the_seed001_chain() {
    // one file for both paths: the chain read from models/seed001_space_drive.toml is
    // the chain the separate chain file described (geometry, circular backlash, IMPACT
    // laws, coast-flank start, shafts), except the output shaft (see OLD_SEED001_CHAIN)
    let new = seed001_drivetrain(gearflex::contact::SEED001_TOML).unwrap();
    let old = ChainSpec::parse(OLD_SEED001_CHAIN, "old.toml").unwrap();
    let (cn, co) = (Chain::new(&new).unwrap(), Chain::new(&old).unwrap());
    assert_eq!(cn.names, co.names);
    assert_eq!(new.stages.len(), 2);
    for (a, b) in new.stages.iter().zip(&old.stages) {
        assert_eq!(a.module_m, b.module_m);
        assert_eq!(a.pressure_angle_deg, b.pressure_angle_deg);
        assert_eq!(
            (a.pinion.teeth, a.gear.teeth),
            (b.pinion.teeth, b.gear.teeth)
        );
        assert_eq!(
            (a.pinion.face_width_m, a.gear.face_width_m),
            (b.pinion.face_width_m, b.gear.face_width_m)
        );
        assert_eq!(a.impact, b.impact);
        assert_eq!(a.start_on_coast_flank, b.start_on_coast_flank);
        assert_eq!(a.centre_line_angle_deg, b.centre_line_angle_deg);
        // the drivetrain's backlash is along the line of action (5 digits in the file)
        assert!(
            (a.backlash_m / b.backlash_m - 1.0).abs() < 2e-5,
            "{} vs {}",
            a.backlash_m,
            b.backlash_m
        );
    }
    // inertias: the file's 4-digit values against the pitch-circle discs of the old file
    for (a, b) in cn.inertias_kg_m2.iter().zip(&co.inertias_kg_m2) {
        assert!((a / b - 1.0).abs() < 1e-3, "{a} vs {b}");
    }
    for (a, b) in cn.positions_m.iter().zip(&co.positions_m) {
        for k in 0..3 {
            assert!((a[k] - b[k]).abs() < 1e-12, "{a:?} vs {b:?}");
        }
    }
    for (i, (a, b)) in new.shafts.iter().zip(&old.shafts).enumerate() {
        if i < 2 {
            assert_eq!(a.stiffness_nm_per_rad, b.stiffness_nm_per_rad);
            assert_eq!(a.damping_nm_s_per_rad, b.damping_nm_s_per_rad);
        } else {
            assert_eq!(
                (a.stiffness_nm_per_rad, a.damping_nm_s_per_rad),
                (17.4, 1.0)
            );
        }
    }
    match (&new.drive, &old.drive) {
        (
            gearflex::contact::DriveSpec::Torque { torque_nm: a },
            gearflex::contact::DriveSpec::Torque { torque_nm: b },
        ) => assert_eq!(a, b),
        _ => panic!("torque drives expected"),
    }
    assert_eq!(new.load.inertia_kg_m2, old.load.inertia_kg_m2);
    assert_eq!(new.load.torque_nm, old.load.torque_nm);
    assert_eq!(cn.stage_names(), ["pair1", "pair2"]);
}

#[test]
fn drivetrains_the_contact_path_cannot_carry_are_refused_by_name() {
    let base = gearflex::contact::SEED001_TOML;
    let err = |text: &str| match seed001_drivetrain(text).and_then(|s| Chain::new(&s)) {
        Ok(_) => panic!("accepted"),
        Err(e) => e.to_string(),
    };
    // a mesh without its tooth geometry
    let t = base.replacen(
        ",\n    contact = { module_m = 0.25e-3, face_width_m = 3e-3,\n                impact = { stiffness = 4.7e9, exponent = 1.5, max_damping_n_s_per_m = 20.0, damping_depth_m = 1e-7 } } },",
        " },",
        1,
    );
    assert_ne!(t, base);
    let e = err(&t);
    assert!(
        e.contains("meshes.pair1.contact") && e.contains("missing"),
        "{e}"
    );
    // base radii that are not the tooth geometry's (module 0.3 mm)
    let t = base.replace(
        "contact = { module_m = 0.25e-3",
        "contact = { module_m = 0.3e-3",
    );
    let e = err(&t);
    assert!(
        e.contains("meshes.pair1.driver_base_radius_m") && e.contains("base radius"),
        "{e}"
    );
    // a clutch: no counterpart
    let t = format!("{base}\nclutches = [{{ name = \"c\", between = [\"gear2\", \"gear3\"] }}]\n");
    let e = err(&t);
    assert!(
        e.contains("clutches") && e.contains("no counterpart"),
        "{e}"
    );
    // a branch: a second shaft on the load
    let t = base.replace(
        "shafts = [\n",
        "shafts = [\n  { name = \"extra\", between = [\"load\", \"motor\"], stiffness_nm_per_rad = 1.0 },\n",
    );
    let e = err(&t);
    assert!(
        e.contains("inertias.motor") && e.contains("2 shafts"),
        "{e}"
    );
    // a mesh that starts neither on its coast flank nor centred (on the drive flank)
    let t = base.replace(
        "{ name = \"gear2\", inertia_kg_m2 = 3.397e-7, initial_angle_rad = 1.3760e-3 }",
        "{ name = \"gear2\", inertia_kg_m2 = 3.397e-7, initial_angle_rad = 0.0 }",
    );
    assert_ne!(t, base);
    let e = err(&t);
    assert!(e.contains("meshes.pair1 (initial angles)"), "{e}");
    // a moving start
    let t = base.replace(
        "{ name = \"motor\", inertia_kg_m2 = 1.0e-5 }",
        "{ name = \"motor\", inertia_kg_m2 = 1.0e-5, initial_speed_rad_s = 1.0 }",
    );
    let e = err(&t);
    assert!(e.contains("inertias.motor.initial_speed_rad_s"), "{e}");
}

#[test]
fn warm_started_queries_with_gap_skipping_find_the_fresh_contacts() {
    // the run's queries keep work arrays, start GJK from each pair's last direction
    // and skip pairs whose gap bound cannot have closed; along a path of small steps
    // (with a reversal, so flanks part and meet again) they must find the contacts a
    // fresh query finds at every position
    use gearflex::contact::gear_solid::QueryWork;
    let mesh = stage1(5e-6, 64);
    let rb1 = mesh.gears[0].base_radius_m;
    let mut work = QueryWork::default();
    let mut out = Vec::new();
    let (mut compared, mut worst) = (0, 0.0f64);
    let steps = 20_000;
    for i in 0..steps {
        // forward over two tooth pitches and back, the pinion pushed 5 um along the
        // line of action (the backlash is 4.7 um a side) with a wobble of +-4 um, so
        // the flanks meet and part twenty times
        let s = i as f64 / steps as f64;
        let phi = 2.0 * mesh.gears[0].pitch_angle_rad() * (1.0 - (2.0 * s - 1.0).abs());
        let wobble = (5e-6 + 4e-6 * (40.0 * std::f64::consts::PI * s).sin()) / rb1;
        let theta = [phi + wobble, -phi * 18.0 / 90.0];
        mesh.contacts_with(theta, &mut work, &mut out);
        let (fresh, _) = mesh.contacts(theta);
        assert_eq!(
            out.iter().map(|c| c.teeth).collect::<Vec<_>>(),
            fresh.iter().map(|c| c.teeth).collect::<Vec<_>>(),
            "position {i}"
        );
        for (a, b) in out.iter().zip(&fresh) {
            compared += 1;
            worst = worst.max((a.depth_m - b.depth_m).abs() / b.depth_m.max(1e-9));
            let dn = (a.normal[0] - b.normal[0]).hypot(a.normal[1] - b.normal[1]);
            assert!(dn < 1e-6, "normal differs by {dn} at {i}");
        }
    }
    println!(
        "{compared} contacts compared, worst relative depth difference {worst:e}, {} queries skipped",
        work.skipped
    );
    assert!(compared > 10_000, "{compared}");
    assert!(worst < 1e-6, "{worst}");
    assert!(work.skipped > steps, "{}", work.skipped);
}

// ---- the implicit path (trapezoidal rule with Newton, `contact::run_implicit`) ----

use gearflex::contact::run_implicit;

#[test]
fn implicit_free_flight_across_the_backlash_takes_the_kinematic_time() {
    // as the explicit test above, at a step 10x longer than the explicit path's
    let spec = one_stage(8.74e-5, 0.0, 20.0);
    let chain = Chain::new(&spec).unwrap();
    let j = chain.inertias_kg_m2[0] + chain.inertias_kg_m2[1];
    let dtheta = (1.0 - gearflex::contact::COAST_START_CLEARANCE) * 15.48e-6 / 2.25e-3;
    let t_expected = (2.0 * dtheta * j / 8.74e-5).sqrt();
    let r = run_implicit(
        &chain,
        &RunSettings {
            dt_s: 2e-5,
            duration_s: 1.2 * t_expected,
            sample_every: 1,
        },
        |_| {},
    )
    .unwrap();
    let free = r.mesh_pairs[0]
        .iter()
        .position(|&p| p == 0)
        .expect("never free");
    let k = free
        + r.mesh_pairs[0][free..]
            .iter()
            .position(|&p| p > 0)
            .expect("no contact");
    let t_contact = r.t_s[k];
    println!(
        "implicit: first contact {t_contact:.6} s, kinematic {t_expected:.6} s, {:.2} Newton iterations per step, {} unconverged",
        r.newton_iterations as f64 / r.steps as f64,
        r.unconverged_steps
    );
    assert!(
        (t_contact / t_expected - 1.0).abs() < 0.01,
        "{t_contact} vs {t_expected}"
    );
    assert_eq!(r.unconverged_steps, 0);
}

#[test]
fn implicit_energy_balance_converges_with_the_step() {
    // the run of `energy_balance_of_a_run`, through the backlash impact: the
    // trapezoidal rule's balance error must be within the explicit test's 1e-3 at
    // dt 1e-5 s, and shrink with the step
    let ratio = 18.0 / 90.0;
    let spec = one_stage(2e-3, 0.5 * 2e-3 / ratio, 20.0);
    let chain = Chain::new(&spec).unwrap();
    let mut errs = Vec::new();
    for dt in [2e-5, 1e-5, 5e-6] {
        let r = run_implicit(
            &chain,
            &RunSettings {
                dt_s: dt,
                duration_s: 0.06,
                sample_every: 10,
            },
            |_| {},
        )
        .unwrap();
        let stored = r.final_energy_j;
        let lost = r.contact_dissipation_j + r.shaft_dissipation_j;
        let err = (r.input_work_j - stored - lost) / r.input_work_j;
        println!(
            "dt {dt:e}: work {:e} J, stored {stored:e}, contact damping {:e}, shaft damping {:e}, balance {err:e}, {:.2} iterations/step, {} unconverged",
            r.input_work_j, r.contact_dissipation_j, r.shaft_dissipation_j,
            r.newton_iterations as f64 / r.steps as f64, r.unconverged_steps
        );
        assert!(r.contact_dissipation_j > 0.0);
        assert_eq!(r.unconverged_steps, 0);
        errs.push(err.abs());
    }
    assert!(errs[1] < 1e-3, "{errs:?}");
    assert!(errs[2] < errs[0], "{errs:?}");
}

#[test]
fn implicit_and_explicit_paths_agree() {
    // the comparisons of `spring_model_and_contact_path_agree`, with the explicit
    // path in the spring model's place and the same tolerances
    let chain = Chain::new(&one_stage(8.74e-5, 0.0, 20.0)).unwrap();
    let c = contact_signals(
        &chain,
        &RunSettings {
            dt_s: 2e-6,
            duration_s: 0.045,
            sample_every: 1,
        },
    )
    .unwrap();
    let i = gearflex::contact::cross_check::implicit_signals(
        &chain,
        &RunSettings {
            dt_s: 2e-5,
            duration_s: 0.045,
            sample_every: 1,
        },
    )
    .unwrap();
    let (tc, ti) = (
        backlash_crossing_time(&c, 0).unwrap(),
        backlash_crossing_time(&i, 0).unwrap(),
    );
    println!("backlash crossing: explicit {tc:.6} s, implicit {ti:.6} s");
    assert!((tc / ti - 1.0).abs() < 0.02, "{tc} vs {ti}");
    let chain = Chain::new(&one_stage_speed(30.0, 0.2)).unwrap();
    let c = contact_signals(
        &chain,
        &RunSettings {
            dt_s: 1e-6,
            duration_s: 0.15,
            sample_every: 10,
        },
    )
    .unwrap();
    let i = gearflex::contact::cross_check::implicit_signals(
        &chain,
        &RunSettings {
            dt_s: 1e-5,
            duration_s: 0.15,
            sample_every: 1,
        },
    )
    .unwrap();
    let (mc, rc, sc) = window_stats(&c.t_s, &c.mesh_force_n[0], 0.05, 0.15);
    let (mi, ri, si) = window_stats(&i.t_s, &i.mesh_force_n[0], 0.05, 0.15);
    println!("mesh force mean/rms/sd: explicit {mc:.4} {rc:.4} {sc:.4} N, implicit {mi:.4} {ri:.4} {si:.4} N");
    let f_static = 0.2 / (0.5 * 90.0 * 0.25e-3 * 20f64.to_radians().cos());
    assert!((mi / f_static - 1.0).abs() < 0.02, "{mi} vs {f_static}");
    assert!((ri / rc - 1.0).abs() < 0.05, "rms {ri} vs {rc}");
}

/// The model API runs the contact path as the engine does (`gearflex::api::Model::run`
/// with `contact`, which the CLI and the Python package call): the seed-001 file's
/// chain on the implicit path for 20 ms, the same samples to the last bit as
/// `contact::run_implicit` on the chain built from the same file; the columns named
/// `speed:<member>` and `force:<stage>`.
#[test]
fn the_model_api_runs_the_contact_path_as_the_engine_does() {
    use gearflex::api::{ContactPath, Model, RunOptions};
    let r = Model::builtin("seed001_space_drive")
        .unwrap()
        .run(&RunOptions {
            duration_s: Some(0.02),
            contact: Some(ContactPath::Implicit),
            ..Default::default()
        })
        .unwrap();
    let chain = Chain::new(&seed001_drivetrain(gearflex::contact::SEED001_TOML).unwrap()).unwrap();
    let dt = gearflex::contact::IMPLICIT_DEFAULT_DT_S;
    let settings = RunSettings {
        dt_s: dt,
        duration_s: 0.02,
        sample_every: 1,
    };
    let direct = run_implicit(&chain, &settings, |_| {}).unwrap();
    assert_eq!(r.column("time").unwrap(), &direct.t_s[..]);
    for (i, n) in chain.names.iter().enumerate() {
        assert_eq!(
            r.column(&format!("speed:{n}")).unwrap(),
            &direct.speeds_rad_s[i][..],
            "{n}"
        );
    }
    for (j, n) in chain.stage_names().iter().enumerate() {
        assert_eq!(
            r.column(&format!("force:{n}")).unwrap(),
            &direct.mesh_force_n[j][..],
            "{n}"
        );
    }
    let steps = r.diagnostics.iter().find(|f| f.name == "steps").unwrap();
    assert_eq!(steps.value, direct.steps as f64);
    // a run-up model has no contact path
    let err = Model::builtin("seed004")
        .unwrap()
        .run(&RunOptions {
            contact: Some(ContactPath::Spring),
            ..Default::default()
        })
        .unwrap_err()
        .to_string();
    assert!(err.contains("contact path runs a drivetrain file"), "{err}");
}

#[test]
fn seed001_eq12_gives_table4_from_the_materials() {
    // seed 001 Eq. 12, k = 4/3 sqrt(R) E*, on Table 1's pitch radii and materials
    // (stainless steel E 2e11 Pa, nu 0.27; titanium alloy 1.1e11 Pa, 0.33), against
    // the paper's Table 4 (N/m, three digits): stage 1 steel/Ti 4.7e9, steel/steel
    // 6.38e9, Ti/Ti 3.73e9; stage 2 7.11e9, 9.65e9, 5.63e9
    use gearflex::parts::impact::{hertz_impact_stiffness, Elastic};
    let steel = Elastic {
        youngs_modulus_pa: 2e11,
        poisson: 0.27,
    };
    let ti = Elastic {
        youngs_modulus_pa: 1.1e11,
        poisson: 0.33,
    };
    let stages = [
        (2.25e-3, 11.25e-3, [4.7e9, 6.38e9, 3.73e9]),
        (4.5e-3, 90e-3, [7.11e9, 9.65e9, 5.63e9]),
    ];
    // by hand: R = 1.875 / 4.2857 mm, E* = 7.8515e10 / 1.0786e11 / 6.1722e10 Pa
    let by_hand = [
        [4.5331e9, 6.2275e9, 3.5635e9],
        [6.8534e9, 9.4151e9, 5.3875e9],
    ];
    let mut ours = [[0.0; 3]; 2];
    for (s, (r1, r2, paper)) in stages.iter().enumerate() {
        for (m, (a, b)) in [(steel, ti), (steel, steel), (ti, ti)]
            .into_iter()
            .enumerate()
        {
            let k = hertz_impact_stiffness(*r1, *r2, a, b).unwrap();
            ours[s][m] = k;
            assert!(
                (k / by_hand[s][m] - 1.0).abs() < 1e-4,
                "{k} vs {}",
                by_hand[s][m]
            );
            // the printed moduli give 2.4-4.5 % less than Table 4 (measured: -3.55,
            // -2.39, -4.47 / -3.61, -2.43, -4.31 %): the gap stays pinned
            let gap = k / paper[m] - 1.0;
            assert!(gap < -0.02 && gap > -0.046, "stage {s} pair {m}: {gap}");
        }
    }
    // the geometry part of Eq. 12 is the paper's: stage 2 / stage 1 = sqrt(R2 / R1)
    // for every material, as Table 4's ratios within their three digits
    for m in 0..3 {
        let paper = stages[1].2[m] / stages[0].2[m];
        assert!((ours[1][m] / ours[0][m] / paper - 1.0).abs() < 2e-3, "{m}");
    }
    // the paper's moduli, read from its steel/steel and Ti/Ti stage-1 entries
    // (204.9 and 115.1 GPa), give its other four entries within 0.2 %
    let e_of = |k: f64, nu: f64| 2.0 * (1.0 - nu * nu) * k / (4.0 / 3.0 * (1.875e-3f64).sqrt());
    let steel2 = Elastic {
        youngs_modulus_pa: e_of(6.38e9, 0.27),
        poisson: 0.27,
    };
    let ti2 = Elastic {
        youngs_modulus_pa: e_of(3.73e9, 0.33),
        poisson: 0.33,
    };
    for (r1, r2, k, a, b) in [
        (2.25e-3, 11.25e-3, 4.7e9, steel2, ti2),
        (4.5e-3, 90e-3, 7.11e9, steel2, ti2),
        (4.5e-3, 90e-3, 9.65e9, steel2, steel2),
        (4.5e-3, 90e-3, 5.63e9, ti2, ti2),
    ] {
        let ours = hertz_impact_stiffness(r1, r2, a, b).unwrap();
        assert!((ours / k - 1.0).abs() < 2e-3, "{ours} vs {k}");
    }
    // bad constants are named
    let bad = Elastic {
        youngs_modulus_pa: 2e11,
        poisson: 0.7,
    };
    let e = hertz_impact_stiffness(1e-3, 1e-3, steel, bad)
        .unwrap_err()
        .to_string();
    assert!(e.contains("second body.poisson"), "{e}");
    let e = hertz_impact_stiffness(-1e-3, 1e-3, steel, ti)
        .unwrap_err()
        .to_string();
    assert!(e.contains("r1_m"), "{e}");
}
