//! A linear structure (Timoshenko shafts, discs, FE bodies, bearings, housing, 3D gear
//! pairs) inside a torsional model (`[structure]`, `gearflex::torsional::structure`):
//! limit tests against the run-up world it joins.
//!
//! The run-up integrates small vibrations about a prescribed rigid rotation with the
//! driven shaft's end locked; the torsional model integrates absolute angles with a
//! stiff speed servo in place of the lock. Two differences are physical, not
//! numerical, and the tests account for them by closed forms:
//! - the run-up leaves out the torque that accelerates the rigid rotation, so under a
//!   ramp `alpha_p` the pinion's mesh force is lower by `J_p alpha_p / r_b1` in the
//!   torsional model (`J_p` the pinion shaft and disc, from their dimensions);
//! - the run-up reads the TVMS at the nominal angle, the torsional model at the
//!   pinion's actual angle, which lags by the static wind-up (0.015 rad here, 0.05
//!   mesh cycles), so mesh-frequency waveforms are compared by their statistics.

use gearflex::analysis::runup::{run_modal, RunConfig, RunOutput};
use gearflex::integrate::newmark::Scheme;
use gearflex::system::builder::GearSystem;
use gearflex::system::model::{ModelFile, SEED004_TOML, SEED004_TVMS_LINE};
use gearflex::torsional::sim::{simulate, SimResult, SimSettings};
use gearflex::torsional::TorsionalSpec;
use std::f64::consts::PI;

/// The run-up model text as a `[structure]` table: top-level keys under
/// `[structure]`, every table header prefixed, the sections a structure does not take
/// (`[run]`, `[[loads]]`, `[[probes]]`, `[report]`) dropped, and the rotation lock
/// of the driven shaft's end released.
fn as_structure(run_up: &str) -> String {
    let mut out = String::from("[structure]\n");
    let mut skip = false;
    for line in run_up.lines() {
        let t = line.trim_start();
        if t.starts_with('[') {
            let name = t.trim_start_matches('[').split(']').next().unwrap_or("");
            skip = matches!(name, "run" | "loads" | "probes" | "report");
            if !skip {
                out.push_str(if t.starts_with("[[") {
                    "[[structure."
                } else {
                    "[structure."
                });
                out.push_str(t.trim_start_matches('['));
                out.push('\n');
            }
            continue;
        }
        if skip {
            continue;
        }
        out.push_str(&line.replace(
            "fixed = [\"ux\", \"uy\", \"uz\", \"rz\"]",
            "fixed = [\"ux\", \"uy\", \"uz\"]",
        ));
        out.push('\n');
    }
    out
}

const TORQUE_NM: f64 = 250.0;
const RPM: f64 = 3000.0;
const DUR_S: f64 = 0.04;
const DT_S: f64 = 1e-5;

/// The seed-004 rigid-disc model with shaft elements of `el` m and Rayleigh beta
/// 5e-6 s (the paper's 1.5e-8 s would leave the start transient ringing through the
/// comparison window), TVMS line `tvms`.
fn base(el: f64, tvms: &str) -> String {
    SEED004_TOML
        .replace("rayleigh_beta_s = 1.5e-8", "rayleigh_beta_s = 5e-6")
        .replace(
            "max_element_length_m = 0.02",
            &format!("max_element_length_m = {el}"),
        )
        .replace(SEED004_TVMS_LINE, tvms)
}

/// The run-up from 0 to `RPM` over `DUR_S`.
fn run_up(text: &str) -> RunOutput {
    let sys = GearSystem::build(&ModelFile::parse(text, "seed004").unwrap()).unwrap();
    let cfg = RunConfig {
        speed_start_rpm: 0.0,
        speed_end_rpm: RPM,
        duration_s: DUR_S,
        dt_s: DT_S,
        scheme: Scheme::average_acceleration(),
        modal_cutoff_hz: 0.0,
    };
    run_modal(&sys, &cfg, None).unwrap()
}

/// The same structure in a torsional model: the pinion torque rising smoothly over
/// 20 ms (the run-up starts in static equilibrium; a step would ring the gear shaft's
/// 480 Hz torsion mode, which beta damps by 0.8 %), a 1e9 N m/rad speed servo on the
/// driven shaft's end ramping to the gear speed, the trapezoidal rule at the run-up's
/// step. `extra` goes to the top level.
fn torsional(text: &str, extra: &str) -> SimResult {
    torsional_with(&as_structure(text), extra)
}

/// [`torsional`] with the `[structure]` table given as it is.
fn torsional_with(structure: &str, extra: &str) -> SimResult {
    let (mut ts, mut tq): (Vec<f64>, Vec<f64>) = (0..=20)
        .map(|k| {
            let x = k as f64 / 20.0;
            (0.02 * x, TORQUE_NM * x * x * (3.0 - 2.0 * x))
        })
        .unzip();
    ts.push(DUR_S);
    tq.push(TORQUE_NM);
    let w_gear = -RPM * PI / 30.0 * 19.0 / 100.0;
    let model = format!(
        "name = \"limit\"\ninertias = []\n{extra}\n\
         loads = [{{ kind = \"table\", inertia = \"B1_1.rz\", time_s = {ts:?}, torque_nm = {tq:?} }}]\n\
         [[drives]]\nkind = \"speed\"\nname = \"servo\"\ninertia = \"B2_2.rz\"\nspeed_rad_s = {w_gear}\n\
         ramp_s = {DUR_S}\nstiffness_nm_per_rad = 1e9\ndamping_nm_s_per_rad = 1.4e4\n{structure}"
    );
    let spec = TorsionalSpec::parse(&model, "limit").unwrap();
    let settings = SimSettings::for_model(&spec, DUR_S, DT_S, Some(DT_S));
    simulate(&spec, &settings).unwrap()
}

