//! The torsional model file: inertias, shafts, gear pairs and meshes, clutches,
//! friction, planetary sets, drives, loads and the `[identify]` section.

use super::*;
use crate::error::{Error, Result};
use serde::Deserialize;

/// An inertia (disc, rotor, gear).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InertiaSpec {
    /// Name.
    pub name: String,
    /// Polar moment of inertia [kg m^2].
    pub inertia_kg_m2: f64,
    /// Viscous damping to ground [N m s/rad].
    #[serde(default)]
    pub damping_nm_s_per_rad: f64,
    /// Speed at the start of a simulation [rad/s] (projected onto the constraints).
    #[serde(default)]
    pub initial_speed_rad_s: f64,
    /// Angle at the start of a simulation [rad] (default 0; sets where each mesh
    /// starts inside its backlash: a mesh's compression is `r_a theta_a - r_b theta_b`).
    /// A closed clutch or a rigid gear pair then holds the relative angle it starts with.
    #[serde(default)]
    pub initial_angle_rad: f64,
}

/// The reserved name of the fixed end of a shaft to ground (`between = ["ring", "ground"]`).
pub const GROUND: &str = "ground";

/// A shaft or coupling between two inertias, or from an inertia to ground
/// (`between = [a, "ground"]`: a torsional support).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShaftSpec {
    /// Name.
    pub name: String,
    /// The two inertias `[a, b]`.
    pub between: [String; 2],
    /// Torsional stiffness [N m/rad].
    pub stiffness_nm_per_rad: f64,
    /// Torsional damping [N m s/rad].
    #[serde(default)]
    pub damping_nm_s_per_rad: f64,
    /// Speed ratio `omega_b / omega_a` of a geared shaft (default 1).
    #[serde(default = "one")]
    pub ratio: f64,
}

fn one() -> f64 {
    1.0
}

/// A rigid gear pair.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GearPairSpec {
    /// Name.
    pub name: String,
    /// Driving inertia.
    pub driver: String,
    /// Driven inertia.
    pub driven: String,
    /// Speed ratio `omega_driven / omega_driver` [-] (> 0).
    pub ratio: f64,
}

/// A clutch or brake between two inertias (a brake: one of them is fixed to ground by
/// a stiff shaft, or use `ground = true`). Closed, it is the rigid constraint
/// `theta_a = theta_b` (or `theta_a = 0` for a brake to ground); open, it does nothing.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ClutchSpec {
    /// Name.
    pub name: String,
    /// The two inertias it joins (for a brake to ground: `[a, a]` with `ground = true`).
    pub between: [String; 2],
    /// A brake holding `between[0]` to ground.
    #[serde(default)]
    pub ground: bool,
    /// Closed at the start.
    #[serde(default)]
    pub closed: bool,
    /// Slipping (kinetic) torque capacity [N m]: a closing clutch slips at this torque
    /// until the slip speed reaches zero, then sticks while it can hold the torque.
    /// Without it the clutch is rigid: it closes at once, conserving angular momentum.
    #[serde(default)]
    pub kinetic_nm: Option<f64>,
    /// Static (sticking) torque capacity [N m] (default: `kinetic_nm`).
    #[serde(default)]
    pub static_nm: Option<f64>,
    /// Commands: at `at_s` the clutch is told to close or open (simulation only).
    #[serde(default)]
    pub schedule: Vec<ClutchCommand>,
}

/// A clutch command of a simulation.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ClutchCommand {
    /// Time [s].
    pub at_s: f64,
    /// Close (true) or open (false).
    pub closed: bool,
}

