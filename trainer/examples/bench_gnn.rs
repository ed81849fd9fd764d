//! Throughput of our estimator (tch training, tch and native inference) on real scene graphs,
//! and the same graphs exported for `scripts/bench_gnn_pyg.py` (PyTorch Geometric).
//! Used by `scripts/bench-gnn.sh`; prints one JSON object.
//!
//! `bench_gnn DOMAIN COUNT HIDDEN THREADS STEPS EXPORT.safetensors`, e.g.
//! `bench_gnn home 200 64,64,64,64 2 100 /tmp/graphs.safetensors`.
use foresight_gnn::spec::{
    EmbeddingSpec, FeatureSpec, ModelSpec, MODEL_FORMAT, MODEL_FORMAT_VERSION,
};
use foresight_gnn::{
    Architecture, EmbeddingTable, EncodedGraph, Encoder, Estimator, FeatureLayout, GraphBatch,
    Normaliser,
};
use foresight_schema::{Domain, SceneGraph};
use foresight_trainer::adagrad::Adagrad;
use foresight_trainer::net::{Net, TensorBatch};
use foresight_trainer::weights;
use safetensors::tensor::{Dtype, TensorView};
use sha2::{Digest, Sha256};
use std::time::Instant;
use tch::{nn, Device, Kind, Tensor};

fn graphs(domain: Domain, count: usize) -> Vec<SceneGraph> {
    let mut out = Vec::new();
    let mut seed = 0u64;
    while out.len() < count {
        let env = match domain {
            Domain::Home => foresight_world::home::generate(
                seed,
                foresight_world::home::HomeSettings {
                    rooms: Some(12 + (seed % 3) as u32),
                },
            ),
            Domain::Restaurant => foresight_world::restaurant::generate(
                seed,
                Default::default(),
                foresight_world::restaurant::LayoutSource::Procedural,
            ),
        };
        seed += 1;
        let Ok(env) = env else { continue };
        for s in 0..10u64 {
            if out.len() == count {
                break;
            }
            let state = foresight_world::states::random_state(&env, s).expect("a random state");
            out.push(foresight_world::scene_graph::scene_graph(&env, &state));
        }
    }
    out
}

fn export(
    path: &str,
    encoded: &[EncodedGraph],
    table: &EmbeddingTable,
    rest_dim: usize,
    labels: &[f32],
) {
    let dim = table.dim;
    let (mut x, mut edges, mut attr) = (Vec::new(), Vec::new(), Vec::new());
    let (mut node_ptr, mut edge_ptr) = (vec![0i64], vec![0i64]);
    for g in encoded {
        for (i, &w) in g.names.iter().enumerate() {
            x.extend_from_slice(&table.vectors[w as usize * dim..(w as usize + 1) * dim]);
            x.extend_from_slice(&g.rest[i * rest_dim..(i + 1) * rest_dim]);
        }
        edges.extend(g.sources.iter().map(|&s| s as i64));
        edges.extend(g.targets.iter().map(|&t| t as i64));
        attr.extend_from_slice(&g.edge_attr);
        node_ptr.push(node_ptr.last().unwrap() + g.nodes() as i64);
        edge_ptr.push(edge_ptr.last().unwrap() + g.sources.len() as i64);
    }
    let f = |v: &[f32]| v.iter().flat_map(|a| a.to_le_bytes()).collect::<Vec<u8>>();
    let i = |v: &[i64]| v.iter().flat_map(|a| a.to_le_bytes()).collect::<Vec<u8>>();
    let nodes = *node_ptr.last().unwrap() as usize;
    let (xb, eb, ab, nb, pb, yb) = (
        f(&x),
        i(&edges),
        f(&attr),
        i(&node_ptr),
        i(&edge_ptr),
        f(labels),
    );
    let views = vec![
        (
            "x",
            TensorView::new(Dtype::F32, vec![nodes, dim + rest_dim], &xb).unwrap(),
        ),
        // Per graph: its sources then its targets (graph-local indices).
        (
            "edges",
            TensorView::new(Dtype::I64, vec![edges.len()], &eb).unwrap(),
        ),
        (
            "edge_attr",
            TensorView::new(Dtype::F32, vec![attr.len()], &ab).unwrap(),
        ),
        (
            "node_ptr",
            TensorView::new(Dtype::I64, vec![node_ptr.len()], &nb).unwrap(),
        ),
        (
            "edge_ptr",
            TensorView::new(Dtype::I64, vec![edge_ptr.len()], &pb).unwrap(),
        ),
        (
            "y",
            TensorView::new(Dtype::F32, vec![labels.len()], &yb).unwrap(),
        ),
    ];
    std::fs::write(path, safetensors::tensor::serialize(views, None).unwrap()).unwrap();
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    v[v.len() / 2]
}

