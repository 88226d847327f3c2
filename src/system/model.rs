//! Model files (TOML) and their schema. Unknown keys are rejected; every value is SI
//! and its unit is in its name. See docs/model.md for the full schema and
//! `models/seed004.toml` for a complete example.

use crate::error::Result;
use crate::io::{load_toml, parse_toml};
use serde::Deserialize;
use std::collections::BTreeMap;

/// Top level of a model file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelFile {
    /// Case name, used in outputs and the summary line (may be left out in a
    /// torsional model's `[structure]`).
    #[serde(default)]
    pub name: String,
    /// Free text.
    #[serde(default)]
    pub description: String,
    /// Materials by name.
    pub materials: BTreeMap<String, MaterialSpec>,
    /// Shafts (Timoshenko beams).
    #[serde(default)]
    pub shafts: Vec<ShaftFileSpec>,
    /// Rigid discs lumped at nodes.
    #[serde(default)]
    pub discs: Vec<DiscSpec>,
    /// Solid FE bodies (gear bodies, housings), reduced to master nodes.
    #[serde(default)]
    pub fe_bodies: Vec<FeBodySpec>,
    /// Supports (DOFs fixed to ground).
    #[serde(default)]
    pub supports: Vec<SupportSpec>,
    /// Grounded springs (for example bearing stiffness) on single DOFs.
    #[serde(default)]
    pub springs: Vec<SpringSpec>,
    /// Rigid joints (Eq. 2 of seed 004): slave translations follow the master.
    #[serde(default)]
    pub rigid_joints: Vec<RigidJointSpec>,
    /// Bearings: springs between a shaft node and a housing node (or ground).
    #[serde(default)]
    pub bearings: Vec<crate::system::bearing::BearingSpec>,
    /// Constant external loads.
    #[serde(default)]
    pub loads: Vec<LoadSpec>,
    /// Gear pairs (mesh springs).
    #[serde(default)]
    pub gear_pairs: Vec<GearPairSpec>,
    /// Rayleigh damping.
    #[serde(default)]
    pub damping: DampingSpec,
    /// Run-up settings.
    pub run: Option<RunSpec>,
    /// Output probes.
    #[serde(default)]
    pub probes: Vec<ProbeSpec>,
    /// Report settings.
    #[serde(default)]
    pub report: ReportSpec,
    /// Directory of the model file (relative mesh paths are resolved against it).
    #[serde(skip)]
    pub base_dir: Option<std::path::PathBuf>,
}

/// A solid FE body reduced to master nodes (Guyan or Craig-Bampton) and put
/// into the system as a super-element (seed 004 section 2.1.2).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FeBodySpec {
    /// Body name (Craig-Bampton modal coordinates are labelled `<name>.q<k>`).
    pub name: String,
    /// Mesh: a `.msh` / `.inp` path (relative to the model file), or
    /// `builtin:seed004-gear-thick` / `builtin:seed004-gear-thin` (the generator).
    /// Leave it out when the body is `reduced`.
    #[serde(default)]
    pub mesh: String,
    /// Instead of `mesh`: a folder written by `gearflex reduce` (`K.mtx`, `M.mtx`,
    /// `dofs.json`; relative to the model file), so that a reduction is done once and
    /// reused. Its masters, positions (mesh coordinates [m]) and modal coordinates
    /// come from `dofs.json`; `material`, `method`, `masters` and the generator keys
    /// are then not given (the reduction already holds them).
    pub reduced: Option<String>,
    /// Unit of the mesh coordinates: `m` (default) or `mm`.
    #[serde(default = "default_mesh_unit")]
    pub mesh_unit: String,
    /// Material name (isotropic); not for a `reduced` body.
    #[serde(default)]
    pub material: String,
    /// Where the mesh origin sits in the system [m] (mesh axes = system axes).
    #[serde(default)]
    pub origin_m: [f64; 3],
    /// `guyan` (default), `cb:N` (Craig-Bampton, N lowest fixed-interface modes)
    /// or `cb-eim:N` (N modes chosen by effective interface mass).
    #[serde(default = "default_method")]
    pub method: String,
    /// Built-in meshes: elements around the circumference (default 36).
    pub n_theta: Option<usize>,
    /// Built-in meshes: refinement factor (default 1).
    pub refine: Option<usize>,
    /// `mesh = "builtin:housing"`: the housing parameters (defaults: the seed-004
    /// housing with 20 mm walls, [`crate::mesh::housing::HousingSpec::seed004`]).
    pub housing: Option<crate::mesh::housing::HousingSpec>,
    /// Masters: each becomes a system node with 6 DOFs (a `reduced` body's come
    /// from its `dofs.json`).
    #[serde(default)]
    pub masters: Vec<FeMasterSpec>,
}

