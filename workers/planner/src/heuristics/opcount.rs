//! Heuristics from the state equation (Pommerening, Röger, Helmert & Bonet 2014): per fact,
//! what it is now, plus the operators that may add it, minus those that surely take it away
//! (they need it first), is at least what the goal asks of it. LM-cut sees a relaxed plan,
//! which never lets go of anything; the state equation also sees that the robot leaves the
//! place it moves from, that a hand holding an item is not free until it puts the item down,
//! that an item put down must be picked up again to be carried on.
//!
//! - [`OperatorCounting`]: a linear program per state over how often each operator occurs,
//!   with LM-cut's landmarks (some operator of each occurs) and the state equation; its
//!   minimum cost bounds the cost to the goal, and is at least LM-cut's.
//! - [`StateEquationLmCut`]: the LP's dual solved once, at the first state, gives each
//!   state-equation row a weight; each state then costs one LM-cut (at operator costs less
//!   the weights) and a sum. The default optimal portfolio's second stage.
use super::lmcut::{Cuts, LmCut};
use super::relaxed::RelaxedTask;
use super::transport::TransportBound;
use super::{Evaluation, Heuristic};
use crate::ground::{GoalSpec, GroundTask, State};
use crate::hash::FastMap;
use crate::rows::Rows;
use microlp::{ComparisonOp, OptimizationDirection, Problem, Variable};

/// How far below an LP's value an estimate stays, so that round-off can never push an exact
/// integer bound up to the next integer: an absolute part and a relative part.
const ROUND_OFF: f64 = 1e-3;
const RELATIVE_ROUND_OFF: f64 = 1e-7;

/// Most grounded operators [`StateEquationLmCut`] solves its LP for: the solve grows faster
/// than the operators (2,993 operators: 40 ms; 21,484: 0.5 s; 36,016: 1.7 s), and on the
/// 31-location restaurants' largest tasks (36,000) the weights it found gave less than
/// LM-cut.
pub const MAX_OPERATORS_FOR_WEIGHTS: usize = 25_000;

/// A bound in real numbers as a whole one: rounded up, after taking off enough that
/// round-off cannot lift an exact integer to the next.
fn whole(x: f64) -> u64 {
    (x - ROUND_OFF - RELATIVE_ROUND_OFF * x.abs())
        .ceil()
        .max(0.0) as u64
}

/// The state equation of a task and goal over the grounded operators that a relaxed task's
/// operators stand for.
struct StateEquation {
    /// The grounded operators the equation counts ("counted operators"), with their costs.
    counted: Vec<u32>,
    costs: Vec<u64>,
    /// Per relaxed operator, the counted operators (indices into `counted`) it stands for.
    members: Rows,
    /// Per row, its fact: an atom, or the atom's complement (the atom false).
    rows: Vec<FlowRow>,
    /// Per row, the counted operators that may add its fact and those that surely take it
    /// away, and the goal clauses that need it.
    producers: Rows,
    consumers: Rows,
    needing: Rows,
    /// Number of goal clauses.
    clauses: usize,
}

/// One fact's row.
#[derive(Debug, Clone, Copy)]
struct FlowRow {
    atom: u32,
    complement: bool,
}

