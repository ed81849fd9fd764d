//! LM-cut plus a transport bound, for tasks where one robot carries one item at a time.
//!
//! The delete relaxation lets the robot be everywhere at once and never lets go of what it
//! picked, so on tasks that fetch several items to one place (coffee: a cup, a water jar and
//! the grinds to the machine, then the cup to a table) LM-cut sees one pick per item and
//! hardly any driving: 781 on a large restaurant's serve-coffee whose best plan costs 1,403.
//! But while the robot holds an item, the item moves exactly as the robot does, and it
//! holds one at a time. So if item `x` must be at places `v₁…vₖ` some time from now and end
//! at `e`, the robot drives at least the shortest walk from where `x` is through every `vᵢ`
//! to `e` *while holding `x`*, and those stretches are disjoint across items; `x` is also
//! picked and placed once per place it must be put down. The rest of the robot's driving
//! (nothing the bound counts in hand) leaves its start and each place a walk ends, and
//! reaches each place an item is picked from: its cost is at least the least assignment of
//! those departures to those arrivals (or to the robot's last place), which
//! [`TransportBound::with_drives`] adds (clearing a counter of five items is then exact).
//!
//! Which items must be where comes from LM-cut's own cuts: a cut is a disjunctive action
//! landmark (some operator of it occurs in every plan), so where every operator of a cut
//! needs some item of a set `S` at container `c` (make-coffee needs a servable item, a jar and
//! grinds at the machine), some item of `S` is at `c` at some time from now. The bound takes
//! the cheapest assignment of those needs (and the goal's final positions) to items. The
//! goal's own literals on an item add places it visits: where every operator that brings
//! the literal about needs it, and where every operator that brings about a literal all of
//! those need does (filling a dirty cup needs it clean, and only the dishwasher cleans).
//! Where a goal literal's operators need the item at different places (coffee made in the
//! cup at the machine for 50, or poured into it anywhere for 200), the item's walk is
//! counted both ways, through the cheapest one's place plus what the operators there cost,
//! or straight plus what the others cost, and the least kept: those operators are claimed
//! then, so LM-cut's cuts with them leave its share (each estimate also tries without).
//!
//! The two are added as a cost partition: the transport bound claims every move and the
//! picks and places of every item it may assign; LM-cut keeps the cuts that contain none of
//! those operators. The estimate is the larger of that sum and plain LM-cut, so never below
//! LM-cut. Admissible wherever [`Carrying::detect`] finds the structure, which it checks on
//! the grounded operators: a robot-location predicate changed only by moves, a hand that is
//! free or holds exactly one item, and items that leave and reach containers only by pick and
//! place at the robot's location.
use super::lmcut::LmCut;
use super::relaxed::RelaxedTask;
use super::{Evaluation, Heuristic};
use crate::ground::{test, GoalSpec, GroundTask, State};
use crate::hash::FastMap;

const NONE: u32 = u32::MAX;
/// An unreachable distance (sums of a few stay far from overflowing).
const FAR: u64 = u64::MAX / 16;
/// Most assignments of needs to items tried per state; needs are left out (which keeps the
/// bound admissible, only weaker) until the candidates' product fits.
const MAX_ASSIGNMENTS: usize = 512;
/// Most distinct places one item's walk is minimised over exactly (by permutations); above
/// it, the farthest single detour stands in.
const MAX_EXACT_VISITS: usize = 5;
/// Needs of at most this many items make the second variant of the bound.
const FEW_ITEMS: u32 = 3;
/// Most visits of one item counted (the rest are left out: admissible, weaker).
const MAX_VISITS: usize = 16;
/// Most items whose drives between them are matched exactly; above it, only the drive to
/// the first one counts.
const MAX_MATCHED: usize = 12;
/// Marks a candidate of a need as a group of items ([`Group`]), not one item.
const GROUP: u32 = 1 << 31;

/// What a grounded operator does to the carrying structure.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum OpRole {
    Other,
    Move,
    Pick(u32),
    Place(u32),
}

/// What a fluent atom is in the carrying structure.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum AtomRole {
    Other,
    Robot(u32),
    At { item: u32, loc: u32 },
    Held(u32),
    Free,
}

/// An item that can be carried.
#[derive(Debug, Clone)]
struct Item {
    /// The object it is.
    object: u32,
    held: u32,
    /// (location, atom) of each container it can be at.
    at: Vec<(u32, u32)>,
    pick_cost: u64,
    place_cost: u64,
}

/// The carrying structure of a grounded task: one robot whose location only moves change,
/// one hand, items picked from and placed at the robot's location. Detected once per task
/// ([`GroundTask`]'s index keeps it).
#[derive(Debug, Clone)]
pub(crate) struct Carrying {
    n_locs: usize,
    /// Shortest move cost between locations (row-major), over the moves' costs.
    dist: Vec<u64>,
    robot_atoms: Vec<u32>,
    free: u32,
    items: Vec<Item>,
    atom_role: Vec<AtomRole>,
    op_role: Vec<OpRole>,
    /// Per grounded operator, the location its robot precondition names (`NONE` if none).
    op_robot_loc: Vec<u32>,
    /// Per grounded operator, its action schema as a small number.
    op_action: Vec<u32>,
    /// Per grounded move, (from, to); `(NONE, NONE)` for other operators.
    move_ends: Vec<(u32, u32)>,
    /// How many grounded moves there are.
    moves: usize,
}

impl Carrying {
    /// The carrying structure of `task`, if it has one.
    pub(crate) fn detect(task: &GroundTask) -> Option<Self> {
        let mut pred_ids: FastMap<&str, u32> = FastMap::default();
        let mut arity: Vec<usize> = Vec::new();
        let pred: Vec<u32> = task
            .atoms
            .iter()
            .map(|(p, args)| {
                let next = pred_ids.len() as u32;
                let id = *pred_ids.entry(p.as_str()).or_insert(next);
                if id as usize == arity.len() {
                    arity.push(args.len());
                }
                id
            })
            .collect();
        // The robot: a unary predicate whose atoms exactly the moves change.
        let robot = (0..arity.len() as u32).find(|&r| {
            arity[r as usize] == 1
                && task.operators.iter().any(|o| is_move(o, &pred, r))
                && task.operators.iter().all(|o| {
                    let touches = o
                        .add()
                        .iter()
                        .chain(o.del())
                        .any(|&a| pred[a as usize] == r);
                    !touches || is_move(o, &pred, r)
                })
        })?;
        // Hand, held and at: read off the first operator that looks like a pick, checked below.
        let mut tried = 0;
        for o in &task.operators {
            if is_move(o, &pred, robot) || tried >= 4 {
                continue;
            }
            let free = o
                .del()
                .iter()
                .find(|&&a| arity[pred[a as usize] as usize] == 0);
            let held = o.add().iter().find(|&&a| {
                let p = pred[a as usize];
                p != robot && arity[p as usize] == 1
            });
            let at = o
                .del()
                .iter()
                .find(|&&a| arity[pred[a as usize] as usize] == 2);
            let (Some(&free), Some(&held), Some(&at)) = (free, held, at) else {
                continue;
            };
            tried += 1;
            let roles = (pred[free as usize], pred[held as usize], pred[at as usize]);
            if let Some(c) = Self::check(task, &pred, robot, roles) {
                return Some(c);
            }
        }
        None
    }

