//! Abaqus / CalculiX `.inp` mesh reader (and a writer for CalculiX reference runs).
//!
//! Read: `*NODE`, `*ELEMENT` (TYPE = C3D4, C3D10, C3D8, C3D20 and their `R`
//! variants, read as geometry), `*NSET` and `*ELSET` (with `GENERATE`). Surface
//! and line elements that Gmsh adds for physical groups (CPS3/4/6/8, S3/4/6/8,
//! T3D2/3) are not solid elements: their `ELSET` becomes a node set. Every other
//! keyword is skipped; `*INCLUDE, INPUT=file` is followed when the deck is read from
//! its file ([`parse_file`]). A node or element id defined twice is an error. Errors
//! name the file and line.

use super::{Element, FacetKind, FacetSet, Mesh};
use crate::error::{Error, Result};
use crate::mesh::element::ElementKind;
use std::collections::{BTreeMap, HashMap};
use std::fmt::Write as _;

enum Block {
    None,
    Node(Option<String>),
    Element {
        kind: Kind,
        elset: Option<String>,
        type_name: String,
    },
    Nset {
        name: String,
        generate: bool,
    },
    Elset {
        name: String,
        generate: bool,
    },
}

#[derive(Clone, Copy)]
enum Kind {
    Solid(ElementKind),
    Facet(FacetKind),
}

fn kind_of(t: &str) -> Option<Kind> {
    Some(match t {
        "C3D4" => Kind::Solid(ElementKind::Tet4),
        "C3D10" | "C3D10R" => Kind::Solid(ElementKind::Tet10),
        "C3D8" | "C3D8R" => Kind::Solid(ElementKind::Hex8),
        "C3D20" | "C3D20R" => Kind::Solid(ElementKind::Hex20),
        "CPS3" | "CPE3" | "S3" | "M3D3" => Kind::Facet(FacetKind::Tri3),
        "CPS6" | "CPE6" | "S6" | "STRI65" | "M3D6" => Kind::Facet(FacetKind::Tri6),
        "CPS4" | "CPE4" | "S4" | "S4R" | "M3D4" => Kind::Facet(FacetKind::Quad4),
        "CPS8" | "CPE8" | "S8" | "S8R" | "M3D8" => Kind::Facet(FacetKind::Quad8),
        "T3D2" | "B31" => Kind::Facet(FacetKind::Line2),
        "T3D3" | "B32" => Kind::Facet(FacetKind::Line3),
        _ => return None,
    })
}

fn params(line: &str) -> (String, HashMap<String, String>) {
    let mut parts = line[1..].split(',');
    let key = parts.next().unwrap_or("").trim().to_ascii_uppercase();
    let mut map = HashMap::new();
    for p in parts {
        let mut kv = p.splitn(2, '=');
        let k = kv.next().unwrap_or("").trim().to_ascii_uppercase();
        let v = kv.next().unwrap_or("").trim().to_string();
        if !k.is_empty() {
            map.insert(k, v);
        }
    }
    (key, map)
}

/// Files an `*INCLUDE` chain may nest.
const MAX_INCLUDE_DEPTH: usize = 10;

/// The lines of `text` (from `file`) with every `*INCLUDE, INPUT=name` replaced by the
/// lines of that file (relative to `dir`, the including file's directory; `None`: an
/// include is an error, the text has no place on disk), each with the file and line
/// it came from.
fn expand(
    text: &str,
    file: &str,
    dir: Option<&std::path::Path>,
    depth: usize,
    out: &mut Vec<(std::rc::Rc<str>, usize, String)>,
) -> Result<()> {
    let label: std::rc::Rc<str> = file.into();
    for (i, raw) in text.lines().enumerate() {
        let line = raw.trim();
        if line.starts_with('*') && !line.starts_with("**") {
            let (key, p) = params(line);
            if key == "INCLUDE" {
                let at = format!("{file}:{}", i + 1);
                let Some(name) = p.get("INPUT").map(|s| s.trim_matches('"').to_string()) else {
                    return Err(Error::mesh(at, "*INCLUDE without INPUT=file"));
                };
                let Some(dir) = dir else {
                    return Err(Error::mesh(
                        at,
                        format!("*INCLUDE of `{name}`: read the deck from its file (Mesh::load) so that the include can be found"),
                    ));
                };
                if depth >= MAX_INCLUDE_DEPTH {
                    return Err(Error::mesh(
                        at,
                        format!("*INCLUDE nested deeper than {MAX_INCLUDE_DEPTH} files (a cycle?)"),
                    ));
                }
                let path = dir.join(&name);
                let inner = std::fs::read_to_string(&path).map_err(|e| {
                    Error::mesh(at.clone(), format!("*INCLUDE of `{}`: {e}", path.display()))
                })?;
                let inner_dir = path.parent().map(|d| d.to_path_buf());
                expand(
                    &inner,
                    &path.display().to_string(),
                    inner_dir.as_deref(),
                    depth + 1,
                    out,
                )?;
                continue;
            }
        }
        out.push((label.clone(), i + 1, raw.to_string()));
    }
    Ok(())
}

