//! The labelled record of one state: the one definition both sinks (Parquet shards and MCAP
//! logs) derive from.
//!
//! A [`Record`] holds the ids (sweep, environment, state, seed), the raw state, its scene
//! graph, the label V_AP(s) = Σ P(τ) V_τ(s) over the environment's task distribution and, per
//! task, the optimal cost, the plan and deterministic planner counters. Wall-clock times are
//! deliberately absent: the same sweep must give the same records whatever the worker count.
//!
//! In MCAP a record is split into messages on four topics ([`topics`]): the environment once
//! per log, then per state a [`SceneGraphMessage`], one [`PlanMessage`] per task and a
//! [`LabelMessage`]; [`Record::from_messages`] joins them back. In Parquet a record is one row
//! whose columns are listed in [`PARQUET_COLUMNS`].
use crate::scene_graph::SceneGraph;
use crate::state::State;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// Identifies a record within a sweep.
#[derive(
    Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize, JsonSchema,
)]
pub struct RecordId {
    /// The sweep's id (from its configuration).
    pub sweep_id: String,
    /// The environment's id.
    pub env_id: String,
    /// Position of the environment in the sweep.
    pub env_index: u32,
    /// Position of the state among its environment's states.
    pub state_id: u32,
    /// Seed the state was sampled from.
    pub state_seed: u64,
}

impl std::fmt::Display for RecordId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{}/{} (env {}) state {} (seed {})",
            self.sweep_id, self.env_id, self.env_index, self.state_id, self.state_seed
        )
    }
}

/// One task planned from the record's state.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct TaskLabel {
    /// The task's id in the environment's distribution.
    pub task_id: String,
    /// Its probability in the distribution (weight / total weight).
    pub probability: f64,
    /// Optimal plan cost V_τ(s).
    pub cost: u64,
    /// The plan, one `(action arg ...)` per step.
    pub plan: Vec<String>,
    /// States the planner expanded.
    pub expanded: u64,
    /// States the planner generated.
    pub generated: u64,
}

/// A labelled state.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct Record {
    /// Which record this is.
    pub id: RecordId,
    /// V_AP(s): the probability-weighted mean of the task costs.
    pub label: f64,
    /// Every task of the distribution, in distribution order.
    pub tasks: Vec<TaskLabel>,
    /// The state itself.
    pub state: State,
    /// Its scene graph (raw features, not embeddings).
    pub scene_graph: SceneGraph,
}

/// V_AP from per-task probabilities and costs.
pub fn anticipatory_label(tasks: &[TaskLabel]) -> f64 {
    tasks.iter().map(|t| t.probability * t.cost as f64).sum()
}

/// MCAP topic names, one per message type.
pub mod topics {
    /// The environment ([`crate::Environment`]), once per log before its states.
    pub const ENVIRONMENT: &str = "/environment";
    /// A state and its scene graph ([`super::SceneGraphMessage`]).
    pub const SCENE_GRAPH: &str = "/scene_graph";
    /// One task's plan from a state ([`super::PlanMessage`]).
    pub const PLAN: &str = "/plan";
    /// A state's label and per-task costs ([`super::LabelMessage`]).
    pub const LABEL: &str = "/label";
}

/// MCAP message: a state and its scene graph.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct SceneGraphMessage {
    /// Which record.
    pub id: RecordId,
    /// The state.
    pub state: State,
    /// Its scene graph.
    pub scene_graph: SceneGraph,
}

/// MCAP message: one task's plan from a state.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct PlanMessage {
    /// Which record.
    pub id: RecordId,
    /// The task.
    pub task_id: String,
    /// The plan's steps.
    pub actions: Vec<String>,
    /// Its cost.
    pub cost: u64,
}

/// Per-task costs and counters in a [`LabelMessage`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct TaskCost {
    /// The task.
    pub task_id: String,
    /// Its probability.
    pub probability: f64,
    /// Optimal cost.
    pub cost: u64,
    /// Expanded states.
    pub expanded: u64,
    /// Generated states.
    pub generated: u64,
}

/// MCAP message: a state's label.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct LabelMessage {
    /// Which record.
    pub id: RecordId,
    /// V_AP(s).
    pub label: f64,
    /// Every task's cost, in distribution order.
    pub tasks: Vec<TaskCost>,
}

/// A record's messages could not be joined back into it.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum JoinError {
    /// The messages are about different records.
    #[error("messages of different records: {0} and {1}")]
    Mismatch(String, String),
    /// A task's plan is missing or appears twice.
    #[error("record {0}: task {1} has {2} plan messages (expected 1)")]
    Plans(String, String, usize),
}

impl Record {
    /// Splits the record into its MCAP messages.
    pub fn to_messages(&self) -> (SceneGraphMessage, Vec<PlanMessage>, LabelMessage) {
        let graph = SceneGraphMessage {
            id: self.id.clone(),
            state: self.state.clone(),
            scene_graph: self.scene_graph.clone(),
        };
        let plans = self
            .tasks
            .iter()
            .map(|t| PlanMessage {
                id: self.id.clone(),
                task_id: t.task_id.clone(),
                actions: t.plan.clone(),
                cost: t.cost,
            })
            .collect();
        let label = LabelMessage {
            id: self.id.clone(),
            label: self.label,
            tasks: self
                .tasks
                .iter()
                .map(|t| TaskCost {
                    task_id: t.task_id.clone(),
                    probability: t.probability,
                    cost: t.cost,
                    expanded: t.expanded,
                    generated: t.generated,
                })
                .collect(),
        };
        (graph, plans, label)
    }

