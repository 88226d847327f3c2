//! Involute gear solids for the contact path: one convex solid per tooth (the 2D
//! involute tooth extruded over the face width), evaluated by parry's GJK/EPA through a
//! support map, and the tooth-pair contact query of one mesh.
//!
//! Both solids of a mesh span the same face width on parallel axes, so their overlap
//! is the overlap of the two sections times the width: the minimum translation out of
//! penetration lies in the section plane whenever the depth is less than the width
//! (micrometres against millimetres). The queries therefore run parry2d's GJK/EPA on
//! the sections: the same depth, normal and contact point as parry3d's on the
//! extruded solids, at a fraction of the cost (issue 22 item 5; the 3D query was
//! 3.9 us per tooth pair).
//!
//! Tooth section (standard spur gear, no profile shift; lengths in the solid's unit,
//! millimetres, see [`MM_PER_M`]): tooth centred on the local +x axis, flanks at the
//! half-angle
//!
//! `psi(r) = pi / (2 z) - s_thin / (2 r_p) + inv(alpha) - inv(alpha_r)`,
//! `cos(alpha_r) = r_b / r`, `inv(a) = tan a - a`
//!
//! (ISO 21771 tooth thickness, thinned by the arc `s_thin` on the pitch circle for
//! backlash), sampled uniformly in the roll angle `phi = tan(alpha_r)` from the base
//! circle to the tip (uniform roll keeps the chord sagitta `rho dphi^2 / 8` small where
//! the curvature radius `rho = r_b phi` is small), a radial line from the base circle
//! down to the root circle, the root chord, and the tip arc. The section is convex,
//! and GJK/EPA use its exact support function, with no hull mesh.
//!
//! Queries run in millimetres because parry's GJK/EPA tolerances are absolute:
//! micrometre penetrations in metres would be lost (see ../shared/DESIGN.md section 6).

use crate::error::{Error, Result};
use crate::tooth::involute::inv;
use parry2d_f64::math::{Isometry, Point, Real, Vector};
use parry2d_f64::na::Unit;
use parry2d_f64::query::epa::EPA;
use parry2d_f64::query::gjk::{self, CSOPoint, GJKResult, VoronoiSimplex};
use parry2d_f64::shape::SupportMap;
use std::f64::consts::PI;

/// Millimetres per metre: the length unit of the solids and the contact queries.
pub const MM_PER_M: f64 = 1000.0;

/// One tooth: a convex polygon in the xy plane extruded over `z in [-h, h]` [mm].
#[derive(Debug, Clone)]
pub struct ExtrudedTooth {
    /// Section vertices, counter-clockwise [mm].
    pub section_mm: Vec<[f64; 2]>,
    /// Half the face width [mm].
    pub half_width_mm: f64,
    /// Outward normal direction of edge `i` (from vertex i to i+1) as a pseudo-angle
    /// (see [`pseudo_angle`]), unwrapped to increase from `edge_angles[0]`: the support
    /// vertex of a direction is found by binary search on it.
    edge_angles: Vec<f64>,
}

/// A monotone stand-in for `atan2(y, x)`: `1 - x / (|x| + |y|)` for `y >= 0`, `3 + x /
/// (|x| + |y|)` below, in `[0, 4)` for one turn. It orders directions as the angle
/// does (period 4 instead of 2 pi) without a transcendental call, which is all the
/// support search needs.
fn pseudo_angle(x: f64, y: f64) -> f64 {
    let p = x / (x.abs() + y.abs());
    if y >= 0.0 {
        1.0 - p
    } else {
        3.0 + p
    }
}

/// One turn of [`pseudo_angle`].
const TURN: f64 = 4.0;

impl ExtrudedTooth {
    /// A tooth from its convex section (counter-clockwise) [mm] and half width [mm].
    pub fn new(section_mm: Vec<[f64; 2]>, half_width_mm: f64) -> Self {
        let n = section_mm.len();
        let mut edge_angles = Vec::with_capacity(n);
        for i in 0..n {
            let (a, b) = (section_mm[i], section_mm[(i + 1) % n]);
            // outward normal of a counter-clockwise edge: (dy, -dx)
            let mut ang = pseudo_angle(b[1] - a[1], -(b[0] - a[0]));
            if let Some(&last) = edge_angles.last() {
                while ang < last {
                    ang += TURN;
                }
            }
            edge_angles.push(ang);
        }
        ExtrudedTooth {
            section_mm,
            half_width_mm,
            edge_angles,
        }
    }

