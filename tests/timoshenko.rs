//! Timoshenko shaft element against closed-form beam theory and ROSS.
use gearflex::linalg::{generalized_eigen, lu_solve, Matrix};
use gearflex::system::shaft::{Segment, ShaftSpec};
use gearflex::system::structure::Structure;
use gearflex::system::timoshenko::{beam_matrices, CircularSection, Material, ShearModel};
use std::f64::consts::PI;

fn shaft(l: f64, d_o: f64, d_i: f64, n: usize, shear: ShearModel) -> (Structure, Matrix, Matrix) {
    let spec = ShaftSpec {
        name: "s".into(),
        axis_xy_m: [0.0, 0.0],
        z_start_m: 0.0,
        segments: vec![Segment {
            length_m: l,
            section: CircularSection {
                outer_diameter_m: d_o,
                inner_diameter_m: d_i,
            },
            material: Material::STEEL,
        }],
        named_nodes: vec![],
        max_element_length_m: l / n as f64 * (1.0 + 1e-9),
    };
    let d = spec.discretise().unwrap();
    let mut st = Structure::new();
    st.add_shaft(&d, shear);
    let (k, m) = st.assemble();
    (st, k, m)
}

fn sub(a: &Matrix, keep: &[usize]) -> Matrix {
    Matrix::from_fn(keep.len(), keep.len(), |i, j| a[(keep[i], keep[j])])
}

#[test]
fn cantilever_tip_deflection_with_shear() {
    for (l, d) in [(0.72, 0.036), (0.072, 0.036)] {
        // L/D = 20 and 2
        let (st, k, _) = shaft(l, d, 0.0, 4, ShearModel::Timoshenko);
        let n = st.ndof();
        let keep: Vec<usize> = (6..n).collect(); // clamp node 0
        let kk = sub(&k, &keep);
        let p = 1000.0;
        let mut f = vec![0.0; keep.len()];
        f[keep.len() - 6] = p; // ux at tip
        let u = lu_solve(&kk, &f);
        let sec = CircularSection {
            outer_diameter_m: d,
            inner_diameter_m: 0.0,
        };
        let m = Material::STEEL;
        let ei = m.youngs_modulus_pa * sec.second_moment_m4();
        let kga =
            sec.cowper_shear_coefficient(m.poisson_ratio) * m.shear_modulus_pa() * sec.area_m2();
        let exact = p * l.powi(3) / (3.0 * ei) + p * l / kga;
        let got = u[keep.len() - 6];
        assert!(
            (got - exact).abs() / exact < 1e-3,
            "L/D={}: {got:e} vs {exact:e}",
            l / d
        );
        // the same in the y-z plane
        let mut f = vec![0.0; keep.len()];
        f[keep.len() - 5] = p;
        let u = lu_solve(&kk, &f);
        assert!((u[keep.len() - 5] - exact).abs() / exact < 1e-3);
    }
}

/// Exact pinned-pinned Timoshenko frequencies: det [[kGA k^2 - rA w^2, -kGA k], [-kGA k, EI k^2 + kGA - rI w^2]] = 0.
fn timoshenko_pinned(l: f64, sec: &CircularSection, m: &Material, mode: usize) -> f64 {
    let k = mode as f64 * PI / l;
    let (e, g, rho) = (m.youngs_modulus_pa, m.shear_modulus_pa(), m.density_kg_m3);
    let (a, i) = (sec.area_m2(), sec.second_moment_m4());
    let kga = sec.cowper_shear_coefficient(m.poisson_ratio) * g * a;
    // (kGA k^2 - rA x)(EI k^2 + kGA - rI x) - (kGA k)^2 = 0, x = w^2
    let qa = rho * a * rho * i;
    let qb = -(kga * k * k * rho * i + rho * a * (e * i * k * k + kga));
    let qc = kga * k * k * (e * i * k * k + kga) - (kga * k).powi(2);
    let x = (-qb - (qb * qb - 4.0 * qa * qc).sqrt()) / (2.0 * qa);
    x.sqrt() / (2.0 * PI)
}

#[test]
fn pinned_pinned_bending_matches_exact_timoshenko() {
    let (l, d) = (0.18, 0.036); // L/D = 5: shear matters
    let (st, k, m) = shaft(l, d, 0.0, 20, ShearModel::Timoshenko);
    let n = st.ndof();
    let last = n / 6 - 1;
    // pin both ends (ux, uy), axial and torsion fixed at node 0
    let fixed = [0, 1, 2, 5, 6 * last, 6 * last + 1];
    let keep: Vec<usize> = (0..n).filter(|i| !fixed.contains(i)).collect();
    let f = generalized_eigen(&sub(&k, &keep), &sub(&m, &keep))
        .unwrap()
        .frequencies_hz();
    let sec = CircularSection {
        outer_diameter_m: d,
        inner_diameter_m: 0.0,
    };
    // bending modes come in pairs (two planes); axial/torsional modes of a fixed-free bar interleave
    let bend: Vec<f64> = (1..=3)
        .map(|j| timoshenko_pinned(l, &sec, &Material::STEEL, j))
        .collect();
    for (j, fe) in bend.iter().enumerate() {
        let near = f.iter().cloned().fold(f64::MAX, |b, x| {
            if (x - fe).abs() < (b - fe).abs() {
                x
            } else {
                b
            }
        });
        assert!(
            (near - fe).abs() / fe < 5e-3,
            "mode {}: FE {near} vs exact {fe}",
            j + 1
        );
        let count = f
            .iter()
            .filter(|x| ((*x - near) / near).abs() < 1e-9)
            .count();
        assert_eq!(
            count,
            2,
            "bending mode {} should appear once per plane",
            j + 1
        );
    }
    // and shear matters here: Euler-Bernoulli would be well above
    let eb1 = (PI / l).powi(2)
        * (Material::STEEL.youngs_modulus_pa * sec.second_moment_m4() / (7800.0 * sec.area_m2()))
            .sqrt()
        / (2.0 * PI);
    assert!(eb1 > 1.02 * bend[0], "test case should be shear-sensitive");
}

