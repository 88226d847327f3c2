//! Shift-invert Lanczos for the lowest eigenpairs of `K phi = lambda M phi`
//! with sparse `K`, `M`.
//!
//! The operator `Op = (K - sigma M)^-1 M` (optionally followed by a projector
//! onto a constraint space) is self-adjoint in the `M` inner product; its largest
//! eigenvalues `nu = 1 / (lambda - sigma)` belong to the `lambda` nearest above
//! `sigma`. Lanczos with full re-orthogonalisation (twice, classical Gram-Schmidt)
//! builds the tridiagonal `T_m`; Ritz pairs are accepted when the residual
//! estimate `|beta_m s_mi| <= tol |theta_i|` (Parlett, *The Symmetric Eigenvalue
//! Problem*, ch. 13). The Krylov space is extended until the wanted count has
//! converged.

use crate::error::{Error, Result};
use crate::linalg::Matrix;
use faer::Side;

/// Converged eigenpairs: `lambda` [rad^2/s^2] ascending and M-orthonormal vectors.
pub struct Eigenpairs {
    /// Eigenvalues `omega^2` [rad^2/s^2].
    pub eigenvalues: Vec<f64>,
    /// Vectors, one column each, `Phi^T M Phi = I`.
    pub vectors: Matrix,
}

