//! Irrelevant-object pruning: before a search, find objects whose operators no plan needs
//! and leave those operators out, keeping every optimal plan's cost and solvability.
//!
//! Static relevance (backward from the goal through preconditions) prunes nothing in our
//! domains: every `place` adds `hand-free`, which every `pick` needs, so every item looks
//! relevant. The rule here instead proves that deleting all operators that mention a set X of
//! objects from any plan leaves a valid plan that is no dearer. For X it checks:
//!
//! 1. goal literals and the preconditions of operators without X arguments that mention X
//!    already hold initially (the atoms of X never change in the pruned plan);
//! 2. operators without X arguments change no atom mentioning X;
//! 3. operators with X arguments change atoms outside X only by deleting atoms that nothing
//!    needs false, by adding atoms that only get in the way (never a positive goal, needed
//!    only by operators that just delete them, e.g. `dirty ?knife` and `wash`), or by moving
//!    the token of an exactly-one group (found here, e.g.
//!    `hand-free` / `holding ?i`) from one shared atom g₀ into X and back to g₀ (`pick` and
//!    `place` of an X item); the pruned plan then keeps g₀ true while the original held an X
//!    item, and no other operator can touch the group meanwhile, since each needs a group atom
//!    (groups are kept disjoint, so a move between two outside atoms of a group is caught);
//! 4. the group's token is not on an X atom initially (an item already in hand stays relevant).
//!
//! Then, step by step, the pruned plan (which also skips operators that would undo an
//! obstructive atom it never got) has at least the original's true atoms among those used
//! positively, at most its obstructive atoms, and the same others, so every remaining operator
//! stays applicable and the goal still holds. X starts as every object and loses the
//! objects of each violation until none is left (a fixpoint, so the result is deterministic).
use crate::ground::{test, GoalSpec, GroundTask, State};
use crate::hash::FastMap;
use crate::rows::Rows;

/// Which operators a search needs for one initial state and goal.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Pruning {
    /// Objects whose operators were left out (indices into the task's objects), ascending.
    pub removed_objects: Vec<u32>,
    /// Operators kept (indices into the task's operators), ascending.
    pub kept: Vec<u32>,
}

impl Pruning {
    /// No pruning: every operator kept.
    pub fn none(task: &GroundTask) -> Self {
        Self {
            removed_objects: Vec::new(),
            kept: (0..task.operators.len() as u32).collect(),
        }
    }
}

/// An exactly-one group: atoms of which every reachable state has exactly one true.
#[derive(Debug, Clone)]
struct Group {
    member: Vec<bool>,
    /// The atoms with `member` set, ascending.
    members: Vec<u32>,
}

/// The exactly-one groups found so far, kept disjoint, and the seeds that gave none.
struct Groups {
    found: Vec<Group>,
    /// Per atom, the group it is a member of (index into `found`), or `NO_GROUP`.
    of_atom: Vec<u32>,
    /// Per atom, whether a group grown from it failed (was not one, or overlapped).
    failed: Vec<bool>,
}

/// Stands for "in no group found" in [`Groups::of_atom`].
const NO_GROUP: u32 = u32::MAX;

