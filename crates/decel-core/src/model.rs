//! The compiled model: immutable, SI, derived constants precomputed.
//!
//! [`Model::compile`] turns a validated [`Case`] into what the derivative reads. Nothing here
//! changes during a run. The model holds a list of decelerators, each on its own lines and
//! tether at its own attachment point, with the triggers that deploy and release it, and
//! the forebody's jettisons (model.md 13).

use crate::aero::{Damping, DeceleratorAero, ForebodyAero};
use crate::atmosphere::G0;
use crate::case::{self, Case, DampingCoefficient, IntegratorKind, Units};
use crate::error::Issues;
use crate::frames::{dcm_decelerator, dcm_from_euler, Mat3, Vec3};
use crate::inflation::{AreaState, Inflation, Reefing, Stage};
use crate::math;
use crate::simulate::triggers::{self, Trigger};
use crate::table::{Grid, Table2, Table3};
use crate::tether::{SeriesSpring, StrainTable};
use crate::units::{Dimension as D, DEG};

/// Run control in SI.
#[derive(Clone, Debug)]
pub struct RunModel {
    pub t_start: f64,
    pub t_end: f64,
    pub min_altitude: f64,
    pub output_interval: f64,
    pub integrator: IntegratorKind,
    pub dt: Option<f64>,
    pub rtol: f64,
    pub atol: f64,
    pub auto_step: bool,
    /// Lateral states locked (docs/model.md 11).
    pub planar: bool,
    /// Band about trailing for `t_stabilised`, rad.
    pub stabilised_within: f64,
    /// The air and gravity are those of this altitude throughout, m (docs/model.md 14).
    pub frozen_altitude: Option<f64>,
}

/// Wind profile, inertial components, linear in altitude and held beyond the table.
#[derive(Clone, Debug)]
pub struct WindModel {
    pub altitude: Vec<f64>,
    pub velocity: Vec<Vec3>,
}

impl WindModel {
    /// Wind velocity at altitude `z`, and its derivative with altitude.
    #[inline]
    pub fn at(&self, z: f64) -> (Vec3, Vec3) {
        let h = &self.altitude;
        let n = h.len();
        if n == 1 || z <= h[0] {
            return (self.velocity[0], Vec3::zeros());
        }
        if z >= h[n - 1] {
            return (self.velocity[n - 1], Vec3::zeros());
        }
        let i = h.partition_point(|&x| x <= z) - 1;
        let slope = (self.velocity[i + 1] - self.velocity[i]) / (h[i + 1] - h[i]);
        (self.velocity[i] + slope * (z - h[i]), slope)
    }
}

/// Mass, inertia about the c.g. and c.g. of the forebody: what a jettison changes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MassProperties {
    /// kg
    pub mass: f64,
    /// About the c.g., body axes, kg·m².
    pub inertia: Mat3,
    pub inertia_inv: Mat3,
    /// From O, body axes, m.
    pub cg_offset: Vec3,
}

/// |d|²·1 − d·dᵀ: the parallel-axis term of a unit mass at d.
fn parallel_axis(d: &Vec3) -> Mat3 {
    Mat3::identity() * d.norm_squared() - d * d.transpose()
}

impl MassProperties {
    fn new(mass: f64, inertia: Mat3, cg_offset: Vec3) -> MassProperties {
        // A singular inertia gives a non-finite inverse; the case validation rules it out.
        let inertia_inv = inertia.try_inverse().unwrap_or_else(|| Mat3::repeat(f64::NAN));
        MassProperties { mass, inertia, inertia_inv, cg_offset }
    }

    /// With a point mass `m` at `at` (a stowed decelerator riding at its attachment).
    pub fn with_point(&self, m: f64, at: &Vec3) -> MassProperties {
        let total = self.mass + m;
        let cg = (self.cg_offset * self.mass + at * m) / total;
        let inertia = self.inertia + parallel_axis(&(self.cg_offset - cg)) * self.mass + parallel_axis(&(at - cg)) * m;
        MassProperties::new(total, inertia, cg)
    }

