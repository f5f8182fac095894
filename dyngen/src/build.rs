//! The build-script API: generate dynamics modules into `OUT_DIR`.
//!
//! The common case is one call in `build.rs`:
//!
//! ```no_run
//! // build.rs
//! fn main() -> Result<(), dyngen::build::BuildError> {
//!     dyngen::build::compile("robots/arm.toml")?;
//!     Ok(())
//! }
//! ```
//!
//! and in the crate, `include!(concat!(env!("OUT_DIR"), "/arm.rs"));` (the file is named after
//! the module, which is named after the robot). For options use [`Builder`]:
//!
//! ```no_run
//! # fn main() -> Result<(), dyngen::build::BuildError> {
//! use dyngen::generate::ScalarType;
//! dyngen::build::Builder::new()
//!     .robot("robots/scara.toml")
//!     .robot("robots/ur5.urdf")
//!     .module("ur5_arm")
//!     .scalar(ScalarType::Both)
//!     .generate()?;
//! # Ok(())
//! # }
//! ```
//!
//! Files are written only when their content changed (so dependents are not rebuilt for
//! nothing), and `cargo:rerun-if-changed` is printed for every description read. Errors
//! render as `path:line:col` diagnostics; returning them from `main` fails the build with
//! that text.

use crate::generate::{
    self, Functions, GenerateError, Generated, Math, Options, Parameters, ScalarType,
};
use crate::load::LoadError;
use crate::system::System;
use std::path::{Path, PathBuf};

/// Why a build step failed. Its `Debug` form is the rendered message, so that a build script
/// returning it from `main` prints readable diagnostics.
pub enum BuildError {
    Load(LoadError),
    Generate {
        path: PathBuf,
        error: GenerateError,
    },
    Io {
        path: PathBuf,
        message: String,
    },
    NoOutDir,
    /// The builder was used in a way that cannot do what was meant.
    Usage(String),
}

impl std::fmt::Display for BuildError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            BuildError::Load(e) => e.fmt(f),
            BuildError::Generate { path, error } => write!(f, "{}: error: {error}", path.display()),
            BuildError::Io { path, message } => write!(f, "{}: error: {message}", path.display()),
            BuildError::Usage(message) => write!(f, "error: {message}"),
            BuildError::NoOutDir => f.write_str(
                "error: OUT_DIR is not set: call dyngen::build from a build script, or give Builder::out_dir",
            ),
        }
    }
}

impl std::fmt::Debug for BuildError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "\n{self}")
    }
}

impl std::error::Error for BuildError {}

impl From<LoadError> for BuildError {
    fn from(e: LoadError) -> Self {
        BuildError::Load(e)
    }
}

/// Generates one description into `OUT_DIR/<module>.rs` with the default options (f64,
/// libm). `path` is relative to the crate root. Returns the written file.
pub fn compile(path: impl AsRef<Path>) -> Result<PathBuf, BuildError> {
    let mut files = Builder::new().robot(path).generate()?;
    Ok(files.remove(0))
}

struct RobotInput {
    path: PathBuf,
    module: Option<String>,
}

/// Options for generating several robots from a build script.
pub struct Builder {
    robots: Vec<RobotInput>,
    scalar: ScalarType,
    math: Math,
    out_dir: Option<PathBuf>,
    format: bool,
    cargo_directives: bool,
    functions: Functions,
    lanes: Option<usize>,
    parameters: Parameters,
    load: crate::LoadOptions,
    /// The first misuse, reported by [`Builder::generate`].
    misuse: Option<String>,
}

impl Default for Builder {
    fn default() -> Self {
        Builder {
            robots: Vec::new(),
            scalar: ScalarType::F64,
            math: Math::Libm,
            out_dir: None,
            format: true,
            cargo_directives: true,
            functions: Functions::Default,
            lanes: None,
            parameters: Parameters::Constant,
            load: crate::LoadOptions::default(),
            misuse: None,
        }
    }
}

impl Builder {
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds a description (`.toml` or `.urdf`), relative to the crate root.
    pub fn robot(mut self, path: impl AsRef<Path>) -> Self {
        self.robots.push(RobotInput {
            path: path.as_ref().to_path_buf(),
            module: None,
        });
        self
    }

    /// Names the module (and file) of the robot added last, instead of the robot's name.
    pub fn module(mut self, name: impl Into<String>) -> Self {
        let name = name.into();
        match self.robots.last_mut() {
            Some(last) => last.module = Some(name),
            None => {
                self.misuse.get_or_insert(format!(
                    "Builder::module({name:?}) comes before any .robot(..): it names the module of the robot added last"
                ));
            }
        }
        self
    }

    pub fn scalar(mut self, scalar: ScalarType) -> Self {
        self.scalar = scalar;
        self
    }

    pub fn math(mut self, math: Math) -> Self {
        self.math = math;
        self
    }

    /// Writes into this directory instead of `OUT_DIR`.
    pub fn out_dir(mut self, dir: impl Into<PathBuf>) -> Self {
        self.out_dir = Some(dir.into());
        self
    }

    /// Adds a `batch` submodule to every module: each function over `lanes` states per call
    /// (structure of arrays, lane innermost), which LLVM vectorises.
    pub fn lanes(mut self, lanes: usize) -> Self {
        self.lanes = Some(lanes);
        self
    }