impl StateEquation {
    /// The rows for `task` (plain or projected relaxation of `ground`) and `goal`: every
    /// fact that some operator surely takes away or the goal needs (the others always hold).
    fn new(task: &RelaxedTask, ground: &GroundTask, goal: &GoalSpec) -> Self {
        let n_atoms = ground.atoms.len();
        let mut index_of = vec![u32::MAX; ground.operators.len()];
        let mut counted = Vec::new();
        let mut members = Rows::new();
        for o in 0..task.ops.len() {
            for g in task.originals_of(o) {
                if index_of[g as usize] == u32::MAX {
                    index_of[g as usize] = counted.len() as u32;
                    counted.push(g);
                }
                members.push(index_of[g as usize]);
            }
            members.close();
        }
        let costs = counted
            .iter()
            .map(|&g| ground.operators[g as usize].cost)
            .collect();
        // Complement rows for the atoms that occur negated (the relaxation's complements).
        let mut complement_row = vec![u32::MAX; n_atoms];
        for (k, &(a, _)) in task.complements.iter().enumerate() {
            complement_row[a as usize] = (n_atoms + k) as u32;
        }
        let complement = |a: u32| Some(complement_row[a as usize]).filter(|&r| r != u32::MAX);
        let n_rows = n_atoms + task.complements.len();
        let mut produce = Vec::new();
        let mut consume = Vec::new();
        for (v, &g) in counted.iter().enumerate() {
            let op = &ground.operators[g as usize];
            let v = v as u32;
            for &a in op.add() {
                produce.push((a, v));
                if op.pre_neg().contains(&a) {
                    consume.extend(complement(a).map(|r| (r, v)));
                }
            }
            consume.extend(op.used_up().map(|d| (d, v)));
            for &d in op.del() {
                if op.add().contains(&d) {
                    continue; // An atom added and deleted ends true.
                }
                produce.extend(complement(d).map(|r| (r, v)));
            }
        }
        let producers = Rows::from_pairs(n_rows, produce.into_iter());
        let consumers = Rows::from_pairs(n_rows, consume.into_iter());
        let mut clause_pairs = Vec::new();
        for (c, (pos, neg)) in goal.clauses.iter().enumerate() {
            clause_pairs.extend(pos.iter().map(|&a| (a, c as u32)));
            clause_pairs.extend(
                neg.iter()
                    .filter_map(|&a| complement(a))
                    .map(|r| (r, c as u32)),
            );
        }
        let needing = Rows::from_pairs(n_rows, clause_pairs.into_iter());
        let mut eq = Self {
            counted,
            costs,
            members,
            rows: Vec::new(),
            producers: Rows::new(),
            consumers: Rows::new(),
            needing: Rows::new(),
            clauses: goal.clauses.len(),
        };
        for r in 0..n_rows {
            if consumers.get(r).is_empty() && needing.get(r).is_empty() {
                continue;
            }
            let (atom, complement) = if r < n_atoms {
                (r as u32, false)
            } else {
                (task.complements[r - n_atoms].0, true)
            };
            eq.rows.push(FlowRow { atom, complement });
            for (from, to) in [
                (&producers, &mut eq.producers),
                (&consumers, &mut eq.consumers),
                (&needing, &mut eq.needing),
            ] {
                to.extend(from.get(r).iter().copied());
                to.close();
            }
        }
        eq
    }

    /// Row `r`'s right-hand side in `state`: with one goal clause, whether it needs the
    /// fact; with several, 0 (the clause picked asks for it); less whether the fact holds.
    fn rhs(&self, r: usize, state: &State) -> i64 {
        let row = self.rows[r];
        let holds = crate::ground::test(state, row.atom) != row.complement;
        let needed = if self.clauses == 1 {
            self.needing.get(r).len() as i64
        } else {
            0
        };
        needed - holds as i64
    }

    /// Whether row `r` with right-hand side `rhs` can bind (one that asks nothing, that
    /// nothing takes away and no clause variable enters always holds).
    fn binds(&self, r: usize, rhs: i64) -> bool {
        rhs > 0
            || !self.consumers.get(r).is_empty()
            || (self.clauses > 1 && !self.needing.get(r).is_empty())
    }

    /// The counted operators the relaxed operators of `cut` stand for, each once, into `out`
    /// (`seen` all false before and after).
    fn cut_members(&self, cut: &[u32], seen: &mut [bool], out: &mut Vec<u32>) {
        out.clear();
        for &o in cut {
            for &v in self.members.get(o as usize) {
                if !seen[v as usize] {
                    seen[v as usize] = true;
                    out.push(v);
                }
            }
        }
        for &v in out.iter() {
            seen[v as usize] = false;
        }
    }
}

/// Operator counting: per state, LM-cut, then the LP over its landmarks and the state
/// equation (admissible; at least LM-cut; one LP per state, 5–40× LM-cut's time here).
pub struct OperatorCounting {
    lmcut: LmCut,
    eq: StateEquation,
    /// Per counted operator, its variable in the LP being built; the operators given one.
    lp_var: Vec<Option<Variable>>,
    touched: Vec<u32>,
    seen: Vec<bool>,
}

