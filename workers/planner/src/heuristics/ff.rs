//! FF: the cost of a relaxed plan extracted along hadd's best supporters, and its helpful
//! actions (relaxed-plan operators applicable now) as preferred operators; and FF topped up
//! where its relaxed plan uses an atom up more often than the state and the plan supply it
//! ([`Ff::balanced`]).
use super::hmax::DeferredProjection;
use super::relaxed::{Combine, Exploration, RelaxedTask, INFINITE};
use super::{Evaluation, Heuristic};
use crate::ground::{test, GroundTask, State};
use crate::rows::Rows;

/// The FF heuristic.
pub struct Ff<'a> {
    task: RelaxedTask,
    costs: Vec<u64>,
    exploration: Exploration,
    marked_op: Vec<bool>,
    marked_fact: Vec<bool>,
    /// The facts and the operators the last extraction marked (to unmark only those), and
    /// its stack: reused, as an evaluation takes a few microseconds.
    marked_facts: Vec<u32>,
    marked_ops: Vec<u32>,
    stack: Vec<u32>,
    projection: DeferredProjection<'a>,
    balance: Option<Balance<'a>>,
}

/// What the balanced FF keeps between evaluations: the grounded task (for the operators'
/// deletes), the relaxed task's producers of each fact, and per-evaluation scratch.
struct Balance<'a> {
    ground: &'a GroundTask,
    /// Per fact, the relaxed operators adding it (built on first use, again after the
    /// projection swaps the task in).
    producers: Option<Rows>,
    /// Per atom: supply minus demand in the relaxed plan, and whether it is in `touched`
    /// (the atoms the plan mentions).
    net: Vec<(i32, bool)>,
    touched: Vec<u32>,
    /// The relaxed plan's operators, and (atom, operator) for each atom an operator of it
    /// uses up.
    plan: Vec<u32>,
    users: Vec<(u32, u32)>,
    /// Scratch: the costs of re-supporting an atom's users without it.
    swaps: Vec<u64>,
    /// Per fact of the relaxed task: whether an operator of the relaxed plan adds it.
    added: Vec<bool>,
}

impl<'a> Ff<'a> {
    /// FF for a relaxed task.
    pub fn new(task: RelaxedTask) -> Self {
        let costs = task.ops.iter().map(|o| o.cost).collect();
        let (n_ops, n_facts) = (task.ops.len(), task.facts);
        Self {
            task,
            costs,
            exploration: Exploration::default(),
            marked_op: vec![false; n_ops],
            marked_fact: vec![false; n_facts],
            marked_facts: Vec::new(),
            marked_ops: Vec::new(),
            stack: Vec::new(),
            projection: DeferredProjection::new(None),
            balance: None,
        }
    }

    /// This FF with its relaxed plans balanced against `ground`'s deletes. The delete
    /// relaxation lets an operator use an atom up and a later one use it again: a relaxed
    /// plan makes coffee from a jar and still counts the jar as full for a goal that wants
    /// it full, and picks every item of a table with one free hand. Per atom of the task,
    /// the demand is how many operators of the relaxed plan need and delete it (plus one
    /// where the goal needs it), the supply whether the state has it plus how many of the
    /// plan's operators add it; each unit of demand over supply costs what the cheaper of
    /// two mends costs ([`Balance::top_up`]). Inadmissible, as FF is; one pass (what the
    /// mends use up is not counted). Helpful actions are FF's.
    pub fn balanced(mut self, ground: &'a GroundTask) -> Self {
        self.balance = Some(Balance {
            ground,
            producers: None,
            net: vec![(0, false); ground.atoms.len()],
            touched: Vec::new(),
            plan: Vec::new(),
            users: Vec::new(),
            swaps: Vec::new(),
            added: Vec::new(),
        });
        self
    }

    /// This FF continuing, after [`super::hmax::EVALUATIONS_BEFORE_PROJECTING`]
    /// evaluations, on the parameter projection of its task over `task`
    /// ([`RelaxedTask::factored`]): the same hadd costs, and relaxed plans of the same cost;
    /// the helpful actions of a projected operator are the grounded operators it stands for
    /// that apply in the state.
    pub fn projecting(mut self, task: &'a GroundTask) -> Self {
        self.projection = DeferredProjection::new(Some(task));
        self
    }
}

impl Heuristic for Ff<'_> {
    fn evaluate(&mut self, state: &State) -> Evaluation {
        if let Some(projected) = self.projection.due(&self.task) {
            self.task = projected;
            self.costs = self.task.ops.iter().map(|o| o.cost).collect();
            self.marked_op = vec![false; self.task.ops.len()];
            self.marked_fact = vec![false; self.task.facts];
            self.marked_facts.clear();
            self.marked_ops.clear();
            if let Some(b) = &mut self.balance {
                b.producers = None;
            }
        }
        let g = self
            .exploration
            .run(&self.task, state, &self.costs, Combine::Sum);
        if g == INFINITE {
            return Evaluation {
                value: None,
                preferred: Vec::new(),
            };
        }
        for f in self.marked_facts.drain(..) {
            self.marked_fact[f as usize] = false;
        }
        for o in self.marked_ops.drain(..) {
            self.marked_op[o as usize] = false;
        }
        let mut stack = std::mem::take(&mut self.stack);
        stack.clear();
        stack.push(self.task.goal_fact);
        let (mut h, mut preferred) = (0u64, Vec::new());
        if let Some(b) = &mut self.balance {
            b.plan.clear();
        }
        while let Some(f) = stack.pop() {
            if std::mem::replace(&mut self.marked_fact[f as usize], true) {
                continue;
            }
            self.marked_facts.push(f);
            let o = self.exploration.supporter[f as usize];
            if o == u32::MAX || std::mem::replace(&mut self.marked_op[o as usize], true) {
                continue;
            }
            self.marked_ops.push(o);
            let op = &self.task.ops[o as usize];
            h += op.cost;
            if let Some(b) = &mut self.balance {
                b.plan.push(o);
            }
            let pre = self.task.pre_of(o as usize);
            let applicable = pre
                .iter()
                .all(|&p| self.exploration.fact_cost[p as usize] == 0);
            match (applicable, op.original, &self.task.projection) {
                (true, Some(orig), _) => preferred.push(orig),
                (true, None, Some(projection)) => preferred
                    .extend(projection.applicable_members(o as usize, &self.exploration.fact_cost)),
                _ => {}
            }
            stack.extend(pre.iter().copied());
        }
        self.stack = stack;
        if let Some(b) = &mut self.balance {
            h = h.saturating_add(b.top_up(&self.task, &self.exploration, &self.marked_fact, state));
        }
        Evaluation {
            value: Some(h),
            preferred,
        }
    }
    fn admissible(&self) -> bool {
        false
    }
}