/// Finds the operators worth searching from `init` to `goal` (see the module comment).
pub fn relevant_operators(task: &GroundTask, init: &State, goal: &GoalSpec) -> Pruning {
    let n_atoms = task.atoms.len();
    let n_objects = task.objects.len();
    let index = task.index();
    let holds = |a: u32| (a as usize) < init.len() * 64 && test(init, a);
    let mut negatively_used = index.negated_by_operators.clone();
    for (_, neg) in &goal.clauses {
        for &a in neg {
            negatively_used[a as usize] = true;
        }
    }
    // Atoms that only get in the way: never a positive goal, and every operator needing one
    // only deletes it (`dirty` needed by `wash`, which only cleans). A plan without the
    // operators that add one stays valid once it also skips the operators that undo it.
    let mut obstructive = index.only_deleted_by_users.clone();
    for (pos, _) in &goal.clauses {
        for &a in pos {
            obstructive[a as usize] = false;
        }
    }
    let (adders, deleters) = (&index.adders, &index.deleters);
    let mut groups = Groups {
        found: Vec::new(),
        of_atom: vec![NO_GROUP; n_atoms],
        failed: vec![false; n_atoms],
    };
    let mut x = XSet::all(task);
    // Whether the token of the group through an atom returns to it (per fixpoint round: it
    // depends on X).
    let mut returns: FastMap<u32, bool> = FastMap::default();
    // The operators with an argument in X when last looked at, ascending: the others were
    // checked as staying, and stay (see below), so a round looks only at these.
    let mut going: Vec<u32> = (0..task.operators.len() as u32).collect();
    loop {
        let mut changed = false;
        returns.clear();
        // 1. Goal literals on X atoms must hold initially.
        for (pos, neg) in &goal.clauses {
            for &a in pos {
                if x.mentions(a) && !holds(a) {
                    x.remove_atom_objects(a, &mut changed);
                }
            }
            for &a in neg {
                if x.mentions(a) && holds(a) {
                    x.remove_atom_objects(a, &mut changed);
                }
            }
        }
        let mut still_going = Vec::with_capacity(going.len());
        for (k, &i) in going.iter().enumerate() {
            if x.is_empty() {
                // Nothing left to prune (every object of a home, whose picks change their
                // container's load): no need to look further.
                still_going.extend_from_slice(&going[k..]);
                break;
            }
            let i = i as usize;
            let op = &task.operators[i];
            if !x.has_x_arg(i) {
                // 1 and 2: operators that stay read X atoms only as they are initially and
                // write none. Checked once: X only shrinks, so an operator without X
                // arguments never gets one, and once the objects of the atoms it trips on
                // are out of X it never trips again (a later round would find nothing).
                for &a in op.pre_pos() {
                    if x.mentions(a) && !holds(a) {
                        x.remove_atom_objects(a, &mut changed);
                    }
                }
                for &a in op.pre_neg() {
                    if x.mentions(a) && holds(a) {
                        x.remove_atom_objects(a, &mut changed);
                    }
                }
                for &a in op.add().iter().chain(op.del()) {
                    if x.mentions(a) {
                        x.remove_atom_objects(a, &mut changed);
                    }
                }
                continue;
            }
            still_going.push(i as u32);
            // 3. Operators that go: effects outside X only as harmless deletes or token moves.
            let outside_adds = op.add().iter().copied().filter(|&a| !x.mentions(a));
            let outside_dels = op.del().iter().copied().filter(|&a| !x.mentions(a));
            // Outside adds: atoms that only get in the way, or the token leaving X (to the
            // atom every entry took it from). Outside deletes: atoms nothing needs false or
            // that only get in the way, or the token entering X (from that atom).
            let mut ok = true;
            for a in outside_adds {
                ok &= match group_of(task, a, adders, deleters, &mut groups, init) {
                    // The token must come from X (not move between outside atoms).
                    Some(g) => {
                        !negatively_used[a as usize]
                            && !obstructive[a as usize]
                            && op
                                .del()
                                .iter()
                                .any(|&d| g.member[d as usize] && x.mentions(d))
                            && *returns
                                .entry(a)
                                .or_insert_with(|| token_returns_to(&x, g, a, adders))
                    }
                    None => obstructive[a as usize],
                };
            }
            for d in outside_dels {
                ok &= !negatively_used[d as usize] && !obstructive[d as usize];
                if ok {
                    if let Some(g) = group_of(task, d, adders, deleters, &mut groups, init) {
                        // The token must go into X.
                        ok &= op
                            .add()
                            .iter()
                            .any(|&a| g.member[a as usize] && x.mentions(a));
                        ok &= *returns
                            .entry(d)
                            .or_insert_with(|| token_returns_to(&x, g, d, adders));
                    }
                }
            }
            if !ok {
                for &o in op.args() {
                    changed |= x.remove(o);
                }
            }
        }
        going = still_going;
        // 4. The group tokens must not start inside X.
        for g in &groups.found {
            for &a in &g.members {
                if holds(a) && x.mentions(a) {
                    x.remove_atom_objects(a, &mut changed);
                }
            }
        }
        if !changed || x.is_empty() {
            break;
        }
    }
    // Only operators still going can have an argument in X.
    let mut gone = going
        .iter()
        .filter(|&&i| x.has_x_arg(i as usize))
        .peekable();
    let kept = (0..task.operators.len() as u32)
        .filter(|&i| {
            if gone.peek() == Some(&&i) {
                gone.next();
                return false;
            }
            true
        })
        .collect();
    let removed_objects = (0..n_objects as u32)
        .filter(|&o| x.in_x[o as usize])
        .collect();
    Pruning {
        removed_objects,
        kept,
    }
}

