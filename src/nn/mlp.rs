//! Multilayer perceptron: tanh hidden layers, linear output.
//!
//! All parameters live in one flat `Vec<f32>` so that Adam, gradient
//! clipping, target-network copies and checkpoints are slice operations.
//! Layer `l` maps `n_in = sizes[l]` inputs to `n_out = sizes[l + 1]` outputs
//! and occupies, in order:
//! - `W_l`, `n_out × n_in`, **column-major** (entry `(i, j)` at
//!   `j·n_out + i`; the same bytes as a TensorFlow `[n_in, n_out]` kernel);
//! - `b_l`, `n_out` biases.
//!
//! Gradients use the same layout. Batched passes take samples as columns
//! (`n_in × n` column-major matrices), so each layer is one gemm `W·X`.

use std::ops::Range;

use nalgebra::{DMatrix, DMatrixView, DMatrixViewMut, Dyn, Matrix, Storage};
use rand::{Rng, RngExt};
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};

use super::tanh::tanh_in_place;
use super::NnError;

/// Weight initialization (biases are always zero).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Init {
    /// normc: each output unit's incoming weight vector is drawn N(0, I) and
    /// rescaled to Euclidean norm `std` (the authors' policy and value nets,
    /// `NormC(1.0)` on every layer).
    NormC(f32),
    /// Glorot/Xavier uniform: U(−r, r) with r = sqrt(6 / (n_in + n_out))
    /// (the authors' gating controller and learned model primitives).
    Glorot,
}

/// Where one layer's parameters sit in the flat parameter (or gradient)
/// vector.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LayerLayout {
    /// Number of inputs of the layer.
    pub n_in: usize,
    /// Number of outputs of the layer.
    pub n_out: usize,
    /// Range of the column-major `n_out × n_in` weight matrix.
    pub weights: Range<usize>,
    /// Range of the `n_out` biases.
    pub bias: Range<usize>,
}

/// A tanh MLP with layer sizes `[in, h1, ..., out]` and all parameters in
/// one flat vector (layout in the module docs).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "MlpRecord")]
pub struct Mlp {
    sizes: Vec<usize>,
    params: Vec<f32>,
}

/// The serialized form, validated on the way in.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct MlpRecord {
    sizes: Vec<usize>,
    params: Vec<f32>,
}

impl TryFrom<MlpRecord> for Mlp {
    type Error = NnError;

    fn try_from(r: MlpRecord) -> Result<Self, NnError> {
        let expected = param_count(&r.sizes)?;
        if r.params.len() != expected {
            return Err(NnError::LengthMismatch {
                field: "params",
                expected,
                found: r.params.len(),
            });
        }
        if let Some(bad) = r.params.iter().find(|p| !p.is_finite()) {
            return Err(NnError::InvalidValue {
                field: "params",
                expected: "finite values",
                found: *bad as f64,
            });
        }
        Ok(Mlp {
            sizes: r.sizes,
            params: r.params,
        })
    }
}

/// Number of parameters of an MLP with these layer sizes, or why the sizes
/// are invalid.
fn param_count(sizes: &[usize]) -> Result<usize, NnError> {
    let invalid = || NnError::InvalidSizes(sizes.to_vec());
    if sizes.len() < 2 || sizes.contains(&0) {
        return Err(invalid());
    }
    // Checked: the sizes may come from a file.
    sizes.windows(2).try_fold(0usize, |n, w| {
        w[0].checked_mul(w[1])
            .and_then(|p| p.checked_add(w[1]))
            .and_then(|p| p.checked_add(n))
            .ok_or_else(invalid)
    })
}

impl Mlp {
    /// A network with layer sizes `[in, h1, ..., out]`, every layer
    /// initialized with `init` from `rng`.
    pub fn new<R: Rng + ?Sized>(sizes: &[usize], init: Init, rng: &mut R) -> Result<Mlp, NnError> {
        let n = param_count(sizes)?;
        let mut mlp = Mlp {
            sizes: sizes.to_vec(),
            params: vec![0.0; n],
        };
        for l in 0..mlp.num_layers() {
            mlp.init_layer(l, init, rng)?;
        }
        Ok(mlp)
    }