impl OperatorCounting {
    /// Operator counting on LM-cut's relaxed task `task` (plain or projected) of grounded
    /// `ground` with `goal`.
    pub fn new(task: RelaxedTask, ground: &GroundTask, goal: &GoalSpec) -> Self {
        let eq = StateEquation::new(&task, ground, goal);
        let n = eq.counted.len();
        Self {
            lmcut: LmCut::new(task),
            eq,
            lp_var: vec![None; n],
            touched: Vec::new(),
            seen: vec![false; n],
        }
    }

    fn compute(
        &mut self,
        state: &State,
        node: Option<u32>,
        parent: Option<(u32, u32)>,
    ) -> Evaluation {
        let evaluation = self.lmcut.compute(state, node, parent);
        let Some(lower) = evaluation.value.filter(|&h| h > 0) else {
            return evaluation;
        };
        let Some(cuts) = self.lmcut.cuts_of(node) else {
            return evaluation;
        };
        let eq = &self.eq;
        let mut lp = Problem::new(OptimizationDirection::Minimize);
        // Variables only for the operators some constraint mentions: the others would be 0.
        let (lp_var, touched) = (&mut self.lp_var, &mut self.touched);
        let mut var = |lp: &mut Problem, v: u32| -> Variable {
            *lp_var[v as usize].get_or_insert_with(|| {
                touched.push(v);
                lp.add_var(eq.costs[v as usize] as f64, (0.0, f64::INFINITY))
            })
        };
        let mut terms: Vec<(Variable, f64)> = Vec::new();
        let mut in_cut = Vec::new();
        for k in 0..cuts.len() {
            eq.cut_members(cuts.get(k).0, &mut self.seen, &mut in_cut);
            terms.clear();
            terms.extend(in_cut.iter().map(|&v| (var(&mut lp, v), 1.0)));
            if !terms.is_empty() {
                lp.add_constraint(terms.as_slice(), ComparisonOp::Ge, 1.0);
            }
        }
        // Several goal clauses: a variable each, one picked (the clause the plan ends in).
        let clause_vars: Vec<Variable> = if eq.clauses > 1 {
            let vars: Vec<Variable> = (0..eq.clauses)
                .map(|_| lp.add_var(0.0, (0.0, f64::INFINITY)))
                .collect();
            let picked: Vec<_> = vars.iter().map(|&v| (v, 1.0)).collect();
            lp.add_constraint(picked.as_slice(), ComparisonOp::Ge, 1.0);
            vars
        } else {
            Vec::new()
        };
        for r in 0..eq.rows.len() {
            let rhs = eq.rhs(r, state);
            if !eq.binds(r, rhs) {
                continue;
            }
            terms.clear();
            for &v in eq.producers.get(r) {
                terms.push((var(&mut lp, v), 1.0));
            }
            for &v in eq.consumers.get(r) {
                terms.push((var(&mut lp, v), -1.0));
            }
            if eq.clauses > 1 {
                terms.extend(
                    eq.needing
                        .get(r)
                        .iter()
                        .map(|&c| (clause_vars[c as usize], -1.0)),
                );
            }
            lp.add_constraint(terms.as_slice(), ComparisonOp::Ge, rhs as f64);
        }
        for v in self.touched.drain(..) {
            self.lp_var[v as usize] = None;
        }
        // An infeasible LP would prove a dead end; round-off could fake one, and a wrong dead
        // end could make a solvable task look unsolvable: on any failure LM-cut's value
        // stands.
        let value = lp
            .solve()
            .ok()
            .and_then(|outcome| outcome.solution().map(|s| s.objective()))
            .filter(|x| x.is_finite());
        Evaluation {
            value: Some(value.map_or(lower, |x| whole(x).max(lower))),
            preferred: Vec::new(),
        }
    }
}

impl Heuristic for OperatorCounting {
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
    /// LM-cut's bound (its cuts that miss `op`), below this estimate's.
    fn successor_bound(&self, op: u32, cost: u64, h: u64) -> u64 {
        self.lmcut.successor_bound(op, cost, h)
    }
}

