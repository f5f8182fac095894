//! Validation: a [`Description`] becomes a [`Robot`], or every problem is reported at once.
//!
//! The checks refuse what no physical robot can be (negative masses, inertia tensors that are
//! not positive semi-definite or break the triangle inequality of principal moments, zero
//! axes, cycles), what dyngen does not model (floating joints), and what is ambiguous (two
//! links with one name). Then the tree is built: depth-first from the root link, children in
//! file order; fixed joints are merged into their parent body; DH parameters become
//! placements; payloads are merged into the body that carries them.

use crate::describe::*;
use crate::diag::{Diagnostics, Reporter, Span, number};
use crate::geom::{self, Mat3, Transform, Vec3};
use crate::ident;
use crate::limits;
use crate::model::*;
use crate::sym::Numeric;
use std::collections::BTreeMap;

/// Validates a description and builds the model. The model is `Some` exactly when there is no
/// error; warnings may accompany it. A description the front end could not read `complete`ly
/// (it refused some value) gets every local check, so that one pass reports all, but none of
/// the whole-model ones (the tree, the effective inertias), which a table or value left out
/// would mislead; its model is `None`.
///
/// A link whose tensor is not physical on its own is judged by what the dynamics sees (see
/// [`settle_flaws`]); `repair_inertia` moves the tensors that would still be refused to the
/// nearest physical ones. `floating_base` floats the root link whatever the description says.
pub fn validate(
    desc: &Description,
    complete: bool,
    repair_inertia: bool,
    floating_base: bool,
) -> (Option<Robot>, Diagnostics) {
    let mut r = Reporter::new(desc.file.clone());
    let name = robot_name(desc, &mut r);
    let floating = self::floating_base(desc, floating_base, &mut r);
    let gravity = match &desc.gravity {
        Some(g) => finite3(g, "gravity", &mut r),
        None => [0.0, 0.0, -9.81],
    };
    let mut links = check_links(desc, &mut r);
    let joints = check_joints(desc, &links, &mut r);
    let loads = check_loads(desc, &links, &mut r);
    let extra_frames = check_frames(desc, &links, &mut r);
    let tree = if complete {
        check_tree(desc, &links, &joints, &mut r)
    } else {
        None
    };
    let Some(tree) = tree.filter(|_| !r.has_errors()) else {
        // Without a tree, no body is known: each link's flaw is its own error.
        refuse_flaws(&mut links, &mut r);
        return (None, r.finish());
    };
    let shape = Shape {
        links: &links,
        joints: &joints,
        tree: &tree,
        loads: &loads,
        floating,
    };
    let mut robot = build(desc, &name, gravity, &shape, &mut r);
    let Some(first) = &robot else {
        refuse_flaws(&mut links, &mut r);
        return (None, r.finish());
    };
    if settle_flaws(&mut links, first, repair_inertia, &mut r) {
        // Only tensors changed: the same tree, so the same messages, which were given.
        let mut again = Reporter::new(desc.file.clone());
        let shape = Shape {
            links: &links,
            joints: &joints,
            tree: &tree,
            loads: &loads,
            floating,
        };
        robot = build(desc, &name, gravity, &shape, &mut again);
    }
    let robot = robot.map(|mut robot| {
        add_frames(&mut robot, &extra_frames);
        robot
    });
    if robot
        .as_ref()
        .is_some_and(|robot| robot.dof() > limits::MAX_DOF)
    {
        let dof = robot.as_ref().map_or(0, Robot::dof);
        r.error(
            desc.name.span.clone(),
            format!(
                "the robot has {dof} moving joints; dyngen supports at most {}",
                limits::MAX_DOF
            ),
        );
    }
    if let (Some(robot), false) = (&robot, r.has_errors()) {
        check_effective_inertia(desc, robot, &mut r);
    }
    if r.has_errors() {
        return (None, r.finish());
    }
    (robot, r.finish())
}

/// Every joint must move some mass or inertia (its rotor's included): a joint whose effective
/// inertia `M_ii` vanishes makes `M(q)` singular and forward dynamics undefined. `M_ii` is
/// looked at in three poses, so that a joint which moves mass everywhere but at home passes;
/// it counts as zero below 64 eps of the largest diagonal entry, where `M` is singular in f64.
/// An error in a TOML description (a mass forgotten); in an imported URDF a warning, as
/// Pinocchio loads it (grippers and mimic fingers with massless links): M, C, G and inverse
/// dynamics are still defined.
fn check_effective_inertia(desc: &Description, robot: &Robot, r: &mut Reporter) {
    use crate::algo::mimic;
    let model = crate::algo::prepare::Model::new(robot);
    let n = robot.coordinates();
    let mut moves = vec![false; n];
    for pose in [0.0, 0.7, -1.3] {
        let q: Vec<f64> = (0..n).map(|i| pose * (1.0 + 0.37 * i as f64)).collect();
        let q = mimic::positions(&Numeric, &model, &q, 0);
        let m = crate::algo::mass_matrix(&Numeric, &model, &q);
        let m = mimic::square(&Numeric, &model, m, 0);
        let largest = (0..n).map(|i| m[i][i]).fold(0.0, f64::max);
        for (i, moved) in moves.iter_mut().enumerate() {
            *moved |= m[i][i] > 64.0 * f64::EPSILON * largest;
        }
    }
    let independent = robot.joints.iter().filter(|j| j.mimic.is_none());
    for (joint, _) in independent.zip(&moves).filter(|(_, m)| !**m) {
        let span = desc
            .joints
            .iter()
            .find(|j| j.name.value == joint.name)
            .map_or(desc.name.span.clone(), |j| j.name.span.clone());
        let message = format!(
            "joint {:?} moves no mass: its effective inertia M_ii is zero in every pose",
            joint.name
        );
        let hint = "give the links it moves a mass and inertia, or the joint an actuator rotor_inertia; without them M(q) is singular and forward dynamics undefined";
        match desc.format {
            Format::Toml => r.error(span, message).with_hint(hint),
            Format::Urdf => r
                .warning(
                    span,
                    format!("{message}, so M(q) is singular and forward dynamics not finite"),
                )
                .with_hint(hint),
        };
    }
}

fn robot_name(desc: &Description, r: &mut Reporter) -> String {
    let name = &desc.name;
    if name.value.len() > limits::MAX_NAME_LEN {
        r.error(
            name.span.clone(),
            format!(
                "the robot name is {} bytes long; the limit is {}",
                name.value.len(),
                limits::MAX_NAME_LEN
            ),
        );
        return String::new();
    }
    if ident::is_identifier(&name.value) {
        return name.value.clone();
    }
    let sanitised = ident::module_name(&name.value);
    match desc.format {
        Format::Toml => {
            r.error(
                name.span.clone(),
                format!(
                    "robot name {:?} is not a Rust identifier; it names the generated module",
                    name.value
                ),
            )
            .with_hint(format!(
                "use ASCII letters, digits and `_`, not starting with a digit and not a keyword, e.g. name = \"{sanitised}\""
            ));
        }
        Format::Urdf => {
            r.warning(
                name.span.clone(),
                format!(
                    "robot name {:?} is not a Rust identifier; the module is named `{sanitised}`",
                    name.value
                ),
            )
            .with_hint("choose another module name with the generator's module option");
        }
    }
    sanitised
}

