//! The MCAP file of one trial: one JSON channel per signal group
//! ([`crate::recorder::channels`]), the parameters and the trial's facts as
//! MCAP metadata (plain string values), `/events` beside the records.
//!
//! Every chunk holds at least one message (issue 13): Lichtblick and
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
use tandem_core::telemetry::TelemetryRecord;

use crate::recorder::TrialMeta;
use crate::recorder::channels::{EVENTS, channels, encode_record};

/// The MCAP writer of an open trial.
pub struct McapOut {
    writer: mcap::Writer<BufWriter<File>>,
    /// Registered with the first message (see the module's docs).
    channel_ids: Option<[u16; 6]>,
    sequence: u32,
    start_unix_ns: u64,
    scratch: [Vec<u8>; 5],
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
pub fn params_metadata(params: &tandem_core::params::Params) -> BTreeMap<String, String> {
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
        let mut writer = mcap::WriteOptions::new()
            .profile("")
            .library(concat!("tandem ", env!("CARGO_PKG_VERSION")))
            .create(BufWriter::new(file))?;
        writer.write_metadata(&Metadata {
            name: "params".into(),
            metadata: params_metadata(&meta.params),
        })?;
        let trial = BTreeMap::from([
            ("name".to_owned(), name.to_owned()),
            ("backend".to_owned(), meta.backend.to_owned()),
            ("start_unix_ns".to_owned(), meta.start_unix_ns.to_string()),
            (
                "tandem_version".to_owned(),
                env!("CARGO_PKG_VERSION").to_owned(),
            ),
        ]);
        writer.write_metadata(&Metadata {
            name: "trial".into(),
            metadata: trial,
        })?;
        Ok(Self {
            writer,
            channel_ids: None,
            sequence: 0,
            start_unix_ns: meta.start_unix_ns,
            scratch: Default::default(),
        })
    }

    /// The channel ids, registering schemas and channels on first use: the
    /// caller writes a message right after, into the same chunk.
    fn ids(&mut self) -> McapResult<[u16; 6]> {
        if let Some(ids) = self.channel_ids {
            return Ok(ids);
        }
        let mut ids = [0u16; 6];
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
        let offset = (t_s.max(0.0) * 1e9) as u64;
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
    /// record channels.
    ///
    /// # Errors
    /// A write failed.
    pub fn write_record(&mut self, r: &TelemetryRecord, t_s: f64) -> McapResult<()> {
        let ids = self.ids()?;
        let mut scratch = std::mem::take(&mut self.scratch);
        for b in &mut scratch {
            b.clear();
        }
        encode_record(r, t_s, &mut scratch);
        let log_time = self.log_time(t_s);
        let mut result = Ok(());
        for (data, id) in scratch.iter().zip(ids) {
            result = self.message(id, log_time, data);
            if result.is_err() {
                break;
            }
        }
        self.scratch = scratch;
        result
    }

    /// An event's JSON (`json`, [`crate::recorder::channels::encode_event`])
    /// on `/events` at trial time `t_s`.
    ///
    /// # Errors
    /// A write failed.
    pub fn write_event(&mut self, t_s: f64, json: &[u8]) -> McapResult<()> {
        let ids = self.ids()?;
        let log_time = self.log_time(t_s);
        self.message(ids[EVENTS], log_time, json)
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
