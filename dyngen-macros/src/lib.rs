//! The `robot!` proc macro (work in progress: see issue "Proc macro `robot!`"). The crate is a
//! thin layer: every piece of logic lives in the `dyngen` library.
