//! The delete relaxation of a grounded task and a goal, and the cost propagation (generalised
//! Dijkstra) that hmax, hadd and FF share. Every atom that occurs negated (in a precondition or
//! the goal) gets a complement fact, true where the atom is false and achieved by the
//! operators that delete the atom, so that "not dirty" or "nothing left on the table" inform
//! the estimate; the reformulation is exact, so hmax and LM-cut stay admissible.
//!
//! Optionally, chosen atom pairs get a fact of their own (Haslum's Π^C compilation with
//! conditional effects): a pair fact is true exactly when both atoms are, operators that need
//! both need it, and an operator adding one atom of a pair while the other holds and survives
//! adds it, through a copy of the operator with the other atom as an extra precondition. With
//! the robot's location paired with what it carries, a relaxed item no longer jumps from where
//! it was picked to where it is placed: the pair fact follows the robot's moves. Every real
//! plan still has a relaxed plan of the compiled task (its operators fire the copies whose
//! conditions hold), so hmax and LM-cut over it stay admissible as long as the copies of one
//! operator share one cost (LM-cut discounts the operator, not a copy).
use crate::ground::{GoalSpec, GroundTask, State};
use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// Cost of an unreached fact.
pub const INFINITE: u64 = u64::MAX;

/// A relaxed operator: positive preconditions, add effects, cost.
#[derive(Debug, Clone)]
pub struct RelaxedOp {
    /// Preconditions (never empty: the always-true fact stands in).
    pub pre: Vec<u32>,
    /// Add effects.
    pub add: Vec<u32>,
    /// Cost.
    pub cost: u64,
    /// Index of the grounded operator, `None` for the artificial goal operators.
    pub original: Option<u32>,
}

/// The delete relaxation with an artificial goal fact reached by one zero-cost operator per
/// goal clause.
#[derive(Debug, Clone)]
pub struct RelaxedTask {
    /// Operators.
    pub ops: Vec<RelaxedOp>,
    /// Number of facts (atoms, then the always-true fact, then the goal fact).
    pub facts: usize,
    /// Number of real atoms.
    pub atoms: usize,
    /// (atom, complement fact) for every atom that occurs negated.
    pub complements: Vec<(u32, u32)>,
    /// The always-true fact.
    pub true_fact: u32,
    /// The artificial goal fact.
    pub goal_fact: u32,
    /// (atom, atom, pair fact) for every explicit conjunction.
    pub pair_facts: Vec<(u32, u32, u32)>,
    /// The propagation's hot loops read operators' preconditions, effects and consumers from
    /// these contiguous copies (`Vec`s of `Vec`s cost a cache miss per operator).
    flat: FlatTask,
}

/// Atom pairs that get a fact of their own in the relaxation, and the exactly-one groups
/// that say which pairs can never hold together.
#[derive(Debug, Clone, Default)]
pub struct Conjunctions {
    /// The pairs of literals, each `(x, y)` with `x < y`; a literal is `atom << 1` (true) or
    /// `atom << 1 | 1` (false).
    pub pairs: Vec<(u32, u32)>,
    /// The exactly-one groups each atom is in.
    groups_of: Vec<Vec<u32>>,
}

