//! `EngineSettings::prior_given_object`: a person's prior given the class of the object
//! they used last, against the core's Eq. (1) given that class, in a room whose one region
//! holds a chair and a table (who used the chair goes to the sofa, who used the table to
//! the bed), with the paper's belief and with the goal filter.

mod common;

use common::{seen, used};
use foresight_core::filter::{BeliefMethod, FilterParams};
use foresight_core::geometry::Footprint;
use foresight_core::grid::OccupancyGrid;
use foresight_core::model::{regional_prior_given_class, InteractionModel, PriorSettings, TransitionCounts};
use foresight_core::objects::SemanticObject;
use foresight_core::scenario::{Scenario, Settings};
use foresight_engine::{Engine, EngineSettings};
use nalgebra::Point2;
use std::sync::Arc;

fn room() -> Arc<Scenario> {
    let grid = OccupancyGrid::walled(120, 80, 0.1, 0.3).unwrap();
    let object = |id: &str, class: &str, x: f64, y: f64| SemanticObject {
        id: id.into(),
        class: class.into(),
        footprint: Footprint { center: Point2::new(x, y), yaw: 0.0, width: 0.4, depth: 0.4 },
        z_range: None,
    };
    let objects = vec![
        object("chair_1", "chair", 1.5, 1.5),
        object("table_1", "table", 1.5, 2.0),
        object("sofa_1", "sofa", 10.5, 6.5),
        object("bed_1", "bed", 10.5, 1.5),
    ];
    let mut c = TransitionCounts::new();
    c.add("chair", "sofa", 8);
    c.add("chair", "bed", 2);
    c.add("table", "bed", 8);
    c.add("table", "sofa", 2);
    c.add("sofa", "chair", 1);
    c.add("bed", "table", 1);
    let model = InteractionModel::new(&c, 0.0, []).unwrap();
    Arc::new(Scenario::build(grid, objects, model, Settings::default()).unwrap())
}

/// The priors of `p`'s belief, by region, after they used each of `objects` in turn at the
/// desk and were seen standing beside it; `None` where the round computed no new belief.
fn priors_after(settings: &EngineSettings, objects: &[&str]) -> Vec<Option<Vec<f64>>> {
    let mut engine = Engine::new(room(), settings.clone());
    let mut out = Vec::new();
    for (i, object) in objects.iter().enumerate() {
        let t = 1.0 + i as f64;
        engine.observe(used("p", t, object));
        engine.observe(seen("p", t, Point2::new(3.0, 1.8), 0.0));
        let round = engine.round(t);
        assert!(round.beliefs.len() <= 1);
        out.push(round.beliefs.first().map(|b| b.belief.regions.iter().map(|r| r.prior).collect()));
    }
    out
}

#[test]
fn the_prior_is_given_the_last_objects_class_and_follows_a_new_one_in_the_same_region() {
    let s = room();
    assert_eq!(s.regions.len(), 3, "the chair and the table form one region");
    let desk = s.region_of_object("chair_1").unwrap();
    assert_eq!(s.region_of_object("table_1"), Some(desk));
    let by_class =
        |class: &str| regional_prior_given_class(&s.model, &s.regions, class, desk, PriorSettings::default());
    let close = |a: &[f64], b: &[f64]| a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-12);
    let paper = EngineSettings::default();
    let ours = EngineSettings { prior_given_object: true, ..EngineSettings::default() };
    let filter = EngineSettings { method: BeliefMethod::Filter(FilterParams::default()), ..ours.clone() };
    // The paper: Eq. (1) given the desk, whichever of its objects was used (the table
    // after the chair changes nothing for a person standing still: no new belief).
    let eq1 = s.prior(Some(desk)).to_vec();
    let got = priors_after(&paper, &["chair_1", "table_1"]);
    assert!(close(got[0].as_ref().unwrap(), &eq1) && got[1].is_none(), "{got:?} vs {eq1:?}");
    // Given the class: the chair's row, then the table's once the table is used, though
    // the person stands still in the same region.
    let got: Vec<Vec<f64>> = priors_after(&ours, &["chair_1", "table_1"]).into_iter().map(Option::unwrap).collect();
    let (chair, table) = (by_class("chair"), by_class("table"));
    assert!(close(&got[0], &chair), "{:?} vs {chair:?}", got[0]);
    assert!(close(&got[1], &table), "{:?} vs {table:?}", got[1]);
    let sofa = s.region_of_object("sofa_1").unwrap().index();
    assert!((chair[sofa] - 0.8).abs() < 1e-12 && (table[sofa] - 0.2).abs() < 1e-12, "{chair:?} {table:?}");
    assert!((eq1[sofa] - 0.5).abs() < 1e-12, "Eq. (1) adds both rows: {eq1:?}");
    // The goal filter starts from the same prior (its belief's prior is the one it was given).
    let got: Vec<Vec<f64>> = priors_after(&filter, &["chair_1", "table_1"]).into_iter().map(Option::unwrap).collect();
    assert!(close(&got[0], &chair) && close(&got[1], &table), "{got:?}");
}
