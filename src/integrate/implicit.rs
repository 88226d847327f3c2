//! Implicit trapezoidal rule for any [`EventSystem`], the stiff counterpart of
//! [`Dopri`](super::dopri::Dopri) with the same event handling.
//!
//! One step of `h` solves `y1 = y0 + h/2 (f(t0, y0) + f(t0 + h, y1))` by Newton
//! iterations with the Jacobian `J = df/dy` (`(I - h/2 J) dy = -r`), the system's own
//! where it forms one ([`EventSystem::jacobian`]), else by finite differences,
//! kept across steps while the iterations converge fast. The rule is A-stable and second order; on a mechanical
//! system it is Newmark's average-acceleration scheme in first-order form, so a step
//! may be far longer than the period of the stiffest mode. Steps are `h_s`, shortened
//! to land on `t_end`, to locate events ([`super::events`]), and where Newton fails:
//! a step whose iterations do not converge is rejected and retried at a quarter of its
//! length (down to `min_step_s`); the step doubles back after every accepted one.
//! Newton fails where a force-law kink is crossed back and forth inside one step, for
//! example a tooth contact that rebounds faster than `h_s` (an impact through the
//! backlash): there the steps shrink to the impact's time scale.

use super::events::{EventStepper, EventSystem, StepKernel};
use crate::error::{Error, Result};
use crate::linalg::{Matrix, SmallLu};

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
    /// Newton iterations before the step is rejected.
    pub max_newton: usize,
    /// Shortest step tried after Newton failures [s]; below it the run stops with an
    /// error (default `1e-6 h_s`).
    pub min_step_s: Option<f64>,
    /// Difference `rhs` for the Jacobian even where the system forms it
    /// ([`EventSystem::jacobian`]); default false. The Jacobian only steers Newton: the
    /// step solves the same equations either way (the cross-check of the tests).
    pub finite_difference_jacobian: bool,
    /// Also difference `rhs` wherever the system forms its Jacobian, and record the
    /// largest deviation ([`TrapezoidKernel::jacobian_deviation`]; a check for tests,
    /// it costs a differenced Jacobian each time).
    pub verify_jacobian: bool,
}

impl Default for TrapezoidSettings {
    fn default() -> Self {
        TrapezoidSettings {
            h_s: 1e-4,
            rtol: 1e-10,
            atol: 1e-13,
            event_tolerance_s: 1e-10,
            max_newton: 30,
            min_step_s: None,
            finite_difference_jacobian: false,
            verify_jacobian: false,
        }
    }
}

/// The trapezoidal rule with event location.
pub type Trapezoid = EventStepper<TrapezoidKernel>;

/// The trapezoidal step. The Jacobian is kept from step to step (modified Newton) and
/// taken afresh when the previous step needed more than two iterations, when the
/// iterations slow down, and after a restart (an event or a change of the system).
pub struct TrapezoidKernel {
    /// Settings.
    pub settings: TrapezoidSettings,
    f0: Vec<f64>,
    f1: Vec<f64>,
    yp: Vec<f64>,
    /// Newton's residual and correction.
    dy: Vec<f64>,
    jac: Option<Matrix>,
    /// The iteration matrix's factors for the steps they are for (a few: steps that
    /// land on control samples and output times alternate with the full step), all
    /// for the current Jacobian.
    lu: Vec<(f64, IterationLu)>,
    /// The step to try next [s] (`h_s` unless Newton failed recently).
    h_next: f64,
    /// Newton iterations in all.
    pub newton_iterations: usize,
    /// Jacobians formed.
    pub jacobians: usize,
    /// With `verify_jacobian`: the largest deviation of the system's Jacobian from the
    /// differenced one over the controlled states, relative to its row's largest entry.
    pub jacobian_deviation: f64,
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
        if let Some(h) = settings.min_step_s {
            if !(h > 0.0 && h <= settings.h_s) {
                return Err(Error::param("min_step_s", "must be positive and <= h_s"));
            }
        }
        Ok(EventStepper::with_kernel(
            TrapezoidKernel {
                settings,
                f0: vec![0.0; dim],
                f1: vec![0.0; dim],
                yp: vec![0.0; dim],
                dy: vec![0.0; dim],
                jac: None,
                lu: Vec::new(),
                h_next: settings.h_s,
                newton_iterations: 0,
                jacobians: 0,
                jacobian_deviation: 0.0,
            },
            dim,
        ))
    }
}

