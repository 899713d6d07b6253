//! One store's manifest for the file's footer: a row per chunk (where it lies, its entity, its
//! time range per timeline and per component), plus the store's sorbet schema and its SHA-256 —
//! what `re_log_encoding`'s `RrdManifestBuilder` builds (the test
//! `the_footer_is_the_one_rerun_s_encoder_writes` compares the two), but with the parts that do
//! not change from chunk to chunk kept between builds. Rerun's builder makes and hashes the
//! sorbet schema, and encodes the manifest's own schema, when the file is closed: ≈ 3.9 M of the
//! ≈ 4.3 M instructions the recording's manifest cost after the last step of a run
//! (callgrind). Here they are made by [`Manifest::prepare`] while the writer waits for frames,
//! once the store's columns stop changing (after the first batches), so the end only lays out
//! the rows; [`Manifest::speculate`] makes them ahead for chunks still to come. Rows come from
//! the chunk the writer has, not from parsing its batch back as rerun's builder does.
use re_protos::common::v1alpha1 as common;
use re_sorbet::{BatchType, ChunkBatch, ColumnDescriptor, ComponentColumnDescriptor};
use rerun::external::arrow::array::{
    Array, ArrayRef, BooleanArray, RecordBatch, RecordBatchOptions, StringArray, UInt64Array,
};
use rerun::external::arrow::datatypes::{Field, Schema, SchemaRef};
use rerun::external::arrow::error::ArrowError;
use rerun::external::arrow::ipc::writer::{
    write_message, CompressionContext, DictionaryTracker, IpcDataGenerator, IpcWriteOptions,
};
use rerun::external::re_chunk_store::external::re_chunk::Span;
use rerun::external::re_log_encoding::RawRrdManifest;
use rerun::external::re_log_types::{AbsoluteTimeRange, TimeInt, Timeline, TimelineName};
use rerun::log::{Chunk, ChunkId};
use rerun::{Archetype as _, ComponentBatch as _, ComponentDescriptor, EntityPath};
use std::collections::{BTreeMap, HashMap};
use std::sync::Arc;

/// A store's manifest so far.
#[derive(Default)]
pub struct Manifest {
    sorbet: SorbetColumns,
    /// The sorbet schema and its hash and encoding, while no chunk has changed them.
    sorbet_made: Option<SorbetMade>,
    /// The manifest's own schema and its encoded IPC schema message, while no chunk has added a
    /// column.
    layout_made: Option<Layout>,
    rows: Rows,
    /// Changes of the schema or the layout so far.
    generation: u64,
    /// The parts as they would be after chunks expected at the end ([`Manifest::speculate`]).
    speculation: Option<Box<Speculation>>,
    /// The batch [`Manifest::finish`] encoded: freed with the manifest, not while the run waits.
    encoded: Option<RecordBatch>,
    /// How many times the sorbet schema's parts were made, here or for a speculation (not taken).
    #[cfg(test)]
    made: usize,
}

/// The manifest's schema and its encoded IPC schema message.
type Layout = (SchemaRef, Vec<u8>);

/// What the store's columns would be after some chunks to come, and the parts made for them:
/// taken at the end if the chunks that came gave the same columns.
struct Speculation {
    generation: u64,
    sorbet: SorbetColumns,
    sorbet_made: SorbetMade,
    layout: LayoutKey,
    layout_made: Layout,
}

/// What the manifest's columns are made from: the static components, the timelines, and the
/// components per timeline.
type LayoutKey = (
    Vec<ComponentDescriptor>,
    Vec<Timeline>,
    Vec<((TimelineName, ComponentDescriptor), Timeline)>,
);

/// The per-chunk columns, as rerun's builder keeps them.
#[derive(Default, Clone)]
struct Rows {
    ids: Vec<ChunkId>,
    is_static: Vec<bool>,
    num_rows: Vec<u64>,
    offsets: Vec<u64>,
    sizes: Vec<u64>,
    sizes_uncompressed: Vec<u64>,
    paths: Vec<EntityPath>,
    /// Static data per component.
    statics: BTreeMap<ComponentDescriptor, Index>,
    /// Time ranges per timeline (chunk level).
    temporal: BTreeMap<TimelineName, Temporal>,
    /// Time ranges per timeline and component.
    columns: BTreeMap<(TimelineName, ComponentDescriptor), Temporal>,
}

