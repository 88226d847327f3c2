//! Guyan and Craig-Bampton reductions, RBE2/RBE3 couplings, export/import.

use faer::linalg::solvers::Solve;
use gearflex::fe::assembly::SolidAssembly;
use gearflex::fe::material::Isotropic;
use gearflex::fe::modal::{lowest_modes, rigidly_constrained, to_hz};
use gearflex::linalg::{generalized_eigen, Matrix};
use gearflex::mesh::generate::{block, seed004_gear_body, Resolution, Web};
use gearflex::mesh::Mesh;
use gearflex::reduction::coupling::{rbe3_weights, CouplingKind, Master};
use gearflex::reduction::export::{parse_dmig, read_reduced, to_dmig, write_reduced};
use gearflex::reduction::guyan::SparseCholesky;
use gearflex::reduction::{craig_bampton, guyan};
use std::sync::OnceLock;

fn thin() -> &'static (Mesh, SolidAssembly) {
    static T: OnceLock<(Mesh, SolidAssembly)> = OnceLock::new();
    T.get_or_init(|| {
        let m = seed004_gear_body(Web::Thin, Resolution::default()).unwrap();
        let a = SolidAssembly::new(&m, &Isotropic::STEEL).unwrap();
        (m, a)
    })
}

fn masters(mesh: &Mesh, o2: CouplingKind, o2_set: &str) -> Vec<Master> {
    vec![
        Master::on_set(mesh, "B2_1", "seat_1", CouplingKind::Rbe2).unwrap(),
        Master::on_set(mesh, "B2_2", "seat_2", CouplingKind::Rbe2).unwrap(),
        Master::on_set(mesh, "O2", o2_set, o2).unwrap(),
    ]
}

/// Drop the first `k` rows/columns (a clamped master) and invert.
fn flexibility_without_first(k: &Matrix, drop: usize) -> Matrix {
    let n = k.nrows() - drop;
    let sub = Matrix::from_fn(n, n, |i, j| k[(i + drop, j + drop)]);
    sub.partial_piv_lu().solve(Matrix::identity(n, n))
}

fn rel_err(a: &Matrix, b: &Matrix) -> f64 {
    // entry-wise error scaled by sqrt(|b_ii b_jj|)
    let mut worst = 0.0f64;
    for i in 0..a.nrows() {
        for j in 0..a.ncols() {
            let s = (b[(i, i)].abs() * b[(j, j)].abs()).sqrt();
            worst = worst.max((a[(i, j)] - b[(i, j)]).abs() / s);
        }
    }
    worst
}

/// Full-model compliance at RBE2 masters: the sparse constrained model
/// (slaves tied rigidly, B2_1 clamped), unit loads at the other masters' DOFs.
fn full_compliance_rbe2(mesh: &Mesh, asm: &SolidAssembly, ms: &[Master]) -> Matrix {
    let mut free = vec![[true; 6]; ms.len()];
    free[0] = [false; 6];
    let (k, _m) = rigidly_constrained(asm, mesh, ms, &free).unwrap();
    let n = k.n();
    let r = 6 * (ms.len() - 1);
    let chol = SparseCholesky::new(&k, "full").unwrap();
    let mut b = Matrix::zeros(n, r);
    for c in 0..r {
        b[(n - r + c, c)] = 1.0;
    }
    chol.solve(&mut b);
    Matrix::from_fn(r, r, |i, j| b[(n - r + i, j)])
}

