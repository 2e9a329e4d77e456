//! A run: integrate the model from its initial state, locate events, record the history.
//!
//! The loop takes one accepted step at a time, never past a breakpoint (inflation points,
//! the end time). After each step it looks for sign changes of the event functions (tether
//! elongation, altitude above the floor), locates the earliest on the dense output to
//! near machine precision, and restarts the integrator there: the tension's kink at line
//! stretch and its jump from the dashpot then fall on a step boundary. Output rows come
//! from the dense output at every `output_interval`, plus one at every event.

mod columns;
mod peak;
mod rows;
mod sequence;
mod stabilised;
mod summary;
pub mod triggers;

pub use columns::{Column, Layout, Scope, COLUMNS, TENSION_TOTAL_DOC};
pub use peak::{golden_max, hermite_max};
pub use rows::{history, Rows};
pub use stabilised::{trailing_alpha, Oscillation};
pub use summary::{DeceleratorSummary, EndReason, Impact, Summary};

use std::cell::RefCell;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

use crate::case::{IntegratorKind, Units};
use crate::dynamics::{self, Discrete, Probe};
use crate::error::RunError;
use crate::frames::{quat_from_dcm, quat_norm, Vec3};
use crate::inflation::{Inflation, Phase, Switch};
use crate::integrate::{locate_root, IntegrateError, Integrator, Method, OdeSystem};
use crate::mode::{tether_guard, tether_switch, Lifecycle, TetherMode};
use crate::model::Model;
use crate::state::{self, Body};
use crate::units::{render_quantities, Dimension, Quantity};
use summary::{conserves_energy, Tracker};
use triggers::{Condition, EventRef, Target};

/// Most steps a run may take before it is stopped as runaway.
const STEP_BUDGET: u64 = 20_000_000;
/// Quaternion norm drift beyond which the state is renormalised (and the integrator
/// restarted, which costs an evaluation and the step controller's memory). The derivative
/// reads q/|q|, so the drift changes nothing physical: this only keeps it bounded, a
/// tenth of the 10⁻⁶ at which the run warns.
const RENORMALISE_DRIFT: f64 = 1e-7;

/// An event of the run. Its numbers are data: `detail` is a template whose `{name}` (or
/// `{name:.N}`, N decimals) placeholders stand for `values`, and [`Event::detail_in`]
/// writes it in a unit system.
#[derive(Clone, Debug, PartialEq)]
pub struct Event {
    pub t: f64,
    /// `start`, `line_stretch`, `slack`, `altitude`, `time`, `error`, …
    pub kind: &'static str,
    pub detail: String,
    /// The numbers the detail names (SI, radians), with their dimensions.
    pub values: Vec<Quantity>,
}

impl Event {
    /// The detail with its numbers in `units`.
    pub fn detail_in(&self, units: Units) -> String {
        render_quantities(&self.detail, &self.values, units)
    }
}

/// The history, one vector per column of the run's [`Layout`], SI.
#[derive(Clone, Debug, Default)]
pub struct History {
    /// The column names, in order ([`Layout::names`]).
    pub names: Vec<String>,
    pub columns: Vec<Vec<f64>>,
    /// The state vector of each row, when [`Options::record_states`] asked for it.
    pub states: Vec<Vec<f64>>,
    /// The discrete modes in force at each recorded state.
    pub discrete: Vec<Discrete>,
}

impl History {
    pub fn rows(&self) -> usize {
        self.columns.first().map_or(0, Vec::len)
    }

    /// A column by name.
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        self.names.iter().position(|c| c == name).map(|i| self.columns[i].as_slice())
    }
}

/// Everything a run produced, also when it failed part-way.
#[derive(Clone, Debug)]
pub struct RunResult {
    pub history: History,
    pub events: Vec<Event>,
    pub summary: Summary,
    /// The state of each output row, from which the history's columns are computed.
    pub rows: Rows,
    /// Linear (N·s) and angular (N·m·s, about the origin) momentum carried off by the
    /// jettisoned parts and dropped decelerators when they left (constant thereafter when
    /// no external force acts on them: the conservation tests add it back).
    pub departed_momentum: [Vec3; 2],
}

/// The ODE system the integrator sees; its last evaluation at a step's end (or a start)
/// leaves its probe. The inner stages take none: a probe kept the derivative from
/// dropping what only the probe reads (the forebody's α and the clamp flags, every field
/// of the tether's evaluation), 5 % of an evaluation on the sample, 12 % on a snatch.
struct System<'a> {
    model: &'a Model,
    disc: Discrete,
    probe: RefCell<Probe>,
}

impl System<'_> {
    #[inline(always)]
    fn lock_planar(&self, y: &[f64], dydt: &mut [f64]) {
        if self.model.run.planar {
            crate::stability::lock_planar(y, dydt, 1 + self.model.decelerators.len());
        }
    }
}

impl OdeSystem for System<'_> {
    type Error = RunError;
    #[inline]
    fn rhs(&self, t: f64, y: &[f64], dydt: &mut [f64]) -> Result<(), RunError> {
        dynamics::derivative(self.model, &self.disc, t, y, dydt)?;
        self.lock_planar(y, dydt);
        Ok(())
    }

    #[inline(never)]
    fn rhs_at_end(&self, t: f64, y: &[f64], dydt: &mut [f64]) -> Result<(), RunError> {
        dynamics::derivative_probed(self.model, &self.disc, t, y, dydt, &mut self.probe.borrow_mut())?;
        self.lock_planar(y, dydt);
        Ok(())
    }
}

/// The initial state vector (model.md 9). A stowed decelerator's block holds its
/// attachment point and the forebody's velocity, frozen until it deploys.
pub fn initial_state(model: &Model) -> Vec<f64> {
    let ic = &model.initial;
    let mut y = vec![0.0; state::len(model.decelerators.len())];
    let q = quat_from_dcm(&ic.attitude);
    Body::write(&mut y, state::FOREBODY, &ic.position, &ic.velocity, &q, &ic.body_rates);
    for (k, d) in model.decelerators.iter().enumerate() {
        let p1 = ic.position + ic.attitude.transpose() * d.attach;
        let Some(di) = d.initial.as_ref().filter(|_| d.deploy.is_none()) else {
            Body::write(&mut y, state::decelerator(k), &p1, &ic.velocity, &[1.0, 0.0, 0.0, 0.0], &Vec3::zeros());
            continue;
        };
        let cp = &di.decelerator_attitude;
        let axis = Vec3::new(cp[(0, 0)], cp[(0, 1)], cp[(0, 2)]);
        let t0 = model.run.t_start;
        let ap = d.geometry(d.inflation.at(t0, &d.inflation.initial_state(t0))).confluence_distance;
        let p2 = p1 - di.tether_start_length * axis;
        let rp = p2 - ap * axis;
        Body::write(
            &mut y,
            state::decelerator(k),
            &rp,
            &di.decelerator_velocity,
            &quat_from_dcm(cp),
            &di.decelerator_rates,
        );
    }
    y
}

