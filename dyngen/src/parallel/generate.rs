//! A parallel mechanism's rows of the generation contract, each computed from [`Terms`] at
//! the traced pose with every leg's workspace and singularity checks as guards, and the
//! items of its module: sizes, names and the `PoseError` it can return.

use super::PoseError;
use super::dynamics::{self, Terms};
use super::kinematics::{Check, Fault};
use super::model::Mechanism;
use crate::generate::trace::{
    Arg, Built, DOF, Len, Module, Row, Shape, Slot, Traced, jacobians, trace,
};
use crate::sym::{Sym, Tracer};
use proc_macro2::{Literal, TokenStream};
use quote::{format_ident, quote};

/// The number of actuated joints.
pub const ACTUATORS: Len = Len::new("ACTUATORS", "A");
/// The number of leg joint values.
pub const LEG_JOINTS: Len = Len::new("LEG_JOINTS", "L");
/// Position and orientation, or linear and angular velocity.
const SIX: Len = Len::fixed("6");

const POSE: Arg = Arg::new("x", Slot::Q, DOF);
const RATE: Arg = Arg::new("xd", Slot::Qd, DOF);
const ACCEL: Arg = Arg::new("xdd", Slot::Qdd, DOF);
const FORCE: Arg = Arg::new("f", Slot::Tau, ACTUATORS);

/// A mechanism row's algorithm, over the terms at the traced pose.
pub type MechanismRun = for<'t> fn(&'t Tracer, &Terms<'t>, &[Vec<Sym<'t>>]) -> Built<'t>;

