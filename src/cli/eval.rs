//! `foresight eval [DIR... | --from FILE.mcap...] [--json FILE] [--plots DIR] [--quick]`: the
//! paper's benchmark, on the built-in floors, on scenario directories, or on the walks of a
//! site's own recording.

use anyhow::Context;
use foresight::core::scenario::HeadingTerm;
use foresight::eval::behaviour::default_behaviour;
use foresight::eval::behaviour::Behaviour;
use foresight::eval::behaviour::{training_counts, training_counts_with_seed, TRAINING_SEED};
use foresight::eval::learn::{LearnSettings, DEFAULT_CURVE_BIN, DEFAULT_WEIGHT};
use foresight::eval::methods::{
    learned_methods, reference_and_fitted_methods, standard_methods, BayesCeiling, FilterMethod, Learned,
    LearnedCeiling, Method, ObjectsByRegion, RegionsMethod, SiteTrained,
};
use foresight::eval::plot::{belief_plot, learning_plot, noise_plot};
use foresight::eval::report::{PAPER_LEAD_S, PAPER_TABLE1};
use foresight::eval::runner::{run_learning, Behaviours};
use foresight::eval::sweep::{best, grid, sweep, training_floors, NOISY_P, SITE_SWEEP_SEED_OFFSET};
use foresight::eval::walk::GoalChoice;
use foresight::eval::{run, BenchConfig, FloorSource, Progress, Report};
use foresight::files::building::PortalCosts;
use foresight::files::csv_tables::{format_counts, parse_counts};
use foresight::files::scenario::load_generated;
use foresight::files::trajectories::parse_trajectories;
use foresight::files::{load_scenario, LoadOptions};
use foresight::sim::{builtin_floors, generate_floor, FloorKind};
use indicatif::{ProgressBar, ProgressStyle};
use std::fmt::Write as _;
use std::path::PathBuf;
use std::time::Instant;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Scenario directories (their `trajectories.csv` and `interaction_model.csv` are used
    /// when present); default: the 10 built-in floors.
    pub dirs: Vec<PathBuf>,
    /// Score on the walks of this recording (`run --record`: each person's detections
    /// between two interactions) on its recorded building and model, instead of DIRS;
    /// repeat for a rotated recording's files, in order.
    #[arg(long = "from", value_name = "FILE.mcap", conflicts_with_all = ["dirs", "sweep_filter"])]
    pub from: Vec<PathBuf>,
    /// With `--from`: train on the walks of this recording of the same building (another
    /// day), as a directory's `train_trajectories.csv` trains: the interaction model of every
    /// row, trajectory-hmm and the -fitted rows. Repeat for a rotated recording's files.
    #[arg(long = "train-from", value_name = "FILE.mcap", requires = "from")]
    pub train_from: Vec<PathBuf>,
    /// Write the results as JSON (docs/interfaces.md shape).
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Write SVG plots (Fig. 8 noise sweep, Fig. 9 belief evolution) into this directory.
    #[arg(long)]
    pub plots: Option<PathBuf>,
    /// CI mode: two floors, fewer trajectories and noise levels.
    #[arg(long)]
    pub quick: bool,
    /// Add-α smoothing of the interaction model counts (docs/method.md §2: 1).
    #[arg(long, default_value_t = 1.0)]
    pub alpha: f64,
    /// Seed of every random draw.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Write the learned default model (161 transitions sampled from the true behaviour)
    /// to FILE and exit; `config/interaction_model.csv` is this file.
    #[arg(long, value_name = "FILE")]
    pub write_training_model: Option<PathBuf>,
    /// Run the goal filter's parameter sweep and print the grid, best first, and the best
    /// point as a `[filter]` table, instead of the benchmark: on the training floors (never
    /// the test floors), or with DIRS on those sites' maps, with walks drawn with seed
    /// `--seed` + 1000 (never the test walks of `--seed`; `--walks`, `--behaviour` apply)
    #[arg(long)]
    pub sweep_filter: bool,
    /// Which object of the sampled goal class a test walk goes to: `nearest` (the typical
    /// transition, default) or `uniform` (any object of the class).
    #[arg(long, value_enum, default_value_t = GoalChoiceArg::Nearest)]
    pub goal_choice: GoalChoiceArg,
    /// Add the `bayes-ceiling` row: the exact posterior under the benchmark's own
    /// generator, the best accuracy any method can reach on these walks (docs/evaluation/filter.md).
    #[arg(long)]
    pub ceiling: bool,
    /// Prequential learning: the test walks of all floors form one stream (round-robin
    /// over the floors); each is predicted by `<method>-learned` with the model learned
    /// from the walks before it, then its transition is learned. Adds `learning_curve`.
    #[arg(long)]
    pub learn: bool,
    /// Weight of the configured model's counts in the learned Dirichlet posterior.
    #[arg(long, default_value_t = DEFAULT_WEIGHT, value_name = "W")]
    pub learn_weight: f64,
    /// Also learn each floor's own region-to-region habits, with the class-level prior
    /// worth C transitions in their posterior (docs/evaluation/habits.md); 0 learns classes only.
    #[arg(long, default_value_t = 0.0, value_name = "C")]
    pub learn_regions: f64,
    /// Predict each floor's next walk with whichever of the configured model and the
    /// learned posterior has predicted its finished walks better, as the service does
    /// (docs/evaluation/habits.md); `false` always predicts with the learned posterior.
    #[arg(long, default_value_t = true, action = clap::ArgAction::Set, value_name = "BOOL")]
    pub learn_choice: bool,
    /// How much better (in nats of the finished walks' log-likelihood) the learned posterior
    /// must have predicted than the configured model before the choice takes it: the
    /// service's `[learning] choice_margin_nats` (docs/evaluation/habits.md).
    #[arg(long, default_value_t = foresight::core::prior_choice::DEFAULT_MARGIN_NATS, value_name = "NATS")]
    pub learn_choice_margin: f64,
    /// Draw the built-in floors' test walks from this behaviour table (`from,to,count`,
    /// e.g. `config/behaviour-office.csv`); the predictors' model stays the default one.
    #[arg(long, value_name = "FILE")]
    pub behaviour: Option<PathBuf>,
    /// Where θ_opt points: `path` (1 m along the walked shortest path, the paper's reading,
    /// default) or `ring` (the cells 1 m away in sight nearest the goal: independent of
    /// how 8-connected shortest paths tie; docs/method.md §4).
    #[arg(long, value_enum, default_value_t = HeadingArg::Path)]
    pub heading: HeadingArg,
    /// Test walks per floor (default 30, the paper's; on a whole building 400).
    #[arg(long, value_name = "N")]
    pub walks: Option<usize>,
    /// On a whole building: the mean wait for a lift, seconds (a ride costs (wait + per
    /// level × levels) × walking speed, as metres of walking).
    #[arg(long, default_value_t = PortalCosts::default().lift_wait_s)]
    pub lift_wait_s: f64,
    /// On a whole building: a lift's ride time per level, seconds.
    #[arg(long, default_value_t = PortalCosts::default().lift_s_per_level)]
    pub lift_s_per_level: f64,
    /// Seed of the 161 transitions of the `--behaviour` table that train the
    /// `<method>-site-trained` reference of `--learn` (another seed: another sample of the
    /// same size, to see how much the reference itself varies).
    #[arg(long, value_name = "SEED", default_value_t = TRAINING_SEED)]
    pub site_seed: u64,
    /// A goal filter parameter, as in `[filter]` of `foresight.toml` (e.g.
    /// `--filter outlier_weight=0.01`); repeat for several. The others keep their defaults.
    #[arg(long = "filter", value_name = "KEY=VALUE")]
    pub filter: Vec<String>,
}

