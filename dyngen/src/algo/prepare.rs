//! The model as the recursive algorithms want it: every joint axis along its local z.
//!
//! Each body frame is turned (about its origin) so that its joint's axis becomes `e_z`; the
//! joint motion is then `Rz(q)` or `Tz(q)`, whose sine, cosine and zero entries fold away
//! when traced. Placements, mass properties and force points are re-expressed in the turned
//! frames. Rotation entries within 1e-14 of 0 or +-1 are rounded, so that the `6e-17` of
//! `cos(pi/2)` does not become a multiplication in emitted code (placements that are
//! permutations to within 1e-9 were already made exact by validation).

use crate::geom::{self, Mat3, Vec3, columns, cross};
use crate::model::{Drive, JointKind, Robot};
use std::sync::OnceLock;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    Revolute,
    Prismatic,
}

#[derive(Debug, Clone)]
pub struct JointModel {
    pub parent: Option<usize>,
    pub kind: Kind,
    /// The joint frame's axes in the parent body frame.
    pub rot: Mat3,
    /// The joint frame's origin in the parent body frame.
    pub trans: Vec3,
    pub mass: f64,
    /// First moment of mass `m c`, body frame.
    pub h: Vec3,
    /// Rotational inertia about the body origin, `[xx, yy, zz, xy, xz, yz]`.
    pub inertia: [f64; 6],
    /// `n^2 I_r`, added to the diagonal of M.
    pub reflected: f64,
    /// A hydraulic piston's mass, added to the diagonal of M; its weight is a pair of
    /// constant forces in [`Model::forces`].
    pub piston: f64,
    pub viscous: f64,
    pub coulomb: f64,
    pub gear_ratio: f64,
    /// `v_s` of the smooth Coulomb law, 0 for `sign`.
    pub smoothing: f64,
    pub drive: Drive,
    /// `A` with `A e_z` the joint axis: body-frame vectors are `A` times turned-frame ones.
    pub align: Mat3,
    /// The standard parameters of `viscous`, `coulomb`, `reflected` and `piston`, where
    /// they are parameters (values other than zero), see `algo::parameters`.
    pub viscous_parameter: Option<usize>,
    pub coulomb_parameter: Option<usize>,
    pub reflected_parameter: Option<usize>,
    pub piston_parameter: Option<usize>,
}

/// A floating base's body in the root link's frame (which is not turned: the root joints'
/// placements are given in it).
#[derive(Debug, Clone)]
pub struct FloatingBody {
    pub mass: f64,
    /// First moment of mass `m c`.
    pub h: Vec3,
    /// Rotational inertia about the frame origin, `[xx, yy, zz, xy, xz, yz]`.
    pub inertia: [f64; 6],
}

/// A named frame of the description (a link, or a `[[frame]]`) fixed on a body.
#[derive(Debug, Clone)]
pub struct FrameModel {
    pub name: String,
    /// The body (joint index) that carries it, `None` for the base.
    pub joint: Option<usize>,
    /// The frame's axes and origin in the body frame (turned like the body's).
    pub rot: Mat3,
    pub trans: Vec3,
}

#[derive(Debug, Clone)]
pub struct Model {
    pub joints: Vec<JointModel>,
    pub gravity: Vec3,
    /// Constant forces: body (joint index), point in the body frame, force in the world per
    /// unit of the standard parameter that scales it (its value: 1 for the description's
    /// forces; a piston's mass for the pair that is its weight, `m_p g` on the piston's body
    /// at its origin and `-m_p g` on the cylinder's body at the joint origin, whose work is
    /// that of `V = -m_p q g . a(q)`).
    pub forces: Vec<(usize, Vec3, Vec3)>,
    pub frames: Vec<FrameModel>,
    /// A floating base's body, `None` for a fixed base.
    pub floating: Option<FloatingBody>,
    /// The standard parameters, in the order `algo::parameters` documents.
    pub parameters: Vec<Parameter>,
    /// The standard parameter that scales each constant force.
    pub force_parameters: Vec<usize>,
    /// Each joint's coordinate, multiplier and offset ([`Robot::coupling`]), empty without
    /// mimic joints (then joint `i` is coordinate `i`).
    pub coupling: Vec<(usize, f64, f64)>,
    /// The joint of each independent coordinate, in order.
    pub independent: Vec<usize>,
    /// The base parameters, found when first asked for (`Model::base`, in `parameters`).
    pub(super) base: OnceLock<Base>,
}

