//! Grounding of simple action schemas, compiled once: a precondition that is a conjunction
//! of literals and equalities, an effect that is a conjunction of adds, deletes and cost
//! increases (both of the project's domains, and most STRIPS domains). Parameters are
//! indices, atoms are predicate ids with argument slots, statics and cost functions are
//! looked up by integer keys, and each static literal is checked once, as soon as its last
//! parameter is bound; a parameter that a positive static literal names last takes only the
//! values its static facts allow (a join, not a scan of its type). The general grounder
//! resolved names through string maps at every binding, most of its 150–230 ms on a
//! 31-location restaurant. Anything else (quantifiers,
//! disjunctions, unknown names, so also every error) goes to the general grounder.
//!
//! The result is exactly the general grounder's: the same operators in the same order, and
//! the same atoms interned in the same order (preconditions, then effects, skipped for a
//! contradictory precondition), so atom ids, states and tie-breaking are unchanged.
use super::{normalize_effects, AtomId, GroundError, GroundTask, Operator};
use crate::hash::{FastMap, FastSet};
use crate::pddl::{Action, Condition, CostExpr, Effect, Term};
use std::collections::HashMap;
use std::sync::Arc;

/// An argument: a parameter's index or an object.
#[derive(Debug, Clone, Copy)]
enum Arg {
    Param(usize),
    Object(u32),
}

/// A predicate (by id into [`Compiler::predicates`]) applied to arguments.
#[derive(Debug, Clone)]
struct SlotAtom {
    predicate: u32,
    args: Vec<Arg>,
}

/// A precondition conjunct.
#[derive(Debug, Clone)]
enum Literal {
    /// A static atom, required true or false.
    Static(SlotAtom, bool),
    /// A fluent atom, required true or false.
    Fluent(SlotAtom, bool),
    /// An equality, required to hold or not.
    Equals(Arg, Arg, bool),
}

/// A cost increase.
#[derive(Debug, Clone)]
enum Cost {
    Number(i64),
    Function(u32, Vec<Arg>),
}

/// A compiled action schema.
#[derive(Debug, Clone)]
struct Schema {
    literals: Vec<Literal>,
    /// Per number of bound parameters, the static literals and equalities whose last
    /// parameter is the one just bound (index 0: those without parameters).
    checks_at: Vec<Vec<usize>>,
    /// Per parameter, a positive static literal among those checked once it is bound that
    /// names it, and where: its values are then drawn from the static facts that match the
    /// parameters bound before it, not tried one by one (`next ?n ?m` of a home's load
    /// counters).
    generators: Vec<Option<(usize, usize)>>,
    /// Adds (true) and deletes (false), in the effect's order.
    effects: Vec<(SlotAtom, bool)>,
    costs: Vec<Cost>,
}

/// Ids of predicate and function names, and the integer-keyed statics and function values.
pub(super) struct Compiler {
    predicates: Vec<String>,
    predicate_ids: HashMap<String, u32>,
    functions: HashMap<String, u32>,
    function_names: Vec<String>,
    /// Each static fact as [predicate id, args...].
    statics: FastSet<Vec<u32>>,
    /// The values a static fact's argument takes given the others: [predicate id, position,
    /// the other args...] to a range of `static_values` (ascending, no repeats).
    static_ranges: FastMap<Vec<u32>, (u32, u32)>,
    static_values: Vec<u32>,
    /// Each function value as [function id, args...].
    values: FastMap<Vec<u32>, i64>,
    /// Fluent atoms interned so far, by [`packed`] key where the atom fits one, else as
    /// [predicate id, args...].
    interned: FastMap<u64, AtomId>,
    interned_wide: FastMap<Vec<u32>, AtomId>,
}

/// Bits per argument of a [`packed`] key.
const PACKED_BITS: u32 = 15;

