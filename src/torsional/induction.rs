//! Induction machine (fifth-order model) under direct torque control (seed 000,
//! Fig. 4, after its reference [1]: Takahashi-Noguchi DTC).
//!
//! **Machine.** Stationary (alpha, beta) frame, amplitude-invariant space vectors,
//! states the stator and rotor flux linkages `psi_s`, `psi_r` [Wb]; the fifth state
//! is the rotor speed, an inertia of the torsional model:
//!
//! - `d psi_s / dt = u_s - R_s i_s`
//! - `d psi_r / dt = -R_r i_r + j p omega_m psi_r`
//! - `[psi_s; psi_r] = [L_s L_m; L_m L_r] [i_s; i_r]`, `L_s = L_ls + L_m`, `L_r = L_lr + L_m`
//! - `T_e = 3/2 p (psi_s x i_s) = 3/2 p (psi_sa i_sb - psi_sb i_sa)` [N m]
//!
//! with `p` pole pairs and `omega_m` the rotor speed [rad/s]. Seed 000's Table 1 gives
//! R_s 0.1846 ohm, R_r 0.2153 ohm, L_s 0.0018 H, L_r 0.0018 H, L_m 0.0653 H; we read
//! its L_s and L_r as leakage inductances (they are 3 % of L_m; as total inductances the
//! machine could not exist, L_s L_r < L_m^2).
//!
//! **Control** (sampled every `sample_s`; the inverter holds its voltage vector
//! between samples):
//! 1. torque and flux estimator: `psi_s` and `T_e` from the machine state (an ideal
//!    estimator; seed 000's "torque & flux calculator" from measured currents and
//!    voltages is not modelled);
//! 2. two-level flux comparator with band `+-flux_band_wb` around `flux_ref_wb`;
//! 3. three-level torque comparator with band `+-torque_band_nm` around the reference
//!    `T*` (+1 above the band, -1 below, 0 once the error changes sign);
//! 4. sector finder: six 60 degree sectors, sector 1 centred on the alpha axis;
//! 5. switching table: flux up, torque up/zero/down -> `V_(N+1)` / zero / `V_(N-1)`;
//!    flux down -> `V_(N+2)` / zero / `V_(N-2)`; `V_k = 2/3 U_dc e^(j (k-1) pi/3)`.
//!
//! The torque reference comes from a PI speed controller (`T* = kp e + ki int e`,
//! clamped to `+-torque_limit_nm`, integration stopped while clamped) or is given.

use crate::error::{Error, Result};
use serde::Deserialize;

/// An induction motor under DTC, in a torsional model file (`[[drives]]` with
/// `kind = "induction_dtc"`). Defaults marked *assumed* are not in seed 000.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InductionDtcSpec {
    /// Name (output columns `torque:<name>`, `current:<name>`, `flux:<name>`).
    pub name: String,
    /// The rotor inertia it drives.
    pub rotor: String,
    /// Stator resistance [ohm].
    pub stator_resistance_ohm: f64,
    /// Rotor resistance referred to the stator [ohm].
    pub rotor_resistance_ohm: f64,
    /// Stator leakage inductance [H].
    pub stator_leakage_h: f64,
    /// Rotor leakage inductance [H].
    pub rotor_leakage_h: f64,
    /// Magnetising inductance [H].
    pub magnetizing_h: f64,
    /// Pole pairs (assumed 2: a four-pole machine).
    #[serde(default = "default_pole_pairs")]
    pub pole_pairs: u32,
    /// DC link voltage [V] (assumed 540 V: a rectified 380 V supply).
    #[serde(default = "default_dc_link")]
    pub dc_link_v: f64,
    /// Stator flux reference [Wb] (assumed 0.95 Wb: 220 V rms per phase at 50 Hz,
    /// `sqrt(2) 220 / (2 pi 50) = 0.99`, less the stator drop).
    #[serde(default = "default_flux")]
    pub flux_ref_wb: f64,
    /// Flux hysteresis half-band [Wb] (assumed 0.01 Wb).
    #[serde(default = "default_flux_band")]
    pub flux_band_wb: f64,
    /// Torque hysteresis half-band [N m] (assumed 2 N m).
    #[serde(default = "default_torque_band")]
    pub torque_band_nm: f64,
    /// Control sampling period [s] (assumed 25 us).
    #[serde(default = "default_sample")]
    pub sample_s: f64,
    /// Torque limit of the speed controller [N m].
    pub torque_limit_nm: f64,
    /// Speed reference [rad/s] (a PI speed loop); or give `torque_ref_nm`.
    #[serde(default)]
    pub speed_ref_rad_s: Option<f64>,
    /// Time to ramp the speed reference from 0 [s].
    #[serde(default)]
    pub speed_ramp_s: f64,
    /// Speed controller proportional gain [N m s/rad].
    #[serde(default)]
    pub speed_kp: f64,
    /// Speed controller integral gain [N m/rad].
    #[serde(default)]
    pub speed_ki: f64,
    /// A fixed torque reference [N m] instead of the speed loop.
    #[serde(default)]
    pub torque_ref_nm: Option<f64>,
}