impl Conjunctions {
    /// The pairs of an agent's location with what it brings there: `(at, q)` for every
    /// operator needing both the atom `at` of an agent group (an exactly-one group some
    /// operator changes and nothing else, like the robot's location under `move`) and an atom
    /// `q` that can be made true somewhere else or holds initially (`holding ?i` needed by
    /// `place`); `q` rides along with the agent. Mutexes come from all exactly-one groups.
    pub fn agent_pairs(task: &GroundTask, kept: &[u32], init: &State) -> Self {
        let groups = crate::invariants::exactly_one_groups(task, init);
        let n_atoms = task.atoms.len();
        let mut groups_of: Vec<Vec<u32>> = vec![Vec::new(); n_atoms];
        for (g, members) in groups.iter().enumerate() {
            for &a in members {
                groups_of[a as usize].push(g as u32);
            }
        }
        // Agent groups: changed by an operator that changes nothing outside them.
        let mut agent_group = vec![false; groups.len()];
        for &i in kept {
            let op = &task.operators[i as usize];
            let Some(&first) = op.add.first() else {
                continue;
            };
            for &g in &groups_of[first as usize] {
                let inside = |a: &u32| groups_of[*a as usize].contains(&g);
                if op.add.iter().chain(&op.del).all(inside) {
                    agent_group[g as usize] = true;
                }
            }
        }
        let agent_of = |a: u32| -> Option<u32> {
            groups_of[a as usize]
                .iter()
                .copied()
                .find(|&g| agent_group[g as usize])
        };
        // Where each atom can be made true: the agent atoms its adders need.
        let mut made_at: Vec<Vec<u32>> = vec![Vec::new(); n_atoms];
        for &i in kept {
            let op = &task.operators[i as usize];
            for &p in op.pre_pos.iter().filter(|&&p| agent_of(p).is_some()) {
                for &a in &op.add {
                    if !made_at[a as usize].contains(&p) {
                        made_at[a as usize].push(p);
                    }
                }
            }
        }
        let holds = |a: u32| (a as usize) < init.len() * 64 && crate::ground::test(init, a);
        // The riders of each agent group, then each rider paired with every location of
        // its agent: a rider's pair must exist wherever the agent can take it, or the copy
        // of a move from there would let it jump.
        let mut riders: Vec<(u32, u32)> = Vec::new();
        for &i in kept {
            let op = &task.operators[i as usize];
            for &p in &op.pre_pos {
                let Some(g) = agent_of(p) else {
                    continue;
                };
                for &q in &op.pre_pos {
                    let rides = holds(q) || made_at[q as usize].iter().any(|&m| m != p);
                    if q != p && !groups_of[q as usize].contains(&g) && rides {
                        riders.push((g, q));
                    }
                }
            }
        }
        riders.sort_unstable();
        riders.dedup();
        let mut pairs = Vec::new();
        for &(g, q) in &riders {
            for &p in &groups[g as usize] {
                let (x, y) = (p << 1, q << 1);
                pairs.push((x.min(y), x.max(y)));
            }
        }
        pairs.sort_unstable();
        pairs.dedup();
        Self { pairs, groups_of }
    }

    /// Adds the pairs of literals that some kept operator's precondition or a goal clause
    /// needs together (h²'s pairs where they matter), less those never true together.
    pub fn add_precondition_pairs(&mut self, task: &GroundTask, kept: &[u32], goal: &GoalSpec) {
        let lits = |pos: &[u32], neg: &[u32]| -> Vec<u32> {
            pos.iter()
                .map(|&a| a << 1)
                .chain(neg.iter().map(|&a| (a << 1) | 1))
                .collect()
        };
        let mut sets: Vec<Vec<u32>> = kept
            .iter()
            .map(|&i| &task.operators[i as usize])
            .map(|o| lits(&o.pre_pos, &o.pre_neg))
            .collect();
        sets.extend(goal.clauses.iter().map(|(p, n)| lits(p, n)));
        for set in sets {
            for (k, &x) in set.iter().enumerate() {
                for &y in &set[k + 1..] {
                    if !self.mutex(x, y) {
                        self.pairs.push((x.min(y), x.max(y)));
                    }
                }
            }
        }
        self.pairs.sort_unstable();
        self.pairs.dedup();
    }

    /// Whether literals `x` and `y` (distinct) are never true together.
    fn mutex(&self, x: u32, y: u32) -> bool {
        let (a, b) = (x >> 1, y >> 1);
        match (x & 1, y & 1) {
            (0, 0) => {
                a != b
                    && self.groups_of[a as usize]
                        .iter()
                        .any(|g| self.groups_of[b as usize].contains(g))
            }
            (0, 1) | (1, 0) => a == b,
            _ => false,
        }
    }
}

