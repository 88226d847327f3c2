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

/// The seed-004 FE model `text` with one more master `O2_rim` (`master` is its
/// inline table without the name) carrying the gear side of the mesh
/// (`gear_contact_node`), a rigid pinion shaft and a constant mesh stiffness `k`.
fn with_contact_master(text: &str, master: &str, k: f64) -> String {
    let o2 = "  { name = \"O2\", set = \"base_circle\", coupling = \"rbe3\", position_m = [0.0, 0.0, 0.0] },";
    assert!(text.contains(o2));
    let t = text
        .replace(o2, &format!("{o2}\n  {{ name = \"O2_rim\", {master} }},"))
        .replace("gear_node = \"O2\"", "gear_node = \"O2\"\ngear_contact_node = \"O2_rim\"")
        .replace(
            gearflex::system::model::SEED004_FE_TVMS_LINE,
            &format!("tvms = {{ kind = \"constant\", stiffness_n_per_m = {k:e} }}"),
        )
        .replace(
            "[[shafts]]",
            "[materials.stiff]\nyoungs_modulus_pa = 200e14\npoisson_ratio = 0.3\ndensity_kg_m3 = 7800.0\n\n[[shafts]]",
        )
        .replace(
            "inner_diameter_m = 0.0, material = \"steel\" }]",
            "inner_diameter_m = 0.0, material = \"stiff\" }]",
        );
    assert!(
        t.contains("gear_contact_node")
            && t.contains("material = \"stiff\"")
            && t.contains("kind = \"constant\"")
    );
    t
}

/// Static transmission error [m] of a built system under its 250 N m and the body
/// compliance [m/N] along the line of action at its `carrier` master.
fn te_and_body_compliance(text: &str, carrier: &str) -> (f64, f64) {
    use gearflex::analysis::runup::static_solution;
    use gearflex::system::body_compliance::loa_compliance;
    let m = ModelFile::parse(text, "rim").unwrap();
    let sys = GearSystem::build(&m).unwrap();
    let (cfg, _) = gearflex::job::run_config(&m).unwrap();
    let u = static_solution(&sys, &cfg).unwrap();
    let i = sys.dof_labels.iter().position(|l| l == "O1.rz").unwrap();
    let rb1 = sys.meshes[0].geometry.base_radii_m()[0];
    let c = loa_compliance(
        &sys.fe_bodies[0],
        &m.supports,
        carrier,
        &sys.meshes[0].drive,
    )
    .unwrap();
    (u[i].abs() * rb1, c)
}

/// A mesh carried by a master on a sector of the rim (`gear_contact_node`, issue 21
/// item 1). (a) A sector of 180 deg is the whole set, and naming the gear node as
/// the contact node changes nothing: the system is the same to round-off. (b) On a +-5 deg patch of the rim's outer
/// surface at the pitch point, the system's static transmission error is the teeth'
/// `F / k` plus `F c_body`, `c_body` from the reduced body's own matrices with the
/// patch master's arm (two different computations: the whole system's static solve
/// and the body's compliance). The patch is more compliant than the base-circle
/// RBE3 (the local rim deformation the circle spreads out), and more so on the thin
/// web. (c) Bad input names its key.
#[test]
fn a_rim_sector_master_carries_the_mesh_where_the_teeth_load_the_rim() {
    use gearflex::system::model::SEED004_FE_THICK_TOML;
    let k = 4.0e8;
    let f = |text: &str| {
        let m = ModelFile::parse(text, "rim").unwrap();
        250.0
            / GearSystem::build(&m).unwrap().meshes[0]
                .geometry
                .base_radii_m()[0]
    };
    let mut extra = vec![];
    for (web, text) in [
        ("thick", SEED004_FE_THICK_TOML),
        ("thin", SEED004_FE_THIN_TOML),
    ] {
        // (a) O2 itself on a whole-circle sector, named as the contact node
        let plain = with_contact_master(
            text,
            "set = \"rim_outer\", coupling = \"rbe3\", sector = { centre_deg = 180.0, half_width_deg = 5.0 }",
            k,
        )
        .replace("gear_contact_node = \"O2_rim\"", "");
        let o2 = "{ name = \"O2\", set = \"base_circle\", coupling = \"rbe3\", position_m = [0.0, 0.0, 0.0] }";
        assert!(plain.contains(o2));
        let twin = plain
            .replace(
                o2,
                "{ name = \"O2\", set = \"base_circle\", coupling = \"rbe3\", position_m = [0.0, 0.0, 0.0], sector = { centre_deg = 0.0, half_width_deg = 180.0 } }",
            )
            .replace("gear_node = \"O2\"", "gear_node = \"O2\"\ngear_contact_node = \"O2\"");
        let (te_twin, c_twin) = te_and_body_compliance(&twin, "O2");
        let (te_plain, c_plain) = te_and_body_compliance(&plain, "O2");
        assert!(
            (te_twin / te_plain - 1.0).abs() < 1e-9,
            "{web}: {te_twin} vs {te_plain}"
        );
        assert!(
            (c_twin / c_plain - 1.0).abs() < 1e-9,
            "{web}: {c_twin} vs {c_plain}"
        );
        let patch = with_contact_master(
            text,
            "set = \"rim_outer\", coupling = \"rbe3\", sector = { centre_deg = 180.0, half_width_deg = 5.0 }",
            k,
        );
        let (te, c) = te_and_body_compliance(&patch, "O2_rim");
        let force = f(&patch);
        let expect = force / k + force * c;
        eprintln!(
            "{web}: c_body base circle {c_plain:.4e} m/N, rim patch {c:.4e} m/N; system TE {te:.5e} m vs F/k + F c_body {expect:.5e} m"
        );
        assert!((te / expect - 1.0).abs() < 5e-3, "{web}: {te} vs {expect}");
        assert!(c > c_plain, "{web}: patch {c} vs circle {c_plain}");
        extra.push(c - c_plain);
    }
    assert!(
        extra[1] > extra[0],
        "local rim compliance thin {} vs thick {}",
        extra[1],
        extra[0]
    );
    // bad input
    let narrow = with_contact_master(
        SEED004_FE_THIN_TOML,
        "set = \"rim_outer\", coupling = \"rbe3\", sector = { centre_deg = 182.5, half_width_deg = 0.5 }",
        k,
    );
    let e = GearSystem::build(&ModelFile::parse(&narrow, "rim").unwrap())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("masters[3].sector") && e.contains("widen the sector"),
        "{e}"
    );
    let wide = narrow.replace("half_width_deg = 0.5", "half_width_deg = 200.0");
    let e = GearSystem::build(&ModelFile::parse(&wide, "rim").unwrap())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("half_width_deg") && e.contains("(0, 180]"),
        "{e}"
    );
    let other = with_contact_master(
        SEED004_FE_THIN_TOML,
        "set = \"rim_outer\", coupling = \"rbe3\", sector = { centre_deg = 180.0, half_width_deg = 5.0 }",
        k,
    )
    .replace("gear_contact_node = \"O2_rim\"", "gear_contact_node = \"O1\"");
    let e = GearSystem::build(&ModelFile::parse(&other, "rim").unwrap())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("gear_contact_node") && e.contains("not on the body"),
        "{e}"
    );
}

