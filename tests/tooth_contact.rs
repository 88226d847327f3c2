//! Tooth contact: involute geometry, potential-energy tooth compliance, load
//! sharing, STE/TVMS tables (issue 4). References: textbook closed forms (ISO 21771,
//! Niemann/Winter), the seed-004 digest, and ROSS 2.3's independent potential-energy
//! implementation (tests/reference/ross/make_tvms_reference.py -> tvms_seed004.json).

use gearflex::tooth::compliance::Elastic;
use gearflex::tooth::involute::{inv, GearSpec, Pair, PairSpec};
use gearflex::tooth::ste::{compute, share_load, SteOptions};
use gearflex::tooth::tables::{read_json, write, PairFile};
use std::f64::consts::PI;

const STEEL: Elastic = Elastic {
    e_pa: 200e9,
    nu: 0.3,
};

fn spur(z1: u32, z2: u32) -> PairSpec {
    PairSpec {
        module_m: 2.625e-3,
        pressure_angle_deg: 20.0,
        helix_angle_deg: 0.0,
        face_width_m: 0.025,
        centre_distance_m: None,
        pinion: GearSpec::standard(z1),
        gear: GearSpec::standard(z2),
    }
}

fn seed004_file() -> PairFile {
    PairFile::load(std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/models/seed004_pair.toml"
    )))
    .unwrap()
}

fn err_text(s: &PairSpec) -> String {
    Pair::new(s).unwrap_err().to_string()
}

#[test]
fn seed004_radii_and_contact_ratio_match_the_digest_and_ross() {
    let p = Pair::new(&spur(19, 100)).unwrap();
    // digest: pitch radii 24.94 / 131.25 mm, base radii 23.43 / 123.33 mm
    assert!((p.gears[0].r_p - 24.94e-3).abs() < 1e-5);
    assert!((p.gears[1].r_p - 131.25e-3).abs() < 1e-5);
    assert!((p.gears[0].r_b - 23.43e-3).abs() < 1e-5);
    assert!((p.gears[1].r_b - 123.33e-3).abs() < 1e-5);
    let r: serde_json::Value =
        serde_json::from_str(include_str!("reference/ross/tvms_seed004.json")).unwrap();
    let cr = r["contact_ratio"].as_f64().unwrap();
    assert!(
        (p.eps_alpha - cr).abs() < 1e-9,
        "{} vs ROSS {cr}",
        p.eps_alpha
    );
    // tooth thickness on the pitch circle: p/2 (x = 0)
    let g = &p.gears[0];
    let s = 2.0 * g.r_p * g.involute_half_angle(g.r_p, p.alpha_n, p.alpha_t);
    assert!((s - PI * 2.625e-3 / 2.0).abs() < 1e-12, "{s}");
    // the sampled profile (fillet + involute) interpolates it closely
    let sp = 2.0 * g.r_p * g.half_angle(g.r_p);
    assert!((sp / s - 1.0).abs() < 1e-4, "{sp} vs {s}");
    // and the cutter trochoid joins the involute at the form radius without a step
    for gear in &p.gears {
        let below = gear.half_angle(gear.r_form - 1e-6);
        let at = gear.involute_half_angle(gear.r_form, p.alpha_n, p.alpha_t);
        assert!(
            below >= at - 1e-6 && below - at < 0.01 * at,
            "fillet {below} vs involute {at}"
        );
    }
}

#[test]
fn tvms_agrees_with_ross_potential_energy_implementation() {
    let r: serde_json::Value =
        serde_json::from_str(include_str!("reference/ross/tvms_seed004.json")).unwrap();
    let pf = seed004_file();
    assert_eq!(pf.pinion.bore_radius_m, r["pinion_bore_radius_m"].as_f64());
    assert_eq!(pf.gear.bore_radius_m, r["gear_bore_radius_m"].as_f64());
    let (_, t) = pf.compute(&[250.0]).unwrap();
    let k = &t.k_n_per_m[0];
    let mean = t.mean_stiffness(0);
    let max = k.iter().cloned().fold(0.0, f64::max);
    let min = k.iter().cloned().fold(f64::MAX, f64::min);
    // the two codes differ in the fillet curve (ROSS: its own transition curve;
    // here the cutter trochoid) and in Sainsot's u_f (ROSS measures it from the
    // contact point, here from where the load line crosses the centreline);
    // measured: +4.3 % mean, +4.0 % max, +4.1 % min
    for (name, ours, key) in [
        ("mean", mean, "mesh_stiffness_mean_n_per_m"),
        ("max (double contact)", max, "mesh_stiffness_max_n_per_m"),
        ("min (single contact)", min, "mesh_stiffness_min_n_per_m"),
    ] {
        let theirs = r[key].as_f64().unwrap();
        let e = ours / theirs - 1.0;
        assert!(
            e.abs() < 0.06,
            "{name}: {ours:.4e} vs ROSS {theirs:.4e} ({e:+.3})"
        );
    }
    // and within 15 % of ISO 6336-1's empirical c_gamma_alpha b (5.12e8 N/m here)
    let g = gearflex::tooth::geometry::PairGeometry::seed004();
    let iso = gearflex::tooth::iso6336::mean_mesh_stiffness(&g);
    assert!(
        (mean / iso - 1.0).abs() < 0.15,
        "{mean:.4e} vs ISO {iso:.4e}"
    );
}

