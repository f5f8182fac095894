//! Four copies of one generated module (floating Talos, `coriolis_vector` and
//! `inverse_dynamics`, the same CLI run four times with `--module talos_a` .. `talos_d`) in
//! one binary: the same source, the same machine code, at four addresses. Each function is
//! timed 30 times over 300 random states, the copies in turn, and the fastest pass printed
//! with the copy's address (the last three hex digits are the offset within its 4 KiB page,
//! which address-space randomisation keeps from run to run).
//!
//!     for k in a b c d; do dyngen generate talos_reduced.urdf --base floating --scalar f64 \
//!         --module talos_$k --functions coriolis_vector,inverse_dynamics -o src/t_$k.rs; done
//!     RUSTFLAGS="-C target-cpu=native" cargo run --release     # also x86-64-v3, and with
//!     #   -C llvm-args=-align-all-functions=12 (every function at a page's start)
//!
//! A crate of its own: `libm = "0.2"` its one dependency, this file its `src/main.rs`.
#![allow(clippy::all)]
include!("t_a.rs");
include!("t_b.rs");
include!("t_c.rs");
include!("t_d.rs");
use std::hint::black_box;
use std::time::Instant;
struct R(u64);
impl R { fn next(&mut self) -> f64 { let s = &mut self.0; *s ^= *s << 13; *s ^= *s >> 7; *s ^= *s << 17; (*s >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0 } }
const NQ: usize = talos_a::NQ;
const NV: usize = talos_a::NV;
type S = ([f64; NQ], [f64; NV]);
fn run<O>(st: &[S], f: &dyn Fn(&S) -> O) -> f64 {
    let t = Instant::now();
    for s in st { let o = f(black_box(s)); black_box(&o); }
    t.elapsed().as_nanos() as f64 / st.len() as f64
}
fn main() {
    let mut r = R(99);
    let st: Vec<S> = (0..300).map(|_| { let mut q: [f64; NQ] = std::array::from_fn(|_| r.next() * 3.0); let n = (q[3]*q[3]+q[4]*q[4]+q[5]*q[5]+q[6]*q[6]).sqrt(); for k in 3..7 { q[k] /= n; } (q, std::array::from_fn(|_| r.next())) }).collect();
    let fs: [(&str, fn(&[f64; NQ], &[f64; NV]) -> [f64; NV], usize); 4] = [("a", talos_a::coriolis_vector, talos_a::coriolis_vector as usize), ("b", talos_b::coriolis_vector, talos_b::coriolis_vector as usize), ("c", talos_c::coriolis_vector, talos_c::coriolis_vector as usize), ("d", talos_d::coriolis_vector, talos_d::coriolis_vector as usize)];
    let gs: [(&str, fn(&[f64; NQ], &[f64; NV], &[f64; NV]) -> [f64; NV], usize); 4] = [("a", talos_a::inverse_dynamics, talos_a::inverse_dynamics as usize), ("b", talos_b::inverse_dynamics, talos_b::inverse_dynamics as usize), ("c", talos_c::inverse_dynamics, talos_c::inverse_dynamics as usize), ("d", talos_d::inverse_dynamics, talos_d::inverse_dynamics as usize)];
    let mut best = [f64::INFINITY; 8];
    for _ in 0..30 {
        for (k, (_, f, _)) in fs.iter().enumerate() { best[k] = best[k].min(run(&st, &|s: &S| f(&s.0, &s.1))); }
        for (k, (_, g, _)) in gs.iter().enumerate() { best[4 + k] = best[4 + k].min(run(&st, &|s: &S| g(&s.0, &s.1, &s.1))); }
    }
    for (k, (n, _, a)) in fs.iter().enumerate() { print!("CV {n} @{a:#x} {:.0}  ", best[k]); } println!();
    for (k, (n, _, a)) in gs.iter().enumerate() { print!("ID {n} @{a:#x} {:.0}  ", best[4 + k]); } println!();
}
