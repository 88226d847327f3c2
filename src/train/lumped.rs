//! Lumped-parameter gear-train systems: a few tens of DOFs (shaft angles [rad] and
//! gear-centre translations [m]) with constant mass, damping and stiffness matrices
//! plus nonlinear mesh elements, integrated by an implicit Newmark scheme with Newton
//! iterations.
//!
//! Equation of motion: `M a + C v + K q + sum_e a_e F_e(q, v, t) = f_0 + f(t)`, where a
//! mesh element `e` sees the compression along its line of action `delta_e = a_e . q`
//! [m] and carries the one mesh force law of [`crate::parts::gear_mesh`] (dead zone of
//! the backlash, seed 003 Eq. 14; damping only in contact, ramped in over 0.1 um; no
//! tension) with the stiffness `k_e = 1 / C_e(t)`, the compliance
//! `C_e(t) = sum_p w_p / k_p(phi_p)` [m/N] a weighted sum of mesh-stiffness tables read
//! at mesh positions `phi_p = (q_j / rad) * cycles_per_rad` [cycles]. A single pair has
//! one part with weight 1; seed 002's equivalent pair has several (see
//! [`super::simplify`]).

use crate::error::{Error, Result};
use crate::linalg::{generalized_eigen, Matrix};
use crate::tooth::tvms::TvmsTable;
use faer::linalg::solvers::Solve;
use std::sync::Arc;

use crate::parts::gear_mesh::{contact_force, penetration};

/// One compliance contribution of a mesh element.
#[derive(Debug, Clone)]
pub struct CompliancePart {
    /// Mesh stiffness table (position in cycles; read at torque 0 unless the table has
    /// several torques, then at the element's last force times `base_radius_m`).
    pub table: Arc<TvmsTable>,
    /// Weight `w_p` of `1/k_p` in the compliance [-].
    pub weight: f64,
    /// DOF whose angle [rad] sets the mesh position.
    pub phase_dof: usize,
    /// Mesh cycles per radian of that DOF [1/rad] (teeth / 2 pi, times a speed ratio).
    pub cycles_per_rad: f64,
    /// Base radius [m] of the gear the table's torque refers to.
    pub base_radius_m: f64,
}

/// A nonlinear mesh element (see the module docs for its force law).
#[derive(Debug, Clone)]
pub struct MeshElement {
    /// Name (used in outputs).
    pub name: String,
    /// `delta = sum a_i q_i` [m]: (DOF, coefficient) pairs.
    pub coeffs: Vec<(usize, f64)>,
    /// Compliance parts, `C = sum w_p / k_p`.
    pub parts: Vec<CompliancePart>,
    /// Backlash b [m] (0: no dead zone, the flanks act as one linear spring).
    pub backlash_m: f64,
    /// Viscous mesh damping c [N s/m], acting while the teeth touch.
    pub damping_n_s_per_m: f64,
}

impl MeshElement {
    /// Compression `delta` [m] at `q`.
    pub fn delta(&self, q: &[f64]) -> f64 {
        self.coeffs.iter().map(|&(i, a)| a * q[i]).sum()
    }

    /// Stiffness `1 / C(q)` [N/m] at the mesh positions set by `q`.
    pub fn stiffness_n_per_m(&self, q: &[f64], torque_hint_n: f64) -> f64 {
        let c: f64 = self
            .parts
            .iter()
            .map(|p| {
                let pos = q[p.phase_dof] * p.cycles_per_rad;
                p.weight / p.table.stiffness(pos, torque_hint_n * p.base_radius_m)
            })
            .sum();
        1.0 / c
    }

