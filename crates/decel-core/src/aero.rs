//! Aerodynamics of the two bodies (model.md sections 6 and 7.4).

use crate::frames::Vec3;
use crate::math;
use crate::table::{Grid, Loc, Table2, Table3};

/// Tables that left their grid during a lookup, as bit flags (for the run's warnings).
pub mod clamp {
    pub const FOREBODY_MACH: u32 = 1 << 0;
    pub const FOREBODY_ALPHA: u32 = 1 << 1;
    pub const FOREBODY_ROLL: u32 = 1 << 2;
    pub const FOREBODY_DAMPING: u32 = 1 << 3;
    pub const DECELERATOR_MACH: u32 = 1 << 4;
    pub const DECELERATOR_ALPHA: u32 = 1 << 5;

    /// What each flag means, for warnings.
    pub const NAMES: [(u32, &str); 6] = [
        (FOREBODY_MACH, "forebody.aero.mach"),
        (FOREBODY_ALPHA, "forebody.aero.alpha_force/alpha_moment"),
        (FOREBODY_ROLL, "forebody.aero.roll"),
        (FOREBODY_DAMPING, "forebody.aero.damping grids"),
        (DECELERATOR_MACH, "decelerator.aero.mach"),
        (DECELERATOR_ALPHA, "decelerator.aero.alpha"),
    ];
}

/// Damping derivatives: constants, or tables over (Mach, roll, α) [OPDA].
#[derive(Clone, Debug)]
pub enum Damping {
    /// [CLLP, CLMQ, CLNR]
    Constant([f64; 3]),
    /// [CCLLP, CCLMQ, CCLNR] over [AAMD, PPHIDE, AALPDE], angles in radians.
    Tables { mach: Grid, roll: Grid, alpha: Grid, mirror: bool, tables: Box<[Table3; 3]> },
}

/// The forebody's six coefficient tables over (Mach, roll, α), angles in radians.
#[derive(Clone, Debug)]
pub struct ForebodyAero {
    pub mach: Grid,
    pub roll: Grid,
    pub alpha_force: Grid,
    pub alpha_moment: Grid,
    /// The roll grid spans 0…π only (two points or more): the body is mirror symmetric about
    /// Xb–Zb, and CY, Cl, Cn change sign for negative roll. A one-point grid is no mirror.
    pub mirror: bool,
    pub ca: Table3,
    pub cn: Table3,
    pub cm: Table3,
    /// CY, Cl, Cn; None for an axisymmetric body [OPSYM].
    pub lateral: Option<Box<[Table3; 3]>>,
    pub damping: Damping,
    /// What a lookup can skip, from [`ForebodyAero::prepared`] (the default skips nothing).
    pub shortcuts: Shortcuts,
}

/// Work a lookup of the forebody's coefficients can leave out, found once from its tables.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Shortcuts {
    /// The moment's α grid is the force's: one search serves both.
    pub shared_alpha: bool,
    /// No value depends on the roll angle (no lateral tables; roll dropped from every
    /// table as degenerate) and no roll angle leaves its grid: the lookup needs no roll.
    pub roll_free: bool,
    /// CA, CN and Cm share one α search and one two-dimensional layout: one set of
    /// corners serves the three ([`Table3::corners`]).
    pub static_corners: bool,
    /// The damping tables Cmq and Cnr share one two-dimensional layout.
    pub damping_corners: bool,
}

/// The values of tables of one layout at one lookup, the index work done once when
/// `shared` (the layouts known equal) and the kernel allows it, else table by table.
#[inline(always)]
fn eval_all<const K: usize>(tables: [&Table3; K], shared: bool, l0: Loc, l1: Loc, l2: Loc) -> [f64; K] {
    // Loops, not `array::map`, which is not inlined away.
    let mut out = [0.0; K];
    match tables[0].corners(l0, l1, l2) {
        Some(c) if shared => {
            for (v, t) in out.iter_mut().zip(tables) {
                *v = t.eval_corners(&c);
            }
        }
        _ => {
            for (v, t) in out.iter_mut().zip(tables) {
                *v = t.eval_loc(l0, l1, l2);
            }
        }
    }
    out
}

