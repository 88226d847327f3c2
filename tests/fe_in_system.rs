//! Reduced FE bodies inside a system model: the builder's super-element (masters,
//! Craig-Bampton modal coordinates, supports) against the full solid model with
//! the same boundary conditions.

use gearflex::fe::assembly::SolidAssembly;
use gearflex::fe::material::Isotropic;
use gearflex::fe::modal::{lowest_modes, rigidly_constrained, to_hz};
use gearflex::mesh::generate::{seed004_gear_body, Resolution, Web};
use gearflex::reduction::{CouplingKind, Master};
use gearflex::system::builder::GearSystem;
use gearflex::system::model::{ModelFile, SEED004_FE_THIN_TOML};

fn gear_only(method: &str) -> String {
    format!(
        r#"
name = "gear_only"
[materials.steel]
youngs_modulus_pa = 200e9
poisson_ratio = 0.3
density_kg_m3 = 7800.0
[[fe_bodies]]
name = "gear_body"
mesh = "builtin:seed004-gear-thin"
material = "steel"
origin_m = [0.1561875, 0.0, 0.0]
method = "{method}"
masters = [
  {{ name = "B2_1", set = "seat_1", coupling = "rbe2" }},
  {{ name = "B2_2", set = "seat_2", coupling = "rbe2" }},
  {{ name = "O2", set = "base_circle", coupling = "rbe3" }},
]
[[supports]]
node = "B2_1"
fixed = ["ux", "uy", "uz"]
[[supports]]
node = "B2_2"
fixed = ["ux", "uy", "uz", "rz"]
"#
    )
}

/// Full solid model, seats tied rigidly to axis nodes: B2_1 translations fixed,
/// B2_2 translations and rz fixed (the other master components free).
fn full_reference(n: usize) -> Vec<f64> {
    let mesh = seed004_gear_body(Web::Thin, Resolution::default()).unwrap();
    let asm = SolidAssembly::new(&mesh, &Isotropic::STEEL).unwrap();
    let ms = vec![
        Master::on_set(&mesh, "B2_1", "seat_1", CouplingKind::Rbe2).unwrap(),
        Master::on_set(&mesh, "B2_2", "seat_2", CouplingKind::Rbe2).unwrap(),
    ];
    let free = [
        [false, false, false, true, true, true],
        [false, false, false, true, true, false],
    ];
    let (k, m) = rigidly_constrained(&asm, &mesh, &ms, &free).unwrap();
    to_hz(&lowest_modes(&k, &m, n).unwrap().eigenvalues)
}

#[test]
fn craig_bampton_body_in_a_system_matches_the_full_solid_model() {
    let full = full_reference(8);
    let cb = GearSystem::build(&ModelFile::parse(&gear_only("cb:24"), "cb").unwrap()).unwrap();
    let f_cb = cb.natural_frequencies_hz().unwrap();
    let g = GearSystem::build(&ModelFile::parse(&gear_only("guyan"), "g").unwrap()).unwrap();
    let f_g = g.natural_frequencies_hz().unwrap();
    // 18 master DOFs - 7 fixed + 24 modal coordinates
    assert_eq!(cb.ndof(), 18 - 7 + 24);
    assert!(cb.dof_labels.iter().any(|l| l == "gear_body.q24"));
    for k in 0..8 {
        assert!(
            f_cb[k] >= full[k] * (1.0 - 1e-8),
            "mode {k}: CB {} below full {}",
            f_cb[k],
            full[k]
        );
        assert!(
            (f_cb[k] - full[k]) / full[k] < 5e-3,
            "mode {k}: CB {} vs full {}",
            f_cb[k],
            full[k]
        );
    }
    // Guyan is an upper bound too, and misses the web modes near 530-650 Hz
    assert!(f_g[0] >= full[0] * (1.0 - 1e-8));
    eprintln!(
        "full {full:?}\nCB {:?}\nGuyan {:?}",
        &f_cb[..8],
        &f_g[..4.min(f_g.len())]
    );
}

/// Statics: whatever the gear body, the static mesh force balances the input
/// torque, F = T / r_b1 (seed 004: 250 N m on r_b1 = 23.43 mm).
#[test]
fn static_mesh_force_with_the_fe_gear_balances_the_torque() {
    let model = ModelFile::parse(SEED004_FE_THIN_TOML, "thin").unwrap();
    let sys = GearSystem::build(&model).unwrap();
    let (cfg, _) = gearflex::job::run_config(&model).unwrap();
    let u = gearflex::analysis::runup::static_solution(&sys, &cfg).unwrap();
    let m = &sys.meshes[0];
    let delta: f64 = m.g_drive.iter().zip(&u).map(|(g, x)| g * x).sum();
    let k = m.tvms.stiffness(0.0, 250.0);
    let f = k * delta;
    let rb1 = 0.5 * 2.625e-3 * 19.0 * 20f64.to_radians().cos();
    assert!(
        ((f - 250.0 / rb1) / (250.0 / rb1)).abs() < 1e-6,
        "static mesh force {f} N vs {}",
        250.0 / rb1
    );
}