/// Per-component absolute tolerances: positions on the tether's length scale, the rest as they are.
fn absolute_tolerances(model: &Model, atol: f64) -> Vec<f64> {
    let n = state::len(model.decelerators.len());
    let length = model.decelerators.iter().map(|d| d.spring.tether_length).fold(1.0, f64::max);
    (0..n).map(|i| if i % state::BODY_LEN < 3 { atol * length } else { atol }).collect()
}

/// A twentieth of the tether's shortest period, from its stiffest segment and the real masses.
pub fn auto_step(model: &Model) -> f64 {
    let m = model.forebody.mass;
    model
        .decelerators
        .iter()
        .map(|d| {
            let mr = m * d.mass() / (m + d.mass());
            std::f64::consts::TAU * (mr / d.spring.max_stiffness()).sqrt() / 20.0
        })
        .fold(f64::INFINITY, f64::min)
}

/// The modes a run starts with (for evaluating the derivative as the run first sees it).
pub fn initial_modes(model: &Model) -> Result<Discrete, RunError> {
    let mut run = Run::new(model, true);
    run.start_modes(model.run.t_start, &mut initial_state(model))?;
    Ok(run.sys.disc)
}

/// Run a compiled model.
pub fn simulate(model: &Model) -> RunResult {
    simulate_with(model, &Options::default())
}

/// What a run does besides integrating.
#[derive(Clone, Copy, Debug, Default)]
pub struct Options<'a> {
    /// Receives the simulated time reached (as `f64` bits) after every step, for a
    /// progress bar on another thread.
    pub progress: Option<&'a AtomicU64>,
    /// Keep the full state vector of every output row in [`History::states`].
    pub record_states: bool,
    /// Keep only the last output row (a study wants the summary, not the history).
    pub summary_only: bool,
    /// Start from this state instead of the case's initial conditions (e.g. a trim).
    pub initial_state: Option<&'a [f64]>,
    /// Leave the history to be computed from [`RunResult::rows`] by [`history`] when it is
    /// read: [`RunResult::history`] is then empty.
    pub defer_columns: bool,
}

/// Run a compiled model with options.
pub fn simulate_with(model: &Model, options: &Options) -> RunResult {
    let clock = Instant::now();
    let mut run = Run::new(model, options.summary_only);
    run.progress = options.progress;
    let error = run.go(options.initial_state).err();
    let mut result = run.finish(error);
    if !options.defer_columns {
        let (history, failed) = history(model, &result.rows, options.record_states);
        result.history = history;
        if let Some(e) = failed {
            // Cannot happen: every row's state was checked as it was recorded.
            result.summary.warnings.push(format!(
                "the history stops at t = {:.6} s: {}",
                e.time(),
                e.message(model.units)
            ));
        }
    }
    result.summary.wall_seconds = clock.elapsed().as_secs_f64();
    result
}

/// The event-function slots besides the decelerators' and the floor's.
struct Slots {
    /// Targets with a state condition, and whether each still waits.
    watch: Vec<(Target, Condition)>,
    armed: Vec<bool>,
    /// Canopy pairs of a cluster with contact.
    pairs: Vec<(usize, usize)>,
}

/// The state of one run in progress.
/// More events than this within 1e-12 (relative) of one time end the run: chattering.
const MAX_EVENTS_AT_ONE_INSTANT: u32 = 100;

struct Run<'a> {
    model: &'a Model,
    sys: System<'a>,
    integ: Integrator,
    rows: Rows,
    events: Vec<Event>,
    tracker: Tracker,
    slots: Slots,
    /// Triggers waiting for an event of the run.
    waiting: Vec<(Target, EventRef, f64)>,
    departed: [Vec3; 2],
    scratch: Vec<f64>,
    /// The derivative's buffer when the probe must be taken anew.
    dy: Vec<f64>,
    /// The state of an output row (no allocation per row).
    row_state: Vec<f64>,
    /// Each tether's tension and its rate at the current step's start, N and N/s.
    edges: [(f64, f64); state::MAX_DECELERATORS],
    /// The same at the step's end ([`Run::end_edges`]), in place: returned, the array was
    /// zeroed, moved out of a `Result` and passed on every step (~45 instructions).
    ends: [(f64, f64); state::MAX_DECELERATORS],
    next_output: u64,
    end_reason: EndReason,
    /// Timed actions, sorted by time: the integrator lands on each.
    agenda: Vec<(f64, Action)>,
    /// Event function values at the current time: elongation of each tether, then altitude margin.
    g: Vec<f64>,
    conservative: bool,
    /// The modes are those of the last row recorded: set by a row, cleared after whatever
    /// may switch a mode (an event, the agenda's actions), so the output rows between
    /// need not compare them (a few hundred instructions a row).
    modes_recorded: bool,
    progress: Option<&'a AtomicU64>,
    warnings: Vec<String>,
}