/// Mean and standard deviation of the torsional model's mesh force and the run-up's
/// (drive minus coast) over the second half.
fn stats(res: &SimResult, out: &RunOutput) -> ([f64; 2], [f64; 2]) {
    let f = res.column("force:mesh1").unwrap();
    let (mut a, mut b) = (Vec::new(), Vec::new());
    for (k, t) in res.time_s.iter().enumerate() {
        if *t >= 0.5 * DUR_S {
            let i = (t / DT_S).round() as usize;
            a.push(f[k]);
            b.push(out.drive_force_n[0][i] - out.coast_force_n[0][i]);
        }
    }
    let ms = |v: &[f64]| {
        let m = v.iter().sum::<f64>() / v.len() as f64;
        [
            m,
            (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / v.len() as f64).sqrt(),
        ]
    };
    (ms(&a), ms(&b))
}

/// Base radius of the seed-004 pinion [m]: m z cos(alpha) / 2.
fn rb1() -> f64 {
    2.625e-3 * 19.0 * (20.0f64).to_radians().cos() / 2.0
}

/// Polar inertia of the pinion side [kg m^2], from the dimensions: the solid 36 mm
/// shaft, 0.2 m, and the annular disc 18 .. 24.94 mm, 25 mm wide, steel 7800 kg/m^3.
fn pinion_inertia() -> f64 {
    let rho = 7800.0;
    let ring = |ro: f64, ri: f64, l: f64| rho * PI * l * (ro.powi(4) - ri.powi(4)) / 2.0;
    ring(0.018, 0.0, 0.2) + ring(0.0249375, 0.018, 0.025)
}

#[test]
fn constant_mesh_stiffness_gives_the_run_up_force_less_the_inertia_torque() {
    let text = base(
        0.1,
        "tvms = { kind = \"constant\", stiffness_n_per_m = 4e8 }",
    );
    let out = run_up(&text);
    let res = torsional(&text, "");
    let (h, r) = stats(&res, &out);
    // the run-up: statics, F = T / r_b1
    let f_static = TORQUE_NM / rb1();
    assert!(
        (r[0] / f_static - 1.0).abs() < 1e-6,
        "run-up {} vs {f_static}",
        r[0]
    );
    // the torsional model: F = (T - J_p alpha_p) / r_b1
    let alpha = RPM * PI / 30.0 / DUR_S;
    let f_expected = (TORQUE_NM - pinion_inertia() * alpha) / rb1();
    eprintln!(
        "mesh force: run-up {:.2} N, torsional {:.2} N (std {:.2}), closed form {:.2} N",
        r[0], h[0], h[1], f_expected
    );
    assert!(
        (h[0] / f_expected - 1.0).abs() < 5e-4,
        "{} vs {f_expected}",
        h[0]
    );
}

#[test]
fn tvms_run_up_statistics_agree_and_condensation_converges() {
    let text = base(0.05, SEED004_TVMS_LINE);
    let out = run_up(&text);
    let full = torsional(&text, "");
    let cond = torsional(&text, "structure_modes_up_to_hz = 20000.0");
    let (h, r) = stats(&full, &out);
    let inertia_n = pinion_inertia() * RPM * PI / 30.0 / DUR_S / rb1();
    eprintln!(
        "mesh force mean/std: torsional {:.1}/{:.1} N, run-up {:.1}/{:.1} N, run-up less inertia {:.1} N",
        h[0], h[1], r[0], r[1], r[0] - inertia_n
    );
    assert!((h[0] / (r[0] - inertia_n) - 1.0).abs() < 5e-3);
    assert!((h[1] / r[1] - 1.0).abs() < 0.03);
    // Craig-Bampton with the modes to 20 kHz against every DOF
    let (a, b) = (
        full.column("force:mesh1").unwrap(),
        cond.column("force:mesh1").unwrap(),
    );
    let peak = a.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let dev = a
        .iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    eprintln!("condensed to 20 kHz: max deviation {dev:.1} N of peak {peak:.1} N");
    assert!(dev < 0.01 * peak);
}