#[derive(clap::ValueEnum, Clone, Copy, Debug)]
pub enum HeadingArg {
    Path,
    Ring,
}

#[derive(clap::ValueEnum, Clone, Copy, Debug)]
pub enum GoalChoiceArg {
    Nearest,
    Uniform,
}

/// A bar in the style of every long run of this command.
fn progress_bar(template: &str) -> ProgressBar {
    ProgressBar::new(0)
        .with_style(ProgressStyle::with_template(template).expect("valid template").progress_chars("=> "))
}

/// indicatif behind the library's progress trait.
struct Bar(ProgressBar);

impl Progress for Bar {
    fn set_total(&self, n: u64) {
        self.0.set_length(n);
    }
    fn advance(&self, n: u64) {
        self.0.inc(n);
    }
}

pub fn run_cmd(args: Args) -> anyhow::Result<()> {
    let behaviour = default_behaviour();
    if let Some(file) = &args.write_training_model {
        std::fs::write(file, format_counts(&training_counts(&behaviour)))
            .with_context(|| format!("cannot write {}", file.display()))?;
        return Ok(());
    }
    let started = Instant::now();
    let mut options = LoadOptions { alpha: args.alpha, ..LoadOptions::default() };
    options.settings.heading = match args.heading {
        HeadingArg::Path => HeadingTerm::PathLookahead,
        HeadingArg::Ring => HeadingTerm::SightRing,
    };
    let test_behaviour = match &args.behaviour {
        Some(file) => {
            let text = std::fs::read_to_string(file).with_context(|| format!("cannot read {}", file.display()))?;
            Behaviour::new(&parse_counts(file, &text)?)
        }
        None => behaviour.clone(),
    };
    if args.sweep_filter {
        return run_sweep(&args, &test_behaviour, &options, started);
    }
    // Whole Open-RMF buildings: the benchmark across levels.
    let buildings: Vec<PathBuf> = args.dirs.iter().filter_map(|d| super::building::whole_building(d)).collect();
    if !buildings.is_empty() {
        anyhow::ensure!(
            buildings.len() == args.dirs.len(),
            "give either whole buildings or scenario directories (DIR@LEVEL for one level)"
        );
        return run_buildings(&args, &buildings, &options, &test_behaviour, started);
    }
    let (sources, trained) = floor_sources(&args, &options)?;
    let config = bench_config(&args);
    let params = super::common::filter_params(&args.filter)?;
    let mut methods = standard_methods(params);
    methods.extend(reference_and_fitted_methods(params));
    if args.ceiling {
        methods.push(Box::new(BayesCeiling { behaviour: test_behaviour.clone(), choice: config.goal_choice }));
        methods.push(Box::new(LearnedCeiling { choice: config.goal_choice }));
        methods.push(Box::new(ObjectsByRegion));
    }
    let learning = learning_methods(&args, params, &test_behaviour, &config, &mut methods)?;
    let bar = progress_bar("{spinner} evaluating [{bar:30}] {pos}/{len} trajectories ({elapsed})");
    let floors = if learning.is_none() && args.behaviour.is_none() {
        run(sources, &behaviour, &methods, &config, &Bar(bar.clone()))
    } else {
        let behaviours = Behaviours { test: &test_behaviour, training: &behaviour };
        run_learning(sources, behaviours, &methods, &config, learning.as_ref(), &Bar(bar.clone()))
    };
    bar.finish_and_clear();
    for f in floors.iter().filter(|f| f.test.is_empty()) {
        tracing::warn!(
            floor = f.name.as_str(),
            "no test walk: no object on this floor has a next class in the test behaviour with an object \
             in another region that can be walked to (at least 2 m away); its rows score nothing"
        );
    }
    if floors.iter().all(|f| f.test.is_empty()) {
        anyhow::bail!("no floor gave a test walk: nothing to evaluate (see the warnings above)");
    }
    let report = Report {
        methods: methods.iter().map(|m| m.name().to_string()).collect(),
        noise_levels: config.noise_levels.clone(),
        floors,
    };
    print!("{}", table(&report));
    print!("{}", thirds_table(&report));
    print!("{}", training_note(&report, &trained));
    if report.learning() {
        print!("{}", curve_table(&report));
    }
    println!("run time: {:.1} s", started.elapsed().as_secs_f64());
    write_outputs(&args, &report)
}