/// A master node of an FE body.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FeMasterSpec {
    /// System node name (for example `B2_1`, `O2`).
    pub name: String,
    /// Node set (physical group) of the mesh it is coupled to.
    pub set: String,
    /// `rbe2` (rigid) or `rbe3` (load-distributing).
    pub coupling: String,
    /// Position in mesh coordinates [m]; default: centroid of the (selected) nodes.
    pub position_m: Option<[f64; 3]>,
    /// Only the nodes of `set` inside this angular sector about the mesh's z axis,
    /// for a master where the teeth load the rim (the contact arc) instead of on the
    /// whole circle; default: the whole set.
    pub sector: Option<SectorSpec>,
}

/// An angular sector about the mesh z axis: polar angles `atan2(y, x)` within
/// `half_width_deg` of `centre_deg` [deg] (mesh coordinates).
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SectorSpec {
    /// Centre of the sector [deg] (180 for a gear whose pinion lies on its -x side).
    pub centre_deg: f64,
    /// Half width [deg], in (0, 180].
    pub half_width_deg: f64,
}

fn default_mesh_unit() -> String {
    "m".into()
}

fn default_method() -> String {
    "guyan".into()
}

/// Material.
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialSpec {
    /// E [Pa].
    pub youngs_modulus_pa: f64,
    /// nu [-].
    pub poisson_ratio: f64,
    /// rho [kg/m^3].
    pub density_kg_m3: f64,
}

/// Shaft segment.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SegmentSpec {
    /// Length [m].
    pub length_m: f64,
    /// Outer diameter [m].
    pub outer_diameter_m: f64,
    /// Inner diameter [m] (0 = solid).
    #[serde(default)]
    pub inner_diameter_m: f64,
    /// Material name.
    pub material: String,
}

/// Shaft.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShaftFileSpec {
    /// Name.
    pub name: String,
    /// Axis position in the x-y plane [m].
    #[serde(default)]
    pub axis_xy_m: [f64; 2],
    /// z of the first end [m].
    pub z_start_m: f64,
    /// Largest element length [m].
    pub max_element_length_m: f64,
    /// `timoshenko` (default) or `euler_bernoulli`.
    #[serde(default = "default_shear")]
    pub shear: String,
    /// Segments from `z_start_m` towards +z.
    pub segments: Vec<SegmentSpec>,
    /// Named nodes: name -> absolute z [m].
    #[serde(default)]
    pub nodes: BTreeMap<String, f64>,
}

fn default_shear() -> String {
    "timoshenko".into()
}

/// Rigid disc (gear body as a rigid body) lumped at a node.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DiscSpec {
    /// Node name.
    pub node: String,
    /// Outer radius [m].
    pub outer_radius_m: f64,
    /// Inner radius [m].
    pub inner_radius_m: f64,
    /// Axial width [m].
    pub width_m: f64,
    /// Material name.
    pub material: String,
}

/// Support.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SupportSpec {
    /// Node name.
    pub node: String,
    /// Fixed DOFs: any of `ux uy uz rx ry rz`.
    pub fixed: Vec<String>,
}

/// Grounded spring on one DOF.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpringSpec {
    /// Node name.
    pub node: String,
    /// DOF name.
    pub dof: String,
    /// Stiffness [N/m] on translations, [N m/rad] on rotations.
    pub stiffness: f64,
}

/// Rigid joint.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RigidJointSpec {
    /// Master node.
    pub master: String,
    /// Slave node.
    pub slave: String,
}

/// Load.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LoadSpec {
    /// Node name.
    pub node: String,
    /// DOF name.
    pub dof: String,
    /// Value [N] on translations, [N m] on rotations.
    pub value: f64,
}