#[test]
fn guyan_reproduces_the_full_static_compliance_at_the_masters() {
    let (mesh, asm) = thin();
    // all-RBE2
    let ms = masters(mesh, CouplingKind::Rbe2, "base_circle");
    let red = guyan(asm, mesh, &ms).unwrap();
    let f_red = flexibility_without_first(&red.stiffness, 6);
    let f_full = full_compliance_rbe2(mesh, asm, &ms);
    let e = rel_err(&f_red, &f_full);
    assert!(e < 1e-8, "RBE2 Guyan vs full compliance: {e:.2e}");

    // RBE3 at O2: full model loaded by the distributed forces C^T F, O2 motion C u
    let ms3 = masters(mesh, CouplingKind::Rbe3, "base_circle");
    let red3 = guyan(asm, mesh, &ms3).unwrap();
    let f_red3 = flexibility_without_first(&red3.stiffness, 6);
    let (k, _) = rigidly_constrained(asm, mesh, &ms3[..2], &[[false; 6], [true; 6]]).unwrap();
    let n = k.n();
    let chol = SparseCholesky::new(&k, "full").unwrap();
    // map of mesh DOF -> constrained DOF (untied nodes keep their order)
    let col = gearflex::fe::modal::constrained_mesh_columns(mesh, &ms3[..2]);
    let w = rbe3_weights(mesh, &ms3[2]).unwrap();
    let o2_nodes = &ms3[2].nodes;
    assert!(o2_nodes.iter().all(|&q| col[3 * q] != usize::MAX));
    let mut b = Matrix::zeros(n, 12);
    for j in 0..6 {
        b[(n - 6 + j, j)] = 1.0; // unit load at B2_2
        for (s, &q) in o2_nodes.iter().enumerate() {
            for d in 0..3 {
                b[(col[3 * q + d], 6 + j)] = w[(j, 3 * s + d)]; // C^T e_j
            }
        }
    }
    chol.solve(&mut b);
    let mut f_full3 = Matrix::zeros(12, 12);
    for j in 0..12 {
        for i in 0..6 {
            f_full3[(i, j)] = b[(n - 6 + i, j)];
            let mut u = 0.0;
            for (s, &q) in o2_nodes.iter().enumerate() {
                for d in 0..3 {
                    u += w[(i, 3 * s + d)] * b[(col[3 * q + d], j)];
                }
            }
            f_full3[(6 + i, j)] = u;
        }
    }
    let e3 = rel_err(&f_red3, &f_full3);
    assert!(e3 < 1e-8, "RBE3 Guyan vs full compliance: {e3:.2e}");
}

/// CalculiX static flexibilities at *RIGID BODY reference nodes (same mesh):
/// their inverse is the RBE2 Guyan stiffness.
#[test]
fn guyan_stiffness_matches_inverse_calculix_flexibility() {
    let r: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string("tests/reference/calculix/ccx_guyan_flexibility.json").unwrap(),
    )
    .unwrap();
    for (name, web) in [("thick", Web::Thick), ("thin", Web::Thin)] {
        let mesh = seed004_gear_body(web, Resolution::default()).unwrap();
        let asm = SolidAssembly::new(&mesh, &Isotropic::STEEL).unwrap();
        let ms = masters(&mesh, CouplingKind::Rbe2, "base_circle");
        let red = guyan(&asm, &mesh, &ms).unwrap();
        let flex = &r["flexibility"][name];
        // flexibility[j][i] = displacement i under load j
        let f_ccx = Matrix::from_fn(12, 12, |i, j| flex[j][i].as_f64().unwrap());
        let f_ours = flexibility_without_first(&red.stiffness, 6);
        // ccx prints 7 significant digits
        let e = rel_err(&f_ours, &f_ccx);
        assert!(
            e < 2e-5,
            "{name}: flexibility differs from CalculiX by {e:.2e}"
        );
        let k_ccx = f_ccx.partial_piv_lu().solve(Matrix::identity(12, 12));
        let k_ours = Matrix::from_fn(12, 12, |i, j| red.stiffness[(i + 6, j + 6)]);
        let ek = rel_err(&k_ours, &k_ccx);
        assert!(
            ek < 1e-3,
            "{name}: stiffness differs from inverse CalculiX flexibility by {ek:.2e}"
        );
    }
}

#[test]
fn free_reduced_body_has_exactly_six_zero_modes() {
    let (mesh, asm) = thin();
    for red in [
        guyan(asm, mesh, &masters(mesh, CouplingKind::Rbe3, "base_circle")).unwrap(),
        craig_bampton(
            asm,
            mesh,
            &masters(mesh, CouplingKind::Rbe3, "base_circle"),
            8,
        )
        .unwrap(),
        guyan(asm, mesh, &masters(mesh, CouplingKind::Rbe2, "rim_outer")).unwrap(),
    ] {
        let f = red.frequencies_hz().unwrap();
        let zeros = f.iter().filter(|&&x| x < 1e-3 * f[6]).count();
        assert_eq!(zeros, 6, "frequencies {:?}", &f[..8]);
        assert!(f[6] > 100.0);
    }
}

