//! The contact path: an ADAMS-like contact-collision model of a gear chain on rapier
//! and parry, to cross-check the spring models (seed 001, Li et al., *Dynamic
//! simulation analysis of spur gear space driven system with large inertia load*).
//!
//! A [`ChainSpec`] (TOML) is a torsional chain: motor -> shaft -> stage 1 (pinion,
//! gear) -> shaft -> stage 2 -> ... -> shaft -> load, every member a rapier body on a
//! fixed axis ([`world`]), every shaft an implicit rapier joint-motor spring, every
//! stage two 3D involute gear solids ([`gear_solid`]) whose tooth contacts are found by
//! parry at the current poses (GJK/EPA on the tooth sections, which on parallel axes
//! give the solids' contacts). Each tooth pair in contact carries the IMPACT force of
//! ADAMS (seed 001 Table 1 and Eq. 12):
//!
//! `F = k delta^e + STEP(delta, 0, 0, d_max, c_max) d(delta)/dt`, `F >= 0`,
//!
//! with the penetration `delta` [m], stiffness `k` [N/m^e], exponent `e`, and a damping
//! that rises from 0 at contact to `c_max` [N s/m] at the depth `d_max` [m] by the
//! cubic `STEP(x, 0, 0, d, c) = c h^2 (3 - 2 h)`, `h = x / d`. The force acts along the
//! contact normal at the contact point, on both gears (as torques about their axes).
//! Front and back flanks and every tooth pair are queried separately. In [`run`] the
//! force is explicit, so the step must resolve the contact frequency (0.2-1 us at the
//! seed-001 scale); [`run_implicit`] steps the same chain by the trapezoidal rule with
//! Newton iterations and takes 10x longer steps ([`implicit`]).

pub mod cross_check;
mod from_drivetrain;
pub mod gear_solid;
pub mod implicit;
mod loads;
pub mod spring_model;
pub mod world;

use crate::error::{Error, Result};
use gear_solid::{GearSolid, MeshGeometry};
pub use implicit::{
    run_implicit, IMPLICIT_DEFAULT_DT_S, NEWTON_MAX_ITERATIONS, NEWTON_TOLERANCE_M,
};
use loads::tooth_load;
use serde::Deserialize;
use std::f64::consts::PI;

/// Gap left between the coast flanks by `start_on_coast_flank`, as a fraction of the
/// backlash (0.1 %: 15 nm for seed 001's first stage, against the few nm the tooth
/// polygons' vertices stand outside the involute).
pub const COAST_START_CLEARANCE: f64 = 1e-3;

/// Built-in seed-001 two-stage space drive (the drivetrain file; its meshes carry the
/// tooth geometry and IMPACT law of the contact path).
pub const SEED001_TOML: &str = include_str!("../../models/seed001_space_drive.toml");

pub use crate::parts::impact::{adams_step, ImpactLaw};

/// One gear of a stage.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GearSpec {
    /// Name (used in outputs).
    pub name: String,
    /// Number of teeth.
    pub teeth: u32,
    /// Face width [m].
    pub face_width_m: f64,
    /// Density [kg/m^3] (for the blank's inertia when not given).
    pub density_kg_per_m3: f64,
    /// Polar inertia [kg m^2]; default: a disc of the pitch radius.
    pub inertia_kg_m2: Option<f64>,
}

/// A gear stage: pinion (driver) and gear.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StageSpec {
    /// Name in outputs (`force:<name>`; default `stage<i>`, counted from 1) and in
    /// errors (`meshes.<name>`, the drivetrain file's mesh; else `stages[<i>]`).
    #[serde(default)]
    pub name: Option<String>,
    /// Module [m].
    pub module_m: f64,
    /// Pressure angle [deg].
    #[serde(default = "twenty")]
    pub pressure_angle_deg: f64,
    /// Circular backlash on the pitch circle [m] (the two teeth thinned by half each).
    pub backlash_m: f64,
    /// Contact law of the tooth pairs.
    pub impact: ImpactLaw,
    /// Pinion.
    pub pinion: GearSpec,
    /// Gear.
    pub gear: GearSpec,
    /// Direction of the centre line from pinion to gear [deg].
    #[serde(default)]
    pub centre_line_angle_deg: f64,
    /// Start with the pinion's coast flank touching (the whole backlash, less
    /// [`COAST_START_CLEARANCE`], to cross before the drive flanks meet, as in seed 001's
    /// start-up) instead of centred.
    #[serde(default)]
    pub start_on_coast_flank: bool,
}

