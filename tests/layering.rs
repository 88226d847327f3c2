//! The layering of the crate: modules follow the data flow and no module imports
//! another that imports it back (the redesign's rule "nothing imports up the flow").
//!
//! Read from the source text: every `crate::<module>` path outside comments in a
//! file under `src/<module>` is an edge `module -> other`.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

fn edges() -> BTreeMap<String, BTreeSet<String>> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut out: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    let mut stack = vec![root.clone()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
                continue;
            }
            if p.extension().and_then(|e| e.to_str()) != Some("rs") {
                continue;
            }
            let rel = p.strip_prefix(&root).unwrap();
            let first = rel
                .components()
                .next()
                .unwrap()
                .as_os_str()
                .to_string_lossy();
            if first == "bin" || first == "lib.rs" {
                continue;
            }
            let module = first.trim_end_matches(".rs").to_string();
            let text = std::fs::read_to_string(&p).unwrap();
            for line in text.lines() {
                let code = line.split("//").next().unwrap_or("");
                let mut rest = code;
                while let Some(i) = rest.find("crate::") {
                    let after = &rest[i + 7..];
                    let name: String = after
                        .chars()
                        .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                        .collect();
                    if !name.is_empty() && name != module {
                        out.entry(module.clone()).or_default().insert(name);
                    }
                    rest = after;
                }
            }
        }
    }
    out
}

fn reaches(g: &BTreeMap<String, BTreeSet<String>>, from: &str, to: &str) -> bool {
    let mut seen = BTreeSet::new();
    let mut stack = vec![from.to_string()];
    while let Some(x) = stack.pop() {
        if x == to {
            return true;
        }
        if seen.insert(x.clone()) {
            if let Some(n) = g.get(&x) {
                stack.extend(n.iter().cloned());
            }
        }
    }
    false
}

#[test]
fn no_module_imports_one_that_imports_it_back() {
    let g = edges();
    assert!(g.len() > 10, "too few modules read: {g:?}");
    let mut cycles = Vec::new();
    for (a, bs) in &g {
        for b in bs {
            if reaches(&g, b, a) {
                cycles.push(format!("{a} -> {b}"));
            }
        }
    }
    assert!(cycles.is_empty(), "import cycles: {cycles:?}");
}

#[test]
fn the_lower_layers_do_not_reach_up() {
    let g = edges();
    // (module, modules it must not reach, directly or through others)
    let rules: [(&str, &[&str]); 6] = [
        ("error", &["linalg", "io", "model"]),
        (
            "linalg",
            &["fe", "mesh", "reduction", "system", "integrate"],
        ),
        ("mesh", &["fe", "reduction", "system"]),
        ("fe", &["reduction", "system", "integrate"]),
        (
            "integrate",
            &[
                "system",
                "train",
                "torsional",
                "fe",
                "reduction",
                "analysis",
            ],
        ),
        (
            "model",
            &["system", "torsional", "identify", "train", "contact"],
        ),
    ];
    for (low, high) in rules {
        for h in high {
            assert!(!reaches(&g, low, h), "{low} reaches {h}: {:?}", g.get(low));
        }
    }
}

/// Files split along their stages: none in `src/` over 700 lines (the one-model
/// issue's rule, so that a stage reads in one sitting).
#[test]
fn no_source_file_is_over_700_lines() {
    let mut stack = vec![std::path::PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/src"
    ))];
    let mut long = Vec::new();
    let mut files = 0;
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().and_then(|x| x.to_str()) == Some("rs") {
                files += 1;
                let n = std::fs::read_to_string(&p).unwrap().lines().count();
                if n > 700 {
                    long.push(format!("{} ({n} lines)", p.display()));
                }
            }
        }
    }
    assert!(files > 100, "{files} files");
    assert!(long.is_empty(), "over 700 lines: {long:?}");
}