impl Model {
    pub fn new(robot: &Robot) -> Model {
        let align: Vec<Mat3> = robot
            .joints
            .iter()
            .map(|j| aligning_rotation(j.axis))
            .collect();
        let joints = robot
            .joints
            .iter()
            .enumerate()
            .map(|(i, j)| {
                let a = align[i];
                let pt = match j.parent {
                    Some(p) => geom::transpose(align[p]),
                    None => geom::IDENTITY,
                };
                let rot = snap(geom::mat_mul(geom::mat_mul(pt, j.placement.rotation), a));
                let trans = geom::mat_vec(pt, j.placement.translation).map(snap_small);
                let at = geom::transpose(a);
                let com = geom::mat_vec(at, j.body.com);
                let ic = geom::rotate_tensor(at, j.body.inertia);
                let io = geom::mat_add(ic, geom::steiner(j.body.mass, com));
                JointModel {
                    parent: j.parent,
                    kind: match j.kind {
                        JointKind::Revolute => Kind::Revolute,
                        JointKind::Prismatic => Kind::Prismatic,
                    },
                    rot,
                    trans,
                    mass: j.body.mass,
                    h: geom::scale(com, j.body.mass),
                    inertia: [io[0][0], io[1][1], io[2][2], io[0][1], io[0][2], io[1][2]],
                    reflected: j.actuator.gear_ratio
                        * j.actuator.gear_ratio
                        * j.actuator.rotor_inertia,
                    piston: j.actuator.piston_mass(),
                    viscous: j.actuator.viscous,
                    coulomb: j.actuator.coulomb,
                    gear_ratio: j.actuator.gear_ratio,
                    smoothing: j.actuator.coulomb_smoothing,
                    drive: j.actuator.drive,
                    align: a,
                    viscous_parameter: None,
                    coulomb_parameter: None,
                    reflected_parameter: None,
                    piston_parameter: None,
                }
            })
            .collect();
        let mut joints: Vec<JointModel> = joints;
        let mut parameters = standard_parameters(robot, &mut joints);
        let force_parameters = robot
            .forces
            .iter()
            .enumerate()
            .map(|(k, f)| {
                parameters.push(Parameter {
                    name: format!("{}.force{k}", robot.joints[f.joint].link),
                    value: 1.0,
                });
                parameters.len() - 1
            })
            .collect();
        let mut forces: Vec<(usize, Vec3, Vec3)> = robot
            .forces
            .iter()
            .map(|f| (f.joint, geom::mat_t_vec(align[f.joint], f.point), f.force))
            .collect();
        let mut force_parameters: Vec<usize> = force_parameters;
        for (i, j) in joints.iter().enumerate() {
            if let Some(k) = j.piston_parameter {
                let g = robot.gravity;
                forces.push((i, [0.0; 3], g));
                force_parameters.push(k);
                if let Some(p) = j.parent {
                    forces.push((p, j.trans, g.map(|c| -c)));
                    force_parameters.push(k);
                }
            }
        }
        let frames = robot
            .frames
            .iter()
            .map(|f| {
                let at = f
                    .joint
                    .map_or(geom::IDENTITY, |j| geom::transpose(align[j]));
                FrameModel {
                    name: f.link.clone(),
                    joint: f.joint,
                    rot: snap(geom::mat_mul(at, f.offset.rotation)),
                    trans: geom::mat_vec(at, f.offset.translation).map(snap_small),
                }
            })
            .collect();
        let floating = robot.floating().map(|b| {
            let io = geom::mat_add(b.inertia, geom::steiner(b.mass, b.com));
            FloatingBody {
                mass: b.mass,
                h: geom::scale(b.com, b.mass),
                inertia: [io[0][0], io[1][1], io[2][2], io[0][1], io[0][2], io[1][2]],
            }
        });
        Model {
            joints,
            gravity: robot.gravity,
            forces,
            frames,
            floating,
            parameters,
            force_parameters,
            coupling: match robot.mimics().is_empty() {
                true => Vec::new(),
                false => robot.coupling(),
            },
            independent: (robot.joints.iter().enumerate())
                .filter(|(_, j)| j.mimic.is_none())
                .map(|(i, _)| i)
                .collect(),
            base: OnceLock::new(),
        }
    }

    /// The number of moving joints, mimics included (the algorithms' joint coordinates).
    pub fn dof(&self) -> usize {
        self.joints.len()
    }

    /// The number of independent coordinates: [`Model::dof`] less the mimic joints.
    pub fn coordinates(&self) -> usize {
        self.independent.len()
    }

    /// True when some joint names a drive model, so the state model is generated.
    pub fn has_drives(&self) -> bool {
        self.joints.iter().any(|j| j.drive != Drive::Torque)
    }

    /// The joints whose hydraulic load pressure is a state, in coordinate order.
    pub fn pressure_joints(&self) -> Vec<usize> {
        (0..self.dof())
            .filter(|&i| matches!(self.joints[i].drive, Drive::Hydraulic { .. }))
            .collect()
    }

    /// Length of the state `x = (q, qd, p)`.
    pub fn state_len(&self) -> usize {
        2 * self.dof() + self.pressure_joints().len()
    }

    /// The chain of ancestors of joint `i`, nearest first (excluding `i`).
    pub fn ancestors(&self, i: usize) -> impl Iterator<Item = usize> + '_ {
        std::iter::successors(self.joints[i].parent, |&j| self.joints[j].parent)
    }
}

/// Names of the ten parameters of a body, in order.
pub const BODY_PARAMETERS: [&str; 10] = [
    "m", "mx", "my", "mz", "Ixx", "Ixy", "Iyy", "Ixz", "Iyz", "Izz",
];

