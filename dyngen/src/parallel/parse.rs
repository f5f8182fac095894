//! Mechanism files: TOML read with the description front end's table reader, checked as it
//! is read, so every problem is reported at its line and column with a hint. The format is
//! in `docs/FORMAT.md`, "Parallel mechanisms".

use super::dynamics::{PIVOT_MARGIN, Terms};
use super::expr::Expr;
use super::kinematics;
use super::model::{Actuated, Leg, LegKind, Mechanism, Wrench};
use crate::describe::Sp;
use crate::describe::reader::{TableReader, Value, read_number, wrong_type};
use crate::describe::toml::read_inertial;
use crate::describe::units::Dimension;
use crate::diag::{Reporter, Span, closest_name, number};
use crate::geom::{self, Vec3};
use crate::ident;
use crate::model::Inertia;
use crate::sym::{Id, Input, Numeric, Tracer};
use crate::validate::check_inertial;
use ::toml::de::DeValue;

/// Most platform coordinates (a rigid body has six).
pub const MAX_COORDINATES: usize = 6;
/// Most legs a mechanism may have.
pub const MAX_LEGS: usize = 12;
/// Longest pose expression, in bytes: it bounds the depth of the parsed tree (a chain of
/// `a + a + ...` nests once per operator).
pub const MAX_EXPRESSION_LEN: usize = 2000;

/// Reads a mechanism from its parsed document, `doc` being the top level (see
/// `crate::load`, which parses the text once and decides what it describes). After an early
/// stop the unread keys are not unknown: they are reported only after a full read.
pub(crate) fn read_document(doc: &mut TableReader<'_, '_>, r: &mut Reporter) -> Option<Mechanism> {
    let mech = read(doc, r);
    if mech.is_some() {
        doc.finish(r);
    }
    mech
}