fn main() {
    let a: Vec<String> = std::env::args().collect();
    assert!(
        a.len() == 7,
        "usage: bench_gnn DOMAIN COUNT HIDDEN THREADS STEPS EXPORT"
    );
    let domain = if a[1] == "home" {
        Domain::Home
    } else {
        Domain::Restaurant
    };
    let count: usize = a[2].parse().unwrap();
    let hidden: Vec<usize> = a[3].split(',').map(|s| s.parse().unwrap()).collect();
    let threads: i32 = a[4].parse().unwrap();
    let steps: usize = a[5].parse().unwrap();
    tch::set_num_threads(threads);
    tch::manual_seed(0);

    let graphs = graphs(domain, count);
    let table = EmbeddingTable::builtin();
    let layout = FeatureLayout {
        embedding_dim: table.dim,
        attribute_names: graphs[0].attribute_names.clone(),
    };
    // A synthetic label (the number of objects) keeps the loss meaningful; speed is measured.
    let labels: Vec<f64> = graphs
        .iter()
        .map(|g| {
            g.nodes
                .iter()
                .filter(|n| n.kind == foresight_schema::NodeKind::Object)
                .count() as f64
        })
        .collect();
    let normaliser = Normaliser::fit(graphs.iter().zip(labels.iter().copied()));
    let encoder = Encoder::new(layout.clone(), normaliser.clone(), &table.names, "builtin");
    let encoded: Vec<EncodedGraph> = graphs.iter().map(|g| encoder.encode(g).unwrap()).collect();
    let targets: Vec<f32> = labels
        .iter()
        .map(|&l| normaliser.normalise_label(l))
        .collect();
    export(&a[6], &encoded, &table, layout.rest_dim(), &targets);

    let arch = Architecture::transformer_conv(layout.input_dim(), hidden);
    let vs = nn::VarStore::new(Device::Cpu);
    let net = Net::new(&vs.root(), &arch, table.dim);
    let vocabulary =
        Tensor::from_slice(&table.vectors).view([table.names.len() as i64, table.dim as i64]);
    let mut opt = Adagrad::new(vs.trainable_variables());
    let rest_dim = layout.rest_dim();
    let train_step = |opt: &mut Adagrad, idx: &[usize]| {
        let batch = GraphBatch::collate(idx.iter().map(|&i| &encoded[i]));
        let tb = TensorBatch::new(&batch, &vocabulary, rest_dim, Device::Cpu);
        let y = Tensor::from_slice(&idx.iter().map(|&i| targets[i]).collect::<Vec<_>>());
        let loss = (net.forward(&tb, true) - y).abs().mean(Kind::Float);
        opt.zero_grad();
        loss.backward();
        opt.step(0.02);
    };
    let order: Vec<usize> = (0..count).collect();
    let batches: Vec<&[usize]> = order.chunks(8).collect();
    for b in batches.iter().take(5) {
        train_step(&mut opt, b);
    }
    let t = Instant::now();
    let mut trained = 0;
    for s in 0..steps {
        let b = batches[s % batches.len()];
        train_step(&mut opt, b);
        trained += b.len();
    }
    let train_gps = trained as f64 / t.elapsed().as_secs_f64();

    // tch inference, eval mode, batches of 8.
    let t = Instant::now();
    tch::no_grad(|| {
        for b in &batches {
            let batch = GraphBatch::collate(b.iter().map(|&i| &encoded[i]));
            let tb = TensorBatch::new(&batch, &vocabulary, rest_dim, Device::Cpu);
            let _ = net.forward(&tb, false);
        }
    });
    let tch_infer_gps = count as f64 / t.elapsed().as_secs_f64();

    // Native: write the model, load it, score batches of 8 and single graphs.
    let dir = tempfile::tempdir().unwrap();
    let bytes = weights::serialize(&vs, &arch, &table.vectors, table.names.len(), table.dim);
    std::fs::write(dir.path().join("model.safetensors"), &bytes).unwrap();
    let spec = ModelSpec {
        format: MODEL_FORMAT.into(),
        format_version: MODEL_FORMAT_VERSION,
        architecture: arch.clone(),
        features: FeatureSpec::new(
            domain,
            EmbeddingSpec {
                model: table.model.clone(),
                dim: table.dim,
                script: table.script.clone(),
                table_sha256: table.sha256.clone(),
            },
            layout.clone(),
        ),
        vocabulary: table.names.clone(),
        normaliser,
        training: serde_json::json!({"bench": true}),
        data: vec![],
        metrics: serde_json::json!({}),
        parent: None,
        weights_sha256: hex::encode(Sha256::digest(&bytes)),
        created_by: "bench_gnn".into(),
    };
    spec.write(dir.path()).unwrap();
    let mut est = Estimator::load(dir.path()).unwrap();
    est.set_threads(threads as usize);
    let mut rounds = Vec::new();
    for _ in 0..5 {
        let t = Instant::now();
        for b in &batches {
            let graphs: Vec<EncodedGraph> = b.iter().map(|&i| encoded[i].clone()).collect();
            let _ = est.forward_graphs(&graphs);
        }
        rounds.push(count as f64 / t.elapsed().as_secs_f64());
    }
    let native_gps = median(rounds);
    let mut single = Vec::new();
    for g in encoded.iter().take(100) {
        let t = Instant::now();
        let _ = est.forward(&GraphBatch::collate([g]));
        single.push(t.elapsed().as_secs_f64() * 1e3);
    }
    let nodes: usize = encoded.iter().map(|g| g.nodes()).sum();
    let edges: usize = encoded.iter().map(|g| g.sources.len()).sum();
    println!(
        "{}",
        serde_json::json!({
            "graphs": count,
            "mean_nodes": nodes as f64 / count as f64,
            "mean_edges": edges as f64 / count as f64,
            "input_dim": layout.input_dim(),
            "hidden": arch.hidden,
            "threads": threads,
            "train_graphs_per_s": train_gps,
            "tch_infer_graphs_per_s": tch_infer_gps,
            "native_infer_graphs_per_s": native_gps,
            "native_single_ms": median(single),
        })
    );
}
