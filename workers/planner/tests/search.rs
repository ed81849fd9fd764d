//! Search and heuristics on small problems: every admissible configuration finds the same
//! optimal cost, admissible estimates never exceed it, unsolvable problems are reported as
//! such, limits give their own outcomes, and plans validate.
mod common;

use foresight_planner::ground::GroundTask;
use foresight_planner::heuristics::relaxed::RelaxedTask;
use foresight_planner::heuristics::HeuristicKind;
use foresight_planner::pddl::{parse_domain, parse_problem};
use foresight_planner::search::{search, Outcome, SearchConfig, SearchKind};
use foresight_planner::validate::{parse_plan, validate};
use proptest::prelude::*;

const DOMAIN: &str = "(define (domain carry)
  (:requirements :strips :typing :negative-preconditions :equality :action-costs)
  (:types place ball - object)
  (:predicates (robot ?p - place) (at ?b - ball ?p - place) (held ?b - ball) (free) (painted ?b - ball) (studio ?p - place) (dirty ?b - ball) (sink ?p - place))
  (:functions (d ?a ?b - place) - number (total-cost) - number)
  (:action go :parameters (?a ?b - place) :precondition (and (robot ?a) (not (= ?a ?b)))
    :effect (and (not (robot ?a)) (robot ?b) (increase (total-cost) (d ?a ?b))))
  (:action pick :parameters (?x - ball ?p - place) :precondition (and (robot ?p) (at ?x ?p) (free))
    :effect (and (held ?x) (not (at ?x ?p)) (not (free)) (increase (total-cost) 10)))
  (:action drop :parameters (?x - ball ?p - place) :precondition (and (robot ?p) (held ?x))
    :effect (and (at ?x ?p) (not (held ?x)) (free) (increase (total-cost) 10)))
  (:action paint :parameters (?x - ball ?p - place) :precondition (and (robot ?p) (studio ?p) (held ?x) (not (painted ?x)) (not (dirty ?x)))
    :effect (and (painted ?x) (increase (total-cost) 5)))
  (:action wash :parameters (?x - ball ?p - place) :precondition (and (robot ?p) (sink ?p) (at ?x ?p) (dirty ?x))
    :effect (and (not (dirty ?x)) (increase (total-cost) 3))))";

/// The carry domain with `spray`: paint a held ball anywhere, at 20 (the studio's costs 5).
fn spray_domain() -> String {
    DOMAIN.replacen(
        "(:action paint",
        "(:action spray :parameters (?x - ball ?p - place) :precondition (and (robot ?p) (held ?x) (not (painted ?x)) (not (dirty ?x)))
    :effect (and (painted ?x) (increase (total-cost) 20)))
  (:action paint",
        1,
    )
}

/// A line of `n` places with distance 7·|i−j|, balls at given places, a goal, a studio at 0
/// and a sink at the last place (no ball dirty).
fn problem(n: usize, balls: &[usize], goal: &str) -> String {
    let places: Vec<String> = (0..n).map(|i| format!("p{i}")).collect();
    let mut init = format!("(robot p0) (free) (studio p0) (sink p{})", n - 1);
    for (k, &b) in balls.iter().enumerate() {
        init.push_str(&format!(" (at b{k} p{b})"));
    }
    for i in 0..n {
        for j in 0..n {
            init.push_str(&format!(" (= (d p{i} p{j}) {})", 7 * i.abs_diff(j)));
        }
    }
    let balls: Vec<String> = (0..balls.len()).map(|k| format!("b{k}")).collect();
    format!(
        "(define (problem t) (:domain carry) (:objects {} - place {} - ball) (:init {init}) (:goal {goal}) (:metric minimize (total-cost)))",
        places.join(" "),
        balls.join(" ")
    )
}

/// A problem of the proptests: balls at places (mod `n`), goals to move the first ones to
/// `targets`, optionally paint b0, optionally the unsolvable "b0 at p0 and at the last place".
fn random_problem(
    n: usize,
    balls: &[usize],
    targets: &[usize],
    paint: bool,
    unreachable: bool,
) -> String {
    let balls: Vec<usize> = balls.iter().map(|b| b % n).collect();
    let mut goal = String::from("(and (free)");
    for (k, t) in targets.iter().enumerate().take(balls.len()) {
        goal.push_str(&format!(" (at b{k} p{})", t % n));
    }
    if paint {
        goal.push_str(" (painted b0)");
    }
    if unreachable {
        // A ball in two places: unsolvable, and a dead end for every heuristic.
        goal.push_str(&format!(" (at b0 p{}) (at b0 p{})", 0, n - 1));
    }
    goal.push(')');
    problem(n, &balls, &goal)
}

fn solve(ptext: &str, config: &SearchConfig) -> (Outcome, Option<u64>) {
    let domain = parse_domain("d.pddl", DOMAIN).unwrap();
    let p = parse_problem("p.pddl", ptext).unwrap();
    let mut task = GroundTask::new(&domain, &p).unwrap();
    let init = task.initial_state(&p).unwrap();
    let goal = task.goal(&p.goal).unwrap();
    let (outcome, stats) = search(&task, &init, &goal, config);
    if let Outcome::Solved { plan, cost } = &outcome {
        let text = foresight_planner::plan::sas_plan(&task, plan, *cost, false);
        assert!(text.ends_with(&format!("; cost = {cost} (general cost)\n")));
        assert_eq!(
            validate(&domain, &p, &parse_plan(&text).unwrap()).unwrap(),
            *cost
        );
    }
    (outcome, stats.initial_h)
}

/// The optimal portfolio (hmax, then LM-cut) on a problem, with an expansion budget so small
/// that LM-cut usually has to take over.
fn solve_portfolio(ptext: &str) -> Outcome {
    let (task, init, goal) = grounded(ptext);
    let tight = SearchConfig {
        expansion_limit: Some(2),
        ..SearchConfig::default()
    };
    let (first, _) = foresight_planner::search::optimal_portfolio(&task, &init, &goal, &tight);
    if !matches!(first, Outcome::LimitReached(_)) {
        return first;
    }
    foresight_planner::search::optimal_portfolio(&task, &init, &goal, &SearchConfig::default()).0
}