#[test]
fn undercut_limit_is_the_textbook_one() {
    // basic rack h_f* = 1.25, rho* = 0.38: straight flank ends 1.0 m_n below the
    // datum, so x_min = 1 - z sin^2(alpha) / 2 and z_min = 2 / sin^2(20 deg) = 17.1
    let mut s = spur(17, 60);
    assert!(err_text(&s).contains("undercut"), "{}", err_text(&s));
    s.pinion.teeth = 18;
    assert!(Pair::new(&s).is_ok());
    s.pinion.teeth = 12;
    let x_min = 1.0 - 12.0 * 20f64.to_radians().sin().powi(2) / 2.0;
    let e = err_text(&s);
    assert!(e.contains(&format!("{x_min:.4}")), "{e} (x_min {x_min:.4})");
    s.pinion.profile_shift = x_min + 1e-3;
    assert!(Pair::new(&s).is_ok(), "{:?}", Pair::new(&s).err());
}

#[test]
fn backlash_follows_the_centre_distance() {
    let mut s = spur(19, 100);
    s.pinion.profile_shift = 0.3;
    s.gear.profile_shift = 0.1;
    let p0 = Pair::new(&s).unwrap();
    assert!(p0.backlash_n.abs() < 1e-12, "{}", p0.backlash_n);
    // inv alpha_w = inv alpha + 2 tan alpha (x1 + x2) / (z1 + z2)
    let iw = inv(20f64.to_radians()) + 2.0 * 20f64.to_radians().tan() * 0.4 / 119.0;
    assert!((inv(p0.alpha_wt) - iw).abs() < 1e-12);
    // a small increase da of the centre distance opens j_n = 2 da sin(alpha_w)
    let da = 20e-6;
    s.centre_distance_m = Some(p0.a + da);
    let p1 = Pair::new(&s).unwrap();
    let expect = 2.0 * da * p0.alpha_wt.sin();
    assert!(
        (p1.backlash_n / expect - 1.0).abs() < 0.01,
        "{} vs {expect}",
        p1.backlash_n
    );
    s.centre_distance_m = Some(p0.a - da);
    let e = err_text(&s);
    assert!(
        e.contains("backlash below zero") && e.contains("centre_distance_m"),
        "{e}"
    );
}

#[test]
fn bad_geometry_is_refused_with_the_parameter_named() {
    let mut s = spur(19, 100);
    s.pinion.addendum_coeff = 0.45;
    s.gear.addendum_coeff = 0.45;
    assert!(
        err_text(&s).contains("contact ratio below 1"),
        "{}",
        err_text(&s)
    );
    let mut s = spur(19, 100);
    s.pinion.profile_shift = 1.2;
    let e = err_text(&s);
    assert!(e.contains("pointed") && e.contains("pinion"), "{e}");
    let mut s = spur(19, 100);
    s.gear.addendum_coeff = 1.6;
    let e = err_text(&s);
    assert!(e.contains("tip interference"), "{e}");
    let mut s = spur(19, 100);
    s.face_width_m = -1.0;
    assert!(err_text(&s).contains("face_width_m"));
    let mut s = spur(19, 100);
    s.pinion.tip_relief_m = 1e-5;
    assert!(err_text(&s).contains("pinion.tip_relief_m/tip_relief_length_m"));
    let mut s = spur(19, 100);
    s.gear.bore_radius_m = Some(0.2);
    assert!(err_text(&s).contains("gear.bore_radius_m"));
}

#[test]
fn load_sharing_by_deflection_compatibility() {
    // two equal contacts share equally
    let (d, m) = share_load(&mut [(2e-9, 0.0), (2e-9, 0.0)], 1000.0);
    assert_eq!(m, 2);
    assert!((d - 1e-6).abs() < 1e-18);
    // a gap larger than the single-contact deflection keeps the second unloaded
    let (d, m) = share_load(&mut [(1e-9, 5e-6), (1e-9, 0.0)], 1000.0);
    assert_eq!(m, 1);
    assert!((d - 1e-6).abs() < 1e-18);
    // a smaller gap: delta = (F + e/c) / (2/c)
    let (d, m) = share_load(&mut [(1e-9, 0.5e-6), (1e-9, 0.0)], 1000.0);
    assert_eq!(m, 2);
    assert!((d - 0.75e-6).abs() < 1e-18);
}