    /// The structure with these predicates as robot, (hand-free, holding, at), if every
    /// operator fits it.
    fn check(
        task: &GroundTask,
        pred: &[u32],
        robot: u32,
        (free_p, held_p, at_p): (u32, u32, u32),
    ) -> Option<Self> {
        let mut loc_of_object: FastMap<u32, u32> = FastMap::default();
        let mut robot_atoms = Vec::new();
        let mut item_of_object: FastMap<u32, u32> = FastMap::default();
        let mut items: Vec<Item> = Vec::new();
        let mut atom_role = vec![AtomRole::Other; task.atoms.len()];
        let mut free = NONE;
        for (a, (_, args)) in task.atoms.iter().enumerate() {
            let p = pred[a];
            if p == robot {
                let loc = robot_atoms.len() as u32;
                loc_of_object.insert(args[0], loc);
                robot_atoms.push(a as u32);
                atom_role[a] = AtomRole::Robot(loc);
            } else if p == free_p {
                free = a as u32;
                atom_role[a] = AtomRole::Free;
            } else if p == held_p {
                let item = items.len() as u32;
                item_of_object.insert(args[0], item);
                items.push(Item {
                    object: args[0],
                    held: a as u32,
                    at: Vec::new(),
                    pick_cost: FAR,
                    place_cost: FAR,
                });
                atom_role[a] = AtomRole::Held(item);
            }
        }
        for (a, (_, args)) in task.atoms.iter().enumerate() {
            if pred[a] == at_p {
                // An item without a holding atom, or a container the robot cannot be at,
                // would be moved by other means (or never): no structure.
                let item = *item_of_object.get(&args[0])?;
                let loc = *loc_of_object.get(&args[1])?;
                items[item as usize].at.push((loc, a as u32));
                atom_role[a] = AtomRole::At { item, loc };
            }
        }
        if free == NONE || items.is_empty() {
            return None;
        }
        let n_locs = robot_atoms.len();
        let mut dist = vec![FAR; n_locs * n_locs];
        for l in 0..n_locs {
            dist[l * n_locs + l] = 0;
        }
        let mut actions: FastMap<&str, u32> = FastMap::default();
        let mut op_role = Vec::with_capacity(task.operators.len());
        let mut op_robot_loc = Vec::with_capacity(task.operators.len());
        let mut op_action = Vec::with_capacity(task.operators.len());
        let mut move_ends = Vec::with_capacity(task.operators.len());
        for o in &task.operators {
            move_ends.push((NONE, NONE));
            let next = actions.len() as u32;
            op_action.push(*actions.entry(&o.action).or_insert(next));
            let mut robot_loc = NONE;
            for &a in o.pre_pos() {
                if let AtomRole::Robot(l) = atom_role[a as usize] {
                    robot_loc = if robot_loc == NONE { l } else { NONE - 1 };
                }
            }
            if robot_loc == NONE - 1 {
                robot_loc = NONE;
            }
            op_robot_loc.push(robot_loc);
            if is_move(o, pred, robot) {
                let (AtomRole::Robot(from), AtomRole::Robot(to)) = (
                    atom_role[o.del()[0] as usize],
                    atom_role[o.add()[0] as usize],
                ) else {
                    return None;
                };
                let d = &mut dist[from as usize * n_locs + to as usize];
                *d = (*d).min(o.cost);
                op_role.push(OpRole::Move);
                *move_ends.last_mut().expect("pushed") = (from, to);
                continue;
            }
            let role = |a: &u32| atom_role[*a as usize];
            let (mut held_add, mut held_del, mut at_add, mut at_del) = (NONE, NONE, NONE, NONE);
            let (mut free_add, mut free_del) = (false, false);
            let mut count = 0;
            for (a, added) in o
                .add()
                .iter()
                .map(|a| (a, true))
                .chain(o.del().iter().map(|a| (a, false)))
            {
                match (role(a), added) {
                    (AtomRole::Other, _) => continue,
                    (AtomRole::Robot(_), _) => return None,
                    (AtomRole::Free, true) => free_add = true,
                    (AtomRole::Free, false) => free_del = true,
                    (AtomRole::Held(_), true) => held_add = *a,
                    (AtomRole::Held(_), false) => held_del = *a,
                    (AtomRole::At { .. }, true) => at_add = *a,
                    (AtomRole::At { .. }, false) => at_del = *a,
                }
                count += 1;
            }
            if count == 0 {
                op_role.push(OpRole::Other);
                continue;
            }
            let pre = o.pre_pos();
            let item_of = |a: u32| match atom_role[a as usize] {
                AtomRole::Held(i) | AtomRole::At { item: i, .. } => i,
                _ => NONE,
            };
            let loc_of = |a: u32| match atom_role[a as usize] {
                AtomRole::At { loc, .. } => loc,
                _ => NONE,
            };
            // A pick: at(x, c) and the hand's freedom become holding(x), with the robot at c.
            let pick = count == 3
                && held_add != NONE
                && at_del != NONE
                && free_del
                && item_of(held_add) == item_of(at_del)
                && pre.contains(&at_del)
                && pre.contains(&free)
                && robot_loc == loc_of(at_del);
            // A place: holding(x) becomes at(x, c) and a free hand, with the robot at c.
            let place = count == 3
                && held_del != NONE
                && at_add != NONE
                && free_add
                && item_of(held_del) == item_of(at_add)
                && pre.contains(&held_del)
                && robot_loc == loc_of(at_add);
            if pick {
                let item = &mut items[item_of(held_add) as usize];
                item.pick_cost = item.pick_cost.min(o.cost);
                op_role.push(OpRole::Pick(item_of(held_add)));
            } else if place {
                let item = &mut items[item_of(held_del) as usize];
                item.place_cost = item.place_cost.min(o.cost);
                op_role.push(OpRole::Place(item_of(held_del)));
            } else {
                return None;
            }
        }
        close_distances(&mut dist, n_locs);
        let moves = move_ends.iter().filter(|e| e.0 != NONE).count();
        Some(Self {
            n_locs,
            dist,
            robot_atoms,
            free,
            items,
            atom_role,
            op_role,
            op_robot_loc,
            op_action,
            move_ends,
            moves,
        })
    }
}

/// Shortest paths over direct costs (Floyd-Warshall: a few dozen locations).
fn close_distances(dist: &mut [u64], n: usize) {
    for k in 0..n {
        for i in 0..n {
            let ik = dist[i * n + k];
            if ik >= FAR {
                continue;
            }
            for j in 0..n {
                let via = ik + dist[k * n + j];
                if via < dist[i * n + j] {
                    dist[i * n + j] = via;
                }
            }
        }
    }
}

/// A move: one robot atom, true before, becomes another; nothing else changes.
fn is_move(o: &crate::ground::Operator, pred: &[u32], robot: u32) -> bool {
    o.add().len() == 1
        && o.del().len() == 1
        && pred[o.add()[0] as usize] == robot
        && pred[o.del()[0] as usize] == robot
        && o.add()[0] != o.del()[0]
        && o.pre_pos().contains(&o.del()[0])
}

/// How an operator needs an item at a place: put there (`At`), held there (`Held`), or
/// either (where operators of one cut differ).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kind {
    At,
    Held,
    Either,
}

impl Kind {
    fn join(self, other: Kind) -> Kind {
        if self == other {
            self
        } else {
            Kind::Either
        }
    }
}

/// Where the goal leaves an item: at a place, or anywhere but a place (put down, the goal
/// asking for a free hand).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum End {
    At(u32),
    Away(u32),
}

/// One item an operator needs at a place; `key` tells apart the operator's parameters (an
/// operator may need several items at one place).
#[derive(Debug, Clone, Copy)]
struct Slot {
    key: u32,
    loc: u32,
    item: u32,
    kind: Kind,
}

/// Claims of a relaxed operator's cost by the transport bound.
const UNCLAIMED: u32 = u32::MAX;
const ALWAYS: u32 = u32::MAX - 1;

/// Some item of `items` (a bit set) must be at `loc` some time from now; for needs of slot
/// classes, in the conditions `conds` (an item's own atoms the class's operators need).
#[derive(Debug, Clone, PartialEq, Eq)]
struct Need {
    loc: u32,
    kind: Kind,
    items: Vec<u64>,
    conds: Vec<Cond>,
}

/// A condition on an item (`atom` true, or false where not `positive`) that the operators of
/// a slot class need, and the place where every operator that brings it about needs the item
/// (washing a dish at the dishwasher), if there is one.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Cond {
    item: u32,
    atom: u32,
    positive: bool,
    visit: Option<(u32, Kind)>,
}

#[derive(Clone)]
/// The transport bound over the cuts of an LM-cut run (module docs), at the task's costs or
/// at reduced ones ([`TransportBound::at_costs_of`]).
pub(crate) struct TransportBound<'g> {
    carrying: &'g Carrying,
    /// The costs the bound counts: shortest drives, and each item's cheapest pick and place.
    dist: Vec<u64>,
    pick_cost: Vec<u64>,
    place_cost: Vec<u64>,
    /// Per relaxed operator: its slots (`slots[slot_start[o]..slot_start[o + 1]]`), its
    /// schema (`NONE` if its members differ) and what of its cost the bound claims.
    slots: Vec<Slot>,
    slot_start: Vec<u32>,
    action: Vec<u32>,
    claim: Vec<u32>,
    /// The goal's final positions (item, location), where the goal is one conjunction.
    ends: Vec<(u32, End)>,
    /// The same, by item.
    end_of: Vec<Option<End>>,
    /// Where the goal is one conjunction: places items must visit for the goal's own
    /// literals on them (`painted b0`, `filled cup coffee`), as (item, goal literal,
    /// condition): while the literal is unmet and the condition too, the item visits the
    /// condition's place (module docs).
    goal_conds: Vec<(u32, (u32, bool), Cond)>,
    /// Goal literals on items whose operators need the item at different places, each
    /// charged one of two ways (the cheapest's place, or anywhere else); their relaxed
    /// operators are claimed under marker `items + k`.
    choices: Vec<GoalChoice>,
    /// Words of a claim set: the items, then the choices' markers.
    claim_words: usize,
    /// Where the goal has several clauses: for each container every clause puts an item at,
    /// the need of some item of theirs there (at the end, so some time).
    goal_needs: Vec<Need>,
    /// Whether every clause of the goal asks for a free hand (so whatever is held is put
    /// down).
    free_goal: bool,
    words: usize,
    /// Slot classes (operators sharing a parameter slot at one place) that are landmarks at
    /// the first state evaluated: (need, the class's operators); `None` before it.
    classes: Vec<(Need, Vec<u32>)>,
    /// Whether the classes were tested at a first state (those found no landmark there left).
    classes_tested: bool,
    reach: Reachability,
    // Buffers reused across evaluations.
    needs: Vec<Need>,
    pos: Vec<(u32, bool)>,
}

