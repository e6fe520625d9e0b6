//! The paper's metrics (Sec. 5.2): accuracy, top 5 %, A* distance to the true goal, all
//! averaged over every prediction; and the Fig. 9 statistics of one trajectory.

use serde::Serialize;

/// Ranking of a distribution: most likely first, ties to the lower index (as
/// [`foresight_core::belief::Belief::ranked`]). `None` when it is all zeros (no prediction).
pub fn most_likely(p: &[f64]) -> Option<usize> {
    let best = (0..p.len()).fold(None, |b: Option<usize>, i| match b {
        Some(j) if p[j] >= p[i] => Some(j),
        _ => Some(i),
    })?;
    (p[best] > 0.0).then_some(best)
}

/// 0-based rank of goal `g`: how many goals come before it (higher probability, or equal
/// with a lower index).
pub fn rank(p: &[f64], g: usize) -> usize {
    (0..p.len()).filter(|&i| p[i] > p[g] || (p[i] == p[g] && i < g)).count()
}

/// ⌈5 % of the candidate goals⌉, at least one.
pub fn top_k(candidates: usize) -> usize {
    (candidates * 5).div_ceil(100).max(1)
}

/// Running sums of the three metrics for one method.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Score {
    pub predictions: u64,
    pub correct: u64,
    pub top5: u64,
    /// Sum and count of finite distances (a "no prediction" has none).
    pub distance_sum: f64,
    pub distance_n: u64,
}

impl Score {
    /// Scores one prediction `p` against the true goal `truth`, with `distance(pred, truth)`
    /// the A* distance between goal centres and `k` the top-5 % size.
    pub fn add(&mut self, p: &[f64], truth: usize, k: usize, distance: impl Fn(usize, usize) -> f64) {
        self.predictions += 1;
        let Some(best) = most_likely(p) else { return };
        self.correct += u64::from(best == truth);
        self.top5 += u64::from(rank(p, truth) < k);
        let d = distance(best, truth);
        if d.is_finite() {
            self.distance_sum += d;
            self.distance_n += 1;
        }
    }

    pub fn merge(&mut self, o: &Score) {
        self.predictions += o.predictions;
        self.correct += o.correct;
        self.top5 += o.top5;
        self.distance_sum += o.distance_sum;
        self.distance_n += o.distance_n;
    }

    pub fn summary(&self) -> Summary {
        let n = self.predictions.max(1) as f64;
        Summary {
            accuracy: self.correct as f64 / n,
            top5: self.top5 as f64 / n,
            distance_m: if self.distance_n > 0 { self.distance_sum / self.distance_n as f64 } else { f64::NAN },
            predictions: self.predictions,
        }
    }
}

/// The averages, in the `eval --json` shape.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Summary {
    pub accuracy: f64,
    pub top5: f64,
    pub distance_m: f64,
    pub predictions: u64,
}

/// Fig. 9 for one trajectory: when the true goal first becomes, and when it finally stays,
/// the most likely, as fractions of the trajectory observed (the prediction's time over
/// the arrival time). `None` if it is still not the most likely at the last prediction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Convergence {
    pub first: Option<f64>,
    pub stays: Option<f64>,
    /// Times the most likely goal changed after the true goal was first found.
    pub changes_after_first: usize,
}

/// Computes [`Convergence`] from the predictions at fractions `at` of the trajectory.
pub fn convergence(predictions: &[Vec<f64>], at: &[f64], truth: usize) -> Convergence {
    let best: Vec<Option<usize>> = predictions.iter().map(|p| most_likely(p)).collect();
    let first = best.iter().position(|b| *b == Some(truth));
    let stays = match best.iter().rposition(|b| *b != Some(truth)) {
        None if !best.is_empty() => Some(0),
        None => None,
        Some(i) if i + 1 < best.len() => Some(i + 1),
        Some(_) => None,
    };
    let changes_after_first = first.map_or(0, |f| best[f..].windows(2).filter(|w| w[0] != w[1]).count());
    Convergence { first: first.map(|i| at[i]), stays: stays.map(|i| at[i]), changes_after_first }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Three goals on a line at 0, 4 and 10 m.
    fn dist(a: usize, b: usize) -> f64 {
        let x = [0.0, 4.0, 10.0];
        f64::abs(x[a] - x[b])
    }

    fn check(predictions: &[&[f64]], truth: usize, k: usize, expect: (f64, f64, f64, u64)) {
        let mut s = Score::default();
        for p in predictions {
            s.add(p, truth, k, dist);
        }
        let m = s.summary();
        assert_eq!((m.accuracy, m.top5, m.predictions), (expect.0, expect.1, expect.3), "{m:?}");
        assert!((m.distance_m - expect.2).abs() < 1e-12, "{m:?}");
    }

    #[test]
    fn known_predictions_give_known_metrics() {
        // Truth 2. Predictions: 2 (right), 0 (wrong, truth ranked 2nd), 1 (wrong, truth 3rd),
        // all-zero (no prediction). Accuracy 1/4; top-2 holds for the first two: 2/4;
        // distances 0, 10, 6 over three predictions: 16/3.
        let p: [&[f64]; 4] = [&[0.2, 0.3, 0.5], &[0.5, 0.2, 0.3], &[0.3, 0.6, 0.1], &[0.0, 0.0, 0.0]];
        check(&p, 2, 2, (0.25, 0.5, 16.0 / 3.0, 4));
        check(&p, 2, 1, (0.25, 0.25, 16.0 / 3.0, 4));
        // Ties go to the lower index: [0.5, 0.5, 0] predicts 0.
        check(&[&[0.5, 0.5, 0.0]], 1, 1, (0.0, 0.0, 4.0, 1));
        check(&[&[0.5, 0.5, 0.0]], 0, 1, (1.0, 1.0, 0.0, 1));
    }

    #[test]
    fn top_five_percent_sizes() {
        assert_eq!(top_k(19), 1);
        assert_eq!(top_k(20), 1);
        assert_eq!(top_k(21), 2);
        assert_eq!(top_k(64), 4);
        assert_eq!(top_k(0), 1);
    }

    #[test]
    fn convergence_by_hand() {
        let right: &[f64] = &[0.1, 0.9];
        let wrong: &[f64] = &[0.9, 0.1];
        let at = [0.0, 0.25, 0.5, 0.75];
        let p = |v: &[&[f64]]| v.iter().map(|x| x.to_vec()).collect::<Vec<_>>();
        let c = convergence(&p(&[wrong, right, wrong, right]), &at, 1);
        assert_eq!((c.first, c.stays, c.changes_after_first), (Some(0.25), Some(0.75), 2));
        let c = convergence(&p(&[right, right, right, right]), &at, 1);
        assert_eq!((c.first, c.stays, c.changes_after_first), (Some(0.0), Some(0.0), 0));
        let c = convergence(&p(&[right, wrong, wrong, wrong]), &at, 1);
        assert_eq!((c.first, c.stays), (Some(0.0), None));
    }
}
