//! The IR of a parallel mechanism: a platform whose pose is a function of the coordinates,
//! and legs between base points and platform points. Everything in SI units, base frame.

use super::expr::Expr;
use crate::geom::Vec3;
use crate::model::{Inertia, JointKind};

#[derive(Debug, Clone, PartialEq)]
pub struct Mechanism {
    pub name: String,
    pub gravity: Vec3,
    /// Names of the generalised coordinates `x`, in order.
    pub coordinates: Vec<String>,
    /// The Euler sequence: `R = R_e0(phi0) R_e1(phi1) R_e2(phi2)` about moving axes
    /// (0 = x, 1 = y, 2 = z).
    pub euler: [usize; 3],
    /// Platform origin in the base frame, each entry an expression of the coordinates.
    pub position: [Expr; 3],
    /// The three Euler angles, in the order of `euler`.
    pub angles: [Expr; 3],
    /// A pose inside the workspace (coordinate values): where the reference's loop-closure
    /// solver starts, and the centre of the random poses of the tests.
    pub home: Vec<f64>,
    /// The platform's mass properties in the platform frame.
    pub platform: Inertia,
    /// A constant wrench on the platform (paper 003's `F_s`).
    pub load: Option<Wrench>,
    pub legs: Vec<Leg>,
}

/// A force of constant world direction at a platform point, and a constant world moment.
#[derive(Debug, Clone, PartialEq)]
pub struct Wrench {
    pub force: Vec3,
    /// Where the force acts, in the platform frame.
    pub point: Vec3,
    pub moment: Vec3,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LegKind {
    /// Universal joint at the base, prismatic, spherical at the platform.
    Ups,
    /// Spherical at both ends, prismatic between; the spin about the leg axis is free and
    /// does not couple (its bodies are axisymmetric).
    Sps,
    /// Revolute crank at the base, revolute elbow parallel to it, spherical at the platform.
    Rrs,
    /// Revolute crank, universal elbow, spherical at the platform.
    Rus,
    /// Prismatic slider at the base, universal joint on it, spherical at the platform.
    Pus,
}

impl LegKind {
    pub const ALL: [(&'static str, LegKind); 5] = [
        ("UPS", LegKind::Ups),
        ("SPS", LegKind::Sps),
        ("RRS", LegKind::Rrs),
        ("RUS", LegKind::Rus),
        ("PUS", LegKind::Pus),
    ];

    pub fn name(self) -> &'static str {
        LegKind::ALL
            .iter()
            .find(|(_, k)| *k == self)
            .map_or("?", |(n, _)| n)
    }

    /// The leg's joint values, in output order.
    pub fn joints(self) -> &'static [&'static str] {
        match self {
            LegKind::Ups => &["u1", "u2", "length"],
            LegKind::Sps => &["length"],
            LegKind::Rrs => &["crank", "elbow"],
            LegKind::Rus => &["crank", "u1", "u2"],
            LegKind::Pus => &["slide", "u1", "u2"],
        }
    }

    /// What each of [`LegKind::joints`] moves: a length for the prismatic joint or slide,
    /// an angle for the others.
    pub fn joint_kinds(self) -> &'static [JointKind] {
        use JointKind::{Prismatic as P, Revolute as R};
        match self {
            LegKind::Ups => &[R, R, P],
            LegKind::Sps => &[P],
            LegKind::Rrs => &[R, R],
            LegKind::Rus => &[R, R, R],
            LegKind::Pus => &[P, R, R],
        }
    }

    /// The moving segments that carry the leg's bodies, proximal first.
    pub fn segments(self) -> [&'static str; 2] {
        match self {
            LegKind::Ups | LegKind::Sps => ["cylinder", "rod"],
            LegKind::Rrs | LegKind::Rus => ["crank", "link"],
            LegKind::Pus => ["slider", "link"],
        }
    }

    /// True when the leg's segments are axisymmetric rods without spin.
    pub fn spinless(self) -> bool {
        self == LegKind::Sps
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct Leg {
    pub name: String,
    pub kind: LegKind,
    /// The base joint's centre, base frame.
    pub base: Vec3,
    /// The spherical joint's centre, platform frame.
    pub platform: Vec3,
    /// Unit: the universal joint's first axis (UPS), the crank axis (RRS, RUS), the slide
    /// direction (PUS). Unused for SPS.
    pub axis: Vec3,
    /// Unit, perpendicular to `axis`: the leg direction at zero universal-joint angles
    /// (UPS, PUS), the crank direction at zero crank angle (RRS, RUS).
    pub neutral: Vec3,
    /// Allowed range of the length (UPS, SPS) or the slide (PUS).
    pub range: Option<(f64, f64)>,
    /// Crank length (RRS, RUS).
    pub crank: f64,
    /// Length of the distal link (RRS, RUS, PUS).
    pub link: f64,
    /// Assembly branch, +1 or -1 (RRS, RUS, PUS).
    pub branch: f64,
    /// Mass properties of each segment (index into `kind.segments()`), segment frame.
    pub bodies: Vec<(usize, Inertia)>,
    pub actuated: Vec<Actuated>,
}

/// An actuated joint of a leg.
#[derive(Debug, Clone, PartialEq)]
pub struct Actuated {
    /// Index into the leg's `kind.joints()`.
    pub joint: usize,
    /// Rotor inertia reflected to the joint, `n^2 I_r` (kg or kg m^2).
    pub reflected_inertia: f64,
    /// Friction at the joint, `viscous qd + coulomb sign(qd)` (as a robot joint's).
    pub viscous: f64,
    pub coulomb: f64,
}

impl Mechanism {
    pub fn dof(&self) -> usize {
        self.coordinates.len()
    }

    /// What each coordinate measures: an angle where only the Euler angles use it
    /// (`Revolute`), a length where only the position does (`Prismatic`), else either.
    pub fn coordinate_kinds(&self) -> Vec<Option<JointKind>> {
        (0..self.dof())
            .map(|i| {
                let angle = self.angles.iter().any(|e| e.uses(i));
                let length = self.position.iter().any(|e| e.uses(i));
                match (angle, length) {
                    (true, false) => Some(JointKind::Revolute),
                    (false, true) => Some(JointKind::Prismatic),
                    _ => None,
                }
            })
            .collect()
    }

    pub fn actuator_count(&self) -> usize {
        self.legs.iter().map(|l| l.actuated.len()).sum()
    }

    pub fn leg_joint_count(&self) -> usize {
        self.legs.iter().map(|l| l.kind.joints().len()).sum()
    }

    /// `leg.joint` for every actuated joint, in order.
    pub fn actuator_names(&self) -> Vec<String> {
        self.legs
            .iter()
            .flat_map(|l| {
                l.actuated
                    .iter()
                    .map(move |a| format!("{}.{}", l.name, l.kind.joints()[a.joint]))
            })
            .collect()
    }

    /// `leg.joint` for every leg joint, in order.
    pub fn leg_joint_names(&self) -> Vec<String> {
        self.legs
            .iter()
            .flat_map(|l| {
                l.kind
                    .joints()
                    .iter()
                    .map(move |j| format!("{}.{j}", l.name))
            })
            .collect()
    }
}
