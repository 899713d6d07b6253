//! The feedforward mapping (thesis §4.3, Fig. 4.5): a two-layer network from the 6-D PCA
//! coordinates of a posture target to the 18 unit activations, learned from simulated
//! (activation, posture) pairs — the corpus and every pair the feedback loop produced.
//!
//! Architecture as the thesis: 6 inputs, H tanh hidden units, 18 linear outputs (clamped to
//! [0, 1] when the pattern is used, since the activations are bounded). The thesis trained with
//! MATLAB's Levenberg–Marquardt; here Adam on minibatches (Kingma & Ba 2015) with a small L2
//! weight decay and early stopping on a validation split: it needs no Jacobian of the whole data
//! set, costs O(H) memory, and with a fixed SplitMix64 seed it is bit-for-bit deterministic.
//!
//! Inputs are standardised (per-coordinate mean and standard deviation of the training inputs):
//! the PCA coordinates differ by an order of magnitude in spread (the variances fall off by
//! component), and tanh units saturate on unscaled inputs.
use crate::error::{GlossaError, Result};
use crate::muscle::units::N_UNITS;
use crate::posture::corpus::SplitMix64;
use crate::posture::model_file::K;
use std::path::Path;

/// The `format` tag of a network file.
pub const NETWORK_FORMAT: &str = "glossa-feedforward";
/// The `version` of the network file format written.
pub const NETWORK_VERSION: u32 = 1;

/// How the network was trained and how well it fits (activation RMS over all 18 outputs).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TrainReport {
    /// Pairs used for training (validation split excluded).
    pub n_train: usize,
    /// Pairs held out for early stopping.
    pub n_validation: usize,
    /// Epochs run before stopping.
    pub epochs_run: usize,
    /// Epoch whose parameters were kept (lowest validation error).
    pub best_epoch: usize,
    /// Activation RMS on the training pairs.
    pub train_rms: f64,
    /// Activation RMS on the validation pairs.
    pub validation_rms: f64,
    /// Wall time of the training, s.
    pub seconds: f64,
}

/// A 6 → H (tanh) → 18 (linear) network with its input standardisation.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Network {
    /// File format tag, [`NETWORK_FORMAT`].
    pub format: String,
    /// File format version, [`NETWORK_VERSION`].
    pub version: u32,
    /// Number of hidden tanh units H.
    pub hidden: usize,
    /// Mean of each training input coordinate (standardisation).
    pub in_mean: [f64; K],
    /// Standard deviation of each training input coordinate (standardisation).
    pub in_std: [f64; K],
    /// H × 6, row-major.
    pub w1: Vec<f64>,
    /// Hidden-layer biases, H.
    pub b1: Vec<f64>,
    /// 18 × H, row-major.
    pub w2: Vec<f64>,
    /// Output biases, 18.
    pub b2: Vec<f64>,
    /// How the network was trained and how well it fits.
    pub report: TrainReport,
    /// Rest coordinates of the posture model whose PCA defines the inputs: a network is only
    /// meaningful with that basis, and a consumer can check it (see [`Network::check_model`]).
    pub posture_rest_coords: [f64; K],
    /// Corpus record indices held out for testing (the 30% split): the open-set targets.
    pub test_indices: Vec<u64>,
}

/// Training settings. The defaults are what `glossa learn` uses.
#[derive(Debug, Clone)]
pub struct TrainOptions {
    /// Number of hidden tanh units H.
    pub hidden: usize,
    /// Cap on training epochs.
    pub max_epochs: usize,
    /// Minibatch size (pairs).
    pub batch: usize,
    /// Adam step size.
    pub learning_rate: f64,
    /// L2 penalty on the weights (not the biases), added to the mean squared error.
    pub weight_decay: f64,
    /// Stop after this many epochs without a lower validation error.
    pub patience: usize,
    /// Fraction of the training set kept for early stopping.
    pub validation_fraction: f64,
    /// Seed of the SplitMix64 generator for the split, initial weights and minibatch order.
    pub seed: u64,
}

impl Default for TrainOptions {
    fn default() -> Self {
        TrainOptions {
            hidden: 20,
            max_epochs: 2000,
            batch: 32,
            learning_rate: 3e-3,
            weight_decay: 1e-6,
            patience: 100,
            validation_fraction: 0.15,
            seed: 1,
        }
    }
}

