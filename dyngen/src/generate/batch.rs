//! The `batch` submodule (`Options::lanes`): every function over `LANES` states per call,
//! structure of arrays with the lane innermost, for users who evaluate millions of states.
//!
//! Each function is one loop over the lanes around the single-state body (`emit::
//! batch_function`); with the lane innermost, each operation of the body is the same
//! operation on `LANES` adjacent numbers, which LLVM turns into vector instructions without
//! intrinsics. What the loops share lives here: the angle range check and the gather and
//! scatter of the fallback through the single-state functions.
//! Each entry of a result is its own lane array, moved into the result at the end, so
//! the result is neither zeroed first nor copied out (a 3 KB mass matrix spent a quarter
//! of its time in `memset` and `memcpy` when the loop wrote one array in place).

use super::emit::{BatchHelpers, Float, float_type, literal};
use super::trig::{BOUND_F32, BOUND_F64};
use proc_macro2::{Literal, TokenStream};
use quote::quote;

/// The `batch` module around its `functions`.
pub fn module(lanes: usize, functions: TokenStream) -> TokenStream {
    let n = Literal::usize_unsuffixed(lanes);
    let doc = format!(
        " The functions over {lanes} states per call, structure of arrays with the lane \
         innermost (`q[joint][lane]`), `no_std` and without intrinsics: each loops over the \
         lanes around the single-state body, which LLVM vectorises. A batch with an angle \
         beyond the sine polynomial's range is computed state by state instead."
    );
    quote! {
        #[doc = #doc]
        #[allow(clippy::needless_range_loop)]
        pub mod batch {
            use super::*;
            /// States per call.
            pub const LANES: usize = #n;
            #functions
        }
    }
}

/// The private helpers the batch functions call, those `needs` names.
pub fn helpers(needs: BatchHelpers, float: Float) -> TokenStream {
    let ty = float_type(float);
    let bound = match float {
        Float::F64 => literal(float, BOUND_F64),
        Float::F32 => literal(float, f64::from(BOUND_F32)),
    };
    let mut items = TokenStream::new();
    if needs.inside {
        items.extend(quote! {
            /// True when every lane of `angle` is within the sine polynomial's range.
            fn inside(angle: &[#ty; LANES]) -> bool {
                angle
                    .iter()
                    .fold(true, |all, a| all & (-#bound..=#bound).contains(a))
            }
        });
    }
    if needs.lane {
        items.extend(quote! {
            /// State `l` of a lane array.
            fn lane<const N: usize>(x: &[[#ty; LANES]; N], l: usize) -> [#ty; N] {
                core::array::from_fn(|i| x[i][l])
            }
        });
    }
    let zero = literal(float, 0.0);
    // Out of line and cold, so the lane loop's function holds no borrow of its result and
    // builds it in place.
    if needs.each_vector {
        items.extend(quote! {
            /// The batch state by state: `by_state(l)` is lane `l`'s vector.
            #[cold]
            #[inline(never)]
            fn each_vector<const N: usize>(
                by_state: impl Fn(usize) -> [#ty; N],
            ) -> [[#ty; LANES]; N] {
                let mut out = [[#zero; LANES]; N];
                for l in 0..LANES {
                    for (o, v) in out.iter_mut().zip(by_state(l)) {
                        o[l] = v;
                    }
                }
                out
            }
        });
    }
    if needs.each_matrix {
        items.extend(quote! {
            /// The batch state by state: `by_state(l)` is lane `l`'s matrix.
            #[cold]
            #[inline(never)]
            fn each_matrix<const R: usize, const C: usize>(
                by_state: impl Fn(usize) -> [[#ty; C]; R],
            ) -> [[[#ty; LANES]; C]; R] {
                let mut out = [[[#zero; LANES]; C]; R];
                for l in 0..LANES {
                    for (o, m) in out.iter_mut().zip(by_state(l)) {
                        for (o, m) in o.iter_mut().zip(m) {
                            o[l] = m;
                        }
                    }
                }
                out
            }
        });
    }
    items
}
