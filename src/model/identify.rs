//! The `[identify]` section of a model file: which measured channels drive the model,
//! which are matched, which equivalent parameters are declared, and the catalogue of
//! effect kinds that the closed loop ([`crate::identify`]) may add.

use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};

/// Kinds of effect.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EffectKind {
    /// Viscous damping to ground at an inertia.
    ViscousDamping,
    /// Coulomb friction to ground at an inertia.
    CoulombFriction,
    /// Backlash of a mesh.
    Backlash,
    /// Mesh stiffness scale.
    MeshStiffness,
    /// Shaft (or support) stiffness scale.
    ShaftStiffness,
    /// An external torque ripple at one frequency on an inertia.
    TorqueRipple,
    /// Run-out of a gear.
    Eccentricity,
    /// A local defect of one tooth of a gear.
    ToothDefect,
    /// A flexible mode the model lacks, hung on an inertia.
    ExtraMode,
    /// Radial stiffness scale of a bearing of the model's `[structure]`
    /// (`[[structure.bearings]]`, located by its name): the path
    /// `structure.bearings.<name>.radial_n_per_m` times the scale. The search places it
    /// at every bearing of a structure.
    BearingStiffness,
    /// A scale on any number of the model file, named by its parameter path
    /// (`structure.bearings.B1_1.radial_n_per_m`,
    /// `structure.materials.steel.youngs_modulus_pa`; [`crate::model::path`]): how a
    /// bearing, housing, FE-body or mesh parameter of a structure is calibrated.
    /// Calibration only (`calibrate`): the search does not guess paths.
    ParameterScale,
}

impl EffectKind {
    /// The kinds considered unless a model names others: every kind the search can
    /// place by itself (all but `parameter_scale`, whose path is the user's to name);
    /// the added mode only where the residual points at one ([`EffectKind::gated`]).
    pub const DEFAULT: [EffectKind; 10] = [
        EffectKind::ViscousDamping,
        EffectKind::CoulombFriction,
        EffectKind::Backlash,
        EffectKind::MeshStiffness,
        EffectKind::ShaftStiffness,
        EffectKind::TorqueRipple,
        EffectKind::Eccentricity,
        EffectKind::ToothDefect,
        EffectKind::ExtraMode,
        EffectKind::BearingStiffness,
    ];

    /// The default catalogue until 2026-12-24: the six kinds recovered on synthetic
    /// data from rest by `tests/identify.rs`, each of whose candidates is cheap.
    pub const CORE: [EffectKind; 6] = [
        EffectKind::ViscousDamping,
        EffectKind::CoulombFriction,
        EffectKind::Backlash,
        EffectKind::MeshStiffness,
        EffectKind::ShaftStiffness,
        EffectKind::TorqueRipple,
    ];

    /// Whether the default catalogue screens this kind only where the residual
    /// points at it: `extra_mode`, screened when a residual line that no rotation or
    /// mesh order explains stands out (a missing mode shifts its neighbours, so the
    /// line sits at or near a natural frequency). Its candidates cost 42 scan
    /// simulations per inertia and round. Named in `kinds`, it is screened always.
    pub fn gated(self) -> bool {
        self == EffectKind::ExtraMode
    }

    /// Every kind.
    pub const ALL: [EffectKind; 11] = [
        EffectKind::ViscousDamping,
        EffectKind::CoulombFriction,
        EffectKind::Backlash,
        EffectKind::MeshStiffness,
        EffectKind::ShaftStiffness,
        EffectKind::TorqueRipple,
        EffectKind::Eccentricity,
        EffectKind::ToothDefect,
        EffectKind::ExtraMode,
        EffectKind::BearingStiffness,
        EffectKind::ParameterScale,
    ];

    /// Whether it changes the model file by a parameter path (read again), not the
    /// typed model: `parameter_scale` and `bearing_stiffness`.
    pub fn by_path(self) -> bool {
        matches!(
            self,
            EffectKind::ParameterScale | EffectKind::BearingStiffness
        )
    }

    /// The name used in model files and reports.
    pub fn name(self) -> &'static str {
        match self {
            EffectKind::ViscousDamping => "viscous_damping",
            EffectKind::CoulombFriction => "coulomb_friction",
            EffectKind::Backlash => "backlash",
            EffectKind::MeshStiffness => "mesh_stiffness",
            EffectKind::ShaftStiffness => "shaft_stiffness",
            EffectKind::TorqueRipple => "torque_ripple",
            EffectKind::Eccentricity => "eccentricity",
            EffectKind::ToothDefect => "tooth_defect",
            EffectKind::ExtraMode => "extra_mode",
            EffectKind::BearingStiffness => "bearing_stiffness",
            EffectKind::ParameterScale => "parameter_scale",
        }
    }

    /// Parse a name (an error lists the kinds).
    pub fn parse(s: &str) -> Result<Self> {
        Self::ALL
            .into_iter()
            .find(|k| k.name() == s)
            .ok_or_else(|| {
                Error::param(
                    format!("effect kind `{s}`"),
                    format!(
                        "unknown (known: {})",
                        Self::ALL.map(|k| k.name()).join(", ")
                    ),
                )
            })
    }

    /// Names of its parameters, with units.
    pub fn parameter_names(self) -> &'static [&'static str] {
        match self {
            EffectKind::ViscousDamping => &["c_nm_s_per_rad"],
            EffectKind::CoulombFriction => &["torque_nm"],
            EffectKind::Backlash => &["backlash_m"],
            EffectKind::MeshStiffness
            | EffectKind::ShaftStiffness
            | EffectKind::BearingStiffness
            | EffectKind::ParameterScale => &["scale"],
            EffectKind::TorqueRipple => &["sin_amplitude_nm", "cos_amplitude_nm", "frequency_hz"],
            EffectKind::Eccentricity => &["sin_amplitude_m", "cos_amplitude_m"],
            EffectKind::ToothDefect => &["stiffness_loss", "entry_angle_rad"],
            EffectKind::ExtraMode => &["inertia_kg_m2", "frequency_hz"],
        }
    }
}