/// Whether tables have one two-dimensional layout.
fn one_layout(tables: &[&Table3]) -> bool {
    tables[0].layout().is_some() && tables.iter().all(|t| t.layout() == tables[0].layout())
}

/// Whether every roll angle −π…π (0…π for a mirror) lies on a roll grid.
fn roll_inside(grid: &Grid, mirror: bool) -> bool {
    let p = grid.points();
    let low = if mirror { 0.0 } else { -std::f64::consts::PI };
    p.len() == 1 || (p[0] <= low && p[p.len() - 1] >= std::f64::consts::PI)
}

/// Coefficients at one flight condition.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ForebodyCoefficients {
    pub ca: f64,
    pub cn: f64,
    pub cy: f64,
    pub cl: f64,
    pub cm: f64,
    pub cn_yaw: f64,
    pub clp: f64,
    pub cmq: f64,
    pub cnr: f64,
    /// Bit flags of [`clamp`].
    pub clamped: u32,
}

impl ForebodyAero {
    /// The same tables with their [`Shortcuts`] found.
    pub fn prepared(mut self) -> ForebodyAero {
        let free = |t: &Table3| !t.depends_on(1);
        let damping_free = match &self.damping {
            Damping::Constant(_) => true,
            Damping::Tables { roll, mirror, tables, .. } => roll_inside(roll, *mirror) && tables.iter().all(free),
        };
        let shared_alpha = self.alpha_force.points() == self.alpha_moment.points();
        self.shortcuts = Shortcuts {
            shared_alpha,
            static_corners: shared_alpha && one_layout(&[&self.ca, &self.cn, &self.cm]),
            damping_corners: matches!(&self.damping, Damping::Tables { tables, .. } if one_layout(&[&tables[1], &tables[2]])),
            roll_free: self.lateral.is_none()
                && [&self.ca, &self.cn, &self.cm].into_iter().all(free)
                && roll_inside(&self.roll, self.mirror)
                && damping_free,
        };
        self
    }

    /// Look up every coefficient at Mach `mach`, total angle of attack `alpha` and
    /// aerodynamic roll angle `roll` (−π…π), applying the mirror symmetry.
    #[inline(always)]
    pub fn coefficients(&self, mach: f64, alpha: f64, roll: f64) -> ForebodyCoefficients {
        let (roll_lookup, sign) = if self.mirror && roll < 0.0 { (-roll, -1.0) } else { (roll, 1.0) };
        let sc = self.shortcuts;
        // Roll free: no value depends on the roll and it is never clamped (any roll reads
        // as a node, which a NaN roll cannot be, but a NaN velocity has a NaN α too).
        let on_node = Loc { i: 0, frac: 0.0, clamped: false };
        let lm = self.mach.locate(mach);
        let lr = if sc.roll_free { on_node } else { self.roll.locate(roll_lookup) };
        let lf = self.alpha_force.locate(alpha);
        let la = if sc.shared_alpha { lf } else { self.alpha_moment.locate(alpha) };
        let mut c = ForebodyCoefficients::default();
        if sc.static_corners {
            [c.ca, c.cn, c.cm] = eval_all([&self.ca, &self.cn, &self.cm], true, lm, lr, lf);
        } else {
            [c.ca, c.cn] = eval_all([&self.ca, &self.cn], false, lm, lr, lf);
            c.cm = self.cm.eval_loc(lm, lr, la);
        }
        if let Some(t) = &self.lateral {
            c.cy = sign * t[0].eval_loc(lm, lr, lf);
            c.cl = sign * t[1].eval_loc(lm, lr, la);
            c.cn_yaw = sign * t[2].eval_loc(lm, lr, la);
        }
        c.clamped = flag(lm, clamp::FOREBODY_MACH)
            | flag(lr, clamp::FOREBODY_ROLL)
            | flag(lf, clamp::FOREBODY_ALPHA)
            | flag(la, clamp::FOREBODY_ALPHA);
        match &self.damping {
            Damping::Constant([p, q, r]) => (c.clp, c.cmq, c.cnr) = (*p, *q, *r),
            Damping::Tables { mach: gm, roll: gr, alpha: ga, mirror, tables } => {
                // Damping is looked up at |φ| with no change of sign (model.md 6).
                let r = if *mirror { roll.abs() } else { roll };
                let r = if sc.roll_free { on_node } else { gr.locate(r) };
                let (m, a) = (gm.locate(mach), ga.locate(alpha));
                c.clp = tables[0].eval_loc(m, r, a);
                [c.cmq, c.cnr] = eval_all([&tables[1], &tables[2]], sc.damping_corners, m, r, a);
                if m.clamped || r.clamped || a.clamped {
                    c.clamped |= clamp::FOREBODY_DAMPING;
                }
            }
        }
        c
    }
}

