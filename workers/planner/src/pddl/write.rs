//! Writing domains, problems and formulas back as PDDL text (what the parser reads, so that
//! `parse(write(x))` is `x` up to source positions).
use super::ast::*;
use std::fmt::Write;

fn term(t: &Term) -> String {
    match t {
        Term::Var(v) => format!("?{v}"),
        Term::Const(c) => c.clone(),
    }
}

fn atom(a: &Atom) -> String {
    let mut s = format!("({}", a.predicate);
    for t in &a.args {
        s.push(' ');
        s.push_str(&term(t));
    }
    s.push(')');
    s
}

fn typed(list: &[Typed], vars: bool) -> String {
    let mut s = String::new();
    for (i, t) in list.iter().enumerate() {
        if i > 0 {
            s.push(' ');
        }
        let _ = write!(
            s,
            "{}{} - {}",
            if vars { "?" } else { "" },
            t.name,
            t.type_name
        );
    }
    s
}

/// A condition as PDDL text.
pub fn condition(c: &Condition) -> String {
    match c {
        Condition::And(cs) | Condition::Or(cs) => {
            let op = if matches!(c, Condition::And(_)) {
                "and"
            } else {
                "or"
            };
            let parts: Vec<String> = cs.iter().map(condition).collect();
            if parts.is_empty() {
                format!("({op})")
            } else {
                format!("({op} {})", parts.join(" "))
            }
        }
        Condition::Not(c) => format!("(not {})", condition(c)),
        Condition::Imply(a, b) => format!("(imply {} {})", condition(a), condition(b)),
        Condition::Exists(vs, b) => format!("(exists ({}) {})", typed(vs, true), condition(b)),
        Condition::Forall(vs, b) => format!("(forall ({}) {})", typed(vs, true), condition(b)),
        Condition::Atom(a) => atom(a),
        Condition::Equals(x, y) => format!("(= {} {})", term(x), term(y)),
    }
}

fn effect(e: &Effect) -> String {
    match e {
        Effect::And(es) => format!(
            "(and {})",
            es.iter().map(effect).collect::<Vec<_>>().join(" ")
        ),
        Effect::Add(a) => atom(a),
        Effect::Delete(a) => format!("(not {})", atom(a)),
        Effect::Forall(vs, b) => format!("(forall ({}) {})", typed(vs, true), effect(b)),
        Effect::IncreaseCost(CostExpr::Number(n)) => format!("(increase (total-cost) {n})"),
        Effect::IncreaseCost(CostExpr::Function(f, args, _)) => {
            format!(
                "(increase (total-cost) ({f}{}))",
                args.iter()
                    .map(|t| format!(" {}", term(t)))
                    .collect::<String>()
            )
        }
    }
}

/// A domain as PDDL text.
pub fn domain(d: &Domain) -> String {
    let mut s = format!("(define (domain {})\n", d.name);
    if !d.requirements.is_empty() {
        let reqs: Vec<String> = d.requirements.iter().map(|r| format!(":{r}")).collect();
        let _ = writeln!(s, "  (:requirements {})", reqs.join(" "));
    }
    if !d.types.is_empty() {
        let types: Vec<String> = d.types.iter().map(|(t, p)| format!("{t} - {p}")).collect();
        let _ = writeln!(s, "  (:types {})", types.join(" "));
    }
    if !d.constants.is_empty() {
        let _ = writeln!(s, "  (:constants {})", typed(&d.constants, false));
    }
    let preds: Vec<String> = d
        .predicates
        .iter()
        .map(|p| {
            if p.parameters.is_empty() {
                format!("({})", p.name)
            } else {
                format!("({} {})", p.name, typed(&p.parameters, true))
            }
        })
        .collect();
    let _ = writeln!(s, "  (:predicates {})", preds.join(" "));
    let mut funcs: Vec<String> = d
        .functions
        .iter()
        .map(|f| format!("({} {}) - number", f.name, typed(&f.parameters, true)))
        .collect();
    if d.requirements.iter().any(|r| r == "action-costs") {
        funcs.push("(total-cost) - number".into());
    }
    if !funcs.is_empty() {
        let _ = writeln!(s, "  (:functions {})", funcs.join(" "));
    }
    for a in &d.actions {
        let _ = writeln!(
            s,
            "  (:action {}\n    :parameters ({})\n    :precondition {}\n    :effect {})",
            a.name,
            typed(&a.parameters, true),
            condition(&a.precondition),
            effect(&a.effect)
        );
    }
    s.push_str(")\n");
    s
}

/// A problem as PDDL text, one initial fact a line.
pub fn problem(p: &Problem) -> String {
    let mut s = format!(
        "(define (problem {})\n  (:domain {})\n  (:objects\n",
        p.name, p.domain
    );
    for o in &p.objects {
        let _ = writeln!(s, "    {} - {}", o.name, o.type_name);
    }
    s.push_str("  )\n  (:init\n");
    for a in &p.init {
        let _ = writeln!(s, "    {}", atom(a));
    }
    for (f, args, v) in &p.numeric_init {
        let _ = writeln!(
            s,
            "    (= ({f}{}) {v})",
            args.iter().map(|a| format!(" {a}")).collect::<String>()
        );
    }
    let _ = writeln!(s, "  )\n  (:goal {})", condition(&p.goal));
    if p.minimize_total_cost {
        s.push_str("  (:metric minimize (total-cost))\n");
    }
    s.push_str(")\n");
    s
}
