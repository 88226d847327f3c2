//! `gearflex modes`: natural frequencies of a system model, a torsional model (per
//! clutch state) or a solid mesh.

use super::common::{busy, SolidArgs};
use gearflex::error::Result;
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
    quiet: bool,
) -> Result<()> {
    if !free && !bearings && clamped.is_empty() {
        Err(gearflex::error::Error::param(
            "modes",
            "for a mesh, say --free, --bearings or --clamped SETS",
        ))
    } else {
        let bar = busy("assembling and solving the eigenproblem", quiet || json);
        let r = mesh_modes(
            model.as_ref().unwrap(),
            solid,
            bearings,
            seats,
            clamped,
            count.unwrap_or(12),
        );
        bar.finish();
        r.map(|f| {
            print_sets(
                &[gearflex::api::ModeSet {
                    label: "mesh".into(),
                    closed: Vec::new(),
                    frequencies_hz: f,
                }],
                json,
            )
        })
    }
}

/// Modes of a model file of any kind (`gearflex::api::Model::modes`; default: the
/// built-in seed-004 model): the assembled run-up system at mean mesh stiffness, a
/// drivetrain in each clutch state, a train's complete lumped model.
pub fn model(
    model: &Option<PathBuf>,
    json: bool,
    count: Option<usize>,
    sets: &super::common::Sets,
    expect: Option<gearflex::model::kind::ModelKind>,
    quiet: bool,
) -> Result<()> {
    use gearflex::api::Model;
    let m = match model {
        Some(p) => Model::load(p)?,
        None => Model::builtin("seed004")?,
    };
    if let Some(k) = expect {
        if m.kind() != k {
            return Err(gearflex::error::Error::param(
                m.file().to_string(),
                format!("is {}, not {}", m.kind().describe(), k.describe()),
            ));
        }
    }
    let m = m.with_changes_from(sets, "--set")?;
    // assembly can take seconds (FE bodies are meshed and reduced): say so
    let bar = busy(
        "assembling the model and solving the eigenproblem",
        quiet || json,
    );
    let states = m.modes(count);
    bar.finish();
    let states = states?;
    print_sets(&states, json);
    Ok(())
}

/// Print mode sets, as text or in the one JSON schema of every `modes --json`:
/// `frequencies_hz` (the first set: every clutch open) and `states`, one entry per
/// clutch state (`closed`, `frequencies_hz`).
fn print_sets(states: &[gearflex::api::ModeSet], json: bool) {
    if json {
        let out: Vec<serde_json::Value> = states
            .iter()
            .map(|s| serde_json::json!({ "closed": s.closed, "frequencies_hz": s.frequencies_hz }))
            .collect();
        println!(
            "{}",
            serde_json::json!({ "frequencies_hz": states[0].frequencies_hz, "states": out })
        );
        return;
    }
    let many = states.len() > 1 || !states[0].closed.is_empty();
    for s in states {
        if many {
            println!(
                "{}{}",
                s.label,
                if s.frequencies_hz.is_empty() {
                    " (locks the train)"
                } else {
                    ""
                }
            );
        }
        for (i, x) in s.frequencies_hz.iter().enumerate() {
            println!("{:4} {:14.4} Hz", i + 1, x);
        }
    }
}
