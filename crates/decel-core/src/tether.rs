//! The quasilinear tether [KS, CS, TENS]: suspension lines and tether in series.
//!
//! For a load P at the confluence, each of the NS suspension lines carries P / (NS cos σ)
//! and stretches by ΔL = LS·εL. The ratio AERATO = AE/AE_N scales the line table's load axis
//! (model.md 8): a line carries AERATO·P_table(ε), so εL(P_line) = ε_table(P_line / AERATO).
//! The skirt's radius R = LS sin σ is held by the canopy, so
//! the confluence moves along the axis by Δx with L² = x² + R², that is Δx = ΔL / cos σ
//! (model.md writes ΔL·cos σ, the projection of the stretch, which would leave the cone
//! angle out of the stiffness; see docs/model.md, Deviation 1). Each of the NT tether lines
//! carries P / NT and stretches by LTO·εT. So the elongation is
//!
//!   δ(P) = LS·ε_table(P / (AERATO·NS cos σ)) / cos σ + LTO·εT(P / NT)
//!
//! and a linear line of stiffness EA gives the familiar axial stiffness NS·EA·cos²σ / LS.
//!
//! Both strain tables are piecewise linear in load, so δ(P) is piecewise linear with
//! breakpoints at the union of the two tables' loads; it is inverted exactly, segment by
//! segment, with no allocation. Beyond a table's last point its last slope continues.

/// One piecewise-linear load–strain table (per line): loads and strains from (0, 0), increasing.
#[derive(Clone, Debug)]
pub struct StrainTable {
    load: Vec<f64>,
    strain: Vec<f64>,
    /// Each segment as [`StrainTable::segment`] gives it (its compliance dε/dP computed
    /// once), in one array: one bounds check per read.
    segments: Vec<(f64, f64, f64, f64)>,
}

impl StrainTable {
    /// The case validation guarantees ≥ 2 points from (0, 0), both increasing strictly.
    pub fn new(load: Vec<f64>, strain: Vec<f64>) -> Self {
        debug_assert!(load.len() >= 2 && load.len() == strain.len());
        let n = load.len();
        let segments = (0..n - 1)
            .map(|i| {
                let slope = (strain[i + 1] - strain[i]) / (load[i + 1] - load[i]);
                (load[i], if i + 2 == n { f64::INFINITY } else { load[i + 1] }, strain[i], slope)
            })
            .collect();
        StrainTable { load, strain, segments }
    }

    /// Strain at a load, the last segment extended beyond the table.
    #[inline]
    pub fn strain_at(&self, p: f64) -> f64 {
        let n = self.load.len();
        let i = self.load[1..n - 1].partition_point(|&x| x <= p);
        let (p0, p1) = (self.load[i], self.load[i + 1]);
        let (e0, e1) = (self.strain[i], self.strain[i + 1]);
        e0 + (e1 - e0) * (p - p0) / (p1 - p0)
    }

    /// The largest compliance dε/dP of any segment.
    fn max_compliance(&self) -> f64 {
        self.slopes().fold(0.0, f64::max)
    }

    /// The smallest compliance dε/dP of any segment (the stiffest segment).
    fn min_compliance(&self) -> f64 {
        self.slopes().fold(f64::INFINITY, f64::min)
    }

    fn slopes(&self) -> impl Iterator<Item = f64> + '_ {
        self.segments.iter().map(|s| s.3)
    }

    pub fn loads(&self) -> &[f64] {
        &self.load
    }

    /// Interval `i` (the last extended to infinite load): its load bounds, the strain at
    /// its lower end and its compliance dε/dP.
    #[inline]
    fn segment(&self, i: usize) -> (f64, f64, f64, f64) {
        self.segments[i]
    }
}