fn read(doc: &mut TableReader<'_, '_>, r: &mut Reporter) -> Option<Mechanism> {
    let Some(mut head) = doc.table("mechanism", r) else {
        r.error(0..0, "missing [mechanism] table")
            .with_hint("start the file with\n[mechanism]\nname = \"my_platform\"\ncoordinates = [\"x\", \"y\", \"z\"]");
        return None;
    };
    let name = head.string("name", r);
    let gravity = head.vec3("gravity", Dimension::Acceleration, r);
    let gravity = bounded(gravity, "gravity", r).map_or([0.0, 0.0, -9.81], |g| g.value);
    let coordinates = read_names(&mut head, "coordinates", r);
    let euler = head.string("euler", r).and_then(|e| read_euler(&e, r));
    let home = head.get("home").cloned();
    let has_home = home.is_some();
    let home_span = home.as_ref().map_or(head.span.clone(), |h| h.span());
    head.finish(r);
    let name = name.and_then(|n| {
        let ok = ident::is_identifier(&n.value) && n.value.len() <= crate::limits::MAX_NAME_LEN;
        if !ok {
            r.error(
                n.span.clone(),
                format!("mechanism name {:?} is not a Rust identifier", n.value),
            )
            .with_hint(format!(
                "it names the generated module; try {:?}",
                ident::module_name(&n.value)
            ));
        }
        ok.then_some(n.value)
    });
    let coordinates = coordinates?;
    let vars: Vec<&str> = coordinates.iter().map(String::as_str).collect();
    let home = home.and_then(|h| read_home(&h, vars.len(), r));
    if !has_home {
        r.error(
            home_span.start..home_span.start,
            "missing `home` in [mechanism]",
        )
        .with_hint("give a pose inside the workspace, one value per coordinate (m, rad)");
    }

    let Some(mut p) = doc.table("platform", r) else {
        r.error(0..0, "missing [platform] table")
            .with_hint("[platform] gives position = [...], angles = [...] as expressions of the coordinates, and mass, com, inertia");
        return None;
    };
    let position = read_expressions(&mut p, "position", &vars, r);
    let angles = read_expressions(&mut p, "angles", &vars, r);
    let platform = read_body(&mut p, "the platform", r);
    let load = p.optional_table("load", r).map(|mut l| {
        let force = l
            .vec3("force", Dimension::Force, r)
            .and_then(|v| bounded(Some(v), "force", r))
            .map_or([0.0; 3], |v| v.value);
        let point = l
            .vec3("point", Dimension::Length, r)
            .and_then(|v| bounded(Some(v), "point", r))
            .map_or([0.0; 3], |v| v.value);
        let moment = l
            .vec3("moment", Dimension::Torque, r)
            .and_then(|v| bounded(Some(v), "moment", r))
            .map_or([0.0; 3], |v| v.value);
        l.finish(r);
        Wrench {
            force,
            point,
            moment,
        }
    });
    let platform_span = p.span.clone();
    p.finish(r);
    if let Some(pl) = &platform
        && pl.mass <= 0.0
    {
        r.error(platform_span.clone(), "the platform has no mass")
            .with_hint("give the platform's `mass` (kg): without it M(x) is singular");
    }

    let mut legs = Vec::new();
    let tables = doc.array_of_tables("leg", r);
    if tables.is_empty() {
        r.error(0..0, "no [[leg]] tables")
            .with_hint("a parallel mechanism has legs between base and platform");
    }
    if tables.len() > MAX_LEGS {
        r.error(
            tables[MAX_LEGS].span.clone(),
            format!("{} legs; the limit is {MAX_LEGS}", tables.len()),
        );
        return None;
    }
    let mut names: Vec<Sp<String>> = Vec::new();
    // A leg refused with its own error takes its actuators with it: no under-actuation then.
    let mut refused = false;
    for mut t in tables {
        let leg = read_leg(&mut t, r);
        refused |= leg.is_none();
        if leg.is_some() {
            t.finish(r);
        }
        if let Some((leg, span)) = leg {
            if let Some(first) = names.iter().find(|n| n.value == leg.name) {
                let (line, _) = r.file().line_col(first.span.start);
                r.error(
                    span.clone(),
                    format!("leg {:?} is named twice (first on line {line})", leg.name),
                )
                .with_hint("give every leg its own name");
            }
            if let Some(twin) = legs.iter().find(|l: &&Leg| same_place(l, &leg)) {
                r.error(
                    span,
                    format!(
                        "leg {:?} repeats leg {:?}: the same kind, base and platform points and axis",
                        leg.name, twin.name
                    ),
                )
                .with_hint("two legs in one place move as one; give each leg its own base or platform point");
            }
            names.push(Sp::new(leg.name.clone(), t.span.clone()));
            legs.push(leg);
        }
    }
    let (name, (euler, fixed), home, position, angles, platform) =
        (name?, euler?, home?, position?, angles?, platform?);
    // About fixed axes, x then y then z is about moving ones z then y then x.
    let (euler, angles) = if fixed {
        let [a0, a1, a2] = angles;
        ([euler[2], euler[1], euler[0]], [a2, a1, a0])
    } else {
        (euler, angles)
    };
    let mech = Mechanism {
        name,
        gravity,
        coordinates: coordinates.clone(),
        euler,
        position,
        angles,
        home,
        platform,
        load,
        legs,
    };
    for (i, c) in coordinates.iter().enumerate() {
        if !mech.position.iter().chain(&mech.angles).any(|e| e.uses(i)) {
            r.error(
                platform_span.clone(),
                format!("coordinate `{c}` moves nothing: no platform position or angle uses it"),
            )
            .with_hint("use every coordinate in [platform] position or angles, or remove it");
        }
    }
    if mech.actuator_count() < mech.dof() && !mech.legs.is_empty() && !refused {
        r.error(
            platform_span.clone(),
            format!(
                "{} actuated joints for {} coordinates: the platform is under-actuated",
                mech.actuator_count(),
                mech.dof()
            ),
        )
        .with_hint(
            "list the driven joints of each leg in `actuated`, e.g. actuated = [\"length\"]",
        );
    }
    if r.has_errors() {
        return None;
    }
    check_home(&mech, &home_span, r);
    Some(mech)
}

