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
    #[error("the weight of the configured model must be a finite number ≥ 0, got {0}")]
    BadWeight(f64),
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
        Self::from_pseudo_counts(counts.classes(), |from, to| counts.get(from, to) as f64, alpha, extra_classes)
    }

    /// [`Self::new`] for real-valued counts `count(from, to)` over the classes `known`
    /// (plus `extra_classes`): I(a | b) = (c(b→a) + α) / (Σ_x c(b→x) + α·|V|).
    pub fn from_pseudo_counts<'a>(
        known: BTreeSet<String>,
        count: impl Fn(&str, &str) -> f64,
        alpha: f64,
        extra_classes: impl IntoIterator<Item = &'a str>,
    ) -> Result<Self, ModelError> {
        if !(alpha.is_finite() && alpha >= 0.0) {
            return Err(ModelError::BadAlpha(alpha));
        }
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
            let row: Vec<f64> = vocabulary.iter().map(|to| count(from, to) + alpha).collect();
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

/// The interaction model of one site as a Dirichlet posterior: the configured counts n₀
/// are pseudo-counts with weight w, the transitions observed at the site n are added, and
/// the configured smoothing α applies on top:
///
/// I(a | b) = (w·n₀(b→a) + n(b→a) + α) / (w·N₀(b) + N(b) + α·|V|),
///
/// the posterior mean of each row's Dirichlet. With nothing observed and w = 1 it is the
/// configured model exactly; w = 0 forgets the configured counts (a model trained on the
/// site's transitions alone); a small w lets a few days of the site's own habits outweigh
/// a wrong configured model.
#[derive(Debug, Clone, PartialEq)]
pub struct LearnedModel {
    configured: TransitionCounts,
    observed: TransitionCounts,
    weight: f64,
    alpha: f64,
}

impl LearnedModel {
    pub fn new(configured: TransitionCounts, weight: f64, alpha: f64) -> Result<Self, ModelError> {
        if !(weight.is_finite() && weight >= 0.0) {
            return Err(ModelError::BadWeight(weight));
        }
        if !(alpha.is_finite() && alpha >= 0.0) {
            return Err(ModelError::BadAlpha(alpha));
        }
        Ok(Self { configured, observed: TransitionCounts::new(), weight, alpha })
    }

    /// Counts `n` more observed transitions `from → to`.
    pub fn observe(&mut self, from: &str, to: &str, n: u64) {
        self.observed.add(from, to, n);
    }

    /// Replaces the observed counts (a reloaded state, or a reset with an empty table).
    pub fn set_observed(&mut self, observed: TransitionCounts) {
        self.observed = observed;
    }

    pub fn observed(&self) -> &TransitionCounts {
        &self.observed
    }
    pub fn configured(&self) -> &TransitionCounts {
        &self.configured
    }
    pub fn weight(&self) -> f64 {
        self.weight
    }
    pub fn alpha(&self) -> f64 {
        self.alpha
    }

    /// The posterior's pseudo-count of `from → to` before smoothing: w·n₀ + n.
    pub(crate) fn pseudo_count(&self, from: &str, to: &str) -> f64 {
        self.weight * self.configured.get(from, to) as f64 + self.observed.get(from, to) as f64
    }

    /// The posterior as an interaction model over the classes of both tables plus
    /// `extra_classes` (the scenario's).
    pub fn model<'a>(&self, extra_classes: impl IntoIterator<Item = &'a str>) -> InteractionModel {
        let mut known = self.configured.classes();
        known.extend(self.observed.classes());
        InteractionModel::from_pseudo_counts(known, |f, t| self.pseudo_count(f, t), self.alpha, extra_classes)
            .expect("alpha validated in new")
    }

    /// The pseudo-counts w·n₀ + n rounded to whole counts, in the `interaction_model.csv`
    /// shape (exact when w is a whole number); pairs that round to 0 are left out.
    pub fn combined_counts(&self) -> TransitionCounts {
        let mut out = TransitionCounts::new();
        let pairs: BTreeSet<(String, String)> = self
            .configured
            .iter()
            .chain(self.observed.iter())
            .map(|(f, t, _)| (f.to_string(), t.to_string()))
            .collect();
        for (f, t) in pairs {
            let n = self.pseudo_count(&f, &t).round() as u64;
            if n > 0 {
                out.add(&f, &t, n);
            }
        }
        out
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
pub(crate) fn regional_prior_given_last(
    model: &InteractionModel,
    regions: &[ActivityRegion],
    last: RegionId,
    settings: PriorSettings,
) -> Vec<f64> {
    regional_prior_from(model, regions, &regions[last.index()].classes, last, settings)
}

/// Eq. (1) with the last region's types narrowed to the class of the object used last:
/// I_R(R_b | τ_L) = η · Σ_{x∈T_b} I(x | τ_L), the region `last` that holds the object
/// excluded as Eq. (1) excludes R_L. Beyond the paper: where a region mixes classes (a
/// toilet and its hand basin, a bed and its cupboard), Eq. (1) sums the next-class rows of
/// all its types, and who used the toilet is predicted as if they might have used the basin
/// too; the interaction names the object, so its class alone can condition the prior. For
/// a last region of one type it is Eq. (1) exactly.
pub fn regional_prior_given_class(
    model: &InteractionModel,
    regions: &[ActivityRegion],
    last_class: &str,
    last: RegionId,
    settings: PriorSettings,
) -> Vec<f64> {
    regional_prior_from(model, regions, std::slice::from_ref(&last_class), last, settings)
}

/// η · Σ_{x∈T_b} Σ_{y∈from} I(x | y) over the goal regions, `last` excluded when the
/// settings say so.
fn regional_prior_from(
    model: &InteractionModel,
    regions: &[ActivityRegion],
    from: &[impl AsRef<str>],
    last: RegionId,
    settings: PriorSettings,
) -> Vec<f64> {
    let raw: Vec<f64> = regions
        .iter()
        .map(|r| {
            if settings.exclude_last_region && r.id == last {
                return 0.0;
            }
            r.classes.iter().map(|x| from.iter().map(|y| model.transition(y.as_ref(), x)).sum::<f64>()).sum()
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

/// Object-level prior for the object-based baseline (reference 7): I(τ_o | τ_L) per object,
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

    /// R0 {cup, table}, R1 {bed}, R2 {cup}; α = 0 and the counts cup→bed 1, cup→table 1,
    /// table→cup 1, bed→cup 1.
    fn cup_table_bed() -> (InteractionModel, [ActivityRegion; 3]) {
        let mut c = TransitionCounts::new();
        c.add("cup", "bed", 1);
        c.add("cup", "table", 1);
        c.add("table", "cup", 1);
        c.add("bed", "cup", 1);
        let m = InteractionModel::new(&c, 0.0, []).unwrap();
        (m, [region(0, &["cup", "table"]), region(1, &["bed"]), region(2, &["cup"])])
    }

    #[test]
    fn eq1_and_eq4_by_hand() {
        // Three regions: R0 {cup, table}, R1 {bed}, R2 {cup}. α = 0 and counts:
        // cup→bed 1, cup→table 1 (row cup: bed 1/2, table 1/2, cup 0)
        // table→cup 1 (row table: cup 1); bed→cup 1 (row bed: cup 1).
        let (m, regions) = cup_table_bed();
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
    fn the_prior_given_the_last_objects_class_by_hand() {
        // eq1_and_eq4_by_hand's model and regions. The person used the table of R0
        // ({cup, table}): R1: I(bed|table) = 0; R2: I(cup|table) = 1 → 0, 1 (Eq. 1 gave
        // 1/3, 2/3 by adding the cup's row). Used the cup of R0: R1: I(bed|cup) = 1/2, R2:
        // I(cup|cup) = 0 → 1, 0.
        let (m, regions) = cup_table_bed();
        let s = PriorSettings::default();
        assert_eq!(regional_prior_given_class(&m, &regions, "table", RegionId(0), s), vec![0.0, 0.0, 1.0]);
        assert_eq!(regional_prior_given_class(&m, &regions, "cup", RegionId(0), s), vec![0.0, 1.0, 0.0]);
        // A last region of one type: Eq. (1) itself.
        for last in [1, 2] {
            let class = &regions[last].classes[0];
            let got = regional_prior_given_class(&m, &regions, class, RegionId(last as u32), s);
            assert_eq!(got, regional_prior_given_last(&m, &regions, RegionId(last as u32), s));
        }
    }

    #[test]
    fn tables_with_class_rows_give_the_prior_given_the_class_and_eq_1_otherwise() {
        use crate::scenario::PriorTables;
        let (m, regions) = cup_table_bed();
        let s = PriorSettings::default();
        let plain = PriorTables::new(&m, &regions, s);
        let tables = plain.clone().with_class_rows(&m, &regions, s);
        assert!(tables.has_class_rows() && !plain.has_class_rows());
        for class in ["cup", "table", "bed"] {
            for last in 0..3 {
                let last = RegionId(last);
                let want = regional_prior_given_class(&m, &regions, class, last, s);
                let got = tables.prior_given_class(Some(last), Some(class));
                assert!(got.iter().zip(&want).all(|(a, b)| (a - b).abs() < 1e-12), "{class} in {last:?}: {got:?}");
                // Without class rows, or with no class or an unknown one: Eq. (1).
                assert_eq!(&*plain.prior_given_class(Some(last), Some(class)), plain.prior(Some(last)));
                assert_eq!(&*tables.prior_given_class(Some(last), None), plain.prior(Some(last)));
                assert_eq!(&*tables.prior_given_class(Some(last), Some("lamp")), plain.prior(Some(last)));
            }
            // No last region: Eq. (4).
            assert_eq!(&*tables.prior_given_class(None, Some(class)), plain.prior(None));
        }
        assert_eq!(&*tables.prior_given_class(Some(RegionId(0)), Some("table")), &[0.0, 0.0, 1.0]);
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

    fn configured() -> TransitionCounts {
        let mut c = TransitionCounts::new();
        c.add("cup", "table", 3);
        c.add("bed", "cup", 1);
        c
    }

    #[test]
    fn a_learned_model_that_saw_nothing_is_the_configured_one() {
        let learned = LearnedModel::new(configured(), 1.0, 1.0).unwrap();
        let m = learned.model(["sofa"]);
        let reference = InteractionModel::new(&configured(), 1.0, ["sofa"]).unwrap();
        assert_eq!(m.vocabulary(), reference.vocabulary());
        for a in reference.vocabulary() {
            for b in reference.vocabulary() {
                assert_eq!(m.transition(a, b), reference.transition(a, b), "{a} → {b}");
            }
        }
        assert_eq!(learned.combined_counts(), configured());
    }

    #[test]
    fn dirichlet_posterior_by_hand() {
        // w = 0.5, α = 1, vocabulary {bed, cup, table}; observed cup→bed 2, cup→table 1.
        // Row cup: bed 0 + 2 + 1 = 3, cup 0 + 0 + 1 = 1, table 1.5 + 1 + 1 = 3.5; sum 7.5.
        // Row bed: cup 0.5 + 0 + 1 = 1.5, bed 1, table 1; sum 3.5.
        let mut learned = LearnedModel::new(configured(), 0.5, 1.0).unwrap();
        learned.observe("cup", "bed", 2);
        learned.observe("cup", "table", 1);
        let m = learned.model([]);
        let close = |a: f64, b: f64| (a - b).abs() < 1e-12;
        assert!(close(m.transition("cup", "bed"), 3.0 / 7.5));
        assert!(close(m.transition("cup", "cup"), 1.0 / 7.5));
        assert!(close(m.transition("cup", "table"), 3.5 / 7.5));
        assert!(close(m.transition("bed", "cup"), 1.5 / 3.5));
        assert!(close(m.transition("table", "bed"), 1.0 / 3.0), "a row without any count is uniform");
        assert_eq!(learned.pseudo_count("cup", "table"), 2.5);
        // Whole counts for the csv: 2.5 rounds to 3 (half away from zero), 0.5 to 1.
        assert_eq!(learned.combined_counts().get("cup", "table"), 3);
        assert_eq!(learned.combined_counts().get("bed", "cup"), 1);
        assert_eq!(learned.combined_counts().get("cup", "bed"), 2);
    }

    #[test]
    fn weight_zero_is_a_model_of_the_site_alone_and_the_weight_is_checked() {
        let mut learned = LearnedModel::new(configured(), 0.0, 1.0).unwrap();
        let mut site = TransitionCounts::new();
        site.add("table", "bed", 4);
        site.add("bed", "table", 1);
        learned.set_observed(site.clone());
        let m = learned.model([]);
        // The configured classes stay in the vocabulary, with smoothing mass only.
        let reference = InteractionModel::new(&site, 1.0, ["cup"]).unwrap();
        for a in ["bed", "cup", "table"] {
            for b in ["bed", "cup", "table"] {
                assert!((m.transition(a, b) - reference.transition(a, b)).abs() < 1e-15, "{a} → {b}");
            }
        }
        assert_eq!(LearnedModel::new(configured(), -0.1, 1.0).unwrap_err(), ModelError::BadWeight(-0.1));
        assert!(LearnedModel::new(configured(), f64::NAN, 1.0).is_err());
        assert_eq!(LearnedModel::new(configured(), 1.0, -1.0).unwrap_err(), ModelError::BadAlpha(-1.0));
    }

    #[test]
    fn many_observations_outweigh_a_wrong_configuration() {
        // Configured: cup → table always; the site: cup → bed 9 times in 10.
        let mut learned = LearnedModel::new(configured(), 1.0, 1.0).unwrap();
        learned.observe("cup", "bed", 9000);
        learned.observe("cup", "table", 1000);
        let p = learned.model([]).transition("cup", "bed");
        // (9000 + 1) / (3 + 10000 + 3)
        assert!((p - 9001.0 / 10006.0).abs() < 1e-12 && p > 0.89);
    }
}
