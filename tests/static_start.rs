//! `start = "static"`: a run that starts in equilibrium with its loads stays there
//! (closed-form twists and drive torques, no start transient), and a model that has no
//! static equilibrium is refused by name.

use gearflex::torsional::sim::{simulate, SimSettings};
use gearflex::torsional::TorsionalSpec;

fn spec(text: &str) -> TorsionalSpec {
    TorsionalSpec::parse(text, "test.toml").unwrap()
}

/// Largest deviation of `v` from `v[0]`.
fn spread(v: &[f64]) -> f64 {
    v.iter().map(|x| (x - v[0]).abs()).fold(0.0, f64::max)
}

/// Motor on a PI speed drive, a shaft, a load inertia with a viscous loss to ground
/// and a constant load torque, both turning at the reference speed.
fn pi_rig(start: &str, limit_nm: f64) -> TorsionalSpec {
    spec(&format!(
        r#"
name = "pi"
start = "{start}"
inertias = [{{ name = "m", inertia_kg_m2 = 0.05, initial_speed_rad_s = 100.0 }},
            {{ name = "l", inertia_kg_m2 = 0.5, initial_speed_rad_s = 100.0, damping_nm_s_per_rad = 0.01 }}]
shafts = [{{ name = "s", between = ["m", "l"], stiffness_nm_per_rad = 5.0e3, damping_nm_s_per_rad = 1.0 }}]
drives = [{{ kind = "pi_speed", name = "drive", inertia = "m", speed_rad_s = 100.0, ramp_s = 0.0,
            kp = 5.0, ki = 20.0, torque_limit_nm = {limit_nm}, sample_s = 1e-4 }}]
loads = [{{ kind = "constant", inertia = "l", torque_nm = -10.0 }}]
"#
    ))
}

#[test]
fn a_pi_drive_starts_carrying_its_load() {
    // closed form: the drive and the shaft carry the load plus the viscous loss,
    // 10 + 0.01 * 100 = 11 N m; the shaft twist is 11 / 5000 rad
    let r = simulate(
        &pi_rig("static", 50.0),
        &SimSettings::dopri(0.5, 1e-3, 1e-10),
    )
    .unwrap();
    let (tq, sh) = (
        r.column("torque:drive").unwrap(),
        r.column("torque:s").unwrap(),
    );
    assert!((tq[0] - 11.0).abs() < 1e-9, "drive {}", tq[0]);
    assert!((sh[0] - 11.0).abs() < 1e-9, "shaft {}", sh[0]);
    let twist = r.column("angle:m").unwrap()[0] - r.column("angle:l").unwrap()[0];
    assert!((twist - 11.0 / 5.0e3).abs() < 1e-12, "twist {twist}");
    // and it stays there: no start transient
    assert!(spread(sh) < 1e-7, "shaft torque moves by {}", spread(sh));
    assert!(spread(tq) < 1e-7, "drive torque moves by {}", spread(tq));
    let w = r.column("speed:l").unwrap();
    assert!(spread(w) < 1e-8, "load speed moves by {}", spread(w));
    // the same model started as written rings (the test can fail)
    let g = simulate(
        &pi_rig("given", 50.0),
        &SimSettings::dopri(0.5, 1e-3, 1e-10),
    )
    .unwrap();
    assert!(spread(g.column("torque:s").unwrap()) > 1.0);
}

#[test]
fn a_speed_source_twists_its_servo_and_the_mesh_carries_the_load() {
    // speed source (servo 2e4 N m/rad) -> mesh (r 0.02 / 0.06 m, 2e8 N/m, backlash
    // 20 um) -> load 3 N m: mesh force 3 / 0.06 = 50 N, servo torque 50 * 0.02 = 1 N m
    let text = |start: &str, load_nm: f64| {
        format!(
            r#"
name = "speed"
start = "{start}"
inertias = [{{ name = "a", inertia_kg_m2 = 2e-4, initial_speed_rad_s = 30.0 }},
            {{ name = "b", inertia_kg_m2 = 4e-3, initial_speed_rad_s = 10.0 }}]
meshes = [{{ name = "g", driver = "a", driven = "b", driver_base_radius_m = 0.02,
            driven_base_radius_m = 0.06, stiffness_n_per_m = 2e8, damping_n_s_per_m = 50.0,
            backlash_m = 2e-5 }}]
drives = [{{ kind = "speed", name = "src", inertia = "a", speed_rad_s = 30.0, ramp_s = 0.0,
            stiffness_nm_per_rad = 2e4, damping_nm_s_per_rad = 2.0 }}]
loads = [{{ kind = "constant", inertia = "b", torque_nm = {load_nm} }}]
"#
        )
    };
    let r = simulate(
        &spec(&text("static", -3.0)),
        &SimSettings::dopri(0.2, 1e-4, 1e-10),
    )
    .unwrap();
    let f = r.column("force:g").unwrap();
    assert!((f[0] - 50.0).abs() < 1e-8, "mesh force {}", f[0]);
    let src = r.column("torque:src").unwrap();
    assert!((src[0] - 1.0).abs() < 1e-9, "servo torque {}", src[0]);
    assert!(spread(f) < 1e-6, "mesh force moves by {}", spread(f));
    let g = simulate(
        &spec(&text("given", -3.0)),
        &SimSettings::dopri(0.2, 1e-4, 1e-10),
    )
    .unwrap();
    assert!(spread(g.column("force:g").unwrap()) > 10.0);
    // the load reversed (it overruns the drive): the coast flank carries -50 N, found
    // across the 20 um of backlash
    let c = simulate(
        &spec(&text("static", 3.0)),
        &SimSettings::dopri(0.2, 1e-4, 1e-10),
    )
    .unwrap();
    let f = c.column("force:g").unwrap();
    assert!((f[0] + 50.0).abs() < 1e-8, "coast mesh force {}", f[0]);
    assert!(spread(f) < 1e-6, "coast mesh force moves by {}", spread(f));
    let src = c.column("torque:src").unwrap();
    assert!((src[0] + 1.0).abs() < 1e-9, "servo torque {}", src[0]);
}

#[test]
fn no_equilibrium_and_a_saturated_drive_are_refused() {
    // nothing holds the load: it accelerates the free pair
    let free = spec(
        r#"
name = "free"
start = "static"
inertias = [{ name = "a", inertia_kg_m2 = 0.1 }, { name = "b", inertia_kg_m2 = 0.2 }]
shafts = [{ name = "s", between = ["a", "b"], stiffness_nm_per_rad = 1e3 }]
loads = [{ kind = "constant", inertia = "b", torque_nm = -1.0 }]
"#,
    );
    let e = simulate(&free, &SimSettings::dopri(0.1, 1e-3, 1e-8))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("start") && e.contains("no static equilibrium"),
        "{e}"
    );
    assert!(
        e.contains("at inertia a") || e.contains("at inertia b"),
        "{e}"
    );
    // the same without the load is already in equilibrium
    let mut quiet = free.clone();
    quiet.loads.clear();
    assert!(simulate(&quiet, &SimSettings::dopri(0.1, 1e-3, 1e-8)).is_ok());
    // a PI drive would need more than its limit
    let e = simulate(&pi_rig("static", 5.0), &SimSettings::dopri(0.1, 1e-3, 1e-8))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("drives[0] (drive)") && e.contains("torque_limit_nm"),
        "{e}"
    );
    // an unknown start is a schema error naming the key's value
    let e = TorsionalSpec::parse("name = \"x\"\nstart = \"rest\"\ninertias = []\n", "x.toml")
        .unwrap_err()
        .to_string();
    assert!(e.contains("rest") && e.contains("static"), "{e}");
}
