//! `gearflex ste`: static transmission error and mesh-stiffness tables of a pair file.

use super::common::busy;
use gearflex::error::Result;
use gearflex::system::model::ModelFile;
use std::path::{Path, PathBuf};

/// Tables of `pair` at `torques` [N m] into `out`; `body_model` adds an FE body's
/// compliance along the line of action.
pub fn run(
    pair: &Path,
    torques: &[f64],
    out: &Path,
    json: bool,
    body_model: &Option<PathBuf>,
    quiet: bool,
) -> Result<()> {
    let mut pf = gearflex::tooth::tables::PairFile::load(pair)?;
    if let Some(bm) = &body_model {
        let m = ModelFile::load(bm)?;
        let bar = busy("reducing the FE gear body", quiet || json);
        let c = gearflex::system::body_compliance::pair_body_compliance(&m, 0);
        bar.finish();
        let c = c?;
        if !json {
            println!(
                "body compliance along the line of action from {}: {c:.4e} m/N",
                bm.display()
            );
        }
        pf.body_compliance_m_per_n = Some(pf.body_compliance_m_per_n.unwrap_or(0.0) + c);
    }
    let bar = busy(
        &format!(
            "computing the loaded tooth contact at {} torques x {} positions",
            torques.len(),
            pf.positions.unwrap_or(100)
        ),
        quiet || json,
    );
    let computed = pf.compute(torques);
    bar.finish();
    let (p, t) = computed.map_err(|e| match e {
        gearflex::error::Error::Parameter { name, reason } => gearflex::error::Error::Parameter {
            name: format!("{}: {name}", pair.display()),
            reason,
        },
        other => other,
    })?;
    let files = gearflex::tooth::tables::write(&p, &t, out)?;
    for w in gearflex::tooth::tables::warnings(&p) {
        eprintln!("warning: {w}");
    }
    if json {
        let per: Vec<serde_json::Value> = (0..t.torques_nm.len())
            .map(|i| gearflex::tooth::tables::torque_summary(&t, i))
            .collect();
        println!(
            "{}",
            serde_json::json!({
                "contact_ratio": t.contact_ratio,
                "overlap_ratio": t.overlap_ratio,
                "per_torque": per,
                "files": files.iter().map(|f| f.display().to_string()).collect::<Vec<_>>(),
            })
        );
    } else {
        println!(
                    "contact ratio {:.4}, overlap ratio {:.4}, single contact over {:.1} % of a mesh cycle, path of contact {:.4} mm, base pitch {:.4} mm, normal backlash {:.3e} m",
                    t.contact_ratio,
                    t.overlap_ratio,
                    100.0 * p.single_contact_fraction(),
                    p.g_alpha * 1e3,
                    p.p_bt * 1e3,
                    p.backlash_n
                );
        println!(
            "{:>10} {:>16} {:>14} {:>16}",
            "T [N m]", "mean k_n [N/m]", "mean STE [um]", "STE p2p [um]"
        );
        for i in 0..t.torques_nm.len() {
            println!(
                "{:>10.2} {:>16.4e} {:>14.4} {:>16.4}",
                t.torques_nm[i],
                t.mean_stiffness(i),
                t.ste_mean(i) * 1e6,
                t.ste_peak_to_peak(i) * 1e6
            );
        }
        for f in &files {
            println!("wrote {}", f.display());
        }
    }
    Ok(())
}
