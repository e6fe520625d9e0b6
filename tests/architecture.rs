//! Invariants of ARCHITECTURE.md that a grep can check.

use std::path::Path;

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
fn the_prediction_core_does_no_io_and_knows_no_middleware() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    for module in ["core", "eval", "sim"] {
        let mut files = Vec::new();
        sources(&root.join(module), &mut files);
        assert!(!files.is_empty(), "src/{module} has sources");
        // Unit tests may touch files (tempdirs, committed fixtures): only library code counts.
        for f in files.into_iter().filter(|f| !f.ends_with("tests.rs") && !f.ends_with("testutil.rs")) {
            let whole = std::fs::read_to_string(&f).unwrap();
            let text = whole.split("#[cfg(test)]").next().unwrap_or_default();
            for needle in ["zenoh", "tokio", "std::fs", "std::net", "File::open"] {
                let code_lines = text.lines().filter(|l| !l.trim_start().starts_with("//"));
                let hits: Vec<&str> = code_lines.filter(|l| l.contains(needle)).collect();
                assert!(hits.is_empty(), "{} uses `{needle}`: {hits:?}", f.display());
            }
        }
    }
}
