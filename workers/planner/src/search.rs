//! One eager best-first search; A*, weighted A* and greedy best-first are configurations of
//! it. Duplicate states are detected by hashing; cheaper paths reopen closed states, so A*
//! stays optimal with admissible but inconsistent heuristics such as LM-cut.
use crate::ground::{clear, set, test, GoalSpec, GroundTask, Operator, State};
use crate::hash::FastMap;
use crate::heuristics::opcount::MAX_OPERATORS_FOR_WEIGHTS;
use crate::heuristics::relaxed::RelaxedTask;
use crate::heuristics::{Heuristic, HeuristicKind};
use crate::prune::{relevant_operators, Pruning};
use std::cmp::Reverse;
use std::collections::{BinaryHeap, HashMap};
use std::time::{Duration, Instant};

/// Which best-first search.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SearchKind {
    /// f = g + h.
    Astar,
    /// f = g + w·h.
    WeightedAstar(f64),
    /// f = h.
    Greedy,
}

/// Search settings.
#[derive(Debug, Clone)]
pub struct SearchConfig {
    /// The search.
    pub kind: SearchKind,
    /// The heuristic.
    pub heuristic: HeuristicKind,
    /// Alternate with a queue of preferred (helpful) successors, when the heuristic gives them.
    pub preferred_operators: bool,
    /// Wall-clock limit.
    pub time_limit: Option<Duration>,
    /// Most expansions.
    pub expansion_limit: Option<u64>,
    /// Most bytes of stored states (approximate).
    pub memory_limit: Option<u64>,
    /// Leave out the operators of objects no plan needs ([`crate::prune`]; keeps optimality).
    pub prune_objects: bool,
    /// Lazy (deferred) evaluation. Weighted A* and greedy search: successors are queued
    /// with their parent's estimate and evaluated only when taken from the queue, so a state
    /// costs one evaluation instead of one per sibling. A*: successors are queued with an
    /// admissible bound from their parent's evaluation and evaluated when they come out
    /// first (still optimal; [`optimal_portfolio`] always uses it).
    pub lazy: bool,
    /// Predicates whose atoms the heuristic leaves out of its relaxation
    /// ([`RelaxedTask::without_predicates`]): faster estimates where the atoms multiply
    /// operators and guide little (homes' load counters,
    /// [`crate::ground::GroundTask::counter_predicates`]). The relaxation only gets coarser,
    /// so hmax and LM-cut stay admissible and A* optimal; with hadd and FF the plans are as
    /// valid, their cost may differ.
    pub relaxation_ignores: Vec<String>,
    /// Objects (task indices, ascending) whose atoms of `relaxation_ignores` stay in the
    /// relaxation: homes spare the full containers a goal names, so that the heuristic sees
    /// they must be emptied first.
    pub relaxation_spares: Vec<u32>,
}

impl Default for SearchConfig {
    fn default() -> Self {
        Self {
            kind: SearchKind::Astar,
            heuristic: HeuristicKind::Lmcut,
            preferred_operators: false,
            time_limit: None,
            expansion_limit: None,
            memory_limit: None,
            prune_objects: true,
            lazy: false,
            relaxation_ignores: Vec::new(),
            relaxation_spares: Vec::new(),
        }
    }
}

/// Counters of one search.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct SearchStats {
    /// States expanded.
    pub expanded: u64,
    /// States generated.
    pub generated: u64,
    /// Heuristic evaluations.
    pub evaluated: u64,
    /// Closed states reopened with a cheaper path.
    pub reopened: u64,
    /// Initial heuristic value.
    pub initial_h: Option<u64>,
    /// Wall time, microseconds.
    pub micros: u64,
    /// Operators left out by object pruning.
    pub pruned_operators: u64,
    /// The heuristic's work in deterministic units, where it counts it ([`Heuristic::work`]).
    pub heuristic_work: u64,
}

impl SearchStats {
    /// Adds the counters of a later stage of the same search (its expansions, generated
    /// and evaluated states, reopenings, heuristic work); the wall time, initial estimate
    /// and pruning stay the caller's.
    fn count_in(&mut self, later: &SearchStats) {
        self.expanded += later.expanded;
        self.generated += later.generated;
        self.evaluated += later.evaluated;
        self.reopened += later.reopened;
        self.heuristic_work += later.heuristic_work;
    }
}

/// Why a search stopped.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Outcome {
    /// A plan: operator indices and total cost; optimal when the search and heuristic are.
    Solved {
        /// Operator indices in order.
        plan: Vec<u32>,
        /// Total cost.
        cost: u64,
    },
    /// The search space was exhausted: no plan exists.
    Unsolvable,
    /// The time limit passed.
    Timeout,
    /// The expansion or memory limit was reached.
    LimitReached(String),
}

struct Node {
    state: u32,
    g: u64,
    parent: u32,
    op: u32,
    h: u64,
    closed: bool,
}

/// Searches from `init` to `goal` in `task`.
pub fn search(
    task: &GroundTask,
    init: &State,
    goal: &GoalSpec,
    config: &SearchConfig,
) -> (Outcome, SearchStats) {
    search_with_work_limit(task, init, goal, config, None)
}

/// [`search`] that also stops (`LimitReached`) once the heuristic has done `work_limit` units
/// of work ([`Heuristic::work`]): a budget that, unlike a time limit, ends at the same state
/// on any machine, so that what follows is deterministic.
pub fn search_with_work_limit(
    task: &GroundTask,
    init: &State,
    goal: &GoalSpec,
    config: &SearchConfig,
    work_limit: Option<u64>,
) -> (Outcome, SearchStats) {
    let start = Instant::now();
    let (setup, relaxed) = Setup::new(task, init, goal, config);
    search_within(
        task, init, goal, config, work_limit, None, &setup, relaxed, start,
    )
}

