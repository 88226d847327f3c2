//! Bearings: linear springs between a shaft node and a housing node (or ground),
//! radial (x, y), axial (z) and tilting (rx, ry); the shaft's spin (rz) is free.
//!
//! With the housing reduced to its bore masters, a bearing spring `k_b` and the
//! housing's bore stiffness `k_g` act in series, so the support stiffness the shaft
//! sees is `k = k_b k_g / (k_b + k_g)` (seed 002, Wang & Zhou 2025, Eq. 5). Nothing
//! here computes that formula: it emerges from the assembly (tested).
//!
//! A ball bearing's radial stiffness can be computed from its geometry and load
//! ([`BallBearing`]) by Palmgren's point-contact deflection and Stribeck's load
//! distribution. [`merge_supports`] implements seed 002's merged bearing holes
//! (Eqs. 6-7).

use crate::error::{Error, Result};
use serde::Deserialize;

/// A deep-groove or angular-contact ball bearing, for its stiffness at a load.
#[derive(Debug, Clone, Copy, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct BallBearing {
    /// Number of balls Z.
    pub balls: u32,
    /// Ball diameter D_w [m].
    pub ball_diameter_m: f64,
    /// Contact angle alpha [deg] (0 for a deep-groove bearing).
    #[serde(default)]
    pub contact_angle_deg: f64,
    /// Radial load F_r at which the stiffness is taken [N].
    pub radial_load_n: f64,
    /// Axial load F_a [N] (angular-contact bearings: gives the axial stiffness).
    pub axial_load_n: Option<f64>,
}

impl BallBearing {
    /// Palmgren's elastic approach of the most loaded ball [m] under a ball load
    /// `q_n` [N]: `delta = 4.4e-4 (Q^2 / D_w)^(1/3)` with delta in mm, Q in N and
    /// D_w in mm (Palmgren, *Ball and Roller Bearing Engineering*, 1959; steel on
    /// steel, point contact, both raceways).
    pub fn ball_approach_m(&self, q_n: f64) -> f64 {
        let dw_mm = self.ball_diameter_m * 1e3;
        4.4e-4 * (q_n * q_n / dw_mm).cbrt() * 1e-3
    }

    fn check(&self, what: &str) -> Result<()> {
        if self.balls < 3 {
            return Err(Error::param(
                format!("{what}.ball.balls"),
                "needs at least 3 balls",
            ));
        }
        if !(self.ball_diameter_m > 0.0 && self.ball_diameter_m < 0.2) {
            return Err(Error::param(
                format!("{what}.ball.ball_diameter_m"),
                format!(
                    "{} m is not a ball diameter (0 < D_w < 0.2 m)",
                    self.ball_diameter_m
                ),
            ));
        }
        if !(self.contact_angle_deg >= 0.0 && self.contact_angle_deg < 60.0) {
            return Err(Error::param(
                format!("{what}.ball.contact_angle_deg"),
                "must be in [0, 60) deg",
            ));
        }
        if !(self.radial_load_n > 0.0 && self.radial_load_n.is_finite()) {
            return Err(Error::param(
                format!("{what}.ball.radial_load_n"),
                "must be > 0: an unloaded ball bearing has no linear stiffness (F ~ delta^1.5)",
            ));
        }
        Ok(())
    }

    /// Radial stiffness [N/m] at `radial_load_n`: the most loaded ball carries
    /// `Q = 4.37 F_r / (Z cos alpha)` (Stribeck, zero clearance), the radial
    /// displacement is `delta_r = delta(Q) / cos alpha`, and since
    /// `F_r ~ delta_r^(3/2)` the tangent stiffness is `k_r = 1.5 F_r / delta_r`.
    pub fn radial_stiffness_n_per_m(&self, what: &str) -> Result<f64> {
        self.check(what)?;
        let c = self.contact_angle_deg.to_radians().cos();
        let q = 4.37 * self.radial_load_n / (self.balls as f64 * c);
        let dr = self.ball_approach_m(q) / c;
        Ok(1.5 * self.radial_load_n / dr)
    }

