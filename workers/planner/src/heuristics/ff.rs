//! FF: the cost of a relaxed plan extracted along hadd's best supporters, and its helpful
//! actions (relaxed-plan operators applicable now) as preferred operators.
use super::hmax::DeferredProjection;
use super::relaxed::{Combine, Exploration, RelaxedTask, INFINITE};
use super::{Evaluation, Heuristic};
use crate::ground::{GroundTask, State};

/// The FF heuristic.
pub struct Ff<'a> {
    task: RelaxedTask,
    costs: Vec<u64>,
    exploration: Exploration,
    marked_op: Vec<bool>,
    marked_fact: Vec<bool>,
    projection: DeferredProjection<'a>,
}

impl<'a> Ff<'a> {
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
            projection: DeferredProjection::new(None),
        }
    }

    /// This FF continuing, after [`super::hmax::EVALUATIONS_BEFORE_PROJECTING`]
    /// evaluations, on the parameter projection of its task over `task`
    /// ([`RelaxedTask::factored`]): the same hadd costs, and relaxed plans of the same cost;
    /// the helpful actions of a projected operator are the grounded operators it stands for
    /// that apply in the state.
    pub fn projecting(mut self, task: &'a GroundTask) -> Self {
        self.projection = DeferredProjection::new(Some(task));
        self
    }
}

impl Heuristic for Ff<'_> {
    fn evaluate(&mut self, state: &State) -> Evaluation {
        if let Some(projected) = self.projection.due(&self.task) {
            self.task = projected;
            self.costs = self.task.ops.iter().map(|o| o.cost).collect();
            self.marked_op = vec![false; self.task.ops.len()];
            self.marked_fact = vec![false; self.task.facts];
        }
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
            match (applicable, op.original, &self.task.projection) {
                (true, Some(orig), _) => preferred.push(orig),
                (true, None, Some(projection)) => preferred
                    .extend(projection.applicable_members(o as usize, &self.exploration.fact_cost)),
                _ => {}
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
