//! End-to-end tests of `foresight sweep`, `replay` and `manifest merge`: the real coordinator,
//! real `foresight-worker` processes over iceoryx2, real files read back by pyarrow and mcap.
mod common;

use common::{foresight, json_file, kill9, ok, s, workers_of};
use foresight_shards::manifest::Manifest;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// A small restaurant sweep: `envs` environments × `states` states, one job per `per_job`.
fn config(dir: &Path, name: &str, envs: u32, states: u32, per_job: u32, shard: u32) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(
        &path,
        format!(
            "sweep_id = \"test\"\ndomain = \"restaurant\"\nseed = 7\nenvs = {envs}\n\
             states_per_env = {states}\nstates_per_job = {per_job}\nshard_records = {shard}\n\
             workers = 2\n[planner]\ntimeout_s = 60\n"
        ),
    )
    .unwrap();
    path
}

fn sweep(cfg: &Path, out: &Path, extra: &[&str]) -> std::process::Output {
    let mut args = vec![
        "sweep".to_string(),
        "--config".into(),
        s(cfg),
        "--out".into(),
        s(out),
    ];
    args.extend(extra.iter().map(|a| a.to_string()));
    foresight(args)
}

fn sweep_ok(cfg: &Path, out: &Path, extra: &[&str]) {
    let o = sweep(cfg, out, extra);
    assert!(
        o.status.success(),
        "sweep failed ({:?}): {}",
        o.status.code(),
        String::from_utf8_lossy(&o.stderr)
    );
}

/// Every shard and log of a run: (relative name, bytes), sorted.
fn outputs(run: &Path) -> Vec<(String, Vec<u8>)> {
    let mut files = Vec::new();
    for sub in ["shards", "logs"] {
        for e in std::fs::read_dir(run.join(sub)).unwrap().flatten() {
            let name = format!("{sub}/{}", e.file_name().to_string_lossy());
            files.push((name, std::fs::read(e.path()).unwrap()));
        }
    }
    files.sort();
    files
}

fn assert_same_outputs(a: &Path, b: &Path) {
    let (x, y) = (outputs(a), outputs(b));
    let names = |v: &[(String, Vec<u8>)]| v.iter().map(|f| f.0.clone()).collect::<Vec<_>>();
    assert_eq!(names(&x), names(&y));
    for (f, g) in x.iter().zip(&y) {
        assert!(
            f.1 == g.1,
            "{} differs between {} and {}",
            f.0,
            a.display(),
            b.display()
        );
    }
}

/// The interpreter with pyarrow and mcap (scripts/setup-python.sh makes it).
fn python() -> PathBuf {
    let py = std::env::var_os("FORESIGHT_PYTHON")
        .map(PathBuf::from)
        .unwrap_or_else(|| common::repo_root().join(".venv-data/bin/python"));
    assert!(
        py.exists(),
        "{} not found: run scripts/setup-python.sh (scripts/test.sh does) or set FORESIGHT_PYTHON",
        py.display()
    );
    py
}

fn python_json(script: &str, files: &[PathBuf]) -> Vec<serde_json::Value> {
    let out = Command::new(python())
        .arg(common::repo_root().join("tests/python").join(script))
        .args(files)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{script}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect()
}

