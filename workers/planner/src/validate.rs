//! An independent plan validator: simulates a plan on the PDDL semantics of the parsed domain
//! and problem (not on the grounded task), checking types, preconditions, the goal and cost.
use crate::pddl::{Condition, CostExpr, Domain, Effect, Problem, Term, Typed};
use std::collections::{BTreeSet, HashMap};

/// One step of a plan: action name and object arguments.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Step {
    /// Action name.
    pub action: String,
    /// Arguments.
    pub args: Vec<String>,
    /// Line in the plan file (1-based; 0 when not from a file).
    pub line: usize,
}

/// Why a plan is not valid.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum PlanError {
    /// The plan text is malformed.
    #[error("line {line}: {message}")]
    Syntax {
        /// Line.
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// A step cannot be applied.
    #[error("step {step} (line {line}) {action}: {message}")]
    Step {
        /// 1-based step number.
        step: usize,
        /// Line in the plan file.
        line: usize,
        /// The step as text.
        action: String,
        /// What is wrong.
        message: String,
    },
    /// The plan runs but does not reach the goal.
    #[error("the goal does not hold after the last step")]
    GoalNotReached,
}

/// Reads a plan in Fast Downward's `sas_plan` format: one `(action arg ...)` a line,
/// `;` comments (the cost line included) and blank lines ignored.
pub fn parse_plan(text: &str) -> Result<Vec<Step>, PlanError> {
    let mut steps = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let line = raw.split(';').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        let inner = line
            .strip_prefix('(')
            .and_then(|l| l.strip_suffix(')'))
            .ok_or_else(|| PlanError::Syntax {
                line: i + 1,
                message: format!("expected `(action args...)`, found `{line}`"),
            })?;
        let mut words = inner.split_whitespace().map(|w| w.to_ascii_lowercase());
        let action = words.next().ok_or_else(|| PlanError::Syntax {
            line: i + 1,
            message: "empty step `()`".into(),
        })?;
        steps.push(Step {
            action,
            args: words.collect(),
            line: i + 1,
        });
    }
    Ok(steps)
}

type Fact = (String, Vec<String>);

struct World<'a> {
    domain: &'a Domain,
    types: HashMap<String, String>,
    objects: Vec<String>,
    functions: HashMap<(String, Vec<String>), i64>,
}

impl World<'_> {
    fn of_type(&self, t: &str) -> Vec<String> {
        self.objects
            .iter()
            .filter(|o| self.domain.is_subtype(&self.types[*o], t))
            .cloned()
            .collect()
    }

    fn term(&self, t: &Term, b: &HashMap<String, String>) -> String {
        match t {
            Term::Var(v) => b.get(v).cloned().unwrap_or_else(|| format!("?{v}")),
            Term::Const(c) => c.clone(),
        }
    }

    fn holds(&self, c: &Condition, s: &BTreeSet<Fact>, b: &mut HashMap<String, String>) -> bool {
        match c {
            Condition::And(cs) => cs.iter().all(|c| self.holds(c, s, b)),
            Condition::Or(cs) => cs.iter().any(|c| self.holds(c, s, b)),
            Condition::Not(c) => !self.holds(c, s, b),
            Condition::Imply(x, y) => !self.holds(x, s, b) || self.holds(y, s, b),
            Condition::Exists(vs, body) => self.quantify(vs, body, s, b, true),
            Condition::Forall(vs, body) => self.quantify(vs, body, s, b, false),
            Condition::Equals(x, y) => self.term(x, b) == self.term(y, b),
            Condition::Atom(a) => s.contains(&(
                a.predicate.clone(),
                a.args.iter().map(|t| self.term(t, b)).collect(),
            )),
        }
    }

    fn quantify(
        &self,
        vs: &[Typed],
        body: &Condition,
        s: &BTreeSet<Fact>,
        b: &mut HashMap<String, String>,
        exists: bool,
    ) -> bool {
        let Some((first, rest)) = vs.split_first() else {
            return self.holds(body, s, b);
        };
        let saved = b.get(&first.name).cloned();
        let mut result = !exists;
        for o in self.of_type(&first.type_name) {
            b.insert(first.name.clone(), o);
            if self.quantify(rest, body, s, b, exists) == exists {
                result = exists;
                break;
            }
        }
        match saved {
            Some(v) => b.insert(first.name.clone(), v),
            None => b.remove(&first.name),
        };
        result
    }

    fn effects(
        &self,
        e: &Effect,
        b: &mut HashMap<String, String>,
        adds: &mut Vec<Fact>,
        dels: &mut Vec<Fact>,
        cost: &mut Result<i64, String>,
    ) {
        match e {
            Effect::And(es) => es.iter().for_each(|e| self.effects(e, b, adds, dels, cost)),
            Effect::Add(a) => adds.push((
                a.predicate.clone(),
                a.args.iter().map(|t| self.term(t, b)).collect(),
            )),
            Effect::Delete(a) => dels.push((
                a.predicate.clone(),
                a.args.iter().map(|t| self.term(t, b)).collect(),
            )),
            Effect::Forall(vs, body) => {
                let Some((first, rest)) = vs.split_first() else {
                    return self.effects(body, b, adds, dels, cost);
                };
                let saved = b.get(&first.name).cloned();
                for o in self.of_type(&first.type_name) {
                    b.insert(first.name.clone(), o);
                    let inner = Effect::Forall(rest.to_vec(), body.clone());
                    self.effects(&inner, b, adds, dels, cost);
                }
                match saved {
                    Some(v) => b.insert(first.name.clone(), v),
                    None => b.remove(&first.name),
                };
            }
            Effect::IncreaseCost(c) => {
                let v = match c {
                    CostExpr::Number(n) => Ok(*n),
                    CostExpr::Function(f, args, _) => {
                        let args: Vec<String> = args.iter().map(|t| self.term(t, b)).collect();
                        self.functions
                            .get(&(f.clone(), args.clone()))
                            .copied()
                            .ok_or_else(|| format!("no value for ({f} {})", args.join(" ")))
                    }
                };
                *cost = match (cost.clone(), v) {
                    (Ok(a), Ok(b)) => Ok(a + b),
                    (Err(e), _) | (_, Err(e)) => Err(e),
                };
            }
        }
    }
}

