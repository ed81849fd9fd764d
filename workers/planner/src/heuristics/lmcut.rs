//! LM-cut (Helmert & Domshlak 2009): repeatedly find a cut of the justification graph between
//! the current state and the goal, add its cheapest operator cost, and discount the cut
//! (admissible, and the usual choice for optimal planning).
use super::relaxed::{Combine, Exploration, PreconditionChoice, RelaxedTask, INFINITE};
use super::{Evaluation, Heuristic};
use crate::ground::State;
use crate::hash::FastMap;
use crate::rows::Rows;
use std::collections::VecDeque;

/// How many operators the landmarks kept for recently evaluated states may hold in all
/// (64 MiB): a best-first search evaluates most children within a few thousand evaluations of
/// their parent, and one 31-location restaurant state's cuts hold about 6,000 operators.
const RECENT_OPERATORS: usize = 1 << 24;

/// Disjunctive action landmarks of a state with their costs, as LM-cut found them.
#[derive(Debug, Clone, Default)]
pub(crate) struct Cuts {
    ops: Vec<u32>,
    ends: Vec<u32>,
    weights: Vec<u64>,
}

impl Cuts {
    fn clear(&mut self) {
        self.ops.clear();
        self.ends.clear();
        self.weights.clear();
    }

    fn push(&mut self, ops: impl Iterator<Item = u32>, weight: u64) {
        self.ops.extend(ops);
        self.ends.push(self.ops.len() as u32);
        self.weights.push(weight);
    }

    pub(crate) fn len(&self) -> usize {
        self.weights.len()
    }

    /// Cut `k`'s operators and cost.
    pub(crate) fn get(&self, k: usize) -> (&[u32], u64) {
        let start = if k == 0 { 0 } else { self.ends[k - 1] as usize };
        (&self.ops[start..self.ends[k] as usize], self.weights[k])
    }
}

/// The LM-cut heuristic.
pub struct LmCut {
    task: RelaxedTask,
    base_costs: Vec<u64>,
    costs: Vec<u64>,
    exploration: Exploration,
    pcf: PreconditionChoice,
    in_goal_zone: Vec<bool>,
    reached: Vec<bool>,
    /// Per operator, whether it is in the cut being built (so each enters once).
    in_cut: Vec<bool>,
    /// Reused buffers: the state's facts, a DFS stack, the cut.
    initial: Vec<u32>,
    stack: Vec<u32>,
    cut: Vec<usize>,
    producers: Rows,
    /// The value of the last evaluation (the sum of its cuts' costs).
    last_h: u64,
    /// The operator of `task` standing for each grounded operator
    /// ([`RelaxedTask::image_of_grounded`]).
    image: Vec<u32>,
    /// The landmarks of the last evaluation, and of recent ones by search node.
    current: Cuts,
    recent: FastMap<u32, Cuts>,
    /// The nodes in `recent`, oldest first.
    recent_order: VecDeque<u32>,
    /// Operators in `recent`'s cuts.
    recent_operators: usize,
}

impl LmCut {
    /// LM-cut for a relaxed task.
    pub fn new(task: RelaxedTask) -> Self {
        let base_costs: Vec<u64> = task.ops.iter().map(|o| o.cost).collect();
        let producers = task.producers();
        let n_facts = task.facts;
        let n_ops = task.ops.len();
        let image = task.image_of_grounded();
        Self {
            task,
            costs: base_costs.clone(),
            base_costs,
            exploration: Exploration::default(),
            pcf: PreconditionChoice::default(),
            in_goal_zone: vec![false; n_facts],
            reached: vec![false; n_facts],
            in_cut: vec![false; n_ops],
            initial: Vec::new(),
            stack: Vec::new(),
            cut: Vec::new(),
            producers,
            last_h: 0,
            image,
            current: Cuts::default(),
            recent: FastMap::default(),
            recent_order: VecDeque::new(),
            recent_operators: 0,
        }
    }
}

impl LmCut {
    /// The relaxed task it runs on.
    pub(crate) fn task(&self) -> &RelaxedTask {
        &self.task
    }

    /// The landmarks of the last evaluation: those filed for search node `node`, or of the
    /// last evaluation without a node.
    pub(crate) fn cuts_of(&self, node: Option<u32>) -> Option<&Cuts> {
        match node {
            Some(id) => self.recent.get(&id),
            None => Some(&self.current),
        }
    }