/// The floors to evaluate: a recording's walks (`--from`, trained on `--train-from`), the
/// built-in floors, or scenario directories; with what each row trained on.
fn floor_sources(args: &Args, options: &LoadOptions) -> anyhow::Result<(Vec<FloorSource>, Vec<Option<String>>)> {
    Ok(if !args.from.is_empty() {
        let (loaded, walks, summary) = super::recording::walks_from(&args.from, options)?;
        for line in summary {
            println!("{line}");
        }
        let name = site_name(&args.from[0]);
        let mut loaded = loaded;
        let (training, note) = if args.train_from.is_empty() {
            (None, None)
        } else {
            let (walks, note) = super::recording::training_from(&args.train_from, &args.from[0], &mut loaded, options)?;
            (Some(walks), Some(note))
        };
        let source =
            FloorSource { name, scenario: loaded.scenario, trajectories: Some(walks.trajectories()), training };
        (vec![source], vec![note])
    } else if args.dirs.is_empty() {
        (builtin(args.quick, options)?, Vec::new())
    } else {
        external(&args.dirs, options, true)?.into_iter().unzip()
    })
}

/// The benchmark's settings from the command line.
fn bench_config(args: &Args) -> BenchConfig {
    let mut config = if args.quick { BenchConfig::quick() } else { BenchConfig::full() };
    config.seed = args.seed;
    if let Some(n) = args.walks {
        config.test_per_floor = n;
    }
    config.goal_choice = match args.goal_choice {
        GoalChoiceArg::Nearest => GoalChoice::Nearest,
        GoalChoiceArg::Uniform => GoalChoice::Uniform,
    };
    config
}

