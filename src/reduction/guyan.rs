//! Guyan (static) reduction of a solid body to master nodes, and the one place
//! where reduced matrices are formed, `K_r = T^T K T`, `M_r = T^T M T`.
//!
//! DOFs of the solid are split into *tied* DOFs (slaves of RBE2 masters, which
//! follow `u_t = R q_b`) and *interior* DOFs `u_i`. RBE3 masters add the
//! constraint `q_3 = C u = C_i u_i + C_t R q_b`. Minimising the strain energy
//! with the masters held gives the static basis (Guyan 1965; seed 004 section
//! 2.1.2 uses it for the gear body):
//!
//! `Phi_b = -K_ii^-1 K_it R`, `Psi = K_ii^-1 C_i^T`, `S = C_i Psi`,
//! `G = C_i Phi_b + C_t R`,
//!
//! `u_i = (Phi_b - Psi S^-1 G) q_b + Psi S^-1 q_3`, `u_t = R q_b`.
//!
//! Without RBE3 masters this is the classical `T = [I; -K_ss^-1 K_sm]` in the
//! master coordinates. `K_ii` is factorised once by faer's sparse Cholesky
//! (symbolic analysis with AMD ordering, then numeric; a geometric nested dissection was tried and filled 30-60 % more on these bodies), and all right-hand sides
//! are solved together.

use crate::error::{Error, Result};
use crate::fe::assembly::{SolidAssembly, SparseSym};
use crate::fe::coupling::{rbe2_rows, rbe3_weights, CouplingKind, Master};
pub use crate::linalg::sparse::SparseCholesky;
use crate::linalg::Matrix;
use crate::mesh::Mesh;
use faer::linalg::solvers::Solve;

/// Description of a master in a reduced body.
#[derive(Debug, Clone)]
pub struct MasterInfo {
    /// Name.
    pub name: String,
    /// Position [m].
    pub position_m: [f64; 3],
    /// Coupling used.
    pub kind: CouplingKind,
}

/// A reduced body: 6 DOFs per master (`ux uy uz rx ry rz`, [m], [rad]) followed
/// by `n_modes` modal coordinates (Craig-Bampton), with its basis.
#[derive(Debug, Clone)]
pub struct ReducedBody {
    /// Masters in DOF order.
    pub masters: Vec<MasterInfo>,
    /// Number of fixed-interface modal coordinates.
    pub n_modes: usize,
    /// Reduced stiffness [N/m, N/rad, N m/rad ...].
    pub stiffness: Matrix,
    /// Reduced mass [kg, kg m, kg m^2 ...].
    pub mass: Matrix,
    /// Reduction basis `T` (3 N x r): full displacement = `T q`.
    pub basis: Matrix,
    /// Fixed-interface natural frequencies [Hz] kept (Craig-Bampton).
    pub fixed_interface_hz: Vec<f64>,
}

impl ReducedBody {
    /// Number of reduced DOFs.
    pub fn ndof(&self) -> usize {
        self.stiffness.nrows()
    }
    /// DOF labels: `master.ux` ... and `q1`, `q2`, ...
    pub fn dof_labels(&self) -> Vec<String> {
        let mut v = vec![];
        for m in &self.masters {
            for d in crate::model::DOF_NAMES {
                v.push(format!("{}.{d}", m.name));
            }
        }
        for k in 0..self.n_modes {
            v.push(format!("q{}", k + 1));
        }
        v
    }
    /// Free-free natural frequencies of the reduced body [Hz].
    pub fn frequencies_hz(&self) -> Result<Vec<f64>> {
        Ok(crate::linalg::generalized_eigen(&self.stiffness, &self.mass)?.frequencies_hz())
    }
}

/// Intermediate results shared by Guyan and Craig-Bampton.
pub(crate) struct Condensation {
    pub kii: SparseCholesky,
    pub mii_mat: SparseSym,
    /// interior index of each full DOF (usize::MAX if tied)
    pub interior: Vec<usize>,
    pub n_int: usize,
    /// RBE3 constraint on interior DOFs: rows 6 n_3, cols n_int
    pub c_i: Matrix,
    /// `Psi S^-1` (n_int x 6 n_3)
    pub psi_sinv: Matrix,
    /// The static basis (3N x 6 n_masters).
    pub t: Matrix,
    pub masters: Vec<MasterInfo>,
}

