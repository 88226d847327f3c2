//! Parameters addressed by path in a model file, before it is read into its schema:
//! `structure.bearings.B1_1.radial_n_per_m`, `meshes.m12.damping_n_s_per_m`,
//! `drives.dtc.torque_limit_nm`, `structure.materials.steel.youngs_modulus_pa`.
//!
//! A path is a dot-separated walk from the top of the file: a table is entered by key,
//! a list of tables by the `name` of one of its entries (or by its index, `shafts.0`).
//! The last segment is the key to set; a key the schema does not know is then refused
//! by the schema's own check (unknown keys are errors), so a typo cannot pass silently.
//! The value is TOML (`1.5e9`, `true`, `"cw"`, `[1.0, 2.0]`).
//!
//! Changing a value re-reads the file's schema and assembles the model again; what
//! does not depend on the change is not shared yet (issue "One gearbox model", item 2).

use crate::error::{Error, Result};

/// Split `path` into its segments (none empty).
fn segments<'p>(path: &'p str, err: &dyn Fn(String) -> Error) -> Result<Vec<&'p str>> {
    let parts: Vec<&str> = path.split('.').collect();
    if parts.iter().any(|p| p.is_empty()) {
        return Err(err(
            "a parameter path is keys joined by dots (`bearings.B1_1.radial_n_per_m`)".into(),
        ));
    }
    Ok(parts)
}

/// Walk `walk` from `root` (tables by key, lists by entry `name` or index) to the
/// table that holds the last key; returns it and the path walked.
fn parent<'a>(
    root: &'a mut toml::Value,
    walk: &[&str],
    err: &dyn Fn(String) -> Error,
) -> Result<(&'a mut toml::Table, String)> {
    let mut cur = root;
    let mut here = String::new();
    for seg in walk {
        let next = match cur {
            toml::Value::Table(t) => {
                if !t.contains_key(*seg) {
                    return Err(err(format!(
                        "no `{seg}` in `{}`; its keys are {}",
                        shown(&here),
                        keys(t)
                    )));
                }
                t.get_mut(*seg).expect("checked")
            }
            toml::Value::Array(a) => {
                let names: Vec<Option<String>> = a
                    .iter()
                    .map(|e| e.get("name").and_then(|n| n.as_str()).map(str::to_string))
                    .collect();
                let at = names
                    .iter()
                    .position(|n| n.as_deref() == Some(*seg))
                    .or_else(|| seg.parse::<usize>().ok().filter(|&i| i < a.len()));
                let Some(at) = at else {
                    let listed: Vec<String> =
                        names.iter().flatten().map(|n| format!("`{n}`")).collect();
                    return Err(err(format!(
                        "`{}` has no entry named `{seg}` (its names: {}; or an index below {})",
                        shown(&here),
                        if listed.is_empty() {
                            "none".to_string()
                        } else {
                            listed.join(", ")
                        },
                        a.len()
                    )));
                };
                &mut a[at]
            }
            _ => {
                return Err(err(format!(
                    "`{}` is a value, not a table or a list",
                    shown(&here)
                )))
            }
        };
        cur = next;
        if !here.is_empty() {
            here.push('.');
        }
        here.push_str(seg);
    }
    match cur {
        toml::Value::Table(t) => Ok((t, here)),
        toml::Value::Array(_) => Err(err(format!(
            "`{}` is a list: name one of its entries before the key",
            shown(&here)
        ))),
        _ => Err(err(format!("`{}` is a value, not a table", shown(&here)))),
    }
}

/// Set `path` to `value` in the parsed file `doc`; `file` names the file in errors.
pub fn set(doc: toml::Table, path: &str, value: toml::Value, file: &str) -> Result<toml::Table> {
    let err = |reason: String| Error::param(format!("{file}: {path}"), reason);
    let parts = segments(path, &err)?;
    let (last, walk) = parts.split_last().expect("split gives one part at least");
    let mut root = toml::Value::Table(doc);
    let (t, _) = parent(&mut root, walk, &err)?;
    t.insert(last.to_string(), value);
    match root {
        toml::Value::Table(t) => Ok(t),
        _ => unreachable!("the root stays a table"),
    }
}

