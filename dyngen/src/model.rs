//! The robot model (IR) that validation produces and every algorithm consumes.
//!
//! A kinematic tree of moving joints in coordinate order, each moving one body. Fixed joints
//! and payloads are already merged into the bodies, DH parameters are already turned into
//! placements, and every axis is a unit vector: algorithms need no special cases.
//!
//! Conventions: body 0 is the fixed base; joint `i` moves body `i + 1`; the frame of that body
//! is the joint frame after the motion, so `X_body = X_parent * placement * motion(q_i)`.
//! A joint's parent is always earlier in the order (depth-first, children in file order).

use crate::geom::{Mat3, Transform, Vec3};
use std::path::PathBuf;

#[derive(Debug, Clone, PartialEq)]
pub struct Robot {
    /// A valid Rust identifier (validated or sanitised), used as the module name.
    pub name: String,
    /// The description file this model was read from.
    pub source: PathBuf,
    /// Gravity in the base frame, m/s^2.
    pub gravity: Vec3,
    /// Moving joints in coordinate order.
    pub joints: Vec<Joint>,
    /// Where each named link of the description sits: on which body, at which offset.
    pub frames: Vec<Frame>,
    /// Constant forces on bodies (world-frame direction, body-fixed point).
    pub forces: Vec<PointForce>,
    /// What the root link is: the fixed world, or a free-flying body.
    pub base: Base,
}

/// What the root link of the tree is.
#[derive(Debug, Clone, Default, PartialEq)]
pub enum Base {
    /// Fixed to the world: the root link does not move and its mass plays no part.
    #[default]
    Fixed,
    /// Free in space with six degrees of freedom (Pinocchio's free-flyer): the root link, the
    /// links fixed to it and their payloads are one body. Its pose leads the coordinates
    /// `q = [x, y, z, qx, qy, qz, qw, joints..]` (a unit quaternion for its orientation in the
    /// world) and its velocity the rates `v = [linear, angular, joint rates..]`, both in its
    /// own frame.
    Floating {
        /// The merged body's mass properties in the root link's frame.
        body: Inertia,
        /// The root link's name.
        link: String,
    },
}

impl Robot {
    /// The number of moving joints, mimics included: the length of the joint coordinates the
    /// algorithms work in. With mimic joints more than [`Robot::coordinates`].
    pub fn dof(&self) -> usize {
        self.joints.len()
    }

    /// The number of independent joint coordinates (`DOF` of the generated code): the
    /// moving joints less the mimics.
    pub fn coordinates(&self) -> usize {
        self.joints.iter().filter(|j| j.mimic.is_none()).count()
    }

    /// For each joint, its coordinate (independent joints, in order) or, for a mimic, its
    /// master's, with the multiplier and offset: `q_joint = multiplier * q[coordinate] +
    /// offset`.
    pub fn coupling(&self) -> Vec<(usize, f64, f64)> {
        let index: Vec<usize> = (self.joints.iter())
            .scan(0, |next, j| {
                let i = *next;
                *next += usize::from(j.mimic.is_none());
                Some(i)
            })
            .collect();
        (self.joints.iter().enumerate())
            .map(|(i, j)| match j.mimic {
                Some(m) => (index[m.joint], m.multiplier, m.offset),
                None => (index[i], 1.0, 0.0),
            })
            .collect()
    }

    /// The mimic joints' names, in joint order.
    pub fn mimics(&self) -> Vec<&str> {
        (self.joints.iter())
            .filter(|j| j.mimic.is_some())
            .map(|j| j.name.as_str())
            .collect()
    }

    /// The same robot with every mimic joint a coordinate of its own.
    pub fn uncoupled(&self) -> Robot {
        let mut robot = self.clone();
        for j in &mut robot.joints {
            j.mimic = None;
        }
        robot
    }

    /// The floating base's body, `None` for a fixed base.
    pub fn floating(&self) -> Option<&Inertia> {
        match &self.base {
            Base::Fixed => None,
            Base::Floating { body, .. } => Some(body),
        }
    }

