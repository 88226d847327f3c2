//! The housing mesher: the tensor grid of walls, boss tiles and feet, the structured
//! hexahedral blocks and the O-grids around the bores (see the parent module's doc).

use super::super::{Element, Mesh};
use super::HousingSpec;
use crate::error::{Error, Result};
use crate::mesh::element::ElementKind;
use std::collections::{BTreeSet, HashMap};

/// An interval of the tensor grid and its element count.
#[derive(Debug, Clone, Copy)]
struct Interval {
    lo: f64,
    hi: f64,
    n: usize,
}

impl Interval {
    fn mid(&self) -> f64 {
        0.5 * (self.lo + self.hi)
    }
}

fn lerp(a: f64, b: f64, t: f64) -> f64 {
    a + (b - a) * t
}

/// Lines of one axis: (position, label); labels of the lines that may not move.
fn intervals(
    mut lines: Vec<(f64, String, bool)>,
    h: f64,
    through: &dyn Fn(f64, f64) -> Option<usize>,
    axis: &str,
) -> Result<Vec<Interval>> {
    lines.sort_by(|a, b| a.0.total_cmp(&b.0));
    // merge lines closer than a third of an element: a movable line (a foot edge)
    // snaps onto its neighbour; two fixed lines that close are an error
    let gap = h / 3.0;
    let mut kept: Vec<(f64, String, bool)> = vec![];
    for l in lines {
        if let Some(last) = kept.last_mut() {
            if l.0 - last.0 < gap {
                if l.0 - last.0 < 1e-12 {
                    if l.2 {
                        *last = l;
                    }
                    continue;
                }
                match (last.2, l.2) {
                    (_, false) => continue,
                    (false, true) => {
                        *last = l;
                        continue;
                    }
                    (true, true) => {
                        return Err(Error::param(
                            "housing",
                            format!(
                                "{axis} = {:.2} mm ({}) and {axis} = {:.2} mm ({}) are only {:.2} mm apart, less than a third of an element ({:.2} mm): move the bore or boss, or lower element_size_m",
                                last.0 * 1e3,
                                last.1,
                                l.0 * 1e3,
                                l.1,
                                (l.0 - last.0) * 1e3,
                                gap * 1e3
                            ),
                        ));
                    }
                }
            }
        }
        kept.push(l);
    }
    Ok(kept
        .windows(2)
        .map(|w| {
            let (lo, hi) = (w[0].0, w[1].0);
            let n = through(lo, hi).unwrap_or_else(|| ((hi - lo) / h).round().max(1.0) as usize);
            Interval { lo, hi, n }
        })
        .collect())
}

/// Bore tile: the rectangle holding one bore's O-grid.
#[derive(Debug, Clone)]
struct Tile {
    bore: usize,
    x: [f64; 2],
    y: [f64; 2],
}

struct Builder {
    nodes: Vec<[f64; 3]>,
    grid: HashMap<(i64, i64, i64), Vec<usize>>,
    q: f64,
    elements: Vec<Element>,
    kind: ElementKind,
}

