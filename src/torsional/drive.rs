//! Drives of a torsional model (`[[drives]]`, tagged by `kind`):
//!
//! - `speed`: a speed source, the servo torque `T = k (theta_ref - theta) + c (omega_ref
//!   - omega)` towards the reference `omega_ref(t)` (a ramp from 0 over `ramp_s` to
//!   `speed_rad_s`; with `stop_at_s` a ramp back to 0 over `stop_ramp_s`) and its
//!   integral `theta_ref`. It is a stiff spring-damper to a
//!   moving reference, not a kinematic constraint: choose `k`, `c` well above the
//!   drivetrain's own (the servo's frequency `sqrt(k / J)` above the modes of
//!   interest); the implicit integrator copes with the stiffness.
//! - `speed_table`: the same servo towards a sampled reference (`time_s`,
//!   `speed_rad_s`, linear between samples and held outside; `theta_ref` its exact
//!   integral from 0 at the first sample), for a measured speed as an input.
//! - `pi_speed`: a torque source under PI speed control, sampled every `sample_s`:
//!   `T = kp e + ki int e`, `e = omega_ref - omega`, clamped to `+-torque_limit_nm`
//!   (integration stopped while clamped); the torque is held between samples.
//! - `induction_dtc`: an induction machine under direct torque control
//!   ([`super::induction`]).

use super::induction::{InductionDtc, InductionDtcSpec};
use crate::error::{Error, Result};
use serde::Deserialize;

/// A drive in a model file.
#[derive(Debug, Clone, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum DriveSpec {
    /// A speed source (servo spring-damper to a reference).
    Speed {
        /// Name (output `torque:<name>`).
        name: String,
        /// Inertia driven.
        inertia: String,
        /// Reference speed [rad/s].
        speed_rad_s: f64,
        /// Ramp time from 0 [s].
        #[serde(default)]
        ramp_s: f64,
        /// Servo stiffness [N m/rad].
        stiffness_nm_per_rad: f64,
        /// Servo damping [N m s/rad].
        damping_nm_s_per_rad: f64,
        /// Braking: the reference falls back to 0 from this time [s] ...
        #[serde(default)]
        stop_at_s: Option<f64>,
        /// ... over this ramp [s] (default 0: a step).
        #[serde(default)]
        stop_ramp_s: f64,
    },
    /// A speed source following a sampled reference (servo spring-damper).
    SpeedTable {
        /// Name (output `torque:<name>`).
        name: String,
        /// Inertia driven.
        inertia: String,
        /// Sample times [s], increasing.
        time_s: Vec<f64>,
        /// Reference speed at each sample [rad/s].
        speed_rad_s: Vec<f64>,
        /// Servo stiffness [N m/rad].
        stiffness_nm_per_rad: f64,
        /// Servo damping [N m s/rad].
        damping_nm_s_per_rad: f64,
    },
    /// A PI speed controller acting as a torque source.
    PiSpeed {
        /// Name (output `torque:<name>`).
        name: String,
        /// Inertia driven (and whose speed is measured).
        inertia: String,
        /// Reference speed [rad/s].
        speed_rad_s: f64,
        /// Ramp time from 0 [s].
        #[serde(default)]
        ramp_s: f64,
        /// Proportional gain [N m s/rad].
        kp: f64,
        /// Integral gain [N m/rad].
        #[serde(default)]
        ki: f64,
        /// Torque limit [N m].
        torque_limit_nm: f64,
        /// Sampling period [s] (default 1e-4).
        #[serde(default = "default_pi_sample")]
        sample_s: f64,
        /// Braking: the reference falls back to 0 from this time [s] ...
        #[serde(default)]
        stop_at_s: Option<f64>,
        /// ... over this ramp [s] (default 0: a step).
        #[serde(default)]
        stop_ramp_s: f64,
    },
    /// An induction machine under DTC.
    InductionDtc(InductionDtcSpec),
}

fn default_pi_sample() -> f64 {
    1e-4
}

