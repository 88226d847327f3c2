//! Calibration: parameters fitted to measured channels with clarabel.
//!
//! - [`bounded_lsq`]: equation-error fits, `min |A x - b|^2` with `lo <= x <= hi`, as
//!   the QP `min 1/2 x' (A'A) x - (A'b)' x` (clarabel, nonnegative cones for the
//!   bounds).
//! - [`levenberg_marquardt`]: output-error fits, `min 1/2 |r(p)|^2` over bounded `p`,
//!   where `r` is the scaled difference of a simulation and the data. Each step is the
//!   trust-region subproblem
//!   `min 1/2 d' J'J d + (J'r)' d` subject to `lo - p <= d <= hi - p` and
//!   `|D d|_2 <= Delta` (a second-order cone), solved by clarabel; `J` by forward
//!   differences (the parameters' simulations in parallel), `D = diag(sqrt(J'J))`
//!   (More's scaling). The radius follows the ratio of the actual to the predicted
//!   reduction (quartered below 0.25, doubled above 0.75 when the step reached it).
//! - The parameter covariance `s^2 (J'J)^-1`, `s^2 = |r|^2 / (N - n)`, at the optimum
//!   (the usual linearised estimate; it assumes independent residuals of one
//!   variance, which the caller makes plausible by scaling each channel).

use crate::error::{Error, Result};
use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSolver, IPSolver, NonnegativeConeT, SecondOrderConeT, SolverStatus,
    SupportedConeT,
};
use rayon::prelude::*;

/// A dense matrix in column-major order for clarabel (`rows x cols`).
fn csc_dense(rows: usize, cols: usize, at: impl Fn(usize, usize) -> f64) -> CscMatrix<f64> {
    let mut colptr = vec![0usize];
    let mut rowval = Vec::new();
    let mut nzval = Vec::new();
    for j in 0..cols {
        for i in 0..rows {
            let v = at(i, j);
            if v != 0.0 {
                rowval.push(i);
                nzval.push(v);
            }
        }
        colptr.push(rowval.len());
    }
    CscMatrix::new(rows, cols, colptr, rowval, nzval)
}

/// Solve `min 1/2 x' H x + g' x` subject to `lo <= x <= hi` and, if given,
/// `|D x| <= radius` (`d` the diagonal of `D`). `H` dense symmetric (row-major n x n).
pub fn box_trust_qp(
    h: &[f64],
    g: &[f64],
    lo: &[f64],
    hi: &[f64],
    trust: Option<(&[f64], f64)>,
) -> Result<Vec<f64>> {
    let n = g.len();
    let p = csc_dense(n, n, |i, j| if i <= j { h[i * n + j] } else { 0.0 });
    // A x + s = b: x + s = hi (s >= 0), -x + s = -lo, then the cone (radius, D x)
    let mut rows: Vec<(Vec<(usize, f64)>, f64)> = Vec::new();
    let mut cones: Vec<SupportedConeT<f64>> = Vec::new();
    let mut n_box = 0;
    for i in 0..n {
        if hi[i].is_finite() {
            rows.push((vec![(i, 1.0)], hi[i]));
            n_box += 1;
        }
        if lo[i].is_finite() {
            rows.push((vec![(i, -1.0)], -lo[i]));
            n_box += 1;
        }
    }
    if n_box > 0 {
        cones.push(NonnegativeConeT(n_box));
    }
    if let Some((d, radius)) = trust {
        rows.push((vec![], radius));
        for i in 0..n {
            rows.push((vec![(i, -d[i])], 0.0));
        }
        cones.push(SecondOrderConeT(n + 1));
    }
    let m = rows.len();
    let a = csc_dense(m, n, |r, j| {
        rows[r]
            .0
            .iter()
            .find(|(c, _)| *c == j)
            .map_or(0.0, |(_, v)| *v)
    });
    let b: Vec<f64> = rows.iter().map(|r| r.1).collect();
    let settings = DefaultSettings {
        verbose: false,
        ..DefaultSettings::default()
    };
    let mut solver = DefaultSolver::new(&p, g, &a, &b, &cones, settings)
        .map_err(|e| Error::param("calibration QP", format!("clarabel refused it: {e}")))?;
    solver.solve();
    match solver.solution.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => Ok(solver.solution.x.clone()),
        s => Err(Error::param(
            "calibration QP",
            format!("clarabel ended with {s:?} (bounds inconsistent?)"),
        )),
    }
}

