//! Compactions of a relaxed task: parameter projection (exact) and leaving predicates out
//! (coarser).
//!
//! Parameter projection: an operator parameter that none of the operator's relaxed effects
//! mentions only has to be bound to *some* object: `pour ?i ?j ?c ?x` adds `filled ?j ?x`
//! and `empty ?i`, so its location `?c` matters only through `robot-at ?c` and `at ?j ?c`.
//! The operators that differ only in such a parameter (same schema, same other arguments,
//! same cost, same other preconditions and effects) become one operator whose precondition
//! is a new fact Q = ∃c (robot-at c ∧ at j c), reached by one zero-cost operator per object.
//! Pouring in a 31-location restaurant drops from 30,360 operators to about 1,700.
//!
//! Every relaxed plan of either task maps to one of the other at the same cost (an original
//! operator is its projection plus one zero-cost operator reaching Q; a projection with Q's
//! operator for object c is the original for c), so h⁺ is unchanged and hmax and hadd are
//! exactly the same (`min_c max(a_c, b) = max(min_c a_c, b)`, and the same with sums);
//! LM-cut on the compacted task stays admissible. FF's helpful actions for a projected
//! operator are the grounded operators it stands for that apply in the state.
//!
//! Leaving predicates out ([`RelaxedTask::without_predicates`]) drops their atoms from the
//! relaxation and merges the operators left alike: homes' load counters.
use super::{progress_at_start, RelaxedOp, RelaxedTask};
use crate::ground::{GoalSpec, GroundTask};
use crate::hash::{FastMap, FastSet, WordHasher};
use crate::rows::Rows;
use std::collections::HashMap;
use std::hash::Hasher;
use std::sync::Arc;

/// Stands for a projected argument, and for "no schema" (goal and Q operators).
const NONE: u32 = u32::MAX;

/// An operator while projecting: schema, arguments (`NONE` once projected), cost, sorted
/// preconditions and effects (the three lists in one allocation: a 31-location restaurant
/// has 36,000 operators, and allocations were most of the projection's time).
#[derive(Debug, Clone)]
struct Op {
    action: u32,
    cost: u64,
    original: Option<u32>,
    /// Its index in the task being projected (`NONE` for a Q operator, which stands for
    /// none).
    me: u32,
    /// The operators of the task being projected that this one stands for, once merged;
    /// empty before (standing for itself alone).
    members: Vec<u32>,
    /// Arguments, preconditions, effects.
    lists: Vec<u32>,
    n_args: u32,
    n_pre: u32,
}

impl Op {
    /// An operator with these arguments, preconditions and effects (sorted here).
    fn new(
        action: u32,
        cost: u64,
        original: Option<u32>,
        me: u32,
        args: &[u32],
        pre: &[u32],
        add: &[u32],
    ) -> Self {
        let mut lists = Vec::with_capacity(args.len() + pre.len() + add.len());
        lists.extend_from_slice(args);
        lists.extend_from_slice(pre);
        lists.extend_from_slice(add);
        let (n_args, n_pre) = (args.len(), pre.len());
        lists[n_args..n_args + n_pre].sort_unstable();
        lists[n_args + n_pre..].sort_unstable();
        Op {
            action,
            cost,
            original,
            me,
            members: Vec::new(),
            lists,
            n_args: n_args as u32,
            n_pre: n_pre as u32,
        }
    }

    fn args(&self) -> &[u32] {
        &self.lists[..self.n_args as usize]
    }

    fn pre(&self) -> &[u32] {
        &self.lists[self.n_args as usize..(self.n_args + self.n_pre) as usize]
    }

    fn add(&self) -> &[u32] {
        &self.lists[(self.n_args + self.n_pre) as usize..]
    }

    /// Replaces the preconditions by `pre` (sorted here).
    fn set_pre(&mut self, pre: &[u32]) {
        let (a, p) = (self.n_args as usize, self.n_pre as usize);
        let add_len = self.lists.len() - a - p;
        let mut lists = Vec::with_capacity(a + pre.len() + add_len);
        lists.extend_from_slice(&self.lists[..a]);
        lists.extend_from_slice(pre);
        lists.extend_from_slice(&self.lists[a + p..]);
        lists[a..a + pre.len()].sort_unstable();
        self.lists = lists;
        self.n_pre = pre.len() as u32;
    }

    /// The operators this one stands for.
    fn stands_for(&self) -> &[u32] {
        if self.members.is_empty() && self.me != NONE {
            std::slice::from_ref(&self.me)
        } else {
            &self.members
        }
    }

    /// Takes in the operators `other` stands for.
    fn absorb(&mut self, other: &Op) {
        if self.members.is_empty() && self.me != NONE {
            self.members.push(self.me);
        }
        self.members.extend_from_slice(other.stands_for());
    }
}

/// What FF needs to name helpful actions on a projected task: the operators each projected
/// operator stands for, with their preconditions (over the same facts, which the projection
/// only extends).
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct Projection {
    /// Per operator of the projected task: indices into `member_pre` / `member_original`.
    members: Rows,
    /// Shared with the projections cut from a task's [`ProjectedBase`].
    member_pre: Arc<Rows>,
    member_original: Arc<Vec<Option<u32>>>,
}

