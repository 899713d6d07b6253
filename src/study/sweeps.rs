//! The mechanical sweeps of the accuracy study: mesh level, Newton tolerance, incompressibility,
//! dynamic settling and time step (each changes the tract, so each row has a formant error), and
//! the PCA components (a reconstruction, no configuration of its own: D only).
use super::accuracy::{
    contact_options, reference_row, row, settle, statics, tight, Patterns, Row, Run,
};
use super::reference::continuation;
use crate::error::Result;
use crate::model::Model;
use crate::posture::corpus::sample_activation;
use crate::posture::pca::{to_pca_vector, Pca};
use crate::sim::Simulator;
use crate::solve::statics::NewtonOptions;
use crate::system::build::{EffectOptions, Incompressibility};
use std::path::Path;
use std::time::Instant;

/// Mesh levels 1..finest against the finest (quick 2, solved with [`tight`]; full 3, by
/// continuation, cached in `dir`); the finest row is the reference run itself.
pub fn mesh(quick: bool, dir: &Path, pats: &Patterns) -> Result<Vec<Row>> {
    let finest = if quick { 2 } else { 3 };
    let reference = if quick {
        statics(
            Model::default_model(finest)?,
            &contact_options(),
            tight(),
            pats,
        )?
    } else {
        // Level 3 from rest takes ~73 s per pattern; by continuation ~40–55 s, cached.
        let r = continuation(
            finest,
            pats,
            &contact_options(),
            &dir.join("reference-level3.json"),
        )?;
        Run {
            postures: r.postures,
            formants: r.formants,
            ms: r.ms,
        }
    };
    let mut rows = Vec::new();
    for level in 1..finest {
        let r = statics(
            Model::default_model(level)?,
            &contact_options(),
            NewtonOptions::default(),
            pats,
        )?;
        rows.push(row("mesh level", format!("level {level}"), &r, &reference));
    }
    let label = if quick {
        "level 2 (1e-11 N, reference)"
    } else {
        "level 3 (continuation from 1, 2; reference)"
    };
    rows.push(reference_row("mesh level", label.into(), &reference));
    Ok(rows)
}

/// Residual tolerances and the lagged vs exact factorisation at level 1, against `exact`.
pub fn newton(pats: &Patterns, exact: &Run) -> Result<Vec<Row>> {
    let mut rows = Vec::new();
    for tol in [1e-2, 1e-3, 1e-4, 1e-5, 1e-7] {
        let opts = NewtonOptions {
            tol_force: tol,
            tol_step: 1e-12,
            ..Default::default()
        };
        let r = statics(Model::default_model(1)?, &contact_options(), opts, pats)?;
        rows.push(row("Newton tolerance", format!("{tol:.0e} N"), &r, exact));
    }
    let opts = NewtonOptions {
        lagged: false,
        ..Default::default()
    };
    let r = statics(Model::default_model(1)?, &contact_options(), opts, pats)?;
    rows.push(row(
        "Newton tolerance",
        "1e-7 N, exact Newton".into(),
        &r,
        exact,
    ));
    rows.push(reference_row(
        "Newton tolerance",
        "1e-11 N, exact Newton (reference)".into(),
        exact,
    ));
    Ok(rows)
}

/// Mixed u–P vs the Gauss-point penalty at ν 0.49 and 0.4999 (level 1), against mixed u–P at
/// ν 0.4999 solved tightly (level 1 quick, level 2 full).
pub fn incompressibility(quick: bool, pats: &Patterns) -> Result<Vec<Row>> {
    let level = if quick { 1 } else { 2 };
    let nu_ref = statics(
        Model::default_model(level)?,
        &EffectOptions {
            poisson: Some(0.4999),
            ..contact_options()
        },
        tight(),
        pats,
    )?;
    let mut rows = Vec::new();
    for (label, inc, nu) in [
        ("mixed u-P, nu 0.49", Incompressibility::MixedUp, 0.49),
        ("mixed u-P, nu 0.4999", Incompressibility::MixedUp, 0.4999),
        ("penalty, nu 0.49", Incompressibility::Penalty, 0.49),
        ("penalty, nu 0.4999", Incompressibility::Penalty, 0.4999),
    ] {
        let opts = EffectOptions {
            incompressibility: inc,
            poisson: Some(nu),
            ..contact_options()
        };
        let r = statics(
            Model::default_model(1)?,
            &opts,
            NewtonOptions::default(),
            pats,
        )?;
        rows.push(row("incompressibility", label.into(), &r, &nu_ref));
    }
    rows.push(reference_row(
        "incompressibility",
        format!("mixed u-P, nu 0.4999, level {level}, 1e-11 N (reference)"),
        &nu_ref,
    ));
    Ok(rows)
}

/// Dynamic settling for 50–200 ms at dt 5 ms, and 200 ms at dt 10 → 0.5 ms (exact and lagged
/// factorisation), against the static equilibrium `exact` (level 1).
pub fn dynamics(quick: bool, pats: &Patterns, exact: &Run) -> Result<Vec<Row>> {
    let mut rows = Vec::new();
    let durations: &[f64] = if quick {
        &[0.05, 0.2]
    } else {
        &[0.05, 0.1, 0.2]
    };
    for &d in durations {
        let r = settle(Model::default_model(1)?, 0.005, d, false, pats)?;
        let label = format!("{:.0} ms at dt 5 ms", d * 1e3);
        rows.push(row("dynamic settling", label, &r, exact));
    }
    let reference = "static equilibrium, 1e-11 N (reference)";
    rows.push(reference_row("dynamic settling", reference.into(), exact));
    let dts: &[f64] = if quick {
        &[0.01, 0.005, 0.002]
    } else {
        &[0.01, 0.005, 0.002, 0.001, 0.0005]
    };
    for &dt in dts {
        for lagged in [false, true] {
            let r = settle(Model::default_model(1)?, dt, 0.2, lagged, pats)?;
            let label = format!(
                "dt {:.1} ms{}",
                dt * 1e3,
                if lagged { ", lagged" } else { "" }
            );
            rows.push(row("time step", label, &r, exact));
        }
    }
    rows.push(reference_row("time step", reference.into(), exact));
    Ok(rows)
}

/// PCA reconstruction error of 3–10 components on sampled equilibria (no contact: the corpus
/// of thesis §4.1.2); a reconstruction has no 3D configuration, hence no formants.
pub fn pca(quick: bool) -> Result<Vec<Row>> {
    let n = if quick { 150 } else { 600 };
    let mut sim = Simulator::new(Model::default_model(1)?, &EffectOptions::default());
    let mut data = Vec::new();
    for i in 0..n {
        sim.reset_to_rest();
        if sim.equilibrate(&sample_activation(7, i), 0.0).is_ok() {
            data.push(to_pca_vector(&sim.posture()));
        }
    }
    let pca = Pca::fit(&data)?;
    let mut rows = Vec::new();
    for k in 3..=10 {
        let t0 = Instant::now();
        let e = pca.reconstruction_error(&data, k);
        let ms = t0.elapsed().as_secs_f64() * 1e3 / data.len() as f64;
        rows.push(Row {
            sweep: "PCA components",
            setting: format!("{k} components"),
            error_cm: e.mean,
            formants: None,
            ms,
            reference: false,
        });
    }
    Ok(rows)
}