/// LM-cut under state-equation weights. The dual of the operator-counting LP at the first
/// state evaluated gives each row a weight `w ≥ 0` with, per operator, the weights of the
/// rows it may add to less those it takes from at most its cost. Any plan from a state `s`
/// then costs at least `Σ w·rhs(s)` (what the rows ask, weighted) plus its cost at the
/// reduced costs (cost less the weights of the rows it adds to, plus those it takes from; at
/// least 0), which LM-cut bounds. So the estimate is admissible in every state, costs one
/// LM-cut and a sum, and where the first state's weights still fit keeps what the LP saw:
/// 726 → 933 on the default restaurant's serve-coffee (optimum 1,078), where the LP per
/// state gets 832.
pub struct StateEquationLmCut<'g> {
    ground: &'g GroundTask,
    /// The relaxed task at the original costs, until the first evaluation.
    task: Option<RelaxedTask>,
    eq: StateEquation,
    /// LM-cut at the reduced costs (from the first evaluation on).
    lmcut: Option<LmCut>,
    /// Weight per row, and the least over the goal clauses of the weights of their rows.
    weights: Vec<f64>,
    clause_potential: f64,
    /// Per grounded operator, the weighted rows whose fact it may change, each as
    /// `2·row + 1` where it makes the fact true and `2·row` where false.
    effects: Rows,
    /// The last state evaluated and its potential, for successor bounds.
    last_state: State,
    last_potential: f64,
    /// The transport bound on top of LM-cut's share ([`StateEquationLmCut::with_transport`]),
    /// at LM-cut's (reduced) costs once prepared.
    transport: Option<TransportBound<'g>>,
}

impl<'g> StateEquationLmCut<'g> {
    /// On LM-cut's relaxed task `task` (plain or projected) of grounded `ground` with `goal`.
    pub fn new(task: RelaxedTask, ground: &'g GroundTask, goal: &GoalSpec) -> Self {
        let eq = StateEquation::new(&task, ground, goal);
        let n_rows = eq.rows.len();
        Self {
            ground,
            task: Some(task),
            eq,
            lmcut: None,
            weights: vec![0.0; n_rows],
            clause_potential: 0.0,
            effects: Rows::new(),
            last_state: State::new(),
            last_potential: 0.0,
            transport: None,
        }
    }

    /// The same, with the transport bound ([`super::transport`]) in LM-cut's share where
    /// `ground` has a robot carrying items: at the reduced costs, it bounds what the weights
    /// leave of the moves, picks and places, added to the cuts that miss them.
    pub fn with_transport(mut self, goal: &GoalSpec) -> Self {
        if let Some(task) = &self.task {
            self.transport = TransportBound::new(task, self.ground, goal);
        }
        self
    }

