//! What the emitted code computes in and calls: its float type and its math functions'
//! source. A leaf of `generate`, so that the contract (`trace`) can name them.

/// The floating-point type of the emitted code.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Float {
    F64,
    F32,
}

/// Where `sin`, `cos` and `sqrt` come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Math {
    /// The `libm` crate: works in `#![no_std]`.
    #[default]
    Libm,
    /// The standard library's inherent float methods.
    Std,
}
