//! The estimator network on tch: four TransformerConv layers (PyG semantics: one head, edge
//! attributes added to keys and values, a root/skip projection), each followed by BatchNorm
//! and LeakyReLU, then concat(mean pool, add pool) and a linear output.
//!
//! Variable names equal PyG's parameter names (`convs.0.lin_query.weight`, `norms.0.bias`,
//! `lin.weight`, ...), which are also the tensor names of `model.safetensors`. The first
//! layer projects each distinct vocabulary word of a batch once instead of once per node
//! (the name embedding is a fixed input): the same function, fewer multiplications.
use foresight_gnn::{Architecture, GraphBatch};
use tch::nn::{self, ModuleT};
use tch::{Device, Kind, Tensor};

/// A batch moved to tensors on a device.
pub struct TensorBatch {
    /// Embeddings of the batch's distinct words, `[words, embedding]`.
    pub words: Tensor,
    /// Per node, its row in `words`.
    pub word_of_node: Tensor,
    /// Inputs after the embedding, `[nodes, rest]`.
    pub rest: Tensor,
    /// Edge sources.
    pub sources: Tensor,
    /// Edge targets.
    pub targets: Tensor,
    /// Edge attributes, `[edges, 1]`.
    pub edge_attr: Tensor,
    /// Per node, its graph.
    pub graph_of_node: Tensor,
    /// Per graph, its node count (as floats, for the mean pool).
    pub node_counts: Tensor,
    /// Number of graphs.
    pub graphs: i64,
}

impl TensorBatch {
    /// Tensors of `batch`, the word embeddings taken from `vocabulary` (`[words, dim]`).
    pub fn new(batch: &GraphBatch, vocabulary: &Tensor, rest_dim: usize, device: Device) -> Self {
        let (used, local) = batch.local_vocabulary();
        let idx = |v: &[u32]| {
            Tensor::from_slice(&v.iter().map(|&x| x as i64).collect::<Vec<_>>()).to_device(device)
        };
        TensorBatch {
            words: vocabulary.index_select(0, &idx(&used)),
            word_of_node: idx(&local),
            rest: Tensor::from_slice(&batch.rest)
                .view([batch.nodes() as i64, rest_dim as i64])
                .to_device(device),
            sources: idx(&batch.sources),
            targets: idx(&batch.targets),
            edge_attr: Tensor::from_slice(&batch.edge_attr)
                .view([batch.edge_attr.len() as i64, 1])
                .to_device(device),
            graph_of_node: idx(&batch.graph_of_node),
            node_counts: Tensor::from_slice(
                &batch
                    .node_counts
                    .iter()
                    .map(|&c| c.max(1) as f32)
                    .collect::<Vec<_>>(),
            )
            .to_device(device),
            graphs: batch.graphs as i64,
        }
    }
}

/// One TransformerConv layer's parameters.
struct Conv {
    query: nn::Linear,
    key: nn::Linear,
    value: nn::Linear,
    skip: nn::Linear,
    edge: nn::Linear,
    out: i64,
}

/// The network.
pub struct Net {
    convs: Vec<Conv>,
    norms: Vec<nn::BatchNorm>,
    head: nn::Linear,
    embedding_dim: i64,
    negative_slope: f64,
}

