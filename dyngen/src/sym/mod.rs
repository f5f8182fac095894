//! The symbolic engine: an expression arena ([`graph`]) and the scalar types the algorithms
//! are written over, so the same code runs numerically (`f64`) or builds a graph ([`Sym`]).

pub mod graph;

pub use graph::{Graph, Id, Input, Op};

use std::cell::{Cell, RefCell};
use std::ops::{Add, Div, Mul, Neg, Sub};

/// Arithmetic the dynamics algorithms need. Implemented by `f64` and by [`Sym`].
pub trait Scalar:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    fn sin(self) -> Self;
    fn cos(self) -> Self;
    fn sqrt(self) -> Self;
    /// -1, 0 or 1.
    fn sign(self) -> Self;
    /// The angle of the point `(x, self)`, in `(-pi, pi]`.
    fn atan2(self, x: Self) -> Self;
}

/// Where constants come from: for `f64` they are themselves, for [`Sym`] they are nodes.
pub trait Context {
    type S: Scalar;
    fn lit(&self, value: f64) -> Self::S;
    /// Standard parameter `k` of the robot (`algo::parameters`) when the context treats the
    /// parameters as inputs; `None` bakes the model's value in as a constant.
    fn parameter(&self, _k: usize) -> Option<Self::S> {
        None
    }
}

impl Scalar for f64 {
    fn sin(self) -> f64 {
        f64::sin(self)
    }
    fn cos(self) -> f64 {
        f64::cos(self)
    }
    fn sqrt(self) -> f64 {
        f64::sqrt(self)
    }
    fn sign(self) -> f64 {
        if self > 0.0 {
            1.0
        } else if self < 0.0 {
            -1.0
        } else {
            0.0
        }
    }
    fn atan2(self, x: f64) -> f64 {
        f64::atan2(self, x)
    }
}

/// The numeric context: constants are plain numbers.
#[derive(Debug, Clone, Copy, Default)]
pub struct Numeric;

impl Context for Numeric {
    type S = f64;
    fn lit(&self, value: f64) -> f64 {
        value
    }
}

/// Records operations on [`Sym`] values into a graph.
#[derive(Debug, Default)]
pub struct Tracer {
    graph: RefCell<Graph>,
    /// The robot's parameters are inputs `P(k)`, not constants, from here on.
    parameters: Cell<bool>,
}

impl Tracer {
    pub fn new() -> Self {
        Self::default()
    }

    /// From now on the algorithms read the robot's standard parameters as inputs `P(k)`
    /// (for run-time parameters, and for the regressor as derivatives by them).
    pub fn trace_parameters(&self) {
        self.parameters.set(true);
    }

    pub fn input(&self, input: Input) -> Sym<'_> {
        let id = self.graph.borrow_mut().input(input);
        Sym { tracer: self, id }
    }

    pub fn into_graph(self) -> Graph {
        self.graph.into_inner()
    }

    pub fn node_count(&self) -> usize {
        self.graph.borrow().len()
    }

    /// Reverse mode: the gradient by `Q(0..n)` of `sum seed * node` (see
    /// [`Graph::gradient`]).
    pub fn gradient<'t>(&'t self, seeds: &[(Sym<'t>, Sym<'t>)], n: usize) -> Vec<Sym<'t>> {
        let ids: Vec<(Id, Id)> = seeds.iter().map(|(a, b)| (a.id, b.id)).collect();
        let g = self.graph.borrow_mut().gradient(&ids, n);
        g.into_iter().map(|id| Sym { tracer: self, id }).collect()
    }

    /// Forward-mode derivatives of `outputs` along a tangent: `tangent(input)` is the node an
    /// input moves by, `None` for inputs held still (see [`Graph::directional_derivative`]).
    pub fn derivative_along<'t>(
        &'t self,
        outputs: &[Sym<'t>],
        tangent: impl Fn(Input) -> Option<Sym<'t>>,
    ) -> Vec<Sym<'t>> {
        let ids: Vec<Id> = outputs.iter().map(|s| s.id).collect();
        let d = self
            .graph
            .borrow_mut()
            .directional_derivative(&ids, |i| tangent(i).map(|s| s.id));
        d.into_iter().map(|id| Sym { tracer: self, id }).collect()
    }

    /// `outputs` with the inputs that `by` maps replaced by those nodes (see
    /// [`Graph::substitute`]).
    pub fn substitute<'t>(
        &'t self,
        outputs: &[Sym<'t>],
        by: impl Fn(Input) -> Option<Sym<'t>>,
    ) -> Vec<Sym<'t>> {
        let ids: Vec<Id> = outputs.iter().map(|s| s.id).collect();
        let d = self
            .graph
            .borrow_mut()
            .substitute(&ids, |i| by(i).map(|s| s.id));
        d.into_iter().map(|id| Sym { tracer: self, id }).collect()
    }
}

impl<'t> Context for &'t Tracer {
    type S = Sym<'t>;
    fn lit(&self, value: f64) -> Sym<'t> {
        let id = self.graph.borrow_mut().lit(value);
        Sym { tracer: self, id }
    }
    fn parameter(&self, k: usize) -> Option<Sym<'t>> {
        let k = u16::try_from(k).expect("parameter counts are limited far below u16::MAX");
        self.parameters.get().then(|| self.input(Input::P(k)))
    }
}

/// A node of a [`Tracer`]'s graph, with arithmetic that records new nodes.
#[derive(Debug, Clone, Copy)]
pub struct Sym<'t> {
    tracer: &'t Tracer,
    pub id: Id,
}

impl<'t> Sym<'t> {
    fn unary(self, f: impl FnOnce(&mut Graph, Id) -> Id) -> Self {
        let id = f(&mut self.tracer.graph.borrow_mut(), self.id);
        Sym { id, ..self }
    }

    fn binary(self, other: Self, f: impl FnOnce(&mut Graph, Id, Id) -> Id) -> Self {
        let id = f(&mut self.tracer.graph.borrow_mut(), self.id, other.id);
        Sym { id, ..self }
    }
}

macro_rules! sym_binary {
    ($trait:ident, $method:ident) => {
        impl<'t> $trait for Sym<'t> {
            type Output = Sym<'t>;
            fn $method(self, other: Sym<'t>) -> Sym<'t> {
                self.binary(other, Graph::$method)
            }
        }
    };
}

sym_binary!(Add, add);
sym_binary!(Sub, sub);
sym_binary!(Mul, mul);
sym_binary!(Div, div);

impl<'t> Neg for Sym<'t> {
    type Output = Sym<'t>;
    fn neg(self) -> Sym<'t> {
        self.unary(Graph::neg)
    }
}

impl Scalar for Sym<'_> {
    fn sin(self) -> Self {
        self.unary(Graph::sin)
    }
    fn cos(self) -> Self {
        self.unary(Graph::cos)
    }
    fn sqrt(self) -> Self {
        self.unary(Graph::sqrt)
    }
    fn sign(self) -> Self {
        self.unary(Graph::sign)
    }
    fn atan2(self, x: Self) -> Self {
        self.binary(x, Graph::atan2)
    }
}
