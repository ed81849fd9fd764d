//! Sweep configurations (TOML; every key is documented in `docs/sweep.md`; unknown keys are
//! errors) and their expansion into jobs.
use foresight_labeler::{EnvSpec, Job, PlannerSettings, PrepareSpec, StatePolicy, StateSpec};
use foresight_schema::Domain;
use foresight_shards::manifest::Partition;
use foresight_world::rng::derived_rng;
use rand::RngCore;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The embedded default sweep (a small restaurant sweep), used when no `--config` is given.
pub const DEFAULT_CONFIG: &str = include_str!("../default-sweep.toml");

/// A configuration problem; the message names the file (or `<embedded default>`).
#[derive(Debug, thiserror::Error)]
#[error("{source_name}: {message}")]
pub struct ConfigError {
    /// The configuration file.
    pub source_name: String,
    /// What is wrong.
    pub message: String,
}

/// Restaurant generator settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RestaurantConfig {
    /// Serving tables (the authors: 3).
    #[serde(default = "three")]
    pub serving_tables: u32,
    /// Copies of each scalable item kind.
    #[serde(default = "one")]
    pub copies: u32,
    /// Extra movable categories (0–16).
    #[serde(default)]
    pub extra_categories: u32,
    /// Sample layouts from this file of the authors' layouts (relative to the config file).
    #[serde(default)]
    pub layouts: Option<PathBuf>,
}

fn three() -> u32 {
    3
}
fn one() -> u32 {
    1
}

impl Default for RestaurantConfig {
    fn default() -> Self {
        Self {
            serving_tables: 3,
            copies: 1,
            extra_categories: 0,
            layouts: None,
        }
    }
}

/// Home generator settings.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HomeConfig {
    /// Rooms (1–14); absent: drawn from each environment's seed.
    #[serde(default)]
    pub rooms: Option<u32>,
}

/// ProcTHOR houses as the environments.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProcthorConfig {
    /// A `.json`, `.jsonl` or `.jsonl.gz` file (relative to the config file); exclusive with
    /// `files`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub file: Option<PathBuf>,
    /// The houses to use (line numbers of `file`'s `.jsonl`).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub indices: Vec<usize>,
    /// One-house `.json` files (relative to the config file), each used whole; exclusive
    /// with `file`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub files: Vec<PathBuf>,
    /// Seed of the houses' task distributions.
    #[serde(default)]
    pub task_seed: u64,
    /// Environments per house, with task seeds `task_seed`, `task_seed + 1`, ...: one house
    /// under several task distributions (the 20 shared houses are few to train on).
    #[serde(default = "one", skip_serializing_if = "is_one")]
    pub task_seeds: u32,
}

fn is_one(n: &u32) -> bool {
    *n == 1
}

fn is_zero(n: &u32) -> bool {
    *n == 0
}

/// State sampling.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StatesConfig {
    /// `random` or `home-then-random`.
    #[serde(default)]
    pub policy: StatePolicy,
    /// Most myopic tasks run from each sampled state before it is labelled (k uniform in
    /// 0..=this, seeded by the state): 0 labels the sampled states themselves.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub sequence_tasks: u32,
    /// In those sequence tasks, the diner consumes what a service task served before the
    /// next one (`foresight eval --consume-served`; the authors' evaluation). Default: a
    /// served cup stays full.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub consume_served: bool,
    /// Prepare each state (after its sequence tasks) as evaluation does, annealing on this
    /// model directory's estimate (relative to the config file), and label the state the
    /// preparation reaches: the states where preparation needs its estimator to be right,
    /// which random and sequence states do not cover (docs/RESULTS.md).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub prepare_with: Option<PathBuf>,
    /// Annealing steps of that preparation (reference.md: 5,000).
    #[serde(
        default = "default_prepare_steps",
        skip_serializing_if = "is_default_prepare_steps"
    )]
    pub prepare_steps: u32,
    /// Filled in when the configuration is read (not set by hand): the SHA-256 of
    /// `prepare_with`'s weights. It is part of the dataset's identity, so resuming after the
    /// model was retrained in place is refused instead of mixing two models' states.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub prepare_model_sha256: Option<String>,
}