    /// Without a part: the part's own mass properties, from these (given or derived).
    pub fn part(&self, p: &PartModel) -> MassProperties {
        match p.after {
            PartAfter::Derived { cg, inertia } => MassProperties::new(p.mass, inertia, cg),
            PartAfter::Given { cg, inertia } => {
                let rest = self.mass - p.mass;
                let part_cg = (self.cg_offset * self.mass - cg * rest) / p.mass;
                let own = self.inertia
                    - inertia
                    - parallel_axis(&(cg - self.cg_offset)) * rest
                    - parallel_axis(&(part_cg - self.cg_offset)) * p.mass;
                MassProperties::new(p.mass, own, part_cg)
            }
        }
    }

    /// What remains without a part: J' = J − J_part − m_part·S(c_part − c) − m'·S(c' − c).
    pub fn without(&self, p: &PartModel) -> MassProperties {
        let rest = self.mass - p.mass;
        match p.after {
            PartAfter::Given { cg, inertia } => MassProperties::new(rest, inertia, cg),
            PartAfter::Derived { cg: part_cg, inertia: own } => {
                let cg = (self.cg_offset * self.mass - part_cg * p.mass) / rest;
                let inertia = self.inertia
                    - own
                    - parallel_axis(&(part_cg - self.cg_offset)) * p.mass
                    - parallel_axis(&(cg - self.cg_offset)) * rest;
                MassProperties::new(rest, inertia, cg)
            }
        }
    }
}

/// How a jettison leaves the forebody.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PartAfter {
    /// The part's c.g. from O and its own inertia (body axes) given: the rest derived.
    Derived { cg: Vec3, inertia: Mat3 },
    /// The forebody's new c.g. and inertia given.
    Given { cg: Vec3, inertia: Mat3 },
}

/// A part dropped from the forebody.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PartModel {
    /// kg
    pub mass: f64,
    pub after: PartAfter,
}

/// A jettison: its part and trigger.
#[derive(Clone, Debug)]
pub struct JettisonModel {
    pub name: String,
    pub trigger: Trigger,
    pub part: PartModel,
}

/// The pack model of a deployment, SI.
#[derive(Clone, Copy, Debug)]
pub struct DeploymentModel {
    /// m/s
    pub ejection_speed: f64,
    /// m²
    pub pack_drag_area: f64,
    /// N
    pub restraint_force: f64,
    /// Body axes, unit; None: opposite the forebody's air-relative velocity.
    pub direction: Option<Vec3>,
}

/// Contact between canopies of one cluster.
#[derive(Clone, Copy, Debug)]
pub struct ContactModel {
    /// N/m
    pub stiffness: f64,
    pub damping_ratio: f64,
}

/// The six-degree-of-freedom forebody.
#[derive(Clone, Debug)]
pub struct ForebodyModel {
    /// m = WT/g0, kg.
    pub mass: f64,
    /// J about the centre of mass, body axes, kg·m².
    pub inertia: Mat3,
    pub inertia_inv: Mat3,
    /// [XBAR, YBAR, ZBAR], m.
    pub cg_offset: Vec3,
    /// [S], m².
    pub reference_area: f64,
    /// [D], m.
    pub reference_length: f64,
    /// [A, B, C], m.
    pub tether_point: Vec3,
    pub aero: ForebodyAero,
}

/// Real inertia of the decelerator about Op.
#[derive(Clone, Debug)]
pub enum DeceleratorInertia {
    /// Given by the user: axial, transverse (kg·m²).
    Fixed { xx: f64, yy: f64 },
    /// The canopy as a thin hemispherical shell of the current projected diameter plus
    /// the suspension lines as rods along the cone (docs/model.md, Choice 7.1-b).
    CanopyShell,
}

/// The c.g.-to-confluence distance [AP].
#[derive(Clone, Debug)]
pub enum Confluence {
    Fixed(f64),
    /// √(LS² − (Dp/2)²) + offset.
    Geometric {
        offset: f64,
    },
}

