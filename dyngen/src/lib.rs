//! dyngen: rigid-body dynamics of a described robot or parallel mechanism, as
//! straight-line, allocation-free, `no_std` Rust.
//!
//! Describe the robot once (TOML or URDF), then generate its dynamics from a build script:
//!
//! ```no_run
//! // build.rs
//! fn main() -> Result<(), dyngen::build::BuildError> {
//!     dyngen::build::compile("robots/arm.toml")?; // writes $OUT_DIR/<robot name>.rs
//!     Ok(())
//! }
//! ```
//!
//! and include it in the crate (which depends on `libm`):
//!
//! ```ignore
//! include!(concat!(env!("OUT_DIR"), "/arm.rs"));
//! // arm::mass_matrix(&q), arm::inverse_dynamics(&q, &qd, &qdd), arm::forward_dynamics(&q, &qd, &tau), ...
//! ```
//!
//! The same module comes from the `robot!` macro of `dyngen-macros`, or as text:
//!
//! ```
//! let loaded = dyngen::load_path("../examples/robots/planar_2r.toml".as_ref())?;
//! let module = dyngen::generate::generate(&loaded.system, &Default::default())?;
//! assert!(module.code.contains("pub fn inverse_dynamics("));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! The pipeline: [`load`] reads and validates a description into a [`System`] (a serial
//! [`Robot`] or a parallel [`parallel::Mechanism`]); [`generate`] traces each function of
//! the kind's contract into an expression graph and emits it; [`build`] writes files for
//! cargo. [`reference`](mod@reference) computes the same dynamics plainly, as the yardstick, and
//! [`analysis`] and [`trajectory`] hold the papers' studies. See `docs/ARCHITECTURE.md`.

#[cfg(feature = "analysis")]
pub mod analysis;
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

pub use load::{LoadError, Loaded, load_path, load_str};
pub use model::Robot;
pub use system::System;
