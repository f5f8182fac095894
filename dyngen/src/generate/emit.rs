//! Emission: a traced function becomes a Rust function of `let` bindings.
//!
//! Nodes are visited in graph order (children first). A node gets a binding when it is used
//! more than once, is a math call, is an output, or would otherwise nest too deeply;
//! everything else is written inline into its one user. Sine and cosine of one angle come
//! from one `sincos` call (in a batch's lane loop, the module's branch-free `sincos_kernel`;
//! in a single-state f64 function of [`TRIG_ALL`] angles or more, one `sincos_all` over all
//! of them). Parentheses follow precedence, and never reassociate: the emitted code computes
//! exactly what the graph computes, except that a sum with an inline product is written
//! `fma(x, y, z)`, one rounding where the build has fused multiply-add and the same two
//! operations elsewhere.

use super::counts::Counts;
pub use super::scalar::{Float, Math};
use super::split::{self, Plan};
use super::trace::{Arg, Guard, Select, Shape, Slot, Traced};
use crate::sym::{Graph, Id, Input, Op};
use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::{format_ident, quote};

const MAX_INLINE_DEPTH: usize = 6;

/// Angles from which a single-state f64 function computes its sines and cosines all at once
/// with the branch-free polynomial, vectorised across the angles (padded to a multiple of
/// eight lanes so none is left to a scalar or masked tail), instead of one math-library
/// `sincos` per angle; it also spares the spills around each opaque call. Measured in one
/// process (docs/bench/fma-trig-ab): panda's gravity 54 -> 47 ns with its angles padded to
/// 8 (54 -> 64 unpadded); with fused multiply-add, Talos's functions (32 angles) 5 to 44 %
/// faster.
pub const TRIG_ALL: usize = 4;

/// The multiple the angles are padded to: eight f64 lanes, one AVX-512 vector or two of
/// AVX2. Padded to four, Solo-12's 12 angles took one full and one masked AVX-512 vector,
/// the masked one loaded back from the stack; padded to 16 its gravity took 0.66x to 0.73x
/// the time, its other functions 0.89x to 0.97x, over three builds, and an AVX2 build
/// timed the same (docs/bench/trig-latency-ab/, "Padding").
const TRIG_LANES: usize = 8;

/// Live nodes above which bindings become slots of a scratch array: every `let` opens a
/// debug-info scope nested in the previous one, and LLVM's DWARF writer recurses once per
/// scope, overflowing its stack on functions with tens of thousands of bindings. Constant
/// indices keep the array free of bounds checks, and LLVM turns it back into registers.
const SLOT_THRESHOLD: usize = 4000;

#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Prec {
    Atom,
    Unary,
    Mul,
    Add,
}

struct Emitter<'a> {
    graph: &'a Graph,
    args: &'a [Arg],
    float: Float,
    math: Math,
    /// The generated module's `math` (the one path to `libm`), from the function's module.
    math_path: TokenStream,
    /// The binding of each node, once it has one.
    names: Vec<Option<TokenStream>>,
    /// Bindings go to slots of one scratch array `t` instead of `let`s (huge functions).
    slots: bool,
    /// Inline depth of unbound nodes.
    depth: Vec<usize>,
    statements: Vec<TokenStream>,
    next: usize,
    /// Nodes whose guards are written.
    checked: Vec<Id>,
    /// Batch code: inputs are lane `l` of lane arrays, and trig is the branch-free kernel
    /// when the caller checked the angles' range before the lane loop.
    lanes: Option<Lanes>,
    guards: &'a [Guard],
    /// The function returns one scalar, whose last operation can be the result expression.
    scalar: bool,
}

/// `x * y + z` in one rounding, with the signs of `x` and `z` flipped where asked.
#[derive(Clone, Copy)]
struct Fused {
    x: Id,
    y: Id,
    z: Id,
    negate_x: bool,
    negate_z: bool,
}

/// How a batch function's lane loop computes sine and cosine.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Lanes {
    /// Every angle is an argument, range-checked before the loop: `sincos_kernel`.
    Kernel,
    /// Some angle is computed: the math library's `sincos`, which keeps the loop scalar.
    Checked,
}

/// The body and counts of one function.
pub struct EmittedFunction {
    pub tokens: TokenStream,
    /// The counts of the costliest case (of the one case of most functions).
    pub counts: Counts,
    pub helpers: Helpers,
}

/// The module-private functions the emitted code calls.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Helpers {
    /// `sign` (Coulomb friction).
    pub sign: bool,
    /// `sincos_kernel` (the angles of a batch's vectorised lane loop).
    pub trig: bool,
    /// `fma`: a product and a sum in one rounding where the target has the instruction.
    pub fma: bool,
    /// `sincos_all` (and the `sincos_kernel` it calls): a function's angles at once.
    pub sincos_all: bool,
}

impl std::ops::BitOrAssign for Helpers {
    fn bitor_assign(&mut self, other: Helpers) {
        self.sign |= other.sign;
        self.trig |= other.trig;
        self.fma |= other.fma;
        self.sincos_all |= other.sincos_all;
    }
}

/// The statements and result expression that compute some outputs of a traced function.
struct Body {
    statements: Vec<TokenStream>,
    result: TokenStream,
    counts: Counts,
    helpers: Helpers,
    live: Vec<bool>,
    /// The `#[inline(never)]` pieces the statements call (a large function's).
    pieces: Vec<TokenStream>,
}