/// Compressed-row copies of the operators' preconditions and adds and the facts' consumers.
#[derive(Debug, Clone, Default)]
struct FlatTask {
    pre_start: Vec<u32>,
    pre: Vec<u32>,
    add_start: Vec<u32>,
    add: Vec<u32>,
    consumer_start: Vec<u32>,
    consumer: Vec<u32>,
}

impl FlatTask {
    fn new(ops: &[RelaxedOp], consumers: &[Vec<u32>]) -> Self {
        let mut f = FlatTask::default();
        for o in ops {
            f.pre_start.push(f.pre.len() as u32);
            f.pre.extend_from_slice(&o.pre);
            f.add_start.push(f.add.len() as u32);
            f.add.extend_from_slice(&o.add);
        }
        f.pre_start.push(f.pre.len() as u32);
        f.add_start.push(f.add.len() as u32);
        for c in consumers {
            f.consumer_start.push(f.consumer.len() as u32);
            f.consumer.extend_from_slice(c);
        }
        f.consumer_start.push(f.consumer.len() as u32);
        f
    }
}

impl RelaxedTask {
    /// Operator `o`'s preconditions (the same as `ops[o].pre`, contiguous in memory).
    #[inline]
    pub fn pre_of(&self, o: usize) -> &[u32] {
        &self.flat.pre[self.flat.pre_start[o] as usize..self.flat.pre_start[o + 1] as usize]
    }

    /// Operator `o`'s add effects (the same as `ops[o].add`).
    #[inline]
    pub fn adds_of(&self, o: usize) -> &[u32] {
        &self.flat.add[self.flat.add_start[o] as usize..self.flat.add_start[o + 1] as usize]
    }

    /// The operators needing fact `f`.
    #[inline]
    pub fn consumers_of(&self, f: usize) -> &[u32] {
        &self.flat.consumer
            [self.flat.consumer_start[f] as usize..self.flat.consumer_start[f + 1] as usize]
    }

    /// The relaxation of `task` with `goal`.
    pub fn new(task: &GroundTask, goal: &GoalSpec) -> Self {
        let all: Vec<u32> = (0..task.operators.len() as u32).collect();
        Self::with_operators(task, goal, &all)
    }

    /// The relaxation of `task` restricted to the operators `kept` (indices, e.g. what
    /// [`crate::prune`] leaves), with `goal`.
    pub fn with_operators(task: &GroundTask, goal: &GoalSpec, kept: &[u32]) -> Self {
        Self::with_conjunctions(task, goal, kept, &Conjunctions::default())
    }