/// The mixed model of `models/mixed_dtc_fe_housing.toml` (DTC motor, clutch, the
/// seed-004 pair with the reduced thin-web FE gear on bearings in the reduced housing)
/// with every structural stiffness x1000 (steel, bearings) and a constant mesh
/// stiffness, against the torsional-only model of the same drivetrain: the pinion and
/// the gear as rigid inertias (the pinion's from its dimensions, the gear body's the
/// rigid-rotation inertia of its reduced mass), the mesh lumped along the line of
/// action with the base radii. The motor, clutch, coupling and load are the same
/// lines of the same file.
#[test]
fn mixed_model_with_a_stiff_structure_is_the_torsional_model() {
    let file = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("models/mixed_dtc_fe_housing.toml"),
    )
    .unwrap();
    let k_mesh = 4.0e8;
    let const_tvms = format!("tvms = {{ kind = \"constant\", stiffness_n_per_m = {k_mesh} }}");
    // a scenario without stick-slip chatter or backlash rattle, which turn a 1e-6
    // difference into a different sequence of events: the clutch closed from the start,
    // the load on from 20 ms
    for want in [
        "schedule = [{ at_s = 0.05, closed = true }]",
        "at_s = 0.2, rise_s = 0.02",
        "tvms = ",
        "ball = ",
    ] {
        assert!(file.contains(want), "the model file changed: no `{want}`");
    }
    let file = file
        .replace(
            "closed = false, kinetic_nm = 100.0, static_nm = 130.0, schedule = [{ at_s = 0.05, closed = true }]",
            "closed = true, kinetic_nm = 100.0, static_nm = 130.0",
        )
        .replace("after_nm = 300.0, at_s = 0.2, rise_s = 0.02", "after_nm = 300.0, at_s = 0.02, rise_s = 0.02");
    let mut stiff = String::new();
    for line in file.lines() {
        let l = if line.starts_with("tvms = ") {
            const_tvms.clone()
        } else if line.starts_with("ball = ") {
            "radial_n_per_m = 1e12".to_string()
        } else {
            line.replace("youngs_modulus_pa = 200e9", "youngs_modulus_pa = 200e12")
                .replace("axial_n_per_m = 5e7", "axial_n_per_m = 5e10")
        };
        stiff.push_str(&l);
        stiff.push('\n');
    }
    let dur = 0.09;
    let mixed = TorsionalSpec::parse(&stiff, "mixed").unwrap();
    // the mixed model's settings for both models, so that they differ in the model only
    let settings = SimSettings::for_model(&mixed, dur, 1e-4, None);
    let block = mixed.structure_block().unwrap().unwrap();
    let sys = &block.system;
    let j_gear = {
        let r: Vec<f64> = sys
            .dof_labels
            .iter()
            .map(|l| ["B2_1.rz", "B2_2.rz", "O2.rz"].contains(&l.as_str()) as u8 as f64)
            .collect();
        let mut j = 0.0;
        for a in 0..r.len() {
            for b in 0..r.len() {
                j += r[a] * sys.mass[(a, b)] * r[b];
            }
        }
        j
    };
    let rb2 = 2.625e-3 * 100.0 * (20.0f64).to_radians().cos() / 2.0;
    // the torsional-only model: the file's lines up to [structure], the structure DOFs
    // renamed to the two rigid gears
    let head: String = file
        .lines()
        .take_while(|l| !l.starts_with("[structure]"))
        .filter(|l| !l.starts_with("structure_modes_up_to_hz"))
        .map(|l| {
            // the torsional world does not track the sense of rotation: the gear and the
            // load turn +, so the resisting load torque is negative there
            let l = l.replace("B1_1.rz", "pinion").replace("B2_2.rz", "gear");
            format!("{}\n", l.replace("after_nm = 300.0", "after_nm = -300.0"))
        })
        .collect::<String>()
        .replace(
            "  { name = \"load\", inertia_kg_m2 = 0.8 },",
            &format!(
                "  {{ name = \"load\", inertia_kg_m2 = 0.8 }},\n  {{ name = \"pinion\", inertia_kg_m2 = {} }},\n  {{ name = \"gear\", inertia_kg_m2 = {j_gear} }},",
                pinion_inertia()
            ),
        );
    let lumped = format!(
        "{head}\nmeshes = [{{ name = \"mesh1\", driver = \"pinion\", driven = \"gear\", driver_base_radius_m = {}, driven_base_radius_m = {rb2}, stiffness_n_per_m = {k_mesh}, damping_n_s_per_m = 0.0, backlash_m = 1.0e-4 }}]\n",
        rb1()
    );
    // `meshes` must come before the first table: put it ahead of [[drives]]
    let lumped = {
        let (a, b) = lumped.split_at(lumped.find("[[drives]]").unwrap());
        let mesh_line = lumped.lines().last().unwrap();
        format!(
            "{a}{mesh_line}\n{}",
            b.trim_end().trim_end_matches(mesh_line)
        )
    };
    let torsional_only = TorsionalSpec::parse(&lumped, "lumped").unwrap();
    let a = simulate(&mixed, &settings).unwrap();
    let b = simulate(&torsional_only, &settings).unwrap();
    let mean = |r: &SimResult, c: &str, sign: f64| {
        let v: Vec<f64> = r
            .time_s
            .iter()
            .zip(r.column(c).unwrap())
            .filter(|(t, _)| **t >= 0.07)
            .map(|(_, v)| sign * v)
            .collect();
        v.iter().sum::<f64>() / v.len() as f64
    };
    for (ca, cb, sign) in [
        ("speed:motor", "speed:motor", 1.0),
        ("speed:load", "speed:load", -1.0),
        ("torque:clutch", "torque:clutch", 1.0),
        ("force:mesh1", "force:mesh1", 1.0),
    ] {
        let (x, y) = (mean(&a, ca, sign), mean(&b, cb, 1.0));
        eprintln!(
            "{ca}: mixed {x:.4}, torsional-only {y:.4} ({:+.2e})",
            x / y - 1.0
        );
        // measured: within 1e-5 (the x1000 stiffness leaves 1e-3 of the compliance)
        assert!((x / y - 1.0).abs() < 1e-4, "{ca}: {x} vs {y}");
    }
    // energy (constant mesh stiffness): input = dissipated + clutch impacts + stored
    // change, the structure's strain and kinetic energy and its Rayleigh dissipation
    // included
    let e = a.energy;
    eprintln!(
        "energy: input {:.4} J, residual {:.2e} J",
        e.input_j,
        e.residual_j()
    );
    // measured 2.1e-6 J of 126 J (1.6e-8)
    assert!(e.residual_j().abs() < 1e-6 * e.input_j, "{e:?}");
    let (fa, fb) = (
        a.column("force:mesh1").unwrap(),
        b.column("force:mesh1").unwrap(),
    );
    let peak = fb.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let dev = fa
        .iter()
        .zip(fb)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    eprintln!("mesh force: max deviation {dev:.2} N of peak {peak:.1} N");
    assert!(dev < 1e-3 * peak);
}