/// What a search sets up before its first expansion, from its configuration's pruning and
/// relaxation (the two stages of the optimal portfolio and of the satisficing fallback
/// share one).
struct Setup {
    pruning: Pruning,
    /// The successor generator of the kept operators; `None` where the task's shared one
    /// serves: when every operator is kept (homes), or nearly every one (see `kept_mask`).
    own_successors: Option<SuccessorGenerator>,
    /// Where pruning leaves out only a few operators (at most a tenth: a 31-location
    /// restaurant's water and cleaning tasks keep 36,000 of 38,000), the shared generator's
    /// answers filtered by this mask (per operator: kept) instead of a generator of the kept
    /// operators, which took a millisecond to build there. The same operators in the same
    /// order either way.
    kept_mask: Option<Vec<bool>>,
}

/// The applicable-operator lookup of one search: a generator, and which of its operators
/// the search may use (`None`: all).
pub(crate) struct Successors<'a> {
    generator: &'a SuccessorGenerator,
    kept: Option<&'a [bool]>,
}

impl Successors<'_> {
    /// The operators applicable in `s` that the search may use, ascending.
    fn applicable(&self, task: &GroundTask, s: &State, out: &mut Vec<u32>) {
        self.generator.applicable(task, s, out);
        if let Some(kept) = self.kept {
            out.retain(|&o| kept[o as usize]);
        }
    }
}

impl Setup {
    /// The set-up, and the relaxed task of the kept operators for the heuristic.
    fn new(
        task: &GroundTask,
        init: &State,
        goal: &GoalSpec,
        config: &SearchConfig,
    ) -> (Self, RelaxedTask) {
        let setup = Self::pruned(task, init, goal, config);
        let relaxed = setup.relaxed_task(task, goal, config);
        (setup, relaxed)
    }

    /// The pruning and successor generator alone, for a caller that makes its relaxed
    /// task otherwise.
    fn pruned(task: &GroundTask, init: &State, goal: &GoalSpec, config: &SearchConfig) -> Self {
        let pruning = if config.prune_objects {
            relevant_operators(task, init, goal)
        } else {
            Pruning::none(task)
        };
        let (all, kept) = (task.operators.len(), pruning.kept.len());
        let mut kept_mask = None;
        let mut own_successors = None;
        if kept * 10 >= all * 9 && kept != all {
            let mut mask = vec![false; all];
            for &o in &pruning.kept {
                mask[o as usize] = true;
            }
            kept_mask = Some(mask);
        } else if kept != all {
            own_successors = Some(SuccessorGenerator::new(task, &pruning.kept));
        }
        Self {
            pruning,
            own_successors,
            kept_mask,
        }
    }

    /// The relaxed task of the kept operators, under `config`'s relaxation. Made again for a
    /// second search rather than cloned for every first one: most first searches succeed.
    fn relaxed_task(
        &self,
        task: &GroundTask,
        goal: &GoalSpec,
        config: &SearchConfig,
    ) -> RelaxedTask {
        let relaxed = RelaxedTask::with_operators(task, goal, &self.pruning.kept);
        if config.relaxation_ignores.is_empty() {
            return relaxed;
        }
        relaxed.without_predicates(task, &config.relaxation_ignores, &config.relaxation_spares)
    }
}

/// [`search_with_work_limit`] that also stops (`LimitReached`) after `evaluation_limit`
/// heuristic evaluations (deterministic too). `setup` and `relaxed` must have been made
/// ([`Setup::new`]) for the same task, state, goal, pruning and relaxation; the time limit
/// and the stats' wall time count from `start`.
#[allow(clippy::too_many_arguments)]
fn search_within(
    task: &GroundTask,
    init: &State,
    goal: &GoalSpec,
    config: &SearchConfig,
    work_limit: Option<u64>,
    evaluation_limit: Option<u64>,
    setup: &Setup,
    relaxed: RelaxedTask,
    start: Instant,
) -> (Outcome, SearchStats) {
    let mut stats = SearchStats {
        pruned_operators: (task.operators.len() - setup.pruning.kept.len()) as u64,
        ..SearchStats::default()
    };
    let mut h: Box<dyn Heuristic> = config.heuristic.build_projecting(relaxed, task, goal);
    let successors = Successors {
        generator: match &setup.own_successors {
            Some(own) => own,
            None => task.index().successors(task),
        },
        kept: setup.kept_mask.as_deref(),
    };
    let successors = &successors;
    let runner = match (config.kind, config.lazy) {
        (SearchKind::Astar, true) => run_deferred,
        (_, true) => run_lazy,
        (_, false) => run,
    };
    let outcome = runner(
        task,
        successors,
        init,
        goal,
        config,
        h.as_mut(),
        &mut stats,
        Limits {
            start,
            work: work_limit,
            evaluations: evaluation_limit,
        },
    );
    stats.heuristic_work = h.work();
    stats.micros = start.elapsed().as_micros() as u64;
    (outcome, stats)
}

/// Finds the applicable operators of a state without testing every operator: each operator
/// is filed under one of its positive preconditions (the one fewest operators share, usually
/// the most selective, e.g. an item's location rather than the robot's), so a state visits only
/// the operators filed under its true atoms. Each filing also carries the operator's next
/// [`SCREEN_ATOMS`] rarest positive preconditions, tested on the state's bits before the
/// operator itself is read: a 31-location restaurant files 150 `pour`s under each item's
/// location, and all but the held item's fail on `holding`, so reading every one of those
/// scattered operators was half of its cheap searches' time.
#[derive(Debug, Clone)]
pub(crate) struct SuccessorGenerator {
    /// Per atom, where its filings start in `filed` (one more entry than atoms).
    start: Vec<u32>,
    filed: Vec<Filing>,
    unconditional: Vec<u32>,
}

/// Preconditions a [`Filing`] screens with.
const SCREEN_ATOMS: usize = 3;

/// No atom, in a [`Filing`]'s screen.
const NO_ATOM: u32 = u32::MAX;

/// An operator filed under an atom, with the other positive preconditions it is screened
/// with (`NO_ATOM` where it has fewer).
#[derive(Debug, Clone, Copy)]
struct Filing {
    op: u32,
    screen: [u32; SCREEN_ATOMS],
}

