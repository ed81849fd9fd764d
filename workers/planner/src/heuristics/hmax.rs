//! hmax: the cost of the most expensive precondition chain (admissible).
use super::relaxed::{Combine, Exploration, RelaxedTask, INFINITE};
use super::{Evaluation, Heuristic};
use crate::ground::State;

/// The hmax heuristic.
pub struct Hmax {
    task: RelaxedTask,
    costs: Vec<u64>,
    exploration: Exploration,
}

impl Hmax {
    /// hmax for a relaxed task.
    pub fn new(task: RelaxedTask) -> Self {
        let costs = task.ops.iter().map(|o| o.cost).collect();
        Self {
            task,
            costs,
            exploration: Exploration::default(),
        }
    }
}

impl Heuristic for Hmax {
    fn evaluate(&mut self, state: &State) -> Evaluation {
        let h = self
            .exploration
            .run(&self.task, state, &self.costs, Combine::Max);
        Evaluation {
            value: (h != INFINITE).then_some(h),
            preferred: Vec::new(),
        }
    }
    fn admissible(&self) -> bool {
        true
    }
}