/// The mixed model's structure (`models/mixed_dtc_fe_housing.toml`: the reduced
/// thin-web FE gear on bearings in series with the reduced housing) with the motor,
/// clutch and load replaced by a speed servo on the gear body's seat and the torque on
/// the pinion shaft's end, against the run-up of the same structure (the seat's
/// rotation locked): the other limit of item 6. Constant mesh stiffness: the mesh
/// force is `(T - J_p alpha_p) / r_b1` against the run-up's `T / r_b1`; with the
/// potential-energy TVMS the second-half statistics agree as for the rigid-disc pair.
#[test]
fn mixed_structure_under_a_speed_source_is_the_run_up() {
    let file = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("models/mixed_dtc_fe_housing.toml"),
    )
    .unwrap();
    let structure = &file[file.find("[structure]\n").expect("a [structure] table")..];
    // back to a run-up model: prefixes off, the seat's rotation locked, the torque on
    let run_up_text = |tvms: &str| -> String {
        let mut t = String::new();
        for line in structure.lines().skip(1) {
            let l = if line.starts_with("tvms = ") {
                tvms.to_string()
            } else {
                line.replace("structure.", "")
            };
            t.push_str(&l);
            t.push('\n');
        }
        t.replace("name = \"seed004 pair, thin-web FE gear, FE housing\"\n", "")
            + "[[supports]]\nnode = \"B2_2\"\nfixed = [\"rz\"]\n[[loads]]\nnode = \"B1_1\"\ndof = \"rz\"\nvalue = 250.0\n"
    };
    let with_name = |t: String| format!("name = \"mixed structure\"\n{t}");
    for (tvms, constant) in [
        (
            "tvms = { kind = \"constant\", stiffness_n_per_m = 4e8 }",
            true,
        ),
        (SEED004_TVMS_LINE, false),
    ] {
        let text = with_name(run_up_text(tvms));
        let out = run_up(&text);
        let st = structure
            .lines()
            .map(|l| if l.starts_with("tvms = ") { tvms } else { l })
            .collect::<Vec<_>>()
            .join("\n");
        let res = torsional_with(&st, "");
        let (h, r) = stats(&res, &out);
        let inertia_n = pinion_inertia() * RPM * PI / 30.0 / DUR_S / rb1();
        eprintln!(
            "{}: torsional {:.1}/{:.1} N, run-up {:.1}/{:.1} N (mean/std), run-up less inertia {:.1} N",
            if constant { "constant k" } else { "TVMS" },
            h[0], h[1], r[0], r[1], r[0] - inertia_n
        );
        if constant {
            assert!((r[0] * rb1() / TORQUE_NM - 1.0).abs() < 1e-6);
            assert!((h[0] / (r[0] - inertia_n) - 1.0).abs() < 5e-4);
            // each shaft on two bearings with the mesh force at mid-span and a pure
            // torque at its end (the torque, the servo): by statics each bearing
            // carries half the mesh force (the gear body is symmetric about its web);
            // measured within 7e-5
            let half = |c: &str| {
                let v: Vec<f64> = res
                    .time_s
                    .iter()
                    .zip(res.column(c).unwrap())
                    .filter(|(t, _)| **t >= 0.5 * DUR_S)
                    .map(|(_, v)| *v)
                    .collect();
                v.iter().sum::<f64>() / v.len() as f64 / (0.5 * h[0])
            };
            for b in ["force:B1_1", "force:B1_2", "force:B2_1", "force:B2_2"] {
                eprintln!("{b}: {:.5} x half the mesh force", half(b));
            }
            for b in ["force:B1_1", "force:B1_2", "force:B2_1", "force:B2_2"] {
                assert!((half(b) - 1.0).abs() < 1e-3, "{b}: {}", half(b));
            }
        } else {
            assert!((h[0] / (r[0] - inertia_n) - 1.0).abs() < 5e-3);
            assert!((h[1] / r[1] - 1.0).abs() < 0.03);
        }
    }
}

