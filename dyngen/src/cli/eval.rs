//! `dyngen eval`: the dynamics at given states, as JSON, for a robot or a mechanism (whose
//! `q`, `qd`, `qdd` are its platform coordinates and their rates, `tau` generalised forces).

use super::{Failure, write_out};
use crate::generate::Functions;
use crate::generate::trace::{Traced, find};
use crate::model::{Drive, Robot};
use crate::parallel::Mechanism;
use crate::parallel::reference::Reference;
use crate::parallel::runtime::Runtime;
use crate::reference;
use crate::system::System;
use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};
use std::io::Write;
use std::path::Path;

/// One input state; `qd`, `qdd` and `p` default to zeros.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct State {
    pub q: Vec<f64>,
    #[serde(default)]
    pub qd: Option<Vec<f64>>,
    #[serde(default)]
    pub qdd: Option<Vec<f64>>,
    #[serde(default)]
    pub tau: Option<Vec<f64>>,
    /// The load pressure of each hydraulic joint, in joint order (Pa), for `--state-model`.
    #[serde(default)]
    pub p: Option<Vec<f64>>,
}

#[derive(Debug, Serialize)]
pub struct Output {
    pub dof: usize,
    /// The lengths of `q` and of `qd`, `qdd`, `tau`: `dof`, but for a floating base's
    /// `dof + 7` and `dof + 6`.
    pub nq: usize,
    pub nv: usize,
    /// Joint names of a robot, coordinate names of a mechanism.
    pub joints: Vec<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub actuators: Option<Vec<String>>,
    pub states: Vec<StateOutput>,
}

#[derive(Debug, Serialize)]
pub struct StateOutput {
    #[serde(rename = "M")]
    pub m: Vec<Vec<f64>>,
    #[serde(rename = "C")]
    pub c: Vec<Vec<f64>>,
    #[serde(rename = "G")]
    pub g: Vec<f64>,
    pub tau: Vec<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub qdd: Option<Vec<f64>>,
    pub kinetic_energy: f64,
    pub potential_energy: f64,
    /// A floating base's centre of mass in the world.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub center_of_mass: Option<Vec<f64>>,
    /// A floating base's centroidal momentum matrix (6 rows: linear, then angular about the
    /// centre of mass, world axes).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub centroidal_momentum_matrix: Option<Matrix>,
    /// A mechanism's actuator forces and torques for `tau` (least-norm where redundant).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub actuator_forces: Option<Vec<f64>>,
    /// With `--frames`: every frame of a robot by name, in `Frame` order.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub frames: Option<serde_json::Map<String, serde_json::Value>>,
    /// With `--derivatives`: a robot's first derivatives of the dynamics at this state.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub derivatives: Option<DerivativesOutput>,
    /// With `--wrenches`: per joint of a robot, `[force xyz, moment xyz]` that it transmits
    /// from its parent to its child, root axes, the moment about the joint's origin.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub wrenches: Option<Matrix>,
    /// With `--state-model`: paper 004's `x' = A(x) + B(x) u` at the state's `x`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub state_model: Option<StateModelOutput>,
}

/// A robot-and-drive state model at one state: `x = (q, qd, p)`, the drift `A(x)` and the
/// input matrix `B(x)` (rows the state, columns the joints' inputs: torque, voltage or
/// servo-valve current).
#[derive(Debug, Serialize)]
pub struct StateModelOutput {
    pub x: Vec<f64>,
    #[serde(rename = "A")]
    pub a: Vec<f64>,
    #[serde(rename = "B")]
    pub b: Matrix,
}

/// A matrix as JSON rows.
type Matrix = Vec<Vec<f64>>;

/// The partial derivatives of inverse and forward dynamics; rows are outputs, columns
/// inputs. The forward-dynamics ones need the state's `tau`.
#[derive(Debug, Serialize)]
pub struct DerivativesOutput {
    pub dtau_dq: Matrix,
    pub dtau_dqd: Matrix,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dqdd_dq: Option<Matrix>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dqdd_dqd: Option<Matrix>,
    /// `d qdd / d tau`, M^-1.
    #[serde(rename = "Minv", skip_serializing_if = "Option::is_none")]
    pub minv: Option<Matrix>,
}

