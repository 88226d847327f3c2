//! Shift-invert block Lanczos for the lowest eigenpairs of `K phi = lambda M phi`
//! with sparse `K`, `M`.
//!
//! The operator `Op = (K - sigma M)^-1 M` (optionally followed by a projector
//! onto a constraint space) is self-adjoint in the `M` inner product; its largest
//! eigenvalues `nu = 1 / (lambda - sigma)` belong to the `lambda` nearest above
//! `sigma`. A block Krylov space `span{X, Op X, Op^2 X, ...}` (block size up to 8,
//! so that multiple eigenvalues such as the six rigid-body modes of a free body
//! or the double modes of an axisymmetric gear are all found) is built with full
//! M-orthogonalisation (classical Gram-Schmidt, twice). Ritz pairs come from the
//! projected matrix `H = V^T M Op V` and are accepted on their explicit residual
//! `||Op y - theta y||_M <= tol max(|theta|, 1e-3 theta_max)` (Parlett, *The
//! Symmetric Eigenvalue Problem*, ch. 13; Golub & Van Loan, section 10.3.6 on
//! the block form); the floor `1e-3 theta_max` stands for the round-off of
//! applying `Op`, which a purely relative test on the highest of many wanted
//! modes can never beat. The space grows to at most `6 count + 10 b + 60`.

use super::Matrix;
use crate::error::{Error, Result};
use faer::Side;

