//! Parametric axisymmetric gear bodies, meshed with hexahedra (hex8 or hex20)
//! by revolving a block-structured (r, z) profile about the z axis.
//!
//! A profile block spans `r_m[0]..r_m[last]` with radial node lines `r_m`, and
//! axial node lines `z_inner_m` at its inner radius and `z_outer_m` at its outer
//! radius, linearly interpolated between (a tapered web). Blocks that touch share
//! nodes where their node lines coincide; the caller chooses lines that match.
//! Reference coordinates map as xi -> r, eta -> theta, zeta -> z (positive
//! Jacobian). Quadratic mid-edge nodes lie on the true circle.
//!
//! [`seed004_gear_body`] gives the driven gear of seed 004 (Bruzzone & Rosso 2022,
//! section 2.1.2, Figure 3) with a thick or a thin web.

use super::{Element, FacetKind, FacetSet, Mesh};
use crate::error::{Error, Result};
use crate::mesh::element::ElementKind;
use std::collections::HashMap;

/// One block of the (r, z) profile.
#[derive(Debug, Clone)]
pub struct ProfileBlock {
    /// Element set name.
    pub name: String,
    /// Radial node lines [m], increasing, > 0.
    pub r_m: Vec<f64>,
    /// Axial node lines at the inner radius [m], increasing.
    pub z_inner_m: Vec<f64>,
    /// Axial node lines at the outer radius [m], increasing, same count.
    pub z_outer_m: Vec<f64>,
}

/// A named node set defined on the revolved surface `r = const` or `z = const`
/// within a range of the other coordinate.
#[derive(Debug, Clone)]
pub enum SurfaceSet {
    /// Nodes with `r = r_m` and `z_min <= z <= z_max` [m].
    Cylinder {
        /// Set name.
        name: String,
        /// Radius [m].
        r_m: f64,
        /// Axial range [m].
        z_range_m: [f64; 2],
    },
    /// Nodes with `z = z_m` and `r_min <= r <= r_max` [m].
    Plane {
        /// Set name.
        name: String,
        /// Axial position [m].
        z_m: f64,
        /// Radial range [m].
        r_range_m: [f64; 2],
    },
}

/// A body of revolution to be meshed.
#[derive(Debug, Clone)]
pub struct RevolvedBody {
    /// Profile blocks.
    pub blocks: Vec<ProfileBlock>,
    /// Elements around the circumference (>= 3).
    pub n_theta: usize,
    /// `true`: hex20; `false`: hex8.
    pub quadratic: bool,
    /// Named surfaces to export as node and facet sets.
    pub sets: Vec<SurfaceSet>,
}

const TOL: f64 = 1e-9;

fn key(r: f64, z: f64) -> (i64, i64) {
    ((r * 1e8).round() as i64, (z * 1e8).round() as i64)
}

