//! The interaction model (docs/method.md §2): which object class a person uses next, learned
//! from interaction sequences, and its lift to regions (Eq. 1 and Eq. 4).

use super::regions::{ActivityRegion, RegionId};
use std::collections::{BTreeMap, BTreeSet, HashMap};

/// Raw transition counts `from → to` between object classes, as stored in
/// `interaction_model.csv`. Smoothing is applied when a model is built from them.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TransitionCounts {
    counts: BTreeMap<(String, String), u64>,
}

impl TransitionCounts {
    pub fn new() -> Self {
        Self::default()
    }
    pub fn add(&mut self, from: &str, to: &str, n: u64) {
        *self.counts.entry((from.to_string(), to.to_string())).or_default() += n;
    }
    /// Counts consecutive pairs in each sequence of classes (steps already in order).
    pub fn learn<'a>(sequences: impl IntoIterator<Item = &'a [String]>) -> Self {
        let mut counts = Self::new();
        for seq in sequences {
            for pair in seq.windows(2) {
                counts.add(&pair[0], &pair[1], 1);
            }
        }
        counts
    }
    pub fn get(&self, from: &str, to: &str) -> u64 {
        self.counts.get(&(from.to_string(), to.to_string())).copied().unwrap_or(0)
    }
    /// `(from, to, count)` in sorted order, for saving.
    pub fn iter(&self) -> impl Iterator<Item = (&str, &str, u64)> {
        self.counts.iter().map(|((f, t), n)| (f.as_str(), t.as_str(), *n))
    }
    /// Every class that appears on either side.
    pub fn classes(&self) -> BTreeSet<String> {
        self.counts.keys().flat_map(|(f, t)| [f.clone(), t.clone()]).collect()
    }
    pub fn total(&self) -> u64 {
        self.counts.values().sum()
    }
}

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum ModelError {
    #[error("smoothing alpha must be a finite number ≥ 0, got {0}")]
    BadAlpha(f64),
}

/// I(τa | τb) with add-α smoothing over a fixed class vocabulary.
#[derive(Debug, Clone)]
pub struct InteractionModel {
    vocabulary: Vec<String>,
    index: HashMap<String, usize>,
    /// Row-major `[from][to]`, each row sums to 1.
    probability: Vec<f64>,
    /// Classes the caller asked for that the counts never mention.
    unseen: Vec<String>,
}

impl InteractionModel {
    /// Smooths `counts` with α over the classes of the counts plus `extra_classes` (the
    /// scenario's), so that a class the data never saw still gets the smoothing mass:
    /// I(a | b) = (n(b→a) + α) / (Σ_x n(b→x) + α·|V|). A row with no data and α = 0 is uniform.
    pub fn new<'a>(
        counts: &TransitionCounts,
        alpha: f64,
        extra_classes: impl IntoIterator<Item = &'a str>,
    ) -> Result<Self, ModelError> {
        if !(alpha.is_finite() && alpha >= 0.0) {
            return Err(ModelError::BadAlpha(alpha));
        }
        let known = counts.classes();
        let mut all = known.clone();
        let mut unseen = BTreeSet::new();
        for c in extra_classes {
            if !known.contains(c) {
                unseen.insert(c.to_string());
            }
            all.insert(c.to_string());
        }
        let vocabulary: Vec<String> = all.into_iter().collect();
        let index: HashMap<String, usize> = vocabulary.iter().enumerate().map(|(i, c)| (c.clone(), i)).collect();
        let n = vocabulary.len();
        let mut probability = vec![0.0; n * n];
        for (fi, from) in vocabulary.iter().enumerate() {
            let row: Vec<f64> = vocabulary.iter().map(|to| counts.get(from, to) as f64 + alpha).collect();
            let sum: f64 = row.iter().sum();
            for (ti, v) in row.into_iter().enumerate() {
                probability[fi * n + ti] = if sum > 0.0 { v / sum } else { 1.0 / n as f64 };
            }
        }
        Ok(Self { vocabulary, index, probability, unseen: unseen.into_iter().collect() })
    }

    pub fn vocabulary(&self) -> &[String] {
        &self.vocabulary
    }
    /// Classes that appear in the scenario but not in the model's data.
    pub fn unseen_classes(&self) -> &[String] {
        &self.unseen
    }

    /// I(to | from): the probability that a person who last used `from` next uses `to`.
    /// Classes outside the vocabulary have probability 0.
    pub fn transition(&self, from: &str, to: &str) -> f64 {
        match (self.index.get(from), self.index.get(to)) {
            (Some(&f), Some(&t)) => self.probability[f * self.vocabulary.len() + t],
            _ => 0.0,
        }
    }
}