impl SuccessorGenerator {
    /// The generator over the operators `kept`.
    pub(crate) fn new(task: &GroundTask, kept: &[u32]) -> Self {
        let n_atoms = task.atoms.len();
        let mut uses = vec![0u32; n_atoms];
        for &i in kept {
            for &a in task.operators[i as usize].pre_pos() {
                uses[a as usize] += 1;
            }
        }
        let mut start = vec![0u32; n_atoms + 1];
        let mut unconditional = Vec::new();
        // Per kept operator: its preconditions rarest first (filed under the first).
        let mut rarest: Vec<u32> = Vec::new();
        let mut keys: Vec<(u32, Filing)> = Vec::with_capacity(kept.len());
        for &i in kept {
            rarest.clear();
            rarest.extend_from_slice(task.operators[i as usize].pre_pos());
            rarest.sort_unstable_by_key(|&a| (uses[a as usize], a));
            rarest.dedup();
            let Some((&first, rest)) = rarest.split_first() else {
                unconditional.push(i);
                continue;
            };
            let mut screen = [NO_ATOM; SCREEN_ATOMS];
            for (slot, &a) in screen.iter_mut().zip(rest) {
                *slot = a;
            }
            start[first as usize + 1] += 1;
            keys.push((first, Filing { op: i, screen }));
        }
        for a in 0..n_atoms {
            start[a + 1] += start[a];
        }
        let mut fill = start.clone();
        let empty = Filing {
            op: 0,
            screen: [NO_ATOM; SCREEN_ATOMS],
        };
        let mut filed = vec![empty; keys.len()];
        for (a, f) in keys {
            filed[fill[a as usize] as usize] = f;
            fill[a as usize] += 1;
        }
        Self {
            start,
            filed,
            unconditional,
        }
    }

    /// The operators applicable in `s`, ascending (the order of a scan over all operators,
    /// so that ties break as they always did).
    fn applicable(&self, task: &GroundTask, s: &State, out: &mut Vec<u32>) {
        out.clear();
        let atoms = self.start.len() - 1;
        let holds = |a: u32| a == NO_ATOM || test(s, a);
        for (w, &word) in s.iter().enumerate() {
            let mut bits = word;
            while bits != 0 {
                let a = w * 64 + bits.trailing_zeros() as usize;
                bits &= bits - 1;
                if a < atoms {
                    let filings = &self.filed[self.start[a] as usize..self.start[a + 1] as usize];
                    out.extend(
                        filings
                            .iter()
                            .filter(|f| f.screen.iter().all(|&b| holds(b)))
                            .map(|f| f.op)
                            .filter(|&o| applicable(&task.operators[o as usize], s)),
                    );
                }
            }
        }
        out.extend(
            self.unconditional
                .iter()
                .copied()
                .filter(|&o| applicable(&task.operators[o as usize], s)),
        );
        out.sort_unstable();
    }
}

type StateMap = FastMap<State, u32>;

pub(crate) fn is_goal(goal: &GoalSpec, s: &State) -> bool {
    goal.clauses
        .iter()
        .any(|(p, n)| p.iter().all(|&a| test(s, a)) && n.iter().all(|&a| !test(s, a)))
}

pub(crate) fn applicable(op: &Operator, s: &[u64]) -> bool {
    op.pre_pos().iter().all(|&a| test(s, a)) && op.pre_neg().iter().all(|&a| !test(s, a))
}

/// The open lists' priority of a node with cost `g` and estimate `h` (weights in
/// thousandths, so that the keys stay integers).
fn priority(kind: SearchKind) -> impl Fn(u64, u64) -> u64 {
    let (wg, wh): (u64, u64) = match kind {
        SearchKind::Astar => (1000, 1000),
        SearchKind::WeightedAstar(w) => (1000, (w.max(1.0) * 1000.0).round() as u64),
        SearchKind::Greedy => (0, 1000),
    };
    move |g, h| g.saturating_mul(wg).saturating_add(h.saturating_mul(wh))
}

/// Writes `state` with `op` applied into `out` (a reused buffer).
pub(crate) fn apply_into(state: &[u64], op: &Operator, out: &mut State) {
    out.clear();
    out.extend_from_slice(state);
    for &d in op.del() {
        clear(out, d);
    }
    for &a in op.add() {
        set(out, a);
    }
}

/// The outcome when the time, memory or expansion limit ends a search before its next
/// expansion (`stored` states kept so far).
fn limit_reached(
    config: &SearchConfig,
    stats: &SearchStats,
    stored: usize,
    bytes_per_state: u64,
    start: Instant,
) -> Option<Outcome> {
    if config.time_limit.is_some_and(|t| start.elapsed() >= t) {
        return Some(Outcome::Timeout);
    }
    let memory_check = stats.expanded.is_multiple_of(256);
    if memory_check
        && config
            .memory_limit
            .is_some_and(|m| stored as u64 * bytes_per_state > m)
    {
        return Some(Outcome::LimitReached(format!(
            "memory limit after {stored} states"
        )));
    }
    if config.expansion_limit.is_some_and(|l| stats.expanded >= l) {
        return Some(Outcome::LimitReached(format!(
            "expansion limit of {} reached",
            stats.expanded
        )));
    }
    None
}

/// Limits of one search beyond its configuration.
struct Limits {
    /// When it started (for the time limit).
    start: Instant,
    /// Most heuristic work ([`Heuristic::work`]).
    work: Option<u64>,
    /// Most heuristic evaluations.
    evaluations: Option<u64>,
}

impl Limits {
    /// The outcome when the heuristic's budget of work or evaluations is spent (checked
    /// before each evaluation).
    fn exhausted(&self, h: &dyn Heuristic, stats: &SearchStats) -> Option<Outcome> {
        if self.work.is_some_and(|w| h.work() >= w) {
            return Some(Outcome::LimitReached(format!(
                "work limit of {w} reached",
                w = h.work()
            )));
        }
        if self.evaluations.is_some_and(|e| stats.evaluated >= e) {
            return Some(Outcome::LimitReached(format!(
                "evaluation limit of {e} reached",
                e = stats.evaluated
            )));
        }
        None
    }
}