/// One decelerator with its suspension lines and tether.
#[derive(Clone, Debug)]
pub struct DeceleratorModel {
    /// Its name (prefix of its columns and events).
    pub name: String,
    /// Tether point on the forebody [A, B, C], body axes from O, m.
    pub attach: Vec3,
    /// Absent: attached from the start.
    pub deploy: Option<Trigger>,
    pub release: Option<Trigger>,
    pub deployment: Option<DeploymentModel>,
    /// Without a pack model, it trails the attachment point by this speed at line stretch, m/s.
    pub relative_speed: f64,
    pub free_after_release: bool,
    /// Index of its cluster among the model's clusters.
    pub cluster: Option<usize>,
    /// [η] The cluster's drag efficiency (1 alone).
    pub drag_efficiency: f64,
    pub contact: Option<ContactModel>,
    /// Initial conditions when attached from the start.
    pub initial: Option<DeceleratorInitialModel>,
    /// [WTC]/g0, kg.
    pub canopy_mass: f64,
    /// [WTL]/g0, kg.
    pub lines_mass: f64,
    /// [DP], m.
    pub nominal_diameter: f64,
    /// Projected diameter at full open, m.
    pub projected_diameter_full: f64,
    /// S_p,full, m².
    pub full_drag_area: f64,
    pub inertia: DeceleratorInertia,
    pub confluence: Confluence,
    pub aero: DeceleratorAero,
    pub inflation: Inflation,
    pub spring: SeriesSpring,
    /// [CCRIT]
    pub damping_ratio: f64,
    /// Added mass laws [OPAM = 1]; None means no added mass.
    pub added_mass: Option<AddedMassLaws>,
}

/// A sea-level added mass m = B·Dp^A through two points on the log–log plot [BX, AX].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PowerLaw {
    pub coefficient: f64,
    pub exponent: f64,
}

impl PowerLaw {
    /// The law through (d1, m1) and (d2, m2); the case validation rules out d1 = d2 and
    /// non-positive values.
    pub fn through(p1: [f64; 2], p2: [f64; 2]) -> PowerLaw {
        let exponent = (p2[1] / p1[1]).ln() / (p2[0] / p1[0]).ln();
        PowerLaw { coefficient: p1[1] / p1[0].powf(exponent), exponent }
    }

    /// Mass and rate from Dp² and its rate: m = B (Dp²)^(A/2), ṁ = (A/2) m d(Dp²)/dt / Dp².
    #[inline]
    pub fn at(&self, dp2: f64, dp2_rate: f64) -> (f64, f64) {
        self.at_log(dp2, math::ln(dp2), dp2_rate)
    }

    /// [`PowerLaw::at`] given ln Dp² too, as B exp((A/2) ln Dp²): the derivative's two laws
    /// share one logarithm (within a few ulps of powf: |(A/2) ln Dp²| stays below some 30).
    #[inline]
    pub fn at_log(&self, dp2: f64, ln_dp2: f64, dp2_rate: f64) -> (f64, f64) {
        let m = self.coefficient * math::exp(0.5 * self.exponent * ln_dp2);
        (m, 0.5 * self.exponent * m * dp2_rate / dp2)
    }
}

/// Longitudinal and lateral added-mass laws [MPAL, MPAS].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AddedMassLaws {
    pub longitudinal: PowerLaw,
    pub lateral: PowerLaw,
}

impl AddedMassLaws {
    /// Dp² and its rate, the diameter floored at the packed canopy's (as for the inertia),
    /// so the laws stay finite at zero drag area.
    #[inline]
    pub fn diameter_squared(&self, d: &DeceleratorModel, g: &CanopyGeometry) -> (f64, f64) {
        let floor = (PACKED_RADIUS_SHARE * d.projected_diameter_full).powi(2);
        let dp2 = g.projected_diameter * g.projected_diameter;
        if dp2 > floor {
            (dp2, d.projected_diameter_full.powi(2) * g.area.rate / d.full_drag_area)
        } else {
            (floor, 0.0)
        }
    }
}

/// The canopy's geometry and real inertia at one drag area.
#[derive(Clone, Copy, Debug, Default)]
pub struct CanopyGeometry {
    pub area: AreaState,
    /// Projected diameter Dp [DSP], m.
    pub projected_diameter: f64,
    /// cos σ, the suspension-line cone half-angle [CSIGP].
    pub cos_sigma: f64,
    /// [AP], m, and its rate.
    pub confluence_distance: f64,
    pub confluence_rate: f64,
    /// Real axial and transverse inertia about Op, and their rates.
    pub ixx: f64,
    pub iyy: f64,
    pub ixx_rate: f64,
    pub iyy_rate: f64,
}

/// The packed canopy's radius as a share of the full projected radius: a floor that keeps
/// the axial inertia positive at zero drag area (docs/model.md, Choice 7.1-b).
const PACKED_RADIUS_SHARE: f64 = 0.05;

impl DeceleratorModel {
    /// Real mass m_p = (WTC + WTL)/g0 [WTP], kg.
    #[inline]
    pub fn mass(&self) -> f64 {
        self.canopy_mass + self.lines_mass
    }

