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

#[cfg(test)]
mod tests {
    use super::*;
    use foresight_schema::{Domain, Edge, Node};
    use proptest::prelude::*;

    fn graph(names: &[&str], edges: &[(u32, u32)]) -> SceneGraph {
        SceneGraph {
            schema_version: foresight_schema::SCHEMA_VERSION,
            domain: Domain::Restaurant,
            attribute_names: vec!["pickable".into(), "dirty".into()],
            nodes: names
                .iter()
                .enumerate()
                .map(|(i, n)| Node {
                    kind: NodeKind::ALL[i % 5],
                    entity_id: format!("e{i}"),
                    name: n.to_string(),
                    position: [10.0 * i as f64, 5.0],
                    attributes: (i % 4) as u32,
                })
                .collect(),
            edges: edges
                .iter()
                .map(|&(s, t)| Edge {
                    source: s,
                    target: t,
                    distance: 0.5,
                })
                .collect(),
        }
    }

    fn encoder() -> Encoder {
        let layout = FeatureLayout {
            embedding_dim: 3,
            attribute_names: vec!["pickable".into(), "dirty".into()],
        };
        let norm = Normaliser {
            position_mean: [10.0, 5.0],
            position_std: [10.0, 1.0],
            label_mean: 100.0,
            label_std: 50.0,
        };
        let vocab: Vec<String> = ["cup", "mug", "robot"]
            .iter()
            .map(|s| s.to_string())
            .collect();
        Encoder::new(layout, norm, &vocab, "test")
    }

    #[test]
    fn nodes_encode_kind_position_and_bits() {
        let e = encoder()
            .encode(&graph(&["mug", "cup", "robot", "cup"], &[(0, 1), (1, 0)]))
            .unwrap();
        assert_eq!(e.names, vec![1, 0, 2, 0]);
        let r = encoder().layout().rest_dim();
        assert_eq!(r, 5 + 2 + 2);
        // Node 3: kind 3 (object), x = (30 − 10) / 10, y = 0, attribute bits 0b11.
        assert_eq!(&e.rest[3 * r..4 * r], &[0., 0., 0., 1., 0., 2., 0., 1., 1.]);
        assert_eq!(
            (e.sources.clone(), e.targets.clone()),
            (vec![0, 1], vec![1, 0])
        );
        let n = encoder().normaliser().clone();
        assert_eq!(n.denormalise_label(n.normalise_label(175.0)), 175.0);
    }

    #[test]
    fn bad_graphs_are_refused() {
        let err = encoder()
            .encode(&graph(&["mug", "teapot"], &[]))
            .unwrap_err();
        assert!(err.to_string().contains("teapot"), "{err}");
        let err = encoder().encode(&graph(&["mug"], &[(0, 3)])).unwrap_err();
        assert!(err.to_string().contains("outside"), "{err}");
        let mut g = graph(&["mug"], &[]);
        g.nodes[0].attributes = 0b100;
        assert!(encoder().encode(&g).is_err());
        g.attribute_names.pop();
        assert!(encoder()
            .encode(&g)
            .unwrap_err()
            .to_string()
            .contains("attributes"));
    }

    #[test]
    fn the_normaliser_fits_means_and_spreads() {
        let g = graph(&["mug", "cup", "robot"], &[]);
        let n = Normaliser::fit([(&g, 10.0), (&g, 30.0)].into_iter());
        assert_eq!(n.label_mean, 20.0);
        assert_eq!(n.label_std, 10.0);
        assert_eq!(n.position_mean, [10.0, 5.0]);
        assert_eq!(n.position_std[1], 1.0, "no spread in y: 1, not 0");
    }

    proptest! {
        #[test]
        fn collation_offsets_nodes_and_keeps_every_edge(
            sizes in proptest::collection::vec((1usize..12, 0usize..20), 1..8),
            seed in any::<u64>(),
        ) {
            let names = ["cup", "mug", "robot"];
            let graphs: Vec<EncodedGraph> = sizes.iter().enumerate().map(|(gi, &(n, m))| {
                let nodes: Vec<&str> = (0..n).map(|i| names[(i + gi + seed as usize) % 3]).collect();
                let edges: Vec<(u32, u32)> = (0..m)
                    .map(|k| (((k * 7 + gi) % n) as u32, ((k * 3 + 1) % n) as u32))
                    .collect();
                encoder().encode(&graph(&nodes, &edges)).unwrap()
            }).collect();
            let b = GraphBatch::collate(&graphs);
            prop_assert_eq!(b.graphs, graphs.len());
            prop_assert_eq!(b.nodes(), graphs.iter().map(|g| g.nodes()).sum::<usize>());
            prop_assert_eq!(b.sources.len(), graphs.iter().map(|g| g.sources.len()).sum::<usize>());
            let mut base = 0u32;
            let mut e = 0usize;
            for (gi, g) in graphs.iter().enumerate() {
                prop_assert_eq!(b.node_counts[gi] as usize, g.nodes());
                for k in 0..g.sources.len() {
                    prop_assert_eq!(b.sources[e], g.sources[k] + base);
                    prop_assert_eq!(b.targets[e], g.targets[k] + base);
                    prop_assert_eq!(b.graph_of_node[b.sources[e] as usize] as usize, gi);
                    e += 1;
                }
                base += g.nodes() as u32;
            }
            let (used, local) = b.local_vocabulary();
            prop_assert!(used.windows(2).all(|w| w[0] < w[1]));
            for (i, &l) in local.iter().enumerate() {
                prop_assert_eq!(used[l as usize], b.names[i]);
            }
        }
    }
}