impl<'g> TransportBound<'g> {
    /// The bound for LM-cut's relaxed task `task` (plain or projected) of `ground` with
    /// `goal`, at `ground`'s costs; `None` where `ground` has no carrying structure.
    pub(crate) fn new(task: &RelaxedTask, ground: &'g GroundTask, goal: &GoalSpec) -> Option<Self> {
        let carrying = ground.index().carrying(ground)?;
        let n_ops = task.ops.len();
        let mut slots = Vec::new();
        let mut slot_start = Vec::with_capacity(n_ops + 1);
        let mut action = vec![NONE; n_ops];
        let mut claim = vec![UNCLAIMED; n_ops];
        let mut members: Vec<u32> = Vec::new();
        let mut member_slots: Vec<Slot> = Vec::new();
        let mut merged: Vec<Slot> = Vec::new();
        for (o, op) in task.ops.iter().enumerate() {
            slot_start.push(slots.len() as u32);
            members.clear();
            members.extend(task.originals_of(o));
            if op.cost == 0 || members.is_empty() {
                continue;
            }
            // Claims: moves always; picks and places by item.
            let mut c = UNCLAIMED;
            for &m in &members {
                let this = match carrying.op_role[m as usize] {
                    OpRole::Move => ALWAYS,
                    OpRole::Pick(x) | OpRole::Place(x) => x,
                    OpRole::Other => UNCLAIMED,
                };
                c = match (c, this) {
                    (_, ALWAYS) | (ALWAYS, _) => ALWAYS,
                    (UNCLAIMED, t) => t,
                    (c, t) if c == t => c,
                    _ => ALWAYS,
                };
            }
            claim[o] = c;
            let a0 = carrying.op_action[members[0] as usize];
            if members
                .iter()
                .all(|&m| carrying.op_action[m as usize] == a0)
            {
                action[o] = a0;
            }
            // Slots: the (parameter, place) pairs every member has, with all their items.
            merged.clear();
            for (k, &m) in members.iter().enumerate() {
                member_slots.clear();
                grounded_slots(ground, carrying, m, &mut member_slots);
                if k > 0 {
                    merged.retain(|s| {
                        member_slots
                            .iter()
                            .any(|t| t.key == s.key && t.loc == s.loc)
                    });
                }
                for t in &member_slots {
                    let same = |s: &Slot| s.key == t.key && s.loc == t.loc;
                    let Some(kind) = merged.iter().find(|s| same(s)).map(|s| s.kind.join(t.kind))
                    else {
                        if k == 0 {
                            merged.push(*t);
                        }
                        continue;
                    };
                    for s in merged.iter_mut().filter(|s| same(s)) {
                        s.kind = kind;
                    }
                    if !merged.iter().any(|s| same(s) && s.item == t.item) {
                        merged.push(Slot { kind, ..*t });
                    }
                }
                if merged.is_empty() {
                    break;
                }
            }
            slots.extend_from_slice(&merged);
        }
        slot_start.push(slots.len() as u32);
        let mut ends: Vec<(u32, End)> = Vec::new();
        if let [(pos, neg)] = goal.clauses.as_slice() {
            for &a in pos {
                if let AtomRole::At { item, loc } = carrying.atom_role[a as usize] {
                    ends.push((item, End::At(loc)));
                }
            }
            // Without a free hand in the goal, an item may end held, which is nowhere.
            if pos.contains(&carrying.free) {
                for &a in neg {
                    if let AtomRole::At { item, loc } = carrying.atom_role[a as usize] {
                        if !ends.iter().any(|&(x, _)| x == item) {
                            ends.push((item, End::Away(loc)));
                        }
                    }
                }
            }
        }
        let mut end_of: Vec<Option<End>> = vec![None; carrying.items.len()];
        for &(x, e) in &ends {
            end_of[x as usize] = Some(e);
        }
        let goal_conds = match goal.clauses.as_slice() {
            [(pos, neg)] => goal_conditions(ground, carrying, pos, neg),
            _ => Vec::new(),
        };
        let choices = match goal.clauses.as_slice() {
            [(pos, neg)] => goal_choices(task, ground, carrying, pos, neg, &mut claim),
            _ => Vec::new(),
        };
        let claim_words = (carrying.items.len() + choices.len()).div_ceil(64);
        let words = carrying.items.len().div_ceil(64);
        let mut goal_needs: Vec<Need> = Vec::new();
        if goal.clauses.len() > 1 {
            let mut by_loc: FastMap<u32, (usize, Vec<u64>, usize)> = FastMap::default();
            for (k, (pos, _)) in goal.clauses.iter().enumerate() {
                for &a in pos {
                    if let AtomRole::At { item, loc } = carrying.atom_role[a as usize] {
                        let e = by_loc.entry(loc).or_insert((0, vec![0; words], usize::MAX));
                        e.1[item as usize / 64] |= 1 << (item % 64);
                        // Count each clause once.
                        if e.2 != k {
                            e.0 += 1;
                            e.2 = k;
                        }
                    }
                }
            }
            let mut locs: Vec<u32> = by_loc
                .iter()
                .filter(|(_, e)| e.0 == goal.clauses.len())
                .map(|(&l, _)| l)
                .collect();
            locs.sort_unstable();
            for loc in locs {
                goal_needs.push(Need {
                    loc,
                    kind: Kind::At,
                    items: by_loc[&loc].1.clone(),
                    conds: Vec::new(),
                });
            }
        }
        let free_goal = !goal.clauses.is_empty()
            && goal
                .clauses
                .iter()
                .all(|(pos, _)| pos.contains(&carrying.free));
        let mut bound = Self {
            carrying,
            dist: carrying.dist.clone(),
            pick_cost: carrying.items.iter().map(|i| i.pick_cost).collect(),
            place_cost: carrying.items.iter().map(|i| i.place_cost).collect(),
            slots,
            slot_start,
            action,
            claim,
            end_of,
            ends,
            goal_conds,
            choices,
            claim_words,
            goal_needs,
            free_goal,
            words,
            classes: Vec::new(),
            classes_tested: false,
            reach: Reachability::default(),
            needs: Vec::new(),
            pos: Vec::new(),
        };
        bound.classes = bound.all_classes(task, ground);
        Some(bound)
    }

    /// The bound at the costs of `task` (the task it was made for, its operators' costs
    /// changed, e.g. reduced by state-equation weights): a grounded operator costs what the
    /// relaxed operator standing for it costs. `None` where some move has no relaxed
    /// operator (its reduced cost is unknown; 0 would break the shortest drives).
    pub(crate) fn at_costs_of(&self, task: &RelaxedTask) -> Option<Self> {
        let c = self.carrying;
        let n = c.n_locs;
        let mut dist = vec![FAR; n * n];
        for l in 0..n {
            dist[l * n + l] = 0;
        }
        let mut pick_cost = vec![FAR; c.items.len()];
        let mut place_cost = vec![FAR; c.items.len()];
        let mut moves_seen = 0;
        let mut seen = vec![false; c.op_role.len()];
        for (o, op) in task.ops.iter().enumerate() {
            for m in task.originals_of(o) {
                let m = m as usize;
                match c.op_role[m] {
                    OpRole::Move => {
                        let (from, to) = c.move_ends[m];
                        let d = &mut dist[from as usize * n + to as usize];
                        *d = (*d).min(op.cost);
                        if !seen[m] {
                            moves_seen += 1;
                        }
                    }
                    OpRole::Pick(x) => pick_cost[x as usize] = pick_cost[x as usize].min(op.cost),
                    OpRole::Place(x) => {
                        place_cost[x as usize] = place_cost[x as usize].min(op.cost)
                    }
                    OpRole::Other => {}
                }
                seen[m] = true;
            }
        }
        if moves_seen < c.moves {
            return None;
        }
        // An item whose picks (or places) the relaxation left out: counted at nothing.
        for (x, item) in c.items.iter().enumerate() {
            if pick_cost[x] >= FAR && item.pick_cost < FAR {
                pick_cost[x] = 0;
            }
            if place_cost[x] >= FAR && item.place_cost < FAR {
                place_cost[x] = 0;
            }
        }
        close_distances(&mut dist, n);
        let least = |ops: &[u32]| {
            ops.iter()
                .map(|&o| task.ops[o as usize].cost)
                .min()
                .unwrap_or(FAR)
        };
        let choices = self
            .choices
            .iter()
            .map(|ch| GoalChoice {
                near_cost: least(&ch.near_ops),
                else_cost: least(&ch.else_ops),
                ..ch.clone()
            })
            .collect();
        Some(Self {
            dist,
            pick_cost,
            place_cost,
            choices,
            ..self.clone()
        })
    }

    fn d(&self, from: u32, to: u32) -> u64 {
        self.dist[from as usize * self.carrying.n_locs + to as usize]
    }

    fn slots_of(&self, o: u32) -> &[Slot] {
        let o = o as usize;
        &self.slots[self.slot_start[o] as usize..self.slot_start[o + 1] as usize]
    }

    /// Every item's place now: (location, held), or `None` where the state breaks the
    /// structure's invariants (then the bound is not used).
    fn positions(&mut self, state: &State) -> Option<u32> {
        let c = self.carrying;
        let mut robot = NONE;
        for (l, &a) in c.robot_atoms.iter().enumerate() {
            if test(state, a) {
                if robot != NONE {
                    return None;
                }
                robot = l as u32;
            }
        }
        if robot == NONE {
            return None;
        }
        let mut held = 0;
        self.pos.clear();
        for item in &c.items {
            let is_held = test(state, item.held);
            held += is_held as usize;
            let mut at = item.at.iter().filter(|&&(_, a)| test(state, a));
            let p = match (is_held, at.next(), at.next()) {
                (true, None, _) => (robot, true),
                (false, Some(&(l, _)), None) => (l, false),
                _ => return None,
            };
            self.pos.push(p);
        }
        if held + test(state, c.free) as usize != 1 {
            return None;
        }
        Some(robot)
    }