    /// Line length [LS], m.
    #[inline]
    pub fn line_length(&self) -> f64 {
        self.spring.line_length
    }

    /// Geometry at a drag area: Dp² = Dp,full²·S/S_full, so everything below stays finite
    /// as S → 0 even though Dp itself has an infinite rate there.
    #[inline]
    pub fn geometry(&self, area: AreaState) -> CanopyGeometry {
        let ls = self.line_length();
        let dpf2 = self.projected_diameter_full * self.projected_diameter_full;
        let dp2 = dpf2 * (area.area / self.full_drag_area).max(0.0);
        let dp2_rate = dpf2 * area.rate / self.full_drag_area;
        let cos_sigma = (1.0 - dp2 / (4.0 * ls * ls)).max(0.0).sqrt();
        let (ap, ap_rate) = match self.confluence {
            Confluence::Fixed(ap) => (ap, 0.0),
            Confluence::Geometric { offset } => {
                // d(LS cos σ)/dt = −d(Dp²)/dt / (8 LS cos σ)
                (ls * cos_sigma + offset, -dp2_rate / (8.0 * ls * cos_sigma.max(1e-9)))
            }
        };
        let (ixx, iyy, ixx_rate, iyy_rate) = match self.inertia {
            DeceleratorInertia::Fixed { xx, yy } => (xx, yy, 0.0, 0.0),
            DeceleratorInertia::CanopyShell => {
                let r2_floor = (PACKED_RADIUS_SHARE * 0.5 * self.projected_diameter_full).powi(2);
                let (r2, r2_rate) = if dp2 / 4.0 > r2_floor { (dp2 / 4.0, dp2_rate / 4.0) } else { (r2_floor, 0.0) };
                let (mc, ml) = (self.canopy_mass, self.lines_mass);
                // Hemispherical shell about its base-plane centre: (2/3)·m·R² about every axis.
                // Lines from the skirt (x = 0, r = R) to the confluence (x = AP, r = 0).
                let ixx = (2.0 / 3.0) * mc * r2 + ml * r2 / 3.0;
                let iyy = (2.0 / 3.0) * mc * r2 + ml * (ap * ap / 3.0 + r2 / 6.0);
                let ixx_rate = ((2.0 / 3.0) * mc + ml / 3.0) * r2_rate;
                let iyy_rate = ((2.0 / 3.0) * mc + ml / 6.0) * r2_rate + ml * 2.0 * ap * ap_rate / 3.0;
                (ixx, iyy, ixx_rate, iyy_rate)
            }
        };
        CanopyGeometry {
            area,
            projected_diameter: dp2.sqrt(),
            cos_sigma,
            confluence_distance: ap,
            confluence_rate: ap_rate,
            ixx,
            iyy,
            ixx_rate,
            iyy_rate,
        }
    }
}

/// Initial conditions of the forebody in SI, as the state builder needs them.
#[derive(Clone, Debug)]
pub struct InitialConditions {
    pub position: Vec3,
    pub velocity: Vec3,
    /// Inertial → forebody.
    pub attitude: Mat3,
    pub body_rates: Vec3,
}

/// Initial conditions of a decelerator attached from the start, SI.
#[derive(Clone, Debug)]
pub struct DeceleratorInitialModel {
    pub decelerator_velocity: Vec3,
    /// Inertial → decelerator.
    pub decelerator_attitude: Mat3,
    pub decelerator_rates: Vec3,
    /// LTO + DLTO, m.
    pub tether_start_length: f64,
}

/// Everything a run reads and nothing it writes.
#[derive(Clone, Debug)]
pub struct Model {
    pub title: String,
    /// The unit system of the case, for output.
    pub units: Units,
    pub run: RunModel,
    pub wind: Option<WindModel>,
    pub forebody: ForebodyModel,
    pub decelerators: Vec<DeceleratorModel>,
    pub jettisons: Vec<JettisonModel>,
    /// Number of clusters the decelerators' `cluster` indices point into.
    pub clusters: usize,
    pub initial: InitialConditions,
    /// Gravity acts (always, for a case; verification tests switch it off to check
    /// conservation of momentum).
    pub gravity: bool,
}

