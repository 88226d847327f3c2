//! Adaptive Dormand-Prince 5(4) for any [`EventSystem`], with event location (the
//! lumped trains use it through `train::lumped_dopri`, with events at the kinks of
//! the mesh force law: teeth meeting or parting on either flank).
//!
//! Dormand & Prince (1980) coefficients; the step is accepted when
//! `max_i |y5_i - y4_i| / (atol + rtol max(|y_n,i|, |y_n+1,i|)) <= 1`, and the next is
//! `h 0.9 err^(-1/5)` (bounded to x0.2..x5). Events: the system's event functions; a
//! sign change over an accepted step is located by bisection on the step length (fresh
//! steps from the step's start) to `event_tolerance_s`, and the integration restarts
//! from the event, so no step straddles a kink.

use crate::error::{Error, Result};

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

use super::events::{EventStepper, StepKernel};
pub use super::events::{EventSystem, StepStats as DopriStats, StintEnd};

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

/// Dormand-Prince 5(4) for any [`EventSystem`], with event location.
pub type Dopri = EventStepper<DopriKernel>;

/// The Dormand-Prince step and its step-size policy. The seventh stage is evaluated at
/// the step's end (first same as last): after an accepted step it is the next step's
/// first stage, so a step costs six evaluations of `f` while nothing interrupts.
pub struct DopriKernel {
    /// Settings.
    pub settings: DopriSettings,
    /// The step the next try starts with [s].
    pub h_s: f64,
    k: Vec<Vec<f64>>,
    yt: Vec<f64>,
    /// `k[0]` holds `f(t, y)` of the current state.
    first_stage: bool,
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
        Ok(EventStepper::with_kernel(
            DopriKernel {
                settings,
                h_s: settings.h_init_s,
                k: vec![vec![0.0; dim]; 7],
                yt: vec![0.0; dim],
                first_stage: false,
            },
            dim,
        ))
    }
}

impl StepKernel for DopriKernel {
    fn proposed_h(&self) -> f64 {
        self.h_s.min(self.settings.h_max_s)
    }

    fn step<S: EventSystem>(
        &mut self,
        sys: &mut S,
        t: f64,
        y: &[f64],
        h: f64,
        out: &mut [f64],
    ) -> Result<f64> {
        let m = y.len();
        if self.k[0].len() < m {
            for k in &mut self.k {
                k.resize(m, 0.0);
            }
            self.yt.resize(m, 0.0);
            self.first_stage = false;
        }
        if !self.first_stage {
            sys.rhs(t, y, &mut self.k[0][..m]);
            self.first_stage = true;
        }
        let nc = sys.controlled();
        for st in 1..7 {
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
        if !err.is_finite() {
            return Err(Error::Diverged {
                time_s: t,
                step: 0,
                reason: "non-finite state in Dormand-Prince step".into(),
            });
        }
        Ok(err)
    }

    fn rejected(&mut self, h: f64, err: f64) {
        self.h_s = h * (0.9 * err.powf(-0.2)).clamp(0.2, 1.0);
    }

    fn accepted(&mut self, h: f64, err: f64) {
        // the last stage, f at the step's end, is the next step's first
        self.k.swap(0, 6);
        let grow = if err > 0.0 {
            (0.9 * err.powf(-0.2)).clamp(0.2, 5.0)
        } else {
            5.0
        };
        self.h_s = h * grow;
    }

    fn after_event(&mut self, h: f64) {
        self.first_stage = false;
        self.h_s = h.max(self.settings.h_init_s);
    }

    fn restart(&mut self) {
        self.first_stage = false;
    }

    fn event_tolerance_s(&self) -> f64 {
        self.settings.event_tolerance_s
    }
}
