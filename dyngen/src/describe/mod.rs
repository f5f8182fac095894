//! The robot description as written, before validation: every value keeps the span it was read
//! from so that validation can point at it.
//!
//! Both front ends ([`toml`] and [`urdf`]) produce the same [`Description`]; values are already
//! converted to SI units, but nothing is checked beyond syntax and types.

pub mod reader;
pub mod toml;
pub mod units;
pub mod urdf;

use crate::diag::{SourceFile, Span};
use std::sync::Arc;

/// A value with the span of the text it came from.
#[derive(Debug, Clone, PartialEq)]
pub struct Sp<T> {
    pub value: T,
    pub span: Span,
}

impl<T> Sp<T> {
    pub fn new(value: T, span: Span) -> Self {
        Sp { value, span }
    }
}

/// Where the description came from; decides a few policies (URDF names are sanitised with a
/// warning, TOML names must already be identifiers).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    Toml,
    Urdf,
}

#[derive(Debug, Clone)]
pub struct Description {
    pub file: Arc<SourceFile>,
    pub format: Format,
    pub name: Sp<String>,
    /// Gravity in the base frame, m/s^2; `None` means (0, 0, -9.81).
    pub gravity: Option<Sp<[f64; 3]>>,
    /// TOML `[robot] base`: `"fixed"` (the default) or `"floating"`, as written.
    pub base: Option<Sp<String>>,
    pub links: Vec<LinkDesc>,
    pub joints: Vec<JointDesc>,
    pub loads: Vec<LoadDesc>,
    /// Extra named frames (TOML `[[frame]]`: tool points, sensors).
    pub frames: Vec<FrameDesc>,
}

/// A named frame fixed on a link: its origin and roll-pitch-yaw in the link frame.
#[derive(Debug, Clone)]
pub struct FrameDesc {
    pub name: Sp<String>,
    pub link: Sp<String>,
    pub xyz: Sp<[f64; 3]>,
    pub rpy: Sp<[f64; 3]>,
    pub span: Span,
}

#[derive(Debug, Clone)]
pub struct LinkDesc {
    pub name: Sp<String>,
    pub inertial: Option<InertialDesc>,
    pub span: Span,
}

/// Mass properties of a body: mass, centre of mass and inertia about the centre of mass.
#[derive(Debug, Clone)]
pub struct InertialDesc {
    pub mass: Sp<f64>,
    /// Centre of mass in the link frame, m.
    pub com: Sp<[f64; 3]>,
    /// Orientation of the inertia frame in the link frame (URDF `<inertial><origin rpy>`).
    pub rpy: Sp<[f64; 3]>,
    pub inertia: InertiaDesc,
    pub span: Span,
}

/// The six entries of an inertia tensor as both formats name them, with their row and column.
pub(crate) const INERTIA_KEYS: [(&str, usize, usize); 6] = [
    ("ixx", 0, 0),
    ("iyy", 1, 1),
    ("izz", 2, 2),
    ("ixy", 0, 1),
    ("ixz", 0, 2),
    ("iyz", 1, 2),
];

#[derive(Debug, Clone)]
pub struct InertiaDesc {
    /// Row-major 3x3 tensor about the centre of mass, kg m^2, as written (may be asymmetric).
    pub matrix: [[f64; 3]; 3],
    /// One span per entry, for messages about a single component.
    pub spans: [[Span; 3]; 3],
    pub span: Span,
}

impl InertiaDesc {
    pub fn zero(span: Span) -> Self {
        InertiaDesc {
            matrix: [[0.0; 3]; 3],
            spans: std::array::from_fn(|_| std::array::from_fn(|_| span.clone())),
            span,
        }
    }
}

#[derive(Debug, Clone)]
pub struct JointDesc {
    pub name: Sp<String>,
    /// As written: "revolute", "continuous", "prismatic", "fixed", or anything else (refused).
    pub kind: Sp<String>,
    pub parent: Sp<String>,
    pub child: Sp<String>,
    pub placement: PlacementDesc,
    /// Axis in the joint frame; `None` means the format's default.
    pub axis: Option<Sp<[f64; 3]>>,
    pub limits: LimitsDesc,
    pub actuator: ActuatorDesc,
    /// A URDF `<mimic>`: the joint follows another.
    pub mimic: Option<MimicDesc>,
    pub span: Span,
}

