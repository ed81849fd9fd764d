//! Helpers shared by the end-to-end tests: run the real binary, find `../shared`.
#![allow(dead_code)]
use std::path::{Path, PathBuf};
use std::process::Output;

/// The repository root.
pub fn repo_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// `../shared/data` beside the repository (or `$FORESIGHT_SHARED/data`).
pub fn shared_data() -> PathBuf {
    std::env::var_os("FORESIGHT_SHARED")
        .map(PathBuf::from)
        .unwrap_or_else(|| repo_root().join("../shared"))
        .join("data")
}

/// Runs `foresight` with `args`.
pub fn foresight<I, S>(args: I) -> Output
where
    I: IntoIterator<Item = S>,
    S: AsRef<std::ffi::OsStr>,
{
    std::process::Command::new(env!("CARGO_BIN_EXE_foresight"))
        .args(args)
        .output()
        .expect("the foresight binary runs")
}

/// Runs `foresight` and insists it succeeds; returns stdout.
pub fn ok<I, S>(args: I) -> String
where
    I: IntoIterator<Item = S>,
    S: AsRef<std::ffi::OsStr>,
{
    let out = foresight(args);
    assert!(
        out.status.success(),
        "foresight failed ({:?}): {}",
        out.status.code(),
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).expect("utf-8 stdout")
}

/// Path as a string argument.
pub fn s(p: &Path) -> String {
    p.to_string_lossy().into_owned()
}

/// Parses JSON from a file.
pub fn json_file(p: &Path) -> serde_json::Value {
    serde_json::from_slice(&std::fs::read(p).unwrap()).unwrap()
}

/// Generates a restaurant with `seed` (and extra flags such as `--large`) into `out`.
pub fn generate_restaurant(out: &Path, seed: u64, extra: &[&str]) {
    let seed = seed.to_string();
    let out_s = s(out);
    let mut args = vec![
        "env",
        "generate",
        "--domain",
        "restaurant",
        "--seed",
        &seed,
        "--out",
        &out_s,
    ];
    args.extend_from_slice(extra);
    ok(&args);
}

/// Pids of the `foresight-worker` children of `parent`.
pub fn workers_of(parent: u32) -> Vec<u32> {
    let mut pids = Vec::new();
    for e in std::fs::read_dir("/proc").unwrap().flatten() {
        let Ok(pid) = e.file_name().to_string_lossy().parse::<u32>() else {
            continue;
        };
        let Ok(stat) = std::fs::read_to_string(e.path().join("stat")) else {
            continue;
        };
        let Some(close) = stat.rfind(')') else {
            continue;
        };
        let comm = &stat[stat.find('(').unwrap_or(0) + 1..close];
        let ppid: u32 = stat[close + 2..]
            .split_whitespace()
            .nth(1)
            .and_then(|p| p.parse().ok())
            .unwrap_or(0);
        if ppid == parent && comm.starts_with("foresight-work") {
            pids.push(pid);
        }
    }
    pids
}

pub fn kill9(pid: u32) {
    let _ = std::process::Command::new("kill")
        .args(["-9", &pid.to_string()])
        .status();
}