/// With `--learn`, the learning rows (and with `--behaviour`, the site-trained references)
/// added to `methods`, and the learning's settings.
fn learning_methods(
    args: &Args,
    params: foresight::core::filter::FilterParams,
    test_behaviour: &Behaviour,
    config: &BenchConfig,
    methods: &mut Vec<Box<dyn Method>>,
) -> anyhow::Result<Option<LearnSettings>> {
    if !args.learn {
        return Ok(None);
    }
    let configured = foresight::files::scenario::default_model_counts().clone();
    methods.extend(learned_methods(params));
    if args.ceiling {
        methods.push(Box::new(Learned::new(Box::new(LearnedCeiling { choice: config.goal_choice }))));
    }
    if args.behaviour.is_some() {
        // The reference: the same methods with a model trained on 161 transitions of
        // the walks' own behaviour, as the default model was on the default behaviour.
        let site = training_counts_with_seed(test_behaviour, args.site_seed);
        let bases: Vec<Box<dyn Method>> =
            vec![Box::new(RegionsMethod { observed: true }), Box::new(FilterMethod { observed: true, params })];
        for base in bases {
            methods.push(Box::new(SiteTrained::new(base, site.clone(), args.alpha)));
        }
        if args.ceiling {
            methods.push(Box::new(SiteTrained::new(
                Box::new(LearnedCeiling { choice: config.goal_choice }),
                site.clone(),
                args.alpha,
            )));
        }
    }
    let mut settings = LearnSettings::new(configured, args.learn_weight, args.alpha)?;
    if !(args.learn_regions.is_finite() && args.learn_regions >= 0.0) {
        anyhow::bail!("--learn-regions must be a finite number ≥ 0, not {}", args.learn_regions);
    }
    settings.region_concentration = (args.learn_regions > 0.0).then_some(args.learn_regions);
    settings.choose = args.learn_choice;
    if !(args.learn_choice_margin.is_finite() && args.learn_choice_margin >= 0.0) {
        anyhow::bail!("--learn-choice-margin must be a finite number ≥ 0, not {}", args.learn_choice_margin);
    }
    settings.choice_margin_nats = args.learn_choice_margin;
    Ok(Some(settings))
}

