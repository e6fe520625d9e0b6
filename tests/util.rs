//! Helpers shared by the integration tests.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Runs the `foresight` binary built for these tests.
pub fn foresight(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_foresight")).args(args).output().expect("the foresight binary runs")
}

/// A `foresight run --config CONFIG` process logging at info, its standard error piped;
/// killed when dropped.
pub struct Process(std::process::Child);

impl Drop for Process {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

impl Process {
    pub fn run(config: &Path) -> Process {
        Process(
            Command::new(env!("CARGO_BIN_EXE_foresight"))
                .args(["run", "--config", config.to_str().unwrap()])
                .env("RUST_LOG", "info")
                .stderr(std::process::Stdio::piped())
                .stdout(std::process::Stdio::null())
                .spawn()
                .unwrap(),
        )
    }

    /// Sends it the signal `name` (`KILL`, `STOP`, `CONT`, `INT`).
    pub fn signal(&self, name: &str) {
        let ok = Command::new("kill").args([&format!("-{name}"), &self.0.id().to_string()]).status().unwrap();
        assert!(ok.success(), "kill -{name}");
    }

    /// Its standard error so far, once it has exited (it is killed first).
    pub fn stderr(mut self) -> String {
        let _ = self.0.kill();
        let _ = self.0.wait();
        let mut err = String::new();
        std::io::Read::read_to_string(self.0.stderr.as_mut().unwrap(), &mut err).unwrap();
        err
    }

    /// Stops it as a signal from the terminal would (`INT`), and returns its standard error.
    pub fn stop(mut self) -> String {
        self.signal("INT");
        let _ = self.0.wait();
        self.stderr()
    }
}

pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

pub fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// A valid little scenario: a 5 m × 4 m free room at 0.1 m with a wall column at x = 2.5 m
/// leaving a 1 m door at the top, a table with a cup on the left, a bed on the right.
pub fn write_scenario(dir: &Path) {
    let (w, h) = (50usize, 40usize);
    let mut px = vec![254u8; w * h];
    for row in 10..h {
        // image rows are top first: rows 10.. are the lower 3 m; the door is the top 1 m.
        px[row * w + 25] = 0;
    }
    let mut pgm = format!("P5\n{w} {h}\n255\n").into_bytes();
    pgm.extend(px);
    std::fs::write(dir.join("map.pgm"), pgm).unwrap();
    std::fs::write(
        dir.join("map.yaml"),
        "image: map.pgm\nresolution: 0.1\norigin: [0.0, 0.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n",
    )
    .unwrap();
    std::fs::write(dir.join("objects.yaml"), OBJECTS).unwrap();
}

pub const OBJECTS: &str = "objects:
  - id: table_1
    class: table
    x: 1.0
    y: 1.0
    yaw: 0.0
    size: {width: 1.0, depth: 0.6}
  - id: cup_1
    class: cup
    x: 1.2
    y: 1.1
    size: {width: 0.1, depth: 0.1}
  - id: bed_1
    class: bed
    x: 4.0
    y: 1.0
    yaw: 1.5707963
    size: {width: 2.0, depth: 1.0}
";

pub fn scenario_dir() -> tempfile::TempDir {
    let d = tempfile::tempdir().unwrap();
    write_scenario(d.path());
    d
}

pub fn path_str(p: &Path) -> String {
    p.to_str().unwrap().to_string()
}

/// `../shared/maps/NAME` beside the repository, when present (it is not in a clone).
pub fn shared_map(name: &str) -> Option<PathBuf> {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/maps").join(name);
    if p.join("map.yaml").exists() {
        Some(p)
    } else {
        eprintln!("skipping: {} is absent (shared maps are not part of the repository)", p.display());
        None
    }
}

/// `../shared/maps/NAME` when it holds an Open-RMF building (`*.building.yaml`).
pub fn shared_building(name: &str) -> Option<PathBuf> {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/maps").join(name);
    if foresight::files::rmf_building::building_file(&p).is_some() {
        Some(p)
    } else {
        eprintln!("skipping: {} is absent (shared maps are not part of the repository)", p.display());
        None
    }
}
