use super::*;

fn parse(text: &str) -> Result<Config, ConfigError> {
    Config::from_toml(text, Path::new("/etc/foresight/foresight.toml"))
}

#[test]
fn the_documented_file_parses() {
    let c = parse(
        r#"
site = "lab"
[scenario]
dir = "demo"
[model]
file = "interaction_model.csv"
alpha = 0.5
[zenoh]
config = ""
mode = "client"
connect = ["tcp/127.0.0.1:7447"]
listen = []
multicast_scouting = false
[node]
belief_interval_s = 5.0
person_ttl_s = 10
"#,
    )
    .unwrap();
    assert_eq!(c.site, "lab");
    assert_eq!(c.scenario_dir, Path::new("/etc/foresight/demo"));
    assert_eq!(c.model_file, Path::new("/etc/foresight/interaction_model.csv"));
    assert_eq!(c.alpha, 0.5);
    assert_eq!(c.zenoh.mode, Some(Mode::Client));
    assert_eq!(c.zenoh.connect, vec!["tcp/127.0.0.1:7447".to_string()]);
    assert_eq!(c.zenoh.config_file, None);
    assert_eq!(c.node.rounds, Rounds::Every(5.0));
    assert_eq!(c.node.tracker.person_ttl_s, 10.0);
}

#[test]
fn the_shipped_config_parses() {
    let c = Config::from_toml(include_str!("../../../../config/foresight.toml"), Path::new("config/foresight.toml"))
        .unwrap();
    assert_eq!(c.site, "demo");
    assert_eq!(c.scenario_dir, Path::new("config/demo"));
    assert_eq!(c.model_file, Path::new("config/interaction_model.csv"));
    assert_eq!(c.zenoh.mode, Some(Mode::Peer));
    assert_eq!(c.zenoh.multicast_scouting, Some(false));
    assert_eq!(c.node, NodeParams::default());
}

/// The commented values in `config/foresight.toml` are the code's defaults: every
/// commented `key = value` line, uncommented, parses to exactly the default config.
#[test]
fn the_shipped_comments_state_the_code_defaults() {
    let shipped = include_str!("../../../../config/foresight.toml");
    // Up to the first commented-out table (the optional transports' examples).
    let uncommented: String = shipped
        .lines()
        .take_while(|l| !l.starts_with("# ["))
        .map(|l| match l.strip_prefix("# ") {
            Some(rest) if rest.split_once(" = ").is_some_and(|(k, _)| !k.contains(' ')) => rest,
            _ => l,
        })
        .collect::<Vec<_>>()
        .join("\n");
    assert!(uncommented.contains("\nmax_witnesses = 4"), "every filter parameter is listed");
    assert!(uncommented.contains("\nmean_dwell_s = 120.0"), "every placement parameter is listed");
    let with = Config::from_toml(&format!("{uncommented}\npredictor_check = 0"), Path::new("x.toml"));
    assert!(with.is_err(), "unknown keys are still errors");
    let a =
        Config::from_toml(&uncommented.replace("predictor = \"paper\"", "predictor = \"filter\""), Path::new("x.toml"))
            .unwrap();
    let b = Config::from_toml("predictor = \"filter\"", Path::new("x.toml")).unwrap();
    assert_eq!(a.node, b.node, "the documented filter values are the defaults");
    let BeliefMethod::Filter(p) = a.node.method else { panic!() };
    assert_eq!(p, FilterParams::default());
    // The [node] values shown are the defaults too.
    let shown = Config::from_toml(shipped, Path::new("x.toml")).unwrap();
    assert_eq!(shown.node, NodeParams::default());
}

#[test]
fn a_config_anywhere_falls_back_to_the_builtin_building_and_model() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("foresight.toml");
    std::fs::write(&path, "").unwrap();
    let c = Config::from_file(&path).unwrap();
    assert_eq!(c.scenario_source(), Path::new("demo"));
    assert_eq!(c.load_options().model, None, "the built-in default model");
    let scenario = c.load_scenario().unwrap().scenario;
    assert!(scenario.regions.len() > 5, "the demo building");
    // A model named explicitly must exist: the error names it.
    std::fs::write(&path, "[model]\nfile = \"mine.csv\"").unwrap();
    let e = Config::from_file(&path).unwrap().load_scenario().unwrap_err().to_string();
    assert!(e.contains("mine.csv"), "{e}");
    // A scenario directory named explicitly must exist too.
    std::fs::write(&path, "[scenario]\ndir = \"lab\"").unwrap();
    let e = Config::from_file(&path).unwrap().load_scenario().unwrap_err().to_string();
    assert!(e.contains("lab"), "{e}");
}

