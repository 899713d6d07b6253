//! Recordings (issue 8): write a short run to an .rrd, read it back with the SDK's decoder, and
//! check the entity paths, the frames per timeline and the values of known frames.
use glossa::model::Model;
use glossa::muscle::units::{parse_activations, unit_index, N_UNITS};
use glossa::record::geometry::{cm, Scene};
use glossa::record::{Acoustics, Field, Frame, RecordOptions, Recorder, SolverStats};
use glossa::sim::Simulator;
use glossa::system::build::EffectOptions;
use rerun::external::re_log_encoding::rrd::DecoderApp;
use rerun::external::re_log_types::{LogMsg, StoreKind};
use rerun::log::Chunk;
use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// Every data chunk of the recording store, and whether a blueprint store came with it.
fn read(path: &Path) -> (Vec<Chunk>, bool) {
    let f = std::io::BufReader::new(std::fs::File::open(path).expect("open rrd"));
    let mut chunks = Vec::new();
    let mut blueprint = false;
    for m in DecoderApp::decode_eager(f).expect("an rrd stream") {
        match m.expect("decodes") {
            LogMsg::ArrowMsg(store, msg) => {
                if store.kind() == StoreKind::Blueprint {
                    blueprint = true;
                } else {
                    chunks.push(Chunk::from_arrow_msg(&msg).expect("chunk"));
                }
            }
            LogMsg::SetStoreInfo(_) | LogMsg::BlueprintActivationCommand(_) => {}
        }
    }
    (chunks, blueprint)
}

/// Scalar values of `entity` (all its series) keyed by their time on `timeline`.
fn scalars(chunks: &[Chunk], entity: &str, timeline: &'static str) -> BTreeMap<i64, Vec<f64>> {
    let id = rerun::Scalars::descriptor_scalars().component;
    let mut out = BTreeMap::new();
    for c in chunks
        .iter()
        .filter(|c| c.entity_path().to_string() == entity)
    {
        let Some(tc) = c.timelines().get(&timeline.into()) else {
            continue;
        };
        for (t, v) in tc.times_raw().iter().zip(c.iter_slices::<f64>(id)) {
            out.insert(*t, v.to_vec());
        }
    }
    out
}

/// Distinct times of `entity` on `timeline`.
fn times(chunks: &[Chunk], entity: &str, timeline: &'static str) -> BTreeSet<i64> {
    chunks
        .iter()
        .filter(|c| c.entity_path().to_string() == entity)
        .filter_map(|c| c.timelines().get(&timeline.into()))
        .flat_map(|tc| tc.times_raw().iter().copied())
        .collect()
}