    /// Derivatives of the stiffness with respect to the phase DOFs, `(dof, dk/dq)`
    /// [N/m per rad]: `k = 1/C`, `dk/dq = k^2 sum_p (w_p / k_p^2) dk_p/dphi
    /// cycles_per_rad`, the table slopes by central differences (1e-4 cycles).
    pub fn stiffness_slopes(&self, q: &[f64], torque_hint_n: f64) -> Vec<(usize, f64)> {
        let k = self.stiffness_n_per_m(q, torque_hint_n);
        let h = 1e-4;
        self.parts
            .iter()
            .filter(|p| p.cycles_per_rad != 0.0)
            .map(|p| {
                let pos = q[p.phase_dof] * p.cycles_per_rad;
                let t = torque_hint_n * p.base_radius_m;
                let kp = p.table.stiffness(pos, t);
                let dkp =
                    (p.table.stiffness(pos + h, t) - p.table.stiffness(pos - h, t)) / (2.0 * h);
                (
                    p.phase_dof,
                    k * k * p.weight / (kp * kp) * dkp * p.cycles_per_rad,
                )
            })
            .collect()
    }

    /// Time-mean stiffness [N/m]: `1 / sum w_p / kbar_p` (each table's mean over its cycle).
    pub fn mean_stiffness_n_per_m(&self) -> f64 {
        1.0 / self
            .parts
            .iter()
            .map(|p| p.weight / p.table.mean_stiffness(0.0))
            .sum::<f64>()
    }
}

/// An external load history on one DOF [N or N m] as a function of time [s].
#[derive(Clone)]
pub struct TimeLoad {
    /// DOF the load acts on.
    pub dof: usize,
    /// `f(t)`.
    pub f: Arc<dyn Fn(f64) -> f64 + Send + Sync>,
}

/// A lumped-parameter system (see the module docs).
#[derive(Clone)]
pub struct LumpedSystem {
    /// DOF names (`<body>.theta` [rad], `<body>.x`, `<body>.y` [m]).
    pub dof_names: Vec<String>,
    /// Mass matrix [kg, kg m^2].
    pub mass: Matrix,
    /// Linear damping [N s/m, N m s/rad].
    pub damping: Matrix,
    /// Linear stiffness [N/m, N m/rad].
    pub stiffness: Matrix,
    /// Nonlinear mesh elements.
    pub meshes: Vec<MeshElement>,
    /// Constant generalised forces [N, N m].
    pub constant_load: Vec<f64>,
    /// Time-dependent generalised forces.
    pub loads: Vec<TimeLoad>,
}

/// State `(q, v, a)`.
#[derive(Debug, Clone)]
pub struct LumpedState {
    /// Time [s].
    pub t_s: f64,
    /// Displacements [m, rad].
    pub q: Vec<f64>,
    /// Velocities [m/s, rad/s].
    pub v: Vec<f64>,
    /// Accelerations [m/s^2, rad/s^2].
    pub a: Vec<f64>,
    /// Mesh forces [N] (same order as `meshes`).
    pub mesh_force_n: Vec<f64>,
}

/// Counters of one integration.
#[derive(Debug, Clone, Copy, Default)]
pub struct IntegrationStats {
    /// Steps taken.
    pub steps: usize,
    /// Newton iterations in all.
    pub newton_iterations: usize,
    /// Steps in which some mesh was in its dead zone at the end of the step.
    pub steps_with_contact_loss: usize,
}

impl LumpedSystem {
    /// Number of DOFs.
    pub fn n_dofs(&self) -> usize {
        self.dof_names.len()
    }

    /// Index of a DOF by name.
    pub fn dof(&self, name: &str) -> Result<usize> {
        self.dof_names
            .iter()
            .position(|n| n == name)
            .ok_or_else(|| Error::UnknownName {
                kind: "DOF",
                name: name.to_string(),
                by: "lumped system".into(),
            })
    }

    /// Generalised external force [N, N m] at time `t` [s]: constant plus histories.
    pub fn external_load(&self, t: f64) -> Vec<f64> {
        let mut f = self.constant_load.clone();
        for l in &self.loads {
            f[l.dof] += (l.f)(t);
        }
        f
    }