fn plain(outputs: Vec<Sym<'_>>) -> Built<'_> {
    outputs.into()
}

/// Outputs of a solve whose pivots must stay above their minimum, else `error`.
fn pivoted<'t>(outputs: Vec<Sym<'t>>, pivots: Vec<(Sym<'t>, f64)>, error: PoseError) -> Built<'t> {
    Built {
        outputs,
        guards: pivots
            .into_iter()
            .map(|(p, min)| (p, min, f64::INFINITY, error))
            .collect(),
    }
}

/// Every mechanism's functions.
pub const ROWS: &[Row<MechanismRun>] = &[
    Row {
        name: "leg_joints",
        doc: "Every leg's joint values at pose `x` (closed-form inverse kinematics; names in `LEG_JOINT_NAMES`).",
        args: &[POSE],
        shape: Shape::Vector(LEG_JOINTS),
        select: None,
        run: |_, terms, _| plain(terms.leg_joints.clone()),
    },
    Row {
        name: "actuator_positions",
        doc: "The actuated joints' values at pose `x` (names in `ACTUATOR_NAMES`).",
        args: &[POSE],
        shape: Shape::Vector(ACTUATORS),
        select: None,
        run: |_, terms, _| plain(terms.actuators.clone()),
    },
    Row {
        name: "platform_pose",
        doc: "The platform's pose at `x`, the dependent parameters included: its origin in the base frame (x, y, z) and its three Euler angles in the mechanism's `euler` order (paper 001's X_p, Y_p, Z_p, alpha, beta, gamma).",
        args: &[POSE],
        shape: Shape::Vector(SIX),
        select: None,
        run: |_, terms, _| plain(terms.platform_pose.clone()),
    },
    Row {
        name: "platform_velocity",
        doc: "The platform origin's velocity and the platform's angular velocity at `(x, xd)`, both in base axes: `[vx, vy, vz, wx, wy, wz]`.",
        args: &[POSE, RATE],
        shape: Shape::Vector(SIX),
        select: None,
        run: |t, terms, args| plain(terms.platform_velocity(t, &args[1])),
    },
    Row {
        name: "actuation_jacobian",
        doc: "J(x): actuator rates = J xd, one row per actuator.",
        args: &[POSE],
        shape: Shape::Matrix(ACTUATORS, DOF),
        select: None,
        run: |_, terms, _| plain(terms.jacobian.iter().flatten().copied().collect()),
    },
    Row {
        name: "mass_matrix",
        doc: "M(x): the inertia matrix in platform coordinates, platform, leg bodies and reflected rotor inertia.",
        args: &[POSE],
        shape: Shape::Matrix(DOF, DOF),
        select: None,
        run: |t, terms, _| plain(terms.mass_matrix(t).into_iter().flatten().collect()),
    },
    Row {
        name: "coriolis_matrix",
        doc: "C(x, xd), with dM/dt = C + C^T.",
        args: &[POSE, RATE],
        shape: Shape::Matrix(DOF, DOF),
        select: None,
        run: |t, terms, a| {
            plain(
                terms
                    .coriolis_matrix(t, &a[1])
                    .into_iter()
                    .flatten()
                    .collect(),
            )
        },
    },
    Row {
        name: "gravity",
        doc: "G(x) = dV/dx of gravity, legs included.",
        args: &[POSE],
        shape: Shape::Vector(DOF),
        select: None,
        run: |t, terms, _| plain(terms.gravity(t)),
    },
    Row {
        name: "external_force",
        doc: "F_ext(x): the description's constant platform wrench as generalised forces.",
        args: &[POSE],
        shape: Shape::Vector(DOF),
        select: None,
        run: |_, terms, _| plain(terms.external_force()),
    },
    Row {
        name: "inverse_dynamics",
        doc: "The generalised forces M xdd + C xd + G - F_ext that the actuators must supply (J^T f).",
        args: &[POSE, RATE, ACCEL],
        shape: Shape::Vector(DOF),
        select: None,
        run: |t, terms, a| plain(terms.generalized_forces(t, &a[1], Some(&a[2]))),
    },
    Row {
        name: "inverse_dynamics_derivatives",
        doc: "The partial derivatives of `inverse_dynamics` at (x, xd, xdd): (d tau / d x, d tau / d xd), rows the generalised forces, columns the platform coordinates, through the legs' closed-form inverse kinematics; d tau / d xdd is M(x).",
        args: &[POSE, RATE, ACCEL],
        shape: Shape::Matrices(&[DOF, DOF], DOF),
        select: None,
        run: |t, terms, a| {
            let tau = terms.generalized_forces(t, &a[1], Some(&a[2]));
            jacobians(t, &tau, &[Slot::Q, Slot::Qd], a[0].len())
        },
    },
    Row {
        name: "actuator_forces",
        doc: "The actuator forces and torques f with J^T f = M xdd + C xd + G - F_ext (the least-norm solution when actuation is redundant). `Err(ActuationSingular)` where J loses rank.",
        args: &[POSE, RATE, ACCEL],
        shape: Shape::Vector(ACTUATORS),
        select: None,
        run: |t, terms, a| {
            let tau = terms.generalized_forces(t, &a[1], Some(&a[2]));
            let (f, pivots) = dynamics::actuator_forces(t, &terms.jacobian, &tau);
            pivoted(f, pivots, PoseError::ActuationSingular)
        },
    },
    Row {
        name: "forward_dynamics",
        doc: "xdd = M^-1 (J^T f + F_ext - C xd - G) under actuator forces `f`, by a dense L D L^T factorisation of M.",
        args: &[POSE, RATE, FORCE],
        shape: Shape::Vector(DOF),
        select: None,
        run: |t, terms, a| {
            let n = a[0].len();
            let bias = terms.generalized_forces(t, &a[1], None);
            let drive = dynamics::transpose_times(t, &terms.jacobian, &a[2], n);
            let rhs: Vec<Sym<'_>> = drive.iter().zip(&bias).map(|(&d, &b)| d - b).collect();
            let (xdd, pivots) = dynamics::ldl_solve(t, &terms.mass_matrix(t), &rhs);
            pivoted(xdd, pivots, PoseError::MassSingular)
        },
    },
    Row {
        name: "kinetic_energy",
        doc: "Kinetic energy 1/2 xd^T M(x) xd.",
        args: &[POSE, RATE],
        shape: Shape::Scalar,
        select: None,
        run: |t, terms, a| plain(vec![terms.kinetic_energy(t, &a[1])]),
    },
    Row {
        name: "potential_energy",
        doc: "Potential energy of gravity and of the load's force (-F . p), zero with every body at the base origin.",
        args: &[POSE],
        shape: Shape::Scalar,
        select: None,
        run: |t, terms, _| plain(vec![terms.potential_energy(t)]),
    },
];

/// Traces every function of a mechanism's module.
/// Every mechanism function's name, in module order.
pub fn row_names() -> Vec<&'static str> {
    ROWS.iter().map(|r| r.name).collect()
}

/// The traced functions of a mechanism, those named in `keep`.
pub fn trace_all(mech: &Mechanism, keep: &[&str]) -> Vec<Traced> {
    let len = |l: Len| match l.constant {
        "ACTUATORS" => mech.actuator_count(),
        "LEG_JOINTS" => mech.leg_joint_count(),
        _ => mech.dof(),
    };
    ROWS.iter()
        .filter(|row| keep.contains(&row.name))
        .map(|row| {
            trace(&row.sig(), &[], len, |t, a| {
                let terms = Terms::new(t, mech, &a[0]);
                let built = (row.run)(t, &terms, a);
                let mut guards: Vec<_> = terms.checks.iter().map(guard).collect();
                guards.extend(built.guards);
                Built {
                    outputs: built.outputs,
                    guards,
                }
            })
        })
        .collect()
}

/// A leg's check as a guard of the generated code.
fn guard<'t>(c: &Check<Sym<'t>>) -> (Sym<'t>, f64, f64, PoseError) {
    let error = match c.fault {
        Fault::Unreachable => PoseError::Unreachable { leg: c.leg },
        Fault::LegSingular => PoseError::LegSingular { leg: c.leg },
        Fault::Undefined => PoseError::Undefined,
    };
    (c.value, c.min, c.max, error)
}