/// The rim coupled rigidly (RBE2) is stiffer than the load-distributing RBE3;
/// the torsional stiffness of the gear node against the clamped bearings shows it.
#[test]
fn rbe2_rim_is_stiffer_than_rbe3() {
    let (mesh, asm) = thin();
    let k_of = |kind| {
        let red = guyan(asm, mesh, &masters(mesh, kind, "rim_outer")).unwrap();
        // O2 block with both bearings clamped
        Matrix::from_fn(6, 6, |i, j| red.stiffness[(12 + i, 12 + j)])
    };
    let (k2, k3) = (k_of(CouplingKind::Rbe2), k_of(CouplingKind::Rbe3));
    for d in 0..6 {
        assert!(
            k2[(d, d)] > k3[(d, d)],
            "dof {d}: RBE2 {} <= RBE3 {}",
            k2[(d, d)],
            k3[(d, d)]
        );
    }
    eprintln!(
        "O2 diagonal stiffness, rim RBE2: {:?}",
        (0..6).map(|d| k2[(d, d)]).collect::<Vec<_>>()
    );
    eprintln!(
        "O2 diagonal stiffness, rim RBE3: {:?}",
        (0..6).map(|d| k3[(d, d)]).collect::<Vec<_>>()
    );
    // RBE3 vs RBE2 difference must come from the ring, so K_RBE2 - K_RBE3 is
    // positive semi-definite
    let d = &k2 - &k3;
    let ev = d.self_adjoint_eigen(faer::Side::Lower).unwrap();
    let smin = (0..6).map(|i| ev.S()[i]).fold(f64::INFINITY, f64::min);
    assert!(
        smin > -1e-9 * k2[(2, 2)],
        "K_RBE2 - K_RBE3 has eigenvalue {smin}"
    );
}

#[test]
fn rbe3_recovers_a_rigid_motion_of_its_slaves() {
    let (mesh, _) = thin();
    let mut m = Master::on_set(mesh, "O2", "base_circle", CouplingKind::Rbe3).unwrap();
    m.position_m = [0.01, -0.02, 0.005]; // off the centroid on purpose
    let w = rbe3_weights(mesh, &m).unwrap();
    let a = [1e-4, -2e-4, 3e-4];
    let th = [2e-3, -1e-3, 5e-4];
    // u_i = a + th x (x_i - x_m): master motion must be (a, th)
    let mut q = [0.0; 6];
    for (s, &n) in m.nodes.iter().enumerate() {
        let r = [
            mesh.nodes[n][0] - m.position_m[0],
            mesh.nodes[n][1] - m.position_m[1],
            mesh.nodes[n][2] - m.position_m[2],
        ];
        let u = [
            a[0] + th[1] * r[2] - th[2] * r[1],
            a[1] + th[2] * r[0] - th[0] * r[2],
            a[2] + th[0] * r[1] - th[1] * r[0],
        ];
        for (i, qi) in q.iter_mut().enumerate() {
            for d in 0..3 {
                *qi += w[(i, 3 * s + d)] * u[d];
            }
        }
    }
    let exact = [a[0], a[1], a[2], th[0], th[1], th[2]];
    for i in 0..6 {
        assert!(
            (q[i] - exact[i]).abs() < 1e-12,
            "component {i}: {} vs {}",
            q[i],
            exact[i]
        );
    }
    // a ring of collinear nodes is refused
    let mut bad = m.clone();
    bad.nodes.truncate(2);
    assert!(rbe3_weights(mesh, &bad).is_err());
}

/// Guyan loses the thin web's ring/umbrella modes near 843 Hz; Craig-Bampton with
/// fixed-interface modes recovers the full model's free frequencies (upper bounds).
#[test]
fn craig_bampton_recovers_the_modes_guyan_loses() {
    let (mesh, asm) = thin();
    let ms = masters(mesh, CouplingKind::Rbe3, "base_circle");
    let full = to_hz(
        &lowest_modes(&asm.stiffness, &asm.mass, 16)
            .unwrap()
            .eigenvalues,
    );
    let g = guyan(asm, mesh, &ms).unwrap().frequencies_hz().unwrap();
    let cb = craig_bampton(asm, mesh, &ms, 20)
        .unwrap()
        .frequencies_hz()
        .unwrap();
    // first elastic full-model mode (the 843 Hz web pair) is missing in Guyan
    let f7 = full[6];
    let nearest_g = g[6..]
        .iter()
        .map(|x| ((x - f7) / f7).abs())
        .fold(f64::INFINITY, f64::min);
    assert!(
        nearest_g > 0.01,
        "Guyan should miss {f7} Hz (nearest {nearest_g})"
    );
    for k in 6..16 {
        assert!(
            cb[k] >= full[k] * (1.0 - 1e-9),
            "mode {k}: CB {} below full {} (not an upper bound)",
            cb[k],
            full[k]
        );
        // modes that move the RBE3 master need the static interface shapes only
        // approximately; up to 2.3 kHz < 0.5 %, the 4.2 kHz group < 1 %
        let tol = if full[k] < 3000.0 { 5e-3 } else { 1e-2 };
        assert!(
            (cb[k] - full[k]) / full[k] < tol,
            "mode {k}: CB {} vs full {}",
            cb[k],
            full[k]
        );
    }
}