/// Bounded linear least squares `min |A x - b|^2`, `lo <= x <= hi` (`a` row-major,
/// `b.len()` rows); infinite bounds are dropped.
pub fn bounded_lsq(a: &[f64], b: &[f64], lo: &[f64], hi: &[f64]) -> Result<Vec<f64>> {
    let n = lo.len();
    let m = b.len();
    if a.len() != m * n || hi.len() != n {
        return Err(Error::param(
            "bounded_lsq",
            format!(
                "A has {} values for {m} rows x {n} columns, bounds {} / {}",
                a.len(),
                lo.len(),
                hi.len()
            ),
        ));
    }
    let (h, g) = normal_equations(a, b, m, n);
    box_trust_qp(&h, &g.iter().map(|v| -v).collect::<Vec<_>>(), lo, hi, None)
}

/// `(A'A, A'b)` of a row-major `m x n` matrix.
fn normal_equations(a: &[f64], b: &[f64], m: usize, n: usize) -> (Vec<f64>, Vec<f64>) {
    let mut h = vec![0.0; n * n];
    let mut g = vec![0.0; n];
    for r in 0..m {
        let row = &a[r * n..(r + 1) * n];
        for i in 0..n {
            g[i] += row[i] * b[r];
            for j in i..n {
                h[i * n + j] += row[i] * row[j];
            }
        }
    }
    for i in 0..n {
        for j in 0..i {
            h[i * n + j] = h[j * n + i];
        }
    }
    (h, g)
}

/// Settings of [`levenberg_marquardt`].
#[derive(Debug, Clone, Copy)]
pub struct LmSettings {
    /// Iterations (each one Jacobian) at most.
    pub max_iterations: usize,
    /// Stop when the relative cost reduction of an accepted step is below this.
    pub cost_tolerance: f64,
    /// Forward-difference step, relative to `max(|p|, typical)`.
    pub fd_relative: f64,
}

impl Default for LmSettings {
    fn default() -> Self {
        LmSettings {
            max_iterations: 20,
            cost_tolerance: 1e-6,
            fd_relative: 1e-6,
        }
    }
}

/// A fitted parameter set.
#[derive(Debug, Clone)]
pub struct Fit {
    /// Parameters at the optimum.
    pub p: Vec<f64>,
    /// `1/2 |r|^2` at the start and at the optimum.
    pub cost_start: f64,
    /// See `cost_start`.
    pub cost: f64,
    /// Number of residuals.
    pub n_residuals: usize,
    /// Standard deviation of each parameter (linearised, `s^2 (J'J)^-1`); `inf` where
    /// `J'J` is singular (the data do not determine it).
    pub sd: Vec<f64>,
    /// Residual simulations run.
    pub evaluations: usize,
    /// Accepted steps.
    pub iterations: usize,
}