/// The mechanism's module, less what every kind shares.
pub fn module(mech: &Mechanism, keep: &[&str]) -> Module {
    let dof = Literal::usize_unsuffixed(mech.dof());
    let actuators = Literal::usize_unsuffixed(mech.actuator_count());
    let leg_joints = Literal::usize_unsuffixed(mech.leg_joint_count());
    let coordinates = mech.coordinates.iter().map(|c| Literal::string(c));
    let actuator_names = mech.actuator_names();
    let actuator_names = actuator_names.iter().map(|c| Literal::string(c));
    let joint_names = mech.leg_joint_names();
    let joint_names = joint_names.iter().map(|c| Literal::string(c));
    let traced = trace_all(mech, keep);
    let variants = pose_errors(&traced);
    Module {
        name: mech.name.clone(),
        doc: format!(
            " Dynamics of parallel mechanism `{}` ({} coordinates, {} actuators), generated by dyngen {}. Do not edit.",
            mech.name,
            mech.dof(),
            mech.actuator_count(),
            env!("CARGO_PKG_VERSION")
        ),
        lints: quote!(
            clippy::approx_constant,
            clippy::excessive_precision,
            clippy::unreadable_literal,
            clippy::too_many_lines,
            clippy::type_complexity
        ),
        items: quote! {
            /// Number of platform coordinates.
            pub const DOF: usize = #dof;
            /// Number of actuated joints.
            pub const ACTUATORS: usize = #actuators;
            /// Number of leg joint values `leg_joints` returns.
            pub const LEG_JOINTS: usize = #leg_joints;
            /// Coordinate names in order.
            pub const COORDINATE_NAMES: [&str; DOF] = [#(#coordinates),*];
            /// `leg.joint` of each actuator, in order.
            pub const ACTUATOR_NAMES: [&str; ACTUATORS] = [#(#actuator_names),*];
            /// `leg.joint` of each leg joint value, in order.
            pub const LEG_JOINT_NAMES: [&str; LEG_JOINTS] = [#(#joint_names),*];
            /// Why a pose has no result.
            #[derive(Debug, Clone, Copy, PartialEq, Eq)]
            pub enum PoseError {
                #(#variants)*
            }
        },
        arrays: Vec::new(),
        shared: &["ACTUATORS", "DOF", "LEG_JOINTS", "PoseError"],
        summary: format!(
            "Parallel mechanism `{}`: coordinates {}; actuators {}.",
            mech.name,
            mech.coordinates.join(", "),
            mech.actuator_names().join(", "),
        ),
        width: 19,
        traced,
        written: None,
    }
}

/// The `PoseError` variants some guard returns (an SPS-only mechanism never reports
/// `LegSingular`, and an unused variant would be dead code in the user's crate).
fn pose_errors(traced: &[Traced]) -> Vec<TokenStream> {
    let returned: Vec<PoseError> = traced
        .iter()
        .flat_map(|t| &t.guards)
        .map(|g| g.error)
        .collect();
    PoseError::VARIANTS
        .iter()
        .filter(|(name, _)| returned.iter().any(|e| e.name() == *name))
        .map(|(name, doc)| {
            let ident = format_ident!("{name}");
            let doc = format!(" {doc}");
            if returned
                .iter()
                .any(|e| e.name() == *name && e.leg().is_some())
            {
                quote!(#[doc = #doc] #ident {
                    /// The leg, counted from 0 in the description's order.
                    leg: usize
                },)
            } else {
                quote!(#[doc = #doc] #ident,)
            }
        })
        .collect()
}