    /// [`RelaxedTask::with_operators`] with the literal pairs of `conjunctions` as facts of
    /// their own (see the module comment).
    pub fn with_conjunctions(
        task: &GroundTask,
        goal: &GoalSpec,
        kept: &[u32],
        conjunctions: &Conjunctions,
    ) -> Self {
        let atoms = task.atoms.len();
        let (true_fact, goal_fact) = (atoms as u32, atoms as u32 + 1);
        let mut complement = vec![u32::MAX; atoms];
        let mut complements = Vec::new();
        let negated = kept
            .iter()
            .flat_map(|&i| task.operators[i as usize].pre_neg.iter())
            .chain(goal.clauses.iter().flat_map(|(_, n)| n.iter()))
            .copied()
            .chain(
                conjunctions
                    .pairs
                    .iter()
                    .flat_map(|&(x, y)| [x, y])
                    .filter(|&l| l & 1 == 1)
                    .map(|l| l >> 1),
            );
        for a in negated {
            if complement[a as usize] == u32::MAX {
                complement[a as usize] = (atoms + 2 + complements.len()) as u32;
                complements.push((a, complement[a as usize]));
            }
        }
        let fact_of = |lit: u32| -> u32 {
            if lit & 1 == 0 {
                lit >> 1
            } else {
                complement[(lit >> 1) as usize]
            }
        };
        // Pair facts after the complements; each fact's partners with their pair fact.
        let n_base = atoms + 2 + complements.len();
        let mut partners: Vec<Vec<(u32, u32)>> = vec![Vec::new(); n_base];
        let mut pair_facts = Vec::new();
        for &(x, y) in &conjunctions.pairs {
            let (a, b) = (fact_of(x), fact_of(y));
            let f = (n_base + pair_facts.len()) as u32;
            pair_facts.push((a, b, f));
            partners[a as usize].push((b, f));
            partners[b as usize].push((a, f));
        }
        // Whether two facts are never true together.
        let mutex = |a: u32, b: u32| -> bool {
            let lit = |f: u32| -> Option<u32> {
                if (f as usize) < atoms {
                    Some(f << 1)
                } else {
                    complements
                        .binary_search_by_key(&f, |&(_, c)| c)
                        .ok()
                        .map(|i| (complements[i].0 << 1) | 1)
                }
            };
            match (lit(a), lit(b)) {
                (Some(x), Some(y)) => conjunctions.mutex(x, y),
                _ => false,
            }
        };
        // The pair facts of the pairs inside a set of facts.
        let pairs_within = |set: &[u32], out: &mut Vec<u32>| {
            for &a in set {
                for &(b, f) in partners.get(a as usize).map_or(&[][..], |p| &p[..]) {
                    if a < b && set.contains(&b) {
                        out.push(f);
                    }
                }
            }
        };
        let base_pre = |pos: &[u32], neg: &[u32]| -> Vec<u32> {
            let mut pre: Vec<u32> = pos
                .iter()
                .copied()
                .chain(neg.iter().map(|&a| complement[a as usize]))
                .collect();
            if pre.is_empty() {
                pre.push(true_fact);
            }
            pre
        };
        let with_complements = |pos: &[u32], neg: &[u32]| -> Vec<u32> {
            let mut pre = base_pre(pos, neg);
            let plain = pre.clone();
            pairs_within(&plain, &mut pre);
            pre
        };
        let mut ops: Vec<RelaxedOp> = Vec::with_capacity(kept.len());
        for &i in kept {
            let o = &task.operators[i as usize];
            let pre_f = base_pre(&o.pre_pos, &o.pre_neg);
            // Facts made true and false, exactly (an atom both added and deleted ends true).
            let mut add_f: Vec<u32> = o.add.clone();
            let mut del_f: Vec<u32> = Vec::new();
            for &d in &o.del {
                if !o.add.contains(&d) {
                    del_f.push(d);
                    if complement[d as usize] != u32::MAX {
                        add_f.push(complement[d as usize]);
                    }
                }
            }
            for &a in &o.add {
                if complement[a as usize] != u32::MAX {
                    del_f.push(complement[a as usize]);
                }
            }
            let mut add: Vec<u32> = o
                .add
                .iter()
                .copied()
                .chain(
                    o.del
                        .iter()
                        .filter(|&&d| complement[d as usize] != u32::MAX)
                        .map(|&d| complement[d as usize]),
                )
                .collect();
            // Pairs made true outright: one fact added, the other added or kept from the
            // preconditions. Pairs made true when an extra fact holds: conditional copies.
            let mut conditional: Vec<(u32, u32)> = Vec::new();
            for &a in &add_f {
                for &(b, f) in &partners[a as usize] {
                    if del_f.contains(&b) {
                        continue;
                    }
                    if add_f.contains(&b) || pre_f.contains(&b) {
                        add.push(f);
                    } else if !pre_f.iter().chain(&add_f).any(|&x| mutex(x, b)) {
                        conditional.push((b, f));
                    }
                }
            }
            add.sort_unstable();
            add.dedup();
            let mut pre = pre_f.clone();
            pairs_within(&pre_f, &mut pre);
            ops.push(RelaxedOp {
                pre: pre.clone(),
                add,
                cost: o.cost,
                original: Some(i),
            });
            conditional.sort_unstable();
            for run in conditional.chunk_by(|x, y| x.0 == y.0) {
                let b = run[0].0;
                let mut pre = pre.clone();
                pre.push(b);
                for &(c, f) in &partners[b as usize] {
                    if pre_f.contains(&c) {
                        pre.push(f);
                    }
                }
                pre.sort_unstable();
                pre.dedup();
                let mut add: Vec<u32> = run.iter().map(|&(_, f)| f).collect();
                add.dedup();
                ops.push(RelaxedOp {
                    pre,
                    add,
                    cost: o.cost,
                    original: Some(i),
                });
            }
        }
        for (pos, neg) in &goal.clauses {
            ops.push(RelaxedOp {
                pre: with_complements(pos, neg),
                add: vec![goal_fact],
                cost: 0,
                original: None,
            });
        }
        let facts = n_base + pair_facts.len();
        // Only operators that can contribute to the goal matter to any relaxed estimate:
        // keep those adding a fact the goal needs, transitively through preconditions.
        let ops = keep_relevant(ops, facts, goal_fact);
        let mut consumers = vec![Vec::new(); facts];
        for (i, o) in ops.iter().enumerate() {
            for &p in &o.pre {
                consumers[p as usize].push(i as u32);
            }
        }
        let flat = FlatTask::new(&ops, &consumers);
        RelaxedTask {
            ops,
            facts,
            atoms,
            complements,
            true_fact,
            goal_fact,
            pair_facts,
            flat,
        }
    }

