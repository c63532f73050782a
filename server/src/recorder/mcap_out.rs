//! The MCAP file of one trial: the channels of [`tandem_core::foxglove::channels`]
//! (one JSON channel per signal group, `/events`, and Foxglove's `/tf`,
//! `/scene` and `/log`, the same as the live Foxglove stream), the
//! parameters and the trial's facts as MCAP metadata (plain string
//! values).
//!
//! Every chunk holds at least one message: Lichtblick and
//! Foxglove take the smallest chunk start time as the file's start, and a
//! chunk of only schemas and channels starts at 0 (a timeline of 57
//! years). So the metadata is written first (a metadata record ends the
//! open chunk), the schemas and channels are registered right before the
//! first message, in the chunk that message opens, and a flush ends the
//! chunk only when one is open (the writer opens a chunk with a record, so
//! a flush with nothing new since the last one writes no chunk).

use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;

use mcap::McapResult;
use mcap::records::{MessageHeader, Metadata};
use tandem_core::params::Params;
use tandem_core::telemetry::TelemetryRecord;

use tandem_core::foxglove::channels::scene::{SceneEncoder, SceneGeometry, SceneMessages};
use tandem_core::foxglove::channels::signals::encode_record;
use tandem_core::foxglove::channels::{COUNT, EVENTS, LOG, SCENE, TF, channels, encode_log};
use tandem_core::trial::recording::TrialEvent;

use crate::recorder::TrialMeta;

/// The MCAP writer of an open trial.
pub struct McapOut {
    writer: mcap::Writer<BufWriter<File>>,
    /// Registered with the first message (see the module's docs).
    channel_ids: Option<[u16; COUNT]>,
    sequence: u32,
    start_unix_ns: u64,
    scratch: [Vec<u8>; 5],
    scene: SceneEncoder,
    scene_scratch: SceneMessages,
}

impl std::fmt::Debug for McapOut {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("McapOut")
            .field("sequence", &self.sequence)
            .finish_non_exhaustive()
    }
}