    /// Every robot's inertial and drive parameters as a first argument
    /// `params: &[T; NPARAMS]` of the functions that depend on them, instead of constants
    /// (see [`Parameters::Runtime`]).
    pub fn runtime_parameters(mut self) -> Self {
        self.parameters = Parameters::Runtime;
        self
    }

    /// Replaces each inertia tensor that would be refused as unphysical by the nearest
    /// physical one, with a warning that says so (see [`crate::LoadOptions`]).
    pub fn repair_inertia(mut self) -> Self {
        self.load.repair_inertia = true;
        self
    }

    /// Gives every robot a floating base (Pinocchio's free-flyer: `q = [x, y, z, qx, qy, qz,
    /// qw, joints..]`, `v = [linear, angular (base frame), joint rates..]`), whatever its
    /// description says; a TOML description can ask for one with `[robot] base = "floating"`.
    pub fn floating_base(mut self) -> Self {
        self.load.floating_base = true;
        self
    }

    /// Which functions every module holds (by default all but the derivatives of robots over
    /// [`crate::generate::DERIVATIVES_MAX_DOF`] coordinates).
    pub fn functions(mut self, functions: Functions) -> Self {
        self.functions = functions;
        self
    }

    /// `false` writes unformatted tokens (faster, one long line per function).
    pub fn format(mut self, format: bool) -> Self {
        self.format = format;
        self
    }

    /// `false` stops the `cargo:rerun-if-changed` and `cargo:warning` lines (outside cargo,
    /// or to keep a description's known warnings out of the build's output).
    pub fn cargo_directives(mut self, print: bool) -> Self {
        self.cargo_directives = print;
        self
    }

    /// Generates every robot; returns the files, in the order the robots were added.
    pub fn generate(&self) -> Result<Vec<PathBuf>, BuildError> {
        if let Some(error) = &self.misuse {
            return Err(BuildError::Usage(error.clone()));
        }
        let out_dir = match &self.out_dir {
            Some(dir) => dir.clone(),
            None => std::env::var_os("OUT_DIR")
                .map(PathBuf::from)
                .ok_or(BuildError::NoOutDir)?,
        };
        let root = std::env::var_os("CARGO_MANIFEST_DIR").map(PathBuf::from);
        let mut written: Vec<PathBuf> = Vec::new();
        for input in &self.robots {
            let full = match &root {
                Some(root) if input.path.is_relative() => root.join(&input.path),
                _ => input.path.clone(),
            };
            if self.cargo_directives {
                println!("cargo:rerun-if-changed={}", full.display());
            }
            let loaded = crate::load_path_with(&full, &self.load)?;
            let options = Options {
                scalar: self.scalar,
                module: input.module.clone(),
                math: self.math,
                source: Some(shown(&input.path, root.as_deref())),
                functions: self.functions.clone(),
                lanes: self.lanes,
                parameters: self.parameters,
            };
            let generated = self.source(&loaded.system, &options, &input.path)?;
            if self.cargo_directives {
                for w in loaded.warnings.warnings() {
                    println!("cargo:warning={}: {}", w.location(), w.message);
                }
                for w in &generated.warnings {
                    println!("cargo:warning={}: {w}", input.path.display());
                }
            }
            let module = input
                .module
                .clone()
                .unwrap_or_else(|| loaded.system.name().to_owned());
            let file = out_dir.join(format!("{module}.rs"));
            if written.contains(&file) {
                return Err(BuildError::Usage(format!(
                    "{}: two robots generate module `{module}` (one file would overwrite the other); give one of them .module(\"other_name\")",
                    input.path.display()
                )));
            }
            write_if_changed(&file, &generated.code)?;
            written.push(file);
        }
        Ok(written)
    }

    /// The generated module, formatted or as raw tokens.
    fn source(
        &self,
        system: &System,
        options: &Options,
        path: &Path,
    ) -> Result<Generated, BuildError> {
        let error = |error| BuildError::Generate {
            path: path.to_path_buf(),
            error,
        };
        if self.format {
            return generate::generate(system, options).map_err(error);
        }
        let (tokens, warnings) = generate::tokens(system, options).map_err(error)?;
        Ok(Generated {
            code: tokens.to_string(),
            warnings,
            counts: Vec::new(),
        })
    }
}

/// How the header names a description: as given when relative (to the crate root), else
/// relative to the crate root when inside it, else by its file name; never an absolute
/// path, so the generated file is the same wherever the crate is built.
fn shown(path: &Path, root: Option<&Path>) -> String {
    if path.is_relative() {
        return path.display().to_string();
    }
    match root.and_then(|root| path.strip_prefix(root).ok()) {
        Some(inside) => inside.display().to_string(),
        None => path
            .file_name()
            .map_or_else(String::new, |n| n.to_string_lossy().into_owned()),
    }
}

/// Writes `content` unless the file already holds exactly that.
pub fn write_if_changed(file: &Path, content: &str) -> Result<(), BuildError> {
    if std::fs::read_to_string(file).is_ok_and(|old| old == content) {
        return Ok(());
    }
    if let Some(dir) = file.parent() {
        std::fs::create_dir_all(dir).map_err(|e| BuildError::Io {
            path: dir.to_path_buf(),
            message: format!("cannot create the directory: {e}"),
        })?;
    }
    std::fs::write(file, content).map_err(|e| BuildError::Io {
        path: file.to_path_buf(),
        message: format!("cannot write: {e}"),
    })
}
