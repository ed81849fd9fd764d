//! Estimators of V_AP(s), the expected cost of the next task from a state: the learned GNN
//! (native inference of a trained model) and the oracle (every task of the distribution
//! planned from the state, a home's single placements in closed form), behind one batched
//! interface.
use crate::placements::Placements;
use crate::planning::{PlanError, Planning};
use foresight_gnn::{EncodedGraph, KeptPass, PassChange};
use foresight_schema::State;
use foresight_world::scene_graph::scene_graph;

/// Scores states; every call is one batch (the anticipatory planner scores all its
/// candidate end states in one call).
pub trait CostEstimator {
    /// A short name for reports (`gnn`, `oracle`).
    fn name(&self) -> &str;
    /// V̂_AP of each state, in cost units.
    fn estimate(
        &mut self,
        planning: &mut Planning,
        states: &[State],
    ) -> Result<Vec<f64>, PlanError>;

    /// V̂_AP of each of `states`, which differ a little from `base` (annealing's proposal
    /// from the current state, candidate end states around the myopic one). Estimators
    /// that can reuse their work on `base` do; the values are [`CostEstimator::estimate`]'s.
    fn estimate_near(
        &mut self,
        planning: &mut Planning,
        base: &State,
        states: &[State],
    ) -> Result<Vec<f64>, PlanError> {
        let _ = base;
        self.estimate(planning, states)
    }
}

/// The learned estimator: a model directory loaded by `foresight_gnn::Estimator`.
pub struct Learned {
    model: foresight_gnn::Estimator,
    /// The kept forward pass of the last base state [`CostEstimator::estimate_near`] saw.
    kept: Option<(State, KeptPass)>,
    /// The last state scored from that base, and its pass as a change to the kept one
    /// (applied when that state becomes the base: an accepted proposal).
    last: Option<(State, PassChange)>,
}

impl Learned {
    /// Wraps a loaded model.
    pub fn new(model: foresight_gnn::Estimator) -> Self {
        Learned {
            model,
            kept: None,
            last: None,
        }
    }

    fn encoded(&self, planning: &Planning, state: &State) -> Result<EncodedGraph, PlanError> {
        self.model
            .encoder()
            .encode(&scene_graph(&planning.env, state))
            .map_err(|e| PlanError::Estimator(e.to_string()))
    }
}

impl CostEstimator for Learned {
    fn name(&self) -> &str {
        "gnn"
    }

    fn estimate(
        &mut self,
        planning: &mut Planning,
        states: &[State],
    ) -> Result<Vec<f64>, PlanError> {
        let graphs: Vec<_> = states
            .iter()
            .map(|s| scene_graph(&planning.env, s))
            .collect();
        self.model
            .predict(&graphs)
            .map_err(|e| PlanError::Estimator(e.to_string()))
    }

    fn estimate_near(
        &mut self,
        planning: &mut Planning,
        base: &State,
        states: &[State],
    ) -> Result<Vec<f64>, PlanError> {
        // Any kept pass gives the right values (a change recomputes whatever differs); the
        // states only choose which pass is likely nearest.
        if self.kept.as_ref().is_none_or(|(s, _)| s != base) {
            match self.last.take() {
                Some((s, change)) if s == *base && self.kept.is_some() => {
                    let (kept_state, kept) = self.kept.as_mut().expect("checked");
                    kept.apply(change);
                    *kept_state = s;
                }
                _ => {
                    let graph = self.encoded(planning, base)?;
                    match self.kept.as_mut() {
                        // Usually a state near the kept one (annealing accepting a proposal
                        // it had scored from another state): a change costs a few rows, a
                        // fresh pass all of them (7.6% of home preparation's samples).
                        Some((kept_state, kept)) if kept.graph().nodes() == graph.nodes() => {
                            let change = self
                                .model
                                .pass_change(kept, graph)
                                .expect("same node count");
                            kept.apply(change);
                            *kept_state = base.clone();
                        }
                        _ => self.kept = Some((base.clone(), self.model.keep_pass(graph))),
                    }
                }
            }
        }
        let mut values = Vec::with_capacity(states.len());
        for state in states {
            let graph = self.encoded(planning, state)?;
            let (_, kept) = self.kept.as_ref().expect("set above");
            let output = if graph.nodes() == kept.graph().nodes() {
                let change = self
                    .model
                    .pass_change(kept, graph)
                    .expect("same node count");
                let output = change.output();
                self.last = Some((state.clone(), change));
                output
            } else {
                // Another environment's state: nothing to share.
                self.last = None;
                self.model.forward_graphs(std::slice::from_ref(&graph))[0]
            };
            values.push(self.model.denormalise(output));
        }
        Ok(values)
    }
}

/// The exact V_AP: the upper bound a learned estimator is measured against. Every task of
/// the distribution is planned from the state, except a home's single placements with the
/// hand free, whose optimal cost is closed-form ([`Placements`]):
/// what lets preparation anneal on the exact V_AP in homes (5,000 proposals × up to 200
/// tasks, each a search otherwise).
#[derive(Default)]
pub struct Oracle {
    /// The closed-form placements of the last environment scored.
    placements: Option<Placements>,
}

impl CostEstimator for Oracle {
    fn name(&self) -> &str {
        "oracle"
    }

    fn estimate(
        &mut self,
        planning: &mut Planning,
        states: &[State],
    ) -> Result<Vec<f64>, PlanError> {
        if self
            .placements
            .as_ref()
            .is_none_or(|p| p.env_id != planning.env.id)
        {
            self.placements = Some(Placements::new(&planning.env));
        }
        let placements = self.placements.as_ref().expect("set above");
        let mut values = Vec::with_capacity(states.len());
        for state in states {
            let at = placements.objects_at(state);
            let mut total = 0.0;
            for i in 0..planning.tasks() {
                let cost = match placements.cost(state, &at, i) {
                    Some(c) => c,
                    None => planning.task_cost(state, i)?,
                };
                total += planning.probabilities[i] * cost as f64;
            }
            values.push(total);
        }
        Ok(values)
    }
}
