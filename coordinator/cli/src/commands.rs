//! Validating command-line input and running each command; failures carry their exit code.
use crate::cli::{Cli, Command, DomainArg, EnvCommand, GenerateArgs};
use anyhow::{anyhow, Context};
use foresight_render::{render_map, Format};
use foresight_schema::{Environment, Location, State};
use foresight_world::restaurant::{self, LayoutSource, RestaurantSettings};
use foresight_world::{home, load_environment, procthor, scene_graph, states, WorldError};
use std::io::Write;
use std::path::Path;

/// Exit codes, in bands shared by every foresight command (documented in the README).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ExitCode {
    /// A command-line flag is invalid or inconsistent (clap's own errors also exit 2).
    Usage = 2,
    /// The planning problem has no solution.
    Unsolvable = 10,
    /// The plan given to `validate` is not a valid plan.
    InvalidPlan = 11,
    /// The planner's time limit passed.
    Timeout = 20,
    /// The planner's expansion or memory limit was reached.
    ResourceLimit = 21,
    /// An input file is missing, unreadable, malformed or inconsistent.
    BadInput = 30,
    /// The environment could not be built (an unreachable location, a layout that cannot fit).
    Generation = 31,
    /// An output could not be written.
    Output = 32,
    /// A sweep ran to the end but some jobs or states failed (listed in its manifest), or a
    /// replay found plans that do not validate.
    PartialFailure = 40,
    /// The planner worker processes could not be started or kept running.
    Worker = 41,
}

impl From<ExitCode> for i32 {
    fn from(c: ExitCode) -> i32 {
        c as i32
    }
}

/// A failed command: what went wrong and the exit code that says so.
pub struct Failure {
    /// The exit code.
    pub code: ExitCode,
    /// The message chain.
    pub error: anyhow::Error,
}

pub(crate) fn fail(code: ExitCode, error: impl Into<anyhow::Error>) -> Failure {
    Failure {
        code,
        error: error.into(),
    }
}

/// Maps a world error to its exit code.
/// The `foresight-worker` executable sweeps and evaluations run their jobs on, or the
/// failure (exit 41) saying it is missing.
pub fn worker_exe() -> Result<std::path::PathBuf, Failure> {
    let exe = foresight_sweep::run::default_worker_exe();
    if exe.is_file() {
        return Ok(exe);
    }
    Err(fail(
        ExitCode::Worker,
        anyhow!(
            "worker executable {} not found (build the workspace, or set FORESIGHT_WORKER)",
            exe.display()
        ),
    ))
}

fn world(e: WorldError) -> Failure {
    let code = match &e {
        WorldError::BadInput { .. } | WorldError::Schema(_) => ExitCode::BadInput,
        WorldError::Unreachable { .. } | WorldError::Generation(_) => ExitCode::Generation,
    };
    fail(code, e)
}

pub(crate) type Outcome = Result<(), Failure>;

/// Runs a parsed command line.
pub fn run(cli: Cli) -> Outcome {
    match cli.command {
        Command::Env(EnvCommand::Generate(args)) => generate(args),
        Command::Env(EnvCommand::ImportProcthor {
            house,
            index,
            task_seed,
            out,
        }) => {
            let (env, report) = procthor::import(&house, index, task_seed).map_err(world)?;
            for (asset, n) in &report.unknown {
                tracing::warn!(
                    "{}: unknown asset type {asset} ({n}×) skipped",
                    house.display()
                );
            }
            if !report.unknown.is_empty() {
                eprintln!(
                    "{}: skipped {} unknown asset type(s): {}",
                    house.display(),
                    report.unknown.len(),
                    report
                        .unknown
                        .keys()
                        .cloned()
                        .collect::<Vec<_>>()
                        .join(", ")
                );
            }
            write_env(&out, &env)
        }
        Command::Env(EnvCommand::Show { file, json }) => show(&file, json),
        Command::Env(EnvCommand::Render {
            file,
            out,
            state_seed,
            path,
        }) => render(&file, &out, state_seed, &path),
        Command::Tasks { file, json } => tasks(&file, json),
        Command::Plan(args) => crate::planning::plan(args),
        Command::Sweep(args) => crate::sweeping::sweep(args),
        Command::Eval(args) => crate::evaluating::eval(args),
        Command::Replay {
            logs,
            validate,
            to_parquet,
            json,
        } => crate::sweeping::replay(&logs, validate, to_parquet.as_deref(), json),
        Command::Manifest(crate::cli::ManifestCommand::Merge { dirs, out }) => {
            crate::sweeping::merge(&dirs, &out)
        }
        Command::Validate {
            domain,
            problem,
            plan,
        } => crate::planning::validate(&domain, &problem, &plan),
        Command::Pddl {
            file,
            state_seed,
            task,
            out_dir,
        } => {
            let env = load(&file)?;
            let state = state_of(&env, state_seed)?;
            crate::planning::pddl(&env, &state, &task, &out_dir)
        }
        Command::Graph {
            file,
            state_seed,
            json,
        } => graph(&file, state_seed, json),
    }
}

