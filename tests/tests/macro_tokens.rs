//! The macro's expansion is the build-script API's module: the same tokens, and compiled,
//! the same bits. `include_robot!` includes what this crate's build script wrote.

use dyngen::expand::{MacroInput, Source, expand};
use dyngen::generate::{Options, ScalarType};
use proc_macro2::TokenStream;
use std::path::Path;

dyngen_macros::robot!(
    "../examples/robots/scara_rrp.toml",
    scalar = both,
    module = scara_from_macro
);

/// tests/build.rs writes the bundled robots to OUT_DIR with `dyngen::build`.
#[allow(dead_code)]
mod included {
    dyngen_macros::include_robot!("planar_2r");
}

#[test]
fn include_robot_includes_the_build_scripts_module() {
    use included::planar_2r as p;
    assert_eq!(p::JOINT_NAMES, ["shoulder", "elbow"]);
    // planar_2r.toml's closed form: H11 = 2.7366... + 1.2 cos q2, H12 = 0.32 + 0.6 cos q2.
    let m = p::mass_matrix(&[0.3, 0.0]);
    assert!((m[0][0] - (2.736_666_666_666_667 + 1.2)).abs() < 1e-12);
    assert!((m[0][1] - 0.92).abs() < 1e-12);
}

#[test]
fn include_robot_says_what_is_missing() {
    use dyngen::expand::included_file;
    let dir = std::env::temp_dir().join(format!("dyngen-include-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let err = included_file("arm", None).unwrap_err();
    assert!(err.starts_with("OUT_DIR is not set"), "{err}");
    let err = included_file("my-arm", Some(&dir)).unwrap_err();
    assert!(err.contains("is not a module name"), "{err}");
    let err = included_file("arm", Some(&dir)).unwrap_err();
    assert!(err.contains("wrote no .rs file"), "{err}");
    std::fs::write(dir.join("ur5.rs"), "").unwrap();
    std::fs::write(dir.join("panda.rs"), "").unwrap();
    let err = included_file("arm", Some(&dir)).unwrap_err();
    assert!(err.contains("(panda, ur5)"), "{err}");
    assert_eq!(included_file("ur5", Some(&dir)), Ok(dir.join("ur5.rs")));
    std::fs::remove_dir_all(&dir).ok();
}

/// The build-script API's output for the same robot, compiled.
#[allow(dead_code)]
mod from_build {
    include!("../golden/scara_rrp.rs");
}

fn workspace() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/.."))
}

#[test]
fn macro_and_build_script_emit_the_same_tokens() {
    for (robot, scalar) in [
        ("examples/robots/scara_rrp.toml", ScalarType::Both),
        ("examples/robots/ur5.urdf", ScalarType::F64),
        ("examples/robots/tree.toml", ScalarType::F32),
    ] {
        let out = std::env::temp_dir().join(format!("dyngen-tokens-{}", std::process::id()));
        let files = dyngen::build::Builder::new()
            .robot(workspace().join(robot))
            .scalar(scalar)
            .out_dir(&out)
            .cargo_directives(false)
            .generate()
            .expect("build API generates");
        let written = std::fs::read_to_string(&files[0]).unwrap();
        std::fs::remove_dir_all(&out).ok();
        let built: syn::File = syn::parse_str(&written).expect("the written file is Rust");
        let input = MacroInput {
            source: Source::Path(robot.to_owned()),
            options: Options {
                scalar,
                ..Options::default()
            },
            load: Default::default(),
        };
        let expansion = expand(&input, workspace());
        assert!(expansion.errors.is_empty(), "{:?}", expansion.errors);
        let tracking = format!(
            "const _ : & str = include_str ! ({:?}) ;",
            workspace().join(robot).display().to_string()
        );
        let expanded = expansion.tokens.to_string();
        let rest = expanded
            .strip_prefix(&tracking)
            .unwrap_or_else(|| panic!("{robot}: no tracking item first:\n{}", &expanded[..200]));
        let rest: TokenStream = rest.parse().expect("tokens");
        let expanded: syn::File = syn::parse2(rest).expect("the expansion is a file of items");
        // Compared after one formatter pass: the token trees are equal up to doc-comment
        // quoting and trailing commas, which the formatter normalises.
        assert_eq!(
            prettyplease::unparse(&expanded),
            prettyplease::unparse(&built),
            "{robot}: macro and build.rs tokens differ"
        );
    }
}

#[test]
fn macro_and_build_script_code_compute_the_same_bits() {
    let mut rng = dyngen::random::Rng::new(9);
    for _ in 0..100 {
        let q = [
            rng.uniform(-3.0, 3.0),
            rng.uniform(-3.0, 3.0),
            rng.uniform(0.0, 0.2),
        ];
        let qd = [
            rng.uniform(-2.0, 2.0),
            rng.uniform(-2.0, 2.0),
            rng.uniform(-0.5, 0.5),
        ];
        let qdd = [
            rng.uniform(-5.0, 5.0),
            rng.uniform(-5.0, 5.0),
            rng.uniform(-1.0, 1.0),
        ];
        assert_eq!(
            scara_from_macro::mass_matrix(&q),
            from_build::scara_rrp::mass_matrix(&q)
        );
        assert_eq!(
            scara_from_macro::coriolis_matrix(&q, &qd),
            from_build::scara_rrp::coriolis_matrix(&q, &qd)
        );
        assert_eq!(
            scara_from_macro::inverse_dynamics(&q, &qd, &qdd),
            from_build::scara_rrp::inverse_dynamics(&q, &qd, &qdd)
        );
        assert_eq!(
            scara_from_macro::forward_dynamics(&q, &qd, &qdd),
            from_build::scara_rrp::forward_dynamics(&q, &qd, &qdd)
        );
        let qf = q.map(|x| x as f32);
        assert_eq!(
            scara_from_macro::f32::gravity(&qf),
            from_build::scara_rrp::f32::gravity(&qf)
        );
    }
}

// `functions = [..]` in the macro (as `--functions` on the command line): only those
// functions are traced and emitted; an unknown name is an error listing the module's.
dyngen_macros::robot!(
    "../examples/robots/planar_2r.toml",
    module = planar_frames_only,
    functions = [frame_pose, frame_jacobian]
);

#[test]
fn the_macro_emits_only_the_functions_asked_for() {
    let (_, p) = planar_frames_only::frame_pose(&[0.3, -0.2], planar_frames_only::Frame::ALL[2]);
    assert!(p.iter().all(|x| x.is_finite()));
    let input = |functions| MacroInput {
        source: Source::Path("examples/robots/planar_2r.toml".into()),
        options: Options {
            functions,
            ..Options::default()
        },
        load: Default::default(),
    };
    let only = dyngen::generate::Functions::Only(vec!["mass_matrix".into()]);
    let e = expand(&input(only), workspace());
    assert!(e.errors.is_empty(), "{:?}", e.errors);
    let text = e.tokens.to_string();
    assert!(text.contains("fn mass_matrix") && !text.contains("fn coriolis_matrix"));
    let unknown = dyngen::generate::Functions::Only(vec!["mass_matrx".into()]);
    let e = expand(&input(unknown), workspace());
    assert!(
        e.errors
            .iter()
            .any(|m| m.contains("no function \"mass_matrx\"") && m.contains("mass_matrix")),
        "{:?}",
        e.errors
    );
}

// `repair_inertia = true`: paper 003's printed platform tensor, which is not positive
// semi-definite, replaced by the nearest physical one.
dyngen_macros::robot!(
    "ui/robots/platform_003.toml",
    module = repaired_platform,
    functions = [mass_matrix],
    repair_inertia = true
);

#[test]
fn the_macro_repairs_inertia_when_asked() {
    // A prismatic lift: M is the mass, whatever the tensor.
    let m = repaired_platform::mass_matrix(&[0.1]);
    assert!((m[0][0] - 4.5).abs() < 1e-12, "{m:?}");
    let refused = MacroInput {
        source: Source::Path("ui/robots/platform_003.toml".into()),
        options: Options::default(),
        load: Default::default(),
    };
    let e = expand(&refused, Path::new(env!("CARGO_MANIFEST_DIR")));
    assert!(
        e.errors.iter().any(|m| m.contains("repair_inertia = true")),
        "{:?}",
        e.errors
    );
}