fn spawn_sweep(cfg: &Path, out: &Path, extra: &[&str]) -> std::process::Child {
    Command::new(env!("CARGO_BIN_EXE_foresight"))
        .args(["sweep", "--config", &s(cfg), "--out", &s(out)])
        .args(extra)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

#[test]
fn one_or_two_workers_give_the_same_files_and_pyarrow_and_mcap_read_them() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = config(dir.path(), "sweep.toml", 2, 3, 2, 4);
    let (one, two) = (dir.path().join("one"), dir.path().join("two"));
    sweep_ok(&cfg, &one, &["--workers", "1"]);
    sweep_ok(&cfg, &two, &["--workers", "2"]);
    assert_same_outputs(&one, &two);

    let m = Manifest::read(&two).unwrap();
    assert!(m.complete);
    assert_eq!((m.records, m.jobs_total, m.jobs_done), (6, 4, 4));
    assert_eq!(
        m.shards.iter().map(|s| s.records).collect::<Vec<_>>(),
        vec![4, 2]
    );
    assert!(m.failures.is_empty());
    m.verify(&two).unwrap();
    let records = m.read_records(&two).unwrap();
    assert_eq!(records.len(), 6);

    let shards: Vec<PathBuf> = m.shards.iter().map(|s| two.join(&s.parquet)).collect();
    let tables = python_json("read_parquet.py", &shards);
    let mut at = 0;
    for (t, entry) in tables.iter().zip(&m.shards) {
        assert_eq!(t["rows"], entry.records);
        assert_eq!(t["compression"], "ZSTD");
        for row in 0..entry.records as usize {
            let r = &records[at + row];
            assert_eq!(t["env_id"][row], r.id.env_id.as_str());
            assert_eq!(t["state_id"][row], r.id.state_id);
            assert_eq!(t["label"][row].as_f64().unwrap(), r.label);
            let costs: Vec<u64> = r.tasks.iter().map(|t| t.cost).collect();
            assert_eq!(t["task_costs"][row], serde_json::json!(costs));
            assert_eq!(t["nodes"][row], r.scene_graph.nodes.len());
        }
        at += entry.records as usize;
    }

    let logs: Vec<PathBuf> = m.shards.iter().map(|s| two.join(&s.mcap)).collect();
    let summaries = python_json("read_mcap.py", &logs);
    let mut at = 0;
    for (l, entry) in summaries.iter().zip(&m.shards) {
        let n = entry.records as usize;
        let slice = &records[at..at + n];
        assert_eq!(l["topics"]["/label"], n);
        assert_eq!(l["topics"]["/scene_graph"], n);
        let plans: usize = slice.iter().map(|r| r.tasks.len()).sum();
        assert_eq!(l["topics"]["/plan"], plans);
        assert!(l["topics"]["/environment"].as_u64().unwrap() >= 1);
        assert_eq!(l["schemas"]["/label"][0], "jsonschema");
        assert_eq!(l["schemas"]["/label"][1], "json");
        let cost_sum: u64 = slice
            .iter()
            .flat_map(|r| r.tasks.iter().map(|t| t.cost))
            .sum();
        assert_eq!(l["plan_cost_sum"], cost_sum);
        for (row, r) in slice.iter().enumerate() {
            assert_eq!(l["labels"][row][2].as_f64().unwrap(), r.label);
        }
        at += n;
    }
}

/// States prepared by a model (`[states] prepare_with`): the same files for one or two
/// workers, and other states than the unprepared sweep's.
#[test]
fn prepared_states_do_not_depend_on_the_worker_count() {
    let dir = tempfile::tempdir().unwrap();
    let model = dir.path().join("model");
    std::fs::create_dir(&model).unwrap();
    let layout = foresight_gnn::FeatureLayout {
        embedding_dim: 16,
        attribute_names: foresight_world::scene_graph::RESTAURANT_ATTRIBUTES
            .iter()
            .map(|s| s.to_string())
            .collect(),
    };
    foresight_gnn::Estimator::write_random(
        &model,
        foresight_schema::Domain::Restaurant,
        layout,
        foresight_world::scene_graph::vocabulary(),
        vec![32, 16, 8],
        2,
    )
    .unwrap();
    let plain = config(dir.path(), "plain.toml", 2, 3, 2, 4);
    let prepared = dir.path().join("prepared.toml");
    let text = std::fs::read_to_string(&plain).unwrap();
    std::fs::write(
        &prepared,
        format!("{text}[states]\nprepare_with = \"model\"\nprepare_steps = 300\n"),
    )
    .unwrap();
    let (one, two, none) = (
        dir.path().join("one"),
        dir.path().join("two"),
        dir.path().join("none"),
    );
    sweep_ok(&prepared, &one, &["--workers", "1"]);
    sweep_ok(&prepared, &two, &["--workers", "2"]);
    sweep_ok(&plain, &none, &["--workers", "2"]);
    assert_same_outputs(&one, &two);
    let states = |run: &Path| {
        let m = Manifest::read(run).unwrap();
        assert!(m.complete && m.failures.is_empty(), "{:?}", m.failures);
        m.read_records(run)
            .unwrap()
            .into_iter()
            .map(|r| r.state)
            .collect::<Vec<_>>()
    };
    let (a, b) = (states(&two), states(&none));
    assert_eq!(a.len(), 6);
    let moved = a.iter().zip(&b).filter(|(x, y)| x != y).count();
    assert!(moved >= 4, "{moved} of 6 states prepared");
}

