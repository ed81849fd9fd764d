//! Grounding: from a domain and the objects and static facts of a problem to operators over
//! fluent atoms, once; initial states and goals are compiled against that task afterwards, so
//! a whole environment's states and tasks share one grounding.
//!
//! Static predicates (never in an effect) are evaluated during grounding, quantifiers are
//! expanded over the typed objects, and each precondition is put in disjunctive normal form:
//! one operator per disjunct, each a conjunction of positive and negative fluent literals.
//! Conjunctive schemas (both project domains) go through a compiled grounder instead
//! (`ground/simple.rs`), which gives exactly the same task about ten times faster.
use crate::hash::{FastMap, FastSet};
use crate::index::TaskIndex;
use crate::pddl::{Action, Condition, CostExpr, Domain, Effect, Problem, Term, Typed};
use std::collections::{BTreeSet, HashMap, HashSet};
use std::sync::{Arc, OnceLock};

mod simple;

/// Grounding failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GroundError {
    /// The problem names objects, types, predicates or functions the domain lacks.
    #[error("{0}")]
    Mismatch(String),
    /// A formula's normal form or the operator count would be too large.
    #[error("{0}")]
    TooLarge(String),
}

/// Index of a fluent atom.
pub type AtomId = u32;

/// A grounded action with a conjunctive precondition.
///
/// Its argument and atom lists live one after another in a single allocation: grounding a
/// 31-location restaurant makes 38,000 operators, and five vectors each were a fifth of
/// its instructions (in malloc) and several megabytes of page faults.
#[derive(Clone, PartialEq, Eq)]
pub struct Operator {
    /// The action schema's name (shared by the schema's operators).
    pub action: Arc<str>,
    /// Cost.
    pub cost: u64,
    /// Arguments, positive preconditions, negative preconditions, adds, deletes.
    lists: Box<[u32]>,
    /// Where the lists after the arguments start in `lists`.
    starts: [u32; 4],
}

impl Operator {
    /// An operator of schema `action` with arguments `args` (object indices bound to its
    /// parameters), atoms that must be true (`pre_pos`) and false (`pre_neg`), atoms made
    /// true (`add`) and false (`del`; an atom both added and deleted ends true), and `cost`.
    pub fn new(
        action: Arc<str>,
        args: &[u32],
        pre_pos: &[AtomId],
        pre_neg: &[AtomId],
        add: &[AtomId],
        del: &[AtomId],
        cost: u64,
    ) -> Self {
        let parts = [args, pre_pos, pre_neg, add, del];
        let mut lists = Vec::with_capacity(parts.iter().map(|p| p.len()).sum());
        let mut starts = [0u32; 4];
        for (k, part) in parts.iter().enumerate() {
            if k > 0 {
                starts[k - 1] = lists.len() as u32;
            }
            lists.extend_from_slice(part);
        }
        Self {
            action,
            cost,
            lists: lists.into_boxed_slice(),
            starts,
        }
    }

    fn list(&self, k: usize) -> &[u32] {
        let start = if k == 0 {
            0
        } else {
            self.starts[k - 1] as usize
        };
        let end = self.starts.get(k).map_or(self.lists.len(), |&e| e as usize);
        &self.lists[start..end]
    }

    /// Object indices bound to its parameters.
    pub fn args(&self) -> &[u32] {
        self.list(0)
    }

    /// Atoms that must be true.
    pub fn pre_pos(&self) -> &[AtomId] {
        self.list(1)
    }

    /// Atoms that must be false.
    pub fn pre_neg(&self) -> &[AtomId] {
        self.list(2)
    }

    /// Atoms made true.
    pub fn add(&self) -> &[AtomId] {
        self.list(3)
    }

    /// Atoms made false (an atom both added and deleted ends true).
    pub fn del(&self) -> &[AtomId] {
        self.list(4)
    }

    /// Atoms it uses up: needed true, made false, and not added back.
    pub fn used_up(&self) -> impl Iterator<Item = AtomId> + '_ {
        self.del()
            .iter()
            .copied()
            .filter(|d| self.pre_pos().contains(d) && !self.add().contains(d))
    }
}