/// Fit `p` (within `lo..hi`, typical magnitudes `typical` for the difference steps)
/// to `min 1/2 |r(p)|^2` by trust-region Levenberg-Marquardt steps (see the module
/// doc). `r` must return the same number of residuals for every `p`.
pub fn levenberg_marquardt<F>(
    r: F,
    p0: &[f64],
    lo: &[f64],
    hi: &[f64],
    typical: &[f64],
    settings: &LmSettings,
) -> Result<Fit>
where
    F: Fn(&[f64]) -> Result<Vec<f64>> + Sync,
{
    let n = p0.len();
    for i in 0..n {
        if !(lo[i] <= p0[i] && p0[i] <= hi[i]) {
            return Err(Error::param(
                format!("parameter {i}"),
                format!("start {} outside its bounds [{}, {}]", p0[i], lo[i], hi[i]),
            ));
        }
    }
    let cost_of = |v: &[f64]| 0.5 * v.iter().map(|x| x * x).sum::<f64>();
    let mut p = p0.to_vec();
    let mut res = r(&p)?;
    let m = res.len();
    let mut cost = cost_of(&res);
    let cost_start = cost;
    let mut evaluations = 1;
    let mut iterations = 0;
    let mut radius: Option<f64> = None;
    let mut jac = vec![0.0; m * n];
    let mut fresh = false;
    for _ in 0..settings.max_iterations {
        fd_jacobian(&r, &p, &res, hi, typical, settings.fd_relative, &mut jac)?;
        evaluations += n;
        fresh = true;
        let (h, g) = normal_equations(&jac, &res, m, n);
        let d: Vec<f64> = (0..n).map(|i| h[i * n + i].sqrt().max(1e-300)).collect();
        let rad = *radius.get_or_insert_with(|| {
            // start: the Gauss-Newton step's scaled length, within the bounds
            let gn = box_trust_qp(
                &h,
                &g,
                &(0..n).map(|i| lo[i] - p[i]).collect::<Vec<_>>(),
                &(0..n).map(|i| hi[i] - p[i]).collect::<Vec<_>>(),
                None,
            )
            .unwrap_or_else(|_| vec![0.0; n]);
            let len = (0..n).map(|i| (d[i] * gn[i]).powi(2)).sum::<f64>().sqrt();
            len.max(1e-12)
        });
        let mut rad = rad;
        let mut improved = false;
        for _ in 0..12 {
            let dlo: Vec<f64> = (0..n).map(|i| lo[i] - p[i]).collect();
            let dhi: Vec<f64> = (0..n).map(|i| hi[i] - p[i]).collect();
            // a subproblem clarabel cannot solve counts as a failed step
            let Ok(step) = box_trust_qp(&h, &g, &dlo, &dhi, Some((&d, rad))) else {
                rad *= 0.25;
                continue;
            };
            // predicted reduction of the linear model
            let mut pred = 0.0;
            for i in 0..n {
                pred -= g[i] * step[i];
                for j in 0..n {
                    pred -= 0.5 * step[i] * h[i * n + j] * step[j];
                }
            }
            let q: Vec<f64> = (0..n)
                .map(|i| (p[i] + step[i]).clamp(lo[i], hi[i]))
                .collect();
            let trial = r(&q);
            evaluations += 1;
            let (rho, new_res) = match trial {
                Ok(v) if v.len() == m && v.iter().all(|x| x.is_finite()) => {
                    let c = cost_of(&v);
                    ((cost - c) / pred.max(1e-300), Some((v, c)))
                }
                _ => (-1.0, None),
            };
            let len = (0..n).map(|i| (d[i] * step[i]).powi(2)).sum::<f64>().sqrt();
            if rho < 0.25 {
                rad = 0.25 * len.max(1e-3 * rad);
            } else if rho > 0.75 && len > 0.9 * rad {
                rad *= 2.0;
            }
            if rho > 1e-4 {
                let (v, c) = new_res.unwrap();
                let rel = (cost - c) / cost.max(1e-300);
                p = q;
                res = v;
                cost = c;
                iterations += 1;
                improved = rel > settings.cost_tolerance;
                fresh = false;
                break;
            }
        }
        radius = Some(rad);
        if !improved {
            break;
        }
    }
    if !fresh {
        // the covariance needs J at the optimum
        fd_jacobian(&r, &p, &res, hi, typical, settings.fd_relative, &mut jac)?;
        evaluations += n;
    }
    let (h, _) = normal_equations(&jac, &res, m, n);
    let s2 = 2.0 * cost / (m.saturating_sub(n)).max(1) as f64;
    let sd = covariance_diagonal(&h, n)
        .into_iter()
        .map(|c| (s2 * c).sqrt())
        .collect();
    Ok(Fit {
        p,
        cost_start,
        cost,
        n_residuals: m,
        sd,
        evaluations,
        iterations,
    })
}

