//! The hybrid system behind [`super::simulate`]: the torsional model's reduced
//! coordinates for the current clutch state, the forces of shafts, meshes (through the
//! one mesh force law), loads and drives, and the lock state changes at located events.

use super::super::drive::Drive;
use super::super::load::Load;
use super::super::{ClutchSpec, MeshLine, TorsionalModel, TorsionalSpec};
use super::EFFICIENCY_SPEED_BAND_RAD_S;
use crate::error::{Error, Result};
use crate::integrate::dopri::EventSystem;
use crate::linalg::Matrix;
use crate::parts::gear_mesh;
use std::collections::HashMap;
use std::rc::Rc;
// the forward-difference step of a coordinate: the integrator's rule
use crate::integrate::implicit::difference_step as fd_step;

#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Lock {
    /// A clutch not engaged.
    Open,
    /// Stuck / closed.
    Locked,
    /// Slipping with the sign of the slip speed.
    Slipping(f64),
}

#[derive(Debug, Clone)]
pub(super) struct Element {
    pub(super) name: String,
    pub(super) a: usize,
    pub(super) b: Option<usize>,
    pub(super) kinetic: f64,
    pub(super) static_: f64,
    pub(super) viscous: f64,
    /// No capacity: closes at once.
    pub(super) rigid: bool,
}

pub(super) struct ModeData {
    pub(super) t: Matrix,
    /// The nonzeros of each row of `T` (the hot loops read these).
    pub(super) t_rows: Vec<Vec<(usize, f64)>>,
    /// `(T^T M T)^-1 T^T`, row-major.
    pub(super) a_flat: Vec<f64>,
    /// `(T^T M T)^-1 T^T M`: the M-orthogonal projection onto the mode.
    pub(super) p: Matrix,
    /// `G^+` rows, and for every lockable element its row (if locked).
    pub(super) g_pinv: Matrix,
    pub(super) lock_row: Vec<Option<usize>>,
    /// `A (df/dth)_lin T` and `A (df/dom)_lin T` of the linear elements (`m x m`),
    /// the constant part of the Jacobian in this mode.
    pub(super) jq_linear: Matrix,
    pub(super) jv_linear: Matrix,
}

#[derive(Debug, Clone, Copy)]
pub(super) enum Ev {
    Flank,
    Slip(usize),
    Stick,
}

pub(super) struct Hybrid<'a> {
    pub(super) spec: &'a TorsionalSpec,
    pub(super) locks: Vec<ClutchSpec>,
    pub(super) n: usize,
    /// Inertias' masses on the diagonal (zero on the structure's coordinates, whose
    /// mass matrix is `block`'s).
    pub(super) mass: Vec<f64>,
    /// The linear structure on coordinates `offset..` (see [`super::super::structure`]).
    pub(super) block: Option<std::sync::Arc<super::super::structure::StructureBlock>>,
    /// Coordinates with `speed:` and `angle:` output columns.
    pub(super) observed: Vec<usize>,
    pub(super) ground_c: Vec<f64>,
    pub(super) shafts: Vec<(usize, Option<usize>, f64, f64, f64)>,
    pub(super) meshes: Vec<MeshLine>,
    pub(super) elements: Vec<Element>,
    pub(super) state: Vec<Lock>,
    pub(super) loads: Vec<Load>,
    pub(super) drives: Vec<(usize, Drive, usize)>,
    pub(super) nx: usize,
    pub(super) cache: HashMap<Vec<bool>, Rc<ModeData>>,
    pub(super) mode: Rc<ModeData>,
    pub(super) theta0: Vec<f64>,
    pub(super) ev_map: Vec<Ev>,
    // scratch
    pub(super) th: Vec<f64>,
    pub(super) om: Vec<f64>,
    pub(super) f: Vec<f64>,
}

impl<'a> Hybrid<'a> {
    pub(super) fn m(&self) -> usize {
        self.mode.t.ncols()
    }

    pub(super) fn flags(state: &[Lock]) -> Vec<bool> {
        state.iter().map(|s| *s == Lock::Locked).collect()
    }

    pub(super) fn mode_for(&mut self, state: &[Lock]) -> Result<Rc<ModeData>> {
        let key = Self::flags(state);
        if let Some(m) = self.cache.get(&key) {
            return Ok(m.clone());
        }
        let tm = TorsionalModel::with_locks(self.spec, &self.locks, &key)?;
        let t = tm.transform.clone();
        let (n, m) = (t.nrows(), t.ncols());
        // M T with M the inertias' diagonal and the structure's block
        let mt = &tm.mass * &t;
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
        let t_rows: Vec<Vec<(usize, f64)>> = (0..n)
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
        // the linear elements' Jacobian, projected once per mode
        let (kf, cf) = self.linear_force_jacobian();
        let project = |g: &[f64]| -> Matrix {
            let mut gt = Matrix::zeros(n, m);
            for i in 0..n {
                for k in 0..n {
                    let v = g[i * n + k];
                    if v != 0.0 {
                        for &(j, tkj) in &t_rows[k] {
                            gt[(i, j)] += v * tkj;
                        }
                    }
                }
            }
            &a * gt
        };
        let (jq_linear, jv_linear) = (project(&kf), project(&cf));
        let md = Rc::new(ModeData {
            t,
            t_rows,
            a_flat,
            p,
            g_pinv,
            lock_row,
            jq_linear,
            jv_linear,
        });
        self.cache.insert(key, md.clone());
        Ok(md)
    }