    /// The rows' weights: the dual of operator counting at `state` over its landmarks
    /// `cuts`. All zero (plain LM-cut) when the LP fails or the task is too large for it.
    fn solve_weights(&mut self, state: &State, cuts: &Cuts) {
        let eq = &self.eq;
        if eq.counted.len() > MAX_OPERATORS_FOR_WEIGHTS {
            return;
        }
        let mut lp = Problem::new(OptimizationDirection::Maximize);
        // Per counted operator, its terms in the dual constraint (its cost bound).
        let mut terms: Vec<Vec<(Variable, f64)>> = vec![Vec::new(); eq.counted.len()];
        let mut seen = vec![false; eq.counted.len()];
        let mut in_cut = Vec::new();
        for k in 0..cuts.len() {
            let u = lp.add_var(1.0, (0.0, f64::INFINITY));
            eq.cut_members(cuts.get(k).0, &mut seen, &mut in_cut);
            for &v in &in_cut {
                terms[v as usize].push((u, 1.0));
            }
        }
        let mut row_vars = vec![None; eq.rows.len()];
        for (r, slot) in row_vars.iter_mut().enumerate() {
            let rhs = eq.rhs(r, state);
            if !eq.binds(r, rhs) {
                continue;
            }
            let w = lp.add_var(rhs as f64, (0.0, f64::INFINITY));
            *slot = Some(w);
            for &v in eq.producers.get(r) {
                terms[v as usize].push((w, 1.0));
            }
            for &v in eq.consumers.get(r) {
                terms[v as usize].push((w, -1.0));
            }
        }
        if eq.clauses > 1 {
            // The clause picked is worth at most the weights of its rows.
            let z = lp.add_var(1.0, (0.0, f64::INFINITY));
            let mut per_clause: Vec<Vec<(Variable, f64)>> = vec![vec![(z, 1.0)]; eq.clauses];
            for (r, w) in row_vars.iter().enumerate() {
                if let Some(w) = *w {
                    for &c in eq.needing.get(r) {
                        per_clause[c as usize].push((w, -1.0));
                    }
                }
            }
            for t in per_clause {
                lp.add_constraint(t.as_slice(), ComparisonOp::Le, 0.0);
            }
        }
        for (v, t) in terms.iter().enumerate() {
            if !t.is_empty() {
                lp.add_constraint(t.as_slice(), ComparisonOp::Le, eq.costs[v] as f64);
            }
        }
        let Ok(outcome) = lp.solve() else { return };
        let Some(solution) = outcome.solution() else {
            return;
        };
        for (r, w) in row_vars.iter().enumerate() {
            if let Some(w) = w {
                let x = solution.var_value(*w);
                self.weights[r] = if x.is_finite() { x.max(0.0) } else { 0.0 };
            }
        }
    }

    /// `task` with each operator's cost reduced by the rows' weights (the least over the
    /// grounded operators it stands for), rounded down.
    fn reduced_task(&self, mut task: RelaxedTask) -> RelaxedTask {
        let eq = &self.eq;
        let mut reduced: Vec<f64> = eq.costs.iter().map(|&c| c as f64).collect();
        for (r, &w) in self.weights.iter().enumerate() {
            if w == 0.0 {
                continue;
            }
            for &v in eq.producers.get(r) {
                reduced[v as usize] -= w;
            }
            for &v in eq.consumers.get(r) {
                reduced[v as usize] += w;
            }
        }
        for o in 0..task.ops.len() {
            let members = eq.members.get(o);
            if members.is_empty() {
                continue;
            }
            let least = members
                .iter()
                .map(|&v| reduced[v as usize])
                .fold(f64::INFINITY, f64::min);
            // The dual's constraints keep it at least 0, up to round-off.
            task.ops[o].cost = (least + 1e-7).floor().max(0.0) as u64;
        }
        task
    }

    /// Files the weighted rows each grounded operator may change (for successor bounds; only
    /// once some weight is not zero).
    fn index_effects(&mut self) {
        let mut row_of: FastMap<(u32, bool), u32> = FastMap::default();
        for (r, row) in self.eq.rows.iter().enumerate() {
            if self.weights[r] != 0.0 {
                row_of.insert((row.atom, row.complement), r as u32);
            }
        }
        let mut effects = Rows::new();
        for op in &self.ground.operators {
            let mut file = |atom: u32, complement: bool, true_after: bool| {
                if let Some(&r) = row_of.get(&(atom, complement)) {
                    effects.push(2 * r + true_after as u32);
                }
            };
            for &a in op.add() {
                file(a, false, true);
                file(a, true, false);
            }
            for &d in op.del().iter().filter(|d| !op.add().contains(d)) {
                file(d, false, false);
                file(d, true, true);
            }
            effects.close();
        }
        self.effects = effects;
    }

