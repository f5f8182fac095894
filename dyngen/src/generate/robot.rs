//! A serial robot's rows of the generation contract and the items of its module (`DOF`,
//! `JOINT_NAMES`, `joint::<NAME>`, and `STATE` where joints name drives).

use super::functions::Parameters;
use super::trace::{
    Arg, Built, ConstArray, DOF, Len, Module, Row, Run, Select, Shape, Slot, Traced, Written,
    jacobian, jacobians, trace, trace_with_parameters,
};
use crate::algo::floating::{self, BASE_NV};
use crate::algo::{self, kinematics, mimic, prepare::Model};
use crate::ident;
use crate::model::Robot;
use crate::sym::{Context, Input, Sym, Tracer};
use proc_macro2::Literal;
use quote::{format_ident, quote};

/// The length of the robot-and-drive state `x = (q, qd, p)`.
pub const STATE: Len = Len::new("STATE", "S");
/// The number of drive inputs `u`, one per joint.
pub const INPUTS: Len = Len::new("INPUTS", "I");
/// The number of standard parameters (`algo::parameters`).
pub const NPARAMS: Len = Len::new("NPARAMS", "P");
/// The number of base parameters.
pub const NBASE: Len = Len::new("NBASE", "B");

const Q: Arg = Arg::new("q", Slot::Q, DOF);
const QD: Arg = Arg::new("qd", Slot::Qd, DOF);
const QDD: Arg = Arg::new("qdd", Slot::Qdd, DOF);
const TAU: Arg = Arg::new("tau", Slot::Tau, DOF);
const X: Arg = Arg::new("x", Slot::X, STATE);
const U: Arg = Arg::new("u", Slot::U, INPUTS);
/// A floating-base robot's configuration, rates, accelerations and generalised forces.
pub const NQ: Len = Len::new("NQ", "Q");
pub const NV: Len = Len::new("NV", "V");
const FQ: Arg = Arg::new("q", Slot::Q, NQ);
const FV: Arg = Arg::new("v", Slot::Qd, NV);
const FA: Arg = Arg::new("a", Slot::Qdd, NV);
const FTAU: Arg = Arg::new("tau", Slot::Tau, NV);
/// The standard parameters, with run-time parameters.
const PARAMS: Arg = Arg::new("params", Slot::P, NPARAMS);
const BASE_PARAMS: Arg = Arg::new("base_params", Slot::P, NBASE);

/// The frame argument of the frame functions.
const FRAME: Option<Select> = Some(Select {
    arg: "f",
    ty: "Frame",
});
const SIX: Len = Len::fixed("6");
const THREE: Len = Len::fixed("3");

/// A row's arguments over every joint: the coordinates `a[0]` turned into the joints'
/// positions, the others into their rates (`algo::mimic`); without mimic joints the same.
fn joints<'t>(t: &'t Tracer, m: &Model, a: &[Vec<Sym<'t>>]) -> Vec<Vec<Sym<'t>>> {
    let (nq, nv) = match m.floating {
        Some(_) => (floating::BASE_NQ, BASE_NV),
        None => (0, 0),
    };
    (a.iter().enumerate())
        .map(|(k, x)| match k {
            0 => mimic::positions(&t, m, x, nq),
            _ => mimic::rates(&t, m, x, nv),
        })
        .collect()
}

/// A fixed-base robot's inverse dynamics in its coordinates, `G^T tau(G q + c, G qd, G qdd)`.
fn inverse_dynamics<'t>(t: &'t Tracer, m: &Model, a: &[Vec<Sym<'t>>]) -> Vec<Sym<'t>> {
    let a = &joints(t, m, a);
    mimic::forces(&t, m, algo::inverse_dynamics(&t, m, &a[0], &a[1], &a[2]), 0)
}

/// `d tau / d qd`: tau is quadratic in qd through C(q, qd) qd, whose Christoffel symbols are
/// symmetric in their last two indices, so `d (C qd) / d qd = 2 C`; friction adds its slope
/// on the diagonal. Far fewer operations than differentiating by each qd_j in turn.
fn by_rates<'t>(t: &'t Tracer, m: &Model, q: &[Sym<'t>], qd: &[Sym<'t>]) -> Vec<Vec<Sym<'t>>> {
    let (q, qd) = (mimic::positions(&t, m, q, 0), mimic::rates(&t, m, qd, 0));
    let c = mimic::square(&t, m, algo::coriolis_matrix(&t, m, &q, &qd), 0);
    let friction = mimic::forces(&t, m, algo::friction(&t, m, &qd), 0);
    let (one, two) = ((&t).lit(1.0), (&t).lit(2.0));
    c.iter()
        .enumerate()
        .map(|(i, row)| {
            row.iter()
                .enumerate()
                .map(|(j, &cij)| {
                    let twice = two * cij;
                    // A mimic's friction reaches its master's coordinate: off the diagonal too.
                    if i == j || m.coupled() {
                        let slope = t.derivative_along(&friction[i..=i], |x: Input| {
                            (x == Slot::Qd.at(j)).then_some(one)
                        });
                        twice + slope[0]
                    } else {
                        twice
                    }
                })
                .collect()
        })
        .collect()
}

