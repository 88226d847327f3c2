//! Involute cylindrical gear pair with profile shift, addendum/dedendum, root
//! fillet from the generating rack and linear tip relief. Lengths [m], angles
//! [rad] unless a name says otherwise. Transverse section throughout (for helical
//! gears the transverse module `m_t = m_n / cos beta` and pressure angle
//! `alpha_t = atan(tan alpha_n / cos beta)`).
//!
//! Relations (ISO 21771:2007, sections 4-5; Litvin & Fuentes, *Gear Geometry and
//! Applied Theory*, 2nd ed., ch. 10):
//! - pitch radius `r = z m_t / 2`, base radius `r_b = r cos alpha_t`;
//! - tip `r_a = r + m_n (h_a* + x)`, root `r_f = r - m_n (h_f* - x)`;
//! - tooth half-angle at radius `r` on the involute:
//!   `psi(r) = (pi/2 + 2 x tan alpha_n) / z + inv alpha_t - inv alpha_r`,
//!   `inv a = tan a - a`, `cos alpha_r = r_b / r`;
//! - working pressure angle (zero backlash):
//!   `inv alpha_wt = inv alpha_t + 2 tan alpha_n (x1 + x2) / (z1 + z2)`;
//!   at a given centre distance `a`: `cos alpha_wt = (r1 + r2) cos alpha_t / a`;
//! - path of contact from A (the gear tip meets the pinion flank) to E (pinion
//!   tip): `T1A = a sin alpha_wt - sqrt(r_a2^2 - r_b2^2)`, `T1E = sqrt(r_a1^2 - r_b1^2)`,
//!   length `g_alpha = T1E - T1A`; transverse base pitch `p_bt = 2 pi r_b1 / z1`;
//!   contact ratio `eps_alpha = g_alpha / p_bt`, overlap ratio
//!   `eps_beta = b tan beta_b / p_bt`;
//! - the straight flank of the rack cutter ends at depth
//!   `h_fl = m_n (h_f* - rho* (1 - sin alpha_n))` below the rack datum line; the
//!   involute starts at the form radius
//!   `r_Ff = sqrt(r_b^2 + (r sin alpha_t - (h_fl - x m_n) / sin alpha_t)^2)`, and the
//!   cutter undercuts the tooth when `h_fl - x m_n > r sin^2 alpha_t` (the end of the
//!   flank passes below the interference point T).
//!
//! The fillet between root circle and form radius is the trochoid traced by the
//! cutter's tip rounding of radius `rho* m_n`, found here numerically as the
//! envelope of the cutter positions (no closed form needed, undercut included).

use crate::error::{Error, Result};
use serde::Deserialize;
use std::f64::consts::PI;

/// `inv a = tan a - a`.
pub fn inv(a: f64) -> f64 {
    a.tan() - a
}

/// Inverse of [`inv`] by Newton's method, for `0 <= v < 1`.
pub fn inv_inverse(v: f64) -> f64 {
    let mut a = (3.0 * v).cbrt().min(1.4);
    for _ in 0..50 {
        let t = a.tan();
        let f = t - a - v;
        let df = t * t;
        if df <= 0.0 {
            break;
        }
        let step = f / df;
        a -= step;
        if step.abs() < 1e-15 {
            break;
        }
    }
    a
}

