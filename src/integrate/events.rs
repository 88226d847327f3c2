//! Event location shared by the integrators of first-order systems with events
//! ([`super::dopri`], [`super::implicit`]).
//!
//! [`EventStepper::advance`] integrates towards `t_end` with a [`StepKernel`] (one step
//! of a given length; its own step-size policy) and stops at `t_end` or at the first
//! located event: a sign change of an event function over an accepted step is bisected
//! on the step length (fresh steps from the step's start) to the kernel's event
//! tolerance, and `(t, y)` is left just past it, so no step straddles it. The event
//! values at the end of an accepted step serve as the start values of the next.

use crate::error::{Error, Result};

/// A first-order system `y' = f(t, y)` with event functions: the sign changes of
/// `events(t, y)` over a step are the events the integrators locate.
pub trait EventSystem {
    /// Number of states.
    fn dim(&self) -> usize;
    /// The leading states under error control (the rest, for example accumulated
    /// energies, ride along).
    fn controlled(&self) -> usize {
        self.dim()
    }
    /// `dy = f(t, y)`.
    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]);
    /// Event function values at `(t, y)`, appended to `out` (cleared by the caller);
    /// their number must not change between calls of one stint.
    fn events(&mut self, t: f64, y: &[f64], out: &mut Vec<f64>);
    /// The Jacobian `df/dy` at `(t, y)` into `jac` (`dim x dim`, zeroed by the
    /// caller), when the system can form it from its structure; `false` (the default)
    /// leaves it to the integrator, which differences `rhs` (`dim` evaluations).
    fn jacobian(&mut self, _t: f64, _y: &[f64], _jac: &mut crate::linalg::Matrix) -> bool {
        false
    }
    /// `Some(m)` when the first `m` states are positions whose derivatives are exactly
    /// the next `m` states (`q' = v`): implicit methods then solve their Newton systems
    /// on the other states only. Default: None.
    fn second_order(&self) -> Option<usize> {
        None
    }
}

/// How an [`EventStepper::advance`] ended.
#[derive(Debug, Clone, PartialEq)]
pub enum StintEnd {
    /// `t_end` reached.
    Reached,
    /// Events located: the state is just past them (within the event tolerance);
    /// the indices of the event functions that changed sign.
    Event(Vec<usize>),
}

/// Counters of a run.
#[derive(Debug, Clone, Default)]
pub struct StepStats {
    /// Accepted steps.
    pub accepted: usize,
    /// Rejected steps.
    pub rejected: usize,
    /// Times of the located events [s].
    pub events_s: Vec<f64>,
    /// Implicit methods: Newton iterations in all.
    pub newton_iterations: usize,
    /// Implicit methods: Jacobians formed.
    pub jacobians: usize,
    /// Implicit methods with `verify_jacobian`: the largest deviation of the system's
    /// own Jacobian from differences of its right-hand side, relative to the largest
    /// entry of its row.
    pub jacobian_deviation: f64,
}

/// One integration method: a step of a given length and the policy for the next.
pub trait StepKernel {
    /// The step to try next [s] (the stepper clips it to `t_end`).
    fn proposed_h(&self) -> f64;
    /// One step of `h` from `(t, y)` into `out`; the error norm (`<= 1`: acceptable;
    /// infinite: the step failed, for example an implicit solve did not converge).
    fn step<S: EventSystem>(
        &mut self,
        sys: &mut S,
        t: f64,
        y: &[f64],
        h: f64,
        out: &mut [f64],
    ) -> Result<f64>;
    /// The step of `h` was rejected with error norm `err`.
    fn rejected(&mut self, _h: f64, _err: f64) {}
    /// The step of `h` was accepted and `(t, y)` moved to its end.
    fn accepted(&mut self, _h: f64, _err: f64) {}
    /// An event was located inside the step of `h` tried first.
    fn after_event(&mut self, _h: f64) {}
    /// `(t, y)` or the system changed under the kernel: drop what it carries over.
    fn restart(&mut self) {}
    /// Events are located to this time [s].
    fn event_tolerance_s(&self) -> f64;
}