    /// The section vertex furthest along the in-plane direction `(dx, dy)`.
    fn support_2d(&self, dx: f64, dy: f64) -> [f64; 2] {
        let a0 = self.edge_angles[0];
        let mut t = pseudo_angle(dx, dy);
        while t < a0 {
            t += TURN;
        }
        while t >= a0 + TURN {
            t -= TURN;
        }
        // the support vertex is where the edge normals pass the direction: the start of
        // the first edge whose normal angle is >= t (vertex i starts edge i)
        let i = self.edge_angles.partition_point(|&e| e < t);
        self.section_mm[i % self.section_mm.len()]
    }
}

impl SupportMap for ExtrudedTooth {
    fn local_support_point(&self, dir: &Vector<Real>) -> Point<Real> {
        let p = self.support_2d(dir.x, dir.y);
        Point::new(p[0], p[1])
    }
}

/// What the last query of one tooth pair left: its direction (the normal, or the
/// separating axis) in gear 1's tooth frame, a lower bound of the gap [mm] (0 in
/// contact) and the body angles it was found at [rad].
#[derive(Debug, Clone, Copy)]
struct PairMemo {
    teeth: (u32, u32),
    dir: Unit<Vector<Real>>,
    gap_mm: f64,
    theta: [f64; 2],
}

/// Work arrays of the tooth-pair queries, made once per run: GJK's simplex, EPA's
/// polygon and heap, and what each tooth pair's last query found. GJK starts from the
/// pair's last direction (the normal turns little in one time step), and a pair known
/// to be apart is not queried again until the gears could have closed its gap.
#[derive(Default)]
pub struct QueryWork {
    simplex: VoronoiSimplex,
    epa: EPA,
    last: Vec<PairMemo>,
    next: Vec<PairMemo>,
    /// Queries skipped because a gap bound showed the pair apart.
    pub skipped: usize,
}

impl std::fmt::Debug for QueryWork {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("QueryWork")
            .field("pairs", &self.last.len())
            .finish()
    }
}

/// Geometry of one gear of the contact path.
#[derive(Debug, Clone)]
pub struct GearSolid {
    /// Number of teeth.
    pub teeth: u32,
    /// Pitch, base, tip and root radii [m].
    pub pitch_radius_m: f64,
    /// Base radius [m].
    pub base_radius_m: f64,
    /// Tip radius [m].
    pub tip_radius_m: f64,
    /// Root radius [m].
    pub root_radius_m: f64,
    /// The tooth solid, centred on the local +x axis [mm].
    pub tooth: ExtrudedTooth,
}