/// Forward-difference Jacobian of `r` at `p` (`res = r(p)`) into `jac` (row-major,
/// `res.len() x p.len()`): one evaluation per parameter, in parallel; the step is
/// `fd_relative max(|p_j|, typical_j)`, taken downwards where it would pass `hi`.
fn fd_jacobian<F>(
    r: &F,
    p: &[f64],
    res: &[f64],
    hi: &[f64],
    typical: &[f64],
    fd_relative: f64,
    jac: &mut [f64],
) -> Result<()>
where
    F: Fn(&[f64]) -> Result<Vec<f64>> + Sync,
{
    let (m, n) = (res.len(), p.len());
    let cols: Vec<Result<(Vec<f64>, f64)>> = (0..n)
        .into_par_iter()
        .map(|j| {
            let mut h = fd_relative * p[j].abs().max(typical[j]);
            if p[j] + h > hi[j] {
                h = -h;
            }
            let mut q = p.to_vec();
            q[j] += h;
            // where the model fails on one side, the difference is taken on the other
            match r(&q) {
                Ok(v) => Ok((v, h)),
                Err(e) => {
                    q[j] = p[j] - h;
                    r(&q).map(|v| (v, -h)).map_err(|_| e)
                }
            }
        })
        .collect();
    for (j, c) in cols.into_iter().enumerate() {
        let (rj, h) = c?;
        if rj.len() != m {
            return Err(Error::param(
                "calibration",
                format!("residual length changed from {m} to {}", rj.len()),
            ));
        }
        for i in 0..m {
            jac[i * n + j] = (rj[i] - res[i]) / h;
        }
    }
    Ok(())
}

