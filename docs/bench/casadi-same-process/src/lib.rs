//! dyngen's generated modules and CasADi's generated functions for the same robots, side by
//! side in one crate, so one process times both (`benches/versus.rs` by criterion,
//! `benches/interleaved.rs` alternating the two), and the random states both benches use.
#![allow(clippy::all)]

include!(concat!(env!("OUT_DIR"), "/ur5.rs"));
include!(concat!(env!("OUT_DIR"), "/panda_arm.rs"));

/// CasADi's generated functions: `f(arg, res, iw, w, mem)` with one pointer per input and
/// output, and work arrays sized by `f_work`.
pub mod casadi {
    type Fun =
        unsafe extern "C" fn(*const *const f64, *const *mut f64, *mut i64, *mut f64, i32) -> i32;
    type Work = unsafe extern "C" fn(*mut i64, *mut i64, *mut i64, *mut i64) -> i32;

    /// One generated function with its work arrays, allocated once.
    pub struct Function {
        f: Fun,
        iw: Vec<i64>,
        w: Vec<f64>,
    }

    impl Function {
        fn new(f: Fun, work: Work) -> Self {
            let (mut arg, mut res, mut iw, mut w) = (0, 0, 0, 0);
            // SAFETY: the work query only writes the four sizes.
            unsafe { work(&mut arg, &mut res, &mut iw, &mut w) };
            assert!(
                arg <= 3 && res == 1,
                "CasADi function with {arg} inputs, {res} outputs"
            );
            Function {
                f,
                iw: vec![0; iw as usize],
                w: vec![0.0; w as usize],
            }
        }

        /// Evaluates with `inputs` (each of the function's input size) into `out`.
        #[inline(always)]
        pub fn call(&mut self, inputs: &[&[f64]], out: &mut [f64]) {
            let arg: [*const f64; 3] =
                std::array::from_fn(|k| inputs.get(k).map_or(std::ptr::null(), |x| x.as_ptr()));
            let res = [out.as_mut_ptr()];
            // SAFETY: inputs and output have the sizes of the robot the function was
            // generated for (the bench passes DOF-long slices and a DOF or DOF^2 output),
            // and the work arrays the sizes the function asked for.
            let status = unsafe {
                (self.f)(
                    arg.as_ptr(),
                    res.as_ptr(),
                    self.iw.as_mut_ptr(),
                    self.w.as_mut_ptr(),
                    0,
                )
            };
            debug_assert_eq!(status, 0);
        }
    }

    /// Pinocchio's algorithms as CasADi generated them.
    pub struct Robot {
        pub rnea: Function,
        pub crba: Function,
        pub aba: Function,
        pub gravity: Function,
        pub coriolis: Function,
    }

    /// A module per robot whose `robot()` links its five functions.
    macro_rules! robots {
        ($($robot:ident),*) => {
            $(
                pub mod $robot {
                    use super::{Fun, Function, Robot, Work};
                    unsafe extern "C" {
                        #[link_name = concat!(stringify!($robot), "_rnea")] fn rnea(a: *const *const f64, r: *const *mut f64, iw: *mut i64, w: *mut f64, m: i32) -> i32;
                        #[link_name = concat!(stringify!($robot), "_rnea_work")] fn rnea_work(a: *mut i64, r: *mut i64, iw: *mut i64, w: *mut i64) -> i32;
                        #[link_name = concat!(stringify!($robot), "_crba")] fn crba(a: *const *const f64, r: *const *mut f64, iw: *mut i64, w: *mut f64, m: i32) -> i32;
                        #[link_name = concat!(stringify!($robot), "_crba_work")] fn crba_work(a: *mut i64, r: *mut i64, iw: *mut i64, w: *mut i64) -> i32;
                        #[link_name = concat!(stringify!($robot), "_aba")] fn aba(a: *const *const f64, r: *const *mut f64, iw: *mut i64, w: *mut f64, m: i32) -> i32;
                        #[link_name = concat!(stringify!($robot), "_aba_work")] fn aba_work(a: *mut i64, r: *mut i64, iw: *mut i64, w: *mut i64) -> i32;
                        #[link_name = concat!(stringify!($robot), "_gravity")] fn gravity(a: *const *const f64, r: *const *mut f64, iw: *mut i64, w: *mut f64, m: i32) -> i32;
                        #[link_name = concat!(stringify!($robot), "_gravity_work")] fn gravity_work(a: *mut i64, r: *mut i64, iw: *mut i64, w: *mut i64) -> i32;
                        #[link_name = concat!(stringify!($robot), "_coriolis")] fn coriolis(a: *const *const f64, r: *const *mut f64, iw: *mut i64, w: *mut f64, m: i32) -> i32;
                        #[link_name = concat!(stringify!($robot), "_coriolis_work")] fn coriolis_work(a: *mut i64, r: *mut i64, iw: *mut i64, w: *mut i64) -> i32;
                    }
                    pub fn robot() -> Robot {
                        Robot {
                            rnea: Function::new(rnea as Fun, rnea_work as Work),
                            crba: Function::new(crba as Fun, crba_work as Work),
                            aba: Function::new(aba as Fun, aba_work as Work),
                            gravity: Function::new(gravity as Fun, gravity_work as Work),
                            coriolis: Function::new(coriolis as Fun, coriolis_work as Work),
                        }
                    }
                }
            )*
        };
    }
    robots!(ur5, panda_arm);
}

