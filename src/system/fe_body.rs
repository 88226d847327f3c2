//! Solid FE bodies in a system model: mesh (file or built-in generator) ->
//! sparse assembly -> Guyan or Craig-Bampton reduction to the named masters.

use super::model::FeBodySpec;
use crate::error::{Error, Result};
use crate::fe::assembly::SolidAssembly;
use crate::fe::material::Isotropic;
use crate::mesh::generate::{seed004_gear_body, Resolution, Web};
use crate::mesh::Mesh;
use crate::reduction::{reduce, CouplingKind, Master, Method, ReducedBody};
use std::path::Path;

/// What a reduction produced, for reports.
#[derive(Debug, Clone)]
pub struct FeBodySummary {
    /// Body name.
    pub name: String,
    /// Mesh description (path or built-in name).
    pub mesh: String,
    /// DOFs of the solid mesh (0 for a body read from a reduction: its mesh is not
    /// part of the model).
    pub mesh_dofs: usize,
    /// DOFs after reduction.
    pub reduced_dofs: usize,
    /// `guyan`, `cb:N` or `cb-eim:N`.
    pub method: String,
    /// Fixed-interface frequencies kept [Hz] (Craig-Bampton).
    pub fixed_interface_hz: Vec<f64>,
    /// Wall time of assembly + reduction [s].
    pub reduce_wall_s: f64,
    /// Masters in reduced-DOF order (6 DOFs each, positions in body coordinates).
    pub masters: Vec<crate::reduction::guyan::MasterInfo>,
    /// Reduced stiffness (masters first, then modal coordinates) [N/m, N, N m/rad].
    pub stiffness: crate::linalg::Matrix,
    /// Placement of the body in the system [m].
    pub origin_m: [f64; 3],
}

/// Load or generate the mesh of `spec`.
pub fn body_mesh(spec: &FeBodySpec, base_dir: Option<&Path>, what: &str) -> Result<Mesh> {
    if let Some(dir) = &spec.reduced {
        return Err(Error::param(
            format!("{what}.reduced"),
            format!("the body is read from the reduction in `{dir}`: it has no mesh here (this analysis needs the solid mesh; give `mesh` instead)"),
        ));
    }
    if spec.mesh.is_empty() {
        return Err(Error::param(
            format!("{what}.mesh"),
            "missing: give a mesh file, a `builtin:` generator, or `reduced` (a folder written by `gearflex reduce`)",
        ));
    }
    if spec.mesh == "builtin:housing" {
        if spec.n_theta.is_some() || spec.refine.is_some() {
            return Err(Error::param(
                format!("{what}.n_theta/refine"),
                "not for the housing: use housing.element_size_m and housing.layers_through_wall",
            ));
        }
        return spec.housing.clone().unwrap_or_default().mesh();
    }
    if spec.housing.is_some() {
        return Err(Error::param(
            format!("{what}.housing"),
            "housing parameters need mesh = \"builtin:housing\"",
        ));
    }
    if let Some(b) = spec.mesh.strip_prefix("builtin:") {
        let web = match b {
            "seed004-gear-thick" => Web::Thick,
            "seed004-gear-thin" => Web::Thin,
            o => {
                return Err(Error::param(
                    format!("{what}.mesh"),
                    format!(
                        "unknown built-in `{o}` (seed004-gear-thick, seed004-gear-thin, housing)"
                    ),
                ))
            }
        };
        let d = Resolution::default();
        return seed004_gear_body(
            web,
            Resolution {
                n_theta: spec.n_theta.unwrap_or(d.n_theta),
                refine: spec.refine.unwrap_or(d.refine),
                quadratic: true,
            },
        );
    }
    if spec.n_theta.is_some() || spec.refine.is_some() {
        return Err(Error::param(
            format!("{what}.n_theta/refine"),
            "only for built-in meshes",
        ));
    }
    let scale = crate::mesh::unit_scale(&spec.mesh_unit, &format!("{what}.mesh_unit"))?;
    Mesh::load(&in_model_dir(base_dir, &spec.mesh), scale)
}

/// A file name from a model file: relative ones are taken from the model's directory.
fn in_model_dir(base_dir: Option<&Path>, name: &str) -> std::path::PathBuf {
    let p = Path::new(name);
    match base_dir {
        Some(d) if p.is_relative() => d.join(p),
        _ => p.to_path_buf(),
    }
}

