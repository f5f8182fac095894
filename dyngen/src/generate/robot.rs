//! A serial robot's rows of the generation contract and the items of its module (`DOF`,
//! `JOINT_NAMES`, `joint::<NAME>`, and `STATE` where joints name drives).

use super::trace::{Arg, DOF, Len, Module, Row, Run, Shape, Slot, Traced, trace};
use crate::algo::{self, prepare::Model};
use crate::model::Robot;
use crate::sym::{Context, Input};
use proc_macro2::Literal;
use quote::{format_ident, quote};

/// The length of the robot-and-drive state `x = (q, qd, p)`.
pub const STATE: Len = Len::new("STATE", "S");

const Q: Arg = Arg::new("q", Slot::Q, DOF);
const QD: Arg = Arg::new("qd", Slot::Qd, DOF);
const QDD: Arg = Arg::new("qdd", Slot::Qdd, DOF);
const TAU: Arg = Arg::new("tau", Slot::Tau, DOF);
const X: Arg = Arg::new("x", Slot::X, STATE);
const U: Arg = Arg::new("u", Slot::U, DOF);

/// Every robot's functions.
pub const ROWS: &[Row<Run<Model>>] = &[
    Row {
        name: "mass_matrix",
        doc: "The joint-space inertia matrix M(q), full and symmetric: links, payloads and reflected rotor inertia `n^2 I_r` (composite-rigid-body algorithm).",
        args: &[Q],
        shape: Shape::Matrix(DOF, DOF),
        run: |t, m, a| {
            algo::mass_matrix(&t, m, &a[0])
                .into_iter()
                .flatten()
                .collect::<Vec<_>>()
                .into()
        },
    },
    Row {
        name: "coriolis_matrix",
        doc: "The Christoffel-consistent Coriolis matrix C(q, qd), so that dM/dt = C + C^T (Echeandia-Wensing recursion).",
        args: &[Q, QD],
        shape: Shape::Matrix(DOF, DOF),
        run: |t, m, a| {
            algo::coriolis_matrix(&t, m, &a[0], &a[1])
                .into_iter()
                .flatten()
                .collect::<Vec<_>>()
                .into()
        },
    },
    Row {
        name: "coriolis_vector",
        doc: "C(q, qd) qd, the velocity-product torques (Newton-Euler with qdd = 0 and no gravity).",
        args: &[Q, QD],
        shape: Shape::Vector(DOF),
        run: |t, m, a| algo::coriolis_vector(&t, m, &a[0], &a[1]).into(),
    },
    Row {
        name: "gravity",
        doc: "G(q) = dV/dq: the torques that hold the robot still against gravity and the description's constant forces.",
        args: &[Q],
        shape: Shape::Vector(DOF),
        run: |t, m, a| algo::gravity(&t, m, &a[0]).into(),
    },
    Row {
        name: "inverse_dynamics",
        doc: "tau = M(q) qdd + C(q, qd) qd + G(q) + friction(qd), rotor inertia included.",
        args: &[Q, QD, QDD],
        shape: Shape::Vector(DOF),
        run: |t, m, a| algo::inverse_dynamics(&t, m, &a[0], &a[1], &a[2]).into(),
    },
    Row {
        name: "forward_dynamics",
        doc: "qdd = M(q)^-1 (tau - C(q, qd) qd - G(q) - friction(qd)), by a tree-sparse L^T D L factorisation of M. Where M is singular (a chain that moves no mass or rotor) the result is not finite.",
        args: &[Q, QD, TAU],
        shape: Shape::Vector(DOF),
        run: |t, m, a| algo::forward_dynamics(&t, m, &a[0], &a[1], &a[2]).into(),
    },
    Row {
        name: "kinetic_energy",
        doc: "Kinetic energy 1/2 qd^T M(q) qd, rotors included.",
        args: &[Q, QD],
        shape: Shape::Scalar,
        run: |t, m, a| vec![algo::kinetic_energy(&t, m, &a[0], &a[1])].into(),
    },
    Row {
        name: "potential_energy",
        doc: "Potential energy of gravity and the constant forces, zero with every body at the base origin.",
        args: &[Q],
        shape: Shape::Scalar,
        run: |t, m, a| vec![algo::potential_energy(&t, m, &a[0])].into(),
    },
];

