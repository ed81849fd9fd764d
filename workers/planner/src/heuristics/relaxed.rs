//! The delete relaxation of a grounded task and a goal, and the cost propagation (generalised
//! Dijkstra) that hmax, hadd and FF share. Every atom that occurs negated (in a precondition or
//! the goal) gets a complement fact, true where the atom is false and achieved by the
//! operators that delete the atom, so that "not dirty" or "nothing left on the table" inform
//! the estimate; the reformulation is exact, so hmax and LM-cut stay admissible.
use crate::ground::{GoalSpec, GroundTask, State};
use crate::rows::Rows;
use std::cmp::Reverse;
use std::collections::BinaryHeap;

mod factor;

pub(crate) use factor::ProjectedBase;

/// Cost of an unreached fact.
pub const INFINITE: u64 = u64::MAX;

/// A relaxed operator: its cost and where it came from; its preconditions and add effects are
/// [`RelaxedTask::pre_of`] and [`RelaxedTask::adds_of`].
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RelaxedOp {
    /// Cost.
    pub cost: u64,
    /// Index of the grounded operator, `None` for the artificial goal operators.
    pub original: Option<u32>,
}

/// The delete relaxation with an artificial goal fact reached by one zero-cost operator per
/// goal clause.
#[derive(Debug, Clone, PartialEq, Eq)]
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
    /// Preconditions (never empty: the always-true fact stands in) and adds of the operators,
    /// and the consumers of each fact, in compressed rows: the propagation's hot loops read
    /// them contiguously, and a task is built before every search, where a `Vec` per operator
    /// costs an allocation each.
    pre: Rows,
    add: Rows,
    consumers: Rows,
    /// Every operator's progress before a propagation (cost 0, every precondition
    /// unsatisfied): a propagation starts by copying it.
    progress_at_start: Vec<OpProgress>,
    /// For a parameter projection ([`RelaxedTask::factored`]), the operators each projected
    /// operator stands for.
    pub(crate) projection: Option<Box<factor::Projection>>,
}

impl RelaxedTask {
    /// Operator `o`'s preconditions.
    #[inline]
    pub fn pre_of(&self, o: usize) -> &[u32] {
        self.pre.get(o)
    }

    /// Operator `o`'s add effects.
    #[inline]
    pub fn adds_of(&self, o: usize) -> &[u32] {
        self.add.get(o)
    }

    /// The operators needing fact `f`.
    #[inline]
    pub fn consumers_of(&self, f: usize) -> &[u32] {
        self.consumers.get(f)
    }

