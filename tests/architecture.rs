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

const MIDDLEWARE: &[&str] = &["zenoh", "tokio", "prost", "prost-types", "clap", "foresight-wire", "foresight-node"];
const TRANSPORTS: &[&str] = &["foresight-ros2", "foresight-lcm", "foresight-record", "foresight-foxglove"];

/// Every crate of the workspace and what it may not depend on, even transitively: the
/// "may not depend on" column of ARCHITECTURE.md's table.
fn forbidden() -> Vec<(&'static str, Vec<&'static str>)> {
    let with = |base: &[&'static str], more: &[&'static str]| [base, more].concat();
    let pure = with(MIDDLEWARE, TRANSPORTS);
    vec![
        (
            "foresight-core",
            with(&pure, &["serde_norway", "csv", "image", "foresight-files", "foresight-sim", "foresight-engine"]),
        ),
        ("foresight-engine", with(&pure, &["foresight-files", "foresight-sim", "foresight-eval", "foresight-adapter"])),
        ("foresight-sim", with(&pure, &["foresight-files"])),
        ("foresight-eval", pure.clone()),
        ("foresight-files", pure.clone()),
        ("foresight-wire", with(TRANSPORTS, &["zenoh", "tokio", "clap", "foresight-node"])),
        // The adapter contract: no transport of its own, no node.
        ("foresight-adapter", with(TRANSPORTS, &["zenoh", "clap", "foresight-node"])),
        ("foresight-node", with(TRANSPORTS, &["clap", "foresight-demo", "rcgen"])),
        ("foresight-demo", with(TRANSPORTS, &["clap"])),
        ("foresight-lcm", vec!["zenoh", "foresight-node", "clap", "foresight-ros2"]),
        ("foresight-ros2", vec!["clap", "foresight-lcm", "foresight-record", "foresight-foxglove"]),
        ("foresight-record", vec!["zenoh", "tokio", "foresight-node", "foresight-adapter", "clap"]),
        ("foresight-foxglove", vec!["zenoh", "foresight-node", "foresight-record", "foresight-adapter", "clap"]),
        ("foresight-day", vec!["zenoh", "tokio", "foresight-node", "foresight-wire"]),
        ("foresight-bench", vec![]),
        ("foresight-testkit", vec![]),
        ("foresight", vec![]),
    ]
}

/// The workspace's crates, from `cargo metadata`.
fn workspace_members() -> BTreeSet<String> {
    let out = Command::new(env!("CARGO"))
        .args(["metadata", "--format-version", "1", "--no-deps", "--manifest-path"])
        .arg(Path::new(env!("CARGO_MANIFEST_DIR")).join("Cargo.toml"))
        .output()
        .expect("cargo metadata runs");
    let meta: Value = serde_json::from_slice(&out.stdout).unwrap();
    meta["packages"].as_array().unwrap().iter().map(|p| p["name"].as_str().unwrap().to_owned()).collect()
}

#[test]
fn every_crate_has_a_row_in_architecture_md_and_keeps_to_it() {
    let rows = forbidden();
    let named: BTreeSet<String> = rows.iter().map(|(k, _)| k.to_string()).collect();
    assert_eq!(named, workspace_members(), "every workspace crate has its row here");
    let doc = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("ARCHITECTURE.md")).unwrap();
    let in_table: BTreeSet<String> = doc
        .lines()
        .filter_map(|l| l.strip_prefix("| `")?.split('`').next().map(str::to_owned))
        .filter(|k| k.starts_with("foresight"))
        .collect();
    assert_eq!(in_table, named, "ARCHITECTURE.md's table has one row per crate");
    for (krate, forbidden) in rows {
        let closure = normal_closure(krate);
        assert!(closure.contains(krate), "{krate} resolves: {closure:?}");
        for f in forbidden {
            assert!(!closure.contains(f), "{krate} depends on {f} (ARCHITECTURE.md forbids it)");
        }
    }
}

