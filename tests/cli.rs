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
        line.contains("df_max=") && line.contains("tvms=stand-in"),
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
    assert!(csv.starts_with("# mesh stiffness: STAND-IN"));
    assert!(!csv.contains("NaN"));
    let bad = Command::new(env!("CARGO_BIN_EXE_gearflex"))
        .args(["run", dir.join("missing.toml").to_str().unwrap()])
        .output()
        .unwrap();
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("missing.toml"));
    std::fs::remove_dir_all(&dir).ok();
}
