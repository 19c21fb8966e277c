//! The live traffic state and its step function (the paper's Section III, Tables 2-3,
//! Algorithms 2-4), laid out for speed.
//!
//! ## From the paper's classes to arrays
//! - **Vehicle** (id, edge id, category, state, current speed, time to complete the edge): a
//!   structure of arrays indexed by a dense slot `0..n_vehicles` (`v_id`, `v_arc`, `v_pos` = metres
//!   driven along the arc, `v_speed`, `v_cat`, `v_state` = the [`TrafficState`] of its arc this
//!   step). Time to complete is derived on demand ([`Simulation::time_to_complete_s`]). A vehicle
//!   that leaves is swap-removed, so the arrays only ever hold vehicles on the road.
//! - **Edge** (category, length, forward/backward traffic, vehicle lists, travel times): the
//!   constants are [`ModelTables`]; the traffic is the contiguous per-arc counter `load` (one f32
//!   per directed arc, so an undirected edge's forward and backward traffic are its two arcs).
//!   Vehicle lists are not stored: the step only needs per-arc sums, and `v_arc` is the list.
//!   Travel times are the predictor's output (see [`crate::Predictor`]).
//! - **Node** (connections, open flag, Gaussian mean/sigma, external vehicle count): the CSR of
//!   the [`RoadNetwork`], the open flags in [`ModelTables`], and `inflow_mean` per open node (the
//!   last count drawn = the next mean; sigma is global).
//!
//! ## One step (dt)
//! 1. Flow conservation (Step 1): `load[arc]` = sum of the vehicle weights on it. It is rebuilt
//!    while the vehicles move (each adds its weight to the arc it ends the step on), so the step
//!    reads the vehicle arrays once.
//! 2. Speed (Algorithm 2, Steps 2-3): each vehicle drives at the law's speed for its arc's
//!    occupancy, capped by its category's maximum speed, never below the arc's jam speed.
//!    Updates are synchronous: every vehicle sees the occupancy of the start of the step.
//! 3. It advances `speed * dt`; at the end of its arc it picks the next arc by Algorithm 4 with the
//!    Algorithm 3 transform, or leaves at an open node, carrying the remaining distance over.
//! 4. External inflow at open nodes (the Gaussian process), every `inflow.period_s`.
//!
//! All randomness comes from one ChaCha8 stream seeded from the run's seed.

use std::sync::Arc;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use tdroute_common::network::NO_ARC;
use tdroute_common::RoadNetwork;

use crate::config::{InflowConfig, ModelConfig};
use crate::model_tables::ModelTables;
use crate::speed_law::{continuous_speed, paper_speed, traffic_state, SpeedLaw, TrafficState};
use crate::turn::TurnTransform;

/// Every this many steps the vehicle arrays are re-sorted by arc, so the per-arc gathers and
/// scatters of the step walk memory nearly in order (vehicles change arcs slowly).
pub const SORT_EVERY_STEPS: u64 = 32;

/// At most this many arc ends are crossed by one vehicle in one step (chains of very short arcs);
/// a vehicle that would cross more stops at the start of the last arc reached.
pub const MAX_HOPS_PER_STEP: usize = 32;

/// The most vehicles a simulation holds: external inflow stops adding vehicles at this
/// population (a few GB of state), so no configuration grows memory without bound.
pub const MAX_POPULATION: usize = 100_000_000;

/// What a vehicle at the end of an arc does next (Algorithm 4).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum NextArc {
    /// Drive onto this arc.
    Arc(u32),
    /// Leave the network (the paper's edge id -1); only at open nodes.
    Exit,
    /// No way on (a closed node with no out-arc): wait at the end of the arc.
    Wait,
}