/// An atom's key as one word: the key's length less one in the top bits, then the predicate id
/// and up to three arguments, 15 bits each (`None` for wider atoms). Interning looks up every
/// atom of every operator, and a word hashes and compares in a fraction of a vector's time.
/// (The length keeps keys of different lengths apart: with 16-bit fields and no length, a
/// ternary atom of predicate 3 had the key of a binary atom.)
fn packed(key: &[u32]) -> Option<u64> {
    let mut packer = Packer::new(key.len())?;
    for &k in key {
        packer.push(k);
    }
    packer.finish()
}

/// Builds a [`packed`] key one element at a time, so that grounding packs an atom straight
/// from its binding without first collecting it in a vector.
#[derive(Debug, Clone, Copy)]
struct Packer {
    word: u64,
    fits: bool,
}

impl Packer {
    /// A key of `len` elements, or `None` when that many do not fit a word.
    #[inline]
    fn new(len: usize) -> Option<Self> {
        (1..=4).contains(&len).then_some(Packer {
            word: len as u64 - 1,
            fits: true,
        })
    }

    #[inline]
    fn push(&mut self, k: u32) {
        self.fits &= k < 1 << PACKED_BITS;
        self.word = self.word << PACKED_BITS | k as u64;
    }

    /// The key, unless an element was too large.
    #[inline]
    fn finish(self) -> Option<u64> {
        self.fits.then_some(self.word)
    }
}

impl Compiler {
    /// Integer keys for `task`'s statics and the problem's function values.
    pub(super) fn new(task: &GroundTask, values: &FastMap<(String, Vec<u32>), i64>) -> Self {
        let mut c = Compiler {
            predicates: Vec::new(),
            predicate_ids: HashMap::new(),
            functions: HashMap::new(),
            function_names: Vec::new(),
            statics: FastSet::default(),
            static_ranges: FastMap::default(),
            static_values: Vec::new(),
            values: FastMap::default(),
            interned: FastMap::default(),
            interned_wide: FastMap::default(),
        };
        let mut by_others: FastMap<Vec<u32>, Vec<u32>> = FastMap::default();
        for (p, args) in &task.statics {
            let mut key = vec![c.predicate(p)];
            key.extend_from_slice(args);
            for position in 0..args.len() {
                let mut others = vec![key[0], position as u32];
                others.extend(
                    args.iter()
                        .enumerate()
                        .filter(|&(j, _)| j != position)
                        .map(|(_, &a)| a),
                );
                by_others.entry(others).or_default().push(args[position]);
            }
            c.statics.insert(key);
        }
        for (others, mut values) in by_others {
            values.sort_unstable();
            values.dedup();
            let start = c.static_values.len() as u32;
            c.static_values.extend(values);
            c.static_ranges
                .insert(others, (start, c.static_values.len() as u32));
        }
        for ((f, args), v) in values {
            let next = c.functions.len() as u32;
            let id = *c.functions.entry(f.clone()).or_insert_with(|| {
                c.function_names.push(f.clone());
                next
            });
            let mut key = vec![id];
            key.extend_from_slice(args);
            c.values.insert(key, *v);
        }
        for (a, (p, args)) in task.atoms.iter().enumerate() {
            let mut key = vec![c.predicate(p)];
            key.extend_from_slice(args);
            c.remember(key, a as AtomId);
        }
        c
    }

    fn remember(&mut self, key: Vec<u32>, id: AtomId) {
        match packed(&key) {
            Some(k) => self.interned.insert(k, id),
            None => self.interned_wide.insert(key, id),
        };
    }

    fn lookup(&self, key: &[u32]) -> Option<AtomId> {
        match packed(key) {
            Some(k) => self.interned.get(&k).copied(),
            None => self.interned_wide.get(key).copied(),
        }
    }

    fn predicate(&mut self, name: &str) -> u32 {
        if let Some(&id) = self.predicate_ids.get(name) {
            return id;
        }
        let id = self.predicates.len() as u32;
        self.predicates.push(name.to_string());
        self.predicate_ids.insert(name.to_string(), id);
        id
    }

