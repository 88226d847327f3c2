//! The contact path of a drivetrain file: the chain motor -> shaft -> mesh -> shaft ->
//! ... -> load read from the same [`TorsionalSpec`] the torsional simulation runs, its
//! meshes' springs replaced by the tooth solids and IMPACT law of their `contact`
//! tables. One file describes the reducer for both paths.
//!
//! Mapping (drivetrain -> contact chain):
//! - inertias and shafts as they are (the gear inertias are the file's, not discs);
//! - a mesh's base radii must be `m z cos(alpha) / 2` of its `contact` geometry
//!   (relative 1e-3), the driven gear's teeth follow from the base-radius ratio;
//! - backlash along the line of action `b` -> circular backlash on the pitch circle
//!   `b / cos(alpha)`;
//! - each mesh starts where the file's initial angles put it: compression
//!   `delta_0 = r_b1 theta_1 - r_b2 theta_2` on the coast flank (`delta_0 <= -0.95 b`)
//!   or centred in the backlash (`|delta_0 + b/2| <= 0.05 b`); the shafts unstrained
//!   and every member at rest, since the chain starts so;
//! - the motor's constant `torques` entry is the torque drive, the load's constant
//!   torque (negative: resisting) the load torque.
//!
//! Anything the contact path cannot carry (clutches, friction, rigid gear pairs,
//! planetary sets, drives, time-varying loads, a structure, branches) is refused by
//! name instead of being dropped.

use super::{ChainSpec, DriveSpec, GearSpec, LoadSpec, ShaftSpec, StageSpec};
use crate::error::{Error, Result};
use crate::torsional::{MeshSpec, TorsionalSpec, GROUND};

/// Tolerance on the base radii against the tooth geometry (relative).
const BASE_RADIUS_TOL: f64 = 1e-3;
/// Tolerance on a mesh's starting place in its backlash (fraction of `b`).
const START_TOL: f64 = 0.05;

fn refuse(what: &str, why: impl Into<String>) -> Error {
    Error::param(
        what,
        format!(
            "{} (the contact path runs a serial chain motor - shaft - pinion - mesh - gear - shaft - ... - load)",
            why.into()
        ),
    )
}

