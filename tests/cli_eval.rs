//! `foresight eval` through the real binary: the outputs (Parquet read back with pyarrow,
//! summary.json's contract, summary.md, the plot), the same executions for any worker count
//! and when a worker process is killed mid-run, and clear errors for bad flags and missing
//! models.
mod common;
use common::{foresight, kill9, workers_of};
use std::path::Path;
use std::time::{Duration, Instant};

fn eval_args(out: &Path, workers: &str) -> Vec<String> {
    [
        "eval",
        "--domain",
        "restaurant",
        "--envs",
        "2",
        "--seq-len",
        "2",
        "--approaches",
        "myopic,oracle-anticipatory",
        "--samples",
        "4",
        "--workers",
        workers,
        "--out",
        out.to_str().unwrap(),
    ]
    .map(String::from)
    .to_vec()
}

fn eval(out: &Path, workers: &str) -> std::process::Output {
    foresight(eval_args(out, workers))
}

/// Runs the evaluation with `workers` worker processes and SIGKILLs one of them as soon as
/// they are up; returns the output and whether a worker was killed.
fn eval_killing_a_worker(out: &Path, workers: &str) -> (std::process::Output, bool) {
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_foresight"))
        .args(eval_args(out, workers))
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let deadline = Instant::now() + Duration::from_secs(300);
    let mut killed = false;
    while !killed && child.try_wait().unwrap().is_none() && Instant::now() < deadline {
        if let Some(&pid) = workers_of(child.id()).first() {
            std::thread::sleep(Duration::from_millis(200));
            kill9(pid);
            killed = true;
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    (child.wait_with_output().unwrap(), killed)
}

/// (approach, env, index, task, cost, prep cost, prep complete) rows of an executions file,
/// via pyarrow.
fn rows(path: &Path) -> Vec<serde_json::Value> {
    let python = std::env::var("FORESIGHT_PYTHON").unwrap_or_else(|_| "python3".into());
    let script = "import json,sys,pyarrow.parquet as pq\n\
        t=pq.read_table(sys.argv[1]).to_pydict()\n\
        print(json.dumps([[t[k][i] for k in ('approach','env_index','sequence_index','task_id','cost','prep_cost','prep_complete')] for i in range(len(t['cost']))]))";
    let out = std::process::Command::new(python)
        .args(["-c", script, path.to_str().unwrap()])
        .output()
        .expect("python runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

#[test]
fn eval_writes_its_outputs_and_ignores_the_worker_count() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (dir.path().join("a"), dir.path().join("b"));
    let ra = eval(&a, "1");
    assert!(
        ra.status.success(),
        "{}",
        String::from_utf8_lossy(&ra.stderr)
    );
    // Two worker processes, one of them killed: it is restarted and its job redone.
    let (rb, killed) = eval_killing_a_worker(&b, "2");
    assert!(
        rb.status.success(),
        "{}",
        String::from_utf8_lossy(&rb.stderr)
    );
    assert!(killed, "the evaluation ran no worker processes");
    let (xa, xb) = (
        rows(&a.join("executions.parquet")),
        rows(&b.join("executions.parquet")),
    );
    assert_eq!(
        xa.len(),
        2 * 2 * 2,
        "2 approaches × 2 environments × 2 tasks"
    );
    assert_eq!(
        xa, xb,
        "the same executions with 1 worker and with 2 workers, one killed"
    );
    // No preparation in these approaches: no completion flag.
    assert!(xa.iter().all(|r| r[6].is_null()));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(a.join("summary.json")).unwrap()).unwrap();
    for name in ["myopic", "oracle-anticipatory"] {
        let s = &summary["approaches"][name];
        assert!(s["avg_cost_per_task"].as_f64().unwrap() > 0.0, "{name}");
        assert!(s["reduction_vs_myopic_pct"].is_number(), "{name}");
        let ci = s["ci95"].as_array().unwrap();
        assert!(ci[0].as_f64().unwrap() <= s["avg_cost_per_task"].as_f64().unwrap());
        assert_eq!(s["executions"], 4);
    }
    assert_eq!(
        summary["approaches"]["myopic"]["reduction_vs_myopic_pct"],
        0.0
    );
    assert_eq!(summary["planner"]["lazy"], false);
    assert_eq!(summary["planner"]["timeout_s"], 10.0);
    assert_eq!(summary["planner"]["candidate_expansions"], 2000);
    assert_eq!(summary["planner"]["whole_goal_expansions"], 1000);
    // Restaurants plan the goals beyond a task with the balanced FF unless told otherwise.
    assert_eq!(summary["planner"]["goal_heuristic"], "FfBalanced");
    // The paired interval (2 environments: Student's t with 1 degree of freedom) holds the
    // reduction it is about.
    let o = &summary["approaches"]["oracle-anticipatory"];
    let red = o["reduction_vs_myopic_pct"].as_f64().unwrap();
    let ci = o["reduction_ci95_pct"].as_array().unwrap();
    let (lo, hi) = (ci[0].as_f64().unwrap(), ci[1].as_f64().unwrap());
    assert!(lo <= red + 1e-9 && red <= hi + 1e-9, "{lo} {red} {hi}");
    let mean: f64 = xa
        .iter()
        .filter(|r| r[0] == "myopic")
        .map(|r| r[4].as_f64().unwrap())
        .sum::<f64>()
        / 4.0;
    let reported = summary["approaches"]["myopic"]["avg_cost_per_task"]
        .as_f64()
        .unwrap();
    assert!((mean - reported).abs() < 1e-9);
    let md = std::fs::read_to_string(a.join("summary.md")).unwrap();
    assert!(md.contains("| myopic |") && md.contains("| oracle-anticipatory |"));
    let png = std::fs::read(a.join("cost_by_index.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
}

#[test]
fn lazy_evaluation_the_candidate_budget_the_prep_knobs_and_the_goal_heuristic_are_recorded() {
    let dir = tempfile::tempdir().unwrap();
    let run = |name: &str, lazy: bool| {
        let out = dir.path().join(name);
        let mut args = eval_args(&out, "1");
        // Myopic only, on a home: the domain lazy search is meant for.
        args[2] = "home".into();
        args[8] = "myopic".into();
        if lazy {
            args.push("--lazy".into());
            args.extend(["--candidate-expansions".into(), "300".into()]);
            args.extend(["--prep-min-gain".into(), "12.5".into()]);
            args.extend(["--prep-max-moved".into(), "3".into()]);
            args.push("--cost-aware-filter".into());
            args.extend(["--max-planned".into(), "7".into()]);
            args.extend(["--goal-heuristic".into(), "ff-balanced".into()]);
            args.extend(["--prep-schedule".into(), "before-sequence".into()]);
        }
        let r = foresight(args);
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
        let summary: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap())
                .unwrap();
        assert_eq!(summary["planner"]["lazy"], lazy);
        let budget = if lazy { 300 } else { 2000 };
        assert_eq!(summary["planner"]["candidate_expansions"], budget);
        let min_gain = if lazy {
            serde_json::json!(12.5)
        } else {
            serde_json::Value::Null
        };
        assert_eq!(summary["planner"]["prep_min_gain"], min_gain);
        let max_moved = if lazy {
            serde_json::json!(3)
        } else {
            serde_json::Value::Null
        };
        assert_eq!(summary["planner"]["prep_max_moved"], max_moved);
        assert_eq!(summary["planner"]["cost_aware_filter"], lazy);
        let max_planned = if lazy {
            serde_json::json!(7)
        } else {
            serde_json::Value::Null
        };
        assert_eq!(summary["planner"]["max_planned"], max_planned);
        assert_eq!(summary["planner"]["heuristic"], "Ff");
        // Homes plan goals beyond a task with FF unless told otherwise.
        let goals = if lazy { "FfBalanced" } else { "Ff" };
        assert_eq!(summary["planner"]["goal_heuristic"], goals);
        let schedule = if lazy {
            "before-sequence"
        } else {
            "every-task"
        };
        assert_eq!(summary["planner"]["prep_schedule"], schedule);
        assert_eq!(summary["planner"]["sequence_mix"], "distribution");
        rows(&out.join("executions.parquet"))
    };
    let (eager, lazy) = (run("eager", false), run("lazy", true));
    assert_eq!(eager.len(), 4);
    assert_eq!(lazy.len(), 4);
    // The same environments and tasks, planned each way.
    let tasks = |x: &[serde_json::Value]| x.iter().map(|r| r[3].clone()).collect::<Vec<_>>();
    assert_eq!(tasks(&eager), tasks(&lazy));
    assert!(lazy.iter().all(|r| r[4].as_f64().unwrap() >= 0.0));
}

/// The oracle's preparation on homes needs no model; its rows, the learned share (absent
/// without prep-myopic) and `--prep-robot-to-target` reach the outputs.
#[test]
fn oracle_preparation_runs_on_homes_without_a_model() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("home");
    let mut args = eval_args(&out, "1");
    args[2] = "home".into();
    args[8] = "myopic,oracle-prep-myopic".into();
    args.extend(["--prep-steps".into(), "100".into()]);
    args.push("--prep-robot-to-target".into());
    let r = foresight(args);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["planner"]["prep_robot_to_target"], true);
    let o = &summary["approaches"]["oracle-prep-myopic"];
    assert_eq!(o["executions"], 4);
    assert!(o["avg_prep_cost_per_task"].as_f64().unwrap() > 0.0);
    assert!(summary["learned_prep_share_of_oracle_reduction_pct"].is_null());
    let rows = rows(&out.join("executions.parquet"));
    let oracle: Vec<_> = rows
        .iter()
        .filter(|r| r[0] == "oracle-prep-myopic")
        .collect();
    assert_eq!(oracle.len(), 4);
    assert!(
        oracle.iter().all(|r| r[6] == true),
        "every preparation complete"
    );
}

/// `--sequence-mix authors`: every restaurant's 40 tasks are the authors' block (20 service,
/// 3 solid service, 5 cleaning, 3 clearing, 9 put-back tasks), recorded in the summary.
#[test]
fn the_authors_sequence_mix_reaches_the_executions() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("authors");
    let mut args = eval_args(&out, "2");
    args[6] = "40".into();
    args[8] = "myopic".into();
    args.extend(["--sequence-mix".into(), "authors".into()]);
    let r = foresight(args);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["planner"]["sequence_mix"], "authors");
    let rows = rows(&out.join("executions.parquet"));
    assert_eq!(rows.len(), 80);
    for env in 0..2 {
        let kinds: Vec<String> = rows
            .iter()
            .filter(|r| r[1].as_u64() == Some(env))
            .map(|r| {
                r[3].as_str()
                    .unwrap()
                    .split('/')
                    .next()
                    .unwrap()
                    .to_string()
            })
            .collect();
        let count = |k: &[&str]| kinds.iter().filter(|x| k.contains(&x.as_str())).count();
        assert_eq!(count(&["serve-water", "serve-coffee"]), 20, "{kinds:?}");
        assert_eq!(count(&["serve-fruit-bowl", "serve-sandwich"]), 3);
        assert_eq!(count(&["clean"]), 5);
        assert_eq!(count(&["clear"]), 3);
        assert_eq!(count(&["put-back"]), 9);
    }
}