impl Projection {
    /// The grounded operators that operator `o` stands for.
    pub(crate) fn originals(&self, o: usize) -> impl Iterator<Item = u32> + '_ {
        self.members
            .get(o)
            .iter()
            .filter_map(move |&m| self.member_original[m as usize])
    }

    /// The grounded operators that operator `o` stands for whose preconditions all have cost
    /// 0 in `fact_cost` (true in the evaluated state).
    pub(crate) fn applicable_members<'a>(
        &'a self,
        o: usize,
        fact_cost: &'a [u64],
    ) -> impl Iterator<Item = u32> + 'a {
        self.members.get(o).iter().filter_map(move |&m| {
            let m = m as usize;
            let true_now = self
                .member_pre
                .get(m)
                .iter()
                .all(|&p| fact_cost[p as usize] == 0);
            self.member_original[m].filter(|_| true_now)
        })
    }
}

/// An operator left by [`RelaxedTask::without_predicates`]: preconditions, effects, cost and
/// the operators it stands for.
type Merged = (Vec<u32>, Vec<u32>, u64, Vec<u32>);

/// Preconditions mentioning a projected object, as (predicate, arguments with the object
/// replaced by `NONE`) sorted, one after another: predicate, number of arguments, arguments.
type Shape = Vec<u32>;

/// Writes into `shape` the [`Shape`] of `op`'s preconditions that mention `p`
/// (`entries` and `args` are scratch buffers).
fn shape_of(
    op: &Op,
    p: u32,
    fact_args: &[&[u32]],
    fact_predicate: &[u32],
    entries: &mut Vec<(u32, u32, u32)>,
    args: &mut Vec<u32>,
    shape: &mut Shape,
) {
    entries.clear();
    args.clear();
    for &f in op.pre() {
        let of_f = fact_args.get(f as usize).copied().unwrap_or(&[]);
        if of_f.contains(&p) {
            let start = args.len() as u32;
            args.extend(of_f.iter().map(|&a| if a == p { NONE } else { a }));
            entries.push((fact_predicate[f as usize], start, of_f.len() as u32));
        }
    }
    let slice = |&(_, start, len): &(u32, u32, u32)| &args[start as usize..(start + len) as usize];
    entries.sort_unstable_by(|x, y| x.0.cmp(&y.0).then_with(|| slice(x).cmp(slice(y))));
    shape.clear();
    for e in entries.iter() {
        shape.push(e.0);
        shape.push(e.2);
        shape.extend_from_slice(slice(e));
    }
}

/// Whether operators `a` (projecting object `p` at position `k`) and `b` (object `q`, same
/// position) agree in everything but that object and the preconditions mentioning it: schema,
/// cost, other arguments, effects, other preconditions.
fn same_but_for(a: &Op, p: u32, b: &Op, q: u32, k: usize, fact_args: &[&[u32]]) -> bool {
    let mentions = |f: &u32, x: u32| {
        fact_args
            .get(*f as usize)
            .is_some_and(|args| args.contains(&x))
    };
    a.action == b.action
        && a.cost == b.cost
        && a.n_args == b.n_args
        && a.args()
            .iter()
            .zip(b.args())
            .enumerate()
            .all(|(j, (x, y))| j == k || x == y)
        && a.add() == b.add()
        && a.pre()
            .iter()
            .filter(|f| !mentions(f, p))
            .eq(b.pre().iter().filter(|f| !mentions(f, q)))
}

impl RelaxedTask {
    /// This task with every parameter that no effect mentions projected (module comment);
    /// the same hmax values and relaxed plan costs, usually far fewer operators.
    pub fn factored(&self, task: &GroundTask) -> RelaxedTask {
        self.projection_of(task).unwrap_or_else(|| self.clone())
    }

    /// [`RelaxedTask::factored`], or `None` when a first pass over hashes finds that it could
    /// not merge a tenth of the operators (homes: only moves of equal length differ in a
    /// parameter no effect mentions).
    pub fn projection_of(&self, task: &GroundTask) -> Option<RelaxedTask> {
        if self.projection.is_some() {
            // Already stands for another task's operators (one level of members only).
            return None;
        }
        self.projection_of_worth(task).then(|| self.project(task))
    }

    /// Whether a first pass over hashes finds that projecting would merge at least a tenth
    /// of the operators.
    fn projection_of_worth(&self, task: &GroundTask) -> bool {
        let args_of = |f: u32| -> &[u32] {
            self.atom_of_fact(f as usize)
                .map_or(&[], |a| task.atoms[a].1.as_slice())
        };
        // Operators that differ only in a parameter no effect mentions, by schema, other
        // arguments, cost and effects (hashed; collisions only overestimate): those the
        // projection could merge. It does not pay below a tenth of the operators (homes: a
        // few moves of equal length).
        let mut counts: FastMap<u64, u32> = FastMap::default();
        let mut mergeable = 0usize;
        for o in 0..self.ops.len() {
            let Some(i) = self.ops[o].original else {
                continue;
            };
            let op = &task.operators[i as usize];
            for (k, p) in op.args().iter().enumerate() {
                let candidate = !op.args()[..k].contains(p)
                    && !op.args()[k + 1..].contains(p)
                    && !self.adds_of(o).iter().any(|&f| args_of(f).contains(p));
                if !candidate {
                    continue;
                }
                let mut h = WordHasher::default();
                h.write_usize(k);
                // The schema by its name's length and first bytes: enough to tell a
                // domain's actions apart, and collisions only overestimate.
                let name = op.action.as_bytes();
                h.write_usize(name.len());
                h.write(&name[..name.len().min(8)]);
                for (j, &a) in op.args().iter().enumerate() {
                    h.write_u32(if j == k { NONE } else { a });
                }
                h.write_u64(self.ops[o].cost);
                let mut adds = 0u64;
                for &f in self.adds_of(o) {
                    // Order-free: the rows are not sorted.
                    adds = adds.wrapping_add((f as u64 + 1).wrapping_mul(0x9e37_79b9_7f4a_7c15));
                }
                h.write_u64(adds);
                let seen = counts.entry(h.finish()).or_default();
                mergeable += usize::from(*seen > 0);
                *seen += 1;
            }
        }
        mergeable * 10 >= self.ops.len()
    }

