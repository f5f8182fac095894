//! dyngen: rigid-body dynamics of a described robot or parallel mechanism, as
//! straight-line, allocation-free, `no_std` Rust.
//!
//! # Describe the robot once
//!
//! In TOML (or an existing URDF): links with mass, centre of mass and inertia about it, joints
//! with their placement and axis. Loading validates it; every error says where (file, line,
//! column), what is wrong and how to fix it.
//!
//! ```
//! let arm = r#"
//!     [robot]
//!     name = "arm"
//!     [[link]]
//!     name = "base"
//!     [[link]]
//!     name = "upper"
//!     mass = 2.0
//!     com = [0.25, 0, 0]
//!     inertia = { ixx = 0.001, iyy = 0.04, izz = 0.04 }
//!     [[joint]]
//!     name = "shoulder"
//!     type = "revolute"
//!     parent = "base"
//!     child = "upper"
//!     axis = [0, 1, 0]
//! "#;
//! let loaded = dyngen::load_str("arm.toml".as_ref(), arm)?;
//! assert_eq!(loaded.system.dof(), 1);
//!
//! let bad = arm.replace("mass = 2.0", "mass = -2.0");
//! let error = dyngen::load_str("arm.toml".as_ref(), &bad).unwrap_err().to_string();
//! assert!(error.contains("arm.toml:8:12: error: negative mass -2 kg"), "{error}");
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! # Generate its dynamics
//!
//! From a build script, which writes `$OUT_DIR/<robot name>.rs` (add dyngen to
//! `[build-dependencies]` with `default-features = false`, and `libm` to `[dependencies]`):
//!
//! ```no_run
//! // build.rs
//! fn main() -> Result<(), dyngen::build::BuildError> {
//!     dyngen::build::compile("robots/arm.toml")?;
//!     Ok(())
//! }
//! ```
//!
//! then include the module in the crate (`#![no_std]` is fine):
//!
//! ```ignore
//! include!(concat!(env!("OUT_DIR"), "/arm.rs")); // or dyngen_macros::include_robot!("arm");
//! let m = arm::mass_matrix(&q);                  // [[f64; DOF]; DOF]
//! let tau = arm::inverse_dynamics(&q, &qd, &qdd); // [f64; DOF]
//! let qdd = arm::forward_dynamics(&q, &qd, &tau);
//! ```
//!
//! The same module comes from `dyngen_macros::robot!("robots/arm.toml")` inside the crate,
//! from `dyngen generate` on the command line, or as text here, with options (`f32`, run-time
//! parameters, a `batch` module over many states, which functions):
//!
//! ```
//! # let arm = "[robot]\nname = \"arm\"\n[[link]]\nname = \"base\"\n[[link]]\nname = \"upper\"\n\
//! #     mass = 2.0\ncom = [0.25, 0, 0]\ninertia = { ixx = 0.001, iyy = 0.04, izz = 0.04 }\n\
//! #     [[joint]]\nname = \"shoulder\"\ntype = \"revolute\"\nparent = \"base\"\n\
//! #     child = \"upper\"\naxis = [0, 1, 0]\n";
//! # let loaded = dyngen::load_str("arm.toml".as_ref(), arm)?;
//! use dyngen::generate::{Options, ScalarType, generate};
//! let options = Options {
//!     scalar: ScalarType::Both,
//!     ..Options::default()
//! }
//! .runtime_parameters();
//! let module = generate(&loaded.system, &options)?;
//! assert!(module.code.contains("pub fn inverse_dynamics("));
//! assert!(module.code.contains("pub mod f32 {"));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! # Check it against the reference
//!
//! [`reference`](mod@reference) computes the same quantities plainly (nalgebra, recursive
//! Newton-Euler and composite rigid bodies), the yardstick the tests hold the generated code to:
//!
//! ```
//! # let arm = "[robot]\nname = \"arm\"\n[[link]]\nname = \"base\"\n[[link]]\nname = \"upper\"\n\
//! #     mass = 2.0\ncom = [0.25, 0, 0]\ninertia = { ixx = 0.001, iyy = 0.04, izz = 0.04 }\n\
//! #     [[joint]]\nname = \"shoulder\"\ntype = \"revolute\"\nparent = \"base\"\n\
//! #     child = \"upper\"\naxis = [0, 1, 0]\n";
//! # let loaded = dyngen::load_str("arm.toml".as_ref(), arm)?;
//! let robot = loaded.system.robot().expect("a serial robot");
//! let m = dyngen::reference::mass_matrix(robot, &[0.3]);
//! // A rod about its end: I_yy + m c^2.
//! assert!((m[(0, 0)] - (0.04 + 2.0 * 0.25 * 0.25)).abs() < 1e-12);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! The pipeline: [`load`] reads and validates a description into a [`System`] (a serial
//! [`Robot`] or a parallel [`parallel::Mechanism`]); [`generate`] traces each function of
//! the kind's contract into an expression graph and emits it; [`build`] writes files for
//! cargo. [`analysis`], [`trajectory`] and [`identify`] hold the papers' studies and
//! identification; `batches` (feature `rayon`) runs a generated batch function over a list
//! of states on every core. The README walks through the command-line tool; `docs/ARCHITECTURE.md`
//! maps the code.

#[cfg(feature = "analysis")]
pub mod analysis;
#[cfg(feature = "rayon")]
pub mod batches;
pub mod build;
pub mod describe;
pub mod diag;
pub mod generate;
#[cfg(feature = "analysis")]
pub mod identify;
pub mod load;
pub mod model;
pub mod parallel;
#[cfg(feature = "reference")]
pub mod reference;
pub mod system;
#[cfg(feature = "analysis")]
pub mod trajectory;

#[doc(hidden)]
pub mod algo;
#[cfg(feature = "cli")]
#[doc(hidden)]
pub mod cli;
#[doc(hidden)]
pub mod expand;
#[cfg(feature = "testing")]
#[doc(hidden)]
pub mod fuzzing;
pub(crate) mod geom;
pub(crate) mod ident;
#[doc(hidden)]
pub mod limits;
#[cfg(feature = "testing")]
#[doc(hidden)]
pub mod random;
#[doc(hidden)]
pub mod sym;
pub(crate) mod validate;

pub use load::{
    LoadError, LoadOptions, Loaded, load_path, load_path_with, load_str, load_str_with,
};
pub use model::Robot;
pub use system::System;
