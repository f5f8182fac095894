//! Tracing: each generated function is one run of an algorithm over the symbolic scalar,
//! giving its own expression graph and the graph nodes of its outputs.

use crate::algo::{self, prepare::Model};
use crate::sym::{Graph, Id, Input, Sym, Tracer};

/// Which arguments a function takes, in order.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Arg {
    Q,
    Qd,
    Qdd,
    Tau,
}

impl Arg {
    pub fn name(self) -> &'static str {
        match self {
            Arg::Q => "q",
            Arg::Qd => "qd",
            Arg::Qdd => "qdd",
            Arg::Tau => "tau",
        }
    }

    fn input(self, i: usize) -> Input {
        let i = u16::try_from(i).expect("DOF is limited far below u16::MAX");
        match self {
            Arg::Q => Input::Q(i),
            Arg::Qd => Input::Qd(i),
            Arg::Qdd => Input::Qdd(i),
            Arg::Tau => Input::Tau(i),
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Shape {
    Scalar,
    Vector,
    Matrix,
}

/// One function of the generated module, traced.
#[derive(Debug, Clone)]
pub struct Traced {
    pub name: &'static str,
    pub doc: &'static str,
    pub args: &'static [Arg],
    pub shape: Shape,
    pub graph: Graph,
    /// Output nodes, row-major for matrices.
    pub outputs: Vec<Id>,
}

type Algo = for<'t> fn(&&'t Tracer, &Model, &[Vec<Sym<'t>>]) -> Vec<Sym<'t>>;

struct Spec {
    name: &'static str,
    doc: &'static str,
    args: &'static [Arg],
    shape: Shape,
    run: Algo,
}

const SPECS: &[Spec] = &[
    Spec {
        name: "mass_matrix",
        doc: "The joint-space inertia matrix M(q), full and symmetric: links, payloads and reflected rotor inertia `n^2 I_r` (composite-rigid-body algorithm).",
        args: &[Arg::Q],
        shape: Shape::Matrix,
        run: |cx, m, a| {
            algo::mass_matrix(cx, m, &a[0])
                .into_iter()
                .flatten()
                .collect()
        },
    },
    Spec {
        name: "coriolis_matrix",
        doc: "The Christoffel-consistent Coriolis matrix C(q, qd), so that dM/dt = C + C^T (Echeandia-Wensing recursion).",
        args: &[Arg::Q, Arg::Qd],
        shape: Shape::Matrix,
        run: |cx, m, a| {
            algo::coriolis_matrix(cx, m, &a[0], &a[1])
                .into_iter()
                .flatten()
                .collect()
        },
    },
    Spec {
        name: "coriolis_vector",
        doc: "C(q, qd) qd, the velocity-product torques (Newton-Euler with qdd = 0 and no gravity).",
        args: &[Arg::Q, Arg::Qd],
        shape: Shape::Vector,
        run: |cx, m, a| algo::coriolis_vector(cx, m, &a[0], &a[1]),
    },
    Spec {
        name: "gravity",
        doc: "G(q) = dV/dq: the torques that hold the robot still against gravity and the description's constant forces.",
        args: &[Arg::Q],
        shape: Shape::Vector,
        run: |cx, m, a| algo::gravity(cx, m, &a[0]),
    },
    Spec {
        name: "inverse_dynamics",
        doc: "tau = M(q) qdd + C(q, qd) qd + G(q) + friction(qd), rotor inertia included.",
        args: &[Arg::Q, Arg::Qd, Arg::Qdd],
        shape: Shape::Vector,
        run: |cx, m, a| algo::inverse_dynamics(cx, m, &a[0], &a[1], &a[2]),
    },
    Spec {
        name: "forward_dynamics",
        doc: "qdd = M(q)^-1 (tau - C(q, qd) qd - G(q) - friction(qd)), by a tree-sparse L^T D L factorisation of M. Where M is singular (a chain that moves no mass or rotor) the result is not finite.",
        args: &[Arg::Q, Arg::Qd, Arg::Tau],
        shape: Shape::Vector,
        run: |cx, m, a| algo::forward_dynamics(cx, m, &a[0], &a[1], &a[2]),
    },
    Spec {
        name: "kinetic_energy",
        doc: "Kinetic energy 1/2 qd^T M(q) qd, rotors included.",
        args: &[Arg::Q, Arg::Qd],
        shape: Shape::Scalar,
        run: |cx, m, a| vec![algo::kinetic_energy(cx, m, &a[0], &a[1])],
    },
    Spec {
        name: "potential_energy",
        doc: "Potential energy of gravity and the constant forces, zero with every body at the base origin.",
        args: &[Arg::Q],
        shape: Shape::Scalar,
        run: |cx, m, a| vec![algo::potential_energy(cx, m, &a[0])],
    },
];

/// Traces every function of the generated module's contract.
pub fn trace_all(model: &Model) -> Vec<Traced> {
    SPECS.iter().map(|spec| trace(model, spec)).collect()
}

fn trace(model: &Model, spec: &Spec) -> Traced {
    let tracer = Tracer::new();
    let args: Vec<Vec<Sym<'_>>> = spec
        .args
        .iter()
        .map(|arg| {
            (0..model.dof())
                .map(|i| tracer.input(arg.input(i)))
                .collect()
        })
        .collect();
    let outputs: Vec<Id> = (spec.run)(&&tracer, model, &args)
        .iter()
        .map(|s| s.id)
        .collect();
    drop(args);
    Traced {
        name: spec.name,
        doc: spec.doc,
        args: spec.args,
        shape: spec.shape,
        graph: tracer.into_graph(),
        outputs,
    }
}

impl Traced {
    /// Evaluates the traced graph numerically: the "graph" backend of `dyngen eval`.
    pub fn eval(&self, q: &[f64], qd: &[f64], qdd: &[f64], tau: &[f64]) -> Vec<f64> {
        self.graph.eval(&self.outputs, |input| match input {
            Input::Q(i) => q[i as usize],
            Input::Qd(i) => qd[i as usize],
            Input::Qdd(i) => qdd[i as usize],
            Input::Tau(i) => tau[i as usize],
        })
    }
}