impl Builder {
    fn node(&mut self, p: [f64; 3]) -> usize {
        let k = [
            (p[0] / self.q).round() as i64,
            (p[1] / self.q).round() as i64,
            (p[2] / self.q).round() as i64,
        ];
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    if let Some(v) = self.grid.get(&(k[0] + dx, k[1] + dy, k[2] + dz)) {
                        for &i in v {
                            let o = self.nodes[i];
                            let d2 = (o[0] - p[0]).powi(2)
                                + (o[1] - p[1]).powi(2)
                                + (o[2] - p[2]).powi(2);
                            if d2 < self.q * self.q {
                                return i;
                            }
                        }
                    }
                }
            }
        }
        let i = self.nodes.len();
        self.nodes.push(p);
        self.grid.entry((k[0], k[1], k[2])).or_default().push(i);
        i
    }

    /// Mesh a structured block of `n = [na, nb, nc]` elements whose lattice
    /// coordinates (element units, half steps for mid-edge nodes) map to space by
    /// `map`; `on_node` sees every node with its lattice coordinates.
    fn block(
        &mut self,
        n: [usize; 3],
        map: &dyn Fn(f64, f64, f64) -> [f64; 3],
        on_node: &mut dyn FnMut(usize, [f64; 3]),
    ) {
        let refs = self.kind.reference_nodes();
        for ic in 0..n[2] {
            for ib in 0..n[1] {
                for ia in 0..n[0] {
                    let loc = |x: [f64; 3], mirror: bool| -> [f64; 3] {
                        let a = 0.5 * (x[0] + 1.0);
                        [
                            ia as f64 + if mirror { 1.0 - a } else { a },
                            ib as f64 + 0.5 * (x[1] + 1.0),
                            ic as f64 + 0.5 * (x[2] + 1.0),
                        ]
                    };
                    // orientation: sign of the triple product of the three edges at corner 0;
                    // a left-handed block is meshed mirrored in its first lattice axis
                    let c: Vec<[f64; 3]> = refs[..8]
                        .iter()
                        .map(|x| {
                            let l = loc(*x, false);
                            map(l[0], l[1], l[2])
                        })
                        .collect();
                    let d = |a: usize, b: usize| {
                        [c[b][0] - c[a][0], c[b][1] - c[a][1], c[b][2] - c[a][2]]
                    };
                    let (u, v, w) = (d(0, 1), d(0, 3), d(0, 4));
                    let det = u[0] * (v[1] * w[2] - v[2] * w[1])
                        - u[1] * (v[0] * w[2] - v[2] * w[0])
                        + u[2] * (v[0] * w[1] - v[1] * w[0]);
                    let mirror = det < 0.0;
                    let mut nodes = Vec::with_capacity(refs.len());
                    for x in &refs {
                        let l = loc(*x, mirror);
                        let p = map(l[0], l[1], l[2]);
                        let id = self.node(p);
                        on_node(id, l);
                        nodes.push(id);
                    }
                    let id = self.elements.len() as u64 + 1;
                    self.elements.push(Element {
                        kind: self.kind,
                        nodes,
                        id,
                    });
                }
            }
        }
    }
}

pub(super) struct Generator<'a> {
    s: &'a HousingSpec,
    xs: Vec<Interval>,
    ys: Vec<Interval>,
    zs: Vec<Interval>,
    tiles: Vec<Tile>,
    outer: [[f64; 2]; 3],
    foot_y: f64,
}