/// The linear law of one segment of the load–deflection curve, δ = offset + compliance·P.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SegmentLaw {
    pub offset: f64,
    pub compliance: f64,
    /// Load bounds of the segment, N (upper infinite on the last).
    pub lower: f64,
    pub upper: f64,
    /// Which table's point bounds it (both when they coincide).
    pub upper_is_line: bool,
    pub upper_is_tether: bool,
    pub lower_is_line: bool,
    pub lower_is_tether: bool,
}

impl SegmentLaw {
    /// F_s(δ) and KS on this segment (extended linearly beyond its bounds).
    #[inline]
    pub fn spring(&self, delta: f64) -> SpringState {
        let stiffness = 1.0 / self.compliance;
        SpringState { force: (delta - self.offset) * stiffness, stiffness }
    }
}

/// The series spring of the suspension lines and the tether.
#[derive(Clone, Debug)]
pub struct SeriesSpring {
    pub lines: StrainTable,
    /// [NS]
    pub line_count: f64,
    /// [LS], m.
    pub line_length: f64,
    /// [AERATO]
    pub stiffness_ratio: f64,
    pub tether: StrainTable,
    /// [NT]
    pub tether_count: f64,
    /// [LTO], m.
    pub tether_length: f64,
}

/// The spring force and stiffness at an elongation.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SpringState {
    /// F_s(δ), N.
    pub force: f64,
    /// KS = dF_s/dδ, N/m.
    pub stiffness: f64,
}

impl SeriesSpring {
    /// The total load at which each line carries one unit of its table's load:
    /// AERATO·NS·cos σ (a line carries P/(NS cos σ), read off the table at that over AERATO).
    #[inline]
    fn line_load_scale(&self, cos_sigma: f64) -> f64 {
        self.stiffness_ratio * self.line_count * cos_sigma
    }

    /// Axial elongation per unit strain of the lines' table: LS / cos σ.
    #[inline]
    fn line_strain_length(&self, cos_sigma: f64) -> f64 {
        self.line_length / cos_sigma
    }

    /// Axial elongation of the lines at total load `p` with cone half-angle cosine `cos_sigma`.
    #[inline]
    fn line_elongation(&self, p: f64, cos_sigma: f64) -> f64 {
        self.line_strain_length(cos_sigma) * self.lines.strain_at(p / self.line_load_scale(cos_sigma))
    }

    #[inline]
    fn tether_elongation(&self, p: f64) -> f64 {
        self.tether_length * self.tether.strain_at(p / self.tether_count)
    }

    /// δ(P): the elongation at a total load.
    #[inline]
    pub fn elongation(&self, p: f64, cos_sigma: f64) -> f64 {
        self.line_elongation(p, cos_sigma) + self.tether_elongation(p)
    }

    /// The linear law of the curve on line segment `line` and tether segment `tether`
    /// (each a table interval, the last one extended): δ = offset + compliance·P, valid
    /// for loads in [lower, upper]. Exact, and free of any search: the taut tether's mode
    /// names its segments (model.md 12), so the derivative reads the law directly.
    #[inline]
    pub fn segment_law(&self, line: usize, tether: usize, cos_sigma: f64) -> SegmentLaw {
        let (offset, compliance) = self.segment_line(line, tether, cos_sigma);
        let (ls, tc) = (self.line_load_scale(cos_sigma), self.tether_count);
        let ((lo_l, hi_l, _, _), (lo_t, hi_t, _, _)) = (self.lines.segment(line), self.tether.segment(tether));
        let (line_lo, line_hi, tether_lo, tether_hi) = (lo_l * ls, hi_l * ls, lo_t * tc, hi_t * tc);
        SegmentLaw {
            offset,
            compliance,
            lower: line_lo.max(tether_lo),
            upper: line_hi.min(tether_hi),
            upper_is_line: line_hi <= tether_hi,
            upper_is_tether: tether_hi <= line_hi,
            lower_is_line: line_lo >= tether_lo,
            lower_is_tether: tether_lo >= line_lo,
        }
    }