#[test]
fn lanczos_matches_dense_eigen_on_a_small_body() {
    let mesh = block(
        [0.05, 0.02, 0.01],
        [3, 2, 1],
        gearflex::fe::element::ElementKind::Hex20,
    )
    .unwrap();
    let asm = SolidAssembly::new(&mesh, &Isotropic::STEEL).unwrap();
    let n = mesh.ndof();
    let dense = |a: &gearflex::fe::assembly::SparseSym| Matrix::from_fn(n, n, |i, j| a.get(i, j));
    let ev = generalized_eigen(&dense(&asm.stiffness), &dense(&asm.mass))
        .unwrap()
        .frequencies_hz();
    let lz = to_hz(
        &lowest_modes(&asm.stiffness, &asm.mass, 15)
            .unwrap()
            .eigenvalues,
    );
    for k in 6..15 {
        assert!(
            ((lz[k] - ev[k]) / ev[k]).abs() < 1e-9,
            "mode {k}: {} vs {}",
            lz[k],
            ev[k]
        );
    }
}

#[test]
fn reduced_matrices_round_trip_through_matrix_market_and_dmig() {
    let (mesh, asm) = thin();
    let red = craig_bampton(
        asm,
        mesh,
        &masters(mesh, CouplingKind::Rbe3, "base_circle"),
        4,
    )
    .unwrap();
    let dir = std::env::temp_dir().join(format!("gearflex_rt_{}", std::process::id()));
    write_reduced(&red, &dir).unwrap();
    let back = read_reduced(&dir).unwrap();
    assert_eq!(back.dof_labels(), red.dof_labels());
    let n = red.ndof();
    for i in 0..n {
        for j in 0..n {
            assert_eq!(back.stiffness[(i, j)], red.stiffness[(i, j)]);
            assert_eq!(back.mass[(i, j)], red.mass[(i, j)]);
        }
    }
    let mats = parse_dmig(
        &std::fs::read_to_string(dir.join("body.dmig")).unwrap(),
        "body.dmig",
    )
    .unwrap();
    assert_eq!(mats.len(), 2);
    for (name, dofs, m) in mats {
        let src = if name == "KAAX" {
            &red.stiffness
        } else {
            &red.mass
        };
        assert_eq!(dofs.len(), n);
        // GRID 1..3 components 1..6, then SPOINTs 1001.. component 0
        assert_eq!(dofs[0], (1, 1));
        assert_eq!(dofs[n - 1], (1004, 0));
        let scale = (0..n).map(|i| src[(i, i)].abs()).fold(0.0, f64::max);
        for i in 0..n {
            for j in 0..n {
                let e = (m[(i, j)] - src[(i, j)]).abs();
                assert!(
                    e <= 1e-8 * (src[(i, i)].abs() * src[(j, j)].abs()).sqrt() + 1e-15 * scale,
                    "{name}[{i},{j}]: {} vs {}",
                    m[(i, j)],
                    src[(i, j)]
                );
            }
        }
    }
    let _ = to_dmig(&red);
    std::fs::remove_dir_all(&dir).ok();
}

