//! The body of the fuzz targets (dyngen/fuzz) and of the stable, proptest-driven fuzz test:
//! one input through everything a user's build would run on it, robot or parallel mechanism.

use crate::generate::{self, Options, ScalarType};
use crate::system::System;
use std::path::Path;

/// Most legs of a fuzzed mechanism that is also generated (bigger ones are only loaded and
/// checked, to keep each case fast).
const GENERATED_LEGS: usize = 3;

/// Loads `data` as a description named `name` (its extension picks the format) and, when it
/// is valid, generates its code and renders its diagnostics. Panics only on a broken
/// invariant: a valid description whose generation fails.
pub fn run(name: &str, data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let loaded = match crate::load_str(Path::new(name), text) {
        Ok(loaded) => loaded,
        Err(e) => {
            let _ = e.to_string();
            return;
        }
    };
    let _ = loaded.warnings.to_string();
    let options = match &loaded.system {
        System::Mechanism(m) if m.legs.len() > GENERATED_LEGS => return,
        System::Mechanism(_) => Options::default(),
        System::Robot(_) => Options {
            scalar: ScalarType::Both,
            ..Options::default()
        }
        .lanes(3),
    };
    let code = generate::generate(&loaded.system, &options);
    assert!(
        code.is_ok(),
        "a valid description failed to generate: {code:?}"
    );
}