    /// δ = offset + compliance·P on a segment pair: line strain e_l + s_l (P/ls − lo_l),
    /// tether strain e_t + s_t (P/NT − lo_t).
    #[inline(always)]
    fn segment_line(&self, line: usize, tether: usize, cos_sigma: f64) -> (f64, f64) {
        let (ls, ll) = (self.line_load_scale(cos_sigma), self.line_strain_length(cos_sigma));
        let (lo_l, _, e_l, s_l) = self.lines.segment(line);
        let (lo_t, _, e_t, s_t) = self.tether.segment(tether);
        let offset = ll * (e_l - s_l * lo_l) + self.tether_length * (e_t - s_t * lo_t);
        let compliance = ll * s_l / ls + self.tether_length * s_t / self.tether_count;
        (offset, compliance)
    }

    /// F_s(δ) and KS on line segment `line` and tether segment `tether`: the law of
    /// [`Self::segment_law`] without its bounds (what the derivative needs).
    #[inline]
    pub fn segment_spring(&self, line: usize, tether: usize, cos_sigma: f64, delta: f64) -> SpringState {
        let (offset, compliance) = self.segment_line(line, tether, cos_sigma);
        SegmentLaw { offset, compliance, ..Default::default() }.spring(delta)
    }

    /// The segments holding elongation `delta` (> 0): where a tether that becomes taut
    /// starts (at line stretch, δ = 0+, the first of both).
    pub fn segments_at(&self, delta: f64, cos_sigma: f64) -> (usize, usize) {
        let (mut i, mut j) = (0, 0);
        let ls = self.line_load_scale(cos_sigma);
        self.walk_segments(cos_sigma, |_, _, p1, d1, last| {
            if d1 >= delta || last {
                return true;
            }
            // Move past whichever table's point ends this segment.
            if self.lines.loads().get(i + 1).is_some_and(|x| x * ls <= p1) {
                i += 1;
            }
            if self.tether.loads().get(j + 1).is_some_and(|x| x * self.tether_count <= p1) {
                j += 1;
            }
            false
        });
        (i.min(self.lines.loads().len() - 2), j.min(self.tether.loads().len() - 2))
    }

    /// Walk the segments of the curve, (P, δ) at both ends, until `visit` returns true.
    /// Past both tables the last segments continue: the walk then ends on that segment.
    #[inline]
    fn walk_segments(&self, cos_sigma: f64, mut visit: impl FnMut(f64, f64, f64, f64, bool) -> bool) {
        let line_scale = self.line_load_scale(cos_sigma);
        let (lp, tp) = (self.lines.loads(), self.tether.loads());
        let (mut i, mut j) = (1, 1);
        let (mut p0, mut d0) = (0.0_f64, 0.0_f64);
        loop {
            let pl = lp.get(i).map_or(f64::INFINITY, |x| x * line_scale);
            let pt = tp.get(j).map_or(f64::INFINITY, |x| x * self.tether_count);
            let last = !pl.is_finite() && !pt.is_finite();
            let p1 = if last { 2.0 * p0.max(1.0) } else { pl.min(pt) };
            let d1 = self.elongation(p1, cos_sigma);
            if visit(p0, d0, p1, d1, last) || last {
                return;
            }
            if pl <= pt {
                i += 1;
            }
            if pt <= pl {
                j += 1;
            }
            p0 = p1;
            d0 = d1;
        }
    }

    /// Invert δ(P) exactly: the segment holding δ, then linear within it.
    #[inline]
    pub fn at_elongation(&self, delta: f64, cos_sigma: f64) -> SpringState {
        if delta <= 0.0 {
            // Slack; the stiffness reported is the first segment's, what line stretch meets.
            let d1 = self.first_breakpoint(cos_sigma);
            return SpringState { force: 0.0, stiffness: d1 / self.elongation(d1, cos_sigma) };
        }
        let mut out = SpringState::default();
        self.walk_segments(cos_sigma, |p0, d0, p1, d1, last| {
            if d1 >= delta || last {
                let k = (p1 - p0) / (d1 - d0);
                out = SpringState { force: p0 + k * (delta - d0), stiffness: k };
                return true;
            }
            false
        });
        out
    }

