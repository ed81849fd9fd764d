#!/usr/bin/env python3
"""Cross-check and benchmark foresight's planner against Fast Downward.

Generates a corpus of problems from both domains with the release `foresight` binary
(restaurants from the default size up to 30+ locations and 40+ objects, a 14-room home, a
ProcTHOR house), solves each with ours (A* + LM-cut, optimal) and with Fast Downward
(astar(lmcut()), astar(ff()), lama-first) under a time limit, validates every plan with our
validator, and prints a table plus a summary. Disagreements are flagged:
  MISMATCH  our optimum differs from FD's proven optimum (a bug in one of us)
  WORSE     our optimal cost exceeds some FD plan's cost (a bug in ours)
  INVALID   an FD plan fails our validator (a bug in one of us)
Usage: crosscheck_fd.py --fd PATH/fast-downward.py [--python PY] [--time-limit S] [--runs N]
                        [--quick] [--out DIR]
"""
import argparse
import json
import os
import pathlib
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = pathlib.Path(__file__).resolve().parent.parent
BIN = ROOT / "target" / "release" / "foresight"
SHARED = pathlib.Path(os.environ.get("FORESIGHT_SHARED", ROOT.parent / "shared"))

# (name, generate args or import path, state seed, tasks per type)
CORPUS = [
    ("restaurant-default", ["--domain", "restaurant", "--seed", "1"], 1),
    ("restaurant-large", ["--domain", "restaurant", "--seed", "2", "--large"], 1),
    ("restaurant-31loc", ["--domain", "restaurant", "--seed", "3", "--tables", "20", "--copies", "3", "--extra-categories", "16"], 1),
    ("home-14rooms", ["--domain", "home", "--seed", "1", "--rooms", "14"], 1),
    ("procthor-house_0", None, 1),
]


def run(cmd, timeout=None):
    t0 = time.perf_counter()
    try:
        p = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
        return p.returncode, p.stdout, p.stderr, time.perf_counter() - t0
    except subprocess.TimeoutExpired:
        return None, "", "timeout", time.perf_counter() - t0


def make_corpus(work, quick):
    problems = []
    for name, args, state_seed in CORPUS:
        env = work / f"{name}.json"
        if args is None:
            house = SHARED / "data" / "procthor" / "houses" / "house_0.json"
            rc, _, err, _ = run([str(BIN), "env", "import-procthor", str(house), "--out", str(env)])
        else:
            rc, _, err, _ = run([str(BIN), "env", "generate", *args, "--out", str(env)])
        if rc != 0:
            sys.exit(f"cannot make {name}: {err}")
        show = json.loads(run([str(BIN), "env", "show", str(env), "--json"])[1])
        tasks = json.loads(run([str(BIN), "tasks", str(env), "--json"])[1])["tasks"]
        by_type = {}
        for t in tasks:
            by_type.setdefault(t["task_type"], []).append(t["id"])
        per_type = 1 if quick or name.startswith("restaurant") else 3
        for kind in sorted(by_type):
            for tid in by_type[kind][:per_type]:
                d = work / f"{name}__{len(problems):03d}"
                rc, _, err, _ = run([str(BIN), "pddl", str(env), "--state-seed", str(state_seed), "--task", tid, "--out-dir", str(d)])
                if rc != 0:
                    sys.exit(f"cannot export {tid}: {err}")
                problems.append({"env": name, "task": tid, "kind": kind, "dir": d,
                                 "locations": show["locations"], "objects": show["objects"]})
            if quick and name.startswith("home"):
                break
    return problems


def ours(p, limit, runs):
    d = p["dir"]
    times, result = [], None
    for _ in range(runs):
        rc, out, err, wall = run([str(BIN), "plan", str(d / "domain.pddl"), str(d / "problem.pddl"),
                                  "--timeout", str(limit), "--json", "--plan-out", str(d / "ours.plan")], timeout=limit + 60)
        if rc not in (0, 10, 20, 21):
            return {"status": f"error {rc}: {err.strip()[:80]}"}
        result = json.loads(out)
        # Grounding and the operator index: per-environment work a sweep does once.
        stats = result["stats"]
        times.append((wall, stats["search_ms"], stats["ground_ms"] + stats.get("index_ms", 0.0)))
    wall = statistics.median(t[0] for t in times)
    return {"status": result["outcome"], "cost": result.get("cost"), "wall": wall,
            "search_ms": statistics.median(t[1] for t in times),
            "ground_ms": statistics.median(t[2] for t in times), "expanded": result["stats"]["expanded"]}


