//! Natural frequencies of a solid mesh: free-free, or with bearing seats tied
//! rigidly (RBE2) to a node on the axis whose translations are fixed and
//! rotations free.
//!
//! Eigenpairs of `K phi = omega^2 M phi` by shift-invert Lanczos on
//! `K + s M` (shift `sigma = -s < 0`, so a free body with six zero modes can be
//! factorised); `s = 1e-6 tr(K) / tr(M)` by default.

use super::assembly::{SolidAssembly, SparseSym};
use crate::error::{Error, Result};
use crate::fe::coupling::{rbe2_rows, Master};
use crate::linalg::lanczos::{lowest_eigenpairs, Eigenpairs};
use crate::linalg::sparse::SparseCholesky;
use crate::mesh::Mesh;
use faer::sparse::SymbolicSparseColMat;
use sprs::{CsMat, TriMat};

/// `A + s B` on the union of both patterns.
pub fn shifted(a: &SparseSym, b: &SparseSym, s: f64) -> SparseSym {
    let n = a.n();
    let (ca, ra) = (a.pattern.col_ptr(), a.pattern.row_idx());
    let (cb, rb) = (b.pattern.col_ptr(), b.pattern.row_idx());
    let mut col_ptr = vec![0usize; n + 1];
    let mut row_idx = Vec::with_capacity(ra.len());
    let mut vals = Vec::with_capacity(ra.len());
    for j in 0..n {
        let (mut p, mut q) = (ca[j], cb[j]);
        while p < ca[j + 1] || q < cb[j + 1] {
            let i_a = if p < ca[j + 1] { ra[p] } else { usize::MAX };
            let i_b = if q < cb[j + 1] { rb[q] } else { usize::MAX };
            if i_a == i_b {
                row_idx.push(i_a);
                vals.push(a.values[p] + s * b.values[q]);
                p += 1;
                q += 1;
            } else if i_a < i_b {
                row_idx.push(i_a);
                vals.push(a.values[p]);
                p += 1;
            } else {
                row_idx.push(i_b);
                vals.push(s * b.values[q]);
                q += 1;
            }
        }
        col_ptr[j + 1] = row_idx.len();
    }
    let pattern = SymbolicSparseColMat::new_checked(n, n, col_ptr, None, row_idx);
    SparseSym {
        pattern: std::sync::Arc::new(pattern),
        values: vals,
    }
}

fn trace(a: &SparseSym) -> f64 {
    (0..a.n()).map(|i| a.get(i, i)).sum()
}

/// Lowest `count` eigenpairs of sparse `(K, M)`, robust to rigid-body modes.
pub fn lowest_modes(k: &SparseSym, m: &SparseSym, count: usize) -> Result<Eigenpairs> {
    if count == 0 {
        return Err(Error::param("count", "ask for at least one mode"));
    }
    let s = 1e-6 * trace(k) / trace(m);
    if !(s > 0.0 && s.is_finite()) {
        return Err(Error::Numerical(
            "stiffness or mass trace is not positive".into(),
        ));
    }
    let ks = shifted(k, m, s);
    let chol = SparseCholesky::new(&ks, "K + s M")?;
    let n = k.n();
    // a single-precision factor's refinement can fail: kept and returned after
    let failed = std::sync::Mutex::new(None);
    let pairs = lowest_eigenpairs(
        n,
        count,
        -s,
        |x| {
            let mut y = m.mul_mat(x);
            if let Err(e) = chol.try_solve(&mut y) {
                failed
                    .lock()
                    .unwrap_or_else(|p| p.into_inner())
                    .get_or_insert(e);
            }
            y
        },
        |x, y| m.mul_vec(x, y),
        1e-8,
    );
    if let Some(e) = failed.into_inner().unwrap_or_else(|p| p.into_inner()) {
        return Err(e);
    }
    pairs
}

/// Natural frequencies [Hz] from eigenvalues (negative round-off -> 0).
pub fn to_hz(eigenvalues: &[f64]) -> Vec<f64> {
    eigenvalues
        .iter()
        .map(|l| l.max(0.0).sqrt() / (2.0 * std::f64::consts::PI))
        .collect()
}

