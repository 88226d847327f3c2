//! The command line: `modes --json` and a short `run` with complete outputs.
use std::process::Command;

#[test]
fn modes_json_prints_frequencies() {
    let out = Command::new(env!("CARGO_BIN_EXE_gearflex"))
        .args(["modes", "--json"])
        .output()
        .unwrap();
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let f = v["frequencies_hz"].as_array().unwrap();
    assert!(f.len() > 50);
    let f0 = f[0].as_f64().unwrap();
    assert!(f0 > 10.0 && f0 < 5000.0, "lowest frequency {f0}");
}

#[test]
fn short_run_writes_outputs_and_a_summary() {
    let dir = std::env::temp_dir().join(format!("gearflex_cli_{}", std::process::id()));
    let model = dir.join("short.toml");
    std::fs::create_dir_all(&dir).unwrap();
    let text = gearflex::system::model::SEED004_TOML
        .replace("duration_s = 5.0", "duration_s = 0.1")
        .replace("speed_end_rpm = 10000.0", "speed_end_rpm = 1200.0");
    std::fs::write(&model, text).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_gearflex"))
        .args([
            "run",
            model.to_str().unwrap(),
            "--out",
            dir.join("o").to_str().unwrap(),
            "--quiet",
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let s = String::from_utf8_lossy(&out.stdout);
    let line = s
        .lines()
        .find(|l| l.starts_with("summary: case=seed004_rigid_discs steps=10000 "))
        .expect("summary line");
    assert!(
        line.contains("df_max=") && line.contains("tvms=potential-energy"),
        "{line}"
    );
    for f in [
        "time_history.csv",
        "dynamic_factor_mesh1.csv",
        "dynamic_factor_mesh1.png",
        "spectrogram_node1_tangential_m.png",
    ] {
        assert!(dir.join("o").join(f).exists(), "{f} missing");
    }
    let csv = std::fs::read_to_string(dir.join("o/time_history.csv")).unwrap();
    // the mesh-stiffness label, once a comment line of the CSV, is in run_info.json
    // beside it; the CSV starts with its header row, whose time column is named
    // `time` as in every other run's CSV (issue 19: one time column name; the unit,
    // s, is in the `.csv.json` sidecar)
    let info: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("o/run_info.json")).unwrap())
            .unwrap();
    let label = info["meshes"][0]["mesh_stiffness"].as_str().unwrap();
    assert!(label.starts_with("potential-energy"), "{label}");
    assert!(
        csv.starts_with("time,speed_rpm,mesh1_mesh_force_N"),
        "{}",
        &csv[..200.min(csv.len())]
    );
    assert!(!csv.contains('#'));
    assert!(!csv.contains("NaN"));
    let bad = Command::new(env!("CARGO_BIN_EXE_gearflex"))
        .args(["run", dir.join("missing.toml").to_str().unwrap()])
        .output()
        .unwrap();
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("missing.toml"));
    std::fs::remove_dir_all(&dir).ok();
}

fn gf(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_gearflex"))
        .args(args)
        .output()
        .unwrap()
}

