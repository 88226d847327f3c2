//! Run-up of a gear system: small vibration about the prescribed rigid rotation.
//!
//! The mesh position of each pair advances with the nominal pinion angle
//! `theta(t) = w0 t + (w1 - w0) t^2 / (2 T)` (constant acceleration); the DOFs are
//! elastic deviations. The stiffness is `K(t) = K_s + sum_j s_j k_j(t) g_j g_j^T`, one
//! rank-one term per loaded flank (drive, and coast once the backlash closes), with
//! `s_j` the contact state (no tension) and `k_j` from the TVMS table at the current
//! mesh position and the previous step's mesh torque (seed 004, Sec. 2.1.1).
//!
//! **Solver ([`run_modal`]).** The structural matrices are diagonalised once:
//! `Phi^T M Phi = I`, `Phi^T K_s Phi = diag(w_i^2)`, and Rayleigh damping is diagonal,
//! `c_i = alpha + beta w_i^2`. The generalised-alpha effective matrix is then
//! `S = D + sum_j w_j psi_j psi_j^T` with `D` diagonal and constant and `psi_j = Phi^T g_j`,
//! solved by Sherman-Morrison-Woodbury: `S^{-1} r = y - Z_A (W_A^{-1} + G_AA)^{-1} Psi_A^T y`,
//! `y = D^{-1} r`, `Z = D^{-1} Psi`, `G = Psi^T Z` precomputed. A step costs O(n) and
//! nothing is refactorised. With all modes kept this is algebraically identical to
//! Newmark in physical coordinates ([`run_reference`], which refactorises every step);
//! a cut-off drops modes above `modal_cutoff_hz`.
//!
//! Contact states are found inside each step: the step is solved with a guessed active
//! set, the flank deflections are checked, and the set is corrected until consistent.

use super::flanks::{correct_state, FlankSet};
use crate::error::{Error, Result};
use crate::integrate::newmark::Scheme;
use crate::linalg::{dot, generalized_eigen, lu_solve, matvec, matvec_t, Matrix};
use crate::system::builder::{GearSystem, ProbeKind};
use std::f64::consts::PI;

/// Settings of one run-up.
#[derive(Debug, Clone)]
pub struct RunConfig {
    /// Reference (first pinion) speed at t = 0 [rpm].
    pub speed_start_rpm: f64,
    /// Reference speed at the end [rpm].
    pub speed_end_rpm: f64,
    /// Duration [s].
    pub duration_s: f64,
    /// Time step [s].
    pub dt_s: f64,
    /// Integration scheme.
    pub scheme: Scheme,
    /// Keep modes up to this frequency [Hz]; `<= 0` keeps all.
    pub modal_cutoff_hz: f64,
}

impl RunConfig {
    /// Validate.
    pub fn validate(&self) -> Result<()> {
        if !(self.dt_s > 0.0 && self.dt_s.is_finite()) {
            return Err(Error::param(
                "run.dt_s",
                format!("must be positive, got {}", self.dt_s),
            ));
        }
        if !(self.duration_s > 0.0 && self.duration_s.is_finite()) {
            return Err(Error::param(
                "run.duration_s",
                format!("must be positive, got {}", self.duration_s),
            ));
        }
        if self.dt_s > self.duration_s {
            return Err(Error::param("run.dt_s", "is longer than the run"));
        }
        for (n, v) in [
            ("run.speed_start_rpm", self.speed_start_rpm),
            ("run.speed_end_rpm", self.speed_end_rpm),
        ] {
            if !(v >= 0.0 && v.is_finite()) {
                return Err(Error::param(n, format!("must be >= 0 and finite, got {v}")));
            }
        }
        Ok(())
    }
    /// Number of steps.
    pub fn steps(&self) -> usize {
        (self.duration_s / self.dt_s).round() as usize
    }
    /// Reference speed [rad/s] at time t.
    pub fn speed_rad_s(&self, t: f64) -> f64 {
        let w0 = self.speed_start_rpm * PI / 30.0;
        let w1 = self.speed_end_rpm * PI / 30.0;
        w0 + (w1 - w0) * t / self.duration_s
    }
    /// Reference angle [rad] at time t.
    pub fn angle_rad(&self, t: f64) -> f64 {
        let w0 = self.speed_start_rpm * PI / 30.0;
        let w1 = self.speed_end_rpm * PI / 30.0;
        w0 * t + 0.5 * (w1 - w0) * t * t / self.duration_s
    }
}