#[test]
fn failover_and_the_people_state_are_validated_and_resolved() {
    let c = parse("[failover]\nenabled = true\nlease_s = 2.5\n[node]\npeople_state_file = \"state/p.json\"").unwrap();
    assert_eq!(c.node.failover, Some(LeadershipSettings { lease_s: 2.5, settle_s: 0.5 }));
    assert_eq!(c.node.people_state_file.as_deref(), Some(Path::new("/etc/foresight/state/p.json")));
    assert_eq!(parse("[failover]\nlease_s = 2.5").unwrap().node.failover, None, "off unless enabled");
    check_error("[failover]\nlease_s = 0.01", "failover.lease_s");
    check_error("[failover]\nsettle_s = 1e300", "failover.settle_s");
    check_error("[failover]\nlease = 1", "lease");
    // Zenoh's lease follows `lease_s` unless a Zenoh config file set its own.
    let mut z = zenoh::Config::default();
    failover_lease(&mut z, 2.5).unwrap();
    assert_eq!(z.get_json("transport/link/tx/lease").unwrap(), "2500");
    z.insert_json5("transport/link/tx/lease", "3000").unwrap();
    failover_lease(&mut z, 1.0).unwrap();
    assert_eq!(z.get_json("transport/link/tx/lease").unwrap(), "3000", "the operator's own");
}

#[test]
fn every_filter_parameter_is_settable_and_checked() {
    let c = parse("predictor = \"filter\"\n[filter]\ngate_margin_m = 0.25\nmax_witnesses = 2").unwrap();
    let BeliefMethod::Filter(p) = c.node.method else { panic!() };
    assert_eq!((p.gate_margin_m, p.max_witnesses), (0.25, 2));
    check_error("[filter]\nwitness_window_s = -1", "filter.witness_window_s");
    check_error("[filter]\nmax_witnesses = 1000", "filter.max_witnesses");
}

#[test]
fn everything_has_a_default() {
    let c = parse("").unwrap();
    assert_eq!(c.site, "demo");
    assert_eq!(c.alpha, 1.0);
    assert_eq!(c.node, NodeParams::default());
    assert_eq!(c.zenoh, ZenohSettings::default());
}

/// One case: config text and a fragment the error message must contain.
fn check_error(text: &str, expected: &str) {
    let e = parse(text).unwrap_err().to_string();
    assert!(e.contains(expected), "{e:?} does not contain {expected:?}");
    assert!(e.contains("/etc/foresight/foresight.toml"), "{e:?} does not name the file");
}