/// One frame at one state, in root axes at the frame's origin.
#[derive(Debug, Serialize)]
pub struct FrameOutput {
    /// Rows of the rotation (the frame's axes are its columns), then the origin.
    pub rotation: Vec<Vec<f64>>,
    pub translation: Vec<f64>,
    /// Six rows (linear x, y, z, angular x, y, z) of DOF columns.
    pub jacobian: Vec<Vec<f64>>,
    pub velocity: Vec<f64>,
    /// `J' qd`: the classical acceleration of the origin and the angular acceleration at
    /// `qdd = 0`.
    pub bias_acceleration: Vec<f64>,
}

/// What `dyngen eval` computes, and with what.
pub struct EvalOptions {
    pub load: crate::LoadOptions,
    /// Joint friction in `tau` and `qdd`.
    pub friction: bool,
    pub backend: Backend,
    /// Every frame of a robot too.
    pub frames: bool,
    /// A robot's derivatives of the dynamics too.
    pub derivatives: bool,
    /// A robot's joint reaction wrenches too.
    pub wrenches: bool,
    /// A robot's drive state model `A(x)`, `B(x)` too.
    pub state_model: bool,
}

/// Which implementation computes the numbers.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Backend {
    /// The reference interpreter.
    Reference,
    /// The optimised expression graphs that `dyngen generate` emits, evaluated in f64.
    Graph,
}

pub fn eval(
    path: &Path,
    states: &Path,
    options: &EvalOptions,
    out: &mut dyn Write,
) -> Result<(), Failure> {
    let mut system = super::load(path, &options.load)?;
    refuse_what_the_system_lacks(&system, options)
        .map_err(|why| Failure::invalid(format!("{}: error: {why}", path.display())))?;
    if let (System::Robot(robot), false) = (&mut system, options.friction) {
        for joint in &mut robot.joints {
            joint.actuator.viscous = 0.0;
            joint.actuator.coulomb = 0.0;
        }
    }
    let parsed = read_states(states)?;
    let evaluator = Evaluator::new(&system, options)?;
    let pressures = match &system {
        System::Robot(r) => r
            .joints
            .iter()
            .filter(|j| j.actuator.is_hydraulic())
            .count(),
        System::Mechanism(_) => 0,
    };
    let mut results = Vec::with_capacity(parsed.len());
    for (index, state) in parsed.iter().enumerate() {
        let result = checked(state, (system.nq(), system.nv()), pressures)
            .and_then(|s| {
                let tau = state.tau.as_deref();
                let mut result = evaluator.state(&s.q, &s.qd, &s.qdd, tau)?;
                if options.frames {
                    result.frames = Some(evaluator.frames(&s.q, &s.qd));
                }
                if options.wrenches {
                    result.wrenches = Some(evaluator.wrenches(&s.q, &s.qd, &s.qdd));
                }
                if options.derivatives {
                    result.derivatives = Some(evaluator.derivatives(&s.q, &s.qd, &s.qdd, tau)?);
                }
                if options.state_model {
                    let x: Vec<f64> = [&s.q[..], &s.qd, &s.p].concat();
                    result.state_model = Some(evaluator.state_model(x)?);
                }
                Ok(result)
            })
            .map_err(|message| {
                Failure::invalid(format!(
                    "{}: error: state {index}: {message}",
                    states.display()
                ))
            })?;
        results.push(result);
    }
    let output = Output {
        dof: system.dof(),
        nq: system.nq(),
        nv: system.nv(),
        joints: system.coordinate_names(),
        actuators: system.mechanism().map(Mechanism::actuator_names),
        states: results,
    };
    let json = serde_json::to_string_pretty(&output)
        .map_err(|e| Failure::invalid(format!("error: cannot write JSON: {e}")))?;
    write_out(out, &json)
}

fn read_states(states: &Path) -> Result<Vec<State>, Failure> {
    let text = std::fs::read_to_string(states).map_err(|e| {
        Failure::invalid(format!(
            "{}: error: cannot read the states file: {e}",
            states.display()
        ))
    })?;
    serde_json::from_str(&text).map_err(|e| {
        Failure::invalid(format!(
            "{}:{}:{}: error: {e}\n  = hint: the states file is a JSON array of objects {{\"q\": [..], \"qd\": [..], \"qdd\": [..], \"tau\": [..]}}",
            states.display(),
            e.line(),
            e.column()
        ))
    })
}