    /// The length of the configuration `q`: the coordinates, and a floating base's 7
    /// (position and unit quaternion).
    pub fn nq(&self) -> usize {
        self.coordinates() + if self.floating().is_some() { 7 } else { 0 }
    }

    /// The length of the rates `v`: the coordinates, and a floating base's 6 (linear and
    /// angular velocity, base frame).
    pub fn nv(&self) -> usize {
        self.coordinates() + if self.floating().is_some() { 6 } else { 0 }
    }

    /// True when joint `ancestor` lies on the path from the base to joint `joint` (inclusive).
    pub fn supports(&self, ancestor: usize, joint: usize) -> bool {
        let mut j = Some(joint);
        while let Some(i) = j {
            if i == ancestor {
                return true;
            }
            j = self.joints[i].parent;
        }
        false
    }

    /// The names of the independent joints, in coordinate order (mimics left out).
    pub fn joint_names(&self) -> Vec<&str> {
        (self.joints.iter())
            .filter(|j| j.mimic.is_none())
            .map(|j| j.name.as_str())
            .collect()
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    Revolute,
    Prismatic,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    /// The name as written in the description (any string; never emitted as code).
    pub name: String,
    /// `SCREAMING_SNAKE` identifier derived from the name, unique within the robot, for
    /// index constants in generated code.
    pub ident: String,
    pub kind: JointKind,
    /// A revolute joint without position limits (URDF `continuous`).
    pub continuous: bool,
    /// Index of the parent joint (whose body carries this joint), `None` for the base.
    pub parent: Option<usize>,
    /// The joint frame in the parent body frame at q = 0.
    pub placement: Transform,
    /// Unit axis in the joint frame.
    pub axis: Vec3,
    pub limits: Limits,
    pub actuator: Actuator,
    /// Mass properties of the moved body, fixed children and payloads merged in.
    pub body: Inertia,
    /// The description's name for the moved link.
    pub link: String,
    /// A URDF `<mimic>`: this joint's coordinate follows another's, so it is not one of the
    /// robot's coordinates.
    pub mimic: Option<Mimic>,
}

/// A coupled joint: `q = multiplier * q_master + offset` (and `qd = multiplier * qd_master`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mimic {
    /// The index (in [`Robot::joints`]) of the joint it follows, which is no mimic itself.
    pub joint: usize,
    pub multiplier: f64,
    pub offset: f64,
}

#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Limits {
    pub lower: Option<f64>,
    pub upper: Option<f64>,
    pub velocity: Option<f64>,
    pub effort: Option<f64>,
}

/// Drive-train parameters of one joint. Friction acts at the joint (output side):
/// `tau_f = viscous * qd + coulomb * s(qd)` with `s = sign`, or with
/// `coulomb_smoothing = v_s > 0` the smooth `s(v) = v / sqrt(v^2 + v_s^2)` (for simulation
/// with large steps). The rotor adds `gear_ratio^2 * rotor_inertia` to the diagonal of M
/// (gyroscopic coupling of the rotor is neglected), a hydraulic piston its mass (and its
/// weight to G, see [`Actuator::piston_mass`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Actuator {
    pub gear_ratio: f64,
    pub rotor_inertia: f64,
    pub viscous: f64,
    pub coulomb: f64,
    pub coulomb_smoothing: f64,
    pub drive: Drive,
}

/// What the joint's input `u` is in the state model `x' = A(x) + B(x) u`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Drive {
    /// `u` is the joint torque or force itself.
    Torque,
    /// Paper 004's DC motor, `u` its voltage: the joint receives
    /// `n K / R u - n^2 (K^2 / R + Kd) qd`.
    DcMotor {
        resistance: f64,
        torque_constant: f64,
        viscous: f64,
    },
    /// Paper 004's electro-hydraulic actuator, `u` the servo-valve current: the joint
    /// receives `S p`, and the load pressure obeys
    /// `p' = 4 b / V (Kq u - (Kc + C) p - S qd)`.
    Hydraulic {
        piston_area: f64,
        piston_mass: f64,
        leakage: f64,
        bulk_modulus: f64,
        volume: f64,
        flow_gain: f64,
        pressure_gain: f64,
    },
}

