//! A/B of generated functions in one process (the two modules of each robot side by side):
//! fastest of 15 samples, ns per state.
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
fn lanes<const N: usize>(x: &B<N>, l: usize) -> [f64; N] { std::array::from_fn(|i| x[i][l]) }
macro_rules! single {
    ([$($m:ident),*]) => {
        compare!("M1", [$($m),*], |s, m| { let mut a = 0.0; for l in 0..8 { a += m::mass_matrix(black_box(&lanes(&s.0, l)))[1][1]; } a });
        compare!("M8", [$($m),*], |s, m| m::batch::mass_matrix(black_box(&s.0)));
        compare!("ID1", [$($m),*], |s, m| { let mut a = 0.0; for l in 0..8 { a += m::inverse_dynamics(black_box(&lanes(&s.0, l)), black_box(&lanes(&s.1, l)), black_box(&lanes(&s.2, l)))[1]; } a });
        compare!("ID8", [$($m),*], |s, m| m::batch::inverse_dynamics(black_box(&s.0), black_box(&s.1), black_box(&s.2)));
        compare!("FD1", [$($m),*], |s, m| { let mut a = 0.0; for l in 0..8 { a += m::forward_dynamics(black_box(&lanes(&s.0, l)), black_box(&lanes(&s.1, l)), black_box(&lanes(&s.2, l)))[1]; } a });
        compare!("FD8", [$($m),*], |s, m| m::batch::forward_dynamics(black_box(&s.0), black_box(&s.1), black_box(&s.2)));
    };
}
macro_rules! rnea {
    ([$($m:ident),*]) => {
        compare!("ID1", [$($m),*], |s, m| { let mut a = 0.0; for l in 0..8 { a += m::inverse_dynamics(black_box(&lanes(&s.0, l)), black_box(&lanes(&s.1, l)), black_box(&lanes(&s.2, l)))[1]; } a });
        compare!("FD1", [$($m),*], |s, m| { let mut a = 0.0; for l in 0..8 { a += m::forward_dynamics(black_box(&lanes(&s.0, l)), black_box(&lanes(&s.1, l)), black_box(&lanes(&s.2, l)))[1]; } a });
        compare!("CV1", [$($m),*], |s, m| { let mut a = 0.0; for l in 0..8 { a += m::coriolis_vector(black_box(&lanes(&s.0, l)), black_box(&lanes(&s.1, l)))[1]; } a });
        compare!("G1", [$($m),*], |s, m| { let mut a = 0.0; for l in 0..8 { a += m::gravity(black_box(&lanes(&s.0, l)))[1]; } a });
        compare!("W1", [$($m),*], |s, m| { let mut a = 0.0; for l in 0..8 { a += m::joint_wrenches(black_box(&lanes(&s.0, l)), black_box(&lanes(&s.1, l)), black_box(&lanes(&s.2, l)))[1][2]; } a });
        compare!("ID8", [$($m),*], |s, m| m::batch::inverse_dynamics(black_box(&s.0), black_box(&s.1), black_box(&s.2)));
        compare!("FD8", [$($m),*], |s, m| m::batch::forward_dynamics(black_box(&s.0), black_box(&s.1), black_box(&s.2)));
    };
}
macro_rules! trig {
    ([$($m:ident),*]) => {
        compare!("M1", [$($m),*], |s, m| { let mut a = 0.0; for l in 0..8 { a += m::mass_matrix(black_box(&lanes(&s.0, l)))[1][1]; } a });
        compare!("G1", [$($m),*], |s, m| { let mut a = 0.0; for l in 0..8 { a += m::gravity(black_box(&lanes(&s.0, l)))[1]; } a });
        compare!("ID1", [$($m),*], |s, m| { let mut a = 0.0; for l in 0..8 { a += m::inverse_dynamics(black_box(&lanes(&s.0, l)), black_box(&lanes(&s.1, l)), black_box(&lanes(&s.2, l)))[1]; } a });
        compare!("FD1", [$($m),*], |s, m| { let mut a = 0.0; for l in 0..8 { a += m::forward_dynamics(black_box(&lanes(&s.0, l)), black_box(&lanes(&s.1, l)), black_box(&lanes(&s.2, l)))[1]; } a });
        compare!("C1", [$($m),*], |s, m| { let mut a = 0.0; for l in 0..8 { a += m::coriolis_matrix(black_box(&lanes(&s.0, l)), black_box(&lanes(&s.1, l)))[1][1]; } a });
        compare!("M8", [$($m),*], |s, m| m::batch::mass_matrix(black_box(&s.0)));
        compare!("G8", [$($m),*], |s, m| m::batch::gravity(black_box(&s.0)));
    };
}
/// `bab batch` (the default) times the batch functions, `bab single` the single-state calls
/// beside the batch ones, `bab rnea` the single-state functions Newton-Euler serves, `bab trig`
/// the single-state functions whose angles come from `sincos_all` and two batch ones.
fn main() {
    match std::env::args().nth(1).as_deref().unwrap_or("batch") {
        "single" => {
            single!([panda_arm_new]);
        }
        "trig" => {
            trig!([panda_arm_old, panda_arm_new]);
            trig!([ur5_old, ur5_new]);
        }
        "rnea" => {
            rnea!([panda_arm_old, panda_arm_new]);
            rnea!([ur5_old, ur5_new]);
        }
        _ => {
            all!([panda_arm_old, panda_arm_new]);
            all!([ur5_old, ur5_new]);
        }
    }
}