impl FeBodySummary {
    /// The summary of `red`, the reduction of `spec` (from a mesh of `mesh_dofs`
    /// DOFs described as `mesh`, by `method`), made since `t0`.
    fn of(
        spec: &FeBodySpec,
        red: &ReducedBody,
        mesh: String,
        mesh_dofs: usize,
        method: String,
        t0: std::time::Instant,
    ) -> Self {
        FeBodySummary {
            name: spec.name.clone(),
            mesh,
            mesh_dofs,
            reduced_dofs: red.ndof(),
            method,
            masters: red.masters.clone(),
            stiffness: red.stiffness.clone(),
            origin_m: spec.origin_m,
            fixed_interface_hz: red.fixed_interface_hz.clone(),
            reduce_wall_s: t0.elapsed().as_secs_f64(),
        }
    }
}

/// Reductions kept in this process (structure once, values many): the last
/// [`REDUCTIONS_KEPT`], by everything a reduction reads.
static REDUCTIONS: std::sync::Mutex<Vec<(String, std::sync::Arc<(ReducedBody, FeBodySummary)>)>> =
    std::sync::Mutex::new(Vec::new());

/// How many reductions [`reduce_body`] keeps for reuse.
pub const REDUCTIONS_KEPT: usize = 4;

/// Mesh, assemble and reduce one body. Master positions are in mesh coordinates.
///
/// A reduction is kept for reuse by the same process: a model read again with other
/// bearing, mesh, drive or damping values (`--set`, a study, a limit test) gets the
/// body's reduction without redoing it. The key is everything the reduction reads:
/// the body's spec (mesh source and generator parameters, masters, method, origin),
/// the material, the model's directory and, for a mesh file, its length and
/// modification time. A reused reduction reports `reduce_wall_s = 0`.
pub fn reduce_body(
    spec: &FeBodySpec,
    material: Isotropic,
    base_dir: Option<&Path>,
    what: &str,
) -> Result<(ReducedBody, FeBodySummary)> {
    let file = if spec.mesh.starts_with("builtin:") {
        String::new()
    } else {
        std::fs::metadata(in_model_dir(base_dir, &spec.mesh))
            .map(|m| format!("{} {:?}", m.len(), m.modified().ok()))
            .unwrap_or_default()
    };
    let key = format!("{spec:?}|{material:?}|{base_dir:?}|{file}");
    if let Some((_, hit)) = REDUCTIONS
        .lock()
        .ok()
        .and_then(|c| c.iter().find(|(k, _)| *k == key).cloned())
    {
        let (red, mut summary) = (hit.0.clone(), hit.1.clone());
        summary.reduce_wall_s = 0.0;
        return Ok((red, summary));
    }
    let made = reduce_body_once(spec, material, base_dir, what)?;
    if let Ok(mut c) = REDUCTIONS.lock() {
        if c.len() >= REDUCTIONS_KEPT {
            c.remove(0);
        }
        c.push((key, std::sync::Arc::new(made.clone())));
    }
    Ok(made)
}

/// A body from a reduction written by `gearflex reduce` (`spec.reduced`: the folder
/// with `K.mtx`, `M.mtx` and `dofs.json`, relative to the model's directory): the
/// matrices as they were reduced, masters and modal coordinates from `dofs.json`.
/// Keys that only a reduction from a mesh reads are refused by name.
pub fn read_reduced_body(
    spec: &FeBodySpec,
    base_dir: Option<&Path>,
    what: &str,
) -> Result<(ReducedBody, FeBodySummary)> {
    let dir = spec.reduced.as_deref().unwrap_or_default();
    let not_with = |key: &str, given: bool| -> Result<()> {
        if given {
            Err(Error::param(
                format!("{what}.{key}"),
                format!("not with `reduced = \"{dir}\"`: the reduction already holds it"),
            ))
        } else {
            Ok(())
        }
    };
    not_with("mesh", !spec.mesh.is_empty())?;
    not_with("material", !spec.material.is_empty())?;
    not_with("masters", !spec.masters.is_empty())?;
    not_with("method", spec.method != "guyan")?;
    not_with("n_theta", spec.n_theta.is_some())?;
    not_with("refine", spec.refine.is_some())?;
    not_with("housing", spec.housing.is_some())?;
    not_with("mesh_unit", spec.mesh_unit != "m")?;
    let t0 = std::time::Instant::now();
    let p = in_model_dir(base_dir, dir);
    let red = crate::reduction::export::read_reduced(&p)?;
    if red.masters.is_empty() {
        return Err(Error::param(
            format!("{what}.reduced"),
            format!("{}: the reduction has no masters", p.display()),
        ));
    }
    let method = if red.n_modes > 0 {
        format!("cb:{} (read)", red.n_modes)
    } else {
        "guyan (read)".into()
    };
    let summary = FeBodySummary::of(spec, &red, format!("reduced:{dir}"), 0, method, t0);
    Ok((red, summary))
}

