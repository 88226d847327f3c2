//! `gearflex modes`: natural frequencies of a system model, a torsional model (per
//! clutch state) or a solid mesh.

use super::common::{load, print_freqs, spinner, SolidArgs};
use gearflex::error::Result;
use gearflex::system::builder::GearSystem;
use std::path::{Path, PathBuf};

fn mesh_modes(
    path: &Path,
    solid: &SolidArgs,
    bearings: bool,
    seats: &[String],
    clamped: &[String],
    count: usize,
) -> gearflex::error::Result<Vec<f64>> {
    use gearflex::fe::{assembly::SolidAssembly, modal};
    use gearflex::reduction::{CouplingKind, Master};
    let (mesh, mat) = solid.load(path)?;
    let asm = SolidAssembly::new(&mesh, &mat)?;
    let pairs = if !clamped.is_empty() {
        let masters = clamped
            .iter()
            .map(|s| Master::on_set(&mesh, s, s, CouplingKind::Rbe2))
            .collect::<gearflex::error::Result<Vec<_>>>()?;
        let (k, m) =
            modal::rigidly_constrained(&asm, &mesh, &masters, &vec![[false; 6]; masters.len()])?;
        modal::lowest_modes(&k, &m, count)?
    } else if bearings {
        let masters = seats
            .iter()
            .map(|s| Master::on_set(&mesh, s, s, CouplingKind::Rbe2))
            .collect::<gearflex::error::Result<Vec<_>>>()?;
        let (k, m) = modal::rigidly_constrained(
            &asm,
            &mesh,
            &masters,
            &vec![[false, false, false, true, true, true]; masters.len()],
        )?;
        modal::lowest_modes(&k, &m, count)?
    } else {
        modal::lowest_modes(&asm.stiffness, &asm.mass, count)?
    };
    Ok(modal::to_hz(&pairs.eigenvalues))
}

/// Modes of a solid mesh: free, on bearing seats or clamped.
#[allow(clippy::too_many_arguments)]
pub fn mesh(
    model: &Option<PathBuf>,
    json: bool,
    count: Option<usize>,
    free: bool,
    bearings: bool,
    seats: &[String],
    clamped: &[String],
    solid: &SolidArgs,
) -> Result<()> {
    if !free && !bearings && clamped.is_empty() {
        Err(gearflex::error::Error::param(
            "modes",
            "for a mesh, say --free, --bearings or --clamped SETS",
        ))
    } else {
        let bar = spinner("assembling and solving the eigenproblem", json);
        let r = mesh_modes(
            model.as_ref().unwrap(),
            solid,
            bearings,
            seats,
            clamped,
            count.unwrap_or(12),
        );
        bar.finish_and_clear();
        r.map(|f| print_freqs(&f, json))
    }
}

/// Modes of a torsional model, per clutch state.
pub fn torsional(
    model: &Option<PathBuf>,
    json: bool,
    count: Option<usize>,
    sets: &super::common::Sets,
) -> Result<()> {
    use gearflex::torsional::{TorsionalModel, TorsionalSpec};
    let path = model.as_ref().ok_or_else(|| {
        gearflex::error::Error::param("modes --torsional", "give the torsional model file")
    })?;
    let spec = TorsionalSpec::load_with(path, sets)?;
    let states = TorsionalModel::modes_per_clutch_state(&spec)?;
    let names: Vec<&str> = spec.clutches.iter().map(|c| c.name.as_str()).collect();
    let mut out = Vec::new();
    for (state, mut f) in states {
        if let Some(c) = count {
            f.truncate(c);
        }
        let closed: Vec<&str> = names
            .iter()
            .zip(&state)
            .filter(|(_, s)| **s)
            .map(|(n, _)| *n)
            .collect();
        if !json {
            println!(
                "clutches closed: [{}]{}",
                closed.join(", "),
                if f.is_empty() {
                    " (locks the train)"
                } else {
                    ""
                }
            );
            for (i, x) in f.iter().enumerate() {
                println!("{:4} {:14.4} Hz", i + 1, x);
            }
        }
        out.push(serde_json::json!({ "closed": closed, "frequencies_hz": f }));
    }
    if json {
        // one schema for every model: `frequencies_hz` (the first state: every clutch
        // open) and `states`, one entry per clutch state
        println!(
            "{}",
            serde_json::json!({ "frequencies_hz": out[0]["frequencies_hz"], "states": out })
        );
    }
    Ok(())
}

/// Modes of a system model (default: the built-in seed-004 pair).
pub fn system(
    model: &Option<PathBuf>,
    json: bool,
    count: Option<usize>,
    sets: &super::common::Sets,
) -> Result<()> {
    let m = load(model, sets)?;
    let sys = GearSystem::build(&m)?;
    let mut f = sys.natural_frequencies_hz()?;
    if let Some(c) = count {
        f.truncate(c);
    }
    print_freqs(&f, json);
    Ok(())
}

/// Modes of seed 002's parallel train: its complete lumped model, meshes at their
/// time-mean stiffness (the rigid-body mode first).
pub fn train(
    path: &Path,
    json: bool,
    count: Option<usize>,
    sets: &super::common::Sets,
) -> Result<()> {
    use gearflex::train::{Train, TrainSpec};
    let (text, file) = gearflex::model::kind::read_with(path, sets)?;
    let train = Train::new(&TrainSpec::parse(&text, &file)?)?;
    let model = train.complete_model()?;
    let mut f = model.system.natural_frequencies_hz()?;
    if let Some(c) = count {
        f.truncate(c);
    }
    if !json {
        println!(
            "{}: complete lumped model, {} DOFs, meshes at their mean stiffness",
            train.spec.name,
            model.system.n_dofs()
        );
    }
    print_freqs(&f, json);
    Ok(())
}