/// A kernel with the work arrays of the event location.
pub struct EventStepper<K> {
    /// The method.
    pub kernel: K,
    y1: Vec<f64>,
    ym: Vec<f64>,
    e0: Vec<f64>,
    e1: Vec<f64>,
}

/// Indices of the event functions that changed sign from `e0` to `e1` (or reached 0).
fn sign_changes(e0: &[f64], e1: &[f64]) -> Vec<usize> {
    (0..e0.len().min(e1.len()))
        .filter(|&i| e0[i] * e1[i] < 0.0 || (e0[i] != 0.0 && e1[i] == 0.0))
        .collect()
}

impl<K: StepKernel> EventStepper<K> {
    /// Work arrays for up to `dim` states.
    pub fn with_kernel(kernel: K, dim: usize) -> Self {
        EventStepper {
            kernel,
            y1: vec![0.0; dim],
            ym: vec![0.0; dim],
            e0: Vec::new(),
            e1: Vec::new(),
        }
    }

    /// Integrate `(t, y)` towards `t_end_s`, calling `observe(t, y)` after every
    /// accepted step; see the module doc.
    pub fn advance<S: EventSystem>(
        &mut self,
        sys: &mut S,
        t: &mut f64,
        y: &mut [f64],
        t_end_s: f64,
        stats: &mut StepStats,
        observe: &mut dyn FnMut(f64, &[f64]),
    ) -> Result<StintEnd> {
        let n = y.len();
        if self.y1.len() < n {
            self.y1.resize(n, 0.0);
            self.ym.resize(n, 0.0);
        }
        self.kernel.restart();
        self.e0.clear();
        sys.events(*t, y, &mut self.e0);
        let tiny = 1e-15 * t_end_s.abs().max(1.0);
        while *t < t_end_s {
            if t_end_s - *t < tiny {
                // rounding left a sliver of the stint: it ends here
                *t = t_end_s;
                break;
            }
            let h = self.kernel.proposed_h().min(t_end_s - *t);
            let last = h >= t_end_s - *t;
            if h < tiny {
                // the error control shrank the step to nothing with time left: the
                // state runs away (an overflowing load, a diverging model). Stopping
                // here, not skipping to the end, keeps a truncated run from looking
                // complete.
                return Err(Error::Diverged {
                    time_s: *t,
                    step: stats.accepted,
                    reason: format!(
                        "the step size fell to {h:.3e} s with {:.3e} s left ({} steps rejected)",
                        t_end_s - *t,
                        stats.rejected
                    ),
                });
            }
            let err = self.kernel.step(sys, *t, y, h, &mut self.y1[..n])?;
            if err > 1.0 {
                stats.rejected += 1;
                self.kernel.rejected(h, err);
                continue;
            }
            self.e1.clear();
            sys.events(*t + h, &self.y1[..n], &mut self.e1);
            let mut hit = sign_changes(&self.e0, &self.e1);
            if hit.is_empty() {
                *t = if last { t_end_s } else { *t + h };
                y.copy_from_slice(&self.y1[..n]);
                std::mem::swap(&mut self.e0, &mut self.e1);
                stats.accepted += 1;
                self.kernel.accepted(h, err);
                observe(*t, y);
                continue;
            }
            // bisect; y1 keeps the state at the upper end
            let (mut lo, mut hi) = (0.0, h);
            while hi - lo > self.kernel.event_tolerance_s() {
                let mid = 0.5 * (lo + hi);
                if self
                    .kernel
                    .step(sys, *t, y, mid, &mut self.ym[..n])?
                    .is_infinite()
                {
                    // the kernel failed on a step inside one it took (an implicit
                    // kernel's Newton): keep the bracket found so far (the event lies
                    // in it) and stop refining
                    break;
                }
                self.e1.clear();
                sys.events(*t + mid, &self.ym[..n], &mut self.e1);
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
            y.copy_from_slice(&self.y1[..n]);
            stats.accepted += 1;
            stats.events_s.push(*t);
            self.kernel.after_event(h);
            observe(*t, y);
            return Ok(StintEnd::Event(hit));
        }
        Ok(StintEnd::Reached)
    }
}