/// `-M^-1 D`, row-major, from the columns of `M^-1` and the rows of `D`.
fn minus_inverse_times<'t>(
    t: &'t Tracer,
    inverse_columns: &[Vec<Sym<'t>>],
    d: &[Vec<Sym<'t>>],
) -> Vec<Sym<'t>> {
    let n = d.len();
    (0..n)
        .flat_map(|i| (0..n).map(move |j| (i, j)))
        .map(|(i, j)| {
            let sum = (0..n)
                .map(|k| inverse_columns[k][i] * d[k][j])
                .fold((&t).lit(0.0), |s, x| s + x);
            -sum
        })
        .collect()
}

/// The regressor's columns `ks`, row-major: inverse dynamics traced with the parameters as
/// inputs, differentiated by each in forward mode (it is linear in them, so the columns are
/// free of them, and every structural zero folds away).
fn regressor_columns<'t>(t: &'t Tracer, m: &Model, a: &[Vec<Sym<'t>>], ks: &[usize]) -> Built<'t> {
    t.trace_parameters();
    let tau = inverse_dynamics(t, m, a);
    let inputs: Vec<Input> = ks.iter().map(|&k| Slot::P.at(k)).collect();
    jacobian(t, &tau, &inputs).into()
}

/// One frame function's outputs for every frame, one frame after the other.
fn per_frame<'t>(m: &Model, frame: impl FnMut(usize) -> Vec<crate::sym::Sym<'t>>) -> Built<'t> {
    (0..m.frames.len())
        .flat_map(frame)
        .collect::<Vec<_>>()
        .into()
}