#[test]
fn bad_configs_name_the_key() {
    check_error("sit = \"demo\"", "unknown field `sit`");
    check_error("[zenoh]\nmulticast = true", "unknown field `multicast`");
    check_error("[node]\nbelief_interval = 1", "unknown field `belief_interval`");
    check_error("[zenoh]\nmode = \"server\"", "unknown variant `server`");
    check_error("[model]\nalpha = -1.0", "model.alpha");
    check_error("[node]\nbelief_interval_s = -1", "node.belief_interval_s");
    check_error("[node]\nmax_people = 0", "node.max_people");
    check_error("site = \"a/b\"", "site");
    check_error("site = ", "line 1");
    check_error("predictor = \"kalman\"", "predictor");
    check_error("[filter]\nrationality = 1", "unknown field `rationality`");
    check_error("predictor = \"filter\"\n[filter]\noutlier_weight = 2.0", "filter.outlier_weight");
    check_error(
        "predictor = \"filter\"\n[filter]\ncurrent_distance_exponent = -1.0",
        "filter.current_distance_exponent",
    );
    check_error("[scenario]\nfields = \"lazy\"", "scenario.fields");
    check_error("[node]\nstats_interval_s = 1e300", "node.stats_interval_s");
    check_error("[node]\nstats_interval_s = 1e-6", "node.stats_interval_s");
    check_error("[node]\nperson_ttl_s = 1e300", "node.person_ttl_s");
    check_error("[node]\nvisible_s = nan", "node.visible_s");
    check_error("[node]\nstamp_window_s = 0", "node.stamp_window_s");
    check_error("[node]\nbelief_interval_s = 1e300", "node.belief_interval_s");
    check_error("[node]\nbelief_interval_s = 1e-9", "node.belief_interval_s");
    check_error("[node]\nmax_id_bytes = 0", "node.max_id_bytes");
    check_error("[node]\nmax_id_bytes = 100000", "node.max_id_bytes");
    check_error("[zenoh]\nallow_insecur = true", "unknown field `allow_insecur`");
    check_error("[node]\nmax_input_keys = 0", "node.max_input_keys");
    check_error("[node]\nmax_input_keys = 2000000", "node.max_input_keys");
    check_error("[node]\nmax_input_keys = 10\nmax_declared_keys = 11", "node.max_declared_keys");
    let c = parse("[node]\nmax_input_keys = 10\nmax_declared_keys = 0").unwrap();
    assert_eq!((c.node.max_input_keys, c.node.max_declared_keys), (10, 0));
    let c = parse("[node]\nmax_id_bytes = 64\nstamp_window_s = 2.5\n[zenoh]\nallow_insecure = true").unwrap();
    assert_eq!((c.node.tracker.max_id_bytes, c.node.tracker.stamp_window_s), (64, 2.5));
    assert!(c.zenoh.allow_insecure);
}

#[test]
fn fields_are_built_upfront_unless_asked_on_first_use() {
    assert_eq!(parse("").unwrap().load_options().settings.fields, FieldBuild::Upfront);
    let c = parse("[scenario]\nfields = \"on_first_use\"").unwrap();
    assert_eq!(c.fields, FieldBuild::OnFirstUse);
    assert_eq!(c.load_options().settings.fields, FieldBuild::OnFirstUse);
    assert_eq!(c.load_options().alpha, 1.0);
}

#[test]
fn fields_are_compact_unless_asked_for_16_bits() {
    assert!(parse("").unwrap().compact_fields);
    assert!(!parse("[scenario]\ncompact_fields = false").unwrap().compact_fields);
    let e = parse("[scenario]\ncompact_fields = \"no\"").err().unwrap().to_string();
    assert!(e.contains("compact_fields"), "{e}");
}

#[test]
fn the_predictor_is_selectable_per_site() {
    assert_eq!(parse("").unwrap().node.method, BeliefMethod::Paper);
    let c = parse("predictor = \"filter\"\n[filter]\nrationality_per_m = 3.0").unwrap();
    let BeliefMethod::Filter(p) = c.node.method else { panic!("{:?}", c.node.method) };
    assert_eq!(p.rationality_per_m, 3.0);
    assert_eq!(p.outlier_weight, FilterParams::default().outlier_weight);
}

#[test]
fn recording_is_off_unless_configured_and_its_values_are_checked() {
    assert_eq!(parse("").unwrap().record, None);
    let c = parse("[record]\nfile = \"rec/node.mcap\"\nrotate_mb = 1.5").unwrap();
    let r = c.record.unwrap();
    assert_eq!(r.file, Path::new("/etc/foresight/rec/node.mcap"));
    assert_eq!(r.rotate_bytes, Some(1_500_000));
    assert_eq!(parse("[record]\nfile = \"a.mcap\"").unwrap().record.unwrap().rotate_bytes, None);
    let e = parse("[record]\nfile = \"a.mcap\"\nrotate_mb = -1").unwrap_err().to_string();
    assert!(e.contains("record.rotate_mb"), "{e}");
    let e = parse("[record]\nfile = \"\"").unwrap_err().to_string();
    assert!(e.contains("record.file"), "{e}");
}

