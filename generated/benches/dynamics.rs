//! Criterion benchmarks: for every bundled robot and every generated function, the generated
//! code against the reference interpreter in the same process; for the URDF arms also
//! against dynibo 0.5.3 (a runtime Rust dynamics library). Run with
//! `cargo bench -p generated`; docs/PERFORMANCE.md records the results and the peers'.
//!
//! Inputs cycle through 1000 random states (q in the joint limits, qd ~ U(-2, 2),
//! qdd ~ U(-5, 5), tau ~ U(-10, 10)); every output goes through `black_box`.

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use dyngen::Robot;
use dyngen::random::Rng;
use dyngen::reference as r;
use std::hint::black_box;
use std::path::Path;

const STATES: usize = 1000;

struct States<const N: usize> {
    q: Vec<[f64; N]>,
    qd: Vec<[f64; N]>,
    qdd: Vec<[f64; N]>,
    tau: Vec<[f64; N]>,
}

fn states<const N: usize>(robot: &Robot) -> States<N> {
    let mut rng = Rng::new(42);
    let mut s = States {
        q: vec![],
        qd: vec![],
        qdd: vec![],
        tau: vec![],
    };
    for _ in 0..STATES {
        s.q.push(std::array::from_fn(|i| {
            match (robot.joints[i].limits.lower, robot.joints[i].limits.upper) {
                (Some(lo), Some(hi)) => rng.uniform(lo, hi),
                _ => rng.uniform(-std::f64::consts::PI, std::f64::consts::PI),
            }
        }));
        s.qd.push(std::array::from_fn(|_| rng.uniform(-2.0, 2.0)));
        s.qdd.push(std::array::from_fn(|_| rng.uniform(-5.0, 5.0)));
        s.tau
            .push(std::array::from_fn(|_| rng.uniform(-10.0, 10.0)));
    }
    s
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
    s: &States<N>,
    mut f: impl FnMut(&[f64; N], &[f64; N], &[f64; N], &[f64; N]) -> T,
) {
    let mut k = 0;
    c.benchmark_group(group)
        .bench_function(BenchmarkId::from_parameter(id), |b| {
            b.iter(|| {
                k = (k + 1) % STATES;
                black_box(f(
                    black_box(&s.q[k]),
                    black_box(&s.qd[k]),
                    black_box(&s.qdd[k]),
                    black_box(&s.tau[k]),
                ))
            })
        });
}

macro_rules! bench_robot {
    ($c:expr, $m:ident, $file:literal) => {{
        use generated::$m as g;
        const N: usize = g::DOF;
        let robot = load($file);
        let s: States<N> = states(&robot);
        let name = stringify!($m);
        let group = |f: &str| format!("{name}/{f}");
        time($c, &group("mass_matrix"), "generated", &s, |q, _, _, _| {
            g::mass_matrix(q)
        });
        time(
            $c,
            &group("coriolis_matrix"),
            "generated",
            &s,
            |q, qd, _, _| g::coriolis_matrix(q, qd),
        );
        time(
            $c,
            &group("coriolis_vector"),
            "generated",
            &s,
            |q, qd, _, _| g::coriolis_vector(q, qd),
        );
        time($c, &group("gravity"), "generated", &s, |q, _, _, _| {
            g::gravity(q)
        });
        time(
            $c,
            &group("inverse_dynamics"),
            "generated",
            &s,
            |q, qd, qdd, _| g::inverse_dynamics(q, qd, qdd),
        );
        time(
            $c,
            &group("joint_wrenches"),
            "generated",
            &s,
            |q, qd, qdd, _| g::joint_wrenches(q, qd, qdd),
        );
        time(
            $c,
            &group("forward_dynamics"),
            "generated",
            &s,
            |q, qd, _, tau| g::forward_dynamics(q, qd, tau),
        );
        time(
            $c,
            &group("kinetic_energy"),
            "generated",
            &s,
            |q, qd, _, _| g::kinetic_energy(q, qd),
        );
        time(
            $c,
            &group("mass_matrix"),
            "generated_f32",
            &s,
            |q, _, _, _| g::f32::mass_matrix(&q.map(|x| x as f32)),
        );
        time(
            $c,
            &group("inverse_dynamics"),
            "generated_f32",
            &s,
            |q, qd, qdd, _| {
                g::f32::inverse_dynamics(
                    &q.map(|x| x as f32),
                    &qd.map(|x| x as f32),
                    &qdd.map(|x| x as f32),
                )
            },
        );
        time($c, &group("mass_matrix"), "reference", &s, |q, _, _, _| {
            r::mass_matrix(&robot, q)
        });
        time(
            $c,
            &group("coriolis_matrix"),
            "reference",
            &s,
            |q, qd, _, _| r::coriolis_matrix(&robot, q, qd),
        );
        time(
            $c,
            &group("coriolis_vector"),
            "reference",
            &s,
            |q, qd, _, _| {
                r::coriolis_matrix(&robot, q, qd) * nalgebra::DVector::from_column_slice(qd)
            },
        );
        time($c, &group("gravity"), "reference", &s, |q, _, _, _| {
            r::gravity(&robot, q)
        });
        time(
            $c,
            &group("inverse_dynamics"),
            "reference",
            &s,
            |q, qd, qdd, _| r::inverse_dynamics(&robot, q, qd, qdd),
        );
        time(
            $c,
            &group("joint_wrenches"),
            "reference",
            &s,
            |q, qd, qdd, _| r::joint_wrenches(&robot, q, qd, qdd),
        );
        time(
            $c,
            &group("forward_dynamics"),
            "reference",
            &s,
            |q, qd, _, tau| r::forward_dynamics(&robot, q, qd, tau),
        );
        time(
            $c,
            &group("kinetic_energy"),
            "reference",
            &s,
            |q, qd, _, _| r::kinetic_energy(&robot, q, qd),
        );
        s
    }};
}

