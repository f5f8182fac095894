//! Old and new generated modules timed in turn (see README.md): `src/bin/ab.rs` of a crate
//! named `mz` whose `lib.rs` includes the modules `ROBOT_old` and `ROBOT_new`. Per function,
//! nine rounds; each round sweeps the caller's stack by 0 to 3584 bytes in steps of 512 and
//! keeps the fastest of 3 passes at each offset.
use mz::*;
use std::hint::black_box;
use std::time::Instant;
struct R(u64);
impl R { fn next(&mut self) -> f64 { let s = &mut self.0; *s ^= *s << 13; *s ^= *s >> 7; *s ^= *s << 17; (*s >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0 } }
#[inline(never)]
fn run<const P: usize, S, O>(st: &[S], f: &dyn Fn(&S) -> O) -> f64 {
    let mut pad = [0u8; P];
    black_box(&mut pad);
    let t = Instant::now();
    for s in st { let o = f(black_box(s)); black_box(&o); }
    black_box(&mut pad);
    t.elapsed().as_nanos() as f64 / st.len() as f64
}
fn sweep<S, O>(st: &[S], f: &dyn Fn(&S) -> O) -> (f64, f64) {
    let mut v = Vec::new();
    macro_rules! p { ($($p:literal),*) => { $( { let mut b = f64::INFINITY; for _ in 0..3 { b = b.min(run::<$p, S, O>(st, f)); } v.push(b); } )* } }
    p!(0, 512, 1024, 1536, 2048, 2560, 3072, 3584);
    (v.iter().cloned().fold(f64::INFINITY, f64::min), v.iter().sum::<f64>() / v.len() as f64)
}
fn states<const NQ: usize, const NV: usize>(n: usize, floating: bool) -> Vec<([f64; NQ], [f64; NV])> {
    let mut r = R(99);
    (0..n).map(|_| { let mut q: [f64; NQ] = std::array::from_fn(|_| r.next() * 3.0); if floating { let n = (q[3]*q[3]+q[4]*q[4]+q[5]*q[5]+q[6]*q[6]).sqrt(); for k in 3..7 { q[k] /= n; } } (q, std::array::from_fn(|_| r.next())) }).collect()
}
macro_rules! ab { ($label:literal, $old:ident, $new:ident, $st:expr, |$s:ident, $m:ident| $e:expr) => {{
    let (mut amin, mut bmin, mut rs) = (f64::INFINITY, f64::INFINITY, Vec::new());
    for _ in 0..9 {
        let a = { use $old as $m; sweep($st, &|$s| $e) };
        let b = { use $new as $m; sweep($st, &|$s| $e) };
        amin = amin.min(a.0); bmin = bmin.min(b.0); rs.push(b.1 / a.1);
    }
    rs.sort_by(|x, y| x.partial_cmp(y).unwrap());
    println!("{:<14} old {:7.1} new {:7.1} fastest new/old {:.3}; per round (mean over stack offsets) median {:.3} [{:.3} {:.3}]", $label, amin, bmin, bmin / amin, rs[4], rs[2], rs[6]);
}}}
fn main() {
    let p = states::<7, 7>(500, false);
    ab!("panda M", panda_old, panda_new, &p, |s, m| m::mass_matrix(&s.0));
    ab!("panda regr", panda_old, panda_new, &p, |s, m| m::regressor(&s.0, &s.1, &s.1));
    ab!("panda FD", panda_old, panda_new, &p, |s, m| m::forward_dynamics(&s.0, &s.1, &s.1));
    let u = states::<6, 6>(500, false);
    ab!("ur5 M", ur5_old, ur5_new, &u, |s, m| m::mass_matrix(&s.0));
    let so = states::<{ solo_old::NQ }, { solo_old::NV }>(500, true);
    ab!("solo M", solo_old, solo_new, &so, |s, m| m::mass_matrix(&s.0));
    ab!("solo C", solo_old, solo_new, &so, |s, m| m::coriolis_matrix(&s.0, &s.1));
    ab!("solo A_G", solo_old, solo_new, &so, |s, m| m::centroidal_momentum_matrix(&s.0));
    ab!("solo FD", solo_old, solo_new, &so, |s, m| m::forward_dynamics(&s.0, &s.1, &s.1));
    let t = states::<{ talos_old::NQ }, { talos_old::NV }>(300, true);
    ab!("talos M", talos_old, talos_new, &t, |s, m| m::mass_matrix(&s.0));
}
