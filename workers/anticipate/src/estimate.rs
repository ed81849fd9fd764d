//! Estimators of V_AP(s), the expected cost of the next task from a state: the learned GNN
//! (native inference of a trained model) and the oracle (every task of the distribution
//! planned from the state), behind one batched interface.
use crate::planning::{PlanError, Planning};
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
}

/// The learned estimator: a model directory loaded by `foresight_gnn::Estimator`.
pub struct Learned {
    model: foresight_gnn::Estimator,
}

impl Learned {
    /// Wraps a loaded model.
    pub fn new(model: foresight_gnn::Estimator) -> Self {
        Learned { model }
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
}

/// The exact V_AP: the upper bound a learned estimator is measured against.
pub struct Oracle;

impl CostEstimator for Oracle {
    fn name(&self) -> &str {
        "oracle"
    }

    fn estimate(
        &mut self,
        planning: &mut Planning,
        states: &[State],
    ) -> Result<Vec<f64>, PlanError> {
        states.iter().map(|s| planning.exact_value(s)).collect()
    }
}