/// `--initial-jars-full 0`: the same tasks from initial states whose jars are all empty,
/// recorded in the summary (the default, 0.5, too).
#[test]
fn the_initial_jars_probability_is_recorded_and_keeps_the_tasks() {
    let dir = tempfile::tempdir().unwrap();
    let run = |name: &str, extra: &[&str]| {
        let out = dir.path().join(name);
        let mut args = eval_args(&out, "1");
        args[8] = "myopic".into();
        args.extend(extra.iter().map(|s| s.to_string()));
        let r = foresight(args);
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
        let summary: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap())
                .unwrap();
        (
            summary["planner"]["initial_jars_full"].as_f64(),
            rows(&out.join("executions.parquet")),
        )
    };
    let (p_default, drawn) = run("drawn", &[]);
    let (p_dry, dry) = run("dry", &["--initial-jars-full", "0"]);
    assert_eq!(p_default, Some(0.5));
    assert_eq!(p_dry, Some(0.0));
    let tasks = |x: &[serde_json::Value]| x.iter().map(|r| r[3].clone()).collect::<Vec<_>>();
    assert_eq!(tasks(&drawn), tasks(&dry));
}

#[test]
fn eval_refuses_bad_flags_and_missing_models() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o");
    let o = out.to_str().unwrap();
    let code = |args: &[&str]| {
        let r = foresight(args);
        (
            r.status.code(),
            String::from_utf8_lossy(&r.stderr).to_string(),
        )
    };
    let (c, e) = code(&[
        "eval",
        "--domain",
        "restaurant",
        "--approaches",
        "anticipatory",
        "--envs",
        "1",
        "--out",
        o,
    ]);
    assert_eq!(c, Some(30), "{e}");
    assert!(e.contains("--model"), "{e}");
    let (c, e) = code(&[
        "eval",
        "--domain",
        "restaurant",
        "--approaches",
        "psychic",
        "--out",
        o,
    ]);
    assert_eq!(c, Some(2), "{e}");
    assert!(e.contains("psychic"), "{e}");
    // Flags whose values clap refuses: a usage error (2) naming the flag.
    for (flag, bad_values) in [
        ("--candidate-expansions", &["0"][..]),
        ("--initial-jars-full", &["1.5", "-0.1", "half"]),
        ("--prep-max-moved", &["0"]),
        ("--prep-min-gain", &["-5", "inf", "lots"]),
    ] {
        for bad in bad_values {
            let (c, e) = code(&["eval", "--domain", "restaurant", flag, bad, "--out", o]);
            assert_eq!(c, Some(2), "{flag} {bad}: {e}");
            assert!(e.contains(flag), "{flag} {bad}: {e}");
        }
    }
    let (c, e) = code(&[
        "eval",
        "--domain",
        "home",
        "--sequence-mix",
        "authors",
        "--out",
        o,
    ]);
    assert_eq!(c, Some(2), "{e}");
    assert!(e.contains("--sequence-mix"), "{e}");
    let (c, e) = code(&[
        "eval",
        "--domain",
        "restaurant",
        "--prep-schedule",
        "sometimes",
        "--out",
        o,
    ]);
    assert_eq!(c, Some(2), "{e}");
    assert!(e.contains("--prep-schedule"), "{e}");
    let (c, _) = code(&[
        "eval",
        "--domain",
        "home",
        "--layouts",
        "x.json",
        "--out",
        o,
    ]);
    assert_eq!(c, Some(2));
    let (c, e) = code(&[
        "eval",
        "--domain",
        "restaurant",
        "--model",
        "/no/such/model",
        "--envs",
        "1",
        "--out",
        o,
    ]);
    assert_eq!(c, Some(30), "{e}");
    assert!(e.contains("/no/such/model"), "{e}");
    assert!(!Path::new(o).join("summary.json").exists());
}