fn astar(h: HeuristicKind) -> SearchConfig {
    SearchConfig {
        kind: SearchKind::Astar,
        heuristic: h,
        ..Default::default()
    }
}

fn cost(o: &Outcome) -> u64 {
    match o {
        Outcome::Solved { cost, .. } => *cost,
        other => panic!("not solved: {other:?}"),
    }
}

#[test]
fn all_heuristics_agree_on_a_small_problem() {
    let p = problem(
        4,
        &[3, 2],
        "(and (at b0 p1) (painted b1) (at b1 p3) (free))",
    );
    let optimal = cost(&solve(&p, &astar(HeuristicKind::Lmcut)).0);
    assert_eq!(cost(&solve(&p, &astar(HeuristicKind::Hmax)).0), optimal);
    // b1: go p2 (14) pick (10) go p0 (14) paint (5) go p3 (21) drop (10) = 74; b0 on the way.
    let inadmissible = [
        HeuristicKind::Ff,
        HeuristicKind::FfBalanced,
        HeuristicKind::Hadd,
    ];
    for h in inadmissible {
        assert!(cost(&solve(&p, &astar(h)).0) >= optimal);
        let greedy = SearchConfig {
            kind: SearchKind::Greedy,
            heuristic: h,
            preferred_operators: true,
            ..Default::default()
        };
        assert!(cost(&solve(&p, &greedy).0) >= optimal);
        let weighted = SearchConfig {
            kind: SearchKind::WeightedAstar(2.0),
            heuristic: h,
            ..Default::default()
        };
        assert!(cost(&solve(&p, &weighted).0) >= optimal);
    }
    assert!(optimal > 0);
}

#[test]
fn unsolvable_and_limits_are_distinct_outcomes() {
    // Nothing can be at two places at once.
    let p = problem(3, &[1], "(and (at b0 p0) (at b0 p2))");
    assert_eq!(
        solve(&p, &astar(HeuristicKind::Lmcut)).0,
        Outcome::Unsolvable
    );
    assert_eq!(
        solve(&p, &astar(HeuristicKind::Hmax)).0,
        Outcome::Unsolvable
    );
    // Holding two balls at once is impossible but not visible to the relaxation: the search
    // space must be exhausted, and still the answer is Unsolvable.
    let p = problem(3, &[1, 2], "(and (held b0) (held b1))");
    assert_eq!(
        solve(&p, &astar(HeuristicKind::Lmcut)).0,
        Outcome::Unsolvable
    );
    let p = problem(
        6,
        &[5, 4, 3],
        "(and (at b0 p0) (at b1 p0) (at b2 p0) (painted b0) (painted b1) (painted b2))",
    );
    let limited = SearchConfig {
        expansion_limit: Some(3),
        ..astar(HeuristicKind::Hmax)
    };
    assert!(matches!(solve(&p, &limited).0, Outcome::LimitReached(_)));
    let timed = SearchConfig {
        time_limit: Some(std::time::Duration::ZERO),
        ..astar(HeuristicKind::Hmax)
    };
    assert_eq!(solve(&p, &timed).0, Outcome::Timeout);
    // The same with deferred evaluation (lazy A*), whose kept successor bounds count
    // against the memory limit too.
    for h in [HeuristicKind::Lmcut, HeuristicKind::Hmax] {
        let deferred = SearchConfig {
            lazy: true,
            ..astar(h)
        };
        let unsolvable = problem(3, &[1, 2], "(and (held b0) (held b1))");
        assert_eq!(solve(&unsolvable, &deferred).0, Outcome::Unsolvable);
        let limited = SearchConfig {
            expansion_limit: Some(3),
            ..deferred.clone()
        };
        assert!(matches!(solve(&p, &limited).0, Outcome::LimitReached(_)));
        let small = SearchConfig {
            memory_limit: Some(1),
            ..deferred.clone()
        };
        let (outcome, _) = solve(&p, &small);
        assert!(
            matches!(&outcome, Outcome::LimitReached(m) if m.contains("memory")),
            "{outcome:?}"
        );
        let timed = SearchConfig {
            time_limit: Some(std::time::Duration::ZERO),
            ..deferred
        };
        assert_eq!(solve(&p, &timed).0, Outcome::Timeout);
    }
}

