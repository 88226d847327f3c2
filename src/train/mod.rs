//! Parallel-shaft gear trains as lumped-parameter models, and seed 002's simplified
//! modelling of them (Wang & Zhou 2025, *Simplified dynamic modeling methodology for
//! parallel shaft gear transmission system*, Mech. Ind. 26, 28).
//!
//! Data flow: [`TrainSpec`] (TOML) -> [`Train`] (checked topology: speed ratios,
//! senses of rotation, lines of action) -> [`Train::complete_model`] (every gear) or
//! [`simplify::simplified_model`] (one reserved pair) -> [`lumped::LumpedSystem`] ->
//! Newmark run -> [`compare::Comparison`].
//!
//! The model is planar, as in seed 002 (Section 3.1: translations x, y and the rotation
//! of each gear): a motor angle, per shaft `x`, `y` [m] and `theta` [rad], and the
//! output-side load angle. Gears on one shaft move as one rigid body. Angles are
//! counted positive in each shaft's own sense of rotation, so every speed is
//! positive in normal running. A mesh between driver `a` and driven `b` is
//! compressed by
//!
//! `delta = r_a theta_a - r_b theta_b + (u_a - u_b) . n`  [m]
//!
//! with base radii `r` [m], centre translations `u` [m] and `n` the unit line of
//! action (the centre line `a -> b` turned by `90 deg - alpha` towards the driver's
//! sense of rotation). The force `F` pushes `b` along `+n` and `a` along `-n`.
//!
//! Supports: each shaft's bearing stiffness in series with the housing's bore
//! stiffness, `k = k_b k_g / (k_b + k_g)` (seed 002 Eq. 5), in x and y.
//! Motor: a linear torque-speed line through the rated point and the synchronous
//! speed (the stable branch of an induction motor). Mesh stiffness: the
//! potential-energy table of the gears' standard spur teeth (the ISO 6336 stand-in
//! square wave before 2026-12-24) or a constant.
//!
//! ```
//! use gearflex::train::{Train, TrainSpec, simplify::SimplifyOptions, compare};
//! let train = Train::new(&TrainSpec::builtin())?;            // 6 shafts, 5 meshes
//! let options = SimplifyOptions { support_energy: true, ..Default::default() };
//! let scenario = compare::Scenario { duration_s: 0.2, ..Default::default() };
//! let cmp = compare::compare(&train, &[options], &scenario)?;
//! let v = &cmp.variants[0];
//! assert_eq!((cmp.complete.dofs, v.result.dofs), (20, 8));
//! println!("connecting torque error {:.1} % rms", 100.0 * v.connecting_torque.dynamic_rms);
//! # Ok::<(), gearflex::error::Error>(())
//! ```

pub mod compare;
pub mod housing;
pub mod lumped;
pub mod lumped_dopri;
pub mod simplify;

use crate::error::{Error, Result};
use crate::tooth::geometry::PairGeometry;
use crate::tooth::tvms::TvmsTable;
use std::f64::consts::PI;
use std::sync::Arc;

mod model;
mod spec;
pub use model::*;
pub use spec::*;

/// A shaft of a checked train, with its gears' properties summed.
#[derive(Debug, Clone)]
pub struct TrainShaft {
    /// Name.
    pub name: String,
    /// Total mass (gears + shaft) [kg].
    pub mass_kg: f64,
    /// Total polar inertia [kg m^2].
    pub inertia_kg_m2: f64,
    /// Support stiffness in x and in y, bearing and housing in series (seed 002 Eq. 5;
    /// from the FE housing when the train has one, [`housing`]) [N/m].
    pub support_n_per_m: [f64; 2],
    /// Speed relative to the motor, `omega_s / omega_motor` [-].
    pub speed_ratio: f64,
    /// Physical sense of rotation: +1 counter-clockwise, -1 clockwise.
    pub sense: f64,
}

/// A mesh of a checked train.
#[derive(Debug, Clone)]
pub struct TrainMesh {
    /// Name.
    pub name: String,
    /// Driver and driven shaft indices.
    pub shafts: [usize; 2],
    /// Driver and driven teeth.
    pub teeth: [u32; 2],
    /// Driver and driven base radii [m].
    pub base_radii_m: [f64; 2],
    /// Unit line of action (force on the driven gear) in the plane.
    pub line_of_action: [f64; 2],
    /// Backlash [m].
    pub backlash_m: f64,
    /// Mesh stiffness table (position in mesh cycles).
    pub table: Arc<TvmsTable>,
}

