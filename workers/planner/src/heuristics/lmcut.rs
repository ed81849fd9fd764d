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
    producers: Rows,
}

impl LmCut {
    /// LM-cut for a relaxed task.
    pub fn new(task: RelaxedTask) -> Self {
        let base_costs: Vec<u64> = task.ops.iter().map(|o| o.cost).collect();
        let producers = task.producers();
        let n_facts = task.facts;
        Self {
            task,
            costs: base_costs.clone(),
            base_costs,
            exploration: Exploration::default(),
            pcf: PreconditionChoice::default(),
            in_goal_zone: vec![false; n_facts],
            reached: vec![false; n_facts],
            producers,
        }
    }
}

impl Heuristic for LmCut {
    fn evaluate(&mut self, state: &State) -> Evaluation {
        self.costs.copy_from_slice(&self.base_costs);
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
        loop {
            if g == 0 {
                break;
            }
            // Goal zone: facts from which the goal is reached by zero-cost justification edges.
            self.in_goal_zone.iter_mut().for_each(|z| *z = false);
            self.in_goal_zone[goal] = true;
            let mut stack = vec![goal as u32];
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
            self.reached.iter_mut().for_each(|r| *r = false);
            let mut stack: Vec<u32> = self.task.initial_facts(state);
            for &f in &stack {
                self.reached[f as usize] = true;
            }
            let mut cut = Vec::new();
            while let Some(f) = stack.pop() {
                for &o in &self.pcf.ops_of[f as usize] {
                    let oi = o as usize;
                    for &a in self.task.adds_of(oi) {
                        if self.in_goal_zone[a as usize] {
                            cut.push(oi);
                        } else if !self.reached[a as usize] {
                            self.reached[a as usize] = true;
                            stack.push(a);
                        }
                    }
                }
            }
            cut.sort_unstable();
            cut.dedup();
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
        Evaluation {
            value: Some(h),
            preferred: Vec::new(),
        }
    }
    fn admissible(&self) -> bool {
        true
    }
}
