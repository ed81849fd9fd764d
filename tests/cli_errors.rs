//! End-to-end: bad input gives a clear error naming the file, a distinct non-zero exit code,
//! and no output file (partial or otherwise).
mod common;
use common::*;

fn stderr(o: &std::process::Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn truncated_environment_is_named_and_nothing_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("r.json");
    generate_restaurant(&f, 1, &[]);
    let bytes = std::fs::read(&f).unwrap();
    let cut = dir.path().join("cut.json");
    std::fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
    let png = dir.path().join("map.png");
    for args in [
        vec!["env".to_string(), "show".into(), s(&cut), "--json".into()],
        vec![
            "env".into(),
            "render".into(),
            s(&cut),
            "--out".into(),
            s(&png),
        ],
        vec!["tasks".into(), s(&cut)],
        vec!["graph".into(), s(&cut), "--json".into()],
    ] {
        let o = foresight(&args);
        assert_eq!(o.status.code(), Some(30), "{args:?}: {}", stderr(&o));
        let e = stderr(&o);
        assert!(e.contains("cut.json") && e.contains("truncated"), "{e}");
        assert!(o.stdout.is_empty());
    }
    assert!(!png.exists());
}

#[test]
fn inconsistent_environment_is_rejected() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("r.json");
    generate_restaurant(&f, 1, &[]);
    let mut v = json_file(&f);
    v["move_costs"]["costs"][1] = serde_json::json!(12345);
    let bad = dir.path().join("asym.json");
    std::fs::write(&bad, serde_json::to_vec(&v).unwrap()).unwrap();
    let o = foresight(["env", "show", &s(&bad)]);
    assert_eq!(o.status.code(), Some(30));
    assert!(
        stderr(&o).contains("asym.json") && stderr(&o).contains("symmetric"),
        "{}",
        stderr(&o)
    );

    let mut v = json_file(&f);
    v["schema_version"] = serde_json::json!(99);
    std::fs::write(&bad, serde_json::to_vec(&v).unwrap()).unwrap();
    let o = foresight(["env", "show", &s(&bad)]);
    assert_eq!(o.status.code(), Some(30));
    assert!(stderr(&o).contains("schema_version 99"), "{}", stderr(&o));

    let mut v = json_file(&f);
    v["surprise"] = serde_json::json!(true);
    std::fs::write(&bad, serde_json::to_vec(&v).unwrap()).unwrap();
    let o = foresight(["env", "show", &s(&bad)]);
    assert_eq!(o.status.code(), Some(30));
    assert!(
        stderr(&o).contains("unknown field `surprise`"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn missing_and_malformed_inputs() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o.json");
    let o = foresight(["env", "show", "/nonexistent/e.json"]);
    assert_eq!(o.status.code(), Some(30));
    assert!(stderr(&o).contains("/nonexistent/e.json"));

    let layouts = dir.path().join("layouts.json");
    std::fs::write(&layouts, r#"[[[{"x": 0, "y": 0, "z": 0}]]]"#).unwrap();
    let o = foresight([
        "env",
        "generate",
        "--domain",
        "restaurant",
        "--seed",
        "1",
        "--layouts",
        &s(&layouts),
        "--out",
        &s(&out),
    ]);
    assert_eq!(o.status.code(), Some(30), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("layouts.json") && stderr(&o).contains("layout 0"),
        "{}",
        stderr(&o)
    );

    let house = dir.path().join("house.json");
    std::fs::write(&house, r#"{"rooms": [], "objects": "#).unwrap();
    let o = foresight(["env", "import-procthor", &s(&house), "--out", &s(&out)]);
    assert_eq!(o.status.code(), Some(30));
    assert!(stderr(&o).contains("house.json"), "{}", stderr(&o));
    assert!(!out.exists());
}

#[test]
fn layouts_too_small_to_furnish_fail_without_output() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o.json");
    let layouts = dir.path().join("tiny.json");
    let sq = |x0: f64| serde_json::json!([{"x": x0, "y": 0, "z": 0.0}, {"x": x0 + 1.5, "y": 0, "z": 0.0}, {"x": x0 + 1.5, "y": 0, "z": 1.5}, {"x": x0, "y": 0, "z": 1.5}]);
    std::fs::write(
        &layouts,
        serde_json::to_vec(&serde_json::json!([[sq(0.0), sq(1.5)]])).unwrap(),
    )
    .unwrap();
    let o = foresight([
        "env",
        "generate",
        "--domain",
        "restaurant",
        "--seed",
        "1",
        "--layouts",
        &s(&layouts),
        "--out",
        &s(&out),
    ]);
    assert_eq!(o.status.code(), Some(31), "{}", stderr(&o));
    assert!(stderr(&o).contains("cannot"), "{}", stderr(&o));
    assert!(!out.exists());
    assert_eq!(
        std::fs::read_dir(dir.path()).unwrap().count(),
        1,
        "a temporary file was left behind"
    );
}

#[test]
fn bad_flags_are_usage_errors() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o.json");
    for args in [
        vec![
            "env", "generate", "--domain", "home", "--seed", "1", "--rooms", "15",
        ],
        vec!["env", "generate", "--domain", "castle", "--seed", "1"],
        vec!["env", "generate", "--domain", "restaurant", "--seed", "x"],
        vec![
            "env",
            "generate",
            "--domain",
            "restaurant",
            "--seed",
            "1",
            "--rooms",
            "3",
        ],
        vec![
            "env", "generate", "--domain", "home", "--seed", "1", "--tables", "3",
        ],
    ] {
        let mut a: Vec<String> = args.iter().map(|s| s.to_string()).collect();
        a.extend(["--out".to_string(), s(&out)]);
        let o = foresight(&a);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
    }
    assert!(!out.exists());
    let f = dir.path().join("r.json");
    generate_restaurant(&f, 1, &[]);
    let o = foresight([
        "env",
        "render",
        &s(&f),
        "--out",
        &s(&dir.path().join("m.png")),
        "--path",
        "start,nowhere|9",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("nowhere|9"));
}