impl Default for StatesConfig {
    fn default() -> Self {
        StatesConfig {
            policy: StatePolicy::default(),
            sequence_tasks: 0,
            consume_served: false,
            prepare_with: None,
            prepare_steps: default_prepare_steps(),
            prepare_model_sha256: None,
        }
    }
}

fn default_prepare_steps() -> u32 {
    5000
}

fn is_default_prepare_steps(n: &u32) -> bool {
    *n == default_prepare_steps()
}

/// A sweep: which environments, how many states of each, how to plan, how to shard.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepConfig {
    /// Copied into every record.
    #[serde(default = "default_sweep_id")]
    pub sweep_id: String,
    /// `restaurant` or `home`.
    pub domain: Domain,
    /// Every environment and state seed derives from it.
    #[serde(default)]
    pub seed: u64,
    /// Generated environments (exclusive with `env_files` and `procthor`).
    #[serde(default)]
    pub envs: Option<u32>,
    /// Environment files (relative to the config file).
    #[serde(default)]
    pub env_files: Vec<PathBuf>,
    /// ProcTHOR houses.
    #[serde(default)]
    pub procthor: Option<ProcthorConfig>,
    /// States labelled per environment.
    pub states_per_env: u32,
    /// States per job (the unit of work and of retry).
    #[serde(default = "default_states_per_job")]
    pub states_per_job: u32,
    /// Worker processes (the `--workers` flag overrides it); does not change the records.
    #[serde(default = "default_workers")]
    pub workers: u32,
    /// Records per Parquet shard and MCAP log.
    #[serde(default = "default_shard_records")]
    pub shard_records: u32,
    /// Restaurant generator settings.
    #[serde(default)]
    pub restaurant: Option<RestaurantConfig>,
    /// Home generator settings.
    #[serde(default)]
    pub home: Option<HomeConfig>,
    /// Planner settings.
    #[serde(default)]
    pub planner: PlannerSettings,
    /// State sampling.
    #[serde(default)]
    pub states: StatesConfig,
}

fn default_sweep_id() -> String {
    "sweep".into()
}
fn default_states_per_job() -> u32 {
    5
}
fn default_workers() -> u32 {
    std::thread::available_parallelism().map_or(1, |n| n.get() as u32)
}
fn default_shard_records() -> u32 {
    500
}

impl SweepConfig {
    /// Parses TOML, resolves relative paths against `base_dir` and checks the values.
    pub fn parse(text: &str, source_name: &str, base_dir: &Path) -> Result<Self, ConfigError> {
        let err = |message: String| ConfigError {
            source_name: source_name.to_owned(),
            message,
        };
        let mut c: SweepConfig = toml::from_str(text).map_err(|e| err(e.to_string()))?;
        let resolve = |p: &mut PathBuf| {
            if p.is_relative() {
                *p = base_dir.join(&*p);
            }
        };
        c.env_files.iter_mut().for_each(resolve);
        if let Some(p) = &mut c.procthor {
            p.file.iter_mut().for_each(resolve);
            p.files.iter_mut().for_each(resolve);
        }
        if let Some(r) = &mut c.restaurant {
            if let Some(l) = &mut r.layouts {
                resolve(l);
            }
        }
        c.states.prepare_with.iter_mut().for_each(resolve);
        c.validate().map_err(err)?;
        c.states.prepare_model_sha256 = match &c.states.prepare_with {
            Some(model) => Some(
                foresight_labeler::label::preparation_model(model, c.domain)
                    .map_err(|e| err(format!("states.prepare_with: {e}")))?
                    .spec()
                    .weights_sha256
                    .clone(),
            ),
            None => None,
        };
        Ok(c)
    }