/// Seed 004's own Rayleigh pair (beta 1.5e-8 s, no mesh damping) over the whole
/// 1000 -> 10 000 rpm run-up (issue 21 item 1): with the gear body counted twice (the
/// built-in table keeps the gear's Sainsot foundation term while the FE body holds
/// the same body) the run-up diverges; with the gear's term left to the FE body
/// (`models/seed004_pair_fe_gear.toml`) and the mesh on a +-5 deg rim master it stays
/// bounded. Measured: DF max 5.2e4 (thick) / 2.8e15 (thin) against 8.46 / 6.17; the
/// bounds below (above 100, below 10) were set before it was known that the bounded
/// run is chaotic: over a 16-member round-off ensemble (docs/runup.md, "Chaos") its DF
/// max ranges 5.9-10.2 (thick) and 6.2-8.8 (thin), so a machine whose round-off
/// differs could see this run's thick-web DF above 10 (member 0, the run here, is
/// 8.46). Bounded in every member; the full table diverges in every run tried.
#[test]
fn the_papers_damping_runs_bounded_once_the_gear_body_is_counted_once() {
    use gearflex::analysis::runup::run_modal;
    use gearflex::system::model::{SEED004_FE_THICK_TOML, SEED004_FE_TVMS_LINE, SEED004_TVMS_LINE};
    let df_max = |text: &str| {
        let m = ModelFile::parse(text, "paper damping").unwrap();
        let sys = GearSystem::build(&m).unwrap();
        let (cfg, _) = gearflex::job::run_config(&m).unwrap();
        assert_eq!(
            (cfg.duration_s, cfg.dt_s, cfg.speed_end_rpm),
            (5.0, 1e-5, 10000.0)
        );
        let o = run_modal(&sys, &cfg, None).unwrap();
        let f: Vec<f64> = o.drive_force_n[0]
            .iter()
            .zip(&o.coast_force_n[0])
            .map(|(d, c)| d - c)
            .collect();
        gearflex::signal::dynamic_factor::per_cycle(
            &o.mesh_position[0],
            &o.speed_rpm,
            &f,
            o.static_force_n[0],
        )
        .iter()
        .fold(0.0f64, |m, c| m.max(c.dynamic_factor))
    };
    for (web, text) in [
        ("thick", SEED004_FE_THICK_TOML),
        ("thin", SEED004_FE_THIN_TOML),
    ] {
        // the built-in FE models carry the paper's damping and the table without
        // the gear's foundation term; `paper` puts the full table back
        assert!(text.contains("rayleigh_beta_s = 1.5e-8") && text.contains(SEED004_FE_TVMS_LINE));
        let paper = text.replace(SEED004_FE_TVMS_LINE, SEED004_TVMS_LINE);
        assert_ne!(paper, text);
        let o2 = "  { name = \"O2\", set = \"base_circle\", coupling = \"rbe3\", position_m = [0.0, 0.0, 0.0] },";
        let once = text
            .replace(
                o2,
                &format!("{o2}\n  {{ name = \"O2_rim\", set = \"rim_outer\", coupling = \"rbe3\", sector = {{ centre_deg = 180.0, half_width_deg = 5.0 }} }},"),
            )
            .replace("gear_node = \"O2\"", "gear_node = \"O2\"\ngear_contact_node = \"O2_rim\"");
        assert!(once.contains("gear_contact_node") && once.contains("seed004_pair_fe_gear"));
        let (twice, counted_once) = (df_max(&paper), df_max(&once));
        eprintln!(
            "{web}: DF max {twice:.4e} with the gear body counted twice, {counted_once:.4} once"
        );
        assert!(twice > 100.0, "{web}: {twice}");
        assert!(counted_once < 10.0, "{web}: {counted_once}");
    }
}
