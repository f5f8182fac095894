use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

struct Rng(u64);
impl Rng {
    fn next(&mut self, s: f64) -> f64 {
        self.0 ^= self.0 << 13; self.0 ^= self.0 >> 7; self.0 ^= self.0 << 17;
        s * ((self.0 >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0)
    }
}

fn states<const N: usize>() -> Vec<[[f64; N]; 4]> {
    let mut rng = Rng(0x1234_5678_9abc_def1);
    (0..1000).map(|_| [2.5, 2.0, 5.0, 10.0].map(|s| std::array::from_fn(|_| rng.next(s)))).collect()
}

macro_rules! one {
    ($c:expr, $robot:literal, $old:ident, $new:ident, $f:ident, $($a:literal),*) => {{
        let states = states::<{ ab::$old::DOF }>();
        let mut g = $c.benchmark_group(format!("{}/{}", $robot, stringify!($f)));
        let mut k = 0;
        g.bench_function("libm", |b| b.iter(|| { k = (k + 1) % 1000; let x = &states[k]; black_box(ab::$old::$f($(black_box(&x[$a])),*)) }));
        let mut k = 0;
        g.bench_function("polynomial", |b| b.iter(|| { k = (k + 1) % 1000; let x = &states[k]; black_box(ab::$new::$f($(black_box(&x[$a])),*)) }));
        g.finish();
    }};
}

fn bench(c: &mut Criterion) {
    one!(c, "ur5", old_ur5, new_ur5, mass_matrix, 0);
    one!(c, "ur5", old_ur5, new_ur5, gravity, 0);
    one!(c, "ur5", old_ur5, new_ur5, coriolis_matrix, 0, 1);
    one!(c, "ur5", old_ur5, new_ur5, inverse_dynamics, 0, 1, 2);
    one!(c, "ur5", old_ur5, new_ur5, forward_dynamics, 0, 1, 3);
    one!(c, "panda_arm", old_panda, new_panda, mass_matrix, 0);
    one!(c, "panda_arm", old_panda, new_panda, gravity, 0);
    one!(c, "panda_arm", old_panda, new_panda, coriolis_matrix, 0, 1);
    one!(c, "panda_arm", old_panda, new_panda, inverse_dynamics, 0, 1, 2);
    one!(c, "panda_arm", old_panda, new_panda, forward_dynamics, 0, 1, 3);
}

criterion_group!(benches, bench);


fn trig(c: &mut Criterion) {
    let mut rng = Rng(99);
    let sevens: Vec<[f64; 7]> = (0..1000).map(|_| std::array::from_fn(|_| rng.next(3.0))).collect();
    let mut g = c.benchmark_group("trig/seven");
    let mut k = 0;

    let mut k = 0;
    g.bench_function("kernel_each", |b| b.iter(|| { k = (k + 1) % 1000; black_box(black_box(sevens[k]).map(ab::new_panda::sincos_kernel)) }));
    let mut k = 0;
    g.bench_function("libm", |b| b.iter(|| { k = (k + 1) % 1000; black_box(black_box(sevens[k]).map(libm::sincos)) }));
    g.finish();
}
criterion_group!(trigs, trig);
criterion_main!(trigs, benches);
