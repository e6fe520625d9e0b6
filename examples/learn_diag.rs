//! Diagnostic of `eval --learn` (docs/evaluation/habits.md): what
//! the walks teach, against the behaviour table's rows, and how the predictor scores with
//! fixed models (the configured one, 161-transition samples, the table itself, counts
//! learned from walks).
//!
//! `cargo run --release --example learn_diag -- config/behaviour-ward.csv 100 run`
//! (table, walks per floor learned from with seed 2, `run` to score the models on the
//! seed-1 test walks).
use foresight::core::model::{InteractionModel, TransitionCounts};
use foresight::eval::behaviour::{default_behaviour, training_counts, Behaviour};
use foresight::eval::methods::{FilterMethod, Method, RegionsMethod, SiteTrained};
use foresight::eval::runner::{stream, TEST};
use foresight::eval::walk::{goal_distribution, sample_transitions, GoalChoice};
use foresight::eval::{run, BenchConfig, Floor, FloorSource, NoProgress};
use foresight::files::csv_tables::parse_counts;
use foresight::files::scenario::{load_generated, DEFAULT_MODEL_CSV};
use foresight::files::LoadOptions;
use foresight::sim::{builtin_floors, generate_floor};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::collections::{BTreeMap, HashSet};

fn row(c: &TransitionCounts, from: &str) -> BTreeMap<String, f64> {
    let r: Vec<(String, f64)> =
        c.iter().filter(|(f, _, _)| *f == from).map(|(_, t, n)| (t.to_string(), n as f64)).collect();
    let s: f64 = r.iter().map(|x| x.1).sum();
    r.into_iter().map(|(t, n)| (t, n / s.max(1e-300))).collect()
}
fn tv(a: &BTreeMap<String, f64>, b: &BTreeMap<String, f64>) -> f64 {
    let keys: HashSet<&String> = a.keys().chain(b.keys()).collect();
    keys.iter().map(|k| (a.get(*k).unwrap_or(&0.0) - b.get(*k).unwrap_or(&0.0)).abs()).sum::<f64>() / 2.0
}

