//! `foresight run --config FILE [--connect E]... [--listen E]... [--record FILE.mcap]
//! [--foxglove HOST:PORT]`: the service, until SIGINT or SIGTERM.

use anyhow::Context;
use foresight::lcm::LcmAdapter;
use foresight::node::{self, Config};
use foresight::ros2::rmf::RmfAdapter;
use foresight::ros2::Ros2Adapter;
use std::path::PathBuf;
use std::sync::Arc;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// The configuration file (docs/interfaces.md); paths in it are relative to it.
    #[arg(long, default_value = "config/foresight.toml")]
    pub config: PathBuf,
    /// Zenoh endpoint to connect to, e.g. tcp/10.0.0.5:7447 (repeatable; replaces the file's list).
    #[arg(short = 'e', long)]
    pub connect: Vec<String>,
    /// Zenoh endpoint to listen on, e.g. tcp/0.0.0.0:7447 (repeatable; replaces the file's list).
    #[arg(short, long)]
    pub listen: Vec<String>,
    /// Record every input and output to this MCAP file (replaces `[record] file`).
    #[arg(long)]
    pub record: Option<PathBuf>,
    /// Serve the live view to Foxglove on HOST:PORT (replaces `[foxglove] listen`).
    #[arg(long, value_name = "HOST:PORT")]
    pub foxglove: Option<String>,
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let mut config = Config::from_file(&args.config)?;
    config.zenoh.override_endpoints(args.connect, args.listen);
    // Before anything is loaded or bound: no open listener without TLS, no mechanism
    // the binary lacks.
    let zenoh = config.zenoh.to_zenoh()?;
    node::security::check_zenoh(&zenoh, config.zenoh.allow_insecure)
        .with_context(|| format!("[zenoh] of {}", config.path.display()))?;
    // Signals are watched from here on: one that arrives while the scenario (and its
    // distance fields) is still being built ends the process cleanly, without serving.
    let runtime = tokio::runtime::Builder::new_multi_thread().enable_all().build()?;
    let (signalled_tx, signalled) = tokio::sync::watch::channel(false);
    // Installed here, before the loader starts: a signal at any point of the load is seen.
    let signal = {
        let _context = runtime.enter();
        shutdown_signal()
    };
    runtime.spawn(async move {
        signal.await;
        let _ = signalled_tx.send(true);
    });
    let wait_signal = |mut rx: tokio::sync::watch::Receiver<bool>| async move {
        let _ = rx.wait_for(|s| *s).await;
    };
    let (loaded_tx, loaded_rx) = tokio::sync::oneshot::channel();
    let loading = config.clone();
    std::thread::spawn(move || {
        let _ = loaded_tx.send(loading.load_site());
    });
    let loaded = runtime.block_on(async {
        tokio::select! {
            loaded = loaded_rx => Some(loaded),
            () = wait_signal(signalled.clone()) => None,
        }
    });
    let Some(loaded) = loaded else {
        tracing::info!("stopped during start-up (scenario still loading): nothing was served");
        runtime.shutdown_background();
        return Ok(());
    };
    let building = loaded.context("the scenario loader stopped")?.with_context(|| {
        format!("scenario `{}` (from {})", config.scenario_source().display(), config.path.display())
    })?;
    tracing::info!(
        site = config.site,
        scenario = %config.scenario_source().display(),
        levels = building.levels().len(),
        regions = building.regions().len(),
        objects = building.levels().iter().map(|l| l.scenario.objects.len()).sum::<usize>(),
        "scenario loaded"
    );
    let settings = config.node_settings(Arc::new(building))?;
    let recorder = start_recorder(args.record, &config)?;
    let view = match args.foxglove.as_ref().or(config.foxglove.as_ref()) {
        Some(listen) => Some(super::live::start_on(listen, &settings.building, config.foxglove_level.as_deref())?),
        None => None,
    };
    let stats = runtime.block_on(async {
        // A partition of a building waits at start-up for the other levels' tables: a
        // signal meanwhile stops it.
        let started = tokio::select! {
            predictor = node::Predictor::start(settings) => Some(predictor?),
            () = wait_signal(signalled.clone()) => None,
        };
        let Some(mut predictor) = started else { return anyhow::Ok(None) };
        if let Some(recorder) = &recorder {
            let (tap, adapter) = super::recording::hooks(recorder);
            predictor.add_input_tap(tap);
            predictor.add_adapter(adapter);
        }
        if let Some(view) = &view {
            let (tap, adapter) = super::live::hooks(view, Some(predictor.stats()));
            predictor.add_input_tap(tap);
            predictor.add_adapter(adapter);
        }
        start_adapters(&config, &mut predictor).await?;
        anyhow::Ok(Some(predictor.run(wait_signal(signalled)).await?))
    })?;
    if let Some(recorder) = recorder {
        super::recording::finish(recorder)?;
    }
    if let Some(view) = view {
        super::live::finish(view);
    }
    let Some(stats) = stats else {
        tracing::info!("stopped during start-up (waiting for the other predictors' tables): nothing was served");
        return Ok(());
    };
    let topics = [&stats.detections, &stats.ranges, &stats.interactions, &stats.robot_states];
    let rejected: u64 = topics.iter().map(|t| t.rejected()).sum();
    let other_level: u64 = topics.iter().map(|t| t.other_level).sum();
    tracing::info!(
        detections = stats.detections.received,
        beliefs = stats.beliefs_published,
        placements = stats.placements_published,
        rejected,
        other_level,
        unplaceable = stats.tracker.unplaceable,
        stale = stats.tracker.stale,
        "stopped"
    );
    Ok(())
}

