//! The invariants of ARCHITECTURE.md that the compiler does not check by itself.
//!
//! The crate graph is resolved by Cargo (`cargo metadata`, from Cargo.lock): the
//! pure crates must not reach zenoh, tokio, protobuf or the command line, even
//! transitively. What the compiler cannot see — the standard library's file system and
//! network — is checked in the sources.

use serde_json::Value;
use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;
use std::process::Command;

/// Every crate reachable from `root` through normal (not dev or build) dependencies.
fn normal_closure(root: &str) -> BTreeSet<String> {
    let out = Command::new(env!("CARGO"))
        .args(["metadata", "--format-version", "1", "--manifest-path"])
        .arg(Path::new(env!("CARGO_MANIFEST_DIR")).join("Cargo.toml"))
        .output()
        .expect("cargo metadata runs");
    assert!(out.status.success(), "cargo metadata: {}", String::from_utf8_lossy(&out.stderr));
    let meta: Value = serde_json::from_slice(&out.stdout).unwrap();
    let names: BTreeMap<&str, &str> = meta["packages"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| (p["id"].as_str().unwrap(), p["name"].as_str().unwrap()))
        .collect();
    let nodes: BTreeMap<&str, Vec<&str>> = meta["resolve"]["nodes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|n| {
            let normal = n["deps"]
                .as_array()
                .unwrap()
                .iter()
                .filter(|d| d["dep_kinds"].as_array().unwrap().iter().any(|k| k["kind"].is_null()))
                .map(|d| d["pkg"].as_str().unwrap())
                .collect();
            (n["id"].as_str().unwrap(), normal)
        })
        .collect();
    let start = names.iter().find(|(_, n)| **n == root).map(|(id, _)| *id).expect("the crate is in the workspace");
    let (mut seen, mut todo) = (BTreeSet::new(), vec![start]);
    while let Some(id) = todo.pop() {
        if seen.insert(id) {
            todo.extend(nodes.get(id).into_iter().flatten().copied());
        }
    }
    seen.into_iter().map(|id| names[id].to_string()).collect()
}

fn assert_none_of(krate: &str, forbidden: &[&str]) {
    let closure = normal_closure(krate);
    assert!(closure.len() > 1, "{krate} resolves to its dependencies: {closure:?}");
    for f in forbidden {
        assert!(!closure.contains(*f), "{krate} depends on {f} (ARCHITECTURE.md forbids it)");
    }
}

const MIDDLEWARE: &[&str] = &["zenoh", "tokio", "prost", "prost-types", "clap", "foresight-wire", "foresight-node"];

#[test]
fn the_pure_crates_know_no_middleware() {
    for krate in ["foresight-core", "foresight-engine", "foresight-sim", "foresight-eval", "foresight-files"] {
        assert_none_of(krate, MIDDLEWARE);
    }
    // The core reads no file formats either.
    assert_none_of("foresight-core", &["serde_norway", "csv", "image", "foresight-files", "foresight-sim"]);
    assert_none_of("foresight-engine", &["foresight-files", "foresight-sim", "foresight-eval"]);
    // The wire contract knows no transport.
    assert_none_of("foresight-wire", &["zenoh", "tokio", "clap"]);
}

#[test]
fn the_live_view_knows_no_zenoh() {
    // It takes the node's messages through its own API; the binary plugs it into the node.
    assert_none_of("foresight-foxglove", &["zenoh", "foresight-node", "foresight-record", "clap"]);
    assert!(normal_closure("foresight-foxglove").contains("foxglove"));
}

fn sources(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let p = entry.unwrap().path();
        if p.is_dir() {
            sources(&p, out);
        } else if p.extension().is_some_and(|e| e == "rs") {
            out.push(p);
        }
    }
}

#[test]
fn the_pure_crates_do_no_io_and_read_no_clock() {
    let crates = Path::new(env!("CARGO_MANIFEST_DIR")).join("crates");
    for krate in ["foresight-core", "foresight-engine", "foresight-sim", "foresight-eval"] {
        let mut files = Vec::new();
        sources(&crates.join(krate).join("src"), &mut files);
        assert!(!files.is_empty(), "{krate} has sources");
        // Unit tests may touch files (tempdirs, committed fixtures): only library code counts.
        for f in files.into_iter().filter(|f| !f.ends_with("tests.rs") && !f.ends_with("testutil.rs")) {
            let whole = std::fs::read_to_string(&f).unwrap();
            let text = whole.split("#[cfg(test)]").next().unwrap_or_default();
            for needle in ["std::fs", "std::net", "File::open", "SystemTime", "Instant::now"] {
                let code_lines = text.lines().filter(|l| !l.trim_start().starts_with("//"));
                let hits: Vec<&str> = code_lines.filter(|l| l.contains(needle)).collect();
                assert!(hits.is_empty(), "{} uses `{needle}`: {hits:?}", f.display());
            }
        }
    }
}
