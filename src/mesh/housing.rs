//! Parametric gearbox housings, meshed with hexahedra (hex20 or hex8) without any
//! external tool.
//!
//! The housing is a closed box: two end walls of thickness `wall_m` centred on the
//! bearing planes `z = bearing_planes_z_m[0]` and `[1]` (the walls carry the bearing
//! bores), side, top and bottom walls of the same thickness around the inner
//! outline `inner_x_m x inner_y_m`, a cylindrical boss around every bore that
//! protrudes `boss_protrusion_m` from both faces of each end wall, and four
//! mounting feet under the bottom wall at its corners (the `feet` node set, their
//! bottom faces, is where the housing is bolted down).
//!
//! Meshing: the box is cut by a tensor grid of x, y and z lines (walls, boss
//! tiles, feet); every material cell is a structured hexahedral block. A cell
//! that holds a bore is an O-grid: rings from the bore circle to the boss circle
//! (the boss) and from the boss circle to the cell's rectangle, with radial
//! lines, so the bore and boss surfaces are true cylinders (quadratic mid-edge
//! nodes on the circles). Blocks share nodes on common faces (merged by
//! position). Node sets: `<bore>_1` / `<bore>_2` (bore surface in the wall at
//! plane 0 / 1), `feet`. Element set `housing`.
//!
//! Seed 002 (Wang & Zhou 2025, section 2.3 and Fig. 9) reduces its housing FE
//! model to bearing-hole nodes; [`HousingSpec::seed004`] gives the housing of
//! the seed-004 pair (two shafts 156.19 mm apart, 200 mm between bearings).

use super::Mesh;
use crate::error::{Error, Result};
use serde::Deserialize;

mod generator;
use generator::Generator;

/// One bearing bore, through both end walls.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct BoreSpec {
    /// Name; node sets `<name>_1` and `<name>_2`.
    pub name: String,
    /// Bore axis position (x, y) [m].
    pub centre_xy_m: [f64; 2],
    /// Bore radius (bearing outer ring radius) [m].
    pub radius_m: f64,
    /// Outer radius of the boss around the bore [m]; default 1.4 x the bore radius.
    pub boss_radius_m: Option<f64>,
}

/// Geometry and mesh controls of a box housing. All lengths in metres.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct HousingSpec {
    /// Wall thickness t [m] (all walls).
    pub wall_m: f64,
    /// Inner outline in x [m]: `[x_min, x_max]` of the cavity.
    pub inner_x_m: [f64; 2],
    /// Inner outline in y [m]: `[y_min, y_max]`; the feet are under `y_min`.
    pub inner_y_m: [f64; 2],
    /// Mid-planes of the two end walls (the bearing planes) [m].
    pub bearing_planes_z_m: [f64; 2],
    /// Bores (each through both end walls).
    pub bores: Vec<BoreSpec>,
    /// How far each boss stands out of each face of an end wall [m].
    pub boss_protrusion_m: f64,
    /// Foot footprint side (x and z) [m].
    pub foot_width_m: f64,
    /// Foot height below the bottom wall [m].
    pub foot_height_m: f64,
    /// Target element edge in the wall planes [m].
    pub element_size_m: f64,
    /// Elements through the wall thickness.
    pub layers_through_wall: usize,
    /// `true`: hex20 (default); `false`: hex8.
    pub quadratic: bool,
}

impl Default for HousingSpec {
    fn default() -> Self {
        Self::seed004(0.02)
    }
}

/// Largest ratio of in-plane element size to through-wall element size accepted.
pub const MAX_WALL_ASPECT: f64 = 10.0;