    /// Mesh forces [N], the nonlinear generalised force at `(q, v)`, and per mesh the
    /// tangent stiffness dF/d(delta), the tangent damping dF/d(delta') and whether the
    /// teeth touch.
    #[allow(clippy::type_complexity)]
    fn mesh_terms(
        &self,
        q: &[f64],
        v: &[f64],
        hint: &[f64],
    ) -> (Vec<f64>, Vec<f64>, Vec<(f64, f64, bool, f64)>) {
        let mut g = vec![0.0; q.len()];
        let mut forces = Vec::with_capacity(self.meshes.len());
        let mut tangents = Vec::with_capacity(self.meshes.len());
        for (e, m) in self.meshes.iter().enumerate() {
            let d = m.delta(q);
            let dd = m.delta(v);
            let k = m.stiffness_n_per_m(q, hint[e]);
            // the one mesh force law (crate::parts::gear_mesh)
            let (gap, slope) = penetration(d, m.backlash_m);
            let mf = contact_force(gap, slope, dd, k, m.damping_n_s_per_m);
            let f = mf.force_n;
            let tangent = (mf.d_delta_n_per_m, mf.d_rate_n_s_per_m);
            for &(i, a) in &m.coeffs {
                g[i] += a * f;
            }
            forces.push(f);
            tangents.push((
                tangent.0,
                tangent.1,
                slope > 0.0,
                if f == 0.0 { 0.0 } else { gap },
            ));
        }
        (forces, g, tangents)
    }

    /// The meshes' generalised force `sum_e a_e F_e(q, v)` [N, N m] (the nonlinear term
    /// of the equation of motion).
    pub fn mesh_generalised_force(&self, q: &[f64], v: &[f64]) -> Vec<f64> {
        self.mesh_terms(q, v, &vec![0.0; self.meshes.len()]).1
    }

    /// Rank-one updates `s a a^T` of a matrix for every mesh.
    fn add_mesh_matrix(&self, j: &mut Matrix, per_mesh: &[f64]) {
        for (m, &s) in self.meshes.iter().zip(per_mesh) {
            if s == 0.0 {
                continue;
            }
            for &(i, ai) in &m.coeffs {
                for &(k, ak) in &m.coeffs {
                    j[(i, k)] += s * ai * ak;
                }
            }
        }
    }

    /// Static deflection `K q + sum a_e k_e delta_e = f` with every mesh on its drive
    /// flank at the stiffness of `q = 0` and the DOF `datum` held at 0 (to remove the
    /// free rotation of the train). Linear solve; returns `q`.
    pub fn static_deflection(&self, f: &[f64], datum: usize) -> Result<Vec<f64>> {
        let n = self.n_dofs();
        let zero = vec![0.0; n];
        let mut k = self.stiffness.clone();
        let ks: Vec<f64> = self
            .meshes
            .iter()
            .map(|m| m.stiffness_n_per_m(&zero, 0.0))
            .collect();
        self.add_mesh_matrix(&mut k, &ks);
        let keep: Vec<usize> = (0..n).filter(|&i| i != datum).collect();
        let kr = Matrix::from_fn(keep.len(), keep.len(), |i, j| k[(keep[i], keep[j])]);
        let fr: Vec<f64> = keep.iter().map(|&i| f[i]).collect();
        let x = crate::linalg::lu_solve(&kr, &fr);
        if x.iter().any(|v| !v.is_finite()) {
            return Err(Error::Numerical(
                "static deflection: the stiffness matrix is singular with the datum DOF held \
                 (a DOF without a spring?)"
                    .into(),
            ));
        }
        let mut q = vec![0.0; n];
        for (i, &d) in keep.iter().enumerate() {
            q[d] = x[i];
        }
        Ok(q)
    }