#[allow(clippy::too_many_arguments)]
fn run(
    task: &GroundTask,
    successors: &Successors<'_>,
    init: &State,
    goal: &GoalSpec,
    config: &SearchConfig,
    h: &mut dyn Heuristic,
    stats: &mut SearchStats,
    limits: Limits,
) -> Outcome {
    let start = limits.start;
    if goal.clauses.is_empty() {
        return Outcome::Unsolvable;
    }
    let words = task.state_words();
    let mut init = init.clone();
    init.resize(words, 0);
    let key = priority(config.kind);
    let mut states: Vec<State> = Vec::new();
    let mut index: StateMap = StateMap::default();
    let mut nodes: Vec<Node> = Vec::new();
    let mut open: BinaryHeap<Reverse<(u64, u64, u64, u32)>> = BinaryHeap::new();
    let mut preferred_open: BinaryHeap<Reverse<(u64, u64, u64, u32)>> = BinaryHeap::new();
    let mut counter = 0u64;
    let e = h.evaluate_node(&init, 0, None);
    stats.evaluated += 1;
    stats.initial_h = e.value;
    let Some(h0) = e.value else {
        return Outcome::Unsolvable;
    };
    states.push(init.clone());
    index.insert(init, 0);
    nodes.push(Node {
        state: 0,
        g: 0,
        parent: u32::MAX,
        op: u32::MAX,
        h: h0,
        closed: false,
    });
    open.push(Reverse((key(0, h0), h0, counter, 0)));
    let mut preferred_now: Vec<u32> = e.preferred;
    preferred_now.sort_unstable();
    let mut helpful: HashMap<u32, Vec<u32>> = HashMap::new();
    let use_preferred = config.preferred_operators && !matches!(config.kind, SearchKind::Astar);
    let mut turn = 0u64;
    let mut next: State = Vec::with_capacity(words);
    let mut applicable_now: Vec<u32> = Vec::new();
    let bytes_per_state = (words * 8 + 64) as u64;
    loop {
        turn += 1;
        let from_preferred = use_preferred && turn.is_multiple_of(2) && !preferred_open.is_empty();
        let popped = if from_preferred {
            preferred_open.pop()
        } else {
            open.pop()
        };
        let Some(Reverse((_, _, _, id))) = popped else {
            if preferred_open.is_empty() {
                return Outcome::Unsolvable;
            }
            continue;
        };
        let id = id as usize;
        if nodes[id].closed {
            continue;
        }
        let state = states[nodes[id].state as usize].clone();
        if is_goal(goal, &state) {
            return plan_to(task, &nodes, id);
        }
        if let Some(stop) = limit_reached(config, stats, states.len(), bytes_per_state, start) {
            return stop;
        }
        nodes[id].closed = true;
        stats.expanded += 1;
        let g = nodes[id].g;
        if use_preferred && id != 0 {
            // Helpful actions of this state, kept from its evaluation when it was generated
            // (re-evaluated only for a reopened state, whose list was used up).
            preferred_now = match helpful.remove(&(id as u32)) {
                Some(p) => p,
                None => {
                    stats.evaluated += 1;
                    h.evaluate(&state).preferred
                }
            };
            preferred_now.sort_unstable();
        }
        successors.applicable(task, &state, &mut applicable_now);
        for &oi in &applicable_now {
            let op = &task.operators[oi as usize];
            // Most successors are duplicates: build them in a reused buffer, copy only new ones.
            apply_into(&state, op, &mut next);
            stats.generated += 1;
            let ng = g + op.cost;
            let preferred = use_preferred && preferred_now.binary_search(&oi).is_ok();
            if let Some(&sid) = index.get(next.as_slice()) {
                let nid = sid as usize; // node ids equal state ids
                if ng < nodes[nid].g {
                    if nodes[nid].closed {
                        stats.reopened += 1;
                        nodes[nid].closed = false;
                    }
                    nodes[nid].g = ng;
                    nodes[nid].parent = id as u32;
                    nodes[nid].op = oi;
                    counter += 1;
                    let hv = nodes[nid].h;
                    open.push(Reverse((key(ng, hv), hv, counter, nid as u32)));
                    if preferred {
                        preferred_open.push(Reverse((key(ng, hv), hv, counter, nid as u32)));
                    }
                }
                continue;
            }
            // Evaluations can be slow (LM-cut on large tasks): check the clock before each.
            if config.time_limit.is_some_and(|t| start.elapsed() >= t) {
                return Outcome::Timeout;
            }
            if let Some(stop) = limits.exhausted(h, stats) {
                return stop;
            }
            // Node ids are state ids: the next one, if it is not a dead end.
            let e = h.evaluate_node(&next, states.len() as u32, Some((id as u32, oi)));
            stats.evaluated += 1;
            let Some(hv) = e.value else { continue };
            let nid = states.len() as u32;
            if use_preferred {
                helpful.insert(nid, e.preferred);
            }
            states.push(next.clone());
            index.insert(next.clone(), nid);
            nodes.push(Node {
                state: nid,
                g: ng,
                parent: id as u32,
                op: oi,
                h: hv,
                closed: false,
            });
            counter += 1;
            open.push(Reverse((key(ng, hv), hv, counter, nid)));
            if preferred {
                preferred_open.push(Reverse((key(ng, hv), hv, counter, nid)));
            }
        }
    }
}

/// Writes (operator, `bound(operator, its cost)`) for each of `ops` into `out`.
fn successor_bounds(
    task: &GroundTask,
    ops: &[u32],
    bound: impl Fn(u32, u64) -> u64,
    out: &mut Vec<(u32, u64)>,
) {
    out.clear();
    out.extend(
        ops.iter()
            .map(|&oi| (oi, bound(oi, task.operators[oi as usize].cost))),
    );
}

