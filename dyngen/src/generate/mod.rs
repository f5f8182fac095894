//! From a loaded [`System`] to formatted Rust source: each kind supplies its rows of the
//! generation contract ([`trace`]) and its module's own items; tracing, module assembly, the
//! header, the f32/f64 variants, formatting and operation counts are written once here.
//!
//! The emitted file holds items only, so it can be `include!`d. A robot's module has `DOF`,
//! `JOINT_NAMES`, `joint::<NAME>` index constants, and `mass_matrix`, `coriolis_matrix`,
//! `coriolis_vector`, `gravity`, `inverse_dynamics`, `forward_dynamics`, `kinetic_energy`,
//! `potential_energy`, `joint_wrenches` over `[T; DOF]` arrays, with the frame functions,
//! derivatives, regressors and drive state model of [`robot::ROWS`]; a mechanism's module is described in
//! `parallel::generate`. With [`ScalarType::Both`] the f64 functions sit in the module and
//! the f32 ones in its `f32` submodule.

pub mod batch;
pub mod counts;
pub mod emit;
pub mod floating;
pub mod functions;
pub mod robot;
mod scalar;
mod split;
pub mod trace;
pub mod trig;

use crate::ident::{self, comment_safe};
use crate::system::System;
pub use counts::Counts;
pub use emit::{Float, Math};
pub use functions::{DERIVATIVES_MAX_DOF, Functions, Parameters, UnknownFunction};
use proc_macro2::TokenStream;
use quote::{format_ident, quote};
pub use split::{PIECE_OPS, SPLIT_OPS};
pub use trace::{Module, Traced};

/// The scalar type(s) of the generated functions.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ScalarType {
    #[default]
    F64,
    F32,
    /// f64 in the module, f32 in its `f32` submodule.
    Both,
}

/// Generation options; [`Options::default`] is f64 with libm, the module named after the
/// robot, no source named in the header.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Options {
    pub scalar: ScalarType,
    /// The module name; `None` uses the robot's (validated) name.
    pub module: Option<String>,
    pub math: Math,
    /// The description's name in the header (`arm.toml`, or a path relative to the crate);
    /// never an absolute path, so the output is the same from any directory.
    pub source: Option<String>,
    /// Which functions the module holds.
    pub functions: Functions,
    /// `Some(n)`: a `batch` submodule with the functions over `n` states at once.
    pub lanes: Option<usize>,
    pub parameters: Parameters,
}

impl Options {
    /// The parameters as a first argument of the functions ([`Parameters::Runtime`]).
    pub fn runtime_parameters(mut self) -> Options {
        self.parameters = Parameters::Runtime;
        self
    }

    /// Adds the `batch` submodule: each function over `lanes` states at once, structure of
    /// arrays with the lane innermost (`[[T; LANES]; DOF]`).
    pub fn lanes(mut self, lanes: usize) -> Options {
        self.lanes = Some(lanes);
        self
    }
}

/// Why generation failed (the description itself was already validated).
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum GenerateError {
    /// The requested module name is not a Rust identifier, or shadows a crate.
    ModuleName(String),
    /// A function asked for by name that the system's module does not have.
    UnknownFunction(UnknownFunction),
    /// A batch width outside `1..=MAX_LANES`.
    Lanes(usize),
    /// Run-time parameters asked of a system that has none (a mechanism).
    Parameters(String),
    /// An option that floating-base modules do not have yet (`"run-time parameters"`,
    /// `"batches"`), and the robot's name.
    Floating(String, &'static str),
}

/// The widest batch: 64 lanes of f64 are eight AVX-512 registers per value, past any gain.
pub const MAX_LANES: usize = 64;

impl From<UnknownFunction> for GenerateError {
    fn from(e: UnknownFunction) -> Self {
        GenerateError::UnknownFunction(e)
    }
}

impl std::fmt::Display for GenerateError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            GenerateError::ModuleName(name) if CRATES.contains(&name.as_str()) => write!(
                f,
                "module name {name:?} would shadow the `{name}` crate in your crate (try {:?})",
                format!("{name}_robot")
            ),
            GenerateError::ModuleName(name) => write!(
                f,
                "module name {name:?} is not a Rust identifier (try {:?})",
                ident::module_name(name)
            ),
            GenerateError::Parameters(name) => write!(
                f,
                "mechanism `{name}` has no run-time parameters (they are a robot's inertias and drive constants); generate it without them"
            ),
            GenerateError::Floating(name, what) => write!(
                f,
                "robot `{name}` has a floating base, whose modules have no {what} yet; generate it without them, or with a fixed base"
            ),
            GenerateError::Lanes(n) => write!(
                f,
                "a batch of {n} lanes: choose 1 to {MAX_LANES} states per call (4 or 8 suit AVX2 and AVX-512)"
            ),
            GenerateError::UnknownFunction(UnknownFunction { name, names }) => write!(
                f,
                "no function {name:?} in this module; its functions are {}",
                names.join(", ")
            ),
        }
    }
}

