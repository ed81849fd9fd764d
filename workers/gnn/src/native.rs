//! Native inference: the trained network evaluated in plain Rust (no libtorch), batched over
//! many graphs at once.
//!
//! At load time the first layer's four projections of every vocabulary word are computed
//! once (a name embedding is a fixed input), BatchNorm is reduced to a per-channel scale and
//! shift, and each layer's query/key/value/skip weights are fused into one matrix, so a
//! forward pass is one matrix product per layer plus the per-edge attention.
use crate::features::{EncodedGraph, Encoder, FeatureLayout, GraphBatch, Normaliser};
use crate::packed::{general_multiply_add, PackedMatrix};
use crate::spec::{
    Architecture, EmbeddingSpec, FeatureSpec, ModelSpec, MODEL_FORMAT, MODEL_FORMAT_VERSION,
    VOCABULARY_TENSOR, WEIGHTS_FILE,
};
use crate::vocab::f32_values;
use crate::GnnError;
use foresight_schema::{Domain, SceneGraph};
use safetensors::tensor::{Dtype, SafeTensors, TensorView};
use sha2::{Digest, Sha256};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// One conv layer, arranged for `X · W`.
#[derive(Debug, Clone)]
struct Layer {
    out: usize,
    /// `input × 4·out`, blocks query | key | value | skip (layer 0: the rows after the
    /// embedding only), packed for the product with the node rows.
    weights: PackedMatrix,
    /// `4·out` biases (layer 0: folded into `word_projections`).
    bias: Vec<f32>,
    /// The edge attribute's projection (shared by key and value), `out`.
    edge: Vec<f32>,
    /// BatchNorm in eval mode as `x · scale + shift`.
    scale: Vec<f32>,
    shift: Vec<f32>,
}

/// A loaded model, ready to score scene graphs.
#[derive(Debug, Clone)]
pub struct Estimator {
    spec: ModelSpec,
    encoder: Encoder,
    layers: Vec<Layer>,
    /// Per vocabulary word, layer 0's four projections of its embedding plus the biases.
    word_projections: Vec<f32>,
    head: Vec<f32>,
    head_bias: f32,
    negative_slope: f32,
    dir: PathBuf,
    threads: usize,
}

/// The tensors of a weights file by name, checked against the expected shapes.
pub struct WeightFile {
    tensors: HashMap<String, (Vec<usize>, Vec<f32>)>,
    path: PathBuf,
}

impl WeightFile {
    /// Parses a safetensors file's bytes (every tensor must be F32).
    pub fn parse(bytes: &[u8], path: &Path) -> Result<Self, GnnError> {
        let st = SafeTensors::deserialize(bytes).map_err(|e| GnnError::bad_file(path, e))?;
        let mut tensors = HashMap::new();
        for (name, view) in st.tensors() {
            if view.dtype() != Dtype::F32 {
                return Err(GnnError::bad_file(
                    path,
                    format!("tensor {name:?} is {:?}, expected F32", view.dtype()),
                ));
            }
            tensors.insert(name, (view.shape().to_vec(), f32_values(view.data())));
        }
        Ok(WeightFile {
            tensors,
            path: path.to_path_buf(),
        })
    }

    /// The values of `name`, which must have `shape`.
    pub fn take(&mut self, name: &str, shape: &[usize]) -> Result<Vec<f32>, GnnError> {
        let (s, v) = self
            .tensors
            .remove(name)
            .ok_or_else(|| GnnError::bad_file(&self.path, format!("no tensor {name:?}")))?;
        if s != shape {
            return Err(GnnError::bad_file(
                &self.path,
                format!("tensor {name:?} has shape {s:?}, the model.json describes {shape:?}"),
            ));
        }
        Ok(v)
    }

    /// The tensors as a safetensors file (F32, little-endian, names in order).
    pub fn to_bytes(&self) -> Result<Vec<u8>, String> {
        let mut names: Vec<&String> = self.tensors.keys().collect();
        names.sort();
        let data: Vec<(&String, &Vec<usize>, Vec<u8>)> = names
            .into_iter()
            .map(|name| {
                let (shape, values) = &self.tensors[name];
                let bytes = values.iter().flat_map(|v| v.to_le_bytes()).collect();
                (name, shape, bytes)
            })
            .collect();
        let views = data
            .iter()
            .map(|(name, shape, bytes)| {
                TensorView::new(Dtype::F32, shape.to_vec(), bytes).map(|v| (name.as_str(), v))
            })
            .collect::<Result<Vec<_>, _>>()
            .map_err(|e| e.to_string())?;
        safetensors::serialize(views, None).map_err(|e| e.to_string())
    }

