//! End-to-end: `foresight env ...`, `tasks` and `graph` on real files.
mod common;
use common::*;
use std::io::Write;

#[test]
fn same_seed_gives_byte_identical_files() {
    let dir = tempfile::tempdir().unwrap();
    for (domain, extra) in [("restaurant", vec![]), ("home", vec!["--rooms", "9"])] {
        let a = dir.path().join(format!("{domain}-a.json"));
        let b = dir.path().join(format!("{domain}-b.json"));
        let c = dir.path().join(format!("{domain}-c.json"));
        for (out, seed) in [(&a, "7"), (&b, "7"), (&c, "8")] {
            let mut args = vec![
                "env", "generate", "--domain", domain, "--seed", seed, "--out",
            ];
            let out_s = s(out);
            args.push(&out_s);
            args.extend(extra.iter().copied());
            ok(&args);
        }
        let (ba, bb, bc) = (
            std::fs::read(&a).unwrap(),
            std::fs::read(&b).unwrap(),
            std::fs::read(&c).unwrap(),
        );
        assert_eq!(ba, bb, "{domain}: same seed, different bytes");
        assert_ne!(ba, bc, "{domain}: different seeds, same bytes");
        // Renders are deterministic too.
        let (pa, pb) = (dir.path().join("a.png"), dir.path().join("b.png"));
        ok(["env", "render", &s(&a), "--out", &s(&pa)]);
        ok(["env", "render", &s(&b), "--out", &s(&pb)]);
        assert_eq!(std::fs::read(&pa).unwrap(), std::fs::read(&pb).unwrap());
    }
}

#[test]
fn show_json_reports_counts_of_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("nested/dir/h.json");
    ok([
        "env",
        "generate",
        "--domain",
        "home",
        "--seed",
        "3",
        "--rooms",
        "14",
        "--out",
        &s(&f),
    ]);
    let env = json_file(&f);
    let shown: serde_json::Value =
        serde_json::from_str(&ok(["env", "show", &s(&f), "--json"])).unwrap();
    assert_eq!(shown["domain"], "home");
    for key in ["rooms", "containers", "objects"] {
        assert_eq!(
            shown[key].as_u64().unwrap() as usize,
            env[key].as_array().unwrap().len(),
            "{key}"
        );
    }
    assert_eq!(shown["rooms"], 14);
    let tasks = shown["tasks"].as_u64().unwrap();
    assert_eq!(
        tasks as usize,
        env["tasks"]["tasks"].as_array().unwrap().len()
    );
    assert!((50..=200).contains(&tasks), "{tasks} tasks");
    assert_eq!(env["schema_version"], 1);
}

#[test]
fn tasks_json_is_a_distribution() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("r.json");
    generate_restaurant(&f, 2, &[]);
    let doc: serde_json::Value = serde_json::from_str(&ok(["tasks", &s(&f), "--json"])).unwrap();
    let tasks = doc["tasks"].as_array().unwrap();
    assert!((50..=100).contains(&tasks.len()));
    let total: f64 = tasks
        .iter()
        .map(|t| t["probability"].as_f64().unwrap())
        .sum();
    assert!((total - 1.0).abs() < 1e-9);
    let water = tasks
        .iter()
        .find(|t| t["task_type"] == "serve-water")
        .unwrap();
    let pick = tasks
        .iter()
        .find(|t| t["task_type"] == "pick-place")
        .unwrap();
    assert_eq!(
        water["weight"].as_f64().unwrap(),
        10.0 * pick["weight"].as_f64().unwrap()
    );
    let table = ok(["tasks", &s(&f)]);
    assert!(table.lines().count() > tasks.len());
}

