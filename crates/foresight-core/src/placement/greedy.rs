//! The greedy choice of targets for several robots (a facility-location problem),
//! evaluated lazily, with the candidates' sums added several at a time.

use super::table::DistanceTable;
use std::cmp::{Ordering, Reverse};
use std::collections::BinaryHeap;

/// The distance the greedy choice gives an unreachable goal, metres: farther than any
/// building, so a candidate that reaches more goals always ranks first.
const UNREACHABLE_M: f64 = 1e9;

/// How many candidates' sums are added at once, in the full passes and in the lazy
/// re-evaluations. One candidate's sum is a chain of dependent additions, each waiting for
/// the last; interleaving eight keeps the adder busy and eight rows streaming from memory,
/// while each sum still adds its terms in goal order, so every sum is the same number.
/// On the scale floor a 100-robot round fell from 45–59 ms to 28–29 ms (4 lanes: 29–33).
const LANES: usize = 8;

/// An unreachable goal (geodesic metric) counts as very far, not as ∞: ∞ − ∞ has no sign,
/// and every candidate must still be ranked by the goals it can reach.
fn near(d: f64) -> f64 {
    d.min(UNREACHABLE_M)
}

/// Goal `k`'s share of the objective with no target yet: w_k · dist(x, k).
fn total_term(w: f64, d: f64) -> f64 {
    w * near(d)
}

/// Goal `k`'s share of a candidate's gain: w_k · max(0, best_k − dist(x, k)).
fn gain_term(w: f64, best: f64, d: f64) -> f64 {
    w * (best - near(d)).max(0.0)
}

/// The greedy choice of up to `robots` targets among the `admissible` candidates (rows of
/// `table`), as positions in that list: each pick minimises Σ_k w_k · min(best_k,
/// dist(x, k)), where `best_k` is the distance from the nearest target picked so far to
/// goal k (weights `weight[k]`, ≥ 0 as the laziness needs). Ties go to the lowest position.
///
/// Why lazy: after the first pick, minimising that sum is maximising the gain
/// Σ_k w_k · max(0, best_k − dist(x, k)), and a candidate's gain can only shrink as
/// targets are added (`best_k` only falls: the objective is submodular). So a gain
/// computed in an earlier round bounds the current one from above; the candidate with the
/// largest bound is recomputed, and taken if it still leads (Minoux's lazy greedy). The
/// picks are those of the plain greedy, which re-evaluates every candidate every round.
///
/// Why in groups: on the scale floor (6,700 admissible candidates, 500 goals, 100 robots)
/// the lazy rounds still re-evaluate ~320 candidates each, five times the full pass. So
/// the top [`LANES`] stale bounds are popped and re-evaluated together. Refreshing a bound
/// is always valid, and a candidate is taken only when its fresh gain is on top: the picks
/// are the same, at the cost of at most `LANES − 1` extra evaluations per round.
pub(super) fn greedy_targets(table: &DistanceTable, admissible: &[usize], weight: &[f64], robots: usize) -> Vec<usize> {
    /// A candidate's gain bound, ordered by gain, then by lower position.
    struct Bound {
        gain: f64,
        round: usize,
        a: usize,
    }
    impl PartialEq for Bound {
        fn eq(&self, other: &Self) -> bool {
            self.cmp(other) == Ordering::Equal
        }
    }
    impl Eq for Bound {}
    impl PartialOrd for Bound {
        fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
            Some(self.cmp(other))
        }
    }
    impl Ord for Bound {
        fn cmp(&self, other: &Self) -> Ordering {
            self.gain.total_cmp(&other.gain).then_with(|| Reverse(self.a).cmp(&Reverse(other.a)))
        }
    }
    let n = admissible.len();
    if n == 0 || robots == 0 {
        return Vec::new();
    }
    let rows: Vec<&[f64]> = admissible.iter().map(|&c| table.row(c)).collect();
    // First pick: best_k = ∞, so the objective is Σ_k w_k · dist(x, k) itself.
    let totals = lockstep_sums(&rows, table.goals(), |k, d| total_term(weight[k], d));
    let first = (0..n).min_by(|&x, &y| totals[x].total_cmp(&totals[y])).expect("not empty");
    let mut chosen = vec![first];
    let mut best: Vec<f64> = rows[first].iter().map(|&d| near(d)).collect();
    let gains = lockstep_sums(&rows, table.goals(), |k, d| gain_term(weight[k], best[k], d));
    let mut heap: BinaryHeap<Bound> =
        (0..n).filter(|&a| a != first).map(|a| Bound { gain: gains[a], round: 1, a }).collect();
    let mut stale: Vec<usize> = Vec::with_capacity(LANES);
    for round in 1..robots {
        let pick = loop {
            // The top stale bounds, up to LANES of them, re-evaluated together.
            stale.clear();
            let mut fresh = None;
            while stale.len() < LANES {
                match heap.pop() {
                    Some(top) if top.round == round => {
                        fresh = Some(top);
                        break;
                    }
                    Some(top) => stale.push(top.a),
                    None => break,
                }
            }
            if stale.is_empty() {
                break fresh.map(|top| top.a);
            }
            heap.extend(fresh);
            // On the stack: this runs hundreds of times a round.
            let mut group: [&[f64]; LANES] = [&[]; LANES];
            for (slot, &a) in group.iter_mut().zip(&stale) {
                *slot = rows[a];
            }
            let group = &group[..stale.len()];
            let gains = lockstep_group(group, table.goals(), |k, d| gain_term(weight[k], best[k], d));
            heap.extend(stale.iter().zip(gains).map(|(&a, gain)| Bound { gain, round, a }));
        };
        let Some(a) = pick else { break };
        chosen.push(a);
        for (b, &d) in best.iter_mut().zip(rows[a]) {
            *b = b.min(near(d));
        }
    }
    chosen
}

