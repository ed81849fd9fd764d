//! hmax (the most expensive precondition chain; admissible) and hadd (the sum over
//! preconditions; inadmissible, more informative): one cost propagation, two combinations.
use super::relaxed::{Combine, Exploration, RelaxedTask, INFINITE};
use super::{Evaluation, Heuristic};
use crate::ground::{GroundTask, State};

/// Evaluations hmax makes on its task before it swaps in the projected one
/// ([`Propagation::projecting`]): projecting a 36,000-operator restaurant task costs
/// about as much as 70 evaluations save, and most searches end far sooner.
pub const EVALUATIONS_BEFORE_PROJECTING: u64 = 256;

/// A deferred replacement of the relaxed task by an equivalent one.
type Replacement<'a> = Box<dyn FnOnce(&RelaxedTask) -> Option<RelaxedTask> + 'a>;

/// hmax or hadd, by how precondition costs combine.
pub struct Propagation<'a> {
    task: RelaxedTask,
    costs: Vec<u64>,
    exploration: Exploration,
    combine: Combine,
    evaluations: u64,
    replace_later: Option<Replacement<'a>>,
}

impl Propagation<'static> {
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
            evaluations: 0,
            replace_later: None,
        }
    }
}

impl<'a> Propagation<'a> {
    /// This propagation continuing, after [`EVALUATIONS_BEFORE_PROJECTING`] evaluations, on
    /// the parameter projection of its task over `task` ([`RelaxedTask::factored`]): the
    /// same hmax and hadd values, found faster, and no projection cost for the many short
    /// searches.
    pub fn projecting(self, task: &'a GroundTask) -> Propagation<'a> {
        Propagation {
            task: self.task,
            costs: self.costs,
            exploration: self.exploration,
            combine: self.combine,
            evaluations: 0,
            replace_later: Some(Box::new(move |r: &RelaxedTask| r.projection_of(task))),
        }
    }
}

impl Heuristic for Propagation<'_> {
    fn evaluate(&mut self, state: &State) -> Evaluation {
        self.evaluations += 1;
        if self.evaluations > EVALUATIONS_BEFORE_PROJECTING {
            if let Some(projected) = self.replace_later.take().and_then(|r| r(&self.task)) {
                self.task = projected;
                self.costs = self.task.ops.iter().map(|o| o.cost).collect();
            }
        }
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
