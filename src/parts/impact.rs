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
        let (f, elastic, _, _) = self.force_and_slopes(depth_m, rate_m_s);
        (f, elastic)
    }

    /// The force of [`ImpactLaw::force_parts_n`] with its slopes for an implicit step:
    /// `(F, k delta^e, dF/d delta, dF/d rate)` [N, N, N/m, N s/m], from the same
    /// expression, `dF/d delta = k e delta^(e-1) + c_max STEP'(delta) rate` and `dF/d
    /// rate = c_max STEP(delta)` with `STEP'(x) = 6 h (1 - h) / d_max` inside the ramp
    /// (`h = x / d_max`); all zero out of contact or where the force is clipped at 0.
    pub fn force_and_slopes(&self, depth_m: f64, rate_m_s: f64) -> (f64, f64, f64, f64) {
        if depth_m <= 0.0 {
            return (0.0, 0.0, 0.0, 0.0);
        }
        let d = self.damping_depth_m;
        let h = (depth_m / d).clamp(0.0, 1.0);
        let step = adams_step(depth_m, 0.0, d);
        let step_slope = if h < 1.0 {
            6.0 * h * (1.0 - h) / d
        } else {
            0.0
        };
        let c = self.max_damping_n_s_per_m * step;
        let elastic = self.stiffness * depth_m.powf(self.exponent);
        let f = elastic + c * rate_m_s;
        if f <= 0.0 {
            return (0.0, elastic, 0.0, 0.0);
        }
        let df_ddepth =
            self.exponent * elastic / depth_m + self.max_damping_n_s_per_m * step_slope * rate_m_s;
        (f, elastic, df_ddepth, c)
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

/// One body's elastic constants for [`hertz_impact_stiffness`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Elastic {
    /// Young's modulus E [Pa].
    pub youngs_modulus_pa: f64,
    /// Poisson's ratio nu [-].
    pub poisson: f64,
}

/// The IMPACT stiffness of two cylinders in line contact by seed 001's Eq. 12,
/// `k = 4/3 R^(1/2) E*` [N/m^1.5, the Hertz exponent e = 1.5], with the equivalent
/// radius `R = r1 r2 / (r1 + r2)` [m] of the two pitch radii (as seed 001's Table 1
/// lists them) and the contact modulus `1/E* = (1 - nu1^2)/E1 + (1 - nu2^2)/E2` [Pa].
/// Errors name the radius or constant at fault.
pub fn hertz_impact_stiffness(r1_m: f64, r2_m: f64, a: Elastic, b: Elastic) -> Result<f64> {
    for (v, n) in [(r1_m, "r1_m"), (r2_m, "r2_m")] {
        if !(v > 0.0 && v.is_finite()) {
            return Err(Error::param(
                n,
                format!("must be a positive radius [m], got {v}"),
            ));
        }
    }
    for (m, n) in [(a, "first body"), (b, "second body")] {
        if !(m.youngs_modulus_pa > 0.0 && m.youngs_modulus_pa.is_finite()) {
            return Err(Error::param(
                format!("{n}.youngs_modulus_pa"),
                format!("must be positive, got {}", m.youngs_modulus_pa),
            ));
        }
        if !(m.poisson > -1.0 && m.poisson <= 0.5) {
            return Err(Error::param(
                format!("{n}.poisson"),
                format!("must be in (-1, 0.5], got {}", m.poisson),
            ));
        }
    }
    let r = r1_m * r2_m / (r1_m + r2_m);
    let e_star = 1.0
        / ((1.0 - a.poisson * a.poisson) / a.youngs_modulus_pa
            + (1.0 - b.poisson * b.poisson) / b.youngs_modulus_pa);
    Ok(4.0 / 3.0 * r.sqrt() * e_star)
}

#[cfg(test)]
mod tests {
    use super::ImpactLaw;

    #[test]
    fn slopes_are_the_derivatives_of_the_force() {
        // central differences of the force itself, inside the damping ramp and beyond,
        // compressing and opening
        let law = ImpactLaw {
            stiffness: 4.7e9,
            exponent: 1.5,
            max_damping_n_s_per_m: 20.0,
            damping_depth_m: 1e-7,
        };
        for depth in [2e-8, 5e-8, 9e-8, 3e-7, 2e-6] {
            for rate in [-1e-3, -1e-5, 0.0, 1e-5, 1e-3] {
                let (f, _, dd, dr) = law.force_and_slopes(depth, rate);
                if f <= 0.0 {
                    continue;
                }
                let (hd, hr) = (1e-6 * depth, 1e-6 * rate.abs().max(1e-6));
                let nd =
                    (law.force_n(depth + hd, rate) - law.force_n(depth - hd, rate)) / (2.0 * hd);
                let nr =
                    (law.force_n(depth, rate + hr) - law.force_n(depth, rate - hr)) / (2.0 * hr);
                assert!(
                    (dd - nd).abs() <= 1e-5 * nd.abs().max(1.0),
                    "d/ddepth at {depth} {rate}: {dd} vs {nd}"
                );
                assert!(
                    (dr - nr).abs() <= 1e-5 * nr.abs().max(1e-3),
                    "d/drate at {depth} {rate}: {dr} vs {nr}"
                );
            }
        }
        // out of contact, and clipped at zero (opening fast inside the ramp)
        assert_eq!(law.force_and_slopes(-1e-9, 1.0), (0.0, 0.0, 0.0, 0.0));
        let (f, _, dd, dr) = law.force_and_slopes(5e-8, -10.0);
        assert_eq!((f, dd, dr), (0.0, 0.0, 0.0));
    }
}
