//! Isoparametric geometry of solid elements: 4- and 10-node tetrahedra, 8- and
//! 20-node hexahedra (serendipity): node order, shape functions, Jacobians and
//! volumes. The elasticity and mass of an element are in [`crate::fe::element`]; this
//! is what a mesh needs to check its own elements.
//!
//! Node order is the Abaqus/CalculiX order (C3D4, C3D10, C3D8, C3D20); the Gmsh
//! reader permutes into it.
//!
//! - Tet10 mid-edge nodes 4..9 sit on edges (0,1) (1,2) (2,0) (0,3) (1,3) (2,3).
//! - Hex8 corners: (-1,-1,-1) (1,-1,-1) (1,1,-1) (-1,1,-1), then the same at zeta = +1.
//! - Hex20 mid-edge nodes 8..19 on edges (0,1) (1,2) (2,3) (3,0) (4,5) (5,6) (6,7)
//!   (7,4) (0,4) (1,5) (2,6) (3,7).

use super::quadrature::{hex_gauss, tet_4, tet_conical, QuadPoint};
use std::sync::OnceLock;

/// Supported solid element types.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ElementKind {
    /// 4-node linear tetrahedron (C3D4, Gmsh type 4).
    Tet4,
    /// 10-node quadratic tetrahedron (C3D10, Gmsh type 11).
    Tet10,
    /// 8-node trilinear hexahedron (C3D8, Gmsh type 5).
    Hex8,
    /// 20-node serendipity hexahedron (C3D20, Gmsh type 17).
    Hex20,
}

/// Tet10 edges (node pairs) in mid-node order.
pub const TET10_EDGES: [[usize; 2]; 6] = [[0, 1], [1, 2], [2, 0], [0, 3], [1, 3], [2, 3]];
/// Hex20 edges (corner pairs) in mid-node order.
pub const HEX20_EDGES: [[usize; 2]; 12] = [
    [0, 1],
    [1, 2],
    [2, 3],
    [3, 0],
    [4, 5],
    [5, 6],
    [6, 7],
    [7, 4],
    [0, 4],
    [1, 5],
    [2, 6],
    [3, 7],
];
const HEX_CORNERS: [[f64; 3]; 8] = [
    [-1.0, -1.0, -1.0],
    [1.0, -1.0, -1.0],
    [1.0, 1.0, -1.0],
    [-1.0, 1.0, -1.0],
    [-1.0, -1.0, 1.0],
    [1.0, -1.0, 1.0],
    [1.0, 1.0, 1.0],
    [-1.0, 1.0, 1.0],
];

impl ElementKind {
    /// Number of nodes.
    pub fn n_nodes(self) -> usize {
        match self {
            ElementKind::Tet4 => 4,
            ElementKind::Tet10 => 10,
            ElementKind::Hex8 => 8,
            ElementKind::Hex20 => 20,
        }
    }

