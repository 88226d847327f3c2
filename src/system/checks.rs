//! What a built [`GearSystem`] answers about itself: its stiffness with the meshes at
//! their mean, whether it is restrained (no mechanism), its natural frequencies.

use super::builder::GearSystem;
use crate::error::{Error, Result};
use crate::linalg::Matrix;

impl GearSystem {
    /// Stiffness with every mesh at its mean stiffness (drive flank) [N/m].
    pub fn mean_stiffness(&self) -> Matrix {
        let mut k = self.stiffness.clone();
        for m in &self.meshes {
            let km = m.tvms.mean_stiffness(0.0);
            let g = &m.g_drive;
            for i in 0..g.len() {
                if g[i] == 0.0 {
                    continue;
                }
                for j in 0..g.len() {
                    k[(i, j)] += km * g[i] * g[j];
                }
            }
        }
        k
    }

    /// Fail with [`Error::Mechanism`] naming the free DOF if the mean-stiffness system
    /// has a zero-stiffness mode. Uses the diagonally scaled stiffness
    /// `D^{-1/2} K D^{-1/2}`, whose rigid modes have eigenvalues at round-off level.
    pub fn check_restrained(&self) -> Result<()> {
        let k = self.mean_stiffness();
        let n = k.nrows();
        for i in 0..n {
            if !(k[(i, i)] > 0.0) {
                return Err(Error::Mechanism {
                    dof: self.dof_labels[i].clone(),
                });
            }
        }
        let s: Vec<f64> = (0..n).map(|i| 1.0 / k[(i, i)].sqrt()).collect();
        let ks = Matrix::from_fn(n, n, |i, j| k[(i, j)] * s[i] * s[j]);
        let evd = ks
            .self_adjoint_eigen(faer::Side::Lower)
            .map_err(|e| Error::Numerical(format!("eigen-solver failed: {e:?}")))?;
        let lam = evd.S();
        if lam[0] < 1e-11 {
            let u = evd.U();
            let (mut best, mut bi) = (0.0, 0);
            for i in 0..n {
                if u[(i, 0)].abs() > best {
                    best = u[(i, 0)].abs();
                    bi = i;
                }
            }
            return Err(Error::Mechanism {
                dof: self.dof_labels[bi].clone(),
            });
        }
        Ok(())
    }

    /// Natural frequencies [Hz] of the system with mean mesh stiffness.
    pub fn natural_frequencies_hz(&self) -> Result<Vec<f64>> {
        Ok(crate::linalg::generalized_eigen(&self.mean_stiffness(), &self.mass)?.frequencies_hz())
    }

    /// The mode with the largest share of mesh strain energy (the "mesh mode") of the
    /// mean-stiffness system, with its damping ratio and where the damping comes from.
    /// For a mass-normalised mode `phi` at `w` [rad/s] and the meshes at their mean
    /// stiffness `k_j`, the share is `sum_j k_j (g_j . phi)^2 / w^2`; the modal damping
    /// ratio `phi^T C phi / (2 w)` with `C = alpha M + beta K_s + sum_j c_j g_j g_j^T`
    /// (Rayleigh on the structure, seed 004 Eq. 7, and the pairs'
    /// `damping_n_s_per_m`) splits into the Rayleigh part
    /// `(alpha + beta (w^2 - sum_j k_j (g_j . phi)^2)) / (2 w)` and the mesh part
    /// `sum_j c_j (g_j . phi)^2 / (2 w)` (the modal projection: exact for this mode
    /// when the other modes' coupling through `C` is small, as it is for light damping).
    pub fn mesh_mode(&self) -> Result<MeshMode> {
        let basis = crate::linalg::generalized_eigen(&self.mean_stiffness(), &self.mass)?;
        let n = self.ndof();
        let mut best: Option<MeshMode> = None;
        for i in 0..n {
            let w2 = basis.eigenvalues[i];
            if !(w2 > 1.0) {
                continue;
            }
            let w = w2.sqrt();
            let (mut kg2, mut cg2) = (0.0, 0.0);
            for m in &self.meshes {
                let gp: f64 = (0..n).map(|r| m.g_drive[r] * basis.shapes[(r, i)]).sum();
                kg2 += m.tvms.mean_stiffness(0.0) * gp * gp;
                cg2 += m.damping_n_s_per_m * gp * gp;
            }
            let share = kg2 / w2;
            if best.as_ref().is_none_or(|b| share > b.mesh_energy_share) {
                best = Some(MeshMode {
                    frequency_hz: w / (2.0 * std::f64::consts::PI),
                    mesh_energy_share: share,
                    rayleigh_damping_ratio: (self.rayleigh_alpha_per_s
                        + self.rayleigh_beta_s * (w2 - kg2))
                        / (2.0 * w),
                    mesh_damping_ratio: cg2 / (2.0 * w),
                });
            }
        }
        best.ok_or_else(|| Error::Numerical("the system has no elastic mode".into()))
    }

    /// Number of free DOFs.
    pub fn ndof(&self) -> usize {
        self.mass.nrows()
    }
}

/// The mesh mode of a system ([`GearSystem::mesh_mode`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeshMode {
    /// Natural frequency at mean mesh stiffness [Hz].
    pub frequency_hz: f64,
    /// Share of the mode's strain energy in the mesh springs [-].
    pub mesh_energy_share: f64,
    /// Damping ratio from the Rayleigh damping [-].
    pub rayleigh_damping_ratio: f64,
    /// Damping ratio from the pairs' mesh damping [-].
    pub mesh_damping_ratio: f64,
}