/// One gear of the pair, as written in a pair file (`[pinion]` / `[gear]`).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GearSpec {
    /// Number of teeth.
    pub teeth: u32,
    /// Profile shift coefficient x (times m_n) [-].
    #[serde(default)]
    pub profile_shift: f64,
    /// Addendum coefficient h_a* [-] (default 1).
    #[serde(default = "one")]
    pub addendum_coeff: f64,
    /// Dedendum coefficient h_f* [-] (default 1.25).
    #[serde(default = "dedendum")]
    pub dedendum_coeff: f64,
    /// Tip radius of the generating rack rho* [-] (times m_n; default 0.38).
    #[serde(default = "rho")]
    pub root_fillet_coeff: f64,
    /// Linear tip relief: amount at the tip [m], normal to the flank (default 0).
    #[serde(default)]
    pub tip_relief_m: f64,
    /// Length of the tip relief along the line of action, from the tip [m].
    #[serde(default)]
    pub tip_relief_length_m: f64,
    /// Rim inner (bore) radius r_int [m] for the fillet-foundation term
    /// (Sainsot 2004); default: root radius - 3 m_n.
    pub bore_radius_m: Option<f64>,
    /// Sainsot's fillet-foundation term for this gear (default true). `false` when
    /// the body below the teeth is an FE body of the system that carries the mesh on
    /// its rim (`gear_contact_node`): that body then gives the foundation's
    /// compliance, which the table would otherwise count a second time.
    #[serde(default = "yes")]
    pub foundation: bool,
}

fn yes() -> bool {
    true
}

fn one() -> f64 {
    1.0
}
fn dedendum() -> f64 {
    1.25
}
fn rho() -> f64 {
    0.38
}

impl GearSpec {
    /// A standard gear: x = 0, h_a* = 1, h_f* = 1.25, rho* = 0.38, no relief.
    pub fn standard(teeth: u32) -> Self {
        GearSpec {
            teeth,
            profile_shift: 0.0,
            addendum_coeff: 1.0,
            dedendum_coeff: 1.25,
            root_fillet_coeff: 0.38,
            tip_relief_m: 0.0,
            tip_relief_length_m: 0.0,
            bore_radius_m: None,
            foundation: true,
        }
    }
}

/// Pair data shared by both gears.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PairSpec {
    /// Normal module m_n [m].
    pub module_m: f64,
    /// Normal pressure angle alpha_n [deg].
    pub pressure_angle_deg: f64,
    /// Helix angle beta [deg] (0: spur).
    #[serde(default)]
    pub helix_angle_deg: f64,
    /// Face width b [m].
    pub face_width_m: f64,
    /// Operating centre distance [m]; default: the zero-backlash distance.
    pub centre_distance_m: Option<f64>,
    /// Pinion (driver).
    pub pinion: GearSpec,
    /// Driven gear.
    pub gear: GearSpec,
}

/// Derived geometry of one gear.
#[derive(Debug, Clone)]
pub struct Gear {
    /// Tooth count.
    pub z: u32,
    /// Profile shift coefficient [-].
    pub x: f64,
    /// Pitch radius [m].
    pub r_p: f64,
    /// Base radius [m].
    pub r_b: f64,
    /// Tip radius [m].
    pub r_a: f64,
    /// Root radius [m].
    pub r_f: f64,
    /// Involute form radius (start of the involute above the fillet) [m].
    pub r_form: f64,
    /// Rim inner radius for the fillet-foundation term [m].
    pub r_int: f64,
    /// Whether the fillet-foundation term is counted ([`GearSpec::foundation`]).
    pub foundation: bool,
    /// Tip relief amount [m] and length along the line of action [m].
    pub relief: (f64, f64),
    /// Tooth profile: radius [m] -> half-angle psi [rad] from the tooth centreline,
    /// root circle to tip, fillet included (sampled, ascending radius).
    pub profile: Vec<(f64, f64)>,
    /// Half-angle of the tooth space at the root circle, limited by the fillet [rad].
    pub root_half_angle: f64,
}

impl Gear {
    /// Involute half-angle psi(r) [rad] (valid for r >= r_b).
    pub fn involute_half_angle(&self, r: f64, alpha_n: f64, alpha_t: f64) -> f64 {
        let a_r = (self.r_b / r).min(1.0).acos();
        (PI / 2.0 + 2.0 * self.x * alpha_n.tan()) / self.z as f64 + inv(alpha_t) - inv(a_r)
    }