/// Mesh stiffness source, tagged by `kind`.
#[derive(Debug, Clone, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum TvmsSpec {
    /// Computed here from the tooth geometry by the potential-energy method (see
    /// [`crate::tooth::ste`]).
    PotentialEnergy {
        /// Pair file with the full tooth geometry (relative to the model file, or
        /// `builtin:seed004_pair`, `builtin:seed004_pair_fe_gear`); default: standard gears (x = 0, h_a* = 1,
        /// h_f* = 1.25, rho* = 0.38, steel) from this pair's teeth, module, angles and
        /// width.
        pair_file: Option<String>,
        /// Pinion torques [N m] of the table's rows.
        torques_nm: Vec<f64>,
        /// Samples per mesh cycle (default 100).
        samples: Option<usize>,
    },
    /// A table written by `gearflex ste`.
    SteJson {
        /// Path of the `ste.json` (relative to the model file).
        file: String,
    },
    /// The ISO 6336 stand-in wave (mean c_gamma_alpha, single/double contact).
    Iso6336Standin {
        /// Samples per mesh cycle (default 200).
        samples: Option<usize>,
    },
    /// A constant stiffness.
    Constant {
        /// k [N/m].
        stiffness_n_per_m: f64,
    },
    /// A stiffness table over position and torque.
    Table {
        /// Mesh positions (fractions of a cycle, 0..1).
        positions: Vec<f64>,
        /// Pinion torques [N m].
        torques_nm: Vec<f64>,
        /// Stiffness [N/m], one row per torque.
        stiffness_n_per_m: Vec<Vec<f64>>,
    },
    /// A static transmission error table, stiffness by seed 004's Eq. 6.
    SteTable {
        /// Mesh positions (fractions of a cycle, 0..1).
        positions: Vec<f64>,
        /// Pinion torques [N m].
        torques_nm: Vec<f64>,
        /// STE along the line of action [m], one row per torque.
        ste_m: Vec<Vec<f64>>,
    },
}

/// Gear pair.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GearPairSpec {
    /// Name.
    pub name: String,
    /// Node of the pinion (driver) gear.
    pub pinion_node: String,
    /// Node of the driven gear.
    pub gear_node: String,
    /// The node that carries the pinion side of the mesh (default `pinion_node`);
    /// the pinion's axis stays that of `pinion_node`.
    pub pinion_contact_node: Option<String>,
    /// The node that carries the gear side of the mesh (default `gear_node`): a
    /// master where the teeth load the gear body, for example an FE master on a
    /// `sector` of the rim around the pitch point, instead of the gear node on the
    /// axis. It must belong to the same body as `gear_node`, whose position gives
    /// the gear's axis; the spring's arm runs from it to the pitch point.
    pub gear_contact_node: Option<String>,
    /// Pinion teeth.
    pub pinion_teeth: u32,
    /// Gear teeth.
    pub gear_teeth: u32,
    /// Normal module [m].
    pub module_m: f64,
    /// Normal pressure angle [deg].
    pub pressure_angle_deg: f64,
    /// Helix angle [deg].
    #[serde(default)]
    pub helix_angle_deg: f64,
    /// Pinion helix right-handed (ignored for spur).
    #[serde(default = "yes")]
    pub right_hand: bool,
    /// Face width [m].
    pub face_width_m: f64,
    /// Pinion sense of rotation about +z: `ccw` or `cw`.
    pub pinion_rotation: crate::system::mesh_spring::Rotation,
    /// Normal backlash [m] (gap that must close before the back flank is loaded).
    pub backlash_m: f64,
    /// Viscous damping along the line of action [N s/m], acting while a flank is in
    /// contact (the one mesh force law, [`crate::parts::gear_mesh`]); default 0, as in
    /// seed 004, whose damping is Rayleigh's. Only the drivetrain engine (a model's
    /// `[structure]`) applies it; the run-up refuses a nonzero value.
    #[serde(default)]
    pub damping_n_s_per_m: f64,
    /// Mesh stiffness.
    pub tvms: TvmsSpec,
}

fn yes() -> bool {
    true
}

/// Rayleigh damping `C = alpha M + beta K` (seed 004, Eq. 7), K the structural stiffness.
#[derive(Debug, Clone, Copy, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct DampingSpec {
    /// alpha [1/s].
    #[serde(default)]
    pub rayleigh_alpha_per_s: f64,
    /// beta [s].
    #[serde(default)]
    pub rayleigh_beta_s: f64,
}

/// Run-up.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunSpec {
    /// Pinion speed of the first pair at t = 0 [rpm].
    pub speed_start_rpm: f64,
    /// Pinion speed at the end [rpm] (constant acceleration).
    pub speed_end_rpm: f64,
    /// Duration [s].
    pub duration_s: f64,
    /// Time step [s].
    pub dt_s: f64,
    /// `average_acceleration` (default), `linear_acceleration`, `hht`, `generalized_alpha`.
    #[serde(default = "default_integrator")]
    pub integrator: String,
    /// HHT alpha in [-1/3, 0] (for `hht`).
    pub hht_alpha: Option<f64>,
    /// Spectral radius at infinity in [0, 1] (for `generalized_alpha`).
    pub rho_infinity: Option<f64>,
    /// Keep modes up to this frequency [Hz]; 0 or absent keeps all (exact).
    #[serde(default)]
    pub modal_cutoff_hz: f64,
    /// Write every n-th step to the CSV (default 5).
    #[serde(default = "default_csv_every")]
    pub csv_every: usize,
}

