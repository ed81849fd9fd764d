//! The trainer end to end on a real (small) sweep run: training writes a loadable model
//! directory, native inference equals the tch forward, runs are deterministic, warm starts
//! record their parent, and bad inputs fail with clear messages and distinct exit codes.
use foresight_gnn::features::GraphBatch;
use foresight_gnn::spec::{ModelSpec, WEIGHTS_FILE};
use foresight_gnn::{Estimator, GnnError, WeightFile};
use foresight_schema::{Edge, Node, NodeKind, SceneGraph};
use foresight_sweep::config::SweepConfig;
use foresight_trainer::net::{Net, TensorBatch};
use foresight_trainer::train::{train, DeviceChoice, TrainConfig};
use foresight_trainer::weights;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;
use tch::nn;

/// A sweep run of 5 restaurants × 6 states, labelled once per test process.
fn run_dir() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let dir = std::env::temp_dir().join(format!("foresight-train-test-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let text = r#"
            sweep_id = "trainer-test"
            domain = "restaurant"
            seed = 11
            envs = 5
            states_per_env = 6
            states_per_job = 6
            shard_records = 12
            [planner]
            search = "wastar"
            heuristic = "ff"
            weight = 2.0
        "#;
        let config = SweepConfig::parse(text, "test", Path::new(".")).unwrap();
        let m = foresight_sweep::run::run_in_process(&config, &dir).unwrap();
        assert_eq!(m.records, 30, "{:?}", m.failures);
        dir
    })
}

fn config(out: &Path) -> TrainConfig {
    TrainConfig {
        data: vec![run_dir().to_path_buf()],
        out: out.to_path_buf(),
        epochs: 3,
        steps: None,
        batch_size: 4,
        lr: 0.02,
        step_size: 10,
        gamma: 0.5,
        hidden: Some(vec![32, 16, 8, 4]),
        seed: 3,
        device: DeviceChoice::Cpu,
        init: None,
        val_fraction: 0.2,
        threads: Some(1),
        patience: None,
    }
}

/// A random graph over the model's vocabulary: random kinds, positions, attribute bits and
/// edges, some nodes without incoming edges.
fn random_graph(rng: &mut ChaCha8Rng, spec: &ModelSpec) -> SceneGraph {
    let n = rng.random_range(1..60usize);
    let attrs = spec.features.layout.attribute_names.len();
    let nodes = (0..n)
        .map(|i| Node {
            kind: NodeKind::ALL[rng.random_range(0..5)],
            entity_id: format!("n{i}"),
            name: spec.vocabulary[rng.random_range(0..spec.vocabulary.len())].clone(),
            position: [rng.random_range(0.0..300.0), rng.random_range(0.0..200.0)],
            attributes: rng.random_range(0..(1u32 << attrs)),
        })
        .collect();
    let edges = (0..rng.random_range(0..3 * n))
        .map(|_| Edge {
            source: rng.random_range(0..n as u32),
            target: rng.random_range(0..(n as u32).div_ceil(2)),
            distance: rng.random_range(-0.5..1.0),
        })
        .collect();
    SceneGraph {
        schema_version: foresight_schema::SCHEMA_VERSION,
        domain: spec.features.domain,
        attribute_names: spec.features.layout.attribute_names.clone(),
        nodes,
        edges,
    }
}