#[test]
fn hollow_shaft_pinned_pinned() {
    let (l, d_o, d_i) = (0.2, 0.06, 0.04);
    let (st, k, m) = shaft(l, d_o, d_i, 20, ShearModel::Timoshenko);
    let n = st.ndof();
    let last = n / 6 - 1;
    let fixed = [0, 1, 2, 5, 6 * last, 6 * last + 1];
    let keep: Vec<usize> = (0..n).filter(|i| !fixed.contains(i)).collect();
    let f = generalized_eigen(&sub(&k, &keep), &sub(&m, &keep))
        .unwrap()
        .frequencies_hz();
    let sec = CircularSection {
        outer_diameter_m: d_o,
        inner_diameter_m: d_i,
    };
    let fe = timoshenko_pinned(l, &sec, &Material::STEEL, 1);
    assert!((f[0] - fe).abs() / fe < 5e-3, "{} vs {fe}", f[0]);
}

#[test]
fn free_free_torsion_axial_and_six_rigid_modes() {
    let l = 0.2;
    let (_, k, m) = shaft(l, 0.036, 0.0, 20, ShearModel::Timoshenko);
    let f = generalized_eigen(&k, &m).unwrap().frequencies_hz();
    let zero = f.iter().filter(|&&x| x < 1.0).count();
    assert_eq!(
        zero,
        6,
        "a free shaft has exactly six rigid-body modes: {:?}",
        &f[..8]
    );
    assert!(f[6] > 1000.0);
    let mat = Material::STEEL;
    let ft = |j: f64| j / (2.0 * l) * (mat.shear_modulus_pa() / mat.density_kg_m3).sqrt();
    let fa = |j: f64| j / (2.0 * l) * (mat.youngs_modulus_pa / mat.density_kg_m3).sqrt();
    for exact in [ft(1.0), ft(2.0), fa(1.0)] {
        let near = f.iter().cloned().fold(f64::MAX, |b, x| {
            if (x - exact).abs() < (b - exact).abs() {
                x
            } else {
                b
            }
        });
        assert!((near - exact).abs() / exact < 5e-3, "{near} vs {exact}");
    }
}

#[test]
fn shear_off_equals_euler_bernoulli() {
    // element stiffness with shear off = classical Euler-Bernoulli matrix
    let l = 0.05;
    let sec = CircularSection {
        outer_diameter_m: 0.03,
        inner_diameter_m: 0.0,
    };
    let em = beam_matrices(l, &sec, &Material::STEEL, ShearModel::EulerBernoulli);
    let ei = Material::STEEL.youngs_modulus_pa * sec.second_moment_m4();
    let kk = em.stiffness;
    let tol = 1e-9 * ei / l.powi(3);
    assert!((kk[0][0] - 12.0 * ei / l.powi(3)).abs() < tol);
    assert!((kk[0][4] - 6.0 * ei / l.powi(2)).abs() < tol);
    assert!((kk[4][4] - 4.0 * ei / l).abs() < tol);
    assert!((kk[4][10] - 2.0 * ei / l).abs() < tol);
    assert!((kk[1][3] + 6.0 * ei / l.powi(2)).abs() < tol);
    // free-free slender shaft: Euler-Bernoulli roots beta L = 4.7300407, 7.8532046
    let (lf, d) = (3.6, 0.036); // L/D = 100: rotary inertia negligible
    let (_, k, m) = shaft(lf, d, 0.0, 40, ShearModel::EulerBernoulli);
    let f = generalized_eigen(&k, &m).unwrap().frequencies_hz();
    let sec = CircularSection {
        outer_diameter_m: d,
        inner_diameter_m: 0.0,
    };
    let c = (Material::STEEL.youngs_modulus_pa * sec.second_moment_m4() / (7800.0 * sec.area_m2()))
        .sqrt();
    for bl in [4.730_040_745, 7.853_204_624] {
        let exact: f64 = (bl / lf).powi(2) * c / (2.0 * PI);
        let near = f.iter().cloned().fold(f64::MAX, |b, x| {
            if (x - exact).abs() < (b - exact).abs() {
                x
            } else {
                b
            }
        });
        assert!((near - exact).abs() / exact < 2e-3, "{near} vs {exact}");
    }
}

#[test]
fn matches_ross_for_the_seed004_pinion_shaft() {
    let text = include_str!("reference/ross_pinion_shaft.json");
    let v: serde_json::Value = serde_json::from_str(text).unwrap();
    let ross: Vec<f64> = v["frequencies_hz"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .filter(|&x| x > 100.0)
        .collect();
    let (_, k, m) = shaft(0.2, 0.036, 0.0, 20, ShearModel::Timoshenko);
    let f = generalized_eigen(&k, &m).unwrap().frequencies_hz();
    // compare the ROSS elastic modes below 30 kHz with the nearest of ours
    let mut checked = 0;
    for r in ross.iter().filter(|&&x| x < 30_000.0) {
        let near =
            f.iter().cloned().fold(
                f64::MAX,
                |b, x| if (x - r).abs() < (b - r).abs() { x } else { b },
            );
        assert!(
            (near - r).abs() / r < 2e-3,
            "ROSS {r} Hz vs gearflex {near} Hz"
        );
        checked += 1;
    }
    assert!(checked >= 8, "too few ROSS modes compared: {checked}");
}