/// The home pose must be inside the workspace: the reference starts from it.
fn check_home(mech: &Mechanism, span: &Span, r: &mut Reporter) {
    let config = kinematics::configuration(&Numeric, mech, &mech.home);
    for c in &config.checks {
        if !(c.value >= c.min && c.value <= c.max) {
            let leg = &mech.legs[c.leg];
            let what = match c.fault {
                kinematics::Fault::Unreachable => "cannot reach",
                kinematics::Fault::LegSingular => "is singular at",
                kinematics::Fault::Undefined => {
                    r.error(span.clone(), "a pose expression is undefined at the home pose (a division by zero, or a square root, asin or acos out of its domain)")
                        .with_hint("choose a home pose where every position and angle expression is defined");
                    return;
                }
            };
            r.error(span.clone(), format!("leg {:?} ({}) {what} the home pose", leg.name, leg.kind.name()))
                .with_hint("choose a home pose inside the workspace, or check the leg's points, lengths and range");
            return;
        }
    }
    let pivot = actuation_pivot(mech, &mech.home);
    if pivot < HOME_PIVOT_MARGIN {
        r.error(
            span.clone(),
            format!(
                "the home pose is at an actuation singularity: the actuators do not hold every coordinate there (smallest relative pivot of J^T J: {})",
                number(pivot)
            ),
        )
        .with_hint("choose a home pose where the actuation Jacobian has full rank (the reference and the analyses start from it)");
        return;
    }
    let pivot = mass_pivot(mech, &mech.home);
    if pivot < PIVOT_MARGIN {
        r.error(
            span.clone(),
            format!(
                "the mass matrix is singular at the home pose: a coordinate moves no mass or inertia (smallest relative pivot of M: {})",
                number(pivot)
            ),
        )
        .with_hint("give the platform its inertia tensor (an angle coordinate needs it) or the legs their bodies; the generated forward dynamics refuses such poses with MassSingular");
    }
}

/// Two legs that would lie on each other (to 1e-9 m or rad).
fn same_place(a: &Leg, b: &Leg) -> bool {
    let near = |u: Vec3, v: Vec3| geom::norm(geom::sub(u, v)) <= 1e-9;
    a.kind == b.kind
        && near(a.base, b.base)
        && near(a.platform, b.platform)
        && (a.kind.spinless() || near(a.axis, b.axis))
}

/// The smallest pivot of `J^T J` at the home pose, relative to its diagonal entry, that
/// `check` accepts: above the generated solve's margin (`dynamics::PIVOT_MARGIN`), as `J`
/// here comes from central differences of the legs' inverse kinematics (step
/// [`HOME_STEP`]).
pub const HOME_PIVOT_MARGIN: f64 = 1e-6;
const HOME_STEP: f64 = 1e-6;

/// The actuated joints' values at `x`, leg by leg.
fn actuated_joints(mech: &Mechanism, x: &[f64]) -> Vec<f64> {
    let config = kinematics::configuration(&Numeric, mech, x);
    (mech.legs.iter().zip(&config.legs))
        .flat_map(|(leg, pose)| leg.actuated.iter().map(|a| pose.joints[a.joint]))
        .collect()
}

/// The smallest relative pivot of the `L D L^T` of `J^T J` (as the generated solve takes
/// it, without pivoting), `J` the actuation Jacobian at `x` by central differences; 0 when
/// `J` loses rank or is not finite there.
fn actuation_pivot(mech: &Mechanism, x: &[f64]) -> f64 {
    let n = x.len();
    let columns: Vec<Vec<f64>> = (0..n)
        .map(|k| {
            let (mut plus, mut minus) = (x.to_vec(), x.to_vec());
            plus[k] += HOME_STEP;
            minus[k] -= HOME_STEP;
            let (p, m) = (actuated_joints(mech, &plus), actuated_joints(mech, &minus));
            p.iter()
                .zip(&m)
                .map(|(p, m)| (p - m) / (2.0 * HOME_STEP))
                .collect()
        })
        .collect();
    let normal: Vec<Vec<f64>> = (0..n)
        .map(|i| {
            (0..n)
                .map(|j| columns[i].iter().zip(&columns[j]).map(|(a, b)| a * b).sum())
                .collect()
        })
        .collect();
    smallest_pivot(&normal)
}