#[test]
fn killed_workers_are_restarted_and_their_jobs_redone() {
    let dir = tempfile::tempdir().unwrap();
    // 64 one-state jobs: about 3 s undisturbed (dev build), long enough for several kills
    // (12 jobs took under 1 s once the planner shared its index across searches).
    let cfg = config(dir.path(), "sweep.toml", 8, 8, 1, 5);
    let calm = dir.path().join("calm");
    sweep_ok(&cfg, &calm, &["--workers", "2"]);

    let stormy = dir.path().join("stormy");
    let mut child = spawn_sweep(&cfg, &stormy, &["--workers", "2"]);
    // Kill a worker every 0.3–0.7 s (a fixed pseudo-random schedule) while the sweep runs; at
    // most 4 kills, fewer than the attempts after which a job counts as failed.
    let mut kills = 0;
    let mut x: u64 = 12345;
    let deadline = Instant::now() + Duration::from_secs(300);
    while child.try_wait().unwrap().is_none() && Instant::now() < deadline {
        x = x
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        std::thread::sleep(Duration::from_millis(300 + (x >> 33) % 400));
        let pids = workers_of(child.id());
        if kills < 4 && !pids.is_empty() {
            kill9(pids[(x >> 20) as usize % pids.len()]);
            kills += 1;
        }
    }
    let out = child.wait_with_output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(kills >= 2, "the sweep ended before workers could be killed");
    let m = Manifest::read(&stormy).unwrap();
    assert!(m.stats.unwrap().worker_restarts >= 1);
    assert!(m.failures.is_empty());
    assert_same_outputs(&calm, &stormy);
}