#[test]
fn ste_is_linear_in_torque_without_relief_and_not_with_it() {
    let p = Pair::new(&spur(19, 100)).unwrap();
    let t = compute(&p, STEEL, &[50.0, 250.0], SteOptions::for_pair(&p)).unwrap();
    for (a, b) in t.ste_m[0].iter().zip(&t.ste_m[1]) {
        assert!((b / a - 5.0).abs() < 1e-12);
    }
    // spur, eps = 1.698: a double-contact zone of 0.698 of the cycle from q = 0
    let n2 = t.loaded_pairs[0].iter().filter(|&&n| n == 2.0).count();
    assert!((n2 as f64 / 100.0 - 0.698).abs() < 0.011, "{n2}");
    // with tip relief the mean stiffness rises with torque toward the unrelieved one
    let mut s = spur(19, 100);
    for g in [&mut s.pinion, &mut s.gear] {
        g.tip_relief_m = 10e-6;
        g.tip_relief_length_m = 3e-3;
    }
    let pr = Pair::new(&s).unwrap();
    let torques = [25.0, 100.0, 400.0, 1600.0];
    let tr = compute(&pr, STEEL, &torques, SteOptions::for_pair(&pr)).unwrap();
    let k0 = t.mean_stiffness(0);
    for i in 1..torques.len() {
        assert!(tr.mean_stiffness(i) > tr.mean_stiffness(i - 1));
    }
    assert!(tr.mean_stiffness(3) < k0 && tr.mean_stiffness(3) > 0.95 * k0);
    // at 25 N m the relieved pairs never touch where both are in relief: one pair
    let s_mid = 0.5 * 3e-3; // deep in the gear's relief at A
    let q = s_mid / pr.p_bt;
    let i = (q * 100.0).round() as usize;
    assert_eq!(tr.loaded_pairs[0][i], 1.0);
}

#[test]
fn helical_with_unit_overlap_has_an_almost_constant_mesh_stiffness() {
    let mut s = spur(19, 100);
    // eps_beta = b sin(beta) / (pi m_n) = 1
    let beta = (PI * 2.625e-3 / 0.025).asin();
    s.helix_angle_deg = beta.to_degrees();
    let p = Pair::new(&s).unwrap();
    assert!((p.eps_beta - 1.0).abs() < 1e-9, "{}", p.eps_beta);
    let t = compute(&p, STEEL, &[250.0], SteOptions::for_pair(&p)).unwrap();
    let k = &t.k_n_per_m[0];
    let fl = |k: &[f64]| {
        (k.iter().cloned().fold(0.0, f64::max) - k.iter().cloned().fold(f64::MAX, f64::min))
            / (k.iter().sum::<f64>() / k.len() as f64)
    };
    let ps = Pair::new(&spur(19, 100)).unwrap();
    let ts = compute(&ps, STEEL, &[250.0], SteOptions::for_pair(&ps)).unwrap();
    let (f_h, f_s) = (fl(k), fl(&ts.k_n_per_m[0]));
    assert!(
        f_h < 0.1 * f_s,
        "helical fluctuation {f_h:.4} vs spur {f_s:.4}"
    );
    // a small helix angle tends to the spur pair (normal stiffness, cos^2 beta_b)
    let mut s = spur(19, 100);
    s.helix_angle_deg = 0.5;
    let p = Pair::new(&s).unwrap();
    let t = compute(
        &p,
        STEEL,
        &[250.0],
        SteOptions {
            slices: 200,
            ..SteOptions::for_pair(&p)
        },
    )
    .unwrap();
    assert!((t.mean_stiffness(0) / ts.mean_stiffness(0) - 1.0).abs() < 0.01);
}

