//! Torsional model graphs (issue 5, first part): inertias, shafts and couplings,
//! geared shafts and rigid gear pairs, assembled into `M`, `C`, `K` and analysed for
//! natural frequencies and mode shapes. Angles are absolute [rad], one per inertia.
//!
//! - A shaft or coupling between inertias `a` and `b` with stiffness `k` [N m/rad] and
//!   damping `c` [N m s/rad] and speed ratio `r` (default 1: `b` turns `r` times as fast
//!   as `a`, the gear at `a`'s end) stores `k (r theta_a - theta_b)^2 / 2`: its twist is
//!   measured on the `b` side.
//! - A rigid gear pair `driver -> driven` with ratio `n` (the driven turns `n` times as
//!   fast, sense of rotation not tracked, as in torsional practice) is the constraint
//!   `theta_driven = n theta_driver`; constrained inertias are eliminated by the
//!   transformation `theta = T phi`, `M_r = T^T M T`, `K_r = T^T K T` (the same
//!   congruence as seed 004 Eq. 3).
//! - External damping to ground per inertia [N m s/rad].
//!
//! Natural frequencies: `K_r phi = omega^2 M_r phi`.

use crate::error::{Error, Result};
use crate::linalg::{congruence, generalized_eigen, Matrix};
use serde::Deserialize;

pub mod drive;
pub mod equivalent_damping;
pub mod induction;
pub mod load;
pub mod sim;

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

/// A tooth defect on a mesh line (see [`ToothDefectSpec`]).
#[derive(Debug, Clone, PartialEq)]
pub struct ToothDefect {
    /// The gear's inertia index.
    pub inertia: usize,
    /// Its angle at which the defective tooth enters contact [rad] (absolute).
    pub entry_rad: f64,
    /// Angle over which the tooth is in contact [rad].
    pub window_rad: f64,
    /// Width of the smooth edges of the window [rad].
    pub edge_rad: f64,
    /// Stiffness fraction lost [-].
    pub loss: f64,
}

impl ToothDefect {
    /// `1 - loss w(theta)`: the stiffness factor at the gear angle `theta` [rad]; `w`
    /// rises from 0 to 1 over the first edge (cubic smoothstep), holds 1, and falls
    /// over the last edge of the window, once per revolution.
    pub fn factor(&self, theta: f64) -> f64 {
        let phi = (theta - self.entry_rad).rem_euclid(std::f64::consts::TAU);
        if phi >= self.window_rad {
            return 1.0;
        }
        let step = |x: f64| {
            let x = x.clamp(0.0, 1.0);
            x * x * (3.0 - 2.0 * x)
        };
        let w = step(phi / self.edge_rad).min(step((self.window_rad - phi) / self.edge_rad));
        1.0 - self.loss * w
    }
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
    /// Directory that relative file names (measured loads) are taken from.
    #[serde(skip)]
    pub base_dir: Option<std::path::PathBuf>,
}

/// The assembled model.
#[derive(Debug, Clone)]
pub struct TorsionalModel {
    /// Inertia names (the full coordinates).
    pub names: Vec<String>,
    /// Full mass, damping and stiffness matrices (one DOF per inertia).
    pub mass: Matrix,
    /// Damping [N m s/rad].
    pub damping: Matrix,
    /// Stiffness of shafts and couplings [N m/rad] (without the flexible meshes).
    pub stiffness: Matrix,
    /// Stiffness of the flexible meshes in contact [N m/rad] (for the modal analysis;
    /// time integration takes them as nonlinear elements instead).
    pub mesh_stiffness: Matrix,
    /// `theta = T phi`: full from independent coordinates.
    pub transform: Matrix,
    /// For each independent coordinate, the inertia it is (the root of its rigid
    /// group), or with planetary sets the inertia it moves most.
    pub independent: Vec<usize>,
    /// Gradients `g` (over the full angles) of the rigid constraints `g . theta = 0`:
    /// gear pairs, closed clutches and brakes, rigid planetary sets (Willis and planet
    /// spin). `M theta'' = f + sum lambda_j g_j`.
    pub constraints: Vec<Vec<f64>>,
    /// For each lock (clutch, brake, friction element), its row of `constraints` when
    /// closed.
    pub lock_constraint: Vec<Option<usize>>,
}

impl TorsionalSpec {
    /// Parse TOML; `file` names the source in errors.
    pub fn parse(text: &str, file: &str) -> Result<Self> {
        crate::io::parse_toml(text, file)
    }