impl std::error::Error for GenerateError {}

/// Crates a generated module must not shadow: `include!` and `robot!` put the module in the
/// user's crate, where `mod core` would hide `::core` from every path but absolute ones.
const CRATES: &[&str] = &["core", "std", "alloc", "libm"];

/// The generated module: its source (formatted, with the header), what generation had to
/// say, and the operation counts of each function.
#[derive(Debug, Clone)]
pub struct Generated {
    pub code: String,
    /// Generation's own warnings (the description's are in [`crate::Loaded`]).
    pub warnings: Vec<String>,
    pub counts: FunctionCounts,
}

/// The operation counts of each emitted function, by name.
pub type FunctionCounts = Vec<(&'static str, Counts)>;

/// The generated module as formatted source with its header.
pub fn generate(system: &System, options: &Options) -> Result<Generated, GenerateError> {
    let (module, selected) = module(system, options)?;
    let mut pieces = Pieces::default();
    let (shell, counts, mut warnings) =
        assemble(&module, options, &mut |traced, float, depth, batch| {
            pieces.format(traced, float, options.math, depth, batch)
        })?;
    warnings.extend(selected);
    let shell: syn::File = syn::parse2(shell).expect("emitted tokens are a valid file");
    let mut code = header(&module, options, &counts);
    pieces.splice(&prettyplease::unparse(&shell), &mut code);
    Ok(Generated {
        code,
        warnings,
        counts,
    })
}

/// The generated module as tokens (what the proc macro expands to), with generation's
/// warnings.
pub fn tokens(
    system: &System,
    options: &Options,
) -> Result<(TokenStream, Vec<String>), GenerateError> {
    let (module, selected) = module(system, options)?;
    let (tokens, _, mut warnings) =
        assemble(&module, options, &mut |traced, float, depth, batch| {
            functions(traced, float, options.math, depth, batch)
        })?;
    warnings.extend(selected);
    Ok((tokens, warnings))
}

/// The system's part of the module with the options' functions and parameters.
fn module(system: &System, options: &Options) -> Result<(Module, Option<String>), GenerateError> {
    if let (Parameters::Runtime, Some(m)) = (options.parameters, system.mechanism()) {
        return Err(GenerateError::Parameters(m.name.clone()));
    }
    if let Some(robot) = system.robot().filter(|r| r.floating().is_some()) {
        let refused = match (options.parameters, options.lanes) {
            (Parameters::Runtime, _) => Some("run-time parameters"),
            (_, Some(_)) => Some("batches"),
            _ => None,
        };
        if let Some(what) = refused {
            return Err(GenerateError::Floating(robot.name.clone(), what));
        }
    }
    Ok(system.module(&options.functions, options.parameters)?)
}

/// Functions formatted one at a time, each in its module's nesting (so prettyplease breaks
/// its lines as in the whole file), and the marker item that stands for each in the module
/// shell: syn's tree of the whole module (850 MB for a 64-DOF chain) never exists at once.
#[derive(Default)]
struct Pieces {
    formatted: Vec<String>,
}

impl Pieces {
    /// Marker name of piece `k`.
    fn marker(k: usize) -> proc_macro2::Ident {
        format_ident!("DYNGEN_PIECE_{k}")
    }

    /// Emits and formats every function at `depth` modules deep; returns the markers.
    fn format(
        &mut self,
        traced: &[Traced],
        float: Float,
        math: Math,
        depth: usize,
        batch: bool,
    ) -> (TokenStream, FunctionCounts) {
        let (items, helpers, counts) = items(traced, float, math, depth, batch);
        let mut markers = TokenStream::new();
        for item in items {
            let marker = Self::marker(self.formatted.len());
            markers.extend(quote!(const #marker: () = ();));
            self.formatted.push(Self::unparse(item, depth));
        }
        markers.extend(helpers);
        (markers, counts)
    }

    /// `item` formatted inside `depth` modules, without their lines.
    fn unparse(item: TokenStream, depth: usize) -> String {
        let wrapped = (0..depth).fold(item, |inner, _| quote!(mod m { #inner }));
        let file: syn::File = syn::parse2(wrapped).expect("emitted tokens are a valid item");
        let text = prettyplease::unparse(&file);
        let lines: Vec<&str> = text.lines().collect();
        lines[depth..lines.len() - depth].join("\n")
    }

    /// Appends the formatted `shell` to `code` with each marker line replaced by its piece.
    fn splice(self, shell: &str, code: &mut String) {
        for line in shell.lines() {
            let piece = (line.trim_start().strip_prefix("const DYNGEN_PIECE_"))
                .and_then(|rest| rest.strip_suffix(": () = ();"))
                .and_then(|k| k.parse::<usize>().ok());
            code.push_str(piece.map_or(line, |k| &self.formatted[k]));
            code.push('\n');
        }
    }
}

/// The module name, and a warning when the system's own name had to change.
fn module_name(module: &Module, options: &Options) -> Result<(String, Vec<String>), GenerateError> {
    match &options.module {
        Some(name) if ident::is_identifier(name) && !CRATES.contains(&name.as_str()) => {
            Ok((name.clone(), Vec::new()))
        }
        Some(name) => Err(GenerateError::ModuleName(name.clone())),
        None if CRATES.contains(&module.name.as_str()) => {
            let renamed = format!("{}_robot", module.name);
            let warning = format!(
                "module `{}` would shadow the `{}` crate in your crate; generated as `{renamed}` (choose another with the module option)",
                module.name, module.name
            );
            Ok((renamed, vec![warning]))
        }
        None => Ok((module.name.clone(), Vec::new())),
    }
}

/// What stands for a module's functions, given its traced rows, a scalar type, a nesting
/// depth (1 in the module, 2 in its `f32` or `batch` submodule) and whether they are the
/// batch forms: their tokens, or markers.
type Bodies<'a> = dyn FnMut(&[Traced], Float, usize, bool) -> (TokenStream, FunctionCounts) + 'a;

/// The module's tokens around its functions, which `body` gives.
fn assemble(
    module: &Module,
    options: &Options,
    body: &mut Bodies<'_>,
) -> Result<(TokenStream, FunctionCounts, Vec<String>), GenerateError> {
    let (name, mut warnings) = module_name(module, options)?;
    if let Some(n) = options.lanes.filter(|n| !(1..=MAX_LANES).contains(n)) {
        return Err(GenerateError::Lanes(n));
    }
    let batchable = |t: &Traced| emit::has_batch_form(t.select, !t.guards.is_empty(), t.shape);
    let lanes = match options.lanes {
        Some(_) if !module.traced.iter().any(batchable) => {
            warnings.push(format!(
                "no batch module: none of `{}`'s functions has a batch form (a mechanism's can each refuse a pose, and a batch has no one answer to refuse with)",
                module.name
            ));
            None
        }
        lanes => lanes,
    };
    let name = format_ident!("{name}");
    let (primary, nested) = match options.scalar {
        ScalarType::F64 => (Float::F64, None),
        ScalarType::F32 => (Float::F32, None),
        ScalarType::Both => (Float::F64, Some(Float::F32)),
    };
    let floats: Vec<Float> = std::iter::once(primary).chain(nested).collect();
    let batch = |body: &mut Bodies<'_>, float: Float, depth: usize| {
        lanes.map(|lanes| {
            let (functions, _) = body(&module.traced, float, depth + 1, true);
            batch::module(lanes, functions)
        })
    };
    let (functions, counts) = body(&module.traced, primary, 1, false);
    let primary_batch = batch(body, primary, 1);
    let mut named: Vec<&str> = module.traced.iter().flat_map(Traced::names).collect();
    named.extend(module.arrays.iter().map(|a| a.len.constant));
    let shared = module
        .shared
        .iter()
        .filter(|s| named.contains(s))
        .map(|s| format_ident!("{s}"));
    let shared = quote!(pub use super::{#(#shared),*};);
    let nested = nested.map(|float| {
        let (functions, _) = body(&module.traced, float, 2, false);
        let batch = batch(body, float, 2);
        let arrays = arrays(module, float);
        let written = written(module, float, options.math, 2);
        quote! {
            /// The same functions in single precision.
            pub mod f32 {
                #shared
                #arrays
                #functions
                #written
                #batch
            }
        }
    });
    let (doc, lints, items) = (&module.doc, &module.lints, &module.items);
    let primary_arrays = arrays(module, primary);
    // A module named `ARM` is the user's choice: no lint about its case in their crate.
    let case = name
        .to_string()
        .contains(|c: char| c.is_ascii_uppercase())
        .then(|| quote!(#[allow(non_snake_case)]));
    let math = math_module(module, options.math, &floats);
    let written = written(module, primary, options.math, 1);
    let tokens = quote! {
        #[doc = #doc]
        #[allow(#lints)]
        #case
        pub mod #name {
            #items
            #primary_arrays
            #math
            #functions
            #written
            #primary_batch
            #nested
        }
    };
    Ok((tokens, counts, warnings))
}

/// The module's written functions in scalar type `float`, `depth` modules deep.
fn written(module: &Module, float: Float, math: Math, depth: usize) -> TokenStream {
    module
        .written
        .as_ref()
        .map_or_else(TokenStream::new, |w| (w.functions)(float, math, depth))
}

/// The private module through which every function reaches `libm`: one path, so that a
/// crate without the `libm` dependency gets one error, at this import, not one per call.
/// Only the functions some live node needs, in the module's scalar types.
fn math_module(module: &Module, math: Math, floats: &[Float]) -> TokenStream {
    use crate::sym::graph::Op;
    if math != Math::Libm {
        return TokenStream::new();
    }
    let (mut trig, mut sqrt, mut atan2) = (false, false, false);
    for name in module.written.iter().flat_map(|w| w.math) {
        match *name {
            "sin" | "cos" => trig = true,
            "sqrt" => sqrt = true,
            _ => atan2 = true,
        }
    }
    for t in &module.traced {
        let live = t.live(&t.outputs);
        for (op, _) in t.graph.ops().iter().zip(&live).filter(|(_, l)| **l) {
            match op {
                Op::Sin(_) | Op::Cos(_) => trig = true,
                Op::Sqrt(_) => sqrt = true,
                Op::Atan2(..) => atan2 = true,
                _ => {}
            }
        }
    }
    let mut names = Vec::new();
    for float in floats {
        let suffix = match float {
            Float::F64 => "",
            Float::F32 => "f",
        };
        let used = [
            (trig, "sincos"),
            (trig, "sin"),
            (trig, "cos"),
            (sqrt, "sqrt"),
            (atan2, "atan2"),
        ];
        for (_, name) in used.iter().filter(|(u, _)| *u) {
            names.push(format_ident!("{name}{suffix}"));
        }
    }
    if names.is_empty() {
        return TokenStream::new();
    }
    quote! {
        /// The math the functions call: the `libm` crate (`libm = "0.2"` in the
        /// `[dependencies]` of the crate that includes this module), through this one path.
        #[allow(unused_imports)]
        mod math {
            pub(super) use ::libm::{#(#names),*};
        }
    }
}

/// The module's constant arrays in scalar type `float`.
fn arrays(module: &Module, float: Float) -> TokenStream {
    let ty = emit::float_type(float);
    module
        .arrays
        .iter()
        .map(|a| {
            let (name, doc, len) = (format_ident!("{}", a.name), &a.doc, a.len.tokens());
            let values = a.values.iter().map(|&v| emit::literal(float, v));
            quote!(#[doc = #doc] pub const #name: [#ty; #len] = [#(#values),*];)
        })
        .collect()
}

/// Every function's tokens, in order.
fn functions(
    traced: &[Traced],
    float: Float,
    math: Math,
    depth: usize,
    batch: bool,
) -> (TokenStream, FunctionCounts) {
    let (items, helpers, counts) = items(traced, float, math, depth, batch);
    (quote!(#(#items)* #helpers), counts)
}

/// Each function of `traced` (or its batch form) as its own item `depth` modules deep, the
/// helpers they call, and the functions' operation counts.
fn items(
    traced: &[Traced],
    float: Float,
    math: Math,
    depth: usize,
    batch: bool,
) -> (Vec<TokenStream>, TokenStream, FunctionCounts) {
    let (mut items, mut counts) = (Vec::new(), Vec::new());
    if batch {
        let (mut needs, mut used) = (emit::BatchHelpers::default(), emit::Helpers::default());
        for f in traced
            .iter()
            .filter_map(|t| emit::batch_function(computed_in(t, float), float, math, depth))
        {
            items.push(f.tokens);
            needs |= f.batch;
            used |= f.helpers;
        }
        let mut helpers = batch::helpers(needs, float);
        if used.trig {
            helpers.extend(trig::kernel(float, false));
        }
        if used.fma || used.trig {
            helpers.extend(fma_function(float));
        }
        return (items, helpers, counts);
    }
    let mut helpers = emit::Helpers::default();
    for t in traced {
        let f = emit::function(computed_in(t, float), float, math, depth + 1);
        items.push(own_unit(t.name, f.tokens));
        counts.push((t.name, f.counts));
        helpers |= f.helpers;
    }
    (items, helper_functions(helpers, float, math), counts)
}

/// `function` (and its pieces), named `name`, in a private module of its own, re-exported.
/// rustc makes each module its own codegen unit, so LLVM optimises a robot's functions side
/// by side on the machine's cores instead of all in one unit on one core (Talos's release
/// build: 20-24 s in one module, 15-18 s so on two cores; docs/RELIABILITY.md).
fn own_unit(name: &str, function: TokenStream) -> TokenStream {
    let (unit, name) = (format_ident!("{name}_impl"), format_ident!("{name}"));
    // A function the user does not call is their dead code, not an unused import.
    quote! {
        #[allow(unused_imports)]
        pub use self::#unit::#name;
        mod #unit {
            #[allow(unused_imports)]
            use super::*;
            #function
        }
    }
}

/// The graph whose code computes `t` in `float`: its f32 form where it has one.
fn computed_in(t: &Traced, float: Float) -> &Traced {
    match (float, &t.single) {
        (Float::F32, Some(single)) => single,
        _ => t,
    }
}

/// The module-private functions the emitted ones call.
fn helper_functions(helpers: emit::Helpers, float: Float, math: Math) -> TokenStream {
    let mut items = TokenStream::new();
    if helpers.sign {
        items.extend(sign_function(float));
    }
    if helpers.fma || helpers.sincos_all {
        items.extend(fma_function(float));
    }
    if helpers.sincos_all {
        items.extend(sincos_all_function(math));
        items.extend(trig::kernel(float, false));
    }
    items
}

/// The sines and cosines of all of a function's angles in one call (f64, single-state).
fn sincos_all_function(math: Math) -> TokenStream {
    let bound = emit::literal(Float::F64, trig::BOUND_F64);
    let fallback = match math {
        Math::Libm => quote!(math::sincos(x)),
        Math::Std => quote!(f64::sin_cos(x)),
    };
    quote! {
        /// The sines and cosines of `x`: the branch-free polynomial on every angle, a loop
        /// LLVM vectorises, when all are within the polynomial's bound; else (one angle huge
        /// or NaN) the math library's `sincos` on each. The results pass through
        /// `black_box` so that they are stored once and each use loads its angle: left in
        /// vector registers, LLVM may keep them live across the whole function and extract
        /// each lane where it is used (floating Talos's `coriolis_vector` 1.35x slower so).
        #[inline(always)]
        fn sincos_all<const N: usize>(x: [f64; N]) -> ([f64; N], [f64; N]) {
            let (mut s, mut c) = ([0.0; N], [0.0; N]);
            let lanes = s.iter_mut().zip(c.iter_mut()).zip(&x);
            if x.iter().fold(true, |ok, a| ok & (a.abs() <= #bound)) {
                for ((s, c), &x) in lanes {
                    (*s, *c) = sincos_kernel(x);
                }
            } else {
                for ((s, c), &x) in lanes {
                    (*s, *c) = #fallback;
                }
            }
            core::hint::black_box((&mut s, &mut c));
            (s, c)
        }
    }
}

/// The fused multiply-add the emitted sums of products call. Rust never contracts `x * y + z`
/// on its own; where the build enables the instruction (x86-64 with `fma`, as
/// `-C target-cpu=native` on any recent CPU) this is one `vfmadd` and one rounding, and
/// elsewhere (a Cortex-M, a generic x86-64 build) the same two operations as before.
fn fma_function(float: Float) -> TokenStream {
    let (ty, set, fmadd, get) = match float {
        Float::F64 => (
            quote!(f64),
            quote!(_mm_set_sd),
            quote!(_mm_fmadd_sd),
            quote!(_mm_cvtsd_f64),
        ),
        Float::F32 => (
            quote!(f32),
            quote!(_mm_set_ss),
            quote!(_mm_fmadd_ss),
            quote!(_mm_cvtss_f32),
        ),
    };
    quote! {
        /// `x * y + z`, in one rounding where the build has fused multiply-add.
        #[inline(always)]
        fn fma(x: #ty, y: #ty, z: #ty) -> #ty {
            #[cfg(all(target_arch = "x86_64", target_feature = "fma"))]
            // SAFETY: the build enables the `fma` target feature these intrinsics need.
            unsafe {
                use core::arch::x86_64::{#set, #fmadd, #get};
                #get(#fmadd(#set(x), #set(y), #set(z)))
            }
            #[cfg(not(all(target_arch = "x86_64", target_feature = "fma")))]
            {
                x * y + z
            }
        }
    }
}

/// The sign function Coulomb friction calls.
fn sign_function(float: Float) -> TokenStream {
    let ty = match float {
        Float::F64 => quote!(f64),
        Float::F32 => quote!(f32),
    };
    quote! {
        /// -1, 0 or 1: the direction of Coulomb friction.
        #[inline]
        fn sign(x: #ty) -> #ty {
            if x > 0.0 {
                1.0
            } else if x < 0.0 {
                -1.0
            } else {
                0.0
            }
        }
    }
}

fn header(module: &Module, options: &Options, counts: &[(&str, Counts)]) -> String {
    let source = match &options.source {
        Some(source) => format!(" from {}", comment_safe(source)),
        None => String::new(),
    };
    let mut h = format!(
        "// @generated by dyngen {}{source}. Do not edit.\n//\n// {}\n//\n// Operation counts per call:\n",
        env!("CARGO_PKG_VERSION"),
        comment_safe(&module.summary),
    );
    // The kind's usual column, wider where a name needs it.
    let longest = counts.iter().map(|(name, _)| name.len()).max();
    let width = longest.unwrap_or(0).max(module.width);
    h.push_str(&format!(
        "//   {:<wide$} mul   add   neg   div  trig  sqrt\n",
        "function",
        wide = width + 1
    ));
    for (name, c) in counts {
        h.push_str(&format!(
            "//   {name:<width$} {:>5} {:>5} {:>5} {:>5} {:>5} {:>5}\n",
            c.mul, c.add, c.neg, c.div, c.trig, c.sqrt
        ));
    }
    h.push('\n');
    h
}
