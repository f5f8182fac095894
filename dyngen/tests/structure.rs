//! The library's structure: no two files of `dyngen/src` import each other, directly or
//! through others (the one-pipeline rule: imports go down or sideways, never in circles).

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// Module path of every source file (`parallel::runtime` for src/parallel/runtime.rs).
fn modules(dir: &Path, prefix: &[String], out: &mut BTreeMap<String, String>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_stem().unwrap().to_str().unwrap().to_owned();
        if path.is_dir() {
            if name != "bin" {
                let mut p = prefix.to_vec();
                p.push(name);
                modules(&path, &p, out);
            }
        } else if path.extension().is_some_and(|e| e == "rs") {
            let mut p = prefix.to_vec();
            if name != "mod" && name != "lib" {
                p.push(name);
            }
            out.insert(p.join("::"), std::fs::read_to_string(&path).unwrap());
        }
    }
}

/// The source without comments and without its `#[cfg(test)] mod tests`.
fn code(source: &str) -> String {
    let source = source
        .split("#[cfg(test)]\nmod tests")
        .next()
        .unwrap_or(source);
    source
        .lines()
        .map(|l| match l.find("//") {
            Some(at) if !l[..at].contains('"') => &l[..at],
            _ => l,
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// The paths after each `crate::` or `super::` in `code`, as written (`a::b::C`).
fn references(code: &str, keyword: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut rest = code;
    while let Some(at) = rest.find(keyword) {
        let after = &rest[at + keyword.len()..];
        let end = after
            .find(|c: char| !(c.is_alphanumeric() || c == '_' || c == ':'))
            .unwrap_or(after.len());
        // `super::#name` in quoted code names no module of this crate.
        let path = after[..end].trim_end_matches(':');
        if !path.is_empty() {
            out.push(path.to_owned());
        }
        rest = &after[end..];
    }
    out
}

/// The longest module path that starts `path`.
fn resolve(path: &str, modules: &BTreeMap<String, String>) -> Option<String> {
    let parts: Vec<&str> = path.split("::").collect();
    (1..=parts.len())
        .rev()
        .map(|k| parts[..k].join("::"))
        .find(|m| modules.contains_key(m))
}

#[test]
fn no_source_file_is_part_of_an_import_circle() {
    let mut mods = BTreeMap::new();
    modules(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("src"),
        &[],
        &mut mods,
    );
    assert!(mods.len() > 40, "found {} modules", mods.len());
    let mut edges: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for (m, source) in &mods {
        let code = code(source);
        let parent = m.rsplit_once("::").map_or("", |(p, _)| p);
        let mut targets: Vec<String> = references(&code, "crate::");
        targets.extend(references(&code, "super::").into_iter().map(|p| {
            if parent.is_empty() {
                p
            } else {
                format!("{parent}::{p}")
            }
        }));
        let set = edges.entry(m.clone()).or_default();
        for t in targets {
            if let Some(t) = resolve(&t, &mods).filter(|t| t != m) {
                set.insert(t);
            }
        }
    }
    // A file is in a circle when it reaches itself.
    for start in edges.keys() {
        let mut seen = BTreeSet::new();
        let mut stack: Vec<&String> = edges[start].iter().collect();
        while let Some(m) = stack.pop() {
            assert!(m != start, "{start} imports itself through others");
            if seen.insert(m.clone()) {
                stack.extend(edges.get(m).into_iter().flatten());
            }
        }
    }
}