/// The smallest relative pivot of M at `x`, M traced as the generated code computes it and
/// evaluated there: 0 when a coordinate moves no mass or inertia.
fn mass_pivot(mech: &Mechanism, x: &[f64]) -> f64 {
    let tracer = Tracer::new();
    let ids: Vec<Id> = {
        let inputs: Vec<_> = (0..x.len() as u16)
            .map(|i| tracer.input(Input::Q(i)))
            .collect();
        let terms = Terms::new(&tracer, mech, &inputs);
        let m = terms.mass_matrix(&tracer);
        m.iter().flatten().map(|s| s.id).collect()
    };
    let values = tracer.into_graph().eval(&ids, |input| match input {
        Input::Q(i) => x[usize::from(i)],
        _ => f64::NAN,
    });
    let rows: Vec<Vec<f64>> = values.chunks(x.len()).map(<[f64]>::to_vec).collect();
    smallest_pivot(&rows)
}

/// The smallest `d_j / a_jj` of the `L D L^T` of symmetric `a` without pivoting, as the
/// generated solves take it; 0 when a pivot is not positive or not finite.
fn smallest_pivot(a: &[Vec<f64>]) -> f64 {
    let n = a.len();
    let (mut l, mut d) = (vec![vec![0.0; n]; n], vec![0.0; n]);
    let mut smallest = f64::INFINITY;
    for j in 0..n {
        d[j] = a[j][j] - (0..j).map(|k| l[j][k] * l[j][k] * d[k]).sum::<f64>();
        let relative = d[j] / a[j][j];
        if !(relative > 0.0 && relative.is_finite()) {
            return 0.0;
        }
        smallest = smallest.min(relative);
        for i in j + 1..n {
            l[i][j] = (a[i][j] - (0..j).map(|k| l[i][k] * l[j][k] * d[k]).sum::<f64>()) / d[j];
        }
    }
    smallest
}

/// A vector read with `vec3`, refused when an entry is not finite or beyond the magnitude
/// limit (`1e999` reads as infinity).
fn bounded(v: Option<Sp<Vec3>>, key: &str, r: &mut Reporter) -> Option<Sp<Vec3>> {
    let v = v?;
    if v.value
        .iter()
        .all(|x| x.is_finite() && x.abs() <= crate::limits::MAX_MAGNITUDE)
    {
        return Some(v);
    }
    r.error(
        v.span.clone(),
        format!("`{key}` has an entry that is not a finite number below 1e9"),
    )
    .with_hint("write finite numbers in SI units");
    None
}

fn read_names(
    t: &mut TableReader<'_, '_>,
    key: &'static str,
    r: &mut Reporter,
) -> Option<Vec<String>> {
    let Some(v) = t.get(key) else {
        r.error(t.span.start..t.span.start, format!("missing `{key}`"))
            .with_hint("coordinates = [\"x\", \"y\", \"z\", \"alpha\", \"beta\", \"gamma\"]");
        return None;
    };
    let DeValue::Array(items) = v.get_ref() else {
        wrong_type(v, v.get_ref(), "an array of names", key, r);
        return None;
    };
    if items.is_empty() || items.len() > MAX_COORDINATES {
        r.error(
            v.span(),
            format!(
                "{} coordinates; a platform has 1 to {MAX_COORDINATES}",
                items.len()
            ),
        );
        return None;
    }
    let mut names: Vec<String> = Vec::new();
    for item in items {
        let DeValue::String(s) = item.get_ref() else {
            wrong_type(item, item.get_ref(), "a string", key, r);
            return None;
        };
        let reserved = s == "pi"
            || ["sin", "cos", "tan", "sqrt", "asin", "acos", "atan", "atan2"].contains(&s.as_ref());
        if !ident::is_identifier(s) || reserved || s.len() > crate::limits::MAX_NAME_LEN {
            r.error(item.span(), format!("coordinate name {s:?} is not usable"))
                .with_hint(
                    "a coordinate is a Rust identifier other than pi and the function names",
                );
            return None;
        }
        if names.iter().any(|n| n == s.as_ref()) {
            r.error(item.span(), format!("coordinate {s:?} is listed twice"));
            return None;
        }
        names.push(s.to_string());
    }
    Some(names)
}

