//! `foresight run` as a process: bad configs exit 2 naming the key; SIGTERM stops it cleanly.

use super::harness::*;
use crate::util::{foresight, stderr, write_scenario};
use foresight::node::Mode;
use std::time::Duration;

fn write_config(dir: &std::path::Path, extra: &str, listen: &str) -> std::path::PathBuf {
    let model = concat!(env!("CARGO_MANIFEST_DIR"), "/config/interaction_model.csv");
    let text = format!(
        "site = \"{SITE}\"\n{extra}\n[scenario]\ndir = \".\"\n[model]\nfile = \"{model}\"\n[zenoh]\nlisten = [\"{listen}\"]\n"
    );
    let path = dir.join("foresight.toml");
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn a_typo_in_the_config_is_an_error_naming_the_key() {
    let dir = tempfile::tempdir().unwrap();
    write_scenario(dir.path());
    let config = write_config(dir.path(), "belief_intervall_s = 1.0", "tcp/127.0.0.1:0");
    let out = foresight(&["run", "--config", config.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    let err = stderr(&out);
    assert!(err.contains("unknown field `belief_intervall_s`") && err.contains("foresight.toml"), "{err}");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_service_answers_and_stops_cleanly_on_sigterm() {
    let dir = tempfile::tempdir().unwrap();
    write_scenario(dir.path());
    let ep = endpoint(free_port());
    let config = write_config(dir.path(), "", &ep);
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_foresight"))
        .args(["run", "--config", config.to_str().unwrap()])
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // The service may take a moment to load and listen: retry the session until it connects.
    let client = within(20.0, "connect to the service", async {
        loop {
            let config =
                foresight::node::ZenohSettings::loopback(Mode::Peer, vec![], vec![ep.clone()]).to_zenoh().unwrap();
            if let Ok(s) = zenoh::open(config).await {
                let replies = s.get(keys().regions()).timeout(Duration::from_secs(1)).await.unwrap();
                if let Ok(reply) = replies.recv_async().await {
                    if reply.result().is_ok() {
                        return s;
                    }
                }
                s.close().await.unwrap();
            }
            tokio::time::sleep(Duration::from_millis(200)).await;
        }
    })
    .await;
    let status = std::process::Command::new("kill").args(["-TERM", &child.id().to_string()]).status().unwrap();
    assert!(status.success());
    let exit = within(10.0, "exit after SIGTERM", async {
        loop {
            if let Some(s) = child.try_wait().unwrap() {
                return s;
            }
            tokio::time::sleep(Duration::from_millis(50)).await;
        }
    })
    .await;
    assert!(exit.success(), "{exit:?}");
    let mut err = String::new();
    std::io::Read::read_to_string(child.stderr.as_mut().unwrap(), &mut err).unwrap();
    assert!(err.contains("SIGTERM") && err.contains("stopped"), "{err}");
    client.close().await.unwrap();
}
