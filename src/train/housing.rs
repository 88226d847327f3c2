//! A train's gearbox housing as a solid FE model reduced to its bearing holes, the
//! workflow of seed 002 (Wang & Zhou 2025, section 2.3, Table 2, Eqs. 5-6, Fig. 9):
//! FE housing -> radial stiffness of every bearing hole -> in series with the
//! bearings -> supports of the lumped train (complete model), merged holes in the
//! simplified one.
//!
//! **Geometry** ([`TrainHousingSpec`], the optional `[housing]` table of a train file).
//! Shaft 0 sits at the origin; shaft `i + 1` at shaft `i` plus the centre distance
//! `a = m (z_1 + z_2) / 2` [m] of mesh `i` along its `centre_line_angle_deg`. The
//! box's inner outline clears every gear's tip circle `r_a = m (z / 2 + 1)` by
//! `clearance_m`; the two end walls carry the bores, their mid-planes (the bearing
//! planes) `bearing_span_m` apart. Every shaft has one bore in each end wall; the
//! bore radius (the bearing's outer-ring radius) defaults to 0.45 x the smallest root
//! radius `r_f = m (z / 2 - 1.25)` of the shaft's gears, and its boss to 1.25 x the
//! bore radius (small enough for the block-structured mesh of close shafts). The box is meshed by
//! [`crate::mesh::housing`] (hex20) and Guyan-reduced to one RBE2 master per bore
//! (`<shaft>_1`, `<shaft>_2`) and one on the feet, which is clamped.
//!
//! **Hole stiffness.** With `C` [m/N] the compliance of the reduced housing at the
//! bores' radial DOFs (every other master DOF free, feet clamped), the housing
//! stiffness of shaft `s` in direction `d` (x or y) is that of its two holes loaded
//! together by half the force each:
//!
//! `k_h(s, d) = 4 / (C_11 + C_12 + C_21 + C_22)`  [N/m]  (holes 1, 2 of shaft s, dir d),
//!
//! and seed 002's Table-2 value of a single hole is `1 / C_jj`. Each shaft's
//! `bearing_stiffness_n_per_m` (both bearings) is split equally between its two
//! holes, in x and in y.
//!
//! **Supports of the complete model.** `K_eff` [N/m] is the stiffness of the bearings
//! and the housing at the shafts' translations (`2 n` DOFs: shaft x, y), the holes
//! condensed out: `K_eff = K_uu - K_uh (K_h + K_b)^-1 K_hu` with `K_h = C^-1`. The
//! lumped train has one support per shaft and direction; we take the one seen when
//! only that shaft is loaded (every other shaft free):
//! `k(s, d) = 1 / (K_eff^-1)_(s,d),(s,d)`. For a housing symmetric about the mid-plane
//! between the bearing planes this is exactly the series law of seed 002 Eq. 5,
//! `k = k_b k_h / (k_b + k_h)` (tested). [`Model::couple_supports`] puts the whole
//! `K_eff`, with the coupling between shafts through the housing, into the model.
//!
//! **Merged holes.** Seed 002 Eq. 6 adds the supports of the merged shafts. Tied on
//! the FE housing instead ([`HousingSupports::tied_n_per_m`]), the merged shafts move
//! as one body and the housing's compliance between their holes is kept:
//! `k_tied(S, d) = 1 / (T^T K_eff T)^-1` at the group's DOF, with `T` tying the shafts
//! of `S` together and leaving every other shaft free.

use super::{Model, Train};
use crate::error::{Error, Result};
use crate::fe::assembly::SolidAssembly;
use crate::fe::coupling::{CouplingKind, Master};
use crate::fe::material::Isotropic;
use crate::linalg::Matrix;
use crate::mesh::housing::{BoreSpec, HousingSpec};
use faer::linalg::solvers::Solve;
use serde::Deserialize;
use std::collections::BTreeMap;