/// A* with deferred evaluation: a generated state enters the queue with a lower bound
/// from its parent's evaluation ([`Heuristic::successor_bound`]), and is evaluated only
/// when it comes out first. If its own estimate is higher it goes back with that, else it is
/// expanded at once. Every key stays a lower bound on the cost of a plan through its state,
/// so a goal taken from the queue is optimal, as in [`run`]; states whose bound already
/// keeps them in the queue past the goal are never evaluated. A state keeps the larger of
/// its bound and its estimate (both admissible).
#[allow(clippy::too_many_arguments)]
fn run_deferred(
    task: &GroundTask,
    successors: &Successors<'_>,
    init: &State,
    goal: &GoalSpec,
    config: &SearchConfig,
    h: &mut dyn Heuristic,
    stats: &mut SearchStats,
    limits: Limits,
) -> Outcome {
    let start = limits.start;
    if goal.clauses.is_empty() {
        return Outcome::Unsolvable;
    }
    let words = task.state_words();
    let mut root = init.clone();
    root.resize(words, 0);
    let mut states: Vec<State> = Vec::new();
    let mut index: StateMap = StateMap::default();
    let mut nodes: Vec<Node> = Vec::new();
    let mut evaluated: Vec<bool> = Vec::new();
    // (f, h, insertion counter, node): f = g + h, ties to the smaller h, then the older.
    let mut open: BinaryHeap<Reverse<(u64, u64, u64, u32)>> = BinaryHeap::new();
    let mut counter = 0u64;
    // Bounds for the successors of states evaluated but sent back, by node: (operator,
    // bound), computed while their evaluation was the heuristic's last.
    let mut bounds_of: FastMap<u32, Vec<(u32, u64)>> = FastMap::default();
    let mut bounds_now: Vec<(u32, u64)> = Vec::new();
    let mut applicable_now: Vec<u32> = Vec::new();
    let mut next: State = Vec::with_capacity(words);
    let bytes_per_state = (words * 8 + 64) as u64;
    states.push(root.clone());
    index.insert(root, 0);
    nodes.push(Node {
        state: 0,
        g: 0,
        parent: u32::MAX,
        op: u32::MAX,
        h: 0,
        closed: false,
    });
    // The root is evaluated first, as in the other searches (the initial estimate, and a
    // dead end found before anything is stored).
    let e = h.evaluate_node(&states[0], 0, None);
    stats.evaluated += 1;
    stats.initial_h = e.value;
    let Some(h0) = e.value else {
        return Outcome::Unsolvable;
    };
    nodes[0].h = h0;
    evaluated.push(true);
    successors.applicable(task, &states[0], &mut applicable_now);
    let mut root_bounds = Vec::new();
    successor_bounds(
        task,
        &applicable_now,
        |oi, cost| h.successor_bound(oi, cost, h0),
        &mut root_bounds,
    );
    // Entries in `bounds_of`, for the memory limit.
    let mut bound_entries = root_bounds.len();
    bounds_of.insert(0, root_bounds);
    open.push(Reverse((h0, h0, counter, 0)));
    loop {
        let Some(Reverse((f, _, _, id))) = open.pop() else {
            return Outcome::Unsolvable;
        };
        let id = id as usize;
        // Closed, or an older entry of a state since reached more cheaply or re-keyed.
        if nodes[id].closed || f != nodes[id].g.saturating_add(nodes[id].h) {
            continue;
        }
        let state = states[nodes[id].state as usize].clone();
        if is_goal(goal, &state) {
            return plan_to(task, &nodes, id);
        }
        // The kept bounds count against the memory limit as the states they would fill.
        let stored = states.len() + (bound_entries * 16).div_ceil(bytes_per_state as usize);
        if let Some(stop) = limit_reached(config, stats, stored, bytes_per_state, start) {
            return stop;
        }
        let g = nodes[id].g;
        let fresh = !evaluated[id];
        if fresh {
            successors.applicable(task, &state, &mut applicable_now);
            if let Some(stop) = limits.exhausted(h, stats) {
                return stop;
            }
            let parent = (nodes[id].parent != u32::MAX).then(|| (nodes[id].parent, nodes[id].op));
            let e = h.evaluate_node(&state, id as u32, parent);
            stats.evaluated += 1;
            evaluated[id] = true;
            let Some(hv) = e.value else {
                // A dead end: never expanded, never queued again.
                nodes[id].closed = true;
                nodes[id].h = u64::MAX;
                continue;
            };
            let hv = hv.max(nodes[id].h);
            successor_bounds(
                task,
                &applicable_now,
                |oi, cost| h.successor_bound(oi, cost, hv),
                &mut bounds_now,
            );
            if hv > nodes[id].h {
                nodes[id].h = hv;
                counter += 1;
                open.push(Reverse((g + hv, hv, counter, id as u32)));
                // Expanded now only if nothing else comes first.
                if open.peek().is_some_and(|Reverse(top)| top.3 != id as u32) {
                    bound_entries += bounds_now.len();
                    bounds_of.insert(id as u32, std::mem::take(&mut bounds_now));
                    continue;
                }
                open.pop();
            }
        } else {
            match bounds_of.remove(&(id as u32)) {
                Some(b) => {
                    bound_entries -= b.len();
                    bounds_now = b;
                }
                None => {
                    // Reopened after its expansion: the parent bound of any admissible h.
                    successors.applicable(task, &state, &mut applicable_now);
                    let hv = nodes[id].h;
                    successor_bounds(
                        task,
                        &applicable_now,
                        |_, cost| hv.saturating_sub(cost),
                        &mut bounds_now,
                    );
                }
            }
        }
        nodes[id].closed = true;
        stats.expanded += 1;
        for &(oi, bound) in &bounds_now {
            let op = &task.operators[oi as usize];
            apply_into(&state, op, &mut next);
            stats.generated += 1;
            let ng = g + op.cost;
            if let Some(&sid) = index.get(next.as_slice()) {
                let nid = sid as usize;
                let node = &mut nodes[nid];
                if node.h == u64::MAX || ng >= node.g {
                    continue;
                }
                if node.closed {
                    stats.reopened += 1;
                    node.closed = false;
                }
                node.g = ng;
                node.parent = id as u32;
                node.op = oi;
                node.h = node.h.max(bound);
                counter += 1;
                open.push(Reverse((ng + node.h, node.h, counter, sid)));
                continue;
            }
            if config.time_limit.is_some_and(|t| start.elapsed() >= t) {
                return Outcome::Timeout;
            }
            let nid = states.len() as u32;
            states.push(next.clone());
            index.insert(next.clone(), nid);
            nodes.push(Node {
                state: nid,
                g: ng,
                parent: id as u32,
                op: oi,
                h: bound,
                closed: false,
            });
            evaluated.push(false);
            counter += 1;
            open.push(Reverse((ng + bound, bound, counter, nid)));
        }
    }
}

