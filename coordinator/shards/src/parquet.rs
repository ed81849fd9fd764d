//! Parquet training shards: one row per record, columns as in
//! [`foresight_schema::record::PARQUET_COLUMNS`], zstd-compressed, one row group.
use crate::ShardError;
use arrow_array::builder::{
    Float64Builder, ListBuilder, StringBuilder, UInt32Builder, UInt64Builder,
};
use arrow_array::{
    Array, ArrayRef, Float64Array, ListArray, RecordBatch, StringArray, UInt32Array, UInt64Array,
};
use arrow_schema::{DataType, Field, Schema};
use foresight_schema::record::PARQUET_COLUMNS;
use foresight_schema::{Edge, Node, NodeKind, Record, RecordId, SceneGraph, State, TaskLabel};
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
use parquet::arrow::ArrowWriter;
use parquet::basic::{Compression, ZstdLevel};
use parquet::file::properties::WriterProperties;
use std::path::Path;
use std::sync::Arc;

fn list_of(item: DataType) -> DataType {
    DataType::List(Arc::new(Field::new("item", item, true)))
}

fn data_type(arrow: &str) -> DataType {
    let base = arrow.split(' ').next().unwrap_or(arrow);
    match base {
        "utf8" => DataType::Utf8,
        "uint32" => DataType::UInt32,
        "uint64" => DataType::UInt64,
        "float64" => DataType::Float64,
        "list<utf8>" => list_of(DataType::Utf8),
        "list<uint32>" => list_of(DataType::UInt32),
        "list<uint64>" => list_of(DataType::UInt64),
        "list<float64>" => list_of(DataType::Float64),
        other => unreachable!("PARQUET_COLUMNS names an unknown type {other}"),
    }
}

/// The Arrow schema of a shard, derived from [`PARQUET_COLUMNS`].
pub fn arrow_schema() -> Schema {
    Schema::new(
        PARQUET_COLUMNS
            .iter()
            .map(|(name, ty)| Field::new(*name, data_type(ty), false))
            .collect::<Vec<_>>(),
    )
}

/// The serde name of a unit enum variant (`room`, `restaurant`).
fn serde_name(k: impl serde::Serialize) -> String {
    serde_json::to_value(k)
        .ok()
        .and_then(|v| v.as_str().map(str::to_owned))
        .unwrap_or_default()
}

fn strings<'a>(records: &'a [Record], f: impl Fn(&'a Record) -> String) -> ArrayRef {
    Arc::new(StringArray::from_iter_values(records.iter().map(f)))
}

fn string_lists<'a, I: IntoIterator<Item = String>>(
    records: &'a [Record],
    f: impl Fn(&'a Record) -> I,
) -> ArrayRef {
    let mut b = ListBuilder::new(StringBuilder::new());
    for r in records {
        for s in f(r) {
            b.values().append_value(s);
        }
        b.append(true);
    }
    Arc::new(b.finish())
}

macro_rules! numeric_lists {
    ($name:ident, $builder:ty, $t:ty) => {
        fn $name<'a, I: IntoIterator<Item = $t>>(
            records: &'a [Record],
            f: impl Fn(&'a Record) -> I,
        ) -> ArrayRef {
            let mut b = ListBuilder::new(<$builder>::new());
            for r in records {
                for v in f(r) {
                    b.values().append_value(v);
                }
                b.append(true);
            }
            Arc::new(b.finish())
        }
    };
}
numeric_lists!(u32_lists, UInt32Builder, u32);
numeric_lists!(u64_lists, UInt64Builder, u64);
numeric_lists!(f64_lists, Float64Builder, f64);

/// The records as one Arrow batch.
pub fn record_batch(records: &[Record]) -> RecordBatch {
    let columns: Vec<ArrayRef> = vec![
        strings(records, |r| r.id.sweep_id.clone()),
        strings(records, |r| r.id.env_id.clone()),
        Arc::new(UInt32Array::from_iter_values(
            records.iter().map(|r| r.id.env_index),
        )),
        Arc::new(UInt32Array::from_iter_values(
            records.iter().map(|r| r.id.state_id),
        )),
        Arc::new(UInt64Array::from_iter_values(
            records.iter().map(|r| r.id.state_seed),
        )),
        Arc::new(Float64Array::from_iter_values(
            records.iter().map(|r| r.label),
        )),
        strings(records, |r| serde_name(r.scene_graph.domain)),
        string_lists(records, |r| r.tasks.iter().map(|t| t.task_id.clone())),
        f64_lists(records, |r| r.tasks.iter().map(|t| t.probability)),
        u64_lists(records, |r| r.tasks.iter().map(|t| t.cost)),
        u64_lists(records, |r| r.tasks.iter().map(|t| t.expanded)),
        u64_lists(records, |r| r.tasks.iter().map(|t| t.generated)),
        string_lists(records, |r| r.tasks.iter().map(|t| t.plan.join("\n"))),
        string_lists(records, |r| r.scene_graph.attribute_names.iter().cloned()),
        string_lists(records, |r| {
            r.scene_graph.nodes.iter().map(|n| serde_name(n.kind))
        }),
        string_lists(records, |r| {
            r.scene_graph.nodes.iter().map(|n| n.entity_id.clone())
        }),
        string_lists(records, |r| {
            r.scene_graph.nodes.iter().map(|n| n.name.clone())
        }),
        f64_lists(records, |r| {
            r.scene_graph.nodes.iter().map(|n| n.position[0])
        }),
        f64_lists(records, |r| {
            r.scene_graph.nodes.iter().map(|n| n.position[1])
        }),
        u32_lists(records, |r| {
            r.scene_graph.nodes.iter().map(|n| n.attributes)
        }),
        u32_lists(records, |r| r.scene_graph.edges.iter().map(|e| e.source)),
        u32_lists(records, |r| r.scene_graph.edges.iter().map(|e| e.target)),
        f64_lists(records, |r| r.scene_graph.edges.iter().map(|e| e.distance)),
        strings(records, |r| {
            serde_json::to_string(&r.state).expect("states serialise")
        }),
    ];
    RecordBatch::try_new(Arc::new(arrow_schema()), columns).expect("columns match the schema")
}

