//! The output rows of a run: as the run goes, each row keeps only its state (a value of the
//! dense output) and what the summary tracks of it, read off the state without evaluating
//! the model; the history's columns are computed from those states afterwards, at once or
//! when they are read ([`history`]).
//!
//! So a row costs the run a few hundred instructions instead of a full evaluation plus
//! about a hundred columns, and a run that wants only its summary, or its history later,
//! pays for the columns only if and when it reads them.

use crate::aero::cross_flow;
use crate::atmosphere::{MAX_ALTITUDE, MIN_ALTITUDE};
use crate::dynamics::{evaluate, evaluate_into, Snapshot};
use crate::error::RunError;
use crate::frames::Vec3;
use crate::mode::{Discrete, Lifecycle};
use crate::model::Model;
use crate::state::{self, Body};

use super::{History, Layout};

/// The states of a run's output rows, in time order, with the modes and signed angles of
/// each (what its columns need besides the state).
#[derive(Clone, Debug, Default)]
pub struct Rows {
    dim: usize,
    /// Only the last row is kept (a summary-only run).
    keep_last: bool,
    pub t: Vec<f64>,
    /// The state vectors, `dim` numbers per row.
    states: Vec<f64>,
    /// The signed angles from trailing of the forebody and the first canopy, rad.
    pub signed: Vec<[f64; 2]>,
    /// The modes, stored when they change: (first row, modes from that row on).
    modes: Vec<(usize, Discrete)>,
}

impl Rows {
    pub(crate) fn new(dim: usize, keep_last: bool) -> Rows {
        Rows { dim, keep_last, ..Default::default() }
    }

    /// Room for `rows` rows, so that recording one moves nothing.
    pub(crate) fn reserve(&mut self, rows: usize) {
        self.t.reserve_exact(rows);
        self.states.reserve_exact(rows * self.dim);
        self.signed.reserve_exact(rows);
        // A mode change is 2 kB: room for a few, so that the first do not move the rest.
        self.modes.reserve_exact(16);
    }

    pub fn len(&self) -> usize {
        self.t.len()
    }

    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// The state of row `i`.
    pub fn state(&self, i: usize) -> &[f64] {
        &self.states[i * self.dim..(i + 1) * self.dim]
    }

    /// The modes in force at row `i`.
    pub fn modes(&self, i: usize) -> &Discrete {
        let j = self.modes.partition_point(|(first, _)| *first <= i);
        &self.modes[j - 1].1
    }

    /// Add a row. One at the time of the last (an event on an output time) replaces it, so
    /// times increase strictly and the row shows the state after the event; a summary-only
    /// store keeps only the newest. `same_modes`: the caller knows `disc` to be the modes of
    /// the last row (then they are not compared).
    pub(crate) fn push(&mut self, t: f64, y: &[f64], disc: &Discrete, signed: [f64; 2], same_modes: bool) {
        let replace = self.t.last().is_some_and(|lt| (t - lt).abs() <= 1e-12 * t.abs().max(1.0));
        if (self.keep_last || replace) && !self.t.is_empty() {
            // In place (a summary-only run copies no modes per row).
            let i = self.t.len() - 1;
            self.t[i] = t;
            self.states[i * self.dim..].copy_from_slice(y);
            self.signed[i] = signed;
            if !same_modes {
                self.set_last_modes(disc);
            }
            debug_assert!(self.same(self.modes(i), disc), "rows: the modes changed unannounced at t = {t}");
            return;
        }
        let i = self.t.len();
        self.t.push(t);
        self.states.extend_from_slice(y);
        self.signed.push(signed);
        if same_modes && !self.modes.is_empty() {
            debug_assert!(self.same(self.modes(i), disc), "rows: the modes changed unannounced at t = {t}");
            return;
        }
        if self.modes.last().is_none_or(|(_, m)| !self.same(m, disc)) {
            self.modes.push((i, *disc));
        }
    }

    /// The last row's modes become `disc`: its own entry is replaced (or dropped when the
    /// row before has these), or one starts there.
    fn set_last_modes(&mut self, disc: &Discrete) {
        let (i, n) = (self.t.len() - 1, self.modes.len());
        if self.modes[n - 1].0 != i {
            if !self.same(&self.modes[n - 1].1, disc) {
                self.modes.push((i, *disc));
            }
        } else if n >= 2 && self.same(&self.modes[n - 2].1, disc) {
            self.modes.pop();
        } else {
            self.modes[n - 1].1 = *disc;
        }
    }

