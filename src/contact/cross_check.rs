//! Cross-check of the contact path against the spring model of the same chain
//! ([`super::spring_model`]): both run on one scenario and are reduced to the same
//! signals (member speeds [rad/s], total tooth force per stage [N]).

use super::spring_model::{spring_model, SpringModel};
use super::{run, Chain, RunSettings};
use crate::error::{Error, Result};

/// One path's signals.
#[derive(Debug, Clone)]
pub struct Signals {
    /// "contact (rapier/parry)" or "spring (TVMS + backlash)".
    pub label: String,
    /// Sample times [s].
    pub t_s: Vec<f64>,
    /// Member speeds [rad/s], `speeds[member][sample]`.
    pub speeds_rad_s: Vec<Vec<f64>>,
    /// Member angles [rad] (the spring model's include its initial offsets).
    pub angles_rad: Vec<Vec<f64>>,
    /// Tooth force per stage [N].
    pub mesh_force_n: Vec<Vec<f64>>,
    /// Wall time [s].
    pub wall_s: f64,
    /// Steps.
    pub steps: usize,
}

/// Mean tooth force per stage [N] in steady running against the load torque (or, with
/// no load torque, under the drive torque), from the static torque flow.
pub fn mean_tooth_forces(chain: &Chain) -> Vec<f64> {
    let n = chain.names.len();
    let tl = chain.spec.load.torque_nm.abs();
    let td = match chain.spec.drive {
        super::DriveSpec::Torque { torque_nm } => torque_nm.abs(),
        super::DriveSpec::Speed { .. } => 0.0,
    };
    chain
        .meshes
        .iter()
        .map(|(g, ip, ig, _)| {
            if tl > 0.0 {
                // torque on the stage's gear = T_L |rho_L / rho_g|
                let t = tl * (chain.speed_ratio(n - 1) / chain.speed_ratio(*ig)).abs();
                t / g.gears[1].base_radius_m
            } else {
                let t = td * (1.0 / chain.speed_ratio(*ip)).abs();
                t / g.gears[0].base_radius_m
            }
        })
        .collect()
}

impl Signals {
    /// The signals of a contact-path run.
    pub fn from_contact_run(r: super::RunResult) -> Self {
        Signals {
            label: "contact (rapier/parry, IMPACT)".into(),
            t_s: r.t_s,
            speeds_rad_s: r.speeds_rad_s,
            angles_rad: r.angles_rad,
            mesh_force_n: r.mesh_force_n,
            wall_s: r.wall_s,
            steps: r.steps,
        }
    }
}

/// Run the contact path.
pub fn contact_signals(chain: &Chain, settings: &RunSettings) -> Result<Signals> {
    Ok(Signals::from_contact_run(run(chain, settings, |_| {})?))
}

/// Run the contact path with implicit steps ([`super::run_implicit`]).
pub fn implicit_signals(chain: &Chain, settings: &RunSettings) -> Result<Signals> {
    let mut s = Signals::from_contact_run(super::run_implicit(chain, settings, |_| {})?);
    s.label = "contact, implicit (parry, IMPACT, trapezoidal)".into();
    Ok(s)
}

/// Run the spring model (its own time step: it is implicit), linearised at the
/// static tooth forces of [`mean_tooth_forces`].
pub fn spring_signals(chain: &Chain, settings: &RunSettings) -> Result<(Signals, SpringModel)> {
    spring_signals_at(chain, settings, &mean_tooth_forces(chain))
}