fn default_integrator() -> String {
    "average_acceleration".into()
}
fn default_csv_every() -> usize {
    5
}

/// Output probe, tagged by `kind`; `name` is its column in the outputs.
#[derive(Debug, Clone, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum ProbeSpec {
    /// A DOF of a node [m or rad].
    Displacement {
        /// Column name.
        name: String,
        /// Node name.
        node: String,
        /// DOF (`ux`, `uy`, `uz`, `rx`, `ry`, `rz`).
        dof: String,
    },
    /// Torque in the shaft element at a node [N m].
    ShaftTorque {
        /// Column name.
        name: String,
        /// Node name.
        node: String,
    },
    /// Displacement of a gear node along the pair's tangent at its pitch radius [m].
    TangentialDisplacement {
        /// Column name.
        name: String,
        /// Node name.
        node: String,
        /// Gear pair.
        pair: String,
    },
    /// Radial reaction of a bearing or a fixed support [N].
    BearingRadialForce {
        /// Column name.
        name: String,
        /// Node name.
        node: String,
    },
}

impl ProbeSpec {
    /// Column name in the outputs.
    pub fn name(&self) -> &str {
        match self {
            Self::Displacement { name, .. }
            | Self::ShaftTorque { name, .. }
            | Self::TangentialDisplacement { name, .. }
            | Self::BearingRadialForce { name, .. } => name,
        }
    }
    /// Node the probe reads.
    pub fn node(&self) -> &str {
        match self {
            Self::Displacement { node, .. }
            | Self::ShaftTorque { node, .. }
            | Self::TangentialDisplacement { node, .. }
            | Self::BearingRadialForce { node, .. } => node,
        }
    }
}

/// Report settings.
#[derive(Debug, Clone, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct ReportSpec {
    /// Probe whose spectrogram is drawn.
    pub spectrogram_probe: Option<String>,
}

impl ModelFile {
    /// Parse TOML text; `file` names the source in errors (line and column included).
    pub fn parse(text: &str, file: &str) -> Result<Self> {
        parse_toml(text, file)
    }

    /// Read and parse a model file.
    pub fn load(path: &std::path::Path) -> Result<Self> {
        let mut m: Self = load_toml(path)?;
        m.base_dir = path.parent().map(|p| p.to_path_buf());
        Ok(m)
    }

    /// Parse `text` (named `file` in errors) with parameters changed by path first
    /// ([`crate::model::path`]).
    pub fn parse_with(text: &str, file: &str, sets: &[(String, toml::Value)]) -> Result<Self> {
        if sets.is_empty() {
            return Self::parse(text, file);
        }
        let text = crate::model::path::apply(text, sets, file)?;
        Self::parse(&text, &format!("{file} (with --set)"))
    }

    /// [`Self::load`] with parameters changed by path first.
    pub fn load_with(path: &std::path::Path, sets: &[(String, toml::Value)]) -> Result<Self> {
        if sets.is_empty() {
            return Self::load(path);
        }
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| crate::error::Error::Io {
            path: file.clone(),
            source: e,
        })?;
        let mut m = Self::parse_with(&text, &file, sets)?;
        m.base_dir = path.parent().map(|p| p.to_path_buf());
        Ok(m)
    }
}

/// Built-in seed-004 model with the driven gear as a Guyan-reduced thick-web FE body.
pub const SEED004_FE_THICK_TOML: &str = include_str!("../../models/seed004_fe_thick.toml");
/// Built-in seed-004 model with the driven gear as a Guyan-reduced thin-web FE body.
pub const SEED004_FE_THIN_TOML: &str = include_str!("../../models/seed004_fe_thin.toml");

/// The mesh-stiffness line of [`SEED004_TOML`] (tests swap it for other kinds).
pub const SEED004_TVMS_LINE: &str = "tvms = { kind = \"potential_energy\", pair_file = \"builtin:seed004_pair\", torques_nm = [50.0, 250.0, 1000.0] }";

/// The mesh-stiffness line of [`SEED004_FE_THICK_TOML`] and [`SEED004_FE_THIN_TOML`]:
/// the pair without the gear's foundation term (`models/seed004_pair_fe_gear.toml`),
/// because the FE body holds the gear's body (tests swap it for other kinds).
pub const SEED004_FE_TVMS_LINE: &str = "tvms = { kind = \"potential_energy\", pair_file = \"builtin:seed004_pair_fe_gear\", torques_nm = [50.0, 250.0, 1000.0] }";

/// The built-in default model: the seed-004 pair (thick web as rigid discs).
pub const SEED004_TOML: &str = include_str!("../../models/seed004.toml");
