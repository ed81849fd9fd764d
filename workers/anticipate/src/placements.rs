//! A home's single-placement tasks ("object at container, hand free") solved in closed form:
//! their optimal cost (what the oracle sums, 5,000 annealing proposals × up to 200 tasks) and
//! the plan that achieves it as grounded operators (what the labeller records instead of
//! searching).
use foresight_planner::world::EnvPlanner;
use foresight_schema::{Atom, Domain, Environment, Goal, ObjectLocation, State};

/// Cost of a pick and a place in the home domain (`home.pddl`: 100 each).
const PICK_AND_PLACE: u64 = 200;

/// The optimal cost of a home task "object `o` at container `c`, hand free" from a state
/// with the hand free, in closed form. 0 if `o` is there. With room at `c`: the move to
/// `o`'s container, a pick, the move to `c` and a place, moves along the metric closure of
/// the move costs (every plan moves to `o`, picks it, reaches `c` and places it; more picks
/// and places only add cost). With `c` full, the cheaper of the two plans that free a
/// place by moving one object `x` off `c`: `x` to another container first, then `o`
/// (two picks and places), or `o` set down on the way, `x` moved off, `o` fetched (three),
/// each over every choice of `x` and of where things are set down. A plan could also free
/// a place elsewhere for `x` first (four or more picks and places); the full-target cost
/// is then an upper bound. It equalled A* + LM-cut's optimum on every full target tried:
/// generated homes in `tests/oracle.rs`, and 144 costs in ProcTHOR houses 10–12
/// (docs/RESULTS.md). An object in hand is planned.
pub struct Placements {
    /// The environment these are for.
    pub env_id: String,
    /// Per task of the distribution, (object, container) when the task is one placement.
    tasks: Vec<Option<(usize, usize)>>,
    /// Each container's capacity.
    capacity: Vec<Option<u32>>,
    /// Each object's allowed containers.
    allowed: Vec<Vec<usize>>,
    /// Metric closure of the move costs, row-major over `Location::matrix_index`.
    distance: Vec<u64>,
    /// Per (from, to): the first location after `from` on a cheapest route to `to` (the
    /// closure's moves made real).
    next_hop: Vec<usize>,
    size: usize,
}

/// The shape of a cheapest plan for one placement (see [`Placements`]); container indices.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Route {
    /// The object is there already.
    There,
    /// Fetch it and put it there.
    Direct,
    /// Move `x` off the full target to `k` first.
    OtherFirst { x: usize, k: usize },
    /// Set the object down at `s`, move `x` off the full target to `k`, fetch the object.
    ObjectFirst { s: usize, x: usize, k: usize },
}

/// One step of a closed-form plan.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Step {
    /// Move between two locations (`Location::matrix_index`: 0 the start pose, container
    /// `i` at `i + 1`), a direct move of the domain.
    Move(usize, usize),
    /// Pick object (index) from container (index).
    Pick(usize, usize),
    /// Place object (index) at container (index).
    Place(usize, usize),
}

impl Placements {
    /// The closed-form placements of `env`: none outside homes.
    pub fn new(env: &Environment) -> Placements {
        let tasks = env
            .tasks
            .tasks
            .iter()
            .map(|t| match (&env.domain, &t.task.goal) {
                (Domain::Home, Goal::And(parts)) => match parts.as_slice() {
                    [Goal::Atom(Atom::At { object, container }), Goal::Atom(Atom::HandFree)] => {
                        Some((env.object_index(object)?, env.container_index(container)?))
                    }
                    _ => None,
                },
                _ => None,
            })
            .collect();
        let size = env.move_costs.size;
        let mut distance: Vec<u64> = env.move_costs.costs.iter().map(|&c| c as u64).collect();
        let mut next_hop: Vec<usize> = (0..size * size).map(|ij| ij % size).collect();
        // Floyd–Warshall: a move between two locations costs at most any route through others.
        for k in 0..size {
            for i in 0..size {
                let ik = distance[i * size + k];
                for j in 0..size {
                    let via = ik + distance[k * size + j];
                    if via < distance[i * size + j] {
                        distance[i * size + j] = via;
                        next_hop[i * size + j] = next_hop[i * size + k];
                    }
                }
            }
        }
        Placements {
            env_id: env.id.clone(),
            tasks,
            capacity: env.containers.iter().map(|c| c.capacity).collect(),
            allowed: env
                .objects
                .iter()
                .map(|o| o.allowed_containers.clone())
                .collect(),
            distance,
            next_hop,
            size,
        }
    }

