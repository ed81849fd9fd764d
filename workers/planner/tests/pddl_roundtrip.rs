//! The PDDL front end: written text parses back to the same thing (the writer's output is a
//! fixpoint), for the project's domains, generated problems and a hand-written domain using
//! every construct of the subset; malformed files fail with file, line and column.
use foresight_planner::pddl::{parse_domain, parse_problem, write};
use foresight_planner::problem::{domain_text, problem_text};
use foresight_world::home::{self, HomeSettings};
use foresight_world::restaurant::{self, LayoutSource, RestaurantSettings};
use foresight_world::states;

const EVERYTHING: &str = "; every construct of the subset
(define (domain Everything)
  (:requirements :strips :typing :negative-preconditions :equality
                 :existential-preconditions :universal-preconditions :action-costs)
  (:types a b - thing thing other)
  (:constants k - a)
  (:predicates (p ?x - thing) (q ?x ?y - thing) (r))
  (:functions (w ?x ?y - thing) - number (total-cost) - number)
  (:action act
    :parameters (?x - a ?y - b)
    :precondition (and (p ?x) (not (q ?x ?y)) (not (= ?x ?y))
                       (or (r) (exists (?z - thing) (q ?z ?x)))
                       (forall (?z - b) (imply (p ?z) (q ?x ?z))))
    :effect (and (q ?x ?y) (not (p ?x)) (forall (?z - b) (not (q ?z ?x)))
                 (increase (total-cost) (w ?x ?y))))
  (:action noop :parameters () :precondition () :effect (and (r) (increase (total-cost) 3))))";

#[test]
fn writer_output_is_a_fixpoint_for_domains() {
    for (name, text) in [
        (
            "restaurant",
            domain_text(foresight_schema::Domain::Restaurant),
        ),
        ("home", domain_text(foresight_schema::Domain::Home)),
        ("everything", EVERYTHING),
    ] {
        let d1 = parse_domain(name, text).unwrap();
        let w1 = write::domain(&d1);
        let d2 = parse_domain(name, &w1).unwrap_or_else(|e| panic!("{e}\n{w1}"));
        assert_eq!(write::domain(&d2), w1, "{name}");
        assert_eq!(d1.actions.len(), d2.actions.len());
        assert_eq!(d1.predicates, d2.predicates);
        assert_eq!(d1.types, d2.types);
    }
}

#[test]
fn writer_output_is_a_fixpoint_for_generated_problems() {
    let envs = [
        restaurant::generate(1, RestaurantSettings::default(), LayoutSource::Procedural).unwrap(),
        home::generate(1, HomeSettings { rooms: Some(3) }).unwrap(),
    ];
    for env in &envs {
        let state = states::random_state(env, 3).unwrap();
        for t in env.tasks.tasks.iter().step_by(11) {
            let text = problem_text(env, &state, &t.task.id, &t.task.goal);
            let p1 = parse_problem("p", &text).unwrap();
            let w1 = write::problem(&p1);
            let p2 = parse_problem("p", &w1).unwrap();
            assert_eq!(write::problem(&p2), w1);
            assert_eq!(p1.numeric_init, p2.numeric_init);
            assert_eq!(p1.objects, p2.objects);
        }
    }
}

#[test]
fn malformed_files_are_located() {
    let cases: &[(&str, &str, (u32, u32), &str)] = &[
        ("(define (problem p) (:domain d) (:init (a)))", "problem", (1, 1), "no `(:goal"),
        ("(define (problem p) (:domain d)\n  (:goal (a))\n  (:metric maximize (total-cost)))", "problem", (3, 3), "only `(:metric minimize"),
        ("(define (problem p) (:domain d)\n  (:init (= (w a b) 1.5)) (:goal (a)))", "problem", (2, 21), "non-negative integers"),
        ("(define (problem p) (:domain d) (:objects x - ) (:goal (a)))", "problem", (1, 45), "followed by a type"),
        ("(define (domain d) (:predicates (p)) (:action a :parameters () :effect (when (p) (p))))", "domain", (1, 72), "conditional effects"),
        ("(define (domain d) (:predicates (p ?x)) (:action a :parameters (?y) :effect (p ?y ?y)))", "domain", (1, 77), "takes 1 argument"),
        ("(define (domain d) (:typo))", "domain", (1, 20), "unknown domain section"),
        ("(define (domain d))\n(extra)", "domain", (2, 1), "unexpected text"),
    ];
    for (text, kind, (line, col), needle) in cases {
        let e = if *kind == "domain" {
            parse_domain("x.pddl", text).unwrap_err()
        } else {
            parse_problem("x.pddl", text).unwrap_err()
        };
        assert!(e.message.contains(needle), "{text}: {e}");
        assert_eq!((e.pos.line, e.pos.col), (*line, *col), "{text}: {e}");
        assert!(e.to_string().starts_with(&format!("x.pddl:{line}:{col}: ")));
    }
}
