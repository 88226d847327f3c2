//! Where the search may place each kind of effect in a model: the candidates'
//! locations of one round ([`super::search`], step 3 of the module doc).

use super::effects::EffectKind;
use super::problem::{gear_teeth, Problem};

/// The places (`location`, frequency [Hz] or 0) of `kind` in the model of `pb`: every
/// inertia for losses, ripples (at each frequency of `ripple_f`) and added modes;
/// the gears of a mesh for run-outs, those with teeth for tooth defects; every mesh,
/// shaft, and structure bearing that gives a radial stiffness; none for
/// `parameter_scale`, whose path is the user's to name (in `calibrate`).
pub(super) fn places(pb: &Problem, kind: EffectKind, ripple_f: &[f64]) -> Vec<(String, f64)> {
    match kind {
        EffectKind::ViscousDamping | EffectKind::CoulombFriction | EffectKind::ExtraMode => pb
            .spec
            .inertias
            .iter()
            .map(|j| (j.name.clone(), 0.0))
            .collect(),
        EffectKind::TorqueRipple => pb
            .spec
            .inertias
            .iter()
            .flat_map(|j| ripple_f.iter().map(move |f| (j.name.clone(), *f)))
            .collect(),
        // a path is the user's to name (in `calibrate`)
        EffectKind::ParameterScale => Vec::new(),
        // every bearing of the structure whose file gives a radial stiffness
        // (a bearing given otherwise has no number there to scale)
        EffectKind::BearingStiffness => pb
            .file_spec
            .structure
            .iter()
            .flat_map(|m| m.bearings.iter())
            .filter(|b| {
                let path = format!("structure.bearings.{}.radial_n_per_m", b.name);
                matches!(
                    pb.file_spec.value_at(&path),
                    Ok(toml::Value::Float(_) | toml::Value::Integer(_))
                )
            })
            .map(|b| (b.name.clone(), 0.0))
            .collect(),
        EffectKind::Eccentricity => pb
            .spec
            .inertias
            .iter()
            .filter(|j| {
                pb.spec
                    .meshes
                    .iter()
                    .any(|m| m.driver == j.name || m.driven == j.name)
            })
            .map(|j| (j.name.clone(), 0.0))
            .collect(),
        EffectKind::ToothDefect => pb
            .spec
            .inertias
            .iter()
            .filter(|j| gear_teeth(&pb.spec, &j.name).is_some())
            .map(|j| (j.name.clone(), 0.0))
            .collect(),
        EffectKind::Backlash | EffectKind::MeshStiffness => pb
            .spec
            .meshes
            .iter()
            .map(|m| (m.name.clone(), 0.0))
            .collect(),
        EffectKind::ShaftStiffness => pb
            .spec
            .shafts
            .iter()
            .map(|s| (s.name.clone(), 0.0))
            .collect(),
    }
}