impl RevolvedBody {
    /// Mesh the body. Node ids and element ids are 1-based.
    pub fn mesh(&self) -> Result<Mesh> {
        if self.n_theta < 3 {
            return Err(Error::param("n_theta", "needs at least 3 elements around"));
        }
        let f = if self.quadratic { 2 } else { 1 };
        let kind = if self.quadratic {
            ElementKind::Hex20
        } else {
            ElementKind::Hex8
        };
        let mut pts2: Vec<[f64; 2]> = vec![];
        let mut map2: HashMap<(i64, i64), usize> = HashMap::new();
        // 2-D cells: (block index, lattice ids (f*nr+1) x (f*nz+1) window origin)
        let mut cells: Vec<(usize, Vec<Vec<usize>>)> = vec![];
        for (b, blk) in self.blocks.iter().enumerate() {
            let nr = blk.r_m.len();
            let nz = blk.z_inner_m.len();
            let what = format!("profile block `{}`", blk.name);
            if nr < 2 || nz < 2 || blk.z_outer_m.len() != nz {
                return Err(Error::param(
                    what,
                    "needs >= 2 radial and axial lines, z_inner and z_outer of equal length",
                ));
            }
            if blk.r_m[0] <= 0.0 || blk.r_m.windows(2).any(|w| !(w[1] > w[0])) {
                return Err(Error::param(
                    what,
                    "radial lines must be > 0 and increasing",
                ));
            }
            if blk.z_inner_m.windows(2).any(|w| !(w[1] > w[0]))
                || blk.z_outer_m.windows(2).any(|w| !(w[1] > w[0]))
            {
                return Err(Error::param(what, "axial lines must be increasing"));
            }
            let (r0, r1) = (blk.r_m[0], blk.r_m[nr - 1]);
            let zline = |jj: usize, r: f64| -> f64 {
                let s = (r - r0) / (r1 - r0);
                blk.z_inner_m[jj] + s * (blk.z_outer_m[jj] - blk.z_inner_m[jj])
            };
            let np = f * (nr - 1) + 1;
            let nq = f * (nz - 1) + 1;
            let mut lat = vec![vec![0usize; nq]; np];
            for (p, row) in lat.iter_mut().enumerate() {
                let r = if p % f == 0 {
                    blk.r_m[p / f]
                } else {
                    0.5 * (blk.r_m[p / f] + blk.r_m[p / f + 1])
                };
                for (q, slot) in row.iter_mut().enumerate() {
                    let z = if q % f == 0 {
                        zline(q / f, r)
                    } else {
                        0.5 * (zline(q / f, r) + zline(q / f + 1, r))
                    };
                    let k = key(r, z);
                    *slot = *map2.entry(k).or_insert_with(|| {
                        pts2.push([r, z]);
                        pts2.len() - 1
                    });
                }
            }
            for i in 0..nr - 1 {
                for j in 0..nz - 1 {
                    let w: Vec<Vec<usize>> = (0..=f)
                        .map(|a| (0..=f).map(|c| lat[f * i + a][f * j + c]).collect())
                        .collect();
                    cells.push((b, w));
                }
            }
        }
        let nt = f * self.n_theta;
        let mut mesh = Mesh::default();
        let mut map3: HashMap<(usize, usize), usize> = HashMap::new();
        let refn = kind.reference_nodes();
        let offs: Vec<[usize; 3]> = refn
            .iter()
            .map(|x| {
                [
                    ((x[0] + 1.0) * 0.5 * f as f64).round() as usize,
                    ((x[1] + 1.0) * 0.5 * f as f64).round() as usize,
                    ((x[2] + 1.0) * 0.5 * f as f64).round() as usize,
                ]
            })
            .collect();
        for (b, w) in &cells {
            for k in 0..self.n_theta {
                let mut nodes = Vec::with_capacity(refn.len());
                for o in &offs {
                    let id2 = w[o[0]][o[2]];
                    let t = (f * k + o[1]) % nt;
                    let idx = *map3.entry((id2, t)).or_insert_with(|| {
                        let [r, z] = pts2[id2];
                        let th = 2.0 * std::f64::consts::PI * t as f64 / nt as f64;
                        mesh.nodes.push([r * th.cos(), r * th.sin(), z]);
                        mesh.nodes.len() - 1
                    });
                    nodes.push(idx);
                }
                let e = mesh.elements.len();
                mesh.elements.push(Element {
                    kind,
                    nodes,
                    id: e as u64 + 1,
                });
                mesh.element_sets
                    .entry(self.blocks[*b].name.clone())
                    .or_default()
                    .push(e);
            }
        }
        mesh.node_ids = (1..=mesh.nodes.len() as u64).collect();
        mesh.element_sets
            .insert("body".into(), (0..mesh.elements.len()).collect());
        // named surfaces
        let rz = |p: [f64; 3]| ((p[0] * p[0] + p[1] * p[1]).sqrt(), p[2]);
        let faces: &[([usize; 4], [usize; 4])] = &[
            ([0, 1, 2, 3], [8, 9, 10, 11]),
            ([4, 5, 6, 7], [12, 13, 14, 15]),
            ([0, 1, 5, 4], [8, 17, 12, 16]),
            ([1, 2, 6, 5], [9, 18, 13, 17]),
            ([2, 3, 7, 6], [10, 19, 14, 18]),
            ([3, 0, 4, 7], [11, 16, 15, 19]),
        ];
        for s in &self.sets {
            let (name, pred): (&String, Box<dyn Fn(f64, f64) -> bool>) = match s {
                SurfaceSet::Cylinder {
                    name,
                    r_m,
                    z_range_m,
                } => {
                    let (r0, z0, z1) = (*r_m, z_range_m[0], z_range_m[1]);
                    (
                        name,
                        Box::new(move |r, z| {
                            (r - r0).abs() < TOL && z >= z0 - TOL && z <= z1 + TOL
                        }),
                    )
                }
                SurfaceSet::Plane {
                    name,
                    z_m,
                    r_range_m,
                } => {
                    let (z0, r0, r1) = (*z_m, r_range_m[0], r_range_m[1]);
                    (
                        name,
                        Box::new(move |r, z| {
                            (z - z0).abs() < TOL && r >= r0 - TOL && r <= r1 + TOL
                        }),
                    )
                }
            };
            let mut nodes: Vec<usize> = (0..mesh.nodes.len())
                .filter(|&n| {
                    let (r, z) = rz(mesh.nodes[n]);
                    pred(r, z)
                })
                .collect();
            nodes.sort_unstable();
            if nodes.is_empty() {
                return Err(Error::param(
                    format!("set `{name}`"),
                    "no mesh nodes lie on this surface; put a node line there",
                ));
            }
            let mut seen = std::collections::HashSet::new();
            let mut facets = vec![];
            for e in &mesh.elements {
                for (c, m) in faces {
                    let mut fnodes: Vec<usize> = c.iter().map(|&i| e.nodes[i]).collect();
                    if self.quadratic {
                        fnodes.extend(m.iter().map(|&i| e.nodes[i]));
                    }
                    if fnodes.iter().all(|&n| {
                        let (r, z) = rz(mesh.nodes[n]);
                        pred(r, z)
                    }) {
                        let mut k = fnodes.clone();
                        k.sort_unstable();
                        if seen.insert(k) {
                            facets.push(fnodes);
                        }
                    }
                }
            }
            mesh.node_sets.insert(name.clone(), nodes);
            if !facets.is_empty() {
                let kind = if self.quadratic {
                    FacetKind::Quad8
                } else {
                    FacetKind::Quad4
                };
                mesh.facet_sets
                    .insert(name.clone(), FacetSet { kind, facets });
            }
        }
        mesh.validate("generated mesh")?;
        Ok(mesh)
    }
}

