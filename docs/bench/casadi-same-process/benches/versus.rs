//! dyngen against CasADi's generated C in one criterion process: for each robot and
//! function, `dyngen` and `casadi` one after the other over the same 1000 random states
//! (q ~ U(-1, 1), qd ~ U(-2, 2), qdd ~ U(-5, 5), tau ~ U(-10, 10)), the next state per
//! iteration, inputs and outputs through `black_box`. Before timing, each pair is checked to
//! compute the same numbers (to 1e-9 relative): M, G, C qd, and inverse and forward
//! dynamics at rest (dyngen's include the URDF's joint damping, which Pinocchio's do not).
//!
//!     cd docs/bench/casadi-same-process && RUSTFLAGS="-C target-cpu=native" cargo bench
use casadi_same_process::{casadi, check_equal, panda_arm, states, ur5};
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

macro_rules! versus {
    ($c:expr, $robot:ident) => {{
        const N: usize = $robot::DOF;
        let name = stringify!($robot);
        let states = states::<N>();
        let mut cg = casadi::$robot::robot();
        check_equal!($robot, cg, states);
        let (mut v, mut m) = ([0.0; N], [0.0; N * N]);
        let mut g = $c.benchmark_group(format!("{name}/mass_matrix"));
        let mut k = 0;
        g.bench_function("dyngen", |b| {
            b.iter(|| {
                k = (k + 1) % 1000;
                black_box($robot::mass_matrix(black_box(&states[k].q)))
            })
        });
        g.bench_function("casadi", |b| {
            b.iter(|| {
                k = (k + 1) % 1000;
                cg.crba.call(&[black_box(&states[k].q)], &mut m);
                black_box(&m);
            })
        });
        g.finish();
        let mut g = $c.benchmark_group(format!("{name}/gravity"));
        g.bench_function("dyngen", |b| {
            b.iter(|| {
                k = (k + 1) % 1000;
                black_box($robot::gravity(black_box(&states[k].q)))
            })
        });
        g.bench_function("casadi", |b| {
            b.iter(|| {
                k = (k + 1) % 1000;
                cg.gravity.call(&[black_box(&states[k].q)], &mut v);
                black_box(&v);
            })
        });
        g.finish();
        let mut g = $c.benchmark_group(format!("{name}/inverse_dynamics"));
        g.bench_function("dyngen", |b| {
            b.iter(|| {
                k = (k + 1) % 1000;
                let s = &states[k];
                black_box($robot::inverse_dynamics(
                    black_box(&s.q),
                    black_box(&s.qd),
                    black_box(&s.qdd),
                ))
            })
        });
        g.bench_function("casadi", |b| {
            b.iter(|| {
                k = (k + 1) % 1000;
                let s = &states[k];
                cg.rnea.call(
                    &[black_box(&s.q), black_box(&s.qd), black_box(&s.qdd)],
                    &mut v,
                );
                black_box(&v);
            })
        });
        g.finish();
        let mut g = $c.benchmark_group(format!("{name}/forward_dynamics"));
        g.bench_function("dyngen", |b| {
            b.iter(|| {
                k = (k + 1) % 1000;
                let s = &states[k];
                black_box($robot::forward_dynamics(
                    black_box(&s.q),
                    black_box(&s.qd),
                    black_box(&s.tau),
                ))
            })
        });
        g.bench_function("casadi", |b| {
            b.iter(|| {
                k = (k + 1) % 1000;
                let s = &states[k];
                cg.aba.call(
                    &[black_box(&s.q), black_box(&s.qd), black_box(&s.tau)],
                    &mut v,
                );
                black_box(&v);
            })
        });
        g.finish();
        let mut g = $c.benchmark_group(format!("{name}/coriolis_matrix"));
        g.bench_function("dyngen", |b| {
            b.iter(|| {
                k = (k + 1) % 1000;
                let s = &states[k];
                black_box($robot::coriolis_matrix(black_box(&s.q), black_box(&s.qd)))
            })
        });
        g.bench_function("casadi", |b| {
            b.iter(|| {
                k = (k + 1) % 1000;
                let s = &states[k];
                cg.coriolis
                    .call(&[black_box(&s.q), black_box(&s.qd)], &mut m);
                black_box(&m);
            })
        });
        g.finish();
    }};
}

fn bench(c: &mut Criterion) {
    versus!(c, ur5);
    versus!(c, panda_arm);
}

criterion_group! {
    name = benches;
    config = Criterion::default().warm_up_time(std::time::Duration::from_secs(1)).measurement_time(std::time::Duration::from_secs(2));
    targets = bench
}
criterion_main!(benches);
