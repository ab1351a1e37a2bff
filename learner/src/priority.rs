//! Prioritized replay (Schaul et al. 2016, proportional): each slot of the replay buffer has a
//! priority (|TD error| + a floor)^alpha, kept in a sum tree so that a batch is drawn with
//! probability proportional to it (one draw in each of `count` equal strata of the total) and
//! weighted by the importance correction (N P(i))^-beta over the batch's largest.

use serde::{Deserialize, Serialize};

/// The settings of prioritized replay: `alpha` (0: uniform, 1: fully proportional) and the
/// importance correction's exponent `beta` at the first match, which rises linearly to 1 at the
/// run's last (Schaul et al.'s annealing).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Prioritized {
    pub alpha: f64,
    pub beta: f64,
}

impl Prioritized {
    /// The importance exponent during match `match_index` of `matches`.
    pub fn beta_at(&self, match_index: u64, matches: u64) -> f64 {
        let progress = match_index as f64 / matches.max(1) as f64;
        (self.beta + (1.0 - self.beta) * progress).min(1.0)
    }

    pub fn validate(&self) -> Result<(), String> {
        if !(self.alpha > 0.0 && self.alpha <= 1.0 && (0.0..=1.0).contains(&self.beta)) {
            return Err(format!(
                "prioritized replay alpha {} must lie in (0, 1] and beta {} in [0, 1]",
                self.alpha, self.beta
            ));
        }
        Ok(())
    }
}

impl std::str::FromStr for Prioritized {
    type Err = String;
    /// `ALPHA,BETA`, e.g. `0.6,0.4`.
    fn from_str(s: &str) -> Result<Prioritized, String> {
        let bad = || format!("prioritized replay {s:?}: ALPHA,BETA (e.g. 0.6,0.4) or none");
        let (alpha, beta) = s.split_once(',').ok_or_else(bad)?;
        let parse = |v: &str| v.trim().parse::<f64>().map_err(|_| bad());
        let prioritized = Prioritized { alpha: parse(alpha)?, beta: parse(beta)? };
        prioritized.validate()?;
        Ok(prioritized)
    }
}

impl std::fmt::Display for Prioritized {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{},{}", self.alpha, self.beta)
    }
}

/// The smallest |TD error| a priority is made of, so that no transition is never drawn again.
const ERROR_FLOOR: f64 = 1e-3;

/// Sums over a power-of-two number of leaves: node 1 is the root, node k's children are 2k and
/// 2k + 1, leaf i is node `leaves + i`. Each node is recomputed from its children on a change, so
/// rounding does not accumulate.
#[derive(Clone, Debug)]
struct SumTree {
    leaves: usize,
    nodes: Vec<f64>,
}

impl SumTree {
    fn new(capacity: usize) -> SumTree {
        let leaves = capacity.next_power_of_two();
        SumTree { leaves, nodes: vec![0.0; 2 * leaves] }
    }

    fn total(&self) -> f64 {
        self.nodes[1]
    }

    fn get(&self, slot: usize) -> f64 {
        self.nodes[self.leaves + slot]
    }

    fn set(&mut self, slot: usize, value: f64) {
        let mut node = self.leaves + slot;
        self.nodes[node] = value;
        while node > 1 {
            node /= 2;
            self.nodes[node] = self.nodes[2 * node] + self.nodes[2 * node + 1];
        }
    }

    /// The leaf where the running sum first exceeds `mass` (in [0, total)).
    fn find(&self, mut mass: f64) -> usize {
        let mut node = 1;
        while node < self.leaves {
            let left = self.nodes[2 * node];
            if mass < left || self.nodes[2 * node + 1] <= 0.0 {
                node *= 2;
            } else {
                mass -= left;
                node = 2 * node + 1;
            }
        }
        node - self.leaves
    }
}

/// The priorities of a replay buffer's slots and what the last batch drew.
#[derive(Clone, Debug)]
pub struct Priorities {
    settings: Prioritized,
    tree: SumTree,
    /// The largest priority given so far: a new transition's, so that it is drawn soon.
    max_priority: f64,
    /// The importance exponent of the next batches.
    beta: f64,
    /// The slots of the last batch, in its row order.
    drawn: Vec<usize>,
}

impl Priorities {
    pub fn new(capacity: usize, settings: Prioritized) -> Priorities {
        Priorities {
            settings,
            tree: SumTree::new(capacity),
            max_priority: 1.0,
            beta: settings.beta,
            drawn: Vec::new(),
        }
    }

    /// The memory the tree holds.
    pub fn memory_bytes(&self) -> usize {
        std::mem::size_of_val(&self.tree.nodes[..])
    }

    pub fn set_beta(&mut self, beta: f64) {
        self.beta = beta;
    }

    /// A slot just written: the largest priority so far.
    pub fn inserted(&mut self, slot: usize) {
        self.tree.set(slot, self.max_priority);
    }

    pub fn priority(&self, slot: usize) -> f64 {
        self.tree.get(slot)
    }

    /// Sets a slot's priority as it is (a restored checkpoint's).
    pub fn restore(&mut self, slot: usize, priority: f64) {
        self.tree.set(slot, priority);
        self.max_priority = self.max_priority.max(priority);
    }

