//! Couplings of a node set of a solid mesh to a 6-DOF master node.
//!
//! - **RBE2** (rigid spider): every slave node moves with the master as a rigid
//!   body, `u_s = u_m + theta_m x (x_s - x_m)`, i.e. `u_s = [I | -[r]x] q_m`
//!   with `r = x_s - x_m` (the rigid-body part of seed 004 Eq. 1). It stiffens the
//!   slave region infinitely.
//! - **RBE3** (load-distributing interpolation): the master motion is the
//!   least-squares rigid fit of the slave translations (equal weights),
//!   `a = mean(u_i)`, `theta = J^-1 sum_i [rho_i]x u_i`,
//!   `J = sum_i (|rho_i|^2 I - rho_i rho_i^T)`, `rho_i = x_i - c`, and
//!   `u_m = a + theta x (x_m - c)`: `q_m = C u_s`. A force on the master is
//!   spread over the slaves as `C^T F`; the coupling adds no stiffness.

use crate::error::{Error, Result};
use crate::linalg::Matrix;
use crate::mesh::Mesh;
use faer::linalg::solvers::Solve;

/// Which coupling ties a node set to its master.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CouplingKind {
    /// Rigid spider.
    Rbe2,
    /// Load-distributing interpolation element.
    Rbe3,
}

impl CouplingKind {
    /// Parse `rbe2` / `rbe3`.
    pub fn from_name(s: &str) -> Option<Self> {
        match s.to_ascii_lowercase().as_str() {
            "rbe2" => Some(CouplingKind::Rbe2),
            "rbe3" => Some(CouplingKind::Rbe3),
            _ => None,
        }
    }
}

/// A master node: 6 DOFs `(ux, uy, uz, rx, ry, rz)` coupled to mesh nodes.
#[derive(Debug, Clone)]
pub struct Master {
    /// Name (becomes the node name in the system model).
    pub name: String,
    /// Position [m] in mesh coordinates.
    pub position_m: [f64; 3],
    /// Coupling type.
    pub kind: CouplingKind,
    /// Slave mesh nodes.
    pub nodes: Vec<usize>,
}

impl Master {
    /// Master at the centroid of the named node set of `mesh`.
    pub fn on_set(mesh: &Mesh, name: &str, set: &str, kind: CouplingKind) -> Result<Master> {
        let nodes = mesh.node_set(set)?.to_vec();
        let position_m = mesh.centroid(&nodes);
        Ok(Master {
            name: name.into(),
            position_m,
            kind,
            nodes,
        })
    }
}

/// `-[r]x`: the 3x3 block mapping a rotation to the displacement at offset `r`.
pub fn minus_skew(r: [f64; 3]) -> [[f64; 3]; 3] {
    [[0.0, r[2], -r[1]], [-r[2], 0.0, r[0]], [r[1], -r[0], 0.0]]
}

/// RBE2 rows: `3 n_s x 6` matrix mapping master DOFs to slave translations.
pub fn rbe2_rows(mesh: &Mesh, m: &Master) -> Matrix {
    let mut r = Matrix::zeros(3 * m.nodes.len(), 6);
    for (k, &n) in m.nodes.iter().enumerate() {
        let d = [
            mesh.nodes[n][0] - m.position_m[0],
            mesh.nodes[n][1] - m.position_m[1],
            mesh.nodes[n][2] - m.position_m[2],
        ];
        let s = minus_skew(d);
        for i in 0..3 {
            r[(3 * k + i, i)] = 1.0;
            for j in 0..3 {
                r[(3 * k + i, 3 + j)] = s[i][j];
            }
        }
    }
    r
}