/// Coulomb plus viscous friction (seed 003 Eqs. 15-16) on an inertia against ground
/// or between two inertias: while the slip speed `s = omega_a - omega_b` is not zero
/// the torque on `a` is `-kinetic_nm sign(s) - viscous s` (and the opposite on `b`);
/// at `s = 0` the element sticks as long as the torque it must carry stays within
/// `static_nm` (seed 003's saturation `T_c = T_s sat(T_app / T_s)`). Sticking and
/// slipping are hybrid states; the transitions are located as events.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrictionSpec {
    /// Name (output `torque:<name>`).
    pub name: String,
    /// The inertia.
    pub inertia: String,
    /// The other inertia (default: ground).
    #[serde(default)]
    pub other: Option<String>,
    /// Kinetic (Coulomb) torque [N m].
    pub kinetic_nm: f64,
    /// Static torque [N m] (>= kinetic; default kinetic).
    #[serde(default)]
    pub static_nm: Option<f64>,
    /// Viscous coefficient `k_v` [N m s/rad] (seed 003 Eq. 16), acting while slipping.
    #[serde(default)]
    pub viscous_nm_s_per_rad: f64,
}

/// A planetary set with rigid meshes: sun, ring, carrier and planets, tooth counts.
/// Angles of the members are absolute in one common sense (counter-clockwise
/// positive). Willis: `(omega_s - omega_c) z_s = -(omega_r - omega_c) z_r`; each
/// planet spins relative to the carrier by `(omega_p - omega_c) z_p = -(omega_s -
/// omega_c) z_s` with `z_p = (z_r - z_s) / 2`. The planets' orbital inertia
/// (`N m_p r_c^2`) belongs in the carrier's inertia.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlanetarySpec {
    /// Name.
    pub name: String,
    /// Sun, ring and carrier inertias.
    pub sun: String,
    /// Ring.
    pub ring: String,
    /// Carrier.
    pub carrier: String,
    /// Planet inertias (their spin), one per planet; may be empty.
    #[serde(default)]
    pub planets: Vec<String>,
    /// Sun teeth.
    pub sun_teeth: u32,
    /// Ring teeth (internal); `ring_teeth - sun_teeth` must be even (`z_p` an integer).
    pub ring_teeth: u32,
    /// Flexible meshes instead of the rigid Willis constraint (needs the planets).
    #[serde(default)]
    pub mesh: Option<PlanetaryMeshSpec>,
}

/// The flexible meshes of a planetary set: per planet a sun-planet and a ring-planet
/// spring along the line of action. With absolute angles (one common sense) the
/// compressions are
/// `delta_sp = r_bs theta_s + r_bp,s theta_p - (r_bs + r_bp,s) theta_c` and
/// `delta_rp = r_br theta_r - r_bp,r theta_p - (r_br - r_bp,r) theta_c`,
/// with the planet base radii from the tooth ratios (`r_bp,s = r_bs z_p / z_s`,
/// `r_bp,r = r_br z_p / z_r`, so that the two meshes stay kinematically consistent
/// when the pressure angles differ) and `r_bs + r_bp,s = r_c cos alpha_s`,
/// `r_br - r_bp,r = r_c cos alpha_r` (seed 000 Eq. 1's carrier terms). `M`, `C`, `K`
/// are the Hessians of the kinetic, dissipation and potential energies in these
/// coordinates, as in seed 003.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlanetaryMeshSpec {
    /// Sun base radius [m].
    pub sun_base_radius_m: f64,
    /// Ring base radius [m].
    pub ring_base_radius_m: f64,
    /// Sun-planet mesh stiffness [N/m].
    pub sun_planet_stiffness_n_per_m: f64,
    /// Ring-planet mesh stiffness [N/m].
    pub ring_planet_stiffness_n_per_m: f64,
    /// Sun-planet mesh damping [N s/m].
    #[serde(default)]
    pub sun_planet_damping_n_s_per_m: f64,
    /// Ring-planet mesh damping [N s/m].
    #[serde(default)]
    pub ring_planet_damping_n_s_per_m: f64,
    /// Backlash of each mesh along its line of action [m].
    #[serde(default)]
    pub backlash_m: f64,
}