/// Lowest `count` eigenpairs. `op(x, y)` must set `y = Op x` (shift-inverted,
/// projected), `m_mul(x, y)` `y = M x`; `sigma` is the shift used inside `op`.
pub fn lowest_eigenpairs(
    n: usize,
    count: usize,
    sigma: f64,
    mut op: impl FnMut(&[f64], &mut [f64]),
    mut m_mul: impl FnMut(&[f64], &mut [f64]),
    tol: f64,
) -> Result<Eigenpairs> {
    if count == 0 {
        return Ok(Eigenpairs { eigenvalues: vec![], vectors: Matrix::zeros(n, 0) });
    }
    if count >= n {
        return Err(Error::param("mode count", format!("{count} modes asked of a problem with {n} DOFs")));
    }
    let max_m = n.min((4 * count + 60).max(2 * count + 40));
    let mut v: Vec<Vec<f64>> = Vec::with_capacity(max_m + 1);
    let mut mv: Vec<Vec<f64>> = Vec::with_capacity(max_m + 1);
    let mut alpha: Vec<f64> = vec![];
    let mut beta: Vec<f64> = vec![];
    // deterministic start vector in the range of Op
    let mut seed = 0x9E37_79B9_7F4A_7C15u64;
    let mut rnd = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    let x0: Vec<f64> = (0..n).map(|_| rnd()).collect();
    let mut w = vec![0.0; n];
    op(&x0, &mut w);
    let mut tmp = vec![0.0; n];
    let mnorm = |x: &[f64], mx: &[f64]| x.iter().zip(mx).map(|(a, b)| a * b).sum::<f64>();
    let mut check_at = (2 * count + 10).min(max_m);
    loop {
        // normalise w into v_j (after re-orthogonalisation)
        for _pass in 0..2 {
            for (vi, mvi) in v.iter().zip(&mv) {
                let c = mnorm(&w, mvi);
                w.iter_mut().zip(vi).for_each(|(a, b)| *a -= c * b);
            }
        }
        m_mul(&w, &mut tmp);
        let b = mnorm(&w, &tmp).max(0.0).sqrt();
        if !b.is_finite() {
            return Err(Error::Numerical("Lanczos: non-finite vector (singular shifted matrix?)".into()));
        }
        let scale = alpha.iter().fold(0.0f64, |a, x| a.max(x.abs())).max(1e-300);
        if !v.is_empty() {
            beta.push(b);
        }
        if b <= 1e-13 * scale || (v.is_empty() && b == 0.0) {
            // invariant subspace: restart with a fresh random vector
            if v.len() >= n {
                break;
            }
            let x: Vec<f64> = (0..n).map(|_| rnd()).collect();
            op(&x, &mut w);
            if let Some(last) = beta.last_mut() {
                *last = 0.0;
            }
            // re-orthogonalise and normalise in the next pass; avoid infinite loop
            for _pass in 0..2 {
                for (vi, mvi) in v.iter().zip(&mv) {
                    let c = mnorm(&w, mvi);
                    w.iter_mut().zip(vi).for_each(|(a, b)| *a -= c * b);
                }
            }
            m_mul(&w, &mut tmp);
            let b2 = mnorm(&w, &tmp).max(0.0).sqrt();
            if b2 <= 1e-13 * scale {
                break;
            }
            w.iter_mut().for_each(|a| *a /= b2);
            tmp.iter_mut().for_each(|a| *a /= b2);
        } else {
            w.iter_mut().for_each(|a| *a /= b);
            tmp.iter_mut().for_each(|a| *a /= b);
        }
        v.push(w.clone());
        mv.push(tmp.clone());
        // next Krylov vector
        let j = v.len() - 1;
        op(&v[j], &mut w);
        let a = mnorm(&w, &mv[j]);
        alpha.push(a);
        let m = v.len();
        if m >= check_at || m >= max_m {
            // Ritz values of T_m
            let mut t = Matrix::zeros(m, m);
            for i in 0..m {
                t[(i, i)] = alpha[i];
                if i + 1 < m {
                    t[(i, i + 1)] = beta[i];
                    t[(i + 1, i)] = beta[i];
                }
            }
            // residual norm of the next vector: (w - a v_j - b v_{j-1}) after orthogonalisation
            let mut r = w.clone();
            for _pass in 0..2 {
                for (vi, mvi) in v.iter().zip(&mv) {
                    let c = mnorm(&r, mvi);
                    r.iter_mut().zip(vi).for_each(|(x, y)| *x -= c * y);
                }
            }
            let mut mr = vec![0.0; n];
            m_mul(&r, &mut mr);
            let bm = mnorm(&r, &mr).max(0.0).sqrt();
            let evd = t.self_adjoint_eigen(Side::Lower).map_err(|e| Error::Numerical(format!("Lanczos tridiagonal: {e:?}")))?;
            let s = evd.S();
            let u = evd.U();
            // largest theta first
            let mut idx: Vec<usize> = (0..m).collect();
            idx.sort_by(|&a, &b| s[b].partial_cmp(&s[a]).unwrap_or(std::cmp::Ordering::Equal));
            let converged = idx.iter().take(count).all(|&i| (bm * u[(m - 1, i)]).abs() <= tol * s[i].abs());
            if (converged && m >= count) || m >= max_m {
                if !converged {
                    return Err(Error::Numerical(format!(
                        "Lanczos did not converge {count} modes in {m} steps; ask for fewer modes"
                    )));
                }
                let mut vectors = Matrix::zeros(n, count);
                let mut eigenvalues = Vec::with_capacity(count);
                for (c, &i) in idx.iter().take(count).enumerate() {
                    eigenvalues.push(sigma + 1.0 / s[i]);
                    for (k, vk) in v.iter().enumerate() {
                        let coef = u[(k, i)];
                        for p in 0..n {
                            vectors[(p, c)] += coef * vk[p];
                        }
                    }
                    // M-normalise
                    let col: Vec<f64> = (0..n).map(|p| vectors[(p, c)]).collect();
                    m_mul(&col, &mut tmp);
                    let nn = mnorm(&col, &tmp).sqrt();
                    for p in 0..n {
                        vectors[(p, c)] /= nn;
                    }
                }
                // ascending lambda
                let mut order: Vec<usize> = (0..count).collect();
                order.sort_by(|&a, &b| eigenvalues[a].partial_cmp(&eigenvalues[b]).unwrap());
                let ev: Vec<f64> = order.iter().map(|&i| eigenvalues[i]).collect();
                let vecs = Matrix::from_fn(n, count, |p, c| vectors[(p, order[c])]);
                return Ok(Eigenpairs { eigenvalues: ev, vectors: vecs });
            }
            check_at = (m + 10).min(max_m);
        }
        // three-term recurrence part (full re-orthogonalisation does the rest)
        let j = v.len() - 1;
        w.iter_mut().zip(&v[j]).for_each(|(x, y)| *x -= a * y);
    }
    Err(Error::Numerical("Lanczos: Krylov space exhausted before convergence".into()))
}
