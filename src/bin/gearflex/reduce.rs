//! `gearflex reduce`: Guyan or Craig-Bampton reduction of a mesh to master nodes,
//! written as Matrix Market, `dofs.json` and DMIG.

use super::common::SolidArgs;
use gearflex::error::Result;
use std::path::Path;

/// Reduce `mesh` to `masters` by `method` and write the matrices into `out`.
pub fn run(
    mesh: &Path,
    masters: &str,
    method: &str,
    out: &Path,
    solid: &SolidArgs,
    quiet: bool,
) -> Result<()> {
    use gearflex::reduction::export::write_reduced;
    let (_, mat) = solid.material()?;
    // the library names its stages (reading, assembling, reducing); a bar on a
    // terminal, `progress:` lines in a log
    let progress = gearflex::io::Reporter::terminal_if(!quiet);
    let r = gearflex::api::reduce_mesh(mesh, &solid.mesh_unit, &mat, masters, method, &progress)?;
    let body = r.body;
    progress.stage("writing K.mtx, M.mtx, dofs.json, body.dmig", 1, "files");
    write_reduced(&body, out)?;
    progress.finish();
    println!(
        "reduced {} ({} DOF) to {} DOF: {}",
        mesh.display(),
        r.mesh_dofs,
        body.ndof(),
        body.dof_labels().join(" ")
    );
    for f in ["K.mtx", "M.mtx", "dofs.json", "body.dmig"] {
        println!("wrote {}", out.join(f).display());
    }
    let hz = body.frequencies_hz()?;
    println!(
        "free-free frequencies of the reduced body [Hz]: {}",
        hz.iter()
            .map(|f| format!("{f:.1}"))
            .collect::<Vec<_>>()
            .join(" ")
    );
    Ok(())
}
