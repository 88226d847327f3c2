//! A gear system whose matrices are sparse and large (a full, unreduced solid gear
//! body in the system): the structure that [`crate::analysis::sparse_runup`] runs.

use super::builder::GearMesh;
use crate::error::Result;
use crate::fe::assembly::SparseSym;
use crate::fe::modal::shifted;
use crate::linalg::Matrix;

/// A gear system with sparse matrices on its free DOFs.
pub struct SparseGearSystem {
    /// Case name.
    pub name: String,
    /// Mass [kg ...].
    pub mass: SparseSym,
    /// Structural stiffness (no mesh springs) [N/m ...].
    pub stiffness: SparseSym,
    /// Rayleigh alpha [1/s].
    pub rayleigh_alpha_per_s: f64,
    /// Rayleigh beta [s].
    pub rayleigh_beta_s: f64,
    /// Constant load [N, N m].
    pub load: Vec<f64>,
    /// Meshes (`g_drive`, `g_coast` on these DOFs).
    pub meshes: Vec<GearMesh>,
    /// Probes: name and either a linear functional or reaction rows (K, M) in x and y.
    pub probes: Vec<(String, SparseProbe)>,
}

/// A probe of a sparse system.
pub enum SparseProbe {
    /// Linear functional of the displacements.
    Lin(Vec<f64>),
    /// Support reaction magnitude `|K_r (u + beta v) + M_r (a + alpha v)|` [N].
    Radial {
        /// K rows (x, y).
        k_rows: [Vec<f64>; 2],
        /// M rows (x, y).
        m_rows: [Vec<f64>; 2],
    },
}

/// Dense matrix as a [`SparseSym`] (entries with `|a| > 0`).
pub fn sparse_from_dense(a: &Matrix) -> SparseSym {
    let n = a.nrows();
    let mut col_ptr = vec![0usize; n + 1];
    let mut row_idx = vec![];
    let mut vals = vec![];
    for j in 0..n {
        for i in 0..n {
            if a[(i, j)] != 0.0 || i == j {
                row_idx.push(i);
                vals.push(a[(i, j)]);
            }
        }
        col_ptr[j + 1] = row_idx.len();
    }
    let pat = faer::sparse::SymbolicSparseColMat::new_checked(n, n, col_ptr, None, row_idx);
    SparseSym {
        pattern: std::sync::Arc::new(pat),
        values: vals,
    }
}

impl SparseGearSystem {
    /// The same system in sparse storage (for cross-checks of the two solvers).
    pub fn from_dense(sys: &crate::system::builder::GearSystem) -> Self {
        SparseGearSystem {
            name: sys.name.clone(),
            mass: sparse_from_dense(&sys.mass),
            stiffness: sparse_from_dense(&sys.stiffness),
            rayleigh_alpha_per_s: sys.rayleigh_alpha_per_s,
            rayleigh_beta_s: sys.rayleigh_beta_s,
            load: sys.load.clone(),
            meshes: sys.meshes.clone(),
            probes: sys
                .probes
                .iter()
                .map(|p| {
                    (
                        p.name.clone(),
                        match &p.kind {
                            crate::system::builder::ProbeKind::Displacement(r) => {
                                SparseProbe::Lin(r.clone())
                            }
                            crate::system::builder::ProbeKind::Radial { k_rows, m_rows } => {
                                SparseProbe::Radial {
                                    k_rows: k_rows.clone(),
                                    m_rows: m_rows.clone(),
                                }
                            }
                        },
                    )
                })
                .collect(),
        }
    }

    /// Number of DOFs.
    pub fn ndof(&self) -> usize {
        self.mass.n()
    }

    /// Add `w g g^T` terms (dense outer products of sparse vectors) to a copy of `k`.
    pub fn with_rank1(k: &SparseSym, terms: &[(f64, &[f64])]) -> SparseSym {
        let n = k.n();
        let mut trip = sprs::TriMat::new((n, n));
        for (w, g) in terms {
            let nz: Vec<usize> = (0..n).filter(|&i| g[i] != 0.0).collect();
            for &i in &nz {
                for &j in &nz {
                    trip.add_triplet(i, j, w * g[i] * g[j]);
                }
            }
        }
        let e = crate::fe::modal::from_sprs(&trip.to_csc());
        shifted(k, &e, 1.0)
    }

    /// Lowest `count` natural frequencies [Hz] with every mesh at its mean stiffness (drive flank).
    pub fn natural_frequencies_hz(&self, count: usize) -> Result<Vec<f64>> {
        let terms: Vec<(f64, &[f64])> = self
            .meshes
            .iter()
            .map(|m| (m.tvms.mean_stiffness(0.0), m.g_drive.as_slice()))
            .collect();
        let k = Self::with_rank1(&self.stiffness, &terms);
        let p = crate::fe::modal::lowest_modes(&k, &self.mass, count)?;
        Ok(crate::fe::modal::to_hz(&p.eigenvalues))
    }
}
