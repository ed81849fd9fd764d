//! Irrelevant-object pruning: it removes the objects no plan needs, keeps those a plan may
//! need (an item in hand, a brush the goal's painting uses), and never changes an optimal cost
//! or solvability (random problems, A* + LM-cut with and without pruning).
mod common;

use foresight_planner::ground::GroundTask;
use foresight_planner::heuristics::HeuristicKind;
use foresight_planner::pddl::{parse_domain, parse_problem};
use foresight_planner::prune::relevant_operators;
use foresight_planner::search::{search, Outcome, SearchConfig, SearchKind};
use foresight_planner::validate::{parse_plan, validate};
use proptest::prelude::*;

/// Carrying balls with one hand; painting a bare ball needs a dry brush at the studio and
/// wets it (`bare` / `painted` of a ball form an exactly-one group the painting moves within).
const DOMAIN: &str = "(define (domain paint)
  (:requirements :strips :typing :negative-preconditions :equality :action-costs)
  (:types place ball - object)
  (:predicates (robot ?p - place) (at ?b - ball ?p - place) (held ?b - ball) (free)
    (painted ?b - ball) (bare ?b - ball) (studio ?p - place) (brush ?b - ball) (wet ?b - ball))
  (:functions (d ?a ?b - place) - number (total-cost) - number)
  (:action go :parameters (?a ?b - place) :precondition (and (robot ?a) (not (= ?a ?b)))
    :effect (and (not (robot ?a)) (robot ?b) (increase (total-cost) (d ?a ?b))))
  (:action pick :parameters (?x - ball ?p - place) :precondition (and (robot ?p) (at ?x ?p) (free))
    :effect (and (held ?x) (not (at ?x ?p)) (not (free)) (increase (total-cost) 10)))
  (:action drop :parameters (?x - ball ?p - place) :precondition (and (robot ?p) (held ?x))
    :effect (and (at ?x ?p) (not (held ?x)) (free) (increase (total-cost) 10)))
  (:action paint :parameters (?x ?br - ball ?p - place)
    :precondition (and (robot ?p) (studio ?p) (held ?x) (brush ?br) (at ?br ?p)
                       (bare ?x) (not (wet ?br)))
    :effect (and (painted ?x) (not (bare ?x)) (wet ?br) (increase (total-cost) 5)))
  (:action dry :parameters (?br - ball ?p - place)
    :precondition (and (robot ?p) (at ?br ?p) (wet ?br))
    :effect (and (not (wet ?br)) (increase (total-cost) 3))))";

/// One random problem: places on a line (distance 7 per step, studio at p0), balls at
/// places or the first one in hand, brushes and wet brushes among them.
#[derive(Debug, Clone)]
struct Case {
    places: usize,
    balls: Vec<usize>,
    brushes: Vec<bool>,
    wet: Vec<bool>,
    holding_first: bool,
    goal: String,
}

fn problem(c: &Case) -> String {
    let mut init = String::from("(robot p0) (studio p0)");
    init.push_str(if c.holding_first {
        " (held b0)"
    } else {
        " (free)"
    });
    for (k, &p) in c.balls.iter().enumerate() {
        if !(k == 0 && c.holding_first) {
            init.push_str(&format!(" (at b{k} p{})", p % c.places));
        }
        init.push_str(&format!(" (bare b{k})"));
        if c.brushes[k] {
            init.push_str(&format!(" (brush b{k})"));
        }
        if c.wet[k] {
            init.push_str(&format!(" (wet b{k})"));
        }
    }
    for i in 0..c.places {
        for j in 0..c.places {
            init.push_str(&format!(" (= (d p{i} p{j}) {})", 7 * i.abs_diff(j)));
        }
    }
    let places: Vec<String> = (0..c.places).map(|i| format!("p{i}")).collect();
    let balls: Vec<String> = (0..c.balls.len()).map(|k| format!("b{k}")).collect();
    format!(
        "(define (problem t) (:domain paint) (:objects {} - place {} - ball) (:init {init}) (:goal {}) (:metric minimize (total-cost)))",
        places.join(" "),
        balls.join(" "),
        c.goal
    )
}

fn ground(ptext: &str) -> (GroundTask, Vec<u64>, foresight_planner::ground::GoalSpec) {
    common::grounded_in(DOMAIN, ptext)
}

/// Optimal cost (A* + LM-cut), the plan validated against the PDDL; `None` if unsolvable.
fn optimal(ptext: &str, prune: bool) -> Option<u64> {
    verdict(ptext, prune).expect("a verdict within the expansion limit")
}

/// [`optimal`], or `Err` when the search hit its expansion limit.
fn verdict(ptext: &str, prune: bool) -> Result<Option<u64>, String> {
    let (task, init, goal) = ground(ptext);
    let config = SearchConfig {
        kind: SearchKind::Astar,
        heuristic: HeuristicKind::Lmcut,
        prune_objects: prune,
        expansion_limit: Some(200_000),
        ..SearchConfig::default()
    };
    match search(&task, &init, &goal, &config).0 {
        Outcome::Solved { plan, cost } => {
            let text = foresight_planner::plan::sas_plan(&task, &plan, cost, false);
            let domain = parse_domain("d.pddl", DOMAIN).unwrap();
            let p = parse_problem("p.pddl", ptext).unwrap();
            assert_eq!(
                validate(&domain, &p, &parse_plan(&text).unwrap()).unwrap(),
                cost
            );
            Ok(Some(cost))
        }
        Outcome::Unsolvable => Ok(None),
        other => Err(format!("{other:?}")),
    }
}