#[test]
fn the_live_view_knows_no_zenoh() {
    // It takes the node's messages through its own API; the binary plugs it into the node.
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

/// A function's length in lines, from its `fn` line to its closing brace, and whether its
/// doc comment says why it is long ("is long because").
struct FnLength {
    name: String,
    line: usize,
    lines: usize,
    reasoned: bool,
}

/// The functions of a source file (heuristic: a `fn` item whose body closes at the
/// indentation it opened at, as rustfmt writes them).
fn function_lengths(text: &str) -> Vec<FnLength> {
    let lines: Vec<&str> = text.lines().collect();
    let mut out = Vec::new();
    for (i, l) in lines.iter().enumerate() {
        let trimmed = l.trim_start();
        let indent = &l[..l.len() - trimmed.len()];
        let item = ["pub ", "pub(crate) ", "pub(super) ", "async ", "const ", "unsafe "]
            .iter()
            .fold(trimmed, |t, p| t.strip_prefix(p).unwrap_or(t));
        let Some(rest) = item.strip_prefix("fn ") else { continue };
        let opened = l.matches('{').count() as i64 - l.matches('}').count() as i64;
        if l.trim_end().ends_with(';') || (l.contains('{') && opened == 0) {
            continue; // a declaration, or a body on its one line
        }
        let name: String = rest.chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect();
        let close = format!("{indent}}}");
        let Some(end) = lines[i + 1..].iter().position(|m| *m == close) else { continue };
        let doc: Vec<&str> = lines[..i]
            .iter()
            .rev()
            .take_while(|m| m.trim_start().starts_with("///") || m.trim_start().starts_with("#["))
            .copied()
            .collect();
        let reasoned = doc.iter().any(|d| d.contains("is long because"));
        out.push(FnLength { name, line: i + 1, lines: end + 2, reasoned });
    }
    out
}

#[test]
fn no_file_over_700_lines_and_no_library_function_over_100_without_a_reason() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = Vec::new();
    for dir in ["crates", "src", "tests", "examples"] {
        sources(&root.join(dir), &mut files);
    }
    let mut long_files = Vec::new();
    let mut long_functions = Vec::new();
    for f in &files {
        let text = std::fs::read_to_string(f).unwrap();
        let rel = f.strip_prefix(root).unwrap().display().to_string();
        if text.lines().count() > 700 {
            long_files.push(format!("{rel}: {} lines", text.lines().count()));
        }
        // Library code: the crates' sources and the package's library, not its command
        // line (`src/cli`, `src/main.rs`), tests or examples; unit tests excluded.
        let library = (rel.starts_with("crates/") && rel.contains("/src/"))
            || (rel.starts_with("src/") && !rel.starts_with("src/cli") && rel != "src/main.rs");
        if !library || rel.ends_with("tests.rs") || rel.ends_with("testutil.rs") {
            continue;
        }
        let code = text.split("#[cfg(test)]").next().unwrap_or_default();
        for fun in function_lengths(code).into_iter().filter(|f| f.lines > 100 && !f.reasoned) {
            long_functions.push(format!("{rel}:{} `{}`: {} lines", fun.line, fun.name, fun.lines));
        }
    }
    assert!(files.len() > 100, "the sources are found: {}", files.len());
    assert!(long_files.is_empty(), "files over 700 lines: {long_files:#?}");
    assert!(long_functions.is_empty(), "functions over 100 lines without a reason: {long_functions:#?}");
}

#[test]
fn the_length_check_counts_a_function_as_rustfmt_writes_it() {
    let body = (0..101).map(|i| format!("    let x{i} = {i};\n")).collect::<String>();
    let text = format!(
        "/// Short.\npub fn long() {{\n{body}}}\n\n/// It is long because x.\nfn reasoned() {{\n{body}}}\nfn one() {{}}\n"
    );
    let found = function_lengths(&text);
    assert_eq!(found.len(), 2);
    assert_eq!((found[0].name.as_str(), found[0].lines, found[0].reasoned), ("long", 103, false));
    assert_eq!((found[1].name.as_str(), found[1].reasoned), ("reasoned", true));
}