#[test]
fn the_live_view_is_off_unless_configured_and_its_address_is_checked() {
    assert_eq!(parse("").unwrap().foxglove, None);
    assert_eq!(parse("[foxglove]").unwrap().foxglove.as_deref(), Some(DEFAULT_FOXGLOVE_LISTEN));
    let c = parse("[foxglove]\nlisten = \"[::1]:9000\"").unwrap();
    assert_eq!(c.foxglove.as_deref(), Some("[::1]:9000"));
    for bad in ["8765", "localhost", "127.0.0.1:http", "127.0.0.1:70000", ":8765"] {
        let e = parse(&format!("[foxglove]\nlisten = \"{bad}\"")).unwrap_err().to_string();
        assert!(e.contains("foxglove.listen") && e.contains(bad), "{e}");
    }
    check_error("[foxglove]\nport = 1", "unknown field `port`");
    // The shipped file's commented `[foxglove]` table states the default.
    let shipped = include_str!("../../../../config/foresight.toml");
    let table: String = shipped
        .lines()
        .skip_while(|l| *l != "# [foxglove]")
        .take_while(|l| l.starts_with("# "))
        .map(|l| l.trim_start_matches("# ").split(" #").next().unwrap_or_default().to_owned() + "\n")
        .collect();
    assert!(table.starts_with("[foxglove]\nlisten = "), "{table:?}");
    assert_eq!(parse(&table).unwrap().foxglove, parse("[foxglove]").unwrap().foxglove);
}

#[test]
fn command_line_endpoints_override_the_file() {
    let mut z = ZenohSettings { connect: vec!["tcp/127.0.0.1:1".into()], ..Default::default() };
    z.override_endpoints(vec![], vec!["tcp/127.0.0.1:2".into()]);
    assert_eq!(z.connect, vec!["tcp/127.0.0.1:1".to_string()]);
    assert_eq!(z.listen, vec!["tcp/127.0.0.1:2".to_string()]);
    z.override_endpoints(vec!["tcp/127.0.0.1:3".into()], vec![]);
    assert_eq!(z.connect, vec!["tcp/127.0.0.1:3".to_string()]);
}

#[test]
fn zenoh_config_gets_mode_endpoints_and_scouting() {
    let z = ZenohSettings::loopback(Mode::Router, vec!["tcp/127.0.0.1:0".into()], vec![]);
    let c = z.to_zenoh().unwrap();
    assert_eq!(c.get_json("mode").unwrap(), "\"router\"");
    assert_eq!(c.get_json("scouting/multicast/enabled").unwrap(), "false");
    assert!(c.get_json("listen/endpoints").unwrap().contains("tcp/127.0.0.1:0"));
    let bad = ZenohSettings { connect: vec!["not an endpoint".into()], ..Default::default() };
    assert!(matches!(bad.to_zenoh(), Err(ConfigError::Zenoh { .. })));
}

/// A site fit beside the learning state replaces the paper's exponents and the
/// configured filter; a bad value in it is an error naming the file and the key.
#[test]
fn a_site_fit_beside_the_learning_state_is_used() {
    let d = tempfile::tempdir().unwrap();
    let config = d.path().join("foresight.toml");
    std::fs::write(&config, "site = \"w\"\npredictor = \"filter\"\n[learning]\nenabled = true\n").unwrap();
    let c = Config::from_file(&config).unwrap();
    assert_eq!(c.likelihood, foresight_core::belief::LikelihoodParams::default(), "no fit yet");
    std::fs::create_dir_all(d.path().join("learned")).unwrap();
    let fit = d.path().join("learned/w.fit.toml");
    let text = "[fit]\nwalks = 3\n[likelihood]\npath_length_exponent = 1.5\nheading_exponent = 0.5\n\
                prior_exponent = 0.9\ncentre_heading_exponent = 3.0\n[filter]\nforgetting_rate_per_s = 0.5\n";
    std::fs::write(&fit, text).unwrap();
    let c = Config::from_file(&config).unwrap();
    assert_eq!(c.load_options().settings.likelihood.centre_heading_exponent, 3.0);
    assert_eq!(c.likelihood.path_length_exponent, 1.5);
    let BeliefMethod::Filter(p) = c.node.method else { panic!("{:?}", c.node.method) };
    assert_eq!(p, FilterParams { forgetting_rate_per_s: 0.5, ..FilterParams::default() });
    std::fs::write(&fit, text.replace("heading_exponent = 0.5", "heading_exponent = -1")).unwrap();
    let e = Config::from_file(&config).unwrap_err().to_string();
    assert!(e.contains("w.fit.toml") && e.contains("likelihood.heading_exponent"), "{e}");
}