/// Running totals since the simulation was created.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct StepCounters {
    /// Steps taken.
    pub steps: u64,
    /// Vehicles placed at t = 0.
    pub initial: u64,
    /// Vehicles that entered at open nodes (external traffic).
    pub entered: u64,
    /// Vehicles that left at open nodes.
    pub exited: u64,
    /// Arc ends crossed onto a next arc.
    pub hops: u64,
    /// Of those, U-turns (only at dead ends).
    pub u_turns: u64,
    /// Times a vehicle found no way on and waited.
    pub waits: u64,
}

/// The live traffic state. `Clone` gives an independent copy (the network and the constant
/// tables are shared through `Arc`).
#[derive(Debug, Clone)]
pub struct Simulation {
    net: Arc<RoadNetwork>,
    tables: Arc<ModelTables>,
    alpha: f32,
    beta: f32,
    dt: f32,
    dt_s: f64,
    transform: TurnTransform,
    jam_weight: f32,
    exit_weight: f32,
    inflow: InflowConfig,
    seed: u64,
    // Vehicles, structure of arrays.
    v_id: Vec<u32>,
    v_arc: Vec<u32>,
    v_pos: Vec<f32>,
    v_speed: Vec<f32>,
    v_cat: Vec<u8>,
    v_state: Vec<u8>,
    /// Per arc: sum of the weights of the vehicles on it now (kept up to date by every move).
    load: Vec<f32>,
    /// Scratch: the next step's `load`, built while vehicles move, then swapped in.
    load_next: Vec<f32>,
    /// Scratch: indices of the vehicles that reached the end of their arc this step.
    crossing: Vec<u32>,
    /// Scratch for the periodic sort by arc.
    sort: SortScratch,
    /// Per open node (same order as `tables.open_nodes`): mean of the next Gaussian draw.
    inflow_mean: Vec<f32>,
    next_inflow_s: f64,
    rng: ChaCha8Rng,
    time_s: f64,
    next_id: u32,
    counters: StepCounters,
}

impl Simulation {
    /// A fresh state: `n_vehicles` placed uniformly over the road length (an arc with probability
    /// proportional to its length, then a uniform position on it), categories drawn by share.
    ///
    /// Panics if `cfg` fails [`ModelConfig::validate`] or [`ModelConfig::check_network`]: call
    /// those on user input first.
    pub fn new(net: Arc<RoadNetwork>, cfg: &ModelConfig, n_vehicles: usize, seed: u64) -> Self {
        if let Err(e) = cfg.validate().and_then(|_| cfg.check_network(&net)) {
            panic!("invalid model config: {e}");
        }
        let tables = Arc::new(ModelTables::new(&net, cfg));
        let n_open = tables.open_nodes.len();
        let mut sim = Simulation {
            load: vec![0.0; net.n_arcs()],
            load_next: vec![0.0; net.n_arcs()],
            crossing: Vec::new(),
            sort: SortScratch::default(),
            net,
            alpha: cfg.alpha,
            beta: cfg.beta,
            dt: cfg.dt_s as f32,
            dt_s: cfg.dt_s,
            transform: cfg.turn_transform,
            jam_weight: cfg.jam_weight,
            exit_weight: cfg.exit_weight,
            inflow: cfg.inflow.clone(),
            seed,
            v_id: Vec::with_capacity(n_vehicles),
            v_arc: Vec::with_capacity(n_vehicles),
            v_pos: Vec::with_capacity(n_vehicles),
            v_speed: Vec::with_capacity(n_vehicles),
            v_cat: Vec::with_capacity(n_vehicles),
            v_state: Vec::with_capacity(n_vehicles),
            inflow_mean: vec![cfg.inflow.initial_mean; n_open],
            next_inflow_s: 0.0,
            rng: ChaCha8Rng::seed_from_u64(seed),
            time_s: 0.0,
            next_id: 0,
            counters: StepCounters::default(),
            tables,
        };
        let total = sim.tables.length_cdf.last().copied().unwrap_or(0.0);
        if total > 0.0 {
            for _ in 0..n_vehicles {
                let u = sim.rng.gen::<f64>() * total;
                let arc = sim
                    .tables
                    .length_cdf
                    .partition_point(|&c| c <= u)
                    .min(sim.net.n_arcs() - 1);
                let len = sim.net.length_m(arc);
                let pos = (sim.rng.gen::<f32>() * len).min(len * 0.999_999);
                let cat = sim.draw_category();
                sim.push_vehicle(arc as u32, pos, cat);
            }
        }
        sim.counters.initial = sim.v_arc.len() as u64;
        sim.refresh_load();
        sim
    }

