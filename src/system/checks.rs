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

    /// Number of free DOFs.
    pub fn ndof(&self) -> usize {
        self.mass.nrows()
    }
}