    /// The grounded operators that operator `o` stands for: its original, or the members of
    /// its projection; none for the goal's and Q's operators.
    pub(crate) fn originals_of(&self, o: usize) -> impl Iterator<Item = u32> + '_ {
        let own = self.ops[o].original;
        let projected = match (own, &self.projection) {
            (None, Some(p)) => Some(p.originals(o)),
            _ => None,
        };
        own.into_iter().chain(projected.into_iter().flatten())
    }

    /// Per grounded operator (by index), the operator of this task that stands for it
    /// (itself relaxed, or its projection); `u32::MAX`, or past the end, where none does
    /// (the relaxation left it out as irrelevant).
    pub(crate) fn image_of_grounded(&self) -> Vec<u32> {
        let mut image: Vec<u32> = Vec::new();
        let mut file = |g: u32, o: usize| {
            let g = g as usize;
            if image.len() <= g {
                image.resize(g + 1, u32::MAX);
            }
            if image[g] == u32::MAX {
                image[g] = o as u32;
            }
        };
        for o in 0..self.ops.len() {
            self.originals_of(o).for_each(|g| file(g, o));
        }
        image
    }

    /// For each fact, the operators adding it, ascending.
    pub(crate) fn producers(&self) -> Rows {
        self.add.transpose(self.facts)
    }

    /// The relaxation of `task` with `goal`.
    pub fn new(task: &GroundTask, goal: &GoalSpec) -> Self {
        let all: Vec<u32> = (0..task.operators.len() as u32).collect();
        Self::with_operators(task, goal, &all)
    }

    /// The relaxation of `task` restricted to the operators `kept` (indices, e.g. what
    /// [`crate::prune`] leaves), with `goal`.
    pub fn with_operators(task: &GroundTask, goal: &GoalSpec, kept: &[u32]) -> Self {
        if kept.len() == task.operators.len() {
            if let Some(relaxed) = Self::from_index(task, goal) {
                return relaxed;
            }
        }
        Self::build(task, goal, kept)
    }

    /// The relaxation of every operator with `goal`, from the task's shared
    /// [`RelaxedBase`]: only the goal's operators and the relevance pass are per goal. `None`
    /// when the goal negates an atom that no operator does (it needs a complement fact the
    /// base lacks). Gives exactly what [`RelaxedTask::build`] gives.
    fn from_index(task: &GroundTask, goal: &GoalSpec) -> Option<Self> {
        let index = task.index();
        let base = index.relaxed(task);
        let atoms = task.atoms.len();
        let negated_in_goal = goal.clauses.iter().flat_map(|(_, n)| n.iter());
        for &a in negated_in_goal {
            if base.complement[a as usize] == u32::MAX {
                return None;
            }
        }
        let (true_fact, goal_fact) = (atoms as u32, atoms as u32 + 1);
        let facts = atoms + 2 + base.complements.len();
        let mut goal_pre = Rows::new();
        for (pos, neg) in &goal.clauses {
            push_precondition(&mut goal_pre, pos, neg, &base.complement, true_fact);
        }
        // Backward relevance as in `relevant`, with the producers of a fact read from the
        // shared rows: an atom's adders, a complement's atom's deleters, the goal operators.
        let n = task.operators.len();
        let mut fact_needed = vec![false; facts];
        let mut op_needed = vec![false; n];
        fact_needed[goal_fact as usize] = true;
        let mut stack = Vec::new();
        for k in 0..goal_pre.len() {
            for &p in goal_pre.get(k) {
                if !std::mem::replace(&mut fact_needed[p as usize], true) {
                    stack.push(p);
                }
            }
        }
        while let Some(f) = stack.pop() {
            let f = f as usize;
            let producers = if f < atoms {
                index.adders.get(f)
            } else if f >= atoms + 2 {
                index
                    .deleters
                    .get(base.complements[f - atoms - 2].0 as usize)
            } else {
                &[]
            };
            for &o in producers {
                if !std::mem::replace(&mut op_needed[o as usize], true) {
                    for &p in base.pre.get(o as usize) {
                        if !std::mem::replace(&mut fact_needed[p as usize], true) {
                            stack.push(p);
                        }
                    }
                }
            }
        }
        let relevant: Vec<u32> = (0..n as u32).filter(|&o| op_needed[o as usize]).collect();
        let every_operator = relevant.len() == n;
        let (mut pre, mut add) = if every_operator {
            (base.pre.clone(), base.add.clone())
        } else {
            let (mut pre, mut add) = (Rows::new(), Rows::new());
            for &o in &relevant {
                pre.extend(base.pre.get(o as usize).iter().copied());
                pre.close();
                add.extend(base.add.get(o as usize).iter().copied());
                add.close();
            }
            (pre, add)
        };
        let mut ops: Vec<RelaxedOp> = relevant
            .iter()
            .map(|&o| RelaxedOp {
                cost: base.cost[o as usize],
                original: Some(o),
            })
            .collect();
        for k in 0..goal_pre.len() {
            pre.extend(goal_pre.get(k).iter().copied());
            pre.close();
            add.push(goal_fact);
            add.close();
            ops.push(RelaxedOp {
                cost: 0,
                original: None,
            });
        }
        let consumers = if every_operator {
            // The goal operators come last, so appending them to the shared consumer rows
            // keeps every row ascending, as a transpose would.
            let extra = Rows::from_pairs(
                facts,
                (0..goal_pre.len())
                    .flat_map(|k| goal_pre.get(k).iter().map(move |&p| (p, (n + k) as u32))),
            );
            let mut consumers = Rows::new();
            for f in 0..facts {
                consumers.extend(base.consumers.get(f).iter().copied());
                consumers.extend(extra.get(f).iter().copied());
                consumers.close();
            }
            consumers
        } else {
            pre.transpose(facts)
        };
        Some(RelaxedTask {
            ops,
            facts,
            atoms,
            complements: base.complements.clone(),
            true_fact,
            goal_fact,
            progress_at_start: progress_at_start(&pre),
            pre,
            add,
            consumers,
            projection: None,
        })
    }

    /// The relaxation of the operators `kept` with `goal`, built from the operators.
    fn build(task: &GroundTask, goal: &GoalSpec, kept: &[u32]) -> Self {
        let atoms = task.atoms.len();
        let (true_fact, goal_fact) = (atoms as u32, atoms as u32 + 1);
        let negated = kept
            .iter()
            .flat_map(|&i| task.operators[i as usize].pre_neg().iter())
            .chain(goal.clauses.iter().flat_map(|(_, n)| n.iter()));
        let (complement, complements) = complement_facts(atoms, negated);
        let facts = atoms + 2 + complements.len();
        let (mut pre, mut add) = (Rows::new(), Rows::new());
        let mut ops: Vec<RelaxedOp> = Vec::with_capacity(kept.len() + goal.clauses.len());
        for &i in kept {
            let o = &task.operators[i as usize];
            push_precondition(&mut pre, o.pre_pos(), o.pre_neg(), &complement, true_fact);
            push_adds(&mut add, o, &complement);
            ops.push(RelaxedOp {
                cost: o.cost,
                original: Some(i),
            });
        }
        for (pos, neg) in &goal.clauses {
            push_precondition(&mut pre, pos, neg, &complement, true_fact);
            add.push(goal_fact);
            add.close();
            ops.push(RelaxedOp {
                cost: 0,
                original: None,
            });
        }
        // Only operators that can contribute to the goal matter to any relaxed estimate:
        // keep those adding a fact the goal needs, transitively through preconditions.
        let needed = relevant(&pre, &add, facts, goal_fact);
        let (mut kept_pre, mut kept_add) = (Rows::new(), Rows::new());
        let mut kept_ops = Vec::with_capacity(ops.len());
        for (i, op) in ops.into_iter().enumerate() {
            if needed[i] {
                kept_pre.extend(pre.get(i).iter().copied());
                kept_pre.close();
                kept_add.extend(add.get(i).iter().copied());
                kept_add.close();
                kept_ops.push(op);
            }
        }
        let consumers = kept_pre.transpose(facts);
        RelaxedTask {
            ops: kept_ops,
            facts,
            atoms,
            complements,
            true_fact,
            goal_fact,
            progress_at_start: progress_at_start(&kept_pre),
            pre: kept_pre,
            add: kept_add,
            consumers,
            projection: None,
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
    }
}