#[test]
fn learning_section_is_validated_and_its_state_file_resolved() {
    let off = parse("").unwrap();
    assert_eq!(off.learning, None);
    let on = parse("site = \"ward3\"\n[learning]\nenabled = true\nweight = 0.5\n").unwrap();
    let l = on.learning.unwrap();
    assert_eq!(l.state_file, Path::new("/etc/foresight/learned/ward3.csv"));
    assert_eq!(l.settings.weight, 0.5);
    assert_eq!(l.settings.max_per_person_per_hour, LearningSettings::default().max_per_person_per_hour);
    assert!(l.settings.choose && l.settings.choice_margin_nats == 1.0, "the prior choice is on, 1 nat");
    let always = parse("[learning]\nenabled = true\nchoose = false\nchoice_margin_nats = 2.5\n").unwrap();
    let s = always.learning.unwrap().settings;
    assert_eq!((s.choose, s.choice_margin_nats), (false, 2.5));
    let file = parse("[learning]\nenabled = true\nstate_file = \"state/x.csv\"\n").unwrap();
    assert_eq!(file.learning.unwrap().state_file, Path::new("/etc/foresight/state/x.csv"));
    for (text, key) in [
        ("[learning]\nweight = -1.0\n", "learning.weight"),
        ("[learning]\nmax_per_person_per_hour = 0\n", "learning.max_per_person_per_hour"),
        ("[learning]\nmax_per_sensor_per_hour = 0\n", "learning.max_per_sensor_per_hour"),
        ("[learning]\nchoice_margin_nats = -1.0\n", "learning.choice_margin_nats"),
        ("[learning]\nchoice_margin_nats = inf\n", "learning.choice_margin_nats"),
    ] {
        let e = parse(text).unwrap_err().to_string();
        assert!(e.contains(key), "{e}");
    }
    assert!(parse("[learning]\nenable = true\n").unwrap_err().to_string().contains("enable"));
}

#[test]
fn the_transports_sections_are_typed_when_loaded_and_off_without_them() {
    let c = parse("").unwrap();
    assert_eq!((c.ros2, c.lcm, c.rmf), (None, None, None));
    let c =
        parse("[ros2]\nrobots = [\"r1\"]\nattachment = \"legacy\"\n[lcm]\nrobots = [\"l1\"]\nbeliefs = false").unwrap();
    let ros2 = c.ros2.unwrap();
    assert_eq!(ros2.robots[0].pose_topic, "/r1/amcl_pose");
    assert_eq!(ros2.attachment, foresight_adapter::settings::AttachmentFormat::Legacy);
    assert_eq!(ros2.robot_timeout_s, 10.0, "the default");
    let lcm = c.lcm.unwrap();
    assert_eq!((lcm.robots, lcm.beliefs), (vec!["l1".to_string()], false));
    assert_eq!(lcm.url, foresight_adapter::settings::UdpmUrl::default());
}

#[test]
fn bad_transport_values_fail_the_load_naming_the_key() {
    check_error("[ros2]\nrobot_timeout_s = -1", "[ros2] robot_timeout_s");
    check_error("[ros2]\nattachment = \"v0\"", "[ros2] attachment");
    check_error("[ros2]\nrobots = [\"a*\"]", "[ros2] robots[0]");
    check_error("[[ros2.robot]]\nid = \"a\"\npose_topic = \"amcl_pose\"", "[ros2] robot[0].pose_topic");
    check_error("[ros2]\ndomain = 1", "unknown field `domain`");
    check_error("[ros2]\ndomain_id = \"zero\"", "domain_id");
    check_error("[lcm]\nurl = \"udpm://1.2.3.4:7667\"", "[lcm] url");
    check_error("[lcm]\nrobots = [\"a/b\"]", "[lcm] robots");
    check_error("[lcm]\nrobot_timeout_s = 0", "[lcm] robot_timeout_s");
    check_error("[lcm]\nrobot = []", "unknown field `robot`");
    check_error("[rmf]\nfleets = []", "missing field `waypoints`");
    check_error("[rmf]\nwaypoints = \"none.csv\"", "[rmf] waypoints");
    check_error("[rmf]\nwaypoints = \"none.csv\"", "/etc/foresight/none.csv");
}

