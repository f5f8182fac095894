//! Closed-form inverse kinematics over any scalar: the platform pose from the coordinates,
//! then each leg's joint values and segment frames from its base and platform points.
//! Square roots and divisions that need a reachable, non-singular pose are guarded by
//! [`Check`]s, which the generated code turns into early `Err` returns.

use super::model::{Leg, LegKind, Mechanism};
use crate::geom::{
    Mat3, Vec3, add, columns, cross, dot, elementary, lit3, mat_mul, mat_t_vec, mat_vec, scale, sub,
};
use crate::sym::{Context, Scalar};

/// Why a pose is refused.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Fault {
    /// A leg cannot reach the pose (length or slide out of range, crank equation without
    /// solution, platform point off an RRS leg's plane).
    Unreachable,
    /// A leg is at a singularity of its own joints (a universal joint folded onto its first
    /// axis, a platform point on a crank axis).
    LegSingular,
    /// A pose expression is undefined at the coordinates (no leg: `leg` is 0).
    Undefined,
}

/// `min <= value <= max`, or the pose is refused with `fault` on leg `leg`.
#[derive(Debug, Clone, Copy)]
pub struct Check<S> {
    pub value: S,
    pub min: f64,
    pub max: f64,
    pub fault: Fault,
    pub leg: usize,
}

/// How a segment is oriented.
#[derive(Debug, Clone, Copy)]
pub enum Attitude<S> {
    /// A full frame (columns are the segment's axes in the base frame).
    Frame(Mat3<S>),
    /// An axisymmetric rod along this unit direction, without spin (SPS legs).
    Axis(Vec3<S>),
}

#[derive(Debug, Clone, Copy)]
pub struct Segment<S> {
    pub origin: Vec3<S>,
    pub attitude: Attitude<S>,
}

#[derive(Debug, Clone)]
pub struct LegPose<S> {
    /// In the order of `LegKind::joints`.
    pub joints: Vec<S>,
    /// In the order of `LegKind::segments`.
    pub segments: [Segment<S>; 2],
}

#[derive(Debug, Clone)]
pub struct Configuration<S> {
    pub position: Vec3<S>,
    /// The three Euler angles, dependent ones included, in the mechanism's `euler` order.
    pub angles: Vec3<S>,
    pub rotation: Mat3<S>,
    pub legs: Vec<LegPose<S>>,
    pub checks: Vec<Check<S>>,
}

/// How far (relative to crank + link) an RRS leg's platform point may leave the leg's plane:
/// loose enough for f32 rounding of the pose expressions (about 5e-9), tight enough to
/// catch expressions that do not keep the point in the plane.
pub const PLANE_TOLERANCE: f64 = 1e-6;

/// The smallest `sqrt(uy^2 + uz^2)` of a universal joint (the cosine of its second angle).
pub const U_JOINT_MARGIN: f64 = 1e-6;

/// Where the platform is: its origin, its Euler angles and its rotation.
struct Platform<S> {
    position: Vec3<S>,
    angles: Vec3<S>,
    rotation: Mat3<S>,
}

/// The platform at coordinates `x`.
fn platform<C: Context>(
    cx: &C,
    mech: &Mechanism,
    x: &[C::S],
    checks: &mut Vec<Check<C::S>>,
) -> Platform<C::S> {
    let mut domain = Vec::new();
    let position = std::array::from_fn(|i| mech.position[i].eval_guarded(cx, x, &mut domain));
    let first = mech.angles[0].eval_guarded(cx, x, &mut domain);
    let mut angles = [first; 3];
    let mut rotation = elementary(cx, mech.euler[0], first);
    for (k, angle) in angles.iter_mut().enumerate().skip(1) {
        *angle = mech.angles[k].eval_guarded(cx, x, &mut domain);
        rotation = mat_mul(rotation, elementary(cx, mech.euler[k], *angle));
    }
    checks.extend(domain.into_iter().map(|(value, min)| Check {
        value,
        min,
        max: f64::INFINITY,
        fault: Fault::Undefined,
        leg: 0,
    }));
    Platform {
        position,
        angles,
        rotation,
    }
}