    /// Linearised natural frequencies [Hz], ascending, with every mesh at its time-mean
    /// stiffness and in contact (rigid-body modes give 0).
    pub fn natural_frequencies_hz(&self) -> Result<Vec<f64>> {
        let mut k = self.stiffness.clone();
        let ks: Vec<f64> = self
            .meshes
            .iter()
            .map(|m| m.mean_stiffness_n_per_m())
            .collect();
        self.add_mesh_matrix(&mut k, &ks);
        Ok(generalized_eigen(&k, &self.mass)?.frequencies_hz())
    }

    /// Integrate from `(q0, v0)` at `t0` for `steps` steps of `dt` [s] with Newmark's
    /// constant-average-acceleration rule (beta 1/4, gamma 1/2; unconditionally stable
    /// and energy-conserving for the linear part), solving each step by Newton's method
    /// on the mesh force law. Calls `observe(step, &state)` after every step and once
    /// for the initial state (step 0).
    pub fn integrate(
        &self,
        q0: Vec<f64>,
        v0: Vec<f64>,
        t0_s: f64,
        dt_s: f64,
        steps: usize,
        mut observe: impl FnMut(usize, &LumpedState),
    ) -> Result<IntegrationStats> {
        let n = self.n_dofs();
        if !(dt_s > 0.0 && dt_s.is_finite()) {
            return Err(Error::param(
                "dt_s",
                format!("must be positive, got {dt_s}"),
            ));
        }
        if q0.len() != n || v0.len() != n {
            return Err(Error::param(
                "initial state",
                format!("expected {n} values, got {} and {}", q0.len(), v0.len()),
            ));
        }
        let scheme = crate::integrate::newmark::Scheme::average_acceleration();
        let gamma = scheme.gamma;
        let (c0, c1, c2, cv) = scheme.displacement_form(dt_s);
        let mut hint = vec![0.0; self.meshes.len()];
        // initial acceleration from the equation of motion
        let (forces, g, _) = self.mesh_terms(&q0, &v0, &hint);
        hint.clone_from(&forces);
        let f = self.external_load(t0_s);
        let kq = crate::linalg::matvec(&self.stiffness, &q0);
        let cvv = crate::linalg::matvec(&self.damping, &v0);
        let rhs: Vec<f64> = (0..n).map(|i| f[i] - kq[i] - cvv[i] - g[i]).collect();
        let a0 = crate::linalg::lu_solve(&self.mass, &rhs);
        let mut s = LumpedState {
            t_s: t0_s,
            q: q0,
            v: v0,
            a: a0,
            mesh_force_n: forces,
        };
        observe(0, &s);
        // constant part of the Newton matrix
        let mut j0 = self.stiffness.clone();
        for c in 0..n {
            for r in 0..n {
                j0[(r, c)] += c0 * self.mass[(r, c)] + cv * self.damping[(r, c)];
            }
        }
        let (m_sp, c_sp, k_sp) = (
            crate::linalg::SparseRows::from_dense(&self.mass),
            crate::linalg::SparseRows::from_dense(&self.damping),
            crate::linalg::SparseRows::from_dense(&self.stiffness),
        );
        let mut stats = IntegrationStats::default();
        let mut q = s.q.clone();
        let mut r = vec![0.0; n];
        for step in 1..=steps {
            let t = t0_s + step as f64 * dt_s;
            let f = self.external_load(t);
            // predictor: constant acceleration (the scheme's u*, the Newton start)
            let (mut a, mut v) = (vec![0.0; n], vec![0.0; n]);
            scheme.predict(dt_s, &s.q, &s.v, &s.a, &mut q, &mut v);
            // residual R(q) = f - M a - C v - K q - g(q, v) and the Newton matrix
            // (the tangent scalars per mesh, each mesh's gap g for the slope terms, and the
            // force scale of the residual)
            #[allow(clippy::type_complexity)]
            let eval = |q: &[f64],
                        a: &mut [f64],
                        v: &mut [f64],
                        r: &mut [f64]|
             -> (f64, (Vec<f64>, Vec<f64>, f64)) {
                for i in 0..n {
                    a[i] = c0 * (q[i] - s.q[i]) - c1 * s.v[i] - c2 * s.a[i];
                    v[i] = s.v[i] + dt_s * ((1.0 - gamma) * s.a[i] + gamma * a[i]);
                }
                let (_, g, tang) = self.mesh_terms(q, v, &hint);
                let ma = m_sp.mul(a);
                let cvv = c_sp.mul(v);
                let kq = k_sp.mul(q);
                // residual norm, and the size of the terms it balances (the force
                // scale of the residual-based convergence test)
                let (mut norm, mut scale) = (0.0, 0.0);
                for i in 0..n {
                    r[i] = f[i] - ma[i] - cvv[i] - kq[i] - g[i];
                    norm += r[i] * r[i];
                    scale +=
                        f[i] * f[i] + ma[i] * ma[i] + cvv[i] * cvv[i] + kq[i] * kq[i] + g[i] * g[i];
                }
                let per: Vec<f64> = tang.iter().map(|&(k, c, _, _)| k + cv * c).collect();
                let gaps: Vec<f64> = tang.iter().map(|t| t.3).collect();
                (norm.sqrt(), (per, gaps, scale.sqrt()))
            };
            let mut converged = false;
            // round-off floor of the residual: the inertia term M c0 (q - q_n) loses
            // the digits of q (a heavy, slow member bounds how far R can fall)
            let roundoff = 64.0
                * f64::EPSILON
                * c0
                * (0..n)
                    .map(|i| (self.mass[(i, i)] * s.q[i]).powi(2))
                    .sum::<f64>()
                    .sqrt();
            let (mut norm, mut per) = eval(&q, &mut a, &mut v, &mut r);
            let mut trial = vec![0.0; n];
            let mut r_trial = vec![0.0; n];
            for _it in 0..40 {
                stats.newton_iterations += 1;
                let mut jm = j0.clone();
                self.add_mesh_matrix(&mut jm, &per.0);
                // the stiffness moves with the mesh position: dF/dq_phase = g dk/dq_phase
                for (e, m) in self.meshes.iter().enumerate() {
                    let gap = per.1[e];
                    if gap == 0.0 {
                        continue;
                    }
                    for (dof, dk) in m.stiffness_slopes(&q, hint[e]) {
                        for &(i, ai) in &m.coeffs {
                            jm[(i, dof)] += ai * gap * dk;
                        }
                    }
                }
                let lu = jm.partial_piv_lu();
                let rhs = Matrix::from_fn(n, 1, |i, _| r[i]);
                let dq = lu.solve(&rhs);
                let mut step_max: f64 = 0.0;
                let mut scale: f64 = 1e-300;
                for i in 0..n {
                    step_max = step_max.max(dq[(i, 0)].abs());
                    scale = scale.max((q[i] + dq[(i, 0)] - s.q[i]).abs());
                }
                if !step_max.is_finite() {
                    break;
                }
                // a step that carries a mesh across a kink of its force law (teeth
                // meeting or parting, either flank) stops just past the kink, so that the
                // next iteration sees the tangent of the side it went to; then
                // backtracking halves the step until the residual falls (a full step
                // across several kinks can cycle)
                let mut lambda: f64 = 1.0;
                for m in &self.meshes {
                    if m.backlash_m <= 0.0 {
                        continue;
                    }
                    let d0 = m.delta(&q);
                    let dd: f64 = m.coeffs.iter().map(|&(i, a)| a * dq[(i, 0)]).sum();
                    for kink in [0.0, -m.backlash_m] {
                        let (a0, a1) = (d0 - kink, d0 + dd - kink);
                        if a0 != 0.0 && a0.signum() != a1.signum() && a1 != 0.0 {
                            let l = a0 / (a0 - a1);
                            lambda = lambda.min((l * (1.0 + 1e-6)).min(1.0));
                        }
                    }
                }
                loop {
                    for i in 0..n {
                        trial[i] = q[i] + lambda * dq[(i, 0)];
                    }
                    let (nt, pt) = eval(&trial, &mut a, &mut v, &mut r_trial);
                    if nt < norm || lambda < 1e-3 || nt == 0.0 {
                        std::mem::swap(&mut q, &mut trial);
                        std::mem::swap(&mut r, &mut r_trial);
                        norm = nt;
                        per = pt;
                        break;
                    }
                    lambda *= 0.5;
                }

                // converged: the update is small against the step's own motion, or at
                // the round-off of the coordinates (a train near standstill moves by
                // less per step than f64 resolves relative to its angles)
                let qmax = q.iter().fold(0.0f64, |m, x| m.max(x.abs()));
                if lambda * step_max <= 1e-10 * scale + 1e-14 * qmax
                    || step_max < 1e-15
                    || norm <= 1e-8 * per.2
                    || norm <= roundoff
                {
                    converged = true;
                    break;
                }
            }
            if !converged {
                let state: Vec<String> = self
                    .meshes
                    .iter()
                    .map(|m| format!("{}: delta {:.3e} m", m.name, m.delta(&q)))
                    .collect();
                return Err(Error::Diverged {
                    time_s: t,
                    step,
                    reason: format!(
                        "Newton iterations on the mesh forces did not converge in 40 iterations \
                         (residual {norm:.3e}; {}); reduce dt_s",
                        state.join(", ")
                    ),
                });
            }
            // forces at the converged state
            let (fm, _, tang) = self.mesh_terms(&q, &v, &hint);
            if tang.iter().any(|t| !t.2) {
                stats.steps_with_contact_loss += 1;
            }
            hint.clone_from(&fm);
            s.t_s = t;
            s.q.clone_from(&q);
            s.v = v;
            s.a = a;
            s.mesh_force_n = fm;
            if s.q.iter().any(|x| !x.is_finite()) {
                return Err(Error::Diverged {
                    time_s: t,
                    step,
                    reason: "non-finite state".into(),
                });
            }
            stats.steps = step;
            observe(step, &s);
        }
        Ok(stats)
    }

