//! Flexible meshes over the full angles: the mesh line (compression, stiffness wave,
//! run-out, tooth defects) that the simulation hands to the one mesh force law
//! ([`crate::parts::gear_mesh`]).

use super::*;
use crate::error::{Error, Result};

/// A tooth defect on a mesh line (see [`ToothDefectSpec`]).
#[derive(Debug, Clone, PartialEq)]
pub struct ToothDefect {
    /// The gear's inertia index.
    pub inertia: usize,
    /// Its angle at which the defective tooth enters contact [rad] (absolute).
    pub entry_rad: f64,
    /// Angle over which the tooth is in contact [rad].
    pub window_rad: f64,
    /// Width of the smooth edges of the window [rad].
    pub edge_rad: f64,
    /// Stiffness fraction lost [-].
    pub loss: f64,
}

impl ToothDefect {
    /// `1 - loss w(theta)`: the stiffness factor at the gear angle `theta` [rad]; `w`
    /// rises from 0 to 1 over the first edge (cubic smoothstep), holds 1, and falls
    /// over the last edge of the window, once per revolution.
    pub fn factor(&self, theta: f64) -> f64 {
        let phi = (theta - self.entry_rad).rem_euclid(std::f64::consts::TAU);
        if phi >= self.window_rad {
            return 1.0;
        }
        let step = |x: f64| {
            let x = x.clamp(0.0, 1.0);
            x * x * (3.0 - 2.0 * x)
        };
        let w = step(phi / self.edge_rad).min(step((self.window_rad - phi) / self.edge_rad));
        1.0 - self.loss * w
    }
}

/// A mesh spring along a line of action over the full angles: compression
/// `delta = sum c_i theta_i` [m], force `F(delta, delta')` with a dead zone of
/// `backlash_m` (seed 003 Eqs. 13-14), stiffness constant or a single/double-contact
/// wave read at `cycles = sum p_i theta_i + phase0` mesh cycles.
#[derive(Debug, Clone)]
pub struct MeshLine {
    /// Name.
    pub name: String,
    /// `d delta / d theta_i` [m/rad] (or [m/m] for a translation of a structure DOF).
    pub coeffs: Vec<(usize, f64)>,
    /// The coast flank's own line when it is not the drive flank's (the full 3D line of
    /// action of a gear pair between 6-DOF structure nodes, whose coast line is the
    /// mirror of the drive line): the coast compression is
    /// `delta_c = sum c'_i theta_i` with these `c'` (`delta_c = -g_coast . u`, the coast
    /// flank loaded when `delta_c < -b`). `None`: the coast flank is the drive line's
    /// other side, `delta_c = delta` (a lumped mesh).
    pub coast_coeffs: Option<Vec<(usize, f64)>>,
    /// Driver base radius [m]: a torque-dependent table is read at the driver torque
    /// `k delta r_driver`.
    pub driver_radius_m: f64,
    /// Stiffness table (positions in mesh cycles).
    pub table: std::sync::Arc<crate::tooth::tvms::TvmsTable>,
    /// Mesh cycles per radian of each inertia, and the phase [cycles].
    pub phase: (Vec<(usize, f64)>, f64),
    /// Damping in contact [N s/m].
    pub damping_n_s_per_m: f64,
    /// Backlash [m].
    pub backlash_m: f64,
    /// Efficiency and the driver's coefficient index in `coeffs` (1: none).
    pub efficiency: f64,
    /// Mean stiffness [N/m] (modal analysis).
    pub mean_stiffness_n_per_m: f64,
    /// Run-out terms `(inertia, a, b, c_0)`: `a sin theta_i + b cos theta_i - c_0` [m]
    /// added to the compression, `c_0 = a sin theta_0 + b cos theta_0` at the start
    /// angle `theta_0` (so that a run-out does not preload the mesh at the start).
    pub runout: Vec<(usize, f64, f64, f64)>,
    /// Local tooth defects (their stiffness factors multiply the stiffness).
    pub defects: Vec<ToothDefect>,
}

