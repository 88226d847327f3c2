//! Rigid body elements (RBE) and rigid joints (RJ) as transformation matrices.
//!
//! Seed 004, Eq. 1: a slave node s rigidly attached to a master node m by the arm
//! `r = x_s - x_m` [m] moves as
//!
//! `u_s = u_m + theta_m x r`,  `theta_s = theta_m`,
//!
//! i.e. the 6x6 block `[[I, -[r]_x], [0, I]]` (Eq. 1 writes it with `Delta = x_m - x_s`).
//!
//! Eq. 2: a rigid joint makes the slave's translations equal to the master's and keeps
//! the slave's rotations as independent DOFs.
//!
//! The total transformation is `T = T_RBE T_RJ` and the reduced matrices are
//! `M_i = T^T M T`, `K_i = T^T K T` (Eq. 3), formed in [`crate::linalg::congruence`].

use crate::error::{Error, Result};
use crate::linalg::Matrix;

/// The 6x6 block of Eq. 1 mapping master DOFs to slave DOFs for arm `r = x_s - x_m` [m].
pub fn rbe_block(arm_m: [f64; 3]) -> [[f64; 6]; 6] {
    let [rx, ry, rz] = arm_m;
    let mut b = [[0.0; 6]; 6];
    for i in 0..6 {
        b[i][i] = 1.0;
    }
    // theta x r = (ty rz - tz ry, tz rx - tx rz, tx ry - ty rx)
    b[0][4] = rz;
    b[0][5] = -ry;
    b[1][3] = -rz;
    b[1][5] = rx;
    b[2][3] = ry;
    b[2][4] = -rx;
    b
}

/// A transformation `u_before = T u_after` from a reduced DOF set to a larger one,
/// with the indices (in the larger set) of the DOFs kept as independent.
#[derive(Debug, Clone)]
pub struct DofTransform {
    /// `n_before x n_after` matrix.
    pub t: Matrix,
    /// For each column: the index of the retained DOF in the larger set.
    pub kept: Vec<usize>,
}

impl DofTransform {
    /// Identity on `n` DOFs.
    pub fn identity(n: usize) -> Self {
        DofTransform {
            t: Matrix::from_fn(n, n, |i, j| if i == j { 1.0 } else { 0.0 }),
            kept: (0..n).collect(),
        }
    }

    /// Build from slave definitions over `n` DOFs: each slave DOF is a linear
    /// combination of master DOFs, which must not be slaves themselves in the same stage.
    fn from_slaves(n: usize, slaves: &[(usize, Vec<(usize, f64)>)], what: &str) -> Result<Self> {
        let mut is_slave = vec![false; n];
        for (s, _) in slaves {
            if is_slave[*s] {
                return Err(Error::param(what, format!("DOF {s} is made a slave twice")));
            }
            is_slave[*s] = true;
        }
        let kept: Vec<usize> = (0..n).filter(|&i| !is_slave[i]).collect();
        let mut col = vec![usize::MAX; n];
        for (c, &k) in kept.iter().enumerate() {
            col[k] = c;
        }
        let mut t = Matrix::zeros(n, kept.len());
        for &k in &kept {
            t[(k, col[k])] = 1.0;
        }
        for (s, combo) in slaves {
            for &(m, c) in combo {
                if is_slave[m] {
                    return Err(Error::param(
                        what,
                        format!("DOF {m} is a master of DOF {s} but itself a slave in the same stage; chain stages with `then`"),
                    ));
                }
                t[(*s, col[m])] += c;
            }
        }
        Ok(DofTransform { t, kept })
    }

    /// `T_RBE` over `nnodes` nodes for (master node, slave node, arm `x_s - x_m` [m]) triples (Eq. 1).
    pub fn rbe(nnodes: usize, links: &[(usize, usize, [f64; 3])]) -> Result<Self> {
        let mut slaves = Vec::new();
        for &(m, s, arm) in links {
            let b = rbe_block(arm);
            for i in 0..6 {
                let combo = (0..6)
                    .filter(|&j| b[i][j] != 0.0)
                    .map(|j| (6 * m + j, b[i][j]))
                    .collect();
                slaves.push((6 * s + i, combo));
            }
        }
        Self::from_slaves(6 * nnodes, &slaves, "rbe")
    }

    /// `T_RJ` over the DOFs `dofs` (given as global DOF indices in the order of the
    /// current set) for (master node, slave node) pairs: slave translations equal the
    /// master's; slave rotations stay independent (Eq. 2).
    pub fn rigid_joint(current: &[usize], joints: &[(usize, usize)]) -> Result<Self> {
        let pos = |g: usize| current.iter().position(|&c| c == g);
        let mut slaves = Vec::new();
        for &(m, s) in joints {
            for d in 0..3 {
                let (pm, ps) = match (pos(6 * m + d), pos(6 * s + d)) {
                    (Some(a), Some(b)) => (a, b),
                    _ => {
                        return Err(Error::param(
                            "rigid_joint",
                            format!("node {m} or {s} is already a slave of an RBE; joints connect independent nodes"),
                        ))
                    }
                };
                slaves.push((ps, vec![(pm, 1.0)]));
            }
        }
        Self::from_slaves(current.len(), &slaves, "rigid_joint")
    }

    /// Compose: `self` maps set B to A, `next` maps C to B; the result maps C to A
    /// (`T = T_RBE T_RJ`). `kept` indices are translated back to set A.
    pub fn then(&self, next: &DofTransform) -> DofTransform {
        DofTransform {
            t: &self.t * &next.t,
            kept: next.kept.iter().map(|&k| self.kept[k]).collect(),
        }
    }

    /// Number of independent DOFs.
    pub fn n_independent(&self) -> usize {
        self.t.ncols()
    }
}
