//! Heuristics: each a type implementing [`Heuristic`]. hmax, hadd and FF share the relaxed
//! exploration in [`relaxed`] (hmax and hadd are one propagation in [`hmax`]); LM-cut builds on
//! hmax with its own cut computation.
pub mod ff;
pub mod hmax;
pub mod lmcut;
pub mod opcount;
pub mod relaxed;
pub mod transport;

use crate::ground::{GoalSpec, GroundTask, State};

/// A heuristic's verdict on a state.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Evaluation {
    /// Estimated cost to the goal; `None` when the goal is unreachable even relaxed.
    pub value: Option<u64>,
    /// Operators worth trying first (FF's helpful actions); empty for the others.
    pub preferred: Vec<u32>,
}

/// Estimates the cost from a state to the goal.
pub trait Heuristic {
    /// Evaluates a state.
    fn evaluate(&mut self, state: &State) -> Evaluation;
    /// Whether it never overestimates (so A* with it is optimal).
    fn admissible(&self) -> bool;
    /// A lower bound on the cost to the goal from the successor of the state evaluated last
    /// (with value `h`) by grounded operator `op` of cost `cost`; admissible when the
    /// heuristic is. Any admissible `h` gives `h - cost` (h ≤ h*(s) ≤ cost + h*(s')), the
    /// default; LM-cut knows better ([`lmcut::LmCut`]).
    fn successor_bound(&self, op: u32, cost: u64, h: u64) -> u64 {
        let _ = op;
        h.saturating_sub(cost)
    }
    /// Evaluates the state of search node `node`, reached from node `parent` by grounded
    /// operator `op` (`None` for the root). A heuristic may reuse what it found for the
    /// parent (LM-cut starts from the parent's landmarks that `op` does not touch); the
    /// default evaluates from scratch.
    fn evaluate_node(
        &mut self,
        state: &State,
        node: u32,
        parent: Option<(u32, u32)>,
    ) -> Evaluation {
        let _ = (node, parent);
        self.evaluate(state)
    }
    /// Work done so far in deterministic units (operator visits), where the heuristic counts
    /// it; 0 otherwise.
    fn work(&self) -> u64 {
        0
    }
}

/// The heuristics by name.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum HeuristicKind {
    /// Maximum over preconditions (admissible).
    Hmax,
    /// Sum over preconditions (inadmissible).
    Hadd,
    /// Cost of a relaxed plan (inadmissible), with helpful actions.
    Ff,
    /// FF with its relaxed plan topped up where it uses atoms up more often than the state
    /// and the plan supply them ([`ff::Ff::balanced`]; inadmissible, with helpful actions).
    FfBalanced,
    /// Landmark cut (admissible).
    Lmcut,
    /// Operator counting over LM-cut's landmarks and the state equation (admissible, at
    /// least LM-cut; an LP per state).
    Opcount,
    /// LM-cut under state-equation weights from the first state's LP (admissible; one
    /// LM-cut per state).
    LmcutSeq,
    /// LM-cut plus a bound on carrying items one at a time ([`transport::TransportLmCut`];
    /// admissible, at least LM-cut; LM-cut where the task has no robot carrying items).
    LmcutTransport,
    /// LM-cut under state-equation weights with the transport bound in LM-cut's share
    /// (admissible; [`opcount::StateEquationLmCut::with_transport`]).
    LmcutSeqTransport,
}

impl HeuristicKind {
    /// Builds the heuristic for a relaxed task (the state-equation heuristics need the
    /// grounded task, [`HeuristicKind::build_projecting`]: here they are LM-cut).
    pub fn build(self, task: relaxed::RelaxedTask) -> Box<dyn Heuristic> {
        self.build_for(task, None)
    }

    /// Builds the heuristic for a relaxed task of `ground`, on its parameter projection
    /// ([`relaxed::RelaxedTask::factored`]: the same hmax, hadd and FF values, an admissible
    /// LM-cut, far fewer operators where operators have parameters no effect mentions):
    /// LM-cut from the start (it only runs in searches that take a while), the others once a
    /// search has lasted long enough to pay for it. The state-equation heuristics also read
    /// `ground`'s deletes and `goal`.
    pub fn build_projecting<'g>(
        self,
        task: relaxed::RelaxedTask,
        ground: &'g GroundTask,
        goal: &GoalSpec,
    ) -> Box<dyn Heuristic + 'g> {
        match self {
            HeuristicKind::Opcount => Box::new(opcount::OperatorCounting::new(
                task.factored(ground),
                ground,
                goal,
            )),
            // Too large for the LP: what it would come to, plain LM-cut.
            HeuristicKind::LmcutSeq if task.ops.len() > opcount::MAX_OPERATORS_FOR_WEIGHTS => {
                Box::new(lmcut::LmCut::new(task.factored(ground)))
            }
            // Too large for the LP: LM-cut with the transport bound.
            HeuristicKind::LmcutSeqTransport
                if task.ops.len() > opcount::MAX_OPERATORS_FOR_WEIGHTS =>
            {
                HeuristicKind::LmcutTransport.build_projecting(task, ground, goal)
            }
            HeuristicKind::LmcutSeqTransport => Box::new(
                opcount::StateEquationLmCut::new(task.factored(ground), ground, goal)
                    .with_transport(goal),
            ),
            HeuristicKind::LmcutSeq => Box::new(opcount::StateEquationLmCut::new(
                task.factored(ground),
                ground,
                goal,
            )),
            HeuristicKind::LmcutTransport => {
                match transport::TransportLmCut::new(task.factored(ground), ground, goal) {
                    Ok(h) => Box::new(h),
                    Err(task) => Box::new(lmcut::LmCut::new(*task)),
                }
            }
            _ => self.build_for(task, Some(ground)),
        }
    }

    fn build_for(
        self,
        task: relaxed::RelaxedTask,
        ground: Option<&GroundTask>,
    ) -> Box<dyn Heuristic + '_> {
        if let Some(g) = ground {
            return match self {
                HeuristicKind::Hmax => Box::new(hmax::Propagation::hmax(task).projecting(g)),
                HeuristicKind::Hadd => Box::new(hmax::Propagation::hadd(task).projecting(g)),
                HeuristicKind::Ff => Box::new(ff::Ff::new(task).projecting(g)),
                HeuristicKind::FfBalanced => Box::new(ff::Ff::new(task).projecting(g).balanced(g)),
                HeuristicKind::Lmcut
                | HeuristicKind::Opcount
                | HeuristicKind::LmcutSeq
                | HeuristicKind::LmcutTransport
                | HeuristicKind::LmcutSeqTransport => Box::new(lmcut::LmCut::new(task.factored(g))),
            };
        }
        match self {
            HeuristicKind::Hmax => Box::new(hmax::Propagation::hmax(task)),
            HeuristicKind::Hadd => Box::new(hmax::Propagation::hadd(task)),
            // Balancing reads the grounded task's deletes: without it, plain FF.
            HeuristicKind::Ff | HeuristicKind::FfBalanced => Box::new(ff::Ff::new(task)),
            HeuristicKind::Lmcut
            | HeuristicKind::Opcount
            | HeuristicKind::LmcutSeq
            | HeuristicKind::LmcutTransport
            | HeuristicKind::LmcutSeqTransport => Box::new(lmcut::LmCut::new(task)),
        }
    }
}