impl std::fmt::Debug for Operator {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Operator")
            .field("action", &self.action)
            .field("args", &self.args())
            .field("pre_pos", &self.pre_pos())
            .field("pre_neg", &self.pre_neg())
            .field("add", &self.add())
            .field("del", &self.del())
            .field("cost", &self.cost)
            .finish()
    }
}

/// A goal in disjunctive normal form over fluent atoms: reached when any clause holds.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct GoalSpec {
    /// (positive atoms, negative atoms) per clause; no clause = unsatisfiable.
    pub clauses: Vec<(Vec<AtomId>, Vec<AtomId>)>,
}

impl GoalSpec {
    /// The objects its atoms name, ascending.
    pub fn objects(&self, task: &GroundTask) -> Vec<u32> {
        let mut out: Vec<u32> = self
            .clauses
            .iter()
            .flat_map(|(pos, neg)| pos.iter().chain(neg))
            .flat_map(|&a| task.atoms[a as usize].1.iter().copied())
            .collect();
        out.sort_unstable();
        out.dedup();
        out
    }
}

/// A state: one bit per fluent atom.
pub type State = Vec<u64>;

/// Sets bit `a`.
pub fn set(s: &mut [u64], a: AtomId) {
    s[a as usize / 64] |= 1 << (a % 64);
}

/// Clears bit `a`.
pub fn clear(s: &mut [u64], a: AtomId) {
    s[a as usize / 64] &= !(1 << (a % 64));
}

/// Whether bit `a` is set.
pub fn test(s: &[u64], a: AtomId) -> bool {
    s[a as usize / 64] & (1 << (a % 64)) != 0
}

/// The grounded task of a domain over a set of objects and static facts.
#[derive(Debug, Clone)]
pub struct GroundTask {
    /// Object names; arguments are indices into this.
    pub objects: Vec<String>,
    object_types: Vec<String>,
    /// Fluent atoms as (predicate, object indices).
    pub atoms: Vec<(String, Vec<u32>)>,
    atom_index: FastMap<(String, Vec<u32>), AtomId>,
    /// The operators.
    pub operators: Vec<Operator>,
    domain: Domain,
    fluent_predicates: HashSet<String>,
    statics: FastSet<(String, Vec<u32>)>,
    /// The operator indices every search shares, built on first use and dropped when an atom
    /// is interned (operators change only while grounding).
    index: OnceLock<TaskIndex>,
}

/// A callback over variable bindings during quantifier expansion.
type BindingVisitor<'a> =
    dyn FnMut(&mut GroundTask, &mut HashMap<String, u32>) -> Result<(), GroundError> + 'a;

/// Most clauses a normal form may have before grounding gives up.
const MAX_CLAUSES: usize = 4096;
/// Most operators grounding may produce.
const MAX_OPERATORS: usize = 5_000_000;

/// A cost increase with its arguments bound.
enum GroundCost {
    Number(i64),
    Function(String, Vec<u32>),
}

/// What an effect grounds to: adds, deletes, cost increases.
type GroundEffect = (Vec<AtomId>, Vec<AtomId>, Vec<GroundCost>);

/// A grounded formula before normalisation.
enum Gf {
    True,
    False,
    Lit(AtomId, bool),
    And(Vec<Gf>),
    Or(Vec<Gf>),
}

type Clause = (BTreeSet<AtomId>, BTreeSet<AtomId>);

fn dnf(f: &Gf) -> Result<Vec<Clause>, GroundError> {
    Ok(match f {
        Gf::True => vec![(BTreeSet::new(), BTreeSet::new())],
        Gf::False => vec![],
        Gf::Lit(a, true) => vec![(BTreeSet::from([*a]), BTreeSet::new())],
        Gf::Lit(a, false) => vec![(BTreeSet::new(), BTreeSet::from([*a]))],
        Gf::Or(fs) => {
            let mut out = Vec::new();
            for f in fs {
                out.extend(dnf(f)?);
                if out.len() > MAX_CLAUSES {
                    return Err(GroundError::TooLarge(format!(
                        "a disjunction has more than {MAX_CLAUSES} cases"
                    )));
                }
            }
            out
        }
        Gf::And(fs) => {
            let mut acc: Vec<Clause> = vec![(BTreeSet::new(), BTreeSet::new())];
            for f in fs {
                let d = dnf(f)?;
                let mut next = Vec::with_capacity(acc.len() * d.len());
                for (ap, an) in &acc {
                    for (bp, bn) in &d {
                        let p: BTreeSet<_> = ap.union(bp).copied().collect();
                        let n: BTreeSet<_> = an.union(bn).copied().collect();
                        if p.is_disjoint(&n) {
                            next.push((p, n));
                        }
                    }
                }
                if next.len() > MAX_CLAUSES {
                    return Err(GroundError::TooLarge(format!(
                        "a conjunction expands to more than {MAX_CLAUSES} cases"
                    )));
                }
                acc = next;
                if acc.is_empty() {
                    break;
                }
            }
            acc
        }
    })
}

