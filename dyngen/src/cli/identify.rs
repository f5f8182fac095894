//! `dyngen identify ROBOT DATA.csv [--validate HELDOUT.csv] [--json] [-o FILE] [--cutoff HZ]`:
//! the base parameters from measured torques ([`crate::identify`]), their standard
//! deviations, the condition number, residuals per joint, held-out validation, and standard
//! parameters that reproduce them with a physical-consistency check.

use super::{Failure, load, units, write_out};
use crate::algo::prepare::Model;
use crate::identify::{self, Data, Estimate, Standard};
use serde::Serialize;
use std::fmt::Write as _;
use std::io::Write;
use std::path::{Path, PathBuf};

pub struct IdentifyOptions {
    pub load: crate::LoadOptions,
    pub data: PathBuf,
    pub validate: Option<PathBuf>,
    pub json: bool,
    pub output: Option<PathBuf>,
    pub cutoff: f64,
}

#[derive(Serialize)]
struct Parameter<'a> {
    name: &'a str,
    value: f64,
    std: f64,
}

#[derive(Serialize)]
struct Named<'a> {
    name: &'a str,
    value: f64,
}

/// What `--json` prints.
#[derive(Serialize)]
struct Report<'a> {
    robot: &'a str,
    joints: Vec<&'a str>,
    samples: usize,
    base_parameters: Vec<Parameter<'a>>,
    condition_number: f64,
    train_rms: &'a [f64],
    nominal_train_rms: &'a [f64],
    #[serde(skip_serializing_if = "Option::is_none")]
    validation_rms: Option<&'a [f64]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    nominal_validation_rms: Option<&'a [f64]>,
    physically_consistent: bool,
    consistency_problems: &'a [String],
}

/// What `-o` writes: the identified base parameters and standard parameters that give them,
/// in `PARAM_NAMES` order (the `params` of `--parameters runtime` code).
#[derive(Serialize)]
struct Identified<'a> {
    robot: &'a str,
    base_parameters: Vec<Parameter<'a>>,
    parameters: Vec<Named<'a>>,
    physically_consistent: bool,
    consistency_problems: &'a [String],
}

fn read(path: &Path, model: &Model, names: &[&str], cutoff: f64) -> Result<Data, Failure> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| Failure::invalid(format!("{}: error: cannot read: {e}", path.display())))?;
    let data = identify::read_csv(path, &text, names, cutoff)
        .map_err(|e| Failure::invalid(e.to_string()))?;
    if data.is_empty() {
        return Err(Failure::invalid(format!(
            "{}: error: no samples after the header",
            path.display()
        )));
    }
    debug_assert_eq!(data.q[0].len(), model.dof());
    Ok(data)
}

pub fn identify(
    path: &Path,
    options: &IdentifyOptions,
    out: &mut dyn Write,
) -> Result<(), Failure> {
    let system = load(path, &options.load)?;
    super::fixed_base_only(&system, path, "identify")?;
    let Some(robot) = system.robot() else {
        return Err(Failure::invalid(format!(
            "{}: error: identify works on a serial robot; `{}` is a parallel mechanism",
            path.display(),
            system.name()
        )));
    };
    let model = Model::new(robot);
    let names = robot.joint_names();
    let data = read(&options.data, &model, &names, options.cutoff)?;
    let estimate = identify::identify(&model, &data)
        .map_err(|e| Failure::invalid(format!("{}: {e}", options.data.display())))?;
    let nominal = &model.base().values;
    let nominal_train = identify::rms(&model, nominal, &data);
    let validation = match &options.validate {
        Some(p) => {
            let held = read(p, &model, &names, options.cutoff)?;
            Some((
                identify::rms(&model, &estimate.values, &held),
                identify::rms(&model, nominal, &held),
            ))
        }
        None => None,
    };
    let standard = identify::standard_parameters(&model, &estimate.values);
    if let Some(file) = &options.output {
        let identified = Identified {
            robot: &robot.name,
            base_parameters: base_parameters(&estimate),
            parameters: (model.parameters.iter().zip(&standard.values))
                .map(|(p, &value)| Named {
                    name: &p.name,
                    value,
                })
                .collect(),
            physically_consistent: standard.problems.is_empty(),
            consistency_problems: &standard.problems,
        };
        let text = serde_json::to_string_pretty(&identified).expect("numbers serialise");
        std::fs::write(file, text + "\n").map_err(|e| {
            Failure::invalid(format!("{}: error: cannot write: {e}", file.display()))
        })?;
    }
    if options.json {
        let report = Report {
            robot: &robot.name,
            joints: names.clone(),
            samples: estimate.samples,
            base_parameters: base_parameters(&estimate),
            condition_number: estimate.condition_number,
            train_rms: &estimate.train_rms,
            nominal_train_rms: &nominal_train,
            validation_rms: validation.as_ref().map(|v| &v.0[..]),
            nominal_validation_rms: validation.as_ref().map(|v| &v.1[..]),
            physically_consistent: standard.problems.is_empty(),
            consistency_problems: &standard.problems,
        };
        let text = serde_json::to_string_pretty(&report).expect("numbers serialise");
        return write_out(out, &text);
    }
    write_out(
        out,
        &table(
            robot,
            &model,
            &estimate,
            &data,
            &nominal_train,
            validation.as_ref(),
            &standard,
        ),
    )
}

