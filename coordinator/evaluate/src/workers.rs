//! Evaluation jobs on the pipeline's planner worker processes (the sweep's iceoryx2 pool):
//! one environment per job, sent to idle workers in order, a job whose worker died sent again
//! (up to the sweep's attempt limit), results returned in job order.
use crate::EvalError;
use foresight_anticipate::evaluate::{EnvironmentJob, Execution};
use foresight_labeler::ipc::{Reply, Request};
use foresight_sweep::pool::{Event, Pool};
use foresight_sweep::run::MAX_JOB_ATTEMPTS;
use std::collections::VecDeque;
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
    let mut queue: VecDeque<usize> = (0..jobs.len()).collect();
    let mut attempts = vec![0u32; jobs.len()];
    let mut remaining = jobs.len();
    let workers_failed = |e: foresight_sweep::pool::PoolError| EvalError::Workers(e.to_string());
    while remaining > 0 {
        let mut busy = false;
        for i in 0..pool.len() {
            match pool.poll(i).map_err(workers_failed)? {
                Some(Event::Reply { position, reply }) => {
                    busy = true;
                    results[position] = Some(match reply {
                        Reply::Evaluated(r) => r,
                        Reply::Rejected(reason) => {
                            Err(format!("worker rejected the job: {reason}"))
                        }
                        Reply::Done(_) => {
                            Err("worker answered an evaluation job with labels".into())
                        }
                    });
                    remaining -= 1;
                    on_done(position);
                }
                Some(Event::Died { position, status }) => {
                    busy = true;
                    if let Some(p) = position {
                        attempts[p] += 1;
                        tracing::warn!(
                            "worker {i} died ({status}) during environment {p}; restarted (attempt {} of {MAX_JOB_ATTEMPTS})",
                            attempts[p]
                        );
                        if attempts[p] >= MAX_JOB_ATTEMPTS {
                            results[p] = Some(Err(format!(
                                "its worker died {} times ({status})",
                                attempts[p]
                            )));
                            remaining -= 1;
                            on_done(p);
                        } else {
                            queue.push_front(p);
                        }
                    }
                }
                None => {}
            }
            if pool.is_idle(i) {
                if let Some(p) = queue.pop_front() {
                    if pool.send(i, p, &requests[p]).map_err(workers_failed)? {
                        busy = true;
                    } else {
                        queue.push_front(p);
                    }
                }
            }
        }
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