impl Condensation {
    /// Project an interior vector onto the RBE3 constraint space `C_i x = 0`
    /// along `Psi` (K-orthogonal): `x - Psi S^-1 C_i x`.
    pub fn project(&self, x: &mut [f64]) {
        let r = self.c_i.nrows();
        if r == 0 {
            return;
        }
        let cx: Vec<f64> = (0..r)
            .map(|a| (0..self.n_int).map(|p| self.c_i[(a, p)] * x[p]).sum())
            .collect();
        for (p, xp) in x.iter_mut().enumerate() {
            *xp -= (0..r).map(|a| self.psi_sinv[(p, a)] * cx[a]).sum::<f64>();
        }
    }
}

pub(crate) fn condense(
    asm: &SolidAssembly,
    mesh: &Mesh,
    masters: &[Master],
) -> Result<Condensation> {
    if masters.is_empty() {
        return Err(Error::param(
            "masters",
            "the master set is empty: give at least one master (for example B2_1:rbe2:seat_1)",
        ));
    }
    let ndof = asm.ndof();
    let mut owner = vec![usize::MAX; mesh.nodes.len()];
    let mut n_rbe2 = 0;
    for (k, m) in masters.iter().enumerate() {
        if m.nodes.is_empty() {
            return Err(Error::param(
                format!("master `{}`", m.name),
                "has an empty slave node set",
            ));
        }
        if masters[..k].iter().any(|o| o.name == m.name) {
            return Err(Error::param(
                format!("master `{}`", m.name),
                "name used twice",
            ));
        }
        if m.kind == CouplingKind::Rbe2 {
            n_rbe2 += 1;
            for &n in &m.nodes {
                if n >= mesh.nodes.len() {
                    return Err(Error::param(
                        format!("master `{}`", m.name),
                        format!("node index {n} out of range"),
                    ));
                }
                if owner[n] != usize::MAX {
                    return Err(Error::param(
                        format!("master `{}`", m.name),
                        format!(
                            "node {} is already a slave of RBE2 master `{}`",
                            mesh.node_ids[n], masters[owner[n]].name
                        ),
                    ));
                }
                owner[n] = k;
            }
        }
    }
    if n_rbe2 == 0 {
        return Err(Error::param(
            "masters",
            "only RBE3 masters given: RBE3 adds no stiffness, so the body stays unrestrained; tie at least one set rigidly (rbe2)",
        ));
    }
    // partition
    let mut interior = vec![usize::MAX; ndof];
    let mut n_int = 0;
    for n in 0..mesh.nodes.len() {
        if owner[n] == usize::MAX {
            for d in 0..3 {
                interior[3 * n + d] = n_int;
                n_int += 1;
            }
        }
    }
    if n_int == 0 {
        return Err(Error::param(
            "masters",
            "every node is a slave of an RBE2 master: nothing to reduce",
        ));
    }
    // master column offsets
    let nm = masters.len();
    let rbe2_rows_of: Vec<Option<Matrix>> = masters
        .iter()
        .map(|m| (m.kind == CouplingKind::Rbe2).then(|| rbe2_rows(mesh, m)))
        .collect();
    // row of each tied node inside its master's R
    let mut tied_row = vec![usize::MAX; mesh.nodes.len()];
    for m in masters.iter().filter(|m| m.kind == CouplingKind::Rbe2) {
        for (k, &n) in m.nodes.iter().enumerate() {
            tied_row[n] = k;
        }
    }
    // u_tied(node n, dir d) = R_owner[3 k + d, :] q_owner
    let t_sub = std::time::Instant::now();
    let kii_mat = asm.stiffness.principal_submatrix(&interior, n_int);
    let mii_mat = asm.mass.principal_submatrix(&interior, n_int);
    let timing = std::env::var_os("GEARFLEX_TIMING").is_some();
    if timing {
        eprintln!(
            "guyan: partition and submatrices {:.2} s",
            t_sub.elapsed().as_secs_f64()
        );
    }
    let t0 = std::time::Instant::now();
    let kii = SparseCholesky::new(&kii_mat, "stiffness without the RBE2 masters")?;
    if timing {
        eprintln!(
            "guyan: Cholesky of K_ii ({n_int} DOF, {} values in L) {:.2} s",
            kii.factor_len(),
            t0.elapsed().as_secs_f64()
        );
    }
    // RHS: -K_it R  (n_int x 6 nm), only RBE2 columns non-zero
    let rbe3: Vec<usize> = (0..nm)
        .filter(|&k| masters[k].kind == CouplingKind::Rbe3)
        .collect();
    let n3 = rbe3.len();
    let mut rhs = Matrix::zeros(n_int, 6 * nm + 6 * n3);
    let cp = asm.stiffness.pattern.col_ptr();
    let ri = asm.stiffness.pattern.row_idx();
    for n in 0..mesh.nodes.len() {
        let k = owner[n];
        if k == usize::MAX {
            continue;
        }
        let r = rbe2_rows_of[k].as_ref().unwrap();
        for d in 0..3 {
            let j = 3 * n + d;
            let row = 3 * tied_row[n] + d;
            for p in cp[j]..cp[j + 1] {
                let i = interior[ri[p]];
                if i == usize::MAX {
                    continue;
                }
                let v = asm.stiffness.values[p];
                for c in 0..6 {
                    rhs[(i, 6 * k + c)] -= v * r[(row, c)];
                }
            }
        }
    }
    // RBE3 constraint rows: C_i (6 n3 x n_int) and C_b = C_t R (6 n3 x 6 nm)
    let mut c_i = Matrix::zeros(6 * n3, n_int);
    let mut c_b = Matrix::zeros(6 * n3, 6 * nm);
    for (a, &k) in rbe3.iter().enumerate() {
        let w = rbe3_weights(mesh, &masters[k])?;
        for (s, &n) in masters[k].nodes.iter().enumerate() {
            for d in 0..3 {
                let col = 3 * s + d;
                let dof = 3 * n + d;
                if interior[dof] != usize::MAX {
                    for q in 0..6 {
                        c_i[(6 * a + q, interior[dof])] += w[(q, col)];
                    }
                } else {
                    let o = owner[n];
                    let r = rbe2_rows_of[o].as_ref().unwrap();
                    let row = 3 * tied_row[n] + d;
                    for q in 0..6 {
                        for c in 0..6 {
                            c_b[(6 * a + q, 6 * o + c)] += w[(q, col)] * r[(row, c)];
                        }
                    }
                }
            }
        }
        for q in 0..6 {
            for p in 0..n_int {
                rhs[(p, 6 * nm + 6 * a + q)] = c_i[(6 * a + q, p)];
            }
        }
    }
    let rhs0 = rhs.clone();
    let t0 = std::time::Instant::now();
    kii.try_solve(&mut rhs)?;
    if timing {
        eprintln!(
            "guyan: {} right-hand sides {:.2} s",
            rhs.ncols(),
            t0.elapsed().as_secs_f64()
        );
    }
    // a-posteriori check of the solve: a nearly singular K_ii (body free to move
    // with the RBE2 masters held) shows as a large residual or non-finite values
    {
        let cols = rhs.ncols();
        let mut worst = 0.0f64;
        let mut y = vec![0.0; n_int];
        // one column per master (its first DOF) is enough to see a free motion
        for c in (0..cols).step_by(6) {
            let x: Vec<f64> = (0..n_int).map(|p| rhs[(p, c)]).collect();
            if x.iter().any(|v| !v.is_finite()) {
                worst = f64::INFINITY;
                break;
            }
            kii_mat.mul_vec(&x, &mut y);
            let num: f64 = (0..n_int)
                .map(|p| (y[p] - rhs0[(p, c)]).powi(2))
                .sum::<f64>()
                .sqrt();
            let den: f64 = (0..n_int).map(|p| rhs0[(p, c)].powi(2)).sum::<f64>().sqrt();
            if den > 0.0 {
                worst = worst.max(num / den);
            }
        }
        if !(worst < 1e-6) {
            return Err(Error::Numerical(format!(
                "static condensation: relative residual {worst:.1e}; the body is not restrained by its RBE2 masters (a rigid-body motion is left free, for example spin about a line of slave nodes)"
            )));
        }
    }
    if timing {
        eprintln!(
            "guyan: residual check done at {:.2} s after the solve start",
            t0.elapsed().as_secs_f64()
        );
    }
    // Phi_b (n_int x 6nm) and Psi (n_int x 6n3)
    let phi_b = Matrix::from_fn(n_int, 6 * nm, |p, c| rhs[(p, c)]);
    let psi = Matrix::from_fn(n_int, 6 * n3, |p, c| rhs[(p, 6 * nm + c)]);
    let (phi, psi_sinv) = if n3 > 0 {
        let s = &c_i * &psi;
        let g = &(&c_i * &phi_b) + &c_b;
        let lu = s.partial_piv_lu();
        let sinv_g = lu.solve(&g);
        let sinv = lu.solve(Matrix::identity(6 * n3, 6 * n3));
        if sinv
            .col_iter()
            .flat_map(|c| c.iter().copied().collect::<Vec<_>>())
            .any(|v| !v.is_finite())
        {
            return Err(Error::Numerical(
                "RBE3 coupling matrix S = C K^-1 C^T is singular".into(),
            ));
        }
        (&phi_b - &(&psi * &sinv_g), &psi * &sinv)
    } else {
        (phi_b, Matrix::zeros(n_int, 0))
    };
    // assemble T: columns = 6 per master in the given order
    let mut t = Matrix::zeros(ndof, 6 * nm);
    for dof in 0..ndof {
        let i = interior[dof];
        if i != usize::MAX {
            for c in 0..6 * nm {
                let k = c / 6;
                t[(dof, c)] = match masters[k].kind {
                    CouplingKind::Rbe2 => phi[(i, c)],
                    CouplingKind::Rbe3 => {
                        let a = rbe3.iter().position(|&x| x == k).unwrap();
                        psi_sinv[(i, 6 * a + c % 6)]
                    }
                };
            }
        } else {
            let n = dof / 3;
            let k = owner[n];
            let r = rbe2_rows_of[k].as_ref().unwrap();
            for c in 0..6 {
                t[(dof, 6 * k + c)] = r[(3 * tied_row[n] + dof % 3, c)];
            }
        }
    }
    // RBE2 columns of the RBE3-corrected interior part were filled from `phi`;
    // RBE3 columns of `phi` are zero by construction (only the rhs of RBE2 masters).
    let infos = masters
        .iter()
        .map(|m| MasterInfo {
            name: m.name.clone(),
            position_m: m.position_m,
            kind: m.kind,
        })
        .collect();
    Ok(Condensation {
        kii,
        mii_mat,
        interior,
        n_int,
        c_i,
        psi_sinv,
        t,
        masters: infos,
    })
}

