//! Sparse assembly of solid-element stiffness and mass: the pattern is built
//! once from the connectivity, values are scattered into it on every update.
//!
//! Storage: compressed sparse columns, both triangles (symmetric), DOF
//! `3 node + d` for `d = x, y, z`. [`SparseSym::as_faer`] views it as a faer
//! matrix for the sparse Cholesky.

use super::element::element_matrices;
use super::material::Isotropic;
use crate::error::{Error, Result};
pub use crate::linalg::sparse::SparseSym;
use crate::mesh::Mesh;
use faer::sparse::SymbolicSparseColMat;

/// Stiffness and mass of a solid mesh, with the pattern kept for updates.
#[derive(Debug, Clone)]
pub struct SolidAssembly {
    /// `K` [N/m].
    pub stiffness: SparseSym,
    /// `M` [kg].
    pub mass: SparseSym,
    /// For each element, the value slot of each local entry (row-major `3n x 3n`).
    slots: Vec<Vec<u32>>,
}

impl SolidAssembly {
    /// Build the pattern from the connectivity and assemble values for `material`.
    pub fn new(mesh: &Mesh, material: &Isotropic) -> Result<Self> {
        let n_nodes = mesh.nodes.len();
        if mesh.ndof() >= u32::MAX as usize {
            return Err(Error::param("mesh", "too many DOFs"));
        }
        // node adjacency
        let mut adj: Vec<Vec<usize>> = vec![vec![]; n_nodes];
        for e in &mesh.elements {
            for &a in &e.nodes {
                adj[a].extend(e.nodes.iter().copied());
            }
        }
        for a in adj.iter_mut() {
            a.sort_unstable();
            a.dedup();
        }
        let ndof = 3 * n_nodes;
        let mut col_ptr = Vec::with_capacity(ndof + 1);
        col_ptr.push(0usize);
        let mut row_idx = Vec::new();
        for a in 0..n_nodes {
            for _d in 0..3 {
                for &b in &adj[a] {
                    row_idx.extend_from_slice(&[3 * b, 3 * b + 1, 3 * b + 2]);
                }
                col_ptr.push(row_idx.len());
            }
        }
        let pattern = std::sync::Arc::new(SymbolicSparseColMat::new_checked(
            ndof,
            ndof,
            col_ptr.clone(),
            None,
            row_idx.clone(),
        ));
        // slots
        let mut slots = Vec::with_capacity(mesh.elements.len());
        for e in &mesh.elements {
            let dofs: Vec<usize> = e
                .nodes
                .iter()
                .flat_map(|&a| [3 * a, 3 * a + 1, 3 * a + 2])
                .collect();
            let nd = dofs.len();
            let mut s = vec![0u32; nd * nd];
            for (lj, &gj) in dofs.iter().enumerate() {
                let col = &row_idx[col_ptr[gj]..col_ptr[gj + 1]];
                for (li, &gi) in dofs.iter().enumerate() {
                    let p = col.binary_search(&gi).expect("pattern covers element");
                    s[li * nd + lj] = (col_ptr[gj] + p) as u32;
                }
            }
            slots.push(s);
        }
        let nnz = row_idx.len();
        let mut asm = SolidAssembly {
            stiffness: SparseSym {
                pattern: pattern.clone(),
                values: vec![0.0; nnz],
            },
            mass: SparseSym {
                pattern,
                values: vec![0.0; nnz],
            },
            slots,
        };
        asm.update(mesh, material)?;
        Ok(asm)
    }

    /// Re-assemble values (same mesh connectivity, new coordinates or material).
    pub fn update(&mut self, mesh: &Mesh, material: &Isotropic) -> Result<()> {
        material.validate("material")?;
        self.stiffness.values.iter_mut().for_each(|v| *v = 0.0);
        self.mass.values.iter_mut().for_each(|v| *v = 0.0);
        for (e, el) in mesh.elements.iter().enumerate() {
            let c: Vec<[f64; 3]> = el.nodes.iter().map(|&a| mesh.nodes[a]).collect();
            let (ke, me) = element_matrices(el.kind, &c, material).map_err(|inv| {
                Error::mesh(
                    format!("element {}", el.id),
                    format!(
                        "inverted {}: Jacobian determinant {:.3e} <= 0",
                        el.kind.abaqus_name(),
                        inv.det_j
                    ),
                )
            })?;
            for (q, &slot) in self.slots[e].iter().enumerate() {
                self.stiffness.values[slot as usize] += ke[q];
                self.mass.values[slot as usize] += me[q];
            }
        }
        Ok(())
    }

    /// Number of DOFs.
    pub fn ndof(&self) -> usize {
        self.stiffness.n()
    }
}
