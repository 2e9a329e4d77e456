//! The run's summary: why it ended, its figures, and the running tracker behind them.

use crate::aero::clamp;
use crate::frames::Vec3;
use crate::model::Model;
use crate::state::{self, Body};

use super::rows::Sample;
use super::stabilised::{Oscillation, Stabilisation};

/// Why the run ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EndReason {
    Time,
    Altitude,
    Error,
}

impl EndReason {
    pub fn as_str(self) -> &'static str {
        match self {
            EndReason::Time => "time",
            EndReason::Altitude => "altitude",
            EndReason::Error => "error",
        }
    }
}

/// One decelerator's figures.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DeceleratorSummary {
    pub name: String,
    /// Its tether's largest tension, located on the dense output, N.
    pub peak_tension: f64,
    pub t_peak_tension: f64,
    /// When it deployed (run.t_start when attached from the start), s.
    pub t_deploy: Option<f64>,
    /// When its lines and riser were first stretched, s.
    pub t_line_stretch: Option<f64>,
    pub t_release: Option<f64>,
}

/// The forebody's impact at the altitude floor.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Impact {
    pub t: f64,
    /// |velocity of O|, inertial, m/s.
    pub speed: f64,
    /// Downward speed of O, m/s.
    pub vertical_speed: f64,
    /// Between the forebody's axis Xb and the vertical, 0 to π/2, rad.
    pub angle: f64,
    /// Horizontal distance of O from its start, m.
    pub drift: f64,
    /// Downrange X and crossrange Y of O, m.
    pub x: f64,
    pub y: f64,
}

impl Impact {
    pub(crate) fn at(model: &Model, y: &[f64], t: f64) -> Impact {
        let b = Body::read(y, state::FOREBODY);
        let axis = Vec3::new(b.attitude[(0, 0)], b.attitude[(0, 1)], b.attitude[(0, 2)]);
        let d = b.position - model.initial.position;
        Impact {
            t,
            speed: b.velocity.norm(),
            vertical_speed: -b.velocity.z,
            angle: axis.z.abs().min(1.0).acos(),
            drift: d.x.hypot(d.y),
            x: b.position.x,
            y: b.position.y,
        }
    }
}

/// Figures of a whole run.
#[derive(Clone, Debug)]
pub struct Summary {
    pub end_reason: EndReason,
    pub t_end: f64,
    /// The largest tension of any one tether, located on the dense output, N.
    pub peak_tension: f64,
    pub t_peak_tension: f64,
    /// The decelerator whose tether carried it.
    pub peak_tension_of: String,
    /// Each decelerator's figures, in state order.
    pub decelerators: Vec<DeceleratorSummary>,
    /// Each jettisoned part and when it left.
    pub jettisons: Vec<(String, Option<f64>)>,
    /// At the altitude floor.
    pub impact: Option<Impact>,
    /// The largest total angle of attack of the forebody, rad: π for a body that trails
    /// nose toward the canopy (the air from behind). The stability figures are below.
    pub max_alpha: f64,
    pub final_alpha: f64,
    /// |ω| of the forebody, rad/s.
    pub max_body_rate: f64,
    /// Lowest altitude of O, m.
    pub min_altitude: f64,
    pub steps: u64,
    pub rejected_steps: u64,
    pub rhs_evaluations: u64,
    /// Of `steps`, those taken by the implicit method (all for `implicit`, the stiff
    /// phases for `auto`, none otherwise); the rest are explicit.
    pub implicit_steps: u64,
    /// Finite-difference Jacobians of the implicit method (their evaluations are in
    /// `rhs_evaluations`).
    pub jacobians: u64,
    pub wall_seconds: f64,
    /// Largest |1 − |q|| seen before renormalisation, over both bodies.
    pub quaternion_norm_drift: f64,
    /// Relative drift of the total mechanical energy, when the model conserves it.
    pub energy_drift: Option<f64>,
    pub warnings: Vec<String>,
    /// The error that stopped the run, if any.
    pub error: Option<String>,
    /// The forebody's signed angle from trailing: settling into `run.stabilised_within`
    /// and its last oscillation.
    pub forebody_oscillation: Oscillation,
    /// The same for the (first) canopy's angle of attack.
    pub canopy_oscillation: Oscillation,
}

