//! Node table and assembly of shaft elements and lumped masses into global
//! matrices (sprs triplets, converted to dense for the small reduced systems).
//!
//! Global DOF of node `i`, local DOF `d` (0..6 = ux, uy, uz, rx, ry, rz): `6 i + d`.

use super::shaft::DiscreteShaft;
use super::timoshenko::{beam_matrices, ShearModel};
use crate::linalg::Matrix;
use sprs::TriMat;

pub use crate::model::DOF_NAMES;

/// Parse a DOF name (`ux`..`rz`).
pub fn dof_index(name: &str) -> Option<usize> {
    DOF_NAMES.iter().position(|d| *d == name)
}

/// A node of the structure.
#[derive(Debug, Clone)]
pub struct Node {
    /// Name (shaft nodes get `<shaft>#<k>` unless named).
    pub name: String,
    /// Position [m].
    pub position_m: [f64; 3],
    /// For a node that carries modal coordinates of a Craig-Bampton body: the
    /// 1-based index of the modal coordinate on its `ux` slot.
    pub modal_first: Option<usize>,
}

/// A beam element recorded for output recovery (internal torque, etc.).
#[derive(Debug, Clone, Copy)]
pub struct BeamRecord {
    /// Global node indices.
    pub nodes: [usize; 2],
    /// Torsional stiffness G J / L [N m/rad].
    pub torsional_stiffness_nm_per_rad: f64,
}

/// Structure being assembled.
#[derive(Debug, Clone, Default)]
pub struct Structure {
    /// All nodes, including virtual (massless) nodes later removed by constraints.
    pub nodes: Vec<Node>,
    /// Beam elements.
    pub beams: Vec<BeamRecord>,
    k: Vec<(usize, usize, f64)>,
    m: Vec<(usize, usize, f64)>,
}

impl Structure {
    /// Empty structure.
    pub fn new() -> Self {
        Self::default()
    }

    /// Number of DOFs (6 per node).
    pub fn ndof(&self) -> usize {
        6 * self.nodes.len()
    }

    /// Index of a node by name.
    pub fn node_index(&self, name: &str) -> Option<usize> {
        self.nodes.iter().position(|n| n.name == name)
    }

    /// Add a node; returns its index.
    pub fn add_node(&mut self, name: impl Into<String>, position_m: [f64; 3]) -> usize {
        self.nodes.push(Node {
            name: name.into(),
            position_m,
            modal_first: None,
        });
        self.nodes.len() - 1
    }

    /// Add a discretised shaft; returns the global indices of its nodes.
    pub fn add_shaft(&mut self, shaft: &DiscreteShaft, shear: ShearModel) -> Vec<usize> {
        let mut ids = Vec::with_capacity(shaft.node_z_m.len());
        for (k, z) in shaft.node_z_m.iter().enumerate() {
            let name = shaft
                .node_names
                .iter()
                .filter(|(_, i)| *i == k)
                .map(|(n, _)| n.clone())
                .next()
                .unwrap_or_else(|| format!("{}#{k}", shaft.name));
            ids.push(self.add_node(name, [shaft.axis_xy_m[0], shaft.axis_xy_m[1], *z]));
        }
        for &(a, b, s) in &shaft.elements {
            let seg = &shaft.segments[s];
            let l = shaft.node_z_m[b] - shaft.node_z_m[a];
            let em = beam_matrices(l, &seg.section, &seg.material, shear);
            let dofs: Vec<usize> = (0..6)
                .map(|d| 6 * ids[a] + d)
                .chain((0..6).map(|d| 6 * ids[b] + d))
                .collect();
            self.add_element(&dofs, &em.stiffness, &em.mass);
            self.beams.push(BeamRecord {
                nodes: [ids[a], ids[b]],
                torsional_stiffness_nm_per_rad: seg.material.shear_modulus_pa()
                    * seg.section.polar_moment_m4()
                    / l,
            });
        }
        ids
    }

    /// Scatter a 12x12 element into the triplets.
    pub fn add_element(&mut self, dofs: &[usize], k: &[[f64; 12]; 12], m: &[[f64; 12]; 12]) {
        for (i, &gi) in dofs.iter().enumerate() {
            for (j, &gj) in dofs.iter().enumerate() {
                if k[i][j] != 0.0 {
                    self.k.push((gi, gj, k[i][j]));
                }
                if m[i][j] != 0.0 {
                    self.m.push((gi, gj, m[i][j]));
                }
            }
        }
    }

    /// Scatter a dense super-element (reduced FE body) on global DOFs `dofs`.
    pub fn add_matrix(&mut self, dofs: &[usize], k: &Matrix, m: &Matrix) {
        for (i, &gi) in dofs.iter().enumerate() {
            for (j, &gj) in dofs.iter().enumerate() {
                if k[(i, j)] != 0.0 {
                    self.k.push((gi, gj, k[(i, j)]));
                }
                if m[(i, j)] != 0.0 {
                    self.m.push((gi, gj, m[(i, j)]));
                }
            }
        }
    }

    /// Lumped mass [kg] and principal inertias `[J_x, J_y, J_z]` [kg m^2] at a node.
    pub fn add_lumped_mass(&mut self, node: usize, mass_kg: f64, inertia_kgm2: [f64; 3]) {
        for d in 0..3 {
            self.m.push((6 * node + d, 6 * node + d, mass_kg));
            self.m
                .push((6 * node + 3 + d, 6 * node + 3 + d, inertia_kgm2[d]));
        }
    }

    /// Grounded spring [N/m or N m/rad] on one DOF.
    pub fn add_grounded_spring(&mut self, dof: usize, k: f64) {
        self.k.push((dof, dof, k));
    }

    /// Assembled stiffness and mass (dense), summed from the sprs triplets.
    pub fn assemble(&self) -> (Matrix, Matrix) {
        let n = self.ndof();
        let to_dense = |trip: &[(usize, usize, f64)]| {
            let mut t = TriMat::new((n, n));
            for &(i, j, v) in trip {
                t.add_triplet(i, j, v);
            }
            let csc: sprs::CsMat<f64> = t.to_csc();
            let mut d = Matrix::zeros(n, n);
            for (v, (i, j)) in csc.iter() {
                d[(i, j)] += *v;
            }
            d
        };
        (to_dense(&self.k), to_dense(&self.m))
    }

    /// Label `node.dof` of a global DOF.
    pub fn dof_label(&self, dof: usize) -> String {
        let n = &self.nodes[dof / 6];
        if let Some(q) = n.modal_first {
            let base = n.name.split('~').next().unwrap_or(&n.name);
            return format!("{}.q{}", base, q + dof % 6);
        }
        format!("{}.{}", n.name, DOF_NAMES[dof % 6])
    }
}
