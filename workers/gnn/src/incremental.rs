//! Forward passes that reuse a kept pass of a similar graph: preparation's annealing scores
//! thousands of states that each differ from the last in one object's place and the robot's,
//! and a layer's output row depends only on the rows of the layer before at the node and
//! its in-neighbours. So a change reaches, after layer `l`, only nodes within `l + 1` edges
//! of it; every other row is the kept pass's.
//!
//! Each recomputed row goes through the same code as the full pass, and the readout sums
//! every node's row in node order as the full pass does, so the output equals
//! [`Estimator::forward`]'s on the same graph (to the bit where the products take the
//! AVX-512 path, whose sums do not depend on which rows are multiplied together).
use crate::features::EncodedGraph;
use crate::native::{EdgeList, Estimator, InEdges};
use std::sync::atomic::{AtomicU64, Ordering};

/// Distinct numbers for kept passes, so that a change is only ever applied to the pass it
/// was computed against.
static NEXT_PASS: AtomicU64 = AtomicU64::new(0);

/// Every layer's projections and outputs of one graph's forward pass.
#[derive(Debug, Clone)]
pub struct KeptPass {
    /// (this pass's number, changes applied so far): what a change was computed against.
    version: (u64, u64),
    graph: EncodedGraph,
    in_edges: InEdges,
    /// Per layer, `nodes × 4·out` (query | key | value | skip).
    projections: Vec<Vec<f32>>,
    /// Per layer, `nodes × out`.
    outputs: Vec<Vec<f32>>,
    output: f32,
}

impl KeptPass {
    /// The network's raw output for the kept graph.
    pub fn output(&self) -> f32 {
        self.output
    }

    /// The graph it is the pass of.
    pub fn graph(&self) -> &EncodedGraph {
        &self.graph
    }

    /// Turns this into the pass of `change`'s graph. Panics when `change` was computed
    /// against another pass or an earlier state of this one (its rows would be wrong here).
    pub fn apply(&mut self, change: PassChange) {
        assert_eq!(
            change.base, self.version,
            "a pass change applied to a pass it was not computed against"
        );
        self.version.1 += 1;
        for (l, rows) in change.layers.into_iter().enumerate() {
            let (w4, o) = (self.row_width(l), rows.width);
            for (k, &i) in rows.projected.iter().enumerate() {
                let i = i as usize;
                self.projections[l][i * w4..(i + 1) * w4]
                    .copy_from_slice(&rows.projections[k * w4..(k + 1) * w4]);
            }
            for (k, &i) in rows.updated.iter().enumerate() {
                let i = i as usize;
                self.outputs[l][i * o..(i + 1) * o]
                    .copy_from_slice(&rows.outputs[k * o..(k + 1) * o]);
            }
        }
        self.graph = change.graph;
        self.in_edges = change.in_edges;
        self.output = change.output;
    }

    fn row_width(&self, l: usize) -> usize {
        let n = self.graph.nodes().max(1);
        self.projections[l].len() / n
    }
}

/// The rows of one layer that a graph changes against a kept pass.
#[derive(Debug, Clone)]
struct ChangedRows {
    /// Output width of the layer.
    width: usize,
    /// Nodes whose projections were recomputed, ascending.
    projected: Vec<u32>,
    projections: Vec<f32>,
    /// Nodes whose outputs were recomputed, ascending.
    updated: Vec<u32>,
    outputs: Vec<f32>,
}

/// A graph's forward pass as the rows that differ from a kept pass's.
#[derive(Debug, Clone)]
pub struct PassChange {
    /// The version of the kept pass it was computed against.
    base: (u64, u64),
    graph: EncodedGraph,
    in_edges: InEdges,
    layers: Vec<ChangedRows>,
    output: f32,
}

impl PassChange {
    /// The network's raw output for the changed graph.
    pub fn output(&self) -> f32 {
        self.output
    }

