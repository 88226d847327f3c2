//! Every example runs, at its quick size (`--quick`, documented in each example's
//! header), in `cargo test`: it must exit 0, print no non-finite number, and every
//! file it says it wrote must exist and be non-empty. The quick sizes exercise the
//! same stages as the full runs; the README's numbers come from the full runs (the
//! command beside each). The examples are built by `cargo test` itself (into
//! `target/<profile>/examples/`); these tests run those executables from the
//! repository root, so their quick outputs land in `out/quick/`.
//!
//! The Aalto examples need the measured-data bundle, which is not part of the
//! repository: without it they say SKIPPED and exit 0, and that is checked too.

use std::path::PathBuf;
use std::process::Command;

/// The built example `name`, next to this test's executable
/// (`target/<profile>/deps/examples-*` -> `target/<profile>/examples/<name>`).
fn executable(name: &str) -> PathBuf {
    let me = std::env::current_exe().expect("the test's own path");
    let profile_dir = me
        .parent()
        .and_then(|deps| deps.parent())
        .expect("the test runs from target/<profile>/deps");
    profile_dir
        .join("examples")
        .join(format!("{name}{}", std::env::consts::EXE_SUFFIX))
}

/// A printed token that is a non-finite number (`NaN`, `inf`, `-inf`, with any
/// punctuation around it).
fn non_finite(token: &str) -> bool {
    let t = token.trim_matches(|c: char| !c.is_ascii_alphanumeric());
    let t = t.to_ascii_lowercase();
    t == "nan" || t == "inf" || t == "infinity"
}

/// Run `name --quick` with `args`, check the generic contract and return its stdout.
fn quick(name: &str, args: &[&str]) -> String {
    let exe = executable(name);
    assert!(
        exe.exists(),
        "{} is not built: a whole `cargo test` builds the examples, a lone \
         `cargo test --test examples` does not (run `cargo build --release --examples` first)",
        exe.display()
    );
    let out = Command::new(&exe)
        .arg("--quick")
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap_or_else(|e| panic!("cannot start {}: {e}", exe.display()));
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(
        out.status.success(),
        "`{name} --quick` failed ({}):\n--- stdout\n{stdout}\n--- stderr\n{stderr}",
        out.status
    );
    for line in stdout.lines() {
        assert!(
            !line.split_whitespace().any(non_finite),
            "`{name} --quick` printed a non-finite number: {line}"
        );
    }
    // every file the example reports as written exists and is not empty; on a
    // line `wrote a/b.csv, c.png` a bare name is in the first path's folder
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    for line in stdout.lines() {
        let Some(rest) = line.trim().strip_prefix("wrote ") else {
            continue;
        };
        let paths: Vec<&str> = rest.split(", ").map(str::trim).collect();
        let folder = PathBuf::from(paths[0])
            .parent()
            .map(PathBuf::from)
            .unwrap_or_default();
        for (i, path) in paths.iter().enumerate() {
            let mut p = root.join(path);
            if i > 0 && !path.contains('/') {
                p = root.join(&folder).join(path);
            }
            assert!(
                p.exists(),
                "`{name} --quick` says it wrote {path}, which does not exist ({})",
                p.display()
            );
            if p.is_file() {
                let len = std::fs::metadata(&p).map(|m| m.len()).unwrap_or(0);
                assert!(len > 0, "`{name} --quick` wrote an empty {path}");
            }
        }
    }
    stdout
}

/// The Aalto data bundle is present (else the Aalto examples say SKIPPED).
fn aalto_data() -> bool {
    let dir = std::env::var("GEARFLEX_AALTO")
        .map(PathBuf::from)
        .unwrap_or_else(|_| {
            PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/measured/aalto_testbench")
        });
    dir.join("parameters.toml").exists()
}

fn contains(stdout: &str, what: &str, name: &str) {
    assert!(
        stdout.contains(what),
        "`{name} --quick` did not print `{what}`:\n{stdout}"
    );
}

#[test]
fn aalto_baseline() {
    let s = quick("aalto_baseline", &[]);
    if aalto_data() {
        contains(&s, "impulse", "aalto_baseline");
        contains(&s, "plots in out/quick/aalto_baseline", "aalto_baseline");
    } else {
        contains(&s, "SKIPPED", "aalto_baseline");
    }
}

#[test]
fn aalto_identify() {
    let s = quick("aalto_identify", &["impulse"]);
    if aalto_data() {
        contains(&s, "NRMSE", "aalto_identify");
        contains(
            &s,
            "report in out/quick/aalto_identify/impulse_speed",
            "aalto_identify",
        );
    } else {
        contains(&s, "SKIPPED", "aalto_identify");
    }
}

#[test]
fn aalto_cross_validation() {
    let s = quick("aalto_cross_validation", &[]);
    if aalto_data() {
        contains(&s, "identified on `impulse`", "aalto_cross_validation");
        for set in ["impulse (fit)", "sin ", "step ", "ice_2000 "] {
            contains(&s, set, "aalto_cross_validation");
        }
        contains(
            &s,
            "sum over the experiments not fitted: published",
            "aalto_cross_validation",
        );
        contains(&s, "shrunk", "aalto_cross_validation");
    } else {
        contains(&s, "SKIPPED", "aalto_cross_validation");
    }
}

#[test]
fn aalto_model() {
    let s = quick("aalto_model", &[]);
    if aalto_data() {
        contains(
            &s,
            "wrote out/quick/aalto_testbench/aalto_testbench.toml",
            "aalto_model",
        );
    } else {
        contains(&s, "SKIPPED", "aalto_model");
    }
}

