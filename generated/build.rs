//! Generates every bundled robot (examples/robots) and parallel mechanism
//! (examples/mechanisms) in f64, with f32 in each module's `f32`
//! submodule, Solo-12 on a floating base (`solo12_floating`), and a `robots.rs` that
//! includes them all. Robots hold their whole contract;
//! mechanisms all of theirs but `inverse_dynamics_derivatives` (60k to 110k operations for
//! a 6-DOF platform, twice over in f64 and f32, which would double this crate's release
//! build: the tests compile and check that row on the host). With the `bench` feature,
//! every robot module also has its `batch` submodule, `trig.rs` exports the batch code's
//! `sincos_kernel` (for the batch benchmark), panda_arm and ur5 come again with run-time
//! parameters (for the regressor benchmark), and Talos on a floating base, `talos_floating`
//! (f64, for the floating benchmark).

use dyngen::generate::{Float, Functions, ScalarType};
use std::path::PathBuf;

/// States per batch call with the `bench` feature: 8 f64 lanes are two AVX2 or one
/// AVX-512 register per value.
const LANES: usize = 8;

/// Robots that the `bench` feature also generates with run-time parameters, as
/// `runtime_<name>` (for the regressor benchmark).
const RUNTIME: [&str; 2] = ["panda_arm", "ur5"];

fn main() -> Result<(), dyngen::build::BuildError> {
    let mut paths: Vec<PathBuf> = Vec::new();
    for dir in ["../examples/robots", "../examples/mechanisms"] {
        let dir = PathBuf::from(dir);
        println!("cargo:rerun-if-changed={}", dir.display());
        let entries = std::fs::read_dir(&dir).map_err(|e| dyngen::build::BuildError::Io {
            path: dir.clone(),
            message: e.to_string(),
        })?;
        paths.extend(entries.filter_map(|e| e.ok().map(|e| e.path())));
    }
    let mut paths: Vec<PathBuf> = paths
        .into_iter()
        .filter(|p| {
            matches!(
                p.extension().and_then(|e| e.to_str()),
                Some("toml" | "urdf")
            )
        })
        .collect();
    paths.sort();
    let bench = std::env::var_os("CARGO_FEATURE_BENCH").is_some();
    let mut files = Vec::new();
    for path in &paths {
        let builder = dyngen::build::Builder::new()
            .scalar(ScalarType::Both)
            .robot(path);
        let system = dyngen::load_path(path)?.system;
        let builder = match system.mechanism() {
            Some(_) => builder.functions(Functions::Only(
                system
                    .function_names()
                    .into_iter()
                    .filter(|f| *f != "inverse_dynamics_derivatives")
                    .map(str::to_owned)
                    .collect(),
            )),
            None if bench => builder.lanes(LANES),
            None => builder,
        };
        files.extend(builder.generate()?);
    }
    // A quadruped on a floating base (Solo-12 from example-robot-data), as `solo12_floating`.
    let solo =
        PathBuf::from("../tests/fixtures/example-robot-data/solo_description/robots/solo12.urdf");
    println!("cargo:rerun-if-changed={}", solo.display());
    files.extend(
        dyngen::build::Builder::new()
            .scalar(ScalarType::Both)
            .robot(&solo)
            .module("solo12_floating")
            .floating_base()
            .generate()?,
    );
    if bench {
        // A humanoid on a floating base (Talos, 32 joints, NV 38), for the floating benchmark;
        // without the cargo directives, so that the loader's 12 warnings (the `<mimic>`s on
        // its fixed gripper joints, ignored) do not fill every build's output.
        let talos = PathBuf::from(
            "../tests/fixtures/example-robot-data/talos_data/robots/talos_reduced.urdf",
        );
        println!("cargo:rerun-if-changed={}", talos.display());
        files.extend(
            dyngen::build::Builder::new()
                .cargo_directives(false)
                .robot(&talos)
                .module("talos_floating")
                .floating_base()
                .generate()?,
        );
        for name in RUNTIME {
            let path = PathBuf::from(format!("../examples/robots/{name}.urdf"));
            files.extend(
                dyngen::build::Builder::new()
                    .robot(&path)
                    .module(format!("runtime_{name}"))
                    .runtime_parameters()
                    .functions(Functions::Only(
                        ["inverse_dynamics", "base_inverse_dynamics", "mass_matrix"]
                            .map(str::to_owned)
                            .to_vec(),
                    ))
                    .generate()?,
            );
        }
    }
    let includes: String = files
        .iter()
        .map(|f| format!("include!({:?});\n", f.display().to_string()))
        .collect();
    let out = PathBuf::from(std::env::var("OUT_DIR").expect("cargo sets OUT_DIR"));
    if bench {
        let trig = dyngen::generate::trig::kernel(Float::F64, true).to_string();
        dyngen::build::write_if_changed(&out.join("trig.rs"), &trig)?;
    }
    dyngen::build::write_if_changed(&out.join("robots.rs"), &includes)
}