    /// The atom fact `f` stands for: itself, or the atom a complement fact negates; `None`
    /// for the always-true, goal and Q facts.
    fn atom_of_fact(&self, f: usize) -> Option<usize> {
        let first_complement = self.atoms + 2;
        if f < self.atoms {
            Some(f)
        } else if f >= first_complement && f < first_complement + self.complements.len() {
            Some(self.complements[f - first_complement].0 as usize)
        } else {
            None
        }
    }

    /// This task without the atoms of `predicates` (and their complements), except those
    /// with an argument among the objects `sparing` (ascending): a coarser relaxation, so
    /// hadd and FF are faster and less informed, and hmax and LM-cut would stay admissible.
    /// Operators left alike are merged (FF's helpful actions are then those of the
    /// operators merged that apply), operators left without effects are dropped. Homes'
    /// container load counters make every pick and place seven operators, one per load;
    /// sparing the goal's containers keeps what FF needs to see that a full one must be
    /// emptied first.
    pub fn without_predicates(
        &self,
        task: &GroundTask,
        predicates: &[String],
        sparing: &[u32],
    ) -> RelaxedTask {
        let dropped: Vec<bool> = (0..self.facts)
            .map(|f| {
                self.atom_of_fact(f).is_some_and(|a| {
                    let (predicate, args) = &task.atoms[a];
                    predicates.contains(predicate)
                        && !args.iter().any(|o| sparing.binary_search(o).is_ok())
                })
            })
            .collect();
        // Operators left alike, found by a hash of (preconditions, effects, cost) and checked
        // against the operators kept under it (no key is cloned).
        let mut merged: FastMap<u64, Vec<usize>> = FastMap::default();
        // Per kept operator: preconditions, effects, cost and the operators it stands for.
        let mut kept: Vec<Merged> = Vec::new();
        let (mut pre, mut add) = (Vec::new(), Vec::new());
        let kept_into = |facts: &[u32], into: &mut Vec<u32>| {
            into.clear();
            into.extend(facts.iter().copied().filter(|&f| !dropped[f as usize]));
        };
        for o in 0..self.ops.len() {
            kept_into(self.adds_of(o), &mut add);
            if add.is_empty() {
                continue;
            }
            kept_into(self.pre_of(o), &mut pre);
            if pre.is_empty() {
                pre.push(self.true_fact);
            }
            pre.sort_unstable();
            add.sort_unstable();
            let cost = self.ops[o].cost;
            let mut h = WordHasher::default();
            h.write_u64(cost);
            h.write_usize(pre.len());
            pre.iter().for_each(|&f| h.write_u32(f));
            add.iter().for_each(|&f| h.write_u32(f));
            let same = merged.entry(h.finish()).or_default();
            match same
                .iter()
                .find(|&&k| kept[k].0 == pre && kept[k].1 == add && kept[k].2 == cost)
            {
                Some(&k) => kept[k].3.push(o as u32),
                None => {
                    same.push(kept.len());
                    kept.push((pre.clone(), add.clone(), cost, vec![o as u32]));
                }
            }
        }
        let (mut pre, mut add, mut members) = (Rows::new(), Rows::new(), Rows::new());
        let mut ops = Vec::with_capacity(kept.len());
        for (p, a, cost, stands_for) in kept {
            pre.extend(p);
            pre.close();
            add.extend(a);
            add.close();
            let original = match stands_for.as_slice() {
                [only] => self.ops[*only as usize].original,
                _ => None,
            };
            if original.is_none() {
                members.extend(stands_for);
            }
            members.close();
            ops.push(RelaxedOp { cost, original });
        }
        self.standing_for(ops, self.facts, pre, add, members)
    }

    fn project(&self, task: &GroundTask) -> RelaxedTask {
        self.project_naming_q_objects(task).0
    }

