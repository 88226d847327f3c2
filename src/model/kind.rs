//! What a model file is, read from the file itself: the one place that tells a
//! drivetrain model from a run-up model, a parallel train or a gear-pair file, so that
//! no command needs a flag to read a file and a file given to the wrong command gets a
//! hint instead of "unknown field".
//!
//! The rule (top-level keys of the TOML table):
//! - `inertias` -> [`ModelKind::Drivetrain`] (`docs/model.md` part 1; may hold a
//!   `[structure]`, and its meshes' `contact` tables feed the contact path);
//! - `motor` and `gears` -> [`ModelKind::Train`] (seed 002's parallel-shaft train,
//!   `models/parallel_train.toml`);
//! - `module_m`, `pinion` and `gear` -> [`ModelKind::Pair`] (the teeth of one pair for
//!   `gearflex ste`, `models/seed004_pair.toml`);
//! - `stages` -> the retired contact-chain format: refused with the way to rewrite it;
//! - anything else -> [`ModelKind::Runup`] (`docs/model.md` part 2), whose loader names
//!   an unknown key with its line.

use crate::error::{Error, Result};
use std::path::Path;

/// The kind of a model file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ModelKind {
    /// Inertias, shafts, meshes, clutches, drives, loads (and a structure).
    Drivetrain,
    /// A run-up model: Timoshenko shafts, FE bodies, bearings, 3D gear pairs, `[run]`.
    Runup,
    /// Seed 002's parallel-shaft train (`[motor]`, `[[shafts]]`, `[[gears]]`, `[[meshes]]`).
    Train,
    /// A gear pair's teeth for the STE tables (`module_m`, `[pinion]`, `[gear]`).
    Pair,
}

impl ModelKind {
    /// Kind of a parsed TOML table (see the module docs); `file` names it in errors.
    pub fn of_table(t: &toml::Table, file: &str) -> Result<ModelKind> {
        if t.contains_key("inertias") {
            Ok(ModelKind::Drivetrain)
        } else if t.contains_key("motor") && t.contains_key("gears") {
            Ok(ModelKind::Train)
        } else if t.contains_key("module_m") && t.contains_key("pinion") && t.contains_key("gear") {
            Ok(ModelKind::Pair)
        } else if t.contains_key("stages") {
            Err(Error::param(
                file,
                "a contact-chain file (`[[stages]]`): the contact path now reads a drivetrain file; \
                 write the chain as inertias, shafts and meshes with `contact` tables \
                 (docs/model.md, \"Contact path\"; models/seed001_space_drive.toml)",
            ))
        } else {
            Ok(ModelKind::Runup)
        }
    }

    /// Kind of a model text; a text that is not TOML is left to the run-up loader,
    /// whose error names the line.
    pub fn of_text(text: &str, file: &str) -> Result<ModelKind> {
        match text.parse::<toml::Table>() {
            Ok(t) => Self::of_table(&t, file),
            Err(_) => Ok(ModelKind::Runup),
        }
    }

    /// Kind of a model file.
    pub fn of_file(path: &Path) -> Result<ModelKind> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::Io {
            path: path.display().to_string(),
            source: e,
        })?;
        Self::of_text(&text, &path.display().to_string())
    }

    /// A short name for messages.
    pub fn describe(self) -> &'static str {
        match self {
            ModelKind::Drivetrain => "a drivetrain model",
            ModelKind::Runup => "a run-up model",
            ModelKind::Train => "a parallel-shaft train (seed 002)",
            ModelKind::Pair => "a gear-pair file",
        }
    }
}

/// The text of a model file with parameters changed by path first
/// ([`crate::model::path::apply`]), and the name to give it in errors (`FILE`, or
/// `FILE (with --set)` when something was changed).
pub fn read_with(path: &Path, sets: &[(String, toml::Value)]) -> Result<(String, String)> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| Error::Io {
        path: file.clone(),
        source: e,
    })?;
    if sets.is_empty() {
        return Ok((text, file));
    }
    let text = crate::model::path::apply(&text, sets, &file)?;
    Ok((text, format!("{file} (with --set)")))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_committed_model_has_its_kind() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("models");
        let expect = |f: &str| match f {
            "parallel_train.toml" | "parallel_train_housing.toml" => ModelKind::Train,
            "seed004_pair.toml" | "seed004_pair_tip_relief.toml" | "seed004_pair_fe_gear.toml" => {
                ModelKind::Pair
            }
            "seed004.toml"
            | "seed004_fe_thick.toml"
            | "seed004_fe_thin.toml"
            | "seed004_housing.toml" => ModelKind::Runup,
            _ => ModelKind::Drivetrain,
        };
        let mut n = 0;
        for e in std::fs::read_dir(&dir).unwrap() {
            let p = e.unwrap().path();
            if p.extension().and_then(|x| x.to_str()) != Some("toml") {
                continue;
            }
            let f = p.file_name().unwrap().to_str().unwrap().to_string();
            assert_eq!(ModelKind::of_file(&p).unwrap(), expect(&f), "{f}");
            n += 1;
        }
        assert!(n >= 12, "{n} model files");
        let e = ModelKind::of_text("name = \"c\"\n[[stages]]\nmodule_m = 1e-3\n", "c.toml")
            .unwrap_err()
            .to_string();
        assert!(e.contains("c.toml") && e.contains("drivetrain"), "{e}");
    }
}
