//! The command-line grammar (raw flags; [`crate::commands`] validates and runs them).
use clap::{Args, Parser, Subcommand, ValueEnum};
use std::path::PathBuf;

/// Anticipatory task planning for long-lived service robots.
#[derive(Debug, Parser)]
#[command(name = "foresight", version, about)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// Top-level commands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Generate, import, inspect and draw environments.
    #[command(subcommand)]
    Env(EnvCommand),
    /// List the task distribution of an environment.
    Tasks {
        /// Environment file.
        file: PathBuf,
        /// Print JSON instead of a table.
        #[arg(long)]
        json: bool,
    },
    /// Solve a PDDL problem (default: A* with LM-cut, optimal).
    Plan(PlanArgs),
    /// Check a plan against a domain and problem with the independent validator.
    Validate {
        /// Domain file.
        domain: PathBuf,
        /// Problem file.
        problem: PathBuf,
        /// Plan file (`sas_plan` format: ours or Fast Downward's).
        plan: PathBuf,
    },
    /// Write domain.pddl and problem.pddl for one task of an environment from a state.
    Pddl {
        /// Environment file.
        file: PathBuf,
        /// Seed of a random state; without it, every object at home.
        #[arg(long)]
        state_seed: Option<u64>,
        /// The task's id (see `foresight tasks`).
        #[arg(long)]
        task: String,
        /// Directory to write the two files into.
        #[arg(long)]
        out_dir: PathBuf,
    },
    /// Evaluate planning approaches over task sequences (the paper's table).
    Eval(EvalArgs),
    /// Label states: run a dataset sweep (coordinator + planner workers), writing Parquet
    /// shards, MCAP logs and a manifest.
    Sweep(SweepArgs),
    /// Summarise MCAP logs; re-validate their plans; regenerate their Parquet shards.
    Replay {
        /// MCAP files, or directories holding them (a run directory: its logs/).
        #[arg(required = true)]
        logs: Vec<PathBuf>,
        /// Re-simulate every logged plan on its logged state and check goals, costs, labels.
        #[arg(long)]
        validate: bool,
        /// Write one Parquet shard per log into this directory.
        #[arg(long)]
        to_parquet: Option<PathBuf>,
        /// Print the summary as JSON.
        #[arg(long)]
        json: bool,
    },
    /// Work with sweep manifests.
    #[command(subcommand)]
    Manifest(ManifestCommand),
    /// Print the scene graph of a state (random from --state-seed, else the initial state).
    Graph {
        /// Environment file.
        file: PathBuf,
        /// Seed of a random state; without it, every object at home.
        #[arg(long)]
        state_seed: Option<u64>,
        /// Print the graph as JSON (otherwise a summary).
        #[arg(long)]
        json: bool,
    },
}