    /// Half-angle of the tooth at radius r [rad], from [`Gear::profile`] (linear
    /// interpolation; clamped at the ends).
    pub fn half_angle(&self, r: f64) -> f64 {
        let p = &self.profile;
        if r <= p[0].0 {
            return p[0].1;
        }
        if r >= p[p.len() - 1].0 {
            return p[p.len() - 1].1;
        }
        let i = p.partition_point(|q| q.0 <= r);
        let (r0, a0) = p[i - 1];
        let (r1, a1) = p[i];
        a0 + (a1 - a0) * (r - r0) / (r1 - r0)
    }
}

/// Derived geometry of the pair (transverse section).
#[derive(Debug, Clone)]
pub struct Pair {
    /// Pinion, gear.
    pub gears: [Gear; 2],
    /// Normal module [m].
    pub m_n: f64,
    /// Normal pressure angle alpha_n [rad].
    pub alpha_n: f64,
    /// Transverse pressure angle [rad].
    pub alpha_t: f64,
    /// Working transverse pressure angle [rad].
    pub alpha_wt: f64,
    /// Helix angle beta [rad].
    pub beta: f64,
    /// Base helix angle [rad].
    pub beta_b: f64,
    /// Face width [m].
    pub b: f64,
    /// Centre distance [m].
    pub a: f64,
    /// Transverse base pitch [m].
    pub p_bt: f64,
    /// Distance from T1 (pinion base tangent point) to A, start of contact [m].
    pub t1a: f64,
    /// Length of the path of contact g_alpha [m].
    pub g_alpha: f64,
    /// Transverse contact ratio eps_alpha [-].
    pub eps_alpha: f64,
    /// Overlap ratio eps_beta [-].
    pub eps_beta: f64,
    /// Normal backlash at the operating centre distance [m].
    pub backlash_n: f64,
}