    /// Re-initializes layer `l` (0 = first affine map) with `init` and zero
    /// biases, e.g. `NormC(0.01)` on the output layer.
    ///
    /// Panics if `l >= num_layers()`.
    pub fn init_layer<R: Rng + ?Sized>(
        &mut self,
        l: usize,
        init: Init,
        rng: &mut R,
    ) -> Result<(), NnError> {
        let lay = self.layer(l);
        let w = &mut self.params[lay.weights.clone()];
        match init {
            Init::NormC(std) => {
                if !(std.is_finite() && std >= 0.0) {
                    return Err(NnError::InvalidValue {
                        field: "init.normc",
                        expected: "a finite std >= 0",
                        found: std as f64,
                    });
                }
                for x in w.iter_mut() {
                    *x = rng.sample(StandardNormal);
                }
                // Row i of the column-major matrix is output unit i's
                // incoming weights.
                for i in 0..lay.n_out {
                    let norm = (0..lay.n_in)
                        .map(|j| (w[j * lay.n_out + i] as f64).powi(2))
                        .sum::<f64>()
                        .sqrt();
                    let scale = if norm > 0.0 { std as f64 / norm } else { 0.0 };
                    for j in 0..lay.n_in {
                        w[j * lay.n_out + i] = (w[j * lay.n_out + i] as f64 * scale) as f32;
                    }
                }
            }
            Init::Glorot => {
                let r = (6.0 / (lay.n_in + lay.n_out) as f32).sqrt();
                for x in w.iter_mut() {
                    *x = rng.random_range(-r..r);
                }
            }
        }
        self.params[lay.bias].fill(0.0);
        Ok(())
    }

    /// Layer sizes `[in, h1, ..., out]`.
    pub fn sizes(&self) -> &[usize] {
        &self.sizes
    }

    /// Input dimension.
    pub fn input_dim(&self) -> usize {
        self.sizes[0]
    }

    /// Output dimension.
    pub fn output_dim(&self) -> usize {
        self.sizes[self.sizes.len() - 1]
    }

    /// Number of affine layers (hidden layers + 1).
    pub fn num_layers(&self) -> usize {
        self.sizes.len() - 1
    }

    /// Total number of parameters (length of [`Mlp::params`] and of every
    /// gradient vector).
    pub fn num_params(&self) -> usize {
        self.params.len()
    }

    /// The flat parameter vector.
    pub fn params(&self) -> &[f32] {
        &self.params
    }

    /// The flat parameter vector, mutable (for optimizers and restores).
    pub fn params_mut(&mut self) -> &mut [f32] {
        &mut self.params
    }

    /// Copies the parameters of `other` (e.g. into a target network); both
    /// must have the same layer sizes.
    pub fn copy_from(&mut self, other: &Mlp) -> Result<(), NnError> {
        if self.sizes != other.sizes {
            return Err(NnError::ArchitectureMismatch {
                expected: self.sizes.clone(),
                found: other.sizes.clone(),
            });
        }
        self.params.copy_from_slice(&other.params);
        Ok(())
    }

    /// Position of layer `l`'s weights and biases in the flat vector.
    ///
    /// Panics if `l >= num_layers()`.
    pub fn layer(&self, l: usize) -> LayerLayout {
        assert!(
            l < self.num_layers(),
            "layer {l} of a {}-layer MLP",
            self.num_layers()
        );
        let start: usize = self.sizes[..=l]
            .windows(2)
            .map(|w| w[0] * w[1] + w[1])
            .sum();
        let (n_in, n_out) = (self.sizes[l], self.sizes[l + 1]);
        let w_end = start + n_in * n_out;
        LayerLayout {
            n_in,
            n_out,
            weights: start..w_end,
            bias: w_end..w_end + n_out,
        }
    }

