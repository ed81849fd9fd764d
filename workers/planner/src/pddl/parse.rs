//! From s-expressions to [`Domain`] and [`Problem`], with located errors.
use super::ast::*;
use super::sexpr::{read, SExpr};
use super::{ParseError, Pos};

/// Requirements this planner understands.
pub const SUPPORTED_REQUIREMENTS: &[&str] = &[
    "strips",
    "typing",
    "negative-preconditions",
    "equality",
    "existential-preconditions",
    "universal-preconditions",
    "quantified-preconditions",
    "disjunctive-preconditions",
    "action-costs",
];

struct Ctx<'a> {
    file: &'a str,
}

impl Ctx<'_> {
    fn err<T>(&self, pos: Pos, message: impl Into<String>) -> Result<T, ParseError> {
        Err(ParseError {
            file: self.file.to_string(),
            pos,
            message: message.into(),
        })
    }

    fn list<'e, 't>(&self, e: &'e SExpr<'t>, what: &str) -> Result<&'e [SExpr<'t>], ParseError> {
        match e {
            SExpr::List(items, _) => Ok(items),
            SExpr::Atom(s, p) => {
                self.err(*p, format!("expected {what} in parentheses, found `{s}`"))
            }
        }
    }

    fn symbol<'e>(&self, e: &'e SExpr, what: &str) -> Result<&'e str, ParseError> {
        match e {
            SExpr::Atom(s, _) => Ok(s),
            SExpr::List(_, p) => self.err(*p, format!("expected {what}, found a list")),
        }
    }

    fn name(&self, e: &SExpr, what: &str) -> Result<String, ParseError> {
        let s = self.symbol(e, what)?;
        let ok = s.chars().next().is_some_and(|c| c.is_ascii_alphabetic())
            && s.chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_');
        if !ok {
            return self.err(e.pos(), format!("`{s}` is not a valid {what}"));
        }
        Ok(s.to_string())
    }

    /// `a b - t c - u d` (variables when `vars`).
    fn typed_list(&self, items: &[SExpr], vars: bool) -> Result<Vec<Typed>, ParseError> {
        let mut out = Vec::new();
        let mut pending: Vec<String> = Vec::new();
        let mut i = 0;
        while i < items.len() {
            let s = self.symbol(&items[i], if vars { "a variable" } else { "a name" })?;
            if s == "-" {
                let Some(t) = items.get(i + 1) else {
                    return self.err(items[i].pos(), "`-` must be followed by a type");
                };
                if let SExpr::List(l, p) = t {
                    let either = l.first().and_then(|x| x.as_atom()) == Some("either");
                    return self.err(
                        *p,
                        if either {
                            "`either` types are not supported"
                        } else {
                            "expected a type name"
                        },
                    );
                }
                let t = self.name(t, "type name")?;
                if pending.is_empty() {
                    return self.err(items[i].pos(), "`-` with no names before it");
                }
                out.extend(pending.drain(..).map(|name| Typed {
                    name,
                    type_name: t.clone(),
                }));
                i += 2;
                continue;
            }
            if vars {
                let Some(v) = s.strip_prefix('?') else {
                    return self.err(
                        items[i].pos(),
                        format!("expected a variable `?name`, found `{s}`"),
                    );
                };
                if v.is_empty() {
                    return self.err(items[i].pos(), "empty variable name");
                }
                pending.push(v.to_string());
            } else {
                pending.push(self.name(&items[i], "name")?);
            }
            i += 1;
        }
        out.extend(pending.into_iter().map(|name| Typed {
            name,
            type_name: "object".into(),
        }));
        Ok(out)
    }

    fn term(&self, e: &SExpr) -> Result<Term, ParseError> {
        let s = self.symbol(e, "a term")?;
        Ok(match s.strip_prefix('?') {
            Some(v) => Term::Var(v.to_string()),
            None => Term::Const(self.name(e, "object name")?),
        })
    }

    fn atom(&self, items: &[SExpr], pos: Pos) -> Result<Atom, ParseError> {
        let Some(head) = items.first() else {
            return self.err(pos, "empty formula `()`");
        };
        let predicate = self.name(head, "predicate name")?;
        let args = items[1..]
            .iter()
            .map(|a| self.term(a))
            .collect::<Result<_, _>>()?;
        Ok(Atom {
            predicate,
            args,
            pos,
        })
    }

    fn condition(&self, e: &SExpr) -> Result<Condition, ParseError> {
        let items = self.list(e, "a formula")?;
        let pos = e.pos();
        let head = items.first().and_then(|h| h.as_atom()).unwrap_or("");
        let args = items.get(1..).unwrap_or(&[]);
        let arity = |n: usize| -> Result<(), ParseError> {
            if args.len() == n {
                Ok(())
            } else {
                self.err(
                    pos,
                    format!("`{head}` takes {n} argument(s), found {}", args.len()),
                )
            }
        };
        Ok(match head {
            "and" => Condition::And(
                args.iter()
                    .map(|a| self.condition(a))
                    .collect::<Result<_, _>>()?,
            ),
            "or" => Condition::Or(
                args.iter()
                    .map(|a| self.condition(a))
                    .collect::<Result<_, _>>()?,
            ),
            "not" => {
                arity(1)?;
                Condition::Not(Box::new(self.condition(&args[0])?))
            }
            "imply" => {
                arity(2)?;
                Condition::Imply(
                    Box::new(self.condition(&args[0])?),
                    Box::new(self.condition(&args[1])?),
                )
            }
            "exists" | "forall" => {
                arity(2)?;
                let vars = self.typed_list(self.list(&args[0], "a variable list")?, true)?;
                let body = Box::new(self.condition(&args[1])?);
                if head == "exists" {
                    Condition::Exists(vars, body)
                } else {
                    Condition::Forall(vars, body)
                }
            }
            "=" => {
                arity(2)?;
                Condition::Equals(self.term(&args[0])?, self.term(&args[1])?)
            }
            "when" | "increase" | "decrease" | "assign" => {
                return self.err(pos, format!("`{head}` is not allowed in a condition"));
            }
            _ => Condition::Atom(self.atom(items, pos)?),
        })
    }

    fn effect(&self, e: &SExpr) -> Result<Effect, ParseError> {
        let items = self.list(e, "an effect")?;
        let pos = e.pos();
        let head = items.first().and_then(|h| h.as_atom()).unwrap_or("");
        let args = items.get(1..).unwrap_or(&[]);
        Ok(match head {
            "and" => Effect::And(
                args.iter()
                    .map(|a| self.effect(a))
                    .collect::<Result<_, _>>()?,
            ),
            "not" => {
                if args.len() != 1 {
                    return self.err(pos, "`not` takes 1 argument");
                }
                let inner = self.list(&args[0], "an atom")?;
                Effect::Delete(self.atom(inner, args[0].pos())?)
            }
            "forall" => {
                if args.len() != 2 {
                    return self.err(pos, "`forall` takes a variable list and an effect");
                }
                let vars = self.typed_list(self.list(&args[0], "a variable list")?, true)?;
                Effect::Forall(vars, Box::new(self.effect(&args[1])?))
            }
            "when" => return self.err(pos, "conditional effects (`when`) are not supported"),
            "increase" => {
                if args.len() != 2 {
                    return self.err(pos, "`increase` takes 2 arguments");
                }
                let target = self.list(&args[0], "(total-cost)")?;
                if target.len() != 1 || target[0].as_atom() != Some("total-cost") {
                    return self.err(args[0].pos(), "only (total-cost) may be increased");
                }
                let expr = match &args[1] {
                    SExpr::Atom(s, p) => match s.parse::<i64>() {
                        Ok(n) if n >= 0 => CostExpr::Number(n),
                        _ => {
                            return self
                                .err(*p, format!("cost `{s}` is not a non-negative integer"))
                        }
                    },
                    SExpr::List(l, p) => {
                        let Some(f) = l.first() else {
                            return self.err(*p, "empty cost expression");
                        };
                        let name = self.name(f, "function name")?;
                        let terms = l[1..]
                            .iter()
                            .map(|t| self.term(t))
                            .collect::<Result<_, _>>()?;
                        CostExpr::Function(name, terms, *p)
                    }
                };
                Effect::IncreaseCost(expr)
            }
            "decrease" | "assign" | "scale-up" | "scale-down" => {
                return self.err(pos, format!("numeric effect `{head}` is not supported"))
            }
            _ => Effect::Add(self.atom(items, pos)?),
        })
    }

    fn header(&self, items: &[SExpr], pos: Pos, kind: &str) -> Result<String, ParseError> {
        if items.first().and_then(|h| h.as_atom()) != Some("define") {
            return self.err(pos, "expected `(define ...)`");
        }
        let head = items.get(1).ok_or_else(|| ParseError {
            file: self.file.into(),
            pos,
            message: format!("expected `({kind} NAME)`"),
        })?;
        let h = self.list(head, &format!("({kind} NAME)"))?;
        if h.len() != 2 || h[0].as_atom() != Some(kind) {
            return self.err(head.pos(), format!("expected `({kind} NAME)`"));
        }
        self.name(&h[1], &format!("{kind} name"))
    }
}

