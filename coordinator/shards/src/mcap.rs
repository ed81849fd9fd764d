//! MCAP logs: the environments, each state's scene graph, each plan and each label as JSON
//! messages on the topics of [`foresight_schema::record::topics`], each channel with the
//! JSON Schema of its message type (so the `mcap` Python package and Foxglove can read them),
//! zstd-compressed chunks. Message log times are sequence numbers, not clock readings, so the
//! same records give the same bytes.
use crate::ShardError;
use foresight_schema::record::topics;
use foresight_schema::{
    Environment, LabelMessage, PlanMessage, Record, RecordId, SceneGraphMessage,
};
use mcap::records::MessageHeader;
use mcap::{Compression, WriteOptions};
use std::collections::{BTreeMap, HashMap};
use std::io::Cursor;
use std::path::Path;

/// What one log holds.
#[derive(Debug, Clone, PartialEq)]
pub struct Log {
    /// The environments, in the order logged.
    pub environments: Vec<Environment>,
    /// The records, in the order their labels were logged.
    pub records: Vec<Record>,
}

fn channel<T: schemars::JsonSchema>(
    w: &mut mcap::Writer<Cursor<Vec<u8>>>,
    topic: &str,
    name: &str,
) -> u16 {
    let schema = serde_json::to_vec(&schemars::schema_for!(T)).expect("schemas serialise");
    let id = w
        .add_schema(name, "jsonschema", &schema)
        .expect("in-memory schema");
    w.add_channel(id, topic, "json", &BTreeMap::new())
        .expect("in-memory channel")
}

/// A log's bytes: the environments first, then per record its scene graph, plans and label.
pub fn log_bytes(environments: &[&Environment], records: &[Record]) -> Vec<u8> {
    let options = WriteOptions::new()
        .compression(Some(Compression::Zstd))
        .compression_threads(0)
        .profile("foresight");
    let mut w = options
        .create(Cursor::new(Vec::new()))
        .expect("in-memory writer");
    let env_ch = channel::<Environment>(&mut w, topics::ENVIRONMENT, "foresight.Environment");
    let graph_ch =
        channel::<SceneGraphMessage>(&mut w, topics::SCENE_GRAPH, "foresight.SceneGraphMessage");
    let plan_ch = channel::<PlanMessage>(&mut w, topics::PLAN, "foresight.PlanMessage");
    let label_ch = channel::<LabelMessage>(&mut w, topics::LABEL, "foresight.LabelMessage");
    let mut sequence = 0u32;
    let mut put = |w: &mut mcap::Writer<Cursor<Vec<u8>>>, channel_id: u16, data: Vec<u8>| {
        let header = MessageHeader {
            channel_id,
            sequence,
            log_time: sequence as u64,
            publish_time: sequence as u64,
        };
        sequence += 1;
        w.write_to_known_channel(&header, &data)
            .expect("in-memory message");
    };
    for env in environments {
        put(&mut w, env_ch, serde_json::to_vec(env).expect("serialise"));
    }
    for r in records {
        let (graph, plans, label) = r.to_messages();
        put(
            &mut w,
            graph_ch,
            serde_json::to_vec(&graph).expect("serialise"),
        );
        for p in plans {
            put(&mut w, plan_ch, serde_json::to_vec(&p).expect("serialise"));
        }
        put(
            &mut w,
            label_ch,
            serde_json::to_vec(&label).expect("serialise"),
        );
    }
    w.finish().expect("in-memory finish");
    w.into_inner().into_inner()
}

/// Writes a log atomically; returns its SHA-256.
pub fn write_log(
    path: &Path,
    environments: &[&Environment],
    records: &[Record],
) -> Result<String, ShardError> {
    let bytes = log_bytes(environments, records);
    foresight_schema::io::write_bytes_atomic(path, &bytes)?;
    Ok(crate::sha256_hex(&bytes))
}

fn decode<T: serde::de::DeserializeOwned>(
    path: &Path,
    topic: &str,
    data: &[u8],
) -> Result<T, ShardError> {
    serde_json::from_slice(data)
        .map_err(|e| ShardError::corrupt(path, format!("a {topic} message: {e}")))
}

/// Reads a log back; a truncated or corrupt file (bad magic, CRC, chunk, JSON) or a record
/// with missing messages is a [`ShardError::Corrupt`] naming the file.
pub fn read_log(path: &Path) -> Result<Log, ShardError> {
    let bytes = crate::read_file(path)?;
    let stream = mcap::MessageStream::new(&bytes)
        .map_err(|e| ShardError::corrupt(path, format!("not a readable MCAP file: {e}")))?;
    let mut environments = Vec::new();
    let mut graphs: HashMap<RecordId, SceneGraphMessage> = HashMap::new();
    let mut plans: HashMap<RecordId, Vec<PlanMessage>> = HashMap::new();
    let mut records = Vec::new();
    for message in stream {
        let message = message.map_err(|e| ShardError::corrupt(path, format!("MCAP: {e}")))?;
        let topic = message.channel.topic.as_str();
        match topic {
            topics::ENVIRONMENT => environments.push(decode(path, topic, &message.data)?),
            topics::SCENE_GRAPH => {
                let g: SceneGraphMessage = decode(path, topic, &message.data)?;
                graphs.insert(g.id.clone(), g);
            }
            topics::PLAN => {
                let p: PlanMessage = decode(path, topic, &message.data)?;
                plans.entry(p.id.clone()).or_default().push(p);
            }
            topics::LABEL => {
                let l: LabelMessage = decode(path, topic, &message.data)?;
                let g = graphs.remove(&l.id).ok_or_else(|| {
                    ShardError::corrupt(
                        path,
                        format!("label of {:?} without its scene graph", l.id),
                    )
                })?;
                let p = plans.remove(&l.id).unwrap_or_default();
                records.push(
                    Record::from_messages(g, p, l).map_err(|e| ShardError::corrupt(path, e))?,
                );
            }
            other => return Err(ShardError::corrupt(path, format!("unknown topic {other}"))),
        }
    }
    if let Some(id) = graphs.keys().next() {
        return Err(ShardError::corrupt(
            path,
            format!("scene graph of {id:?} without its label"),
        ));
    }
    Ok(Log {
        environments,
        records,
    })
}
