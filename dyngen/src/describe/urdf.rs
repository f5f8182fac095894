//! The URDF front end: reads a URDF file into a [`Description`], keeping spans.
//!
//! Only what dynamics needs is read: links' `<inertial>`, joints' type, parent, child,
//! `<origin>`, `<axis>`, `<limit>`, `<dynamics>` and `<mimic>`. Visual, collision, transmission
//! and simulator elements are ignored. URDF semantics: the joint origin is in the parent link
//! frame, the axis in the joint frame (default `1 0 0`), and the inertial origin and tensor in
//! the link frame; `rpy` is fixed-axis roll, pitch, yaw (`R = Rz(y) Ry(p) Rx(r)`).

use super::*;
use crate::diag::{Diagnostics, Reporter};
use crate::limits;
use roxmltree::{Document, Node};

/// Parses a URDF description: the description, or `None` when the file could not be read as
/// a robot at all, and every problem found.
pub fn parse(file: Arc<SourceFile>) -> (Option<Description>, Diagnostics) {
    let mut r = Reporter::new(file.clone());
    if let Some(tag) = crowded_tag(file.text()) {
        r.error(
            tag..tag + 1,
            format!(
                "this element has more than {} attributes",
                limits::MAX_XML_ATTRIBUTES
            ),
        )
        .with_hint("a URDF element has a handful of attributes; the file is damaged or not URDF");
        return (None, r.finish());
    }
    let doc = match Document::parse(file.text()) {
        Ok(doc) => doc,
        Err(error) => {
            let pos = error.pos();
            let offset = file.offset_of(pos.row as usize, pos.col as usize);
            r.error(offset..offset, format!("malformed XML: {error}"))
                .with_hint("a URDF file is an XML document with a <robot> root element");
            return (None, r.finish());
        }
    };
    let robot = doc.root_element();
    if robot.tag_name().name() != "robot" {
        r.error(
            robot.range(),
            format!(
                "the root element is <{}>, expected <robot>",
                robot.tag_name().name()
            ),
        );
        return (None, r.finish());
    }
    if let Some(node) = doc.descendants().find(|n| unexpanded_xacro(*n)) {
        r.error(
            node.range(),
            "this is an unexpanded xacro file: xacro macros, properties and `${...}` substitutions are not URDF",
        )
        .with_hint("expand it first: `xacro robot.urdf.xacro -o robot.urdf`, then give dyngen robot.urdf");
        return (None, r.finish());
    }
    let name = robot_name(robot, &file, &mut r);
    let mut links = Vec::new();
    let mut joints = Vec::new();
    for node in robot.children().filter(Node::is_element) {
        if let Some(namespace) = node.tag_name().namespace() {
            r.warning(
                node.range(),
                format!(
                    "<{}> is in namespace {namespace:?}, not URDF: ignored",
                    node.tag_name().name()
                ),
            );
            continue;
        }
        match node.tag_name().name() {
            "link" => {
                if let Some(link) = read_link(node, &mut r) {
                    links.push(link);
                }
            }
            "joint" => {
                if let Some(joint) = read_joint(node, &mut r) {
                    joints.push(joint);
                }
            }
            _ => {}
        }
    }
    if links.is_empty() && !r.has_errors() {
        r.error(robot.range(), "the robot has no <link> elements");
    }
    let description = name.map(|name| Description {
        file,
        format: Format::Urdf,
        name,
        gravity: None,
        base: None,
        links,
        joints,
        loads: Vec::new(),
        frames: Vec::new(),
    });
    (description, r.finish())
}

/// The offset of the first tag with more than [`limits::MAX_XML_ATTRIBUTES`] attributes, by
/// one linear scan: the XML parser's duplicate-attribute check is quadratic in an element's
/// attributes (358k of them never finish). Counts the `=` outside quotes inside `<...>`,
/// skipping comments and CDATA.
fn crowded_tag(text: &str) -> Option<usize> {
    let bytes = text.as_bytes();
    let (mut i, mut tag, mut count, mut quote) = (0, None, 0, None);
    while i < bytes.len() {
        let rest = &bytes[i..];
        match (tag, quote, bytes[i]) {
            (None, _, b'<') if rest.starts_with(b"<!--") => {
                i += text[i..].find("-->").map_or(bytes.len(), |e| e + 3);
                continue;
            }
            (None, _, b'<') if rest.starts_with(b"<![CDATA[") => {
                i += text[i..].find("]]>").map_or(bytes.len(), |e| e + 3);
                continue;
            }
            (None, _, b'<') => (tag, count) = (Some(i), 0),
            (Some(_), None, b'"' | b'\'') => quote = Some(bytes[i]),
            (Some(_), Some(q), c) if c == q => quote = None,
            (Some(_), None, b'=') => {
                count += 1;
                if count > limits::MAX_XML_ATTRIBUTES {
                    return tag;
                }
            }
            (Some(_), None, b'>') => tag = None,
            _ => {}
        }
        i += 1;
    }
    None
}