/// Web variant of the seed-004 driven gear.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Web {
    /// Web as wide as the rim: z -12.5..12.5 mm.
    Thick,
    /// Web symmetric about z = 0, 8 mm thick at r = 45 mm falling linearly to 4 mm at r = 120 mm.
    Thin,
}

impl Web {
    /// `thick` or `thin`.
    pub fn name(self) -> &'static str {
        match self {
            Web::Thick => "thick",
            Web::Thin => "thin",
        }
    }
}

/// Mesh resolution of the generated gear body.
#[derive(Debug, Clone, Copy)]
pub struct Resolution {
    /// Elements around the circumference.
    pub n_theta: usize,
    /// Multiplier of the radial and axial divisions (1 = default).
    pub refine: usize,
    /// hex20 (`true`) or hex8.
    pub quadratic: bool,
}

impl Default for Resolution {
    fn default() -> Self {
        Resolution {
            n_theta: 36,
            refine: 1,
            quadratic: true,
        }
    }
}

/// Base radius of the seed-004 gear, `r_b = m z cos(alpha) / 2` [m] (123.33 mm).
pub fn seed004_gear_base_radius_m() -> f64 {
    0.5 * 2.625e-3 * 100.0 * 20f64.to_radians().cos()
}

fn lin(a: f64, b: f64, n: usize) -> Vec<f64> {
    (0..=n).map(|i| a + (b - a) * i as f64 / n as f64).collect()
}

fn merge(parts: &[Vec<f64>]) -> Vec<f64> {
    let mut v: Vec<f64> = parts.iter().flatten().copied().collect();
    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    v.dedup_by(|a, b| (*a - *b).abs() < 1e-12);
    v
}

