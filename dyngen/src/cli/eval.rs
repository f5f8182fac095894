//! `dyngen eval`: the dynamics at given states, as JSON.

use super::{Failure, write_out};
use crate::load::load_path;
use crate::model::Robot;
use crate::reference;
use nalgebra::{DMatrix, DVector};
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

pub fn eval(
    path: &Path,
    states: &Path,
    friction: bool,
    out: &mut dyn Write,
) -> Result<(), Failure> {
    let loaded = load_path(path)?;
    if !loaded.warnings.is_empty() {
        eprintln!("{}", loaded.warnings);
    }
    let robot = loaded.robot;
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
    let mut results = Vec::with_capacity(parsed.len());
    for (index, state) in parsed.iter().enumerate() {
        let result = evaluate(&robot, state, friction).map_err(|message| {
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

/// All quantities at one state, from the reference interpreter.
pub fn evaluate(robot: &Robot, state: &State, friction: bool) -> Result<StateOutput, String> {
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
    let m = reference::mass_matrix(robot, q);
    let c = reference::coriolis_matrix(robot, q, qd);
    let g = reference::gravity(robot, q);
    let f = if friction {
        reference::friction(robot, qd)
    } else {
        DVector::zeros(n)
    };
    let qd_v = DVector::from_column_slice(qd);
    let tau = &m * DVector::from_column_slice(qdd) + &c * &qd_v + &g + &f;
    let qdd_out = match &state.tau {
        Some(t) => {
            let rhs = DVector::from_column_slice(t) - &c * &qd_v - &g - &f;
            let chol = m
                .clone()
                .cholesky()
                .ok_or_else(|| reference::SingularMassMatrix.to_string())?;
            Some(chol.solve(&rhs).iter().copied().collect())
        }
        None => None,
    };
    Ok(StateOutput {
        m: rows(&m),
        c: rows(&c),
        g: g.iter().copied().collect(),
        tau: tau.iter().copied().collect(),
        qdd: qdd_out,
        kinetic_energy: 0.5 * qd_v.dot(&(&m * &qd_v)),
        potential_energy: reference::potential_energy(robot, q),
    })
}

fn rows(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    m.row_iter().map(|r| r.iter().copied().collect()).collect()
}