/// The trapezoidal step solves the same equations whatever Jacobian steers Newton: the
/// hybrid system's own Jacobian (linear blocks projected once per mode, meshes and
/// drives by differences of their force laws) against differences of the whole
/// right-hand side, on the rigid-disc structure with the TVMS under the servo.
#[test]
fn the_structured_jacobian_gives_the_differenced_jacobians_run() {
    let structure = as_structure(&base(0.05, SEED004_TVMS_LINE));
    let model = |fd: bool, verify: bool| {
        let text = format!(
            "name = \"jac\"\ninertias = []\n\
             loads = [{{ kind = \"step\", inertia = \"B1_1.rz\", after_nm = {TORQUE_NM}, at_s = 0.0, rise_s = 0.01 }}]\n\
             [[drives]]\nkind = \"speed\"\nname = \"servo\"\ninertia = \"B2_2.rz\"\nspeed_rad_s = -60.0\n\
             ramp_s = 0.01\nstiffness_nm_per_rad = 1e9\ndamping_nm_s_per_rad = 1.4e4\n{structure}"
        );
        let spec = TorsionalSpec::parse(&text, "jac").unwrap();
        let mut settings = SimSettings::for_model(&spec, 0.015, DT_S, Some(DT_S));
        if let gearflex::torsional::sim::Integrator::Trapezoid(ts) = &mut settings.integrator {
            ts.finite_difference_jacobian = fd;
            ts.verify_jacobian = verify;
        } else {
            panic!("a structure model runs on the trapezoidal rule");
        }
        simulate(&spec, &settings).unwrap()
    };
    let (a, b) = (model(false, false), model(true, false));
    // the Jacobian itself, against differences wherever it is formed
    let c = model(false, true);
    println!(
        "Jacobians {} / {}, Newton iterations {} / {}, largest deviation from differences {:.2e} (rows scaled)",
        a.stats.jacobians, b.stats.jacobians, a.stats.newton_iterations, b.stats.newton_iterations, c.stats.jacobian_deviation
    );
    assert!(
        c.stats.jacobians > 0 && c.stats.jacobian_deviation < 1e-5,
        "{}",
        c.stats.jacobian_deviation
    );
    assert!(a.stats.newton_iterations as f64 <= 1.02 * b.stats.newton_iterations as f64);
    let mut worst: f64 = 0.0;
    for name in ["force:mesh1", "speed:O1.rz", "torque:servo"] {
        let (x, y) = (a.column(name).unwrap(), b.column(name).unwrap());
        let scale = y.iter().fold(0.0f64, |s, v| s.max(v.abs()));
        let d = x
            .iter()
            .zip(y)
            .fold(0.0f64, |s, (p, q)| s.max((p - q).abs()))
            / scale;
        println!("{name}: max deviation {d:.2e} of {scale:.4e}");
        worst = worst.max(d);
    }
    println!(
        "steps {} / {}, rejected {} / {}",
        a.stats.accepted, b.stats.accepted, a.stats.rejected, b.stats.rejected
    );
    assert!(worst < 1e-6, "{worst}");
}

/// "Measured" data of `truth` (its `[identify]` dropped): the motor driven by a mean
/// torque of 20 N m plus the multisine `components` (amplitude [N m], frequency [Hz];
/// phases seeded 3), faded in over 10 ms (a jump at the start would ring the modes
/// above what identify's step resolves: a test of the integrator, not of the
/// calibration); `n` samples at `dt_s`, simulated at `truth_step_s`; the `outputs` with
/// white noise of 0.3 % of each channel's sd (seed `seed`). Columns `torque:motor`,
/// then the outputs.
fn measured(
    mut truth: TorsionalSpec,
    components: &[(f64, f64)],
    n: usize,
    dt_s: f64,
    truth_step_s: f64,
    outputs: &[&str],
    seed: u64,
) -> gearflex::signal::bundle::Bundle {
    use rand_distr::{Distribution, Normal};
    truth.identify = None;
    let torque: Vec<f64> = gearflex::identify::synthetic::multisine(20.0, components, n, dt_s, 3)
        .iter()
        .enumerate()
        .map(|(k, v)| {
            let x = (k as f64 * dt_s / 0.01).min(1.0);
            v * x * x * (3.0 - 2.0 * x)
        })
        .collect();
    let time_s: Vec<f64> = (0..n).map(|k| k as f64 * dt_s).collect();
    truth
        .loads
        .push(gearflex::torsional::load::LoadSpec::Table {
            inertia: "motor".into(),
            time_s: time_s.clone(),
            torque_nm: torque.clone(),
        });
    let sim = simulate(
        &truth,
        &SimSettings::for_model(&truth, time_s[n - 1], dt_s, Some(truth_step_s)),
    )
    .unwrap();
    let mut rng = <rand::rngs::StdRng as rand::SeedableRng>::seed_from_u64(seed);
    let mut names = vec!["torque:motor".to_string()];
    let mut columns = vec![torque];
    for out in outputs {
        let x = sim.column(out).unwrap();
        let mean = x.iter().sum::<f64>() / x.len() as f64;
        let sd = (x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / x.len() as f64).sqrt();
        let noise = Normal::new(0.0, 3e-3 * sd).unwrap();
        columns.push((0..n).map(|k| x[k] + noise.sample(&mut rng)).collect());
        names.push(out.to_string());
    }
    gearflex::signal::bundle::Bundle {
        source: "synthetic".into(),
        time_s,
        names,
        columns,
    }
}