/// The tch network of a model directory, for comparison with the native one.
fn tch_outputs(dir: &Path, graphs: &[SceneGraph]) -> Vec<f32> {
    let spec = ModelSpec::read(dir).unwrap();
    let path = dir.join(WEIGHTS_FILE);
    let mut file = WeightFile::parse(&std::fs::read(&path).unwrap(), &path).unwrap();
    let mut vs = nn::VarStore::new(tch::Device::Cpu);
    let net = Net::new(
        &vs.root(),
        &spec.architecture,
        spec.features.layout.embedding_dim,
    );
    let dim = spec.features.layout.embedding_dim;
    let rows = weights::load_into(
        &mut vs,
        &spec.architecture,
        &mut file,
        spec.vocabulary.len(),
        dim,
    )
    .unwrap();
    let vocabulary =
        tch::Tensor::from_slice(&rows).view([spec.vocabulary.len() as i64, dim as i64]);
    let est = Estimator::load(dir).unwrap();
    let encoded: Vec<_> = graphs
        .iter()
        .map(|g| est.encoder().encode(g).unwrap())
        .collect();
    let batch = GraphBatch::collate(&encoded);
    let tb = TensorBatch::new(
        &batch,
        &vocabulary,
        spec.features.layout.rest_dim(),
        tch::Device::Cpu,
    );
    let y = tch::no_grad(|| net.forward(&tb, false));
    Vec::<f32>::try_from(&y).unwrap()
}

#[test]
fn training_writes_a_model_the_native_estimator_reproduces() {
    let out = tempfile::tempdir().unwrap();
    let report = train(&config(out.path())).unwrap();
    assert_eq!(report.train_records + report.val_records, 30);
    assert_eq!(report.val_environments, 1);
    assert_eq!(report.train_environments, 4);
    for f in [
        "model.json",
        "model.safetensors",
        "metrics.jsonl",
        "pred_vs_true.png",
        "val_predictions.csv",
    ] {
        assert!(out.path().join(f).exists(), "{f}");
    }
    let metrics = std::fs::read_to_string(out.path().join("metrics.jsonl")).unwrap();
    let lines: Vec<serde_json::Value> = metrics
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(lines.len(), 3);
    for (i, l) in lines.iter().enumerate() {
        assert_eq!(l["epoch"], i as u64 + 1);
        assert!(l["train_mae"].as_f64().unwrap() > 0.0);
        assert!(l["val_mae"].as_f64().unwrap() > 0.0);
    }
    let spec = ModelSpec::read(out.path()).unwrap();
    assert_eq!(spec.architecture.hidden, vec![32, 16, 8, 4]);
    assert_eq!(spec.architecture.input_dim, 384 + 5 + 2 + 10);
    assert_eq!(
        spec.features.embedding.model,
        "sentence-transformers/all-MiniLM-L6-v2"
    );
    assert_eq!(spec.data[0].records, 30);
    assert_eq!(spec.data[0].sweep_id, "trainer-test");

    // Parity: random graphs and the run's real graphs, native vs tch in eval mode.
    let est = Estimator::load(out.path()).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(99);
    let mut graphs: Vec<SceneGraph> = (0..40).map(|_| random_graph(&mut rng, &spec)).collect();
    let records = foresight_shards::manifest::Manifest::read(run_dir())
        .unwrap()
        .read_records(run_dir())
        .unwrap();
    graphs.extend(records.iter().take(10).map(|r| r.scene_graph.clone()));
    let reference = tch_outputs(out.path(), &graphs);
    let encoded: Vec<_> = graphs
        .iter()
        .map(|g| est.encoder().encode(g).unwrap())
        .collect();
    let native = est.forward(&GraphBatch::collate(&encoded));
    assert_eq!(native.len(), graphs.len());
    for (i, (a, b)) in native.iter().zip(&reference).enumerate() {
        let scale = a.abs().max(b.abs()).max(1e-3);
        assert!(
            (a - b).abs() / scale <= 1e-4,
            "graph {i}: native {a}, tch {b}"
        );
    }
    // Split across threads, the same outputs.
    let mut threaded = Estimator::load(out.path()).unwrap();
    threaded.set_threads(3);
    assert_eq!(threaded.forward_graphs(&encoded), native);
    // One graph at a time equals the batch.
    for (i, g) in encoded.iter().enumerate().step_by(7) {
        let single = est.forward(&GraphBatch::collate([g]))[0];
        assert!((single - native[i]).abs() <= 1e-5 * native[i].abs().max(1.0));
    }
    // The cost-unit predictions match the validation listing the trainer wrote.
    let csv = std::fs::read_to_string(out.path().join("val_predictions.csv")).unwrap();
    let by_id: std::collections::HashMap<String, &foresight_schema::Record> =
        records.iter().map(|r| (r.id.to_string(), r)).collect();
    for line in csv.lines().skip(1) {
        let cols: Vec<&str> = line.split(',').collect();
        let r = by_id[cols[0]];
        let p = est.predict(std::slice::from_ref(&r.scene_graph)).unwrap()[0];
        let listed: f64 = cols[3].parse().unwrap();
        assert!(
            (p - listed).abs() <= 1e-3 * listed.abs().max(1.0),
            "{p} vs {listed}"
        );
    }
}