fn reduce_body_once(
    spec: &FeBodySpec,
    material: Isotropic,
    base_dir: Option<&Path>,
    what: &str,
) -> Result<(ReducedBody, FeBodySummary)> {
    let t0 = std::time::Instant::now();
    let method = Method::from_name(&spec.method).map_err(|_| {
        Error::param(
            format!("{what}.method"),
            format!("`{}`: expected guyan, cb:N or cb-eim:N", spec.method),
        )
    })?;
    let mesh = body_mesh(spec, base_dir, what)?;
    if spec.masters.is_empty() {
        return Err(Error::param(
            format!("{what}.masters"),
            "the master set is empty",
        ));
    }
    let mut masters = Vec::new();
    for (i, m) in spec.masters.iter().enumerate() {
        let kind = CouplingKind::from_name(&m.coupling).ok_or_else(|| {
            Error::param(
                format!("{what}.masters[{i}].coupling"),
                format!("`{}`: use rbe2 or rbe3", m.coupling),
            )
        })?;
        let mut ms = Master::on_set(&mesh, &m.name, &m.set, kind)?;
        if let Some(sec) = m.sector {
            let at = format!("{what}.masters[{i}].sector");
            ms.nodes = sector_nodes(&mesh, &ms.nodes, sec, &at, &m.set)?;
            ms.position_m = mesh.centroid(&ms.nodes);
        }
        if let Some(p) = m.position_m {
            ms.position_m = p;
        }
        masters.push(ms);
    }
    let asm = SolidAssembly::new(&mesh, &material)?;
    let red = reduce(&asm, &mesh, &masters, method)?;
    let summary = FeBodySummary::of(
        spec,
        &red,
        spec.mesh.clone(),
        mesh.ndof(),
        spec.method.clone(),
        t0,
    );
    Ok((red, summary))
}

/// The nodes of `set` (mesh node indices) whose polar angle about the mesh z axis lies
/// within the sector; at least three (the coupling checks that they define a
/// rotation).
fn sector_nodes(
    mesh: &Mesh,
    set: &[usize],
    sec: crate::system::model::SectorSpec,
    at: &str,
    set_name: &str,
) -> Result<Vec<usize>> {
    if !(sec.half_width_deg > 0.0 && sec.half_width_deg <= 180.0) {
        return Err(Error::param(
            format!("{at}.half_width_deg"),
            format!("{} deg: must lie in (0, 180]", sec.half_width_deg),
        ));
    }
    if !sec.centre_deg.is_finite() {
        return Err(Error::param(format!("{at}.centre_deg"), "must be finite"));
    }
    let centre = sec.centre_deg.to_radians();
    let half = sec.half_width_deg.to_radians();
    let picked: Vec<usize> = set
        .iter()
        .copied()
        .filter(|&n| {
            let [x, y, _] = mesh.nodes[n];
            if x == 0.0 && y == 0.0 {
                return false;
            }
            // angle difference wrapped to (-pi, pi]
            let d = (y.atan2(x) - centre + std::f64::consts::PI)
                .rem_euclid(2.0 * std::f64::consts::PI)
                - std::f64::consts::PI;
            d.abs() <= half * (1.0 + 1e-12)
        })
        .collect();
    if picked.len() < 3 {
        return Err(Error::param(
            at,
            format!(
                "{} of the {} nodes of `{set_name}` lie within {} deg of {} deg: a master needs at least 3; widen the sector",
                picked.len(),
                set.len(),
                sec.half_width_deg,
                sec.centre_deg
            ),
        ));
    }
    Ok(picked)
}
