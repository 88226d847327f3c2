//! The small public API: one handle for every kind of model file, its modes and its
//! run as named columns with units, and summary figures a sweep can tabulate.
//!
//! ```no_run
//! use gearflex::api::{Model, RunOptions};
//! let mut m = Model::builtin("seed001_space_drive")?;
//! m.set("inertias.motor.inertia_kg_m2", 2e-4.into())?;
//! let run = m.run(&RunOptions { duration_s: Some(0.1), ..Default::default() })?;
//! let speed = run.column("speed:motor")?; // [rad/s]
//! # Ok::<(), gearflex::error::Error>(())
//! ```
//!
//! A [`Model`] is the file's text and the name it is known by in errors; what kind of
//! model it is comes from the text ([`ModelKind`]). [`Model::set`] changes a parameter
//! by its path ([`crate::model::path`]) and reads the schema again, so a change the
//! schema refuses leaves the model as it was. Assembly happens in [`Model::modes`] and
//! [`Model::run`]; the Python package and `gearflex sweep` call exactly these.

use crate::error::{Error, Result};
use crate::io::Reporter;
use crate::model::kind::ModelKind;
use crate::system::model::ModelFile;
use crate::torsional::TorsionalSpec;
use std::path::{Path, PathBuf};

mod runs;
pub use runs::ContactPath;

/// The built-in models: the files under `models/`, by their stem.
pub const BUILTIN: [(&str, &str); 14] = [
    ("seed004", include_str!("../../models/seed004.toml")),
    (
        "seed004_fe_thick",
        include_str!("../../models/seed004_fe_thick.toml"),
    ),
    (
        "seed004_fe_thin",
        include_str!("../../models/seed004_fe_thin.toml"),
    ),
    (
        "seed004_housing",
        include_str!("../../models/seed004_housing.toml"),
    ),
    (
        "seed004_pair",
        include_str!("../../models/seed004_pair.toml"),
    ),
    (
        "seed004_pair_tip_relief",
        include_str!("../../models/seed004_pair_tip_relief.toml"),
    ),
    (
        "seed004_pair_fe_gear",
        include_str!("../../models/seed004_pair_fe_gear.toml"),
    ),
    (
        "seed001_space_drive",
        include_str!("../../models/seed001_space_drive.toml"),
    ),
    (
        "seed000_shearer",
        include_str!("../../models/seed000_shearer.toml"),
    ),
    (
        "seed003_two_speed",
        include_str!("../../models/seed003_two_speed.toml"),
    ),
    (
        "parallel_train",
        include_str!("../../models/parallel_train.toml"),
    ),
    (
        "parallel_train_housing",
        include_str!("../../models/parallel_train_housing.toml"),
    ),
    (
        "identify_demo",
        include_str!("../../models/identify_demo.toml"),
    ),
    (
        "mixed_dtc_fe_housing",
        include_str!("../../models/mixed_dtc_fe_housing.toml"),
    ),
];

/// A model file of any kind, ready to be changed by path, analysed and run.
#[derive(Debug, Clone)]
pub struct Model {
    text: String,
    file: String,
    base_dir: Option<PathBuf>,
    kind: ModelKind,
}

/// A set of natural frequencies: of the system, or of one clutch state.
#[derive(Debug, Clone, PartialEq)]
pub struct ModeSet {
    /// What the set is (`system`, `clutches closed: [c1]`).
    pub label: String,
    /// The clutches closed in this state (empty without clutches).
    pub closed: Vec<String>,
    /// Natural frequencies [Hz], lowest first.
    pub frequencies_hz: Vec<f64>,
}

/// A named signal with its unit.
#[derive(Debug, Clone, PartialEq)]
pub struct Column {
    /// `quantity:element` (`speed:motor`, `force:pair1`), or the probe's name.
    pub name: String,
    /// SI unit (`s`, `rad/s`, `N m`, `N`, `m`, `rpm` for the run-up reference speed).
    pub unit: String,
    /// One value per row.
    pub values: Vec<f64>,
}

