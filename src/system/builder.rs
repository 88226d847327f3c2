//! From a [`ModelFile`] to an assembled [`GearSystem`]: shafts, discs, RBE arms to the
//! contact points, rigid joints, supports, loads, mesh springs and output probes,
//! all expressed on the free DOFs.

use super::mesh_spring::{line_of_action, Flank, LineOfAction};
use super::model::{GearPairSpec, ModelFile, ProbeSpec};
use super::rbe::DofTransform;
use super::shaft::{Segment, ShaftSpec};
use super::structure::{dof_index, Structure, DOF_NAMES};
use super::timoshenko::{CircularSection, Material, ShearModel};
use crate::error::{Error, Result};
use crate::linalg::{congruence, Matrix};
use crate::tooth::geometry::PairGeometry;
use crate::tooth::tvms::TvmsTable;
use std::collections::BTreeMap;

/// One gear mesh of the assembled system (`Mesh` is the FE mesh, [`crate::mesh::Mesh`]).
#[derive(Debug, Clone)]
pub struct GearMesh {
    /// Pair name.
    pub name: String,
    /// Geometry.
    pub geometry: PairGeometry,
    /// Drive-flank line of action.
    pub drive: LineOfAction,
    /// Coast-flank line of action.
    pub coast: LineOfAction,
    /// Drive-flank deflection functional on free DOFs: `delta_d = g_drive . u` [m].
    pub g_drive: Vec<f64>,
    /// Coast-flank deflection functional: `delta_c = g_coast . u` [m]; loaded when `delta_c > backlash`.
    pub g_coast: Vec<f64>,
    /// Normal backlash [m].
    pub backlash_m: f64,
    /// Viscous damping along the line of action [N s/m] (the file's
    /// `damping_n_s_per_m`).
    pub damping_n_s_per_m: f64,
    /// Mesh stiffness table.
    pub tvms: TvmsTable,
    /// Pinion speed / reference speed [-] (signless kinematic ratio).
    pub speed_ratio: f64,
    /// Node of the pinion.
    pub pinion_node: String,
    /// Node of the gear.
    pub gear_node: String,
    /// Pinion sense of rotation about `+z`.
    pub pinion_rotation: super::mesh_spring::Rotation,
}

/// Kind of an output probe.
#[derive(Debug, Clone)]
pub enum ProbeKind {
    /// A linear functional of the displacements [m, rad or N m].
    Displacement(Vec<f64>),
    /// Support reaction in x and y: `R = K_cf (u + beta v) + M_cf (a + alpha v)`; output `|R|` [N].
    Radial {
        /// Rows of `K` for the x and y reactions.
        k_rows: [Vec<f64>; 2],
        /// Rows of `M`.
        m_rows: [Vec<f64>; 2],
    },
}

/// An output probe.
#[derive(Debug, Clone)]
pub struct Probe {
    /// Column name.
    pub name: String,
    /// What it measures.
    pub kind: ProbeKind,
}

/// An assembled system on its free DOFs.
#[derive(Debug, Clone)]
pub struct GearSystem {
    /// Case name.
    pub name: String,
    /// Mass matrix on free DOFs [kg, kg m, kg m^2].
    pub mass: Matrix,
    /// Structural stiffness (shafts, no mesh springs) on free DOFs.
    pub stiffness: Matrix,
    /// Rayleigh alpha [1/s].
    pub rayleigh_alpha_per_s: f64,
    /// Rayleigh beta [s].
    pub rayleigh_beta_s: f64,
    /// Constant external load on free DOFs [N, N m].
    pub load: Vec<f64>,
    /// Meshes.
    pub meshes: Vec<GearMesh>,
    /// Probes.
    pub probes: Vec<Probe>,
    /// Labels `node.dof` of the free DOFs.
    pub dof_labels: Vec<String>,
    /// The structure (nodes, beams) it was built from.
    pub structure: Structure,
    /// Transformation from independent DOFs to all structure DOFs.
    pub transform: DofTransform,
    /// For each free DOF, its column in `transform`.
    pub free_columns: Vec<usize>,
    /// Reduced solid FE bodies in the system.
    pub fe_bodies: Vec<super::fe_body::FeBodySummary>,
}

