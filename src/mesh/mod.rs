//! Solid meshes: nodes [m], volume elements, named node sets, element sets and
//! facet sets (the lower-dimensional physical groups of Gmsh).
//!
//! Readers and writers: [`gmsh`] (MSH 4.1 ASCII), [`abaqus`] (.inp: C3D4, C3D10,
//! C3D8, C3D20). [`generate`] builds axisymmetric gear bodies without any external
//! tool. [`element`] and [`quadrature`] hold the isoparametric geometry of the element
//! kinds (shape functions, Jacobians, volumes), so a mesh checks its own elements
//! without the FE layer above it.

pub mod abaqus;
pub mod element;
pub mod generate;
pub mod gmsh;
pub mod housing;
pub mod quadrature;

use crate::error::{Error, Result};
use element::{element_volume, ElementKind};
use std::collections::BTreeMap;

/// A volume element: kind, node indices (0-based into [`Mesh::nodes`]) in the
/// Abaqus/CalculiX order, and the id it had in its file.
#[derive(Debug, Clone, PartialEq)]
pub struct Element {
    /// Element type.
    pub kind: ElementKind,
    /// Node indices into `Mesh::nodes`.
    pub nodes: Vec<usize>,
    /// Id in the source file (1-based for generated meshes).
    pub id: u64,
}

/// Lower-dimensional element types kept only to define named sets.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FacetKind {
    /// 1-node point (Gmsh 15).
    Point,
    /// 2-node line (Gmsh 1).
    Line2,
    /// 3-node line (Gmsh 8).
    Line3,
    /// 3-node triangle (Gmsh 2).
    Tri3,
    /// 6-node triangle (Gmsh 9).
    Tri6,
    /// 4-node quadrilateral (Gmsh 3).
    Quad4,
    /// 8-node quadrilateral (Gmsh 16).
    Quad8,
}

impl FacetKind {
    /// Gmsh type number.
    pub fn gmsh_type(self) -> i32 {
        match self {
            FacetKind::Point => 15,
            FacetKind::Line2 => 1,
            FacetKind::Line3 => 8,
            FacetKind::Tri3 => 2,
            FacetKind::Tri6 => 9,
            FacetKind::Quad4 => 3,
            FacetKind::Quad8 => 16,
        }
    }
    /// From a Gmsh type number.
    pub fn from_gmsh(t: i32) -> Option<Self> {
        Some(match t {
            15 => FacetKind::Point,
            1 => FacetKind::Line2,
            8 => FacetKind::Line3,
            2 => FacetKind::Tri3,
            9 => FacetKind::Tri6,
            3 => FacetKind::Quad4,
            16 => FacetKind::Quad8,
            _ => return None,
        })
    }
    /// Nodes per facet.
    pub fn n_nodes(self) -> usize {
        match self {
            FacetKind::Point => 1,
            FacetKind::Line2 => 2,
            FacetKind::Line3 => 3,
            FacetKind::Tri3 => 3,
            FacetKind::Tri6 => 6,
            FacetKind::Quad4 => 4,
            FacetKind::Quad8 => 8,
        }
    }
    /// Topological dimension.
    pub fn dim(self) -> i32 {
        match self {
            FacetKind::Point => 0,
            FacetKind::Line2 | FacetKind::Line3 => 1,
            _ => 2,
        }
    }
}

/// Facets of one named lower-dimensional group.
#[derive(Debug, Clone, PartialEq)]
pub struct FacetSet {
    /// Facet type.
    pub kind: FacetKind,
    /// Node indices of each facet.
    pub facets: Vec<Vec<usize>>,
}

/// The factor from a mesh's coordinate unit to metres: `m` 1, `mm` 1e-3; `what`
/// names the parameter in the error (`--mesh-unit`, `fe_bodies[0].mesh_unit`).
pub fn unit_scale(unit: &str, what: &str) -> Result<f64> {
    match unit {
        "m" => Ok(1.0),
        "mm" => Ok(1e-3),
        u => Err(Error::param(what, format!("`{u}`: use m or mm"))),
    }
}

/// The sizes a mesh may span [m] (largest bounding-box side), see
/// [`Mesh::check_extent`]: 10 um to 20 m.
pub const MESH_EXTENT_M: (f64, f64) = (1e-5, 20.0);

/// A solid mesh. Coordinates are in metres.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Mesh {
    /// Node coordinates [m].
    pub nodes: Vec<[f64; 3]>,
    /// Node ids as in the source file (1-based for generated meshes).
    pub node_ids: Vec<u64>,
    /// Volume elements.
    pub elements: Vec<Element>,
    /// Named node sets (sorted, unique node indices).
    pub node_sets: BTreeMap<String, Vec<usize>>,
    /// Named element sets (indices into `elements`).
    pub element_sets: BTreeMap<String, Vec<usize>>,
    /// Named facet sets (surfaces, lines) that define node sets.
    pub facet_sets: BTreeMap<String, FacetSet>,
}

impl Mesh {
    /// Number of displacement DOFs (3 per node).
    pub fn ndof(&self) -> usize {
        3 * self.nodes.len()
    }

    /// A named node set, or an error listing the sets there are.
    pub fn node_set(&self, name: &str) -> Result<&[usize]> {
        match self.node_sets.get(name) {
            Some(s) if !s.is_empty() => Ok(s),
            Some(_) => Err(Error::mesh(format!("node set `{name}`"), "is empty")),
            None => Err(Error::mesh(
                format!("node set `{name}`"),
                format!(
                    "no such physical group / node set; the mesh has: {}",
                    if self.node_sets.is_empty() {
                        "(none)".to_string()
                    } else {
                        self.node_sets
                            .keys()
                            .cloned()
                            .collect::<Vec<_>>()
                            .join(", ")
                    }
                ),
            )),
        }
    }