    /// Node rows recomputed, over all layers (projections and outputs counted once per
    /// node and layer): what the change cost, against `layers × nodes` for a full pass.
    pub fn rows_recomputed(&self) -> usize {
        self.layers.iter().map(|r| r.updated.len()).sum()
    }
}

/// Where a node's row of a layer is: the kept pass's, or row `k` of the change.
const KEPT: u32 = u32::MAX;

impl Estimator {
    /// The forward pass of one graph with every layer's rows kept.
    pub fn keep_pass(&self, graph: EncodedGraph) -> KeptPass {
        let in_edges = InEdges::new(graph.nodes(), &graph.targets);
        let edges = EdgeList {
            sources: &graph.sources,
            edge_attr: &graph.edge_attr,
            in_edges: &in_edges,
        };
        let (mut projections, mut outputs) = (Vec::new(), Vec::new());
        let x = self.layers_through(&graph.names, &graph.rest, &edges, |_, p, x| {
            projections.push(p.to_vec());
            outputs.push(x.to_vec());
        });
        let output = self.readout(graph.nodes(), |i| {
            let w = self.last_width();
            &x[i * w..(i + 1) * w]
        });
        KeptPass {
            version: (NEXT_PASS.fetch_add(1, Ordering::Relaxed), 0),
            graph,
            in_edges,
            projections,
            outputs,
            output,
        }
    }

    /// The pass of `graph` recomputing only the rows its differences from `kept`'s graph
    /// reach; `None` when the two have different node counts (then nothing is shared).
    pub fn pass_change(&self, kept: &KeptPass, graph: EncodedGraph) -> Option<PassChange> {
        let n = graph.nodes();
        let old = &kept.graph;
        if n != old.nodes() || kept.projections.len() != self.layer_count() {
            return None;
        }
        let in_edges = InEdges::new(n, &graph.targets);
        let rest_dim = graph.rest.len() / n.max(1);
        // Layer 0's projections change where a node's inputs do; its outputs also where
        // the node's in-edges (sources, attributes, order) do.
        let mut dirty: Vec<bool> = (0..n)
            .map(|i| {
                graph.names[i] != old.names[i]
                    || graph.rest[i * rest_dim..(i + 1) * rest_dim]
                        != old.rest[i * rest_dim..(i + 1) * rest_dim]
            })
            .collect();
        let rewired: Vec<bool> = (0..n)
            .map(|i| {
                let (new, was) = (in_edges.of(i), kept.in_edges.of(i));
                new.len() != was.len()
                    || new.iter().zip(was).any(|(&e, &f)| {
                        graph.sources[e] != old.sources[f]
                            || graph.edge_attr[e].to_bits() != old.edge_attr[f].to_bits()
                    })
            })
            .collect();
        let edges = EdgeList {
            sources: &graph.sources,
            edge_attr: &graph.edge_attr,
            in_edges: &in_edges,
        };
        let mut layers: Vec<ChangedRows> = Vec::with_capacity(self.layer_count());
        let mut scores = Vec::new();
        // Per node, where its row of the previous layer's outputs is.
        let mut previous_slot = vec![KEPT; n];
        for l in 0..self.layer_count() {
            let (w4, o) = self.layer_widths(l);
            let projected: Vec<u32> = (0..n as u32).filter(|&i| dirty[i as usize]).collect();
            let mut projections = Vec::with_capacity(projected.len() * w4);
            if l == 0 {
                let names: Vec<u32> = projected.iter().map(|&i| graph.names[i as usize]).collect();
                let mut rest = Vec::with_capacity(projected.len() * rest_dim);
                for &i in &projected {
                    let i = i as usize;
                    rest.extend_from_slice(&graph.rest[i * rest_dim..(i + 1) * rest_dim]);
                }
                self.project_first(&names, &rest, &mut projections);
            } else {
                let (before, prev) = (&kept.outputs[l - 1], &layers[l - 1]);
                let width = prev.width;
                let mut inputs = Vec::with_capacity(projected.len() * width);
                for &i in &projected {
                    let i = i as usize;
                    inputs.extend_from_slice(match previous_slot[i] {
                        KEPT => &before[i * width..(i + 1) * width],
                        k => &prev.outputs[k as usize * width..(k as usize + 1) * width],
                    });
                }
                self.project(l, projected.len(), &inputs, &mut projections);
            }
            let mut slot = vec![KEPT; n];
            for (k, &i) in projected.iter().enumerate() {
                slot[i as usize] = k as u32;
            }
            // Outputs change at changed projections, rewired nodes and the targets of edges
            // from changed projections.
            let mut reached = dirty.clone();
            for (e, &t) in graph.targets.iter().enumerate() {
                if dirty[graph.sources[e] as usize] {
                    reached[t as usize] = true;
                }
            }
            for (r, &w) in reached.iter_mut().zip(&rewired) {
                *r |= w;
            }
            let updated: Vec<u32> = (0..n as u32).filter(|&i| reached[i as usize]).collect();
            let mut outputs = vec![0f32; updated.len() * o];
            let kept_rows = &kept.projections[l];
            let row = |j: usize| match slot[j] {
                KEPT => &kept_rows[j * w4..(j + 1) * w4],
                k => &projections[k as usize * w4..(k as usize + 1) * w4],
            };
            for (&i, out) in updated.iter().zip(outputs.chunks_exact_mut(o)) {
                self.node_output(l, i as usize, &edges, row, &mut scores, out);
            }
            previous_slot.iter_mut().for_each(|s| *s = KEPT);
            for (k, &i) in updated.iter().enumerate() {
                previous_slot[i as usize] = k as u32;
            }
            dirty = reached;
            layers.push(ChangedRows {
                width: o,
                projected,
                projections,
                updated,
                outputs,
            });
        }
        let (last_kept, last) = (
            kept.outputs.last().expect("a layer"),
            layers.last().expect("a layer"),
        );
        let w = last.width;
        let output = self.readout(n, |i| match previous_slot[i] {
            KEPT => &last_kept[i * w..(i + 1) * w],
            k => &last.outputs[k as usize * w..(k as usize + 1) * w],
        });
        Some(PassChange {
            base: kept.version,
            graph,
            in_edges,
            layers,
            output,
        })
    }