#[test]
fn contact_timing() {
    let s = quick("contact_timing", &[]);
    contains(&s, "us/step", "contact_timing");
}

#[test]
fn housing_wall_sweep() {
    let s = quick("housing_wall_sweep", &[]);
    contains(
        &s,
        "max mesh force 10 mm vs 50 mm walls",
        "housing_wall_sweep",
    );
}

#[test]
fn identify_timing() {
    let s = quick("identify_timing", &[]);
    contains(&s, "total wall: data step", "identify_timing");
}

#[test]
fn identify_battery() {
    // the quick size: the demo's drive ripple, 2 s at 5 kHz, found; the FE null record
    // (Craig-Bampton data, Guyan model) with nothing added
    let s = quick("identify_battery", &[]);
    contains(&s, "none (FE, cb:40 data)", "identify_battery");
    contains(
        &s,
        "found 1 of 1 effects at the right place (0 at another kind or place, 0 missed); \
         false alarms on null records: 0 of 1",
        "identify_battery",
    );
}

#[test]
fn mixed_drivetrain() {
    let s = quick("mixed_drivetrain", &[]);
    contains(&s, "clutch closed: natural frequencies", "mixed_drivetrain");
    contains(&s, "bearing B1_1", "mixed_drivetrain");
}

#[test]
fn parallel_simplification() {
    let s = quick("parallel_simplification", &[]);
    contains(&s, "wall-time ratio complete", "parallel_simplification");
}

#[test]
fn reduced_vs_full() {
    let s = quick("reduced_vs_full", &[]);
    contains(&s, "per-step ratio full / guyan", "reduced_vs_full");
    contains(&s, "mesh_force_error_vs_modes.png", "reduced_vs_full");
}

#[test]
fn reduction_timing() {
    let s = quick("reduction_timing", &[]);
    contains(&s, "craig-bampton 20 modes", "reduction_timing");
    contains(&s, "thin-web run-up", "reduction_timing");
}

#[test]
fn tet10_reduction_timing() {
    // the committed hex20 body at --quick; both methods in their own process, each
    // line with its nnz(L) from the library's timing output
    let s = quick("tet10_reduction_timing", &[]);
    contains(&s, "guyan     20304", "tet10_reduction_timing");
    contains(&s, "cb:20     20304", "tet10_reduction_timing");
    contains(&s, "reduced to 38 DOF", "tet10_reduction_timing");
    assert!(
        !s.contains(" - ") && !s.contains("factor - "),
        "an nnz(L) or the flops are missing:\n{s}"
    );
}

#[test]
fn runup_timing() {
    let s = quick("runup_timing", &[]);
    contains(&s, "modal SMW, all", "runup_timing");
    contains(&s, "cut-off", "runup_timing");
}

#[test]
fn seed000_shearer() {
    let s = quick("seed000_shearer", &[]);
    contains(&s, "Eq. 7 equivalent damping", "seed000_shearer");
}

#[test]
fn seed001_contact() {
    let s = quick("seed001_contact", &[]);
    contains(&s, "gear 1 meets gear 2", "seed001_contact");
    // the contact column stepped implicitly
    let s = quick("seed001_contact", &["implicit"]);
    contains(&s, "gear 1 meets gear 2", "seed001_contact implicit");
    contains(&s, "implicit, spring dt", "seed001_contact implicit");
}

#[test]
fn seed001_space_drive() {
    let s = quick("seed001_space_drive", &[]);
    contains(&s, "gear 1 crosses the backlash", "seed001_space_drive");
    contains(&s, "braking from steady running", "seed001_space_drive");
    contains(&s, "the paper's protocol: from rest", "seed001_space_drive");
}

#[test]
fn seed003_two_speed() {
    let s = quick("seed003_two_speed", &[]);
    contains(&s, "ratio, ring clutch 2 held", "seed003_two_speed");
    // the paper's 3-DOF set beside its printed frequencies (tests/seed003_three_dof.rs)
    contains(&s, "1022.119", "seed003_two_speed");
}

#[test]
fn torsional_timing() {
    let s = quick("torsional_timing", &[]);
    contains(&s, "torsional-lateral chain", "torsional_timing");
}

#[test]
fn web_flexibility() {
    let s = quick("web_flexibility", &[]);
    contains(&s, "wrote", "web_flexibility");
}

#[test]
fn an_unknown_flag_is_refused() {
    let exe = executable("contact_timing");
    let out = Command::new(&exe)
        .arg("--quikc")
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("runs");
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("unknown flag `--quikc`"));
}

#[test]
fn train_housing_walls() {
    let s = quick("train_housing_walls", &[]);
    contains(&s, "max reserved mesh force", "train_housing_walls");
    contains(&s, "simplified, tied", "train_housing_walls");
    // Seed 002 Fig. 18: the thinner wall raises the maximum mesh force (+5 %, +6.5 %
    // for 10 vs 50 mm). The complete model with its supports coupled through the FE
    // housing must show that sign on both bearing sets (the size is reported, not
    // pinned: README seed table, docs/housings.md).
    for b in ["stiff", "soft"] {
        let line = s
            .lines()
            .find(|l| l.trim_start().starts_with(b) && l.contains("complete, coupled"))
            .unwrap_or_else(|| panic!("no coupled line for {b} bearings:\n{s}"));
        let pct: f64 = line
            .split(':')
            .nth(1)
            .and_then(|r| r.split_whitespace().next())
            .and_then(|v| v.parse().ok())
            .unwrap_or_else(|| panic!("cannot read the change in `{line}`"));
        assert!(
            pct > 0.0,
            "{b} bearings: thin vs thick wall {pct} % (paper: +5 %)\n{s}"
        );
    }
}
