//! Records survive Parquet and MCAP unchanged; damaged files are reported, naming the file.
use foresight_schema::{
    anticipatory_label, Domain, Edge, Location, Node, NodeKind, ObjectLocation, ObjectState,
    Record, RecordId, SceneGraph, State, TaskLabel, SCHEMA_VERSION,
};
use foresight_shards::{mcap, parquet, ShardError};
use proptest::prelude::*;

fn record(seed: u64, tasks: usize, nodes: usize, plan_len: usize) -> Record {
    let tasks: Vec<TaskLabel> = (0..tasks)
        .map(|i| TaskLabel {
            task_id: format!("task/{i}|{seed}"),
            probability: 1.0 / tasks as f64,
            cost: seed * 7 + i as u64,
            plan: (0..(plan_len + i) % 4)
                .map(|k| format!("(move start c{k})"))
                .collect(),
            expanded: i as u64,
            generated: seed + i as u64,
        })
        .collect();
    let kinds = NodeKind::ALL;
    Record {
        id: RecordId {
            sweep_id: "sweep".into(),
            env_id: format!("env-{seed}"),
            env_index: seed as u32,
            state_id: (seed % 5) as u32,
            state_seed: seed.wrapping_mul(0x9e37_79b9),
        },
        label: anticipatory_label(&tasks),
        tasks,
        state: State {
            schema_version: SCHEMA_VERSION,
            env_id: format!("env-{seed}"),
            objects: vec![ObjectState {
                location: ObjectLocation::In(seed as usize % 3),
                dirty: seed.is_multiple_of(2),
                filled_with: None,
            }],
            robot: Location::Container(1),
            holding: None,
        },
        scene_graph: SceneGraph {
            schema_version: SCHEMA_VERSION,
            domain: if seed.is_multiple_of(2) {
                Domain::Home
            } else {
                Domain::Restaurant
            },
            attribute_names: vec!["dirty".into(), "filled".into()],
            nodes: (0..nodes)
                .map(|i| Node {
                    kind: kinds[i % kinds.len()],
                    entity_id: format!("e{i}"),
                    name: format!("thing {i}"),
                    position: [i as f64 * 1.5, seed as f64 - 0.25],
                    attributes: (i as u32) & 3,
                })
                .collect(),
            edges: (1..nodes)
                .map(|i| Edge {
                    source: 0,
                    target: i as u32,
                    distance: 1.0 - i as f64 / 600.0,
                })
                .collect(),
        },
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]
    #[test]
    fn parquet_and_mcap_round_trip(n in 0usize..6, tasks in 1usize..5, nodes in 1usize..9, plan in 0usize..4) {
        let records: Vec<Record> = (0..n as u64).map(|s| record(s, tasks, nodes, plan)).collect();
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("a.parquet");
        parquet::write_shard(&p, &records).unwrap();
        prop_assert_eq!(&parquet::read_shard(&p).unwrap(), &records);
        let m = dir.path().join("a.mcap");
        mcap::write_log(&m, &[], &records).unwrap();
        let log = mcap::read_log(&m).unwrap();
        prop_assert_eq!(&log.records, &records);
    }
}

#[test]
fn the_same_records_give_the_same_bytes() {
    let records: Vec<Record> = (0..3).map(|s| record(s, 3, 5, 2)).collect();
    assert_eq!(
        parquet::shard_bytes(&records),
        parquet::shard_bytes(&records)
    );
    assert_eq!(
        mcap::log_bytes(&[], &records),
        mcap::log_bytes(&[], &records)
    );
}

#[test]
fn truncated_files_are_errors_naming_the_file() {
    let records: Vec<Record> = (0..4).map(|s| record(s, 3, 5, 2)).collect();
    let dir = tempfile::tempdir().unwrap();
    for (name, bytes) in [
        ("cut.parquet", parquet::shard_bytes(&records)),
        ("cut.mcap", mcap::log_bytes(&[], &records)),
    ] {
        let path = dir.path().join(name);
        std::fs::write(&path, &bytes[..bytes.len() * 2 / 3]).unwrap();
        let err = if name.ends_with("parquet") {
            parquet::read_shard(&path).map(|_| ()).unwrap_err()
        } else {
            mcap::read_log(&path).map(|_| ()).unwrap_err()
        };
        assert!(matches!(err, ShardError::Corrupt { .. }), "{err}");
        assert!(err.to_string().contains(name), "{err}");
    }
}

#[test]
fn a_flipped_byte_in_an_mcap_chunk_is_caught() {
    // Enough records that the middle of the file is inside the (CRC-checked) chunk rather
    // than in the summary section after it.
    let records: Vec<Record> = (0..200).map(|s| record(s, 8, 20, 2)).collect();
    let mut bytes = mcap::log_bytes(&[], &records);
    let mid = bytes.len() / 3;
    bytes[mid] ^= 0x55;
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("flip.mcap");
    std::fs::write(&path, &bytes).unwrap();
    let err = mcap::read_log(&path).unwrap_err();
    assert!(err.to_string().contains("flip.mcap"), "{err}");
}
