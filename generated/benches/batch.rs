//! Criterion benchmark of the batch functions (`batch` feature): per state, a `batch::`
//! call over `LANES` states against `LANES` single-state calls, for ur5 and panda_arm, on the
//! same 1024 random states. Run with
//! `RUSTFLAGS="-C target-cpu=native" cargo bench -p generated --features bench --bench batch`;
//! criterion's throughput is per state. The `trig` group times the batch code's
//! `sincos_kernel` and `libm::sincos` alone, per angle, one at a time and 8 lanes at once.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use dyngen::random::Rng;
use std::hint::black_box;

const STATES: usize = 1024;

/// The states in both layouts: one array per state, and lane arrays of `L` states.
struct States<const N: usize, const L: usize> {
    single: Vec<[[f64; N]; 4]>,
    lanes: Vec<[[[f64; L]; N]; 4]>,
}

fn states<const N: usize, const L: usize>() -> States<N, L> {
    let mut rng = Rng::new(7);
    let single: Vec<[[f64; N]; 4]> = (0..STATES)
        .map(|_| {
            [
                std::array::from_fn(|_| rng.uniform(-2.5, 2.5)),
                std::array::from_fn(|_| rng.uniform(-2.0, 2.0)),
                std::array::from_fn(|_| rng.uniform(-5.0, 5.0)),
                std::array::from_fn(|_| rng.uniform(-10.0, 10.0)),
            ]
        })
        .collect();
    let lanes = single
        .chunks(L)
        .map(|chunk| {
            std::array::from_fn(|a| {
                std::array::from_fn(|i| std::array::from_fn(|l| chunk[l][a][i]))
            })
        })
        .collect();
    States { single, lanes }
}

macro_rules! bench_robot {
    ($c:expr, $m:ident, $($f:ident($($a:literal),*)),*) => {{
        use generated::$m as g;
        let s: States<{ g::DOF }, { g::batch::LANES }> = states();
        $(
            let mut group = $c.benchmark_group(format!("{}/{}", stringify!($m), stringify!($f)));
            group.throughput(Throughput::Elements(STATES as u64));
            group.bench_function("single", |b| {
                b.iter(|| {
                    for x in &s.single {
                        black_box(g::$f($(black_box(&x[$a])),*));
                    }
                })
            });
            group.bench_function("batch", |b| {
                b.iter(|| {
                    for x in &s.lanes {
                        black_box(g::batch::$f($(black_box(&x[$a])),*));
                    }
                })
            });
            group.finish();
        )*
    }};
}

/// Sine and cosine of 1024 joint angles in (-pi, pi), one at a time: the batch code's
/// branch-free kernel and libm, and the kernel over 8 lanes at once.
fn trig(c: &mut Criterion) {
    let mut rng = Rng::new(11);
    let angles: Vec<f64> = (0..STATES)
        .map(|_| rng.uniform(-std::f64::consts::PI, std::f64::consts::PI))
        .collect();
    let mut group = c.benchmark_group("trig/sincos");
    group.throughput(Throughput::Elements(STATES as u64));
    group.bench_function("kernel", |b| {
        b.iter(|| {
            for &x in &angles {
                black_box(generated::trig::sincos_kernel(black_box(x)));
            }
        })
    });
    group.bench_function("libm", |b| {
        b.iter(|| {
            for &x in &angles {
                black_box(libm::sincos(black_box(x)));
            }
        })
    });
    group.bench_function("kernel_8_lanes", |b| {
        b.iter(|| {
            for x in black_box(&angles).chunks_exact(8) {
                let mut out = [[0.0; 8]; 2];
                for l in 0..8 {
                    (out[0][l], out[1][l]) = generated::trig::sincos_kernel(x[l]);
                }
                black_box(out);
            }
        })
    });
    group.finish();
}

fn bench(c: &mut Criterion) {
    bench_robot!(
        c,
        ur5,
        mass_matrix(0),
        gravity(0),
        coriolis_matrix(0, 1),
        inverse_dynamics(0, 1, 2),
        forward_dynamics(0, 1, 3)
    );
    bench_robot!(
        c,
        panda_arm,
        mass_matrix(0),
        gravity(0),
        coriolis_matrix(0, 1),
        inverse_dynamics(0, 1, 2),
        forward_dynamics(0, 1, 3)
    );
}

criterion_group!(benches, trig, bench);
criterion_main!(benches);
