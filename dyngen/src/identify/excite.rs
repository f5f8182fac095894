//! Exciting motions for identification (`dyngen excite`): a Fourier series per joint.

use super::base_rows;
use crate::algo::prepare::Model;
use nalgebra::{DMatrix, DVector, SymmetricEigen};

/// An exciting trajectory: a Fourier series per joint and the condition number of the
/// stacked base regressor along it.
#[derive(Debug, Clone)]
pub struct Excitation {
    pub trajectory: crate::trajectory::Trajectory,
    pub condition_number: f64,
}

/// Samples per period at which an excitation's condition number is evaluated.
const EXCITE_SAMPLES: usize = 120;

/// Each joint's centre and the half-width its motion may use: 90 % of the half range
/// between its limits, or of +-pi (revolute) or +-0.2 m (prismatic) where it has none.
fn room(robot: &crate::Robot) -> Vec<(f64, f64)> {
    robot
        .joints
        .iter()
        .map(|j| {
            let free = match j.kind {
                crate::model::JointKind::Revolute => std::f64::consts::PI,
                crate::model::JointKind::Prismatic => 0.2,
            };
            let lower = j.limits.lower.unwrap_or(-free);
            let upper = j.limits.upper.unwrap_or(free);
            (0.5 * (lower + upper), 0.45 * (upper - lower))
        })
        .collect()
}

/// The condition number of the base regressor stacked along a trajectory's first period.
fn condition(model: &Model, t: &crate::trajectory::Trajectory) -> f64 {
    let base = model.base();
    let n = model.dof();
    let nb = base.columns.len();
    let mut gram = DMatrix::<f64>::zeros(nb, nb);
    let (mut q, mut qd, mut qdd) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    for k in 0..EXCITE_SAMPLES {
        t.sample(
            t.duration * k as f64 / EXCITE_SAMPLES as f64,
            &mut q,
            &mut qd,
            &mut qdd,
        );
        for row in base_rows(model, base, &q, &qd, &qdd).chunks(nb.max(1)) {
            let y = DVector::from_column_slice(row);
            gram += &y * y.transpose();
        }
    }
    let e = SymmetricEigen::new(gram).eigenvalues;
    let smallest = e.min();
    if smallest > 0.0 {
        (e.max() / smallest).sqrt()
    } else {
        f64::INFINITY
    }
}

/// A Fourier excitation for `robot`: `harmonics` of base frequency `1 / duration` per joint,
/// each joint within its limits and its velocity limit (the sum of the harmonics'
/// amplitudes, and of their rates, bound it), the coefficients chosen by a seeded random
/// search and then a descent one joint at a time to lower the condition number of the
/// stacked base regressor. `iterations` bounds the work (each evaluates the condition once).
pub fn excite(
    robot: &crate::Robot,
    model: &Model,
    duration: f64,
    harmonics: usize,
    sample_rate: f64,
    iterations: usize,
) -> Excitation {
    use crate::trajectory::{Law, Trajectory};
    let frequency = 1.0 / duration;
    let room = room(robot);
    let mut rng = crate::algo::parameters::SplitMix::new(0x0E8C_17E5);
    // Coefficients scaled so that the joint's position and speed bounds hold.
    let law = |j: usize, raw: &[[f64; 2]]| -> Law {
        let (centre, half) = room[j];
        let sum: f64 = raw.iter().map(|h| h[0].abs() + h[1].abs()).sum();
        let rate: f64 = (raw.iter().enumerate())
            .map(|(k, h)| {
                2.0 * std::f64::consts::PI * frequency * (k + 1) as f64 * (h[0].abs() + h[1].abs())
            })
            .sum();
        let mut scale = if sum > 0.0 { half / sum } else { 0.0 };
        if let Some(v) = robot.joints[j].limits.velocity
            && rate * scale > 0.9 * v
        {
            scale = 0.9 * v / rate;
        }
        Law::Fourier {
            offset: centre,
            frequency,
            harmonics: raw.iter().map(|h| [h[0] * scale, h[1] * scale]).collect(),
        }
    };
    let build = |raw: &[Vec<[f64; 2]>]| Trajectory {
        laws: (0..raw.len()).map(|j| law(j, &raw[j])).collect(),
        duration,
        sample_rate,
    };
    let random = |rng: &mut crate::algo::parameters::SplitMix| -> Vec<[f64; 2]> {
        (0..harmonics)
            .map(|k| {
                // Higher harmonics smaller, so the motion is not all fast.
                let w = 1.0 / (k + 1) as f64;
                [w * rng.symmetric(), w * rng.symmetric()]
            })
            .collect()
    };
    let n = robot.dof();
    let starts = (iterations / 4).max(1);
    let mut best: Vec<Vec<[f64; 2]>> = (0..n).map(|_| random(&mut rng)).collect();
    let mut best_c = condition(model, &build(&best));
    for _ in 1..starts {
        let candidate: Vec<Vec<[f64; 2]>> = (0..n).map(|_| random(&mut rng)).collect();
        let c = condition(model, &build(&candidate));
        if c < best_c {
            (best, best_c) = (candidate, c);
        }
    }
    let mut step = 0.3;
    for i in 0..iterations.saturating_sub(starts) {
        let j = i % n.max(1);
        let mut candidate = best.clone();
        for h in &mut candidate[j] {
            h[0] += step * rng.symmetric();
            h[1] += step * rng.symmetric();
        }
        let c = condition(model, &build(&candidate));
        if c < best_c {
            (best, best_c) = (candidate, c);
        } else if j + 1 == n {
            step = (step * 0.97).max(0.02);
        }
    }
    Excitation {
        trajectory: build(&best),
        condition_number: best_c,
    }
}

/// An excitation as a trajectory file for `dyngen analyze` and `simulate`.
pub fn trajectory_toml(robot: &crate::Robot, e: &Excitation) -> String {
    use crate::trajectory::Law;
    let t = &e.trajectory;
    let mut s = format!(
        "# An exciting motion for identifying robot `{}` (written by `dyngen excite`): per joint a\n\
         # Fourier series of base frequency 1/{} Hz within the joint limits, chosen to lower the\n\
         # condition number of the stacked base regressor ({:.1} here).\n\n\
         [trajectory]\nduration = {}\nsample_rate = {}\n",
        crate::ident::comment_safe(&robot.name),
        t.duration,
        e.condition_number,
        t.duration,
        t.sample_rate
    );
    for (j, law) in robot.joints.iter().zip(&t.laws) {
        let Law::Fourier {
            offset,
            frequency,
            harmonics,
        } = law
        else {
            continue;
        };
        let rows: Vec<String> = harmonics
            .iter()
            .map(|h| format!("[{:?}, {:?}]", h[0], h[1]))
            .collect();
        s.push_str(&format!(
            "\n[[joint]]\nname = {}\nlaw = \"fourier\"\noffset = {offset:?}\nfrequency = {frequency:?}\nharmonics = [{}]\n",
            toml_string(&j.name),
            rows.join(", ")
        ));
    }
    s
}

/// A TOML basic string holding `text`.
fn toml_string(text: &str) -> String {
    let mut s = String::from("\"");
    for c in text.chars() {
        match c {
            '"' => s.push_str("\\\""),
            '\\' => s.push_str("\\\\"),
            c if c.is_control() => s.push_str(&format!("\\u{:04X}", c as u32)),
            c => s.push(c),
        }
    }
    s.push('"');
    s
}