    /// The head's output for one graph of `n` nodes whose last-layer rows `row(i)` gives,
    /// summed in node order as [`Estimator::forward`] sums them.
    fn readout<'r>(&self, n: usize, row: impl Fn(usize) -> &'r [f32]) -> f32 {
        let mut sum = vec![0f32; self.last_width()];
        for i in 0..n {
            for (acc, v) in sum.iter_mut().zip(row(i)) {
                *acc += v;
            }
        }
        self.head_of(&sum, n as u32)
    }
}

#[cfg(test)]
mod tests {
    use crate::features::{EncodedGraph, FeatureLayout, GraphBatch};
    use crate::native::Estimator;
    use foresight_schema::{Domain, Environment, Location, ObjectLocation, State};
    use foresight_world::scene_graph::{scene_graph, vocabulary, HOME_ATTRIBUTES};
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// A home model of the reference widths with random weights (a small embedding).
    fn random_model(seed: u64) -> Estimator {
        let layout = FeatureLayout {
            embedding_dim: 24,
            attribute_names: HOME_ATTRIBUTES.iter().map(|s| s.to_string()).collect(),
        };
        Estimator::random(
            Domain::Home,
            layout,
            vocabulary(),
            vec![256, 128, 32, 8],
            seed,
        )
    }

    fn encoded(model: &Estimator, env: &Environment, s: &State) -> EncodedGraph {
        model.encoder().encode(&scene_graph(env, s)).unwrap()
    }

