//! LM-cut (Helmert & Domshlak 2009): repeatedly find a cut of the justification graph between
//! the current state and the goal, add its cheapest operator cost, and discount the cut
//! (admissible, and the usual choice for optimal planning).
use super::relaxed::{Combine, Exploration, PreconditionChoice, RelaxedTask, INFINITE};
use super::{Evaluation, Heuristic};
use crate::ground::State;
use crate::rows::Rows;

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
        }
    }
}

impl Heuristic for LmCut {
    fn evaluate(&mut self, state: &State) -> Evaluation {
        self.costs.copy_from_slice(&self.base_costs);
        self.last_h = 0;
        let mut h = 0u64;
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
            // hmax after the discount, updated from the cut operators only.
            g = self
                .exploration
                .decrease_max(&self.task, &self.costs, &cut, &mut self.pcf);
        }
        self.stack = stack;
        self.cut = cut;
        self.last_h = h;
        Evaluation {
            value: Some(h),
            preferred: Vec::new(),
        }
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