/// `<mimic joint="j" multiplier="k" offset="c"/>`: `q = k q_j + c` (defaults `k = 1`, `c = 0`).
#[derive(Debug, Clone)]
pub struct MimicDesc {
    pub joint: Sp<String>,
    pub multiplier: Option<Sp<f64>>,
    pub offset: Option<Sp<f64>>,
    pub span: Span,
}

#[derive(Debug, Clone)]
pub enum PlacementDesc {
    /// Joint frame in the parent link frame: translation, then fixed-axis roll-pitch-yaw.
    Origin {
        xyz: Sp<[f64; 3]>,
        rpy: Sp<[f64; 3]>,
    },
    /// Denavit-Hartenberg parameters; the joint moves about (or along) the local z axis.
    Dh {
        convention: Sp<DhConvention>,
        a: Sp<f64>,
        alpha: Sp<f64>,
        d: Sp<f64>,
        theta: Sp<f64>,
        span: Span,
    },
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DhConvention {
    /// Distal (Denavit-Hartenberg 1955, Spong): `Rz(theta) Tz(d) Tx(a) Rx(alpha)`.
    Standard,
    /// Proximal (Craig): `Rx(alpha) Tx(a) Rz(theta) Tz(d)`.
    Modified,
}

#[derive(Debug, Clone, Default)]
pub struct LimitsDesc {
    pub lower: Option<Sp<f64>>,
    pub upper: Option<Sp<f64>>,
    pub velocity: Option<Sp<f64>>,
    pub effort: Option<Sp<f64>>,
}

#[derive(Debug, Clone, Default)]
pub struct ActuatorDesc {
    pub gear_ratio: Option<Sp<f64>>,
    pub rotor_inertia: Option<Sp<f64>>,
    pub viscous: Option<Sp<f64>>,
    pub coulomb: Option<Sp<f64>>,
    pub coulomb_smoothing: Option<Sp<f64>>,
    pub dc_motor: Option<DcMotorDesc>,
    pub hydraulic: Option<HydraulicDesc>,
}

/// Paper 004's permanent-magnet DC motor with negligible inductance. The rotor inertia and
/// the gear ratio are the actuator's own `rotor_inertia` and `gear_ratio`.
#[derive(Debug, Clone)]
pub struct DcMotorDesc {
    /// R, ohm.
    pub resistance: Option<Sp<f64>>,
    /// K, N m/A (equal to the back-EMF constant in V s/rad).
    pub torque_constant: Option<Sp<f64>>,
    /// Kd, viscous friction on the motor shaft, N m s/rad.
    pub viscous: Option<Sp<f64>>,
    pub span: Span,
}

/// Paper 004's third-order linearised electro-hydraulic actuator (servo-valve and piston).
/// Its viscous friction B is the actuator's `viscous`.
#[derive(Debug, Clone)]
pub struct HydraulicDesc {
    /// S, m^2.
    pub piston_area: Option<Sp<f64>>,
    /// m, kg: moves with the joint, added to the diagonal of M.
    pub piston_mass: Option<Sp<f64>>,
    /// C, oil leakage, m^3/(s Pa).
    pub leakage: Option<Sp<f64>>,
    /// b, oil bulk modulus, Pa.
    pub bulk_modulus: Option<Sp<f64>>,
    /// V, trapped oil volume, m^3.
    pub volume: Option<Sp<f64>>,
    /// Kq, servo-valve flow gain, m^3/(s A).
    pub flow_gain: Option<Sp<f64>>,
    /// Kc, servo-valve flow-pressure coefficient, m^3/(s Pa).
    pub pressure_gain: Option<Sp<f64>>,
    pub span: Span,
}

/// A payload rigidly attached to a link, or a constant force on it.
#[derive(Debug, Clone)]
pub struct LoadDesc {
    pub link: Sp<String>,
    pub inertial: Option<InertialDesc>,
    pub force: Option<ForceDesc>,
    pub span: Span,
}

#[derive(Debug, Clone)]
pub struct ForceDesc {
    /// Force in the base (world) frame, N.
    pub force: Sp<[f64; 3]>,
    /// Point of application in the link frame, m.
    pub point: Sp<[f64; 3]>,
}