impl Model {
    /// Compile a case (validating it first).
    pub fn compile(case: &Case) -> Result<Model, Issues> {
        case.validate()?;
        let u = case.units;
        let f = |d: D| d.to_si(u);
        let r = &case.run;
        let run = RunModel {
            t_start: r.t_start,
            t_end: r.t_end,
            min_altitude: r.min_altitude * f(D::Length),
            output_interval: r.output_interval,
            integrator: r.integrator,
            dt: r.dt,
            rtol: r.rtol,
            atol: r.atol,
            auto_step: r.auto_step,
            planar: r.planar,
            stabilised_within: r.stabilised_within * DEG,
            frozen_altitude: case.atmosphere.frozen_altitude.map(|h| h * f(D::Length)),
        };
        let wind = case.wind.as_ref().map(|w| WindModel {
            altitude: w.altitude.iter().map(|z| z * f(D::Length)).collect(),
            velocity: w.velocity.iter().map(|v| Vec3::from(*v) * f(D::Velocity)).collect(),
        });
        let forebody = compile_forebody(&case.forebody, u)?;
        let views = case.decelerator_views();
        let mut cluster_names: Vec<&str> = Vec::new();
        let mut decelerators = Vec::with_capacity(views.len());
        for view in &views {
            let mut d = compile_decelerator(case, view, u)?;
            d.attach = view.decelerator.attach.map_or(forebody.tether_point, |a| Vec3::from(a) * f(D::Length));
            d.cluster = view.decelerator.cluster.as_deref().map(|c| {
                cluster_names.iter().position(|n| *n == c).unwrap_or_else(|| {
                    cluster_names.push(c);
                    cluster_names.len() - 1
                })
            });
            decelerators.push(d);
        }
        let names: Vec<&str> = views.iter().map(|v| v.name).collect();
        let parts: Vec<&str> = case.forebody.jettison.iter().map(|j| j.name.as_str()).collect();
        let trigger = |t: &case::Trigger| triggers::compile(t, &names, &parts, u);
        for (d, view) in decelerators.iter_mut().zip(&views) {
            d.deploy = view.decelerator.deploy.as_ref().map(trigger);
            d.release = view.decelerator.release.as_ref().map(trigger);
        }
        let jettisons = case
            .forebody
            .jettison
            .iter()
            .map(|j| JettisonModel { name: j.name.clone(), trigger: trigger(&j.trigger), part: compile_jettison(j, u) })
            .collect();
        let initial = compile_initial(case, u);
        let model = Model {
            title: case.title.clone(),
            units: u,
            run,
            wind,
            forebody,
            decelerators,
            jettisons,
            clusters: cluster_names.len(),
            initial,
            gravity: true,
        };
        Ok(model)
    }

    /// Wind at altitude `z` (zero when there is no profile) and its altitude gradient
    /// (zero in a frozen atmosphere).
    #[inline]
    pub fn wind_at(&self, z: f64) -> (Vec3, Vec3) {
        let Some(w) = &self.wind else { return (Vec3::zeros(), Vec3::zeros()) };
        match self.run.frozen_altitude {
            Some(h) => (w.at(h).0, Vec3::zeros()),
            None => w.at(z),
        }
    }

    /// The altitude the air and gravity are read at: `z`, or the frozen altitude.
    #[inline]
    pub fn air_altitude(&self, z: f64) -> f64 {
        self.run.frozen_altitude.unwrap_or(z)
    }
}

fn grid_deg(points: &[f64], path: &str) -> Result<Grid, Issues> {
    grid(points.iter().map(|x| x * DEG).collect(), path)
}

fn grid(points: Vec<f64>, path: &str) -> Result<Grid, Issues> {
    Grid::new(points).map_err(|e| Issues::one(crate::error::CaseError::new(path, e.to_string())))
}

fn table3(g: [&Grid; 3], t: &[Vec<Vec<f64>>], path: &str) -> Result<Table3, Issues> {
    Table3::from_nested(g[0].clone(), g[1].clone(), g[2].clone(), t.to_vec())
        .map_err(|e| Issues::one(crate::error::CaseError::new(path, e.to_string())))
}

fn table2(g: [&Grid; 2], t: &[Vec<f64>], path: &str) -> Result<Table2, Issues> {
    Table2::from_nested(g[0].clone(), g[1].clone(), t.to_vec())
        .map_err(|e| Issues::one(crate::error::CaseError::new(path, e.to_string())))
}

