//! Time simulation of a torsional model as a hybrid system: clutches, brakes and
//! friction elements that stick, slip, open and close change the topology (seed 003
//! section III-C), and the integrators locate those transitions as events.
//!
//! **State.** In a hybrid state (which lockable elements are locked) the angles are
//! `theta = T q + theta_0` with `T` from [`TorsionalModel::with_locks`] and a
//! constant offset `theta_0` (a clutch locks at whatever relative angle it has). The
//! equations of motion are `T^T M T q'' = T^T f(t, theta, omega)` with
//! `f` the external, drive, shaft, mesh and friction torques on the full angles.
//! Motor fluxes and two energy accumulators ride along.
//!
//! **Transitions.**
//! - A slipping element (torque `-T_k sign(s) - k_v s` on its first inertia, `s` the
//!   slip speed) has the event function `s`. When `s` reaches 0 it sticks if the torque
//!   it must then carry, the constraint multiplier `lambda` of the locked state, is
//!   within `T_s`; otherwise it slips on in the other direction.
//! - A stuck element has the event function `T_s - |lambda|`; at 0 it breaks loose,
//!   slipping against `lambda`.
//! - A rigid clutch (no capacity) closing is a velocity jump that keeps the
//!   generalised momentum ([`TorsionalModel::project_velocities`]); the kinetic energy
//!   lost is booked as `impact_loss_j`.
//! - Meshes with backlash have events at both flanks (`delta = 0`, `delta = -b`).
//! - Clutch commands, load breakpoints, control samples and output times are stops
//!   the integration lands on exactly.
//!
//! `lambda`: with all active constraints (gear pairs, rigid planetary sets, locked
//! elements) as columns `g_j` of `G`, `M theta'' = f + G lambda`, so `lambda =
//! G^+ (M theta'' - f)` (least squares; unique unless the constraints are redundant).
//!
//! **Energy.** `input_j = int sum T_ext omega dt` (loads and drives),
//! `dissipated_j` (shaft, ground, mesh damping, friction, mesh efficiency),
//! `impact_loss_j`; with constant mesh stiffness
//! `input = dissipated + impact_loss + stored_end - stored_start` (a test checks it).

use super::drive::Drive;
use super::load::Load;
use super::{ClutchSpec, MeshLine, TorsionalModel, TorsionalSpec};
use crate::error::{Error, Result};
use crate::integrate::dopri::{Dopri, DopriSettings, DopriStats, EventSystem, StintEnd};
use crate::integrate::implicit::{Trapezoid, TrapezoidSettings};
use crate::linalg::Matrix;
use crate::parts::gear_mesh;
use std::collections::HashMap;
use std::rc::Rc;

/// Which integrator.
#[derive(Debug, Clone, Copy)]
pub enum Integrator {
    /// Adaptive Dormand-Prince 5(4) with events.
    Dopri(DopriSettings),
    /// Implicit trapezoidal rule (fixed step) with events, for stiff models.
    Trapezoid(TrapezoidSettings),
}

enum Stepper {
    Dopri(Dopri),
    Trapezoid(Trapezoid),
}

/// Settings of a simulation.
#[derive(Debug, Clone)]
pub struct SimSettings {
    /// Simulated time [s].
    pub duration_s: f64,
    /// Output interval [s].
    pub output_dt_s: f64,
    /// Integrator.
    pub integrator: Integrator,
    /// Where the simulated fraction is reported (per mille of `duration_s`).
    pub progress: crate::io::Reporter,
}

impl SimSettings {
    /// Dormand-Prince with tolerances `rtol`, `rtol * 1e-4` absolute, outputs every
    /// `output_dt_s`.
    pub fn dopri(duration_s: f64, output_dt_s: f64, rtol: f64) -> Self {
        SimSettings {
            duration_s,
            output_dt_s,
            integrator: Integrator::Dopri(DopriSettings {
                rtol,
                atol: rtol * 1e-4,
                h_init_s: 1e-7,
                h_max_s: output_dt_s,
                event_tolerance_s: 1e-10,
            }),
            progress: crate::io::Reporter::silent(),
        }
    }
}

/// Energy bookkeeping of a run [J].
#[derive(Debug, Clone, Copy, Default)]
pub struct EnergyBalance {
    /// Work of the loads and drives.
    pub input_j: f64,
    /// Dissipated by dampers, friction and mesh losses.
    pub dissipated_j: f64,
    /// Kinetic energy lost when rigid clutches closed.
    pub impact_loss_j: f64,
    /// Kinetic plus strain energy at the start.
    pub stored_start_j: f64,
    /// At the end.
    pub stored_end_j: f64,
}

impl EnergyBalance {
    /// `input - dissipated - impact_loss - (stored_end - stored_start)`.
    pub fn residual_j(&self) -> f64 {
        self.input_j
            - self.dissipated_j
            - self.impact_loss_j
            - (self.stored_end_j - self.stored_start_j)
    }
}