impl<'a> Generator<'a> {
    pub(super) fn new(s: &'a HousingSpec) -> Result<Self> {
        let t = s.wall_m;
        let h = s.element_size_m;
        let layers = s.layers_through_wall;
        let [zw0, zw1] = s.bearing_planes_z_m;
        let outer = [
            [s.inner_x_m[0] - t, s.inner_x_m[1] + t],
            [s.inner_y_m[0] - t, s.inner_y_m[1] + t],
            [zw0 - 0.5 * t, zw1 + 0.5 * t],
        ];
        let foot_y = outer[1][0] - s.foot_height_m;
        // bore tiles: half-sizes 1.15 x the boss radius (at least one element
        // beyond the boss), equal for bores on a common row or column
        let half: Vec<f64> = s
            .bores
            .iter()
            .map(|b| {
                (1.15 * HousingSpec::boss_radius(b)).max(HousingSpec::boss_radius(b) + 0.5 * h)
            })
            .collect();
        let mut tiles = vec![];
        for (i, b) in s.bores.iter().enumerate() {
            let [x, y] = b.centre_xy_m;
            let same =
                |k: usize, j: usize| (s.bores[j].centre_xy_m[k] - b.centre_xy_m[k]).abs() < 1e-9;
            let hx = (0..s.bores.len())
                .filter(|&j| same(0, j))
                .map(|j| half[j])
                .fold(0.0, f64::max);
            let hy = (0..s.bores.len())
                .filter(|&j| same(1, j))
                .map(|j| half[j])
                .fold(0.0, f64::max);
            let hx = hx.min(x - s.inner_x_m[0]).min(s.inner_x_m[1] - x);
            let hy = hy.min(y - s.inner_y_m[0]).min(s.inner_y_m[1] - y);
            tiles.push(Tile {
                bore: i,
                x: [x - hx, x + hx],
                y: [y - hy, y + hy],
            });
        }
        for (i, a) in tiles.iter().enumerate() {
            for b in &tiles[..i] {
                let ox = a.x[0] < b.x[1] - 1e-12 && b.x[0] < a.x[1] - 1e-12;
                let oy = a.y[0] < b.y[1] - 1e-12 && b.y[0] < a.y[1] - 1e-12;
                if ox && oy {
                    return Err(Error::param(
                        format!("housing.bores `{}`", s.bores[a.bore].name),
                        format!(
                            "its boss is too close to the boss of bore `{}` for the block-structured mesh (each boss needs a square of {:.1} mm clear around it); move the bores apart or make the bosses smaller",
                            s.bores[b.bore].name,
                            2.3 * HousingSpec::boss_radius(&s.bores[a.bore]) * 1e3
                        ),
                    ));
                }
            }
        }
        let tile_n = |lo: f64, hi: f64| ((hi - lo) / h).round().max(3.0) as usize;
        let is_tile_x = |lo: f64, hi: f64| {
            tiles
                .iter()
                .any(|t| (t.x[0] - lo).abs() < 1e-12 && (t.x[1] - hi).abs() < 1e-12)
        };
        let is_tile_y = |lo: f64, hi: f64| {
            tiles
                .iter()
                .any(|t| (t.y[0] - lo).abs() < 1e-12 && (t.y[1] - hi).abs() < 1e-12)
        };
        // x lines
        let mut xl = vec![
            (outer[0][0], "outer face".to_string(), true),
            (s.inner_x_m[0], "inner face".to_string(), true),
            (s.inner_x_m[1], "inner face".to_string(), true),
            (outer[0][1], "outer face".to_string(), true),
            (outer[0][0] + s.foot_width_m, "foot edge".to_string(), false),
            (outer[0][1] - s.foot_width_m, "foot edge".to_string(), false),
        ];
        // a foot edge inside a boss square snaps to the nearer side of the square
        for l in xl.iter_mut().filter(|l| !l.2) {
            for tl in &tiles {
                if l.0 > tl.x[0] && l.0 < tl.x[1] {
                    l.0 = if l.0 - tl.x[0] < tl.x[1] - l.0 {
                        tl.x[0]
                    } else {
                        tl.x[1]
                    };
                }
            }
        }
        let mut yl = vec![
            (foot_y, "foot bottom".to_string(), true),
            (outer[1][0], "outer face".to_string(), true),
            (s.inner_y_m[0], "inner face".to_string(), true),
            (s.inner_y_m[1], "inner face".to_string(), true),
            (outer[1][1], "outer face".to_string(), true),
        ];
        for tl in &tiles {
            let nm = &s.bores[tl.bore].name;
            for v in tl.x {
                xl.push((v, format!("boss of bore `{nm}`"), true));
            }
            for v in tl.y {
                yl.push((v, format!("boss of bore `{nm}`"), true));
            }
        }
        let p = s.boss_protrusion_m;
        let mut zl = vec![];
        for zw in [zw0, zw1] {
            zl.push((zw - 0.5 * t - p, "boss end".to_string(), true));
            zl.push((zw - 0.5 * t, "end wall face".to_string(), true));
            zl.push((zw + 0.5 * t, "end wall face".to_string(), true));
            zl.push((zw + 0.5 * t + p, "boss end".to_string(), true));
        }
        zl.push((outer[2][0] + s.foot_width_m, "foot edge".to_string(), false));
        zl.push((outer[2][1] - s.foot_width_m, "foot edge".to_string(), false));
        let wall = |lo: f64, hi: f64, a: [f64; 2], b: [f64; 2]| -> bool {
            ((lo - a[0]).abs() < 1e-12 && (hi - b[0]).abs() < 1e-12)
                || ((lo - b[1]).abs() < 1e-12 && (hi - a[1]).abs() < 1e-12)
        };
        let xs = intervals(
            xl,
            h,
            &|lo, hi| {
                if wall(lo, hi, outer[0], s.inner_x_m) {
                    Some(layers)
                } else if is_tile_x(lo, hi) {
                    Some(tile_n(lo, hi))
                } else {
                    None
                }
            },
            "x",
        )?;
        let ys = intervals(
            yl,
            h,
            &|lo, hi| {
                if wall(lo, hi, outer[1], s.inner_y_m) {
                    Some(layers)
                } else if is_tile_y(lo, hi) {
                    Some(tile_n(lo, hi))
                } else {
                    None
                }
            },
            "y",
        )?;
        let zs = intervals(
            zl,
            h,
            &|lo, hi| {
                let w = [zw0, zw1].iter().any(|zw| {
                    (lo - (zw - 0.5 * t)).abs() < 1e-12 && (hi - (zw + 0.5 * t)).abs() < 1e-12
                });
                w.then_some(layers)
            },
            "z",
        )?;
        // every tile must be exactly one cell
        for tl in &tiles {
            let cells_x = xs
                .iter()
                .filter(|iv| iv.mid() > tl.x[0] && iv.mid() < tl.x[1])
                .count();
            let cells_y = ys
                .iter()
                .filter(|iv| iv.mid() > tl.y[0] && iv.mid() < tl.y[1])
                .count();
            if cells_x != 1 || cells_y != 1 {
                return Err(Error::param(
                    format!("housing.bores `{}`", s.bores[tl.bore].name),
                    "the square around its boss is crossed by the boss square of another bore: bores must either share a row (same y) or a column (same x), or be clear of each other's squares in both directions",
                ));
            }
        }
        Ok(Generator {
            s,
            xs,
            ys,
            zs,
            tiles,
            outer,
            foot_y,
        })
    }