impl TrapezoidKernel {
    /// `J = df/dy` at `(t, y)`: the system's own ([`EventSystem::jacobian`]) unless
    /// the settings ask for differences; `fy = f(t, y)` given.
    fn jacobian<S: EventSystem>(
        &mut self,
        sys: &mut S,
        t: f64,
        y: &[f64],
        fy: &[f64],
        yp: &mut [f64],
        fp: &mut [f64],
    ) -> Matrix {
        self.jacobians += 1;
        if !self.settings.finite_difference_jacobian {
            let n = y.len();
            let mut jac = Matrix::zeros(n, n);
            if sys.jacobian(t, y, &mut jac) {
                if self.settings.verify_jacobian {
                    let fd = fd_jacobian(sys, t, y, fy, yp, fp);
                    let c = sys.controlled();
                    for i in 0..c {
                        let scale = (0..n)
                            .map(|j| fd[(i, j)].abs().max(jac[(i, j)].abs()))
                            .fold(0.0, f64::max)
                            .max(1e-300);
                        for j in 0..c {
                            let d = (fd[(i, j)] - jac[(i, j)]).abs() / scale;
                            self.jacobian_deviation = self.jacobian_deviation.max(d);
                        }
                    }
                }
                return jac;
            }
        }
        fd_jacobian(sys, t, y, fy, yp, fp)
    }
}

/// The forward-difference step for a state of value `v`: `1e-7 max(|v|, 1e-6)` (the
/// rule of the differenced Jacobian, shared by systems that difference parts of
/// theirs).
pub fn difference_step(v: f64) -> f64 {
    1e-7 * v.abs().max(1e-6)
}

/// `J = df/dy` at `(t, y)` by forward differences, `fy = f(t, y)` given.
fn fd_jacobian<S: EventSystem>(
    sys: &mut S,
    t: f64,
    y: &[f64],
    fy: &[f64],
    yp: &mut [f64],
    fp: &mut [f64],
) -> Matrix {
    let n = y.len();
    let mut jac = Matrix::zeros(n, n);
    yp.copy_from_slice(y);
    for j in 0..n {
        let d = difference_step(y[j]);
        yp[j] = y[j] + d;
        sys.rhs(t, yp, fp);
        for i in 0..n {
            jac[(i, j)] = (fp[i] - fy[i]) / d;
        }
        yp[j] = y[j];
    }
    jac
}

/// The factorised iteration matrix `I - h/2 J` of one step length.
enum IterationLu {
    /// All states.
    Full(SmallLu),
    /// A second-order system (`q' = v` for the first `m` states, see
    /// [`EventSystem::second_order`]): the Schur complement on the other states,
    /// `Z = I - h/2 J_ww - h^2/4 J_wq S` (`S` picks `v` out of `w`), half the size, an
    /// eighth of the work. With `A [dq; dw] = [r_q; r_w]`: `Z dw = r_w + h/2 J_wq r_q`,
    /// then `dq = r_q + h/2 dv`.
    Schur(SmallLu, usize),
}

/// `I - h/2 J` factorised (on one thread: it is small), by its Schur complement when
/// the system is second order in its first `m` states.
fn iteration_matrix(jac: &Matrix, h: f64, second_order: Option<usize>) -> IterationLu {
    let n = jac.nrows();
    match second_order {
        Some(m) if m > 0 && 2 * m <= n => {
            let r = n - m;
            IterationLu::Schur(
                SmallLu::new(Matrix::from_fn(r, r, |i, j| {
                    let mut v = -0.5 * h * jac[(m + i, m + j)];
                    if j < m {
                        v -= 0.25 * h * h * jac[(m + i, j)];
                    }
                    if i == j {
                        1.0 + v
                    } else {
                        v
                    }
                })),
                m,
            )
        }
        _ => IterationLu::Full(SmallLu::new(Matrix::from_fn(n, n, |i, j| {
            let v = -0.5 * h * jac[(i, j)];
            if i == j {
                1.0 + v
            } else {
                v
            }
        }))),
    }
}