/// A flexible gear mesh between two inertias: a spring along the line of action with
/// backlash (the lumped mesh element of [`crate::train::lumped`]), compressed by
/// `delta = r_a theta_a - r_b theta_b` [m] (senses of rotation not tracked).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MeshSpec {
    /// Name.
    pub name: String,
    /// Driving inertia.
    pub driver: String,
    /// Driven inertia.
    pub driven: String,
    /// Base radius of the driver [m].
    pub driver_base_radius_m: f64,
    /// Base radius of the driven gear [m].
    pub driven_base_radius_m: f64,
    /// Mesh stiffness [N/m].
    pub stiffness_n_per_m: f64,
    /// Mesh damping [N s/m] (acting in contact).
    #[serde(default)]
    pub damping_n_s_per_m: f64,
    /// Backlash along the line of action [m] (drive flank at delta = 0, coast flank at
    /// delta = -b).
    #[serde(default)]
    pub backlash_m: f64,
    /// Mesh efficiency [-] (default 1): the driver feels `F / eta` while power flows
    /// from it to the driven gear and `F eta` when it flows back (seed 000 Eq. 1 puts
    /// `eta` on the input shaft; here it sits on the mesh, and the lost power is
    /// counted as dissipated).
    #[serde(default = "one")]
    pub efficiency: f64,
    /// Driver teeth: with `double_contact_stiffness_n_per_m` and `contact_ratio` the
    /// mesh stiffness is the single/double-contact wave of period one tooth of the
    /// driver (`stiffness_n_per_m` in single contact).
    #[serde(default)]
    pub driver_teeth: Option<u32>,
    /// Stiffness in double contact [N/m].
    #[serde(default)]
    pub double_contact_stiffness_n_per_m: Option<f64>,
    /// Transverse contact ratio [-] (1..2).
    #[serde(default)]
    pub contact_ratio: Option<f64>,
    /// A TVMS table instead: a `ste.json` written by `gearflex ste` (relative to the
    /// model file; positions in mesh cycles of the driver, rows per pinion torque).
    /// Needs `driver_teeth`; `stiffness_n_per_m` is then only a fallback for checks.
    /// The torque row is read at the torque `k(pos, 0) delta r_driver` of the
    /// current compression (one fixed-point pass).
    #[serde(default)]
    pub tvms_table: Option<String>,
    /// Run-out (eccentricity) of the driver: the compression gains
    /// `a sin(theta_driver) + b cos(theta_driver)` [m], `[a, b]`, counted from its
    /// value at the start angle (once per driver revolution; the torque the run-out's
    /// lever adds is left out, second order in `e / r_b`, and so is its rate in the
    /// mesh damping).
    #[serde(default)]
    pub driver_runout_m: [f64; 2],
    /// The same for the driven gear (its angle, its sign: `- a sin(theta_driven) -
    /// b cos(theta_driven)`).
    #[serde(default)]
    pub driven_runout_m: [f64; 2],
    /// Local tooth defects (a cracked, chipped or pitted tooth) on either gear of the
    /// mesh: the mesh stiffness is `k (1 - loss w)` while the defective tooth is in
    /// contact, `w` a window over `contact_ratio` pitches of that gear (one pitch when
    /// the mesh gives no `contact_ratio`) with smooth edges of a tenth of a pitch.
    /// Needs `driver_teeth` (the driven gear's teeth follow from the base radii). The
    /// modal analysis keeps the sound mean stiffness.
    #[serde(default)]
    pub tooth_defects: Vec<ToothDefectSpec>,
    /// The tooth geometry and IMPACT law of the same mesh for the contact path
    /// (`gearflex run FILE --contact rapier|spring`): the rapier path replaces this
    /// mesh's spring by 3D involute tooth solids in contact. Needs `driver_teeth`; the
    /// base radii must be `m z cos(alpha) / 2` of this geometry (checked).
    #[serde(default)]
    pub contact: Option<ToothContactSpec>,
}

/// Tooth geometry and contact law of a mesh for the contact path (seed 001's ADAMS
/// model: standard involute spur teeth, thinned by half the backlash each).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ToothContactSpec {
    /// Module [m].
    pub module_m: f64,
    /// Pressure angle [deg] (default 20).
    #[serde(default = "twenty_deg")]
    pub pressure_angle_deg: f64,
    /// Face width of both gears [m].
    pub face_width_m: f64,
    /// Direction of the centre line from the driver to the driven gear [deg] (a layout
    /// choice; it changes nothing in a chain on fixed axes).
    #[serde(default)]
    pub centre_line_angle_deg: f64,
    /// The IMPACT law of each tooth pair.
    pub impact: crate::parts::impact::ImpactLaw,
}