    /// Compiles `action`, or `None` when it is not simple (module comment) or names
    /// something unknown (the general grounder then reports it).
    fn compile(&mut self, task: &GroundTask, action: &Action) -> Option<Schema> {
        let mut params: HashMap<&str, usize> = HashMap::new();
        for (i, p) in action.parameters.iter().enumerate() {
            if params.insert(p.name.as_str(), i).is_some() {
                return None;
            }
        }
        let arg = |t: &Term| -> Option<Arg> {
            match t {
                Term::Var(v) => params.get(v.as_str()).map(|&i| Arg::Param(i)),
                Term::Const(c) => task.object(c).map(Arg::Object),
            }
        };
        let mut conjuncts = Vec::new();
        flatten(&action.precondition, &mut conjuncts)?;
        let mut literals = Vec::new();
        for (c, positive) in conjuncts {
            literals.push(match c {
                Condition::Atom(a) => {
                    let args = a.args.iter().map(arg).collect::<Option<Vec<_>>>()?;
                    let atom = SlotAtom {
                        predicate: self.predicate(&a.predicate),
                        args,
                    };
                    if task.fluent_predicates.contains(&a.predicate) {
                        Literal::Fluent(atom, positive)
                    } else {
                        Literal::Static(atom, positive)
                    }
                }
                Condition::Equals(x, y) => Literal::Equals(arg(x)?, arg(y)?, positive),
                _ => return None,
            });
        }
        let last_param = |args: &[Arg]| {
            args.iter()
                .filter_map(|a| match a {
                    Arg::Param(i) => Some(*i + 1),
                    Arg::Object(_) => None,
                })
                .max()
                .unwrap_or(0)
        };
        let mut checks_at = vec![Vec::new(); action.parameters.len() + 1];
        for (i, l) in literals.iter().enumerate() {
            match l {
                Literal::Static(a, _) => checks_at[last_param(&a.args)].push(i),
                Literal::Equals(x, y, _) => checks_at[last_param(&[*x, *y])].push(i),
                Literal::Fluent(..) => {}
            }
        }
        let generators = (0..action.parameters.len())
            .map(|d| {
                // (Naming it once: the other arguments must all be bound before it.)
                checks_at[d + 1].iter().find_map(|&i| match &literals[i] {
                    Literal::Static(a, true) => {
                        let is_d = |x: &Arg| matches!(x, Arg::Param(p) if *p == d);
                        let once = a.args.iter().filter(|x| is_d(x)).count() == 1;
                        once.then(|| (i, a.args.iter().position(is_d).expect("named once")))
                    }
                    _ => None,
                })
            })
            .collect();
        let mut effects = Vec::new();
        let mut costs = Vec::new();
        let mut stack = vec![&action.effect];
        // Depth first, in order, as the general grounder walks it.
        let mut ordered = Vec::new();
        while let Some(e) = stack.pop() {
            match e {
                Effect::And(es) => stack.extend(es.iter().rev()),
                other => ordered.push(other),
            }
        }
        for e in ordered {
            match e {
                Effect::Add(a) | Effect::Delete(a) => {
                    let args = a.args.iter().map(arg).collect::<Option<Vec<_>>>()?;
                    let atom = SlotAtom {
                        predicate: self.predicate(&a.predicate),
                        args,
                    };
                    effects.push((atom, matches!(e, Effect::Add(_))));
                }
                Effect::IncreaseCost(CostExpr::Number(n)) => costs.push(Cost::Number(*n)),
                Effect::IncreaseCost(CostExpr::Function(f, args, _)) => {
                    let id = *self.functions.get(f)?;
                    let args = args.iter().map(arg).collect::<Option<Vec<_>>>()?;
                    costs.push(Cost::Function(id, args));
                }
                Effect::Forall(..) | Effect::And(_) => return None,
            }
        }
        Some(Schema {
            literals,
            checks_at,
            generators,
            effects,
            costs,
        })
    }
}

