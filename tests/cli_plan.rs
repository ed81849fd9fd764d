//! End-to-end: `foresight pddl`, `plan` and `validate`, with their exit codes.
mod common;
use common::*;

fn code(args: &[String]) -> (Option<i32>, String) {
    let o = foresight(args);
    (
        o.status.code(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

#[test]
fn export_plan_validate_round_trip() {
    let dir = tempfile::tempdir().unwrap();
    let env = dir.path().join("r.json");
    generate_restaurant(&env, 3, &[]);
    let tasks: serde_json::Value =
        serde_json::from_str(&ok(["tasks", &s(&env), "--json"])).unwrap();
    let pick = |kind: &str| {
        tasks["tasks"]
            .as_array()
            .unwrap()
            .iter()
            .find(|t| t["task_type"] == kind)
            .unwrap()["id"]
            .as_str()
            .unwrap()
            .to_string()
    };
    for kind in ["pick-place", "serve-water", "clear-surface", "clean"] {
        let id = pick(kind);
        let out = dir.path().join(kind);
        ok([
            "pddl",
            &s(&env),
            "--state-seed",
            "4",
            "--task",
            &id,
            "--out-dir",
            &s(&out),
        ]);
        let (d, p, plan) = (
            out.join("domain.pddl"),
            out.join("problem.pddl"),
            out.join("sas_plan"),
        );
        let printed = ok(["plan", &s(&d), &s(&p), "--plan-out", &s(&plan)]);
        assert_eq!(printed, std::fs::read_to_string(&plan).unwrap());
        let last = printed.lines().last().unwrap();
        assert!(
            last.starts_with("; cost = ") && last.ends_with(" (general cost)"),
            "{last}"
        );
        let cost: u64 = last["; cost = ".len()..last.len() - " (general cost)".len()]
            .parse()
            .unwrap();
        assert!(ok(["validate", &s(&d), &s(&p), &s(&plan)]).contains(&format!("cost {cost}")));
        // The optimal default never costs more than greedy FF.
        let greedy: serde_json::Value = serde_json::from_str(&ok([
            "plan",
            &s(&d),
            &s(&p),
            "--search",
            "gbfs",
            "--heuristic",
            "ff",
            "--json",
        ]))
        .unwrap();
        assert!(greedy["cost"].as_u64().unwrap() >= cost, "{kind}");
        let optimal: serde_json::Value =
            serde_json::from_str(&ok(["plan", &s(&d), &s(&p), "--json"])).unwrap();
        assert_eq!(optimal["optimal"], true);
        assert_eq!(optimal["cost"].as_u64().unwrap(), cost);
        // The state-equation heuristics are admissible: the same optimum, plans that validate.
        for heuristic in ["lmcut-seq", "opcount"] {
            let out = dir.path().join(format!("{kind}-{heuristic}.plan"));
            let j: serde_json::Value = serde_json::from_str(&ok([
                "plan",
                &s(&d),
                &s(&p),
                "--heuristic",
                heuristic,
                "--plan-out",
                &s(&out),
                "--json",
            ]))
            .unwrap();
            assert_eq!(j["optimal"], true, "{kind} {heuristic}");
            assert_eq!(j["cost"].as_u64().unwrap(), cost, "{kind} {heuristic}");
            assert!(ok(["validate", &s(&d), &s(&p), &s(&out)]).contains(&format!("cost {cost}")));
        }
        // Grounding and the shared operator index are timed apart from the search.
        for key in ["parse_ms", "ground_ms", "index_ms", "search_ms"] {
            assert!(optimal["stats"][key].as_f64().unwrap() >= 0.0, "{key}");
        }
    }
}

#[test]
fn exit_codes_for_unsolvable_timeout_bad_input_and_invalid_plans() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().join("d.pddl");
    std::fs::write(
        &d,
        "(define (domain sw) (:requirements :strips :negative-preconditions)
           (:predicates (on) (broken))
           (:action flip :parameters () :precondition (not (broken)) :effect (on)))",
    )
    .unwrap();
    let unsolvable = dir.path().join("u.pddl");
    std::fs::write(
        &unsolvable,
        "(define (problem u) (:domain sw) (:init (broken)) (:goal (on)))",
    )
    .unwrap();
    let (c, e) = code(&["plan".into(), s(&d), s(&unsolvable)]);
    assert_eq!(c, Some(10), "{e}");
    let solvable = dir.path().join("s.pddl");
    std::fs::write(
        &solvable,
        "(define (problem s) (:domain sw) (:init) (:goal (on)))",
    )
    .unwrap();
    assert_eq!(
        ok(["plan", &s(&d), &s(&solvable)]),
        "(flip)\n; cost = 1 (unit cost)\n"
    );
    let (c, _) = code(&[
        "plan".into(),
        s(&d),
        s(&solvable),
        "--timeout".into(),
        "0.0000001".into(),
    ]);
    assert_eq!(c, Some(20));
    let (c, e) = code(&[
        "plan".into(),
        s(&d),
        s(&solvable),
        "--max-expansions".into(),
        "0".into(),
    ]);
    assert_eq!(c, Some(21), "{e}");
    let truncated = dir.path().join("t.pddl");
    std::fs::write(
        &truncated,
        "(define (problem s) (:domain sw)\n (:init) (:goal (on)",
    )
    .unwrap();
    let (c, e) = code(&["plan".into(), s(&d), s(&truncated)]);
    assert_eq!(c, Some(30));
    assert!(
        e.contains("t.pddl:2:10:") && e.contains("never closed"),
        "{e}"
    );
    let bad_domain = dir.path().join("bd.pddl");
    std::fs::write(
        &bad_domain,
        "(define (domain sw)\n  (:predicates (on))\n  (:action a :parameters () :effect (of)))",
    )
    .unwrap();
    let (c, e) = code(&["plan".into(), s(&bad_domain), s(&solvable)]);
    assert_eq!(c, Some(30));
    assert!(
        e.contains("bd.pddl:3:") && e.contains("undeclared predicate `of`"),
        "{e}"
    );
    let plan = dir.path().join("plan");
    std::fs::write(&plan, "(flip)\n(flip)\n; cost = 2 (unit cost)\n").unwrap();
    assert!(ok(["validate", &s(&d), &s(&solvable), &s(&plan)]).contains("2 steps"));
    let (c, e) = code(&["validate".into(), s(&d), s(&unsolvable), s(&plan)]);
    assert_eq!(c, Some(11));
    assert!(
        e.contains("step 1 (line 1) (flip): precondition does not hold"),
        "{e}"
    );
    let (c, _) = code(&[
        "plan".into(),
        s(&d),
        s(&solvable),
        "--search".into(),
        "wastar".into(),
        "--weight".into(),
        "0.5".into(),
    ]);
    assert_eq!(c, Some(2));
}

/// Regression: weighted A* reopens states; the reported cost must be the plan's own cost, not
/// a stale g (this restaurant, state and task gave 2656 for a plan costing 2655).
#[test]
fn weighted_astar_reports_the_cost_of_the_plan_it_prints() {
    let dir = tempfile::tempdir().unwrap();
    let env = dir.path().join("r.json");
    let layouts = shared_data().join("restaurant/layouts.json");
    generate_restaurant(&env, 15029273285042367968, &["--layouts", &s(&layouts)]);
    ok([
        "pddl",
        &s(&env),
        "--state-seed",
        "5859073656268927874",
        "--task",
        "serve-coffee/mug|1/servingtable|1",
        "--out-dir",
        &s(dir.path()),
    ]);
    let (domain, problem) = (
        dir.path().join("domain.pddl"),
        dir.path().join("problem.pddl"),
    );
    let plan = dir.path().join("plan.txt");
    let out = ok([
        "plan",
        &s(&domain),
        &s(&problem),
        "--search",
        "wastar",
        "--heuristic",
        "ff",
        "--json",
        "--plan-out",
        &s(&plan),
    ]);
    let v: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
    let checked = ok(["validate", &s(&domain), &s(&problem), &s(&plan)]);
    let cost = v["cost"].as_u64().unwrap();
    assert!(
        checked.contains(&format!("cost {cost}")),
        "plan reports {cost}, the validator says: {checked}"
    );
}
