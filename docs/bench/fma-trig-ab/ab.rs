//! A/B of generated modules in one process (docs/bench/fma-trig-ab/README.md): each function
//! of each module over the same 1000 states, 3 passes per sample, 15 samples interleaved
//! across the modules, the fastest sample kept (this VM's noise comes in bursts).
use std::hint::black_box;
use std::time::Instant;
struct R(u64);
impl R { fn next(&mut self) -> f64 { let s = &mut self.0; *s ^= *s << 13; *s ^= *s >> 7; *s ^= *s << 17; (*s >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0 } }
fn states<const NQ: usize, const NV: usize>(floating: bool) -> Vec<([f64; NQ], [f64; NV], [f64; NV])> {
    let mut r = R(12345);
    (0..1000).map(|_| {
        let mut q = [0.0; NQ];
        for x in q.iter_mut() { *x = r.next(); }
        if floating { let nrm = (q[3]*q[3]+q[4]*q[4]+q[5]*q[5]+q[6]*q[6]).sqrt(); for i in 3..7 { q[i] /= nrm; } }
        let mut v = [0.0; NV]; for x in v.iter_mut() { *x = r.next(); }
        let mut a = [0.0; NV]; for x in a.iter_mut() { *x = r.next(); }
        (q, v, a)
    }).collect()
}
fn run<S, O>(states: &[S], f: impl Fn(&S) -> O) -> f64 {
    let t = Instant::now();
    for _ in 0..3 { for s in states { let o = f(s); black_box(&o); } }
    t.elapsed().as_nanos() as f64 / (3 * states.len()) as f64
}
macro_rules! compare {
    ($fname:literal, $floating:expr, [$($m:ident),*], |$s:ident, $mm:ident| $e:expr) => {{
        let mut best = vec![f64::INFINITY; [$(stringify!($m)),*].len()];
        for _ in 0..15 {
            let mut k = 0;
            $( {
                use mexp::$m as $mm;
                let st = states::<{ $mm::NQ }, { $mm::NV }>($floating);
                let t = run(&st, |$s| $e);
                best[k] = best[k].min(t);
                k += 1;
            } )*
            let _ = k;
        }
        print!("{:<6}", $fname);
        let names = [$(stringify!($m)),*];
        for (n, b) in names.iter().zip(&best) { print!(" {n} {b:7.1}"); }
        println!();
    }};
}
macro_rules! all {
    ($floating:expr, [$($m:ident),*]) => {
        compare!("M", $floating, [$($m),*], |s, m| m::mass_matrix(black_box(&s.0)));
        compare!("ID", $floating, [$($m),*], |s, m| m::inverse_dynamics(black_box(&s.0), black_box(&s.1), black_box(&s.2)));
        compare!("FD", $floating, [$($m),*], |s, m| m::forward_dynamics(black_box(&s.0), black_box(&s.1), black_box(&s.2)));
        compare!("C", $floating, [$($m),*], |s, m| m::coriolis_matrix(black_box(&s.0), black_box(&s.1)));
        compare!("G", $floating, [$($m),*], |s, m| m::gravity(black_box(&s.0)));
    };
}
fn main() {
    all!(true, [solo12_old, solo12_new]);
    all!(false, [panda_old, panda_new]);
    all!(true, [talos_old, talos_new]);
    compare!("AG", true, [talos_old, talos_new], |s, m| m::centroidal_momentum_matrix(black_box(&s.0)));
    compare!("AG", true, [solo12_old, solo12_new], |s, m| m::centroidal_momentum_matrix(black_box(&s.0)));
}
