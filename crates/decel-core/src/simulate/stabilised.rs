//! Is it stable? The signed angle from trailing and the figures of its last oscillation,
//! tracked during the run (a summary-only run has no history to read them from).
//!
//! The total angle of attack folds at trailing: a body swinging through it reads
//! 180°, 179°, 180°, 179° and its largest value says nothing. Its signed counterpart is
//! the angle from trailing with the sign of the side the cross flow comes from, taken
//! relative to the plane the body oscillates in: each sample's cross-flow direction
//! (in the body's Y–Z plane) is compared with the previous one, and the sign flips when
//! the direction turns by more than a right angle between them, as it does when the
//! body swings through trailing. A plane that turns slowly (coning) carries the sign
//! with it, so coning reads as a steady angle, a pendulum as an oscillation about zero.

use super::rows::Sample;
use crate::model::Model;

/// The total angle of attack at which the forebody trails: π when its tether pulls ahead of
/// its centre of mass (the nose toward the canopy, the air from behind), 0 otherwise.
pub fn trailing_alpha(model: &Model) -> f64 {
    let fb = &model.forebody;
    if fb.tether_point.x >= fb.cg_offset.x {
        std::f64::consts::PI
    } else {
        0.0
    }
}

/// A swing smaller than this (rad) is not counted as an oscillation: the extremum search's
/// hysteresis, so rounding-level wobble after the body has settled is ignored.
const HYSTERESIS: f64 = 1e-4;

/// The last oscillation and the settling of one body's signed angle.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Oscillation {
    /// When the angle entered the band about trailing for good (None: it ended outside).
    pub t_stabilised: Option<f64>,
    /// Half the swing between the last maximum and minimum, rad.
    pub amplitude: Option<f64>,
    /// Between the last two extrema of the same kind, s.
    pub period: Option<f64>,
}

/// The running state of one body's signed angle.
#[derive(Clone, Copy, Debug)]
pub(crate) struct SignedAngle {
    band: f64,
    /// The cross-flow direction the sign is taken against.
    reference: Option<[f64; 2]>,
    pub(crate) value: f64,
    t_prev: Option<f64>,
    /// |angle| of the previous sample.
    magnitude_prev: f64,
    t_stabilised: Option<f64>,
    /// −1 falling, +1 rising, 0 not yet known; the candidate extremum (t, value).
    trend: i8,
    candidate: (f64, f64),
    last_max: Option<(f64, f64)>,
    last_min: Option<(f64, f64)>,
    period: Option<f64>,
}

impl SignedAngle {
    pub(crate) fn new(band: f64) -> SignedAngle {
        SignedAngle {
            band,
            reference: None,
            value: 0.0,
            t_prev: None,
            magnitude_prev: 0.0,
            t_stabilised: None,
            trend: 0,
            candidate: (0.0, 0.0),
            last_max: None,
            last_min: None,
            period: None,
        }
    }

    /// A sample at time `t`: the angle from trailing (≥ 0) and the direction of the cross
    /// flow, (sin φ, cos φ) of its roll angle φ.
    pub(crate) fn observe(&mut self, t: f64, from_trailing: f64, d: [f64; 2]) {
        if self.t_prev.is_some_and(|tp| t < tp) {
            return;
        }
        let sign = match self.reference {
            Some(r) if d[0] * r[0] + d[1] * r[1] < 0.0 => -1.0,
            _ => 1.0,
        };
        if from_trailing > 0.0 {
            self.reference = Some([sign * d[0], sign * d[1]]);
        }
        self.value = sign * from_trailing;
        self.settle(t, from_trailing);
        self.extremum(t, self.value);
        self.t_prev = Some(t);
        self.magnitude_prev = from_trailing;
    }

    fn settle(&mut self, t: f64, magnitude: f64) {
        if magnitude > self.band {
            self.t_stabilised = None;
        } else if self.t_stabilised.is_none() {
            // Entered between the previous sample (outside, or none) and this one.
            self.t_stabilised = Some(match self.t_prev {
                Some(tp) if self.magnitude_prev > self.band => {
                    tp + (t - tp) * (self.magnitude_prev - self.band) / (self.magnitude_prev - magnitude)
                }
                _ => t,
            });
        }
    }

