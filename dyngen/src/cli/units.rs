//! What each coordinate and actuator of a study moves, and so the units of its columns and
//! plots: radians and newton metres for an angle, metres and newtons for a length.

use crate::algo::prepare::{Kind, Model};
use crate::model::{JointKind, Robot};
use crate::parallel::model::Mechanism;
use crate::system::System;

/// What one coordinate or actuator moves.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Motion {
    Angle,
    Length,
    /// A mechanism coordinate that both the platform's position and its angles use.
    Either,
}

impl Motion {
    fn of(kind: Option<JointKind>) -> Motion {
        match kind {
            Some(JointKind::Revolute) => Motion::Angle,
            Some(JointKind::Prismatic) => Motion::Length,
            None => Motion::Either,
        }
    }

    pub fn position(self) -> &'static str {
        self.pick("rad", "m", "m or rad")
    }

    pub fn rate(self) -> &'static str {
        self.pick("rad/s", "m/s", "m/s or rad/s")
    }

    pub fn acceleration(self) -> &'static str {
        self.pick("rad/s^2", "m/s^2", "m/s^2 or rad/s^2")
    }

    pub fn effort(self) -> &'static str {
        self.pick("N m", "N", "N or N m")
    }

    /// What the effort is called: `torque` about an axis, `force` along one.
    pub fn effort_name(self) -> &'static str {
        self.pick("torque", "force", "effort")
    }

    fn pick(self, angle: &'static str, length: &'static str, either: &'static str) -> &'static str {
        match self {
            Motion::Angle => angle,
            Motion::Length => length,
            Motion::Either => either,
        }
    }
}

/// The platform pose's six parameters (origin x, y, z, then the three Euler angles) and
/// what each moves; its velocity's (`vx vy vz wx wy wz`) move the same.
pub fn platform(m: &Mechanism) -> ([String; 6], [String; 6], [Motion; 6]) {
    const AXES: [&str; 3] = ["x", "y", "z"];
    let pose = std::array::from_fn(|i| match i {
        0..3 => AXES[i].to_owned(),
        _ => format!("r{}{}", AXES[m.euler[i - 3]], i - 2),
    });
    let velocity = std::array::from_fn(|i| format!("{}{}", ["v", "w"][i / 3], AXES[i % 3]));
    let motions = std::array::from_fn(|i| if i < 3 { Motion::Length } else { Motion::Angle });
    (pose, velocity, motions)
}

/// What each coordinate moves: a robot's joints, a mechanism's platform coordinates.
pub fn coordinates(system: &System) -> Vec<Motion> {
    match system {
        System::Robot(r) => joints(r),
        System::Mechanism(m) => m.coordinate_kinds().into_iter().map(Motion::of).collect(),
    }
}

/// What each joint of a robot moves.
pub fn joints(robot: &Robot) -> Vec<Motion> {
    (robot.joints.iter())
        .map(|j| Motion::of(Some(j.kind)))
        .collect()
}

/// What each actuator moves: a robot's joints, a mechanism's actuated leg joints.
pub fn actuators(system: &System) -> Vec<Motion> {
    match system {
        System::Robot(_) => coordinates(system),
        System::Mechanism(m) => actuated(m),
    }
}

fn actuated(m: &Mechanism) -> Vec<Motion> {
    m.legs
        .iter()
        .flat_map(|l| {
            l.actuated
                .iter()
                .map(move |a| Motion::of(Some(l.kind.joint_kinds()[a.joint])))
        })
        .collect()
}

/// The unit of standard parameter `k` of `model` (`algo::parameters` order): a body's mass,
/// first moments and inertias, then the drives' viscous and Coulomb friction, reflected
/// inertia and piston mass, in the units of their joint.
pub fn parameter(model: &Model, k: usize) -> &'static str {
    if k < 10 * model.dof() {
        return match k % 10 {
            0 => "kg",
            1..=3 => "kg m",
            _ => "kg m^2",
        };
    }
    let drive = model.joints.iter().find_map(|j| {
        let angle = j.kind == Kind::Revolute;
        let pick = |a, l| if angle { a } else { l };
        if j.viscous_parameter == Some(k) {
            Some(pick("N m s/rad", "N s/m"))
        } else if j.coulomb_parameter == Some(k) {
            Some(pick("N m", "N"))
        } else if j.reflected_parameter == Some(k) {
            Some(pick("kg m^2", "kg"))
        } else if j.piston_parameter == Some(k) {
            Some("kg")
        } else {
            None
        }
    });
    drive.unwrap_or("")
}
