//! `foresight sim` end to end: the files it writes, and that they are reproducible.

fn sim(args: &[&str]) -> std::process::Output {
    let mut all = vec!["sim"];
    all.extend_from_slice(args);
    crate::util::foresight(&all)
}

fn read_all(dir: &std::path::Path) -> Vec<Vec<u8>> {
    ["map.yaml", "map.pgm", "objects.yaml"].iter().map(|n| std::fs::read(dir.join(n)).expect(n)).collect()
}

#[test]
fn sim_writes_a_reproducible_scenario() {
    let a = tempfile::tempdir().unwrap();
    let b = tempfile::tempdir().unwrap();
    for dir in [a.path(), b.path()] {
        let out = sim(&["--out", dir.to_str().unwrap(), "--seed", "5", "--kind", "home"]);
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    }
    let (fa, fb) = (read_all(a.path()), read_all(b.path()));
    assert_eq!(fa, fb);
    assert!(fa[1].starts_with(b"P5\n"));
    let yaml = String::from_utf8(fa[0].clone()).unwrap();
    assert!(yaml.contains("image: map.pgm") && yaml.contains("mode: trinary"));
}

#[test]
fn sim_defaults_to_office_seed_0_and_writes_the_demo() {
    let d = tempfile::tempdir().unwrap();
    let out = sim(&["--out", d.path().to_str().unwrap()]);
    assert!(out.status.success());
    let office = foresight::sim::generate_floor(foresight::sim::FloorKind::Office, 0);
    let expected = foresight::files::writer::objects_yaml(&office);
    assert_eq!(std::fs::read_to_string(d.path().join("objects.yaml")).unwrap(), expected);

    let out = sim(&["--out", d.path().to_str().unwrap(), "--kind", "demo"]);
    assert!(out.status.success());
    let committed = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("config/demo");
    assert_eq!(read_all(d.path()), read_all(&committed));
}

#[test]
fn bad_arguments_exit_with_2_and_an_unwritable_directory_is_named() {
    let out = sim(&["--out", "/tmp/x", "--kind", "castle"]);
    assert_eq!(out.status.code(), Some(2));
    let f = tempfile::NamedTempFile::new().unwrap();
    // A file where the directory should go.
    let target = f.path().join("scenario");
    let out = sim(&["--out", target.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains(&*f.path().to_string_lossy()), "{err}");
}
