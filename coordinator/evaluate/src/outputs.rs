//! Writing an evaluation's files, each to a temporary name then renamed.
use crate::summary::{markdown, Summary};
use crate::{EnvResult, EvalError};
use arrow_array::{
    ArrayRef, BooleanArray, Float64Array, RecordBatch, StringArray, UInt32Array, UInt64Array,
};
use arrow_schema::{DataType, Field, Schema};
use foresight_render::plot::{Chart, Mark, Series};
use parquet::arrow::ArrowWriter;
use parquet::basic::{Compression, ZstdLevel};
use parquet::file::properties::WriterProperties;
use std::path::Path;
use std::sync::Arc;

/// The executions file.
pub const EXECUTIONS_FILE: &str = "executions.parquet";

fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), EvalError> {
    let err = |e: std::io::Error| EvalError::Output {
        path: path.to_path_buf(),
        message: e.to_string(),
    };
    let tmp = path.with_extension("tmp");
    std::fs::write(&tmp, bytes).map_err(err)?;
    std::fs::rename(&tmp, path).map_err(err)
}

/// `executions.parquet`: one row per task execution.
pub fn executions_parquet(results: &[EnvResult]) -> Result<Vec<u8>, String> {
    let rows: Vec<(&EnvResult, &foresight_anticipate::evaluate::Execution)> = results
        .iter()
        .filter_map(|r| r.executions.as_ref().ok().map(|ex| (r, ex)))
        .flat_map(|(r, ex)| ex.iter().map(move |e| (r, e)))
        .collect();
    let schema = Arc::new(Schema::new(vec![
        Field::new("approach", DataType::Utf8, false),
        Field::new("env_index", DataType::UInt32, false),
        Field::new("env_id", DataType::Utf8, false),
        Field::new("sequence_index", DataType::UInt32, false),
        Field::new("task_id", DataType::Utf8, false),
        Field::new("cost", DataType::UInt64, false),
        Field::new("prep_cost", DataType::UInt64, false),
        Field::new("prep_complete", DataType::Boolean, true),
        Field::new("prep_declined", DataType::Boolean, true),
        Field::new("planning_ms", DataType::Float64, false),
        Field::new("candidates", DataType::UInt32, false),
        Field::new("planned", DataType::UInt32, false),
    ]));
    let columns: Vec<ArrayRef> = vec![
        Arc::new(StringArray::from_iter_values(
            rows.iter().map(|(_, e)| e.approach.as_str()),
        )),
        Arc::new(UInt32Array::from_iter_values(
            rows.iter().map(|(r, _)| r.env_index as u32),
        )),
        Arc::new(StringArray::from_iter_values(
            rows.iter().map(|(r, _)| r.env_id.as_str()),
        )),
        Arc::new(UInt32Array::from_iter_values(
            rows.iter().map(|(_, e)| e.sequence_index as u32),
        )),
        Arc::new(StringArray::from_iter_values(
            rows.iter().map(|(_, e)| e.task_id.as_str()),
        )),
        Arc::new(UInt64Array::from_iter_values(
            rows.iter().map(|(_, e)| e.cost),
        )),
        Arc::new(UInt64Array::from_iter_values(
            rows.iter().map(|(_, e)| e.prep_cost),
        )),
        Arc::new(BooleanArray::from(
            rows.iter()
                .map(|(_, e)| e.prep_complete)
                .collect::<Vec<Option<bool>>>(),
        )),
        Arc::new(BooleanArray::from(
            rows.iter()
                .map(|(_, e)| e.prep_declined)
                .collect::<Vec<Option<bool>>>(),
        )),
        Arc::new(Float64Array::from_iter_values(
            rows.iter().map(|(_, e)| e.planning_ms),
        )),
        Arc::new(UInt32Array::from_iter_values(
            rows.iter().map(|(_, e)| e.candidates as u32),
        )),
        Arc::new(UInt32Array::from_iter_values(
            rows.iter().map(|(_, e)| e.planned as u32),
        )),
    ];
    let batch = RecordBatch::try_new(schema.clone(), columns).map_err(|e| e.to_string())?;
    let props = WriterProperties::builder()
        .set_compression(Compression::ZSTD(ZstdLevel::default()))
        .build();
    let mut out = Vec::new();
    let mut w = ArrowWriter::try_new(&mut out, schema, Some(props)).map_err(|e| e.to_string())?;
    w.write(&batch).map_err(|e| e.to_string())?;
    w.close().map_err(|e| e.to_string())?;
    Ok(out)
}

/// Writes `executions.parquet`, `summary.json`, `summary.md` and `cost_by_index.png`.
pub fn write_all(dir: &Path, results: &[EnvResult], summary: &Summary) -> Result<(), EvalError> {
    let fail = |file: &str, message: String| EvalError::Output {
        path: dir.join(file),
        message,
    };
    let parquet = executions_parquet(results).map_err(|m| fail(EXECUTIONS_FILE, m))?;
    write_atomic(&dir.join(EXECUTIONS_FILE), &parquet)?;
    let json = serde_json::to_string_pretty(summary).expect("a summary serialises") + "\n";
    write_atomic(&dir.join("summary.json"), json.as_bytes())?;
    write_atomic(&dir.join("summary.md"), markdown(summary).as_bytes())?;
    let chart = Chart {
        title: format!("Average cost per task by its index ({})", summary.domain),
        x_label: "task index in the sequence".into(),
        y_label: "average cost of the task".into(),
        series: summary
            .order
            .iter()
            .map(|name| Series {
                name: name.clone(),
                points: summary.cost_by_index[name]
                    .iter()
                    .enumerate()
                    .map(|(k, &c)| ((k + 1) as f64, c))
                    .collect(),
                mark: Mark::Line,
            })
            .collect(),
        diagonal: false,
    };
    let png = chart
        .to_png()
        .map_err(|e| fail("cost_by_index.png", e.to_string()))?;
    write_atomic(&dir.join("cost_by_index.png"), &png)
}
