//! Joint trajectories: the motion laws of the source papers, each giving position, velocity
//! and acceleration in closed form, and a [`Trajectory`] that moves every joint of a robot
//! by one law. Read from TOML by [`parse`] (format in `docs/FORMAT.md`).
//!
//! | law | paper | definition |
//! |---|---|---|
//! | [`Law::Cubic`] | 002 | Hermite cubic segments through via points `(t, q, qd)` |
//! | [`Law::Quintic`] | - | quintic segments through `(t, q, qd, qdd)` |
//! | [`Law::Cycloidal`] | 001 | `q0 + (q1 - q0) (s - sin(2 pi s) / (2 pi))`, `s = (t - t0) / T` |
//! | [`Law::Sinusoid`] | 000 | `offset + amplitude sin(2 pi f t + phase)` |
//! | [`Law::Steps`] | 002 | `offset + sum step(t, t0, h0, t1, h1)`, ADAMS' cubic STEP |
//! | [`Law::Fourier`] | | `offset + sum_k s_k sin(2 pi k f t) + c_k cos(2 pi k f t)`, exciting motions for identification |
//!
//! Before its first time and after its last, a law holds its end position at rest.

pub mod parse;

pub use parse::{TrajectoryError, load_path as load, parse_str};

use std::f64::consts::PI;

/// Position, velocity and acceleration of one coordinate.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Sample {
    pub q: f64,
    pub qd: f64,
    pub qdd: f64,
}

impl Sample {
    /// Standing still at `q`.
    pub fn at_rest(q: f64) -> Sample {
        Sample {
            q,
            qd: 0.0,
            qdd: 0.0,
        }
    }
}

/// One coordinate's motion, in SI units (rad or m, s).
#[derive(Debug, Clone, PartialEq)]
pub enum Law {
    Constant(f64),
    /// Via points `[t, q, qd]`, times strictly increasing.
    Cubic(Vec<[f64; 3]>),
    /// Via points `[t, q, qd, qdd]`, times strictly increasing.
    Quintic(Vec<[f64; 4]>),
    Cycloidal {
        t0: f64,
        t1: f64,
        q0: f64,
        q1: f64,
    },
    Sinusoid {
        offset: f64,
        amplitude: f64,
        /// Hz.
        frequency: f64,
        /// rad.
        phase: f64,
    },
    /// `offset + sum_k s_k sin(2 pi k f t) + c_k cos(2 pi k f t)` over rows `[s_k, c_k]`,
    /// `k = 1, 2, ..`: a periodic motion of base frequency `f` (Hz).
    Fourier {
        offset: f64,
        frequency: f64,
        harmonics: Vec<[f64; 2]>,
    },
    /// `offset + sum step(t, t0, h0, t1, h1)` over `[t0, h0, t1, h1]` rows.
    Steps {
        offset: f64,
        steps: Vec<[f64; 4]>,
    },
}

/// ADAMS' STEP function: `h0` up to `t0`, `h1` from `t1`, and between them the cubic
/// `h0 + (h1 - h0) s^2 (3 - 2 s)`, `s = (t - t0) / (t1 - t0)`; with its two time derivatives.
pub fn step(t: f64, t0: f64, h0: f64, t1: f64, h1: f64) -> Sample {
    if t <= t0 {
        return Sample::at_rest(h0);
    }
    if t >= t1 {
        return Sample::at_rest(h1);
    }
    let span = t1 - t0;
    let s = (t - t0) / span;
    let a = h1 - h0;
    Sample {
        q: h0 + a * s * s * (3.0 - 2.0 * s),
        qd: a * 6.0 * s * (1.0 - s) / span,
        qdd: a * (6.0 - 12.0 * s) / (span * span),
    }
}

impl Law {
    pub fn sample(&self, t: f64) -> Sample {
        match self {
            Law::Constant(q) => Sample::at_rest(*q),
            Law::Cubic(points) => segments(points, t, |a, b, t| {
                hermite(
                    t - a[0],
                    b[0] - a[0],
                    [a[1], a[2], 0.0],
                    [b[1], b[2], 0.0],
                    false,
                )
            }),
            Law::Quintic(points) => segments(points, t, |a, b, t| {
                hermite(
                    t - a[0],
                    b[0] - a[0],
                    [a[1], a[2], a[3]],
                    [b[1], b[2], b[3]],
                    true,
                )
            }),
            &Law::Cycloidal { t0, t1, q0, q1 } => {
                if t <= t0 {
                    return Sample::at_rest(q0);
                }
                if t >= t1 {
                    return Sample::at_rest(q1);
                }
                let span = t1 - t0;
                let s = (t - t0) / span;
                let h = q1 - q0;
                let w = 2.0 * PI * s;
                Sample {
                    q: q0 + h * (s - w.sin() / (2.0 * PI)),
                    qd: h / span * (1.0 - w.cos()),
                    qdd: h / (span * span) * 2.0 * PI * w.sin(),
                }
            }
            &Law::Sinusoid {
                offset,
                amplitude,
                frequency,
                phase,
            } => {
                let w = 2.0 * PI * frequency;
                let (s, c) = (w * t + phase).sin_cos();
                Sample {
                    q: offset + amplitude * s,
                    qd: amplitude * w * c,
                    qdd: -amplitude * w * w * s,
                }
            }
            Law::Fourier {
                offset,
                frequency,
                harmonics,
            } => {
                let mut out = Sample::at_rest(*offset);
                for (k, [sine, cosine]) in harmonics.iter().enumerate() {
                    let w = 2.0 * PI * frequency * (k + 1) as f64;
                    let (s, c) = (w * t).sin_cos();
                    out.q += sine * s + cosine * c;
                    out.qd += w * (sine * c - cosine * s);
                    out.qdd -= w * w * (sine * s + cosine * c);
                }
                out
            }
            Law::Steps { offset, steps } => {
                steps.iter().fold(Sample::at_rest(*offset), |acc, r| {
                    let s = step(t, r[0], r[1], r[2], r[3]);
                    Sample {
                        q: acc.q + s.q,
                        qd: acc.qd + s.qd,
                        qdd: acc.qdd + s.qdd,
                    }
                })
            }
        }
    }