/// identify calibrates a parameter of the structure by its path: "measured" data of
/// the rigid-disc seed-004 structure between a motor and a load, with the structure's
/// Young's modulus at 0.8 of the file's (simulated at half identify's step, 5e-6 s
/// against 1e-5 s, 0.3 % noise), and `parameter_scale` on
/// `structure.materials.steel.youngs_modulus_pa` in `calibrate`: the fitted scale is
/// the truth's within 0.5 % (measured 2e-4), and the squared error drops below a quarter. The input's
/// ripple stays below its mean, so the mesh stays on its drive flank (a rattle through
/// the backlash is chaotic: no step-independent data to match), and the step resolves
/// the input's lines (with an 8 N m ripple the mesh rattled, and at 4e-5 s the fit came
/// out 1.3 % off with a torque NRMSE of 2.3 after it).
#[test]
fn identify_calibrates_a_structure_parameter_by_path() {
    use gearflex::identify::effects::{Effect, EffectKind};
    use gearflex::identify::{identify, IdentifySettings};
    const DT: f64 = 1e-4;
    const N: usize = 801;
    let path = "structure.materials.steel.youngs_modulus_pa";
    let structure = as_structure(&base(
        0.05,
        "tvms = { kind = \"constant\", stiffness_n_per_m = 4.0e8 }",
    ));
    let text = format!(
        "name = \"calibrate E\"\n\
         inertias = [{{ name = \"motor\", inertia_kg_m2 = 0.002 }}, {{ name = \"load\", inertia_kg_m2 = 0.05 }}]\n\
         shafts = [{{ name = \"input\", between = [\"motor\", \"B1_1.rz\"], stiffness_nm_per_rad = 2.0e5, damping_nm_s_per_rad = 20.0 }},\n\
                   {{ name = \"output\", between = [\"B2_2.rz\", \"load\"], stiffness_nm_per_rad = 1.0e6, damping_nm_s_per_rad = 200.0 }}]\n\
         [identify]\n\
         inputs = [{{ channel = \"torque:motor\", inertia = \"motor\" }}]\n\
         outputs = [\"speed:motor\", \"speed:load\", \"torque:input\", \"torque:output\"]\n\
         calibrate = [{{ kind = \"parameter_scale\", location = \"{path}\" }}]\n\
         kinds = []\n\
         step_s = 1e-5\n\
         {structure}"
    );
    let nominal = TorsionalSpec::parse(&text, "calibrate.toml").unwrap();
    let truth = Effect {
        kind: EffectKind::ParameterScale,
        location: path.into(),
        parameters: vec![0.8],
    };
    let (_, value) = truth.path_change(&nominal).unwrap().unwrap();
    assert_eq!(value.as_float(), Some(0.8 * 200e9));
    let truth_spec = nominal.with_changes(&[(path.to_string(), value)]).unwrap();
    // the input: 20 N m and a multisine over the structure's lower modes
    let components: Vec<(f64, f64)> = [23.0, 71.0, 160.0, 330.0, 520.0, 700.0]
        .iter()
        .map(|f| (2.5, *f))
        .collect();
    let outputs = ["speed:motor", "speed:load", "torque:input", "torque:output"];
    let data = measured(truth_spec, &components, N, DT, 5e-6, &outputs, 5);
    let r = identify(&nominal, &data, &IdentifySettings::default()).unwrap();
    println!(
        "calibrated {:?}\nbefore {:?}\nafter {:?}\n{} simulations, {:.1} s",
        r.calibrated, r.nrmse_before, r.nrmse_after, r.simulations, r.wall_s
    );
    assert_eq!(r.calibrated.len(), 1);
    let s = r.calibrated[0].parameters["scale"];
    assert!((s / 0.8 - 1.0).abs() < 5e-3, "scale {s} against 0.8");
    let total =
        |m: &std::collections::BTreeMap<String, f64>| m.values().map(|v| v * v).sum::<f64>();
    assert!(total(&r.nrmse_after) < 0.25 * total(&r.nrmse_before));
}

/// The FE system model of issue 20 item 1: the seed-004 pair whose driven gear is the
/// Guyan-reduced thin-web FE body (`builtin:seed004-gear-thin`), both shafts on
/// grounded linear bearings, between a motor and a load. `nominal_b21` and
/// `nominal_c` are the file's radial stiffness of bearing `B2_1` [N/m] and mesh
/// damping [N s/m].
fn fe_system_model(nominal_b21: f64, nominal_c: f64, identify: &str) -> String {
    format!(
        "name = \"FE system model\"\n\
         inertias = [{{ name = \"motor\", inertia_kg_m2 = 0.002 }}, {{ name = \"load\", inertia_kg_m2 = 0.05 }}]\n\
         shafts = [{{ name = \"input\", between = [\"motor\", \"B1_1.rz\"], stiffness_nm_per_rad = 2.0e5, damping_nm_s_per_rad = 20.0 }},\n\
                   {{ name = \"output\", between = [\"B2_2.rz\", \"load\"], stiffness_nm_per_rad = 1.0e6, damping_nm_s_per_rad = 200.0 }}]\n\
         {identify}\n\
         [structure]\n\
         [structure.materials.steel]\n\
         youngs_modulus_pa = 200e9\npoisson_ratio = 0.3\ndensity_kg_m3 = 7800.0\n\
         [[structure.shafts]]\n\
         name = \"pinion_shaft\"\naxis_xy_m = [0.0, 0.0]\nz_start_m = -0.1\nmax_element_length_m = 0.05\n\
         segments = [{{ length_m = 0.2, outer_diameter_m = 0.036, inner_diameter_m = 0.0, material = \"steel\" }}]\n\
         nodes = {{ B1_1 = -0.1, O1 = 0.0, B1_2 = 0.1 }}\n\
         [[structure.discs]]\n\
         node = \"O1\"\nouter_radius_m = 0.0249375\ninner_radius_m = 0.018\nwidth_m = 0.025\nmaterial = \"steel\"\n\
         [[structure.fe_bodies]]\n\
         name = \"gear_body\"\nmesh = \"builtin:seed004-gear-thin\"\nmaterial = \"steel\"\n\
         origin_m = [0.1561875, 0.0, 0.0]\nmethod = \"guyan\"\n\
         masters = [{{ name = \"B2_1\", set = \"seat_1\", coupling = \"rbe2\" }},\n\
                    {{ name = \"B2_2\", set = \"seat_2\", coupling = \"rbe2\" }},\n\
                    {{ name = \"O2\", set = \"base_circle\", coupling = \"rbe3\", position_m = [0.0, 0.0, 0.0] }}]\n\
         [[structure.bearings]]\nname = \"B1_1\"\nshaft_node = \"B1_1\"\nradial_n_per_m = 2.0e8\naxial_n_per_m = 1.0e8\n\
         [[structure.bearings]]\nname = \"B1_2\"\nshaft_node = \"B1_2\"\nradial_n_per_m = 2.0e8\n\
         [[structure.bearings]]\nname = \"B2_1\"\nshaft_node = \"B2_1\"\nradial_n_per_m = {nominal_b21:e}\naxial_n_per_m = 1.0e8\n\
         [[structure.bearings]]\nname = \"B2_2\"\nshaft_node = \"B2_2\"\nradial_n_per_m = 3.0e8\n\
         [[structure.gear_pairs]]\n\
         name = \"mesh1\"\npinion_node = \"O1\"\ngear_node = \"O2\"\npinion_teeth = 19\ngear_teeth = 100\n\
         module_m = 2.625e-3\npressure_angle_deg = 20.0\nface_width_m = 0.025\npinion_rotation = \"ccw\"\n\
         backlash_m = 1.0e-4\ndamping_n_s_per_m = {nominal_c:e}\n\
         tvms = {{ kind = \"constant\", stiffness_n_per_m = 4.0e8 }}\n\
         [structure.damping]\nrayleigh_alpha_per_s = 0.0\nrayleigh_beta_s = 5e-6\n"
    )
}

