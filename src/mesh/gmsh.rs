//! Gmsh MSH 4.1 (ASCII) reader and writer.
//!
//! Reading: `$MeshFormat`, `$PhysicalNames`, `$Entities`, `$Nodes` and
//! `$Elements` are used; other sections are skipped. Volume elements of type 4
//! (tet4), 11 (tet10), 5 (hex8) and 17 (hex20) become [`Element`]s, permuted to
//! the Abaqus node order; physical groups of dimension 3 become element sets and
//! every physical group becomes a node set (the nodes of its elements). Errors
//! name the file and line.
//!
//! Why not the `mshio` crate: it reads only, and its parse errors carry no line
//! number, which the brief requires for malformed input. MSH 4.1 ASCII is a short
//! line-oriented format, so it is parsed here directly.

use super::{Element, FacetKind, FacetSet, Mesh};
use crate::error::{Error, Result};
use crate::mesh::element::ElementKind;
use std::collections::{BTreeMap, HashMap};
use std::fmt::Write as _;

/// Gmsh-to-Abaqus node permutation: `ours[k] = gmsh[PERM[k]]`.
const TET10_FROM_GMSH: [usize; 10] = [0, 1, 2, 3, 4, 5, 6, 7, 9, 8];
const HEX20_FROM_GMSH: [usize; 20] = [
    0, 1, 2, 3, 4, 5, 6, 7, 8, 11, 13, 9, 16, 18, 19, 17, 10, 12, 14, 15,
];

fn volume_kind(t: i32) -> Option<ElementKind> {
    Some(match t {
        4 => ElementKind::Tet4,
        11 => ElementKind::Tet10,
        5 => ElementKind::Hex8,
        17 => ElementKind::Hex20,
        _ => return None,
    })
}

fn gmsh_type_name(t: i32) -> &'static str {
    match t {
        6 => "6-node prism",
        7 => "5-node pyramid",
        12 => "27-node hexahedron",
        13 => "18-node prism",
        14 => "14-node pyramid",
        18 => "15-node prism",
        19 => "13-node pyramid",
        29 => "20-node tetrahedron",
        10 => "9-node quadrangle",
        _ => "unsupported type",
    }
}

struct Lines<'a> {
    it: std::iter::Enumerate<std::str::Lines<'a>>,
    file: &'a str,
    line: usize,
}

impl<'a> Lines<'a> {
    fn next(&mut self) -> Result<&'a str> {
        loop {
            match self.it.next() {
                Some((i, l)) => {
                    self.line = i + 1;
                    let t = l.trim();
                    if !t.is_empty() {
                        return Ok(t);
                    }
                }
                None => {
                    return Err(Error::mesh(
                        format!("{}:{}", self.file, self.line + 1),
                        "unexpected end of file",
                    ))
                }
            }
        }
    }
    fn next_nums<T: std::str::FromStr>(&mut self, min: usize, what: &str) -> Result<Vec<T>> {
        let s = self.next()?;
        self.nums(s, min, what)
    }
    fn err(&self, reason: impl Into<String>) -> Error {
        Error::mesh(format!("{}:{}", self.file, self.line), reason)
    }
    fn nums<T: std::str::FromStr>(&self, line: &str, min: usize, what: &str) -> Result<Vec<T>> {
        let v: std::result::Result<Vec<T>, _> =
            line.split_whitespace().map(|t| t.parse::<T>()).collect();
        match v {
            Ok(v) if v.len() >= min => Ok(v),
            Ok(v) => Err(self.err(format!(
                "{what}: expected at least {min} numbers, found {}",
                v.len()
            ))),
            Err(_) => Err(self.err(format!("{what}: not a number in `{}`", truncate(line)))),
        }
    }
}

fn truncate(s: &str) -> String {
    if s.len() > 60 {
        format!(
            "{}...",
            &s[..s.char_indices().nth(60).map(|c| c.0).unwrap_or(s.len())]
        )
    } else {
        s.to_string()
    }
}

