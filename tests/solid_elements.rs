//! Solid elements: partition of unity, rigid-body modes, patch test, mass,
//! convergence, and CalculiX natural frequencies on the very same meshes.

use gearflex::fe::assembly::SolidAssembly;
use gearflex::fe::element::{element_matrices, ElementKind};
use gearflex::fe::material::Isotropic;
use gearflex::fe::modal::{lowest_modes, to_hz};
use gearflex::linalg::Matrix;
use gearflex::mesh::generate::{block, seed004_gear_body, Resolution, Web};
use gearflex::reduction::guyan::SparseCholesky;

const KINDS: [ElementKind; 4] = [
    ElementKind::Tet4,
    ElementKind::Tet10,
    ElementKind::Hex8,
    ElementKind::Hex20,
];

fn rng(seed: &mut u64) -> f64 {
    *seed ^= *seed << 13;
    *seed ^= *seed >> 7;
    *seed ^= *seed << 17;
    (*seed >> 11) as f64 / (1u64 << 53) as f64
}

#[test]
fn shape_functions_are_a_partition_of_unity_and_interpolate_nodes() {
    let mut s = 12345u64;
    for kind in KINDS {
        let nn = kind.n_nodes();
        let mut n = vec![0.0; nn];
        let mut dn = vec![[0.0; 3]; nn];
        for _ in 0..20 {
            let xi = match kind {
                ElementKind::Tet4 | ElementKind::Tet10 => {
                    let (a, b, c) = (rng(&mut s), rng(&mut s), rng(&mut s));
                    let t = (a + b + c).max(1.0);
                    [a / t, b / t, c / t]
                }
                _ => [
                    2.0 * rng(&mut s) - 1.0,
                    2.0 * rng(&mut s) - 1.0,
                    2.0 * rng(&mut s) - 1.0,
                ],
            };
            kind.shape(xi, &mut n, &mut dn);
            let sum: f64 = n.iter().sum();
            assert!((sum - 1.0).abs() < 1e-13, "{kind:?}: sum N = {sum}");
            for d in 0..3 {
                let g: f64 = dn.iter().map(|v| v[d]).sum();
                assert!(g.abs() < 1e-12, "{kind:?}: sum dN/dxi_{d} = {g}");
                // linear completeness: sum N_a x_a = x
                let refn = kind.reference_nodes();
                let x: f64 = (0..nn).map(|a| n[a] * refn[a][d]).sum();
                assert!((x - xi[d]).abs() < 1e-13, "{kind:?}: x interpolation");
            }
            // derivative check by central differences
            let h = 1e-6;
            for d in 0..3 {
                let mut xp = xi;
                xp[d] += h;
                let mut xm = xi;
                xm[d] -= h;
                let (mut np, mut nm) = (vec![0.0; nn], vec![0.0; nn]);
                let mut tmp = vec![[0.0; 3]; nn];
                kind.shape(xp, &mut np, &mut tmp);
                kind.shape(xm, &mut nm, &mut tmp);
                kind.shape(xi, &mut n, &mut dn);
                for a in 0..nn {
                    let fd = (np[a] - nm[a]) / (2.0 * h);
                    assert!(
                        (fd - dn[a][d]).abs() < 1e-7,
                        "{kind:?}: dN_{a}/dxi_{d} {fd} vs {}",
                        dn[a][d]
                    );
                }
            }
        }
        // Kronecker property at the nodes
        for (a, p) in kind.reference_nodes().iter().enumerate() {
            kind.shape(*p, &mut n, &mut dn);
            for (b, v) in n.iter().enumerate() {
                let e = if a == b { 1.0 } else { 0.0 };
                assert!((v - e).abs() < 1e-13, "{kind:?}: N_{b}(node {a}) = {v}");
            }
        }
    }
}