#[inline]
fn flag(l: Loc, bit: u32) -> u32 {
    if l.clamped {
        bit
    } else {
        0
    }
}

/// Forces and moments on the forebody in body axes, moments about O [FXB, FYB, FZB].
#[derive(Clone, Copy, Debug, Default)]
pub struct ForebodyLoads {
    /// Total angle of attack [ALPE], rad.
    pub alpha: f64,
    /// Aerodynamic roll angle [PHIIE], rad.
    pub roll: f64,
    pub mach: f64,
    /// [DYPR], Pa.
    pub qbar: f64,
    pub coefficients: ForebodyCoefficients,
    pub force: Vec3,
    pub moment: Vec3,
}

/// Angle of attack and aerodynamic roll of an air-relative velocity in body axes.
#[inline]
pub fn incidence(v: &Vec3) -> (f64, f64) {
    (cross_flow(v).0, roll_angle(v))
}

/// The aerodynamic roll angle φ of an air-relative velocity in body axes.
#[inline]
fn roll_angle(v: &Vec3) -> f64 {
    // With no cross flow the roll angle is undefined; take 0 (model.md 6).
    if v.y == 0.0 && v.z == 0.0 {
        0.0
    } else {
        math::atan2(-v.y, -v.z)
    }
}

/// Angle of attack and (sin φ, cos φ) of the aerodynamic roll angle φ of an air-relative
/// velocity in body axes, the sine and cosine read off the cross flow (no trigonometric
/// call, one division; they agree with those of [`incidence`]'s angle to an ulp or two). No
/// cross flow: φ = 0.
#[inline(always)]
pub fn cross_flow(v: &Vec3) -> (f64, f64, f64) {
    let cross = (v.y * v.y + v.z * v.z).sqrt();
    let alpha = math::atan2(cross, v.x);
    if cross == 0.0 {
        (alpha, 0.0, 1.0)
    } else {
        let inv = 1.0 / cross;
        (alpha, -v.y * inv, -v.z * inv)
    }
}

/// Forebody loads at air-relative body velocity `v`, body rates `omega`, density `rho`
/// and speed of sound `a`, for reference area `s` and length `d`.
#[inline]
pub fn forebody_loads(aero: &ForebodyAero, v: &Vec3, omega: &Vec3, rho: f64, a: f64, s: f64, d: f64) -> ForebodyLoads {
    forebody_loads_with(aero, v, omega, rho, a, s, d, true)
}

