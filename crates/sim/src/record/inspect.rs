//! Reading a recording back: what `titan-sim inspect` reports, and the messages of a topic.

use std::collections::BTreeMap;
use std::path::Path;

use serde::Serialize;
use serde_json::Value;

/// A recording could not be read: the file is missing, not MCAP, or damaged.
#[derive(Debug, thiserror::Error)]
#[error("cannot read {}: {message}", path.display())]
pub struct ReadError {
    /// The recording.
    pub path: std::path::PathBuf,
    /// What is wrong with it.
    pub message: String,
}

impl ReadError {
    fn new(path: &Path, message: impl std::fmt::Display) -> Self {
        Self {
            path: path.to_path_buf(),
            message: message.to_string(),
        }
    }
}

/// One channel of a recording, as `inspect` reports it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ChannelInfo {
    /// Topic.
    pub topic: String,
    /// Schema name (empty when the channel has none).
    pub schema_name: String,
    /// Schema encoding (e.g. `jsonschema`).
    pub schema_encoding: String,
    /// Message encoding (e.g. `json`).
    pub message_encoding: String,
    /// Number of messages.
    pub message_count: u64,
    /// Log time of the first message, ns (None without messages).
    pub start_ns: Option<u64>,
    /// Log time of the last message, ns.
    pub end_ns: Option<u64>,
}

/// What a recording holds.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct McapInfo {
    /// File size, bytes.
    pub bytes: u64,
    /// Writer library named in the header.
    pub library: String,
    /// Total number of messages.
    pub message_count: u64,
    /// Earliest log time, ns.
    pub start_ns: Option<u64>,
    /// Latest log time, ns.
    pub end_ns: Option<u64>,
    /// Channels, by topic.
    pub channels: Vec<ChannelInfo>,
    /// Whether the counts come from the file's index (true) or from reading every message.
    pub indexed: bool,
}

/// Lists the channels of the MCAP file at `path` with their message counts and time spans,
/// from the summary and message indexes when present (no decompression), otherwise by
/// reading every message.
///
/// # Errors
/// The file cannot be read or is not a valid MCAP file.
pub fn inspect(path: &Path) -> Result<McapInfo, ReadError> {
    let data = std::fs::read(path).map_err(|e| ReadError::new(path, e))?;
    let library = header_library(&data).map_err(|e| ReadError::new(path, e))?;
    let summary = mcap::Summary::read(&data).map_err(|e| ReadError::new(path, e))?;
    let mut spans: BTreeMap<u16, (u64, u64, u64)> = BTreeMap::new();
    let mut channels: BTreeMap<u16, std::sync::Arc<mcap::Channel<'_>>> = BTreeMap::new();
    let mut indexed = false;
    let add = |spans: &mut BTreeMap<u16, (u64, u64, u64)>, id: u16, t: u64| {
        let e = spans.entry(id).or_insert((0, u64::MAX, 0));
        e.0 += 1;
        e.1 = e.1.min(t);
        e.2 = e.2.max(t);
    };
    if let Some(summary) = summary.as_ref().filter(|s| {
        !s.chunk_indexes.is_empty()
            && s.chunk_indexes
                .iter()
                .all(|c| !c.message_index_offsets.is_empty())
    }) {
        indexed = true;
        for (id, ch) in &summary.channels {
            channels.insert(*id, ch.clone());
        }
        for chunk in &summary.chunk_indexes {
            let indexes = summary
                .read_message_indexes(&data, chunk)
                .map_err(|e| ReadError::new(path, e))?;
            for (ch, entries) in indexes {
                for entry in entries {
                    add(&mut spans, ch.id, entry.log_time);
                }
            }
        }
    } else {
        for msg in mcap::MessageStream::new(&data).map_err(|e| ReadError::new(path, e))? {
            let msg = msg.map_err(|e| ReadError::new(path, e))?;
            add(&mut spans, msg.channel.id, msg.log_time);
            channels
                .entry(msg.channel.id)
                .or_insert_with(|| msg.channel.clone());
        }
    }
    let mut out: Vec<ChannelInfo> = channels
        .iter()
        .map(|(id, ch)| {
            let span = spans.get(id).copied();
            ChannelInfo {
                topic: ch.topic.clone(),
                schema_name: ch.schema.as_ref().map_or(String::new(), |s| s.name.clone()),
                schema_encoding: ch
                    .schema
                    .as_ref()
                    .map_or(String::new(), |s| s.encoding.clone()),
                message_encoding: ch.message_encoding.clone(),
                message_count: span.map_or(0, |s| s.0),
                start_ns: span.map(|s| s.1),
                end_ns: span.map(|s| s.2),
            }
        })
        .collect();
    out.sort_by(|a, b| a.topic.cmp(&b.topic));
    Ok(McapInfo {
        bytes: data.len() as u64,
        library,
        message_count: out.iter().map(|c| c.message_count).sum(),
        start_ns: out.iter().filter_map(|c| c.start_ns).min(),
        end_ns: out.iter().filter_map(|c| c.end_ns).max(),
        channels: out,
        indexed,
    })
}

fn header_library(data: &[u8]) -> mcap::McapResult<String> {
    let reader = mcap::read::LinearReader::new(data)?;
    for record in reader {
        if let mcap::records::Record::Header(h) = record? {
            return Ok(h.library);
        }
    }
    Ok(String::new())
}

/// Longest record a recording may hold, decompressed, as a multiple of the file's size (at
/// least 64 KiB, at most 1 GiB): a zstd chunk of JSON rows inflates about tenfold, and a
/// damaged length field must be refused before the reader reserves memory for it.
const RECORD_LENGTH_FACTOR: usize = 64;

/// The messages on `topic` of the MCAP file at `path`, in file order, as (log time in ns,
/// decoded JSON).
///
/// # Errors
/// The file cannot be read, is not a valid MCAP file (a damaged file with a record longer
/// than 64 times the file, or 1 GiB, is refused), or a message is not JSON.
pub fn read_json_messages(path: &Path, topic: &str) -> Result<Vec<(u64, Value)>, ReadError> {
    use mcap::sans_io::linear_reader::{LinearReadEvent, LinearReader, LinearReaderOptions};

    let data = std::fs::read(path).map_err(|e| ReadError::new(path, e))?;
    let limit = data
        .len()
        .saturating_mul(RECORD_LENGTH_FACTOR)
        .clamp(1 << 16, 1 << 30);
    let mut reader = LinearReader::new_with_options(
        LinearReaderOptions::default().with_record_length_limit(limit),
    );
    let mut rest: &[u8] = &data;
    let mut wanted = std::collections::BTreeSet::new();
    let mut out = Vec::new();
    while let Some(event) = reader.next_event() {
        match event.map_err(|e| ReadError::new(path, e))? {
            LinearReadEvent::ReadRequest(need) => {
                let n = need.min(rest.len());
                reader.insert(n).copy_from_slice(&rest[..n]);
                reader.notify_read(n);
                rest = &rest[n..];
            }
            LinearReadEvent::Record { opcode, data } => {
                match mcap::parse_record(opcode, data).map_err(|e| ReadError::new(path, e))? {
                    mcap::records::Record::Channel(c) if c.topic == topic => {
                        wanted.insert(c.id);
                    }
                    mcap::records::Record::Message { header, data }
                        if wanted.contains(&header.channel_id) =>
                    {
                        let value: Value = serde_json::from_slice(&data)
                            .map_err(|e| ReadError::new(path, format!("{topic}: {e}")))?;
                        out.push((header.log_time, value));
                    }
                    _ => {}
                }
            }
        }
    }
    Ok(out)
}