/// The axes of an Euler sequence, and whether they are fixed: upper case ("ZYX") turns about
/// the moving axes, lower case ("xyz") about the fixed ones (the convention of SciPy and
/// most robotics libraries).
fn read_euler(e: &Sp<String>, r: &mut Reporter) -> Option<([usize; 3], bool)> {
    let axes: Vec<Option<usize>> = e
        .value
        .chars()
        .map(|c| "XYZ".find(c.to_ascii_uppercase()))
        .collect();
    let upper = e.value.chars().all(|c| c.is_ascii_uppercase());
    let lower = e.value.chars().all(|c| c.is_ascii_lowercase());
    let ok = axes.len() == 3
        && axes.iter().all(Option::is_some)
        && axes[0] != axes[1]
        && axes[1] != axes[2]
        && (upper || lower);
    if !ok {
        r.error(
            e.span.clone(),
            format!("euler {:?} is not an Euler sequence", e.value),
        )
        .with_hint(
            "write three axes, no axis twice in a row: upper case about the moving axes (\"ZYX\" is R = Rz Ry Rx), lower case about the fixed ones (\"xyz\" is the same rotation, angles in the other order)",
        );
        return None;
    }
    Some(([axes[0]?, axes[1]?, axes[2]?], lower))
}

fn read_home(v: &Value<'_>, n: usize, r: &mut Reporter) -> Option<Vec<f64>> {
    let DeValue::Array(items) = v.get_ref() else {
        wrong_type(v, v.get_ref(), "an array of numbers", "home", r);
        return None;
    };
    if items.len() != n {
        r.error(
            v.span(),
            format!("`home` has {} values for {n} coordinates", items.len()),
        );
        return None;
    }
    let mut values = Vec::new();
    for item in items {
        let x = read_number(item, Dimension::Ratio, "home", r)?;
        if !(x.value.is_finite() && x.value.abs() <= crate::limits::MAX_MAGNITUDE) {
            r.error(
                x.span,
                "`home` has a value that is not a finite number below 1e9",
            );
            return None;
        }
        values.push(x.value);
    }
    Some(values)
}

fn read_expressions(
    t: &mut TableReader<'_, '_>,
    key: &'static str,
    vars: &[&str],
    r: &mut Reporter,
) -> Option<[Expr; 3]> {
    let Some(v) = t.get(key) else {
        r.error(t.span.start..t.span.start, format!("missing `{key}` in [platform]"))
            .with_hint(format!("{key} = three expressions of the coordinates, e.g. [\"x\", \"y\", \"z\"] or [\"0\", \"0\", \"0.5\"]"));
        return None;
    };
    let items = crate::describe::reader::array_of(v, 3, key, r)?;
    let mut out = Vec::new();
    for item in items {
        let text = match item.get_ref() {
            DeValue::String(s) => s.to_string(),
            DeValue::Integer(_) | DeValue::Float(_) => {
                out.push(Expr::Num(
                    read_number(item, Dimension::Ratio, key, r)?.value,
                ));
                continue;
            }
            other => {
                wrong_type(item, other, "an expression in a string", key, r);
                return None;
            }
        };
        if text.len() > MAX_EXPRESSION_LEN {
            r.error(
                item.span(),
                format!(
                    "`{key}`: an expression of {} bytes; the limit is {MAX_EXPRESSION_LEN}",
                    text.len()
                ),
            )
            .with_hint("pose expressions are short formulas of the coordinates");
            return None;
        }
        match Expr::parse(&text, vars) {
            Ok(e) => out.push(e),
            Err(e) => {
                // The offset is in the decoded string; past the opening quote (three for a
                // multi-line string, whose first newline TOML drops) it maps onto the file
                // exactly unless the string has escapes, so keep it inside the token and on a
                // character boundary.
                let span = item.span();
                let file = r.file().text();
                let token = &file[span.clone()];
                let opening = match token.get(..3) {
                    Some("\"\"\"" | "\'\'\'") => {
                        let after = &token[3..];
                        3 + if after.starts_with("\r\n") {
                            2
                        } else {
                            usize::from(after.starts_with('\n'))
                        }
                    }
                    _ => 1,
                };
                let mut start = (span.start + opening + e.offset).min(span.end.saturating_sub(1));
                while start > span.start && !file.is_char_boundary(start) {
                    start -= 1;
                }
                r.error(start..start, format!("`{key}`: {}", e.message))
                    .with_hint(e.hint);
                return None;
            }
        }
    }
    let mut out = out.into_iter();
    Some([out.next()?, out.next()?, out.next()?])
}

fn read_body(t: &mut TableReader<'_, '_>, what: &str, r: &mut Reporter) -> Option<Inertia> {
    let desc = read_inertial(t, r, true)?;
    check_inertial(&desc, what, r)
}