impl GroundTask {
    /// Grounds `domain` over the objects and static facts of `problem`.
    pub fn new(domain: &Domain, problem: &Problem) -> Result<Self, GroundError> {
        Self::new_with(domain, problem, true)
    }

    /// [`GroundTask::new`], with simple schemas compiled (`compiled`, [`simple`]) or every
    /// action through the general grounder (to check one against the other).
    fn new_with(domain: &Domain, problem: &Problem, compiled: bool) -> Result<Self, GroundError> {
        if problem.domain != domain.name {
            return Err(GroundError::Mismatch(format!(
                "the problem is for domain `{}`, not `{}`",
                problem.domain, domain.name
            )));
        }
        let mut objects = Vec::new();
        let mut object_types = Vec::new();
        let mut seen = HashSet::new();
        for o in domain.constants.iter().chain(&problem.objects) {
            if o.type_name != "object" && domain.parent_of(&o.type_name).is_none() {
                return Err(GroundError::Mismatch(format!(
                    "object `{}` has undeclared type `{}`",
                    o.name, o.type_name
                )));
            }
            if seen.insert(o.name.clone()) {
                objects.push(o.name.clone());
                object_types.push(o.type_name.clone());
            }
        }
        let mut fluent_predicates = HashSet::new();
        fn effect_preds(e: &Effect, out: &mut HashSet<String>) {
            match e {
                Effect::And(es) => es.iter().for_each(|e| effect_preds(e, out)),
                Effect::Add(a) | Effect::Delete(a) => {
                    out.insert(a.predicate.clone());
                }
                Effect::Forall(_, e) => effect_preds(e, out),
                Effect::IncreaseCost(_) => {}
            }
        }
        for a in &domain.actions {
            effect_preds(&a.effect, &mut fluent_predicates);
        }
        let mut task = GroundTask {
            objects,
            object_types,
            atoms: Vec::new(),
            atom_index: FastMap::default(),
            operators: Vec::new(),
            domain: domain.clone(),
            fluent_predicates,
            statics: FastSet::default(),
            index: OnceLock::new(),
        };
        for a in &problem.init {
            let args = task.const_args(&a.args, &a.predicate)?;
            if !task.fluent_predicates.contains(&a.predicate) {
                task.statics.insert((a.predicate.clone(), args));
            }
        }
        let mut functions: FastMap<(String, Vec<u32>), i64> = FastMap::default();
        for (f, args, v) in &problem.numeric_init {
            let idx = args
                .iter()
                .map(|a| {
                    task.object(a).ok_or_else(|| {
                        GroundError::Mismatch(format!("`(= ({f} ...))` names unknown object `{a}`"))
                    })
                })
                .collect::<Result<Vec<_>, _>>()?;
            functions.insert((f.clone(), idx), *v);
        }
        let mut compiler = simple::Compiler::new(&task, &functions);
        for action in &domain.actions {
            let minimize = problem.minimize_total_cost;
            if !(compiled && simple::ground_simple(&mut task, &mut compiler, action, minimize)?) {
                task.ground_action(action, &functions, minimize)?;
            }
        }
        Ok(task)
    }

    fn object(&self, name: &str) -> Option<u32> {
        self.objects
            .iter()
            .position(|o| o == name)
            .map(|i| i as u32)
    }

