//! The `.rrd` writer, encoding on the recording's own writer thread. Through rerun's
//! `RecordingStream` every chunk went to a batcher thread and then a forwarding thread that
//! encoded it, and row-wise logs were merged on the batcher's 200 ms tick: three recording
//! threads on the one vCPU the solver leaves free, hand-shakes at every flush, and a file layout
//! that depended on timing. This writes the same stream — the SDK's own store info and
//! recording properties, the chunks as `send_columns` builds them, the blueprint's store from
//! the SDK's blueprint API, the footer with its manifests at the end — as `re_log_encoding`
//! encodes them (the messages made here: `arrow_transport`, `footer_part`) and through its
//! `Encoder`, in the order the writer sends, uncompressed (rerun's `FileSink` always
//! LZ4-compresses, ≈ 30 % of the recording's CPU on the fast path; the viewer and `rerun rrd
//! verify` read both).
//!
//! The footer is built here rather than by the encoder, which builds both stores' manifests and
//! encodes them only when the file is closed — 1.6–5.5 ms after the last step, most of it
//! first-time costs of code that had not run yet in the process. The blueprint's manifest is
//! built and encoded as soon as the blueprint is written (it does not change), on the run's
//! time and the free core, which also warms that code; at the end only the recording's own
//! manifest is left. The footer message holds one manifest per store; a protobuf repeated field
//! is the concatenation of its elements, so the two encodings are simply joined.
use super::APP_ID;
use re_protos::common::v1alpha1 as common;
use re_protos::log_msg::v1alpha1 as proto;
use rerun::external::arrow::array::RecordBatch;
use rerun::external::arrow::error::ArrowError;
use rerun::external::arrow::ipc::writer::StreamWriter;
use rerun::external::re_chunk_store::external::re_chunk::Span;
use rerun::external::re_log_encoding::RawRrdManifest;
use rerun::external::re_log_encoding::{
    CodecError, CrateVersion, Encodable, EncodeError, EncodingOptions, MessageHeader, MessageKind,
    RrdManifestBuilder, StreamFooter, StreamHeader, ToTransport,
};
use rerun::external::re_log_types::{LogMsg, SetStoreInfo, StoreId};
use rerun::log::{Chunk, ChunkComponents, ChunkError, ChunkId, RowId, TimeColumn};
use rerun::time::TimePoint;
use rerun::{AsComponents, EntityPath, SerializationError, SerializedComponentColumn};
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;

type Encoder = rerun::external::re_log_encoding::Encoder<BufWriter<File>>;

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

/// How chunks are encoded: uncompressed protobuf (see the module's note).
const OPTIONS: EncodingOptions = EncodingOptions::PROTOBUF_UNCOMPRESSED;

/// One recording store written into one file, chunk by chunk, on the calling thread.
pub struct Out {
    /// The encoder with its own footer switched off (this builds it).
    enc: Encoder,
    store: StoreId,
    /// The recording store's manifest so far: a row per chunk.
    manifest: Option<RrdManifestBuilder>,
    /// The footer's encoded manifests of stores already complete (the blueprint's).
    closed: Vec<u8>,
    /// Bytes written so far, from the start of the stream.
    end: u64,
}

impl Out {
    /// Create the file (a new one, [`new_file`]) and write the stream header, the store's info
    /// and its properties (start time), as `RecordingStreamBuilder` would for this application.
    pub fn create(path: &Path) -> WriteResult<Out> {
        let file = BufWriter::with_capacity(1 << 16, new_file(path)?);
        let mut enc = Encoder::new_eager(CrateVersion::LOCAL, OPTIONS, file)?;
        enc.do_not_emit_footer();
        let (_, info, properties, ..) = rerun::RecordingStreamBuilder::new(APP_ID).into_args();
        let store = info.store_id.clone();
        let mut out = Out {
            enc,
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

    /// Write one transport message, uncompressed like everything here.
    fn write(&mut self, msg: &proto::log_msg::Msg) -> WriteResult<(Span<u64>, u64)> {
        // SAFETY: every message is encoded with the encoder's own compression (`OPTIONS`), as
        // `Encoder::append` does.
        let (span, size) = unsafe { self.enc.append_transport_without_footer(msg)? };
        self.end = span.start + span.len;
        Ok((span, size))
    }

    /// Write a chunk of `store` and add its row to `manifest`, from the same batch (what the
    /// encoder's own footer state does for every chunk).
    fn put_chunk(
        &mut self,
        store: StoreId,
        chunk: &Chunk,
        manifest: &mut RrdManifestBuilder,
    ) -> WriteResult<()> {
        let batch = chunk.to_chunk_batch()?;
        let (span, size) = self.write(&arrow_transport(store, chunk, &(&batch).into())?)?;
        manifest.append(&batch, span, size)?;
        Ok(())
    }

    fn send(&mut self, chunk: Chunk) -> WriteResult<()> {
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
    pub fn send_blueprint(&mut self, msgs: &[LogMsg]) -> WriteResult<()> {
        let mut manifest = RrdManifestBuilder::default();
        let mut store = None;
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
        // The blueprint is complete: its part of the footer now.
        if let Some(s) = store {
            footer_part(&manifest.build(s)?, &mut self.closed)?;
        }
        Ok(())
    }

    /// The end-of-stream marker with the footer (a manifest of every chunk per store) and the
    /// stream footer that locates it, as `Encoder::finish` writes them, then the buffer.
    pub fn finish(mut self) -> WriteResult<()> {
        let mut footer = std::mem::take(&mut self.closed);
        if let Some(m) = self.manifest.take() {
            footer_part(&m.build(self.store.clone())?, &mut footer)?;
        }
        // (The encoder's own `finish` would write nothing: its footer is off.)
        let mut w = self.enc.into_inner()?;
        let mut tail = Vec::with_capacity(footer.len() + 64);
        MessageHeader {
            kind: MessageKind::End,
            len: footer.len() as u64,
        }
        .to_rrd_bytes(&mut tail)?;
        let at = self.end + tail.len() as u64;
        tail.extend_from_slice(&footer);
        StreamFooter::from_rrd_footer_bytes(at, &footer).to_rrd_bytes(&mut tail)?;
        w.write_all(&tail)?;
        w.flush()?;
        Ok(())
    }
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
    let mut ipc = Vec::new();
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
/// footer is the concatenation of these: see the module's note). As `ToTransport` makes it,
/// without its consistency checks of a manifest just built from the chunks written (1.25 M
/// instructions for 34 chunks, a fifth of the footer's cost).
fn footer_part(m: &RawRrdManifest, out: &mut Vec<u8>) -> WriteResult<()> {
    let part = proto::RrdFooter {
        manifests: vec![proto::RrdManifest {
            store_id: Some(m.store_id.clone().into()),
            sorbet_schema_sha256: Some(m.sorbet_schema_sha256.to_vec().into()),
            sorbet_schema: Some(common::Schema::try_from(&m.sorbet_schema)?),
            data: Some(m.data.clone().into()),
        }],
    };
    part.to_rrd_bytes(out)?;
    Ok(())
}