    /// Layer `l`'s weight matrix `W_l` (`n_out × n_in`) as a view.
    pub fn weights(&self, l: usize) -> DMatrixView<'_, f32> {
        let lay = self.layer(l);
        DMatrixView::from_slice(&self.params[lay.weights], lay.n_out, lay.n_in)
    }

    /// Layer `l`'s biases (`n_out`).
    pub fn bias(&self, l: usize) -> &[f32] {
        &self.params[self.layer(l).bias]
    }

    /// Folds an input standardization into the first layer: afterwards the network maps a
    /// raw input x as it mapped (x − mean) / std before (`mean`, `std`: `input_dim()` values,
    /// std positive). Lets a network trained on standardized inputs be saved and used as
    /// one that takes raw ones.
    pub fn fold_input_standardization(&mut self, mean: &[f32], std: &[f32]) {
        let lay = self.layer(0);
        assert_eq!(
            mean.len(),
            lay.n_in,
            "fold_input_standardization: mean length"
        );
        assert_eq!(
            std.len(),
            lay.n_in,
            "fold_input_standardization: std length"
        );
        let (w, b) =
            self.params[lay.weights.start..lay.bias.end].split_at_mut(lay.n_in * lay.n_out);
        for (j, (m, s)) in mean.iter().zip(std).enumerate() {
            for i in 0..lay.n_out {
                let wij = &mut w[j * lay.n_out + i];
                *wij /= s;
                b[i] -= *wij * m;
            }
        }
    }

    /// Output for one input, without allocating: `x` has `input_dim()`
    /// values, `out` receives `output_dim()` values, `ws` comes from
    /// [`MlpWorkspace::new`] for a network of these sizes.
    pub fn forward_one(&self, x: &[f32], ws: &mut MlpWorkspace, out: &mut [f32]) {
        assert_eq!(x.len(), self.input_dim(), "forward_one: input length");
        assert_eq!(out.len(), self.output_dim(), "forward_one: output length");
        let width = max_hidden(&self.sizes);
        assert!(
            ws.a.len() >= width,
            "forward_one: workspace built for a smaller network"
        );
        let last = self.num_layers() - 1;
        let (mut cur, mut next) = (&mut ws.a[..width], &mut ws.b[..width]);
        for l in 0..=last {
            let lay = self.layer(l);
            let input: &[f32] = if l == 0 { x } else { &cur[..lay.n_in] };
            let w = &self.params[lay.weights.clone()];
            let b = &self.params[lay.bias.clone()];
            if l == last {
                affine(w, b, input, out);
            } else {
                let y = &mut next[..lay.n_out];
                affine(w, b, input, y);
                tanh_in_place(y);
                std::mem::swap(&mut cur, &mut next);
            }
        }
    }

    /// Batched forward pass of the `input_dim() × n` matrix `x` (samples as
    /// columns). Keeps every layer's activations in `cache` for
    /// [`Mlp::backward`]; the output (`output_dim() × n`) is
    /// [`MlpCache::output`]. Buffers are reused while `n` stays the same.
    pub fn forward<S: Storage<f32, Dyn, Dyn>>(
        &self,
        x: &Matrix<f32, Dyn, Dyn, S>,
        cache: &mut MlpCache,
    ) {
        assert_eq!(x.nrows(), self.input_dim(), "forward: input rows");
        let n = x.ncols();
        cache.shape_for(&self.sizes, n);
        cache.input.copy_from(x);
        let last = self.num_layers() - 1;
        for l in 0..=last {
            let (before, rest) = cache.acts.split_at_mut(l);
            let a_in = if l == 0 { &cache.input } else { &before[l - 1] };
            let z = &mut rest[0];
            let b = self.bias(l);
            for col in z.as_mut_slice().chunks_exact_mut(b.len()) {
                col.copy_from_slice(b);
            }
            z.gemm(1.0, &self.weights(l), a_in, 1.0);
            if l < last {
                tanh_in_place(z.as_mut_slice());
            }
        }
    }

    /// Backward pass for the batch last passed to [`Mlp::forward`] with this
    /// `cache`. `d_out` is dL/d(output), `output_dim() × n`. **Adds** dL/dθ
    /// into `grad` (flat layout, `num_params()` long), so several losses can
    /// accumulate; if `d_input` is given it is set (resized if needed) to
    /// dL/dx, `input_dim() × n`.
    ///
    /// The cache is mutable because it also holds the per-layer error
    /// buffers, so repeated updates allocate nothing of their own.
    pub fn backward(
        &self,
        cache: &mut MlpCache,
        d_out: &DMatrix<f32>,
        grad: &mut [f32],
        mut d_input: Option<&mut DMatrix<f32>>,
    ) {
        let n = cache.input.ncols();
        assert_eq!(grad.len(), self.num_params(), "backward: gradient length");
        assert!(
            cache.input.nrows() == self.input_dim()
                && cache.acts.len() == self.num_layers()
                && cache
                    .acts
                    .iter()
                    .zip(&self.sizes[1..])
                    .all(|(a, &rows)| a.nrows() == rows),
            "backward: cache holds a forward pass of another network"
        );
        assert_eq!(
            d_out.shape(),
            (self.output_dim(), n),
            "backward: d_out shape"
        );
        if let Some(dx) = d_input.as_deref_mut() {
            if dx.shape() != (self.input_dim(), n) {
                *dx = DMatrix::zeros(self.input_dim(), n);
            }
        }
        let last = self.num_layers() - 1;
        for l in (0..=last).rev() {
            let a_in = if l == 0 {
                &cache.input
            } else {
                &cache.acts[l - 1]
            };
            // deltas[l] holds dL/dz_l for hidden layer l; split so that the
            // error of layer l can be read while that of l − 1 is written.
            let (below, here) = cache.deltas.split_at_mut(l);
            let d_prev = match l {
                0 => d_input.as_deref_mut(),
                _ => Some(&mut below[l - 1]),
            };
            let w_t = &mut cache.weights_t;
            if l == last {
                self.layer_backward(l, d_out, a_in, grad, d_prev, w_t);
            } else {
                self.layer_backward(l, &here[0], a_in, grad, d_prev, w_t);
            }
            if l > 0 {
                let d = cache.deltas[l - 1].as_mut_slice();
                for (d, y) in d.iter_mut().zip(cache.acts[l - 1].as_slice()) {
                    *d *= 1.0 - y * y;
                }
            }
        }
    }

    /// For layer `l` with error `delta` = dL/dz (`n_out × n`) and input
    /// `a_in` (`n_in × n`): adds dL/dW = δ·aᵀ and dL/db = Σ_columns δ into
    /// `grad`, and sets `d_prev` = Wᵀ·δ (dL/d a_in) when given, using
    /// `w_t` (at least `n_in·n_out` long) as scratch for Wᵀ.
    fn layer_backward(
        &self,
        l: usize,
        delta: &DMatrix<f32>,
        a_in: &DMatrix<f32>,
        grad: &mut [f32],
        d_prev: Option<&mut DMatrix<f32>>,
        w_t: &mut [f32],
    ) {
        let lay = self.layer(l);
        let n = a_in.ncols();
        // aᵀ as a strided view, so the gemm needs no transposed copy of the
        // activations. Only the right operand may be strided: nalgebra's
        // small-matrix fallback indexes a strided left operand out of bounds.
        let a_t = DMatrixView::from_slice_with_strides(a_in.as_slice(), n, lay.n_in, lay.n_in, 1);
        DMatrixViewMut::from_slice(&mut grad[lay.weights.clone()], lay.n_out, lay.n_in)
            .gemm(1.0, delta, &a_t, 1.0);
        let db = &mut grad[lay.bias.clone()];
        for col in delta.as_slice().chunks_exact(lay.n_out) {
            for (g, d) in db.iter_mut().zip(col) {
                *g += d;
            }
        }
        if let Some(d_prev) = d_prev {
            // Wᵀ is the left operand here, so it is copied contiguous.
            let w = &self.params[lay.weights];
            let w_t = &mut w_t[..w.len()];
            for (i, row) in w_t.chunks_exact_mut(lay.n_in).enumerate() {
                for (j, v) in row.iter_mut().enumerate() {
                    *v = w[j * lay.n_out + i];
                }
            }
            d_prev.gemm(
                1.0,
                &DMatrixView::from_slice(w_t, lay.n_in, lay.n_out),
                delta,
                0.0,
            );
        }
    }
}