#[test]
fn a_killed_coordinator_resumes_to_the_same_records() {
    let dir = tempfile::tempdir().unwrap();
    // 24 records in 8 jobs, a shard every 2: the kill after the first shard lands well
    // before the end.
    let cfg = config(dir.path(), "sweep.toml", 4, 6, 3, 2);
    let calm = dir.path().join("calm");
    sweep_ok(&cfg, &calm, &[]);

    let run = dir.path().join("run");
    let mut child = spawn_sweep(&cfg, &run, &[]);
    let deadline = Instant::now() + Duration::from_secs(300);
    loop {
        assert!(Instant::now() < deadline, "no shard appeared");
        if let Ok(m) = Manifest::read(&run) {
            if !m.shards.is_empty() {
                break;
            }
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let workers = workers_of(child.id());
    kill9(child.id());
    child.wait().unwrap();
    let m = Manifest::read(&run).unwrap();
    assert!(!m.complete, "killed too late to test resuming");
    // Orphaned workers notice and exit.
    let deadline = Instant::now() + Duration::from_secs(20);
    while workers
        .iter()
        .any(|p| Path::new(&format!("/proc/{p}")).exists())
    {
        assert!(
            Instant::now() < deadline,
            "workers outlived their coordinator"
        );
        std::thread::sleep(Duration::from_millis(50));
    }
    let again = sweep(&cfg, &run, &[]);
    assert_eq!(
        again.status.code(),
        Some(2),
        "a second run without --resume must refuse"
    );
    sweep_ok(&cfg, &run, &["--resume"]);
    assert_same_outputs(&calm, &run);
    let resumed = Manifest::read(&run).unwrap();
    let calm_m = Manifest::read(&calm).unwrap();
    assert_eq!(resumed.shards, calm_m.shards);
    assert_eq!(resumed.records, calm_m.records);
}

#[test]
fn partitions_merge_into_the_single_machine_run() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = config(dir.path(), "sweep.toml", 3, 2, 2, 3);
    let whole = dir.path().join("whole");
    sweep_ok(&cfg, &whole, &[]);
    let (p0, p1) = (dir.path().join("p0"), dir.path().join("p1"));
    sweep_ok(&cfg, &p0, &["--partition", "0/2", "--workers", "1"]);
    sweep_ok(&cfg, &p1, &["--partition", "1/2", "--workers", "1"]);
    let merged = dir.path().join("merged");
    ok(["manifest", "merge", &s(&p1), &s(&p0), "--out", &s(&merged)]);

    let m = Manifest::read(&merged).unwrap();
    assert_eq!(m.partitions.len(), 2);
    let mut parts = m.read_records(&merged).unwrap();
    let whole_m = Manifest::read(&whole).unwrap();
    let mut single = whole_m.read_records(&whole).unwrap();
    assert_eq!(m.records, whole_m.records);
    let key = |r: &foresight_schema::Record| (r.id.env_index, r.id.state_id);
    parts.sort_by_key(key);
    single.sort_by_key(key);
    assert_eq!(parts, single);

    // A partition given twice, or one missing, is refused.
    let o = foresight([
        "manifest",
        "merge",
        &s(&p0),
        &s(&p0),
        "--out",
        &s(&dir.path().join("x")),
    ]);
    assert_eq!(o.status.code(), Some(30));
    let o = foresight([
        "manifest",
        "merge",
        &s(&p0),
        "--out",
        &s(&dir.path().join("y")),
    ]);
    assert_eq!(o.status.code(), Some(30));
    assert!(String::from_utf8_lossy(&o.stderr).contains("partition 1/2 is missing"));
}

#[test]
fn failed_jobs_are_recorded_and_the_sweep_goes_on() {
    let dir = tempfile::tempdir().unwrap();
    let good = dir.path().join("good.json");
    ok([
        "env",
        "generate",
        "--domain",
        "restaurant",
        "--seed",
        "3",
        "--out",
        &s(&good),
    ]);
    std::fs::write(dir.path().join("broken.json"), "{\"schema_version\": 1,").unwrap();
    let cfg = dir.path().join("files.toml");
    std::fs::write(
        &cfg,
        "domain = \"restaurant\"\nenv_files = [\"broken.json\", \"good.json\"]\nstates_per_env = 2\n\
         shard_records = 10\n",
    )
    .unwrap();
    let run = dir.path().join("run");
    let o = sweep(&cfg, &run, &["--workers", "1"]);
    assert_eq!(
        o.status.code(),
        Some(40),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let m = Manifest::read(&run).unwrap();
    assert!(m.complete);
    assert_eq!(m.records, 2, "the good environment's states are labelled");
    assert_eq!(m.failures.len(), 1);
    assert_eq!(m.failures[0].env_index, 0);
    assert!(
        m.failures[0].reason.contains("broken.json"),
        "{}",
        m.failures[0].reason
    );
}

#[test]
fn bad_configs_and_flags_are_rejected_with_the_file_named() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = dir.path().join("bad.toml");
    std::fs::write(
        &cfg,
        "domain = \"restaurant\"\nenvs = 1\nstates_per_env = 1\nworkrs = 2\n",
    )
    .unwrap();
    let o = sweep(&cfg, &dir.path().join("r"), &[]);
    assert_eq!(o.status.code(), Some(30));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("bad.toml") && err.contains("workrs"), "{err}");
    assert!(
        !dir.path().join("r").exists(),
        "nothing written for a bad config"
    );

    let o = sweep(&dir.path().join("missing.toml"), &dir.path().join("r"), &[]);
    assert_eq!(o.status.code(), Some(30));
    assert!(String::from_utf8_lossy(&o.stderr).contains("missing.toml"));

    let good = config(dir.path(), "good.toml", 1, 1, 1, 1);
    for flags in [
        ["--partition", "2/2"],
        ["--partition", "x"],
        ["--workers", "0"],
    ] {
        let o = sweep(&good, &dir.path().join("r"), &flags);
        assert_eq!(o.status.code(), Some(2), "{flags:?}");
    }
    let o = sweep(&good, &dir.path().join("nothing"), &["--resume"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("nothing to resume"));
}

#[test]
fn replay_validates_and_regenerates_identical_shards() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = config(dir.path(), "sweep.toml", 2, 2, 2, 3);
    let run = dir.path().join("run");
    sweep_ok(&cfg, &run, &[]);
    let regen = dir.path().join("regen");
    let out = ok([
        "replay",
        &s(&run),
        "--validate",
        "--to-parquet",
        &s(&regen),
        "--json",
    ]);
    let v: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
    assert_eq!(v["records"], 4);
    assert_eq!(v["discrepancies"], 0);
    assert!(v["validated"].as_u64().unwrap() > 4);
    let m = Manifest::read(&run).unwrap();
    for shard in &m.shards {
        let name = Path::new(&shard.parquet).file_name().unwrap();
        assert_eq!(
            std::fs::read(regen.join(name)).unwrap(),
            std::fs::read(run.join(&shard.parquet)).unwrap(),
            "{name:?} regenerated differently"
        );
    }
    let manifest = json_file(&run.join("manifest.json"));
    assert_eq!(manifest["records"], 4);
}

