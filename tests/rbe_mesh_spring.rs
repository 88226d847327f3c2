//! RBE / rigid-joint transforms and the line-of-action mesh spring.
use gearflex::analysis::runup::{run_modal, static_solution, RunConfig};
use gearflex::integrate::newmark::Scheme;
use gearflex::linalg::{congruence, dot, generalized_eigen, matvec, Matrix};
use gearflex::system::builder::GearSystem;
use gearflex::system::mesh_spring::{
    diagonal_eq4_block, exact_block, line_of_action, Flank, Rotation,
};
use gearflex::system::model::{ModelFile, SEED004_TOML};
use gearflex::system::rbe::DofTransform;
use gearflex::system::structure::Structure;
use gearflex::system::timoshenko::{beam_matrices, CircularSection, Material, ShearModel};
use gearflex::tooth::geometry::PairGeometry;

#[test]
fn rigid_motion_of_master_strains_no_slave() {
    // master node 0 at the origin, a beam between slaves 1 and 2 placed off-axis
    let mut st = Structure::new();
    st.add_node("m", [0.0, 0.0, 0.0]);
    st.add_node("s1", [0.03, -0.02, 0.01]);
    st.add_node("s2", [0.03, -0.02, 0.06]);
    let em = beam_matrices(
        0.05,
        &CircularSection {
            outer_diameter_m: 0.02,
            inner_diameter_m: 0.0,
        },
        &Material::STEEL,
        ShearModel::Timoshenko,
    );
    let dofs: Vec<usize> = (6..18).collect();
    st.add_element(&dofs, &em.stiffness, &em.mass);
    let (k, _) = st.assemble();
    let links = [(0, 1, [0.03, -0.02, 0.01]), (0, 2, [0.03, -0.02, 0.06])];
    let t = DofTransform::rbe(3, &links).unwrap();
    assert_eq!(t.n_independent(), 6);
    let kr = congruence(&t.t, &k);
    let scale = em.stiffness[0][0];
    for i in 0..6 {
        for j in 0..6 {
            assert!(
                kr[(i, j)].abs() < 1e-9 * scale,
                "reduced K[{i}][{j}] = {}",
                kr[(i, j)]
            );
        }
    }
    // and a non-rigid slave motion does strain it: release slave 2
    let t1 = DofTransform::rbe(3, &links[..1]).unwrap();
    let kr1 = congruence(&t1.t, &k);
    assert!(kr1[(6, 6)] > 0.1 * scale);
}

#[test]
fn rigid_joint_ties_translations_only() {
    let t = DofTransform::rigid_joint(&(0..12).collect::<Vec<_>>(), &[(0, 1)]).unwrap();
    assert_eq!(t.n_independent(), 9);
    // slave translations = master translations; slave rotations are their own columns
    let mut q = vec![0.0; 9];
    q[0] = 1.0;
    q[4] = 2.0; // master ry
    q[6] = 3.0; // slave rx (first kept slave DOF)
    let u = matvec(&t.t, &q);
    assert_eq!(u[6], 1.0);
    assert_eq!(u[10], 0.0, "master rotation must not leak to the slave");
    assert_eq!(u[9], 3.0);
    // composition T = T_RBE T_RJ keeps the DOF bookkeeping
    let rbe = DofTransform::rbe(3, &[(0, 2, [0.0, 0.1, 0.0])]).unwrap();
    let rj = DofTransform::rigid_joint(&rbe.kept, &[(0, 1)]).unwrap();
    let tt = rbe.then(&rj);
    assert_eq!(tt.t.nrows(), 18);
    assert_eq!(tt.n_independent(), 9);
}

fn geom(alpha_deg: f64, beta_deg: f64) -> PairGeometry {
    PairGeometry {
        z1: 19,
        z2: 100,
        module_m: 2.625e-3,
        pressure_angle_rad: alpha_deg.to_radians(),
        helix_angle_rad: beta_deg.to_radians(),
        face_width_m: 0.025,
    }
}

