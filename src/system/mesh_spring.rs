//! Mesh spring of a spur or helical pair along the true line of action.
//!
//! Frame of a pair: `e` the unit vector from the pinion axis to the gear axis (x-y
//! plane), `t = z x e`, `z` the common axis direction. For a pinion turning
//! counter-clockwise about +z and driving on its drive flank, the unit normal of the
//! tooth contact (the line of action) is
//!
//! `n = cos(beta_b) (sin(alpha_t) e + s cos(alpha_t) t) + s h sin(beta_b) z`
//!
//! with `s = +1`; `s = -1` for a clockwise pinion or for the coast (back) flank, and
//! `h = +1` (right hand) or `-1` (left hand) for the pinion's helix. The spring acts
//! between the contact points `C_1`, `C_2` (both at the pitch point), reached from the
//! gear nodes by rigid arms (RBE, Eq. 1 of seed 004). The mesh deflection is
//!
//! `delta = n . (u_C1 - u_C2)` [m], positive in compression,
//!
//! the force on the gear `F n` and on the pinion `-F n` with `F = k delta` [N], and the
//! element stiffness `k n n^T` on `(u_C1, u_C2)`: `[[k n n^T, -k n n^T], [-k n n^T, k n n^T]]`.
//!
//! Seed 004 Eq. 4 instead puts `k diag(sin a, cos a cos b, cos a sin b)` on the
//! translations (frame e, t, z). [`diagonal_eq4_block`] builds it for comparison: the two
//! agree exactly for `alpha = beta = 0` (both reduce to `k t t^T`), and differ otherwise:
//! Eq. 4 has no e-t coupling, gives the tangential (torsional) stiffness `k cos a`
//! instead of `k cos^2 a`, so the torsional STE under torque T becomes
//! `T/(r_b k cos a)` projected, and it loads the radial direction with `k sin a`
//! (exact: `k sin^2 a`).

use crate::tooth::geometry::PairGeometry;

/// Sense of rotation of the pinion about +z.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Rotation {
    /// Counter-clockwise seen from +z.
    Ccw,
    /// Clockwise seen from +z.
    Cw,
}

/// Which flank of the pinion carries the load.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Flank {
    /// The flank that carries positive (driving) pinion torque.
    Drive,
    /// The back flank, loaded after the backlash is crossed.
    Coast,
}

/// Line of action of one flank.
#[derive(Debug, Clone, Copy)]
pub struct LineOfAction {
    /// Unit normal n (force on the gear is `F n`).
    pub normal: [f64; 3],
    /// Contact (pitch) point [m].
    pub contact_point_m: [f64; 3],
    /// Frame `[e, t, z]` of the pair.
    pub frame: [[f64; 3]; 3],
}

/// Line of action for a pair with pinion axis through `pinion_m` and gear axis
/// through `gear_m` (positions of the gear nodes [m]).
pub fn line_of_action(
    pinion_m: [f64; 3],
    gear_m: [f64; 3],
    geom: &PairGeometry,
    rotation: Rotation,
    flank: Flank,
    right_hand: bool,
) -> LineOfAction {
    let dx = gear_m[0] - pinion_m[0];
    let dy = gear_m[1] - pinion_m[1];
    let d = (dx * dx + dy * dy).sqrt();
    let e = [dx / d, dy / d, 0.0];
    let t = [-e[1], e[0], 0.0];
    let z = [0.0, 0.0, 1.0];
    let mut s = if rotation == Rotation::Ccw { 1.0 } else { -1.0 };
    if flank == Flank::Coast {
        s = -s;
    }
    let h = if right_hand { 1.0 } else { -1.0 };
    let at = geom.transverse_pressure_angle_rad();
    let bb = geom.base_helix_angle_rad();
    let mut n = [0.0; 3];
    for i in 0..3 {
        n[i] = bb.cos() * (at.sin() * e[i] + s * at.cos() * t[i]) + s * h * bb.sin() * z[i];
    }
    let r1 = geom.pitch_radii_m()[0];
    let c = [
        pinion_m[0] + r1 * e[0],
        pinion_m[1] + r1 * e[1],
        0.5 * (pinion_m[2] + gear_m[2]),
    ];
    LineOfAction {
        normal: n,
        contact_point_m: c,
        frame: [e, t, z],
    }
}

/// Exact 3x3 translational block `k n n^T` [N/m].
pub fn exact_block(k: f64, n: [f64; 3]) -> [[f64; 3]; 3] {
    let mut b = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            b[i][j] = k * n[i] * n[j];
        }
    }
    b
}

/// Seed 004 Eq. 4 block `k diag(sin a, cos a cos b, cos a sin b)` in the pair frame
/// `(e, t, z)`, rotated to global axes [N/m].
pub fn diagonal_eq4_block(k: f64, geom: &PairGeometry, frame: [[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let a = geom.pressure_angle_rad;
    let b = geom.helix_angle_rad;
    let d = [a.sin(), a.cos() * b.cos(), a.cos() * b.sin()];
    let mut out = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            out[i][j] = (0..3).map(|m| k * d[m] * frame[m][i] * frame[m][j]).sum();
        }
    }
    out
}
