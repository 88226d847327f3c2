//! Seed 002's simplified model of a parallel-shaft train: the n meshes reduced to one
//! reserved pair (Wang & Zhou 2025, Section 2).
//!
//! The reserved mesh `r` drives shaft `r + 1` from shaft `r`. Every shaft on the motor
//! side of it (shafts `0..=r`) is merged into an equivalent driver body `A`, every shaft
//! on the output side (`r+1..`) into an equivalent driven body `B`. With `rho_s` the
//! speed of shaft `s` per unit motor speed:
//!
//! * **Inertia** (seed 002 Eq. 1, `J_e = sum J_s / i_s^2`): `J_A = sum_{s<=r} J_s
//!   (rho_s / rho_r)^2`, and likewise for `B` referred to `rho_{r+1}`; the kinetic
//!   energy of the rigidly geared shafts is kept.
//! * **Mass** (Eq. 2, `m_se = sum m_s`): the masses of the merged shafts add.
//! * **Supports** (Eq. 6, merged bearing holes): the support stiffnesses of the merged
//!   shafts add, in x and in y (each already bearing and housing in series, Eq. 5).
//!   With an FE housing ([`super::housing`]) the option
//!   [`MergedHoles::Housing`] ties the merged shafts together on the reduced housing
//!   instead, so the housing compliance they share is kept (not in seed 002).
//! * **Motor and connecting shafts** keep their stiffness; they now twist by
//!   `theta_m - theta_A / rho_r` and `(rho_n / rho_{r+1}) theta_B - theta_L`, the
//!   removed end shafts' angles referred to the bodies that replace them.
//! * **Vibration energy** (Eqs. 3-4: the energy of the equivalent pair equals its own
//!   plus that transmitted from the removed pairs, `E_se + Delta E = k_e L_sp^2 / 2`).
//!   Seed 002 takes the transmitted share from measured interface coefficients (its
//!   Table 1, after Shao et al.), which we do not have; we take the strain energy the
//!   removed meshes hold when they carry the same power, times a user factor
//!   `eta` (the "energy transmission", default 1 = no loss). A lossless train passes
//!   the same power through every mesh, so mesh `j` carries `F_j = F_r v_r / v_j`
//!   with `v = r_b rho` the base-circle speed of its driver, and holds
//!   `F_j^2 / (2 k_j)`. Equal energy at equal reserved force then gives the
//!   equivalent compliance
//!
//!   `1 / k_e(t) = 1 / k_r(phi_r) + eta sum_{j != r} (v_r / v_j)^2 / k_j(phi_j)`,
//!
//!   in which each removed mesh keeps its own time-varying stiffness, read at its own
//!   mesh position `phi_j = z_j theta_j / 2 pi` with `theta_j = (rho_j / rho_r)
//!   theta_A`: the removed pairs' excitation at their own mesh frequencies survives
//!   in the reserved pair, which is seed 002's reason for reserving one.
//! * **Backlash**: the dead zones in series, referred to the reserved line of action
//!   (`delta_j v_r / v_j` is mesh `j`'s compression seen there):
//!   `b_e = b_r + sum_{j != r} b_j v_r / v_j`.
//! * **Support energy** (optional, [`SimplifyOptions::support_energy`]; our extension,
//!   not in seed 002): under the same power flow the mesh forces also strain the
//!   supports. With unit reserved force, shaft `s` carries the lateral load
//!   `P_s = sum_j (+-) (v_r / v_j) n_j` of its meshes and stores `|P_s|^2 / (2 k_s)`;
//!   the merged bodies store `1 / (2 k_A) + 1 / (2 k_B)`. The difference, times `eta`,
//!   is added to the equivalent compliance as a constant:
//!   `Delta C = eta (sum_s |P_s|^2 / k_s - 1 / k_A - 1 / k_B)` [m/N] (skipped if not
//!   positive). Merging the supports by Eq. 6 alone keeps only the reserved pair's
//!   support compliance, which in a train on rolling bearings can be most of the
//!   compliance between motor and load.
//! * **Damping**: the same mesh and support damping ratios applied to the equivalent
//!   stiffnesses and masses.
//!
//! Lost by construction: the removed shafts' own lateral motion, the modes in which
//! the removed inertias move against each other, and the lateral excitation of the
//! removed meshes. [`super::compare`] measures what that costs.

use super::{Body, EquivalentMesh, Model, Train};
use crate::error::{Error, Result};

/// Options of the simplification.
#[derive(Debug, Clone)]
pub struct SimplifyOptions {
    /// Name of the reserved mesh; `None`: the middle one (seed 002: "gear pair in the
    /// middle position is chosen for the balance of mass/moment").
    pub reserved_mesh: Option<String>,
    /// Energy transmission factor `eta` of the removed meshes' strain energy [-], in (0, 1].
    pub energy_transmission: f64,
    /// Also keep the strain energy the mesh forces put into the supports (our
    /// extension of seed 002's principle 2, see the module docs); `false` is seed 002
    /// as written, with the supports only merged by Eq. 6.
    pub support_energy: bool,
    /// How the merged shafts' supports combine.
    pub merged_holes: MergedHoles,
}

/// How the supports of the shafts merged into one equivalent body combine.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum MergedHoles {
    /// Seed 002 Eq. 6 as written: the supports add, `k_A = sum_s k_s`.
    #[default]
    Eq6,
    /// Tied on the train's FE housing: the merged shafts move as one body on their
    /// bearings and the reduced housing, every other shaft free
    /// ([`super::housing::HousingSupports::tied_n_per_m`]); needs a `[housing]`.
    Housing,
}