impl ChainSpec {
    /// The contact-path chain of a drivetrain model (see the module docs for the
    /// mapping and what is refused).
    pub fn from_drivetrain(spec: &TorsionalSpec) -> Result<ChainSpec> {
        let unsupported = [
            (spec.structure.is_some(), "structure"),
            (!spec.clutches.is_empty(), "clutches"),
            (!spec.gears.is_empty(), "gears"),
            (!spec.planetary.is_empty(), "planetary"),
            (!spec.frictions.is_empty(), "frictions"),
            (!spec.drives.is_empty(), "drives"),
        ];
        for (present, key) in unsupported {
            if present {
                return Err(refuse(
                    key,
                    format!("`{key}` has no counterpart on the contact path"),
                ));
            }
        }
        if spec.meshes.is_empty() {
            return Err(refuse("meshes", "at least one mesh with a `contact` table"));
        }
        let index = |name: &str| spec.inertias.iter().position(|j| j.name == name);
        let n = spec.inertias.len();
        // shafts by inertia; ground shafts and geared shafts are not in a chain
        let mut shafts_at: Vec<Vec<usize>> = vec![Vec::new(); n];
        for (k, sh) in spec.shafts.iter().enumerate() {
            let what = format!("shafts.{}", sh.name);
            if sh.between.iter().any(|b| b == GROUND) {
                return Err(refuse(&what, "a shaft to ground"));
            }
            if sh.ratio != 1.0 {
                return Err(refuse(
                    &what,
                    format!("a geared shaft (ratio {})", sh.ratio),
                ));
            }
            for b in &sh.between {
                let i = index(b).ok_or_else(|| Error::param(&what, format!("no inertia `{b}`")))?;
                shafts_at[i].push(k);
            }
        }
        let mesh_of = |i: usize| -> Vec<usize> {
            spec.meshes
                .iter()
                .enumerate()
                .filter(|(_, m)| index(&m.driver) == Some(i) || index(&m.driven) == Some(i))
                .map(|(k, _)| k)
                .collect()
        };
        // the motor: the inertia the drive torque acts on, outside every mesh, shafted to a driver
        let motor = match spec.torques.iter().find(|t| {
            index(&t.inertia).is_some_and(|i| mesh_of(i).is_empty())
                && spec
                    .meshes
                    .iter()
                    .any(|m| shaft_between(spec, &t.inertia, &m.driver).is_some())
        }) {
            Some(t) => index(&t.inertia).unwrap(),
            None => {
                return Err(refuse(
                    "torques",
                    "needs a constant torque on the motor: an inertia outside the meshes with a shaft to a mesh's driver",
                ))
            }
        };
        let mut order = vec![motor];
        let mut chain_shafts = Vec::new();
        let mut stages = Vec::new();
        let mut used_meshes = vec![false; spec.meshes.len()];
        let mut at = motor;
        loop {
            // `at` is the motor or a driven gear: exactly one shaft leads on
            if shafts_at[at].len() != 1 {
                return Err(refuse(
                    &format!("inertias.{}", spec.inertias[at].name),
                    format!(
                        "{} shafts meet it, the chain needs one towards the load",
                        shafts_at[at].len()
                    ),
                ));
            }
            let sh = &spec.shafts[shafts_at[at][0]];
            chain_shafts.push(ShaftSpec {
                stiffness_nm_per_rad: sh.stiffness_nm_per_rad,
                damping_nm_s_per_rad: sh.damping_nm_s_per_rad,
            });
            let here = &spec.inertias[at].name;
            let other = if &sh.between[0] == here {
                &sh.between[1]
            } else {
                &sh.between[0]
            };
            let next = index(other).unwrap();
            if order.contains(&next) {
                return Err(refuse(&format!("shafts.{}", sh.name), "closes a loop"));
            }
            order.push(next);
            let meshes = mesh_of(next);
            if meshes.is_empty() {
                // the load ends the chain
                if shafts_at[next].len() != 1 {
                    return Err(refuse(
                        &format!("inertias.{other}"),
                        "the load (in no mesh) must end the chain with one shaft",
                    ));
                }
                break;
            }
            if meshes.len() != 1
                || spec.meshes[meshes[0]].driver != *other
                || shafts_at[next].len() != 1
            {
                return Err(refuse(
                    &format!("inertias.{other}"),
                    "a shaft must lead to the driver of exactly one mesh, with no other shaft on it",
                ));
            }
            let m = meshes[0];
            used_meshes[m] = true;
            let driven = index(&spec.meshes[m].driven).unwrap();
            if mesh_of(driven).len() != 1 {
                return Err(refuse(
                    &format!("meshes.{}", spec.meshes[m].name),
                    "its driven gear is in a second mesh (idlers are not a chain)",
                ));
            }
            stages.push(stage(spec, &spec.meshes[m], next, driven)?);
            order.push(driven);
            at = driven;
        }
        if let Some(k) = used_meshes.iter().position(|u| !u) {
            return Err(refuse(
                &format!("meshes.{}", spec.meshes[k].name),
                "not on the chain from the motor to the load",
            ));
        }
        if order.len() != n {
            let off = (0..n).find(|i| !order.contains(i)).unwrap();
            return Err(refuse(
                &format!("inertias.{}", spec.inertias[off].name),
                "not on the chain from the motor to the load",
            ));
        }
        let load = *order.last().unwrap();
        // every member at rest, every shaft unstrained
        for j in &spec.inertias {
            if j.initial_speed_rad_s != 0.0 {
                return Err(refuse(
                    &format!("inertias.{}.initial_speed_rad_s", j.name),
                    "the contact path starts from rest",
                ));
            }
            if j.damping_nm_s_per_rad != 0.0 {
                return Err(refuse(
                    &format!("inertias.{}.damping_nm_s_per_rad", j.name),
                    "damping to ground has no counterpart on the contact path",
                ));
            }
        }
        for sh in &spec.shafts {
            let a = spec.initial_angle_rad(index(&sh.between[0]).unwrap());
            let b = spec.initial_angle_rad(index(&sh.between[1]).unwrap());
            if (a - b).abs() > 1e-9 * a.abs().max(b.abs()).max(1e-3) {
                return Err(refuse(
                    &format!("shafts.{}", sh.name),
                    format!("starts twisted by {:e} rad; the contact path starts with unstrained shafts", b - a),
                ));
            }
        }
        // torques: the motor's is the drive, the load's the resisting load
        let mut drive = 0.0;
        let mut load_torque = 0.0;
        for t in &spec.torques {
            match index(&t.inertia) {
                Some(i) if i == motor => drive += t.torque_nm,
                Some(i) if i == load => load_torque -= t.torque_nm,
                _ => {
                    return Err(refuse(
                        &format!("torques.{}", t.inertia),
                        "the contact path takes torques on the motor and the load only",
                    ))
                }
            }
        }
        for (k, l) in spec.loads.iter().enumerate() {
            match l {
                crate::torsional::load::LoadSpec::Constant { inertia, torque_nm }
                    if index(inertia) == Some(load) =>
                {
                    load_torque -= torque_nm
                }
                _ => {
                    return Err(refuse(
                        &format!("loads[{k}]"),
                        "the contact path takes a constant torque on the load only",
                    ))
                }
            }
        }
        Ok(ChainSpec {
            name: spec.name.clone(),
            description: format!("contact path of the drivetrain model `{}`", spec.name),
            motor_inertia_kg_m2: spec.inertias[motor].inertia_kg_m2,
            drive: DriveSpec::Torque { torque_nm: drive },
            stages,
            shafts: chain_shafts,
            load: LoadSpec {
                inertia_kg_m2: spec.inertias[load].inertia_kg_m2,
                torque_nm: load_torque,
            },
            flank_segments: super::segments(),
            motor_name: spec.inertias[motor].name.clone(),
            load_name: spec.inertias[load].name.clone(),
        })
    }
}