    /// Names left after every expected tensor was taken.
    pub fn leftover(&self) -> Vec<String> {
        let mut v: Vec<String> = self.tensors.keys().cloned().collect();
        v.sort();
        v
    }
}

/// The dot product in eight interleaved partial sums (a sum in strict order cannot be
/// vectorised; the attention's scores were a sixth of inference time that way).
#[inline(always)]
fn dot(a: &[f32], b: &[f32]) -> f32 {
    let mut lanes = [0f32; 8];
    let (a8, b8) = (a.chunks_exact(8), b.chunks_exact(8));
    let tail: f32 = a8
        .remainder()
        .iter()
        .zip(b8.remainder())
        .map(|(x, y)| x * y)
        .sum();
    for (x, y) in a8.zip(b8) {
        for l in 0..8 {
            lanes[l] += x[l] * y[l];
        }
    }
    lanes.iter().sum::<f32>() + tail
}

impl Estimator {
    /// Loads `DIR/model.json` and `DIR/model.safetensors`; errors name the file and the
    /// mismatch.
    pub fn load(dir: &Path) -> Result<Self, GnnError> {
        let spec = ModelSpec::read(dir)?;
        let path = dir.join(WEIGHTS_FILE);
        let bytes = std::fs::read(&path).map_err(|source| GnnError::Io {
            path: path.clone(),
            source,
        })?;
        let digest = hex::encode(Sha256::digest(&bytes));
        if digest != spec.weights_sha256 {
            return Err(GnnError::bad_file(
                &path,
                format!(
                    "SHA-256 is {digest}, model.json records {} (the weights were changed or \
                     belong to another model)",
                    spec.weights_sha256
                ),
            ));
        }
        let weights = WeightFile::parse(&bytes, &path)?;
        Self::from_parts(spec, weights, dir)
    }

    /// Builds the estimator from a spec and its weights.
    pub fn from_parts(spec: ModelSpec, mut w: WeightFile, dir: &Path) -> Result<Self, GnnError> {
        spec.check()
            .map_err(|m| GnnError::bad_file(dir.join(crate::spec::SPEC_FILE), m))?;
        let arch = &spec.architecture;
        let emb = spec.features.layout.embedding_dim;
        let vocab = spec.vocabulary.len();
        let embeddings = w.take(VOCABULARY_TENSOR, &[vocab, emb])?;
        let eps = arch.batch_norm_eps as f32;
        let mut layers = Vec::new();
        let mut word_projections = Vec::new();
        for l in 0..arch.hidden.len() {
            let (input, out) = arch.layer_dims(l);
            let mut fused = vec![0f32; input * 4 * out];
            let mut bias = vec![0f32; 4 * out];
            for (b, lin) in ["lin_query", "lin_key", "lin_value", "lin_skip"]
                .iter()
                .enumerate()
            {
                let wt = w.take(&format!("convs.{l}.{lin}.weight"), &[out, input])?;
                let bs = w.take(&format!("convs.{l}.{lin}.bias"), &[out])?;
                for o in 0..out {
                    for i in 0..input {
                        fused[i * 4 * out + b * out + o] = wt[o * input + i];
                    }
                    bias[b * out + o] = bs[o];
                }
            }
            let edge = w.take(&format!("convs.{l}.lin_edge.weight"), &[out, 1])?;
            let g = w.take(&format!("norms.{l}.weight"), &[out])?;
            let beta = w.take(&format!("norms.{l}.bias"), &[out])?;
            let mean = w.take(&format!("norms.{l}.running_mean"), &[out])?;
            let var = w.take(&format!("norms.{l}.running_var"), &[out])?;
            let scale: Vec<f32> = (0..out).map(|o| g[o] / (var[o] + eps).sqrt()).collect();
            let shift: Vec<f32> = (0..out).map(|o| beta[o] - mean[o] * scale[o]).collect();
            if l == 0 {
                // Project every word once: rows 0..emb of the fused matrix.
                word_projections = bias.repeat(vocab);
                general_multiply_add(
                    vocab,
                    emb,
                    4 * out,
                    &embeddings,
                    &fused,
                    &mut word_projections,
                );
                fused.drain(..emb * 4 * out);
            }
            let input = if l == 0 { input - emb } else { input };
            layers.push(Layer {
                out,
                weights: PackedMatrix::new(input, 4 * out, fused),
                bias,
                edge,
                scale,
                shift,
            });
        }
        let last = *arch.hidden.last().expect("checked non-empty");
        let head = w.take("lin.weight", &[1, 2 * last])?;
        let head_bias = w.take("lin.bias", &[1])?[0];
        let leftover = w.leftover();
        if !leftover.is_empty() {
            return Err(GnnError::bad_file(
                &w.path,
                format!("tensors the model.json does not describe: {leftover:?}"),
            ));
        }
        let encoder = Encoder::new(
            spec.features.layout.clone(),
            spec.normaliser.clone(),
            &spec.vocabulary,
            format!("model {}", dir.display()),
        );
        Ok(Estimator {
            negative_slope: arch.negative_slope as f32,
            spec,
            encoder,
            layers,
            word_projections,
            head,
            head_bias,
            dir: dir.to_path_buf(),
            threads: 1,
        })
    }