/// A number that sums a run up (for sweep tables).
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// `df_max`, `max:force:pair1`, `mean_stiffness:50Nm`, ...
    pub name: String,
    /// Its unit (`-` for ratios).
    pub unit: String,
    /// The value.
    pub value: f64,
}

/// What [`Model::run`] produced.
#[derive(Debug, Clone)]
pub struct Run {
    /// The model's name.
    pub model: String,
    /// Its kind.
    pub kind: ModelKind,
    /// The signals; the first is the abscissa (`time` [s], or `position` [mesh
    /// cycles] for a gear pair).
    pub columns: Vec<Column>,
    /// Summary figures, deterministic for a given model and options (no timings).
    pub summary: Vec<Figure>,
    /// Hybrid transitions and commands of a drivetrain run, `(time [s], what)`
    /// (clutches closing, frictions sticking, located events); empty for the others.
    pub events: Vec<(f64, String)>,
    /// Counters and timings of the integrator (steps taken and rejected, contact
    /// queries, Newton iterations, wall time per step): unlike `summary`, they may
    /// differ between machines and runs.
    pub diagnostics: Vec<Figure>,
    /// Wall time of the run [s].
    pub wall_s: f64,
}

impl Run {
    /// The values of column `name`.
    pub fn column(&self, name: &str) -> Result<&[f64]> {
        self.columns
            .iter()
            .find(|c| c.name == name)
            .map(|c| c.values.as_slice())
            .ok_or_else(|| {
                Error::param(
                    name,
                    format!(
                        "no such column in the run of {}; its columns are {}",
                        self.model,
                        self.columns
                            .iter()
                            .map(|c| c.name.as_str())
                            .collect::<Vec<_>>()
                            .join(", ")
                    ),
                )
            })
    }

    /// The value of summary figure `name`.
    pub fn figure(&self, name: &str) -> Result<f64> {
        self.summary
            .iter()
            .find(|f| f.name == name)
            .map(|f| f.value)
            .ok_or_else(|| Error::param(name, format!("no such summary figure for {}", self.model)))
    }

    /// The columns as CSV (`crate::signal::bundle::csv_text`: first column `time`).
    pub fn to_csv(&self) -> String {
        let names: Vec<String> = self.columns[1..].iter().map(|c| c.name.clone()).collect();
        let cols: Vec<Vec<f64>> = self.columns[1..].iter().map(|c| c.values.clone()).collect();
        crate::signal::bundle::csv_text(&self.columns[0].values, &names, &cols)
    }
}

/// Options of [`Model::run`]; `None` takes the default of the model's kind.
#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    /// Drivetrain and train models: simulated time [s] (default 0.2 s). A run-up
    /// model's duration is its `run.duration_s` (set it by path), so giving one here
    /// is an error.
    pub duration_s: Option<f64>,
    /// Drivetrain models: output interval [s] (default 1e-4 s; on the contact path the
    /// nearest multiple of the step, by default every step up to 20 000 samples).
    pub output_step_s: Option<f64>,
    /// Drivetrain models: run the chain of rigid members whose meshes carry `contact`
    /// tables on the contact path or its spring model instead of the hybrid
    /// simulation (columns `time` [s], `speed:<member>` [rad/s], `force:<stage>` [N];
    /// `step_s` is then the path's fixed step).
    pub contact: Option<ContactPath>,
    /// Drivetrain models: the implicit trapezoidal rule with this step [s] instead of
    /// adaptive Dormand-Prince; train models: the Newmark step [s] (default 2e-5 s).
    pub step_s: Option<f64>,
    /// Gear pairs: pinion torques [N m] of the tables (default 50, 100, 250).
    pub torques_nm: Option<Vec<f64>>,
    /// Where progress goes (silent by default).
    pub progress: Reporter,
}

/// The unit of a signal named `quantity:element`, from its quantity (`-` when the
/// quantity is not one gearflex names; [`crate::io::manifest::quantity_unit`]).
pub fn unit_of(name: &str) -> &'static str {
    crate::io::manifest::quantity_unit(name).unwrap_or("-")
}

fn err_io(path: &Path, e: std::io::Error) -> Error {
    Error::Io {
        path: path.display().to_string(),
        source: e,
    }
}