    /// Reads and parses a configuration file.
    pub fn read(path: &Path) -> Result<Self, ConfigError> {
        let text = std::fs::read_to_string(path).map_err(|e| ConfigError {
            source_name: path.display().to_string(),
            message: e.to_string(),
        })?;
        let base = path.parent().unwrap_or(Path::new("."));
        Self::parse(&text, &path.display().to_string(), base)
    }

    /// The embedded default.
    pub fn embedded_default() -> Self {
        Self::parse(DEFAULT_CONFIG, "<embedded default>", Path::new("."))
            .expect("the embedded default is valid")
    }

    fn validate(&self) -> Result<(), String> {
        let sources = [
            self.envs.is_some(),
            !self.env_files.is_empty(),
            self.procthor.is_some(),
        ];
        match sources.iter().filter(|s| **s).count() {
            0 => return Err("no environments: set one of envs, env_files or [procthor]".into()),
            1 => {}
            _ => return Err("envs, env_files and [procthor] are exclusive: set one".into()),
        }
        if self.envs == Some(0) {
            return Err("envs = 0: at least one environment".into());
        }
        if let Some(p) = &self.procthor {
            match (&p.file, p.files.is_empty()) {
                (Some(_), true) if p.indices.is_empty() => {
                    return Err("procthor.indices is empty".into())
                }
                (Some(_), true) => {}
                (None, false) if !p.indices.is_empty() => {
                    return Err("procthor.indices go with procthor.file, not files".into())
                }
                (None, false) => {}
                (None, true) => return Err("[procthor] needs file (with indices) or files".into()),
                (Some(_), false) => {
                    return Err("procthor.file and procthor.files are exclusive".into())
                }
            }
            if p.task_seeds == 0 {
                return Err("procthor.task_seeds = 0: at least one".into());
            }
            if self.domain != Domain::Home {
                return Err("[procthor] houses are homes: set domain = \"home\"".into());
            }
        }
        if self.states_per_env == 0 {
            return Err("states_per_env = 0: at least one state".into());
        }
        if self.states_per_job == 0 {
            return Err("states_per_job = 0: at least one state".into());
        }
        if self.shard_records == 0 {
            return Err("shard_records = 0: at least one record".into());
        }
        if self.workers == 0 {
            return Err("workers = 0: at least one worker".into());
        }
        if self.restaurant.is_some() && self.domain != Domain::Restaurant {
            return Err("[restaurant] settings in a home sweep".into());
        }
        if let Some(h) = &self.home {
            if self.domain != Domain::Home {
                return Err("[home] settings in a restaurant sweep".into());
            }
            if h.rooms.is_some_and(|r| !(1..=14).contains(&r)) {
                return Err(format!(
                    "home.rooms = {}: must be 1 to 14",
                    h.rooms.unwrap_or(0)
                ));
            }
        }
        if let Some(r) = &self.restaurant {
            if r.serving_tables == 0 || r.copies == 0 || r.extra_categories > 16 {
                return Err(
                    "restaurant: serving_tables and copies ≥ 1, extra_categories ≤ 16".into(),
                );
            }
        }
        if self.states.prepare_with.is_some() {
            if self.states.prepare_steps == 0 {
                return Err("states.prepare_steps = 0: at least one step".into());
            }
        } else if self.states.prepare_steps != default_prepare_steps() {
            return Err("states.prepare_steps without states.prepare_with".into());
        }
        self.planner.validate()
    }

    /// The configuration that defines the records: everything but `workers`, as JSON.
    pub fn dataset_json(&self) -> serde_json::Value {
        let mut v = serde_json::to_value(self).expect("configs serialise");
        if let Some(m) = v.as_object_mut() {
            m.remove("workers");
        }
        v
    }

