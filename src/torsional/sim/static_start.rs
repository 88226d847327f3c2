//! `start = "static"`: the run starts in equilibrium with its loads at `t = 0`.
//!
//! With the speeds as given (`initial_speed_rad_s`, projected onto the constraints),
//! the angles `q` of the current lock state and the held torque `tau_d` of every PI
//! drive are found so that every acceleration vanishes:
//!
//! `qdd(q, tau) = (T^T M T)^-1 T^T f(0, theta_0 + T q, omega_0; tau) = 0`,
//!
//! `f` the generalised forces of the shafts, meshes (the one force law, backlash and
//! stiffness at the start position included), ground dampers, frictions, loads and
//! drives. A speed source holds the load through its servo spring, so its twist is
//! part of `q`; a PI drive's torque is an unknown, and its integral is preset so that
//! its first sample gives that torque: `I_0 = (tau - kp e_0) / ki - e_0 h_s` with
//! `e_0 = omega_ref(0) - omega(0)` (the sample adds `e_0 h_s` before it applies
//! `T = kp e + ki I`, [`crate::torsional::speed_pi::SpeedPi::update`]).
//!
//! The equations are solved by Gauss-Newton with a forward-difference Jacobian and
//! column-scaled, slightly regularised normal equations: a free rigid-body motion
//! (which no spring resists) then takes no step, so the angles keep the gauge of
//! the given start angles. A load that nothing holds (no drive, no ground spring)
//! leaves an acceleration no angle can remove; that is refused by name.

use super::super::drive::Drive;
use super::hybrid::Hybrid;
use crate::error::{Error, Result};
use crate::integrate::dopri::EventSystem;
use crate::linalg::{lu_solve, Matrix};

/// Gauss-Newton iterations at most (a piecewise-linear force law takes a few).
const MAX_ITERATIONS: usize = 60;