/// Effective-interface-mass selection, on the gear clamped at both seats (a
/// gear on a rigid shaft): the modes of the full clamped body that move the O2
/// RBE3 master (the mesh-load point) are the ones a reduced body must carry into
/// a system. `cb-eim:10` reproduces each of them below 9 kHz to 3 %, and the
/// strongly coupled ones to 1.5 %; the ten lowest fixed-interface modes (`cb:10`)
/// miss them by more, because most of those are nodal-diameter >= 2 shapes the
/// master cannot excite.
#[test]
fn eim_selection_keeps_the_modes_the_interface_moves() {
    let (mesh, asm) = thin();
    let ms = masters(mesh, CouplingKind::Rbe3, "base_circle");
    // full model: seats rigid and fixed, every mesh DOF kept (same DOF order)
    let (kc, mc) = rigidly_constrained(asm, mesh, &ms[..2], &[[false; 6]; 2]).unwrap();
    let full = lowest_modes(&kc, &mc, 30).unwrap();
    let hz = to_hz(&full.eigenvalues);
    // the remaining DOFs are the mesh DOFs not on a seat, in node order
    let pos = gearflex::fe::modal::constrained_mesh_columns(mesh, &ms[..2]);
    assert_eq!(
        pos.iter().filter(|&&c| c != usize::MAX).count(),
        kc.pattern.nrows()
    );
    // O2 motion of each mass-normalised mode: translations [m], rotations [rad] x r_b
    let w = rbe3_weights(mesh, &ms[2]).unwrap();
    let motion: Vec<f64> = (0..hz.len())
        .map(|k| {
            (0..6)
                .map(|r| {
                    let mut u = 0.0;
                    for (p, &node) in ms[2].nodes.iter().enumerate() {
                        for a in 0..3 {
                            u += w[(r, 3 * p + a)] * full.vectors[(pos[3 * node + a], k)];
                        }
                    }
                    (if r < 3 { u } else { 0.28 * u }).powi(2)
                })
                .sum::<f64>()
                .sqrt()
        })
        .collect();
    let max_motion = motion.iter().cloned().fold(0.0, f64::max);
    // reduced: drop the 12 seat DOFs (masters come first, six each)
    let clamped_hz = |red: &gearflex::reduction::ReducedBody| {
        let n = red.ndof() - 12;
        let k = Matrix::from_fn(n, n, |i, j| red.stiffness[(i + 12, j + 12)]);
        let m = Matrix::from_fn(n, n, |i, j| red.mass[(i + 12, j + 12)]);
        generalized_eigen(&k, &m).unwrap().frequencies_hz()
    };
    let eim = clamped_hz(
        &gearflex::reduction::craig_bampton::craig_bampton_eim(asm, mesh, &ms, 10).unwrap(),
    );
    let low = clamped_hz(&craig_bampton(asm, mesh, &ms, 10).unwrap());
    let nearest = |f: &[f64], target: f64| {
        f.iter()
            .map(|x| ((x - target) / target).abs())
            .fold(f64::INFINITY, f64::min)
    };
    let mut checked = 0;
    let (mut sum_eim, mut sum_low) = (0.0, 0.0);
    for k in 0..hz.len() {
        if hz[k] > 9000.0 || motion[k] < 0.05 * max_motion {
            continue;
        }
        checked += 1;
        let (e, l) = (nearest(&eim, hz[k]), nearest(&low, hz[k]));
        sum_eim += e;
        sum_low += l;
        let tol = if motion[k] > 0.3 * max_motion {
            0.015
        } else {
            0.03
        };
        assert!(
            e < tol,
            "mode {k} ({:.1} Hz) moves O2; cb-eim:10 nearest is off by {e:.4}",
            hz[k]
        );
    }
    assert!(checked >= 4, "too few modes move O2 ({checked})");
    assert!(
        sum_eim < 0.5 * sum_low,
        "EIM selection should halve the summed error (eim {sum_eim:.4}, lowest {sum_low:.4})"
    );
}

#[test]
fn reduction_method_names_parse_and_bad_ones_are_refused() {
    use gearflex::reduction::Method;
    assert_eq!(Method::from_name("guyan").unwrap(), Method::Guyan);
    assert_eq!(
        Method::from_name("cb:12").unwrap(),
        Method::CraigBampton(12)
    );
    assert_eq!(
        Method::from_name("cb-eim:7").unwrap(),
        Method::CraigBamptonEim(7)
    );
    for bad in ["cb:0", "cb-eim:0", "cb-eim:", "cb-eim:x", "eim:5", "Guyan"] {
        let e = Method::from_name(bad).unwrap_err().to_string();
        assert!(e.contains(bad) && e.contains("cb-eim:N"), "{bad}: {e}");
    }
}

// ---- fill-reducing ordering of the FE Cholesky (linalg::ordering) ----
use gearflex::linalg::ordering::{nested_dissection, Ordering};

/// The stiffness of a hex8 block clamped at x = 0 (its first node layer dropped).
fn clamped_block(n: [usize; 3]) -> gearflex::linalg::sparse::SparseSym {
    let mesh = gearflex::mesh::generate::block(
        [0.1, 0.1, 0.1],
        n,
        gearflex::fe::element::ElementKind::Hex8,
    )
    .unwrap();
    let mat = gearflex::fe::material::Isotropic::new(200e9, 0.3, 7800.0).unwrap();
    let asm = gearflex::fe::assembly::SolidAssembly::new(&mesh, &mat).unwrap();
    let mut keep = vec![usize::MAX; mesh.ndof()];
    let mut k = 0;
    for (i, p) in mesh.nodes.iter().enumerate() {
        if p[0] > 1e-12 {
            for d in 0..3 {
                keep[3 * i + d] = k;
                k += 1;
            }
        }
    }
    asm.stiffness.principal_submatrix(&keep, k)
}

