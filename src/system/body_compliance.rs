//! The compliance of a reduced FE gear body along a mesh's line of action, from an
//! assembled system: the body term of a pair's STE "including that body".

use super::fe_body::FeBodySummary;
use crate::error::{Error, Result};

/// Static compliance [m/N] of a reduced FE body at a mesh contact point, along
/// the line of action: the body held by `supports` (the model's `[[supports]]`
/// on its master nodes; supports on other nodes are ignored), loaded by a unit
/// force along `loa.normal` at `loa.contact_point_m` carried to the master
/// `gear_master` (force `n` and moment `(c - x_O) x n`), and the displacement of
/// the contact point along `n`, `n . (u_O + theta_O x (c - x_O))`. The body is
/// the reduction a [`super::builder::GearSystem`] made (`sys.fe_bodies`).
///
/// This is the body term of the STE of a pair "including that body" (issue 4
/// item 4): `STE_incl = STE_teeth + F c_body` with the tooth table holding tooth
/// and fillet compliance only.
pub fn loa_compliance(
    body: &FeBodySummary,
    supports: &[super::model::SupportSpec],
    gear_master: &str,
    loa: &super::mesh_spring::LineOfAction,
) -> Result<f64> {
    let origin_m = body.origin_m;
    let n_all = body.stiffness.nrows();
    let mut fixed = vec![false; n_all];
    for s in supports {
        if let Some(k) = body.masters.iter().position(|m| m.name == s.node) {
            for d in &s.fixed {
                let j = super::structure::dof_index(d).ok_or_else(|| {
                    Error::param(
                        format!("supports `{}`", s.node),
                        format!("unknown DOF `{d}`"),
                    )
                })?;
                fixed[6 * k + j] = true;
            }
        }
    }
    let o = body
        .masters
        .iter()
        .position(|m| m.name == gear_master)
        .ok_or_else(|| {
            Error::param(
                "gear master",
                format!("`{gear_master}` is not a master of this body"),
            )
        })?;
    let free: Vec<usize> = (0..n_all).filter(|&i| !fixed[i]).collect();
    let xo = body.masters[o].position_m;
    let arm = [
        loa.contact_point_m[0] - (xo[0] + origin_m[0]),
        loa.contact_point_m[1] - (xo[1] + origin_m[1]),
        loa.contact_point_m[2] - (xo[2] + origin_m[2]),
    ];
    let n = loa.normal;
    let moment = [
        arm[1] * n[2] - arm[2] * n[1],
        arm[2] * n[0] - arm[0] * n[2],
        arm[0] * n[1] - arm[1] * n[0],
    ];
    // the same vector maps the master displacement to the contact displacement
    // along n (reciprocity): g = [n, arm x n]
    let mut g = vec![0.0; n_all];
    for a in 0..3 {
        g[6 * o + a] = n[a];
        g[6 * o + 3 + a] = moment[a];
    }
    let nf = free.len();
    let k = crate::linalg::Matrix::from_fn(nf, nf, |i, j| body.stiffness[(free[i], free[j])]);
    let gf: Vec<f64> = free.iter().map(|&i| g[i]).collect();
    let u = crate::linalg::lu_solve(&k, &gf);
    let c = crate::linalg::dot(&gf, &u);
    if !(c > 0.0 && c.is_finite()) {
        return Err(Error::Numerical(format!(
            "body compliance at the mesh is {c} m/N: the supports leave the body free (a mechanism?)"
        )));
    }
    Ok(c)
}

/// The body compliance along the line of action [m/N] at the drive flank of
/// gear pair `pair_index` of `model`, for the FE body whose master carries that
/// pair's gear side (its `gear_contact_node`, or else its gear node;
/// [`loa_compliance`] with the model's supports). Errors name the pair when its
/// gear is not an FE body.
pub fn pair_body_compliance(model: &super::model::ModelFile, pair_index: usize) -> Result<f64> {
    let what = format!("gear_pairs[{pair_index}]");
    let pair = model
        .gear_pairs
        .get(pair_index)
        .ok_or_else(|| Error::param(what.clone(), "no such gear pair in the model"))?;
    let sys = super::builder::GearSystem::build(model)?;
    let (key, carrier) = match &pair.gear_contact_node {
        Some(n) => ("gear_contact_node", n),
        None => ("gear_node", &pair.gear_node),
    };
    let body = sys
        .fe_bodies
        .iter()
        .find(|b| b.masters.iter().any(|m| &m.name == carrier))
        .ok_or_else(|| {
            Error::param(
                format!("{what}.{key}"),
                format!("`{carrier}` is not a master of an FE body"),
            )
        })?;
    loa_compliance(
        body,
        &model.supports,
        carrier,
        &sys.meshes[pair_index].drive,
    )
}