impl GearSolid {
    /// A standard spur gear (addendum 1 m, dedendum 1.25 m): `teeth`, module [m],
    /// pressure angle [rad], face width [m], tooth thinning on the pitch circle [m] and
    /// `segments` chords per flank.
    pub fn new(
        teeth: u32,
        module_m: f64,
        pressure_angle_rad: f64,
        face_width_m: f64,
        thinning_m: f64,
        segments: usize,
    ) -> Result<Self> {
        if teeth < 8 {
            return Err(Error::param("teeth", format!("must be >= 8, got {teeth}")));
        }
        if !(module_m > 0.0
            && face_width_m > 0.0
            && module_m.is_finite()
            && face_width_m.is_finite())
        {
            return Err(Error::param("module_m / face_width_m", "must be positive"));
        }
        if !(pressure_angle_rad > 0.1 && pressure_angle_rad < 0.6) {
            return Err(Error::param("pressure_angle", "must be in (0.1, 0.6) rad"));
        }
        if segments < 4 {
            return Err(Error::param("segments", "at least 4 chords per flank"));
        }
        let z = teeth as f64;
        let rp = 0.5 * z * module_m;
        let rb = rp * pressure_angle_rad.cos();
        let ra = rp + module_m;
        let rf = rp - 1.25 * module_m;
        let psi = |r: f64| -> f64 {
            let ar = (rb / r).min(1.0).acos();
            PI / (2.0 * z) - thinning_m / (2.0 * rp) + inv(pressure_angle_rad) - inv(ar)
        };
        if !(thinning_m >= 0.0) || psi(ra) <= 0.0 {
            return Err(Error::param(
                "thinning_m",
                format!("{thinning_m} m leaves no tooth tip (pointed tooth)"),
            ));
        }
        let to_mm = |r: f64, a: f64| [r * a.cos() * MM_PER_M, r * a.sin() * MM_PER_M];
        let r_start = rb.max(rf);
        let phi0 = ((r_start / rb).powi(2) - 1.0).max(0.0).sqrt();
        let phi1 = ((ra / rb).powi(2) - 1.0).sqrt();
        let flank: Vec<f64> = (0..=segments)
            .map(|i| {
                let phi = phi0 + (phi1 - phi0) * i as f64 / segments as f64;
                rb * (1.0 + phi * phi).sqrt()
            })
            .collect();
        let mut sec = Vec::new();
        // flank vertices pushed out along the outward normal by half the chord sagitta
        // rho dphi^2 / 8 (rho = r_b phi the involute's curvature radius): vertices lie
        // s/2 outside the involute and chord midpoints s/2 inside, which halves the
        // worst depth error of an inscribed polygon and centres it on zero
        let dphi = (phi1 - phi0) / segments as f64;
        let offset = |r: f64, sign: f64| -> [f64; 2] {
            let a = sign * psi(r);
            let phi = ((r / rb).powi(2) - 1.0).max(0.0).sqrt();
            let half_sag = 0.5 * rb * phi * dphi * dphi / 8.0;
            // outward normal of the flank: the line of action direction, at the roll
            // angle from the radius (involute normal tangent to the base circle)
            let ar = (rb / r).min(1.0).acos();
            let nd = a + sign * (0.5 * PI - ar);
            let p = [r * a.cos(), r * a.sin()];
            [
                (p[0] + half_sag * nd.cos()) * MM_PER_M,
                (p[1] + half_sag * nd.sin()) * MM_PER_M,
            ]
        };
        // right flank (below the x axis), root to tip
        if rf < rb {
            sec.push(to_mm(rf, -psi(rb)));
        }
        for &r in &flank {
            sec.push(offset(r, -1.0));
        }
        // tip arc
        let pt = psi(ra);
        for i in 1..4 {
            sec.push(to_mm(ra, -pt + 2.0 * pt * i as f64 / 4.0));
        }
        for &r in flank.iter().rev() {
            sec.push(offset(r, 1.0));
        }
        if rf < rb {
            sec.push(to_mm(rf, psi(rb)));
        }
        Ok(GearSolid {
            teeth,
            pitch_radius_m: rp,
            base_radius_m: rb,
            tip_radius_m: ra,
            root_radius_m: rf,
            tooth: ExtrudedTooth::new(sec, 0.5 * face_width_m * MM_PER_M),
        })
    }

    /// Angular pitch `2 pi / z` [rad].
    pub fn pitch_angle_rad(&self) -> f64 {
        2.0 * PI / self.teeth as f64
    }
}

/// One tooth-pair contact of a mesh, in world coordinates [m].
#[derive(Debug, Clone, Copy)]
pub struct ToothContact {
    /// Penetration depth [m] (> 0).
    pub depth_m: f64,
    /// Unit normal from gear 1's tooth into gear 2's (in the xy plane).
    pub normal: [f64; 2],
    /// Contact point (midway between the two surface points) [m].
    pub point_m: [f64; 2],
    /// Tooth indices on gear 1 and gear 2.
    pub teeth: (u32, u32),
}

/// A mesh of two gear solids on parallel z axes at fixed centres.
#[derive(Debug, Clone)]
pub struct MeshGeometry {
    /// The two gears.
    pub gears: [GearSolid; 2],
    /// Centres in the xy plane [m].
    pub centres_m: [[f64; 2]; 2],
    /// Axial position of the mesh plane [m] (both solids centred on it).
    pub z_m: f64,
    /// Angle of tooth 0 of each gear at body angle 0 [rad] (gear 1: tooth 0 on the line
    /// of centres; gear 2: a tooth space there, so the backlash is shared equally).
    pub phase_rad: [f64; 2],
}

impl MeshGeometry {
    /// Two gears at the centre distance `r_p1 + r_p2` along `direction_rad` from the
    /// first centre.
    pub fn new(
        g1: GearSolid,
        g2: GearSolid,
        centre1_m: [f64; 2],
        direction_rad: f64,
        z_m: f64,
    ) -> Self {
        let a = g1.pitch_radius_m + g2.pitch_radius_m;
        let c2 = [
            centre1_m[0] + a * direction_rad.cos(),
            centre1_m[1] + a * direction_rad.sin(),
        ];
        let p2 = g2.pitch_angle_rad();
        MeshGeometry {
            phase_rad: [direction_rad, direction_rad + PI + 0.5 * p2],
            gears: [g1, g2],
            centres_m: [centre1_m, c2],
            z_m,
        }
    }