fn table_counts(b: &Behaviour, scale: f64) -> TransitionCounts {
    let mut c = TransitionCounts::new();
    for f in b.sources() {
        let tot: u64 = b.successors(f).iter().map(|x| x.1).sum();
        for (t, w) in b.successors(f) {
            c.add(f, t, (*w as f64 / tot as f64 * scale).round() as u64);
        }
    }
    c
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let behaviour = match args.get(1) {
        Some(f) => {
            Behaviour::new(&parse_counts(std::path::Path::new(f), &std::fs::read_to_string(f).unwrap()).unwrap())
        }
        None => default_behaviour(),
    };
    let learn_n: usize = args.get(2).map_or(100, |s| s.parse().unwrap());
    let options = LoadOptions::default();
    let floors: Vec<Floor> = builtin_floors()
        .into_iter()
        .map(|(name, kind, seed)| {
            let g = generate_floor(kind, seed);
            let l = load_generated(&name, &g, &options).unwrap();
            Floor::new(name, l.scenario)
        })
        .collect();
    let configured = parse_counts(std::path::Path::new("cfg"), DEFAULT_MODEL_CSV).unwrap();
    let site = training_counts(&behaviour);
    // Learning walks: seed 2, disjoint from the test stream (seed 1).
    let mut learned = TransitionCounts::new();
    // Expected class-level row under the walk generator (restricted rows), weighted by starts.
    let mut expected: BTreeMap<String, BTreeMap<String, f64>> = BTreeMap::new();
    let mut starts_of: BTreeMap<String, f64> = BTreeMap::new();
    for (i, f) in floors.iter().enumerate() {
        let s = &f.scenario;
        for (a, g) in
            sample_transitions(f, &behaviour, GoalChoice::Nearest, learn_n, &HashSet::new(), &mut stream(2, i, TEST, 0))
        {
            learned.add(&s.objects[a].class, &s.objects[g].class, 1);
        }
        for o in 0..s.objects.len() {
            let d = goal_distribution(f, &behaviour, GoalChoice::Nearest, o);
            if d.is_empty() {
                continue;
            }
            let c = s.objects[o].class.clone();
            *starts_of.entry(c.clone()).or_default() += 1.0;
            let e = expected.entry(c).or_default();
            for (g, p) in d {
                *e.entry(s.objects[g].class.clone()).or_default() += p;
            }
        }
    }
    for (c, e) in expected.iter_mut() {
        let n = starts_of[c];
        e.values_mut().for_each(|v| *v /= n);
    }
    println!("rows: class n_learned TV(learned,table) TV(learned,restricted-expected) TV(table,restricted) TV(site161,table) ");
    let mut tot = [0.0; 4];
    let mut n_tot = 0.0;
    for from in behaviour.sources() {
        let table: BTreeMap<String, f64> = {
            let t: u64 = behaviour.successors(from).iter().map(|x| x.1).sum();
            behaviour.successors(from).iter().map(|(c, w)| (c.clone(), *w as f64 / t as f64)).collect()
        };
        let l = row(&learned, from);
        let n: u64 = learned.iter().filter(|(f, _, _)| *f == from).map(|x| x.2).sum();
        let e = expected.get(from).cloned().unwrap_or_default();
        let sr = row(&site, from);
        let v = [tv(&l, &table), tv(&l, &e), tv(&table, &e), tv(&sr, &table)];
        println!("{from:13} {n:5} {:.3} {:.3} {:.3} {:.3}", v[0], v[1], v[2], v[3]);
        for k in 0..4 {
            tot[k] += v[k] * n as f64;
        }
        n_tot += n as f64;
    }
    println!(
        "weighted by learned n: {:.3} {:.3} {:.3} {:.3}",
        tot[0] / n_tot,
        tot[1] / n_tot,
        tot[2] / n_tot,
        tot[3] / n_tot
    );

    // Prior-only quality on the test stream (seed 1, 30 per floor): log p(true region | start region).
    let tables: Vec<(&str, InteractionModel)> = {
        let classes: Vec<String> =
            floors.iter().flat_map(|f| f.scenario.objects.iter().map(|o| o.class.clone())).collect();
        let mk =
            |c: &TransitionCounts, a: f64| InteractionModel::new(c, a, classes.iter().map(String::as_str)).unwrap();
        let pseudo = |w: f64| {
            let l = learned.clone();
            let c = configured.clone();
            let mut known = c.classes();
            known.extend(l.classes());
            InteractionModel::from_pseudo_counts(
                known,
                move |f, t| w * c.get(f, t) as f64 + l.get(f, t) as f64,
                1.0,
                classes.iter().map(String::as_str),
            )
            .unwrap()
        };
        vec![
            ("configured", mk(&configured, 1.0)),
            ("site161", mk(&site, 1.0)),
            ("table", mk(&table_counts(&behaviour, 10000.0), 1.0)),
            ("learned-only", mk(&learned, 1.0)),
            ("w0.25", pseudo(0.25)),
            ("w1", pseudo(1.0)),
        ]
    };
    for (name, m) in &tables {
        let (mut ll, mut top1, mut n) = (0.0, 0.0, 0.0);
        for (i, f) in floors.iter().enumerate() {
            let s = &f.scenario;
            let pri = s.priors_for(m);
            for (a, g) in
                sample_transitions(f, &behaviour, GoalChoice::Nearest, 30, &HashSet::new(), &mut stream(1, i, TEST, 0))
            {
                let p = pri.prior(Some(s.region_of_object_index(a)));
                let truth = s.region_of_object_index(g).index();
                ll += p[truth].max(1e-12).ln();
                let best = (0..p.len()).max_by(|&x, &y| p[x].total_cmp(&p[y])).unwrap();
                top1 += f64::from(best == truth);
                n += 1.0;
            }
        }
        println!("prior {name:14} mean log p(true region) {:.4}  prior top-1 {:.3}  (n={n})", ll / n, top1 / n);
    }

    if args.get(3).is_some_and(|s| s == "run") {
        let sources: Vec<FloorSource> = floors
            .into_iter()
            .map(|f| FloorSource { name: f.name, scenario: f.scenario, trajectories: None, training: None })
            .collect();
        let mut methods: Vec<Box<dyn Method>> = Vec::new();
        let mut w1 = learned.clone();
        for (f, t, n) in configured.iter() {
            w1.add(f, t, n);
        }
        let mut list: Vec<(String, TransitionCounts, f64)> = vec![
            ("configured a1".into(), configured.clone(), 1.0),
            ("site161 a1".into(), site.clone(), 1.0),
            ("learned a1".into(), learned.clone(), 1.0),
            ("learned+configured a1".into(), w1, 1.0),
        ];
        let mut ex = TransitionCounts::new();
        for (f, row) in &expected {
            for (t, p) in row {
                ex.add(f, t, (p * 10000.0).round() as u64);
            }
        }
        list.push(("restricted-expected 10000/row".into(), ex, 1.0));
        for seed in 1..=6u64 {
            let mut rng = ChaCha8Rng::seed_from_u64(1000 + seed);
            let seqs = behaviour.sample_sequences(161, &mut rng);
            list.push((format!("161 seed {seed}"), TransitionCounts::learn(seqs.iter().map(Vec::as_slice)), 1.0));
        }
        for k in [11.0, 10000.0] {
            list.push((format!("table {k}/row a1"), table_counts(&behaviour, k), 1.0));
        }
        for (_, c, a) in &list {
            methods.push(Box::new(SiteTrained::new(Box::new(RegionsMethod { observed: true }), c.clone(), *a)));
            methods.push(Box::new(SiteTrained::new(
                Box::new(FilterMethod { observed: true, params: Default::default() }),
                c.clone(),
                *a,
            )));
        }
        let config = BenchConfig { noise_levels: vec![], ..BenchConfig::full() };
        let res = run(sources, &behaviour, &methods, &config, &NoProgress);
        let labels: Vec<&str> = list.iter().map(|x| x.0.as_str()).collect();
        for m in 0..methods.len() {
            let mut sc = foresight::eval::metrics::Score::default();
            res.iter().for_each(|f| sc.merge(&f.clean[m]));
            println!("{:20} {:24} acc {:.3}", labels[m / 2], methods[m].name(), sc.summary().accuracy);
        }
    }
}