/// The JSON (`--json`) and the figures (`--plots`).
fn write_outputs(args: &Args, report: &Report) -> anyhow::Result<()> {
    if let Some(file) = &args.json {
        let text = serde_json::to_string_pretty(&report.to_json())?;
        std::fs::write(file, text + "\n").with_context(|| format!("cannot write {}", file.display()))?;
    }
    if let Some(dir) = &args.plots {
        std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
        let write = |name: &str, svg: String| {
            let p = dir.join(name);
            std::fs::write(&p, svg).with_context(|| format!("cannot write {}", p.display()))
        };
        write("fig8_noise.svg", noise_plot(report))?;
        if let Some(svg) = belief_plot(report) {
            write("fig9_belief.svg", svg)?;
        }
        if let Some(svg) = learning_plot(report, DEFAULT_CURVE_BIN) {
            write("learning_curve.svg", svg)?;
        }
    }
    Ok(())
}

/// `eval` on whole buildings (module [`super::building`]).
fn run_buildings(
    args: &Args,
    buildings: &[PathBuf],
    options: &LoadOptions,
    behaviour: &Behaviour,
    started: Instant,
) -> anyhow::Result<()> {
    let walks = args.walks.unwrap_or(if args.quick { 60 } else { 400 });
    let costs = PortalCosts {
        lift_wait_s: args.lift_wait_s,
        lift_s_per_level: args.lift_s_per_level,
        ..PortalCosts::default()
    };
    let mut results = Vec::new();
    for file in buildings {
        results.push(super::building::eval(file, options, costs, behaviour, walks, args.seed)?);
    }
    if let Some(path) = &args.json {
        std::fs::write(path, serde_json::to_string_pretty(&serde_json::json!({"buildings": results}))?)
            .with_context(|| format!("cannot write {}", path.display()))?;
    }
    eprintln!("done in {:.1} s", started.elapsed().as_secs_f64());
    Ok(())
}

/// A recording's floor is named by its file.
fn site_name(file: &std::path::Path) -> String {
    file.file_stem().map_or_else(|| file.display().to_string(), |n| n.to_string_lossy().into_owned())
}

/// The built-in floors (all 10, or one office and one home with `--quick`).
fn builtin(quick: bool, options: &LoadOptions) -> anyhow::Result<Vec<FloorSource>> {
    let mut floors = builtin_floors();
    if quick {
        let home = floors.iter().position(|f| f.1 == FloorKind::Home).unwrap_or(0);
        floors = vec![floors[0].clone(), floors[home].clone()];
    }
    floors
        .into_iter()
        .map(|(name, kind, seed)| {
            let floor = generate_floor(kind, seed);
            let loaded = load_generated(&name, &floor, options)?;
            Ok(FloorSource { name, scenario: loaded.scenario, trajectories: None, training: None })
        })
        .collect()
}