/// Settings of [`Network::fine_tune`]. The defaults are what `glossa reach --adapt` and
/// `glossa learn --adapt` use.
#[derive(Debug, Clone)]
pub struct FineTune {
    /// Fine-tuning epochs.
    pub epochs: usize,
    /// Minibatch size (pairs).
    pub batch: usize,
    /// Adam step size.
    pub learning_rate: f64,
    /// Weight of the L2 pull towards the starting weights, added to the mean squared error.
    pub anchor: f64,
    /// Seed of the SplitMix64 generator for the minibatch order.
    pub seed: u64,
}

impl Default for FineTune {
    fn default() -> Self {
        FineTune {
            epochs: 300,
            batch: 16,
            learning_rate: 1e-3,
            anchor: 1e-4,
            seed: 1,
        }
    }
}

/// Random permutation of 0..n (Fisher–Yates) under `seed`.
pub fn permutation(n: usize, seed: u64) -> Vec<usize> {
    let mut rng = SplitMix64(seed);
    let mut p: Vec<usize> = (0..n).collect();
    for i in (1..n).rev() {
        let j = rng.below(i + 1);
        p.swap(i, j);
    }
    p
}

/// Split 0..n at random into (train, test) with `test_fraction` in the test part (70/30).
pub fn split(n: usize, test_fraction: f64, seed: u64) -> (Vec<usize>, Vec<usize>) {
    let p = permutation(n, seed);
    let n_test = ((n as f64) * test_fraction).round() as usize;
    let (test, train) = p.split_at(n_test.min(n));
    (train.to_vec(), test.to_vec())
}

/// Parameters during training, flat so that Adam updates one vector.
struct Params {
    h: usize,
    v: Vec<f64>,
}

impl Params {
    fn w1(&self) -> &[f64] {
        &self.v[..self.h * K]
    }
    fn b1(&self) -> &[f64] {
        &self.v[self.h * K..self.h * (K + 1)]
    }
    fn w2(&self) -> &[f64] {
        let o = self.h * (K + 1);
        &self.v[o..o + N_UNITS * self.h]
    }
    fn b2(&self) -> &[f64] {
        &self.v[self.h * (K + 1) + N_UNITS * self.h..]
    }
    fn len(h: usize) -> usize {
        h * (K + 1) + N_UNITS * h + N_UNITS
    }
}

/// Whether parameter `i` of a network with `h` hidden units is a weight (decayed) rather than a
/// bias.
fn p_is_weight(h: usize, i: usize) -> bool {
    let o = h * (K + 1);
    i < h * K || (o..o + N_UNITS * h).contains(&i)
}

/// Gradient of the mean squared output error over `batch` (indices into the standardised
/// inputs `xs`), by backpropagation through the tanh layer; written into `grad`.
fn batch_gradient(
    p: &Params,
    xs: &[[f64; K]],
    targets: &[[f64; N_UNITS]],
    batch: &[usize],
    grad: &mut [f64],
) {
    let h = p.h;
    let o2 = h * (K + 1);
    let ob2 = o2 + N_UNITS * h;
    grad.iter_mut().for_each(|g| *g = 0.0);
    let scale = 2.0 / (batch.len() * N_UNITS) as f64;
    for &i in batch {
        let x = &xs[i];
        let (z, y) = forward(h, p.w1(), p.b1(), p.w2(), p.b2(), x);
        let dy: [f64; N_UNITS] = std::array::from_fn(|o| scale * (y[o] - targets[i][o]));
        let mut dz = vec![0.0; h];
        for o in 0..N_UNITS {
            for j in 0..h {
                grad[o2 + o * h + j] += dy[o] * z[j];
                dz[j] += dy[o] * p.v[o2 + o * h + j];
            }
            grad[ob2 + o] += dy[o];
        }
        for j in 0..h {
            let dpre = dz[j] * (1.0 - z[j] * z[j]);
            for k in 0..K {
                grad[j * K + k] += dpre * x[k];
            }
            grad[h * K + j] += dpre;
        }
    }
}

/// Adam's moment estimates (Kingma & Ba 2015, β1 = 0.9, β2 = 0.999, ε = 1e-8).
struct Adam {
    m1: Vec<f64>,
    m2: Vec<f64>,
}

