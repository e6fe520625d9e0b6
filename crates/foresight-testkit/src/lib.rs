//! Test support shared by foresight's crates (a dev-dependency only).
//!
//! - [`free_port`]: a free TCP port on loopback.
//! - [`python`]: the interpreter of a virtual environment holding the third-party
//!   reference implementations the tests cross-check against (`tests/python/requirements.txt`,
//!   pinned), created under `target/pyvenv` on first use. Returns `None`, after printing why,
//!   where python3 or the package registry is missing, so that such tests skip with a message.
//! - [`python_zenoh`]: likewise, an environment holding only an older eclipse-zenoh (one of
//!   [`OLD_ZENOH_VERSIONS`], pinned in `tests/python/requirements-zenoh-old.txt`), under
//!   `target/pyvenv-zenoh-<version>`: the Zenoh releases inside ROS 2 robots' rmw_zenoh, for
//!   the version-skew tests. One environment per version, as pip installs one version of a
//!   package per environment.
//! - [`netns_available`]: whether this process may make a network namespace (`unshare -n`),
//!   for LCM multicast tests, which never run on a real interface.
//! - [`room`]: the tests' four-object room, as a scenario and as a scenario directory.

mod room;

pub use room::{every_pair_twice, room, room_building, room_objects, room_with, write_room};
use std::fs::File;
use std::net::TcpListener;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

/// The workspace root (this crate lives at `crates/foresight-testkit`).
pub fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").canonicalize().expect("the workspace root exists")
}

/// The build's target directory (`CARGO_TARGET_DIR` or `target/` at the workspace root).
pub fn target_dir() -> PathBuf {
    std::env::var_os("CARGO_TARGET_DIR").map(PathBuf::from).unwrap_or_else(|| workspace_root().join("target"))
}

/// A TCP port on 127.0.0.1 that was free a moment ago (the OS picks it).
pub fn free_port() -> u16 {
    TcpListener::bind("127.0.0.1:0").and_then(|l| l.local_addr()).expect("binding 127.0.0.1:0").port()
}

/// A UDP port on 127.0.0.1 that was free a moment ago.
pub fn free_udp_port() -> u16 {
    std::net::UdpSocket::bind("127.0.0.1:0").and_then(|s| s.local_addr()).expect("binding 127.0.0.1:0").port()
}

/// The Python interpreter of the reference environment, created on first use (once per
/// process, serialised across processes by a lock file), or `None` with a message on
/// stderr when it cannot be made here.
pub fn python() -> Option<PathBuf> {
    static PYTHON: OnceLock<Result<PathBuf, String>> = OnceLock::new();
    let made = PYTHON.get_or_init(|| {
        let requirements = workspace_root().join("tests/python/requirements.txt");
        let wanted = std::fs::read_to_string(&requirements).map_err(|e| format!("{}: {e}", requirements.display()))?;
        make_venv("pyvenv", &wanted)
    });
    match made {
        Ok(p) => Some(p.clone()),
        Err(why) => {
            eprintln!("skipping: no Python reference environment: {why}");
            None
        }
    }
}

/// The older eclipse-zenoh releases of `tests/python/requirements-zenoh-old.txt`, oldest
/// first: the oldest 1.x on PyPI; the Zenoh of rmw_zenoh Jazzy 0.2.5 (its
/// `zenoh_cpp_vendor` bumps Zenoh to 1.4.0); the first whose Python binding has zenoh-ext's
/// AdvancedPublisher (transient local as rmw_zenoh publishes it); the newest 1.6.
pub const OLD_ZENOH_VERSIONS: [&str; 4] = ["1.0.0", "1.4.0", "1.5.1", "1.6.2"];

/// The Python interpreter of an environment holding eclipse-zenoh `version` alone (one of
/// [`OLD_ZENOH_VERSIONS`]), created on first use as [`python`]'s, or `None` with a message
/// on stderr when it cannot be made here.
///
/// # Panics
/// When `version` is not pinned in `tests/python/requirements-zenoh-old.txt`.
pub fn python_zenoh(version: &str) -> Option<PathBuf> {
    static MADE: std::sync::Mutex<Vec<(String, Result<PathBuf, String>)>> = std::sync::Mutex::new(Vec::new());
    let requirement = format!("eclipse-zenoh=={version}");
    let pinned = workspace_root().join("tests/python/requirements-zenoh-old.txt");
    let listed = std::fs::read_to_string(&pinned).is_ok_and(|s| s.lines().any(|l| l.trim() == requirement));
    assert!(listed, "{requirement} is not pinned in {}", pinned.display());
    let mut made = MADE.lock().unwrap_or_else(|e| e.into_inner());
    let result = match made.iter().find(|(v, _)| v == version) {
        Some((_, r)) => r.clone(),
        None => {
            let r = make_venv(&format!("pyvenv-zenoh-{version}"), &format!("{requirement}\n"));
            made.push((version.to_owned(), r.clone()));
            r
        }
    };
    match result {
        Ok(p) => Some(p),
        Err(why) => {
            eprintln!("skipping: no Python environment with eclipse-zenoh {version}: {why}");
            None
        }
    }
}

/// Makes (or finds up to date) the virtual environment `target/<name>` with `wanted`
/// (requirements-file text) installed; serialised across processes by a lock file.
fn make_venv(name: &str, wanted: &str) -> Result<PathBuf, String> {
    let target = target_dir();
    std::fs::create_dir_all(&target).map_err(|e| format!("{}: {e}", target.display()))?;
    let lock = File::create(target.join(format!("{name}.lock"))).map_err(|e| format!("{name}.lock: {e}"))?;
    lock.lock().map_err(|e| format!("locking {name}.lock: {e}"))?;
    let venv = target.join(name);
    let python = venv.join("bin/python");
    let stamp = venv.join("requirements.installed");
    if std::fs::read_to_string(&stamp).is_ok_and(|s| s == wanted) && python.exists() {
        return Ok(python);
    }
    let run = |cmd: &mut Command| -> Result<(), String> {
        let out = cmd.output().map_err(|e| format!("{cmd:?}: {e}"))?;
        if out.status.success() {
            Ok(())
        } else {
            Err(format!("{cmd:?} failed: {}", String::from_utf8_lossy(&out.stderr).trim()))
        }
    };
    eprintln!("creating the Python environment {} (once)", venv.display());
    run(Command::new("python3").args(["-m", "venv", "--clear"]).arg(&venv))?;
    let requirements = venv.join("requirements.txt");
    std::fs::write(&requirements, wanted).map_err(|e| format!("{}: {e}", requirements.display()))?;
    run(Command::new(&python)
        .args(["-m", "pip", "install", "--quiet", "--disable-pip-version-check", "-r"])
        .arg(&requirements))?;
    std::fs::write(&stamp, wanted).map_err(|e| format!("{}: {e}", stamp.display()))?;
    Ok(python)
}

/// Whether `unshare -n` works here (root, or user namespaces allowed), printing why not.
pub fn netns_available() -> bool {
    let ok = Command::new("unshare")
        .args(["-n", "sh", "-c", "ip link set lo up && ip route add 239.0.0.0/8 dev lo"])
        .output()
        .is_ok_and(|o| o.status.success());
    if !ok {
        eprintln!("skipping: cannot make a network namespace with a multicast route (unshare -n, ip route)");
    }
    ok
}