fn generate(a: GenerateArgs) -> Outcome {
    let env = match a.domain {
        DomainArg::Restaurant => {
            if a.rooms.is_some() {
                return Err(fail(
                    ExitCode::Usage,
                    anyhow!("--rooms applies to homes; restaurants have two rooms"),
                ));
            }
            let base = if a.large {
                RestaurantSettings::large()
            } else {
                RestaurantSettings::default()
            };
            let settings = RestaurantSettings {
                serving_tables: a.tables.unwrap_or(base.serving_tables),
                copies: a.copies.unwrap_or(base.copies),
                extra_categories: a.extra_categories.unwrap_or(base.extra_categories),
            };
            match &a.layouts {
                Some(path) => {
                    let layouts = restaurant::load_layouts(path).map_err(world)?;
                    let shown = path.to_string_lossy();
                    restaurant::generate(
                        a.seed,
                        settings,
                        LayoutSource::File {
                            path: &shown,
                            layouts: &layouts,
                        },
                    )
                }
                None => restaurant::generate(a.seed, settings, LayoutSource::Procedural),
            }
            .map_err(world)?
        }
        DomainArg::Home => {
            if a.layouts.is_some()
                || a.tables.is_some()
                || a.copies.is_some()
                || a.extra_categories.is_some()
                || a.large
            {
                return Err(fail(
                    ExitCode::Usage,
                    anyhow!("--layouts, --tables, --copies, --extra-categories and --large apply to restaurants"),
                ));
            }
            home::generate(a.seed, home::HomeSettings { rooms: a.rooms }).map_err(world)?
        }
    };
    write_env(&a.out, &env)
}

pub(crate) fn ensure_parent(path: &Path) -> Outcome {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)
            .with_context(|| format!("cannot create directory {}", dir.display()))
            .map_err(|e| fail(ExitCode::Output, e))?;
    }
    Ok(())
}

fn write_env(out: &Path, env: &Environment) -> Outcome {
    ensure_parent(out)?;
    foresight_schema::write_json_file_atomic(out, env).map_err(|e| fail(ExitCode::Output, e))?;
    eprintln!(
        "wrote {}: {} rooms, {} containers, {} objects, {} tasks",
        out.display(),
        env.rooms.len(),
        env.containers.len(),
        env.objects.len(),
        env.tasks.tasks.len()
    );
    Ok(())
}

fn load(path: &Path) -> Result<Environment, Failure> {
    load_environment(path).map_err(world)
}

pub(crate) fn print(text: &str) -> Outcome {
    let mut out = std::io::stdout().lock();
    out.write_all(text.as_bytes())
        .and_then(|_| out.flush())
        .map_err(|e| fail(ExitCode::Output, anyhow!("cannot write to stdout: {e}")))
}

fn show(path: &Path, json: bool) -> Outcome {
    let env = load(path)?;
    let max_cost = env.move_costs.costs.iter().copied().max().unwrap_or(0);
    let summary = serde_json::json!({
        "id": env.id,
        "domain": env.domain.as_str(),
        "rooms": env.rooms.len(),
        "doors": env.doors.len(),
        "containers": env.containers.len(),
        "objects": env.objects.len(),
        "tasks": env.tasks.tasks.len(),
        "locations": env.move_costs.size,
        "grid": {"width": env.grid.width, "height": env.grid.height, "cell_size": env.grid.cell_size},
        "max_move_cost": max_cost,
    });
    if json {
        return print(&format!("{summary}\n"));
    }
    let mut s = format!(
        "{} ({})\n  rooms       {}\n  doors       {}\n  containers  {}\n  objects     {}\n  tasks       {}\n  grid        {} × {} cells of {} m\n  max move    {} cells\n",
        env.id,
        env.domain.as_str(),
        env.rooms.len(),
        env.doors.len(),
        env.containers.len(),
        env.objects.len(),
        env.tasks.tasks.len(),
        env.grid.width,
        env.grid.height,
        env.grid.cell_size,
        max_cost
    );
    for (i, r) in env.rooms.iter().enumerate() {
        let n = env.containers.iter().filter(|c| c.room == i).count();
        s.push_str(&format!(
            "  room {:<24} {:<12} {n} containers\n",
            r.id, r.room_type
        ));
    }
    print(&s)
}

