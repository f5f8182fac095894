//! The sine and cosine of vectorised loops (a batch's lanes, a function's angles): a
//! branch-free polynomial.
//!
//! A `libm::sincos` call is opaque to LLVM, and a call in a loop stops it being vectorised.
//! `sincos_kernel` is plain arithmetic with no branch (the quadrant chosen by selects on the
//! bits of the rounded quotient, no float-to-int conversion), so the batch functions' lane
//! loops vectorise through it. The batch functions check every angle against the bound
//! before the loop and go state by state through the single-state functions beyond it.
//!
//! f64: `x = k pi/2 + r` by Cody-Waite reduction in three 33-bit parts of pi/2 (`k p` exact
//! for `|k| < 2^20`, every rounding carried into a tail), then fdlibm's minimax kernels on
//! `|r| <= pi/4` with the reduction's tail (the coefficients of `__kernel_sin` and
//! `__kernel_cos`), always all three rounds of `__rem_pio2`'s medium case. Written for
//! latency, since every later operation of a function waits on its angles: the three
//! products by the parts of pi/2 are independent (`y0 = (x - k p1) - (k p2 + k p3)`, the
//! roundings recovered exactly off the path), the polynomials are evaluated by Estrin's
//! scheme (powers `z`, `z^2`, `z^4` beside pairs of coefficients) instead of Horner's, and
//! they start on `y0` while the tail is still being summed. By a count of dependent
//! operations (3 cycles an addition or multiplication, 4 a fused multiply-add) the sine is
//! ready 39 cycles after its angle and the cosine 41, against 49 and 47 for the kernel of
//! commit 3a20086 (Horner's scheme, the reduction's rounds in turn) and about 75 in
//! fdlibm's order. Each step that can is a fused multiply-add (the module's `fma`: one
//! instruction where the build has it, else the same two operations); the products by the
//! parts of pi/2 are exact, so the reduction's bits do not depend on the instruction
//! (`docs/bench/trig-latency-ab/`).
//!
//! f32: the reduction's rounds in turn (pi/2 in four parts, the first three of at most 11
//! bits) with Cephes' single-precision minimax polynomials: f32 hardware (a Cortex-M4F) has
//! no double-precision unit to borrow. Within [`BOUND_F64`] and [`BOUND_F32`] both are
//! within 1 ulp of libm on 10^8 random angles (`tests/tests/trig.rs`), with the instruction
//! and without.
//!
//! Single-state f64 functions of [`super::emit::TRIG_ALL`] angles or more call it through
//! `sincos_all`, vectorised across the angles padded to a multiple of eight (unpadded, 7
//! angles vectorised only in part and lost to libm's `sincos`, which skips the reduction
//! below pi/4; docs/PERFORMANCE.md). Those with fewer angles, and f32 code (a Cortex-M4F has
//! no vector unit), keep the math library's `sincos`.

use super::emit::{Float, literal};
use proc_macro2::TokenStream;
use quote::quote;

/// Largest `|x|` (rad) the f64 polynomial serves; a batch with an angle beyond it (or NaN)
/// goes state by state through the single-state functions.
pub const BOUND_F64: f64 = 1.0e6;

/// Largest `|x|` (rad) the f32 polynomial serves.
pub const BOUND_F32: f32 = 8192.0;