/// Every leg's closed-form inverse kinematics at coordinates `x`.
pub fn configuration<C: Context>(cx: &C, mech: &Mechanism, x: &[C::S]) -> Configuration<C::S> {
    let mut checks = Vec::new();
    let Platform {
        position,
        angles,
        rotation,
    } = platform(cx, mech, x, &mut checks);
    let legs = mech
        .legs
        .iter()
        .enumerate()
        .map(|(i, leg)| {
            let tip = add(position, mat_vec(rotation, lit3(cx, leg.platform)));
            leg_pose(cx, leg, i, tip, &mut checks)
        })
        .collect();
    Configuration {
        position,
        angles,
        rotation,
        legs,
        checks,
    }
}

/// A universal joint with base frame `frame` (columns: first axis, second axis at zero,
/// neutral direction) pointing its output along unit `u`: the output frame and the two
/// angles. `Rx(u1) Ry(u2)` applied in `frame` turns its z onto `u`.
fn universal<C: Context>(
    cx: &C,
    frame: Mat3<C::S>,
    u: Vec3<C::S>,
    leg: usize,
    checks: &mut Vec<Check<C::S>>,
) -> (Mat3<C::S>, C::S, C::S) {
    let l = mat_t_vec(frame, u);
    let rho = (l[1] * l[1] + l[2] * l[2]).sqrt();
    checks.push(Check {
        value: rho,
        min: U_JOINT_MARGIN,
        max: f64::INFINITY,
        fault: Fault::LegSingular,
        leg,
    });
    let (c1, s1, s2) = (l[2] / rho, -l[1] / rho, l[0]);
    let zero = cx.lit(0.0);
    let local = [
        [rho, zero, s2],
        [s1 * s2, c1, -(s1 * rho)],
        [-(c1 * s2), s1, c1 * rho],
    ];
    (mat_mul(frame, local), s1.atan2(c1), s2.atan2(rho))
}

/// The shortest leg accepted without a `length` range (m): the leg direction divides by it.
pub const MIN_LENGTH: f64 = 1e-9;

fn range_check<S: Copy>(value: S, leg: &Leg, i: usize, checks: &mut Vec<Check<S>>) {
    let (min, max) = leg.range.unwrap_or((MIN_LENGTH, f64::INFINITY));
    checks.push(Check {
        value,
        min,
        max,
        fault: Fault::Unreachable,
        leg: i,
    });
}

