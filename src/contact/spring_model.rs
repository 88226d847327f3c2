//! The spring model of a contact-path chain, for the cross-check: the same members,
//! shafts and drive as a torsional lumped system ([`crate::train::lumped`]), each
//! stage a mesh spring with backlash and a time-varying stiffness in place of the
//! tooth solids.
//!
//! Mesh stiffness from the IMPACT law at the mean tooth force `F` (so that the static
//! transmission error matches the contact path's): a single pair carrying `F` is
//! compressed by `(F/k)^(1/e)`, two pairs sharing it by `(F/(2k))^(1/e)`, which gives
//! the secant stiffnesses
//!
//! `k_1 = k^(1/e) F^(1 - 1/e)`, `k_2 = 2 k^(1/e) (F/2)^(1 - 1/e)`,
//!
//! laid out as a single/double-contact square wave with the double-contact share
//! `eps - 1` of the pair's transverse contact ratio (ramps of 2 % of a cycle between). Backlash along the line of action
//! `j_t cos(alpha)`; mesh damping `c_max eps` (the IMPACT damping of the `eps` pairs in
//! contact on average). Angles are physical (counter-clockwise positive), and the
//! compression of stage s is `delta = sigma (r_bp theta_p + r_bg theta_g)` with `sigma`
//! the pinion's sense of rotation.
//!
//! A speed drive is exact: the motor angle is prescribed, so its shaft loads gear 1 by
//! `k (theta_m(t) - theta_1) + c (omega_m(t) - omega_1)` and the motor DOF is removed.

use super::{Chain, DriveSpec};
use crate::error::Result;
use crate::linalg::Matrix;
use crate::tooth::geometry::PairGeometry;
use crate::tooth::tvms::TvmsTable;
use crate::train::lumped::{CompliancePart, LumpedSystem, MeshElement, TimeLoad};
use std::sync::Arc;

/// Width of the ramps between single and double contact in the spring model's
/// stiffness wave [mesh cycles].
pub const SPRING_RAMP_CYCLES: f64 = 0.02;

/// The spring model and the map from its DOFs to the chain's members.
pub struct SpringModel {
    /// The lumped system (DOFs: the chain's members, without the motor for a speed drive).
    pub system: LumpedSystem,
    /// DOF of each chain member (`None`: the prescribed motor).
    pub dof_of_member: Vec<Option<usize>>,
    /// Per stage: single- and double-contact stiffness [N/m] and contact ratio.
    pub stiffness: Vec<(f64, f64, f64)>,
    /// Per stage: the backlash along the line of action [m].
    pub backlash_loa_m: Vec<f64>,
}

/// Prescribed motor angle [rad] of a speed drive: the integral of the cubic STEP ramps,
/// `int_0^h (3u^2 - 2u^3) du T = T (h^3 - h^4/2)` with `h = (t - t0)/T`.
pub fn drive_angle(chain: &Chain, t: f64) -> f64 {
    match chain.spec.drive {
        DriveSpec::Speed {
            speed_rad_s,
            ramp_s,
            brake_at_s,
        } => {
            let ramp = |t0: f64| -> f64 {
                let x = (t - t0) / ramp_s;
                if x <= 0.0 {
                    0.0
                } else if x >= 1.0 {
                    ramp_s * 0.5 + (t - t0 - ramp_s)
                } else {
                    ramp_s * (x.powi(3) - 0.5 * x.powi(4))
                }
            };
            let mut a = speed_rad_s * ramp(0.0);
            if let Some(tb) = brake_at_s {
                a -= speed_rad_s * ramp(tb);
            }
            a
        }
        DriveSpec::Torque { .. } => 0.0,
    }
}