/// Parses a domain file's text (`file` names it in errors).
pub fn parse_domain(file: &str, text: &str) -> Result<Domain, ParseError> {
    let cx = Ctx { file };
    let root = read(file, text)?;
    let items = cx.list(&root, "a definition")?;
    let name = cx.header(items, root.pos(), "domain")?;
    let mut d = Domain {
        name,
        requirements: Vec::new(),
        types: Vec::new(),
        constants: Vec::new(),
        predicates: Vec::new(),
        functions: Vec::new(),
        actions: Vec::new(),
    };
    for section in &items[2..] {
        let s = cx.list(section, "a domain section")?;
        let key = s.first().and_then(|k| k.as_atom()).unwrap_or("");
        let rest = &s[1.min(s.len())..];
        match key {
            ":requirements" => {
                for r in rest {
                    let req = cx.symbol(r, "a requirement")?;
                    let Some(name) = req.strip_prefix(':') else {
                        return cx.err(r.pos(), format!("requirement `{req}` must start with ':'"));
                    };
                    if !SUPPORTED_REQUIREMENTS.contains(&name) {
                        return cx.err(r.pos(), format!("requirement `{req}` is not supported"));
                    }
                    d.requirements.push(name.to_string());
                }
            }
            ":types" => {
                for t in cx.typed_list(rest, false)? {
                    d.types.push((t.name, t.type_name));
                }
            }
            ":constants" => d.constants.extend(cx.typed_list(rest, false)?),
            ":predicates" => {
                for p in rest {
                    let l = cx.list(p, "a predicate declaration")?;
                    let Some(n) = l.first() else {
                        return cx.err(p.pos(), "empty predicate declaration");
                    };
                    d.predicates.push(PredicateDecl {
                        name: cx.name(n, "predicate name")?,
                        parameters: cx.typed_list(&l[1..], true)?,
                    });
                }
            }
            ":functions" => {
                let mut i = 0;
                while i < rest.len() {
                    if rest[i].as_atom() == Some("-") {
                        i += 2; // `- number`
                        continue;
                    }
                    let l = cx.list(&rest[i], "a function declaration")?;
                    let Some(n) = l.first() else {
                        return cx.err(rest[i].pos(), "empty function declaration");
                    };
                    let name = cx.name(n, "function name")?;
                    if name != "total-cost" {
                        d.functions.push(PredicateDecl {
                            name,
                            parameters: cx.typed_list(&l[1..], true)?,
                        });
                    }
                    i += 1;
                }
            }
            ":action" => d.actions.push(parse_action(&cx, s, section.pos())?),
            ":derived" => return cx.err(section.pos(), "derived predicates are not supported"),
            _ => return cx.err(section.pos(), format!("unknown domain section `{key}`")),
        }
    }
    check_domain(&cx, &d)?;
    Ok(d)
}