#[test]
fn the_same_seed_gives_the_same_model_and_a_warm_start_records_its_parent() {
    let a = tempfile::tempdir().unwrap();
    let b = tempfile::tempdir().unwrap();
    train(&config(a.path())).unwrap();
    train(&config(b.path())).unwrap();
    let read = |d: &Path| std::fs::read(d.join("model.safetensors")).unwrap();
    assert_eq!(read(a.path()), read(b.path()), "same seed, same weights");
    let mut other = config(&b.path().join("other"));
    other.seed = 4;
    train(&other).unwrap();
    assert_ne!(read(a.path()), read(&b.path().join("other")));

    let child = a.path().join("child");
    let mut warm = config(&child);
    warm.init = Some(a.path().to_path_buf());
    warm.hidden = None;
    let report = train(&warm).unwrap();
    // The optimiser continues: the parent's 3 epochs × 6 steps come first.
    assert_eq!(report.initial_step, 18);
    assert!(child.join("optimizer.safetensors").exists());
    let parent_mae = report
        .parent_val_mae
        .expect("the parent is scored on the same records");
    assert!(parent_mae > 0.0 && report.val_mae.unwrap() > 0.0);
    let parent = ModelSpec::read(a.path()).unwrap();
    let spec = ModelSpec::read(&child).unwrap();
    let p = spec.parent.as_ref().unwrap();
    assert_eq!(p.weights_sha256, parent.weights_sha256);
    assert_eq!(p.val_mae, parent.metrics["val_mae"].as_f64());
    assert_eq!(spec.vocabulary, parent.vocabulary);
    assert_eq!(spec.normaliser, parent.normaliser);
    assert_eq!(spec.architecture, parent.architecture);
    Estimator::load(&child).unwrap();

    // A warm start with other widths is refused.
    let mut bad = config(&a.path().join("bad"));
    bad.init = Some(a.path().to_path_buf());
    bad.hidden = Some(vec![8, 8]);
    let err = train(&bad).unwrap_err().to_string();
    assert!(err.contains("--hidden") && err.contains("--init"), "{err}");
}

