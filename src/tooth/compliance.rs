//! Tooth compliance by the potential-energy method: the tooth is a cantilever of
//! variable section along its centreline, from the root circle to the contact
//! point, loaded by a unit force along the line of action (Yang & Lin 1987,
//! J. Mech. Trans. Autom. Des. 109:189; Tian 2004, thesis, Univ. of Alberta;
//! fillet foundation after Sainsot, Velex & Duverger 2004, J. Mech. Des. 126:748;
//! Hertzian contact after Yang & Sun 1985). Plane stress (`E`), per unit face
//! width scaled by `b`; all compliances [m/N].
//!
//! With the contact at radius `r_c` on a tooth of half-angle `psi(r)`, pressure
//! angle `alpha_c = acos(r_b / r_c)`, load angle `alpha_m = alpha_c - psi(r_c)`
//! (between the force and the normal to the centreline), load point
//! `(h_c, d_c) = r_c (sin psi_c, cos psi_c)` and a section at `y` of half-thickness
//! `h(y)`, area `A = 2 h b`, inertia `I = 2 h^3 b / 3`:
//!
//! - bending  `1/k_b = int (cos a_m (d_c - y) - h_c sin a_m)^2 / (E I) dy`
//! - shear    `1/k_s = int 1.2 cos^2 a_m / (G A) dy`
//! - axial    `1/k_a = int sin^2 a_m / (E A) dy`
//! - fillet foundation `1/k_f = cos^2 a_m / (E b) [L* (u_f/S_f)^2 + M* (u_f/S_f)
//!   + P* (1 + Q* tan^2 a_m)]`, `u_f` the distance from the root circle to where
//!   the load line crosses the centreline, `S_f = 2 r_f theta_f` the root
//!   thickness, coefficients `X* = A/theta_f^2 + B h_fi^2 + C h_fi/theta_f +
//!   D/theta_f + E h_fi + F` with `h_fi = r_f / r_int` (Sainsot 2004, Table 1);
//! - Hertz (pair) `1/k_h = 4 (1 - nu^2) / (pi E b)`.

use super::involute::{Gear, Pair};
use std::f64::consts::PI;

/// Sainsot et al. (2004) fillet-foundation coefficients, rows L*, M*, P*, Q*,
/// columns A..F.
const SAINSOT: [[f64; 6]; 4] = [
    [-5.574e-5, -1.9986e-3, -2.3015e-4, 4.7702e-3, 0.0271, 6.8045],
    [60.111e-5, 28.100e-3, -83.431e-4, -9.9256e-3, 0.1624, 0.9086],
    [-50.952e-5, 185.50e-3, 0.0538e-4, 53.300e-3, 0.2895, 0.9236],
    [
        -6.2042e-5, 9.0889e-3, -4.0964e-4, 7.8297e-3, -0.1472, 0.6904,
    ],
];

/// Ranges the coefficients L*, M*, P*, Q* take over the domain Sainsot et al.
/// fitted (as bounded in ROSS 2.3's implementation of the same formula); outside
/// them the fit is extrapolated.
pub const SAINSOT_RANGES: [(f64, f64); 4] =
    [(6.82, 6.94), (1.08, 3.29), (2.56, 13.47), (0.141, 0.62)];

/// Sainsot's coefficients `[L*, M*, P*, Q*]` for this gear (`h_fi = r_f / r_int`,
/// `theta_f` the root half-angle).
pub fn sainsot_coefficients(gear: &Gear) -> [f64; 4] {
    let theta_f = gear.root_half_angle;
    let h_fi = gear.r_f / gear.r_int;
    SAINSOT.map(|row| {
        row[0] / (theta_f * theta_f)
            + row[1] * h_fi * h_fi
            + row[2] * h_fi / theta_f
            + row[3] / theta_f
            + row[4] * h_fi
            + row[5]
    })
}

/// A warning when the fillet-foundation fit is extrapolated for this gear.
pub fn sainsot_warning(gear: &Gear, what: &str) -> Option<String> {
    let c = sainsot_coefficients(gear);
    let names = ["L*", "M*", "P*", "Q*"];
    let out: Vec<String> = (0..4)
        .filter(|&i| c[i] < SAINSOT_RANGES[i].0 || c[i] > SAINSOT_RANGES[i].1)
        .map(|i| {
            format!(
                "{} = {:.4} outside [{}, {}]",
                names[i], c[i], SAINSOT_RANGES[i].0, SAINSOT_RANGES[i].1
            )
        })
        .collect();
    if out.is_empty() {
        None
    } else {
        Some(format!(
            "{what}: Sainsot's fillet-foundation fit is extrapolated (h_fi = r_f / r_int = {:.3}, theta_f = {:.4} rad): {}; check bore_radius_m",
            gear.r_f / gear.r_int,
            gear.root_half_angle,
            out.join(", ")
        ))
    }
}