/// Whether the region the person just left can be the next goal (default: no, §2).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PriorSettings {
    pub exclude_last_region: bool,
}

impl Default for PriorSettings {
    fn default() -> Self {
        Self { exclude_last_region: true }
    }
}

/// Eq. (1): I_R(R_b | R_a) = η · Σ_{x∈T_b} Σ_{y∈T_a} I(x | y) over the unique classes of
/// each region, normalised over the candidate goals R_b (all regions but R_a when the
/// last region is excluded). Indexed by region id; the excluded region gets 0.
pub fn regional_prior_given_last(
    model: &InteractionModel,
    regions: &[ActivityRegion],
    last: RegionId,
    settings: PriorSettings,
) -> Vec<f64> {
    let from = &regions[last.index()].classes;
    let raw: Vec<f64> = regions
        .iter()
        .map(|r| {
            if settings.exclude_last_region && r.id == last {
                return 0.0;
            }
            r.classes.iter().map(|x| from.iter().map(|y| model.transition(y, x)).sum::<f64>()).sum()
        })
        .collect();
    normalized(raw)
}

/// Eq. (4), last interaction not observed: I_R(R_i) = η · Σ_j I_R(R_i | R_j), the
/// marginal of Eq. (1) over every region the person could have come from.
pub fn regional_prior_unobserved(
    model: &InteractionModel,
    regions: &[ActivityRegion],
    settings: PriorSettings,
) -> Vec<f64> {
    let mut sum = vec![0.0; regions.len()];
    for r in regions {
        for (s, p) in sum.iter_mut().zip(regional_prior_given_last(model, regions, r.id, settings)) {
            *s += p;
        }
    }
    normalized(sum)
}

/// Object-level prior for the object-based baseline [7]: I(τ_o | τ_L) per object,
/// normalised, with the object just used excluded (index `last`), or the marginal over
/// every possible last class when `last` is `None`.
pub fn object_prior(model: &InteractionModel, classes: &[&str], last: Option<usize>) -> Vec<f64> {
    match last {
        Some(l) => normalized(
            classes
                .iter()
                .enumerate()
                .map(|(i, c)| if i == l { 0.0 } else { model.transition(classes[l], c) })
                .collect(),
        ),
        None => {
            let mut sum = vec![0.0; classes.len()];
            for l in 0..classes.len() {
                for (s, p) in sum.iter_mut().zip(object_prior(model, classes, Some(l))) {
                    *s += p;
                }
            }
            normalized(sum)
        }
    }
}