/// Flags of `sweep`.
#[derive(Debug, Args)]
pub struct SweepArgs {
    /// Sweep configuration (TOML, keys in docs/sweep.md); without it, the embedded default
    /// (a small restaurant sweep into ./runs/default).
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Run directory (default: runs/SWEEP_ID).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Worker processes (default: the config's `workers`); does not change the records.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=256))]
    pub workers: Option<u32>,
    /// Run only slice I of N (environments with index ≡ I mod N), e.g. `--partition 0/4`.
    #[arg(long)]
    pub partition: Option<String>,
    /// Continue the interrupted run in --out from its manifest.
    #[arg(long)]
    pub resume: bool,
    /// Replace the configuration's `seed` (e.g. fresh data each night from one config).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Replace the configuration's `sweep_id`.
    #[arg(long)]
    pub sweep_id: Option<String>,
    /// Print the final manifest's summary as JSON.
    #[arg(long)]
    pub json: bool,
}

/// Flags of `foresight eval`.
#[derive(Debug, clap::Args)]
pub struct EvalArgs {
    /// restaurant or home.
    #[arg(long)]
    pub domain: String,
    /// Trained model directory (needed by anticipatory and preparation approaches).
    #[arg(long)]
    pub model: Option<PathBuf>,
    /// Environments.
    #[arg(long, default_value_t = 500)]
    pub envs: usize,
    /// Tasks per sequence [default: 40 restaurant, 20 home].
    #[arg(long)]
    pub seq_len: Option<usize>,
    /// Comma-separated approaches.
    #[arg(
        long,
        default_value = "myopic,anticipatory,prep-myopic,prep-anticipatory"
    )]
    pub approaches: String,
    /// Seed of environments, initial states and task sequences.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Threads.
    #[arg(long, default_value_t = 2)]
    pub workers: usize,
    /// Restaurants on the authors' layouts (layouts.json).
    #[arg(long)]
    pub layouts: Option<PathBuf>,
    /// ProcTHOR house files (a directory of .json).
    #[arg(long)]
    pub procthor: Option<PathBuf>,
    /// Augmented tasks sampled per task (Algorithm 1).
    #[arg(long, default_value_t = 200)]
    pub samples: usize,
    /// Simulated-annealing steps of each preparation.
    #[arg(long, default_value_t = 5000)]
    pub prep_steps: usize,
    /// Carry out a preparation only when the estimator puts the state it reaches at least
    /// this much (cost units) below the current state; e.g. the model's held-out MAE
    /// (`metrics.val_mae` in model.json). Default: always (reference.md).
    #[arg(long, value_parser = non_negative_cost, allow_negative_numbers = true)]
    pub prep_min_gain: Option<f64>,
    /// Most objects a preparation may move from where they are (a trust region around the
    /// current state). Default: any (reference.md).
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    pub prep_max_moved: Option<u64>,
    /// When the preparation approaches prepare: before every task (idle time between tasks,
    /// reference.md), or once before the sequence (the authors' restaurant evaluation).
    #[arg(long, value_enum, default_value = "every-task")]
    pub prep_schedule: PrepScheduleArg,
    /// Preparation's proposals also fill the jars and clean the dirty items they move (the
    /// authors' annealing); default: moves only (reference.md).
    #[arg(long)]
    pub prep_fill_and_clean: bool,
    /// A preparation ends with the robot where the annealed state has it (the state V̂
    /// scored), not at the last object placed; default: off (as before 2026-12-21).
    #[arg(long)]
    pub prep_robot_to_target: bool,
    /// Weight of V̂ in the anticipatory score, cost + W × V̂(end state): 1 in reference.md's
    /// Algorithm 1, 5 in the authors' restaurant planner.
    #[arg(long, default_value_t = 1.0, value_parser = non_negative_weight)]
    pub future_weight: f64,
    /// How task sequences are drawn: each task from P(τ), or the authors' restaurant
    /// blocks of 40 (20 service, 3 solid service, 5 cleaning, 3 clearing, 9 put-back tasks).
    #[arg(long, value_enum, default_value = "distribution")]
    pub sequence_mix: SequenceMixArg,
    /// Probability that a restaurant jar starts full of water in the initial states (each
    /// placement and each dirty item stay as they are at any value below 1): 0.5 as in the
    /// training states; 0 as the authors' generator, whose jars all start empty.
    #[arg(long, default_value_t = foresight_world::states::JAR_FULL_PROBABILITY,
          value_parser = probability, allow_negative_numbers = true)]
    pub initial_jars_full: f64,
    /// The diner eats or drinks what a service task served before the next task: the cup
    /// of water or coffee, the fruit bowl, the sandwich's bread at the table are left empty
    /// (the authors' evaluation); default: a served cup stays full, and serving water in
    /// it again is a move.
    #[arg(long)]
    pub consume_served: bool,
    /// Expansions each anticipatory candidate's search gets before it is dropped.
    #[arg(long, default_value_t = foresight_anticipate::anticipatory::CANDIDATE_EXPANSIONS,
          value_parser = clap::value_parser!(u64).range(1..))]
    pub candidate_expansions: u64,
    /// Plan an anticipatory candidate only when its estimated gain also pays for its
    /// additions' least cost (a pick and a place per placement); default: reference.md's
    /// filter (any estimated gain).
    #[arg(long)]
    pub cost_aware_filter: bool,
    /// Most survivors of the filter planned per task, the most promising first (estimated
    /// V̂ of the perturbed state plus the additions' least cost); default: every survivor,
    /// as in reference.md's Algorithm 1.
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    pub max_planned: Option<u64>,
    /// Planner time limit per plan, seconds.
    #[arg(long, default_value_t = 10.0)]
    pub timeout: f64,
    /// Plan with lazy evaluation (weighted A* + FF evaluating each state when taken from the
    /// queue): about 2× faster in homes, where a state's estimate is dear; in restaurants its
    /// plans cost ~7% more (docs/BENCHMARKS.md).
    #[arg(long)]
    pub lazy: bool,
    /// The heuristic of the plans for goals beyond a task (anticipatory candidates,
    /// preparations; weighted A*, w = 2, with preferred operators); default: ff-balanced in
    /// restaurants (1.2x faster, cheaper rows), ff in homes (the same costs, ff faster there:
    /// docs/BENCHMARKS.md). The distribution's tasks are planned with FF, as their labels were.
    #[arg(long, value_enum)]
    pub goal_heuristic: Option<EvalHeuristicArg>,
    /// Keep every predicate in FF's relaxation. By default homes leave out the container
    /// load counters (`load`): 1.3-1.6x faster evaluations, the same task costs in the
    /// measured runs (docs/BENCHMARKS.md).
    #[arg(long)]
    pub full_relaxation: bool,
    /// Search the goals that only place objects. By default homes plan them in closed
    /// form: a task's optimal plan, and an anticipatory candidate's objects carried once
    /// each in the cheapest order (docs/BENCHMARKS.md).
    #[arg(long)]
    pub searched_placements: bool,
    /// Output directory.
    #[arg(long)]
    pub out: PathBuf,
}