    /// The needs LM-cut's last cuts (of `node`) show, less those the state meets already.
    fn collect_needs(&mut self, lmcut: &LmCut, node: Option<u32>, state: &State, robot: u32) {
        let mut needs = std::mem::take(&mut self.needs);
        needs.clear();
        let Some(cuts) = lmcut.cuts_of(node) else {
            self.needs = needs;
            return;
        };
        let mut found: Vec<Need> = Vec::new();
        for k in 0..cuts.len() {
            let (ops, _) = cuts.get(k);
            let Some(&first) = ops.first() else { continue };
            let a0 = self.action[first as usize];
            let same_schema = a0 != NONE && ops.iter().all(|&o| self.action[o as usize] == a0);
            found.clear();
            for s in self.slots_of(first) {
                // Same schema: one need per parameter slot; else one per place.
                let matches = |t: &Slot| t.loc == s.loc && (!same_schema || t.key == s.key);
                if !same_schema && found.iter().any(|n| n.loc == s.loc) {
                    continue;
                }
                let mut need = Need {
                    loc: s.loc,
                    kind: s.kind,
                    items: vec![0; self.words],
                    conds: Vec::new(),
                };
                let mut everywhere = true;
                for &o in ops {
                    let mut any = false;
                    for t in self.slots_of(o).iter().filter(|t| matches(t)) {
                        any = true;
                        need.kind = need.kind.join(t.kind);
                        need.items[t.item as usize / 64] |= 1 << (t.item % 64);
                    }
                    if !any {
                        everywhere = false;
                        break;
                    }
                }
                if everywhere {
                    found.push(need);
                }
            }
            for need in found.drain(..) {
                if !self.met(&need, state, robot) && !needs.contains(&need) {
                    needs.push(need);
                }
            }
        }
        self.needs = needs;
    }

    /// Adds the needs of the slot classes that are landmarks here: found at the first state
    /// (every class tested), then tested again in each state where they are not met.
    fn class_needs(&mut self, lmcut: &LmCut, state: &State, robot: u32) {
        let classes = std::mem::take(&mut self.classes);
        let mut kept = Vec::with_capacity(classes.len());
        let first = !self.classes_tested;
        self.classes_tested = true;
        for (need, ops) in classes {
            if self.met(&need, state, robot) {
                // Met now; later states may need it again, so it stays, untested here.
                if !first {
                    kept.push((need, ops));
                }
                continue;
            }
            let task = lmcut.task();
            if self.reach.goal_reachable_without(task, state, &ops) {
                if !first {
                    kept.push((need, ops));
                }
                continue;
            }
            if !self.needs.contains(&need) {
                self.needs.push(need.clone());
            }
            kept.push((need, ops));
        }
        self.classes = kept;
    }

    /// Every slot class of the operators other than moves, picks and places: the relaxed
    /// operators with a slot of the same parameter at the same place, with the items they
    /// name there and the conditions on each item that all of them need.
    fn all_classes(&self, task: &RelaxedTask, ground: &GroundTask) -> Vec<(Need, Vec<u32>)> {
        let c = self.carrying;
        // Per class: the need, its operators, and per item its conditions so far (None
        // before the first operator naming it).
        type Entry = (Need, Vec<u32>, FastMap<u32, Vec<(u32, bool)>>);
        let mut by_slot: FastMap<(u32, u32), Entry> = FastMap::default();
        let mut member_slots = Vec::new();
        for o in 0..self.action.len() as u32 {
            // Picks and places need an item where they pick or put it: the goal's final
            // positions and the cuts show those, and testing every (item, container) pair
            // of a house would cost hundreds of explorations at the first state.
            let claim = self.claim[o as usize];
            let moves_an_item = claim == ALWAYS || (claim as usize) < c.items.len();
            if moves_an_item || self.slots_of(o).is_empty() {
                continue;
            }
            let members: Vec<u32> = task.originals_of(o as usize).collect();
            for s in self.slots_of(o) {
                let entry = by_slot.entry((s.key, s.loc)).or_insert_with(|| {
                    let need = Need {
                        loc: s.loc,
                        kind: s.kind,
                        items: vec![0; self.words],
                        conds: Vec::new(),
                    };
                    (need, Vec::new(), FastMap::default())
                });
                entry.0.kind = entry.0.kind.join(s.kind);
                entry.0.items[s.item as usize / 64] |= 1 << (s.item % 64);
                if entry.1.last() != Some(&o) {
                    entry.1.push(o);
                }
            }
            // The conditions each member puts on the item in each of its slots.
            for &m in &members {
                member_slots.clear();
                grounded_slots(ground, c, m, &mut member_slots);
                let op = &ground.operators[m as usize];
                for t in &member_slots {
                    let Some(entry) = by_slot.get_mut(&(t.key, t.loc)) else {
                        continue;
                    };
                    let object = c.items[t.item as usize].object;
                    let own = |a: &u32| {
                        ground.atoms[*a as usize].1 == [object]
                            && c.atom_role[*a as usize] == AtomRole::Other
                    };
                    let mine: Vec<(u32, bool)> = op
                        .pre_pos()
                        .iter()
                        .filter(|a| own(a))
                        .map(|&a| (a, true))
                        .chain(op.pre_neg().iter().filter(|a| own(a)).map(|&a| (a, false)))
                        .collect();
                    entry
                        .2
                        .entry(t.item)
                        .and_modify(|kept| kept.retain(|x| mine.contains(x)))
                        .or_insert(mine);
                }
            }
        }
        let mut classes: Vec<(Need, Vec<u32>)> = by_slot
            .into_values()
            .map(|(mut need, ops, conds)| {
                let mut conds: Vec<(u32, Vec<(u32, bool)>)> = conds.into_iter().collect();
                conds.sort_unstable();
                for (item, list) in conds {
                    for (atom, positive) in list {
                        // Where every operator bringing the condition about needs the item.
                        let bringers = bringers_of(ground, atom, positive);
                        let visit = common_place(ground, c, item, bringers);
                        need.conds.push(Cond {
                            item,
                            atom,
                            positive,
                            visit,
                        });
                    }
                }
                (need, ops)
            })
            .collect();
        // Deterministic order whatever the hash map's.
        classes.sort_by(|a, b| (a.0.loc, &a.0.items, &a.1).cmp(&(b.0.loc, &b.0.items, &b.1)));
        classes
    }

    /// The visits of item `x` that serving `need` takes: where its unmet conditions are
    /// brought about, and the need's place, unless `x` is there now and no condition takes
    /// it away (then what is missing may come to it: a jar at the machine filled where it
    /// stands, by pouring, and `x` need not move).
    fn visits_for(&self, need: &Need, x: u32, state: &State, out: &mut Vec<(u32, Kind)>) {
        let before = out.len();
        for cond in need.conds.iter().filter(|c| c.item == x) {
            if test(state, cond.atom) != cond.positive {
                if let Some(v) = cond.visit {
                    out.push(v);
                }
            }
        }
        let (l, held) = self.pos[x as usize];
        let there = l == need.loc
            && match need.kind {
                Kind::At => !held,
                Kind::Held => held,
                Kind::Either => true,
            };
        if out.len() > before || !there {
            out.push((need.loc, need.kind));
        }
    }

    /// Whether some item of the need is where it needs to be now.
    fn met(&self, need: &Need, state: &State, robot: u32) -> bool {
        let c = self.carrying;
        items_of(&need.items).any(|x| {
            let item = &c.items[x as usize];
            let at = item
                .at
                .iter()
                .any(|&(l, a)| l == need.loc && test(state, a));
            let held = robot == need.loc && test(state, item.held);
            let conds = need
                .conds
                .iter()
                .filter(|c| c.item == x)
                .all(|c| test(state, c.atom) == c.positive);
            conds
                && match need.kind {
                    Kind::At => at,
                    Kind::Held => held,
                    Kind::Either => at || held,
                }
        })
    }

    /// Item `x`'s walk through `visits` (place, kind) to `end`: its picks and places, and the
    /// least drive ending at each place it can visit last.
    fn item_walk(&self, x: u32, visits: &[(u32, Kind)], end: Option<End>) -> ItemWalk {
        let (p, held) = self.pos[x as usize];
        let done = match end {
            None => true,
            Some(End::At(e)) => e == p && !held,
            Some(End::Away(e)) => e != p && !held,
        };
        let mut walk = ItemWalk {
            still: false,
            hands: 0,
            lasts: [(NONE, FAR); MAX_EXACT_VISITS],
            n_lasts: 0,
            far: 0,
            extra: 0,
        };
        // A visit where the item is now, as the visit wants it, is made already (a dirty cup
        // at the dishwasher is washed where it stands): no drive, pick or put-down for it.
        let pending = |&&(l, kind): &&(u32, Kind)| {
            !(l == p
                && match kind {
                    Kind::At => !held,
                    Kind::Held => held,
                    Kind::Either => true,
                })
        };
        let any_pending = visits.iter().any(|v| pending(&v));
        if !any_pending && done {
            walk.still = true;
            return walk;
        }
        let mut locs = [0u32; MAX_VISITS];
        let mut n_locs = 0;
        let mut places = [0u32; MAX_VISITS + 1];
        let mut n_places = 0;
        for &(l, kind) in visits.iter().filter(pending).take(MAX_VISITS) {
            if !locs[..n_locs].contains(&l) {
                locs[n_locs] = l;
                n_locs += 1;
            }
            if kind == Kind::At && !places[..n_places].contains(&l) {
                places[n_places] = l;
                n_places += 1;
            }
        }
        // Held somewhere, and the hand must end free: put down somewhere after.
        if self.free_goal
            && end.is_none()
            && n_places == 0
            && visits.iter().filter(pending).any(|&(_, k)| k == Kind::Held)
        {
            n_places = 1;
        }
        match end {
            Some(End::At(e)) if !places[..n_places].contains(&e) => n_places += 1,
            // The last put-down is somewhere else than `e`: one of the places, or one more.
            Some(End::Away(e)) if places[..n_places].iter().all(|&l| l == e) => n_places += 1,
            _ => {}
        }
        let locs = &mut locs[..n_locs];
        if locs.is_empty() {
            walk.lasts[0] = (p, 0);
            walk.n_lasts = 1;
        } else if locs.len() <= MAX_EXACT_VISITS {
            for (k, &l) in locs.iter().enumerate() {
                walk.lasts[k] = (l, FAR);
            }
            walk.n_lasts = locs.len();
            walks_by_last(self, p, locs, 0, 0, &mut walk.lasts[..walk.n_lasts]);
        } else {
            walk.far = locs
                .iter()
                .map(|&l| self.d(p, l).saturating_add(self.finish(x, l, end)))
                .max()
                .unwrap_or(0);
        }
        // A need not met now needs the item picked (to be put or held there); each place
        // it must be put down needs a pick before it.
        let picks = if held {
            n_places.saturating_sub(1)
        } else {
            n_places.max(any_pending as usize)
        } as u64;
        // Saturating: an item no operator picks (or no drive reaches) costs "far".
        walk.hands = picks
            .saturating_mul(self.pick_cost[x as usize])
            .saturating_add((n_places as u64).saturating_mul(self.place_cost[x as usize]))
            .min(FAR);
        walk
    }

