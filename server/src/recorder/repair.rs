//! Finishing the MCAP of a trial whose server died (SIGKILL, power loss):
//! such a file ends without its summary and footer, and the official
//! readers' default (`make_reader`, which seeks to the summary) read none
//! of its messages. The repair reads every complete record in file order
//! — the messages of each finished chunk, then those of the chunk the
//! writer had open (chunks are uncompressed and written in place, so the
//! open one's records lie whole up to the last one the kill cut) — and
//! writes them into a new file with the same schemas, channels, metadata
//! and message stamps, finished with its summary; the new file replaces
//! the old one by rename, so a reader never sees half of either.
//!
//! A file a running recorder still writes is locked by it
//! ([`lock_open_trial`]) and skipped. Reading streams through the file
//! with one record in memory at a time (a finished chunk at most), so a
//! long trial's repair needs little memory.

use std::collections::HashMap;
use std::fs::{File, OpenOptions};
use std::io::{BufReader, BufWriter, ErrorKind, Read, Write};
use std::path::{Path, PathBuf};

use mcap::records::{MessageHeader, Record, op};
use nix::fcntl::{Flock, FlockArg};

/// An MCAP file's first and last eight bytes.
const MAGIC: &[u8; 8] = b"\x89MCAP0\r\n";

/// A record header larger than this is damage, not data: the recorder's
/// chunks are a few hundred kilobytes.
const MAX_RECORD_BYTES: u64 = 1 << 30;

/// What a repair found and did.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum RepairOutcome {
    /// The file has its footer: nothing to do.
    Complete,
    /// A running recorder holds the file: left alone.
    InUse,
    /// Rewritten with its summary.
    Repaired(Repaired),
}

/// The figures of one repair.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Repaired {
    /// Messages in the finished file.
    pub messages: u64,
    /// Of them, messages recovered from the chunk that was open.
    pub from_open_chunk: u64,
    /// Bytes at the end that held no complete record (the cut one).
    pub dropped_bytes: u64,
}

/// Why a file could not be repaired.
#[derive(Debug, thiserror::Error)]
pub enum RepairError {
    /// Reading, writing or renaming failed.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The error.
        source: std::io::Error,
    },
    /// Not an MCAP file, or one that cannot be rewritten.
    #[error("{path}: {rule}")]
    Unreadable {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        rule: String,
    },
}

/// Locks the MCAP a recorder is about to write (an exclusive `flock` on
/// its open file), so a repair run meanwhile leaves it alone. The lock
/// lasts as long as the returned value.
///
/// # Errors
/// The descriptor could not be duplicated or the lock was refused.
pub fn lock_open_trial(file: &File) -> std::io::Result<Flock<File>> {
    Flock::lock(file.try_clone()?, FlockArg::LockExclusiveNonblock)
        .map_err(|(_, errno)| std::io::Error::from(errno))
}

/// Whether `path` ends as a finished MCAP does (the closing magic).
///
/// # Errors
/// It could not be read.
pub fn is_finished(path: &Path) -> std::io::Result<bool> {
    ends_with_magic(&File::open(path)?)
}

/// Whether `f` ends with the closing magic; read in place, so the file's
/// own offset is left where it was.
fn ends_with_magic(f: &File) -> std::io::Result<bool> {
    use std::os::unix::fs::FileExt;
    let len = f.metadata()?.len();
    if len < 2 * MAGIC.len() as u64 {
        return Ok(false);
    }
    let mut tail = [0u8; 8];
    f.read_exact_at(&mut tail, len - MAGIC.len() as u64)?;
    Ok(&tail == MAGIC)
}

/// Every unfinished `*.mcap` directly in `dir`, sorted (regular files
/// only: links are not followed).
///
/// # Errors
/// The directory could not be read.
pub fn unfinished_in(dir: &Path) -> std::io::Result<Vec<PathBuf>> {
    let mut out = Vec::new();
    for entry in std::fs::read_dir(dir)? {
        let entry = entry?;
        let path = entry.path();
        if entry.file_type()?.is_file()
            && path.extension().is_some_and(|e| e == "mcap")
            && !is_finished(&path)?
        {
            out.push(path);
        }
    }
    out.sort();
    Ok(out)
}