#[test]
fn replay_and_resume_catch_damaged_files() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = config(dir.path(), "sweep.toml", 1, 2, 1, 1);
    let run = dir.path().join("run");
    sweep_ok(&cfg, &run, &[]);
    let m = Manifest::read(&run).unwrap();

    // A logged cost that is not the plan's cost.
    let log_path = run.join(&m.shards[0].mcap);
    let mut log = foresight_shards::mcap::read_log(&log_path).unwrap();
    let task = log.records[0]
        .tasks
        .iter_mut()
        .find(|t| t.cost > 0)
        .unwrap();
    task.cost += 1;
    let tampered = dir.path().join("tampered.mcap");
    let envs: Vec<&foresight_schema::Environment> = log.environments.iter().collect();
    foresight_shards::mcap::write_log(&tampered, &envs, &log.records).unwrap();
    let o = foresight(["replay", &s(&tampered), "--validate"]);
    assert_eq!(o.status.code(), Some(40));
    assert!(String::from_utf8_lossy(&o.stderr).contains("logged cost"));

    // A truncated log.
    let bytes = std::fs::read(&log_path).unwrap();
    let cut = dir.path().join("cut.mcap");
    std::fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
    let o = foresight(["replay", &s(&cut)]);
    assert_eq!(o.status.code(), Some(30));
    assert!(String::from_utf8_lossy(&o.stderr).contains("cut.mcap"));

    // A damaged shard stops --resume before anything is written.
    let shard = run.join(&m.shards[1].parquet);
    let mut b = std::fs::read(&shard).unwrap();
    b.truncate(b.len() - 10);
    std::fs::write(&shard, &b).unwrap();
    let before = std::fs::read(run.join("manifest.json")).unwrap();
    let o = sweep(&cfg, &run, &["--resume"]);
    assert_eq!(o.status.code(), Some(30));
    assert!(String::from_utf8_lossy(&o.stderr).contains(&m.shards[1].parquet));
    assert_eq!(std::fs::read(run.join("manifest.json")).unwrap(), before);
}