/// The `[housing]` table of a train file: a box housing around the train's gears.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TrainHousingSpec {
    /// Wall thickness, every wall [m].
    pub wall_m: f64,
    /// Gap between the gears' tip circles (and faces) and the inner walls [m].
    #[serde(default = "default_clearance")]
    pub clearance_m: f64,
    /// Distance between the two bearing planes (end-wall mid-planes) [m]; default the
    /// widest face width + 2 `clearance_m` + `wall_m`.
    pub bearing_span_m: Option<f64>,
    /// Bore radius per shaft name [m]; default 0.45 x the smallest root radius of the
    /// shaft's gears.
    #[serde(default)]
    pub bore_radii_m: BTreeMap<String, f64>,
    /// Target element edge in the wall planes [m].
    #[serde(default = "default_element")]
    pub element_size_m: f64,
    /// Elements through the wall thickness.
    #[serde(default = "default_layers")]
    pub layers_through_wall: usize,
    /// Young's modulus [Pa] (default steel, 2.1e11).
    #[serde(default = "default_e")]
    pub youngs_modulus_pa: f64,
    /// Poisson's ratio [-] (default 0.3).
    #[serde(default = "default_nu")]
    pub poisson_ratio: f64,
    /// Density [kg/m^3] (default 7850).
    #[serde(default = "default_rho")]
    pub density_kg_m3: f64,
}

fn default_clearance() -> f64 {
    0.02
}
fn default_element() -> f64 {
    0.025
}
fn default_layers() -> usize {
    1
}
fn default_e() -> f64 {
    2.1e11
}
fn default_nu() -> f64 {
    0.3
}
fn default_rho() -> f64 {
    7850.0
}

impl TrainHousingSpec {
    /// A housing of wall `wall_m` with every other key at its default.
    pub fn with_wall(wall_m: f64) -> Self {
        TrainHousingSpec {
            wall_m,
            clearance_m: default_clearance(),
            bearing_span_m: None,
            bore_radii_m: BTreeMap::new(),
            element_size_m: default_element(),
            layers_through_wall: default_layers(),
            youngs_modulus_pa: default_e(),
            poisson_ratio: default_nu(),
            density_kg_m3: default_rho(),
        }
    }
}

/// The housing reduced to the train's bearing holes.
#[derive(Debug, Clone)]
pub struct HousingSupports {
    /// The generated box (geometry and mesh controls).
    pub geometry: HousingSpec,
    /// Shaft centres (x, y) [m], in the train's shaft order.
    pub centres_m: Vec<[f64; 2]>,
    /// Nodes and elements of the FE housing.
    pub nodes: usize,
    /// Elements of the FE housing.
    pub elements: usize,
    /// Single-hole stiffness `1 / C_jj` per shaft, hole (1, 2) and direction (x, y)
    /// [N/m] (seed 002's Table 2).
    pub hole_n_per_m: Vec<[[f64; 2]; 2]>,
    /// Housing stiffness of each shaft's two holes together, x and y [N/m].
    pub housing_n_per_m: Vec<[f64; 2]>,
    /// Bearing stiffness of each shaft (both bearings) [N/m].
    pub bearing_n_per_m: Vec<f64>,
    /// Coupled support stiffness at the shafts' translations, bearings included:
    /// row/column `2 s + d` is shaft `s`, direction `d` [N/m].
    pub effective_n_per_m: Matrix,
}

fn invert(a: &Matrix, what: &str) -> Result<Matrix> {
    let n = a.nrows();
    let inv = a.partial_piv_lu().solve(Matrix::identity(n, n));
    if (0..n).all(|i| (0..n).all(|j| inv[(i, j)].is_finite())) {
        Ok(inv)
    } else {
        Err(Error::Numerical(format!("{what}: singular matrix")))
    }
}