/// Every robot's functions.
pub const ROWS: &[Row<Run<Model>>] = &[
    Row {
        name: "mass_matrix",
        doc: "The joint-space inertia matrix M(q), full and symmetric: links, payloads and reflected rotor inertia `n^2 I_r` (composite-rigid-body algorithm).",
        args: &[Q],
        shape: Shape::Matrix(DOF, DOF),
        select: None,
        run: |t, m, a| {
            let a = &joints(t, m, a);
            mimic::square(&t, m, algo::mass_matrix(&t, m, &a[0]), 0)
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
        select: None,
        run: |t, m, a| {
            let a = &joints(t, m, a);
            mimic::square(&t, m, algo::coriolis_matrix(&t, m, &a[0], &a[1]), 0)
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
        select: None,
        run: |t, m, a| {
            let a = &joints(t, m, a);
            mimic::forces(&t, m, algo::coriolis_vector(&t, m, &a[0], &a[1]), 0).into()
        },
    },
    Row {
        name: "gravity",
        doc: "G(q) = dV/dq: the torques that hold the robot still against gravity and the description's constant forces.",
        args: &[Q],
        shape: Shape::Vector(DOF),
        select: None,
        run: |t, m, a| {
            let a = &joints(t, m, a);
            mimic::forces(&t, m, algo::gravity(&t, m, &a[0]), 0).into()
        },
    },
    Row {
        name: "inverse_dynamics",
        doc: "tau = M(q) qdd + C(q, qd) qd + G(q) + friction(qd), rotor inertia included.",
        args: &[Q, QD, QDD],
        shape: Shape::Vector(DOF),
        select: None,
        run: |t, m, a| inverse_dynamics(t, m, a).into(),
    },
    Row {
        name: "forward_dynamics",
        doc: "qdd = M(q)^-1 (tau - C(q, qd) qd - G(q) - friction(qd)), by a tree-sparse L^T D L factorisation of M. Where M is singular (a chain that moves no mass or rotor) the result is not finite.",
        args: &[Q, QD, TAU],
        shape: Shape::Vector(DOF),
        select: None,
        run: |t, m, a| mimic::forward_dynamics(&t, m, &a[0], &a[1], &a[2]).into(),
    },
    Row {
        name: "kinetic_energy",
        doc: "Kinetic energy 1/2 qd^T M(q) qd, rotors included.",
        args: &[Q, QD],
        shape: Shape::Scalar,
        select: None,
        run: |t, m, a| {
            let a = &joints(t, m, a);
            vec![algo::kinetic_energy(&t, m, &a[0], &a[1])].into()
        },
    },
    Row {
        name: "potential_energy",
        doc: "Potential energy of gravity and the constant forces, zero with every body at the base origin.",
        args: &[Q],
        shape: Shape::Scalar,
        select: None,
        run: |t, m, a| {
            let a = &joints(t, m, a);
            vec![algo::potential_energy(&t, m, &a[0])].into()
        },
    },
    Row {
        name: "joint_wrenches",
        doc: "The wrench each joint transmits from its parent to its child body, one row per joint: `[force xyz, moment xyz]` in root axes, the moment about the joint's origin (the child frame's origin, moved by a prismatic joint's travel). Newton-Euler's joint forces: inertia, gravity and constant forces included; rotor inertia and friction, which act at the drive, not.",
        args: &[Q, QD, QDD],
        shape: Shape::Matrix(DOF, SIX),
        select: None,
        run: |t, m, a| {
            algo::joint_wrenches(&t, m, &a[0], &a[1], &a[2])
                .into_iter()
                .flatten()
                .collect::<Vec<_>>()
                .into()
        },
    },
    Row {
        name: "inverse_dynamics_derivatives",
        doc: "The partial derivatives of inverse dynamics at (q, qd, qdd): (d tau / d q, d tau / d qd), rows the torques, columns the joints; d tau / d qdd is M(q). Friction is included (viscous, and Coulomb where smoothed; the sign law contributes nothing away from rest).",
        args: &[Q, QD, QDD],
        shape: Shape::Matrices(&[DOF, DOF], DOF),
        select: None,
        run: |t, m, a| {
            let n = m.coordinates();
            let tau = inverse_dynamics(t, m, a);
            let mut out = jacobians(t, &tau, &[Slot::Q], n).outputs;
            out.extend(by_rates(t, m, &a[0], &a[1]).into_iter().flatten());
            out.into()
        },
    },
    Row {
        name: "forward_dynamics_derivatives",
        doc: "The partial derivatives of forward dynamics at (q, qd, tau): (d qdd / d q, d qdd / d qd, d qdd / d tau = M(q)^-1), rows the accelerations, columns the joints.",
        args: &[Q, QD, TAU],
        shape: Shape::Matrices(&[DOF, DOF, DOF], DOF),
        select: None,
        // Implicitly: tau = ID(q, qd, FD(q, qd, tau)) gives d qdd/d x = -M^-1 d ID/d x at
        // qdd = FD(q, qd, tau), M^-1 by forward mode through the factorisation's solves.
        // d ID/d q is taken with qdd a free input and evaluated at FD's qdd afterwards: traced
        // with FD's qdd in place, the graph's folding could cancel M against M^-1 and lose
        // the dependence on q that a fixed qdd keeps.
        run: |t, m, a| {
            let n = m.coordinates();
            let one = (&t).lit(1.0);
            let qdd = mimic::forward_dynamics(&t, m, &a[0], &a[1], &a[2]);
            let by = |slot: Slot, j: usize| move |i: Input| (i == slot.at(j)).then_some(one);
            // Column j of M^-1, and of d ID/d q at a free qdd, then at FD's.
            let inverse: Vec<Vec<_>> = (0..n)
                .map(|j| t.derivative_along(&qdd, by(Slot::Tau, j)))
                .collect();
            let free: Vec<_> = (0..n).map(|j| t.input(Slot::Qdd.at(j))).collect();
            let tau = inverse_dynamics(t, m, &[a[0].clone(), a[1].clone(), free]);
            let at_qdd = |i: Input| (0..n).find(|&j| i == Slot::Qdd.at(j)).map(|j| qdd[j]);
            let by_q: Vec<Vec<_>> = (0..n)
                .map(|j| t.substitute(&t.derivative_along(&tau, by(Slot::Q, j)), at_qdd))
                .collect();
            let by_qd = by_rates(t, m, &a[0], &a[1]);
            let by_q: Vec<Vec<_>> = (0..n)
                .map(|k| by_q.iter().map(|c| c[k]).collect())
                .collect();
            let mut out = minus_inverse_times(t, &inverse, &by_q);
            out.extend(minus_inverse_times(t, &inverse, &by_qd));
            out.extend((0..n).flat_map(|i| inverse.iter().map(move |c| c[i])));
            out.into()
        },
    },
    Row {
        name: "regressor",
        doc: "The joint-torque regressor Y(q, qd, qdd): `inverse_dynamics(q, qd, qdd) = Y * PARAMS`, one column per standard parameter of `PARAM_NAMES`.",
        args: &[Q, QD, QDD],
        shape: Shape::Matrix(DOF, NPARAMS),
        select: None,
        run: |t, m, a| {
            let all: Vec<usize> = (0..m.parameters.len()).collect();
            regressor_columns(t, m, a, &all)
        },
    },
    Row {
        name: "base_regressor",
        doc: "The base regressor Y_b(q, qd, qdd): the columns of `regressor` that are independent over all states, so that `inverse_dynamics(q, qd, qdd) = Y_b * BASE_PARAMS`; `BASE_PARAM_NAMES` says which standard parameters each base parameter combines.",
        args: &[Q, QD, QDD],
        shape: Shape::Matrix(DOF, NBASE),
        select: None,
        run: |t, m, a| regressor_columns(t, m, a, &m.base().columns),
    },
    Row {
        name: "frame_pose",
        doc: "The pose of frame `f` in the root frame: its axes as the rows of a rotation matrix (root coordinates of the frame's x, y, z in columns), then its origin.",
        args: &[Q],
        shape: Shape::Pose,
        select: FRAME,
        run: |t, m, a| {
            let a = &joints(t, m, a);
            per_frame(m, |f| kinematics::frame_pose(&t, m, &a[0], f))
        },
    },
    Row {
        name: "frame_jacobian",
        doc: "The Jacobian of frame `f`: rows are the linear velocity of its origin (x, y, z), then its angular velocity, in root axes (Pinocchio's LOCAL_WORLD_ALIGNED), per unit joint rate.",
        args: &[Q],
        shape: Shape::Matrix(SIX, DOF),
        select: FRAME,
        run: |t, m, a| {
            let a = &joints(t, m, a);
            per_frame(m, |f| {
                mimic::columns(&t, m, kinematics::frame_jacobian(&t, m, &a[0], f), 0)
            })
        },
    },
    Row {
        name: "frame_velocity",
        doc: "The velocity of frame `f`, J(q) qd: its origin's linear velocity, then its angular velocity, in root axes (by the forward recursion, not through J).",
        args: &[Q, QD],
        shape: Shape::Vector(SIX),
        select: FRAME,
        run: |t, m, a| {
            let a = &joints(t, m, a);
            per_frame(m, |f| kinematics::frame_velocity(&t, m, &a[0], &a[1], f))
        },
    },
    Row {
        name: "frame_bias_acceleration",
        doc: "J'(q, qd) qd for frame `f`: the classical acceleration of its origin and its angular acceleration at qdd = 0, in root axes (Pinocchio's getFrameClassicalAcceleration), so that the frame accelerates by J qdd plus this.",
        args: &[Q, QD],
        shape: Shape::Vector(SIX),
        select: FRAME,
        run: |t, m, a| {
            let a = &joints(t, m, a);
            per_frame(m, |f| {
                kinematics::frame_bias_acceleration(&t, m, &a[0], &a[1], f)
            })
        },
    },
];

/// A floating-base robot's functions (`algo::floating`), in `q: [T; NQ]`, `v: [T; NV]`.
const FLOATING_ROWS: &[Row<Run<Model>>] = &[
    Row {
        name: "mass_matrix",
        doc: "The inertia matrix M(q), NV x NV, full and symmetric: the base's six rates first (linear, then angular velocity, base frame), then the joints'; links, payloads and reflected rotor inertia (composite-rigid-body algorithm).",
        args: &[FQ],
        shape: Shape::Matrix(NV, NV),
        select: None,
        run: |t, m, a| {
            let a = &joints(t, m, a);
            mimic::square(&t, m, floating::mass_matrix(&t, m, &a[0]), BASE_NV)
                .into_iter()
                .flatten()
                .collect::<Vec<_>>()
                .into()
        },
    },
    Row {
        name: "coriolis_matrix",
        doc: "The Christoffel-consistent Coriolis matrix C(q, v), so that dM/dt = C + C^T (Echeandia-Wensing recursion, the base a six-column joint).",
        args: &[FQ, FV],
        shape: Shape::Matrix(NV, NV),
        select: None,
        run: |t, m, a| {
            let a = &joints(t, m, a);
            let c = floating::coriolis_matrix(&t, m, &a[0], &a[1]);
            mimic::square(&t, m, c, BASE_NV)
                .into_iter()
                .flatten()
                .collect::<Vec<_>>()
                .into()
        },
    },
    Row {
        name: "coriolis_vector",
        doc: "C(q, v) v, the velocity-product forces (Newton-Euler with a = 0 and no gravity).",
        args: &[FQ, FV],
        shape: Shape::Vector(NV),
        select: None,
        run: |t, m, a| {
            let a = &joints(t, m, a);
            let cv = floating::coriolis_vector(&t, m, &a[0], &a[1]);
            mimic::forces(&t, m, cv, BASE_NV).into()
        },
    },
    Row {
        name: "gravity",
        doc: "G(q): the base wrench (force, then moment, base frame, about its origin) and joint torques that hold the robot still against gravity.",
        args: &[FQ],
        shape: Shape::Vector(NV),
        select: None,
        run: |t, m, a| {
            let a = &joints(t, m, a);
            mimic::forces(&t, m, floating::gravity(&t, m, &a[0]), BASE_NV).into()
        },
    },
    Row {
        name: "inverse_dynamics",
        doc: "tau = M(q) a + C(q, v) v + G(q) + friction(v): first the wrench the base needs (force, then moment, base frame, about its origin), then the joint torques; rotor inertia included.",
        args: &[FQ, FV, FA],
        shape: Shape::Vector(NV),
        select: None,
        run: |t, m, a| {
            let a = &joints(t, m, a);
            let tau = floating::inverse_dynamics(&t, m, &a[0], &a[1], &a[2]);
            mimic::forces(&t, m, tau, BASE_NV).into()
        },
    },
    Row {
        name: "forward_dynamics",
        doc: "a = M(q)^-1 (tau - C(q, v) v - G(q) - friction(v)): the base's spatial acceleration (the rate of `v`'s base part) and the joint accelerations, by a tree-sparse L^T D L factorisation of M with the base above every joint.",
        args: &[FQ, FV, FTAU],
        shape: Shape::Vector(NV),
        select: None,
        run: |t, m, a| mimic::floating_forward_dynamics(&t, m, &a[0], &a[1], &a[2]).into(),
    },
    Row {
        name: "kinetic_energy",
        doc: "Kinetic energy 1/2 v^T M(q) v, the base and rotors included.",
        args: &[FQ, FV],
        shape: Shape::Scalar,
        select: None,
        run: |t, m, a| {
            let a = &joints(t, m, a);
            vec![floating::kinetic_energy(&t, m, &a[0], &a[1])].into()
        },
    },
    Row {
        name: "potential_energy",
        doc: "Potential energy of gravity, the base included: -sum m g . c, zero with every centre of mass at the world origin's height.",
        args: &[FQ],
        shape: Shape::Scalar,
        select: None,
        run: |t, m, a| {
            let a = &joints(t, m, a);
            vec![floating::potential_energy(&t, m, &a[0])].into()
        },
    },
    Row {
        name: "center_of_mass",
        doc: "The whole robot's centre of mass in the world.",
        args: &[FQ],
        shape: Shape::Vector(THREE),
        select: None,
        run: |t, m, a| {
            let a = &joints(t, m, a);
            floating::center_of_mass(&t, m, &a[0]).into()
        },
    },
    Row {
        name: "centroidal_momentum_matrix",
        doc: "The centroidal momentum matrix A_G(q): `A_G v` is the robot's momentum about its centre of mass in world axes, linear (rows 0..3) then angular (rows 3..6) (Orin and Goswami; Pinocchio's ccrba).",
        args: &[FQ],
        shape: Shape::Matrix(SIX, NV),
        select: None,
        run: |t, m, a| {
            let a = &joints(t, m, a);
            let ag = floating::centroidal_momentum_matrix(&t, m, &a[0]);
            mimic::columns(&t, m, ag, BASE_NV).into()
        },
    },
    Row {
        name: "frame_pose",
        doc: "The pose of frame `f` in the world: its axes as the rows of a rotation matrix (world coordinates of the frame's x, y, z in columns), then its origin.",
        args: &[FQ],
        shape: Shape::Pose,
        select: FRAME,
        run: |t, m, a| {
            let a = &joints(t, m, a);
            per_frame(m, |f| floating::frame_pose(&t, m, &a[0], f))
        },
    },
    Row {
        name: "frame_jacobian",
        doc: "The Jacobian of frame `f` (a foot's contact Jacobian): rows are the linear velocity of its origin (x, y, z), then its angular velocity, in world axes (Pinocchio's LOCAL_WORLD_ALIGNED), per unit rate of `v`.",
        args: &[FQ],
        shape: Shape::Matrix(SIX, NV),
        select: FRAME,
        run: |t, m, a| {
            let a = &joints(t, m, a);
            per_frame(m, |f| {
                mimic::columns(&t, m, floating::frame_jacobian(&t, m, &a[0], f), BASE_NV)
            })
        },
    },
    Row {
        name: "frame_velocity",
        doc: "The velocity of frame `f`, J(q) v: its origin's linear velocity, then its angular velocity, in world axes.",
        args: &[FQ, FV],
        shape: Shape::Vector(SIX),
        select: FRAME,
        run: |t, m, a| {
            let a = &joints(t, m, a);
            per_frame(m, |f| floating::frame_velocity(&t, m, &a[0], &a[1], f))
        },
    },
    Row {
        name: "frame_bias_acceleration",
        doc: "J'(q, v) v for frame `f`: the classical acceleration of its origin and its angular acceleration at a = 0, in world axes (Pinocchio's getFrameClassicalAcceleration), so that the frame accelerates by J a plus this.",
        args: &[FQ, FV],
        shape: Shape::Vector(SIX),
        select: FRAME,
        run: |t, m, a| {
            let a = &joints(t, m, a);
            per_frame(m, |f| {
                floating::frame_bias_acceleration(&t, m, &a[0], &a[1], f)
            })
        },
    },
];

/// The coupled robot-and-drive state model, generated where a joint names a drive.
const STATE_ROWS: &[Row<Run<Model>>] = &[
    Row {
        name: "actuator_forces",
        doc: "The torques and forces the drives apply to the joints at state `x` under inputs `u` (paper 004's DC-motor and hydraulic laws; `u` itself where a joint names no drive).",
        args: &[X, U],
        shape: Shape::Vector(DOF),
        select: None,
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
        select: None,
        run: |t, m, a| algo::drive::state_derivative(&t, m, &a[0], &a[1]).into(),
    },
    Row {
        name: "state_drift",
        doc: "A(x): the state derivative with every input zero.",
        args: &[X],
        shape: Shape::Vector(STATE),
        select: None,
        run: |t, m, a| {
            let zero = vec![(&t).lit(0.0); m.dof()];
            algo::drive::state_derivative(&t, m, &a[0], &zero).into()
        },
    },
    Row {
        name: "state_input_matrix",
        doc: "B(x): how each input moves the state derivative, d x' / d u (one column per joint).",
        args: &[X],
        shape: Shape::Matrix(STATE, INPUTS),
        select: None,
        // The state model is affine in `u`, so its forward-mode derivative is free of `u`.
        run: |t, m, a| {
            let u: Vec<_> = (0..m.dof()).map(|j| t.input(Slot::U.at(j))).collect();
            let xd = algo::drive::state_derivative(&t, m, &a[0], &u);
            jacobians(t, &xd, &[Slot::U], m.dof())
        },
    },
    Row {
        name: "state_jacobian",
        doc: "The state model linearised at (x, u): (A, B), A = d x' / d x (rows the state derivative, columns the state), and B by inputs: `b[k]` is d x' / d u_k, the column of B for input k (B^T of `state_input_matrix`), for LQR and MPC.",
        args: &[X, U],
        shape: Shape::Matrices(&[STATE, INPUTS], STATE),
        select: None,
        run: |t, m, a| {
            let xd = algo::drive::state_derivative(&t, m, &a[0], &a[1]);
            let one = (&t).lit(1.0);
            let mut out = jacobians(t, &xd, &[Slot::X], m.state_len()).outputs;
            out.extend((0..m.dof()).flat_map(|k| {
                t.derivative_along(&xd, |i: Input| (i == Slot::U.at(k)).then_some(one))
            }));
            out.into()
        },
    },
];

/// The rows of a robot's module: every robot's, the state model's where joints name drives,
/// the base-parameter inverse dynamics with run-time parameters; a floating base's own. With
/// mimic joints the joint wrenches, one per moving joint, are left out (their rows would not
/// be the `DOF` coordinates').
fn rows(
    floating: bool,
    drives: bool,
    coupled: bool,
    parameters: Parameters,
) -> Box<dyn Iterator<Item = &'static Row<Run<Model>>>> {
    if floating {
        return Box::new(FLOATING_ROWS.iter());
    }
    let state: &[Row<Run<Model>>] = if drives { STATE_ROWS } else { &[] };
    let runtime: &[Row<Run<Model>>] = match parameters {
        Parameters::Runtime => RUNTIME_ROWS,
        Parameters::Constant => &[],
    };
    let all = ROWS.iter().chain(state).chain(runtime);
    Box::new(all.filter(move |r| !(coupled && r.name == "joint_wrenches")))
}

/// With run-time parameters: inverse dynamics in the base parameters.
const RUNTIME_ROWS: &[Row<Run<Model>>] = &[Row {
    name: "base_inverse_dynamics",
    doc: "Inverse dynamics in the base parameters: `inverse_dynamics` with any standard parameters that give `base_params` (the regrouped ones zero), as Newton-Euler in which the zeros fold away, so fewer operations than with every standard parameter free.",
    args: &[BASE_PARAMS, Q, QD, QDD],
    shape: Shape::Vector(DOF),
    select: None,
    // Traced in the standard parameters, then each standard parameter replaced by its base
    // parameter where it is the one kept, by zero where it is regrouped.
    run: |t, m, a| {
        let tau = inverse_dynamics(t, m, &a[1..]);
        let base = &m.base().columns;
        let zero = (&t).lit(0.0);
        let by = |i: Input| match Slot::of(i) {
            (Slot::P, k) => Some(base.iter().position(|&c| c == k).map_or(zero, |b| a[0][b])),
            _ => None,
        };
        t.substitute(&tau, by).into()
    },
}];

/// The signatures of the functions every robot's module has (the macro's error stubs), each
/// with whether it takes the parameters first.
pub fn stub_signatures(parameters: Parameters) -> Vec<(super::trace::Signature, bool)> {
    let runtime = parameters == Parameters::Runtime;
    ROWS.iter()
        .chain(if runtime { RUNTIME_ROWS } else { &[] })
        .map(|row| (row.sig(), runtime && takes_parameters(row)))
        .collect()
}

/// With run-time parameters, whether a row takes them as its first argument.
fn takes_parameters(row: &Row<Run<Model>>) -> bool {
    !PARAMETER_FREE.contains(&row.name) && row.args[0] != BASE_PARAMS
}

/// The names of a robot's functions, in module order.
pub fn row_names(robot: &Robot, parameters: Parameters) -> Vec<&'static str> {
    let drives = robot
        .joints
        .iter()
        .any(|j| j.actuator.drive != crate::model::Drive::Torque);
    let coupled = !robot.mimics().is_empty();
    rows(robot.floating().is_some(), drives, coupled, parameters)
        .map(|r| r.name)
        .collect()
}