/// Complement facts for the `negated` atoms, numbered after the atoms, the always-true fact
/// and the goal fact in order of first occurrence: (complement of each atom, `u32::MAX` for
/// none; (atom, complement) pairs).
fn complement_facts<'a>(
    atoms: usize,
    negated: impl Iterator<Item = &'a u32>,
) -> (Vec<u32>, Vec<(u32, u32)>) {
    let mut complement = vec![u32::MAX; atoms];
    let mut complements = Vec::new();
    for &a in negated {
        if complement[a as usize] == u32::MAX {
            complement[a as usize] = (atoms + 2 + complements.len()) as u32;
            complements.push((a, complement[a as usize]));
        }
    }
    (complement, complements)
}

/// Appends a relaxed precondition row: the positive atoms, the complements of the negative
/// ones, or the always-true fact when there are none (so that no row is empty).
fn push_precondition(
    rows: &mut Rows,
    pos: &[u32],
    neg: &[u32],
    complement: &[u32],
    true_fact: u32,
) {
    rows.extend(pos.iter().copied());
    rows.extend(neg.iter().map(|&a| complement[a as usize]));
    if pos.is_empty() && neg.is_empty() {
        rows.push(true_fact);
    }
    rows.close();
}

/// Appends a relaxed add row: the operator's adds and the complements of its deletes.
fn push_adds(rows: &mut Rows, o: &crate::ground::Operator, complement: &[u32]) {
    rows.extend(o.add().iter().copied());
    rows.extend(
        o.del()
            .iter()
            .filter(|&&d| complement[d as usize] != u32::MAX)
            .map(|&d| complement[d as usize]),
    );
    rows.close();
}