fn read_link(node: Node<'_, '_>, r: &mut Reporter) -> Option<LinkDesc> {
    let name = required_attr(node, "name", r)?;
    let inertial = unique(node, "inertial", r).and_then(|i| read_inertial(i, r));
    Some(LinkDesc {
        name,
        inertial,
        span: node.range(),
    })
}

fn read_inertial(node: Node<'_, '_>, r: &mut Reporter) -> Option<InertialDesc> {
    let (com, rpy) = read_origin(node, r);
    let mass = match unique(node, "mass", r) {
        Some(m) => number_attr(m, "value", r, true)?,
        None => {
            r.error(node.range(), "<inertial> without <mass value=\"...\"/>");
            return None;
        }
    };
    let inertia = match unique(node, "inertia", r) {
        Some(i) => {
            let mut matrix = [[0.0; 3]; 3];
            let mut spans: [[Span; 3]; 3] =
                std::array::from_fn(|_| std::array::from_fn(|_| i.range()));
            let mut ok = true;
            for (key, a, b) in INERTIA_KEYS {
                match number_attr(i, key, r, a == b) {
                    Some(x) => {
                        matrix[a][b] = x.value;
                        matrix[b][a] = x.value;
                        spans[a][b] = x.span.clone();
                        spans[b][a] = x.span;
                    }
                    None if a == b || attribute(i, key).is_some() => ok = false,
                    None => {}
                }
            }
            if !ok {
                return None;
            }
            InertiaDesc {
                matrix,
                spans,
                span: i.range(),
            }
        }
        None => InertiaDesc::zero(node.range()),
    };
    Some(InertialDesc {
        mass,
        com,
        rpy,
        inertia,
        span: node.range(),
    })
}

fn read_joint(node: Node<'_, '_>, r: &mut Reporter) -> Option<JointDesc> {
    let name = required_attr(node, "name", r);
    let kind = required_attr(node, "type", r);
    let parent = link_ref(node, "parent", r);
    let child_link = link_ref(node, "child", r);
    let (xyz, rpy) = read_origin(node, r);
    let axis = unique(node, "axis", r).and_then(|a| vector_attr(a, "xyz", r));
    let mut limits = LimitsDesc::default();
    if let Some(l) = unique(node, "limit", r) {
        limits.lower = number_attr(l, "lower", r, false);
        limits.upper = number_attr(l, "upper", r, false);
        limits.velocity = number_attr(l, "velocity", r, false);
        limits.effort = number_attr(l, "effort", r, false);
    }
    let mut actuator = ActuatorDesc::default();
    if let Some(d) = unique(node, "dynamics", r) {
        actuator.viscous = number_attr(d, "damping", r, false);
        actuator.coulomb = number_attr(d, "friction", r, false);
    }
    let mimic = match unique(node, "mimic", r) {
        Some(m) => Some(MimicDesc {
            joint: required_attr(m, "joint", r)?,
            multiplier: number_attr(m, "multiplier", r, false),
            offset: number_attr(m, "offset", r, false),
            span: m.range(),
        }),
        None => None,
    };
    Some(JointDesc {
        name: name?,
        kind: kind?,
        parent: parent?,
        child: child_link?,
        placement: PlacementDesc::Origin { xyz, rpy },
        axis,
        limits,
        actuator,
        mimic,
        span: node.range(),
    })
}

/// `<origin xyz="..." rpy="..."/>` below `node`; both default to zero.
fn read_origin(node: Node<'_, '_>, r: &mut Reporter) -> (Sp<[f64; 3]>, Sp<[f64; 3]>) {
    let zero = |span: Span| Sp::new([0.0; 3], span);
    match unique(node, "origin", r) {
        Some(o) => (
            vector_attr(o, "xyz", r).unwrap_or_else(|| zero(o.range())),
            vector_attr(o, "rpy", r).unwrap_or_else(|| zero(o.range())),
        ),
        None => (zero(node.range()), zero(node.range())),
    }
}