#[test]
fn a_short_run_reads_back_with_paths_frames_and_values() {
    let dir = std::env::temp_dir().join(format!("glossa-record-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("short.rrd");
    let mut sim = Simulator::new(Model::default_model(1).unwrap(), &EffectOptions::default());
    let zero = [0.0; N_UNITS];
    sim.equilibrate(&zero, 0.0).unwrap();
    let target = sim.posture();
    let opts = RecordOptions {
        field: Field::Strain,
        acoustics: Acoustics::Every(1),
        every: 1,
    };
    let scene = Scene::from_sim(&sim);
    let mut rec = Recorder::create(&path, &sim, &opts).unwrap();
    // Three static "controller iterations" toward GGp = 0.3, then four dynamic steps.
    let mut reported = Vec::new();
    for (i, a) in [0.1, 0.2, 0.3].into_iter().enumerate() {
        let act = parse_activations(&format!("GGp={a}")).unwrap();
        let st = sim.equilibrate(&act, 0.0).unwrap();
        let f = Frame::from_sim(&sim, &act)
            .at_iteration(i)
            .with_target(Some(target))
            .with_solver(SolverStats {
                newton_iterations: st.iterations,
                residual: Some(st.residual),
                wall_ms: st.wall_ms,
            });
        reported.push((act, sim.posture().distance(&target), st.iterations));
        rec.record(f);
    }
    let act = parse_activations("GGp=0.3,MH=0.2").unwrap();
    let mut ds = sim.start_dynamic(&act, 0.0).unwrap();
    for _ in 0..4 {
        sim.step(&mut ds, &act, 0.005).unwrap();
        rec.record(Frame::from_sim(&sim, &act).at_time(ds.t));
    }
    let last_x = sim.positions();
    let last_acoustics =
        glossa::record::state::acoustics(&scene, &Frame::from_sim(&sim, &act).at_time(ds.t));
    let summary = rec.finish().unwrap();
    assert_eq!(summary.frames, 7);

    let (chunks, blueprint) = read(&path);
    assert!(blueprint, "the recording carries its blueprint");
    let paths: BTreeSet<String> = chunks.iter().map(|c| c.entity_path().to_string()).collect();
    for p in [
        "/world",
        "/world/wall",
        "/world/jaw",
        "/world/jaw/mesh",
        "/world/hyoid",
        "/world/hyoid/mesh",
        "/world/tongue",
        "/world/fibres",
        "/world/posture",
        "/world/target",
        "/world/contour",
        "/activation",
        "/distance_cm",
        "/acoustics/area_function",
        "/acoustics/formants",
        "/solver/newton_iterations",
        "/solver/residual_n",
        "/jaw_angle_deg",
        "/recording",
    ] {
        assert!(paths.contains(p), "{p} missing; entities: {paths:?}");
    }
    // Frames per timeline: the tongue is logged once per frame on its own timeline.
    assert_eq!(times(&chunks, "/world/tongue", "iteration").len(), 3);
    let t = times(&chunks, "/world/tongue", "sim_time");
    assert_eq!(t.len(), 4);
    assert_eq!(*t.last().unwrap(), 20_000_000, "4 steps of 5 ms, in ns");
    // The tongue's topology is static, sent once; frames carry only positions and colours, and
    // the last frame's positions are the engine's surface nodes (cm, f32).
    let tris = rerun::Mesh3D::descriptor_triangle_indices().component;
    let pos = rerun::Mesh3D::descriptor_vertex_positions().component;
    let tongue: Vec<&Chunk> = chunks
        .iter()
        .filter(|c| c.entity_path().to_string() == "/world/tongue")
        .collect();
    let with_tris: Vec<&&Chunk> = tongue
        .iter()
        .filter(|c| c.components().contains_component(tris))
        .collect();
    assert_eq!(with_tris.len(), 1, "triangles logged once");
    assert!(with_tris[0].is_static());
    let t0: Vec<&[[u32; 3]]> = with_tris[0].iter_slices::<[u32; 3]>(tris).collect();
    assert_eq!(t0.len(), 1);
    assert_eq!(t0[0], scene.triangles.as_slice());
    let mut last: Option<(i64, Vec<[f32; 3]>)> = None;
    for c in tongue.iter().filter(|c| !c.is_static()) {
        let Some(tc) = c.timelines().get(&"sim_time".into()) else {
            continue;
        };
        for (t, p) in tc.times_raw().iter().zip(c.iter_slices::<[f32; 3]>(pos)) {
            if last.as_ref().is_none_or(|l| *t > l.0) {
                last = Some((*t, p.to_vec()));
            }
        }
    }
    let (tl, p) = last.expect("tongue frames on sim_time");
    assert_eq!(tl, 20_000_000);
    let want: Vec<[f32; 3]> = scene
        .surface_nodes
        .iter()
        .map(|&n| cm(&last_x[n]))
        .collect();
    assert_eq!(
        p, want,
        "the last frame's vertices are the engine's positions"
    );
    // Fibres: one strip per fibre of every unit, each labelled with its unit (static).
    let n_fibres: usize = scene.fibres().iter().map(Vec::len).sum();
    let strips = rerun::LineStrips3D::descriptor_strips().component;
    for c in chunks
        .iter()
        .filter(|c| c.entity_path().to_string() == "/world/fibres" && !c.is_static())
    {
        for row in c.iter_component_offsets(strips) {
            assert_eq!(row.len, n_fibres, "strips per frame");
        }
    }
    let labels = rerun::LineStrips3D::descriptor_labels().component;
    let fibre_labels: Vec<String> = chunks
        .iter()
        .filter(|c| c.entity_path().to_string() == "/world/fibres" && c.is_static())
        .flat_map(|c| {
            c.iter_slices::<String>(labels)
                .flatten()
                .collect::<Vec<_>>()
        })
        .map(|s| s.to_string())
        .collect();
    assert_eq!(fibre_labels.len(), n_fibres);
    let ggp = scene.fibres()[unit_index("GGp").unwrap()].len();
    assert!(ggp > 0 && fibre_labels.iter().filter(|l| *l == "GGp").count() == ggp);
    // Values of known frames: the activations and distances the simulator reported.
    let d = scalars(&chunks, "/distance_cm", "iteration");
    let its = scalars(&chunks, "/solver/newton_iterations", "iteration");
    // The 18 activations: one entity, one scalar per unit in thesis order.
    let act = scalars(&chunks, "/activation", "iteration");
    assert_eq!(act.len(), 3);
    for (i, (a, _, _)) in reported.iter().enumerate() {
        assert_eq!(act[&(i as i64)], a.to_vec(), "activations at iteration {i}");
    }
    for (i, (_, dist, n)) in reported.iter().enumerate() {
        assert!((d[&(i as i64)][0] - dist).abs() < 1e-12);
        assert_eq!(its[&(i as i64)], [*n as f64]);
    }
    let mh = unit_index("MH").unwrap();
    let steps = scalars(&chunks, "/activation", "sim_time");
    assert_eq!(steps.len(), 4);
    assert!(steps.values().all(|v| v.len() == N_UNITS && v[mh] == 0.2));
    // The last frame's area function: one bar per section, the section lengths (widths) those
    // of the extractor's profile; its formants the extractor's F1–F4.
    let (profile, hz) = last_acoustics.expect("the last frame's tract extracts");
    let wid = rerun::BarChart::descriptor_widths().component;
    let last_t = (0.02e9_f64).round() as i64;
    let mut widths = None;
    for c in chunks
        .iter()
        .filter(|c| c.entity_path().to_string() == "/acoustics/area_function" && !c.is_static())
    {
        let Some(tc) = c.timelines().get(&"sim_time".into()) else {
            continue;
        };
        for (t, w) in tc.times_raw().iter().zip(c.iter_slices::<f32>(wid)) {
            if *t == last_t {
                widths = Some(w.to_vec());
            }
        }
    }
    let mut start = 0.0;
    let want: Vec<f32> = profile
        .iter()
        .map(|p| {
            let len = 2.0 * (p[0] - start);
            start += len;
            len as f32
        })
        .collect();
    assert_eq!(widths.expect("a bar chart at 20 ms"), want);
    assert_eq!(
        scalars(&chunks, "/acoustics/formants", "sim_time")[&last_t],
        hz
    );
    // Formants are finite and ordered on every frame.
    let fm = scalars(&chunks, "/acoustics/formants", "sim_time");
    assert_eq!(fm.len(), 4);
    for (k, v) in &fm {
        assert!(v.len() == 4 && v[0] > 100.0, "F1…F4 {v:?} at {k}");
        assert!(v.windows(2).all(|w| w[0] < w[1]), "ordered: {v:?} at {k}");
    }
    // The formants' series names are static.
    let names = rerun::SeriesLines::descriptor_names().component;
    let named = |e: &str| -> Vec<String> {
        chunks
            .iter()
            .filter(|c| c.entity_path().to_string() == e && c.is_static())
            .flat_map(|c| c.iter_slices::<String>(names).flatten().collect::<Vec<_>>())
            .map(|s| s.to_string())
            .collect()
    };
    assert_eq!(named("/acoustics/formants"), ["F1", "F2", "F3", "F4"]);
    assert_eq!(
        named("/activation"),
        glossa::muscle::units::UNIT_NAMES[..N_UNITS]
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// Frames (indices into the run) that carry F1, for a run of `n` dynamic steps.
fn acoustic_frames(
    sim: &mut Simulator,
    rest: &[f64],
    n: usize,
    acoustics: Acoustics,
) -> Vec<usize> {
    let path = std::env::temp_dir().join(format!(
        "glossa-record-cadence-{}-{acoustics:?}.rrd",
        std::process::id()
    ));
    sim.set_q(rest);
    let opts = RecordOptions {
        field: Field::Displacement,
        acoustics,
        every: 1,
    };
    let act = parse_activations("GGp=0.2").unwrap();
    let mut rec = Recorder::create(&path, sim, &opts).unwrap();
    let mut ds = sim.start_dynamic(&act, 0.0).unwrap();
    for _ in 0..n {
        sim.step(&mut ds, &act, 0.005).unwrap();
        rec.record(Frame::from_sim(sim, &act).at_time(ds.t));
    }
    rec.finish().unwrap();
    let (chunks, _) = read(&path);
    let _ = std::fs::remove_file(&path);
    let steps = times(&chunks, "/world/tongue", "sim_time");
    assert_eq!(steps.len(), n, "every frame has its tongue");
    let f1 = scalars(&chunks, "/acoustics/formants", "sim_time");
    assert_eq!(
        times(&chunks, "/acoustics/area_function", "sim_time"),
        f1.keys().copied().collect(),
        "area function and formants on the same frames"
    );
    steps
        .iter()
        .enumerate()
        .filter(|(_, t)| f1.contains_key(t))
        .map(|(i, _)| i)
        .collect()
}

#[test]
fn acoustics_follow_their_cadence_and_the_last_frame_has_them() {
    let mut sim = Simulator::new(Model::default_model(1).unwrap(), &EffectOptions::default());
    sim.equilibrate(&[0.0; N_UNITS], 0.0).unwrap();
    let rest = sim.q().to_vec();
    assert_eq!(
        acoustic_frames(&mut sim, &rest, 5, Acoustics::Every(2)),
        [0, 2, 4]
    );
    assert_eq!(
        acoustic_frames(&mut sim, &rest, 6, Acoustics::Every(4)),
        [0, 4, 5]
    );
    assert!(acoustic_frames(&mut sim, &rest, 3, Acoustics::Off).is_empty());
    // Auto depends on how far the writer lags; the first and the last frame always have them.
    let auto = acoustic_frames(&mut sim, &rest, 6, Acoustics::Auto);
    assert_eq!(auto.first(), Some(&0), "{auto:?}");
    assert_eq!(auto.last(), Some(&5), "{auto:?}");
}

#[test]
fn a_last_frame_without_a_tract_gets_an_acoustics_error_entry() {
    // The last frame's area function and formants come from the solver's thread in two
    // messages; a tract that cannot be extracted sends the first only, as an error.
    let sim = Simulator::new(Model::default_model(1).unwrap(), &EffectOptions::default());
    let path =
        std::env::temp_dir().join(format!("glossa-record-notract-{}.rrd", std::process::id()));
    let opts = RecordOptions {
        field: Field::Displacement,
        acoustics: Acoustics::Auto,
        every: 1,
    };
    let zero = [0.0; N_UNITS];
    let mut rec = Recorder::create(&path, &sim, &opts).unwrap();
    rec.record(Frame::from_sim(&sim, &zero).at_time(0.0));
    // A lip tube the table does not have: no tract.
    let last = Frame::from_sim(&sim, &zero)
        .at_time(0.005)
        .with_lips(Some("no-such-vowel".into()));
    rec.record(last);
    assert_eq!(rec.finish().unwrap().frames, 2);
    let (chunks, _) = read(&path);
    let _ = std::fs::remove_file(&path);
    assert_eq!(times(&chunks, "/world/tongue", "sim_time").len(), 2);
    let errors = times(&chunks, "/acoustics/error", "sim_time");
    assert_eq!(errors.len(), 1, "one error entry, at the last frame's time");
    let f1 = scalars(&chunks, "/acoustics/formants", "sim_time");
    assert_eq!(f1.len(), 1, "formants of the first frame only");
    assert!(!f1.contains_key(errors.first().unwrap()));
    assert_eq!(
        times(&chunks, "/acoustics/area_function", "sim_time").len(),
        1
    );
}

#[test]
fn bad_record_names_are_rejected() {
    assert!(glossa::record::resolve_path("run.json").is_err());
    assert!(glossa::record::resolve_path("").is_err());
    assert_eq!(
        glossa::record::resolve_path("run.rrd").unwrap(),
        Path::new("recordings/run.rrd")
    );
    assert_eq!(
        glossa::record::resolve_path("/tmp/x/run.rrd").unwrap(),
        Path::new("/tmp/x/run.rrd")
    );
}

/// A path that cannot be opened for writing fails `create` at once, naming the file (the file
/// itself is created on the writer thread), and a previous recording there is replaced whole.
#[test]
fn unwritable_paths_fail_at_create_and_old_files_are_replaced() {
    let dir = std::env::temp_dir().join(format!("glossa-record-paths-{}", std::process::id()));
    let taken = dir.join("taken.rrd");
    std::fs::create_dir_all(&taken).unwrap();
    let sim = Simulator::new(Model::default_model(1).unwrap(), &EffectOptions::default());
    let opts = RecordOptions {
        field: Field::Displacement,
        acoustics: Acoustics::Off,
        every: 1,
    };
    let e = Recorder::create(&taken, &sim, &opts)
        .err()
        .expect("a folder is not a file");
    assert!(e.to_string().contains("taken.rrd: cannot record"), "{e}");
    // An older, longer file at the path: the new recording is whole and readable.
    let path = dir.join("again.rrd");
    std::fs::write(&path, vec![7u8; 1 << 22]).unwrap();
    let act = [0.0; N_UNITS];
    let mut rec = Recorder::create(&path, &sim, &opts).unwrap();
    rec.record(Frame::from_sim(&sim, &act).at_time(0.0));
    assert_eq!(rec.finish().unwrap().frames, 1);
    assert!(std::fs::metadata(&path).unwrap().len() < 1 << 22);
    let (chunks, blueprint) = read(&path);
    assert!(blueprint && times(&chunks, "/world/tongue", "sim_time").len() == 1);
    // The old file is unlinked, not truncated (see `file.rs`): through a symbolic link its
    // target is replaced and the link stays; a device is written as it is, never removed.
    #[cfg(unix)]
    {
        let link = dir.join("link.rrd");
        std::os::unix::fs::symlink(&path, &link).unwrap();
        let mut rec = Recorder::create(&link, &sim, &opts).unwrap();
        rec.record(Frame::from_sim(&sim, &act).at_time(0.0));
        rec.record(Frame::from_sim(&sim, &act).at_time(1.0));
        assert_eq!(rec.finish().unwrap().frames, 2);
        assert!(std::fs::symlink_metadata(&link).unwrap().is_symlink());
        let (chunks, _) = read(&path);
        assert_eq!(times(&chunks, "/world/tongue", "sim_time").len(), 2);
        let null = Path::new("/dev/null");
        if null.exists() {
            let mut rec = Recorder::create(null, &sim, &opts).unwrap();
            rec.record(Frame::from_sim(&sim, &act).at_time(0.0));
            assert_eq!(rec.finish().unwrap().frames, 1);
            use std::os::unix::fs::FileTypeExt;
            assert!(std::fs::metadata(null)
                .unwrap()
                .file_type()
                .is_char_device());
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// Frames are sent columnar, the tongue and fibres in chunks of 64 rows: 150 frames (full
/// chunks, partial ones cut by a change of timeline and sent at finish) read back frame by
/// frame, each with its own values; a non-finite activation leaves out that frame's activations;
/// the fibres' colours and radii are sent on the frames whose activations changed (and again
/// after the change of timeline), not on the frames that repeat them.
#[test]
fn batched_frames_read_back_each_with_its_values() {
    let path = std::env::temp_dir().join(format!("glossa-record-batch-{}.rrd", std::process::id()));
    let sim = Simulator::new(Model::default_model(1).unwrap(), &EffectOptions::default());
    let opts = RecordOptions {
        field: Field::Activation,
        acoustics: Acoustics::Off,
        every: 1,
    };
    let scene = Scene::from_sim(&sim);
    let mut rec = Recorder::create(&path, &sim, &opts).unwrap();
    let ggp = unit_index("GGp").unwrap();
    let sty = unit_index("SG").unwrap();
    // GGp rises by 0.01 per frame up to frame 100, then stays at 1.
    let gv = |k: usize| k.min(100) as f64 / 100.0;
    let act = |k: usize| {
        let mut a = [0.0; N_UNITS];
        a[ggp] = gv(k);
        a[sty] = if k == 20 { f64::NAN } else { 0.5 };
        a
    };
    // Frames 0–69 and 75–149 on sim_time (k ms), 70–74 on iteration (k − 70).
    let on_iteration = |k: usize| (70..75).contains(&k);
    for k in 0..150 {
        let f = Frame::from_sim(&sim, &act(k));
        rec.record(if on_iteration(k) {
            f.at_iteration(k - 70)
        } else {
            f.at_time(k as f64 * 1e-3)
        });
    }
    assert_eq!(rec.finish().unwrap().frames, 150);
    let (chunks, _) = read(&path);
    let _ = std::fs::remove_file(&path);
    assert_eq!(times(&chunks, "/world/tongue", "sim_time").len(), 145);
    assert_eq!(times(&chunks, "/world/tongue", "iteration").len(), 5);
    assert_eq!(times(&chunks, "/world/contour", "sim_time").len(), 145);
    assert_eq!(times(&chunks, "/world/jaw", "sim_time").len(), 145);
    let g = scalars(&chunks, "/activation", "sim_time");
    let gi = scalars(&chunks, "/activation", "iteration");
    for k in (0..150).filter(|&k| k != 20) {
        let v = if on_iteration(k) {
            &gi[&(k as i64 - 70)]
        } else {
            &g[&(k as i64 * 1_000_000)]
        };
        assert_eq!(v[ggp], gv(k), "GGp of frame {k}");
        assert_eq!(v[sty], 0.5, "SG of frame {k}");
    }
    // Fibre styles: frames 0–69 (each changed), 70 (new timeline) – 74, 75 (new timeline again)
    // – 100; none after 100, where nothing changes.
    let style = |timeline| {
        let col = rerun::LineStrips3D::descriptor_colors().component;
        chunks
            .iter()
            .filter(|c| c.entity_path().to_string() == "/world/fibres" && !c.is_static())
            .filter(|c| c.components().contains_component(col))
            .filter_map(|c| c.timelines().get(&timeline))
            .flat_map(|tc| tc.times_raw().iter().copied())
            .collect::<BTreeSet<i64>>()
    };
    let want: BTreeSet<i64> = (0..70).chain(75..=100).map(|k| k * 1_000_000).collect();
    assert_eq!(style("sim_time".into()), want);
    assert_eq!(style("iteration".into()).len(), 5);
    // Frame 20's NaN (SG) leaves that frame's activations out, and nothing else of it.
    assert_eq!(g.len(), 144, "the activations of frame 20 are left out");
    assert!(!g.contains_key(&20_000_000));
    assert!(times(&chunks, "/world/tongue", "sim_time").contains(&20_000_000));
    // Every tongue row is a whole surface, coloured per vertex.
    let pos = rerun::Mesh3D::descriptor_vertex_positions().component;
    let col = rerun::Mesh3D::descriptor_vertex_colors().component;
    let mut rows = 0;
    for c in chunks
        .iter()
        .filter(|c| c.entity_path().to_string() == "/world/tongue" && !c.is_static())
    {
        for (p, q) in c
            .iter_component_offsets(pos)
            .zip(c.iter_component_offsets(col))
        {
            assert_eq!(
                (p.len, q.len),
                (scene.surface_nodes.len(), scene.surface_nodes.len())
            );
            rows += 1;
        }
    }
    assert_eq!(rows, 150);
}

/// Polls a future that never waits (the footer reader over a local file) to its end.
fn ready<F: std::future::Future>(f: F) -> F::Output {
    let mut f = std::pin::pin!(f);
    let mut cx = std::task::Context::from_waker(std::task::Waker::noop());
    loop {
        if let std::task::Poll::Ready(v) = f.as_mut().poll(&mut cx) {
            return v;
        }
    }
}

/// The file ends with a footer that rerun reads back: one manifest per store (the recording
/// and its blueprint), each consistent (rerun's own heavy check) and listing every chunk of
/// its store as decoded, at byte ranges inside the file. Twice, since the second recording of a
/// process takes the layout made by the first.
#[test]
fn the_footer_lists_every_chunk_of_both_stores() {
    for round in 0..2 {
        footer_lists_every_chunk(round);
    }
}

fn footer_lists_every_chunk(round: usize) {
    let path = std::env::temp_dir().join(format!(
        "glossa-record-footer-{}-{round}.rrd",
        std::process::id()
    ));
    let sim = Simulator::new(Model::default_model(1).unwrap(), &EffectOptions::default());
    let opts = RecordOptions {
        field: Field::Displacement,
        acoustics: Acoustics::Every(25),
        every: 1,
    };
    let act = parse_activations("GGp=0.2").unwrap();
    let mut rec = Recorder::create(&path, &sim, &opts).unwrap();
    for k in 0..70 {
        rec.record(Frame::from_sim(&sim, &act).at_time(k as f64 * 5e-3));
    }
    assert_eq!(rec.finish().unwrap().frames, 70);
    let msgs: Vec<LogMsg> =
        DecoderApp::decode_eager(std::io::BufReader::new(std::fs::File::open(&path).unwrap()))
            .unwrap()
            .map(|m| m.unwrap())
            .collect();
    let footer = ready(rerun::external::re_log_encoding::read_rrd_footer(
        &std::fs::File::open(&path).unwrap(),
    ))
    .expect("a readable footer")
    .expect("a footer");
    let len = std::fs::metadata(&path).unwrap().len();
    let _ = std::fs::remove_file(&path);
    let mut per_store: BTreeMap<String, usize> = BTreeMap::new();
    for m in &msgs {
        if let LogMsg::ArrowMsg(s, _) = m {
            *per_store.entry(format!("{:?}", s.kind())).or_default() += 1;
        }
    }
    assert_eq!(per_store.len(), 2, "a recording and a blueprint store");
    assert_eq!(footer.manifests.len(), 2);
    for (id, m) in &footer.manifests {
        m.sanity_check_heavy().unwrap();
        for (o, n) in m
            .col_chunk_byte_offset()
            .unwrap()
            .zip(m.col_chunk_byte_size().unwrap())
        {
            assert!(o + n <= len, "{id:?}: a chunk inside the file");
        }
        assert_eq!(m.data.num_rows(), per_store[&format!("{:?}", id.kind())]);
    }
}

/// Names of this process's threads (Linux).
#[cfg(target_os = "linux")]
fn thread_names() -> Vec<String> {
    std::fs::read_dir("/proc/self/task")
        .map(|d| {
            d.filter_map(|e| std::fs::read_to_string(e.ok()?.path().join("comm")).ok())
                .map(|s| s.trim().to_string())
                .collect()
        })
        .unwrap_or_default()
}

/// The layout is made once per process: the SDK's blueprint API makes it through in-memory
/// streams whose threads are never joined, which left four threads behind per recording.
#[cfg(target_os = "linux")]
#[test]
fn recordings_leave_no_rerun_threads_behind() {
    let sim = Simulator::new(Model::default_model(1).unwrap(), &EffectOptions::default());
    let opts = RecordOptions {
        field: Field::Displacement,
        acoustics: Acoustics::Off,
        every: 1,
    };
    let act = [0.0; N_UNITS];
    let path =
        std::env::temp_dir().join(format!("glossa-record-threads-{}.rrd", std::process::id()));
    let sdk = || {
        thread_names()
            .iter()
            .filter(|n| n.starts_with("RecordingStream") || n.starts_with("ChunkBatcher"))
            .count()
    };
    for k in 0..4 {
        let mut rec = Recorder::create(&path, &sim, &opts).unwrap();
        rec.record(Frame::from_sim(&sim, &act).at_time(0.0));
        rec.finish().unwrap();
        // The SDK's inner stream of the first layout, once (a batcher and its sink thread).
        assert!(sdk() <= 2, "after recording {k}: {:?}", thread_names());
    }
    let _ = std::fs::remove_file(&path);
}