/// Converged eigenpairs: `lambda` [rad^2/s^2] ascending and M-orthonormal vectors.
pub struct Eigenpairs {
    /// Eigenvalues `omega^2` [rad^2/s^2].
    pub eigenvalues: Vec<f64>,
    /// Vectors, one column each, `Phi^T M Phi = I`.
    pub vectors: Matrix,
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Lowest `count` eigenpairs. `op(X)` must return `Op X` column by column
/// (shift-inverted, projected; one multi-RHS solve), `m_mul(x, y)` set `y = M x`;
/// `sigma` is the shift used inside `op`.
pub fn lowest_eigenpairs(
    n: usize,
    count: usize,
    sigma: f64,
    mut op_block: impl FnMut(&Matrix) -> Matrix,
    mut m_mul: impl FnMut(&[f64], &mut [f64]),
    tol: f64,
) -> Result<Eigenpairs> {
    if count == 0 {
        return Ok(Eigenpairs {
            eigenvalues: vec![],
            vectors: Matrix::zeros(n, 0),
        });
    }
    if count >= n {
        return Err(Error::param(
            "mode count",
            format!("{count} modes asked of a problem with {n} DOFs"),
        ));
    }
    let b = count.clamp(1, 8).min(n);
    let max_dim = n.min(6 * count + 10 * b + 60);
    let mut seed = 0x9E37_79B9_7F4A_7C15u64;
    let mut rnd = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    let mut op_cols = |xs: &[Vec<f64>]| -> Vec<Vec<f64>> {
        if xs.is_empty() {
            return vec![];
        }
        let x = Matrix::from_fn(n, xs.len(), |i, j| xs[j][i]);
        let y = op_block(&x);
        (0..xs.len())
            .map(|j| (0..n).map(|i| y[(i, j)]).collect())
            .collect()
    };
    let mut v: Vec<Vec<f64>> = vec![]; // M-orthonormal basis
    let mut mv: Vec<Vec<f64>> = vec![]; // M v
    let mut w: Vec<Vec<f64>> = vec![]; // Op v
    let start: Vec<Vec<f64>> = (0..b).map(|_| (0..n).map(|_| rnd()).collect()).collect();
    let mut block: Vec<Vec<f64>> = op_cols(&start);
    let mut tmp = vec![0.0; n];
    // projected matrix H = V^T M Op V, grown as vectors are added
    let mut hcols: Vec<Vec<f64>> = vec![];
    let mut next_check = (2 * count + 2 * b).min(max_dim);
    loop {
        // orthonormalise the new block against the basis and itself
        let mut accepted: Vec<Vec<f64>> = vec![];
        let mut attempts = 0;
        let mut k = 0;
        while k < block.len() {
            let mut x = std::mem::take(&mut block[k]);
            let norm0 = dot(&x, &x).sqrt();
            for _pass in 0..2 {
                for (vi, mvi) in v.iter().zip(&mv) {
                    let c = dot(&x, mvi);
                    x.iter_mut().zip(vi).for_each(|(a, q)| *a -= c * q);
                }
            }
            m_mul(&x, &mut tmp);
            let nrm = dot(&x, &tmp).max(0.0).sqrt();
            let nrm_e = dot(&x, &x).sqrt();
            if !nrm.is_finite() {
                return Err(Error::Numerical(
                    "Lanczos: non-finite vector (singular shifted matrix?)".into(),
                ));
            }
            if nrm_e <= 1e-10 * norm0 || nrm == 0.0 {
                // deflated direction: replace by a fresh random one in the range of Op
                attempts += 1;
                if attempts > 4 * b || v.len() >= n {
                    k += 1;
                    continue;
                }
                let r: Vec<f64> = (0..n).map(|_| rnd()).collect();
                block[k] = op_cols(&[r]).pop().unwrap();
                continue;
            }
            x.iter_mut().for_each(|a| *a /= nrm);
            tmp.iter_mut().for_each(|a| *a /= nrm);
            v.push(x.clone());
            mv.push(tmp.clone());
            accepted.push(x);
            k += 1;
        }
        let added = accepted.len();
        w.extend(op_cols(&accepted));
        let dim = v.len();
        let exhausted = added == 0 || dim >= max_dim;
        if dim >= next_check || exhausted {
            // Rayleigh-Ritz on H = V^T M Op V
            for j in hcols.len()..dim {
                // column j: H_ij for i <= j (H_ji = mv_j . w_i, symmetrised)
                let col: Vec<f64> = (0..=j)
                    .map(|i| 0.5 * (dot(&mv[i], &w[j]) + dot(&mv[j], &w[i])))
                    .collect();
                hcols.push(col);
            }
            let h = Matrix::from_fn(
                dim,
                dim,
                |i, j| if i <= j { hcols[j][i] } else { hcols[i][j] },
            );
            let evd = h
                .self_adjoint_eigen(Side::Lower)
                .map_err(|e| Error::Numerical(format!("Lanczos projected problem: {e:?}")))?;
            let s = evd.S();
            let u = evd.U();
            let mut idx: Vec<usize> = (0..dim).collect();
            idx.sort_by(|&a, &c| s[c].partial_cmp(&s[a]).unwrap_or(std::cmp::Ordering::Equal));
            let mut ys = Vec::with_capacity(count);
            let theta_max = idx.first().map(|&i| s[i].abs()).unwrap_or(0.0);
            let mut ok = dim >= count;
            if ok {
                for &i in idx.iter().take(count) {
                    let theta = s[i];
                    let mut y = vec![0.0; n];
                    let mut oy = vec![0.0; n];
                    for kk in 0..dim {
                        let c = u[(kk, i)];
                        if c != 0.0 {
                            y.iter_mut().zip(&v[kk]).for_each(|(a, q)| *a += c * q);
                            oy.iter_mut().zip(&w[kk]).for_each(|(a, q)| *a += c * q);
                        }
                    }
                    let r: Vec<f64> = oy.iter().zip(&y).map(|(a, q)| a - theta * q).collect();
                    m_mul(&r, &mut tmp);
                    let res = dot(&r, &tmp).max(0.0).sqrt();
                    // relative to theta, but not below the round-off floor of
                    // applying Op (~ eps ||Op|| = eps theta_max): with many modes
                    // the highest ones have theta << theta_max and would never
                    // pass a purely relative test
                    if !(res <= tol * theta.abs().max(1e-3 * theta_max)) {
                        if std::env::var_os("GEARFLEX_TIMING").is_some() {
                            eprintln!(
                                "lanczos: mode {} of {count} residual {:.2e}",
                                ys.len(),
                                res / theta.abs()
                            );
                        }
                        ok = false;
                        break;
                    }
                    ys.push((theta, y));
                }
            }
            if std::env::var_os("GEARFLEX_TIMING").is_some() {
                eprintln!("lanczos: dim {dim}, converged {ok}");
            }
            if ok {
                let mut pairs: Vec<(f64, Vec<f64>)> =
                    ys.into_iter().map(|(t, y)| (sigma + 1.0 / t, y)).collect();
                pairs.sort_by(|a, c| a.0.partial_cmp(&c.0).unwrap());
                let mut vectors = Matrix::zeros(n, count);
                let mut eigenvalues = Vec::with_capacity(count);
                for (c, (l, y)) in pairs.into_iter().enumerate() {
                    m_mul(&y, &mut tmp);
                    let nn = dot(&y, &tmp).sqrt();
                    for p in 0..n {
                        vectors[(p, c)] = y[p] / nn;
                    }
                    eigenvalues.push(l);
                }
                return Ok(Eigenpairs {
                    eigenvalues,
                    vectors,
                });
            }
            if exhausted {
                return Err(Error::Numerical(format!(
                    "Lanczos did not converge {count} modes in a Krylov space of dimension {dim}; ask for fewer modes"
                )));
            }
            next_check = (dim + (2 * b).max(dim / 5)).min(max_dim);
        }
        // next block: Op applied to the block just added
        block = w[dim - added..].to_vec();
    }
}