/// The `[identify]` section of a torsional model file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IdentifySpec {
    /// Measured channels applied as torques on inertias.
    pub inputs: Vec<InputSpec>,
    /// Channels to match (simulation column names, present in the data).
    pub outputs: Vec<String>,
    /// Equivalent parameters to calibrate before looking for effects.
    #[serde(default)]
    pub calibrate: Vec<ParameterSpec>,
    /// The last fraction of the record held out (default 0.3), of what the loop sees
    /// (the record without its test window): never fitted, it decides which effects
    /// are accepted.
    #[serde(default = "default_hold_out")]
    pub hold_out_fraction: f64,
    /// The last fraction of the record kept as a test window (default 0, none; below
    /// 0.5): no decision sees it (not the step, the fits, the acceptance tests or the
    /// stop); the report gives the NRMSE of the nominal and the identified model on it
    /// (`test_window`). Another experiment is a stronger test (`gearflex identify
    /// --test-data`).
    #[serde(default)]
    pub test_fraction: f64,
    /// Integration step [s]; a given step is checked by step halving and refused when
    /// it fails ([`crate::identify::step`]). Without it, `step` decides.
    #[serde(default)]
    pub step_s: Option<f64>,
    /// How the step is chosen when `step_s` is not given (default `verified`).
    #[serde(default)]
    pub step: StepPolicy,
    /// Bandwidth of the sensors [Hz]: every simulated output passes the first-order
    /// low-pass `tau y' + y = x`, `tau = 1 / (2 pi f)`, before it is compared with the
    /// data (the measurement chain is part of the model: encoders and torque
    /// transducers filter what they report). Default: none.
    #[serde(default)]
    pub sensor_filter_hz: Option<f64>,
    /// The step-halving check's tolerance, as a fraction of each channel's noise floor
    /// estimated from the data (default 0.3; [`crate::identify::step`]).
    #[serde(default = "default_halving_tolerance")]
    pub halving_tolerance: f64,
    /// Effects added at most (default 3).
    #[serde(default = "default_max_effects")]
    pub max_effects: usize,
    /// Relative reduction of the held-out squared error an effect must bring
    /// (default 0.10; see the module doc).
    #[serde(default = "default_margin")]
    pub min_holdout_improvement: f64,
    /// Effect kinds considered (default [`EffectKind::DEFAULT`]: every kind the search
    /// places, the costly ones where the residual points at them; named here, every
    /// listed kind is screened everywhere).
    #[serde(default)]
    pub kinds: Option<Vec<EffectKind>>,
    /// Residual samples per channel at most (the data are decimated to it for the
    /// fits; default 1000).
    #[serde(default = "default_samples")]
    pub samples_per_channel: usize,
}

fn default_hold_out() -> f64 {
    0.3
}
fn default_halving_tolerance() -> f64 {
    0.3
}
fn default_max_effects() -> usize {
    3
}
fn default_margin() -> f64 {
    0.10
}
fn default_samples() -> usize {
    1000
}
fn one() -> f64 {
    1.0
}

/// How identify chooses its integration step without `step_s`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StepPolicy {
    /// The data's sampling step, checked by step halving: the check's result is
    /// reported (and printed when it fails) but the step is kept (the behaviour before
    /// the check existed).
    Data,
    /// Proposed from the model's natural frequencies and searched by step halving
    /// ([`crate::identify::step`]).
    #[default]
    Verified,
}

/// A measured input: channel `channel` times `scale` applied on `inertia`. A
/// `torque:...` channel is a torque on it [N m]; a `speed:...` channel is a speed it
/// is made to follow [rad/s], by a servo spring-damper to the measured speed and its
/// integral (a `speed_table` drive named `input_<inertia>`): stiffness the larger of
/// `J (2 pi servo_hz)^2` and 100 times the stiffness of the shafts and meshes at the
/// inertia, critical damping on the inertia.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InputSpec {
    /// Column of the data.
    pub channel: String,
    /// Inertia it acts on.
    pub inertia: String,
    /// Factor to N m or rad/s (default 1).
    #[serde(default = "one")]
    pub scale: f64,
    /// Servo frequency of a speed input on its inertia alone [Hz] (default `1 / (pi h)` at the integration
    /// step `h`: `omega h = 2`, where the trapezoidal rule damps the servo's own
    /// motion out in one step).
    #[serde(default)]
    pub servo_hz: Option<f64>,
}

/// An equivalent parameter to calibrate: an effect of the catalogue at a location.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ParameterSpec {
    /// Effect kind (`viscous_damping`, `shaft_stiffness`, ...).
    pub kind: EffectKind,
    /// Element.
    pub location: String,
}
