//! Invariants of a grounded task: exactly-one groups of atoms (of which every reachable state
//! has exactly one true, e.g. the robot's location, or the hand's `hand-free` / `holding ?i`),
//! found from the operators and checked. Object pruning ([`crate::prune`]) moves their tokens;
//! the conjunction compilation ([`crate::heuristics::relaxed`]) reads mutexes off them.
use crate::ground::{test, GroundTask, State};

/// An exactly-one group: atoms of which every reachable state has exactly one true.
#[derive(Debug, Clone)]
pub struct Group {
    /// Membership, by atom.
    pub member: Vec<bool>,
}

/// The operators adding and deleting each atom.
pub fn atom_operators(task: &GroundTask) -> (Vec<Vec<u32>>, Vec<Vec<u32>>) {
    let n_atoms = task.atoms.len();
    let mut adders: Vec<Vec<u32>> = vec![Vec::new(); n_atoms];
    let mut deleters: Vec<Vec<u32>> = vec![Vec::new(); n_atoms];
    for (i, o) in task.operators.iter().enumerate() {
        for &a in &o.add {
            adders[a as usize].push(i as u32);
        }
        for &d in &o.del {
            deleters[d as usize].push(i as u32);
        }
    }
    (adders, deleters)
}

/// Exactly-one groups of `task` from `init`, seeded by every atom no group found so far
/// covers ([`grow_group`]); groups may overlap (an item's `holding` is in the hand's group and
/// in the item's location group). Each group is its member atoms, ascending.
pub fn exactly_one_groups(task: &GroundTask, init: &State) -> Vec<Vec<u32>> {
    let (adders, deleters) = atom_operators(task);
    let n_atoms = task.atoms.len();
    let mut covered = vec![false; n_atoms];
    let mut groups: Vec<Vec<u32>> = Vec::new();
    for seed in 0..n_atoms as u32 {
        if covered[seed as usize] {
            continue;
        }
        if let Some(g) = grow_group(task, seed, &adders, &deleters, init) {
            let members: Vec<u32> = (0..n_atoms as u32)
                .filter(|&a| g.member[a as usize])
                .collect();
            for &a in &members {
                covered[a as usize] = true;
            }
            groups.push(members);
        }
    }
    groups
}

/// The exactly-one group containing `seed`, grown from the operators that move truth into and
/// out of it and then checked (each operator deletes as many members as it adds, at most one,
/// the deleted one among its preconditions; exactly one member true initially). `None` when
/// `seed` is in no such group.
pub(crate) fn grow_group(
    task: &GroundTask,
    seed: u32,
    adders: &[Vec<u32>],
    deleters: &[Vec<u32>],
    init: &State,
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
        for &oi in &deleters[a as usize] {
            let op = &task.operators[oi as usize];
            if op.add.iter().any(|&x| member[x as usize]) {
                continue;
            }
            let [only] = op.add.as_slice() else {
                return None;
            };
            if !std::mem::replace(&mut member[*only as usize], true) {
                members.push(*only);
            }
        }
        // An operator putting the token on `a` must take it from one of its preconditions.
        for &oi in &adders[a as usize] {
            let op = &task.operators[oi as usize];
            if op.del.iter().any(|&x| member[x as usize]) {
                continue;
            }
            let from: Vec<u32> = op
                .del
                .iter()
                .copied()
                .filter(|d| op.pre_pos.contains(d))
                .collect();
            let [only] = from.as_slice() else {
                return None;
            };
            if !std::mem::replace(&mut member[*only as usize], true) {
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
        .flat_map(|&a| adders[a as usize].iter().chain(&deleters[a as usize]))
        .copied()
        .collect();
    touching.sort_unstable();
    touching.dedup();
    for oi in touching {
        let op = &task.operators[oi as usize];
        let adds = op.add.iter().filter(|&&a| member[a as usize]).count();
        let dels: Vec<u32> = op
            .del
            .iter()
            .copied()
            .filter(|&d| member[d as usize])
            .collect();
        if adds > 1 || dels.len() != adds || dels.iter().any(|d| !op.pre_pos.contains(d)) {
            return None;
        }
    }
    let true_initially = members
        .iter()
        .filter(|&&a| (a as usize) < init.len() * 64 && test(init, a))
        .count();
    (true_initially == 1).then_some(Group { member })
}