/// The candidate set X, with a count per atom of its arguments in X so that "does this atom
/// mention X" is one lookup.
struct XSet<'t> {
    task: &'t GroundTask,
    in_x: Vec<bool>,
    size: usize,
    x_args: Vec<u32>,
    atoms_of_object: &'t Rows,
}

impl<'t> XSet<'t> {
    /// Every object.
    fn all(task: &'t GroundTask) -> Self {
        Self {
            task,
            in_x: vec![true; task.objects.len()],
            size: task.objects.len(),
            x_args: task
                .atoms
                .iter()
                .map(|(_, args)| args.len() as u32)
                .collect(),
            atoms_of_object: &task.index().atoms_of_object,
        }
    }

    /// Whether X has no object left.
    fn is_empty(&self) -> bool {
        self.size == 0
    }

    /// Whether atom `a` mentions an object of X.
    fn mentions(&self, a: u32) -> bool {
        self.x_args[a as usize] > 0
    }

    /// Whether operator `op` has an argument in X.
    fn has_x_arg(&self, op: usize) -> bool {
        self.task.operators[op]
            .args()
            .iter()
            .any(|&o| self.in_x[o as usize])
    }

    /// Takes object `o` out of X; whether it was in.
    fn remove(&mut self, o: u32) -> bool {
        if !std::mem::replace(&mut self.in_x[o as usize], false) {
            return false;
        }
        self.size -= 1;
        for &a in self.atoms_of_object.get(o as usize) {
            self.x_args[a as usize] -= 1;
        }
        true
    }

    /// Takes the objects of atom `a` out of X, noting any change.
    fn remove_atom_objects(&mut self, a: u32, changed: &mut bool) {
        let task = self.task;
        for &o in &task.atoms[a as usize].1 {
            *changed |= self.remove(o);
        }
    }
}

/// Whether, within group `g`, every operator that moves the token from an X atom to an atom
/// outside X moves it to `g0`, and every operator that moves it from outside X into X takes
/// it from `g0`: then an X object holding the token always gives it back where it got it.
fn token_returns_to(x: &XSet, g: &Group, g0: u32, adders: &Rows) -> bool {
    let task = x.task;
    let mentions_x = |a: u32| x.mentions(a);
    // Entries into X: an operator adding an X member of the group.
    for &a in &g.members {
        let into_x = mentions_x(a);
        for &oi in adders.get(a as usize) {
            let op = &task.operators[oi as usize];
            let from = op
                .del()
                .iter()
                .copied()
                .find(|&d| g.member[d as usize])
                .expect("a checked group: every adder deletes a member");
            if into_x && !mentions_x(from) && from != g0 {
                return false;
            }
            if !into_x && mentions_x(from) && a != g0 {
                return false;
            }
        }
    }
    true
}

