//! `gearflex reduce`: Guyan or Craig-Bampton reduction of a mesh to master nodes,
//! written as Matrix Market, `dofs.json` and DMIG.

use super::common::{spinner, SolidArgs};
use gearflex::error::Result;
use std::path::Path;

/// Reduce `mesh` to `masters` by `method` and write the matrices into `out`.
pub fn run(mesh: &Path, masters: &str, method: &str, out: &Path, solid: &SolidArgs) -> Result<()> {
    use gearflex::reduction::{coupling::parse_masters, export::write_reduced, reduce, Method};
    let method = Method::from_name(method)?;
    let (m, mat) = solid.load(mesh)?;
    let masters = parse_masters(&m, masters)?;
    let bar = spinner("reducing", false);
    let asm = gearflex::fe::assembly::SolidAssembly::new(&m, &mat)?;
    let body = reduce(&asm, &m, &masters, method);
    bar.finish_and_clear();
    let body = body?;
    write_reduced(&body, out)?;
    println!(
        "reduced {} ({} DOF) to {} DOF: {}",
        mesh.display(),
        m.ndof(),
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
