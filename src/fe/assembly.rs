//! Sparse assembly of solid-element stiffness and mass: the pattern is built
//! once from the connectivity, values are scattered into it on every update.
//!
//! Storage: compressed sparse columns, both triangles (symmetric), DOF
//! `3 node + d` for `d = x, y, z`. [`SparseSym::as_faer`] views it as a faer
//! matrix for the sparse Cholesky.

use super::element::element_matrices;
use super::material::Isotropic;
use crate::error::{Error, Result};
use crate::mesh::Mesh;
use faer::sparse::{SparseColMatRef, SymbolicSparseColMat};

/// Symmetric sparse matrix in CSC with a shared pattern.
#[derive(Debug, Clone)]
pub struct SparseSym {
    /// Pattern (shared between K and M).
    pub pattern: std::sync::Arc<SymbolicSparseColMat<usize>>,
    /// Values, one per pattern entry.
    pub values: Vec<f64>,
}

impl SparseSym {
    /// Dimension.
    pub fn n(&self) -> usize {
        self.pattern.nrows()
    }
    /// faer view.
    pub fn as_faer(&self) -> SparseColMatRef<'_, usize, f64> {
        SparseColMatRef::new((*self.pattern).as_ref(), &self.values)
    }
    /// `y = A x` for a vector.
    pub fn mul_vec(&self, x: &[f64], y: &mut [f64]) {
        y.iter_mut().for_each(|v| *v = 0.0);
        let cp = self.pattern.col_ptr();
        let ri = self.pattern.row_idx();
        for j in 0..self.n() {
            let xj = x[j];
            if xj == 0.0 {
                continue;
            }
            for p in cp[j]..cp[j + 1] {
                y[ri[p]] += self.values[p] * xj;
            }
        }
    }
    /// `Y = A X` for a block of columns, in one pass over `A`.
    pub fn mul_mat(&self, x: &crate::linalg::Matrix) -> crate::linalg::Matrix {
        let (n, r) = (self.n(), x.ncols());
        // row-major copies keep the r values of a row together
        let mut xr = vec![0.0; n * r];
        for c in 0..r {
            let col = x.col(c);
            for i in 0..n {
                xr[i * r + c] = col[i];
            }
        }
        let mut yr = vec![0.0; n * r];
        let cp = self.pattern.col_ptr();
        let ri = self.pattern.row_idx();
        for j in 0..n {
            let xj = &xr[j * r..(j + 1) * r];
            for p in cp[j]..cp[j + 1] {
                let v = self.values[p];
                let yi = &mut yr[ri[p] * r..(ri[p] + 1) * r];
                for (a, b) in yi.iter_mut().zip(xj) {
                    *a += v * b;
                }
            }
        }
        crate::linalg::Matrix::from_fn(n, r, |i, c| yr[i * r + c])
    }
    /// Entry `(i, j)` (0 if outside the pattern).
    pub fn get(&self, i: usize, j: usize) -> f64 {
        let cp = self.pattern.col_ptr();
        let ri = &self.pattern.row_idx()[cp[j]..cp[j + 1]];
        match ri.binary_search(&i) {
            Ok(p) => self.values[cp[j] + p],
            Err(_) => 0.0,
        }
    }
    /// Principal submatrix on `keep` (DOF -> new index or `usize::MAX` to drop).
    pub fn principal_submatrix(&self, keep: &[usize], n_new: usize) -> SparseSym {
        let cp = self.pattern.col_ptr();
        let ri = self.pattern.row_idx();
        let mut col_ptr = vec![0usize; n_new + 1];
        let mut row_idx = vec![];
        let mut vals = vec![];
        // columns in new order: old columns sorted by new index (keep is monotone)
        let mut old_of_new = vec![0usize; n_new];
        for (o, &nw) in keep.iter().enumerate() {
            if nw != usize::MAX {
                old_of_new[nw] = o;
            }
        }
        for (nj, &oj) in old_of_new.iter().enumerate() {
            for p in cp[oj]..cp[oj + 1] {
                let ni = keep[ri[p]];
                if ni != usize::MAX {
                    row_idx.push(ni);
                    vals.push(self.values[p]);
                }
            }
            col_ptr[nj + 1] = row_idx.len();
        }
        let pattern = SymbolicSparseColMat::new_checked(n_new, n_new, col_ptr, None, row_idx);
        SparseSym {
            pattern: std::sync::Arc::new(pattern),
            values: vals,
        }
    }
}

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