/// The outcome of a simulation.
#[derive(Debug, Clone)]
pub struct SimResult {
    /// Output times [s].
    pub time_s: Vec<f64>,
    /// Channel names: `speed:<inertia>` [rad/s], `angle:<inertia>` [rad],
    /// `torque:<shaft | clutch | friction | drive>` [N m], `force:<mesh>` [N],
    /// `current:<drive>` [A rms], `flux:<drive>` [Wb].
    pub names: Vec<String>,
    /// Channel values, one vector per name.
    pub columns: Vec<Vec<f64>>,
    /// Hybrid transitions and commands: `(time [s], what)`.
    pub events: Vec<(f64, String)>,
    /// Energy bookkeeping.
    pub energy: EnergyBalance,
    /// Integrator counters.
    pub stats: DopriStats,
    /// Voltage-vector changes of each induction drive.
    pub switchings: Vec<(String, u64)>,
}

impl SimResult {
    /// The channel `name`, or an error listing the channels.
    pub fn column(&self, name: &str) -> Result<&[f64]> {
        crate::signal::bundle::named_column(
            &self.names,
            &self.columns,
            name,
            "the simulation's outputs",
        )
    }

    /// The channels as CSV text (first column `time`).
    pub fn to_csv(&self) -> String {
        crate::signal::bundle::csv_text(&self.time_s, &self.names, &self.columns)
    }
}

/// Speed band over which a mesh efficiency switches with the direction of the power
/// flow [rad/s].
pub const EFFICIENCY_SPEED_BAND_RAD_S: f64 = 1e-2;

#[derive(Debug, Clone, Copy, PartialEq)]
enum Lock {
    /// A clutch not engaged.
    Open,
    /// Stuck / closed.
    Locked,
    /// Slipping with the sign of the slip speed.
    Slipping(f64),
}

#[derive(Debug, Clone)]
struct Element {
    name: String,
    a: usize,
    b: Option<usize>,
    kinetic: f64,
    static_: f64,
    viscous: f64,
    /// No capacity: closes at once.
    rigid: bool,
}

struct ModeData {
    t: Matrix,
    /// The nonzeros of each row of `T` (the hot loops read these).
    t_rows: Vec<Vec<(usize, f64)>>,
    /// `(T^T M T)^-1 T^T`, row-major.
    a_flat: Vec<f64>,
    /// `(T^T M T)^-1 T^T M`: the M-orthogonal projection onto the mode.
    p: Matrix,
    /// `G^+` rows, and for every lockable element its row (if locked).
    g_pinv: Matrix,
    lock_row: Vec<Option<usize>>,
}

#[derive(Debug, Clone, Copy)]
enum Ev {
    Flank,
    Slip(usize),
    Stick,
}

struct Hybrid<'a> {
    spec: &'a TorsionalSpec,
    locks: Vec<ClutchSpec>,
    n: usize,
    mass: Vec<f64>,
    ground_c: Vec<f64>,
    shafts: Vec<(usize, Option<usize>, f64, f64, f64)>,
    meshes: Vec<MeshLine>,
    elements: Vec<Element>,
    state: Vec<Lock>,
    loads: Vec<Load>,
    drives: Vec<(usize, Drive, usize)>,
    nx: usize,
    cache: HashMap<Vec<bool>, Rc<ModeData>>,
    mode: Rc<ModeData>,
    theta0: Vec<f64>,
    ev_map: Vec<Ev>,
    // scratch
    th: Vec<f64>,
    om: Vec<f64>,
    f: Vec<f64>,
}

impl<'a> Hybrid<'a> {
    fn m(&self) -> usize {
        self.mode.t.ncols()
    }

    fn flags(state: &[Lock]) -> Vec<bool> {
        state.iter().map(|s| *s == Lock::Locked).collect()
    }

