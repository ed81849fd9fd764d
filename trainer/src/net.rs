//! The estimator network on tch: four TransformerConv layers (PyG semantics: one head, edge
//! attributes added to keys and values, a root/skip projection), each followed by BatchNorm
//! and LeakyReLU, then concat(mean pool, add pool) and a linear output.
//!
//! Variable names follow PyG's parameter names (`norms.0.bias`, `lin.weight`, ...), except
//! that each layer's four projections are one fused variable (`convs.{l}.lin_qkvs.*`), which
//! `model.safetensors` stores as PyG's `lin_query`, `lin_key`, `lin_value`, `lin_skip`. The first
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
    /// Edge attributes next to a column of ones, `[edges, 2]`.
    pub edge_attr_one: Tensor,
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
        let edge_attr = Tensor::from_slice(&batch.edge_attr)
            .view([batch.edge_attr.len() as i64, 1])
            .to_device(device);
        let edge_attr_one = Tensor::cat(&[&edge_attr, &edge_attr.ones_like()], 1);
        TensorBatch {
            edge_attr_one,
            words: vocabulary.index_select(0, &idx(&used)),
            word_of_node: idx(&local),
            rest: Tensor::from_slice(&batch.rest)
                .view([batch.nodes() as i64, rest_dim as i64])
                .to_device(device),
            sources: idx(&batch.sources),
            targets: idx(&batch.targets),
            edge_attr,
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

/// One TransformerConv layer's parameters. The query, key, value and skip projections are
/// one `[4·out, in]` matrix and one `[4·out]` bias (rows in that order): one matrix product
/// and two optimiser tensors instead of four of each; [`crate::weights`] splits them into
/// PyG's four `lin_*` tensors on export.
struct Conv {
    weight: Tensor,
    bias: Tensor,
    edge: Tensor,
    out: i64,
}

/// The network.
pub struct Net {
    convs: Vec<Conv>,
    norms: Vec<nn::BatchNorm>,
    head: nn::Linear,
    embedding_dim: i64,
    slope: Tensor,
}

/// Variable name of a layer's fused query/key/value/skip weight (`convs.{l}.` prefix).
pub const FUSED_WEIGHT: &str = "lin_qkvs.weight";
/// Variable name of a layer's fused bias.
pub const FUSED_BIAS: &str = "lin_qkvs.bias";
/// PyG's names of the four blocks of the fused projection, in row order.
pub const FUSED_BLOCKS: [&str; 4] = ["lin_query", "lin_key", "lin_value", "lin_skip"];

impl Net {
    /// A freshly initialised network in `vs` (PyTorch's default initialisations).
    pub fn new(vs: &nn::Path, arch: &Architecture, embedding_dim: usize) -> Self {
        let mut convs = Vec::new();
        let mut norms = Vec::new();
        for l in 0..arch.hidden.len() {
            let (i, o) = arch.layer_dims(l);
            let (i, o) = (i as i64, o as i64);
            let p = vs / "convs" / l;
            // PyTorch's Linear initialisation, U(±1/√in) for weights and biases.
            let bound = 1.0 / (i as f64).sqrt();
            let uniform = nn::Init::Uniform {
                lo: -bound,
                up: bound,
            };
            let edge_bound = 1.0 / (arch.edge_dim as f64).sqrt();
            convs.push(Conv {
                weight: (&p / "lin_qkvs").var("weight", &[4 * o, i], uniform),
                bias: (&p / "lin_qkvs").var("bias", &[4 * o], uniform),
                edge: (&p / "lin_edge").var(
                    "weight",
                    &[o, arch.edge_dim as i64],
                    nn::Init::Uniform {
                        lo: -edge_bound,
                        up: edge_bound,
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
            slope: Tensor::from_slice(&[arch.negative_slope as f32]).to(vs.device()),
        }
    }

    /// The normalised prediction of each graph of the batch, `[graphs]`.
    pub fn forward(&self, b: &TensorBatch, train: bool) -> Tensor {
        let nodes = b.rest.size()[0];
        let mut x = Tensor::new();
        for (l, (conv, norm)) in self.convs.iter().zip(&self.norms).enumerate() {
            let o = conv.out;
            let (weight, bias) = (&conv.weight, &conv.bias);
            let p = if l == 0 {
                let e = self.embedding_dim;
                let rest_dim = weight.size()[1] - e;
                let words = b.words.matmul(&weight.narrow(1, 0, e).tr());
                words.index_select(0, &b.word_of_node)
                    + b.rest.linear(&weight.narrow(1, e, rest_dim), Some(bias))
            } else {
                x.linear(weight, Some(bias))
            };
            let q = p.narrow(1, 0, o);
            let skip = p.narrow(1, 3 * o, o);
            // Keys and values of every edge's source in one gather. The edge term W_e·a of
            // keys and values is applied through sums instead of an [edges, out] tensor:
            // q·(k + W_e a) = q·k + a (q·W_e), and Σ α (v + W_e a) = Σ α v + (Σ α a) W_e.
            let kv = p.narrow(1, o, 2 * o).index_select(0, &b.sources);
            let q_t = q.index_select(0, &b.targets);
            let attr = b.edge_attr.squeeze_dim(-1);
            let q_edge = q
                .matmul(&conv.edge)
                .squeeze_dim(-1)
                .index_select(0, &b.targets);
            let scores = ((&q_t * kv.narrow(1, 0, o)).sum_dim_intlist(-1, false, Kind::Float)
                + &attr * q_edge)
                / (o as f64).sqrt();
            // Softmax over each target's incoming edges; the max is a constant for the
            // gradient (softmax is shift-invariant), so it is taken without one.
            let max = Tensor::full([nodes], f64::NEG_INFINITY, (Kind::Float, p.device()))
                .internal_scatter_reduce(0, &b.targets, &scores.detach(), "amax", true);
            let ex = (scores - max.index_select(0, &b.targets)).exp();
            // One scatter gives each target Σ e·v, Σ e·a and Σ e (e = the edge's exp score);
            // dividing by Σ e afterwards is the softmax (targets without edges get 0).
            let weighted = Tensor::cat(&[kv.narrow(1, o, o), b.edge_attr_one.shallow_clone()], 1)
                * ex.unsqueeze(-1);
            let sums = Tensor::zeros([nodes, o + 2], (Kind::Float, p.device()))
                .index_add(0, &b.targets, &weighted);
            let total = sums.narrow(1, o + 1, 1).clamp_min(f32::MIN_POSITIVE as f64);
            let mean = sums.narrow(1, 0, o + 1) / total;
            let aggregated = mean.narrow(1, 0, o) + mean.narrow(1, o, 1).matmul(&conv.edge.tr());
            // LeakyReLU as PReLU with a fixed slope: one op with a cheap backward.
            x = norm
                .forward_t(&(aggregated + skip), train)
                .prelu(&self.slope);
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