    fn const_args(&self, args: &[Term], pred: &str) -> Result<Vec<u32>, GroundError> {
        args.iter()
            .map(|t| match t {
                Term::Const(c) => self.object(c).ok_or_else(|| {
                    GroundError::Mismatch(format!("`({pred} ...)` names unknown object `{c}`"))
                }),
                Term::Var(v) => Err(GroundError::Mismatch(format!(
                    "`({pred} ...)` has unbound variable `?{v}`"
                ))),
            })
            .collect()
    }

    /// Objects of a type (or its subtypes).
    fn of_type(&self, t: &str) -> Vec<u32> {
        (0..self.objects.len() as u32)
            .filter(|&i| self.domain.is_subtype(&self.object_types[i as usize], t))
            .collect()
    }

    /// The id of a fluent atom, interning it.
    pub fn intern(&mut self, predicate: &str, args: Vec<u32>) -> AtomId {
        let key = (predicate.to_string(), args);
        if let Some(&id) = self.atom_index.get(&key) {
            return id;
        }
        let id = self.atoms.len() as AtomId;
        self.atoms.push(key.clone());
        self.atom_index.insert(key, id);
        // The shared index is sized by the atoms: rebuild it on next use.
        self.index.take();
        id
    }

    /// Builds the operator indices that every search of this task reads (operators and atoms
    /// by atom and object) now, rather than in the first search: per-environment work like
    /// grounding, for callers that time the two apart. The relaxation, successor generator
    /// and parameter projection over all operators wait for a search that needs them
    /// ([`TaskIndex`]; [`GroundTask::shared_build_time`] says how long they took). Interning a
    /// new atom afterwards drops them all again.
    pub fn build_index(&self) {
        self.index();
    }

    /// Time spent so far building the per-task structures that searches share and build on
    /// first use (the relaxation, successor generator and parameter projection over all
    /// operators): per-environment work like grounding, which the first search of a task
    /// pays and the others reuse.
    pub fn shared_build_time(&self) -> std::time::Duration {
        self.index
            .get()
            .map_or(std::time::Duration::ZERO, |i| i.lazy_build_time())
    }

    /// The indices over this task's operators that every search reads (see [`TaskIndex`]).
    pub(crate) fn index(&self) -> &TaskIndex {
        self.index.get_or_init(|| TaskIndex::new(self))
    }

    /// The id of a fluent atom, if it exists.
    pub fn atom_id(&self, predicate: &str, args: &[u32]) -> Option<AtomId> {
        self.atom_index
            .get(&(predicate.to_string(), args.to_vec()))
            .copied()
    }

    /// Number of 64-bit words in a state.
    pub fn state_words(&self) -> usize {
        self.atoms.len().div_ceil(64).max(1)
    }

    fn resolve(&self, t: &Term, binding: &HashMap<String, u32>) -> Result<u32, GroundError> {
        match t {
            Term::Var(v) => binding
                .get(v)
                .copied()
                .ok_or_else(|| GroundError::Mismatch(format!("unbound variable `?{v}`"))),
            Term::Const(c) => self
                .object(c)
                .ok_or_else(|| GroundError::Mismatch(format!("unknown object `{c}`"))),
        }
    }

    /// Grounds a condition under a binding; statics and equality are decided here.
    fn ground_condition(
        &mut self,
        c: &Condition,
        b: &mut HashMap<String, u32>,
        positive: bool,
    ) -> Result<Gf, GroundError> {
        Ok(match c {
            Condition::And(cs) | Condition::Or(cs) => {
                let is_and = matches!(c, Condition::And(_)) == positive;
                let parts = cs
                    .iter()
                    .map(|c| self.ground_condition(c, b, positive))
                    .collect::<Result<Vec<_>, _>>()?;
                simplify(parts, is_and)
            }
            Condition::Not(c) => self.ground_condition(c, b, !positive)?,
            Condition::Imply(x, y) => {
                // x → y  ≡  ¬x ∨ y
                let nx = self.ground_condition(x, b, !positive)?;
                let gy = self.ground_condition(y, b, positive)?;
                simplify(vec![nx, gy], !positive)
            }
            Condition::Exists(vars, body) | Condition::Forall(vars, body) => {
                let is_and = matches!(c, Condition::Forall(..)) == positive;
                let mut parts = Vec::new();
                self.expand(vars, 0, b, &mut |task, b| {
                    parts.push(task.ground_condition(body, b, positive)?);
                    Ok(())
                })?;
                simplify(parts, is_and)
            }
            Condition::Equals(x, y) => {
                let same = self.resolve(x, b)? == self.resolve(y, b)?;
                if same == positive {
                    Gf::True
                } else {
                    Gf::False
                }
            }
            Condition::Atom(a) => {
                let args = a
                    .args
                    .iter()
                    .map(|t| self.resolve(t, b))
                    .collect::<Result<Vec<_>, _>>()?;
                if self.fluent_predicates.contains(&a.predicate) {
                    Gf::Lit(self.intern(&a.predicate, args), positive)
                } else if self.statics.contains(&(a.predicate.clone(), args)) == positive {
                    Gf::True
                } else {
                    Gf::False
                }
            }
        })
    }