/// Time histories of a run (one sample per step, including t = 0).
#[derive(Debug, Clone, Default)]
pub struct RunOutput {
    /// Time [s].
    pub time_s: Vec<f64>,
    /// Reference speed [rpm].
    pub speed_rpm: Vec<f64>,
    /// Per mesh: mesh position [cycles] (unwrapped).
    pub mesh_position: Vec<Vec<f64>>,
    /// Per mesh: drive-flank force [N] (>= 0).
    pub drive_force_n: Vec<Vec<f64>>,
    /// Per mesh: coast-flank force [N] (>= 0).
    pub coast_force_n: Vec<Vec<f64>>,
    /// Per mesh: the mesh stiffness used [N/m].
    pub stiffness_n_per_m: Vec<Vec<f64>>,
    /// Per probe: values.
    pub probes: Vec<Vec<f64>>,
    /// Per mesh: static drive-flank force at t = 0 [N].
    pub static_force_n: Vec<f64>,
    /// Steps whose contact state needed more than 20 corrections (accepted as is).
    pub unconverged_steps: usize,
    /// Steps in which some mesh was fully separated.
    pub separated_steps: usize,
    /// Modes used.
    pub modes_used: usize,
    /// Free DOFs of the system.
    pub dofs: usize,
}

pub(crate) struct Flank {
    pub(crate) mesh: usize,
    pub(crate) coast: bool,
    pub(crate) gap: f64,
}

/// Deflection functional `g` (on free DOFs) of each flank.
pub(crate) fn flank_functionals<'a>(sys: &'a GearSystem, fl: &[Flank]) -> Vec<&'a Vec<f64>> {
    fl.iter()
        .map(|f| {
            if f.coast {
                &sys.meshes[f.mesh].g_coast
            } else {
                &sys.meshes[f.mesh].g_drive
            }
        })
        .collect()
}

pub(crate) fn flanks(sys: &GearSystem) -> Vec<Flank> {
    let mut f = Vec::new();
    for (j, m) in sys.meshes.iter().enumerate() {
        f.push(Flank {
            mesh: j,
            coast: false,
            gap: 0.0,
        });
        f.push(Flank {
            mesh: j,
            coast: true,
            gap: m.backlash_m,
        });
    }
    f
}

/// Static equilibrium at t = 0: the contact state of every flank (drive, coast after
/// the backlash) and the torque-dependent stiffness are iterated to a fixed point.
/// Returns displacements on the free DOFs.
pub fn static_solution(sys: &GearSystem, cfg: &RunConfig) -> Result<Vec<f64>> {
    let fl = flanks(sys);
    let gs = flank_functionals(sys, &fl);
    let mut torque: Vec<f64> = vec![0.0; sys.meshes.len()];
    let mut active: Vec<bool> = fl.iter().map(|f| !f.coast).collect();
    let mut u = vec![0.0; sys.ndof()];
    for _ in 0..30 {
        let mut k = sys.stiffness.clone();
        let mut rhs = sys.load.clone();
        for (i, f) in fl.iter().enumerate() {
            if active[i] {
                let kj = sys.meshes[f.mesh]
                    .tvms
                    .stiffness(mesh_position(sys, cfg, f.mesh, 0.0), torque[f.mesh]);
                add_rank1(&mut k, kj, gs[i]);
                for r in 0..rhs.len() {
                    rhs[r] += kj * f.gap * gs[i][r];
                }
            }
        }
        u = lu_solve(&k, &rhs);
        if u.iter().any(|x| !x.is_finite()) {
            return Err(Error::Numerical(
                "static solution is singular (unrestrained system?)".into(),
            ));
        }
        // under a constant load a mesh that carries torque touches on one flank: a loaded
        // flank that opens hands over to the other one (never both open, which would
        // leave the static problem singular)
        let mut changed = false;
        let mut new_torque = vec![0.0; sys.meshes.len()];
        for j in 0..sys.meshes.len() {
            let (id, ic) = (2 * j, 2 * j + 1);
            let dd = dot(gs[id], &u) - fl[id].gap;
            let dc = dot(gs[ic], &u) - fl[ic].gap;
            let (want_d, want_c) = match (active[id], active[ic]) {
                (true, _) if dd <= 0.0 => (false, true),
                (_, true) if dc <= 0.0 => (true, false),
                (a, b) => (a || dd > 0.0, b || dc > 0.0),
            };
            if want_d != active[id] || want_c != active[ic] {
                changed = true;
                active[id] = want_d;
                active[ic] = want_c;
            }
        }
        for (i, f) in fl.iter().enumerate() {
            let d = dot(gs[i], &u) - f.gap;
            if active[i] {
                let kj = sys.meshes[f.mesh]
                    .tvms
                    .stiffness(mesh_position(sys, cfg, f.mesh, 0.0), torque[f.mesh]);
                new_torque[f.mesh] +=
                    kj * d.max(0.0) * sys.meshes[f.mesh].geometry.base_radii_m()[0];
            }
        }
        let dt: f64 = new_torque
            .iter()
            .zip(&torque)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        torque = new_torque;
        if !changed && dt <= 1e-10 * torque.iter().fold(1.0f64, |m, t| m.max(t.abs())) {
            break;
        }
    }
    Ok(u)
}