impl Model {
    /// Read a model file; relative file names in it are taken from its directory.
    pub fn load(path: &Path) -> Result<Model> {
        let text = std::fs::read_to_string(path).map_err(|e| err_io(path, e))?;
        Self::from_toml(
            &text,
            &path.display().to_string(),
            path.parent().map(Path::to_path_buf),
        )
    }

    /// A model from its TOML text, named `file` in errors; relative file names are
    /// taken from `base_dir` (the working directory when `None`). The schema is read
    /// once here, so a wrong key is reported now, with its line.
    pub fn from_toml(text: &str, file: &str, base_dir: Option<PathBuf>) -> Result<Model> {
        let kind = ModelKind::of_text(text, file)?;
        let m = Model {
            text: text.to_string(),
            file: file.to_string(),
            base_dir,
            kind,
        };
        m.check()?;
        Ok(m)
    }

    /// `builtin:NAME` for a built-in model, anything else a file path.
    pub fn open(arg: &str) -> Result<Model> {
        match arg.strip_prefix("builtin:") {
            Some(name) => Self::builtin(name),
            None => Self::load(Path::new(arg)),
        }
    }

    /// A built-in model by name (see [`BUILTIN`]; `gearflex::api::builtin_names()`).
    pub fn builtin(name: &str) -> Result<Model> {
        let Some((_, text)) = BUILTIN.iter().find(|(n, _)| *n == name) else {
            return Err(Error::param(
                "builtin model",
                format!(
                    "`{name}`: the built-in models are {}",
                    builtin_names().join(", ")
                ),
            ));
        };
        Self::from_toml(text, &format!("<built-in {name}.toml>"), None)
    }

    /// The kind of model.
    pub fn kind(&self) -> ModelKind {
        self.kind
    }

    /// The model's text as it is now (with every change made by path).
    pub fn text(&self) -> &str {
        &self.text
    }

    /// The name the model is known by in errors (its file).
    pub fn file(&self) -> &str {
        &self.file
    }

    /// Directory for relative file names in the model.
    pub fn base_dir(&self) -> Option<&Path> {
        self.base_dir.as_deref()
    }

    /// The model's `name` key, or its file when it has none.
    pub fn name(&self) -> String {
        self.text
            .parse::<toml::Table>()
            .ok()
            .and_then(|t| t.get("name").and_then(|n| n.as_str()).map(str::to_string))
            .unwrap_or_else(|| self.file.clone())
    }

    /// The value at a parameter path (`structure.bearings.B1_1.radial_n_per_m`).
    pub fn get(&self, path: &str) -> Result<toml::Value> {
        let doc: toml::Table =
            self.text
                .parse()
                .map_err(|e: toml::de::Error| Error::ModelFile {
                    file: self.file.clone(),
                    reason: e.to_string(),
                })?;
        crate::model::path::get(&doc, path, &self.file)
    }

    /// Change the parameter at `path` to `value`. The schema is read again; if it
    /// refuses the change, the error names the path and the model is unchanged.
    pub fn set(&mut self, path: &str, value: toml::Value) -> Result<()> {
        *self = self.with_changes(&[(path.to_string(), value)])?;
        Ok(())
    }

    /// A copy with parameters changed by path (see [`Self::set`]); errors name the
    /// model `FILE (with changes)`.
    pub fn with_changes(&self, sets: &[(String, toml::Value)]) -> Result<Model> {
        self.with_changes_from(sets, "changes")
    }

    /// [`Self::with_changes`], the changes named `source` in errors (`FILE (with
    /// --set)` for the command line's `--set`).
    pub fn with_changes_from(&self, sets: &[(String, toml::Value)], source: &str) -> Result<Model> {
        if sets.is_empty() {
            return Ok(self.clone());
        }
        let text = crate::model::path::apply(&self.text, sets, &self.file)?;
        let tag = format!("(with {source})");
        let file = if self.file.ends_with(&tag) {
            self.file.clone()
        } else {
            format!("{} {tag}", self.file)
        };
        let m = Model {
            text,
            file,
            base_dir: self.base_dir.clone(),
            kind: self.kind,
        };
        m.check()?;
        Ok(m)
    }