/// RBE3 weights: `6 x 3 n_s` matrix `C` with `q_m = C u_s` (equal weights).
pub fn rbe3_weights(mesh: &Mesh, m: &Master) -> Result<Matrix> {
    let n = m.nodes.len();
    let c = mesh.centroid(&m.nodes);
    let rho: Vec<[f64; 3]> = m
        .nodes
        .iter()
        .map(|&i| {
            [
                mesh.nodes[i][0] - c[0],
                mesh.nodes[i][1] - c[1],
                mesh.nodes[i][2] - c[2],
            ]
        })
        .collect();
    let mut j = Matrix::zeros(3, 3);
    let mut scale = 0.0;
    for p in &rho {
        let r2 = p[0] * p[0] + p[1] * p[1] + p[2] * p[2];
        scale += r2;
        for a in 0..3 {
            j[(a, a)] += r2;
            for b in 0..3 {
                j[(a, b)] -= p[a] * p[b];
            }
        }
    }
    // J must be invertible: nodes not all on one line
    let evd = j
        .self_adjoint_eigen(faer::Side::Lower)
        .map_err(|e| Error::Numerical(format!("RBE3 `{}`: {e:?}", m.name)))?;
    let smin = (0..3).map(|k| evd.S()[k]).fold(f64::INFINITY, f64::min);
    if !(smin > 1e-10 * scale) || n < 3 {
        return Err(Error::param(
            format!("master `{}`", m.name),
            "RBE3 slave nodes are collinear or too few (< 3): the rotations of the master are undefined",
        ));
    }
    let jinv = j.partial_piv_lu().solve(Matrix::identity(3, 3));
    let d = [
        m.position_m[0] - c[0],
        m.position_m[1] - c[1],
        m.position_m[2] - c[2],
    ];
    let md = minus_skew(d);
    let mut out = Matrix::zeros(6, 3 * n);
    for (k, p) in rho.iter().enumerate() {
        // [rho]x = -minus_skew(rho)
        let ms = minus_skew(*p);
        // rot block = J^-1 [rho]x
        let mut rot = [[0.0; 3]; 3];
        for a in 0..3 {
            for b in 0..3 {
                rot[a][b] = -(0..3).map(|q| jinv[(a, q)] * ms[q][b]).sum::<f64>();
            }
        }
        for a in 0..3 {
            for b in 0..3 {
                out[(3 + a, 3 * k + b)] = rot[a][b];
                // translation: mean + theta x d = mean - [d]x theta
                let t = (0..3).map(|q| md[a][q] * rot[q][b]).sum::<f64>();
                out[(a, 3 * k + b)] = t + if a == b { 1.0 / n as f64 } else { 0.0 };
            }
        }
    }
    Ok(out)
}

/// Parse a master list `NAME:KIND:SET[@x,y,z],...` (KIND `rbe2` or `rbe3`;
/// position [m] defaults to the centroid of the node set).
pub fn parse_masters(mesh: &Mesh, spec: &str) -> Result<Vec<Master>> {
    let mut out = vec![];
    // split on commas that are not inside an @x,y,z position
    let mut items: Vec<String> = vec![];
    for part in spec.split(',') {
        let part = part.trim();
        if part.is_empty() {
            continue;
        }
        let numeric = part.parse::<f64>().is_ok();
        match items.last_mut() {
            Some(last)
                if numeric
                    && last.contains('@')
                    && last
                        .split('@')
                        .nth(1)
                        .map(|p| p.split(',').count() < 3)
                        .unwrap_or(false) =>
            {
                last.push(',');
                last.push_str(part);
            }
            _ => items.push(part.to_string()),
        }
    }
    if items.is_empty() {
        return Err(Error::param(
            "masters",
            "the master set is empty: give NAME:rbe2|rbe3:SET[,...]",
        ));
    }
    for it in items {
        let (main, pos) = match it.split_once('@') {
            Some((a, b)) => (a.to_string(), Some(b.to_string())),
            None => (it.clone(), None),
        };
        let f: Vec<&str> = main.split(':').collect();
        if f.len() != 3 {
            return Err(Error::param(
                "masters",
                format!("`{it}`: expected NAME:rbe2|rbe3:SET[@x,y,z]"),
            ));
        }
        let kind = CouplingKind::from_name(f[1]).ok_or_else(|| {
            Error::param(
                "masters",
                format!("`{it}`: coupling `{}` is not rbe2 or rbe3", f[1]),
            )
        })?;
        let mut m = Master::on_set(mesh, f[0], f[2], kind)?;
        if let Some(p) = pos {
            let v: std::result::Result<Vec<f64>, _> =
                p.split(',').map(|x| x.trim().parse::<f64>()).collect();
            match v {
                Ok(v) if v.len() == 3 && v.iter().all(|x| x.is_finite()) => {
                    m.position_m = [v[0], v[1], v[2]]
                }
                _ => {
                    return Err(Error::param(
                        "masters",
                        format!("`{it}`: position must be @x,y,z in metres"),
                    ))
                }
            }
        }
        out.push(m);
    }
    Ok(out)
}
