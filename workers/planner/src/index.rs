//! Indices over a grounded task's operators that depend on neither the initial state nor the
//! goal, built once per task (so once per environment, see [`crate::world::EnvPlanner`]) and
//! shared by every search: before each search, rebuilding them was about half of home
//! labelling, where pruning keeps every operator and searches expand a handful of states.
use crate::ground::GroundTask;
use crate::heuristics::relaxed::{ProjectedBase, RelaxedBase};
use crate::heuristics::transport::Carrying;
use crate::rows::Rows;
use crate::search::SuccessorGenerator;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::OnceLock;
use std::time::{Duration, Instant};

/// What every search of a task reads: operators by atom and atoms by object; and, built by
/// the first search that keeps every operator (pruning keeps them all in homes, almost never
/// in restaurants, where building them for nothing was a tenth of a 31-location `plan`), the
/// relaxation and the successor generator over all operators; and, built by the first large
/// search of the optimal portfolio, the parameter projection of every operator. How long
/// those three took is counted ([`TaskIndex::lazy_build_time`]; approximate where threads
/// build them at once).
#[derive(Debug, Clone)]
pub(crate) struct TaskIndex {
    /// For each atom, the operators adding it, ascending.
    pub(crate) adders: Rows,
    /// For each atom, the operators deleting it, ascending.
    pub(crate) deleters: Rows,
    /// For each object, the atoms mentioning it, ascending.
    pub(crate) atoms_of_object: Rows,
    /// Atoms that some operator needs false.
    pub(crate) negated_by_operators: Vec<bool>,
    /// Atoms that every operator needing them only deletes (pruning's "obstructive" atoms,
    /// before the goal is taken into account).
    pub(crate) only_deleted_by_users: Vec<bool>,
    /// The delete relaxation of every operator, without a goal ([`TaskIndex::relaxed`]).
    relaxed: OnceLock<RelaxedBase>,
    /// Applicable-operator lookup over every operator ([`TaskIndex::successors`]).
    successors: OnceLock<SuccessorGenerator>,
    /// The parameter projection of every operator ([`TaskIndex::projected`]).
    projected: OnceLock<Option<ProjectedBase>>,
    /// The robot-carries-items structure, if the task has one ([`TaskIndex::carrying`]).
    carrying: OnceLock<Option<Carrying>>,
    /// Nanoseconds spent building the four above.
    lazy_nanos: Nanos,
}

/// A counter of nanoseconds that threads add to (cloned with its value).
#[derive(Debug, Default)]
struct Nanos(AtomicU64);

impl Clone for Nanos {
    fn clone(&self) -> Self {
        Nanos(AtomicU64::new(self.0.load(Ordering::Relaxed)))
    }
}

impl TaskIndex {
    /// Builds the indices of `task`.
    pub(crate) fn new(task: &GroundTask) -> Self {
        let n_atoms = task.atoms.len();
        let ops_with = |atoms: fn(&crate::ground::Operator) -> &[u32]| {
            Rows::from_pairs(
                n_atoms,
                task.operators
                    .iter()
                    .enumerate()
                    .flat_map(move |(i, o)| atoms(o).iter().map(move |&a| (a, i as u32))),
            )
        };
        let mut negated_by_operators = vec![false; n_atoms];
        let mut only_deleted_by_users = vec![true; n_atoms];
        for o in &task.operators {
            for &a in o.pre_neg() {
                negated_by_operators[a as usize] = true;
            }
            for &a in o.pre_pos() {
                if !(o.add().is_empty() && o.del() == [a]) {
                    only_deleted_by_users[a as usize] = false;
                }
            }
        }
        Self {
            adders: ops_with(|o| o.add()),
            deleters: ops_with(|o| o.del()),
            atoms_of_object: Rows::from_pairs(
                task.objects.len(),
                task.atoms
                    .iter()
                    .enumerate()
                    .flat_map(|(a, (_, args))| args.iter().map(move |&o| (o, a as u32))),
            ),
            negated_by_operators,
            only_deleted_by_users,
            relaxed: OnceLock::new(),
            successors: OnceLock::new(),
            projected: OnceLock::new(),
            carrying: OnceLock::new(),
            lazy_nanos: Nanos::default(),
        }
    }

    /// The delete relaxation of every operator of `task` (the task this index is of).
    pub(crate) fn relaxed(&self, task: &GroundTask) -> &RelaxedBase {
        self.relaxed
            .get_or_init(|| self.timed(|| RelaxedBase::new(task)))
    }

    /// The parameter projection of every operator of `task` (the task this index is of),
    /// from which large searches cut theirs; `None` where projecting merges little.
    pub(crate) fn projected(&self, task: &GroundTask) -> Option<&ProjectedBase> {
        self.projected
            .get_or_init(|| self.timed(|| ProjectedBase::new(task)))
            .as_ref()
    }

    /// The carrying structure of `task` (the task this index is of), for the transport bound.
    pub(crate) fn carrying(&self, task: &GroundTask) -> Option<&Carrying> {
        self.carrying
            .get_or_init(|| self.timed(|| Carrying::detect(task)))
            .as_ref()
    }

    /// Applicable-operator lookup over every operator of `task` (the task this index is of).
    pub(crate) fn successors(&self, task: &GroundTask) -> &SuccessorGenerator {
        self.successors.get_or_init(|| {
            self.timed(|| {
                let all: Vec<u32> = (0..task.operators.len() as u32).collect();
                SuccessorGenerator::new(task, &all)
            })
        })
    }

    /// `build()`, its time added to the time spent building shared structures.
    fn timed<T>(&self, build: impl FnOnce() -> T) -> T {
        let before = self.lazy_nanos.0.load(Ordering::Relaxed);
        let start = Instant::now();
        let built = build();
        let elapsed = start.elapsed().as_nanos() as u64;
        // A nested build (the projection reads the relaxation) has added its own time
        // meanwhile: count it once.
        let nested = self.lazy_nanos.0.load(Ordering::Relaxed) - before;
        self.lazy_nanos
            .0
            .fetch_add(elapsed.saturating_sub(nested), Ordering::Relaxed);
        built
    }

    /// Time spent building the shared structures so far.
    pub(crate) fn lazy_build_time(&self) -> Duration {
        Duration::from_nanos(self.lazy_nanos.0.load(Ordering::Relaxed))
    }
}
