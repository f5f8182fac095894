//! The bad-input corpus (tests/bad, see its README and expected.tsv) through every way in:
//! the CLI, the build-script API and the macro expansion. Each must give the expected located
//! error (or, in tests/bad/sanitised, a documented sanitisation), never panic, and finish in
//! bounded time. Absurd sizes are generated here rather than committed.

use dyngen::expand::{MacroInput, Source, expand};
use dyngen::generate::Options;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

const BOUND: Duration = Duration::from_secs(5);

fn corpus() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("bad")
}

struct Row {
    file: String,
    exit: u8,
    at: String,
    substring: String,
}

fn rows() -> Vec<Row> {
    let text = std::fs::read_to_string(corpus().join("expected.tsv")).expect("expected.tsv");
    text.lines()
        .skip(1)
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            let f: Vec<&str> = l.split('\t').collect();
            assert_eq!(f.len(), 4, "bad row {l:?}");
            Row {
                file: f[0].to_owned(),
                exit: f[1].parse().expect("exit code"),
                at: f[2].to_owned(),
                substring: f[3].to_owned(),
            }
        })
        .collect()
}

/// The first `error:` (or, for accepted files, `warning:`) line of a rendered report.
fn first_line(report: &str, accepted: bool) -> &str {
    let tag = if accepted { ": warning: " } else { ": error: " };
    report
        .lines()
        .find(|l| l.contains(tag))
        .unwrap_or_else(|| report.lines().next().unwrap_or(""))
}

fn check_location(row: &Row, path: &str, line: &str, via: &str) {
    if row.at != "-" {
        assert!(
            line.starts_with(&format!("{path}:{}:", row.at)),
            "{} via {via}: expected {}:{}, got {line:?}",
            row.file,
            path,
            row.at
        );
    }
    assert!(
        line.contains(&row.substring),
        "{} via {via}: expected {:?} in {line:?}",
        row.file,
        row.substring
    );
}

#[test]
fn every_corpus_file_gets_its_located_error_through_every_way_in() {
    let rows = rows();
    assert!(rows.len() >= 100, "the corpus has {} files", rows.len());
    let listed: Vec<&str> = rows.iter().map(|r| r.file.as_str()).collect();
    for entry in std::fs::read_dir(corpus()).unwrap() {
        let name = entry.unwrap().file_name().into_string().unwrap();
        if name.ends_with(".toml") || name.ends_with(".urdf") {
            assert!(
                listed.contains(&name.as_str()),
                "{name} is not in expected.tsv"
            );
        }
    }
    for row in &rows {
        let full = corpus().join(&row.file);
        let path = full.to_str().unwrap().to_owned();
        let accepted = row.exit == 0;
        let start = Instant::now();

        // CLI, in-process.
        let args = vec!["check".to_owned(), path.clone()];
        let mut out = Vec::new();
        match dyngen::cli::run(&args, &mut out) {
            Ok(()) => assert!(accepted, "{}: accepted by the CLI", row.file),
            Err(f) => {
                assert!(!accepted, "{}: refused by the CLI: {}", row.file, f.message);
                assert_eq!(f.code, row.exit, "{}: exit status", row.file);
                check_location(row, &path, first_line(&f.message, false), "cli");
            }
        }

        // Build-script API.
        let out_dir = std::env::temp_dir().join(format!(
            "dyngen-bad-inputs-{}-{}",
            std::process::id(),
            row.file.replace(['/', '.'], "_")
        ));
        let built = dyngen::build::Builder::new()
            .robot(&full)
            .out_dir(&out_dir)
            .cargo_directives(false)
            .generate();
        match built {
            Ok(files) => {
                assert!(accepted, "{}: accepted by the build API", row.file);
                let code = std::fs::read_to_string(&files[0]).expect("written module");
                only_computes(&row.file, &code);
                std::fs::remove_dir_all(&out_dir).expect("temporary folder");
            }
            Err(e) => {
                assert!(!accepted, "{}: refused by the build API: {e}", row.file);
                check_location(row, &path, first_line(&e.to_string(), false), "build API");
            }
        }

        // Macro expansion (what robot!() does), with the path relative to the corpus.
        let input = MacroInput {
            source: Source::Path(row.file.clone()),
            options: Options::default(),
            load: Default::default(),
        };
        let expansion = expand(&input, &corpus());
        if accepted {
            assert!(
                expansion.errors.is_empty(),
                "{}: {:?}",
                row.file,
                expansion.errors
            );
        } else {
            let first = expansion
                .errors
                .first()
                .unwrap_or_else(|| panic!("{}: no macro error", row.file));
            // The macro writes `path:line:col: message`, without a second "error:".
            let line = first.lines().next().unwrap();
            if row.at != "-" {
                assert!(
                    line.starts_with(&format!("{}:{}:", row.file, row.at)),
                    "{} via macro: {line:?}",
                    row.file
                );
            }
            assert!(
                line.contains(&row.substring),
                "{} via macro: expected {:?} in {line:?}",
                row.file,
                row.substring
            );
            syn::parse2::<syn::File>(expansion.tokens).expect("stub items parse");
        }
        assert!(
            start.elapsed() < BOUND,
            "{}: took {:?}",
            row.file,
            start.elapsed()
        );
    }
}

