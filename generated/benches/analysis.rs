//! Criterion benchmarks of the analyses on the PUMA 560 (6 DOF): `dyngen::analysis::analyze`
//! over 1,000,000 trajectory samples, and a 10-second computed-torque simulation at 1 kHz
//! (RK4: four forward and four inverse dynamics per step), each on the generated code and on
//! `RuntimeDynamics` (dyngen's algorithms evaluated on f64 at run time, what the CLI uses) in
//! the same process. docs/PERFORMANCE.md records the results.

use criterion::{Criterion, criterion_group, criterion_main};
use dyngen::analysis::ctc::{self, Gains};
use dyngen::analysis::{Dynamics, RuntimeDynamics, analyze};
use dyngen::trajectory::{self, Trajectory};
use generated::puma560;
use std::hint::black_box;
use std::path::Path;

/// The generated PUMA 560 functions behind the analyses' trait: an adapter of a few lines.
struct Generated;

fn array(x: &[f64]) -> [f64; puma560::DOF] {
    x.try_into().expect("6 joints")
}

impl Dynamics for Generated {
    fn dof(&self) -> usize {
        puma560::DOF
    }
    fn inverse_dynamics(&self, q: &[f64], qd: &[f64], qdd: &[f64], tau: &mut [f64]) {
        tau.copy_from_slice(&puma560::inverse_dynamics(
            &array(q),
            &array(qd),
            &array(qdd),
        ));
    }
    fn forward_dynamics(&self, q: &[f64], qd: &[f64], tau: &[f64], qdd: &mut [f64]) {
        qdd.copy_from_slice(&puma560::forward_dynamics(
            &array(q),
            &array(qd),
            &array(tau),
        ));
    }
}

fn inputs() -> (dyngen::Robot, Trajectory) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let robot = dyngen::load_path(&root.join("examples/robots/puma560.toml"))
        .expect("bundled robot")
        .system
        .robot()
        .cloned()
        .expect("a robot");
    let trajectory = trajectory::load(
        &root.join("examples/trajectories/puma560_pick.toml"),
        &robot,
    )
    .expect("bundled trajectory");
    (robot, trajectory)
}

fn analysis(c: &mut Criterion) {
    let (robot, mut trajectory) = inputs();
    // 1,000,000 samples: the 4 s motion at 250 kHz.
    trajectory.sample_rate = 249_999.75;
    assert_eq!(trajectory.samples(), 1_000_000);
    let mut g = c.benchmark_group("analyze_1M_samples_puma560");
    g.sample_size(10);
    g.bench_function("generated", |b| {
        b.iter(|| black_box(analyze(&robot, &Generated, &trajectory, |_| {})))
    });
    let runtime = RuntimeDynamics::new(&robot);
    g.bench_function("runtime", |b| {
        b.iter(|| black_box(analyze(&robot, &runtime, &trajectory, |_| {})))
    });
    g.finish();
}

fn simulation(c: &mut Criterion) {
    let (robot, mut trajectory) = inputs();
    trajectory.duration = 10.0;
    let gains = Gains {
        kp: vec![50.0; 6],
        kd: vec![100.0; 6],
    };
    let offset = [0.01; 6];
    let mut g = c.benchmark_group("ctc_10s_1kHz_puma560");
    g.sample_size(10);
    g.bench_function("generated", |b| {
        b.iter(|| {
            black_box(ctc::simulate(
                &Generated,
                &Generated,
                &trajectory,
                &gains,
                1e-3,
                &offset,
                |_| {},
            ))
        })
    });
    let runtime = RuntimeDynamics::new(&robot);
    g.bench_function("runtime", |b| {
        b.iter(|| {
            black_box(ctc::simulate(
                &runtime,
                &runtime,
                &trajectory,
                &gains,
                1e-3,
                &offset,
                |_| {},
            ))
        })
    });
    g.finish();
}

criterion_group!(benches, analysis, simulation);
criterion_main!(benches);
