//! What the `robot!` proc macro expands to, computed here so the macro crate stays a thin
//! shell: it parses its arguments into [`MacroInput`], calls [`expand`], and turns the
//! result's errors into `compile_error!`s on the argument's span.

use crate::diag::Diagnostics;
use crate::generate::trace::{Len, Shape, Signature};
use crate::generate::{self, Options};
use crate::ident;
use crate::load::{LoadError, load_str_with, looks_like_mechanism, read_file_as};
use crate::parallel::PoseError;
use proc_macro2::TokenStream;
use quote::{format_ident, quote};
use std::path::{Path, PathBuf};

/// Where the description comes from.
pub enum Source {
    /// A file, relative to the invoking crate's `CARGO_MANIFEST_DIR`.
    Path(String),
    /// Description text written in the macro call (TOML), and where it starts in the calling
    /// source file when the compiler says so and the text is that file's (a raw string, or
    /// one without escapes): errors are then located in that file.
    Inline(String, Option<InlineAt>),
}

/// Where an inline description's text starts: the calling file (as the compiler names it)
/// and the one-based line and column of the string's first character.
pub struct InlineAt {
    pub file: String,
    pub line: usize,
    pub column: usize,
}

pub struct MacroInput {
    pub source: Source,
    pub options: Options,
    pub load: crate::LoadOptions,
}

/// The expansion: the module, or the errors (each already rendered with `path:line:col`,
/// the source line and the hint) plus stub items that keep the user's crate from drowning
/// in follow-on errors.
pub struct Expansion {
    pub tokens: TokenStream,
    pub errors: Vec<String>,
}

/// Expands a macro call; `manifest_dir` is the invoking crate's root.
pub fn expand(input: &MacroInput, manifest_dir: &Path) -> Expansion {
    let (label, text, tracked) = match &input.source {
        Source::Path(path) => {
            let full = manifest_dir.join(path);
            match read_file_as(&full, Path::new(path)) {
                Ok(text) => (PathBuf::from(path), text, Some(full)),
                Err(LoadError::Io { message, .. }) => {
                    let message = format!("{path}: {message} (looked for {})", full.display());
                    return failure(input, path, false, vec![message]);
                }
                Err(LoadError::Invalid(d)) => return failure(input, path, false, rendered(&d)),
            }
        }
        Source::Inline(text, None) => (PathBuf::from("<inline robot>.toml"), text.clone(), None),
        // Blank lines and spaces before the text put every line and column where it is in
        // the calling file.
        Source::Inline(text, Some(at)) => {
            let before =
                "\n".repeat(at.line.saturating_sub(1)) + &" ".repeat(at.column.saturating_sub(1));
            (PathBuf::from(&at.file), before + text, None)
        }
    };
    let fallback = match &input.source {
        Source::Path(p) => p.clone(),
        Source::Inline(..) => "robot".to_owned(),
    };
    let module = load_str_with(&label, &text, &input.load)
        .map_err(|e| match e {
            LoadError::Invalid(d) => rendered(&d),
            other => vec![other.to_string().replacen(": error: ", ": ", 1)],
        })
        .and_then(|loaded| {
            generate::tokens(&loaded.system, &input.options).map_err(|e| vec![e.to_string()])
        });
    match module {
        Ok((module, _)) => finish(module, tracked),
        Err(errors) => failure(input, &fallback, looks_like_mechanism(&text), errors),
    }
}