impl Adam {
    fn new(n: usize) -> Adam {
        Adam {
            m1: vec![0.0; n],
            m2: vec![0.0; n],
        }
    }
    /// One update of `p` with gradient `grad` plus `penalty(i, θ_i)` (the regulariser's
    /// gradient) at step number `step` (from 1, for the bias correction).
    fn step(
        &mut self,
        p: &mut Params,
        grad: &[f64],
        step: i32,
        lr: f64,
        penalty: impl Fn(usize, f64) -> f64,
    ) {
        let (beta1, beta2, eps): (f64, f64, f64) = (0.9, 0.999, 1e-8);
        let (c1, c2) = (1.0 - beta1.powi(step), 1.0 - beta2.powi(step));
        for i in 0..p.v.len() {
            let g = grad[i] + penalty(i, p.v[i]);
            self.m1[i] = beta1 * self.m1[i] + (1.0 - beta1) * g;
            self.m2[i] = beta2 * self.m2[i] + (1.0 - beta2) * g * g;
            p.v[i] -= lr * (self.m1[i] / c1) / ((self.m2[i] / c2).sqrt() + eps);
        }
    }
}

/// Forward pass on a standardised input: hidden activations and outputs.
fn forward(
    h: usize,
    w1: &[f64],
    b1: &[f64],
    w2: &[f64],
    b2: &[f64],
    x: &[f64; K],
) -> (Vec<f64>, [f64; N_UNITS]) {
    let z: Vec<f64> = (0..h)
        .map(|j| (b1[j] + (0..K).map(|k| w1[j * K + k] * x[k]).sum::<f64>()).tanh())
        .collect();
    let y = std::array::from_fn(|o| b2[o] + (0..h).map(|j| w2[o * h + j] * z[j]).sum::<f64>());
    (z, y)
}

impl Network {
    fn standardise(&self, c: &[f64; K]) -> [f64; K] {
        std::array::from_fn(|k| (c[k] - self.in_mean[k]) / self.in_std[k])
    }

    /// Unclamped network output for PCA coordinates `c`.
    pub fn predict_raw(&self, c: &[f64; K]) -> [f64; N_UNITS] {
        let x = self.standardise(c);
        forward(self.hidden, &self.w1, &self.b1, &self.w2, &self.b2, &x).1
    }

    /// Activation pattern for PCA coordinates `c`: the output clamped to [0, 1].
    pub fn predict(&self, c: &[f64; K]) -> [f64; N_UNITS] {
        self.predict_raw(c).map(|a| a.clamp(0.0, 1.0))
    }

    /// RMS over all outputs of (clamped prediction − target) — the thesis's activation error.
    pub fn rms_error(&self, inputs: &[[f64; K]], targets: &[[f64; N_UNITS]]) -> f64 {
        let mut s = 0.0;
        for (x, t) in inputs.iter().zip(targets) {
            let y = self.predict(x);
            s += (0..N_UNITS).map(|o| (y[o] - t[o]).powi(2)).sum::<f64>();
        }
        (s / (inputs.len().max(1) * N_UNITS) as f64).sqrt()
    }