    /// Axial stiffness [N/m] of an angular-contact bearing at `axial_load_n`:
    /// every ball carries `Q = F_a / (Z sin alpha)`, `delta_a = delta(Q) / sin alpha`,
    /// `k_a = 1.5 F_a / delta_a`. `None` for a deep-groove bearing (alpha = 0).
    pub fn axial_stiffness_n_per_m(&self, what: &str) -> Result<Option<f64>> {
        self.check(what)?;
        let (Some(fa), true) = (self.axial_load_n, self.contact_angle_deg > 0.0) else {
            return Ok(None);
        };
        if !(fa > 0.0 && fa.is_finite()) {
            return Err(Error::param(
                format!("{what}.ball.axial_load_n"),
                "must be > 0",
            ));
        }
        let s = self.contact_angle_deg.to_radians().sin();
        let q = fa / (self.balls as f64 * s);
        Ok(Some(1.5 * fa / (self.ball_approach_m(q) / s)))
    }
}

/// A bearing in a model file: `[[bearings]]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BearingSpec {
    /// Name (for reports).
    pub name: String,
    /// The shaft node (inner ring).
    pub shaft_node: String,
    /// The housing node (outer ring), for example a bore master of a housing FE
    /// body; omitted: the outer ring is grounded.
    pub housing_node: Option<String>,
    /// Radial stiffness, x and y [N/m]; or give `ball`.
    pub radial_n_per_m: Option<f64>,
    /// Axial stiffness, z [N/m]; 0 or omitted: axially free (unless `ball` gives it).
    pub axial_n_per_m: Option<f64>,
    /// Tilting stiffness, rx and ry [N m/rad] (default 0: free).
    #[serde(default)]
    pub tilt_nm_per_rad: f64,
    /// Compute the radial (and for alpha > 0 the axial) stiffness from a ball bearing.
    pub ball: Option<BallBearing>,
}

/// Stiffness of a bearing per DOF `ux uy uz rx ry rz` [N/m, N m/rad].
pub fn bearing_stiffness(b: &BearingSpec, what: &str) -> Result<[f64; 6]> {
    let kr = match (b.radial_n_per_m, &b.ball) {
        (Some(_), Some(_)) => {
            return Err(Error::param(
                format!("{what}.radial_n_per_m"),
                "give either radial_n_per_m or ball, not both",
            ))
        }
        (Some(k), None) => k,
        (None, Some(ball)) => ball.radial_stiffness_n_per_m(what)?,
        (None, None) => {
            return Err(Error::param(
                format!("{what}.radial_n_per_m"),
                "required (or give `ball` to compute it)",
            ))
        }
    };
    if !(kr > 0.0 && kr.is_finite()) {
        return Err(Error::param(
            format!("{what}.radial_n_per_m"),
            format!("{kr} must be > 0"),
        ));
    }
    let ka = match (b.axial_n_per_m, &b.ball) {
        (Some(k), _) => k,
        (None, Some(ball)) => ball.axial_stiffness_n_per_m(what)?.unwrap_or(0.0),
        (None, None) => 0.0,
    };
    if !(ka >= 0.0 && ka.is_finite()) {
        return Err(Error::param(
            format!("{what}.axial_n_per_m"),
            "must be >= 0",
        ));
    }
    let kt = b.tilt_nm_per_rad;
    if !(kt >= 0.0 && kt.is_finite()) {
        return Err(Error::param(
            format!("{what}.tilt_nm_per_rad"),
            "must be >= 0",
        ));
    }
    Ok([kr, kr, ka, kt, kt, 0.0])
}

/// A support point of a shaft on the housing, one direction: position along the
/// line joining the holes [m] and total (bearing + housing in series) stiffness [N/m].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SupportPoint {
    /// Position [m].
    pub position_m: f64,
    /// Support stiffness [N/m].
    pub stiffness_n_per_m: f64,
}

