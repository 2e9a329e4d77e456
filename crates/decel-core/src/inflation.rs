//! The decelerator's drag area S_p(t) = (CD·S)(t) [SP, SPD] (model.md 7.2).
//!
//! Two modes: a time table (OPSP = 0), and automatic reefing (OPSP = 1) in up to three
//! stages along the report's second-degree curve, each with its fill time n·D/V from the
//! decelerator's speed when the stage starts. That speed is only known during the run, so a
//! stage's timing lives in a small [`InflationState`] that the run sets at the stage's start
//! (an event). The law in force is the state's [`Phase`] (model.md 12): the run switches it
//! at each breakpoint it lands on ([`Inflation::switch`]) and the area reads the phase's
//! own law, never comparing the time with a breakpoint, so a step that starts on one
//! uses the law to its right.

/// How the drag area evolves.
#[derive(Clone, Debug)]
pub enum Inflation {
    /// A time table [TTIP, SSP] (OPSP = 0): linear between points, constant outside.
    Table {
        /// Absolute times (run.t_start + TTIP), s, increasing.
        time: Vec<f64>,
        /// Drag areas, m².
        area: Vec<f64>,
    },
    /// Automatic reefing [OPSP = 1].
    Reefed(Reefing),
}

/// Automatic reefing: the stages as given.
#[derive(Clone, Debug)]
pub struct Reefing {
    /// [SPR0], m².
    pub initial_area: f64,
    pub stages: Vec<Stage>,
    /// [TR3], absolute s; the area holds from then on.
    pub end: Option<f64>,
    /// Fill constant n.
    pub fill_constant: f64,
    /// Nominal diameter DP and full-open drag area, for D_stage = DP·√(SPRU/S_full).
    pub nominal_diameter: f64,
    pub full_area: f64,
}

/// One stage as given.
#[derive(Clone, Copy, Debug)]
pub struct Stage {
    /// [TRi], absolute s.
    pub start: f64,
    /// [SPRU], m².
    pub area: f64,
    /// [PCTOi], share of SPRU.
    pub overinflation: f64,
}

/// A started stage: its curve, fixed when it starts.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StageRun {
    /// [TINT], s.
    pub start: f64,
    /// [SPRL], m².
    pub from: f64,
    /// [SPRU], m².
    pub to: f64,
    /// [TFI], s.
    pub fill_time: f64,
    /// τ of the peak area (1 + PCTO)·SPRU; equals the fill time without over-inflation.
    pub peak: f64,
    /// [XPBDI], m/s: the speed the fill time came from.
    pub speed: f64,
    /// The quadratic's coefficient (SPRU − SPRL)/TFI², m²/s², fixed with the stage.
    pub growth: f64,
}

impl StageRun {
    /// Area and rate at τ = t − TINT along the quadratic (growing and over-inflating).
    #[inline]
    fn curve(&self, t: f64) -> (f64, f64) {
        let tau = t - self.start;
        let k = self.growth;
        (self.from + k * tau * tau, 2.0 * k * tau)
    }

    /// The mirror image of the rise past SPRU about the peak, back down to SPRU (returning).
    #[inline]
    fn mirror(&self, t: f64) -> (f64, f64) {
        let (s, rate) = self.curve(2.0 * (self.start + self.peak) - t);
        (s, -rate)
    }

    /// [TINF]: when the area first reaches SPRU.
    pub fn full_open(&self) -> f64 {
        self.start + self.fill_time
    }

    /// The stage's phase switches after its start, in time order: TINF, and with
    /// over-inflation the peak and the return to SPRU.
    pub fn switches(&self) -> impl Iterator<Item = (f64, Switch)> {
        let over = self.peak > self.fill_time;
        let peak = self.start + self.peak;
        let settled = self.start + 2.0 * self.peak - self.fill_time;
        [(self.full_open(), Switch::FullOpen), (peak, Switch::Peak), (settled, Switch::Settled)]
            .into_iter()
            .take(if over { 3 } else { 1 })
    }
}

/// The law of the area in force (model.md 12), switched only by [`Inflation::switch`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Phase {
    /// The area holds [`InflationState::held`]: before the first stage or table point,
    /// after a stage has settled, after the table's last point, after TR3.
    #[default]
    Held,
    /// The current stage's quadratic, up to SPRU.
    Growing,
    /// The same quadratic past SPRU, up to (1 + PCTO)·SPRU.
    OverInflating,
    /// Its mirror image about the peak, back to SPRU.
    Returning,
    /// Linear on the table's interval [time[i], time[i + 1]].
    Interval(usize),
}