impl DriveSpec {
    /// Name.
    pub fn name(&self) -> &str {
        match self {
            DriveSpec::Speed { name, .. }
            | DriveSpec::SpeedTable { name, .. }
            | DriveSpec::PiSpeed { name, .. } => name,
            DriveSpec::InductionDtc(s) => &s.name,
        }
    }
    /// The inertia it drives.
    pub fn inertia(&self) -> &str {
        match self {
            DriveSpec::Speed { inertia, .. }
            | DriveSpec::SpeedTable { inertia, .. }
            | DriveSpec::PiSpeed { inertia, .. } => inertia,
            DriveSpec::InductionDtc(s) => &s.rotor,
        }
    }
}

fn ramp(w: f64, ramp_s: f64, t: f64) -> (f64, f64) {
    // (omega_ref, theta_ref)
    if t <= 0.0 {
        (0.0, 0.0)
    } else if ramp_s > 0.0 && t < ramp_s {
        (w * t / ramp_s, 0.5 * w * t * t / ramp_s)
    } else if ramp_s > 0.0 {
        (w, w * (t - 0.5 * ramp_s))
    } else {
        (w, w * t)
    }
}

/// A speed reference: a ramp from 0 to `speed` [rad/s] over `ramp` [s], held, and with
/// `stop_at` a ramp back to 0 over `stop_ramp` [s] (the sum of two ramps, so the angle
/// reference `theta_ref = int omega_ref dt` [rad] stays exact).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpeedProfile {
    /// Held speed [rad/s].
    pub speed: f64,
    /// Ramp up [s].
    pub ramp: f64,
    /// Start of the ramp down [s].
    pub stop_at: Option<f64>,
    /// Ramp down [s].
    pub stop_ramp: f64,
}

impl SpeedProfile {
    /// `(omega_ref [rad/s], theta_ref [rad])` at `t` [s]. Without a ramp (`ramp = 0`)
    /// the held speed is the reference from `t = 0` on, `t = 0` included (a run that
    /// starts at speed: its first control sample sees no step).
    pub fn at(&self, t: f64) -> (f64, f64) {
        let (mut w, mut th) = if self.ramp == 0.0 && t == 0.0 {
            (self.speed, 0.0)
        } else {
            ramp(self.speed, self.ramp, t)
        };
        if let Some(t0) = self.stop_at {
            let (w1, th1) = ramp(self.speed, self.stop_ramp, t - t0);
            w -= w1;
            th -= th1;
        }
        (w, th)
    }
}

/// A sampled speed reference: `omega_ref` linear between samples (held before the
/// first and after the last), `theta_ref` its exact integral from 0 at the first
/// sample: on `[t_i, t_i+1]`, `theta_i + w_i s + (w_i+1 - w_i) s^2 / (2 h_i)`, `s = t -
/// t_i`.
#[derive(Debug, Clone, PartialEq)]
pub struct SpeedTable {
    time: Vec<f64>,
    speed: Vec<f64>,
    angle: Vec<f64>,
}

impl SpeedTable {
    /// Check and integrate (`by` names the drive): at least two samples, times
    /// increasing, all finite.
    pub fn new(time_s: &[f64], speed_rad_s: &[f64], by: &str) -> Result<Self> {
        if time_s.len() != speed_rad_s.len() || time_s.len() < 2 {
            return Err(Error::param(
                by,
                format!(
                    "needs time_s and speed_rad_s of one length >= 2, got {} and {}",
                    time_s.len(),
                    speed_rad_s.len()
                ),
            ));
        }
        for i in 0..time_s.len() {
            if !(time_s[i].is_finite() && speed_rad_s[i].is_finite()) {
                return Err(Error::param(
                    format!("{by} sample {i}"),
                    "time and speed must be finite",
                ));
            }
            if i > 0 && time_s[i] <= time_s[i - 1] {
                return Err(Error::param(
                    format!("{by}.time_s[{i}]"),
                    format!("{} does not follow {}", time_s[i], time_s[i - 1]),
                ));
            }
        }
        let mut angle = vec![0.0; time_s.len()];
        for i in 1..time_s.len() {
            angle[i] = angle[i - 1]
                + 0.5 * (speed_rad_s[i] + speed_rad_s[i - 1]) * (time_s[i] - time_s[i - 1]);
        }
        Ok(SpeedTable {
            time: time_s.to_vec(),
            speed: speed_rad_s.to_vec(),
            angle,
        })
    }