/// The value at `path` in the parsed file `doc` (a key the file leaves to its default
/// is an error naming the keys that are there); `file` names the file in errors.
pub fn get(doc: &toml::Table, path: &str, file: &str) -> Result<toml::Value> {
    let err = |reason: String| Error::param(format!("{file}: {path}"), reason);
    let parts = segments(path, &err)?;
    let (last, walk) = parts.split_last().expect("split gives one part at least");
    let mut root = toml::Value::Table(doc.clone());
    let (t, here) = parent(&mut root, walk, &err)?;
    t.get(*last).cloned().ok_or_else(|| {
        err(format!(
            "`{}` does not give `{last}` (it gives {}); write the value into the file first",
            shown(&here),
            keys(t)
        ))
    })
}

/// Parse `path=value` (the value as TOML: a number, `true`, `"text"`, `[1, 2]`; a bare
/// word is taken as a string).
pub fn parse_assignment(s: &str) -> Result<(String, toml::Value)> {
    let Some((p, v)) = s.split_once('=') else {
        return Err(Error::param("--set", format!("`{s}`: give path=value")));
    };
    let v = v.trim();
    let value = format!("x = {v}")
        .parse::<toml::Table>()
        .ok()
        .and_then(|mut t| t.remove("x"))
        .unwrap_or_else(|| toml::Value::String(v.to_string()));
    Ok((p.trim().to_string(), value))
}

/// Apply `sets` to the model text `text` and return the new text (for the schema's
/// loader, whose checks then apply to the changed file as a whole).
pub fn apply(text: &str, sets: &[(String, toml::Value)], file: &str) -> Result<String> {
    if sets.is_empty() {
        return Ok(text.to_string());
    }
    let mut doc: toml::Table = text
        .parse()
        .map_err(|e: toml::de::Error| Error::ModelFile {
            file: file.to_string(),
            reason: e.to_string(),
        })?;
    for (p, v) in sets {
        doc = set(doc, p, v.clone(), file)?;
    }
    Ok(toml::to_string(&doc).expect("a TOML table serialises"))
}

fn shown(here: &str) -> &str {
    if here.is_empty() {
        "the file"
    } else {
        here
    }
}

fn keys(t: &toml::Table) -> String {
    let v: Vec<String> = t.keys().map(|k| format!("`{k}`")).collect();
    if v.is_empty() {
        "none".into()
    } else {
        v.join(", ")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const TEXT: &str = r#"
name = "m"
inertias = [{ name = "a", inertia_kg_m2 = 0.2 }, { name = "b", inertia_kg_m2 = 0.05 }]
[structure.materials.steel]
youngs_modulus_pa = 200e9
[[structure.bearings]]
name = "B1"
radial_n_per_m = 1e8
"#;

    #[test]
    fn paths_walk_tables_and_named_entries() {
        let sets = [
            parse_assignment("inertias.b.inertia_kg_m2 = 0.07").unwrap(),
            parse_assignment("structure.bearings.B1.radial_n_per_m=2.5e8").unwrap(),
            parse_assignment("structure.materials.steel.youngs_modulus_pa=210e9").unwrap(),
            parse_assignment("inertias.0.damping_nm_s_per_rad=0.5").unwrap(),
        ];
        let out: toml::Table = apply(TEXT, &sets, "m.toml").unwrap().parse().unwrap();
        assert_eq!(out["inertias"][1]["inertia_kg_m2"].as_float(), Some(0.07));
        assert_eq!(
            out["inertias"][0]["damping_nm_s_per_rad"].as_float(),
            Some(0.5)
        );
        assert_eq!(
            out["structure"]["bearings"][0]["radial_n_per_m"].as_float(),
            Some(2.5e8)
        );
        assert_eq!(
            out["structure"]["materials"]["steel"]["youngs_modulus_pa"].as_float(),
            Some(210e9)
        );
    }

    #[test]
    fn wrong_paths_name_what_is_there() {
        let e = |p: &str| {
            apply(TEXT, &[parse_assignment(p).unwrap()], "m.toml")
                .unwrap_err()
                .to_string()
        };
        let m = e("inertias.c.inertia_kg_m2=1");
        assert!(
            m.contains("no entry named `c`") && m.contains("`a`, `b`"),
            "{m}"
        );
        let m = e("structure.bearing.B1.radial_n_per_m=1");
        assert!(
            m.contains("no `bearing`") && m.contains("`bearings`"),
            "{m}"
        );
        let m = e("inertias.inertia_kg_m2=1");
        assert!(
            m.contains("`inertias` is a list: name one of its entries"),
            "{m}"
        );
        let m = e("inertias.x.inertia_kg_m2=1");
        assert!(m.contains("no entry named `x`"), "{m}");
        let m = e("name.x=1");
        assert!(m.contains("is a value"), "{m}");
        assert!(parse_assignment("novalue").is_err());
    }
}
