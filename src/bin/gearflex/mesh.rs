//! `gearflex mesh`: the built-in solid generators (gear bodies, housing, block).

use gearflex::error::Result;
use std::path::{Path, PathBuf};

/// Generate `body` and write it to `out` (.msh or .inp).
#[allow(clippy::too_many_arguments)]
pub fn run(
    body: &str,
    out: &Path,
    n_theta: usize,
    refine: usize,
    linear: bool,
    lengths_m: &[f64],
    divisions: &[usize],
    element: &str,
    wall_m: f64,
    element_size_m: f64,
    layers: usize,
    housing_spec: &Option<PathBuf>,
    quiet: bool,
) -> Result<()> {
    use gearflex::fe::element::ElementKind;
    use gearflex::mesh::generate::{block, seed004_gear_body, Resolution, Web};
    let web = match body {
        "seed004-gear-thick" => Some(Some(Web::Thick)),
        "seed004-gear-thin" => Some(Some(Web::Thin)),
        "housing" => Some(None),
        "block" => None,
        b => {
            return Err(gearflex::error::Error::param(
                "body",
                format!("`{b}`: use seed004-gear-thick, seed004-gear-thin, housing or block"),
            ))
        }
    };
    let bar = super::common::busy(&format!("generating the {body} mesh"), quiet);
    let m = match web {
        Some(None) => {
            let spec = match &housing_spec {
                Some(p) => gearflex::io::load_toml::<gearflex::mesh::housing::HousingSpec>(p)?,
                None => gearflex::mesh::housing::HousingSpec {
                    element_size_m,
                    layers_through_wall: layers,
                    quadratic: !linear,
                    ..gearflex::mesh::housing::HousingSpec::seed004(wall_m)
                },
            };
            spec.mesh()?
        }
        Some(Some(web)) => seed004_gear_body(
            web,
            Resolution {
                n_theta,
                refine,
                quadratic: !linear,
            },
        )?,
        None => {
            let kind = match element {
                "tet4" => ElementKind::Tet4,
                "tet10" => ElementKind::Tet10,
                "hex8" => ElementKind::Hex8,
                "hex20" => ElementKind::Hex20,
                e => {
                    return Err(gearflex::error::Error::param(
                        "--element",
                        format!("`{e}`: tet4, tet10, hex8 or hex20"),
                    ))
                }
            };
            if lengths_m.len() != 3 || divisions.len() != 3 {
                return Err(gearflex::error::Error::param(
                    "--lengths-m/--divisions",
                    "give three values each",
                ));
            }
            block(
                [lengths_m[0], lengths_m[1], lengths_m[2]],
                [divisions[0], divisions[1], divisions[2]],
                kind,
            )?
        }
    };
    bar.stage(&format!("writing {}", out.display()), 1, "stage");
    let text = match out.extension().and_then(|e| e.to_str()) {
        Some("msh") => gearflex::mesh::gmsh::write(&m),
        Some("inp") => gearflex::mesh::abaqus::write(&m),
        _ => {
            return Err(gearflex::error::Error::param(
                "--out",
                "extension must be .msh or .inp",
            ))
        }
    };
    gearflex::io::write_text_atomic(out, &text)?;
    bar.finish();
    println!(
        "wrote {} ({} nodes, {} elements, {} DOF, metres)",
        out.display(),
        m.nodes.len(),
        m.elements.len(),
        m.ndof()
    );
    Ok(())
}