/// Output rows accumulated together in [`affine`]: 16 f32 accumulators stay
/// in registers (measured fastest for 16- and 64-unit layers).
const BLOCK: usize = 16;

/// `out = W·x + b` for a column-major `W` (`out.len() × x.len()`). For each
/// block of output rows, one axpy per input into the block's accumulators:
/// the loop vectorizes without reassociating any sum, so the result does not
/// depend on the block size.
#[inline]
fn affine(w: &[f32], b: &[f32], x: &[f32], out: &mut [f32]) {
    let n_out = out.len();
    for (k, rows) in out.chunks_mut(BLOCK).enumerate() {
        let (r0, len) = (k * BLOCK, rows.len());
        let col = |j: usize| &w[j * n_out + r0..j * n_out + r0 + len];
        match <&mut [f32; BLOCK]>::try_from(&mut *rows) {
            // A full block: fixed-size accumulators the compiler keeps in registers.
            Ok(rows) => {
                let mut acc: [f32; BLOCK] = b[r0..r0 + BLOCK].try_into().expect("full block");
                for (j, &xj) in x.iter().enumerate() {
                    let c: &[f32; BLOCK] = col(j).try_into().expect("full block");
                    for (a, &wij) in acc.iter_mut().zip(c) {
                        *a += wij * xj;
                    }
                }
                *rows = acc;
            }
            Err(_) => {
                rows.copy_from_slice(&b[r0..r0 + len]);
                for (j, &xj) in x.iter().enumerate() {
                    for (o, &wij) in rows.iter_mut().zip(col(j)) {
                        *o += wij * xj;
                    }
                }
            }
        }
    }
}

