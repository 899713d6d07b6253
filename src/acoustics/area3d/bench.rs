//! Timing of one area-function extraction: the default model
//! at rest, median over repetitions (the median resists scheduler noise on a shared machine).
use super::{Extractor, Walls};
use crate::model::Model;
use crate::sim::Simulator;
use crate::system::build::EffectOptions;
use serde_json::json;
use std::time::Instant;

/// `{"extraction_ms": {median, max, reps}, "planes", "tongue_triangles", "level": 1}`.
pub fn bench() -> serde_json::Value {
    let model = Model::default_model(1).expect("default model builds");
    let sim = Simulator::new(model, &EffectOptions::default());
    let ex = Extractor::new(sim.model());
    let x = sim.positions();
    let walls = Walls::from_speaker(&sim.model().speaker, 0.0);
    let reps = 200;
    let _ = ex.extract(&walls, &x);
    let mut t: Vec<f64> = (0..reps)
        .map(|_| {
            let s = Instant::now();
            let w = Walls::from_speaker(&sim.model().speaker, 0.0);
            std::hint::black_box(ex.extract(&w, &x).expect("extraction"));
            s.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    t.sort_by(f64::total_cmp);
    json!({
        "extraction_ms": {"median": t[reps / 2], "max": t[reps - 1], "reps": reps},
        "planes": ex.n_planes,
        "tongue_triangles": ex.surface.triangles.len(),
        "level": 1,
    })
}
