//! The posture model file the controllers load: PCA basis, Eq. 4.4 fits, unit increments and the
//! reference workspaces of Eq. 4.10, in one versioned JSON file tagged with what it was computed
//! for. A file for another speaker, mesh level or material describes another plant, so loading
//! one is refused rather than silently steering with wrong muscle functions.
//!
//! Version 2 adds the learned feedforward mapping (thesis §4.3) and the mappings adapted to
//! perturbations (§3.6, §5.4) under `mapping`; version-1 files (no mapping) still load, with an
//! empty mapping. A mapping trained in another PCA basis is refused on load.
use crate::control::network::Network;
use crate::error::{GlossaError, Result};
use crate::muscle::units::N_UNITS;
use crate::posture::fits::UnitFit;
use crate::posture::pca::{from_pca_vector, to_pca_vector, ErrorStats, Pca};
use crate::posture::workspace::{muscle_functions_at, RefWorkspace};
use crate::posture::Posture;
use std::path::Path;

/// Format tag of a posture-model file.
pub const MODEL_FORMAT: &str = "glossa-posture-model";
/// Version written by this glossa.
pub const MODEL_VERSION: u32 = 2;
/// Oldest version this glossa still reads (version 1: no `mapping`).
pub const MODEL_VERSION_MIN: u32 = 1;
/// Dimension of the controllers' PCA space (thesis: 6 components, 99.33 %).
pub const K: usize = 6;

/// What a model was computed for.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Tag {
    /// Name of the speaker.
    pub speaker: String,
    /// Mesh level of the model.
    pub level: u32,
    /// Tissue material law (e.g. `neo-hookean`).
    pub material: String,
}

/// Where the model came from (informative; not checked on load).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Provenance {
    /// Seed of the corpus the PCA was computed from.
    pub corpus_seed: u64,
    /// Records in that corpus.
    pub corpus_records: u64,
    /// Converged postures that entered the PCA.
    pub postures_used: u64,
    /// Reconstruction error of the corpus's postures from the first [`K`] components, cm.
    pub reconstruction_error_cm: ErrorStats,
}

/// The posture model (thesis ch. 4): PCA basis, muscle-function fits, reference workspaces and
/// the learned mappings, as one JSON file.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PostureModel {
    /// Format tag, [`MODEL_FORMAT`].
    pub format: String,
    /// Format version.
    pub version: u32,
    /// What the model was computed for; loading checks it against the expected tag.
    pub tag: Tag,
    /// Where it came from.
    pub provenance: Provenance,
    /// Full 24-component basis (the first `K` span the controllers' space).
    pub pca: Pca,
    /// Rest equilibrium (zero activation, gravity) — posture and its PCA coordinates, the ML
    /// origin of the fits. Lets a consumer check that the engine still matches the file.
    pub rest_posture: Posture,
    /// PCA coordinates of the rest posture (first [`K`]).
    pub rest_coords: [f64; K],
    /// Eq. 4.4 fits, one per unit.
    pub fits: Vec<UnitFit>,
    /// Reference workspaces (Eq. 4.9).
    pub workspaces: Vec<RefWorkspace>,
    /// The learned mappings (absent from version-1 files: empty).
    #[serde(default)]
    pub mapping: Mappings,
}

/// The feedforward mappings stored with the posture model whose PCA basis they take as input.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Mappings {
    /// Learned by `glossa learn` on the unperturbed plant.
    #[serde(default)]
    pub feedforward: Option<Network>,
    /// Fine-tuned copies for perturbed plants, one per condition (see [`AdaptedMapping`]).
    #[serde(default)]
    pub adapted: Vec<AdaptedMapping>,
}

/// A mapping adapted to a changed plant (thesis §3.6: "a correctional feedforward model can be
/// reconstructed through a new learning process"), kept beside the unperturbed one so that
/// removing the perturbation restores the original behaviour at once.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct AdaptedMapping {
    /// The perturbation, as given on the command line (e.g. `jaw:0,-5,0`).
    pub condition: String,
    /// Feedback-loop (activation, posture) pairs it was fine-tuned on, in total.
    pub pairs: u64,
    /// The fine-tuned network.
    pub network: Network,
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
            mapping: Mappings::default(),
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
        if !(MODEL_VERSION_MIN as u64..=MODEL_VERSION as u64).contains(&ver) {
            return Err(GlossaError::Invalid(format!(
                "{name}: version {ver}, this glossa reads versions {MODEL_VERSION_MIN}–{MODEL_VERSION}; recompute it with glossa pca"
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
        m.check_mappings(&name)?;
        Ok(m)
    }

    /// Refuse malformed mappings and mappings trained in another PCA basis (their inputs would
    /// mean something else).
    fn check_mappings(&self, name: &str) -> Result<()> {
        let nets = self
            .mapping
            .feedforward
            .iter()
            .map(|n| (n, "feedforward"))
            .chain(
                self.mapping
                    .adapted
                    .iter()
                    .map(|a| (&a.network, a.condition.as_str())),
            );
        for (net, what) in nets {
            let label = format!("{name}: mapping '{what}'");
            net.validate(&label)?;
            net.check_model(&self.rest_coords)
                .map_err(|e| GlossaError::Invalid(format!("{label}: {e}")))?;
        }
        Ok(())
    }

    /// The unperturbed feedforward mapping, or an error saying there is none and how to learn it.
    pub fn feedforward(&self, name: &str) -> Result<&Network> {
        self.mapping.feedforward.as_ref().ok_or_else(|| {
            GlossaError::Invalid(format!(
                "{name}: no mapping (a posture model without a feedforward mapping); learn one with `glossa learn --model {name}`"
            ))
        })
    }

    /// The mapping for a plant: the one adapted to `condition` if there is one, else the
    /// unperturbed one; and whether it is adapted.
    pub fn mapping_for(&self, name: &str, condition: Option<&str>) -> Result<(&Network, bool)> {
        if let Some(a) = condition.and_then(|c| self.adapted(c)) {
            return Ok((&a.network, true));
        }
        Ok((self.feedforward(name)?, false))
    }

    /// The mapping adapted to `condition`, if any.
    pub fn adapted(&self, condition: &str) -> Option<&AdaptedMapping> {
        self.mapping
            .adapted
            .iter()
            .find(|a| a.condition == condition)
    }

    /// Store the unperturbed mapping, tagged with this model's basis. Adapted mappings were
    /// fine-tuned from the old one and are dropped with it. The file becomes version 2.
    pub fn set_feedforward(&mut self, mut net: Network) {
        net.posture_rest_coords = self.rest_coords;
        self.mapping = Mappings {
            feedforward: Some(net),
            adapted: Vec::new(),
        };
        self.version = MODEL_VERSION;
    }

    /// Store (replace) the mapping adapted to `a.condition`. The file becomes version 2.
    pub fn set_adapted(&mut self, mut a: AdaptedMapping) {
        a.network.posture_rest_coords = self.rest_coords;
        self.mapping.adapted.retain(|x| x.condition != a.condition);
        self.mapping.adapted.push(a);
        self.version = MODEL_VERSION;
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