/// `mesh`, `modes MESH --free/--bearings --json` and `reduce` on a small mesh,
/// and the errors a user meets first.
#[test]
fn solid_mesh_commands() {
    let dir = std::env::temp_dir().join(format!("gearflex_cli_fe_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let msh = dir.join("thin.msh");
    let o = gf(&[
        "mesh",
        "seed004-gear-thin",
        "--n-theta",
        "12",
        "--linear",
        "--out",
        msh.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = gf(&[
        "modes",
        msh.to_str().unwrap(),
        "--free",
        "--count",
        "8",
        "--json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let f: Vec<f64> = v["frequencies_hz"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert_eq!(f.len(), 8);
    assert_eq!(f.iter().filter(|&&x| x < 1.0).count(), 6, "{f:?}");
    let o = gf(&[
        "modes",
        msh.to_str().unwrap(),
        "--bearings",
        "--count",
        "3",
        "--json",
    ]);
    assert!(o.status.success());
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let f: Vec<f64> = v["frequencies_hz"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert!(
        f[0] < 1.0 && f[1] > 100.0,
        "one spin mode, then elastic: {f:?}"
    );
    let red = dir.join("red");
    let o = gf(&[
        "reduce",
        msh.to_str().unwrap(),
        "--masters",
        "B2_1:rbe2:seat_1,B2_2:rbe2:seat_2,O2:rbe3:base_circle",
        "--method",
        "cb:4",
        "--out",
        red.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in ["K.mtx", "M.mtx", "dofs.json", "body.dmig"] {
        assert!(red.join(f).exists(), "{f}");
    }
    let back = gearflex::reduction::export::read_reduced(&red).unwrap();
    assert_eq!(back.ndof(), 22);
    // without a terminal (here stderr is a pipe) the stages are logged, by name
    let log = String::from_utf8_lossy(&o.stderr);
    for stage in [
        "progress: reading ",
        "progress: assembling K and M (",
        "progress: reducing to 3 masters (Craig-Bampton",
        "progress: writing K.mtx",
    ] {
        assert!(log.contains(stage), "no `{stage}` in the log:\n{log}");
    }
    // --quiet is accepted by every command, before or after it, and silences the log
    let o = gf(&[
        "--quiet",
        "reduce",
        msh.to_str().unwrap(),
        "--masters",
        "B2_1:rbe2:seat_1,B2_2:rbe2:seat_2,O2:rbe3:base_circle",
        "--out",
        red.to_str().unwrap(),
    ]);
    assert!(
        o.status.success() && o.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let o = gf(&["modes", msh.to_str().unwrap(), "--free", "--quiet"]);
    assert!(
        o.status.success() && o.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    // errors: no --free/--bearings, unknown set, missing file, unrestrained masters
    let e = gf(&["modes", msh.to_str().unwrap()]);
    assert!(
        !e.status.success()
            && String::from_utf8_lossy(&e.stderr).contains("--free, --bearings or --clamped")
    );
    let e = gf(&[
        "reduce",
        msh.to_str().unwrap(),
        "--masters",
        "O2:rbe2:nope",
        "--out",
        red.to_str().unwrap(),
    ]);
    assert!(!e.status.success() && String::from_utf8_lossy(&e.stderr).contains("nope"));
    let e = gf(&["modes", dir.join("missing.msh").to_str().unwrap(), "--free"]);
    assert!(!e.status.success() && String::from_utf8_lossy(&e.stderr).contains("missing.msh"));
    let e = gf(&[
        "reduce",
        msh.to_str().unwrap(),
        "--masters",
        "O2:rbe3:base_circle",
        "--out",
        red.to_str().unwrap(),
    ]);
    assert!(!e.status.success() && String::from_utf8_lossy(&e.stderr).contains("unrestrained"));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn ste_command_writes_tables_and_prints_json() {
    let dir = std::env::temp_dir().join(format!("gearflex_cli_ste_{}", std::process::id()));
    let pair = concat!(env!("CARGO_MANIFEST_DIR"), "/models/seed004_pair.toml");
    let o = gf(&[
        "ste",
        pair,
        "--torques",
        "50,100,250",
        "--out",
        dir.to_str().unwrap(),
        "--json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let cr = v["contact_ratio"].as_f64().unwrap();
    assert!((cr - 1.698).abs() < 1e-3, "{cr}");
    let per = v["per_torque"].as_array().unwrap();
    assert_eq!(per.len(), 3);
    for (p, t) in per.iter().zip([50.0, 100.0, 250.0]) {
        assert_eq!(p["torque_nm"].as_f64().unwrap(), t);
        let k = p["mean_mesh_stiffness_n_per_m"].as_f64().unwrap();
        assert!(k > 1e8 && k < 1e9, "{k}");
        // no relief: STE proportional to torque, p2p = T / (r_b1 k) scale
        let p2p = p["ste_peak_to_peak_m"].as_f64().unwrap();
        assert!(
            p2p > 0.0
                && (p2p / t - per[0]["ste_peak_to_peak_m"].as_f64().unwrap() / 50.0).abs() < 1e-15
        );
    }
    for f in [
        "ste.csv",
        "ste.json",
        "ste_vs_position.png",
        "ste_p2p_vs_torque.png",
    ] {
        assert!(dir.join(f).exists(), "{f}");
    }
    // bad input: a negative torque, an undercut pinion, a missing file
    let e = gf(&[
        "ste",
        pair,
        "--torques",
        "-5",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(!e.status.success() && String::from_utf8_lossy(&e.stderr).contains("torques[0]"));
    let bad = dir.join("undercut.toml");
    std::fs::write(
        &bad,
        std::fs::read_to_string(pair)
            .unwrap()
            .replace("teeth = 19", "teeth = 12"),
    )
    .unwrap();
    let e = gf(&["ste", bad.to_str().unwrap(), "--out", dir.to_str().unwrap()]);
    let msg = String::from_utf8_lossy(&e.stderr);
    assert!(
        !e.status.success()
            && msg.contains("undercut.toml")
            && msg.contains("pinion.profile_shift"),
        "{msg}"
    );
    // --body-model: the thin-web FE body in series raises the mean STE by F c_body
    // and leaves the peak-to-peak alone; a model whose gear is a rigid disc is refused
    let thin = concat!(env!("CARGO_MANIFEST_DIR"), "/models/seed004_fe_thin.toml");
    let o = gf(&[
        "ste",
        pair,
        "--torques",
        "250",
        "--out",
        dir.to_str().unwrap(),
        "--json",
        "--body-model",
        thin,
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let w: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let with = &w["per_torque"][0];
    let without = &per[2];
    let d_mean = with["ste_mean_m"].as_f64().unwrap() - without["ste_mean_m"].as_f64().unwrap();
    assert!(d_mean > 1e-4, "{d_mean}");
    assert!(
        (with["ste_peak_to_peak_m"].as_f64().unwrap()
            / without["ste_peak_to_peak_m"].as_f64().unwrap()
            - 1.0)
            .abs()
            < 1e-9
    );
    let rigid = concat!(env!("CARGO_MANIFEST_DIR"), "/models/seed004.toml");
    let e = gf(&[
        "ste",
        pair,
        "--out",
        dir.to_str().unwrap(),
        "--body-model",
        rigid,
    ]);
    assert!(
        !e.status.success()
            && String::from_utf8_lossy(&e.stderr).contains("not a master of an FE body")
    );
    let e = gf(&["ste", dir.join("none.toml").to_str().unwrap()]);
    assert!(!e.status.success() && String::from_utf8_lossy(&e.stderr).contains("none.toml"));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn simplify_command_compares_and_names_bad_input() {
    let dir = std::env::temp_dir().join(format!("gearflex_cli_simplify_{}", std::process::id()));
    let out = gf(&[
        "simplify",
        "--duration-s",
        "0.2",
        "--out",
        dir.to_str().unwrap(),
    ]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        text.contains("DOFs") && text.contains("connecting torque"),
        "{text}"
    );
    for f in [
        "comparison.csv",
        "connecting_torque.png",
        "mesh_force.png",
        "mesh_force_zoom.png",
    ] {
        assert!(dir.join(f).is_file(), "{f} missing");
    }
    // 0.2 s at dt 2e-5 s, every 5th step kept: 2001 rows plus the header
    let csv = std::fs::read_to_string(dir.join("comparison.csv")).unwrap();
    assert_eq!(csv.lines().count(), 2002);
    // the built-in file round-trips through --print-default
    let out = gf(&["simplify", "--print-default"]);
    let file = dir.join("train.toml");
    std::fs::write(&file, &out.stdout).unwrap();
    let bad = String::from_utf8_lossy(&out.stdout).replace("driven = \"G3\"", "driven = \"G33\"");
    let bad_file = dir.join("bad.toml");
    std::fs::write(&bad_file, bad).unwrap();
    let out = gf(&[
        "simplify",
        bad_file.to_str().unwrap(),
        "--out",
        dir.join("b").to_str().unwrap(),
    ]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("G33") && err.contains("meshes[1]"), "{err}");
    assert!(!dir.join("b").join("comparison.csv").exists());
    let out = gf(&[
        "simplify",
        file.to_str().unwrap(),
        "--reserved",
        "M9",
        "--out",
        dir.join("c").to_str().unwrap(),
    ]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("M9"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn run_contact_writes_named_columns() {
    let dir = std::env::temp_dir().join(format!("gearflex_cli_contact_{}", std::process::id()));
    for kind in ["rapier", "implicit", "spring"] {
        let d = dir.join(kind);
        let out = gf(&[
            "run",
            "--contact",
            kind,
            "--duration-s",
            "0.01",
            "--out",
            d.to_str().unwrap(),
            "--quiet",
        ]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let csv = std::fs::read_to_string(d.join("contact.csv")).unwrap();
        let head = csv.lines().next().unwrap();
        assert_eq!(
            head,
            "time,speed:motor,speed:gear1,speed:gear2,speed:gear3,speed:gear4,speed:load,force:pair1,force:pair2"
        );
        assert!(csv.lines().count() > 100);
        assert!(d.join("speeds.png").is_file() && d.join("mesh_force.png").is_file());
    }
    let out = gf(&[
        "run",
        "--contact",
        "adams",
        "--out",
        dir.join("x").to_str().unwrap(),
    ]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("--contact"));
    let _ = std::fs::remove_dir_all(&dir);
}

/// A fresh temporary directory `gearflex_cli_<tag>_<pid>` with `file` holding `text`;
/// returns (directory, file path).
fn temp_model(tag: &str, file: &str, text: &str) -> (std::path::PathBuf, std::path::PathBuf) {
    let dir = std::env::temp_dir().join(format!("gearflex_cli_{tag}_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let f = dir.join(file);
    std::fs::write(&f, text).unwrap();
    (dir, f)
}

#[test]
fn modes_of_a_torsional_graph_per_clutch_state() {
    let (dir, f) = temp_model(
        "tors",
        "c.toml",
        r#"
name = "clutch"
inertias = [{ name = "a", inertia_kg_m2 = 0.2 }, { name = "b", inertia_kg_m2 = 0.05 }, { name = "c", inertia_kg_m2 = 0.15 }]
shafts = [{ name = "s", between = ["a", "b"], stiffness_nm_per_rad = 1.0e4 }]
clutches = [{ name = "bc", between = ["b", "c"] }]
"#,
    );
    let out = gf(&["modes", "--torsional", f.to_str().unwrap(), "--json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let states = v["states"].as_array().unwrap();
    assert_eq!(states.len(), 2);
    let open = states[0]["frequencies_hz"].as_array().unwrap();
    let w = (1.0e4f64 * (1.0 / 0.2 + 1.0 / 0.05)).sqrt() / std::f64::consts::TAU;
    assert!((open[2].as_f64().unwrap() / w - 1.0).abs() < 1e-10);
    assert_eq!(states[1]["closed"][0], "bc");
    std::fs::write(
        &f,
        "name = \"x\"\ninertias = [{ name = \"a\", inertia_kg_m2 = -1.0 }]\n",
    )
    .unwrap();
    let out = gf(&["modes", "--torsional", f.to_str().unwrap()]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("inertias[0] (a).inertia_kg_m2"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn run_torsional_writes_speed_and_torque_columns() {
    let (dir, f) = temp_model(
        "trun",
        "m.toml",
        r#"
name = "meshed"
inertias = [
  { name = "motor", inertia_kg_m2 = 0.01 },
  { name = "pinion", inertia_kg_m2 = 0.001 },
  { name = "gear", inertia_kg_m2 = 0.02 },
  { name = "load", inertia_kg_m2 = 0.2, damping_nm_s_per_rad = 0.5 },
]
shafts = [
  { name = "in", between = ["motor", "pinion"], stiffness_nm_per_rad = 5.0e3, damping_nm_s_per_rad = 1.0 },
  { name = "out", between = ["gear", "load"], stiffness_nm_per_rad = 2.0e4, damping_nm_s_per_rad = 1.0 },
]
meshes = [{ name = "m", driver = "pinion", driven = "gear", driver_base_radius_m = 0.02, driven_base_radius_m = 0.06, stiffness_n_per_m = 1.0e8, damping_n_s_per_m = 100.0, backlash_m = 5e-5 }]
torques = [{ inertia = "motor", torque_nm = 2.0 }]
"#,
    );
    let o = dir.join("o");
    let out = gf(&[
        "run",
        "--torsional",
        f.to_str().unwrap(),
        "--duration-s",
        "1",
        "--out",
        o.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let csv = std::fs::read_to_string(o.join("torsional.csv")).unwrap();
    let head: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    assert_eq!(
        &head[..5],
        [
            "time",
            "speed:motor",
            "speed:pinion",
            "speed:gear",
            "speed:load"
        ]
    );
    let col = |n: &str| head.iter().position(|h| *h == n).unwrap();
    let row: Vec<f64> = csv
        .lines()
        .last()
        .unwrap()
        .split(',')
        .map(|x| x.parse().unwrap())
        .collect();
    let last: Vec<f64> = [
        "time",
        "speed:motor",
        "speed:pinion",
        "speed:gear",
        "speed:load",
        "torque:in",
        "torque:out",
    ]
    .iter()
    .map(|n| row[col(n)])
    .collect();
    assert!(o.join("events.csv").is_file());
    // the mesh ratio 20/60: the load turns a third as fast as the motor
    assert!((last[1] / last[4] - 3.0).abs() < 1e-3, "{last:?}");
    // torques: at most the motor's 2 N m on the input shaft; the output shaft carries
    // the load's damping torque 0.5 w_L plus its inertia torque (the train accelerates)
    assert!(last[5] > 0.0 && last[5] < 2.0);
    assert!(last[6] > 0.5 * last[4] && last[6] < 3.0 * 2.0);
    assert!(o.join("speeds.png").is_file());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_drivetrain_file_says_what_it_is() {
    // no --torsional: a top-level `inertias` list makes it a drivetrain model, for
    // modes and for run alike; the output equals the flagged command's
    let (dir, f) = temp_model(
        "says",
        "c.toml",
        r#"
name = "clutch"
inertias = [{ name = "a", inertia_kg_m2 = 0.2 }, { name = "b", inertia_kg_m2 = 0.05 }, { name = "c", inertia_kg_m2 = 0.15 }]
shafts = [{ name = "s", between = ["a", "b"], stiffness_nm_per_rad = 1.0e4 }]
clutches = [{ name = "bc", between = ["b", "c"] }]
torques = [{ inertia = "a", torque_nm = 1.0 }]
"#,
    );
    let flagged = gf(&["modes", "--torsional", f.to_str().unwrap(), "--json"]);
    let plain = gf(&["modes", f.to_str().unwrap(), "--json"]);
    assert!(
        plain.status.success(),
        "{}",
        String::from_utf8_lossy(&plain.stderr)
    );
    assert_eq!(plain.stdout, flagged.stdout);
    let o = dir.join("o");
    let out = gf(&[
        "run",
        f.to_str().unwrap(),
        "--duration-s",
        "0.1",
        "--out",
        o.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // a constant torque on a free train: a = T t / J_total on every inertia after 0.1 s
    let csv = std::fs::read_to_string(o.join("torsional.csv")).unwrap();
    let head: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let row: Vec<f64> = csv
        .lines()
        .last()
        .unwrap()
        .split(',')
        .map(|x| x.parse().unwrap())
        .collect();
    let w_a = row[head.iter().position(|h| *h == "speed:a").unwrap()];
    // mean speed of the shaft-coupled a-b: the open clutch leaves c at rest
    let w_b = row[head.iter().position(|h| *h == "speed:b").unwrap()];
    let mean = (0.2 * w_a + 0.05 * w_b) / 0.25;
    assert!((mean / (1.0 * 0.1 / 0.25) - 1.0).abs() < 1e-6, "{mean}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn set_changes_a_parameter_by_its_path() {
    // two equal inertias on one shaft: f = sqrt(k (1/J_a + 1/J_b)) / 2 pi; doubling b's
    // inertia by --set moves the frequency to the closed form of the new values
    let (dir, f) = temp_model(
        "set",
        "s.toml",
        r#"
name = "pair"
inertias = [{ name = "a", inertia_kg_m2 = 0.1 }, { name = "b", inertia_kg_m2 = 0.1 }]
shafts = [{ name = "s", between = ["a", "b"], stiffness_nm_per_rad = 1.0e4 }]
"#,
    );
    let freq = |extra: &[&str]| -> f64 {
        let mut args = vec!["modes", f.to_str().unwrap(), "--json"];
        args.extend_from_slice(extra);
        let out = gf(&args);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        v["frequencies_hz"][1].as_f64().unwrap()
    };
    let tau = std::f64::consts::TAU;
    assert!((freq(&[]) / ((1.0e4f64 * 20.0).sqrt() / tau) - 1.0).abs() < 1e-10);
    let changed = freq(&[
        "--set",
        "inertias.b.inertia_kg_m2=0.2",
        "--set",
        "shafts.s.stiffness_nm_per_rad=4e4",
    ]);
    assert!(
        (changed / ((4.0e4f64 * 15.0).sqrt() / tau) - 1.0).abs() < 1e-10,
        "{changed}"
    );
    // a wrong entry name, a wrong key: errors that name what is there
    let out = gf(&[
        "modes",
        f.to_str().unwrap(),
        "--set",
        "inertias.c.inertia_kg_m2=1",
    ]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("its names: `a`, `b`"));
    let out = gf(&[
        "modes",
        f.to_str().unwrap(),
        "--set",
        "inertias.b.inertia=1",
    ]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("(with --set)") && err.contains("unknown field `inertia`"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// `run FILE --contact` reads the drivetrain file itself, `--set` included: before the
/// first tooth contact the chain is linear, so doubling the motor torque by path
/// doubles every speed; a drivetrain the chain cannot carry is refused naming the file.
#[test]
fn contact_path_runs_the_drivetrain_file() {
    let dir =
        std::env::temp_dir().join(format!("gearflex_cli_contact_file_{}", std::process::id()));
    let speed_at_end = |d: &std::path::Path, col: &str| -> f64 {
        let csv = std::fs::read_to_string(d.join("contact.csv")).unwrap();
        let head: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
        let k = head.iter().position(|h| *h == col).unwrap();
        let last = csv.lines().last().unwrap();
        last.split(',').nth(k).unwrap().parse().unwrap()
    };
    let mut w = Vec::new();
    for (tag, set) in [
        ("base", None),
        ("double", Some("torques.0.torque_nm=1.748e-4")),
    ] {
        let d = dir.join(tag);
        let mut args = vec![
            "run",
            "models/seed001_space_drive.toml",
            "--contact",
            "spring",
            "--duration-s",
            "0.01",
            "--out",
            d.to_str().unwrap(),
            "--quiet",
        ];
        if let Some(s) = set {
            args.extend(["--set", s]);
        }
        let out = gf(&args);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        w.push(speed_at_end(&d, "speed:gear1"));
    }
    assert!(w[0] > 0.0 && (w[1] / w[0] - 2.0).abs() < 1e-6, "{w:?}");
    let out = gf(&[
        "run",
        "models/seed000_shearer.toml",
        "--contact",
        "spring",
        "--out",
        dir.join("x").to_str().unwrap(),
    ]);
    assert!(!out.status.success());
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(
        e.contains("models/seed000_shearer.toml") && e.contains("contact path"),
        "{e}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// Every committed model file runs with `gearflex run FILE` and (where it has masses)
/// `gearflex modes FILE`, the file saying what it is: a parallel train's complete
/// lumped model, a pair file's STE tables; a pair has no modes and a retired chain
/// file is refused with the way to rewrite it.
#[test]
fn train_and_pair_files_need_no_flag() {
    let dir = std::env::temp_dir().join(format!("gearflex_cli_kinds_{}", std::process::id()));
    let out = gf(&["modes", "models/parallel_train.toml", "--json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let f: Vec<f64> = v["frequencies_hz"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    // 20 DOFs (motor, 6 shafts x (x, y, theta), load) less the rigid-body rotation,
    // which is held by the motor's torque-speed slope only in the damping: ~0 Hz first
    assert_eq!(f.len(), 20, "{f:?}");
    assert!(f[0].abs() < 1e-3 * f[1], "{f:?}");
    let d = dir.join("train");
    let out = gf(&[
        "run",
        "models/parallel_train.toml",
        "--duration-s",
        "0.02",
        "--out",
        d.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let csv = std::fs::read_to_string(d.join("train.csv")).unwrap();
    assert_eq!(
        csv.lines().next().unwrap(),
        "time,speed:motor,torque:connecting,force:M1,force:M2,force:M3,force:M4,force:M5"
    );
    assert!(csv.lines().count() > 100);
    let d = dir.join("pair");
    let out = gf(&[
        "run",
        "models/seed004_pair.toml",
        "--out",
        d.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(d.join("ste.json").is_file());
    let out = gf(&["modes", "models/seed004_pair.toml"]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("no modes"));
    std::fs::create_dir_all(&dir).unwrap();
    let chain = dir.join("chain.toml");
    std::fs::write(
        &chain,
        "name = \"c\"\nmotor_inertia_kg_m2 = 1e-5\n[[stages]]\nmodule_m = 1e-3\n",
    )
    .unwrap();
    let out = gf(&[
        "run",
        chain.to_str().unwrap(),
        "--contact",
        "rapier",
        "--out",
        dir.join("c").to_str().unwrap(),
    ]);
    assert!(!out.status.success());
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(
        e.contains("chain.toml") && e.contains("`contact` tables"),
        "{e}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// Inputs that used to abort on allocation, hang, or fail with a misleading message
/// now stop at once with an error naming the parameter, and write nothing.
#[test]
fn oversized_and_misunited_inputs_are_refused_by_name() {
    let seed = std::fs::read_to_string("models/seed004.toml").unwrap();
    let pair = std::fs::read_to_string("models/seed004_pair.toml").unwrap();
    let cases: Vec<(&str, String, Vec<&str>, Vec<&str>)> = vec![
        (
            "beta",
            seed.replace("rayleigh_beta_s = 1.5e-8", "rayleigh_beta_s = -1e-6"),
            vec!["run"],
            vec!["damping.rayleigh_beta_s", ">= 0"],
        ),
        (
            "mpa",
            seed.replace("youngs_modulus_pa = 200e9", "youngs_modulus_pa = 200e3"),
            vec!["modes"],
            vec!["materials.steel.youngs_modulus_pa", "MPa"],
        ),
        (
            "huge_e",
            seed.replace("youngs_modulus_pa = 200e9", "youngs_modulus_pa = 1e300"),
            vec!["modes"],
            vec!["youngs_modulus_pa", "1e300"],
        ),
        (
            "long",
            seed.replace("duration_s = 5.0", "duration_s = 1e6"),
            vec!["run"],
            vec!["run.duration_s", "GB"],
        ),
        (
            "fine",
            seed.replace("max_element_length_m = 0.02", "max_element_length_m = 1e-7"),
            vec!["modes"],
            vec!["max_element_length_m", "elements"],
        ),
        (
            "positions",
            pair.replace("positions = 100", "positions = 100000000"),
            vec!["ste"],
            vec!["positions", "10000"],
        ),
    ];
    for (tag, text, cmd, want) in cases {
        assert!(!text.is_empty());
        let (dir, f) = temp_model(&format!("bad_{tag}"), "m.toml", &text);
        let out_dir = dir.join("out");
        let mut args = cmd.clone();
        args.push(f.to_str().unwrap());
        if cmd[0] != "modes" {
            args.extend(["--out", out_dir.to_str().unwrap()]);
        }
        let out = gf(&args);
        let e = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{tag}: {e}");
        for w in want {
            assert!(e.contains(w), "{tag}: no `{w}` in {e}");
        }
        assert!(
            !out_dir.join("summary.json").exists(),
            "{tag} wrote outputs"
        );
        let _ = std::fs::remove_dir_all(&dir);
    }
    let dir = std::env::temp_dir().join(format!("gearflex_cli_bad_misc_{}", std::process::id()));
    for (args, want) in [
        (
            vec!["mesh", "block", "--divisions", "1000,1000,1000", "--out"],
            vec!["block", "GB"],
        ),
        (
            vec![
                "run",
                "models/seed000_shearer.toml",
                "--duration-s",
                "10",
                "--dt-s",
                "1e-12",
                "--out",
            ],
            vec!["output", "GB"],
        ),
        (
            vec!["simplify", "--dt-s", "0.5", "--out"],
            vec!["dt_s", "samples"],
        ),
    ] {
        let target = dir.join("x.msh");
        let mut a = args.clone();
        let t = target.to_str().unwrap().to_string();
        a.push(&t);
        let out = gf(&a);
        let e = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {e}");
        for w in want {
            assert!(e.contains(w), "{args:?}: no `{w}` in {e}");
        }
        assert!(!target.exists());
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// A mesh in mm read as m is refused by its size, a run that overflows writes nothing,
/// a flag a model kind does not take is refused, and `modes --json` has one schema.
#[test]
fn unit_traps_overflows_and_flags_are_refused_by_name() {
    let dir = std::env::temp_dir().join(format!("gearflex_cli_traps_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // a 200 x 20 x 30 block meant in mm
    let mesh = dir.join("mm.msh");
    let mesh_s = mesh.to_str().unwrap();
    let made = gf(&[
        "mesh",
        "block",
        "--lengths-m",
        "200,20,30",
        "--divisions",
        "4,1,1",
        "--out",
        mesh_s,
    ]);
    assert!(
        made.status.success(),
        "{}",
        String::from_utf8_lossy(&made.stderr)
    );
    let out = gf(&["modes", mesh_s, "--free"]);
    let e = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{e}");
    assert!(
        e.contains("mm.msh") && e.contains("spans 2.0000e2 m") && e.contains("--mesh-unit mm"),
        "{e}"
    );
    let ok = gf(&["modes", mesh_s, "--free", "--mesh-unit", "mm", "--json"]);
    assert!(
        ok.status.success(),
        "{}",
        String::from_utf8_lossy(&ok.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&ok.stdout).unwrap();
    // one schema: frequencies_hz and states, also for a mesh and a model without clutches
    assert_eq!(v["states"][0]["frequencies_hz"], v["frequencies_hz"]);
    let sys = gf(&["modes", "--json", "--count", "3"]);
    let v: serde_json::Value = serde_json::from_slice(&sys.stdout).unwrap();
    assert_eq!(v["states"].as_array().unwrap().len(), 1);
    assert_eq!(v["frequencies_hz"].as_array().unwrap().len(), 3);

    // a load of 1e300 N m overflows: an error, and no CSV that looks complete
    let seed = std::fs::read_to_string("models/seed001_space_drive.toml").unwrap();
    let huge = dir.join("huge.toml");
    std::fs::write(
        &huge,
        seed.replace("torque_nm = 8.74e-5", "torque_nm = 1e300"),
    )
    .unwrap();
    let run_dir = dir.join("huge_out");
    let out = gf(&[
        "run",
        huge.to_str().unwrap(),
        "--duration-s",
        "0.01",
        "--out",
        run_dir.to_str().unwrap(),
    ]);
    let e = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{e}");
    assert!(e.contains("huge.toml"), "{e}");
    assert!(!run_dir.join("torsional.csv").exists());

    // flags a kind does not take
    for (args, want) in [
        (
            vec!["run", "models/seed004.toml", "--duration-s", "1"],
            "run.duration_s",
        ),
        (
            vec!["run", "models/seed001_space_drive.toml", "--step-s", "1e-5"],
            "--implicit-step-s",
        ),
        (
            vec![
                "run",
                "models/parallel_train.toml",
                "--output-step-s",
                "1e-3",
            ],
            "every step",
        ),
    ] {
        let mut a = args.clone();
        let o = dir.join("flags");
        a.extend(["--out", o.to_str().unwrap()]);
        let out = gf(&a);
        let e = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {e}");
        assert!(e.contains(want), "{args:?}: no `{want}` in {e}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// A reader that stops early (`gearflex example | head -1`) ends the CLI quietly.
#[test]
fn a_closed_pipe_ends_the_cli_without_a_panic() {
    use std::process::Stdio;
    let mut child = Command::new(env!("CARGO_BIN_EXE_gearflex"))
        .args(["example", "mixed_dtc_fe_housing"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take()); // the reader goes away before the output is written
    let out = child.wait_with_output().unwrap();
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(!e.contains("panicked"), "{e}");
}

/// A reduction written by `gearflex reduce` is a model input (`reduced = DIR` in an FE
/// body): the model built from it has the natural frequencies of the same model that
/// reduces the same mesh itself, and it runs; keys a reduction already holds are
/// refused by name.
#[test]
fn a_written_reduction_is_a_model_input() {
    let dir = std::env::temp_dir().join(format!("gearflex_cli_reduced_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let msh = dir.join("thin.msh");
    let o = gf(&["mesh", "seed004-gear-thin", "--out", msh.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = gf(&[
        "reduce",
        msh.to_str().unwrap(),
        "--masters",
        "B2_1:rbe2:seat_1,B2_2:rbe2:seat_2,O2:rbe3:base_circle@0,0,0",
        "--method",
        "cb:6",
        "--out",
        dir.join("red").to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let base = gearflex::system::model::SEED004_FE_THIN_TOML
        .replace("method = \"guyan\"", "method = \"cb:6\"");
    // the body's block, from its name to the end of its masters
    let start = base.find("[[fe_bodies]]").unwrap();
    let end = start + base[start..].find("]\n\n").unwrap() + 2;
    let from_mesh = dir.join("from_mesh.toml");
    std::fs::write(&from_mesh, &base).unwrap();
    let from_reduction = dir.join("from_reduction.toml");
    let block = "[[fe_bodies]]\nname = \"gear_body\"\nreduced = \"red\"\norigin_m = [0.1561875, 0.0, 0.0]\n";
    let text = format!("{}{block}{}", &base[..start], &base[end..]);
    std::fs::write(&from_reduction, &text).unwrap();
    let freqs = |p: &std::path::Path| -> Vec<f64> {
        let o = gf(&["modes", p.to_str().unwrap(), "--json"]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        v["frequencies_hz"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect()
    };
    let (a, b) = (freqs(&from_mesh), freqs(&from_reduction));
    assert_eq!(a.len(), b.len());
    assert!(a.len() > 20);
    for (x, y) in a.iter().zip(&b) {
        // the written matrices carry 17 significant digits
        assert!((x - y).abs() <= 1e-9 * x.abs().max(1.0), "{x} vs {y}");
    }
    // it runs
    let o = gf(&[
        "run",
        from_reduction.to_str().unwrap(),
        "--out",
        dir.join("o").to_str().unwrap(),
        "--set",
        "run.duration_s=0.002",
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // a key the reduction already holds is refused, by name
    let bad = dir.join("bad.toml");
    std::fs::write(
        &bad,
        text.replace(
            "reduced = \"red\"",
            "reduced = \"red\"\nmaterial = \"steel\"",
        ),
    )
    .unwrap();
    let e = gf(&["modes", bad.to_str().unwrap()]);
    let msg = String::from_utf8_lossy(&e.stderr);
    assert!(
        !e.status.success()
            && msg.contains("fe_bodies[0] `gear_body`.material")
            && msg.contains("reduction already holds"),
        "{msg}"
    );
    // a missing folder is named
    std::fs::write(
        &bad,
        text.replace("reduced = \"red\"", "reduced = \"nowhere\""),
    )
    .unwrap();
    let e = gf(&["modes", bad.to_str().unwrap()]);
    assert!(!e.status.success() && String::from_utf8_lossy(&e.stderr).contains("nowhere"));
    std::fs::remove_dir_all(&dir).ok();
}

/// A run's folder says what it holds: `manifest.json` (every file of this run, with
/// its size and the command) is written last, and each CSV has a sidecar naming its
/// columns' units; the CSV itself stays one header row and numbers.
#[test]
fn a_run_writes_a_manifest_and_csv_sidecars() {
    let dir = std::env::temp_dir().join(format!("gearflex_cli_manifest_{}", std::process::id()));
    let o = gf(&[
        "run",
        concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/models/seed001_space_drive.toml"
        ),
        "--duration-s",
        "0.02",
        "--out",
        dir.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("manifest.json")).unwrap()).unwrap();
    assert_eq!(m["complete"], true);
    assert!(m["command"].as_str().unwrap().contains("--duration-s 0.02"));
    let files: Vec<(String, u64)> = m["files"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| {
            (
                f["path"].as_str().unwrap().to_string(),
                f["bytes"].as_u64().unwrap(),
            )
        })
        .collect();
    for (p, bytes) in &files {
        // the sizes are the files' as they are
        assert_eq!(std::fs::metadata(dir.join(p)).unwrap().len(), *bytes, "{p}");
    }
    assert!(files.iter().any(|(p, _)| p == "torsional.csv"));
    let side: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("torsional.csv.json")).unwrap())
            .unwrap();
    let header = std::fs::read_to_string(dir.join("torsional.csv")).unwrap();
    let header = header.lines().next().unwrap();
    let cols = side["columns"].as_array().unwrap();
    assert_eq!(cols.len(), header.split(',').count());
    for c in cols {
        let (name, unit) = (c["name"].as_str().unwrap(), c["unit"].as_str());
        let want = match name.split(':').next().unwrap() {
            "time" => "s",
            "speed" => "rad/s",
            "angle" => "rad",
            "torque" => "N m",
            "force" => "N",
            other => panic!("unexpected column kind {other}"),
        };
        assert_eq!(unit, Some(want), "{name}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn identify_reports_on_test_records_no_decision_saw() {
    // fit on 2 s of data with a drive ripple; test on 1.5 s with the ripple (the
    // identified model must be better there on every channel) and on 1.5 s without
    // it (the ripple it added must make the torques worse there: the test records are
    // not fitted)
    let dir = std::env::temp_dir().join(format!("gearflex_cli_test_data_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let model = concat!(env!("CARGO_MANIFEST_DIR"), "/models/identify_demo.toml");
    let gf = |args: &[&str]| {
        let out = Command::new(env!("CARGO_BIN_EXE_gearflex"))
            .args(args)
            .arg("--quiet")
            .output()
            .unwrap();
        (
            out.status.success(),
            String::from_utf8_lossy(&out.stdout).to_string()
                + &String::from_utf8_lossy(&out.stderr),
        )
    };
    let p = |name: &str| dir.join(name).to_str().unwrap().to_string();
    for (file, what, seconds) in [
        ("fit.csv", "torque_ripple:motor:0.24,0.18,37", "2"),
        ("ripple.csv", "torque_ripple:motor:0.24,0.18,37", "1.5"),
        ("none.csv", "none", "1.5"),
    ] {
        let (ok, text) = gf(&[
            "identify",
            model,
            "--data",
            &p(file),
            "--synthesize",
            what,
            "--duration-s",
            seconds,
            "--rate-hz",
            "1000",
        ]);
        assert!(ok, "{text}");
    }
    // a missing test record is refused by name before the loop runs
    let (ok, text) = gf(&[
        "identify",
        model,
        "--data",
        &p("fit.csv"),
        "--test-data",
        &p("absent.csv"),
        "--out",
        &p("rep"),
    ]);
    assert!(!ok && text.contains("absent.csv"), "{text}");
    let (ok, text) = gf(&[
        "identify",
        model,
        "--data",
        &p("fit.csv"),
        "--test-data",
        &p("ripple.csv"),
        "--test-data",
        &p("none.csv"),
        "--out",
        &p("rep"),
    ]);
    assert!(ok, "{text}");
    assert!(text.contains("on the test record"), "{text}");
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("rep/report.json")).unwrap())
            .unwrap();
    assert!(
        !v["effects"].as_array().unwrap().is_empty(),
        "the ripple is found"
    );
    let tests = v["tests"].as_array().unwrap();
    assert_eq!(tests.len(), 2);
    let nrmse = |t: &serde_json::Value, which: &str, ch: &str| t[which][ch].as_f64().unwrap();
    for ch in [
        "speed:motor",
        "torque:input",
        "torque:coupling",
        "torque:load_shaft",
    ] {
        assert!(
            nrmse(&tests[0], "nrmse_after", ch) < nrmse(&tests[0], "nrmse_before", ch),
            "{ch} on the ripple record: {}",
            tests[0]
        );
    }
    for ch in ["torque:input", "torque:coupling", "torque:load_shaft"] {
        assert!(
            nrmse(&tests[1], "nrmse_after", ch) > nrmse(&tests[1], "nrmse_before", ch),
            "{ch} on the record without ripple: {}",
            tests[1]
        );
    }
}