    /// Joins a record's MCAP messages back into it (the inverse of [`Record::to_messages`]).
    pub fn from_messages(
        graph: SceneGraphMessage,
        plans: Vec<PlanMessage>,
        label: LabelMessage,
    ) -> Result<Record, JoinError> {
        if graph.id != label.id {
            return Err(JoinError::Mismatch(
                graph.id.to_string(),
                label.id.to_string(),
            ));
        }
        if let Some(p) = plans.iter().find(|p| p.id != label.id) {
            return Err(JoinError::Mismatch(p.id.to_string(), label.id.to_string()));
        }
        let mut tasks = Vec::with_capacity(label.tasks.len());
        for t in label.tasks {
            let mut found: Vec<&PlanMessage> =
                plans.iter().filter(|p| p.task_id == t.task_id).collect();
            if found.len() != 1 {
                return Err(JoinError::Plans(
                    label.id.to_string(),
                    t.task_id,
                    found.len(),
                ));
            }
            let plan = found.pop().expect("one plan");
            tasks.push(TaskLabel {
                task_id: t.task_id,
                probability: t.probability,
                cost: t.cost,
                plan: plan.actions.clone(),
                expanded: t.expanded,
                generated: t.generated,
            });
        }
        if plans.len() != tasks.len() {
            let extra = plans
                .iter()
                .find(|p| !tasks.iter().any(|t| t.task_id == p.task_id))
                .map_or_else(String::new, |p| p.task_id.clone());
            return Err(JoinError::Plans(label.id.to_string(), extra, 1));
        }
        Ok(Record {
            id: label.id,
            label: label.label,
            tasks,
            state: graph.state,
            scene_graph: graph.scene_graph,
        })
    }
}

/// The Parquet columns of a record, in file order, with their Arrow types. Lists hold one
/// entry per task (`task_*`), per node (`node_*`) or per edge (`edge_*`), in record order.
pub const PARQUET_COLUMNS: &[(&str, &str)] = &[
    ("sweep_id", "utf8"),
    ("env_id", "utf8"),
    ("env_index", "uint32"),
    ("state_id", "uint32"),
    ("state_seed", "uint64"),
    ("label", "float64"),
    ("domain", "utf8"),
    ("task_ids", "list<utf8>"),
    ("task_probabilities", "list<float64>"),
    ("task_costs", "list<uint64>"),
    ("task_expanded", "list<uint64>"),
    ("task_generated", "list<uint64>"),
    ("task_plans", "list<utf8> (steps joined by newlines)"),
    ("attribute_names", "list<utf8>"),
    ("node_kinds", "list<utf8>"),
    ("node_entity_ids", "list<utf8>"),
    ("node_names", "list<utf8>"),
    ("node_x", "list<float64>"),
    ("node_y", "list<float64>"),
    ("node_attributes", "list<uint32>"),
    ("edge_sources", "list<uint32>"),
    ("edge_targets", "list<uint32>"),
    ("edge_distances", "list<float64>"),
    ("state_json", "utf8 (the State as JSON)"),
];

#[cfg(test)]
mod tests {
    use super::*;
    use crate::environment::Domain;
    use crate::state::RobotLocation;

    fn record() -> Record {
        let id = RecordId {
            sweep_id: "s".into(),
            env_id: "e".into(),
            env_index: 1,
            state_id: 2,
            state_seed: 3,
        };
        let tasks = vec![
            TaskLabel {
                task_id: "a".into(),
                probability: 0.75,
                cost: 4,
                plan: vec!["(x)".into()],
                expanded: 1,
                generated: 2,
            },
            TaskLabel {
                task_id: "b".into(),
                probability: 0.25,
                cost: 8,
                plan: vec![],
                expanded: 0,
                generated: 0,
            },
        ];
        Record {
            id,
            label: anticipatory_label(&tasks),
            tasks,
            state: State {
                schema_version: crate::SCHEMA_VERSION,
                env_id: "e".into(),
                objects: vec![],
                robot: RobotLocation::Start,
                holding: None,
            },
            scene_graph: SceneGraph {
                schema_version: crate::SCHEMA_VERSION,
                domain: Domain::Restaurant,
                attribute_names: vec![],
                nodes: vec![],
                edges: vec![],
            },
        }
    }

    #[test]
    fn label_is_the_weighted_mean() {
        assert_eq!(record().label, 0.75 * 4.0 + 0.25 * 8.0);
    }

    #[test]
    fn messages_join_back_into_the_record() {
        let r = record();
        let (g, p, l) = r.to_messages();
        assert_eq!(Record::from_messages(g, p, l).unwrap(), r);
    }

    #[test]
    fn a_missing_plan_is_an_error() {
        let r = record();
        let (g, mut p, l) = r.to_messages();
        p.pop();
        assert!(matches!(
            Record::from_messages(g, p, l),
            Err(JoinError::Plans(_, t, 0)) if t == "b"
        ));
    }
}