    /// The facts true in `state`: its atoms, the complements of its false atoms, and the
    /// always-true fact.
    pub fn initial_facts(&self, state: &State) -> Vec<u32> {
        let mut out = Vec::new();
        self.initial_facts_into(state, &mut out);
        out
    }

    /// [`RelaxedTask::initial_facts`] into a reused buffer.
    pub fn initial_facts_into(&self, state: &State, out: &mut Vec<u32>) {
        out.clear();
        out.push(self.true_fact);
        for &(a, c) in &self.complements {
            if !crate::ground::test(state, a) {
                out.push(c);
            }
        }
        for (w, &word) in state.iter().enumerate() {
            let mut bits = word;
            while bits != 0 {
                let a = (w * 64) as u32 + bits.trailing_zeros();
                if (a as usize) < self.atoms {
                    out.push(a);
                }
                bits &= bits - 1;
            }
        }
        if !self.pair_facts.is_empty() {
            let holds = |f: u32| -> bool {
                if (f as usize) < self.atoms {
                    crate::ground::test(state, f)
                } else {
                    let i = self
                        .complements
                        .binary_search_by_key(&f, |&(_, c)| c)
                        .expect("a pair's fact is an atom or a complement");
                    !crate::ground::test(state, self.complements[i].0)
                }
            };
            for &(a, b, f) in &self.pair_facts {
                if holds(a) && holds(b) {
                    out.push(f);
                }
            }
        }
    }
}

/// How an operator's precondition costs combine.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Combine {
    /// The most expensive precondition (hmax).
    Max,
    /// The sum of the preconditions (hadd).
    Sum,
}

/// Reusable buffers of a cost propagation.
#[derive(Debug, Clone, Default)]
pub struct Exploration {
    /// Cost of each fact.
    pub fact_cost: Vec<u64>,
    /// The operator that gave each fact its cost (`u32::MAX` for initial facts).
    pub supporter: Vec<u32>,
    /// Combined precondition cost of each operator.
    pub op_pre_cost: Vec<u64>,
    unsatisfied: Vec<u32>,
    heap: BinaryHeap<Reverse<(u64, u32)>>,
    initial: Vec<u32>,
    scratch: Vec<u32>,
    /// Operator visits so far, over every run: a measure of work that, unlike time, is the
    /// same on every machine and under any load.
    pub work: u64,
}

