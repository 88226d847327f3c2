//! TOML loading: every model, pair and study file goes through here, so every parse
//! error names the file, the line and the column.

use crate::error::{Error, Result};

/// Parse TOML text into `T`; `file` names the source in errors (line and column
/// included).
pub fn parse_toml<T: serde::de::DeserializeOwned>(text: &str, file: &str) -> Result<T> {
    toml::from_str(text).map_err(|e| Error::ModelFile {
        file: file.to_string(),
        reason: e.to_string(),
    })
}

/// Read a TOML file into `T` (errors name the file).
pub fn load_toml<T: serde::de::DeserializeOwned>(path: &std::path::Path) -> Result<T> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::Io {
        path: path.display().to_string(),
        source: e,
    })?;
    parse_toml(&text, &path.display().to_string())
}
