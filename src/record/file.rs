//! The `.rrd` writer, encoding on the recording's own writer thread. Through rerun's
//! `RecordingStream` every chunk went to a batcher thread and then a forwarding thread that
//! encoded it, and row-wise logs were merged on the batcher's 200 ms tick: three recording
//! threads on the one vCPU the solver leaves free, hand-shakes at every flush, and a file layout
//! that depended on timing. This writes the same stream — the SDK's own store info and
//! recording properties, the chunks as `send_columns` builds them, the blueprint's store from
//! the SDK's blueprint API, the footer with its manifest at the end — through `re_log_encoding`'s
//! `Encoder`, in the order the writer sends, uncompressed (rerun's `FileSink` always
//! LZ4-compresses, ≈ 30 % of the recording's CPU on the fast path; the viewer and `rerun rrd
//! verify` read both). Same instructions in all (callgrind, 200 fast frames: 58.9 M against
//! 57.5 M); the solver thread's involuntary context switches did not measurably fall.
use super::APP_ID;
use rerun::external::re_log_encoding::{CrateVersion, EncodeError, EncodingOptions};
use rerun::external::re_log_types::{LogMsg, SetStoreInfo, StoreId, StoreKind};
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
    Chunk(#[from] ChunkError),
    #[error(transparent)]
    Serialization(#[from] SerializationError),
    #[error(transparent)]
    Stream(#[from] rerun::RecordingStreamError),
}

pub type WriteResult<T> = std::result::Result<T, WriteError>;

/// One recording store written into one file, chunk by chunk, on the calling thread.
pub struct Out {
    enc: Encoder,
    store: StoreId,
}

impl Out {
    /// Create (truncate) the file and write the stream header, the store's info and its
    /// properties (start time), as `RecordingStreamBuilder` would for this application.
    pub fn create(path: &Path) -> WriteResult<Out> {
        let file = BufWriter::with_capacity(1 << 16, File::create(path)?);
        let mut enc = Encoder::new_eager(
            CrateVersion::LOCAL,
            EncodingOptions::PROTOBUF_UNCOMPRESSED,
            file,
        )?;
        let (_, info, properties, ..) = rerun::RecordingStreamBuilder::new(APP_ID).into_args();
        let store = info.store_id.clone();
        enc.append(
            &SetStoreInfo {
                row_id: *RowId::new(),
                info,
            }
            .into(),
        )?;
        let mut out = Out { enc, store };
        if let Some(p) = properties {
            out.log_at(EntityPath::properties(), TimePoint::default(), &p)?;
        }
        Ok(out)
    }

    fn send(&mut self, chunk: Chunk) -> WriteResult<()> {
        let msg = chunk.to_arrow_msg()?;
        self.enc
            .append(&LogMsg::ArrowMsg(self.store.clone(), msg))?;
        Ok(())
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

    /// The blueprint store's messages (its info, its chunks, the activation command), taken
    /// from an in-memory stream the SDK's blueprint API writes into.
    pub fn send_blueprint(
        &mut self,
        blueprint: &rerun::blueprint::Blueprint,
        activation: rerun::blueprint::BlueprintActivation,
    ) -> WriteResult<()> {
        let (mem, storage) = rerun::RecordingStreamBuilder::new(APP_ID)
            .send_properties(false)
            .memory()?;
        blueprint.send(&mem, activation)?;
        for msg in storage.take() {
            let keep = match &msg {
                LogMsg::BlueprintActivationCommand(_) => true,
                m => m.store_id().kind() == StoreKind::Blueprint,
            };
            if keep {
                self.enc.append(&msg)?;
            }
        }
        Ok(())
    }

    /// The end-of-stream marker and the footer (manifest of every chunk), then the buffer.
    pub fn finish(mut self) -> WriteResult<()> {
        self.enc.finish()?;
        let mut w = self.enc.into_inner()?;
        w.flush()?;
        Ok(())
    }
}