#[test]
fn nested_dissection_solves_as_amd_and_fills_less_on_a_3d_block() {
    let k = clamped_block([14, 14, 14]);
    let n = k.n();
    let (fwd, inv) = nested_dissection((*k.pattern).as_ref()).unwrap();
    // a permutation, and the three DOFs of a node stay together (supervariables)
    let mut seen = vec![false; n];
    for (i, &o) in fwd.iter().enumerate() {
        assert!(!seen[o] && inv[o] == i);
        seen[o] = true;
    }
    assert!(fwd.chunks(3).all(|c| c[1] == c[0] + 1 && c[2] == c[0] + 2));
    let amd = SparseCholesky::ordered(&k, "block", Ordering::Amd).unwrap();
    let nd = SparseCholesky::ordered(&k, "block", Ordering::NestedDissection).unwrap();
    // the same solution: K x = b with b = K 1 gives x = 1 either way
    let ones = vec![1.0; n];
    let mut b = vec![0.0; n];
    k.mul_vec(&ones, &mut b);
    for ch in [&amd, &nd] {
        let mut x = b.clone();
        ch.solve_vec(&mut x);
        let err = x.iter().map(|v| (v - 1.0).abs()).fold(0.0f64, f64::max);
        assert!(err < 1e-8, "{err}");
    }
    // on a 3D mesh nested dissection fills less than minimum degree (George's
    // O(n^4/3) bound): measured 3.71 M against 5.62 M values (0.661) at 14^3 cells,
    // pinned there (linalg::ordering fixes METIS's seed, so it is repeatable)
    let ratio = nd.factor_len() as f64 / amd.factor_len() as f64;
    assert!(ratio < 0.67, "nnz(L) ND / AMD = {ratio:.3}");
}

