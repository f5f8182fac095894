//! `robot!`: a robot's dynamics generated inside your crate.
//!
//! ```ignore
//! // A description file, relative to your crate's Cargo.toml (TOML or URDF):
//! dyngen_macros::robot!("robots/arm.toml");
//! // Options: scalar = f64 | f32 | both, module = NAME, math = libm | std,
//! // functions = default | all | [mass_matrix, frame_jacobian, ...], lanes = 8 (a `batch` module),
//! // parameters = constant | runtime (the inertias as a first argument `params`),
//! // repair_inertia = true (unphysical inertia tensors replaced by the nearest physical ones),
//! // base = floating | fixed (a free-flyer root: q = [x, y, z, qx, qy, qz, qw, joints..])
//! dyngen_macros::robot!("robots/ur5.urdf", scalar = both, module = ur5_arm);
//! // Inline TOML:
//! dyngen_macros::robot!(toml = r#"
//!     [robot]
//!     name = "pendulum"
//!     [[link]]
//!     name = "base"
//!     [[link]]
//!     name = "bob"
//!     mass = 1.0
//!     com = [0, 0, -0.5]
//!     [[joint]]
//!     name = "swing"
//!     type = "revolute"
//!     parent = "base"
//!     child = "bob"
//!     axis = [0, 1, 0]
//! "#);
//!
//! let m = arm::mass_matrix(&q);
//! let tau = ur5_arm::inverse_dynamics(&q, &qd, &qdd);
//! let e = pendulum::f32::kinetic_energy(&[0.1], &[1.0]); // with scalar = both
//! ```
//!
//! The expansion is the module the build-script API writes (`dyngen::build`): `DOF`,
//! `JOINT_NAMES`, `joint::<NAME>`, `mass_matrix`, `coriolis_matrix`, `coriolis_vector`,
//! `gravity`, `inverse_dynamics`, `forward_dynamics`, `kinetic_energy`, `potential_energy`.
//! The calling crate needs `libm` as a dependency (unless `math = std`). Editing the
//! description file recompiles the crate. Errors in the description are compile errors on
//! the macro's argument that quote `path:line:col`, the offending line and a hint; for an
//! inline robot (a raw string, or one without escapes) the path, line and column are those
//! of your source file. (A stable compiler cannot point a compile error inside a string
//! literal, so the error's own span is the whole literal.)
//!
//! Paths are resolved against `DYNGEN_MANIFEST_DIR` when it is set (for build systems other
//! than cargo, and for UI tests), else against `CARGO_MANIFEST_DIR`.
//!
//! This crate only parses the arguments: the work is done by `dyngen::expand`.

use dyngen::expand::{InlineAt, MacroInput, Source, expand};
use dyngen::generate::{Functions, Math, Options, Parameters, ScalarType};
use proc_macro::TokenStream;
use syn::parse::{Parse, ParseStream};
use syn::{Ident, LitStr, Token};

struct Args {
    input: MacroInput,
    span: proc_macro2::Span,
}