fn material(m: &BTreeMap<String, Material>, name: &str, by: &str) -> Result<Material> {
    m.get(name).copied().ok_or_else(|| Error::UnknownName {
        kind: "material",
        name: name.into(),
        by: by.into(),
    })
}

pub use super::tvms_source::build_tvms;

fn pair_geometry(p: &GearPairSpec) -> PairGeometry {
    PairGeometry {
        z1: p.pinion_teeth,
        z2: p.gear_teeth,
        module_m: p.module_m,
        pressure_angle_rad: p.pressure_angle_deg.to_radians(),
        helix_angle_rad: p.helix_angle_deg.to_radians(),
        face_width_m: p.face_width_m,
    }
}

impl GearSystem {
    /// Assemble a model and check that it is restrained (no zero-stiffness mode with
    /// the meshes at their mean stiffness).
    pub fn build(model: &ModelFile) -> Result<Self> {
        let sys = Self::build_unrestrained(model)?;
        sys.check_restrained()?;
        Ok(sys)
    }

    /// Assemble a model that may have rigid-body modes (a structure inside a
    /// torsional model, whose shafts turn).
    pub fn build_unrestrained(model: &ModelFile) -> Result<Self> {
        for (v, key) in [
            (
                model.damping.rayleigh_alpha_per_s,
                "damping.rayleigh_alpha_per_s",
            ),
            (model.damping.rayleigh_beta_s, "damping.rayleigh_beta_s"),
        ] {
            if !(v >= 0.0 && v.is_finite()) {
                return Err(Error::param(
                    key,
                    format!("must be >= 0 and finite, got {v} (a negative Rayleigh coefficient adds energy: the run would diverge)"),
                ));
            }
        }
        let mut mats = BTreeMap::new();
        for (name, m) in &model.materials {
            let mat = Material {
                youngs_modulus_pa: m.youngs_modulus_pa,
                poisson_ratio: m.poisson_ratio,
                density_kg_m3: m.density_kg_m3,
            };
            mat.validate(&format!("materials.{name}"))?;
            mats.insert(name.clone(), mat);
        }
        let mut st = Structure::new();
        let mut node_shaft: Vec<usize> = Vec::new();
        if model.shafts.is_empty() && model.fe_bodies.is_empty() {
            return Err(Error::param(
                "shafts",
                "a model needs at least one shaft or FE body",
            ));
        }
        for (si, s) in model.shafts.iter().enumerate() {
            let what = format!("shafts[{si}] `{}`", s.name);
            let shear = match s.shear.as_str() {
                "timoshenko" => ShearModel::Timoshenko,
                "euler_bernoulli" => ShearModel::EulerBernoulli,
                o => {
                    return Err(Error::param(
                        format!("{what}.shear"),
                        format!("unknown `{o}` (timoshenko, euler_bernoulli)"),
                    ))
                }
            };
            let mut segs = Vec::new();
            for (k, g) in s.segments.iter().enumerate() {
                segs.push(Segment {
                    length_m: g.length_m,
                    section: CircularSection {
                        outer_diameter_m: g.outer_diameter_m,
                        inner_diameter_m: g.inner_diameter_m,
                    },
                    material: material(&mats, &g.material, &format!("{what}.segments[{k}]"))?,
                });
            }
            let spec = ShaftSpec {
                name: s.name.clone(),
                axis_xy_m: s.axis_xy_m,
                z_start_m: s.z_start_m,
                segments: segs,
                named_nodes: s.nodes.iter().map(|(n, z)| (n.clone(), *z)).collect(),
                max_element_length_m: s.max_element_length_m,
            };
            let d = spec.discretise()?;
            for (n, _) in &d.node_names {
                if st.node_index(n).is_some() {
                    return Err(Error::param(
                        format!("{what}.nodes.{n}"),
                        "node name used twice",
                    ));
                }
            }
            let ids = st.add_shaft(&d, shear);
            node_shaft.extend(std::iter::repeat(si).take(ids.len()));
        }
        // solid FE bodies, reduced to their masters
        let mut auto_fixed: Vec<usize> = Vec::new();
        let mut fe_bodies = Vec::new();
        for (bi, b) in model.fe_bodies.iter().enumerate() {
            let what = format!("fe_bodies[{bi}] `{}`", b.name);
            let (red, summary) = if b.reduced.is_some() {
                super::fe_body::read_reduced_body(b, model.base_dir.as_deref(), &what)?
            } else {
                let mat = material(&mats, &b.material, &what)?;
                let iso = crate::fe::material::Isotropic::new(
                    mat.youngs_modulus_pa,
                    mat.poisson_ratio,
                    mat.density_kg_m3,
                )?;
                super::fe_body::reduce_body(b, iso, model.base_dir.as_deref(), &what)?
            };
            let si = model.shafts.len() + bi;
            let mut dofs = Vec::new();
            for m in &red.masters {
                if st.node_index(&m.name).is_some() {
                    return Err(Error::param(
                        format!("{what}.masters `{}`", m.name),
                        "node name used twice",
                    ));
                }
                let p = [
                    m.position_m[0] + b.origin_m[0],
                    m.position_m[1] + b.origin_m[1],
                    m.position_m[2] + b.origin_m[2],
                ];
                let id = st.add_node(m.name.clone(), p);
                node_shaft.push(si);
                dofs.extend((0..6).map(|d| 6 * id + d));
            }
            let nq = red.n_modes;
            for k in 0..nq.div_ceil(6) {
                let id = st.add_node(format!("{}~{k}", b.name), b.origin_m);
                st.nodes[id].modal_first = Some(6 * k + 1);
                node_shaft.push(si);
                for d in 0..6 {
                    if 6 * k + d < nq {
                        dofs.push(6 * id + d);
                    } else {
                        auto_fixed.push(6 * id + d);
                    }
                }
            }
            st.add_matrix(&dofs, &red.stiffness, &red.mass);
            fe_bodies.push(summary);
        }
        let node = |st: &Structure, name: &str, by: &str| {
            st.node_index(name).ok_or_else(|| Error::UnknownName {
                kind: "node",
                name: name.into(),
                by: by.into(),
            })
        };
        for (i, d) in model.discs.iter().enumerate() {
            let what = format!("discs[{i}]");
            let n = node(&st, &d.node, &what)?;
            let mat = material(&mats, &d.material, &what)?;
            if !(d.outer_radius_m > 0.0
                && d.inner_radius_m >= 0.0
                && d.inner_radius_m < d.outer_radius_m)
            {
                return Err(Error::param(
                    format!("{what}.outer_radius_m/inner_radius_m"),
                    "need 0 <= inner < outer",
                ));
            }
            if !(d.width_m > 0.0) {
                return Err(Error::param(format!("{what}.width_m"), "must be positive"));
            }
            let (ro2, ri2) = (d.outer_radius_m.powi(2), d.inner_radius_m.powi(2));
            let m = mat.density_kg_m3 * std::f64::consts::PI * (ro2 - ri2) * d.width_m;
            let jz = 0.5 * m * (ro2 + ri2);
            let jd = m * (3.0 * (ro2 + ri2) + d.width_m.powi(2)) / 12.0;
            st.add_lumped_mass(n, m, [jd, jd, jz]);
        }

        for (i, sp) in model.springs.iter().enumerate() {
            let what = format!("springs[{i}]");
            let n = node(&st, &sp.node, &what)?;
            let di = dof_index(&sp.dof).ok_or_else(|| {
                Error::param(format!("{what}.dof"), format!("unknown DOF `{}`", sp.dof))
            })?;
            if !(sp.stiffness > 0.0 && sp.stiffness.is_finite()) {
                return Err(Error::param(
                    format!("{what}.stiffness"),
                    "must be positive and finite",
                ));
            }
            st.add_grounded_spring(6 * n + di, sp.stiffness);
        }
        // bearings: springs between shaft and housing nodes (or ground)
        let mut bearing_rows: Vec<(String, String, usize, Option<usize>, [f64; 6])> = Vec::new();
        for (i, b) in model.bearings.iter().enumerate() {
            let what = format!("bearings[{i}] `{}`", b.name);
            let k = super::bearing::bearing_stiffness(b, &what)?;
            let ns = node(&st, &b.shaft_node, &what)?;
            let nh = match &b.housing_node {
                Some(h) => Some(node(&st, h, &what)?),
                None => None,
            };
            if nh == Some(ns) {
                return Err(Error::param(
                    format!("{what}.housing_node"),
                    "is the shaft node itself",
                ));
            }
            for (d, &kd) in k.iter().enumerate() {
                if kd == 0.0 {
                    continue;
                }
                match nh {
                    Some(h) => {
                        let km = Matrix::from_fn(2, 2, |a, c| if a == c { kd } else { -kd });
                        st.add_matrix(&[6 * ns + d, 6 * h + d], &km, &Matrix::zeros(2, 2));
                    }
                    None => st.add_grounded_spring(6 * ns + d, kd),
                }
            }
            bearing_rows.push((b.name.clone(), b.shaft_node.clone(), ns, nh, k));
        }
        // gear pairs: contact nodes slaved to the gear nodes by RBE arms
        let mut rbe_links = Vec::new();
        let mut pair_data = Vec::new();
        for (i, p) in model.gear_pairs.iter().enumerate() {
            let what = format!("gear_pairs[{i}] `{}`", p.name);
            let geom = pair_geometry(p);
            geom.validate(&what)?;
            if !(p.backlash_m >= 0.0 && p.backlash_m.is_finite()) {
                return Err(Error::param(format!("{what}.backlash_m"), "must be >= 0"));
            }
            if !(p.damping_n_s_per_m >= 0.0 && p.damping_n_s_per_m.is_finite()) {
                return Err(Error::param(
                    format!("{what}.damping_n_s_per_m"),
                    format!("{} must be >= 0 [N s/m]", p.damping_n_s_per_m),
                ));
            }
            let n1 = node(&st, &p.pinion_node, &what)?;
            let n2 = node(&st, &p.gear_node, &what)?;
            if node_shaft[n1] == node_shaft[n2] {
                return Err(Error::param(
                    format!("{what}.gear_node"),
                    "pinion and gear sit on the same shaft",
                ));
            }
            let x1 = st.nodes[n1].position_m;
            let x2 = st.nodes[n2].position_m;
            let d = ((x2[0] - x1[0]).powi(2) + (x2[1] - x1[1]).powi(2)).sqrt();
            let a = geom.centre_distance_m();
            if (d - a).abs() > 1e-6 * a.max(1e-3) {
                return Err(Error::param(
                    format!("{what}"),
                    format!("shaft axes are {d:.7} m apart but the pair needs centre distance m_n (z1+z2)/(2 cos beta) = {a:.7} m"),
                ));
            }
            let drive =
                line_of_action(x1, x2, &geom, p.pinion_rotation, Flank::Drive, p.right_hand);
            let coast =
                line_of_action(x1, x2, &geom, p.pinion_rotation, Flank::Coast, p.right_hand);
            // the nodes that carry the mesh: the gear nodes, or contact nodes of the
            // same bodies (a master on the rim where the teeth load it)
            let carrier = |name: &Option<String>, axis: usize, key: &str| -> Result<usize> {
                let Some(name) = name else { return Ok(axis) };
                let n = node(&st, name, &format!("{what}.{key}"))?;
                if node_shaft[n] != node_shaft[axis] {
                    return Err(Error::param(
                        format!("{what}.{key}"),
                        format!(
                            "`{name}` is not on the body of `{}`: the contact node must move with the gear it loads",
                            st.nodes[axis].name
                        ),
                    ));
                }
                Ok(n)
            };
            let m1 = carrier(&p.pinion_contact_node, n1, "pinion_contact_node")?;
            let m2 = carrier(&p.gear_contact_node, n2, "gear_contact_node")?;
            let (y1, y2) = (st.nodes[m1].position_m, st.nodes[m2].position_m);
            let c = drive.contact_point_m;
            let c1 = st.add_node(format!("{}.C1", p.name), c);
            let c2 = st.add_node(format!("{}.C2", p.name), c);
            node_shaft.push(node_shaft[n1]);
            node_shaft.push(node_shaft[n2]);
            rbe_links.push((m1, c1, [c[0] - y1[0], c[1] - y1[1], c[2] - y1[2]]));
            rbe_links.push((m2, c2, [c[0] - y2[0], c[1] - y2[1], c[2] - y2[2]]));
            let tvms = build_tvms(&p.tvms, &geom, &what, model.base_dir.as_deref())?;
            pair_data.push((
                p.name.clone(),
                geom,
                drive,
                coast,
                c1,
                c2,
                p.backlash_m,
                tvms,
                n1,
                n2,
            ));
        }

        let nn = st.nodes.len();
        let t_rbe = DofTransform::rbe(nn, &rbe_links)?;
        let mut joints = Vec::new();
        for (i, j) in model.rigid_joints.iter().enumerate() {
            let what = format!("rigid_joints[{i}]");
            joints.push((node(&st, &j.master, &what)?, node(&st, &j.slave, &what)?));
        }
        let t_rj = DofTransform::rigid_joint(&t_rbe.kept, &joints)?;
        let transform = t_rbe.then(&t_rj);

        let (k_full, m_full) = st.assemble();
        let k_ind = congruence(&transform.t, &k_full);
        let m_ind = congruence(&transform.t, &m_full);
        let nind = transform.n_independent();

        // supports
        let mut fixed = vec![false; nind];
        let col_of = |g: usize| transform.kept.iter().position(|&k| k == g);
        for &g in &auto_fixed {
            if let Some(c) = col_of(g) {
                fixed[c] = true;
            }
        }
        for (i, s) in model.supports.iter().enumerate() {
            let what = format!("supports[{i}]");
            let n = node(&st, &s.node, &what)?;
            for d in &s.fixed {
                let di = dof_index(d).ok_or_else(|| {
                    Error::param(
                        format!("{what}.fixed"),
                        format!("unknown DOF `{d}` (ux uy uz rx ry rz)"),
                    )
                })?;
                let c = col_of(6 * n + di).ok_or_else(|| {
                    Error::param(
                        format!("{what}.fixed"),
                        format!(
                            "{}.{d} is a slave DOF of an RBE or rigid joint; fix its master",
                            s.node
                        ),
                    )
                })?;
                fixed[c] = true;
            }
        }
        let free: Vec<usize> = (0..nind).filter(|&c| !fixed[c]).collect();
        let fixed_cols: Vec<usize> = (0..nind).filter(|&c| fixed[c]).collect();
        let nf = free.len();
        let sub = |a: &Matrix, rows: &[usize], cols: &[usize]| {
            Matrix::from_fn(rows.len(), cols.len(), |i, j| a[(rows[i], cols[j])])
        };
        let mass = sub(&m_ind, &free, &free);
        let stiffness = sub(&k_ind, &free, &free);
        let dof_labels: Vec<String> = free
            .iter()
            .map(|&c| st.dof_label(transform.kept[c]))
            .collect();
        for i in 0..nf {
            if !(mass[(i, i)] > 0.0) {
                return Err(Error::Mechanism {
                    dof: format!("{} (it carries no mass)", dof_labels[i]),
                });
            }
        }
        // functional on all structure DOFs -> free DOFs: (T^T r) restricted to free
        let to_free = |r: &[f64]| -> Vec<f64> {
            let tr = crate::linalg::matvec_t(&transform.t, r);
            free.iter().map(|&c| tr[c]).collect()
        };

        let mut load_full = vec![0.0; st.ndof()];
        for (i, l) in model.loads.iter().enumerate() {
            let what = format!("loads[{i}]");
            let n = node(&st, &l.node, &what)?;
            let di = dof_index(&l.dof).ok_or_else(|| {
                Error::param(format!("{what}.dof"), format!("unknown DOF `{}`", l.dof))
            })?;
            if !l.value.is_finite() {
                return Err(Error::param(format!("{what}.value"), "must be finite"));
            }
            load_full[6 * n + di] += l.value;
        }
        let load = to_free(&load_full);

        // meshes
        let mut meshes = Vec::new();
        for ((name, geom, drive, coast, c1, c2, backlash, tvms, _n1, _n2), spec) in
            pair_data.iter().zip(&model.gear_pairs)
        {
            let g = |loa: &LineOfAction| {
                let mut r = vec![0.0; st.ndof()];
                for i in 0..3 {
                    r[6 * c1 + i] += loa.normal[i];
                    r[6 * c2 + i] -= loa.normal[i];
                }
                to_free(&r)
            };
            meshes.push(GearMesh {
                name: name.clone(),
                geometry: *geom,
                drive: *drive,
                coast: *coast,
                g_drive: g(drive),
                g_coast: g(coast),
                backlash_m: *backlash,
                damping_n_s_per_m: spec.damping_n_s_per_m,
                tvms: tvms.clone(),
                speed_ratio: 1.0,
                pinion_node: spec.pinion_node.clone(),
                gear_node: spec.gear_node.clone(),
                pinion_rotation: spec.pinion_rotation,
            });
        }
        // kinematic speed ratios: breadth-first from the first pair's pinion shaft
        if !meshes.is_empty() {
            let mut shaft_speed: BTreeMap<usize, f64> = BTreeMap::new();
            shaft_speed.insert(node_shaft[pair_data[0].8], 1.0);
            for _ in 0..pair_data.len() {
                for pd in &pair_data {
                    let (s1, s2) = (node_shaft[pd.8], node_shaft[pd.9]);
                    let r = pd.1.ratio();
                    if let Some(&w) = shaft_speed.get(&s1) {
                        shaft_speed.entry(s2).or_insert(w / r);
                    } else if let Some(&w) = shaft_speed.get(&s2) {
                        shaft_speed.entry(s1).or_insert(w * r);
                    }
                }
            }
            for (m, pd) in meshes.iter_mut().zip(&pair_data) {
                m.speed_ratio = *shaft_speed.get(&node_shaft[pd.8]).ok_or_else(|| {
                    Error::param(
                        format!("gear_pairs `{}`", pd.0),
                        "not connected by gears to the first pair: its speed is unknown",
                    )
                })?;
            }
        }

        // probes
        let mut probes = Vec::new();
        for (i, p) in model.probes.iter().enumerate() {
            let what = format!("probes[{i}] `{}`", p.name());
            if let ProbeSpec::BearingRadialForce { node: pn, .. } = p {
                if let Some((_, _, ns, nh, k)) =
                    bearing_rows.iter().find(|b| b.0 == *pn || b.1 == *pn)
                {
                    // spring force k_r (u_shaft - u_housing) in x and y
                    let mut k_rows: [Vec<f64>; 2] = [vec![], vec![]];
                    for (d, row) in k_rows.iter_mut().enumerate() {
                        let mut r = vec![0.0; st.ndof()];
                        r[6 * ns + d] = k[d];
                        if let Some(h) = nh {
                            r[6 * h + d] = -k[d];
                        }
                        *row = to_free(&r);
                    }
                    let z = vec![0.0; nf];
                    probes.push(Probe {
                        name: p.name().to_string(),
                        kind: ProbeKind::Radial {
                            k_rows,
                            m_rows: [z.clone(), z],
                        },
                    });
                    continue;
                }
            }
            let n = node(&st, p.node(), &what)?;
            let kind = match p {
                ProbeSpec::Displacement { dof: d, .. } => {
                    let di = dof_index(d).ok_or_else(|| {
                        Error::param(format!("{what}.dof"), format!("unknown DOF `{d}`"))
                    })?;
                    let mut r = vec![0.0; st.ndof()];
                    r[6 * n + di] = 1.0;
                    ProbeKind::Displacement(to_free(&r))
                }
                ProbeSpec::ShaftTorque { .. } => {
                    let b = st
                        .beams
                        .iter()
                        .find(|b| b.nodes[0] == n)
                        .or_else(|| st.beams.iter().find(|b| b.nodes[1] == n))
                        .ok_or_else(|| {
                            Error::param(format!("{what}.node"), "no shaft element at this node")
                        })?;
                    let mut r = vec![0.0; st.ndof()];
                    r[6 * b.nodes[1] + 5] += b.torsional_stiffness_nm_per_rad;
                    r[6 * b.nodes[0] + 5] -= b.torsional_stiffness_nm_per_rad;
                    // torque transmitted from the -z side to the +z side: T = -GJ/L (rz_b - rz_a)
                    for v in r.iter_mut() {
                        *v = -*v;
                    }
                    ProbeKind::Displacement(to_free(&r))
                }
                ProbeSpec::TangentialDisplacement { pair: pname, .. } => {
                    let pi = model
                        .gear_pairs
                        .iter()
                        .position(|g| g.name == *pname)
                        .ok_or_else(|| Error::UnknownName {
                            kind: "gear pair",
                            name: pname.clone(),
                            by: what.clone(),
                        })?;
                    let pd = &pair_data[pi];
                    let on_gear = node_shaft[n] == node_shaft[pd.9];
                    let radius = pd.1.pitch_radii_m()[if on_gear { 1 } else { 0 }];
                    let t = pd.2.frame[1];
                    let mut r = vec![0.0; st.ndof()];
                    r[6 * n] = t[0];
                    r[6 * n + 1] = t[1];
                    r[6 * n + 5] = radius;
                    ProbeKind::Displacement(to_free(&r))
                }
                ProbeSpec::BearingRadialForce { .. } => {
                    let mut k_rows: [Vec<f64>; 2] = [vec![], vec![]];
                    let mut m_rows: [Vec<f64>; 2] = [vec![], vec![]];
                    for d in 0..2 {
                        let c = col_of(6 * n + d)
                            .filter(|c| fixed_cols.contains(c))
                            .ok_or_else(|| {
                                Error::param(
                                    format!("{what}.node"),
                                    format!(
                                        "{}.{} is not a fixed DOF: no reaction to report",
                                        p.node(),
                                        DOF_NAMES[d]
                                    ),
                                )
                            })?;
                        k_rows[d] = free.iter().map(|&j| k_ind[(c, j)]).collect();
                        m_rows[d] = free.iter().map(|&j| m_ind[(c, j)]).collect();
                    }
                    ProbeKind::Radial { k_rows, m_rows }
                }
            };
            probes.push(Probe {
                name: p.name().to_string(),
                kind,
            });
        }

        Ok(GearSystem {
            name: model.name.clone(),
            mass,
            stiffness,
            rayleigh_alpha_per_s: model.damping.rayleigh_alpha_per_s,
            rayleigh_beta_s: model.damping.rayleigh_beta_s,
            load,
            meshes,
            probes,
            dof_labels,
            structure: st,
            transform,
            free_columns: free,
            fe_bodies,
        })
    }
}