    /// [`RelaxedTask::project`], and per operator of the projection the object a Q
    /// operator reaches its fact for (`NONE` for the other operators).
    fn project_naming_q_objects(&self, task: &GroundTask) -> (RelaxedTask, Vec<u32>) {
        let atoms = self.atoms;
        let mut predicates: HashMap<&str, u32> = HashMap::new();
        // Predicate of each fact (complements flagged by the top bit) and its arguments;
        // the always-true, goal and Q facts have none.
        let mut fact_predicate = Vec::with_capacity(self.facts);
        let mut fact_args: Vec<&[u32]> = Vec::with_capacity(self.facts);
        for f in 0..self.facts {
            let flag = if f < atoms { 0 } else { 1 << 31 };
            match self.atom_of_fact(f) {
                Some(a) => {
                    let (name, args) = &task.atoms[a];
                    let next = predicates.len() as u32;
                    fact_predicate.push(*predicates.entry(name.as_str()).or_insert(next) | flag);
                    fact_args.push(args.as_slice());
                }
                None => {
                    fact_predicate.push(NONE);
                    fact_args.push(&[]);
                }
            }
        }
        let mut actions: HashMap<&str, u32> = HashMap::new();
        let mut ops: Vec<Op> = (0..self.ops.len())
            .map(|o| {
                let (action, args) = match self.ops[o].original {
                    Some(i) => {
                        let op = &task.operators[i as usize];
                        let next = actions.len() as u32;
                        let id = *actions.entry(&*op.action).or_insert(next);
                        (id, op.args())
                    }
                    None => (NONE, &[][..]),
                };
                let (cost, original) = (self.ops[o].cost, self.ops[o].original);
                Op::new(
                    action,
                    cost,
                    original,
                    o as u32,
                    args,
                    self.pre_of(o),
                    self.adds_of(o),
                )
            })
            .collect();
        let arity = ops.iter().map(|o| o.args().len()).max().unwrap_or(0);
        // Q facts, by the preconditions they stand for (`NONE` for the projected object) and the
        // objects they range over.
        let mut q_facts: FastMap<(Shape, Vec<u32>), u32> = FastMap::default();
        let mut q_reached_by: FastSet<(u32, u32)> = FastSet::default();
        let mut facts = self.facts;
        let mut q_ops: Vec<Op> = Vec::new();
        // Reused buffers of an operator's shape: (predicate, start, length) over `shape_args`.
        let mut entries: Vec<(u32, u32, u32)> = Vec::new();
        let mut shape_args: Vec<u32> = Vec::new();
        let mut shape: Shape = Vec::new();
        let mut scratch: Vec<u32> = Vec::new();
        for k in 0..arity {
            // Groups by a hash of their key (schema, other arguments, cost, preconditions
            // not mentioning the object, effects, shape), each checked against the group's
            // first member: no key is built per operator (building them was most of the
            // projection's time, in allocations).
            let mut by_hash: FastMap<u64, Vec<usize>> = FastMap::default();
            // Per group: its Q shape and members (operator, projected object).
            let mut members: Vec<(Shape, Vec<(usize, u32)>)> = Vec::new();
            let mut group_of: Vec<usize> = vec![NONE as usize; ops.len()];
            for (i, op) in ops.iter().enumerate() {
                let Some(&p) = op.args().get(k) else {
                    continue;
                };
                let mentions = |f: &u32| fact_args.get(*f as usize).is_some_and(|a| a.contains(&p));
                let elsewhere = op.args().iter().enumerate().any(|(j, &a)| j != k && a == p);
                if p == NONE || op.action == NONE || elsewhere || op.add().iter().any(mentions) {
                    continue;
                }
                shape_of(
                    op,
                    p,
                    &fact_args,
                    &fact_predicate,
                    &mut entries,
                    &mut shape_args,
                    &mut shape,
                );
                let mut h = WordHasher::default();
                h.write_u32(op.action);
                for (j, &a) in op.args().iter().enumerate() {
                    h.write_u32(if j == k { NONE } else { a });
                }
                h.write_u64(op.cost);
                for &f in op.pre().iter().filter(|f| !mentions(f)) {
                    h.write_u32(f);
                }
                h.write_u32(NONE);
                op.add().iter().for_each(|&f| h.write_u32(f));
                h.write_u32(NONE);
                shape.iter().for_each(|&x| h.write_u32(x));
                let same_hash = by_hash.entry(h.finish()).or_default();
                let found = same_hash.iter().copied().find(|&g| {
                    let (rep_shape, rep_members) = &members[g];
                    let (r, rp) = rep_members[0];
                    *rep_shape == shape && same_but_for(op, p, &ops[r], rp, k, &fact_args)
                });
                let g = found.unwrap_or_else(|| {
                    members.push((shape.clone(), Vec::new()));
                    same_hash.push(members.len() - 1);
                    members.len() - 1
                });
                members[g].1.push((i, p));
                group_of[i] = g;
            }
            // A Q fact stands for its shape over exactly its group's objects (a group with
            // fewer objects must not reach it through another's). A group is projected when
            // its Q is shared with another group, or needs none: otherwise projecting only
            // adds an operator (moves of one length from several places).
            let objects: Vec<Vec<u32>> = members
                .iter()
                .map(|(_, group)| {
                    let mut objects: Vec<u32> = group.iter().map(|&(_, p)| p).collect();
                    objects.sort_unstable();
                    objects
                })
                .collect();
            let mut sharing: FastMap<(&Shape, &[u32]), usize> = FastMap::default();
            for ((shape, group), objects) in members.iter().zip(&objects) {
                if group.len() >= 2 {
                    *sharing.entry((shape, objects)).or_default() += 1;
                }
            }
            let projected: Vec<bool> = members
                .iter()
                .zip(&objects)
                .map(|((shape, group), objects)| {
                    group.len() >= 2 && (shape.is_empty() || sharing[&(shape, &objects[..])] >= 2)
                })
                .collect();
            drop(sharing);
            if !projected.contains(&true) {
                continue;
            }
            // In place, then compacted: a fresh vector of 36,000 operators per position was
            // megabytes of page faults.
            let mut emitted_at = vec![usize::MAX; members.len()];
            let mut q_of_group = vec![NONE; members.len()];
            let mut kept = vec![true; ops.len()];
            for i in 0..ops.len() {
                let g = group_of[i];
                if g == NONE as usize || !projected[g] {
                    continue;
                }
                let p = ops[i].args()[k];
                let mentions = |f: &u32| fact_args.get(*f as usize).is_some_and(|a| a.contains(&p));
                let (shape, _) = &members[g];
                let mut q = None;
                if !shape.is_empty() {
                    // Looked up once per group (its members share it).
                    if q_of_group[g] == NONE {
                        q_of_group[g] = *q_facts
                            .entry((shape.clone(), objects[g].clone()))
                            .or_insert_with(|| {
                                facts += 1;
                                (facts - 1) as u32
                            });
                    }
                    let id = q_of_group[g];
                    if q_reached_by.insert((id, p)) {
                        scratch.clear();
                        scratch.extend(ops[i].pre().iter().copied().filter(|f| mentions(f)));
                        // Its object as its one argument ([`ProjectedBase`] reads it).
                        q_ops.push(Op::new(NONE, 0, None, NONE, &[p], &scratch, &[id]));
                    }
                    q = Some(id);
                }
                // The group's first member becomes its projection; the others go, leaving it
                // the operators they stood for.
                if emitted_at[g] != usize::MAX {
                    let (before, from_i) = ops.split_at_mut(i);
                    before[emitted_at[g]].absorb(&from_i[0]);
                    kept[i] = false;
                } else {
                    emitted_at[g] = i;
                    let op = &mut ops[i];
                    scratch.clear();
                    scratch.extend(op.pre().iter().copied().filter(|f| !mentions(f)));
                    scratch.extend(q);
                    if scratch.is_empty() {
                        scratch.push(self.true_fact);
                    }
                    op.set_pre(&scratch);
                    op.lists[k] = NONE;
                    op.original = None;
                }
            }
            let mut i = 0;
            ops.retain(|_| {
                i += 1;
                kept[i - 1]
            });
        }
        ops.extend(q_ops);
        let (mut pre, mut add) = (Rows::new(), Rows::new());
        let mut members = Rows::new();
        let mut relaxed_ops = Vec::with_capacity(ops.len());
        let mut q_objects = Vec::with_capacity(ops.len());
        for op in ops {
            let is_q = op.action == NONE && op.original.is_none() && op.me == NONE;
            q_objects.push(if is_q { op.args()[0] } else { NONE });
            if op.original.is_none() {
                members.extend(op.stands_for().iter().copied());
            }
            members.close();
            pre.extend(op.pre().iter().copied());
            pre.close();
            add.extend(op.add().iter().copied());
            add.close();
            relaxed_ops.push(RelaxedOp {
                cost: op.cost,
                original: op.original,
            });
        }
        (
            self.standing_for(relaxed_ops, facts, pre, add, members),
            q_objects,
        )
    }

