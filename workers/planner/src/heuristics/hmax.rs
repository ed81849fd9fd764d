//! hmax (the most expensive precondition chain; admissible) and hadd (the sum over
//! preconditions; inadmissible, more informative): one cost propagation, two combinations.
use super::relaxed::{Combine, Exploration, RelaxedTask, INFINITE};
use super::{Evaluation, Heuristic};
use crate::ground::{GroundTask, State};

/// Evaluations hmax makes on its task before it swaps in the projected one
/// ([`Propagation::hmax_projecting`]): projecting a 36,000-operator restaurant task costs
/// about as much as 70 evaluations save, and most searches end far sooner.
pub const EVALUATIONS_BEFORE_PROJECTING: u64 = 256;

/// A deferred replacement of the relaxed task by an equivalent one.
type Replacement<'a> = Box<dyn FnOnce(&RelaxedTask) -> RelaxedTask + 'a>;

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
    /// hmax that, after [`EVALUATIONS_BEFORE_PROJECTING`] evaluations, continues on `task`'s
    /// parameter projection ([`RelaxedTask::factored`]): the same values, found faster, and
    /// no projection cost for the many short searches.
    pub fn hmax_projecting(relaxed: RelaxedTask, task: &'a GroundTask) -> Self {
        let plain = Propagation::hmax(relaxed);
        Propagation {
            task: plain.task,
            costs: plain.costs,
            exploration: plain.exploration,
            combine: plain.combine,
            evaluations: 0,
            replace_later: Some(Box::new(move |r: &RelaxedTask| r.factored(task))),
        }
    }
}

impl Heuristic for Propagation<'_> {
    fn evaluate(&mut self, state: &State) -> Evaluation {
        self.evaluations += 1;
        if self.evaluations > EVALUATIONS_BEFORE_PROJECTING {
            if let Some(replace) = self.replace_later.take() {
                self.task = replace(&self.task);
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