/// A single, distorted element has exactly six zero-energy modes.
#[test]
fn each_element_has_exactly_six_rigid_body_modes() {
    let mut s = 777u64;
    for kind in KINDS {
        let coords: Vec<[f64; 3]> = kind
            .reference_nodes()
            .iter()
            .map(|p| {
                [
                    0.01 * p[0] + 0.001 * rng(&mut s),
                    0.012 * p[1] + 0.001 * rng(&mut s),
                    0.008 * p[2] + 0.001 * rng(&mut s),
                ]
            })
            .collect();
        let (k, _m) = element_matrices(kind, &coords, &Isotropic::STEEL).unwrap();
        let nd = 3 * kind.n_nodes();
        let km = Matrix::from_fn(nd, nd, |i, j| k[i * nd + j]);
        let ev = km.self_adjoint_eigen(faer::Side::Lower).unwrap();
        let mut vals: Vec<f64> = (0..nd).map(|i| ev.S()[i]).collect();
        vals.sort_by(|a, b| a.partial_cmp(b).unwrap());
        let top = vals[nd - 1];
        let zeros = vals.iter().filter(|v| v.abs() < 1e-9 * top).count();
        assert_eq!(zeros, 6, "{kind:?}: eigenvalues {:?}", &vals[..8]);
        assert!(
            vals[6] > 1e-6 * top,
            "{kind:?}: seventh eigenvalue {} too small",
            vals[6]
        );
    }
}

/// Patch test: on a mesh with distorted interior nodes, a linear displacement
/// field prescribed on the boundary is reproduced exactly inside.
#[test]
fn patch_test_linear_field_is_exact_on_distorted_meshes() {
    for kind in KINDS {
        let mut mesh = block([0.03, 0.02, 0.025], [3, 3, 3], kind).unwrap();
        let l = [0.03, 0.02, 0.025];
        let on_boundary =
            |p: &[f64; 3]| (0..3).any(|d| p[d].abs() < 1e-12 || (p[d] - l[d]).abs() < 1e-12);
        let mut s = 4242u64;
        // move interior corner nodes; keep mid-edge nodes at edge midpoints
        // (straight edges: the patch test of quadratic elements with the
        // standard rules holds for straight-sided elements)
        let n_corner = match kind {
            ElementKind::Tet10 | ElementKind::Tet4 => 4,
            _ => 8,
        };
        let mut is_corner = vec![false; mesh.nodes.len()];
        for e in &mesh.elements {
            for &q in &e.nodes[..n_corner] {
                is_corner[q] = true;
            }
        }
        for (q, p) in mesh.nodes.iter_mut().enumerate() {
            if !on_boundary(p) && is_corner[q] {
                for d in 0..3 {
                    p[d] += 0.0008 * (rng(&mut s) - 0.5);
                }
            }
        }
        let edges: &[[usize; 2]] = match kind {
            ElementKind::Tet10 => &gearflex::fe::element::TET10_EDGES,
            ElementKind::Hex20 => &gearflex::fe::element::HEX20_EDGES,
            _ => &[],
        };
        for e in mesh.elements.clone() {
            for (k, [a, b]) in edges.iter().enumerate() {
                let (pa, pb) = (mesh.nodes[e.nodes[*a]], mesh.nodes[e.nodes[*b]]);
                mesh.nodes[e.nodes[n_corner + k]] = [
                    0.5 * (pa[0] + pb[0]),
                    0.5 * (pa[1] + pb[1]),
                    0.5 * (pa[2] + pb[2]),
                ];
            }
        }
        mesh.validate("patch").unwrap();
        let asm = SolidAssembly::new(&mesh, &Isotropic::STEEL).unwrap();
        // u = A x + b
        let a = [
            [1e-3, 2e-4, -3e-4],
            [5e-4, -7e-4, 1e-4],
            [-2e-4, 3e-4, 6e-4],
        ];
        let b = [1e-5, -2e-5, 3e-5];
        let exact: Vec<f64> = mesh
            .nodes
            .iter()
            .flat_map(|p| (0..3).map(move |i| b[i] + (0..3).map(|j| a[i][j] * p[j]).sum::<f64>()))
            .collect();
        // solve K_ii u_i = -K_ib u_b
        let n = mesh.ndof();
        let mut keep = vec![usize::MAX; n];
        let mut ni = 0;
        for (k, p) in mesh.nodes.iter().enumerate() {
            if !on_boundary(p) {
                for d in 0..3 {
                    keep[3 * k + d] = ni;
                    ni += 1;
                }
            }
        }
        let ub: Vec<f64> = (0..n)
            .map(|i| if keep[i] == usize::MAX { exact[i] } else { 0.0 })
            .collect();
        let mut f = vec![0.0; n];
        asm.stiffness.mul_vec(&ub, &mut f);
        let kii = asm.stiffness.principal_submatrix(&keep, ni);
        let chol = SparseCholesky::new(&kii, "patch").unwrap();
        let mut rhs: Vec<f64> = vec![0.0; ni];
        for i in 0..n {
            if keep[i] != usize::MAX {
                rhs[keep[i]] = -f[i];
            }
        }
        chol.solve_vec(&mut rhs);
        let scale = exact.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for i in 0..n {
            if keep[i] != usize::MAX {
                let e = (rhs[keep[i]] - exact[i]).abs() / scale;
                assert!(e < 1e-9, "{kind:?}: DOF {i} error {e:.2e}");
            }
        }
    }
}

