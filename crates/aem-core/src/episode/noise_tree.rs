//! The noise tree: the controller's action over a box of noisy readings, decided part by
//! part, so that a step looks only at the draws that matter.

use crate::controller::{BoxProof, Controller};
use crate::robot::Action;
use crate::sensor::SENSORS;

/// A tree over the box of every noisy reading of a pose (in quantisation levels), grown
/// on demand as steps reach its leaves.
///
/// A node is a box of levels. When it is first reached, the controller tries to prove one
/// action for it ([`Controller::prove_box`]); if it cannot, the box is split in two on the
/// input the controller names, at a level chosen by the caller, and a step goes on into
/// the half that holds its own reading of that input (one noise draw, looked at without
/// drawing the others). A step that ends in a proven leaf takes its action without the
/// other readings; one that ends in an open leaf (a box of one reading per input that is
/// still not proven, or the node budget spent) computes every reading as usual. The
/// action is the same either way: each leaf's proof holds for every reading in its box,
/// and the readings of a step lie in exactly one leaf.
#[derive(Debug, Clone, Default)]
pub(super) struct NoiseTree {
    nodes: Vec<Node>,
}

#[derive(Debug, Clone, Copy)]
struct Node {
    lo: [u16; SENSORS],
    hi: [u16; SENSORS],
    kind: Kind,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Kind {
    /// Not reached yet.
    Unexpanded,
    /// The action for every reading in the box.
    Fixed(Action),
    /// Levels `≤ at` of `input` go to node `below`, the others to `below + 1`.
    Split { input: u8, at: u16, below: u32 },
    /// Not proven and not split: a step here computes its readings.
    Open,
}

/// What a walk down a [`NoiseTree`] needs of the step: each reading's level (drawn on
/// demand), the reading of a level, and where to split an input's range.
pub(super) trait Readings {
    /// The level of input `i`'s reading this step.
    fn level(&mut self, i: usize) -> u16;
    /// The reading of level `q`.
    fn value(&self, q: u16) -> f64;
    /// Where to split input `i`'s levels `lo..=hi` (`lo < hi`): a level in `lo..hi`.
    fn split_at(&self, i: usize, lo: u16, hi: u16) -> u16;
}

impl NoiseTree {
    /// Forgets every node.
    pub(super) fn clear(&mut self) {
        self.nodes.clear();
    }

    /// Nodes in the tree.
    pub(super) fn len(&self) -> usize {
        self.nodes.len()
    }

    /// Adds a root for the box `lo..=hi` (levels); its index.
    pub(super) fn root(&mut self, lo: [u16; SENSORS], hi: [u16; SENSORS]) -> u32 {
        self.nodes.push(Node {
            lo,
            hi,
            kind: Kind::Unexpanded,
        });
        (self.nodes.len() - 1) as u32
    }

    /// The action of the step whose readings `readings` gives, from the tree at `root`;
    /// `None` when it ends in an open leaf. Grows the tree where the walk reaches unexpanded
    /// nodes, to at most `budget` nodes.
    #[inline]
    pub(super) fn decide<C: Controller + ?Sized>(
        &mut self,
        root: u32,
        controller: &C,
        readings: &mut impl Readings,
        budget: usize,
    ) -> Option<Action> {
        let mut at = root as usize;
        loop {
            match self.nodes[at].kind {
                Kind::Fixed(action) => return Some(action),
                Kind::Open => return None,
                Kind::Split {
                    input,
                    at: t,
                    below,
                } => {
                    let q = readings.level(usize::from(input));
                    let child = below as usize + usize::from(q > t);
                    // children are added after their parent: a walk only goes down
                    debug_assert!(child > at, "node {at} leads back to {child}");
                    at = child;
                }
                Kind::Unexpanded => self.expand(at, controller, readings, budget),
            }
        }
    }