#[test]
fn tables_round_trip_through_json_into_the_mesh_spring() {
    let pf = seed004_file();
    let (p, t) = pf.compute(&[50.0, 250.0]).unwrap();
    let dir = std::env::temp_dir().join(format!("gearflex_ste_{}", std::process::id()));
    let files = write(&p, &t, &dir).unwrap();
    assert_eq!(files.len(), 4);
    let tv = read_json(&dir.join("ste.json")).unwrap();
    for (i, tq) in [50.0, 250.0].iter().enumerate() {
        for (j, q) in t.positions.iter().enumerate() {
            let k = tv.stiffness(*q, *tq);
            assert!((k / t.k_n_per_m[i][j] - 1.0).abs() < 1e-6);
        }
    }
    // Eq. 6 on the table: k = T / (r_b1 STE) for spur
    assert!((t.k_n_per_m[1][10] - 250.0 / (t.rb1_m * t.ste_m[1][10])).abs() < 1e-3);
    let csv = std::fs::read_to_string(dir.join("ste.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 100);
    // a broken file is refused with its name
    std::fs::write(dir.join("bad.json"), "{\"format\": \"other\"}").unwrap();
    let e = read_json(&dir.join("bad.json")).unwrap_err().to_string();
    assert!(e.contains("bad.json") && e.contains("gearflex ste"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn pair_file_errors_name_file_and_line() {
    let e = PairFile::parse("module_m = 1e-3\npressure_angle_deg = 20\nface_width_m = 0.01\nfoo = 1\n[pinion]\nteeth = 20\n[gear]\nteeth = 40\n", "p.toml")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("p.toml") && e.contains("foo") && e.contains("line 4"),
        "{e}"
    );
    let pf = PairFile::parse("module_m = 1e-3\npressure_angle_deg = 20\nface_width_m = 0.01\n[pinion]\nteeth = 20\n[gear]\nteeth = 40\n", "p.toml").unwrap();
    let e = pf.compute(&[0.0]).unwrap_err().to_string();
    assert!(e.contains("torques[0]"), "{e}");
}

#[test]
fn the_built_in_run_up_uses_the_potential_energy_table() {
    use gearflex::system::builder::GearSystem;
    use gearflex::system::model::{ModelFile, SEED004_TOML, SEED004_TVMS_LINE};
    // the other tests swap this line for constant stiffnesses: it must be there
    assert!(SEED004_TOML.contains(SEED004_TVMS_LINE));
    let m = ModelFile::parse(SEED004_TOML, "<built-in>").unwrap();
    let sys = GearSystem::build(&m).unwrap();
    let tv = &sys.meshes[0].tvms;
    assert!(tv.label.starts_with("potential-energy"), "{}", tv.label);
    let (_, t) = seed004_file().compute(&[250.0]).unwrap();
    for (j, q) in t.positions.iter().enumerate() {
        let k = tv.stiffness(*q, 250.0);
        assert!(
            (k / t.k_n_per_m[0][j] - 1.0).abs() < 1e-9,
            "{q}: {k} vs {}",
            t.k_n_per_m[0][j]
        );
    }
}

/// Item 4, no double counting: with the driven gear a Guyan-reduced FE body in the
/// system and the tooth table holding tooth + fillet compliance only, the static
/// transmission error of the assembled system under 250 N m (pinion side made
/// rigid, so that only the mesh and the gear body deflect) equals the pair's STE
/// including that body, `STE_teeth + F c_body`, with `c_body` from the reduced
/// body's own 18 x 18 stiffness under the model's supports (measured: agreement to
/// 5e-6). The body here is gear + hollow shaft (as in seed 004), so `c_body`
/// (1.87e-8 m/N thick, 1.98e-8 m/N thin) is mostly the shaft's torsion to its
/// locked end; the web adds 1.07e-9 m/N. Thin web: higher mean STE, the same
/// peak-to-peak (seed 004, Figure 6).
#[test]
fn system_te_with_an_fe_body_equals_the_pair_ste_including_the_body() {
    use gearflex::analysis::runup::static_solution;
    use gearflex::system::body_compliance::loa_compliance;
    use gearflex::system::builder::GearSystem;
    use gearflex::system::model::{ModelFile, SEED004_FE_THICK_TOML, SEED004_FE_THIN_TOML};
    let pf = seed004_file();
    let (_, teeth) = pf.compute(&[250.0]).unwrap();
    let f = 250.0 / teeth.rb1_m;
    let mut incl_means = vec![];
    let mut incl_p2p = vec![];
    for (web, text0) in [
        ("thick", SEED004_FE_THICK_TOML),
        ("thin", SEED004_FE_THIN_TOML),
    ] {
        let text = text0
            .replace(
                "[[shafts]]",
                "[materials.stiff]\nyoungs_modulus_pa = 200e14\npoisson_ratio = 0.3\ndensity_kg_m3 = 7800.0\n\n[[shafts]]",
            )
            .replace(
                "inner_diameter_m = 0.0, material = \"steel\" }]",
                "inner_diameter_m = 0.0, material = \"stiff\" }]",
            );
        assert!(text.contains("material = \"stiff\""));
        let mut c_body = None;
        let mut te = vec![];
        let probe_positions = [5usize, 40, 85];
        for &ip in &probe_positions {
            let k = teeth.k_n_per_m[0][ip];
            let t = text.replace(
                gearflex::system::model::SEED004_FE_TVMS_LINE,
                &format!("tvms = {{ kind = \"constant\", stiffness_n_per_m = {k:e} }}"),
            );
            assert_ne!(t, text);
            let m = ModelFile::parse(&t, web).unwrap();
            let sys = GearSystem::build(&m).unwrap();
            if c_body.is_none() {
                // from the reduced body's own 18 x 18 stiffness, not the system's
                assert_eq!(sys.fe_bodies[0].stiffness.nrows(), 18);
                c_body = Some(
                    loa_compliance(&sys.fe_bodies[0], &m.supports, "O2", &sys.meshes[0].drive)
                        .unwrap(),
                );
            }
            let (cfg, _) = gearflex::job::run_config(&m).unwrap();
            let u = static_solution(&sys, &cfg).unwrap();
            let i = sys.dof_labels.iter().position(|l| l == "O1.rz").unwrap();
            te.push(u[i].abs() * teeth.rb1_m);
        }
        let c_body = c_body.unwrap();
        let o = SteOptions {
            body_compliance_m_per_n: c_body,
            ..SteOptions::for_pair(&Pair::new(&pf.spec()).unwrap())
        };
        let incl = compute(
            &Pair::new(&pf.spec()).unwrap(),
            pf.elastic().unwrap(),
            &[250.0],
            o,
        )
        .unwrap();
        for (j, &ip) in probe_positions.iter().enumerate() {
            let expect = incl.ste_m[0][ip];
            assert!((expect - (teeth.ste_m[0][ip] + f * c_body)).abs() < 1e-15);
            let e = te[j] / expect - 1.0;
            assert!(e.abs() < 5e-3, "{web} web, position {ip}: system TE {:.5e} vs STE incl. body {expect:.5e} ({e:+.2e})", te[j]);
        }
        incl_means.push(incl.ste_mean(0));
        incl_p2p.push(incl.ste_peak_to_peak(0));
        eprintln!(
            "{web}: c_body {c_body:.4e} m/N, mean STE incl. body {:.4e} m, p2p {:.4e} m",
            incl.ste_mean(0),
            incl.ste_peak_to_peak(0)
        );
    }
    assert!(
        incl_means[1] > incl_means[0] * 1.02,
        "thin {} vs thick {}",
        incl_means[1],
        incl_means[0]
    );
    assert!((incl_p2p[1] / incl_p2p[0] - 1.0).abs() < 0.01);
}

#[test]
fn sainsot_extrapolation_is_reported_not_hidden() {
    use gearflex::tooth::tables::{to_json, warnings};
    // seed 004: the pinion's rim on the 36 mm shaft is thin (h_fi = 1.2) and the
    // 100-tooth gear on a 30 mm bore is deep (h_fi = 4.3): both outside the fit
    let pf = seed004_file();
    let (p, t) = pf.compute(&[250.0]).unwrap();
    let w = warnings(&p);
    assert_eq!(w.len(), 2, "{w:?}");
    assert!(w[0].starts_with("pinion") && w[1].starts_with("gear"));
    assert_eq!(to_json(&p, &t)["warnings"].as_array().unwrap().len(), 2);
    // 30 teeth of 2 mm on a bore of half the root radius: inside the fit
    let mut s = spur(30, 30);
    s.module_m = 2e-3;
    let r_f = 30e-3 - 2.5e-3;
    s.pinion.bore_radius_m = Some(0.5 * r_f);
    s.gear.bore_radius_m = Some(0.5 * r_f);
    assert!(warnings(&Pair::new(&s).unwrap()).is_empty());
}

#[test]
fn both_pairs_against_ross_at_their_measured_gaps() {
    // the gaps to ROSS pinned where they were measured (2026-12-18), so that a change
    // of either code's tooth compliance shows, in either direction: the fillet curve
    // and Sainsot's u_f differ between the two codes (see the test above). A second,
    // ratio-1 pair (tests/reference/ross/make_tvms_reference.py -> tvms_62_62.json):
    // both gears alike, m 2 mm, b 20 mm, bores 40 mm, at 100 N m
    let pair_62 = PairFile::parse(
        r#"
module_m = 2.0e-3
pressure_angle_deg = 20.0
face_width_m = 0.020
youngs_modulus_pa = 200e9
poisson_ratio = 0.3
positions = 100

[pinion]
teeth = 62
bore_radius_m = 0.020

[gear]
teeth = 62
bore_radius_m = 0.020
"#,
        "62_62.toml",
    )
    .unwrap();
    let cases = [
        (
            "seed 004, 250 N m",
            seed004_file(),
            250.0,
            include_str!("reference/ross/tvms_seed004.json"),
            MEASURED_SEED004,
        ),
        (
            "62/62, 100 N m",
            pair_62,
            100.0,
            include_str!("reference/ross/tvms_62_62.json"),
            MEASURED_62_62,
        ),
    ];
    for (case, pf, torque, json, measured) in cases {
        let r: serde_json::Value = serde_json::from_str(json).unwrap();
        let (pair, t) = pf.compute(&[torque]).unwrap();
        let cr = r["contact_ratio"].as_f64().unwrap();
        assert!(
            (pair.eps_alpha - cr).abs() < 1e-9,
            "{case}: {} vs ROSS {cr}",
            pair.eps_alpha
        );
        let k = &t.k_n_per_m[0];
        let ours = [
            t.mean_stiffness(0),
            k.iter().cloned().fold(0.0, f64::max),
            k.iter().cloned().fold(f64::MAX, f64::min),
        ];
        for (i, key) in [
            "mesh_stiffness_mean_n_per_m",
            "mesh_stiffness_max_n_per_m",
            "mesh_stiffness_min_n_per_m",
        ]
        .iter()
        .enumerate()
        {
            let theirs = r[*key].as_f64().unwrap();
            let e = ours[i] / theirs - 1.0;
            println!(
                "{case} {key}: {:.5e} vs ROSS {theirs:.5e} ({e:+.4})",
                ours[i]
            );
            assert!(
                (e - measured[i]).abs() < 0.005,
                "{case} {key}: {:.4e} vs ROSS {theirs:.4e}: {e:+.4}, measured {:+.4}",
                ours[i],
                measured[i]
            );
        }
    }
}

/// gearflex / ROSS - 1 of the mean, max and min mesh stiffness, as measured.
const MEASURED_SEED004: [f64; 3] = [0.0426, 0.0405, 0.0408];
const MEASURED_62_62: [f64; 3] = [0.0475, 0.0461, 0.0463];
/// gearflex / FE contact - 1 of the mean and peak-to-peak STE at the FE's twelve
/// positions, as measured: [variant][plane stress, plane strain][mean, p-p].
/// Measured 2026-12-21 (the JSON's run): the 2 % target is met by none of them.
const MEASURED_FE: [[[f64; 2]; 2]; 3] = [
    [[-0.1573, 0.8233], [-0.1123, 0.9020]],
    [[-0.0631, 0.4111], [-0.0131, 0.4720]],
    [[-0.1099, 0.0715], [-0.0623, 0.1177]],
];

#[test]
fn fe_contact_reference_of_the_seed004_pair_at_250_nm() {
    // the third reference of issue 21 item 3: CalculiX + Gmsh FE contact of the
    // complete 19/100 gears in the transverse section, bores held rigid as both
    // potential-energy codes assume (tests/reference/fe_contact/make_ste_reference.py,
    // its own involute and rack-fillet geometry). Compared like with like: our STE at
    // the FE's twelve positions, against plane stress (the potential-energy codes'
    // state) and plane strain (the wide face's), for our three tooth-pair models
    let r: serde_json::Value =
        serde_json::from_str(include_str!("reference/fe_contact/ste_seed004_250nm.json")).unwrap();
    let pf = seed004_file();
    let pair = Pair::new(&pf.spec()).unwrap();
    let cr = r["geometry"]["contact_ratio"].as_f64().unwrap();
    assert!(
        (pair.eps_alpha - cr).abs() < 1e-9,
        "{} vs {cr}",
        pair.eps_alpha
    );
    let pb = r["geometry"]["base_pitch_m"].as_f64().unwrap();
    assert!((pair.p_bt / pb - 1.0).abs() < 1e-9);
    // the reference's own check: its bodies' mean rotation at a ring below the teeth
    // against the closed form of an annulus held at its bore
    let closed = &r["closed_form_annulus_m"];
    for row in r["plane_stress"]["positions"].as_array().unwrap() {
        for body in ["pinion_body_m", "gear_body_m"] {
            let fe = row["body_torsion_to_rings"][body].as_f64().unwrap();
            let cf = closed[body].as_f64().unwrap();
            assert!(
                (fe / cf - 1.0).abs() < 0.05,
                "{body} at q {}: FE {fe:e} vs {cf:e}",
                row["q"]
            );
        }
    }
    let n = 1200;
    let base = SteOptions {
        positions: n,
        ..SteOptions::for_pair(&pair)
    };
    let variants = [
        ("independent pairs", base),
        (
            "body coupling",
            SteOptions {
                body_coupling: true,
                ..base
            },
        ),
        (
            "body coupling + extended contact",
            SteOptions {
                body_coupling: true,
                extended_contact: true,
                ..base
            },
        ),
    ];
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let p2p = |v: &[f64]| {
        v.iter().cloned().fold(f64::MIN, f64::max) - v.iter().cloned().fold(f64::MAX, f64::min)
    };
    for (iv, (variant, o)) in variants.iter().enumerate() {
        let t = compute(&pair, pf.elastic().unwrap(), &[250.0], *o).unwrap();
        for (ic, case) in ["plane_stress", "plane_strain"].iter().enumerate() {
            let rows = r[case]["positions"].as_array().unwrap();
            let (mut ours, mut fe) = (Vec::new(), Vec::new());
            for row in rows {
                let q = row["q"].as_f64().unwrap();
                let i = (q * n as f64).round() as usize;
                assert!(
                    (i as f64 / n as f64 - q).abs() < 1e-9,
                    "position {q} off our grid"
                );
                ours.push(t.ste_m[0][i]);
                fe.push(row["ste_m"].as_f64().unwrap());
            }
            let gaps = [mean(&ours) / mean(&fe) - 1.0, p2p(&ours) / p2p(&fe) - 1.0];
            println!(
                "{variant} vs FE {case}: mean STE {:.3} vs {:.3} um ({:+.4}), p-p {:.3} vs {:.3} um ({:+.4})",
                mean(&ours) * 1e6,
                mean(&fe) * 1e6,
                gaps[0],
                p2p(&ours) * 1e6,
                p2p(&fe) * 1e6,
                gaps[1]
            );
            let measured = MEASURED_FE[iv][ic];
            for (k, what) in ["mean", "peak-to-peak"].iter().enumerate() {
                assert!(
                    (gaps[k] - measured[k]).abs() < 0.005,
                    "{variant} vs FE {case}, {what} STE: ours / FE - 1 = {:+.4}, measured {:+.4}",
                    gaps[k],
                    measured[k]
                );
            }
        }
    }
}

#[test]
fn rigid_separation_outside_the_path_against_a_corner_to_flank_distance() {
    // before A the gear's tip corner, after E the pinion's, against the mating flank,
    // both gears in their kinematic positions; the reference measures the shortest
    // corner-to-flank distance on its own profiles (make_ste_reference.py,
    // rigid_separations), we turn one gear (Pair::outside_separation_m)
    let r: serde_json::Value =
        serde_json::from_str(include_str!("reference/fe_contact/ste_seed004_250nm.json")).unwrap();
    let pair = Pair::new(&seed004_file().spec()).unwrap();
    let rows = r["rigid_separation_outside_path"]["rows"]
        .as_array()
        .unwrap();
    assert_eq!(rows.len(), 24);
    for row in rows {
        let (s, gap) = (row[0].as_f64().unwrap(), row[1].as_f64().unwrap());
        let ours = pair.outside_separation_m(s).unwrap();
        println!(
            "s {s:+.4e} m: ours {ours:.4e} corner-to-flank {gap:.4e} ({:+.4})",
            ours / gap - 1.0
        );
        // measured 2026-12-21: within 1 % beyond 0.15 mm from A and E; closer to A
        // up to 46 nm apart (the gear corner meets the pinion at its form radius,
        // where our sampled profile is interpolated linearly): 1 % + 50 nm
        assert!(
            (ours - gap).abs() < 0.01 * gap + 5e-8,
            "s = {s:.5e} m: {ours:.4e} vs corner-to-flank {gap:.4e} m"
        );
    }
    // inside the path, none; at A and E it closes
    assert!(pair.outside_separation_m(0.5 * pair.g_alpha).is_none());
    let (at_a, at_e) = (
        pair.outside_separation_m(-1e-7).unwrap(),
        pair.outside_separation_m(pair.g_alpha + 1e-7).unwrap(),
    );
    println!("separation 0.1 um before A {at_a:.3e} m, after E {at_e:.3e} m");
    // measured 2026-12-21: 3.79e-8 m before A (the profile interpolation of the note
    // above), 9.96e-10 m after E, where the corner-to-flank gap is quadratic in the
    // distance and so ~1e-15 m: both are interpolation, bounded by the same 50 nm
    // before A and by 5 nm after E
    assert!(at_a < 5e-8 && at_e < 5e-9, "{at_a:e}, {at_e:e}");
}

#[test]
fn body_coupling_and_extended_contact_do_what_their_derivations_say() {
    use gearflex::tooth::ste::body_rotation_compliance;
    let pf = seed004_file();
    let pair = Pair::new(&pf.spec()).unwrap();
    let mat = pf.elastic().unwrap();
    let base = SteOptions {
        positions: 200,
        ..SteOptions::for_pair(&pair)
    };
    let f = 250.0 / pair.gears[0].r_b;
    let t0 = compute(&pair, mat, &[250.0], base).unwrap();
    let tc = compute(
        &pair,
        mat,
        &[250.0],
        SteOptions {
            body_coupling: true,
            ..base
        },
    )
    .unwrap();
    let te = compute(
        &pair,
        mat,
        &[250.0],
        SteOptions {
            extended_contact: true,
            ..base
        },
    )
    .unwrap();
    // the annulus torsion by hand, r_b^2 (1/r_int^2 - 1/r_f^2) / (4 pi G b) per gear, from the
    // pair file's data: pinion r_b 23.43358 mm, bore 18 mm, root 21.65625 mm; gear r_b
    // 123.33466 mm, bore 30 mm, root 127.96875 mm; G = 200 GPa / 2.6; b = 25 mm
    let g = 200e9 / 2.6;
    let one = |rb: f64, ri: f64, rf: f64| {
        rb * rb * (1.0 / (ri * ri) - 1.0 / (rf * rf)) / (4.0 * PI * g * 0.025)
    };
    let hand = one(23.43358473e-3, 18e-3, 21.65625e-3) + one(123.3346565e-3, 30e-3, 127.96875e-3);
    let c0 = body_rotation_compliance(&pair, mat);
    assert!((c0 / hand - 1.0).abs() < 1e-8, "{c0:e} vs {hand:e}");
    let (mut single, mut double) = (0, 0);
    for p in 0..200 {
        let (a, c, e) = (t0.ste_m[0][p], tc.ste_m[0][p], te.ste_m[0][p]);
        if t0.loaded_pairs[0][p] == 1.0 {
            // one pair: (c_i - c_0) F + c_0 F = c_i F
            assert!((c / a - 1.0).abs() < 1e-12, "position {p}: {c:e} vs {a:e}");
            single += 1;
        } else {
            // two pairs: each also turns the body under the other, by less than c_0 F
            assert!(
                c > a + 0.2 * c0 * f && c < a + c0 * f,
                "position {p}: {c:e} vs {a:e}"
            );
            double += 1;
        }
        // more pairs can only share the load
        assert!(e <= a * (1.0 + 1e-12), "position {p}: {e:e} vs {a:e}");
        assert!(te.loaded_pairs[0][p] >= t0.loaded_pairs[0][p]);
    }
    assert!(
        single > 50 && double > 100,
        "{single} single, {double} double"
    );
    // at 250 N m the pairs outside the path take load in most of the single-contact zone
    let extended = (0..200)
        .filter(|&p| te.loaded_pairs[0][p] > t0.loaded_pairs[0][p])
        .count();
    assert!(extended > single / 2, "{extended} of {single}");
}

/// `foundation = false` on a gear (its body is an FE body of the system that carries
/// the mesh on its rim, issue 21 item 1): Sainsot's foundation term of that gear, and
/// only it, leaves the tooth compliance; the body-rotation compliance keeps the
/// pinion's annulus alone (the closed form by hand); the Sainsot extrapolation warning
/// of that gear goes; the STE drops at every position. For the seed-004 gear on its
/// 30 mm bore the term is large: the mean mesh stiffness at 250 N m rises from
/// 4.59e8 to 7.92e8 N/m (measured), the share an FE gear body counts a second time
/// when the table keeps it.
#[test]
fn a_gear_without_its_foundation_term_loses_exactly_that_term() {
    use gearflex::tooth::compliance::tooth;
    use gearflex::tooth::ste::body_rotation_compliance;
    use gearflex::tooth::tables::warnings;
    let pf = seed004_file();
    let spec = pf.spec();
    let mut nf_spec = spec.clone();
    nf_spec.gear.foundation = false;
    let (pair, nf) = (Pair::new(&spec).unwrap(), Pair::new(&nf_spec).unwrap());
    let mat = pf.elastic().unwrap();
    let (g, h) = (&pair.gears[1], &nf.gears[1]);
    for k in 0..=10 {
        let r = g.r_form + (g.r_a - g.r_form) * k as f64 / 10.0;
        let (a, b) = (tooth(g, r, pair.b, mat), tooth(h, r, pair.b, mat));
        assert!(a.foundation > 0.0 && b.foundation == 0.0);
        assert_eq!((a.bending, a.shear, a.axial), (b.bending, b.shear, b.axial));
        assert!((b.total() - (a.total() - a.foundation)).abs() < 1e-15 * a.total());
        // the pinion keeps its term
        let p = nf.gears[0].r_form + (nf.gears[0].r_a - nf.gears[0].r_form) * k as f64 / 10.0;
        assert_eq!(
            tooth(&pair.gears[0], p, pair.b, mat).foundation,
            tooth(&nf.gears[0], p, pair.b, mat).foundation
        );
    }
    let g_mod = 200e9 / 2.6;
    let pinion = 23.43358473e-3f64.powi(2)
        * (1.0 / 18e-3f64.powi(2) - 1.0 / 21.65625e-3f64.powi(2))
        / (4.0 * PI * g_mod * 0.025);
    let c0 = body_rotation_compliance(&nf, mat);
    assert!((c0 / pinion - 1.0).abs() < 1e-8, "{c0:e} vs {pinion:e}");
    let (wa, wb) = (warnings(&pair), warnings(&nf));
    assert!(wa.iter().any(|w| w.starts_with("gear")), "{wa:?}");
    assert!(
        wb.iter().all(|w| !w.starts_with("gear")) && wb.len() + 1 == wa.len(),
        "{wb:?}"
    );
    let o = SteOptions::for_pair(&pair);
    let (ta, tb) = (
        compute(&pair, mat, &[250.0], o).unwrap(),
        compute(&nf, mat, &[250.0], o).unwrap(),
    );
    for p in 0..ta.ste_m[0].len() {
        assert!(tb.ste_m[0][p] < ta.ste_m[0][p], "position {p}");
    }
    let mean_k = |t: &gearflex::tooth::ste::SteTable| {
        t.k_n_per_m[0].iter().sum::<f64>() / t.k_n_per_m[0].len() as f64
    };
    eprintln!(
        "mean mesh stiffness at 250 N m: {:.4e} N/m with the gear's foundation, {:.4e} without",
        mean_k(&ta),
        mean_k(&tb)
    );
}