    /// A random annealing-like step: one object to another container with the robot there,
    /// now and then the robot picking an object up or walking off alone.
    fn step(env: &Environment, s: &State, rng: &mut ChaCha8Rng) -> State {
        let mut n = s.clone();
        let movable: Vec<usize> = (0..env.objects.len())
            .filter(|&o| !env.objects[o].allowed_containers.is_empty())
            .collect();
        let o = movable[rng.random_range(0..movable.len())];
        match rng.random_range(0..10) {
            0 if n.holding.is_none() => {
                n.objects[o].location = ObjectLocation::Held;
                n.holding = Some(o);
            }
            1 => n.robot = Location::Container(rng.random_range(0..env.containers.len())),
            _ => {
                let allowed = &env.objects[o].allowed_containers;
                let c = allowed[rng.random_range(0..allowed.len())];
                n.objects[o].location = ObjectLocation::In(c);
                if n.holding == Some(o) {
                    n.holding = None;
                }
                n.robot = Location::Container(c);
            }
        }
        n
    }

    fn same(a: f32, b: f32) -> bool {
        // The AVX-512 products sum each element in one order whatever rows are multiplied
        // together; the portable fallback (matrixmultiply) does not promise that.
        if std::arch::is_x86_feature_detected!("avx512f") {
            a.to_bits() == b.to_bits()
        } else {
            (a - b).abs() <= 1e-5 * (1.0 + a.abs())
        }
    }

    /// Along a random chain of accepted and rejected one-object moves in a generated home,
    /// every changed pass gives the full pass's output, applied changes leave the kept pass
    /// equal to a fresh one, and the changes recompute well under half of the rows.
    #[test]
    fn changed_passes_equal_full_passes_along_an_annealing_chain() {
        let model = random_model(3);
        for seed in [1, 2] {
            let env = foresight_world::home::generate(
                seed,
                foresight_world::home::HomeSettings { rooms: Some(6) },
            )
            .unwrap();
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let mut current = foresight_world::states::random_state(&env, seed).unwrap();
            let mut kept = model.keep_pass(encoded(&model, &env, &current));
            let full = |g: &EncodedGraph| model.forward(&GraphBatch::collate([g]))[0];
            assert!(same(kept.output(), full(kept.graph())));
            let nodes = kept.graph().nodes();
            let (mut recomputed, mut steps) = (0, 0);
            for _ in 0..150 {
                let next = step(&env, &current, &mut rng);
                let graph = encoded(&model, &env, &next);
                let expected = full(&graph);
                let change = model.pass_change(&kept, graph).unwrap();
                assert!(
                    same(change.output(), expected),
                    "{} vs {expected}",
                    change.output()
                );
                recomputed += change.rows_recomputed();
                steps += 1;
                if rng.random_bool(0.4) {
                    kept.apply(change);
                    current = next;
                    assert!(same(kept.output(), expected));
                }
            }
            let fresh = model.keep_pass(encoded(&model, &env, &current));
            assert_eq!(kept.graph(), fresh.graph());
            assert!(same(kept.output(), fresh.output()));
            let full_rows = steps * nodes * model.layer_count();
            assert!(
                recomputed * 2 < full_rows,
                "{recomputed} of {full_rows} rows recomputed"
            );
            eprintln!("seed {seed}: {nodes} nodes, {recomputed} of {full_rows} rows recomputed");
        }
    }