    /// Abaqus/CalculiX name.
    pub fn abaqus_name(self) -> &'static str {
        match self {
            ElementKind::Tet4 => "C3D4",
            ElementKind::Tet10 => "C3D10",
            ElementKind::Hex8 => "C3D8",
            ElementKind::Hex20 => "C3D20",
        }
    }

    /// Gmsh element type number.
    pub fn gmsh_type(self) -> i32 {
        match self {
            ElementKind::Tet4 => 4,
            ElementKind::Tet10 => 11,
            ElementKind::Hex8 => 5,
            ElementKind::Hex20 => 17,
        }
    }

    /// Reference coordinates of the nodes.
    pub fn reference_nodes(self) -> Vec<[f64; 3]> {
        match self {
            ElementKind::Tet4 | ElementKind::Tet10 => {
                let v = [
                    [0.0, 0.0, 0.0],
                    [1.0, 0.0, 0.0],
                    [0.0, 1.0, 0.0],
                    [0.0, 0.0, 1.0],
                ];
                let mut out = v.to_vec();
                if self == ElementKind::Tet10 {
                    for [a, b] in TET10_EDGES {
                        out.push(mid(v[a], v[b]));
                    }
                }
                out
            }
            ElementKind::Hex8 | ElementKind::Hex20 => {
                let mut out = HEX_CORNERS.to_vec();
                if self == ElementKind::Hex20 {
                    for [a, b] in HEX20_EDGES {
                        out.push(mid(HEX_CORNERS[a], HEX_CORNERS[b]));
                    }
                }
                out
            }
        }
    }

    /// Shape functions `N_a(xi)` and their reference gradients `dN_a/dxi`.
    pub fn shape(self, xi: [f64; 3], n: &mut [f64], dn: &mut [[f64; 3]]) {
        let [x, y, z] = xi;
        match self {
            ElementKind::Tet4 => {
                n[..4].copy_from_slice(&[1.0 - x - y - z, x, y, z]);
                dn[0] = [-1.0, -1.0, -1.0];
                dn[1] = [1.0, 0.0, 0.0];
                dn[2] = [0.0, 1.0, 0.0];
                dn[3] = [0.0, 0.0, 1.0];
            }
            ElementKind::Tet10 => {
                let l = [1.0 - x - y - z, x, y, z];
                let dl = [
                    [-1.0, -1.0, -1.0],
                    [1.0, 0.0, 0.0],
                    [0.0, 1.0, 0.0],
                    [0.0, 0.0, 1.0],
                ];
                for a in 0..4 {
                    n[a] = l[a] * (2.0 * l[a] - 1.0);
                    for d in 0..3 {
                        dn[a][d] = (4.0 * l[a] - 1.0) * dl[a][d];
                    }
                }
                for (k, [a, b]) in TET10_EDGES.iter().enumerate() {
                    n[4 + k] = 4.0 * l[*a] * l[*b];
                    for d in 0..3 {
                        dn[4 + k][d] = 4.0 * (dl[*a][d] * l[*b] + l[*a] * dl[*b][d]);
                    }
                }
            }
            ElementKind::Hex8 => {
                for (a, c) in HEX_CORNERS.iter().enumerate() {
                    let (p, q, r) = (1.0 + c[0] * x, 1.0 + c[1] * y, 1.0 + c[2] * z);
                    n[a] = 0.125 * p * q * r;
                    dn[a] = [
                        0.125 * c[0] * q * r,
                        0.125 * p * c[1] * r,
                        0.125 * p * q * c[2],
                    ];
                }
            }
            ElementKind::Hex20 => {
                for (a, c) in HEX_CORNERS.iter().enumerate() {
                    let (p, q, r) = (1.0 + c[0] * x, 1.0 + c[1] * y, 1.0 + c[2] * z);
                    let s = c[0] * x + c[1] * y + c[2] * z - 2.0;
                    n[a] = 0.125 * p * q * r * s;
                    dn[a] = [
                        0.125 * c[0] * q * r * (s + p),
                        0.125 * c[1] * p * r * (s + q),
                        0.125 * c[2] * p * q * (s + r),
                    ];
                }
                for (k, [a, b]) in HEX20_EDGES.iter().enumerate() {
                    let c = mid(HEX_CORNERS[*a], HEX_CORNERS[*b]);
                    // one coordinate of c is 0: the edge direction
                    let dir = (0..3).find(|&d| c[d] == 0.0).unwrap();
                    let t = [x, y, z];
                    let mut val = 0.25;
                    let mut g = [0.25; 3];
                    for d in 0..3 {
                        let f = if d == dir {
                            1.0 - t[d] * t[d]
                        } else {
                            1.0 + c[d] * t[d]
                        };
                        let df = if d == dir { -2.0 * t[d] } else { c[d] };
                        val *= f;
                        for (e, ge) in g.iter_mut().enumerate() {
                            *ge *= if e == d { df } else { f };
                        }
                    }
                    n[8 + k] = val;
                    dn[8 + k] = g;
                }
            }
        }
    }

    /// Quadrature rule for the stiffness matrix.
    pub fn stiffness_rule(self) -> &'static [QuadPoint] {
        static T4: OnceLock<Vec<QuadPoint>> = OnceLock::new();
        static H2: OnceLock<Vec<QuadPoint>> = OnceLock::new();
        static H3: OnceLock<Vec<QuadPoint>> = OnceLock::new();
        match self {
            ElementKind::Tet4 | ElementKind::Tet10 => T4.get_or_init(tet_4),
            ElementKind::Hex8 => H2.get_or_init(|| hex_gauss(2)),
            ElementKind::Hex20 => H3.get_or_init(|| hex_gauss(3)),
        }
    }

    /// Quadrature rule for the consistent mass matrix (exact for affine elements).
    pub fn mass_rule(self) -> &'static [QuadPoint] {
        static T4: OnceLock<Vec<QuadPoint>> = OnceLock::new();
        static TC: OnceLock<Vec<QuadPoint>> = OnceLock::new();
        static H2: OnceLock<Vec<QuadPoint>> = OnceLock::new();
        static H3: OnceLock<Vec<QuadPoint>> = OnceLock::new();
        match self {
            ElementKind::Tet4 => T4.get_or_init(tet_4),
            ElementKind::Tet10 => TC.get_or_init(|| tet_conical(4)),
            ElementKind::Hex8 => H2.get_or_init(|| hex_gauss(2)),
            ElementKind::Hex20 => H3.get_or_init(|| hex_gauss(3)),
        }
    }
}