    fn mode_for(&mut self, state: &[Lock]) -> Result<Rc<ModeData>> {
        let key = Self::flags(state);
        if let Some(m) = self.cache.get(&key) {
            return Ok(m.clone());
        }
        let tm = TorsionalModel::with_locks(self.spec, &self.locks, &key)?;
        let t = tm.transform.clone();
        let (n, m) = (t.nrows(), t.ncols());
        let mt = Matrix::from_fn(n, m, |i, j| self.mass[i] * t[(i, j)]);
        let mr = t.transpose() * &mt;
        let inv = if m > 0 {
            let lu = mr.partial_piv_lu();
            use faer::linalg::solvers::Solve;
            lu.solve(Matrix::identity(m, m))
        } else {
            Matrix::zeros(0, 0)
        };
        let a = &inv * t.transpose();
        let p = &inv * mt.transpose();
        let cols = &tm.constraints;
        let lock_row = tm.lock_constraint.clone();
        let nc = cols.len();
        let g = Matrix::from_fn(n, nc, |i, j| cols[j][i]);
        let g_pinv = if nc > 0 {
            let gram = g.transpose() * &g;
            let evd = gram
                .self_adjoint_eigen(faer::Side::Lower)
                .map_err(|e| Error::Numerical(format!("constraint multipliers: {e:?}")))?;
            let (lam, u) = (evd.S(), evd.U());
            let top = (0..nc)
                .map(|i| lam[i].abs())
                .fold(0.0f64, f64::max)
                .max(1e-300);
            let inv = Matrix::from_fn(nc, nc, |i, j| {
                (0..nc)
                    .filter(|&k| lam[k].abs() > 1e-10 * top)
                    .map(|k| u[(i, k)] * u[(j, k)] / lam[k])
                    .sum()
            });
            inv * g.transpose()
        } else {
            Matrix::zeros(0, n)
        };
        let t_rows = (0..n)
            .map(|i| {
                (0..m)
                    .filter(|&j| t[(i, j)] != 0.0)
                    .map(|j| (j, t[(i, j)]))
                    .collect()
            })
            .collect();
        let a_flat = (0..m)
            .flat_map(|j| (0..n).map(move |i| (j, i)))
            .map(|(j, i)| a[(j, i)])
            .collect();
        let md = Rc::new(ModeData {
            t,
            t_rows,
            a_flat,
            p,
            g_pinv,
            lock_row,
        });
        self.cache.insert(key, md.clone());
        Ok(md)
    }

    fn full(&mut self, y: &[f64]) {
        let m = self.m();
        for (i, row) in self.mode.t_rows.iter().enumerate() {
            let (mut th, mut om) = (self.theta0[i], 0.0);
            for &(j, tij) in row {
                th += tij * y[j];
                om += tij * y[m + j];
            }
            self.th[i] = th;
            self.om[i] = om;
        }
    }

    /// Full generalised forces into `self.f` at `(t, th, om)` with drive states `x`;
    /// returns (input power, dissipated power) [W].
    fn forces(&mut self, t: f64, x: &[f64]) -> (f64, f64) {
        let (th, om, f) = (&self.th, &self.om, &mut self.f);
        f.iter_mut().for_each(|v| *v = 0.0);
        let (mut p_in, mut p_diss) = (0.0, 0.0);
        for l in self.loads.iter_mut() {
            let tq = l.torque_nm(t);
            f[l.inertia] += tq;
            p_in += tq * om[l.inertia];
        }
        for (i, d, off) in &self.drives {
            let tq = d.torque_nm(t, th[*i], om[*i], &x[*off..*off + d.n_states()]);
            f[*i] += tq;
            p_in += tq * om[*i];
        }
        for i in 0..self.n {
            let c = self.ground_c[i];
            if c > 0.0 {
                f[i] -= c * om[i];
                p_diss += c * om[i] * om[i];
            }
        }
        for &(a, b, k, c, r) in &self.shafts {
            let tw = r * th[a] - b.map_or(0.0, |b| th[b]);
            let rate = r * om[a] - b.map_or(0.0, |b| om[b]);
            let tq = k * tw + c * rate;
            f[a] -= r * tq;
            if let Some(b) = b {
                f[b] += tq;
            }
            p_diss += c * rate * rate;
        }
        for ml in &self.meshes {
            let (force, el, rate) = mesh_force(ml, th, om);
            p_diss += (force - el) * rate;
            for (k, &(i, c)) in ml.coeffs.iter().enumerate() {
                let mut g = force * c;
                if k == 0 && ml.efficiency < 1.0 {
                    // the driver: power flowing out of it costs 1/eta, back in gives
                    // eta; the switch is smoothed over EFFICIENCY_SPEED_BAND (the
                    // factor eta^-x, x = sign(F c) tanh(omega / band)), else a driver
                    // near standstill under load chatters between the two
                    let x = g.signum() * (om[i] / EFFICIENCY_SPEED_BAND_RAD_S).tanh();
                    let loss = ml.efficiency.powf(-x);
                    p_diss += g * om[i] * (loss - 1.0);
                    g *= loss;
                }
                f[i] -= g;
            }
        }
        for (e, el) in self.elements.iter().enumerate() {
            if let Lock::Slipping(dir) = self.state[e] {
                let s = om[el.a] - el.b.map_or(0.0, |b| om[b]);
                let tq = dir * el.kinetic + el.viscous * s;
                f[el.a] -= tq;
                if let Some(b) = el.b {
                    f[b] += tq;
                }
                p_diss += tq * s;
            }
        }
        (p_in, p_diss)
    }

    /// Constraint multiplier of locked element `e` at the current full state.
    fn lambda(&mut self, t: f64, x: &[f64], e: usize) -> f64 {
        let Some(row_g) = self.mode.lock_row[e] else {
            return 0.0;
        };
        self.forces(t, x);
        let (mode, n) = (&self.mode, self.n);
        let qdd: Vec<f64> = mode
            .a_flat
            .chunks(n)
            .map(|a| a.iter().zip(&self.f).map(|(a, f)| a * f).sum())
            .collect();
        mode.t_rows
            .iter()
            .enumerate()
            .map(|(i, row)| {
                let acc: f64 = row.iter().map(|&(j, tij)| tij * qdd[j]).sum();
                mode.g_pinv[(row_g, i)] * (self.mass[i] * acc - self.f[i])
            })
            .sum()
    }