    /// Derive node sets from facet sets (union of their nodes) where no node set
    /// of that name exists yet.
    pub fn node_sets_from_facets(&mut self) {
        for (name, fs) in &self.facet_sets {
            if self.node_sets.contains_key(name) {
                continue;
            }
            let mut v: Vec<usize> = fs.facets.iter().flatten().copied().collect();
            v.sort_unstable();
            v.dedup();
            self.node_sets.insert(name.clone(), v);
        }
    }

    /// Check connectivity and orientation: every element references existing
    /// nodes and has a positive Jacobian at all quadrature points.
    pub fn validate(&self, source: &str) -> Result<()> {
        if self.elements.is_empty() {
            return Err(Error::mesh(source, "mesh has no supported volume elements"));
        }
        for e in &self.elements {
            if e.nodes.len() != e.kind.n_nodes() {
                return Err(Error::mesh(
                    format!("{source}: element {}", e.id),
                    format!(
                        "{} needs {} nodes, has {}",
                        e.kind.abaqus_name(),
                        e.kind.n_nodes(),
                        e.nodes.len()
                    ),
                ));
            }
            if let Some(&bad) = e.nodes.iter().find(|&&n| n >= self.nodes.len()) {
                return Err(Error::mesh(
                    format!("{source}: element {}", e.id),
                    format!("references node index {bad} outside the node table"),
                ));
            }
            let c: Vec<[f64; 3]> = e.nodes.iter().map(|&n| self.nodes[n]).collect();
            if let Err(inv) = element_volume(e.kind, &c) {
                return Err(Error::mesh(
                    format!("{source}: element {}", e.id),
                    format!(
                        "inverted or degenerate {}: Jacobian determinant {:.3e} <= 0 at reference point ({:.3}, {:.3}, {:.3})",
                        e.kind.abaqus_name(),
                        inv.det_j,
                        inv.xi[0],
                        inv.xi[1],
                        inv.xi[2]
                    ),
                ));
            }
        }
        for (name, set) in &self.node_sets {
            if let Some(&bad) = set.iter().find(|&&n| n >= self.nodes.len()) {
                return Err(Error::mesh(
                    format!("{source}: node set `{name}`"),
                    format!("node index {bad} out of range"),
                ));
            }
        }
        Ok(())
    }

    /// Multiply all coordinates by `factor` (for example 1e-3 for a mesh in mm).
    pub fn scale(&mut self, factor: f64) {
        for p in &mut self.nodes {
            for c in p.iter_mut() {
                *c *= factor;
            }
        }
    }

    /// Refuse a mesh whose largest bounding-box side, in metres after the unit's
    /// `scale`, lies outside [`MESH_EXTENT_M`]: a gear body or housing meshed in mm and
    /// read as m spans hundreds of metres (and the other way round, micrometres), which
    /// would run and give a wrong answer.
    pub fn check_extent(&self, name: &str, scale: f64) -> Result<()> {
        if self.nodes.is_empty() {
            return Ok(());
        }
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for p in &self.nodes {
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        let span = (0..3).map(|k| hi[k] - lo[k]).fold(0.0f64, f64::max);
        let unit = if scale == 1.0 { "m" } else { "mm" };
        if span > MESH_EXTENT_M.1 {
            return Err(Error::mesh(
                name,
                format!(
                    "the mesh spans {span:.4e} m read in {unit}; no gearbox part is that large: \
                     if its coordinates are in mm, give the mesh unit mm (`--mesh-unit mm`, \
                     `mesh_unit = \"mm\"`)"
                ),
            ));
        }
        if span < MESH_EXTENT_M.0 {
            return Err(Error::mesh(
                name,
                format!(
                    "the mesh spans only {span:.4e} m read in {unit}; if its coordinates are \
                     in m, give the mesh unit m"
                ),
            ));
        }
        Ok(())
    }

    /// Total volume [m^3].
    pub fn volume_m3(&self) -> Result<f64> {
        let mut v = 0.0;
        for e in &self.elements {
            let c: Vec<[f64; 3]> = e.nodes.iter().map(|&n| self.nodes[n]).collect();
            v += element_volume(e.kind, &c).map_err(|i| {
                Error::mesh(
                    format!("element {}", e.id),
                    format!("Jacobian {:.3e} <= 0", i.det_j),
                )
            })?;
        }
        Ok(v)
    }

    /// Centroid of a set of nodes [m].
    pub fn centroid(&self, set: &[usize]) -> [f64; 3] {
        let mut c = [0.0; 3];
        for &n in set {
            for d in 0..3 {
                c[d] += self.nodes[n][d];
            }
        }
        let k = set.len().max(1) as f64;
        [c[0] / k, c[1] / k, c[2] / k]
    }

    /// Load a mesh by file extension: `.msh` (Gmsh 4.1 ASCII) or `.inp` (Abaqus).
    /// Coordinates are multiplied by `scale` (1 for metres, 1e-3 for millimetres).
    pub fn load(path: &std::path::Path, scale: f64) -> Result<Mesh> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::Io {
            path: path.display().to_string(),
            source: e,
        })?;
        let name = path.display().to_string();
        let mut mesh = match path.extension().and_then(|e| e.to_str()) {
            Some("msh") => gmsh::parse(&text, &name)?,
            Some("inp") => abaqus::parse_file(&text, path)?,
            _ => {
                return Err(Error::mesh(
                    name,
                    "unknown mesh format: expected a .msh (Gmsh 4.1) or .inp (Abaqus) file",
                ))
            }
        };
        if scale != 1.0 {
            mesh.scale(scale);
        }
        mesh.check_extent(&name, scale)?;
        mesh.validate(&name)?;
        Ok(mesh)
    }
}
