//! Generates ur5 and panda_arm (fixed base) and Solo-12 and Talos (floating base) with
//! dyngen, f64, the functions Pinocchio has; compiles `pinocchio.cpp` against the peers'
//! header-only Pinocchio 4.1 (`PINOCCHIO_PREFIX`: the `cmeel.prefix` of the peers' venv,
//! found under `/tmp/peers-venv` when unset) with `-O3 -march=native -DNDEBUG`.

use dyngen::generate::{Functions, ScalarType};
use std::path::PathBuf;

const FIXED: [&str; 6] = [
    "mass_matrix",
    "gravity",
    "inverse_dynamics",
    "forward_dynamics",
    "coriolis_matrix",
    "coriolis_vector",
];

fn prefix() -> PathBuf {
    if let Some(p) = std::env::var_os("PINOCCHIO_PREFIX") {
        return p.into();
    }
    let lib = PathBuf::from("/tmp/peers-venv/lib");
    let found = std::fs::read_dir(&lib).ok().and_then(|dirs| {
        dirs.flatten()
            .map(|d| d.path().join("site-packages/cmeel.prefix"))
            .find(|p| p.join("include/pinocchio").is_dir())
    });
    found.unwrap_or_else(|| {
        panic!(
            "no Pinocchio headers under {}: set PINOCCHIO_PREFIX to the peers' venv's cmeel.prefix",
            lib.display()
        )
    })
}

fn main() -> Result<(), dyngen::build::BuildError> {
    let only = |extra: &[&str]| {
        let all = FIXED.iter().chain(extra).map(|s| s.to_string());
        Functions::Only(all.collect())
    };
    for robot in ["ur5", "panda_arm"] {
        dyngen::build::Builder::new()
            .robot(format!("../../../examples/robots/{robot}.urdf"))
            .scalar(ScalarType::F64)
            .functions(only(&[]))
            .generate()?;
    }
    let erd = "../../../tests/fixtures/example-robot-data";
    for (module, urdf) in [
        ("solo12_floating", "solo_description/robots/solo12.urdf"),
        ("talos_floating", "talos_data/robots/talos_reduced.urdf"),
    ] {
        dyngen::build::Builder::new()
            .robot(format!("{erd}/{urdf}"))
            .module(module)
            .floating_base()
            .scalar(ScalarType::F64)
            .functions(only(&["centroidal_momentum_matrix"]))
            .generate()?;
    }
    let p = prefix();
    println!("cargo:rerun-if-changed=pinocchio.cpp");
    println!("cargo:rerun-if-env-changed=PINOCCHIO_PREFIX");
    cc::Build::new()
        .cpp(true)
        .file("pinocchio.cpp")
        .std("c++17")
        .opt_level(3)
        .flag("-march=native")
        .define("NDEBUG", None)
        // The definitions Pinocchio's CMake target exports (as the peers' build.sh passes).
        .define("BOOST_MPL_LIMIT_LIST_SIZE", "30")
        .define("BOOST_MPL_LIMIT_VECTOR_SIZE", "30")
        .define("BOOST_MPL_CFG_NO_PREPROCESSED_HEADERS", None)
        .define("BOOST_FUSION_INVOKE_MAX_ARITY", "12")
        .flag("-isystem")
        .flag(p.join("include/eigen3").to_str().expect("a UTF-8 path"))
        .flag("-isystem")
        .flag(p.join("include").to_str().expect("a UTF-8 path"))
        .warnings(false)
        .compile("pinocchio_shim");
    Ok(())
}
