//! The TOML scene format (`docs/scene-format.md`): reading with line numbers, and writing.

use super::{SceneDescription, SceneFileError};
use alloc::string::String;
use std::path::Path;

/// Parses scene text; `file` names it in errors.
pub fn parse(text: &str, file: impl AsRef<Path>) -> Result<SceneDescription, SceneFileError> {
    let _ = text;
    Err(SceneFileError::new(
        super::ErrorKind::Syntax,
        file.as_ref(),
        "not implemented yet",
    ))
}

/// Reads and parses a scene file.
pub fn parse_file(file: impl AsRef<Path>) -> Result<SceneDescription, SceneFileError> {
    let file = file.as_ref();
    let text = std::fs::read_to_string(file).map_err(|e| {
        SceneFileError::new(
            super::ErrorKind::Io,
            file,
            alloc::format!("cannot read: {e}"),
        )
    })?;
    parse(&text, file)
}

/// Writes a description as scene text.
pub fn to_toml(d: &SceneDescription) -> String {
    let _ = d;
    String::new()
}