/// Each reached operator's costliest precondition (LM-cut's precondition choice function),
/// indexed both ways so that updates and the cut search visit only the operators whose
/// choice a fact is, not every consumer of it (facts like `robot-at` have thousands).
#[derive(Debug, Clone, Default)]
pub struct PreconditionChoice {
    /// The chosen precondition of each operator (`u32::MAX`: none yet).
    pub of_op: Vec<u32>,
    /// The operators whose chosen precondition each fact is.
    pub ops_of: Vec<Vec<u32>>,
    slot: Vec<u32>,
}

impl PreconditionChoice {
    /// No choices, for `ops` operators over `facts` facts.
    pub fn reset(&mut self, ops: usize, facts: usize) {
        self.of_op.clear();
        self.of_op.resize(ops, u32::MAX);
        self.slot.resize(ops, 0);
        self.ops_of.resize_with(facts, Vec::new);
        self.ops_of.iter_mut().for_each(Vec::clear);
    }

    /// Chooses precondition `f` for operator `o`.
    pub fn set(&mut self, o: usize, f: u32) {
        let old = self.of_op[o];
        if old == f {
            return;
        }
        if old != u32::MAX {
            let list = &mut self.ops_of[old as usize];
            let at = self.slot[o] as usize;
            list.swap_remove(at);
            if let Some(&moved) = list.get(at) {
                self.slot[moved as usize] = at as u32;
            }
        }
        let list = &mut self.ops_of[f as usize];
        self.slot[o] = list.len() as u32;
        list.push(o as u32);
        self.of_op[o] = f;
    }
}

impl Exploration {
    /// Propagates costs from `state` with operator costs `costs` until the goal's cost is
    /// final; returns it. Facts costlier than the goal may be left unexplored.
    pub fn run(
        &mut self,
        task: &RelaxedTask,
        state: &State,
        costs: &[u64],
        combine: Combine,
    ) -> u64 {
        self.propagate(task, state, costs, combine, true)
    }

    /// Like [`Exploration::run`], but gives every reachable fact and operator its final cost.
    pub fn run_to_completion(
        &mut self,
        task: &RelaxedTask,
        state: &State,
        costs: &[u64],
        combine: Combine,
    ) -> u64 {
        self.propagate(task, state, costs, combine, false)
    }

    fn propagate(
        &mut self,
        task: &RelaxedTask,
        state: &State,
        costs: &[u64],
        combine: Combine,
        stop_at_goal: bool,
    ) -> u64 {
        self.fact_cost.clear();
        self.fact_cost.resize(task.facts, INFINITE);
        self.supporter.clear();
        self.supporter.resize(task.facts, u32::MAX);
        self.op_pre_cost.clear();
        self.op_pre_cost.resize(task.ops.len(), 0);
        self.unsatisfied.clear();
        self.unsatisfied
            .extend(task.ops.iter().map(|o| o.pre.len() as u32));
        self.heap.clear();
        // The state's facts cost 0 and come first in Dijkstra order anyway: settle them
        // straight from a list (there are hundreds, counting complements) instead of the heap.
        let mut initial = std::mem::take(&mut self.initial);
        task.initial_facts_into(state, &mut initial);
        for &f in &initial {
            self.fact_cost[f as usize] = 0;
        }
        // (The artificial goal fact is never among them: only the goal operators add it.)
        for &f in &initial {
            self.settle(task, f, 0, costs, combine);
        }
        self.initial = initial;
        while let Some(Reverse((c, f))) = self.heap.pop() {
            if c > self.fact_cost[f as usize] {
                continue;
            }
            if stop_at_goal && f == task.goal_fact {
                break;
            }
            self.settle(task, f, c, costs, combine);
        }
        self.fact_cost[task.goal_fact as usize]
    }

