//! Trajectory files: TOML read with the description front end's table reader, so a bad
//! file gets the same located errors (`PATH:LINE:COL: error: WHAT` and a hint).

use super::{Law, Trajectory};
use crate::describe::reader::{TableReader, Value, array_of, parse_toml, read_number, wrong_type};
use crate::describe::units::Dimension;
use crate::diag::{Reporter, SourceFile, Span, closest_name};
use crate::limits;
use crate::load::{LoadError, read_file};
use crate::model::{JointKind, Robot};
use crate::system::System;
use ::toml::de::DeValue;
use std::path::Path;

/// Why a trajectory file could not be read: the same shape as a description's errors.
pub type TrajectoryError = LoadError;

/// Most samples an analysis may ask for (a 1 kHz hour is 3.6e6).
pub const MAX_SAMPLES: f64 = 1e9;

const LAWS: &str = "constant, cubic, quintic, cycloidal, sinusoid, fourier, steps";

/// What a trajectory moves: a robot's joints (`[[joint]]` tables) or a mechanism's platform
/// coordinates (`[[coordinate]]` tables).
pub struct Target {
    /// "robot `puma560`", for messages.
    pub owner: String,
    /// `joint` or `coordinate`.
    pub key: &'static str,
    pub names: Vec<String>,
    /// Revolute (rad, deg) or prismatic (m, mm); `None` accepts either unit family.
    pub kinds: Vec<Option<JointKind>>,
}

impl Target {
    pub fn robot(robot: &Robot) -> Target {
        Target {
            owner: format!("robot `{}`", robot.name),
            key: "joint",
            names: robot.joints.iter().map(|j| j.name.clone()).collect(),
            kinds: robot.joints.iter().map(|j| Some(j.kind)).collect(),
        }
    }

    /// A robot's joints or a mechanism's platform coordinates.
    pub fn of(system: &System) -> Target {
        match system {
            System::Robot(robot) => Target::robot(robot),
            System::Mechanism(mech) => Target {
                owner: format!("mechanism `{}`", mech.name),
                key: "coordinate",
                names: mech.coordinates.clone(),
                kinds: mech.coordinate_kinds(),
            },
        }
    }
}

/// Reads a trajectory file for `robot`.
pub fn load_path(path: &Path, robot: &Robot) -> Result<Trajectory, TrajectoryError> {
    let text = read_file(path)?;
    parse_str(path, &text, robot)
}

/// Reads a trajectory file for a robot or mechanism.
pub fn load_for(path: &Path, target: &Target) -> Result<Trajectory, TrajectoryError> {
    let text = read_file(path)?;
    parse_for(path, &text, target)
}

/// Parses trajectory text for `robot`; `path` names it in messages.
pub fn parse_str(path: &Path, text: &str, robot: &Robot) -> Result<Trajectory, TrajectoryError> {
    parse_for(path, text, &Target::robot(robot))
}

/// Parses trajectory text for a robot or mechanism.
pub fn parse_for(path: &Path, text: &str, robot: &Target) -> Result<Trajectory, TrajectoryError> {
    let file = SourceFile::new(path, text);
    let mut r = Reporter::new(file.clone());
    let Some(root) = parse_toml(text, &mut r, "see docs/FORMAT.md, \"Trajectories\"") else {
        return Err(LoadError::Invalid(r.finish()));
    };
    let mut doc = TableReader::new(root.get_ref(), root.span(), "the top level");
    let trajectory = read(&mut doc, robot, &mut r);
    doc.finish(&mut r);
    let diagnostics = r.finish();
    match trajectory {
        Some(t) if !diagnostics.has_errors() => Ok(t),
        _ => Err(LoadError::Invalid(diagnostics)),
    }
}