#[test]
fn graph_has_every_entity_and_symmetric_edges() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("r.json");
    generate_restaurant(&f, 5, &["--large"]);
    let env = json_file(&f);
    let out = ok(["graph", &s(&f), "--state-seed", "11", "--json"]);
    assert_eq!(out, ok(["graph", &s(&f), "--state-seed", "11", "--json"]));
    assert_ne!(out, ok(["graph", &s(&f), "--state-seed", "12", "--json"]));
    let g: serde_json::Value = serde_json::from_str(&out).unwrap();
    let nodes = g["nodes"].as_array().unwrap();
    let n = |k: &str| env[k].as_array().unwrap().len();
    assert_eq!(
        nodes.len(),
        1 + n("rooms") + n("containers") + n("objects") + 1
    );
    assert_eq!(g["attribute_names"].as_array().unwrap().len(), 10);
    let edges = g["edges"].as_array().unwrap();
    let mut pairs = std::collections::BTreeSet::new();
    for e in edges {
        let d = e["distance"].as_f64().unwrap();
        assert!(d > 0.0 && d <= 1.0, "edge attribute {d}");
        pairs.insert((e["source"].as_u64().unwrap(), e["target"].as_u64().unwrap()));
    }
    for &(a, b) in &pairs {
        assert!(pairs.contains(&(b, a)), "edge {a}->{b} has no reverse");
    }
    // Every object hangs off exactly one container (nobody holds anything in a random state).
    let kinds: Vec<&str> = nodes.iter().map(|n| n["kind"].as_str().unwrap()).collect();
    for (i, k) in kinds.iter().enumerate() {
        if *k == "object" {
            let parents = edges
                .iter()
                .filter(|e| {
                    e["target"] == i && kinds[e["source"].as_u64().unwrap() as usize] == "container"
                })
                .count();
            assert_eq!(parents, 1);
        }
    }
}

#[test]
fn layouts_file_rooms_come_from_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("r.json");
    let layouts = shared_data().join("restaurant/layouts.json");
    ok([
        "env",
        "generate",
        "--domain",
        "restaurant",
        "--seed",
        "4",
        "--layouts",
        &s(&layouts),
        "--out",
        &s(&f),
    ]);
    let env = json_file(&f);
    let index = env["source"]["index"].as_u64().unwrap() as usize;
    let raw = json_file(&layouts);
    for (r, room) in env["rooms"].as_array().unwrap().iter().enumerate() {
        let want = raw[index][r].as_array().unwrap();
        let got = room["polygon"].as_array().unwrap();
        assert_eq!(want.len(), got.len());
        for (w, g) in want.iter().zip(got) {
            assert_eq!(w["x"], g["x"]);
            assert_eq!(w["z"], g["y"]);
        }
    }
}

#[test]
fn render_png_svg_and_path() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("r.json");
    generate_restaurant(&f, 1, &[]);
    let png = dir.path().join("map.png");
    ok([
        "env",
        "render",
        &s(&f),
        "--out",
        &s(&png),
        "--path",
        "start,fountain|0,servingtable|2",
    ]);
    let bytes = std::fs::read(&png).unwrap();
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    let w = u32::from_be_bytes(bytes[16..20].try_into().unwrap());
    let h = u32::from_be_bytes(bytes[20..24].try_into().unwrap());
    assert!(w >= 560 && h >= 300, "{w}×{h}");
    let svg = dir.path().join("map.svg");
    ok([
        "env",
        "render",
        &s(&f),
        "--out",
        &s(&svg),
        "--path",
        "start,fountain|0",
    ]);
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.starts_with("<svg"));
    for needle in ["fountain|0", "servingtable|3", "robot start", "<polyline"] {
        assert!(text.contains(needle), "svg lacks {needle}");
    }
}

#[test]
fn procthor_jsonl_gz_index_matches_the_single_file() {
    let dir = tempfile::tempdir().unwrap();
    let houses = shared_data().join("procthor/houses");
    let gz = dir.path().join("houses.jsonl.gz");
    let mut enc = flate2::write::GzEncoder::new(
        std::fs::File::create(&gz).unwrap(),
        flate2::Compression::fast(),
    );
    for i in 0..4 {
        let v = json_file(&houses.join(format!("house_{i}.json")));
        writeln!(enc, "{}", serde_json::to_string(&v).unwrap()).unwrap();
    }
    enc.finish().unwrap();
    let (a, b) = (dir.path().join("a.json"), dir.path().join("b.json"));
    ok([
        "env",
        "import-procthor",
        &s(&houses.join("house_2.json")),
        "--out",
        &s(&a),
    ]);
    ok([
        "env",
        "import-procthor",
        &s(&gz),
        "--index",
        "2",
        "--out",
        &s(&b),
    ]);
    let (mut ea, mut eb) = (json_file(&a), json_file(&b));
    for e in [&mut ea, &mut eb] {
        e.as_object_mut().unwrap().remove("source");
        e.as_object_mut().unwrap().remove("id");
        e["tasks"].as_object_mut().unwrap().remove("tasks");
    }
    assert_eq!(ea, eb);
    let out = foresight([
        "env",
        "import-procthor",
        &s(&gz),
        "--index",
        "9",
        "--out",
        &s(&dir.path().join("c.json")),
    ]);
    assert_eq!(out.status.code(), Some(30));
    assert!(String::from_utf8_lossy(&out.stderr).contains("holds 4 houses"));
}
