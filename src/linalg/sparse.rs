//! Sparse symmetric matrices and their Cholesky factor (faer's supernodal or
//! simplicial factorisation, symbolic analysis kept so that new values reuse it).

use super::Matrix;
use crate::error::{Error, Result};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMat};
use faer::Side;
use std::sync::{Arc, Mutex};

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

/// A sparse Cholesky factor `A = L L^T` (faer's supernodal/simplicial
/// factorisation; the symbolic analysis is kept).
pub struct SparseCholesky {
    symbolic: Arc<faer::sparse::linalg::cholesky::SymbolicCholesky<usize>>,
    factor: Factor,
    n: usize,
    reused: bool,
}

/// The values of `L`, in the precision chosen ([`Precision`]).
enum Factor {
    F64(Vec<f64>),
    /// Single precision, with the matrix itself for the refinement's residuals.
    F32 {
        values: Vec<f32>,
        a: SparseSym,
    },
}

/// The precision of the values of a Cholesky factor.
///
/// `F32` halves the factor's memory (the 1.5 M-DOF gear body of issue 22 needs about
/// 2.6 G values in `L`: 21 GB in double precision, 10 GB in single). Its solves are
/// refined to double precision: `x += (L L^T)^-1 (b - A x)` with the residual in
/// double precision, which converges while `cond(A) eps_32` is well below 1
/// (Higham, *Accuracy and Stability of Numerical Algorithms*, 2nd ed., section 12.1);
/// a solve that does not reach [`REFINED_RESIDUAL`] in [`REFINEMENT_MAX_STEPS`] steps
/// is an error, not a quiet loss of accuracy.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Precision {
    /// Double precision.
    F64,
    /// Single precision with refinement.
    F32,
}

/// The relative residual `||b - A x|| / ||b||` (per column) a refined single-precision
/// solve must reach.
pub const REFINED_RESIDUAL: f64 = 1e-12;

/// Refinement steps allowed per solve.
pub const REFINEMENT_MAX_STEPS: usize = 40;

/// Above this share of the memory available, a factor is made in single precision
/// ([`Precision::F32`]) by the `auto` choice.
pub const F64_MEMORY_SHARE: f64 = 0.6;

impl Precision {
    /// The precision for a factor of `len_val` values: `GEARFLEX_FACTOR=f64` or `f32`
    /// forces one; otherwise (`auto`) double precision unless its values would take
    /// more than [`F64_MEMORY_SHARE`] of the memory available (`MemAvailable` in
    /// `/proc/meminfo`; double precision where that cannot be read).
    pub fn for_factor(len_val: usize) -> Precision {
        match std::env::var("GEARFLEX_FACTOR").as_deref() {
            Ok("f32") => return Precision::F32,
            Ok("f64") => return Precision::F64,
            _ => {}
        }
        match available_memory_bytes() {
            Some(avail) if 8.0 * len_val as f64 > F64_MEMORY_SHARE * avail => Precision::F32,
            _ => Precision::F64,
        }
    }
}

/// `MemAvailable` of `/proc/meminfo` [bytes].
fn available_memory_bytes() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024.0)
}

/// The numeric factorisation in the precision `T` of `values` (the matrix's values
/// in that precision).
fn numeric_factor<T: faer::traits::RealField + Copy>(
    symbolic: &Symbolic,
    pattern: &Pattern,
    values: &[T],
    what: &str,
) -> Result<Vec<T>> {
    let mut out: Vec<T> = Vec::new();
    out.try_reserve_exact(symbolic.len_val()).map_err(|_| {
        Error::Numerical(format!(
            "{what}: out of memory for a Cholesky factor of {} values",
            symbolic.len_val()
        ))
    })?;
    out.resize(symbolic.len_val(), values[0]);
    let par = faer::get_global_parallelism();
    let scratch = symbolic.factorize_numeric_llt_scratch::<T>(par, Default::default());
    let mut mem = dyn_stack::MemBuffer::try_new(scratch)
        .map_err(|_| Error::Numerical(format!("{what}: out of memory for Cholesky workspace")))?;
    symbolic
        .factorize_numeric_llt::<T>(
            &mut out,
            SparseColMatRef::new(pattern.as_ref(), values),
            Side::Lower,
            Default::default(),
            par,
            dyn_stack::MemStack::new(&mut mem),
            Default::default(),
        )
        .map_err(|_| {
            Error::Numerical(format!(
                "{what}: matrix is not positive definite: the body is not restrained (a rigid-body motion is left free)"
            ))
        })?;
    Ok(out)
}