#[test]
fn quantified_and_disjunctive_goals() {
    let p = problem(
        3,
        &[1, 2],
        "(and (forall (?b - ball) (not (at ?b p2))) (free))",
    );
    let c = cost(&solve(&p, &astar(HeuristicKind::Lmcut)).0);
    assert_eq!(c, 14 + 10 + 7 + 10); // to p2, pick b1, to p1 (next door), drop
    let p = problem(3, &[1, 2], "(and (exists (?b - ball) (painted ?b)) (free))");
    let c = cost(&solve(&p, &astar(HeuristicKind::Lmcut)).0);
    assert_eq!(c, 7 + 10 + 7 + 5 + 10); // fetch b0 from p1, paint at p0, drop
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    /// hmax ≤ LM-cut ≤ optimal cost at the initial state, and A* finds the same optimum with
    /// both.
    #[test]
    fn admissible_heuristics_never_overestimate(n in 2usize..5, balls in proptest::collection::vec(0usize..4, 1..4), targets in proptest::collection::vec(0usize..4, 1..4), paint in any::<bool>()) {
        let p = random_problem(n, &balls, &targets, paint, false);
        let (o_lm, h_lm) = solve(&p, &astar(HeuristicKind::Lmcut));
        let (o_max, h_max) = solve(&p, &astar(HeuristicKind::Hmax));
        let c = cost(&o_lm);
        prop_assert_eq!(c, cost(&o_max));
        prop_assert_eq!(c, cost(&solve_portfolio(&p)));
        prop_assert!(h_max.unwrap() <= h_lm.unwrap());
        prop_assert!(h_lm.unwrap() <= c, "lmcut {} > optimum {}", h_lm.unwrap(), c);
        // The state-equation heuristics: the same optimum; operator counting is at least
        // LM-cut (its landmarks are among the LP's constraints).
        for h in [HeuristicKind::Opcount, HeuristicKind::LmcutSeq, HeuristicKind::LmcutTransport, HeuristicKind::LmcutSeqTransport] {
            for lazy in [false, true] {
                let (o, h0) = solve(&p, &SearchConfig { lazy, ..astar(h) });
                prop_assert_eq!(c, cost(&o), "{:?}", h);
                prop_assert!(h0.unwrap() <= c, "{:?}: {} > optimum {}", h, h0.unwrap(), c);
            }
        }
        let (_, h_oc) = solve(&p, &astar(HeuristicKind::Opcount));
        prop_assert!(h_oc.unwrap() >= h_lm.unwrap());
    }

    /// Lazy weighted A* and lazy greedy search (FF with preferred operators, and h_add without)
    /// solve what the eager searches solve, with plans that validate (checked in `solve`) and
    /// cost no less than the optimum; lazy A* is plain A*.
    #[test]
    fn lazy_search_solves_what_eager_search_solves(n in 2usize..5, balls in proptest::collection::vec(0usize..4, 1..4), targets in proptest::collection::vec(0usize..4, 1..4), paint in any::<bool>(), unreachable in any::<bool>()) {
        let p = random_problem(n, &balls, &targets, paint, unreachable);
        let (optimal, _) = solve(&p, &astar(HeuristicKind::Lmcut));
        for kind in [SearchKind::WeightedAstar(2.0), SearchKind::Greedy] {
            for (h, preferred) in [(HeuristicKind::Ff, true), (HeuristicKind::FfBalanced, true), (HeuristicKind::Hadd, false)] {
                let eager = SearchConfig { kind, heuristic: h, preferred_operators: preferred, ..Default::default() };
                let lazy = SearchConfig { lazy: true, ..eager.clone() };
                let (e, _) = solve(&p, &eager);
                let (l, _) = solve(&p, &lazy);
                match (&optimal, &l) {
                    (Outcome::Solved { cost: c, .. }, Outcome::Solved { cost: lc, .. }) => prop_assert!(lc >= c),
                    (Outcome::Unsolvable, Outcome::Unsolvable) => {}
                    other => prop_assert!(false, "{:?} {:?}: {:?}", kind, h, other),
                }
                prop_assert_eq!(matches!(e, Outcome::Solved { .. }), matches!(l, Outcome::Solved { .. }));
            }
        }
        // Lazy A* is A* with deferred evaluation: the same optimum (the plan may differ).
        for h in [HeuristicKind::Lmcut, HeuristicKind::Hmax] {
            let (deferred, h0) = solve(&p, &SearchConfig { lazy: true, ..astar(h) });
            match (&optimal, &deferred) {
                (Outcome::Solved { cost: c, .. }, Outcome::Solved { cost: d, .. }) => prop_assert_eq!(c, d),
                (Outcome::Unsolvable, Outcome::Unsolvable) => {}
                other => prop_assert!(false, "deferred A* with {:?}: {:?}", h, other),
            }
            prop_assert_eq!(h0, solve(&p, &astar(h)).1);
        }
    }

}