/// The options a system cannot answer, with the reason: the robot-only ones for a
/// mechanism, the state model for a robot without drives.
fn refuse_what_the_system_lacks(system: &System, options: &EvalOptions) -> Result<(), String> {
    if let Some(robot) = system.robot().filter(|r| r.floating().is_some()) {
        let asked = [
            (options.wrenches, "--wrenches"),
            (options.derivatives, "--derivatives"),
            (options.state_model, "--state-model"),
        ];
        if let Some((_, flag)) = asked.iter().find(|(asked, _)| *asked) {
            return Err(format!(
                "{flag} is not available for a floating base yet; `{}` gets M, C, G, tau, qdd, the energies, the centre of mass, the centroidal momentum matrix and --frames",
                robot.name
            ));
        }
    }
    if let Some(robot) = system
        .robot()
        .filter(|r| options.wrenches && !r.mimics().is_empty())
    {
        return Err(format!(
            "--wrenches is not available with mimic joints yet (`{}` has {}): a wrench per moving joint does not fit the coordinates",
            robot.name,
            robot.mimics().join(", ")
        ));
    }
    if let System::Robot(robot) = system {
        let drives = robot
            .joints
            .iter()
            .any(|j| j.actuator.drive != Drive::Torque);
        if options.state_model && !drives {
            return Err(format!(
                "--state-model is for robots whose joints name drives (`actuator.dc_motor`, `actuator.hydraulic`); `{}` has none, so its state model is x' = (qd, forward_dynamics)",
                robot.name
            ));
        }
        return Ok(());
    }
    let robot_only = [
        (
            options.frames,
            "--frames",
            "a mechanism's platform pose is its coordinates, and `actuation_jacobian` its Jacobian",
        ),
        (
            options.wrenches,
            "--wrenches",
            "a mechanism's legs close loops that its generated module does not resolve into joint reactions",
        ),
        (
            options.derivatives,
            "--derivatives",
            "a mechanism's generated module has `inverse_dynamics_derivatives`, but eval has no independent reference for it to print",
        ),
        (
            options.state_model,
            "--state-model",
            "a mechanism's actuators have no drive models",
        ),
    ];
    match robot_only.iter().find(|(asked, ..)| *asked) {
        Some((_, flag, why)) => Err(format!("{flag} is for robots; {why}")),
        None => Ok(()),
    }
}

/// A state's arrays, zeros where the file leaves them out.
struct Filled {
    q: Vec<f64>,
    qd: Vec<f64>,
    qdd: Vec<f64>,
    /// The hydraulic joints' load pressures.
    p: Vec<f64>,
}

/// `q` of `nq` finite entries, `qd`, `qdd` and `tau` each of `n`, `p` of `pressures`;
/// zeros where absent.
fn checked(state: &State, (nq, n): (usize, usize), pressures: usize) -> Result<Filled, String> {
    for (name, v, len) in [
        ("q", Some(&state.q), nq),
        ("qd", state.qd.as_ref(), n),
        ("qdd", state.qdd.as_ref(), n),
        ("tau", state.tau.as_ref(), n),
        ("p", state.p.as_ref(), pressures),
    ] {
        if let Some(v) = v {
            if v.len() != len {
                let what = match (name, len) {
                    ("p", 1) => "hydraulic joint",
                    ("p", _) => "hydraulic joints",
                    ("q", _) if nq != n => {
                        "configuration entries (a floating base's 7, then the joints')"
                    }
                    (_, _) if nq != n => "rates (a floating base's 6, then the joints')",
                    _ => "coordinates",
                };
                return Err(format!(
                    "`{name}` has {} entries; the system has {len} {what}",
                    v.len()
                ));
            }
            if v.iter().any(|x| !x.is_finite()) {
                return Err(format!("`{name}` has a non-finite entry"));
            }
        }
    }
    let or_zeros = |v: &Option<Vec<f64>>, len: usize| v.clone().unwrap_or_else(|| vec![0.0; len]);
    Ok(Filled {
        q: state.q.clone(),
        qd: or_zeros(&state.qd, n),
        qdd: or_zeros(&state.qdd, n),
        p: or_zeros(&state.p, pressures),
    })
}

