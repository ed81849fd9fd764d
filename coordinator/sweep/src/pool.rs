//! Planner worker processes: spawning `foresight-worker`, one iceoryx2 job service each,
//! noticing deaths (the child's exit status, so SIGKILL is seen at once) and restarting.
use foresight_labeler::ipc::{self, Ipc, JobClient, JobService, PendingJob, Reply, Request};
use iceoryx2::node::Node;
use iceoryx2::prelude::PortFactory as _;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// How long a new worker may take to attach to its service.
pub const START_TIMEOUT: Duration = Duration::from_secs(60);
/// Consecutive failed starts of one slot before the sweep gives up.
pub const MAX_FAILED_STARTS: u32 = 5;

/// A pool problem that stops the sweep.
#[derive(Debug, thiserror::Error)]
pub enum PoolError {
    /// The worker executable could not be started.
    #[error("cannot start worker {exe}: {source}")]
    Spawn {
        /// The executable.
        exe: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// Workers keep dying before they attach.
    #[error(
        "worker slot {slot} failed to start {MAX_FAILED_STARTS} times in a row (last: {last})"
    )]
    NoStart {
        /// The slot.
        slot: usize,
        /// The last failure.
        last: String,
    },
    /// The IPC layer failed.
    #[error(transparent)]
    Ipc(#[from] ipc::IpcError),
}

enum SlotState {
    Starting(Instant),
    Idle,
    Busy {
        position: usize,
        pending: PendingJob,
    },
}

struct Slot {
    generation: u32,
    child: Child,
    service: JobService,
    client: JobClient,
    state: SlotState,
    failed_starts: u32,
    failed_sends: u32,
}

/// What happened to a slot during one poll.
pub enum Event {
    /// A job's reply arrived.
    Reply {
        /// The job's position.
        position: usize,
        /// The reply.
        reply: Reply,
    },
    /// The worker died; its job (if any) must be redone.
    Died {
        /// The job it held.
        position: Option<usize>,
        /// How it ended.
        status: String,
    },
}

/// The worker processes of one coordinator run.
pub struct Pool {
    node: Node<Ipc>,
    run_id: String,
    exe: PathBuf,
    slots: Vec<Slot>,
    /// Workers restarted after dying.
    pub restarts: u32,
}

impl Pool {
    /// Starts `n` workers of `exe`.
    pub fn start(exe: &Path, n: usize) -> Result<Self, PoolError> {
        let nanos = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.subsec_nanos());
        let mut pool = Pool {
            node: ipc::node()?,
            run_id: format!("{}-{nanos}", std::process::id()),
            exe: exe.to_owned(),
            slots: Vec::new(),
            restarts: 0,
        };
        for i in 0..n {
            let slot = pool.spawn(i, 0)?;
            pool.slots.push(slot);
        }
        Ok(pool)
    }

    fn spawn(&self, index: usize, generation: u32) -> Result<Slot, PoolError> {
        let name = ipc::service_name(&self.run_id, index, generation);
        let service = ipc::open_service(&self.node, &name)?;
        let client = ipc::client(&service)?;
        let child = Command::new(&self.exe)
            .arg("--service")
            .arg(&name)
            .stdin(Stdio::null())
            .spawn()
            .map_err(|source| PoolError::Spawn {
                exe: self.exe.clone(),
                source,
            })?;
        Ok(Slot {
            generation,
            child,
            service,
            client,
            state: SlotState::Starting(Instant::now()),
            failed_starts: 0,
            failed_sends: 0,
        })
    }

    /// Number of slots.
    pub fn len(&self) -> usize {
        self.slots.len()
    }

    /// Whether there are no slots.
    pub fn is_empty(&self) -> bool {
        self.slots.is_empty()
    }

    /// Whether slot `i` can take a job now.
    pub fn is_idle(&self, i: usize) -> bool {
        matches!(self.slots[i].state, SlotState::Idle)
    }

    /// Sends the job at `position` to idle slot `i`; `false` when the request reached no
    /// server (the worker is counted in the service before its connection to this client is
    /// up, and such a request is dropped): the slot stays idle and the job should be retried.
    /// A send that fails outright (the worker went away mid-send) kills the worker, so the
    /// next poll restarts it; after [`MAX_FAILED_STARTS`] such failures in a row the sweep stops.
    pub fn send(
        &mut self,
        i: usize,
        position: usize,
        request: &Request,
    ) -> Result<bool, PoolError> {
        let slot = &mut self.slots[i];
        let pending = match ipc::send_request(&slot.client, request) {
            Ok(p) => p,
            Err(e) => {
                slot.failed_sends += 1;
                if slot.failed_sends >= MAX_FAILED_STARTS {
                    return Err(e.into());
                }
                tracing::warn!("sending job {position} to worker {i} failed ({e}); restarting it");
                let _ = slot.child.kill();
                return Ok(false);
            }
        };
        if pending.number_of_server_connections() == 0 {
            return Ok(false);
        }
        slot.failed_sends = 0;
        slot.state = SlotState::Busy { position, pending };
        Ok(true)
    }

    /// Checks slot `i` once: starts finishing, replies arriving, deaths (then restarts it).
    pub fn poll(&mut self, i: usize) -> Result<Option<Event>, PoolError> {
        if let Some(status) = self.slots[i].child.try_wait().ok().flatten() {
            let held = match &self.slots[i].state {
                SlotState::Busy { position, .. } => Some(*position),
                _ => None,
            };
            let was_starting = matches!(self.slots[i].state, SlotState::Starting(_));
            let failed = self.slots[i].failed_starts + u32::from(was_starting);
            if failed >= MAX_FAILED_STARTS {
                return Err(PoolError::NoStart {
                    slot: i,
                    last: status.to_string(),
                });
            }
            let generation = self.slots[i].generation + 1;
            let failed_sends = self.slots[i].failed_sends;
            let mut slot = self.spawn(i, generation)?;
            slot.failed_starts = failed;
            slot.failed_sends = failed_sends;
            self.slots[i] = slot;
            self.restarts += 1;
            return Ok(Some(Event::Died {
                position: held,
                status: status.to_string(),
            }));
        }
        let slot = &mut self.slots[i];
        match &slot.state {
            SlotState::Starting(since) => {
                if slot.service.dynamic_config().number_of_servers() > 0 {
                    slot.state = SlotState::Idle;
                    slot.failed_starts = 0;
                } else if since.elapsed() > START_TIMEOUT {
                    // Treat as dead: kill it; the next poll counts the failed start and
                    // restarts it.
                    let _ = slot.child.kill();
                }
                Ok(None)
            }
            SlotState::Idle => Ok(None),
            SlotState::Busy { position, pending } => match ipc::poll_reply(pending)? {
                Some(reply) => {
                    let position = *position;
                    slot.state = SlotState::Idle;
                    Ok(Some(Event::Reply { position, reply }))
                }
                None => Ok(None),
            },
        }
    }
}

