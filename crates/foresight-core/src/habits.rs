//! A building's own region-to-region habits, learned on top of the class-level prior.
//!
//! Eq. (1) turns the class-level interaction model into a regional prior by summing the
//! model's rows over the classes of each region: a likely class gives its mass to every
//! region that holds it. People in a building do not spread like that: someone at the
//! fridge who wants a table uses the kitchen table every day, not the desk across the
//! corridor that also carries a table. The class model cannot say which of the regions
//! holding a class is the one used; the building's own region transitions can.
//!
//! [`RegionHabits`] counts the region transitions seen in one building, and
//! [`PriorTables::with_habits`] is the hierarchical Dirichlet posterior of each row of the
//! regional prior: the class-level row (Eq. 1, from the configured or learned class model)
//! is the base measure with concentration c, the building's counts are added,
//!
//! P(R_b | R_a) = (c · I_R(R_b | R_a) + n(R_a → R_b)) / (c + N(R_a)).
//!
//! With nothing counted it is Eq. (1) exactly; as a region's transitions accumulate its row
//! moves to their frequencies; c says how many transitions the class-level row is worth.
//! Eq. (4) stays the normalised sum of the rows. When the last region is excluded from
//! the goals (the paper's default), a transition back into it teaches nothing and is not
//! counted.

use crate::model::{normalized, PriorSettings};
use crate::regions::RegionId;
use crate::scenario::PriorTables;

/// Region-to-region transition counts of one building (its scenario's region ids).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RegionHabits {
    /// `counts[from][to]`, dense: a building has tens to hundreds of regions.
    counts: Vec<Vec<f64>>,
    total: f64,
}

/// A region id outside the building's regions.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("region {region} is not one of the building's {regions} regions")]
pub struct UnknownRegion {
    pub region: u32,
    pub regions: usize,
}

impl RegionHabits {
    /// No transitions yet, over `regions` regions.
    pub fn new(regions: usize) -> Self {
        Self { counts: vec![vec![0.0; regions]; regions], total: 0.0 }
    }

    /// Counts `weight` transitions from `from` to `to` (a weight, not only 1: a restored
    /// count, or a fraction from an uncertain observation).
    pub fn observe(&mut self, from: RegionId, to: RegionId, weight: f64) -> Result<(), UnknownRegion> {
        let regions = self.counts.len();
        for r in [from, to] {
            if r.index() >= regions {
                return Err(UnknownRegion { region: r.0, regions });
            }
        }
        if weight.is_finite() && weight > 0.0 {
            self.counts[from.index()][to.index()] += weight;
            self.total += weight;
        }
        Ok(())
    }

    /// The count of `from → to` (0 for regions outside the building).
    pub fn count(&self, from: RegionId, to: RegionId) -> f64 {
        self.counts.get(from.index()).and_then(|row| row.get(to.index())).copied().unwrap_or(0.0)
    }

    /// Every transition counted, in all.
    pub fn total(&self) -> f64 {
        self.total
    }

    /// The non-zero counts, `(from, to, count)` in id order.
    pub fn nonzero(&self) -> impl Iterator<Item = (RegionId, RegionId, f64)> + '_ {
        self.counts.iter().enumerate().flat_map(|(a, row)| {
            row.iter()
                .enumerate()
                .filter(|(_, &n)| n > 0.0)
                .map(move |(b, &n)| (RegionId(a as u32), RegionId(b as u32), n))
        })
    }
}