/// A scheduled switch of the phase: the run lands on its time and calls [`Inflation::switch`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Switch {
    /// [TINF]: over-inflating, or held at SPRU without over-inflation.
    FullOpen,
    /// The over-inflation's peak: returning.
    Peak,
    /// Back at SPRU: held.
    Settled,
    /// The table's point `i`: its interval, or held from the last point.
    Point(usize),
    /// [TR3]: held at the area reached, for good.
    End,
}

/// The stages started so far and the phase in force (the inflation's run-time state).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct InflationState {
    pub stages: [StageRun; 3],
    pub started: usize,
    pub phase: Phase,
    /// The area while [`Phase::Held`], m².
    pub held: f64,
    /// TR3 has passed: the area holds and no switch applies any more.
    pub ended: bool,
}

impl InflationState {
    /// Start stage `k` on its curve (a `stage_start` event); false after TR3 (nothing changes).
    pub fn begin(&mut self, k: usize, run: StageRun) -> bool {
        if self.ended {
            return false;
        }
        self.stages[k] = run;
        self.started = k + 1;
        self.phase = Phase::Growing;
        true
    }

    /// The stage in force, if one has started.
    pub fn current(&self) -> Option<&StageRun> {
        self.started.checked_sub(1).map(|k| &self.stages[k])
    }
}

/// The drag area and its rate at one time.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct AreaState {
    /// S_p, m².
    pub area: f64,
    /// dS_p/dt, m²/s (by the phase in force: at a breakpoint, the law to its right).
    pub rate: f64,
    /// Inflation stage: 0 before the first starts (and in table mode), then 1 to 3.
    pub stage: u32,
}

impl Inflation {
    /// The area at `t` by the law of the phase in force.
    #[inline]
    pub fn at(&self, t: f64, state: &InflationState) -> AreaState {
        let stage = state.started as u32;
        let (area, rate) = match (state.phase, self) {
            (Phase::Held, _) => (state.held, 0.0),
            (Phase::Growing | Phase::OverInflating, _) => state.current().map_or((state.held, 0.0), |s| s.curve(t)),
            (Phase::Returning, _) => state.current().map_or((state.held, 0.0), |s| s.mirror(t)),
            (Phase::Interval(i), Inflation::Table { time, area }) => {
                let rate = (area[i + 1] - area[i]) / (time[i + 1] - time[i]);
                (area[i] + rate * (t - time[i]), rate)
            }
            (Phase::Interval(_), Inflation::Reefed(_)) => (state.held, 0.0),
        };
        AreaState { area, rate, stage }
    }

    /// The state at the run's start `t0`: held at the initial area, or on the table's
    /// interval holding t0 (a point at t0 counts as passed: the law to its right).
    pub fn initial_state(&self, t0: f64) -> InflationState {
        let mut state = InflationState::default();
        match self {
            Inflation::Reefed(r) => state.held = r.initial_area,
            Inflation::Table { time, area } => {
                let passed = time.partition_point(|&x| x <= t0);
                match passed {
                    0 => state.held = area[0],
                    p if p == time.len() => state.held = area[p - 1],
                    p => state.phase = Phase::Interval(p - 1),
                }
            }
        }
        state
    }

