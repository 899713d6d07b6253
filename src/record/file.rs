//! The `.rrd` writer, encoding on the recording's own writer thread. Through rerun's
//! `RecordingStream` every chunk went to a batcher thread and then a forwarding thread that
//! encoded it, and row-wise logs were merged on the batcher's 200 ms tick: three recording
//! threads on the one vCPU the solver leaves free, hand-shakes at every flush, and a file layout
//! that depended on timing. This writes the same stream — the SDK's own store info and
//! recording properties, the chunks as `send_columns` builds them, the blueprint's store from
//! the SDK's blueprint API, the footer with its manifests at the end — as `re_log_encoding`
//! encodes and frames them (the messages made here: `arrow_transport`, `footer_part`; the
//! framing as its `Encoder` writes it, [`Out::write`]), in the order the writer sends,
//! uncompressed (rerun's `FileSink` always LZ4-compresses, ≈ 30 % of the recording's CPU on the
//! fast path; the viewer and `rerun rrd verify` read both).
//!
//! The footer is built here rather than by the encoder, which builds both stores' manifests and
//! encodes them only when the file is closed — 1.6–5.5 ms after the last step, most of it
//! first-time costs of code that had not run yet in the process. The blueprint's manifest is
//! built and encoded as soon as the blueprint is written (it does not change), on the run's
//! time and the free core, which also warms that code; at the end only the recording's own
//! manifest is left, and of it only its rows ([`Manifest`] makes the rest while the writer
//! waits). The footer message holds one manifest per store; a protobuf repeated field is the
//! concatenation of its elements, so the two encodings are simply joined.
use super::manifest::Manifest;
use super::APP_ID;
use re_protos::common::v1alpha1 as common;
use re_protos::log_msg::v1alpha1 as proto;
use rerun::external::arrow::array::RecordBatch;
use rerun::external::arrow::error::ArrowError;
use rerun::external::arrow::ipc::writer::StreamWriter;
use rerun::external::re_chunk_store::external::re_chunk::Span;
use rerun::external::re_log_encoding::{
    CodecError, CrateVersion, Encodable, EncodeError, EncodingOptions, MessageHeader, MessageKind,
    StreamFooter, StreamHeader, ToTransport, RRD_FOURCC,
};
use rerun::external::re_log_types::{LogMsg, SetStoreInfo, StoreId};
use rerun::log::{Chunk, ChunkComponents, ChunkError, ChunkId, RowId, TimeColumn};
use rerun::time::TimePoint;
use rerun::{AsComponents, EntityPath, SerializationError, SerializedComponentColumn};
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

