//! The TOML front end: reads a robot description into a [`Description`], keeping spans,
//! with the shared reader of [`super::reader`]. The format is documented in `docs/FORMAT.md`.

use super::reader::TableReader;
use super::units::Dimension;
use super::*;
use crate::diag::Reporter;

/// Reads a robot description from its parsed document, `doc` being the top level (see
/// `crate::load`, which parses the text once and decides what it describes).
pub(crate) fn read(
    doc: &mut TableReader<'_, '_>,
    r: &mut Reporter,
    file: Arc<SourceFile>,
) -> Option<Description> {
    let (name, gravity, base) = match doc.table("robot", r) {
        Some(mut robot) => {
            let name = robot.string("name", r);
            let gravity = robot.vec3("gravity", Dimension::Acceleration, r);
            let base = robot.optional_string("base", r);
            robot.finish(r);
            (name, gravity, base)
        }
        None => {
            r.error(doc.span.start..doc.span.start, "missing [robot] table")
                .with_hint("start the file with\n[robot]\nname = \"my_robot\"\n(or, for a parallel mechanism, with a [mechanism] table: see docs/FORMAT.md)");
            (None, None, None)
        }
    };
    let mut links = Vec::new();
    for mut t in doc.array_of_tables("link", r) {
        if let Some(link) = read_link(&mut t, r) {
            links.push(link);
        }
        t.finish(r);
    }
    let mut joints = Vec::new();
    for mut t in doc.array_of_tables("joint", r) {
        if let Some(joint) = read_joint(&mut t, r) {
            joints.push(joint);
        }
        t.finish(r);
    }
    let mut loads = Vec::new();
    for mut t in doc.array_of_tables("load", r) {
        if let Some(load) = read_load(&mut t, r) {
            loads.push(load);
        }
        t.finish(r);
    }
    let mut frames = Vec::new();
    for mut t in doc.array_of_tables("frame", r) {
        if let Some(frame) = read_frame(&mut t, r) {
            frames.push(frame);
        }
        t.finish(r);
    }
    if links.is_empty() && !r.has_errors() {
        r.error(doc.span.start..doc.span.start, "no [[link]] tables")
            .with_hint("a robot has a base link and at least one moving link");
    }
    let name = name?;
    Some(Description {
        file,
        format: Format::Toml,
        name,
        gravity,
        base,
        links,
        joints,
        loads,
        frames,
    })
}

/// `[[frame]]`: `name`, `link`, and `origin = { xyz, rpy }` in the link frame.
fn read_frame(t: &mut TableReader<'_, '_>, r: &mut Reporter) -> Option<FrameDesc> {
    let name = t.string("name", r);
    let link = t.string("link", r);
    let span = t.span.clone();
    let (xyz, rpy) = match t.optional_table("origin", r) {
        Some(mut o) => {
            let xyz = o.vec3("xyz", Dimension::Length, r);
            let rpy = o.vec3("rpy", Dimension::Angle, r);
            o.finish(r);
            (xyz, rpy)
        }
        None => (None, None),
    };
    Some(FrameDesc {
        name: name?,
        link: link?,
        xyz: xyz.unwrap_or_else(|| Sp::new([0.0; 3], span.clone())),
        rpy: rpy.unwrap_or_else(|| Sp::new([0.0; 3], span.clone())),
        span,
    })
}

fn read_link(t: &mut TableReader<'_, '_>, r: &mut Reporter) -> Option<LinkDesc> {
    let name = t.string("name", r);
    let inertial = read_inertial(t, r, false);
    Some(LinkDesc {
        name: name?,
        inertial,
        span: t.span.clone(),
    })
}

