//! `foresight render DIR [--pose X,Y,THETA] [--last-object ID] --out FILE.svg|FILE.png`,
//! and `foresight render --from FILE.mcap [--every 1s] --out DIR/`: one PNG per interval
//! of a recording (regions shaded by the people's summed probability, people, robots and
//! their targets, as the recording had them at the end of each interval).

use super::common::{last_region, parse_pose, ScenarioArgs};
use super::recording::scenario_of;
use anyhow::{bail, Context};
use foresight::core::scenario::Scenario;
use foresight::core::tracking::RobotObs;
use foresight::engine::Robots;
use foresight::node::Config;
use foresight::proto;
use foresight::record::{Event, InputKind, Recording};
use foresight::render::{Rasterizer, Scene};
use prost::Message as _;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Scenario directory (`demo`: the built-in building); not with `--from`.
    #[arg(required_unless_present = "from", conflicts_with = "from")]
    pub dir: Option<PathBuf>,
    /// Interaction model counts (from,to,count); default: the scenario's own, else the built-in one.
    #[arg(long, conflicts_with = "from")]
    pub model: Option<PathBuf>,
    /// Draw the belief for a person at X,Y,THETA.
    #[arg(long, allow_hyphen_values = true, conflicts_with = "from")]
    pub pose: Option<String>,
    #[arg(long, conflicts_with = "from")]
    pub last_object: Option<String>,
    /// On a whole building (every level drawn side by side): the level of `--pose`
    /// (default: the building's first); `--last-object ID@LEVEL` names another level's.
    #[arg(long, conflicts_with = "from")]
    pub level: Option<String>,
    /// A recording (MCAP) to draw, one PNG per `--every` into the directory `--out`.
    #[arg(long)]
    pub from: Option<PathBuf>,
    /// With `--from`: the interval between pictures (`1s`, `500ms`, `2.5s`).
    #[arg(long, default_value = "1s", requires = "from")]
    pub every: String,
    /// The picture: PNG when the name ends in `.png`, SVG otherwise; with `--from`, a directory.
    #[arg(long)]
    pub out: PathBuf,
}

pub fn run(args: Args) -> anyhow::Result<()> {
    if let Some(file) = &args.from {
        let every = parse_interval(&args.every)?;
        return from_recording(file, every, &args.out);
    }
    let dir = args.dir.clone().context("a scenario directory is needed")?;
    let scenario =
        ScenarioArgs { dir, model: args.model.clone(), alpha: 1.0, geodesic_regions: false, geodesic_placement: false };
    let bytes = match super::building::whole_building(&scenario.dir) {
        Some(file) => super::building::render(&file, &args, &scenario.options())?,
        None => one_map(&args, &scenario)?,
    };
    std::fs::write(&args.out, bytes).with_context(|| format!("{}: cannot write", args.out.display()))?;
    println!("wrote {}", args.out.display());
    Ok(())
}

/// The picture of one map (a scenario directory, or a building's level alone).
fn one_map(args: &Args, scenario: &ScenarioArgs) -> anyhow::Result<Vec<u8>> {
    anyhow::ensure!(args.level.is_none(), "--level is for a whole building; DIR@LEVEL draws a building's level alone");
    let loaded = scenario.load()?;
    let s = &loaded.scenario;
    let last = last_region(args.last_object.as_deref(), s)?;
    let scene = match &args.pose {
        Some(p) => {
            let pose = parse_pose(p, s)?;
            Scene::of_belief(s, &pose, &s.belief(&pose, last))
        }
        None => Scene::default(),
    };
    Ok(if is_png(&args.out) {
        Rasterizer::new().png(s, &scene)?
    } else {
        foresight::render::scene_svg(s, &scene, true).into_bytes()
    })
}

/// Whether the picture `out` is a PNG (its name ends in `.png`); SVG otherwise.
pub(super) fn is_png(out: &Path) -> bool {
    out.extension().is_some_and(|e| e.eq_ignore_ascii_case("png"))
}

/// `1s`, `500ms`, `2.5s`, `2` (seconds): positive and at most a day.
fn parse_interval(text: &str) -> anyhow::Result<f64> {
    let t = text.trim();
    let (number, scale) = if let Some(n) = t.strip_suffix("ms") {
        (n, 1e-3)
    } else if let Some(n) = t.strip_suffix('s') {
        (n, 1.0)
    } else if let Some(n) = t.strip_suffix("min") {
        (n, 60.0)
    } else {
        (t, 1.0)
    };
    match number.trim().parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 && v * scale <= 86_400.0 => Ok(v * scale),
        _ => bail!("--every `{text}`: expected a positive interval such as 1s, 500ms or 2.5s (at most a day)"),
    }
}