fn default_pole_pairs() -> u32 {
    2
}
fn default_dc_link() -> f64 {
    540.0
}
fn default_flux() -> f64 {
    0.95
}
fn default_flux_band() -> f64 {
    0.01
}
fn default_torque_band() -> f64 {
    2.0
}
fn default_sample() -> f64 {
    25e-6
}

/// The machine and its controller, ready to run.
#[derive(Debug, Clone)]
pub struct InductionDtc {
    /// The spec.
    pub spec: InductionDtcSpec,
    ls: f64,
    lr: f64,
    lm: f64,
    det: f64,
    /// Held stator voltage (alpha, beta) [V].
    pub voltage_v: [f64; 2],
    /// Flux comparator output (1: raise, 0: lower).
    flux_up: bool,
    /// Torque comparator output (-1, 0, 1).
    torque_dir: i8,
    pi: super::speed_pi::SpeedPi,
    /// Torque reference of the last sample [N m].
    pub torque_ref_nm: f64,
    /// Number of changes of the voltage vector.
    pub switchings: u64,
    last_vector: usize,
}

impl InductionDtc {
    /// Check the parameters (`by` names the drive in errors).
    pub fn new(spec: &InductionDtcSpec, by: &str) -> Result<Self> {
        for (v, n) in [
            (spec.stator_resistance_ohm, "stator_resistance_ohm"),
            (spec.rotor_resistance_ohm, "rotor_resistance_ohm"),
            (spec.stator_leakage_h, "stator_leakage_h"),
            (spec.rotor_leakage_h, "rotor_leakage_h"),
            (spec.magnetizing_h, "magnetizing_h"),
            (spec.dc_link_v, "dc_link_v"),
            (spec.flux_ref_wb, "flux_ref_wb"),
            (spec.flux_band_wb, "flux_band_wb"),
            (spec.torque_band_nm, "torque_band_nm"),
            (spec.sample_s, "sample_s"),
            (spec.torque_limit_nm, "torque_limit_nm"),
        ] {
            if !(v > 0.0 && v.is_finite()) {
                return Err(Error::param(
                    format!("{by}.{n}"),
                    format!("must be > 0, got {v}"),
                ));
            }
        }
        if spec.pole_pairs == 0 {
            return Err(Error::param(format!("{by}.pole_pairs"), "must be >= 1"));
        }
        match (spec.speed_ref_rad_s, spec.torque_ref_nm) {
            (Some(w), None) => {
                if !w.is_finite() || !(spec.speed_kp > 0.0) || !(spec.speed_ki >= 0.0) {
                    return Err(Error::param(
                        format!("{by}.speed_kp"),
                        "a speed loop needs a finite speed_ref_rad_s, speed_kp > 0 and speed_ki >= 0",
                    ));
                }
                if !(spec.speed_ramp_s >= 0.0) {
                    return Err(Error::param(format!("{by}.speed_ramp_s"), "must be >= 0"));
                }
            }
            (None, Some(t)) if t.is_finite() => {}
            _ => {
                return Err(Error::param(
                    by,
                    "give either speed_ref_rad_s (with speed_kp, speed_ki) or torque_ref_nm",
                ))
            }
        }
        let ls = spec.stator_leakage_h + spec.magnetizing_h;
        let lr = spec.rotor_leakage_h + spec.magnetizing_h;
        let lm = spec.magnetizing_h;
        Ok(InductionDtc {
            spec: spec.clone(),
            ls,
            lr,
            lm,
            det: ls * lr - lm * lm,
            voltage_v: [0.0; 2],
            flux_up: true,
            torque_dir: 0,
            pi: super::speed_pi::SpeedPi {
                kp: spec.speed_kp,
                ki: spec.speed_ki,
                limit: spec.torque_limit_nm,
                sample: spec.sample_s,
                integral: 0.0,
            },
            torque_ref_nm: 0.0,
            switchings: 0,
            last_vector: 0,
        })
    }

    /// Stator and rotor currents `(i_s, i_r)` [A] from the fluxes `x = [psi_s, psi_r]`.
    pub fn currents(&self, x: &[f64]) -> ([f64; 2], [f64; 2]) {
        let (s, r) = ([x[0], x[1]], [x[2], x[3]]);
        let is = [
            (self.lr * s[0] - self.lm * r[0]) / self.det,
            (self.lr * s[1] - self.lm * r[1]) / self.det,
        ];
        let ir = [
            (self.ls * r[0] - self.lm * s[0]) / self.det,
            (self.ls * r[1] - self.lm * s[1]) / self.det,
        ];
        (is, ir)
    }