fn twenty_deg() -> f64 {
    20.0
}

impl MeshSpec {
    /// Teeth of `gear`, one of this mesh's two inertias: `driver_teeth` for the
    /// driver, `driver_teeth r_b,driven / r_b,driver` (rounded) for the driven gear;
    /// None without `driver_teeth` or for another inertia.
    pub fn teeth_of(&self, gear: &str) -> Option<f64> {
        let z = self.driver_teeth? as f64;
        if gear == self.driver {
            Some(z)
        } else if gear == self.driven {
            Some((z * self.driven_base_radius_m / self.driver_base_radius_m).round())
        } else {
            None
        }
    }
}

/// A local tooth defect of one gear of a mesh.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ToothDefectSpec {
    /// The gear (the mesh's driver or driven inertia).
    pub gear: String,
    /// Fraction of the mesh stiffness lost while the tooth is in contact [-], in
    /// [0, 1).
    pub stiffness_loss: f64,
    /// Angle of the gear, counted from its start angle, at which the defective tooth
    /// enters contact [rad].
    pub entry_angle_rad: f64,
}

/// A constant external torque on an inertia.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TorqueSpec {
    /// The inertia.
    pub inertia: String,
    /// Torque [N m].
    pub torque_nm: f64,
}

/// How a simulation starts (`start` in the model file).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Start {
    /// The angles and speeds as written (`initial_angle_rad`, `initial_speed_rad_s`).
    #[default]
    Given,
    /// Static equilibrium with the loads at `t = 0`, at the given speeds.
    Static,
}

/// A torsional model file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TorsionalSpec {
    /// Case name.
    pub name: String,
    /// Inertias.
    pub inertias: Vec<InertiaSpec>,
    /// Shafts and couplings.
    #[serde(default)]
    pub shafts: Vec<ShaftSpec>,
    /// Rigid gear pairs.
    #[serde(default)]
    pub gears: Vec<GearPairSpec>,
    /// Clutches and brakes (they change the topology when they open or close).
    #[serde(default)]
    pub clutches: Vec<ClutchSpec>,
    /// Planetary sets (rigid meshes).
    #[serde(default)]
    pub planetary: Vec<PlanetarySpec>,
    /// Flexible gear meshes with backlash (time integration; the modal analysis takes
    /// them in contact).
    #[serde(default)]
    pub meshes: Vec<MeshSpec>,
    /// Constant torques.
    #[serde(default)]
    pub torques: Vec<TorqueSpec>,
    /// How a simulation starts: from the angles and speeds as written (`"given"`, the
    /// default), or in static equilibrium with the loads at `t = 0` (`"static"`: the
    /// shafts, meshes and servo springs twisted to carry them, PI drives preset; see
    /// `src/torsional/sim/static_start.rs`).
    #[serde(default)]
    pub start: Start,
    /// Time-varying loads (simulation).
    #[serde(default)]
    pub loads: Vec<load::LoadSpec>,
    /// Drives: speed sources, PI speed control, induction machines under DTC.
    #[serde(default)]
    pub drives: Vec<drive::DriveSpec>,
    /// Coulomb and viscous friction elements.
    #[serde(default)]
    pub frictions: Vec<FrictionSpec>,
    /// What `gearflex identify` matches and fits (measured inputs, outputs, the
    /// equivalent parameters to calibrate; [`crate::model::identify::IdentifySpec`]).
    #[serde(default)]
    pub identify: Option<crate::model::identify::IdentifySpec>,
    /// A linear structure whose free DOFs join the inertias (Timoshenko shafts, FE
    /// bodies, bearings, housings, 3D gear pairs; see [`super::structure`]); its DOFs
    /// are named `node.dof` wherever an inertia can be named.
    #[serde(default)]
    pub structure: Option<crate::system::model::ModelFile>,
    /// Condense the structure (Craig-Bampton on the DOFs the elements name), keeping
    /// its fixed-interface modes up to this frequency [Hz]; absent: every DOF kept.
    #[serde(default)]
    pub structure_modes_up_to_hz: Option<f64>,
    /// Directory that relative file names (measured loads) are taken from.
    #[serde(skip)]
    pub base_dir: Option<std::path::PathBuf>,
    /// The file text it was read from and the file's name (for changes by path,
    /// [`Self::with_changes`]).
    #[serde(skip)]
    pub(crate) source: Option<std::sync::Arc<(String, String)>>,
    /// The assembled structure, built on first use (structure once, values many: the
    /// clutch states and the simulation reuse it). Clones share it; change
    /// `structure` only on a fresh spec.
    #[serde(skip)]
    pub(crate) built_structure:
        std::sync::OnceLock<std::sync::Arc<super::structure::StructureBlock>>,
}