/// Build the spring model for mean tooth forces `mean_force_n[s]` [N] per stage.
pub fn spring_model(chain: &Chain, mean_force_n: &[f64]) -> Result<SpringModel> {
    let n = chain.names.len();
    let speed_drive = chain.drive_speed(0.0).is_some();
    let mut dof_of_member = vec![None; n];
    let mut names = Vec::new();
    for i in 0..n {
        if i == 0 && speed_drive {
            continue;
        }
        dof_of_member[i] = Some(names.len());
        names.push(format!("{}.theta", chain.names[i]));
    }
    let nd = names.len();
    let mut mass = Matrix::zeros(nd, nd);
    let mut k = Matrix::zeros(nd, nd);
    let mut c = Matrix::zeros(nd, nd);
    for i in 0..n {
        if let Some(d) = dof_of_member[i] {
            mass[(d, d)] = chain.inertias_kg_m2[i];
        }
    }
    let mut loads = Vec::new();
    for &(a, b, ks, cs) in &chain.springs {
        match (dof_of_member[a], dof_of_member[b]) {
            (Some(da), Some(db)) => {
                for (m, v) in [(&mut k, ks), (&mut c, cs)] {
                    m[(da, da)] += v;
                    m[(db, db)] += v;
                    m[(da, db)] -= v;
                    m[(db, da)] -= v;
                }
            }
            (None, Some(db)) => {
                // prescribed motor: the shaft pulls member b towards theta_m(t)
                k[(db, db)] += ks;
                c[(db, db)] += cs;
                let ch = chain.clone();
                loads.push(TimeLoad {
                    dof: db,
                    f: Arc::new(move |t| {
                        ks * drive_angle(&ch, t) + cs * ch.drive_speed(t).unwrap_or(0.0)
                    }),
                });
            }
            _ => unreachable!("only the motor can be prescribed"),
        }
    }
    let mut constant_load = vec![0.0; nd];
    if let DriveSpec::Torque { torque_nm } = chain.spec.drive {
        constant_load[dof_of_member[0].unwrap()] += torque_nm;
    }
    let load_sense = chain.speed_ratio(n - 1).signum();
    constant_load[dof_of_member[n - 1].unwrap()] -= load_sense * chain.spec.load.torque_nm;
    let mut meshes = Vec::new();
    let mut stiffness = Vec::new();
    let mut backlash = Vec::new();
    for (s, (geom, ip, ig, law)) in chain.meshes.iter().enumerate() {
        let st = &chain.spec.stages[s];
        let g = PairGeometry {
            z1: st.pinion.teeth,
            z2: st.gear.teeth,
            module_m: st.module_m,
            pressure_angle_rad: st.pressure_angle_deg.to_radians(),
            helix_angle_rad: 0.0,
            face_width_m: st.pinion.face_width_m.min(st.gear.face_width_m),
        };
        let eps = g.transverse_contact_ratio();
        let f = mean_force_n[s];
        if !(f > 0.0 && f.is_finite()) {
            return Err(crate::error::Error::param(
                format!("stages[{s}] tooth force"),
                format!(
                    "the spring model is linearised at the mean tooth force, got {f} N: with \
                     neither a load torque nor a torque drive, give the forces \
                     (cross_check::spring_signals_at, e.g. the contact path's rms)"
                ),
            ));
        }
        let inv_e = 1.0 / law.exponent;
        let k1 = law.stiffness.powf(inv_e) * f.powf(1.0 - inv_e);
        let k2 = 2.0 * law.stiffness.powf(inv_e) * (0.5 * f).powf(1.0 - inv_e);
        let table = TvmsTable::single_double_wave(
            k1,
            k2,
            eps,
            SPRING_RAMP_CYCLES,
            400,
            format!(
                "IMPACT secant at {f:.3} N: single {k1:.4e}, double {k2:.4e} N/m, eps {eps:.3}"
            ),
        );
        let sigma = chain.speed_ratio(*ip).signum();
        let (rbp, rbg) = (geom.gears[0].base_radius_m, geom.gears[1].base_radius_m);
        let (dp, dg) = (dof_of_member[*ip].unwrap(), dof_of_member[*ig].unwrap());
        let b = st.backlash_m * st.pressure_angle_deg.to_radians().cos();
        meshes.push(MeshElement {
            name: format!("stage {}", s + 1),
            coeffs: vec![(dp, sigma * rbp), (dg, sigma * rbg)],
            parts: vec![CompliancePart {
                table: Arc::new(table),
                weight: 1.0,
                phase_dof: dp,
                cycles_per_rad: sigma * st.pinion.teeth as f64 / std::f64::consts::TAU,
                base_radius_m: rbp,
            }],
            backlash_m: b,
            damping_n_s_per_m: law.max_damping_n_s_per_m * eps,
        });
        stiffness.push((k1, k2, eps));
        backlash.push(b);
    }
    Ok(SpringModel {
        system: LumpedSystem {
            dof_names: names,
            mass,
            damping: c,
            stiffness: k,
            meshes,
            constant_load,
            loads,
        },
        dof_of_member,
        stiffness,
        backlash_loa_m: backlash,
    })
}

impl SpringModel {
    /// Initial angles matching the contact path's start: every stage either centred in
    /// its backlash or on its coast flank (`delta = -b/2` or `-b`), with the pinions'
    /// angles offset and the gears at 0.
    pub fn initial_angles(&self, chain: &Chain) -> Vec<f64> {
        let mut q = vec![0.0; self.system.n_dofs()];
        // stage by stage from the motor side: shift the downstream members so that the
        // stage's compression starts at the contact path's value
        for (s, (_, _, ig, _)) in chain.meshes.iter().enumerate() {
            let st = &chain.spec.stages[s];
            let b = self.backlash_loa_m[s];
            let target = if st.start_on_coast_flank {
                -b
            } else {
                -0.5 * b
            };
            let m = &self.system.meshes[s];
            let now = m.delta(&q);
            // turn the gear (and everything after it, kinematically) so that the
            // stage starts at the target compression
            let shift = (target - now) / m.coeffs[1].1;
            for member in *ig..chain.names.len() {
                if let Some(d) = self.dof_of_member[member] {
                    // members downstream turn by the kinematic ratio of the shift
                    let r = chain.speed_ratio(member) / chain.speed_ratio(*ig);
                    q[d] += shift * r;
                }
            }
        }
        q
    }
}
