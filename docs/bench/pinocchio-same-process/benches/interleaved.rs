//! dyngen against Pinocchio in one process, the two alternating: per robot and function, 15
//! rounds of (dyngen, Pinocchio), each a timed pass of 4 x 1000 calls over the same random
//! states, the next state per call, inputs and outputs through `black_box` (Pinocchio's
//! results stay in its `Data`, as its users read them). Before timing, each pair is checked
//! to give the same numbers (1e-9 relative) on 20 states. Prints, per function: each side's
//! fastest pass (ns per call), Pinocchio's over dyngen's, and the range and median of the
//! 15 rounds' ratios.
//!
//!     cd docs/bench/pinocchio-same-process && RUSTFLAGS="-C target-cpu=native" cargo bench --bench interleaved
use pinocchio_same_process::pinocchio::{Convention, Robot};
use pinocchio_same_process::{
    coordinates, joint_order, panda_arm, permuted, relative_error, solo12_floating, states,
    talos_floating, ur5,
};
use std::hint::black_box;
use std::time::Instant;

const ROUNDS: usize = 15;
/// Pinocchio's two conventions for `crba` and `aba`, each timed, with its label's suffix.
const CONVENTIONS: [(&str, Convention); 2] =
    [("", Convention::Local), (" WORLD", Convention::World)];
const PASSES: usize = 4;

/// ns per call of one pass: `PASSES` times over the 1000 states.
fn pass(mut call: impl FnMut(usize)) -> f64 {
    let t = Instant::now();
    for _ in 0..PASSES {
        for k in 0..1000 {
            call(k);
        }
    }
    t.elapsed().as_nanos() as f64 / (PASSES * 1000) as f64
}

/// Alternates the two for `ROUNDS` rounds after one of warm-up, and prints the line.
fn compare(name: &str, mut dyngen: impl FnMut(usize), mut pinocchio: impl FnMut(usize)) {
    pass(&mut dyngen);
    pass(&mut pinocchio);
    let (mut a, mut b, mut ratios) = (f64::INFINITY, f64::INFINITY, Vec::new());
    for _ in 0..ROUNDS {
        let (x, y) = (pass(&mut dyngen), pass(&mut pinocchio));
        a = a.min(x);
        b = b.min(y);
        ratios.push(y / x);
    }
    ratios.sort_by(f64::total_cmp);
    println!(
        "{name:<36} dyngen {a:8.1} pinocchio {b:8.1} fastest {:5.2}x rounds {:5.2}x..{:5.2}x median {:5.2}x",
        b / a,
        ratios[0],
        ratios[ROUNDS - 1],
        ratios[ROUNDS / 2]
    );
}

/// Panics unless `a` and `b` agree to 1e-9 relative.
fn same(what: &str, a: &[f64], b: &[f64]) {
    let e = relative_error(a, b);
    assert!(e < 1e-9, "{what}: dyngen and Pinocchio differ by {e:.3e}");
}