    /// Whether two sets of modes agree on the model's bodies (only the model's
    /// decelerators' modes can differ: the rest keep their defaults).
    fn same(&self, m: &Discrete, disc: &Discrete) -> bool {
        let decelerators = self.dim / state::BODY_LEN - 1;
        m.forebody == disc.forebody && m.decelerators[..decelerators] == disc.decelerators[..decelerators]
    }
}

/// What the summary tracks at an output row, read off the state (the same arithmetic as the
/// evaluation's, so the same numbers as the row's columns).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Sample {
    pub t: f64,
    /// The forebody's total angle of attack, rad, and (sin φ, cos φ) of its aerodynamic roll
    /// angle φ.
    pub alpha: f64,
    pub roll: [f64; 2],
    /// |ω| of the forebody, rad/s.
    pub body_rate: f64,
    pub altitude: f64,
    /// The first canopy (or pack) in flight: its angle of attack, rad, and roll as above.
    pub canopy: Option<(f64, [f64; 2])>,
}

/// The tracked figures of a row's state. Fails as the row's evaluation would (a body outside
/// the atmosphere model), with the same error.
#[inline(always)]
pub(crate) fn sample(model: &Model, disc: &Discrete, t: f64, y: &[f64]) -> Result<Sample, RunError> {
    let in_air = |z: f64| (MIN_ALTITUDE..=MAX_ALTITUDE).contains(&model.air_altitude(z));
    let fore = Body::read(y, state::FOREBODY);
    let mut canopy = None;
    let mut all_in_air = in_air(fore.position.z);
    for (k, mode) in disc.decelerators[..model.decelerators.len()].iter().enumerate() {
        let flying = match mode.lifecycle {
            Lifecycle::Attached | Lifecycle::Free => true,
            Lifecycle::Deploying => false,
            Lifecycle::Stowed | Lifecycle::Released => continue,
        };
        let body = Body::read(y, state::decelerator(k));
        all_in_air &= in_air(body.position.z);
        if canopy.is_none() {
            let wind = model.wind_at(body.position.z).0;
            // A canopy's air velocity in its own axes, a pack's in the inertial axes (as
            // the evaluation has them).
            let v_r = if flying { body.attitude * (body.velocity - wind) } else { body.velocity - wind };
            let (alpha, sin, cos) = cross_flow(&v_r);
            canopy = Some((alpha, [sin, cos]));
        }
    }
    if !all_in_air {
        // The evaluation says which body and where.
        evaluate(model, disc, t, y)?;
    }
    let wind = model.wind_at(fore.position.z).0;
    let v_air: Vec3 = fore.attitude * (fore.velocity - wind);
    // No air speed: no loads, and the evaluation reports α = φ = 0.
    let (alpha, sin, cos) = if v_air == Vec3::zeros() { (0.0, 0.0, 1.0) } else { cross_flow(&v_air) };
    Ok(Sample { t, alpha, roll: [sin, cos], body_rate: fore.rates.norm(), altitude: fore.position.z, canopy })
}

/// The history of a run's rows: each row's columns from a fresh evaluation of its state.
/// With `states`, also each row's state and modes. An evaluation that fails (it cannot,
/// for rows the run has sampled) ends the history there, with the error.
pub fn history(model: &Model, rows: &Rows, states: bool) -> (History, Option<RunError>) {
    let mut layout = Layout::new(model);
    let width = layout.names.len();
    let mut history = History {
        // The names move (filling a row reads only the layout's sources): a copy was a
        // hundred strings allocated and freed, a third of a summary-only run's history.
        names: std::mem::take(&mut layout.names),
        // (vec![v; n] would clone v without its capacity.)
        columns: (0..width).map(|_| Vec::with_capacity(rows.len())).collect(),
        ..Default::default()
    };
    let mut snapshot = Snapshot::default();
    let mut row = vec![0.0; width];
    for i in 0..rows.len() {
        let (t, y, disc) = (rows.t[i], rows.state(i), rows.modes(i));
        if let Err(e) = evaluate_into(model, disc, t, y, &mut snapshot) {
            return (history, Some(e));
        }
        layout.fill(&snapshot, disc, rows.signed[i], &mut row);
        for (col, v) in history.columns.iter_mut().zip(&row) {
            col.push(*v);
        }
        if states {
            history.states.push(y.to_vec());
            history.discrete.push(*disc);
        }
    }
    (history, None)
}
