//! The effect catalogue: model components that a nominal torsional model may lack,
//! each with a location (an element of the model) and parameters in SI units. An
//! effect is added to a [`TorsionalSpec`] by [`Effect::apply`]; its parameters are
//! what the calibration fits.
//!
//! | kind | location | parameters | added as |
//! |---|---|---|---|
//! | `viscous_damping` | inertia | `c` [N m s/rad] | damping to ground |
//! | `coulomb_friction` | inertia | `T` [N m] | a `[[frictions]]` element to ground, static = kinetic = `T` |
//! | `backlash` | mesh | `b` [m] | added to the mesh's backlash along the line of action |
//! | `mesh_stiffness` | mesh | `scale` [-] | the mesh stiffness (and double-contact stiffness) times `scale` |
//! | `shaft_stiffness` | shaft | `scale` [-] | the shaft stiffness times `scale` (a support stiffness when the shaft goes to ground) |
//! | `torque_ripple` | inertia | `a`, `b` [N m], `f` [Hz] | `a sin(2 pi f t) + b cos(2 pi f t)` on the inertia (for example from the drive) |
//! | `eccentricity` | gear (an inertia meshing) | `a`, `b` [m] | run-out of the gear: `a sin(theta) + b cos(theta)` added to its mesh's compression (once per revolution) |
//! | `tooth_defect` | gear (an inertia meshing, the mesh with `driver_teeth`) | `loss` [-], `entry` [rad] | a local defect of one tooth: the mesh stiffness times `1 - loss` while that tooth is in contact, from the gear angle `entry` (counted from the start) over `contact_ratio` pitches, once per revolution |
//! | `extra_mode` | inertia | `J` [kg m^2], `f` [Hz] | a flexible mode the model lacks (web, housing, coupling): an inertia `J` on a spring `J (2 pi f)^2` to the location, 2 % of critical damping |

use crate::error::{Error, Result};
pub use crate::model::identify::EffectKind;
use crate::torsional::load::{LoadSpec, SineSpec};
use crate::torsional::{FrictionSpec, TorsionalSpec};
use serde::Serialize;

/// Damping ratio of an added flexible mode [-].
pub const EXTRA_MODE_DAMPING_RATIO: f64 = 0.02;

/// An effect at a location with its parameters.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Effect {
    /// What it is.
    pub kind: EffectKind,
    /// Where: an inertia, shaft or mesh name.
    pub location: String,
    /// Its parameters (see [`EffectKind::parameter_names`]).
    pub parameters: Vec<f64>,
}