/// dynibo on the same URDF and the same states, in the same process.
fn bench_dynibo<const N: usize>(c: &mut Criterion, name: &str, file: &str, s: &States<N>) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../examples/robots")
        .join(file);
    let mut robot =
        dynibo::Robot::from_urdf(path.to_str().unwrap()).expect("dynibo loads the URDF");
    let group = |f: &str| format!("{name}/{f}");
    let mut m = vec![0.0; N * N];
    let mut out = vec![0.0; N];
    time(c, &group("mass_matrix"), "dynibo", s, |q, _, _, _| {
        robot.mass_matrix(q, &mut m).unwrap();
        m[N]
    });
    time(
        c,
        &group("inverse_dynamics"),
        "dynibo",
        s,
        |q, qd, qdd, _| {
            robot.inverse_dynamics(q, qd, qdd, &[], &mut out).unwrap();
            out[0]
        },
    );
    time(c, &group("gravity"), "dynibo", s, |q, _, _, _| {
        robot.gravity(q, &[], &mut out).unwrap();
        out[0]
    });
    time(c, &group("coriolis_vector"), "dynibo", s, |q, qd, _, _| {
        robot.velocity_product_forces(q, qd, &mut out).unwrap();
        out[0]
    });
    time(
        c,
        &group("forward_dynamics"),
        "dynibo",
        s,
        |q, qd, _, tau| {
            robot.forward_dynamics(q, qd, tau, &[], &mut out).unwrap();
            out[0]
        },
    );
}

fn benches(c: &mut Criterion) {
    let s = bench_robot!(c, ur5, "ur5.urdf");
    bench_dynibo(c, "ur5", "ur5.urdf", &s);
    let s = bench_robot!(c, panda_arm, "panda_arm.urdf");
    bench_dynibo(c, "panda_arm", "panda_arm.urdf", &s);
    bench_robot!(c, puma560, "puma560.toml");
    bench_robot!(c, arm5_dh, "arm5_dh.toml");
    bench_robot!(c, tree, "tree.toml");
    bench_robot!(c, scara_rrp, "scara_rrp.toml");
    bench_robot!(c, scara_simple, "scara_simple.toml");
    bench_robot!(c, planar_2r, "planar_2r.toml");
}

criterion_group! {
    name = dynamics;
    config = Criterion::default()
        .warm_up_time(std::time::Duration::from_millis(300))
        .measurement_time(std::time::Duration::from_millis(800))
        .sample_size(30);
    targets = benches
}
criterion_main!(dynamics);