/// Manifest commands.
#[derive(Debug, Subcommand)]
pub enum ManifestCommand {
    /// Combine the manifests of a sweep's partitions into one.
    Merge {
        /// The partitions' run directories.
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        /// Directory for the merged manifest.json.
        #[arg(long)]
        out: PathBuf,
    },
}

/// The domains.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum DomainArg {
    /// A kitchen and a serving room.
    Restaurant,
    /// A ProcTHOR-like house.
    Home,
}

/// Environment commands.
#[derive(Debug, Subcommand)]
pub enum EnvCommand {
    /// Generate an environment from a seed.
    Generate(GenerateArgs),
    /// Import a ProcTHOR house (.json, or .jsonl / .jsonl.gz with --index).
    ImportProcthor {
        /// House file.
        house: PathBuf,
        /// Which house of a .jsonl/.jsonl.gz collection (0-based).
        #[arg(long, default_value_t = 0)]
        index: usize,
        /// Seed of the task distribution's selection.
        #[arg(long, default_value_t = 0)]
        task_seed: u64,
        /// Output environment file.
        #[arg(long)]
        out: PathBuf,
    },
    /// Summarise an environment.
    Show {
        /// Environment file.
        file: PathBuf,
        /// Print one JSON object.
        #[arg(long)]
        json: bool,
    },
    /// Draw an environment as PNG (or SVG when the name ends in .svg).
    Render {
        /// Environment file.
        file: PathBuf,
        /// Output image.
        #[arg(long)]
        out: PathBuf,
        /// Draw a random state from this seed instead of the initial one.
        #[arg(long)]
        state_seed: Option<u64>,
        /// Draw the robot's grid path through these locations, comma-separated
        /// (`start` or container ids), e.g. `start,countertop|0,servingtable|1`.
        #[arg(long, value_delimiter = ',')]
        path: Vec<String>,
    },
}

/// Flags of `env generate`.
#[derive(Debug, Args)]
pub struct GenerateArgs {
    /// Which domain.
    #[arg(long, value_enum)]
    pub domain: DomainArg,
    /// Seed of every random choice.
    #[arg(long)]
    pub seed: u64,
    /// Homes: number of rooms (1–14); drawn from the seed when absent.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=14))]
    pub rooms: Option<u32>,
    /// Restaurants: sample the floor plan from a layout file in the authors' format.
    #[arg(long)]
    pub layouts: Option<PathBuf>,
    /// Restaurants: number of serving tables (1–64, default 3).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=64))]
    pub tables: Option<u32>,
    /// Restaurants: copies of cups, mugs, bowls, knives, jars... (1–16, default 1).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=16))]
    pub copies: Option<u32>,
    /// Restaurants: extra item categories beyond the authors' 9 (0–16; 25 categories in all).
    #[arg(long, value_parser = clap::value_parser!(u32).range(0..=16))]
    pub extra_categories: Option<u32>,
    /// Restaurants: the large-scale preset (8 tables, 3 copies, 25 categories); the other
    /// restaurant flags override its parts.
    #[arg(long)]
    pub large: bool,
    /// Output environment file.
    #[arg(long)]
    pub out: PathBuf,
}

/// Search algorithms.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum SearchArg {
    /// A* (optimal with an admissible heuristic).
    Astar,
    /// Greedy best-first search.
    Gbfs,
    /// Weighted A* (`--weight`).
    Wastar,
}