    /// `(omega_ref [rad/s], theta_ref [rad])` at `t` [s].
    pub fn at(&self, t: f64) -> (f64, f64) {
        let n = self.time.len();
        if t <= self.time[0] {
            return (self.speed[0], self.speed[0] * (t - self.time[0]));
        }
        if t >= self.time[n - 1] {
            return (
                self.speed[n - 1],
                self.angle[n - 1] + self.speed[n - 1] * (t - self.time[n - 1]),
            );
        }
        let i = self.time.partition_point(|x| *x <= t) - 1;
        let (h, s) = (self.time[i + 1] - self.time[i], t - self.time[i]);
        let dw = self.speed[i + 1] - self.speed[i];
        (
            self.speed[i] + dw * s / h,
            self.angle[i] + self.speed[i] * s + 0.5 * dw * s * s / h,
        )
    }
}

pub use super::speed_pi::SpeedPi;

/// Check a speed reference's numbers (`by` names the drive).
fn check_profile(
    speed: f64,
    ramp_s: f64,
    stop_at: Option<f64>,
    stop_ramp: f64,
    by: &str,
) -> Result<SpeedProfile> {
    if !speed.is_finite() {
        return Err(Error::param(format!("{by}.speed_rad_s"), "must be finite"));
    }
    for (v, n) in [(ramp_s, "ramp_s"), (stop_ramp, "stop_ramp_s")] {
        if !(v >= 0.0 && v.is_finite()) {
            return Err(Error::param(
                format!("{by}.{n}"),
                format!("must be >= 0, got {v}"),
            ));
        }
    }
    if let Some(t0) = stop_at {
        if !(t0 >= ramp_s && t0.is_finite()) {
            return Err(Error::param(
                format!("{by}.stop_at_s"),
                format!(
                    "must be finite and not before the end of the ramp up ({ramp_s} s), got {t0}"
                ),
            ));
        }
    }
    Ok(SpeedProfile {
        speed,
        ramp: ramp_s,
        stop_at,
        stop_ramp,
    })
}

/// A drive ready to run.
#[derive(Debug, Clone)]
pub enum Drive {
    /// Speed source: `(reference, k, c)`.
    Speed(SpeedProfile, f64, f64),
    /// Speed source following a sampled reference: `(reference, k, c)`.
    SpeedTable(std::sync::Arc<SpeedTable>, f64, f64),
    /// PI torque source.
    Pi {
        /// Reference speed.
        profile: SpeedProfile,
        /// Controller.
        pi: SpeedPi,
        /// Held torque [N m].
        torque: f64,
    },
    /// Induction machine (four flux states in the simulation state).
    Induction(Box<InductionDtc>),
}