impl HousingSupports {
    /// Build and reduce the housing of `train` (see the module docs). The errors name
    /// the `housing.*` key or shaft at fault.
    pub fn new(train: &Train, spec: &TrainHousingSpec) -> Result<Self> {
        let pos = |v: f64, n: &str| -> Result<()> {
            if v > 0.0 && v.is_finite() {
                Ok(())
            } else {
                Err(Error::param(
                    format!("housing.{n}"),
                    format!("must be positive, got {v}"),
                ))
            }
        };
        pos(spec.wall_m, "wall_m")?;
        pos(spec.clearance_m, "clearance_m")?;
        pos(spec.youngs_modulus_pa, "youngs_modulus_pa")?;
        pos(spec.density_kg_m3, "density_kg_m3")?;
        let ts = &train.spec;
        for name in spec.bore_radii_m.keys() {
            if !train.shafts.iter().any(|s| &s.name == name) {
                return Err(Error::UnknownName {
                    kind: "shaft",
                    name: name.clone(),
                    by: "housing.bore_radii_m".into(),
                });
            }
        }
        // shaft centres along the power path
        let n = train.shafts.len();
        let mut centres = vec![[0.0f64; 2]; n];
        let gear = |name: &str| ts.gears.iter().find(|g| g.name == name);
        for (i, m) in train.meshes.iter().enumerate() {
            let me = ts
                .meshes
                .iter()
                .find(|e| e.name == m.name)
                .expect("a train mesh comes from the spec");
            let (a, b) = (gear(&me.driver).unwrap(), gear(&me.driven).unwrap());
            let dist = 0.5 * a.module_m * (a.teeth + b.teeth) as f64;
            let phi = me.centre_line_angle_deg.to_radians();
            centres[i + 1] = [
                centres[i][0] + dist * phi.cos(),
                centres[i][1] + dist * phi.sin(),
            ];
        }
        // outline, span and bores
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        let mut face = 0.0f64;
        let mut bores = Vec::new();
        for (s, sh) in train.shafts.iter().enumerate() {
            let gears: Vec<_> = ts.gears.iter().filter(|g| g.shaft == sh.name).collect();
            let tip = gears
                .iter()
                .map(|g| g.module_m * (0.5 * g.teeth as f64 + 1.0))
                .fold(0.0, f64::max);
            let root = gears
                .iter()
                .map(|g| g.module_m * (0.5 * g.teeth as f64 - 1.25))
                .fold(f64::INFINITY, f64::min);
            face = gears.iter().map(|g| g.face_width_m).fold(face, f64::max);
            for d in 0..2 {
                lo[d] = lo[d].min(centres[s][d] - tip - spec.clearance_m);
                hi[d] = hi[d].max(centres[s][d] + tip + spec.clearance_m);
            }
            let radius = match spec.bore_radii_m.get(&sh.name) {
                Some(&r) => {
                    pos(r, &format!("bore_radii_m.{}", sh.name))?;
                    r
                }
                None => 0.45 * root,
            };
            bores.push(BoreSpec {
                name: sh.name.clone(),
                centre_xy_m: centres[s],
                radius_m: radius,
                boss_radius_m: Some(1.25 * radius),
            });
        }
        let span = spec
            .bearing_span_m
            .unwrap_or(face + 2.0 * spec.clearance_m + spec.wall_m);
        pos(span, "bearing_span_m")?;
        let geometry = HousingSpec {
            wall_m: spec.wall_m,
            inner_x_m: [lo[0], hi[0]],
            inner_y_m: [lo[1], hi[1]],
            bearing_planes_z_m: [-0.5 * span, 0.5 * span],
            bores,
            boss_protrusion_m: 0.01,
            foot_width_m: 0.06,
            foot_height_m: 0.02,
            element_size_m: spec.element_size_m,
            layers_through_wall: spec.layers_through_wall,
            quadratic: true,
        };
        let mesh = geometry.mesh()?;
        let mat = Isotropic::new(
            spec.youngs_modulus_pa,
            spec.poisson_ratio,
            spec.density_kg_m3,
        )
        .map_err(|e| Error::param("housing (material)", e.to_string()))?;
        let asm = SolidAssembly::new(&mesh, &mat)?;
        let mut masters = Vec::new();
        for sh in &train.shafts {
            for h in 1..=2 {
                let set = format!("{}_{h}", sh.name);
                masters.push(Master::on_set(&mesh, &set, &set, CouplingKind::Rbe2)?);
            }
        }
        masters.push(Master::on_set(&mesh, "FEET", "feet", CouplingKind::Rbe2)?);
        let red = crate::reduction::guyan::guyan(&asm, &mesh, &masters)?;
        // feet clamped: drop the last master's 6 DOFs
        let nf = 12 * n;
        let k_free = Matrix::from_fn(nf, nf, |i, j| red.stiffness[(i, j)]);
        let c_all = invert(&k_free, "housing stiffness with the feet clamped")?;
        // radial hole DOFs: (shaft s, hole a, dir d) -> 4 s + 2 a + d; master 2 s + a
        let hole = |s: usize, a: usize, d: usize| 6 * (2 * s + a) + d;
        let nh = 4 * n;
        let c_h = Matrix::from_fn(nh, nh, |p, q| {
            c_all[(
                hole(p / 4, (p / 2) % 2, p % 2),
                hole(q / 4, (q / 2) % 2, q % 2),
            )]
        });
        let mut hole_n_per_m = vec![[[0.0; 2]; 2]; n];
        let mut housing_n_per_m = vec![[0.0; 2]; n];
        for s in 0..n {
            for d in 0..2 {
                let mut sum = 0.0;
                for a in 0..2 {
                    hole_n_per_m[s][a][d] = 1.0 / c_h[(4 * s + 2 * a + d, 4 * s + 2 * a + d)];
                    for b in 0..2 {
                        sum += c_h[(4 * s + 2 * a + d, 4 * s + 2 * b + d)];
                    }
                }
                housing_n_per_m[s][d] = 4.0 / sum;
            }
        }
        let bearing_n_per_m: Vec<f64> = train
            .shafts
            .iter()
            .map(|s| ts.shafts.iter().find(|t| t.name == s.name).unwrap())
            .map(|s| s.bearing_stiffness_n_per_m)
            .collect();
        // K_eff = K_uu - K_uh (K_h + K_b)^-1 K_hu
        let mut k_hh = invert(&c_h, "housing hole compliance")?;
        for p in 0..nh {
            k_hh[(p, p)] += 0.5 * bearing_n_per_m[p / 4];
        }
        let k_hh_inv = invert(&k_hh, "housing and bearing stiffness")?;
        let nu = 2 * n;
        // K_uh[(2 s + d), (4 s + 2 a + d)] = -k_b / 2
        let effective = Matrix::from_fn(nu, nu, |i, j| {
            let (si, di, sj, dj) = (i / 2, i % 2, j / 2, j % 2);
            let mut v = if i == j { bearing_n_per_m[si] } else { 0.0 };
            for a in 0..2 {
                for b in 0..2 {
                    let (p, q) = (4 * si + 2 * a + di, 4 * sj + 2 * b + dj);
                    v -= 0.25 * bearing_n_per_m[si] * bearing_n_per_m[sj] * k_hh_inv[(p, q)];
                }
            }
            v
        });
        let effective =
            Matrix::from_fn(nu, nu, |i, j| 0.5 * (effective[(i, j)] + effective[(j, i)]));
        Ok(HousingSupports {
            geometry,
            centres_m: centres,
            nodes: mesh.nodes.len(),
            elements: mesh.elements.len(),
            hole_n_per_m,
            housing_n_per_m,
            bearing_n_per_m,
            effective_n_per_m: effective,
        })
    }