/// The one name a `use` item brings in (`self::a_impl::a` brings `a`).
fn used_name(tree: &syn::UseTree) -> Option<String> {
    match tree {
        syn::UseTree::Path(p) => used_name(&p.tree),
        syn::UseTree::Name(n) => Some(n.ident.to_string()),
        _ => None,
    }
}

/// Generated code for a sanitised description holds only the contract's items.
fn only_computes(file: &str, code: &str) {
    let parsed: syn::File = syn::parse_str(code)
        .unwrap_or_else(|e| panic!("{file}: generated code does not parse: {e}"));
    assert_eq!(parsed.items.len(), 1, "{file}: one module");
    let syn::Item::Mod(module) = &parsed.items[0] else {
        panic!("{file}: not a module")
    };
    // The contract's functions, and the module's own items.
    let mut allowed: Vec<&str> = dyngen::generate::robot::ROWS
        .iter()
        .map(|r| r.name)
        .collect();
    allowed.extend([
        "DOF",
        "NQ",
        "NV",
        "JOINT_NAMES",
        "joint",
        "NFRAMES",
        "Frame",
        "sign",
        "fma",
        "sincos_all",
        "sincos_kernel",
        "math",
        "NPARAMS",
        "PARAM_NAMES",
        "PARAMS",
        "NBASE",
        "BASE_PARAM_NAMES",
        "BASE_PARAMS",
    ]);
    for item in &module.content.as_ref().expect("inline module").1 {
        let name = match item {
            syn::Item::Const(c) => c.ident.to_string(),
            syn::Item::Fn(f) => f.sig.ident.to_string(),
            // Each function sits in a module `NAME_impl` of its own, re-exported.
            syn::Item::Mod(m) => {
                let name = m.ident.to_string();
                name.strip_suffix("_impl")
                    .map_or(name.clone(), str::to_owned)
            }
            syn::Item::Use(u) => used_name(&u.tree)
                .unwrap_or_else(|| panic!("{file}: unexpected use {}", quote::quote!(#u))),
            syn::Item::Enum(e) => e.ident.to_string(),
            syn::Item::Impl(i) => {
                let ty = &i.self_ty;
                quote::quote!(#ty).to_string()
            }
            other => panic!("{file}: unexpected item {}", quote::quote!(#other)),
        };
        assert!(
            allowed.contains(&name.as_str()),
            "{file}: unexpected item `{name}`"
        );
    }
    assert!(
        !code
            .lines()
            .any(|l| l.trim_start().starts_with("pub fn evil") || l.contains("process::exit")),
        "{file}: injected code"
    );
}

fn refused_with(text: &str, name: &str, message: &str) {
    let start = Instant::now();
    match dyngen::load_str(Path::new(name), text) {
        Ok(_) => panic!("{name}: accepted"),
        Err(e) => {
            let e = e.to_string();
            assert!(
                e.contains(message),
                "{name}: expected {message:?} in {}",
                &e[..e.len().min(600)]
            );
            assert!(e.len() < 20_000, "{name}: a {}-byte report", e.len());
        }
    }
    assert!(
        start.elapsed() < BOUND,
        "{name}: took {:?}",
        start.elapsed()
    );
}

#[test]
fn absurd_sizes_get_clear_errors_quickly() {
    let mut chain = String::from("[robot]\nname = \"long\"\n[[link]]\nname = \"l0\"\n");
    for i in 1..=10_000 {
        chain.push_str(&format!("[[link]]\nname = \"l{i}\"\nmass = 1\n[[joint]]\nname = \"j{i}\"\ntype = \"revolute\"\nparent = \"l{}\"\nchild = \"l{i}\"\n", i - 1));
    }
    refused_with(&chain, "chain.toml", "links or joints; the limit is 1024");

    let long_name = "r".repeat(1_000_000);
    refused_with(
        &format!("[robot]\nname = \"{long_name}\"\n[[link]]\nname = \"base\"\n"),
        "name.toml",
        "the limit is 128",
    );
    refused_with(
        &format!("<robot name=\"{long_name}\"><link name=\"a\"/></robot>"),
        "name.urdf",
        "the limit is 128",
    );

    // roxmltree checks an element's attributes for duplicates pairwise: 358k never finished.
    let attributes: Vec<String> = (0..358_000).map(|i| format!("a{i}=\"1\"")).collect();
    refused_with(
        &format!(
            "<robot name=\"x\"><!-- a > b = c --><link name=\"a\" {}/></robot>",
            attributes.join(" ")
        ),
        "crowded.urdf",
        "1:35: error: this element has more than 256 attributes",
    );

    let mut huge = String::from("[robot]\nname = \"big\"\n");
    huge.push_str(&"# padding\n".repeat(500_000));
    refused_with(
        &huge,
        "huge.toml",
        "descriptions are limited to 4194304 bytes",
    );

    let deep = format!(
        "[robot]\nname = \"deep\"\nx = {}{}\n",
        "[".repeat(100_000),
        "]".repeat(100_000)
    );
    refused_with(&deep, "deep.toml", "malformed TOML");

    let mut moving = String::from("[robot]\nname = \"many\"\n[[link]]\nname = \"l0\"\n");
    for i in 1..=129 {
        moving.push_str(&format!("[[link]]\nname = \"l{i}\"\nmass = 1\ninertia = {{ ixx = 1, iyy = 1, izz = 1 }}\n[[joint]]\nname = \"j{i}\"\ntype = \"revolute\"\nparent = \"l{}\"\nchild = \"l{i}\"\n", i - 1));
    }
    refused_with(
        &moving,
        "many.toml",
        "the robot has 129 moving joints; dyngen supports at most 128",
    );
}

/// A path that is not a regular file: refused at once by every way in (a FIFO would block
/// a read forever, `/dev/zero` never ends).
#[test]
fn devices_pipes_and_folders_are_refused_without_reading_them() {
    let dir = std::env::temp_dir().join(format!("dyngen-special-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let fifo = dir.join("robot.toml");
    let made = std::process::Command::new("mkfifo").arg(&fifo).status();
    assert!(made.is_ok_and(|s| s.success()), "mkfifo");
    for path in [fifo.clone(), PathBuf::from("/dev/zero"), dir.clone()] {
        let start = Instant::now();
        let e = dyngen::load_path(&path).unwrap_err().to_string();
        assert!(e.contains("not a regular file"), "{}: {e}", path.display());
        let args = vec!["check".to_owned(), path.display().to_string()];
        let f = dyngen::cli::run(&args, &mut Vec::new()).unwrap_err();
        assert_eq!(f.code, 1, "{}", f.message);
        let built = dyngen::build::Builder::new()
            .robot(&path)
            .out_dir(&dir)
            .cargo_directives(false)
            .generate();
        assert!(built.is_err(), "{}", path.display());
        let input = MacroInput {
            source: Source::Path(path.display().to_string()),
            options: Options::default(),
            load: Default::default(),
        };
        let expansion = expand(&input, Path::new("/"));
        assert!(
            expansion.errors[0].contains("not a regular file"),
            "{:?}",
            expansion.errors
        );
        assert!(
            start.elapsed() < BOUND,
            "{}: {:?}",
            path.display(),
            start.elapsed()
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_flood_of_errors_is_reported_in_a_bounded_message() {
    let text = format!("[robot]\nname = \"flood\"\n{}", "x = = 1\n".repeat(200_000));
    let e = dyngen::load_str(Path::new("flood.toml"), &text)
        .unwrap_err()
        .to_string();
    assert!(e.len() < 100_000, "a {}-byte report", e.len());
    assert!(
        e.contains("more not shown: fix these first"),
        "{}",
        &e[e.len() - 300..]
    );
}
