//! The batch code's `sincos_kernel` (dyngen::generate::trig) against libm within its bound:
//! within 1 ulp in f64 and 2 ulp in f32, over random angles of every scale and the edges
//! (zero, tiny, multiples of pi/4 and pi/2 and their float neighbours, the bounds). Beyond
//! the bound (and for NaN) the batch functions never call it.
//!
//! 10^8 random angles per precision (about 3 s each); `DYNGEN_TRIG_SAMPLES=N` runs N. Seen
//! on 10^8: at most 1 ulp in both precisions.

mod generated {
    include!(concat!(env!("OUT_DIR"), "/trig.rs"));
}

use dyngen::generate::trig::{BOUND_F32, BOUND_F64};
use dyngen_tests::Rng;
use generated::{trig_f32, trig_f64};

fn samples() -> u64 {
    std::env::var("DYNGEN_TRIG_SAMPLES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(100_000_000)
}

/// Distance in units in the last place, +0 and -0 being one value.
fn ulps64(a: f64, b: f64) -> u64 {
    let key = |x: f64| {
        let bits = x.to_bits() as i64;
        if bits < 0 { i64::MIN - bits } else { bits }
    };
    key(a).abs_diff(key(b))
}

fn ulps32(a: f32, b: f32) -> u64 {
    let key = |x: f32| {
        let bits = i64::from(x.to_bits() as i32);
        if bits < 0 {
            i64::from(i32::MIN) - bits
        } else {
            bits
        }
    };
    key(a).abs_diff(key(b))
}

/// The f64 angles every run checks: zero, tiny, multiples of pi/4 and pi/2, their float
/// neighbours and points about `k 1e-10` from them, the bounds.
fn edges64() -> Vec<f64> {
    let mut xs = vec![0.0, -0.0, 1e-300, -1e-300, f64::MIN_POSITIVE, 5e-324];
    for k in -2000..=2000 {
        let m = f64::from(k) * std::f64::consts::FRAC_PI_2;
        xs.extend([m, m.next_up(), m.next_down(), m + 1e-9, m - 1e-9]);
        // Where `x - k pi/2` is about `k` times pi/2's second part, the reduction's
        // difference `t` is near its subtrahend: its rounding needs the TwoSum.
        let near = f64::from(k).abs() * 1e-10;
        xs.extend([m + near, m - near, m + 0.7 * near, m - 0.7 * near]);
        let q = f64::from(k) * std::f64::consts::FRAC_PI_4;
        xs.extend([q, q.next_up(), q.next_down()]);
    }
    for k in [1e3, 1e4, 1e5] {
        let m = (k as i64 as f64) * std::f64::consts::FRAC_PI_2;
        xs.extend([m, m.next_up(), m.next_down()]);
    }
    let m = (1e6 / std::f64::consts::FRAC_PI_2).floor() * std::f64::consts::FRAC_PI_2;
    xs.extend([
        m,
        m.next_down(),
        BOUND_F64,
        -BOUND_F64,
        BOUND_F64.next_down(),
    ]);
    xs
}

/// A random angle: uniform within a random scale from 1e-8 to the bound, either sign.
fn random64(rng: &mut Rng) -> f64 {
    let scale = 10f64.powf(rng.uniform(-8.0, BOUND_F64.log10()));
    rng.uniform(-scale, scale)
}

fn check64(x: f64, worst: &mut (u64, f64)) {
    assert!(x.abs() <= BOUND_F64);
    let (s, c) = trig_f64::sincos_kernel(x);
    let (ls, lc) = libm::sincos(x);
    let u = ulps64(s, ls).max(ulps64(c, lc));
    assert!(
        u <= 1,
        "sincos_kernel({x:e}) = ({s:e}, {c:e}), libm ({ls:e}, {lc:e}): {u} ulp"
    );
    if u > worst.0 {
        *worst = (u, x);
    }
}

#[test]
fn f64_sincos_is_within_one_ulp_of_libm() {
    let mut worst = (0, 0.0);
    for x in edges64() {
        check64(x, &mut worst);
    }
    let mut rng = Rng::new(0x5105);
    for _ in 0..samples() {
        check64(random64(&mut rng), &mut worst);
    }
    println!("f64: worst {} ulp at {:e}", worst.0, worst.1);
}

fn check32(x: f32, worst: &mut (u64, f32)) {
    assert!(x.abs() <= BOUND_F32);
    let (s, c) = trig_f32::sincos_kernel(x);
    let (ls, lc) = libm::sincosf(x);
    let u = ulps32(s, ls).max(ulps32(c, lc));
    assert!(
        u <= 2,
        "sincos_kernel({x:e}) = ({s:e}, {c:e}), libm ({ls:e}, {lc:e}): {u} ulp"
    );
    if u > worst.0 {
        *worst = (u, x);
    }
}

#[test]
fn f32_sincos_is_within_two_ulp_of_libm() {
    let mut worst = (0, 0.0);
    let mut edges = vec![0.0f32, -0.0, 1e-30, f32::MIN_POSITIVE, 1e-45];
    for k in -2000..=2000 {
        let m = k as f32 * std::f32::consts::FRAC_PI_2;
        edges.extend([m, m.next_up(), m.next_down()]);
    }
    edges.extend([BOUND_F32, -BOUND_F32, BOUND_F32.next_down()]);
    for x in edges {
        check32(x, &mut worst);
    }
    let mut rng = Rng::new(0xF32);
    for _ in 0..samples() {
        let scale = 10f64.powf(rng.uniform(-6.0, f64::from(BOUND_F32).log10()));
        check32(
            (rng.uniform(-scale, scale) as f32).clamp(-BOUND_F32, BOUND_F32),
            &mut worst,
        );
    }
    println!("f32: worst {} ulp at {:e}", worst.0, worst.1);
}