    fn stored_energy_j(&self) -> f64 {
        let (th, om) = (&self.th, &self.om);
        let mut e = 0.0;
        for i in 0..self.n {
            e += 0.5 * self.mass[i] * om[i] * om[i];
        }
        for &(a, b, k, _, r) in &self.shafts {
            let tw = r * th[a] - b.map_or(0.0, |b| th[b]);
            e += 0.5 * k * tw * tw;
        }
        for ml in &self.meshes {
            let c = ml.penetration(ml.delta(th));
            e += 0.5 * ml.stiffness(th) * c * c;
        }
        e
    }

    fn slip(&self, e: usize) -> f64 {
        let el = &self.elements[e];
        self.om[el.a] - el.b.map_or(0.0, |b| self.om[b])
    }

    /// Re-lay the state `y` for the lock states `new` (full angles kept, velocities
    /// projected); returns the kinetic energy lost [J].
    fn switch(&mut self, new: Vec<Lock>, y: &mut Vec<f64>) -> Result<f64> {
        self.full(y);
        let ke0: f64 = (0..self.n)
            .map(|i| 0.5 * self.mass[i] * self.om[i] * self.om[i])
            .sum();
        let mode = self.mode_for(&new)?;
        let m = mode.t.ncols();
        let q: Vec<f64> = (0..m)
            .map(|j| (0..self.n).map(|i| mode.p[(j, i)] * self.th[i]).sum())
            .collect();
        let qd: Vec<f64> = (0..m)
            .map(|j| (0..self.n).map(|i| mode.p[(j, i)] * self.om[i]).sum())
            .collect();
        for i in 0..self.n {
            let tq: f64 = (0..m).map(|j| mode.t[(i, j)] * q[j]).sum();
            self.theta0[i] = self.th[i] - tq;
        }
        let old_m = self.m();
        let tail: Vec<f64> = y[2 * old_m..].to_vec();
        y.clear();
        y.extend_from_slice(&q);
        y.extend_from_slice(&qd);
        y.extend_from_slice(&tail);
        self.mode = mode;
        self.state = new;
        self.full(y);
        let ke1: f64 = (0..self.n)
            .map(|i| 0.5 * self.mass[i] * self.om[i] * self.om[i])
            .sum();
        self.rebuild_events();
        Ok(ke0 - ke1)
    }

    fn rebuild_events(&mut self) {
        self.ev_map.clear();
        for ml in &self.meshes {
            if ml.backlash_m > 0.0 {
                self.ev_map.push(Ev::Flank);
                self.ev_map.push(Ev::Flank);
            }
        }
        for (e, el) in self.elements.iter().enumerate() {
            match self.state[e] {
                Lock::Slipping(_) => self.ev_map.push(Ev::Slip(e)),
                Lock::Locked if !el.rigid => self.ev_map.push(Ev::Stick),
                _ => {}
            }
        }
    }

    /// Settle the lock states at time `t` after an event or command: stuck elements
    /// that cannot hold break loose, the elements in `try_stick` (slip speed just
    /// through zero) stick if they can. Returns the kinetic energy lost and the
    /// transitions for the event log.
    fn settle(
        &mut self,
        t: f64,
        y: &mut Vec<f64>,
        mut try_stick: Vec<usize>,
    ) -> Result<(f64, Vec<String>)> {
        let mut loss = 0.0;
        let mut log = Vec::new();
        let ne = self.elements.len();
        for _round in 0..(4 * ne + 4) {
            let m = self.m();
            let x: Vec<f64> = y[2 * m..2 * m + self.nx].to_vec();
            self.full(y);
            // 1. stuck elements beyond their static capacity
            let mut worst: Option<(usize, f64, f64)> = None;
            for e in 0..ne {
                if self.state[e] == Lock::Locked && !self.elements[e].rigid {
                    let lam = self.lambda(t, &x, e);
                    let ratio = lam.abs() / self.elements[e].static_;
                    if ratio > 1.0 && worst.is_none_or(|w| ratio > w.1) {
                        worst = Some((e, ratio, lam));
                    }
                }
            }
            if let Some((e, _, lam)) = worst {
                let mut st = self.state.clone();
                st[e] = Lock::Slipping(-lam.signum());
                loss += self.switch(st, y)?;
                log.push(format!(
                    "{} breaks loose ({:.4} N m > {:.4} N m)",
                    self.elements[e].name,
                    lam.abs(),
                    self.elements[e].static_
                ));
                continue;
            }
            // 2. slipping elements at zero slip: stick if they can
            let Some(e) = try_stick.pop() else { break };
            if !matches!(self.state[e], Lock::Slipping(_)) {
                continue;
            }
            let saved = (
                self.state.clone(),
                y.clone(),
                self.mode.clone(),
                self.theta0.clone(),
            );
            let mut st = self.state.clone();
            st[e] = Lock::Locked;
            let l = self.switch(st, y)?;
            let m = self.m();
            let x: Vec<f64> = y[2 * m..2 * m + self.nx].to_vec();
            self.full(y);
            let lam = self.lambda(t, &x, e);
            if lam.abs() <= self.elements[e].static_ {
                loss += l;
                log.push(format!("{} sticks", self.elements[e].name));
            } else {
                // cannot hold: back, slipping the other way
                self.state = saved.0;
                *y = saved.1;
                self.mode = saved.2;
                self.theta0 = saved.3;
                self.state[e] = Lock::Slipping(-lam.signum());
                self.rebuild_events();
                log.push(format!("{} reverses", self.elements[e].name));
            }
        }
        Ok((loss, log))
    }
}

