//! The benchmark as CI runs it: `foresight eval --quick` through the binary, checking the
//! JSON shape of docs/interfaces.md and the paper's ordering of the methods.

use crate::util::*;

const METHODS: [&str; 5] =
    ["regions-observed", "regions-unobserved", "objects-observed", "objects-unobserved", "trajectory-hmm"];

#[test]
fn quick_benchmark_has_the_interfaces_shape_and_the_papers_ordering() {
    let d = tempfile::tempdir().unwrap();
    let json = d.path().join("eval.json");
    let plots = d.path().join("plots");
    let o = foresight(&["eval", "--quick", "--json", &path_str(&json), "--plots", &path_str(&plots)]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).contains("Table 1"), "{}", stdout(&o));
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();

    let acc = |m: &str| v["methods"][m]["accuracy"].as_f64().unwrap();
    let top5 = |m: &str| v["methods"][m]["top5"].as_f64().unwrap();
    for m in METHODS {
        let row = &v["methods"][m];
        for key in ["accuracy", "top5", "distance_m"] {
            let x = row[key].as_f64().unwrap_or_else(|| panic!("{m}.{key} missing: {row}"));
            assert!(x.is_finite() && x >= 0.0, "{m}.{key} = {x}");
        }
        assert!(row["predictions"].as_u64().unwrap() > 100, "{m}: {row}");
        assert!(acc(m) <= top5(m) + 1e-12, "{m}: accuracy above top 5 %");
    }
    // The paper's central claims: activity regions beat single objects and trajectories.
    assert!(acc("regions-observed") > acc("objects-observed"), "{}", v["methods"]);
    assert!(acc("regions-unobserved") > acc("objects-unobserved"), "{}", v["methods"]);
    assert!(acc("regions-observed") > acc("trajectory-hmm"), "{}", v["methods"]);
    // Objects over trajectories holds here for top 5 % (the paper: 0.68 vs 0.57); on plain
    // accuracy the two are close on our floors (docs/evaluation/paper.md explains), so it is not asserted.
    assert!(top5("objects-observed") > top5("trajectory-hmm"), "{}", v["methods"]);

    let noise = v["noise"].as_array().unwrap();
    assert!(noise.len() >= 2 * METHODS.len());
    for n in noise {
        assert!(n["p"].is_f64() && n["method"].is_string() && n["accuracy"].is_f64(), "{n}");
    }
    let p = &v["placement"];
    assert!(p["mean_lead_s"].is_f64() && p["trajectories"].as_u64().unwrap() > 0, "{p}");
    let scenarios = v["scenarios"].as_array().unwrap();
    assert_eq!(scenarios.len(), 2);
    assert!(scenarios.iter().all(|s| s["regions"].as_u64().unwrap() > 5 && s["methods"].is_object()));
    for f in ["fig8_noise.svg", "fig9_belief.svg"] {
        assert!(std::fs::read_to_string(plots.join(f)).unwrap().starts_with("<svg"), "{f}");
    }
}