/// Widest hidden layer (0 without hidden layers).
fn max_hidden(sizes: &[usize]) -> usize {
    sizes[1..sizes.len() - 1].iter().copied().max().unwrap_or(0)
}

/// Caller-owned scratch for [`Mlp::forward_one`]: two buffers as wide as the
/// widest hidden layer. One per thread; reusable for any network no wider
/// than the one it was built for.
#[derive(Debug, Clone)]
pub struct MlpWorkspace {
    a: Vec<f32>,
    b: Vec<f32>,
}

impl MlpWorkspace {
    /// Scratch sized for `mlp`.
    pub fn new(mlp: &Mlp) -> MlpWorkspace {
        let width = max_hidden(&mlp.sizes);
        MlpWorkspace {
            a: vec![0.0; width],
            b: vec![0.0; width],
        }
    }
}

/// Activations of one batched forward pass and the error buffers of its
/// backward pass. Start with `MlpCache::default()`; it reshapes itself when
/// the network or batch size changes and reuses its buffers otherwise.
#[derive(Debug, Clone, Default)]
pub struct MlpCache {
    /// Copy of the input batch, `in × n`.
    input: DMatrix<f32>,
    /// Output of each layer, `sizes[l + 1] × n` (tanh applied on hidden
    /// layers, linear on the last).
    acts: Vec<DMatrix<f32>>,
    /// dL/dz for each hidden layer, same shapes as the hidden `acts`.
    deltas: Vec<DMatrix<f32>>,
    /// Scratch for one layer's transposed weights (largest layer).
    weights_t: Vec<f32>,
}

impl MlpCache {
    /// Network output of the last forward pass, `output_dim() × n`.
    ///
    /// Panics if no forward pass was run.
    pub fn output(&self) -> &DMatrix<f32> {
        self.acts
            .last()
            .expect("MlpCache::output before any forward pass")
    }

    /// Number of samples in the cached batch.
    pub fn batch_size(&self) -> usize {
        self.input.ncols()
    }