    /// Read the schema of the model's kind (no assembly).
    fn check(&self) -> Result<()> {
        match self.kind {
            ModelKind::Runup => self.runup_file().map(|_| ()),
            ModelKind::Drivetrain => self.drivetrain().map(|_| ()),
            ModelKind::Train => crate::train::TrainSpec::parse(&self.text, &self.file).map(|_| ()),
            ModelKind::Pair => {
                crate::tooth::tables::PairFile::parse(&self.text, &self.file).map(|_| ())
            }
        }
    }

    fn runup_file(&self) -> Result<ModelFile> {
        let mut m = ModelFile::parse(&self.text, &self.file)?;
        m.base_dir = self.base_dir.clone();
        Ok(m)
    }

    /// The drivetrain schema of a drivetrain model (for `identify`).
    pub fn drivetrain_spec(&self) -> Result<TorsionalSpec> {
        if self.kind != ModelKind::Drivetrain {
            return Err(Error::param(
                &self.file,
                format!("is {}, not a drivetrain model", self.kind.describe()),
            ));
        }
        self.drivetrain()
    }

    fn drivetrain(&self) -> Result<TorsionalSpec> {
        let mut s = TorsionalSpec::parse(&self.text, &self.file)?;
        s.base_dir = self.base_dir.clone();
        Ok(s)
    }

    /// Natural frequencies: of the assembled run-up system (meshes at their mean
    /// stiffness), of a drivetrain in each clutch state, of a train's complete lumped
    /// model (rigid-body mode first). `count` keeps the lowest. A gear pair has none.
    pub fn modes(&self, count: Option<usize>) -> Result<Vec<ModeSet>> {
        let cut = |mut f: Vec<f64>| {
            if let Some(c) = count {
                f.truncate(c);
            }
            f
        };
        match self.kind {
            ModelKind::Runup => {
                let sys = crate::system::builder::GearSystem::build(&self.runup_file()?)?;
                Ok(vec![ModeSet {
                    label: "system".into(),
                    closed: Vec::new(),
                    frequencies_hz: cut(sys.natural_frequencies_hz()?),
                }])
            }
            ModelKind::Drivetrain => {
                let spec = self.drivetrain()?;
                let states = crate::torsional::TorsionalModel::modes_per_clutch_state(&spec)?;
                let names: Vec<&str> = spec.clutches.iter().map(|c| c.name.as_str()).collect();
                Ok(states
                    .into_iter()
                    .map(|(state, f)| {
                        let closed: Vec<&str> = names
                            .iter()
                            .zip(&state)
                            .filter(|(_, s)| **s)
                            .map(|(n, _)| *n)
                            .collect();
                        ModeSet {
                            label: if names.is_empty() {
                                "system".into()
                            } else {
                                format!("clutches closed: [{}]", closed.join(", "))
                            },
                            closed: closed.iter().map(|c| c.to_string()).collect(),
                            frequencies_hz: cut(f),
                        }
                    })
                    .collect())
            }
            ModelKind::Train => {
                let train = crate::train::Train::new(&crate::train::TrainSpec::parse(
                    &self.text, &self.file,
                )?)?;
                let model = train.complete_model()?;
                Ok(vec![ModeSet {
                    label: "complete lumped model".into(),
                    closed: Vec::new(),
                    frequencies_hz: cut(model.system.natural_frequencies_hz()?),
                }])
            }
            ModelKind::Pair => Err(Error::param(
                &self.file,
                "a gear-pair file holds teeth, not masses: it has no modes; run it for its STE \
                 and mesh-stiffness tables",
            )),
        }
    }