impl Parse for Args {
    fn parse(stream: ParseStream<'_>) -> syn::Result<Self> {
        let (source, span) = if stream.peek(LitStr) {
            let path: LitStr = stream.parse()?;
            (Source::Path(path.value()), path.span())
        } else {
            let key: Ident = stream.parse().map_err(|e| {
                syn::Error::new(
                    e.span(),
                    "expected a description path \"robots/x.toml\" or `toml = \"...\"`",
                )
            })?;
            if key != "toml" {
                return Err(syn::Error::new_spanned(
                    &key,
                    "expected a description path \"robots/x.toml\" or `toml = \"...\"`",
                ));
            }
            stream.parse::<Token![=]>()?;
            let text: LitStr = stream.parse()?;
            (Source::Inline(text.value(), inline_at(&text)), text.span())
        };
        let mut options = Options::default();
        let mut load = dyngen::LoadOptions::default();
        while !stream.is_empty() {
            stream.parse::<Token![,]>()?;
            if stream.is_empty() {
                break;
            }
            let key: Ident = stream.parse()?;
            stream.parse::<Token![=]>()?;
            if key == "functions" && stream.peek(syn::token::Bracket) {
                let list;
                syn::bracketed!(list in stream);
                let names = list.parse_terminated(Ident::parse, Token![,])?;
                options.functions = Functions::Only(names.iter().map(Ident::to_string).collect());
                continue;
            }
            if key == "repair_inertia" {
                let on: syn::LitBool = stream
                    .parse()
                    .map_err(|e| syn::Error::new(e.span(), "repair_inertia is true or false"))?;
                load.repair_inertia = on.value;
                continue;
            }
            if key == "lanes" {
                let lanes: syn::LitInt = stream.parse().map_err(|e| {
                    syn::Error::new(
                        e.span(),
                        "lanes is a count of states per batch call, `lanes = 8`",
                    )
                })?;
                let n: usize = lanes.base10_parse()?;
                if !(1..=dyngen::generate::MAX_LANES).contains(&n) {
                    return Err(syn::Error::new_spanned(
                        &lanes,
                        format!(
                            "lanes is 1 to {} states per batch call (4 or 8 suit AVX2 and AVX-512)",
                            dyngen::generate::MAX_LANES
                        ),
                    ));
                }
                options.lanes = Some(n);
                continue;
            }
            let value: Ident = stream.parse()?;
            match (key.to_string().as_str(), value.to_string().as_str()) {
                ("scalar", "f64") => options.scalar = ScalarType::F64,
                ("scalar", "f32") => options.scalar = ScalarType::F32,
                ("scalar", "both") => options.scalar = ScalarType::Both,
                ("scalar", _) => {
                    return Err(syn::Error::new_spanned(
                        &value,
                        "scalar is f64, f32 or both",
                    ));
                }
                ("math", "libm") => options.math = Math::Libm,
                ("math", "std") => options.math = Math::Std,
                ("math", _) => return Err(syn::Error::new_spanned(&value, "math is libm or std")),
                ("module", name) => options.module = Some(name.to_owned()),
                ("parameters", "constant") => options.parameters = Parameters::Constant,
                ("parameters", "runtime") => options.parameters = Parameters::Runtime,
                ("parameters", _) => {
                    return Err(syn::Error::new_spanned(
                        &value,
                        "parameters is constant or runtime",
                    ));
                }
                ("base", "floating") => load.floating_base = true,
                ("base", "fixed") => load.floating_base = false,
                ("base", _) => {
                    return Err(syn::Error::new_spanned(&value, "base is fixed or floating"));
                }
                ("functions", "all") => options.functions = Functions::All,
                ("functions", "default") => options.functions = Functions::Default,
                ("functions", _) => {
                    return Err(syn::Error::new_spanned(
                        &value,
                        "functions is all, default or a list [mass_matrix, frame_jacobian, ...]",
                    ));
                }
                _ => {
                    return Err(syn::Error::new_spanned(
                        &key,
                        format!(
                            "unknown option `{key}`; the options are scalar, module, math, functions, lanes, parameters, base and repair_inertia"
                        ),
                    ));
                }
            }
        }
        Ok(Args {
            input: MacroInput {
                source,
                options,
                load,
            },
            span,
        })
    }
}

/// Where the inline text starts in the calling file, when its value is the source text
/// between the quotes (a raw string, or a plain one without escapes), so that errors can
/// name that file's lines and columns.
fn inline_at(text: &LitStr) -> Option<InlineAt> {
    let span = text.span().unwrap();
    let source = span.source_text()?;
    let open = source.find('"')? + 1;
    if !source[open..].starts_with(&text.value()) {
        return None;
    }
    Some(InlineAt {
        file: span.file(),
        line: span.line(),
        column: span.column() + open,
    })
}

/// Generates a robot's dynamics module; see the crate documentation.
#[proc_macro]
pub fn robot(input: TokenStream) -> TokenStream {
    let args = match syn::parse2::<Args>(input.into()) {
        Ok(args) => args,
        Err(e) => return e.to_compile_error().into(),
    };
    let manifest_dir = std::env::var_os("DYNGEN_MANIFEST_DIR")
        .or_else(|| std::env::var_os("CARGO_MANIFEST_DIR"))
        .map(std::path::PathBuf::from)
        .unwrap_or_default();
    let expansion = expand(&args.input, &manifest_dir);
    let mut tokens = expansion.tokens;
    for message in expansion.errors {
        tokens.extend(syn::Error::new(args.span, message).to_compile_error());
    }
    tokens.into()
}

/// Includes the module a build script wrote with `dyngen::build`: `include_robot!("arm")` is
/// `include!(concat!(env!("OUT_DIR"), "/arm.rs"))`, with errors that say what is missing (no
/// build script, or no such module among those it wrote).
///
/// ```ignore
/// // build.rs: dyngen::build::compile("robots/arm.toml")?;
/// dyngen_macros::include_robot!("arm");
/// let m = arm::mass_matrix(&q);
/// ```
#[proc_macro]
pub fn include_robot(input: TokenStream) -> TokenStream {
    let name = match syn::parse2::<LitStr>(input.into()) {
        Ok(name) => name,
        Err(e) => {
            return syn::Error::new(
                e.span(),
                "expected the name of a module the build script wrote, as a string: include_robot!(\"arm\")",
            )
            .to_compile_error()
            .into();
        }
    };
    let out_dir = std::env::var_os("OUT_DIR").map(std::path::PathBuf::from);
    match dyngen::expand::included_file(&name.value(), out_dir.as_deref()) {
        Ok(file) => {
            let file = file.to_string_lossy().into_owned();
            quote::quote!(include!(#file);).into()
        }
        Err(message) => syn::Error::new(name.span(), message)
            .to_compile_error()
            .into(),
    }
}