impl PriorTables {
    /// The hierarchical posterior of the module doc: each row of `self` (Eq. 1 of the
    /// class model) as the base measure with concentration `concentration`, plus the
    /// building's counts. `habits` must be over the same regions as `self`; counts into
    /// the last region are ignored when `settings` excludes it. A concentration that is not
    /// positive and finite gives `self` unchanged.
    pub fn with_habits(&self, habits: &RegionHabits, concentration: f64, settings: PriorSettings) -> PriorTables {
        let c = concentration;
        if !(c.is_finite() && c > 0.0) || habits.total() == 0.0 {
            return self.clone();
        }
        let rows: Vec<Vec<f64>> = (0..self.regions())
            .map(|a| {
                let base = self.prior(Some(RegionId(a as u32)));
                let raw = base
                    .iter()
                    .enumerate()
                    .map(|(b, &p)| {
                        if settings.exclude_last_region && a == b {
                            return 0.0;
                        }
                        c * p + habits.count(RegionId(a as u32), RegionId(b as u32))
                    })
                    .collect();
                normalized(raw)
            })
            .collect();
        // The class rows (a person whose last object's class is known) are the model's.
        PriorTables::from_rows(rows).with_class_rows_of(self)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Aabb;
    use crate::model::{InteractionModel, TransitionCounts};
    use crate::regions::ActivityRegion;
    use nalgebra::Point2;

    /// Three regions: a kitchen (fridge), two rooms with a table each.
    fn regions() -> Vec<ActivityRegion> {
        let region = |id: u32, class: &str, x: f64| ActivityRegion {
            id: RegionId(id),
            objects: vec![id as usize],
            classes: vec![class.to_string()],
            bbox: Aabb { min: Point2::new(x, 0.0), max: Point2::new(x + 1.0, 1.0) },
            center: Point2::new(x + 0.5, 0.5),
        };
        vec![region(0, "fridge", 0.0), region(1, "table", 5.0), region(2, "table", 10.0)]
    }

    fn tables() -> PriorTables {
        let mut c = TransitionCounts::new();
        c.add("fridge", "table", 3);
        c.add("table", "fridge", 1);
        let model = InteractionModel::new(&c, 1.0, ["fridge", "table"]).unwrap();
        PriorTables::new(&model, &regions(), PriorSettings::default())
    }

    #[test]
    fn with_nothing_counted_the_prior_is_eq_1() {
        let t = tables();
        assert_eq!(t.with_habits(&RegionHabits::new(3), 2.0, PriorSettings::default()), t);
        // Eq. 1 from the fridge: the two tables share the table class's mass equally.
        assert_eq!(t.prior(Some(RegionId(0))), &[0.0, 0.5, 0.5]);
    }

    #[test]
    fn the_rows_are_the_dirichlet_posterior_by_hand() {
        // From the fridge, base (0, 0.5, 0.5), c = 2; counted: 3 times to table 1, once
        // back to the fridge (ignored: the last region is excluded).
        // Row = (0, 2·0.5 + 3, 2·0.5 + 0) / 5 = (0, 0.8, 0.2).
        let mut h = RegionHabits::new(3);
        h.observe(RegionId(0), RegionId(1), 3.0).unwrap();
        h.observe(RegionId(0), RegionId(0), 1.0).unwrap();
        let t = tables().with_habits(&h, 2.0, PriorSettings::default());
        let row = t.prior(Some(RegionId(0)));
        for (got, want) in row.iter().zip([0.0, 0.8, 0.2]) {
            assert!((got - want).abs() < 1e-12, "{row:?}");
        }
        // Rows with nothing counted keep Eq. 1.
        assert_eq!(t.prior(Some(RegionId(1))), tables().prior(Some(RegionId(1))));
        // Eq. 4 is the normalised sum of the rows.
        let base = tables();
        let sum: Vec<f64> = (0..3).map(|b| (0..3).map(|a| t.prior(Some(RegionId(a)))[b]).sum::<f64>()).collect();
        let total: f64 = sum.iter().sum();
        for (got, s) in t.prior(None).iter().zip(&sum) {
            assert!((got - s / total).abs() < 1e-12);
        }
        assert_ne!(t.prior(None), base.prior(None));
    }

    #[test]
    fn many_transitions_outweigh_the_class_prior() {
        let mut h = RegionHabits::new(3);
        h.observe(RegionId(0), RegionId(2), 1000.0).unwrap();
        let t = tables().with_habits(&h, 1.0, PriorSettings::default());
        assert!(t.prior(Some(RegionId(0)))[2] > 0.999);
        // The last region is a goal when it is not excluded: the base row then gives it mass.
        let keep = PriorSettings { exclude_last_region: false };
        let mut back = RegionHabits::new(3);
        back.observe(RegionId(0), RegionId(0), 5.0).unwrap();
        assert!(tables().with_habits(&back, 1.0, keep).prior(Some(RegionId(0)))[0] > 0.8);
    }

    #[test]
    fn unknown_regions_are_refused_and_bad_weights_ignored() {
        let mut h = RegionHabits::new(3);
        assert_eq!(h.observe(RegionId(0), RegionId(3), 1.0), Err(UnknownRegion { region: 3, regions: 3 }));
        h.observe(RegionId(0), RegionId(1), f64::NAN).unwrap();
        h.observe(RegionId(0), RegionId(1), -1.0).unwrap();
        assert_eq!(h.total(), 0.0);
        h.observe(RegionId(1), RegionId(2), 2.0).unwrap();
        assert_eq!(h.nonzero().collect::<Vec<_>>(), vec![(RegionId(1), RegionId(2), 2.0)]);
        // A concentration that is not positive leaves the prior alone.
        assert_eq!(tables().with_habits(&h, 0.0, PriorSettings::default()), tables());
    }
}