    /// Run the model (see [`RunOptions`] for what each kind takes):
    /// - run-up: the modal Newmark run-up of its `[run]` table; columns `time` [s],
    ///   `speed:reference` [rpm], `force:<mesh>` (net, drive minus coast flank) [N],
    ///   `stiffness:<mesh>` [N/m] and the probes, every `run.csv_every`-th step;
    ///   summary `df_max`, `df_max_rpm`, `separated_fraction`, `max:force:<mesh>`,
    ///   `max_abs:<probe>`;
    /// - drivetrain: the hybrid simulation (`torsional::sim`), its columns
    ///   (`speed:<inertia>`, `torque:<shaft>`, `force:<mesh>`, ...); summary `max:`,
    ///   `min:` and `mean:` of every column but angles, the energy balance
    ///   `energy_input`, `energy_dissipated`, `energy_impact_loss`,
    ///   `energy_stored_change` and `energy_residual` [J]; its `events`; diagnostics
    ///   `steps`, `rejected_steps`, `located_events` and, on the trapezoidal rule,
    ///   `implicit_step_s`;
    /// - drivetrain with `contact`: the chain on the contact path or its spring model;
    ///   columns `time` [s], `speed:<member>` [rad/s], `force:<stage>` [N]; summary
    ///   `max:`/`min:`/`mean:` of the columns and, on the spring model, each stage's
    ///   `single_stiffness:`/`double_stiffness:` [N/m] and `contact_ratio:`;
    ///   diagnostics `steps`, `dt_s`, `us_per_step`, and on the contact path
    ///   `us_per_query`, `queries_per_step`, `skipped_queries_per_step`,
    ///   `implicit_shafts`, `newton_iterations_per_step`, `unconverged_steps`;
    /// - train: the complete lumped model on `gearflex simplify`'s load scenario;
    ///   summary as for a drivetrain;
    /// - gear pair: columns `position` [mesh cycles], `ste:<T>Nm` [m],
    ///   `stiffness:<T>Nm` [N/m]; summary `contact_ratio`, `mean_stiffness:<T>Nm`,
    ///   `ste_ptp:<T>Nm`.
    ///
    /// Every value returned is finite: a run that produces inf or NaN is an error.
    pub fn run(&self, opts: &RunOptions) -> Result<Run> {
        let t0 = std::time::Instant::now();
        let refuse = |what: &str, name: &str| {
            Err(Error::param(
                name,
                format!("not an option for {} ({what})", self.kind.describe()),
            ))
        };
        if opts.contact.is_some() {
            if self.kind != ModelKind::Drivetrain {
                return Err(Error::param(
                    &self.file,
                    format!(
                        "is {}; the contact path runs a drivetrain file whose meshes have \
                         `contact` tables",
                        self.kind.describe()
                    ),
                ));
            }
        }
        let parts = match self.kind {
            ModelKind::Runup => {
                if opts.duration_s.is_some() {
                    return refuse("set `run.duration_s` in the model instead", "duration_s");
                }
                if opts.step_s.is_some() || opts.output_step_s.is_some() {
                    return refuse("set `run.dt_s` and `run.csv_every` instead", "step_s");
                }
                self.run_runup(opts)?
            }
            ModelKind::Drivetrain => match opts.contact {
                Some(path) => self.run_contact(path, opts)?,
                None => self.run_drivetrain(opts)?,
            },
            ModelKind::Train => {
                if opts.output_step_s.is_some() {
                    return refuse("every step is returned", "output_step_s");
                }
                self.run_train(opts)?
            }
            ModelKind::Pair => self.run_pair(opts)?,
        };
        let runs::Parts {
            columns,
            summary,
            events,
            diagnostics,
        } = parts;
        crate::io::ensure_finite(
            &self.file,
            columns
                .iter()
                .map(|c| (c.name.as_str(), c.values.as_slice())),
        )?;
        if let Some(f) = summary.iter().find(|f| !f.value.is_finite()) {
            return Err(Error::param(
                &self.file,
                format!("the run's summary `{}` is not finite", f.name),
            ));
        }
        Ok(Run {
            model: self.name(),
            kind: self.kind,
            columns,
            summary,
            events,
            diagnostics,
            wall_s: t0.elapsed().as_secs_f64(),
        })
    }
}

/// A solid mesh reduced to master nodes ([`reduce_mesh`]).
pub struct Reduction {
    /// DOFs of the full mesh.
    pub mesh_dofs: usize,
    /// The reduced body (dense `stiffness`, `mass`; `dof_labels()`).
    pub body: crate::reduction::ReducedBody,
}