/// The exactly-one group containing `seed`, grown from the operators that move truth into and
/// out of it and then checked (each operator deletes as many members as it adds, at most one,
/// the deleted one among its preconditions; exactly one member true initially). `None` when
/// `seed` is in no such group, or in one overlapping a group found earlier. Memoised by seed.
fn group_of<'a>(
    task: &GroundTask,
    seed: u32,
    adders: &Rows,
    deleters: &Rows,
    groups: &'a mut Groups,
    init: &State,
) -> Option<&'a Group> {
    let s = seed as usize;
    if groups.of_atom[s] == NO_GROUP && !groups.failed[s] {
        // Groups are kept disjoint, so that every atom has one group and one token argument:
        // a group that would share an atom with one found before is not used.
        match grow_group(task, seed, adders, deleters, init, &groups.of_atom) {
            Some(g) => {
                let id = groups.found.len() as u32;
                for &a in &g.members {
                    groups.of_atom[a as usize] = id;
                }
                groups.found.push(g);
            }
            None => groups.failed[s] = true,
        }
    }
    match groups.of_atom[s] {
        NO_GROUP => None,
        id => Some(&groups.found[id as usize]),
    }
}

/// The group grown from `seed` (see [`group_of`]), or `None`, also as soon as it reaches an
/// atom already in a group (`of_atom`): it would overlap that group.
fn grow_group(
    task: &GroundTask,
    seed: u32,
    adders: &Rows,
    deleters: &Rows,
    init: &State,
    of_atom: &[u32],
) -> Option<Group> {
    const MAX_MEMBERS: usize = 4096;
    let n_atoms = task.atoms.len();
    let mut member = vec![false; n_atoms];
    member[seed as usize] = true;
    let mut members = vec![seed];
    let mut next = 0;
    while next < members.len() {
        let a = members[next];
        next += 1;
        // An operator taking the token from `a` must put it on exactly one new atom: its only
        // add outside the group, when it adds no member yet.
        for &oi in deleters.get(a as usize) {
            let op = &task.operators[oi as usize];
            if op.add().iter().any(|&x| member[x as usize]) {
                continue;
            }
            let [only] = op.add() else {
                return None;
            };
            if !std::mem::replace(&mut member[*only as usize], true) {
                if of_atom[*only as usize] != NO_GROUP {
                    return None;
                }
                members.push(*only);
            }
        }
        // An operator putting the token on `a` must take it from one of its preconditions.
        for &oi in adders.get(a as usize) {
            let op = &task.operators[oi as usize];
            if op.del().iter().any(|&x| member[x as usize]) {
                continue;
            }
            let from: Vec<u32> = op
                .del()
                .iter()
                .copied()
                .filter(|d| op.pre_pos().contains(d))
                .collect();
            let [only] = from.as_slice() else {
                return None;
            };
            if !std::mem::replace(&mut member[*only as usize], true) {
                if of_atom[*only as usize] != NO_GROUP {
                    return None;
                }
                members.push(*only);
            }
        }
        if members.len() > MAX_MEMBERS {
            return None;
        }
    }
    // Check: every operator touching the group moves the token from a precondition member to
    // one member; exactly one member holds initially.
    let mut touching: Vec<u32> = members
        .iter()
        .flat_map(|&a| {
            adders
                .get(a as usize)
                .iter()
                .chain(deleters.get(a as usize))
        })
        .copied()
        .collect();
    touching.sort_unstable();
    touching.dedup();
    for oi in touching {
        let op = &task.operators[oi as usize];
        let adds = op.add().iter().filter(|&&a| member[a as usize]).count();
        let dels: Vec<u32> = op
            .del()
            .iter()
            .copied()
            .filter(|&d| member[d as usize])
            .collect();
        if adds > 1 || dels.len() != adds || dels.iter().any(|d| !op.pre_pos().contains(d)) {
            return None;
        }
    }
    let true_initially = members
        .iter()
        .filter(|&&a| (a as usize) < init.len() * 64 && test(init, a))
        .count();
    members.sort_unstable();
    (true_initially == 1).then_some(Group { member, members })
}
