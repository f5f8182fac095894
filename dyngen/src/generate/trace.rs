//! The generation contract, written once for every kind of system: a function of the
//! generated module is a [`Row`] (its [`Signature`] and the algorithm that computes it),
//! traced into its own expression graph ([`Traced`]). Emission, module assembly, the macro's
//! error stubs and the graph runtime read only these types.

use super::scalar::{Float, Math};
use crate::parallel::PoseError;
use crate::sym::{Context, Graph, Id, Input, Sym, Tracer};
use proc_macro2::TokenStream;
use quote::ToTokens;

/// An array length of the generated code, by the module constant that holds it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Len {
    /// The constant's name (`DOF`).
    pub constant: &'static str,
    /// The const generic that stands for it in the macro's error stubs.
    pub generic: &'static str,
}

impl Len {
    pub const fn new(constant: &'static str, generic: &'static str) -> Len {
        Len { constant, generic }
    }

    /// A length that is a number in every module (`6` rows of a frame Jacobian).
    pub const fn fixed(digits: &'static str) -> Len {
        Len {
            constant: digits,
            generic: digits,
        }
    }

    /// The length as written in a type: the constant's name, or the number.
    pub fn tokens(self) -> TokenStream {
        match self.constant.parse::<usize>() {
            Ok(n) => proc_macro2::Literal::usize_unsuffixed(n).into_token_stream(),
            Err(_) => quote::format_ident!("{}", self.constant).into_token_stream(),
        }
    }

    /// The length in a macro stub: its const generic, or the number.
    pub fn stub_tokens(self) -> TokenStream {
        match self.generic.parse::<usize>() {
            Ok(n) => proc_macro2::Literal::usize_unsuffixed(n).into_token_stream(),
            Err(_) => quote::format_ident!("{}", self.generic).into_token_stream(),
        }
    }

    /// True for a number, which needs no const generic in a stub.
    pub fn is_fixed(self) -> bool {
        self.constant.parse::<usize>().is_ok()
    }
}

/// The coordinate count, which every kind has.
pub const DOF: Len = Len::new("DOF", "N");

/// Which input slots of the graph an argument fills.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Slot {
    Q,
    Qd,
    Qdd,
    Tau,
    X,
    U,
    /// The robot's standard parameters (run-time parameters).
    P,
}

impl Slot {
    pub fn at(self, i: usize) -> Input {
        let i = u16::try_from(i).expect("sizes are limited far below u16::MAX");
        match self {
            Slot::Q => Input::Q(i),
            Slot::Qd => Input::Qd(i),
            Slot::Qdd => Input::Qdd(i),
            Slot::Tau => Input::Tau(i),
            Slot::X => Input::X(i),
            Slot::U => Input::U(i),
            Slot::P => Input::P(i),
        }
    }

    /// The slot and index of an input.
    pub fn of(input: Input) -> (Slot, usize) {
        let (slot, i) = match input {
            Input::Q(i) => (Slot::Q, i),
            Input::Qd(i) => (Slot::Qd, i),
            Input::Qdd(i) => (Slot::Qdd, i),
            Input::Tau(i) => (Slot::Tau, i),
            Input::X(i) => (Slot::X, i),
            Input::U(i) => (Slot::U, i),
            Input::P(i) => (Slot::P, i),
        };
        (slot, usize::from(i))
    }
}

/// One argument of a generated function: `name: &[T; len]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Arg {
    pub name: &'static str,
    pub slot: Slot,
    pub len: Len,
}

impl Arg {
    pub const fn new(name: &'static str, slot: Slot, len: Len) -> Arg {
        Arg { name, slot, len }
    }