def fd(p, config, limit, python, fd_path):
    d = p["dir"]
    plan = d / f"fd-{config.replace('(', '_').replace(')', '').replace(',', '_')}.plan"
    sas = d / f"{plan.name}.sas"
    if config == "lama-first":
        cmd = [python, fd_path, "--alias", "lama-first"]
    else:
        cmd = [python, fd_path]
    cmd += ["--overall-time-limit", f"{limit}s", "--plan-file", str(plan), "--sas-file", str(sas),
            str(d / "domain.pddl"), str(d / "problem.pddl")]
    if config != "lama-first":
        cmd += ["--search", config]
    rc, out, err, wall = run(cmd, timeout=limit + 60)
    if not plan.exists():
        return {"status": "timeout" if rc in (None, 23, 24) or "time limit" in out.lower() else f"fail {rc}", "wall": wall}
    cost = None
    for line in plan.read_text().splitlines():
        if line.startswith("; cost ="):
            cost = int(line.split("=")[1].split()[0])
    vrc, vout, verr, _ = run([str(BIN), "validate", str(d / "domain.pddl"), str(d / "problem.pddl"), str(plan)])
    return {"status": "solved", "cost": cost, "wall": wall, "valid": vrc == 0, "why": verr.strip()[:120]}


def fmt(r, key="wall"):
    if r.get("status") != "solved":
        return f"{r.get('status', '?'):>8} {'':>8}"
    t = r[key]
    return f"{r['cost']:>8} {t * 1000 if key == 'wall' else t:>7.0f}ms"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--fd", required=True)
    ap.add_argument("--python", default=sys.executable)
    ap.add_argument("--time-limit", type=int, default=10)
    ap.add_argument("--runs", type=int, default=1)
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--out", default=None)
    a = ap.parse_args()
    work = pathlib.Path(a.out) if a.out else pathlib.Path(tempfile.mkdtemp(prefix="crosscheck-"))
    work.mkdir(parents=True, exist_ok=True)
    problems = make_corpus(work, a.quick)
    configs = ["astar(lmcut())", "astar(ff())", "lama-first"]
    rows, flags = [], []
    print(f"{len(problems)} problems, time limit {a.time_limit}s, ours median of {a.runs} run(s); work dir {work}")
    header = f"{'problem':<52} {'loc':>3} {'obj':>3} | {'ours':>8} {'search':>9} {'ground':>7} | " + " | ".join(f"{c:>17}" for c in configs) + " | check"
    print(header)
    print("-" * len(header))
    for p in problems:
        o = ours(p, a.time_limit, a.runs)
        f = {c: fd(p, c, a.time_limit, a.python, a.fd) for c in configs}
        check = []
        if o["status"] == "solved" and f["astar(lmcut())"]["status"] == "solved" and o["cost"] != f["astar(lmcut())"]["cost"]:
            check.append("MISMATCH")
        if o["status"] == "solved":
            for c in configs:
                if f[c]["status"] == "solved" and f[c]["cost"] < o["cost"]:
                    check.append(f"WORSE-than-{c}")
        for c in configs:
            if f[c]["status"] == "solved" and not f[c]["valid"]:
                check.append(f"INVALID-{c}: {f[c]['why']}")
        flags.extend(check)
        ours_cell = fmt(o, "search_ms") if o["status"] == "solved" else f"{o['status']:>8} {'':>9}"
        ground = f"{o.get('ground_ms', 0):>5.0f}ms"
        name = f"{p['env']} {p['task']}"[:52]
        print(f"{name:<52} {p['locations']:>3} {p['objects']:>3} | {ours_cell} {ground} | " + " | ".join(fmt(f[c]) for c in configs) + " | " + (",".join(check) or "ok"))
        rows.append((p, o, f))
    print()
    n = len(rows)
    print(f"solved: ours {sum(o['status'] == 'solved' for _, o, _ in rows)}/{n}; " + "; ".join(
        f"FD {c} {sum(f[c]['status'] == 'solved' for _, _, f in rows)}/{n}" for c in configs))
    both = [(f"{p['env']} {p['task']}", o, f["astar(ff())"]) for p, o, f in rows
            if o["status"] == "solved" and f["astar(ff())"]["status"] == "solved"]
    if both:
        ratios = sorted((ff["wall"] / o["wall"], name) for name, o, ff in both)
        values = [r for r, _ in ratios]
        print(f"FD astar(ff()) wall / ours wall where both solve ({len(both)}): median {statistics.median(values):.1f}x, "
              f"min {min(values):.1f}x, at least 100x on {sum(r >= 100 for r in values)}")
        for r, name in ratios:
            if r < 100:
                print(f"  under 100x: {r:6.1f}x {name}")
    lm = [(o, f["astar(lmcut())"]) for _, o, f in rows if o["status"] == "solved" and f["astar(lmcut())"]["status"] == "solved"]
    if lm:
        ratios = [x["wall"] / o["wall"] for o, x in lm]
        print(f"FD astar(lmcut()) wall / ours wall where both solve ({len(lm)}): median {statistics.median(ratios):.1f}x, min {min(ratios):.1f}x")
    for env in sorted({p["env"] for p, _, _ in rows}):
        s = [o["search_ms"] for p, o, _ in rows if p["env"] == env and o["status"] == "solved"]
        if s:
            print(f"ours on {env}: median search {statistics.median(s):.1f} ms over {len(s)} solved")
    print("disagreements: " + (", ".join(flags) if flags else "none"))
    return 1 if any(f.startswith(("MISMATCH", "WORSE", "INVALID")) for f in flags) else 0


if __name__ == "__main__":
    sys.exit(main())