    /// The least drive from `at` to where item `x` must end.
    fn finish(&self, x: u32, at: u32, end: Option<End>) -> u64 {
        self.finish_with(x, at, end, |_| 0)
    }

    /// The least drive from `at` to where item `x` must end (some place `l`), plus `on(l)`
    /// (the drive on from there to what follows).
    fn finish_with(&self, x: u32, at: u32, end: Option<End>, on: impl Fn(u32) -> u64) -> u64 {
        let c = self.carrying;
        match end {
            None => on(at),
            Some(End::At(e)) => self.d(at, e).saturating_add(on(e)),
            Some(End::Away(e)) => c.items[x as usize]
                .at
                .iter()
                .filter(|&&(l, _)| l != e)
                .map(|&(l, _)| self.d(at, l).saturating_add(on(l)))
                .min()
                .unwrap_or(FAR),
        }
    }

    /// The transport bound and the items whose picks and places it claims.
    fn bound(&self, state: &State, robot: u32, claimed: &mut [u64], choose: bool) -> u64 {
        let c = self.carrying;
        let n_items = c.items.len();
        // How many needs (and ends) each item could serve: an item in one need only is
        // interchangeable with the others of that need, so only the cheapest matters.
        let mut uses = vec![0u32; n_items];
        for need in &self.needs {
            for x in items_of(&need.items) {
                uses[x as usize] += 1;
            }
        }
        for &(x, _) in &self.ends {
            uses[x as usize] += 1;
        }
        // The visits the goal's own literals on items take, in this state.
        let mut visits: Vec<Vec<(u32, Kind)>> = vec![Vec::new(); n_items];
        for &(x, (g, positive), cond) in &self.goal_conds {
            if test(state, g) != positive && test(state, cond.atom) != cond.positive {
                if let Some(v) = cond.visit {
                    if !visits[x as usize].contains(&v) {
                        if visits[x as usize].is_empty() {
                            uses[x as usize] += 1;
                        }
                        visits[x as usize].push(v);
                    }
                }
            }
        }
        // The goal's literals on items charged one of two ways, where unmet now.
        let mut choice_of: Vec<Option<u32>> = vec![None; n_items];
        for (k, ch) in self.choices.iter().enumerate().filter(|_| choose) {
            let (g, positive) = ch.literal;
            if test(state, g) != positive && choice_of[ch.item as usize].is_none() {
                choice_of[ch.item as usize] = Some(k as u32);
                uses[ch.item as usize] += 1;
            }
        }
        let end = |x: u32| self.end_of[x as usize];
        // Per need, its candidates: items that could serve elsewhere too, and the group of
        // those that serve only it (`GROUP | index`), which the drives treat as one item
        // standing wherever its nearest member is.
        let mut groups: Vec<Group> = Vec::new();
        let mut candidates: Vec<Vec<u32>> = Vec::with_capacity(self.needs.len());
        for need in &self.needs {
            let mut list = Vec::new();
            let mut members = Vec::new();
            for x in items_of(&need.items) {
                if self.pick_cost[x as usize] >= FAR || self.place_cost[x as usize] >= FAR {
                    continue;
                }
                if uses[x as usize] > 1 {
                    list.push(x);
                } else {
                    let mut single = Vec::new();
                    self.visits_for(need, x, state, &mut single);
                    members.push((x, self.item_walk(x, &single, end(x))));
                }
            }
            if !members.is_empty() {
                list.push(GROUP | groups.len() as u32);
                groups.push(self.group(members));
            }
            candidates.push(list);
        }
        // Leave out the needs with most candidates until the assignments are few enough.
        let mut active: Vec<usize> = (0..self.needs.len())
            .filter(|&k| !candidates[k].is_empty())
            .collect();
        loop {
            let product = active
                .iter()
                .try_fold(1usize, |p, &k| p.checked_mul(candidates[k].len()))
                .unwrap_or(usize::MAX);
            if product <= MAX_ASSIGNMENTS {
                break;
            }
            let widest = (0..active.len())
                .max_by_key(|&i| candidates[active[i]].len())
                .expect("a product over 1 has a need");
            active.remove(widest);
        }
        // The items the bound may charge: every item of an active need, and the items the
        // goal puts elsewhere.
        claimed.fill(0);
        for &k in &active {
            for (w, &bits) in claimed.iter_mut().zip(&self.needs[k].items) {
                *w |= bits;
            }
        }
        for &(x, e) in &self.ends {
            let (p, held) = self.pos[x as usize];
            let done = match e {
                End::At(l) => p == l && !held,
                End::Away(l) => p != l && !held,
            };
            if !done {
                claimed[x as usize / 64] |= 1 << (x % 64);
            }
        }
        for (x, v) in visits.iter().enumerate() {
            if !v.is_empty() || choice_of[x].is_some() {
                claimed[x / 64] |= 1 << (x % 64);
            }
        }
        for k in choice_of.iter().flatten() {
            let marker = n_items + *k as usize;
            claimed[marker / 64] |= 1 << (marker % 64);
        }
        if claimed.iter().all(|&w| w == 0) {
            return 0;
        }
        let mut involved: Vec<u32> = active
            .iter()
            .flat_map(|&k| candidates[k].iter().copied())
            .filter(|&x| x & GROUP == 0)
            .chain(self.ends.iter().map(|&(x, _)| x))
            .chain(
                (0..n_items as u32)
                    .filter(|&x| !visits[x as usize].is_empty() || choice_of[x as usize].is_some()),
            )
            .collect();
        involved.sort_unstable();
        involved.dedup();
        let mut best = FAR;
        let problem = Assignment {
            state,
            robot,
            active: &active,
            candidates: &candidates,
            involved: &involved,
            groups: &groups,
            choice_of: &choice_of,
            end: &end,
        };
        let mut scratch = Drives::default();
        self.assign(&problem, 0, &mut visits, &mut scratch, &mut best);
        // Nothing reachable (or no item can be moved): leave it to LM-cut.
        if best >= FAR {
            return 0;
        }
        best
    }

    /// The group of interchangeable items `members` (each with its walk).
    fn group(&self, members: Vec<(u32, ItemWalk)>) -> Group {
        let n = self.carrying.n_locs;
        let near = (0..n as u32)
            .map(|l| {
                members
                    .iter()
                    .map(|&(y, _)| self.d(l, self.pos[y as usize].0))
                    .min()
                    .unwrap_or(FAR)
            })
            .collect();
        let floor = members
            .iter()
            .map(|(y, w)| w.cost_to(self, *y, self.end_of[*y as usize], |_| 0))
            .min()
            .unwrap_or(FAR);
        Group {
            members,
            near,
            floor,
        }
    }

    /// Cheapest assignment of needs `a.active[k..]` to their candidates, given `visits` so
    /// far (and the groups chosen, in `scratch.chosen`); keeps the least total in `best`.
    fn assign(
        &self,
        a: &Assignment<'_>,
        k: usize,
        visits: &mut [Vec<(u32, Kind)>],
        scratch: &mut Drives,
        best: &mut u64,
    ) {
        if k == a.active.len() {
            // Each item's own walk, picks and places: a floor under the total with the
            // drives between items, so an assignment already dearer is dropped here.
            scratch.movers.clear();
            let mut total = 0u64;
            for &g in &scratch.chosen {
                total = total.saturating_add(a.groups[g as usize].floor);
                scratch.movers.push(Mover::Group(g));
            }
            for &x in a.involved {
                if total >= *best {
                    return;
                }
                let end = (a.end)(x);
                let own = &mut visits[x as usize];
                match a.choice_of[x as usize] {
                    None => {
                        let walk = self.item_walk(x, own, end);
                        total = total.saturating_add(walk.cost_to(self, x, end, |_| 0));
                        if !walk.still {
                            scratch.movers.push(Mover::Item(x, walk, None));
                        }
                    }
                    Some(k) => {
                        // The goal's literal brought about where its cheapest operator
                        // needs the item, or by another operator anywhere.
                        let choice = &self.choices[k as usize];
                        own.push(choice.place);
                        let near = self
                            .item_walk(x, own, end)
                            .charging(choice.near_cost, self.pos[x as usize].0);
                        own.pop();
                        let far = self
                            .item_walk(x, own, end)
                            .charging(choice.else_cost, self.pos[x as usize].0);
                        let floor =
                            near.cost_to(self, x, end, |_| 0)
                                .min(far.cost_to(self, x, end, |_| 0));
                        total = total.saturating_add(floor);
                        scratch.movers.push(Mover::Item(x, near, Some(far)));
                    }
                }
            }
            if total >= *best {
                return;
            }
            let value = self.with_drives(a.robot, a.groups, scratch, total);
            *best = (*best).min(value);
            return;
        }
        let need = &self.needs[a.active[k]];
        for &x in &a.candidates[a.active[k]] {
            if x & GROUP != 0 {
                scratch.chosen.push(x & !GROUP);
                self.assign(a, k + 1, visits, scratch, best);
                scratch.chosen.pop();
                continue;
            }
            let before = visits[x as usize].len();
            self.visits_for(need, x, a.state, &mut visits[x as usize]);
            self.assign(a, k + 1, visits, scratch, best);
            visits[x as usize].truncate(before);
        }
    }

