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

/// Work of unknown length, shown through the library's reporter as one stage of one
/// unit: a spinner with the elapsed time on a terminal, `progress:` lines (start and
/// end) in a log, nothing when `quiet`. `.stage(name, 1, "stage")` moves it on,
/// `.finish()` ends it.
pub fn busy(stage: &str, quiet: bool) -> gearflex::io::Reporter {
    let r = gearflex::io::Reporter::terminal_if(!quiet);
    r.stage(stage, 1, "stage");
    r
}