/// `--sweep-filter`: on the training floors, or on the given sites' maps with walks drawn
/// apart from their test walks (their `trajectories.csv`, if any, is left for the test).
fn run_sweep(args: &Args, behaviour: &Behaviour, options: &LoadOptions, started: Instant) -> anyhow::Result<()> {
    let (floors, seed, what) = if args.dirs.is_empty() {
        let floors = training_floors()
            .into_iter()
            .map(|(name, kind, seed)| {
                let loaded = load_generated(&name, &generate_floor(kind, seed), options)?;
                Ok(FloorSource { name, scenario: loaded.scenario, trajectories: None, training: None })
            })
            .collect::<anyhow::Result<Vec<_>>>()?;
        (floors, args.seed, format!("{} training floors", training_floors().len()))
    } else {
        let floors: Vec<FloorSource> = external(&args.dirs, options, false)?.into_iter().map(|(f, _)| f).collect();
        let seed = args.seed + SITE_SWEEP_SEED_OFFSET;
        let what =
            format!("{} site floor(s), walks of seed {seed} (the test walks are seed {})", floors.len(), args.seed);
        (floors, seed, what)
    };
    let walks = args.walks.unwrap_or(BenchConfig::full().test_per_floor);
    let points = grid();
    let bar = progress_bar("{spinner} sweeping the grid [{bar:30}] {pos}/{len} trajectories ({elapsed})");
    let mut results = sweep(floors, behaviour, &points, seed, walks, &Bar(bar.clone()));
    bar.finish_and_clear();
    results.sort_by(|a, b| b.objective().total_cmp(&a.objective()));
    println!("goal-filter sweep on {what}, {walks} walks a floor, objective = mean(accuracy p=0, p={NOISY_P})");
    println!(
        "{:>6} {:>6} {:>6} {:>6} {:>6}   {:>9} {:>9} {:>9}",
        "β", "κ", "w", "d", "v_max", "acc p=0", "acc p=0.6", "objective"
    );
    for r in &results {
        let p = &r.params;
        println!(
            "{:>6.2} {:>6.2} {:>6.2} {:>6.2} {:>6.2}   {:>9.3} {:>9.3} {:>9.3}",
            p.rationality_per_m,
            p.heading_exponent,
            p.outlier_weight,
            p.current_distance_exponent,
            p.max_speed_mps,
            r.accuracy_clean,
            r.accuracy_noisy,
            r.objective()
        );
    }
    if let Some(b) = best(&results) {
        let p = &b.params;
        println!("best, as the [filter] table of foresight.toml (with predictor = \"filter\"):");
        println!(
            "[filter]\nrationality_per_m = {:?}\nheading_exponent = {:?}\noutlier_weight = {:?}\ncurrent_distance_exponent = {:?}\nmax_speed_mps = {:?}",
            p.rationality_per_m, p.heading_exponent, p.outlier_weight, p.current_distance_exponent, p.max_speed_mps
        );
    }
    println!("run time: {:.1} s", started.elapsed().as_secs_f64());
    Ok(())
}

/// Scenario directories, with their own trajectories when they have them and
/// `with_trajectories` asks for them (a site sweep draws walks of its own: it leaves the
/// files to the test, unread). A directory with `train_trajectories.csv` trains on it
/// ([`super::common::site_training`]); the second of each pair says what it trained.
fn external(
    dirs: &[PathBuf],
    options: &LoadOptions,
    with_trajectories: bool,
) -> anyhow::Result<Vec<(FloorSource, Option<String>)>> {
    dirs.iter()
        .map(|dir| {
            let mut loaded = load_scenario(dir, options)?;
            let path = dir.join("trajectories.csv");
            let trajectories = if with_trajectories && path.exists() {
                let text = std::fs::read_to_string(&path).with_context(|| format!("cannot read {}", path.display()))?;
                Some(parse_trajectories(&path, &text, &loaded.scenario)?)
            } else {
                None
            };
            let site =
                if with_trajectories { super::common::site_training(dir, &mut loaded, options.alpha)? } else { None };
            let (training, note) = site.map_or((None, None), |(t, note)| (Some(t), Some(note)));
            let name = dir.file_name().map_or_else(|| dir.display().to_string(), |n| n.to_string_lossy().into_owned());
            Ok((FloorSource { name, scenario: loaded.scenario, trajectories, training }, note))
        })
        .collect()
}

