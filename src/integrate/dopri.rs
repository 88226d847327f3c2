//! Adaptive Dormand-Prince 5(4) for lumped systems ([`crate::train::lumped`]), with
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

struct Rhs<'a> {
    sys: &'a LumpedSystem,
    lu: faer::linalg::solvers::PartialPivLu<f64>,
    n: usize,
}

impl Rhs<'_> {
    fn eval(&self, t: f64, y: &[f64], out: &mut [f64]) {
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

    /// One DP step of `h` from `(t, y)`: the fifth-order solution and the error norm.
    fn step(&self, t: f64, y: &[f64], h: f64, s: &DopriSettings) -> (Vec<f64>, f64) {
        let m = y.len();
        let mut k = vec![vec![0.0; m]; 7];
        let mut yt = vec![0.0; m];
        for st in 0..7 {
            for i in 0..m {
                let mut acc = y[i];
                for j in 0..st {
                    acc += h * A[st][j] * k[j][i];
                }
                yt[i] = acc;
            }
            self.eval(t + C[st] * h, &yt, &mut k[st]);
        }
        let mut y5 = y.to_vec();
        let mut err: f64 = 0.0;
        for i in 0..m {
            let (mut d5, mut d4) = (0.0, 0.0);
            for st in 0..7 {
                // fifth-order weights: the last row of A (first same as last), 0 for stage 7
                d5 += if st < 6 { A[6][st] } else { 0.0 } * k[st][i];
                d4 += B4[st] * k[st][i];
            }
            y5[i] += h * d5;
            let sc = s.atol + s.rtol * y[i].abs().max(y5[i].abs());
            err = err.max((h * (d5 - d4)).abs() / sc);
        }
        (y5, err)
    }
}

fn event_values(sys: &LumpedSystem, q: &[f64]) -> Vec<f64> {
    let mut e = Vec::new();
    for m in &sys.meshes {
        if m.backlash_m > 0.0 {
            let d = m.delta(q);
            e.push(d);
            e.push(d + m.backlash_m);
        }
    }
    e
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
    for (v, name) in [
        (settings.rtol, "rtol"),
        (settings.atol, "atol"),
        (settings.h_init_s, "h_init_s"),
        (settings.h_max_s, "h_max_s"),
    ] {
        if !(v > 0.0 && v.is_finite()) {
            return Err(Error::param(name, "must be positive"));
        }
    }
    if !(t_end_s > t0_s) {
        return Err(Error::param("t_end_s", "must be after t0_s"));
    }
    let rhs = Rhs {
        sys,
        lu: sys.mass.partial_piv_lu(),
        n,
    };
    let mut y: Vec<f64> = q0.iter().chain(v0).copied().collect();
    let mut t = t0_s;
    let mut h = settings.h_init_s.min(t_end_s - t0_s);
    let mut stats = DopriStats::default();
    observe(t, &y[..n], &y[n..]);
    while t < t_end_s {
        h = h.min(t_end_s - t).min(settings.h_max_s);
        if h < 1e-15 * t_end_s.abs().max(1.0) {
            break;
        }
        let (y1, err) = rhs.step(t, &y, h, settings);
        if !err.is_finite() {
            return Err(Error::Diverged {
                time_s: t,
                step: stats.accepted,
                reason: "non-finite state in Dormand-Prince step".into(),
            });
        }
        if err > 1.0 {
            stats.rejected += 1;
            h *= (0.9 * err.powf(-0.2)).clamp(0.2, 1.0);
            continue;
        }
        // an event inside the step: bisect the step length, restart from the event
        let e0 = event_values(sys, &y[..n]);
        let e1 = event_values(sys, &y1[..n]);
        let crossing = e0.iter().zip(&e1).any(|(a, b)| a * b < 0.0);
        let (y_new, h_taken) = if crossing {
            let (mut lo, mut hi) = (0.0, h);
            let mut y_hi = y1.clone();
            while hi - lo > settings.event_tolerance_s {
                let mid = 0.5 * (lo + hi);
                let (ym, _) = rhs.step(t, &y, mid, settings);
                let em = event_values(sys, &ym[..n]);
                if e0.iter().zip(&em).any(|(a, b)| a * b < 0.0) {
                    hi = mid;
                    y_hi = ym;
                } else {
                    lo = mid;
                }
            }
            stats.events_s.push(t + hi);
            (y_hi, hi)
        } else {
            (y1, h)
        };
        t += h_taken;
        y = y_new;
        stats.accepted += 1;
        observe(t, &y[..n], &y[n..]);
        let grow = if err > 0.0 {
            (0.9 * err.powf(-0.2)).clamp(0.2, 5.0)
        } else {
            5.0
        };
        h = if crossing {
            h.max(settings.h_init_s)
        } else {
            h * grow
        };
    }
    Ok(stats)
}
