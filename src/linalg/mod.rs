//! Linear algebra over faer, at the bottom of the data flow (it knows no model type).
//!
//! - this file: the dense problems of a reduced gear system, the generalised
//!   symmetric eigenproblem `K phi = omega^2 M phi` and LU solves (assembled gear
//!   systems have tens to a few hundred DOFs, where dense factorisations are fastest);
//! - [`sparse`]: symmetric sparse matrices and their Cholesky factor (FE bodies);
//! - [`lanczos`]: the lowest eigenpairs of large sparse pencils (shift-invert Lanczos).

pub mod lanczos;
pub mod ordering;
pub mod sparse;

use crate::error::{Error, Result};
use faer::linalg::solvers::Solve;
use faer::{Mat, Side};

/// Dense column-major matrix type used across the crate.
pub type Matrix = Mat<f64>;

/// Result of [`generalized_eigen`]: eigenvalues `lambda_i = omega_i^2` [rad^2/s^2],
/// ascending, and M-orthonormal eigenvectors as columns (`Phi^T M Phi = I`).
pub struct ModalBasis {
    /// `omega_i^2` [rad^2/s^2], ascending.
    pub eigenvalues: Vec<f64>,
    /// Mass-normalised mode shapes, one column per mode.
    pub shapes: Matrix,
}

impl ModalBasis {
    /// Natural frequencies [Hz]; negative round-off eigenvalues are reported as 0.
    pub fn frequencies_hz(&self) -> Vec<f64> {
        self.eigenvalues
            .iter()
            .map(|&l| l.max(0.0).sqrt() / (2.0 * std::f64::consts::PI))
            .collect()
    }
}

/// Solve `K phi = lambda M phi` for symmetric `K` and symmetric positive definite `M`.
///
/// Method: `M = L L^T` (Cholesky), `A = L^{-1} K L^{-T}`, `A v = lambda v`, `phi = L^{-T} v`.
pub fn generalized_eigen(k: &Matrix, m: &Matrix) -> Result<ModalBasis> {
    let n = k.nrows();
    if n == 0 {
        return Ok(ModalBasis {
            eigenvalues: vec![],
            shapes: Matrix::zeros(0, 0),
        });
    }
    let llt = m.llt(Side::Lower).map_err(|_| {
        Error::Numerical("mass matrix is not positive definite (a DOF without mass?)".into())
    })?;
    let l = llt.L().to_owned();
    // A = L^{-1} K L^{-T}
    let mut x = k.clone();
    l.solve_lower_triangular_in_place(x.as_mut());
    let mut a = x.transpose().to_owned();
    l.solve_lower_triangular_in_place(a.as_mut());
    // symmetrise against round-off
    let a = Matrix::from_fn(n, n, |i, j| 0.5 * (a[(i, j)] + a[(j, i)]));
    let evd = a
        .self_adjoint_eigen(Side::Lower)
        .map_err(|e| Error::Numerical(format!("eigen-solver failed: {e:?}")))?;
    let s = evd.S();
    let eigenvalues: Vec<f64> = (0..n).map(|i| s[i]).collect();
    let mut shapes = evd.U().to_owned();
    l.transpose()
        .solve_upper_triangular_in_place(shapes.as_mut());
    Ok(ModalBasis {
        eigenvalues,
        shapes,
    })
}

/// Solve `A x = b` by LU with partial pivoting (used by the naive reference integrator
/// and static solves).
pub fn lu_solve(a: &Matrix, b: &[f64]) -> Vec<f64> {
    let lu = a.partial_piv_lu();
    let rhs = Mat::from_fn(b.len(), 1, |i, _| b[i]);
    let x = lu.solve(&rhs);
    (0..b.len()).map(|i| x[(i, 0)]).collect()
}

/// A dense LU factorisation with partial pivoting (`P A = L U`), computed and applied
/// on one thread: for the small iteration matrices of the time integrators (tens to a
/// few hundred states), where faer's global thread pool costs more than it saves and
/// would compete with the threads of a parallel sweep.
pub struct SmallLu {
    lu: Matrix,
    /// `P` as transpositions applied in order: swap entries `i` and `swaps[i]`.
    swaps: Vec<usize>,
}

impl SmallLu {
    /// Factorise the square matrix `a` (taken over).
    pub fn new(mut a: Matrix) -> Self {
        use faer::dyn_stack::{MemBuffer, MemStack};
        use faer::linalg::lu::partial_pivoting::factor;
        let n = a.nrows();
        let mut fwd = vec![0usize; n];
        let mut bwd = vec![0usize; n];
        let par = faer::Par::Seq;
        let mut buf = MemBuffer::new(factor::lu_in_place_scratch::<usize, f64>(
            n,
            n,
            par,
            Default::default(),
        ));
        factor::lu_in_place(
            a.as_mut(),
            &mut fwd,
            &mut bwd,
            par,
            MemStack::new(&mut buf),
            Default::default(),
        );
        // row i of P A is row fwd[i] of A; as transpositions (LAPACK's ipiv), so that
        // a solve permutes in place
        let mut at: Vec<usize> = (0..n).collect(); // where row r of A sits now
        let mut row: Vec<usize> = (0..n).collect(); // which row of A sits at i
        let mut swaps = vec![0usize; n];
        for i in 0..n {
            let j = at[fwd[i]];
            swaps[i] = j;
            row.swap(i, j);
            at[row[i]] = i;
            at[row[j]] = j;
        }
        SmallLu { lu: a, swaps }
    }

