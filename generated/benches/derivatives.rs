//! Criterion benchmarks of the derivative and frame functions on the URDF arms (ur5,
//! panda_arm): the generated code, beside the same arm's inverse and forward dynamics (for
//! the ratio) and the reference interpreter's dual-number derivatives, in the same process.
//! Run with `RUSTFLAGS="-C target-cpu=native" cargo bench -p generated --bench derivatives`;
//! docs/PERFORMANCE.md puts the results beside Pinocchio's and CasADi's
//! (docs/bench/peer-derivatives).
//!
//! Inputs cycle through 1000 random states drawn as in `benches/dynamics.rs`; every output
//! goes through `black_box`.

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use dyngen::Robot;
use dyngen::random::Rng;
use dyngen::reference as r;
use std::hint::black_box;
use std::path::Path;

const STATES: usize = 1000;

/// `(q, qd, qdd, tau)` per state.
type State<const N: usize> = ([f64; N], [f64; N], [f64; N], [f64; N]);

fn states<const N: usize>(robot: &Robot) -> Vec<State<N>> {
    let mut rng = Rng::new(42);
    (0..STATES)
        .map(|_| {
            let q = std::array::from_fn(|i| {
                match (robot.joints[i].limits.lower, robot.joints[i].limits.upper) {
                    (Some(lo), Some(hi)) => rng.uniform(lo, hi),
                    _ => rng.uniform(-std::f64::consts::PI, std::f64::consts::PI),
                }
            });
            let qd = std::array::from_fn(|_| rng.uniform(-2.0, 2.0));
            let qdd = std::array::from_fn(|_| rng.uniform(-5.0, 5.0));
            let tau = std::array::from_fn(|_| rng.uniform(-10.0, 10.0));
            (q, qd, qdd, tau)
        })
        .collect()
}

fn load(file: &str) -> Robot {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../examples/robots")
        .join(file);
    dyngen::load_path(&path)
        .unwrap_or_else(|e| panic!("{e}"))
        .system
        .robot()
        .cloned()
        .expect("a robot")
}

/// Times `f` over the states, one state per iteration.
fn time<const N: usize, T>(
    c: &mut Criterion,
    group: &str,
    id: &str,
    s: &[State<N>],
    mut f: impl FnMut(&State<N>) -> T,
) {
    let mut k = 0;
    c.benchmark_group(group)
        .bench_function(BenchmarkId::from_parameter(id), |b| {
            b.iter(|| {
                k = (k + 1) % STATES;
                black_box(f(black_box(&s[k])))
            })
        });
}

macro_rules! bench_arm {
    ($c:expr, $m:ident, $file:literal, $last:ident) => {{
        use generated::$m as g;
        let robot = load($file);
        let s: Vec<State<{ g::DOF }>> = states(&robot);
        let name = stringify!($m);
        let group = |f: &str| format!("{name}/{f}");
        let last = g::Frame::$last;
        time(
            $c,
            &group("inverse_dynamics"),
            "generated",
            &s,
            |(q, qd, qdd, _)| g::inverse_dynamics(q, qd, qdd),
        );
        time(
            $c,
            &group("forward_dynamics"),
            "generated",
            &s,
            |(q, qd, _, tau)| g::forward_dynamics(q, qd, tau),
        );
        time(
            $c,
            &group("inverse_dynamics_derivatives"),
            "generated",
            &s,
            |(q, qd, qdd, _)| g::inverse_dynamics_derivatives(q, qd, qdd),
        );
        time(
            $c,
            &group("forward_dynamics_derivatives"),
            "generated",
            &s,
            |(q, qd, _, tau)| g::forward_dynamics_derivatives(q, qd, tau),
        );
        time($c, &group("frame_pose"), "generated", &s, |(q, ..)| {
            g::frame_pose(q, last)
        });
        time($c, &group("frame_jacobian"), "generated", &s, |(q, ..)| {
            g::frame_jacobian(q, last)
        });
        time(
            $c,
            &group("frame_bias_acceleration"),
            "generated",
            &s,
            |(q, qd, ..)| g::frame_bias_acceleration(q, qd, last),
        );
        time(
            $c,
            &group("inverse_dynamics_derivatives"),
            "reference",
            &s,
            |(q, qd, qdd, _)| r::inverse_dynamics_derivatives(&robot, q, qd, qdd),
        );
    }};
}

fn benches(c: &mut Criterion) {
    bench_arm!(c, ur5, "ur5.urdf", Wrist3Link);
    bench_arm!(c, panda_arm, "panda_arm.urdf", PandaLink7);
}

criterion_group! {
    name = derivatives;
    config = Criterion::default()
        .warm_up_time(std::time::Duration::from_millis(300))
        .measurement_time(std::time::Duration::from_millis(800))
        .sample_size(30);
    targets = benches
}
criterion_main!(derivatives);