/// The relaxation of every operator of a task without a goal, built once per task
/// ([`crate::index::TaskIndex`]): in homes pruning keeps every operator, and building this
/// before each search was a fifth of labelling.
#[derive(Debug, Clone)]
pub(crate) struct RelaxedBase {
    /// Complement fact of each atom (`u32::MAX`: none), for the atoms operators negate.
    complement: Vec<u32>,
    /// (atom, complement fact) pairs, in numbering order.
    complements: Vec<(u32, u32)>,
    /// Operator costs.
    cost: Vec<u64>,
    pre: Rows,
    add: Rows,
    /// Consumers of each fact among the operators (no goal operators).
    consumers: Rows,
}

impl RelaxedBase {
    /// The relaxation of every operator of `task`.
    pub(crate) fn new(task: &GroundTask) -> Self {
        let atoms = task.atoms.len();
        let true_fact = atoms as u32;
        let negated = task.operators.iter().flat_map(|o| o.pre_neg().iter());
        let (complement, complements) = complement_facts(atoms, negated);
        let (mut pre, mut add) = (Rows::new(), Rows::new());
        for o in &task.operators {
            push_precondition(&mut pre, o.pre_pos(), o.pre_neg(), &complement, true_fact);
            push_adds(&mut add, o, &complement);
        }
        let consumers = pre.transpose(atoms + 2 + complements.len());
        Self {
            complement,
            complements,
            cost: task.operators.iter().map(|o| o.cost).collect(),
            pre,
            add,
            consumers,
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
    /// Per operator: combined precondition cost and preconditions not yet reached, side by
    /// side (a consumer visit, the hottest step, then touches one cache line, not two).
    ops: Vec<OpProgress>,
    heap: CostQueue,
    initial: Vec<u32>,
    scratch: Vec<u32>,
    /// Operator visits so far, over every run: a measure of work that, unlike time, is the
    /// same on every machine and under any load.
    pub work: u64,
}

/// The propagation's priority queue of (cost, fact), popped in (cost, fact) order. Costs
/// below 2³² (all of them in practice) travel packed into one `u64` with the fact in the low
/// bits: half the size of a tuple and one comparison, so sifting is cheaper (the heap was
/// a seventh of evaluation time). Larger costs go to a second heap, popped only when the
/// first is empty: each holds larger costs than any in the first, and the propagations only
/// push costs at least the one last popped, so the order is the same as one heap's.
#[derive(Debug, Clone, Default)]
struct CostQueue {
    packed: BinaryHeap<Reverse<u64>>,
    large: BinaryHeap<Reverse<(u64, u32)>>,
}

impl CostQueue {
    fn clear(&mut self) {
        self.packed.clear();
        self.large.clear();
    }

    #[inline]
    fn push(&mut self, cost: u64, fact: u32) {
        if cost < 1 << 32 {
            self.packed.push(Reverse(cost << 32 | fact as u64));
        } else {
            self.large.push(Reverse((cost, fact)));
        }
    }

    #[inline]
    fn pop(&mut self) -> Option<(u64, u32)> {
        match self.packed.pop() {
            Some(Reverse(key)) => Some((key >> 32, key as u32)),
            None => self.large.pop().map(|Reverse(pair)| pair),
        }
    }
}

/// An operator's progress in a propagation.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
struct OpProgress {
    pre_cost: u64,
    unsatisfied: u32,
}

/// Each operator's progress before a propagation, for operators with preconditions `pre`.
fn progress_at_start(pre: &Rows) -> Vec<OpProgress> {
    (0..pre.len())
        .map(|o| OpProgress {
            pre_cost: 0,
            unsatisfied: pre.get(o).len() as u32,
        })
        .collect()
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

/// An exploration's buffers borrowed apart for its hot loop, so that the loop holds them
/// as slices instead of reaching each through `self`.
struct Frontier<'e> {
    fact_cost: &'e mut [u64],
    supporter: &'e mut [u32],
    ops: &'e mut [OpProgress],
    heap: &'e mut CostQueue,
    work: &'e mut u64,
}

impl Frontier<'_> {
    /// Fact `f` has its final cost `c`: count it in the operators that need it and relax the
    /// effects of those it completes (`MAX`: costs combine as hmax's, else as hadd's).
    #[inline(always)]
    fn settle<const MAX: bool>(&mut self, task: &RelaxedTask, f: u32, c: u64, costs: &[u64]) {
        let consumers = task.consumers_of(f as usize);
        *self.work += consumers.len() as u64;
        for &o in consumers {
            let o = o as usize;
            let op = &mut self.ops[o];
            op.pre_cost = if MAX {
                op.pre_cost.max(c)
            } else {
                op.pre_cost.saturating_add(c)
            };
            op.unsatisfied -= 1;
            if op.unsatisfied == 0 {
                let v = op.pre_cost.saturating_add(costs[o]);
                self.offer(task, o, v);
            }
        }
    }

    /// Offers cost `v` through operator `o` to each of its effects, queueing those it lowers.
    #[inline(always)]
    fn offer(&mut self, task: &RelaxedTask, o: usize, v: u64) {
        for &a in task.adds_of(o) {
            let a = a as usize;
            if v < self.fact_cost[a] {
                self.fact_cost[a] = v;
                self.supporter[a] = o as u32;
                self.heap.push(v, a as u32);
            }
        }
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
        match combine {
            Combine::Max => self.propagate_as::<true>(task, state, costs, stop_at_goal),
            Combine::Sum => self.propagate_as::<false>(task, state, costs, stop_at_goal),
        }
    }

    /// [`Exploration::propagate`] for one way of combining (`MAX`: hmax's, else hadd's),
    /// so that the hot loops test neither.
    fn propagate_as<const MAX: bool>(
        &mut self,
        task: &RelaxedTask,
        state: &State,
        costs: &[u64],
        stop_at_goal: bool,
    ) -> u64 {
        self.fact_cost.clear();
        self.fact_cost.resize(task.facts, INFINITE);
        self.supporter.clear();
        self.supporter.resize(task.facts, u32::MAX);
        self.ops.clear();
        self.ops.extend_from_slice(&task.progress_at_start);
        self.heap.clear();
        // The state's facts cost 0 and come first in Dijkstra order anyway: settle them
        // straight from a list (there are hundreds, counting complements) instead of the heap.
        let mut initial = std::mem::take(&mut self.initial);
        task.initial_facts_into(state, &mut initial);
        let mut frontier = self.frontier();
        for &f in &initial {
            frontier.fact_cost[f as usize] = 0;
        }
        // (The artificial goal fact is never among them: only the goal operators add it.)
        for &f in &initial {
            frontier.settle::<MAX>(task, f, 0, costs);
        }
        while let Some((c, f)) = frontier.heap.pop() {
            if c > frontier.fact_cost[f as usize] {
                continue;
            }
            if stop_at_goal && f == task.goal_fact {
                break;
            }
            frontier.settle::<MAX>(task, f, c, costs);
        }
        self.initial = initial;
        self.fact_cost[task.goal_fact as usize]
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
            let v = self.ops[o].pre_cost.saturating_add(costs[o]);
            self.relax_effects(task, o, v);
        }
        let mut chosen = std::mem::take(&mut self.scratch);
        while let Some((c, f)) = self.heap.pop() {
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
                if new_max < self.ops[o].pre_cost {
                    self.ops[o].pre_cost = new_max;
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
        self.frontier().offer(task, o, v);
    }

    /// The buffers of the hot loops, borrowed apart.
    fn frontier(&mut self) -> Frontier<'_> {
        Frontier {
            fact_cost: &mut self.fact_cost,
            supporter: &mut self.supporter,
            ops: &mut self.ops,
            heap: &mut self.heap,
            work: &mut self.work,
        }
    }

    /// Whether operator `o` became applicable in the last run.
    pub fn reached(&self, o: usize) -> bool {
        self.ops[o].unsatisfied == 0
    }

    /// Operator `o`'s combined precondition cost in the last run.
    pub fn op_pre_cost(&self, o: usize) -> u64 {
        self.ops[o].pre_cost
    }
}

/// Which operators add a fact needed for `goal_fact`, transitively through preconditions
/// (backward relevance); dropping the others changes no hmax, hadd, FF or LM-cut value.
fn relevant(pre: &Rows, add: &Rows, facts: usize, goal_fact: u32) -> Vec<bool> {
    let producers = add.transpose(facts);
    let mut fact_needed = vec![false; facts];
    let mut op_needed = vec![false; pre.len()];
    fact_needed[goal_fact as usize] = true;
    let mut stack = vec![goal_fact];
    while let Some(f) = stack.pop() {
        for &o in producers.get(f as usize) {
            if !std::mem::replace(&mut op_needed[o as usize], true) {
                for &p in pre.get(o as usize) {
                    if !std::mem::replace(&mut fact_needed[p as usize], true) {
                        stack.push(p);
                    }
                }
            }
        }
    }
    op_needed
}

#[cfg(test)]
mod tests {
    use super::{CostQueue, RelaxedTask};
    use crate::ground::GroundTask;
    use crate::pddl::{parse_domain, parse_problem};
    use crate::world::EnvPlanner;
    use foresight_world::home::{self, HomeSettings};
    use foresight_world::restaurant::{self, LayoutSource, RestaurantSettings};