fn twenty() -> f64 {
    20.0
}

/// A shaft (torsion spring between coaxial members).
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShaftSpec {
    /// Torsional stiffness [N m/rad].
    pub stiffness_nm_per_rad: f64,
    /// Torsional damping [N m s/rad].
    #[serde(default)]
    pub damping_nm_s_per_rad: f64,
}

/// The drive on the motor.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, tag = "kind", rename_all = "snake_case")]
pub enum DriveSpec {
    /// Constant torque [N m] from t = 0.
    Torque {
        /// Torque [N m].
        torque_nm: f64,
    },
    /// Prescribed speed: ramp from 0 to `speed_rad_s` over `ramp_s`, and optionally a
    /// ramp back to 0 from `brake_at_s` over `ramp_s` (seed 001's
    /// `step(time,0,0,0.01,w) + step(time,35,0,35.01,-w)`, with ADAMS's cubic STEP).
    Speed {
        /// Target speed [rad/s].
        speed_rad_s: f64,
        /// Ramp time [s].
        ramp_s: f64,
        /// Start of braking [s].
        brake_at_s: Option<f64>,
    },
}

/// The load at the end of the chain.
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LoadSpec {
    /// Inertia [kg m^2].
    pub inertia_kg_m2: f64,
    /// Resisting torque [N m] (opposes positive rotation of the load).
    #[serde(default)]
    pub torque_nm: f64,
}

/// A torsional gear chain for the contact path.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ChainSpec {
    /// Case name.
    pub name: String,
    /// Free text (assumptions).
    #[serde(default)]
    pub description: String,
    /// Motor rotor inertia [kg m^2].
    pub motor_inertia_kg_m2: f64,
    /// The drive.
    pub drive: DriveSpec,
    /// Stages, motor side first.
    pub stages: Vec<StageSpec>,
    /// Shafts: motor -> first pinion, each gear -> next pinion, last gear -> load
    /// (`stages + 1` of them).
    pub shafts: Vec<ShaftSpec>,
    /// The load.
    pub load: LoadSpec,
    /// Chords per flank of the tooth solids.
    #[serde(default = "segments")]
    pub flank_segments: usize,
    /// Name of the motor member in outputs (default `motor`).
    #[serde(default = "motor_name")]
    pub motor_name: String,
    /// Name of the load member in outputs (default `load`).
    #[serde(default = "load_name")]
    pub load_name: String,
}

fn motor_name() -> String {
    "motor".into()
}

fn load_name() -> String {
    "load".into()
}

fn segments() -> usize {
    96
}

impl ChainSpec {
    /// Parse TOML; `file` names the source in errors.
    pub fn parse(text: &str, file: &str) -> Result<Self> {
        crate::io::parse_toml(text, file)
    }

    /// Read a chain file.
    pub fn load(path: &std::path::Path) -> Result<Self> {
        crate::io::load_toml(path)
    }

    /// The built-in seed-001 chain: the contact-path reading of the seed-001 drivetrain
    /// file `models/seed001_space_drive.toml` (one file for both paths).
    pub fn seed001() -> Self {
        let spec =
            crate::torsional::TorsionalSpec::parse(SEED001_TOML, "models/seed001_space_drive.toml")
                .expect("built-in seed-001 model parses");
        Self::from_drivetrain(&spec).expect("built-in seed-001 model is a contact chain")
    }
}

/// Member indices: 0 the motor, then pinion and gear of each stage, then the load.
#[derive(Debug, Clone)]
pub struct Chain {
    /// The spec.
    pub spec: ChainSpec,
    /// Member names.
    pub names: Vec<String>,
    /// Member inertias [kg m^2].
    pub inertias_kg_m2: Vec<f64>,
    /// Member positions [m].
    pub positions_m: Vec<[f64; 3]>,
    /// Shafts `(a, b, k, c)`.
    pub springs: Vec<(usize, usize, f64, f64)>,
    /// Mesh geometries, one per stage, with members `(pinion, gear)`.
    pub meshes: Vec<(MeshGeometry, usize, usize, ImpactLaw)>,
}

