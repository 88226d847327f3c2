//! Newmark-family time integration (generalised-alpha form).
//!
//! Equation at `t_{n+1}` (Chung & Hulbert 1993, J. Appl. Mech. 60:371):
//!
//! `M a_{n+1-am} + C v_{n+1-af} + K u_{n+1-af} = f(t_{n+1-af})`,  `x_{n+1-a} = (1-a) x_{n+1} + a x_n`,
//!
//! `u_{n+1} = u_n + dt v_n + dt^2 ((1/2 - beta) a_n + beta a_{n+1})`,
//! `v_{n+1} = v_n + dt ((1 - gamma) a_n + gamma a_{n+1})`.
//!
//! Presets: average acceleration (Newmark 1959; seed 004 Eq. 8: beta = 1/4, gamma = 1/2),
//! linear acceleration (1/6, 1/2), HHT-alpha (Hilber, Hughes & Taylor 1977:
//! `af = -alpha`, `gamma = 1/2 - alpha`, `beta = (1 - alpha)^2 / 4`, alpha in [-1/3, 0]),
//! generalised-alpha with spectral radius `rho_inf` (`am = (2 rho - 1)/(rho + 1)`,
//! `af = rho/(rho + 1)`, `gamma = 1/2 - am + af`, `beta = (1 - am + af)^2 / 4`).

use crate::error::{Error, Result};
use crate::linalg::{lu_solve, matvec, Matrix};

/// Parameters of one scheme of the family.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scheme {
    /// Newmark beta.
    pub beta: f64,
    /// Newmark gamma.
    pub gamma: f64,
    /// Inertia weight alpha_m.
    pub alpha_m: f64,
    /// Force weight alpha_f.
    pub alpha_f: f64,
    /// Preset name.
    pub name: &'static str,
}

impl Scheme {
    /// Constant average acceleration (trapezoidal): beta = 1/4, gamma = 1/2. No numerical damping.
    pub fn average_acceleration() -> Self {
        Scheme {
            beta: 0.25,
            gamma: 0.5,
            alpha_m: 0.0,
            alpha_f: 0.0,
            name: "average_acceleration",
        }
    }
    /// Linear acceleration: beta = 1/6, gamma = 1/2 (conditionally stable, dt < 0.55 T_min).
    pub fn linear_acceleration() -> Self {
        Scheme {
            beta: 1.0 / 6.0,
            gamma: 0.5,
            alpha_m: 0.0,
            alpha_f: 0.0,
            name: "linear_acceleration",
        }
    }
    /// HHT-alpha with `alpha` in [-1/3, 0].
    pub fn hht(alpha: f64) -> Result<Self> {
        if !(-1.0 / 3.0..=0.0).contains(&alpha) {
            return Err(Error::param(
                "run.hht_alpha",
                format!("must lie in [-1/3, 0], got {alpha}"),
            ));
        }
        Ok(Scheme {
            beta: (1.0 - alpha).powi(2) / 4.0,
            gamma: 0.5 - alpha,
            alpha_m: 0.0,
            alpha_f: -alpha,
            name: "hht",
        })
    }
    /// Generalised-alpha with spectral radius at infinity `rho` in [0, 1].
    pub fn generalized_alpha(rho: f64) -> Result<Self> {
        if !(0.0..=1.0).contains(&rho) {
            return Err(Error::param(
                "run.rho_infinity",
                format!("must lie in [0, 1], got {rho}"),
            ));
        }
        let am = (2.0 * rho - 1.0) / (rho + 1.0);
        let af = rho / (rho + 1.0);
        let gamma = 0.5 - am + af;
        Ok(Scheme {
            beta: 0.25 * (1.0 - am + af).powi(2),
            gamma,
            alpha_m: am,
            alpha_f: af,
            name: "generalized_alpha",
        })
    }
    /// The Newmark predictors from the state `(u, v, a)` at `t_n`:
    /// `u* = u + dt v + dt^2 (1/2 - beta) a`, `v* = v + dt (1 - gamma) a`
    /// (so that `u_{n+1} = u* + beta dt^2 a_{n+1}`, `v_{n+1} = v* + gamma dt a_{n+1}`).
    /// Every Newmark-family integrator of the crate steps through this and
    /// [`Scheme::correct`].
    #[inline]
    pub fn predict(
        &self,
        dt: f64,
        u: &[f64],
        v: &[f64],
        a: &[f64],
        us: &mut [f64],
        vs: &mut [f64],
    ) {
        let (b, g) = (self.beta, self.gamma);
        for i in 0..u.len() {
            us[i] = u[i] + dt * v[i] + dt * dt * (0.5 - b) * a[i];
            vs[i] = v[i] + dt * (1.0 - g) * a[i];
        }
    }

    /// The Newmark correctors: `u = u* + beta dt^2 a_{n+1}`, `v = v* + gamma dt a_{n+1}`.
    #[inline]
    pub fn correct(
        &self,
        dt: f64,
        us: &[f64],
        vs: &[f64],
        a_new: &[f64],
        u: &mut [f64],
        v: &mut [f64],
    ) {
        let (bdt2, gdt) = (self.beta * dt * dt, self.gamma * dt);
        for i in 0..us.len() {
            u[i] = us[i] + bdt2 * a_new[i];
            v[i] = vs[i] + gdt * a_new[i];
        }
    }