/// The functions that no standard parameter enters, which keep their signatures with
/// run-time parameters: the kinematics, the regressors (linear in the parameters, they are
/// free of them), the drives' own laws. Every other function takes `params` first, even
/// where a robot's structure makes it independent of them (a SCARA's gravity), so that the
/// signatures do not depend on the robot.
const PARAMETER_FREE: &[&str] = &[
    "frame_pose",
    "frame_jacobian",
    "frame_velocity",
    "frame_bias_acceleration",
    "regressor",
    "base_regressor",
    "actuator_forces",
];

/// The traced functions of a robot, those named in `keep`.
pub fn trace_all(model: &Model, keep: &[&str], parameters: Parameters) -> Vec<Traced> {
    let len = |l: Len| match l.constant {
        "STATE" => model.state_len(),
        "NPARAMS" => model.parameters.len(),
        "NBASE" => model.base().columns.len(),
        "NQ" => model.coordinates() + floating::BASE_NQ,
        "NV" => model.coordinates() + BASE_NV,
        _ => model.coordinates(),
    };
    let frames = frame_variants(model);
    let values: Vec<f64> = model.parameters.iter().map(|p| p.value).collect();
    let floating = model.floating.is_some();
    rows(floating, model.has_drives(), model.coupled(), parameters)
        .filter(|row| keep.contains(&row.name))
        .map(|row| {
            let cases = if row.select.is_some() {
                &frames[..]
            } else {
                &[]
            };
            match parameters {
                Parameters::Runtime if takes_parameters(row) => {
                    trace_with_parameters(&row.sig(), PARAMS, cases, len, |t, a| {
                        (row.run)(t, model, a)
                    })
                }
                Parameters::Constant if takes_parameters(row) => {
                    trace_with_parameters(&row.sig(), PARAMS, cases, len, |t, a| {
                        (row.run)(t, model, a)
                    })
                    .with_parameters(&values)
                }
                _ => trace(&row.sig(), cases, len, |t, a| (row.run)(t, model, a)),
            }
        })
        .collect()
}

