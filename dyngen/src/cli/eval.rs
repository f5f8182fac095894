//! `dyngen eval`: the dynamics at given states, as JSON.

use super::{Failure, write_out};
use crate::generate::Traced;
use crate::load::load_path;
use crate::model::Robot;
use crate::reference;
use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};
use std::io::Write;
use std::path::Path;

/// One input state; `qd` and `qdd` default to zeros.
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
}

#[derive(Debug, Serialize)]
pub struct Output {
    pub dof: usize,
    pub joints: Vec<String>,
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
    friction: bool,
    backend: Backend,
    out: &mut dyn Write,
) -> Result<(), Failure> {
    let loaded = load_path(path)?;
    if !loaded.warnings.is_empty() {
        eprintln!("{}", loaded.warnings);
    }
    let mut robot = loaded.robot;
    if !friction {
        for joint in &mut robot.joints {
            joint.actuator.viscous = 0.0;
            joint.actuator.coulomb = 0.0;
        }
    }
    let text = std::fs::read_to_string(states).map_err(|e| {
        Failure::invalid(format!(
            "{}: error: cannot read the states file: {e}",
            states.display()
        ))
    })?;
    let parsed: Vec<State> = serde_json::from_str(&text).map_err(|e| {
        Failure::invalid(format!(
            "{}:{}:{}: error: {e}\n  = hint: the states file is a JSON array of objects {{\"q\": [..], \"qd\": [..], \"qdd\": [..], \"tau\": [..]}}",
            states.display(),
            e.line(),
            e.column()
        ))
    })?;
    let graphs = match backend {
        Backend::Graph => Some(crate::generate::trace(&robot)),
        Backend::Reference => None,
    };
    let mut results = Vec::with_capacity(parsed.len());
    for (index, state) in parsed.iter().enumerate() {
        let result = evaluate(&robot, state, graphs.as_deref()).map_err(|message| {
            Failure::invalid(format!(
                "{}: error: state {index}: {message}",
                states.display()
            ))
        })?;
        results.push(result);
    }
    let output = Output {
        dof: robot.dof(),
        joints: robot.joint_names().iter().map(|s| s.to_string()).collect(),
        states: results,
    };
    let json = serde_json::to_string_pretty(&output)
        .map_err(|e| Failure::invalid(format!("error: cannot write JSON: {e}")))?;
    write_out(out, &json)
}

/// All quantities at one state, from the reference interpreter or from traced graphs.
pub fn evaluate(
    robot: &Robot,
    state: &State,
    graphs: Option<&[Traced]>,
) -> Result<StateOutput, String> {
    let n = robot.dof();
    let zeros = vec![0.0; n];
    let q = &state.q;
    let qd = state.qd.as_ref().unwrap_or(&zeros);
    let qdd = state.qdd.as_ref().unwrap_or(&zeros);
    for (name, v) in [
        ("q", Some(q)),
        ("qd", Some(qd)),
        ("qdd", Some(qdd)),
        ("tau", state.tau.as_ref()),
    ] {
        if let Some(v) = v {
            if v.len() != n {
                return Err(format!(
                    "`{name}` has {} entries; the robot has {n} joints",
                    v.len()
                ));
            }
            if v.iter().any(|x| !x.is_finite()) {
                return Err(format!("`{name}` has a non-finite entry"));
            }
        }
    }
    let tau_in = state.tau.as_ref().unwrap_or(&zeros);
    if let Some(graphs) = graphs {
        let run = |name: &str| {
            graphs
                .iter()
                .find(|t| t.name == name)
                .map(|t| t.eval(q, qd, qdd, tau_in))
                .unwrap_or_default()
        };
        let rows = |flat: Vec<f64>| flat.chunks(n).map(<[f64]>::to_vec).collect();
        return Ok(StateOutput {
            m: rows(run("mass_matrix")),
            c: rows(run("coriolis_matrix")),
            g: run("gravity"),
            tau: run("inverse_dynamics"),
            qdd: state.tau.as_ref().map(|_| run("forward_dynamics")),
            kinetic_energy: run("kinetic_energy")[0],
            potential_energy: run("potential_energy")[0],
        });
    }
    let m = reference::mass_matrix(robot, q);
    let qdd_out = match &state.tau {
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
        m: rows(&m),
        c: rows(&reference::coriolis_matrix(robot, q, qd)),
        g: reference::gravity(robot, q).iter().copied().collect(),
        tau: reference::inverse_dynamics(robot, q, qd, qdd)
            .iter()
            .copied()
            .collect(),
        qdd: qdd_out,
        kinetic_energy: reference::kinetic_energy(robot, q, qd),
        potential_energy: reference::potential_energy(robot, q),
    })
}

fn rows(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    m.row_iter().map(|r| r.iter().copied().collect()).collect()
}
