//! Adaptive Dormand-Prince 5(4) for any [`EventSystem`] and for lumped systems
//! ([`crate::train::lumped`]), with
//! event location at the kinks of the mesh force law (teeth meeting or parting on
//! either flank), the explicit counterpart of the implicit Newmark-Newton path.
//!
//! First-order form `y = (q, v)`, `y' = (v, M^-1 (f(t) - C v - K q - g(q, v)))` (`M`
//! factorised once). Dormand & Prince (1980) coefficients; the step is accepted when
//! `max_i |y5_i - y4_i| / (atol + rtol max(|y_n,i|, |y_n+1,i|)) <= 1`, and the next is
//! `h 0.9 err^(-1/5)` (bounded to x0.2..x5). Events: the functions `delta_e(q)` and
//! `delta_e(q) + b_e` of every mesh with backlash; a sign change over an accepted step
//! is located by bisection on the step length (fresh steps from the step's start) to
//! `event_tolerance_s`, and the integration restarts from the event, so no step
//! straddles a kink.

use crate::error::{Error, Result};
use crate::linalg::Matrix;
use crate::train::lumped::LumpedSystem;
use faer::linalg::solvers::Solve;

/// Settings of the adaptive integration.
#[derive(Debug, Clone, Copy)]
pub struct DopriSettings {
    /// Relative tolerance [-].
    pub rtol: f64,
    /// Absolute tolerance [m, rad, m/s, rad/s].
    pub atol: f64,
    /// First step [s].
    pub h_init_s: f64,
    /// Largest step [s].
    pub h_max_s: f64,
    /// Events located to this time [s].
    pub event_tolerance_s: f64,
}

impl Default for DopriSettings {
    fn default() -> Self {
        DopriSettings {
            rtol: 1e-8,
            atol: 1e-12,
            h_init_s: 1e-6,
            h_max_s: 1e-3,
            event_tolerance_s: 1e-10,
        }
    }
}

/// Counters of an adaptive run.
#[derive(Debug, Clone, Default)]
pub struct DopriStats {
    /// Accepted steps.
    pub accepted: usize,
    /// Rejected steps.
    pub rejected: usize,
    /// Times of the located events [s] (a mesh reaching a kink of its force law).
    pub events_s: Vec<f64>,
}

const C: [f64; 7] = [0.0, 0.2, 0.3, 0.8, 8.0 / 9.0, 1.0, 1.0];
const A: [[f64; 6]; 7] = [
    [0.0; 6],
    [0.2, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
    [
        19372.0 / 6561.0,
        -25360.0 / 2187.0,
        64448.0 / 6561.0,
        -212.0 / 729.0,
        0.0,
        0.0,
    ],
    [
        9017.0 / 3168.0,
        -355.0 / 33.0,
        46732.0 / 5247.0,
        49.0 / 176.0,
        -5103.0 / 18656.0,
        0.0,
    ],
    [
        35.0 / 384.0,
        0.0,
        500.0 / 1113.0,
        125.0 / 192.0,
        -2187.0 / 6784.0,
        11.0 / 84.0,
    ],
];
/// Fourth-order weights.
const B4: [f64; 7] = [
    5179.0 / 57600.0,
    0.0,
    7571.0 / 16695.0,
    393.0 / 640.0,
    -92097.0 / 339200.0,
    187.0 / 2100.0,
    1.0 / 40.0,
];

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
}

/// How an [`Dopri::advance`] ended.
#[derive(Debug, Clone, PartialEq)]
pub enum StintEnd {
    /// `t_end` reached.
    Reached,
    /// Events located: the state is just past them (within the event tolerance);
    /// the indices of the event functions that changed sign.
    Event(Vec<usize>),
}

/// Dormand-Prince 5(4) with its work arrays, for any [`EventSystem`].
pub struct Dopri {
    /// Settings.
    pub settings: DopriSettings,
    /// The step the next `advance` starts with [s].
    pub h_s: f64,
    k: Vec<Vec<f64>>,
    yt: Vec<f64>,
    y5: Vec<f64>,
    ym: Vec<f64>,
    e0: Vec<f64>,
    e1: Vec<f64>,
}