/// Whether nothing dissipates or adds energy: no aerodynamics, no damping, nothing time-dependent.
pub(crate) fn conserves_energy(model: &Model) -> bool {
    let fa = &model.forebody.aero;
    let zero3 = |t: &crate::table::Table3| t.values().iter().all(|&v| v == 0.0);
    let zero2 = |t: &crate::table::Table2| t.values().iter().all(|&v| v == 0.0);
    let damping_zero = match &fa.damping {
        crate::aero::Damping::Constant(c) => c.iter().all(|&v| v == 0.0),
        crate::aero::Damping::Tables { tables, .. } => tables.iter().all(zero3),
    };
    let fore_zero = zero3(&fa.ca)
        && zero3(&fa.cn)
        && zero3(&fa.cm)
        && fa.lateral.as_ref().is_none_or(|l| l.iter().all(zero3))
        && damping_zero;
    let decs_ok = model.decelerators.iter().all(|d| {
        let steady = d.inflation.is_constant() && d.added_mass.is_none();
        d.damping_ratio == 0.0 && zero2(&d.aero.ca) && zero2(&d.aero.cn) && zero2(&d.aero.cm) && steady
    });
    model.wind.is_none() && fore_zero && decs_ok
}

/// Running figures of the summary.
pub(crate) struct Tracker {
    pub(crate) decelerators: Vec<DeceleratorSummary>,
    pub(crate) jettisons: Vec<(String, Option<f64>)>,
    pub(crate) impact: Option<Impact>,
    pub(crate) max_alpha: f64,
    /// The last row's angle of attack.
    pub(crate) final_alpha: f64,
    pub(crate) max_body_rate: f64,
    pub(crate) min_altitude: f64,
    pub(crate) clamped: u32,
    pub(crate) clamp_first: [f64; 8],
    pub(crate) quaternion_drift: f64,
    pub(crate) energy0: Option<f64>,
    pub(crate) energy_drift: f64,
    pub(crate) stabilisation: Stabilisation,
}

impl Tracker {
    pub(crate) fn new(model: &Model) -> Tracker {
        let t0 = model.run.t_start;
        let decelerators = model
            .decelerators
            .iter()
            .map(|d| DeceleratorSummary { name: d.name.clone(), t_peak_tension: t0, ..Default::default() })
            .collect();
        Tracker {
            decelerators,
            jettisons: model.jettisons.iter().map(|j| (j.name.clone(), None)).collect(),
            impact: None,
            max_alpha: 0.0,
            final_alpha: 0.0,
            max_body_rate: 0.0,
            min_altitude: f64::INFINITY,
            clamped: 0,
            clamp_first: [0.0; 8],
            quaternion_drift: 0.0,
            energy0: None,
            energy_drift: 0.0,
            stabilisation: Stabilisation::new(model),
        }
    }

    /// The decelerator with the largest peak tension (the first on a tie) and its figures.
    pub(crate) fn peak(&self) -> (usize, DeceleratorSummary) {
        let best = (0..self.decelerators.len()).fold(0, |b, k| {
            if self.decelerators[k].peak_tension > self.decelerators[b].peak_tension {
                k
            } else {
                b
            }
        });
        (best, self.decelerators.get(best).cloned().unwrap_or_default())
    }

    /// An output row's figures (peak tension and clamps are tracked at every step).
    pub(crate) fn observe(&mut self, s: &Sample) {
        self.stabilisation.observe(s);
        self.max_alpha = self.max_alpha.max(s.alpha);
        self.final_alpha = s.alpha;
        self.max_body_rate = self.max_body_rate.max(s.body_rate);
        self.min_altitude = self.min_altitude.min(s.altitude);
    }

    /// At a step's end, from its state and what the derivative's probe saw there.
    pub(crate) fn observe_step(&mut self, t: f64, y: &[f64], alpha: f64, clamped: u32) {
        let o = state::FOREBODY;
        let rates = &y[o + state::RATES..o + state::RATES + 3];
        self.max_alpha = self.max_alpha.max(alpha);
        self.max_body_rate = self.max_body_rate.max(rates.iter().map(|w| w * w).sum::<f64>().sqrt());
        self.min_altitude = self.min_altitude.min(y[o + state::POSITION + 2]);
        self.note_clamps(clamped, t);
    }

    fn note_clamps(&mut self, flags: u32, t: f64) {
        let new = flags & !self.clamped;
        if new == 0 {
            // Nearly every step: no flag newly raised, no scan of the flags' times.
            return;
        }
        for (bit, first) in self.clamp_first.iter_mut().enumerate() {
            if new & (1 << bit) != 0 {
                *first = t;
            }
        }
        self.clamped |= flags;
    }

    pub(crate) fn warnings(&self) -> Vec<String> {
        clamp::NAMES
            .iter()
            .filter(|(bit, _)| self.clamped & bit != 0)
            .map(|(bit, name)| {
                let t = self.clamp_first[bit.trailing_zeros() as usize];
                format!("{name}: the flight condition left the table's grid (first at t = {t:.4} s); values were held at the grid's edge")
            })
            .collect()
    }
}
