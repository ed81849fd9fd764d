//! Jobs and results over iceoryx2 shared memory.
//!
//! Each worker process gets its own request-response service (`foresight/{run}/worker/{i}/{n}`,
//! `n` counting restarts) because a request goes to every server of a service. Payloads are
//! byte slices (JSON) that grow by powers of two, so results of any size fit. The node uses a
//! configuration built here (no config file to find, so no warning) with signal handling off:
//! SIGTERM and SIGINT keep their default meaning for both coordinator and workers.
use crate::job::{Job, JobResult};
use crate::label::Labeler;
use foresight_anticipate::evaluate::{run_environment, EnvironmentJob, Execution};
use iceoryx2::config::Config;
use iceoryx2::node::Node;
use iceoryx2::port::client::Client;
use iceoryx2::port::server::Server;
use iceoryx2::prelude::*;
use iceoryx2::service::port_factory::request_response::PortFactory;
use serde::{Deserialize, Serialize};
use std::time::Duration;

/// The iceoryx2 service flavour: inter-process, shared memory.
pub type Ipc = ipc::Service;
/// A job service: JSON bytes both ways.
pub type JobService = PortFactory<Ipc, [u8], (), [u8], ()>;
/// The coordinator's end of a job service.
pub type JobClient = Client<Ipc, [u8], (), [u8], ()>;
/// A job sent and not yet answered.
pub type PendingJob = iceoryx2::pending_response::PendingResponse<Ipc, [u8], (), [u8], ()>;
/// The worker's end of a job service.
pub type JobServer = Server<Ipc, [u8], (), [u8], ()>;

/// How long an idle worker sleeps between polls: jobs take seconds, so this costs nothing.
pub const IDLE_POLL: Duration = Duration::from_micros(500);

/// Something in the IPC layer failed.
#[derive(Debug, thiserror::Error)]
pub enum IpcError {
    /// An iceoryx2 call failed.
    #[error("iceoryx2: {0}")]
    Iceoryx(String),
    /// A message did not decode.
    #[error("bad message: {0}")]
    Decode(String),
}

fn ice(e: impl std::fmt::Debug) -> IpcError {
    IpcError::Iceoryx(format!("{e:?}"))
}

/// What a worker is asked to do.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub enum Request {
    /// Label a sweep job's states.
    Label(Box<Job>),
    /// Run an evaluation's approaches in one environment.
    Evaluate(Box<EnvironmentJob>),
}

/// A worker's answer.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub enum Reply {
    /// The labelling job ran (it may still hold failures).
    Done(Box<JobResult>),
    /// The evaluation job ran: its executions, or why it failed.
    Evaluated(Result<Vec<Execution>, String>),
    /// The request was not one this worker understands.
    Rejected(String),
}

/// The worker's state between requests: the labeller keeps the last environment grounded,
/// and the last model loaded stays loaded (an evaluation sends one model to every job).
#[derive(Default)]
struct WorkerState {
    labeler: Labeler,
    model: Option<(std::path::PathBuf, foresight_gnn::Estimator)>,
}

impl WorkerState {
    fn handle(&mut self, request: Request) -> Reply {
        match request {
            Request::Label(job) => {
                tracing::debug!(job = job.index, "labelling job received");
                Reply::Done(Box::new(self.labeler.run(&job)))
            }
            Request::Evaluate(job) => {
                tracing::debug!(env = job.index, "evaluation job received");
                let model = match &job.model {
                    None => None,
                    Some(dir) => {
                        if self.model.as_ref().is_none_or(|(d, _)| d != dir) {
                            match foresight_gnn::Estimator::load(dir) {
                                Ok(m) => self.model = Some((dir.clone(), m)),
                                Err(e) => return Reply::Evaluated(Err(e.to_string())),
                            }
                        }
                        self.model.as_ref().map(|(_, m)| m)
                    }
                };
                Reply::Evaluated(run_environment(&job, model, || {}))
            }
        }
    }
}

/// The service name of worker slot `slot`, restart `generation`, in coordinator run `run`.
pub fn service_name(run: &str, slot: usize, generation: u32) -> String {
    format!("foresight/{run}/worker/{slot}/{generation}")
}

/// A node with foresight's iceoryx2 configuration.
pub fn node() -> Result<Node<Ipc>, IpcError> {
    let mut config = Config::default();
    config.global.prefix = "foresight_".try_into().map_err(ice)?;
    NodeBuilder::new()
        .config(&config)
        .signal_handling_mode(SignalHandlingMode::Disabled)
        .create::<Ipc>()
        .map_err(ice)
}

/// Opens (or creates) a job service: one server, one client, one request in flight.
pub fn open_service(node: &Node<Ipc>, name: &str) -> Result<JobService, IpcError> {
    let name: ServiceName = name.try_into().map_err(ice)?;
    node.service_builder(&name)
        .request_response::<[u8], [u8]>()
        .max_servers(1)
        .max_clients(1)
        .max_nodes(2)
        .max_active_requests_per_client(1)
        .open_or_create()
        .map_err(ice)
}

/// The coordinator's client of a service.
pub fn client(service: &JobService) -> Result<JobClient, IpcError> {
    service
        .client_builder()
        .initial_max_slice_len(4096)
        .allocation_strategy(AllocationStrategy::PowerOfTwo)
        .create()
        .map_err(ice)
}

/// Sends `request` on `client`; poll the returned pending response for the [`Reply`].
pub fn send_request(client: &JobClient, request: &Request) -> Result<PendingJob, IpcError> {
    let bytes = serde_json::to_vec(request).map_err(|e| IpcError::Decode(e.to_string()))?;
    let request = client.loan_slice_uninit(bytes.len()).map_err(ice)?;
    request.write_from_slice(&bytes).send().map_err(ice)
}

/// Polls a pending response once: `Some(reply)` when it has arrived.
pub fn poll_reply(pending: &PendingJob) -> Result<Option<Reply>, IpcError> {
    match pending.receive().map_err(ice)? {
        Some(response) => serde_json::from_slice(response.payload())
            .map(Some)
            .map_err(|e| IpcError::Decode(e.to_string())),
        None => Ok(None),
    }
}

/// The worker's loop: serve jobs on `service_name` until the parent process (the coordinator)
/// goes away.
pub fn serve(service_name: &str) -> Result<(), IpcError> {
    let parent = std::os::unix::process::parent_id();
    let node = node()?;
    let service = open_service(&node, service_name)?;
    let server: JobServer = service
        .server_builder()
        .initial_max_slice_len(64 * 1024)
        .allocation_strategy(AllocationStrategy::PowerOfTwo)
        .create()
        .map_err(ice)?;
    let mut state = WorkerState::default();
    loop {
        match server.receive().map_err(ice)? {
            Some(request) => {
                let reply = match serde_json::from_slice::<Request>(request.payload()) {
                    Ok(r) => state.handle(r),
                    Err(e) => Reply::Rejected(e.to_string()),
                };
                let bytes =
                    serde_json::to_vec(&reply).map_err(|e| IpcError::Decode(e.to_string()))?;
                let response = request.loan_slice_uninit(bytes.len()).map_err(ice)?;
                response.write_from_slice(&bytes).send().map_err(ice)?;
            }
            None => {
                if std::os::unix::process::parent_id() != parent {
                    tracing::info!("coordinator gone; worker exits");
                    return Ok(());
                }
                std::thread::sleep(IDLE_POLL);
            }
        }
    }
}
