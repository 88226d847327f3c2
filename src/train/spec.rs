//! The train file (TOML): motor, shafts with their bearings, gears, meshes, outputs
//! and damping, as read; [`super::Train::new`] checks and assembles it.

use crate::error::Result;
use serde::Deserialize;

/// The built-in three-stage train with two idlers (seed 002's layout, our numbers).
pub const DEFAULT_TRAIN_TOML: &str = include_str!("../../models/parallel_train.toml");

/// Steel density used for gear blanks when their mass is not given [kg/m^3].
pub const STEEL_DENSITY_KG_PER_M3: f64 = 7800.0;

/// Top level of a train file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrainSpec {
    /// Case name.
    pub name: String,
    /// Free text.
    #[serde(default)]
    pub description: String,
    /// The driving motor.
    pub motor: MotorSpec,
    /// Shafts (rigid bodies carrying one or two gears).
    pub shafts: Vec<ShaftSpec>,
    /// Gears.
    pub gears: Vec<GearSpec>,
    /// Gear meshes, each from a driver gear to a driven gear.
    pub meshes: Vec<MeshSpec>,
    /// Output: connecting shaft to the next transmission stage, and the load.
    pub output: OutputSpec,
    /// Damping ratios.
    #[serde(default)]
    pub damping: TrainDamping,
    /// A solid FE housing around the gears, reduced to the bearing holes
    /// ([`super::housing`]); omitted: each shaft's `housing_stiffness_n_per_m` (or a
    /// rigid housing).
    #[serde(default)]
    pub housing: Option<super::housing::TrainHousingSpec>,
}

/// Induction motor, linear torque-speed line `T = T_r (w_s - w) / (w_s - w_r)`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MotorSpec {
    /// Rotor inertia [kg m^2].
    pub inertia_kg_m2: f64,
    /// Synchronous speed [rpm].
    pub synchronous_speed_rpm: f64,
    /// Rated speed [rpm] (below synchronous).
    pub rated_speed_rpm: f64,
    /// Rated torque [N m].
    pub rated_torque_nm: f64,
    /// First shaft of the train, driven by the motor.
    pub shaft: String,
    /// Torsional stiffness of the motor (torque) shaft [N m/rad].
    pub shaft_stiffness_nm_per_rad: f64,
    /// Torsional damping of the motor shaft [N m s/rad].
    #[serde(default)]
    pub shaft_damping_nm_s_per_rad: f64,
}

/// A shaft: rigid in the plane, on two bearings lumped into one support.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShaftSpec {
    /// Name.
    pub name: String,
    /// Inertia of the shaft body besides its gears [kg m^2].
    #[serde(default)]
    pub inertia_kg_m2: f64,
    /// Mass of the shaft body besides its gears [kg].
    #[serde(default)]
    pub mass_kg: f64,
    /// Bearing radial stiffness (both bearings together) [N/m].
    pub bearing_stiffness_n_per_m: f64,
    /// Housing bore stiffness (both bores together) [N/m]; omitted: a rigid housing.
    pub housing_stiffness_n_per_m: Option<f64>,
}

/// A spur gear; its blank is a steel disc of the pitch radius unless mass and inertia
/// are given.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GearSpec {
    /// Name.
    pub name: String,
    /// Shaft carrying the gear.
    pub shaft: String,
    /// Number of teeth.
    pub teeth: u32,
    /// Module [m].
    pub module_m: f64,
    /// Face width [m].
    pub face_width_m: f64,
    /// Pressure angle [deg].
    #[serde(default = "default_pressure_angle")]
    pub pressure_angle_deg: f64,
    /// Mass [kg] (default: steel disc of the pitch radius and face width).
    pub mass_kg: Option<f64>,
    /// Polar inertia [kg m^2] (default: that disc's `m r^2 / 2`).
    pub inertia_kg_m2: Option<f64>,
}

fn default_pressure_angle() -> f64 {
    20.0
}

/// A mesh from a driver gear to a driven gear (power flows driver -> driven).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MeshSpec {
    /// Name.
    pub name: String,
    /// Driving gear.
    pub driver: String,
    /// Driven gear.
    pub driven: String,
    /// Direction of the centre line from the driver's to the driven gear's centre,
    /// from the x axis [deg].
    pub centre_line_angle_deg: f64,
    /// Total backlash along the line of action [m].
    #[serde(default)]
    pub backlash_m: f64,
    /// Mean mesh stiffness [N/m] (a constant); omitted: the potential-energy table of
    /// the two gears' standard spur teeth (steel).
    pub mean_stiffness_n_per_m: Option<f64>,
}

/// Output: the last shaft, the connecting shaft to the next stage and the load inertia.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputSpec {
    /// Output shaft of the train.
    pub shaft: String,
    /// Connecting-shaft torsional stiffness [N m/rad].
    pub connecting_stiffness_nm_per_rad: f64,
    /// Connecting-shaft torsional damping [N m s/rad].
    #[serde(default)]
    pub connecting_damping_nm_s_per_rad: f64,
    /// Load inertia beyond the connecting shaft (next stage, drum) [kg m^2].
    pub load_inertia_kg_m2: f64,
}

/// Damping ratios of meshes and supports.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TrainDamping {
    /// Mesh damping ratio `zeta`: `c = 2 zeta sqrt(kbar m_e)`,
    /// `m_e = 1 / (r_a^2 / J_a + r_b^2 / J_b)` [-].
    pub mesh_ratio: f64,
    /// Support damping ratio: `c = 2 zeta sqrt(k m_shaft)` [-].
    pub support_ratio: f64,
}

impl Default for TrainDamping {
    fn default() -> Self {
        TrainDamping {
            mesh_ratio: 0.05,
            support_ratio: 0.02,
        }
    }
}

impl TrainSpec {
    /// Parse TOML text; `file` names the source in errors.
    pub fn parse(text: &str, file: &str) -> Result<Self> {
        crate::io::parse_toml(text, file)
    }

    /// Read a train file.
    pub fn load(path: &std::path::Path) -> Result<Self> {
        crate::io::load_toml(path)
    }

    /// The built-in train ([`DEFAULT_TRAIN_TOML`]).
    pub fn builtin() -> Self {
        Self::parse(DEFAULT_TRAIN_TOML, "models/parallel_train.toml")
            .expect("the built-in train parses")
    }
}