    /// Proves node `at`, or splits it (children unexpanded), or leaves it open.
    #[cold]
    fn expand<C: Controller + ?Sized>(
        &mut self,
        at: usize,
        controller: &C,
        readings: &impl Readings,
        budget: usize,
    ) {
        let Node { lo, hi, .. } = self.nodes[at];
        let (lo_v, hi_v) = (lo.map(|q| readings.value(q)), hi.map(|q| readings.value(q)));
        self.nodes[at].kind = match controller.prove_box(&lo_v, &hi_v) {
            BoxProof::Action(action) => Kind::Fixed(action),
            BoxProof::Split(i) if lo[i] < hi[i] && self.nodes.len() + 2 <= budget => {
                let t = readings.split_at(i, lo[i], hi[i]).clamp(lo[i], hi[i] - 1);
                let below = self.nodes.len() as u32;
                let (mut hi_below, mut lo_above) = (hi, lo);
                hi_below[i] = t;
                lo_above[i] = t + 1;
                for (l, h) in [(lo, hi_below), (lo_above, hi)] {
                    self.root(l, h);
                }
                Kind::Split {
                    input: i as u8,
                    at: t,
                    below,
                }
            }
            _ => Kind::Open,
        };
    }

    /// Whether some node was split (for tests).
    #[cfg(test)]
    pub(super) fn has_split(&self) -> bool {
        self.nodes
            .iter()
            .any(|n| matches!(n.kind, Kind::Split { .. }))
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;
    use crate::controller::Controller;
    use crate::rng::StreamRng;

    /// Proves, for a box of one level `q` on input 0, action `q mod 4`; otherwise names
    /// input 0.
    struct Splitter;

    impl Controller for Splitter {
        fn act(&mut self, _inputs: &[f64; SENSORS], _rng: &mut StreamRng) -> Action {
            Action::Forward
        }
        fn prove_box(&self, lo: &[f64; SENSORS], hi: &[f64; SENSORS]) -> BoxProof {
            if lo[0] == hi[0] {
                BoxProof::Action(level_action((lo[0] * 1023.0).round() as u16))
            } else {
                BoxProof::Split(0)
            }
        }
    }

    fn level_action(q: u16) -> Action {
        Action::ALL[usize::from(q % 4)]
    }

    /// A step's levels, fixed; levels are readings of 1/1023; splits at the midpoint.
    struct Fixed([u16; SENSORS]);

    impl Readings for Fixed {
        fn level(&mut self, i: usize) -> u16 {
            self.0[i]
        }
        fn value(&self, q: u16) -> f64 {
            f64::from(q) / 1023.0
        }
        fn split_at(&self, _i: usize, lo: u16, hi: u16) -> u16 {
            lo + (hi - lo) / 2
        }
    }

    /// The tree over levels 0..=63 of input 0 under a budget of `budget` nodes, after a step
    /// at each level.
    fn grown(budget: usize) -> (NoiseTree, Vec<Option<Action>>) {
        let mut tree = NoiseTree::default();
        let root = tree.root([0; SENSORS], [63; SENSORS]);
        let decided = (0..64)
            .map(|q| {
                let mut levels = [0; SENSORS];
                levels[0] = q;
                tree.decide(root, &Splitter, &mut Fixed(levels), budget)
            })
            .collect();
        (tree, decided)
    }

    #[test]
    fn a_tree_within_its_budget_proves_every_level_and_one_over_it_stays_within_it() {
        // 64 leaves of one level each: 127 nodes
        let (tree, decided) = grown(127);
        assert_eq!(tree.len(), 127);
        for (q, a) in decided.iter().enumerate() {
            assert_eq!(*a, Some(level_action(q as u16)), "level {q}");
        }
        // the leaves partition the box: one leaf a level, each level in one leaf
        let mut leaves: Vec<(u16, u16)> = (tree.nodes.iter())
            .filter(|n| matches!(n.kind, Kind::Fixed(_)))
            .map(|n| (n.lo[0], n.hi[0]))
            .collect();
        leaves.sort_unstable();
        assert_eq!(leaves, (0..64).map(|q| (q, q)).collect::<Vec<_>>());
        // a budget of 9 nodes: the tree stops there, and the steps it cannot reach compute
        // their readings (None)
        let (tree, decided) = grown(9);
        assert!(tree.len() <= 9, "{} nodes over the budget of 9", tree.len());
        assert!(decided.contains(&None));
    }

    #[test]
    fn clear_forgets_every_node() {
        let (mut tree, _) = grown(127);
        tree.clear();
        assert_eq!(tree.len(), 0);
        let root = tree.root([0; SENSORS], [0; SENSORS]);
        assert_eq!(root, 0, "a cleared tree's first root is node 0");
    }
}