impl<'a> Run<'a> {
    fn new(model: &'a Model, summary_only: bool) -> Run<'a> {
        let r = &model.run;
        let auto = if r.auto_step { auto_step(model) } else { f64::INFINITY };
        let (rtol, h_max, h_init) = (r.rtol, r.dt.unwrap_or(f64::INFINITY).min(auto), 0.0);
        let method = match r.integrator {
            IntegratorKind::Adaptive => Method::DormandPrince54 { rtol, h_max, h_init },
            IntegratorKind::Dop853 => Method::Dop853 { rtol, h_max, h_init },
            IntegratorKind::Implicit => Method::Implicit { rtol, h_max, h_init },
            IntegratorKind::Auto => Method::Auto { rtol, h_max, h_init },
            IntegratorKind::Rk4 => Method::Rk4 { h: h_max },
        };
        let mut agenda = vec![(r.t_end, Action::End)];
        for (k, d) in model.decelerators.iter().enumerate().filter(|(_, d)| d.deploy.is_none()) {
            agenda.extend(inflation_agenda(&d.inflation, k, r.t_start, 0.0));
        }
        let mut waiting = Vec::new();
        let mut watch = Vec::new();
        for target in triggers::targets(model) {
            let trig = triggers::trigger_of(model, target).expect("a target has a trigger");
            match trig.condition {
                Condition::Time(t) => agenda.push((t + trig.delay, Action::Fire(target))),
                Condition::Event(e) => waiting.push((target, e, trig.delay)),
                c => watch.push((target, c)),
            }
        }
        // A release waits for its deployment (a decelerator attached from the start is deployed).
        let armed = watch
            .iter()
            .map(|(t, _)| !matches!(t, Target::Release(k) if model.decelerators[*k].deploy.is_some()))
            .collect();
        let slots = Slots { watch, armed, pairs: dynamics::contact_pairs(model).collect() };
        agenda.retain(|(t, _)| *t >= r.t_start && *t <= r.t_end);
        agenda.sort_by(|a, b| a.0.total_cmp(&b.0));
        let n = state::len(model.decelerators.len());
        let mut rows = Rows::new(n, summary_only);
        if !summary_only {
            // Room for the rows at the output interval (up to a bound: a run may end early).
            // Events add rows too (a snatch cycle two): a sixteenth more, so that the
            // snatch cycles' 1,237 rows do not move their 1,216 reserved.
            let n = ((r.t_end - r.t_start) / r.output_interval).clamp(0.0, 65_536.0) as usize;
            rows.reserve(n + n / 16 + 16);
        }
        let n_g = model.decelerators.len() + 1 + slots.watch.len() + slots.pairs.len();
        Run {
            model,
            sys: System { model, disc: Discrete::initial(model), probe: RefCell::new(Probe::default()) },
            integ: {
                let mut integ = Integrator::new(method, absolute_tolerances(model, r.atol));
                // The run asks for each step's dense output when it reads it.
                integ.set_lazy_dense(true);
                integ
            },
            rows,
            events: Vec::new(),
            tracker: Tracker::new(model),
            slots,
            waiting,
            departed: [Vec3::zeros(); 2],
            scratch: vec![0.0; n],
            dy: vec![0.0; n],
            row_state: vec![0.0; n],
            edges: [(0.0, 0.0); state::MAX_DECELERATORS],
            ends: [(0.0, 0.0); state::MAX_DECELERATORS],
            next_output: 0,
            end_reason: EndReason::Error,
            agenda,
            g: vec![0.0; n_g],
            conservative: conserves_energy(model),
            modes_recorded: false,
            progress: None,
            warnings: Vec::new(),
        }
    }

    fn output_time(&self, k: u64) -> f64 {
        self.model.run.t_start + k as f64 * self.model.run.output_interval
    }

    fn integrate_error(e: IntegrateError<RunError>) -> RunError {
        match e {
            IntegrateError::Rhs { error, .. } => error,
            IntegrateError::StepTooSmall { t, h } => RunError::StepTooSmall { t, h },
            IntegrateError::NonFinite { t, index } => {
                RunError::NonFinite { t, component: state::component_name(index) }
            }
        }
    }

    /// Record a row (and the tracked figures) for a state: the state now, its columns
    /// when the history is read (rows.rs).
    fn record(&mut self, t: f64, y: &[f64]) -> Result<(), RunError> {
        self.record_row(t, y, false)
    }

    /// [`Run::record`]; `same_modes` when the modes are those of the last row recorded
    /// ([`Run::modes_recorded`]), so the row need not compare them. Out of line with
    /// `rows::sample` in it: left to the compiler, the split moves with unrelated changes
    /// (snatch cycles: 76 k instructions a run).
    #[inline(never)]
    fn record_row(&mut self, t: f64, y: &[f64], same_modes: bool) -> Result<(), RunError> {
        let sample = rows::sample(self.model, &self.sys.disc, t, y)?;
        self.tracker.observe(&sample);
        self.rows.push(t, y, &self.sys.disc, self.tracker.stabilisation.values(), same_modes);
        self.modes_recorded = true;
        Ok(())
    }

    /// The energy's drift at an accepted point of a conservative run (none at the rows: their
    /// states are interpolated).
    fn track_energy(&mut self) {
        if self.conservative {
            let (t, y) = (self.integ.t(), self.integ.y());
            // The tethers from the probe when it was taken here (the step's last stage).
            let probe = self.sys.probe.borrow();
            let tethers = probe.is_at(t, y).then_some(&probe.tethers[..]);
            let e = dynamics::mechanical_energy_with(self.model, &self.sys.disc, t, y, tethers);
            drop(probe);
            let e0 = *self.tracker.energy0.get_or_insert(e);
            self.tracker.energy_drift = self.tracker.energy_drift.max(((e - e0) / e0).abs());
        }
    }

    fn event(&mut self, t: f64, kind: &'static str, detail: String) {
        self.event_with(t, kind, detail, Vec::new());
    }

    /// An event whose detail names numbers (`{name}` placeholders, see [`Event`]).
    fn event_with(&mut self, t: f64, kind: &'static str, detail: String, values: Vec<Quantity>) {
        self.events.push(Event { t, kind, detail, values });
    }

    /// The event functions, each positive while nothing happens: each decelerator's guard
    /// (its tether's, positive while the tether's mode holds; a pack's remaining payout
    /// LS + LTO less the paid-out length; a constant while stowed, dropped or free), the
    /// altitude above the floor, each waiting state trigger's margin, then each contact
    /// pair's overlap (an event in both directions).
    ///
    /// With a `probe` taken at (t, y) the tethers are read from it, not evaluated.
    fn event_functions(
        model: &Model,
        disc: &Discrete,
        slots: &Slots,
        probe: Option<&Probe>,
        t: f64,
        y: &[f64],
        g: &mut [f64],
    ) {
        let n = model.decelerators.len();
        for (k, gk) in g[..n].iter_mut().enumerate() {
            *gk = Self::guard(model, disc, probe, t, y, k);
        }
        g[n] = Self::altitude_margin(model, y);
        for (w, gw) in g[n + 1..n + 1 + slots.watch.len()].iter_mut().enumerate() {
            *gw = Self::watch_margin(model, slots, y, w);
        }
        let first_pair = n + 1 + slots.watch.len();
        for (p, gp) in g[first_pair..].iter_mut().enumerate() {
            *gp = Self::pair_overlap(model, disc, slots, t, y, p);
        }
    }

    /// Event function `i` of [`Run::event_functions`] alone, for the root search: it reads
    /// only the one that changed sign (the others cost a tether evaluation or an altitude
    /// each time the search reads the dense output).
    fn event_function(model: &Model, disc: &Discrete, slots: &Slots, t: f64, y: &[f64], i: usize) -> f64 {
        let n = model.decelerators.len();
        let first_pair = n + 1 + slots.watch.len();
        if i < n {
            Self::guard(model, disc, None, t, y, i)
        } else if i == n {
            Self::altitude_margin(model, y)
        } else if i < first_pair {
            Self::watch_margin(model, slots, y, i - n - 1)
        } else {
            Self::pair_overlap(model, disc, slots, t, y, i - first_pair)
        }
    }

    /// Decelerator `k`'s guard; its tether's evaluation from the `probe` when there is one.
    #[inline(always)]
    fn guard(model: &Model, disc: &Discrete, probe: Option<&Probe>, t: f64, y: &[f64], k: usize) -> f64 {
        let mode = &disc.decelerators[k];
        match mode.lifecycle {
            Lifecycle::Attached => {
                // The probe's evaluation read in place; without one, evaluated here.
                let fresh;
                let e = match probe {
                    Some(p) => &p.tethers[k],
                    None => {
                        fresh = dynamics::tether_only(model, disc, t, y, k);
                        &fresh
                    }
                };
                tether_guard(mode.tether, e, &model.decelerators[k].spring)
            }
            Lifecycle::Deploying => -dynamics::tether_only(model, disc, t, y, k).elongation,
            Lifecycle::Stowed | Lifecycle::Released | Lifecycle::Free => 1.0,
        }
    }

    #[inline(always)]
    fn altitude_margin(model: &Model, y: &[f64]) -> f64 {
        y[state::FOREBODY + state::POSITION + 2] - model.run.min_altitude
    }

    /// Waiting state trigger `w`'s margin (1 while it is not armed).
    #[inline(always)]
    fn watch_margin(model: &Model, slots: &Slots, y: &[f64], w: usize) -> f64 {
        if slots.armed[w] {
            triggers::margin(model, &slots.watch[w].1, y).unwrap_or(1.0)
        } else {
            1.0
        }
    }

    /// Contact pair `p`'s overlap (−1 unless both are bodies).
    #[inline(always)]
    fn pair_overlap(model: &Model, disc: &Discrete, slots: &Slots, t: f64, y: &[f64], p: usize) -> f64 {
        let (a, b) = slots.pairs[p];
        if disc.is_body(a) && disc.is_body(b) {
            dynamics::canopy_overlap(model, disc, t, y, a, b).0
        } else {
            -1.0
        }
    }

    /// Recompute the event functions at the current state (after a mode changed).
    /// The decelerators' guards and the state triggers' margins count as positive: each
    /// mode holds from where it was set (its guard is zero there to rounding).
    fn refresh_event_functions(&mut self, t: f64, y: &[f64]) {
        Self::event_functions(self.model, &self.sys.disc, &self.slots, None, t, y, &mut self.g);
        let guards = self.g.len() - self.slots.pairs.len();
        let n = self.model.decelerators.len();
        for (i, g) in self.g[..guards].iter_mut().enumerate() {
            if i != n {
                *g = g.max(f64::MIN_POSITIVE);
            }
        }
    }

    /// A tether's mode as its decelerator becomes attached with elongation `dlto` (docs/
    /// model.md 10): taut when stretched (δ > 0) and pulling, or at line stretch (δ = 0,
    /// decided from the input, not from the rounded distance) while being stretched
    /// (L̇T > 0); otherwise slack. True when it is taut at line stretch.
    pub(super) fn attach_tether(&mut self, t: f64, y: &[f64], k: usize, dlto: f64) -> bool {
        let model = self.model;
        let d = &model.decelerators[k];
        self.sys.disc.decelerators[k].tether = TetherMode::Slack;
        let slack = dynamics::tether_only(model, &self.sys.disc, t, y, k);
        let (i, j) = d.spring.segments_at(dlto.max(0.0), slack.cos_sigma);
        let mut taut = self.sys.disc;
        taut.decelerators[k].tether = TetherMode::Taut { line: i as u8, tether: j as u8 };
        let e = dynamics::tether_only(model, &taut, t, y, k);
        let pulls = d.spring.at_elongation(dlto, e.cos_sigma).force + e.damping * e.length_rate > 0.0;
        if dlto > 0.0 && pulls || dlto == 0.0 && e.length_rate > 0.0 {
            self.sys.disc = taut;
        }
        dlto == 0.0 && self.sys.disc.decelerators[k].tether != TetherMode::Slack
    }

    /// The modes at the start: decelerators attached from the start are deployed; stages
    /// that start at t_start start before the first derivative; each tether's mode (a
    /// `line_stretch` event at the start for one at line stretch and being stretched); then
    /// the state triggers already met fire.
    fn start_modes(&mut self, t0: f64, y0: &mut Vec<f64>) -> Result<(), RunError> {
        let model = self.model;
        let attached: Vec<usize> =
            (0..model.decelerators.len()).filter(|&k| model.decelerators[k].deploy.is_none()).collect();
        for &k in &attached {
            self.tracker.decelerators[k].t_deploy = Some(t0);
            self.notify(t0, y0, triggers::EventKind::Deploy, triggers::Owner::Decelerator(k))?;
        }
        self.drain_due(t0, y0)?;
        for &k in &attached {
            let d = &model.decelerators[k];
            let dlto = d.initial.as_ref().map_or(0.0, |i| i.tether_start_length) - d.spring.tether_length;
            let at_stretch = self.attach_tether(t0, y0, k, dlto);
            if at_stretch {
                let detail = self.named(k, "the tether is at line stretch and being stretched at the start".into());
                self.event(t0, "line_stretch", detail);
            }
            if self.sys.disc.decelerators[k].tether != TetherMode::Slack {
                self.tracker.decelerators[k].t_line_stretch = Some(t0);
                self.notify(t0, y0, triggers::EventKind::LineStretch, triggers::Owner::Decelerator(k))?;
            }
        }
        self.fire_met_watches(t0, y0)?;
        self.drain_due(t0, y0)?;
        Ok(())
    }

    fn go(&mut self, start: Option<&[f64]>) -> Result<(), RunError> {
        let model = self.model;
        let t0 = model.run.t_start;
        let mut y0 = start.map_or_else(|| initial_state(model), <[f64]>::to_vec);
        self.event(t0, "start", model.title.clone());
        self.start_modes(t0, &mut y0)?;
        if start.is_some() {
            // A given state's tethers are taut or slack as it has them.
            crate::stability::set_tether_modes(model, &mut self.sys.disc, t0, &y0);
        }
        self.integ.init(&self.sys, t0, &y0).map_err(Self::integrate_error)?;
        self.integ.set_law(law_key(&self.sys.disc));
        self.record(t0, &y0)?;
        self.track_energy();
        self.next_output = 1;
        self.modes_recorded = false;
        // Each mode holds at the start by the rules of start_modes: its guard counts as positive.
        self.refresh_event_functions(t0, &y0);
        self.refresh_edges()?;
        if self.g[model.decelerators.len()] <= 0.0 {
            self.end_reason = EndReason::Altitude;
            self.event(t0, "altitude", "the run starts at or below run.min_altitude".into());
            return Ok(());
        }
        let mut g_new = self.g.clone();
        // Events at one instant, to stop a mode that switches back and forth without time
        // moving on (a tether held at δ = 0 with L̇T = 0, found by the case fuzzer).
        let (mut last_event, mut same_instant) = (f64::NEG_INFINITY, 0u32);
        loop {
            let steps = self.integ.counters().accepted;
            if steps >= STEP_BUDGET {
                return Err(RunError::TooManySteps { t: self.integ.t(), steps });
            }
            let t_limit = self.agenda[0].0;
            let report = self.integ.step(&self.sys, t_limit).map_err(Self::integrate_error)?;
            let (ta, tb) = (report.t_prev, report.t);
            if let Some(p) = self.progress {
                p.store(tb.to_bits(), Ordering::Relaxed);
            }
            self.settle_probe()?;
            let (alpha, clamped) = {
                let probe = self.sys.probe.borrow();
                Self::event_functions(model, &self.sys.disc, &self.slots, Some(&probe), tb, self.integ.y(), &mut g_new);
                (probe.alpha, probe.clamped)
            };
            if let Some((i, te)) = self.earliest_crossing(ta, tb, &g_new)? {
                same_instant = if te <= last_event + 1e-12 * (1.0 + last_event.abs()) { same_instant + 1 } else { 0 };
                last_event = last_event.max(te);
                if same_instant >= MAX_EVENTS_AT_ONE_INSTANT {
                    let what = format!(
                        "the modes switched {MAX_EVENTS_AT_ONE_INSTANT} times at one instant (a tether held exactly at line stretch, δ = 0 and L̇T = 0, say): no time passes"
                    );
                    return Err(RunError::OutOfDomain { t: te, what, values: Vec::new() });
                }
                if self.step_to_event(i, ta, te, &g_new)? {
                    return Ok(());
                }
                continue;
            }
            self.end_edges()?;
            self.track_peak_tension(ta, tb, true)?;
            self.edges = self.ends;
            self.g.copy_from_slice(&g_new);
            self.outputs_until(tb)?;
            self.tracker.observe_step(tb, self.integ.y(), alpha, clamped);
            self.track_energy();
            self.renormalise()?;
            if tb >= t_limit && self.at_limit(tb)? {
                return Ok(());
            }
        }
    }

    /// The part of the step before event function `i`'s crossing at `te`: its peak
    /// tension and rows, then the event, the actions due and the restart. True when the
    /// event ends the run. Out of line, as the agenda's [`Run::at_limit`]: a step rarely
    /// ends either way (the sample 15 and 29 of 1,605 steps), and inlined into the run's
    /// loop they cost every step some of its registers.
    #[inline(never)]
    fn step_to_event(&mut self, i: usize, ta: f64, te: f64, g_new: &[f64]) -> Result<bool, RunError> {
        self.track_peak_tension(ta, te, false)?;
        self.integ.dense(te, &mut self.scratch);
        let mut y_e = self.scratch.clone();
        self.outputs_until(te)?;
        let disc_before = self.sys.disc;
        let ended = self.handle_event(i, te, &mut y_e)?;
        if ended {
            return Ok(true);
        }
        self.drain_due(te, &mut y_e)?;
        self.restart(te, &y_e, self.sys.disc != disc_before)?;
        self.refresh_event_functions(te, &y_e);
        // A contact pair's overlap takes its new sign (the root lies within
        // tolerance); a guard's new mode holds from the event.
        if i >= self.g.len() - self.slots.pairs.len()
            && self.sys.disc == disc_before
            && (self.g[i] == 0.0 || self.g[i].signum() != g_new[i].signum())
        {
            self.g[i] = g_new[i].signum() * f64::MIN_POSITIVE;
        }
        self.modes_recorded = false;
        Ok(false)
    }

    /// A step that reached the agenda's next time `tb`: the end, or the actions due there
    /// (and a restart when they changed the state or a mode). True at the end.
    #[inline(never)]
    fn at_limit(&mut self, tb: f64) -> Result<bool, RunError> {
        let mut y = self.integ.y().to_vec();
        if self.agenda.first().is_some_and(|(t, a)| *t <= tb && *a == Action::End) {
            self.end_reason = EndReason::Time;
            self.event(tb, "time", "run.t_end reached".into());
            return Ok(true);
        }
        let disc_before = self.sys.disc;
        self.modes_recorded = false;
        let changed = self.drain_due(tb, &mut y)?;
        if changed {
            self.restart(tb, &y, self.sys.disc != disc_before)?;
        }
        if self.sys.disc != disc_before {
            self.refresh_event_functions(tb, &y);
        }
        Ok(false)
    }

    /// Restart the integrator at (t, y) and take the tension edges there; `new_law` when a
    /// mode switched there (after the edges: its evaluation leaves the probe elsewhere).
    fn restart(&mut self, t: f64, y: &[f64], new_law: bool) -> Result<(), RunError> {
        self.integ.restart(&self.sys, t, y).map_err(Self::integrate_error)?;
        self.refresh_edges()?;
        if new_law {
            self.integ.new_law(&self.sys, law_key(&self.sys.disc)).map_err(Self::integrate_error)?;
        }
        Ok(())
    }

    /// Carry out every agenda action due by `t` (the end excepted); true when a mode or
    /// the state changed (the integrator restarts).
    fn drain_due(&mut self, t: f64, y: &mut Vec<f64>) -> Result<bool, RunError> {
        let mut changed = false;
        while let Some(i) = self.agenda.iter().position(|(ta, a)| *ta <= t && *a != Action::End) {
            let (_, action) = self.agenda.remove(i);
            changed |= self.act(t, y, action)?;
        }
        Ok(changed)
    }

    /// Carry out a timed action at `t`; true when a mode changed (the integrator restarts).
    fn act(&mut self, t: f64, y: &mut Vec<f64>, action: Action) -> Result<bool, RunError> {
        let model = self.model;
        match action {
            Action::End => Ok(false),
            Action::Fire(target) => self.fire(t, y, target).map(|()| true),
            Action::StageStart { dec, stage } => {
                let Inflation::Reefed(reef) = &model.decelerators[dec].inflation else { return Ok(false) };
                if !self.sys.disc.is_body(dec) {
                    return Ok(false);
                }
                let body = Body::read(y, state::decelerator(dec));
                let (wind, _) = model.wind_at(body.position.z);
                let speed = (body.velocity - wind).norm();
                let state = &mut self.sys.disc.decelerators[dec].inflation;
                let (run, warning) = reef.start_stage(stage, state, speed);
                if !state.begin(stage, run) {
                    return Ok(false);
                }
                if let Some(w) = warning {
                    self.warnings.push(w);
                }
                let end = model.run.t_end;
                let shift = self.sys.disc.decelerators[dec].clock_shift;
                for (ts, switch) in run.switches() {
                    self.schedule(ts + shift, Action::Inflation { dec, stage, switch }, end);
                }
                let detail = format!(
                    "stage {}: from {{from:.3}} to {{to:.3}} in {{fill_time:.4}} (fill time from {{speed:.2}})",
                    stage + 1
                );
                let detail = self.named(dec, detail);
                let values = vec![
                    Quantity::new("from", run.from, Dimension::Area),
                    Quantity::new("to", run.to, Dimension::Area),
                    Quantity::new("fill_time", run.fill_time, Dimension::Time),
                    Quantity::new("speed", speed, Dimension::Velocity),
                ];
                self.event_with(t, "stage_start", detail, values);
                // At the start time the initial row follows; elsewhere the event gets its own row.
                if t > model.run.t_start {
                    self.record(t, y)?;
                }
                self.notify(t, y, triggers::EventKind::StageStart(stage + 1), triggers::Owner::Decelerator(dec))?;
                Ok(true)
            }
            Action::Inflation { dec, stage, switch } => {
                let d = &model.decelerators[dec];
                let mode = &mut self.sys.disc.decelerators[dec];
                if !d.inflation.switch(&mut mode.inflation, stage, switch, t - mode.clock_shift) {
                    return Ok(false);
                }
                let owner = triggers::Owner::Decelerator(dec);
                match switch {
                    Switch::FullOpen => {
                        let detail = self.named(dec, format!("stage {} reached its drag area", stage + 1));
                        self.event(t, "full_open", detail);
                        self.record(t, y)?;
                        self.notify(t, y, triggers::EventKind::FullOpen(Some(stage + 1)), owner)?;
                    }
                    Switch::End => {
                        let detail = self.named(dec, "the inflation's end time [TR3]: the area holds from here".into());
                        self.event(t, "inflation_end", detail);
                        self.record(t, y)?;
                    }
                    Switch::Point(i) => {
                        // A table's last point: the canopy is open (no row: the points are the user's own).
                        if let Inflation::Table { time, .. } = &d.inflation {
                            if i + 1 == time.len() {
                                self.notify(t, y, triggers::EventKind::FullOpen(None), owner)?;
                            }
                        }
                    }
                    Switch::Peak | Switch::Settled => {}
                }
                Ok(true)
            }
        }
    }

    /// Add a timed action, in order, if it falls inside the run.
    fn schedule(&mut self, t: f64, action: Action, end: f64) {
        if t < end && t > self.integ.t().max(self.model.run.t_start) - 1e-15 {
            let i = self.agenda.partition_point(|(x, _)| *x <= t);
            self.agenda.insert(i, (t, action));
        }
    }

    /// The earliest sign change among the event functions over the last step (a state
    /// trigger's only when falling through zero).
    fn earliest_crossing(&mut self, ta: f64, tb: f64, g_new: &[f64]) -> Result<Option<(usize, f64)>, RunError> {
        let n = self.model.decelerators.len();
        let watches = n + 1..n + 1 + self.slots.watch.len();
        let mut best: Option<(usize, f64)> = None;
        for i in 0..self.g.len() {
            let (g0, g1) = (self.g[i], g_new[i]);
            if g0 == 0.0 || g1.signum() == g0.signum() && g1 != 0.0 || watches.contains(&i) && g0 < 0.0 {
                continue;
            }
            let te = self.locate_crossing(i, (ta, g0), (tb, g1))?;
            if best.is_none_or(|(_, tb)| te < tb) {
                best = Some((i, te));
            }
        }
        Ok(best)
    }

    /// Where event function `i` crosses zero between (ta, g0) and (tb, g1), on the dense
    /// output. Out of line: a step holds a crossing rarely (the sample 15 of 1,605), and
    /// inlined into the run's loop the search cost every step some of the registers.
    #[inline(never)]
    fn locate_crossing(&mut self, i: usize, (ta, g0): (f64, f64), (tb, g1): (f64, f64)) -> Result<f64, RunError> {
        self.integ.prepare_dense(&self.sys).map_err(Self::integrate_error)?;
        let (model, integ, disc, slots, scratch) =
            (self.model, &self.integ, &self.sys.disc, &self.slots, &mut self.scratch);
        let tol = 4.0 * f64::EPSILON * tb.abs().max(1.0);
        let g = |t| {
            integ.dense(t, scratch);
            Self::event_function(model, disc, slots, t, scratch, i)
        };
        Ok(locate_root(g, ta, g0, tb, g1, tol))
    }

    /// Record an event row; true when the event ends the run.
    fn handle_event(&mut self, i: usize, te: f64, y: &mut Vec<f64>) -> Result<bool, RunError> {
        let n = self.model.decelerators.len();
        if i > n {
            return self.handle_slot(i - n - 1, te, y).map(|()| false);
        }
        if i < n && self.sys.disc.decelerators[i].lifecycle == Lifecycle::Deploying {
            self.line_stretch_of_pack(te, y, i)?;
            return Ok(false);
        }
        if i == n {
            self.tracker.impact = Some(Impact::at(self.model, y, te));
            self.end_reason = EndReason::Altitude;
            self.event_with(
                te,
                "altitude",
                "the forebody reached run.min_altitude ({min_altitude:.3})".into(),
                vec![Quantity::new("min_altitude", self.model.run.min_altitude, Dimension::Length)],
            );
            self.record(te, y)?;
            return Ok(true);
        }
        let (model, old) = (self.model, self.sys.disc.decelerators[i].tether);
        let e = dynamics::tether_only(model, &self.sys.disc, te, y, i);
        let new = tether_switch(old, &e, &model.decelerators[i].spring);
        self.sys.disc.decelerators[i].tether = new;
        let what = match (old, new) {
            (TetherMode::Slack, TetherMode::Taut { .. }) => ("line_stretch", "the tether became taut"),
            (TetherMode::Taut { .. }, TetherMode::Slack) => ("slack", "the tether went slack"),
            // A new segment of the load–strain curve: a mode, not a user's event.
            _ => return Ok(false),
        };
        let stretched = what.0 == "line_stretch";
        let detail = self.named(i, what.1.to_string());
        self.event(te, what.0, detail);
        self.record(te, y)?;
        if stretched && self.tracker.decelerators[i].t_line_stretch.is_none() {
            self.tracker.decelerators[i].t_line_stretch = Some(te);
            self.notify(te, y, triggers::EventKind::LineStretch, triggers::Owner::Decelerator(i))?;
        }
        Ok(false)
    }

    /// Output rows at every output time in (t_prev, t], from the dense output.
    fn outputs_until(&mut self, t: f64) -> Result<(), RunError> {
        // An output time within rounding of the step's end belongs to this step.
        let end = t + self.model.run.output_interval * 1e-9;
        let mut to = self.output_time(self.next_output);
        while to <= end {
            let next = self.output_time(self.next_output + 1);
            let to_t = to.min(t);
            let mut y = std::mem::take(&mut self.row_state);
            let read = if to_t == t {
                self.integ.dense(t, &mut y);
                Ok(())
            } else if next > end {
                // The step's only row: its value without fitting the step.
                self.integ.dense_once(&self.sys, to_t, &mut y)
            } else {
                self.integ.prepare_dense(&self.sys).map(|()| self.integ.dense(to_t, &mut y))
            };
            let recorded =
                read.map_err(Self::integrate_error).and_then(|()| self.record_row(to_t, &y, self.modes_recorded));
            self.row_state = y;
            recorded?;
            self.next_output += 1;
            to = next;
        }
        Ok(())
    }

    /// Leave the probe of the integrator's current point in the system's: the one its last
    /// evaluation left when that was there (the last stage of an accepted step, a restart),
    /// else taken anew. It is read in place (it holds every tether's evaluation, kilobytes).
    #[inline]
    fn settle_probe(&mut self) -> Result<(), RunError> {
        if self.sys.probe.borrow().is_at(self.integ.t(), self.integ.y()) {
            return Ok(());
        }
        self.take_probe()
    }

    /// [`Run::settle_probe`]'s evaluation, out of line: inlined there, the derivative's
    /// prologue was paid by every settle (about 30 instructions, twice a step).
    #[inline(never)]
    fn take_probe(&mut self) -> Result<(), RunError> {
        let (t, y) = (self.integ.t(), self.integ.y());
        dynamics::derivative_probed(self.model, &self.sys.disc, t, y, &mut self.dy, &mut self.sys.probe.borrow_mut())
    }

    /// Each tether's tension and its rate at the current point, from its probe, into
    /// [`Run::ends`].
    fn end_edges(&mut self) -> Result<(), RunError> {
        self.settle_probe()?;
        let probe = self.sys.probe.borrow();
        let (t, y) = (self.integ.t(), self.integ.y());
        for (k, o) in self.ends.iter_mut().enumerate().take(self.model.decelerators.len()) {
            let e = &probe.tethers[k];
            let rate = dynamics::tension_rate(self.model, &self.sys.disc, k, t, y, self.integ.dydt(), e);
            *o = (e.tension, rate);
        }
        Ok(())
    }

    /// After an init or restart: the tension edges at the new point.
    fn refresh_edges(&mut self) -> Result<(), RunError> {
        self.end_edges()?;
        self.edges = self.ends;
        Ok(())
    }

    /// The peak tension over [ta, tb], a step or its part before an event at tb. The end's
    /// tension is a candidate; a maximum inside, bracketed by the tension's rate rising at
    /// ta and falling at tb (or, before an event, rising at ta and not still rising into
    /// the event: [`rises_into`]), is refined by golden section on the dense output, unless
    /// the Hermite cubic through the two ends says it cannot beat nine tenths of the peak
    /// so far. No part of a step past an event is read. `at_end`: tb is the step's end,
    /// with its edges in [`Run::ends`].
    fn track_peak_tension(&mut self, ta: f64, tb: f64, at_end: bool) -> Result<(), RunError> {
        let model = self.model;
        let h = tb - ta;
        for k in 0..model.decelerators.len() {
            if matches!(
                self.sys.disc.decelerators[k].lifecycle,
                Lifecycle::Stowed | Lifecycle::Released | Lifecycle::Free
            ) {
                continue;
            }
            let (fa, da) = self.edges[k];
            let peak = self.tracker.decelerators[k].peak_tension;
            // The search below reads the dense output (before an event it is there already).
            if at_end {
                let (fb, db) = self.ends[k];
                if da > 0.0 && db < 0.0 && hermite_max(fa, h * da, fb, h * db).1 > 0.9 * peak {
                    self.integ.prepare_dense(&self.sys).map_err(Self::integrate_error)?;
                }
            }
            let integ = &self.integ;
            let disc = &self.sys.disc;
            let scratch = &mut self.scratch;
            let mut tension = |t: f64| {
                integ.dense(t, scratch);
                dynamics::tether_only(model, disc, t, scratch, k).tension
            };
            let (fb, db) = if at_end {
                self.ends[k]
            } else {
                // Before an event: the old mode's tension there, its rate unknown (NaN)
                // unless the tension still rises into the event (any positive rate).
                let fb = tension(tb);
                let rising = da > 0.0 && rises_into(&mut tension, ta, tb, fb, 1e-7 * h);
                (fb, if rising { f64::INFINITY } else { f64::NAN })
            };
            let mut best = if fb > fa { (tb, fb) } else { (ta, fa) };
            if da > 0.0 && (db < 0.0 || db.is_nan()) {
                let (s, estimate) = hermite_max(fa, h * da, fb, if db.is_nan() { 0.0 } else { h * db });
                if estimate > 0.9 * peak {
                    let m = ta + s * h;
                    let fm = tension(m);
                    let (t, f) = golden_max(&mut tension, ta, tb, m, fm, 1e-7 * h);
                    if f > best.1 {
                        best = (t, f);
                    }
                }
            }
            let best_so_far = &mut self.tracker.decelerators[k];
            if best.1 > best_so_far.peak_tension {
                best_so_far.peak_tension = best.1;
                best_so_far.t_peak_tension = best.0;
            }
        }
        Ok(())
    }

    /// Renormalise drifted quaternions (and restart the integrator on the corrected state).
    fn renormalise(&mut self) -> Result<(), RunError> {
        let n = self.model.decelerators.len();
        let mut drift: f64 = 0.0;
        for b in 0..=n {
            let o = b * state::BODY_LEN + state::QUATERNION;
            let y = self.integ.y();
            drift = drift.max((quat_norm(&[y[o], y[o + 1], y[o + 2], y[o + 3]]) - 1.0).abs());
        }
        self.tracker.quaternion_drift = self.tracker.quaternion_drift.max(drift);
        if drift > RENORMALISE_DRIFT {
            let mut y = self.integ.y().to_vec();
            for b in 0..=n {
                let o = b * state::BODY_LEN + state::QUATERNION;
                let norm = quat_norm(&[y[o], y[o + 1], y[o + 2], y[o + 3]]);
                y[o..o + 4].iter_mut().for_each(|v| *v /= norm);
            }
            let t = self.integ.t();
            self.integ.restart(&self.sys, t, &y).map_err(Self::integrate_error)?;
        }
        Ok(())
    }

    /// The summary and the rows (the history's columns are the caller's: [`history`]).
    fn finish(mut self, error: Option<RunError>) -> RunResult {
        // The last time reached: the last row, or on a failure the last accepted step if later.
        let t_reached = if self.rows.is_empty() { self.model.run.t_start } else { self.integ.t() };
        // The summary's text is in the case's units; the event keeps the numbers.
        let error_text = error.map(|e| {
            self.end_reason = EndReason::Error;
            self.event_with(e.time(), "error", e.template(), e.values().to_vec());
            e.message(self.model.units)
        });
        let counters = self.integ.counters();
        let mut warnings = std::mem::take(&mut self.warnings);
        warnings.extend(self.tracker.warnings());
        if self.tracker.quaternion_drift > 1e-6 {
            warnings.push(format!(
                "attitude quaternion norm drifted by {:.2e} between renormalisations",
                self.tracker.quaternion_drift
            ));
        }
        let t_last = self.rows.t.last().copied().unwrap_or(t_reached);
        let (peak_of, peak) = self.tracker.peak();
        let summary = Summary {
            end_reason: self.end_reason,
            t_end: if error_text.is_some() { t_last.max(t_reached) } else { t_last },
            peak_tension: peak.peak_tension,
            t_peak_tension: peak.t_peak_tension,
            peak_tension_of: self.model.decelerators.get(peak_of).map_or(String::new(), |d| d.name.clone()),
            decelerators: self.tracker.decelerators.clone(),
            jettisons: self.tracker.jettisons.clone(),
            impact: self.tracker.impact,
            max_alpha: self.tracker.max_alpha,
            final_alpha: self.tracker.final_alpha,
            max_body_rate: self.tracker.max_body_rate,
            min_altitude: self.tracker.min_altitude,
            steps: counters.accepted,
            rejected_steps: counters.rejected,
            rhs_evaluations: counters.rhs_evaluations,
            implicit_steps: counters.implicit_steps,
            jacobians: counters.jacobians,
            wall_seconds: 0.0,
            quaternion_norm_drift: self.tracker.quaternion_drift,
            energy_drift: self.conservative.then_some(self.tracker.energy_drift),
            warnings,
            error: error_text,
            forebody_oscillation: self.tracker.stabilisation.forebody.figures(),
            canopy_oscillation: self.tracker.stabilisation.canopy.figures(),
        };
        RunResult {
            history: History::default(),
            rows: self.rows,
            events: self.events,
            summary,
            departed_momentum: self.departed,
        }
    }
}

/// A key of the laws in force (each decelerator's lifecycle, tether mode, inflation phase
/// and stage), for the integrator to recognise a law it has stepped on before.
fn law_key(disc: &Discrete) -> u64 {
    let mut key = 0u64;
    for d in &disc.decelerators {
        let tether = match d.tether {
            TetherMode::Slack => 0,
            TetherMode::Taut { line, tether } => 1 + u64::from(line) + 256 * u64::from(tether),
        };
        let phase = match d.inflation.phase {
            Phase::Held => 0,
            Phase::Growing => 1,
            Phase::OverInflating => 2,
            Phase::Returning => 3,
            Phase::Interval(i) => 4 + i as u64,
        };
        let stage = d.inflation.started as u64;
        for part in [d.lifecycle as u64, tether, phase, stage] {
            key = key.wrapping_mul(0x100_0000_01b3).wrapping_add(part);
        }
    }
    key
}

/// Whether `tension` still rises into the end `tb` of [ta, tb], where it is `fb`: lower one
/// search tolerance `tol` before it (an event's end, whose rate the step does not have).
/// Rising there as at ta, the part of a step before an event is a step rising at both
/// ends, which is not searched: the end is its peak (docs/model.md 10).
fn rises_into(tension: &mut impl FnMut(f64) -> f64, ta: f64, tb: f64, fb: f64, tol: f64) -> bool {
    let before = tb - tol;
    before > ta && tension(before) < fb
}

/// What happens at a scheduled time.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Action {
    End,
    /// A reefing stage starts (its phase switches are scheduled then).
    StageStart {
        dec: usize,
        stage: usize,
    },
    /// The inflation's phase switches (stage 0 for a table).
    Inflation {
        dec: usize,
        stage: usize,
        switch: Switch,
    },
    /// A trigger's action falls due.
    Fire(Target),
}

/// The agenda of an inflation whose clock runs `shift` behind the run's (its table
/// points after `t0` of its own clock, its stage starts and end).
fn inflation_agenda(inflation: &Inflation, k: usize, t0: f64, shift: f64) -> Vec<(f64, Action)> {
    let switch = |(t, switch): (f64, Switch)| (t + shift, Action::Inflation { dec: k, stage: 0, switch });
    let mut a: Vec<_> = inflation.table_switches(t0).map(switch).collect();
    if let Inflation::Reefed(reef) = inflation {
        let stages = reef.stages.iter().enumerate();
        a.extend(stages.map(|(j, s)| (s.start + shift, Action::StageStart { dec: k, stage: j })));
        a.extend(reef.end.map(|e| switch((e, Switch::End))));
    }
    a
}