    /// A task over this one's facts (and `facts - self.facts` new ones) whose operators
    /// stand for this one's: `members` per operator, empty where it keeps its `original`.
    fn standing_for(
        &self,
        ops: Vec<RelaxedOp>,
        facts: usize,
        pre: Rows,
        add: Rows,
        members: Rows,
    ) -> RelaxedTask {
        RelaxedTask {
            ops,
            facts,
            atoms: self.atoms,
            complements: self.complements.clone(),
            true_fact: self.true_fact,
            goal_fact: self.goal_fact,
            progress_at_start: progress_at_start(&pre),
            consumers: pre.transpose(facts),
            pre,
            add,
            projection: Some(Box::new(Projection {
                members,
                member_pre: Arc::new(self.pre.clone()),
                member_original: Arc::new(self.ops.iter().map(|o| o.original).collect()),
            })),
        }
    }
}

/// The parameter projection of every operator of a task, without a goal: built once per task
/// ([`crate::index::TaskIndex::projected`]) so that a search cuts its own projection from it
/// ([`RelaxedTask::projection_for`]) instead of projecting its relaxation again. Projecting
/// a 31-location restaurant's 36,000 operators took 17-32 ms, most of a search of a clean
/// or serve-water task there.
#[derive(Debug, Clone)]
pub(crate) struct ProjectedBase {
    /// The projection (no goal operators; its projection's members are grounded operators).
    task: RelaxedTask,
    /// For each fact, the operators of `task` adding it.
    producers: Rows,
    /// Per operator of `task`, the object a Q operator reaches its fact for (`NONE` for the
    /// others).
    q_object: Vec<u32>,
}