/// `traced` as a function `depth` modules deep in the generated file (1 in its module).
pub fn function(traced: &Traced, float: Float, math: Math, depth: usize) -> EmittedFunction {
    let cases = traced.cases.len().max(1);
    let bodies: Vec<Body> = (0..cases)
        .map(|k| {
            let prefix = match traced.select {
                None => traced.name.to_string(),
                Some(_) => format!("{}_case{}", traced.name, k + 1),
            };
            body(
                traced,
                traced.outputs_of(k),
                float,
                math,
                depth,
                None,
                &prefix,
            )
        })
        .collect();
    let float_ty = float_type(float);
    let mut unused = Vec::new();
    let mut params: Vec<TokenStream> = traced
        .args
        .iter()
        .map(|arg| {
            let name = format_ident!("{}", arg.name);
            if !bodies
                .iter()
                .any(|b| uses_arg(&traced.graph, &b.live, *arg))
            {
                unused.push(quote!(let _ = #name;));
            }
            let len = arg.len.tokens();
            quote!(#name: &[#float_ty; #len])
        })
        .collect();
    let ret = match traced.shape {
        Shape::Scalar => quote!(#float_ty),
        Shape::Vector(len) => {
            let len = len.tokens();
            quote!([#float_ty; #len])
        }
        Shape::Matrix(rows, cols) => {
            let (rows, cols) = (rows.tokens(), cols.tokens());
            quote!([[#float_ty; #cols]; #rows])
        }
        Shape::Pose => quote!(([[#float_ty; 3]; 3], [#float_ty; 3])),
        Shape::Matrices(rows, cols) => {
            let cols = cols.tokens();
            let all = rows.iter().map(|r| {
                let r = r.tokens();
                quote!([[#float_ty; #cols]; #r])
            });
            quote!((#(#all),*))
        }
    };
    let ret = if traced.guards.is_empty() {
        ret
    } else {
        quote!(Result<#ret, PoseError>)
    };
    let costliest = (0..cases)
        .max_by_key(|&k| bodies[k].counts.flops())
        .unwrap_or(0);
    let counts = bodies[costliest].counts;
    let mut helpers = Helpers::default();
    for b in &bodies {
        helpers |= b.helpers;
    }
    let mut cases_own = Vec::new();
    let code = match traced.select {
        None => {
            let Body {
                statements, result, ..
            } = &bodies[0];
            quote!(#(#statements)* #result)
        }
        Some(select) => {
            let (arg, ty) = (
                format_ident!("{}", select.arg),
                format_ident!("{}", select.ty),
            );
            params.push(quote!(#arg: #ty));
            // Many cases together are one long function too: then each is its own.
            let total: usize = bodies.iter().map(|b| b.counts.flops()).sum();
            let own = total > split::PIECE_OPS;
            let arms: Vec<TokenStream> = traced
                .cases
                .iter()
                .zip(&bodies)
                .enumerate()
                .map(|(k, (variant, b))| {
                    let variant = format_ident!("{}", variant);
                    let (statements, result) = (&b.statements, &b.result);
                    if !own {
                        return quote!(#ty::#variant => { #(#statements)* #result });
                    }
                    let name = format_ident!("{}_case{}", traced.name, k + 1);
                    let used: Vec<&Arg> = traced
                        .args
                        .iter()
                        .filter(|a| uses_arg(&traced.graph, &b.live, **a))
                        .collect();
                    let params = used.iter().map(|a| {
                        let (name, len) = (format_ident!("{}", a.name), a.len.tokens());
                        quote!(#name: &[#float_ty; #len])
                    });
                    let passed = used.iter().map(|a| format_ident!("{}", a.name));
                    let doc = format!(" `{}` of `{ty}::{variant}`.", traced.name);
                    cases_own.push(quote! {
                        #[doc = #doc]
                        #[inline(never)]
                        fn #name(#(#params),*) -> #ret {
                            #(#statements)*
                            #result
                        }
                    });
                    quote!(#ty::#variant => #name(#(#passed),*),)
                })
                .collect();
            quote!(match #arg { #(#arms)* })
        }
    };
    let mut doc = vec![format!(" {}", traced.doc), String::new()];
    doc.push(match traced.select {
        None => format!(" Operations: {counts}."),
        Some(_) => format!(
            " Operations, for the costliest case (`{}`): {counts}.",
            traced.cases.get(costliest).map_or("", String::as_str)
        ),
    });
    let name = format_ident!("{}", traced.name);
    let pieces = bodies.iter().flat_map(|b| &b.pieces);
    EmittedFunction {
        tokens: quote! {
            #(#[doc = #doc])*
            pub fn #name(#(#params),*) -> #ret {
                #(#unused)*
                #code
            }
            #(#cases_own)*
            #(#pieces)*
        },
        counts,
        helpers,
    }
}

/// What a batch function needs from its module's `batch` helpers.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct BatchHelpers {
    /// `inside`: every lane of an angle argument within the polynomial's bound.
    pub inside: bool,
    /// `lane`: one state gathered from lane arrays (the out-of-range fallback).
    pub lane: bool,
    /// `each_vector`/`each_matrix`: the batch state by state through the single-state
    /// function, out of line.
    pub each_vector: bool,
    pub each_matrix: bool,
}

impl std::ops::BitOrAssign for BatchHelpers {
    fn bitor_assign(&mut self, o: BatchHelpers) {
        self.inside |= o.inside;
        self.lane |= o.lane;
        self.each_vector |= o.each_vector;
        self.each_matrix |= o.each_matrix;
    }
}

/// One batch function and what it calls.
pub struct EmittedBatch {
    pub tokens: TokenStream,
    pub helpers: Helpers,
    pub batch: BatchHelpers,
}

/// The batch form of `traced` over `LANES` states, structure of arrays with the lane
/// innermost: one loop over the lanes around the single-state body, which LLVM vectorises
/// when every angle is an argument (each is range-checked once, before the loop; a lane out
/// of the polynomial's range sends the whole batch through the single-state function).
/// `None` for what has no batch form: functions of several cases, with guards, or returning
/// poses or tuples.
pub fn batch_function(
    traced: &Traced,
    float: Float,
    math: Math,
    depth: usize,
) -> Option<EmittedBatch> {
    if !has_batch_form(traced.select, !traced.guards.is_empty(), traced.shape) {
        return None;
    }
    let ty = float_type(float);
    let zero = match float {
        Float::F64 => quote!(0.0f64),
        Float::F32 => quote!(0.0f32),
    };
    let ret = match traced.shape {
        Shape::Scalar => quote!([#ty; LANES]),
        Shape::Vector(len) => {
            let len = len.tokens();
            quote!([[#ty; LANES]; #len])
        }
        Shape::Matrix(rows, cols) => {
            let (rows, cols) = (rows.tokens(), cols.tokens());
            quote!([[[#ty; LANES]; #cols]; #rows])
        }
        Shape::Pose | Shape::Matrices(..) => return None,
    };
    let graph = &traced.graph;
    let live = traced.live(&traced.outputs);
    let mut angles: Vec<Id> = Vec::new();
    for (id, op) in graph.ops().iter().enumerate() {
        if let (true, Op::Sin(a) | Op::Cos(a)) = (live[id], op)
            && !angles.contains(a)
        {
            angles.push(*a);
        }
    }
    let all_args = angles.iter().all(|&a| matches!(graph.op(a), Op::Input(_)));
    let mode = if all_args {
        Lanes::Kernel
    } else {
        Lanes::Checked
    };
    let b = body(
        traced,
        &traced.outputs,
        float,
        math,
        depth,
        Some(mode),
        traced.name,
    );
    // The fallback passes every argument on, so none is unused then.
    let checked = all_args && !angles.is_empty();
    let mut batch = BatchHelpers::default();
    let mut params = Vec::new();
    let mut unused = Vec::new();
    for arg in &traced.args {
        let name = format_ident!("{}", arg.name);
        let len = arg.len.tokens();
        params.push(quote!(#name: &[[#ty; LANES]; #len]));
        if !checked && !uses_arg(graph, &b.live, *arg) {
            unused.push(quote!(let _ = #name;));
        }
    }
    let fallback = checked.then(|| {
        batch.inside = true;
        batch.lane = true;
        let checks = angles.iter().map(|&a| {
            let Op::Input(input) = graph.op(a) else {
                unreachable!("checked above")
            };
            let arg = traced.args.iter().find(|x| x.holds(input));
            let name = format_ident!("{}", arg.map_or("_", |x| x.name));
            let i = Literal::usize_unsuffixed(Slot::of(input).1);
            quote!(inside(&#name[#i]))
        });
        let name = format_ident!("{}", traced.name);
        let gathered = traced.args.iter().map(|arg| {
            let arg = format_ident!("{}", arg.name);
            quote!(&lane(#arg, l))
        });
        let by_state = quote!(|l| super::#name(#(#gathered),*));
        let by_state = match traced.shape {
            Shape::Scalar => quote!(core::array::from_fn(#by_state)),
            Shape::Vector(_) => {
                batch.each_vector = true;
                quote!(each_vector(#by_state))
            }
            _ => {
                batch.each_matrix = true;
                quote!(each_matrix(#by_state))
            }
        };
        let checks: Vec<TokenStream> = checks.collect();
        let within = match checks.as_slice() {
            [one] => quote!(#one),
            all => quote!((#(#all)&*)),
        };
        quote! {
            if !#within {
                return #by_state;
            }
        }
    });
    let columns = traced.columns.max(1);
    let names: Vec<Ident> = (0..traced.outputs.len())
        .map(|k| lane_output(traced.shape, k, columns))
        .collect();
    let result = match traced.shape {
        Shape::Vector(_) => quote!([#(#names),*]),
        Shape::Matrix(..) => {
            let rows = names.chunks(columns).map(|row| quote!([#(#row),*]));
            quote!([#(#rows),*])
        }
        _ => {
            let only = &names[0];
            quote!(#only)
        }
    };
    let (statements, stores) = (&b.statements, &b.result);
    let doc = [
        format!(" {}", traced.doc),
        String::new(),
        format!(
            " For `LANES` states at once, lane innermost; the same numbers as the single-state `{}` to round-off.",
            traced.name
        ),
        String::new(),
        format!(" Operations per state: {}.", b.counts),
    ];
    let name = format_ident!("{}", traced.name);
    Some(EmittedBatch {
        tokens: quote! {
            #(#[doc = #doc])*
            pub fn #name(#(#params),*) -> #ret {
                #(#unused)*
                #fallback
                #(let mut #names = [#zero; LANES];)*
                for l in 0..LANES {
                    #(#statements)*
                    #stores
                }
                #result
            }
        },
        helpers: b.helpers,
        batch,
    })
}

/// True when a function has a batch form: one case (no `select`), no guards, and a scalar,
/// vector or matrix result.
pub fn has_batch_form(select: Option<Select>, guarded: bool, shape: Shape) -> bool {
    select.is_none()
        && !guarded
        && matches!(shape, Shape::Scalar | Shape::Vector(_) | Shape::Matrix(..))
}

/// The lane array that holds output `k` of a batch function (`columns` to a matrix row):
/// one array per entry, each written whole by the lane loop and moved into the result, so
/// the result is neither zeroed first nor copied out.
fn lane_output(shape: Shape, k: usize, columns: usize) -> Ident {
    match shape {
        Shape::Scalar => format_ident!("out"),
        Shape::Vector(_) => format_ident!("out_{k}"),
        _ => format_ident!("out_{}_{}", k / columns, k % columns),
    }
}

/// The path of the generated module's private `math` module from `depth` modules deep.
pub(crate) fn math_path(depth: usize) -> TokenStream {
    let supers = (1..depth).map(|_| quote!(super::));
    quote!(#(#supers)* math)
}

/// The statements and result of `outputs`, one case of `traced`, `depth` modules deep;
/// a large function's pieces are named `prefix_partK`.
fn body(
    traced: &Traced,
    outputs: &[Id],
    float: Float,
    math: Math,
    depth: usize,
    lanes: Option<Lanes>,
    prefix: &str,
) -> Body {
    let graph = &traced.graph;
    let live = traced.live(outputs);
    let plan = match lanes {
        None => split::plan(graph, &live, outputs),
        Some(_) => None,
    };
    let mut e = Emitter::new(traced, float, math, depth, lanes);
    let mut helpers = Helpers::default();
    let mut pieces = Vec::new();
    let fallible = !traced.guards.is_empty();
    for g in &traced.guards {
        if matches!(graph.op(g.value), Op::Const(_) | Op::Input(_)) {
            e.check(g);
        }
    }
    match &plan {
        None => {
            e.slots = live.iter().filter(|&&l| l).count() > SLOT_THRESHOLD;
            helpers = e.nodes(&live, outputs, None);
        }
        Some(plan) => {
            for k in 0..plan.pieces() {
                let p = Emitter::new(traced, float, math, depth, None);
                let (piece, call, used) = e.piece(p, plan, k, &live, outputs, prefix);
                helpers |= used;
                pieces.push(piece);
                e.statements.push(call);
            }
            for (id, handed) in plan.handed.iter().enumerate() {
                if let Some(i) = handed {
                    e.names[id] = Some(handed_name(plan.home[id], *i));
                }
            }
        }
    }
    if lanes.is_some() {
        let result = e.lane_stores(traced.shape, outputs, traced.columns.max(1));
        e.declare_slots();
        return Body {
            statements: e.statements,
            result,
            counts: Counts::of(graph, &traced.roots(outputs)),
            helpers,
            live,
            pieces,
        };
    }
    let row = |e: &Emitter<'_>, row: &[Id]| {
        let items = row.iter().map(|&o| e.expr(o).0);
        quote!([#(#items),*])
    };
    let result = match traced.shape {
        Shape::Scalar => e.expr(outputs[0]).0,
        Shape::Vector(_) => row(&e, outputs),
        Shape::Matrix(..) => {
            let rows = outputs.chunks(traced.columns.max(1)).map(|r| row(&e, r));
            quote!([#(#rows),*])
        }
        Shape::Pose => {
            let rotation = outputs[..9].chunks(3).map(|r| row(&e, r));
            let translation = row(&e, &outputs[9..12]);
            quote!(([#(#rotation),*], #translation))
        }
        Shape::Matrices(..) => {
            let columns = traced.columns.max(1);
            let mut rest = outputs;
            let matrices = traced.parts.iter().map(|&rows| {
                let (m, tail) = rest.split_at(rows * columns);
                rest = tail;
                let rows = m.chunks(columns).map(|r| row(&e, r));
                quote!([#(#rows),*])
            });
            let matrices: Vec<_> = matrices.collect();
            quote!((#(#matrices),*))
        }
    };
    let result = if fallible {
        quote!(Ok(#result))
    } else {
        result
    };
    e.declare_slots();
    Body {
        statements: e.statements,
        result,
        counts: Counts::of(graph, &traced.roots(outputs)),
        helpers,
        live,
        pieces,
    }
}

/// Value `i` of the array piece `piece` of a split function returns: `p2[17]`.
fn handed_name(piece: usize, i: usize) -> TokenStream {
    let (array, i) = (
        format_ident!("p{}", piece + 1),
        Literal::usize_unsuffixed(i),
    );
    quote!(#array[#i])
}

/// The emitted float type, `f64` or `f32`.
pub fn float_type(float: Float) -> TokenStream {
    match float {
        Float::F64 => quote!(f64),
        Float::F32 => quote!(f32),
    }
}

/// `value` as a literal of the emitted float type, in its shortest round-trip form.
pub fn literal(float: Float, value: f64) -> TokenStream {
    literal_with_prec(float, value).0
}

fn literal_with_prec(float: Float, value: f64) -> (TokenStream, Prec) {
    if !value.is_finite() {
        // Validation bounds every input, so this is unreachable in practice; if it ever
        // happens the code still compiles and computes what the graph computes.
        let ty = float_type(float);
        let name = if value.is_nan() {
            quote!(NAN)
        } else if value > 0.0 {
            quote!(INFINITY)
        } else {
            quote!(NEG_INFINITY)
        };
        return (quote!(#ty::#name), Prec::Atom);
    }
    let lit = match float {
        Float::F64 => Literal::f64_unsuffixed(value.abs()),
        Float::F32 => Literal::f32_unsuffixed(value.abs() as f32),
    };
    if value < 0.0 {
        (quote!(-#lit), Prec::Unary)
    } else {
        (quote!(#lit), Prec::Atom)
    }
}

fn uses_arg(graph: &Graph, live: &[bool], arg: Arg) -> bool {
    graph
        .ops()
        .iter()
        .zip(live)
        .any(|(op, &l)| l && matches!(op, Op::Input(i) if arg.holds(*i)))
}

impl<'a> Emitter<'a> {
    fn new(
        traced: &'a Traced,
        float: Float,
        math: Math,
        depth: usize,
        lanes: Option<Lanes>,
    ) -> Self {
        Emitter {
            graph: &traced.graph,
            args: &traced.args,
            float,
            math,
            math_path: math_path(depth),
            names: vec![None; traced.graph.len()],
            slots: false,
            depth: vec![0; traced.graph.len()],
            statements: Vec::new(),
            next: 0,
            checked: Vec::new(),
            lanes,
            guards: &traced.guards,
            scalar: traced.shape == Shape::Scalar,
        }
    }

    /// Binds or inlines each `live` node in graph order (of a split function, those of
    /// one piece, binding each value that later pieces or the result read).
    fn nodes(&mut self, live: &[bool], outputs: &[Id], piece: Option<(&Plan, usize)>) -> Helpers {
        let graph = self.graph;
        let mut uses = vec![0usize; graph.len()];
        for (id, op) in graph.ops().iter().enumerate() {
            if live[id] {
                for c in op.children() {
                    uses[c as usize] += 1;
                }
            }
        }
        // A scalar's last operation is the returned expression itself, unless it is handed on.
        let scalar_tail = piece.is_none() && self.scalar;
        let mut is_output = vec![false; graph.len()];
        for &o in outputs {
            is_output[o as usize] = !scalar_tail;
        }
        for g in self.guards {
            is_output[g.value as usize] = true;
        }
        let handed = |id: usize| piece.is_some_and(|(plan, _)| plan.handed[id].is_some());
        let mut helpers = Helpers {
            sincos_all: self.trig_all(live, piece),
            ..Helpers::default()
        };
        for (id, op) in graph.ops().iter().enumerate() {
            if !live[id] || piece.is_some_and(|(plan, k)| plan.home[id] != k) {
                continue;
            }
            if self.names[id].is_some() {
                self.checks_of(id as Id);
                continue;
            }
            let id = id as Id;
            match *op {
                Op::Const(_) | Op::Input(_) => {}
                Op::Sin(a) | Op::Cos(a) => {
                    helpers.trig |= self.lanes == Some(Lanes::Kernel);
                    self.trig(a, live);
                }
                Op::Sqrt(_) | Op::Sign(_) | Op::Atan2(..) => {
                    helpers.sign |= matches!(op, Op::Sign(_));
                    self.bind(id);
                }
                _ => {
                    helpers.fma |= self.fused(id).is_some();
                    let deep = op
                        .children()
                        .map(|c| self.inline_depth(c))
                        .max()
                        .unwrap_or(0)
                        + 1;
                    let tail = scalar_tail && outputs[0] == id;
                    if uses[id as usize] > 1
                        || is_output[id as usize]
                        || handed(id as usize)
                        || (deep > MAX_INLINE_DEPTH && !tail)
                    {
                        self.bind(id);
                    } else {
                        self.depth[id as usize] = deep;
                    }
                }
            }
            if self.names[id as usize].is_some() {
                self.checks_of(id);
            }
        }
        helpers
    }

    /// Piece `k` of a split function, emitted by `p` (this emitter is the public
    /// function's): the piece's item, the statement that calls it, and its helpers.
    fn piece(
        &self,
        mut p: Emitter<'a>,
        plan: &Plan,
        k: usize,
        live: &[bool],
        outputs: &[Id],
        prefix: &str,
    ) -> (TokenStream, TokenStream, Helpers) {
        let graph = self.graph;
        let ty = self.float_type();
        let own = |id: usize| {
            live[id]
                && plan.home[id] == k
                && !matches!(graph.op(id as Id), Op::Const(_) | Op::Input(_))
        };
        p.slots = (0..graph.len()).filter(|&id| own(id)).count() > SLOT_THRESHOLD;
        // What the piece reads: the arguments, and the arrays of earlier pieces.
        let mut reads = vec![false; k];
        let mut args = vec![false; self.args.len()];
        for id in (0..graph.len()).filter(|&id| own(id)) {
            for c in graph.op(id as Id).children() {
                match graph.op(c) {
                    Op::Input(i) => {
                        for (a, arg) in self.args.iter().enumerate() {
                            args[a] |= arg.holds(i);
                        }
                    }
                    Op::Const(_) => {}
                    _ if plan.home[c as usize] < k => {
                        let (from, i) = (plan.home[c as usize], plan.handed[c as usize]);
                        reads[from] = true;
                        p.names[c as usize] = i.map(|i| handed_name(from, i));
                    }
                    _ => {}
                }
            }
        }
        let helpers = p.nodes(live, outputs, Some((plan, k)));
        p.declare_slots();
        let mut handed: Vec<(usize, Id)> = (0..graph.len())
            .filter(|&id| own(id))
            .filter_map(|id| plan.handed[id].map(|i| (i, id as Id)))
            .collect();
        handed.sort_unstable();
        let values = handed.iter().map(|&(_, id)| p.expr(id).0);
        let len = Literal::usize_unsuffixed(plan.lens[k]);
        let mut params = Vec::new();
        let mut passed = Vec::new();
        for (arg, _) in self.args.iter().zip(&args).filter(|(_, used)| **used) {
            let (name, len) = (format_ident!("{}", arg.name), arg.len.tokens());
            params.push(quote!(#name: &[#ty; #len]));
            passed.push(quote!(#name));
        }
        for from in (0..k).filter(|&j| reads[j]) {
            let name = format_ident!("p{}", from + 1);
            let len = Literal::usize_unsuffixed(plan.lens[from]);
            params.push(quote!(#name: &[#ty; #len]));
            passed.push(quote!(&#name));
        }
        let name = format_ident!("{}_part{}", prefix, k + 1);
        let doc = format!(
            " Part {} of {} of `{}` (one function this long would take the compiler minutes), returning what the later parts read.",
            k + 1,
            plan.pieces(),
            prefix
        );
        let statements = &p.statements;
        let result = format_ident!("p{}", k + 1);
        // A piece that checks a guard returns its error, which the caller passes on.
        let (ret, value, call) = if self.guards.is_empty() {
            (
                quote!([#ty; #len]),
                quote!([#(#values),*]),
                quote!(let #result = #name(#(#passed),*);),
            )
        } else {
            (
                quote!(Result<[#ty; #len], PoseError>),
                quote!(Ok([#(#values),*])),
                quote!(let #result = #name(#(#passed),*)?;),
            )
        };
        // A late piece can read the arrays of many earlier ones.
        let many = (params.len() > 7).then(|| quote!(#[allow(clippy::too_many_arguments)]));
        let item = quote! {
            #[doc = #doc]
            #[inline(never)]
            #many
            fn #name(#(#params),*) -> #ret {
                #(#statements)*
                #value
            }
        };
        (item, call, helpers)
    }

    /// The batch loop's stores of lane `l`: `out_i_j[l] = ...` for each output (`lane_output`).
    fn lane_stores(&self, shape: Shape, outputs: &[Id], columns: usize) -> TokenStream {
        let stores = outputs.iter().enumerate().map(|(k, &o)| {
            let value = self.expr(o).0;
            let name = lane_output(shape, k, columns);
            quote!(#name[l] = #value;)
        });
        quote!(#(#stores)*)
    }

    fn float_type(&self) -> TokenStream {
        float_type(self.float)
    }

    /// The early return of one guard: written so that NaN fails it.
    fn check(&mut self, g: &Guard) {
        let (v, _) = self.expr(g.value);
        // A range's `contains` is false for NaN, so a NaN pose is refused too.
        let (min, max) = (self.literal(g.min).0, self.literal(g.max).0);
        let failed = match (g.min.is_finite(), g.max.is_finite()) {
            (true, true) => quote!(!(#min..=#max).contains(&#v)),
            (true, false) => quote!(!(#min..).contains(&#v)),
            (false, true) => quote!(!(..=#max).contains(&#v)),
            (false, false) => quote!(#v.is_nan()),
        };
        let error = format_ident!("{}", g.error.name());
        let error = match g.error.leg() {
            Some(leg) => {
                let leg = Literal::usize_unsuffixed(leg);
                quote!(PoseError::#error { leg: #leg })
            }
            None => quote!(PoseError::#error),
        };
        self.statements.push(quote! {
            if #failed {
                return Err(#error);
            }
        });
    }

    /// The guards on a node that has just been bound.
    fn checks_of(&mut self, id: Id) {
        let guards = self.guards;
        for g in guards.iter().filter(|g| g.value == id) {
            if !self.checked.contains(&id) {
                self.check(g);
            }
        }
        self.checked.push(id);
    }

    fn inline_depth(&self, id: Id) -> usize {
        match self.graph.op(id) {
            Op::Const(_) | Op::Input(_) => 0,
            _ if self.names[id as usize].is_some() => 0,
            _ => self.depth[id as usize],
        }
    }

    /// The scratch array, first, once every binding has its slot.
    fn declare_slots(&mut self) {
        if self.slots {
            let len = Literal::usize_unsuffixed(self.next);
            let zero = self.literal(0.0).0;
            let float_ty = self.float_type();
            self.statements
                .insert(0, quote!(let mut t: [#float_ty; #len] = [#zero; #len];));
        }
    }

    fn fresh(&mut self) -> Ident {
        self.next += 1;
        format_ident!("x{}", self.next)
    }

    fn bind(&mut self, id: Id) {
        let (value, _) = self.expr_unbound(id);
        if self.slots {
            let slot = Literal::usize_unsuffixed(self.next);
            self.next += 1;
            self.statements.push(quote!(t[#slot] = #value;));
            self.names[id as usize] = Some(quote!(t[#slot]));
            return;
        }
        let name = self.fresh();
        self.statements.push(quote!(let #name = #value;));
        self.names[id as usize] = Some(quote!(#name));
    }

    /// Binds the sines and cosines of every angle that is an argument with one
    /// `sincos_all` call, in single-state f64 code that needs at least [`TRIG_ALL`] of
    /// them; true if it did.
    fn trig_all(&mut self, live: &[bool], piece: Option<(&Plan, usize)>) -> bool {
        if self.lanes.is_some() || self.float != Float::F64 {
            return false;
        }
        let graph = self.graph;
        let mine = |id: usize| live[id] && piece.is_none_or(|(plan, k)| plan.home[id] == k);
        // Each angle `q[i]` with the nodes of its sine and cosine, in the order of `i`.
        let mut angles: Vec<(u16, Id, Option<usize>, Option<usize>)> = Vec::new();
        for (id, op) in graph.ops().iter().enumerate() {
            let (angle, is_sin) = match *op {
                Op::Sin(a) => (a, true),
                Op::Cos(a) => (a, false),
                _ => continue,
            };
            let Op::Input(Input::Q(i)) = graph.op(angle) else {
                continue;
            };
            if !mine(id) || self.names[id].is_some() {
                continue;
            }
            let k = match angles.iter().position(|a| a.0 == i) {
                Some(k) => k,
                None => {
                    angles.push((i, angle, None, None));
                    angles.len() - 1
                }
            };
            if is_sin {
                angles[k].2 = Some(id);
            } else {
                angles[k].3 = Some(id);
            }
        }
        if angles.len() < TRIG_ALL {
            return false;
        }
        angles.sort_by_key(|a| a.0);
        let padding = angles.len().next_multiple_of(TRIG_LANES) - angles.len();
        let (mut sines, mut cosines, mut args) = (Vec::new(), Vec::new(), Vec::new());
        for &(_, angle, sin, cos) in &angles {
            let (s, c) = self.trig_names(angle);
            for (node, name, out) in [(sin, s, &mut sines), (cos, c, &mut cosines)] {
                out.push(match node {
                    Some(node) => {
                        self.names[node] = Some(quote!(#name));
                        quote!(#name)
                    }
                    None => quote!(_),
                });
            }
            args.push(self.expr(angle).0);
        }
        sines.extend(std::iter::repeat_n(quote!(_), padding));
        cosines.extend(std::iter::repeat_n(quote!(_), padding));
        args.extend(std::iter::repeat_n(self.literal(0.0).0, padding));
        self.statements
            .push(quote!(let ([#(#sines),*], [#(#cosines),*]) = sincos_all([#(#args),*]);));
        true
    }

    /// The names of the sine and cosine of `angle`: `s3`, `c3` for `q[3]`.
    fn trig_names(&mut self, angle: Id) -> (Ident, Ident) {
        match self.graph.op(angle) {
            Op::Input(Input::Q(i)) => (format_ident!("s{}", i), format_ident!("c{}", i)),
            _ => {
                let k = self.fresh();
                (format_ident!("s_{}", k), format_ident!("c_{}", k))
            }
        }
    }

    /// Binds the sine and cosine of `angle` (those live): one `sincos` call of the math
    /// library (a batch's vectorised lane loop: of the module's `sincos_kernel`).
    fn trig(&mut self, angle: Id, live: &[bool]) {
        let find = |want_sin: bool| {
            self.graph.ops().iter().enumerate().position(|(id, op)| {
                live[id]
                    && match op {
                        Op::Sin(a) => want_sin && *a == angle,
                        Op::Cos(a) => !want_sin && *a == angle,
                        _ => false,
                    }
            })
        };
        let (sin, cos) = (find(true), find(false));
        let (arg, _) = self.expr(angle);
        let (s, c) = self.trig_names(angle);
        let (f, suffix) = match self.float {
            Float::F64 => ("f64", ""),
            Float::F32 => ("f32", "f"),
        };
        let float = format_ident!("{}", f);
        let libm = |name: &str| format_ident!("{}{}", name, suffix);
        let path = &self.math_path;
        let statement = match (sin.is_some(), cos.is_some(), self.math, self.lanes) {
            (_, _, _, Some(Lanes::Kernel)) => {
                let bind = |name: &Ident, used: bool| if used { quote!(#name) } else { quote!(_) };
                let (bs, bc) = (bind(&s, sin.is_some()), bind(&c, cos.is_some()));
                quote!(let (#bs, #bc) = sincos_kernel(#arg);)
            }
            (true, true, Math::Libm, _) => {
                let call = libm("sincos");
                quote!(let (#s, #c) = #path::#call(#arg);)
            }
            (true, true, Math::Std, _) => quote!(let (#s, #c) = #float::sin_cos(#arg);),
            (true, false, Math::Libm, _) => {
                let call = libm("sin");
                quote!(let #s = #path::#call(#arg);)
            }
            (true, false, Math::Std, _) => quote!(let #s = #float::sin(#arg);),
            (false, _, Math::Libm, _) => {
                let call = libm("cos");
                quote!(let #c = #path::#call(#arg);)
            }
            (false, _, Math::Std, _) => quote!(let #c = #float::cos(#arg);),
        };
        self.statements.push(statement);
        if let Some(id) = sin {
            self.names[id] = Some(quote!(#s));
        }
        if let Some(id) = cos {
            self.names[id] = Some(quote!(#c));
        }
    }

    fn literal(&self, value: f64) -> (TokenStream, Prec) {
        literal_with_prec(self.float, value)
    }

    /// A node as an expression: its binding if it has one, else written out.
    fn expr(&self, id: Id) -> (TokenStream, Prec) {
        match &self.names[id as usize] {
            Some(name) => (quote!(#name), Prec::Atom),
            None => self.expr_unbound(id),
        }
    }

    fn operand(&self, id: Id, parens_from: Prec) -> TokenStream {
        let (e, p) = self.expr(id);
        if p >= parens_from { quote!((#e)) } else { e }
    }

    /// `id` as `fma(x, y, z)` when it adds or subtracts a product written inline: `p + z`,
    /// `z + p` and `p - z` fuse as `fma(x, y, +-z)`, `z - p` as `fma(-x, y, z)`, which
    /// without the instruction compute the same bits as the unfused form.
    fn fused(&self, id: Id) -> Option<Fused> {
        let product = |p: Id| match self.graph.op(p) {
            Op::Mul(x, y) if self.names[p as usize].is_none() && self.unit_factor(p).is_none() => {
                Some((x, y))
            }
            _ => None,
        };
        let fused = |(x, y), z, negate_x, negate_z| Fused {
            x,
            y,
            z,
            negate_x,
            negate_z,
        };
        match self.graph.op(id) {
            Op::Add(a, b) => match (product(a), product(b)) {
                (Some(p), _) => Some(fused(p, b, false, false)),
                (None, Some(p)) => Some(fused(p, a, false, false)),
                _ => None,
            },
            Op::Sub(a, b) => match (product(a), product(b)) {
                (Some(p), _) => Some(fused(p, b, false, true)),
                (None, Some(p)) => Some(fused(p, a, true, false)),
                _ => None,
            },
            _ => None,
        }
    }

    /// A product whose constant factor rounds to +-1 in f32 multiplies exactly as the
    /// identity or a negation, and is written so (the same bits, and no `-1.0 * x` in the
    /// code): `Some(negated)` for such a product.
    fn unit_factor(&self, product: Id) -> Option<bool> {
        match (self.graph.op(product), self.float) {
            (Op::Mul(a, _), Float::F32) => match self.graph.constant(a).map(|c| c as f32) {
                Some(1.0) => Some(false),
                Some(-1.0) => Some(true),
                _ => None,
            },
            _ => None,
        }
    }

    /// `id`, or its negation: a constant's negated literal, else `-x`.
    fn signed(&self, id: Id, negate: bool) -> TokenStream {
        match (negate, self.graph.constant(id)) {
            (false, _) => self.expr(id).0,
            (true, Some(c)) => self.literal(-c).0,
            (true, None) => {
                let x = self.operand(id, Prec::Mul);
                quote!(-#x)
            }
        }
    }

    fn expr_unbound(&self, id: Id) -> (TokenStream, Prec) {
        if let Some(f) = self.fused(id) {
            let (x, y, z) = (
                self.signed(f.x, f.negate_x),
                self.expr(f.y).0,
                self.signed(f.z, f.negate_z),
            );
            return (quote!(fma(#x, #y, #z)), Prec::Atom);
        }
        match self.graph.op(id) {
            Op::Const(bits) => self.literal(f64::from_bits(bits)),
            Op::Input(input) => {
                let arg = self.args.iter().find(|a| a.holds(input));
                let name = Ident::new(arg.map_or("_", |a| a.name), Span::call_site());
                let i = match input {
                    Input::Q(i)
                    | Input::Qd(i)
                    | Input::Qdd(i)
                    | Input::Tau(i)
                    | Input::X(i)
                    | Input::U(i)
                    | Input::P(i) => Literal::usize_unsuffixed(i as usize),
                };
                match self.lanes {
                    Some(_) => (quote!(#name[#i][l]), Prec::Atom),
                    None => (quote!(#name[#i]), Prec::Atom),
                }
            }
            Op::Add(a, b) | Op::Sub(a, b) => {
                let sub = matches!(self.graph.op(id), Op::Sub(..));
                // x + (-c) is written x - c, and x - (-c) as x + c: the same IEEE result.
                let (b_neg, b_abs) = match self.graph.constant(b) {
                    Some(c) if c < 0.0 => (true, Some(self.literal(-c).0)),
                    _ => (false, None),
                };
                let (l, _) = self.expr(a);
                let r = match b_abs {
                    Some(abs) => abs,
                    None => self.operand(b, Prec::Add),
                };
                if sub != b_neg {
                    (quote!(#l - #r), Prec::Add)
                } else {
                    (quote!(#l + #r), Prec::Add)
                }
            }
            Op::Mul(a, b) | Op::Div(a, b) => {
                match self.unit_factor(id) {
                    Some(false) => return self.expr(b),
                    Some(true) => {
                        let x = self.operand(b, Prec::Mul);
                        return (quote!(-#x), Prec::Unary);
                    }
                    None => {}
                }
                let l = self.operand(a, Prec::Add);
                let r = self.operand(b, Prec::Mul);
                if matches!(self.graph.op(id), Op::Mul(..)) {
                    (quote!(#l * #r), Prec::Mul)
                } else {
                    (quote!(#l / #r), Prec::Mul)
                }
            }
            Op::Neg(a) => {
                let x = self.operand(a, Prec::Mul);
                (quote!(-#x), Prec::Unary)
            }
            Op::Sqrt(a) => {
                let (x, _) = self.expr(a);
                let path = &self.math_path;
                let call = match (self.math, self.float) {
                    (Math::Libm, Float::F64) => quote!(#path::sqrt(#x)),
                    (Math::Libm, Float::F32) => quote!(#path::sqrtf(#x)),
                    (Math::Std, Float::F64) => quote!(f64::sqrt(#x)),
                    (Math::Std, Float::F32) => quote!(f32::sqrt(#x)),
                };
                (call, Prec::Atom)
            }
            Op::Sign(a) => {
                let (x, _) = self.expr(a);
                (quote!(sign(#x)), Prec::Atom)
            }
            Op::Atan2(y, x) => {
                let ((y, _), (x, _)) = (self.expr(y), self.expr(x));
                let path = &self.math_path;
                let call = match (self.math, self.float) {
                    (Math::Libm, Float::F64) => quote!(#path::atan2(#y, #x)),
                    (Math::Libm, Float::F32) => quote!(#path::atan2f(#y, #x)),
                    (Math::Std, Float::F64) => quote!(f64::atan2(#y, #x)),
                    (Math::Std, Float::F32) => quote!(f32::atan2(#y, #x)),
                };
                (call, Prec::Atom)
            }
            Op::Sin(_) | Op::Cos(_) => unreachable!("sine and cosine are bound by `trig` first"),
        }
    }
}