/// The plan that reaches node `id`: operator indices from the root, and their cost.
fn plan_to(task: &GroundTask, nodes: &[Node], id: usize) -> Outcome {
    let mut plan = Vec::new();
    let mut cur = id;
    while nodes[cur].parent != u32::MAX {
        plan.push(nodes[cur].op);
        cur = nodes[cur].parent as usize;
    }
    plan.reverse();
    // The plan's own cost, not the node's g: with reopening, a node's g can be stale (its
    // parent was later reached more cheaply and the node not re-expanded), so the parent chain
    // may be cheaper than g. Under A* they agree; under weighted A* they need not (found by
    // `foresight replay --validate` on a 10,000-state sweep).
    let cost = plan.iter().map(|&o| task.operators[o as usize].cost).sum();
    Outcome::Solved { plan, cost }
}

/// Best-first search with deferred evaluation (Fast Downward's lazy search): the queues hold
/// (parent, operator) pairs keyed by the child's g and the *parent's* h; a pair taken from
/// the queue is applied, its state evaluated once, and, unless it was reached before at no
/// higher cost, expanded. Preferred operators of the evaluated state feed the second queue,
/// taken from on alternate turns as in [`run`].
#[allow(clippy::too_many_arguments)]
fn run_lazy(
    task: &GroundTask,
    successors: &Successors<'_>,
    init: &State,
    goal: &GoalSpec,
    config: &SearchConfig,
    h: &mut dyn Heuristic,
    stats: &mut SearchStats,
    limits: Limits,
) -> Outcome {
    let start = limits.start;
    if goal.clauses.is_empty() {
        return Outcome::Unsolvable;
    }
    let words = task.state_words();
    let mut root = init.clone();
    root.resize(words, 0);
    let key = priority(config.kind);
    // Queue entries: (key, parent's h, insertion counter, parent node, operator).
    type Entry = Reverse<(u64, u64, u64, u32, u32)>;
    let mut open: BinaryHeap<Entry> = BinaryHeap::new();
    let mut preferred_open: BinaryHeap<Entry> = BinaryHeap::new();
    let mut states: Vec<State> = Vec::new();
    let mut index: StateMap = StateMap::default();
    let mut nodes: Vec<Node> = Vec::new();
    let mut counter = 0u64;
    let use_preferred = config.preferred_operators;
    let bytes_per_state = (words * 8 + 64) as u64;
    let mut applicable_now: Vec<u32> = Vec::new();
    let mut next: State = Vec::with_capacity(words);
    // The node to expand next: the root first, then whatever the queues give.
    let mut pending: Option<(usize, Vec<u32>)> = {
        let e = h.evaluate(&root);
        stats.evaluated += 1;
        stats.initial_h = e.value;
        let Some(h0) = e.value else {
            return Outcome::Unsolvable;
        };
        states.push(root.clone());
        index.insert(root, 0);
        nodes.push(Node {
            state: 0,
            g: 0,
            parent: u32::MAX,
            op: u32::MAX,
            h: h0,
            closed: false,
        });
        Some((0, e.preferred))
    };
    let mut turn = 0u64;
    loop {
        if let Some((id, mut preferred_now)) = pending.take() {
            let state = states[nodes[id].state as usize].clone();
            if is_goal(goal, &state) {
                return plan_to(task, &nodes, id);
            }
            // (The clock too: reopened states are expanded without an evaluation.)
            if let Some(stop) = limit_reached(config, stats, states.len(), bytes_per_state, start) {
                return stop;
            }
            nodes[id].closed = true;
            stats.expanded += 1;
            preferred_now.sort_unstable();
            let (g, hv) = (nodes[id].g, nodes[id].h);
            successors.applicable(task, &state, &mut applicable_now);
            for &oi in &applicable_now {
                let cost = task.operators[oi as usize].cost;
                let ng = g + cost;
                // A preferred operator is a step of the relaxed plan: assume it brings the
                // progress its cost buys. Keyed with the parent's estimate unchanged, a
                // costly step (filling a jar, 1,000) would wait behind every cheap detour
                // whose key it exceeds, and weighted A* would explode on them.
                let preferred = use_preferred && preferred_now.binary_search(&oi).is_ok();
                let hc = if preferred {
                    hv.saturating_sub(cost)
                } else {
                    hv
                };
                counter += 1;
                let entry = Reverse((key(ng, hc), hc, counter, id as u32, oi));
                if preferred {
                    preferred_open.push(entry);
                }
                open.push(entry);
                stats.generated += 1;
            }
        }
        turn += 1;
        let from_preferred = use_preferred && turn.is_multiple_of(2) && !preferred_open.is_empty();
        let popped = if from_preferred {
            preferred_open.pop()
        } else {
            open.pop().or_else(|| preferred_open.pop())
        };
        let Some(Reverse((_, _, _, parent, oi))) = popped else {
            return Outcome::Unsolvable;
        };
        let parent = parent as usize;
        let op = &task.operators[oi as usize];
        let ng = nodes[parent].g + op.cost;
        apply_into(&states[nodes[parent].state as usize], op, &mut next);
        if let Some(&sid) = index.get(next.as_slice()) {
            let nid = sid as usize;
            // Reached before at no higher cost (or a dead end): nothing new.
            if ng >= nodes[nid].g || nodes[nid].h == u64::MAX {
                continue;
            }
            if nodes[nid].closed {
                stats.reopened += 1;
            }
            nodes[nid].g = ng;
            nodes[nid].parent = parent as u32;
            nodes[nid].op = oi;
            // Its estimate is known; its helpful actions are recomputed only if wanted.
            let preferred = if use_preferred {
                stats.evaluated += 1;
                h.evaluate(&next).preferred
            } else {
                Vec::new()
            };
            pending = Some((nid, preferred));
            continue;
        }
        if config.time_limit.is_some_and(|t| start.elapsed() >= t) {
            return Outcome::Timeout;
        }
        if let Some(stop) = limits.exhausted(h, stats) {
            return stop;
        }
        let e = h.evaluate(&next);
        stats.evaluated += 1;
        let nid = states.len();
        states.push(next.clone());
        index.insert(next.clone(), nid as u32);
        nodes.push(Node {
            state: nid as u32,
            g: ng,
            parent: parent as u32,
            op: oi,
            h: e.value.unwrap_or(u64::MAX),
            closed: e.value.is_none(),
        });
        if e.value.is_some() {
            pending = Some((nid, e.preferred));
        }
    }
}