/// Seed 002's merged bearing holes: two support points replaced by one.
/// Eq. 6: the equivalent stiffness is the sum, `k_e = k_1 + k_2`. Eq. 7 (the
/// housing part between the holes taken as rigid): the equivalent hole moves as
/// the rigid line through the two holes, `y_e = y_1 + (y_2 - y_1)(x_e - x_1)/(x_2 - x_1)`.
/// We put the equivalent hole at the stiffness centre
/// `x_e = (k_1 x_1 + k_2 x_2) / (k_1 + k_2)`, where a force causes no rotation, so
/// the merge is exact for a rigid body on the two supports (tested).
pub fn merge_supports(a: SupportPoint, b: SupportPoint) -> Result<SupportPoint> {
    let k = a.stiffness_n_per_m + b.stiffness_n_per_m;
    if !(a.stiffness_n_per_m > 0.0 && b.stiffness_n_per_m > 0.0 && k.is_finite()) {
        return Err(Error::param(
            "merge_supports",
            "support stiffnesses must be > 0",
        ));
    }
    if !(a.position_m - b.position_m).is_normal() {
        return Err(Error::param(
            "merge_supports",
            "the two holes are at the same position",
        ));
    }
    Ok(SupportPoint {
        position_m: (a.stiffness_n_per_m * a.position_m + b.stiffness_n_per_m * b.position_m) / k,
        stiffness_n_per_m: k,
    })
}

/// Eq. 7 of seed 002: deformation of the merged hole at `x_e` [m] from the
/// deformations `y_1`, `y_2` [m] of the original holes at `x_1`, `x_2`.
pub fn merged_deformation_m(
    a: SupportPoint,
    y1_m: f64,
    b: SupportPoint,
    y2_m: f64,
    x_e_m: f64,
) -> f64 {
    y1_m + (y2_m - y1_m) * (x_e_m - a.position_m) / (b.position_m - a.position_m)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn palmgren_stiffness_follows_the_three_halves_law() {
        // 6207-like: 9 balls of 11.1 mm
        let mut b = BallBearing {
            balls: 9,
            ball_diameter_m: 11.1e-3,
            contact_angle_deg: 0.0,
            radial_load_n: 1000.0,
            axial_load_n: None,
        };
        let k1 = b.radial_stiffness_n_per_m("b").unwrap();
        b.radial_load_n = 8000.0;
        let k8 = b.radial_stiffness_n_per_m("b").unwrap();
        // k ~ F^(1/3): eight times the load, twice the stiffness
        assert!((k8 / k1 - 2.0).abs() < 1e-12);
        // the tangent stiffness is the slope of F(delta): finite difference
        let f = |d: f64| -> f64 {
            // invert delta_r(F) = 4.4e-4 ((4.37 F / Z)^2 / Dw_mm)^(1/3) mm
            let dmm = d * 1e3;
            (dmm / 4.4e-4).powf(1.5) * (11.1f64).sqrt() * 9.0 / 4.37
        };
        let d8 = b.ball_approach_m(4.37 * 8000.0 / 9.0);
        assert!((f(d8) - 8000.0).abs() < 1e-6 * 8000.0);
        let h = 1e-9;
        let slope = (f(d8 + h) - f(d8 - h)) / (2.0 * h);
        assert!((slope - k8).abs() < 1e-5 * k8, "{slope} vs {k8}");
        // magnitude: ~1e8 N/m at a few kN (typical catalogue range 1e8..1e9)
        assert!(k8 > 5e7 && k8 < 1e9, "{k8}");
    }

    #[test]
    fn merged_holes_are_exact_for_a_rigid_body() {
        // a rigid beam on two supports, loaded by F at the stiffness centre: pure
        // translation y = F / (k1 + k2) at both holes; the merged support gives the
        // same, and Eq. 7 interpolates the holes' deformations to it
        let a = SupportPoint {
            position_m: 0.0,
            stiffness_n_per_m: 2e8,
        };
        let b = SupportPoint {
            position_m: 0.3,
            stiffness_n_per_m: 6e8,
        };
        let e = merge_supports(a, b).unwrap();
        assert!((e.position_m - 0.225).abs() < 1e-15);
        // general load F at x: rigid beam solution y(x) = y0 + theta x
        let (f, xf) = (1e4, 0.1);
        // equilibrium: k1 y1 + k2 y2 = F, k2 y2 x2 = F xf (moments about 0)
        let y2 = f * xf / (b.stiffness_n_per_m * b.position_m);
        let y1 = (f - b.stiffness_n_per_m * y2) / a.stiffness_n_per_m;
        let ye = merged_deformation_m(a, y1, b, y2, e.position_m);
        // the merged support under the same force (translation stiffness exact)
        assert!((ye - f / e.stiffness_n_per_m).abs() < 1e-12 * ye.abs());
    }
}