    fn extremum(&mut self, t: f64, v: f64) {
        if self.t_prev.is_none() {
            self.candidate = (t, v);
            return;
        }
        let (tc, vc) = self.candidate;
        if self.trend == 0 {
            // The first move beyond the hysteresis sets the direction; the start is no extremum.
            if (v - vc).abs() > HYSTERESIS {
                self.trend = if v > vc { 1 } else { -1 };
                self.candidate = (t, v);
            }
        } else if self.trend > 0 {
            if v >= vc {
                self.candidate = (t, v);
            } else if v < vc - HYSTERESIS {
                self.period = self.last_max.map(|(t0, _)| tc - t0);
                self.last_max = Some((tc, vc));
                self.trend = -1;
                self.candidate = (t, v);
            }
        } else if v <= vc {
            self.candidate = (t, v);
        } else if v > vc + HYSTERESIS {
            self.period = self.last_min.map(|(t0, _)| tc - t0);
            self.last_min = Some((tc, vc));
            self.trend = 1;
            self.candidate = (t, v);
        }
    }

    pub(crate) fn figures(&self) -> Oscillation {
        let amplitude = match (self.last_max, self.last_min) {
            (Some((_, hi)), Some((_, lo))) => Some(0.5 * (hi - lo)),
            _ => None,
        };
        Oscillation { t_stabilised: self.t_stabilised, amplitude, period: self.period }
    }
}

/// The forebody's and the (first) canopy's signed angles.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Stabilisation {
    trailing: f64,
    pub(crate) forebody: SignedAngle,
    pub(crate) canopy: SignedAngle,
}

impl Stabilisation {
    pub(crate) fn new(model: &Model) -> Stabilisation {
        let band = model.run.stabilised_within;
        Stabilisation {
            trailing: trailing_alpha(model),
            forebody: SignedAngle::new(band),
            canopy: SignedAngle::new(band),
        }
    }

    pub(crate) fn observe(&mut self, s: &Sample) {
        self.forebody.observe(s.t, (s.alpha - self.trailing).abs(), s.roll);
        if let Some((alpha, roll)) = s.canopy {
            self.canopy.observe(s.t, alpha, roll);
        }
    }

    /// The signed angles now, forebody and canopy, rad.
    pub(crate) fn values(&self) -> [f64; 2] {
        [self.forebody.value, self.canopy.value]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A planar swing: the cross flow comes from one side, then the other.
    fn swing(a: &mut SignedAngle, t: f64, angle: f64) {
        a.observe(t, angle.abs(), if angle >= 0.0 { [0.0, 1.0] } else { [0.0, -1.0] });
    }

    #[test]
    fn a_decaying_swing_gives_its_period_amplitude_and_settling_time() {
        let (period, decay) = (2.0, 0.3);
        let band = 0.1;
        let mut a = SignedAngle::new(band);
        let angle = |t: f64| 0.5 * (-decay * t).exp() * (std::f64::consts::TAU * t / period).cos();
        let dt = 1e-3;
        let mut t_out: f64 = 0.0;
        for i in 0..=20_000 {
            let t = i as f64 * dt;
            swing(&mut a, t, angle(t));
            // The sign follows the swing through trailing.
            assert!((a.value - angle(t)).abs() < 1e-12, "t = {t}");
            if angle(t).abs() > band {
                t_out = t;
            }
        }
        let f = a.figures();
        // Sampled extrema: within a sample of the true period.
        assert!((f.period.unwrap() - period).abs() < 2.0 * dt, "{:?}", f.period);
        let ts = f.t_stabilised.unwrap();
        assert!(ts > t_out && ts < t_out + dt, "{ts} vs {t_out}");
        // The last swing above the hysteresis, about the last extrema.
        let amp = f.amplitude.unwrap();
        assert!(amp > HYSTERESIS && amp < 0.01, "{amp}");
    }

    #[test]
    fn coning_keeps_its_sign() {
        let mut a = SignedAngle::new(0.1);
        for i in 0..1000 {
            let t = i as f64 * 0.01;
            a.observe(t, 0.2, [(0.5 * t).sin(), (0.5 * t).cos()]);
            assert!((a.value - 0.2).abs() < 1e-15);
        }
        assert_eq!(a.figures().t_stabilised, None);
    }
}