impl Chain {
    /// Check the spec and lay the chain out: stage s's pinion is coaxial with stage
    /// s-1's gear, every stage in its own axial plane (10 face widths apart).
    pub fn new(spec: &ChainSpec) -> Result<Self> {
        let pos = |v: f64, n: &str| -> Result<()> {
            if v > 0.0 && v.is_finite() {
                Ok(())
            } else {
                Err(Error::param(n, format!("must be positive, got {v}")))
            }
        };
        pos(spec.motor_inertia_kg_m2, "motor_inertia_kg_m2")?;
        pos(spec.load.inertia_kg_m2, "load.inertia_kg_m2")?;
        if spec.stages.is_empty() {
            return Err(Error::param("stages", "at least one stage"));
        }
        if spec.shafts.len() != spec.stages.len() + 1 {
            return Err(Error::param(
                "shafts",
                format!(
                    "need stages + 1 = {} shafts (motor -> pinion 1, gear -> next pinion, last gear -> load), got {}",
                    spec.stages.len() + 1,
                    spec.shafts.len()
                ),
            ));
        }
        for (i, s) in spec.shafts.iter().enumerate() {
            pos(
                s.stiffness_nm_per_rad,
                &format!("shafts[{i}].stiffness_nm_per_rad"),
            )?;
            if !(s.damping_nm_s_per_rad >= 0.0) {
                return Err(Error::param(
                    format!("shafts[{i}].damping_nm_s_per_rad"),
                    "must be >= 0",
                ));
            }
        }
        match &spec.drive {
            DriveSpec::Torque { torque_nm } => {
                if !torque_nm.is_finite() {
                    return Err(Error::param("drive.torque_nm", "must be finite"));
                }
            }
            DriveSpec::Speed {
                speed_rad_s,
                ramp_s,
                ..
            } => {
                if !speed_rad_s.is_finite() {
                    return Err(Error::param("drive.speed_rad_s", "must be finite"));
                }
                pos(*ramp_s, "drive.ramp_s")?;
            }
        }
        let mut names = vec![spec.motor_name.clone()];
        let mut inertias = vec![spec.motor_inertia_kg_m2];
        let mut positions = vec![[0.0, 0.0, -0.01]];
        let mut springs = Vec::new();
        let mut meshes = Vec::new();
        let mut centre = [0.0, 0.0];
        let mut prev = 0usize;
        for (s, st) in spec.stages.iter().enumerate() {
            let what = match &st.name {
                Some(n) => format!("meshes.{n}"),
                None => format!("stages[{s}]"),
            };
            st.impact.validate(&format!("{what}.impact"))?;
            pos(st.module_m, &format!("{what}.module_m"))?;
            if !(st.backlash_m >= 0.0 && st.backlash_m.is_finite()) {
                return Err(Error::param(format!("{what}.backlash_m"), "must be >= 0"));
            }
            let alpha = st.pressure_angle_deg.to_radians();
            let mk = |g: &GearSpec, part: &str| -> Result<(GearSolid, f64)> {
                let p = format!("{what}.{part} ({})", g.name);
                pos(g.face_width_m, &format!("{p}.face_width_m"))?;
                pos(g.density_kg_per_m3, &format!("{p}.density_kg_per_m3"))?;
                let solid = GearSolid::new(
                    g.teeth,
                    st.module_m,
                    alpha,
                    g.face_width_m,
                    0.5 * st.backlash_m,
                    spec.flank_segments,
                )
                .map_err(|e| Error::param(p.clone(), e.to_string()))?;
                let r = solid.pitch_radius_m;
                let j = g
                    .inertia_kg_m2
                    .unwrap_or(0.5 * g.density_kg_per_m3 * PI * r.powi(4) * g.face_width_m);
                pos(j, &format!("{p}.inertia_kg_m2"))?;
                Ok((solid, j))
            };
            let (s1, j1) = mk(&st.pinion, "pinion")?;
            let (s2, j2) = mk(&st.gear, "gear")?;
            let z = s as f64 * 10.0 * st.pinion.face_width_m.max(st.gear.face_width_m);
            let rp1 = s1.pitch_radius_m;
            let mut mesh =
                MeshGeometry::new(s1, s2, centre, st.centre_line_angle_deg.to_radians(), z);
            if st.start_on_coast_flank {
                // turn the pinion back by half the backlash angle, less
                // COAST_START_CLEARANCE of it: the coast flanks all but touch (the
                // polygon vertices sit a few nm outside the involute, see gear_solid)
                // ("back" against the pinion's forward sense: stage s turns it by (-1)^s)
                let forward = if s % 2 == 0 { 1.0 } else { -1.0 };
                mesh.phase_rad[0] -=
                    forward * 0.5 * (1.0 - 2.0 * COAST_START_CLEARANCE) * st.backlash_m / rp1;
            }
            let (ip, ig) = (names.len(), names.len() + 1);
            names.push(st.pinion.name.clone());
            names.push(st.gear.name.clone());
            inertias.push(j1);
            inertias.push(j2);
            positions.push([centre[0], centre[1], z]);
            positions.push([mesh.centres_m[1][0], mesh.centres_m[1][1], z]);
            let sh = spec.shafts[s];
            springs.push((prev, ip, sh.stiffness_nm_per_rad, sh.damping_nm_s_per_rad));
            centre = mesh.centres_m[1];
            prev = ig;
            meshes.push((mesh, ip, ig, st.impact));
        }
        names.push(spec.load_name.clone());
        inertias.push(spec.load.inertia_kg_m2);
        let zl = positions.last().unwrap()[2] + 0.01;
        positions.push([centre[0], centre[1], zl]);
        let sh = spec.shafts[spec.stages.len()];
        springs.push((
            prev,
            names.len() - 1,
            sh.stiffness_nm_per_rad,
            sh.damping_nm_s_per_rad,
        ));
        Ok(Chain {
            spec: spec.clone(),
            names,
            inertias_kg_m2: inertias,
            positions_m: positions,
            springs,
            meshes,
        })
    }