/// The coupled robot-and-drive state model, generated where a joint names a drive.
const STATE_ROWS: &[Row<Run<Model>>] = &[
    Row {
        name: "actuator_forces",
        doc: "The torques and forces the drives apply to the joints at state `x` under inputs `u` (paper 004's DC-motor and hydraulic laws; `u` itself where a joint names no drive).",
        args: &[X, U],
        shape: Shape::Vector(DOF),
        run: |t, m, a| {
            let n = m.dof();
            algo::drive::actuator_forces(&t, m, &a[0][n..2 * n], &a[0][2 * n..], &a[1]).into()
        },
    },
    Row {
        name: "state_derivative",
        doc: "x' = A(x) + B(x) u for the state x = (q, qd, p), p the hydraulic load pressures: the robot and its drives as one system (paper 004, eq. 16).",
        args: &[X, U],
        shape: Shape::Vector(STATE),
        run: |t, m, a| algo::drive::state_derivative(&t, m, &a[0], &a[1]).into(),
    },
    Row {
        name: "state_drift",
        doc: "A(x): the state derivative with every input zero.",
        args: &[X],
        shape: Shape::Vector(STATE),
        run: |t, m, a| {
            let zero = vec![(&t).lit(0.0); m.dof()];
            algo::drive::state_derivative(&t, m, &a[0], &zero).into()
        },
    },
    Row {
        name: "state_input_matrix",
        doc: "B(x): how each input moves the state derivative, d x' / d u (one column per joint).",
        args: &[X],
        shape: Shape::Matrix(STATE, DOF),
        // The state model is affine in `u`, so its forward-mode derivative is free of `u`.
        run: |t, m, a| {
            let u: Vec<_> = (0..m.dof()).map(|j| t.input(Slot::U.at(j))).collect();
            let xd = algo::drive::state_derivative(&t, m, &a[0], &u);
            let one = (&t).lit(1.0);
            let columns: Vec<_> = (0..m.dof())
                .map(|j| t.derivative_along(&xd, |i: Input| (i == Slot::U.at(j)).then_some(one)))
                .collect();
            (0..m.state_len())
                .flat_map(|row| columns.iter().map(move |c| c[row]))
                .collect::<Vec<_>>()
                .into()
        },
    },
];

/// The traced functions of a robot.
pub fn trace_all(model: &Model) -> Vec<Traced> {
    let len = |l: Len| match l.constant {
        "STATE" => model.state_len(),
        _ => model.dof(),
    };
    let drives = if model.has_drives() { STATE_ROWS } else { &[] };
    ROWS.iter()
        .chain(drives)
        .map(|row| trace(&row.sig(), len, |t, a| (row.run)(t, model, a)))
        .collect()
}

/// The robot's module, less what every kind shares.
pub fn module(robot: &Robot) -> Module {
    let model = Model::new(robot);
    let dof = Literal::usize_unsuffixed(robot.dof());
    let names = robot.joints.iter().map(|j| Literal::string(&j.name));
    let indices = robot.joints.iter().enumerate().map(|(i, j)| {
        let ident = format_ident!("{}", j.ident);
        let i = Literal::usize_unsuffixed(i);
        let doc = format!(" Index of joint {:?}.", j.name);
        quote!(#[doc = #doc] pub const #ident: usize = #i;)
    });
    let state = model.has_drives().then(|| {
        let len = Literal::usize_unsuffixed(model.state_len());
        quote! {
            /// Length of the state `x = (q, qd, p)` of the robot-and-drive model: joint
            /// positions, joint velocities, then the load pressure of each hydraulic joint.
            pub const STATE: usize = #len;
        }
    });
    let shared = if model.has_drives() {
        quote!({DOF, STATE})
    } else {
        quote!(DOF)
    };
    Module {
        name: robot.name.clone(),
        doc: format!(
            " Dynamics of robot `{}` ({} DOF), generated by dyngen {}. Do not edit.",
            robot.name,
            robot.dof(),
            env!("CARGO_PKG_VERSION")
        ),
        lints: quote!(
            clippy::approx_constant,
            clippy::excessive_precision,
            clippy::unreadable_literal
        ),
        items: quote! {
            /// Number of joint coordinates.
            pub const DOF: usize = #dof;
            /// Joint names in coordinate order.
            pub const JOINT_NAMES: [&str; DOF] = [#(#names),*];
            #state
            /// The coordinate index of each joint.
            pub mod joint {
                #(#indices)*
            }
        },
        shared,
        summary: format!(
            "Robot `{}`, {} DOF: {}.",
            robot.name,
            robot.dof(),
            robot.joint_names().join(", ")
        ),
        width: 18,
        traced: trace_all(&model),
    }
}
