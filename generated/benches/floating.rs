//! Criterion benchmarks of floating-base modules: Solo-12 (12 joints, NV 18) and, with the
//! `bench` feature, Talos (talos_reduced.urdf, 32 joints, NV 38) on Pinocchio's free-flyer
//! conventions, each function at 1000 random states (unit quaternion, joints within their limits, v, a ~ U(-1, 1),
//! tau ~ U(-10, 10)). Pinocchio's times for the same calls come from the peer harness
//! (docs/PERFORMANCE.md, "Floating base"). Run with `cargo bench -p generated --bench
//! floating --features bench`.

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use dyngen::random::Rng;
use std::hint::black_box;

const STATES: usize = 1000;

/// `(q, v, a, tau)` of a floating base with `NQ` and `NV` coordinates.
type State<const NQ: usize, const NV: usize> = ([f64; NQ], [f64; NV], [f64; NV], [f64; NV]);

/// 1000 states.
fn states<const NQ: usize, const NV: usize>() -> Vec<State<NQ, NV>> {
    let mut rng = Rng::new(42);
    (0..STATES)
        .map(|_| {
            let mut q: [f64; NQ] = std::array::from_fn(|_| rng.uniform(-1.0, 1.0));
            let norm = q[3..7].iter().map(|x| x * x).sum::<f64>().sqrt();
            q[3..7].iter_mut().for_each(|x| *x /= norm);
            let v = std::array::from_fn(|_| rng.uniform(-1.0, 1.0));
            let a = std::array::from_fn(|_| rng.uniform(-1.0, 1.0));
            let tau = std::array::from_fn(|_| rng.uniform(-10.0, 10.0));
            (q, v, a, tau)
        })
        .collect()
}

/// One function's benchmark: its result is kept in a local and only its address escapes
/// (`black_box(&out)`), so every store happens where a caller keeps the result, as
/// Pinocchio's go into its `data`, without the copy a by-value `black_box` of an NV x NV
/// array costs (11.5 KB for Talos).
macro_rules! measure {
    ($group:expr, $next:expr, $name:literal, |$s:pat_param| $call:expr) => {
        $group.bench_function(BenchmarkId::from_parameter($name), |b| {
            b.iter(|| {
                let $s = $next();
                let out = $call;
                black_box(&out);
            })
        });
    };
}

macro_rules! bench_floating {
    ($c:expr, $m:ident, $name:literal, $foot:ident) => {{
        use generated::$m as m;
        let s = states::<{ m::NQ }, { m::NV }>();
        let mut group = $c.benchmark_group(concat!("floating/", $name));
        let mut k = 0;
        let mut next = || {
            k = (k + 1) % STATES;
            black_box(&s[k])
        };
        measure!(group, next, "mass_matrix", |(q, ..)| m::mass_matrix(q));
        measure!(group, next, "inverse_dynamics", |(q, v, a, _)| {
            m::inverse_dynamics(q, v, a)
        });
        measure!(group, next, "forward_dynamics", |(q, v, _, tau)| {
            m::forward_dynamics(q, v, tau)
        });
        measure!(group, next, "coriolis_matrix", |(q, v, ..)| {
            m::coriolis_matrix(q, v)
        });
        measure!(group, next, "gravity", |(q, ..)| m::gravity(q));
        measure!(group, next, "coriolis_vector", |(q, v, ..)| {
            m::coriolis_vector(q, v)
        });
        measure!(group, next, "centroidal_momentum_matrix", |(q, ..)| {
            m::centroidal_momentum_matrix(q)
        });
        measure!(group, next, "frame_jacobian", |(q, ..)| {
            m::frame_jacobian(q, m::Frame::$foot)
        });
        group.finish();
    }};
}

fn floating(c: &mut Criterion) {
    bench_floating!(c, solo12_floating, "solo12", FlFoot);
    #[cfg(feature = "bench")]
    bench_floating!(c, talos_floating, "talos", LeftSoleLink);
}

criterion_group!(benches, floating);
criterion_main!(benches);