impl Default for SimplifyOptions {
    fn default() -> Self {
        SimplifyOptions {
            reserved_mesh: None,
            energy_transmission: 1.0,
            support_energy: false,
            merged_holes: MergedHoles::Eq6,
        }
    }
}

/// Index of the reserved mesh for the options.
pub fn reserved_index(train: &Train, opts: &SimplifyOptions) -> Result<usize> {
    match &opts.reserved_mesh {
        None => Ok((train.meshes.len() - 1) / 2),
        Some(name) => train
            .meshes
            .iter()
            .position(|m| &m.name == name)
            .ok_or_else(|| Error::UnknownName {
                kind: "mesh",
                name: name.clone(),
                by: "the reserved mesh of the simplification".into(),
            }),
    }
}

/// Build seed 002's simplified model (see the module docs): 2 bodies and one mesh,
/// `2 + 3 * 2 = 8` DOFs whatever the number of stages.
pub fn simplified_model(train: &Train, opts: &SimplifyOptions) -> Result<Model> {
    let eta = opts.energy_transmission;
    if !(eta > 0.0 && eta <= 1.0) {
        return Err(Error::param(
            "energy_transmission",
            format!("must be in (0, 1], got {eta}"),
        ));
    }
    let r = reserved_index(train, opts)?;
    let sh = &train.shafts;
    let tied = |range: std::ops::Range<usize>| -> Result<[f64; 2]> {
        match opts.merged_holes {
            MergedHoles::Eq6 => {
                Ok([0, 1].map(|d| range.clone().map(|s| sh[s].support_n_per_m[d]).sum()))
            }
            MergedHoles::Housing => {
                let h = train.housing.as_ref().ok_or_else(|| {
                    Error::param(
                        "merged_holes",
                        "`housing` merges the holes on the train's FE housing, but the train has no [housing] table",
                    )
                })?;
                h.tied_n_per_m(&range.collect::<Vec<_>>())
            }
        }
    };
    let merge = |range: std::ops::Range<usize>, rho_ref: f64, side: &str| -> Result<Body> {
        let names: Vec<&str> = range.clone().map(|s| sh[s].name.as_str()).collect();
        Ok(Body {
            name: format!("{side}[{}]", names.join("+")),
            mass_kg: range.clone().map(|s| sh[s].mass_kg).sum(),
            inertia_kg_m2: range
                .clone()
                .map(|s| sh[s].inertia_kg_m2 * (sh[s].speed_ratio / rho_ref).powi(2))
                .sum(),
            support_n_per_m: tied(range)?,
            speed_ratio: rho_ref,
        })
    };
    let rho_a = sh[r].speed_ratio;
    let rho_b = sh[r + 1].speed_ratio;
    let bodies = vec![
        merge(0..r + 1, rho_a, "A")?,
        merge(r + 1..sh.len(), rho_b, "B")?,
    ];
    let reserved = &train.meshes[r];
    let v_r = reserved.line_speed_m(sh);
    let mut parts = Vec::new();
    let mut backlash = 0.0;
    for (j, m) in train.meshes.iter().enumerate() {
        let ratio = v_r / m.line_speed_m(sh);
        let w = if j == r { 1.0 } else { eta * ratio * ratio };
        let cycles_per_rad =
            m.teeth[0] as f64 / std::f64::consts::TAU * sh[m.shafts[0]].speed_ratio / rho_a;
        parts.push((m.table.clone(), w, cycles_per_rad));
        backlash += m.backlash_m * ratio;
    }
    if opts.support_energy {
        let mut load = vec![[0.0f64; 2]; sh.len()];
        for m in &train.meshes {
            let phi = v_r / m.line_speed_m(sh);
            for d in 0..2 {
                load[m.shafts[0]][d] -= phi * m.line_of_action[d];
                load[m.shafts[1]][d] += phi * m.line_of_action[d];
            }
        }
        let complete: f64 = load
            .iter()
            .zip(sh)
            .map(|(p, s)| p[0] * p[0] / s.support_n_per_m[0] + p[1] * p[1] / s.support_n_per_m[1])
            .sum();
        // unit reserved force along n on A and on B
        let n = reserved.line_of_action;
        let merged: f64 = bodies
            .iter()
            .map(|b| n[0] * n[0] / b.support_n_per_m[0] + n[1] * n[1] / b.support_n_per_m[1])
            .sum();
        let dc = eta * (complete - merged);
        if dc > 0.0 {
            let mut t = crate::tooth::tvms::TvmsTable::constant(1.0 / dc);
            t.label = format!("support compliance of the removed meshes, {dc:.4e} m/N");
            parts.push((std::sync::Arc::new(t), 1.0, 0.0));
        }
    }
    let mesh = EquivalentMesh {
        name: format!(
            "{} (equivalent of {} meshes)",
            reserved.name,
            train.meshes.len()
        ),
        bodies: [0, 1],
        base_radii_m: reserved.base_radii_m,
        line_of_action: reserved.line_of_action,
        backlash_m: backlash,
        parts,
    };
    let last = sh.len() - 1;
    Model::assemble(
        train,
        &format!(
            "simplified (seed 002{}{}, reserved {})",
            if opts.support_energy {
                " + support energy"
            } else {
                ""
            },
            if opts.merged_holes == MergedHoles::Housing {
                ", holes tied on the housing"
            } else {
                ""
            },
            reserved.name
        ),
        bodies,
        vec![mesh],
        (0, sh[0].speed_ratio / rho_a),
        (1, sh[last].speed_ratio / rho_b),
        0,
    )
}