fn base_parameters(e: &Estimate) -> Vec<Parameter<'_>> {
    (0..e.values.len())
        .map(|k| Parameter {
            name: &e.names[k],
            value: e.values[k],
            std: e.std[k],
        })
        .collect()
}

/// The human-readable report.
fn table(
    robot: &crate::Robot,
    model: &Model,
    e: &Estimate,
    data: &Data,
    nominal_train: &[f64],
    validation: Option<&(Vec<f64>, Vec<f64>)>,
    standard: &Standard,
) -> String {
    let mut s = String::new();
    let derived = if data.derived {
        " (rates derived from low-passed positions)"
    } else {
        ""
    };
    let _ = writeln!(
        s,
        "robot `{}`: {} base parameters from {} samples{derived}; condition number {:.1}",
        robot.name,
        e.values.len(),
        e.samples,
        e.condition_number
    );
    let width = e.names.iter().map(|n| n.len().min(60)).max().unwrap_or(4);
    let _ = writeln!(
        s,
        "\n  {:<width$}  {:<9}  {:>14}  {:>12}  {:>8}",
        "base parameter", "unit", "value", "std", "std %"
    );
    // Relative to a value that is round-off of zero, a deviation says nothing.
    let largest = e.values.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let rows = e.names.iter().zip(&e.values).zip(&e.std);
    for (((name, &value), &std), &column) in rows.zip(&model.base().columns) {
        let relative = if value.abs() > 1e-9 * largest {
            format!("{:.2}", 100.0 * std / value.abs())
        } else {
            "-".to_owned()
        };
        let _ = writeln!(
            s,
            "  {name:<width$}  {:<9}  {value:>14.6e}  {std:>12.4e}  {relative:>8}",
            units::parameter(model, column),
        );
    }
    let _ = writeln!(
        s,
        "\n  effort RMS error per joint (identified | description)"
    );
    let motions = units::joints(robot);
    for (j, joint) in robot.joints.iter().enumerate() {
        let _ = write!(
            s,
            "  {:<24} {:<4} train {:>11.4e} | {:>11.4e}",
            joint.name,
            motions[j].effort(),
            e.train_rms[j],
            nominal_train[j]
        );
        if let Some((ours, nominal)) = validation {
            let _ = write!(s, "   held out {:>11.4e} | {:>11.4e}", ours[j], nominal[j]);
        }
        s.push('\n');
    }
    if standard.problems.is_empty() {
        s.push_str("\n  physically consistent: the least change of the description's standard parameters that gives these base parameters has no negative mass and valid inertias\n");
    } else {
        s.push_str("\n  not shown physically consistent: the least change of the description's standard parameters that gives these base parameters has\n");
        for p in &standard.problems {
            let _ = writeln!(s, "    {p}");
        }
        s.push_str(
            "  (another consistent set may exist; more and richer data narrow the estimate)\n",
        );
    }
    s
}