pub(crate) fn add_rank1(k: &mut Matrix, w: f64, g: &[f64]) {
    for i in 0..g.len() {
        if g[i] != 0.0 {
            for jj in 0..g.len() {
                k[(i, jj)] += w * g[i] * g[jj];
            }
        }
    }
}

pub(crate) fn mesh_position(sys: &GearSystem, cfg: &RunConfig, j: usize, t: f64) -> f64 {
    let m = &sys.meshes[j];
    m.geometry.z1 as f64 * m.speed_ratio * cfg.angle_rad(t) / (2.0 * PI)
}

/// A run-up keeps every step: `steps + 1` samples of time, speed and four signals per
/// mesh and one per probe; refuse a run whose outputs would not fit in memory.
pub(crate) fn ensure_output_fits(steps: usize, meshes: usize, probes: usize) -> Result<()> {
    let channels = 2 + 4 * meshes + probes;
    crate::io::memory::ensure_fits(
        "run",
        8.0 * (steps as f64 + 1.0) * channels as f64,
        &format!(
            "the run keeps every one of its {steps} steps (run.duration_s / run.dt_s) for {channels} channels; \
             shorten run.duration_s or lengthen run.dt_s"
        ),
    )
}

/// Progress callback: called with (steps done, total).
pub type Progress<'a> = &'a mut dyn FnMut(usize, usize);

struct Recorder {
    out: RunOutput,
}

impl Recorder {
    fn new(sys: &GearSystem, steps: usize) -> Self {
        let nm = sys.meshes.len();
        let cap = steps + 1;
        let v = || Vec::with_capacity(cap);
        Recorder {
            out: RunOutput {
                time_s: v(),
                speed_rpm: v(),
                mesh_position: (0..nm).map(|_| v()).collect(),
                drive_force_n: (0..nm).map(|_| v()).collect(),
                coast_force_n: (0..nm).map(|_| v()).collect(),
                stiffness_n_per_m: (0..nm).map(|_| v()).collect(),
                probes: (0..sys.probes.len()).map(|_| v()).collect(),
                ..Default::default()
            },
        }
    }
}

/// Modal quantities of the probes: rows in modal coordinates.
enum ModalProbe {
    Lin(Vec<f64>),
    Radial {
        kx: Vec<f64>,
        ky: Vec<f64>,
        mx: Vec<f64>,
        my: Vec<f64>,
    },
}