/// Repairs `path` if it is unfinished and not in use.
///
/// # Errors
/// The file is not MCAP, or an I/O step failed (the original is then
/// untouched).
pub fn repair(path: &Path) -> Result<RepairOutcome, RepairError> {
    let io = |source| RepairError::Io {
        path: path.to_path_buf(),
        source,
    };
    let file = crate::recorder::open::open_regular(path).map_err(io)?;
    let input = match Flock::lock(file, FlockArg::LockExclusiveNonblock) {
        Ok(lock) => lock,
        Err((_, nix::errno::Errno::EWOULDBLOCK)) => return Ok(RepairOutcome::InUse),
        Err((_, e)) => return Err(io(e.into())),
    };
    if ends_with_magic(&input).map_err(io)? {
        return Ok(RepairOutcome::Complete);
    }
    let tmp = path.with_extension("mcap.repairing");
    // A leftover of a repair that itself was cut short.
    let _ = std::fs::remove_file(&tmp);
    let out = OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&tmp)
        .map_err(|e| RepairError::Io {
            path: tmp.clone(),
            source: e,
        })?;
    let len_before = input.metadata().map_err(io)?.len();
    let written = rewrite(BufReader::new(&*input), out.try_clone().map_err(io)?).and_then(|r| {
        out.sync_all()
            .map_err(|e| RewriteError::Io(e, "syncing"))
            .map(|()| r)
    });
    // A file that grew meanwhile is being written by a recorder that
    // could not lock it: never replace it.
    let len_after = std::fs::metadata(path).map_err(io)?.len();
    if len_after != len_before {
        let _ = std::fs::remove_file(&tmp);
        return Ok(RepairOutcome::InUse);
    }
    match written {
        Ok(repaired) => {
            std::fs::rename(&tmp, path).map_err(io)?;
            Ok(RepairOutcome::Repaired(repaired))
        }
        Err(e) => {
            let _ = std::fs::remove_file(&tmp);
            Err(match e {
                RewriteError::Io(source, _) => io(source),
                RewriteError::Mcap(rule) => RepairError::Unreadable {
                    path: path.to_path_buf(),
                    rule,
                },
            })
        }
    }
}

/// A rewrite's failure: the I/O error (and what was being done), or the
/// MCAP rule broken.
#[derive(Debug)]
pub enum RewriteError {
    /// An I/O error.
    Io(std::io::Error, &'static str),
    /// The input is not MCAP or the output refused a record.
    Mcap(String),
}

impl From<mcap::McapError> for RewriteError {
    fn from(e: mcap::McapError) -> Self {
        Self::Mcap(e.to_string())
    }
}

/// The records read so far and the writer they go to: schemas and
/// channels are registered right before their channel's first message,
/// in the chunk that message opens (as the recorder does: no chunk
/// without a message).
struct Rewriter<W: Write + std::io::Seek> {
    writer: mcap::Writer<W>,
    schemas: HashMap<u16, (String, String, Vec<u8>)>,
    channels: HashMap<u16, mcap::records::Channel>,
    registered: HashMap<u16, u16>,
    schemas_written: HashMap<u16, u16>,
    messages: u64,
}

impl<W: Write + std::io::Seek> Rewriter<W> {
    fn take(&mut self, record: Record<'_>) -> Result<(), RewriteError> {
        match record {
            Record::Schema { header, data } => {
                self.schemas
                    .insert(header.id, (header.name, header.encoding, data.into_owned()));
            }
            Record::Channel(c) => {
                self.channels.insert(c.id, c);
            }
            Record::Metadata(m) => self.writer.write_metadata(&m)?,
            Record::Message { header, data } => {
                let id = self.channel(header.channel_id)?;
                self.writer.write_to_known_channel(
                    &MessageHeader {
                        channel_id: id,
                        ..header
                    },
                    &data,
                )?;
                self.messages += 1;
            }
            _ => {}
        }
        Ok(())
    }

