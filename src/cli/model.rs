//! `foresight model show|export FILE|reset --config FILE`: the interaction counts a site
//! has learned online (`[learning]` in the config).

use anyhow::Context;
use foresight::core::model::LearnedModel;
use foresight::core::prior_choice::PriorChoice;
use foresight::files::csv_tables::format_counts;
use foresight::node::learning_state::{choice_file, load_choice, load_state, save_state, NodeLearning};
use foresight::node::Config;
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(subcommand)]
    pub action: Action,
    /// The configuration file; its `[learning]` section names the state file.
    #[arg(long, default_value = "config/foresight.toml", global = true)]
    pub config: PathBuf,
}

#[derive(clap::Subcommand, Debug)]
pub enum Action {
    /// The learned counts, the configured ones and the posterior's most likely next class per class.
    Show,
    /// Writes the posterior's counts (weight × configured + learned, whole counts) as an
    /// `interaction_model.csv`.
    Export { file: PathBuf },
    /// Forgets everything learned (the state file is emptied, the prior choice removed).
    Reset,
    /// Fits Eq. 6's exponents and the goal filter's parameters to a scenario directory's
    /// own walks (`train_trajectories.csv`, else `trajectories.csv`), or to the walks of a
    /// recording (`--from`), by maximum likelihood of the goals they reached, and prints
    /// the fit as TOML (docs/interfaces.md, "Site fit").
    Fit(FitArgs),
}

#[derive(clap::Args, Debug)]
#[command(group(clap::ArgGroup::new("walks").required(true).args(["dir", "from"])))]
pub struct FitArgs {
    /// The scenario directory.
    pub dir: Option<PathBuf>,
    /// Fit on the walks of this recording (`run --record`: each person's detections
    /// between two interactions) on its recorded building and model, instead of DIR;
    /// repeat for a rotated recording's files, in order.
    #[arg(long = "from", value_name = "FILE.mcap", conflicts_with = "dir")]
    pub from: Vec<PathBuf>,
    /// Write the fit to FILE instead of printing it.
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
    /// Write the fit into the learning state of `--config` (`learned/SITE.fit.toml` beside
    /// the state file), where `foresight run` reads it at start.
    #[arg(long, conflicts_with = "out")]
    pub install: bool,
    /// Add-α smoothing of the interaction model counts.
    #[arg(long, default_value_t = 1.0)]
    pub alpha: f64,
    /// A goal filter parameter the fit starts from, as in `[filter]` (repeatable).
    #[arg(long = "filter", value_name = "KEY=VALUE")]
    pub filter: Vec<String>,
}

pub fn run(args: Args) -> anyhow::Result<()> {
    if let Action::Fit(fit) = &args.action {
        let install = if fit.install {
            let config = Config::from_toml_without_transports(
                &std::fs::read_to_string(&args.config)
                    .with_context(|| format!("cannot read {}", args.config.display()))?,
                &args.config,
            )?;
            let learning = config.learning.with_context(|| {
                format!("{}: learning is not enabled (`[learning] enabled = true`)", args.config.display())
            })?;
            Some(foresight::node::learning_state::fit_file(&learning.state_file))
        } else {
            fit.out.clone()
        };
        return run_fit(fit, install);
    }
    let config = Config::from_file(&args.config)?;
    let learning: NodeLearning = config
        .node_learning()?
        .with_context(|| format!("{}: learning is not enabled (`[learning] enabled = true`)", config.path.display()))?;
    let observed = load_state(&learning.state_file)?;
    let mut model = LearnedModel::new(learning.configured.clone(), learning.settings.weight, learning.alpha)?;
    model.set_observed(observed.clone());
    match args.action {
        Action::Show => {
            println!("site {}: state file {}", config.site, learning.state_file.display());
            println!(
                "learned {} transitions; configured {} (weight {}), α = {}",
                observed.total(),
                learning.configured.total(),
                learning.settings.weight,
                learning.alpha
            );
            let choice_path = choice_file(&learning.state_file);
            match (learning.settings.choose, load_choice(&choice_path)?) {
                (false, _) => println!("prior: the posterior (no choice: `[learning] choose = false`)"),
                (true, None) => println!("prior: the configured model (no walk scored yet; {})", choice_path.display()),
                (true, Some(c)) => {
                    let lead = c.totals[1] - c.totals[0];
                    let choice =
                        PriorChoice::from_totals(c.totals.clone(), c.walks, learning.settings.choice_margin_nats);
                    let using = if choice.chosen() == 0 { "the configured model" } else { "the posterior" };
                    println!(
                        "prior: {using} — over {} walks the posterior scored {lead:+.2} nats against the configured model (margin {})",
                        c.walks, learning.settings.choice_margin_nats
                    );
                }
            }
            println!("\nlearned counts:");
            print!("{}", format_counts(&observed));
            let m = model.model([]);
            println!("\nmost likely next class (posterior):");
            for from in m.vocabulary() {
                let best = m
                    .vocabulary()
                    .iter()
                    .map(|to| (to, m.transition(from, to)))
                    .max_by(|a, b| a.1.total_cmp(&b.1).then(b.0.cmp(a.0)));
                if let Some((to, p)) = best {
                    println!("  {from:<16} → {to:<16} {p:.3}");
                }
            }
        }
        Action::Export { file } => {
            std::fs::write(&file, format_counts(&model.combined_counts()))
                .with_context(|| format!("cannot write {}", file.display()))?;
            println!("wrote {} ({} transitions learned)", file.display(), observed.total());
        }
        Action::Reset => {
            save_state(&learning.state_file, &Default::default())?;
            let choice = choice_file(&learning.state_file);
            match std::fs::remove_file(&choice) {
                Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
                    return Err(e).with_context(|| format!("cannot remove {}", choice.display()))
                }
                _ => {}
            }
            println!("reset {} (forgot {} transitions)", learning.state_file.display(), observed.total());
        }
        Action::Fit(_) => unreachable!("handled before the configuration is read"),
    }
    Ok(())
}