    /// Stage names: the spec's `name`, else `stage<i>` (from 1).
    pub fn stage_names(&self) -> Vec<String> {
        self.spec
            .stages
            .iter()
            .enumerate()
            .map(|(i, s)| s.name.clone().unwrap_or_else(|| format!("stage{}", i + 1)))
            .collect()
    }

    /// Kinematic speed ratio of member `i` to the motor, with signs (external meshes
    /// reverse the sense).
    pub fn speed_ratio(&self, i: usize) -> f64 {
        let mut r = 1.0;
        for (g, _, ig, _) in &self.meshes {
            if i < *ig {
                break;
            }
            r *= -(g.gears[0].teeth as f64) / g.gears[1].teeth as f64;
        }
        r
    }

    /// Drive speed [rad/s] at `t` for a speed drive (ADAMS cubic STEP ramps).
    pub fn drive_speed(&self, t: f64) -> Option<f64> {
        match self.spec.drive {
            DriveSpec::Speed {
                speed_rad_s,
                ramp_s,
                brake_at_s,
            } => {
                let mut w = speed_rad_s * adams_step(t, 0.0, ramp_s);
                if let Some(tb) = brake_at_s {
                    w -= speed_rad_s * adams_step(t, tb, tb + ramp_s);
                }
                Some(w)
            }
            DriveSpec::Torque { .. } => None,
        }
    }
}

/// Settings of a contact-path run.
#[derive(Debug, Clone)]
pub struct RunSettings {
    /// Time step [s].
    pub dt_s: f64,
    /// Duration [s].
    pub duration_s: f64,
    /// Keep every n-th step.
    pub sample_every: usize,
}

/// Per-mesh contact summary of a step.
#[derive(Debug, Clone, Copy, Default)]
pub struct MeshState {
    /// Total normal force of the tooth pairs in contact [N].
    pub force_n: f64,
    /// Tooth pairs in contact.
    pub pairs: usize,
}