    /// LM-cut of `state`, starting from the landmarks found for the state of search node
    /// `parent.0` that do not contain the relaxed operator of grounded operator `parent.1`
    /// (incremental LM-cut, Pommerening & Helmert 2012). They are landmarks of this state
    /// too: a relaxed plan from here, after the operator, is one from the parent. So their
    /// costs come off first and count in the estimate, and the cuts found after them
    /// complete a cost partitioning; most of the parent's cuts are still there and need
    /// not be found again. `node` files this evaluation's landmarks for its own children.
    pub(crate) fn compute(
        &mut self,
        state: &State,
        node: Option<u32>,
        parent: Option<(u32, u32)>,
    ) -> Evaluation {
        self.costs.copy_from_slice(&self.base_costs);
        self.last_h = 0;
        let mut h = 0u64;
        self.current.clear();
        let inherited = parent.and_then(|(p, op)| {
            let image = self.image.get(op as usize).copied().unwrap_or(u32::MAX);
            self.recent.get(&p).map(|cuts| (cuts, image))
        });
        if let Some((cuts, image)) = inherited {
            for k in 0..cuts.len() {
                let (ops, weight) = cuts.get(k);
                if ops.contains(&image) {
                    continue;
                }
                for &o in ops {
                    self.costs[o as usize] -= weight;
                }
                h += weight;
                self.current.push(ops.iter().copied(), weight);
            }
        }
        let goal = self.task.goal_fact as usize;
        // A complete exploration: every relaxed-reachable operator must be in the
        // justification graph, or a cut could miss one and stop being a landmark.
        let mut g =
            self.exploration
                .run_to_completion(&self.task, state, &self.costs, Combine::Max);
        if g == INFINITE {
            return Evaluation {
                value: None,
                preferred: Vec::new(),
            };
        }
        // Precondition choice: the most expensive precondition of each reached operator
        // (kept up to date by the incremental updates below).
        self.pcf.reset(self.task.ops.len(), self.task.facts);
        let fc = &self.exploration.fact_cost;
        for i in 0..self.task.ops.len() {
            if self.exploration.reached(i) {
                let p = *self
                    .task
                    .pre_of(i)
                    .iter()
                    .max_by_key(|&&p| fc[p as usize])
                    .expect("non-empty pre");
                self.pcf.set(i, p);
            }
        }
        self.task.initial_facts_into(state, &mut self.initial);
        let mut stack = std::mem::take(&mut self.stack);
        let mut cut = std::mem::take(&mut self.cut);
        loop {
            if g == 0 {
                break;
            }
            // Goal zone: facts from which the goal is reached by zero-cost justification edges.
            self.in_goal_zone.fill(false);
            self.in_goal_zone[goal] = true;
            stack.clear();
            stack.push(goal as u32);
            while let Some(f) = stack.pop() {
                for &o in self.producers.get(f as usize) {
                    let o = o as usize;
                    if self.exploration.reached(o) && self.costs[o] == 0 {
                        let p = self.pcf.of_op[o] as usize;
                        if !self.in_goal_zone[p] {
                            self.in_goal_zone[p] = true;
                            stack.push(p as u32);
                        }
                    }
                }
            }
            // Forward from the state, never entering the goal zone; operators with an effect
            // in it form the cut (their other effects are still reached).
            self.reached.fill(false);
            stack.clear();
            stack.extend_from_slice(&self.initial);
            for &f in &stack {
                self.reached[f as usize] = true;
            }
            cut.clear();
            while let Some(f) = stack.pop() {
                for &o in &self.pcf.ops_of[f as usize] {
                    let oi = o as usize;
                    for &a in self.task.adds_of(oi) {
                        let a = a as usize;
                        if self.in_goal_zone[a] {
                            if !self.in_cut[oi] {
                                self.in_cut[oi] = true;
                                cut.push(oi);
                            }
                        } else if !self.reached[a] {
                            self.reached[a] = true;
                            stack.push(a as u32);
                        }
                    }
                }
            }
            // Ascending, as the hmax update's order of equal costs depends on it.
            cut.sort_unstable();
            for &o in &cut {
                self.in_cut[o] = false;
            }
            let m = cut
                .iter()
                .map(|&o| self.costs[o])
                .min()
                .expect("a non-empty cut");
            if m == 0 {
                // Cannot happen with a correct goal zone; guard against looping forever.
                break;
            }
            h += m;
            for &o in &cut {
                self.costs[o] -= m;
            }
            self.current.push(cut.iter().map(|&o| o as u32), m);
            // hmax after the discount, updated from the cut operators only.
            g = self
                .exploration
                .decrease_max(&self.task, &self.costs, &cut, &mut self.pcf);
        }
        self.stack = stack;
        self.cut = cut;
        self.last_h = h;
        if let Some(id) = node {
            // The oldest go first; the last one evicted lends its buffers.
            let mut kept = Cuts::default();
            while self.recent_operators + self.current.ops.len() > RECENT_OPERATORS {
                let Some(oldest) = self.recent_order.pop_front() else {
                    break;
                };
                if let Some(old) = self.recent.remove(&oldest) {
                    self.recent_operators -= old.ops.len();
                    kept = old;
                }
            }
            std::mem::swap(&mut kept, &mut self.current);
            self.recent_operators += kept.ops.len();
            if let Some(replaced) = self.recent.insert(id, kept) {
                self.recent_operators -= replaced.ops.len();
            } else {
                self.recent_order.push_back(id);
            }
        }
        Evaluation {
            value: Some(h),
            preferred: Vec::new(),
        }
    }
}

impl Heuristic for LmCut {
    fn evaluate(&mut self, state: &State) -> Evaluation {
        self.compute(state, None, None)
    }
    fn evaluate_node(
        &mut self,
        state: &State,
        node: u32,
        parent: Option<(u32, u32)>,
    ) -> Evaluation {
        self.compute(state, Some(node), parent)
    }
    fn admissible(&self) -> bool {
        true
    }
    /// The cuts of the last evaluation that do not contain `op`'s relaxed operator are still
    /// landmarks of its successor (a relaxed plan from there, after `op`, is one from the
    /// state), and their costs still a cost partitioning: their sum, the evaluation's value
    /// minus the cost the cuts took from `op`, bounds the successor; so does `h - cost`.
    /// The whole value after an operator no cut contains (most moves).
    fn successor_bound(&self, op: u32, cost: u64, h: u64) -> u64 {
        match self.image.get(op as usize) {
            Some(&o) if o != u32::MAX => {
                let o = o as usize;
                let kept = self.last_h - (self.base_costs[o] - self.costs[o]);
                // `h` may exceed the cuts' sum (a bound the search knew): h - cost holds too.
                kept.max(h.saturating_sub(cost))
            }
            _ => h.saturating_sub(cost),
        }
    }
}