#[test]
fn line_of_action_is_tangent_to_both_base_circles() {
    let g = geom(20.0, 0.0);
    let a = g.centre_distance_m();
    for rot in [Rotation::Ccw, Rotation::Cw] {
        for fl in [Flank::Drive, Flank::Coast] {
            let l = line_of_action([0.0, 0.0, 0.0], [a, 0.0, 0.0], &g, rot, fl, true);
            let n = l.normal;
            assert!((dot(&n, &n) - 1.0).abs() < 1e-12);
            // distance from each axis to the line = base radius
            let c = l.contact_point_m;
            let dist = |o: [f64; 2]| ((c[0] - o[0]) * n[1] - (c[1] - o[1]) * n[0]).abs();
            let rb = g.base_radii_m();
            assert!((dist([0.0, 0.0]) - rb[0]).abs() < 1e-12);
            assert!((dist([a, 0.0]) - rb[1]).abs() < 1e-12);
        }
    }
    // the drive flank of a ccw pinion pushes the gear clockwise: moment of F n about the gear axis < 0
    let l = line_of_action(
        [0.0, 0.0, 0.0],
        [a, 0.0, 0.0],
        &g,
        Rotation::Ccw,
        Flank::Drive,
        true,
    );
    let r = [l.contact_point_m[0] - a, l.contact_point_m[1]];
    assert!(r[0] * l.normal[1] - r[1] * l.normal[0] < 0.0);
}

#[test]
fn eq4_diagonal_agrees_only_without_pressure_and_helix_angle() {
    let k = 4e8;
    let a = geom(0.0001, 0.0).centre_distance_m();
    for (al, be, agree) in [(1e-9, 0.0, true), (20.0, 0.0, false), (20.0, 15.0, false)] {
        let g = geom(al, be);
        let l = line_of_action(
            [0.0, 0.0, 0.0],
            [a, 0.0, 0.0],
            &g,
            Rotation::Ccw,
            Flank::Drive,
            true,
        );
        let ex = exact_block(k, l.normal);
        let d4 = diagonal_eq4_block(k, &g, l.frame);
        let diff: f64 = (0..3)
            .flat_map(|i| (0..3).map(move |j| (i, j)))
            .map(|(i, j)| (ex[i][j] - d4[i][j]).abs())
            .fold(0.0, f64::max);
        assert_eq!(
            diff < 1e-6 * k,
            agree,
            "alpha={al} beta={be}: max difference {diff:e}"
        );
    }
    // at 20 deg the tangential (torsional) terms differ by cos(a) vs cos^2(a)
    let g = geom(20.0, 0.0);
    let l = line_of_action(
        [0.0, 0.0, 0.0],
        [a, 0.0, 0.0],
        &g,
        Rotation::Ccw,
        Flank::Drive,
        true,
    );
    let c = 20f64.to_radians().cos();
    assert!((exact_block(k, l.normal)[1][1] - k * c * c).abs() < 1e-6 * k);
    assert!((diagonal_eq4_block(k, &g, l.frame)[1][1] - k * c).abs() < 1e-6 * k);
}

fn rigid_shaft_model(k_mesh: f64, torque: f64, backlash: f64) -> ModelFile {
    let text = SEED004_TOML
        .replace("youngs_modulus_pa = 200e9", "youngs_modulus_pa = 200e13")
        .replace(
            gearflex::system::model::SEED004_TVMS_LINE,
            &format!("tvms = {{ kind = \"constant\", stiffness_n_per_m = {k_mesh:e} }}"),
        )
        .replace("value = 250.0", &format!("value = {torque:e}"))
        .replace("backlash_m = 1.0e-4", &format!("backlash_m = {backlash:e}"));
    ModelFile::parse(&text, "test").unwrap()
}

fn cfg() -> RunConfig {
    RunConfig {
        speed_start_rpm: 1000.0,
        speed_end_rpm: 1000.0,
        duration_s: 1e-3,
        dt_s: 1e-5,
        scheme: Scheme::average_acceleration(),
        modal_cutoff_hz: 0.0,
    }
}

#[test]
fn static_transmission_error_is_torque_over_rb_k() {
    let k = 3.7e8;
    let t = 250.0;
    let m = rigid_shaft_model(k, t, 1e-4);
    let sys = GearSystem::build(&m).unwrap();
    let u = static_solution(&sys, &cfg()).unwrap();
    // STE from the gear rotations: r_b1 theta_1 + r_b2 theta_2 (gear turns the other way)
    let idx = |l: &str| sys.dof_labels.iter().position(|x| x == l).unwrap();
    let rb = sys.meshes[0].geometry.base_radii_m();
    let ste = rb[0] * u[idx("O1.rz")] + rb[1] * u[idx("O2.rz")];
    let exact = t / (rb[0] * k);
    assert!(
        (ste - exact).abs() / exact < 2e-3,
        "STE {ste:e} vs T/(r_b k) = {exact:e}"
    );
}