    /// The time after which the law is at rest (0 for constants; one period for sinusoids).
    pub fn end(&self) -> f64 {
        match self {
            Law::Constant(_) => 0.0,
            Law::Cubic(p) => p.last().map_or(0.0, |p| p[0]),
            Law::Quintic(p) => p.last().map_or(0.0, |p| p[0]),
            Law::Cycloidal { t1, .. } => *t1,
            Law::Sinusoid { frequency, .. } | Law::Fourier { frequency, .. } => 1.0 / frequency,
            Law::Steps { steps, .. } => steps.iter().fold(0.0, |m, s| m.max(s[2])),
        }
    }
}

/// Evaluates the segment that holds `t`, or holds an end point at rest.
fn segments<const N: usize>(
    points: &[[f64; N]],
    t: f64,
    segment: impl Fn(&[f64; N], &[f64; N], f64) -> Sample,
) -> Sample {
    let (first, last) = (&points[0], &points[points.len() - 1]);
    if t <= first[0] {
        return Sample::at_rest(first[1]);
    }
    if t >= last[0] {
        return Sample::at_rest(last[1]);
    }
    let k = points.partition_point(|p| p[0] <= t) - 1;
    segment(&points[k], &points[k + 1], t)
}

/// The polynomial on `[0, span]` that meets position, velocity (and, for `quintic`,
/// acceleration) at both ends, evaluated at `tau`.
fn hermite(tau: f64, span: f64, a: [f64; 3], b: [f64; 3], quintic: bool) -> Sample {
    let (t1, t2) = (span, span * span);
    let mut c = [a[0], a[1], 0.0, 0.0, 0.0, 0.0];
    if quintic {
        c[2] = a[2] / 2.0;
        let (t3, t4, t5) = (t2 * t1, t2 * t2, t2 * t2 * t1);
        let d0 = b[0] - a[0] - a[1] * t1 - c[2] * t2;
        let d1 = b[1] - a[1] - a[2] * t1;
        let d2 = b[2] - a[2];
        c[3] = (20.0 * d0 - 8.0 * d1 * t1 + d2 * t2) / (2.0 * t3);
        c[4] = (-30.0 * d0 + 14.0 * d1 * t1 - 2.0 * d2 * t2) / (2.0 * t4);
        c[5] = (12.0 * d0 - 6.0 * d1 * t1 + d2 * t2) / (2.0 * t5);
    } else {
        let d0 = b[0] - a[0] - a[1] * t1;
        let d1 = b[1] - a[1];
        c[2] = (3.0 * d0 - d1 * t1) / t2;
        c[3] = (d1 * t1 - 2.0 * d0) / (t2 * t1);
    }
    let p = |t: f64| c[0] + t * (c[1] + t * (c[2] + t * (c[3] + t * (c[4] + t * c[5]))));
    let v = |t: f64| c[1] + t * (2.0 * c[2] + t * (3.0 * c[3] + t * (4.0 * c[4] + t * 5.0 * c[5])));
    let acc = |t: f64| 2.0 * c[2] + t * (6.0 * c[3] + t * (12.0 * c[4] + t * 20.0 * c[5]));
    Sample {
        q: p(tau),
        qd: v(tau),
        qdd: acc(tau),
    }
}

/// A motion of every joint of a robot, with the sampling that analyses use.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    /// One law per joint, in coordinate order.
    pub laws: Vec<Law>,
    /// s.
    pub duration: f64,
    /// Hz.
    pub sample_rate: f64,
}

impl Trajectory {
    /// Positions, velocities and accelerations of all joints at time `t`.
    pub fn sample(&self, t: f64, q: &mut [f64], qd: &mut [f64], qdd: &mut [f64]) {
        for (i, law) in self.laws.iter().enumerate() {
            let s = law.sample(t);
            q[i] = s.q;
            qd[i] = s.qd;
            qdd[i] = s.qdd;
        }
    }

    /// Number of samples from 0 to the duration inclusive.
    pub fn samples(&self) -> usize {
        (self.duration * self.sample_rate).round() as usize + 1
    }

    /// Time of sample `k`.
    pub fn time(&self, k: usize) -> f64 {
        k as f64 / self.sample_rate
    }
}