#[derive(Clone)]
struct Temporal {
    timeline: Timeline,
    index: Index,
}

/// One index column: a row per chunk, padded where a chunk has no such column.
#[derive(Clone)]
struct Index {
    starts: Vec<TimeInt>,
    ends: Vec<TimeInt>,
    has_static_data: Vec<bool>,
    num_rows: Vec<u64>,
}

impl Index {
    fn padded(n: usize) -> Index {
        Index {
            starts: vec![TimeInt::STATIC; n],
            ends: vec![TimeInt::STATIC; n],
            has_static_data: vec![false; n],
            num_rows: vec![0; n],
        }
    }

    fn pad_to(&mut self, n: usize) {
        let k = n.saturating_sub(self.has_static_data.len());
        self.starts.extend(std::iter::repeat_n(TimeInt::STATIC, k));
        self.ends.extend(std::iter::repeat_n(TimeInt::STATIC, k));
        self.has_static_data.extend(std::iter::repeat_n(false, k));
        self.num_rows.extend(std::iter::repeat_n(0, k));
    }

    /// A time range as rerun stores it (an empty one as static, i.e. null).
    fn push_range(&mut self, r: AbsoluteTimeRange) {
        if r == AbsoluteTimeRange::EMPTY {
            self.starts.push(TimeInt::STATIC);
            self.ends.push(TimeInt::STATIC);
        } else {
            self.starts.push(r.min());
            self.ends.push(r.max());
        }
    }
}

/// The store's columns by sorbet column name (as `re_sorbet::SchemaBuilder` keys them), with
/// whether any chunk has them static and whether all have them empty.
#[derive(Default, Clone, PartialEq)]
struct SorbetColumns {
    columns: HashMap<String, (ColumnDescriptor, bool, bool)>,
}

#[derive(Clone)]
struct SorbetMade {
    sha256: [u8; 32],
    encoded: common::Schema,
}

impl SorbetColumns {
    /// Adds a chunk's columns (`re_sorbet::SchemaBuilder::add_chunk`); whether the schema
    /// changed.
    fn add(&mut self, batch: &ChunkBatch) -> bool {
        let mut changed = false;
        for (desc, array) in batch.chunk_schema().columns.iter().zip(batch.columns()) {
            let (is_static, is_empty) = match desc {
                ColumnDescriptor::RowId(_) | ColumnDescriptor::Time(_) => (false, false),
                ColumnDescriptor::Component(_) => (
                    batch.is_static(),
                    array
                        .as_any()
                        .downcast_ref::<rerun::external::arrow::array::ListArray>()
                        .is_some_and(|l| l.values().is_empty()),
                ),
            };
            // The name, not the descriptor, identifies a column (the descriptor carries e.g.
            // whether this chunk is sorted).
            match self.columns.entry(desc.column_name(BatchType::Dataframe)) {
                std::collections::hash_map::Entry::Occupied(mut e) => {
                    let (_, s, empty) = e.get_mut();
                    let (s2, empty2) = (*s | is_static, *empty & is_empty);
                    changed |= (s2, empty2) != (*s, *empty);
                    (*s, *empty) = (s2, empty2);
                }
                std::collections::hash_map::Entry::Vacant(e) => {
                    e.insert((desc.clone(), is_static, is_empty));
                    changed = true;
                }
            }
        }
        changed
    }

