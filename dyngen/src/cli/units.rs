//! What each coordinate and actuator of a study moves, and so the units of its columns and
//! plots: radians and newton metres for an angle, metres and newtons for a length.

use crate::model::JointKind;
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

/// What each coordinate moves: a robot's joints, a mechanism's platform coordinates.
pub fn coordinates(system: &System) -> Vec<Motion> {
    match system {
        System::Robot(r) => r.joints.iter().map(|j| Motion::of(Some(j.kind))).collect(),
        System::Mechanism(m) => m.coordinate_kinds().into_iter().map(Motion::of).collect(),
    }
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