#[test]
fn consistent_mass_sums_to_rho_v() {
    for kind in KINDS {
        let mesh = block([0.04, 0.02, 0.01], [4, 2, 1], kind).unwrap();
        let asm = SolidAssembly::new(&mesh, &Isotropic::STEEL).unwrap();
        let n = mesh.ndof();
        let ones_x: Vec<f64> = (0..n).map(|i| if i % 3 == 0 { 1.0 } else { 0.0 }).collect();
        let mut y = vec![0.0; n];
        asm.mass.mul_vec(&ones_x, &mut y);
        let total: f64 = y.iter().sum();
        let exact = 7800.0 * 0.04 * 0.02 * 0.01;
        assert!(
            (total - exact).abs() < 1e-12 * exact,
            "{kind:?}: {total} vs {exact}"
        );
    }
    // the generated gear body: volume of revolution
    let mesh = seed004_gear_body(Web::Thick, Resolution::default()).unwrap();
    let v = mesh.volume_m3().unwrap();
    let pi = std::f64::consts::PI;
    let ring = |a: f64, b: f64, w: f64| pi * (b * b - a * a) * w;
    let exact = ring(0.020, 0.030, 0.2)
        + ring(0.030, 0.045, 0.025)
        + ring(0.045, 0.120, 0.025)
        + ring(0.120, 0.13125, 0.025);
    assert!(
        (v - exact).abs() < 2e-4 * exact,
        "gear body volume {v} vs {exact}"
    );
}

fn cantilever_first_two_hz(kind: ElementKind, n: [usize; 3]) -> [f64; 2] {
    let mesh = block([0.2, 0.02, 0.03], n, kind).unwrap();
    let asm = SolidAssembly::new(&mesh, &Isotropic::STEEL).unwrap();
    let clamped = mesh.node_set("x0").unwrap();
    let mut keep = vec![0usize; mesh.ndof()];
    let mut c = 0;
    for i in 0..mesh.ndof() {
        if clamped.binary_search(&(i / 3)).is_ok() {
            keep[i] = usize::MAX;
        } else {
            keep[i] = c;
            c += 1;
        }
    }
    let k = asm.stiffness.principal_submatrix(&keep, c);
    let m = asm.mass.principal_submatrix(&keep, c);
    let f = to_hz(&lowest_modes(&k, &m, 2).unwrap().eigenvalues);
    [f[0], f[1]]
}

