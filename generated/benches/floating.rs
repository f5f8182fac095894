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

macro_rules! bench_floating {
    ($c:expr, $m:ident, $name:literal, $foot:ident) => {{
        use generated::$m as m;
        let s = states::<{ m::NQ }, { m::NV }>();
        let mut group = $c.benchmark_group(concat!("floating/", $name));
        let mut k = 0;
        let mut next = || {
            k = (k + 1) % STATES;
            &s[k]
        };
        group.bench_function(BenchmarkId::from_parameter("mass_matrix"), |b| {
            b.iter(|| black_box(m::mass_matrix(black_box(&next().0))))
        });
        group.bench_function(BenchmarkId::from_parameter("inverse_dynamics"), |b| {
            b.iter(|| {
                let (q, v, a, _) = next();
                black_box(m::inverse_dynamics(
                    black_box(q),
                    black_box(v),
                    black_box(a),
                ))
            })
        });
        group.bench_function(BenchmarkId::from_parameter("forward_dynamics"), |b| {
            b.iter(|| {
                let (q, v, _, tau) = next();
                black_box(m::forward_dynamics(
                    black_box(q),
                    black_box(v),
                    black_box(tau),
                ))
            })
        });
        group.bench_function(BenchmarkId::from_parameter("coriolis_matrix"), |b| {
            b.iter(|| {
                let (q, v, _, _) = next();
                black_box(m::coriolis_matrix(black_box(q), black_box(v)))
            })
        });
        group.bench_function(BenchmarkId::from_parameter("gravity"), |b| {
            b.iter(|| black_box(m::gravity(black_box(&next().0))))
        });
        group.bench_function(BenchmarkId::from_parameter("coriolis_vector"), |b| {
            b.iter(|| {
                let (q, v, _, _) = next();
                black_box(m::coriolis_vector(black_box(q), black_box(v)))
            })
        });
        group.bench_function(
            BenchmarkId::from_parameter("centroidal_momentum_matrix"),
            |b| b.iter(|| black_box(m::centroidal_momentum_matrix(black_box(&next().0)))),
        );
        group.bench_function(BenchmarkId::from_parameter("frame_jacobian"), |b| {
            b.iter(|| black_box(m::frame_jacobian(black_box(&next().0), m::Frame::$foot)))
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