    /// The drive from `l` to mover `m`'s place (a group's nearest member's).
    fn arrive(&self, groups: &[Group], m: &Mover, l: u32) -> u64 {
        match *m {
            Mover::Item(x, _, _) => self.d(l, self.pos[x as usize].0),
            Mover::Group(g) => groups[g as usize].near[l as usize],
        }
    }

    /// Mover `m`'s walk, picks and places, then the drive on to `next`'s place (none: the
    /// robot's last place); a group's least over its members.
    fn depart(&self, groups: &[Group], m: &Mover, next: Option<&Mover>) -> u64 {
        let one = |y: u32, w: &ItemWalk| {
            let end = self.end_of[y as usize];
            match next {
                None => w.cost_to(self, y, end, |_| 0),
                Some(n) => w.cost_to(self, y, end, |l| self.arrive(groups, n, l)),
            }
        };
        match m {
            Mover::Item(x, w, None) => one(*x, w),
            Mover::Item(x, w, Some(v)) => one(*x, w).min(one(*x, v)),
            Mover::Group(g) => groups[*g as usize]
                .members
                .iter()
                .map(|(y, w)| one(*y, w))
                .min()
                .unwrap_or(FAR),
        }
    }

    /// The movers' walks (`total`; the movers in `d.movers`) plus the drives between them
    /// with nothing the bound counts in hand. The robot carries one item at a time, so the
    /// walks' stretches of driving are disjoint, and the rest of its driving balances: it
    /// leaves the robot's start and each place an item's walk ends, and reaches each place
    /// an item is picked from, or the robot's last place (free). Its least cost is an
    /// assignment of departures to arrivals: the start to the first item picked (the robot
    /// drives there before any), each item's end to some item's place or the robot's last
    /// place, where an item's walk ends chosen with what follows it. An item put down on
    /// the way and picked up again leaves and reaches the same place: the two cancel. A
    /// group's entries are its members' least, so never above the member a plan uses.
    fn with_drives(&self, robot: u32, groups: &[Group], d: &mut Drives, total: u64) -> u64 {
        let n = d.movers.len();
        if n == 0 {
            return total;
        }
        if n > MAX_MATCHED {
            let first = d
                .movers
                .iter()
                .map(|m| self.arrive(groups, m, robot))
                .min()
                .unwrap_or(0);
            return total.saturating_add(first).min(FAR);
        }
        let size = n + 1;
        d.cost.clear();
        d.cost.resize(size * size, FAR);
        // Row 0 is the robot's start (never straight to its last place: an item waits),
        // row i + 1 mover i; column j < n mover j's place, column n the robot's last place.
        for (j, m) in d.movers.iter().enumerate() {
            d.cost[j] = self.arrive(groups, m, robot);
        }
        for (i, m) in d.movers.iter().enumerate() {
            let row = (i + 1) * size;
            for (j, next) in d.movers.iter().enumerate() {
                d.cost[row + j] = self.depart(groups, m, Some(next));
            }
            d.cost[row + n] = self.depart(groups, m, None);
        }
        min_matching(size, &d.cost, &mut d.work).max(total)
    }

    /// The larger of `lm` (LM-cut's value for `state`, whose cuts `lmcut` filed under
    /// `node`) and the transport bound plus the cuts it leaves LM-cut.
    pub(crate) fn improve(
        &mut self,
        lmcut: &LmCut,
        state: &State,
        node: Option<u32>,
        lm: u64,
    ) -> u64 {
        let Some(robot) = self.positions(state) else {
            return lm;
        };
        self.collect_needs(lmcut, node, state, robot);
        self.class_needs(lmcut, state, robot);
        for k in 0..self.goal_needs.len() {
            let need = &self.goal_needs[k];
            if !self.met(need, state, robot) && !self.needs.contains(need) {
                self.needs.push(need.clone());
            }
        }
        drop_dominated(&mut self.needs);
        // The bound claims the picks and places of every item a need could take, and the
        // cuts with any of them leave LM-cut's share: needs of many items can cost LM-cut
        // more than they add. So three variants, the best kept: every need; the needs of a
        // few items; only the goal's final positions.
        let all = std::mem::take(&mut self.needs);
        let mut best = lm;
        let mut claimed = vec![0u64; self.claim_words];
        let mut tried: Vec<usize> = Vec::new();
        'variants: for variant in 0..3 {
            self.needs.clear();
            self.needs.extend(
                all.iter()
                    .filter(|n| match variant {
                        0 => true,
                        1 => n.items.iter().map(|w| w.count_ones()).sum::<u32>() <= FEW_ITEMS,
                        _ => false,
                    })
                    .cloned(),
            );
            if tried.contains(&self.needs.len()) {
                continue;
            }
            tried.push(self.needs.len());
            // Also without the goal's choices: claiming their operators can cost LM-cut
            // more than the choices add.
            let passes: &[bool] = if !self.choices.is_empty() {
                &[true, false]
            } else {
                &[true]
            };
            for &choose in passes {
                let transport = self.bound(state, robot, &mut claimed, choose);
                if transport == 0 {
                    continue;
                }
                let Some(cuts) = lmcut.cuts_of(node) else {
                    break 'variants;
                };
                let mut kept = 0u64;
                for k in 0..cuts.len() {
                    let (ops, weight) = cuts.get(k);
                    let hit = ops.iter().any(|&o| match self.claim[o as usize] {
                        UNCLAIMED => false,
                        ALWAYS => true,
                        x => claimed[x as usize / 64] & (1 << (x % 64)) != 0,
                    });
                    if !hit {
                        kept += weight;
                    }
                }
                best = best.max(kept + transport);
            }
        }
        self.needs = all;
        best
    }
}

/// What [`TransportBound::assign`] searches over: the needs in play, each one's candidate
/// items, every item whose cost counts, and where the goal leaves each item.
struct Assignment<'a> {
    state: &'a State,
    robot: u32,
    active: &'a [usize],
    candidates: &'a [Vec<u32>],
    involved: &'a [u32],
    groups: &'a [Group],
    /// Per item, the [`GoalChoice`] its walk takes one of two ways, if any.
    choice_of: &'a [Option<u32>],
    end: &'a dyn Fn(u32) -> Option<End>,
}

/// The one place (and how) where every operator of `ops` needs item `x`, if they share one.
fn common_place(ground: &GroundTask, c: &Carrying, x: u32, ops: &[u32]) -> Option<(u32, Kind)> {
    let mut common: Option<(u32, Kind)> = None;
    for &o in ops {
        match (common, place_needed(ground, c, x, o)) {
            (_, None) => return None,
            (None, h) => common = h,
            (Some(p), Some(h)) if p == h => {}
            _ => return None,
        }
    }
    common
}