fn removed_names(ptext: &str) -> Vec<String> {
    let (task, init, goal) = ground(ptext);
    let pruning = relevant_operators(&task, &init, &goal);
    let removed: Vec<String> = pruning
        .removed_objects
        .iter()
        .map(|&o| task.objects[o as usize].clone())
        .collect();
    // No kept operator mentions a removed object.
    for &k in &pruning.kept {
        assert!(task.operators[k as usize]
            .args()
            .iter()
            .all(|a| !pruning.removed_objects.contains(a)));
    }
    removed
}

fn case(goal: &str) -> Case {
    Case {
        places: 3,
        balls: vec![2, 1, 2, 0],
        brushes: vec![false, false, false, true],
        wet: vec![false, false, false, false],
        holding_first: false,
        goal: goal.to_string(),
    }
}

#[test]
fn balls_the_goal_never_touches_are_removed() {
    // b3 stays: as a brush it could paint b0 (moving b0 from bare to painted), which the
    // rule cannot prove useless; it is conservative, never wrong.
    let c = case("(and (at b0 p0) (free))");
    assert_eq!(removed_names(&problem(&c)), ["b1", "b2"]);
    assert_eq!(optimal(&problem(&c), true), optimal(&problem(&c), false));
}

#[test]
fn a_brush_the_painting_needs_and_a_ball_in_hand_stay() {
    // Painting b0 needs the brush b3: it stays; b1 and b2 go.
    let c = case("(and (painted b0) (free))");
    assert_eq!(removed_names(&problem(&c)), ["b1", "b2"]);
    // A ball already in hand must be put down before anything else: it stays.
    let held = Case {
        holding_first: true,
        ..case("(and (at b1 p0) (free))")
    };
    assert_eq!(removed_names(&problem(&held)), ["b2"]);
    assert_eq!(
        optimal(&problem(&held), true),
        optimal(&problem(&held), false)
    );
}

#[test]
fn quantified_goals_keep_only_the_objects_they_constrain() {
    // "Nothing at p2": b0 and b2 are there and must move; b1 is not (b3 is the brush).
    let c = case("(and (forall (?b - ball) (not (at ?b p2))) (free))");
    assert_eq!(removed_names(&problem(&c)), ["b1"]);
    assert_eq!(optimal(&problem(&c), true), optimal(&problem(&c), false));
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 96, ..ProptestConfig::default() })]
    /// Pruning never changes the optimal cost, nor whether a plan exists.
    #[test]
    fn pruning_keeps_optimal_costs(
        places in 2usize..4,
        layout in proptest::collection::vec((0usize..4, any::<bool>(), any::<bool>()), 1..4),
        holding_first in any::<bool>(),
        goal_kind in 0usize..4,
        target in 0usize..4,
    ) {
        let n = layout.len();
        let target_place = target % places;
        let goal = match goal_kind {
            0 => format!("(and (painted b0) (at b0 p{target_place}) (free))"),
            1 => format!("(and (at b{} p{target_place}) (free))", target % n),
            2 => format!("(and (forall (?b - ball) (not (at ?b p{target_place}))) (free))"),
            _ => format!("(or (painted b{}) (and (at b0 p{target_place}) (not (wet b{}))))", target % n, (target + 1) % n),
        };
        let c = Case {
            places,
            balls: layout.iter().map(|l| l.0).collect(),
            brushes: layout.iter().map(|l| l.1).collect(),
            wet: layout.iter().map(|l| l.2).collect(),
            holding_first,
            goal,
        };
        let text = problem(&c);
        // Exhausting a whole state space to prove "unsolvable" can take more expansions than
        // the limit without pruning; such cases say nothing either way.
        let (Ok(pruned), Ok(full)) = (verdict(&text, true), verdict(&text, false)) else {
            return Ok(());
        };
        prop_assert_eq!(pruned, full, "{}", text);
    }
}

/// On generated restaurants, from random states, every task the unpruned optimal search
/// solves within half a second gets the same optimal cost with pruning (given ample time: the
/// comparison is of costs, not speed). (Homes keep every item: a pick changes its container's
/// load, which the rule cannot prove harmless.)
#[test]
fn pruning_keeps_optimal_costs_on_generated_worlds() {
    use foresight_planner::world::EnvPlanner;
    use foresight_world::restaurant::{self, LayoutSource, RestaurantSettings};
    use foresight_world::states;
    let envs = [1, 2].map(|seed| {
        restaurant::generate(
            seed,
            RestaurantSettings::default(),
            LayoutSource::Procedural,
        )
        .unwrap()
    });
    let (mut compared, mut pruned_somewhere) = (0, false);
    for env in &envs {
        let mut planner = EnvPlanner::new(env).unwrap();
        for state_seed in [1, 2] {
            let state = states::random_state(env, state_seed).unwrap();
            for t in env.tasks.tasks.iter().step_by(3) {
                let config = |prune| SearchConfig {
                    time_limit: Some(std::time::Duration::from_millis(if prune {
                        30_000
                    } else {
                        500
                    })),
                    prune_objects: prune,
                    ..SearchConfig::default()
                };
                let (full, _) = planner
                    .solve(env, &state, &t.task.goal, &config(false))
                    .unwrap();
                let Outcome::Solved { cost, .. } = full else {
                    continue;
                };
                let (pruned, stats) = planner
                    .solve(env, &state, &t.task.goal, &config(true))
                    .unwrap();
                let Outcome::Solved {
                    cost: pruned_cost, ..
                } = pruned
                else {
                    panic!("{}: solved without pruning, {pruned:?} with", t.task.id)
                };
                assert_eq!(pruned_cost, cost, "{}", t.task.id);
                pruned_somewhere |= stats.pruned_operators > 0;
                compared += 1;
            }
        }
    }
    assert!(compared >= 40, "only {compared} tasks compared");
    assert!(pruned_somewhere);
}