impl Balance<'_> {
    /// The cost of what the relaxed plan (`self.plan`, extracted on `task` with
    /// `exploration`'s costs from `state`) lacks to use each atom no more often than the
    /// state and the plan supply it. A unit of demand over supply is mended by one more
    /// producer of the atom (its cost plus hadd's cost of its preconditions the plan does
    /// not reach already), or by swapping one of the plan's operators that use the atom up
    /// for another supporter of the one fact it was chosen for, one that does not need the
    /// atom (the difference in cost, at least 0), whichever is cheaper: a relaxed route that
    /// leaves one place three times is mostly a route that goes on from where it got to,
    /// not three returns.
    fn top_up(
        &mut self,
        task: &RelaxedTask,
        exploration: &Exploration,
        marked_fact: &[bool],
        state: &State,
    ) -> u64 {
        let supporter = &exploration.supporter;
        let atoms = task.atoms;
        let file = |net: &mut [(i32, bool)], touched: &mut Vec<u32>, p: u32, by: i32| {
            let (n, seen) = &mut net[p as usize];
            if !std::mem::replace(seen, true) {
                touched.push(p);
            }
            *n += by;
        };
        self.users.clear();
        self.added.resize(task.facts, false);
        for &o in &self.plan {
            let o = o as usize;
            let pre = task.pre_of(o);
            let adds = task.adds_of(o);
            adds.iter().for_each(|&f| self.added[f as usize] = true);
            if adds.contains(&task.goal_fact) {
                for &p in pre.iter().filter(|&&p| (p as usize) < atoms) {
                    file(&mut self.net, &mut self.touched, p, -1);
                }
                continue;
            }
            for &p in adds.iter().filter(|&&p| (p as usize) < atoms) {
                file(&mut self.net, &mut self.touched, p, 1);
            }
            let Some(g) = task.originals_of(o).next() else {
                continue;
            };
            let g = &self.ground.operators[g as usize];
            // Only atoms this relaxed operator still needs count (a projection or a coarser
            // relaxation leaves some out).
            for p in g.used_up().filter(|p| pre.contains(p)) {
                file(&mut self.net, &mut self.touched, p, -1);
                self.users.push((p, o as u32));
            }
        }
        let producers = self.producers.get_or_insert_with(|| task.producers());
        // The cheapest operator adding `f` other than `except` and not needing `avoid`:
        // its cost plus hadd's cost of its preconditions the plan does not reach already.
        let added = &self.added;
        let cheapest = |f: u32, except: u32, avoid: u32| -> u64 {
            let mut best = INFINITE;
            'producer: for &o in producers.get(f as usize) {
                if o == except {
                    continue;
                }
                let mut cost = task.ops[o as usize].cost;
                for &q in task.pre_of(o as usize) {
                    if q == avoid {
                        continue 'producer;
                    }
                    if !added[q as usize] {
                        cost = cost.saturating_add(exploration.fact_cost[q as usize]);
                    }
                }
                best = best.min(cost);
            }
            best
        };
        self.users.sort_unstable();
        let mut extra = 0u64;
        for &p in &self.touched {
            let net = std::mem::take(&mut self.net[p as usize]).0 + i32::from(test(state, p));
            if net >= 0 {
                continue;
            }
            let another = cheapest(p, u32::MAX, u32::MAX);
            // Swaps: each user of `p` re-supported without it, where that is cheaper.
            self.swaps.clear();
            let from = self.users.partition_point(|&(q, _)| q < p);
            for &(q, o) in &self.users[from..] {
                if q != p {
                    break;
                }
                let mut purposes = task
                    .adds_of(o as usize)
                    .iter()
                    .filter(|&&f| marked_fact[f as usize] && supporter[f as usize] == o);
                if let (Some(&f), None) = (purposes.next(), purposes.next()) {
                    let swap = cheapest(f, o, p);
                    if swap < INFINITE {
                        let delta = swap.saturating_sub(task.ops[o as usize].cost);
                        if delta < another {
                            self.swaps.push(delta);
                        }
                    }
                }
            }
            self.swaps.sort_unstable();
            let units = (-net) as usize;
            let swapped = units.min(self.swaps.len());
            extra = extra.saturating_add(self.swaps[..swapped].iter().sum::<u64>());
            if another < INFINITE {
                extra = extra.saturating_add(another.saturating_mul((units - swapped) as u64));
            }
        }
        self.touched.clear();
        for &o in &self.plan {
            for &f in task.adds_of(o as usize) {
                self.added[f as usize] = false;
            }
        }
        extra
    }
}
