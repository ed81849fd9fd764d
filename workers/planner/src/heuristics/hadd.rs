//! hadd: the sum of precondition costs (inadmissible, informative).
use super::relaxed::{Combine, Exploration, RelaxedTask, INFINITE};
use super::{Evaluation, Heuristic};
use crate::ground::State;

/// The additive heuristic.
pub struct Hadd {
    task: RelaxedTask,
    costs: Vec<u64>,
    exploration: Exploration,
}

impl Hadd {
    /// hadd for a relaxed task.
    pub fn new(task: RelaxedTask) -> Self {
        let costs = task.ops.iter().map(|o| o.cost).collect();
        Self {
            task,
            costs,
            exploration: Exploration::default(),
        }
    }
}

impl Heuristic for Hadd {
    fn evaluate(&mut self, state: &State) -> Evaluation {
        let h = self
            .exploration
            .run(&self.task, state, &self.costs, Combine::Sum);
        Evaluation {
            value: (h != INFINITE).then_some(h),
            preferred: Vec::new(),
        }
    }
    fn admissible(&self) -> bool {
        false
    }
}