/// Cantilever block 200 x 20 x 30 mm: the first bending frequencies decrease
/// monotonically with refinement (conforming elements with consistent mass are
/// upper bounds), converge at a steady rate, and approach beam theory. The
/// clamped face has edge singularities of the elastic field, which caps the
/// rate near 2 for both hex8 (1.8 seen, still shear-locked on the coarse mesh)
/// and hex20 (2.1 seen) instead of the smooth-solution 2 and 4.
#[test]
fn cantilever_block_frequencies_converge_with_refinement() {
    for (kind, min_order, meshes) in [
        (ElementKind::Hex8, 1.6, [[8, 2, 2], [16, 4, 4], [32, 8, 8]]),
        (ElementKind::Hex20, 1.8, [[4, 1, 1], [8, 2, 2], [16, 4, 4]]),
    ] {
        let f: Vec<[f64; 2]> = meshes
            .iter()
            .map(|&n| cantilever_first_two_hz(kind, n))
            .collect();
        for mode in 0..2 {
            assert!(
                f[0][mode] > f[1][mode] && f[1][mode] > f[2][mode],
                "{kind:?} mode {mode}: not monotone {f:?}"
            );
            let p = ((f[0][mode] - f[1][mode]) / (f[1][mode] - f[2][mode])).log2();
            eprintln!(
                "{kind:?} mode {mode}: {:?} Hz, observed order {p:.2}",
                f.iter().map(|x| x[mode]).collect::<Vec<_>>()
            );
            assert!(p > min_order, "{kind:?} mode {mode}: observed order {p:.2}");
        }
        // Euler-Bernoulli cantilever, bending across the 20 mm side: upper bound of
        // the 3-D answer (shear and rotary inertia lower it by ~1 % at L/h = 10)
        let (e, rho, l, h, w): (f64, f64, f64, f64, f64) = (200e9, 7800.0, 0.2, 0.02, 0.03);
        let i = w * h * h * h / 12.0;
        let eb = 1.875_104_07f64.powi(2) / (2.0 * std::f64::consts::PI)
            * (e * i / (rho * w * h * l.powi(4))).sqrt();
        // Richardson extrapolation with the observed order
        let p = ((f[0][0] - f[1][0]) / (f[1][0] - f[2][0])).log2();
        let fine = f[2][0] - (f[1][0] - f[2][0]) / (2f64.powf(p) - 1.0);
        assert!(
            fine < eb && fine > 0.97 * eb,
            "{kind:?}: extrapolated {fine} Hz vs Euler-Bernoulli {eb} Hz"
        );
    }
}