/// The goal's literals `pos`, `not neg` that are on one item, each with the item and the
/// grounded operators that bring it about (none left out: a literal no operator brings
/// about comes with an empty list).
fn goal_item_literals<'a>(
    ground: &'a GroundTask,
    c: &'a Carrying,
    pos: &'a [u32],
    neg: &'a [u32],
) -> impl Iterator<Item = ((u32, bool), u32, &'a [u32])> + 'a {
    pos.iter()
        .map(|&a| (a, true))
        .chain(neg.iter().map(|&a| (a, false)))
        .filter_map(move |(g, positive)| {
            let x = item_literal(ground, c, g)?;
            Some(((g, positive), x, bringers_of(ground, g, positive)))
        })
}

/// The grounded operators that make atom `a` true (`positive`) or false.
fn bringers_of(ground: &GroundTask, a: u32, positive: bool) -> &[u32] {
    let index = ground.index();
    if positive {
        index.adders.get(a as usize)
    } else {
        index.deleters.get(a as usize)
    }
}

/// The item a literal is on: its atom names the item and no other item or place (and is
/// not the carrying structure's own: position, hand, robot).
fn item_literal(ground: &GroundTask, c: &Carrying, a: u32) -> Option<u32> {
    if c.atom_role[a as usize] != AtomRole::Other {
        return None;
    }
    let args = &ground.atoms[a as usize].1;
    let is_place = |o: u32| {
        c.robot_atoms
            .iter()
            .any(|&r| ground.atoms[r as usize].1.first() == Some(&o))
    };
    let x = c.items.iter().position(|i| args.contains(&i.object))? as u32;
    let object = c.items[x as usize].object;
    args.iter()
        .all(|&o| o == object || !(is_place(o) || c.items.iter().any(|i| i.object == o)))
        .then_some(x)
}

/// The places the goal's own literals on items make them visit (`TransportBound::goal_conds`):
/// for each literal on one item (its atom names the item and no other item or place), the
/// place where every operator bringing it about needs the item, and, for each literal on
/// the item that all of those operators need, the place where every operator bringing
/// *that* about needs it (a cup to be filled with coffee must be clean first, and only the
/// dishwasher cleans). Each is a landmark while unmet: some operator of the set occurs.
fn goal_conditions(
    ground: &GroundTask,
    c: &Carrying,
    pos: &[u32],
    neg: &[u32],
) -> Vec<(u32, (u32, bool), Cond)> {
    let own_item = |a: u32| item_literal(ground, c, a);
    let mut out = Vec::new();
    for ((g, positive), x, ops) in goal_item_literals(ground, c, pos, neg) {
        if ops.is_empty() {
            continue;
        }
        let cond = |atom: u32, positive: bool| Cond {
            item: x,
            atom,
            positive,
            visit: common_place(ground, c, x, bringers_of(ground, atom, positive)),
        };
        let first = cond(g, positive);
        if first.visit.is_some() {
            out.push((x, (g, positive), first));
        }
        // The literals on `x` every bringer needs.
        let mut shared: Option<Vec<(u32, bool)>> = None;
        for &o in ops {
            let op = &ground.operators[o as usize];
            let mine: Vec<(u32, bool)> = op
                .pre_pos()
                .iter()
                .map(|&a| (a, true))
                .chain(op.pre_neg().iter().map(|&a| (a, false)))
                .filter(|&(a, _)| own_item(a) == Some(x))
                .collect();
            match &mut shared {
                None => shared = Some(mine),
                Some(kept) => kept.retain(|l| mine.contains(l)),
            }
        }
        for (a, p) in shared.unwrap_or_default() {
            let second = cond(a, p);
            if second.visit.is_some() {
                out.push((x, (g, positive), second));
            }
        }
    }
    out
}

/// A goal literal on one item that operators needing the item at different places bring
/// about (coffee made in the cup at the machine, 50, or poured into it anywhere, 200): any
/// plan runs one of them, so the item either visits the cheapest one's place and pays at
/// least what the operators there cost, or pays at least the others' least.
#[derive(Debug, Clone)]
struct GoalChoice {
    item: u32,
    literal: (u32, bool),
    place: (u32, Kind),
    /// Relaxed operators standing for the bringers at `place`, and for the others.
    near_ops: Vec<u32>,
    else_ops: Vec<u32>,
    near_cost: u64,
    else_cost: u64,
}

/// The [`GoalChoice`]s of the goal literals `pos`, `not neg` on items that no single place
/// serves, claiming their bringers' relaxed operators of `task` in `claim` (markers after
/// the items). A literal whose bringers share a relaxed operator with anything else, or
/// with a claim already made, is left out.
fn goal_choices(
    task: &RelaxedTask,
    ground: &GroundTask,
    c: &Carrying,
    pos: &[u32],
    neg: &[u32],
    claim: &mut [u32],
) -> Vec<GoalChoice> {
    let image = task.image_of_grounded();
    let relaxed_of = |g: u32| {
        image
            .get(g as usize)
            .copied()
            .filter(|&o| (o as usize) < task.ops.len())
    };
    let mut out = Vec::new();
    for ((g, positive), x, bringers) in goal_item_literals(ground, c, pos, neg) {
        if bringers.is_empty() || common_place(ground, c, x, bringers).is_some() {
            continue;
        }
        // Where each bringer needs the item, and the relaxed operator standing for it.
        let placed: Vec<(u32, Option<(u32, Kind)>)> = bringers
            .iter()
            .filter_map(|&b| relaxed_of(b).map(|o| (o, place_needed(ground, c, x, b))))
            .collect();
        let Some(&(_, Some(place))) = placed
            .iter()
            .min_by_key(|&&(o, p)| (task.ops[o as usize].cost, p.is_none()))
        else {
            continue;
        };
        // Each relaxed operator must stand for bringers of this literal only, unclaimed.
        let exclusive = placed.iter().all(|&(o, _)| {
            claim[o as usize] == UNCLAIMED
                && task
                    .originals_of(o as usize)
                    .all(|m| bringers.binary_search(&m).is_ok())
        });
        if !exclusive {
            continue;
        }
        let marker = (c.items.len() + out.len()) as u32;
        let mut near_ops = Vec::new();
        let mut else_ops = Vec::new();
        for &(o, p) in &placed {
            claim[o as usize] = marker;
            let list = if p == Some(place) {
                &mut near_ops
            } else {
                &mut else_ops
            };
            if !list.contains(&o) {
                list.push(o);
            }
        }
        let least = |ops: &[u32]| {
            ops.iter()
                .map(|&o| task.ops[o as usize].cost)
                .min()
                .unwrap_or(FAR)
        };
        out.push(GoalChoice {
            item: x,
            literal: (g, positive),
            place,
            near_cost: least(&near_ops),
            else_cost: least(&else_ops),
            near_ops,
            else_ops,
        });
    }
    out
}

/// Where grounded operator `o` needs item `x`: put at a container, or held at the robot's
/// place; `None` if it names no place for it.
fn place_needed(ground: &GroundTask, c: &Carrying, x: u32, o: u32) -> Option<(u32, Kind)> {
    let op = &ground.operators[o as usize];
    let mut here = None;
    for &a in op.pre_pos() {
        match c.atom_role[a as usize] {
            AtomRole::At { item, loc } if item == x => return Some((loc, Kind::At)),
            AtomRole::Held(item) if item == x && c.op_robot_loc[o as usize] != NONE => {
                here = Some((c.op_robot_loc[o as usize], Kind::Held))
            }
            _ => {}
        }
    }
    here
}

/// Leaves out the needs that another need at the same place implies (its items a subset,
/// its kind as strict or putting where the other holds): the item that meets the stronger meets them at no extra cost, so
/// they never raise the bound, and they multiply the assignments tried.
fn drop_dominated(needs: &mut Vec<Need>) {
    let implies = |a: &Need, b: &Need| {
        a.loc == b.loc
            // Put there implies held there, just before.
            && (a.kind == b.kind || b.kind == Kind::Either || (a.kind, b.kind) == (Kind::At, Kind::Held))
            && a.items.iter().zip(&b.items).all(|(x, y)| x & !y == 0)
            // Conditions make a need stronger: only the same ones, or none, are implied.
            && (b.conds.is_empty() || a.conds == b.conds)
    };
    let mut k = 0;
    while k < needs.len() {
        let dominated = (0..needs.len())
            .any(|j| j != k && implies(&needs[j], &needs[k]) && (needs[j] != needs[k] || j < k));
        if dominated {
            needs.remove(k);
        } else {
            k += 1;
        }
    }
}

/// Relaxed reachability with some operators left out: does the goal stay reachable?
#[derive(Debug, Default, Clone)]
struct Reachability {
    reached: Vec<bool>,
    missing: Vec<u32>,
    disabled: Vec<bool>,
    stack: Vec<u32>,
}

impl Reachability {
    /// Whether `task`'s goal is relaxed-reachable from `state` without the operators `left_out`.
    fn goal_reachable_without(
        &mut self,
        task: &RelaxedTask,
        state: &State,
        left_out: &[u32],
    ) -> bool {
        let n_ops = task.ops.len();
        self.reached.clear();
        self.reached.resize(task.facts, false);
        self.disabled.clear();
        self.disabled.resize(n_ops, false);
        for &o in left_out {
            self.disabled[o as usize] = true;
        }
        self.missing.clear();
        self.missing
            .extend((0..n_ops).map(|o| task.pre_of(o).len() as u32));
        self.stack.clear();
        task.initial_facts_into(state, &mut self.stack);
        for &f in &self.stack {
            self.reached[f as usize] = true;
        }
        let goal = task.goal_fact as usize;
        while let Some(f) = self.stack.pop() {
            if f as usize == goal {
                return true;
            }
            for &o in task.consumers_of(f as usize) {
                let o = o as usize;
                self.missing[o] -= 1;
                if self.missing[o] == 0 && !self.disabled[o] {
                    for &a in task.adds_of(o) {
                        if !self.reached[a as usize] {
                            self.reached[a as usize] = true;
                            self.stack.push(a);
                        }
                    }
                }
            }
        }
        self.reached[goal]
    }
}

/// The items of a bit set, ascending.
fn items_of(bits: &[u64]) -> impl Iterator<Item = u32> + '_ {
    bits.iter().enumerate().flat_map(|(w, &word)| {
        let mut rest = word;
        std::iter::from_fn(move || {
            (rest != 0).then(|| {
                let b = rest.trailing_zeros();
                rest &= rest - 1;
                w as u32 * 64 + b
            })
        })
    })
}

/// The least drive from `at` through `locs[k..]` in any order, given `sofar`, kept per last
/// place in `out` (one entry per place, filled with `FAR`).
fn walks_by_last(
    t: &TransportBound<'_>,
    at: u32,
    locs: &mut [u32],
    k: usize,
    sofar: u64,
    out: &mut [(u32, u64)],
) {
    if k == locs.len() {
        if let Some(e) = out.iter_mut().find(|e| e.0 == at) {
            e.1 = e.1.min(sofar);
        }
        return;
    }
    for i in k..locs.len() {
        locs.swap(k, i);
        let next = locs[k];
        walks_by_last(
            t,
            next,
            locs,
            k + 1,
            sofar.saturating_add(t.d(at, next)),
            out,
        );
        locs.swap(k, i);
    }
}