    /// Calls `f` for every binding of `vars[i..]` to objects of their types.
    fn expand(
        &mut self,
        vars: &[Typed],
        i: usize,
        b: &mut HashMap<String, u32>,
        f: &mut BindingVisitor<'_>,
    ) -> Result<(), GroundError> {
        if i == vars.len() {
            return f(self, b);
        }
        let saved = b.get(&vars[i].name).copied();
        for o in self.of_type(&vars[i].type_name) {
            b.insert(vars[i].name.clone(), o);
            self.expand(vars, i + 1, b, f)?;
        }
        match saved {
            Some(s) => b.insert(vars[i].name.clone(), s),
            None => b.remove(&vars[i].name),
        };
        Ok(())
    }

    fn ground_effect(
        &mut self,
        e: &Effect,
        b: &mut HashMap<String, u32>,
        out: &mut GroundEffect,
    ) -> Result<(), GroundError> {
        match e {
            Effect::And(es) => {
                for e in es {
                    self.ground_effect(e, b, out)?;
                }
            }
            Effect::Add(a) | Effect::Delete(a) => {
                let args = a
                    .args
                    .iter()
                    .map(|t| self.resolve(t, b))
                    .collect::<Result<Vec<_>, _>>()?;
                let id = self.intern(&a.predicate, args);
                if matches!(e, Effect::Add(_)) {
                    out.0.push(id);
                } else {
                    out.1.push(id);
                }
            }
            Effect::Forall(vars, body) => {
                let body = body.clone();
                self.expand(vars, 0, b, &mut |task, b| task.ground_effect(&body, b, out))?;
            }
            Effect::IncreaseCost(c) => out.2.push(match c {
                CostExpr::Number(n) => GroundCost::Number(*n),
                CostExpr::Function(f, args, _) => {
                    let bound = args
                        .iter()
                        .map(|t| self.resolve(t, b))
                        .collect::<Result<Vec<_>, _>>()?;
                    GroundCost::Function(f.clone(), bound)
                }
            }),
        }
        Ok(())
    }

    /// Static literals of the top-level conjunction whose variables are all among `bound`.
    fn prunes(&self, action: &Action, b: &HashMap<String, u32>) -> bool {
        let conj: Vec<&Condition> = match &action.precondition {
            Condition::And(cs) => cs.iter().collect(),
            c => vec![c],
        };
        for c in conj {
            let (atom, positive) = match c {
                Condition::Atom(a) => (a, true),
                Condition::Not(inner) => match inner.as_ref() {
                    Condition::Atom(a) => (a, false),
                    Condition::Equals(x, y) => {
                        if let (Ok(x), Ok(y)) = (self.resolve(x, b), self.resolve(y, b)) {
                            if x == y {
                                return true;
                            }
                        }
                        continue;
                    }
                    _ => continue,
                },
                Condition::Equals(x, y) => {
                    if let (Ok(x), Ok(y)) = (self.resolve(x, b), self.resolve(y, b)) {
                        if x != y {
                            return true;
                        }
                    }
                    continue;
                }
                _ => continue,
            };
            if self.fluent_predicates.contains(&atom.predicate) {
                continue;
            }
            let Ok(args) = atom
                .args
                .iter()
                .map(|t| self.resolve(t, b))
                .collect::<Result<Vec<_>, _>>()
            else {
                continue;
            };
            if self.statics.contains(&(atom.predicate.clone(), args)) != positive {
                return true;
            }
        }
        false
    }