    /// Electromagnetic torque [N m] from the fluxes.
    pub fn torque_nm(&self, x: &[f64]) -> f64 {
        let (is, _) = self.currents(x);
        1.5 * self.spec.pole_pairs as f64 * (x[0] * is[1] - x[1] * is[0])
    }

    /// RMS phase current [A] (amplitude-invariant vectors: `|i_s| / sqrt 2`).
    pub fn rms_current_a(&self, x: &[f64]) -> f64 {
        let (is, _) = self.currents(x);
        (is[0] * is[0] + is[1] * is[1]).sqrt() / std::f64::consts::SQRT_2
    }

    /// Flux derivatives `dx` at rotor speed `omega_m` [rad/s] under the held voltage.
    pub fn derivatives(&self, x: &[f64], omega_m: f64, dx: &mut [f64]) {
        let (is, ir) = self.currents(x);
        let we = self.spec.pole_pairs as f64 * omega_m;
        dx[0] = self.voltage_v[0] - self.spec.stator_resistance_ohm * is[0];
        dx[1] = self.voltage_v[1] - self.spec.stator_resistance_ohm * is[1];
        dx[2] = -self.spec.rotor_resistance_ohm * ir[0] - we * x[3];
        dx[3] = -self.spec.rotor_resistance_ohm * ir[1] + we * x[2];
    }

    /// The speed reference at time `t` [rad/s].
    pub fn speed_ref(&self, t: f64) -> Option<f64> {
        self.spec.speed_ref_rad_s.map(|w| {
            if self.spec.speed_ramp_s > 0.0 && t < self.spec.speed_ramp_s {
                w * t / self.spec.speed_ramp_s
            } else {
                w
            }
        })
    }

    /// One control sample at time `t` with fluxes `x` and rotor speed `omega_m`:
    /// speed loop, comparators, sector, switching table; sets the held voltage.
    pub fn sample(&mut self, t: f64, x: &[f64], omega_m: f64) {
        self.torque_ref_nm = match self.speed_ref(t) {
            Some(w) => self.pi.update(w - omega_m),
            None => self.spec.torque_ref_nm.unwrap_or(0.0),
        };
        let flux = (x[0] * x[0] + x[1] * x[1]).sqrt();
        if flux < self.spec.flux_ref_wb - self.spec.flux_band_wb {
            self.flux_up = true;
        } else if flux > self.spec.flux_ref_wb + self.spec.flux_band_wb {
            self.flux_up = false;
        }
        let e = self.torque_ref_nm - self.torque_nm(x);
        let band = self.spec.torque_band_nm;
        if e > band {
            self.torque_dir = 1;
        } else if e < -band {
            self.torque_dir = -1;
        } else if (self.torque_dir == 1 && e <= 0.0) || (self.torque_dir == -1 && e >= 0.0) {
            self.torque_dir = 0;
        }
        let angle = x[1].atan2(x[0]);
        let third = std::f64::consts::PI / 3.0;
        // sector 0..5, sector 0 centred on the alpha axis
        let sector = (((angle + 0.5 * third) / third).floor() as i64).rem_euclid(6);
        let step: i64 = match (self.flux_up, self.torque_dir) {
            (_, 0) => 0,
            (true, 1) => 1,
            (true, _) => -1,
            (false, 1) => 2,
            (false, _) => -2,
        };
        let vector = if step == 0 {
            0
        } else {
            ((sector + step).rem_euclid(6) + 1) as usize
        };
        if vector != self.last_vector {
            self.switchings += 1;
            self.last_vector = vector;
        }
        self.voltage_v = if vector == 0 {
            [0.0, 0.0]
        } else {
            let a = (vector - 1) as f64 * third;
            let u = 2.0 / 3.0 * self.spec.dc_link_v;
            [u * a.cos(), u * a.sin()]
        };
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec() -> InductionDtcSpec {
        toml::from_str(
            r#"name = "m"
rotor = "r"
stator_resistance_ohm = 0.1846
rotor_resistance_ohm = 0.2153
stator_leakage_h = 0.0018
rotor_leakage_h = 0.0018
magnetizing_h = 0.0653
torque_limit_nm = 300
torque_ref_nm = 50
"#,
        )
        .unwrap()
    }

    #[test]
    fn torque_is_the_cross_product_of_fluxes() {
        // T_e = 3/2 p L_m / D (psi_r x psi_s): an independent form of the same torque
        let m = InductionDtc::new(&spec(), "d").unwrap();
        let x = [0.9, 0.2, 0.7, -0.1];
        let d = m.det;
        let alt = 1.5 * 2.0 * m.lm / d * (x[2] * x[1] - x[3] * x[0]);
        assert!((m.torque_nm(&x) - alt).abs() < 1e-9 * alt.abs());
    }
}