fn parse_action(cx: &Ctx, s: &[SExpr], pos: Pos) -> Result<Action, ParseError> {
    let Some(n) = s.get(1) else {
        return cx.err(pos, "action without a name");
    };
    let name = cx.name(n, "action name")?;
    let mut a = Action {
        name,
        parameters: Vec::new(),
        precondition: Condition::And(Vec::new()),
        effect: Effect::And(Vec::new()),
        pos,
    };
    let mut i = 2;
    while i < s.len() {
        let key = cx.symbol(&s[i], "an action keyword")?;
        let Some(value) = s.get(i + 1) else {
            return cx.err(s[i].pos(), format!("`{key}` has no value"));
        };
        match key {
            ":parameters" => {
                a.parameters = cx.typed_list(cx.list(value, "a parameter list")?, true)?
            }
            ":precondition" => {
                a.precondition = if value.as_list().is_some_and(|l| l.is_empty()) {
                    Condition::And(Vec::new())
                } else {
                    cx.condition(value)?
                }
            }
            ":effect" => a.effect = cx.effect(value)?,
            _ => return cx.err(s[i].pos(), format!("unknown action keyword `{key}`")),
        }
        i += 2;
    }
    Ok(a)
}

/// Checks every atom names a declared predicate with the right arity and every variable is bound.
fn check_domain(cx: &Ctx, d: &Domain) -> Result<(), ParseError> {
    let arity = |p: &str| {
        d.predicates
            .iter()
            .find(|x| x.name == p)
            .map(|x| x.parameters.len())
    };
    fn atoms_c<'a>(
        c: &'a Condition,
        bound: &mut Vec<String>,
        out: &mut Vec<(&'a Atom, Vec<String>)>,
    ) {
        match c {
            Condition::And(cs) | Condition::Or(cs) => {
                cs.iter().for_each(|c| atoms_c(c, bound, out))
            }
            Condition::Not(c) => atoms_c(c, bound, out),
            Condition::Imply(a, b) => {
                atoms_c(a, bound, out);
                atoms_c(b, bound, out);
            }
            Condition::Exists(vs, b) | Condition::Forall(vs, b) => {
                let n = bound.len();
                bound.extend(vs.iter().map(|v| v.name.clone()));
                atoms_c(b, bound, out);
                bound.truncate(n);
            }
            Condition::Atom(a) => out.push((a, bound.clone())),
            Condition::Equals(..) => {}
        }
    }
    fn atoms_e<'a>(e: &'a Effect, bound: &mut Vec<String>, out: &mut Vec<(&'a Atom, Vec<String>)>) {
        match e {
            Effect::And(es) => es.iter().for_each(|e| atoms_e(e, bound, out)),
            Effect::Add(a) | Effect::Delete(a) => out.push((a, bound.clone())),
            Effect::Forall(vs, b) => {
                let n = bound.len();
                bound.extend(vs.iter().map(|v| v.name.clone()));
                atoms_e(b, bound, out);
                bound.truncate(n);
            }
            Effect::IncreaseCost(_) => {}
        }
    }
    for a in &d.actions {
        let mut bound: Vec<String> = a.parameters.iter().map(|p| p.name.clone()).collect();
        let mut atoms = Vec::new();
        atoms_c(&a.precondition, &mut bound, &mut atoms);
        atoms_e(&a.effect, &mut bound, &mut atoms);
        for (atom, vars) in atoms {
            match arity(&atom.predicate) {
                None => {
                    return cx.err(
                        atom.pos,
                        format!(
                            "undeclared predicate `{}` in action `{}`",
                            atom.predicate, a.name
                        ),
                    )
                }
                Some(n) if n != atom.args.len() => {
                    return cx.err(
                        atom.pos,
                        format!(
                            "`{}` takes {n} argument(s), given {}",
                            atom.predicate,
                            atom.args.len()
                        ),
                    )
                }
                _ => {}
            }
            for t in &atom.args {
                match t {
                    Term::Var(v) if !vars.contains(v) => {
                        return cx.err(
                            atom.pos,
                            format!("variable `?{v}` is not a parameter of `{}`", a.name),
                        )
                    }
                    Term::Const(c) if !d.constants.iter().any(|k| &k.name == c) => {
                        return cx.err(atom.pos, format!("`{c}` is not a declared constant"))
                    }
                    _ => {}
                }
            }
        }
    }
    Ok(())
}