    /// A model of the reference architecture with `hidden` widths and random weights over
    /// `vocabulary` (random embeddings too), drawn from `seed`: for tests and benchmarks of
    /// inference, whose results do not depend on what was learned.
    pub fn random(
        domain: Domain,
        layout: FeatureLayout,
        vocabulary: Vec<String>,
        hidden: Vec<usize>,
        seed: u64,
    ) -> Self {
        let (spec, weights) = Self::random_parts(domain, layout, vocabulary, hidden, seed);
        Self::from_parts(spec, weights, Path::new("random")).expect("the shapes are the spec's own")
    }

    /// [`Estimator::random`] written as a model directory (`model.json` with the weights'
    /// SHA-256, `model.safetensors`) and loaded from it: a model for tests of the programs
    /// that take a model directory.
    pub fn write_random(
        dir: &Path,
        domain: Domain,
        layout: FeatureLayout,
        vocabulary: Vec<String>,
        hidden: Vec<usize>,
        seed: u64,
    ) -> Result<Self, GnnError> {
        let (mut spec, weights) = Self::random_parts(domain, layout, vocabulary, hidden, seed);
        let path = dir.join(WEIGHTS_FILE);
        let bytes = weights
            .to_bytes()
            .map_err(|e| GnnError::bad_file(&path, e))?;
        spec.weights_sha256 = hex::encode(Sha256::digest(&bytes));
        std::fs::write(&path, &bytes).map_err(|source| GnnError::Io {
            path: path.clone(),
            source,
        })?;
        spec.write(dir)?;
        Self::load(dir)
    }

    fn random_parts(
        domain: Domain,
        layout: FeatureLayout,
        vocabulary: Vec<String>,
        hidden: Vec<usize>,
        seed: u64,
    ) -> (ModelSpec, WeightFile) {
        let arch = Architecture::transformer_conv(layout.input_dim(), hidden);
        let embedding = EmbeddingSpec {
            model: "random".into(),
            dim: layout.embedding_dim,
            script: "none".into(),
            table_sha256: String::new(),
        };
        // SplitMix64: uniform values in [-0.3, 0.3), variances in [0.5, 1.5).
        let mut state = seed;
        let mut uniform = move || {
            state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = state;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            ((z ^ (z >> 31)) >> 40) as f32 / (1u64 << 24) as f32
        };
        let mut shapes = arch.tensor_shapes();
        shapes.push((
            VOCABULARY_TENSOR.into(),
            vec![vocabulary.len(), layout.embedding_dim],
        ));
        let tensors = shapes
            .into_iter()
            .map(|(name, shape)| {
                let len: usize = shape.iter().product();
                let values = (0..len)
                    .map(|_| match name.ends_with("running_var") {
                        true => 0.5 + uniform(),
                        false => 0.6 * uniform() - 0.3,
                    })
                    .collect();
                (name, (shape, values))
            })
            .collect();
        let spec = ModelSpec {
            format: MODEL_FORMAT.into(),
            format_version: MODEL_FORMAT_VERSION,
            architecture: arch,
            features: FeatureSpec::new(domain, embedding, layout),
            vocabulary,
            normaliser: Normaliser {
                position_mean: [20.0, 20.0],
                position_std: [10.0, 10.0],
                label_mean: 300.0,
                label_std: 100.0,
            },
            training: serde_json::Value::Null,
            data: Vec::new(),
            metrics: serde_json::Value::Null,
            parent: None,
            weights_sha256: String::new(),
            created_by: "Estimator::random".into(),
        };
        let weights = WeightFile {
            tensors,
            path: PathBuf::from("random").join(WEIGHTS_FILE),
        };
        (spec, weights)
    }