impl TrainMesh {
    /// Base-circle speed of the mesh per unit motor speed [m/rad]: `r_a omega_a / omega_m`.
    pub fn line_speed_m(&self, shafts: &[TrainShaft]) -> f64 {
        self.base_radii_m[0] * shafts[self.shafts[0]].speed_ratio
    }
}

/// A checked train: shafts in power-flow order (motor side first), meshes in order.
#[derive(Debug, Clone)]
pub struct Train {
    /// The spec it came from.
    pub spec: TrainSpec,
    /// Shafts, from the motor's to the output.
    pub shafts: Vec<TrainShaft>,
    /// Meshes along the power path; mesh `i` drives shaft `i + 1` from shaft `i`.
    pub meshes: Vec<TrainMesh>,
    /// Mesh damping ratio, support damping ratio.
    pub damping: TrainDamping,
    /// The FE housing reduced to the bearing holes, when the spec has `[housing]`.
    pub housing: Option<Arc<housing::HousingSupports>>,
}

fn positive(v: f64, name: &str) -> Result<()> {
    if v > 0.0 && v.is_finite() {
        Ok(())
    } else {
        Err(Error::param(
            name,
            format!("must be a positive number, got {v}"),
        ))
    }
}

impl Train {
    /// Check a spec and derive the train: every gear on a known shaft, every mesh between
    /// gears of one module on different shafts, the shafts a single chain from the
    /// motor's shaft to the output shaft (one mesh out of every shaft but the last),
    /// speed ratios and senses of rotation from the tooth counts.
    pub fn new(spec: &TrainSpec) -> Result<Self> {
        let m = &spec.motor;
        positive(m.inertia_kg_m2, "motor.inertia_kg_m2")?;
        positive(m.rated_torque_nm, "motor.rated_torque_nm")?;
        positive(
            m.shaft_stiffness_nm_per_rad,
            "motor.shaft_stiffness_nm_per_rad",
        )?;
        positive(m.rated_speed_rpm, "motor.rated_speed_rpm")?;
        if !(m.synchronous_speed_rpm > m.rated_speed_rpm && m.synchronous_speed_rpm.is_finite()) {
            return Err(Error::param(
                "motor.synchronous_speed_rpm",
                format!(
                    "must exceed the rated speed {} rpm, got {}",
                    m.rated_speed_rpm, m.synchronous_speed_rpm
                ),
            ));
        }
        if !(m.shaft_damping_nm_s_per_rad >= 0.0) {
            return Err(Error::param(
                "motor.shaft_damping_nm_s_per_rad",
                "must be >= 0",
            ));
        }
        let o = &spec.output;
        positive(
            o.connecting_stiffness_nm_per_rad,
            "output.connecting_stiffness_nm_per_rad",
        )?;
        positive(o.load_inertia_kg_m2, "output.load_inertia_kg_m2")?;
        if !(o.connecting_damping_nm_s_per_rad >= 0.0) {
            return Err(Error::param(
                "output.connecting_damping_nm_s_per_rad",
                "must be >= 0",
            ));
        }
        let d = &spec.damping;
        for (v, n) in [
            (d.mesh_ratio, "damping.mesh_ratio"),
            (d.support_ratio, "damping.support_ratio"),
        ] {
            if !(v >= 0.0 && v < 1.0) {
                return Err(Error::param(n, format!("must be in [0, 1), got {v}")));
            }
        }
        // shafts
        let shaft_index = |name: &str, by: String| -> Result<usize> {
            spec.shafts
                .iter()
                .position(|s| s.name == name)
                .ok_or_else(|| Error::UnknownName {
                    kind: "shaft",
                    name: name.to_string(),
                    by,
                })
        };
        for (i, s) in spec.shafts.iter().enumerate() {
            let p = format!("shafts[{i}] ({})", s.name);
            if spec.shafts[..i].iter().any(|t| t.name == s.name) {
                return Err(Error::param(p, "duplicate shaft name"));
            }
            positive(
                s.bearing_stiffness_n_per_m,
                &format!("{p}.bearing_stiffness_n_per_m"),
            )?;
            if let Some(k) = s.housing_stiffness_n_per_m {
                positive(k, &format!("{p}.housing_stiffness_n_per_m"))?;
            }
            if !(s.mass_kg >= 0.0 && s.inertia_kg_m2 >= 0.0) {
                return Err(Error::param(p, "mass_kg and inertia_kg_m2 must be >= 0"));
            }
        }
        // gears
        let mut gear_shaft = Vec::new();
        let mut gear_mass = Vec::new();
        for (i, g) in spec.gears.iter().enumerate() {
            let p = format!("gears[{i}] ({})", g.name);
            if spec.gears[..i].iter().any(|h| h.name == g.name) {
                return Err(Error::param(p, "duplicate gear name"));
            }
            gear_shaft.push(shaft_index(&g.shaft, p.clone())?);
            if g.teeth < 6 {
                return Err(Error::param(
                    format!("{p}.teeth"),
                    format!("must be >= 6, got {}", g.teeth),
                ));
            }
            positive(g.module_m, &format!("{p}.module_m"))?;
            positive(g.face_width_m, &format!("{p}.face_width_m"))?;
            if !(g.pressure_angle_deg > 5.0 && g.pressure_angle_deg < 40.0) {
                return Err(Error::param(
                    format!("{p}.pressure_angle_deg"),
                    "must be in (5, 40) deg",
                ));
            }
            let r = 0.5 * g.teeth as f64 * g.module_m;
            let disc_m = STEEL_DENSITY_KG_PER_M3 * PI * r * r * g.face_width_m;
            let mass = g.mass_kg.unwrap_or(disc_m);
            let inertia = g.inertia_kg_m2.unwrap_or(0.5 * disc_m * r * r);
            positive(mass, &format!("{p}.mass_kg"))?;
            positive(inertia, &format!("{p}.inertia_kg_m2"))?;
            gear_mass.push((mass, inertia));
        }
        let gear_index = |name: &str, by: String| -> Result<usize> {
            spec.gears
                .iter()
                .position(|g| g.name == name)
                .ok_or_else(|| Error::UnknownName {
                    kind: "gear",
                    name: name.to_string(),
                    by,
                })
        };
        // every mesh names two known gears
        for (e, me) in spec.meshes.iter().enumerate() {
            let p = format!("meshes[{e}] ({})", me.name);
            gear_index(&me.driver, format!("{p}.driver"))?;
            gear_index(&me.driven, format!("{p}.driven"))?;
        }
        // power path: follow the meshes from the motor's shaft
        let first = shaft_index(&m.shaft, "motor.shaft".into())?;
        let last = shaft_index(&o.shaft, "output.shaft".into())?;
        let mut order = vec![first];
        let mut mesh_order = Vec::new();
        let mut used = vec![false; spec.meshes.len()];
        loop {
            let cur = *order.last().unwrap();
            let outgoing: Vec<usize> = spec
                .meshes
                .iter()
                .enumerate()
                .filter(|(_, me)| {
                    gear_index(&me.driver, String::new())
                        .map(|g| gear_shaft[g])
                        .ok()
                        == Some(cur)
                })
                .map(|(i, _)| i)
                .collect();
            if cur == last {
                if let Some(&e) = outgoing.first() {
                    return Err(Error::param(
                        format!("meshes[{e}] ({})", spec.meshes[e].name),
                        format!(
                            "drives from the output shaft `{}`; the output must end the train",
                            o.shaft
                        ),
                    ));
                }
                break;
            }
            match outgoing.len() {
                0 => {
                    return Err(Error::param(
                        "meshes",
                        format!(
                            "no mesh drives on from shaft `{}`: the power path from the motor's shaft `{}` \
                             does not reach the output shaft `{}`",
                            spec.shafts[cur].name, m.shaft, o.shaft
                        ),
                    ))
                }
                1 => {}
                _ => {
                    return Err(Error::param(
                        format!("meshes[{}] ({})", outgoing[1], spec.meshes[outgoing[1]].name),
                        format!(
                            "shaft `{}` drives two meshes; only single-path trains are supported",
                            spec.shafts[cur].name
                        ),
                    ))
                }
            }
            let e = outgoing[0];
            used[e] = true;
            let me = &spec.meshes[e];
            let p = format!("meshes[{e}] ({})", me.name);
            let ga = gear_index(&me.driver, format!("{p}.driver"))?;
            let gb = gear_index(&me.driven, format!("{p}.driven"))?;
            let next = gear_shaft[gb];
            if next == cur {
                return Err(Error::param(
                    p,
                    "driver and driven gear are on the same shaft",
                ));
            }
            if order.contains(&next) {
                return Err(Error::param(
                    p,
                    format!(
                        "drives shaft `{}` a second time (the meshes form a loop)",
                        spec.shafts[next].name
                    ),
                ));
            }
            order.push(next);
            mesh_order.push((e, ga, gb));
        }
        if let Some(e) = used.iter().position(|u| !u) {
            return Err(Error::param(
                format!("meshes[{e}] ({})", spec.meshes[e].name),
                "is not on the power path from the motor to the output",
            ));
        }
        if order.len() != spec.shafts.len() {
            let s = (0..spec.shafts.len()).find(|i| !order.contains(i)).unwrap();
            return Err(Error::param(
                format!("shafts[{s}] ({})", spec.shafts[s].name),
                "is not on the power path from the motor to the output",
            ));
        }
        // shaft properties and kinematics
        let mut shafts: Vec<TrainShaft> = Vec::new();
        for &si in &order {
            let s = &spec.shafts[si];
            let (mut mass, mut inertia) = (s.mass_kg, s.inertia_kg_m2);
            for (g, &gs) in gear_shaft.iter().enumerate() {
                if gs == si {
                    mass += gear_mass[g].0;
                    inertia += gear_mass[g].1;
                }
            }
            let kb = s.bearing_stiffness_n_per_m;
            let k = match s.housing_stiffness_n_per_m {
                Some(kg) => kb * kg / (kb + kg),
                None => kb,
            };
            shafts.push(TrainShaft {
                name: s.name.clone(),
                mass_kg: mass,
                inertia_kg_m2: inertia,
                support_n_per_m: [k, k],
                speed_ratio: 1.0,
                sense: 1.0,
            });
        }
        let mut meshes = Vec::new();
        for (i, &(e, ga, gb)) in mesh_order.iter().enumerate() {
            let me = &spec.meshes[e];
            let p = format!("meshes[{e}] ({})", me.name);
            let (a, b) = (&spec.gears[ga], &spec.gears[gb]);
            if (a.module_m - b.module_m).abs() > 1e-9 * a.module_m {
                return Err(Error::param(
                    p,
                    format!("gears `{}` and `{}` have different modules", a.name, b.name),
                ));
            }
            if (a.pressure_angle_deg - b.pressure_angle_deg).abs() > 1e-9 {
                return Err(Error::param(
                    p,
                    "the two gears have different pressure angles",
                ));
            }
            if !(me.backlash_m >= 0.0 && me.backlash_m.is_finite()) {
                return Err(Error::param(format!("{p}.backlash_m"), "must be >= 0"));
            }
            if !me.centre_line_angle_deg.is_finite() {
                return Err(Error::param(
                    format!("{p}.centre_line_angle_deg"),
                    "must be finite",
                ));
            }
            let geom = PairGeometry {
                z1: a.teeth,
                z2: b.teeth,
                module_m: a.module_m,
                pressure_angle_rad: a.pressure_angle_deg.to_radians(),
                helix_angle_rad: 0.0,
                face_width_m: a.face_width_m.min(b.face_width_m),
            };
            geom.validate(&p)?;
            let table = match me.mean_stiffness_n_per_m {
                Some(k) => {
                    positive(k, &format!("{p}.mean_stiffness_n_per_m"))?;
                    TvmsTable::constant(k)
                }
                None => potential_energy_table(&geom, &p)?,
            };
            let rb = geom.base_radii_m();
            let sense = shafts[i].sense;
            shafts[i + 1].speed_ratio = shafts[i].speed_ratio * a.teeth as f64 / b.teeth as f64;
            shafts[i + 1].sense = -sense;
            let phi = me.centre_line_angle_deg.to_radians();
            let turn = sense * (0.5 * PI - geom.pressure_angle_rad);
            meshes.push(TrainMesh {
                name: me.name.clone(),
                shafts: [i, i + 1],
                teeth: [a.teeth, b.teeth],
                base_radii_m: rb,
                line_of_action: [(phi + turn).cos(), (phi + turn).sin()],
                backlash_m: me.backlash_m,
                table: Arc::new(table),
            });
        }
        let mut train = Train {
            spec: spec.clone(),
            shafts,
            meshes,
            damping: spec.damping.clone(),
            housing: None,
        };
        if let Some(h) = &spec.housing {
            if let Some(s) = spec
                .shafts
                .iter()
                .position(|s| s.housing_stiffness_n_per_m.is_some())
            {
                return Err(Error::param(
                    format!("shafts[{s}] ({}).housing_stiffness_n_per_m", spec.shafts[s].name),
                    "the train has a [housing] table, which gives the housing stiffness; remove one of the two",
                ));
            }
            let supports = housing::HousingSupports::new(&train, h)?;
            for s in 0..train.shafts.len() {
                train.shafts[s].support_n_per_m = supports.tied_n_per_m(&[s])?;
            }
            train.housing = Some(Arc::new(supports));
        }
        Ok(train)
    }

