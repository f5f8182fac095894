//! Criterion benchmark of the regressors (`bench` feature): for ur5 and panda_arm, on the
//! same 1024 random states, `regressor`, `base_regressor` and `inverse_dynamics` with the
//! parameters as constants, and `inverse_dynamics` and `base_inverse_dynamics` with run-time
//! parameters; then `dyngen identify`'s estimate from 100,000 samples. Run with
//! `RUSTFLAGS="-C target-cpu=native" cargo bench -p generated --features bench --bench regressor`.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use dyngen::random::Rng;
use std::hint::black_box;

const STATES: usize = 1024;

/// Torque measurement noise in the identification benchmark, N m (uniform).
const NOISE: f64 = 0.05;

fn states<const N: usize>() -> Vec<[[f64; N]; 3]> {
    let mut rng = Rng::new(7);
    (0..STATES)
        .map(|_| {
            [
                std::array::from_fn(|_| rng.uniform(-2.5, 2.5)),
                std::array::from_fn(|_| rng.uniform(-2.0, 2.0)),
                std::array::from_fn(|_| rng.uniform(-5.0, 5.0)),
            ]
        })
        .collect()
}

macro_rules! bench_robot {
    ($c:expr, $m:ident, $runtime:ident) => {{
        use generated::$m as g;
        use generated::$runtime as rt;
        let s: Vec<[[f64; g::DOF]; 3]> = states();
        let mut group = $c.benchmark_group(stringify!($m));
        group.throughput(Throughput::Elements(STATES as u64));
        group.bench_function("regressor", |b| {
            b.iter(|| {
                for x in &s {
                    black_box(g::regressor(black_box(&x[0]), &x[1], &x[2]));
                }
            })
        });
        group.bench_function("base_regressor", |b| {
            b.iter(|| {
                for x in &s {
                    black_box(g::base_regressor(black_box(&x[0]), &x[1], &x[2]));
                }
            })
        });
        group.bench_function("inverse_dynamics", |b| {
            b.iter(|| {
                for x in &s {
                    black_box(g::inverse_dynamics(black_box(&x[0]), &x[1], &x[2]));
                }
            })
        });
        group.bench_function("runtime_inverse_dynamics", |b| {
            b.iter(|| {
                for x in &s {
                    black_box(rt::inverse_dynamics(
                        black_box(&rt::PARAMS),
                        black_box(&x[0]),
                        &x[1],
                        &x[2],
                    ));
                }
            })
        });
        group.bench_function("runtime_base_inverse_dynamics", |b| {
            b.iter(|| {
                for x in &s {
                    black_box(rt::base_inverse_dynamics(
                        black_box(&rt::BASE_PARAMS),
                        black_box(&x[0]),
                        &x[1],
                        &x[2],
                    ));
                }
            })
        });
        group.finish();
    }};
}

fn regressors(c: &mut Criterion) {
    bench_robot!(c, ur5, runtime_ur5);
    bench_robot!(c, panda_arm, runtime_panda_arm);
}

/// The estimate from 100,000 samples of an exciting motion of each arm, torques measured with
/// noise (the samples already in memory: the time is the regressor recursion, the sums and
/// the solves; noise-free torques would add a second pass for the training RMS).
fn identify(c: &mut Criterion) {
    let mut group = c.benchmark_group("identify_100k");
    group.sample_size(10);
    for name in ["ur5", "panda_arm"] {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join(format!("../examples/robots/{name}.urdf"));
        let system = dyngen::load_path(&path).expect("bundled").system;
        let robot = system.robot().expect("a robot");
        let model = dyngen::algo::prepare::Model::new(robot);
        let excitation = dyngen::identify::excite(robot, &model, 10.0, 5, 10_000.0, 40);
        let t = &excitation.trajectory;
        let n = robot.dof();
        let mut data = dyngen::identify::Data::default();
        let mut noise = Rng::new(7);
        for k in 0..100_000 {
            let (mut q, mut qd, mut qdd) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
            let time = k as f64 * 1e-4;
            t.sample(time, &mut q, &mut qd, &mut qdd);
            let mut tau = dyngen::algo::parameters::inverse_dynamics_with(
                &model,
                &dyngen::algo::parameters::standard(&model),
                &q,
                &qd,
                &qdd,
            );
            tau.iter_mut()
                .for_each(|x| *x += noise.uniform(-NOISE, NOISE));
            data.tau.push(tau);
            data.t.push(time);
            data.q.push(q);
            data.qd.push(qd);
            data.qdd.push(qdd);
        }
        group.bench_function(name, |b| {
            b.iter(|| black_box(dyngen::identify::identify(&model, black_box(&data)).is_ok()))
        });
    }
    group.finish();
}

criterion_group!(benches, regressors, identify);
criterion_main!(benches);
