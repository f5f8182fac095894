//! dyngen's generated modules and Pinocchio's algorithms for the same robots in one crate, so
//! one process times both (`benches/interleaved.rs`), with the random states it uses.
#![allow(clippy::all)]

include!(concat!(env!("OUT_DIR"), "/ur5.rs"));
include!(concat!(env!("OUT_DIR"), "/panda_arm.rs"));
include!(concat!(env!("OUT_DIR"), "/solo12_floating.rs"));
include!(concat!(env!("OUT_DIR"), "/talos_floating.rs"));

/// Pinocchio (`pinocchio.cpp`): a model and its `Data`, one call per algorithm.
pub mod pinocchio {
    use std::ffi::{CString, c_void};
    use std::ptr::null_mut;

    unsafe extern "C" {
        fn pin_load(path: *const i8, nq: *mut i32, nv: *mut i32) -> *mut c_void;
        fn pin_free(robot: *mut c_void);
        fn pin_crba(r: *mut c_void, q: *const f64, world: i32, out: *mut f64);
        fn pin_rnea(r: *mut c_void, q: *const f64, v: *const f64, a: *const f64, out: *mut f64);
        fn pin_aba(
            r: *mut c_void,
            q: *const f64,
            v: *const f64,
            t: *const f64,
            world: i32,
            out: *mut f64,
        );
        fn pin_gravity(r: *mut c_void, q: *const f64, out: *mut f64);
        fn pin_coriolis(r: *mut c_void, q: *const f64, v: *const f64, out: *mut f64);
        fn pin_nle(r: *mut c_void, q: *const f64, v: *const f64, out: *mut f64);
        fn pin_ccrba(r: *mut c_void, q: *const f64, v: *const f64, out: *mut f64);
    }

    /// Which frame convention `crba` and `aba` run in (Pinocchio's `Convention`).
    #[derive(Clone, Copy)]
    pub enum Convention {
        Local,
        World,
    }

    /// One robot: its model and `Data`, owned on the C++ side.
    pub struct Robot {
        ptr: *mut c_void,
        pub nq: usize,
        pub nv: usize,
    }

    /// `Some(out)` for a copy of the result, `None` to leave it in Pinocchio's `Data`.
    fn out(o: Option<&mut [f64]>) -> *mut f64 {
        o.map_or(null_mut(), |o| o.as_mut_ptr())
    }

    impl Robot {
        /// The model of `models/NAME.model`.
        pub fn load(name: &str) -> Robot {
            let path = format!("{}/models/{name}.model", env!("CARGO_MANIFEST_DIR"));
            let c = CString::new(path.clone()).expect("no NUL in the path");
            let (mut nq, mut nv) = (0, 0);
            // SAFETY: a NUL-terminated path and two integers to write.
            let ptr = unsafe { pin_load(c.as_ptr(), &mut nq, &mut nv) };
            assert!(!ptr.is_null(), "Pinocchio could not load {path}");
            Robot {
                ptr,
                nq: nq as usize,
                nv: nv as usize,
            }
        }

        fn check(&self, q: &[f64], v: &[&[f64]], o: &Option<&mut [f64]>, len: usize) {
            assert_eq!(q.len(), self.nq);
            assert!(v.iter().all(|v| v.len() == self.nv));
            assert!(o.as_ref().is_none_or(|o| o.len() == len));
        }

        // SAFETY (all calls below): `check` holds each input to the model's nq or nv and
        // `out` to the result's size, and `ptr` is a live robot.
        #[inline(always)]
        pub fn crba(&mut self, q: &[f64], c: Convention, o: Option<&mut [f64]>) {
            self.check(q, &[], &o, self.nv * self.nv);
            unsafe {
                pin_crba(
                    self.ptr,
                    q.as_ptr(),
                    matches!(c, Convention::World) as i32,
                    out(o),
                )
            }
        }

        #[inline(always)]
        pub fn rnea(&mut self, q: &[f64], v: &[f64], a: &[f64], o: Option<&mut [f64]>) {
            self.check(q, &[v, a], &o, self.nv);
            unsafe { pin_rnea(self.ptr, q.as_ptr(), v.as_ptr(), a.as_ptr(), out(o)) }
        }

        #[inline(always)]
        pub fn aba(
            &mut self,
            q: &[f64],
            v: &[f64],
            t: &[f64],
            c: Convention,
            o: Option<&mut [f64]>,
        ) {
            self.check(q, &[v, t], &o, self.nv);
            let world = matches!(c, Convention::World) as i32;
            unsafe { pin_aba(self.ptr, q.as_ptr(), v.as_ptr(), t.as_ptr(), world, out(o)) }
        }