/// What can go wrong while writing a recording.
#[derive(Debug, thiserror::Error)]
pub enum WriteError {
    #[error(transparent)]
    Io(#[from] std::io::Error),
    #[error(transparent)]
    Encode(#[from] EncodeError),
    #[error(transparent)]
    Codec(#[from] CodecError),
    #[error(transparent)]
    Arrow(#[from] ArrowError),
    #[error(transparent)]
    Chunk(#[from] ChunkError),
    #[error(transparent)]
    Serialization(#[from] SerializationError),
    #[error(transparent)]
    Stream(#[from] rerun::RecordingStreamError),
    #[error("the layout: {0}")]
    Blueprint(String),
}

pub type WriteResult<T> = std::result::Result<T, WriteError>;

/// The file to write, new rather than truncated: ext4 (`auto_da_alloc`, on by default) writes a
/// file that was truncated to zero out to disk when it is closed, so that a crash cannot leave
/// it empty — 0.3–0.5 ms after the last step for a 3 MB recording, measured. A previous regular
/// file is unlinked instead (here, on the writer thread, while the run goes on), through a
/// symbolic link its target; other hard links keep the old recording. Anything else (a device,
/// a pipe) is opened as it is.
fn new_file(path: &Path) -> std::io::Result<File> {
    if let Ok(real) = std::fs::canonicalize(path) {
        if std::fs::metadata(&real).is_ok_and(|m| m.is_file() && m.len() > 0) {
            std::fs::remove_file(&real)?;
        }
    }
    std::fs::OpenOptions::new()
        .write(true)
        .create(true)
        // New, empty (created by `Recorder::create`'s check) or not a regular file.
        .truncate(false)
        .open(path)
}

/// The layout as written into a file: its messages framed, its part of the footer, for the
/// layout's messages (where they are, how many) starting at that byte of the file.
struct WrittenBlueprint {
    key: (usize, usize, u64),
    bytes: Vec<u8>,
    footer: Vec<u8>,
}

/// The layout as the latest recording of this process wrote it.
static WRITTEN_BLUEPRINT: Mutex<Option<Arc<WrittenBlueprint>>> = Mutex::new(None);

static BLUEPRINTS_REUSED: AtomicUsize = AtomicUsize::new(0);

/// How many recordings of this process wrote the layout as an earlier one had encoded it (for
/// tests: the reuse is otherwise invisible).
pub fn blueprints_reused() -> usize {
    BLUEPRINTS_REUSED.load(Ordering::Relaxed)
}

/// Bytes reserved beside a chunk's arrays for its IPC schema message and framing (the buffer
/// still grows if they need more).
const IPC_SCHEMA_ROOM: usize = 16 << 10;

/// How chunks are encoded: uncompressed protobuf (see the module's note).
const OPTIONS: EncodingOptions = EncodingOptions::PROTOBUF_UNCOMPRESSED;

/// A message's encoding buffer is kept for the next one up to this size (the largest message
/// of a level-1 recording, 64 frames of fibres, is ≈ 0.4 MB); a larger one is freed after use.
/// (Dropping rerun's `Encoder`, which keeps its largest, took 0.5–1.6 ms after the last step,
/// timed; here the writer's state is dropped after the run has its answer, `sink.rs`.)
const SCRATCH_KEPT: usize = 1 << 20;

/// One recording store written into one file, chunk by chunk, on the calling thread.
pub struct Out {
    file: BufWriter<File>,
    /// Each message's encoding, before it is written.
    scratch: Vec<u8>,
    /// What is written, kept while the blueprint is ([`Out::send_blueprint`]).
    capture: Option<Vec<u8>>,
    /// The chunks sent, instead of writing them, in [`Out::speculate`].
    dry: Option<Vec<Chunk>>,
    store: StoreId,
    /// The recording store's manifest so far: a row per chunk.
    manifest: Option<Manifest>,
    /// The footer's encoded manifests of stores already complete (the blueprint's).
    closed: Vec<u8>,
    /// Bytes written so far, from the start of the stream.
    end: u64,
}

impl Out {
    /// Create the file (a new one, [`new_file`]) and write the stream header, the store's info
    /// and its properties (start time), as `RecordingStreamBuilder` would for this application.
    pub fn create(path: &Path) -> WriteResult<Out> {
        let mut file = BufWriter::with_capacity(1 << 16, new_file(path)?);
        let mut header = Vec::with_capacity(StreamHeader::ENCODED_SIZE_BYTES);
        StreamHeader {
            fourcc: RRD_FOURCC,
            version: CrateVersion::LOCAL.to_bytes(),
            options: OPTIONS,
        }
        .to_rrd_bytes(&mut header)?;
        file.write_all(&header)?;
        let (_, info, properties, ..) = rerun::RecordingStreamBuilder::new(APP_ID).into_args();
        let store = info.store_id.clone();
        let mut out = Out {
            file,
            scratch: Vec::new(),
            capture: None,
            dry: None,
            store,
            manifest: None,
            closed: Vec::new(),
            end: StreamHeader::ENCODED_SIZE_BYTES as u64,
        };
        out.put(
            &SetStoreInfo {
                row_id: *RowId::new(),
                info,
            }
            .into(),
        )?;
        if let Some(p) = properties {
            out.log_at(EntityPath::properties(), TimePoint::default(), &p)?;
        }
        Ok(out)
    }

    /// Encode one message in its transport form and write it; where its payload went and its
    /// uncompressed size (what a manifest row records).
    fn put(&mut self, msg: &LogMsg) -> WriteResult<(Span<u64>, u64)> {
        self.write(&msg.to_transport(OPTIONS.compression)?)
    }

    /// Write one transport message (uncompressed like everything here) framed as rerun's
    /// `Encoder` frames it: its header, then its protobuf encoding. Where it went, not counting
    /// the header, and its uncompressed size.
    fn write(&mut self, msg: &proto::log_msg::Msg) -> WriteResult<(Span<u64>, u64)> {
        self.scratch.clear();
        msg.to_rrd_bytes(&mut self.scratch)?;
        self.file.write_all(&self.scratch)?;
        if let Some(c) = &mut self.capture {
            c.extend_from_slice(&self.scratch);
        }
        let header = MessageHeader::ENCODED_SIZE_BYTES as u64;
        let span = Span {
            start: self.end + header,
            len: self.scratch.len() as u64 - header,
        };
        self.end += self.scratch.len() as u64;
        if self.scratch.capacity() > SCRATCH_KEPT {
            self.scratch = Vec::new();
        }
        Ok((span, msg.byte_size_uncompressed()))
    }

    /// Write a chunk of `store` and add its row to `manifest`, from the same batch (what the
    /// encoder's own footer state does for every chunk).
    fn put_chunk(
        &mut self,
        store: StoreId,
        chunk: &Chunk,
        manifest: &mut Manifest,
    ) -> WriteResult<()> {
        let batch = chunk.to_chunk_batch()?;
        let (span, size) = self.write(&arrow_transport(store, chunk, &(&batch).into())?)?;
        manifest.append(chunk, &batch, span, size)?;
        Ok(())
    }

    /// Work the writer can do ahead while it waits for frames: the recording's manifest's
    /// parts that stay the same once its columns do ([`Manifest::prepare`]). A failure here
    /// is met again, and reported, at [`Out::finish`].
    pub fn prepare(&mut self) {
        if let Some(m) = self.manifest.as_mut().filter(|m| m.needs_prepare()) {
            let _ = m.prepare();
        }
    }

    /// Makes the recording's manifest ready, while the writer waits, for the chunks `send`
    /// would send — without writing them ([`Manifest::speculate`]). Only when the manifest's
    /// parts are made and nothing was speculated on them yet.
    pub fn speculate(&mut self, send: impl FnOnce(&mut Out) -> WriteResult<()>) -> WriteResult<()> {
        if !self.manifest.as_ref().is_some_and(|m| m.may_speculate()) {
            return Ok(());
        }
        self.dry = Some(Vec::new());
        let sent = send(self);
        let chunks = self.dry.take().unwrap_or_default();
        sent?;
        if let Some(m) = &mut self.manifest {
            m.speculate(&chunks)?;
        }
        Ok(())
    }

    fn send(&mut self, chunk: Chunk) -> WriteResult<()> {
        if let Some(d) = &mut self.dry {
            d.push(chunk);
            return Ok(());
        }
        let mut manifest = self.manifest.take().unwrap_or_default();
        let r = self.put_chunk(self.store.clone(), &chunk, &mut manifest);
        self.manifest = Some(manifest);
        r
    }

    /// One row of an archetype at `time` (empty: static).
    pub fn log_at(
        &mut self,
        path: impl Into<EntityPath>,
        time: TimePoint,
        data: &impl AsComponents,
    ) -> WriteResult<()> {
        let chunk = Chunk::builder(path.into())
            .with_archetype(RowId::new(), time, data)
            .build()?;
        self.send(chunk)
    }

    /// Static data: on every timeline, shadowing nothing this recording logs per frame.
    pub fn log_static(
        &mut self,
        path: impl Into<EntityPath>,
        data: &impl AsComponents,
    ) -> WriteResult<()> {
        self.log_at(path, TimePoint::default(), data)
    }

    /// Many rows of one entity as one chunk, as `RecordingStream::send_columns` builds it.
    pub fn send_columns(
        &mut self,
        path: impl Into<EntityPath>,
        indexes: impl IntoIterator<Item = TimeColumn>,
        columns: impl IntoIterator<Item = SerializedComponentColumn>,
    ) -> WriteResult<()> {
        let indexes = indexes
            .into_iter()
            .map(|c| (*c.timeline().name(), c))
            .collect();
        let components: ChunkComponents = columns
            .into_iter()
            .map(|c| (c.descriptor, c.list_array))
            .collect();
        let chunk = Chunk::from_auto_row_ids(ChunkId::new(), path.into(), indexes, components)?;
        self.send(chunk)
    }

    /// The blueprint store's messages (its info, its chunks, the activation command), each
    /// chunk written as the recording's are, and the store's part of the footer at once.
    ///
    /// The layout is the same for every recording of a process ([`super::blueprint`]), and so,
    /// where it starts at the same byte, are its encoding and its footer part: those of the
    /// first recording are kept and written again (≈ 9.8 M instructions, a fifth of what the
    /// writer spends on a 1-s fast run, measured with callgrind).
    pub fn send_blueprint(&mut self, msgs: &'static [LogMsg]) -> WriteResult<()> {
        let key = (msgs.as_ptr() as usize, msgs.len(), self.end);
        let written = WRITTEN_BLUEPRINT.lock().map(|w| w.clone()).unwrap_or(None);
        if let Some(w) = written.filter(|w| w.key == key) {
            BLUEPRINTS_REUSED.fetch_add(1, Ordering::Relaxed);
            self.file.write_all(&w.bytes)?;
            self.end += w.bytes.len() as u64;
            self.closed.extend_from_slice(&w.footer);
            return Ok(());
        }
        self.capture = Some(Vec::new());
        let mut manifest = Manifest::default();
        let mut store = None;
        let mut write_all = || -> WriteResult<()> {
            for msg in msgs {
                match msg {
                    LogMsg::ArrowMsg(s, a) => {
                        self.put_chunk(s.clone(), &Chunk::from_arrow_msg(a)?, &mut manifest)?;
                        store = Some(s.clone());
                    }
                    m => {
                        self.put(m)?;
                    }
                }
            }
            Ok(())
        };
        let written = write_all();
        // (Captured only while the layout is written, also when that failed.)
        let bytes = self.capture.take().unwrap_or_default();
        written?;
        // The blueprint is complete: its part of the footer now.
        let mut footer = Vec::new();
        if let Some(s) = store {
            footer_part(manifest.finish(s)?, &mut footer)?;
        }
        self.closed.extend_from_slice(&footer);
        if let Ok(mut w) = WRITTEN_BLUEPRINT.lock() {
            *w = Some(Arc::new(WrittenBlueprint { key, bytes, footer }));
        }
        Ok(())
    }

    /// Write out what is buffered.
    pub fn flush(&mut self) -> WriteResult<()> {
        self.file.flush()?;
        Ok(())
    }

    /// The end-of-stream marker with the footer (a manifest of every chunk per store) and the
    /// stream footer that locates it, as `Encoder::finish` writes them, then the buffer.
    pub fn finish(&mut self) -> WriteResult<()> {
        let mut footer = std::mem::take(&mut self.closed);
        if let Some(m) = self.manifest.as_mut() {
            footer_part(m.finish(self.store.clone())?, &mut footer)?;
        }
        // Header, footer and stream footer written in turn, not copied into one buffer first:
        // the footer is > 0.1 MB at the end of a 1-s run, and the run waits for this.
        let mut head = Vec::with_capacity(32);
        MessageHeader {
            kind: MessageKind::End,
            len: footer.len() as u64,
        }
        .to_rrd_bytes(&mut head)?;
        let at = self.end + head.len() as u64;
        let mut stream_footer = Vec::with_capacity(64);
        StreamFooter::from_rrd_footer_bytes(at, &footer).to_rrd_bytes(&mut stream_footer)?;
        self.file.write_all(&head)?;
        self.file.write_all(&footer)?;
        self.file.write_all(&stream_footer)?;
        self.file.flush()?;
        // Freed with `Out`, after the run has its answer (as the manifest's parts).
        self.closed = footer;
        Ok(())
    }
}

/// The layout encoded, as a recording's writer encodes it after the stream's start, into a
/// stream that goes nowhere, so that the process's first recording writes it as a later one
/// does ([`Out::send_blueprint`]: the same bytes where the layout starts at the same byte, which
/// it does, the stream's start having the same size in every recording of a process). Also
/// runs the chunk encoder's code once, before a recording needs it.
pub fn write_layout_ahead(msgs: &'static [LogMsg]) -> WriteResult<()> {
    #[cfg(unix)]
    {
        let mut out = Out::create(Path::new("/dev/null"))?;
        out.send_blueprint(msgs)?;
        out.flush()?;
    }
    #[cfg(not(unix))]
    let _ = msgs;
    Ok(())
}

/// A chunk's transport message as `re_log_encoding` makes it (`arrow_msg_app_to_transport`: the
/// batch as an uncompressed Arrow IPC stream), except that whether it is static comes from the
/// chunk: the SDK parses the whole batch back to find out, ≈ 74 k instructions per chunk, a
/// quarter of its encoding (callgrind).
fn arrow_transport(
    store: StoreId,
    chunk: &Chunk,
    batch: &RecordBatch,
) -> WriteResult<proto::log_msg::Msg> {
    // Room for the arrays and their schema at once, not grown by doubling: 1.2 M of the writer's
    // 49.5 M instructions for 200 fast frames (callgrind; the other reallocations are arrow's).
    let mut ipc = Vec::with_capacity(batch.get_array_memory_size() + IPC_SCHEMA_ROOM);
    let mut w = StreamWriter::try_new(&mut ipc, batch.schema_ref())?;
    w.write(batch)?;
    w.finish()?;
    drop(w);
    Ok(proto::log_msg::Msg::ArrowMsg(proto::ArrowMsg {
        store_id: Some(store.into()),
        chunk_id: Some(chunk.id().as_tuid().into()),
        compression: common::Compression::None as i32,
        uncompressed_size: ipc.len() as u64,
        encoding: proto::Encoding::ArrowIpc as i32,
        payload: ipc.into(),
        is_static: Some(chunk.is_static()),
    }))
}

/// One store's manifest as an encoded `RrdFooter` holding it alone, appended to `out` (the
/// footer is the concatenation of these: see the module's note).
fn footer_part(m: proto::RrdManifest, out: &mut Vec<u8>) -> WriteResult<()> {
    proto::RrdFooter { manifests: vec![m] }.to_rrd_bytes(out)?;
    Ok(())
}