/// Which rows trained on what, per floor.
fn training_note(r: &Report, trained: &[Option<String>]) -> String {
    let mut s = String::from(
        "
Training: ",
    );
    if trained.iter().all(Option::is_none) {
        s.push_str(
            "trajectory-hmm and the -fitted rows on walks sampled from the built-in behaviour (disjoint from the test \
             walks); the interaction model is the configured one; the other rows do not train\n",
        );
        return s;
    }
    s.push_str("the other rows do not train; per floor:\n");
    for (f, note) in r.floors.iter().zip(trained) {
        let what = note.as_deref().unwrap_or("no train_trajectories.csv: trajectory-hmm and the -fitted rows on walks sampled from the built-in behaviour");
        let _ = writeln!(s, "  {}: {what}", f.name);
    }
    s
}

/// Clean accuracy per third of each walk's duration.
fn thirds_table(r: &Report) -> String {
    let mut s = String::from("\nAccuracy by third of the walk (perfect observations)\n");
    let _ = writeln!(s, "{:<26} {:>7} {:>7} {:>7}", "method", "first", "middle", "last");
    for (m, name) in r.methods.iter().enumerate() {
        let _ = writeln!(
            s,
            "{:<26} {:>7.3} {:>7.3} {:>7.3}",
            name,
            r.third(m, 0).accuracy,
            r.third(m, 1).accuracy,
            r.third(m, 2).accuracy
        );
    }
    s
}

/// The prequential learning curves: clean accuracy per bin of transitions learned.
fn curve_table(r: &Report) -> String {
    let mut s = String::new();
    let curves: Vec<_> = (0..r.methods.len()).map(|m| r.learning_curve(m, DEFAULT_CURVE_BIN)).collect();
    let _ =
        writeln!(s, "\nLearning curve: clean accuracy of the walks at stream positions [n, n + {DEFAULT_CURVE_BIN})");
    let _ = write!(s, "{:<34}", "method \\ n");
    for p in curves.first().into_iter().flatten() {
        let _ = write!(s, " {:>6}", p.transitions);
    }
    let _ = writeln!(s);
    for (name, curve) in r.methods.iter().zip(&curves) {
        let _ = write!(s, "{name:<34}");
        for p in curve {
            let _ = write!(s, " {:>6.3}", p.summary.accuracy);
        }
        let _ = writeln!(s);
    }
    s
}

/// Table 1 with the paper's figures beside ours, then the human-like set, Fig. 8, Fig. 9
/// and the robot lead.
fn table(r: &Report) -> String {
    let mut s = String::new();
    table1(r, &mut s);
    human_like(r, &mut s);
    fig8(r, &mut s);
    fig9_and_weakness(r, &mut s);
    lead(r, &mut s);
    s
}

/// The floors' summary line and Table 1, the paper's figures in brackets.
fn table1(r: &Report, s: &mut String) {
    let objects: usize = r.floors.iter().map(|f| f.objects * f.test.len()).sum();
    let regions: usize = r.floors.iter().map(|f| f.regions * f.test.len()).sum();
    let n = r.test_trajectories().max(1);
    let _ = writeln!(
        s,
        "{} floors, {} test trajectories, on average {:.0} objects in {:.1} regions per trajectory",
        r.floors.len(),
        r.test_trajectories(),
        objects as f64 / n as f64,
        regions as f64 / n as f64
    );
    let _ = writeln!(s, "\nTable 1 (perfect observations, shortest paths)       ours (paper)");
    let _ = writeln!(s, "{:<22} {:>14} {:>14} {:>16} {:>7}", "method", "accuracy", "top 5 %", "distance [m]", "n");
    for (m, name) in r.methods.iter().enumerate() {
        let o = r.clean(m);
        let paper = PAPER_TABLE1.iter().find(|p| p.0 == name);
        let p = |f: fn(&(&str, f64, f64, f64)) -> f64| paper.map_or("   ".into(), |x| format!("({:.2})", f(x)));
        let _ = writeln!(
            s,
            "{:<22} {:>6.3} {:>7} {:>6.3} {:>7} {:>7.2} {:>8} {:>7}",
            name,
            o.accuracy,
            p(|x| x.1),
            o.top5,
            p(|x| x.2),
            o.distance_m,
            p(|x| x.3),
            o.predictions
        );
    }
}