/// The recorder `--record` or `[record]` asks for (the flag's file first, rotating as the
/// table says).
fn start_recorder(flag: Option<PathBuf>, config: &Config) -> anyhow::Result<Option<foresight::record::Recorder>> {
    let record = match (flag, &config.record) {
        (Some(file), r) => Some((file, r.as_ref().and_then(|r| r.rotate_bytes))),
        (None, Some(r)) => Some((r.file.clone(), r.rotate_bytes)),
        (None, None) => None,
    };
    if let (Some(_), Some(levels)) = (&record, &config.owned_levels) {
        anyhow::bail!(
            "{}: scenario.levels = {levels:?} serves part of a building, whose rounds depend on the other predictors' \
             messages, which a recording does not hold: record a predictor of the whole building (`levels = \"all\"`) or of one level",
            config.path.display()
        );
    }
    record
        .map(|(file, rotate)| super::recording::start(&file, rotate, super::recording::header_for_config(config)?))
        .transpose()
}

/// Starts the transports beside Zenoh that the config asks for (their settings checked
/// when the config was read) on the predictor's session and inputs, each reporting into
/// the node's stats.
async fn start_adapters(config: &Config, predictor: &mut node::Predictor) -> anyhow::Result<()> {
    let stats = predictor.stats();
    let reports = || Some(stats.reports());
    if let Some(ros2) = &config.ros2 {
        let adapter = Ros2Adapter::start(ros2, predictor.session(), predictor.adapter_inputs(), reports()).await?;
        predictor.add_adapter(Box::new(adapter));
    }
    if let Some(rmf) = &config.rmf {
        let levels = predictor.levels().clone();
        let adapter =
            RmfAdapter::start(rmf, predictor.session(), predictor.adapter_inputs(), reports(), &levels).await?;
        predictor.add_adapter(Box::new(adapter));
    }
    if let Some(lcm) = &config.lcm {
        let adapter = LcmAdapter::start(lcm, &config.site, predictor.adapter_inputs(), reports())?;
        predictor.add_adapter(Box::new(adapter));
    }
    Ok(())
}

/// Resolves on SIGINT (Ctrl-C) or SIGTERM. The handlers are installed when this is
/// called, not when the future is first polled: a signal that arrives any time after the
/// call is seen (call it inside the runtime's context).
pub fn shutdown_signal() -> impl std::future::Future<Output = ()> {
    #[cfg(unix)]
    {
        use tokio::signal::unix::{signal, SignalKind};
        let listen = |kind: SignalKind, name: &'static str| match signal(kind) {
            Ok(s) => Some(s),
            Err(e) => {
                tracing::warn!("cannot listen for {name}: {e}");
                None
            }
        };
        let int = listen(SignalKind::interrupt(), "SIGINT");
        let term = listen(SignalKind::terminate(), "SIGTERM");
        async move {
            tokio::select! {
                () = received(int) => tracing::info!("SIGINT: shutting down"),
                () = received(term) => tracing::info!("SIGTERM: shutting down"),
            }
        }
    }
    #[cfg(not(unix))]
    async {
        if let Err(e) = tokio::signal::ctrl_c().await {
            tracing::warn!("cannot listen for Ctrl-C: {e}");
            std::future::pending::<()>().await;
        }
        tracing::info!("SIGINT: shutting down");
    }
}

/// Resolves when `signal` is received; never without a handler.
#[cfg(unix)]
async fn received(signal: Option<tokio::signal::unix::Signal>) {
    match signal {
        Some(mut s) => {
            s.recv().await;
        }
        None => std::future::pending::<()>().await,
    }
}