fn read(doc: &mut TableReader<'_, '_>, robot: &Target, r: &mut Reporter) -> Option<Trajectory> {
    let (mut duration, mut sample_rate) = (None, None);
    if let Some(mut t) = doc.optional_table("trajectory", r) {
        duration = t.optional_number("duration", Dimension::Ratio, r);
        sample_rate = t.optional_number("sample_rate", Dimension::Ratio, r);
        t.finish(r);
    }
    let names: Vec<&str> = robot.names.iter().map(String::as_str).collect();
    let dof = names.len();
    let key = robot.key;
    let mut laws: Vec<Option<Law>> = vec![None; dof];
    let mut seen: Vec<Option<Span>> = vec![None; dof];
    // Names a misspelt one stands for: their missing law is that error's, not a warning.
    let mut meant: Vec<&str> = Vec::new();
    for mut t in doc.array_of_tables(key, r) {
        let name = t.string("name", r);
        let kind = name
            .as_ref()
            .and_then(|n| names.iter().position(|m| *m == n.value))
            .and_then(|i| robot.kinds[i]);
        let law = read_law(&mut t, kind, r);
        t.finish(r);
        let Some(name) = name else { continue };
        let Some(i) = names.iter().position(|n| *n == name.value) else {
            let d = r.error(
                name.span.clone(),
                format!("{} has no {key} {:?}", robot.owner, name.value),
            );
            match closest_name(&name.value, &names) {
                Some(near) => {
                    d.with_hint(format!("did you mean {near:?}?"));
                    meant.push(near);
                }
                None => {
                    d.with_hint(format!("its {key}s are {}", names.join(", ")));
                }
            };
            continue;
        };
        if let Some(first) = &seen[i] {
            let (line, col) = r.file().line_col(first.start);
            r.error(
                name.span.clone(),
                format!("{key} {:?} is given a second law", name.value),
            )
            .with_hint(format!(
                "the first is at line {line}, column {col}; keep one"
            ));
            continue;
        }
        seen[i] = Some(name.span.clone());
        laws[i] = law;
    }
    for (i, law) in laws.iter_mut().enumerate() {
        if law.is_none() && seen[i].is_none() && !meant.contains(&names[i]) {
            r.warning(
                doc.span.start..doc.span.start,
                format!("{key} {:?} has no law: it is held at 0", names[i]),
            )
            .with_hint(format!(
                "add [[{key}]] name = {:?} law = \"constant\" value = ... to hold it elsewhere",
                names[i]
            ));
            *law = Some(Law::Constant(0.0));
        }
    }
    let laws: Vec<Law> = laws.into_iter().collect::<Option<_>>()?;
    let end = laws.iter().fold(0.0f64, |m, l| m.max(l.end()));
    let duration = match duration {
        Some(d) => positive(&d, "duration", r),
        None if end > 0.0 => end,
        None => {
            r.error(
                doc.span.start..doc.span.start,
                "the trajectory never moves and gives no duration",
            )
            .with_hint("add [trajectory] duration = ... (seconds)");
            1.0
        }
    };
    let sample_rate = sample_rate.map_or(1000.0, |s| positive(&s, "sample_rate", r));
    if duration * sample_rate > MAX_SAMPLES {
        r.error(
            doc.span.start..doc.span.start,
            format!(
                "{duration} s at {sample_rate} Hz is {:e} samples; the limit is {MAX_SAMPLES:e}",
                duration * sample_rate
            ),
        )
        .with_hint("lower `sample_rate` or `duration`");
    }
    Some(Trajectory {
        laws,
        duration,
        sample_rate,
    })
}

fn positive(v: &crate::describe::Sp<f64>, what: &str, r: &mut Reporter) -> f64 {
    if v.value.is_finite() && v.value > 0.0 && v.value <= limits::MAX_MAGNITUDE {
        v.value
    } else {
        r.error(
            v.span.clone(),
            format!("`{what}` must be a positive number, found {}", v.value),
        );
        1.0
    }
}