/// `K_r = T^T K T`, `M_r = T^T M T` (symmetrised). The one place reduced
/// matrices are formed.
pub fn form_reduced(asm: &SolidAssembly, t: &Matrix) -> (Matrix, Matrix) {
    let r = t.ncols();
    let kt = asm.stiffness.mul_mat(t);
    let mt = asm.mass.mul_mat(t);
    let kr = t.transpose() * &kt;
    let mr = t.transpose() * &mt;
    let sym = |a: &Matrix| Matrix::from_fn(r, r, |i, j| 0.5 * (a[(i, j)] + a[(j, i)]));
    (sym(&kr), sym(&mr))
}

/// Guyan reduction of a solid body to its masters (6 DOFs each).
pub fn guyan(asm: &SolidAssembly, mesh: &Mesh, masters: &[Master]) -> Result<ReducedBody> {
    let c = condense(asm, mesh, masters)?;
    let t0 = std::time::Instant::now();
    let (k, m) = form_reduced(asm, &c.t);
    if std::env::var_os("GEARFLEX_TIMING").is_some() {
        eprintln!(
            "guyan: T^T K T and T^T M T {:.2} s",
            t0.elapsed().as_secs_f64()
        );
    }
    Ok(ReducedBody {
        masters: c.masters,
        n_modes: 0,
        stiffness: k,
        mass: m,
        basis: c.t,
        fixed_interface_hz: vec![],
    })
}
