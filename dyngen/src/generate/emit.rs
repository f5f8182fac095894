//! Emission: a traced function becomes a Rust function of `let` bindings.
//!
//! Nodes are visited in graph order (children first). A node gets a binding when it is used
//! more than once, is a math call, is an output, or would otherwise nest too deeply;
//! everything else is written inline into its one user. Sine and cosine of one angle come
//! from one `sincos` call. Parentheses follow precedence, and never reassociate: the emitted
//! code computes exactly what the graph computes.

use super::counts::Counts;
use super::trace::{Arg, Shape, Traced};
use crate::sym::{Graph, Id, Input, Op};
use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::{format_ident, quote};

/// The floating-point type of the emitted code.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Float {
    F64,
    F32,
}

/// Where `sin`, `cos` and `sqrt` come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Math {
    /// The `libm` crate: works in `#![no_std]`.
    #[default]
    Libm,
    /// The standard library's inherent float methods.
    Std,
}

const MAX_INLINE_DEPTH: usize = 6;

#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Prec {
    Atom,
    Unary,
    Mul,
    Add,
}

struct Emitter<'a> {
    graph: &'a Graph,
    float: Float,
    math: Math,
    /// The binding of each node, once it has one.
    names: Vec<Option<Ident>>,
    /// Inline depth of unbound nodes.
    depth: Vec<usize>,
    statements: Vec<TokenStream>,
    next: usize,
}

/// The body and counts of one function.
pub struct EmittedFunction {
    pub tokens: TokenStream,
    pub counts: Counts,
    pub uses_sign: bool,
}