impl Net {
    /// A freshly initialised network in `vs` (PyTorch's default initialisations).
    pub fn new(vs: &nn::Path, arch: &Architecture, embedding_dim: usize) -> Self {
        let mut convs = Vec::new();
        let mut norms = Vec::new();
        for l in 0..arch.hidden.len() {
            let (i, o) = arch.layer_dims(l);
            let (i, o) = (i as i64, o as i64);
            let p = vs / "convs" / l;
            let lin = |name: &str| nn::linear(&p / name, i, o, Default::default());
            convs.push(Conv {
                query: lin("lin_query"),
                key: lin("lin_key"),
                value: lin("lin_value"),
                skip: lin("lin_skip"),
                edge: nn::linear(
                    &p / "lin_edge",
                    arch.edge_dim as i64,
                    o,
                    nn::LinearConfig {
                        bias: false,
                        ..Default::default()
                    },
                ),
                out: o,
            });
            norms.push(nn::batch_norm1d(
                vs / "norms" / l,
                o,
                nn::BatchNormConfig {
                    eps: arch.batch_norm_eps,
                    ws_init: nn::Init::Const(1.0),
                    ..Default::default()
                },
            ));
        }
        let last = *arch.hidden.last().expect("non-empty hidden") as i64;
        Net {
            convs,
            norms,
            head: nn::linear(vs / "lin", 2 * last, 1, Default::default()),
            embedding_dim: embedding_dim as i64,
            negative_slope: arch.negative_slope,
        }
    }

    /// The normalised prediction of each graph of the batch, `[graphs]`.
    pub fn forward(&self, b: &TensorBatch, train: bool) -> Tensor {
        let nodes = b.rest.size()[0];
        let mut x = Tensor::new();
        for (l, (conv, norm)) in self.convs.iter().zip(&self.norms).enumerate() {
            let o = conv.out;
            let weight = Tensor::cat(
                &[&conv.query.ws, &conv.key.ws, &conv.value.ws, &conv.skip.ws],
                0,
            );
            let bias = Tensor::cat(
                &[
                    conv.query.bs.as_ref().expect("bias"),
                    conv.key.bs.as_ref().expect("bias"),
                    conv.value.bs.as_ref().expect("bias"),
                    conv.skip.bs.as_ref().expect("bias"),
                ],
                0,
            );
            let p = if l == 0 {
                let e = self.embedding_dim;
                let rest_dim = weight.size()[1] - e;
                let words = b.words.matmul(&weight.narrow(1, 0, e).tr());
                words.index_select(0, &b.word_of_node)
                    + b.rest.linear(&weight.narrow(1, e, rest_dim), Some(&bias))
            } else {
                x.linear(&weight, Some(&bias))
            };
            let q = p.narrow(1, 0, o);
            let k = p.narrow(1, o, o);
            let v = p.narrow(1, 2 * o, o);
            let skip = p.narrow(1, 3 * o, o);
            let e = b.edge_attr.matmul(&conv.edge.ws.tr());
            let keys = k.index_select(0, &b.sources) + &e;
            let scores =
                (q.index_select(0, &b.targets) * &keys).sum_dim_intlist(-1, false, Kind::Float)
                    / (o as f64).sqrt();
            // Softmax over each target's incoming edges; the max is a constant for the
            // gradient (softmax is shift-invariant), so it is taken without one.
            let max = Tensor::full([nodes], f64::NEG_INFINITY, (Kind::Float, p.device()))
                .internal_scatter_reduce(0, &b.targets, &scores.detach(), "amax", true);
            let ex = (scores - max.index_select(0, &b.targets)).exp();
            let total =
                Tensor::zeros([nodes], (Kind::Float, p.device())).index_add(0, &b.targets, &ex);
            let alpha = ex / total.index_select(0, &b.targets);
            let messages = (v.index_select(0, &b.sources) + e) * alpha.unsqueeze(-1);
            let aggregated = Tensor::zeros([nodes, o], (Kind::Float, p.device()))
                .index_add(0, &b.targets, &messages);
            let y = norm.forward_t(&(aggregated + skip), train);
            // LeakyReLU with slope < 1 is max(y, slope·y).
            x = y.maximum(&(&y * self.negative_slope));
        }
        let width = x.size()[1];
        let sums = Tensor::zeros([b.graphs, width], (Kind::Float, x.device())).index_add(
            0,
            &b.graph_of_node,
            &x,
        );
        let means = &sums / b.node_counts.unsqueeze(-1);
        Tensor::cat(&[means, sums], 1)
            .apply(&self.head)
            .squeeze_dim(-1)
    }
}
