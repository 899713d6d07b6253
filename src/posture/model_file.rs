//! The posture model file the controllers load: PCA basis, Eq. 4.4 fits, unit increments and the
//! reference workspaces of Eq. 4.10, in one versioned JSON file tagged with what it was computed
//! for. A file for another speaker, mesh level or material describes another plant, so loading
//! one is refused rather than silently steering with wrong muscle functions.
use crate::error::{GlossaError, Result};
use crate::muscle::units::N_UNITS;
use crate::posture::fits::UnitFit;
use crate::posture::pca::{from_pca_vector, to_pca_vector, ErrorStats, Pca};
use crate::posture::workspace::{muscle_functions_at, RefWorkspace};
use crate::posture::Posture;
use std::path::Path;

pub const MODEL_FORMAT: &str = "glossa-posture-model";
pub const MODEL_VERSION: u32 = 1;
/// Dimension of the controllers' PCA space (thesis: 6 components, 99.33 %).
pub const K: usize = 6;

/// What a model was computed for.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Tag {
    pub speaker: String,
    pub level: u32,
    pub material: String,
}

/// Where the model came from (informative; not checked on load).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Provenance {
    pub corpus_seed: u64,
    pub corpus_records: u64,
    pub postures_used: u64,
    pub reconstruction_error_cm: ErrorStats,
}

#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PostureModel {
    pub format: String,
    pub version: u32,
    pub tag: Tag,
    pub provenance: Provenance,
    /// Full 24-component basis (the first `K` span the controllers' space).
    pub pca: Pca,
    /// Rest equilibrium (zero activation, gravity) — posture and its PCA coordinates, the ML
    /// origin of the fits. Lets a consumer check that the engine still matches the file.
    pub rest_posture: Posture,
    pub rest_coords: [f64; K],
    pub fits: Vec<UnitFit>,
    pub workspaces: Vec<RefWorkspace>,
}

impl PostureModel {
    /// Build the whole posture model from corpus records (thesis §4.1–4.2.2): PCA of the
    /// converged postures, the rest equilibrium's coordinates, the Eq. 4.4 fits and the reference
    /// workspaces, solved on `workers`. Returns the model and the PCA itself.
    pub fn build(
        workers: &crate::posture::fits::Workers,
        recs: &[crate::posture::corpus::Record],
        tag: Tag,
        corpus_seed: u64,
    ) -> Result<PostureModel> {
        use crate::posture::fits::{coords6, fit_all, rest_equilibrium};
        let data: Vec<[f64; 24]> = recs
            .iter()
            .filter(|r| r.status.converged())
            .map(|r| r.pos)
            .collect();
        let pca = Pca::fit(&data)?;
        let err = pca.reconstruction_error(&data, 6);
        let (rest_posture, rest_coords) = {
            let mut sim = workers.sim();
            rest_equilibrium(&mut sim)?;
            (sim.posture(), coords6(&pca, &sim))
        };
        let fits = fit_all(workers, &pca)?;
        let workspaces = crate::posture::workspace::build_all(workers, &pca, &fits)?;
        Ok(PostureModel {
            format: MODEL_FORMAT.into(),
            version: MODEL_VERSION,
            tag,
            provenance: Provenance {
                corpus_seed,
                corpus_records: recs.len() as u64,
                postures_used: data.len() as u64,
                reconstruction_error_cm: err,
            },
            pca,
            rest_posture,
            rest_coords,
            fits,
            workspaces,
        })
    }

    /// Write pretty JSON (via a temporary file and rename).
    pub fn save(&self, path: &Path) -> Result<()> {
        if let Some(d) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(d).map_err(|e| GlossaError::io(d.display().to_string(), e))?;
        }
        let tmp = path.with_extension("json.tmp");
        let text = serde_json::to_string_pretty(self).unwrap() + "\n";
        std::fs::write(&tmp, text).map_err(|e| GlossaError::io(tmp.display().to_string(), e))?;
        std::fs::rename(&tmp, path).map_err(|e| GlossaError::io(path.display().to_string(), e))
    }

    /// Load and check format, version and tag against `expected`.
    pub fn load(path: &Path, expected: &Tag) -> Result<PostureModel> {
        let name = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| GlossaError::io(&name, e))?;
        let v: serde_json::Value = serde_json::from_str(&text)
            .map_err(|e| GlossaError::Invalid(format!("{name}: not JSON: {e}")))?;
        let fmt = v.get("format").and_then(|f| f.as_str()).unwrap_or("");
        if fmt != MODEL_FORMAT {
            return Err(GlossaError::Invalid(format!(
                "{name}: format '{fmt}' is not {MODEL_FORMAT}"
            )));
        }
        let ver = v.get("version").and_then(|f| f.as_u64()).unwrap_or(0);
        if ver != MODEL_VERSION as u64 {
            return Err(GlossaError::Invalid(format!(
                "{name}: version {ver}, this glossa reads version {MODEL_VERSION}; recompute it with glossa pca"
            )));
        }
        let m: PostureModel = serde_json::from_value(v)
            .map_err(|e| GlossaError::Invalid(format!("{name}: malformed posture model: {e}")))?;
        let (t, e) = (&m.tag, expected);
        let mut diff = Vec::new();
        if t.speaker != e.speaker {
            diff.push(format!(
                "speaker '{}' (expected '{}')",
                t.speaker, e.speaker
            ));
        }
        if t.level != e.level {
            diff.push(format!("mesh level {} (expected {})", t.level, e.level));
        }
        if t.material != e.material {
            diff.push(format!("material {} (expected {})", t.material, e.material));
        }
        if !diff.is_empty() {
            return Err(GlossaError::Invalid(format!(
                "{name}: computed for another model: {}; recompute it with glossa pca",
                diff.join(", ")
            )));
        }
        if m.pca.components.len() < K || m.fits.len() != N_UNITS || m.workspaces.is_empty() {
            return Err(GlossaError::Invalid(format!(
                "{name}: incomplete posture model (needs {K} components, {N_UNITS} fits, workspaces)"
            )));
        }
        Ok(m)
    }

    /// 6-D PCA coordinates of a posture (relative to the corpus mean).
    pub fn project(&self, p: &Posture) -> [f64; K] {
        let c = self.pca.project_vec(&to_pca_vector(p), K);
        std::array::from_fn(|k| c[k])
    }

    /// Posture from 6-D PCA coordinates.
    pub fn reconstruct(&self, c: &[f64; K]) -> Posture {
        from_pca_vector(&self.pca.reconstruct_vec(c))
    }

    /// Muscle-function vectors of the 18 units at PCA position `c` (dynamic workspace, Eq. 4.10).
    pub fn muscle_functions_at(&self, c: &[f64; K]) -> [[f64; K]; N_UNITS] {
        muscle_functions_at(&self.workspaces, c)
    }

    /// Refuse a model whose rest equilibrium differs from the engine's by more than `tol_cm`
    /// (Eq. 4.5): the tag cannot see engine changes (contact, solver), the rest posture can.
    pub fn check_rest(&self, engine_rest: &Posture, tol_cm: f64) -> Result<()> {
        let d = self.rest_posture.distance(engine_rest);
        if d > tol_cm {
            return Err(GlossaError::Invalid(format!(
                "posture model rest posture differs from the engine's by {d:.4} cm (> {tol_cm} cm): the engine changed; recompute it with glossa corpus + glossa pca"
            )));
        }
        Ok(())
    }

    /// Unit increments (activation) of the 18 units, from rest.
    pub fn unit_increments(&self) -> [f64; N_UNITS] {
        std::array::from_fn(|u| self.fits[u].unit_increment)
    }
}