/// [`forebody_loads`]; without `want_roll` the roll angle [`ForebodyLoads::roll`] is left
/// 0 when the lookup has no use for it ([`Shortcuts::roll_free`]: the derivative's case).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub fn forebody_loads_with(
    aero: &ForebodyAero,
    v: &Vec3,
    omega: &Vec3,
    rho: f64,
    a: f64,
    s: f64,
    d: f64,
    want_roll: bool,
) -> ForebodyLoads {
    let speed = v.norm();
    if speed == 0.0 {
        return ForebodyLoads::default();
    }
    let (alpha, sr, cr) = cross_flow(v);
    let roll = if want_roll || !aero.shortcuts.roll_free { roll_angle(v) } else { 0.0 };
    let mach = speed / a;
    let qbar = 0.5 * rho * speed * speed;
    let c = aero.coefficients(mach, alpha, roll);
    let qs = qbar * s;
    let force = qs * Vec3::new(-c.ca, c.cn * sr + c.cy * cr, c.cn * cr - c.cy * sr);
    // Cl about Xb, Cm about the pitch axis l = (0, −cos φ, sin φ), Cn about n = (0, sin φ, cos φ).
    let static_moment = Vec3::new(c.cl, -c.cm * cr + c.cn_yaw * sr, c.cm * sr + c.cn_yaw * cr);
    let damping = (d / (2.0 * speed)) * Vec3::new(c.clp * omega.x, c.cmq * omega.y, c.cnr * omega.z);
    let moment = qs * d * (static_moment + damping);
    ForebodyLoads { alpha, roll, mach, qbar, coefficients: c, force, moment }
}

/// Decelerator tables over (Mach, α) normalised by the drag area [CCAP, CCNP, CCMP].
#[derive(Clone, Debug)]
pub struct DeceleratorAero {
    pub mach: Grid,
    pub alpha: Grid,
    pub ca: Table2,
    pub cn: Table2,
    pub cm: Table2,
}

/// Loads on the decelerator in its axes, moment about Op.
#[derive(Clone, Copy, Debug, Default)]
pub struct DeceleratorLoads {
    /// [ALPPE], rad.
    pub alpha: f64,
    /// [AMP]
    pub mach: f64,
    /// [DYPRP], Pa.
    pub qbar: f64,
    pub ca: f64,
    pub cn: f64,
    pub cm: f64,
    pub clamped: u32,
    pub force: Vec3,
    pub moment: Vec3,
}

