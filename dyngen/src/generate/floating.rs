//! The functions of a floating-base module that are written rather than traced: moving a
//! configuration along rates (`integrate`) and the rates between two configurations
//! (`difference`), Lie-group operations on the base's pose that branch on the rotation
//! angle (closed forms above it, their series below) and are the same for every robot but
//! for the joint count.

use super::emit::{Float, Math, float_type, literal, math_path};
use proc_macro2::{Literal, TokenStream};
use quote::{format_ident, quote};

/// How written code calls a math function in one scalar type, `depth` modules deep.
pub struct Calls {
    pub float: Float,
    pub math: Math,
    pub depth: usize,
}

impl Calls {
    fn call(&self, name: &str, args: TokenStream) -> TokenStream {
        match self.math {
            Math::Libm => {
                let path = math_path(self.depth);
                let suffix = if self.float == Float::F32 { "f" } else { "" };
                let f = format_ident!("{name}{suffix}");
                quote!(#path::#f(#args))
            }
            Math::Std => {
                let (ty, f) = (float_type(self.float), format_ident!("{name}"));
                quote!(#ty::#f(#args))
            }
        }
    }

    /// `c0 + x * (c1 + x * (.. + x * cn))` with the coefficients as literals.
    fn horner(&self, x: TokenStream, coefficients: &[f64]) -> TokenStream {
        let (last, rest) = coefficients
            .split_last()
            .expect("a polynomial has a coefficient");
        let innermost = literal(self.float, *last);
        let (&first, middle) = rest
            .split_first()
            .expect("a polynomial of degree one or more");
        let inner = middle.iter().rev().fold(innermost, |acc, &c| {
            let c = literal(self.float, c);
            quote!((#c + #x * #acc))
        });
        let first = literal(self.float, first);
        quote!(#first + #x * #inner)
    }
}

/// The math functions the written code calls.
pub const MATH: &[&str] = &["sin", "cos", "sqrt", "atan2"];

/// `integrate` and `difference` for a floating base with `dof` joints.
pub fn functions(dof: usize, calls: &Calls) -> TokenStream {
    let ty = float_type(calls.float);
    let lit = |x: f64| literal(calls.float, x);
    let joints_q: Vec<Literal> = (0..dof).map(|i| Literal::usize_unsuffixed(7 + i)).collect();
    let joints_v: Vec<Literal> = (0..dof).map(|i| Literal::usize_unsuffixed(6 + i)).collect();
    let (half, one, two, three) = (lit(0.5), lit(1.0), lit(2.0), lit(3.0));
    // The series hold to round-off below 0.1 rad (their next terms are below 1e-17).
    let small = lit(0.01);
    let x = quote!(t2);
    let b = calls.horner(
        x.clone(),
        &[
            0.5,
            -1.0 / 24.0,
            1.0 / 720.0,
            -1.0 / 40320.0,
            1.0 / 3628800.0,
        ],
    );
    let c = calls.horner(
        x.clone(),
        &[
            1.0 / 6.0,
            -1.0 / 120.0,
            1.0 / 5040.0,
            -1.0 / 362880.0,
            1.0 / 39916800.0,
        ],
    );
    let h = calls.horner(
        x.clone(),
        &[
            0.5,
            -1.0 / 48.0,
            1.0 / 3840.0,
            -1.0 / 645120.0,
            1.0 / 185794560.0,
        ],
    );
    let hc = calls.horner(
        x,
        &[1.0, -0.125, 1.0 / 384.0, -1.0 / 46080.0, 1.0 / 10321920.0],
    );
    let sqrt_t2 = calls.call("sqrt", quote!(t2));
    let sin_half = calls.call("sin", quote!(half_angle));
    let cos_half = calls.call("cos", quote!(half_angle));
    let sin_t = calls.call("sin", quote!(t));
    // atan(x) / x and (1 - (theta/2) cot(theta/2)) / theta^2 by their series.
    let atan_ratio = calls.horner(
        quote!(x2),
        &[1.0, -1.0 / 3.0, 1.0 / 5.0, -1.0 / 7.0, 1.0 / 9.0],
    );
    let cot_term = calls.horner(
        quote!(theta2),
        &[1.0 / 12.0, 1.0 / 720.0, 1.0 / 30240.0, 1.0 / 1209600.0],
    );
    let sqrt_s2 = calls.call("sqrt", quote!(s2));
    let atan = calls.call("atan2", quote!(s, rw));
    let small_s = lit(1e-4);
    quote! {
        /// The configuration `q` moved along the rates `v` for `dt` seconds: the base by the
        /// exponential of its twist, `q * exp(v dt)` on SE(3) (Pinocchio's `integrate`), its
        /// quaternion then renormalised to first order; the joints by `v dt`.
        pub fn integrate(q: &[#ty; NQ], v: &[#ty; NV], dt: #ty) -> [#ty; NQ] {
            let w = [v[3] * dt, v[4] * dt, v[5] * dt];
            let u = [v[0] * dt, v[1] * dt, v[2] * dt];
            let t2 = w[0] * w[0] + w[1] * w[1] + w[2] * w[2];
            // The translation is V u, V = I + b [w]x + c [w]x^2; the rotation the quaternion
            // (h w, hc) of half the angle.
            let (b, c, h, hc) = if t2 < #small {
                (#b, #c, #h, #hc)
            } else {
                let t = #sqrt_t2;
                let half_angle = #half * t;
                let (sh, ch) = (#sin_half, #cos_half);
                (#two * sh * sh / t2, (t - #sin_t) / (t2 * t), sh / t, ch)
            };
            let wu = cross(w, u);
            let wwu = cross(w, wu);
            let d = [
                u[0] + b * wu[0] + c * wwu[0],
                u[1] + b * wu[1] + c * wwu[1],
                u[2] + b * wu[2] + c * wwu[2],
            ];
            let r = [q[3], q[4], q[5]];
            let p = rotate(r, q[6], d);
            let e = [h * w[0], h * w[1], h * w[2]];
            let re = cross(r, e);
            let n = [
                q[6] * e[0] + hc * r[0] + re[0],
                q[6] * e[1] + hc * r[1] + re[1],
                q[6] * e[2] + hc * r[2] + re[2],
                q[6] * hc - (r[0] * e[0] + r[1] * e[1] + r[2] * e[2]),
            ];
            let k = (#three - (n[0] * n[0] + n[1] * n[1] + n[2] * n[2] + n[3] * n[3])) * #half;
            [
                q[0] + p[0],
                q[1] + p[1],
                q[2] + p[2],
                k * n[0],
                k * n[1],
                k * n[2],
                k * n[3],
                #(q[#joints_q] + v[#joints_v] * dt,)*
            ]
        }

        /// The rates that move `q0` to `q1` in unit time, `integrate(q0, difference(q0, q1),
        /// 1) == q1`: the base's by the logarithm of `q0^-1 q1` on SE(3) (Pinocchio's
        /// `difference`), turning the shorter way; the joints' `q1 - q0`.
        pub fn difference(q0: &[#ty; NQ], q1: &[#ty; NQ]) -> [#ty; NV] {
            let (a, b) = ([q0[3], q0[4], q0[5]], [q1[3], q1[4], q1[5]]);
            let ab = cross(a, b);
            let rw = q0[6] * q1[6] + a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
            let rv = [
                q0[6] * b[0] - q1[6] * a[0] - ab[0],
                q0[6] * b[1] - q1[6] * a[1] - ab[1],
                q0[6] * b[2] - q1[6] * a[2] - ab[2],
            ];
            let flip = if rw < 0.0 { -#one } else { #one };
            let (rw, rv) = (flip * rw, [flip * rv[0], flip * rv[1], flip * rv[2]]);
            let s2 = rv[0] * rv[0] + rv[1] * rv[1] + rv[2] * rv[2];
            // The rotation vector is k rv (theta = 2 atan2(s, rw), k = theta / s); V^-1 is
            // I - 1/2 [w]x + d [w]x^2.
            let (k, d) = if s2 < #small_s * rw * rw {
                let x2 = s2 / (rw * rw);
                let k = #two / rw * (#atan_ratio);
                let theta2 = k * k * s2;
                (k, #cot_term)
            } else {
                let s = #sqrt_s2;
                let theta = #two * #atan;
                (theta / s, (#one - theta * rw / (#two * s)) / (theta * theta))
            };
            let w = [k * rv[0], k * rv[1], k * rv[2]];
            let dp = [q1[0] - q0[0], q1[1] - q0[1], q1[2] - q0[2]];
            let p = rotate([-a[0], -a[1], -a[2]], q0[6], dp);
            let wp = cross(w, p);
            let wwp = cross(w, wp);
            [
                p[0] - #half * wp[0] + d * wwp[0],
                p[1] - #half * wp[1] + d * wwp[1],
                p[2] - #half * wp[2] + d * wwp[2],
                w[0],
                w[1],
                w[2],
                #(q1[#joints_q] - q0[#joints_q],)*
            ]
        }

        /// `a x b`.
        fn cross(a: [#ty; 3], b: [#ty; 3]) -> [#ty; 3] {
            [
                a[1] * b[2] - a[2] * b[1],
                a[2] * b[0] - a[0] * b[2],
                a[0] * b[1] - a[1] * b[0],
            ]
        }

        /// `u` turned by the unit quaternion `(r, w)`: `u + w t + r x t`, `t = 2 r x u`.
        fn rotate(r: [#ty; 3], w: #ty, u: [#ty; 3]) -> [#ty; 3] {
            let ru = cross(r, u);
            let t = [#two * ru[0], #two * ru[1], #two * ru[2]];
            let rt = cross(r, t);
            [
                u[0] + w * t[0] + rt[0],
                u[1] + w * t[1] + rt[1],
                u[2] + w * t[2] + rt[2],
            ]
        }
    }
}
