//! Lumped trains on adaptive Dormand-Prince 5(4) ([`crate::integrate::dopri`]), the
//! explicit counterpart of the implicit Newmark-Newton path of [`super::lumped`].
//!
//! First-order form `y = (q, v)`, `y' = (v, M^-1 (f(t) - C v - K q - g(q, v)))` (`M`
//! factorised once). Events: the functions `delta_e(q)` and `delta_e(q) + b_e` of every
//! mesh with backlash, so that no step straddles a kink of the mesh force law.

use super::lumped::LumpedSystem;
use crate::error::{Error, Result};
use crate::integrate::dopri::{Dopri, DopriSettings, DopriStats};
use crate::integrate::events::{EventSystem, StintEnd};
use crate::linalg::Matrix;
use faer::linalg::solvers::Solve;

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
    dp.kernel.h_s = settings.h_init_s.min(t_end_s - t0_s);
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