/// What computes the quantities: the reference interpreters, or the traced graphs.
// One value per command.
#[allow(clippy::large_enum_variant)]
enum Evaluator<'a> {
    Robot(&'a Robot),
    /// A floating-base robot's reference.
    Floating(&'a Robot),
    /// The mechanism's reference, and the same without its load (whose difference is
    /// `F_ext`, kept out of `G`).
    Mechanism(Reference, Reference),
    /// A robot with mimic joints: the reference of its uncoupled robot, mapped by the coupling.
    Coupled(reference::mimic::Coupled),
    /// The traced robot module and its frame names.
    Graph(Vec<Traced>, Vec<String>),
    /// A mechanism's graphs, with the runtime's least-norm actuator forces.
    MechanismGraph(Runtime),
}

impl<'a> Evaluator<'a> {
    fn new(system: &'a System, options: &EvalOptions) -> Result<Self, Failure> {
        // The derivatives whatever the robot's size, when they are asked for.
        let functions = if options.derivatives {
            Functions::All
        } else {
            Functions::Default
        };
        match (options.backend, system) {
            (Backend::Graph, System::Robot(r)) => Ok(Evaluator::Graph(
                system
                    .module(&functions, crate::generate::Parameters::Constant)
                    .expect("every function of the kind exists")
                    .0
                    .traced,
                r.frames.iter().map(|f| f.link.clone()).collect(),
            )),
            (Backend::Graph, System::Mechanism(m)) => {
                Ok(Evaluator::MechanismGraph(Runtime::new(m)))
            }
            (Backend::Reference, System::Robot(r)) if !r.mimics().is_empty() => {
                Ok(Evaluator::Coupled(reference::mimic::Coupled::new(r)))
            }
            (Backend::Reference, System::Robot(r)) if r.floating().is_some() => {
                Ok(Evaluator::Floating(r))
            }
            (Backend::Reference, System::Robot(r)) => Ok(Evaluator::Robot(r)),
            (Backend::Reference, System::Mechanism(m)) => {
                let unloaded = Mechanism {
                    load: None,
                    ..m.clone()
                };
                let close = |m: &Mechanism| {
                    Reference::new(m).map_err(|e| {
                        Failure::invalid(format!(
                            "error: the reference cannot close mechanism `{}` at its home pose: {e:?}",
                            m.name
                        ))
                    })
                };
                Ok(Evaluator::Mechanism(close(m)?, close(&unloaded)?))
            }
        }
    }

    /// Every frame of a robot at `(q, qd)`, by the evaluator's route.
    fn frames(&self, q: &[f64], qd: &[f64]) -> serde_json::Map<String, serde_json::Value> {
        let (names, outputs) = self.frame_outputs(q, qd);
        names
            .into_iter()
            .zip(outputs)
            .map(|(name, f)| (name, serde_json::to_value(f).expect("numbers serialise")))
            .collect()
    }

    /// Every frame's name and quantities at `(q, qd)`.
    fn frame_outputs(&self, q: &[f64], qd: &[f64]) -> (Vec<String>, Vec<FrameOutput>) {
        let rows = |flat: &[f64], n: usize| flat.chunks(n).map(<[f64]>::to_vec).collect();
        match self {
            Evaluator::Robot(robot) => (0..robot.frames.len())
                .map(|k| {
                    let (rotation, origin) = reference::frame_pose(robot, q, k);
                    let frame = FrameOutput {
                        rotation: rotation
                            .row_iter()
                            .map(|r| r.iter().copied().collect())
                            .collect(),
                        translation: origin.iter().copied().collect(),
                        jacobian: self::rows(&reference::frame_jacobian(robot, q, k)),
                        velocity: reference::frame_velocity(robot, q, qd, k)
                            .as_slice()
                            .to_vec(),
                        bias_acceleration: reference::frame_bias_acceleration(robot, q, qd, k)
                            .as_slice()
                            .to_vec(),
                    };
                    (robot.frames[k].link.clone(), frame)
                })
                .unzip(),
            Evaluator::Graph(traced, names) => (0..names.len())
                .map(|k| {
                    let call = |name: &str, args: &[&[f64]]| {
                        find(traced, name)
                            .call_case(k, args)
                            .expect("a robot's frame functions have no guards")
                    };
                    let pose = call("frame_pose", &[q]);
                    let frame = FrameOutput {
                        rotation: rows(&pose[..9], 3),
                        translation: pose[9..].to_vec(),
                        jacobian: rows(&call("frame_jacobian", &[q]), qd.len()),
                        velocity: call("frame_velocity", &[q, qd]),
                        bias_acceleration: call("frame_bias_acceleration", &[q, qd]),
                    };
                    (names[k].clone(), frame)
                })
                .unzip(),
            Evaluator::Floating(robot) => (0..robot.frames.len())
                .map(|k| {
                    use reference::floating as f;
                    let (rotation, origin) = f::frame_pose(robot, q, k);
                    let frame = FrameOutput {
                        rotation: rotation
                            .row_iter()
                            .map(|r| r.iter().copied().collect())
                            .collect(),
                        translation: origin.iter().copied().collect(),
                        jacobian: self::rows(&f::frame_jacobian(robot, q, k)),
                        velocity: f::frame_velocity(robot, q, qd, k).as_slice().to_vec(),
                        bias_acceleration: f::frame_bias_acceleration(robot, q, qd, k)
                            .as_slice()
                            .to_vec(),
                    };
                    (robot.frames[k].link.clone(), frame)
                })
                .unzip(),
            Evaluator::Coupled(c) => {
                let uncoupled = match c.robot.floating() {
                    Some(_) => Evaluator::Floating(&c.robot),
                    None => Evaluator::Robot(&c.robot),
                };
                let (names, mut outputs) = uncoupled.frame_outputs(&c.positions(q), &c.rates(qd));
                for f in &mut outputs {
                    let j = DMatrix::from_fn(6, f.jacobian[0].len(), |r, k| f.jacobian[r][k]);
                    f.jacobian = self::rows(&c.columns(&j));
                }
                (names, outputs)
            }
            Evaluator::Mechanism(..) | Evaluator::MechanismGraph(_) => Default::default(),
        }
    }

    /// A robot's joint reaction wrenches at one state, by the evaluator's route: the
    /// reference's world-frame Newton-Euler sums, or the traced graph.
    fn wrenches(&self, q: &[f64], qd: &[f64], qdd: &[f64]) -> Matrix {
        match self {
            Evaluator::Robot(robot) => reference::joint_wrenches(robot, q, qd, qdd)
                .iter()
                .map(|w| w.to_vec())
                .collect(),
            Evaluator::Graph(traced, _) => find(traced, "joint_wrenches")
                .call(&[q, qd, qdd])
                .expect("a robot's functions have no guards")
                .chunks(6)
                .map(<[f64]>::to_vec)
                .collect(),
            Evaluator::Mechanism(..)
            | Evaluator::MechanismGraph(_)
            | Evaluator::Floating(_)
            | Evaluator::Coupled(_) => {
                unreachable!("eval refuses --wrenches for mechanisms, floating bases and mimics")
            }
        }
    }

    /// A robot's drive state model at `x = (q, qd, p)`, by the evaluator's route: the
    /// reference's state derivative at `u = 0` and at each unit input (it is affine in `u`),
    /// or the traced `state_drift` and `state_input_matrix`.
    fn state_model(&self, x: Vec<f64>) -> Result<StateModelOutput, String> {
        let (a, b) = match self {
            Evaluator::Robot(robot) => {
                let n = robot.dof();
                let at = |u: &[f64]| {
                    reference::state_derivative(robot, &x, u).map_err(|e| e.to_string())
                };
                let drift = at(&vec![0.0; n])?;
                let mut b = DMatrix::zeros(x.len(), n);
                for k in 0..n {
                    let mut u = vec![0.0; n];
                    u[k] = 1.0;
                    b.set_column(k, &(at(&u)? - &drift));
                }
                (drift.as_slice().to_vec(), rows(&b))
            }
            Evaluator::Graph(traced, _) => {
                let call = |name: &str| {
                    find(traced, name)
                        .call(&[&x])
                        .expect("a robot's functions have no guards")
                };
                let b = call("state_input_matrix");
                let inputs = b.len() / x.len();
                let b = b.chunks(inputs).map(<[f64]>::to_vec).collect();
                (call("state_drift"), b)
            }
            Evaluator::Mechanism(..)
            | Evaluator::MechanismGraph(_)
            | Evaluator::Floating(_)
            | Evaluator::Coupled(_) => {
                unreachable!("eval refuses --state-model for mechanisms, floating bases and mimics")
            }
        };
        Ok(StateModelOutput { x, a, b })
    }

    /// A robot's derivatives of the dynamics at one state, by the evaluator's route: dual
    /// numbers through the reference, or the traced functions.
    fn derivatives(
        &self,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        tau: Option<&[f64]>,
    ) -> Result<DerivativesOutput, String> {
        let n = q.len();
        let split = |flat: Vec<f64>| -> Vec<Matrix> {
            flat.chunks(n * n)
                .map(|m| m.chunks(n).map(<[f64]>::to_vec).collect())
                .collect()
        };
        let (id, fd): (Vec<Matrix>, Option<Vec<Matrix>>) = match self {
            Evaluator::Robot(robot) => {
                let (dq, dqd) = reference::inverse_dynamics_derivatives(robot, q, qd, qdd);
                let fd = tau
                    .map(|tau| {
                        reference::forward_dynamics_derivatives(robot, q, qd, tau)
                            .map(|(a, b, c)| vec![rows(&a), rows(&b), rows(&c)])
                            .map_err(|e| e.to_string())
                    })
                    .transpose()?;
                (vec![rows(&dq), rows(&dqd)], fd)
            }
            Evaluator::Coupled(c) => {
                let (dq, dqd) = c.inverse_dynamics_derivatives(q, qd, qdd);
                let fd = tau
                    .map(|tau| {
                        c.forward_dynamics_derivatives(q, qd, tau)
                            .map(|(a, b, c)| vec![rows(&a), rows(&b), rows(&c)])
                            .map_err(|e| e.to_string())
                    })
                    .transpose()?;
                (vec![rows(&dq), rows(&dqd)], fd)
            }
            Evaluator::Graph(traced, _) => {
                let call = |name: &str, args: &[&[f64]]| {
                    find(traced, name)
                        .call(args)
                        .expect("a robot's derivatives have no guards")
                };
                let id = split(call("inverse_dynamics_derivatives", &[q, qd, qdd]));
                let fd = tau.map(|tau| split(call("forward_dynamics_derivatives", &[q, qd, tau])));
                (id, fd)
            }
            Evaluator::Mechanism(..) | Evaluator::MechanismGraph(_) | Evaluator::Floating(_) => {
                unreachable!("eval refuses --derivatives for mechanisms and floating bases")
            }
        };
        let mut id = id.into_iter();
        let mut fd = fd.map(Vec::into_iter);
        let mut next_fd = || fd.as_mut().and_then(Iterator::next);
        Ok(DerivativesOutput {
            dtau_dq: id.next().expect("two matrices"),
            dtau_dqd: id.next().expect("two matrices"),
            dqdd_dq: next_fd(),
            dqdd_dqd: next_fd(),
            minv: next_fd(),
        })
    }

    /// Every quantity at one state.
    fn state(
        &self,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        tau: Option<&[f64]>,
    ) -> Result<StateOutput, String> {
        match self {
            Evaluator::Robot(robot) => robot_reference(robot, q, qd, qdd, tau),
            Evaluator::Floating(robot) => Ok(floating_reference(robot, q, qd, qdd, tau)?),
            Evaluator::Coupled(c) => coupled_reference(c, q, qd, qdd, tau),
            Evaluator::Mechanism(loaded, unloaded) => {
                mechanism_reference(loaded, unloaded, q, qd, qdd, tau)
            }
            Evaluator::Graph(traced, _) => graph(traced, None, q, qd, qdd, tau),
            Evaluator::MechanismGraph(rt) => graph(rt.traced(), Some(rt), q, qd, qdd, tau),
        }
    }
}

fn robot_reference(
    robot: &Robot,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
    tau: Option<&[f64]>,
) -> Result<StateOutput, String> {
    let qdd_out = match tau {
        Some(t) => Some(
            reference::forward_dynamics(robot, q, qd, t)
                .map_err(|e| e.to_string())?
                .iter()
                .copied()
                .collect(),
        ),
        None => None,
    };
    Ok(StateOutput {
        m: rows(&reference::mass_matrix(robot, q)),
        c: rows(&reference::coriolis_matrix(robot, q, qd)),
        g: reference::gravity(robot, q).iter().copied().collect(),
        tau: reference::inverse_dynamics(robot, q, qd, qdd)
            .iter()
            .copied()
            .collect(),
        qdd: qdd_out,
        kinetic_energy: reference::kinetic_energy(robot, q, qd),
        potential_energy: reference::potential_energy(robot, q),
        center_of_mass: None,
        centroidal_momentum_matrix: None,
        actuator_forces: None,
        frames: None,
        derivatives: None,
        wrenches: None,
        state_model: None,
    })
}

/// A robot with mimic joints by the reference of its uncoupled robot, mapped.
fn coupled_reference(
    c: &reference::mimic::Coupled,
    q: &[f64],
    v: &[f64],
    a: &[f64],
    tau: Option<&[f64]>,
) -> Result<StateOutput, String> {
    let to_vec = |v: DVector<f64>| v.as_slice().to_vec();
    let qdd = tau
        .map(|t| c.forward_dynamics(q, v, t).map_err(|e| e.to_string()))
        .transpose()?;
    let floating = c.robot.floating().is_some();
    let qf = c.positions(q);
    let centroidal = || {
        let ag = reference::floating::centroidal_momentum_matrix(&c.robot, &qf);
        rows(&c.columns(&ag))
    };
    Ok(StateOutput {
        m: rows(&c.mass_matrix(q)),
        c: rows(&c.coriolis_matrix(q, v)),
        g: to_vec(c.gravity(q)),
        tau: to_vec(c.inverse_dynamics(q, v, a)),
        qdd: qdd.map(to_vec),
        kinetic_energy: c.kinetic_energy(q, v),
        potential_energy: c.potential_energy(q),
        center_of_mass: floating.then(|| {
            let com = reference::floating::center_of_mass(&c.robot, &qf);
            com.as_slice().to_vec()
        }),
        centroidal_momentum_matrix: floating.then(centroidal),
        actuator_forces: None,
        frames: None,
        derivatives: None,
        wrenches: None,
        state_model: None,
    })
}

fn floating_reference(
    robot: &Robot,
    q: &[f64],
    v: &[f64],
    a: &[f64],
    tau: Option<&[f64]>,
) -> Result<StateOutput, String> {
    use reference::floating as f;
    let to_vec = |v: DVector<f64>| v.as_slice().to_vec();
    let qdd = tau
        .map(|t| f::forward_dynamics(robot, q, v, t).map_err(|e| e.to_string()))
        .transpose()?;
    Ok(StateOutput {
        m: rows(&f::mass_matrix(robot, q)),
        c: rows(&f::coriolis_matrix(robot, q, v)),
        g: to_vec(f::gravity(robot, q)),
        tau: to_vec(f::inverse_dynamics(robot, q, v, a)),
        qdd: qdd.map(to_vec),
        kinetic_energy: f::kinetic_energy(robot, q, v),
        potential_energy: f::potential_energy(robot, q),
        center_of_mass: Some(f::center_of_mass(robot, q).as_slice().to_vec()),
        centroidal_momentum_matrix: Some(rows(&f::centroidal_momentum_matrix(robot, q))),
        actuator_forces: None,
        frames: None,
        derivatives: None,
        wrenches: None,
        state_model: None,
    })
}

/// Step of the central differences of M that give a mechanism's reference C.
const C_STEP: f64 = 1e-6;

/// A mechanism by its reference: generalised forces by d'Alembert body by body, M column by
/// column from unit accelerations, C as Christoffel symbols of central differences of M.
fn mechanism_reference(
    loaded: &Reference,
    unloaded: &Reference,
    x: &[f64],
    xd: &[f64],
    xdd: &[f64],
    tau: Option<&[f64]>,
) -> Result<StateOutput, String> {
    let n = x.len();
    let zeros = vec![0.0; n];
    let fault = |e| format!("the pose has no solution ({e:?})");
    let generalized = |r: &Reference, x: &[f64], xd: &[f64], xdd: &[f64]| {
        r.state(x, xd, xdd).map(|s| s.generalized).map_err(fault)
    };
    let mass = |x: &[f64]| -> Result<DMatrix<f64>, String> {
        let rest = generalized(unloaded, x, &zeros, &zeros)?;
        let mut m = DMatrix::zeros(n, n);
        for k in 0..n {
            let mut e = zeros.clone();
            e[k] = 1.0;
            m.set_column(k, &(generalized(unloaded, x, &zeros, &e)? - &rest));
        }
        Ok(m)
    };
    let m = mass(x)?;
    let dm: Vec<DMatrix<f64>> = (0..n)
        .map(|k| {
            let (mut plus, mut minus) = (x.to_vec(), x.to_vec());
            plus[k] += C_STEP;
            minus[k] -= C_STEP;
            Ok((mass(&plus)? - mass(&minus)?) / (2.0 * C_STEP))
        })
        .collect::<Result<_, String>>()?;
    let c = DMatrix::from_fn(n, n, |i, j| {
        (0..n)
            .map(|k| 0.5 * (dm[k][(i, j)] + dm[j][(i, k)] - dm[i][(j, k)]) * xd[k])
            .sum()
    });
    let state = loaded.state(x, xd, xdd).map_err(fault)?;
    let g = generalized(unloaded, x, &zeros, &zeros)?;
    let j = &state.jacobian;
    let force_map = |tau: &DVector<f64>| {
        (j.transpose() * j)
            .cholesky()
            .map(|c| j * c.solve(tau))
            .ok_or_else(|| "the actuation Jacobian loses rank here".to_string())
    };
    let qdd = match tau {
        Some(t) => {
            let bias = generalized(loaded, x, xd, &zeros)?;
            let rhs = DVector::from_column_slice(t) - bias;
            let solved = m
                .clone()
                .cholesky()
                .ok_or("the mass matrix is not positive definite here")?
                .solve(&rhs);
            Some(solved.as_slice().to_vec())
        }
        None => None,
    };
    Ok(StateOutput {
        m: rows(&m),
        c: rows(&c),
        g: g.as_slice().to_vec(),
        tau: state.generalized.as_slice().to_vec(),
        qdd,
        kinetic_energy: state.kinetic,
        potential_energy: state.potential,
        center_of_mass: None,
        centroidal_momentum_matrix: None,
        actuator_forces: Some(force_map(&state.generalized)?.as_slice().to_vec()),
        frames: None,
        derivatives: None,
        wrenches: None,
        state_model: None,
    })
}

/// The traced graphs, as the generated code computes them (guards included).
fn graph(
    traced: &[Traced],
    runtime: Option<&Runtime>,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
    tau: Option<&[f64]>,
) -> Result<StateOutput, String> {
    let n = qd.len();
    let floating = q.len() != n;
    let run = |name: &str, third: &[f64]| {
        let t = find(traced, name);
        t.call(&[q, qd, third][..t.args.len()])
            .map_err(|e| format!("`{name}` refuses the pose: {e}"))
    };
    let rows = |flat: Vec<f64>| flat.chunks(n).map(<[f64]>::to_vec).collect();
    let qdd_out = match (tau, runtime) {
        (Some(t), Some(rt)) => {
            let f = rt
                .actuator_forces(q, t)
                .map_err(|e| format!("the pose has no actuator forces: {e}"))?;
            Some(run("forward_dynamics", &f)?)
        }
        (Some(t), None) => Some(run("forward_dynamics", t)?),
        (None, _) => None,
    };
    Ok(StateOutput {
        m: rows(run("mass_matrix", qdd)?),
        c: rows(run("coriolis_matrix", qdd)?),
        g: run("gravity", qdd)?,
        tau: run("inverse_dynamics", qdd)?,
        qdd: qdd_out,
        kinetic_energy: run("kinetic_energy", qdd)?[0],
        potential_energy: run("potential_energy", qdd)?[0],
        center_of_mass: floating.then(|| run("center_of_mass", qdd)).transpose()?,
        centroidal_momentum_matrix: floating
            .then(|| run("centroidal_momentum_matrix", qdd).map(rows))
            .transpose()?,
        actuator_forces: match runtime {
            Some(_) => Some(run("actuator_forces", qdd)?),
            None => None,
        },
        frames: None,
        derivatives: None,
        wrenches: None,
        state_model: None,
    })
}

fn rows(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    m.row_iter().map(|r| r.iter().copied().collect()).collect()
}