    /// Makes `self` an exact copy of `src`, reusing `self`'s buffers (no allocation once the
    /// buffers are large enough).
    pub fn copy_from(&mut self, src: &Simulation) {
        self.net = src.net.clone();
        self.tables = src.tables.clone();
        self.alpha = src.alpha;
        self.beta = src.beta;
        self.dt = src.dt;
        self.dt_s = src.dt_s;
        self.transform = src.transform;
        self.jam_weight = src.jam_weight;
        self.exit_weight = src.exit_weight;
        self.inflow.clone_from(&src.inflow);
        self.seed = src.seed;
        self.v_id.clone_from(&src.v_id);
        self.v_arc.clone_from(&src.v_arc);
        self.v_pos.clone_from(&src.v_pos);
        self.v_speed.clone_from(&src.v_speed);
        self.v_cat.clone_from(&src.v_cat);
        self.v_state.clone_from(&src.v_state);
        self.load.clone_from(&src.load);
        self.load_next.resize(src.load.len(), 0.0);
        self.inflow_mean.clone_from(&src.inflow_mean);
        self.next_inflow_s = src.next_inflow_s;
        self.rng = src.rng.clone();
        self.time_s = src.time_s;
        self.next_id = src.next_id;
        self.counters = src.counters;
    }

    /// Makes room for `additional` more vehicles than are on the road now (vehicle arrays and the
    /// per-step scratch), so inflow up to that many does not reallocate during a step. A no-op
    /// while the capacity suffices.
    pub fn reserve_vehicles(&mut self, additional: usize) {
        let want = self.v_arc.len() + additional;
        fn room<T>(v: &mut Vec<T>, want: usize) {
            v.reserve(want.saturating_sub(v.len()));
        }
        // The periodic sort swaps each vehicle array with its scratch buffer, so both sides of
        // every swap need the room.
        room(&mut self.v_id, want);
        room(&mut self.v_arc, want);
        room(&mut self.sort.u32s, want);
        room(&mut self.sort.perm, want);
        room(&mut self.v_pos, want);
        room(&mut self.v_speed, want);
        room(&mut self.sort.f32s, want);
        room(&mut self.v_cat, want);
        room(&mut self.v_state, want);
        room(&mut self.sort.u8s, want);
        room(&mut self.crossing, want);
    }

    /// Vehicles the arrays hold without reallocating.
    pub fn vehicle_capacity(&self) -> usize {
        self.v_arc.capacity().min(self.v_pos.capacity())
    }

    /// Restarts the random stream from `seed` (the predictor gives its rollout copy a stream of
    /// its own, derived from the run's seed and the live step count).
    pub fn reseed(&mut self, seed: u64) {
        self.rng = ChaCha8Rng::seed_from_u64(seed);
    }