proptest! {
    // Cheap cases (about 1 ms each), and the bound's mistakes are rare: 1 case in 100 or so
    // caught the bound that took h (not the cuts' sum) minus the cuts' share.
    #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

    /// LM-cut's bound on a successor (the cuts that miss the operator) never exceeds the
    /// successor's optimal cost, and is at least the bound any admissible estimate gives,
    /// h minus the operator's cost; from the initial state and from the states along an
    /// optimal plan, given the estimate or the optimum (a bound the search may know).
    #[test]
    fn lmcut_successor_bounds_are_admissible(n in 2usize..5, balls in proptest::collection::vec(0usize..4, 1..4), targets in proptest::collection::vec(0usize..4, 1..4), paint in any::<bool>()) {
        let (task, init, goal) = grounded(&random_problem(n, &balls, &targets, paint, false));
        let all: Vec<u32> = (0..task.operators.len() as u32).collect();
        let optimum = |s: &Vec<u64>| optimum(&task, s, &goal);
        let Outcome::Solved { plan, .. } = search(&task, &init, &goal, &astar(HeuristicKind::Lmcut)).0 else {
            panic!("solvable by construction");
        };
        let mut lmcut = HeuristicKind::Lmcut
            .build_projecting(RelaxedTask::with_operators(&task, &goal, &all), &task, &goal);
        let mut state = init.clone();
        let mut tighter = 0;
        for step in std::iter::once(None).chain(plan.iter().map(Some)) {
            if let Some(&o) = step {
                state = successor(&task.operators[o as usize], &state);
            }
            let hv = lmcut.evaluate(&state).value.unwrap();
            // The search may know a bound above the estimate: at most the optimum.
            let known = optimum(&state).unwrap();
            for (i, op) in task.operators.iter().enumerate() {
                if !applicable(op, &state) {
                    continue;
                }
                let next = successor(op, &state);
                for h in [hv, known] {
                    let bound = lmcut.successor_bound(i as u32, op.cost, h);
                    prop_assert!(bound >= h.saturating_sub(op.cost));
                    tighter += usize::from(bound > h.saturating_sub(op.cost));
                    // (After a dead end any bound holds.)
                    if let Some(c) = optimum(&next) {
                        prop_assert!(bound <= c, "{} after {}: bound {} from {} > optimum {}", op.action, i, bound, h, c);
                    }
                }
            }
        }
        // Moves that no cut contains keep the whole estimate.
        prop_assert!(tighter > 0 || plan.is_empty());
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 128, ..ProptestConfig::default() })]

    /// Incremental LM-cut (each state starting from its parent's cuts that miss the
    /// operator applied) never exceeds the optimal cost along random walks, each step from
    /// the step before: it fails if the cuts containing the applied operator are kept.
    #[test]
    fn incremental_lmcut_stays_admissible(n in 2usize..5, balls in proptest::collection::vec(0usize..4, 1..4), targets in proptest::collection::vec(0usize..4, 1..4), paint in any::<bool>(), walk in proptest::collection::vec(0usize..64, 1..10)) {
        use foresight_planner::heuristics::{lmcut::LmCut, Heuristic};
        let (task, init, goal) = grounded(&random_problem(n, &balls, &targets, paint, false));
        let mut lmcut = LmCut::new(RelaxedTask::new(&task, &goal));
        let optimum = |s: &[u64]| optimum(&task, s, &goal);
        let mut state = init.clone();
        let first = lmcut.evaluate_node(&state, 0, None).value;
        prop_assert!(first <= optimum(&state).or(first), "root");
        for (k, &pick) in walk.iter().enumerate() {
            let ops: Vec<u32> = (0..task.operators.len() as u32)
                .filter(|&o| applicable(&task.operators[o as usize], &state))
                .collect();
            if ops.is_empty() {
                break;
            }
            let o = ops[pick % ops.len()];
            state = successor(&task.operators[o as usize], &state);
            let h = lmcut.evaluate_node(&state, k as u32 + 1, Some((k as u32, o))).value;
            let scratch = lmcut.evaluate(&state).value;
            prop_assert_eq!(h.is_none(), scratch.is_none());
            if let (Some(h), Some(c)) = (h, optimum(&state)) {
                prop_assert!(h <= c, "step {}: incremental {} > optimum {}", k, h, c);
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    /// The state-equation heuristics never exceed the optimal cost along random walks (each
    /// step evaluated from the one before, as a search does), nor does LM-cut-under-weights'
    /// bound on each successor; with conjunctive goals, goals that negate atoms, and goals
    /// of several clauses. The weights come from the walk's first state, so the later states
    /// check that they stay admissible where they no longer fit.
    #[test]
    fn state_equation_heuristics_stay_admissible(n in 2usize..5, balls in proptest::collection::vec(0usize..4, 1..4), targets in proptest::collection::vec(0usize..4, 1..4), shape in 0usize..7, walk in proptest::collection::vec(0usize..64, 1..10)) {
        use foresight_planner::heuristics::opcount::{OperatorCounting, StateEquationLmCut};
        use foresight_planner::heuristics::transport::TransportLmCut;
        use foresight_planner::heuristics::Heuristic;
        let placed: Vec<usize> = balls.iter().map(|b| b % n).collect();
        let ptext = match shape {
            0 => random_problem(n, &balls, &targets, true, false),
            // Clear the last place, hand free.
            1 => problem(n, &placed, &format!("(and (free) (forall (?b - ball) (not (at ?b p{}))))", n - 1)),
            // Some ball at the target, or b0 painted.
            2 => problem(n, &placed, &format!("(and (free) (or (exists (?b - ball) (at ?b p{})) (painted b0)))", targets[0] % n)),
            // Some ball at the target, painted (a clause per ball, each at the same place).
            3 => problem(n, &placed, &format!("(and (free) (exists (?b - ball) (and (at ?b p{}) (painted ?b))))", targets[0] % n)),
            // b0 dirty, to be painted (washed at the sink first) and left at the target.
            4 | 6 => problem(n, &placed, &format!("(and (free) (at b0 p{}) (painted b0))", targets[0] % n)).replacen("(free)", "(free) (dirty b0)", 1),
            _ => random_problem(n, &balls, &targets, true, false),
        };
        // Shapes 5 and 6 may also spray a ball anywhere (dearer than the studio's paint): the
        // goal's `painted` then has operators at every place.
        let (task, init, goal) = if shape >= 5 {
            common::grounded_in(&spray_domain(), &ptext)
        } else {
            grounded(&ptext)
        };
        let relaxed = RelaxedTask::new(&task, &goal).factored(&task);
        let mut counting = OperatorCounting::new(relaxed.clone(), &task, &goal);
        let mut weighted = StateEquationLmCut::new(relaxed.clone(), &task, &goal);
        let mut transport = TransportLmCut::new(relaxed.clone(), &task, &goal).expect("the carry domain carries");
        let mut weighted_transport = StateEquationLmCut::new(relaxed, &task, &goal).with_transport(&goal);
        let optimum = |s: &[u64]| optimum(&task, s, &goal);
        let mut state = init.clone();
        let mut parent = None;
        for k in 0..=walk.len() {
            let here = optimum(&state);
            let hc = counting.evaluate_node(&state, k as u32, parent).value;
            let hw = weighted.evaluate_node(&state, k as u32, parent).value;
            let ht = transport.evaluate_node(&state, k as u32, parent).value;
            let hwt = weighted_transport.evaluate_node(&state, k as u32, parent).value;
            if let Some(c) = here {
                prop_assert!(hc.is_some_and(|h| h <= c), "step {}: opcount {:?} > optimum {}", k, hc, c);
                prop_assert!(hw.is_some_and(|h| h <= c), "step {}: lmcut-seq {:?} > optimum {}", k, hw, c);
                prop_assert!(ht.is_some_and(|h| h <= c), "step {}: lmcut-transport {:?} > optimum {}", k, ht, c);
                prop_assert!(hwt.is_some_and(|h| h <= c), "step {}: lmcut-seq-transport {:?} > optimum {}", k, hwt, c);
            }
            let ops: Vec<u32> = (0..task.operators.len() as u32)
                .filter(|&o| applicable(&task.operators[o as usize], &state))
                .collect();
            if let Some(hw) = hw {
                for &o in &ops {
                    let op = &task.operators[o as usize];
                    let bound = weighted.successor_bound(o, op.cost, hw);
                    if let Some(c) = optimum(&successor(op, &state)) {
                        prop_assert!(bound <= c, "step {}: bound {} after {} > optimum {}", k, bound, op.action, c);
                    }
                }
            }
            if let Some(hwt) = hwt {
                for &o in &ops {
                    let op = &task.operators[o as usize];
                    let bound = weighted_transport.successor_bound(o, op.cost, hwt);
                    if let Some(c) = optimum(&successor(op, &state)) {
                        prop_assert!(bound <= c, "step {}: weighted transport bound {} after {} > optimum {}", k, bound, op.action, c);
                    }
                }
            }
            if let Some(ht) = ht {
                for &o in &ops {
                    let op = &task.operators[o as usize];
                    let bound = transport.successor_bound(o, op.cost, ht);
                    if let Some(c) = optimum(&successor(op, &state)) {
                        prop_assert!(bound <= c, "step {}: transport bound {} after {} > optimum {}", k, bound, op.action, c);
                    }
                }
            }
            if k == walk.len() || ops.is_empty() {
                break;
            }
            let o = ops[walk[k] % ops.len()];
            state = successor(&task.operators[o as usize], &state);
            parent = Some((k as u32, o));
        }
    }
}

/// The state equation sees what the relaxation drops: a hand that must end free puts down
/// every item it picks up. Clearing two balls off p1 (optimum 68): LM-cut 27 (a move and two
/// picks), operator counting and LM-cut under weights add the two drops and more.
#[test]
fn state_equation_sees_the_hand() {
    use foresight_planner::heuristics::opcount::{OperatorCounting, StateEquationLmCut};
    use foresight_planner::heuristics::Heuristic;
    let p = problem(2, &[1, 1], "(and (free) (not (at b0 p1)) (not (at b1 p1)))");
    let (task, init, goal) = grounded(&p);
    assert_eq!(optimum(&task, &init, &goal), Some(68));
    let relaxed = RelaxedTask::new(&task, &goal).factored(&task);
    let lmcut = HeuristicKind::Lmcut
        .build(relaxed.clone())
        .evaluate(&init)
        .value;
    let counting = OperatorCounting::new(relaxed.clone(), &task, &goal)
        .evaluate(&init)
        .value;
    let weighted = StateEquationLmCut::new(relaxed, &task, &goal)
        .evaluate(&init)
        .value;
    println!("lmcut {lmcut:?} opcount {counting:?} lmcut-seq {weighted:?}");
    assert_eq!(lmcut, Some(27));
    assert!(counting.unwrap() >= 47, "{counting:?}");
    assert!(weighted.unwrap() >= 47, "{weighted:?}");
}

/// The transport bound sees the trips: two balls at p3 to carry to p0 (7 a step), one at a
/// time. Optimum 124: four drives of 21 and 40 in picks and drops. LM-cut sees one drive
/// and the four hand operations (61); the transport bound carries each ball back (2 × 21),
/// drives out to the first and, from where the first ends, to the second (2 × 21), with the
/// same hand operations: 124.
#[test]
fn transport_bound_counts_each_trip() {
    let p = problem(4, &[3, 3], "(and (free) (at b0 p0) (at b1 p0))");
    assert_eq!(
        optimum_lmcut_and_transport(&p),
        (Some(124), Some(61), Some(124))
    );
}

/// The optimal cost of problem `p` of the carry domain, and LM-cut's and LM-cut with the
/// transport bound's estimates of its initial state.
fn optimum_lmcut_and_transport(p: &str) -> (Option<u64>, Option<u64>, Option<u64>) {
    use foresight_planner::heuristics::transport::TransportLmCut;
    use foresight_planner::heuristics::Heuristic;
    let (task, init, goal) = grounded(p);
    let relaxed = RelaxedTask::new(&task, &goal).factored(&task);
    let lmcut = HeuristicKind::Lmcut
        .build(relaxed.clone())
        .evaluate(&init)
        .value;
    let transport = TransportLmCut::new(relaxed, &task, &goal)
        .expect("the carry domain carries")
        .evaluate(&init)
        .value;
    (optimum(&task, &init, &goal), lmcut, transport)
}

/// The goal's own literals on an item send it where they are brought about: b0 at p2 must
/// stay there but be painted, and only the studio (p0) paints, in hand. Optimum 67: out to
/// p2 (14), pick (10), to the studio and back (28), paint (5), drop (10). LM-cut sees b0 at
/// p2 already, a drive and a pick and paints it at the robot's start (29); the transport
/// bound carries it to the studio and back.
#[test]
fn transport_bound_follows_the_goals_literals() {
    let p = problem(3, &[2], "(and (free) (at b0 p2) (painted b0))");
    assert_eq!(
        optimum_lmcut_and_transport(&p),
        (Some(67), Some(29), Some(67))
    );
}

/// The structure is checked on the operators, not guessed from names: a teleport that moves a
/// ball without the robot, or a second hand, and there is no transport bound.
#[test]
fn transport_bound_needs_the_carrying_structure() {
    use foresight_planner::heuristics::transport::TransportLmCut;
    let p = problem(3, &[2], "(and (free) (at b0 p0))");
    let teleport = DOMAIN.replacen(
        "(:action paint",
        "(:action beam :parameters (?x - ball ?a ?b - place) :precondition (at ?x ?a)
    :effect (and (not (at ?x ?a)) (at ?x ?b) (increase (total-cost) 1)))
  (:action paint",
        1,
    );
    let (task, _, goal) = common::grounded_in(&teleport, &p);
    let relaxed = RelaxedTask::new(&task, &goal).factored(&task);
    assert!(TransportLmCut::new(relaxed, &task, &goal).is_err());
    let (task, _, goal) = grounded(&p);
    let relaxed = RelaxedTask::new(&task, &goal).factored(&task);
    assert!(TransportLmCut::new(relaxed, &task, &goal).is_ok());
}

/// FF's relaxed plan picks with one free hand as often as it likes and leaves a place for
/// every other place it goes; the balanced FF pays for what that uses up. p0 is 7 from p1
/// and from p2, which are 10 apart; the robot at p0, b0 at p1, b1 at p2; clear both.
/// FF: two moves from p0 and two picks, 34. Balanced: p0 is left twice, mended by going on
/// from p1 to p2 instead (+3, cheaper than a return, +7), and the hand is used twice, mended
/// by a drop (+10): 47, the optimum. With the hand free at the end too, a second drop: 57
/// (the optimum, 64, also carries b1 off p2).
#[test]
fn balanced_ff_pays_for_what_the_relaxed_plan_uses_up() {
    let text = |goal: &str| {
        let d = [(0, 1, 7), (0, 2, 7), (1, 2, 10)];
        let mut init = String::from("(robot p0) (free) (at b0 p1) (at b1 p2)");
        for (a, b, c) in d {
            init.push_str(&format!(" (= (d p{a} p{b}) {c}) (= (d p{b} p{a}) {c})"));
        }
        for a in 0..3 {
            init.push_str(&format!(" (= (d p{a} p{a}) 0)"));
        }
        format!(
            "(define (problem t) (:domain carry) (:objects p0 p1 p2 - place b0 b1 - ball) \
             (:init {init}) (:goal {goal}) (:metric minimize (total-cost)))"
        )
    };
    for (goal, optimal, balanced) in [
        ("(and (not (at b0 p1)) (not (at b1 p2)))", 47, 47),
        ("(and (not (at b0 p1)) (not (at b1 p2)) (free))", 64, 57),
    ] {
        let (task, init, spec) = grounded(&text(goal));
        assert_eq!(optimum(&task, &init, &spec), Some(optimal), "{goal}");
        let estimate = |kind| initial_estimate(kind, &task, &init, &spec);
        assert_eq!(estimate(HeuristicKind::Ff), Some(34), "{goal}");
        assert_eq!(
            estimate(HeuristicKind::FfBalanced),
            Some(balanced),
            "{goal}"
        );
    }
}

/// A producer that cannot happen (b1 is nowhere, so it can never be held or dropped) is no
/// mend: clearing b0 off p1 with the hand free at the end is FF's go and pick (17) plus one
/// drop of b0 (27; optimum 34), whichever drop comes first among the producers.
#[test]
fn balanced_ff_skips_producers_that_cannot_happen() {
    let text = "(define (problem t) (:domain carry) (:objects p0 p1 - place b1 b0 - ball)
      (:init (robot p0) (free) (at b0 p1) (= (d p0 p1) 7) (= (d p1 p0) 7) (= (d p0 p0) 0)
        (= (d p1 p1) 0))
      (:goal (and (not (at b0 p1)) (free))) (:metric minimize (total-cost)))";
    let (task, init, spec) = grounded(text);
    assert_eq!(optimum(&task, &init, &spec), Some(34));
    let h = initial_estimate(HeuristicKind::FfBalanced, &task, &init, &spec);
    assert_eq!(h, Some(27));
}

/// An operator that uses up an atom the goal wants back: brewing empties the jar, and the
/// goal wants coffee and the jar full. FF counts the brew alone (the jar stays full in the
/// relaxation); the balanced FF adds a refill.
#[test]
fn balanced_ff_refills_what_the_goal_wants_back() {
    const BREW: &str = "(define (domain brew)
      (:requirements :strips :typing :action-costs)
      (:types jar)
      (:predicates (full ?j - jar) (coffee))
      (:functions (total-cost) - number)
      (:action brew :parameters (?j - jar) :precondition (full ?j)
        :effect (and (coffee) (not (full ?j)) (increase (total-cost) 5)))
      (:action fill :parameters (?j - jar) :precondition (not (full ?j))
        :effect (and (full ?j) (increase (total-cost) 20))))";
    let text = "(define (problem t) (:domain brew) (:objects j0 - jar) (:init (full j0))
      (:goal (and (coffee) (full j0))) (:metric minimize (total-cost)))";
    let (task, init, spec) = common::grounded_in(BREW, text);
    let estimate = |kind| initial_estimate(kind, &task, &init, &spec);
    assert_eq!(estimate(HeuristicKind::Ff), Some(5));
    assert_eq!(estimate(HeuristicKind::FfBalanced), Some(25));
}