impl MeshLine {
    /// Compression [m] (with the gears' run-out).
    pub fn delta(&self, theta: &[f64]) -> f64 {
        let d: f64 = self.coeffs.iter().map(|&(i, c)| c * theta[i]).sum();
        d + self
            .runout
            .iter()
            .map(|&(i, a, b, c0)| {
                let (sn, cs) = theta[i].sin_cos();
                a * sn + b * cs - c0
            })
            .sum::<f64>()
    }
    /// Compression beyond the dead zone [m]: `delta` on the drive flank (`delta > 0`),
    /// `delta + b` on the coast flank (`delta < -b`), else 0 (seed 003 Eq. 14).
    pub fn penetration(&self, delta: f64) -> f64 {
        crate::parts::gear_mesh::penetration(delta, self.backlash_m).0
    }

    /// The loaded flank at `theta`: its penetration [m] and slope (as
    /// [`crate::parts::gear_mesh::penetration`]) and its compression functional. With
    /// one line (`coast_coeffs` `None`) this is the dead zone of `delta`; with a coast
    /// line of its own the drive flank is loaded when `delta > 0`, else the coast flank
    /// when `delta_c < -b` (the two are exclusive unless the lateral motion exceeds the
    /// backlash; the drive flank then takes precedence).
    pub fn flank(&self, theta: &[f64]) -> (f64, f64, &[(usize, f64)]) {
        let d = self.delta(theta);
        match &self.coast_coeffs {
            None => {
                let (p, s) = crate::parts::gear_mesh::penetration(d, self.backlash_m);
                (p, s, &self.coeffs)
            }
            Some(cc) => {
                if d > 0.0 {
                    return (d, 1.0, &self.coeffs);
                }
                let dc: f64 = cc.iter().map(|&(i, c)| c * theta[i]).sum();
                let (p, s) = crate::parts::gear_mesh::penetration(dc.min(0.0), self.backlash_m);
                (p, s, cc)
            }
        }
    }

    /// The two flank event functions at `theta`: `delta` (drive flank meets) and
    /// `delta_c + b` (coast flank meets).
    pub fn flank_events(&self, theta: &[f64]) -> [f64; 2] {
        let d = self.delta(theta);
        let dc = match &self.coast_coeffs {
            None => d,
            Some(cc) => cc.iter().map(|&(i, c)| c * theta[i]).sum(),
        };
        [d, dc + self.backlash_m]
    }
    /// The coordinates the mesh's force depends on (its lines, the mesh position's
    /// inertias, run-outs and tooth defects), sorted: the columns of its Jacobian.
    pub fn support(&self) -> Vec<usize> {
        let mut s: Vec<usize> = self.coeffs.iter().map(|&(i, _)| i).collect();
        if let Some(cc) = &self.coast_coeffs {
            s.extend(cc.iter().map(|&(i, _)| i));
        }
        s.extend(self.phase.0.iter().map(|&(i, _)| i));
        s.extend(self.runout.iter().map(|&(i, ..)| i));
        s.extend(self.defects.iter().map(|d| d.inertia));
        s.sort_unstable();
        s.dedup();
        s
    }

    /// Stiffness at the current mesh position [N/m]; a table with torque rows is read
    /// at the driver torque `k(pos, 0) delta r_driver` of the current compression.
    /// Local tooth defects multiply it by their factors ([`ToothDefect::factor`]).
    pub fn stiffness(&self, theta: &[f64]) -> f64 {
        let k = self.sound_stiffness(theta);
        self.defects
            .iter()
            .fold(k, |k, d| k * d.factor(theta[d.inertia]))
    }

    fn sound_stiffness(&self, theta: &[f64]) -> f64 {
        if self.phase.0.is_empty() {
            return self.mean_stiffness_n_per_m;
        }
        let cyc: f64 = self.phase.0.iter().map(|&(i, p)| p * theta[i]).sum::<f64>() + self.phase.1;
        let pos = cyc.rem_euclid(1.0);
        let k0 = self.table.stiffness(pos, 0.0);
        if self.table.torques_nm.len() == 1 {
            return k0;
        }
        let torque = k0 * self.delta(theta).abs() * self.driver_radius_m;
        self.table.stiffness(pos, torque)
    }
}