    /// Read and parse a model file; relative file names in it are taken from its
    /// directory.
    pub fn load(path: &std::path::Path) -> Result<Self> {
        let mut s: Self = crate::io::load_toml(path)?;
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

    /// The index of inertia `name`, or an error naming `by`, the reference.
    pub fn inertia_index(&self, name: &str, by: String) -> Result<usize> {
        self.inertias
            .iter()
            .position(|j| j.name == name)
            .ok_or_else(|| Error::UnknownName {
                kind: "inertia",
                name: name.to_string(),
                by,
            })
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

/// A mesh spring along a line of action over the full angles: compression
/// `delta = sum c_i theta_i` [m], force `F(delta, delta')` with a dead zone of
/// `backlash_m` (seed 003 Eqs. 13-14), stiffness constant or a single/double-contact
/// wave read at `cycles = sum p_i theta_i + phase0` mesh cycles.
#[derive(Debug, Clone)]
pub struct MeshLine {
    /// Name.
    pub name: String,
    /// `d delta / d theta_i` [m/rad].
    pub coeffs: Vec<(usize, f64)>,
    /// Stiffness table (positions in mesh cycles).
    pub table: std::sync::Arc<crate::tooth::tvms::TvmsTable>,
    /// Mesh cycles per radian of each inertia, and the phase [cycles].
    pub phase: (Vec<(usize, f64)>, f64),
    /// Damping in contact [N s/m].
    pub damping_n_s_per_m: f64,
    /// Backlash [m].
    pub backlash_m: f64,
    /// Efficiency and the driver's coefficient index in `coeffs` (1: none).
    pub efficiency: f64,
    /// Mean stiffness [N/m] (modal analysis).
    pub mean_stiffness_n_per_m: f64,
    /// Run-out terms `(inertia, a, b, c_0)`: `a sin theta_i + b cos theta_i - c_0` [m]
    /// added to the compression, `c_0 = a sin theta_0 + b cos theta_0` at the start
    /// angle `theta_0` (so that a run-out does not preload the mesh at the start).
    pub runout: Vec<(usize, f64, f64, f64)>,
    /// Local tooth defects (their stiffness factors multiply the stiffness).
    pub defects: Vec<ToothDefect>,
}

impl MeshLine {
    /// Compression [m] (with the gears' run-out).
    pub fn delta(&self, theta: &[f64]) -> f64 {
        let d: f64 = self.coeffs.iter().map(|&(i, c)| c * theta[i]).sum();
        d + self
            .runout
            .iter()
            .map(|&(i, a, b, c0)| {
                let (sn, cs) = theta[i].sin_cos();
                a * sn + b * cs - c0
            })
            .sum::<f64>()
    }
    /// Compression beyond the dead zone [m]: `delta` on the drive flank (`delta > 0`),
    /// `delta + b` on the coast flank (`delta < -b`), else 0 (seed 003 Eq. 14).
    pub fn penetration(&self, delta: f64) -> f64 {
        crate::parts::gear_mesh::penetration(delta, self.backlash_m).0
    }
    /// Stiffness at the current mesh position [N/m]; a table with torque rows is read
    /// at the driver torque `k(pos, 0) delta r_driver` of the current compression.
    /// Local tooth defects multiply it by their factors ([`ToothDefect::factor`]).
    pub fn stiffness(&self, theta: &[f64]) -> f64 {
        let k = self.sound_stiffness(theta);
        self.defects
            .iter()
            .fold(k, |k, d| k * d.factor(theta[d.inertia]))
    }

    fn sound_stiffness(&self, theta: &[f64]) -> f64 {
        if self.phase.0.is_empty() {
            return self.mean_stiffness_n_per_m;
        }
        let cyc: f64 = self.phase.0.iter().map(|&(i, p)| p * theta[i]).sum::<f64>() + self.phase.1;
        let pos = cyc.rem_euclid(1.0);
        let k0 = self.table.stiffness(pos, 0.0);
        if self.table.torques_nm.len() == 1 {
            return k0;
        }
        let torque = k0 * self.delta(theta).abs() * self.coeffs[0].1.abs();
        self.table.stiffness(pos, torque)
    }
}

/// The flexible meshes of `spec` (gear meshes, then the planetary sets' meshes) over
/// the full angles; `index` finds inertias by name.
fn mesh_lines(
    spec: &TorsionalSpec,
    index: &dyn Fn(&str, String) -> Result<usize>,
) -> Result<Vec<MeshLine>> {
    use crate::tooth::tvms::TvmsTable;
    use std::sync::Arc;
    let mut out = Vec::new();
    for (e, me) in spec.meshes.iter().enumerate() {
        let p = format!("meshes[{e}] ({})", me.name);
        let a = index(&me.driver, format!("{p}.driver"))?;
        let b = index(&me.driven, format!("{p}.driven"))?;
        if a == b {
            return Err(Error::param(p, "driver and driven are the same inertia"));
        }
        for (v, n) in [
            (me.driver_base_radius_m, "driver_base_radius_m"),
            (me.driven_base_radius_m, "driven_base_radius_m"),
            (me.stiffness_n_per_m, "stiffness_n_per_m"),
        ] {
            if !(v > 0.0 && v.is_finite()) {
                return Err(Error::param(
                    format!("{p}.{n}"),
                    format!("must be > 0, got {v}"),
                ));
            }
        }
        if !(me.damping_n_s_per_m >= 0.0 && me.backlash_m >= 0.0) {
            return Err(Error::param(
                p,
                "damping_n_s_per_m and backlash_m must be >= 0",
            ));
        }
        if !(me.efficiency > 0.0 && me.efficiency <= 1.0) {
            return Err(Error::param(format!("{p}.efficiency"), "must be in (0, 1]"));
        }
        let cycles = |z: u32| vec![(a, z as f64 / (2.0 * std::f64::consts::PI))];
        let (table, phase) = if let Some(file) = &me.tvms_table {
            let Some(z) = me.driver_teeth else {
                return Err(Error::param(
                    format!("{p}.tvms_table"),
                    "needs driver_teeth (the table's period is one tooth)",
                ));
            };
            if me.double_contact_stiffness_n_per_m.is_some() || me.contact_ratio.is_some() {
                return Err(Error::param(
                    p,
                    "give either tvms_table or the single/double-contact wave, not both",
                ));
            }
            (
                crate::tooth::tables::read_json(&spec.resolve(file))?,
                (cycles(z), 0.0),
            )
        } else {
            match (me.double_contact_stiffness_n_per_m, me.contact_ratio, me.driver_teeth) {
                (None, None, _) => (TvmsTable::constant(me.stiffness_n_per_m), (vec![], 0.0)),
                (Some(kd), Some(eps), Some(z)) => {
                    if !(kd > 0.0 && kd.is_finite() && (1.0..2.0).contains(&eps) && z >= 6) {
                        return Err(Error::param(
                            p,
                            "the mesh wave needs double_contact_stiffness_n_per_m > 0, 1 <= contact_ratio < 2 and driver_teeth >= 6",
                        ));
                    }
                    (
                        TvmsTable::single_double_wave(me.stiffness_n_per_m, kd, eps, 0.05, 400, me.name.clone()),
                        (cycles(z), 0.0),
                    )
                }
                _ => {
                    return Err(Error::param(
                        p,
                        "a stiffness wave needs all of double_contact_stiffness_n_per_m, contact_ratio and driver_teeth",
                    ))
                }
            }
        };
        if me
            .driver_runout_m
            .iter()
            .chain(&me.driven_runout_m)
            .any(|v| !v.is_finite())
        {
            return Err(Error::param(p, "run-out amplitudes must be finite"));
        }
        let mut defects = Vec::new();
        for (k, d) in me.tooth_defects.iter().enumerate() {
            let pd = format!("{p}.tooth_defects[{k}]");
            let i = if d.gear == me.driver {
                a
            } else if d.gear == me.driven {
                b
            } else {
                return Err(Error::param(
                    format!("{pd}.gear"),
                    format!(
                        "`{}` is neither the driver `{}` nor the driven `{}`",
                        d.gear, me.driver, me.driven
                    ),
                ));
            };
            let Some(z) = me.teeth_of(&d.gear) else {
                return Err(Error::param(
                    pd,
                    "needs the mesh's driver_teeth (a tooth's pitch)",
                ));
            };
            if !((0.0..1.0).contains(&d.stiffness_loss) && d.entry_angle_rad.is_finite()) {
                return Err(Error::param(
                    pd,
                    format!(
                        "stiffness_loss must be in [0, 1) and entry_angle_rad finite, got {} and {}",
                        d.stiffness_loss, d.entry_angle_rad
                    ),
                ));
            }
            let pitch = std::f64::consts::TAU / z.max(1.0);
            defects.push(ToothDefect {
                inertia: i,
                entry_rad: spec.inertias[i].initial_angle_rad + d.entry_angle_rad,
                window_rad: me.contact_ratio.unwrap_or(1.0) * pitch,
                edge_rad: 0.1 * pitch,
                loss: d.stiffness_loss,
            });
        }
        let mean = table.mean_stiffness(0.0);
        out.push(MeshLine {
            name: me.name.clone(),
            coeffs: vec![(a, me.driver_base_radius_m), (b, -me.driven_base_radius_m)],
            table: Arc::new(table),
            phase,
            damping_n_s_per_m: me.damping_n_s_per_m,
            backlash_m: me.backlash_m,
            efficiency: me.efficiency,
            mean_stiffness_n_per_m: mean,
            runout: [(a, me.driver_runout_m, 1.0), (b, me.driven_runout_m, -1.0)]
                .into_iter()
                .filter(|(_, r, _)| r[0] != 0.0 || r[1] != 0.0)
                .map(|(i, r, sg)| {
                    let (a, b) = (sg * r[0], sg * r[1]);
                    let (s0, c0) = spec.inertias[i].initial_angle_rad.sin_cos();
                    (i, a, b, a * s0 + b * c0)
                })
                .collect(),
            defects,
        });
    }
    for (g, pl) in spec.planetary.iter().enumerate() {
        let Some(pm) = &pl.mesh else { continue };
        let p = format!("planetary[{g}] ({}).mesh", pl.name);
        if pl.planets.is_empty() {
            return Err(Error::param(
                p,
                "flexible planetary meshes need the planets listed",
            ));
        }
        for (v, n) in [
            (pm.sun_base_radius_m, "sun_base_radius_m"),
            (pm.ring_base_radius_m, "ring_base_radius_m"),
            (
                pm.sun_planet_stiffness_n_per_m,
                "sun_planet_stiffness_n_per_m",
            ),
            (
                pm.ring_planet_stiffness_n_per_m,
                "ring_planet_stiffness_n_per_m",
            ),
        ] {
            if !(v > 0.0 && v.is_finite()) {
                return Err(Error::param(format!("{p}.{n}"), "must be > 0"));
            }
        }
        if !(pm.sun_planet_damping_n_s_per_m >= 0.0
            && pm.ring_planet_damping_n_s_per_m >= 0.0
            && pm.backlash_m >= 0.0)
        {
            return Err(Error::param(p, "dampings and backlash must be >= 0"));
        }
        let (zs, zr) = (pl.sun_teeth as f64, pl.ring_teeth as f64);
        let zp = 0.5 * (zr - zs);
        let s_ = index(&pl.sun, format!("{p}.sun"))?;
        let r_ = index(&pl.ring, format!("{p}.ring"))?;
        let c_ = index(&pl.carrier, format!("{p}.carrier"))?;
        let (rbs, rbr) = (pm.sun_base_radius_m, pm.ring_base_radius_m);
        let (rps, rpr) = (rbs * zp / zs, rbr * zp / zr);
        let np = pl.planets.len() as f64;
        for (k, planet) in pl.planets.iter().enumerate() {
            let q = index(
                planet,
                format!("{}.planets[{k}]", p.trim_end_matches(".mesh")),
            )?;
            for (flank, coeffs, kk, cc) in [
                (
                    "sp",
                    vec![(s_, rbs), (q, rps), (c_, -(rbs + rps))],
                    pm.sun_planet_stiffness_n_per_m,
                    pm.sun_planet_damping_n_s_per_m,
                ),
                (
                    "rp",
                    vec![(r_, rbr), (q, -rpr), (c_, -(rbr - rpr))],
                    pm.ring_planet_stiffness_n_per_m,
                    pm.ring_planet_damping_n_s_per_m,
                ),
            ] {
                out.push(MeshLine {
                    name: format!("{}.{flank}{}", pl.name, k + 1),
                    coeffs,
                    table: Arc::new(TvmsTable::constant(kk)),
                    phase: (vec![], k as f64 * zs / np),
                    damping_n_s_per_m: cc,
                    backlash_m: pm.backlash_m,
                    efficiency: 1.0,
                    mean_stiffness_n_per_m: kk,
                    runout: vec![],
                    defects: vec![],
                });
            }
        }
    }
    Ok(out)
}

impl TorsionalModel {
    /// Check and assemble: inertias > 0 and named once; shafts between two known,
    /// different inertias with `k > 0`, `c >= 0`, `ratio > 0`; gear pairs with
    /// `ratio > 0` whose loops are consistent (the product of ratios round a loop is 1).
    pub fn new(spec: &TorsionalSpec) -> Result<Self> {
        let closed: Vec<bool> = spec.clutches.iter().map(|c| c.closed).collect();
        Self::in_state(spec, &closed)
    }

    /// Assemble with the clutches in the given states (`closed[i]` for
    /// `spec.clutches[i]`): a closed clutch is a rigid pair of ratio 1, a closed brake
    /// removes its inertia's coordinate.
    pub fn in_state(spec: &TorsionalSpec, closed: &[bool]) -> Result<Self> {
        Self::with_locks(spec, &spec.clutches, closed)
    }

    /// Assemble with `locks` (clutches, brakes, stuck friction elements: see
    /// [`TorsionalSpec::lockable`]) closed where `closed[i]`; `spec.clutches` is ignored.
    pub fn with_locks(spec: &TorsionalSpec, locks: &[ClutchSpec], closed: &[bool]) -> Result<Self> {
        if closed.len() != locks.len() {
            return Err(Error::param(
                "clutch states",
                format!("{} states for {} clutches", closed.len(), locks.len()),
            ));
        }
        let n = spec.inertias.len();
        if n == 0 {
            return Err(Error::param("inertias", "at least one inertia"));
        }
        for (i, j) in spec.inertias.iter().enumerate() {
            let p = format!("inertias[{i}] ({})", j.name);
            if spec.inertias[..i].iter().any(|o| o.name == j.name) {
                return Err(Error::param(p, "duplicate name"));
            }
            if j.name == GROUND {
                return Err(Error::param(
                    p,
                    "`ground` is reserved for shaft ends fixed to ground",
                ));
            }
            if !(j.inertia_kg_m2 > 0.0 && j.inertia_kg_m2.is_finite()) {
                return Err(Error::param(
                    format!("{p}.inertia_kg_m2"),
                    format!("must be > 0, got {}", j.inertia_kg_m2),
                ));
            }
            if !(j.damping_nm_s_per_rad >= 0.0 && j.damping_nm_s_per_rad.is_finite()) {
                return Err(Error::param(
                    format!("{p}.damping_nm_s_per_rad"),
                    "must be >= 0",
                ));
            }
        }
        let index = |name: &str, by: String| spec.inertia_index(name, by);
        let mut mass = Matrix::zeros(n, n);
        let mut damping = Matrix::zeros(n, n);
        let mut stiffness = Matrix::zeros(n, n);
        for (i, j) in spec.inertias.iter().enumerate() {
            mass[(i, i)] = j.inertia_kg_m2;
            damping[(i, i)] += j.damping_nm_s_per_rad;
        }
        for (s, sh) in spec.shafts.iter().enumerate() {
            let p = format!("shafts[{s}] ({})", sh.name);
            let a = index(&sh.between[0], p.clone())?;
            let b = if sh.between[1] == GROUND {
                None
            } else {
                Some(index(&sh.between[1], p.clone())?)
            };
            if Some(a) == b {
                return Err(Error::param(p, "joins an inertia to itself"));
            }
            if !(sh.stiffness_nm_per_rad > 0.0 && sh.stiffness_nm_per_rad.is_finite()) {
                return Err(Error::param(
                    format!("{p}.stiffness_nm_per_rad"),
                    "must be > 0",
                ));
            }
            if !(sh.damping_nm_s_per_rad >= 0.0 && sh.damping_nm_s_per_rad.is_finite()) {
                return Err(Error::param(
                    format!("{p}.damping_nm_s_per_rad"),
                    "must be >= 0",
                ));
            }
            if !(sh.ratio > 0.0 && sh.ratio.is_finite()) {
                return Err(Error::param(format!("{p}.ratio"), "must be > 0"));
            }
            // energy k (r theta_a - theta_b)^2 / 2
            let r = sh.ratio;
            for (m, v) in [
                (&mut stiffness, sh.stiffness_nm_per_rad),
                (&mut damping, sh.damping_nm_s_per_rad),
            ] {
                m[(a, a)] += v * r * r;
                if let Some(b) = b {
                    m[(b, b)] += v;
                    m[(a, b)] -= v * r;
                    m[(b, a)] -= v * r;
                }
            }
        }
        // flexible meshes in contact at their mean stiffness, for the modal analysis:
        // the Hessian of sum k_e delta_e^2 / 2, delta_e = c_e . theta
        let mut mesh_stiffness = Matrix::zeros(n, n);
        for line in mesh_lines(spec, &index)? {
            for &(i, ci) in &line.coeffs {
                for &(j, cj) in &line.coeffs {
                    mesh_stiffness[(i, j)] += line.mean_stiffness_n_per_m * ci * cj;
                }
            }
        }
        // gradients of every rigid constraint (gear pairs, rigid planetary sets, closed
        // locks) over the full angles, for the constraint torques
        let mut constraints: Vec<Vec<f64>> = Vec::new();
        let mut lock_constraint: Vec<Option<usize>> = vec![None; locks.len()];
        // rigid gears: each inertia expressed as ratio x its root's angle
        let mut root: Vec<(usize, f64)> = (0..n).map(|i| (i, 1.0)).collect();
        fn find(root: &mut Vec<(usize, f64)>, i: usize) -> (usize, f64) {
            let (p, f) = root[i];
            if p == i {
                return (i, 1.0);
            }
            let (r, g) = find(root, p);
            root[i] = (r, f * g);
            (r, f * g)
        }
        for (g, gp) in spec.gears.iter().enumerate() {
            let p = format!("gears[{g}] ({})", gp.name);
            let a = index(&gp.driver, format!("{p}.driver"))?;
            let b = index(&gp.driven, format!("{p}.driven"))?;
            if a == b {
                return Err(Error::param(p, "driver and driven are the same inertia"));
            }
            if !(gp.ratio > 0.0 && gp.ratio.is_finite()) {
                return Err(Error::param(format!("{p}.ratio"), "must be > 0"));
            }
            let mut grad = vec![0.0; n];
            grad[a] -= gp.ratio;
            grad[b] += 1.0;
            constraints.push(grad);
            let (ra, fa) = find(&mut root, a); // theta_a = fa theta_ra
            let (rb, fb) = find(&mut root, b); // theta_b = fb theta_rb
            if ra == rb {
                // theta_b must equal ratio theta_a: fb = ratio fa
                if ((fb / (gp.ratio * fa)) - 1.0).abs() > 1e-9 {
                    return Err(Error::param(
                        p,
                        format!(
                            "closes a loop of gear pairs with inconsistent ratios: the loop already \
                             makes `{}` turn {:.6} times as fast as `{}`, this pair says {:.6}",
                            gp.driven,
                            fb / fa,
                            gp.driver,
                            gp.ratio
                        ),
                    ));
                }
                continue;
            }
            // attach rb under ra: theta_rb = (ratio fa / fb) theta_ra
            root[rb] = (ra, gp.ratio * fa / fb);
        }
        // clutches: closed ones join their inertias (ratio 1); closed brakes ground one
        let mut grounded = vec![false; n];
        for (c, cl) in locks.iter().enumerate() {
            let p = if c < spec.clutches.len() {
                format!("clutches[{c}] ({})", cl.name)
            } else {
                format!("frictions[{}] ({})", c - spec.clutches.len(), cl.name)
            };
            let a = index(&cl.between[0], format!("{p}.between"))?;
            let b = index(&cl.between[1], format!("{p}.between"))?;
            if !cl.ground && a == b {
                return Err(Error::param(
                    p,
                    "joins an inertia to itself (a brake needs `ground = true`)",
                ));
            }
            if !closed[c] {
                continue;
            }
            let mut grad = vec![0.0; n];
            grad[a] += 1.0;
            if !cl.ground {
                grad[b] -= 1.0;
            }
            lock_constraint[c] = Some(constraints.len());
            constraints.push(grad);
            if cl.ground {
                grounded[a] = true;
                continue;
            }
            let (ra, fa) = find(&mut root, a);
            let (rb, fb) = find(&mut root, b);
            if ra == rb {
                if ((fb / fa) - 1.0).abs() > 1e-9 {
                    return Err(Error::param(
                        p,
                        format!("closing it locks the train: `{}` already turns {:.6} times as fast as `{}`", cl.between[1], fb / fa, cl.between[0]),
                    ));
                }
                continue;
            }
            root[rb] = (ra, fa / fb);
        }
        let mut ground_root = vec![false; n];
        for i in 0..n {
            if grounded[i] {
                let (r, _) = find(&mut root, i);
                ground_root[r] = true;
            }
        }
        let mut independent = Vec::new();
        let mut col = vec![usize::MAX; n];
        for i in 0..n {
            if find(&mut root, i).0 == i && !ground_root[i] {
                col[i] = independent.len();
                independent.push(i);
            }
        }
        let mut transform = Matrix::zeros(n, independent.len());
        for i in 0..n {
            let (r, f) = find(&mut root, i);
            if col[r] != usize::MAX {
                transform[(i, col[r])] = f;
            }
        }
        // planetary sets: linear constraints C theta = 0 on top of the pairs, solved
        // in the pairs' coordinates: T <- T N with N the null space of C T
        let mut rows: Vec<Vec<f64>> = Vec::new();
        for (g, pl) in spec.planetary.iter().enumerate() {
            let p = format!("planetary[{g}] ({})", pl.name);
            let (zs, zr) = (pl.sun_teeth as f64, pl.ring_teeth as f64);
            let flexible = pl.mesh.is_some();
            if pl.sun_teeth < 6
                || pl.ring_teeth <= pl.sun_teeth + 6
                || (pl.ring_teeth - pl.sun_teeth) % 2 != 0
            {
                return Err(Error::param(
                    p,
                    format!(
                        "needs sun_teeth >= 6 and ring_teeth > sun_teeth + 6 with an even difference (planets of (z_r - z_s)/2 teeth), got {} and {}",
                        pl.sun_teeth, pl.ring_teeth
                    ),
                ));
            }
            let s_ = index(&pl.sun, format!("{p}.sun"))?;
            let r_ = index(&pl.ring, format!("{p}.ring"))?;
            let c_ = index(&pl.carrier, format!("{p}.carrier"))?;
            if s_ == r_ || s_ == c_ || r_ == c_ {
                return Err(Error::param(
                    p,
                    "sun, ring and carrier must be three different inertias",
                ));
            }
            if flexible {
                // the meshes (in `mesh_lines`) carry the kinematics
                continue;
            }
            let mut row = vec![0.0; n];
            row[s_] += zs;
            row[r_] += zr;
            row[c_] -= zs + zr;
            rows.push(row);
            let zp = 0.5 * (zr - zs);
            for (k, planet) in pl.planets.iter().enumerate() {
                let q = index(planet, format!("{p}.planets[{k}]"))?;
                let mut row = vec![0.0; n];
                row[q] += zp;
                row[s_] += zs;
                row[c_] -= zp + zs;
                rows.push(row);
            }
        }
        constraints.extend(rows.iter().cloned());
        let mut independent = independent;
        let mut transform = transform;
        if !rows.is_empty() {
            let m = transform.ncols();
            // C T, then its null space from the eigenvectors of (C T)^T (C T)
            let ct = Matrix::from_fn(rows.len(), m, |i, j| {
                (0..n).map(|k| rows[i][k] * transform[(k, j)]).sum()
            });
            let gram = ct.transpose() * &ct;
            let evd = gram
                .self_adjoint_eigen(faer::Side::Lower)
                .map_err(|e| Error::Numerical(format!("planetary constraints: {e:?}")))?;
            let lam = evd.S();
            let top = (0..m)
                .map(|i| lam[i].abs())
                .fold(0.0f64, f64::max)
                .max(1e-300);
            let keep: Vec<usize> = (0..m).filter(|&i| lam[i].abs() <= 1e-12 * top).collect();
            let u = evd.U();
            let null = Matrix::from_fn(m, keep.len(), |i, j| u[(i, keep[j])]);
            transform = &transform * &null;
            // the coordinates are now combinations; report the first inertia each moves most
            independent = (0..transform.ncols())
                .map(|j| {
                    (0..n)
                        .max_by(|&a, &b| {
                            transform[(a, j)].abs().total_cmp(&transform[(b, j)].abs())
                        })
                        .unwrap()
                })
                .collect();
        }
        Ok(TorsionalModel {
            names: spec.inertias.iter().map(|j| j.name.clone()).collect(),
            mass,
            damping,
            stiffness,
            mesh_stiffness,
            transform,
            independent,
            constraints,
            lock_constraint,
        })
    }

    /// Velocities [rad/s] just after a topology change to `self` from full velocities
    /// `v` of another state: the M-orthogonal projection onto the new coordinates,
    /// `phi' = (T^T M T)^-1 T^T M v`, which keeps the generalised momentum `T^T M v`
    /// (a closing clutch conserves angular momentum and loses the kinetic energy of
    /// the relative motion; a closing brake takes its member's momentum to ground).
    pub fn project_velocities(&self, v: &[f64]) -> Vec<f64> {
        let (m, _, _) = self.reduced();
        let mv = crate::linalg::matvec(&self.mass, v);
        let rhs = crate::linalg::matvec_t(&self.transform, &mv);
        let phi = crate::linalg::lu_solve(&m, &rhs);
        crate::linalg::matvec(&self.transform, &phi)
    }

    /// Natural frequencies [Hz] in every combination of clutch states, as
    /// `(states, frequencies)` (at most 10 clutches: 1024 states).
    pub fn modes_per_clutch_state(spec: &TorsionalSpec) -> Result<Vec<(Vec<bool>, Vec<f64>)>> {
        let nc = spec.clutches.len();
        if nc > 10 {
            return Err(Error::param(
                "clutches",
                "more than 10 clutches: list the states you need",
            ));
        }
        // the spec itself must be sound (all clutches open); afterwards the only
        // failure a state can have is a clutch that locks the train
        Self::in_state(spec, &vec![false; nc])?;
        let mut out = Vec::new();
        for bits in 0..(1usize << nc) {
            let state: Vec<bool> = (0..nc).map(|i| bits >> i & 1 == 1).collect();
            match Self::in_state(spec, &state) {
                Ok(m) => out.push((state, m.modes()?.0)),
                // a state that locks the train has no modes; say so by an empty list
                Err(Error::Parameter { .. }) => out.push((state, vec![])),
                Err(e) => return Err(e),
            }
        }
        Ok(out)
    }

    /// The model as a lumped system in the independent coordinates, with the flexible
    /// meshes of `spec` as dead-zone mesh elements and its constant torques, for time
    /// integration ([`crate::train::lumped::LumpedSystem::integrate`]); full angles are
    /// `T q`.
    pub fn lumped_system(
        &self,
        spec: &TorsionalSpec,
    ) -> Result<crate::train::lumped::LumpedSystem> {
        use crate::train::lumped::{CompliancePart, LumpedSystem, MeshElement};
        let index = |name: &str, by: String| spec.inertia_index(name, by);
        if !(spec.loads.is_empty() && spec.drives.is_empty() && spec.frictions.is_empty())
            || spec
                .clutches
                .iter()
                .any(|c| c.kinetic_nm.is_some() || !c.schedule.is_empty())
        {
            return Err(Error::param(
                "lumped_system",
                "loads, drives, friction and clutch schedules need the hybrid simulation (torsional::sim::simulate)",
            ));
        }
        let (m, c, k) = self.reduced();
        let nr = m.nrows();
        let mut meshes = Vec::new();
        for line in mesh_lines(spec, &index)? {
            if !line.phase.0.is_empty() || line.efficiency < 1.0 {
                return Err(Error::param(
                    format!("meshes ({})", line.name),
                    "a stiffness wave or an efficiency needs the hybrid simulation (torsional::sim::simulate)",
                ));
            }
            // delta = c . theta = (c . T) q
            let coeffs: Vec<(usize, f64)> = (0..nr)
                .map(|j| {
                    (
                        j,
                        line.coeffs
                            .iter()
                            .map(|&(i, ci)| ci * self.transform[(i, j)])
                            .sum::<f64>(),
                    )
                })
                .filter(|(_, v)| *v != 0.0)
                .collect();
            meshes.push(MeshElement {
                name: line.name.clone(),
                coeffs,
                parts: vec![CompliancePart {
                    table: line.table.clone(),
                    weight: 1.0,
                    phase_dof: 0,
                    cycles_per_rad: 0.0,
                    base_radius_m: line.coeffs[0].1.abs(),
                }],
                backlash_m: line.backlash_m,
                damping_n_s_per_m: line.damping_n_s_per_m,
            });
        }
        let mut f = vec![0.0; self.names.len()];
        for (t, tq) in spec.torques.iter().enumerate() {
            let i = index(&tq.inertia, format!("torques[{t}]"))?;
            if !tq.torque_nm.is_finite() {
                return Err(Error::param(
                    format!("torques[{t}].torque_nm"),
                    "must be finite",
                ));
            }
            f[i] += tq.torque_nm;
        }
        Ok(LumpedSystem {
            dof_names: (0..nr)
                .map(|j| format!("{}.phi", self.names[self.independent[j]]))
                .collect(),
            mass: m,
            damping: c,
            stiffness: k,
            meshes,
            constant_load: crate::linalg::matvec_t(&self.transform, &f),
            loads: vec![],
        })
    }

    /// Reduced matrices `(M_r, C_r, K_r)` in the independent coordinates.
    pub fn reduced(&self) -> (Matrix, Matrix, Matrix) {
        (
            congruence(&self.transform, &self.mass),
            congruence(&self.transform, &self.damping),
            congruence(&self.transform, &self.stiffness),
        )
    }

    /// Undamped natural frequencies [Hz], ascending (rigid-body modes ~0), with the
    /// flexible meshes in contact, and the mode shapes in the full coordinates (one column per mode, mass-normalised).
    pub fn modes(&self) -> Result<(Vec<f64>, Matrix)> {
        let (m, _, k) = self.reduced();
        let k = k + congruence(&self.transform, &self.mesh_stiffness);
        let basis = generalized_eigen(&k, &m)?;
        let shapes = &self.transform * &basis.shapes;
        Ok((basis.frequencies_hz(), shapes))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::TAU;

    fn pair(mesh_extra: &str) -> TorsionalSpec {
        TorsionalSpec::parse(
            &format!(
                r#"
name = "defect"
inertias = [{{ name = "p", inertia_kg_m2 = 0.002, initial_angle_rad = 0.3 }}, {{ name = "w", inertia_kg_m2 = 0.02 }}]
meshes = [{{ name = "m", driver = "p", driven = "w", driver_base_radius_m = 0.02,
            driven_base_radius_m = 0.05, stiffness_n_per_m = 2.0e7{mesh_extra} }}]
"#
            ),
            "defect.toml",
        )
        .unwrap()
    }

    fn lines(spec: &TorsionalSpec) -> Result<Vec<MeshLine>> {
        mesh_lines(spec, &|name: &str, by: String| spec.inertia_index(name, by))
    }

    #[test]
    fn a_tooth_defect_softens_its_window_once_per_revolution() {
        // wheel of 50 teeth (20 x 0.05 / 0.02), contact ratio 1.6: the window is 1.6
        // pitches from the entry angle, its edges a tenth of a pitch; the mean factor
        // over a revolution is 1 - loss (window - edge) / 2 pi (each smoothstep edge
        // integrates to half its width)
        let spec = pair(
            ", driver_teeth = 20, double_contact_stiffness_n_per_m = 2.0e7, contact_ratio = 1.6, tooth_defects = [{ gear = \"w\", stiffness_loss = 0.3, entry_angle_rad = 2.0 }]",
        );
        let ml = &lines(&spec).unwrap()[0];
        let pitch = TAU / 50.0;
        let k = |tw: f64| ml.stiffness(&[0.3, tw]);
        assert!((k(2.0 + 0.8 * pitch) / 2.0e7 - 0.7).abs() < 1e-12);
        assert!((k(2.0 + 0.8 * pitch + TAU) / 2.0e7 - 0.7).abs() < 1e-12);
        assert_eq!(k(2.0 - 1e-9), 2.0e7);
        assert_eq!(k(2.0 + 1.6 * pitch + 1e-9), 2.0e7);
        let n = 200_000;
        let mean: f64 = (0..n)
            .map(|i| k(TAU * (i as f64 + 0.5) / n as f64))
            .sum::<f64>()
            / n as f64;
        let exact = 1.0 - 0.3 * (1.5 * pitch) / TAU;
        assert!((mean / 2.0e7 - exact).abs() < 1e-9, "{mean} vs {exact}");
        // the driver's entry angle counts from its start angle (0.3 rad)
        let spec = pair(
            ", driver_teeth = 20, tooth_defects = [{ gear = \"p\", stiffness_loss = 0.5, entry_angle_rad = 1.0 }]",
        );
        let ml = &lines(&spec).unwrap()[0];
        let half = 0.5 * TAU / 20.0;
        assert!((ml.stiffness(&[1.3 + half, 0.0]) / 2.0e7 - 0.5).abs() < 1e-12);
        assert_eq!(ml.stiffness(&[1.0 + half, 0.0]), 2.0e7);
    }

    #[test]
    fn a_tooth_defect_without_teeth_or_on_another_gear_is_named() {
        for (extra, expected) in [
            (
                ", tooth_defects = [{ gear = \"p\", stiffness_loss = 0.5, entry_angle_rad = 1.0 }]",
                ["tooth_defects[0]", "driver_teeth"],
            ),
            (
                ", driver_teeth = 20, tooth_defects = [{ gear = \"x\", stiffness_loss = 0.5, entry_angle_rad = 1.0 }]",
                ["tooth_defects[0].gear", "`x`"],
            ),
            (
                ", driver_teeth = 20, tooth_defects = [{ gear = \"p\", stiffness_loss = 1.5, entry_angle_rad = 1.0 }]",
                ["tooth_defects[0]", "stiffness_loss"],
            ),
        ] {
            let e = lines(&pair(extra)).unwrap_err().to_string();
            assert!(expected.iter().all(|x| e.contains(x)), "{e}");
        }
    }
}