impl TorsionalSpec {
    /// Parse TOML; `file` names the source in errors.
    pub fn parse(text: &str, file: &str) -> Result<Self> {
        let mut s: Self = crate::io::parse_toml(text, file)?;
        s.source = Some(std::sync::Arc::new((text.to_string(), file.to_string())));
        Ok(s)
    }

    /// Read and parse a model file; relative file names in it are taken from its
    /// directory.
    pub fn load(path: &std::path::Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::Io {
            path: path.display().to_string(),
            source: e,
        })?;
        let mut s = Self::parse(&text, &path.display().to_string())?;
        s.base_dir = path.parent().map(|p| p.to_path_buf());
        Ok(s)
    }

    /// The model read again from its file text with parameters changed by path
    /// ([`crate::model::path`]); the directory for relative file names is kept. Needs
    /// a spec read by [`Self::parse`] or [`Self::load`] (its text is kept), and
    /// forgets changes made to the typed spec since.
    pub fn with_changes(&self, sets: &[(String, toml::Value)]) -> Result<Self> {
        let Some(src) = &self.source else {
            return Err(Error::param(
                "parameter path",
                "this model was not read from a file text; changes by path need one",
            ));
        };
        let (text, file) = (&src.0, &src.1);
        let changed = crate::model::path::apply(text, sets, file)?;
        let mut s = Self::parse(&changed, &format!("{file} (with changed parameters)"))?;
        s.base_dir = self.base_dir.clone();
        Ok(s)
    }

    /// The value at a parameter path of the model's file text (see
    /// [`crate::model::path::get`]).
    pub fn value_at(&self, path: &str) -> Result<toml::Value> {
        let Some(src) = &self.source else {
            return Err(Error::param(
                path,
                "this model was not read from a file text; paths need one",
            ));
        };
        let doc: toml::Table = src
            .0
            .parse()
            .map_err(|e: toml::de::Error| Error::ModelFile {
                file: src.1.clone(),
                reason: e.to_string(),
            })?;
        crate::model::path::get(&doc, path, &src.1)
    }

    /// [`Self::load`] with parameters changed by path first
    /// ([`crate::model::path`]: `structure.bearings.B1_1.radial_n_per_m`,
    /// `inertias.motor.inertia_kg_m2`); errors in the changed file name it as
    /// `FILE (with --set)`.
    pub fn load_with(path: &std::path::Path, sets: &[(String, toml::Value)]) -> Result<Self> {
        if sets.is_empty() {
            return Self::load(path);
        }
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| Error::Io {
            path: file.clone(),
            source: e,
        })?;
        let text = crate::model::path::apply(&text, sets, &file)?;
        let mut s = Self::parse(&text, &format!("{file} (with --set)"))?;
        s.base_dir = path.parent().map(|p| p.to_path_buf());
        Ok(s)
    }

    /// A file named in the model, relative to the model file's directory.
    pub fn resolve(&self, file: &str) -> std::path::PathBuf {
        match &self.base_dir {
            Some(d) => d.join(file),
            None => std::path::PathBuf::from(file),
        }
    }

    /// The index of inertia `name`, or of the structure DOF labelled `name`
    /// (`node.dof`, after the inertias), or an error naming `by`, the reference.
    pub fn inertia_index(&self, name: &str, by: String) -> Result<usize> {
        if let Some(i) = self.inertias.iter().position(|j| j.name == name) {
            return Ok(i);
        }
        if let Some(b) = self.structure_block()? {
            if let Some(i) = b.index(name) {
                return Ok(i);
            }
            if super::structure::looks_like_dof(name) {
                return Err(Error::param(
                    by,
                    format!("`{name}` is not a free DOF of the structure (unknown node, or fixed by a support)"),
                ));
            }
        }
        Err(Error::UnknownName {
            kind: "inertia",
            name: name.to_string(),
            by,
        })
    }

    /// The assembled `[structure]`, if the model has one (built once, then shared).
    pub fn structure_block(
        &self,
    ) -> Result<Option<std::sync::Arc<super::structure::StructureBlock>>> {
        let Some(st) = &self.structure else {
            return Ok(None);
        };
        if let Some(b) = self.built_structure.get() {
            return Ok(Some(b.clone()));
        }
        // every name an element gives (the interface, if the structure is condensed)
        let mut refs: Vec<&str> = Vec::new();
        for s in &self.shafts {
            refs.extend(s.between.iter().map(|x| x.as_str()));
        }
        for c in &self.clutches {
            refs.extend(c.between.iter().map(|x| x.as_str()));
        }
        for f in &self.frictions {
            refs.push(&f.inertia);
            refs.extend(f.other.as_deref());
        }
        for g in &self.gears {
            refs.extend([g.driver.as_str(), g.driven.as_str()]);
        }
        for m in &self.meshes {
            refs.extend([m.driver.as_str(), m.driven.as_str()]);
        }
        for p in &self.planetary {
            refs.extend([p.sun.as_str(), p.ring.as_str(), p.carrier.as_str()]);
            refs.extend(p.planets.iter().map(|x| x.as_str()));
        }
        refs.extend(self.torques.iter().map(|t| t.inertia.as_str()));
        refs.extend(self.loads.iter().map(|l| l.inertia()));
        refs.extend(self.drives.iter().map(|d| d.inertia()));
        let b = std::sync::Arc::new(super::structure::StructureBlock::build(
            st,
            self.base_dir.as_deref(),
            self.inertias.len(),
            &refs,
            self.structure_modes_up_to_hz,
        )?);
        let _ = self.built_structure.set(b.clone());
        Ok(Some(b))
    }

    /// Initial angle of coordinate `i` [rad]: the inertia's, 0 for a structure DOF.
    pub fn initial_angle_rad(&self, i: usize) -> f64 {
        self.inertias.get(i).map_or(0.0, |j| j.initial_angle_rad)
    }

    /// Initial speed of coordinate `i` [rad/s]: the inertia's, 0 for a structure DOF.
    pub fn initial_speed_rad_s(&self, i: usize) -> f64 {
        self.inertias.get(i).map_or(0.0, |j| j.initial_speed_rad_s)
    }

    /// Number of coordinates: the inertias, then the structure's free DOFs.
    pub fn n_coordinates(&self) -> Result<usize> {
        Ok(self.inertias.len() + self.structure_block()?.map_or(0, |b| b.ndof()))
    }

    /// Names of the coordinates: the inertias, then the structure DOF labels.
    pub fn coordinate_names(&self) -> Result<Vec<String>> {
        let mut v: Vec<String> = self.inertias.iter().map(|j| j.name.clone()).collect();
        if let Some(b) = self.structure_block()? {
            v.extend(b.labels.iter().cloned());
        }
        Ok(v)
    }

    /// The clutches and the friction elements as one list of lockable elements, in
    /// that order, as clutch specs (a friction to ground is a brake). The simulation's
    /// hybrid states are closed/open flags over this list.
    pub fn lockable(&self) -> Vec<ClutchSpec> {
        let mut v = self.clutches.clone();
        for f in &self.frictions {
            v.push(ClutchSpec {
                name: f.name.clone(),
                between: [
                    f.inertia.clone(),
                    f.other.clone().unwrap_or_else(|| f.inertia.clone()),
                ],
                ground: f.other.is_none(),
                closed: false,
                kinetic_nm: Some(f.kinetic_nm),
                static_nm: f.static_nm,
                schedule: vec![],
            });
        }
        v
    }
}
