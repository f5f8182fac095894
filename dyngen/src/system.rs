//! What a description describes: a serial robot or a parallel mechanism. Every stage after
//! loading takes a [`System`]; the two physics modules (`generate::robot` and
//! `parallel::generate`) supply their rows of the one generation contract.

use crate::generate::functions::{Functions, Parameters, UnknownFunction};
use crate::generate::trace::{Module, Traced};
use crate::model::{JointKind, Robot};
use crate::parallel::Mechanism;

/// A validated description.
// One value per loaded file, never in bulk: boxing the larger variant would buy nothing.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone)]
pub enum System {
    /// A kinematic tree of bodies on joints.
    Robot(Robot),
    /// A platform on legs, in platform coordinates.
    Mechanism(Mechanism),
}

impl System {
    pub fn name(&self) -> &str {
        match self {
            System::Robot(r) => &r.name,
            System::Mechanism(m) => &m.name,
        }
    }

    /// The number of coordinates: a robot's independent joints (mimics follow another's),
    /// a mechanism's platform coordinates.
    pub fn dof(&self) -> usize {
        match self {
            System::Robot(r) => r.coordinates(),
            System::Mechanism(m) => m.dof(),
        }
    }

    /// The length of the configuration `q`: the coordinates, and a floating base's seven.
    pub fn nq(&self) -> usize {
        self.robot().map_or(self.dof(), Robot::nq)
    }

    /// The length of the rates `v`: the coordinates, and a floating base's six.
    pub fn nv(&self) -> usize {
        self.robot().map_or(self.dof(), Robot::nv)
    }

    /// The coordinates' names in order.
    pub fn coordinate_names(&self) -> Vec<String> {
        match self {
            System::Robot(r) => r.joint_names().into_iter().map(str::to_owned).collect(),
            System::Mechanism(m) => m.coordinates.clone(),
        }
    }

    /// The robot, when this is one.
    pub fn robot(&self) -> Option<&Robot> {
        match self {
            System::Robot(r) => Some(r),
            System::Mechanism(_) => None,
        }
    }

    /// The mechanism, when this is one.
    pub fn mechanism(&self) -> Option<&Mechanism> {
        match self {
            System::Mechanism(m) => Some(m),
            System::Robot(_) => None,
        }
    }

    /// Every function of the generated module (as [`Functions::Default`] picks them), traced.
    pub fn trace(&self) -> Vec<Traced> {
        self.module(&Functions::Default, Parameters::Constant)
            .map(|(m, _)| m.traced)
            .expect("the default functions exist")
    }

    /// The names of every function of the kind's contract (its rows), in module order.
    pub fn function_names(&self) -> Vec<&'static str> {
        self.names_with(Parameters::Constant)
    }

    fn names_with(&self, parameters: Parameters) -> Vec<&'static str> {
        match self {
            System::Robot(r) => crate::generate::robot::row_names(r, parameters),
            System::Mechanism(_) => crate::parallel::generate::row_names(),
        }
    }

    /// The kind's part of the generated module with the chosen functions (only those are
    /// traced), and a warning when the default left some out.
    pub(crate) fn module(
        &self,
        functions: &Functions,
        parameters: Parameters,
    ) -> Result<(Module, Option<String>), UnknownFunction> {
        let (keep, warning) = functions.select(&self.names_with(parameters), self.dof())?;
        let module = match self {
            System::Robot(r) => crate::generate::robot::module(r, &keep, parameters),
            // A mechanism has no run-time parameters (`generate` refuses to ask).
            System::Mechanism(m) => crate::parallel::generate::module(m, &keep),
        };
        Ok((module, warning))
    }

    /// One line of what it is: `robot `arm`, 2 DOF, joints a(R) b(P)`.
    pub fn summary(&self) -> String {
        match self {
            System::Robot(robot) => {
                let kinds: Vec<String> = robot
                    .joints
                    .iter()
                    .map(|j| {
                        let kind = match (j.kind, j.continuous) {
                            (JointKind::Prismatic, _) => "P",
                            (_, true) => "C",
                            _ => "R",
                        };
                        match j.mimic {
                            None => format!("{}({kind})", j.name),
                            Some(m) => format!(
                                "{}({kind}, mimic {} x {} + {})",
                                j.name, robot.joints[m.joint].name, m.multiplier, m.offset
                            ),
                        }
                    })
                    .collect();
                let base = match robot.base {
                    crate::model::Base::Fixed => "",
                    crate::model::Base::Floating { .. } => " on a floating base",
                };
                let joints = match kinds.is_empty() {
                    true => "no joints".to_owned(),
                    false => format!("joints {}", kinds.join(" ")),
                };
                format!(
                    "robot `{}`, {} DOF{base}, {joints}",
                    robot.name,
                    robot.coordinates(),
                )
            }
            System::Mechanism(mech) => {
                let legs: Vec<String> = mech
                    .legs
                    .iter()
                    .map(|l| format!("{}({})", l.name, l.kind.name()))
                    .collect();
                format!(
                    "mechanism `{}`, coordinates {}, legs {}, actuators {}",
                    mech.name,
                    mech.coordinates.join(" "),
                    legs.join(" "),
                    mech.actuator_names().join(" ")
                )
            }
        }
    }
}