/// `model fit DIR` (or `--from FILE.mcap`): the interaction model learned from the walks
/// (as `eval` learns it), then both fits under its priors.
fn run_fit(args: &FitArgs, out: Option<PathBuf>) -> anyhow::Result<()> {
    use foresight::eval::learn::{site_model, DEFAULT_WEIGHT};
    use foresight::files::{load_scenario, LoadOptions};
    let options = LoadOptions { alpha: args.alpha, ..LoadOptions::default() };
    let (mut loaded, walks, source, what, notes) = match &args.dir {
        None => {
            let (loaded, walks, summary) = super::recording::walks_from(&args.from, &options)?;
            let files: Vec<String> = args.from.iter().map(|f| f.display().to_string()).collect();
            let what = format!("--from {}", files.join(" --from "));
            (loaded, walks.trajectories(), files.join(", "), what, summary)
        }
        Some(dir) => {
            let mut loaded = load_scenario(dir, &options)?;
            match super::common::site_training(dir, &mut loaded, args.alpha)? {
                Some((walks, _)) => {
                    let source = dir.join(super::common::TRAIN_TRAJECTORIES).display().to_string();
                    // The site's model is learned from these walks already.
                    let fit = fit_on(args, &loaded, &walks, source, &dir.display().to_string(), &[])?;
                    return write_fit(&fit, &out);
                }
                None => {
                    let path = dir.join("trajectories.csv");
                    let text = std::fs::read_to_string(&path).with_context(|| {
                        format!(
                            "cannot read {} (nor {}): no walks to fit on",
                            path.display(),
                            super::common::TRAIN_TRAJECTORIES
                        )
                    })?;
                    let walks = foresight::files::trajectories::parse_trajectories(&path, &text, &loaded.scenario)?;
                    (loaded, walks, path.display().to_string(), dir.display().to_string(), Vec::new())
                }
            }
        }
    };
    let model = site_model(&loaded.scenario, loaded.counts.clone(), DEFAULT_WEIGHT, args.alpha, &walks)?;
    loaded.scenario.set_model(model);
    let fit = fit_on(args, &loaded, &walks, source, &what, &notes)?;
    write_fit(&fit, &out)
}

/// Both fits on `walks`, under the priors of `loaded`'s model: the fit and the text
/// `model fit` writes (`what` names the walks' origin in its first line; `notes` follow it
/// as comments, so that the text stays TOML).
fn fit_on(
    args: &FitArgs,
    loaded: &foresight::files::Loaded,
    walks: &[foresight::core::trajectory::Trajectory],
    source: String,
    what: &str,
    notes: &[String],
) -> anyhow::Result<(foresight::eval::fit::SiteFit, String)> {
    let start = super::common::filter_params(&args.filter)?;
    let s = &loaded.scenario;
    let fit = foresight::eval::fit::fit_site(s, s.priors(), walks, start, source);
    let notes: String = notes.iter().map(|n| format!("# {n}\n")).collect();
    let text = format!(
        "# foresight model fit {what}: Eq. 6 ([likelihood]) and the goal filter ([filter]) fitted to {} walks\n{notes}{}",
        fit.fit.walks,
        toml::to_string(&fit)?
    );
    Ok((fit, text))
}

/// Prints the fit, or writes it to `out` and says so.
fn write_fit((fit, text): &(foresight::eval::fit::SiteFit, String), out: &Option<PathBuf>) -> anyhow::Result<()> {
    match out {
        Some(file) => {
            if let Some(dir) = file.parent().filter(|d| !d.as_os_str().is_empty()) {
                std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
            }
            std::fs::write(file, text).with_context(|| format!("cannot write {}", file.display()))?;
            println!(
                "wrote {}: {} walks; mean log-probability of the goal, belief {:.3} → {:.3}, filter {:.3} → {:.3}",
                file.display(),
                fit.fit.walks,
                fit.fit.belief_log_likelihood_paper,
                fit.fit.belief_log_likelihood,
                fit.fit.filter_log_likelihood_start,
                fit.fit.filter_log_likelihood
            );
        }
        None => print!("{text}"),
    }
    Ok(())
}
