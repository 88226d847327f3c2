//! What both steppings of the contact path ([`super::run`], [`super::run_implicit`])
//! take from the chain: the load of one tooth-pair contact, the constant external
//! torques and the stored energy.

use super::gear_solid::{MeshGeometry, ToothContact};
use super::{Chain, DriveSpec, ImpactLaw};

/// The load one tooth-pair contact carries, for both steppings ([`run`],
/// [`run_implicit`]).
///
/// With the contact point `p`, the unit normal `n` from the pinion's tooth into the
/// gear's and the centres `c_p`, `c_g`, the lever arms are `a = ((p - c) x n)_z` [m]:
/// the depth rate is `w_p a_p - w_g a_g` [m/s] (surface speeds `w x (p - c)` along
/// `n`), and the IMPACT force `F` acts as the torques `-F a_p` on the pinion and `+F
/// a_g` on the gear [N m].
#[derive(Debug, Clone, Copy)]
pub(crate) struct ToothLoad {
    /// Lever arms of the normal about the pinion's and the gear's axis [m].
    pub ap: f64,
    pub ag: f64,
    /// Depth rate [m/s].
    pub rate: f64,
    /// Force, its elastic part, and its slopes ([`ImpactLaw::force_and_slopes`]).
    pub f: f64,
    pub elastic: f64,
    pub df_ddepth: f64,
    pub df_drate: f64,
    /// Elastic energy `k delta^(e+1) / (e+1)` [J].
    pub energy_j: f64,
}

pub(crate) fn tooth_load(
    geom: &MeshGeometry,
    c: &ToothContact,
    w_pinion: f64,
    w_gear: f64,
    law: &ImpactLaw,
) -> ToothLoad {
    let cross = |r: [f64; 2], v: [f64; 2]| r[0] * v[1] - r[1] * v[0];
    let [c1, c2] = geom.centres_m;
    let ap = cross([c.point_m[0] - c1[0], c.point_m[1] - c1[1]], c.normal);
    let ag = cross([c.point_m[0] - c2[0], c.point_m[1] - c2[1]], c.normal);
    let rate = w_pinion * ap - w_gear * ag;
    let (f, elastic, df_ddepth, df_drate) = law.force_and_slopes(c.depth_m, rate);
    ToothLoad {
        ap,
        ag,
        rate,
        f,
        elastic,
        df_ddepth,
        df_drate,
        energy_j: elastic * c.depth_m / (law.exponent + 1.0),
    }
}

impl Chain {
    /// The constant external torques [N m]: the drive's on member 0 (0 for a speed
    /// drive) and the load's on the last member, resisting rotation in the load's own
    /// sense.
    pub(crate) fn external_torques_nm(&self) -> (f64, f64) {
        let drive = match self.spec.drive {
            DriveSpec::Torque { torque_nm } => torque_nm,
            DriveSpec::Speed { .. } => 0.0,
        };
        let sense = self.speed_ratio(self.names.len() - 1).signum();
        (drive, -sense * self.spec.load.torque_nm)
    }

    /// Kinetic energy plus the shafts' elastic energy at angles `q` [rad] and speeds
    /// `w` [rad/s] [J] (the contacts' is added by the caller).
    pub(crate) fn stored_energy_j(&self, q: &[f64], w: &[f64]) -> f64 {
        let kinetic: f64 = (0..self.names.len())
            .map(|i| 0.5 * self.inertias_kg_m2[i] * w[i] * w[i])
            .sum();
        let springs: f64 = self
            .springs
            .iter()
            .map(|&(a, b, k, _)| 0.5 * k * (q[a] - q[b]).powi(2))
            .sum();
        kinetic + springs
    }
}