/// A `[[frame]]` checked: its name, the link it is fixed on, its placement on that link.
struct ExtraFrame {
    name: String,
    link: String,
    placement: Transform,
}

/// `[[frame]]` tables: a usable name that no link or other frame has, a defined link, finite
/// numbers.
fn check_frames(
    desc: &Description,
    links: &BTreeMap<String, LinkInfo>,
    r: &mut Reporter,
) -> Vec<ExtraFrame> {
    let mut frames: Vec<ExtraFrame> = Vec::new();
    for (k, frame) in desc.frames.iter().enumerate() {
        let name = &frame.name;
        if !check_name_length(name, "frame", r) {
            continue;
        }
        let first = desc.frames[..k].iter().find(|f| f.name.value == name.value);
        if links.contains_key(&name.value) || first.is_some() {
            let d = r.error(
                name.span.clone(),
                format!("frame name {:?} is taken", name.value),
            );
            match first {
                Some(f) => d.with_hint(format!(
                    "another [[frame]] has it, at {}; every link is a frame already",
                    location(desc, f.name.span.clone())
                )),
                None => d.with_hint("a link has it, and every link is a frame already: name the [[frame]] otherwise"),
            };
            continue;
        }
        if !links.contains_key(&frame.link.value) {
            let d = r.error(
                frame.link.span.clone(),
                format!(
                    "frame {:?} is on link {:?}, which is not defined",
                    name.value, frame.link.value
                ),
            );
            let names: Vec<&str> = links.keys().map(String::as_str).collect();
            match crate::diag::closest_name(&frame.link.value, &names) {
                Some(best) => d.with_hint(format!("did you mean {best:?}?")),
                None => d.with_hint("give the name of the link the frame is fixed on"),
            };
            continue;
        }
        let xyz = finite3(&frame.xyz, "xyz", r);
        let rpy = finite3(&frame.rpy, "rpy", r);
        frames.push(ExtraFrame {
            name: name.value.clone(),
            link: frame.link.value.clone(),
            placement: Transform::new(geom::snap_rotation(geom::rpy(rpy)), xyz),
        });
    }
    frames
}

/// The `[[frame]]`s after the links' own frames, each on its link's body.
fn add_frames(robot: &mut Robot, extra: &[ExtraFrame]) {
    for f in extra {
        let link = robot
            .frames
            .iter()
            .find(|l| l.link == f.link)
            .map(|l| (l.joint, l.offset));
        if let Some((joint, offset)) = link {
            robot.frames.push(Frame {
                link: f.name.clone(),
                joint,
                offset: offset.then(&f.placement),
            });
        }
    }
}

/// What validation keeps of one link.
struct LinkInfo {
    index: usize,
    inertia: Inertia,
    /// The tensor is not physical on its own: judged once the bodies are merged.
    flaw: Option<Flaw>,
}

/// How far from physical a tensor may be, relative to the robot's largest tensor, and still
/// count as round-off: iCub's `-2.4e-35` moments are; a `-1.9` beside `1e9` is not (the
/// printed digits of a real tensor carry more than this, so a real error stays an error).
pub const ROUND_OFF: f64 = 1e-12;

/// Links whose tensors are not physical on their own, judged by what the dynamics of `robot`
/// (built with them as given) sees, in this order: fixed to the base, a link cannot affect a
/// fixed-base robot's dynamics; in a body (links joined by fixed joints, payloads) whose
/// summed tensor is physical, it is what that body is made of; off by round-off
/// ([`ROUND_OFF`] of the robot's largest tensor), it is moved to the nearest physical
/// tensor; with `repair`, so is any other. Each is a warning that says what was done; what
/// is left is an error. Returns whether a tensor changed (the robot must be built again).
fn settle_flaws(
    links: &mut BTreeMap<String, LinkInfo>,
    robot: &Robot,
    repair: bool,
    r: &mut Reporter,
) -> bool {
    let size = |m: Mat3| {
        geom::symmetric_eigenvalues(m)
            .iter()
            .map(|x| x.abs())
            .sum::<f64>()
    };
    let scale = (links.values()).fold(0.0f64, |s, l| s.max(size(l.inertia.inertia)));
    let mut flawed: Vec<(&String, &mut LinkInfo)> = (links.iter_mut())
        .filter(|(_, l)| l.flaw.is_some())
        .collect();
    flawed.sort_by_key(|(_, l)| l.index);
    let mut changed = false;
    for (name, info) in flawed {
        let Some(flaw) = info.flaw.take() else {
            continue;
        };
        let Some(frame) = robot.frames.iter().find(|f| f.link == **name) else {
            continue;
        };
        let body = match (frame.joint, robot.floating()) {
            (Some(b), _) => &robot.joints[b].body,
            (None, Some(base)) => base,
            (None, None) => {
                r.warning(
                flaw.span,
                format!(
                    "{}; the link is fixed to the base of this fixed-base robot, where no inertia affects the dynamics: accepted as given",
                    flaw.message
                ),
            )
            .with_hint("correct the tensor before giving the robot a floating base");
                continue;
            }
        };
        if unphysical(&body.inertia, "", &flaw.span).is_none() {
            let others: Vec<&str> = (robot.frames.iter())
                .filter(|f| f.joint == frame.joint && f.link != **name)
                .map(|f| f.link.as_str())
                .collect();
            let with = match others.as_slice() {
                [] => "its payload".to_owned(),
                links => format!("link {} (fixed joints)", quoted_list(links)),
            };
            r.warning(
                flaw.span,
                format!(
                    "{}; with {with} it forms one body whose tensor is physical, which is what the dynamics sees: accepted as given",
                    flaw.message
                ),
            );
            continue;
        }
        let after = geom::nearest_physical(info.inertia.inertia);
        let moments = fmt_moments(&geom::symmetric_eigenvalues(after));
        if flaw.amount <= ROUND_OFF * scale {
            r.warning(
                flaw.span,
                format!(
                    "{}; that is round-off beside the robot's largest tensor ({} kg m^2): replaced by the nearest physical tensor, principal moments {moments} kg m^2",
                    flaw.message,
                    number(scale)
                ),
            );
        } else if repair {
            r.warning(
                flaw.span,
                format!(
                    "{}; repaired (--repair-inertia): replaced by the nearest physical tensor, principal moments {moments} kg m^2",
                    flaw.message
                ),
            );
        } else {
            r.error(flaw.span, flaw.message).with_hint(format!(
                "{}; or use the nearest physical tensor: --repair-inertia, `Builder::repair_inertia()`, `robot!(.., repair_inertia = true)`",
                flaw.hint
            ));
            continue;
        }
        info.inertia.inertia = after;
        changed = true;
    }
    changed
}