/// The search's `bearing_stiffness` at a bearing's name is the scale on that bearing's
/// radial stiffness in the file (`structure.bearings.<name>.radial_n_per_m`), and a
/// bearing the structure does not hold is named in the error.
#[test]
fn a_bearing_stiffness_effect_scales_the_named_bearing() {
    use gearflex::identify::effects::{Effect, EffectKind};
    let nominal = TorsionalSpec::parse(&fe_system_model(3.0e8, 400.0, ""), "fe.toml").unwrap();
    let e = |loc: &str| Effect {
        kind: EffectKind::BearingStiffness,
        location: loc.into(),
        parameters: vec![0.6],
    };
    let (path, value) = e("B2_1").path_change(&nominal).unwrap().unwrap();
    assert_eq!(path, "structure.bearings.B2_1.radial_n_per_m");
    assert_eq!(value.as_float(), Some(0.6 * 3.0e8));
    let (_, value) = e("B1_2").path_change(&nominal).unwrap().unwrap();
    assert_eq!(value.as_float(), Some(0.6 * 2.0e8));
    let err = e("B9").path_change(&nominal).unwrap_err().to_string();
    assert!(err.contains("B9"), "{err}");
    assert!(EffectKind::DEFAULT.contains(&EffectKind::BearingStiffness));
}

/// Issue 20 item 1: identify calibrates a bearing stiffness and the mesh damping of an
/// FE system model (a reduced FE gear body on bearings) from bearing-force channels.
/// "Measured" data: the model with bearing `B2_1` at 0.6 of the file's radial
/// stiffness and the mesh damping at 2.5 times the file's, driven by a 20 N m
/// multisine over the structure's modes (470 Hz - 2.1 kHz), simulated at 2.5e-6 s,
/// sampled at 10 kHz with 0.3 % noise. The outputs are the four bearings' radial
/// forces and the motor speed. Target, fixed before the run: both scales within 2 % of
/// the truth.
///
/// The step: the data's noise floor is 25 times the noise on the bearing forces (0.074
/// of the sd against 0.003: their magnitudes swing through zero and fill the band), so
/// the first check passes 1.25e-5 s, at which the damping came out 2.875 (+15 %; given
/// steps 1e-5 / 6.25e-6 / 3.125e-6 s gave 3.19 / 2.75 / 2.52). The check after the fit
/// compares the step's error with the residual the fit leaves (0.0095 of the sd at
/// 1.25e-5 s: 4.9 x the tolerance), halves and refits, and settles at 3.125e-6 s, where
/// the residual is the noise (0.0030). Measured there: 0.60003 and 2.522 (+0.9 %).
#[test]
fn identify_calibrates_bearing_stiffness_and_mesh_damping_of_an_fe_model() {
    use gearflex::identify::effects::{Effect, EffectKind};
    use gearflex::identify::{identify, IdentifySettings};
    const DT: f64 = 1e-4;
    const N: usize = 801;
    let bearing = "structure.bearings.B2_1.radial_n_per_m";
    let damping = "structure.gear_pairs.mesh1.damping_n_s_per_m";
    let outputs = [
        "force:B1_1",
        "force:B1_2",
        "force:B2_1",
        "force:B2_2",
        "speed:motor",
    ];
    let identify_table = format!(
        "[identify]\n\
         inputs = [{{ channel = \"torque:motor\", inertia = \"motor\" }}]\n\
         outputs = {outputs:?}\n\
         calibrate = [{{ kind = \"parameter_scale\", location = \"{bearing}\" }},\n\
                      {{ kind = \"parameter_scale\", location = \"{damping}\" }}]\n\
         kinds = []\n"
    );
    let nominal =
        TorsionalSpec::parse(&fe_system_model(3.0e8, 400.0, &identify_table), "fe.toml").unwrap();
    let mut changes = Vec::new();
    for (path, scale) in [(bearing, 0.6), (damping, 2.5)] {
        let truth = Effect {
            kind: EffectKind::ParameterScale,
            location: path.into(),
            parameters: vec![scale],
        };
        changes.push(truth.path_change(&nominal).unwrap().unwrap());
    }
    assert_eq!(changes[0].1.as_float(), Some(0.6 * 3.0e8));
    assert_eq!(changes[1].1.as_float(), Some(2.5 * 400.0));
    let truth_spec = nominal.with_changes(&changes).unwrap();
    let components: Vec<(f64, f64)> = [470.0, 530.0, 850.0, 1090.0, 1170.0, 1330.0, 2070.0]
        .iter()
        .map(|f| (2.5, *f))
        .collect();
    let data = measured(truth_spec, &components, N, DT, 2.5e-6, &outputs, 7);
    let r = identify(&nominal, &data, &IdentifySettings::default()).unwrap();
    println!(
        "calibrated {:?}\nbefore {:?}\nafter {:?}\n{} simulations, {:.1} s\n{}\nstep {:?}",
        r.calibrated,
        r.nrmse_before,
        r.nrmse_after,
        r.simulations,
        r.wall_s,
        r.step.as_ref().map(|s| s.summary()).unwrap_or_default(),
        r.step
    );
    assert_eq!(r.calibrated.len(), 2);
    for (path, truth) in [(bearing, 0.6), (damping, 2.5)] {
        let c = r.calibrated.iter().find(|c| c.location == path).unwrap();
        let s = c.parameters["scale"];
        assert!(
            (s / truth - 1.0).abs() < 0.02,
            "{path}: scale {s} against {truth}"
        );
    }
    // the check after the fit refined the step, and its last step passes
    let step = r.step.as_ref().unwrap();
    let last = step.after_fit.last().unwrap();
    assert!(
        step.after_fit.len() > 1 && last.worst <= 1.0 && step.passed(),
        "{step:?}"
    );
    assert_eq!(step.step_s, last.step_s);
    assert!(step.step_s < step.proposed_step_s);
    let total =
        |m: &std::collections::BTreeMap<String, f64>| m.values().map(|v| v * v).sum::<f64>();
    assert!(total(&r.nrmse_after) < 0.25 * total(&r.nrmse_before));
}