/// Parse `.inp` text. `file` is used in error messages; an `*INCLUDE` in it is an
/// error (use [`parse_file`]).
pub fn parse(text: &str, file: &str) -> Result<Mesh> {
    let mut lines = Vec::new();
    expand(text, file, None, 0, &mut lines)?;
    parse_lines(&lines, text.len())
}

/// Parse an `.inp` deck read from `path` (`text` its contents), following its
/// `*INCLUDE, INPUT=...` files relative to its directory; errors name the file and
/// line they come from.
pub fn parse_file(text: &str, path: &std::path::Path) -> Result<Mesh> {
    let mut lines = Vec::new();
    let dir = path.parent().map(|d| d.to_path_buf());
    expand(
        text,
        &path.display().to_string(),
        Some(dir.as_deref().unwrap_or(std::path::Path::new("."))),
        0,
        &mut lines,
    )?;
    let total: usize = lines.iter().map(|l| l.2.len() + 1).sum();
    parse_lines(&lines, total)
}

/// Parse the expanded lines (`(file, line number, text)`); `text_len` bounds the ids a
/// `GENERATE` may ask for.
fn parse_lines(lines: &[(std::rc::Rc<str>, usize, String)], text_len: usize) -> Result<Mesh> {
    let mut mesh = Mesh::default();
    let mut node_of: HashMap<u64, usize> = HashMap::new();
    let mut elem_of: HashMap<u64, (bool, usize)> = HashMap::new(); // (solid?, index)
    let mut facets: Vec<(FacetKind, Vec<usize>)> = vec![];
    let mut facet_sets: BTreeMap<String, Vec<usize>> = BTreeMap::new();
    let mut nset_ids: Vec<(String, u64, usize)> = vec![]; // (set, node id, line)
    let mut elset_ids: Vec<(String, u64, usize)> = vec![];
    let mut block = Block::None;
    let mut pending: Vec<u64> = vec![]; // element data across continuation lines
    let mut pending_line = 0;
    // `ln` below is the index into `lines`; errors name its file and line
    let err = |at: usize, r: String| Error::mesh(format!("{}:{}", lines[at].0, lines[at].1), r);
    for (i, (_, _, raw)) in lines.iter().enumerate() {
        let ln = i;
        let line = raw.trim();
        if line.is_empty() || line.starts_with("**") {
            continue;
        }
        if line.starts_with('*') {
            if !pending.is_empty() {
                return Err(err(
                    pending_line,
                    "element definition ends before all its nodes are given".into(),
                ));
            }
            let (key, p) = params(line);
            block = match key.as_str() {
                "NODE" => Block::Node(p.get("NSET").cloned()),
                "ELEMENT" => {
                    let t = p
                        .get("TYPE")
                        .cloned()
                        .unwrap_or_default()
                        .to_ascii_uppercase();
                    match kind_of(&t) {
                        Some(kind) => Block::Element { kind, elset: p.get("ELSET").cloned(), type_name: t },
                        None => {
                            return Err(err(ln, format!(
                                "element type `{t}` is not supported; solid types: C3D4, C3D10, C3D8, C3D20 (R variants read as geometry)"
                            )))
                        }
                    }
                }
                "NSET" => match p.get("NSET") {
                    Some(n) => Block::Nset {
                        name: n.clone(),
                        generate: p.contains_key("GENERATE"),
                    },
                    None => return Err(err(ln, "*NSET without NSET=name".into())),
                },
                "ELSET" => match p.get("ELSET") {
                    Some(n) => Block::Elset {
                        name: n.clone(),
                        generate: p.contains_key("GENERATE"),
                    },
                    None => return Err(err(ln, "*ELSET without ELSET=name".into())),
                },
                _ => Block::None,
            };
            continue;
        }
        let fields: Vec<&str> = line
            .split(',')
            .map(|s| s.trim())
            .filter(|s| !s.is_empty())
            .collect();
        match &block {
            Block::None => {}
            Block::Node(set) => {
                if fields.len() < 4 {
                    return Err(err(
                        ln,
                        format!("node line needs `id, x, y, z`, found `{line}`"),
                    ));
                }
                let id: u64 = fields[0]
                    .parse()
                    .map_err(|_| err(ln, format!("bad node id `{}`", fields[0])))?;
                let mut x = [0.0f64; 3];
                for d in 0..3 {
                    x[d] = fields[1 + d].parse().map_err(|_| {
                        err(ln, format!("node {id}: bad coordinate `{}`", fields[1 + d]))
                    })?;
                    if !x[d].is_finite() {
                        return Err(err(ln, format!("node {id}: non-finite coordinate")));
                    }
                }
                if node_of.insert(id, mesh.nodes.len()).is_some() {
                    return Err(err(ln, format!("node {id} defined twice")));
                }
                if let Some(s) = set {
                    nset_ids.push((s.clone(), id, ln));
                }
                mesh.nodes.push(x);
                mesh.node_ids.push(id);
            }
            Block::Element {
                kind,
                elset,
                type_name,
            } => {
                if pending.is_empty() {
                    pending_line = ln;
                }
                for f in &fields {
                    pending.push(f.parse().map_err(|_| {
                        err(ln, format!("bad integer `{f}` in {type_name} element"))
                    })?);
                }
                let nn = match kind {
                    Kind::Solid(k) => k.n_nodes(),
                    Kind::Facet(k) => k.n_nodes(),
                };
                if pending.len() < 1 + nn {
                    continue; // continuation line follows
                }
                if pending.len() > 1 + nn {
                    return Err(err(
                        ln,
                        format!(
                            "{type_name} element {}: {} node ids, expected {nn}",
                            pending[0],
                            pending.len() - 1
                        ),
                    ));
                }
                let id = pending[0];
                let mut idx = Vec::with_capacity(nn);
                for &n in &pending[1..] {
                    idx.push(*node_of.get(&n).ok_or_else(|| err(ln, format!("{type_name} element {id}: node {n} is not defined (nodes must come first)")))?);
                }
                pending.clear();
                match kind {
                    Kind::Solid(k) => {
                        if elem_of.insert(id, (true, mesh.elements.len())).is_some() {
                            return Err(err(ln, format!("element {id} defined twice")));
                        }
                        if let Some(s) = elset {
                            mesh.element_sets
                                .entry(s.clone())
                                .or_default()
                                .push(mesh.elements.len());
                        }
                        mesh.elements.push(Element {
                            kind: *k,
                            nodes: idx,
                            id,
                        });
                    }
                    Kind::Facet(k) => {
                        if elem_of.insert(id, (false, facets.len())).is_some() {
                            return Err(err(ln, format!("element {id} defined twice")));
                        }
                        if let Some(s) = elset {
                            facet_sets.entry(s.clone()).or_default().push(facets.len());
                        }
                        facets.push((*k, idx));
                    }
                }
            }
            Block::Nset { name, generate } | Block::Elset { name, generate } => {
                let ids: std::result::Result<Vec<u64>, _> =
                    fields.iter().map(|f| f.parse::<u64>()).collect();
                let ids = ids.map_err(|_| {
                    err(
                        ln,
                        format!("set `{name}`: expected integer ids, found `{line}`"),
                    )
                })?;
                let ids: Vec<u64> = if *generate {
                    if ids.len() < 2 || ids.len() > 3 || ids.get(2) == Some(&0) {
                        return Err(err(
                            ln,
                            format!("set `{name}` GENERATE needs `first, last[, step > 0]`"),
                        ));
                    }
                    let step = *ids.get(2).unwrap_or(&1);
                    // a file of this length cannot define more ids than it has bytes
                    if ids[1] >= ids[0] && (ids[1] - ids[0]) / step > text_len as u64 {
                        return Err(err(ln, format!("set `{name}` GENERATE range {}..{} is larger than any mesh this file can define", ids[0], ids[1])));
                    }
                    (ids[0]..=ids[1]).step_by(step as usize).collect()
                } else {
                    ids
                };
                let is_node = matches!(block, Block::Nset { .. });
                for id in ids {
                    if is_node {
                        nset_ids.push((name.clone(), id, ln));
                    } else {
                        elset_ids.push((name.clone(), id, ln));
                    }
                }
            }
        }
    }
    if !pending.is_empty() {
        return Err(err(
            pending_line,
            "file ends inside an element definition".into(),
        ));
    }
    for (set, id, ln) in nset_ids {
        let n = *node_of
            .get(&id)
            .ok_or_else(|| err(ln, format!("node set `{set}`: node {id} is not defined")))?;
        mesh.node_sets.entry(set).or_default().push(n);
    }
    for (set, id, ln) in elset_ids {
        match elem_of.get(&id) {
            Some((true, e)) => mesh.element_sets.entry(set).or_default().push(*e),
            Some((false, f)) => facet_sets.entry(set).or_default().push(*f),
            None => {
                return Err(err(
                    ln,
                    format!("element set `{set}`: element {id} is not defined"),
                ))
            }
        }
    }
    for (name, list) in facet_sets {
        let kind = facets[list[0]].0;
        let fs = FacetSet {
            kind,
            facets: list.iter().map(|&f| facets[f].1.clone()).collect(),
        };
        mesh.facet_sets.insert(name, fs);
    }
    let esets = mesh.element_sets.clone();
    for (name, els) in &esets {
        mesh.node_sets.entry(name.clone()).or_default().extend(
            els.iter()
                .flat_map(|&e| mesh.elements[e].nodes.iter().copied()),
        );
    }
    mesh.node_sets_from_facets();
    for v in mesh.node_sets.values_mut() {
        v.sort_unstable();
        v.dedup();
    }
    Ok(mesh)
}

