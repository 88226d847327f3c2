//! The ADAMS IMPACT contact force law (seed 001, Li et al., Table 1 and Eq. 12), used
//! by the contact path's tooth pairs and named in a drivetrain mesh's `contact` table:
//!
//! `F = k delta^e + STEP(delta, 0, 0, d_max, c_max) d(delta)/dt`, `F >= 0`,
//!
//! penetration `delta` [m], stiffness `k` [N/m^e], exponent `e` [-], damping rising by
//! ADAMS's cubic STEP from 0 at contact to `c_max` [N s/m] at the depth `d_max` [m].

use crate::error::{Error, Result};
use serde::Deserialize;

/// ADAMS IMPACT force law.
#[derive(Debug, Clone, Copy, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ImpactLaw {
    /// Stiffness k [N/m^e].
    pub stiffness: f64,
    /// Force exponent e [-].
    pub exponent: f64,
    /// Maximum damping c_max [N s/m].
    pub max_damping_n_s_per_m: f64,
    /// Penetration at which the damping reaches c_max [m].
    pub damping_depth_m: f64,
}

/// ADAMS's cubic `STEP(x, x0, 0, x1, 1) = h^2 (3 - 2 h)`, `h = (x - x0)/(x1 - x0)`
/// clamped to [0, 1]: the damping ramp of IMPACT and the speed-drive ramps.
pub fn adams_step(x: f64, x0: f64, x1: f64) -> f64 {
    let h = ((x - x0) / (x1 - x0)).clamp(0.0, 1.0);
    h * h * (3.0 - 2.0 * h)
}

impl ImpactLaw {
    /// Contact force [N] at penetration `depth_m` > 0 and penetration rate [m/s],
    /// and its elastic part `k delta^e` [N] (0, 0 out of contact).
    pub fn force_parts_n(&self, depth_m: f64, rate_m_s: f64) -> (f64, f64) {
        if depth_m <= 0.0 {
            return (0.0, 0.0);
        }
        let c = self.max_damping_n_s_per_m * adams_step(depth_m, 0.0, self.damping_depth_m);
        let elastic = self.stiffness * depth_m.powf(self.exponent);
        ((elastic + c * rate_m_s).max(0.0), elastic)
    }

    /// Contact force [N] at penetration `depth_m` > 0 and penetration rate [m/s].
    pub fn force_n(&self, depth_m: f64, rate_m_s: f64) -> f64 {
        self.force_parts_n(depth_m, rate_m_s).0
    }

    /// Check the law: `k`, `e`, `d_max` positive and finite, `c_max >= 0`; errors name
    /// `what.<key>`.
    pub fn validate(&self, what: &str) -> Result<()> {
        for (v, n) in [
            (self.stiffness, "stiffness"),
            (self.exponent, "exponent"),
            (self.damping_depth_m, "damping_depth_m"),
        ] {
            if !(v > 0.0 && v.is_finite()) {
                return Err(Error::param(
                    format!("{what}.{n}"),
                    format!("must be positive, got {v}"),
                ));
            }
        }
        if !(self.max_damping_n_s_per_m >= 0.0 && self.max_damping_n_s_per_m.is_finite()) {
            return Err(Error::param(
                format!("{what}.max_damping_n_s_per_m"),
                "must be >= 0",
            ));
        }
        Ok(())
    }
}