    fn shape_for(&mut self, sizes: &[usize], n: usize) {
        fn fit(m: &mut DMatrix<f32>, rows: usize, n: usize) {
            if m.shape() != (rows, n) {
                *m = DMatrix::zeros(rows, n);
            }
        }
        fit(&mut self.input, sizes[0], n);
        let layers = sizes.len() - 1;
        self.acts.resize_with(layers, DMatrix::default);
        self.deltas.resize_with(layers - 1, DMatrix::default);
        for (m, &rows) in self.acts.iter_mut().zip(&sizes[1..]) {
            fit(m, rows, n);
        }
        for (m, &rows) in self.deltas.iter_mut().zip(&sizes[1..]) {
            fit(m, rows, n);
        }
        let largest = sizes.windows(2).map(|w| w[0] * w[1]).max().unwrap_or(0);
        self.weights_t.resize(largest, 0.0);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn layout_is_contiguous_and_complete() {
        let mut rng = ChaCha8Rng::seed_from_u64(0);
        let mlp = Mlp::new(&[3, 4, 2], Init::Glorot, &mut rng).unwrap();
        assert_eq!(mlp.num_params(), 3 * 4 + 4 + 4 * 2 + 2);
        let l0 = mlp.layer(0);
        let l1 = mlp.layer(1);
        assert_eq!((l0.weights.clone(), l0.bias.clone()), (0..12, 12..16));
        assert_eq!((l1.weights.clone(), l1.bias.clone()), (16..24, 24..26));
        assert_eq!(mlp.weights(1).shape(), (2, 4));
        // Column-major: entry (i, j) at j·n_out + i.
        assert_eq!(mlp.weights(0)[(1, 2)], mlp.params()[2 * 4 + 1]);
    }

    #[test]
    fn folded_standardization_maps_raw_inputs_as_standardized_ones() {
        let mut rng = ChaCha8Rng::seed_from_u64(4);
        let mlp = Mlp::new(&[3, 5, 2], Init::Glorot, &mut rng).unwrap();
        let (mean, std) = ([10.0f32, -2.0, 0.5], [4.0f32, 0.1, 1.0]);
        let mut folded = mlp.clone();
        folded.fold_input_standardization(&mean, &std);
        let x = [13.0f32, -2.05, 0.2];
        let z: Vec<f32> = x
            .iter()
            .zip(&mean)
            .zip(&std)
            .map(|((x, m), s)| (x - m) / s)
            .collect();
        let mut ws = MlpWorkspace::new(&mlp);
        let (mut want, mut got) = ([0.0f32; 2], [0.0f32; 2]);
        mlp.forward_one(&z, &mut ws, &mut want);
        folded.forward_one(&x, &mut ws, &mut got);
        for (w, g) in want.iter().zip(&got) {
            assert!((w - g).abs() < 1e-5, "{want:?} vs {got:?}");
        }
    }

    #[test]
    fn forward_one_by_hand() {
        // 2 → 2 → 1 with hand-set weights.
        let mut rng = ChaCha8Rng::seed_from_u64(0);
        let mut mlp = Mlp::new(&[2, 2, 1], Init::Glorot, &mut rng).unwrap();
        // W0 = [[1, 2], [3, 4]] column-major, b0 = [0.5, -1], W1 = [[1, -1]], b1 = [0.25].
        mlp.params_mut()
            .copy_from_slice(&[1.0, 3.0, 2.0, 4.0, 0.5, -1.0, 1.0, -1.0, 0.25]);
        let x = [0.1f32, -0.2];
        let h0 = (1.0f64 * 0.1 + 2.0 * -0.2 + 0.5).tanh();
        let h1 = (3.0f64 * 0.1 + 4.0 * -0.2 - 1.0).tanh();
        let expected = h0 - h1 + 0.25;
        let mut ws = MlpWorkspace::new(&mlp);
        let mut out = [0.0f32];
        mlp.forward_one(&x, &mut ws, &mut out);
        assert!(
            (out[0] as f64 - expected).abs() < 1e-6,
            "{} vs {expected}",
            out[0]
        );
    }

    #[test]
    #[should_panic(expected = "cache holds a forward pass of another network")]
    fn backward_rejects_a_cache_of_another_network() {
        let mut rng = ChaCha8Rng::seed_from_u64(0);
        let a = Mlp::new(&[3, 4, 2], Init::Glorot, &mut rng).unwrap();
        let b = Mlp::new(&[3, 5, 2], Init::Glorot, &mut rng).unwrap();
        let mut cache = MlpCache::default();
        a.forward(&DMatrix::zeros(3, 2), &mut cache);
        let mut grad = vec![0.0; b.num_params()];
        b.backward(&mut cache, &DMatrix::zeros(2, 2), &mut grad, None);
    }

    #[test]
    fn invalid_sizes_and_init_are_errors() {
        let mut rng = ChaCha8Rng::seed_from_u64(0);
        assert_eq!(
            Mlp::new(&[3], Init::Glorot, &mut rng),
            Err(NnError::InvalidSizes(vec![3]))
        );
        assert_eq!(
            Mlp::new(&[3, 0, 2], Init::Glorot, &mut rng),
            Err(NnError::InvalidSizes(vec![3, 0, 2]))
        );
        assert!(matches!(
            Mlp::new(&[3, 2], Init::NormC(-1.0), &mut rng),
            Err(NnError::InvalidValue {
                field: "init.normc",
                ..
            })
        ));
    }
}