    fn ground_action(
        &mut self,
        action: &Action,
        functions: &FastMap<(String, Vec<u32>), i64>,
        costs: bool,
    ) -> Result<(), GroundError> {
        let mut b = HashMap::new();
        let domains: Vec<Vec<u32>> = action
            .parameters
            .iter()
            .map(|p| self.of_type(&p.type_name))
            .collect();
        self.ground_params(action, &domains, 0, &mut b, functions, costs)
    }

    fn ground_params(
        &mut self,
        action: &Action,
        domains: &[Vec<u32>],
        i: usize,
        b: &mut HashMap<String, u32>,
        functions: &FastMap<(String, Vec<u32>), i64>,
        costs: bool,
    ) -> Result<(), GroundError> {
        if self.prunes(action, b) {
            return Ok(());
        }
        if i < action.parameters.len() {
            for &o in &domains[i] {
                b.insert(action.parameters[i].name.clone(), o);
                self.ground_params(action, domains, i + 1, b, functions, costs)?;
            }
            b.remove(&action.parameters[i].name);
            return Ok(());
        }
        let pre = self.ground_condition(&action.precondition, b, true)?;
        let clauses = dnf(&pre)?;
        if clauses.is_empty() {
            return Ok(());
        }
        let mut eff = (Vec::new(), Vec::new(), Vec::new());
        self.ground_effect(&action.effect, b, &mut eff)?;
        let mut cost: i64 = 0;
        for c in &eff.2 {
            cost += match c {
                GroundCost::Number(n) => *n,
                GroundCost::Function(f, idx) => *functions
                    .get(&(f.clone(), idx.clone()))
                    .ok_or_else(|| self.missing_value(f, idx))?,
            };
        }
        let cost = if costs { cost as u64 } else { 1 };
        let args: Vec<u32> = action.parameters.iter().map(|p| b[&p.name]).collect();
        let (mut add, mut del) = (eff.0, eff.1);
        normalize_effects(&mut add, &mut del);
        let name: Arc<str> = Arc::from(action.name.as_str());
        for (pos, neg) in clauses {
            let pos: Vec<AtomId> = pos.into_iter().collect();
            let neg: Vec<AtomId> = neg.into_iter().collect();
            self.push_operator(Operator::new(
                name.clone(),
                &args,
                &pos,
                &neg,
                &add,
                &del,
                cost,
            ))?;
        }
        Ok(())
    }

    /// Adds a grounded operator, unless grounding has already made [`MAX_OPERATORS`].
    fn push_operator(&mut self, op: Operator) -> Result<(), GroundError> {
        if self.operators.len() >= MAX_OPERATORS {
            return Err(GroundError::TooLarge(format!(
                "more than {MAX_OPERATORS} operators"
            )));
        }
        self.operators.push(op);
        Ok(())
    }

    /// The error for a cost function `f` without a value for the objects `args`.
    fn missing_value(&self, f: &str, args: &[u32]) -> GroundError {
        let names: Vec<&str> = args
            .iter()
            .map(|&i| self.objects[i as usize].as_str())
            .collect();
        GroundError::Mismatch(format!(
            "no value for `({f} {})` in the problem's :init",
            names.join(" ")
        ))
    }

    /// The state where exactly the fluent atoms of `problem`'s `:init` hold.
    pub fn initial_state(&mut self, problem: &Problem) -> Result<State, GroundError> {
        let mut ids = Vec::new();
        for a in &problem.init {
            if self.fluent_predicates.contains(&a.predicate) {
                let args = self.const_args(&a.args, &a.predicate)?;
                ids.push(self.intern(&a.predicate, args));
            }
        }
        let mut s = vec![0u64; self.state_words()];
        for id in ids {
            set(&mut s, id);
        }
        Ok(s)
    }