/// Mesh force `F` [N], its elastic part and the compression rate `delta'` [m/s] of a
/// mesh line, by the one mesh force law ([`crate::parts::gear_mesh`]: dead zone of the
/// backlash, seed 003 Eq. 14; no tension; damping ramped in over the first 0.1 um).
fn mesh_force(ml: &MeshLine, th: &[f64], om: &[f64]) -> (f64, f64, f64) {
    let (pen, slope) = gear_mesh::penetration(ml.delta(th), ml.backlash_m);
    let rate: f64 = ml.coeffs.iter().map(|&(i, c)| c * om[i]).sum();
    if pen == 0.0 {
        return (0.0, 0.0, rate);
    }
    let f = gear_mesh::contact_force(pen, slope, rate, ml.stiffness(th), ml.damping_n_s_per_m);
    (f.force_n, f.elastic_n, rate)
}

impl EventSystem for Hybrid<'_> {
    fn dim(&self) -> usize {
        2 * self.m() + self.nx + 2
    }
    fn controlled(&self) -> usize {
        2 * self.m() + self.nx
    }
    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) {
        let m = self.m();
        self.full(y);
        let x = &y[2 * m..2 * m + self.nx];
        let (p_in, p_diss) = self.forces(t, x);
        let n = self.n;
        let a = &self.mode.a_flat;
        for j in 0..m {
            dy[j] = y[m + j];
            dy[m + j] = a[j * n..(j + 1) * n]
                .iter()
                .zip(&self.f)
                .map(|(a, f)| a * f)
                .sum();
        }
        for (i, d, off) in &self.drives {
            let k = d.n_states();
            if k > 0 {
                d.derivatives(
                    self.om[*i],
                    &x[*off..*off + k],
                    &mut dy[2 * m + off..2 * m + off + k],
                );
            }
        }
        dy[2 * m + self.nx] = p_in;
        dy[2 * m + self.nx + 1] = p_diss;
    }
    fn events(&mut self, t: f64, y: &[f64], out: &mut Vec<f64>) {
        self.full(y);
        for ml in &self.meshes {
            if ml.backlash_m > 0.0 {
                let d = ml.delta(&self.th);
                out.push(d);
                out.push(d + ml.backlash_m);
            }
        }
        let m = self.m();
        let mut x: Vec<f64> = Vec::new();
        for e in 0..self.elements.len() {
            match self.state[e] {
                Lock::Slipping(_) => out.push(self.slip(e)),
                Lock::Locked if !self.elements[e].rigid => {
                    if x.is_empty() {
                        x = y[2 * m..2 * m + self.nx].to_vec();
                    }
                    let lam = self.lambda(t, &x, e);
                    out.push(self.elements[e].static_ - lam.abs());
                }
                _ => {}
            }
        }
    }
}

