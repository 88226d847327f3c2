//! Implicit trapezoidal rule for any [`EventSystem`], the stiff counterpart of
//! [`Dopri`](super::dopri::Dopri) with the same event handling.
//!
//! One step of `h` solves `y1 = y0 + h/2 (f(t0, y0) + f(t0 + h, y1))` by Newton
//! iterations with the finite-difference Jacobian `J = df/dy` at the step's start
//! (`(I - h/2 J) dy = -r`). The rule is A-stable and second order; on a mechanical
//! system it is Newmark's average-acceleration scheme in first-order form, so a step
//! may be far longer than the period of the stiffest mode. Steps are fixed (`h_s`),
//! shortened only to land on `t_end` and to locate events: a sign change of an event
//! function over a step is bisected on the step length (fresh steps from the step's
//! start) to `event_tolerance_s`, and `(t, y)` is left just past it.

use super::dopri::{sign_changes, DopriStats, EventSystem, StintEnd};
use crate::error::{Error, Result};
use crate::linalg::Matrix;
use faer::linalg::solvers::Solve;

/// Settings of the trapezoidal rule.
#[derive(Debug, Clone, Copy)]
pub struct TrapezoidSettings {
    /// Step [s].
    pub h_s: f64,
    /// Newton converged when `max |dy_i| / (atol + rtol |y_i|) <= 1`.
    pub rtol: f64,
    /// Absolute Newton tolerance [state units].
    pub atol: f64,
    /// Events located to this time [s].
    pub event_tolerance_s: f64,
    /// Newton iterations before the step is declared divergent.
    pub max_newton: usize,
}

impl Default for TrapezoidSettings {
    fn default() -> Self {
        TrapezoidSettings {
            h_s: 1e-4,
            rtol: 1e-10,
            atol: 1e-13,
            event_tolerance_s: 1e-10,
            max_newton: 30,
        }
    }
}

/// The trapezoidal rule with its work arrays.
pub struct Trapezoid {
    /// Settings.
    pub settings: TrapezoidSettings,
    f0: Vec<f64>,
    f1: Vec<f64>,
    y1: Vec<f64>,
    ym: Vec<f64>,
    yp: Vec<f64>,
    e0: Vec<f64>,
    e1: Vec<f64>,
}

impl Trapezoid {
    /// Work arrays for `dim` states; checks the settings.
    pub fn new(dim: usize, settings: TrapezoidSettings) -> Result<Self> {
        for (v, name) in [
            (settings.h_s, "h_s"),
            (settings.rtol, "rtol"),
            (settings.atol, "atol"),
            (settings.event_tolerance_s, "event_tolerance_s"),
        ] {
            if !(v > 0.0 && v.is_finite()) {
                return Err(Error::param(name, "must be positive"));
            }
        }
        Ok(Trapezoid {
            settings,
            f0: vec![0.0; dim],
            f1: vec![0.0; dim],
            y1: vec![0.0; dim],
            ym: vec![0.0; dim],
            yp: vec![0.0; dim],
            e0: Vec::new(),
            e1: Vec::new(),
        })
    }