/// Reduce the solid mesh at `path` (`.msh` Gmsh 4.1 ASCII or `.inp`), coordinates in
/// `mesh_unit` (`m` or `mm`), of isotropic `material`, to `masters`
/// (`NAME:rbe2|rbe3:SET[@x,y,z],...`, positions [m]) by `method` (`guyan`, `cb:N`,
/// `cb-eim:N`). `gearflex reduce` and the Python package's `reduce` call this.
pub fn reduce_mesh(
    path: &Path,
    mesh_unit: &str,
    material: &crate::fe::material::Isotropic,
    masters: &str,
    method: &str,
    progress: &Reporter,
) -> Result<Reduction> {
    use crate::reduction::{coupling::parse_masters, reduce, Method};
    let method = Method::from_name(method)?;
    let scale = crate::mesh::unit_scale(mesh_unit, "mesh_unit")?;
    progress.stage(&format!("reading {}", path.display()), 1, "file");
    let mesh = crate::mesh::Mesh::load(path, scale)?;
    let masters = parse_masters(&mesh, masters)?;
    progress.stage(
        &format!(
            "assembling K and M ({} elements, {} DOF)",
            mesh.elements.len(),
            mesh.ndof()
        ),
        1,
        "stage",
    );
    let asm = crate::fe::assembly::SolidAssembly::new(&mesh, material)?;
    let what = match method {
        Method::Guyan => "Guyan: ordering, Cholesky of K_ii, static modes".to_string(),
        Method::CraigBampton(n) => {
            format!("Craig-Bampton: Cholesky of K_ii, static modes, {n} fixed-interface modes")
        }
        Method::CraigBamptonEim(n) => format!(
            "Craig-Bampton: Cholesky of K_ii, static modes, {n} fixed-interface modes by effective interface mass"
        ),
    };
    progress.stage(
        &format!("reducing to {} masters ({what})", masters.len()),
        1,
        "stage",
    );
    let body = reduce(&asm, &mesh, &masters, method)?;
    progress.finish();
    Ok(Reduction {
        mesh_dofs: mesh.ndof(),
        body,
    })
}

/// The names of the built-in models.
pub fn builtin_names() -> Vec<&'static str> {
    BUILTIN.iter().map(|(n, _)| *n).collect()
}

/// A number as a short tag: `50`, `2.5`, `1e+06`.
pub fn short_number(x: f64) -> String {
    if x == x.trunc() && x.abs() < 1e6 {
        format!("{}", x as i64)
    } else {
        format!("{x}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_builtin_model_reads_and_has_the_kind_of_its_file() {
        for (name, _) in BUILTIN {
            let m = Model::builtin(name).unwrap();
            let from_file = ModelKind::of_file(
                &Path::new(env!("CARGO_MANIFEST_DIR"))
                    .join("models")
                    .join(format!("{name}.toml")),
            )
            .unwrap();
            assert_eq!(m.kind(), from_file, "{name}");
        }
        // and every committed model is built in
        let n = std::fs::read_dir(Path::new(env!("CARGO_MANIFEST_DIR")).join("models"))
            .unwrap()
            .filter(|e| {
                e.as_ref()
                    .unwrap()
                    .path()
                    .extension()
                    .and_then(|x| x.to_str())
                    == Some("toml")
            })
            .count();
        assert_eq!(n, BUILTIN.len());
        let e = Model::builtin("nope").unwrap_err().to_string();
        assert!(e.contains("seed004_housing"), "{e}");
    }

    #[test]
    fn a_refused_change_leaves_the_model_as_it_was() {
        let mut m = Model::builtin("seed001_space_drive").unwrap();
        let before = m.text().to_string();
        let e = m
            .set("inertias.motor.inertia_kgm2", 1.0.into())
            .unwrap_err()
            .to_string();
        assert!(e.contains("inertia_kgm2"), "{e}");
        assert_eq!(m.text(), before);
        m.set("inertias.motor.inertia_kg_m2", 2e-4.into()).unwrap();
        assert_eq!(
            m.get("inertias.motor.inertia_kg_m2").unwrap().as_float(),
            Some(2e-4)
        );
        assert!(m.file().ends_with("(with changes)"));
    }
}