/// Reads `mass`, `com` and `inertia` from a link or load table. A link without `mass` is
/// massless; `required` makes `mass` mandatory (for a payload).
pub(crate) fn read_inertial(
    t: &mut TableReader<'_, '_>,
    r: &mut Reporter,
    required: bool,
) -> Option<InertialDesc> {
    let mass = if required {
        t.number("mass", Dimension::Mass, r)
    } else {
        t.optional_number("mass", Dimension::Mass, r)
    };
    let com = t.vec3("com", Dimension::Length, r);
    let inertia = t.inertia("inertia", r);
    let Some(mass) = mass else {
        if t.has("mass") || t.misspelt_key("mass") {
            // `mass` is there but unreadable, or misspelt; that error says enough.
            return None;
        }
        if let Some(com) = &com {
            r.error(com.span.clone(), "`com` given without `mass`")
                .with_hint("add `mass = ...` (kg) to this table");
        }
        if let Some(inertia) = &inertia {
            r.error(inertia.span.clone(), "`inertia` given without `mass`")
                .with_hint("add `mass = ...` (kg) to this table");
        }
        return None;
    };
    let span = t.span.clone();
    Some(InertialDesc {
        com: com.unwrap_or_else(|| Sp::new([0.0; 3], mass.span.clone())),
        rpy: Sp::new([0.0; 3], mass.span.clone()),
        inertia: inertia.unwrap_or_else(|| InertiaDesc::zero(mass.span.clone())),
        mass,
        span,
    })
}