/// Run `spec` from its initial speeds (angles zero) for `settings.duration_s`.
pub fn simulate(spec: &TorsionalSpec, settings: &SimSettings) -> Result<SimResult> {
    let base = TorsionalModel::new(spec)?; // checks the graph
    let n = base.names.len();
    if !(settings.duration_s > 0.0 && settings.duration_s.is_finite()) {
        return Err(Error::param("duration_s", "must be > 0"));
    }
    if !(settings.output_dt_s > 0.0 && settings.output_dt_s <= settings.duration_s) {
        return Err(Error::param(
            "output_dt_s",
            "must be > 0 and at most the duration",
        ));
    }
    let index = |name: &str, by: String| spec.inertia_index(name, by);
    let locks = spec.lockable();
    let mut elements = Vec::new();
    for (e, l) in locks.iter().enumerate() {
        let by = if e < spec.clutches.len() {
            format!("clutches[{e}] ({})", l.name)
        } else {
            format!("frictions[{}] ({})", e - spec.clutches.len(), l.name)
        };
        let a = index(&l.between[0], format!("{by}"))?;
        let b = if l.ground {
            None
        } else {
            Some(index(&l.between[1], format!("{by}"))?)
        };
        let (kinetic, static_, rigid) = match l.kinetic_nm {
            None => {
                if l.static_nm.is_some() {
                    return Err(Error::param(format!("{by}.static_nm"), "needs kinetic_nm"));
                }
                (f64::INFINITY, f64::INFINITY, true)
            }
            Some(k) => {
                let s = l.static_nm.unwrap_or(k);
                if !(k > 0.0 && k.is_finite() && s >= k && s.is_finite()) {
                    return Err(Error::param(
                        format!("{by}"),
                        format!(
                            "needs kinetic_nm > 0 and static_nm >= kinetic_nm, got {k} and {s}"
                        ),
                    ));
                }
                (k, s, false)
            }
        };
        let viscous = if e >= spec.clutches.len() {
            let v = spec.frictions[e - spec.clutches.len()].viscous_nm_s_per_rad;
            if !(v >= 0.0 && v.is_finite()) {
                return Err(Error::param(
                    format!("{by}.viscous_nm_s_per_rad"),
                    "must be >= 0",
                ));
            }
            v
        } else {
            0.0
        };
        for (k, c) in l.schedule.iter().enumerate() {
            if !(c.at_s >= 0.0 && c.at_s.is_finite()) {
                return Err(Error::param(
                    format!("{by}.schedule[{k}].at_s"),
                    "must be >= 0",
                ));
            }
        }
        elements.push(Element {
            name: l.name.clone(),
            a,
            b,
            kinetic,
            static_,
            viscous,
            rigid,
        });
    }
    let mut loads = Vec::new();
    for (k, tq) in spec.torques.iter().enumerate() {
        let by = format!("torques[{k}]");
        let i = index(&tq.inertia, by.clone())?;
        let l = super::load::LoadSpec::Constant {
            inertia: tq.inertia.clone(),
            torque_nm: tq.torque_nm,
        };
        loads.push(Load::new(&l, i, &by, spec)?);
    }
    for (k, l) in spec.loads.iter().enumerate() {
        let by = format!("loads[{k}]");
        let i = index(l.inertia(), by.clone())?;
        let ld = Load::new(l, i, &by, spec)?;
        if let Some((t0, t1, file)) = ld.data_span() {
            if t0 > 0.0 + 1e-12 || t1 < settings.duration_s - 1e-12 {
                return Err(Error::param(
                    format!("{by}.file"),
                    format!(
                        "{file} covers {t0} .. {t1} s, the run needs 0 .. {} s",
                        settings.duration_s
                    ),
                ));
            }
        }
        loads.push(ld);
    }
    let mut drives = Vec::new();
    let mut nx = 0;
    for (k, d) in spec.drives.iter().enumerate() {
        let by = format!("drives[{k}] ({})", d.name());
        let i = index(d.inertia(), by.clone())?;
        let dr = Drive::new(d, &by)?;
        let ns = dr.n_states();
        drives.push((i, dr, nx));
        nx += ns;
    }
    let shafts = spec
        .shafts
        .iter()
        .map(|s| {
            Ok((
                index(&s.between[0], s.name.clone())?,
                if s.between[1] == super::GROUND {
                    None
                } else {
                    Some(index(&s.between[1], s.name.clone())?)
                },
                s.stiffness_nm_per_rad,
                s.damping_nm_s_per_rad,
                s.ratio,
            ))
        })
        .collect::<Result<Vec<_>>>()?;
    let meshes = super::mesh_lines(spec, &index)?;
    let init_state: Vec<Lock> = (0..locks.len())
        .map(|e| {
            if e >= spec.clutches.len() || spec.clutches[e].closed {
                Lock::Locked
            } else {
                Lock::Open
            }
        })
        .collect();
    let open: Vec<Lock> = vec![Lock::Open; locks.len()];
    let mut h = Hybrid {
        spec,
        locks: locks.clone(),
        n,
        mass: spec.inertias.iter().map(|j| j.inertia_kg_m2).collect(),
        ground_c: spec
            .inertias
            .iter()
            .map(|j| j.damping_nm_s_per_rad)
            .collect(),
        shafts,
        meshes,
        elements,
        state: open.clone(),
        loads,
        drives,
        nx,
        cache: HashMap::new(),
        mode: Rc::new(ModeData {
            t: Matrix::zeros(0, 0),
            t_rows: vec![],
            a_flat: vec![],
            p: Matrix::zeros(0, 0),
            g_pinv: Matrix::zeros(0, 0),
            lock_row: vec![],
        }),
        theta0: spec.inertias.iter().map(|j| j.initial_angle_rad).collect(),
        ev_map: vec![],
        th: vec![0.0; n],
        om: vec![0.0; n],
        f: vec![0.0; n],
    };
    // start: all open with the given speeds, then lock what starts locked
    h.mode = h.mode_for(&open)?;
    let m0 = h.m();
    let w0: Vec<f64> = spec
        .inertias
        .iter()
        .map(|j| j.initial_speed_rad_s)
        .collect();
    let mut y: Vec<f64> = vec![0.0; 2 * m0 + nx + 2];
    for j in 0..m0 {
        y[m0 + j] = (0..n).map(|i| h.mode.p[(j, i)] * w0[i]).sum();
    }
    let mut events: Vec<(f64, String)> = Vec::new();
    let mut energy = EnergyBalance::default();
    energy.impact_loss_j += h.switch(init_state.clone(), &mut y)?;
    let (l, log) = h.settle(0.0, &mut y, vec![])?;
    energy.impact_loss_j += l;
    events.extend(log.into_iter().map(|s| (0.0, s)));
    h.full(&y);
    energy.stored_start_j = h.stored_energy_j();

    // stops
    let mut commands: Vec<(f64, usize, bool)> = Vec::new();
    for (e, l) in locks.iter().enumerate() {
        for c in &l.schedule {
            commands.push((c.at_s, e, c.closed));
        }
    }
    commands.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut breaks: Vec<f64> = h
        .loads
        .iter()
        .flat_map(|l| l.breakpoints_s())
        .filter(|&t| t > 0.0)
        .collect();
    breaks.sort_by(f64::total_cmp);
    let samples: Vec<Option<f64>> = h.drives.iter().map(|(_, d, _)| d.sample_s()).collect();
    let mut next_sample: Vec<u64> = vec![0; samples.len()];
    let n_out = (settings.duration_s / settings.output_dt_s).round() as u64;

    let mut names: Vec<String> = base.names.iter().map(|x| format!("speed:{x}")).collect();
    names.extend(base.names.iter().map(|x| format!("angle:{x}")));
    names.extend(spec.shafts.iter().map(|s| format!("torque:{}", s.name)));
    names.extend(h.meshes.iter().map(|m| format!("force:{}", m.name)));
    names.extend(h.elements.iter().map(|e| format!("torque:{}", e.name)));
    for d in &spec.drives {
        names.push(format!("torque:{}", d.name()));
        if let super::drive::DriveSpec::InductionDtc(_) = d {
            names.push(format!("current:{}", d.name()));
            names.push(format!("flux:{}", d.name()));
        }
    }
    let mut columns: Vec<Vec<f64>> = vec![Vec::with_capacity(n_out as usize + 1); names.len()];
    let mut time_s = Vec::with_capacity(n_out as usize + 1);

    let dim_max = 2 * n + nx + 2;
    let mut stepper = match settings.integrator {
        Integrator::Dopri(s) => Stepper::Dopri(Dopri::new(dim_max, s)?),
        Integrator::Trapezoid(s) => Stepper::Trapezoid(Trapezoid::new(dim_max, s)?),
    };
    let mut stats = DopriStats::default();
    settings
        .progress
        .stage(&spec.name, 1000, "per mille simulated");

    let mut t = 0.0;
    let mut k_out: u64 = 0;
    let mut ci = 0usize;
    let mut bi = 0usize;
    let mut chatter = (0usize, -1.0f64);
    loop {
        // actions due at t
        let eps = 1e-12 * settings.duration_s.max(1.0);
        let mut changed = false;
        while ci < commands.len() && commands[ci].0 <= t + eps {
            let (_, e, close) = commands[ci];
            ci += 1;
            let mut st = h.state.clone();
            let el = h.elements[e].clone();
            h.full(&y);
            let s = h.slip(e);
            st[e] = if !close {
                Lock::Open
            } else if el.rigid {
                Lock::Locked
            } else if s.abs() > 1e-12 {
                Lock::Slipping(s.signum())
            } else {
                Lock::Locked
            };
            if st[e] != h.state[e] {
                energy.impact_loss_j += h.switch(st, &mut y).map_err(|err| at_time(err, t))?;
                events.push((
                    t,
                    format!(
                        "{} {}",
                        el.name,
                        if close {
                            "commanded closed"
                        } else {
                            "commanded open"
                        }
                    ),
                ));
                changed = true;
            }
        }
        while bi < breaks.len() && breaks[bi] <= t + eps {
            bi += 1;
        }
        if changed {
            let (l, log) = h.settle(t, &mut y, vec![]).map_err(|err| at_time(err, t))?;
            energy.impact_loss_j += l;
            events.extend(log.into_iter().map(|s| (t, s)));
        }
        {
            let m = h.m();
            h.full(&y);
            for (k, per) in samples.iter().enumerate() {
                if let Some(p) = per {
                    if next_sample[k] as f64 * p <= t + eps {
                        let (i, off) = (h.drives[k].0, h.drives[k].2);
                        let ns = h.drives[k].1.n_states();
                        let w = h.om[i];
                        h.drives[k]
                            .1
                            .sample(t, w, &y[2 * m + off..2 * m + off + ns]);
                        next_sample[k] += 1;
                    }
                }
            }
        }
        if k_out <= n_out && k_out as f64 * settings.output_dt_s <= t + eps {
            record(&mut h, spec, t, &y, &mut columns);
            time_s.push(t);
            k_out += 1;
            settings
                .progress
                .set((1000.0 * t / settings.duration_s) as u64);
        }
        if t >= settings.duration_s - eps {
            break;
        }
        // next stop
        let mut stop = settings.duration_s.min(k_out as f64 * settings.output_dt_s);
        if ci < commands.len() {
            stop = stop.min(commands[ci].0);
        }
        if bi < breaks.len() {
            stop = stop.min(breaks[bi]);
        }
        for (k, per) in samples.iter().enumerate() {
            if let Some(p) = per {
                stop = stop.min(next_sample[k] as f64 * p);
            }
        }
        let mut obs = |_t: f64, _y: &[f64]| {};
        let end = match &mut stepper {
            Stepper::Dopri(d) => d.advance(&mut h, &mut t, &mut y, stop, &mut stats, &mut obs),
            Stepper::Trapezoid(d) => d.advance(&mut h, &mut t, &mut y, stop, &mut stats, &mut obs),
        }?;
        if let StintEnd::Event(idx) = end {
            if (t - chatter.1).abs() < 1e-9 {
                chatter.0 += 1;
                if chatter.0 > 1000 {
                    return Err(Error::Diverged {
                        time_s: t,
                        step: stats.accepted,
                        reason: "more than 1000 hybrid transitions within 1 ns (chattering friction or clutch)".into(),
                    });
                }
            } else {
                chatter = (0, t);
            }
            let mut stick = Vec::new();
            for k in idx {
                match h.ev_map.get(k) {
                    Some(Ev::Slip(e)) => stick.push(*e),
                    Some(Ev::Stick) | Some(Ev::Flank) | None => {}
                }
            }
            let (l, log) = h.settle(t, &mut y, stick).map_err(|err| at_time(err, t))?;
            energy.impact_loss_j += l;
            events.extend(log.into_iter().map(|s| (t, s)));
        } else {
            t = stop;
        }
    }
    settings.progress.finish();
    h.full(&y);
    energy.stored_end_j = h.stored_energy_j();
    let m = h.m();
    energy.input_j = y[2 * m + nx];
    energy.dissipated_j = y[2 * m + nx + 1];
    let switchings = h
        .drives
        .iter()
        .filter_map(|(_, d, _)| match d {
            Drive::Induction(mm) => Some((mm.spec.name.clone(), mm.switchings)),
            _ => None,
        })
        .collect();
    for c in &columns {
        if let Some(v) = c.iter().find(|v| !v.is_finite()) {
            return Err(Error::Diverged {
                time_s: t,
                step: stats.accepted,
                reason: format!("non-finite output {v}"),
            });
        }
    }
    Ok(SimResult {
        time_s,
        names,
        columns,
        events,
        energy,
        stats,
        switchings,
    })
}