    /// The environments of the sweep, in order.
    pub fn environments(&self) -> Vec<EnvSpec> {
        if let Some(n) = self.envs {
            return (0..n)
                .map(|i| {
                    let seed = derived_rng(self.seed, &["env", &i.to_string()]).next_u64();
                    match self.domain {
                        Domain::Restaurant => {
                            let r = self.restaurant.clone().unwrap_or_default();
                            EnvSpec::Restaurant {
                                seed,
                                serving_tables: r.serving_tables,
                                copies: r.copies,
                                extra_categories: r.extra_categories,
                                layouts: r.layouts,
                            }
                        }
                        Domain::Home => EnvSpec::Home {
                            seed,
                            rooms: self.home.as_ref().and_then(|h| h.rooms),
                        },
                    }
                })
                .collect();
        }
        if let Some(p) = &self.procthor {
            let houses: Vec<(PathBuf, usize)> = match &p.file {
                Some(f) => p.indices.iter().map(|&i| (f.clone(), i)).collect(),
                None => p.files.iter().map(|f| (f.clone(), 0)).collect(),
            };
            return houses
                .into_iter()
                .flat_map(|(path, index)| {
                    (0..p.task_seeds as u64).map(move |k| EnvSpec::Procthor {
                        path: path.clone(),
                        index,
                        task_seed: p.task_seed + k,
                    })
                })
                .collect();
        }
        self.env_files
            .iter()
            .map(|path| EnvSpec::File { path: path.clone() })
            .collect()
    }

    /// Every job of the sweep, in order: per environment, its states in batches.
    pub fn jobs(&self) -> Vec<Job> {
        let mut jobs = Vec::new();
        for (e, env) in self.environments().into_iter().enumerate() {
            let states: Vec<StateSpec> = (0..self.states_per_env)
                .map(|s| StateSpec {
                    state_id: s,
                    seed: derived_rng(self.seed, &["state", &e.to_string(), &s.to_string()])
                        .next_u64(),
                })
                .collect();
            for batch in states.chunks(self.states_per_job as usize) {
                jobs.push(Job {
                    index: jobs.len() as u32,
                    sweep_id: self.sweep_id.clone(),
                    env_index: e as u32,
                    domain: self.domain,
                    env: env.clone(),
                    states: batch.to_vec(),
                    policy: self.states.policy,
                    sequence_tasks: self.states.sequence_tasks,
                    consume_served: self.states.consume_served,
                    prepare: self.states.prepare_with.as_ref().map(|model| PrepareSpec {
                        model: model.clone(),
                        steps: self.states.prepare_steps,
                        weights_sha256: self
                            .states
                            .prepare_model_sha256
                            .clone()
                            .unwrap_or_default(),
                    }),
                    planner: self.planner.clone(),
                });
            }
        }
        jobs
    }
}

/// The jobs of one partition: those whose environment index is `index` modulo `count`, so
/// each environment is grounded on one machine only.
pub fn partition_jobs(jobs: Vec<Job>, p: Partition) -> Vec<Job> {
    jobs.into_iter()
        .filter(|j| j.env_index % p.count == p.index)
        .collect()
}

