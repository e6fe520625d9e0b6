//! Test support shared by foresight's crates (a dev-dependency only).
//!
//! - [`free_port`]: a free TCP port on loopback.
//! - [`python`]: the interpreter of a virtual environment holding the third-party
//!   reference implementations the tests cross-check against (`tests/python/requirements.txt`,
//!   pinned), created under `target/pyvenv` on first use. Returns `None`, after printing why,
//!   where python3 or the package registry is missing, so that such tests skip with a message.
//! - [`netns_available`]: whether this process may make a network namespace (`unshare -n`),
//!   for LCM multicast tests, which never run on a real interface.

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
    match PYTHON.get_or_init(make_venv) {
        Ok(p) => Some(p.clone()),
        Err(why) => {
            eprintln!("skipping: no Python reference environment: {why}");
            None
        }
    }
}

fn make_venv() -> Result<PathBuf, String> {
    let requirements = workspace_root().join("tests/python/requirements.txt");
    let wanted = std::fs::read_to_string(&requirements).map_err(|e| format!("{}: {e}", requirements.display()))?;
    let target = target_dir();
    std::fs::create_dir_all(&target).map_err(|e| format!("{}: {e}", target.display()))?;
    let lock = File::create(target.join("pyvenv.lock")).map_err(|e| format!("pyvenv.lock: {e}"))?;
    lock.lock().map_err(|e| format!("locking pyvenv.lock: {e}"))?;
    let venv = target.join("pyvenv");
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
    eprintln!("creating the Python reference environment in {} (once)", venv.display());
    run(Command::new("python3").args(["-m", "venv", "--clear"]).arg(&venv))?;
    run(Command::new(&python)
        .args(["-m", "pip", "install", "--quiet", "--disable-pip-version-check", "-r"])
        .arg(&requirements))?;
    std::fs::write(&stamp, &wanted).map_err(|e| format!("{}: {e}", stamp.display()))?;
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