    /// Train on (PCA coordinates, activations) pairs; a validation part of them (at random,
    /// seeded) decides when to stop and which epoch's parameters to keep.
    pub fn train(
        inputs: &[[f64; K]],
        targets: &[[f64; N_UNITS]],
        opts: &TrainOptions,
    ) -> Result<Network> {
        let t0 = std::time::Instant::now();
        let h = opts.hidden;
        if h == 0 || inputs.len() != targets.len() || inputs.len() < 4 {
            return Err(GlossaError::Invalid(format!(
                "feedforward training: need ≥ 4 pairs and a hidden size ≥ 1 (got {} pairs, H = {h})",
                inputs.len()
            )));
        }
        let (tr, va) = split(inputs.len(), opts.validation_fraction, opts.seed ^ 0x5EED);
        let va = if va.is_empty() { tr.clone() } else { va };
        // Standardisation from the training part only.
        let mut mean = [0.0; K];
        let mut std = [0.0; K];
        for &i in &tr {
            for k in 0..K {
                mean[k] += inputs[i][k] / tr.len() as f64;
            }
        }
        for &i in &tr {
            for k in 0..K {
                std[k] += (inputs[i][k] - mean[k]).powi(2) / tr.len() as f64;
            }
        }
        let std = std.map(|v| v.sqrt().max(1e-9));
        let xs: Vec<[f64; K]> = inputs
            .iter()
            .map(|c| std::array::from_fn(|k| (c[k] - mean[k]) / std[k]))
            .collect();
        // Glorot-uniform weights; output biases at the mean target (a good constant start).
        let mut rng = SplitMix64(opts.seed);
        let mut p = Params {
            h,
            v: vec![0.0; Params::len(h)],
        };
        let l1 = (6.0 / (K + h) as f64).sqrt();
        let l2 = (6.0 / (h + N_UNITS) as f64).sqrt();
        for i in 0..h * K {
            p.v[i] = (2.0 * rng.f64() - 1.0) * l1;
        }
        let o2 = h * (K + 1);
        for i in 0..N_UNITS * h {
            p.v[o2 + i] = (2.0 * rng.f64() - 1.0) * l2;
        }
        let ob2 = o2 + N_UNITS * h;
        for &i in &tr {
            for o in 0..N_UNITS {
                p.v[ob2 + o] += targets[i][o] / tr.len() as f64;
            }
        }
        let n = p.v.len();
        let mut adam = Adam::new(n);
        let mut step = 0i32;
        let mut grad = vec![0.0; n];
        let mse = |p: &Params, idx: &[usize]| -> f64 {
            let mut s = 0.0;
            for &i in idx {
                let y = forward(h, p.w1(), p.b1(), p.w2(), p.b2(), &xs[i]).1;
                s += (0..N_UNITS)
                    .map(|o| (y[o].clamp(0.0, 1.0) - targets[i][o]).powi(2))
                    .sum::<f64>();
            }
            s / (idx.len().max(1) * N_UNITS) as f64
        };
        let mut best = (f64::INFINITY, p.v.clone(), 0usize);
        let mut order = tr.clone();
        let mut epochs_run = 0;
        for epoch in 0..opts.max_epochs {
            epochs_run = epoch + 1;
            // Shuffle the training order (Fisher–Yates on the shared stream).
            for i in (1..order.len()).rev() {
                let j = rng.below(i + 1);
                order.swap(i, j);
            }
            for batch in order.chunks(opts.batch.max(1)) {
                batch_gradient(&p, &xs, targets, batch, &mut grad);
                step += 1;
                adam.step(&mut p, &grad, step, opts.learning_rate, |i, v| {
                    if p_is_weight(h, i) {
                        2.0 * opts.weight_decay * v
                    } else {
                        0.0
                    }
                });
            }
            let v = mse(&p, &va);
            if v < best.0 {
                best = (v, p.v.clone(), epoch + 1);
            } else if epoch + 1 - best.2 >= opts.patience {
                break;
            }
        }
        p.v = best.1;
        let train_rms = mse(&p, &tr).sqrt();
        Ok(Network {
            format: NETWORK_FORMAT.into(),
            version: NETWORK_VERSION,
            hidden: h,
            in_mean: mean,
            in_std: std,
            w1: p.w1().to_vec(),
            b1: p.b1().to_vec(),
            w2: p.w2().to_vec(),
            b2: p.b2().to_vec(),
            report: TrainReport {
                n_train: tr.len(),
                n_validation: va.len(),
                epochs_run,
                best_epoch: best.2,
                train_rms,
                validation_rms: best.0.sqrt(),
                seconds: t0.elapsed().as_secs_f64(),
            },
            posture_rest_coords: [0.0; K],
            test_indices: Vec::new(),
        })
    }