    /// The network simulated (shared with the predictor's rollout copy).
    pub fn net(&self) -> &Arc<RoadNetwork> {
        &self.net
    }
    /// The precomputed per-arc and per-category constants.
    pub fn tables(&self) -> &ModelTables {
        &self.tables
    }
    /// The seed the run started from (recorded in every snapshot's header).
    pub fn seed(&self) -> u64 {
        self.seed
    }
    /// Occupancy threshold alpha (free flow up to it).
    pub fn alpha(&self) -> f32 {
        self.alpha
    }
    /// Occupancy threshold beta (jam above it).
    pub fn beta(&self) -> f32 {
        self.beta
    }
    /// Step length (s).
    pub fn dt_s(&self) -> f64 {
        self.dt_s
    }
    /// The speed law in use.
    pub fn speed_law(&self) -> SpeedLaw {
        self.tables.law
    }
    /// The next-arc transform in use.
    pub fn turn_transform(&self) -> TurnTransform {
        self.transform
    }
    /// Simulation time (s) of the current state.
    pub fn time_s(&self) -> f64 {
        self.time_s
    }
    /// Vehicles on the network now.
    pub fn n_vehicles(&self) -> usize {
        self.v_arc.len()
    }
    /// Totals since the start (steps, vehicles placed, entered, exited).
    pub fn counters(&self) -> StepCounters {
        self.counters
    }
    /// Stable id of each vehicle, in the order of the other per-vehicle slices.
    pub fn vehicle_ids(&self) -> &[u32] {
        &self.v_id
    }
    /// The arc each vehicle is on.
    pub fn vehicle_arcs(&self) -> &[u32] {
        &self.v_arc
    }
    /// Each vehicle's distance from the start of its arc (m).
    pub fn vehicle_positions_m(&self) -> &[f32] {
        &self.v_pos
    }
    /// Speed each vehicle drove at in the last step (m/s; 0 before the first step).
    pub fn vehicle_speeds_mps(&self) -> &[f32] {
        &self.v_speed
    }
    /// Each vehicle's category (index into the config's vehicle categories).
    pub fn vehicle_categories(&self) -> &[u8] {
        &self.v_cat
    }
    /// [`TrafficState`] (as u8) of each vehicle's arc in the last step.
    pub fn vehicle_states(&self) -> &[u8] {
        &self.v_state
    }
    /// Time (s) vehicle `i` needs to finish its arc at its current speed (Table 2).
    pub fn time_to_complete_s(&self, i: usize) -> f32 {
        let left = self.net.length_m(self.v_arc[i] as usize) - self.v_pos[i];
        let v = if self.v_speed[i] > 0.0 {
            self.v_speed[i]
        } else {
            self.tables.arcs[self.v_arc[i] as usize].free_flow_mps
        };
        left.max(0.0) / v
    }

    /// Occupancy of `arc` with the vehicles on it now.
    pub fn occupancy(&self, arc: usize) -> f32 {
        self.load[arc] * self.tables.arcs[arc].occ_factor
    }

    /// Recomputes every arc's load from scratch (Step 1). The step keeps `load` current by
    /// itself; this is for tests and after bulk changes.
    pub fn refresh_load(&mut self) {
        self.load.fill(0.0);
        let cat_load = &self.tables.cat_load;
        for (&a, &c) in self.v_arc.iter().zip(&self.v_cat) {
            self.load[a as usize] += cat_load[c as usize];
        }
    }

    /// Puts a vehicle on `arc` at `pos_m` metres (for tests and scenario set-up). Counts as
    /// neither initial nor entered.
    pub fn add_vehicle(&mut self, arc: u32, pos_m: f32, category: u8) {
        assert!((arc as usize) < self.net.n_arcs());
        assert!((category as usize) < self.tables.cat_vmax.len());
        let len = self.net.length_m(arc as usize);
        self.push_vehicle(arc, pos_m.clamp(0.0, len), category);
        self.load[arc as usize] += self.tables.cat_load[category as usize];
    }

    /// Advances by `seconds` (rounded to whole steps).
    pub fn advance(&mut self, seconds: f64) {
        let n = (seconds / self.dt_s).round().max(0.0) as u64;
        for _ in 0..n {
            self.step();
        }
    }

    /// One step of `dt`.
    pub fn step(&mut self) {
        self.step_impl::<false>(&mut [], &mut []);
    }

