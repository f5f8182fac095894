//! A/B of batch functions (8 lanes) in one process: fastest of 15 samples, ns per state.
use std::hint::black_box;
use std::time::Instant;
struct R(u64);
impl R { fn next(&mut self) -> f64 { let s = &mut self.0; *s ^= *s << 13; *s ^= *s >> 7; *s ^= *s << 17; (*s >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0 } }
type B<const N: usize> = [[f64; 8]; N];
fn states<const N: usize>() -> Vec<(B<N>, B<N>, B<N>)> {
    let mut r = R(12345);
    let mut f = || { let mut a = [[0.0; 8]; N]; for x in a.iter_mut() { for y in x.iter_mut() { *y = r.next(); } } a };
    (0..128).map(|_| (f(), f(), f())).collect()
}
fn run<S, O>(states: &[S], f: impl Fn(&S) -> O) -> f64 {
    let t = Instant::now();
    for _ in 0..3 { for s in states { let o = f(s); black_box(&o); } }
    t.elapsed().as_nanos() as f64 / (3 * states.len() * 8) as f64
}
macro_rules! compare {
    ($fname:literal, [$($m:ident),*], |$s:ident, $mm:ident| $e:expr) => {{
        let mut best = vec![f64::INFINITY; [$(stringify!($m)),*].len()];
        for _ in 0..15 {
            let mut k = 0;
            $( {
                use bab::$m as $mm;
                let st = states::<{ $mm::DOF }>();
                let t = run(&st, |$s| $e);
                best[k] = best[k].min(t);
                k += 1;
            } )*
            let _ = k;
        }
        print!("{:<6}", $fname);
        let names = [$(stringify!($m)),*];
        for (n, b) in names.iter().zip(&best) { print!(" {n} {b:7.2}"); }
        println!();
    }};
}
macro_rules! all {
    ([$($m:ident),*]) => {
        compare!("M", [$($m),*], |s, m| m::batch::mass_matrix(black_box(&s.0)));
        compare!("ID", [$($m),*], |s, m| m::batch::inverse_dynamics(black_box(&s.0), black_box(&s.1), black_box(&s.2)));
        compare!("FD", [$($m),*], |s, m| m::batch::forward_dynamics(black_box(&s.0), black_box(&s.1), black_box(&s.2)));
        compare!("C", [$($m),*], |s, m| m::batch::coriolis_matrix(black_box(&s.0), black_box(&s.1)));
        compare!("G", [$($m),*], |s, m| m::batch::gravity(black_box(&s.0)));
    };
}
fn main() {
    all!([panda_arm_old, panda_arm_new]);
    all!([ur5_old, ur5_new]);
}