    /// The store's fields (`re_sorbet::SchemaBuilder::build`), sorted, so that the encoded
    /// schema does not depend on a hash map's order as rerun's does (the hash sorts them too).
    fn fields(&self) -> Vec<Field> {
        let tombstones = rerun::archetypes::Clear::all_components();
        let mut fields: Vec<Field> = self
            .columns
            .values()
            .map(|(desc, is_static, is_empty)| {
                let mut desc = desc.clone();
                if let ColumnDescriptor::Component(c) = &mut desc {
                    let component = c.component_descriptor();
                    let ComponentColumnDescriptor {
                        is_static: s,
                        is_tombstone,
                        is_semantically_empty,
                        ..
                    } = c;
                    *s = *is_static;
                    *is_semantically_empty = *is_empty;
                    *is_tombstone = tombstones.iter().any(|d| d == &component);
                }
                let mut field = desc.to_arrow_field(BatchType::Dataframe);
                field.metadata_mut().remove("rerun:is_sorted");
                field
            })
            .collect();
        fields.sort();
        fields
    }
}

impl Manifest {
    /// A chunk written at `span` (excluding its message header), `size` bytes uncompressed:
    /// its row (`RrdManifestBuilder::append`), from the chunk and its batch.
    pub fn append(
        &mut self,
        chunk: &Chunk,
        batch: &ChunkBatch,
        span: Span<u64>,
        size: u64,
    ) -> Result<(), ArrowError> {
        if self.sorbet.add(batch) {
            self.sorbet_made = None;
            self.generation += 1;
        }
        let r = &mut self.rows;
        let row = r.ids.len();
        r.ids.push(chunk.id());
        r.is_static.push(chunk.is_static());
        r.num_rows.push(chunk.num_rows() as u64);
        r.offsets.push(span.start);
        r.sizes.push(span.len);
        r.sizes_uncompressed.push(size);
        r.paths.push(chunk.entity_path().clone());
        let n_keys = r.statics.len() + r.temporal.len() + r.columns.len();
        if chunk.is_static() {
            for desc in chunk.components().component_descriptors() {
                let c = r
                    .statics
                    .entry(desc.clone())
                    .or_insert_with(|| Index::padded(row));
                c.starts.push(TimeInt::STATIC);
                c.ends.push(TimeInt::STATIC);
                c.has_static_data.push(true);
            }
        } else {
            for (name, time) in chunk.timelines() {
                let timeline = *time.timeline();
                let t = r.temporal.entry(*name).or_insert_with(|| Temporal {
                    timeline,
                    index: Index::padded(row),
                });
                t.index.push_range(time.time_range());
                t.index.has_static_data.push(false);
                for (component, range) in time.time_range_per_component(chunk.components()) {
                    let Some(col) = chunk.components().get(component) else {
                        return Err(ArrowError::SchemaError(format!(
                            "chunk {}: a time range for a component it does not have",
                            chunk.id()
                        )));
                    };
                    let c = r
                        .columns
                        .entry((*name, col.descriptor.clone()))
                        .or_insert_with(|| Temporal {
                            timeline,
                            index: Index::padded(row),
                        });
                    c.index.push_range(range);
                    let list = &col.list_array;
                    c.index
                        .num_rows
                        .push(list.len().saturating_sub(list.null_count()) as u64);
                    c.index.has_static_data.push(true);
                }
            }
        }
        r.pad();
        if r.statics.len() + r.temporal.len() + r.columns.len() != n_keys {
            self.layout_made = None;
            self.generation += 1;
        }
        Ok(())
    }

    /// Makes the sorbet schema with its hash and encoding, and the manifest's schema with its
    /// IPC message, if a chunk changed them since: cheap when nothing did. For the writer to
    /// call when it has nothing else to do.
    pub fn prepare(&mut self) -> Result<(), ArrowError> {
        if let Some(s) = &self.speculation {
            if self.sorbet_made.is_none() && s.sorbet == self.sorbet {
                self.sorbet_made = Some(s.sorbet_made.clone());
            }
            if self.layout_made.is_none() && s.layout == self.rows.layout_key() {
                self.layout_made = Some(s.layout_made.clone());
            }
        }
        if self.sorbet_made.is_none() {
            #[cfg(test)]
            {
                self.made += 1;
            }
            let schema = Schema::new(self.sorbet.fields());
            let sha256 = RawRrdManifest::compute_sorbet_schema_sha256(&schema)?;
            let encoded = common::Schema::try_from(&schema)?;
            self.sorbet_made = Some(SorbetMade { sha256, encoded });
        }
        if self.layout_made.is_none() {
            let schema = Arc::new(Schema::new(self.rows.fields()));
            let mut ipc = Vec::new();
            let options = IpcWriteOptions::default();
            let message = IpcDataGenerator::default().schema_to_bytes_with_dictionary_tracker(
                &schema,
                &mut DictionaryTracker::new(false),
                &options,
            );
            write_message(&mut ipc, message, &options)?;
            self.layout_made = Some((schema, ipc));
        }
        Ok(())
    }