/// The seed-004 driven gear with its hollow shaft as one body (issue geometry,
/// metres): shaft r 20..30 mm, z -100..100; hub r 30..45, z +-12.5; web r 45..120
/// (thick: z +-12.5; thin: 8 -> 4 mm); rim r 120..131.25 (teeth replaced by the
/// rim up to the pitch circle), z +-12.5. A node line lies on the base circle.
///
/// Node sets: `seat_1` (r = 30 mm, z -100..-90), `seat_2` (z 90..100),
/// `base_circle` (r = r_b, across the rim width), `rim_outer` (r = 131.25 mm).
/// Element sets: `shaft`, `hub`, `web`, `rim`, `body`.
pub fn seed004_gear_body(web: Web, res: Resolution) -> Result<Mesh> {
    if res.refine == 0 {
        return Err(Error::param("refine", "must be >= 1"));
    }
    let k = res.refine;
    let mm = 1e-3;
    let rb = seed004_gear_base_radius_m();
    // through-thickness lines of the web (s in [-1, 1]) and of the hub/rim
    let n_web_t = 2 * k;
    let s: Vec<f64> = lin(-1.0, 1.0, n_web_t);
    let (web_in, web_out, hub_z, rim_z) = match web {
        Web::Thick => {
            let z = lin(-12.5 * mm, 12.5 * mm, 2 * k);
            (z.clone(), z.clone(), z.clone(), z)
        }
        Web::Thin => {
            let wi: Vec<f64> = s.iter().map(|v| v * 4.0 * mm).collect();
            let wo: Vec<f64> = s.iter().map(|v| v * 2.0 * mm).collect();
            let hub = merge(&[
                lin(-12.5 * mm, -4.0 * mm, k),
                wi.clone(),
                lin(4.0 * mm, 12.5 * mm, k),
            ]);
            let rim = merge(&[
                lin(-12.5 * mm, -2.0 * mm, k),
                wo.clone(),
                lin(2.0 * mm, 12.5 * mm, k),
            ]);
            (wi, wo, hub, rim)
        }
    };
    let shaft_z = merge(&[
        lin(-100.0 * mm, -90.0 * mm, k),
        lin(-90.0 * mm, -12.5 * mm, 4 * k),
        hub_z.clone(),
        lin(12.5 * mm, 90.0 * mm, 4 * k),
        lin(90.0 * mm, 100.0 * mm, k),
    ]);
    let blocks = vec![
        ProfileBlock {
            name: "shaft".into(),
            r_m: lin(20.0 * mm, 30.0 * mm, k),
            z_inner_m: shaft_z.clone(),
            z_outer_m: shaft_z,
        },
        ProfileBlock {
            name: "hub".into(),
            r_m: lin(30.0 * mm, 45.0 * mm, k),
            z_inner_m: hub_z.clone(),
            z_outer_m: hub_z,
        },
        ProfileBlock {
            name: "web".into(),
            r_m: lin(45.0 * mm, 120.0 * mm, 6 * k),
            z_inner_m: web_in,
            z_outer_m: web_out,
        },
        ProfileBlock {
            name: "rim".into(),
            r_m: merge(&[lin(120.0 * mm, rb, k), lin(rb, 131.25 * mm, k)]),
            z_inner_m: rim_z.clone(),
            z_outer_m: rim_z,
        },
    ];
    let body = RevolvedBody {
        blocks,
        n_theta: res.n_theta,
        quadratic: res.quadratic,
        sets: vec![
            SurfaceSet::Cylinder {
                name: "seat_1".into(),
                r_m: 30.0 * mm,
                z_range_m: [-100.0 * mm, -90.0 * mm],
            },
            SurfaceSet::Cylinder {
                name: "seat_2".into(),
                r_m: 30.0 * mm,
                z_range_m: [90.0 * mm, 100.0 * mm],
            },
            SurfaceSet::Cylinder {
                name: "base_circle".into(),
                r_m: rb,
                z_range_m: [-12.5 * mm, 12.5 * mm],
            },
            SurfaceSet::Cylinder {
                name: "rim_outer".into(),
                r_m: 131.25 * mm,
                z_range_m: [-12.5 * mm, 12.5 * mm],
            },
        ],
    };
    body.mesh()
}