/// Early stopping ends the run `patience` epochs after the lowest held-out MAE and writes
/// that epoch's network: the model scores the held-out records as that epoch did, better
/// than the last epoch run, and a warm start continues at that epoch's step.
#[test]
fn early_stopping_writes_the_epoch_with_the_lowest_held_out_error() {
    let out = tempfile::tempdir().unwrap();
    let mut c = config(out.path());
    c.epochs = 40;
    c.patience = Some(2);
    let report = train(&c).unwrap();
    let metrics = std::fs::read_to_string(out.path().join("metrics.jsonl")).unwrap();
    let val: Vec<f64> = metrics
        .lines()
        .map(|l| {
            serde_json::from_str::<serde_json::Value>(l).unwrap()["val_mae"]
                .as_f64()
                .unwrap()
        })
        .collect();
    assert_eq!(val.len() as u64, report.epochs);
    // The first epoch with the lowest held-out MAE, 1-based.
    let best = val
        .iter()
        .enumerate()
        .fold(0, |b, (i, &v)| if v < val[b] { i } else { b })
        + 1;
    assert_eq!(report.best_epoch, Some(best as u64));
    assert!(report.epochs < 40, "stopped early: {val:?}");
    assert_eq!(report.epochs, best as u64 + 2, "{val:?}");
    let kept = val[best - 1];
    assert!(*val.last().unwrap() > kept);
    let reported = report.val_mae.unwrap();
    assert!(
        (reported - kept).abs() <= 1e-9 * kept,
        "{reported} vs {kept}"
    );
    // The written weights, run natively on the held-out records, give that error.
    let est = Estimator::load(out.path()).unwrap();
    let records = foresight_shards::manifest::Manifest::read(run_dir())
        .unwrap()
        .read_records(run_dir())
        .unwrap();
    let by_id: std::collections::HashMap<String, &foresight_schema::Record> =
        records.iter().map(|r| (r.id.to_string(), r)).collect();
    let csv = std::fs::read_to_string(out.path().join("val_predictions.csv")).unwrap();
    let held_out: Vec<&foresight_schema::Record> = csv
        .lines()
        .skip(1)
        .map(|l| by_id[l.split(',').next().unwrap()])
        .collect();
    assert_eq!(held_out.len(), report.val_records);
    let graphs: Vec<SceneGraph> = held_out.iter().map(|r| r.scene_graph.clone()).collect();
    let predicted = est.predict(&graphs).unwrap();
    let native: f64 = predicted
        .iter()
        .zip(&held_out)
        .map(|(p, r)| (p - r.label).abs())
        .sum::<f64>()
        / held_out.len() as f64;
    assert!(
        (native - kept).abs() <= 1e-3 * kept,
        "native {native} vs {kept}"
    );
    // A warm start continues from the kept epoch: 6 steps an epoch.
    let child = out.path().join("child");
    let mut warm = config(&child);
    warm.init = Some(out.path().to_path_buf());
    warm.hidden = None;
    warm.epochs = 1;
    assert_eq!(train(&warm).unwrap().initial_step, 6 * best as u64);
}

#[test]
fn damaged_or_mismatched_models_are_refused_with_the_file_named() {
    let out = tempfile::tempdir().unwrap();
    train(&config(out.path())).unwrap();
    let weights = out.path().join("model.safetensors");
    let mut bytes = std::fs::read(&weights).unwrap();
    let n = bytes.len();
    bytes[n - 3] ^= 0x40;
    std::fs::write(&weights, &bytes).unwrap();
    let err = Estimator::load(out.path()).unwrap_err().to_string();
    assert!(
        err.contains("model.safetensors") && err.contains("SHA-256"),
        "{err}"
    );

    // model.json describing other widths than the weights hold.
    let out2 = tempfile::tempdir().unwrap();
    train(&config(out2.path())).unwrap();
    let path = out2.path().join("model.json");
    let text = std::fs::read_to_string(&path).unwrap();
    let mut spec: serde_json::Value = serde_json::from_str(&text).unwrap();
    spec["architecture"]["hidden"] = serde_json::json!([32, 16, 8, 5]);
    std::fs::write(&path, serde_json::to_string(&spec).unwrap()).unwrap();
    let err = Estimator::load(out2.path()).unwrap_err().to_string();
    assert!(err.contains("convs.3") && err.contains("shape"), "{err}");
    std::fs::write(&path, "{ not json").unwrap();
    let err = Estimator::load(out2.path()).unwrap_err().to_string();
    assert!(err.contains("model.json"), "{err}");

    // A graph of another domain, and a name outside the vocabulary.
    let est = {
        let d = tempfile::tempdir().unwrap();
        train(&config(d.path())).unwrap();
        (Estimator::load(d.path()).unwrap(), d)
    };
    let mut g = random_graph(&mut ChaCha8Rng::seed_from_u64(1), est.0.spec());
    g.nodes[0].name = "flux capacitor".into();
    let err = est.0.predict(std::slice::from_ref(&g)).unwrap_err();
    assert!(matches!(err, GnnError::UnknownName { .. }));
    assert!(err.to_string().contains("make-vocab.sh"), "{err}");
    g.attribute_names = vec!["pickable".into()];
    let err = est.0.predict(&[g]).unwrap_err().to_string();
    assert!(err.contains("attributes"), "{err}");
}