    pub(super) fn run(&self) -> Result<Mesh> {
        let s = self.s;
        let kind = if s.quadratic {
            ElementKind::Hex20
        } else {
            ElementKind::Hex8
        };
        let mut b = Builder {
            nodes: vec![],
            grid: HashMap::new(),
            q: 1e-3
                * s.element_size_m
                    .min(s.wall_m / s.layers_through_wall as f64),
            elements: vec![],
            kind,
        };
        let t = s.wall_m;
        let [zw0, zw1] = s.bearing_planes_z_m;
        let inside = |v: f64, r: [f64; 2]| v > r[0] && v < r[1];
        let cavity_z = [zw0 + 0.5 * t, zw1 - 0.5 * t];
        let mut bore_sets: Vec<[BTreeSet<usize>; 2]> = vec![Default::default(); s.bores.len()];
        let mut feet: BTreeSet<usize> = BTreeSet::new();
        // which end wall (0, 1) a z lies in, or which wall's boss protrusions
        let wall_of =
            |z: f64| -> Option<usize> { [zw0, zw1].iter().position(|zw| (z - zw).abs() < 0.5 * t) };
        let boss_of = |z: f64| -> Option<usize> {
            [zw0, zw1].iter().position(|zw| {
                (z - zw).abs() > 0.5 * t && (z - zw).abs() < 0.5 * t + s.boss_protrusion_m
            })
        };
        for iz in &self.zs {
            let zm = iz.mid();
            for iy in &self.ys {
                let ym = iy.mid();
                for ix in &self.xs {
                    let xm = ix.mid();
                    let tile = self
                        .tiles
                        .iter()
                        .find(|tl| inside(xm, tl.x) && inside(ym, tl.y));
                    if let Some(tl) = tile {
                        let (w, ring_only) = match (wall_of(zm), boss_of(zm)) {
                            (Some(w), _) => (w, false),
                            (None, Some(w)) => (w, true),
                            _ => continue,
                        };
                        self.tile_block(
                            &mut b,
                            tl,
                            *ix,
                            *iy,
                            *iz,
                            ring_only,
                            &mut bore_sets[tl.bore][w],
                        );
                        continue;
                    }
                    let in_outer = inside(xm, self.outer[0])
                        && inside(ym, self.outer[1])
                        && inside(zm, self.outer[2]);
                    let in_cavity =
                        inside(xm, s.inner_x_m) && inside(ym, s.inner_y_m) && inside(zm, cavity_z);
                    let fw = s.foot_width_m;
                    let in_foot = inside(ym, [self.foot_y, self.outer[1][0]])
                        && (xm < self.outer[0][0] + fw || xm > self.outer[0][1] - fw)
                        && (zm < self.outer[2][0] + fw || zm > self.outer[2][1] - fw)
                        && inside(xm, self.outer[0])
                        && inside(zm, self.outer[2]);
                    if (in_outer && !in_cavity) || in_foot {
                        let (xa, ya, za) = (*ix, *iy, *iz);
                        b.block(
                            [ix.n, iy.n, iz.n],
                            &|u, v, w| {
                                [
                                    lerp(xa.lo, xa.hi, u / xa.n as f64),
                                    lerp(ya.lo, ya.hi, v / ya.n as f64),
                                    lerp(za.lo, za.hi, w / za.n as f64),
                                ]
                            },
                            // a foot cell is the single y interval below the bottom
                            // wall: its lattice bottom is the foot's bottom face
                            &mut |id, l| {
                                if in_foot && l[1] == 0.0 {
                                    feet.insert(id);
                                }
                            },
                        );
                    }
                }
            }
        }
        let mut mesh = Mesh {
            node_ids: (1..=b.nodes.len() as u64).collect(),
            nodes: b.nodes,
            elements: b.elements,
            ..Default::default()
        };
        for (i, bore) in s.bores.iter().enumerate() {
            for w in 0..2 {
                mesh.node_sets.insert(
                    format!("{}_{}", bore.name, w + 1),
                    bore_sets[i][w].iter().copied().collect(),
                );
            }
        }
        mesh.node_sets
            .insert("feet".into(), feet.into_iter().collect());
        mesh.element_sets
            .insert("housing".into(), (0..mesh.elements.len()).collect());
        mesh.validate("generated housing")?;
        Ok(mesh)
    }