    /// Whether [`Manifest::prepare`] has anything to do.
    pub fn needs_prepare(&self) -> bool {
        self.sorbet_made.is_none() || self.layout_made.is_none()
    }

    /// Whether the parts are made and no speculation has been made on them.
    pub fn may_speculate(&self) -> bool {
        !self.needs_prepare()
            && self
                .speculation
                .as_ref()
                .is_none_or(|s| s.generation != self.generation)
    }

    /// Makes the parts as they would be after `chunks` (not written; their rows are not kept):
    /// the end then makes nothing if the chunks that come last bring the same columns — the
    /// last frame's area function and formants, whose columns a fast run first has at its end.
    pub fn speculate(&mut self, chunks: &[Chunk]) -> Result<(), ArrowError> {
        let mut m = Manifest {
            sorbet: self.sorbet.clone(),
            rows: self.rows.columns_only(),
            ..Manifest::default()
        };
        for c in chunks {
            let batch = c
                .to_chunk_batch()
                .map_err(|e| ArrowError::ExternalError(Box::new(e)))?;
            m.append(c, &batch, Span { start: 0, len: 0 }, 0)?;
        }
        // Chunks that bring no new column (the first frame had its acoustics too) leave the
        // parts as they are: taken, not made again (≈ 4.4 M instructions, callgrind).
        if m.sorbet == self.sorbet {
            m.sorbet_made.clone_from(&self.sorbet_made);
        }
        if m.rows.layout_key() == self.rows.layout_key() {
            m.layout_made.clone_from(&self.layout_made);
        }
        m.prepare()?;
        #[cfg(test)]
        {
            self.made += m.made;
        }
        let (Some(sorbet_made), Some(layout_made)) = (m.sorbet_made, m.layout_made) else {
            unreachable!("prepared just above");
        };
        self.speculation = Some(Box::new(Speculation {
            generation: self.generation,
            layout: m.rows.layout_key(),
            sorbet: m.sorbet,
            sorbet_made,
            layout_made,
        }));
        Ok(())
    }

    /// The store's manifest as the footer carries it (`RrdManifest`, what `ToTransport` makes
    /// of rerun's `RawRrdManifest`), its rows an uncompressed Arrow IPC stream like the
    /// chunks'. Once: it takes the rows. What it leaves (the schemas, the speculation, the
    /// encoded batch) is freed when the manifest drops — after the file is complete, where the
    /// writer drops it: freeing them here took ≈ 0.1 ms of the run's wait at its end (timed).
    pub fn finish(
        &mut self,
        store: rerun::external::re_log_types::StoreId,
    ) -> Result<re_protos::log_msg::v1alpha1::RrdManifest, ArrowError> {
        self.prepare()?;
        let (Some(sorbet), Some((schema, mut ipc))) =
            (self.sorbet_made.take(), self.layout_made.take())
        else {
            unreachable!("prepared just above");
        };
        let rows = std::mem::take(&mut self.rows);
        let num_rows = rows.ids.len();
        let batch = RecordBatch::try_new_with_options(
            schema,
            rows.into_columns(),
            &RecordBatchOptions::new().with_row_count(Some(num_rows)),
        )?;
        // The batch after the schema message made before, then the end-of-stream marker: what
        // `StreamWriter` writes (no dictionaries here).
        let options = IpcWriteOptions::default();
        let (dictionaries, message) = IpcDataGenerator::default().encode(
            &batch,
            &mut DictionaryTracker::new(false),
            &options,
            &mut CompressionContext::default(),
        )?;
        for d in dictionaries {
            write_message(&mut ipc, d, &options)?;
        }
        write_message(&mut ipc, message, &options)?;
        ipc.extend_from_slice(&[0xff, 0xff, 0xff, 0xff, 0, 0, 0, 0]);
        self.encoded = Some(batch);
        Ok(re_protos::log_msg::v1alpha1::RrdManifest {
            store_id: Some(store.into()),
            sorbet_schema_sha256: Some(sorbet.sha256.to_vec().into()),
            sorbet_schema: Some(sorbet.encoded),
            data: Some(common::DataframePart {
                encoder_version: common::EncoderVersion::V0 as i32,
                uncompressed_size: ipc.len() as u64,
                payload: Some(ipc.into()),
                compression: common::Compression::None as i32,
            }),
        })
    }
}