fn mid(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        0.5 * (a[0] + b[0]),
        0.5 * (a[1] + b[1]),
        0.5 * (a[2] + b[2]),
    ]
}

/// A quadrature point with a non-positive Jacobian determinant.
#[derive(Debug, Clone, Copy)]
pub struct InvertedElement {
    /// det(J) found [m^3 per reference volume].
    pub det_j: f64,
    /// Reference coordinates of the point.
    pub xi: [f64; 3],
}

/// Physical gradients `dN/dx` and `det J` at `xi`.
pub(crate) fn physical_gradients(
    kind: ElementKind,
    coords: &[[f64; 3]],
    xi: [f64; 3],
    n: &mut [f64],
    dn: &mut [[f64; 3]],
    dx: &mut [[f64; 3]],
) -> Result<f64, InvertedElement> {
    kind.shape(xi, n, dn);
    let nn = kind.n_nodes();
    // J_ij = d x_i / d xi_j
    let mut j = [[0.0; 3]; 3];
    for a in 0..nn {
        for i in 0..3 {
            for k in 0..3 {
                j[i][k] += coords[a][i] * dn[a][k];
            }
        }
    }
    let det = j[0][0] * (j[1][1] * j[2][2] - j[1][2] * j[2][1])
        - j[0][1] * (j[1][0] * j[2][2] - j[1][2] * j[2][0])
        + j[0][2] * (j[1][0] * j[2][1] - j[1][1] * j[2][0]);
    if !(det > 0.0) {
        return Err(InvertedElement { det_j: det, xi });
    }
    // inverse of J
    let inv = [
        [
            (j[1][1] * j[2][2] - j[1][2] * j[2][1]) / det,
            (j[0][2] * j[2][1] - j[0][1] * j[2][2]) / det,
            (j[0][1] * j[1][2] - j[0][2] * j[1][1]) / det,
        ],
        [
            (j[1][2] * j[2][0] - j[1][0] * j[2][2]) / det,
            (j[0][0] * j[2][2] - j[0][2] * j[2][0]) / det,
            (j[0][2] * j[1][0] - j[0][0] * j[1][2]) / det,
        ],
        [
            (j[1][0] * j[2][1] - j[1][1] * j[2][0]) / det,
            (j[0][1] * j[2][0] - j[0][0] * j[2][1]) / det,
            (j[0][0] * j[1][1] - j[0][1] * j[1][0]) / det,
        ],
    ];
    // dN/dx_i = sum_k dN/dxi_k (J^-1)_ki
    for a in 0..nn {
        for i in 0..3 {
            dx[a][i] = (0..3).map(|k| dn[a][k] * inv[k][i]).sum();
        }
    }
    Ok(det)
}

/// Volume [m^3] of an element (sum of det J w over the mass rule).
pub fn element_volume(kind: ElementKind, coords: &[[f64; 3]]) -> Result<f64, InvertedElement> {
    let nn = kind.n_nodes();
    let mut n = vec![0.0; nn];
    let mut dn = vec![[0.0; 3]; nn];
    let mut dx = vec![[0.0; 3]; nn];
    let mut v = 0.0;
    for &(xi, w) in kind.mass_rule() {
        v += w * physical_gradients(kind, coords, xi, &mut n, &mut dn, &mut dx)?;
    }
    Ok(v)
}