type Symbolic = faer::sparse::linalg::cholesky::SymbolicCholesky<usize>;

/// Floating-point operations of the numeric factorisation, `sum_j c_j^2` with `c_j`
/// the entries of column `j` of `L` (diagonal included): the multiply-adds of the
/// column updates, George & Liu, *Computer Solution of Large Sparse Positive
/// Definite Systems* (1981), section 2.2. A supernode of width `w` with `r` rows
/// below its diagonal block has `c = w - k + r` in its `k`-th column.
pub fn factor_flops(symbolic: &Symbolic) -> f64 {
    use faer::sparse::linalg::cholesky::SymbolicCholeskyRaw;
    match symbolic.raw() {
        SymbolicCholeskyRaw::Simplicial(s) => s
            .col_ptr()
            .windows(2)
            .map(|w| ((w[1] - w[0]) as f64).powi(2))
            .sum(),
        SymbolicCholeskyRaw::Supernodal(s) => {
            let rows = s.col_ptr_for_row_idx();
            (0..s.n_supernodes())
                .map(|k| {
                    let w = (s.supernode_end()[k] - s.supernode_begin()[k]) as f64;
                    let r = (rows[k + 1] - rows[k]) as f64;
                    // sum over the w columns of (w - i + r)^2, i = 0..w-1
                    (0..w as usize)
                        .map(|i| (w - i as f64 + r).powi(2))
                        .sum::<f64>()
                })
                .sum()
        }
    }
}
type Pattern = faer::sparse::SymbolicSparseColMat<usize>;

/// Structure once, values many: the symbolic analyses (ordering and elimination
/// structure) of the last [`SYMBOLIC_KEPT`] large patterns, reused when a matrix of
/// the same pattern is factorised again with other values (a material or a stiffness
/// changed, the next shift of an eigensolver, the next variant of a sweep on the same
/// mesh). Only patterns of [`crate::linalg::ordering::ND_MIN_DOFS`] unknowns or more are
/// kept: below, the analysis costs little.
static SYMBOLIC_CACHE: Mutex<
    Vec<(
        Arc<Pattern>,
        crate::linalg::ordering::Ordering,
        Arc<Symbolic>,
    )>,
> = Mutex::new(Vec::new());

/// How many symbolic analyses are kept.
pub const SYMBOLIC_KEPT: usize = 2;

fn same_pattern(a: &Pattern, b: &Pattern) -> bool {
    a.nrows() == b.nrows()
        && a.ncols() == b.ncols()
        && a.col_ptr() == b.col_ptr()
        && a.col_nnz() == b.col_nnz()
        && a.row_idx() == b.row_idx()
}

impl SparseCholesky {
    /// Factorise a symmetric positive definite sparse matrix (lower triangle
    /// read), ordered by [`Ordering::Auto`](crate::linalg::ordering::Ordering): METIS
    /// nested dissection for large matrices, faer's approximate minimum degree for
    /// small ones.
    pub fn new(a: &SparseSym, what: &str) -> Result<Self> {
        Self::ordered(a, what, crate::linalg::ordering::Ordering::Auto)
    }

    /// [`Self::new`] with the ordering given.
    pub fn ordered(
        a: &SparseSym,
        what: &str,
        ordering: crate::linalg::ordering::Ordering,
    ) -> Result<Self> {
        Self::with_precision(a, what, ordering, None)
    }

