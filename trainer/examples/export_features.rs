//! Exports the encoded inputs of a run's records as a model sees them, with the native
//! estimator's raw outputs, for `scripts/check-pyg-parity.sh` (PyG loads the same weights).
//! `export_features MODEL_DIR RUN_DIR COUNT OUT.safetensors`
use foresight_gnn::spec::{ModelSpec, VOCABULARY_TENSOR, WEIGHTS_FILE};
use foresight_gnn::{Estimator, GraphBatch, WeightFile};
use safetensors::tensor::{Dtype, TensorView};
use std::path::Path;

fn main() {
    let a: Vec<String> = std::env::args().collect();
    assert!(
        a.len() == 5,
        "usage: export_features MODEL_DIR RUN_DIR COUNT OUT"
    );
    let dir = Path::new(&a[1]);
    let est = Estimator::load(dir).unwrap();
    let spec = ModelSpec::read(dir).unwrap();
    let path = dir.join(WEIGHTS_FILE);
    let mut w = WeightFile::parse(&std::fs::read(&path).unwrap(), &path).unwrap();
    let dim = spec.features.layout.embedding_dim;
    let table = w
        .take(VOCABULARY_TENSOR, &[spec.vocabulary.len(), dim])
        .unwrap();
    let run = Path::new(&a[2]);
    let records = foresight_shards::manifest::Manifest::read(run)
        .unwrap()
        .read_records(run)
        .unwrap();
    let count: usize = a[3].parse().unwrap();
    let encoded: Vec<_> = records
        .iter()
        .take(count)
        .map(|r| est.encoder().encode(&r.scene_graph).unwrap())
        .collect();
    let native = est.forward(&GraphBatch::collate(&encoded));
    let rest_dim = spec.features.layout.rest_dim();
    let (mut x, mut edges, mut attr) = (Vec::new(), Vec::new(), Vec::new());
    let (mut node_ptr, mut edge_ptr) = (vec![0i64], vec![0i64]);
    for g in &encoded {
        for (i, &word) in g.names.iter().enumerate() {
            x.extend_from_slice(&table[word as usize * dim..(word as usize + 1) * dim]);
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
        f(&native),
    );
    let views = vec![
        (
            "x",
            TensorView::new(Dtype::F32, vec![nodes, dim + rest_dim], &xb).unwrap(),
        ),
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
            TensorView::new(Dtype::F32, vec![native.len()], &yb).unwrap(),
        ),
    ];
    std::fs::write(&a[4], safetensors::tensor::serialize(views, None).unwrap()).unwrap();
    eprintln!("{}: {} graphs", a[4], encoded.len());
}