pub fn function(traced: &Traced, float: Float, math: Math) -> EmittedFunction {
    let graph = &traced.graph;
    let live = graph.live(&traced.outputs);
    let mut uses = vec![0usize; graph.len()];
    for (id, op) in graph.ops().iter().enumerate() {
        if live[id] {
            for c in op.children() {
                uses[c as usize] += 1;
            }
        }
    }
    let scalar_tail = traced.shape == Shape::Scalar;
    let mut is_output = vec![false; graph.len()];
    for &o in &traced.outputs {
        is_output[o as usize] = !scalar_tail;
    }
    let mut e = Emitter {
        graph,
        float,
        math,
        names: vec![None; graph.len()],
        depth: vec![0; graph.len()],
        statements: Vec::new(),
        next: 0,
    };
    let mut uses_sign = false;
    for (id, op) in graph.ops().iter().enumerate() {
        if !live[id] || e.names[id].is_some() {
            continue;
        }
        let id = id as Id;
        match *op {
            Op::Const(_) | Op::Input(_) => {}
            Op::Sin(a) | Op::Cos(a) => e.trig(a, &live),
            Op::Sqrt(_) | Op::Sign(_) => {
                uses_sign |= matches!(op, Op::Sign(_));
                e.bind(id);
            }
            _ => {
                let deep = op.children().map(|c| e.inline_depth(c)).max().unwrap_or(0) + 1;
                let tail = scalar_tail && traced.outputs[0] == id;
                if uses[id as usize] > 1
                    || is_output[id as usize]
                    || (deep > MAX_INLINE_DEPTH && !tail)
                {
                    e.bind(id);
                } else {
                    e.depth[id as usize] = deep;
                }
            }
        }
    }
    let columns = traced.columns;
    let result = match traced.shape {
        Shape::Scalar => e.expr(traced.outputs[0]).0,
        Shape::Vector | Shape::State => {
            let items = traced.outputs.iter().map(|&o| e.expr(o).0);
            quote!([#(#items),*])
        }
        Shape::Matrix | Shape::StateByInput => {
            let rows = traced.outputs.chunks(columns.max(1)).map(|row| {
                let items = row.iter().map(|&o| e.expr(o).0);
                quote!([#(#items),*])
            });
            quote!([#(#rows),*])
        }
    };
    let float_ty = e.float_type();
    let mut unused = Vec::new();
    let params = traced.args.iter().map(|arg| {
        let name = format_ident!("{}", arg.name());
        if !uses_arg(graph, &live, *arg) {
            unused.push(quote!(let _ = #name;));
        }
        if arg.is_state() {
            quote!(#name: &[#float_ty; STATE])
        } else {
            quote!(#name: &[#float_ty; DOF])
        }
    });
    let params: Vec<TokenStream> = params.collect();
    let ret = match traced.shape {
        Shape::Scalar => quote!(#float_ty),
        Shape::Vector => quote!([#float_ty; DOF]),
        Shape::Matrix => quote!([[#float_ty; DOF]; DOF]),
        Shape::State => quote!([#float_ty; STATE]),
        Shape::StateByInput => quote!([[#float_ty; DOF]; STATE]),
    };
    let counts = Counts::of(graph, &traced.outputs);
    let doc = [
        format!(" {}", traced.doc),
        String::new(),
        format!(" Operations: {counts}."),
    ];
    let name = format_ident!("{}", traced.name);
    let statements = &e.statements;
    EmittedFunction {
        tokens: quote! {
            #(#[doc = #doc])*
            pub fn #name(#(#params),*) -> #ret {
                #(#unused)*
                #(#statements)*
                #result
            }
        },
        counts,
        uses_sign,
    }
}

fn uses_arg(graph: &Graph, live: &[bool], arg: Arg) -> bool {
    graph.ops().iter().zip(live).any(|(op, &l)| {
        l && matches!(
            (op, arg),
            (Op::Input(Input::Q(_)), Arg::Q)
                | (Op::Input(Input::Qd(_)), Arg::Qd)
                | (Op::Input(Input::Qdd(_)), Arg::Qdd)
                | (Op::Input(Input::Tau(_)), Arg::Tau)
                | (Op::Input(Input::X(_)), Arg::X)
                | (Op::Input(Input::U(_)), Arg::U)
        )
    })
}

impl Emitter<'_> {
    fn float_type(&self) -> TokenStream {
        match self.float {
            Float::F64 => quote!(f64),
            Float::F32 => quote!(f32),
        }
    }

    fn inline_depth(&self, id: Id) -> usize {
        match self.graph.op(id) {
            Op::Const(_) | Op::Input(_) => 0,
            _ if self.names[id as usize].is_some() => 0,
            _ => self.depth[id as usize],
        }
    }

    fn fresh(&mut self) -> Ident {
        self.next += 1;
        format_ident!("x{}", self.next)
    }

    fn bind(&mut self, id: Id) {
        let (value, _) = self.expr_unbound(id);
        let name = self.fresh();
        self.statements.push(quote!(let #name = #value;));
        self.names[id as usize] = Some(name);
    }

    /// Binds the sine and cosine of `angle`, with one `sincos` call when both are live.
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
        let (s, c) = match self.graph.op(angle) {
            Op::Input(Input::Q(i)) => (format_ident!("s{}", i), format_ident!("c{}", i)),
            _ => {
                let k = self.fresh();
                (format_ident!("s_{}", k), format_ident!("c_{}", k))
            }
        };
        let (f, suffix) = match self.float {
            Float::F64 => ("f64", ""),
            Float::F32 => ("f32", "f"),
        };
        let float = format_ident!("{}", f);
        let libm = |name: &str| format_ident!("{}{}", name, suffix);
        let statement = match (sin.is_some(), cos.is_some(), self.math) {
            (true, true, Math::Libm) => {
                let call = libm("sincos");
                quote!(let (#s, #c) = ::libm::#call(#arg);)
            }
            (true, true, Math::Std) => quote!(let (#s, #c) = #float::sin_cos(#arg);),
            (true, false, Math::Libm) => {
                let call = libm("sin");
                quote!(let #s = ::libm::#call(#arg);)
            }
            (true, false, Math::Std) => quote!(let #s = #float::sin(#arg);),
            (false, _, Math::Libm) => {
                let call = libm("cos");
                quote!(let #c = ::libm::#call(#arg);)
            }
            (false, _, Math::Std) => quote!(let #c = #float::cos(#arg);),
        };
        self.statements.push(statement);
        if let Some(id) = sin {
            self.names[id] = Some(s);
        }
        if let Some(id) = cos {
            self.names[id] = Some(c);
        }
    }

    fn literal(&self, value: f64) -> (TokenStream, Prec) {
        if !value.is_finite() {
            // Validation bounds every input, so this is unreachable in practice; if it ever
            // happens the code still compiles and computes what the graph computes.
            let ty = self.float_type();
            let name = if value.is_nan() {
                quote!(NAN)
            } else if value > 0.0 {
                quote!(INFINITY)
            } else {
                quote!(NEG_INFINITY)
            };
            return (quote!(#ty::#name), Prec::Atom);
        }
        let lit = match self.float {
            Float::F64 => Literal::f64_unsuffixed(value.abs()),
            Float::F32 => Literal::f32_unsuffixed(value.abs() as f32),
        };
        if value < 0.0 {
            (quote!(-#lit), Prec::Unary)
        } else {
            (quote!(#lit), Prec::Atom)
        }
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

    fn expr_unbound(&self, id: Id) -> (TokenStream, Prec) {
        let input = |name: &str, i: u16| {
            let name = Ident::new(name, Span::call_site());
            let i = Literal::usize_unsuffixed(i as usize);
            (quote!(#name[#i]), Prec::Atom)
        };
        match self.graph.op(id) {
            Op::Const(bits) => self.literal(f64::from_bits(bits)),
            Op::Input(Input::Q(i)) => input("q", i),
            Op::Input(Input::Qd(i)) => input("qd", i),
            Op::Input(Input::Qdd(i)) => input("qdd", i),
            Op::Input(Input::Tau(i)) => input("tau", i),
            Op::Input(Input::X(i)) => input("x", i),
            Op::Input(Input::U(i)) => input("u", i),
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
                let call = match (self.math, self.float) {
                    (Math::Libm, Float::F64) => quote!(::libm::sqrt(#x)),
                    (Math::Libm, Float::F32) => quote!(::libm::sqrtf(#x)),
                    (Math::Std, Float::F64) => quote!(f64::sqrt(#x)),
                    (Math::Std, Float::F32) => quote!(f32::sqrt(#x)),
                };
                (call, Prec::Atom)
            }
            Op::Sign(a) => {
                let (x, _) = self.expr(a);
                (quote!(sign(#x)), Prec::Atom)
            }
            Op::Sin(_) | Op::Cos(_) => unreachable!("sine and cosine are bound by `trig` first"),
        }
    }
}