impl ProjectedBase {
    /// The projection of every operator of `task`; `None` where it merges less than a tenth
    /// of them.
    pub(crate) fn new(task: &GroundTask) -> Option<Self> {
        let base = task.index().relaxed(task);
        let atoms = task.atoms.len();
        // Only projected, never explored: no consumers or starting progress needed.
        let every = RelaxedTask {
            ops: base
                .cost
                .iter()
                .enumerate()
                .map(|(i, &cost)| RelaxedOp {
                    cost,
                    original: Some(i as u32),
                })
                .collect(),
            facts: atoms + 2 + base.complements.len(),
            atoms,
            complements: base.complements.clone(),
            true_fact: atoms as u32,
            goal_fact: atoms as u32 + 1,
            progress_at_start: Vec::new(),
            pre: base.pre.clone(),
            add: base.add.clone(),
            consumers: Rows::new(),
            projection: None,
        };
        // Projected straight away: the hash pass of `projection_of_worth` took a fifth as
        // long as projecting a 31-location restaurant, where projecting always pays. Only
        // searches without relaxation changes (not homes') come here.
        let (projected, q_object) = every.project_naming_q_objects(task);
        if projected.ops.len() * 10 > every.ops.len() * 9 {
            return None;
        }
        Some(Self {
            producers: projected.add.transpose(projected.facts),
            task: projected,
            q_object,
        })
    }
}

impl RelaxedTask {
    /// The parameter projection of the relaxation that [`RelaxedTask::with_operators`] gives
    /// for `goal` and the operators `pruning` keeps, cut from the task's projection of every
    /// operator: the same hmax, hadd and FF values and helpful actions (pruning leaves out
    /// every operator of its objects, so a projected operator keeps the members and a Q
    /// fact the objects that are left), an admissible LM-cut. Also the number of operators
    /// of that relaxation before projecting. `None` where the task has no worthwhile
    /// projection or the goal negates an atom that no operator does.
    pub(crate) fn projection_for(
        task: &GroundTask,
        goal: &GoalSpec,
        pruning: &crate::prune::Pruning,
    ) -> Option<(RelaxedTask, usize)> {
        let index = task.index();
        let base = index.projected(task)?;
        let complement = &index.relaxed(task).complement;
        if goal
            .clauses
            .iter()
            .flat_map(|(_, n)| n.iter())
            .any(|&a| complement[a as usize] == u32::MAX)
        {
            return None;
        }
        let t = &base.task;
        let projection = t.projection.as_ref()?;
        let mut kept = vec![false; task.operators.len()];
        for &o in &pruning.kept {
            kept[o as usize] = true;
        }
        let mut removed = vec![false; task.objects.len()];
        for &o in &pruning.removed_objects {
            removed[o as usize] = true;
        }
        let kept_member =
            |m: u32| projection.member_original[m as usize].is_some_and(|g| kept[g as usize]);
        let n = t.ops.len();
        let alive: Vec<bool> = (0..n)
            .map(|o| match t.ops[o].original {
                Some(g) => kept[g as usize],
                None if base.q_object[o] != NONE => !removed[base.q_object[o] as usize],
                None => projection.members.get(o).iter().any(|&m| kept_member(m)),
            })
            .collect();
        let mut goal_pre = Rows::new();
        for (pos, neg) in &goal.clauses {
            super::push_precondition(&mut goal_pre, pos, neg, complement, t.true_fact);
        }
        // Backward relevance from the goal, as every relaxation of a search has it.
        let mut fact_needed = vec![false; t.facts];
        let mut op_needed = vec![false; n];
        let mut stack: Vec<u32> = Vec::new();
        for k in 0..goal_pre.len() {
            for &p in goal_pre.get(k) {
                if !std::mem::replace(&mut fact_needed[p as usize], true) {
                    stack.push(p);
                }
            }
        }
        while let Some(f) = stack.pop() {
            for &o in base.producers.get(f as usize) {
                let o = o as usize;
                if alive[o] && !std::mem::replace(&mut op_needed[o], true) {
                    for &p in t.pre_of(o) {
                        if !std::mem::replace(&mut fact_needed[p as usize], true) {
                            stack.push(p);
                        }
                    }
                }
            }
        }
        let (mut pre, mut add, mut members) = (Rows::new(), Rows::new(), Rows::new());
        let mut ops = Vec::new();
        // Operators of the relaxation before projecting: the grounded ones kept, and the goal's.
        let mut unprojected = goal_pre.len();
        for o in (0..n).filter(|&o| op_needed[o]) {
            pre.extend(t.pre_of(o).iter().copied());
            pre.close();
            add.extend(t.adds_of(o).iter().copied());
            add.close();
            if t.ops[o].original.is_some() {
                unprojected += 1;
            } else {
                let before = members.items_len();
                members.extend(
                    projection
                        .members
                        .get(o)
                        .iter()
                        .copied()
                        .filter(|&m| kept_member(m)),
                );
                unprojected += members.items_len() - before;
            }
            members.close();
            ops.push(t.ops[o].clone());
        }
        for k in 0..goal_pre.len() {
            pre.extend(goal_pre.get(k).iter().copied());
            pre.close();
            add.push(t.goal_fact);
            add.close();
            members.close();
            ops.push(RelaxedOp {
                cost: 0,
                original: None,
            });
        }
        let relaxed = RelaxedTask {
            ops,
            facts: t.facts,
            atoms: t.atoms,
            complements: t.complements.clone(),
            true_fact: t.true_fact,
            goal_fact: t.goal_fact,
            progress_at_start: progress_at_start(&pre),
            consumers: pre.transpose(t.facts),
            pre,
            add,
            projection: Some(Box::new(Projection {
                members,
                member_pre: Arc::clone(&projection.member_pre),
                member_original: Arc::clone(&projection.member_original),
            })),
        };
        Some((relaxed, unprojected))
    }
}