/// Each remaining flaw as an error.
fn refuse_flaws(links: &mut BTreeMap<String, LinkInfo>, r: &mut Reporter) {
    let mut flaws: Vec<(usize, Flaw)> = (links.values_mut())
        .filter_map(|l| l.flaw.take().map(|f| (l.index, f)))
        .collect();
    flaws.sort_by_key(|(index, _)| *index);
    for (_, flaw) in flaws {
        r.error(flaw.span, flaw.message).with_hint(flaw.hint);
    }
}

/// `"a", "b" and "c"`.
fn quoted_list(names: &[&str]) -> String {
    let quoted: Vec<String> = names.iter().map(|n| format!("{n:?}")).collect();
    match quoted.split_last() {
        Some((last, [])) => last.clone(),
        Some((last, rest)) => format!("{} and {last}", rest.join(", ")),
        None => String::new(),
    }
}

/// What is wrong with a link's tensor that is not physical on its own.
struct Flaw {
    span: Span,
    message: String,
    hint: &'static str,
    /// How far its principal moments are from a rigid body's (kg m^2): the most negative
    /// moment's magnitude, or the triangle inequality's shortfall.
    amount: f64,
}

fn check_links(desc: &Description, r: &mut Reporter) -> BTreeMap<String, LinkInfo> {
    let mut links: BTreeMap<String, LinkInfo> = BTreeMap::new();
    for (index, link) in desc.links.iter().enumerate() {
        if !check_name_length(&link.name, "link", r) {
            continue;
        }
        let (inertia, flaw) = link
            .inertial
            .as_ref()
            .and_then(|i| read_inertial(i, &format!("link {:?}", link.name.value), r))
            .unwrap_or_default();
        if let Some(first) = links.get(&link.name.value) {
            r.error(
                link.name.span.clone(),
                format!("duplicate link name {:?}", link.name.value),
            )
            .with_hint(format!(
                "the first link of that name is at {}",
                location(desc, desc.links[first.index].name.span.clone())
            ));
            continue;
        }
        links.insert(
            link.name.value.clone(),
            LinkInfo {
                index,
                inertia,
                flaw,
            },
        );
    }
    links
}

fn check_name_length(name: &Sp<String>, what: &str, r: &mut Reporter) -> bool {
    if name.value.len() > limits::MAX_NAME_LEN {
        r.error(
            name.span.clone(),
            format!(
                "{what} name is {} bytes long; the limit is {}",
                name.value.len(),
                limits::MAX_NAME_LEN
            ),
        );
        return false;
    }
    if name.value.is_empty() {
        r.error(name.span.clone(), format!("empty {what} name"));
        return false;
    }
    if let Some(c) = name.value.chars().find(|c| c.is_control()) {
        r.error(
            name.span.clone(),
            format!(
                "{what} name {:?} contains the control character U+{:04X}",
                name.value, c as u32
            ),
        )
        .with_hint("names are one line of printable text");
        return false;
    }
    true
}

fn location(desc: &Description, span: Span) -> String {
    let (line, col) = desc.file.line_col(span.start);
    format!("{}:{line}:{col}", desc.file.path().display())
}

/// Checks mass properties and returns them in the link frame; a tensor no rigid body has is
/// an error.
pub(crate) fn check_inertial(i: &InertialDesc, what: &str, r: &mut Reporter) -> Option<Inertia> {
    let (inertia, flaw) = read_inertial(i, what, r)?;
    if let Some(flaw) = flaw {
        r.error(flaw.span, flaw.message).with_hint(flaw.hint);
        return None;
    }
    Some(inertia)
}

/// Mass properties in the link frame, and what keeps the tensor from being physical, if
/// anything; `None` (with errors) when they cannot be read as numbers at all.
fn read_inertial(
    i: &InertialDesc,
    what: &str,
    r: &mut Reporter,
) -> Option<(Inertia, Option<Flaw>)> {
    let mut ok = true;
    let mass = i.mass.value;
    if !mass.is_finite() {
        r.error(i.mass.span.clone(), format!("mass of {what} is {mass}"))
            .with_hint("write a finite number of kg");
        ok = false;
    } else if mass > limits::MAX_MAGNITUDE {
        out_of_range(&i.mass.span, "mass", &number(mass), r);
        ok = false;
    } else if mass < 0.0 {
        r.error(
            i.mass.span.clone(),
            format!("negative mass {} kg on {what}", number(mass)),
        )
        .with_hint("a mass is zero or positive, in kg");
        ok = false;
    }
    let com = finite3(&i.com, "com", r);
    let rpy = finite3(&i.rpy, "rpy", r);
    ok &= com.iter().chain(&rpy).all(|x| x.is_finite());
    let m = &i.inertia.matrix;
    for (row, spans) in m.iter().zip(&i.inertia.spans) {
        for (x, span) in row.iter().zip(spans) {
            if !x.is_finite() {
                r.error(span.clone(), format!("inertia entry of {what} is {x}"))
                    .with_hint("write a finite number of kg m^2");
                ok = false;
            } else if x.abs() > limits::MAX_MAGNITUDE {
                out_of_range(span, "inertia", &number(*x), r);
                ok = false;
            }
        }
    }
    if !ok {
        return None;
    }
    let scale = m.iter().flatten().fold(0.0f64, |acc, x| acc.max(x.abs()));
    for (a, b) in [(0, 1), (0, 2), (1, 2)] {
        if (m[a][b] - m[b][a]).abs() > 1e-12 * scale {
            r.error(
                i.inertia.spans[b][a].clone(),
                format!(
                    "inertia tensor of {what} is not symmetric: I[{b}][{a}] = {} but I[{a}][{b}] = {}",
                    number(m[b][a]),
                    number(m[a][b])
                ),
            )
            .with_hint("an inertia tensor is symmetric; write the same value on both sides of the diagonal");
            return None;
        }
    }
    let flaw = unphysical(m, what, &i.inertia.span);
    let r_inertia = geom::rpy(rpy);
    let inertia = Inertia {
        mass,
        com,
        inertia: geom::rotate_tensor(r_inertia, *m),
    };
    Some((inertia, flaw))
}