fn at_time(e: Error, t: f64) -> Error {
    match e {
        Error::Parameter { name, reason } => Error::Parameter {
            name,
            reason: format!("{reason} (at t = {t:.6} s)"),
        },
        other => other,
    }
}

fn record(h: &mut Hybrid, spec: &TorsionalSpec, t: f64, y: &[f64], columns: &mut [Vec<f64>]) {
    let m = h.m();
    h.full(y);
    let x: Vec<f64> = y[2 * m..2 * m + h.nx].to_vec();
    let mut c = 0;
    for i in 0..h.n {
        columns[c].push(h.om[i]);
        c += 1;
    }
    for i in 0..h.n {
        columns[c].push(h.th[i]);
        c += 1;
    }
    for &(a, b, k, d, r) in &h.shafts {
        let (tb, wb) = b.map_or((0.0, 0.0), |b| (h.th[b], h.om[b]));
        columns[c].push(k * (r * h.th[a] - tb) + d * (r * h.om[a] - wb));
        c += 1;
    }
    for ml in &h.meshes {
        columns[c].push(mesh_force(ml, &h.th, &h.om).0);
        c += 1;
    }
    for e in 0..h.elements.len() {
        let v = match h.state[e] {
            Lock::Open => 0.0,
            Lock::Slipping(dir) => {
                -(dir * h.elements[e].kinetic + h.elements[e].viscous * h.slip(e))
            }
            Lock::Locked => h.lambda(t, &x, e),
        };
        columns[c].push(v);
        c += 1;
    }
    for (k, _) in spec.drives.iter().enumerate() {
        let (i, d, off) = (&h.drives[k].0, &h.drives[k].1, h.drives[k].2);
        let xs = &x[off..off + d.n_states()];
        columns[c].push(d.torque_nm(t, h.th[*i], h.om[*i], xs));
        c += 1;
        if let Drive::Induction(mm) = d {
            columns[c].push(mm.rms_current_a(xs));
            columns[c + 1].push((xs[0] * xs[0] + xs[1] * xs[1]).sqrt());
            c += 2;
        }
    }
}