impl Dopri {
    /// Work arrays for `dim` states; checks the settings.
    pub fn new(dim: usize, settings: DopriSettings) -> Result<Self> {
        for (v, name) in [
            (settings.rtol, "rtol"),
            (settings.atol, "atol"),
            (settings.h_init_s, "h_init_s"),
            (settings.h_max_s, "h_max_s"),
            (settings.event_tolerance_s, "event_tolerance_s"),
        ] {
            if !(v > 0.0 && v.is_finite()) {
                return Err(Error::param(name, "must be positive"));
            }
        }
        Ok(Dopri {
            settings,
            h_s: settings.h_init_s,
            k: vec![vec![0.0; dim]; 7],
            yt: vec![0.0; dim],
            y5: vec![0.0; dim],
            ym: vec![0.0; dim],
            e0: Vec::new(),
            e1: Vec::new(),
        })
    }

    /// One DP step of `h` from `(t, y)` into `out`; returns the error norm.
    fn step<S: EventSystem>(
        &mut self,
        sys: &mut S,
        t: f64,
        y: &[f64],
        h: f64,
        to_mid: bool,
    ) -> f64 {
        let m = y.len();
        let nc = sys.controlled();
        for st in 0..7 {
            for i in 0..m {
                let mut acc = y[i];
                for j in 0..st {
                    acc += h * A[st][j] * self.k[j][i];
                }
                self.yt[i] = acc;
            }
            let (k, yt) = (&mut self.k[st][..m], &self.yt[..m]);
            sys.rhs(t + C[st] * h, yt, k);
        }
        let out = if to_mid { &mut self.ym } else { &mut self.y5 };
        let mut err: f64 = 0.0;
        for i in 0..m {
            let (mut d5, mut d4) = (0.0, 0.0);
            for st in 0..7 {
                // fifth-order weights: the last row of A (first same as last), 0 for stage 7
                d5 += if st < 6 { A[6][st] } else { 0.0 } * self.k[st][i];
                d4 += B4[st] * self.k[st][i];
            }
            out[i] = y[i] + h * d5;
            if i < nc {
                let sc = self.settings.atol + self.settings.rtol * y[i].abs().max(out[i].abs());
                err = err.max((h * (d5 - d4)).abs() / sc);
            }
        }
        err
    }

    /// Integrate `(t, y)` towards `t_end_s`, calling `observe(t, y)` after every
    /// accepted step. Stops at `t_end_s` or at the first located event: a sign change
    /// of an event function over an accepted step is bisected on the step length
    /// (fresh steps from the step's start) to `event_tolerance_s`, and `(t, y)` is
    /// left just past it, so no step straddles it.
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
            let h = self.h_s.min(t_end_s - *t).min(s.h_max_s);
            let last = h >= t_end_s - *t;
            if h < 1e-15 * t_end_s.abs().max(1.0) {
                *t = t_end_s;
                break;
            }
            let err = self.step(sys, *t, y, h, false);
            if !err.is_finite() {
                return Err(Error::Diverged {
                    time_s: *t,
                    step: stats.accepted,
                    reason: "non-finite state in Dormand-Prince step".into(),
                });
            }
            if err > 1.0 {
                stats.rejected += 1;
                self.h_s = h * (0.9 * err.powf(-0.2)).clamp(0.2, 1.0);
                continue;
            }
            self.e0.clear();
            sys.events(*t, y, &mut self.e0);
            self.e1.clear();
            sys.events(*t + h, &self.y5[..y.len()], &mut self.e1);
            let mut hit = sign_changes(&self.e0, &self.e1);
            let grow = if err > 0.0 {
                (0.9 * err.powf(-0.2)).clamp(0.2, 5.0)
            } else {
                5.0
            };
            if hit.is_empty() {
                *t = if last { t_end_s } else { *t + h };
                y.copy_from_slice(&self.y5[..y.len()]);
                stats.accepted += 1;
                observe(*t, y);
                self.h_s = h * grow;
                continue;
            }
            // bisect; y5 keeps the state at the upper end
            let (mut lo, mut hi) = (0.0, h);
            while hi - lo > s.event_tolerance_s {
                let mid = 0.5 * (lo + hi);
                self.step(sys, *t, y, mid, true);
                self.e1.clear();
                sys.events(*t + mid, &self.ym[..y.len()], &mut self.e1);
                let c = sign_changes(&self.e0, &self.e1);
                if c.is_empty() {
                    lo = mid;
                } else {
                    hi = mid;
                    hit = c;
                    std::mem::swap(&mut self.y5, &mut self.ym);
                }
            }
            *t += hi;
            y.copy_from_slice(&self.y5[..y.len()]);
            stats.accepted += 1;
            stats.events_s.push(*t);
            observe(*t, y);
            self.h_s = h.max(s.h_init_s);
            return Ok(StintEnd::Event(hit));
        }
        Ok(StintEnd::Reached)
    }
}