    /// Compiles a goal formula (statics decided now) into normal form.
    pub fn goal(&mut self, goal: &Condition) -> Result<GoalSpec, GroundError> {
        let g = self.ground_condition(goal, &mut HashMap::new(), true)?;
        let clauses = dnf(&g)?;
        Ok(GoalSpec {
            clauses: clauses
                .into_iter()
                .map(|(p, n)| (p.into_iter().collect(), n.into_iter().collect()))
                .collect(),
        })
    }

    /// Widens a state to the current number of atoms (goals may intern new ones).
    pub fn fit(&self, s: &mut State) {
        s.resize(self.state_words(), 0);
    }

    /// Counter predicates that an admissible heuristic may leave out of its relaxation to
    /// merge operators, with the objects whose atoms of them it should keep (those the goal
    /// mentions). A predicate qualifies when the goal does not use it and its last
    /// parameter's type is a counter's: no other fluent predicate's parameters share it (nor a
    /// type above or below it), and a static predicate relates two of its values (a successor
    /// relation). Homes' container loads are one (`load ?c ?n` with `next ?n ?m`: every pick
    /// and place comes in one copy per load), and dropping it from the relaxation makes the
    /// copies one operator (a restaurant's `filled ?i ?x` is not: no static relates two
    /// contents, and there it would cost more than it saves). The relaxation only gets coarser, so
    /// hmax and LM-cut stay admissible; they are less informed wherever the value matters to
    /// a relaxed plan (a full container is why the goal's objects keep theirs).
    pub fn counter_predicates(&self, goal: &GoalSpec) -> (Vec<String>, Vec<u32>) {
        let d = &self.domain;
        let related = |a: &str, b: &str| d.is_subtype(a, b) || d.is_subtype(b, a);
        let in_goal: HashSet<&str> = goal
            .clauses
            .iter()
            .flat_map(|(p, n)| p.iter().chain(n))
            .map(|&a| self.atoms[a as usize].0.as_str())
            .collect();
        let fluent: Vec<&crate::pddl::PredicateDecl> = d
            .predicates
            .iter()
            .filter(|p| self.fluent_predicates.contains(&p.name))
            .collect();
        let predicates: Vec<String> = fluent
            .iter()
            .filter(|p| p.parameters.len() >= 2 && !in_goal.contains(p.name.as_str()))
            .filter(|p| {
                let value = &p.parameters[p.parameters.len() - 1].type_name;
                let successor = d.predicates.iter().any(|q| {
                    !self.fluent_predicates.contains(&q.name)
                        && q.parameters
                            .iter()
                            .filter(|t| related(&t.type_name, value))
                            .count()
                            >= 2
                });
                value != "object"
                    && successor
                    && fluent.iter().all(|q| {
                        q.parameters.iter().enumerate().all(|(k, t)| {
                            (q.name == p.name && k == p.parameters.len() - 1)
                                || !related(&t.type_name, value)
                        })
                    })
            })
            .map(|p| p.name.clone())
            .collect();
        (predicates, goal.objects(self))
    }

    /// The `(action arg ...)` text of an operator.
    pub fn operator_text(&self, op: &Operator) -> String {
        let mut s = format!("({}", op.action);
        for &a in op.args() {
            s.push(' ');
            s.push_str(&self.objects[a as usize]);
        }
        s.push(')');
        s
    }
}

/// An operator's adds and deletes sorted and without repeats; an atom both added and
/// deleted is only added (it ends true).
fn normalize_effects(add: &mut Vec<AtomId>, del: &mut Vec<AtomId>) {
    add.sort_unstable();
    add.dedup();
    del.sort_unstable();
    del.dedup();
    del.retain(|d| add.binary_search(d).is_err());
}

fn simplify(parts: Vec<Gf>, is_and: bool) -> Gf {
    let mut out = Vec::new();
    for p in parts {
        match (p, is_and) {
            (Gf::True, true) | (Gf::False, false) => {}
            (Gf::False, true) => return Gf::False,
            (Gf::True, false) => return Gf::True,
            (p, _) => out.push(p),
        }
    }
    match (out.len(), is_and) {
        (0, true) => Gf::True,
        (0, false) => Gf::False,
        (1, _) => out.pop().expect("one part"),
        (_, true) => Gf::And(out),
        (_, false) => Gf::Or(out),
    }
}