/// Compliance parts of one tooth for one contact point [m/N].
#[derive(Debug, Clone, Copy, Default)]
pub struct ToothCompliance {
    /// Bending.
    pub bending: f64,
    /// Shear.
    pub shear: f64,
    /// Axial compression.
    pub axial: f64,
    /// Fillet foundation (the body under the tooth).
    pub foundation: f64,
}

impl ToothCompliance {
    /// Sum [m/N].
    pub fn total(&self) -> f64 {
        self.bending + self.shear + self.axial + self.foundation
    }
}

/// Elastic constants: Young's modulus [Pa], Poisson's ratio [-].
#[derive(Debug, Clone, Copy)]
pub struct Elastic {
    /// Young's modulus [Pa].
    pub e_pa: f64,
    /// Poisson's ratio [-].
    pub nu: f64,
}

/// Compliance of a tooth of `gear` loaded at radius `r_c` [m] on face width `b` [m].
pub fn tooth(gear: &Gear, r_c: f64, b: f64, mat: Elastic) -> ToothCompliance {
    let e = mat.e_pa;
    let gmod = e / (2.0 * (1.0 + mat.nu));
    let psi_c = gear.half_angle(r_c);
    let alpha_c = (gear.r_b / r_c).min(1.0).acos();
    let am = alpha_c - psi_c;
    let (sa, ca) = am.sin_cos();
    let h_c = r_c * psi_c.sin();
    let d_c = r_c * psi_c.cos();
    // integrate over radius from the root circle to the contact radius; y(r), h(r)
    const N: usize = 400;
    let r0 = gear.r_f;
    let mut kb = 0.0;
    let mut ks = 0.0;
    let mut ka = 0.0;
    let sample = |r: f64| {
        let p = gear.half_angle(r);
        (r * p.cos(), r * p.sin())
    };
    let (mut y_prev, h0) = sample(r0);
    let f = |y: f64, h: f64| {
        let m = ca * (d_c - y) - h_c * sa;
        let area = 2.0 * h * b;
        let inertia = 2.0 * h.powi(3) * b / 3.0;
        (
            m * m / (e * inertia),
            1.2 * ca * ca / (gmod * area),
            sa * sa / (e * area),
        )
    };
    let mut f_prev = f(y_prev, h0);
    for i in 1..=N {
        let r = r0 + (r_c - r0) * i as f64 / N as f64;
        let (y, h) = sample(r);
        let fc = f(y, h);
        let dy = y - y_prev;
        kb += 0.5 * (f_prev.0 + fc.0) * dy;
        ks += 0.5 * (f_prev.1 + fc.1) * dy;
        ka += 0.5 * (f_prev.2 + fc.2) * dy;
        y_prev = y;
        f_prev = fc;
    }
    // fillet foundation
    let theta_f = gear.root_half_angle;
    let [l, m, p, q] = sainsot_coefficients(gear);
    let s_f = 2.0 * gear.r_f * theta_f;
    let u_f = d_c - h_c * am.tan() - gear.r_f;
    let ratio = u_f / s_f;
    let kf = if gear.foundation {
        ca * ca / (e * b) * (l * ratio * ratio + m * ratio + p * (1.0 + q * am.tan().powi(2)))
    } else {
        0.0
    };
    ToothCompliance {
        bending: kb,
        shear: ks,
        axial: ka,
        foundation: kf,
    }
}

/// Hertzian contact compliance of a tooth pair on face width `b` [m/N]
/// (Yang & Sun 1985: `4 (1 - nu^2) / (pi E b)`, load independent).
pub fn hertz(b: f64, mat: Elastic) -> f64 {
    4.0 * (1.0 - mat.nu * mat.nu) / (PI * mat.e_pa * b)
}

/// Compliance of one tooth pair in contact at path coordinate `s` [m] (from A),
/// on face width `b` [m]: Hertz plus both teeth [m/N].
pub fn pair(pair: &Pair, s: f64, b: f64, mat: Elastic) -> f64 {
    let [r1, r2] = pair.contact_radii(s);
    hertz(b, mat)
        + tooth(&pair.gears[0], r1, b, mat).total()
        + tooth(&pair.gears[1], r2, b, mat).total()
}