#[cfg(test)]
mod tests {
    use super::super::RelaxedTask;
    use crate::ground::{GroundTask, Operator, State};
    use crate::heuristics::HeuristicKind;
    use crate::prune::{relevant_operators, Pruning};
    use crate::search::{applicable, apply_into, is_goal, search, SearchConfig, SearchKind};
    use crate::world::testing::grounded;
    use foresight_world::home::{self, HomeSettings};
    use foresight_world::restaurant::{self, LayoutSource, RestaurantSettings};

    /// Asserts that heuristics `kinds` on `plain` and on `other` (a compaction of it) give
    /// the same values and the same helpful actions in every state of `walk`, each helpful
    /// action passing `check`; the number of helpful actions seen.
    fn assert_same_estimates(
        kinds: &[HeuristicKind],
        plain: &RelaxedTask,
        other: &RelaxedTask,
        walk: &[State],
        check: impl Fn(u32, &State),
    ) -> usize {
        let mut helpful = 0;
        for &kind in kinds {
            let mut a = kind.build(plain.clone());
            let mut b = kind.build(other.clone());
            for s in walk {
                let (ea, mut eb) = (a.evaluate(s), b.evaluate(s));
                assert_eq!(ea.value, eb.value, "{kind:?}");
                let mut pa = ea.preferred.clone();
                pa.sort_unstable();
                eb.preferred.sort_unstable();
                assert_eq!(pa, eb.preferred, "{kind:?}");
                for &o in &eb.preferred {
                    check(o, s);
                }
                helpful += eb.preferred.len();
            }
        }
        helpful
    }

    /// State `s` after operator `op`.
    fn after(s: &State, op: &Operator) -> State {
        let mut out = State::new();
        apply_into(s, op, &mut out);
        out
    }