    /// Strain energy ∫₀^δ F_s dδ, exact for the piecewise-linear curve, J.
    pub fn energy(&self, delta: f64, cos_sigma: f64) -> f64 {
        if delta <= 0.0 {
            return 0.0;
        }
        let mut e = 0.0;
        self.walk_segments(cos_sigma, |p0, d0, p1, d1, last| {
            if d1 >= delta || last {
                let f = p0 + (p1 - p0) / (d1 - d0) * (delta - d0);
                e += 0.5 * (p0 + f) * (delta - d0);
                return true;
            }
            e += 0.5 * (p0 + p1) * (d1 - d0);
            false
        });
        e
    }

    fn first_breakpoint(&self, cos_sigma: f64) -> f64 {
        (self.lines.loads()[1] * self.line_load_scale(cos_sigma)).min(self.tether.loads()[1] * self.tether_count)
    }

    /// The stiffest the series spring can be, over every segment (for the automatic step):
    /// the stiffest line segment in series with the stiffest tether segment, lines straight.
    /// A line segment's compliance dεL/dP_line is the table's divided by AERATO.
    pub fn max_stiffness(&self) -> f64 {
        let line = self.line_length * self.lines.min_compliance() / (self.stiffness_ratio * self.line_count);
        let tether = self.tether_length * self.tether.min_compliance() / self.tether_count;
        1.0 / (line + tether)
    }

    /// The softest segment's stiffness (for reporting).
    pub fn min_stiffness(&self) -> f64 {
        let line = self.line_length * self.lines.max_compliance() / (self.stiffness_ratio * self.line_count);
        let tether = self.tether_length * self.tether.max_compliance() / self.tether_count;
        1.0 / (line + tether)
    }
}

/// [CS] = 2·CCRIT·√(KS·m_r), N·s/m.
#[inline]
pub fn damping_coefficient(stiffness: f64, damping_ratio: f64, reduced_mass: f64) -> f64 {
    2.0 * damping_ratio * (stiffness * reduced_mass).sqrt()
}