impl HousingSpec {
    /// Housing of the seed-004 pair (Bruzzone & Rosso 2022: pinion shaft at the
    /// origin, gear shaft at x = m (z1 + z2) / 2 = 156.1875 mm, bearings at
    /// z = -/+100 mm) with wall thickness `wall_m`. Bores: 72 mm (pinion, a
    /// 35 x 72 mm ball bearing on the 36 mm shaft) and 110 mm (gear, 60 x 110 mm
    /// on the 60 mm hollow shaft) diameters; inner outline clears the gear tip
    /// circle (r_a = 133.9 mm) by 16 mm. These dimensions are ours, not the paper's.
    pub fn seed004(wall_m: f64) -> Self {
        HousingSpec {
            wall_m,
            inner_x_m: [-0.08, 0.31],
            inner_y_m: [-0.15, 0.15],
            bearing_planes_z_m: [-0.1, 0.1],
            bores: vec![
                BoreSpec {
                    name: "H1".into(),
                    centre_xy_m: [0.0, 0.0],
                    radius_m: 0.036,
                    boss_radius_m: None,
                },
                BoreSpec {
                    name: "H2".into(),
                    centre_xy_m: [0.1561875, 0.0],
                    radius_m: 0.055,
                    boss_radius_m: None,
                },
            ],
            boss_protrusion_m: 0.01,
            foot_width_m: 0.06,
            foot_height_m: 0.02,
            element_size_m: 0.015,
            layers_through_wall: 2,
            quadratic: true,
        }
    }

    fn boss_radius(b: &BoreSpec) -> f64 {
        b.boss_radius_m.unwrap_or(1.4 * b.radius_m)
    }

    /// Check the parameters; errors name the parameter (or bore) at fault.
    pub fn validate(&self) -> Result<()> {
        let pos = |v: f64, name: &str| -> Result<()> {
            if v > 0.0 && v.is_finite() {
                Ok(())
            } else {
                Err(Error::param(
                    format!("housing.{name}"),
                    format!("{v} must be > 0 and finite"),
                ))
            }
        };
        pos(self.wall_m, "wall_m")?;
        pos(self.element_size_m, "element_size_m")?;
        pos(self.boss_protrusion_m, "boss_protrusion_m")?;
        pos(self.foot_width_m, "foot_width_m")?;
        pos(self.foot_height_m, "foot_height_m")?;
        if self.layers_through_wall == 0 || self.layers_through_wall > 8 {
            return Err(Error::param(
                "housing.layers_through_wall",
                format!("{} must be 1..8", self.layers_through_wall),
            ));
        }
        for (name, r) in [("inner_x_m", self.inner_x_m), ("inner_y_m", self.inner_y_m)] {
            if !(r[1] > r[0]) || !r.iter().all(|v| v.is_finite()) {
                return Err(Error::param(
                    format!("housing.{name}"),
                    "needs [min, max] with max > min",
                ));
            }
        }
        let [z0, z1] = self.bearing_planes_z_m;
        if !(z1 - z0 > 2.0 * self.wall_m) {
            return Err(Error::param(
                "housing.bearing_planes_z_m",
                format!(
                    "the end walls ({:.1} mm thick) would touch: planes {z0} and {z1} m must be more than one wall thickness apart on each side",
                    self.wall_m * 1e3
                ),
            ));
        }
        let through = self.wall_m / self.layers_through_wall as f64;
        let aspect = self.element_size_m / through;
        if aspect > MAX_WALL_ASPECT {
            return Err(Error::param(
                "housing.wall_m",
                format!(
                    "a {:.2} mm wall is thinner than the mesh can resolve: {} layer(s) give {:.2} mm through the wall against {:.1} mm in plane (aspect {aspect:.1} > {MAX_WALL_ASPECT}); make the wall thicker, add layers_through_wall or lower element_size_m to <= {:.2} mm",
                    self.wall_m * 1e3,
                    self.layers_through_wall,
                    through * 1e3,
                    self.element_size_m * 1e3,
                    MAX_WALL_ASPECT * through * 1e3
                ),
            ));
        }
        if self.bores.is_empty() {
            return Err(Error::param(
                "housing.bores",
                "a housing needs at least one bore",
            ));
        }
        for (i, b) in self.bores.iter().enumerate() {
            let what = format!("housing.bores[{i}] `{}`", b.name);
            if b.name.is_empty() || self.bores[..i].iter().any(|o| o.name == b.name) {
                return Err(Error::param(
                    what,
                    "bore names must be non-empty and unique",
                ));
            }
            let ro = Self::boss_radius(b);
            if !(b.radius_m > 0.0 && ro > b.radius_m && ro.is_finite()) {
                return Err(Error::param(
                    what,
                    format!("needs 0 < radius_m ({}) < boss_radius_m ({ro})", b.radius_m),
                ));
            }
            let [x, y] = b.centre_xy_m;
            let (xi, yi) = (self.inner_x_m, self.inner_y_m);
            if !(x - ro >= xi[0] && x + ro <= xi[1] && y - ro >= yi[0] && y + ro <= yi[1]) {
                return Err(Error::param(
                    what,
                    format!(
                        "the bore at ({x}, {y}) m with its {:.1} mm boss lies (partly) outside the housing's inner outline x in [{}, {}] m, y in [{}, {}] m",
                        ro * 1e3,
                        xi[0],
                        xi[1],
                        yi[0],
                        yi[1]
                    ),
                ));
            }
            for o in &self.bores[..i] {
                let d = ((o.centre_xy_m[0] - x).powi(2) + (o.centre_xy_m[1] - y).powi(2)).sqrt();
                let need = Self::boss_radius(o) + ro;
                if d < need {
                    return Err(Error::param(
                        what.clone(),
                        format!(
                            "its boss overlaps the boss of bore `{}`: centres {:.1} mm apart, boss radii add up to {:.1} mm",
                            o.name,
                            d * 1e3,
                            need * 1e3
                        ),
                    ));
                }
            }
        }
        Ok(())
    }

