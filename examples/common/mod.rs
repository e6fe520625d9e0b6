//! Arguments shared by the examples, the way the Zenoh examples' `CommonArgs` work:
//! `--config FILE` (Zenoh JSON5), then `--mode`, `--connect`, `--listen` and
//! `--no-multicast-scouting` on top. Without any, connect to `tcp/127.0.0.1:7447` (where
//! `foresight run` listens with the default config).
#![allow(dead_code)]

use anyhow::Context;
use foresight::core::scenario::Scenario;
use foresight::files::{load_scenario, LoadOptions};
use foresight::node::{Keys, Mode, ZenohSettings};
use std::path::PathBuf;

#[derive(clap::ValueEnum, Clone, Copy, Debug)]
pub enum Wai {
    Peer,
    Client,
    Router,
}

#[derive(clap::Args, Debug, Clone)]
pub struct CommonArgs {
    /// A Zenoh JSON5 configuration file.
    #[arg(short, long)]
    pub config: Option<PathBuf>,
    /// The Zenoh session mode [default: peer].
    #[arg(short, long)]
    pub mode: Option<Wai>,
    /// Endpoints to connect to (repeatable) [default: tcp/127.0.0.1:7447].
    #[arg(short = 'e', long)]
    pub connect: Vec<String>,
    /// Endpoints to listen on (repeatable).
    #[arg(short, long)]
    pub listen: Vec<String>,
    /// Disable multicast scouting.
    #[arg(long)]
    pub no_multicast_scouting: bool,
    /// The site (`foresight/SITE/...`).
    #[arg(long, default_value = "demo")]
    pub site: String,
}

impl CommonArgs {
    pub fn zenoh(&self) -> anyhow::Result<zenoh::Config> {
        let mut connect = self.connect.clone();
        if connect.is_empty() && self.config.is_none() {
            connect.push("tcp/127.0.0.1:7447".into());
        }
        let settings = ZenohSettings {
            config_file: self.config.clone(),
            mode: self.mode.map(|m| match m {
                Wai::Peer => Mode::Peer,
                Wai::Client => Mode::Client,
                Wai::Router => Mode::Router,
            }),
            connect,
            listen: self.listen.clone(),
            multicast_scouting: self.no_multicast_scouting.then_some(false),
            allow_insecure: false,
        };
        Ok(settings.to_zenoh()?)
    }

    pub fn keys(&self) -> anyhow::Result<Keys> {
        Ok(Keys::new(&self.site)?)
    }

    pub async fn open(&self) -> anyhow::Result<zenoh::Session> {
        zenoh::open(self.zenoh()?).await.map_err(|e| anyhow::anyhow!("opening the Zenoh session: {e}"))
    }
}

/// A scenario directory, or the built-in demo building when none is given.
pub fn scenario(dir: Option<&PathBuf>) -> anyhow::Result<Scenario> {
    match dir {
        Some(dir) => Ok(load_scenario(dir, &LoadOptions::default())
            .with_context(|| format!("scenario {}", dir.display()))?
            .scenario),
        None => Ok(foresight::demo::demo::demo_scenario()?),
    }
}

pub fn init_logging() {
    tracing_subscriber::fmt()
        .with_env_filter(
            tracing_subscriber::EnvFilter::try_from_default_env().unwrap_or_else(|_| "info,zenoh=warn".into()),
        )
        .with_writer(std::io::stderr)
        .init();
}