/// The module, with an `include_str!` of its file so cargo rebuilds when it changes.
fn finish(module: TokenStream, tracked: Option<PathBuf>) -> Expansion {
    let tracking = tracked.map(|full| {
        let full = full.display().to_string();
        quote! {
            const _: &str = include_str!(#full);
        }
    });
    Expansion {
        tokens: quote!(#tracking #module),
        errors: Vec::new(),
    }
}

/// Each error as the compiler-style text, without a second "error:" after rustc's own.
fn rendered(diagnostics: &Diagnostics) -> Vec<String> {
    diagnostics
        .errors()
        .map(|d| d.to_string().replacen(": error: ", ": ", 1))
        .collect()
}

/// The module name of a failed expansion.
fn stub_name(input: &MacroInput, fallback: &str) -> proc_macro2::Ident {
    let name = match &input.options.module {
        Some(m) if ident::is_identifier(m) => m.clone(),
        _ => ident::module_name(
            Path::new(fallback)
                .file_stem()
                .and_then(|s| s.to_str())
                .unwrap_or("robot"),
        ),
    };
    format_ident!("{}", name)
}

/// Stub items with the contract's names and signatures (from the kind's rows), generic over
/// the sizes, so that the user sees the description's errors and nothing else.
fn failure(input: &MacroInput, fallback: &str, mechanism: bool, errors: Vec<String>) -> Expansion {
    let name = stub_name(input, fallback);
    let (signatures, items): (Vec<(Signature, bool)>, TokenStream) = if mechanism {
        let variants = PoseError::VARIANTS.iter().map(|(name, _)| {
            let v = format_ident!("{name}");
            match *name {
                "Unreachable" | "LegSingular" => quote!(#v { leg: usize },),
                _ => quote!(#v,),
            }
        });
        let sizes = ["DOF", "ACTUATORS", "LEG_JOINTS"].map(|c| format_ident!("{c}"));
        let names =
            ["COORDINATE_NAMES", "ACTUATOR_NAMES", "LEG_JOINT_NAMES"].map(|c| format_ident!("{c}"));
        (
            crate::parallel::generate::ROWS
                .iter()
                .map(|r| (r.sig(), false))
                .collect(),
            quote! {
                #(pub const #sizes: usize = 0;)*
                #(pub const #names: [&str; 0] = [];)*
                #[derive(Debug, Clone, Copy, PartialEq, Eq)]
                pub enum PoseError { #(#variants)* }
            },
        )
    } else {
        (
            generate::robot::stub_signatures(input.options.parameters),
            quote! {
                pub const DOF: usize = 0;
                pub const JOINT_NAMES: [&str; 0] = [];
                pub const NPARAMS: usize = 0;
                pub const PARAM_NAMES: [&str; 0] = [];
                pub const NBASE: usize = 0;
                pub const BASE_PARAM_NAMES: [&str; 0] = [];
                pub const NFRAMES: usize = 0;
                #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
                pub enum Frame {}
                impl Frame {
                    pub const ALL: [Frame; 0] = [];
                    pub fn name(self) -> &'static str {
                        match self {}
                    }
                }
            },
        )
    };
    let stubs = |ty: TokenStream| {
        let fns = signatures
            .iter()
            .map(|(sig, params)| stub(sig, &ty, mechanism, false, *params));
        let arrays = (!mechanism).then(
            || quote!(pub const PARAMS: [#ty; 0] = []; pub const BASE_PARAMS: [#ty; 0] = [];),
        );
        // `robot!(.., lanes = N)`: the batch module too, so its call sites raise nothing.
        let batch = input.options.lanes.filter(|_| !mechanism).map(|n| {
            let n = proc_macro2::Literal::usize_unsuffixed(n);
            let fns = signatures
                .iter()
                .filter(|(sig, _)| generate::emit::has_batch_form(sig.select, false, sig.shape))
                .map(|(sig, params)| stub(sig, &ty, false, true, *params));
            quote!(pub mod batch { pub const LANES: usize = #n; #(#fns)* })
        });
        quote!(#arrays #(#fns)* #batch)
    };
    let primary = match input.options.scalar {
        generate::ScalarType::F32 => stubs(quote!(f32)),
        _ => stubs(quote!(f64)),
    };
    let shared = if mechanism {
        quote!(
            pub use super::PoseError;
        )
    } else {
        quote!(
            pub use super::Frame;
        )
    };
    let nested = (input.options.scalar == generate::ScalarType::Both).then(|| {
        let f32s = stubs(quote!(f32));
        quote!(pub mod f32 { #shared #f32s })
    });
    Expansion {
        tokens: quote! {
            #[allow(dead_code, unreachable_code)]
            pub mod #name {
                #items
                #primary
                #nested
            }
        },
        errors,
    }
}

/// One stub function: `pub fn name<const N: usize, ..>(_: &[T; N], .., _: Frame) -> R {
/// unreachable!() }`; with `lanes`, its batch form (every `T` a `[T; LANES]`); with
/// `params`, the run-time parameters first.
fn stub(
    sig: &Signature,
    ty: &TokenStream,
    fallible: bool,
    lanes: bool,
    params: bool,
) -> TokenStream {
    let ty = &if lanes {
        quote!([#ty; LANES])
    } else {
        ty.clone()
    };
    let leading = params.then_some(generate::robot::NPARAMS);
    let mut lens: Vec<Len> = leading
        .into_iter()
        .chain(sig.args.iter().map(|a| a.len))
        .collect();
    lens.extend(match sig.shape {
        Shape::Scalar | Shape::Pose => vec![],
        Shape::Vector(len) => vec![len],
        Shape::Matrix(rows, columns) => vec![rows, columns],
        Shape::Matrices(rows, columns) => rows.iter().copied().chain([columns]).collect(),
    });
    let mut generics: Vec<Len> = Vec::new();
    for len in lens {
        if !generics.contains(&len) && !len.is_fixed() {
            generics.push(len);
        }
    }
    let generics = generics.into_iter().map(Len::stub_tokens);
    let mut params: Vec<TokenStream> = leading
        .into_iter()
        .chain(sig.args.iter().map(|a| a.len))
        .map(|len| {
            let n = len.stub_tokens();
            quote!(_: &[#ty; #n])
        })
        .collect();
    if let Some(select) = sig.select {
        let t = format_ident!("{}", select.ty);
        params.push(quote!(_: #t));
    }
    let ret = match sig.shape {
        Shape::Scalar => quote!(#ty),
        Shape::Vector(len) => {
            let n = len.stub_tokens();
            quote!([#ty; #n])
        }
        Shape::Matrix(rows, columns) => {
            let (r, c) = (rows.stub_tokens(), columns.stub_tokens());
            quote!([[#ty; #c]; #r])
        }
        Shape::Pose => quote!(([[#ty; 3]; 3], [#ty; 3])),
        Shape::Matrices(rows, columns) => {
            let c = columns.stub_tokens();
            let all = rows.iter().map(|r| {
                let r = r.stub_tokens();
                quote!([[#ty; #c]; #r])
            });
            quote!((#(#all),*))
        }
    };
    let ret = if fallible {
        quote!(Result<#ret, PoseError>)
    } else {
        ret
    };
    let name = format_ident!("{}", sig.name);
    quote! {
        pub fn #name<#(const #generics: usize),*>(#(#params),*) -> #ret {
            ::core::unreachable!("the description has errors")
        }
    }
}

/// The file `include_robot!(name)` includes (`name.rs` in the build script's `out_dir`), or
/// why there is none.
pub fn included_file(name: &str, out_dir: Option<&Path>) -> Result<PathBuf, String> {
    if !ident::is_identifier(name) {
        return Err(format!(
            "{name:?} is not a module name: the build script writes `<module>.rs`, the module named after the robot (or `Builder::module`)"
        ));
    }
    let Some(dir) = out_dir else {
        return Err(
            "OUT_DIR is not set: include_robot! includes what this crate's build script wrote with dyngen::build; add a build.rs that calls it (or use robot!)".into(),
        );
    };
    let file = dir.join(format!("{name}.rs"));
    if file.is_file() {
        return Ok(file);
    }
    let mut written: Vec<String> = std::fs::read_dir(dir)
        .into_iter()
        .flatten()
        .flatten()
        .filter_map(|e| {
            let path = e.path();
            (path.extension()? == "rs").then(|| path.file_stem()?.to_str().map(str::to_owned))?
        })
        .collect();
    written.sort();
    Err(match written.as_slice() {
        [] => format!(
            "no module `{name}`: the build script wrote no .rs file to OUT_DIR; call dyngen::build::compile (or Builder::write) in build.rs"
        ),
        some => format!(
            "no module `{name}` among those the build script wrote ({}); modules are named after the robot, or as Builder::module chose",
            some.join(", ")
        ),
    })
}
