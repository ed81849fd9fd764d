//! The 3D-scene-graph of a state: the estimator's input, as raw (un-embedded) features.
use crate::environment::Domain;
use serde::{Deserialize, Serialize};

/// What a scene-graph node stands for; its one-hot encoding is a node feature.
#[derive(
    Debug,
    Clone,
    Copy,
    PartialEq,
    Eq,
    Hash,
    PartialOrd,
    Ord,
    Serialize,
    Deserialize,
    schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum NodeKind {
    /// The whole home or restaurant.
    Building,
    /// A room.
    Room,
    /// A static receptacle.
    Container,
    /// A movable object.
    Object,
    /// The robot.
    Robot,
}

impl NodeKind {
    /// All kinds in one-hot order.
    pub const ALL: [NodeKind; 5] = [
        NodeKind::Building,
        NodeKind::Room,
        NodeKind::Container,
        NodeKind::Object,
        NodeKind::Robot,
    ];

    /// Position of this kind in the one-hot encoding.
    pub fn one_hot_index(self) -> usize {
        self as usize
    }
}

/// One node with its raw features.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Node {
    /// What it stands for.
    pub kind: NodeKind,
    /// The entity's id in the environment (`building`, `robot`, room/container/object ids).
    pub entity_id: String,
    /// Generic name to embed, lowercase words, e.g. `coffee machine`, `alarm clock`.
    pub name: String,
    /// Position in grid units (cells) on the floor plane: rooms at their centroid, containers
    /// at their access pose, objects at their container's (or the robot's) position.
    pub position: [f64; 2],
    /// Attribute bits, bit `i` meaning [`SceneGraph::attribute_names`]`[i]`.
    pub attributes: u32,
}

/// A directed edge; every relation is stored in both directions.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Edge {
    /// Index of the source node.
    pub source: u32,
    /// Index of the target node.
    pub target: u32,
    /// 1 − euclidean distance between the endpoints (grid units) / 600.
    pub distance: f64,
}

/// Nodes and edges of one state, plus the meaning of the attribute bits.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct SceneGraph {
    /// File format version; see [`crate::SCHEMA_VERSION`].
    pub schema_version: u32,
    /// Home or restaurant (selects the attribute layout).
    pub domain: Domain,
    /// Meaning of each attribute bit, in bit order.
    pub attribute_names: Vec<String>,
    /// Nodes: building first, then rooms, containers, objects, robot.
    pub nodes: Vec<Node>,
    /// Edges, both directions of each relation.
    pub edges: Vec<Edge>,
}

/// Edge attribute for two positions in grid units: 1 − distance / 600, as the authors use.
pub fn edge_distance_attribute(a: [f64; 2], b: [f64; 2]) -> f64 {
    let d = ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt();
    1.0 - d / 600.0
}