/// Tension of a taut tether, a spring and a dashpot in parallel: T = F_s(δ) + CS·L̇T.
///
/// The tether never pushes, and that is the slack mode's business: the run holds the
/// tether taut from line stretch until this tension reaches zero (an event), and slack
/// (T = 0) until it is stretched again (model.md 12). No threshold is tested here.
#[inline]
pub fn taut_tension(spring: SpringState, damping: f64, length_rate: f64) -> f64 {
    spring.force + damping * length_rate
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spring(lines: (&[f64], &[f64]), tether: (&[f64], &[f64])) -> SeriesSpring {
        SeriesSpring {
            lines: StrainTable::new(lines.0.to_vec(), lines.1.to_vec()),
            line_count: 12.0,
            line_length: 30.0,
            stiffness_ratio: 1.0,
            tether: StrainTable::new(tether.0.to_vec(), tether.1.to_vec()),
            tether_count: 1.0,
            tether_length: 50.0,
        }
    }

    #[test]
    fn linear_springs_add_in_series() {
        // Lines: 12 of EA = 1e5 N, tether EA = 1e6 N.
        let s = spring((&[0.0, 1e5], &[0.0, 1.0]), (&[0.0, 1e6], &[0.0, 1.0]));
        let cos_sigma = 0.95_f64;
        // Axial compliance of the lines LS/(NS·EA·cos²σ), in series with the tether's.
        let c = 30.0 / (12.0 * 1e5 * cos_sigma * cos_sigma) + 50.0 / 1e6;
        for delta in [1e-4, 0.01, 0.5, 3.0] {
            let st = s.at_elongation(delta, cos_sigma);
            // Exact piecewise-linear inversion: only rounding error, 1e-12 relative.
            assert!((st.force - delta / c).abs() <= 1e-12 * st.force, "{delta}: {st:?}");
            assert!((st.stiffness * c - 1.0).abs() < 1e-12);
        }
    }

    #[test]
    fn inversion_is_exact_on_nonlinear_tables() {
        let s =
            spring((&[0.0, 1000.0, 4000.0, 9000.0], &[0.0, 0.05, 0.12, 0.2]), (&[0.0, 2e4, 6e4], &[0.0, 0.03, 0.07]));
        let cos_sigma = 0.9;
        for k in 1..200 {
            let p = k as f64 * 800.0; // spans every segment of both tables and beyond
            let delta = s.elongation(p, cos_sigma);
            let st = s.at_elongation(delta, cos_sigma);
            // The inverse of the forward curve: rounding only, 1e-10 relative.
            assert!((st.force - p).abs() <= 1e-10 * p, "p = {p}: got {}", st.force);
            assert!(st.stiffness > 0.0);
        }
    }

    #[test]
    fn energy_is_the_integral_of_force() {
        let s = spring((&[0.0, 1000.0, 4000.0], &[0.0, 0.08, 0.14]), (&[0.0, 2e4, 6e4], &[0.0, 0.03, 0.05]));
        // Midpoint rule with 2e5 panels: error ~ 1e-10 of the energy on this smooth-by-parts curve.
        let delta = 9.0;
        let n = 200_000;
        let h = delta / n as f64;
        let numeric: f64 = (0..n).map(|i| s.at_elongation((i as f64 + 0.5) * h, 0.9).force * h).sum();
        let e = s.energy(delta, 0.9);
        assert!((e - numeric).abs() < 1e-7 * e, "{e} vs {numeric}");
    }

    #[test]
    fn stiffness_bounds_hold_the_curve() {
        let s = spring((&[0.0, 1000.0, 4000.0], &[0.0, 0.08, 0.14]), (&[0.0, 2e4, 6e4], &[0.0, 0.03, 0.05]));
        let (kmin, kmax) = (s.min_stiffness(), s.max_stiffness());
        for k in 1..100 {
            let st = s.at_elongation(k as f64 * 0.05, 1.0);
            assert!(st.stiffness <= kmax * (1.0 + 1e-12) && st.stiffness >= kmin * (1.0 - 1e-12));
        }
    }

    #[test]
    fn segment_laws_match_the_inversion() {
        let s =
            spring((&[0.0, 1000.0, 4000.0, 9000.0], &[0.0, 0.05, 0.12, 0.2]), (&[0.0, 2e4, 6e4], &[0.0, 0.03, 0.07]));
        let cos_sigma = 0.93;
        for k in 1..300 {
            let delta = k as f64 * 0.05; // every segment of the union and beyond both tables
            let (i, j) = s.segments_at(delta, cos_sigma);
            let law = s.segment_law(i, j, cos_sigma);
            let (a, b) = (law.spring(delta), s.at_elongation(delta, cos_sigma));
            // The same line through the same two points: rounding only, 1e-10 relative.
            assert!((a.force - b.force).abs() <= 1e-10 * b.force, "{delta}: {a:?} vs {b:?}");
            assert!((a.stiffness - b.stiffness).abs() <= 1e-10 * b.stiffness);
            assert!(law.lower <= a.force * (1.0 + 1e-12) && a.force <= law.upper * (1.0 + 1e-12), "{law:?}");
        }
        // Segment (0, 0) at line stretch; the dashpot adds to the spring with no clamp.
        assert_eq!(s.segments_at(1e-9, cos_sigma), (0, 0));
        let st = SpringState { force: 100.0, stiffness: 1e4 };
        assert_eq!(taut_tension(st, 20.0, -2.0), 60.0);
        assert_eq!(damping_coefficient(1e4, 0.1, 25.0), 100.0);
    }
}