/// Decelerator loads at air-relative velocity `v` in P, drag area `sp`, reference length `dp`.
#[inline(always)]
pub fn decelerator_loads(aero: &DeceleratorAero, v: &Vec3, rho: f64, a: f64, sp: f64, dp: f64) -> DeceleratorLoads {
    let speed = v.norm();
    if speed == 0.0 {
        return DeceleratorLoads::default();
    }
    let (alpha, sr, cr) = cross_flow(v);
    let mach = speed / a;
    let qbar = 0.5 * rho * speed * speed;
    let (lm, la) = (aero.mach.locate(mach), aero.alpha.locate(alpha));
    // The three tables are on one pair of grids: one set of corners.
    let c = aero.ca.corners(lm, la);
    let (ca, cn, cm) = (aero.ca.eval_corners(&c), aero.cn.eval_corners(&c), aero.cm.eval_corners(&c));
    let qs = qbar * sp;
    let force = qs * Vec3::new(-ca, cn * sr, cn * cr);
    // No roll moment: the swivel passes none.
    let moment = qs * dp * cm * Vec3::new(0.0, -cr, sr);
    let clamped = flag(lm, clamp::DECELERATOR_MACH) | flag(la, clamp::DECELERATOR_ALPHA);
    DeceleratorLoads { alpha, mach, qbar, ca, cn, cm, clamped, force, moment }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn flat(v: f64) -> Table3 {
        Table3::from_nested(
            Grid::new(vec![0.0]).unwrap(),
            Grid::new(vec![0.0]).unwrap(),
            Grid::new(vec![0.0]).unwrap(),
            vec![vec![vec![v]]],
        )
        .unwrap()
    }

    fn constant_aero(ca: f64, cn: f64, cy: f64, cl: f64, cm: f64, cnn: f64) -> ForebodyAero {
        let g = || Grid::new(vec![0.0]).unwrap();
        ForebodyAero {
            mach: g(),
            roll: g(),
            alpha_force: g(),
            alpha_moment: g(),
            mirror: false,
            ca: flat(ca),
            cn: flat(cn),
            cm: flat(cm),
            lateral: Some(Box::new([flat(cy), flat(cl), flat(cnn)])),
            damping: Damping::Constant([0.0; 3]),
            shortcuts: Shortcuts::default(),
        }
        .prepared()
    }

    #[test]
    fn incidence_angles() {
        // Wind from below (w < 0 means the body moves down relative to the air? no: v is the
        // air-relative velocity of the body; w > 0 is upward body motion, flow from above).
        let (a, r) = incidence(&Vec3::new(1.0, 0.0, -1.0));
        assert!((a - std::f64::consts::FRAC_PI_4).abs() < 1e-15);
        // n = (0, sin φ, cos φ) with φ = atan2(0, 1) = 0: n = +Zb, opposite the cross flow (−w).
        assert_eq!(r, 0.0);
        let (_, r) = incidence(&Vec3::new(1.0, -1.0, 0.0));
        assert!((r - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
        assert_eq!(incidence(&Vec3::new(-3.0, 0.0, 0.0)), (std::f64::consts::PI, 0.0));
    }

    #[test]
    fn normal_force_opposes_cross_flow() {
        // A body moving with a downward cross flow component sees air from below; a positive
        // CN pushes it along n, which points against its cross velocity (like lift).
        let aero = constant_aero(0.5, 2.0, 0.0, 0.0, 0.0, 0.0);
        let l = forebody_loads(&aero, &Vec3::new(10.0, 0.0, -10.0), &Vec3::zeros(), 1.0, 340.0, 1.0, 1.0);
        assert!(l.force.z > 0.0 && l.force.x < 0.0 && l.force.y.abs() < 1e-12);
        let q = 0.5 * 200.0;
        assert!((l.force.z - q * 2.0).abs() < 1e-9 && (l.force.x + q * 0.5).abs() < 1e-9);
    }

    #[test]
    fn positive_cm_raises_alpha() {
        // Cross flow along −Zb, n = +Zb; pitch axis l = x × n = −Yb; a positive moment about
        // l turns the nose toward n, i.e. increases α.
        let aero = constant_aero(0.0, 0.0, 0.0, 0.0, 1.0, 0.0);
        let l = forebody_loads(&aero, &Vec3::new(10.0, 0.0, -1.0), &Vec3::zeros(), 1.0, 340.0, 1.0, 1.0);
        assert!(l.moment.y < 0.0 && l.moment.z.abs() < 1e-12);
        // Rotation about −Yb turns +Xb toward +Zb: nose toward n.
        let turn = Vec3::new(0.0, -1.0, 0.0).cross(&Vec3::x());
        assert!(turn.z > 0.0);
    }

    #[test]
    fn mirror_symmetry_flips_lateral_signs() {
        let mut aero = constant_aero(0.1, 0.2, 0.3, 0.4, 0.5, 0.6);
        aero.mirror = true;
        let c_pos = aero.coefficients(0.5, 0.3, 0.7);
        let c_neg = aero.coefficients(0.5, 0.3, -0.7);
        assert_eq!((c_pos.cy, c_pos.cl, c_pos.cn_yaw), (-c_neg.cy, -c_neg.cl, -c_neg.cn_yaw));
        assert_eq!((c_pos.ca, c_pos.cn, c_pos.cm), (c_neg.ca, c_neg.cn, c_neg.cm));
    }

    /// A table over `g` whose values depend on the dimensions marked in `on` only.
    fn table_on(g: [&Grid; 3], on: [bool; 3], seed: f64) -> Table3 {
        let v = |d: usize, i: usize| if on[d] { (seed * (d + 1) as f64 + i as f64).sin() } else { 0.0 };
        let nested = (0..g[0].len())
            .map(|i| {
                (0..g[1].len())
                    .map(|j| (0..g[2].len()).map(|k| v(0, i) + v(1, j) * v(2, k) + v(2, k)).collect())
                    .collect()
            })
            .collect();
        Table3::from_nested(g[0].clone(), g[1].clone(), g[2].clone(), nested).unwrap()
    }

    /// The sample's kind of tables: an axisymmetric body, two equal roll points, one α grid
    /// for forces and moments, damping tables over their own grids (Clp constant).
    fn sample_like(roll_on: bool) -> ForebodyAero {
        let grid = |p: &[f64]| Grid::new(p.to_vec()).unwrap();
        let (mach, roll, alpha) =
            (grid(&[0.0, 0.4, 0.8, 1.2, 2.0]), grid(&[0.0, PI]), grid(&[0.0, 0.2, 0.8, 1.6, 2.4, PI]));
        let (dm, da) = (grid(&[0.0, 0.6, 1.0, 2.0]), grid(&[0.0, 0.5, 1.0, 1.5, 2.0, 2.6, 3.0, PI]));
        let g = [&mach, &roll, &alpha];
        let on = [true, roll_on, true];
        let dg = [&dm, &roll, &da];
        let damping = Box::new([table_on(dg, [false; 3], 0.0), table_on(dg, on, 0.7), table_on(dg, on, 1.3)]);
        ForebodyAero {
            ca: table_on(g, on, 0.3),
            cn: table_on(g, on, 0.5),
            cm: table_on(g, on, 0.9),
            lateral: None,
            damping: Damping::Tables {
                mach: dm.clone(),
                roll: roll.clone(),
                alpha: da.clone(),
                mirror: true,
                tables: damping,
            },
            mirror: true,
            alpha_force: alpha.clone(),
            alpha_moment: alpha,
            mach,
            roll,
            shortcuts: Shortcuts::default(),
        }
        .prepared()
    }

    #[test]
    fn shortcuts_give_the_full_lookup_bit_for_bit() {
        let aero = sample_like(false);
        let all = Shortcuts { shared_alpha: true, roll_free: true, static_corners: true, damping_corners: true };
        assert_eq!(aero.shortcuts, all, "the sample's kind of tables takes every shortcut");
        let mut full = aero.clone();
        full.shortcuts = Shortcuts::default();
        // Mach and α inside, on the nodes and beyond both ends (clamped); roll all round.
        let machs = (0..=24).map(|i| -0.1 + 0.1 * i as f64);
        for (i, m) in machs.enumerate() {
            for j in 0..=40 {
                let alpha = -0.05 + (PI + 0.1) * j as f64 / 40.0;
                let roll = -PI + 2.0 * PI * ((i * 41 + j) % 17) as f64 / 16.0;
                assert_eq!(aero.coefficients(m, alpha, roll), full.coefficients(m, alpha, roll), "{m} {alpha} {roll}");
            }
        }
        let nan = aero.coefficients(0.5, f64::NAN, 0.0);
        assert!(nan.ca.is_nan() && nan.cm.is_nan() && nan.cmq.is_nan());
        // Where the roll matters no roll shortcut is taken (the α and corner ones still are).
        let rolled = sample_like(true);
        assert!(!rolled.shortcuts.roll_free && rolled.shortcuts.shared_alpha);
        let mut lateral = aero.clone();
        lateral.lateral = Some(Box::new([aero.ca.clone(), aero.cn.clone(), aero.cm.clone()]));
        assert!(!lateral.prepared().shortcuts.roll_free);
    }

    #[test]
    fn no_speed_no_load() {
        let aero = constant_aero(1.0, 1.0, 1.0, 1.0, 1.0, 1.0);
        let l = forebody_loads(&aero, &Vec3::zeros(), &Vec3::new(1.0, 1.0, 1.0), 1.0, 340.0, 1.0, 1.0);
        assert_eq!(l.force, Vec3::zeros());
        assert_eq!(l.moment, Vec3::zeros());
    }
}
