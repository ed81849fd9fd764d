//! FF: the cost of a relaxed plan extracted along hadd's best supporters, and its helpful
//! actions (relaxed-plan operators applicable now) as preferred operators.
use super::relaxed::{Combine, Exploration, RelaxedTask, INFINITE};
use super::{Evaluation, Heuristic};
use crate::ground::State;

/// The FF heuristic.
pub struct Ff {
    task: RelaxedTask,
    costs: Vec<u64>,
    exploration: Exploration,
    marked_op: Vec<bool>,
    marked_fact: Vec<bool>,
}

impl Ff {
    /// FF for a relaxed task.
    pub fn new(task: RelaxedTask) -> Self {
        let costs = task.ops.iter().map(|o| o.cost).collect();
        let (n_ops, n_facts) = (task.ops.len(), task.facts);
        Self {
            task,
            costs,
            exploration: Exploration::default(),
            marked_op: vec![false; n_ops],
            marked_fact: vec![false; n_facts],
        }
    }
}

impl Heuristic for Ff {
    fn evaluate(&mut self, state: &State) -> Evaluation {
        let g = self
            .exploration
            .run(&self.task, state, &self.costs, Combine::Sum);
        if g == INFINITE {
            return Evaluation {
                value: None,
                preferred: Vec::new(),
            };
        }
        self.marked_op.iter_mut().for_each(|m| *m = false);
        self.marked_fact.iter_mut().for_each(|m| *m = false);
        let mut stack = vec![self.task.goal_fact];
        let (mut h, mut preferred) = (0u64, Vec::new());
        while let Some(f) = stack.pop() {
            if std::mem::replace(&mut self.marked_fact[f as usize], true) {
                continue;
            }
            let o = self.exploration.supporter[f as usize];
            if o == u32::MAX || std::mem::replace(&mut self.marked_op[o as usize], true) {
                continue;
            }
            let op = &self.task.ops[o as usize];
            h += op.cost;
            let pre = self.task.pre_of(o as usize);
            let applicable = pre
                .iter()
                .all(|&p| self.exploration.fact_cost[p as usize] == 0);
            if let (true, Some(orig)) = (applicable, op.original) {
                preferred.push(orig);
            }
            stack.extend(pre.iter().copied());
        }
        Evaluation {
            value: Some(h),
            preferred,
        }
    }
    fn admissible(&self) -> bool {
        false
    }
}