impl Pair {
    /// Build and check the pair; errors name the offending parameter.
    pub fn new(s: &PairSpec) -> Result<Self> {
        let pos = |v: f64, name: &str| -> Result<()> {
            if v > 0.0 && v.is_finite() {
                Ok(())
            } else {
                Err(Error::param(name, format!("must be positive, got {v}")))
            }
        };
        pos(s.module_m, "module_m")?;
        pos(s.face_width_m, "face_width_m")?;
        if !(s.pressure_angle_deg > 5.0 && s.pressure_angle_deg < 40.0) {
            return Err(Error::param(
                "pressure_angle_deg",
                format!("must lie in (5, 40) deg, got {}", s.pressure_angle_deg),
            ));
        }
        if !(s.helix_angle_deg >= 0.0 && s.helix_angle_deg < 45.0) {
            return Err(Error::param(
                "helix_angle_deg",
                format!("must lie in [0, 45) deg, got {}", s.helix_angle_deg),
            ));
        }
        for (w, g) in [("pinion", &s.pinion), ("gear", &s.gear)] {
            if g.teeth < 6 {
                return Err(Error::param(
                    format!("{w}.teeth"),
                    format!("at least 6 teeth, got {}", g.teeth),
                ));
            }
            for (n, v) in [
                ("addendum_coeff", g.addendum_coeff),
                ("dedendum_coeff", g.dedendum_coeff),
            ] {
                pos(v, &format!("{w}.{n}"))?;
            }
            if !(g.root_fillet_coeff >= 0.0 && g.root_fillet_coeff < 0.6) {
                return Err(Error::param(
                    format!("{w}.root_fillet_coeff"),
                    format!("must lie in [0, 0.6), got {}", g.root_fillet_coeff),
                ));
            }
            if !(g.profile_shift.abs() < 1.5) {
                return Err(Error::param(
                    format!("{w}.profile_shift"),
                    format!("|x| must be below 1.5, got {}", g.profile_shift),
                ));
            }
            if !(g.tip_relief_m >= 0.0 && g.tip_relief_length_m >= 0.0)
                || (g.tip_relief_m > 0.0) != (g.tip_relief_length_m > 0.0)
            {
                return Err(Error::param(
                    format!("{w}.tip_relief_m/tip_relief_length_m"),
                    "give both (>= 0) or neither",
                ));
            }
        }
        let m_n = s.module_m;
        let alpha_n = s.pressure_angle_deg.to_radians();
        let beta = s.helix_angle_deg.to_radians();
        let alpha_t = (alpha_n.tan() / beta.cos()).atan();
        let beta_b = (beta.tan() * alpha_t.cos()).atan();
        let m_t = m_n / beta.cos();
        let mk = |g: &GearSpec, w: &str| -> Result<Gear> {
            let z = g.teeth as f64;
            let r_p = z * m_t / 2.0;
            let r_b = r_p * alpha_t.cos();
            let x = g.profile_shift;
            let r_a = r_p + m_n * (g.addendum_coeff + x);
            let r_f = r_p - m_n * (g.dedendum_coeff - x);
            let rho = g.root_fillet_coeff * m_n;
            let h_fl = m_n * g.dedendum_coeff - rho * (1.0 - alpha_n.sin());
            // undercut: the end of the straight cutter flank below the interference point
            let depth_below_rolling = h_fl - x * m_n;
            let limit = r_p * alpha_t.sin().powi(2);
            if depth_below_rolling > limit + 1e-12 * r_p {
                let x_min = (h_fl - limit) / m_n;
                return Err(Error::param(
                    format!("{w}.profile_shift"),
                    format!(
                        "undercut: {} teeth with x = {x} are undercut by the generating rack; \
                         x must be at least {x_min:.4} (or fewer dedendum/more teeth)",
                        g.teeth
                    ),
                ));
            }
            let l_form = r_p * alpha_t.sin() - depth_below_rolling / alpha_t.sin();
            let r_form = (r_b * r_b + l_form.max(0.0).powi(2)).sqrt();
            if !(r_f > 0.0) {
                return Err(Error::param(
                    format!("{w}.dedendum_coeff"),
                    "root radius is not positive",
                ));
            }
            let r_int = match g.bore_radius_m {
                Some(v) => {
                    if !(v > 0.0 && v < r_f) {
                        return Err(Error::param(
                            format!("{w}.bore_radius_m"),
                            format!("must lie in (0, root radius {r_f:.6} m), got {v}"),
                        ));
                    }
                    v
                }
                None => (r_f - 3.0 * m_n).max(0.2 * r_f),
            };
            let mut gear = Gear {
                z: g.teeth,
                x,
                r_p,
                r_b,
                r_a,
                r_f,
                r_form,
                r_int,
                foundation: g.foundation,
                relief: (g.tip_relief_m, g.tip_relief_length_m),
                profile: vec![],
                root_half_angle: 0.0,
            };
            let psi_tip = gear.involute_half_angle(r_a, alpha_n, alpha_t);
            if !(psi_tip > 0.0) {
                return Err(Error::param(
                    format!("{w}.addendum_coeff"),
                    format!(
                        "pointed tooth: the flanks meet below the tip radius {r_a:.6} m (reduce addendum or profile shift)"
                    ),
                ));
            }
            let (profile, root_half) = tooth_profile(&gear, alpha_n, alpha_t, m_n, g, rho);
            gear.profile = profile;
            gear.root_half_angle = root_half;
            Ok(gear)
        };
        let g1 = mk(&s.pinion, "pinion")?;
        let g2 = mk(&s.gear, "gear")?;
        let (x1, x2) = (g1.x, g2.x);
        let (z1, z2) = (g1.z as f64, g2.z as f64);
        let inv_w0 = inv(alpha_t) + 2.0 * alpha_n.tan() * (x1 + x2) / (z1 + z2);
        let alpha_w0 = inv_inverse(inv_w0);
        let a0 = (g1.r_p + g2.r_p) * alpha_t.cos() / alpha_w0.cos();
        let a = match s.centre_distance_m {
            Some(a) => {
                pos(a, "centre_distance_m")?;
                a
            }
            None => a0,
        };
        let cw = (g1.r_p + g2.r_p) * alpha_t.cos() / a;
        if !(cw < 1.0) {
            return Err(Error::param(
                "centre_distance_m",
                format!("{a} m is too small for these base circles"),
            ));
        }
        let alpha_wt = cw.acos();
        // backlash at the operating pitch circles
        let r_w1 = g1.r_b / alpha_wt.cos();
        let r_w2 = g2.r_b / alpha_wt.cos();
        let s_w = |g: &Gear, r_w: f64| 2.0 * r_w * g.involute_half_angle(r_w, alpha_n, alpha_t);
        let j_wt = 2.0 * PI * r_w1 / z1 - s_w(&g1, r_w1) - s_w(&g2, r_w2);
        let backlash_n = j_wt * alpha_wt.cos() * beta_b.cos();
        // round-off of the zero-backlash distance: report 0, not -1e-18
        let backlash_n = if backlash_n.abs() < 1e-12 * m_n {
            0.0
        } else {
            backlash_n
        };
        if backlash_n < -1e-9 * m_n {
            return Err(Error::param(
                "centre_distance_m",
                format!(
                    "backlash below zero: the teeth interfere by {:.3e} m (normal) at a = {a} m; \
                     the zero-backlash centre distance is {a0:.6} m",
                    -backlash_n
                ),
            ));
        }
        let t1t2 = a * alpha_wt.sin();
        let t1a = t1t2 - (g2.r_a.powi(2) - g2.r_b.powi(2)).sqrt();
        let t1e = (g1.r_a.powi(2) - g1.r_b.powi(2)).sqrt();
        // contact must stay on the involutes: the mating tip may not reach below
        // the form radius (distance of the contact end from this gear's tangent point)
        let t2e = t1t2 - t1e;
        for (g, l, tip_of, this) in [(&g1, t1a, "gear", "pinion"), (&g2, t2e, "pinion", "gear")] {
            if l < 0.0 || (g.r_b.powi(2) + l * l).sqrt() < g.r_form - 1e-12 {
                return Err(Error::param(
                    format!("{tip_of}.addendum_coeff"),
                    format!(
                        "tip interference: the {tip_of} tip reaches the {this} below its involute form radius {:.6} m",
                        g.r_form
                    ),
                ));
            }
        }
        let g_alpha = t1e - t1a;
        let p_bt = 2.0 * PI * g1.r_b / z1;
        let eps_alpha = g_alpha / p_bt;
        let eps_beta = s.face_width_m * beta_b.tan() / p_bt;
        if eps_alpha + eps_beta < 1.0 {
            return Err(Error::param(
                "pinion.addendum_coeff/gear.addendum_coeff",
                format!(
                    "contact ratio below 1 (eps_alpha = {eps_alpha:.4}, eps_beta = {eps_beta:.4}): the mesh would lose contact"
                ),
            ));
        }
        for (w, g) in [("pinion", &g1), ("gear", &g2)] {
            if g.relief.1 > g_alpha {
                return Err(Error::param(
                    format!("{w}.tip_relief_length_m"),
                    format!(
                        "{} m is longer than the path of contact {g_alpha:.6} m",
                        g.relief.1
                    ),
                ));
            }
        }
        Ok(Pair {
            gears: [g1, g2],
            m_n,
            alpha_n,
            alpha_t,
            alpha_wt,
            beta,
            beta_b,
            b: s.face_width_m,
            a,
            p_bt,
            t1a,
            g_alpha,
            eps_alpha,
            eps_beta,
            backlash_n,
        })
    }