    /// The relaxation from the shared index equals the one built from the operators, for
    /// every task goal of a home and a restaurant (both with and without the relevance pass
    /// dropping operators).
    #[test]
    fn shared_relaxation_equals_the_one_built_per_goal() {
        let envs = [
            home::generate(5, HomeSettings { rooms: Some(4) }).unwrap(),
            restaurant::generate(5, RestaurantSettings::default(), LayoutSource::Procedural)
                .unwrap(),
        ];
        let (mut every_operator, mut fewer) = (0, 0);
        for env in &envs {
            let mut planner = EnvPlanner::new(env).unwrap();
            let goals: Vec<_> = env
                .tasks
                .tasks
                .iter()
                .map(|t| planner.goal(env, &t.task.goal).unwrap())
                .collect();
            let task = &planner.task;
            let all: Vec<u32> = (0..task.operators.len() as u32).collect();
            for goal in &goals {
                let built = RelaxedTask::build(task, goal, &all);
                if let Some(shared) = RelaxedTask::from_index(task, goal) {
                    assert_eq!(shared, built);
                    if shared.ops.len() == task.operators.len() + goal.clauses.len() {
                        every_operator += 1;
                    } else {
                        fewer += 1;
                    }
                }
                assert_eq!(RelaxedTask::with_operators(task, goal, &all), built);
            }
        }
        assert!(every_operator > 0 && fewer > 0, "{every_operator} {fewer}");
    }

