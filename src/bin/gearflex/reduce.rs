//! `gearflex reduce`: Guyan or Craig-Bampton reduction of a mesh to master nodes,
//! written as Matrix Market, `dofs.json` and DMIG.

use super::common::{spinner, SolidArgs};
use gearflex::error::Result;
use std::path::Path;

/// Reduce `mesh` to `masters` by `method` and write the matrices into `out`.
pub fn run(mesh: &Path, masters: &str, method: &str, out: &Path, solid: &SolidArgs) -> Result<()> {
    use gearflex::reduction::export::write_reduced;
    let (_, mat) = solid.material()?;
    let bar = spinner("reducing", false);
    let r = gearflex::api::reduce_mesh(
        mesh,
        &solid.mesh_unit,
        &mat,
        masters,
        method,
        &gearflex::io::Reporter::silent(),
    );
    bar.finish_and_clear();
    let r = r?;
    let body = r.body;
    write_reduced(&body, out)?;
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
