//! What the web study reads from one run-up, and round-off ensembles of run-ups.
//!
//! A run-up that loses and regains mesh contact can be chaotic: two runs whose inputs
//! differ by round-off separate exponentially. Measured on the built-in thin-web model
//! with seed 004's damping (Rayleigh beta 1.5e-8 s): the modal and the sparse solver,
//! which differ only in round-off, agree to 1.9e-13 of the static mesh force over the
//! first 300 steps and differ by 0.74 of it after 3000 (about one e-fold per 1.3 ms;
//! `tests/sparse_runup.rs`). A single run's peak-to-peak, dynamic factor or harmonic
//! peak is then one sample of a distribution, and a thin/thick ratio of two single
//! runs can take either side of 1 (measured: 0.57-1.87 over eight runs whose
//! Rayleigh alpha differed by 1e-9). Gear rattle with backlash is a textbook chaotic system
//! (Kahraman & Singh 1990, J. Sound Vib. 142), so this is physics, not a solver
//! defect.
//!
//! [`ensemble`] runs `members` copies of a run-up whose applied loads (the pinion
//! torque) are `(1 + i * 1e-9)` times the model's (member `i`, `i = 0` the model
//! itself): a perturbation far below anything a model or a rig can state, so every
//! member is the same experiment. A response that is not chaotic follows it linearly
//! (figures change by ~1e-8); a chaotic one amplifies it to order one. If every member
//! gives member 0's figures to 1e-4, the run is deterministic and its single numbers
//! stand; otherwise the figures are reported as ensemble means with their standard
//! errors (`sd / sqrt(members)`).

use crate::analysis::runup::{run_modal, RunConfig, RunOutput};
use crate::error::Result;
use crate::signal::orders::{peak_to_peak_by_bin, track};
use crate::signal::stft::stft;
use crate::system::builder::GearSystem;
use rayon::prelude::*;

/// Relative change of the applied load between consecutive members [-].
pub const MEMBER_STEP: f64 = 1e-9;

/// Speed bands of the peak-to-peak figures over the run-up.
pub const SPEED_BANDS: usize = 90;

/// Names (with units) of the six compared figures, in the order of
/// [`RunFigures::values`].
pub const FIGURE_NAMES: [&str; 6] = [
    "pinion torque p-p, max over speed [N m]",
    "pinion torque p-p, mean over speed [N m]",
    "B1,1 radial force p-p, max [N]",
    "B1,1 radial force p-p, mean [N]",
    "dynamic factor, max [-]",
    "torque, 4 x mesh harmonic peak [N m]",
];

/// The series and figures the study takes from one run-up.
pub struct Analysed {
    /// Peak-to-peak of the pinion torque per speed band: (rpm, N m).
    pub torque_ptp: Vec<(f64, f64)>,
    /// Peak-to-peak of the B1,1 radial force per speed band: (rpm, N).
    pub radial_ptp: Vec<(f64, f64)>,
    /// Peak of the k-th mesh harmonic (k = 1..4) of the pinion torque [N m] and its
    /// speed [rpm].
    pub harmonic_peaks: Vec<(f64, f64)>,
    /// The 4th harmonic's tracked amplitude: (rpm, N m).
    pub h4_track: Vec<(f64, f64)>,
    /// Dynamic factor per mesh cycle: (rpm, -).
    pub dynamic_factor: Vec<(f64, f64)>,
    /// The compared figures.
    pub figures: RunFigures,
}

/// The six figures of one run-up ([`FIGURE_NAMES`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunFigures {
    /// Values in the order of [`FIGURE_NAMES`].
    pub values: [f64; 6],
}

fn rpm_at(cfg: &RunConfig, t: f64) -> f64 {
    cfg.speed_rad_s(t) * 30.0 / std::f64::consts::PI
}