impl IterationLu {
    /// Solve `(I - h/2 J) d = b` in place; `jac` is the Jacobian it was made from.
    fn solve_in_place(&self, jac: &Matrix, h: f64, b: &mut [f64]) {
        match self {
            IterationLu::Full(lu) => lu.solve_in_place(b),
            IterationLu::Schur(lu, m) => {
                let (m, n) = (*m, b.len());
                let (rq, rw) = b.split_at_mut(m);
                for i in 0..n - m {
                    let s: f64 = (0..m).map(|j| jac[(m + i, j)] * rq[j]).sum();
                    rw[i] += 0.5 * h * s;
                }
                lu.solve_in_place(rw);
                for j in 0..m {
                    rq[j] += 0.5 * h * rw[j];
                }
            }
        }
    }
}

impl StepKernel for TrapezoidKernel {
    fn proposed_h(&self) -> f64 {
        self.h_next
    }

    fn step<S: EventSystem>(
        &mut self,
        sys: &mut S,
        t: f64,
        y: &[f64],
        h: f64,
        out: &mut [f64],
    ) -> Result<f64> {
        let n = y.len();
        if self.f0.len() < n {
            self.f0.resize(n, 0.0);
            self.f1.resize(n, 0.0);
            self.yp.resize(n, 0.0);
            self.dy.resize(n, 0.0);
        }
        if self.jac.as_ref().is_some_and(|j| j.nrows() != n) {
            self.jac = None;
        }
        let (mut f0, mut f1, mut yp, mut dy) = (
            std::mem::take(&mut self.f0),
            std::mem::take(&mut self.f1),
            std::mem::take(&mut self.yp),
            std::mem::take(&mut self.dy),
        );
        let work = [&mut f0[..n], &mut f1[..n], &mut yp[..n], &mut dy[..n]];
        let r = self.step_with(sys, t, y, h, out, work);
        (self.f0, self.f1, self.yp, self.dy) = (f0, f1, yp, dy);
        r
    }

    fn rejected(&mut self, h: f64, _err: f64) {
        let h_min = self.settings.min_step_s.unwrap_or(1e-6 * self.settings.h_s);
        self.h_next = (0.25 * h).max(h_min);
    }

    fn accepted(&mut self, _h: f64, _err: f64) {
        self.h_next = (2.0 * self.h_next).min(self.settings.h_s);
    }

    /// A stint starts (after an output time, a control sample, an event or a change of
    /// the system). The Jacobian is kept: a system of another dimension is detected in
    /// `step`, and a stale one shows as slow Newton convergence, which takes a fresh
    /// one (dropping it at every stop made a Jacobian per step for a model with a
    /// controller sampled at the step, and a differenced Jacobian is `dim` right-hand
    /// sides).
    fn restart(&mut self) {}

    fn event_tolerance_s(&self) -> f64 {
        self.settings.event_tolerance_s
    }
}