impl Rows {
    /// The same index columns without their rows: all a speculation needs (the layout depends
    /// on the columns only), instead of a copy of every chunk's row.
    fn columns_only(&self) -> Rows {
        let empty = |t: &Temporal| Temporal {
            timeline: t.timeline,
            index: Index::padded(0),
        };
        Rows {
            statics: self
                .statics
                .keys()
                .map(|k| (k.clone(), Index::padded(0)))
                .collect(),
            temporal: self.temporal.iter().map(|(k, t)| (*k, empty(t))).collect(),
            columns: self
                .columns
                .iter()
                .map(|(k, t)| (k.clone(), empty(t)))
                .collect(),
            ..Rows::default()
        }
    }

    fn layout_key(&self) -> LayoutKey {
        (
            self.statics.keys().cloned().collect(),
            self.temporal.values().map(|t| t.timeline).collect(),
            self.columns
                .iter()
                .map(|(k, c)| (k.clone(), c.timeline))
                .collect(),
        )
    }

    /// Pads every index column to a row per chunk (`RrdManifestBuilder::pad_index_columns`);
    /// a component with temporal data also gets a static column.
    fn pad(&mut self) {
        for (_, desc) in self.columns.keys() {
            if !self.statics.contains_key(desc) {
                self.statics.insert(desc.clone(), Index::padded(0));
            }
        }
        let n = self.ids.len();
        for c in self.statics.values_mut() {
            c.pad_to(n);
        }
        for c in self.temporal.values_mut().chain(self.columns.values_mut()) {
            c.index.pad_to(n);
        }
    }

    /// The manifest's fields, in its columns' order (`RrdManifestBuilder::fields`).
    fn fields(&self) -> Vec<Field> {
        let mut f = vec![
            RawRrdManifest::field_chunk_entity_path(),
            RawRrdManifest::field_chunk_id(),
            RawRrdManifest::field_chunk_is_static(),
            RawRrdManifest::field_chunk_num_rows(),
            RawRrdManifest::field_chunk_byte_offset(),
            RawRrdManifest::field_chunk_byte_size(),
            RawRrdManifest::field_chunk_byte_size_uncompressed(),
        ];
        f.extend(
            self.statics
                .keys()
                .map(RawRrdManifest::field_has_static_data),
        );
        for t in self.temporal.values() {
            f.push(RawRrdManifest::field_index_start(&t.timeline, None));
            f.push(RawRrdManifest::field_index_end(&t.timeline, None));
        }
        for ((_, desc), c) in &self.columns {
            f.push(RawRrdManifest::field_index_start(&c.timeline, Some(desc)));
            f.push(RawRrdManifest::field_index_end(&c.timeline, Some(desc)));
            f.push(RawRrdManifest::field_index_num_rows(
                &c.timeline,
                Some(desc),
            ));
        }
        f
    }