/// A heuristic's estimate at `init`, built as a search builds it (on the task's relaxation,
/// with the grounded task at hand).
fn initial_estimate(
    kind: HeuristicKind,
    task: &GroundTask,
    init: &[u64],
    goal: &foresight_planner::ground::GoalSpec,
) -> Option<u64> {
    kind.build_projecting(RelaxedTask::new(task, goal), task, goal)
        .evaluate(&init.to_vec())
        .value
}

/// A problem of the test domain grounded: the task, its initial state and its goal.
fn grounded(ptext: &str) -> (GroundTask, Vec<u64>, foresight_planner::ground::GoalSpec) {
    common::grounded_in(DOMAIN, ptext)
}

/// The optimal cost from `s` (A* with hmax), `None` when no plan is found.
fn optimum(
    task: &GroundTask,
    s: &[u64],
    goal: &foresight_planner::ground::GoalSpec,
) -> Option<u64> {
    match search(task, &s.to_vec(), goal, &astar(HeuristicKind::Hmax)).0 {
        Outcome::Solved { cost, .. } => Some(cost),
        _ => None,
    }
}

fn applicable(op: &foresight_planner::ground::Operator, s: &[u64]) -> bool {
    use foresight_planner::ground::test;
    op.pre_pos().iter().all(|&a| test(s, a)) && op.pre_neg().iter().all(|&a| !test(s, a))
}