fn train_cli(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_foresight-train"))
        .args(args)
        .output()
        .unwrap()
}

#[test]
fn the_cli_reports_bad_input_with_distinct_exit_codes() {
    let out = tempfile::tempdir().unwrap();
    let model = out.path().join("m");
    let data = run_dir().to_str().unwrap();
    let m = model.to_str().unwrap();
    let ok = train_cli(&[
        "--data",
        data,
        "--out",
        m,
        "--steps",
        "5",
        "--hidden",
        "16,8",
        "--threads",
        "1",
        "--json",
    ]);
    assert!(
        ok.status.success(),
        "{}",
        String::from_utf8_lossy(&ok.stderr)
    );
    let report: serde_json::Value = serde_json::from_slice(&ok.stdout).unwrap();
    assert_eq!(report["steps"], 5);
    // The existing model is kept: exit 2.
    let before = std::fs::read(model.join("model.safetensors")).unwrap();
    let again = train_cli(&["--data", data, "--out", m, "--steps", "5"]);
    assert_eq!(again.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&again.stderr).contains("already holds a model"));
    assert_eq!(
        std::fs::read(model.join("model.safetensors")).unwrap(),
        before
    );
    // Missing data directory: 30, naming it.
    let missing = out.path().join("no-such-run");
    let r = train_cli(&[
        "--data",
        missing.to_str().unwrap(),
        "--out",
        out.path().join("x").to_str().unwrap(),
    ]);
    assert_eq!(r.status.code(), Some(30));
    assert!(String::from_utf8_lossy(&r.stderr).contains("no-such-run"));
    // Out-of-range flags: 30, naming the flag.
    for (flag, value) in [
        ("--val-fraction", "1.5"),
        ("--lr", "0"),
        ("--gamma", "2"),
        ("--batch-size", "0"),
        ("--patience", "0"),
    ] {
        let r = train_cli(&[
            "--data",
            data,
            "--out",
            out.path().join("y").to_str().unwrap(),
            flag,
            value,
        ]);
        assert_eq!(r.status.code(), Some(30), "{flag}");
        assert!(String::from_utf8_lossy(&r.stderr).contains(flag), "{flag}");
    }
    // Early stopping without held-out environments: 30, naming both flags.
    let r = train_cli(&[
        "--data",
        data,
        "--out",
        out.path().join("y").to_str().unwrap(),
        "--patience",
        "2",
        "--val-fraction",
        "0",
    ]);
    assert_eq!(r.status.code(), Some(30));
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(
        err.contains("--patience") && err.contains("--val-fraction"),
        "{err}"
    );
    // A damaged shard: 30, naming the shard; no model written.
    let copy = out.path().join("run");
    copy_dir(run_dir(), &copy);
    let shard = std::fs::read_dir(copy.join("shards"))
        .unwrap()
        .next()
        .unwrap()
        .unwrap()
        .path();
    let mut bytes = std::fs::read(&shard).unwrap();
    bytes[100] ^= 1;
    std::fs::write(&shard, bytes).unwrap();
    let z = out.path().join("z");
    let r = train_cli(&[
        "--data",
        copy.to_str().unwrap(),
        "--out",
        z.to_str().unwrap(),
    ]);
    assert_eq!(r.status.code(), Some(30));
    let name = shard.file_name().unwrap().to_str().unwrap();
    assert!(
        String::from_utf8_lossy(&r.stderr).contains(name),
        "{}",
        String::from_utf8_lossy(&r.stderr)
    );
    assert!(!z.join("model.json").exists());
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        let target = to.join(e.file_name());
        if e.file_type().unwrap().is_dir() {
            copy_dir(&e.path(), &target);
        } else {
            std::fs::copy(e.path(), target).unwrap();
        }
    }
}
