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

use super::coupling::Master;
use super::guyan::{condense, form_reduced, ReducedBody};
use super::lanczos::lowest_eigenpairs;
use crate::error::{Error, Result};
use crate::fe::assembly::SolidAssembly;
use crate::linalg::Matrix;
use crate::mesh::Mesh;

/// Craig-Bampton reduction with `n_modes` fixed-interface modes.
pub fn craig_bampton(
    asm: &SolidAssembly,
    mesh: &Mesh,
    masters: &[Master],
    n_modes: usize,
) -> Result<ReducedBody> {
    let c = condense(asm, mesh, masters)?;
    if n_modes == 0 {
        return Err(Error::param(
            "cb:N",
            "Craig-Bampton needs N >= 1 modes (use guyan for none)",
        ));
    }
    let n = c.n_int;
    let pairs = lowest_eigenpairs(
        n,
        n_modes,
        0.0,
        |x| {
            let mut y = c.mii_mat.mul_mat(x);
            c.kii.solve(&mut y);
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
        1e-8,
    )?;
    let ndof = asm.ndof();
    let ns = c.t.ncols();
    let mut t = Matrix::zeros(ndof, ns + n_modes);
    for dof in 0..ndof {
        for j in 0..ns {
            t[(dof, j)] = c.t[(dof, j)];
        }
        let i = c.interior[dof];
        if i != usize::MAX {
            for k in 0..n_modes {
                t[(dof, ns + k)] = pairs.vectors[(i, k)];
            }
        }
    }
    let (k, m) = form_reduced(asm, &t);
    let hz = pairs
        .eigenvalues
        .iter()
        .map(|l| l.max(0.0).sqrt() / (2.0 * std::f64::consts::PI))
        .collect();
    let _ = mesh;
    Ok(ReducedBody {
        masters: c.masters,
        n_modes,
        stiffness: k,
        mass: m,
        basis: t,
        fixed_interface_hz: hz,
    })
}
