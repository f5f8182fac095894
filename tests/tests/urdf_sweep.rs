//! Every URDF of example-robot-data 6.0.0 (`tests/fixtures/example-robot-data`, the robots
//! Pinocchio's examples load): each loads with the default settings, or with
//! `--repair-inertia` where a tensor no rigid body has moves something, except those with no
//! moving joint (`REFUSED`). What was done to each (the warnings, by kind) is the table in
//! docs/RELIABILITY.md, checked here; `DYNGEN_BLESS=1` rewrites it.

use dyngen::{LoadOptions, System, load_path_with};
use std::path::{Path, PathBuf};

/// The files that cannot load, and the reason, which the table shows.
const REFUSED: &[(&str, &str)] = &[
    (
        "alex_description/urdf/alex_psyonic_hands.urdf",
        "mimics joint \"index_q1\", which is not defined",
    ),
    (
        "hector_description/robots/quadrotor_base.urdf",
        "no moving joints",
    ),
    (
        "iris_description/robots/iris_simple.urdf",
        "no moving joints",
    ),
    ("ur_description/urdf/ur3.urdf", "no <link> elements"),
];

/// Warnings by what was done, as the table's columns name them.
const KINDS: &[(&str, &str)] = &[
    ("fixed to the base of this fixed-base robot", "base link"),
    ("forms one body whose tensor is physical", "merged body"),
    ("that is round-off", "round-off"),
    ("repaired (--repair-inertia)", "repaired"),
    ("read as no limit", "no limit"),
    ("has <dynamics>: ignored", "fixed <dynamics>"),
    ("without the `name` attribute", "named by file"),
    ("moves no mass", "moves no mass"),
    ("has a <mimic>: ignored", "fixed <mimic>"),
    (
        "its position limits are ignored",
        "continuous limits ignored",
    ),
    ("is not a Rust identifier", "module renamed"),
];

fn corpus() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/example-robot-data")
}

fn urdfs(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
        .expect("fixture folder")
        .map(|e| e.expect("entry").path())
        .collect();
    entries.sort();
    for path in entries {
        if path.is_dir() {
            urdfs(&path, out);
        } else if path.extension().is_some_and(|e| e == "urdf") {
            out.push(path);
        }
    }
}

/// One file's row: how it loads, its DOF, its warnings by kind.
fn row(path: &Path, name: &str) -> String {
    let repair = LoadOptions {
        repair_inertia: true,
        ..LoadOptions::default()
    };
    let (how, loaded) = match load_path_with(path, &LoadOptions::default()) {
        Ok(l) => ("default", Ok(l)),
        Err(_) => ("--repair-inertia", load_path_with(path, &repair)),
    };
    let loaded = match loaded {
        Ok(l) => l,
        Err(e) => {
            let text = e.to_string();
            let reason = REFUSED
                .iter()
                .find(|(file, _)| *file == name)
                .map(|(_, why)| *why)
                .unwrap_or_else(|| panic!("{name} is refused even with --repair-inertia:\n{text}"));
            assert!(
                text.contains(reason),
                "{name}: refused, but not for {reason:?}:\n{text}"
            );
            return format!("| {name} | - | refused: {reason} | |");
        }
    };
    assert!(
        !REFUSED.iter().any(|(file, _)| *file == name),
        "{name} loads now: take it out of REFUSED"
    );
    let mut counts = vec![0usize; KINDS.len()];
    let mut other = 0;
    for w in loaded.warnings.warnings() {
        match KINDS.iter().position(|(text, _)| w.message.contains(text)) {
            Some(k) => counts[k] += 1,
            None => other += 1,
        }
    }
    let mut done: Vec<String> = (KINDS.iter().zip(&counts))
        .filter(|(_, n)| **n > 0)
        .map(|((_, kind), n)| format!("{kind} {n}"))
        .collect();
    if other > 0 {
        done.push(format!("other {other}"));
    }
    if let System::Robot(robot) = &loaded.system {
        let mimics = robot.mimics().len();
        if mimics > 0 {
            done.push(format!("coupled mimics {mimics}"));
        }
    }
    format!(
        "| {name} | {} | {how} | {} |",
        loaded.system.dof(),
        done.join(", ")
    )
}