/// The flexible meshes of `spec` (gear meshes, then the planetary sets' meshes) over
/// the full angles; `index` finds inertias by name.
pub(super) fn mesh_lines(
    spec: &TorsionalSpec,
    index: &dyn Fn(&str, String) -> Result<usize>,
) -> Result<Vec<MeshLine>> {
    use crate::tooth::tvms::TvmsTable;
    use std::sync::Arc;
    let mut out = Vec::new();
    for (e, me) in spec.meshes.iter().enumerate() {
        let p = format!("meshes[{e}] ({})", me.name);
        let a = index(&me.driver, format!("{p}.driver"))?;
        let b = index(&me.driven, format!("{p}.driven"))?;
        if a == b {
            return Err(Error::param(p, "driver and driven are the same inertia"));
        }
        for (v, n) in [
            (me.driver_base_radius_m, "driver_base_radius_m"),
            (me.driven_base_radius_m, "driven_base_radius_m"),
            (me.stiffness_n_per_m, "stiffness_n_per_m"),
        ] {
            if !(v > 0.0 && v.is_finite()) {
                return Err(Error::param(
                    format!("{p}.{n}"),
                    format!("must be > 0, got {v}"),
                ));
            }
        }
        if !(me.damping_n_s_per_m >= 0.0 && me.backlash_m >= 0.0) {
            return Err(Error::param(
                p,
                "damping_n_s_per_m and backlash_m must be >= 0",
            ));
        }
        if !(me.efficiency > 0.0 && me.efficiency <= 1.0) {
            return Err(Error::param(format!("{p}.efficiency"), "must be in (0, 1]"));
        }
        let cycles = |z: u32| vec![(a, z as f64 / (2.0 * std::f64::consts::PI))];
        let (table, phase) = if let Some(file) = &me.tvms_table {
            let Some(z) = me.driver_teeth else {
                return Err(Error::param(
                    format!("{p}.tvms_table"),
                    "needs driver_teeth (the table's period is one tooth)",
                ));
            };
            if me.double_contact_stiffness_n_per_m.is_some() || me.contact_ratio.is_some() {
                return Err(Error::param(
                    p,
                    "give either tvms_table or the single/double-contact wave, not both",
                ));
            }
            (
                crate::tooth::tables::read_json(&spec.resolve(file))?,
                (cycles(z), 0.0),
            )
        } else {
            match (me.double_contact_stiffness_n_per_m, me.contact_ratio, me.driver_teeth) {
                (None, None, _) => (TvmsTable::constant(me.stiffness_n_per_m), (vec![], 0.0)),
                (Some(kd), Some(eps), Some(z)) => {
                    if !(kd > 0.0 && kd.is_finite() && (1.0..2.0).contains(&eps) && z >= 6) {
                        return Err(Error::param(
                            p,
                            "the mesh wave needs double_contact_stiffness_n_per_m > 0, 1 <= contact_ratio < 2 and driver_teeth >= 6",
                        ));
                    }
                    (
                        TvmsTable::single_double_wave(me.stiffness_n_per_m, kd, eps, 0.05, 400, me.name.clone()),
                        (cycles(z), 0.0),
                    )
                }
                _ => {
                    return Err(Error::param(
                        p,
                        "a stiffness wave needs all of double_contact_stiffness_n_per_m, contact_ratio and driver_teeth",
                    ))
                }
            }
        };
        if me
            .driver_runout_m
            .iter()
            .chain(&me.driven_runout_m)
            .any(|v| !v.is_finite())
        {
            return Err(Error::param(p, "run-out amplitudes must be finite"));
        }
        let mut defects = Vec::new();
        for (k, d) in me.tooth_defects.iter().enumerate() {
            let pd = format!("{p}.tooth_defects[{k}]");
            let i = if d.gear == me.driver {
                a
            } else if d.gear == me.driven {
                b
            } else {
                return Err(Error::param(
                    format!("{pd}.gear"),
                    format!(
                        "`{}` is neither the driver `{}` nor the driven `{}`",
                        d.gear, me.driver, me.driven
                    ),
                ));
            };
            let Some(z) = me.teeth_of(&d.gear) else {
                return Err(Error::param(
                    pd,
                    "needs the mesh's driver_teeth (a tooth's pitch)",
                ));
            };
            if !((0.0..1.0).contains(&d.stiffness_loss) && d.entry_angle_rad.is_finite()) {
                return Err(Error::param(
                    pd,
                    format!(
                        "stiffness_loss must be in [0, 1) and entry_angle_rad finite, got {} and {}",
                        d.stiffness_loss, d.entry_angle_rad
                    ),
                ));
            }
            let pitch = std::f64::consts::TAU / z.max(1.0);
            defects.push(ToothDefect {
                inertia: i,
                entry_rad: spec.initial_angle_rad(i) + d.entry_angle_rad,
                window_rad: me.contact_ratio.unwrap_or(1.0) * pitch,
                edge_rad: 0.1 * pitch,
                loss: d.stiffness_loss,
            });
        }
        let mean = table.mean_stiffness(0.0);
        out.push(MeshLine {
            name: me.name.clone(),
            coeffs: vec![(a, me.driver_base_radius_m), (b, -me.driven_base_radius_m)],
            coast_coeffs: None,
            driver_radius_m: me.driver_base_radius_m,
            table: Arc::new(table),
            phase,
            damping_n_s_per_m: me.damping_n_s_per_m,
            backlash_m: me.backlash_m,
            efficiency: me.efficiency,
            mean_stiffness_n_per_m: mean,
            runout: [(a, me.driver_runout_m, 1.0), (b, me.driven_runout_m, -1.0)]
                .into_iter()
                .filter(|(_, r, _)| r[0] != 0.0 || r[1] != 0.0)
                .map(|(i, r, sg)| {
                    let (a, b) = (sg * r[0], sg * r[1]);
                    let (s0, c0) = spec.initial_angle_rad(i).sin_cos();
                    (i, a, b, a * s0 + b * c0)
                })
                .collect(),
            defects,
        });
    }
    for (g, pl) in spec.planetary.iter().enumerate() {
        let Some(pm) = &pl.mesh else { continue };
        let p = format!("planetary[{g}] ({}).mesh", pl.name);
        if pl.planets.is_empty() {
            return Err(Error::param(
                p,
                "flexible planetary meshes need the planets listed",
            ));
        }
        for (v, n) in [
            (pm.sun_base_radius_m, "sun_base_radius_m"),
            (pm.ring_base_radius_m, "ring_base_radius_m"),
            (
                pm.sun_planet_stiffness_n_per_m,
                "sun_planet_stiffness_n_per_m",
            ),
            (
                pm.ring_planet_stiffness_n_per_m,
                "ring_planet_stiffness_n_per_m",
            ),
        ] {
            if !(v > 0.0 && v.is_finite()) {
                return Err(Error::param(format!("{p}.{n}"), "must be > 0"));
            }
        }
        if !(pm.sun_planet_damping_n_s_per_m >= 0.0
            && pm.ring_planet_damping_n_s_per_m >= 0.0
            && pm.backlash_m >= 0.0)
        {
            return Err(Error::param(p, "dampings and backlash must be >= 0"));
        }
        let (zs, zr) = (pl.sun_teeth as f64, pl.ring_teeth as f64);
        let zp = 0.5 * (zr - zs);
        let s_ = index(&pl.sun, format!("{p}.sun"))?;
        let r_ = index(&pl.ring, format!("{p}.ring"))?;
        let c_ = index(&pl.carrier, format!("{p}.carrier"))?;
        let (rbs, rbr) = (pm.sun_base_radius_m, pm.ring_base_radius_m);
        let (rps, rpr) = (rbs * zp / zs, rbr * zp / zr);
        let np = pl.planets.len() as f64;
        for (k, planet) in pl.planets.iter().enumerate() {
            let q = index(
                planet,
                format!("{}.planets[{k}]", p.trim_end_matches(".mesh")),
            )?;
            for (flank, coeffs, kk, cc) in [
                (
                    "sp",
                    vec![(s_, rbs), (q, rps), (c_, -(rbs + rps))],
                    pm.sun_planet_stiffness_n_per_m,
                    pm.sun_planet_damping_n_s_per_m,
                ),
                (
                    "rp",
                    vec![(r_, rbr), (q, -rpr), (c_, -(rbr - rpr))],
                    pm.ring_planet_stiffness_n_per_m,
                    pm.ring_planet_damping_n_s_per_m,
                ),
            ] {
                out.push(MeshLine {
                    name: format!("{}.{flank}{}", pl.name, k + 1),
                    driver_radius_m: coeffs[0].1.abs(),
                    coast_coeffs: None,
                    coeffs,
                    table: Arc::new(TvmsTable::constant(kk)),
                    phase: (vec![], k as f64 * zs / np),
                    damping_n_s_per_m: cc,
                    backlash_m: pm.backlash_m,
                    efficiency: 1.0,
                    mean_stiffness_n_per_m: kk,
                    runout: vec![],
                    defects: vec![],
                });
            }
        }
    }
    if let Some(b) = spec.structure_block()? {
        out.extend(b.mesh_lines()?);
    }
    Ok(out)
}