/// Run the spring model linearised at given tooth forces per stage [N] (for runs
/// without a steady load, for example the contact path's rms tooth forces: the
/// Hertzian secant stiffness of a lightly loaded pair is far softer than the
/// stiffness the pair has in the run).
pub fn spring_signals_at(
    chain: &Chain,
    settings: &RunSettings,
    forces_n: &[f64],
) -> Result<(Signals, SpringModel)> {
    let model = spring_model(chain, forces_n)?;
    let n = chain.names.len();
    let q0 = model.initial_angles(chain);
    let v0 = vec![0.0; model.system.n_dofs()];
    let steps = (settings.duration_s / settings.dt_s).round() as usize;
    let mut out = Signals {
        label: "spring (TVMS + backlash)".into(),
        t_s: Vec::new(),
        speeds_rad_s: vec![Vec::new(); n],
        angles_rad: vec![Vec::new(); n],
        mesh_force_n: vec![Vec::new(); chain.meshes.len()],
        wall_s: 0.0,
        steps,
    };
    let start = std::time::Instant::now();
    let map = model.dof_of_member.clone();
    model
        .system
        .integrate(q0, v0, 0.0, settings.dt_s, steps, |step, s| {
            if step % settings.sample_every != 0 {
                return;
            }
            out.t_s.push(s.t_s);
            for (i, d) in map.iter().enumerate() {
                let (w, a) = match d {
                    Some(d) => (s.v[*d], s.q[*d]),
                    None => (
                        chain.drive_speed(s.t_s).unwrap_or(0.0),
                        super::spring_model::drive_angle(chain, s.t_s),
                    ),
                };
                out.speeds_rad_s[i].push(w);
                out.angles_rad[i].push(a);
            }
            for (m, f) in s.mesh_force_n.iter().enumerate() {
                out.mesh_force_n[m].push(f.abs());
            }
        })?;
    out.wall_s = start.elapsed().as_secs_f64();
    Ok((out, model))
}

/// Time [s] at which a stage's teeth first touch after the first stretch without
/// contact (the drive flanks meeting after the free flight across the backlash).
pub fn backlash_crossing_time(s: &Signals, stage: usize) -> Result<f64> {
    let f = &s.mesh_force_n[stage];
    let free = f
        .iter()
        .position(|&x| x == 0.0)
        .ok_or_else(|| Error::Numerical(format!("{}: stage {} never free", s.label, stage + 1)))?;
    let k = f[free..]
        .iter()
        .position(|&x| x > 0.0)
        .ok_or_else(|| Error::Numerical(format!("{}: stage {} never meets", s.label, stage + 1)))?;
    Ok(s.t_s[free + k])
}

/// Mean, rms and standard deviation of `x` over `t in [t0, t1]`.
pub fn window_stats(t: &[f64], x: &[f64], t0: f64, t1: f64) -> (f64, f64, f64) {
    let v: Vec<f64> = t
        .iter()
        .zip(x)
        .filter(|(t, _)| **t >= t0 && **t <= t1)
        .map(|(_, x)| *x)
        .collect();
    let n = v.len().max(1) as f64;
    let mean = v.iter().sum::<f64>() / n;
    let rms = (v.iter().map(|x| x * x).sum::<f64>() / n).sqrt();
    let sd = (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n).sqrt();
    (mean, rms, sd)
}

/// Mean speed ratio `omega_b / omega_a` over `[t0, t1]` from the angle changes.
pub fn speed_ratio(s: &Signals, a: usize, b: usize, t0: f64, t1: f64) -> f64 {
    let i0 = s.t_s.iter().position(|&t| t >= t0).unwrap_or(0);
    let i1 = s
        .t_s
        .iter()
        .rposition(|&t| t <= t1)
        .unwrap_or(s.t_s.len() - 1);
    (s.angles_rad[b][i1] - s.angles_rad[b][i0]) / (s.angles_rad[a][i1] - s.angles_rad[a][i0])
}

/// Most negative value of member `i`'s speed after `t0`, and its time: the load's
/// reverse peak after braking.
pub fn reverse_peak(s: &Signals, i: usize, t0: f64) -> (f64, f64) {
    let mut best = (0.0, f64::NAN);
    for (t, w) in s.t_s.iter().zip(&s.speeds_rad_s[i]) {
        if *t >= t0 && *w < best.0 {
            best = (*w, *t);
        }
    }
    (best.0, best.1)
}