fn to_sprs(a: &SparseSym) -> CsMat<f64> {
    CsMat::new_csc(
        (a.n(), a.n()),
        a.pattern.col_ptr().to_vec(),
        a.pattern.row_idx().to_vec(),
        a.values.clone(),
    )
}

/// A square sprs matrix as a [`SparseSym`] (rows sorted per column).
pub fn from_sprs(a: &CsMat<f64>) -> SparseSym {
    let a = if a.is_csc() { a.clone() } else { a.to_csc() };
    let n = a.cols();
    let mut col_ptr = vec![0usize; n + 1];
    let mut row_idx = vec![];
    let mut vals = vec![];
    for (j, col) in a.outer_iterator().enumerate() {
        let mut entries: Vec<(usize, f64)> = col.iter().map(|(i, v)| (i, *v)).collect();
        entries.sort_by_key(|e| e.0);
        for (i, v) in entries {
            row_idx.push(i);
            vals.push(v);
        }
        col_ptr[j + 1] = row_idx.len();
    }
    let pattern = SymbolicSparseColMat::new_checked(a.rows(), n, col_ptr, None, row_idx);
    SparseSym {
        pattern: std::sync::Arc::new(pattern),
        values: vals,
    }
}

/// Column of each mesh DOF in [`rigidly_constrained`]'s DOF order: the DOFs of
/// nodes no master ties keep their node order; tied DOFs get `usize::MAX`.
pub fn constrained_mesh_columns(mesh: &Mesh, masters: &[Master]) -> Vec<usize> {
    let mut tied = vec![false; mesh.nodes.len()];
    for m in masters {
        for &q in &m.nodes {
            tied[q] = true;
        }
    }
    let mut col = vec![usize::MAX; mesh.ndof()];
    let mut c = 0;
    for q in 0..mesh.nodes.len() {
        if !tied[q] {
            for d in 0..3 {
                col[3 * q + d] = c;
                c += 1;
            }
        }
    }
    col
}

/// `(K_c, M_c) = T^T (K, M) T` where each master's slaves follow it rigidly
/// (RBE2) and only the components of master `k` with `free[k][d]` remain as
/// DOFs (the others are fixed to ground). New DOF order: remaining mesh DOFs,
/// then the free master components master by master.
pub fn rigidly_constrained(
    asm: &SolidAssembly,
    mesh: &Mesh,
    masters: &[Master],
    free: &[[bool; 6]],
) -> Result<(SparseSym, SparseSym)> {
    if free.len() != masters.len() {
        return Err(Error::param("free", "one DOF mask per master"));
    }
    let ndof = asm.ndof();
    let mut owner = vec![usize::MAX; mesh.nodes.len()];
    for (k, m) in masters.iter().enumerate() {
        for &n in &m.nodes {
            if owner[n] != usize::MAX {
                return Err(Error::param(
                    format!("master `{}`", m.name),
                    "shares slave nodes with another master",
                ));
            }
            owner[n] = k;
        }
    }
    let col = constrained_mesh_columns(mesh, masters);
    let mut nc = col.iter().filter(|&&c| c != usize::MAX).count();
    let mut offset = vec![];
    for f in free {
        offset.push(nc);
        nc += f.iter().filter(|&&b| b).count();
    }
    let mut t = TriMat::new((ndof, nc));
    for dof in 0..ndof {
        if col[dof] != usize::MAX {
            t.add_triplet(dof, col[dof], 1.0);
        }
    }
    for (k, m) in masters.iter().enumerate() {
        let free_idx: Vec<usize> = (0..6).filter(|&d| free[k][d]).collect();
        let r = rbe2_rows(mesh, m);
        for (s, &n) in m.nodes.iter().enumerate() {
            for d in 0..3 {
                for (c, &fd) in free_idx.iter().enumerate() {
                    let v = r[(3 * s + d, fd)];
                    if v != 0.0 {
                        t.add_triplet(3 * n + d, offset[k] + c, v);
                    }
                }
            }
        }
    }
    let t: CsMat<f64> = t.to_csc();
    let tt: CsMat<f64> = t.transpose_view().to_csc();
    let k = to_sprs(&asm.stiffness);
    let m = to_sprs(&asm.mass);
    let kc: CsMat<f64> = &tt * &(&k * &t);
    let mc: CsMat<f64> = &tt * &(&m * &t);
    Ok((from_sprs(&kc), from_sprs(&mc)))
}