/// The literals of a conjunction (nested conjunctions flattened in order), or `None` when it
/// has anything else.
fn flatten<'a>(c: &'a Condition, out: &mut Vec<(&'a Condition, bool)>) -> Option<()> {
    match c {
        Condition::And(cs) => {
            for c in cs {
                flatten(c, out)?;
            }
        }
        Condition::Atom(_) | Condition::Equals(..) => out.push((c, true)),
        Condition::Not(inner) => match inner.as_ref() {
            Condition::Atom(_) | Condition::Equals(..) => out.push((inner, false)),
            _ => return None,
        },
        _ => return None,
    }
    Some(())
}

fn value(a: Arg, binding: &[u32]) -> u32 {
    match a {
        Arg::Param(i) => binding[i],
        Arg::Object(o) => o,
    }
}

/// Grounds `action` through a compiled schema; `Ok(false)` when it is not simple (nothing
/// was grounded; the caller uses the general grounder).
pub(super) fn ground_simple(
    task: &mut GroundTask,
    compiler: &mut Compiler,
    action: &Action,
    costs_count: bool,
) -> Result<bool, GroundError> {
    let Some(schema) = compiler.compile(task, action) else {
        return Ok(false);
    };
    let domains: Vec<Vec<u32>> = action
        .parameters
        .iter()
        .map(|p| task.of_type(&p.type_name))
        .collect();
    let objects = task.objects.len();
    let in_domain: Vec<Vec<bool>> = domains
        .iter()
        .map(|d| {
            let mut member = vec![false; objects];
            d.iter().for_each(|&o| member[o as usize] = true);
            member
        })
        .collect();
    let mut g = Grounding {
        schema: &schema,
        domains: &domains,
        in_domain: &in_domain,
        binding: vec![0; action.parameters.len()],
        key: Vec::new(),
        name: Arc::from(action.name.as_str()),
        costs_count,
        lists: Default::default(),
        last: vec![
            (u64::MAX, 0);
            count(&schema.literals, |l| matches!(l, Literal::Fluent(..)))
                + schema.effects.len()
        ],
    };
    if !g.passes(compiler, 0) {
        return Ok(true);
    }
    g.bind(task, compiler, 0)?;
    Ok(true)
}

struct Grounding<'a> {
    schema: &'a Schema,
    domains: &'a [Vec<u32>],
    /// Per parameter, whether each object is in its domain.
    in_domain: &'a [Vec<bool>],
    binding: Vec<u32>,
    key: Vec<u32>,
    /// The schema's name, shared by its operators.
    name: Arc<str>,
    costs_count: bool,
    /// Buffers for an operator's positive and negative preconditions, adds and deletes.
    lists: [Vec<AtomId>; 4],
    /// Per fluent atom of the schema (preconditions in order, then effects), the packed key
    /// and id it had in the previous operator: the innermost parameter changes fastest, so
    /// most atoms repeat from one operator to the next and skip the table (a third of
    /// grounding went to interning).
    last: Vec<(u64, AtomId)>,
}

fn count<T>(items: &[T], which: impl Fn(&T) -> bool) -> usize {
    items.iter().filter(|&x| which(x)).count()
}