    /// The objects at each container of `state` (what [`Placements::cost`] needs besides it).
    pub fn objects_at(&self, state: &State) -> Vec<Vec<usize>> {
        let mut at = vec![Vec::new(); self.capacity.len()];
        for (i, o) in state.objects.iter().enumerate() {
            if let ObjectLocation::In(c) = o.location {
                at[c].push(i);
            }
        }
        at
    }

    fn between(&self, a: usize, b: usize) -> u64 {
        self.distance[a * self.size + b]
    }

    /// The optimal cost of task `index` from `state` (`at`: [`Placements::objects_at`]),
    /// when closed-form.
    pub fn cost(&self, state: &State, at: &[Vec<usize>], index: usize) -> Option<u64> {
        self.best(state, at, index).map(|(cost, _)| cost)
    }

    /// The cheapest route for task `index` and its cost.
    fn best(&self, state: &State, at: &[Vec<usize>], index: usize) -> Option<(u64, Route)> {
        let (o, c) = self.tasks.get(index).copied().flatten()?;
        self.best_for(state, at, o, c)
    }

    /// The cheapest route to put object `o` at container `c`, and its cost.
    fn best_for(
        &self,
        state: &State,
        at: &[Vec<usize>],
        o: usize,
        c: usize,
    ) -> Option<(u64, Route)> {
        if state.holding.is_some() {
            return None;
        }
        let ObjectLocation::In(from) = state.objects[o].location else {
            return None;
        };
        if from == c {
            return Some((0, Route::There));
        }
        // Matrix indices: 0 is the start pose, container i is i + 1.
        let r = state.robot.matrix_index();
        let (f, t) = (from + 1, c + 1);
        // Room for `extra` + 1 more objects at container k.
        let room = |k: usize, extra: usize| {
            self.capacity[k].is_none_or(|cap| at[k].len() + extra < cap as usize)
        };
        if room(c, 0) {
            let cost = self.between(r, f) + self.between(f, t) + PICK_AND_PLACE;
            return Some((cost, Route::Direct));
        }
        // x off c to k, then o: r → c → k → from → c.
        let mut other_first: Option<(u64, Route)> = None;
        for &x in &at[c] {
            for &k in &self.allowed[x] {
                if k != c && room(k, 0) {
                    let moves = self.between(t, k + 1) + self.between(k + 1, f);
                    if other_first.is_none_or(|(best, _)| moves < best) {
                        other_first = Some((moves, Route::OtherFirst { x, k }));
                    }
                }
            }
        }
        let other_first = other_first.and_then(|(moves, route)| {
            let fixed = self.between(r, t) + self.between(f, t) + 2 * PICK_AND_PLACE;
            Some((moves.checked_add(fixed)?, route))
        });
        // o set down at s, x off c to k, o fetched: r → from → s → c → k → s → c.
        let mut object_first: Option<(u64, Route)> = None;
        for &s in &self.allowed[o] {
            if s == c || s == from || !room(s, 0) {
                continue;
            }
            let (sm, around) = (s + 1, self.between(f, s + 1) + 2 * self.between(s + 1, t));
            for &x in &at[c] {
                for &k in &self.allowed[x] {
                    // `from` has room once o left it; s needs room for both.
                    let fits =
                        k != c && (k == from || if k == s { room(s, 1) } else { room(k, 0) });
                    if fits {
                        let moves = around + self.between(t, k + 1) + self.between(k + 1, sm);
                        if object_first.is_none_or(|(best, _)| moves < best) {
                            object_first = Some((moves, Route::ObjectFirst { s, x, k }));
                        }
                    }
                }
            }
        }
        let object_first = object_first.and_then(|(moves, route)| {
            let fixed = self.between(r, f) + 3 * PICK_AND_PLACE;
            Some((moves.checked_add(fixed)?, route))
        });
        match (other_first, object_first) {
            // Ties go to the plan with fewer picks and places.
            (Some(a), Some(b)) => Some(if b.0 < a.0 { b } else { a }),
            (a, b) => a.or(b),
        }
    }