#[test]
fn the_rmf_waypoints_are_read_beside_the_config_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("foresight.toml");
    std::fs::write(dir.path().join("w.csv"), "name,x,y,level\nlobby,1,2,L1\n").unwrap();
    std::fs::write(&path, "[rmf]\nwaypoints = \"w.csv\"\nlevel = \"L1\"").unwrap();
    let rmf = Config::from_file(&path).unwrap().rmf.unwrap();
    assert_eq!(rmf.waypoints.all()[0].name, "lobby");
    assert_eq!(rmf.policy.level.as_deref(), Some("L1"));
    let error = |text: &str| {
        std::fs::write(&path, text).unwrap();
        Config::from_file(&path).unwrap_err().to_string()
    };
    let e = error("[rmf]\nwaypoints = \"w.csv\"\nlevel = \"L2\"");
    assert!(e.contains("foresight.toml") && e.contains("[rmf] level"), "{e}");
    let e = error("[rmf]\nwaypoints = \"w.csv\"\nredispatch_distance_m = -1");
    assert!(e.contains("[rmf] redispatch_distance_m"), "{e}");
    std::fs::write(dir.path().join("w.csv"), "name,x,y,level\nlobby,1.0,oops,L1\n").unwrap();
    let e = error("[rmf]\nwaypoints = \"w.csv\"");
    assert!(e.contains("foresight.toml") && e.contains("[rmf] waypoints") && e.contains("w.csv:2"), "{e}");
}

#[test]
fn a_recorded_config_runs_no_transport_and_reads_no_file_of_theirs() {
    let text = "[rmf]\nwaypoints = \"not_beside_the_recording.csv\"\n[ros2]\nrobots = [\"r1\"]\n[node]\nmax_robots = 7";
    check_error(text, "[rmf] waypoints");
    let c = Config::from_toml_without_transports(text, Path::new("/etc/foresight/foresight.toml")).unwrap();
    assert_eq!((c.ros2, c.lcm, c.rmf, c.node.max_robots), (None, None, None, 7));
    // Nor their keys: a recording of another release replays.
    let other = "[lcm]\nkey_of_another_release = 1";
    assert!(Config::from_toml_without_transports(other, Path::new("r.toml")).is_ok());
    check_error(other, "key_of_another_release");
}

#[test]
fn the_site_level_is_the_buildings_else_the_keys_else_unnamed() {
    assert_eq!(parse("").unwrap().scenario_level, None);
    let keyed = parse("[scenario]\nlevel = \"L1\"").unwrap();
    assert_eq!(keyed.scenario_level.as_deref(), Some("L1"));
    check_error("[scenario]\nlevel = \"\"", "scenario.level");
    check_error("[scenario]\nlevel = \"L1/east\"", "scenario.level");
    check_error("[scenario]\nlevel = \"L*\"", "not one key chunk");
    // (the scenario's own level, `[scenario] level`) → the site's level.
    let plain = parse("").unwrap();
    assert_eq!(plain.site_level(None).unwrap(), SiteLevels::unnamed());
    assert_eq!(plain.site_level(Some("L2")).unwrap(), SiteLevels::named("L2"));
    assert_eq!(keyed.site_level(None).unwrap(), SiteLevels::named("L1"));
    assert_eq!(keyed.site_level(Some("L1")).unwrap(), SiteLevels::named("L1"));
    let e = keyed.site_level(Some("L2")).unwrap_err().to_string();
    assert!(e.contains("scenario.level") && e.contains("`L1`") && e.contains("`L2`"), "{e}");
    assert!(e.contains("/etc/foresight/foresight.toml"), "{e}");
    // The site's map is named by it, and the node's settings carry that map.
    let dir = tempfile::tempdir().unwrap();
    foresight_testkit::write_room(dir.path());
    let path = dir.path().join("foresight.toml");
    std::fs::write(&path, "[scenario]\ndir = \".\"\nlevel = \"L1\"").unwrap();
    let room = Config::from_file(&path).unwrap();
    let settings = room.node_settings(Arc::new(room.load_site().unwrap())).unwrap();
    assert_eq!(SiteLevels::of_building(&settings.building), SiteLevels::named("L1"));
}