    /// The manifest's columns (`RrdManifestBuilder::into_columns`).
    fn into_columns(self) -> Vec<ArrayRef> {
        let bounds = |t: &Timeline, v: &[TimeInt]| -> ArrayRef {
            t.typ().make_arrow_array_from_time_ints(v.iter().copied())
        };
        let ids = self
            .ids
            .to_arrow()
            .expect("chunk ids always convert to arrow");
        let mut out: Vec<ArrayRef> = vec![
            Arc::new(StringArray::from_iter_values(
                self.paths.iter().map(|p| p.to_string()),
            )),
            ids,
            Arc::new(BooleanArray::from(self.is_static)),
            Arc::new(UInt64Array::from(self.num_rows)),
            Arc::new(UInt64Array::from(self.offsets)),
            Arc::new(UInt64Array::from(self.sizes)),
            Arc::new(UInt64Array::from(self.sizes_uncompressed)),
        ];
        for c in self.statics.into_values() {
            out.push(Arc::new(BooleanArray::from(c.has_static_data)));
        }
        for t in self.temporal.values() {
            out.push(bounds(&t.timeline, &t.index.starts));
            out.push(bounds(&t.timeline, &t.index.ends));
        }
        for c in self.columns.into_values() {
            out.push(bounds(&c.timeline, &c.index.starts));
            out.push(bounds(&c.timeline, &c.index.ends));
            out.push(Arc::new(UInt64Array::from(c.index.num_rows)));
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rerun::external::re_log_encoding::{RrdManifestBuilder, ToApplication};
    use rerun::external::re_log_types::StoreId;
    use rerun::log::RowId;
    use rerun::time::TimePoint;
    use rerun::{Points3D, Scalars, TextDocument, Timeline};

    fn at(k: i64) -> TimePoint {
        let mut t = TimePoint::default();
        t.insert(Timeline::new_sequence("step"), k);
        if k % 2 == 0 {
            t.insert(Timeline::new_duration("time"), k * 1_000_000);
        }
        t
    }

    /// Chunks whose store schema changes in every way a chunk can change it, also after the
    /// parts were made: a new entity, a new component of a known entity, a new timeline, a
    /// column first empty then not (metadata only), a static chunk on a temporal entity.
    fn chunks() -> Vec<Chunk> {
        let one = |path: &str, time: TimePoint, data: &dyn rerun::AsComponents| {
            Chunk::builder(path)
                .with_archetype(RowId::new(), time, data)
                .build()
                .unwrap()
        };
        let pts = |n: usize| Points3D::new((0..n).map(|i| [i as f32, 0.0, 1.0]));
        vec![
            one("scene", TimePoint::default(), &TextDocument::new("static")),
            one("a", at(1), &Scalars::new([1.0])),
            one("a", at(2), &Scalars::new([2.0])),
            one("p", at(2), &pts(0)),
            one("a", TimePoint::default(), &Scalars::new([0.0])),
            one("b", at(5), &Scalars::new([3.0])),
            one("b", at(6), &Scalars::new([4.0])),
            one("p", at(3), &pts(0).with_radii(Vec::<f32>::new())),
            // The last change: positions no longer empty.
            one("p", at(3), &pts(4)),
            one("p", at(4), &pts(2)),
        ]
    }

    #[test]
    fn parts_made_ahead_give_rerun_s_manifest() {
        let store = StoreId::random(rerun::StoreKind::Recording, "test");
        let mut ours = Manifest::default();
        let mut theirs = RrdManifestBuilder::default();
        let mut start = 100;
        let mut prepared = 0;
        for c in chunks() {
            let batch = c.to_chunk_batch().unwrap();
            let span = Span {
                start,
                len: 17 + start % 5,
            };
            start += 40;
            theirs.append(&batch, span, span.len + 3).unwrap();
            ours.append(&c, &batch, span, span.len + 3).unwrap();
            if ours.needs_prepare() {
                prepared += 1;
            }
            ours.prepare().unwrap();
            assert!(!ours.needs_prepare());
        }
        assert!(prepared >= 7, "the schema changed {prepared} times");
        let theirs = theirs.build(store.clone()).unwrap();
        let ours = ours.finish(store).unwrap().to_application(()).unwrap();
        ours.sanity_check_heavy().unwrap();
        assert_eq!(ours.sorbet_schema_sha256, theirs.sorbet_schema_sha256);
        let sorted = |s: &Schema| {
            let mut f = s.fields().to_vec();
            f.sort();
            f
        };
        assert_eq!(sorted(&ours.sorbet_schema), sorted(&theirs.sorbet_schema));
        assert_eq!(ours.data, theirs.data);
    }

    /// Parts made for chunks still to come are taken when those chunks come, and give rerun's
    /// manifest; chunks with other columns do not take them.
    #[test]
    fn speculated_parts_are_taken_when_the_chunks_come() {
        let store = StoreId::random(rerun::StoreKind::Recording, "test");
        let cs = chunks();
        let (first, last) = cs.split_at(cs.len() - 3);
        let mut ours = Manifest::default();
        let mut theirs = RrdManifestBuilder::default();
        let span = Span { start: 8, len: 9 };
        for c in first {
            let batch = c.to_chunk_batch().unwrap();
            theirs.append(&batch, span, 9).unwrap();
            ours.append(c, &batch, span, 9).unwrap();
        }
        ours.prepare().unwrap();
        // Other chunks first: a speculation that does not come true.
        assert!(ours.may_speculate());
        ours.speculate(&cs[1..2]).unwrap();
        ours.speculate(last).unwrap_or_else(|_| unreachable!());
        assert!(
            !ours.may_speculate(),
            "one speculation per state of the columns"
        );
        ours.speculation = None;
        ours.speculate(&[one_more()]).unwrap();
        let mut wrong = ours.speculation.take();
        ours.speculate(last).unwrap();
        let made = ours.made;
        for c in last {
            let batch = c.to_chunk_batch().unwrap();
            theirs.append(&batch, span, 9).unwrap();
            ours.append(c, &batch, span, 9).unwrap();
        }
        assert!(ours.needs_prepare(), "the last chunks changed the columns");
        let theirs = theirs.build(store.clone()).unwrap();
        // With the wrong speculation the parts are made again.
        let mut again = Manifest {
            sorbet: ours.sorbet.clone(),
            rows: ours.rows.clone(),
            speculation: wrong.take(),
            ..Manifest::default()
        };
        again.prepare().unwrap();
        assert_eq!(again.made, 1);
        let ours = {
            ours.prepare().unwrap();
            assert_eq!(ours.made, made, "taken, not made");
            ours.finish(store).unwrap().to_application(()).unwrap()
        };
        assert_eq!(ours.sorbet_schema_sha256, theirs.sorbet_schema_sha256);
        assert_eq!(ours.data, theirs.data);
    }

    /// A speculation whose chunks bring no new column takes the parts already made.
    #[test]
    fn a_speculation_on_known_columns_makes_nothing() {
        let cs = chunks();
        let mut m = Manifest::default();
        for c in &cs {
            m.append(
                c,
                &c.to_chunk_batch().unwrap(),
                Span { start: 0, len: 1 },
                1,
            )
            .unwrap();
        }
        m.prepare().unwrap();
        let made = m.made;
        m.speculate(&cs[..1]).unwrap();
        assert_eq!(m.made, made, "taken");
        let s = m.speculation.as_ref().unwrap();
        assert_eq!(s.sorbet_made.sha256, m.sorbet_made.as_ref().unwrap().sha256);
        assert_eq!(s.layout_made.1, m.layout_made.as_ref().unwrap().1);
        m.speculation = None;
        m.speculate(&[one_more()]).unwrap();
        assert_eq!(m.made, made + 1, "a new column: made");
    }

    fn one_more() -> Chunk {
        Chunk::builder("elsewhere")
            .with_archetype(RowId::new(), at(9), &Scalars::new([9.0]))
            .build()
            .unwrap()
    }

    /// A column first empty, then not, changes the schema without a new column.
    #[test]
    fn emptiness_alone_changes_the_schema() {
        let mut m = Manifest::default();
        let cs = chunks();
        for c in &cs[..8] {
            m.append(
                c,
                &c.to_chunk_batch().unwrap(),
                Span { start: 0, len: 1 },
                1,
            )
            .unwrap();
        }
        m.prepare().unwrap();
        let c = &cs[8];
        m.append(
            c,
            &c.to_chunk_batch().unwrap(),
            Span { start: 0, len: 1 },
            1,
        )
        .unwrap();
        assert!(m.sorbet_made.is_none() && m.layout_made.is_some());
    }
}