/// A roll grid of 0…180 means mirror symmetry about Xb–Zb (model.md 6); a grid of one
/// point means no dependence on roll, so no mirror either (CY, Cl, Cn keep their sign).
fn is_mirror(roll: &[f64]) -> bool {
    roll.len() > 1 && roll[0] >= 0.0
}

/// A mass from a weight or a mass, SI.
fn mass_of(weight: Option<f64>, mass: Option<f64>, u: Units) -> Option<f64> {
    match (weight, mass) {
        (Some(w), _) => Some(w * D::Force.to_si(u) / G0),
        (None, Some(m)) => Some(m * D::Mass.to_si(u)),
        (None, None) => None,
    }
}

/// An inertia tensor in SI from the case's (products as positive integrals).
fn inertia_of(i: &case::Inertia, u: Units) -> Mat3 {
    Mat3::new(i.xx, -i.xy, -i.xz, -i.xy, i.yy, -i.yz, -i.xz, -i.yz, i.zz) * D::Inertia.to_si(u)
}

/// The forebody's mass properties at the start, SI; None when its mass is missing.
pub fn forebody_mass_properties(fb: &case::Forebody, u: Units) -> Option<MassProperties> {
    let mass = mass_of(fb.weight, fb.mass, u)?;
    Some(MassProperties::new(mass, inertia_of(&fb.inertia, u), Vec3::from(fb.cg_offset) * D::Length.to_si(u)))
}

/// A jettisoned part in SI (a missing mass counts as zero: validation reports it).
pub fn compile_jettison(j: &case::Jettison, u: Units) -> PartModel {
    let len = D::Length.to_si(u);
    let after = match (&j.inertia, j.cg_offset) {
        (Some(i), Some(cg)) => PartAfter::Given { cg: Vec3::from(cg) * len, inertia: inertia_of(i, u) },
        _ => PartAfter::Derived {
            cg: Vec3::from(j.part_cg.unwrap_or([0.0; 3])) * len,
            inertia: j.part_inertia.as_ref().map_or_else(Mat3::zeros, |i| inertia_of(i, u)),
        },
    };
    PartModel { mass: mass_of(j.weight, j.mass, u).unwrap_or(0.0), after }
}

fn compile_forebody(fb: &case::Forebody, u: Units) -> Result<ForebodyModel, Issues> {
    let f = |d: D| d.to_si(u);
    let mass = mass_of(fb.weight, fb.mass, u).expect("validated");
    let inertia = inertia_of(&fb.inertia, u);
    let inertia_inv = inertia
        .try_inverse()
        .ok_or_else(|| Issues::one(crate::error::CaseError::new("forebody.inertia", "is singular")))?;
    let a = &fb.aero;
    let p = "forebody.aero";
    let mach = grid(a.mach.clone(), &format!("{p}.mach"))?;
    let roll = grid_deg(&a.roll, &format!("{p}.roll"))?;
    let af = grid_deg(&a.alpha_force, &format!("{p}.alpha_force"))?;
    let am = grid_deg(&a.alpha_moment, &format!("{p}.alpha_moment"))?;
    let gf = [&mach, &roll, &af];
    let gm = [&mach, &roll, &am];
    let lateral = if a.axisymmetric {
        None
    } else {
        let get = |t: &Option<Vec<Vec<Vec<f64>>>>| t.clone().expect("validated present");
        Some(Box::new([
            table3(gf, &get(&a.CY), &format!("{p}.CY"))?,
            table3(gm, &get(&a.Cl), &format!("{p}.Cl"))?,
            table3(gm, &get(&a.Cn), &format!("{p}.Cn"))?,
        ]))
    };
    let damping = compile_damping(a)?;
    let aero = ForebodyAero {
        mirror: is_mirror(&a.roll),
        ca: table3(gf, &a.CA, &format!("{p}.CA"))?,
        cn: table3(gf, &a.CN, &format!("{p}.CN"))?,
        cm: table3(gm, &a.Cm, &format!("{p}.Cm"))?,
        lateral,
        damping,
        mach,
        roll,
        alpha_force: af,
        alpha_moment: am,
        shortcuts: Default::default(),
    }
    .prepared();
    Ok(ForebodyModel {
        mass,
        inertia,
        inertia_inv,
        cg_offset: Vec3::from(fb.cg_offset) * f(D::Length),
        reference_area: fb.reference_area * f(D::Area),
        reference_length: fb.reference_length * f(D::Length),
        tether_point: Vec3::from(fb.tether_point) * f(D::Length),
        aero,
    })
}