/// One standard parameter: its name (`link.Ixx`, `joint.fv`) and the description's value.
#[derive(Debug, Clone, PartialEq)]
pub struct Parameter {
    pub name: String,
    pub value: f64,
}

/// The base parameters of a robot.
#[derive(Debug, Clone, PartialEq)]
pub struct Base {
    /// The standard parameter (and regressor column) each base parameter is kept from.
    pub columns: Vec<usize>,
    /// Each base parameter as a combination of standard ones: `(index, coefficient)`, its
    /// own column first with coefficient 1.
    pub combinations: Vec<Vec<(usize, f64)>>,
    /// Their values for the description's parameters.
    pub values: Vec<f64>,
    /// Names that say what each combines (`link2.Ixx - link2.Iyy + 0.09 link3.m`).
    pub names: Vec<String>,
}

/// The standard parameters of each body (in its own frame, about its origin), then of each
/// joint's drive where its value is not zero (`fv`, `fc`, `Ia = n^2 I_r`, a piston's mass
/// `mp`); records the drive parameters' indices.
fn standard_parameters(robot: &Robot, joints: &mut [JointModel]) -> Vec<Parameter> {
    let mut list = Vec::with_capacity(10 * robot.dof());
    for j in &robot.joints {
        let b = &j.body;
        let h = geom::scale(b.com, b.mass);
        let io = geom::mat_add(b.inertia, geom::steiner(b.mass, b.com));
        let values = [
            b.mass, h[0], h[1], h[2], io[0][0], io[0][1], io[1][1], io[0][2], io[1][2], io[2][2],
        ];
        for (name, value) in BODY_PARAMETERS.iter().zip(values) {
            list.push(Parameter {
                name: format!("{}.{name}", j.link),
                value,
            });
        }
    }
    for (j, model) in robot.joints.iter().zip(joints) {
        let drive = [
            ("fv", j.actuator.viscous, &mut model.viscous_parameter),
            ("fc", j.actuator.coulomb, &mut model.coulomb_parameter),
            ("Ia", model.reflected, &mut model.reflected_parameter),
            ("mp", model.piston, &mut model.piston_parameter),
        ];
        for (name, value, index) in drive {
            if value != 0.0 {
                *index = Some(list.len());
                list.push(Parameter {
                    name: format!("{}.{name}", j.name),
                    value,
                });
            }
        }
    }
    list
}

/// A rotation `A` with `A e_z = axis` (exact permutations for axis-aligned axes).
fn aligning_rotation(axis: Vec3) -> Mat3 {
    let near = |a: f64, b: f64| (a - b).abs() < 1e-14;
    let [ax, ay, az] = axis;
    for s in [1.0, -1.0] {
        if near(az, s) {
            return columns([1.0, 0.0, 0.0], [0.0, s, 0.0], [0.0, 0.0, s]);
        }
        if near(ax, s) {
            return columns([0.0, 1.0, 0.0], [0.0, 0.0, s], [s, 0.0, 0.0]);
        }
        if near(ay, s) {
            return columns([0.0, 0.0, 1.0], [s, 0.0, 0.0], [0.0, s, 0.0]);
        }
    }
    // Oblique: x perpendicular to the axis, built from the least aligned basis vector.
    let k = (0..3)
        .min_by(|&a, &b| axis[a].abs().total_cmp(&axis[b].abs()))
        .unwrap_or(0);
    let mut e = [0.0; 3];
    e[k] = 1.0;
    let x = cross(e, axis);
    let x = geom::scale(x, 1.0 / geom::norm(x));
    let y = cross(axis, x);
    columns(x, y, axis)
}

/// Rounds rotation entries within 1e-14 of 0 or +-1 (products of the aligning rotations
/// with placements that validation already snapped, see [`geom::snap_rotation`]).
fn snap(m: Mat3) -> Mat3 {
    m.map(|row| {
        row.map(|x| {
            if (x.abs() - 1.0).abs() < 1e-14 {
                x.signum()
            } else {
                snap_small(x)
            }
        })
    })
}

fn snap_small(x: f64) -> f64 {
    if x.abs() < 1e-14 { 0.0 } else { x }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn aligning_rotations_are_proper_and_map_z_to_the_axis() {
        let s = 1.0 / 3f64.sqrt();
        for axis in [
            [0.0, 0.0, 1.0],
            [0.0, 0.0, -1.0],
            [1.0, 0.0, 0.0],
            [-1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, -1.0, 0.0],
            [s, -s, s],
            [0.6, 0.0, 0.8],
        ] {
            let a = aligning_rotation(axis);
            let z = geom::mat_vec(a, [0.0, 0.0, 1.0]);
            assert!(geom::norm(geom::sub(z, axis)) < 1e-15, "{axis:?}");
            let ata = geom::mat_mul(geom::transpose(a), a);
            for (i, row) in ata.iter().enumerate() {
                for (j, x) in row.iter().enumerate() {
                    assert!((x - f64::from(u8::from(i == j))).abs() < 1e-15);
                }
            }
            let det = a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1])
                - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0])
                + a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]);
            assert!((det - 1.0).abs() < 1e-15, "{axis:?}: det {det}");
        }
    }
}