/// Run the model with the modal Sherman-Morrison-Woodbury solver (see module docs).
pub fn run_modal(
    sys: &GearSystem,
    cfg: &RunConfig,
    mut progress: Option<Progress>,
) -> Result<RunOutput> {
    cfg.validate()?;
    let steps = cfg.steps();
    ensure_output_fits(steps, sys.meshes.len(), sys.probes.len())?;
    let n = sys.ndof();
    let basis = generalized_eigen(&sys.stiffness, &sys.mass)?;
    let cut = if cfg.modal_cutoff_hz > 0.0 {
        (2.0 * PI * cfg.modal_cutoff_hz).powi(2)
    } else {
        f64::INFINITY
    };
    let keep: Vec<usize> = (0..n).filter(|&i| basis.eigenvalues[i] <= cut).collect();
    let nm = keep.len();
    let phi = Matrix::from_fn(n, nm, |i, j| basis.shapes[(i, keep[j])]);
    let w2: Vec<f64> = keep
        .iter()
        .map(|&i| basis.eigenvalues[i].max(0.0))
        .collect();
    let (al, be) = (sys.rayleigh_alpha_per_s, sys.rayleigh_beta_s);
    let cm: Vec<f64> = w2.iter().map(|&l| al + be * l).collect();
    let fl = flanks(sys);
    let psi: Vec<Vec<f64>> = flank_functionals(sys, &fl)
        .iter()
        .map(|g| matvec_t(&phi, g))
        .collect();
    let fmod = matvec_t(&phi, &sys.load);
    let probes: Vec<ModalProbe> = sys
        .probes
        .iter()
        .map(|p| match &p.kind {
            ProbeKind::Displacement(r) => ModalProbe::Lin(matvec_t(&phi, r)),
            ProbeKind::Radial { k_rows, m_rows } => ModalProbe::Radial {
                kx: matvec_t(&phi, &k_rows[0]),
                ky: matvec_t(&phi, &k_rows[1]),
                mx: matvec_t(&phi, &m_rows[0]),
                my: matvec_t(&phi, &m_rows[1]),
            },
        })
        .collect();

    let Scheme {
        beta,
        gamma,
        alpha_m: am,
        alpha_f: af,
        ..
    } = cfg.scheme;
    let dt = cfg.dt_s;
    let dinv: Vec<f64> = (0..nm)
        .map(|i| 1.0 / ((1.0 - am) + (1.0 - af) * (gamma * dt * cm[i] + beta * dt * dt * w2[i])))
        .collect();
    let z: Vec<Vec<f64>> = psi
        .iter()
        .map(|p| p.iter().zip(&dinv).map(|(a, b)| a * b).collect())
        .collect();
    let nf = fl.len();
    let g: Vec<Vec<f64>> = (0..nf)
        .map(|i| (0..nf).map(|j| dot(&psi[i], &z[j])).collect())
        .collect();

    // initial state: static equilibrium, projected (exact when all modes are kept)
    let u0 = static_solution(sys, cfg)?;
    let mu0 = matvec(&sys.mass, &u0);
    let mut q = matvec_t(&phi, &mu0);
    let mut qd = vec![0.0; nm];
    // initial acceleration from the equation of motion at t = 0
    let mut kvals: Vec<f64> = vec![0.0; sys.meshes.len()];
    let mut torque: Vec<f64> = vec![0.0; sys.meshes.len()];
    let mut fs = FlankSet::new(
        fl.iter().map(|f| f.gap).collect(),
        fl.iter()
            .map(|f| sys.meshes[f.mesh].damping_n_s_per_m)
            .collect(),
    );
    let rb1: Vec<f64> = sys
        .meshes
        .iter()
        .map(|m| m.geometry.base_radii_m()[0])
        .collect();
    for (j, m) in sys.meshes.iter().enumerate() {
        let d = dot(&m.g_drive, &u0);
        torque[j] = m.tvms.stiffness(mesh_position(sys, cfg, j, 0.0), 0.0) * d.max(0.0) * rb1[j];
    }
    for (j, m) in sys.meshes.iter().enumerate() {
        kvals[j] = m.tvms.stiffness(mesh_position(sys, cfg, j, 0.0), torque[j]);
    }
    // at rest in static equilibrium: the flanks' rates are zero, so is their damping
    for (fi, f) in fl.iter().enumerate() {
        let d = dot(&psi[fi], &q) - f.gap;
        fs.active[fi] = d > 0.0;
        fs.force[fi] = if fs.active[fi] {
            kvals[f.mesh] * d
        } else {
            0.0
        };
        fs.sol[fi] = (1.0 - af) * fs.force[fi];
    }
    let mut qdd: Vec<f64> = (0..nm)
        .map(|i| fmod[i] - w2[i] * q[i] - (0..nf).map(|k| fs.force[k] * psi[k][i]).sum::<f64>())
        .collect();

    let mut rec = Recorder::new(sys, steps);
    let record = |rec: &mut Recorder,
                  t: f64,
                  q: &[f64],
                  qd: &[f64],
                  qdd: &[f64],
                  force: &[f64],
                  kvals: &[f64]| {
        let o = &mut rec.out;
        o.time_s.push(t);
        o.speed_rpm.push(cfg.speed_rad_s(t) * 30.0 / PI);
        for j in 0..sys.meshes.len() {
            o.mesh_position[j].push(mesh_position(sys, cfg, j, t));
            o.drive_force_n[j].push(force[2 * j]);
            o.coast_force_n[j].push(force[2 * j + 1]);
            o.stiffness_n_per_m[j].push(kvals[j]);
        }
        for (pi, p) in probes.iter().enumerate() {
            let v = match p {
                ModalProbe::Lin(r) => dot(r, q),
                ModalProbe::Radial { kx, ky, mx, my } => {
                    let mut rx = 0.0;
                    let mut ry = 0.0;
                    for i in 0..q.len() {
                        let ue = q[i] + be * qd[i];
                        let ae = qdd[i] + al * qd[i];
                        rx += kx[i] * ue + mx[i] * ae;
                        ry += ky[i] * ue + my[i] * ae;
                    }
                    (rx * rx + ry * ry).sqrt()
                }
            };
            o.probes[pi].push(v);
        }
    };
    rec.out.static_force_n = (0..sys.meshes.len())
        .map(|j| fs.force[2 * j] - fs.force[2 * j + 1])
        .collect();
    record(&mut rec, 0.0, &q, &qd, &qdd, &fs.force, &kvals);

    let mut us = vec![0.0; nm];
    let mut vs = vec![0.0; nm];
    let mut y = vec![0.0; nm];
    let damped = fs.damped();
    let mut unconverged = 0usize;
    let mut separated = 0usize;
    let report_every = (steps / 200).max(1);
    for step in 1..=steps {
        let t1 = step as f64 * dt;
        for (j, m) in sys.meshes.iter().enumerate() {
            kvals[j] = m.tvms.stiffness(mesh_position(sys, cfg, j, t1), torque[j]);
        }
        cfg.scheme.predict(dt, &q, &qd, &qdd, &mut us, &mut vs);
        for k in 0..nf {
            fs.psi_us[k] = dot(&psi[k], &us);
            if damped {
                fs.psi_vs[k] = dot(&psi[k], &vs);
            }
        }
        // rhs without the mesh terms at n+1 (those are handled per active set); the
        // slices re-cut to nm so that the loop runs without bounds checks
        {
            let (fmod, qdd, cm, vs, qd, w2, us, q, dinv) = (
                &fmod[..nm],
                &qdd[..nm],
                &cm[..nm],
                &vs[..nm],
                &qd[..nm],
                &w2[..nm],
                &us[..nm],
                &q[..nm],
                &dinv[..nm],
            );
            let y = &mut y[..nm];
            for i in 0..nm {
                let r = fmod[i]
                    - am * qdd[i]
                    - cm[i] * ((1.0 - af) * vs[i] + af * qd[i])
                    - (1.0 - af) * w2[i] * us[i]
                    - af * w2[i] * q[i];
                y[i] = dinv[i] * r;
            }
            for (k, p) in psi.iter().enumerate() {
                let fk = af * fs.force[k];
                if fk != 0.0 {
                    for ((yi, pi), di) in y.iter_mut().zip(&p[..nm]).zip(dinv) {
                        *yi -= di * fk * pi;
                    }
                }
            }
        }
        for k in 0..nf {
            fs.psi_y[k] = dot(&psi[k], &y);
        }
        // the flanks' contact solve on the small system (mesh terms at n+1)
        for (k, f) in fl.iter().enumerate() {
            fs.kf[k] = kvals[f.mesh];
        }
        if !fs.solve(&g, &cfg.scheme, dt) {
            unconverged += 1;
        }
        correct_state(
            &y,
            &z,
            &fs.sol,
            &us,
            &vs,
            &cfg.scheme,
            dt,
            &mut q,
            &mut qd,
            &mut qdd,
        );
        // flank deflections at n+1 are already known as scalars from the active-set solve
        if fs.forces(&rb1, &mut torque) {
            separated += 1;
        }
        if !q.iter().all(|x| x.is_finite()) {
            return Err(Error::Diverged {
                time_s: t1,
                step,
                reason: "non-finite modal coordinates".into(),
            });
        }
        record(&mut rec, t1, &q, &qd, &qdd, &fs.force, &kvals);
        if let Some(p) = progress.as_mut() {
            if step % report_every == 0 || step == steps {
                p(step, steps);
            }
        }
    }
    rec.out.unconverged_steps = unconverged;
    rec.out.separated_steps = separated;
    rec.out.modes_used = nm;
    rec.out.dofs = n;
    Ok(rec.out)
}
