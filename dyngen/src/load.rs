//! Reading a description file from disk or from a string, parsing and validating it.

use crate::describe::{self, Description};
use crate::diag::{Diagnostics, SourceFile};
use crate::limits;
use crate::model::Robot;
use crate::validate::validate;
use std::path::Path;

/// Why a description could not become a model.
#[derive(Debug)]
pub enum LoadError {
    /// The file could not be read (missing, unreadable, too large, not UTF-8).
    Io {
        path: std::path::PathBuf,
        message: String,
    },
    /// The file was read; these are its problems, located.
    Invalid(Diagnostics),
}

impl std::fmt::Display for LoadError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            LoadError::Io { path, message } => write!(f, "{}: error: {message}", path.display()),
            LoadError::Invalid(d) => d.fmt(f),
        }
    }
}

impl std::error::Error for LoadError {}

/// A validated robot with the warnings met on the way.
#[derive(Debug, Clone)]
pub struct Loaded {
    pub robot: Robot,
    pub warnings: Diagnostics,
}

/// Reads, parses and validates a `.toml` or `.urdf` file (decided by the extension; anything
/// else is read as TOML unless it starts with `<`).
pub fn load_path(path: &Path) -> Result<Loaded, LoadError> {
    let text = read_file(path)?;
    load_str(path, &text)
}

/// Reads a file with the size limit and a readable error.
pub fn read_file(path: &Path) -> Result<String, LoadError> {
    let io = |message: String| LoadError::Io {
        path: path.to_path_buf(),
        message,
    };
    let meta = std::fs::metadata(path).map_err(|e| io(format!("cannot read the file: {e}")))?;
    if meta.len() > limits::MAX_FILE_BYTES as u64 {
        return Err(io(format!(
            "the file is {} bytes; descriptions are limited to {} bytes",
            meta.len(),
            limits::MAX_FILE_BYTES
        )));
    }
    let bytes = std::fs::read(path).map_err(|e| io(format!("cannot read the file: {e}")))?;
    String::from_utf8(bytes).map_err(|e| {
        io(format!(
            "the file is not UTF-8 text (invalid byte at offset {})",
            e.utf8_error().valid_up_to()
        ))
    })
}

/// Parses and validates description text; `path` names it in messages and picks the format.
pub fn load_str(path: &Path, text: &str) -> Result<Loaded, LoadError> {
    let description = parse_str(path, text)?;
    let (robot, diagnostics) = validate(&description);
    match robot {
        Some(robot) => Ok(Loaded {
            robot,
            warnings: diagnostics,
        }),
        None => Err(LoadError::Invalid(diagnostics)),
    }
}

/// Parses description text without validating it.
pub fn parse_str(path: &Path, text: &str) -> Result<Description, LoadError> {
    if text.len() > limits::MAX_FILE_BYTES {
        return Err(LoadError::Io {
            path: path.to_path_buf(),
            message: format!(
                "the description is {} bytes; descriptions are limited to {} bytes",
                text.len(),
                limits::MAX_FILE_BYTES
            ),
        });
    }
    let file = SourceFile::new(path, text);
    let urdf = match path.extension().and_then(|e| e.to_str()) {
        Some(e) if e.eq_ignore_ascii_case("urdf") || e.eq_ignore_ascii_case("xml") => true,
        Some(e) if e.eq_ignore_ascii_case("toml") => false,
        _ => text.trim_start().starts_with('<'),
    };
    let (description, diagnostics) = if urdf {
        describe::urdf::parse(file.clone())
    } else {
        describe::toml::parse(file.clone())
    };
    let mut diagnostics = diagnostics;
    if let Some(d) = &description {
        let count = d.links.len().max(d.joints.len());
        if count > limits::MAX_ELEMENTS {
            let mut r = crate::diag::Reporter::new(file);
            r.error(
                d.name.span.clone(),
                format!(
                    "the description has {count} links or joints; the limit is {}",
                    limits::MAX_ELEMENTS
                ),
            );
            diagnostics.extend(r.finish());
        }
    }
    match description {
        Some(d) if !diagnostics.has_errors() => Ok(d),
        _ => Err(LoadError::Invalid(diagnostics)),
    }
}