    /// [`Placements::plan_all`] for many objects (`todo`, those not where `placements`
    /// wants them): each next object the one whose closed-form plan from where the robot
    /// is costs least. `None` where none can be placed next, or the plans move an object
    /// placed earlier away.
    fn plan_nearest_first(
        &self,
        state: &State,
        at: &[Vec<usize>],
        placements: &[(usize, usize)],
        mut todo: Vec<(usize, usize)>,
    ) -> Option<(u64, Vec<Step>)> {
        let (mut now, mut now_at) = (state.clone(), at.to_vec());
        let (mut steps, mut total) = (Vec::new(), 0u64);
        while !todo.is_empty() {
            let (k, _) = todo
                .iter()
                .enumerate()
                .filter_map(|(k, &(o, c))| Some((k, self.best_for(&now, &now_at, o, c)?.0)))
                .min_by_key(|&(k, cost)| (cost, k))?;
            let (o, c) = todo.remove(k);
            total += self.place_next(&mut now, &mut now_at, o, c, &mut steps)?;
        }
        all_placed(&now, placements).then_some((total, steps))
    }

    /// [`Placements::plan_for`] from `now` (objects by container `now_at`), both brought
    /// to the state its steps reach.
    fn place_next(
        &self,
        now: &mut State,
        now_at: &mut [Vec<usize>],
        o: usize,
        c: usize,
        steps: &mut Vec<Step>,
    ) -> Option<u64> {
        let first = steps.len();
        let cost = self.plan_for(now, now_at, o, c, steps)?;
        for &step in &steps[first..] {
            simulate(now, now_at, step);
        }
        Some(cost)
    }

    /// The moves of a cheapest route between locations `a` and `b` (matrix indices),
    /// appended to `out`.
    fn route(&self, a: usize, b: usize, out: &mut Vec<Step>) {
        let mut here = a;
        while here != b {
            let next = self.next_hop[here * self.size + b];
            out.push(Step::Move(here, next));
            here = next;
        }
    }

    /// A plan of [`Placements::cost`]'s cost for task `index` from `state`, when
    /// closed-form: its cost and steps.
    pub fn plan(&self, state: &State, at: &[Vec<usize>], index: usize) -> Option<(u64, Vec<Step>)> {
        let (o, c) = self.tasks.get(index).copied().flatten()?;
        let mut steps = Vec::new();
        let cost = self.plan_for(state, at, o, c, &mut steps)?;
        Some((cost, steps))
    }

    /// Appends to `steps` a cheapest plan putting object `o` at container `c` from `state`
    /// with the hand free; returns its cost.
    fn plan_for(
        &self,
        state: &State,
        at: &[Vec<usize>],
        o: usize,
        c: usize,
        steps: &mut Vec<Step>,
    ) -> Option<u64> {
        let (cost, route) = self.best_for(state, at, o, c)?;
        let ObjectLocation::In(from) = state.objects[o].location else {
            unreachable!("best found a route for an object in a container")
        };
        let mut here = state.robot.matrix_index();
        let mut go = |to: usize, steps: &mut Vec<Step>| {
            self.route(here, to + 1, steps);
            here = to + 1;
        };
        let mut carry = |item: usize, a: usize, b: usize, steps: &mut Vec<Step>| {
            go(a, steps);
            steps.push(Step::Pick(item, a));
            go(b, steps);
            steps.push(Step::Place(item, b));
        };
        match route {
            Route::There => {}
            Route::Direct => carry(o, from, c, steps),
            Route::OtherFirst { x, k } => {
                carry(x, c, k, steps);
                carry(o, from, c, steps);
            }
            Route::ObjectFirst { s, x, k } => {
                carry(o, from, s, steps);
                carry(x, c, k, steps);
                carry(o, s, c, steps);
            }
        }
        Some(cost)
    }

    /// A plan putting every object of `placements` (object, container) where it names,
    /// hand free at the end, from `state` with the hand free: the objects not there yet
    /// placed one after another, each by its closed-form plan from where the previous left
    /// the robot, in the cheapest order (all orders of at most [`MOST_PERMUTED`] objects;
    /// with more, the cheapest next object each time: a preparation's dozens); an order
    /// whose later plans move an object placed earlier is not taken. `None` where no order
    /// works. Optimal for one object; for several,
    /// a plan that carries each object once, which is at least as cheap as any other such
    /// plan when every target has room (a cheaper plan would have to set an object down
    /// on the way, for an extra pick and place). Its cost and steps.
    pub fn plan_all(
        &self,
        state: &State,
        at: &[Vec<usize>],
        placements: &[(usize, usize)],
    ) -> Option<(u64, Vec<Step>)> {
        let todo: Vec<(usize, usize)> = placements
            .iter()
            .copied()
            .filter(|&(o, c)| state.objects[o].location != ObjectLocation::In(c))
            .collect();
        if state.holding.is_some() {
            return None;
        }
        if todo.len() > MOST_PERMUTED {
            return self.plan_nearest_first(state, at, placements, todo);
        }
        let mut best: Option<(u64, Vec<Step>)> = None;
        let mut order: Vec<usize> = (0..todo.len()).collect();
        loop {
            let (mut now, mut now_at) = (state.clone(), at.to_vec());
            let mut steps = Vec::new();
            let total: Option<u64> = order.iter().try_fold(0, |total, &k| {
                let (o, c) = todo[k];
                Some(total + self.place_next(&mut now, &mut now_at, o, c, &mut steps)?)
            });
            if let Some(total) = total {
                if all_placed(&now, placements) && best.as_ref().is_none_or(|(b, _)| total < *b) {
                    best = Some((total, steps));
                }
            }
            if !next_permutation(&mut order) {
                break;
            }
        }
        best
    }