    /// The table's points after `t0` with their switches (none for reefing: its stages'
    /// switches are scheduled as each starts).
    pub fn table_switches(&self, t0: f64) -> impl Iterator<Item = (f64, Switch)> + '_ {
        let time: &[f64] = match self {
            Inflation::Table { time, .. } => time,
            Inflation::Reefed(_) => &[],
        };
        time.iter().enumerate().filter(move |(_, &t)| t > t0).map(|(i, &t)| (t, Switch::Point(i)))
    }

    /// The full-open drag area implied by the inflation.
    pub fn final_area(&self) -> f64 {
        match self {
            Inflation::Table { area, .. } => *area.last().expect("validated non-empty"),
            Inflation::Reefed(r) => r.stages.last().map_or(r.initial_area, |s| s.area),
        }
    }

    /// Whether the area never changes.
    pub fn is_constant(&self) -> bool {
        match self {
            Inflation::Table { area, .. } => area.iter().all(|&s| s == area[0]),
            Inflation::Reefed(r) => r.stages.iter().all(|s| s.area == r.initial_area && s.overinflation == 0.0),
        }
    }

    /// Apply a scheduled switch at `t` for stage `stage` (0-based; 0 for the table). A
    /// switch of a stage no longer in force (a later one has started) or after TR3 does
    /// nothing; returns whether the law changed.
    pub fn switch(&self, state: &mut InflationState, stage: usize, switch: Switch, t: f64) -> bool {
        if state.ended {
            return false;
        }
        let current = state.current().copied();
        let is_current = current.is_some() && state.started == stage + 1;
        match (switch, self) {
            (Switch::End, _) => {
                state.held = self.at(t, state).area;
                state.phase = Phase::Held;
                state.ended = true;
            }
            (Switch::Point(i), Inflation::Table { time, area }) => {
                if i + 1 < time.len() {
                    state.phase = Phase::Interval(i);
                } else {
                    state.held = area[i];
                    state.phase = Phase::Held;
                }
            }
            (Switch::Point(_), Inflation::Reefed(_)) => return false,
            (_, _) if !is_current => return false,
            (Switch::FullOpen, _) => {
                let run = current.expect("checked");
                if run.peak > run.fill_time {
                    state.phase = Phase::OverInflating;
                } else {
                    state.held = run.to;
                    state.phase = Phase::Held;
                }
            }
            (Switch::Peak, _) => state.phase = Phase::Returning,
            (Switch::Settled, _) => {
                state.held = current.expect("checked").to;
                state.phase = Phase::Held;
            }
        }
        true
    }
}

impl Reefing {
    /// Start stage `k` at its time with the decelerator's air-relative speed `speed`;
    /// returns the stage's curve and, when it starts before the previous stage has opened or
    /// during its over-inflation, a warning (it then starts from the previous stage's SPRU).
    pub fn start_stage(&self, k: usize, state: &InflationState, speed: f64) -> (StageRun, Option<String>) {
        let stage = &self.stages[k];
        let from = if k == 0 { self.initial_area } else { self.stages[k - 1].area };
        let warning = if k > 0 { early_start_warning(k, stage.start, &state.stages[k - 1]) } else { None };
        let d_stage = self.nominal_diameter * (stage.area / self.full_area).sqrt();
        let fill_time = self.fill_constant * d_stage / speed.max(1e-6);
        let peak = if stage.area > from && stage.overinflation > 0.0 {
            fill_time * (((1.0 + stage.overinflation) * stage.area - from) / (stage.area - from)).sqrt()
        } else {
            fill_time
        };
        let growth = (stage.area - from) / (fill_time * fill_time);
        (StageRun { start: stage.start, from, to: stage.area, fill_time, peak, speed, growth }, warning)
    }
}