/// Why no rigid body has the tensor `m` (about its centre of mass, written at `span`), if
/// none has.
fn unphysical(m: &Mat3, what: &str, span: &Span) -> Option<Flaw> {
    let flaw = |message, hint, amount| Flaw {
        span: span.clone(),
        message,
        hint,
        amount,
    };
    let e = geom::symmetric_eigenvalues(*m);
    let size = e[0].abs() + e[1].abs() + e[2].abs();
    // A negative moment is refused unless it is the eigenvalue solver's own round-off: a
    // relative allowance would let 1e9-sized moments hide a negative one of -1.9.
    if e[0] < -64.0 * f64::EPSILON * size {
        return Some(flaw(
            format!(
                "inertia tensor of {what} is not positive semi-definite: its principal moments (eigenvalues) are {} kg m^2",
                fmt_moments(&e)
            ),
            "check the signs of the products of inertia (ixy, ixz, iyz) and that the tensor is about the centre of mass",
            -e[0],
        ));
    }
    // Printed tensors of rods and discs sit on the triangle's edge: allow the digits' error.
    if e[0] + e[1] < e[2] - 1e-9 * size {
        return Some(flaw(
            format!(
                "inertia tensor of {what} breaks the triangle inequality: principal moments {} kg m^2, and {} + {} = {} < {}",
                fmt_moments(&e),
                number(e[0]),
                number(e[1]),
                number(e[0] + e[1]),
                number(e[2])
            ),
            "no rigid body has these moments: each principal moment is at most the sum of the other two",
            e[2] - e[0] - e[1],
        ));
    }
    None
}

fn fmt_moments(e: &Vec3) -> String {
    format!("{}, {}, {}", number(e[0]), number(e[1]), number(e[2]))
}

fn finite3(v: &Sp<[f64; 3]>, what: &str, r: &mut Reporter) -> Vec3 {
    if v.value.iter().any(|x| !x.is_finite()) {
        r.error(
            v.span.clone(),
            format!("`{what}` has a non-finite entry: {:?}", v.value),
        )
        .with_hint("write finite numbers");
    } else if v.value.iter().any(|x| x.abs() > limits::MAX_MAGNITUDE) {
        out_of_range(&v.span, what, &format!("{:?}", v.value), r);
    }
    v.value
}

fn finite(v: &Sp<f64>, what: &str, r: &mut Reporter) -> Option<f64> {
    if !v.value.is_finite() {
        r.error(v.span.clone(), format!("`{what}` is {}", v.value))
            .with_hint("write a finite number");
        None
    } else if v.value.abs() > limits::MAX_MAGNITUDE {
        out_of_range(&v.span, what, &number(v.value), r);
        None
    } else {
        Some(v.value)
    }
}

/// A limit's value: beyond any robot's scale (`1e16`, `inf`: the usual ways to write "none")
/// it means no limit, with a warning.
fn limit_value(joint: &JointDesc, v: &Sp<f64>, what: &str, r: &mut Reporter) -> Option<f64> {
    if v.value.is_nan() || v.value.abs() <= limits::MAX_MAGNITUDE {
        return finite(v, what, r);
    }
    r.warning(
        v.span.clone(),
        format!(
            "joint {:?}: `{what}` = {} is beyond +-{:e}: read as no limit",
            joint.name.value,
            number(v.value),
            limits::MAX_MAGNITUDE
        ),
    )
    .with_hint("leave the limit out to say there is none");
    None
}

fn out_of_range(span: &Span, what: &str, value: &str, r: &mut Reporter) {
    r.error(
        span.clone(),
        format!("`{what}` = {value} is beyond +-{:e}", limits::MAX_MAGNITUDE),
    )
    .with_hint("dyngen works in SI units (m, kg, kg m^2, N, rad); no robot quantity is this large");
}