/// A shard's bytes: the records in one zstd-compressed row group.
pub fn shard_bytes(records: &[Record]) -> Vec<u8> {
    let props = WriterProperties::builder()
        .set_compression(Compression::ZSTD(
            ZstdLevel::try_new(3).expect("valid level"),
        ))
        .set_max_row_group_row_count(Some(records.len().max(1)))
        .build();
    let mut out = Vec::new();
    let mut writer = ArrowWriter::try_new(&mut out, Arc::new(arrow_schema()), Some(props))
        .expect("in-memory writer");
    writer
        .write(&record_batch(records))
        .expect("in-memory write");
    writer.close().expect("in-memory close");
    out
}

/// Writes a shard atomically (temporary file, then rename); returns its bytes' SHA-256.
pub fn write_shard(path: &Path, records: &[Record]) -> Result<String, ShardError> {
    let bytes = shard_bytes(records);
    foresight_schema::io::write_bytes_atomic(path, &bytes)?;
    Ok(crate::sha256_hex(&bytes))
}

fn column<'a, T: 'static>(
    batch: &'a RecordBatch,
    path: &Path,
    name: &str,
) -> Result<&'a T, ShardError> {
    batch
        .column_by_name(name)
        .ok_or_else(|| ShardError::corrupt(path, format!("no column {name}")))?
        .as_any()
        .downcast_ref::<T>()
        .ok_or_else(|| ShardError::corrupt(path, format!("column {name} has the wrong type")))
}

fn list_values<T: 'static>(
    batch: &RecordBatch,
    path: &Path,
    name: &str,
    row: usize,
) -> Result<ArrayRef, ShardError> {
    let list: &ListArray = column(batch, path, name)?;
    let values = list.value(row);
    values.as_any().downcast_ref::<T>().ok_or_else(|| {
        ShardError::corrupt(path, format!("column {name} has the wrong item type"))
    })?;
    Ok(values)
}

fn str_list(
    batch: &RecordBatch,
    path: &Path,
    name: &str,
    row: usize,
) -> Result<Vec<String>, ShardError> {
    let v = list_values::<StringArray>(batch, path, name, row)?;
    let a = v.as_any().downcast_ref::<StringArray>().expect("checked");
    Ok((0..a.len()).map(|i| a.value(i).to_owned()).collect())
}

macro_rules! typed_list {
    ($name:ident, $arr:ty, $t:ty) => {
        fn $name(
            batch: &RecordBatch,
            path: &Path,
            name: &str,
            row: usize,
        ) -> Result<Vec<$t>, ShardError> {
            let v = list_values::<$arr>(batch, path, name, row)?;
            let a = v.as_any().downcast_ref::<$arr>().expect("checked");
            Ok(a.values().iter().copied().collect())
        }
    };
}
typed_list!(u32_list, UInt32Array, u32);
typed_list!(u64_list, UInt64Array, u64);
typed_list!(f64_list, Float64Array, f64);

fn same_len(path: &Path, row: usize, what: &str, lens: &[usize]) -> Result<(), ShardError> {
    if lens.windows(2).any(|w| w[0] != w[1]) {
        return Err(ShardError::corrupt(
            path,
            format!("row {row}: the {what} columns have different lengths {lens:?}"),
        ));
    }
    Ok(())
}