    /// Contact radii [m] on pinion and gear of a contact point at `s` [m] along the
    /// path of contact from A.
    pub fn contact_radii(&self, s: f64) -> [f64; 2] {
        let l1 = self.t1a + s;
        let l2 = self.a * self.alpha_wt.sin() - l1;
        [
            (self.gears[0].r_b.powi(2) + l1 * l1).sqrt(),
            (self.gears[1].r_b.powi(2) + l2 * l2).sqrt(),
        ]
    }

    /// Tip relief of both flanks at path coordinate `s` [m], summed, along the line
    /// of action [m]. The pinion tip is at E (`s = g_alpha`), the gear tip at A.
    pub fn relief_m(&self, s: f64) -> f64 {
        let lin = |(c, l): (f64, f64), d: f64| {
            if l > 0.0 && d < l {
                c * (1.0 - d / l)
            } else {
                0.0
            }
        };
        lin(self.gears[0].relief, self.g_alpha - s) + lin(self.gears[1].relief, s)
    }

    /// Rigid-body separation [m] of a tooth pair outside the path of contact, at
    /// path coordinate `s` [m]: before A (`s < 0`) the gear's tip corner against the
    /// pinion's flank or fillet, after E (`s > g_alpha`) the pinion's tip corner
    /// against the gear's flank; `None` inside the path or when the corner is off the
    /// mating profile. With both gears in their kinematic positions for `s` (pinion
    /// tooth at `theta_1 = -alpha_wt + (T1A + s) / r_b1 - psi_1(r_b1)`, gear tooth at
    /// `theta_2 = pi - alpha_wt + (T1T2 - T1A - s) / r_b2 - psi_2(r_b2)`, drive flanks
    /// on the counter-clockwise side), the separation is the approach along the flank
    /// normal that closes it: `r_b1` times the pinion rotation before A (the normal
    /// is the pinion flank's, tangent to its base circle), `r_b2` times the gear
    /// rotation after E. Those normals are within a few degrees of the line of action
    /// while the gap is of the order of a loaded STE, so the separation is used as an
    /// initial separation along it (extended contact under load; tip relief at that
    /// tip adds to it).
    pub fn outside_separation_m(&self, s: f64) -> Option<f64> {
        let [g1, g2] = &self.gears;
        let l = self.t1a + s;
        let t1t2 = self.a * self.alpha_wt.sin();
        let th1 = -self.alpha_wt + l / g1.r_b
            - g1.involute_half_angle(g1.r_b, self.alpha_n, self.alpha_t);
        let th2 = PI - self.alpha_wt + (t1t2 - l) / g2.r_b
            - g2.involute_half_angle(g2.r_b, self.alpha_n, self.alpha_t);
        let wrap = |x: f64| (x + PI).rem_euclid(2.0 * PI) - PI;
        if s < 0.0 {
            let c = th2 + g2.half_angle(g2.r_a);
            let (px, py) = (self.a + g2.r_a * c.cos(), g2.r_a * c.sin());
            let rho = px.hypot(py);
            if rho < g1.r_f || rho > g1.r_a {
                return None;
            }
            let gap = wrap(py.atan2(px) - th1 - g1.half_angle(rho));
            Some(g1.r_b * gap.max(0.0) + self.relief_m(0.0))
        } else if s > self.g_alpha {
            let c = th1 + g1.half_angle(g1.r_a);
            let (dx, dy) = (g1.r_a * c.cos() - self.a, g1.r_a * c.sin());
            let rho = dx.hypot(dy);
            if rho < g2.r_f || rho > g2.r_a {
                return None;
            }
            let gap = wrap(dy.atan2(dx) - th2 - g2.half_angle(rho));
            Some(g2.r_b * gap.max(0.0) + self.relief_m(self.g_alpha))
        } else {
            None
        }
    }

