//! The coordinator of `foresight sweep`.
//!
//! [`config`] parses sweep configurations and expands them into jobs (deterministically, so
//! every partition and every worker count sees the same jobs); [`pool`] runs the
//! `foresight-worker` processes and talks to them over iceoryx2; [`writer`] writes results in
//! job order into Parquet shards and MCAP logs with a manifest kept current after each shard;
//! [`run`] ties them together, including `--resume`; [`replay`] reads logs back.
#![deny(missing_docs)]

pub mod config;
pub mod pool;
pub mod replay;
pub mod run;
pub mod writer;

pub use config::SweepConfig;
pub use run::{run_sweep, SweepError, SweepOptions, SweepReport};
