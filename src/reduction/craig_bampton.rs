//! Craig-Bampton reduction: the Guyan static basis plus `n` fixed-interface
//! normal modes (Craig & Bampton 1968), so that ring and panel modes that a
//! static reduction loses (seed 004, end of section 2.1.2) are kept.
//!
//! Fixed-interface modes solve `K_ii phi = lambda M_ii phi` with the RBE2 slaves
//! held and, for RBE3 masters, the constraint `C_i phi = 0` (master fixed). They
//! come from shift-invert Lanczos ([`super::lanczos`]) on the same sparse
//! Cholesky factor of `K_ii` the static basis used; the operator is
//! `P K_ii^-1 M_ii` with the K-orthogonal projector `P = I - Psi S^-1 C_i`.
//! Basis `T = [T_static, [0; Phi_fixed]]`, reduced by
//! [`super::guyan::form_reduced`].

use super::guyan::{condense, form_reduced, Condensation, ReducedBody};
use super::lanczos::{lowest_eigenpairs, Eigenpairs};
use crate::error::{Error, Result};
use crate::fe::assembly::SolidAssembly;
use crate::fe::coupling::Master;
use crate::linalg::Matrix;
use crate::mesh::Mesh;

/// Which fixed-interface modes a Craig-Bampton basis keeps.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ModeSelection {
    /// The lowest N (`cb:N`).
    Lowest,
    /// The N of largest effective interface mass ([`craig_bampton_eim`], `cb-eim:N`).
    InterfaceMass,
}

/// Craig-Bampton reduction with the `n_modes` lowest fixed-interface modes.
pub fn craig_bampton(
    asm: &SolidAssembly,
    mesh: &Mesh,
    masters: &[Master],
    n_modes: usize,
) -> Result<ReducedBody> {
    craig_bampton_selected(asm, mesh, masters, n_modes, ModeSelection::Lowest)
}

/// Craig-Bampton reduction with `n_modes` fixed-interface modes chosen by `sel`.
pub fn craig_bampton_selected(
    asm: &SolidAssembly,
    mesh: &Mesh,
    masters: &[Master],
    n_modes: usize,
    sel: ModeSelection,
) -> Result<ReducedBody> {
    if n_modes == 0 {
        return Err(Error::param(
            "cb:N",
            "Craig-Bampton needs N >= 1 modes (use guyan for none)",
        ));
    }
    let c = condense(asm, mesh, masters)?;
    let (pairs, chosen) = match sel {
        ModeSelection::Lowest => (
            fixed_interface_modes(&c, n_modes)?,
            (0..n_modes).collect::<Vec<usize>>(),
        ),
        ModeSelection::InterfaceMass => {
            let n_cand = eim_candidates(n_modes).min(c.n_int.saturating_sub(1));
            let pairs = fixed_interface_modes(&c, n_cand)?;
            let scores = interface_mass_scores(asm, &c, &pairs);
            let mut order: Vec<usize> = (0..n_cand).collect();
            order.sort_by(|&a, &b| {
                scores[b]
                    .partial_cmp(&scores[a])
                    .unwrap_or(std::cmp::Ordering::Equal)
            });
            let mut chosen: Vec<usize> = order.into_iter().take(n_modes).collect();
            chosen.sort_unstable();
            (pairs, chosen)
        }
    };
    assemble(asm, c, &pairs, &chosen)
}

/// Number of candidate fixed-interface modes [`craig_bampton_eim`] ranks to keep `n`.
pub fn eim_candidates(n: usize) -> usize {
    3 * n + 20
}

/// Craig-Bampton reduction keeping `n_modes` fixed-interface modes chosen by
/// **effective interface mass** from the lowest [`eim_candidates`]`(n_modes)`.
///
/// With mass-normalised fixed-interface modes `phi_k` and the static
/// (constraint) modes `Psi` (one per master DOF `j`), the coupling mass is
/// `M_kj = phi_k^T M Psi_j` [kg, kg m or kg m^2 by DOF]; mode `k` scores
/// `sum_j M_kj^2 / (Psi_j^T M Psi_j)`, the fraction of each master DOF's Guyan
/// mass it carries (dimensionless, so translations and rotations add). This is
/// the effective-interface-mass criterion of Kammer & Triller (1996, Int. J.
/// Anal. Exp. Modal Anal. 11): modes the interfaces cannot excite (for a gear
/// loaded through one RBE3 node, every nodal diameter above 1) score zero and
/// are skipped, so a few modes reach much higher in frequency than the lowest-N
/// choice at the same size.
pub fn craig_bampton_eim(
    asm: &SolidAssembly,
    mesh: &Mesh,
    masters: &[Master],
    n_modes: usize,
) -> Result<ReducedBody> {
    craig_bampton_selected(asm, mesh, masters, n_modes, ModeSelection::InterfaceMass)
}