    /// Write pretty JSON (via a temporary file and rename, as the posture model).
    pub fn save(&self, path: &Path) -> Result<()> {
        if let Some(d) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(d).map_err(|e| GlossaError::io(d.display().to_string(), e))?;
        }
        let tmp = path.with_extension("json.tmp");
        let text = serde_json::to_string_pretty(self).unwrap() + "\n";
        std::fs::write(&tmp, text).map_err(|e| GlossaError::io(tmp.display().to_string(), e))?;
        std::fs::rename(&tmp, path).map_err(|e| GlossaError::io(path.display().to_string(), e))
    }

    /// Load a stand-alone network file (the sidecar format before the mapping moved into the
    /// posture model file) and check it.
    pub fn load(path: &Path) -> Result<Network> {
        let name = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| GlossaError::io(&name, e))?;
        let n: Network = serde_json::from_str(&text)
            .map_err(|e| GlossaError::Invalid(format!("{name}: not a feedforward network: {e}")))?;
        n.validate(&name)?;
        Ok(n)
    }

    /// Check the format, version and shapes (`name` says where the network came from).
    pub fn validate(&self, name: &str) -> Result<()> {
        if self.format != NETWORK_FORMAT || self.version != NETWORK_VERSION {
            return Err(GlossaError::Invalid(format!(
                "{name}: feedforward mapping format {} v{}, expected {NETWORK_FORMAT} v{NETWORK_VERSION}; retrain with glossa learn",
                self.format, self.version
            )));
        }
        let h = self.hidden;
        let finite = [&self.w1, &self.b1, &self.w2, &self.b2]
            .iter()
            .all(|v| v.iter().all(|x| x.is_finite()))
            && self.in_std.iter().all(|s| s.is_finite() && *s > 0.0)
            && self.in_mean.iter().all(|m| m.is_finite());
        if h == 0
            || self.w1.len() != h * K
            || self.b1.len() != h
            || self.w2.len() != N_UNITS * h
            || self.b2.len() != N_UNITS
            || !finite
        {
            return Err(GlossaError::Invalid(format!(
                "{name}: feedforward mapping has inconsistent shapes or non-finite weights (H = {h})"
            )));
        }
        Ok(())
    }

    /// Fine-tune from the current weights on new (PCA coordinates, activation) pairs — the
    /// adaptation of thesis §3.6/§5.4, where the feedback loop's pairs under a changed plant
    /// update the mapping. Adam for `epochs` passes over the pairs, with an L2 pull towards the
    /// starting weights (L2-SP, Li et al. 2018) instead of the training data, which the model file
    /// does not keep: it limits how far targets away from the new pairs are changed. The input
    /// standardisation is kept (it belongs to the basis, not to the plant).
    pub fn fine_tune(
        &self,
        inputs: &[[f64; K]],
        targets: &[[f64; N_UNITS]],
        opts: &FineTune,
    ) -> Result<Network> {
        if inputs.is_empty() || inputs.len() != targets.len() {
            return Err(GlossaError::Invalid(format!(
                "feedforward fine-tuning: need ≥ 1 pair ({} inputs, {} targets)",
                inputs.len(),
                targets.len()
            )));
        }
        let t0 = std::time::Instant::now();
        let h = self.hidden;
        let v0: Vec<f64> = [&self.w1[..], &self.b1, &self.w2, &self.b2].concat();
        let mut p = Params { h, v: v0.clone() };
        let xs: Vec<[f64; K]> = inputs.iter().map(|c| self.standardise(c)).collect();
        let mut adam = Adam::new(p.v.len());
        let mut grad = vec![0.0; p.v.len()];
        let mut rng = SplitMix64(opts.seed);
        let mut order: Vec<usize> = (0..xs.len()).collect();
        let mut step = 0i32;
        for _ in 0..opts.epochs {
            for i in (1..order.len()).rev() {
                let j = rng.below(i + 1);
                order.swap(i, j);
            }
            for batch in order.chunks(opts.batch.max(1)) {
                batch_gradient(&p, &xs, targets, batch, &mut grad);
                step += 1;
                adam.step(&mut p, &grad, step, opts.learning_rate, |i, v| {
                    2.0 * opts.anchor * (v - v0[i])
                });
            }
        }
        let mut net = self.clone();
        net.w1 = p.w1().to_vec();
        net.b1 = p.b1().to_vec();
        net.w2 = p.w2().to_vec();
        net.b2 = p.b2().to_vec();
        net.report.seconds = t0.elapsed().as_secs_f64();
        Ok(net)
    }

    /// Refuse a network trained in another posture model's PCA basis (its inputs would mean
    /// something else); the rest coordinates identify the basis cheaply.
    pub fn check_model(&self, rest_coords: &[f64; K]) -> Result<()> {
        let d: f64 = (0..K)
            .map(|k| (self.posture_rest_coords[k] - rest_coords[k]).powi(2))
            .sum::<f64>()
            .sqrt();
        if d > 1e-6 {
            return Err(GlossaError::Invalid(format!(
                "feedforward network was trained with another posture model (rest coordinates differ by {d:.3e}); retrain with glossa learn"
            )));
        }
        Ok(())
    }
}