/// One item's walk for the bound: what its picks and places cost, and its least drive
/// through its places per place visited last (or a single detour's, `far`, where it has too
/// many places to order exactly).
#[derive(Debug, Clone, Copy)]
struct ItemWalk {
    /// Nothing to do: already where it must end, no need left.
    still: bool,
    hands: u64,
    lasts: [(u32, u64); MAX_EXACT_VISITS],
    n_lasts: usize,
    far: u64,
    /// Operators' costs the walk's variant charges on top ([`GoalChoice`]).
    extra: u64,
}

impl ItemWalk {
    /// The walk with `cost` charged on top; a walk with nothing to do becomes one that
    /// starts and ends at `at` (so the charge counts).
    fn charging(mut self, cost: u64, at: u32) -> Self {
        if self.still {
            self.still = false;
            self.hands = 0;
            self.lasts[0] = (at, 0);
            self.n_lasts = 1;
        }
        self.extra = cost;
        self
    }

    /// The least cost of the walk ending where item `x` must (`end`), at some place `l`,
    /// plus `on(l)` (the drive on to what follows).
    fn cost_to(
        &self,
        t: &TransportBound<'_>,
        x: u32,
        end: Option<End>,
        on: impl Fn(u32) -> u64,
    ) -> u64 {
        if self.still {
            return 0;
        }
        let drive = if self.n_lasts == 0 {
            // The detour bound has no last place: the drive on counts nothing (weaker).
            self.far
        } else {
            self.lasts[..self.n_lasts]
                .iter()
                .map(|&(l, w)| w.saturating_add(t.finish_with(x, l, end, &on)))
                .min()
                .unwrap_or(FAR)
        };
        drive
            .saturating_add(self.hands)
            .saturating_add(self.extra)
            .min(FAR)
    }
}

/// Items that serve one need only, each as good as another there: what the drives see of
/// them is their nearest member from each place, and their members' least walks.
struct Group {
    members: Vec<(u32, ItemWalk)>,
    /// Per location, the drive to the nearest member.
    near: Vec<u64>,
    /// The least of the members' walks with picks and places.
    floor: u64,
}

/// An item the bound moves, or a group of which one member moves.
// Movers live in a buffer reused across assignments; boxing the walks would allocate per leaf.
#[allow(clippy::large_enum_variant)]
enum Mover {
    /// An item and its walk, or the least of two walks ([`GoalChoice`]'s variants).
    Item(u32, ItemWalk, Option<ItemWalk>),
    Group(u32),
}

/// Buffers of [`TransportBound::with_drives`], reused across an evaluation's assignments.
#[derive(Default)]
struct Drives {
    movers: Vec<Mover>,
    /// The groups chosen so far by the assignment.
    chosen: Vec<u32>,
    cost: Vec<u64>,
    work: Vec<i64>,
}

/// The least total of a perfect matching of rows to columns in the square `size` x `size`
/// matrix `cost` (row-major; `FAR` where a pair is not allowed), `FAR` if none is finite.
/// The shortest-augmenting-path method with row and column potentials, O(size³).
fn min_matching(size: usize, cost: &[u64], work: &mut Vec<i64>) -> u64 {
    // Entries above any finite total stand for "not allowed" without overflowing.
    const BIG: i64 = 1 << 40;
    let at = |i: usize, j: usize| cost[i * size + j].min(BIG as u64) as i64;
    let n = size + 1;
    work.clear();
    work.resize(6 * n, 0);
    let (row_pot, rest) = work.split_at_mut(n);
    let (col_pot, rest) = rest.split_at_mut(n);
    let (slack, rest) = rest.split_at_mut(n);
    let (row_of, rest) = rest.split_at_mut(n);
    let (way, used) = rest.split_at_mut(n);
    // Columns and rows are numbered from 1; column 0 is the free row being placed.
    for i in 1..n {
        row_of[0] = i as i64;
        let mut col = 0usize;
        slack.fill(i64::MAX);
        used.fill(0);
        loop {
            used[col] = 1;
            let r = row_of[col] as usize;
            let mut delta = i64::MAX;
            let mut next = 0usize;
            for j in 1..n {
                if used[j] != 0 {
                    continue;
                }
                let reduced = at(r - 1, j - 1) - row_pot[r] - col_pot[j];
                if reduced < slack[j] {
                    slack[j] = reduced;
                    way[j] = col as i64;
                }
                if slack[j] < delta {
                    delta = slack[j];
                    next = j;
                }
            }
            for j in 0..n {
                if used[j] != 0 {
                    row_pot[row_of[j] as usize] += delta;
                    col_pot[j] -= delta;
                } else {
                    slack[j] -= delta;
                }
            }
            col = next;
            if row_of[col] == 0 {
                break;
            }
        }
        loop {
            let prev = way[col] as usize;
            row_of[col] = row_of[prev];
            col = prev;
            if col == 0 {
                break;
            }
        }
    }
    let total: i64 = (1..n).map(|j| at(row_of[j] as usize - 1, j - 1)).sum();
    if total >= BIG {
        FAR
    } else {
        total as u64
    }
}

/// The slots of grounded operator `m`: items it needs at (or puts at) a container, and items
/// it needs held at the robot's location.
fn grounded_slots(ground: &GroundTask, c: &Carrying, m: u32, out: &mut Vec<Slot>) {
    let op = &ground.operators[m as usize];
    let action = c.op_action[m as usize];
    let args = op.args();
    let param = |object: u32| args.iter().position(|&a| a == object).unwrap_or(args.len()) as u32;
    let key = |object: u32, kind: u32| (action << 10) | (param(object).min(255) << 2) | kind;
    for &a in op.pre_pos() {
        match c.atom_role[a as usize] {
            AtomRole::At { item, loc } => out.push(Slot {
                key: key(ground.atoms[a as usize].1[0], 0),
                loc,
                item,
                kind: Kind::At,
            }),
            AtomRole::Held(item) if c.op_robot_loc[m as usize] != NONE => out.push(Slot {
                key: key(ground.atoms[a as usize].1[0], 1),
                loc: c.op_robot_loc[m as usize],
                item,
                kind: Kind::Held,
            }),
            _ => {}
        }
    }
    for &a in op.add() {
        if let AtomRole::At { item, loc } = c.atom_role[a as usize] {
            out.push(Slot {
                key: key(ground.atoms[a as usize].1[0], 2),
                loc,
                item,
                kind: Kind::At,
            });
        }
    }
}

/// LM-cut plus the transport bound (module docs).
pub struct TransportLmCut<'g> {
    lmcut: LmCut,
    bound: TransportBound<'g>,
}

impl<'g> TransportLmCut<'g> {
    /// On LM-cut's relaxed task `task` (plain or projected) of `ground` with `goal`; the task
    /// back where `ground` has no carrying structure.
    pub fn new(
        task: RelaxedTask,
        ground: &'g GroundTask,
        goal: &GoalSpec,
    ) -> Result<Self, Box<RelaxedTask>> {
        match TransportBound::new(&task, ground, goal) {
            Some(bound) => Ok(Self {
                lmcut: LmCut::new(task),
                bound,
            }),
            None => Err(Box::new(task)),
        }
    }

    fn compute(
        &mut self,
        state: &State,
        node: Option<u32>,
        parent: Option<(u32, u32)>,
    ) -> Evaluation {
        let eval = self.lmcut.compute(state, node, parent);
        let Some(lm) = eval.value else {
            return eval;
        };
        Evaluation {
            value: Some(self.bound.improve(&self.lmcut, state, node, lm)),
            preferred: Vec::new(),
        }
    }
}

impl Heuristic for TransportLmCut<'_> {
    fn evaluate(&mut self, state: &State) -> Evaluation {
        self.compute(state, None, None)
    }
    fn evaluate_node(
        &mut self,
        state: &State,
        node: u32,
        parent: Option<(u32, u32)>,
    ) -> Evaluation {
        self.compute(state, Some(node), parent)
    }
    fn admissible(&self) -> bool {
        true
    }
    /// LM-cut's bound from its cuts that miss `op` (the estimate may be above LM-cut's;
    /// `h - cost` holds for it too).
    fn successor_bound(&self, op: u32, cost: u64, h: u64) -> u64 {
        self.lmcut.successor_bound(op, cost, h)
    }
}

#[cfg(test)]
mod tests {
    use super::{min_matching, FAR};
    use proptest::prelude::*;

    /// The least perfect matching by trying every permutation.
    fn by_permutations(size: usize, cost: &[u64]) -> u64 {
        fn go(size: usize, cost: &[u64], row: usize, used: &mut [bool], sofar: u64) -> u64 {
            if row == size {
                return sofar;
            }
            let mut best = FAR;
            for col in 0..size {
                let c = cost[row * size + col];
                if !used[col] && c < FAR {
                    used[col] = true;
                    best = best.min(go(size, cost, row + 1, used, sofar + c));
                    used[col] = false;
                }
            }
            best
        }
        go(size, cost, 0, &mut vec![false; size], 0)
    }

    proptest! {
        /// The potentials method finds the least matching, with pairs not allowed among them
        /// (and `FAR` where every matching uses one).
        #[test]
        fn matching_is_least(size in 1usize..7, entries in proptest::collection::vec(0u64..60, 49), banned in proptest::collection::vec(any::<bool>(), 49), ban in any::<bool>()) {
            let cost: Vec<u64> = (0..size * size)
                .map(|k| if ban && banned[k] && k % 3 == 0 { FAR } else { entries[k] })
                .collect();
            let mut work = Vec::new();
            prop_assert_eq!(min_matching(size, &cost, &mut work), by_permutations(size, &cost));
        }
    }
}