    pub(super) fn full(&mut self, y: &[f64]) {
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
    pub(super) fn forces(&mut self, t: f64, x: &[f64]) -> (f64, f64) {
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
        if let Some(b) = &self.block {
            // -K_s u - C_s u' on the structure's coordinates
            let (o, ns) = (b.offset, b.ndof());
            let (u, v) = (&th[o..o + ns], &om[o..o + ns]);
            for (i, row) in b.kc_rows.chunks_exact(2 * ns).enumerate() {
                let (kr, cr) = row.split_at(ns);
                let fk: f64 = kr.iter().zip(u).map(|(a, b)| a * b).sum();
                let fc: f64 = cr.iter().zip(v).map(|(a, b)| a * b).sum();
                f[o + i] -= fk + fc;
                p_diss += fc * v[i];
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
            p_diss += mesh_load(ml, th, om, |i, g| f[i] += g);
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
    pub(super) fn lambda(&mut self, t: f64, x: &[f64], e: usize) -> f64 {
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
        let acc: Vec<f64> = mode
            .t_rows
            .iter()
            .map(|row| row.iter().map(|&(j, tij)| tij * qdd[j]).sum())
            .collect();
        let ma = self.mass_times(&acc);
        (0..n)
            .map(|i| mode.g_pinv[(row_g, i)] * (ma[i] - self.f[i]))
            .sum()
    }

    /// `M v` over the full coordinates (the inertias' diagonal and the structure's
    /// mass block).
    pub(super) fn mass_times(&self, v: &[f64]) -> Vec<f64> {
        let mut out: Vec<f64> = self.mass.iter().zip(v).map(|(m, v)| m * v).collect();
        if let Some(b) = &self.block {
            let (o, ns) = (b.offset, b.ndof());
            for i in 0..ns {
                out[o + i] += (0..ns).map(|j| b.mass[(i, j)] * v[o + j]).sum::<f64>();
            }
        }
        out
    }

    /// Kinetic energy `v^T M v / 2` [J] of full velocities `v`.
    pub(super) fn kinetic_j(&self, v: &[f64]) -> f64 {
        0.5 * self
            .mass_times(v)
            .iter()
            .zip(v)
            .map(|(a, b)| a * b)
            .sum::<f64>()
    }

    pub(super) fn stored_energy_j(&self) -> f64 {
        let (th, om) = (&self.th, &self.om);
        let mut e = self.kinetic_j(om);
        if let Some(b) = &self.block {
            let (o, ns) = (b.offset, b.ndof());
            for i in 0..ns {
                let ku: f64 = (0..ns).map(|j| b.stiffness[(i, j)] * th[o + j]).sum();
                e += 0.5 * th[o + i] * ku;
            }
        }
        for &(a, b, k, _, r) in &self.shafts {
            let tw = r * th[a] - b.map_or(0.0, |b| th[b]);
            e += 0.5 * k * tw * tw;
        }
        for ml in &self.meshes {
            let c = ml.flank(th).0;
            e += 0.5 * ml.stiffness(th) * c * c;
        }
        e
    }

    pub(super) fn slip(&self, e: usize) -> f64 {
        let el = &self.elements[e];
        self.om[el.a] - el.b.map_or(0.0, |b| self.om[b])
    }

    /// Re-lay the state `y` for the lock states `new` (full angles kept, velocities
    /// projected); returns the kinetic energy lost [J].
    pub(super) fn switch(&mut self, new: Vec<Lock>, y: &mut Vec<f64>) -> Result<f64> {
        self.full(y);
        let ke0 = self.kinetic_j(&self.om);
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
        let ke1 = self.kinetic_j(&self.om);
        self.rebuild_events();
        Ok(ke0 - ke1)
    }

    pub(super) fn rebuild_events(&mut self) {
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
    pub(super) fn settle(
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
/// The functional the force acts along is the loaded flank's ([`MeshLine::flank`]),
/// returned last.
pub(super) fn mesh_force<'m>(
    ml: &'m MeshLine,
    th: &[f64],
    om: &[f64],
) -> (f64, f64, f64, &'m [(usize, f64)]) {
    let (pen, slope, line) = ml.flank(th);
    let rate: f64 = line.iter().map(|&(i, c)| c * om[i]).sum();
    if pen == 0.0 {
        return (0.0, 0.0, rate, line);
    }
    let f = gear_mesh::contact_force(pen, slope, rate, ml.stiffness(th), ml.damping_n_s_per_m);
    (f.force_n, f.elastic_n, rate, line)
}

/// The generalised forces of mesh `ml` at `(th, om)`, `add(i, g_i)` for each
/// coordinate of its loaded flank's line; returns the power it dissipates [W] (contact
/// damping and efficiency loss).
pub(super) fn mesh_load(
    ml: &MeshLine,
    th: &[f64],
    om: &[f64],
    mut add: impl FnMut(usize, f64),
) -> f64 {
    let (force, el, rate, line) = mesh_force(ml, th, om);
    let mut p_diss = (force - el) * rate;
    for (k, &(i, c)) in line.iter().enumerate() {
        let mut g = force * c;
        if k == 0 && ml.efficiency < 1.0 {
            // the driver: power flowing out of it costs 1/eta, back in gives eta; the
            // switch is smoothed over EFFICIENCY_SPEED_BAND (the factor eta^-x,
            // x = sign(F c) tanh(omega / band)), else a driver near standstill under
            // load chatters between the two
            let x = g.signum() * (om[i] / EFFICIENCY_SPEED_BAND_RAD_S).tanh();
            let loss = ml.efficiency.powf(-x);
            p_diss += g * om[i] * (loss - 1.0);
            g *= loss;
        }
        add(i, -g);
    }
    p_diss
}

impl EventSystem for Hybrid<'_> {
    /// `J = df/dy` from the structure of the equations (see [`Hybrid::force_jacobian`]):
    /// with `th = th0 + T q`, `om = T q'`, the accelerations `q'' = A f` (`A =
    /// (T^T M T)^-1 T^T`) have `d q''/dq = A (df/dth) T`, `d q''/dq' = A (df/dom) T` and
    /// `d q''/dx = A df/dx`; drive states by differences of their derivatives; the
    /// energy accumulators (not under Newton's control) get no rows.
    fn jacobian(&mut self, t: f64, y: &[f64], jac: &mut Matrix) -> bool {
        let m = self.m();
        let (n, nx) = (self.n, self.nx);
        self.full(y);
        let x = y[2 * m..2 * m + nx].to_vec();
        let mode = self.mode.clone();
        for j in 0..m {
            jac[(j, m + j)] = 1.0;
            for k in 0..m {
                jac[(m + j, k)] = mode.jq_linear[(j, k)];
                jac[(m + j, m + k)] = mode.jv_linear[(j, k)];
            }
        }
        // A (df/dth) T and A (df/dom) T of the nonzeros (r, s): column r of A times
        // row s of T
        let (kf, cf, xf) = self.nonlinear_force_jacobian(t, &x);
        let a = &mode.a_flat;
        for (entries, col0) in [(&kf, 0), (&cf, m)] {
            for &(r, s, v) in entries {
                for j in 0..m {
                    let ajr = a[j * n + r] * v;
                    if ajr != 0.0 {
                        for &(l, tsl) in &mode.t_rows[s] {
                            jac[(m + j, col0 + l)] += ajr * tsl;
                        }
                    }
                }
            }
        }
        for &(r, l, v) in &xf {
            for j in 0..m {
                jac[(m + j, 2 * m + l)] += a[j * n + r] * v;
            }
        }
        for (i, d, off) in &self.drives {
            let (i, off, k) = (*i, *off, d.n_states());
            if k == 0 {
                continue;
            }
            let mut xs = x[off..off + k].to_vec();
            let om = self.om[i];
            let mut g0 = vec![0.0; k];
            let mut g1 = vec![0.0; k];
            d.derivatives(om, &xs, &mut g0);
            let h = fd_step(om);
            d.derivatives(om + h, &xs, &mut g1);
            for r in 0..k {
                let dg = (g1[r] - g0[r]) / h;
                for &(j, tij) in &mode.t_rows[i] {
                    jac[(2 * m + off + r, m + j)] += dg * tij;
                }
            }
            for s in 0..k {
                let v = xs[s];
                let h = fd_step(v);
                xs[s] = v + h;
                d.derivatives(om, &xs, &mut g1);
                xs[s] = v;
                for r in 0..k {
                    jac[(2 * m + off + r, 2 * m + off + s)] = (g1[r] - g0[r]) / h;
                }
            }
        }
        true
    }

    fn dim(&self) -> usize {
        2 * self.m() + self.nx + 2
    }
    fn controlled(&self) -> usize {
        2 * self.m() + self.nx
    }
    /// `dy[j] = y[m + j]` for the `m` reduced coordinates (see `rhs`).
    fn second_order(&self) -> Option<usize> {
        Some(self.m())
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
                out.extend(ml.flank_events(&self.th));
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