    /// Solve `A x = b` in place (`b` becomes `x`): `x = U^-1 L^-1 P b`, by plain
    /// column-oriented substitutions on the stored factors. faer's solver was the
    /// first version; for the 4-40-state iteration matrices of the time integrators
    /// its scratch allocation and dispatch cost more than the arithmetic (perf on
    /// `tests/identify.rs`: 15 % of the run in allocation, SIMD dispatch and
    /// triangular solves).
    pub fn solve_in_place(&self, b: &mut [f64]) {
        let n = self.lu.nrows();
        for (i, &j) in self.swaps.iter().enumerate() {
            b.swap(i, j);
        }
        // L (unit lower) forward, by columns
        for j in 0..n {
            let xj = b[j];
            if xj != 0.0 {
                let col = &self.lu.col_as_slice(j)[j + 1..];
                for (x, l) in b[j + 1..].iter_mut().zip(col) {
                    *x -= l * xj;
                }
            }
        }
        // U backward, by columns
        for j in (0..n).rev() {
            let col = self.lu.col_as_slice(j);
            let xj = b[j] / col[j];
            b[j] = xj;
            if xj != 0.0 {
                for (x, u) in b[..j].iter_mut().zip(&col[..j]) {
                    *x -= u * xj;
                }
            }
        }
    }
}

/// `y = A x`.
pub fn matvec(a: &Matrix, x: &[f64]) -> Vec<f64> {
    let mut y = vec![0.0; a.nrows()];
    for j in 0..a.ncols() {
        let xj = x[j];
        if xj != 0.0 {
            let col = a.col(j);
            for i in 0..a.nrows() {
                y[i] += col[i] * xj;
            }
        }
    }
    y
}

/// The nonzeros of a dense matrix by row, for repeated products with a sparse
/// matrix (banded lumped systems).
#[derive(Debug, Clone)]
pub struct SparseRows {
    rows: Vec<Vec<(usize, f64)>>,
}

impl SparseRows {
    /// The nonzeros of `a`.
    pub fn from_dense(a: &Matrix) -> Self {
        SparseRows {
            rows: (0..a.nrows())
                .map(|i| {
                    (0..a.ncols())
                        .filter(|&j| a[(i, j)] != 0.0)
                        .map(|j| (j, a[(i, j)]))
                        .collect()
                })
                .collect(),
        }
    }

    /// `y = A x`.
    pub fn mul(&self, x: &[f64]) -> Vec<f64> {
        self.rows
            .iter()
            .map(|r| r.iter().map(|&(j, v)| v * x[j]).sum())
            .collect()
    }
}

/// `y = A^T x`.
pub fn matvec_t(a: &Matrix, x: &[f64]) -> Vec<f64> {
    (0..a.ncols())
        .map(|j| {
            let col = a.col(j);
            (0..a.nrows()).map(|i| col[i] * x[i]).sum()
        })
        .collect()
}

/// `T^T A T`: the one place where a transformation is applied to a matrix
/// (seed 004, Eq. 3: `M_i = T^T M_s T`, `K_i = T^T K_s T`).
pub fn congruence(t: &Matrix, a: &Matrix) -> Matrix {
    t.transpose() * (a * t)
}

/// Dot product.
pub fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

#[cfg(test)]
mod tests {
    #[test]
    fn small_lu_solves_like_the_threaded_one() {
        let n = 40;
        let a = super::Matrix::from_fn(n, n, |i, j| {
            if i == j {
                3.0 + i as f64
            } else {
                ((i * 7 + j * 3) % 11) as f64 / 11.0 - 0.5
            }
        });
        let b: Vec<f64> = (0..n).map(|i| (i as f64).sin()).collect();
        let mut x = b.clone();
        super::SmallLu::new(a.clone()).solve_in_place(&mut x);
        // residual of A x = b
        let ax = super::matvec(&a, &x);
        let worst = ax
            .iter()
            .zip(&b)
            .map(|(p, q)| (p - q).abs())
            .fold(0.0, f64::max);
        assert!(worst < 1e-12, "{worst}");
    }

    #[test]
    fn small_lu_pivots() {
        // zero diagonal: no factorisation without row exchanges; the solution is known
        let a = super::Matrix::from_fn(4, 4, |i, j| match (i, j) {
            (0, 1) | (1, 0) => 2.0,
            (2, 3) => 1.0,
            (3, 2) => -4.0,
            (0, 3) => 0.5,
            (1, 2) => 1.5,
            _ => 0.0,
        });
        let x_true = [1.0, -2.0, 3.0, 0.25];
        let mut b = super::matvec(&a, &x_true);
        super::SmallLu::new(a).solve_in_place(&mut b);
        for (p, q) in b.iter().zip(&x_true) {
            assert!((p - q).abs() < 1e-14, "{b:?}");
        }
    }

    use super::*;

    #[test]
    fn sparse_rows_multiply_like_the_dense_matrix() {
        let a = Matrix::from_fn(5, 5, |i, j| {
            if (i as i64 - j as i64).abs() <= 1 {
                (1 + i + 2 * j) as f64
            } else {
                0.0
            }
        });
        let x = [1.0, -2.0, 0.5, 3.0, -1.5];
        let (d, s) = (matvec(&a, &x), SparseRows::from_dense(&a).mul(&x));
        assert!(d.iter().zip(&s).all(|(p, q)| (p - q).abs() < 1e-14));
    }
}
