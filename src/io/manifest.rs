//! What a command wrote, said in files next to its outputs: `manifest.json` in the
//! output folder lists every file the run wrote (path relative to the folder, bytes)
//! with the command that made them, and each CSV gets a sidecar `<file>.csv.json`
//! naming its columns with their units and the command. The manifest is written
//! last, atomically: a folder without one holds no complete run.
//!
//! The CSV files themselves keep one header row and no comment lines, so that pandas,
//! numpy and the csv module read them as they are; the units live here.

use super::atomic::write_text_atomic;
use crate::error::{Error, Result};
use std::path::{Path, PathBuf};
use std::time::SystemTime;

/// The unit of a signal named `quantity:element`, from its quantity; `None` for a
/// quantity gearflex does not name.
pub fn quantity_unit(name: &str) -> Option<&'static str> {
    Some(match name.split(':').next().unwrap_or("") {
        "time" => "s",
        "speed" => "rad/s",
        "angle" => "rad",
        "torque" => "N m",
        "force" => "N",
        "current" => "A",
        "flux" => "Wb",
        "stiffness" => "N/m",
        "ste" => "m",
        "displacement" => "m",
        _ => return None,
    })
}

/// The unit of a CSV column, from its name: `quantity:element` (the measured-data
/// names: `speed:motor` -> `rad/s`), `name [unit]` (sweep tables), or a unit suffix
/// (`time_s`, `speed_rpm`, `mesh1_mesh_force_N`, `pinion_torque_Nm`,
/// `mesh1_stiffness_N_per_m`, `node1_tangential_m`). `-` for a known dimensionless
/// column, `None` where the name does not say.
pub fn column_unit(name: &str) -> Option<String> {
    let name = name.trim();
    if let (Some(open), true) = (name.rfind('['), name.ends_with(']')) {
        return Some(name[open + 1..name.len() - 1].to_string());
    }
    if name.contains(':') {
        return quantity_unit(name).map(str::to_string);
    }
    match name {
        "time" | "time_s" | "t_s" => return Some("s".into()),
        "event" | "variant" | "error" | "window" | "model" | "case" | "channel" => {
            return Some("-".into())
        }
        "dynamic_factor" | "min_force_ratio" | "df_max" | "df" => return Some("-".into()),
        _ => {}
    }
    // longest suffix first
    const SUFFIXES: [(&str, &str); 22] = [
        ("_n_s_per_m", "N s/m"),
        ("_nm_s_per_rad", "N m s/rad"),
        ("_nm_per_rad", "N m/rad"),
        ("_n_per_m", "N/m"),
        ("_kg_m2", "kg m^2"),
        ("_rad_s", "rad/s"),
        ("_rpm", "rpm"),
        ("_nm", "N m"),
        ("_hz", "Hz"),
        ("_pa", "Pa"),
        ("_mib", "MiB"),
        ("_rad", "rad"),
        ("_kg", "kg"),
        ("_um", "um"),
        ("_mm", "mm"),
        ("_n", "N"),
        ("_m", "m"),
        ("_s", "s"),
        ("_j", "J"),
        ("_w", "W"),
        ("_a", "A"),
        ("_pct", "%"),
    ];
    let lower = name.to_ascii_lowercase();
    SUFFIXES
        .iter()
        .find(|(s, _)| lower.ends_with(s) && lower.len() > s.len())
        .map(|(_, u)| u.to_string())
}

fn io_err(path: &Path) -> impl Fn(std::io::Error) -> Error + '_ {
    move |e| Error::Io {
        path: path.display().to_string(),
        source: e,
    }
}

/// The files under a folder with their modification times, taken before a command
/// runs: the manifest lists what is new or changed after it. (A file's time stamp
/// comes from the kernel's coarse clock, which can lag the wall clock by a few
/// milliseconds, so "modified after the start" would miss files written at once.)
#[derive(Debug, Default, Clone)]
pub struct Snapshot(std::collections::HashMap<PathBuf, (SystemTime, u64)>);

impl Snapshot {
    /// The files under `dir` now (empty when `dir` does not exist yet).
    pub fn of(dir: &Path) -> Snapshot {
        let mut map = std::collections::HashMap::new();
        let _ = walk(dir, &mut |p, m| {
            map.insert(
                p.to_path_buf(),
                (m.modified().unwrap_or(SystemTime::UNIX_EPOCH), m.len()),
            );
        });
        Snapshot(map)
    }
}

/// Visit every file under `dir`, recursively.
fn walk(dir: &Path, f: &mut dyn FnMut(&Path, &std::fs::Metadata)) -> Result<()> {
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).map_err(io_err(&d))? {
            let e = e.map_err(io_err(&d))?;
            let p = e.path();
            let meta = e.metadata().map_err(io_err(&p))?;
            if meta.is_dir() {
                stack.push(p);
            } else {
                f(&p, &meta);
            }
        }
    }
    Ok(())
}

/// Every file under `dir` that is new or changed since `before`, but not a manifest,
/// a sidecar or a partial file; sorted.
fn written_since(dir: &Path, before: &Snapshot) -> Result<Vec<PathBuf>> {
    let mut out = Vec::new();
    walk(dir, &mut |p, meta| {
        let name = p.file_name().and_then(|n| n.to_str()).unwrap_or("");
        if name == "manifest.json" || name.ends_with(".csv.json") || name.contains(".partial") {
            return;
        }
        let now = (
            meta.modified().unwrap_or(SystemTime::UNIX_EPOCH),
            meta.len(),
        );
        if before.0.get(p) != Some(&now) {
            out.push(p.to_path_buf());
        }
    })?;
    out.sort();
    Ok(out)
}

