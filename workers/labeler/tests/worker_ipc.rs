//! The real `foresight-worker` process answers labelling and evaluation jobs over iceoryx2,
//! rejects garbage, and exits when its parent does.
use foresight_labeler::ipc::{self, Reply};
use foresight_labeler::{EnvSpec, Job, PlannerSettings, StatePolicy, StateSpec};
use foresight_schema::Domain;
use iceoryx2::prelude::PortFactory as _;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// A small evaluation job: myopic planning of 3 tasks in a generated restaurant.
fn myopic_evaluation_job() -> foresight_anticipate::evaluate::EnvironmentJob {
    let env = foresight_world::restaurant::generate(
        5,
        foresight_world::restaurant::RestaurantSettings::default(),
        foresight_world::restaurant::LayoutSource::Procedural,
    )
    .unwrap();
    foresight_anticipate::evaluate::EnvironmentJob {
        index: 0,
        env,
        state_seed: 1,
        tasks_seed: 2,
        seq_len: 3,
        approaches: vec![foresight_anticipate::evaluate::Approach::Myopic],
        settings: Default::default(),
        timeout_s: 10.0,
        lazy: false,
        balanced_ff: false,
        relaxation_ignores: Vec::new(),
        closed_form: false,
        model: None,
    }
}

/// A job with a setting this build does not know is refused when decoded (the worker then
/// replies `Rejected` with serde's message), so that a stale worker binary cannot drop a
/// setting and evaluate something else.
#[test]
fn an_evaluation_job_with_an_unknown_setting_is_refused() {
    let request = ipc::Request::Evaluate(Box::new(myopic_evaluation_job()));
    let mut json = serde_json::to_value(request).unwrap();
    let back: ipc::Request = serde_json::from_value(json.clone()).unwrap();
    assert!(matches!(back, ipc::Request::Evaluate(_)));
    let settings = json
        .pointer_mut("/Evaluate/settings")
        .and_then(|s| s.as_object_mut())
        .expect("the job's settings");
    settings.insert("a_later_knob".into(), serde_json::json!(1));
    let e = serde_json::from_value::<ipc::Request>(json).unwrap_err();
    assert!(e.to_string().contains("a_later_knob"), "{e}");
}

fn wait_reply(pending: &ipc::PendingJob) -> Reply {
    let deadline = Instant::now() + Duration::from_secs(120);
    loop {
        if let Some(r) = ipc::poll_reply(pending).unwrap() {
            return r;
        }
        assert!(Instant::now() < deadline, "no reply");
        std::thread::sleep(Duration::from_millis(2));
    }
}

#[test]
fn a_worker_process_labels_a_job_sent_over_shared_memory() {
    let node = ipc::node().unwrap();
    let name = ipc::service_name(&format!("test-{}", std::process::id()), 0, 0);
    let service = ipc::open_service(&node, &name).unwrap();
    let client = ipc::client(&service).unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_foresight-worker"))
        .args(["--service", &name])
        .stdin(Stdio::null())
        .spawn()
        .unwrap();
    let deadline = Instant::now() + Duration::from_secs(30);
    while service.dynamic_config().number_of_servers() == 0 {
        assert!(Instant::now() < deadline, "worker did not attach");
        std::thread::sleep(Duration::from_millis(5));
    }
    let job = Job {
        index: 3,
        sweep_id: "ipc".into(),
        env_index: 0,
        domain: Domain::Restaurant,
        env: EnvSpec::Restaurant {
            seed: 5,
            serving_tables: 3,
            copies: 1,
            extra_categories: 0,
            layouts: None,
        },
        states: vec![StateSpec {
            state_id: 0,
            seed: 9,
        }],
        policy: StatePolicy::Random,
        sequence_tasks: 0,
        consume_served: false,
        prepare: None,
        planner: PlannerSettings::default(),
    };
    let pending = ipc::send_request(&client, &ipc::Request::Label(Box::new(job.clone()))).unwrap();
    let Reply::Done(result) = wait_reply(&pending) else {
        panic!("job rejected")
    };
    drop(pending);
    assert_eq!(result.index, 3);
    assert_eq!(result.records.len(), 1);
    assert!(result.failures.is_empty());
    let local = foresight_labeler::Labeler::new().run(&job);
    assert_eq!(
        result.records, local.records,
        "the worker labels as the library does"
    );

    // An evaluation job: the same executions as the library computes in this process.
    let eval = myopic_evaluation_job();
    let pending =
        ipc::send_request(&client, &ipc::Request::Evaluate(Box::new(eval.clone()))).unwrap();
    let Reply::Evaluated(Ok(executions)) = wait_reply(&pending) else {
        panic!("not evaluated")
    };
    drop(pending);
    assert_eq!(executions.len(), 3);
    let local = foresight_anticipate::evaluate::run_environment(&eval, None, || {}).unwrap();
    let costs = |x: &[foresight_anticipate::evaluate::Execution]| {
        x.iter()
            .map(|e| (e.task_id.clone(), e.cost))
            .collect::<Vec<_>>()
    };
    assert_eq!(
        costs(&executions),
        costs(&local),
        "the worker evaluates as the library does"
    );

    // Not a job: rejected, and the worker stays up for the next request.
    let request = client.loan_slice_uninit(5).unwrap();
    let pending = request.write_from_slice(b"hello").send().unwrap();
    assert!(matches!(wait_reply(&pending), Reply::Rejected(_)));
    assert!(child.try_wait().unwrap().is_none());
    child.kill().unwrap();
    child.wait().unwrap();
}