/// The shaft between two inertias, if any.
fn shaft_between<'a>(
    spec: &'a TorsionalSpec,
    a: &str,
    b: &str,
) -> Option<&'a crate::torsional::ShaftSpec> {
    spec.shafts.iter().find(|s| {
        (s.between[0] == a && s.between[1] == b) || (s.between[0] == b && s.between[1] == a)
    })
}

/// The contact-path stage of one mesh between inertias `p` (driver) and `g` (driven).
fn stage(spec: &TorsionalSpec, m: &MeshSpec, p: usize, g: usize) -> Result<StageSpec> {
    let what = format!("meshes.{}", m.name);
    let c = m.contact.as_ref().ok_or_else(|| {
        refuse(
            &format!("{what}.contact"),
            "missing: the tooth geometry and IMPACT law of the mesh",
        )
    })?;
    let z1 = m.driver_teeth.ok_or_else(|| {
        Error::param(
            format!("{what}.driver_teeth"),
            "needed with `contact` (the tooth count of the driver)",
        )
    })?;
    let z2 = m.teeth_of(&m.driven).unwrap();
    if !(z2 >= 1.0 && z2 < u32::MAX as f64) {
        return Err(Error::param(
            format!("{what}.driven_base_radius_m"),
            format!("gives {z2} teeth for the driven gear"),
        ));
    }
    let alpha = c.pressure_angle_deg.to_radians();
    if !(c.pressure_angle_deg > 0.0 && c.pressure_angle_deg < 45.0) {
        return Err(Error::param(
            format!("{what}.contact.pressure_angle_deg"),
            format!("must lie in (0, 45), got {}", c.pressure_angle_deg),
        ));
    }
    if !(c.module_m > 0.0 && c.module_m.is_finite()) {
        return Err(Error::param(
            format!("{what}.contact.module_m"),
            format!("must be positive, got {}", c.module_m),
        ));
    }
    for (z, r, key) in [
        (z1 as f64, m.driver_base_radius_m, "driver_base_radius_m"),
        (z2, m.driven_base_radius_m, "driven_base_radius_m"),
    ] {
        let rb = 0.5 * c.module_m * z * alpha.cos();
        if ((r - rb) / rb).abs() > BASE_RADIUS_TOL {
            return Err(Error::param(
                format!("{what}.{key}"),
                format!(
                    "{r} m, but {z} teeth of module {} m at {} deg have base radius {rb:.6e} m",
                    c.module_m, c.pressure_angle_deg
                ),
            ));
        }
    }
    let b = m.backlash_m;
    let th = |i: usize| spec.initial_angle_rad(i);
    let d0 = m.driver_base_radius_m * th(p) - m.driven_base_radius_m * th(g);
    let start_on_coast_flank = if b > 0.0
        && d0 <= -(1.0 - START_TOL) * b
        && d0 >= -(1.0 + START_TOL) * b
    {
        true
    } else if (d0 + 0.5 * b).abs() <= START_TOL * b {
        false
    } else {
        return Err(refuse(
            &format!("{what} (initial angles)"),
            format!(
                "starts at compression {d0:e} m; the contact path starts a mesh on its coast flank ({:e}) or centred in the backlash ({:e})",
                -b,
                -0.5 * b
            ),
        ));
    };
    let gear = |i: usize, teeth: f64| GearSpec {
        name: spec.inertias[i].name.clone(),
        teeth: teeth as u32,
        face_width_m: c.face_width_m,
        // only used for a default inertia, which the file always gives
        density_kg_per_m3: 1.0,
        inertia_kg_m2: Some(spec.inertias[i].inertia_kg_m2),
    };
    Ok(StageSpec {
        name: Some(m.name.clone()),
        module_m: c.module_m,
        pressure_angle_deg: c.pressure_angle_deg,
        backlash_m: b / alpha.cos(),
        impact: c.impact,
        pinion: gear(p, z1 as f64),
        gear: gear(g, z2),
        centre_line_angle_deg: c.centre_line_angle_deg,
        start_on_coast_flank,
    })
}