/// Stage `k + 1` (1-based) starting at `start` while stage `k`'s area is not yet at SPRU:
/// before it has opened, or during its over-inflation (the area then drops to SPRU).
fn early_start_warning(k: usize, start: f64, prev: &StageRun) -> Option<String> {
    let n = k + 1;
    if start < prev.full_open() {
        return Some(format!(
            "stage {n} starts at t = {start:.4} s, before stage {k} has opened (t = {:.4} s): it starts from stage {k}'s drag area",
            prev.full_open(),
        ));
    }
    let over_end = prev.start + 2.0 * prev.peak - prev.fill_time;
    if start < over_end {
        let on_rise = start <= prev.start + prev.peak;
        let area = if on_rise { prev.curve(start).0 } else { prev.mirror(start).0 };
        let excess = 100.0 * (area / prev.to - 1.0);
        return Some(format!(
            "stage {n} starts at t = {start:.4} s, during stage {k}'s over-inflation (until t = {over_end:.4} s): the area drops from {excess:.2} % above stage {k}'s drag area to it"
        ));
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    /// What a run does: every switch (and stage start, at `speeds`) up to and including
    /// `t` applied in time order, then the area by the phase in force at `t`.
    fn drive(inf: &Inflation, speeds: &[f64], t: f64) -> (AreaState, InflationState) {
        let mut state = inf.initial_state(0.0);
        // (time, stage, switch); a stage start is `None`.
        let mut agenda: Vec<(f64, usize, Option<Switch>)> =
            inf.table_switches(0.0).map(|(tt, sw)| (tt, 0, Some(sw))).collect();
        if let Inflation::Reefed(r) = inf {
            agenda.extend(r.stages.iter().enumerate().map(|(k, st)| (st.start, k, None)));
            agenda.extend(r.end.map(|e| (e, 0, Some(Switch::End))));
        }
        while let Some(pos) =
            agenda.iter().enumerate().filter(|(_, a)| a.0 <= t).min_by(|a, b| a.1 .0.total_cmp(&b.1 .0)).map(|(i, _)| i)
        {
            let (te, k, sw) = agenda.remove(pos);
            match (sw, inf) {
                (Some(sw), _) => {
                    inf.switch(&mut state, k, sw, te);
                }
                (None, Inflation::Reefed(r)) => {
                    let (run, _) = r.start_stage(k, &state, speeds[k]);
                    if state.begin(k, run) {
                        agenda.extend(run.switches().map(|(ts, sw)| (ts, k, Some(sw))));
                    }
                }
                (None, Inflation::Table { .. }) => unreachable!(),
            }
        }
        (inf.at(t, &state), state)
    }

    #[test]
    fn table_is_linear_and_held_outside() {
        let inf = Inflation::Table { time: vec![1.0, 2.0, 4.0], area: vec![10.0, 30.0, 40.0] };
        let at = |t| drive(&inf, &[], t).0;
        assert_eq!(at(0.0).area, 10.0);
        assert_eq!(at(0.0).rate, 0.0);
        assert_eq!(at(1.5), AreaState { area: 20.0, rate: 20.0, stage: 0 });
        // On a point, the law to its right.
        assert_eq!(at(2.0).rate, 5.0);
        assert_eq!(at(1.0).rate, 20.0);
        assert_eq!(at(4.0), AreaState { area: 40.0, rate: 0.0, stage: 0 });
        assert_eq!(at(9.0), AreaState { area: 40.0, rate: 0.0, stage: 0 });
        // A run starting inside an interval starts on it.
        assert_eq!(inf.initial_state(1.5).phase, Phase::Interval(0));
        assert_eq!(inf.initial_state(2.0).phase, Phase::Interval(1));
        assert_eq!(inf.table_switches(2.0).count(), 1);
    }

    fn reefing(overinflation: f64) -> Reefing {
        Reefing {
            initial_area: 10.0,
            stages: vec![
                Stage { start: 1.0, area: 80.0, overinflation },
                Stage { start: 5.0, area: 100.0, overinflation },
            ],
            end: None,
            fill_constant: 10.0,
            nominal_diameter: 10.0,
            full_area: 100.0,
        }
    }

    #[test]
    fn fill_time_is_n_d_over_v() {
        let r = reefing(0.0);
        let (run, _) = r.start_stage(0, &InflationState::default(), 50.0);
        // D_stage = 10 √0.8, TFI = n D / V; exact arithmetic up to rounding (1e-14).
        let expect = 10.0 * 10.0 * 0.8_f64.sqrt() / 50.0;
        assert!((run.fill_time - expect).abs() < 1e-14);
    }

    #[test]
    fn curve_is_quadratic_and_continuous() {
        let inf = Inflation::Reefed(reefing(0.0));
        let speeds = [50.0, 40.0];
        let st = drive(&inf, &speeds, 20.0).1.stages[0];
        for f in [0.0, 0.1, 0.37, 0.5, 0.9, 1.0] {
            let t = st.start + f * st.fill_time;
            let a = drive(&inf, &speeds, t).0;
            // S = SPRL + (SPRU − SPRL) f²: rounding only (1e-12).
            assert!((a.area - (10.0 + 70.0 * f * f)).abs() < 1e-12, "{f}: {a:?}");
        }
        // Continuous at every stage boundary: just before and at each start.
        for t in [1.0, 5.0] {
            let (a, b) = (drive(&inf, &speeds, t - 1e-12).0.area, drive(&inf, &speeds, t).0.area);
            assert!((a - b).abs() < 1e-6, "{t}: {a} vs {b}");
        }
        assert_eq!(drive(&inf, &speeds, 20.0).0.area, 100.0);
        assert_eq!(drive(&inf, &speeds, 0.5).0.stage, 0);
        assert_eq!(drive(&inf, &speeds, 3.0).0.stage, 1);
        assert_eq!(drive(&inf, &speeds, 6.0).0.stage, 2);
        // At a stage's start the rate is the curve's (zero), at TINF the held zero.
        assert_eq!(drive(&inf, &speeds, st.full_open()).1.phase, Phase::Held);
    }

    #[test]
    fn overinflation_peaks_and_returns() {
        let inf = Inflation::Reefed(reefing(0.1));
        let at = |t| drive(&inf, &[50.0], t);
        let st = at(2.0).1.stages[0];
        let (peak, state) = at(st.start + st.peak);
        // The peak equals (1 + PCTO)·SPRU to rounding (1e-12 relative); from it, returning.
        assert!((peak.area - 88.0).abs() < 1e-12 * 88.0);
        assert_eq!(state.phase, Phase::Returning);
        assert!(peak.rate < 0.0);
        assert_eq!(at(st.full_open()).1.phase, Phase::OverInflating);
        assert_eq!(at(st.full_open() - 1e-9).1.phase, Phase::Growing);
        // Symmetric about the peak, back to SPRU at peak + TOVER, then held.
        let tover = st.peak - st.fill_time;
        let (up, down) = (at(st.start + st.peak - 0.3 * tover).0.area, at(st.start + st.peak + 0.3 * tover).0.area);
        assert!((up - down).abs() < 1e-12 * up);
        assert!((at(st.start + st.peak + tover - 1e-12).0.area - 80.0).abs() < 1e-9);
        assert_eq!(at(st.start + st.peak + tover).0, AreaState { area: 80.0, rate: 0.0, stage: 1 });
        assert_eq!(at(st.start + st.peak + 1.01 * tover).0.area, 80.0);
        assert!(at(st.start + st.peak + 0.5 * tover).0.rate < 0.0);
    }

    #[test]
    fn rate_is_the_derivative_of_the_area() {
        let inf = Inflation::Reefed(reefing(0.15));
        let speeds = [50.0, 30.0];
        for i in 1..400 {
            let t = 0.02 * i as f64 + 0.0071;
            let h = 1e-6;
            // Within one phase: the state at t, the law at t ± h.
            let (a, state) = drive(&inf, &speeds, t);
            let fd = (inf.at(t + h, &state).area - inf.at(t - h, &state).area) / (2.0 * h);
            // Central difference on a quadratic is exact up to rounding (~1e-7 here).
            assert!((fd - a.rate).abs() < 1e-4 * (1.0 + a.rate.abs()), "t = {t}: {fd} vs {}", a.rate);
        }
    }

    #[test]
    fn end_holds_and_stale_switches_do_nothing() {
        let mut r = reefing(0.1);
        r.end = Some(1.5);
        let inf = Inflation::Reefed(r);
        let (a, state) = drive(&inf, &[50.0, 50.0], 1.5);
        assert!(state.ended && state.phase == Phase::Held && a.rate == 0.0);
        // The stage's TINF and the next stage's start come later and change nothing.
        assert_eq!(drive(&inf, &[50.0, 50.0], 9.0).0, a);
    }

    #[test]
    fn early_stage_starts_from_previous_area_with_warning() {
        let mut r = reefing(0.0);
        r.stages[1].start = 1.05; // stage 1 takes 1.6 s to open at 50 m/s
        let mut s = InflationState::default();
        let (run, w) = r.start_stage(0, &s, 50.0);
        s.begin(0, run);
        let (run2, w2) = r.start_stage(1, &s, 50.0);
        assert!(w.is_none() && w2.is_some());
        assert_eq!(run2.from, 80.0);
        // Stage 1's TINF, after stage 2 has started, is stale.
        s.begin(1, run2);
        let inf = Inflation::Reefed(r);
        assert!(!inf.switch(&mut s, 0, Switch::FullOpen, run.full_open()));
        assert_eq!(s.phase, Phase::Growing);
    }

    #[test]
    fn stage_during_overinflation_warns() {
        // Stage 1 over-inflates by 20 % past its full open, then returns to its SPRU.
        let mut r = reefing(0.2);
        let s0 = InflationState::default();
        let (run, _) = r.start_stage(0, &s0, 50.0);
        // Mid-excursion, at its peak: on the rise's curve.
        let s = InflationState {
            stages: [run, StageRun::default(), StageRun::default()],
            started: 1,
            phase: Phase::OverInflating,
            ..Default::default()
        };
        let over_end = run.start + 2.0 * run.peak - run.fill_time;
        // Just before the over-inflation ends: warned, and the drop it names is the area's.
        r.stages[1].start = 0.5 * (run.full_open() + over_end);
        let (run2, w) = r.start_stage(1, &s, 50.0);
        let w = w.expect("a warning");
        let excess = 100.0 * (Inflation::Reefed(r.clone()).at(r.stages[1].start - 1e-12, &s).area / 80.0 - 1.0);
        assert!(excess > 1.0 && w.contains("over-inflation") && w.contains(&format!("{excess:.2} %")), "{w}");
        assert_eq!(run2.from, 80.0);
        // After it has ended: no warning.
        r.stages[1].start = over_end + 1e-9;
        assert!(r.start_stage(1, &s, 50.0).1.is_none());
    }
}