fn state_of(env: &Environment, seed: Option<u64>) -> Result<State, Failure> {
    match seed {
        Some(s) => states::random_state(env, s).map_err(world),
        None => match states::initial_state(env) {
            Some(s) => Ok(s),
            None => states::random_state(env, 0).map_err(world),
        },
    }
}

fn parse_location(env: &Environment, id: &str) -> Result<Location, Failure> {
    if id == "start" {
        return Ok(Location::Start);
    }
    env.container_index(id)
        .map(Location::Container)
        .ok_or_else(|| {
            fail(
                ExitCode::Usage,
                anyhow!(
                    "--path: {id} is neither `start` nor a container of {}",
                    env.id
                ),
            )
        })
}

fn render(path: &Path, out: &Path, state_seed: Option<u64>, route: &[String]) -> Outcome {
    let env = load(path)?;
    let state = state_of(&env, state_seed)?;
    let waypoints = match route.len() {
        0 => None,
        1 => {
            return Err(fail(
                ExitCode::Usage,
                anyhow!("--path needs at least two locations"),
            ))
        }
        _ => {
            let locations = route
                .iter()
                .map(|id| parse_location(&env, id))
                .collect::<Result<Vec<_>, _>>()?;
            let grid = foresight_world::grid::environment_grid(&env).map_err(world)?;
            Some(foresight_world::grid::path_through(&env, &grid, &locations).map_err(world)?)
        }
    };
    let bytes = render_map(
        &env,
        Some(&state),
        waypoints.as_deref(),
        Format::from_path(out),
    )
    .map_err(|e| fail(ExitCode::Output, e))?;
    ensure_parent(out)?;
    foresight_schema::io::write_bytes_atomic(out, &bytes).map_err(|e| fail(ExitCode::Output, e))?;
    eprintln!("wrote {} ({} bytes)", out.display(), bytes.len());
    Ok(())
}

fn tasks(path: &Path, json: bool) -> Outcome {
    let env = load(path)?;
    let d = &env.tasks;
    if json {
        let list: Vec<serde_json::Value> = d
            .tasks
            .iter()
            .enumerate()
            .map(|(i, t)| {
                serde_json::json!({
                    "id": t.task.id,
                    "task_type": t.task.task_type,
                    "weight": t.weight,
                    "probability": d.probability(i),
                    "description": t.task.description,
                    "goal": t.task.goal,
                })
            })
            .collect();
        let doc = serde_json::json!({
            "schema_version": foresight_schema::SCHEMA_VERSION,
            "env_id": env.id,
            "seed": d.seed,
            "tasks": list,
        });
        return print(&format!(
            "{}\n",
            serde_json::to_string_pretty(&doc).expect("json")
        ));
    }
    let mut s = format!(
        "{} tasks of {} (seed {})\n{:>6}  {:>7}  description\n",
        d.tasks.len(),
        env.id,
        d.seed,
        "weight",
        "p"
    );
    for (i, t) in d.tasks.iter().enumerate() {
        s.push_str(&format!(
            "{:>6}  {:>7.4}  {}\n",
            t.weight,
            d.probability(i),
            t.task.description
        ));
    }
    print(&s)
}

fn graph(path: &Path, state_seed: Option<u64>, json: bool) -> Outcome {
    let env = load(path)?;
    let state = state_of(&env, state_seed)?;
    let g = scene_graph::scene_graph(&env, &state);
    if json {
        return print(&format!("{}\n", serde_json::to_string(&g).expect("json")));
    }
    let count = |k| g.nodes.iter().filter(|n| n.kind == k).count();
    use foresight_schema::NodeKind::*;
    print(&format!(
        "scene graph of {}: {} nodes ({} rooms, {} containers, {} objects), {} edges; attributes: {}\n",
        env.id,
        g.nodes.len(),
        count(Room),
        count(Container),
        count(Object),
        g.edges.len(),
        g.attribute_names.join(", ")
    ))
}