/// The `Frame` variant of each frame, in order.
fn frame_variants(model: &Model) -> Vec<String> {
    let names: Vec<String> = model.frames.iter().map(|f| f.name.clone()).collect();
    ident::variant_names(&names)
}

/// The robot's module with the functions named in `keep`, less what every kind shares.
pub fn module(robot: &Robot, keep: &[&str], parameters: Parameters) -> Module {
    let model = Model::new(robot);
    let floating = robot.floating().is_some();
    let dof = Literal::usize_unsuffixed(robot.coordinates());
    let names = robot.joint_names().into_iter().map(Literal::string);
    let coupling = robot.coupling();
    let indices = robot.joints.iter().zip(&coupling).map(|(j, &(i, k, c))| {
        let ident = format_ident!("{}", j.ident);
        let doc = match j.mimic {
            None => format!(" Index of joint {:?}.", j.name),
            Some(_) => format!(
                " Joint {:?} is a mimic, `q = {k} * q[{i}] + {c}`: the index of the coordinate it follows.",
                j.name
            ),
        };
        let i = Literal::usize_unsuffixed(i);
        quote!(#[doc = #doc] pub const #ident: usize = #i;)
    });
    let state = model.has_drives().then(|| {
        let len = Literal::usize_unsuffixed(model.state_len());
        quote! {
            /// Length of the state `x = (q, qd, p)` of the robot-and-drive model: joint
            /// positions, joint velocities, then the load pressure of each hydraulic joint.
            pub const STATE: usize = #len;
            /// Number of inputs `u` of the state model: one per joint (a motor voltage, a
            /// servo-valve current, or the torque itself where a joint names no drive).
            pub const INPUTS: usize = DOF;
        }
    });
    let lengths = match robot.base {
        crate::model::Base::Fixed => quote! {
            /// Length of the configuration `q`: the joints' (a fixed base has none of its own).
            pub const NQ: usize = DOF;
            /// Length of the rates `v`: the joints'.
            pub const NV: usize = DOF;
        },
        crate::model::Base::Floating { .. } => quote! {
            /// Length of the configuration `q = [x, y, z, qx, qy, qz, qw, joints..]`: the
            /// floating base's origin in the world and the unit quaternion of its orientation
            /// (used as given, not normalised), then the joints' (joint `i` at `q[7 + i]`).
            pub const NQ: usize = DOF + 7;
            /// Length of the rates `v = [vx, vy, vz, wx, wy, wz, joint rates..]`: the base
            /// origin's velocity and the base's angular velocity, both in the base frame,
            /// then the joints' (joint `i` at `v[6 + i]`).
            pub const NV: usize = DOF + 6;
        },
    };
    let frames = frame_items(robot, &model);
    let base = keep.contains(&"base_regressor") || keep.contains(&"base_inverse_dynamics");
    let (parameter_items, arrays) = parameter_items(&model, base);
    Module {
        name: robot.name.clone(),
        doc: format!(
            " Dynamics of robot `{}` ({} DOF{}), generated by dyngen {}. Do not edit.",
            robot.name,
            robot.coordinates(),
            if floating { " on a floating base" } else { "" },
            env!("CARGO_PKG_VERSION")
        ),
        lints: quote!(
            clippy::approx_constant,
            clippy::excessive_precision,
            clippy::unreadable_literal,
            clippy::type_complexity
        ),
        items: quote! {
            /// Number of joint coordinates.
            pub const DOF: usize = #dof;
            #lengths
            /// Joint names in coordinate order.
            pub const JOINT_NAMES: [&str; DOF] = [#(#names),*];
            #state
            /// The coordinate index of each joint.
            pub mod joint {
                #(#indices)*
            }
            #frames
            #parameter_items
        },
        arrays,
        shared: &[
            "DOF", "NQ", "NV", "Frame", "STATE", "INPUTS", "NPARAMS", "NBASE",
        ],
        summary: format!(
            "Robot `{}`, {} DOF{}: {}.{}",
            robot.name,
            robot.coordinates(),
            if floating { " on a floating base" } else { "" },
            match robot.joint_names() {
                names if names.is_empty() => "no joints".to_owned(),
                names => names.join(", "),
            },
            mimic_summary(robot)
        ),
        width: 23,
        traced: trace_all(&model, keep, parameters),
        written: floating.then(|| {
            let dof = robot.coordinates();
            Written {
                functions: Box::new(move |float, math, depth| {
                    let calls = super::floating::Calls { float, math, depth };
                    super::floating::functions(dof, &calls)
                }),
                math: super::floating::MATH,
            }
        }),
    }
}

/// The header's words on the mimic joints, empty without them.
fn mimic_summary(robot: &Robot) -> String {
    let mimics: Vec<String> = (robot.joints.iter())
        .filter_map(|j| {
            let m = j.mimic?;
            let master = &robot.joints[m.joint].name;
            Some(format!(
                "{} = {} * {master} + {}",
                j.name, m.multiplier, m.offset
            ))
        })
        .collect();
    match mimics.is_empty() {
        true => String::new(),
        false => format!(" Mimic joints: {}.", mimics.join(", ")),
    }
}

/// `NPARAMS` and `PARAM_NAMES`, and with the base regressor `NBASE` and `BASE_PARAM_NAMES`;
/// `PARAMS` and `BASE_PARAMS` as arrays of each scalar type.
fn parameter_items(model: &Model, base: bool) -> (proc_macro2::TokenStream, Vec<ConstArray>) {
    let count = Literal::usize_unsuffixed(model.parameters.len());
    let names = model.parameters.iter().map(|p| Literal::string(&p.name));
    let mut items = quote! {
        /// Number of standard parameters: ten per body (`m, mx, my, mz, Ixx, Ixy, Iyy, Ixz,
        /// Iyz, Izz`: mass, first moment, and rotational inertia about the body origin, in the
        /// body frame), then each joint's viscous (`fv`) and Coulomb (`fc`) friction,
        /// reflected rotor inertia (`Ia`) and hydraulic piston mass (`mp`) where the
        /// description has them, then the scale of each constant force.
        pub const NPARAMS: usize = #count;
        /// The standard parameters' names, `link.Ixx`, `joint.fv`.
        pub const PARAM_NAMES: [&str; NPARAMS] = [#(#names),*];
    };
    let mut arrays = vec![ConstArray {
        name: "PARAMS",
        doc: " The description's standard parameters, in the order of `PARAM_NAMES`.".into(),
        len: NPARAMS,
        values: model.parameters.iter().map(|p| p.value).collect(),
    }];
    if base {
        let b = model.base();
        let count = Literal::usize_unsuffixed(b.columns.len());
        let names = b.names.iter().map(|n| Literal::string(n));
        items.extend(quote! {
            /// Number of base parameters: the combinations of standard parameters that joint
            /// torques identify.
            pub const NBASE: usize = #count;
            /// What each base parameter combines: `a.Ixx - a.Iyy + 0.09 b.m` is
            /// `1 * a.Ixx - 1 * a.Iyy + 0.09 * b.m` of the standard parameters.
            pub const BASE_PARAM_NAMES: [&str; NBASE] = [#(#names),*];
        });
        arrays.push(ConstArray {
            name: "BASE_PARAMS",
            doc: " The description's base parameters, in the order of `BASE_PARAM_NAMES`.".into(),
            len: NBASE,
            values: b.values.clone(),
        });
    }
    (items, arrays)
}

/// `NFRAMES` and the `Frame` enum: every link (those merged by fixed joints and the root too),
/// in the order of the model's tree, then the description's extra frames.
fn frame_items(robot: &Robot, model: &Model) -> proc_macro2::TokenStream {
    let count = Literal::usize_unsuffixed(model.frames.len());
    let variants: Vec<_> = frame_variants(model)
        .iter()
        .map(|v| format_ident!("{v}"))
        .collect();
    let docs = model.frames.iter().map(|f| {
        let on = match f.joint {
            Some(j) => format!(
                "on the body of joint {:?}",
                ident::comment_safe(&robot.joints[j].name)
            ),
            None => "fixed to the base".to_owned(),
        };
        format!(" Frame {:?}, {on}.", ident::comment_safe(&f.name))
    });
    let names = model.frames.iter().map(|f| Literal::string(&f.name));
    quote! {
        /// Number of frames: every link of the description (those merged into a body by fixed
        /// joints and the root included) and every `[[frame]]`.
        pub const NFRAMES: usize = #count;
        /// A frame of the robot: the links in the order of its tree (depth-first from the
        /// root link, children in file order), then the `[[frame]]`s in file order.
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
        pub enum Frame {
            #(#[doc = #docs] #variants,)*
        }
        impl Frame {
            /// Every frame, in order.
            pub const ALL: [Frame; NFRAMES] = [#(Frame::#variants),*];
            /// The frame's name, as the description writes it.
            pub fn name(self) -> &'static str {
                match self {
                    #(Frame::#variants => #names,)*
                }
            }
        }
    }
}