    /// Task `index`'s closed-form plan from `state` (grounded as `bits` by `planner`) as
    /// the planner's operators, checked step by step against their preconditions; with its
    /// cost, which the operators' costs add up to. `None` where the task is not closed-form
    /// here, or (a defect this guards against) a step does not apply or the costs differ.
    pub fn grounded_plan(
        &self,
        env: &Environment,
        planner: &mut EnvPlanner,
        state: &State,
        at: &[Vec<usize>],
        bits: &[u64],
        index: usize,
    ) -> Option<(u64, Vec<u32>)> {
        let (cost, steps) = self.plan(state, at, index)?;
        ground(env, planner, bits, &steps, cost)
    }
}

/// The most objects [`Placements::plan_all`] orders every way (4! = 24 orders).
pub const MOST_PERMUTED: usize = 4;

/// Whether every object of `placements` (object, container) is where it names in `state`.
fn all_placed(state: &State, placements: &[(usize, usize)]) -> bool {
    placements
        .iter()
        .all(|&(o, c)| state.objects[o].location == ObjectLocation::In(c))
}

/// `state` and its objects by container after `step`.
fn simulate(state: &mut State, at: &mut [Vec<usize>], step: Step) {
    match step {
        Step::Move(_, to) => {
            state.robot = match to {
                0 => foresight_schema::Location::Start,
                i => foresight_schema::Location::Container(i - 1),
            }
        }
        Step::Pick(o, c) => {
            state.objects[o].location = ObjectLocation::Held;
            state.holding = Some(o);
            at[c].retain(|&x| x != o);
        }
        Step::Place(o, c) => {
            state.objects[o].location = ObjectLocation::In(c);
            state.holding = None;
            at[c].push(o);
        }
    }
}

/// Steps `order` to the next permutation in lexicographic order; `false` after the last.
fn next_permutation(order: &mut [usize]) -> bool {
    let Some(i) = (1..order.len()).rev().find(|&i| order[i - 1] < order[i]) else {
        return false;
    };
    let j = (i..order.len())
        .rev()
        .find(|&j| order[j] > order[i - 1])
        .expect("order[i] is one");
    order.swap(i - 1, j);
    order[i..].reverse();
    true
}

/// `steps` from `bits` as `planner`'s operators, each found by schema and arguments and
/// checked against the state it applies in; `None` where one does not apply or their costs
/// do not add up to `cost` (a defect this guards against).
pub fn ground(
    env: &Environment,
    planner: &mut EnvPlanner,
    bits: &[u64],
    steps: &[Step],
    cost: u64,
) -> Option<(u64, Vec<u32>)> {
    let location = |m: usize| match m {
        0 => "start",
        i => env.containers[i - 1].id.as_str(),
    };
    let mut now = bits.to_vec();
    planner.task.fit(&mut now);
    let mut operators = Vec::with_capacity(steps.len());
    let mut total = 0;
    for &step in steps {
        let (action, ids) = match step {
            Step::Move(a, b) => ("move", [location(a), location(b)]),
            Step::Pick(i, c) => ("pick", [env.objects[i].id.as_str(), location(c + 1)]),
            Step::Place(i, c) => ("place", [env.objects[i].id.as_str(), location(c + 1)]),
        };
        let args = [planner.object_of(ids[0])?, planner.object_of(ids[1])?];
        let op = planner.applicable_operator(&now, action, &args)?;
        total += planner.task.operators[op as usize].cost;
        now = planner.apply(&now, &[op]);
        operators.push(op);
    }
    (total == cost).then_some((cost, operators))
}