    /// The model's description.
    pub fn spec(&self) -> &ModelSpec {
        &self.spec
    }

    /// The directory it was loaded from.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// The encoder matching this model's inputs.
    pub fn encoder(&self) -> &Encoder {
        &self.encoder
    }

    /// Estimated V_AP (cost units) of each scene graph, in one batched pass.
    pub fn predict(&self, graphs: &[SceneGraph]) -> Result<Vec<f64>, GnnError> {
        let encoded = graphs
            .iter()
            .map(|g| self.encoder.encode(g))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(self.predict_encoded(&encoded))
    }

    /// Uses up to `threads` threads per call (default 1: workers are processes already, one
    /// per core); the graphs of a call are split between them.
    pub fn set_threads(&mut self, threads: usize) {
        self.threads = threads.max(1);
    }

    /// Estimated V_AP (cost units) of already encoded graphs.
    pub fn predict_encoded(&self, graphs: &[EncodedGraph]) -> Vec<f64> {
        self.forward_graphs(graphs)
            .into_iter()
            .map(|y| self.spec.normaliser.denormalise_label(y))
            .collect()
    }

    /// Raw outputs of encoded graphs, split into one batch per thread.
    pub fn forward_graphs(&self, graphs: &[EncodedGraph]) -> Vec<f32> {
        let threads = self.threads.min(graphs.len()).max(1);
        if threads == 1 {
            return self.forward(&GraphBatch::collate(graphs));
        }
        let chunk = graphs.len().div_ceil(threads);
        std::thread::scope(|scope| {
            let handles: Vec<_> = graphs
                .chunks(chunk)
                .map(|part| scope.spawn(move || self.forward(&GraphBatch::collate(part))))
                .collect();
            handles
                .into_iter()
                .flat_map(|h| h.join().expect("a forward pass does not panic"))
                .collect()
        })
    }

    /// The network's raw (normalised) outputs for a batch, one per graph.
    pub fn forward(&self, batch: &GraphBatch) -> Vec<f32> {
        let in_edges = InEdges::new(batch.nodes(), &batch.targets);
        let edges = EdgeList {
            sources: &batch.sources,
            edge_attr: &batch.edge_attr,
            in_edges: &in_edges,
        };
        let x = self.layers_through(&batch.names, &batch.rest, &edges, |_, _, _| {});
        let last = self.last_width();
        let mut sums = vec![0f32; batch.graphs * last];
        for (i, &g) in batch.graph_of_node.iter().enumerate() {
            let row = &mut sums[g as usize * last..(g as usize + 1) * last];
            for (acc, v) in row.iter_mut().zip(&x[i * last..(i + 1) * last]) {
                *acc += v;
            }
        }
        (0..batch.graphs)
            .map(|g| self.head_of(&sums[g * last..(g + 1) * last], batch.node_counts[g]))
            .collect()
    }

    /// Width of the last layer's node outputs.
    pub(crate) fn last_width(&self) -> usize {
        self.layers.last().map_or(0, |l| l.out)
    }

    /// Number of conv layers.
    pub(crate) fn layer_count(&self) -> usize {
        self.layers.len()
    }

    /// Width of layer `l`'s projections (query | key | value | skip) and of its outputs.
    pub(crate) fn layer_widths(&self, l: usize) -> (usize, usize) {
        (4 * self.layers[l].out, self.layers[l].out)
    }