/// Parses a problem file's text (`file` names it in errors).
pub fn parse_problem(file: &str, text: &str) -> Result<Problem, ParseError> {
    let cx = Ctx { file };
    let root = read(file, text)?;
    let items = cx.list(&root, "a definition")?;
    let name = cx.header(items, root.pos(), "problem")?;
    let mut p = Problem {
        name,
        domain: String::new(),
        objects: Vec::new(),
        init: Vec::new(),
        numeric_init: Vec::new(),
        goal: Condition::And(Vec::new()),
        minimize_total_cost: false,
    };
    let mut have_goal = false;
    for section in &items[2..] {
        let s = cx.list(section, "a problem section")?;
        let key = s.first().and_then(|k| k.as_atom()).unwrap_or("");
        let rest = &s[1.min(s.len())..];
        match key {
            ":domain" => {
                let Some(n) = rest.first() else {
                    return cx.err(section.pos(), "`:domain` needs a name");
                };
                p.domain = cx.name(n, "domain name")?;
            }
            ":requirements" => {}
            ":objects" => p.objects.extend(cx.typed_list(rest, false)?),
            ":init" => {
                for f in rest {
                    let l = cx.list(f, "an initial fact")?;
                    if l.first().and_then(|h| h.as_atom()) == Some("=") {
                        if l.len() != 3 {
                            return cx.err(f.pos(), "`(= (f ...) value)` takes 2 arguments");
                        }
                        let fl = cx.list(&l[1], "a function term")?;
                        let Some(fname) = fl.first() else {
                            return cx.err(l[1].pos(), "empty function term");
                        };
                        let fname = cx.name(fname, "function name")?;
                        let args = fl[1..]
                            .iter()
                            .map(|a| cx.name(a, "object name"))
                            .collect::<Result<Vec<_>, _>>()?;
                        let v = cx.symbol(&l[2], "a number")?;
                        let Ok(value) = v.parse::<f64>() else {
                            return cx.err(l[2].pos(), format!("`{v}` is not a number"));
                        };
                        if value < 0.0 || value.fract() != 0.0 {
                            return cx.err(
                                l[2].pos(),
                                format!("`{v}`: action costs must be non-negative integers"),
                            );
                        }
                        p.numeric_init.push((fname, args, value as i64));
                    } else if l.first().and_then(|h| h.as_atom()) == Some("not") {
                        // Closed-world: negative initial facts are redundant.
                    } else {
                        let a = cx.atom(l, f.pos())?;
                        if a.args.iter().any(|t| matches!(t, Term::Var(_))) {
                            return cx.err(f.pos(), "initial facts must be ground");
                        }
                        p.init.push(a);
                    }
                }
            }
            ":goal" => {
                let Some(g) = rest.first() else {
                    return cx.err(section.pos(), "`:goal` needs a formula");
                };
                p.goal = cx.condition(g)?;
                have_goal = true;
            }
            ":metric" => {
                let ok = rest.len() == 2
                    && rest[0].as_atom() == Some("minimize")
                    && rest[1]
                        .as_list()
                        .is_some_and(|l| l.len() == 1 && l[0].as_atom() == Some("total-cost"));
                if !ok {
                    return cx.err(
                        section.pos(),
                        "only `(:metric minimize (total-cost))` is supported",
                    );
                }
                p.minimize_total_cost = true;
            }
            _ => return cx.err(section.pos(), format!("unknown problem section `{key}`")),
        }
    }
    if p.domain.is_empty() {
        return cx.err(root.pos(), "the problem names no `(:domain ...)`");
    }
    if !have_goal {
        return cx.err(root.pos(), "the problem has no `(:goal ...)`");
    }
    Ok(p)
}

