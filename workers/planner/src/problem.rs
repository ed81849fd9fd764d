//! The project's domains (`domains/*.pddl`, embedded in the binary and parsed at run time)
//! and PDDL problems generated from an environment, a state and a task: as a [`Problem`]
//! syntax tree (what grounding reads, no text involved) and as text (for export and
//! cross-checks), both from the same facts.
use crate::pddl::{
    parse_domain, Atom as PAtom, Condition, Domain, ParseError, Pos, Problem, Term, Typed,
};
use foresight_schema::{
    Atom, Domain as WorldDomain, Environment, Goal, Location, ObjectLocation, State,
};
use std::collections::{BTreeMap, BTreeSet};

/// The home domain's text.
pub const HOME_DOMAIN: &str = include_str!("../domains/home.pddl");
/// The restaurant domain's text.
pub const RESTAURANT_DOMAIN: &str = include_str!("../domains/restaurant.pddl");
/// Receptacle capacity encoded in the home domain's count objects.
pub const HOME_COUNTS: u32 = 7;

/// The domain text of a world domain.
pub fn domain_text(domain: WorldDomain) -> &'static str {
    match domain {
        WorldDomain::Home => HOME_DOMAIN,
        WorldDomain::Restaurant => RESTAURANT_DOMAIN,
    }
}

/// The parsed domain of a world domain.
pub fn domain_of(domain: WorldDomain) -> Result<Domain, ParseError> {
    let file = match domain {
        WorldDomain::Home => "domains/home.pddl",
        WorldDomain::Restaurant => "domains/restaurant.pddl",
    };
    parse_domain(file, domain_text(domain))
}

/// Injective PDDL names for entity ids: lowercase, `[a-z0-9_-]`, starting with a letter.
#[derive(Debug, Clone, Default)]
pub struct Names {
    by_id: BTreeMap<String, String>,
    used: BTreeSet<String>,
}

impl Names {
    /// The PDDL name of `id`, assigning one on first use.
    pub fn name(&mut self, id: &str) -> String {
        if let Some(n) = self.by_id.get(id) {
            return n.clone();
        }
        let mut base: String = id
            .chars()
            .map(|c| {
                if c.is_ascii_alphanumeric() || c == '-' {
                    c.to_ascii_lowercase()
                } else {
                    '_'
                }
            })
            .collect();
        if !base.starts_with(|c: char| c.is_ascii_alphabetic()) {
            base.insert(0, 'x');
        }
        let mut name = base.clone();
        let mut k = 2;
        while self.used.contains(&name) {
            name = format!("{base}_{k}");
            k += 1;
        }
        self.used.insert(name.clone());
        self.by_id.insert(id.to_string(), name.clone());
        name
    }

    /// The entity id of a PDDL name.
    pub fn id_of(&self, name: &str) -> Option<&str> {
        self.by_id
            .iter()
            .find(|(_, n)| n.as_str() == name)
            .map(|(id, _)| id.as_str())
    }
}

/// Names every location, item and count of `env` in a fixed order, so that a problem's names
/// do not depend on the task.
pub fn names_of(env: &Environment) -> Names {
    let mut n = Names::default();
    n.name("start");
    for c in &env.containers {
        n.name(&c.id);
    }
    for o in &env.objects {
        n.name(&o.id);
    }
    n
}

/// A ground fact: predicate and object names.
pub type Fact = (String, Vec<String>);

fn fact(p: &str, args: &[&str]) -> Fact {
    (p.to_string(), args.iter().map(|a| a.to_string()).collect())
}