/// How long a person stays in the picture after their last belief, seconds (as in the live view).
const PERSON_SHOWN_S: f64 = 3.0;

/// What the recording says at a moment.
#[derive(Default)]
struct Seen {
    people: BTreeMap<String, (proto::GoalBelief, f64)>,
    robots: BTreeMap<String, (Option<proto::Pose2D>, Option<proto::Placement>)>,
}

impl Seen {
    /// Robots no longer present.
    fn forget(&mut self, gone: Vec<String>) {
        for id in gone {
            self.robots.remove(&id);
        }
    }

    fn scene(&self, s: &Scenario, at: f64, start: f64) -> Scene {
        let people = self.people.values().filter(|(_, t)| at - t <= PERSON_SHOWN_S).map(|(b, _)| b);
        let robots = self.robots.iter().map(|(id, (pose, placement))| (id.as_str(), pose.as_ref(), placement.as_ref()));
        let mut scene = Scene::of_messages(s, people, robots);
        scene.title = Some(format!("t = {:.1} s", at - start));
        scene
    }
}

fn from_recording(file: &Path, every: f64, out: &Path) -> anyhow::Result<()> {
    let recording = Recording::open(file)?;
    let config_path = file.with_file_name("<recorded foresight.toml>");
    let config = Config::from_toml_without_transports(&recording.header.config_toml, &config_path)?;
    let mut options = config.load_options();
    options.model = None;
    let scenario = scenario_of(&recording.header, &options)?;
    if !recording.has_outputs {
        tracing::warn!(file = %file.display(), "the recording holds no beliefs or placements (`foresight replay --out` computes them)");
    }
    std::fs::create_dir_all(out).with_context(|| format!("{}: cannot create the directory", out.display()))?;
    let Some(start) = recording.events.iter().find_map(Event::time) else {
        bail!("{}: the recording holds no events to draw", file.display());
    };
    let rasterizer = Rasterizer::new();
    let (mut seen, mut now, mut next, mut written) = (Seen::default(), start, start + every, 0usize);
    // The presence of robots without a token (ROS 2, LCM, Open-RMF: their leases), decided
    // as the engine decides it.
    let mut leased = Robots::new(usize::MAX);
    let mut write = |seen: &Seen, at: f64| -> anyhow::Result<()> {
        let path = out.join(format!("frame-{written:04}.png"));
        let png = rasterizer.png(&scenario, &seen.scene(&scenario, at, start))?;
        std::fs::write(&path, png).with_context(|| format!("{}: cannot write", path.display()))?;
        written += 1;
        Ok(())
    };
    for e in &recording.events {
        if let Some(t) = e.time() {
            // Every interval that ended before this event is drawn as it stood.
            while t > next {
                seen.forget(leased.expire(next));
                write(&seen, next)?;
                next += every;
            }
            now = now.max(t);
        }
        match e {
            Event::Input { kind: InputKind::RobotState, payload, received, .. } => {
                if let Ok(state) = proto::RobotState::decode(&payload[..]) {
                    if let Ok(obs) = RobotObs::try_from(state.clone()) {
                        let _ = leased.observe(obs, 0, *received);
                    }
                    seen.robots.entry(state.robot_id).or_default().0 = state.pose;
                }
            }
            Event::RobotAlive { robot_id, alive: false, .. } => {
                seen.robots.remove(robot_id);
            }
            Event::RobotLease { robot_id, lease_s, .. } => {
                // An ended lease ends the robot's presence at once.
                let ended = !(lease_s.is_finite() && *lease_s > 0.0);
                if leased.set_lease(robot_id, *lease_s).is_ok() && ended {
                    seen.robots.remove(robot_id);
                }
            }
            Event::Belief { key, payload } => {
                let b = proto::GoalBelief::decode(&payload[..])
                    .with_context(|| format!("{}: a belief on `{key}`", file.display()))?;
                seen.people.insert(b.person_id.clone(), (b, now));
            }
            Event::Placement { key, payload } => {
                let p = proto::Placement::decode(&payload[..])
                    .with_context(|| format!("{}: a placement on `{key}`", file.display()))?;
                let robot = p.robot_id.clone();
                seen.robots.entry(robot).or_default().1 = Some(p);
            }
            _ => {}
        }
    }
    seen.forget(leased.expire(now));
    write(&seen, now)?;
    println!("wrote {written} pictures ({every} s apart) to {}", out.display());
    Ok(())
}
