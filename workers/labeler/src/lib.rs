//! Labelling states: what a planner worker does.
//!
//! A [`job::Job`] names one environment (generated from a seed, or a file, or a ProcTHOR
//! house) and a batch of states (ids and seeds); [`label::Labeler`] loads or generates the
//! environment, grounds its planning task once, samples each state, plans every task of the
//! distribution from it and returns [`foresight_schema::Record`]s. [`ipc`] carries jobs and
//! results between the coordinator and `foresight-worker` processes over iceoryx2.
#![deny(missing_docs)]

pub mod ipc;
pub mod job;
pub mod label;

pub use job::{
    EnvSpec, Job, JobFailure, JobResult, PlannerSettings, PrepareSpec, StatePolicy, StateSpec,
};
pub use label::Labeler;