    /// One step that also adds each vehicle's speed to `speed_sum[arc]` and 1 to `count[arc]` of
    /// the arc it drove on (both `n_arcs` long); the predictor's slot means come from these.
    pub fn step_recording(&mut self, speed_sum: &mut [f32], count: &mut [u32]) {
        assert_eq!(speed_sum.len(), self.net.n_arcs());
        assert_eq!(count.len(), self.net.n_arcs());
        self.step_impl::<true>(speed_sum, count);
    }

    fn step_impl<const REC: bool>(&mut self, speed_sum: &mut [f32], count: &mut [u32]) {
        if self.counters.steps.is_multiple_of(SORT_EVERY_STEPS) {
            self.sort_by_arc();
        }
        #[cfg(debug_assertions)]
        let before = (self.v_arc.len() as u64, self.counters);
        match self.tables.law {
            SpeedLaw::Continuous => self.move_all::<false, REC>(speed_sum, count),
            SpeedLaw::Paper => self.move_all::<true, REC>(speed_sum, count),
        }
        if self.time_s + 0.5 * self.dt_s >= self.next_inflow_s {
            self.external_inflow();
            self.next_inflow_s += self.inflow.period_s;
        }
        self.time_s += self.dt_s;
        self.counters.steps += 1;
        #[cfg(debug_assertions)]
        {
            let (n0, c0) = before;
            let c = self.counters;
            debug_assert_eq!(
                self.v_arc.len() as u64 + (c.exited - c0.exited),
                n0 + (c.entered - c0.entered),
                "flow conservation"
            );
        }
    }

    /// Steps 2-3 for every vehicle: speed, advance, arc ends; builds the next step's load.
    ///
    /// Two passes so the hot one touches only flat arrays: pass A computes every speed and
    /// position and notes who reached an arc end; pass B moves those onto their next arcs (in
    /// descending index order, so a swap-remove only ever pulls in a finished vehicle).
    fn move_all<const PAPER: bool, const REC: bool>(
        &mut self,
        speed_sum: &mut [f32],
        count: &mut [u32],
    ) {
        let tables = Arc::clone(&self.tables);
        let arcs = &tables.arcs[..];
        let vmax = &tables.cat_vmax[..];
        let weight = &tables.cat_load[..];
        let (alpha, beta, dt) = (self.alpha, self.beta, self.dt);
        let load = &self.load[..];
        let next = &mut self.load_next[..];
        next.fill(0.0);
        self.crossing.clear();
        let vehicles = self
            .v_arc
            .iter()
            .zip(self.v_pos.iter_mut())
            .zip(self.v_cat.iter())
            .zip(self.v_speed.iter_mut().zip(self.v_state.iter_mut()));
        for (i, (((&a, pos), &c), (speed, state))) in vehicles.enumerate() {
            let a = a as usize;
            let ac = arcs[a];
            let occ = load[a] * ac.occ_factor;
            let road = if PAPER {
                paper_speed(occ, alpha, beta, ac.free_flow_mps, ac.jam_mps)
            } else {
                continuous_speed(occ, alpha, beta, ac.free_flow_mps, ac.jam_mps)
            };
            let v = road.min(vmax[c as usize]).max(ac.jam_mps);
            *speed = v;
            *state = traffic_state(occ, alpha, beta) as u8;
            if REC {
                speed_sum[a] += v;
                count[a] += 1;
            }
            let p = *pos + v * dt;
            *pos = p;
            if p < ac.length_m {
                next[a] += weight[c as usize];
            } else {
                self.crossing.push(i as u32);
            }
        }
        let crossing = std::mem::take(&mut self.crossing);
        for &i in crossing.iter().rev() {
            let i = i as usize;
            let a = self.v_arc[i] as usize;
            let rem = self.v_pos[i] - arcs[a].length_m;
            if self.cross(i, a, rem) {
                let b = self.v_arc[i] as usize;
                self.load_next[b] += weight[self.v_cat[i] as usize];
            }
        }
        self.crossing = crossing;
        std::mem::swap(&mut self.load, &mut self.load_next);
    }