/// Effective-interface-mass score of each fixed-interface mode (see
/// [`craig_bampton_eim`]), dimensionless.
fn interface_mass_scores(asm: &SolidAssembly, c: &Condensation, pairs: &Eigenpairs) -> Vec<f64> {
    let ndof = asm.ndof();
    let ns = c.t.ncols();
    let mpsi = asm.mass.mul_mat(&c.t);
    let mbb: Vec<f64> = (0..ns)
        .map(|j| (0..ndof).map(|d| c.t[(d, j)] * mpsi[(d, j)]).sum::<f64>())
        .collect();
    (0..pairs.vectors.ncols())
        .map(|k| {
            let mut coupling = vec![0.0; ns];
            for dof in 0..ndof {
                let i = c.interior[dof];
                if i != usize::MAX {
                    let p = pairs.vectors[(i, k)];
                    for (j, cj) in coupling.iter_mut().enumerate() {
                        *cj += p * mpsi[(dof, j)];
                    }
                }
            }
            coupling
                .iter()
                .zip(&mbb)
                .map(|(m, b)| if *b > 0.0 { m * m / b } else { 0.0 })
                .sum()
        })
        .collect()
}

/// The lowest `count` fixed-interface modes of the condensed body (M_ii-normalised).
fn fixed_interface_modes(c: &Condensation, count: usize) -> Result<Eigenpairs> {
    let n = c.n_int;
    // a single-precision factor's refinement can fail: kept and returned after
    let failed = std::sync::Mutex::new(None);
    let pairs = lowest_eigenpairs(
        n,
        count,
        0.0,
        |x| {
            let mut y = c.mii_mat.mul_mat(x);
            if let Err(e) = c.kii.try_solve(&mut y) {
                failed
                    .lock()
                    .unwrap_or_else(|p| p.into_inner())
                    .get_or_insert(e);
            }
            for j in 0..y.ncols() {
                let mut col: Vec<f64> = (0..n).map(|i| y[(i, j)]).collect();
                c.project(&mut col);
                for i in 0..n {
                    y[(i, j)] = col[i];
                }
            }
            y
        },
        |x, y| c.mii_mat.mul_vec(x, y),
        // the projector makes Op symmetric in the M inner product only up to
        // round-off scaled by the conditioning of C_i K_ii^-1 C_i^T, which puts
        // a floor near 1e-6 under the relative residuals once tens of modes are
        // wanted; 1e-5 still gives eigenvalues to ~1e-10 and a basis that spans
        // the modes to 1e-5, far finer than any reduction error
        1e-5,
    );
    if let Some(e) = failed.into_inner().unwrap_or_else(|p| p.into_inner()) {
        return Err(e);
    }
    pairs
}

/// Basis `[T_static, [0; Phi_chosen]]` and the reduced matrices.
fn assemble(
    asm: &SolidAssembly,
    c: Condensation,
    pairs: &Eigenpairs,
    chosen: &[usize],
) -> Result<ReducedBody> {
    let ndof = asm.ndof();
    let ns = c.t.ncols();
    let n_modes = chosen.len();
    let mut t = Matrix::zeros(ndof, ns + n_modes);
    for dof in 0..ndof {
        for j in 0..ns {
            t[(dof, j)] = c.t[(dof, j)];
        }
        let i = c.interior[dof];
        if i != usize::MAX {
            for (k, &src) in chosen.iter().enumerate() {
                t[(dof, ns + k)] = pairs.vectors[(i, src)];
            }
        }
    }
    let (k, m) = form_reduced(asm, &t);
    let hz = chosen
        .iter()
        .map(|&src| pairs.eigenvalues[src].max(0.0).sqrt() / (2.0 * std::f64::consts::PI))
        .collect();
    Ok(ReducedBody {
        masters: c.masters,
        n_modes,
        stiffness: k,
        mass: m,
        basis: t,
        fixed_interface_hz: hz,
    })
}