/// Read one run-up: `torque` and `radial` are the indices of the pinion-torque and
/// bearing-force probes, `z1` the pinion's teeth times its speed ratio (the mesh
/// frequency is `z1 n / 60` [Hz] at `n` rpm).
pub fn analyse(o: &RunOutput, cfg: &RunConfig, torque: usize, radial: usize, z1: f64) -> Analysed {
    let torque_ptp = peak_to_peak_by_bin(&o.speed_rpm, &o.probes[torque], SPEED_BANDS);
    let radial_ptp = peak_to_peak_by_bin(&o.speed_rpm, &o.probes[radial], SPEED_BANDS);
    let stats = |v: &[(f64, f64)]| {
        let mx = v.iter().fold(0.0f64, |m, p| m.max(p.1));
        let mean = v.iter().map(|p| p.1).sum::<f64>() / v.len().max(1) as f64;
        (mx, mean)
    };
    let (tmax, tmean) = stats(&torque_ptp);
    let (rmax, rmean) = stats(&radial_ptp);
    // order tracking of the torque
    let dt = cfg.dt_s;
    let nwin = ((0.04 / dt) as usize)
        .next_power_of_two()
        .clamp(256, 1 << 16);
    let spec = stft(&o.probes[torque], dt, nwin, (nwin / 4).max(1));
    let mut harmonic_peaks = Vec::new();
    let mut h4_track = Vec::new();
    for k in 1..=4 {
        let tr = track(
            &spec,
            |t| k as f64 * z1 * cfg.speed_rad_s(t) / (2.0 * std::f64::consts::PI),
            2,
        );
        let pk = tr.iter().fold((0.0f64, 0.0f64), |(a, s), &(t, _, amp)| {
            if amp > a {
                (amp, rpm_at(cfg, t))
            } else {
                (a, s)
            }
        });
        harmonic_peaks.push(pk);
        if k == 4 {
            h4_track = tr.iter().map(|&(t, _, a)| (rpm_at(cfg, t), a)).collect();
        }
    }
    let dynamic_factor: Vec<(f64, f64)> = crate::job::cycle_dynamic_factors(o, 0)
        .iter()
        .map(|c| (c.speed_rpm, c.dynamic_factor))
        .collect();
    let df_max = dynamic_factor.iter().fold(0.0f64, |m, c| m.max(c.1));
    Analysed {
        figures: RunFigures {
            values: [tmax, tmean, rmax, rmean, df_max, harmonic_peaks[3].0],
        },
        torque_ptp,
        radial_ptp,
        harmonic_peaks,
        h4_track,
        dynamic_factor,
    }
}

/// One web's ensemble: every member's figures (member 0 first).
#[derive(Debug, Clone)]
pub struct Ensemble {
    /// Figures of each member.
    pub members: Vec<RunFigures>,
}

impl Ensemble {
    /// Whether every member gave member 0's figures to 1e-4 (a deterministic run:
    /// the members' inputs differ by up to `members x 1e-9`, a response that is not
    /// chaotic moves by ~1e-8; chaotic ones by 1e-2 to 1).
    pub fn deterministic(&self) -> bool {
        let f0 = &self.members[0].values;
        self.members.iter().all(|m| {
            m.values
                .iter()
                .zip(f0)
                .all(|(a, b)| (a - b).abs() <= 1e-4 * b.abs())
        })
    }

    /// Mean and sample standard deviation of figure `q` over the members.
    pub fn mean_sd(&self, q: usize) -> (f64, f64) {
        let n = self.members.len() as f64;
        let mean = self.members.iter().map(|m| m.values[q]).sum::<f64>() / n;
        let var = if self.members.len() > 1 {
            self.members
                .iter()
                .map(|m| (m.values[q] - mean).powi(2))
                .sum::<f64>()
                / (n - 1.0)
        } else {
            0.0
        };
        (mean, var.sqrt())
    }

    /// Smallest and largest value of figure `q` over the members.
    pub fn range(&self, q: usize) -> (f64, f64) {
        self.members
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), m| {
                (a.min(m.values[q]), b.max(m.values[q]))
            })
    }
}

/// The ratio `b / a` of two ensembles' means of figure `q` and its standard error
/// (first-order propagation of the two means' standard errors `sd / sqrt(n)`, the
/// ensembles independent): `se = R sqrt(se_a^2 / a^2 + se_b^2 / b^2)`.
pub fn ratio_of_means(a: &Ensemble, b: &Ensemble, q: usize) -> (f64, f64) {
    let (ma, sa) = a.mean_sd(q);
    let (mb, sb) = b.mean_sd(q);
    let (na, nb) = (a.members.len() as f64, b.members.len() as f64);
    let r = mb / ma;
    let se = r * ((sa * sa / na) / (ma * ma) + (sb * sb / nb) / (mb * mb)).sqrt();
    (r, se)
}

/// Run members `1..members` of the run-up of `sys` under `cfg` (member `i` with
/// the applied loads times `1 + i MEMBER_STEP`) in parallel and return them after
/// `first`, the figures of the run itself (member 0), reporting each member to
/// `progress` under `stage`.
pub fn ensemble(
    sys: &GearSystem,
    cfg: &RunConfig,
    first: RunFigures,
    members: usize,
    (torque, radial, z1): (usize, usize, f64),
    (stage, progress): (&str, &crate::io::Reporter),
) -> Result<Ensemble> {
    if members > 1 {
        progress.stage(stage, (members - 1) as u64, "run-ups");
    }
    let rest: Vec<Result<RunFigures>> = (1..members.max(1))
        .into_par_iter()
        .map(|i| {
            let mut s = sys.clone();
            for l in &mut s.load {
                *l *= 1.0 + i as f64 * MEMBER_STEP;
            }
            let o = run_modal(&s, cfg, None)?;
            let f = analyse(&o, cfg, torque, radial, z1).figures;
            progress.inc();
            Ok(f)
        })
        .collect();
    if members > 1 {
        progress.finish();
    }
    let mut all = vec![first];
    for r in rest {
        all.push(r?);
    }
    Ok(Ensemble { members: all })
}
