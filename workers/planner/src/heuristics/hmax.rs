//! hmax (the most expensive precondition chain; admissible) and hadd (the sum over
//! preconditions; inadmissible, more informative): one cost propagation, two combinations.
use super::relaxed::{Combine, Exploration, RelaxedTask, INFINITE};
use super::{Evaluation, Heuristic};
use crate::ground::{GroundTask, State};

/// Evaluations hmax makes on its task before it swaps in the projected one
/// ([`Propagation::projecting`]): projecting a 36,000-operator restaurant task costs
/// about as much as 70 evaluations save, and most searches end far sooner.
pub const EVALUATIONS_BEFORE_PROJECTING: u64 = 256;

/// The switch of hmax, hadd and FF to their relaxed task's parameter projection
/// ([`RelaxedTask::projection_of`]) after [`EVALUATIONS_BEFORE_PROJECTING`] evaluations;
/// never without the grounded task.
pub(crate) struct DeferredProjection<'a> {
    evaluations: u64,
    ground: Option<&'a GroundTask>,
}

impl<'a> DeferredProjection<'a> {
    /// A switch over `ground`'s relaxed tasks (none: never).
    pub(crate) fn new(ground: Option<&'a GroundTask>) -> Self {
        Self {
            evaluations: 0,
            ground,
        }
    }

    /// Counts an evaluation of `task`; its projection when it is due (once, and only if
    /// the projection merges anything).
    pub(crate) fn due(&mut self, task: &RelaxedTask) -> Option<RelaxedTask> {
        self.evaluations += 1;
        if self.evaluations <= EVALUATIONS_BEFORE_PROJECTING {
            return None;
        }
        task.projection_of(self.ground.take()?)
    }
}

/// hmax or hadd, by how precondition costs combine.
pub struct Propagation<'a> {
    task: RelaxedTask,
    costs: Vec<u64>,
    exploration: Exploration,
    combine: Combine,
    projection: DeferredProjection<'a>,
}

impl<'a> Propagation<'a> {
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
            projection: DeferredProjection::new(None),
        }
    }

    /// This propagation continuing, after [`EVALUATIONS_BEFORE_PROJECTING`] evaluations, on
    /// the parameter projection of its task over `task` ([`RelaxedTask::factored`]): the
    /// same hmax and hadd values, found faster, and no projection cost for the many short
    /// searches.
    pub fn projecting(mut self, task: &'a GroundTask) -> Self {
        self.projection = DeferredProjection::new(Some(task));
        self
    }
}

impl Heuristic for Propagation<'_> {
    fn evaluate(&mut self, state: &State) -> Evaluation {
        if let Some(projected) = self.projection.due(&self.task) {
            self.task = projected;
            self.costs = self.task.ops.iter().map(|o| o.cost).collect();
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