    /// Total mechanical energy [J] of a state: kinetic `v^T M v / 2`, linear strain
    /// `q^T K q / 2` and the meshes' strain `k g(delta)^2 / 2` (exact for a mesh of
    /// constant stiffness).
    pub fn energy_j(&self, q: &[f64], v: &[f64]) -> f64 {
        let mv = crate::linalg::matvec(&self.mass, v);
        let kq = crate::linalg::matvec(&self.stiffness, q);
        let lin = 0.5 * crate::linalg::dot(v, &mv) + 0.5 * crate::linalg::dot(q, &kq);
        let mesh: f64 = self
            .meshes
            .iter()
            .map(|m| {
                let (g, _) = penetration(m.delta(q), m.backlash_m);
                0.5 * m.stiffness_n_per_m(q, 0.0) * g * g
            })
            .sum();
        lin + mesh
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two discs coupled by a mesh of constant stiffness with backlash, or a plain
    /// spring-mass oscillator: small systems with known answers.
    fn two_discs(k: f64, backlash: f64, c: f64) -> LumpedSystem {
        let (j1, j2, r1, r2) = (0.02, 0.05, 0.04, 0.06);
        let mut mass = Matrix::zeros(2, 2);
        mass[(0, 0)] = j1;
        mass[(1, 1)] = j2;
        LumpedSystem {
            dof_names: vec!["a.theta".into(), "b.theta".into()],
            mass,
            damping: Matrix::zeros(2, 2),
            stiffness: Matrix::zeros(2, 2),
            meshes: vec![MeshElement {
                name: "m".into(),
                coeffs: vec![(0, r1), (1, -r2)],
                parts: vec![CompliancePart {
                    table: Arc::new(TvmsTable::constant(k)),
                    weight: 1.0,
                    phase_dof: 0,
                    cycles_per_rad: 20.0 / std::f64::consts::TAU,
                    base_radius_m: r1,
                }],
                backlash_m: backlash,
                damping_n_s_per_m: c,
            }],
            constant_load: vec![0.0; 2],
            loads: vec![],
        }
    }

    #[test]
    fn free_vibration_frequency_and_energy() {
        // undamped two-disc mesh, no backlash: relative mode omega^2 = k (r1^2/J1 + r2^2/J2)
        let k = 1e8;
        let sys = two_discs(k, 0.0, 0.0);
        let w = (k * (0.04f64.powi(2) / 0.02 + 0.06f64.powi(2) / 0.05)).sqrt();
        let f = sys.natural_frequencies_hz().unwrap();
        assert!(f[0].abs() < 1e-6 * f[1]);
        assert!((f[1] - w / std::f64::consts::TAU).abs() < 1e-9 * f[1]);
        // free vibration from an initial twist: energy constant, period = 2 pi / w
        let q0 = vec![1e-4, 0.0];
        let e0 = sys.energy_j(&q0, &[0.0, 0.0]);
        let dt = 2.0 * std::f64::consts::PI / w / 400.0;
        let mut emax: f64 = 0.0;
        let mut crossings = vec![];
        let mut last = sys.meshes[0].delta(&q0);
        sys.integrate(q0, vec![0.0; 2], 0.0, dt, 4000, |_, s| {
            emax = emax.max((sys.energy_j(&s.q, &s.v) - e0).abs());
            let d = sys.meshes[0].delta(&s.q);
            if last > 0.0 && d <= 0.0 {
                crossings.push(s.t_s - dt * d / (d - last));
            }
            last = d;
        })
        .unwrap();
        assert!(emax < 1e-10 * e0, "energy drift {emax} of {e0}");
        let period = (crossings[crossings.len() - 1] - crossings[0]) / (crossings.len() - 1) as f64;
        // Newmark's period elongation at 400 steps per period: (w dt)^2 / 12 ~ 2e-5
        assert!(
            (period * w / std::f64::consts::TAU - 1.0).abs() < 5e-5,
            "{period}"
        );
    }

    #[test]
    fn backlash_impacts_converge_at_second_order() {
        // the gear bounces in its backlash: free flight plus contact half-cycles
        let sys = two_discs(1e8, 2e-5, 0.0);
        let run = |steps_per_ms: usize| -> f64 {
            let dt = 1e-3 / steps_per_ms as f64;
            let mut last = 0.0;
            sys.integrate(
                vec![0.0; 2],
                vec![0.5, 0.0],
                0.0,
                dt,
                5 * steps_per_ms,
                |_, s| last = s.q[1],
            )
            .unwrap();
            last
        };
        let r = run(12800);
        // least-squares slope of log(error) against log(dt) over four step sizes
        let pts: Vec<(f64, f64)> = [100, 200, 400, 800]
            .iter()
            .map(|&n| ((1.0 / n as f64).ln(), (run(n) - r).abs().ln()))
            .collect();
        let mx = pts.iter().map(|p| p.0).sum::<f64>() / 4.0;
        let my = pts.iter().map(|p| p.1).sum::<f64>() / 4.0;
        let order = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum::<f64>()
            / pts.iter().map(|p| (p.0 - mx).powi(2)).sum::<f64>();
        assert!(order > 1.8 && order < 2.3, "order {order} ({pts:?})");
        // energy is kept across impacts (no damping): kinetic at the start
        let e0 = sys.energy_j(&[0.0; 2], &[0.5, 0.0]);
        let mut e_end = 0.0;
        sys.integrate(vec![0.0; 2], vec![0.5, 0.0], 0.0, 1e-6, 5000, |_, s| {
            e_end = sys.energy_j(&s.q, &s.v)
        })
        .unwrap();
        assert!((e_end - e0).abs() < 1e-3 * e0, "{e_end} vs {e0}");
    }
}