/// Parse MSH 4.1 ASCII text. `file` is used in error messages.
pub fn parse(text: &str, file: &str) -> Result<Mesh> {
    let mut l = Lines {
        it: text.lines().enumerate(),
        file,
        line: 0,
    };
    let mut names: HashMap<(i32, i32), String> = HashMap::new();
    let mut entity_phys: HashMap<(i32, i32), Vec<i32>> = HashMap::new();
    let mut mesh = Mesh::default();
    let mut tag_to_index: HashMap<u64, usize> = HashMap::new();
    let mut element_tags: std::collections::HashSet<u64> = std::collections::HashSet::new();
    let mut seen_format = false;
    let mut raw_facets: BTreeMap<String, FacetSet> = BTreeMap::new();
    let mut point_sets: BTreeMap<String, Vec<usize>> = BTreeMap::new();
    loop {
        let head = match l.it.next() {
            Some((i, s)) => {
                l.line = i + 1;
                s.trim()
            }
            None => break,
        };
        if head.is_empty() {
            continue;
        }
        match head {
            "$MeshFormat" => {
                let s = l.next()?;
                let v: Vec<&str> = s.split_whitespace().collect();
                if v.len() < 3 {
                    return Err(l.err("$MeshFormat: expected `version file-type data-size`"));
                }
                if !v[0].starts_with("4.1") {
                    return Err(l.err(format!(
                        "MSH version {} is not supported; save as MSH 4.1",
                        v[0]
                    )));
                }
                if v[1] != "0" {
                    return Err(l.err(
                        "binary MSH is not supported; save as ASCII (Gmsh: Mesh.Binary = 0)",
                    ));
                }
                expect_end(&mut l, "$EndMeshFormat")?;
                seen_format = true;
            }
            "$PhysicalNames" => {
                let n: Vec<usize> = l.next_nums(1, "$PhysicalNames count")?;
                for _ in 0..n[0] {
                    let s = l.next()?;
                    let mut parts = s.splitn(3, char::is_whitespace);
                    let dim = parts.next().and_then(|x| x.parse::<i32>().ok());
                    let tag = parts.next().and_then(|x| x.parse::<i32>().ok());
                    let name = parts.next().map(|x| x.trim().trim_matches('"').to_string());
                    match (dim, tag, name) {
                        (Some(d), Some(t), Some(n)) if !n.is_empty() => {
                            names.insert((d, t), n);
                        }
                        _ => return Err(l.err("physical name: expected `dim tag \"name\"`")),
                    }
                }
                expect_end(&mut l, "$EndPhysicalNames")?;
            }
            "$Entities" => {
                let c: Vec<usize> = l.next_nums(4, "$Entities counts")?;
                for dim in 0..4 {
                    for _ in 0..c[dim] {
                        let s = l.next()?;
                        let v: Vec<f64> = l.nums(s, if dim == 0 { 5 } else { 8 }, "entity")?;
                        let tag = v[0] as i32;
                        let at = if dim == 0 { 4 } else { 7 };
                        let npf = v[at];
                        if !(npf >= 0.0 && npf.fract() == 0.0 && npf <= (v.len() - at - 1) as f64) {
                            return Err(l.err("entity: fewer physical tags than announced"));
                        }
                        let np = npf as usize;
                        if v.len() < at + 1 + np {
                            return Err(l.err("entity: fewer physical tags than announced"));
                        }
                        let phys: Vec<i32> =
                            v[at + 1..at + 1 + np].iter().map(|&x| x as i32).collect();
                        entity_phys.insert((dim as i32, tag), phys);
                    }
                }
                expect_end(&mut l, "$EndEntities")?;
            }
            "$Nodes" => {
                let h: Vec<u64> = l.next_nums(4, "$Nodes header")?;
                let blocks = h[0];
                mesh.nodes.reserve((h[1] as usize).min(text.len() / 8));
                for _ in 0..blocks {
                    let b: Vec<i64> = l.next_nums(4, "node block header")?;
                    let parametric = b[2] != 0;
                    let n = b[3] as usize;
                    let mut tags = Vec::with_capacity(n.min(text.len() / 2));
                    for _ in 0..n {
                        let t: Vec<u64> = l.next_nums(1, "node tag")?;
                        tags.push(t[0]);
                    }
                    for &t in &tags {
                        let x: Vec<f64> = l.next_nums(3, "node coordinates")?;
                        if !x[..3].iter().all(|v| v.is_finite()) {
                            return Err(l.err(format!("node {t}: non-finite coordinate")));
                        }
                        let _ = parametric;
                        if tag_to_index.insert(t, mesh.nodes.len()).is_some() {
                            return Err(l.err(format!("node tag {t} defined twice")));
                        }
                        mesh.nodes.push([x[0], x[1], x[2]]);
                        mesh.node_ids.push(t);
                    }
                }
                expect_end(&mut l, "$EndNodes")?;
            }
            "$Elements" => {
                let h: Vec<u64> = l.next_nums(4, "$Elements header")?;
                for _ in 0..h[0] {
                    let b: Vec<i64> = l.next_nums(4, "element block header")?;
                    let (dim, etag, ty, n) = (b[0] as i32, b[1] as i32, b[2] as i32, b[3] as usize);
                    let phys = entity_phys.get(&(dim, etag)).cloned().unwrap_or_default();
                    let pnames: Vec<String> = phys
                        .iter()
                        .map(|p| {
                            names
                                .get(&(dim, *p))
                                .cloned()
                                .unwrap_or_else(|| format!("physical_{dim}_{p}"))
                        })
                        .collect();
                    let vk = volume_kind(ty);
                    let fk = FacetKind::from_gmsh(ty);
                    if vk.is_none() && fk.is_none() {
                        if dim == 3 || !pnames.is_empty() {
                            return Err(l.err(format!(
                                "Gmsh element type {ty} ({}) is not supported; supported volume types: 4 (tet4), 11 (tet10), 5 (hex8), 17 (hex20)",
                                gmsh_type_name(ty)
                            )));
                        }
                    }
                    let nn = vk
                        .map(|k| k.n_nodes())
                        .or(fk.map(|k| k.n_nodes()))
                        .unwrap_or(0);
                    for _ in 0..n {
                        let s = l.next()?;
                        if vk.is_none() && (fk.is_none() || pnames.is_empty()) {
                            continue; // unclassified lower-dimensional element
                        }
                        let v: Vec<u64> = l.nums(s, 1 + nn, "element")?;
                        if v.len() != 1 + nn {
                            return Err(l.err(format!(
                                "element {}: expected {nn} node tags, found {}",
                                v[0],
                                v.len() - 1
                            )));
                        }
                        if !element_tags.insert(v[0]) {
                            return Err(l.err(format!("element tag {} defined twice", v[0])));
                        }
                        let mut idx = Vec::with_capacity(nn);
                        for &t in &v[1..] {
                            match tag_to_index.get(&t) {
                                Some(&i) => idx.push(i),
                                None => {
                                    return Err(l.err(format!(
                                        "element {}: node tag {t} is not defined in $Nodes",
                                        v[0]
                                    )))
                                }
                            }
                        }
                        if let Some(kind) = vk {
                            let nodes: Vec<usize> = match kind {
                                ElementKind::Tet10 => {
                                    TET10_FROM_GMSH.iter().map(|&k| idx[k]).collect()
                                }
                                ElementKind::Hex20 => {
                                    HEX20_FROM_GMSH.iter().map(|&k| idx[k]).collect()
                                }
                                _ => idx,
                            };
                            let e = mesh.elements.len();
                            mesh.elements.push(Element {
                                kind,
                                nodes,
                                id: v[0],
                            });
                            for p in &pnames {
                                mesh.element_sets.entry(p.clone()).or_default().push(e);
                            }
                        } else if fk == Some(FacetKind::Point) {
                            for p in &pnames {
                                point_sets.entry(p.clone()).or_default().push(idx[0]);
                            }
                        } else if let Some(kind) = fk {
                            for p in &pnames {
                                let fs = raw_facets.entry(p.clone()).or_insert(FacetSet {
                                    kind,
                                    facets: vec![],
                                });
                                if fs.kind != kind {
                                    return Err(l.err(format!("physical group `{p}` mixes element types; use one type per group")));
                                }
                                fs.facets.push(idx.clone());
                            }
                        }
                    }
                }
                expect_end(&mut l, "$EndElements")?;
            }
            s if s.starts_with('$') => {
                // skip an unknown section
                let end = format!("$End{}", &s[1..]);
                loop {
                    if l.next()? == end {
                        break;
                    }
                }
            }
            other => {
                return Err(l.err(format!(
                    "expected a section header like `$Nodes`, found `{}`",
                    truncate(other)
                )))
            }
        }
    }
    if !seen_format {
        return Err(Error::mesh(
            format!("{file}:1"),
            "not a Gmsh file: no $MeshFormat section",
        ));
    }
    // element order by id (Gmsh writes elements entity by entity)
    let mut order: Vec<usize> = (0..mesh.elements.len()).collect();
    order.sort_by_key(|&e| mesh.elements[e].id);
    if order.windows(2).any(|w| w[0] > w[1]) {
        let mut new_of_old = vec![0; order.len()];
        for (new, &old) in order.iter().enumerate() {
            new_of_old[old] = new;
        }
        let old = std::mem::take(&mut mesh.elements);
        let mut slots: Vec<Option<Element>> = old.into_iter().map(Some).collect();
        mesh.elements = order.iter().map(|&o| slots[o].take().unwrap()).collect();
        for v in mesh.element_sets.values_mut() {
            for e in v.iter_mut() {
                *e = new_of_old[*e];
            }
            v.sort_unstable();
        }
    }
    // element sets also define node sets
    for (name, els) in &mesh.element_sets {
        let mut v: Vec<usize> = els
            .iter()
            .flat_map(|&e| mesh.elements[e].nodes.iter().copied())
            .collect();
        v.sort_unstable();
        v.dedup();
        mesh.node_sets.insert(name.clone(), v);
    }
    mesh.facet_sets = raw_facets;
    mesh.node_sets_from_facets();
    for (name, mut v) in point_sets {
        let e = mesh.node_sets.entry(name).or_default();
        e.append(&mut v);
        e.sort_unstable();
        e.dedup();
    }
    Ok(mesh)
}