    /// Vehicle `i` reached the end of `arc` with `rem` metres still to drive this step. Returns
    /// false if it left the network (its slot then holds the former last vehicle).
    fn cross(&mut self, i: usize, mut arc: usize, mut rem: f32) -> bool {
        for _ in 0..MAX_HOPS_PER_STEP {
            let node = self.net.head(arc);
            match self.draw_next(node, Some(arc as u32)) {
                NextArc::Exit => {
                    self.remove_vehicle(i);
                    self.counters.exited += 1;
                    return false;
                }
                NextArc::Wait => {
                    self.counters.waits += 1;
                    self.v_arc[i] = arc as u32;
                    self.v_pos[i] = self.net.length_m(arc);
                    return true;
                }
                NextArc::Arc(b) => {
                    self.counters.hops += 1;
                    if self.net.twin(arc) == b {
                        self.counters.u_turns += 1;
                    }
                    arc = b as usize;
                    let len = self.net.length_m(arc);
                    if rem < len {
                        self.v_arc[i] = b;
                        self.v_pos[i] = rem;
                        return true;
                    }
                    rem -= len;
                }
            }
        }
        self.v_arc[i] = arc as u32;
        self.v_pos[i] = 0.0;
        true
    }

    /// Calls `f` with every choice a vehicle has at `node` and its (unnormalised) weight, in a
    /// fixed order: the out-arcs in CSR order, then the exit. `from` is the arc it arrives on
    /// (`None` for a vehicle entering from outside: no exit and no U-turn rule then).
    ///
    /// Algorithm 4: each out-arc weighs the Algorithm 3 transform of its occupancy (its forward
    /// traffic); the twin of `from` (a U-turn) is left out unless there is no other choice at all
    /// (a dead end); at an open node, leaving weighs `exit_weight`.
    pub fn for_each_choice(&self, node: u32, from: Option<u32>, mut f: impl FnMut(NextArc, f32)) {
        let twin = from.map_or(NO_ARC, |a| self.net.twin(a as usize));
        let mut any = false;
        for b in self.net.out_arcs(node) {
            if b as u32 == twin {
                continue;
            }
            any = true;
            let w =
                self.transform
                    .weight(self.occupancy(b), self.alpha, self.beta, self.jam_weight);
            f(NextArc::Arc(b as u32), w);
        }
        if from.is_some() && self.tables.open[node as usize] && self.exit_weight > 0.0 {
            any = true;
            f(NextArc::Exit, self.exit_weight);
        }
        if !any && twin != NO_ARC {
            f(NextArc::Arc(twin), 1.0);
        }
    }

    /// The choices at `node` with their probabilities (normalised weights), for tests and tools.
    pub fn choice_probabilities(&self, node: u32, from: Option<u32>) -> Vec<(NextArc, f64)> {
        let mut v = Vec::new();
        self.for_each_choice(node, from, |c, w| v.push((c, w as f64)));
        let total: f64 = v.iter().map(|x| x.1).sum();
        for x in &mut v {
            x.1 /= total;
        }
        v
    }

    /// Draws one choice at `node` in proportion to the weights of [`Self::for_each_choice`].
    pub fn draw_next(&mut self, node: u32, from: Option<u32>) -> NextArc {
        let mut total = 0.0f32;
        self.for_each_choice(node, from, |_, w| total += w);
        if total <= 0.0 {
            return NextArc::Wait;
        }
        let u = self.rng.gen::<f32>() * total;
        let (mut cum, mut pick, mut last) = (0.0f32, None, NextArc::Wait);
        self.for_each_choice(node, from, |c, w| {
            if pick.is_none() && w > 0.0 {
                cum += w;
                last = c;
                if u < cum {
                    pick = Some(c);
                }
            }
        });
        pick.unwrap_or(last)
    }