/// `Σ_k term(k, row[k])` for each row (the first `goals` entries), added in goal order as
/// [`Iterator::sum`] adds them, [`LANES`] rows at a time.
fn lockstep_sums(rows: &[&[f64]], goals: usize, term: impl Fn(usize, f64) -> f64) -> Vec<f64> {
    let mut out = Vec::with_capacity(rows.len());
    for group in rows.chunks(LANES) {
        out.extend_from_slice(&lockstep_group(group, goals, &term)[..group.len()]);
    }
    out
}

/// [`lockstep_sums`] of up to [`LANES`] rows (the entries past `group.len()` repeat the
/// first row's sum).
fn lockstep_group(group: &[&[f64]], goals: usize, term: impl Fn(usize, f64) -> f64) -> [f64; LANES] {
    // The neutral element `sum` starts from (−0.0 in current Rust), so that even a sum of
    // no terms is the same number.
    let zero: f64 = std::iter::empty::<f64>().sum();
    let mut acc = [zero; LANES];
    let Some(first) = group.first() else { return acc };
    let rows: [&[f64]; LANES] = std::array::from_fn(|j| &group.get(j).unwrap_or(first)[..goals]);
    for k in 0..goals {
        for (a, row) in acc.iter_mut().zip(&rows) {
            *a += term(k, row[k]);
        }
    }
    acc
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    #[test]
    fn lockstep_sums_are_the_iterator_sums() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
        for _ in 0..50 {
            let goals = rng.random_range(0..9);
            let rows: Vec<Vec<f64>> = (0..rng.random_range(0..11))
                .map(|_| (0..goals).map(|_| rng.random_range(-1e3..1e3) * rng.random_range(0.0..1.0)).collect())
                .collect();
            let refs: Vec<&[f64]> = rows.iter().map(|r| r.as_slice()).collect();
            let got = lockstep_sums(&refs, goals, |k, d| d * (k as f64 + 0.1));
            let want: Vec<f64> =
                rows.iter().map(|r| r.iter().enumerate().map(|(k, &d)| d * (k as f64 + 0.1)).sum()).collect();
            assert_eq!(
                got.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
                want.iter().map(|x| x.to_bits()).collect::<Vec<_>>()
            );
        }
    }
}
