//! The committed embedding table covers every name a scene graph can carry, and it is what
//! scripts/make-vocab.sh says it is.
use foresight_gnn::{EmbeddingTable, GnnError};
use foresight_world::scene_graph::{scene_graph, vocabulary};
use std::collections::BTreeSet;
use std::path::PathBuf;

fn shared() -> PathBuf {
    std::env::var_os("FORESIGHT_SHARED")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared"))
}

#[test]
fn the_table_is_minilm_and_covers_the_vocabulary() {
    let table = EmbeddingTable::builtin();
    assert_eq!(table.model, "sentence-transformers/all-MiniLM-L6-v2");
    assert_eq!(table.dim, 384);
    assert_eq!(table.script, "scripts/make-vocab.sh");
    let missing: Vec<String> = vocabulary()
        .into_iter()
        .filter(|n| !table.contains(n))
        .collect();
    assert!(
        missing.is_empty(),
        "names without embeddings: {missing:?}; run scripts/make-vocab.sh"
    );
    // MiniLM's sentence embeddings are L2-normalised, and distinct names differ.
    for name in &table.names {
        let v = table.get(name).unwrap();
        let norm: f32 = v.iter().map(|x| x * x).sum::<f32>().sqrt();
        assert!((norm - 1.0).abs() < 1e-3, "{name}: norm {norm}");
    }
    let a = table.get("mug").unwrap();
    let b = table.get("cup").unwrap();
    let c = table.get("dishwasher").unwrap();
    let dot = |x: &[f32], y: &[f32]| x.iter().zip(y).map(|(p, q)| p * q).sum::<f32>();
    assert!(dot(a, b) > dot(a, c), "mug is nearer cup than dishwasher");
    assert!(matches!(
        table.get("flux capacitor"),
        Err(GnnError::UnknownName { .. })
    ));
}

#[test]
fn the_vocabulary_covers_generated_and_imported_graphs() {
    let vocab: BTreeSet<String> = vocabulary().into_iter().collect();
    let mut envs = Vec::new();
    for seed in 0..4 {
        let large = foresight_world::restaurant::RestaurantSettings::large();
        envs.push(
            foresight_world::restaurant::generate(
                seed,
                large,
                foresight_world::restaurant::LayoutSource::Procedural,
            )
            .unwrap(),
        );
        envs.push(
            foresight_world::home::generate(
                seed,
                foresight_world::home::HomeSettings { rooms: Some(14) },
            )
            .unwrap(),
        );
    }
    let houses = shared().join("data/procthor/houses");
    for entry in std::fs::read_dir(&houses).unwrap().take(10) {
        let path = entry.unwrap().path();
        if let Ok((env, _)) = foresight_world::procthor::import(&path, 0, 0) {
            envs.push(env);
        }
    }
    assert!(
        envs.len() > 8,
        "no ProcTHOR house imported from {}",
        houses.display()
    );
    for env in &envs {
        let state = foresight_world::states::random_state(env, 1).unwrap();
        for node in scene_graph(env, &state).nodes {
            assert!(
                vocab.contains(&node.name),
                "{:?} not in the vocabulary",
                node.name
            );
        }
    }
}