impl Effect {
    /// Add the effect to `spec` (an error if the location does not exist there).
    pub fn apply(&self, spec: &mut TorsionalSpec) -> Result<()> {
        let p = &self.parameters;
        let loc = &self.location;
        let missing = |what: &str| {
            Error::param(
                format!("{} at `{loc}`", self.kind.name()),
                format!("the model has no {what} `{loc}`"),
            )
        };
        let expected = self.kind.parameter_names();
        if p.len() != expected.len() || p.iter().any(|v| !v.is_finite()) {
            return Err(Error::param(
                format!("{} at `{loc}`", self.kind.name()),
                format!(
                    "takes {} finite parameters ({}), got {p:?}",
                    expected.len(),
                    expected.join(", ")
                ),
            ));
        }
        let has_inertia = spec.inertias.iter().any(|j| &j.name == loc);
        let mesh = |spec: &TorsionalSpec| -> Result<usize> {
            spec.meshes
                .iter()
                .position(|m| &m.name == loc)
                .ok_or_else(|| missing("mesh"))
        };
        match self.kind {
            EffectKind::ViscousDamping => {
                let j = spec
                    .inertias
                    .iter_mut()
                    .find(|j| &j.name == loc)
                    .ok_or_else(|| missing("inertia"))?;
                j.damping_nm_s_per_rad += p[0];
            }
            EffectKind::CoulombFriction => {
                if !has_inertia {
                    return Err(missing("inertia"));
                }
                if p[0] > 0.0 {
                    spec.frictions.push(FrictionSpec {
                        name: format!("identified_friction_{loc}"),
                        inertia: loc.clone(),
                        other: None,
                        kinetic_nm: p[0],
                        static_nm: None,
                        viscous_nm_s_per_rad: 0.0,
                    });
                }
            }
            EffectKind::Backlash => {
                let m = mesh(spec)?;
                spec.meshes[m].backlash_m += p[0];
            }
            EffectKind::MeshStiffness => {
                let i = mesh(spec)?;
                let m = &mut spec.meshes[i];
                m.stiffness_n_per_m *= p[0];
                if let Some(k) = m.double_contact_stiffness_n_per_m.as_mut() {
                    *k *= p[0];
                }
            }
            EffectKind::ShaftStiffness => {
                let s = spec
                    .shafts
                    .iter_mut()
                    .find(|s| &s.name == loc)
                    .ok_or_else(|| missing("shaft"))?;
                s.stiffness_nm_per_rad *= p[0];
            }
            EffectKind::TorqueRipple => {
                if !has_inertia {
                    return Err(missing("inertia"));
                }
                spec.loads.push(LoadSpec::Sines {
                    inertia: loc.clone(),
                    mean_nm: 0.0,
                    components: vec![
                        SineSpec {
                            amplitude_nm: p[0],
                            frequency_hz: p[2],
                            phase_rad: 0.0,
                        },
                        SineSpec {
                            amplitude_nm: p[1],
                            frequency_hz: p[2],
                            phase_rad: std::f64::consts::FRAC_PI_2,
                        },
                    ],
                });
            }
            EffectKind::Eccentricity => {
                let m = spec
                    .meshes
                    .iter_mut()
                    .find(|m| &m.driver == loc || &m.driven == loc)
                    .ok_or_else(|| missing("mesh on the gear"))?;
                let r = if &m.driver == loc {
                    &mut m.driver_runout_m
                } else {
                    &mut m.driven_runout_m
                };
                r[0] += p[0];
                r[1] += p[1];
            }
            EffectKind::ToothDefect => {
                let m = spec
                    .meshes
                    .iter_mut()
                    .find(|m| &m.driver == loc || &m.driven == loc)
                    .ok_or_else(|| missing("mesh on the gear"))?;
                m.tooth_defects.push(crate::torsional::ToothDefectSpec {
                    gear: loc.clone(),
                    stiffness_loss: p[0],
                    entry_angle_rad: p[1],
                });
            }
            EffectKind::ExtraMode => {
                let host = spec
                    .inertias
                    .iter()
                    .find(|j| &j.name == loc)
                    .cloned()
                    .ok_or_else(|| missing("inertia"))?;
                if !(p[0] > 0.0 && p[1] > 0.0 && p[0].is_finite() && p[1].is_finite()) {
                    return Err(Error::param(
                        format!("extra_mode at `{loc}`"),
                        format!(
                            "inertia and frequency must be positive, got {} kg m^2, {} Hz",
                            p[0], p[1]
                        ),
                    ));
                }
                let name = format!("mode_{loc}");
                if spec.inertias.iter().any(|j| j.name == name) {
                    return Err(Error::param(
                        format!("extra_mode at `{loc}`"),
                        "the location has one already",
                    ));
                }
                let k = p[0] * (std::f64::consts::TAU * p[1]).powi(2);
                spec.inertias.push(crate::torsional::InertiaSpec {
                    name: name.clone(),
                    inertia_kg_m2: p[0],
                    damping_nm_s_per_rad: 0.0,
                    initial_speed_rad_s: host.initial_speed_rad_s,
                    initial_angle_rad: host.initial_angle_rad,
                });
                spec.shafts.push(crate::torsional::ShaftSpec {
                    name: format!("{name}_spring"),
                    between: [loc.clone(), name],
                    stiffness_nm_per_rad: k,
                    damping_nm_s_per_rad: 2.0 * EXTRA_MODE_DAMPING_RATIO * (k * p[0]).sqrt(),
                    ratio: 1.0,
                });
            }
            EffectKind::ParameterScale | EffectKind::BearingStiffness => {
                return Err(Error::param(
                    format!("{} at `{loc}`", self.kind.name()),
                    "changes the model file by path: apply it with `effects::apply_all`, which re-reads the file",
                ))
            }
        }
        Ok(())
    }