    /// The O-grid of one bore in one z interval: circumferential lattice index u
    /// around the tile rectangle (counter-clockwise from its lower-left corner),
    /// radial index v (0 on the bore, `n1` on the boss circle, `n1 + n2` on the
    /// rectangle), w through the interval.
    #[allow(clippy::too_many_arguments)]
    fn tile_block(
        &self,
        b: &mut Builder,
        tl: &Tile,
        ix: Interval,
        iy: Interval,
        iz: Interval,
        ring_only: bool,
        set: &mut BTreeSet<usize>,
    ) {
        let s = self.s;
        let bore = &s.bores[tl.bore];
        let (rb, ro) = (bore.radius_m, HousingSpec::boss_radius(bore));
        let [cx, cy] = bore.centre_xy_m;
        let h = s.element_size_m;
        let (nx, ny) = (ix.n, iy.n);
        let ncirc = 2 * (nx + ny);
        let n1 = ((ro - rb) / h).round().max(1.0) as usize;
        let half_min = (0.5 * (tl.x[1] - tl.x[0])).min(0.5 * (tl.y[1] - tl.y[0]));
        let n2 = ((half_min - ro) / h).round().max(1.0) as usize;
        let perimeter = |u: f64| -> [f64; 2] {
            let (fx, fy) = (nx as f64, ny as f64);
            let (x0, x1, y0, y1) = (ix.lo, ix.hi, iy.lo, iy.hi);
            if u <= fx {
                [lerp(x0, x1, u / fx), y0]
            } else if u <= fx + fy {
                [x1, lerp(y0, y1, (u - fx) / fy)]
            } else if u <= 2.0 * fx + fy {
                [lerp(x0, x1, 1.0 - (u - fx - fy) / fx), y1]
            } else {
                [x0, lerp(y0, y1, 1.0 - (u - 2.0 * fx - fy) / fy)]
            }
        };
        let map = |u: f64, v: f64, w: f64| -> [f64; 3] {
            let p = perimeter(u);
            let (dx, dy) = (p[0] - cx, p[1] - cy);
            let r = (dx * dx + dy * dy).sqrt();
            let dir = [dx / r, dy / r];
            let z = lerp(iz.lo, iz.hi, w / iz.n as f64);
            if v <= n1 as f64 {
                let rho = lerp(rb, ro, v / n1 as f64);
                [cx + rho * dir[0], cy + rho * dir[1], z]
            } else {
                let q = [cx + ro * dir[0], cy + ro * dir[1]];
                let f = (v - n1 as f64) / n2 as f64;
                [lerp(q[0], p[0], f), lerp(q[1], p[1], f), z]
            }
        };
        let nv = if ring_only { n1 } else { n1 + n2 };
        b.block([ncirc, nv, iz.n], &map, &mut |id, l| {
            if l[1] == 0.0 {
                set.insert(id);
            }
        });
    }
}
