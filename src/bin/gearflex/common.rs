//! Pieces shared by the subcommands: solid-mesh options, the model loader, spinners.

pub use gearflex::model::kind::ModelKind;
use gearflex::system::model::{ModelFile, SEED004_TOML};
use std::path::PathBuf;

/// Solid-mesh options (unit and material) of `modes` and `reduce`.
#[derive(clap::Args, Clone)]
pub struct SolidArgs {
    /// Unit of the mesh coordinates: m or mm.
    #[arg(long, default_value = "m")]
    pub mesh_unit: String,
    /// Young's modulus [Pa].
    #[arg(long, default_value_t = 200e9)]
    pub youngs_modulus_pa: f64,
    /// Poisson ratio [-].
    #[arg(long, default_value_t = 0.3)]
    pub poisson_ratio: f64,
    /// Density [kg/m^3].
    #[arg(long, default_value_t = 7800.0)]
    pub density_kg_m3: f64,
}

impl SolidArgs {
    /// The mesh unit's scale to m and the material.
    pub fn material(&self) -> gearflex::error::Result<(f64, gearflex::fe::material::Isotropic)> {
        let scale = gearflex::mesh::unit_scale(&self.mesh_unit, "--mesh-unit")?;
        let mat = gearflex::fe::material::Isotropic::new(
            self.youngs_modulus_pa,
            self.poisson_ratio,
            self.density_kg_m3,
        )?;
        Ok((scale, mat))
    }

    pub fn load(
        &self,
        path: &std::path::Path,
    ) -> gearflex::error::Result<(gearflex::mesh::Mesh, gearflex::fe::material::Isotropic)> {
        let (scale, mat) = self.material()?;
        Ok((gearflex::mesh::Mesh::load(path, scale)?, mat))
    }
}

pub fn is_mesh(p: &Option<PathBuf>) -> bool {
    p.as_ref()
        .and_then(|p| p.extension())
        .and_then(|e| e.to_str())
        .map(|e| e == "msh" || e == "inp")
        .unwrap_or(false)
}

/// What the model file says it is (`gearflex::model::kind`); None for the built-in
/// model and for meshes. The file says what it is: no flag is needed to read one.
pub fn kind(p: &Option<PathBuf>) -> gearflex::error::Result<Option<ModelKind>> {
    match p {
        Some(p) if !is_mesh(&Some(p.clone())) => ModelKind::of_file(p).map(Some),
        _ => Ok(None),
    }
}

pub fn load(model: &Option<PathBuf>, sets: &Sets) -> gearflex::error::Result<ModelFile> {
    match model {
        Some(p) => ModelFile::load_with(p, sets),
        None => ModelFile::parse_with(SEED004_TOML, "<built-in seed004.toml>", sets),
    }
}

/// Parameter changes of `--set PATH=VALUE`.
pub type Sets = Vec<(String, toml::Value)>;

/// Parse the `--set` arguments.
pub fn sets(args: &[String]) -> gearflex::error::Result<Sets> {
    args.iter()
        .map(|a| gearflex::model::path::parse_assignment(a))
        .collect()
}

/// Work of unknown length, shown as it happens: on a terminal a spinner with the
/// stage and the elapsed time; without one (a log, a pipe, CI) a `progress:` line
/// when a stage starts and one with its time when the work ends, so a log says what
/// the command is doing. Nothing at all when `quiet`.
pub struct Busy {
    bar: Option<indicatif::ProgressBar>,
    stage: std::cell::RefCell<String>,
    start: std::time::Instant,
    log: bool,
}

/// Start showing `stage` (see [`Busy`]).
pub fn busy(stage: &str, quiet: bool) -> Busy {
    use std::io::IsTerminal;
    let tty = std::io::stderr().is_terminal();
    let bar = (!quiet && tty).then(|| {
        let b = indicatif::ProgressBar::new_spinner();
        b.set_style(
            indicatif::ProgressStyle::with_template("{spinner} {msg} ({elapsed})")
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_spinner()),
        );
        b.set_message(stage.to_string());
        b.enable_steady_tick(std::time::Duration::from_millis(120));
        b
    });
    let log = !quiet && !tty;
    if log {
        eprintln!("progress: {stage} ...");
    }
    Busy {
        bar,
        stage: std::cell::RefCell::new(stage.to_string()),
        start: std::time::Instant::now(),
        log,
    }
}

impl Busy {
    /// The work moves on to `stage`.
    pub fn stage(&self, stage: &str) {
        if let Some(b) = &self.bar {
            b.set_message(stage.to_string());
        }
        if self.log {
            eprintln!(
                "progress: {stage} ... ({:.1} s so far)",
                self.start.elapsed().as_secs_f64()
            );
        }
        *self.stage.borrow_mut() = stage.to_string();
    }

    /// The work has ended.
    pub fn finish(self) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
        if self.log {
            eprintln!(
                "progress: {} done, {:.1} s",
                self.stage.borrow(),
                self.start.elapsed().as_secs_f64()
            );
        }
    }
}
