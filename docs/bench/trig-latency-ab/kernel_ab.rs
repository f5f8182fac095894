//! `src/main.rs` of a scratch crate (`libm = "0.2"`, release profile) for the second round
//! (README): `panda_old.rs` and `panda_new.rs` are `dyngen generate
//! examples/robots/panda_arm.urdf` by the two generators, each module renamed
//! (`pub mod panda_old` / `pub mod panda_new`) and its `fn sincos_kernel` made `pub`.
//! `RUSTFLAGS="-C target-cpu=native" cargo run --release [-- kernel | -- bits]`.
//!
//! No argument: single-state calls, old and new in turn, 15 rounds; each round times every
//! function at eight stack depths (the `pad`) and keeps the fastest of five passes at each.
//! `kernel`: the kernel alone over 1024 angles in a loop (its throughput). `bits`: how often
//! each kernel's results differ from `f64::sin_cos` (glibc) on 2 x 10^7 random angles.
#![allow(clippy::all)]
include!("panda_old.rs");
include!("panda_new.rs");
use std::hint::black_box;
use std::time::Instant;
struct R(u64);
impl R { fn next(&mut self) -> f64 { let s = &mut self.0; *s ^= *s << 13; *s ^= *s >> 7; *s ^= *s << 17; (*s >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0 } }
type S = [f64; 7];
#[inline(never)]
fn run<const P: usize, O>(st: &[S], f: &dyn Fn(&S) -> O) -> f64 {
    let mut pad = [0u8; P];
    black_box(&mut pad);
    let t = Instant::now();
    for _ in 0..3 { for s in st { let o = f(black_box(s)); black_box(&o); } }
    black_box(&mut pad);
    t.elapsed().as_nanos() as f64 / (3 * st.len()) as f64
}
fn sweep<O>(st: &[S], f: &dyn Fn(&S) -> O) -> (f64, f64) {
    let mut v = Vec::new();
    macro_rules! p { ($($p:literal),*) => { $( { let mut b = f64::INFINITY; for _ in 0..5 { b = b.min(run::<$p, O>(st, f)); } v.push(b); } )* } }
    p!(0, 512, 1024, 1536, 2048, 2560, 3072, 3584);
    (v.iter().cloned().fold(f64::INFINITY, f64::min), v.iter().sum::<f64>() / v.len() as f64)
}
macro_rules! ab { ($name:literal, $st:expr, |$q:ident, $m:ident| $e:expr) => {{
    let (mut amin, mut bmin, mut rs) = (f64::INFINITY, f64::INFINITY, Vec::new());
    for _ in 0..15 {
        let a = { use panda_old as $m; sweep($st, &|$q: &S| $e) };
        let b = { use panda_new as $m; sweep($st, &|$q: &S| $e) };
        amin = amin.min(a.0); bmin = bmin.min(b.0); rs.push(b.1 / a.1);
    }
    rs.sort_by(|x, y| x.partial_cmp(y).unwrap());
    println!("{:<4} old {:6.1} new {:6.1} min ratio {:.3}; ratio of means per round: median {:.3} (quartiles {:.3} {:.3})", $name, amin, bmin, bmin / amin, rs[7], rs[3], rs[11]);
}}}
#[inline(never)]
fn kernel_old(x: &[f64; 1024], s: &mut [f64; 1024], c: &mut [f64; 1024]) { for i in 0..1024 { (s[i], c[i]) = panda_old::sincos_kernel(x[i]); } }
#[inline(never)]
fn kernel_new(x: &[f64; 1024], s: &mut [f64; 1024], c: &mut [f64; 1024]) { for i in 0..1024 { (s[i], c[i]) = panda_new::sincos_kernel(x[i]); } }
fn kernel() {
    let mut r = R(7);
    let x: [f64; 1024] = std::array::from_fn(|_| r.next() * 3.0);
    let (mut s, mut c) = ([0.0; 1024], [0.0; 1024]);
    for round in 0..5 {
        let mut best = [f64::INFINITY; 2];
        for _ in 0..200 {
            let t = Instant::now(); kernel_old(black_box(&x), &mut s, &mut c); black_box(&s); best[0] = best[0].min(t.elapsed().as_nanos() as f64 / 1024.0);
            let t = Instant::now(); kernel_new(black_box(&x), &mut s, &mut c); black_box(&s); best[1] = best[1].min(t.elapsed().as_nanos() as f64 / 1024.0);
        }
        println!("round {round}: ns per angle old {:.3} new {:.3} ratio {:.3}", best[0], best[1], best[1] / best[0]);
    }
}
fn bits() {
    let mut r = R(999);
    let mut n = [[0u64; 2]; 2];
    for _ in 0..10_000_000 {
        for x in [r.next() * 4.0, r.next() * 1e6] {
            let e = x.sin_cos();
            let a = panda_old::sincos_kernel(x);
            let b = panda_new::sincos_kernel(x);
            n[0][0] += (a.0 != e.0) as u64; n[0][1] += (a.1 != e.1) as u64;
            n[1][0] += (b.0 != e.0) as u64; n[1][1] += (b.1 != e.1) as u64;
        }
    }
    println!("of 2e7: old differs from std in sin {} cos {}; new sin {} cos {}", n[0][0], n[0][1], n[1][0], n[1][1]);
}
fn main() {
    match std::env::args().nth(1).as_deref() {
        Some("kernel") => return kernel(),
        Some("bits") => return bits(),
        _ => {}
    }
    let mut r = R(99);
    let st: Vec<S> = (0..1000).map(|_| std::array::from_fn(|_| r.next() * 3.0)).collect();
    for q in &st { let (a, b) = (panda_old::mass_matrix(q), panda_new::mass_matrix(q)); for i in 0..7 { for j in 0..7 { assert!((a[i][j] - b[i][j]).abs() < 1e-12); } } }
    ab!("M", &st, |q, m| m::mass_matrix(q));
    ab!("G", &st, |q, m| m::gravity(q));
    ab!("ID", &st, |q, m| m::inverse_dynamics(q, q, q));
    ab!("FD", &st, |q, m| m::forward_dynamics(q, q, q));
    ab!("C", &st, |q, m| m::coriolis_matrix(q, q));
}