/// Output of a run.
#[derive(Debug, Clone)]
pub struct RunResult {
    /// Sample times [s].
    pub t_s: Vec<f64>,
    /// Member speeds [rad/s], `speeds[member][sample]`.
    pub speeds_rad_s: Vec<Vec<f64>>,
    /// Member angles [rad].
    pub angles_rad: Vec<Vec<f64>>,
    /// Per mesh: total tooth force [N] per sample.
    pub mesh_force_n: Vec<Vec<f64>>,
    /// Per mesh: pairs in contact per sample.
    pub mesh_pairs: Vec<Vec<usize>>,
    /// Work done by the drive and load torques [J] (torque drive only; with a speed
    /// drive the motor's work is not known to the path).
    pub input_work_j: f64,
    /// Energy dissipated by the contact damping [J].
    pub contact_dissipation_j: f64,
    /// Energy dissipated by the shaft damping [J].
    pub shaft_dissipation_j: f64,
    /// Energy stored at the end: kinetic + shaft springs + contact [J].
    pub final_energy_j: f64,
    /// Wall time of the stepping [s], and of the contact queries alone [s].
    pub wall_s: f64,
    /// Wall time spent in the contact queries [s].
    pub contact_wall_s: f64,
    /// Steps taken.
    pub steps: usize,
    /// Tooth-pair queries made.
    pub queries: usize,
    /// Tooth-pair queries skipped: pairs whose last query bounded their gap from
    /// below, and which the gears could not have turned shut since.
    pub skipped_queries: usize,
    /// Shafts stepped as rapier joint-motor springs (the others as explicit torques);
    /// all of them on the implicit path.
    pub implicit_shafts: usize,
    /// Implicit path: Newton iterations over the run (0 on the explicit path).
    pub newton_iterations: usize,
    /// Implicit path: steps that kept their last iterate after
    /// [`NEWTON_MAX_ITERATIONS`] (0 on the explicit path).
    pub unconverged_steps: usize,
}

impl RunSettings {
    /// Refuse a step, duration or sampling interval that is not positive and finite.
    pub fn validate(&self) -> Result<()> {
        if !(self.dt_s > 0.0 && self.dt_s.is_finite()) {
            return Err(Error::param("dt_s", "must be positive"));
        }
        if !(self.duration_s > 0.0 && self.duration_s.is_finite()) || self.sample_every == 0 {
            return Err(Error::param(
                "duration_s / sample_every",
                "must be positive",
            ));
        }
        Ok(())
    }
}

impl RunResult {
    /// Append one sample: time [s], speeds [rad/s], angles [rad], mesh states.
    fn sample(&mut self, t: f64, w: &[f64], q: &[f64], states: &[MeshState]) {
        self.t_s.push(t);
        for i in 0..w.len() {
            self.speeds_rad_s[i].push(w[i]);
            self.angles_rad[i].push(q[i]);
        }
        for (m, st) in states.iter().enumerate() {
            self.mesh_force_n[m].push(st.force_n);
            self.mesh_pairs[m].push(st.pairs);
        }
    }

    /// No samples and zero counters yet, with room for the samples of `steps` steps.
    fn empty(chain: &Chain, settings: &RunSettings, steps: usize, implicit_shafts: usize) -> Self {
        let (n, nm) = (chain.names.len(), chain.meshes.len());
        let cap = steps / settings.sample_every + 1;
        RunResult {
            t_s: Vec::with_capacity(cap),
            speeds_rad_s: vec![Vec::with_capacity(cap); n],
            angles_rad: vec![Vec::with_capacity(cap); n],
            mesh_force_n: vec![Vec::with_capacity(cap); nm],
            mesh_pairs: vec![Vec::with_capacity(cap); nm],
            input_work_j: 0.0,
            contact_dissipation_j: 0.0,
            shaft_dissipation_j: 0.0,
            final_energy_j: 0.0,
            wall_s: 0.0,
            contact_wall_s: 0.0,
            steps,
            queries: 0,
            skipped_queries: 0,
            implicit_shafts,
            newton_iterations: 0,
            unconverged_steps: 0,
        }
    }
}

