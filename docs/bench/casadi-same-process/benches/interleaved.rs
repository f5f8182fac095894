//! dyngen against CasADi's generated C in one process, the two alternating: for each robot
//! and function, 15 rounds of (dyngen, casadi), each a timed pass of 4 x 1000 calls over
//! the same random states, the next state per call, inputs and outputs through `black_box`.
//! The VM's speed drifts by tens of per cent within seconds, so criterion's blocks of a few
//! seconds each (`versus.rs`) can land one side in a slow spell; here each round's ratio
//! compares two passes a millisecond apart, and the fastest pass of each side is the least
//! disturbed. Prints, per function: each side's fastest pass (ns per call), CasADi's over
//! dyngen's, and the range and median of the 15 rounds' ratios.
//!
//!     cd docs/bench/casadi-same-process && RUSTFLAGS="-C target-cpu=native" cargo bench --bench interleaved
use casadi_same_process::{casadi, check_equal, panda_arm, states, ur5};
use std::hint::black_box;
use std::time::Instant;

const ROUNDS: usize = 15;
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
fn compare(name: &str, mut dyngen: impl FnMut(usize), mut casadi: impl FnMut(usize)) {
    pass(&mut dyngen);
    pass(&mut casadi);
    let (mut a, mut b, mut ratios) = (f64::INFINITY, f64::INFINITY, Vec::new());
    for _ in 0..ROUNDS {
        let (x, y) = (pass(&mut dyngen), pass(&mut casadi));
        a = a.min(x);
        b = b.min(y);
        ratios.push(y / x);
    }
    ratios.sort_by(f64::total_cmp);
    println!(
        "{name:<28} dyngen {a:8.1} casadi {b:8.1} fastest {:5.2}x rounds {:5.2}x..{:5.2}x median {:5.2}x",
        b / a,
        ratios[0],
        ratios[ROUNDS - 1],
        ratios[ROUNDS / 2]
    );
}

macro_rules! interleaved {
    ($robot:ident) => {{
        const N: usize = $robot::DOF;
        let name = stringify!($robot);
        let states = states::<N>();
        let mut cg = casadi::$robot::robot();
        check_equal!($robot, cg, states);
        let (mut v, mut m) = ([0.0; N], [0.0; N * N]);
        compare(
            &format!("{name}/mass_matrix"),
            |k| {
                black_box($robot::mass_matrix(black_box(&states[k].q)));
            },
            |k| {
                cg.crba.call(&[black_box(&states[k].q)], &mut m);
                black_box(&m);
            },
        );
        compare(
            &format!("{name}/gravity"),
            |k| {
                black_box($robot::gravity(black_box(&states[k].q)));
            },
            |k| {
                cg.gravity.call(&[black_box(&states[k].q)], &mut v);
                black_box(&v);
            },
        );
        compare(
            &format!("{name}/inverse_dynamics"),
            |k| {
                let s = &states[k];
                black_box($robot::inverse_dynamics(
                    black_box(&s.q),
                    black_box(&s.qd),
                    black_box(&s.qdd),
                ));
            },
            |k| {
                let s = &states[k];
                cg.rnea.call(
                    &[black_box(&s.q), black_box(&s.qd), black_box(&s.qdd)],
                    &mut v,
                );
                black_box(&v);
            },
        );
        compare(
            &format!("{name}/forward_dynamics"),
            |k| {
                let s = &states[k];
                black_box($robot::forward_dynamics(
                    black_box(&s.q),
                    black_box(&s.qd),
                    black_box(&s.tau),
                ));
            },
            |k| {
                let s = &states[k];
                cg.aba.call(
                    &[black_box(&s.q), black_box(&s.qd), black_box(&s.tau)],
                    &mut v,
                );
                black_box(&v);
            },
        );
        compare(
            &format!("{name}/coriolis_matrix"),
            |k| {
                let s = &states[k];
                black_box($robot::coriolis_matrix(black_box(&s.q), black_box(&s.qd)));
            },
            |k| {
                let s = &states[k];
                cg.coriolis
                    .call(&[black_box(&s.q), black_box(&s.qd)], &mut m);
                black_box(&m);
            },
        );
    }};
}

fn main() {
    interleaved!(ur5);
    interleaved!(panda_arm);
}