/// Scales to sum 1 (η); all zeros stay zeros.
pub fn normalized(mut v: Vec<f64>) -> Vec<f64> {
    let s: f64 = v.iter().sum();
    if s > 0.0 {
        v.iter_mut().for_each(|x| *x /= s);
    }
    v
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Aabb;
    use nalgebra::Point2;

    fn region(id: u32, classes: &[&str]) -> ActivityRegion {
        ActivityRegion {
            id: RegionId(id),
            center: Point2::origin(),
            bbox: Aabb::empty(),
            objects: vec![],
            classes: classes.iter().map(|c| c.to_string()).collect(),
        }
    }

    fn seqs(s: &[&[&str]]) -> Vec<Vec<String>> {
        s.iter().map(|q| q.iter().map(|c| c.to_string()).collect()).collect()
    }

    #[test]
    fn learning_counts_consecutive_pairs() {
        let s = seqs(&[&["cup", "table", "cup"], &["bed", "wardrobe"]]);
        let counts = TransitionCounts::learn(s.iter().map(|v| v.as_slice()));
        assert_eq!(counts.get("cup", "table"), 1);
        assert_eq!(counts.get("table", "cup"), 1);
        assert_eq!(counts.get("bed", "wardrobe"), 1);
        assert_eq!(counts.get("wardrobe", "bed"), 0);
        assert_eq!(counts.total(), 3);
    }

    #[test]
    fn smoothing_by_hand() {
        // Vocabulary {bed, cup, table} + unseen "sofa" = 4 classes, α = 1.
        // Row cup: n(cup→table) = 3, others 0 → (3+1)/(3+4) = 4/7, each other 1/7.
        let mut c = TransitionCounts::new();
        c.add("cup", "table", 3);
        c.add("bed", "cup", 1);
        let m = InteractionModel::new(&c, 1.0, ["sofa", "cup"]).unwrap();
        assert!((m.transition("cup", "table") - 4.0 / 7.0).abs() < 1e-12);
        assert!((m.transition("cup", "sofa") - 1.0 / 7.0).abs() < 1e-12);
        // Row sofa has no data: uniform 1/4.
        assert!((m.transition("sofa", "bed") - 0.25).abs() < 1e-12);
        assert_eq!(m.unseen_classes(), ["sofa"]);
        assert_eq!(InteractionModel::new(&c, -1.0, []).unwrap_err(), ModelError::BadAlpha(-1.0));
    }

    #[test]
    fn eq1_and_eq4_by_hand() {
        // Three regions: R0 {cup, table}, R1 {bed}, R2 {cup}. α = 0 and counts:
        // cup→bed 1, cup→table 1 (row cup: bed 1/2, table 1/2, cup 0)
        // table→cup 1 (row table: cup 1); bed→cup 1 (row bed: cup 1).
        let mut c = TransitionCounts::new();
        c.add("cup", "bed", 1);
        c.add("cup", "table", 1);
        c.add("table", "cup", 1);
        c.add("bed", "cup", 1);
        let m = InteractionModel::new(&c, 0.0, []).unwrap();
        let regions = [region(0, &["cup", "table"]), region(1, &["bed"]), region(2, &["cup"])];
        let s = PriorSettings::default();
        // Last = R0 (T_a = {cup, table}):
        //  R1: I(bed|cup) + I(bed|table) = 1/2 + 0 = 1/2
        //  R2: I(cup|cup) + I(cup|table) = 0 + 1 = 1      → η = 1/1.5
        let p = regional_prior_given_last(&m, &regions, RegionId(0), s);
        assert_eq!(p[0], 0.0);
        assert!((p[1] - 1.0 / 3.0).abs() < 1e-12 && (p[2] - 2.0 / 3.0).abs() < 1e-12);
        // Last = R1 ({bed}): R0: I(cup|bed)+I(table|bed) = 1; R2: I(cup|bed) = 1 → 1/2, 1/2.
        let q = regional_prior_given_last(&m, &regions, RegionId(1), s);
        assert!((q[0] - 0.5).abs() < 1e-12 && (q[2] - 0.5).abs() < 1e-12);
        // Last = R2 ({cup}): R0: I(cup|cup)+I(table|cup) = 1/2; R1: I(bed|cup) = 1/2 → 1/2, 1/2.
        // Eq. 4: R0 = 0 + 1/2 + 1/2 = 1, R1 = 1/3 + 0 + 1/2 = 5/6, R2 = 2/3 + 1/2 + 0 = 7/6; sum 3.
        let u = regional_prior_unobserved(&m, &regions, s);
        assert!((u[0] - 1.0 / 3.0).abs() < 1e-12);
        assert!((u[1] - 5.0 / 18.0).abs() < 1e-12);
        assert!((u[2] - 7.0 / 18.0).abs() < 1e-12);
        // Not excluding: last region competes too (R0 → R0: I(cup|cup)+I(table|cup)+I(cup|table)+I(table|table) = 1.5).
        let incl = regional_prior_given_last(&m, &regions, RegionId(0), PriorSettings { exclude_last_region: false });
        assert!((incl[0] - 1.5 / 3.0).abs() < 1e-12);
    }

    #[test]
    fn unique_types_count_once() {
        let mut c = TransitionCounts::new();
        c.add("bed", "chair", 1);
        c.add("bed", "table", 1);
        let m = InteractionModel::new(&c, 0.0, []).unwrap();
        let two_chairs = region(1, &["chair"]); // classes are unique already: {chair}
        let table = region(2, &["table"]);
        let p =
            regional_prior_given_last(&m, &[region(0, &["bed"]), two_chairs, table], RegionId(0), Default::default());
        assert!((p[1] - p[2]).abs() < 1e-12);
    }
}