/// Run the chain on the contact path.
pub fn run(
    chain: &Chain,
    settings: &RunSettings,
    mut progress: impl FnMut(f64),
) -> Result<RunResult> {
    settings.validate()?;
    let n = chain.names.len();
    let speed_drive = chain.drive_speed(0.0).is_some();
    let members: Vec<world::Member> = (0..n)
        .map(|i| world::Member {
            inertia_kg_m2: chain.inertias_kg_m2[i],
            position_m: chain.positions_m[i],
            kinematic: i == 0 && speed_drive,
        })
        .collect();
    // shafts: explicit torques where the step resolves the spring's own frequency
    // (omega dt < 0.5 with omega^2 = k (1/J_a + 1/J_b)), rapier joint-motor springs
    // (implicit) where it is too stiff for the step
    let (explicit, implicit): (Vec<_>, Vec<_>) =
        chain.springs.iter().partition(|&&(a, b, k, _)| {
            let w2 = k * (1.0 / chain.inertias_kg_m2[a] + 1.0 / chain.inertias_kg_m2[b]);
            w2.sqrt() * settings.dt_s < 0.5
        });
    let implicit: Vec<(usize, usize, f64, f64)> = implicit.into_iter().copied().collect();
    let explicit: Vec<(usize, usize, f64, f64)> = explicit.into_iter().copied().collect();
    let mut w = world::World::new(&members, &implicit, settings.dt_s);
    let steps = (settings.duration_s / settings.dt_s).round() as usize;
    let nm = chain.meshes.len();
    let mut out = RunResult::empty(chain, settings, steps, implicit.len());
    let (drive_torque, load_torque) = chain.external_torques_nm();
    let start = std::time::Instant::now();
    let mut torques = vec![0.0; n];
    let mut states = vec![MeshState::default(); nm];
    let mut contact_energy = 0.0;
    // the tooth-pair queries' work arrays and warm starts, one set per mesh
    let mut query_work: Vec<gear_solid::QueryWork> =
        (0..nm).map(|_| gear_solid::QueryWork::default()).collect();
    let mut cs = Vec::new();
    for step in 0..=steps {
        let t = step as f64 * settings.dt_s;
        if let Some(ws) = chain.drive_speed(t) {
            w.set_speed(0, ws);
        }
        let theta: Vec<f64> = (0..n).map(|i| w.angle_rad(i)).collect();
        let omega: Vec<f64> = (0..n).map(|i| w.speed_rad_s(i)).collect();
        torques.iter_mut().for_each(|x| *x = 0.0);
        torques[0] = drive_torque;
        torques[n - 1] = load_torque;
        for &(a, b, k, c) in &explicit {
            let t = k * (theta[a] - theta[b]) + c * (omega[a] - omega[b]);
            torques[a] -= t;
            torques[b] += t;
        }
        let tc = std::time::Instant::now();
        contact_energy = 0.0;
        for (m, (geom, ip, ig, law)) in chain.meshes.iter().enumerate() {
            out.queries +=
                geom.contacts_with([theta[*ip], theta[*ig]], &mut query_work[m], &mut cs);
            let mut st = MeshState::default();
            for c in &cs {
                let tl = tooth_load(geom, c, omega[*ip], omega[*ig], law);
                torques[*ip] -= tl.f * tl.ap;
                torques[*ig] += tl.f * tl.ag;
                contact_energy += tl.energy_j;
                st.force_n += tl.f;
                st.pairs += 1;
                // damping power: only the damping part of F does negative work
                out.contact_dissipation_j += (tl.f - tl.elastic) * tl.rate * settings.dt_s;
            }
            states[m] = st;
        }
        out.contact_wall_s += tc.elapsed().as_secs_f64();
        if step % settings.sample_every == 0 {
            out.sample(t, &omega, &theta, &states);
            progress(t / settings.duration_s);
        }
        if step == steps {
            break;
        }
        if omega.iter().any(|x| !x.is_finite()) {
            return Err(Error::Diverged {
                time_s: t,
                step,
                reason: "non-finite speed on the contact path (reduce dt_s)".into(),
            });
        }
        // work of the external torques over the step: torque times the angle the step
        // turned (rapier's symplectic Euler moves by the end-of-step speed)
        w.set_torques(&torques);
        w.step();
        out.input_work_j += drive_torque * (w.angle_rad(0) - theta[0])
            + load_torque * (w.angle_rad(n - 1) - theta[n - 1]);
        for &(a, b, _, c) in &implicit {
            let d0 = omega[a] - omega[b];
            let d1 = w.speed_rad_s(a) - w.speed_rad_s(b);
            out.shaft_dissipation_j += c * 0.25 * (d0 + d1).powi(2) * settings.dt_s;
        }
        for &(a, b, _, c) in &explicit {
            // the damping torque is taken at the start-of-step speeds, and acts over
            // the angle the step turned
            let d0 = omega[a] - omega[b];
            out.shaft_dissipation_j +=
                c * d0 * ((w.angle_rad(a) - theta[a]) - (w.angle_rad(b) - theta[b]));
        }
    }
    out.wall_s = start.elapsed().as_secs_f64();
    out.skipped_queries = query_work.iter().map(|q| q.skipped).sum();
    // stored energy at the end
    let q: Vec<f64> = (0..n).map(|i| w.angle_rad(i)).collect();
    let v: Vec<f64> = (0..n).map(|i| w.speed_rad_s(i)).collect();
    out.final_energy_j = chain.stored_energy_j(&q, &v) + contact_energy;
    Ok(out)
}
