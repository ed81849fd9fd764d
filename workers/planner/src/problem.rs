//! The project's domains (`domains/*.pddl`, embedded in the binary and parsed at run time)
//! and PDDL problems generated from an environment, a state and a task.
use crate::pddl::{parse_domain, Domain, ParseError};
use foresight_schema::{
    Atom, Contents, Domain as WorldDomain, Environment, Goal, Location, ObjectLocation, State,
};
use std::collections::{BTreeMap, BTreeSet};
use std::fmt::Write;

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

/// A problem in PDDL text for `task_goal` from `state` of `env`.
pub fn problem_text(env: &Environment, state: &State, task_id: &str, task_goal: &Goal) -> String {
    let mut names = names_of(env);
    let loc = |n: &mut Names, l: Location| match l {
        Location::Start => n.name("start"),
        Location::Container(i) => n.name(&env.containers[i].id),
    };
    let mut s = String::new();
    let problem_name = names.clone().name(&format!("{}-{}", env.id, task_id));
    writeln!(s, "; {} / task {task_id}", env.id).unwrap();
    writeln!(s, "(define (problem {problem_name})").unwrap();
    writeln!(s, "  (:domain {})", env.domain.as_str()).unwrap();
    writeln!(s, "  (:objects").unwrap();
    writeln!(s, "    start - location").unwrap();
    for c in &env.containers {
        writeln!(s, "    {} - container", names.name(&c.id)).unwrap();
    }
    for o in &env.objects {
        writeln!(s, "    {} - item", names.name(&o.id)).unwrap();
    }
    if env.domain == WorldDomain::Home {
        let counts: Vec<String> = (0..=HOME_COUNTS).map(|k| format!("n{k}")).collect();
        writeln!(s, "    {} - count", counts.join(" ")).unwrap();
    }
    writeln!(s, "  )").unwrap();
    writeln!(s, "  (:init").unwrap();
    writeln!(s, "    (robot-at {})", loc(&mut names, state.robot)).unwrap();
    match state.holding {
        None => writeln!(s, "    (hand-free)").unwrap(),
        Some(o) => writeln!(s, "    (holding {})", names.name(&env.objects[o].id)).unwrap(),
    }
    for (o, os) in env.objects.iter().zip(&state.objects) {
        let on = names.name(&o.id);
        if let ObjectLocation::In(c) = os.location {
            writeln!(s, "    (at {on} {})", names.name(&env.containers[c].id)).unwrap();
        }
        for &c in &o.allowed_containers {
            writeln!(
                s,
                "    (allowed {on} {})",
                names.name(&env.containers[c].id)
            )
            .unwrap();
        }
        if env.domain == WorldDomain::Restaurant {
            if os.dirty {
                writeln!(s, "    (dirty {on})").unwrap();
            }
            match os.filled_with {
                Some(x) => writeln!(s, "    (filled {on} {})", x.as_str()).unwrap(),
                None => writeln!(s, "    (empty {on})").unwrap(),
            }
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
                    writeln!(s, "    ({p} {on})").unwrap();
                }
            }
        }
    }
    match env.domain {
        WorldDomain::Restaurant => {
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
                        writeln!(s, "    ({p} {cn})").unwrap();
                    }
                }
            }
        }
        WorldDomain::Home => {
            for k in 0..HOME_COUNTS {
                writeln!(s, "    (next n{k} n{})", k + 1).unwrap();
            }
            for (ci, c) in env.containers.iter().enumerate() {
                writeln!(
                    s,
                    "    (load {} n{})",
                    names.name(&c.id),
                    state.load_of(ci).min(HOME_COUNTS as usize)
                )
                .unwrap();
            }
        }
    }
    let locations: Vec<Location> = std::iter::once(Location::Start)
        .chain((0..env.containers.len()).map(Location::Container))
        .collect();
    for &a in &locations {
        for &b in &locations {
            if a != b {
                let (na, nb) = (loc(&mut names, a), loc(&mut names, b));
                writeln!(
                    s,
                    "    (= (distance {na} {nb}) {})",
                    env.move_costs.between(a, b)
                )
                .unwrap();
            }
        }
    }
    writeln!(s, "  )").unwrap();
    writeln!(s, "  (:goal {})", goal_text(env, &mut names, task_goal)).unwrap();
    writeln!(s, "  (:metric minimize (total-cost))").unwrap();
    writeln!(s, ")").unwrap();
    s
}

/// A goal formula in PDDL; quantifiers over a category become `and`/`or` over its objects.
pub fn goal_text(env: &Environment, names: &mut Names, goal: &Goal) -> String {
    let mut vars = BTreeMap::new();
    render_goal(env, names, goal, &mut vars)
}

fn render_goal(
    env: &Environment,
    names: &mut Names,
    goal: &Goal,
    vars: &mut BTreeMap<String, String>,
) -> String {
    let term = |names: &mut Names, t: &str| -> String {
        match vars.get(t) {
            Some(v) => v.clone(),
            None => names.name(t),
        }
    };
    match goal {
        Goal::Atom(a) => match a {
            Atom::At { object, container } => {
                format!("(at {} {})", term(names, object), term(names, container))
            }
            Atom::Holding { object } => format!("(holding {})", term(names, object)),
            Atom::HandFree => "(hand-free)".into(),
            Atom::Dirty { object } => format!("(dirty {})", term(names, object)),
            Atom::FilledWith { object, contents } => format!(
                "(filled {} {})",
                term(names, object),
                contents_name(*contents)
            ),
            Atom::RobotAt { location } => format!("(robot-at {})", term(names, location)),
        },
        Goal::Not(g) => format!("(not {})", render_goal(env, names, g, vars)),
        Goal::And(gs) | Goal::Or(gs) => {
            let op = if matches!(goal, Goal::And(_)) {
                "and"
            } else {
                "or"
            };
            let parts: Vec<String> = gs
                .iter()
                .map(|g| render_goal(env, names, g, vars))
                .collect();
            format!("({op} {})", parts.join(" "))
        }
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
                    let v = format!("?{}", var.trim_start_matches('?'));
                    vars.insert(var.clone(), v.clone());
                    let inner = render_goal(env, names, body, vars);
                    vars.remove(var);
                    format!(
                        "({} ({v} - item) {inner})",
                        if exists { "exists" } else { "forall" }
                    )
                }
                Some(cat) => {
                    let mut parts = Vec::new();
                    for o in env.objects.iter().filter(|o| &o.category == cat) {
                        vars.insert(var.clone(), names.name(&o.id));
                        parts.push(render_goal(env, names, body, vars));
                    }
                    vars.remove(var);
                    format!(
                        "({} {})",
                        if exists { "or" } else { "and" },
                        parts.join(" ")
                    )
                }
            }
        }
    }
}

fn contents_name(c: Contents) -> &'static str {
    c.as_str()
}
