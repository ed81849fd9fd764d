//! Node features of a scene graph (reference.md): name embedding, one-hot node kind, position,
//! attribute bits; edges with their distance attribute; and batches of graphs.
//!
//! The name embedding is kept as a row index into the vocabulary rather than copied into
//! every node, so that a model can project each vocabulary word once instead of once per node.
use crate::GnnError;
use foresight_schema::{NodeKind, SceneGraph};
use serde::{Deserialize, Serialize};
use std::collections::HashMap;

/// Number of node kinds in the one-hot encoding.
pub const NODE_KINDS: usize = NodeKind::ALL.len();

/// Normalisation of the numeric inputs and of the label, fitted on the training data.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Normaliser {
    /// Mean node position (grid units), per axis.
    pub position_mean: [f64; 2],
    /// Standard deviation of node positions, per axis (1 where there is no spread).
    pub position_std: [f64; 2],
    /// Mean label (cost units).
    pub label_mean: f64,
    /// Standard deviation of the labels (1 where there is no spread).
    pub label_std: f64,
}

impl Normaliser {
    /// The normaliser fitted on these graphs and labels.
    pub fn fit<'a>(graphs: impl Iterator<Item = (&'a SceneGraph, f64)>) -> Self {
        let (mut n, mut nl) = (0f64, 0f64);
        let (mut sum, mut sq) = ([0f64; 2], [0f64; 2]);
        let (mut lsum, mut lsq) = (0f64, 0f64);
        for (g, label) in graphs {
            for node in &g.nodes {
                for a in 0..2 {
                    sum[a] += node.position[a];
                    sq[a] += node.position[a] * node.position[a];
                }
                n += 1.0;
            }
            lsum += label;
            lsq += label * label;
            nl += 1.0;
        }
        let moments = |s: f64, q: f64, n: f64| {
            if n == 0.0 {
                return (0.0, 1.0);
            }
            let mean = s / n;
            let var = (q / n - mean * mean).max(0.0);
            let std = var.sqrt();
            (mean, if std > 1e-9 { std } else { 1.0 })
        };
        let (m0, s0) = moments(sum[0], sq[0], n);
        let (m1, s1) = moments(sum[1], sq[1], n);
        let (lm, ls) = moments(lsum, lsq, nl);
        Normaliser {
            position_mean: [m0, m1],
            position_std: [s0, s1],
            label_mean: lm,
            label_std: ls,
        }
    }

    /// A label in the network's output units.
    pub fn normalise_label(&self, label: f64) -> f32 {
        ((label - self.label_mean) / self.label_std) as f32
    }

    /// A network output in cost units.
    pub fn denormalise_label(&self, output: f32) -> f64 {
        output as f64 * self.label_std + self.label_mean
    }
}

/// Which inputs a node carries, in order: `[embedding | one-hot kind | x, y | attributes]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FeatureLayout {
    /// Width of the name embedding.
    pub embedding_dim: usize,
    /// Meaning of the attribute bits, in bit order (must equal the graphs').
    pub attribute_names: Vec<String>,
}

impl FeatureLayout {
    /// Width of the inputs after the embedding: one-hot kind, position, attributes.
    pub fn rest_dim(&self) -> usize {
        NODE_KINDS + 2 + self.attribute_names.len()
    }

    /// Width of a node's whole input vector.
    pub fn input_dim(&self) -> usize {
        self.embedding_dim + self.rest_dim()
    }
}

/// One graph's encoded inputs.
#[derive(Debug, Clone, PartialEq)]
pub struct EncodedGraph {
    /// Per node, the row of its name in the vocabulary.
    pub names: Vec<u32>,
    /// Per node, the `rest_dim` inputs after the embedding, row-major.
    pub rest: Vec<f32>,
    /// Edge sources (node indices).
    pub sources: Vec<u32>,
    /// Edge targets (node indices).
    pub targets: Vec<u32>,
    /// Edge attribute (1 − distance / 600), one per edge.
    pub edge_attr: Vec<f32>,
}

impl EncodedGraph {
    /// Number of nodes.
    pub fn nodes(&self) -> usize {
        self.names.len()
    }
}

/// Turns scene graphs into encoded inputs for one vocabulary, layout and normaliser.
#[derive(Debug, Clone)]
pub struct Encoder {
    layout: FeatureLayout,
    normaliser: Normaliser,
    rows: HashMap<String, u32>,
    table: String,
}

impl Encoder {
    /// An encoder over `vocabulary` (row order), named `table` in errors.
    pub fn new(
        layout: FeatureLayout,
        normaliser: Normaliser,
        vocabulary: &[String],
        table: impl Into<String>,
    ) -> Self {
        let rows = vocabulary
            .iter()
            .enumerate()
            .map(|(i, n)| (n.clone(), i as u32))
            .collect();
        Encoder {
            layout,
            normaliser,
            rows,
            table: table.into(),
        }
    }