    /// The paper's external traffic: at every open node draw `round(N(mean, sigma))`, clamped to
    /// `[0, max_count]`; that many vehicles enter on out-arcs chosen by Algorithm 4, and the
    /// count becomes the node's next mean. Vehicles beyond [`MAX_POPULATION`] do not enter.
    fn external_inflow(&mut self) {
        let tables = Arc::clone(&self.tables);
        for (j, &node) in tables.open_nodes.iter().enumerate() {
            let z: f32 = self.rng.sample(StandardNormal);
            let x = self.inflow_mean[j] + self.inflow.sigma * z;
            let count = x.round().clamp(0.0, self.inflow.max_count as f32);
            self.inflow_mean[j] = count;
            for _ in 0..count as u32 {
                if self.v_arc.len() >= MAX_POPULATION {
                    break;
                }
                if let NextArc::Arc(b) = self.draw_next(node, None) {
                    let cat = self.draw_category();
                    self.push_vehicle(b, 0.0, cat);
                    self.load[b as usize] += tables.cat_load[cat as usize];
                    self.counters.entered += 1;
                }
            }
        }
    }

    /// Stable counting sort of all vehicle arrays by arc id (deterministic, no allocation once
    /// the scratch buffers have grown).
    fn sort_by_arc(&mut self) {
        let n = self.v_arc.len();
        let s = &mut self.sort;
        s.start.clear();
        s.start.resize(self.net.n_arcs() + 1, 0);
        for &a in &self.v_arc {
            s.start[a as usize + 1] += 1;
        }
        for k in 1..s.start.len() {
            s.start[k] += s.start[k - 1];
        }
        s.perm.resize(n, 0);
        for (i, &a) in self.v_arc.iter().enumerate() {
            let slot = &mut s.start[a as usize];
            s.perm[*slot as usize] = i as u32;
            *slot += 1;
        }
        fn permute<T: Copy>(v: &mut Vec<T>, perm: &[u32], tmp: &mut Vec<T>) {
            tmp.clear();
            tmp.extend(perm.iter().map(|&i| v[i as usize]));
            std::mem::swap(v, tmp);
        }
        permute(&mut self.v_arc, &s.perm, &mut s.u32s);
        permute(&mut self.v_id, &s.perm, &mut s.u32s);
        permute(&mut self.v_pos, &s.perm, &mut s.f32s);
        permute(&mut self.v_speed, &s.perm, &mut s.f32s);
        permute(&mut self.v_cat, &s.perm, &mut s.u8s);
        permute(&mut self.v_state, &s.perm, &mut s.u8s);
    }

    fn draw_category(&mut self) -> u8 {
        let u = self.rng.gen::<f32>();
        let cdf = &self.tables.cat_cdf;
        cdf.partition_point(|&c| c <= u).min(cdf.len() - 1) as u8
    }

    fn push_vehicle(&mut self, arc: u32, pos: f32, cat: u8) {
        self.v_id.push(self.next_id);
        self.next_id = self.next_id.wrapping_add(1);
        self.v_arc.push(arc);
        self.v_pos.push(pos);
        self.v_speed.push(0.0);
        self.v_cat.push(cat);
        self.v_state.push(TrafficState::Free as u8);
    }

    fn remove_vehicle(&mut self, i: usize) {
        self.v_id.swap_remove(i);
        self.v_arc.swap_remove(i);
        self.v_pos.swap_remove(i);
        self.v_speed.swap_remove(i);
        self.v_cat.swap_remove(i);
        self.v_state.swap_remove(i);
    }
}

/// Reusable buffers of [`Simulation::sort_by_arc`].
#[derive(Debug, Clone, Default)]
struct SortScratch {
    start: Vec<u32>,
    perm: Vec<u32>,
    u32s: Vec<u32>,
    f32s: Vec<f32>,
    u8s: Vec<u8>,
}