/// The scale from the file's position unit to SI.
fn unit_scale(t: &mut TableReader<'_, '_>, kind: Option<JointKind>, r: &mut Reporter) -> f64 {
    let Some(unit) = t.optional_string("unit", r) else {
        return 1.0;
    };
    let scale = match (unit.value.as_str(), kind) {
        ("rad", Some(JointKind::Revolute) | None) | ("m", Some(JointKind::Prismatic) | None) => {
            Some(1.0)
        }
        ("deg", Some(JointKind::Revolute) | None) => Some(std::f64::consts::PI / 180.0),
        ("mm", Some(JointKind::Prismatic) | None) => Some(1e-3),
        _ => None,
    };
    scale.unwrap_or_else(|| {
        let allowed = match kind {
            Some(JointKind::Prismatic) => "\"m\" or \"mm\" for a prismatic joint",
            _ => "\"rad\" or \"deg\" for a revolute joint",
        };
        r.error(
            unit.span.clone(),
            format!("unit {:?} does not fit this joint", unit.value),
        )
        .with_hint(format!("write {allowed}"));
        1.0
    })
}

fn read_law(t: &mut TableReader<'_, '_>, kind: Option<JointKind>, r: &mut Reporter) -> Option<Law> {
    let law = t.string("law", r)?;
    let k = unit_scale(t, kind, r);
    let num = |t: &mut TableReader<'_, '_>, key: &'static str, r: &mut Reporter| {
        t.number(key, Dimension::Ratio, r)
            .and_then(|v| finite(&v, key, r))
    };
    let opt = |t: &mut TableReader<'_, '_>, key: &'static str, r: &mut Reporter| match t
        .optional_number(key, Dimension::Ratio, r)
    {
        Some(v) => finite(&v, key, r),
        None => Some(0.0),
    };
    match law.value.as_str() {
        "constant" => Some(Law::Constant(num(t, "value", r)? * k)),
        "cubic" => {
            let rows = points::<3>(t, r)?;
            Some(Law::Cubic(
                rows.iter().map(|p| [p[0], p[1] * k, p[2] * k]).collect(),
            ))
        }
        "quintic" => {
            let rows = points::<4>(t, r)?;
            Some(Law::Quintic(
                rows.iter()
                    .map(|p| [p[0], p[1] * k, p[2] * k, p[3] * k])
                    .collect(),
            ))
        }
        "cycloidal" => {
            let t0 = opt(t, "t0", r);
            let t1 = t.number("t1", Dimension::Ratio, r);
            let (q0, q1) = (opt(t, "q0", r), num(t, "q1", r));
            let t1_span = t1.as_ref().map_or(t.span.clone(), |v| v.span.clone());
            let (t0, t1) = (t0?, t1.and_then(|v| finite(&v, "t1", r))?);
            if t1 <= t0 {
                r.error(
                    t1_span,
                    format!("cycloidal law ends at t1 = {t1}, not after t0 = {t0}"),
                )
                .with_hint("t1 is the time the motion ends, in seconds");
                return None;
            }
            Some(Law::Cycloidal {
                t0,
                t1,
                q0: q0? * k,
                q1: q1? * k,
            })
        }
        "sinusoid" => {
            let offset = opt(t, "offset", r);
            let amplitude = num(t, "amplitude", r);
            let frequency = t.number("frequency", Dimension::Ratio, r);
            let phase = t
                .optional_number("phase", Dimension::Angle, r)
                .map_or(Some(0.0), |v| finite(&v, "phase", r));
            let frequency = frequency?;
            if !(frequency.value > 0.0 && frequency.value.is_finite()) {
                r.error(
                    frequency.span.clone(),
                    format!("frequency {} Hz", frequency.value),
                )
                .with_hint("a sinusoid's frequency is positive, in Hz");
                return None;
            }
            Some(Law::Sinusoid {
                offset: offset? * k,
                amplitude: amplitude? * k,
                frequency: frequency.value,
                phase: phase?,
            })
        }
        "fourier" => {
            let offset = opt(t, "offset", r);
            let frequency = t.number("frequency", Dimension::Ratio, r);
            let harmonics = rows::<2>(t, "harmonics", r);
            let frequency = frequency?;
            if !(frequency.value > 0.0 && frequency.value.is_finite()) {
                r.error(
                    frequency.span.clone(),
                    format!("frequency {} Hz", frequency.value),
                )
                .with_hint("a Fourier law's base frequency is positive, in Hz");
                return None;
            }
            let harmonics = harmonics?;
            if harmonics.is_empty() {
                r.error(t.span.clone(), "`harmonics` is empty")
                    .with_hint("give one row [sine, cosine] per harmonic of the base frequency");
                return None;
            }
            Some(Law::Fourier {
                offset: offset? * k,
                frequency: frequency.value,
                harmonics: harmonics
                    .iter()
                    .map(|(_, h)| [h[0] * k, h[1] * k])
                    .collect(),
            })
        }
        "steps" => {
            let offset = opt(t, "offset", r);
            let steps = rows::<4>(t, "steps", r)?;
            let mut ok = true;
            for (span, s) in &steps {
                if s[2] <= s[0] {
                    r.error(
                        span.clone(),
                        format!("step ends at t1 = {}, not after t0 = {}", s[2], s[0]),
                    )
                    .with_hint("each row is [t0, h0, t1, h1] with t1 > t0");
                    ok = false;
                }
            }
            ok.then(|| Law::Steps {
                offset: offset.unwrap_or(0.0) * k,
                steps: steps
                    .iter()
                    .map(|(_, s)| [s[0], s[1] * k, s[2], s[3] * k])
                    .collect(),
            })
        }
        other => {
            r.error(law.span.clone(), format!("unknown law {other:?}"))
                .with_hint(format!("the laws are {LAWS}"));
            None
        }
    }
}

