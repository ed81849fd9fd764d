//! Evaluation jobs on the pipeline's planner worker processes (the sweep's iceoryx2 pool and
//! its [`Dispatcher`]): one environment per job, sent to idle workers in order, a job whose
//! worker died sent again (up to the sweep's attempt limit), results returned in job order.
use crate::EvalError;
use foresight_anticipate::evaluate::{EnvironmentJob, Execution};
use foresight_labeler::ipc::{Reply, Request};
use foresight_sweep::pool::{Dispatcher, JobEnd, Pool};
use foresight_sweep::run::MAX_JOB_ATTEMPTS;
use std::path::Path;
use std::time::Duration;

/// Runs `jobs` on `workers` processes of `exe`; `on_done(position)` is called as each job's
/// result arrives. A job fails (its error says why) when its worker dies
/// [`MAX_JOB_ATTEMPTS`] times on it or rejects it; the pool failing stops the run.
pub fn run_jobs(
    exe: &Path,
    workers: usize,
    jobs: &[EnvironmentJob],
    mut on_done: impl FnMut(usize),
) -> Result<Vec<Result<Vec<Execution>, String>>, EvalError> {
    let mut results: Vec<Option<Result<Vec<Execution>, String>>> = vec![None; jobs.len()];
    if jobs.is_empty() {
        return Ok(Vec::new());
    }
    let requests: Vec<Request> = jobs
        .iter()
        .map(|j| Request::Evaluate(Box::new(j.clone())))
        .collect();
    let mut pool = Pool::start(exe, workers.clamp(1, jobs.len()))
        .map_err(|e| EvalError::Workers(e.to_string()))?;
    let mut dispatcher = Dispatcher::new(0..jobs.len(), MAX_JOB_ATTEMPTS);
    let mut remaining = jobs.len();
    while remaining > 0 {
        let busy = dispatcher
            .round(
                &mut pool,
                |p| requests[p].clone(),
                |position, end| {
                    results[position] = Some(match end {
                        JobEnd::Reply(Reply::Evaluated(r)) => r,
                        JobEnd::Reply(Reply::Rejected(reason)) => {
                            Err(format!("worker rejected the job: {reason}"))
                        }
                        JobEnd::Reply(Reply::Done(_)) => {
                            Err("worker answered an evaluation job with labels".into())
                        }
                        JobEnd::GaveUp { attempts, status } => {
                            Err(format!("its worker died {attempts} times ({status})"))
                        }
                    });
                    remaining -= 1;
                    on_done(position);
                },
            )
            .map_err(|e| EvalError::Workers(e.to_string()))?;
        if !busy {
            // Jobs take seconds to minutes: polling every millisecond costs nothing.
            std::thread::sleep(Duration::from_millis(1));
        }
    }
    Ok(results
        .into_iter()
        .map(|r| r.expect("every job answered"))
        .collect())
}