/// What validation keeps of one joint.
struct JointInfo {
    kind: Option<Kind>,
    axis: Vec3,
    pre: Transform,
    post: Transform,
    limits: Limits,
    actuator: Actuator,
    ident: String,
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum Kind {
    Moving(JointKind, bool),
    Fixed,
}

fn check_joints(
    desc: &Description,
    links: &BTreeMap<String, LinkInfo>,
    r: &mut Reporter,
) -> Vec<JointInfo> {
    let mut seen: BTreeMap<&str, &Sp<String>> = BTreeMap::new();
    let mut idents: BTreeMap<String, &Sp<String>> = BTreeMap::new();
    let mut out = Vec::new();
    for joint in &desc.joints {
        check_name_length(&joint.name, "joint", r);
        if let Some(first) = seen.get(joint.name.value.as_str()) {
            r.error(
                joint.name.span.clone(),
                format!("duplicate joint name {:?}", joint.name.value),
            )
            .with_hint(format!(
                "the first joint of that name is at {}",
                location(desc, first.span.clone())
            ));
        } else {
            seen.insert(&joint.name.value, &joint.name);
        }
        let kind = match joint.kind.value.as_str() {
            "revolute" => Some(Kind::Moving(JointKind::Revolute, false)),
            "continuous" => Some(Kind::Moving(JointKind::Revolute, true)),
            "prismatic" => Some(Kind::Moving(JointKind::Prismatic, false)),
            "fixed" => Some(Kind::Fixed),
            other => {
                r.error(
                    joint.kind.span.clone(),
                    format!("unsupported joint type {other:?} on joint {:?}", joint.name.value),
                )
                .with_hint("dyngen models fixed-base robots with revolute, continuous, prismatic and fixed joints");
                None
            }
        };
        let ident = ident::const_name(&joint.name.value);
        if matches!(kind, Some(Kind::Moving(..))) {
            if let Some(first) = idents.get(&ident).filter(|f| f.value != joint.name.value) {
                r.error(
                    joint.name.span.clone(),
                    format!(
                        "joint names {:?} and {:?} both become the constant `{ident}` in generated code",
                        first.value, joint.name.value
                    ),
                )
                .with_hint("rename one of them");
            } else {
                idents.insert(ident.clone(), &joint.name);
            }
        }
        for (end, what) in [(&joint.parent, "parent"), (&joint.child, "child")] {
            if !links.contains_key(&end.value) {
                let d = r.error(
                    end.span.clone(),
                    format!(
                        "joint {:?} names {what} link {:?}, which is not defined",
                        joint.name.value, end.value
                    ),
                );
                let names: Vec<&str> = links.keys().map(String::as_str).collect();
                match crate::diag::closest_name(&end.value, &names) {
                    Some(best) => d.with_hint(format!("did you mean {best:?}?")),
                    None => d.with_hint("define the link, or correct the name"),
                };
            }
        }
        if joint.parent.value == joint.child.value {
            r.error(
                joint.child.span.clone(),
                format!(
                    "joint {:?} connects link {:?} to itself",
                    joint.name.value, joint.child.value
                ),
            );
        }
        let (pre, post) = placement(&joint.placement, r);
        let axis = check_axis(desc, joint, r);
        let limits = check_limits(desc, joint, kind, r);
        let actuator = check_actuator(desc.format, joint, kind, r);
        out.push(JointInfo {
            kind,
            axis,
            pre,
            post,
            limits,
            actuator,
            ident,
        });
    }
    out
}

/// The constant transforms before and after the joint motion.
fn placement(p: &PlacementDesc, r: &mut Reporter) -> (Transform, Transform) {
    match p {
        PlacementDesc::Origin { xyz, rpy } => {
            let xyz = finite3(xyz, "xyz", r);
            let rpy = finite3(rpy, "rpy", r);
            (
                Transform::new(geom::snap_rotation(geom::rpy(rpy)), xyz),
                Transform::IDENTITY,
            )
        }
        PlacementDesc::Dh {
            convention,
            a,
            alpha,
            d,
            theta,
            ..
        } => {
            let a = finite(a, "a", r).unwrap_or(0.0);
            let alpha = finite(alpha, "alpha", r).unwrap_or(0.0);
            let d = finite(d, "d", r).unwrap_or(0.0);
            let theta = finite(theta, "theta", r).unwrap_or(0.0);
            let z = Transform::new(
                geom::snap_rotation(geom::elementary(&Numeric, 2, theta)),
                [0.0, 0.0, d],
            );
            let x = Transform::new(
                geom::snap_rotation(geom::elementary(&Numeric, 0, alpha)),
                [a, 0.0, 0.0],
            );
            match convention.value {
                DhConvention::Standard => (z, x),
                DhConvention::Modified => (x.then(&z), Transform::IDENTITY),
            }
        }
    }
}

fn check_axis(desc: &Description, joint: &JointDesc, r: &mut Reporter) -> Vec3 {
    let default = match (desc.format, &joint.placement) {
        (_, PlacementDesc::Dh { .. }) | (Format::Toml, _) => [0.0, 0.0, 1.0],
        (Format::Urdf, _) => [1.0, 0.0, 0.0],
    };
    let Some(axis) = &joint.axis else {
        return default;
    };
    let v = finite3(axis, "axis", r);
    let n = geom::norm(v);
    if !n.is_finite() {
        return default;
    }
    if n < 1e-12 {
        if joint.kind.value != "fixed" {
            r.error(
                axis.span.clone(),
                format!("joint {:?} has a zero axis", joint.name.value),
            )
            .with_hint("give the direction the joint turns about or slides along, e.g. [0, 0, 1]");
        }
        return default;
    }
    geom::scale(v, 1.0 / n)
}

fn check_limits(
    desc: &Description,
    joint: &JointDesc,
    kind: Option<Kind>,
    r: &mut Reporter,
) -> Limits {
    let l = &joint.limits;
    let mut out = Limits::default();
    let get = |v: &Option<Sp<f64>>, what, r: &mut Reporter| {
        v.as_ref().and_then(|v| limit_value(joint, v, what, r))
    };
    let lower = get(&l.lower, "lower", r);
    let upper = get(&l.upper, "upper", r);
    let velocity = get(&l.velocity, "velocity", r);
    let effort = get(&l.effort, "effort", r);
    if !matches!(kind, Some(Kind::Moving(..))) {
        return out;
    }
    let continuous = matches!(kind, Some(Kind::Moving(_, true)));
    if continuous && let Some(limit) = l.lower.as_ref().or(l.upper.as_ref()) {
        r.warning(
            limit.span.clone(),
            format!(
                "joint {:?} is continuous: its position limits are ignored",
                joint.name.value
            ),
        )
        .with_hint("make it `revolute` to keep the limits");
    }
    if continuous {
        // Ignored, so not checked either: no error about limits it has just been told are
        // ignored.
    } else if let (Some(lo), Some(hi)) = (lower, upper) {
        let empty = lo == hi && desc.format == Format::Urdf;
        if lo > hi || (lo == hi && desc.format == Format::Toml) {
            r.error(
                l.lower
                    .as_ref()
                    .map_or(joint.span.clone(), |s| s.span.clone()),
                format!(
                    "joint {:?}: lower limit {} is not below upper limit {}",
                    joint.name.value,
                    number(lo),
                    number(hi)
                ),
            )
            .with_hint("swap the limits, or remove them for an unbounded joint");
        } else if !empty {
            out.lower = Some(lo);
            out.upper = Some(hi);
        }
    } else {
        out.lower = lower;
        out.upper = upper;
    }
    for (value, spanned, what) in [
        (velocity, &l.velocity, "velocity"),
        (effort, &l.effort, "effort"),
    ] {
        match value {
            Some(v) if v > 0.0 => match what {
                "velocity" => out.velocity = Some(v),
                _ => out.effort = Some(v),
            },
            Some(v) if v == 0.0 && desc.format == Format::Urdf => {}
            Some(v) => {
                r.error(
                    spanned
                        .as_ref()
                        .map_or(joint.span.clone(), |s| s.span.clone()),
                    format!(
                        "joint {:?}: {what} limit {} is not positive",
                        joint.name.value,
                        number(v)
                    ),
                )
                .with_hint("a limit is a positive magnitude; remove it if there is none");
            }
            None => {}
        }
    }
    out
}

fn check_actuator(
    format: Format,
    joint: &JointDesc,
    kind: Option<Kind>,
    r: &mut Reporter,
) -> Actuator {
    let a = &joint.actuator;
    let mut out = Actuator::default();
    let given = [
        &a.gear_ratio,
        &a.rotor_inertia,
        &a.viscous,
        &a.coulomb,
        &a.coulomb_smoothing,
    ];
    if kind == Some(Kind::Fixed) {
        if let Some(v) = given
            .iter()
            .find_map(|v| v.as_ref())
            .filter(|v| v.value != 0.0)
        {
            if format == Format::Urdf {
                // A <dynamics> element written on every joint alike: Pinocchio ignores it.
                r.warning(
                    v.span.clone(),
                    format!(
                        "fixed joint {:?} has <dynamics>: ignored, a fixed joint does not move",
                        joint.name.value
                    ),
                )
                .with_hint("remove the <dynamics> element, or make the joint move");
            } else {
                r.error(
                    v.span.clone(),
                    format!("fixed joint {:?} has actuator parameters", joint.name.value),
                )
                .with_hint(
                    "a fixed joint has no motion to drive; remove them or make the joint move",
                );
            }
        }
        let drive = a.dc_motor.as_ref().map(|d| &d.span);
        if let Some(span) = drive.or(a.hydraulic.as_ref().map(|h| &h.span)) {
            r.error(
                span.clone(),
                format!("fixed joint {:?} has a drive", joint.name.value),
            )
            .with_hint(
                "a fixed joint has no motion to drive; remove the table or make the joint move",
            );
        }
        return out;
    }
    if let Some(n) = &a.gear_ratio {
        match finite(n, "gear_ratio", r) {
            Some(v) if v != 0.0 => out.gear_ratio = v,
            Some(_) => {
                r.error(n.span.clone(), "gear ratio 0")
                    .with_hint("the gear ratio is motor turns per joint turn, e.g. 100");
            }
            None => {}
        }
    }
    for (v, slot, what) in [
        (&a.rotor_inertia, &mut out.rotor_inertia, "rotor_inertia"),
        (&a.viscous, &mut out.viscous, "viscous"),
        (&a.coulomb, &mut out.coulomb, "coulomb"),
    ] {
        if let Some(v) = v {
            match finite(v, what, r) {
                Some(x) if x >= 0.0 => *slot = x,
                Some(x) => {
                    r.error(
                        v.span.clone(),
                        format!(
                            "negative {what} {} on joint {:?}",
                            number(x),
                            joint.name.value
                        ),
                    )
                    .with_hint("inertias and friction coefficients are zero or positive");
                }
                None => {}
            }
        }
    }
    if let Some(v) = &a.coulomb_smoothing {
        out.coulomb_smoothing = non_negative(v, "coulomb_smoothing", limits::MAX_MAGNITUDE, r);
        not_tiny(v, "coulomb_smoothing", r);
    }
    let moving = match kind {
        Some(Kind::Moving(k, _)) => Some(k),
        _ => None,
    };
    match (&a.dc_motor, &a.hydraulic) {
        (Some(_), Some(h)) => {
            r.error(
                h.span.clone(),
                format!(
                    "joint {:?} has both a DC motor and a hydraulic actuator",
                    joint.name.value
                ),
            )
            .with_hint("a joint has one drive: keep `dc_motor` or `hydraulic`");
        }
        (Some(d), None) => {
            if moving == Some(JointKind::Prismatic) {
                r.error(d.span.clone(), format!("prismatic joint {:?} has a DC motor", joint.name.value))
                    .with_hint("the DC-motor model drives a revolute joint; a linear joint takes `hydraulic`, or a plain force input without a drive table");
            }
            let resistance = positive(&d.resistance, "resistance", limits::MAX_MAGNITUDE, r);
            let torque_constant = positive(
                &d.torque_constant,
                "torque_constant",
                limits::MAX_MAGNITUDE,
                r,
            );
            let viscous = d.viscous.as_ref().map_or(0.0, |v| {
                non_negative(v, "viscous", limits::MAX_MAGNITUDE, r)
            });
            out.drive = Drive::DcMotor {
                resistance,
                torque_constant,
                viscous,
            };
        }
        (None, Some(h)) => {
            if moving == Some(JointKind::Revolute) {
                r.error(h.span.clone(), format!("revolute joint {:?} has a hydraulic piston", joint.name.value))
                    .with_hint("the hydraulic model drives a prismatic joint; a revolute joint takes `dc_motor`");
            }
            if let Some(n) = a.gear_ratio.as_ref().filter(|_| out.gear_ratio != 1.0) {
                r.error(n.span.clone(), "a hydraulic piston has no gear ratio")
                    .with_hint("the piston drives the joint directly; remove `gear_ratio`");
            }
            let opt = |v: &Option<Sp<f64>>, what: &str, r: &mut Reporter| {
                v.as_ref()
                    .map_or(0.0, |v| non_negative(v, what, limits::MAX_MAGNITUDE, r))
            };
            out.drive = Drive::Hydraulic {
                piston_area: positive(&h.piston_area, "piston_area", limits::MAX_MAGNITUDE, r),
                piston_mass: opt(&h.piston_mass, "piston_mass", r),
                leakage: opt(&h.leakage, "leakage", r),
                bulk_modulus: positive(&h.bulk_modulus, "bulk_modulus", MAX_BULK_MODULUS, r),
                volume: positive(&h.volume, "volume", limits::MAX_MAGNITUDE, r),
                flow_gain: positive(&h.flow_gain, "flow_gain", limits::MAX_MAGNITUDE, r),
                pressure_gain: opt(&h.pressure_gain, "pressure_gain", r),
            };
        }
        (None, None) => {}
    }
    out
}

/// Oil is about 1.5e9 Pa, steel 1.6e11: the bulk modulus is the one quantity allowed past
/// `limits::MAX_MAGNITUDE`.
const MAX_BULK_MODULUS: f64 = 1e12;

/// A drive parameter that must be finite and above zero (a missing one was reported by the
/// front end, and becomes 1 so that validation goes on).
fn positive(v: &Option<Sp<f64>>, what: &str, max: f64, r: &mut Reporter) -> f64 {
    let Some(v) = v else { return 1.0 };
    let x = non_negative(v, what, max, r);
    if x == 0.0 && v.value == 0.0 {
        r.error(v.span.clone(), format!("`{what}` is 0"))
            .with_hint("this drive parameter divides or scales the model; give its measured value");
    }
    if x > 0.0 { not_tiny(v, what, r) } else { x }
}

/// A value that divides the model (a drive parameter, a friction smoothing width) is zero or
/// at least [`limits::MIN_DIVISOR`]: `resistance = 1e-300` would make the state model's
/// constants infinite, a smoothing of 1e-200 square to zero.
fn not_tiny(v: &Sp<f64>, what: &str, r: &mut Reporter) -> f64 {
    if v.value > 0.0 && v.value < limits::MIN_DIVISOR {
        r.error(
            v.span.clone(),
            format!("`{what}` = {:e} is below {:e}", v.value, limits::MIN_DIVISOR),
        )
        .with_hint("it divides the model, whose constants would overflow; check the units (SI: ohm, N m/A, m^2, Pa, m^3, m/s or rad/s)");
        return 1.0;
    }
    v.value
}

fn non_negative(v: &Sp<f64>, what: &str, max: f64, r: &mut Reporter) -> f64 {
    if !v.value.is_finite() {
        r.error(v.span.clone(), format!("`{what}` is {}", v.value))
            .with_hint("write a finite number");
        0.0
    } else if v.value.abs() > max {
        r.error(
            v.span.clone(),
            format!("`{what}` = {} is beyond {max:e}", number(v.value)),
        )
        .with_hint("drive parameters are in SI units (ohm, N m/A, m^2, Pa, m^3)");
        0.0
    } else if v.value < 0.0 {
        r.error(
            v.span.clone(),
            format!("`{what}` is negative ({})", v.value),
        )
        .with_hint("drive parameters are zero or positive");
        0.0
    } else {
        v.value
    }
}

/// The tree's shape: the root link and, for each link, its child joints in file order.
struct Tree {
    root: usize,
    children: BTreeMap<usize, Vec<usize>>,
}

fn check_tree(
    desc: &Description,
    links: &BTreeMap<String, LinkInfo>,
    joints: &[JointInfo],
    r: &mut Reporter,
) -> Option<Tree> {
    let mut parent_of: BTreeMap<usize, usize> = BTreeMap::new();
    let mut children: BTreeMap<usize, Vec<usize>> = BTreeMap::new();
    let mut connected = true;
    for (j, joint) in desc.joints.iter().enumerate() {
        let (Some(p), Some(c)) = (
            links.get(&joint.parent.value),
            links.get(&joint.child.value),
        ) else {
            connected = false;
            continue;
        };
        if joints[j].kind.is_none() {
            connected = false;
        }
        if let Some(&first) = parent_of.get(&c.index) {
            r.error(
                joint.child.span.clone(),
                format!(
                    "link {:?} has two parents: joints {:?} and {:?}",
                    joint.child.value, desc.joints[first].name.value, joint.name.value
                ),
            )
            .with_hint("a link is the child of one joint; closed chains are described as parallel mechanisms");
            connected = false;
            continue;
        }
        parent_of.insert(c.index, j);
        children.entry(p.index).or_default().push(j);
    }
    if !connected || desc.links.is_empty() {
        return None;
    }
    let roots: Vec<usize> = links
        .values()
        .map(|l| l.index)
        .filter(|i| !parent_of.contains_key(i))
        .collect();
    let mut sorted_roots = roots.clone();
    sorted_roots.sort_unstable();
    match sorted_roots.as_slice() {
        [] => {
            let first = &desc.joints[0];
            r.error(first.span.clone(), "every link is the child of a joint, so the joints form a cycle and there is no base link")
                .with_hint("the base link is the one link that is no joint's child");
            None
        }
        [root] => {
            let root = *root;
            let mut reached = vec![false; desc.joints.len()];
            let mut stack = vec![root];
            while let Some(l) = stack.pop() {
                for &j in children.get(&l).into_iter().flatten() {
                    reached[j] = true;
                    stack.push(links[&desc.joints[j].child.value].index);
                }
            }
            let cycle: Vec<String> = desc
                .joints
                .iter()
                .zip(&reached)
                .filter(|(_, reached)| !**reached)
                .map(|(j, _)| format!("{:?}", j.name.value))
                .collect();
            if let Some(first) = desc.joints.iter().zip(&reached).find(|(_, r)| !**r) {
                r.error(
                    first.0.span.clone(),
                    format!(
                        "joints {} form a cycle not connected to the base link {:?}",
                        cycle.join(", "),
                        desc.links[root].name.value
                    ),
                )
                .with_hint("a robot description is a tree; remove one joint of the cycle");
                return None;
            }
            Some(Tree { root, children })
        }
        many => {
            let names: Vec<String> = many
                .iter()
                .map(|&i| format!("{:?}", desc.links[i].name.value))
                .collect();
            for &i in &many[1..] {
                r.error(
                    desc.links[i].name.span.clone(),
                    format!(
                        "link {:?} is not connected to the tree: links {} are all without a parent joint",
                        desc.links[i].name.value,
                        names.join(", ")
                    ),
                )
                .with_hint(format!("connect it with a joint, or remove it; the base link is {}", names[0]));
            }
            None
        }
    }
}

struct LoadInfo {
    link: usize,
    inertia: Option<Inertia>,
    force: Option<(Vec3, Vec3)>,
    span: Span,
}

fn check_loads(
    desc: &Description,
    links: &BTreeMap<String, LinkInfo>,
    r: &mut Reporter,
) -> Vec<LoadInfo> {
    let mut out = Vec::new();
    for load in &desc.loads {
        let link = links.get(&load.link.value);
        if link.is_none() {
            r.error(
                load.link.span.clone(),
                format!("load on link {:?}, which is not defined", load.link.value),
            );
        }
        let what = format!("the load on {:?}", load.link.value);
        let inertia = load
            .inertial
            .as_ref()
            .and_then(|i| check_inertial(i, &what, r));
        let force = load
            .force
            .as_ref()
            .map(|f| (finite3(&f.force, "force", r), finite3(&f.point, "point", r)));
        if let Some(link) = link {
            out.push(LoadInfo {
                link: link.index,
                inertia,
                force,
                span: load.span.clone(),
            });
        }
    }
    out
}

/// What the checked parts of a description hold: its links, joints, tree and loads, and
/// whether the root link floats.
#[derive(Clone, Copy)]
struct Shape<'a> {
    links: &'a BTreeMap<String, LinkInfo>,
    joints: &'a [JointInfo],
    tree: &'a Tree,
    loads: &'a [LoadInfo],
    floating: bool,
}