#[test]
fn external_scenario_uses_its_trajectories_and_names_bad_lines() {
    let d = scenario_dir();
    // table_1 (left of the wall) → bed_1 (right of it), through the door at the top.
    let rows = "trajectory_id,t,x,y,theta,start_object,goal_object\n\
                a,0,1.5,2.0,1.57,table_1,bed_1\na,1,1.5,3.0,1.57,table_1,bed_1\n\
                a,2,2.5,3.5,0.0,table_1,bed_1\na,3,3.5,3.0,-1.57,table_1,bed_1\na,4,4.0,2.0,-1.57,table_1,bed_1\n";
    std::fs::write(d.path().join("trajectories.csv"), rows).unwrap();
    let json = d.path().join("e.json");
    let o = foresight(&["eval", &path_str(d.path()), "--json", &path_str(&json)]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(v["scenarios"][0]["trajectories"], 1);
    assert_eq!(v["methods"]["regions-observed"]["predictions"], 4);
    // Two regions, the table's excluded: the bed is the only candidate left.
    assert_eq!(v["methods"]["regions-observed"]["accuracy"], 1.0);

    std::fs::write(
        d.path().join("trajectories.csv"),
        "trajectory_id,t,x,y,theta,start_object,goal_object\na,0,1,1,0,,sofa_9\n",
    )
    .unwrap();
    let o = foresight(&["eval", &path_str(d.path())]);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(e.contains("trajectories.csv") && e.contains("line 2") && e.contains("sofa_9"), "{e}");
}

/// The `bayes-ceiling` row is the exact posterior under the benchmark's own generator: no
/// method may beat it, with or without false observations (Bayes optimality; the margins
/// are large, so sampling noise of the quick set cannot flip it).
#[test]
fn no_method_beats_the_bayes_ceiling() {
    let d = tempfile::tempdir().unwrap();
    let json = d.path().join("eval.json");
    let o = foresight(&["eval", "--quick", "--ceiling", "--json", &path_str(&json)]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let methods = v["methods"].as_object().unwrap();
    let ceiling = methods["bayes-ceiling"]["accuracy"].as_f64().unwrap();
    for (name, row) in methods.iter().filter(|(n, _)| *n != "bayes-ceiling") {
        assert!(row["accuracy"].as_f64().unwrap() < ceiling, "{name} above the ceiling {ceiling}: {row}");
    }
    let noise = v["noise"].as_array().unwrap();
    let at = |p: f64, m: &str| {
        noise.iter().find(|n| n["p"].as_f64() == Some(p) && n["method"] == m).map(|n| n["accuracy"].as_f64().unwrap())
    };
    for n in noise.iter().filter(|n| n["method"] != "bayes-ceiling") {
        let p = n["p"].as_f64().unwrap();
        let best = at(p, "bayes-ceiling").expect("the ceiling at every noise level");
        assert!(n["accuracy"].as_f64().unwrap() <= best + 1e-12, "{n} above the ceiling {best}");
    }
}

/// `--filter KEY=VALUE` reaches the goal filter and nothing else; the defaults spelled out
/// change nothing; an unknown key, a value out of range and a missing `=` are named.
#[test]
fn filter_options_set_the_goal_filter_alone_and_bad_ones_are_named() {
    let d = tempfile::tempdir().unwrap();
    let run = |name: &str, extra: &[&str]| -> serde_json::Value {
        let json = d.path().join(name);
        let mut args = vec!["eval", "--quick", "--json", json.to_str().unwrap()];
        args.extend_from_slice(extra);
        let o = foresight(&args);
        assert!(o.status.success(), "{}", stderr(&o));
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap()
    };
    let plain = run("plain.json", &[]);
    let spelled = run("spelled.json", &["--filter", "heading_exponent=3.0", "--filter", "outlier_weight = 0.05"]);
    assert_eq!(plain["methods"], spelled["methods"]);
    // Outlier weight 1: every likelihood is 1, so the filter's belief is its prior.
    let flat = run("flat.json", &["--filter", "outlier_weight=1"]);
    for (name, row) in plain["methods"].as_object().unwrap() {
        if name == "regions-filter-fitted-noisy" {
            // Fitted from the flag's start: on noisy walks the search reaches the same
            // maximum from w = 1 as from the default, so the row may stay.
            continue;
        }
        if name.starts_with("regions-filter") {
            assert_ne!(row, &flat["methods"][name], "{name} must change");
        } else {
            assert_eq!(row, &flat["methods"][name], "{name} must not change");
        }
    }
    for (args, named) in [
        (["--filter", "no_such_key=1"], "no_such_key"),
        (["--filter", "outlier_weight=2"], "outlier_weight"),
        (["--filter", "current_distance_exponent"], "KEY=VALUE"),
        (["--filter", "heading_exponent=abc"], "heading_exponent=abc"),
    ] {
        let mut all = vec!["eval", "--quick"];
        all.extend_from_slice(&args);
        let o = foresight(&all);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        assert!(stderr(&o).contains(named), "{args:?}: {}", stderr(&o));
    }
}

/// `eval DIR --sweep-filter`: the sweep runs on the site's own map, with walks drawn apart
/// from the test walks (its `trajectories.csv` is left for the test), and prints its best
/// point — the first row — as a `[filter]` table the configuration reads back.
#[test]
fn a_site_sweep_prints_its_best_point_as_a_filter_table() {
    let d = scenario_dir();
    std::fs::write(
        d.path().join("trajectories.csv"),
        "trajectory_id,t,x,y,theta,start_object,goal_object\na,0,1.5,2.0,1.57,table_1,bed_1\n",
    )
    .unwrap();
    let o = foresight(&["eval", &path_str(d.path()), "--sweep-filter", "--walks", "3"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    assert!(out.contains("1 site floor(s), walks of seed 1001 (the test walks are seed 1)"), "{out}");
    let table = &out[out.find("\n[filter]\n").expect("a [filter] table") + 1..];
    let table: String = table.lines().take_while(|l| !l.starts_with("run time")).collect::<Vec<_>>().join("\n");
    let parsed: toml::Table = toml::from_str(&table).unwrap_or_else(|e| panic!("{e}: {table}"));
    let best: foresight::core::filter::FilterParams =
        parsed["filter"].clone().try_into().unwrap_or_else(|e| panic!("{e}: {table}"));
    let first_row: Vec<f64> =
        out.lines().nth(2).unwrap().split_whitespace().take(5).map(|x| x.parse().unwrap()).collect();
    let shown = [
        best.rationality_per_m,
        best.heading_exponent,
        best.outlier_weight,
        best.current_distance_exponent,
        best.max_speed_mps,
    ];
    for (a, b) in first_row.iter().zip(shown) {
        assert!((a - b).abs() < 0.006, "first row {first_row:?} vs [filter] {shown:?}");
    }
}

/// `--site-seed` draws the site-trained reference from another sample of the same table:
/// the `-site-trained` rows change, every other row stays as it was.
#[test]
fn the_site_seed_moves_only_the_site_trained_reference() {
    let d = tempfile::tempdir().unwrap();
    let run = |seed: &str| -> serde_json::Value {
        let json = d.path().join(format!("site-{seed}.json"));
        let o = foresight(&[
            "eval",
            "--quick",
            "--learn",
            "--behaviour",
            concat!(env!("CARGO_MANIFEST_DIR"), "/config/behaviour-ward.csv"),
            "--site-seed",
            seed,
            "--json",
            json.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap()
    };
    let (a, b) = (run("161"), run("162"));
    let mut moved = 0;
    for (name, row) in a["methods"].as_object().unwrap() {
        if name.ends_with("-site-trained") {
            moved += usize::from(row != &b["methods"][name]);
        } else {
            assert_eq!(row, &b["methods"][name], "{name} must not depend on --site-seed");
        }
    }
    assert!(moved > 0, "no site-trained row moved: {}", a["methods"]);
}

/// Three exits in the test room: `a` top left, `b` bottom left, `c` top right (through the
/// door). The configured model ties `a → b` and `a → c`; three training walks go `a → c`.
fn three_exits(dir: &std::path::Path, with_training: bool) {
    write_scenario(dir);
    let exit = |id: &str, x: f64, y: f64| {
        format!("  - id: {id}_1\n    class: {id}\n    x: {x}\n    y: {y}\n    size: {{width: 0.2, depth: 0.2}}\n")
    };
    let objects = format!("objects:\n{}{}{}", exit("a", 0.5, 3.5), exit("b", 0.5, 0.5), exit("c", 4.5, 3.5));
    std::fs::write(dir.join("objects.yaml"), objects).unwrap();
    std::fs::write(dir.join("interaction_model.csv"), "from,to,count\na,b,1\na,c,1\n").unwrap();
    let walk = |id: &str| (0..4).map(|i| format!("{id},{i},{},3.5,0.0,a_1,c_1\n", 1.0 + i as f64)).collect::<String>();
    let header = "trajectory_id,t,x,y,theta,start_object,goal_object\n";
    std::fs::write(dir.join("trajectories.csv"), format!("{header}{}", walk("test"))).unwrap();
    if with_training {
        let rows: String = ["w1", "w2", "w3"].iter().map(|id| walk(id)).collect();
        std::fs::write(dir.join("train_trajectories.csv"), format!("{header}{rows}")).unwrap();
    }
}

/// With `train_trajectories.csv` the interaction model learns the site's walks: the
/// configured counts (a → b 1, a → c 1) at weight 0.25 plus three walks a → c, α = 1, make
/// c the prior's choice (4.25 against 1.25); without the file b and c tie and the lower
/// region id, b's, wins. `prior-only` is therefore right at every prediction with the file
/// and at none without it. The rules and the -fitted rows are in every table, and
/// `model fit` writes a TOML fit of the three walks.
#[test]
fn a_site_trains_on_its_own_walks_and_fits_them() {
    let run = |with_training: bool| {
        let d = tempfile::tempdir().unwrap();
        three_exits(d.path(), with_training);
        let json = d.path().join("e.json");
        let o = foresight(&["eval", &path_str(d.path()), "--json", &path_str(&json)]);
        assert!(o.status.success(), "{}", stderr(&o));
        let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
        (v, stdout(&o), d)
    };
    let (trained, text, d) = run(true);
    assert!(text.contains("3 walks of train_trajectories.csv"), "{text}");
    assert!(text.contains("Accuracy by third of the walk"), "{text}");
    assert_eq!(trained["methods"]["prior-only"]["accuracy"], 1.0, "{}", trained["methods"]);
    // The thirds partition the predictions: 3 of the 4 poses are predicted on (t = 0, 1, 2
    // of a 3 s walk), one in each third.
    let third = |t: &str| trained["by_third"][t]["regions-observed"]["predictions"].as_u64().unwrap();
    assert_eq!((third("first"), third("middle"), third("last")), (1, 1, 1), "{}", trained["by_third"]);
    let (untrained, _, _) = run(false);
    assert_eq!(untrained["methods"]["prior-only"]["accuracy"], 0.0, "{}", untrained["methods"]);
    for m in ["nearest-goal", "smallest-heading", "likelihood-only", "regions-observed-fitted", "regions-filter-fitted"]
    {
        assert!(trained["methods"][m]["predictions"].as_u64().unwrap() > 0, "{m}: {}", trained["methods"]);
    }

    let out = d.path().join("fit.toml");
    let o = foresight(&["model", "fit", &path_str(d.path()), "--out", &path_str(&out)]);
    assert!(o.status.success(), "{}", stderr(&o));
    let fit: toml::Table = toml::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert_eq!(fit["fit"]["walks"].as_integer(), Some(3), "{fit}");
    let l = |k: &str| fit["likelihood"][k].as_float().unwrap();
    assert!(["path_length_exponent", "heading_exponent", "prior_exponent", "centre_heading_exponent"]
        .iter()
        .all(|k| l(k).is_finite() && l(k) >= 0.0));
    // Never worse than where it started, in its own objective.
    let f = |k: &str| fit["fit"][k].as_float().unwrap();
    assert!(f("belief_log_likelihood") >= f("belief_log_likelihood_paper"), "{fit}");
    assert!(f("filter_log_likelihood") >= f("filter_log_likelihood_start"), "{fit}");
    assert!(fit["filter"]["max_speed_mps"].as_float().is_some(), "the [filter] table is complete: {fit}");
}