    /// A label in cost units from a raw output.
    pub fn denormalise(&self, output: f32) -> f64 {
        self.spec.normaliser.denormalise_label(output)
    }

    /// Every layer over all nodes; `keep(l, projections, outputs)` sees each layer's rows
    /// before they are dropped. Returns the last layer's outputs.
    pub(crate) fn layers_through(
        &self,
        names: &[u32],
        rest: &[f32],
        edges: &EdgeList,
        mut keep: impl FnMut(usize, &[f32], &[f32]),
    ) -> Vec<f32> {
        let n = names.len();
        let mut x: Vec<f32> = Vec::new();
        let mut scores: Vec<f32> = Vec::new();
        for (l, layer) in self.layers.iter().enumerate() {
            let (o, w4) = (layer.out, 4 * layer.out);
            let mut p: Vec<f32> = Vec::with_capacity(n * w4);
            if l == 0 {
                self.project_first(names, rest, &mut p);
            } else {
                self.project(l, n, &x, &mut p);
            }
            let mut next = vec![0f32; n * o];
            for (i, out) in next.chunks_exact_mut(o).enumerate() {
                self.node_output(l, i, edges, |j| &p[j * w4..(j + 1) * w4], &mut scores, out);
            }
            keep(l, &p, &next);
            x = next;
        }
        x
    }

    /// Appends layer 0's projections of nodes with these names and inputs after the
    /// embedding (each row starts as its word's projections, written once rather than
    /// zeroed first: a house's first layer is 700 KB).
    pub(crate) fn project_first(&self, names: &[u32], rest: &[f32], p: &mut Vec<f32>) {
        let layer = &self.layers[0];
        let w4 = 4 * layer.out;
        let at = p.len();
        for &name in names {
            let row = name as usize * w4;
            p.extend_from_slice(&self.word_projections[row..row + w4]);
        }
        layer.weights.multiply_add(names.len(), rest, &mut p[at..]);
    }

    /// Appends layer `l`'s (> 0) projections of `m` rows of the previous layer's outputs.
    pub(crate) fn project(&self, l: usize, m: usize, inputs: &[f32], p: &mut Vec<f32>) {
        let layer = &self.layers[l];
        let at = p.len();
        for _ in 0..m {
            p.extend_from_slice(&layer.bias);
        }
        layer.weights.multiply_add(m, inputs, &mut p[at..]);
    }