    /// [`Self::ordered`] with the precision given (`None`: [`Precision::for_factor`]).
    pub fn with_precision(
        a: &SparseSym,
        what: &str,
        ordering: crate::linalg::ordering::Ordering,
        precision: Option<Precision>,
    ) -> Result<Self> {
        use crate::linalg::ordering::{nested_dissection, Ordering, ND_MIN_DOFS};
        use faer::sparse::linalg::cholesky::{factorize_symbolic_cholesky, SymmetricOrdering};
        let n = a.n();
        let resolved = ordering.resolve(n);
        let label = if resolved == Ordering::NestedDissection {
            "METIS nested dissection"
        } else {
            "AMD"
        };
        let t0 = std::time::Instant::now();
        let kept = SYMBOLIC_CACHE
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .iter()
            .find(|(p, o, _)| {
                *o == resolved && (Arc::ptr_eq(p, &a.pattern) || same_pattern(p, &a.pattern))
            })
            .map(|(_, _, s)| s.clone());
        let reused = kept.is_some();
        let (symbolic, t_order) = match kept {
            Some(s) => (s, 0.0),
            None => {
                let perm = match resolved {
                    Ordering::NestedDissection => Some(nested_dissection((*a.pattern).as_ref())?),
                    _ => None,
                };
                let t_order = t0.elapsed().as_secs_f64();
                let ord = match &perm {
                    Some((f, i)) => {
                        SymmetricOrdering::Custom(faer::perm::PermRef::new_checked(f, i, n))
                    }
                    None => SymmetricOrdering::Amd,
                };
                let s = Arc::new(
                    factorize_symbolic_cholesky(
                        (*a.pattern).as_ref(),
                        Side::Lower,
                        ord,
                        Default::default(),
                    )
                    .map_err(|e| {
                        Error::Numerical(format!("{what}: symbolic Cholesky failed: {e:?}"))
                    })?,
                );
                if n >= ND_MIN_DOFS {
                    let mut c = SYMBOLIC_CACHE.lock().unwrap_or_else(|p| p.into_inner());
                    c.insert(0, (a.pattern.clone(), resolved, s.clone()));
                    c.truncate(SYMBOLIC_KEPT);
                }
                (s, t_order)
            }
        };
        let t_symbolic = t0.elapsed().as_secs_f64() - t_order;
        let t1 = std::time::Instant::now();
        let precision = precision.unwrap_or_else(|| Precision::for_factor(symbolic.len_val()));
        let factor = match precision {
            Precision::F64 => Factor::F64(numeric_factor(&symbolic, &a.pattern, &a.values, what)?),
            Precision::F32 => {
                let v32: Vec<f32> = a.values.iter().map(|&v| v as f32).collect();
                let values = numeric_factor(&symbolic, &a.pattern, &v32, what)?;
                drop(v32);
                Factor::F32 {
                    values,
                    a: a.clone(),
                }
            }
        };
        if crate::linalg::ordering::timing_enabled() {
            eprintln!(
                "timing: Cholesky of {what}: n {n}, nnz(A lower) {}, nnz(L) {} ({label}{}, {}), {:.3e} flops; ordering {t_order:.3} s, symbolic {:.3} s (AMD inside it when chosen), numeric {:.3} s",
                a.pattern.compute_nnz(),
                symbolic.len_val(),
                if reused { ", symbolic analysis reused" } else { "" },
                match precision {
                    Precision::F64 => "double precision",
                    Precision::F32 => "single precision, solves refined",
                },
                factor_flops(&symbolic),
                t_symbolic,
                t1.elapsed().as_secs_f64()
            );
        }
        Ok(SparseCholesky {
            symbolic,
            factor,
            n,
            reused,
        })
    }

    /// True when the symbolic analysis was taken from an earlier factorisation of
    /// the same pattern.
    pub fn reused_symbolic(&self) -> bool {
        self.reused
    }

    /// Number of values in the factor `L`.
    pub fn factor_len(&self) -> usize {
        self.symbolic.len_val()
    }

    /// The precision of the factor's values.
    pub fn precision(&self) -> Precision {
        match self.factor {
            Factor::F64(_) => Precision::F64,
            Factor::F32 { .. } => Precision::F32,
        }
    }

    /// Multiply-adds of the numeric factorisation ([`factor_flops`]).
    pub fn flops(&self) -> f64 {
        factor_flops(&self.symbolic)
    }

