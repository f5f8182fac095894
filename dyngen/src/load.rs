//! The front door: a description file read once, parsed once, and turned into a
//! [`System`] (a serial robot or a parallel mechanism) with every problem located. The CLI,
//! the build API, the macro and the fuzzers all come in here.

use crate::describe::reader::{TableReader, parse_toml};
use crate::describe::{self, Description};
use crate::diag::{Diagnostics, Reporter, SourceFile};
use crate::limits;
use crate::system::System;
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

/// A validated system with the warnings met on the way.
#[derive(Debug, Clone)]
pub struct Loaded {
    pub system: System,
    pub warnings: Diagnostics,
}

/// How a description is read.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct LoadOptions {
    /// Replace each inertia tensor that would be refused as unphysical by the nearest
    /// physical one (its eigenvalues projected onto a rigid body's principal moments), with a
    /// warning that says so (`--repair-inertia`, [`crate::build::Builder::repair_inertia`]).
    pub repair_inertia: bool,
    /// Give the robot a floating base whatever its description says (`--base floating`,
    /// [`crate::build::Builder::floating_base`]); a TOML description can ask for one itself
    /// with `[robot] base = "floating"`.
    pub floating_base: bool,
}

/// Reads, parses and validates a description file: `.urdf` (or `.xml`) is URDF, anything
/// else TOML unless it starts with `<`. A TOML file with a `[mechanism]` table is a parallel
/// mechanism, any other a serial robot.
pub fn load_path(path: &Path) -> Result<Loaded, LoadError> {
    load_path_with(path, &LoadOptions::default())
}

/// [`load_path`] with options.
pub fn load_path_with(path: &Path, options: &LoadOptions) -> Result<Loaded, LoadError> {
    let text = read_file(path)?;
    load_str_with(path, &text, options)
}

/// Reads a file with the size limit and a readable error: only regular files (a FIFO would
/// block, `/dev/zero` never ends), through a reader that stops one byte past the limit
/// whatever the metadata says.
pub fn read_file(path: &Path) -> Result<String, LoadError> {
    read_file_as(path, path)
}

/// [`read_file`], with located errors naming the file `label` (the macro's relative path).
pub(crate) fn read_file_as(path: &Path, label: &Path) -> Result<String, LoadError> {
    use std::io::Read;
    let io = |message: String| LoadError::Io {
        path: path.to_path_buf(),
        message,
    };
    let too_large = |size: String| {
        io(format!(
            "the file is {size} bytes; descriptions are limited to {} bytes",
            limits::MAX_FILE_BYTES
        ))
    };
    let meta = std::fs::metadata(path).map_err(|e| io(format!("cannot read the file: {e}")))?;
    if !meta.is_file() {
        return Err(io(
            "not a regular file (a directory, device or pipe); give the path of a .toml or .urdf file"
                .to_owned(),
        ));
    }
    if meta.len() > limits::MAX_FILE_BYTES as u64 {
        return Err(too_large(meta.len().to_string()));
    }
    let file = std::fs::File::open(path).map_err(|e| io(format!("cannot read the file: {e}")))?;
    let mut bytes = Vec::new();
    file.take(limits::MAX_FILE_BYTES as u64 + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| io(format!("cannot read the file: {e}")))?;
    if bytes.len() > limits::MAX_FILE_BYTES {
        return Err(too_large(format!("more than {}", limits::MAX_FILE_BYTES)));
    }
    String::from_utf8(bytes).map_err(|e| {
        // Located like any other error: the text up to the bad byte is valid, so its line and
        // column are those of the file.
        let at = e.utf8_error().valid_up_to();
        let byte = e.as_bytes()[at];
        let file = SourceFile::new(label, String::from_utf8_lossy(e.as_bytes()).into_owned());
        let mut r = Reporter::new(file);
        r.error(
            at..at + char::REPLACEMENT_CHARACTER.len_utf8(),
            format!("the file is not UTF-8 text (byte 0x{byte:02x})"),
        )
        .with_hint("save the description as UTF-8; names may use any Unicode characters");
        LoadError::Invalid(r.finish())
    })
}

/// Parses and validates description text; `path` names it in messages and picks the format.
pub fn load_str(path: &Path, text: &str) -> Result<Loaded, LoadError> {
    load_str_with(path, text, &LoadOptions::default())
}

/// [`load_str`] with options.
pub fn load_str_with(path: &Path, text: &str, options: &LoadOptions) -> Result<Loaded, LoadError> {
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
    if urdf {
        let (description, diagnostics) = describe::urdf::parse(file.clone());
        return robot(description, diagnostics, file, options);
    }
    let mut r = Reporter::new(file.clone());
    let hint = if looks_like_mechanism(text) {
        "see docs/FORMAT.md, \"Parallel mechanisms\""
    } else {
        "see docs/FORMAT.md for the description format"
    };
    let Some(root) = parse_toml(text, &mut r, hint) else {
        return Err(LoadError::Invalid(r.finish()));
    };
    let mut doc = TableReader::new(root.get_ref(), root.span(), "the top level");
    if root.get_ref().contains_key("mechanism") {
        let mech = crate::parallel::parse::read_document(&mut doc, &mut r);
        let diagnostics = r.finish();
        return match mech {
            Some(m) if !diagnostics.has_errors() => Ok(Loaded {
                system: System::Mechanism(m),
                warnings: diagnostics,
            }),
            _ => Err(LoadError::Invalid(diagnostics)),
        };
    }
    let description = describe::toml::read(&mut doc, &mut r, file.clone());
    doc.finish(&mut r);
    robot(description, r.finish(), file, options)
}

/// A robot description checked against the size limit, then validated.
fn robot(
    description: Option<Description>,
    mut diagnostics: Diagnostics,
    file: std::sync::Arc<SourceFile>,
    options: &LoadOptions,
) -> Result<Loaded, LoadError> {
    if let Some(d) = &description {
        let count = d.links.len().max(d.joints.len());
        if count > limits::MAX_ELEMENTS {
            let mut r = Reporter::new(file);
            r.error(
                d.name.span.clone(),
                format!(
                    "the description has {count} links or joints; the limit is {}",
                    limits::MAX_ELEMENTS
                ),
            );
            diagnostics.extend(r.finish());
            return Err(LoadError::Invalid(diagnostics));
        }
    }
    let Some(description) = description else {
        return Err(LoadError::Invalid(diagnostics));
    };
    // The front end's errors and validation's are reported together.
    let read = !diagnostics.has_errors();
    let (robot, found) = validate(
        &description,
        read,
        options.repair_inertia,
        options.floating_base,
    );
    diagnostics.extend(found);
    match robot {
        Some(robot) => Ok(Loaded {
            system: System::Robot(robot),
            warnings: diagnostics,
        }),
        None => Err(LoadError::Invalid(diagnostics)),
    }
}

/// A textual guess at a mechanism file (a `[mechanism]` header line), for what must be said
/// before the text parses: the hint of a TOML syntax error, the macro's stub items.
pub(crate) fn looks_like_mechanism(text: &str) -> bool {
    text.lines().any(|l| {
        let l: String = l.chars().filter(|c| !c.is_whitespace()).collect();
        l.starts_with("[mechanism]") || l.starts_with("[\"mechanism\"]")
    })
}