    /// States reached by `steps` random applicable operators from `init`, one per step.
    fn random_walk(task: &GroundTask, init: &State, steps: usize, seed: u64) -> Vec<State> {
        // xorshift64: the walk only needs to be varied and repeatable.
        let mut x = seed.max(1);
        let mut next = move || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            x
        };
        let mut s = init.clone();
        let mut out = vec![s.clone()];
        for _ in 0..steps {
            let now: Vec<_> = task
                .operators
                .iter()
                .filter(|o| applicable(o, &s))
                .collect();
            if now.is_empty() {
                break;
            }
            s = after(&s, now[next() as usize % now.len()]);
            out.push(s.clone());
        }
        out
    }

    /// On every task of a large restaurant and a home, from random reachable states: the
    /// projection gives exactly hmax's values with fewer operators, and LM-cut on it never
    /// exceeds the optimal cost.
    #[test]
    fn projection_keeps_hmax_and_lmcut_stays_admissible() {
        let envs = [
            restaurant::generate(7, RestaurantSettings::large(), LayoutSource::Procedural).unwrap(),
            home::generate(3, HomeSettings { rooms: Some(3) }).unwrap(),
        ];
        let (mut compared, mut smaller, mut lmcut_checked) = (0, 0, 0);
        for env in &envs {
            let (planner, init, goals) = grounded(env, 11);
            let task = &planner.task;
            let walk = random_walk(task, &init, 12, 5);
            for goal in goals.iter().take(12) {
                let kept = relevant_operators(task, &init, goal).kept;
                let plain = RelaxedTask::with_operators(task, goal, &kept);
                let factored = plain.factored(task);
                smaller += usize::from(factored.ops.len() < plain.ops.len());
                let mut hmax_plain = HeuristicKind::Hmax.build(plain.clone());
                let mut hmax_factored = HeuristicKind::Hmax.build(factored.clone());
                for s in &walk {
                    assert_eq!(
                        hmax_plain.evaluate(s).value,
                        hmax_factored.evaluate(s).value
                    );
                    compared += 1;
                }
                // LM-cut from the initial state against the optimum, where A* + hmax finds it
                // quickly.
                let config = SearchConfig {
                    kind: SearchKind::Astar,
                    heuristic: HeuristicKind::Hmax,
                    expansion_limit: Some(3000),
                    ..SearchConfig::default()
                };
                if let (crate::search::Outcome::Solved { cost, .. }, _) =
                    search(task, &init, goal, &config)
                {
                    let mut lmcut = HeuristicKind::Lmcut.build(factored);
                    let h = lmcut.evaluate(&init).value.expect("solvable, so reachable");
                    assert!(h <= cost, "LM-cut {h} above the optimum {cost}");
                    lmcut_checked += 1;
                }
            }
        }
        assert!(
            compared > 100 && smaller > 3 && lmcut_checked > 5,
            "{compared} {smaller} {lmcut_checked}"
        );
    }

    /// The projection a search cuts from its task's projection of every operator gives what
    /// projecting its own relaxation gives: the same hmax, hadd and FF values and helpful
    /// actions from random reachable states, and the operator count of that relaxation; on
    /// a large restaurant's tasks, whose pruning leaves out objects (so members and Q
    /// operators of removed objects must go) or nothing.
    #[test]
    fn projection_cut_from_the_task_matches_projecting_each_search() {
        let env =
            restaurant::generate(5, RestaurantSettings::large(), LayoutSource::Procedural).unwrap();
        let (planner, init, goals) = grounded(&env, 8);
        let task = &planner.task;
        let walk = random_walk(task, &init, 12, 3);
        let (mut cut_some, mut pruned_some, mut smaller, mut helpful) = (0, 0, 0, 0);
        // Besides pruning's own choice, a quarter of the objects left out: pruning only
        // removes objects whose operators reach nothing a goal needs, which would hide a
        // projected operator or Q fact kept for a removed object.
        let quarter = || {
            let removed: Vec<u32> = (0..task.objects.len() as u32)
                .filter(|o| o % 4 == 1)
                .collect();
            let kept = (0..task.operators.len() as u32)
                .filter(|&i| {
                    let args = task.operators[i as usize].args();
                    !args.iter().any(|a| removed.binary_search(a).is_ok())
                })
                .collect();
            Pruning {
                removed_objects: removed,
                kept,
            }
        };
        let prunings = goals
            .iter()
            .flat_map(|g| [(g, relevant_operators(task, &init, g)), (g, quarter())]);
        for (goal, pruning) in prunings {
            let plain = RelaxedTask::with_operators(task, goal, &pruning.kept);
            let Some((cut, operators)) = RelaxedTask::projection_for(task, goal, &pruning) else {
                continue;
            };
            assert_eq!(operators, plain.ops.len());
            smaller += usize::from(cut.ops.len() < plain.ops.len());
            cut_some += 1;
            pruned_some += usize::from(!pruning.removed_objects.is_empty());
            let kinds = [HeuristicKind::Hmax, HeuristicKind::Hadd, HeuristicKind::Ff];
            helpful += assert_same_estimates(&kinds, &plain, &cut, &walk, |o, _| {
                assert!(
                    pruning.kept.binary_search(&o).is_ok(),
                    "pruned operator {o}"
                );
            });
        }
        assert!(
            cut_some >= 5 && pruned_some >= 2 && smaller >= 5 && helpful > 20,
            "{cut_some} {pruned_some} {smaller} {helpful}"
        );
    }

    /// hadd is exactly the same on the projection; FF's estimates are too, here, and its
    /// helpful actions are the same grounded operators, each applicable in the state.
    #[test]
    fn projection_keeps_hadd_and_ff_helpful_actions() {
        let env =
            restaurant::generate(9, RestaurantSettings::large(), LayoutSource::Procedural).unwrap();
        let (planner, init, goals) = grounded(&env, 3);
        let task = &planner.task;
        let walk = random_walk(task, &init, 10, 9);
        let (mut projected, mut helpful) = (0, 0);
        for goal in &goals {
            let kept = relevant_operators(task, &init, goal).kept;
            let plain = RelaxedTask::with_operators(task, goal, &kept);
            let Some(factored) = plain.projection_of(task) else {
                continue;
            };
            projected += 1;
            let kinds = [HeuristicKind::Hadd, HeuristicKind::Ff];
            helpful += assert_same_estimates(&kinds, &plain, &factored, &walk, |o, s| {
                assert!(applicable(&task.operators[o as usize], s));
            });
        }
        assert!(projected >= 5 && helpful > 20, "{projected} {helpful}");
    }

    /// Without homes' load counters: far fewer relaxed operators, FF's helpful actions all
    /// apply, and weighted A* + FF still solves every task of a home with a plan that
    /// simulates to the goal at the cost it reports.
    #[test]
    fn relaxation_without_load_counters_still_plans_homes() {
        let env = home::generate(4, HomeSettings { rooms: Some(4) }).unwrap();
        let (planner, init, goals) = grounded(&env, 2);
        let task = &planner.task;
        let ignores = vec!["load".to_string()];
        let walk = random_walk(task, &init, 8, 4);
        let mut helpful = 0;
        for goal in goals.iter().take(10) {
            let plain = RelaxedTask::with_operators(
                task,
                goal,
                &relevant_operators(task, &init, goal).kept,
            );
            let coarse = plain.without_predicates(task, &ignores, &[]);
            assert!(
                coarse.ops.len() * 3 < plain.ops.len(),
                "{} {}",
                coarse.ops.len(),
                plain.ops.len()
            );
            let mut ff = HeuristicKind::Ff.build(coarse);
            for s in &walk {
                for &o in &ff.evaluate(s).preferred {
                    assert!(applicable(&task.operators[o as usize], s));
                    helpful += 1;
                }
            }
            let config = SearchConfig {
                kind: SearchKind::WeightedAstar(2.0),
                heuristic: HeuristicKind::Ff,
                preferred_operators: true,
                relaxation_ignores: ignores.clone(),
                ..SearchConfig::default()
            };
            let (outcome, _) = search(task, &init, goal, &config);
            let crate::search::Outcome::Solved { plan, cost } = outcome else {
                panic!("not solved: {outcome:?}");
            };
            let mut s = init.clone();
            let mut total = 0;
            for &o in &plan {
                let op = &task.operators[o as usize];
                assert!(applicable(op, &s));
                s = after(&s, op);
                total += op.cost;
            }
            assert_eq!(total, cost);
            assert!(is_goal(goal, &s));
        }
        assert!(helpful > 10, "{helpful}");
    }
}