/// A xorshift generator: the same states in every run.
pub struct Rng(pub u64);

impl Rng {
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        let s = &mut self.0;
        *s ^= *s << 13;
        *s ^= *s >> 7;
        *s ^= *s << 17;
        lo + (hi - lo) * ((*s >> 11) as f64 / (1u64 << 53) as f64)
    }
}

/// One random state: q ~ U(-1, 1), qd ~ U(-2, 2), qdd ~ U(-5, 5), tau ~ U(-10, 10).
pub struct State<const N: usize> {
    pub q: [f64; N],
    pub qd: [f64; N],
    pub qdd: [f64; N],
    pub tau: [f64; N],
}

/// The 1000 states both benches time.
pub fn states<const N: usize>() -> Vec<State<N>> {
    let mut r = Rng(20261224);
    (0..1000)
        .map(|_| State {
            q: std::array::from_fn(|_| r.uniform(-1.0, 1.0)),
            qd: std::array::from_fn(|_| r.uniform(-2.0, 2.0)),
            qdd: std::array::from_fn(|_| r.uniform(-5.0, 5.0)),
            tau: std::array::from_fn(|_| r.uniform(-10.0, 10.0)),
        })
        .collect()
}

/// Panics unless `a` and `b` agree to 1e-9 of `a`'s scale.
pub fn close(a: &[f64], b: &[f64], what: &str) {
    let scale = a.iter().fold(1.0f64, |m, x| m.max(x.abs()));
    for (x, y) in a.iter().zip(b) {
        assert!(
            (x - y).abs() <= 1e-9 * scale,
            "{what}: dyngen {a:?} casadi {b:?}"
        );
    }
}

/// Checks that dyngen's module `$robot` and CasADi's functions `$cg` compute the same numbers
/// on the first 50 `$states`: M, G, C qd, and inverse and forward dynamics at rest (dyngen's
/// include the URDF's joint damping, which Pinocchio's do not).
#[macro_export]
macro_rules! check_equal {
    ($robot:ident, $cg:expr, $states:expr) => {{
        const N: usize = $robot::DOF;
        let (mut v, mut m) = ([0.0; N], [0.0; N * N]);
        let zero = [0.0; N];
        for s in $states.iter().take(50) {
            $cg.crba.call(&[&s.q], &mut m);
            $crate::close(&$robot::mass_matrix(&s.q).concat(), &m, "mass matrix");
            $cg.gravity.call(&[&s.q], &mut v);
            $crate::close(&$robot::gravity(&s.q), &v, "gravity");
            $cg.rnea.call(&[&s.q, &zero, &s.qdd], &mut v);
            $crate::close(
                &$robot::inverse_dynamics(&s.q, &zero, &s.qdd),
                &v,
                "inverse dynamics",
            );
            $cg.aba.call(&[&s.q, &zero, &s.tau], &mut v);
            $crate::close(
                &$robot::forward_dynamics(&s.q, &zero, &s.tau),
                &v,
                "forward dynamics",
            );
            $cg.coriolis.call(&[&s.q, &s.qd], &mut m);
            let cv: Vec<f64> = (0..N)
                .map(|i| (0..N).map(|j| m[j * N + i] * s.qd[j]).sum())
                .collect();
            let c = $robot::coriolis_matrix(&s.q, &s.qd);
            let dv: Vec<f64> = (0..N)
                .map(|i| (0..N).map(|j| c[i][j] * s.qd[j]).sum())
                .collect();
            $crate::close(&dv, &cv, "C qd");
        }
    }};
}