/// A JSON value as a metadata value: strings bare, others as JSON text.
fn plain(v: &serde_json::Value) -> String {
    match v {
        serde_json::Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

/// The `params` metadata: every parameter, its value as plain text
/// (`0.5`, `true`, `variable`).
#[must_use]
pub fn params_metadata(params: &Params) -> BTreeMap<String, String> {
    match serde_json::to_value(params) {
        Ok(serde_json::Value::Object(m)) => m.into_iter().map(|(k, v)| (k, plain(&v))).collect(),
        _ => BTreeMap::new(),
    }
}

impl McapOut {
    /// Starts the MCAP file of the trial `name` in `file`: header and
    /// metadata; no chunk yet.
    ///
    /// # Errors
    /// A write failed.
    pub fn create(file: File, name: &str, meta: &TrialMeta) -> McapResult<Self> {
        let trial = BTreeMap::from([
            ("name".to_owned(), name.to_owned()),
            ("backend".to_owned(), meta.backend.to_owned()),
            ("kind".to_owned(), meta.kind.to_owned()),
            ("shadow".to_owned(), meta.shadow.to_string()),
            ("start_unix_ns".to_owned(), meta.start_unix_ns.to_string()),
            (
                "tandem_version".to_owned(),
                env!("CARGO_PKG_VERSION").to_owned(),
            ),
        ]);
        Self::create_with(file, trial, &meta.params, meta.start_unix_ns)
    }

    /// Starts the MCAP file in `file` with the metadata `trial` (plain
    /// strings) and `params`, log times from `start_unix_ns`.
    ///
    /// # Errors
    /// A write failed.
    pub fn create_with(
        file: File,
        trial: BTreeMap<String, String>,
        params: &Params,
        start_unix_ns: u64,
    ) -> McapResult<Self> {
        let mut writer = mcap::WriteOptions::new()
            .profile("")
            .library(concat!("tandem ", env!("CARGO_PKG_VERSION")))
            .create(BufWriter::new(file))?;
        // Metadata records end the open chunk: written before any.
        writer.write_metadata(&Metadata {
            name: "params".into(),
            metadata: params_metadata(params),
        })?;
        writer.write_metadata(&Metadata {
            name: "trial".into(),
            metadata: trial,
        })?;
        Ok(Self {
            writer,
            channel_ids: None,
            sequence: 0,
            start_unix_ns,
            scratch: Default::default(),
            scene: SceneEncoder::new(SceneGeometry::default()),
            scene_scratch: SceneMessages::default(),
        })
    }

    /// The channel ids, registering schemas and channels on first use: the
    /// caller writes a message right after, into the same chunk.
    fn ids(&mut self) -> McapResult<[u16; COUNT]> {
        if let Some(ids) = self.channel_ids {
            return Ok(ids);
        }
        let mut ids = [0u16; COUNT];
        for (id, c) in ids.iter_mut().zip(channels()) {
            let schema =
                self.writer
                    .add_schema(c.schema_name, "jsonschema", c.schema.as_bytes())?;
            *id = self
                .writer
                .add_channel(schema, c.topic, "json", &BTreeMap::new())?;
        }
        self.channel_ids = Some(ids);
        Ok(ids)
    }

    /// The MCAP log time (ns since the Unix epoch) of trial time `t_s`.
    fn log_time(&self, t_s: f64) -> u64 {
        // Rounded: a grid time's nanoseconds are whole (0.006 s is
        // 5999999.999… ns as a product of floats).
        let offset = (t_s.max(0.0) * 1e9).round() as u64;
        self.start_unix_ns.saturating_add(offset)
    }

    fn message(&mut self, channel_id: u16, log_time: u64, data: &[u8]) -> McapResult<()> {
        self.sequence = self.sequence.wrapping_add(1);
        let header = MessageHeader {
            channel_id,
            sequence: self.sequence,
            log_time,
            publish_time: log_time,
        };
        self.writer.write_to_known_channel(&header, data)
    }

    /// One record at trial time `t_s`: a message on each of the five
    /// record channels, and the scene's messages when due.
    ///
    /// # Errors
    /// A write failed.
    pub fn write_record(&mut self, r: &TelemetryRecord, t_s: f64) -> McapResult<()> {
        let ids = self.ids()?;
        let mut scratch = std::mem::take(&mut self.scratch);
        let mut scene = std::mem::take(&mut self.scene_scratch);
        for b in scratch
            .iter_mut()
            .chain(&mut scene.transforms)
            .chain([&mut scene.scene])
        {
            b.clear();
        }
        encode_record(r, t_s, &mut scratch);
        let log_time = self.log_time(t_s);
        let due = self.scene.step(r, log_time, &mut scene);
        let mut result = Ok(());
        let record = scratch.iter().zip(ids);
        let tf = scene
            .transforms
            .iter()
            .filter(|_| due.tf)
            .map(|d| (d, ids[TF]));
        let drawn = std::iter::once(&scene.scene)
            .filter(|_| due.scene)
            .map(|d| (d, ids[SCENE]));
        for (data, id) in record.chain(tf).chain(drawn) {
            result = self.message(id, log_time, data);
            if result.is_err() {
                break;
            }
        }
        self.scratch = scratch;
        self.scene_scratch = scene;
        result
    }

    /// An event on `/events` (its JSON, `json`) and as a line on `/log`.
    ///
    /// # Errors
    /// A write failed.
    pub fn write_event(&mut self, e: &TrialEvent, json: &[u8]) -> McapResult<()> {
        let ids = self.ids()?;
        let log_time = self.log_time(e.t);
        self.message(ids[EVENTS], log_time, json)?;
        self.message(ids[LOG], log_time, &encode_log(e, log_time))
    }

    /// Ends the open chunk, if any, and flushes the file; writes no chunk
    /// when nothing was written since the last flush.
    ///
    /// # Errors
    /// A write failed.
    pub fn flush(&mut self) -> McapResult<()> {
        self.writer.flush()
    }

    /// The summary and footer.
    ///
    /// # Errors
    /// A write failed.
    pub fn finish(&mut self) -> McapResult<()> {
        self.writer.finish().map(drop)
    }
}

#[cfg(test)]
mod tests {
    use tandem_core::control::ControlMode;

    use super::*;
    use tandem_core::foxglove::channels::encode_event;

    /// A start that is not a round number, as a live trial's is.
    const START_NS: u64 = 1_765_000_000_123_456_789;

    fn rec(k: u64) -> TelemetryRecord {
        TelemetryRecord {
            seq: k,
            t: k as f64 * 0.002,
            dt: 0.002,
            control: ControlMode::Running,
            ..TelemetryRecord::default()
        }
    }

    fn create(file: File) -> McapOut {
        let trial = BTreeMap::from([("backend".to_owned(), "sim".to_owned())]);
        McapOut::create_with(file, trial, &Params::default(), START_NS).expect("mcap")
    }

    /// A trial written as the recorder writes one: records, events, a
    /// flush every so often, flushes with nothing new (the recorder's idle
    /// timeout), then the summary.
    fn written(path: &std::path::Path) -> Vec<u8> {
        let file = File::create(path).expect("create");
        let mut out = create(file);
        // Idle flushes before the first message: no chunk.
        out.flush().expect("flush");
        out.flush().expect("flush");
        for k in 0..300 {
            out.write_record(&rec(k), k as f64 * 0.002).expect("record");
            if k == 10 {
                let e = tandem_core::trial::recording::TrialEvent::new(k, 0.02, "start");
                out.write_event(&e, &encode_event(&e)).expect("event");
            }
            if k % 100 == 99 {
                out.flush().expect("flush");
                out.flush().expect("flush with nothing new");
            }
        }
        out.finish().expect("finish");
        std::fs::read(path).expect("read")
    }

    fn scratch(name: &str) -> std::path::PathBuf {
        let dir = std::env::temp_dir().join(format!("tandem-mcap-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).expect("dir");
        dir
    }

    #[test]
    fn every_chunk_holds_a_message_and_the_first_starts_the_file() {
        let dir = scratch("chunks");
        let bytes = written(&dir.join("t.mcap"));
        let summary = mcap::Summary::read(&bytes)
            .expect("summary")
            .expect("a finished file has one");
        let messages: Vec<_> = mcap::MessageStream::new(&bytes)
            .expect("stream")
            .collect::<Result<_, _>>()
            .expect("every message");
        // Five record channels a tick, the transforms every 10th tick (two
        // each), the scene every 50th, the event on /events and /log.
        assert_eq!(messages.len(), 300 * 5 + 30 * 2 + 6 + 2);
        let first = messages[0].log_time;
        assert_eq!(first, START_NS, "the first record is at trial time 0");
        assert_eq!(
            messages.iter().map(|m| m.log_time).min(),
            Some(first),
            "no message before the first"
        );
        // Three flushes with messages before each: three chunks. The
        // flushes with nothing new and `finish` wrote none.
        let chunks = &summary.chunk_indexes;
        assert_eq!(chunks.len(), 3, "{chunks:#?}");
        for (i, c) in chunks.iter().enumerate() {
            let n = summary
                .stream_chunk(&bytes, c)
                .expect("chunk")
                .filter(Result::is_ok)
                .count();
            assert!(n > 0, "chunk {i} holds no message: {c:?}");
            assert!(!c.message_index_offsets.is_empty(), "chunk {i}: {c:?}");
            assert!(c.message_start_time >= START_NS, "chunk {i}: {c:?}");
        }
        let start = chunks.iter().map(|c| c.message_start_time).min();
        assert_eq!(start, Some(first), "the file starts at its first message");
        let stats = summary.stats.as_ref().expect("statistics");
        assert_eq!(stats.chunk_count, 3);
        assert_eq!(stats.message_start_time, first);
        assert_eq!(summary.channels.len(), COUNT);
        assert_eq!(summary.schemas.len(), COUNT);
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn metadata_values_are_plain_strings() {
        let dir = scratch("metadata");
        let bytes = written(&dir.join("t.mcap"));
        let summary = mcap::Summary::read(&bytes).expect("summary").expect("one");
        let mut by_name = BTreeMap::new();
        for index in &summary.metadata_indexes {
            let m = mcap::read::metadata(&bytes, index).expect("metadata");
            by_name.insert(m.name.clone(), m.metadata);
        }
        let params = &by_name["params"];
        assert_eq!(params["damping_mode"], "variable");
        assert_eq!(params["bap"], "true");
        assert!(params["k1"].parse::<f64>().is_ok(), "{params:?}");
        assert_eq!(by_name["trial"]["backend"], "sim");
        for (name, m) in &by_name {
            for (k, v) in m {
                assert!(!v.starts_with('"'), "{name}.{k} = {v}");
            }
        }
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn an_unfinished_file_has_no_chunk_without_messages() {
        // Killed after a flush: no summary, the chunks as they are on disk.
        let dir = scratch("unfinished");
        let path = dir.join("t.mcap");
        let mut out = create(File::create(&path).expect("create"));
        for k in 0..50 {
            out.write_record(&rec(k), k as f64 * 0.002).expect("record");
        }
        out.flush().expect("flush");
        out.flush().expect("flush");
        std::mem::forget(out);
        let bytes = std::fs::read(&path).expect("read");
        let mut chunks = 0;
        for record in mcap::read::LinearReader::new_with_options(
            &bytes,
            mcap::read::Options::IgnoreEndMagic.into(),
        )
        .expect("reader")
        {
            if let Ok(mcap::records::Record::Chunk { header, .. }) = record {
                chunks += 1;
                assert_eq!(header.message_start_time, START_NS, "{header:?}");
            }
        }
        assert_eq!(chunks, 1);
        let _ = std::fs::remove_dir_all(&dir);
    }
}