    /// Fact `f` has its final cost `c`: count it in the operators that need it and relax the
    /// effects of those it completes.
    fn settle(&mut self, task: &RelaxedTask, f: u32, c: u64, costs: &[u64], combine: Combine) {
        self.work += task.consumers_of(f as usize).len() as u64;
        for &o in task.consumers_of(f as usize) {
            let o = o as usize;
            self.op_pre_cost[o] = match combine {
                Combine::Max => self.op_pre_cost[o].max(c),
                Combine::Sum => self.op_pre_cost[o].saturating_add(c),
            };
            self.unsatisfied[o] -= 1;
            if self.unsatisfied[o] == 0 {
                let v = self.op_pre_cost[o].saturating_add(costs[o]);
                self.relax_effects(task, o, v);
            }
        }
    }

    /// After the costs of the `changed` operators decreased, brings a completed hmax
    /// propagation (and each operator's costliest precondition `pcf`) up to date, touching
    /// only what got cheaper; returns the goal's new cost.
    pub fn decrease_max(
        &mut self,
        task: &RelaxedTask,
        costs: &[u64],
        changed: &[usize],
        pcf: &mut PreconditionChoice,
    ) -> u64 {
        self.heap.clear();
        for &o in changed {
            let v = self.op_pre_cost[o].saturating_add(costs[o]);
            self.relax_effects(task, o, v);
        }
        let mut chosen = std::mem::take(&mut self.scratch);
        while let Some(Reverse((c, f))) = self.heap.pop() {
            if c > self.fact_cost[f as usize] {
                continue;
            }
            // Only the operators whose costliest precondition this fact was can get cheaper.
            chosen.clear();
            chosen.extend_from_slice(&pcf.ops_of[f as usize]);
            for &o in &chosen {
                let o = o as usize;
                // The costliest precondition got cheaper: find the costliest now.
                let (p, new_max) = task
                    .pre_of(o)
                    .iter()
                    .map(|&p| (p, self.fact_cost[p as usize]))
                    .max_by_key(|&(_, c)| c)
                    .expect("non-empty pre");
                pcf.set(o, p);
                if new_max < self.op_pre_cost[o] {
                    self.op_pre_cost[o] = new_max;
                    let v = new_max.saturating_add(costs[o]);
                    self.relax_effects(task, o, v);
                }
            }
        }
        self.scratch = chosen;
        self.fact_cost[task.goal_fact as usize]
    }

    /// Offers cost `v` through operator `o` to each of its effects, queueing those it lowers.
    fn relax_effects(&mut self, task: &RelaxedTask, o: usize, v: u64) {
        for &a in task.adds_of(o) {
            if v < self.fact_cost[a as usize] {
                self.fact_cost[a as usize] = v;
                self.supporter[a as usize] = o as u32;
                self.heap.push(Reverse((v, a)));
            }
        }
    }

    /// Whether operator `o` became applicable in the last run.
    pub fn reached(&self, o: usize) -> bool {
        self.unsatisfied[o] == 0
    }
}

/// The operators that add a fact needed for `goal_fact`, transitively through preconditions
/// (backward relevance); dropping the others changes no hmax, hadd, FF or LM-cut value.
fn keep_relevant(ops: Vec<RelaxedOp>, facts: usize, goal_fact: u32) -> Vec<RelaxedOp> {
    let mut producers = vec![Vec::new(); facts];
    for (i, o) in ops.iter().enumerate() {
        for &a in &o.add {
            producers[a as usize].push(i as u32);
        }
    }
    let mut fact_needed = vec![false; facts];
    let mut op_needed = vec![false; ops.len()];
    fact_needed[goal_fact as usize] = true;
    let mut stack = vec![goal_fact];
    while let Some(f) = stack.pop() {
        for &o in &producers[f as usize] {
            if !std::mem::replace(&mut op_needed[o as usize], true) {
                for &p in &ops[o as usize].pre {
                    if !std::mem::replace(&mut fact_needed[p as usize], true) {
                        stack.push(p);
                    }
                }
            }
        }
    }
    ops.into_iter()
        .zip(op_needed)
        .filter_map(|(o, keep)| keep.then_some(o))
        .collect()
}