fn successor(op: &foresight_planner::ground::Operator, s: &[u64]) -> Vec<u64> {
    let mut next = s.to_vec();
    op.del()
        .iter()
        .for_each(|&a| foresight_planner::ground::clear(&mut next, a));
    op.add()
        .iter()
        .for_each(|&a| foresight_planner::ground::set(&mut next, a));
    next
}

#[test]
fn relaxed_task_has_complements_for_negated_atoms() {
    let domain = parse_domain("d.pddl", DOMAIN).unwrap();
    let p = parse_problem(
        "p.pddl",
        &problem(2, &[1], "(and (not (painted b0)) (free))"),
    )
    .unwrap();
    let mut task = GroundTask::new(&domain, &p).unwrap();
    let goal = task.goal(&p.goal).unwrap();
    let relaxed = RelaxedTask::new(&task, &goal);
    // `painted b0` occurs negated in paint's precondition and in the goal, `dirty b0` in
    // paint's precondition: two complements.
    assert_eq!(relaxed.complements.len(), 2);
}

/// Clearing a place of many balls: FF counts one pick per ball and no drop (the hand stays
/// free in the relaxation), so weighted A* + FF wanders a huge plateau; `satisficing` switches
/// to h_add after its expansion budget and solves it, with a plan the validator accepts.
#[test]
fn satisficing_search_leaves_ff_plateaus() {
    use foresight_planner::search::{satisficing, FF_FALLBACK_EXPANSIONS};
    let text = problem(
        6,
        &[1, 1, 1, 1, 1, 1, 1, 1, 1],
        "(and (forall (?b - ball) (not (at ?b p1))) (free))",
    );
    let wastar_ff = SearchConfig {
        kind: SearchKind::WeightedAstar(2.0),
        heuristic: HeuristicKind::Ff,
        preferred_operators: true,
        ..Default::default()
    };
    let capped = SearchConfig {
        expansion_limit: Some(FF_FALLBACK_EXPANSIONS),
        ..wastar_ff.clone()
    };
    let (plain, _) = solve(&text, &capped);
    assert!(
        matches!(plain, Outcome::LimitReached(_)),
        "FF alone: {plain:?}"
    );
    // The balanced FF counts a drop for every pick after the first: no plateau.
    let balanced = SearchConfig {
        heuristic: HeuristicKind::FfBalanced,
        ..capped.clone()
    };
    let (outcome, _) = solve(&text, &balanced);
    assert!(
        matches!(outcome, Outcome::Solved { .. }),
        "balanced FF: {outcome:?}"
    );
    let domain = parse_domain("d.pddl", DOMAIN).unwrap();
    let p = parse_problem("p.pddl", &text).unwrap();
    let mut task = GroundTask::new(&domain, &p).unwrap();
    let init = task.initial_state(&p).unwrap();
    let goal = task.goal(&p.goal).unwrap();
    let (outcome, stats) = satisficing(&task, &init, &goal, &wastar_ff);
    let Outcome::Solved { plan, cost } = outcome else {
        panic!("{outcome:?}")
    };
    assert!(stats.expanded > FF_FALLBACK_EXPANSIONS, "{stats:?}");
    let text = foresight_planner::plan::sas_plan(&task, &plan, cost, false);
    assert_eq!(
        validate(&domain, &p, &parse_plan(&text).unwrap()).unwrap(),
        cost
    );
}