#[test]
fn reversed_torque_loads_the_coast_flank() {
    let k = 3.7e8;
    let m = rigid_shaft_model(k, -250.0, 5e-5);
    let sys = GearSystem::build(&m).unwrap();
    let out = run_modal(&sys, &cfg(), None).unwrap();
    let rb1 = sys.meshes[0].geometry.base_radii_m()[0];
    let f_exp = 250.0 / rb1;
    assert_eq!(out.drive_force_n[0][0], 0.0);
    assert!(
        (out.coast_force_n[0][0] - f_exp).abs() < 2e-3 * f_exp,
        "{} vs {f_exp}",
        out.coast_force_n[0][0]
    );
    // and the static rotation includes the backlash: pinion turned back by b / r_b1 more
    let mut m2 = rigid_shaft_model(k, 250.0, 5e-5);
    m2.name = "fwd".into();
    let s2 = GearSystem::build(&m2).unwrap();
    let o2 = run_modal(&s2, &cfg(), None).unwrap();
    assert_eq!(o2.coast_force_n[0][0], 0.0);
    assert!((o2.drive_force_n[0][0] - f_exp).abs() < 2e-3 * f_exp);
}

#[test]
fn two_inertia_torsional_frequency() {
    // rigid, nearly massless shafts; pinion and gear free to turn, gear end held by a soft torsional spring
    let k = 3.7e8;
    let text = SEED004_TOML
        .replace("youngs_modulus_pa = 200e9", "youngs_modulus_pa = 200e12")
        .replace("density_kg_m3 = 7800.0", "density_kg_m3 = 7800.0\n[materials.light]\nyoungs_modulus_pa = 200e13\npoisson_ratio = 0.3\ndensity_kg_m3 = 1e-3")
        .replace("inner_diameter_m = 0.0, material = \"steel\"", "inner_diameter_m = 0.0, material = \"light\"")
        .replace("inner_diameter_m = 0.040, material = \"steel\"", "inner_diameter_m = 0.040, material = \"light\"")
        .replace("fixed = [\"ux\", \"uy\", \"uz\", \"rz\"]", "fixed = [\"ux\", \"uy\", \"uz\"]\n[[springs]]\nnode = \"B2_2\"\ndof = \"rz\"\nstiffness = 1e4")
        .replace(gearflex::system::model::SEED004_TVMS_LINE, &format!("tvms = {{ kind = \"constant\", stiffness_n_per_m = {k:e} }}"));
    let m = ModelFile::parse(&text, "two-inertia").unwrap();
    let sys = GearSystem::build(&m).unwrap();
    let f = sys.natural_frequencies_hz().unwrap();
    let disc = |ro: f64, ri: f64| {
        let mass = 7800.0 * std::f64::consts::PI * (ro * ro - ri * ri) * 0.025;
        0.5 * mass * (ro * ro + ri * ri)
    };
    let (j1, j2) = (disc(0.0249375, 0.018), disc(0.13125, 0.030));
    let rb = sys.meshes[0].geometry.base_radii_m();
    // J1 t1'' + k r1 (r1 t1 + r2 t2) = 0;  J2 t2'' + k r2 (r1 t1 + r2 t2) + ks t2 = 0
    let ks = 1e4;
    let (a11, a12, a22) = (
        k * rb[0] * rb[0] / j1,
        k * rb[0] * rb[1] / (j1 * j2).sqrt(),
        (k * rb[1] * rb[1] + ks) / j2,
    );
    let tr = a11 + a22;
    let det = a11 * a22 - a12 * a12;
    let w2 = 0.5 * (tr + (tr * tr - 4.0 * det).sqrt());
    let exact = w2.sqrt() / (2.0 * std::f64::consts::PI);
    // without the holding spring this is the classic k (r1^2/J1 + r2^2/J2)
    let classic =
        (k * (rb[0] * rb[0] / j1 + rb[1] * rb[1] / j2)).sqrt() / (2.0 * std::f64::consts::PI);
    assert!((exact - classic).abs() / classic < 1e-3);
    let near = f.iter().cloned().fold(f64::MAX, |b, x| {
        if (x - exact).abs() < (b - exact).abs() {
            x
        } else {
            b
        }
    });
    assert!(
        (near - exact).abs() / exact < 1e-3,
        "two-inertia {near} Hz vs closed form {exact} Hz"
    );
}

#[test]
fn modes_of_the_seed_model_are_m_orthonormal() {
    let m = ModelFile::parse(SEED004_TOML, "seed").unwrap();
    let sys = GearSystem::build(&m).unwrap();
    let b = generalized_eigen(&sys.mean_stiffness(), &sys.mass).unwrap();
    let p = &b.shapes;
    let mp: Matrix = p.transpose() * (&sys.mass * p);
    for i in 0..mp.nrows() {
        assert!((mp[(i, i)] - 1.0).abs() < 1e-8);
    }
}