impl TrapezoidKernel {
    /// [`StepKernel::step`] with its work arrays lent out: `f(t, y)`, `f(t + h, out)`,
    /// a scratch state and Newton's residual.
    fn step_with<S: EventSystem>(
        &mut self,
        sys: &mut S,
        t: f64,
        y: &[f64],
        h: f64,
        out: &mut [f64],
        work: [&mut [f64]; 4],
    ) -> Result<f64> {
        let [f0, f1, yp, dy] = work;
        let n = y.len();
        sys.rhs(t, y, f0);
        if self.jac.is_none() {
            self.jac = Some(self.jacobian(sys, t, y, f0, yp, f1));
            self.lu.clear();
        }
        let mut at = self.lu.iter().position(|(hl, _)| *hl == h);
        if at.is_none() {
            if self.lu.len() >= 3 {
                self.lu.remove(0);
            }
            let so = sys.second_order();
            self.lu
                .push((h, iteration_matrix(self.jac.as_ref().unwrap(), h, so)));
            at = Some(self.lu.len() - 1);
        }
        let mut at = at.unwrap();
        // explicit Euler predictor
        for i in 0..n {
            out[i] = y[i] + h * f0[i];
        }
        let nc = sys.controlled();
        for it in 0..self.settings.max_newton {
            if it >= 3 && it % 3 == 0 {
                // slow convergence (a stale Jacobian, or a kink of the force law inside
                // the step): a fresh Jacobian at the iterate
                sys.rhs(t + h, out, f1);
                let fr = f1.to_vec();
                let jac = self.jacobian(sys, t + h, out, &fr, yp, f1);
                self.lu.clear();
                self.lu
                    .push((h, iteration_matrix(&jac, h, sys.second_order())));
                at = 0;
                self.jac = Some(jac);
            }
            self.newton_iterations += 1;
            let lu = &self.lu[at].1;
            sys.rhs(t + h, out, f1);
            for i in 0..n {
                dy[i] = -(out[i] - y[i] - 0.5 * h * (f0[i] + f1[i]));
            }
            let r0: f64 = dy[..nc].iter().map(|r| r.abs()).fold(0.0, f64::max);
            lu.solve_in_place(self.jac.as_ref().expect("formed above"), h, dy);
            let mut norm: f64 = 0.0;
            for i in 0..nc {
                let sc = self.settings.atol + self.settings.rtol * out[i].abs();
                norm = norm.max(dy[i].abs() / sc);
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
                    out[i] = yp[i] + lam * dy[i];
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
                if it >= 3 {
                    // the next step starts with a fresh Jacobian (after four
                    // iterations: three are common with a kept Jacobian, one to move
                    // and two to confirm, and refreshing then cost more than it saved:
                    // 0.1 s of the mixed model took 4270 Jacobians and 6.4 s with a
                    // refresh after three, 1579 and 4.3 s after four, 5 % more
                    // iterations, the same outputs)
                    self.jac = None;
                }
                return Ok(0.0);
            }
        }
        // not converged: reject (the stepper retries at `rejected`'s shorter step)
        let h_min = self.settings.min_step_s.unwrap_or(1e-6 * self.settings.h_s);
        if h > h_min {
            self.jac = None;
            return Ok(f64::INFINITY);
        }
        Err(Error::Diverged {
            time_s: t,
            step: 0,
            reason: format!(
                "trapezoidal Newton iterations did not converge in {} iterations at h = {h:e} s \
                 (the shortest step allowed)",
                self.settings.max_newton
            ),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_schur_complement_solves_the_full_iteration_system() {
        // a second-order Jacobian: q' = v exactly, the rest dense
        let (m, n) = (5, 13);
        let jac = Matrix::from_fn(n, n, |i, j| {
            if i < m {
                if j == m + i {
                    1.0
                } else {
                    0.0
                }
            } else {
                ((i * 31 + j * 17) % 23) as f64 - 11.0
            }
        });
        let h = 0.05;
        let b: Vec<f64> = (0..n).map(|i| (i as f64 * 0.7).cos()).collect();
        let (mut full, mut schur) = (b.clone(), b.clone());
        iteration_matrix(&jac, h, None).solve_in_place(&jac, h, &mut full);
        let lu = iteration_matrix(&jac, h, Some(m));
        assert!(matches!(lu, IterationLu::Schur(..)));
        lu.solve_in_place(&jac, h, &mut schur);
        let worst = full
            .iter()
            .zip(&schur)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(worst < 1e-12, "{worst}");
        // and the full one solves (I - h/2 J) d = b
        let res = (0..n)
            .map(|i| {
                let ad: f64 = (0..n)
                    .map(|j| (if i == j { 1.0 } else { 0.0 } - 0.5 * h * jac[(i, j)]) * full[j])
                    .sum();
                (ad - b[i]).abs()
            })
            .fold(0.0, f64::max);
        assert!(res < 1e-12, "{res}");
    }
}