fn compile_damping(a: &case::ForebodyAero) -> Result<Damping, Issues> {
    let d = &a.damping;
    let coefs = [&d.Clp, &d.Cmq, &d.Cnr];
    if coefs.iter().all(|c| matches!(c, DampingCoefficient::Constant(_))) {
        let v = |c: &DampingCoefficient| {
            if let DampingCoefficient::Constant(x) = c {
                *x
            } else {
                0.0
            }
        };
        return Ok(Damping::Constant([v(&d.Clp), v(&d.Cmq), v(&d.Cnr)]));
    }
    let p = "forebody.aero";
    let mach = grid(a.damping_mach.clone().expect("validated"), &format!("{p}.damping_mach"))?;
    let roll_deg = a.damping_roll.clone().expect("validated");
    let roll = grid_deg(&roll_deg, &format!("{p}.damping_roll"))?;
    let alpha = grid_deg(a.damping_alpha.as_ref().expect("validated"), &format!("{p}.damping_alpha"))?;
    let g = [&mach, &roll, &alpha];
    // A constant among tables becomes a table of that constant on the damping grids.
    let make = |c: &DampingCoefficient, name: &str| match c {
        DampingCoefficient::Table(t) => table3(g, t, &format!("{p}.damping.{name}")),
        DampingCoefficient::Constant(x) => {
            let t = vec![vec![vec![*x; alpha.len()]; roll.len()]; mach.len()];
            table3(g, &t, &format!("{p}.damping.{name}"))
        }
    };
    let tables = Box::new([make(&d.Clp, "Clp")?, make(&d.Cmq, "Cmq")?, make(&d.Cnr, "Cnr")?]);
    Ok(Damping::Tables { mirror: is_mirror(&roll_deg), mach, roll, alpha, tables })
}

fn compile_decelerator(case: &Case, view: &case::DeceleratorView, u: Units) -> Result<DeceleratorModel, Issues> {
    let f = |d: D| d.to_si(u);
    let dc = view.decelerator;
    let p = view.paths[0].as_str();
    let a = &dc.aero;
    let mach = grid(a.mach.clone(), &format!("{p}.aero.mach"))?;
    let alpha = grid_deg(&a.alpha, &format!("{p}.aero.alpha"))?;
    let g = [&mach, &alpha];
    let aero = DeceleratorAero {
        ca: table2(g, &a.CA, &format!("{p}.aero.CA"))?,
        cn: table2(g, &a.CN, &format!("{p}.aero.CN"))?,
        cm: table2(g, &a.Cm, &format!("{p}.aero.Cm"))?,
        mach,
        alpha,
    };
    let t0 = case.run.t_start;
    let nominal_diameter = dc.nominal_diameter * f(D::Length);
    let mut inflation = match &dc.inflation {
        case::Inflation::Table { time, drag_area } => Inflation::Table {
            time: time.iter().map(|t| t + t0).collect(),
            area: drag_area.iter().map(|s| s * f(D::Area)).collect(),
        },
        case::Inflation::Reefed { initial_area, stages, end } => Inflation::Reefed(Reefing {
            initial_area: initial_area * f(D::Area),
            stages: stages
                .iter()
                .map(|s| Stage { start: s.start + t0, area: s.drag_area * f(D::Area), overinflation: s.overinflation })
                .collect(),
            end: end.map(|e| e + t0),
            fill_constant: dc.fill_constant.expect("validated: reefing needs a fill constant"),
            nominal_diameter,
            full_area: 0.0,
        }),
    };
    let full_drag_area = dc.full_drag_area.map_or_else(|| inflation.final_area(), |s| s * f(D::Area));
    if let Inflation::Reefed(r) = &mut inflation {
        r.full_area = full_drag_area;
    }
    let added_mass = dc.added_mass.as_ref().map(|a| {
        let si = |p: [f64; 2]| [p[0] * f(D::Length), p[1] * f(D::Mass)];
        AddedMassLaws {
            longitudinal: PowerLaw::through(si(a.longitudinal[0]), si(a.longitudinal[1])),
            lateral: PowerLaw::through(si(a.lateral[0]), si(a.lateral[1])),
        }
    });
    let lines = view.suspension_lines;
    let tether = view.tether;
    let spring = SeriesSpring {
        lines: StrainTable::new(lines.load.iter().map(|x| x * f(D::Force)).collect(), lines.strain.clone()),
        line_count: lines.count as f64,
        line_length: lines.length * f(D::Length),
        stiffness_ratio: lines.stiffness_ratio,
        tether: StrainTable::new(tether.load.iter().map(|x| x * f(D::Force)).collect(), tether.strain.clone()),
        tether_count: tether.count as f64,
        tether_length: tether.unstretched_length * f(D::Length),
    };
    let inertia = match &dc.inertia {
        Some(i) => DeceleratorInertia::Fixed { xx: i.xx * f(D::Inertia), yy: i.yy * f(D::Inertia) },
        None => DeceleratorInertia::CanopyShell,
    };
    let confluence = match dc.confluence_distance {
        Some(ap) => Confluence::Fixed(ap * f(D::Length)),
        None => Confluence::Geometric { offset: dc.confluence_offset * f(D::Length) },
    };
    let deployment = dc.deployment.as_ref().map(|p| DeploymentModel {
        ejection_speed: p.ejection_speed * f(D::Velocity),
        pack_drag_area: p.pack_drag_area * f(D::Area),
        restraint_force: p.restraint_force * f(D::Force),
        direction: p.direction.map(|u| Vec3::from(u).normalize()),
    });
    let contact = dc
        .contact
        .as_ref()
        .map(|c| ContactModel { stiffness: c.stiffness * f(D::Stiffness), damping_ratio: c.damping_ratio });
    Ok(DeceleratorModel {
        name: view.name.to_string(),
        attach: Vec3::zeros(),
        deploy: None,
        release: None,
        deployment,
        relative_speed: dc.relative_speed * f(D::Velocity),
        free_after_release: dc.free_after_release,
        cluster: None,
        drag_efficiency: dc.cluster_efficiency.unwrap_or(1.0),
        contact,
        initial: dc.initial.as_ref().map(|i| compile_decelerator_initial(i, tether, u)),
        canopy_mass: dc.canopy_weight * f(D::Force) / G0,
        lines_mass: dc.lines_weight * f(D::Force) / G0,
        nominal_diameter,
        projected_diameter_full: dc.projected_diameter_ratio * nominal_diameter,
        full_drag_area,
        inertia,
        confluence,
        aero,
        inflation,
        spring,
        damping_ratio: tether.damping_ratio,
        added_mass,
    })
}