    fn tooth_pose(&self, g: usize, theta: f64, k: u32) -> Isometry<Real> {
        let a = theta + self.phase_rad[g] + k as f64 * self.gears[g].pitch_angle_rad();
        Isometry::new(
            Vector::new(
                self.centres_m[g][0] * MM_PER_M,
                self.centres_m[g][1] * MM_PER_M,
            ),
            a,
        )
    }

    /// Teeth of gear `g` near the line of centres at body angle `theta`: `(index,
    /// signed tangential position of the tooth's pitch point [m])`.
    fn teeth_near(&self, g: usize, theta: f64) -> Vec<(u32, f64)> {
        let gear = &self.gears[g];
        let towards = self.phase_rad[0] + if g == 0 { 0.0 } else { PI };
        let p = gear.pitch_angle_rad();
        let mut out = Vec::new();
        // tooth k sits at theta + phase + k p; nearest k to the line of centres
        let rel = (towards - theta - self.phase_rad[g]) / p;
        let k0 = rel.round() as i64;
        for dk in -2..=2 {
            let k = (k0 + dk).rem_euclid(gear.teeth as i64) as u32;
            let a = theta + self.phase_rad[g] + k as f64 * p - towards;
            let a = (a + PI).rem_euclid(2.0 * PI) - PI;
            if a.abs() < 1.25 * p {
                // tangential coordinate along the common perpendicular, one sense for both
                let t = gear.pitch_radius_m * a.sin() * if g == 0 { 1.0 } else { -1.0 };
                out.push((k, t));
            }
        }
        out
    }

    /// All tooth-pair contacts at body angles `theta` [rad]: every pair of neighbouring
    /// teeth near the line of centres is queried (front and back flanks alike; parry's
    /// contact on a compound would return only the deepest).
    ///
    /// Returns the contacts and the number of tooth-pair queries made. One-off form of
    /// [`MeshGeometry::contacts_with`].
    pub fn contacts(&self, theta: [f64; 2]) -> (Vec<ToothContact>, usize) {
        let mut out = Vec::new();
        let q = self.contacts_with(theta, &mut QueryWork::default(), &mut out);
        (out, q)
    }

