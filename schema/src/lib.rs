//! The data types every foresight crate agrees on.
//!
//! An [`Environment`] is the static world (rooms, doors, containers, movable objects, the
//! robot's start pose, the occupancy-grid parameters and the all-pairs move-cost matrix) plus
//! the [`TaskDistribution`] it is evaluated under. A [`State`] is the dynamic part: where each
//! object is, which objects are dirty or filled, where the robot stands and what it holds. A
//! [`SceneGraph`] is the estimator's view of a state. Every file format carries a
//! `schema_version`; readers reject versions they do not know with a clear [`SchemaError`].
#![deny(missing_docs)]

pub mod environment;
pub mod geometry;
pub mod io;
pub mod record;
pub mod scene_graph;
pub mod state;
pub mod task;

pub use environment::{
    Container, ContainerAttributes, Domain, Door, Environment, EnvironmentSource, GridSpec,
    Location, MovableObject, MoveCosts, ObjectAttributes, Room,
};
pub use geometry::Point2;
pub use io::{read_json_file, write_json_file_atomic, SchemaError};
pub use record::{
    anticipatory_label, LabelMessage, PlanMessage, Record, RecordId, SceneGraphMessage, TaskCost,
    TaskLabel,
};
pub use scene_graph::{Edge, Node, NodeKind, SceneGraph};
pub use state::{Contents, ObjectLocation, ObjectState, RobotLocation, State};
pub use task::{Atom, Goal, Task, TaskDistribution, TaskType, WeightedTask};

/// The version written into every file this build produces, and the only one it reads.
pub const SCHEMA_VERSION: u32 = 1;