/// Expansions a weighted A* or greedy search with FF gets in [`satisficing`] before it starts
/// over with the additive heuristic (about a second of search on a 31-location restaurant).
pub const FF_FALLBACK_EXPANSIONS: u64 = 10_000;

/// Satisficing planning that does not drown on FF's plateaus. FF counts each pick of a
/// clear-the-table task once and no place (the hand stays free in the relaxation), so weighted
/// A* + FF expands hundreds of thousands of states on a table with nine items (measured: 211,449
/// expansions, 20.8 s; the additive heuristic solves it in 171 expansions, 30 ms, same cost);
/// but FF is faster and its plans cheaper on the other tasks (h_add's labels are 4–7% higher on
/// default restaurants, docs/BENCHMARKS.md). So: the configured search for
/// [`FF_FALLBACK_EXPANSIONS`], then the same search with h_add for the rest of the limits.
/// Other configurations (A*, other heuristics) run as configured. Deterministic: the switch
/// is by expansions, not time.
pub fn satisficing(
    task: &GroundTask,
    init: &State,
    goal: &GoalSpec,
    config: &SearchConfig,
) -> (Outcome, SearchStats) {
    satisficing_falling_back_after(task, init, goal, config, FF_FALLBACK_EXPANSIONS)
}

/// [`satisficing`] with FF's share given: FF for `ff_expansions` (or the configured expansion
/// limit, if lower), then h_add for the rest of the limits. Small budgets (an optional
/// candidate of anticipatory planning: a few thousand expansions) split this way lose fewer
/// goals than FF alone on its plateaus.
pub fn satisficing_falling_back_after(
    task: &GroundTask,
    init: &State,
    goal: &GoalSpec,
    config: &SearchConfig,
    ff_expansions: u64,
) -> (Outcome, SearchStats) {
    let with_ff = matches!(
        config.heuristic,
        HeuristicKind::Ff | HeuristicKind::FfBalanced
    );
    if !with_ff || config.kind == SearchKind::Astar {
        return search(task, init, goal, config);
    }
    let start = Instant::now();
    let budget = config
        .expansion_limit
        .map_or(ff_expansions, |l| l.min(ff_expansions));
    let first = SearchConfig {
        expansion_limit: Some(budget),
        ..config.clone()
    };
    // The stages differ only in heuristic and limits: one pruning and successor generator
    // serve both.
    let (setup, relaxed) = Setup::new(task, init, goal, &first);
    let (outcome, mut stats) =
        search_within(task, init, goal, &first, None, None, &setup, relaxed, start);
    let user_limit_reached = config.expansion_limit.is_some_and(|l| l <= budget);
    if !matches!(outcome, Outcome::LimitReached(_)) || user_limit_reached {
        return (outcome, stats);
    }
    let second = SearchConfig {
        heuristic: HeuristicKind::Hadd,
        time_limit: config.time_limit.map(|t| t.saturating_sub(start.elapsed())),
        expansion_limit: config
            .expansion_limit
            .map(|l| l.saturating_sub(stats.expanded)),
        ..config.clone()
    };
    let (outcome, more) = search_within(
        task,
        init,
        goal,
        &second,
        None,
        None,
        &setup,
        setup.relaxed_task(task, goal, &second),
        Instant::now(),
    );
    stats.count_in(&more);
    stats.micros = start.elapsed().as_micros() as u64;
    (outcome, stats)
}

/// Evaluations A* + hmax gets in [`optimal_portfolio`] before A* + LM-cut (under
/// state-equation weights) takes over. Where hmax needs more, LM-cut usually needs far fewer
/// (a 14-room home's placement: hmax 1,176 evaluations, 264 ms; LM-cut 4, 112 ms), and every
/// corpus problem hmax solves quickly takes at most 115. On the corpus (docs/BENCHMARKS.md)
/// 64 and 128 were best (search time summed over the 25 solved problems 2,592 -> 1,656 and
/// 1,661 ms against the 1,000 expansions this replaces); 32 slows small problems (a default
/// restaurant's serve-water 1.0 -> 12.6 ms), 512 keeps more of hmax's waste.
pub const PORTFOLIO_HMAX_EVALUATIONS: u64 = 128;

/// Relaxed operators from which [`optimal_portfolio`] projects its relaxed task's parameters
/// ([`RelaxedTask::projection_of`]) before the first stage rather than leave hmax to do it
/// after [`crate::heuristics::hmax::EVALUATIONS_BEFORE_PROJECTING`] evaluations, which the
/// first stage never reaches. On the 31-location restaurants (36,000 operators) projecting
/// takes 21 ms and makes an hmax evaluation 0.93 -> 0.12 ms, paying for itself after about
/// 26 evaluations; on a default restaurant (1,300 operators) it would take 1.35 ms for
/// 0.02 ms an evaluation (`factor_dump` example). A search whose pruning keeps this many
/// operators cuts its projection from the task's projection of every operator instead
/// ([`RelaxedTask::projection_for`], about 1 ms; the task's is made once, by the first such
/// search, and counted as the task's, [`GroundTask::shared_build_time`]).
pub const PORTFOLIO_PROJECT_FROM_OPERATORS: usize = 10_000;