#[cfg(test)]
mod tests {
    use super::*;

    const DOMAIN: &str = "(define (domain t) (:requirements :strips :typing :action-costs)
      (:types loc item - object)
      (:predicates (at ?i - item ?l - loc) (robot ?l - loc))
      (:functions (d ?a ?b - loc) - number (total-cost) - number)
      (:action go :parameters (?a ?b - loc)
        :precondition (and (robot ?a) (not (= ?a ?b)))
        :effect (and (not (robot ?a)) (robot ?b) (increase (total-cost) (d ?a ?b)))))";

    #[test]
    fn parses_a_small_domain() {
        let d = parse_domain("d.pddl", DOMAIN).unwrap();
        assert_eq!(d.name, "t");
        assert_eq!(
            d.types,
            vec![
                ("loc".into(), "object".into()),
                ("item".into(), "object".into())
            ]
        );
        assert_eq!(d.functions.len(), 1);
        assert_eq!(d.actions[0].parameters.len(), 2);
        assert!(matches!(d.actions[0].effect, Effect::And(ref v) if v.len() == 3));
    }

    #[test]
    fn errors_carry_file_line_column() {
        let bad = DOMAIN.replace("(robot ?b)", "(robto ?b)");
        let e = parse_domain("d.pddl", &bad).unwrap_err();
        assert!(e.message.contains("undeclared predicate `robto`"), "{e}");
        assert_eq!(e.pos.line, 7);
        let e = parse_domain("d.pddl", "(define (domain x) (:requirements :fluents))").unwrap_err();
        assert_eq!((e.pos.line, e.pos.col), (1, 35));
        let e = parse_domain(
            "d.pddl",
            &DOMAIN.replace("(robot ?a) (not", "(robot ?z) (not"),
        )
        .unwrap_err();
        assert!(e.message.contains("`?z`"), "{e}");
    }

    #[test]
    fn parses_problem_with_costs_and_quantified_goal() {
        let p = parse_problem(
            "p.pddl",
            "(define (problem p) (:domain t) (:objects a b - loc x - item)
              (:init (robot a) (at x a) (= (d a b) 7) (= (d b a) 7))
              (:goal (and (robot b) (forall (?i - item) (not (at ?i b)))))
              (:metric minimize (total-cost)))",
        )
        .unwrap();
        assert_eq!(p.objects.len(), 3);
        assert_eq!(
            p.numeric_init[0],
            ("d".into(), vec!["a".into(), "b".into()], 7)
        );
        assert!(p.minimize_total_cost);
        assert!(matches!(p.goal, Condition::And(ref v) if matches!(v[1], Condition::Forall(..))));
    }
}