fn leg_pose<C: Context>(
    cx: &C,
    leg: &Leg,
    i: usize,
    tip: Vec3<C::S>,
    checks: &mut Vec<Check<C::S>>,
) -> LegPose<C::S> {
    let base = lit3(cx, leg.base);
    let axis = lit3(cx, leg.axis);
    let neutral = lit3(cx, leg.neutral);
    let w = sub(tip, base);
    let frame =
        |first: Vec3<C::S>, zero_dir: Vec3<C::S>| columns(first, cross(zero_dir, first), zero_dir);
    match leg.kind {
        LegKind::Ups | LegKind::Sps => {
            let length = dot(w, w).sqrt();
            range_check(length, leg, i, checks);
            let u = scale(w, cx.lit(1.0) / length);
            if leg.kind == LegKind::Sps {
                let rod = Attitude::Axis(u);
                return LegPose {
                    joints: vec![length],
                    segments: [
                        Segment {
                            origin: base,
                            attitude: rod,
                        },
                        Segment {
                            origin: tip,
                            attitude: rod,
                        },
                    ],
                };
            }
            let (r, u1, u2) = universal(cx, frame(axis, neutral), u, i, checks);
            LegPose {
                joints: vec![u1, u2, length],
                segments: [
                    Segment {
                        origin: base,
                        attitude: Attitude::Frame(r),
                    },
                    Segment {
                        origin: tip,
                        attitude: Attitude::Frame(r),
                    },
                ],
            }
        }
        LegKind::Rrs | LegKind::Rus => {
            let (l1, l2) = (leg.crank, leg.link);
            let e2 = cross(axis, neutral);
            let (a, b) = (dot(w, neutral), dot(w, e2));
            let c = (dot(w, w) + cx.lit(l1 * l1 - l2 * l2)) / cx.lit(2.0 * l1);
            let r2 = a * a + b * b;
            checks.push(Check {
                value: r2 / cx.lit(l1 * l1),
                min: 1e-12,
                max: f64::INFINITY,
                fault: Fault::LegSingular,
                leg: i,
            });
            let disc = r2 - c * c;
            checks.push(Check {
                value: disc / cx.lit(l1 * l1),
                min: 0.0,
                max: f64::INFINITY,
                fault: Fault::Unreachable,
                leg: i,
            });
            // The crank turns by +-acos(c / r) from the platform point's direction, written
            // without trigonometry: e = (c (a e1 + b e2) + branch sqrt(disc) (a e2 - b e1)) / r^2.
            let root = cx.lit(leg.branch) * disc.sqrt();
            let inv = cx.lit(1.0) / r2;
            let ca = c * a - root * b;
            let cb = c * b + root * a;
            let e = scale(add(scale(neutral, ca), scale(e2, cb)), inv);
            let elbow = add(base, scale(e, cx.lit(l1)));
            let v = scale(sub(tip, elbow), cx.lit(1.0 / l2));
            let crank_frame = frame(axis, e);
            let crank_angle = cb.atan2(ca);
            let crank = Segment {
                origin: base,
                attitude: Attitude::Frame(crank_frame),
            };
            if leg.kind == LegKind::Rrs {
                let off_plane = dot(w, axis) / cx.lit(l1 + l2);
                checks.push(Check {
                    value: off_plane,
                    min: -PLANE_TOLERANCE,
                    max: PLANE_TOLERANCE,
                    fault: Fault::Unreachable,
                    leg: i,
                });
                let link = Segment {
                    origin: elbow,
                    attitude: Attitude::Frame(frame(axis, v)),
                };
                return LegPose {
                    joints: vec![crank_angle, dot(v, e2).atan2(dot(v, neutral))],
                    segments: [crank, link],
                };
            }
            let (r, u1, u2) = universal(cx, crank_frame, v, i, checks);
            LegPose {
                joints: vec![crank_angle, u1, u2],
                segments: [
                    crank,
                    Segment {
                        origin: elbow,
                        attitude: Attitude::Frame(r),
                    },
                ],
            }
        }
        LegKind::Pus => {
            let l2 = leg.link;
            let wa = dot(w, axis);
            let disc = wa * wa - dot(w, w) + cx.lit(l2 * l2);
            checks.push(Check {
                value: disc / cx.lit(l2 * l2),
                min: 0.0,
                max: f64::INFINITY,
                fault: Fault::Unreachable,
                leg: i,
            });
            let slide = wa - cx.lit(leg.branch) * disc.sqrt();
            let (min, max) = leg.range.unwrap_or((f64::NEG_INFINITY, f64::INFINITY));
            checks.push(Check {
                value: slide,
                min,
                max,
                fault: Fault::Unreachable,
                leg: i,
            });
            let slider = add(base, scale(axis, slide));
            let v = scale(sub(tip, slider), cx.lit(1.0 / l2));
            let u_frame = frame(cross(neutral, axis), neutral);
            let (r, u1, u2) = universal(cx, u_frame, v, i, checks);
            LegPose {
                joints: vec![slide, u1, u2],
                segments: [
                    Segment {
                        origin: slider,
                        attitude: Attitude::Frame(u_frame),
                    },
                    Segment {
                        origin: slider,
                        attitude: Attitude::Frame(r),
                    },
                ],
            }
        }
    }
}
