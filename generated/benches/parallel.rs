//! Criterion benchmarks of the bundled parallel mechanisms: each generated function against
//! the same function evaluated from its expression graph at run time (`parallel::runtime`,
//! what the CLI uses) and against the numerical reference path (Newton loop closure, jets,
//! d'Alembert), in the same process. docs/PERFORMANCE.md records the results.

use criterion::{Criterion, criterion_group, criterion_main};
use dyngen::parallel::reference::Reference;
use dyngen::parallel::runtime::Runtime;
use std::hint::black_box;
use std::path::Path;

fn load(name: &str) -> dyngen::parallel::Mechanism {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let path = root.join(format!("examples/mechanisms/{name}.toml"));
    match dyngen::load_path(&path).expect("bundled mechanism").system {
        dyngen::System::Mechanism(m) => m,
        dyngen::System::Robot(_) => panic!("{name} is a mechanism"),
    }
}

/// A pose near home with a velocity and an acceleration.
fn state<const N: usize>(home: &[f64]) -> ([f64; N], [f64; N], [f64; N]) {
    let x = std::array::from_fn(|i| home[i] + 0.01 * (i as f64 + 1.0).sin());
    let xd = std::array::from_fn(|i| 0.2 * (i as f64 + 2.0).cos());
    let xdd = std::array::from_fn(|i| 0.5 * (i as f64 + 3.0).sin());
    (x, xd, xdd)
}

macro_rules! bench_mechanism {
    ($fn_name:ident, $m:ident) => {
        fn $fn_name(c: &mut Criterion) {
            use generated::$m as g;
            let mech = load(stringify!($m));
            let runtime = Runtime::new(&mech);
            let reference = Reference::new(&mech).expect("home closes");
            let (x, xd, xdd) = state::<{ g::DOF }>(&mech.home);
            let mut group = c.benchmark_group(concat!("parallel_", stringify!($m)));
            group.bench_function("generated/mass_matrix", |b| {
                b.iter(|| g::mass_matrix(black_box(&x)))
            });
            group.bench_function("generated/inverse_dynamics", |b| {
                b.iter(|| g::inverse_dynamics(black_box(&x), black_box(&xd), black_box(&xdd)))
            });
            group.bench_function("generated/actuator_forces", |b| {
                b.iter(|| g::actuator_forces(black_box(&x), black_box(&xd), black_box(&xdd)))
            });
            let f = g::actuator_forces(&x, &xd, &xdd).expect("inside the workspace");
            group.bench_function("generated/forward_dynamics", |b| {
                b.iter(|| g::forward_dynamics(black_box(&x), black_box(&xd), black_box(&f)))
            });
            group.bench_function("graph/inverse_dynamics", |b| {
                b.iter(|| runtime.call("inverse_dynamics", black_box(&x), &xd, &xdd))
            });
            group.bench_function("reference/inverse_dynamics", |b| {
                b.iter(|| reference.state(black_box(&x), &xd, &xdd))
            });
            group.finish();
        }
    };
}

bench_mechanism!(ups3_bionic, ups3_bionic);
bench_mechanism!(rrs3, rrs3);
bench_mechanism!(sps3u, sps3u);
bench_mechanism!(gough_stewart, gough_stewart);

criterion_group!(benches, ups3_bionic, rrs3, sps3u, gough_stewart);
criterion_main!(benches);