    /// True when `input` is an entry of this argument.
    pub fn holds(self, input: Input) -> bool {
        Slot::of(input).0 == self.slot
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Shape {
    Scalar,
    Vector(Len),
    /// Rows, then columns.
    Matrix(Len, Len),
    /// A rigid pose `([[T; 3]; 3], [T; 3])`: rotation rows, then translation (12 outputs).
    Pose,
    /// A tuple of matrices with the same number of columns (the last length) and the given
    /// numbers of rows, one after the other, each row-major.
    Matrices(&'static [Len], Len),
}

/// A function that computes one of several cases, picked by a last argument of an enum type
/// (`f: Frame`): each case has its own outputs and its own arm of a `match`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Select {
    /// The argument's name and type.
    pub arg: &'static str,
    pub ty: &'static str,
}

/// What a user calls: the name, documentation, arguments and result of a function.
#[derive(Debug, Clone, Copy)]
pub struct Signature {
    pub name: &'static str,
    pub doc: &'static str,
    pub args: &'static [Arg],
    pub shape: Shape,
    pub select: Option<Select>,
}

/// A check a fallible function makes before it returns: `min <= value <= max`, else `error`.
#[derive(Debug, Clone, PartialEq)]
pub struct Guard {
    pub value: Id,
    pub min: f64,
    pub max: f64,
    pub error: PoseError,
}

/// What a row's algorithm returns: the outputs (row-major for matrices) and the checks the
/// function makes before returning them.
pub struct Built<'t> {
    pub outputs: Vec<Sym<'t>>,
    pub guards: Vec<(Sym<'t>, f64, f64, PoseError)>,
}

impl<'t> From<Vec<Sym<'t>>> for Built<'t> {
    fn from(outputs: Vec<Sym<'t>>) -> Self {
        Built {
            outputs,
            guards: Vec::new(),
        }
    }
}

/// The algorithm of a robot's row over its model, given one traced array per argument.
pub type Run<M> = for<'t> fn(&'t Tracer, &M, &[Vec<Sym<'t>>]) -> Built<'t>;

/// One function of a kind's module: its signature and `run`, the algorithm in the form the
/// kind calls it.
pub struct Row<R> {
    pub name: &'static str,
    pub doc: &'static str,
    pub args: &'static [Arg],
    pub shape: Shape,
    /// For a function of several cases, the enum argument that picks one; its `run` returns
    /// every case's outputs, one after the other.
    pub select: Option<Select>,
    pub run: R,
}

impl<R> Row<R> {
    pub fn sig(&self) -> Signature {
        Signature {
            name: self.name,
            doc: self.doc,
            args: self.args,
            shape: self.shape,
            select: self.select,
        }
    }
}

/// One function of the generated module, traced.
#[derive(Debug, Clone)]
pub struct Traced {
    pub name: &'static str,
    pub doc: &'static str,
    pub args: Vec<Arg>,
    pub shape: Shape,
    pub select: Option<Select>,
    /// The variant of each case, for a function of several (empty otherwise).
    pub cases: Vec<String>,
    pub graph: Graph,
    /// Output nodes, row-major for matrices; every case's in turn.
    pub outputs: Vec<Id>,
    /// Columns of a matrix output.
    pub columns: usize,
    /// Rows of each matrix of a tuple output (empty for other shapes).
    pub parts: Vec<usize>,
    /// Checks made before returning; a function with guards returns `Result<_, PoseError>`.
    pub guards: Vec<Guard>,
    /// The function as f32 code computes it, where that is another graph: constant
    /// parameters folded in single precision ([`Traced::with_parameters`]).
    pub single: Option<Box<Traced>>,
}

impl Traced {
    /// The module items the function's signature names: its length constants, its
    /// selector's type, `PoseError` when it has guards.
    pub fn names(&self) -> Vec<&'static str> {
        let mut lens: Vec<Len> = self.args.iter().map(|a| a.len).collect();
        match self.shape {
            Shape::Scalar | Shape::Pose => {}
            Shape::Vector(len) => lens.push(len),
            Shape::Matrix(rows, columns) => lens.extend([rows, columns]),
            Shape::Matrices(rows, columns) => lens.extend(rows.iter().copied().chain([columns])),
        }
        let mut names: Vec<&'static str> = lens
            .iter()
            .filter(|l| !l.is_fixed())
            .map(|l| l.constant)
            .collect();
        names.extend(self.select.map(|s| s.ty));
        if !self.guards.is_empty() {
            names.push("PoseError");
        }
        names
    }
}

/// Traces one function: its arguments become graph inputs (`len` gives the value of each
/// length constant), `run` computes its outputs and guards from them; `cases` names the
/// variant of each case of a function with a selector.
pub fn trace(
    sig: &Signature,
    cases: &[String],
    len: impl Fn(Len) -> usize,
    run: impl for<'t> FnOnce(&'t Tracer, &[Vec<Sym<'t>>]) -> Built<'t>,
) -> Traced {
    trace_args(sig, sig.args.to_vec(), cases, len, run)
}

/// [`trace`] with the robot's standard parameters as inputs and a first argument `params`
/// that holds them.
pub fn trace_with_parameters(
    sig: &Signature,
    params: Arg,
    cases: &[String],
    len: impl Fn(Len) -> usize,
    run: impl for<'t> FnOnce(&'t Tracer, &[Vec<Sym<'t>>]) -> Built<'t>,
) -> Traced {
    let args: Vec<Arg> = std::iter::once(params)
        .chain(sig.args.iter().copied())
        .collect();
    trace_args(sig, args, cases, len, |t, a| run(t, &a[1..]))
}

fn trace_args(
    sig: &Signature,
    arg_list: Vec<Arg>,
    cases: &[String],
    len: impl Fn(Len) -> usize,
    run: impl for<'t> FnOnce(&'t Tracer, &[Vec<Sym<'t>>]) -> Built<'t>,
) -> Traced {
    let len = |l: Len| l.constant.parse::<usize>().unwrap_or_else(|_| len(l));
    let tracer = Tracer::new();
    let t = &tracer;
    if arg_list.iter().any(|a| a.slot == Slot::P) {
        t.trace_parameters();
    }
    let args: Vec<Vec<Sym<'_>>> = arg_list
        .iter()
        .map(|arg| (0..len(arg.len)).map(|i| t.input(arg.slot.at(i))).collect())
        .collect();
    let built = run(t, &args);
    let outputs: Vec<Id> = built.outputs.iter().map(|s| s.id).collect();
    // The same check met twice (a pose expression used in several places) is made once.
    let mut guards: Vec<Guard> = Vec::new();
    for &(value, min, max, error) in &built.guards {
        let guard = Guard {
            value: value.id,
            min,
            max,
            error,
        };
        if !guards.contains(&guard) {
            guards.push(guard);
        }
    }
    drop((args, built));
    Traced {
        name: sig.name,
        doc: sig.doc,
        args: arg_list,
        shape: sig.shape,
        select: sig.select,
        cases: cases.to_vec(),
        graph: tracer.into_graph(),
        outputs,
        columns: match sig.shape {
            Shape::Matrix(_, columns) | Shape::Matrices(_, columns) => len(columns),
            _ => 1,
        },
        parts: match sig.shape {
            Shape::Matrices(rows, _) => rows.iter().map(|&r| len(r)).collect(),
            _ => Vec::new(),
        },
        guards,
        single: None,
    }
}

impl Traced {
    /// The function with its run-time parameters (its first argument, `params`) fixed to
    /// `values`, folded exactly ([`Graph::specialised`]): the same bits as the run-time
    /// function called with `values`, in the code of a function without them; its f32 form
    /// ([`Traced::single`]) folded in single precision, the same bits as the f32 run-time
    /// function called with `values` rounded to f32.
    pub fn with_parameters(self, values: &[f64]) -> Traced {
        let single = self.fixed(values, true);
        Traced {
            single: Some(Box::new(single)),
            ..self.fixed(values, false)
        }
    }

    /// This function specialised to `values` of its first argument, in f32 with `single`.
    fn fixed(&self, values: &[f64], single: bool) -> Traced {
        debug_assert_eq!(self.args.first().map(|a| a.slot), Some(Slot::P));
        let by = |i| match Slot::of(i) {
            (Slot::P, k) => Some(values[k]),
            _ => None,
        };
        let (graph, roots) = self
            .graph
            .specialised(&self.roots(&self.outputs), by, single);
        let (outputs, guards) = roots.split_at(self.outputs.len());
        Traced {
            name: self.name,
            doc: self.doc,
            args: self.args[1..].to_vec(),
            shape: self.shape,
            select: self.select,
            cases: self.cases.clone(),
            graph,
            outputs: outputs.to_vec(),
            columns: self.columns,
            parts: self.parts.clone(),
            guards: (self.guards.iter().zip(guards))
                .map(|(g, &value)| Guard { value, ..g.clone() })
                .collect(),
            single: None,
        }
    }
}

impl Traced {
    /// `outputs` (some or all of the function's), then every guard's value: what the
    /// function computes, and so what its operation counts count.
    pub fn roots(&self, outputs: &[Id]) -> Vec<Id> {
        (outputs.iter().copied())
            .chain(self.guards.iter().map(|g| g.value))
            .collect()
    }

    /// The nodes that `outputs` (some or all of the function's) or a guard depend on.
    pub fn live(&self, outputs: &[Id]) -> Vec<bool> {
        self.graph.live(&self.roots(outputs))
    }

    /// The outputs of case `case` (all outputs of a function without cases).
    pub fn outputs_of(&self, case: usize) -> &[Id] {
        match self.cases.len() {
            0 => &self.outputs,
            n => {
                let k = self.outputs.len() / n;
                &self.outputs[case * k..(case + 1) * k]
            }
        }
    }

    /// Evaluates the function on `f64`, guards first, as the emitted code does: the graph
    /// runtime of `dyngen eval --backend graph` and the mechanism analyses. `args` are the
    /// function's arguments in order.
    pub fn call(&self, args: &[&[f64]]) -> Result<Vec<f64>, PoseError> {
        self.call_case(0, args)
    }

    /// [`Traced::call`] for case `case` of a function with a selector.
    pub fn call_case(&self, case: usize, args: &[&[f64]]) -> Result<Vec<f64>, PoseError> {
        let value = |input: Input| {
            let (slot, i) = Slot::of(input);
            self.args
                .iter()
                .position(|a| a.slot == slot)
                .map_or(f64::NAN, |k| args[k][i])
        };
        let mut guards: Vec<&Guard> = self.guards.iter().collect();
        guards.sort_by_key(|g| g.value);
        let ids: Vec<Id> = guards.iter().map(|g| g.value).collect();
        for (g, v) in guards.iter().zip(self.graph.eval(&ids, value)) {
            if !(v >= g.min && v <= g.max) {
                return Err(g.error);
            }
        }
        Ok(self.graph.eval(self.outputs_of(case), value))
    }
}

/// What a kind of system contributes to its module; everything else is shared.
pub struct Module {
    /// The default module name.
    pub name: String,
    pub doc: String,
    /// Lints allowed on the module.
    pub lints: TokenStream,
    /// Constants, names and types at the top of the module.
    pub items: TokenStream,
    /// Constant arrays of the scalar type (`PARAMS`), in the module and again, in single
    /// precision, in its `f32` submodule.
    pub arrays: Vec<ConstArray>,
    /// What the `f32` submodule may use from its parent (constants and types); it imports
    /// those its functions and arrays name.
    pub shared: &'static [&'static str],
    /// The header's description of the system.
    pub summary: String,
    /// Width of the function-name column in the header's counts.
    pub width: usize,
    pub traced: Vec<Traced>,
    /// Functions written rather than traced, in each scalar type of the module, and the
    /// math functions they call.
    pub written: Option<Written>,
}

/// Written functions: their tokens in a scalar type with a math source, `depth` modules deep,
/// and what math they call.
pub struct Written {
    pub functions: Box<dyn Fn(Float, Math, usize) -> TokenStream>,
    pub math: &'static [&'static str],
}

/// `pub const NAME: [T; LEN] = [..];` in each scalar type of the module.
#[derive(Debug, Clone)]
pub struct ConstArray {
    pub name: &'static str,
    pub doc: String,
    pub len: Len,
    pub values: Vec<f64>,
}

/// The function `name` of a traced module.
pub fn find<'a>(traced: &'a [Traced], name: &str) -> &'a Traced {
    traced
        .iter()
        .find(|t| t.name == name)
        .unwrap_or_else(|| panic!("no generated function {name}"))
}