impl Default for Actuator {
    fn default() -> Self {
        Actuator {
            gear_ratio: 1.0,
            rotor_inertia: 0.0,
            viscous: 0.0,
            coulomb: 0.0,
            coulomb_smoothing: 0.0,
            drive: Drive::Torque,
        }
    }
}

impl Actuator {
    /// The drive-train inertia seen at the joint: `n^2 I_r`, plus a hydraulic piston's mass.
    pub fn reflected_inertia(&self) -> f64 {
        self.gear_ratio * self.gear_ratio * self.rotor_inertia + self.piston_mass()
    }

    /// True for paper 004's electro-hydraulic drive (whose load pressure is a state).
    pub fn is_hydraulic(&self) -> bool {
        matches!(self.drive, Drive::Hydraulic { .. })
    }

    /// A hydraulic piston's mass (zero for other drives). It moves with its (prismatic)
    /// joint relative to the cylinder on the parent body: M carries it on the joint's
    /// diagonal only, and its weight enters G through `V = -m_p q g . a(q)`, the joint's
    /// travel `q` along its axis `a`, so that M and G come from one Lagrangian.
    pub fn piston_mass(&self) -> f64 {
        match self.drive {
            Drive::Hydraulic { piston_mass, .. } => piston_mass,
            _ => 0.0,
        }
    }

    /// The smoothed or exact direction of Coulomb friction at joint velocity `v`.
    pub fn coulomb_direction(&self, v: f64) -> f64 {
        if self.coulomb_smoothing > 0.0 {
            v / (v * v + self.coulomb_smoothing * self.coulomb_smoothing).sqrt()
        } else if v > 0.0 {
            1.0
        } else if v < 0.0 {
            -1.0
        } else {
            0.0
        }
    }
}

/// Rigid-body mass properties in a body frame.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Inertia {
    pub mass: f64,
    /// Centre of mass in the body frame.
    pub com: Vec3,
    /// Inertia tensor about the centre of mass, in body-frame axes.
    pub inertia: Mat3,
}

impl Inertia {
    /// These mass properties seen from a parent frame in which this frame sits at `x`.
    pub fn transformed(&self, x: &Transform) -> Inertia {
        use crate::geom::rotate_tensor;
        Inertia {
            mass: self.mass,
            com: x.apply(self.com),
            inertia: rotate_tensor(x.rotation, self.inertia),
        }
    }

    /// The union of two bodies expressed in the same frame (parallel-axis theorem).
    pub fn combined(&self, other: &Inertia) -> Inertia {
        use crate::geom::{add, mat_add, scale, steiner, sub};
        let mass = self.mass + other.mass;
        if mass == 0.0 {
            return Inertia {
                mass: 0.0,
                com: [0.0; 3],
                inertia: mat_add(self.inertia, other.inertia),
            };
        }
        let com = scale(
            add(scale(self.com, self.mass), scale(other.com, other.mass)),
            1.0 / mass,
        );
        let a = mat_add(self.inertia, steiner(self.mass, sub(self.com, com)));
        let b = mat_add(other.inertia, steiner(other.mass, sub(other.com, com)));
        Inertia {
            mass,
            com,
            inertia: mat_add(a, b),
        }
    }
}

/// Where a link of the description ended up after fixed joints were merged.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    pub link: String,
    /// The moving joint whose body carries the link, `None` for the base.
    pub joint: Option<usize>,
    /// The link frame in that body's frame.
    pub offset: Transform,
}

/// A constant force: its direction is fixed in the world, its point fixed on a body, so it is
/// conservative (potential `-f . p`) and enters G(q) like gravity does.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointForce {
    /// The moving joint whose body takes the force.
    pub joint: usize,
    /// Point of application in the body frame.
    pub point: Vec3,
    /// Force in the world frame, N.
    pub force: Vec3,
}