/// Simulates `plan` from the problem's initial state; returns the plan's cost (total-cost
/// under the metric, else the number of steps) when every step applies and the goal holds.
pub fn validate(domain: &Domain, problem: &Problem, plan: &[Step]) -> Result<u64, PlanError> {
    let mut types = HashMap::new();
    let mut objects = Vec::new();
    for o in domain.constants.iter().chain(&problem.objects) {
        if types.insert(o.name.clone(), o.type_name.clone()).is_none() {
            objects.push(o.name.clone());
        }
    }
    let functions = problem
        .numeric_init
        .iter()
        .map(|(f, a, v)| ((f.clone(), a.clone()), *v))
        .collect();
    let world = World {
        domain,
        types,
        objects,
        functions,
    };
    let mut state: BTreeSet<Fact> = problem
        .init
        .iter()
        .map(|a| {
            (
                a.predicate.clone(),
                a.args
                    .iter()
                    .map(|t| world.term(t, &HashMap::new()))
                    .collect(),
            )
        })
        .collect();
    let mut total: u64 = 0;
    for (i, step) in plan.iter().enumerate() {
        let text = format!(
            "({}{})",
            step.action,
            step.args
                .iter()
                .map(|a| format!(" {a}"))
                .collect::<String>()
        );
        let fail = |message: String| PlanError::Step {
            step: i + 1,
            line: step.line,
            action: text.clone(),
            message,
        };
        let action = domain
            .actions
            .iter()
            .find(|a| a.name == step.action)
            .ok_or_else(|| fail("no such action".into()))?;
        if action.parameters.len() != step.args.len() {
            return Err(fail(format!(
                "takes {} arguments, given {}",
                action.parameters.len(),
                step.args.len()
            )));
        }
        let mut b = HashMap::new();
        for (p, a) in action.parameters.iter().zip(&step.args) {
            let Some(t) = world.types.get(a) else {
                return Err(fail(format!("unknown object `{a}`")));
            };
            if !domain.is_subtype(t, &p.type_name) {
                return Err(fail(format!("`{a}` is a {t}, not a {}", p.type_name)));
            }
            b.insert(p.name.clone(), a.clone());
        }
        if !world.holds(&action.precondition, &state, &mut b) {
            return Err(fail("precondition does not hold".into()));
        }
        let (mut adds, mut dels, mut cost) = (Vec::new(), Vec::new(), Ok(0));
        world.effects(&action.effect, &mut b, &mut adds, &mut dels, &mut cost);
        let cost = cost.map_err(fail)?;
        for d in dels {
            state.remove(&d);
        }
        state.extend(adds);
        total += if problem.minimize_total_cost {
            cost as u64
        } else {
            1
        };
    }
    if !world.holds(&problem.goal, &state, &mut HashMap::new()) {
        return Err(PlanError::GoalNotReached);
    }
    Ok(total)
}