impl Drop for Pool {
    fn drop(&mut self) {
        for s in &mut self.slots {
            let _ = s.child.kill();
            let _ = s.child.wait();
        }
    }
}

/// How a dispatched job ended.
pub enum JobEnd {
    /// Its worker replied.
    Reply(Reply),
    /// Its worker died on it `attempts` times (the last `status`): given up.
    GaveUp {
        /// Deaths on this job.
        attempts: u32,
        /// How the last worker ended.
        status: String,
    },
}

/// Sends queued jobs to idle workers in order and collects how they end; a job whose worker
/// died goes back to the front of the queue until it has cost `max_attempts` workers. Shared
/// by the sweep (labelling jobs) and the evaluation (environment jobs).
pub struct Dispatcher {
    queue: std::collections::VecDeque<usize>,
    attempts: std::collections::HashMap<usize, u32>,
    max_attempts: u32,
}

impl Dispatcher {
    /// A dispatcher for the jobs at `positions`, in that order.
    pub fn new(positions: impl IntoIterator<Item = usize>, max_attempts: u32) -> Self {
        Self {
            queue: positions.into_iter().collect(),
            attempts: std::collections::HashMap::new(),
            max_attempts,
        }
    }

    /// One pass over the workers: each finished job is handed to `ended(position, end)`, and
    /// each idle worker gets the next queued job (`request(position)` builds it). Returns
    /// whether anything happened (a caller with nothing to do then sleeps briefly).
    pub fn round(
        &mut self,
        pool: &mut Pool,
        request: impl Fn(usize) -> Request,
        mut ended: impl FnMut(usize, JobEnd),
    ) -> Result<bool, PoolError> {
        let mut busy = false;
        for i in 0..pool.len() {
            match pool.poll(i)? {
                Some(Event::Reply { position, reply }) => {
                    busy = true;
                    ended(position, JobEnd::Reply(reply));
                }
                Some(Event::Died {
                    position: Some(p),
                    status,
                }) => {
                    busy = true;
                    let n = self.attempts.entry(p).or_insert(0);
                    *n += 1;
                    tracing::warn!(
                        "worker {i} died ({status}) during job {p}; restarted (attempt {n} of {})",
                        self.max_attempts
                    );
                    if *n >= self.max_attempts {
                        ended(
                            p,
                            JobEnd::GaveUp {
                                attempts: *n,
                                status,
                            },
                        );
                    } else {
                        self.queue.push_front(p);
                    }
                }
                Some(Event::Died {
                    position: None,
                    status,
                }) => {
                    busy = true;
                    tracing::warn!("worker {i} died ({status}) while idle; restarted");
                }
                None => {}
            }
            if pool.is_idle(i) {
                if let Some(p) = self.queue.pop_front() {
                    if pool.send(i, p, &request(p))? {
                        busy = true;
                    } else {
                        self.queue.push_front(p);
                    }
                }
            }
        }
        Ok(busy)
    }
}
