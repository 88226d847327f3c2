//! The gear-mesh force law: dead zone of the backlash, no tension, and a contact
//! damping that fades in with the penetration.
//!
//! With the mesh compression `delta` [m] along the line of action (positive when the
//! drive flanks press) and the backlash `b >= 0` [m], the penetration is the dead-zone
//! function of seed 003 (Eqs. 13-14)
//!
//! `p(delta) = delta` for `delta > 0` (drive flank), `delta + b` for `delta < -b`
//! (coast flank), `0` in between (teeth apart);
//!
//! and the force [N] is
//!
//! `F = max(k p + s c delta', 0)` on the drive flank, `min(k p + s c delta', 0)` on the
//! coast flank, `s = min(1, |p| / p_r)`,
//!
//! with the mesh stiffness `k` [N/m] (from the TVMS at the current mesh position),
//! the mesh damping `c` [N s/m] and the ramp `p_r =` [`CONTACT_DAMPING_RAMP_M`]. The
//! damping acts only in contact and fades in over the first 0.1 um of it, so `F` is
//! continuous when the teeth meet or part (implicit integrators need that to have a
//! solution at the flanks), and a separating flank's damping can never pull the teeth
//! together (the `max`/`min`). With `b = 0` both flanks are engaged at all times and
//! the law is a linear spring-damper except within the ramp around `delta = 0`.

/// Penetration over which a mesh's damping force fades in as the teeth meet [m]
/// (0.1 um, against static mesh deflections of several um).
pub const CONTACT_DAMPING_RAMP_M: f64 = 1e-7;

/// The dead-zone penetration `p(delta)` [m] and its slope `dp/d delta` [-] for a
/// backlash `backlash_m` >= 0 (see the module doc).
#[inline]
pub fn penetration(delta_m: f64, backlash_m: f64) -> (f64, f64) {
    if delta_m > 0.0 {
        (delta_m, 1.0)
    } else if delta_m < -backlash_m {
        (delta_m + backlash_m, 1.0)
    } else {
        (0.0, 0.0)
    }
}

/// The mesh force and its partial derivatives at one state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeshForce {
    /// `F` [N] (drive flank positive).
    pub force_n: f64,
    /// Elastic part `k p` [N].
    pub elastic_n: f64,
    /// `dF/d delta` [N/m] at fixed stiffness.
    pub d_delta_n_per_m: f64,
    /// `dF/d delta'` [N s/m].
    pub d_rate_n_s_per_m: f64,
}

/// The force law of the module doc: penetration `p` [m] with its slope `dp/d delta`
/// (from [`penetration`]), compression rate `delta'` [m/s], stiffness `k` [N/m] and
/// damping `c` [N s/m].
#[inline]
pub fn contact_force(
    penetration_m: f64,
    slope: f64,
    rate_m_s: f64,
    stiffness_n_per_m: f64,
    damping_n_s_per_m: f64,
) -> MeshForce {
    let p = penetration_m;
    if p == 0.0 {
        return MeshForce {
            force_n: 0.0,
            elastic_n: 0.0,
            d_delta_n_per_m: 0.0,
            d_rate_n_s_per_m: 0.0,
        };
    }
    let (s, ds) = if p.abs() >= CONTACT_DAMPING_RAMP_M {
        (1.0, 0.0)
    } else {
        (
            p.abs() / CONTACT_DAMPING_RAMP_M,
            p.signum() * slope / CONTACT_DAMPING_RAMP_M,
        )
    };
    let c = damping_n_s_per_m;
    let elastic = stiffness_n_per_m * p;
    let f = elastic + c * s * rate_m_s;
    // teeth push, never pull: drive flank F >= 0, coast flank F <= 0
    if (p > 0.0 && f < 0.0) || (p < 0.0 && f > 0.0) {
        return MeshForce {
            force_n: 0.0,
            elastic_n: elastic,
            d_delta_n_per_m: 0.0,
            d_rate_n_s_per_m: 0.0,
        };
    }
    MeshForce {
        force_n: f,
        elastic_n: elastic,
        d_delta_n_per_m: stiffness_n_per_m * slope + c * ds * rate_m_s,
        d_rate_n_s_per_m: c * s,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dead_zone_and_no_tension() {
        let b = 40e-6;
        assert_eq!(penetration(5e-6, b), (5e-6, 1.0));
        assert_eq!(penetration(-20e-6, b), (0.0, 0.0));
        let (p, s) = penetration(-45e-6, b);
        assert!((p + 5e-6).abs() < 1e-18 && s == 1.0);
        // in the backlash: nothing, whatever the rate
        assert_eq!(contact_force(0.0, 0.0, 3.0, 1e8, 1e3).force_n, 0.0);
        // drive flank, closing: spring plus full damping
        let f = contact_force(5e-6, 1.0, 0.01, 1e8, 1e3);
        assert!((f.force_n - (500.0 + 10.0)).abs() < 1e-9);
        // drive flank, separating fast: the damping would pull, the force is zero
        assert_eq!(contact_force(5e-6, 1.0, -1.0, 1e8, 1e3).force_n, 0.0);
        // coast flank pushes the other way
        assert!(contact_force(-5e-6, 1.0, 0.0, 1e8, 1e3).force_n < 0.0);
    }

    #[test]
    fn continuous_where_the_teeth_meet_and_tangents_match_differences() {
        // the force tends to zero as the penetration does, at any rate:
        // |F| <= (k + c |v| / p_r) p (without the ramp it would be c v = 1000 N here)
        let f = |p: f64, v: f64| contact_force(p, 1.0, v, 3e8, 2e3).force_n;
        let p = 1e-12;
        assert!(f(p, 0.5).abs() <= (3e8 + 2e3 * 0.5 / CONTACT_DAMPING_RAMP_M) * p * (1.0 + 1e-12));
        assert!(f(p, 0.5).abs() < 0.02);
        // analytic tangents against central differences, inside and outside the ramp
        for &(p, v) in &[(3e-8, 0.2), (2e-6, -0.01), (6e-8, -0.001)] {
            let t = contact_force(p, 1.0, v, 3e8, 2e3);
            let h = 1e-11;
            let dp = (f(p + h, v) - f(p - h, v)) / (2.0 * h);
            let dv = (f(p, v + 1e-6) - f(p, v - 1e-6)) / 2e-6;
            assert!(
                (t.d_delta_n_per_m - dp).abs() < 1e-6 * dp.abs().max(1.0),
                "{p} {v}"
            );
            assert!(
                (t.d_rate_n_s_per_m - dv).abs() < 1e-6 * dv.abs().max(1.0),
                "{p} {v}"
            );
        }
    }
}