/// A straight block `[0, lx] x [0, ly] x [0, lz]` [m] with `n = [nx, ny, nz]`
/// elements (hex8, hex20, or tet10 by splitting each hex into six tetrahedra).
/// Node sets `x0` and `x1` hold the faces x = 0 and x = lx. For tests and benchmarks.
pub fn block(l: [f64; 3], n: [usize; 3], kind: ElementKind) -> Result<Mesh> {
    if n.iter().any(|&v| v == 0) || l.iter().any(|&v| !(v > 0.0)) {
        return Err(Error::param(
            "block",
            "lengths must be > 0 and divisions >= 1",
        ));
    }
    let f = match kind {
        ElementKind::Hex8 | ElementKind::Tet4 => 1,
        _ => 2,
    };
    let dims = [f * n[0] + 1, f * n[1] + 1, f * n[2] + 1];
    // nodes (3 coordinates) and elements (up to 6 tets or one hex of 20 node indices
    // per cell), refused before they are allocated
    let cells = n.iter().map(|&v| v as f64).product::<f64>();
    let nodes = dims.iter().map(|&v| v as f64).product::<f64>();
    crate::io::memory::ensure_fits(
        "block",
        32.0 * nodes + 8.0 * 60.0 * cells,
        &format!("{cells:e} cells; give fewer divisions"),
    )?;
    let id = |i: usize, j: usize, k: usize| (k * dims[1] + j) * dims[0] + i;
    let mut mesh = Mesh::default();
    for k in 0..dims[2] {
        for j in 0..dims[1] {
            for i in 0..dims[0] {
                mesh.nodes.push([
                    l[0] * i as f64 / (dims[0] - 1) as f64,
                    l[1] * j as f64 / (dims[1] - 1) as f64,
                    l[2] * k as f64 / (dims[2] - 1) as f64,
                ]);
            }
        }
    }
    let mut used = vec![false; mesh.nodes.len()];
    for k in 0..n[2] {
        for j in 0..n[1] {
            for i in 0..n[0] {
                let at = |a: usize, b: usize, c: usize| id(f * i + a, f * j + b, f * k + c);
                let elems: Vec<(ElementKind, Vec<usize>)> = match kind {
                    ElementKind::Hex8 | ElementKind::Hex20 => {
                        let nodes = kind
                            .reference_nodes()
                            .iter()
                            .map(|x| {
                                let o = |v: f64| ((v + 1.0) * 0.5 * f as f64).round() as usize;
                                at(o(x[0]), o(x[1]), o(x[2]))
                            })
                            .collect();
                        vec![(kind, nodes)]
                    }
                    ElementKind::Tet4 | ElementKind::Tet10 => {
                        // six tetrahedra around the main diagonal (corner 0 -> corner 6)
                        let c = |v: usize| -> [usize; 3] {
                            let h = [
                                [0, 0, 0],
                                [1, 0, 0],
                                [1, 1, 0],
                                [0, 1, 0],
                                [0, 0, 1],
                                [1, 0, 1],
                                [1, 1, 1],
                                [0, 1, 1],
                            ];
                            h[v]
                        };
                        let tets = [
                            [0, 1, 2, 6],
                            [0, 2, 3, 6],
                            [0, 3, 7, 6],
                            [0, 7, 4, 6],
                            [0, 4, 5, 6],
                            [0, 5, 1, 6],
                        ];
                        tets.iter()
                            .map(|t| {
                                let p: Vec<[usize; 3]> = t.iter().map(|&v| c(v)).collect();
                                let mut nodes: Vec<usize> =
                                    p.iter().map(|q| at(f * q[0], f * q[1], f * q[2])).collect();
                                if kind == ElementKind::Tet10 {
                                    for [a, b] in crate::mesh::element::TET10_EDGES {
                                        nodes.push(at(
                                            p[a][0] + p[b][0],
                                            p[a][1] + p[b][1],
                                            p[a][2] + p[b][2],
                                        ));
                                    }
                                }
                                // orient positively
                                let x: Vec<[f64; 3]> =
                                    nodes[..4].iter().map(|&q| mesh.nodes[q]).collect();
                                let d = |a: usize| {
                                    [x[a][0] - x[0][0], x[a][1] - x[0][1], x[a][2] - x[0][2]]
                                };
                                let (u, v, w) = (d(1), d(2), d(3));
                                let det = u[0] * (v[1] * w[2] - v[2] * w[1])
                                    - u[1] * (v[0] * w[2] - v[2] * w[0])
                                    + u[2] * (v[0] * w[1] - v[1] * w[0]);
                                if det < 0.0 {
                                    nodes.swap(1, 2);
                                    if kind == ElementKind::Tet10 {
                                        // edges (0,1)<->(0,2), (1,2) stays, (1,3)<->(2,3)
                                        nodes.swap(4, 6);
                                        nodes.swap(8, 9);
                                    }
                                }
                                (kind, nodes)
                            })
                            .collect()
                    }
                };
                for (kd, nodes) in elems {
                    for &q in &nodes {
                        used[q] = true;
                    }
                    let e = mesh.elements.len();
                    mesh.elements.push(Element {
                        kind: kd,
                        nodes,
                        id: e as u64 + 1,
                    });
                }
            }
        }
    }
    // drop nodes no element uses (face/body centres of the hex20 lattice)
    let mut new_index = vec![usize::MAX; mesh.nodes.len()];
    let mut nodes = vec![];
    for (i, p) in mesh.nodes.iter().enumerate() {
        if used[i] {
            new_index[i] = nodes.len();
            nodes.push(*p);
        }
    }
    for e in &mut mesh.elements {
        for q in &mut e.nodes {
            *q = new_index[*q];
        }
    }
    mesh.nodes = nodes;
    mesh.node_ids = (1..=mesh.nodes.len() as u64).collect();
    let set = |pred: &dyn Fn(&[f64; 3]) -> bool, m: &Mesh| -> Vec<usize> {
        (0..m.nodes.len()).filter(|&i| pred(&m.nodes[i])).collect()
    };
    let x0 = set(&|p| p[0].abs() < 1e-12, &mesh);
    let x1 = set(&|p| (p[0] - l[0]).abs() < 1e-12 * l[0].max(1.0), &mesh);
    mesh.node_sets.insert("x0".into(), x0);
    mesh.node_sets.insert("x1".into(), x1);
    mesh.element_sets
        .insert("body".into(), (0..mesh.elements.len()).collect());
    mesh.validate("block mesh")?;
    Ok(mesh)
}