    /// [`MeshGeometry::contacts`] into `out` (cleared first), with work arrays and
    /// warm starts kept in `work` from one call to the next; returns the number of
    /// tooth-pair queries.
    ///
    /// Each query is parry2d's GJK from the pair's last normal (or the line between
    /// the tooth frames), then EPA when the sections overlap: the penetration depth
    /// `-dist`, the normal out of gear 1's tooth and the two surface points, in gear
    /// 1's tooth frame [mm].
    pub fn contacts_with(
        &self,
        theta: [f64; 2],
        work: &mut QueryWork,
        out: &mut Vec<ToothContact>,
    ) -> usize {
        out.clear();
        work.next.clear();
        let mut queries = 0;
        let near1 = self.teeth_near(0, theta[0]);
        let near2 = self.teeth_near(1, theta[1]);
        let pitch = 2.0 * PI * self.gears[0].pitch_radius_m / self.gears[0].teeth as f64;
        let (g1, g2) = (&self.gears[0].tooth, &self.gears[1].tooth);
        for &(k1, t1) in &near1 {
            let pose1 = self.tooth_pose(0, theta[0], k1);
            for &(k2, t2) in &near2 {
                if (t1 - t2).abs() > 0.75 * pitch {
                    continue;
                }
                let memo = work.last.iter().find(|m| m.teeth == (k1, k2)).copied();
                if let Some(m) = memo {
                    // a rigid turn d_theta moves no point of a tooth by more than
                    // r_a |d_theta|, so a gap g cannot close while the two turns
                    // together move less than g
                    let motion_mm = MM_PER_M
                        * (self.gears[0].tip_radius_m * (theta[0] - m.theta[0]).abs()
                            + self.gears[1].tip_radius_m * (theta[1] - m.theta[1]).abs());
                    if motion_mm < m.gap_mm {
                        work.next.push(m);
                        work.skipped += 1;
                        continue;
                    }
                }
                let pose2 = self.tooth_pose(1, theta[1], k2);
                let pos12 = pose1.inv_mul(&pose2);
                queries += 1;
                let dir = memo
                    .map(|m| m.dir)
                    .or_else(|| Unit::try_new(pos12.translation.vector, 1e-12))
                    .unwrap_or_else(Vector::x_axis);
                work.simplex
                    .reset(CSOPoint::from_shapes(&pos12, g1, g2, &dir));
                let mut remember = |dir: Unit<Vector<Real>>, gap_mm: f64| {
                    work.next.push(PairMemo {
                        teeth: (k1, k2),
                        dir,
                        gap_mm,
                        theta,
                    })
                };
                let result = match gjk::closest_points(&pos12, g1, g2, 0.0, true, &mut work.simplex)
                {
                    GJKResult::Intersection => {
                        work.epa.closest_points(&pos12, g1, g2, &work.simplex)
                    }
                    // apart: the Minkowski difference lies on the far side of the plane
                    // through its support point along d, so -d . support is a lower
                    // bound of the gap
                    GJKResult::NoIntersection(d) => {
                        let gap = -d.dot(&CSOPoint::from_shapes(&pos12, g1, g2, &d).point.coords);
                        remember(d, gap.max(0.0));
                        None
                    }
                    // touching within GJK's resolution: no force, no skipping
                    GJKResult::Proximity(d) | GJKResult::ClosestPoints(_, _, d) => {
                        remember(d, 0.0);
                        None
                    }
                };
                let Some((p1, p2_1, n1)) = result else {
                    continue;
                };
                work.next.push(PairMemo {
                    teeth: (k1, k2),
                    dir: n1,
                    gap_mm: 0.0,
                    theta,
                });
                let dist = (p2_1 - p1).dot(&n1);
                if dist < 0.0 {
                    let n = pose1.rotation * n1.into_inner();
                    let w1 = pose1 * p1;
                    let w2 = pose1 * p2_1;
                    let nn = (n.x * n.x + n.y * n.y).sqrt();
                    out.push(ToothContact {
                        depth_m: -dist / MM_PER_M,
                        normal: [n.x / nn, n.y / nn],
                        point_m: [
                            0.5 * (w1.x + w2.x) / MM_PER_M,
                            0.5 * (w1.y + w2.y) / MM_PER_M,
                        ],
                        teeth: (k1, k2),
                    });
                }
            }
        }
        std::mem::swap(&mut work.last, &mut work.next);
        queries
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn support_by_bisection_equals_the_scan() {
        let g = GearSolid::new(18, 0.25e-3, 20f64.to_radians(), 3e-3, 5e-6, 64).unwrap();
        let t = &g.tooth;
        for i in 0..3600 {
            let a = i as f64 * 0.1f64.to_radians() - 1.0;
            let (dx, dy) = (a.cos(), a.sin());
            let best = t
                .section_mm
                .iter()
                .map(|v| v[0] * dx + v[1] * dy)
                .fold(f64::MIN, f64::max);
            let s = t.support_2d(dx, dy);
            assert!(
                (s[0] * dx + s[1] * dy - best).abs() < 1e-12,
                "direction {a}"
            );
        }
    }

    #[test]
    fn section_is_convex_and_on_the_involute() {
        let g = GearSolid::new(18, 0.25e-3, 20f64.to_radians(), 3e-3, 0.0, 32).unwrap();
        let s = &g.tooth.section_mm;
        let n = s.len();
        for i in 0..n {
            let (a, b, c) = (s[i], s[(i + 1) % n], s[(i + 2) % n]);
            let cross = (b[0] - a[0]) * (c[1] - b[1]) - (b[1] - a[1]) * (c[0] - b[0]);
            assert!(cross > -1e-12, "reflex vertex {i}: {cross}");
        }
        // pitch-circle tooth thickness p/2 (no thinning): the flank crosses r_p at
        // half-angle pi / (2 z)
        assert!((g.pitch_radius_m - 2.25e-3).abs() < 1e-15);
        let psi_p = PI / 36.0;
        let polar: Vec<(f64, f64)> = s
            .iter()
            .filter(|v| v[1] > 0.0)
            .map(|v| {
                (
                    (v[0] * v[0] + v[1] * v[1]).sqrt() / MM_PER_M,
                    v[1].atan2(v[0]),
                )
            })
            .collect();
        let i = polar
            .windows(2)
            .position(|w| (w[0].0 - g.pitch_radius_m) * (w[1].0 - g.pitch_radius_m) <= 0.0)
            .expect("flank crosses the pitch circle");
        let ((r0, a0), (r1, a1)) = (polar[i], polar[i + 1]);
        let a = a0 + (a1 - a0) * (g.pitch_radius_m - r0) / (r1 - r0);
        assert!((a / psi_p - 1.0).abs() < 1e-3, "{a} vs {psi_p}");
    }
}