/// Velocity from speed, flight-path angle and heading: V (cos γ cos χ, cos γ sin χ, sin γ).
pub fn velocity_from_path(speed: f64, gamma: f64, chi: f64) -> Vec3 {
    let (sg, cg) = gamma.sin_cos();
    let (sc, cc) = chi.sin_cos();
    speed * Vec3::new(cg * cc, cg * sc, sg)
}

fn compile_initial(case: &Case, u: Units) -> InitialConditions {
    let f = |d: D| d.to_si(u);
    let i = &case.forebody.initial;
    let e = i.euler.map(|x| x * DEG);
    InitialConditions {
        position: Vec3::from(i.position) * f(D::Length),
        velocity: velocity_from_path(i.speed * f(D::Velocity), i.flight_path_angle * DEG, i.heading * DEG),
        attitude: dcm_from_euler(e[0], e[1], e[2]),
        body_rates: Vec3::from(i.body_rates) * DEG,
    }
}

fn compile_decelerator_initial(
    di: &case::DeceleratorInitial,
    tether: &case::Tether,
    u: Units,
) -> DeceleratorInitialModel {
    let f = |d: D| d.to_si(u);
    let (psi_p, theta_p) = (di.euler[0] * DEG, di.euler[1] * DEG);
    let (psi_dot, theta_dot) = (di.euler_rates[0] * DEG, di.euler_rates[1] * DEG);
    DeceleratorInitialModel {
        decelerator_velocity: velocity_from_path(
            di.speed * f(D::Velocity),
            di.flight_path_angle * DEG,
            di.heading * DEG,
        ),
        decelerator_attitude: dcm_decelerator(psi_p, theta_p),
        // The frame Cp's rates less their axial part: the swivel leaves the spin free, and it starts at zero.
        decelerator_rates: Vec3::new(0.0, -theta_dot, -psi_dot * theta_p.cos()),
        tether_start_length: (tether.unstretched_length + tether.initial_elongation) * f(D::Length),
    }
}