    /// The output's id of input channel `id`, registering it (and its
    /// schema) on first use.
    fn channel(&mut self, id: u16) -> Result<u16, RewriteError> {
        if let Some(out) = self.registered.get(&id) {
            return Ok(*out);
        }
        let c = self
            .channels
            .get(&id)
            .ok_or_else(|| RewriteError::Mcap(format!("a message on channel {id}, never defined")))?
            .clone();
        let schema = match c.schema_id {
            0 => 0,
            s => match self.schemas_written.get(&s) {
                Some(out) => *out,
                None => {
                    let (name, encoding, data) = self.schemas.get(&s).ok_or_else(|| {
                        RewriteError::Mcap(format!(
                            "channel {} names schema {s}, never defined",
                            c.topic
                        ))
                    })?;
                    let out = self.writer.add_schema(name, encoding, data)?;
                    self.schemas_written.insert(s, out);
                    out
                }
            },
        };
        let out = self
            .writer
            .add_channel(schema, &c.topic, &c.message_encoding, &c.metadata)?;
        self.registered.insert(id, out);
        Ok(out)
    }
}

/// The records of `input` (an unfinished MCAP) into `output`, finished.
///
/// # Errors
/// `input` is not MCAP, an I/O error, or a record the writer refuses.
pub fn rewrite<R: Read, W: Write + std::io::Seek>(
    mut input: R,
    output: W,
) -> Result<Repaired, RewriteError> {
    let mut magic = [0u8; 8];
    input
        .read_exact(&mut magic)
        .map_err(|_| RewriteError::Mcap("shorter than the MCAP magic".into()))?;
    if &magic != MAGIC {
        return Err(RewriteError::Mcap(
            "does not start with the MCAP magic".into(),
        ));
    }
    let mut input = Counting {
        inner: input,
        read: 8,
        good: 8,
    };
    let writer = mcap::WriteOptions::new()
        .profile("")
        .library(concat!("tandem ", env!("CARGO_PKG_VERSION"), " (repaired)"))
        .create(BufWriter::new(output))?;
    let mut rw = Rewriter {
        writer,
        schemas: HashMap::new(),
        channels: HashMap::new(),
        registered: HashMap::new(),
        schemas_written: HashMap::new(),
        messages: 0,
    };
    let mut from_open_chunk = 0;
    let mut body = Vec::new();
    while let Some((opcode, len)) = input.header()? {
        if opcode == op::CHUNK && len == u64::MAX {
            // The chunk the writer had open: its header is a placeholder,
            // its records follow it as they were written.
            if input.open_chunk_header()? {
                let before = rw.messages;
                while let Some((op, len)) = input.header()? {
                    if !input.body(len, &mut body)? {
                        break;
                    }
                    match mcap::read::parse_record(op, &body) {
                        Ok(r) => rw.take(r)?,
                        Err(_) => break,
                    }
                    input.good = input.read;
                }
                from_open_chunk = rw.messages - before;
            }
            break;
        }
        if !input.body(len, &mut body)? {
            break;
        }
        match mcap::read::parse_record(opcode, &body) {
            Ok(Record::Chunk { header, data }) => {
                for r in mcap::read::ChunkReader::new(header, &data)? {
                    rw.take(r?)?;
                }
            }
            Ok(Record::DataEnd(_) | Record::Footer(_)) => break,
            Ok(r) => rw.take(r)?,
            Err(_) => break,
        }
        input.good = input.read;
    }
    // What follows the last whole record, to the end of the input.
    let mut rest = 0u64;
    let mut sink = [0u8; 8192];
    loop {
        match input.inner.read(&mut sink) {
            Ok(0) => break,
            Ok(n) => rest += n as u64,
            Err(e) if e.kind() == ErrorKind::Interrupted => {}
            Err(e) => return Err(RewriteError::Io(e, "reading")),
        }
    }
    let messages = rw.messages;
    let mut writer = rw.writer;
    writer.finish()?;
    let mut out = writer.into_inner();
    out.flush().map_err(|e| RewriteError::Io(e, "writing"))?;
    Ok(Repaired {
        messages,
        from_open_chunk,
        dropped_bytes: input.read - input.good + rest,
    })
}

/// The input, with how far it was read and where the last whole record
/// ended.
struct Counting<R> {
    inner: R,
    read: u64,
    good: u64,
}

impl<R: Read> Counting<R> {
    /// Fills `buf`; false at the end of the input (a cut record).
    fn fill(&mut self, buf: &mut [u8]) -> Result<bool, RewriteError> {
        let mut at = 0;
        while at < buf.len() {
            match self.inner.read(&mut buf[at..]) {
                Ok(0) => return Ok(false),
                Ok(n) => {
                    at += n;
                    self.read += n as u64;
                }
                Err(e) if e.kind() == ErrorKind::Interrupted => {}
                Err(e) => return Err(RewriteError::Io(e, "reading")),
            }
        }
        Ok(true)
    }

    /// The next record's opcode and length; `None` at the end.
    fn header(&mut self) -> Result<Option<(u8, u64)>, RewriteError> {
        let mut h = [0u8; 9];
        if !self.fill(&mut h)? {
            return Ok(None);
        }
        let mut len = [0u8; 8];
        len.copy_from_slice(&h[1..]);
        Ok(Some((h[0], u64::from_le_bytes(len))))
    }

    /// The record's body into `body`; false if the input ends first or
    /// the length is damage.
    fn body(&mut self, len: u64, body: &mut Vec<u8>) -> Result<bool, RewriteError> {
        if len > MAX_RECORD_BYTES {
            return Ok(false);
        }
        body.resize(usize::try_from(len).unwrap_or(0), 0);
        self.fill(body)
    }

    /// Skips the placeholder header of the open chunk (start and end
    /// time, sizes, CRC, compression, compressed size); false unless its
    /// records are stored uncompressed, as the recorder writes them.
    fn open_chunk_header(&mut self) -> Result<bool, RewriteError> {
        let mut fixed = [0u8; 8 + 8 + 8 + 4 + 4];
        if !self.fill(&mut fixed)? {
            return Ok(false);
        }
        let mut n = [0u8; 4];
        n.copy_from_slice(&fixed[28..32]);
        let compression_len = u32::from_le_bytes(n);
        if compression_len != 0 {
            return Ok(false);
        }
        let mut compressed_size = [0u8; 8];
        self.fill(&mut compressed_size)
    }
}

/// Repairs every unfinished MCAP in `dir`, each with its outcome.
///
/// # Errors
/// The directory could not be read.
pub fn repair_dir(
    dir: &Path,
) -> std::io::Result<Vec<(PathBuf, Result<RepairOutcome, RepairError>)>> {
    Ok(unfinished_in(dir)?
        .into_iter()
        .map(|p| {
            let outcome = repair(&p);
            (p, outcome)
        })
        .collect())
}

#[cfg(test)]
#[path = "repair_tests.rs"]
mod tests;