/// Optimal planning with two admissible configurations in turn: A* + hmax (cheap per state,
/// enough when the relaxation is nearly exact, e.g. single placements in small houses) for
/// [`PORTFOLIO_HMAX_EVALUATIONS`] evaluations, then A* + LM-cut under state-equation weights
/// for the rest ([`crate::heuristics::opcount::StateEquationLmCut`]: 2.1x less search time
/// than plain LM-cut on the corpus's five search-heavy solved problems), with the transport
/// bound in LM-cut's share where a robot carries items ([`crate::heuristics::transport`]:
/// it solves the large restaurants' serve-fruit-bowl, docs/BENCHMARKS.md), both with deferred
/// evaluation (`lazy`: a state is evaluated only when its parent's bound brings it to the
/// front of the queue, and LM-cut's bound for a successor keeps the cuts that miss its
/// operator: 15-27% fewer evaluations on the hard corpus problems). Both are optimal, so the
/// plan is; an Unsolvable from either is final. The switch does not depend on time, so the
/// plan found is the same on any machine (unless the overall time limit ends the search).
pub fn optimal_portfolio(
    task: &GroundTask,
    init: &State,
    goal: &GoalSpec,
    config: &SearchConfig,
) -> (Outcome, SearchStats) {
    let start = Instant::now();
    // Both stages keep the caller's limits, pruning and relaxation; the rest is fixed here.
    let first = SearchConfig {
        kind: SearchKind::Astar,
        heuristic: HeuristicKind::Hmax,
        preferred_operators: false,
        lazy: true,
        ..config.clone()
    };
    // The stages differ only in heuristic and limits: one pruning and successor generator
    // serve both.
    let setup = Setup::pruned(task, init, goal, &first);
    // Large tasks: one parameter projection, up front, for both stages (the same hmax
    // values, and LM-cut projects anyway), cut from the task's projection of every operator
    // where it has one (made once per task, as grounding is; a cut costs about a millisecond,
    // so it pays even where relevance leaves fewer operators than projecting one search's
    // relaxation would pay for).
    let cut = (first.relaxation_ignores.is_empty()
        && setup.pruning.kept.len() >= PORTFOLIO_PROJECT_FROM_OPERATORS)
        .then(|| RelaxedTask::projection_for(task, goal, &setup.pruning))
        .flatten();
    let (relaxed, projected, operators) = match cut {
        Some((p, operators)) => (p.clone(), Some(p), operators),
        None => {
            let relaxed = setup.relaxed_task(task, goal, &first);
            let operators = relaxed.ops.len();
            let projected = (operators >= PORTFOLIO_PROJECT_FROM_OPERATORS)
                .then(|| relaxed.projection_of(task))
                .flatten();
            match projected {
                Some(p) => (p.clone(), Some(p), operators),
                None => (relaxed, None, operators),
            }
        }
    };
    let (outcome, mut stats) = search_within(
        task,
        init,
        goal,
        &first,
        None,
        Some(PORTFOLIO_HMAX_EVALUATIONS),
        &setup,
        relaxed,
        start,
    );
    if matches!(
        outcome,
        Outcome::Solved { .. } | Outcome::Unsolvable | Outcome::Timeout
    ) {
        return (outcome, stats);
    }
    let second = SearchConfig {
        // What `LmcutSeqTransport` comes to on a task too large for its LP (LM-cut with the
        // transport bound), decided on the operators before projection, as it would be
        // without one.
        heuristic: if operators > MAX_OPERATORS_FOR_WEIGHTS {
            HeuristicKind::LmcutTransport
        } else {
            HeuristicKind::LmcutSeqTransport
        },
        time_limit: config.time_limit.map(|t| t.saturating_sub(start.elapsed())),
        expansion_limit: config
            .expansion_limit
            .map(|l| l.saturating_sub(stats.expanded)),
        ..first
    };
    let (outcome, more) = search_within(
        task,
        init,
        goal,
        &second,
        None,
        None,
        &setup,
        projected.unwrap_or_else(|| setup.relaxed_task(task, goal, &second)),
        Instant::now(),
    );
    stats.count_in(&more);
    stats.initial_h = stats.initial_h.max(more.initial_h);
    stats.micros = start.elapsed().as_micros() as u64;
    (outcome, stats)
}

#[cfg(test)]
mod tests {
    use super::{apply_into, SearchConfig, Setup, SuccessorGenerator, Successors};
    use crate::world::testing::grounded;
    use foresight_world::restaurant::{self, LayoutSource, RestaurantSettings};

    /// Where pruning keeps nearly every operator, the shared generator filtered by the kept
    /// mask answers exactly what a generator of the kept operators does, in the same order,
    /// and both what a test of every kept operator finds, along a walk through the states
    /// those operators reach.
    #[test]
    fn the_kept_mask_gives_what_a_generator_of_the_kept_operators_gives() {
        let env =
            restaurant::generate(4, RestaurantSettings::large(), LayoutSource::Procedural).unwrap();
        let (planner, init, goals) = grounded(&env, 6);
        let task = &planner.task;
        let (mut masked, mut compared) = (0, 0);
        for goal in goals {
            let setup = Setup::pruned(task, &init, &goal, &SearchConfig::default());
            let Some(mask) = setup.kept_mask.as_deref() else {
                continue;
            };
            masked += 1;
            let own = SuccessorGenerator::new(task, &setup.pruning.kept);
            let filtered = Successors {
                generator: task.index().successors(task),
                kept: Some(mask),
            };
            let (mut a, mut b) = (Vec::new(), Vec::new());
            let mut s = init.clone();
            let mut next = Vec::new();
            for step in 0..15 {
                own.applicable(task, &s, &mut a);
                filtered.applicable(task, &s, &mut b);
                assert_eq!(a, b);
                // And what testing every kept operator finds (the screens drop none).
                let scanned: Vec<u32> = setup
                    .pruning
                    .kept
                    .iter()
                    .copied()
                    .filter(|&o| super::applicable(&task.operators[o as usize], &s))
                    .collect();
                assert_eq!(a, scanned);
                assert!(a
                    .iter()
                    .all(|o| setup.pruning.kept.binary_search(o).is_ok()));
                compared += 1;
                let Some(&o) = a.get((step * 7) % a.len().max(1)) else {
                    break;
                };
                apply_into(&s, &task.operators[o as usize], &mut next);
                std::mem::swap(&mut s, &mut next);
            }
        }
        assert!(masked >= 3 && compared > 40, "{masked} {compared}");
    }
}
