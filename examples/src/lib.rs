//! The bundled robots: paths of the descriptions in `examples/robots/`.

use std::path::PathBuf;

/// The directory holding the bundled robot descriptions.
pub fn robots_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("robots")
}

/// Every bundled description file (`.toml` and `.urdf`), sorted by name.
pub fn bundled_robots() -> Vec<PathBuf> {
    let mut paths: Vec<PathBuf> = std::fs::read_dir(robots_dir())
        .map(|dir| {
            dir.filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| {
                    matches!(
                        p.extension().and_then(|e| e.to_str()),
                        Some("toml" | "urdf")
                    )
                })
                .collect()
        })
        .unwrap_or_default();
    paths.sort();
    paths
}