/// Heuristics.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum HeuristicArg {
    /// With A*: hmax for the first 128 evaluations, then LM-cut under state-equation
    /// weights with the transport bound (both admissible, so the plan is optimal); with
    /// gbfs/wastar: FF with preferred operators.
    Auto,
    /// Landmark cut (admissible).
    Lmcut,
    /// LM-cut under state-equation weights (admissible; the LP once, at the initial state).
    LmcutSeq,
    /// LM-cut plus a bound on carrying items one at a time (admissible, at least LM-cut;
    /// plain LM-cut where no robot carries items).
    LmcutTransport,
    /// LM-cut under state-equation weights with the transport bound in LM-cut's share
    /// (admissible).
    LmcutSeqTransport,
    /// Operator counting: an LP per state over LM-cut's landmarks and the state equation
    /// (admissible, at least LM-cut, 5-40x dearer per state).
    Opcount,
    /// hmax (admissible).
    Hmax,
    /// FF relaxed plans (inadmissible, helpful actions).
    Ff,
    /// FF topped up where its relaxed plan uses atoms up more often than the state and the
    /// plan supply them: a jar emptied for coffee, one free hand for many picks
    /// (inadmissible, helpful actions).
    FfBalanced,
    /// hadd (inadmissible).
    Add,
}

/// When `foresight eval`'s preparation approaches prepare.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum PrepScheduleArg {
    /// Before every task of the sequence.
    EveryTask,
    /// Once, before the sequence's first task.
    BeforeSequence,
}

/// How `foresight eval` draws its task sequences.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum SequenceMixArg {
    /// Each task independently from P(τ).
    Distribution,
    /// The authors' restaurant blocks of 40 tasks.
    Authors,
}

/// Heuristics of `foresight eval`'s plans for goals beyond a task.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum EvalHeuristicArg {
    /// FF (the paper's planner, and the labels' default).
    Ff,
    /// FF balanced against what its relaxed plan uses up (`foresight plan --heuristic
    /// ff-balanced`).
    FfBalanced,
}

/// Flags of `plan`.
#[derive(Debug, Args)]
pub struct PlanArgs {
    /// Domain file.
    pub domain: PathBuf,
    /// Problem file.
    pub problem: PathBuf,
    /// Search algorithm.
    #[arg(long, value_enum, default_value = "astar")]
    pub search: SearchArg,
    /// Heuristic.
    #[arg(long, value_enum, default_value = "auto")]
    pub heuristic: HeuristicArg,
    /// Weight of weighted A* (≥ 1).
    #[arg(long, default_value_t = 2.0)]
    pub weight: f64,
    /// Wall-clock limit in seconds.
    #[arg(long)]
    pub timeout: Option<f64>,
    /// Stop after this many expansions.
    #[arg(long)]
    pub max_expansions: Option<u64>,
    /// Stop when stored states exceed this many MiB (approximate).
    #[arg(long)]
    pub memory_limit_mb: Option<u64>,
    /// Also write the plan to this file.
    #[arg(long)]
    pub plan_out: Option<PathBuf>,
    /// Print one JSON object (outcome, cost, plan, statistics) instead of the plan.
    #[arg(long)]
    pub json: bool,
    /// Search every operator: no irrelevant-object pruning (for comparisons; it keeps
    /// optimality either way).
    #[arg(long)]
    pub no_pruning: bool,
    /// Keep counter predicates (e.g. homes' container loads) in the heuristics' relaxation:
    /// by default they are left out except for the goal's objects, which merges their
    /// operators' copies (for comparisons; optimal either way).
    #[arg(long)]
    pub keep_counters: bool,
    /// Lazy evaluation: successors are evaluated when taken from the queue, not when
    /// generated (`--search astar`: queued with an admissible bound from their parent,
    /// still optimal; the default configuration always does this).
    #[arg(long)]
    pub lazy: bool,
}

/// Parses a cost that must be a finite number ≥ 0 (`--prep-min-gain`).
fn non_negative_weight(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(v) if v.is_finite() && v >= 0.0 => Ok(v),
        Ok(_) => Err(format!("{text} is not a weight (a finite number ≥ 0)")),
        Err(e) => Err(format!("{text}: {e}")),
    }
}

fn probability(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(v) if (0.0..=1.0).contains(&v) => Ok(v),
        Ok(_) => Err(format!("{text} is not a probability (a number in [0, 1])")),
        Err(e) => Err(format!("{text}: {e}")),
    }
}

fn non_negative_cost(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(v) if v.is_finite() && v >= 0.0 => Ok(v),
        Ok(_) => Err(format!("{text} is not a cost (a finite number ≥ 0)")),
        Err(e) => Err(format!("{text}: {e}")),
    }
}