    /// The dispatched node output (AVX-512 where present) gives the portable body's bits
    /// for every node of every layer of a generated home's pass.
    #[test]
    fn dispatched_node_outputs_equal_the_portable_ones() {
        use crate::native::{EdgeList, InEdges};
        let model = random_model(5);
        let env = foresight_world::home::generate(
            4,
            foresight_world::home::HomeSettings { rooms: Some(6) },
        )
        .unwrap();
        let state = foresight_world::states::random_state(&env, 4).unwrap();
        let graph = encoded(&model, &env, &state);
        let n = graph.nodes();
        let in_edges = InEdges::new(n, &graph.targets);
        let edges = EdgeList {
            sources: &graph.sources,
            edge_attr: &graph.edge_attr,
            in_edges: &in_edges,
        };
        let mut checked = 0;
        model.layers_through(&graph.names, &graph.rest, &edges, |l, p, outputs| {
            let (w4, o) = model.layer_widths(l);
            let row = |j: usize| &p[j * w4..(j + 1) * w4];
            let mut scores = Vec::new();
            for i in 0..n {
                let (mut a, mut b) = (vec![0f32; o], vec![0f32; o]);
                model.node_output(l, i, &edges, row, &mut scores, &mut a);
                model.node_output_body(l, i, &edges, row, &mut scores, &mut b);
                let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&a), bits(&b), "layer {l}, node {i}");
                assert_eq!(bits(&a), bits(&outputs[i * o..(i + 1) * o]));
                checked += 1;
            }
        });
        assert_eq!(checked, n * model.layer_count());
    }

    /// A random model written as a directory loads back as the same model.
    #[test]
    fn a_written_random_model_loads_back_the_same() {
        let dir = tempfile::tempdir().unwrap();
        let layout = FeatureLayout {
            embedding_dim: 24,
            attribute_names: HOME_ATTRIBUTES.iter().map(|s| s.to_string()).collect(),
        };
        let written = Estimator::write_random(
            dir.path(),
            Domain::Home,
            layout,
            vocabulary(),
            vec![256, 128, 32, 8],
            3,
        )
        .unwrap();
        let loaded = Estimator::load(dir.path()).unwrap();
        let model = random_model(3);
        let env = foresight_world::home::generate(
            2,
            foresight_world::home::HomeSettings { rooms: Some(3) },
        )
        .unwrap();
        let graph = scene_graph(
            &env,
            &foresight_world::states::random_state(&env, 1).unwrap(),
        );
        let out = |m: &Estimator| m.predict(std::slice::from_ref(&graph)).unwrap();
        assert_eq!(out(&written), out(&model));
        assert_eq!(out(&loaded), out(&model));
        assert_eq!(loaded.spec().weights_sha256, written.spec().weights_sha256);
        assert_eq!(loaded.spec().weights_sha256.len(), 64);
    }

    /// A change applies only to the pass it was computed against, as that pass then was.
    #[test]
    fn a_change_applies_only_to_its_own_pass() {
        let model = random_model(6);
        let env = foresight_world::home::generate(
            2,
            foresight_world::home::HomeSettings { rooms: Some(3) },
        )
        .unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let s = foresight_world::states::random_state(&env, 1).unwrap();
        let (a, b) = (step(&env, &s, &mut rng), step(&env, &s, &mut rng));
        let mut kept = model.keep_pass(encoded(&model, &env, &s));
        let mut twin = model.keep_pass(encoded(&model, &env, &s));
        let first = model.pass_change(&kept, encoded(&model, &env, &a)).unwrap();
        let second = model.pass_change(&kept, encoded(&model, &env, &b)).unwrap();
        let for_twin = model.pass_change(&kept, encoded(&model, &env, &b)).unwrap();
        let other_pass =
            std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| twin.apply(for_twin)));
        assert!(other_pass.is_err());
        kept.apply(first);
        let stale = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| kept.apply(second)));
        assert!(stale.is_err());
    }

    /// A graph with other nodes shares nothing; one that is the kept graph itself changes
    /// nothing.
    #[test]
    fn other_node_counts_share_nothing_and_the_same_graph_changes_nothing() {
        let model = random_model(4);
        let env = |rooms| {
            foresight_world::home::generate(
                5,
                foresight_world::home::HomeSettings { rooms: Some(rooms) },
            )
            .unwrap()
        };
        let (a, b) = (env(3), env(8));
        let sa = foresight_world::states::random_state(&a, 1).unwrap();
        let sb = foresight_world::states::random_state(&b, 1).unwrap();
        let kept = model.keep_pass(encoded(&model, &a, &sa));
        assert!(model.pass_change(&kept, encoded(&model, &b, &sb)).is_none());
        let unchanged = model.pass_change(&kept, encoded(&model, &a, &sa)).unwrap();
        assert_eq!(unchanged.rows_recomputed(), 0);
        assert_eq!(unchanged.output().to_bits(), kept.output().to_bits());
    }
}