impl Drive {
    /// Check a drive spec (`by` names it).
    pub fn new(spec: &DriveSpec, by: &str) -> Result<Self> {
        let pos = |v: f64, n: &str| -> Result<()> {
            if v > 0.0 && v.is_finite() {
                Ok(())
            } else {
                Err(Error::param(
                    format!("{by}.{n}"),
                    format!("must be > 0, got {v}"),
                ))
            }
        };
        let nonneg = |v: f64, n: &str| -> Result<()> {
            if v >= 0.0 && v.is_finite() {
                Ok(())
            } else {
                Err(Error::param(
                    format!("{by}.{n}"),
                    format!("must be >= 0, got {v}"),
                ))
            }
        };
        Ok(match spec {
            DriveSpec::Speed {
                speed_rad_s,
                ramp_s,
                stiffness_nm_per_rad,
                damping_nm_s_per_rad,
                stop_at_s,
                stop_ramp_s,
                ..
            } => {
                let profile = check_profile(*speed_rad_s, *ramp_s, *stop_at_s, *stop_ramp_s, by)?;
                pos(*stiffness_nm_per_rad, "stiffness_nm_per_rad")?;
                nonneg(*damping_nm_s_per_rad, "damping_nm_s_per_rad")?;
                Drive::Speed(profile, *stiffness_nm_per_rad, *damping_nm_s_per_rad)
            }
            DriveSpec::SpeedTable {
                time_s,
                speed_rad_s,
                stiffness_nm_per_rad,
                damping_nm_s_per_rad,
                ..
            } => {
                let table = SpeedTable::new(time_s, speed_rad_s, by)?;
                pos(*stiffness_nm_per_rad, "stiffness_nm_per_rad")?;
                nonneg(*damping_nm_s_per_rad, "damping_nm_s_per_rad")?;
                Drive::SpeedTable(
                    std::sync::Arc::new(table),
                    *stiffness_nm_per_rad,
                    *damping_nm_s_per_rad,
                )
            }
            DriveSpec::PiSpeed {
                speed_rad_s,
                ramp_s,
                kp,
                ki,
                torque_limit_nm,
                sample_s,
                stop_at_s,
                stop_ramp_s,
                ..
            } => {
                let profile = check_profile(*speed_rad_s, *ramp_s, *stop_at_s, *stop_ramp_s, by)?;
                pos(*kp, "kp")?;
                nonneg(*ki, "ki")?;
                pos(*torque_limit_nm, "torque_limit_nm")?;
                pos(*sample_s, "sample_s")?;
                Drive::Pi {
                    profile,
                    pi: SpeedPi {
                        kp: *kp,
                        ki: *ki,
                        limit: *torque_limit_nm,
                        sample: *sample_s,
                        integral: 0.0,
                    },
                    torque: 0.0,
                }
            }
            DriveSpec::InductionDtc(s) => Drive::Induction(Box::new(InductionDtc::new(s, by)?)),
        })
    }

    /// Continuous states it adds to the simulation.
    pub fn n_states(&self) -> usize {
        match self {
            Drive::Induction(_) => 4,
            _ => 0,
        }
    }

    /// Its sampling period [s], if it is sampled.
    pub fn sample_s(&self) -> Option<f64> {
        match self {
            Drive::Speed(..) | Drive::SpeedTable(..) => None,
            Drive::Pi { pi, .. } => Some(pi.sample),
            Drive::Induction(m) => Some(m.spec.sample_s),
        }
    }

    /// Torque on its inertia [N m] at time `t`, angle `theta`, speed `omega`, with its
    /// states `x`.
    pub fn torque_nm(&self, t: f64, theta: f64, omega: f64, x: &[f64]) -> f64 {
        match self {
            Drive::Speed(p, k, c) => {
                let (wr, th) = p.at(t);
                k * (th - theta) + c * (wr - omega)
            }
            Drive::SpeedTable(p, k, c) => {
                let (wr, th) = p.at(t);
                k * (th - theta) + c * (wr - omega)
            }
            Drive::Pi { torque, .. } => *torque,
            Drive::Induction(m) => m.torque_nm(x),
        }
    }

    /// State derivatives.
    pub fn derivatives(&self, omega: f64, x: &[f64], dx: &mut [f64]) {
        if let Drive::Induction(m) = self {
            m.derivatives(x, omega, dx);
        }
    }

    /// Hold the torque `tau` [N m] (a PI drive; the others have no held torque).
    pub fn hold_torque(&mut self, tau: f64) {
        if let Drive::Pi { torque, .. } = self {
            *torque = tau;
        }
    }

