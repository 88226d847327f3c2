//! The same system with its solid FE body **unreduced**: every mesh node of the
//! body keeps its three DOFs; RBE2 masters stay as constraint masters (their
//! slaves follow them rigidly, the master components a support fixes are
//! dropped), RBE3 masters are replaced by their interpolation `q_m = C u`.
//!
//! Built from the reduced system of the same model: the other parts (shafts,
//! discs, supports) and the mesh springs are taken from it, and every vector on
//! the reduced DOFs maps to the full DOFs by the transpose of the kinematic map
//! `u_reduced = T u_full` (loads, mesh functionals `g`, probe rows).

use super::builder::GearSystem;
use super::fe_body::body_mesh;
use super::model::ModelFile;
use super::sparse::{sparse_from_dense, SparseGearSystem, SparseProbe};
use crate::error::{Error, Result};
use crate::fe::assembly::{SolidAssembly, SparseSym};
use crate::fe::coupling::{rbe3_weights, CouplingKind, Master};
use crate::fe::modal::rigidly_constrained;
use crate::linalg::Matrix;

/// Full model and what it is made of.
pub struct FullModel {
    /// The sparse system.
    pub system: SparseGearSystem,
    /// DOFs of the parts outside the body.
    pub other_dofs: usize,
    /// DOFs of the body (mesh DOFs not tied by RBE2, plus free RBE2 master components).
    pub body_dofs: usize,
}