    /// Draws `count` slots of the first `len`, one in each equal stratum of the total priority,
    /// into `slots`, and their importance weights (the largest 1) into `weights`.
    pub fn draw(
        &mut self,
        count: usize,
        len: usize,
        uniform: impl FnMut() -> f64,
        slots: &mut Vec<usize>,
        weights: &mut Vec<f32>,
    ) {
        let mut uniform = uniform;
        let total = self.tree.total();
        let stratum = total / count as f64;
        slots.clear();
        weights.clear();
        for k in 0..count {
            let mass = ((k as f64 + uniform()) * stratum).min(total * (1.0 - f64::EPSILON));
            let slot = self.tree.find(mass).min(len - 1);
            slots.push(slot);
        }
        // (N P(i))^-beta, over the batch's largest: the smallest probability weighs most.
        let smallest = slots.iter().map(|&s| self.tree.get(s)).fold(f64::INFINITY, f64::min);
        for &slot in slots.iter() {
            weights.push((smallest / self.tree.get(slot)).powf(self.beta) as f32);
        }
        self.drawn.clone_from(slots);
    }

    /// The last batch's rows get their new priorities from their absolute TD errors.
    pub fn update(&mut self, td_errors: &[f32]) {
        assert_eq!(td_errors.len(), self.drawn.len(), "one TD error per row drawn");
        for (k, &error) in td_errors.iter().enumerate() {
            let priority = (f64::from(error) + ERROR_FLOOR).powf(self.settings.alpha);
            self.max_priority = self.max_priority.max(priority);
            self.tree.set(self.drawn[k], priority);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_xoshiro::Xoshiro256PlusPlus;

    #[test]
    fn the_tree_sums_and_finds_by_mass() {
        let mut tree = SumTree::new(5);
        assert_eq!(tree.leaves, 8);
        for (slot, value) in [1.0, 2.0, 0.0, 3.0, 4.0].into_iter().enumerate() {
            tree.set(slot, value);
        }
        assert_eq!(tree.total(), 10.0);
        let found: Vec<usize> =
            [0.0, 0.99, 1.0, 2.99, 3.0, 5.99, 6.0, 9.99].iter().map(|&m| tree.find(m)).collect();
        assert_eq!(found, vec![0, 0, 1, 1, 3, 3, 4, 4], "slot 2 (priority 0) is never found");
        tree.set(4, 0.5);
        assert_eq!(tree.total(), 6.5);
    }

    #[test]
    fn draws_follow_the_priorities_and_weights_correct_them() {
        let settings = Prioritized { alpha: 1.0, beta: 1.0 };
        let mut priorities = Priorities::new(4, settings);
        for (slot, p) in [1.0, 2.0, 3.0, 4.0].into_iter().enumerate() {
            priorities.restore(slot, p);
        }
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(3);
        let (mut slots, mut weights) = (Vec::new(), Vec::new());
        let mut counts = [0u32; 4];
        let draws = 20_000;
        for _ in 0..draws / 10 {
            priorities.draw(10, 4, || rng.random::<f64>(), &mut slots, &mut weights);
            for (&slot, &weight) in slots.iter().zip(&weights) {
                counts[slot] += 1;
                // beta 1: weights cancel the probabilities (over the batch's smallest).
                let smallest = slots.iter().map(|&s| s as f64 + 1.0).fold(f64::MAX, f64::min);
                assert!((f64::from(weight) - smallest / (slot as f64 + 1.0)).abs() < 1e-6);
            }
        }
        // Stratified draws: each count within 4.5 binomial standard errors (an upper bound).
        for (slot, &c) in counts.iter().enumerate() {
            let p = (slot as f64 + 1.0) / 10.0;
            let sd = (draws as f64 * p * (1.0 - p)).sqrt();
            assert!((f64::from(c) - draws as f64 * p).abs() < 4.5 * sd, "{counts:?}");
        }
    }

    #[test]
    fn new_slots_get_the_largest_priority_and_errors_set_theirs() {
        let mut priorities = Priorities::new(8, Prioritized { alpha: 0.5, beta: 0.4 });
        priorities.inserted(0);
        assert_eq!(priorities.priority(0), 1.0);
        let (mut slots, mut weights) = (Vec::new(), Vec::new());
        priorities.draw(1, 1, || 0.5, &mut slots, &mut weights);
        assert_eq!((slots[0], weights[0]), (0, 1.0));
        priorities.update(&[3.999]);
        assert!((priorities.priority(0) - 2.0).abs() < 1e-6, "(3.999 + 0.001)^0.5");
        priorities.inserted(1);
        assert!((priorities.priority(1) - 2.0).abs() < 1e-6, "the largest so far");
    }

    #[test]
    fn settings_parse_anneal_and_refuse() {
        let p: Prioritized = "0.6,0.4".parse().unwrap();
        assert_eq!(p, Prioritized { alpha: 0.6, beta: 0.4 });
        assert_eq!(p.to_string().parse::<Prioritized>(), Ok(p));
        assert_eq!(p.beta_at(0, 100), 0.4);
        assert!((p.beta_at(50, 100) - 0.7).abs() < 1e-12);
        assert_eq!(p.beta_at(100, 100), 1.0);
        for bad in ["0.6", "0,0.4", "1.5,0.4", "0.6,2", "a,b", "0.6,-0.1"] {
            assert!(bad.parse::<Prioritized>().is_err(), "{bad}");
        }
    }
}