macro_rules! interleaved {
    ($robot:ident, $model:literal, $floating:expr) => {{
        use $robot as m;
        const NQ: usize = m::NQ;
        const NV: usize = m::NV;
        let name = stringify!($robot);
        let states = states::<NQ, NV>($floating);
        let mut pin = Robot::load($model);
        assert_eq!((pin.nq, pin.nv), (NQ, NV), "{name}: the two models' sizes");
        let base = if $floating { 6 } else { 0 };
        let order = joint_order($model, &m::JOINT_NAMES);
        let (at_q, at_v) = (
            coordinates(&order, base + base / 6),
            coordinates(&order, base),
        );
        let pq = |q: &[f64]| permuted(q, None, &at_q);
        let pv = |v: &[f64]| permuted(v, None, &at_v);
        let rest = [0.0; NV];
        for s in &states[..20] {
            let (mut v, mut mm) = ([0.0; NV], vec![0.0; NV * NV]);
            let q = pq(&s.q);
            pin.crba(&q, Convention::Local, Some(&mut mm));
            let ours = m::mass_matrix(&s.q);
            same("M", &permuted(ours.as_flattened(), Some(&at_v), &at_v), &mm);
            pin.gravity(&q, Some(&mut v));
            let g = m::gravity(&s.q);
            same("G", &pv(&g), &v);
            // At rest: dyngen's include the URDFs' joint damping, which Pinocchio's do not.
            pin.rnea(&q, &rest, &pv(&s.a), Some(&mut v));
            same("ID", &pv(&m::inverse_dynamics(&s.q, &rest, &s.a)), &v);
            pin.aba(&q, &rest, &pv(&s.tau), Convention::Local, Some(&mut v));
            same("FD", &pv(&m::forward_dynamics(&s.q, &rest, &s.tau)), &v);
            pin.nle(&q, &pv(&s.v), Some(&mut v));
            let cv = m::coriolis_vector(&s.q, &s.v);
            let cv: Vec<f64> = cv.iter().zip(&g).map(|(c, g)| c + g).collect();
            same("C v + G", &pv(&cv), &v);
        }
        for (label, c) in CONVENTIONS {
            compare(
                &format!("{name}/mass_matrix (crba{label})"),
                |k| {
                    black_box(m::mass_matrix(black_box(&states[k].q)));
                },
                |k| pin.crba(black_box(&states[k].q), c, None),
            );
        }
        compare(
            &format!("{name}/gravity"),
            |k| {
                black_box(m::gravity(black_box(&states[k].q)));
            },
            |k| pin.gravity(black_box(&states[k].q), None),
        );
        compare(
            &format!("{name}/inverse_dynamics (rnea)"),
            |k| {
                let s = &states[k];
                black_box(m::inverse_dynamics(
                    black_box(&s.q),
                    black_box(&s.v),
                    black_box(&s.a),
                ));
            },
            |k| {
                let s = &states[k];
                pin.rnea(black_box(&s.q), black_box(&s.v), black_box(&s.a), None)
            },
        );
        for (label, c) in CONVENTIONS {
            compare(
                &format!("{name}/forward_dynamics (aba{label})"),
                |k| {
                    let s = &states[k];
                    black_box(m::forward_dynamics(
                        black_box(&s.q),
                        black_box(&s.v),
                        black_box(&s.tau),
                    ));
                },
                |k| {
                    let s = &states[k];
                    let (q, v, tau) = (black_box(&s.q), black_box(&s.v), black_box(&s.tau));
                    pin.aba(q, v, tau, c, None)
                },
            );
        }
        compare(
            &format!("{name}/coriolis_matrix"),
            |k| {
                let s = &states[k];
                black_box(m::coriolis_matrix(black_box(&s.q), black_box(&s.v)));
            },
            |k| {
                let s = &states[k];
                pin.coriolis(black_box(&s.q), black_box(&s.v), None)
            },
        );
        compare(
            &format!("{name}/coriolis_vector (nle)"),
            |k| {
                let s = &states[k];
                black_box(m::coriolis_vector(black_box(&s.q), black_box(&s.v)));
            },
            |k| {
                let s = &states[k];
                pin.nle(black_box(&s.q), black_box(&s.v), None)
            },
        );
    }};
}

macro_rules! centroidal {
    ($robot:ident, $model:literal) => {{
        use $robot as m;
        let states = states::<{ m::NQ }, { m::NV }>(true);
        let mut pin = Robot::load($model);
        let order = joint_order($model, &m::JOINT_NAMES);
        let (at_q, at_v) = (coordinates(&order, 7), coordinates(&order, 6));
        for s in &states[..20] {
            let mut ag = vec![0.0; 6 * m::NV];
            let (q, v) = (permuted(&s.q, None, &at_q), permuted(&s.v, None, &at_v));
            pin.ccrba(&q, &v, Some(&mut ag));
            let ours = m::centroidal_momentum_matrix(&s.q);
            same("A_G", &permuted(ours.as_flattened(), None, &at_v), &ag);
        }
        compare(
            &format!("{}/centroidal_momentum_matrix (ccrba)", stringify!($robot)),
            |k| {
                black_box(m::centroidal_momentum_matrix(black_box(&states[k].q)));
            },
            |k| {
                let s = &states[k];
                pin.ccrba(black_box(&s.q), black_box(&s.v), None)
            },
        );
    }};
}

fn main() {
    interleaved!(ur5, "ur5", false);
    interleaved!(panda_arm, "panda_arm", false);
    interleaved!(solo12_floating, "solo12", true);
    centroidal!(solo12_floating, "solo12");
    interleaved!(talos_floating, "talos", true);
    centroidal!(talos_floating, "talos");
}
