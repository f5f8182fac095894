//! A/B of floating-base functions in one process: fastest of 15 samples, ns per call.
use std::hint::black_box;
use std::time::Instant;
struct R(u64);
impl R { fn next(&mut self) -> f64 { let s = &mut self.0; *s ^= *s << 13; *s ^= *s >> 7; *s ^= *s << 17; (*s >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0 } }
fn states<const NQ: usize, const NV: usize>() -> Vec<([f64; NQ], [f64; NV], [f64; NV])> {
    let mut r = R(4242);
    (0..256).map(|_| {
        let mut q: [f64; NQ] = std::array::from_fn(|_| r.next());
        let n = (q[3] * q[3] + q[4] * q[4] + q[5] * q[5] + q[6] * q[6]).sqrt();
        for k in 3..7 { q[k] /= n; }
        (q, std::array::from_fn(|_| r.next()), std::array::from_fn(|_| 3.0 * r.next()))
    }).collect()
}
fn run<S, O>(states: &[S], f: impl Fn(&S) -> O) -> f64 {
    let t = Instant::now();
    for _ in 0..4 { for s in states { let o = f(s); black_box(&o); } }
    t.elapsed().as_nanos() as f64 / (4 * states.len()) as f64
}
macro_rules! compare {
    ($name:literal, $old:ident, $new:ident, |$s:ident, $m:ident| $e:expr) => {{
        let (mut a, mut b) = (f64::INFINITY, f64::INFINITY);
        for _ in 0..15 {
            { use tab::$old as $m; let st = states::<{ $m::NQ }, { $m::NV }>(); a = a.min(run(&st, |$s| $e)); }
            { use tab::$new as $m; let st = states::<{ $m::NQ }, { $m::NV }>(); b = b.min(run(&st, |$s| $e)); }
        }
        println!("{:<6} {:<6} old {a:8.1} new {b:8.1} ratio {:.2}", stringify!($old), $name, b / a);
    }};
}
macro_rules! all {
    ($old:ident, $new:ident) => {
        compare!("ID", $old, $new, |s, m| m::inverse_dynamics(black_box(&s.0), black_box(&s.1), black_box(&s.2)));
        compare!("FD", $old, $new, |s, m| m::forward_dynamics(black_box(&s.0), black_box(&s.1), black_box(&s.2)));
        compare!("CV", $old, $new, |s, m| m::coriolis_vector(black_box(&s.0), black_box(&s.1)));
        compare!("M", $old, $new, |s, m| m::mass_matrix(black_box(&s.0)));
        compare!("G", $old, $new, |s, m| m::gravity(black_box(&s.0)));
        compare!("AG", $old, $new, |s, m| m::centroidal_momentum_matrix(black_box(&s.0)));
    };
}
fn main() {
    for _ in 0..3 {
        all!(talos_old, talos_new);
        all!(solo_old, solo_new);
    }
}