/// A structure gear pair's `damping_n_s_per_m` dissipates what the stored energy
/// loses (a conservation law): the FE system model above, free (no drive, load,
/// shaft or Rayleigh damping), the motor started at 20 rad/s against the rest, so the
/// mesh closes, rings and its damping alone takes energy out. The balance `stored
/// start - stored end - dissipated` is then the error of the booked dissipation (its
/// power integrated) against what the step's damping force took out, so it must
/// vanish at second order in the step: measured -1.22e-3 / -3.05e-4 / -7.8e-5 J at
/// 4 / 2 / 1 us (ratios 4.0, 3.9) against 0.17 J dissipated; without the damping it
/// is 1.6e-8 J and nothing is dissipated. A damping force applied but not booked (or
/// booked but not applied) would leave a residual of its own size at every step. The
/// run-up applies the same pair key through the same force law (it refused it before;
/// `tests/runup_solver.rs` checks it against the frequency response): here its mesh
/// force ripple with the damping is below the undamped run's.
#[test]
fn structure_mesh_damping_dissipates_what_the_structure_loses() {
    let free = |c: f64, h: f64| {
        let text = fe_system_model(3.0e8, c, "")
            .replace(
                "{ name = \"motor\", inertia_kg_m2 = 0.002 }",
                "{ name = \"motor\", inertia_kg_m2 = 0.002, initial_speed_rad_s = 20.0 }",
            )
            .replace("damping_nm_s_per_rad = 20.0", "damping_nm_s_per_rad = 0.0")
            .replace("damping_nm_s_per_rad = 200.0", "damping_nm_s_per_rad = 0.0")
            .replace("rayleigh_beta_s = 5e-6", "rayleigh_beta_s = 0.0");
        let spec = TorsionalSpec::parse(&text, "free.toml").unwrap();
        simulate(&spec, &SimSettings::for_model(&spec, 0.01, 1e-4, Some(h)))
            .unwrap()
            .energy
    };
    let (coarse, fine) = (free(2000.0, 2e-6), free(2000.0, 1e-6));
    println!("damped: {coarse:?}\n        {fine:?}");
    for e in [&coarse, &fine] {
        assert!(e.input_j.abs() < 1e-12, "{e:?}");
        assert!(
            e.dissipated_j > 0.1 * e.stored_start_j,
            "the mesh damping takes out a visible part: {e:?}"
        );
    }
    let ratio = coarse.residual_j() / fine.residual_j();
    assert!((3.0..5.0).contains(&ratio), "order: residual ratio {ratio}");
    assert!(
        fine.residual_j().abs() < 1e-3 * fine.dissipated_j,
        "{fine:?}"
    );
    let undamped = free(0.0, 2e-6);
    println!("undamped: {undamped:?}");
    assert!(undamped.dissipated_j.abs() < 1e-12, "{undamped:?}");
    // the run-up applies it: the same start, a smaller mesh-force ripple
    let run_up = SEED004_TOML.replace(
        "backlash_m = 1.0e-4",
        "backlash_m = 1.0e-4\ndamping_n_s_per_m = 500.0",
    );
    assert_ne!(run_up, SEED004_TOML);
    let cfg = RunConfig {
        speed_start_rpm: 0.0,
        speed_end_rpm: RPM,
        duration_s: 0.01,
        dt_s: DT_S,
        scheme: Scheme::average_acceleration(),
        modal_cutoff_hz: 0.0,
    };
    let ripple = |text: &str| {
        let sys = GearSystem::build(&ModelFile::parse(text, "seed004").unwrap()).unwrap();
        let out = run_modal(&sys, &cfg, None).unwrap();
        assert_eq!(out.unconverged_steps, 0);
        let f = &out.drive_force_n[0][out.drive_force_n[0].len() / 2..];
        let mean = f.iter().sum::<f64>() / f.len() as f64;
        (f.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / f.len() as f64).sqrt()
    };
    let (damped, undamped) = (ripple(&run_up), ripple(SEED004_TOML));
    println!("run-up mesh force sd over 5-10 ms: {damped:.2} N damped, {undamped:.2} N undamped");
    assert!(damped < undamped, "{damped} vs {undamped}");
}