#[test]
fn levels_all_serves_a_whole_building_and_is_refused_beside_level_or_on_a_plain_map() {
    assert!(!parse("").unwrap().whole_building);
    assert!(parse("[scenario]\nlevels = \"all\"").unwrap().whole_building);
    check_error("[scenario]\nlevels = \"L1\"", "scenario.levels");
    check_error("[scenario]\nlevels = \"all\"\nlevel = \"L1\"", "scenario.levels");
    // On a plain map: refused when the site is loaded, naming the key and the directory.
    let dir = tempfile::tempdir().unwrap();
    foresight_testkit::write_room(dir.path());
    let path = dir.path().join("foresight.toml");
    std::fs::write(&path, "[scenario]\ndir = \".\"\nlevels = \"all\"").unwrap();
    let e = Config::from_file(&path).unwrap().load_site().unwrap_err().to_string();
    assert!(e.contains("scenario.levels") && e.contains("needs a building"), "{e}");
}

#[test]
fn a_list_of_levels_is_this_predictors_share_of_the_building() {
    let c = parse("[scenario]\nlevels = [\"L2\", \"L3\"]").unwrap();
    assert!(c.whole_building);
    assert_eq!(c.owned_levels, Some(vec!["L2".to_owned(), "L3".to_owned()]));
    assert_eq!(parse("[scenario]\nlevels = \"all\"").unwrap().owned_levels, None);
    check_error("[scenario]\nlevels = []", "scenario.levels");
    check_error("[scenario]\nlevels = [\"L2\", \"L2\"]", "scenario.levels[1]");
    check_error("[scenario]\nlevels = [\"a/b\"]", "scenario.levels[0]");
    check_error("[scenario]\nlevels = [\"L2\"]\nlevel = \"L1\"", "scenario.levels");
    // A level the building lacks: refused when the site is loaded, naming it and the file.
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("foresight.toml");
    let demo = foresight_testkit::workspace_root().join("config/demo_two_floors");
    let text = format!("[scenario]\ndir = \"{}\"\nlevels = [\"F9\"]", demo.display());
    std::fs::write(&path, text).unwrap();
    let e = Config::from_file(&path).unwrap().load_site().unwrap_err().to_string();
    assert!(e.contains("no level `F9`") && e.contains("building.yaml"), "{e}");
    let text = format!("[scenario]\ndir = \"{}\"\nlevels = [\"F1\"]", demo.display());
    std::fs::write(&path, text).unwrap();
    let part = Config::from_file(&path).unwrap().load_site().unwrap();
    let f1 = part.level_named("F1").unwrap();
    assert!(part.is_partition() && part.owns(f1) && !part.owns(1 - f1));
    assert_eq!(part.levels_without_tables(), vec![1 - f1]);
}

#[test]
fn an_rmf_level_other_than_the_sites_is_an_error_naming_it() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("foresight.toml");
    std::fs::write(dir.path().join("w.csv"), "name,x,y,level\nlobby,1,2,L1\nlab,3,4,L2\n").unwrap();
    let config = |text: &str| {
        std::fs::write(&path, text).unwrap();
        Config::from_file(&path).unwrap()
    };
    let l2 = config("[scenario]\nlevel = \"L2\"\n[rmf]\nwaypoints = \"w.csv\"\nlevel = \"L2\"");
    assert_eq!(l2.site_level(None).unwrap(), SiteLevels::named("L2"));
    let e = l2.site_level(Some("L1")).unwrap_err().to_string();
    assert!(e.contains("scenario.level"), "{e}");
    let rmf_l1 = config("[rmf]\nwaypoints = \"w.csv\"\nlevel = \"L1\"");
    assert_eq!(rmf_l1.site_level(Some("L1")).unwrap(), SiteLevels::named("L1"));
    let e = rmf_l1.site_level(Some("L2")).unwrap_err().to_string();
    assert!(e.contains("rmf.level") && e.contains("`L1`") && e.contains("`L2`") && e.contains("foresight.toml"), "{e}");
    // An unnamed site's map is whichever level [rmf] names.
    assert_eq!(rmf_l1.site_level(None).unwrap(), SiteLevels::unnamed());
}