/// The facts of `env` that no action changes: placement rules, item and container properties,
/// the count successor relation.
pub fn static_facts(env: &Environment, names: &mut Names) -> Vec<Fact> {
    let mut out = Vec::new();
    for o in &env.objects {
        let on = names.name(&o.id);
        for &c in &o.allowed_containers {
            out.push(fact("allowed", &[&on, &names.name(&env.containers[c].id)]));
        }
        if env.domain == WorldDomain::Restaurant {
            let a = o.attributes;
            let flags = [
                ("washable", a.washable),
                ("fillable", a.fillable),
                ("jar", a.jar),
                ("servable", a.fillable && !a.jar),
                ("bowl", o.category == "bowl"),
                ("knife", o.category == "knife"),
                ("fruit", a.slicable),
                ("bread", o.category == "bread"),
                ("spread-item", a.spread),
                ("grinds", o.category == "coffeegrinds"),
            ];
            for (p, on_) in flags {
                if on_ {
                    out.push(fact(p, &[&on]));
                }
            }
        }
    }
    match env.domain {
        WorldDomain::Restaurant => {
            out.push(fact("liquid", &["water"]));
            out.push(fact("liquid", &["coffee"]));
            for c in &env.containers {
                let cn = names.name(&c.id);
                let a = c.attributes;
                for (p, on) in [
                    ("fountain", a.water_source),
                    ("coffee-machine", a.coffee_machine),
                    ("dishwasher", a.dishwasher),
                    ("prep-surface", a.prep_surface),
                ] {
                    if on {
                        out.push(fact(p, &[&cn]));
                    }
                }
            }
        }
        WorldDomain::Home => {
            for k in 0..HOME_COUNTS {
                out.push(fact("next", &[&format!("n{k}"), &format!("n{}", k + 1)]));
            }
        }
    }
    out
}

/// The facts of `state` that actions change: robot, hand, placements, dirt, contents, loads.
pub fn fluent_facts(env: &Environment, state: &State, names: &mut Names) -> Vec<Fact> {
    let mut out = Vec::new();
    let robot = match state.robot {
        Location::Start => names.name("start"),
        Location::Container(i) => names.name(&env.containers[i].id),
    };
    out.push(fact("robot-at", &[&robot]));
    match state.holding {
        None => out.push(fact("hand-free", &[])),
        Some(o) => out.push(fact("holding", &[&names.name(&env.objects[o].id)])),
    }
    for (o, os) in env.objects.iter().zip(&state.objects) {
        let on = names.name(&o.id);
        if let ObjectLocation::In(c) = os.location {
            out.push(fact("at", &[&on, &names.name(&env.containers[c].id)]));
        }
        if env.domain == WorldDomain::Restaurant {
            if os.dirty {
                out.push(fact("dirty", &[&on]));
            }
            match os.filled_with {
                Some(x) => out.push(fact("filled", &[&on, x.as_str()])),
                None => out.push(fact("empty", &[&on])),
            }
        }
    }
    if env.domain == WorldDomain::Home {
        for (ci, c) in env.containers.iter().enumerate() {
            let load = state.load_of(ci).min(HOME_COUNTS as usize);
            out.push(fact("load", &[&names.name(&c.id), &format!("n{load}")]));
        }
    }
    out
}

/// The problem of reaching `goal` from `state` (or, without a state, just the objects and
/// static facts of `env`: what grounding needs).
pub fn problem_ast(
    env: &Environment,
    state: Option<&State>,
    name: &str,
    goal: Option<&Goal>,
) -> Problem {
    let mut names = names_of(env);
    let mut objects = vec![Typed {
        name: "start".into(),
        type_name: "location".into(),
    }];
    for c in &env.containers {
        objects.push(Typed {
            name: names.name(&c.id),
            type_name: "container".into(),
        });
    }
    for o in &env.objects {
        objects.push(Typed {
            name: names.name(&o.id),
            type_name: "item".into(),
        });
    }
    if env.domain == WorldDomain::Home {
        for k in 0..=HOME_COUNTS {
            objects.push(Typed {
                name: format!("n{k}"),
                type_name: "count".into(),
            });
        }
    }
    let mut facts = static_facts(env, &mut names);
    if let Some(state) = state {
        facts.extend(fluent_facts(env, state, &mut names));
    }
    let init = facts
        .into_iter()
        .map(|(predicate, args)| PAtom {
            predicate,
            args: args.into_iter().map(Term::Const).collect(),
            pos: Pos::default(),
        })
        .collect();
    let locations: Vec<Location> = std::iter::once(Location::Start)
        .chain((0..env.containers.len()).map(Location::Container))
        .collect();
    let mut numeric_init = Vec::new();
    for &a in &locations {
        for &b in &locations {
            if a != b {
                let (na, nb) = (
                    names.name(env.location_id(a)),
                    names.name(env.location_id(b)),
                );
                numeric_init.push((
                    "distance".to_string(),
                    vec![na, nb],
                    env.move_costs.between(a, b) as i64,
                ));
            }
        }
    }
    Problem {
        name: names.clone().name(name),
        domain: env.domain.as_str().to_string(),
        objects,
        init,
        numeric_init,
        goal: goal.map_or(Condition::And(Vec::new()), |g| {
            goal_condition(env, &mut names, g)
        }),
        minimize_total_cost: true,
    }
}