/// Diagonal of `H^-1` (`inf` where `H` is singular), by faer's full-pivoting LU.
fn covariance_diagonal(h: &[f64], n: usize) -> Vec<f64> {
    use faer::linalg::solvers::Solve;
    let hm = crate::linalg::Matrix::from_fn(n, n, |i, j| h[i * n + j]);
    let scale: Vec<f64> = (0..n)
        .map(|i| hm[(i, i)].abs().sqrt().max(1e-300))
        .collect();
    // equilibrate, then judge singularity by the equilibrated pivots
    let he = crate::linalg::Matrix::from_fn(n, n, |i, j| hm[(i, j)] / (scale[i] * scale[j]));
    let lu = he.full_piv_lu();
    let inv = lu.solve(crate::linalg::Matrix::identity(n, n));
    (0..n)
        .map(|i| {
            let v = inv[(i, i)] / (scale[i] * scale[i]);
            if v.is_finite() && v >= 0.0 && inv[(i, i)] < 1e12 {
                v
            } else {
                f64::INFINITY
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_badly_scaled_trust_region_qp_is_solved() {
        // H = S A S, g = S b with S = diag(1e6, 1e-4): the minimiser is
        // x = -S^-1 A^-1 b, 1e10 apart in size; with a trust radius the step in the
        // scaled variables lies on the circle |S x| = r
        let (s1, s2) = (1e6, 1e-4);
        let a = [2.0, 0.5, 0.5, 1.0];
        let b = [1.0, -2.0];
        let h = [
            a[0] * s1 * s1,
            a[1] * s1 * s2,
            a[2] * s1 * s2,
            a[3] * s2 * s2,
        ];
        let g = [b[0] * s1, b[1] * s2];
        let det = a[0] * a[3] - a[1] * a[2];
        let y = [
            -(a[3] * b[0] - a[1] * b[1]) / det,
            -(-a[2] * b[0] + a[0] * b[1]) / det,
        ];
        let inf = [f64::INFINITY; 2];
        let x = box_trust_qp(&h, &g, &[-1e30, -1e30], &inf, None).unwrap();
        assert!((x[0] * s1 / y[0] - 1.0).abs() < 1e-6, "{x:?}");
        assert!((x[1] * s2 / y[1] - 1.0).abs() < 1e-6, "{x:?}");
        let r = 0.5 * (y[0].hypot(y[1]));
        let x = box_trust_qp(&h, &g, &[-1e30, -1e30], &inf, Some((&[s1, s2], r))).unwrap();
        assert!(
            ((x[0] * s1).hypot(x[1] * s2) / r - 1.0).abs() < 1e-6,
            "{x:?}"
        );
    }

    #[test]
    fn bounded_lsq_matches_the_unconstrained_solution_and_clips() {
        // y = 2 + 3 x sampled exactly: the fit returns (2, 3); with hi = 2.5 on the
        // slope the optimum moves to the bound, and the intercept to the mean
        // residual's fix: b = mean(y - 2.5 x)
        let xs: Vec<f64> = (0..20).map(|i| i as f64 * 0.1).collect();
        let a: Vec<f64> = xs.iter().flat_map(|x| [1.0, *x]).collect();
        let b: Vec<f64> = xs.iter().map(|x| 2.0 + 3.0 * x).collect();
        let inf = f64::INFINITY;
        let x = bounded_lsq(&a, &b, &[-inf, -inf], &[inf, inf]).unwrap();
        assert!(
            (x[0] - 2.0).abs() < 1e-6 && (x[1] - 3.0).abs() < 1e-6,
            "{x:?}"
        );
        let x = bounded_lsq(&a, &b, &[-inf, -inf], &[inf, 2.5]).unwrap();
        let mean: f64 = xs.iter().map(|x| 0.5 * x).sum::<f64>() / 20.0;
        assert!((x[1] - 2.5).abs() < 1e-6, "{x:?}");
        assert!((x[0] - (2.0 + mean)).abs() < 1e-6, "{x:?}");
    }

    #[test]
    fn levenberg_marquardt_fits_a_decay_and_its_uncertainty() {
        // y = a exp(-k t) with a = 2, k = 3 plus a fixed +-0.01 pattern: the fit
        // recovers (a, k) to the noise from a start far off, and the linearised sd
        // is finite, positive and small
        let t: Vec<f64> = (0..200).map(|i| i as f64 * 0.01).collect();
        let noise = |i: usize, s: usize| {
            if (i * 7 + s * 3) % 5 < 2 {
                0.01
            } else {
                -0.0066
            }
        };
        let fit_with = |s: usize| {
            let y: Vec<f64> = t
                .iter()
                .enumerate()
                .map(|(i, t)| 2.0 * (-3.0 * t).exp() + noise(i, s))
                .collect();
            levenberg_marquardt(
                |p: &[f64]| {
                    Ok(t.iter()
                        .zip(&y)
                        .map(|(t, y)| p[0] * (-p[1] * t).exp() - y)
                        .collect())
                },
                &[1.0, 1.0],
                &[0.0, 0.0],
                &[10.0, 10.0],
                &[1.0, 1.0],
                &LmSettings::default(),
            )
            .unwrap()
        };
        let f = fit_with(0);
        assert!(
            (f.p[0] - 2.0).abs() < 0.02 && (f.p[1] - 3.0).abs() < 0.05,
            "{f:?}"
        );
        assert!(f.cost < 1e-3 * f.cost_start);
        assert!(
            f.sd.iter().all(|s| s.is_finite() && *s > 0.0 && *s < 0.1),
            "{f:?}"
        );
    }

    #[test]
    fn levenberg_marquardt_stops_at_a_bound() {
        // the optimum k = 3 lies above hi = 2: the fit ends on the bound
        let t: Vec<f64> = (0..50).map(|i| i as f64 * 0.02).collect();
        let f = levenberg_marquardt(
            |p: &[f64]| {
                Ok(t.iter()
                    .map(|t| (-p[0] * t).exp() - (-3.0 * t).exp())
                    .collect())
            },
            &[0.5],
            &[0.0],
            &[2.0],
            &[1.0],
            &LmSettings::default(),
        )
        .unwrap();
        assert!((f.p[0] - 2.0).abs() < 1e-6, "{f:?}");
    }
}
