//! hmax (the most expensive precondition chain; admissible) and hadd (the sum over
//! preconditions; inadmissible, more informative): one cost propagation, two combinations.
use super::relaxed::{Combine, Exploration, RelaxedTask, INFINITE};
use super::{Evaluation, Heuristic};
use crate::ground::State;

/// hmax or hadd, by how precondition costs combine.
pub struct Propagation {
    task: RelaxedTask,
    costs: Vec<u64>,
    exploration: Exploration,
    combine: Combine,
}

impl Propagation {
    /// hmax for a relaxed task.
    pub fn hmax(task: RelaxedTask) -> Self {
        Self::new(task, Combine::Max)
    }

    /// hadd for a relaxed task.
    pub fn hadd(task: RelaxedTask) -> Self {
        Self::new(task, Combine::Sum)
    }

    fn new(task: RelaxedTask, combine: Combine) -> Self {
        let costs = task.ops.iter().map(|o| o.cost).collect();
        Self {
            task,
            costs,
            exploration: Exploration::default(),
            combine,
        }
    }
}

impl Heuristic for Propagation {
    fn evaluate(&mut self, state: &State) -> Evaluation {
        let h = self
            .exploration
            .run(&self.task, state, &self.costs, self.combine);
        Evaluation {
            value: (h != INFINITE).then_some(h),
            preferred: Vec::new(),
        }
    }
    fn admissible(&self) -> bool {
        self.combine == Combine::Max
    }
    fn work(&self) -> u64 {
        self.exploration.work
    }
}