/// body.dmig carries the GRID* cards of the masters (positions [m]) and the SPOINTs of
/// the modal coordinates, and still reads back as the matrices it holds.
#[test]
fn dmig_defines_its_grids_and_spoints() {
    let dir = std::env::temp_dir().join(format!("gearflex_dmig_grids_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mesh = gearflex::mesh::generate::block(
        [0.2, 0.02, 0.03],
        [6, 2, 2],
        gearflex::fe::element::ElementKind::Hex20,
    )
    .unwrap();
    let path = dir.join("b.msh");
    std::fs::write(&path, gearflex::mesh::gmsh::write(&mesh)).unwrap();
    let mat = gearflex::fe::material::Isotropic::new(200e9, 0.3, 7800.0).unwrap();
    let r = gearflex::api::reduce_mesh(
        &path,
        "m",
        &mat,
        "A:rbe2:x0,B:rbe2:x1",
        "cb:3",
        &gearflex::io::Reporter::silent(),
    )
    .unwrap();
    let text = to_dmig(&r.body);
    let lines: Vec<&str> = text.lines().collect();
    let grids: Vec<usize> = (0..lines.len())
        .filter(|&i| lines[i].starts_with("GRID*"))
        .collect();
    assert_eq!(grids.len(), 2);
    for (k, &i) in grids.iter().enumerate() {
        let f = |l: &str, a: usize| l[a..a + 16].trim().parse::<f64>().unwrap();
        assert_eq!(lines[i][8..24].trim(), (k + 1).to_string());
        let p = [f(lines[i], 40), f(lines[i], 56), f(lines[i + 1], 8)];
        for d in 0..3 {
            assert!(
                (p[d] - r.body.masters[k].position_m[d]).abs() < 1e-12,
                "{p:?}"
            );
        }
    }
    // master A at x = 0 and B at x = 0.2 m, both at the centroid of their end face
    assert!((lines[grids[1]][40..56].trim().parse::<f64>().unwrap() - 0.2).abs() < 1e-12);
    assert!(lines
        .iter()
        .any(|l| l.split_whitespace().collect::<Vec<_>>() == ["SPOINT", "1001", "THRU", "1003"]));
    let mats = parse_dmig(&text, "b.dmig").unwrap();
    assert_eq!(mats[0].0, "KAAX");
    assert_eq!(mats[0].2.nrows(), r.body.ndof());
    let _ = std::fs::remove_dir_all(&dir);
}

/// Structure once, values many: a factorisation of a pattern already analysed (here
/// the same block with twice the modulus, in a matrix of its own) takes the kept
/// symbolic analysis and solves its own system.
#[test]
fn a_second_factorisation_of_the_same_pattern_reuses_the_symbolic_analysis() {
    let k = clamped_block([20, 20, 20]);
    assert!(k.n() >= gearflex::linalg::ordering::ND_MIN_DOFS);
    let first = SparseCholesky::ordered(&k, "block", Ordering::NestedDissection).unwrap();
    let mut k2 = k.clone();
    k2.pattern = std::sync::Arc::new((*k.pattern).clone());
    for v in k2.values.iter_mut() {
        *v *= 2.0;
    }
    let second = SparseCholesky::ordered(&k2, "block x2", Ordering::NestedDissection).unwrap();
    assert!(second.reused_symbolic());
    assert_eq!(first.factor_len(), second.factor_len());
    // K2 x = K 1 gives x = 1/2 everywhere
    let n = k.n();
    let mut b = vec![0.0; n];
    k.mul_vec(&vec![1.0; n], &mut b);
    second.solve_vec(&mut b);
    let err = b.iter().map(|v| (v - 0.5).abs()).fold(0.0f64, f64::max);
    assert!(err < 1e-8, "{err}");
    // another ordering of the same pattern is analysed afresh
    let amd = SparseCholesky::ordered(&k2, "block AMD", Ordering::Amd).unwrap();
    assert!(!amd.reused_symbolic());
}

#[test]
fn the_factor_flops_are_the_sum_of_squared_column_counts() {
    use gearflex::linalg::sparse::SparseCholesky;
    use gearflex::system::sparse::sparse_from_dense;
    // dense SPD: every column of L is full whatever the ordering, so the count is
    // sum_{j=1..n} j^2 = n (n + 1) (2n + 1) / 6
    let n = 60;
    let a = gearflex::linalg::Matrix::from_fn(n, n, |i, j| {
        if i == j {
            2.0 * n as f64
        } else {
            1.0 / (1.0 + (i as f64 - j as f64).abs())
        }
    });
    let c = SparseCholesky::new(&sparse_from_dense(&a), "dense").unwrap();
    assert_eq!(c.factor_len(), n * (n + 1) / 2);
    assert_eq!(c.flops(), (n * (n + 1) * (2 * n + 1) / 6) as f64);
    // tridiagonal: no fill with a fill-reducing order; n - 1 columns of two entries
    // and one of one, 4 (n - 1) + 1
    let t = gearflex::linalg::Matrix::from_fn(n, n, |i, j| match i.abs_diff(j) {
        0 => 2.0,
        1 => -1.0,
        _ => 0.0,
    });
    let c = SparseCholesky::new(&sparse_from_dense(&t), "tridiagonal").unwrap();
    assert_eq!(c.factor_len(), 2 * n - 1);
    assert_eq!(c.flops(), (4 * (n - 1) + 1) as f64);
}

#[test]
fn a_single_precision_factor_solves_to_double_precision() {
    // the clamped steel block (hex8, cond(K) ~ 1e4-1e5 here): K x = b with b = K x*
    // for a known x*, by a single-precision factor whose solves are refined with
    // double-precision residuals, against the same by a double-precision factor
    use gearflex::linalg::sparse::{Precision, REFINED_RESIDUAL};
    let k = clamped_block([12, 12, 12]);
    let n = k.n();
    let exact: Vec<f64> = (0..n).map(|i| ((i % 7) as f64 - 3.0) * 1e-6).collect();
    let mut b = vec![0.0; n];
    k.mul_vec(&exact, &mut b);
    let f64_ch =
        SparseCholesky::with_precision(&k, "block", Ordering::Auto, Some(Precision::F64)).unwrap();
    let f32_ch =
        SparseCholesky::with_precision(&k, "block", Ordering::Auto, Some(Precision::F32)).unwrap();
    assert_eq!(f32_ch.precision(), Precision::F32);
    assert_eq!(f32_ch.factor_len(), f64_ch.factor_len());
    let scale = exact.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let mut errs = Vec::new();
    for ch in [&f64_ch, &f32_ch] {
        let mut x = b.clone();
        ch.try_solve_vec(&mut x).unwrap();
        let mut r = vec![0.0; n];
        k.mul_vec(&x, &mut r);
        let res = r
            .iter()
            .zip(&b)
            .map(|(a, c)| (a - c).powi(2))
            .sum::<f64>()
            .sqrt()
            / b.iter().map(|v| v * v).sum::<f64>().sqrt();
        let err = x
            .iter()
            .zip(&exact)
            .map(|(a, c)| (a - c).abs())
            .fold(0.0f64, f64::max)
            / scale;
        println!(
            "{:?}: relative residual {res:e}, error {err:e}",
            ch.precision()
        );
        errs.push(err);
        assert!(res < REFINED_RESIDUAL.max(1e-12), "{res}");
    }
    // the refined solution's error is the residual criterion times the conditioning
    // (measured 2.7e-11 against 3.6e-14 in double precision)
    assert!(errs[0] < 1e-12 && errs[1] < 1e-9, "{errs:?}");
    // a block of several right-hand sides too
    let mut m = gearflex::linalg::Matrix::from_fn(n, 3, |i, c| b[i] * (c as f64 + 1.0));
    f32_ch.try_solve(&mut m).unwrap();
    for c in 0..3 {
        let err = (0..n)
            .map(|i| (m[(i, c)] - exact[i] * (c as f64 + 1.0)).abs())
            .fold(0.0f64, f64::max)
            / (scale * (c as f64 + 1.0));
        assert!(err < 1e-9, "column {c}: {err}");
    }
}

/// How much stiffer than converged the default bodies may be at the gear node (the
/// measured worst cases, thick / thin: 5.92 % (axial) / 8.48 % (axial), rounded up;
/// the target is 2 %).
const PINNED_STATICS: [f64; 2] = [0.0600, 0.0855];

/// The default gear bodies' static compliance at the gear node against the converged
/// one (issue 21 item 2; the statics half of `tests/solid_elements.rs`,
/// `default_gear_bodies_against_the_converged_frequencies`). CalculiX on the
/// generator's bodies at h, h/2, h/3 (`make_convergence_reference.py`): O2 tied by
/// RBE2 to the base circle, B2_1 clamped, B2_2 held in translation, unit loads at O2;
/// Richardson per quantity. Ours: the RBE2 Guyan reduction of the default body with
/// the same supports (Guyan is exact for loads at the masters): CalculiX's level 1 to
/// 2e-5, and stiffer than the converged body by the amounts printed, pinned below;
/// the target (within 2 % of the converged statics) is missed where they exceed 2 %.
#[test]
fn default_gear_bodies_against_the_converged_statics() {
    let r: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string("tests/reference/calculix/ccx_convergence.json").unwrap(),
    )
    .unwrap();
    let num = |v: &serde_json::Value| v.as_f64().unwrap();
    for (name, web, pinned) in [
        ("thick", Web::Thick, PINNED_STATICS[0]),
        ("thin", Web::Thin, PINNED_STATICS[1]),
    ] {
        let w = &r["webs"][name];
        let mesh = seed004_gear_body(web, Resolution::default()).unwrap();
        let asm = SolidAssembly::new(&mesh, &Isotropic::STEEL).unwrap();
        let red = guyan(
            &asm,
            &mesh,
            &masters(&mesh, CouplingKind::Rbe2, "base_circle"),
        )
        .unwrap();
        // free: B2_2 rx ry rz, O2 ux..rz
        let free = [9usize, 10, 11, 12, 13, 14, 15, 16, 17];
        let kf = Matrix::from_fn(9, 9, |i, j| red.stiffness[(free[i], free[j])]);
        let f = kf.partial_piv_lu().solve(Matrix::identity(9, 9));
        let ours = [f[(3, 3)], f[(5, 5)], f[(8, 8)]];
        let mut worst = 0.0f64;
        for (k, what) in ["radial ux", "axial uz", "torsion rz"].iter().enumerate() {
            let level1 = num(&w["o2_compliance"][0][k]);
            let conv = num(&w["o2_compliance_extrapolated"][k]);
            let order = num(&w["o2_compliance_order"][k]);
            assert!(
                (ours[k] / level1 - 1.0).abs() < 2e-5,
                "{name} {what}: ours {} vs CalculiX {level1} on the same mesh",
                ours[k]
            );
            // a displacement method is too stiff: its compliance converges from below
            assert!(ours[k] < conv, "{name} {what}");
            assert!(order > 0.3 && order < 6.0, "{name} {what}: order {order}");
            let stiffer = conv / ours[k] - 1.0;
            eprintln!(
                "{name} {what}: compliance default {:.5e}, converged {conv:.5e}: the default is {:+.2} % stiff (order {order:.2})",
                ours[k],
                100.0 * stiffer
            );
            worst = worst.max(stiffer);
        }
        assert!(worst < pinned, "{name}: {worst:.4}");
    }
}
