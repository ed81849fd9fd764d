//! Native inference: the trained network evaluated in plain Rust (no libtorch), batched over
//! many graphs at once.
//!
//! At load time the first layer's four projections of every vocabulary word are computed
//! once (a name embedding is a fixed input), BatchNorm is reduced to a per-channel scale and
//! shift, and each layer's query/key/value/skip weights are fused into one matrix, so a
//! forward pass is one matrix product per layer plus the per-edge attention.
use crate::features::{EncodedGraph, Encoder, GraphBatch};
use crate::packed::{general_multiply_add, PackedMatrix};
use crate::spec::{ModelSpec, VOCABULARY_TENSOR, WEIGHTS_FILE};
use crate::vocab::f32_values;
use crate::GnnError;
use foresight_schema::SceneGraph;
use safetensors::tensor::{Dtype, SafeTensors};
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

    /// Names left after every expected tensor was taken.
    pub fn leftover(&self) -> Vec<String> {
        let mut v: Vec<String> = self.tensors.keys().cloned().collect();
        v.sort();
        v
    }
}

/// The dot product in eight interleaved partial sums (a sum in strict order cannot be
/// vectorised; the attention's scores were a sixth of inference time that way).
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
        let n = batch.nodes();
        // Edges grouped by target (counting sort), for the per-target softmax.
        let mut start = vec![0usize; n + 1];
        for &t in &batch.targets {
            start[t as usize + 1] += 1;
        }
        for i in 0..n {
            start[i + 1] += start[i];
        }
        let mut fill = start.clone();
        let mut order = vec![0usize; batch.targets.len()];
        for (e, &t) in batch.targets.iter().enumerate() {
            order[fill[t as usize]] = e;
            fill[t as usize] += 1;
        }
        let mut x: Vec<f32> = Vec::new();
        let mut scores: Vec<f32> = Vec::new();
        for (l, layer) in self.layers.iter().enumerate() {
            let o = layer.out;
            let w4 = 4 * o;
            // Each row starts as its word's projections (layer 0) or the biases, written once
            // (not zeroed first: a house's first layer is 700 KB).
            let mut p: Vec<f32> = Vec::with_capacity(n * w4);
            if l == 0 {
                for &name in &batch.names {
                    let row = name as usize * w4;
                    p.extend_from_slice(&self.word_projections[row..row + w4]);
                }
                layer.weights.multiply_add(n, &batch.rest, &mut p);
            } else {
                for _ in 0..n {
                    p.extend_from_slice(&layer.bias);
                }
                layer.weights.multiply_add(n, &x, &mut p);
            }
            let inv_sqrt = 1.0 / (o as f32).sqrt();
            let mut next = vec![0f32; n * o];
            for i in 0..n {
                let q = &p[i * w4..i * w4 + o];
                let edges = &order[start[i]..start[i + 1]];
                let out = &mut next[i * o..(i + 1) * o];
                if !edges.is_empty() {
                    let q_edge = dot(q, &layer.edge);
                    scores.clear();
                    let mut max = f32::NEG_INFINITY;
                    for &e in edges {
                        let j = batch.sources[e] as usize;
                        let k = &p[j * w4 + o..j * w4 + 2 * o];
                        let s = (dot(q, k) + batch.edge_attr[e] * q_edge) * inv_sqrt;
                        max = max.max(s);
                        scores.push(s);
                    }
                    let mut total = 0f32;
                    for s in scores.iter_mut() {
                        *s = (*s - max).exp();
                        total += *s;
                    }
                    let mut edge_weight = 0f32;
                    for (&e, &s) in edges.iter().zip(&scores) {
                        let alpha = s / total;
                        let j = batch.sources[e] as usize;
                        let v = &p[j * w4 + 2 * o..j * w4 + 3 * o];
                        for (acc, vv) in out.iter_mut().zip(v) {
                            *acc += alpha * vv;
                        }
                        edge_weight += alpha * batch.edge_attr[e];
                    }
                    for (acc, we) in out.iter_mut().zip(&layer.edge) {
                        *acc += edge_weight * we;
                    }
                }
                let skip = &p[i * w4 + 3 * o..(i + 1) * w4];
                // Zipped slices, not indices: without bounds checks the loop vectorises.
                let slope = self.negative_slope;
                for (((out, skip), scale), shift) in
                    out.iter_mut().zip(skip).zip(&layer.scale).zip(&layer.shift)
                {
                    let y = (*out + skip) * scale + shift;
                    *out = if y >= 0.0 { y } else { y * slope };
                }
            }
            x = next;
        }
        let last = self.layers.last().map_or(0, |l| l.out);
        let mut pooled = vec![0f32; batch.graphs * 2 * last];
        for (i, &g) in batch.graph_of_node.iter().enumerate() {
            let row = &mut pooled[g as usize * 2 * last..(g as usize + 1) * 2 * last];
            for c in 0..last {
                row[last + c] += x[i * last + c];
            }
        }
        (0..batch.graphs)
            .map(|g| {
                let row = &mut pooled[g * 2 * last..(g + 1) * 2 * last];
                let count = batch.node_counts[g].max(1) as f32;
                for c in 0..last {
                    row[c] = row[last + c] / count;
                }
                row.iter().zip(&self.head).map(|(a, b)| a * b).sum::<f32>() + self.head_bias
            })
            .collect()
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