        #[inline(always)]
        pub fn gravity(&mut self, q: &[f64], o: Option<&mut [f64]>) {
            self.check(q, &[], &o, self.nv);
            unsafe { pin_gravity(self.ptr, q.as_ptr(), out(o)) }
        }

        #[inline(always)]
        pub fn coriolis(&mut self, q: &[f64], v: &[f64], o: Option<&mut [f64]>) {
            self.check(q, &[v], &o, self.nv * self.nv);
            unsafe { pin_coriolis(self.ptr, q.as_ptr(), v.as_ptr(), out(o)) }
        }

        #[inline(always)]
        pub fn nle(&mut self, q: &[f64], v: &[f64], o: Option<&mut [f64]>) {
            self.check(q, &[v], &o, self.nv);
            unsafe { pin_nle(self.ptr, q.as_ptr(), v.as_ptr(), out(o)) }
        }

        #[inline(always)]
        pub fn ccrba(&mut self, q: &[f64], v: &[f64], o: Option<&mut [f64]>) {
            self.check(q, &[v], &o, 6 * self.nv);
            unsafe { pin_ccrba(self.ptr, q.as_ptr(), v.as_ptr(), out(o)) }
        }
    }

    impl Drop for Robot {
        fn drop(&mut self) {
            // SAFETY: `ptr` came from `pin_load` and is freed once.
            unsafe { pin_free(self.ptr) }
        }
    }
}

/// One random state: configuration, rates, accelerations and torques.
pub struct State<const NQ: usize, const NV: usize> {
    pub q: [f64; NQ],
    pub v: [f64; NV],
    pub a: [f64; NV],
    pub tau: [f64; NV],
}

/// 1000 states from a fixed seed: coordinates, rates and accelerations in [-1, 1], torques in
/// [-3, 3]; with `floating`, `q[3..7]` a unit quaternion.
pub fn states<const NQ: usize, const NV: usize>(floating: bool) -> Vec<State<NQ, NV>> {
    let mut s = 0x2545_f491_4f6c_dd1d_u64;
    let mut next = move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    (0..1000)
        .map(|_| {
            let mut q: [f64; NQ] = std::array::from_fn(|_| next());
            if floating {
                let n = q[3..7].iter().map(|x| x * x).sum::<f64>().sqrt();
                q[3..7].iter_mut().for_each(|x| *x /= n);
            }
            State {
                q,
                v: std::array::from_fn(|_| next()),
                a: std::array::from_fn(|_| next()),
                tau: std::array::from_fn(|_| 3.0 * next()),
            }
        })
        .collect()
}

/// Where each of dyngen's joints (`names`, in its coordinate order) sits among Pinocchio's
/// joints in `models/NAME.model` (its free-flyer left out): the two order a tree's branches
/// differently.
pub fn joint_order(model: &str, names: &[&str]) -> Vec<usize> {
    let path = format!("{}/models/{model}.model", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let pin: Vec<&str> = text
        .lines()
        .filter_map(|l| l.strip_prefix("joint "))
        .filter(|l| !l.split(' ').nth(1).is_some_and(|kind| kind == "FF"))
        .filter_map(|l| l.split(' ').next())
        .collect();
    assert_eq!(pin.len(), names.len(), "{model}: joint counts");
    let at = |n: &&str| pin.iter().position(|p| p == n);
    names
        .iter()
        .map(|n| at(n).unwrap_or_else(|| panic!("{model}: no joint {n}")))
        .collect()
}

/// Where each of dyngen's coordinates goes in Pinocchio's: the first `base` stay, joint `i`'s
/// goes where `order` puts it.
pub fn coordinates(order: &[usize], base: usize) -> Vec<usize> {
    (0..base).chain(order.iter().map(|p| base + p)).collect()
}

/// A row-major `rows x cols` matrix (a vector: one row) with its rows moved by `rows_to`
/// (kept where `None`) and its columns by `cols_to`.
pub fn permuted(m: &[f64], rows_to: Option<&[usize]>, cols_to: &[usize]) -> Vec<f64> {
    let cols = cols_to.len();
    let mut y = vec![0.0; m.len()];
    for (r, row) in m.chunks(cols).enumerate() {
        let r2 = rows_to.map_or(r, |to| to[r]);
        for (c, x) in row.iter().enumerate() {
            y[r2 * cols + cols_to[c]] = *x;
        }
    }
    y
}

/// Largest `|a - b| / max(1, |b|)` over the entries.
pub fn relative_error(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs() / y.abs().max(1.0))
        .fold(0.0, f64::max)
}