    /// Node `i`'s output of layer `l` into `out` (zeroed): attention over its in-edges,
    /// the skip connection, BatchNorm and LeakyReLU. `projections(j)` is node `j`'s row of
    /// this layer's projections.
    pub(crate) fn node_output<'p>(
        &self,
        l: usize,
        i: usize,
        edges: &EdgeList,
        projections: impl Fn(usize) -> &'p [f32],
        scores: &mut Vec<f32>,
        out: &mut [f32],
    ) {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx512f") {
            // SAFETY: AVX-512F is present (checked above).
            unsafe { self.node_output_avx512(l, i, edges, projections, scores, out) };
            return;
        }
        self.node_output_body(l, i, edges, projections, scores, out);
    }

    /// [`Self::node_output`] compiled for AVX-512: the same operations in the same order
    /// (no fused multiply-adds), so the same bits, with the dot products' eight lanes in
    /// one register and the row sums sixteen wide (the portable build's SSE was a quarter
    /// of home preparation's time).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f")]
    fn node_output_avx512<'p>(
        &self,
        l: usize,
        i: usize,
        edges: &EdgeList,
        projections: impl Fn(usize) -> &'p [f32],
        scores: &mut Vec<f32>,
        out: &mut [f32],
    ) {
        self.node_output_body(l, i, edges, projections, scores, out);
    }

    /// The body of [`Self::node_output`], inlined into each build of it.
    #[inline(always)]
    pub(crate) fn node_output_body<'p>(
        &self,
        l: usize,
        i: usize,
        edges: &EdgeList,
        projections: impl Fn(usize) -> &'p [f32],
        scores: &mut Vec<f32>,
        out: &mut [f32],
    ) {
        let layer = &self.layers[l];
        let o = layer.out;
        let inv_sqrt = 1.0 / (o as f32).sqrt();
        let own = projections(i);
        let q = &own[..o];
        let incoming = edges.of(i);
        if !incoming.is_empty() {
            let q_edge = dot(q, &layer.edge);
            scores.clear();
            let mut max = f32::NEG_INFINITY;
            for &e in incoming {
                let j = edges.sources[e] as usize;
                let k = &projections(j)[o..2 * o];
                let s = (dot(q, k) + edges.edge_attr[e] * q_edge) * inv_sqrt;
                max = max.max(s);
                scores.push(s);
            }
            let mut total = 0f32;
            for s in scores.iter_mut() {
                *s = (*s - max).exp();
                total += *s;
            }
            let mut edge_weight = 0f32;
            for (&e, &s) in incoming.iter().zip(scores.iter()) {
                let alpha = s / total;
                let j = edges.sources[e] as usize;
                let v = &projections(j)[2 * o..3 * o];
                for (acc, vv) in out.iter_mut().zip(v) {
                    *acc += alpha * vv;
                }
                edge_weight += alpha * edges.edge_attr[e];
            }
            for (acc, we) in out.iter_mut().zip(&layer.edge) {
                *acc += edge_weight * we;
            }
        }
        let skip = &own[3 * o..4 * o];
        // Zipped slices, not indices: without bounds checks the loop vectorises.
        let slope = self.negative_slope;
        for (((out, skip), scale), shift) in
            out.iter_mut().zip(skip).zip(&layer.scale).zip(&layer.shift)
        {
            let y = (*out + skip) * scale + shift;
            *out = if y >= 0.0 { y } else { y * slope };
        }
    }

    /// The head's raw output for one graph from the sum of its last-layer node rows
    /// (mean | sum readout).
    pub(crate) fn head_of(&self, sum: &[f32], nodes: u32) -> f32 {
        let count = nodes.max(1) as f32;
        let last = sum.len();
        let pooled = sum.iter().map(|s| s / count).chain(sum.iter().copied());
        pooled
            .zip(&self.head[..2 * last])
            .map(|(a, b)| a * b)
            .sum::<f32>()
            + self.head_bias
    }
}

/// A graph's edges by target: `order[start[i]..start[i + 1]]` are node `i`'s in-edges, in
/// edge order (a counting sort), for the per-target softmax.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct InEdges {
    start: Vec<usize>,
    order: Vec<usize>,
}

impl InEdges {
    /// The grouping of edges with these targets over `n` nodes.
    pub(crate) fn new(n: usize, targets: &[u32]) -> Self {
        let mut start = vec![0usize; n + 1];
        for &t in targets {
            start[t as usize + 1] += 1;
        }
        for i in 0..n {
            start[i + 1] += start[i];
        }
        let mut fill = start.clone();
        let mut order = vec![0usize; targets.len()];
        for (e, &t) in targets.iter().enumerate() {
            order[fill[t as usize]] = e;
            fill[t as usize] += 1;
        }
        InEdges { start, order }
    }

    /// Node `i`'s in-edges.
    pub(crate) fn of(&self, i: usize) -> &[usize] {
        &self.order[self.start[i]..self.start[i + 1]]
    }
}

/// What a layer reads of a graph's edges.
pub(crate) struct EdgeList<'a> {
    pub(crate) sources: &'a [u32],
    pub(crate) edge_attr: &'a [f32],
    pub(crate) in_edges: &'a InEdges,
}

impl EdgeList<'_> {
    /// Node `i`'s in-edges.
    fn of(&self, i: usize) -> &[usize] {
        self.in_edges.of(i)
    }
}

#[cfg(test)]
mod tests {
    use super::dot;

    /// The interleaved dot product agrees with the plain sum on every length around the
    /// eight lanes (remainders included).
    #[test]
    fn dot_matches_the_plain_sum() {
        for len in 0..40 {
            let a: Vec<f32> = (0..len).map(|i| (i as f32 * 0.37).sin()).collect();
            let b: Vec<f32> = (0..len).map(|i| (i as f32 * 0.11).cos()).collect();
            let plain: f32 = a.iter().zip(&b).map(|(x, y)| x * y).sum();
            assert!(
                (dot(&a, &b) - plain).abs() <= 1e-5 * (1.0 + plain.abs()),
                "{len}"
            );
        }
    }
}