    /// Length of the single-contact zone in a spur mesh cycle, as a fraction of
    /// `p_bt` (0 when eps_alpha >= 2).
    pub fn single_contact_fraction(&self) -> f64 {
        (2.0 - self.eps_alpha).clamp(0.0, 1.0)
    }
}

/// Tooth profile `(r, psi)` from root circle to tip: the involute above the form
/// radius, the trochoid of the cutter tip rounding below it, whichever cuts deeper
/// (the tooth is what every cutter position leaves). Returns the samples and the
/// tooth half-angle where the fillet meets the root circle.
fn tooth_profile(
    g: &Gear,
    alpha_n: f64,
    alpha_t: f64,
    m_n: f64,
    spec: &GearSpec,
    rho: f64,
) -> (Vec<(f64, f64)>, f64) {
    const NR: usize = 240;
    let radii: Vec<f64> = (0..=NR)
        .map(|i| g.r_f + (g.r_a - g.r_f) * i as f64 / NR as f64)
        .collect();
    // Rack frame (normal section): X along the datum line, Y out of the gear; the
    // gear tooth centred on X = 0 has half-width p_n/4 - Y tan(alpha_n) (Y < 0
    // below the datum). The cutter tooth to its right has its tip line at
    // Y = -h_f* m_n and a tip rounding of radius rho tangent to the tip line and
    // to the flank X cos a + Y sin a = (p_n/4) cos a, centre
    // X_c = p_n/4 + rho / cos a - Y_c tan a, Y_c = -(h_f* m_n - rho).
    // Transverse section: X scales by 1 / cos(beta) (the rounding is kept circular).
    let a = alpha_n;
    let cos_beta = (alpha_n.tan() / alpha_t.tan()).min(1.0);
    let hf = spec.dedendum_coeff * m_n;
    let yc = -(hf - rho);
    let xc = (PI * m_n / 4.0 + rho / a.cos() - yc * a.tan()) / cos_beta;
    // gear centre at (0, -(r_p + x m_n)): the pitch circle rolls on Y = -x m_n.
    // Gear turned clockwise by phi while the rack moved r_p phi along +X: a rack
    // point (X, Y) is, in gear-fixed axes, R(phi) (X + r_p phi, Y + r_p + x m_n).
    let oy = g.r_p + g.x * m_n;
    let mut psi_troch = vec![f64::INFINITY; radii.len()];
    if rho > 0.0 {
        let n_phi = 6000;
        let n_arc = 80;
        let phi_max = 1.5 * ((g.r_a - g.r_f) / g.r_b + 2.0 * PI / g.z as f64);
        for ip in 0..=n_phi {
            let phi = -phi_max + 2.0 * phi_max * ip as f64 / n_phi as f64;
            let (sn, cs) = phi.sin_cos();
            for ia in 0..=n_arc {
                // the quarter of the rounding that faces the gear tooth: from the
                // tip-line tangent point (-pi/2) to the flank tangent point (-(pi - a))
                let th = -PI / 2.0 - (PI / 2.0 - a) * ia as f64 / n_arc as f64;
                let dx = xc + rho * th.cos() + g.r_p * phi;
                let dy = yc + rho * th.sin() + oy;
                let gx = cs * dx - sn * dy;
                let gy = sn * dx + cs * dy;
                let r = (gx * gx + gy * gy).sqrt();
                let ang = gx.atan2(gy);
                // a point at r' in (r_{k-1}, r_k] bounds psi(r_k) from above
                // (psi decreases outward), so the bin minimum converges from above
                let u = (r - g.r_f) / (g.r_a - g.r_f) * NR as f64;
                if u > -0.5 && u <= NR as f64 && ang > 0.0 {
                    let k = u.ceil().max(0.0) as usize;
                    psi_troch[k] = psi_troch[k].min(ang);
                }
            }
        }
    }
    // the lowest point of the rounding touches the root circle when it passes the
    // line of centres (X_c + r_p phi = 0), at the gear angle X_c / r_p
    if rho > 0.0 {
        psi_troch[0] = xc / g.r_p;
    }
    let mut prof = Vec::with_capacity(radii.len());
    for (k, &r) in radii.iter().enumerate() {
        // the involute bounds the tooth only above the form radius; below it the
        // rounding leaves the (thicker) trochoid fillet
        let inv_psi = if r >= g.r_form.max(g.r_b) {
            g.involute_half_angle(r, alpha_n, alpha_t)
        } else {
            f64::INFINITY
        };
        let mut psi = inv_psi.min(psi_troch[k]);
        if !psi.is_finite() {
            // below the base circle and not reached by the cutter samples: radial flank
            psi = g.involute_half_angle(g.r_b, alpha_n, alpha_t);
        }
        prof.push((r, psi));
    }
    let root = prof[0].1;
    (prof, root)
}