fn expect_end(l: &mut Lines, end: &str) -> Result<()> {
    let s = l.next()?;
    if s != end {
        return Err(l.err(format!("expected `{end}`, found `{}`", truncate(s))));
    }
    Ok(())
}

/// Write a mesh as MSH 4.1 ASCII. Element sets become physical volumes, facet
/// sets physical surfaces/curves, node sets without facets physical points
/// (one point element per node). Node coordinates are written in metres.
pub fn write(mesh: &Mesh) -> String {
    let mut s = String::new();
    s.push_str("$MeshFormat\n4.1 0 8\n$EndMeshFormat\n");
    // physical groups
    let mut phys: Vec<(i32, i32, String)> = vec![];
    let mut next = 1;
    let mut esets: Vec<(&String, &Vec<usize>)> = mesh.element_sets.iter().collect();
    esets.sort();
    for (n, _) in &esets {
        phys.push((3, next, (*n).clone()));
        next += 1;
    }
    let fsets: Vec<(&String, &FacetSet)> = mesh
        .facet_sets
        .iter()
        .filter(|f| f.1.kind.dim() > 0)
        .collect();
    for (n, f) in &fsets {
        phys.push((f.kind.dim(), next, (*n).clone()));
        next += 1;
    }
    let nsets: Vec<(&String, &Vec<usize>)> = mesh
        .node_sets
        .iter()
        .filter(|(n, v)| {
            !v.is_empty() && !fsets.iter().any(|f| f.0 == *n) && !mesh.element_sets.contains_key(*n)
        })
        .collect();
    for (n, _) in &nsets {
        phys.push((0, next, (*n).clone()));
        next += 1;
    }
    let _ = writeln!(s, "$PhysicalNames\n{}", phys.len());
    for (d, t, n) in &phys {
        let _ = writeln!(s, "{d} {t} \"{n}\"");
    }
    s.push_str("$EndPhysicalNames\n");
    // volume entities: one per distinct combination of element sets
    let mut membership: Vec<Vec<i32>> = vec![vec![]; mesh.elements.len()];
    for (k, (_, els)) in esets.iter().enumerate() {
        for &e in els.iter() {
            membership[e].push(1 + k as i32);
        }
    }
    let mut groups: BTreeMap<Vec<i32>, Vec<usize>> = BTreeMap::new();
    for (e, m) in membership.into_iter().enumerate() {
        groups.entry(m).or_default().push(e);
    }
    let bbox = |ids: &mut dyn Iterator<Item = usize>| {
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for i in ids {
            for d in 0..3 {
                lo[d] = lo[d].min(mesh.nodes[i][d]);
                hi[d] = hi[d].max(mesh.nodes[i][d]);
            }
        }
        (lo, hi)
    };
    let fmt_tags = |t: &[i32]| {
        t.iter()
            .map(|x| x.to_string())
            .collect::<Vec<_>>()
            .join(" ")
    };
    let _ = writeln!(
        s,
        "$Entities\n{} {} {} {}",
        nsets.len(),
        fsets.iter().filter(|f| f.1.kind.dim() == 1).count(),
        fsets.iter().filter(|f| f.1.kind.dim() == 2).count(),
        groups.len()
    );
    let mut point_tag = 1;
    for (k, (_, set)) in nsets.iter().enumerate() {
        let p = mesh.nodes[set.first().copied().unwrap_or(0)];
        let tag = phys
            .iter()
            .find(|x| x.2 == *nsets[k].0 && x.0 == 0)
            .unwrap()
            .1;
        let _ = writeln!(
            s,
            "{point_tag} {:.17e} {:.17e} {:.17e} 1 {tag}",
            p[0], p[1], p[2]
        );
        point_tag += 1;
    }
    for dim in [1, 2] {
        let mut etag = 1;
        for (n, f) in fsets.iter().filter(|f| f.1.kind.dim() == dim) {
            let tag = phys.iter().find(|x| x.2 == **n && x.0 == dim).unwrap().1;
            let (lo, hi) = bbox(&mut f.facets.iter().flatten().copied());
            let _ = writeln!(
                s,
                "{etag} {:.17e} {:.17e} {:.17e} {:.17e} {:.17e} {:.17e} 1 {tag} 0",
                lo[0], lo[1], lo[2], hi[0], hi[1], hi[2]
            );
            etag += 1;
        }
    }
    for (k, (m, els)) in groups.iter().enumerate() {
        let (lo, hi) = bbox(
            &mut els
                .iter()
                .flat_map(|&e| mesh.elements[e].nodes.iter().copied()),
        );
        let _ = writeln!(
            s,
            "{} {:.17e} {:.17e} {:.17e} {:.17e} {:.17e} {:.17e} {} {} 0",
            k + 1,
            lo[0],
            lo[1],
            lo[2],
            hi[0],
            hi[1],
            hi[2],
            m.len(),
            fmt_tags(m)
        );
    }
    s.push_str("$EndEntities\n");
    // nodes: one block on volume entity 1
    let nn = mesh.nodes.len();
    let tag_of = |i: usize| mesh.node_ids.get(i).copied().unwrap_or(i as u64 + 1);
    let (mn, mx) = (0..nn)
        .map(tag_of)
        .fold((u64::MAX, 0), |(a, b), t| (a.min(t), b.max(t)));
    let _ = writeln!(s, "$Nodes\n1 {nn} {mn} {mx}\n3 1 0 {nn}");
    for i in 0..nn {
        let _ = writeln!(s, "{}", tag_of(i));
    }
    for p in &mesh.nodes {
        let _ = writeln!(s, "{:.17e} {:.17e} {:.17e}", p[0], p[1], p[2]);
    }
    s.push_str("$EndNodes\n");
    // elements
    let n_facets: usize = fsets.iter().map(|f| f.1.facets.len()).sum::<usize>()
        + nsets.iter().map(|n| n.1.len()).sum::<usize>();
    let total = n_facets + mesh.elements.len();
    let nblocks = nsets.len()
        + fsets.len()
        + groups
            .values()
            .map(|els| {
                let mut kinds: Vec<i32> = els
                    .iter()
                    .map(|&e| mesh.elements[e].kind.gmsh_type())
                    .collect();
                kinds.sort();
                kinds.dedup();
                kinds.len()
            })
            .sum::<usize>();
    let max_id = mesh.elements.iter().map(|e| e.id).max().unwrap_or(0);
    let _ = writeln!(
        s,
        "$Elements\n{nblocks} {total} 1 {}",
        max_id + n_facets as u64
    );
    let mut tag = max_id + 1;
    for (k, (_, set)) in nsets.iter().enumerate() {
        let _ = writeln!(s, "0 {} 15 {}", k + 1, set.len());
        for &n in set.iter() {
            let _ = writeln!(s, "{tag} {}", tag_of(n));
            tag += 1;
        }
    }
    for dim in [1, 2] {
        for (k, (_, f)) in fsets.iter().filter(|f| f.1.kind.dim() == dim).enumerate() {
            let _ = writeln!(
                s,
                "{dim} {} {} {}",
                k + 1,
                f.kind.gmsh_type(),
                f.facets.len()
            );
            for fa in &f.facets {
                let _ = write!(s, "{tag}");
                for &n in fa {
                    let _ = write!(s, " {}", tag_of(n));
                }
                s.push('\n');
                tag += 1;
            }
        }
    }
    for (k, (_, els)) in groups.iter().enumerate() {
        for kind in [
            ElementKind::Tet4,
            ElementKind::Tet10,
            ElementKind::Hex8,
            ElementKind::Hex20,
        ] {
            let these: Vec<usize> = els
                .iter()
                .copied()
                .filter(|&e| mesh.elements[e].kind == kind)
                .collect();
            if these.is_empty() {
                continue;
            }
            let _ = writeln!(s, "3 {} {} {}", k + 1, kind.gmsh_type(), these.len());
            for e in these {
                let el = &mesh.elements[e];
                let gmsh_order: Vec<usize> = match kind {
                    ElementKind::Tet10 => invert(&TET10_FROM_GMSH)
                        .iter()
                        .map(|&k| el.nodes[k])
                        .collect(),
                    ElementKind::Hex20 => invert(&HEX20_FROM_GMSH)
                        .iter()
                        .map(|&k| el.nodes[k])
                        .collect(),
                    _ => el.nodes.clone(),
                };
                let _ = write!(s, "{}", el.id);
                for n in gmsh_order {
                    let _ = write!(s, " {}", tag_of(n));
                }
                s.push('\n');
            }
        }
    }
    s.push_str("$EndElements\n");
    s
}

/// `inv[PERM[k]] = k`: gmsh[j] = ours[inv[j]].
fn invert<const N: usize>(perm: &[usize; N]) -> [usize; N] {
    let mut inv = [0; N];
    for (k, &p) in perm.iter().enumerate() {
        inv[p] = k;
    }
    inv
}