    /// Overall ratio `omega_motor / omega_output` [-].
    pub fn overall_ratio(&self) -> f64 {
        1.0 / self.shafts.last().unwrap().speed_ratio
    }

    /// Motor rated speed [rad/s].
    pub fn rated_speed_rad_s(&self) -> f64 {
        self.spec.motor.rated_speed_rpm * PI / 30.0
    }

    /// Output torque in steady running at the motor's rated torque (no losses) [N m].
    pub fn rated_output_torque_nm(&self) -> f64 {
        self.spec.motor.rated_torque_nm * self.overall_ratio()
    }

    /// Motor torque-speed slope `T_r / (w_s - w_r)` [N m s/rad].
    pub fn motor_slope_nm_s_per_rad(&self) -> f64 {
        let m = &self.spec.motor;
        m.rated_torque_nm / ((m.synchronous_speed_rpm - m.rated_speed_rpm) * PI / 30.0)
    }

    /// The complete model: every shaft with `x`, `y`, `theta`, every mesh.
    pub fn complete_model(&self) -> Result<Model> {
        let bodies: Vec<Body> = self
            .shafts
            .iter()
            .map(|s| Body {
                name: s.name.clone(),
                mass_kg: s.mass_kg,
                inertia_kg_m2: s.inertia_kg_m2,
                support_n_per_m: s.support_n_per_m,
                speed_ratio: s.speed_ratio,
            })
            .collect();
        let n = bodies.len();
        let meshes = self
            .meshes
            .iter()
            .map(|me| EquivalentMesh {
                name: me.name.clone(),
                bodies: me.shafts,
                base_radii_m: me.base_radii_m,
                line_of_action: me.line_of_action,
                backlash_m: me.backlash_m,
                parts: vec![(me.table.clone(), 1.0, me.teeth[0] as f64 / (2.0 * PI))],
            })
            .collect();
        Model::assemble(self, "complete", bodies, meshes, (0, 1.0), (n - 1, 1.0), 0)
    }
}

/// The potential-energy mesh stiffness of a train mesh's standard spur teeth
/// (`tooth::tables::standard_pair_file`: Yang & Sun / Sainsot, steel, no relief; the
/// same model as `gearflex ste`), computed at a line load of 100 N/mm. Without profile
/// relief or extended contact the static transmission error is linear in the torque
/// (`tests/tooth_contact.rs`, `ste_is_linear_in_torque_without_relief_and_not_with_it`),
/// so one torque row holds at every load.
fn potential_energy_table(geom: &PairGeometry, what: &str) -> Result<TvmsTable> {
    let pf = crate::tooth::tables::standard_pair_file(
        geom.z1,
        geom.z2,
        geom.module_m,
        geom.pressure_angle_rad.to_degrees(),
        0.0,
        geom.face_width_m,
    );
    let torque_nm = 1.0e5 * geom.face_width_m * geom.base_radii_m()[0];
    let (_, t) = pf
        .compute(&[torque_nm])
        .map_err(|e| Error::param(what, format!("tooth contact: {e}")))?;
    t.tvms(format!(
        "potential-energy TVMS ({what}: eps_alpha = {:.3}, at {torque_nm:.0} N m)",
        t.contact_ratio
    ))
}