/// Indices of the event functions that changed sign from `e0` to `e1` (or reached 0).
pub(crate) fn sign_changes(e0: &[f64], e1: &[f64]) -> Vec<usize> {
    (0..e0.len().min(e1.len()))
        .filter(|&i| e0[i] * e1[i] < 0.0 || (e0[i] != 0.0 && e1[i] == 0.0))
        .collect()
}

struct Rhs<'a> {
    sys: &'a LumpedSystem,
    lu: faer::linalg::solvers::PartialPivLu<f64>,
    n: usize,
}

impl EventSystem for Rhs<'_> {
    fn dim(&self) -> usize {
        2 * self.n
    }
    fn rhs(&mut self, t: f64, y: &[f64], out: &mut [f64]) {
        let n = self.n;
        let (q, v) = y.split_at(n);
        let f = self.sys.external_load(t);
        let kq = crate::linalg::matvec(&self.sys.stiffness, q);
        let cv = crate::linalg::matvec(&self.sys.damping, v);
        let g = self.sys.mesh_generalised_force(q, v);
        let rhs = Matrix::from_fn(n, 1, |i, _| f[i] - kq[i] - cv[i] - g[i]);
        let a = self.lu.solve(&rhs);
        out[..n].copy_from_slice(v);
        for i in 0..n {
            out[n + i] = a[(i, 0)];
        }
    }
    /// The functions `delta_e(q)` and `delta_e(q) + b_e` of every mesh with backlash.
    fn events(&mut self, _t: f64, y: &[f64], e: &mut Vec<f64>) {
        let q = &y[..self.n];
        for m in &self.sys.meshes {
            if m.backlash_m > 0.0 {
                let d = m.delta(q);
                e.push(d);
                e.push(d + m.backlash_m);
            }
        }
    }
}

/// Integrate from `(q0, v0)` at `t0_s` to `t_end_s`; `observe(t, q, v)` after every
/// accepted step (and at the start).
pub fn integrate_dopri(
    sys: &LumpedSystem,
    q0: &[f64],
    v0: &[f64],
    t0_s: f64,
    t_end_s: f64,
    settings: &DopriSettings,
    mut observe: impl FnMut(f64, &[f64], &[f64]),
) -> Result<DopriStats> {
    let n = sys.n_dofs();
    if q0.len() != n || v0.len() != n {
        return Err(Error::param(
            "initial state",
            format!("expected {n} values"),
        ));
    }
    if !(t_end_s > t0_s) {
        return Err(Error::param("t_end_s", "must be after t0_s"));
    }
    let mut rhs = Rhs {
        sys,
        lu: sys.mass.partial_piv_lu(),
        n,
    };
    let mut dp = Dopri::new(2 * n, *settings)?;
    dp.h_s = settings.h_init_s.min(t_end_s - t0_s);
    let mut y: Vec<f64> = q0.iter().chain(v0).copied().collect();
    let mut t = t0_s;
    let mut stats = DopriStats::default();
    observe(t, &y[..n], &y[n..]);
    let mut obs = |t: f64, y: &[f64]| observe(t, &y[..n], &y[n..]);
    // the force law itself switches at the kinks: just restart after each event
    while dp.advance(&mut rhs, &mut t, &mut y, t_end_s, &mut stats, &mut obs)? != StintEnd::Reached
    {
    }
    Ok(stats)
}