fn link_ref(node: Node<'_, '_>, tag: &str, r: &mut Reporter) -> Option<Sp<String>> {
    match unique(node, tag, r) {
        Some(c) => required_attr(c, "link", r),
        None => {
            r.error(
                node.range(),
                format!("<joint> without <{tag} link=\"...\"/>"),
            );
            None
        }
    }
}

/// The one `<tag>` child of `node`; a second one is an error (URDF allows one).
fn unique<'a, 'i>(node: Node<'a, 'i>, tag: &str, r: &mut Reporter) -> Option<Node<'a, 'i>> {
    let mut found = node.children().filter(|c| {
        c.is_element() && c.tag_name().namespace().is_none() && c.tag_name().name() == tag
    });
    let first = found.next();
    if let Some(second) = found.next() {
        r.error(
            second.range(),
            format!("a second <{tag}> in <{}>", node.tag_name().name()),
        )
        .with_hint(format!(
            "a <{}> has at most one <{tag}>; remove one",
            node.tag_name().name()
        ));
    }
    first
}

/// The attribute `key` in no namespace: `q:name` is not `name`.
fn attribute<'a, 'i>(node: Node<'a, 'i>, key: &str) -> Option<roxmltree::Attribute<'a, 'i>> {
    node.attributes()
        .find(|a| a.namespace().is_none() && a.name() == key)
}

/// An element in xacro's namespace, or an attribute with a `${...}` substitution.
fn unexpanded_xacro(node: Node<'_, '_>) -> bool {
    node.is_element()
        && (node
            .tag_name()
            .namespace()
            .is_some_and(|ns| ns.ends_with("wiki/xacro"))
            || node.attributes().any(|a| a.value().contains("${")))
}

/// The `<robot>`'s name, or, as Pinocchio does without one, the file's stem with a warning.
fn robot_name(robot: Node<'_, '_>, file: &SourceFile, r: &mut Reporter) -> Option<Sp<String>> {
    if let Some(a) = attribute(robot, "name") {
        return Some(Sp::new(a.value().to_string(), a.range_value()));
    }
    let stem = file
        .path()
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned());
    let Some(stem) = stem.filter(|s| !s.is_empty()) else {
        return required_attr(robot, "name", r);
    };
    let tag = robot.range().start..robot.range().start + "<robot".len();
    r.warning(
        tag.clone(),
        format!("<robot> without the `name` attribute: named {stem:?} after the file"),
    )
    .with_hint("give the robot a name: <robot name=\"...\">");
    Some(Sp::new(stem, tag))
}

fn required_attr(node: Node<'_, '_>, key: &str, r: &mut Reporter) -> Option<Sp<String>> {
    match attribute(node, key) {
        Some(a) => Some(Sp::new(a.value().to_string(), a.range_value())),
        None => {
            r.error(
                node.range(),
                format!("<{}> without the `{key}` attribute", node.tag_name().name()),
            );
            None
        }
    }
}

fn number_attr(node: Node<'_, '_>, key: &str, r: &mut Reporter, required: bool) -> Option<Sp<f64>> {
    let Some(a) = attribute(node, key) else {
        if required {
            r.error(
                node.range(),
                format!("<{}> without the `{key}` attribute", node.tag_name().name()),
            );
        }
        return None;
    };
    match a.value().trim().parse::<f64>() {
        Ok(x) => Some(Sp::new(x, a.range_value())),
        Err(_) => {
            r.error(
                a.range_value(),
                format!("`{key}` = \"{}\" is not a number", a.value()),
            );
            None
        }
    }
}

fn vector_attr(node: Node<'_, '_>, key: &str, r: &mut Reporter) -> Option<Sp<[f64; 3]>> {
    let a = attribute(node, key)?;
    let parts: Vec<&str> = a.value().split_whitespace().collect();
    let numbers: Result<Vec<f64>, _> = parts.iter().map(|p| p.parse::<f64>()).collect();
    match numbers {
        Ok(v) if v.len() == 3 => Some(Sp::new([v[0], v[1], v[2]], a.range_value())),
        _ => {
            r.error(
                a.range_value(),
                format!("`{key}` = \"{}\" is not three numbers", a.value()),
            )
            .with_hint("write three numbers separated by spaces, e.g. xyz=\"0 0 0.1\"");
            None
        }
    }
}
