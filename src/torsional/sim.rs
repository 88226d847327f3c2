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
use super::{TorsionalModel, TorsionalSpec};
use crate::error::{Error, Result};
use crate::integrate::dopri::{Dopri, DopriSettings, DopriStats, StintEnd};
use crate::integrate::implicit::{Trapezoid, TrapezoidSettings};
use crate::linalg::Matrix;
use std::collections::HashMap;
use std::rc::Rc;

mod hybrid;
mod jacobian;
mod static_start;
use hybrid::{mesh_force, Element, Ev, Hybrid, Lock, ModeData};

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

/// Default implicit step of a model with a structure [s] ([`SimSettings::for_model`]).
pub const STRUCTURE_STEP_S: f64 = 2e-5;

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
    /// The integrator chosen from what `spec` holds, outputs every `output_dt_s`:
    /// Dormand-Prince (rtol 1e-8) for a torsional graph; the implicit trapezoidal rule
    /// with `implicit_step_s` when given, and always for a model with a
    /// `[structure]`, whose bearing, housing and FE-body modes are stiff (step
    /// [`STRUCTURE_STEP_S`] unless given, Newton tolerances 1e-8 relative and 1e-12
    /// absolute: absolute angles of hundreds of radians beside micrometre deflections,
    /// where the default 1e-13 is below round-off and Newton never converges).
    pub fn for_model(
        spec: &TorsionalSpec,
        duration_s: f64,
        output_dt_s: f64,
        implicit_step_s: Option<f64>,
    ) -> Self {
        let mut s = Self::dopri(duration_s, output_dt_s, 1e-8);
        let structure = spec.structure.is_some();
        if let Some(h_s) = implicit_step_s.or(structure.then_some(STRUCTURE_STEP_S)) {
            let mut ts = TrapezoidSettings {
                h_s,
                ..Default::default()
            };
            if structure {
                ts.rtol = 1e-8;
                ts.atol = 1e-12;
            }
            s.integrator = Integrator::Trapezoid(ts);
        }
        s
    }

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
    // output columns: every inertia, and the structure's geared rotations
    let block = spec.structure_block()?;
    let mut observed: Vec<usize> = (0..spec.inertias.len()).collect();
    if let Some(b) = &block {
        observed.extend(b.observed());
    }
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
        mass: (0..n)
            .map(|i| spec.inertias.get(i).map_or(0.0, |j| j.inertia_kg_m2))
            .collect(),
        block: block.clone(),
        observed: observed.clone(),
        ground_c: (0..n)
            .map(|i| spec.inertias.get(i).map_or(0.0, |j| j.damping_nm_s_per_rad))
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
            jq_linear: Matrix::zeros(0, 0),
            jv_linear: Matrix::zeros(0, 0),
        }),
        theta0: (0..n).map(|i| spec.initial_angle_rad(i)).collect(),
        ev_map: vec![],
        th: vec![0.0; n],
        om: vec![0.0; n],
        f: vec![0.0; n],
    };
    // start: all open with the given speeds, then lock what starts locked
    h.mode = h.mode_for(&open)?;
    let m0 = h.m();
    let w0: Vec<f64> = (0..n).map(|i| spec.initial_speed_rad_s(i)).collect();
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
    if spec.start == super::Start::Static {
        let line = h.static_start(&mut y)?;
        events.push((0.0, line));
    }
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

    let mut names: Vec<String> = observed
        .iter()
        .map(|&i| format!("speed:{}", base.names[i]))
        .collect();
    names.extend(observed.iter().map(|&i| format!("angle:{}", base.names[i])));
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
    if let Some(b) = &block {
        names.extend(b.bearing_rows.iter().map(|(n, _)| n.clone()));
    }
    crate::io::memory::ensure_fits(
        "simulation outputs",
        8.0 * (n_out as f64 + 1.0) * (names.len() + 1) as f64,
        &format!(
            "{} output samples (duration / output interval) of {} columns; lengthen the output interval (--dt-s) or shorten the run",
            n_out + 1,
            names.len() + 1
        ),
    )?;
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
    if let Stepper::Trapezoid(d) = &stepper {
        stats.newton_iterations = d.kernel.newton_iterations;
        stats.jacobians = d.kernel.jacobians;
        stats.jacobian_deviation = d.kernel.jacobian_deviation;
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
    for &i in &h.observed {
        columns[c].push(h.om[i]);
        c += 1;
    }
    for &i in &h.observed {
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
    if let Some(b) = &h.block {
        for (_, [rx, ry]) in &b.bearing_rows {
            let f = |r: &[(usize, f64)]| r.iter().map(|&(i, v)| v * h.th[i]).sum::<f64>();
            columns[c].push(f(rx).hypot(f(ry)));
            c += 1;
        }
    }
}
