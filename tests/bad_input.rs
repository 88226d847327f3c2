//! Bad model input gives a clear error naming the parameter, never a panic.
use gearflex::job::run_config;
use gearflex::system::builder::GearSystem;
use gearflex::system::model::{ModelFile, SEED004_TOML};

fn err_of(text: &str) -> String {
    match ModelFile::parse(text, "bad.toml") {
        Err(e) => e.to_string(),
        Ok(m) => match GearSystem::build(&m) {
            Err(e) => e.to_string(),
            Ok(_) => match run_config(&m) {
                Err(e) => e.to_string(),
                Ok(_) => panic!("model was accepted"),
            },
        },
    }
}

#[test]
fn unknown_key_is_rejected_with_its_line() {
    let e =
        err_of(&SEED004_TOML.replace("backlash_m = 1.0e-4", "backlash_m = 1.0e-4\nbacklsh = 2"));
    assert!(
        e.contains("bad.toml") && e.contains("backlsh") && e.contains("line"),
        "{e}"
    );
}

#[test]
fn zero_or_negative_dimensions() {
    let e = err_of(&SEED004_TOML.replace("outer_diameter_m = 0.036", "outer_diameter_m = 0.0"));
    assert!(
        e.contains("outer_diameter_m") && e.contains("pinion_shaft"),
        "{e}"
    );
    let e = err_of(&SEED004_TOML.replace(
        "length_m = 0.2, outer_diameter_m = 0.060",
        "length_m = -0.2, outer_diameter_m = 0.060",
    ));
    assert!(e.contains("length_m") && e.contains("gear_shaft"), "{e}");
    let e = err_of(&SEED004_TOML.replace("inner_diameter_m = 0.040", "inner_diameter_m = 0.070"));
    assert!(e.contains("inner_diameter_m"), "{e}");
    let e = err_of(&SEED004_TOML.replace("face_width_m = 0.025", "face_width_m = 0.0"));
    assert!(e.contains("face_width_m"), "{e}");
}

#[test]
fn non_positive_time_step() {
    for dt in ["0.0", "-1e-5"] {
        let e = err_of(&SEED004_TOML.replace("dt_s = 1e-5", &format!("dt_s = {dt}")));
        assert!(e.contains("run.dt_s"), "{e}");
    }
}

#[test]
fn gear_seat_outside_its_shaft() {
    let e = err_of(&SEED004_TOML.replace("O1 = 0.0", "O1 = 0.35"));
    assert!(e.contains("O1") && e.contains("outside the shaft"), "{e}");
}

#[test]
fn unrestrained_mechanism_names_the_free_dof() {
    // drop the rotation lock of the driven shaft: the whole train can spin
    let e = err_of(&SEED004_TOML.replace(
        "fixed = [\"ux\", \"uy\", \"uz\", \"rz\"]",
        "fixed = [\"ux\", \"uy\", \"uz\"]",
    ));
    assert!(
        e.contains("unrestrained mechanism") && e.contains(".rz"),
        "{e}"
    );
    // drop every axial support: the gear shaft slides along z
    let e = err_of(
        &SEED004_TOML
            .replace(
                "fixed = [\"ux\", \"uy\", \"uz\"]",
                "fixed = [\"ux\", \"uy\"]",
            )
            .replace(
                "fixed = [\"ux\", \"uy\", \"uz\", \"rz\"]",
                "fixed = [\"ux\", \"uy\", \"rz\"]",
            ),
    );
    assert!(
        e.contains("unrestrained mechanism") && e.contains(".uz"),
        "{e}"
    );
}

#[test]
fn wrong_centre_distance_and_unknown_names() {
    let e =
        err_of(&SEED004_TOML.replace("axis_xy_m = [0.1561875, 0.0]", "axis_xy_m = [0.16, 0.0]"));
    assert!(e.contains("centre distance"), "{e}");
    let e = err_of(&SEED004_TOML.replace("pinion_node = \"O1\"", "pinion_node = \"Q1\""));
    assert!(e.contains("unknown node `Q1`"), "{e}");
    let e = err_of(&SEED004_TOML.replace("dof = \"rz\"", "dof = \"rq\""));
    assert!(e.contains("rq"), "{e}");
    let e = err_of(&SEED004_TOML.replace(
        "integrator = \"average_acceleration\"",
        "integrator = \"euler\"",
    ));
    assert!(e.contains("run.integrator"), "{e}");
}