/// A work budget ends a search at the same state every time (unlike a time budget), and the
/// optimal portfolio's switch (a count of evaluations) is as deterministic: its result does
/// not depend on the time limit.
#[test]
fn work_limits_are_deterministic() {
    use foresight_planner::search::{optimal_portfolio, search_with_work_limit};
    let (task, init, goal) = grounded(&problem(
        5,
        &[4, 3, 1],
        "(and (at b0 p0) (at b1 p0) (at b2 p0) (free))",
    ));
    let hmax = astar(HeuristicKind::Hmax);
    let (full, full_stats) = search_with_work_limit(&task, &init, &goal, &hmax, None);
    assert!(matches!(full, Outcome::Solved { .. }));
    let budget = full_stats.heuristic_work / 2;
    let (a, sa) = search_with_work_limit(&task, &init, &goal, &hmax, Some(budget));
    let (b, sb) = search_with_work_limit(&task, &init, &goal, &hmax, Some(budget));
    assert!(
        matches!(a, Outcome::LimitReached(ref m) if m.contains("work limit")),
        "{a:?}"
    );
    assert_eq!(
        (a, sa.expanded, sa.evaluated),
        (b, sb.expanded, sb.evaluated)
    );
    let with_time = |secs| SearchConfig {
        time_limit: Some(std::time::Duration::from_secs(secs)),
        ..SearchConfig::default()
    };
    let (x, sx) = optimal_portfolio(&task, &init, &goal, &with_time(60));
    let (y, sy) = optimal_portfolio(&task, &init, &goal, &with_time(3600));
    assert_eq!((x, sx.expanded), (y, sy.expanded));
}

/// Where A* + hmax needs many evaluations, the portfolio hands over to LM-cut after
/// [`PORTFOLIO_HMAX_EVALUATIONS`] of them, and the plan is as cheap.
#[test]
fn the_portfolio_hands_over_after_its_hmax_evaluations() {
    use foresight_planner::search::{optimal_portfolio, PORTFOLIO_HMAX_EVALUATIONS};
    let (task, init, goal) = grounded(&problem(
        6,
        &[5, 4, 3, 2],
        "(and (at b0 p0) (at b1 p0) (at b2 p0) (at b3 p0) (free))",
    ));
    let (hmax, hmax_stats) = foresight_planner::search::search(
        &task,
        &init,
        &goal,
        &SearchConfig {
            lazy: true,
            ..astar(HeuristicKind::Hmax)
        },
    );
    assert!(
        hmax_stats.evaluated > 4 * PORTFOLIO_HMAX_EVALUATIONS,
        "{hmax_stats:?}"
    );
    let (lmcut, lmcut_stats) = foresight_planner::search::search(
        &task,
        &init,
        &goal,
        &SearchConfig {
            lazy: true,
            ..astar(HeuristicKind::LmcutSeqTransport)
        },
    );
    let (portfolio, stats) = optimal_portfolio(&task, &init, &goal, &SearchConfig::default());
    assert_eq!(cost(&portfolio), cost(&hmax));
    assert_eq!(cost(&portfolio), cost(&lmcut));
    assert_eq!(
        stats.evaluated,
        PORTFOLIO_HMAX_EVALUATIONS + lmcut_stats.evaluated,
        "hmax alone: {hmax_stats:?}"
    );
}

/// A home whose table (capacity 1: counts n0, n1) holds `a`, with `b` to be put on it.
const FULL_TABLE: &str = "(define (problem full-table) (:domain home)
      (:objects start - location table shelf floor - container a b - item n0 n1 - count)
      (:init (robot-at start) (hand-free) (next n0 n1)
        (at a table) (load table n1) (at b shelf) (load shelf n1) (load floor n0)
        (allowed a table) (allowed a shelf) (allowed a floor)
        (allowed b table) (allowed b shelf) (allowed b floor)
        (= (distance start table) 10) (= (distance start shelf) 10) (= (distance start floor) 10)
        (= (distance table start) 10) (= (distance shelf start) 10) (= (distance floor start) 10)
        (= (distance table shelf) 20) (= (distance shelf table) 20)
        (= (distance table floor) 5) (= (distance floor table) 5)
        (= (distance shelf floor) 20) (= (distance floor shelf) 20)
        (= (total-cost) 0))
      (:goal (at b table)) (:metric minimize (total-cost)))";