#[test]
fn the_handover_at_portals_is_on_by_default_tunable_and_off_at_zero() {
    let handover = |text: &str| parse(text).unwrap().node.engine().handover;
    assert_eq!(handover(""), Some(foresight_engine::Handover::default()));
    let tuned = foresight_engine::Handover { radius_m: 3.0, window_s: 300.0 };
    assert_eq!(handover("[node]\nhandover_window_s = 300\nhandover_radius_m = 3"), Some(tuned));
    assert_eq!(handover("[node]\nhandover_window_s = 0"), None);
    check_error("[node]\nhandover_window_s = -1", "node.handover_window_s");
    check_error("[node]\nhandover_radius_m = 0", "node.handover_radius_m");
    check_error("[node]\nhandover_radius_m = 21", "node.handover_radius_m");
}

#[test]
fn the_live_views_level_is_a_level_name() {
    assert_eq!(parse("[foxglove]\nlevel = \"F1\"").unwrap().foxglove_level.as_deref(), Some("F1"));
    assert_eq!(parse("[foxglove]").unwrap().foxglove_level, None);
    check_error("[foxglove]\nlevel = \"\"", "foxglove.level");
    check_error("[foxglove]\nlevel = \"a/b\"", "foxglove.level");
}

#[test]
fn senders_are_put_on_levels_by_name_and_a_whole_buildings_must_exist() {
    let c = parse("[scenario.sender_levels]\ncam-up = \"F1\"\nrobot_b = \"G\"").unwrap();
    let want: std::collections::BTreeMap<String, String> =
        [("cam-up", "F1"), ("robot_b", "G")].map(|(a, b)| (a.to_owned(), b.to_owned())).into();
    assert_eq!(c.node.sender_levels, want);
    check_error("[scenario.sender_levels]\n\"a/b\" = \"F1\"", "scenario.sender_levels.a/b");
    check_error("[scenario.sender_levels]\ncam = \"\"", "scenario.sender_levels.cam");
    // On a whole building a level it lacks is an error naming the sender's key; on one
    // level, another name is a floor another predictor serves.
    let dir = tempfile::tempdir().unwrap();
    let root = foresight_testkit::workspace_root().join("config/demo_two_floors");
    let path = dir.path().join("foresight.toml");
    let text =
        format!("[scenario]\ndir = \"{}\"\nlevels = \"all\"\n[scenario.sender_levels]\ncam = \"F7\"", root.display());
    std::fs::write(&path, text).unwrap();
    let whole = Config::from_file(&path).unwrap();
    let e = whole.node_settings(Arc::new(whole.load_site().unwrap())).err().unwrap().to_string();
    assert!(e.contains("scenario.sender_levels.cam") && e.contains("`F7`") && e.contains("`G`, `F1`"), "{e}");
}

#[test]
fn a_ros2_robot_may_not_ride_lifts_its_wait_pose_names_no_level() {
    let ros2 = "[ros2]\nrobots = [\"r1\", \"r2\"]";
    check_error(&format!("[placement]\nlift_robots = [\"r2\"]\n{ros2}"), "placement.lift_robots");
    let e = parse(&format!("[placement]\nlift_robots = [\"*\"]\n{ros2}")).unwrap_err().to_string();
    assert!(e.contains("ROS 2 robot `r1`") && e.contains("by id"), "{e}");
    // Robots of other transports may, and a recording's config (its transports unread) too.
    let c = parse(&format!("[placement]\nlift_robots = [\"z1\", \"tinyRobot.r1\"]\n{ros2}")).unwrap();
    assert!(c.node.lift_robots.admits("z1") && !c.node.lift_robots.admits("r1"));
    let text = format!("[placement]\nlift_robots = [\"*\"]\n{ros2}");
    assert!(Config::from_toml_without_transports(&text, Path::new("rec.toml")).is_ok());
}

#[test]
fn the_prior_is_given_the_last_region_unless_the_object_is_asked_for() {
    assert!(!parse("").unwrap().node.engine().prior_given_object);
    assert!(!parse("prior = \"region\"").unwrap().node.engine().prior_given_object);
    assert!(parse("prior = \"object\"").unwrap().node.engine().prior_given_object);
    check_error("prior = \"class\"", "`prior`");
    check_error("prior = \"class\"", "\"region\" or \"object\"");
}