/// A problem in PDDL text for `task_goal` from `state` of `env`.
pub fn problem_text(env: &Environment, state: &State, task_id: &str, task_goal: &Goal) -> String {
    let p = problem_ast(
        env,
        Some(state),
        &format!("{}-{}", env.id, task_id),
        Some(task_goal),
    );
    format!(
        "; {} / task {task_id}\n{}",
        env.id,
        crate::pddl::write::problem(&p)
    )
}

fn patom(predicate: &str, args: Vec<Term>) -> Condition {
    Condition::Atom(PAtom {
        predicate: predicate.into(),
        args,
        pos: Pos::default(),
    })
}

/// A task goal as a PDDL condition; quantifiers over a category become `and`/`or` over its
/// objects, quantifiers over every object stay quantifiers over `item`.
pub fn goal_condition(env: &Environment, names: &mut Names, goal: &Goal) -> Condition {
    let mut vars = BTreeMap::new();
    convert_goal(env, names, goal, &mut vars)
}

fn convert_goal(
    env: &Environment,
    names: &mut Names,
    goal: &Goal,
    vars: &mut BTreeMap<String, Term>,
) -> Condition {
    let term = |names: &mut Names, vars: &BTreeMap<String, Term>, t: &str| -> Term {
        vars.get(t)
            .cloned()
            .unwrap_or_else(|| Term::Const(names.name(t)))
    };
    match goal {
        Goal::Atom(a) => match a {
            Atom::At { object, container } => patom(
                "at",
                vec![term(names, vars, object), term(names, vars, container)],
            ),
            Atom::Holding { object } => patom("holding", vec![term(names, vars, object)]),
            Atom::HandFree => patom("hand-free", vec![]),
            Atom::Dirty { object } => patom("dirty", vec![term(names, vars, object)]),
            Atom::FilledWith { object, contents } => patom(
                "filled",
                vec![
                    term(names, vars, object),
                    Term::Const(contents.as_str().into()),
                ],
            ),
            Atom::RobotAt { location } => patom("robot-at", vec![term(names, vars, location)]),
        },
        Goal::Not(g) => Condition::Not(Box::new(convert_goal(env, names, g, vars))),
        Goal::And(gs) => Condition::And(
            gs.iter()
                .map(|g| convert_goal(env, names, g, vars))
                .collect(),
        ),
        Goal::Or(gs) => Condition::Or(
            gs.iter()
                .map(|g| convert_goal(env, names, g, vars))
                .collect(),
        ),
        Goal::Exists {
            var,
            category,
            body,
        }
        | Goal::Forall {
            var,
            category,
            body,
        } => {
            let exists = matches!(goal, Goal::Exists { .. });
            match category {
                None => {
                    let v = var.trim_start_matches('?').to_string();
                    vars.insert(var.clone(), Term::Var(v.clone()));
                    let inner = Box::new(convert_goal(env, names, body, vars));
                    vars.remove(var);
                    let typed = vec![Typed {
                        name: v,
                        type_name: "item".into(),
                    }];
                    if exists {
                        Condition::Exists(typed, inner)
                    } else {
                        Condition::Forall(typed, inner)
                    }
                }
                Some(cat) => {
                    let mut parts = Vec::new();
                    for o in env.objects.iter().filter(|o| &o.category == cat) {
                        vars.insert(var.clone(), Term::Const(names.name(&o.id)));
                        parts.push(convert_goal(env, names, body, vars));
                    }
                    vars.remove(var);
                    if exists {
                        Condition::Or(parts)
                    } else {
                        Condition::And(parts)
                    }
                }
            }
        }
    }
}
