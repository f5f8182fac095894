//! Golden files of emitted source (tests/golden), so a reviewer sees every change to the
//! generated code. Regenerate with `DYNGEN_BLESS=1 cargo test -p dyngen-tests --test golden`
//! (or, if the old files no longer compile, `dyngen generate examples/robots/NAME.toml
//! --scalar both -o tests/golden/NAME.rs` from the workspace root). The files are also
//! compiled here and checked against the reference interpreter.

use dyngen::generate::{Functions, Options, ScalarType};
use quote::ToTokens;
use std::path::Path;

/// Compiled to prove the golden files build; only some of their functions are called.
#[allow(dead_code)]
mod golden {
    include!("../golden/planar_2r.rs");
    include!("../golden/scara_rrp.rs");
    include!("../golden/scara_simple.rs");
    include!("../golden/lift1.rs");
    include!("../golden/planar_2r_batch.rs");
}

fn check_golden(robot: &str) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../examples/robots")
        .join(format!("{robot}.toml"));
    let loaded = dyngen::load_path(&path).expect("bundled robot");
    let options = Options {
        scalar: ScalarType::Both,
        source: Some(format!("{robot}.toml")),
        ..Options::default()
    };
    let code = dyngen::generate::generate(&loaded.system, &options).expect("generates");
    compare(robot, &code.code);
}

fn compare(robot: &str, code: &str) {
    let golden = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("golden/{robot}.rs"));
    if std::env::var_os("DYNGEN_BLESS").is_some() {
        std::fs::write(&golden, code).expect("write golden file");
        return;
    }
    let expected =
        std::fs::read_to_string(&golden).expect("golden file; bless with DYNGEN_BLESS=1");
    if code != expected {
        let first = code
            .lines()
            .zip(expected.lines())
            .position(|(a, b)| a != b)
            .unwrap_or(code.lines().count().min(expected.lines().count()));
        panic!(
            "generated code for {robot} differs from {} at line {}:\n  new: {:?}\n  old: {:?}\nIf the change is intended, bless it with DYNGEN_BLESS=1.",
            golden.display(),
            first + 1,
            code.lines().nth(first),
            expected.lines().nth(first)
        );
    }
}

/// The golden file of a parallel mechanism from tests/robots.
fn check_golden_mechanism(name: &str) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("robots/{name}.toml"));
    let loaded = dyngen::load_path(&path).expect("test mechanism");
    assert!(loaded.system.mechanism().is_some());
    let options = Options {
        source: Some(format!("{name}.toml")),
        ..Options::default()
    };
    let code = dyngen::generate::generate(&loaded.system, &options).expect("generates");
    compare(name, &code.code);
}

#[test]
fn lift1_matches_its_golden_file_and_computes_its_closed_form() {
    check_golden_mechanism("lift1");
    // A 2 kg platform on a vertical rod of 0.5 kg: M = 2.5 kg, G = 2.5 g, J = 1.
    let z = [0.5];
    assert_eq!(golden::lift1::mass_matrix(&z), Ok([[2.5]]));
    let g = golden::lift1::gravity(&z).unwrap()[0];
    assert!((g - 2.5 * 9.81).abs() < 1e-12);
    let f = golden::lift1::actuator_forces(&z, &[0.0], &[1.0]).unwrap()[0];
    assert!((f - 2.5 * (9.81 + 1.0)).abs() < 1e-12);
    assert_eq!(
        golden::lift1::leg_joints(&[0.8]),
        Err(golden::lift1::PoseError::Unreachable { leg: 0 })
    );
}

/// The batch module (`Options::lanes`) for three functions of planar_2r, and its lanes
/// against the single-state functions.
#[test]
fn planar_2r_batch_matches_its_golden_file() {
    let path = dyngen_examples::robots_dir().join("planar_2r.toml");
    let loaded = dyngen::load_path(&path).expect("bundled robot");
    let options = Options {
        module: Some("planar_2r_batch".into()),
        source: Some("planar_2r.toml".into()),
        functions: Functions::Only(
            ["mass_matrix", "gravity", "forward_dynamics"]
                .map(String::from)
                .to_vec(),
        ),
        ..Options::default()
    }
    .lanes(4);
    let code = dyngen::generate::generate(&loaded.system, &options).expect("generates");
    compare("planar_2r_batch", &code.code);
    use golden::planar_2r_batch as g;
    // Lane 3's 1e7 rad is past the sine polynomial's range: the batch goes through the
    // single-state functions, so every lane has their bits (tests/tests/batch.rs checks the
    // vectorised path).
    let q = [[0.1, -2.0, 3.0, 1e7], [0.5, 0.0, -1.0, 2.0]];
    let m = g::batch::mass_matrix(&q);
    let grav = g::batch::gravity(&q);
    for l in 0..g::batch::LANES {
        let ql = [q[0][l], q[1][l]];
        assert_eq!(
            g::mass_matrix(&ql),
            [0, 1].map(|i| [m[i][0][l], m[i][1][l]])
        );
        assert_eq!(g::gravity(&ql), [grav[0][l], grav[1][l]]);
    }
}

#[test]
fn planar_2r_matches_its_golden_file() {
    check_golden("planar_2r");
}