/// Write nodes, solid elements (one `*ELEMENT` block per type, ELSET `EALL`) and
/// node sets as `.inp` text, for CalculiX reference runs. Ids are 1-based indices.
pub fn write(mesh: &Mesh) -> String {
    let mut s = String::from("*NODE\n");
    for (i, p) in mesh.nodes.iter().enumerate() {
        let _ = writeln!(s, "{}, {:.13e}, {:.13e}, {:.13e}", i + 1, p[0], p[1], p[2]);
    }
    for kind in [
        ElementKind::Tet4,
        ElementKind::Tet10,
        ElementKind::Hex8,
        ElementKind::Hex20,
    ] {
        let els: Vec<(usize, &Element)> = mesh
            .elements
            .iter()
            .enumerate()
            .filter(|(_, e)| e.kind == kind)
            .collect();
        if els.is_empty() {
            continue;
        }
        let _ = writeln!(s, "*ELEMENT, TYPE={}, ELSET=EALL", kind.abaqus_name());
        for (i, e) in els {
            let _ = write!(s, "{}", i + 1);
            for (k, n) in e.nodes.iter().enumerate() {
                // at most 16 entries per line
                if k == 15 {
                    s.push_str(",\n");
                    let _ = write!(s, "{}", n + 1);
                } else {
                    let _ = write!(s, ", {}", n + 1);
                }
            }
            s.push('\n');
        }
    }
    for (name, set) in &mesh.node_sets {
        let _ = writeln!(s, "*NSET, NSET={name}");
        for chunk in set.chunks(8) {
            let v: Vec<String> = chunk.iter().map(|n| (n + 1).to_string()).collect();
            let _ = writeln!(s, "{}", v.join(", "));
        }
    }
    s
}