fn unit(v: Option<Sp<Vec3>>, key: &str, r: &mut Reporter) -> Option<(Vec3, Span)> {
    let v = v?;
    let n = geom::norm(v.value);
    if !(n > 1e-12 && n.is_finite()) {
        r.error(v.span.clone(), format!("`{key}` has no direction"))
            .with_hint("give a nonzero vector");
        return None;
    }
    Some((geom::scale(v.value, 1.0 / n), v.span))
}

fn read_leg(t: &mut TableReader<'_, '_>, r: &mut Reporter) -> Option<(Leg, Span)> {
    let name = t.string("name", r).filter(|n| {
        let ok = !n.value.is_empty()
            && n.value.len() <= crate::limits::MAX_NAME_LEN
            && !n.value.chars().any(char::is_control);
        if !ok {
            r.error(
                n.span.clone(),
                "a leg name is 1 to 128 characters without control characters",
            )
            .with_hint("it names the leg's actuators, as \"leg1.length\"");
        }
        ok
    });
    let kind = t.string("kind", r).and_then(|k| {
        let found = LegKind::ALL
            .iter()
            .find(|(n, _)| n.eq_ignore_ascii_case(&k.value));
        if found.is_none() {
            let names: Vec<&str> = LegKind::ALL.iter().map(|(n, _)| *n).collect();
            let d = r.error(k.span.clone(), format!("unknown leg kind {:?}", k.value));
            match closest_name(&k.value.to_ascii_uppercase(), &names) {
                Some(near) => d.with_hint(format!("did you mean {near:?}?")),
                None => d.with_hint(format!("leg kinds: {}", names.join(", "))),
            };
        }
        found.map(|(_, k)| *k)
    });
    let base = t.vec3("base", Dimension::Length, r);
    let base = bounded(base, "base", r);
    let tip = t.vec3("platform", Dimension::Length, r);
    let tip = bounded(tip, "platform", r);
    for (v, key) in [(&base, "base"), (&tip, "platform")] {
        if v.is_none() && !t.has(key) {
            r.error(
                t.span.start..t.span.start,
                format!("missing `{key}` in a [[leg]] table"),
            )
            .with_hint(format!(
                "{key} = [x, y, z]: the joint centre in the {key} frame"
            ));
        }
    }
    let kind = kind?;
    let needs_axes = kind != LegKind::Sps;
    let axis = t.vec3("axis", Dimension::Ratio, r);
    let neutral = t.vec3("neutral", Dimension::Ratio, r);
    let (mut axis_u, mut neutral_u) = ([0.0, 0.0, 1.0], [1.0, 0.0, 0.0]);
    if needs_axes {
        let a = unit(axis, "axis", r);
        let n = unit(neutral, "neutral", r);
        if a.is_none() || n.is_none() {
            if !t.has("axis") || !t.has("neutral") {
                r.error(t.span.start..t.span.start, format!("a {} leg needs `axis` and `neutral`", kind.name()))
                    .with_hint("axis: the base joint's (first) axis; neutral: a direction perpendicular to it (see docs/FORMAT.md)");
            }
            return None;
        }
        let ((a, _), (n, nspan)) = (a?, n?);
        if geom::dot(a, n).abs() > 1e-6 {
            r.error(nspan, format!("`neutral` is not perpendicular to `axis` (cosine {:.3e})", geom::dot(a, n)))
                .with_hint("neutral is the leg or crank direction at zero joint angles, perpendicular to the axis");
            return None;
        }
        // Within 1e-6 (values rounded to six digits): make it exactly perpendicular.
        let n = geom::sub(n, geom::scale(a, geom::dot(a, n)));
        (axis_u, neutral_u) = (a, geom::scale(n, 1.0 / geom::norm(n)));
    } else {
        for (v, key) in [(axis, "axis"), (neutral, "neutral")] {
            if let Some(v) = v {
                r.error(v.span, format!("an SPS leg has no `{key}`"))
                    .with_hint("remove it: both ends are spherical");
            }
        }
    }
    let range_key = match kind {
        LegKind::Ups | LegKind::Sps => Some("length"),
        LegKind::Pus => Some("slide"),
        _ => None,
    };
    let range = range_key.and_then(|key| read_range(t, key, kind, r));
    let lengths =
        |t: &mut TableReader<'_, '_>, key: &'static str, r: &mut Reporter| -> Option<f64> {
            let v = t.number(key, Dimension::Length, r)?;
            if !(v.value > 0.0 && v.value < crate::limits::MAX_MAGNITUDE) {
                r.error(v.span, format!("`{key}` must be a positive length"))
                    .with_hint("write it in m, or with a unit: \"160 mm\"");
                return None;
            }
            Some(v.value)
        };
    let (crank, link) = match kind {
        LegKind::Rrs | LegKind::Rus => (lengths(t, "crank", r), lengths(t, "link", r)),
        LegKind::Pus => (Some(0.0), lengths(t, "link", r)),
        _ => (Some(0.0), Some(0.0)),
    };
    let branch = if matches!(kind, LegKind::Rrs | LegKind::Rus | LegKind::Pus) {
        t.number("branch", Dimension::Ratio, r).and_then(|b| {
            if b.value == 1.0 || b.value == -1.0 {
                Some(b.value)
            } else {
                r.error(b.span, "`branch` is 1 or -1")
                    .with_hint("see docs/FORMAT.md for which assembly each picks");
                None
            }
        })
    } else {
        Some(1.0)
    };
    let joints = kind.joints();
    let segments = kind.segments();
    let mut bodies = Vec::new();
    for mut b in t.array_of_tables("body", r) {
        let segment = b.string("segment", r).and_then(|s| {
            let i = segments.iter().position(|n| *n == s.value);
            if i.is_none() {
                r.error(
                    s.span.clone(),
                    format!("a {} leg has no segment {:?}", kind.name(), s.value),
                )
                .with_hint(format!("its segments are {}", segments.join(", ")));
            }
            i.map(|i| (i, s.span))
        });
        let inertia = read_body(&mut b, "a leg body", r);
        b.finish(r);
        if let (Some((i, span)), Some(inertia)) = (segment, inertia) {
            if kind.spinless() && !axisymmetric(&inertia) {
                r.error(span, "an SPS leg body must be axisymmetric about the leg: com = [0, 0, c], ixx = iyy, no products")
                    .with_hint("the rod's spin about its axis is free and not modelled, so only its transverse inertia (ixx) counts");
                continue;
            }
            bodies.push((i, inertia));
        }
    }
    let mut actuated: Vec<Actuated> = Vec::new();
    if let Some(v) = t.get("actuated") {
        match v.get_ref() {
            DeValue::Array(items) => {
                for item in items {
                    let DeValue::String(s) = item.get_ref() else {
                        wrong_type(item, item.get_ref(), "a joint name", "actuated", r);
                        continue;
                    };
                    match joints.iter().position(|j| *j == s.as_ref()) {
                        Some(j) if actuated.iter().any(|a| a.joint == j) => {
                            r.error(item.span(), format!("joint {s:?} is actuated twice"));
                        }
                        Some(j) => actuated.push(Actuated {
                            joint: j,
                            reflected_inertia: 0.0,
                            viscous: 0.0,
                            coulomb: 0.0,
                        }),
                        None => {
                            r.error(
                                item.span(),
                                format!("a {} leg has no joint {s:?}", kind.name()),
                            )
                            .with_hint(format!("its joints are {}", joints.join(", ")));
                        }
                    }
                }
            }
            other => wrong_type(v, other, "an array of joint names", "actuated", r),
        }
    }
    let mut driven = Vec::new();
    for mut rt in t.array_of_tables("rotor", r) {
        let joint = rt.string("joint", r);
        // A rotor's inertia and ratio come together; a table with neither is friction alone.
        let read = if rt.has("inertia") || rt.has("ratio") {
            TableReader::number
        } else {
            TableReader::optional_number
        };
        let inertia = read(&mut rt, "inertia", Dimension::Inertia, r);
        let ratio = read(&mut rt, "ratio", Dimension::Ratio, r);
        let linear = joint
            .as_ref()
            .is_some_and(|j| ["length", "slide"].contains(&j.value.as_str()));
        let force = if linear {
            Dimension::Force
        } else {
            Dimension::Torque
        };
        let viscous = friction(&mut rt, "viscous", Dimension::Damping, r);
        let coulomb = friction(&mut rt, "coulomb", force, r);
        rt.finish(r);
        // Each value is located and told what is wrong with it: negative, or beyond the
        // magnitude limit (a ratio of 1e9 is not a negative number).
        let bad = |x: &Sp<f64>, what: &str, r: &mut Reporter| {
            let message = if x.value < 0.0 {
                format!("rotor `{what}` = {} is negative", number(x.value))
            } else if x.value < crate::limits::MAX_MAGNITUDE {
                return false;
            } else {
                format!(
                    "rotor `{what}` = {} is not below {:e}",
                    number(x.value),
                    crate::limits::MAX_MAGNITUDE
                )
            };
            r.error(x.span.clone(), message).with_hint(
                "inertia in kg m^2; ratio: rotor radians per joint unit (2 pi / lead for a screw)",
            );
            true
        };
        let reflected = match (inertia, ratio) {
            (Some(i), Some(n)) if bad(&i, "inertia", r) | bad(&n, "ratio", r) => continue,
            (Some(i), Some(n)) => n.value * n.value * i.value,
            _ => 0.0,
        };
        let Some(joint) = joint else { continue };
        let found = joints.iter().position(|j| *j == joint.value);
        let Some(slot) = found.and_then(|j| actuated.iter_mut().find(|a| a.joint == j)) else {
            r.error(
                joint.span,
                format!(
                    "rotor on {:?}, which is not an actuated joint of this leg",
                    joint.value
                ),
            )
            .with_hint("a rotor drives an actuated joint: list it in `actuated`");
            continue;
        };
        if driven.contains(&slot.joint) {
            r.error(joint.span, format!("a second rotor on {:?}", joint.value))
                .with_hint("give each actuated joint at most one [[leg.rotor]]");
            continue;
        }
        driven.push(slot.joint);
        (slot.reflected_inertia, slot.viscous, slot.coulomb) = (reflected, viscous, coulomb);
    }
    let span = t.span.clone();
    Some((
        Leg {
            name: name?.value,
            kind,
            base: base?.value,
            platform: tip?.value,
            axis: axis_u,
            neutral: neutral_u,
            range,
            crank: crank?,
            link: link?,
            branch: branch?,
            bodies,
            actuated,
        },
        span,
    ))
}