/// The human-like walks' rows (when the report has them).
fn human_like(r: &Report, s: &mut String) {
    if r.human_trajectories() > 0 {
        let _ = writeln!(
            s,
            "\nHuman-like trajectories ({} walks: smoothed, speed and heading noise, pause)",
            r.human_trajectories()
        );
        for (m, name) in r.methods.iter().enumerate() {
            let o = r.human(m);
            let _ = writeln!(
                s,
                "{:<22} {:>6.3} {:>15.3} {:>15.2} {:>16}",
                name, o.accuracy, o.top5, o.distance_m, o.predictions
            );
        }
    }
}

/// Fig. 8: accuracy and distance per false-observation probability.
fn fig8(r: &Report, s: &mut String) {
    let _ = writeln!(s, "\nFig. 8: accuracy / distance [m] with false-observation probability p");
    let _ = write!(s, "{:<6}", "p");
    for name in &r.methods {
        let _ = write!(s, " {:>20}", name);
    }
    let _ = writeln!(s);
    for (l, p) in r.noise_levels.iter().enumerate() {
        let _ = write!(s, "{:<6.1}", p);
        for m in 0..r.methods.len() {
            let o = r.noise(l, m);
            let _ = write!(s, " {:>12.3} / {:>5.2}", o.accuracy, o.distance_m);
        }
        let _ = writeln!(s);
    }
}

/// Fig. 9's convergence and the known weakness of Sec. 6 (two goals on one path).
fn fig9_and_weakness(r: &Report, s: &mut String) {
    let _ = writeln!(s, "\nFig. 9: fraction of the trajectory when the true goal is first / finally the most likely");
    for (m, name) in r.methods.iter().enumerate() {
        let c = r.convergence(m);
        let _ = writeln!(
            s,
            "{:<22} first {:.2}  stays {:.2}  never {:.2}  unchanged once found {:.2}",
            name, c.mean_first, c.mean_stays, c.never, c.stable_once_found
        );
    }
    let _ = writeln!(
        s,
        "\nKnown weakness (Sec. 6): {} of {} walks pass another region on the way; accuracy there / elsewhere",
        r.same_path_trajectories(),
        r.test_trajectories()
    );
    for (m, name) in r.methods.iter().enumerate() {
        let _ =
            writeln!(s, "{:<26} {:.3} / {:.3}", name, r.same_path(m, true).accuracy, r.same_path(m, false).accuracy);
    }
}

/// Sec. 5.4: the robot's lead over the person, for the paper's method and the others.
fn lead(r: &Report, s: &mut String) {
    let l = r.lead();
    let _ = writeln!(
        s,
        "\nSec. 5.4: robot lead {:.1} s mean, {:.1} s median (paper {PAPER_LEAD_S} s); robot first in {:.0} % of {} runs\n          mean arrival: person {:.1} s, robot {:.1} s; person starts inside the zone in {:.0} %",
        l.mean_lead_s,
        l.median_lead_s,
        100.0 * l.robot_first,
        l.trajectories,
        l.mean_person_s,
        l.mean_robot_s,
        100.0 * l.person_starts_inside
    );
    for name in r.methods.iter().filter(|n| n.as_str() != "regions-observed") {
        if let Some(l) = r.lead_of(name) {
            let _ = writeln!(
                s,
                "          with {name}: lead {:.1} s mean, {:.1} s median; robot first in {:.0} %",
                l.mean_lead_s,
                l.median_lead_s,
                100.0 * l.robot_first
            );
        }
    }
}