/// The Jacobians of `outputs` with respect to each argument slot in `slots` (each `n`
/// entries), one row-major matrix after the other: forward-mode derivatives of the traced
/// graph, one input at a time, in which every structural zero folds away.
pub fn jacobians<'t>(t: &'t Tracer, outputs: &[Sym<'t>], slots: &[Slot], n: usize) -> Built<'t> {
    let mut all = Vec::with_capacity(slots.len() * outputs.len() * n);
    for &slot in slots {
        let inputs: Vec<Input> = (0..n).map(|j| slot.at(j)).collect();
        all.extend(jacobian(t, outputs, &inputs));
    }
    all.into()
}

/// The Jacobian of `outputs` by `inputs`, row-major (a row per output, a column per input):
/// forward-mode derivatives of the traced graph, one input at a time.
pub fn jacobian<'t>(t: &'t Tracer, outputs: &[Sym<'t>], inputs: &[Input]) -> Vec<Sym<'t>> {
    let one = (&t).lit(1.0);
    let columns: Vec<_> = inputs
        .iter()
        .map(|&j| t.derivative_along(outputs, |i: Input| (i == j).then_some(one)))
        .collect();
    (0..outputs.len())
        .flat_map(|row| columns.iter().map(move |c| c[row]))
        .collect()
}