/// Rows of one batch back into records.
fn batch_records(batch: &RecordBatch, path: &Path) -> Result<Vec<Record>, ShardError> {
    let sweep: &StringArray = column(batch, path, "sweep_id")?;
    let env: &StringArray = column(batch, path, "env_id")?;
    let env_index: &UInt32Array = column(batch, path, "env_index")?;
    let state_id: &UInt32Array = column(batch, path, "state_id")?;
    let seed: &UInt64Array = column(batch, path, "state_seed")?;
    let label: &Float64Array = column(batch, path, "label")?;
    let domain: &StringArray = column(batch, path, "domain")?;
    let state_json: &StringArray = column(batch, path, "state_json")?;
    let mut out = Vec::with_capacity(batch.num_rows());
    for row in 0..batch.num_rows() {
        let ids = str_list(batch, path, "task_ids", row)?;
        let probabilities = f64_list(batch, path, "task_probabilities", row)?;
        let costs = u64_list(batch, path, "task_costs", row)?;
        let expanded = u64_list(batch, path, "task_expanded", row)?;
        let generated = u64_list(batch, path, "task_generated", row)?;
        let plans = str_list(batch, path, "task_plans", row)?;
        same_len(
            path,
            row,
            "task",
            &[
                ids.len(),
                probabilities.len(),
                costs.len(),
                expanded.len(),
                generated.len(),
                plans.len(),
            ],
        )?;
        let tasks = (0..ids.len())
            .map(|i| TaskLabel {
                task_id: ids[i].clone(),
                probability: probabilities[i],
                cost: costs[i],
                plan: if plans[i].is_empty() {
                    vec![]
                } else {
                    plans[i].split('\n').map(str::to_owned).collect()
                },
                expanded: expanded[i],
                generated: generated[i],
            })
            .collect();
        let kinds = str_list(batch, path, "node_kinds", row)?;
        let entity_ids = str_list(batch, path, "node_entity_ids", row)?;
        let names = str_list(batch, path, "node_names", row)?;
        let xs = f64_list(batch, path, "node_x", row)?;
        let ys = f64_list(batch, path, "node_y", row)?;
        let attributes = u32_list(batch, path, "node_attributes", row)?;
        same_len(
            path,
            row,
            "node",
            &[
                kinds.len(),
                entity_ids.len(),
                names.len(),
                xs.len(),
                ys.len(),
                attributes.len(),
            ],
        )?;
        let mut nodes = Vec::with_capacity(kinds.len());
        for i in 0..kinds.len() {
            let kind: NodeKind =
                serde_json::from_value(serde_json::Value::String(kinds[i].clone())).map_err(
                    |_| ShardError::corrupt(path, format!("row {row}: node kind {:?}", kinds[i])),
                )?;
            nodes.push(Node {
                kind,
                entity_id: entity_ids[i].clone(),
                name: names[i].clone(),
                position: [xs[i], ys[i]],
                attributes: attributes[i],
            });
        }
        let sources = u32_list(batch, path, "edge_sources", row)?;
        let targets = u32_list(batch, path, "edge_targets", row)?;
        let distances = f64_list(batch, path, "edge_distances", row)?;
        same_len(
            path,
            row,
            "edge",
            &[sources.len(), targets.len(), distances.len()],
        )?;
        let edges = (0..sources.len())
            .map(|i| Edge {
                source: sources[i],
                target: targets[i],
                distance: distances[i],
            })
            .collect();
        let domain =
            serde_json::from_value(serde_json::Value::String(domain.value(row).to_owned()))
                .map_err(|_| {
                    ShardError::corrupt(path, format!("row {row}: domain {:?}", domain.value(row)))
                })?;
        let state: State = serde_json::from_str(state_json.value(row))
            .map_err(|e| ShardError::corrupt(path, format!("row {row}: state_json: {e}")))?;
        out.push(Record {
            id: RecordId {
                sweep_id: sweep.value(row).to_owned(),
                env_id: env.value(row).to_owned(),
                env_index: env_index.value(row),
                state_id: state_id.value(row),
                state_seed: seed.value(row),
            },
            label: label.value(row),
            tasks,
            state,
            scene_graph: SceneGraph {
                schema_version: foresight_schema::SCHEMA_VERSION,
                domain,
                attribute_names: str_list(batch, path, "attribute_names", row)?,
                nodes,
                edges,
            },
        });
    }
    Ok(out)
}

/// Reads a shard's records; a truncated or foreign file is a [`ShardError::Corrupt`] naming it.
pub fn read_shard(path: &Path) -> Result<Vec<Record>, ShardError> {
    let bytes = crate::read_file(path)?;
    read_shard_bytes(path, bytes)
}

/// Reads a shard from bytes already in memory (`path` names it in errors).
pub fn read_shard_bytes(path: &Path, bytes: Vec<u8>) -> Result<Vec<Record>, ShardError> {
    let reader = ParquetRecordBatchReaderBuilder::try_new(bytes::Bytes::from(bytes))
        .map_err(|e| ShardError::corrupt(path, format!("not a readable Parquet file: {e}")))?
        .build()
        .map_err(|e| ShardError::corrupt(path, e))?;
    let mut out = Vec::new();
    for batch in reader {
        let batch = batch.map_err(|e| ShardError::corrupt(path, e))?;
        out.extend(batch_records(&batch, path)?);
    }
    Ok(out)
}