fn read_joint(t: &mut TableReader<'_, '_>, r: &mut Reporter) -> Option<JointDesc> {
    let name = t.string("name", r);
    let kind = t.string("type", r);
    let parent = t.string("parent", r);
    let child = t.string("child", r);
    let origin = t.optional_table("origin", r).map(|mut o| {
        let xyz = o.vec3("xyz", Dimension::Length, r);
        let rpy = o.vec3("rpy", Dimension::Angle, r);
        o.finish(r);
        let span = o.span.clone();
        PlacementDesc::Origin {
            xyz: xyz.unwrap_or_else(|| Sp::new([0.0; 3], span.clone())),
            rpy: rpy.unwrap_or_else(|| Sp::new([0.0; 3], span)),
        }
    });
    let dh = t.optional_table("dh", r).and_then(|mut d| {
        let convention = d.string("convention", r);
        let a = d.number("a", Dimension::Length, r);
        let alpha = d.number("alpha", Dimension::Angle, r);
        let d_value = d.optional_number("d", Dimension::Length, r);
        let theta = d.optional_number("theta", Dimension::Angle, r);
        d.finish(r);
        let span = d.span.clone();
        let convention = convention.and_then(|c| match c.value.as_str() {
            "standard" => Some(Sp::new(DhConvention::Standard, c.span)),
            "modified" => Some(Sp::new(DhConvention::Modified, c.span)),
            other => {
                r.error(c.span.clone(), format!("unknown DH convention \"{other}\""))
                    .with_hint(
                        "use \"standard\" (distal, Spong) or \"modified\" (proximal, Craig)",
                    );
                None
            }
        });
        let zero = || Sp::new(0.0, span.clone());
        let (d_value, theta) = (d_value.unwrap_or_else(zero), theta.unwrap_or_else(zero));
        Some(PlacementDesc::Dh {
            convention: convention?,
            a: a?,
            alpha: alpha?,
            d: d_value,
            theta,
            span,
        })
    });
    let axis = t.vec3("axis", Dimension::Ratio, r);
    let placement = match (origin, dh) {
        (Some(_), Some(PlacementDesc::Dh { span, .. })) => {
            r.error(span, "a joint has either `origin` or `dh`, not both")
                .with_hint("remove one of the two tables");
            None
        }
        (Some(origin), _) => Some(origin),
        (None, Some(dh)) => {
            if let Some(axis) = &axis {
                r.error(axis.span.clone(), "`axis` is not used with `dh`")
                    .with_hint("a DH joint moves about (or along) its local z axis; remove `axis`");
            }
            Some(dh)
        }
        (None, None) => Some(PlacementDesc::Origin {
            xyz: Sp::new([0.0; 3], t.span.clone()),
            rpy: Sp::new([0.0; 3], t.span.clone()),
        }),
    };
    let mut limits = LimitsDesc::default();
    if let Some(mut l) = t.optional_table("limits", r) {
        let position = match kind.as_ref().map(|k| k.value.as_str()) {
            Some("prismatic") => Dimension::Length,
            _ => Dimension::Angle,
        };
        let rate = match kind.as_ref().map(|k| k.value.as_str()) {
            Some("prismatic") => Dimension::LinearVelocity,
            _ => Dimension::AngularVelocity,
        };
        let effort = match kind.as_ref().map(|k| k.value.as_str()) {
            Some("prismatic") => Dimension::Force,
            _ => Dimension::Torque,
        };
        limits.lower = l.optional_number("lower", position, r);
        limits.upper = l.optional_number("upper", position, r);
        limits.velocity = l.optional_number("velocity", rate, r);
        limits.effort = l.optional_number("effort", effort, r);
        l.finish(r);
    }
    let mut actuator = ActuatorDesc::default();
    if let Some(mut a) = t.optional_table("actuator", r) {
        actuator.gear_ratio = a.optional_number("gear_ratio", Dimension::Ratio, r);
        actuator.rotor_inertia = a.optional_number("rotor_inertia", Dimension::Inertia, r);
        actuator.viscous = a.optional_number("viscous", Dimension::Damping, r);
        actuator.coulomb = a.optional_number("coulomb", Dimension::Torque, r);
        actuator.coulomb_smoothing = a.optional_number("coulomb_smoothing", Dimension::Ratio, r);
        if let Some(mut d) = a.optional_table("dc_motor", r) {
            actuator.dc_motor = Some(DcMotorDesc {
                resistance: d.number("resistance", Dimension::Ratio, r),
                torque_constant: d.number("torque_constant", Dimension::Ratio, r),
                viscous: d.optional_number("viscous", Dimension::Ratio, r),
                span: d.span.clone(),
            });
            d.finish(r);
        }
        if let Some(mut h) = a.optional_table("hydraulic", r) {
            actuator.hydraulic = Some(HydraulicDesc {
                piston_area: h.number("piston_area", Dimension::Ratio, r),
                piston_mass: h.optional_number("piston_mass", Dimension::Mass, r),
                leakage: h.optional_number("leakage", Dimension::Ratio, r),
                bulk_modulus: h.number("bulk_modulus", Dimension::Ratio, r),
                volume: h.number("volume", Dimension::Ratio, r),
                flow_gain: h.number("flow_gain", Dimension::Ratio, r),
                pressure_gain: h.optional_number("pressure_gain", Dimension::Ratio, r),
                span: h.span.clone(),
            });
            h.finish(r);
        }
        a.finish(r);
    }
    let mimic = match t.optional_table("mimic", r) {
        Some(mut m) => {
            let offset = match kind.as_ref().map(|k| k.value.as_str()) {
                Some("prismatic") => Dimension::Length,
                _ => Dimension::Angle,
            };
            let mimic = MimicDesc {
                joint: m.string("joint", r)?,
                multiplier: m.optional_number("multiplier", Dimension::Ratio, r),
                offset: m.optional_number("offset", offset, r),
                span: m.span.clone(),
            };
            m.finish(r);
            Some(mimic)
        }
        None => None,
    };
    Some(JointDesc {
        name: name?,
        kind: kind?,
        parent: parent?,
        child: child?,
        placement: placement?,
        axis,
        limits,
        actuator,
        mimic,
        span: t.span.clone(),
    })
}

fn read_load(t: &mut TableReader<'_, '_>, r: &mut Reporter) -> Option<LoadDesc> {
    let link = t.string("link", r);
    let has_mass = t.has("mass");
    let inertial = if has_mass {
        read_inertial(t, r, true)
    } else {
        None
    };
    let force = t.vec3("force", Dimension::Force, r);
    let point = t.vec3("point", Dimension::Length, r);
    let misspelt = t.misspelt_key("mass") || t.misspelt_key("force");
    if !has_mass && force.is_none() && !misspelt {
        r.error(t.span.clone(), "a [[load]] needs `mass` (a payload) or `force`")
            .with_hint("for a payload: mass, com, inertia; for a constant force: force = [fx, fy, fz] in N, point = [x, y, z] in the link frame");
    }
    if let (Some(point), None, false) = (&point, &force, t.misspelt_key("force")) {
        r.error(point.span.clone(), "`point` given without `force`");
    }
    let force = force.map(|force| ForceDesc {
        point: point.unwrap_or_else(|| Sp::new([0.0; 3], force.span.clone())),
        force,
    });
    Some(LoadDesc {
        link: link?,
        inertial,
        force,
        span: t.span.clone(),
    })
}