fn finite(v: &crate::describe::Sp<f64>, key: &str, r: &mut Reporter) -> Option<f64> {
    if v.value.is_finite() && v.value.abs() <= limits::MAX_MAGNITUDE {
        Some(v.value)
    } else {
        r.error(v.span.clone(), format!("`{key}` is {}", v.value))
            .with_hint("write a finite number of moderate size (SI units, seconds)");
        None
    }
}

/// Via points: at least two rows, times strictly increasing.
fn points<const N: usize>(t: &mut TableReader<'_, '_>, r: &mut Reporter) -> Option<Vec<[f64; N]>> {
    let rows = rows::<N>(t, "points", r)?;
    if rows.len() < 2 {
        r.error(
            t.span.clone(),
            format!("`points` has {} row; a segment needs two", rows.len()),
        )
        .with_hint("give the start and the end, and any via points between them");
        return None;
    }
    let mut ok = true;
    for pair in rows.windows(2) {
        if pair[1].1[0] <= pair[0].1[0] {
            r.error(
                pair[1].0.clone(),
                format!("time {} does not follow {}", pair[1].1[0], pair[0].1[0]),
            )
            .with_hint("via-point times must increase strictly");
            ok = false;
        }
    }
    ok.then(|| rows.into_iter().map(|(_, p)| p).collect())
}

/// An array of rows of `N` plain numbers, each row with its span.
fn rows<const N: usize>(
    t: &mut TableReader<'_, '_>,
    key: &'static str,
    r: &mut Reporter,
) -> Option<Vec<(Span, [f64; N])>> {
    if !t.has(key) {
        t.number(key, Dimension::Ratio, r);
        return None;
    }
    let v: &Value<'_> = t.get(key)?;
    let DeValue::Array(items) = v.get_ref() else {
        wrong_type(v, v.get_ref(), "an array of rows", key, r);
        return None;
    };
    if items.len() > limits::MAX_ELEMENTS {
        r.error(
            v.span(),
            format!(
                "`{key}` has {} rows; the limit is {}",
                items.len(),
                limits::MAX_ELEMENTS
            ),
        );
        return None;
    }
    let mut out = Vec::new();
    let mut ok = true;
    for item in items {
        let Some(cells) = array_of(item, N, key, r) else {
            ok = false;
            continue;
        };
        let mut row = [0.0; N];
        for (slot, cell) in row.iter_mut().zip(cells) {
            match read_number(cell, Dimension::Ratio, key, r).and_then(|v| finite(&v, key, r)) {
                Some(x) => *slot = x,
                None => ok = false,
            }
        }
        out.push((item.span(), row));
    }
    ok.then_some(out)
}