impl Grounding<'_> {
    /// Sets `key` to [`head`, the bound values of `args`...].
    fn fill_key(&mut self, head: u32, args: &[Arg]) {
        self.key.clear();
        self.key.push(head);
        self.key
            .extend(args.iter().map(|&x| value(x, &self.binding)));
    }

    /// Whether the static literals and equalities that become decidable with `depth`
    /// parameters bound hold.
    fn passes(&mut self, compiler: &Compiler, depth: usize) -> bool {
        for &i in &self.schema.checks_at[depth] {
            let ok = match &self.schema.literals[i] {
                Literal::Static(a, positive) => {
                    self.fill_key(a.predicate, &a.args);
                    compiler.statics.contains(self.key.as_slice()) == *positive
                }
                Literal::Equals(x, y, positive) => {
                    (value(*x, &self.binding) == value(*y, &self.binding)) == *positive
                }
                Literal::Fluent(..) => true,
            };
            if !ok {
                return false;
            }
        }
        true
    }

    fn bind(
        &mut self,
        task: &mut GroundTask,
        compiler: &mut Compiler,
        depth: usize,
    ) -> Result<(), GroundError> {
        if depth == self.binding.len() {
            return self.emit(task, compiler);
        }
        if let Some((literal, position)) = self.schema.generators[depth] {
            // The values the static literal allows, ascending: the domain's order, so the
            // operators come out as from the loop below.
            let Literal::Static(a, _) = &self.schema.literals[literal] else {
                unreachable!("generators are static literals");
            };
            self.key.clear();
            self.key.extend([a.predicate, position as u32]);
            for (j, &x) in a.args.iter().enumerate() {
                if j != position {
                    self.key.push(value(x, &self.binding));
                }
            }
            let Some(&(start, end)) = compiler.static_ranges.get(self.key.as_slice()) else {
                return Ok(());
            };
            for k in start..end {
                let v = compiler.static_values[k as usize];
                if !self.in_domain[depth][v as usize] {
                    continue;
                }
                self.binding[depth] = v;
                if self.passes(compiler, depth + 1) {
                    self.bind(task, compiler, depth + 1)?;
                }
            }
            return Ok(());
        }
        for k in 0..self.domains[depth].len() {
            self.binding[depth] = self.domains[depth][k];
            if self.passes(compiler, depth + 1) {
                self.bind(task, compiler, depth + 1)?;
            }
        }
        Ok(())
    }

    /// The id of the schema's fluent atom number `slot`, `a`, under the current binding,
    /// interning it if it is new.
    fn intern(
        &mut self,
        task: &mut GroundTask,
        compiler: &mut Compiler,
        slot: usize,
        a: &SlotAtom,
    ) -> AtomId {
        let packed = Packer::new(a.args.len() + 1).and_then(|mut packer| {
            packer.push(a.predicate);
            for &x in &a.args {
                packer.push(value(x, &self.binding));
            }
            packer.finish()
        });
        if let Some(k) = packed {
            // (No packed key is u64::MAX, the slots' initial key: the top bit stays clear.)
            let (last_key, last_id) = self.last[slot];
            if last_key == k {
                return last_id;
            }
            if let Some(&id) = compiler.interned.get(&k) {
                self.last[slot] = (k, id);
                return id;
            }
        }
        self.fill_key(a.predicate, &a.args);
        if let Some(id) = compiler.lookup(&self.key) {
            return id;
        }
        let id = task.intern(
            &compiler.predicates[a.predicate as usize],
            self.key[1..].to_vec(),
        );
        compiler.remember(self.key.clone(), id);
        if let Some(k) = packed {
            self.last[slot] = (k, id);
        }
        id
    }

    /// Adds the operator of the complete binding.
    fn emit(&mut self, task: &mut GroundTask, compiler: &mut Compiler) -> Result<(), GroundError> {
        let schema = self.schema;
        // The lists are built in buffers kept across operators; the operator copies them
        // into its one allocation.
        let [mut pos, mut neg, mut add, mut del] = std::mem::take(&mut self.lists);
        pos.clear();
        neg.clear();
        add.clear();
        del.clear();
        let result = self.emit_into(
            task,
            compiler,
            schema,
            [&mut pos, &mut neg, &mut add, &mut del],
        );
        self.lists = [pos, neg, add, del];
        result
    }

    fn emit_into(
        &mut self,
        task: &mut GroundTask,
        compiler: &mut Compiler,
        schema: &Schema,
        [pos, neg, add, del]: [&mut Vec<AtomId>; 4],
    ) -> Result<(), GroundError> {
        let mut slot = 0;
        for l in &schema.literals {
            if let Literal::Fluent(a, positive) = l {
                let id = self.intern(task, compiler, slot, a);
                slot += 1;
                if *positive {
                    pos.push(id);
                } else {
                    neg.push(id);
                }
            }
        }
        pos.sort_unstable();
        pos.dedup();
        neg.sort_unstable();
        neg.dedup();
        if pos.iter().any(|p| neg.binary_search(p).is_ok()) {
            return Ok(()); // p and not p: no operator, and no effects interned
        }
        for (a, is_add) in &schema.effects {
            let id = self.intern(task, compiler, slot, a);
            slot += 1;
            if *is_add {
                add.push(id);
            } else {
                del.push(id);
            }
        }
        let mut cost: i64 = 0;
        for c in &schema.costs {
            cost += match c {
                Cost::Number(n) => *n,
                Cost::Function(f, args) => {
                    self.fill_key(*f, args);
                    match compiler.values.get(self.key.as_slice()) {
                        Some(v) => *v,
                        None => {
                            let name = &compiler.function_names[*f as usize];
                            return Err(task.missing_value(name, &self.key[1..]));
                        }
                    }
                }
            };
        }
        let cost = if self.costs_count { cost as u64 } else { 1 };
        normalize_effects(add, del);
        task.push_operator(Operator::new(
            self.name.clone(),
            &self.binding,
            pos,
            neg,
            add,
            del,
            cost,
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::super::GroundTask;
    use crate::pddl::{parse_domain, parse_problem};
    use crate::problem::{domain_text, problem_text};
    use foresight_world::home::{self, HomeSettings};
    use foresight_world::restaurant::{self, LayoutSource, RestaurantSettings};
    use foresight_world::states;

    /// Grounds `domain` and `problem` both ways and requires the same task.
    fn same_both_ways(domain: &str, problem: &str) {
        let d = parse_domain("d.pddl", domain).unwrap();
        let p = parse_problem("p.pddl", problem).unwrap();
        let fast = GroundTask::new_with(&d, &p, true);
        let general = GroundTask::new_with(&d, &p, false);
        match (fast, general) {
            (Ok(f), Ok(g)) => {
                assert_eq!(f.objects, g.objects);
                assert_eq!(f.atoms, g.atoms);
                assert_eq!(f.operators.len(), g.operators.len());
                assert!(f.operators == g.operators, "operators differ");
            }
            (Err(f), Err(g)) => assert_eq!(f.to_string(), g.to_string()),
            (f, g) => panic!("one failed: {:?} / {:?}", f.err(), g.err()),
        }
    }

    #[test]
    fn compiled_grounding_equals_the_general_one_on_the_project_domains() {
        let envs = [
            restaurant::generate(3, RestaurantSettings::default(), LayoutSource::Procedural),
            restaurant::generate(4, RestaurantSettings::large(), LayoutSource::Procedural),
            home::generate(3, HomeSettings { rooms: Some(4) }),
        ];
        for env in envs {
            let env = env.unwrap();
            let state = states::random_state(&env, 1).unwrap();
            let t = &env.tasks.tasks[0].task;
            let problem = problem_text(&env, &state, &t.id, &t.goal);
            same_both_ways(domain_text(env.domain), &problem);
        }
    }

    const DOMAIN: &str = "(define (domain d)
      (:requirements :strips :typing :negative-preconditions :equality
                     :existential-preconditions :action-costs)
      (:types block place - object)
      (:constants table - place)
      (:predicates (on ?b - block ?p - object) (clear ?x - object) (heavy ?b - block)
                   (near ?p ?q - place) (marked ?x - object))
      (:functions (weight ?b - block) (total-cost))
      (:action move
        :parameters (?b - block ?from ?to - object)
        :precondition (and (on ?b ?from) (clear ?b) (clear ?to) (not (= ?from ?to))
                           (not (= ?b ?to)) (not (heavy ?b)))
        :effect (and (not (on ?b ?from)) (on ?b ?to) (clear ?from) (not (clear ?to))
                     (increase (total-cost) (weight ?b))))
      (:action mark
        :parameters (?x - object ?p - place)
        :precondition (and (near table ?p) (not (marked ?x)) (marked ?x))
        :effect (marked ?x))
      (:action lift
        :parameters (?b - block)
        :precondition (and (heavy ?b) (exists (?p - place) (on ?b ?p)))
        :effect (and (clear ?b) (increase (total-cost) 3))))";

    #[test]
    fn compiled_grounding_equals_the_general_one_on_other_domains() {
        let problem = "(define (problem p) (:domain d)
          (:objects a b c - block p q - place)
          (:init (on a table) (on b a) (on c p) (clear b) (clear c) (clear q) (heavy c)
                 (near table p) (near p q)
                 (= (weight a) 2) (= (weight b) 3) (= (weight c) 5) (= (total-cost) 0))
          (:goal (on a b)) (:metric minimize (total-cost)))";
        same_both_ways(DOMAIN, problem);
        // A missing cost value: the same error either way.
        same_both_ways(DOMAIN, &problem.replace("(= (weight b) 3)", ""));
        // Without the metric every operator costs 1.
        same_both_ways(
            DOMAIN,
            &problem.replace("(:metric minimize (total-cost))", ""),
        );
    }

    #[test]
    fn packed_keys_differ_for_different_atoms() {
        use super::packed;
        let values = [0u32, 1, 2, 3, 4, 5, (1 << 15) - 1];
        let mut keys: Vec<Vec<u32>> = vec![Vec::new()];
        let mut seen = std::collections::HashMap::new();
        for _ in 0..4 {
            keys = keys
                .iter()
                .flat_map(|k| {
                    values.iter().map(move |&v| {
                        let mut k = k.clone();
                        k.push(v);
                        k
                    })
                })
                .collect();
            for k in &keys {
                let word = packed(k).expect("small values fit");
                assert_ne!(word, u64::MAX);
                if let Some(other) = seen.insert(word, k.clone()) {
                    panic!("{k:?} and {other:?} share the key {word:#x}");
                }
            }
        }
        assert_eq!(packed(&[1, 1 << 15]), None);
        assert_eq!(packed(&[1, 2, 3, 4, 5]), None);
    }

    #[test]
    fn compiled_grounding_equals_the_general_one_with_ternary_predicates() {
        // Predicate ids follow first mention (statics first), objects their declaration:
        // under 16-bit fields without the length, `(link o1 ?y ?z)` (predicate 3) had the
        // key of `(mark ?y ?z)` (predicate 1, the index of o1).
        let domain = "(define (domain t) (:requirements :strips :typing)
          (:types thing)
          (:predicates (free ?x - thing) (mark ?x ?y - thing) (seen ?x - thing)
                       (link ?x ?y ?z - thing))
          (:action tie :parameters (?x ?y ?z - thing)
            :precondition (and (free ?x) (mark ?y ?z) (seen ?z))
            :effect (link ?x ?y ?z))
          (:action note :parameters (?x ?y - thing)
            :precondition (and (free ?x) (seen ?y))
            :effect (and (mark ?x ?y) (seen ?x))))";
        let problem = "(define (problem p) (:domain t)
          (:objects o0 o1 o2 o3 - thing)
          (:init (free o0) (free o1) (free o2) (free o3) (mark o2 o3) (seen o3))
          (:goal (and (link o1 o2 o3) (mark o0 o1))))";
        same_both_ways(domain, problem);
    }

    /// A random STRIPS domain and problem from `seed`: predicates of arity 0–2 (the last
    /// two never in an effect, so static), actions whose preconditions mix static and fluent
    /// literals of both signs, equalities and constants, and costs from a function.
    fn random_pddl(seed: u64) -> (String, String) {
        let mut x = seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) | 1;
        let mut next = |n: u64| {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            x % n
        };
        let types = ["ta", "tb", "object"];
        let arity: Vec<u64> = (0..5).map(|_| next(3)).collect();
        let arg_types: Vec<Vec<&str>> = arity
            .iter()
            .map(|&a| (0..a).map(|_| types[next(3) as usize]).collect())
            .collect();
        let mut domain = String::from(
            "(define (domain r) (:requirements :strips :typing :negative-preconditions \
             :equality :action-costs) (:types ta tb - object) (:constants k - ta) (:predicates",
        );
        for (p, ts) in arg_types.iter().enumerate() {
            domain += &format!(" (p{p}");
            for (j, t) in ts.iter().enumerate() {
                domain += &format!(" ?x{j} - {t}");
            }
            domain += ")";
        }
        domain += ") (:functions (w ?a - ta) (total-cost))";
        for a in 0..1 + next(3) {
            let params: Vec<&str> = (0..next(4)).map(|_| types[next(3) as usize]).collect();
            let term = |next: &mut dyn FnMut(u64) -> u64| {
                if params.is_empty() || next(6) == 0 {
                    "k".to_string()
                } else {
                    format!("?v{}", next(params.len() as u64))
                }
            };
            let atom = |next: &mut dyn FnMut(u64) -> u64, p: usize| {
                let args: Vec<String> = (0..arity[p]).map(|_| term(next)).collect();
                format!("(p{p} {})", args.join(" "))
            };
            let mut pre = Vec::new();
            for _ in 0..next(5) {
                let lit = if next(5) == 0 {
                    format!("(= {} {})", term(&mut next), term(&mut next))
                } else {
                    let p = next(5) as usize;
                    atom(&mut next, p)
                };
                pre.push(if next(3) == 0 {
                    format!("(not {lit})")
                } else {
                    lit
                });
            }
            let mut eff = Vec::new();
            for _ in 0..1 + next(3) {
                let p = next(3) as usize;
                let lit = atom(&mut next, p);
                eff.push(if next(2) == 0 {
                    format!("(not {lit})")
                } else {
                    lit
                });
            }
            let cost_param = params.iter().position(|&t| t == "ta");
            eff.push(match cost_param {
                Some(i) if next(2) == 0 => format!("(increase (total-cost) (w ?v{i}))"),
                _ => format!("(increase (total-cost) {})", next(5)),
            });
            domain += &format!(" (:action a{a} :parameters (");
            for (i, t) in params.iter().enumerate() {
                domain += &format!(" ?v{i} - {t}");
            }
            domain += &format!(
                ") :precondition (and {}) :effect (and {}))",
                pre.join(" "),
                eff.join(" ")
            );
        }
        domain += ")";
        let (na, nb) = (1 + next(3), next(3));
        let mut objects: Vec<(String, &str)> = vec![("k".into(), "ta")];
        objects.extend((0..na).map(|i| (format!("a{i}"), "ta")));
        objects.extend((0..nb).map(|i| (format!("b{i}"), "tb")));
        let mut init = Vec::new();
        for (p, ts) in arg_types.iter().enumerate() {
            let fits = |t: &str, o: &(String, &str)| t == "object" || o.1 == t;
            let choices: Vec<Vec<&String>> = ts
                .iter()
                .map(|t| {
                    objects
                        .iter()
                        .filter(|o| fits(t, o))
                        .map(|o| &o.0)
                        .collect()
                })
                .collect();
            if choices.iter().any(|c| c.is_empty()) {
                continue;
            }
            for _ in 0..next(4) {
                let args: Vec<&str> = choices
                    .iter()
                    .map(|c| c[next(c.len() as u64) as usize].as_str())
                    .collect();
                init.push(format!("(p{p} {})", args.join(" ")));
            }
        }
        for (o, t) in &objects {
            // Sometimes a value is missing: both grounders must report it the same way.
            if *t == "ta" && next(8) != 0 {
                init.push(format!("(= (w {o}) {})", next(9)));
            }
        }
        let declared: Vec<String> = objects[1..]
            .iter()
            .map(|(o, t)| format!("{o} - {t}"))
            .collect();
        let problem = format!(
            "(define (problem q) (:domain r) (:objects {}) (:init {} (= (total-cost) 0)) \
             (:goal (and)) (:metric minimize (total-cost)))",
            declared.join(" "),
            init.join(" ")
        );
        (domain, problem)
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig { cases: 256, ..Default::default() })]
        #[test]
        fn compiled_grounding_equals_the_general_one_on_random_domains(seed in proptest::prelude::any::<u64>()) {
            let (domain, problem) = random_pddl(seed);
            same_both_ways(&domain, &problem);
        }
    }
}