/// `fn sincos_kernel`, private to the module that emits it beside the `fma` helper it calls;
/// `public` exports it alone, with its own `fma`, for the accuracy test and the benchmark.
pub fn kernel(float: Float, public: bool) -> TokenStream {
    let vis = if public { quote!(pub) } else { quote!() };
    let kernel = match float {
        Float::F64 => kernel_f64(vis),
        Float::F32 => kernel_f32(vis),
    };
    if !public {
        return kernel;
    }
    let fma = super::fma_function(float);
    quote!(#kernel #fma)
}

/// fdlibm's `__rem_pio2`: 2/pi, pi/2 in 33-bit parts and the last part's tail (fdlibm's
/// values, written in their shortest round-trip form).
const INV_PIO2: f64 = std::f64::consts::FRAC_2_PI;
const PIO2_1: f64 = 1.5707963267341256;
const PIO2_2: f64 = 6.077100506303966e-11;
const PIO2_3: f64 = 2.0222662487111665e-21;
const PIO2_3T: f64 = 8.4784276603689e-32;
/// fdlibm's `__kernel_sin` and `__kernel_cos` minimax coefficients.
const S: [f64; 6] = [
    -0.16666666666666632,
    0.00833333333332249,
    -0.0001984126982985795,
    2.7557313707070068e-06,
    -2.5050760253406863e-08,
    1.58969099521155e-10,
];
const C: [f64; 6] = [
    0.0416666666666666,
    -0.001388888888887411,
    2.480158728947673e-05,
    -2.7557314351390663e-07,
    2.087572321298175e-09,
    -1.1359647557788195e-11,
];

/// The statements both reductions begin with: `k` = `x 2/pi` rounded to nearest by adding
/// and subtracting `shift` (1.5 * 2^52 or 2^23 + 2^22: exact below half of it), whose sum's
/// low bits are `k`'s, so `n` gives the quadrant without a float-to-int conversion (which
/// would not vectorise).
fn quotient(float: Float, shift: f64) -> TokenStream {
    let (inv, shift) = (literal(float, INV_PIO2), literal(float, shift));
    quote! {
        let shifted = fma(x, #inv, #shift);
        let k = shifted - #shift;
        let n = shifted.to_bits();
    }
}

/// The f32 reduction: [`quotient`], then `y0 + y1 = x - k pi/2` with [`PIO2_F32`]'s first
/// three parts short enough that `k p` is exact, so each `fma` below rounds as the product
/// and the subtraction did unfused (the same bits with or without the instruction), and
/// each subtraction's rounding is carried into the tail. `y0` is the last part's difference
/// itself, not its sum with the tail, and the kernel takes the tail (a few units in `y0`'s
/// last place) to first order, where it is exact enough. A Cortex-M4F issues one operation
/// at a time, so the f32 kernel keeps the fewest operations rather than
/// [`reduction_f64`]'s shorter chain.
fn reduction_f32() -> TokenStream {
    let quotient = quotient(Float::F32, 12582912.0);
    let [p1, p2, p3, p4] = PIO2_F32.map(|p| literal(Float::F32, p));
    quote! {
        #quotient
        let t = fma(-k, #p1, x);
        let r2 = fma(-k, #p2, t);
        let d2 = fma(-k, #p2, t - r2);
        let y0 = fma(-k, #p3, r2);
        let d3 = fma(-k, #p3, r2 - y0);
        let y1 = fma(-k, #p4, d3 + d2);
    }
}

/// The f64 reduction: [`quotient`], then `y0 + y1 = x - k pi/2` written so that the
/// polynomial waits on three steps after `k`, not four: `t = x - k p1` and the products
/// `k p2`, `k p3` (each exact, the parts being of 33 bits) are independent,
/// `u = k p2 + k p3` is one addition, and `y0 = t - u`. The roundings of `u` and of `y0`
/// are recovered exactly (Fast2Sum, `|k p2| >= |k p3|`, and Knuth's TwoSum, since `t` may
/// be smaller than `u`) and go with `k p4` into the tail `y1 = d + w` (`d` the TwoSum's,
/// `w` the rest), off the polynomial's path; the sine takes `d` and `w` apart, so that `w`,
/// ready early, waits for no one. So `y0 + y1` is `x - k pi/2` to within `k p4`'s
/// rounding, as in fdlibm's three rounds, whatever the build does with `fma`.
fn reduction_f64() -> TokenStream {
    let quotient = quotient(Float::F64, 6755399441055744.0);
    let [p1, p2, p3, p4] = [PIO2_1, PIO2_2, PIO2_3, PIO2_3T].map(|p| literal(Float::F64, p));
    quote! {
        #quotient
        let t = fma(-k, #p1, x);
        let kp2 = k * #p2;
        let kp3 = k * #p3;
        let u = kp2 + kp3;
        let eu = (kp2 - u) + kp3;
        let y0 = t - u;
        let bv = y0 - t;
        let d = (t - (y0 - bv)) - (u + bv);
        let w = fma(-k, #p4, -eu);
        let y1 = d + w;
    }
}

fn kernel_f64(vis: TokenStream) -> TokenStream {
    let l = |v: f64| literal(Float::F64, v);
    let reduction = reduction_f64();
    let [s1, s2, s3, s4, s5, s6] = S.map(l);
    let [c1, c2, c3, c4, c5, c6] = C.map(l);
    quote! {
        /// Sine and cosine for `|x| <= 1e6` without a branch: `x = k pi/2 + r` (Cody-Waite,
        /// pi/2 in three 33-bit parts, so each `k p` is exact, with the roundings carried
        /// into a tail), fdlibm's minimax polynomials on `|r| <= pi/4` by Estrin's scheme
        /// with the reduction's tail, and the quadrant `k mod 4` by selects.
        #[inline(always)]
        #vis fn sincos_kernel(x: f64) -> (f64, f64) {
            #reduction
            let z = y0 * y0;
            let zz = z * z;
            let z4 = zz * zz;
            let v = z * y0;
            let hz = 0.5 * z;
            let ps = fma(
                z4,
                fma(z, #s6, #s5),
                fma(zz, fma(z, #s4, #s3), fma(z, #s2, #s1)),
            );
            let h = 1.0 - hz;
            let s = y0 + fma(v, ps, fma(d, h, w * h));
            let pc = fma(
                z4,
                fma(z, #c6, #c5),
                fma(zz, fma(z, #c4, #c3), fma(z, #c2, #c1)),
            );
            let c = h + (fma(zz, pc, (1.0 - h) - hz) - y0 * y1);
            let (s, c) = if n & 1 == 0 { (s, c) } else { (c, -s) };
            if n & 2 == 0 { (s, c) } else { (-s, -c) }
        }
    }
}

/// pi/2 in parts for f32: three of at most 11 bits (each `k p` exact for `|k| < 2^13`) and
/// the rest, so the reduced angle is good to ~2^-60 (its last part's rounding, times `k`).
const PIO2_F32: [f64; 4] = [
    1.5703125,
    4.837512969970703e-4,
    7.549533620476723e-8,
    2.5633440682570896e-12,
];
/// Cephes' `sinf` and `cosf` minimax coefficients on `|r| <= pi/4`.
const S_F32: [f64; 3] = [-1.6666654611e-1, 8.3321608736e-3, -1.9515295891e-4];
const C_F32: [f64; 3] = [
    4.166664568298827e-2,
    -1.388731625493765e-3,
    2.443315711809948e-5,
];

fn kernel_f32(vis: TokenStream) -> TokenStream {
    let l = |v: f64| literal(Float::F32, v);
    let reduction = reduction_f32();
    let [s1, s2, s3] = S_F32.map(l);
    let [c1, c2, c3] = C_F32.map(l);
    quote! {
        /// Sine and cosine for `|x| <= 8192` without a branch: `x = k pi/2 + r` (Cody-Waite,
        /// pi/2 in four parts, the first three short enough that `k p` is exact, with the
        /// rounding of each subtraction carried), Cephes' single-precision minimax
        /// polynomials on `|r| <= pi/4` with the reduction's tail, the quadrant by selects.
        #[inline(always)]
        #vis fn sincos_kernel(x: f32) -> (f32, f32) {
            #reduction
            let z = y0 * y0;
            let s = y0 + fma(fma(fma(#s3, z, #s2), z, #s1), z * y0, y1);
            let c = (fma(fma(fma(#c3, z, #c2), z, #c1), z * z, -(y0 * y1)) - 0.5 * z) + 1.0;
            let (s, c) = if n & 1 == 0 { (s, c) } else { (c, -s) };
            if n & 2 == 0 { (s, c) } else { (-s, -c) }
        }
    }
}