#[test]
fn every_example_robot_data_urdf_loads() {
    let root = corpus();
    let mut files = Vec::new();
    urdfs(&root, &mut files);
    assert!(files.len() >= 69, "the fixture holds {} URDFs", files.len());
    let mut table =
        String::from("| file | DOF | loads with | warnings: what was done |\n|---|---|---|---|\n");
    for path in &files {
        let name = path
            .strip_prefix(&root)
            .expect("inside the fixture")
            .to_string_lossy()
            .replace('\\', "/");
        table.push_str(&row(path, &name));
        table.push('\n');
    }
    let doc = Path::new(env!("CARGO_MANIFEST_DIR")).join("../docs/RELIABILITY.md");
    let text = std::fs::read_to_string(&doc).expect("docs/RELIABILITY.md");
    let (start, end) = ("<!-- urdf-sweep -->\n", "<!-- /urdf-sweep -->");
    let a = text.find(start).expect("the sweep table's start marker") + start.len();
    let b = text.find(end).expect("the sweep table's end marker");
    if std::env::var_os("DYNGEN_BLESS").is_some() {
        let new = format!("{}{table}{}", &text[..a], &text[b..]);
        std::fs::write(&doc, new).expect("write docs/RELIABILITY.md");
        return;
    }
    assert_eq!(
        text[a..b],
        table,
        "docs/RELIABILITY.md's sweep table is not what the loader does now; if the change is intended, bless it with DYNGEN_BLESS=1"
    );
}

/// The folders whose robots float (legged, humanoid, aerial), as docs/bench/sweep/sweep.sh
/// has them; `talos_left_arm.urdf` is an arm.
const FLOATING: &[&str] = &[
    "a1",
    "alexander",
    "anymal_b_simple",
    "anymal_c_simple",
    "b1",
    "bolt",
    "borinot",
    "centauro",
    "g1",
    "go1",
    "go2",
    "hector",
    "hextilt",
    "human",
    "hyq",
    "icub",
    "iris",
    "laikago",
    "quadruped",
    "romeo",
    "simple_humanoid",
    "solo",
    "talos_data",
];

fn floats(name: &str) -> bool {
    let folder = name.split('/').next().unwrap_or_default();
    let stem = folder.strip_suffix("_description").unwrap_or(folder);
    FLOATING.contains(&stem) && !name.ends_with("/talos_left_arm.urdf")
}

/// docs/RELIABILITY.md's generate-and-compile table (measured by docs/bench/sweep/sweep.sh)
/// names every URDF once, with the base, DOF and refusal the loader gives it now: the
/// measured times cannot go stale silently when what is loaded changes.
#[test]
fn the_generate_sweep_table_is_what_the_loader_does() {
    let root = corpus();
    let mut files = Vec::new();
    urdfs(&root, &mut files);
    let doc = Path::new(env!("CARGO_MANIFEST_DIR")).join("../docs/RELIABILITY.md");
    let text = std::fs::read_to_string(&doc).expect("docs/RELIABILITY.md");
    let (start, end) = ("<!-- generate-sweep -->\n", "<!-- /generate-sweep -->");
    let a = text.find(start).expect("the generate table's start marker") + start.len();
    let b = text.find(end).expect("the generate table's end marker");
    let rows: Vec<Vec<&str>> = text[a..b]
        .lines()
        .skip(2)
        .map(|l| l.trim_matches('|').split(" | ").map(str::trim).collect())
        .collect();
    assert_eq!(rows.len(), files.len(), "one row per URDF");
    for (path, row) in files.iter().zip(&rows) {
        let name = path
            .strip_prefix(&root)
            .expect("inside the fixture")
            .to_string_lossy()
            .replace('\\', "/");
        assert_eq!(row[0], name, "rows in file order");
        let floating_base = floats(&name);
        assert_eq!(
            row[1],
            if floating_base { "floating" } else { "fixed" },
            "{name}: base"
        );
        let how = LoadOptions {
            floating_base,
            ..LoadOptions::default()
        };
        match load_path_with(path, &how) {
            Ok(loaded) => assert_eq!(row[2], loaded.system.dof().to_string(), "{name}: DOF"),
            Err(e) => {
                let first = e.to_string().lines().next().unwrap_or_default().to_owned();
                let reason = first.split(": error: ").nth(1).expect("an error line");
                assert_eq!(row[2], "-", "{name} is refused: {first}");
                assert!(
                    row[6].contains(reason),
                    "{name}: the table's reason is not {reason:?}"
                );
            }
        }
    }
}