/// Write `<csv>.json` next to `csv`: its columns (from the header row) with their
/// units ([`column_unit`]; `null` where the name does not say) and `command`.
pub fn write_csv_sidecar(csv: &Path, command: &str) -> Result<PathBuf> {
    use std::io::BufRead;
    let f = std::fs::File::open(csv).map_err(io_err(csv))?;
    let mut header = String::new();
    std::io::BufReader::new(f)
        .read_line(&mut header)
        .map_err(io_err(csv))?;
    let columns: Vec<serde_json::Value> = header
        .trim_end()
        .split(',')
        .filter(|c| !c.is_empty())
        .map(|c| serde_json::json!({ "name": c, "unit": column_unit(c) }))
        .collect();
    let side = PathBuf::from(format!("{}.json", csv.display()));
    let text = serde_json::to_string_pretty(&serde_json::json!({
        "file": csv.file_name().and_then(|n| n.to_str()).unwrap_or(""),
        "command": command,
        "gearflex": env!("CARGO_PKG_VERSION"),
        "header_rows": 1,
        "columns": columns,
    }))
    .map_err(|e| Error::param("sidecar", e.to_string()))?;
    write_text_atomic(&side, &text)?;
    Ok(side)
}

/// After a command that wrote into `dir` succeeded: a sidecar for every CSV it wrote
/// and `dir/manifest.json` listing every file it wrote (new or changed since
/// `before`; paths relative to `dir`, bytes) with `command`. Returns the manifest's
/// path; `None` when the command wrote nothing there.
pub fn write_manifest(dir: &Path, before: &Snapshot, command: &str) -> Result<Option<PathBuf>> {
    if !dir.is_dir() {
        return Ok(None);
    }
    let files = written_since(dir, before)?;
    if files.is_empty() {
        return Ok(None);
    }
    let mut listed = Vec::new();
    for f in &files {
        let mut all = vec![f.clone()];
        if f.extension().and_then(|e| e.to_str()) == Some("csv") {
            all.push(write_csv_sidecar(f, command)?);
        }
        for p in all {
            let bytes = std::fs::metadata(&p).map_err(io_err(&p))?.len();
            let rel = p.strip_prefix(dir).unwrap_or(&p).display().to_string();
            listed.push(serde_json::json!({ "path": rel, "bytes": bytes }));
        }
    }
    let manifest = dir.join("manifest.json");
    let text = serde_json::to_string_pretty(&serde_json::json!({
        "command": command,
        "gearflex": env!("CARGO_PKG_VERSION"),
        "complete": true,
        "files": listed,
    }))
    .map_err(|e| Error::param("manifest", e.to_string()))?;
    write_text_atomic(&manifest, &text)?;
    Ok(Some(manifest))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn units_come_from_the_column_names() {
        let u = |n: &str| column_unit(n);
        assert_eq!(u("time_s").as_deref(), Some("s"));
        assert_eq!(u("time").as_deref(), Some("s"));
        assert_eq!(u("speed_rpm").as_deref(), Some("rpm"));
        assert_eq!(u("mesh1_mesh_force_N").as_deref(), Some("N"));
        assert_eq!(u("mesh1_stiffness_N_per_m").as_deref(), Some("N/m"));
        assert_eq!(u("pinion_torque_Nm").as_deref(), Some("N m"));
        assert_eq!(u("node1_tangential_m").as_deref(), Some("m"));
        assert_eq!(u("speed:motor").as_deref(), Some("rad/s"));
        assert_eq!(u("torque:input").as_deref(), Some("N m"));
        assert_eq!(u("max:force:mesh1 [N]").as_deref(), Some("N"));
        assert_eq!(u("dynamic_factor").as_deref(), Some("-"));
        // names that do not say are not guessed
        assert_eq!(u("frobnicate"), None);
        assert_eq!(u("wibble:x"), None);
    }

    #[test]
    fn the_manifest_lists_this_runs_files_and_each_csv_gets_its_columns() {
        let dir = std::env::temp_dir().join(format!("gearflex_manifest_{}", std::process::id()));
        std::fs::create_dir_all(dir.join("case")).unwrap();
        // a file from an earlier run, there before the command
        std::fs::write(dir.join("old.csv"), "time_s,x_m\n0,1\n").unwrap();
        let before = Snapshot::of(&dir);
        std::fs::write(
            dir.join("case/signals.csv"),
            "time_s,speed:motor,x_m\n0,1,2\n",
        )
        .unwrap();
        std::fs::write(dir.join("case/plot.png"), [1u8, 2, 3]).unwrap();
        let m = write_manifest(&dir, &before, "gearflex run x.toml")
            .unwrap()
            .unwrap();
        let v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&m).unwrap()).unwrap();
        let paths: Vec<&str> = v["files"]
            .as_array()
            .unwrap()
            .iter()
            .map(|f| f["path"].as_str().unwrap())
            .collect();
        assert_eq!(
            paths,
            vec!["case/plot.png", "case/signals.csv", "case/signals.csv.json"]
        );
        assert_eq!(v["complete"], true);
        assert_eq!(v["command"], "gearflex run x.toml");
        let side: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(dir.join("case/signals.csv.json")).unwrap(),
        )
        .unwrap();
        let units: Vec<&str> = side["columns"]
            .as_array()
            .unwrap()
            .iter()
            .map(|c| c["unit"].as_str().unwrap())
            .collect();
        assert_eq!(units, vec!["s", "rad/s", "m"]);
        std::fs::remove_dir_all(&dir).ok();
    }
}