#[test]
fn scara_rrp_matches_its_golden_file() {
    check_golden("scara_rrp");
}

#[test]
fn scara_simple_matches_its_golden_file() {
    check_golden("scara_simple");
}

#[test]
fn the_compiled_golden_code_computes_the_reference_dynamics() {
    let robot = dyngen_tests::load(&dyngen_examples::robots_dir().join("scara_rrp.toml"));
    let q = [0.4, -1.1, 0.05];
    let qd = [0.7, -0.2, 0.1];
    let qdd = [1.0, 2.0, -0.5];
    let tau = golden::scara_rrp::inverse_dynamics(&q, &qd, &qdd);
    let want = dyngen::reference::inverse_dynamics(&robot, &q, &qd, &qdd);
    dyngen_tests::assert_close("golden tau", &tau, want.as_slice(), 1e-12);
    let m = golden::planar_2r::f32::mass_matrix(&[0.3, 0.9]);
    let want = dyngen::reference::mass_matrix(
        &dyngen_tests::load(&dyngen_examples::robots_dir().join("planar_2r.toml")),
        &[0.3, 0.9],
    );
    let m: Vec<f64> = m.iter().flatten().map(|&x| f64::from(x)).collect();
    dyngen_tests::assert_close("golden f32 M", &m, want.as_slice(), 1e-6);
    assert_eq!(golden::scara_simple::DOF, 2);
    assert_eq!(golden::scara_rrp::JOINT_NAMES.len(), 3);
}

#[test]
fn generating_twice_gives_identical_bytes() {
    let path = dyngen_examples::robots_dir().join("ur5.urdf");
    let loaded = dyngen::load_path(&path).unwrap();
    let options = Options::default();
    let a = dyngen::generate::generate(&loaded.system, &options).unwrap();
    let again = dyngen::load_path(&path).unwrap();
    let b = dyngen::generate::generate(&again.system, &options).unwrap();
    assert_eq!(a.code, b.code);
}

/// The operators of a token stream (binary and unary `+ - * /`): about one per operation.
fn operators(tokens: proc_macro2::TokenStream) -> usize {
    tokens
        .into_iter()
        .map(|t| match t {
            proc_macro2::TokenTree::Group(g) => operators(g.stream()),
            proc_macro2::TokenTree::Punct(p) => usize::from("+-*/".contains(p.as_char())),
            _ => 0,
        })
        .sum()
}

#[test]
fn a_long_chains_large_functions_are_emitted_as_bounded_pieces() {
    let toml = dyngen::random::chain_toml(16);
    let loaded = dyngen::load_str(Path::new("chain.toml"), &toml).expect("chain loads");
    let options = Options {
        functions: Functions::Only(vec!["coriolis_matrix".into(), "gravity".into()]),
        ..Options::default()
    };
    let generated = dyngen::generate::generate(&loaded.system, &options).expect("generates");
    let file: syn::File = syn::parse_str(&generated.code).expect("the module parses");
    let syn::Item::Mod(module) = &file.items[0] else {
        panic!("one module")
    };
    let items = &module.content.as_ref().expect("inline module").1;
    // Each function and its pieces sit in a private module of their own (one codegen unit).
    let units: Vec<&syn::ItemMod> = items
        .iter()
        .filter_map(|item| match item {
            syn::Item::Mod(m) if m.ident.to_string().ends_with("_impl") => Some(m),
            _ => None,
        })
        .collect();
    assert_eq!(units.len(), 2, "coriolis_matrix_impl and gravity_impl");
    let functions: Vec<&syn::ItemFn> = units
        .iter()
        .flat_map(|m| &m.content.as_ref().expect("inline module").1)
        .filter_map(|item| match item {
            syn::Item::Fn(f) => Some(f),
            _ => None,
        })
        .collect();
    let named = |prefix: &str| {
        functions
            .iter()
            .filter(|f| f.sig.ident.to_string().starts_with(prefix))
            .collect::<Vec<_>>()
    };
    let pieces = named("coriolis_matrix_part");
    let whole = operators(named("coriolis_matrix")[0].block.to_token_stream());
    let split: usize = pieces
        .iter()
        .map(|f| operators(f.block.to_token_stream()))
        .sum();
    assert!(pieces.len() >= 3, "{} pieces", pieces.len());
    assert!(
        whole < 50,
        "the public function only calls its pieces: {whole} operators"
    );
    let limit = dyngen::generate::PIECE_OPS;
    for piece in &pieces {
        let ops = operators(piece.block.to_token_stream());
        assert!(ops <= limit * 6 / 5, "{}: {ops} operators", piece.sig.ident);
        let never = piece
            .attrs
            .iter()
            .any(|a| a.to_token_stream().to_string() == "# [inline (never)]");
        assert!(never, "{} is #[inline(never)]", piece.sig.ident);
        assert!(
            matches!(piece.vis, syn::Visibility::Inherited),
            "pieces are private"
        );
    }
    assert!(split > limit * pieces.len() / 2, "{split} operators in all");
    assert!(
        named("gravity_part").is_empty(),
        "a small function stays whole"
    );
}