/// Homes' load counters left out of FF's relaxation, except a spared container's: placing an
/// item on a full table (capacity 1 here) needs the table emptied first. Without the table's
/// counters FF's estimate misses that; with them spared it counts the pick, and the plan
/// found (with the real operators either way) validates.
#[test]
fn spared_load_counters_show_ff_a_full_goal_container() {
    let problem = FULL_TABLE;
    let domain = parse_domain("home.pddl", foresight_planner::problem::HOME_DOMAIN).unwrap();
    let p = parse_problem("p.pddl", problem).unwrap();
    let mut task = GroundTask::new(&domain, &p).unwrap();
    let init = task.initial_state(&p).unwrap();
    let goal = task.goal(&p.goal).unwrap();
    let table = task.objects.iter().position(|o| o == "table").unwrap() as u32;
    let ignores = vec!["load".to_string()];
    let plain = RelaxedTask::new(&task, &goal);
    let estimate = |spares: &[u32]| {
        let coarse = plain.without_predicates(&task, &ignores, spares);
        HeuristicKind::Ff
            .build(coarse)
            .evaluate(&init)
            .value
            .unwrap()
    };
    // Relaxed, the robot stays at start too: to shelf 10, pick b 100, to table 10, place 100.
    assert_eq!(estimate(&[]), 220);
    // The spared table also needs a picked from it (100 more, at least).
    assert!(estimate(&[table]) >= 320, "{}", estimate(&[table]));
    let config = SearchConfig {
        kind: SearchKind::WeightedAstar(2.0),
        heuristic: HeuristicKind::Ff,
        preferred_operators: true,
        relaxation_ignores: ignores,
        relaxation_spares: vec![table],
        ..SearchConfig::default()
    };
    let (outcome, _) = search(&task, &init, &goal, &config);
    let Outcome::Solved { plan, cost } = outcome else {
        panic!("not solved: {outcome:?}");
    };
    let text = foresight_planner::plan::sas_plan(&task, &plan, cost, false);
    assert_eq!(
        validate(&domain, &p, &parse_plan(&text).unwrap()).unwrap(),
        cost
    );
    assert!(text.contains("(pick a table"), "{text}");
}

/// Counter predicates are found generically (homes' `load`, with its successor relation
/// `next`; nothing in a restaurant, whose `filled` values have no such relation), the goal's
/// objects keep theirs, and A* with hmax, LM-cut and the portfolio on the relaxation without
/// them finds the same optimal costs, here on a full goal container (where the counter
/// matters) and on the first tasks of a generated home.
#[test]
fn leaving_counters_out_of_the_relaxation_keeps_a_star_optimal() {
    use foresight_planner::problem::{domain_text, problem_text};
    use foresight_planner::search::optimal_portfolio;
    use foresight_world::home::{self, HomeSettings};
    use foresight_world::restaurant::{self, LayoutSource, RestaurantSettings};
    use foresight_world::states;

    use foresight_planner::ground::{GoalSpec, State};
    fn solve(
        task: &GroundTask,
        init: &State,
        goal: &GoalSpec,
        ignores: &[String],
        spares: &[u32],
    ) -> Vec<u64> {
        let mut costs = Vec::new();
        for heuristic in [HeuristicKind::Hmax, HeuristicKind::Lmcut] {
            let config = SearchConfig {
                heuristic,
                relaxation_ignores: ignores.to_vec(),
                relaxation_spares: spares.to_vec(),
                ..SearchConfig::default()
            };
            match search(task, init, goal, &config).0 {
                Outcome::Solved { cost, .. } => costs.push(cost),
                other => panic!("{heuristic:?}: {other:?}"),
            }
        }
        let config = SearchConfig {
            relaxation_ignores: ignores.to_vec(),
            relaxation_spares: spares.to_vec(),
            ..SearchConfig::default()
        };
        match optimal_portfolio(task, init, goal, &config).0 {
            Outcome::Solved { cost, .. } => costs.push(cost),
            other => panic!("portfolio: {other:?}"),
        }
        costs
    }
    let check = |domain_src: &str, problem: &str, counters: &[&str]| {
        let (task, init, goal) = common::grounded_in(domain_src, problem);
        let (ignores, spares) = task.counter_predicates(&goal);
        assert_eq!(ignores, counters);
        for (pos, neg) in &goal.clauses {
            for &a in pos.iter().chain(neg) {
                for o in &task.atoms[a as usize].1 {
                    assert!(spares.binary_search(o).is_ok());
                }
            }
        }
        let exact = solve(&task, &init, &goal, &[], &[]);
        assert!(exact.windows(2).all(|w| w[0] == w[1]), "{exact:?}");
        assert_eq!(solve(&task, &init, &goal, &ignores, &spares), exact);
        // Without sparing the goal's objects: coarser still, and still optimal.
        assert_eq!(solve(&task, &init, &goal, &ignores, &[]), exact);
        exact[0]
    };

    let home_domain = foresight_planner::problem::HOME_DOMAIN;
    // Empty the table (a to the floor: 10 + 100 + 5 + 100), fetch b (20 + 100 + 20 + 100).
    assert_eq!(check(home_domain, FULL_TABLE, &["load"]), 455);
    let env = home::generate(5, HomeSettings { rooms: Some(3) }).unwrap();
    let state = states::random_state(&env, 2).unwrap();
    for t in env.tasks.tasks.iter().take(3) {
        let problem = problem_text(&env, &state, &t.task.id, &t.task.goal);
        check(domain_text(env.domain), &problem, &["load"]);
    }
    let env =
        restaurant::generate(3, RestaurantSettings::default(), LayoutSource::Procedural).unwrap();
    let state = states::random_state(&env, 1).unwrap();
    let t = &env.tasks.tasks[0].task;
    let problem = problem_text(&env, &state, &t.id, &t.goal);
    check(domain_text(env.domain), &problem, &[]);
}