/// A `[[leg.rotor]]` friction coefficient, 0 when absent (or refused, with an error).
fn friction(
    t: &mut TableReader<'_, '_>,
    key: &'static str,
    dimension: Dimension,
    r: &mut Reporter,
) -> f64 {
    let Some(v) = t.optional_number(key, dimension, r) else {
        return 0.0;
    };
    if (0.0..crate::limits::MAX_MAGNITUDE).contains(&v.value) {
        return v.value;
    }
    r.error(
        v.span,
        format!("rotor `{key}` = {} is not a friction coefficient", v.value),
    )
    .with_hint("friction coefficients are zero or positive finite numbers below 1e9");
    0.0
}

fn axisymmetric(i: &Inertia) -> bool {
    let m = &i.inertia;
    let scale = m[0][0].abs() + m[1][1].abs() + m[2][2].abs() + 1e-300;
    let tol = 1e-9 * scale;
    i.com[0].abs() < 1e-12
        && i.com[1].abs() < 1e-12
        && (m[0][0] - m[1][1]).abs() < tol
        && [m[0][1], m[0][2], m[1][2]].iter().all(|x| x.abs() < tol)
}

fn read_range(
    t: &mut TableReader<'_, '_>,
    key: &'static str,
    kind: LegKind,
    r: &mut Reporter,
) -> Option<(f64, f64)> {
    let v = t.get(key)?;
    let items = crate::describe::reader::array_of(v, 2, key, r)?;
    let lo = read_number(&items[0], Dimension::Length, key, r)?.value;
    let hi = read_number(&items[1], Dimension::Length, key, r)?.value;
    let positive = kind != LegKind::Pus;
    if !(lo < hi && lo.is_finite() && hi.is_finite()) || (positive && lo <= 0.0) {
        r.error(v.span(), format!("`{key}` = [{lo}, {hi}] is not a range"))
            .with_hint(format!(
                "write [min, max] with min < max{}",
                if positive { " and min > 0" } else { "" }
            ));
        return None;
    }
    Some((lo, hi))
}