    /// Solve in place for all columns of `b`. A single-precision factor's solve is
    /// refined to [`REFINED_RESIDUAL`] ([`Precision`]); it panics only if that
    /// fails, which [`Self::try_solve`] reports as an error instead.
    pub fn solve(&self, b: &mut Matrix) {
        if let Err(e) = self.try_solve(b) {
            panic!("{e}");
        }
    }

    /// [`Self::solve`], returning the refinement's failure as an error.
    pub fn try_solve(&self, b: &mut Matrix) -> Result<()> {
        let par = faer::get_global_parallelism();
        match &self.factor {
            Factor::F64(values) => {
                let mut mem = dyn_stack::MemBuffer::new(
                    self.symbolic.solve_in_place_scratch::<f64>(b.ncols(), par),
                );
                faer::sparse::linalg::cholesky::LltRef::new(&*self.symbolic, values)
                    .solve_in_place_with_conj(
                        faer::Conj::No,
                        b.as_mut(),
                        par,
                        dyn_stack::MemStack::new(&mut mem),
                    );
                Ok(())
            }
            Factor::F32 { values, a } => {
                let (n, m) = (b.nrows(), b.ncols());
                let mut mem =
                    dyn_stack::MemBuffer::new(self.symbolic.solve_in_place_scratch::<f32>(m, par));
                let llt = faer::sparse::linalg::cholesky::LltRef::new(&*self.symbolic, values);
                let norms: Vec<f64> = (0..m)
                    .map(|c| {
                        b.col(c)
                            .iter()
                            .map(|v| v * v)
                            .sum::<f64>()
                            .sqrt()
                            .max(1e-300)
                    })
                    .collect();
                let mut x = Matrix::zeros(n, m);
                let mut r = b.clone();
                let mut worst = f64::INFINITY;
                for step in 1..=REFINEMENT_MAX_STEPS {
                    let mut d = faer::Mat::<f32>::from_fn(n, m, |i, c| r[(i, c)] as f32);
                    llt.solve_in_place_with_conj(
                        faer::Conj::No,
                        d.as_mut(),
                        par,
                        dyn_stack::MemStack::new(&mut mem),
                    );
                    for c in 0..m {
                        for i in 0..n {
                            x[(i, c)] += d[(i, c)] as f64;
                        }
                    }
                    let ax = a.mul_mat(&x);
                    worst = 0.0;
                    for c in 0..m {
                        let mut rr = 0.0;
                        for i in 0..n {
                            let v = b[(i, c)] - ax[(i, c)];
                            r[(i, c)] = v;
                            rr += v * v;
                        }
                        worst = worst.max(rr.sqrt() / norms[c]);
                    }
                    if !worst.is_finite() {
                        break;
                    }
                    if worst < REFINED_RESIDUAL {
                        if crate::linalg::ordering::timing_enabled() {
                            eprintln!(
                                "timing: single-precision solve of {m} right-hand side(s) refined in {step} step(s) to a relative residual of {worst:.2e}"
                            );
                        }
                        *b = x;
                        return Ok(());
                    }
                }
                Err(Error::Numerical(format!(
                    "single-precision Cholesky: the refinement reached a relative residual of {worst:.3e}, not {REFINED_RESIDUAL:e}, in {REFINEMENT_MAX_STEPS} steps (the matrix is too ill-conditioned for it); set GEARFLEX_FACTOR=f64"
                )))
            }
        }
    }

    /// Solve one vector in place.
    pub fn solve_vec(&self, x: &mut [f64]) {
        if let Err(e) = self.try_solve_vec(x) {
            panic!("{e}");
        }
    }

    /// [`Self::solve_vec`], returning a single-precision refinement's failure.
    pub fn try_solve_vec(&self, x: &mut [f64]) -> Result<()> {
        let mut m = Matrix::from_fn(self.n, 1, |i, _| x[i]);
        self.try_solve(&mut m)?;
        for (i, v) in x.iter_mut().enumerate() {
            *v = m[(i, 0)];
        }
        Ok(())
    }
}