/// Whether the robot has a floating base: `[robot] base = "floating"`, or the caller's
/// `--base floating` (which wins over the file's `"fixed"`).
fn floating_base(desc: &Description, asked: bool, r: &mut Reporter) -> bool {
    let Some(base) = &desc.base else {
        return asked;
    };
    match base.value.as_str() {
        "floating" => true,
        "fixed" => asked,
        other => {
            r.error(
                base.span.clone(),
                format!("unknown base {other:?}: a base is \"fixed\" or \"floating\""),
            )
            .with_hint("write base = \"floating\" for a legged robot or humanoid (a free-flyer root), or leave it out for a robot bolted to the world");
            asked
        }
    }
}

fn build(
    desc: &Description,
    name: &str,
    gravity: Vec3,
    shape: &Shape<'_>,
    r: &mut Reporter,
) -> Option<Robot> {
    let Shape {
        links,
        joints,
        tree,
        loads,
        floating,
    } = *shape;
    let inertia_of = |link: usize| -> Inertia {
        let mut i = links[&desc.links[link].name.value].inertia;
        for load in loads.iter().filter(|l| l.link == link) {
            if let Some(p) = &load.inertia {
                i = i.combined(p);
            }
        }
        i
    };
    let mut model_joints: Vec<Joint> = Vec::new();
    let mut frames: Vec<Frame> = Vec::new();
    let mut frame_of_link: BTreeMap<usize, (Option<usize>, Transform)> = BTreeMap::new();
    // Depth-first pre-order, children in file order. Each entry is a link to visit, the body
    // that carries its parent link, that link's offset on it, and the joint leading here.
    let mut base_body = Inertia::default();
    let mut stack = vec![(tree.root, None, Transform::IDENTITY, None)];
    while let Some((link, parent_body, parent_offset, via)) = stack.pop() {
        let (body, offset) = match via.map(|j: usize| (j, &joints[j])) {
            None => (None, Transform::IDENTITY),
            Some((_, info)) if info.kind == Some(Kind::Fixed) => {
                (parent_body, parent_offset.then(&info.pre).then(&info.post))
            }
            Some((j, info)) => {
                let Some(Kind::Moving(kind, continuous)) = info.kind else {
                    return None;
                };
                let jd = &desc.joints[j];
                model_joints.push(Joint {
                    name: jd.name.value.clone(),
                    ident: info.ident.clone(),
                    kind,
                    continuous,
                    parent: parent_body,
                    placement: parent_offset.then(&info.pre),
                    axis: info.axis,
                    limits: info.limits,
                    actuator: info.actuator,
                    body: Inertia::default(),
                    link: jd.child.value.clone(),
                    mimic: None,
                });
                (Some(model_joints.len() - 1), info.post)
            }
        };
        frame_of_link.insert(link, (body, offset));
        frames.push(Frame {
            link: desc.links[link].name.value.clone(),
            joint: body,
            offset,
        });
        let here = inertia_of(link).transformed(&offset);
        match body {
            Some(b) => model_joints[b].body = model_joints[b].body.combined(&here),
            None => base_body = base_body.combined(&here),
        }
        for &j in tree.children.get(&link).into_iter().flatten().rev() {
            let child = links[&desc.joints[j].child.value].index;
            stack.push((child, body, offset, Some(j)));
        }
    }
    for load in loads
        .iter()
        .filter(|l| !floating && l.inertia.is_some() && frame_of_link[&l.link].0.is_none())
    {
        r.warning(
            load.span.clone(),
            "a payload on the fixed base has no effect on the dynamics",
        );
    }
    let mut forces = Vec::new();
    for load in loads {
        let Some((force, point)) = load.force else {
            continue;
        };
        match frame_of_link[&load.link] {
            _ if floating => {
                r.error(
                    load.span.clone(),
                    "a constant force on a floating-base robot is not supported yet",
                )
                .with_hint("remove the force, or describe the robot with a fixed base; a floating base carries payloads (mass and inertia) but not constant forces");
            }
            (Some(joint), offset) => forces.push(PointForce {
                joint,
                point: offset.apply(point),
                force,
            }),
            (None, _) => {
                r.warning(
                    load.span.clone(),
                    "a force on the fixed base has no effect on the dynamics",
                );
            }
        }
    }
    if model_joints.is_empty() && !floating {
        r.error(desc.name.span.clone(), "the robot has no moving joints")
            .with_hint("add a revolute, continuous or prismatic joint, or float the base (`--base floating`: a free rigid body, a quadrotor)");
        return None;
    }
    couple_mimics(desc, &mut model_joints, r);
    let base = if floating {
        let why = "on a floating-base robot";
        refuse_drives(desc, &model_joints, why, "give the robot a fixed base", r);
        if base_body.mass <= 0.0 {
            let root = &desc.links[tree.root];
            r.error(
                root.name.span.clone(),
                format!(
                    "the floating base (link {:?} and the links fixed to it) has no mass",
                    root.name.value
                ),
            )
            .with_hint("give the root link an <inertial> (TOML: mass and inertia): a free body without mass has no dynamics");
        }
        Base::Floating {
            body: base_body,
            link: desc.links[tree.root].name.value.clone(),
        }
    } else {
        Base::Fixed
    };
    Some(Robot {
        name: name.to_owned(),
        source: desc.file.path().to_path_buf(),
        gravity,
        joints: model_joints,
        frames,
        forces,
        base,
    })
}

