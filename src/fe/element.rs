//! Isoparametric solid elements with isotropic linear elasticity and consistent mass.
//! The element kinds, node orders and shape functions are the mesh's
//! ([`crate::mesh::element`], re-exported here).
//!
//! Element matrices (SI: coordinates [m], E [Pa], rho [kg/m^3]):
//! `K_e = sum_q B^T D B det(J) w_q` [N/m], `M_e = rho sum_q N^T N det(J) w_q` [kg],
//! DOF order `(u_x, u_y, u_z)` per node.

use super::material::Isotropic;
use crate::mesh::element::physical_gradients;
pub use crate::mesh::element::*;

/// Stiffness and mass of one element, row-major `3n x 3n` [N/m], [kg].
pub fn element_matrices(
    kind: ElementKind,
    coords: &[[f64; 3]],
    material: &Isotropic,
) -> Result<(Vec<f64>, Vec<f64>), InvertedElement> {
    let nn = kind.n_nodes();
    let nd = 3 * nn;
    let mut k = vec![0.0; nd * nd];
    let mut m = vec![0.0; nd * nd];
    let mut n = vec![0.0; nn];
    let mut dn = vec![[0.0; 3]; nn];
    let mut dx = vec![[0.0; 3]; nn];
    let lambda = material.lame_lambda_pa();
    let mu = material.shear_modulus_pa();
    for &(xi, w) in kind.stiffness_rule() {
        let det = physical_gradients(kind, coords, xi, &mut n, &mut dn, &mut dx)?;
        let s = det * w;
        // K_ab,ij = lambda dNa_i dNb_j + mu (dNa_j dNb_i + delta_ij dNa . dNb)
        for a in 0..nn {
            for b in 0..nn {
                let dot = dx[a][0] * dx[b][0] + dx[a][1] * dx[b][1] + dx[a][2] * dx[b][2];
                for i in 0..3 {
                    for jj in 0..3 {
                        let mut v = lambda * dx[a][i] * dx[b][jj] + mu * dx[a][jj] * dx[b][i];
                        if i == jj {
                            v += mu * dot;
                        }
                        k[(3 * a + i) * nd + 3 * b + jj] += s * v;
                    }
                }
            }
        }
    }
    for &(xi, w) in kind.mass_rule() {
        let det = physical_gradients(kind, coords, xi, &mut n, &mut dn, &mut dx)?;
        let s = material.density_kg_m3 * det * w;
        for a in 0..nn {
            for b in 0..nn {
                let v = s * n[a] * n[b];
                for i in 0..3 {
                    m[(3 * a + i) * nd + 3 * b + i] += v;
                }
            }
        }
    }
    Ok((k, m))
}