/// Expand the first `[[fe_bodies]]` entry of `model` into a full solid body.
pub fn full_system(model: &ModelFile) -> Result<FullModel> {
    let spec = model
        .fe_bodies
        .first()
        .ok_or_else(|| Error::param("fe_bodies", "the model has no FE body to expand"))?;
    if model.fe_bodies.len() > 1 {
        return Err(Error::param(
            "fe_bodies",
            "only one FE body can be expanded",
        ));
    }
    if spec.method != "guyan" {
        return Err(Error::param(
            "fe_bodies[0].method",
            "expand a model whose body is Guyan-reduced (its masters are the interface)",
        ));
    }
    let red = GearSystem::build(model)?;
    let what = format!("fe_bodies[0] `{}`", spec.name);
    let mesh = body_mesh(spec, model.base_dir.as_deref(), &what)?;
    let mat = model
        .materials
        .get(&spec.material)
        .ok_or_else(|| Error::UnknownName {
            kind: "material",
            name: spec.material.clone(),
            by: what.clone(),
        })?;
    let iso = crate::fe::material::Isotropic::new(
        mat.youngs_modulus_pa,
        mat.poisson_ratio,
        mat.density_kg_m3,
    )?;
    let asm = SolidAssembly::new(&mesh, &iso)?;
    let mut masters = Vec::new();
    for m in &spec.masters {
        let kind = CouplingKind::from_name(&m.coupling)
            .ok_or_else(|| Error::param(format!("{what}.coupling"), m.coupling.clone()))?;
        let mut ms = Master::on_set(&mesh, &m.name, &m.set, kind)?;
        if let Some(p) = m.position_m {
            ms.position_m = p;
        }
        masters.push(ms);
    }
    // reduced DOFs: which belong to which master component
    let names = crate::model::DOF_NAMES;
    let mut owner: Vec<Option<(usize, usize)>> = vec![None; red.ndof()];
    for (i, l) in red.dof_labels.iter().enumerate() {
        if let Some((node, dof)) = l.rsplit_once('.') {
            if let Some(k) = masters.iter().position(|m| m.name == node) {
                let d = names.iter().position(|n| *n == dof).unwrap();
                owner[i] = Some((k, d));
            }
        }
    }
    let other: Vec<usize> = (0..red.ndof()).filter(|&i| owner[i].is_none()).collect();
    let np = other.len();
    // the body may touch the rest only through the mesh springs
    for &i in &other {
        for j in 0..red.ndof() {
            if owner[j].is_some() && (red.stiffness[(i, j)] != 0.0 || red.mass[(i, j)] != 0.0) {
                return Err(Error::param(&what, format!("{} is coupled to {} by an element; only bodies joined to the rest by gear meshes can be expanded", red.dof_labels[i], red.dof_labels[j])));
            }
        }
    }
    let rbe2: Vec<usize> = (0..masters.len())
        .filter(|&k| masters[k].kind == CouplingKind::Rbe2)
        .collect();
    let free: Vec<[bool; 6]> = rbe2
        .iter()
        .map(|&k| {
            let mut f = [false; 6];
            for o in owner.iter().flatten() {
                if o.0 == k {
                    f[o.1] = true;
                }
            }
            f
        })
        .collect();
    let rbe2_masters: Vec<Master> = rbe2.iter().map(|&k| masters[k].clone()).collect();
    let (kg, mg) = rigidly_constrained(&asm, &mesh, &rbe2_masters, &free)?;
    let ng = kg.n();
    // constrained index of each mesh DOF (untied nodes, in node order) and of free master components
    let col = crate::fe::modal::constrained_mesh_columns(&mesh, &rbe2_masters);
    let mut c = col.iter().filter(|&&x| x != usize::MAX).count();
    let mut master_col = vec![[usize::MAX; 6]; masters.len()];
    for (r, &k) in rbe2.iter().enumerate() {
        for d in 0..6 {
            if free[r][d] {
                master_col[k][d] = c;
                c += 1;
            }
        }
    }
    debug_assert_eq!(c, ng);
    let rbe3_w: Vec<Option<Matrix>> = masters
        .iter()
        .map(|m| {
            if m.kind == CouplingKind::Rbe3 {
                rbe3_weights(&mesh, m).ok()
            } else {
                None
            }
        })
        .collect();
    for (k, m) in masters.iter().enumerate() {
        if m.kind == CouplingKind::Rbe3 {
            if rbe3_w[k].is_none() {
                return Err(Error::param(
                    format!("master `{}`", m.name),
                    "RBE3 weights undefined",
                ));
            }
            if m.nodes.iter().any(|&q| col[3 * q] == usize::MAX) {
                return Err(Error::param(
                    format!("master `{}`", m.name),
                    "RBE3 slaves overlap an RBE2 set; not supported when expanding",
                ));
            }
        }
    }
    let n = np + ng;
    // T^T: reduced vector -> full vector
    let map = |v: &[f64]| -> Vec<f64> {
        let mut out = vec![0.0; n];
        for (a, &i) in other.iter().enumerate() {
            out[a] = v[i];
        }
        for (i, o) in owner.iter().enumerate() {
            if let Some((k, d)) = *o {
                if v[i] == 0.0 {
                    continue;
                }
                match masters[k].kind {
                    CouplingKind::Rbe2 => out[np + master_col[k][d]] += v[i],
                    CouplingKind::Rbe3 => {
                        let w = rbe3_w[k].as_ref().unwrap();
                        for (s, &q) in masters[k].nodes.iter().enumerate() {
                            for e in 0..3 {
                                out[np + col[3 * q + e]] += v[i] * w[(d, 3 * s + e)];
                            }
                        }
                    }
                }
            }
        }
        out
    };
    // block-diagonal K and M
    let sub = |a: &Matrix| Matrix::from_fn(np, np, |i, j| a[(other[i], other[j])]);
    let join = |p: &SparseSym, g: &SparseSym| -> SparseSym {
        let mut col_ptr = vec![0usize; n + 1];
        let mut row_idx = Vec::with_capacity(p.values.len() + g.values.len());
        let mut vals = Vec::with_capacity(p.values.len() + g.values.len());
        let (pc, pr) = (p.pattern.col_ptr(), p.pattern.row_idx());
        for j in 0..np {
            for q in pc[j]..pc[j + 1] {
                row_idx.push(pr[q]);
                vals.push(p.values[q]);
            }
            col_ptr[j + 1] = row_idx.len();
        }
        let (gc, gr) = (g.pattern.col_ptr(), g.pattern.row_idx());
        for j in 0..ng {
            for q in gc[j]..gc[j + 1] {
                row_idx.push(np + gr[q]);
                vals.push(g.values[q]);
            }
            col_ptr[np + j + 1] = row_idx.len();
        }
        let pat = faer::sparse::SymbolicSparseColMat::new_checked(n, n, col_ptr, None, row_idx);
        SparseSym {
            pattern: std::sync::Arc::new(pat),
            values: vals,
        }
    };
    let k = join(&sparse_from_dense(&sub(&red.stiffness)), &kg);
    let m = join(&sparse_from_dense(&sub(&red.mass)), &mg);
    let mut meshes = red.meshes.clone();
    for me in meshes.iter_mut() {
        me.g_drive = map(&me.g_drive);
        me.g_coast = map(&me.g_coast);
    }
    let probes = red
        .probes
        .iter()
        .map(|p| {
            let kind = match &p.kind {
                super::builder::ProbeKind::Displacement(r) => SparseProbe::Lin(map(r)),
                super::builder::ProbeKind::Radial { k_rows, m_rows } => SparseProbe::Radial {
                    k_rows: [map(&k_rows[0]), map(&k_rows[1])],
                    m_rows: [map(&m_rows[0]), map(&m_rows[1])],
                },
            };
            (p.name.clone(), kind)
        })
        .collect();
    Ok(FullModel {
        system: SparseGearSystem {
            name: format!("{}_full", red.name),
            mass: m,
            stiffness: k,
            rayleigh_alpha_per_s: red.rayleigh_alpha_per_s,
            rayleigh_beta_s: red.rayleigh_beta_s,
            load: map(&red.load),
            meshes,
            probes,
        },
        other_dofs: np,
        body_dofs: ng,
    })
}