    /// The layout it encodes to.
    pub fn layout(&self) -> &FeatureLayout {
        &self.layout
    }

    /// The normaliser it applies.
    pub fn normaliser(&self) -> &Normaliser {
        &self.normaliser
    }

    /// The encoded inputs of `graph`; errors on names outside the vocabulary, other attribute
    /// layouts and dangling edges.
    pub fn encode(&self, graph: &SceneGraph) -> Result<EncodedGraph, GnnError> {
        if graph.attribute_names != self.layout.attribute_names {
            return Err(GnnError::Mismatch(format!(
                "the graph's attributes are {:?}, the model's {:?} (a {} graph for a model of another domain?)",
                graph.attribute_names,
                self.layout.attribute_names,
                graph.domain.as_str()
            )));
        }
        let attributes = self.layout.attribute_names.len();
        let rest_dim = self.layout.rest_dim();
        let n = graph.nodes.len();
        let mut names = Vec::with_capacity(n);
        let mut rest = vec![0f32; n * rest_dim];
        let nm = &self.normaliser;
        for (i, node) in graph.nodes.iter().enumerate() {
            let row = self
                .rows
                .get(&node.name)
                .ok_or_else(|| GnnError::UnknownName {
                    name: node.name.clone(),
                    table: self.table.clone(),
                })?;
            names.push(*row);
            if attributes < 32 && node.attributes >> attributes != 0 {
                return Err(GnnError::Mismatch(format!(
                    "node {} ({}) has attribute bits {:#b} beyond the {attributes} the layout names",
                    i, node.entity_id, node.attributes
                )));
            }
            let r = &mut rest[i * rest_dim..(i + 1) * rest_dim];
            r[node.kind.one_hot_index()] = 1.0;
            for a in 0..2 {
                r[NODE_KINDS + a] =
                    ((node.position[a] - nm.position_mean[a]) / nm.position_std[a]) as f32;
            }
            for b in 0..attributes {
                r[NODE_KINDS + 2 + b] = ((node.attributes >> b) & 1) as f32;
            }
        }
        let mut sources = Vec::with_capacity(graph.edges.len());
        let mut targets = Vec::with_capacity(graph.edges.len());
        let mut edge_attr = Vec::with_capacity(graph.edges.len());
        for e in &graph.edges {
            if e.source as usize >= n || e.target as usize >= n {
                return Err(GnnError::Mismatch(format!(
                    "edge {} → {} points outside the {n} nodes",
                    e.source, e.target
                )));
            }
            sources.push(e.source);
            targets.push(e.target);
            edge_attr.push(e.distance as f32);
        }
        Ok(EncodedGraph {
            names,
            rest,
            sources,
            targets,
            edge_attr,
        })
    }
}

/// Several graphs stacked into one disjoint graph, the unit of a forward pass.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct GraphBatch {
    /// Number of graphs.
    pub graphs: usize,
    /// Per node, its vocabulary row.
    pub names: Vec<u32>,
    /// Per node, the inputs after the embedding (row-major, `rest_dim` wide).
    pub rest: Vec<f32>,
    /// Per node, the graph it belongs to.
    pub graph_of_node: Vec<u32>,
    /// Per graph, its number of nodes.
    pub node_counts: Vec<u32>,
    /// Edge sources (batch node indices).
    pub sources: Vec<u32>,
    /// Edge targets (batch node indices).
    pub targets: Vec<u32>,
    /// Edge attributes.
    pub edge_attr: Vec<f32>,
}

impl GraphBatch {
    /// The batch of `graphs`, in order.
    pub fn collate<'a>(graphs: impl IntoIterator<Item = &'a EncodedGraph>) -> Self {
        let mut b = GraphBatch::default();
        for g in graphs {
            let base = b.names.len() as u32;
            b.names.extend_from_slice(&g.names);
            b.rest.extend_from_slice(&g.rest);
            b.graph_of_node
                .extend(std::iter::repeat_n(b.graphs as u32, g.nodes()));
            b.node_counts.push(g.nodes() as u32);
            b.sources.extend(g.sources.iter().map(|s| s + base));
            b.targets.extend(g.targets.iter().map(|t| t + base));
            b.edge_attr.extend_from_slice(&g.edge_attr);
            b.graphs += 1;
        }
        b
    }

    /// Number of nodes.
    pub fn nodes(&self) -> usize {
        self.names.len()
    }

    /// The distinct vocabulary rows used, sorted, and each node's index into that list: lets
    /// a model project only the words present.
    pub fn local_vocabulary(&self) -> (Vec<u32>, Vec<u32>) {
        let mut used: Vec<u32> = self.names.clone();
        used.sort_unstable();
        used.dedup();
        let local = self
            .names
            .iter()
            .map(|n| used.binary_search(n).expect("present") as u32)
            .collect();
        (used, local)
    }
}