    /// Preset a PI drive so that its first sample, at `t = 0` and speed `omega0`
    /// [rad/s], gives the torque `tau` [N m]: the integral `I_0 = (tau - kp e_0) / ki
    /// - e_0 h_s`, `e_0 = omega_ref(0) - omega0` ([`SpeedPi::update`] adds `e_0 h_s`
    /// first). Refused if `tau` is beyond the drive's torque limit.
    pub fn preset_torque(&mut self, tau: f64, omega0: f64) -> std::result::Result<(), String> {
        if let Drive::Pi {
            profile,
            pi,
            torque,
        } = self
        {
            if tau.abs() >= pi.limit {
                return Err(format!(
                    "start = \"static\" needs {tau:.4} N m from this drive, beyond its \
                     torque_limit_nm = {}",
                    pi.limit
                ));
            }
            let e0 = profile.at(0.0).0 - omega0;
            pi.integral = (tau - pi.kp * e0) / pi.ki - e0 * pi.sample;
            *torque = tau;
        }
        Ok(())
    }

    /// One control sample at `t`.
    pub fn sample(&mut self, t: f64, omega: f64, x: &[f64]) {
        match self {
            Drive::Speed(..) | Drive::SpeedTable(..) => {}
            Drive::Pi {
                profile,
                pi,
                torque,
            } => {
                let (wr, _) = profile.at(t);
                *torque = pi.update(wr - omega);
            }
            Drive::Induction(m) => m.sample(t, x, omega),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{SpeedProfile, SpeedTable};

    #[test]
    fn speed_table_angle_is_the_integral_of_its_speed() {
        // w(t) = 3 + 2 sin t sampled unevenly: the reference is linear between samples
        // and its angle their exact integral (midpoint sums on a fine grid), held
        // outside; bad samples are named
        let t: Vec<f64> = (0..40)
            .map(|i| 0.1 * i as f64 + 0.003 * (i % 3) as f64)
            .collect();
        let w: Vec<f64> = t.iter().map(|x| 3.0 + 2.0 * x.sin()).collect();
        let p = SpeedTable::new(&t, &w, "drive").unwrap();
        assert_eq!(p.at(t[7]).0, w[7]);
        let mid = 0.5 * (t[7] + t[8]);
        assert!((p.at(mid).0 - 0.5 * (w[7] + w[8])).abs() < 1e-12);
        let (n, t_end) = (400_000, 4.5);
        let dt = (t_end - t[0]) / n as f64;
        let mut th = 0.0;
        for i in 0..n {
            th += p.at(t[0] + (i as f64 + 0.5) * dt).0 * dt;
        }
        assert!(
            (th - p.at(t_end).1).abs() < 1e-8,
            "{th} vs {}",
            p.at(t_end).1
        );
        let mut bad = t.clone();
        bad[5] = bad[4];
        let e = SpeedTable::new(&bad, &w, "drive").unwrap_err().to_string();
        assert!(e.contains("time_s[5]"), "{e}");
        let e = SpeedTable::new(&t[..3], &w, "drive")
            .unwrap_err()
            .to_string();
        assert!(e.contains("one length"), "{e}");
    }

    #[test]
    fn speed_profile_angle_is_the_integral_of_its_speed() {
        let p = SpeedProfile {
            speed: 3.0,
            ramp: 0.4,
            stop_at: Some(2.0),
            stop_ramp: 0.25,
        };
        // midpoint quadrature of omega_ref against theta_ref
        let n = 200_000;
        let dt = 3.0 / n as f64;
        let mut th = 0.0;
        for i in 0..n {
            th += p.at((i as f64 + 0.5) * dt).0 * dt;
            if i % 20_000 == 19_999 {
                let t = (i + 1) as f64 * dt;
                assert!((th - p.at(t).1).abs() < 1e-6, "{t}: {th} vs {}", p.at(t).1);
            }
        }
        // closed form of the final angle: w (t_stop - ramp / 2 + stop_ramp / 2)
        assert!((p.at(3.0).1 - 3.0 * (2.0 - 0.2 + 0.125)).abs() < 1e-12);
        assert_eq!(p.at(2.5).0, 0.0);
        assert_eq!(p.at(1.0).0, 3.0);
    }
}