/// The public names at the top of a crate (`pub mod`, `pub use` leaves, `pub` items of
/// its `lib.rs`): what a user of the crate can name without going through a module.
fn top_level_public_names(lib_rs: &Path) -> BTreeSet<String> {
    /// `parent` names a `self` leaf (`use a::b::{self}` names `b`).
    fn leaves(tree: &syn::UseTree, parent: Option<&syn::Ident>, out: &mut BTreeSet<String>) {
        let name = match tree {
            syn::UseTree::Path(p) => return leaves(&p.tree, Some(&p.ident), out),
            syn::UseTree::Group(g) => return g.items.iter().for_each(|t| leaves(t, parent, out)),
            syn::UseTree::Name(n) if n.ident == "self" => parent.expect("`self` below a path").to_string(),
            syn::UseTree::Name(n) => n.ident.to_string(),
            syn::UseTree::Rename(r) => r.rename.to_string(),
            syn::UseTree::Glob(_) => "*".to_owned(),
        };
        out.insert(name);
    }
    let text = std::fs::read_to_string(lib_rs).unwrap();
    let file = syn::parse_file(&text).unwrap_or_else(|e| panic!("{}: {e}", lib_rs.display()));
    let mut names = BTreeSet::new();
    for item in &file.items {
        let (vis, ident) = match item {
            syn::Item::Use(u) => {
                if matches!(u.vis, syn::Visibility::Public(_)) {
                    leaves(&u.tree, None, &mut names);
                }
                continue;
            }
            syn::Item::Mod(i) => (&i.vis, &i.ident),
            syn::Item::Fn(i) => (&i.vis, &i.sig.ident),
            syn::Item::Struct(i) => (&i.vis, &i.ident),
            syn::Item::Enum(i) => (&i.vis, &i.ident),
            syn::Item::Trait(i) => (&i.vis, &i.ident),
            syn::Item::Type(i) => (&i.vis, &i.ident),
            syn::Item::Const(i) => (&i.vis, &i.ident),
            syn::Item::Static(i) => (&i.vis, &i.ident),
            _ => continue,
        };
        if matches!(vis, syn::Visibility::Public(_)) {
            names.insert(ident.to_string());
        }
    }
    names
}

/// The names a line of ARCHITECTURE.md's "Public surfaces" gives its crate: every code
/// span after the crate's own (`- \`foresight-x\`: modules \`a\`; types \`B\``).
fn documented_public_names(line: &str) -> (String, BTreeSet<String>) {
    let mut spans = line.split('`').skip(1).step_by(2);
    let krate = spans.next().expect("the line names its crate").to_owned();
    (krate, spans.map(str::to_owned).collect())
}

#[test]
fn every_crate_exposes_exactly_the_names_architecture_md_lists() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let doc = std::fs::read_to_string(root.join("ARCHITECTURE.md")).unwrap();
    let section = doc.split("\n## Public surfaces\n").nth(1).expect("ARCHITECTURE.md has a section Public surfaces");
    let section = section.split("\n## ").next().unwrap();
    let mut listed = BTreeSet::new();
    let mut wrong = Vec::new();
    for line in section.lines().filter(|l| l.starts_with("- `foresight")) {
        let (krate, documented) = documented_public_names(line);
        let lib = if krate == "foresight" {
            root.join("src/lib.rs")
        } else {
            root.join("crates").join(&krate).join("src/lib.rs")
        };
        let actual = top_level_public_names(&lib);
        if actual != documented {
            let undocumented: Vec<_> = actual.difference(&documented).collect();
            let missing: Vec<_> = documented.difference(&actual).collect();
            wrong.push(format!("{krate}: public but not listed {undocumented:?}; listed but not public {missing:?}"));
        }
        listed.insert(krate);
    }
    assert_eq!(listed, workspace_members(), "one line per crate");
    assert!(wrong.is_empty(), "ARCHITECTURE.md's public surfaces:\n{}", wrong.join("\n"));
}

#[test]
fn the_surface_check_reads_use_trees_and_code_spans() {
    let dir = tempfile::tempdir().unwrap();
    let lib = dir.path().join("lib.rs");
    std::fs::write(
        &lib,
        "pub mod a;\nmod b;\npub use b::{C, d::{E as F, self}};\npub(crate) fn g() {}\npub fn h() {}\n",
    )
    .unwrap();
    let expected: BTreeSet<String> = ["a", "C", "F", "d", "h"].map(str::to_owned).into();
    assert_eq!(top_level_public_names(&lib), expected);
    let (krate, names) = documented_public_names("- `foresight-x`: modules `a`, `b`; types `C` (the `C` of Eq. 9)");
    assert_eq!((krate.as_str(), names), ("foresight-x", ["a", "b", "C"].map(str::to_owned).into()));
}