    /// Support stiffness, x and y [N/m], of the shafts `group` moving as one body
    /// (tied), every other shaft free, bearings included (see the module docs). A
    /// group of one shaft gives that shaft's support in the complete model.
    pub fn tied_n_per_m(&self, group: &[usize]) -> Result<[f64; 2]> {
        let n = self.centres_m.len();
        if group.is_empty() || group.iter().any(|&s| s >= n) {
            return Err(Error::param(
                "housing",
                format!("a tied group needs shafts in 0..{n}, got {group:?}"),
            ));
        }
        // reduced coordinates: the group (x, y), then every other shaft's (x, y)
        let others: Vec<usize> = (0..n).filter(|s| !group.contains(s)).collect();
        let nr = 2 + 2 * others.len();
        let mut t = Matrix::zeros(2 * n, nr);
        for &s in group {
            t[(2 * s, 0)] = 1.0;
            t[(2 * s + 1, 1)] = 1.0;
        }
        for (k, &s) in others.iter().enumerate() {
            t[(2 * s, 2 + 2 * k)] = 1.0;
            t[(2 * s + 1, 3 + 2 * k)] = 1.0;
        }
        let kr = t.transpose() * &self.effective_n_per_m * &t;
        let c = invert(&kr, "tied support stiffness")?;
        Ok([1.0 / c[(0, 0)], 1.0 / c[(1, 1)]])
    }
}

impl Model {
    /// Replace the model's support stiffness (one spring per body and direction) by
    /// the coupled support stiffness of the housing, `K_eff` of [`HousingSupports`]:
    /// the bodies' translations are coupled through the housing. Only for a model
    /// whose bodies are the train's shafts in order (the complete model); the support
    /// damping stays as assembled.
    pub fn couple_supports(&mut self, h: &HousingSupports) -> Result<()> {
        let n = h.centres_m.len();
        if self.bodies.len() != n {
            return Err(Error::param(
                "housing",
                format!(
                    "coupled supports need one body per shaft ({n}), the model `{}` has {}",
                    self.label,
                    self.bodies.len()
                ),
            ));
        }
        let dof = |i: usize| 1 + 3 * (i / 2) + i % 2;
        for (b, body) in self.bodies.iter().enumerate() {
            for d in 0..2 {
                self.system.stiffness[(dof(2 * b + d), dof(2 * b + d))] -= body.support_n_per_m[d];
            }
        }
        for i in 0..2 * n {
            for j in 0..2 * n {
                self.system.stiffness[(dof(i), dof(j))] += h.effective_n_per_m[(i, j)];
            }
        }
        self.label = format!("{} (housing coupled)", self.label);
        Ok(())
    }
}