/// Parses `I/N`.
pub fn parse_partition(s: &str) -> Result<Partition, String> {
    let (i, n) = s
        .split_once('/')
        .ok_or_else(|| format!("--partition {s:?}: expected I/N, e.g. 0/4"))?;
    let index: u32 = i
        .trim()
        .parse()
        .map_err(|_| format!("--partition {s:?}: {i:?} is not a number"))?;
    let count: u32 = n
        .trim()
        .parse()
        .map_err(|_| format!("--partition {s:?}: {n:?} is not a number"))?;
    if count == 0 || index >= count {
        return Err(format!("--partition {s:?}: need 0 ≤ I < N"));
    }
    Ok(Partition { index, count })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<SweepConfig, ConfigError> {
        SweepConfig::parse(text, "test.toml", Path::new("/base"))
    }

    #[test]
    fn the_default_is_a_small_restaurant_sweep() {
        let c = SweepConfig::embedded_default();
        assert_eq!(c.domain, Domain::Restaurant);
        assert_eq!(c.jobs().len(), 8);
        assert_eq!(c.jobs().iter().map(|j| j.states.len()).sum::<usize>(), 40);
    }

    #[test]
    fn unknown_keys_are_errors_naming_the_file() {
        let e = parse("domain = \"home\"\nenvs = 1\nstates_per_env = 1\ncolour = 3\n").unwrap_err();
        assert!(e.to_string().starts_with("test.toml:"), "{e}");
        assert!(e.to_string().contains("colour"), "{e}");
        let e = parse(
            "domain = \"home\"\nenvs = 1\nstates_per_env = 1\n[planner]\nheuristic = \"magic\"\n",
        )
        .unwrap_err();
        assert!(e.to_string().contains("planner.heuristic"), "{e}");
    }

    #[test]
    fn exactly_one_environment_source() {
        assert!(parse("domain = \"home\"\nstates_per_env = 1\n").is_err());
        let e =
            parse("domain = \"home\"\nenvs = 2\nenv_files = [\"a.json\"]\nstates_per_env = 1\n")
                .unwrap_err();
        assert!(e.message.contains("exclusive"));
    }

    #[test]
    fn preparation_needs_a_model_of_the_sweeps_domain() {
        let head = "domain = \"restaurant\"\nenvs = 1\nstates_per_env = 1\n[states]\n";
        let e = parse(&format!("{head}prepare_with = \"models/none\"\n")).unwrap_err();
        assert!(e.message.contains("states.prepare_with"), "{e}");
        assert!(e.message.contains("/base/models/none"), "{e}");
        let e = parse(&format!("{head}prepare_steps = 10\n")).unwrap_err();
        assert!(e.message.contains("without states.prepare_with"), "{e}");
        let dir = tempfile::tempdir().unwrap();
        let layout = foresight_gnn::FeatureLayout {
            embedding_dim: 8,
            attribute_names: foresight_world::scene_graph::RESTAURANT_ATTRIBUTES
                .iter()
                .map(|s| s.to_string())
                .collect(),
        };
        let written = foresight_gnn::Estimator::write_random(
            dir.path(),
            Domain::Restaurant,
            layout,
            foresight_world::scene_graph::vocabulary(),
            vec![8, 8],
            1,
        )
        .unwrap();
        let model = format!("prepare_with = {:?}\n", dir.path().display().to_string());
        let c = parse(&format!("{head}{model}")).unwrap();
        let spec = c.jobs()[0].prepare.clone().unwrap();
        assert_eq!((spec.model.as_path(), spec.steps), (dir.path(), 5000));
        // The weights are part of the dataset's identity.
        let sha = &written.spec().weights_sha256;
        assert_eq!(&spec.weights_sha256, sha);
        assert!(c.dataset_json().to_string().contains(sha.as_str()));
        let e = parse(&format!("{}{model}", head.replace("restaurant", "home"))).unwrap_err();
        assert!(e.message.contains("estimates restaurant states"), "{e}");
        let e = parse(&format!("{head}{model}prepare_steps = 0\n")).unwrap_err();
        assert!(e.message.contains("prepare_steps = 0"), "{e}");
    }

    #[test]
    fn paths_are_relative_to_the_config_file() {
        let c = parse("domain = \"home\"\nenv_files = [\"envs/a.json\"]\nstates_per_env = 1\n")
            .unwrap();
        assert_eq!(c.env_files[0], Path::new("/base/envs/a.json"));
    }

    #[test]
    fn procthor_house_files_times_task_seeds() {
        let head = "domain = \"home\"\nstates_per_env = 1\n[procthor]\n";
        let c = parse(&format!(
            "{head}files = [\"h/a.json\", \"h/b.json\"]\ntask_seed = 5\ntask_seeds = 2\n"
        ))
        .unwrap();
        let envs = c.environments();
        assert_eq!(envs.len(), 4);
        assert_eq!(
            envs[1],
            EnvSpec::Procthor {
                path: PathBuf::from("/base/h/a.json"),
                index: 0,
                task_seed: 6
            }
        );
        assert!(matches!(&envs[2], EnvSpec::Procthor { path, .. } if path.ends_with("b.json")));
        for (bad, says) in [
            (
                "files = [\"a.json\"]\nindices = [1]\n",
                "go with procthor.file",
            ),
            ("file = \"a.jsonl\"\nfiles = [\"a.json\"]\n", "exclusive"),
            ("file = \"a.jsonl\"\n", "indices is empty"),
            ("task_seed = 1\n", "needs file"),
            ("files = [\"a.json\"]\ntask_seeds = 0\n", "task_seeds = 0"),
        ] {
            let e = parse(&format!("{head}{bad}")).unwrap_err();
            assert!(e.message.contains(says), "{bad}: {}", e.message);
        }
        // A config without the new keys keeps its dataset JSON (runs made before can resume).
        let old = parse(&format!("{head}file = \"x.jsonl\"\nindices = [0]\n")).unwrap();
        let json = old.dataset_json().to_string();
        assert!(
            !json.contains("task_seeds")
                && !json.contains("\"files\"")
                && !json.contains("sequence_tasks")
                && !json.contains("consume_served"),
            "{json}"
        );
    }

    #[test]
    fn jobs_are_deterministic_and_partitions_cover_them_once() {
        let c =
            parse("domain = \"home\"\nenvs = 5\nstates_per_env = 7\nstates_per_job = 3\n").unwrap();
        let jobs = c.jobs();
        assert_eq!(jobs, c.jobs());
        assert_eq!(jobs.len(), 15);
        let mut seen: Vec<u32> = (0..3)
            .flat_map(|i| partition_jobs(jobs.clone(), Partition { index: i, count: 3 }))
            .map(|j| j.index)
            .collect();
        seen.sort();
        assert_eq!(seen, (0..15).collect::<Vec<_>>());
        let seeds: std::collections::HashSet<u64> = jobs
            .iter()
            .flat_map(|j| j.states.iter().map(|s| s.seed))
            .collect();
        assert_eq!(seeds.len(), 35, "state seeds are distinct");
    }

    #[test]
    fn pruning_is_on_by_default_and_written_only_when_off() {
        let on = parse("domain = \"home\"\nenvs = 1\nstates_per_env = 1\n").unwrap();
        assert!(on.jobs()[0].planner.prune_objects);
        assert!(!on.dataset_json().to_string().contains("prune_objects"));
        let off = parse(
            "domain = \"home\"\nenvs = 1\nstates_per_env = 1\n[planner]\nprune_objects = false\n",
        )
        .unwrap();
        assert!(!off.jobs()[0].planner.prune_objects);
        assert!(off
            .dataset_json()
            .to_string()
            .contains("\"prune_objects\":false"));
    }

    #[test]
    fn lazy_search_is_off_by_default_and_written_only_when_on() {
        let off = parse("domain = \"home\"\nenvs = 1\nstates_per_env = 1\n").unwrap();
        assert!(!off.jobs()[0].planner.lazy);
        assert!(!off.dataset_json().to_string().contains("lazy"));
        let on = parse("domain = \"home\"\nenvs = 1\nstates_per_env = 1\n[planner]\nlazy = true\n")
            .unwrap();
        assert!(on.jobs()[0].planner.lazy);
        assert!(on.dataset_json().to_string().contains("\"lazy\":true"));
    }

    #[test]
    fn the_worker_count_is_not_part_of_the_dataset() {
        let a = parse("domain = \"home\"\nenvs = 1\nstates_per_env = 1\nworkers = 1\n").unwrap();
        let b = parse("domain = \"home\"\nenvs = 1\nstates_per_env = 1\nworkers = 2\n").unwrap();
        assert_eq!(a.dataset_json(), b.dataset_json());
    }

    #[test]
    fn partitions_parse() {
        assert_eq!(
            parse_partition("1/4").unwrap(),
            Partition { index: 1, count: 4 }
        );
        assert!(parse_partition("4/4").is_err());
        assert!(parse_partition("x").is_err());
    }
}