    /// One step of `h` from `(t, y)` into `y1` (or `ym` when `to_mid`).
    fn step<S: EventSystem>(
        &mut self,
        sys: &mut S,
        t: f64,
        y: &[f64],
        h: f64,
        to_mid: bool,
    ) -> Result<()> {
        let n = y.len();
        let (f0, f1, yp) = (&mut self.f0[..n], &mut self.f1[..n], &mut self.yp[..n]);
        sys.rhs(t, y, f0);
        // Jacobian by forward differences at the step's start
        let mut jac = Matrix::zeros(n, n);
        yp.copy_from_slice(y);
        for j in 0..n {
            let d = 1e-7 * y[j].abs().max(1e-6);
            yp[j] = y[j] + d;
            sys.rhs(t, yp, f1);
            for i in 0..n {
                jac[(i, j)] = (f1[i] - f0[i]) / d;
            }
            yp[j] = y[j];
        }
        let iter_matrix = |jac: &Matrix| {
            Matrix::from_fn(n, n, |i, j| {
                if i == j {
                    1.0 - 0.5 * h * jac[(i, j)]
                } else {
                    -0.5 * h * jac[(i, j)]
                }
            })
            .partial_piv_lu()
        };
        let mut lu = iter_matrix(&jac);
        // explicit Euler predictor
        let out = if to_mid {
            &mut self.ym[..n]
        } else {
            &mut self.y1[..n]
        };
        for i in 0..n {
            out[i] = y[i] + h * f0[i];
        }
        let nc = sys.controlled();
        for it in 0..self.settings.max_newton {
            if it > 0 && it % 4 == 0 {
                // slow convergence (a kink of the force law inside the step): a fresh
                // Jacobian at the iterate
                yp.copy_from_slice(out);
                sys.rhs(t + h, out, f1);
                let fr = f1.to_vec();
                for j in 0..n {
                    let d = 1e-7 * out[j].abs().max(1e-6);
                    yp[j] = out[j] + d;
                    sys.rhs(t + h, yp, f1);
                    for i in 0..n {
                        jac[(i, j)] = (f1[i] - fr[i]) / d;
                    }
                    yp[j] = out[j];
                }
                lu = iter_matrix(&jac);
            }
            sys.rhs(t + h, out, f1);
            let r = Matrix::from_fn(n, 1, |i, _| -(out[i] - y[i] - 0.5 * h * (f0[i] + f1[i])));
            let r0: f64 = (0..nc).map(|i| r[(i, 0)].abs()).fold(0.0, f64::max);
            let dy = lu.solve(&r);
            let mut norm: f64 = 0.0;
            for i in 0..nc {
                let sc = self.settings.atol + self.settings.rtol * out[i].abs();
                norm = norm.max(dy[(i, 0)].abs() / sc);
            }
            if !norm.is_finite() {
                break;
            }
            // backtracking on the residual: Newton on a piecewise-smooth force law can
            // cycle across a kink; halve the step until the residual drops
            yp.copy_from_slice(out);
            let mut lam = 1.0;
            for _ in 0..12 {
                for i in 0..n {
                    out[i] = yp[i] + lam * dy[(i, 0)];
                }
                if norm <= 1.0 {
                    break;
                }
                sys.rhs(t + h, out, f1);
                let r1: f64 = (0..nc)
                    .map(|i| (out[i] - y[i] - 0.5 * h * (f0[i] + f1[i])).abs())
                    .fold(0.0, f64::max);
                if r1 < r0 {
                    break;
                }
                lam *= 0.5;
            }
            if norm <= 1.0 {
                return Ok(());
            }
        }
        Err(Error::Diverged {
            time_s: t,
            step: 0,
            reason: format!(
                "trapezoidal Newton iterations did not converge in {} iterations at h = {h:e} s",
                self.settings.max_newton
            ),
        })
    }

    /// Integrate `(t, y)` towards `t_end_s` (see the module doc); `observe(t, y)` after
    /// every step.
    pub fn advance<S: EventSystem>(
        &mut self,
        sys: &mut S,
        t: &mut f64,
        y: &mut [f64],
        t_end_s: f64,
        stats: &mut DopriStats,
        observe: &mut dyn FnMut(f64, &[f64]),
    ) -> Result<StintEnd> {
        let s = self.settings;
        while *t < t_end_s {
            let last = s.h_s >= t_end_s - *t;
            let h = s.h_s.min(t_end_s - *t);
            if h < 1e-15 * t_end_s.abs().max(1.0) {
                *t = t_end_s;
                break;
            }
            self.step(sys, *t, y, h, false)?;
            self.e0.clear();
            sys.events(*t, y, &mut self.e0);
            self.e1.clear();
            sys.events(*t + h, &self.y1[..y.len()], &mut self.e1);
            let mut hit = sign_changes(&self.e0, &self.e1);
            if hit.is_empty() {
                *t = if last { t_end_s } else { *t + h };
                y.copy_from_slice(&self.y1[..y.len()]);
                stats.accepted += 1;
                observe(*t, y);
                continue;
            }
            let (mut lo, mut hi) = (0.0, h);
            while hi - lo > s.event_tolerance_s {
                let mid = 0.5 * (lo + hi);
                self.step(sys, *t, y, mid, true)?;
                self.e1.clear();
                sys.events(*t + mid, &self.ym[..y.len()], &mut self.e1);
                let c = sign_changes(&self.e0, &self.e1);
                if c.is_empty() {
                    lo = mid;
                } else {
                    hi = mid;
                    hit = c;
                    std::mem::swap(&mut self.y1, &mut self.ym);
                }
            }
            *t += hi;
            y.copy_from_slice(&self.y1[..y.len()]);
            stats.accepted += 1;
            stats.events_s.push(*t);
            observe(*t, y);
            return Ok(StintEnd::Event(hit));
        }
        Ok(StintEnd::Reached)
    }
}