    /// The displacement form of the step for Newton iterations on `u_{n+1}`:
    /// `a_{n+1} = c0 (u_{n+1} - u_n) - c1 v_n - c2 a_n` with `c0 = 1 / (beta dt^2)`,
    /// `c1 = 1 / (beta dt)`, `c2 = 1 / (2 beta) - 1`, and `d v_{n+1} / d u_{n+1} =
    /// gamma dt c0`; returns `(c0, c1, c2, gamma dt c0)`.
    pub fn displacement_form(&self, dt: f64) -> (f64, f64, f64, f64) {
        let b = self.beta;
        let c0 = 1.0 / (b * dt * dt);
        (
            c0,
            1.0 / (b * dt),
            1.0 / (2.0 * b) - 1.0,
            self.gamma * dt * c0,
        )
    }

    /// From a model-file name.
    pub fn from_name(name: &str, hht_alpha: Option<f64>, rho_inf: Option<f64>) -> Result<Self> {
        match name {
            "average_acceleration" => Ok(Self::average_acceleration()),
            "linear_acceleration" => Ok(Self::linear_acceleration()),
            "hht" => Self::hht(hht_alpha.unwrap_or(-0.05)),
            "generalized_alpha" => Self::generalized_alpha(rho_inf.unwrap_or(0.9)),
            o => Err(Error::param(
                "run.integrator",
                format!("unknown `{o}` (average_acceleration, linear_acceleration, hht, generalized_alpha)"),
            )),
        }
    }
}

/// State of a linear system.
#[derive(Debug, Clone)]
pub struct State {
    /// Displacements.
    pub u: Vec<f64>,
    /// Velocities.
    pub v: Vec<f64>,
    /// Accelerations.
    pub a: Vec<f64>,
}

/// Integrate `M a + C v + K u = f(t)` with constant matrices from `(u0, v0)` at t = 0
/// for `steps` steps of `dt` [s]; the initial acceleration solves the equation at t = 0.
/// Calls `observe(step, t, &state)` after every step (and once for the initial state).
/// The effective matrix is factorised once.
pub fn integrate_linear(
    m: &Matrix,
    c: &Matrix,
    k: &Matrix,
    f: impl Fn(f64) -> Vec<f64>,
    u0: Vec<f64>,
    v0: Vec<f64>,
    dt: f64,
    steps: usize,
    scheme: Scheme,
    mut observe: impl FnMut(usize, f64, &State),
) -> Result<State> {
    if !(dt > 0.0 && dt.is_finite()) {
        return Err(Error::param("dt_s", format!("must be positive, got {dt}")));
    }
    let n = m.nrows();
    let Scheme {
        beta,
        gamma,
        alpha_m: am,
        alpha_f: af,
        ..
    } = scheme;
    let f0 = f(0.0);
    let r0: Vec<f64> = {
        let cu = matvec(c, &v0);
        let ku = matvec(k, &u0);
        (0..n).map(|i| f0[i] - cu[i] - ku[i]).collect()
    };
    let a0 = lu_solve(m, &r0);
    let mut s = State {
        u: u0,
        v: v0,
        a: a0,
    };
    observe(0, 0.0, &s);
    let eff = Matrix::from_fn(n, n, |i, j| {
        (1.0 - am) * m[(i, j)] + (1.0 - af) * (gamma * dt * c[(i, j)] + beta * dt * dt * k[(i, j)])
    });
    let lu = eff.partial_piv_lu();
    use faer::linalg::solvers::Solve;
    for step in 1..=steps {
        let t1 = step as f64 * dt;
        let tf = t1 - af * dt;
        let (mut us, mut vs) = (vec![0.0; n], vec![0.0; n]);
        scheme.predict(dt, &s.u, &s.v, &s.a, &mut us, &mut vs);
        let ff = f(tf);
        let ud: Vec<f64> = (0..n).map(|i| (1.0 - af) * us[i] + af * s.u[i]).collect();
        let vd: Vec<f64> = (0..n).map(|i| (1.0 - af) * vs[i] + af * s.v[i]).collect();
        let ku = matvec(k, &ud);
        let cv = matvec(c, &vd);
        let ma = matvec(m, &s.a);
        let rhs = faer::Mat::from_fn(n, 1, |i, _| ff[i] - ku[i] - cv[i] - am * ma[i]);
        let a1 = lu.solve(&rhs);
        for i in 0..n {
            s.a[i] = a1[(i, 0)];
        }
        scheme.correct(dt, &us, &vs, &s.a, &mut s.u, &mut s.v);
        if s.u.iter().any(|x| !x.is_finite()) {
            return Err(Error::Diverged {
                time_s: t1,
                step,
                reason: "non-finite displacement".into(),
            });
        }
        observe(step, t1, &s);
    }
    Ok(s)
}