impl Hybrid<'_> {
    /// Put `y` (state at `t = 0`) into static equilibrium and preset the PI drives;
    /// returns a line for the event log.
    pub(super) fn static_start(&mut self, y: &mut [f64]) -> Result<String> {
        let m = self.m();
        let pis: Vec<usize> = (0..self.drives.len())
            .filter(|&k| matches!(self.drives[k].1, Drive::Pi { .. }))
            .collect();
        if self
            .drives
            .iter()
            .any(|(_, d, _)| matches!(d, Drive::Induction(_)))
        {
            return Err(Error::param(
                "start",
                "\"static\" is not available with an induction_dtc drive (its flux and \
                 current states have no static preset); use start = \"given\"",
            ));
        }
        let mut z: Vec<f64> = y[..m].to_vec();
        z.extend(
            pis.iter()
                .map(|&k| self.drives[k].1.torque_nm(0.0, 0.0, 0.0, &[])),
        );
        let r0 = self.static_residual(y, &pis, &z);
        let scale = r0.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        // Gauss-Newton aims at 1e-10 of the start's largest acceleration; 1e-9 is
        // accepted (a given start already in equilibrium takes no iteration, and its PI
        // drives are still preset below)
        let tol = 1e-10 * scale;
        // A mesh inside its backlash has no stiffness for Newton to follow. Phase 1:
        // every lumped mesh without backlash (a two-sided spring), which finds the
        // flank each mesh carries its load on; phase 2: the coast-loaded ones with their
        // spring's zero moved to the coast flank (`delta = -b`, as a constant term of
        // the compression); phase 3: the true law, from a state already in contact.
        let saved = self.meshes.clone();
        let lumped_backlash: Vec<usize> = (0..self.meshes.len())
            .filter(|&j| self.meshes[j].coast_coeffs.is_none() && self.meshes[j].backlash_m > 0.0)
            .collect();
        let mut iterations = 0;
        if scale > 0.0 && !lumped_backlash.is_empty() {
            for &j in &lumped_backlash {
                self.meshes[j].backlash_m = 0.0;
            }
            (z, _, iterations) = self.static_solve(y, &pis, z, tol);
            let mut yt = y.to_vec();
            yt[..m].copy_from_slice(&z[..m]);
            self.full(&yt);
            let mut coast = false;
            for &j in &lumped_backlash {
                if self.meshes[j].delta(&self.th) < 0.0 {
                    // the constant term -c_0 of a run-out entry with no amplitude
                    self.meshes[j]
                        .runout
                        .push((0, 0.0, 0.0, -saved[j].backlash_m));
                    coast = true;
                }
            }
            if coast {
                let (zc, _, it) = self.static_solve(y, &pis, z, tol);
                z = zc;
                iterations += it;
            }
            self.meshes = saved;
        }
        let (zs, r, it) = self.static_solve(y, &pis, z, tol);
        z = zs;
        iterations += it;
        if let Some((i, v)) = r
            .iter()
            .enumerate()
            .map(|(i, v)| (i, v.abs()))
            .max_by(|a, b| a.1.total_cmp(&b.1))
            .filter(|(_, v)| *v > 1e-9 * scale)
        {
            // name the coordinate by the inertia (or structure DOF) that moves most in it
            let t = &self.mode.t;
            let full = (0..t.nrows())
                .max_by(|&a, &b| t[(a, i)].abs().total_cmp(&t[(b, i)].abs()))
                .unwrap_or(0);
            let what = match self.spec.inertias.get(full) {
                Some(j) => format!("inertia {}", j.name),
                None => format!("structure coordinate {}", full - self.spec.inertias.len()),
            };
            return Err(Error::param(
                "start",
                format!(
                    "\"static\": no static equilibrium at t = 0 (an acceleration of {v:.3e} \
                     rad/s^2 remains at {what} after {iterations} iterations, from \
                     {scale:.3e} at the given start): a load that no drive, support or \
                     clutch holds accelerates the model; use start = \"given\" to run it \
                     from the given angles"
                ),
            ));
        }
        // the solution into the state and the drives
        y[..m].copy_from_slice(&z[..m]);
        self.full(y);
        let mut held = Vec::new();
        for (p, &k) in pis.iter().enumerate() {
            let (i, _, _) = self.drives[k];
            let w0 = self.om[i];
            let tau = z[m + p];
            let name = self.spec.drives[k].name().to_string();
            self.drives[k]
                .1
                .preset_torque(tau, w0)
                .map_err(|why| Error::param(format!("drives[{k}] ({name})"), why))?;
            held.push(format!("{name} {tau:.6} N m"));
        }
        Ok(format!(
            "static start: equilibrium in {iterations} iterations{}",
            if held.is_empty() {
                String::new()
            } else {
                format!(", PI drives preset to {}", held.join(", "))
            }
        ))
    }

    /// Gauss-Newton from `z` until every residual is within `tol` or no step descends;
    /// returns the point, its residual and the iterations taken.
    fn static_solve(
        &mut self,
        y: &[f64],
        pis: &[usize],
        mut z: Vec<f64>,
        tol: f64,
    ) -> (Vec<f64>, Vec<f64>, usize) {
        let m = self.m();
        let nz = z.len();
        let norm = |r: &[f64]| r.iter().map(|v| v * v).sum::<f64>().sqrt();
        let mut r = self.static_residual(y, pis, &z);
        let mut iterations = 0;
        while iterations < MAX_ITERATIONS && r.iter().any(|v| v.abs() > tol) {
            iterations += 1;
            // forward-difference Jacobian (m x nz)
            let mut jac = Matrix::zeros(m, nz);
            for c in 0..nz {
                let h = 1e-7 * z[c].abs().max(if c < m { 1e-4 } else { 1.0 });
                let mut zc = z.clone();
                zc[c] += h;
                let rc = self.static_residual(y, pis, &zc);
                for i in 0..m {
                    jac[(i, c)] = (rc[i] - r[i]) / h;
                }
            }
            let dz = regularised_step(&jac, &r);
            // backtracking on the residual norm (kinks of the force law)
            let (n0, mut lam) = (norm(&r), 1.0);
            let mut accepted = None;
            for _ in 0..30 {
                let zt: Vec<f64> = z.iter().zip(&dz).map(|(a, d)| a + lam * d).collect();
                let rt = self.static_residual(y, pis, &zt);
                if norm(&rt) < n0 {
                    accepted = Some((zt, rt));
                    break;
                }
                lam *= 0.5;
            }
            match accepted {
                Some((zt, rt)) => (z, r) = (zt, rt),
                None => break, // no descent: what remains no angle removes
            }
        }
        (z, r, iterations)
    }

    /// Accelerations of the reduced coordinates at `t = 0` with angles `z[..m]` and
    /// the PI drives `pis` holding torques `z[m..]`, speeds as in `y`.
    fn static_residual(&mut self, y: &[f64], pis: &[usize], z: &[f64]) -> Vec<f64> {
        let m = self.m();
        for (p, &k) in pis.iter().enumerate() {
            self.drives[k].1.hold_torque(z[m + p]);
        }
        let mut yt = y.to_vec();
        yt[..m].copy_from_slice(&z[..m]);
        let mut dy = vec![0.0; y.len()];
        self.rhs(0.0, &yt, &mut dy);
        dy[m..2 * m].to_vec()
    }
}

/// The Gauss-Newton step `dz` of `J dz = -r`: normal equations on the columns scaled
/// to unit norm, regularised by `1e-12` of the largest diagonal (a column of zeros, a
/// rigid-body motion, then takes no step).
fn regularised_step(jac: &Matrix, r: &[f64]) -> Vec<f64> {
    let (m, nz) = (jac.nrows(), jac.ncols());
    let s: Vec<f64> = (0..nz)
        .map(|c| {
            let n = (0..m).map(|i| jac[(i, c)].powi(2)).sum::<f64>().sqrt();
            if n > 0.0 {
                1.0 / n
            } else {
                0.0
            }
        })
        .collect();
    let mut a = Matrix::from_fn(nz, nz, |p, q| {
        (0..m)
            .map(|i| jac[(i, p)] * s[p] * jac[(i, q)] * s[q])
            .sum::<f64>()
    });
    let reg = 1e-12 * (0..nz).map(|c| a[(c, c)]).fold(0.0, f64::max).max(1e-300);
    for c in 0..nz {
        a[(c, c)] += reg;
    }
    let b: Vec<f64> = (0..nz)
        .map(|p| -(0..m).map(|i| jac[(i, p)] * s[p] * r[i]).sum::<f64>())
        .collect();
    lu_solve(&a, &b)
        .iter()
        .zip(&s)
        .map(|(x, sc)| x * sc)
        .collect()
}