/// Resolves each `<mimic>` to the moving joint it follows. A mimic of an unknown or fixed
/// joint, of itself or of another mimic (a chain), a multiplier or offset that is not finite,
/// and drive models on a robot with mimics are located errors; a `<mimic>` on a fixed joint
/// (Talos's grippers have them) is ignored with a warning, as Pinocchio ignores it.
fn couple_mimics(desc: &Description, joints: &mut [Joint], r: &mut Reporter) {
    let index = |name: &str| joints.iter().position(|j| j.name == name);
    let mut coupled = Vec::new();
    for jd in &desc.joints {
        let Some(mimic) = &jd.mimic else { continue };
        let Some(this) = index(&jd.name.value) else {
            r.warning(
                mimic.span.clone(),
                format!("fixed joint {:?} has a <mimic>: ignored, as a fixed joint has no coordinate to couple", jd.name.value),
            )
            .with_hint("remove the <mimic>, or make the joint revolute, continuous or prismatic");
            continue;
        };
        let master = &mimic.joint;
        let Some(leader) = index(&master.value) else {
            let d = r.error(
                master.span.clone(),
                match desc.joints.iter().any(|j| j.name.value == master.value) {
                    true => format!(
                        "joint {:?} mimics joint {:?}, which is fixed",
                        jd.name.value, master.value
                    ),
                    false => format!(
                        "joint {:?} mimics joint {:?}, which is not defined",
                        jd.name.value, master.value
                    ),
                },
            );
            let names: Vec<&str> = joints.iter().map(|j| j.name.as_str()).collect();
            let suffixed = names.iter().find(|n| n.ends_with(master.value.as_str()));
            match crate::diag::closest_name(&master.value, &names).or(suffixed.copied()) {
                Some(best) => d.with_hint(format!("name a moving joint: did you mean {best:?}?")),
                None => d.with_hint("name a revolute, continuous or prismatic joint"),
            };
            continue;
        };
        if leader == this {
            r.error(
                master.span.clone(),
                format!("joint {:?} mimics itself", jd.name.value),
            )
            .with_hint("name the joint it follows, or remove the <mimic>");
            continue;
        }
        let second = (desc.joints.iter().find(|j| j.name.value == master.value))
            .and_then(|j| j.mimic.as_ref());
        if second.is_some_and(|s| s.joint.value == jd.name.value) {
            r.error(
                master.span.clone(),
                format!(
                    "joints {:?} and {:?} mimic each other",
                    jd.name.value, master.value
                ),
            )
            .with_hint("make one of them a coordinate: remove its <mimic>");
            continue;
        }
        if let Some(second) = second {
            r.error(
                master.span.clone(),
                format!(
                    "joint {:?} mimics joint {:?}, which mimics joint {:?}: a chain of mimics is not supported",
                    jd.name.value, master.value, second.joint.value
                ),
            )
            .with_hint(format!("make {:?} follow {:?} directly (multiply the multipliers, and fold the offsets)", jd.name.value, second.joint.value));
            continue;
        }
        let finite = |x: &Option<Sp<f64>>, default: f64, what: &str, r: &mut Reporter| match x {
            Some(v) if !v.value.is_finite() => {
                r.error(
                    v.span.clone(),
                    format!(
                        "the mimic's {what} of joint {:?} is not finite",
                        jd.name.value
                    ),
                );
                None
            }
            Some(v) => Some(v.value),
            None => Some(default),
        };
        let multiplier = finite(&mimic.multiplier, 1.0, "multiplier", r);
        let offset = finite(&mimic.offset, 0.0, "offset", r);
        if let (Some(multiplier), Some(offset)) = (multiplier, offset) {
            coupled.push((
                this,
                Mimic {
                    joint: leader,
                    multiplier,
                    offset,
                },
            ));
        }
    }
    if let Some(&(first, _)) = coupled.first() {
        let why = format!("with mimic joints (here {:?})", joints[first].name);
        refuse_drives(desc, joints, &why, "remove the mimics", r);
    }
    for (this, mimic) in coupled {
        joints[this].mimic = Some(mimic);
    }
}

/// Every joint that names a drive, refused: the drive models (paper 004's state
/// `x = (q, qd, p)`) are written for a fixed base without mimics; `why` says what the robot
/// has, `instead` the other way out.
fn refuse_drives(desc: &Description, joints: &[Joint], why: &str, instead: &str, r: &mut Reporter) {
    for joint in joints.iter().filter(|j| j.actuator.drive != Drive::Torque) {
        let span = desc
            .joints
            .iter()
            .find(|j| j.name.value == joint.name)
            .map_or(desc.name.span.clone(), |j| j.name.span.clone());
        r.error(
            span,
            format!(
                "joint {:?} names a drive; {why} drives are not supported yet",
                joint.name
            ),
        )
        .with_hint(format!(
            "leave out the drive (the joint is then torque-driven), or {instead}"
        ));
    }
}
