//! The body of the fuzz targets (dyngen/fuzz) and of the stable, proptest-driven fuzz test:
//! one input through everything a user's build would run on it.

use crate::generate::{self, Options, ScalarType};
use std::path::Path;

/// Parses `data` as a description named `name` (its extension picks the format), validates
/// it and, when it is valid, generates its code and renders its diagnostics. Panics only on
/// a broken invariant: a valid robot whose generation fails.
pub fn run(name: &str, data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    match crate::load_str(Path::new(name), text) {
        Ok(loaded) => {
            let _ = loaded.warnings.to_string();
            let options = Options {
                scalar: ScalarType::Both,
                ..Options::default()
            };
            let code = generate::generate(&loaded.robot, name, &options);
            assert!(code.is_ok(), "a valid robot failed to generate: {code:?}");
        }
        Err(e) => {
            let _ = e.to_string();
        }
    }
}