    /// The change by path a `parameter_scale` or a `bearing_stiffness` makes: the path
    /// (for a bearing `structure.bearings.<name>.radial_n_per_m`) and its new value
    /// `scale x` the value in `spec`'s file; None for the other kinds.
    pub fn path_change(&self, spec: &TorsionalSpec) -> Result<Option<(String, toml::Value)>> {
        let path = match self.kind {
            EffectKind::ParameterScale => self.location.clone(),
            EffectKind::BearingStiffness => {
                format!("structure.bearings.{}.radial_n_per_m", self.location)
            }
            _ => return Ok(None),
        };
        let by = format!("{} at `{}`", self.kind.name(), self.location);
        let scale = *self
            .parameters
            .first()
            .filter(|s| s.is_finite())
            .ok_or_else(|| {
                Error::param(
                    &by,
                    format!("takes one finite scale, got {:?}", self.parameters),
                )
            })?;
        let v = match spec.value_at(&path)? {
            toml::Value::Float(x) => x,
            toml::Value::Integer(i) => i as f64,
            other => {
                return Err(Error::param(
                    by,
                    format!("the value there is not a number: {other}"),
                ))
            }
        };
        Ok(Some((path, toml::Value::Float(v * scale))))
    }

    /// The frequency it acts at [Hz], for a ripple or an added mode.
    pub fn frequency_hz(&self) -> Option<f64> {
        match self.kind {
            EffectKind::TorqueRipple => Some(self.parameters[2]),
            EffectKind::ExtraMode => Some(self.parameters[1]),
            _ => None,
        }
    }

    /// The parameters as `name = value` pairs (the report's form).
    pub fn named_parameters(&self) -> Vec<(String, f64)> {
        let mut out: Vec<(String, f64)> = self
            .kind
            .parameter_names()
            .iter()
            .zip(&self.parameters)
            .map(|(n, v)| (n.to_string(), *v))
            .collect();
        match self.kind {
            EffectKind::TorqueRipple => out.push((
                "amplitude_nm".into(),
                self.parameters[0].hypot(self.parameters[1]),
            )),
            EffectKind::Eccentricity => out.push((
                "amplitude_m".into(),
                self.parameters[0].hypot(self.parameters[1]),
            )),
            _ => {}
        }
        out
    }
}

/// `spec` with `effects`: the `parameter_scale`s change the file text by path and it is
/// read again from `file_spec` (with `rebuild` adding what the caller adds to a freshly
/// read model, the measured inputs of identify), then the other effects change the
/// typed model. Without a `parameter_scale`, `spec` itself is the start.
pub fn apply_all(
    spec: &TorsionalSpec,
    file_spec: &TorsionalSpec,
    effects: &[Effect],
    rebuild: &dyn Fn(TorsionalSpec) -> Result<TorsionalSpec>,
) -> Result<TorsionalSpec> {
    let mut sets = Vec::new();
    for e in effects {
        if let Some(c) = e.path_change(file_spec)? {
            sets.push(c);
        }
    }
    let mut s = if sets.is_empty() {
        spec.clone()
    } else {
        rebuild(file_spec.with_changes(&sets)?)?
    };
    for e in effects.iter().filter(|e| !e.kind.by_path()) {
        e.apply(&mut s)?;
    }
    Ok(s)
}