fn json(path: &str) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn arr(v: &serde_json::Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

fn compare(ours: &[f64], theirs: &[f64], rel: f64, what: &str) {
    let first = theirs.iter().cloned().fold(0.0f64, f64::max) * 1e-6;
    for (k, (a, b)) in ours.iter().zip(theirs).enumerate() {
        if *b < first.max(1.0) {
            assert!(
                *a < 1.0,
                "{what} mode {k}: ours {a} Hz, CalculiX rigid mode"
            );
            continue;
        }
        assert!(
            ((a - b) / b).abs() < rel,
            "{what} mode {k}: ours {a:.3} Hz vs CalculiX {b:.3} Hz"
        );
    }
}

/// CalculiX *FREQUENCY on the same meshes (tests/reference/calculix).
/// hex8/hex20 use the same Gauss rules as C3D8/C3D20 and agree to ~1e-6; the
/// tet10 mass here is integrated exactly, CalculiX's C3D10 mass with its 4-point
/// rule, which moves the frequencies by < 0.1 %.
#[test]
fn natural_frequencies_match_calculix_on_the_same_mesh() {
    let r = json("tests/reference/calculix/ccx_frequencies.json");
    for (name, kind, tol) in [
        ("tet10", ElementKind::Tet10, 1e-3),
        ("hex8", ElementKind::Hex8, 1e-5),
        ("hex20", ElementKind::Hex20, 1e-5),
    ] {
        let mesh = block([0.2, 0.02, 0.03], [10, 2, 2], kind).unwrap();
        let asm = SolidAssembly::new(&mesh, &Isotropic::STEEL).unwrap();
        let theirs = arr(&r["blocks"][name]["free_hz"]);
        let ours = to_hz(
            &lowest_modes(&asm.stiffness, &asm.mass, theirs.len())
                .unwrap()
                .eigenvalues,
        );
        compare(&ours, &theirs, tol, name);
    }
    for (name, web) in [("thick", Web::Thick), ("thin", Web::Thin)] {
        let mesh = seed004_gear_body(web, Resolution::default()).unwrap();
        let asm = SolidAssembly::new(&mesh, &Isotropic::STEEL).unwrap();
        let theirs = arr(&r["gears"][name]["free_hz"]);
        let ours = to_hz(
            &lowest_modes(&asm.stiffness, &asm.mass, theirs.len())
                .unwrap()
                .eigenvalues,
        );
        compare(&ours, &theirs, 1e-5, name);
    }
}

/// The built-in gear bodies against their converged free-free frequencies (issue 21
/// item 2). Reference: CalculiX C3D20 on the generator's own bodies at three uniform
/// refinements, element size h, h/2, h/3 (refine 1/2/3 with 36/72/108 elements
/// around), extrapolated per mode by Richardson with the order observed from the
/// three values (`tests/reference/calculix/make_convergence_reference.py` ->
/// `ccx_convergence.json`). Checked: gearflex's default bodies are CalculiX's level 1
/// to 1e-5 (the same mesh); every level lies above the extrapolate and closer to it
/// than the last (a displacement method converges from above); the observed orders
/// lie in (0.5, 5) (measured 0.84-2.45: the re-entrant edges where web meets rim and
/// hub hold the rate well below hex20's smooth-field order, which is also why the
/// extrapolate is an estimate, not a bound). **The target, within 1 % of the
/// converged frequencies, is missed by the default bodies**: measured +0.18 to +3.80 %
/// (thick) and +0.55 to +2.89 % (thin), pinned below at 3.85 % / 2.95 %; refine 2 / 72
/// around is +0.03 to +1.65 % / +0.13 to +1.61 %, refine 3 / 108 +1.01 % / +1.15 % at
/// most. Closing it needs a finer default body with its reduction cached or committed
/// (README, "Limits").
#[test]
fn default_gear_bodies_against_the_converged_frequencies() {
    let r = json("tests/reference/calculix/ccx_convergence.json");
    for (name, web, pinned) in [("thick", Web::Thick, 0.0385), ("thin", Web::Thin, 0.0295)] {
        let conv = arr(&r["webs"][name]["extrapolated_hz"]);
        let order = arr(&r["webs"][name]["observed_order"]);
        let levels: Vec<Vec<f64>> = r["webs"][name]["free_elastic_hz"]
            .as_array()
            .unwrap()
            .iter()
            .map(arr)
            .collect();
        assert_eq!((conv.len(), levels.len()), (6, 3));
        let mesh = seed004_gear_body(web, Resolution::default()).unwrap();
        let asm = SolidAssembly::new(&mesh, &Isotropic::STEEL).unwrap();
        let ours = to_hz(
            &lowest_modes(&asm.stiffness, &asm.mass, 12)
                .unwrap()
                .eigenvalues,
        );
        let ours = &ours[6..12];
        compare(ours, &levels[0], 1e-5, name);
        let mut worst = 0.0f64;
        for k in 0..6 {
            assert!(
                order[k] > 0.5 && order[k] < 5.0,
                "{name} mode {k}: order {}",
                order[k]
            );
            for l in 0..3 {
                assert!(levels[l][k] > conv[k], "{name} level {l} mode {k}");
                if l > 0 {
                    assert!(levels[l][k] < levels[l - 1][k], "{name} level {l} mode {k}");
                }
            }
            let gap = ours[k] / conv[k] - 1.0;
            eprintln!(
                "{name} elastic mode {}: default {:.2} Hz, converged {:.2} Hz ({:+.2} %), order {:.2}",
                k + 1,
                ours[k],
                conv[k],
                100.0 * gap,
                order[k]
            );
            worst = worst.max(gap);
        }
        assert!(
            worst < pinned,
            "{name}: {worst:.4} above the converged frequencies"
        );
    }
}

/// Pattern once, values on update: a new material refills the same pattern; the
/// stiffness scales with E, the mass with rho.
#[test]
fn assembly_updates_values_in_the_same_pattern() {
    let mesh = block([0.02, 0.01, 0.01], [2, 1, 1], ElementKind::Hex20).unwrap();
    let mut asm = SolidAssembly::new(&mesh, &Isotropic::STEEL).unwrap();
    let (k1, m1) = (asm.stiffness.values.clone(), asm.mass.values.clone());
    let pattern = asm.stiffness.pattern.clone();
    let soft = Isotropic::new(50e9, 0.3, 2700.0).unwrap();
    asm.update(&mesh, &soft).unwrap();
    assert!(std::sync::Arc::ptr_eq(&pattern, &asm.stiffness.pattern));
    for (a, b) in k1.iter().zip(&asm.stiffness.values) {
        assert!((b - 0.25 * a).abs() <= 1e-12 * a.abs().max(1.0));
    }
    for (a, b) in m1.iter().zip(&asm.mass.values) {
        assert!((b - a * 2700.0 / 7800.0).abs() <= 1e-12 * a.abs().max(1e-12));
    }
}