    /// Mesh the housing (node and element ids 1-based).
    pub fn mesh(&self) -> Result<Mesh> {
        self.validate()?;
        Generator::new(self)?.run()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seed004_housing_volume_matches_the_solid_geometry() {
        for quadratic in [false, true] {
            // 30 mm feet stay clear of the boss squares (wider ones snap to them)
            let spec = HousingSpec {
                quadratic,
                foot_width_m: 0.03,
                ..HousingSpec::seed004(0.02)
            };
            let m = spec.mesh().unwrap();
            let t = spec.wall_m;
            let lx = spec.inner_x_m[1] - spec.inner_x_m[0] + 2.0 * t;
            let ly = spec.inner_y_m[1] - spec.inner_y_m[0] + 2.0 * t;
            let lz = spec.bearing_planes_z_m[1] - spec.bearing_planes_z_m[0] + t;
            let cavity = (lx - 2.0 * t) * (ly - 2.0 * t) * (lz - 2.0 * t);
            let fw = spec.foot_width_m;
            let mut v = lx * ly * lz - cavity + 4.0 * fw * fw * spec.foot_height_m;
            let pi = std::f64::consts::PI;
            for bore in &spec.bores {
                let ro = HousingSpec::boss_radius(bore);
                v -= 2.0 * pi * bore.radius_m.powi(2) * t;
                v += 2.0 * 2.0 * pi * (ro * ro - bore.radius_m.powi(2)) * spec.boss_protrusion_m;
            }
            let got = m.volume_m3().unwrap();
            // hex8 chords the circles: polygon area error ~ (2 pi / n)^2 / 6 of the bore
            let tol = if quadratic { 1e-5 } else { 1e-2 };
            assert!(
                (got - v).abs() < tol * v,
                "quadratic {quadratic}: {got} vs {v}"
            );
            for bore in &spec.bores {
                for w in 1..=2 {
                    let set = m.node_set(&format!("{}_{w}", bore.name)).unwrap();
                    assert!(set.len() > 20);
                    for &n in set {
                        let p = m.nodes[n];
                        let r = ((p[0] - bore.centre_xy_m[0]).powi(2)
                            + (p[1] - bore.centre_xy_m[1]).powi(2))
                        .sqrt();
                        assert!((r - bore.radius_m).abs() < 1e-9);
                    }
                }
            }
            assert!(!m.node_set("feet").unwrap().is_empty());
        }
    }
}