    /// A goal negating an atom no operator negates needs a complement fact of its own: the
    /// relaxation is then built per goal, and still right.
    #[test]
    fn goal_only_negations_fall_back_to_building() {
        let domain = parse_domain(
            "d.pddl",
            "(define (domain d) (:requirements :strips :negative-preconditions)
               (:predicates (p) (q))
               (:action set-p :parameters () :precondition (q) :effect (p))
               (:action clear-q :parameters () :precondition (p) :effect (not (q))))",
        )
        .unwrap();
        let problem = parse_problem(
            "p.pddl",
            "(define (problem p) (:domain d) (:init (q)) (:goal (and (p) (not (q)))))",
        )
        .unwrap();
        let mut task = GroundTask::new(&domain, &problem).unwrap();
        let goal = task.goal(&problem.goal).unwrap();
        let all: Vec<u32> = (0..task.operators.len() as u32).collect();
        assert!(RelaxedTask::from_index(&task, &goal).is_none());
        let relaxed = RelaxedTask::with_operators(&task, &goal, &all);
        assert_eq!(relaxed, RelaxedTask::build(&task, &goal, &all));
        assert_eq!(relaxed.complements.len(), 1);
    }

    proptest::proptest! {
        /// Against one binary heap of (cost, fact): the same pops, in the same order, for any
        /// pushes that never go below the cost last popped (each step pushes `last + delta`
        /// for every delta, then pops `pops` entries), costs on both sides of 2³² and near
        /// 2⁶⁴ included.
        #[test]
        fn cost_queue_pops_what_a_binary_heap_pops(
            steps in proptest::collection::vec(
                (proptest::collection::vec((0u64..2000, 0u32..50), 0..8), 0usize..6), 1..40),
            high in proptest::bool::ANY,
        ) {
            use std::cmp::Reverse;
            let mut q = CostQueue::default();
            let mut reference = std::collections::BinaryHeap::new();
            let base = if high { u64::MAX - 100_000 } else { (1 << 32) - 20_000 };
            let mut last = base;
            let mut spread = 1u64;
            for (pushes, pops) in steps {
                for (delta, fact) in pushes {
                    // Deltas of every size: small, and spread over many bits.
                    let cost = last.saturating_add(delta.wrapping_mul(spread) % 50_000);
                    spread = spread.wrapping_mul(7).max(1) % 1_000_003;
                    q.push(cost, fact);
                    reference.push(Reverse((cost, fact)));
                }
                for _ in 0..pops {
                    let expected = reference.pop().map(|Reverse(x)| x);
                    proptest::prop_assert_eq!(q.pop(), expected);
                    if let Some((c, _)) = expected {
                        last = c;
                    }
                }
            }
            while let Some(Reverse(x)) = reference.pop() {
                proptest::prop_assert_eq!(q.pop(), Some(x));
            }
            proptest::prop_assert_eq!(q.pop(), None);
        }
    }

    /// Packed and large costs come out in (cost, fact) order, as one binary heap's would,
    /// when pushes never go below the cost last popped (as in the propagations).
    #[test]
    fn cost_queue_pops_in_cost_then_fact_order() {
        let mut q = CostQueue::default();
        let big = 1u64 << 32;
        for (c, f) in [
            (5, 9),
            (big + 1, 0),
            (5, 2),
            (0, 7),
            (big, 3),
            (u64::MAX - 1, 1),
        ] {
            q.push(c, f);
        }
        let mut out = vec![q.pop().unwrap()];
        q.push(3, 4);
        q.push(big, 1);
        while let Some(x) = q.pop() {
            out.push(x);
        }
        assert_eq!(
            out,
            [
                (0, 7),
                (3, 4),
                (5, 2),
                (5, 9),
                (big, 1),
                (big, 3),
                (big + 1, 0),
                (u64::MAX - 1, 1)
            ]
        );
        q.push(1, 1);
        q.clear();
        assert_eq!(q.pop(), None);
    }
}