    /// The weights from the first state evaluated, and LM-cut at the reduced costs; or no
    /// weights (plain LM-cut) where the weighted estimate of that state is no higher than
    /// plain LM-cut's (the large restaurants' serve-coffee: 779 against 781). With the
    /// transport bound, each side has it (at its own costs) in the comparison: the large
    /// restaurants' serve-sandwich gets 852 weighted, 1,018 plain.
    fn prepare(&mut self, state: &State) {
        let task = self
            .task
            .take()
            .expect("the task until the first evaluation");
        let mut plain = LmCut::new(task.clone());
        let plain_value = plain.compute(state, None, None).value;
        // With the transport bound, each side is compared with its own bound added.
        let improved = |t: &mut Option<TransportBound<'g>>, lmcut: &LmCut, v: Option<u64>| {
            v.map(|v| match t {
                Some(t) => t.improve(lmcut, state, None, v),
                None => v,
            })
        };
        let plain_improved = improved(&mut self.transport, &plain, plain_value);
        if plain_value.is_some_and(|h| h > 0) {
            if let Some(cuts) = plain.cuts_of(None) {
                let cuts = cuts.clone();
                self.solve_weights(state, &cuts);
            }
        }
        if self.eq.clauses > 1 {
            let mut sums = vec![0.0; self.eq.clauses];
            for (r, &w) in self.weights.iter().enumerate() {
                for &c in self.eq.needing.get(r) {
                    sums[c as usize] += w;
                }
            }
            self.clause_potential = sums.into_iter().fold(f64::INFINITY, f64::min);
        }
        if self.weights.iter().any(|&w| w != 0.0) {
            let mut weighted = LmCut::new(self.reduced_task(task.clone()));
            let reduced = weighted.compute(state, None, None).value;
            // The transport bound at the reduced costs (left out where it cannot know them).
            let mut reduced_transport = self
                .transport
                .as_ref()
                .and_then(|t| t.at_costs_of(weighted.task()));
            let reduced = improved(&mut reduced_transport, &weighted, reduced);
            let better = match (reduced, plain_improved) {
                (Some(r), Some(p)) => whole(r as f64 + self.potential(state)) > p,
                _ => false,
            };
            if better {
                self.index_effects();
                self.transport = reduced_transport;
                self.lmcut = Some(weighted);
                return;
            }
            self.weights.fill(0.0);
            self.clause_potential = 0.0;
        }
        // No weights: no effects to file, and the successor bound is plain LM-cut's.
        self.lmcut = Some(plain);
    }

    /// The weighted right-hand sides in `state`, with the clause picked.
    fn potential(&self, state: &State) -> f64 {
        let mut potential = self.clause_potential;
        for (r, &w) in self.weights.iter().enumerate() {
            if w != 0.0 {
                potential += w * self.eq.rhs(r, state) as f64;
            }
        }
        potential
    }

    fn compute(
        &mut self,
        state: &State,
        node: Option<u32>,
        parent: Option<(u32, u32)>,
    ) -> Evaluation {
        if self.lmcut.is_none() {
            self.prepare(state);
        }
        let lmcut = self.lmcut.as_mut().expect("prepared");
        let evaluation = lmcut.compute(state, node, parent);
        let Some(mut reduced) = evaluation.value else {
            return evaluation;
        };
        if let Some(transport) = &mut self.transport {
            reduced = transport.improve(lmcut, state, node, reduced);
        }
        let potential = self.potential(state);
        self.last_state.clone_from(state);
        self.last_potential = potential;
        Evaluation {
            value: Some(whole(reduced as f64 + potential)),
            preferred: Vec::new(),
        }
    }
}

impl Heuristic for StateEquationLmCut<'_> {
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
    /// LM-cut's bound for the successor at the reduced costs (the cuts that miss `op`),
    /// plus the successor's potential (the last state's, with the rows `op` flips changed).
    fn successor_bound(&self, op: u32, cost: u64, h: u64) -> u64 {
        let fallback = h.saturating_sub(cost);
        let Some(lmcut) = &self.lmcut else {
            return fallback;
        };
        let kept = lmcut.successor_bound(op, 0, 0);
        let mut potential = self.last_potential;
        if (op as usize) < self.effects.len() {
            for &e in self.effects.get(op as usize) {
                let r = (e / 2) as usize;
                let row = self.eq.rows[r];
                let holds = crate::ground::test(&self.last_state, row.atom) != row.complement;
                let true_after = e % 2 == 1;
                // The right-hand side has `- holds`: a fact turning true takes `w` off.
                potential += self.weights[r] * (holds as i64 - true_after as i64) as f64;
            }
        }
        whole(kept as f64 + potential).max(fallback)
    }
}
