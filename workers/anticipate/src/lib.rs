//! Planning approaches for a robot that receives tasks one at a time.
//!
//! [`planning::Planning`] grounds an environment once and plans tasks or arbitrary goals,
//! returning each plan's end state. [`estimate::CostEstimator`] scores states by V̂_AP:
//! [`estimate::Learned`] (the trained GNN, native) or [`estimate::Oracle`] (exact: every
//! task planned). [`anticipatory::plan`] is the paper's Algorithm 1 (myopic plan, focused
//! sampling of augmented tasks near the robot's path, batched filtering, plan cost + V̂ of
//! the end state); [`prepare::prepare`] is preparation by simulated annealing on V̂_AP.
#![deny(missing_docs)]

pub mod anticipatory;
pub mod estimate;
pub mod evaluate;
pub mod placements;
pub mod planning;
pub mod prepare;

pub use anticipatory::{AnticipatorySettings, Decision};
pub use estimate::{CostEstimator, Learned, Oracle};
pub use placements::Placements;
pub use planning::{Plan, PlanError, Planning};
pub use prepare::{Preparation, PrepareSettings};
