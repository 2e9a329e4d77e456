//! The equations of motion: a pure function of the model, the time and the state.
//!
//! [`evaluate`] computes every intermediate quantity of one state (air data, loads,
//! tension, accelerations) into a [`Snapshot`]; [`derivative`] writes the state derivative
//! from it, and the output rows of [`crate::simulate`] are read from the same snapshot, so
//! what is reported is exactly what was integrated. Nothing here allocates.

use crate::aero::{decelerator_loads, forebody_loads_with, DeceleratorLoads, ForebodyLoads};
use crate::atmosphere::{density_gradient, gravity, us1962, AirState, MAX_ALTITUDE, MIN_ALTITUDE, RHO_SEA_LEVEL};
use crate::error::RunError;
use crate::frames::{quat_derivative, Mat3, Vec3};
use crate::math;
use crate::mode::{Lifecycle, TetherMode};
use crate::model::{CanopyGeometry, DeceleratorModel, MassProperties, Model};
use crate::state::{self, Body, MAX_DECELERATORS};
use crate::tether::{damping_coefficient, taut_tension, SpringState};
use crate::units::{Dimension, Quantity};

pub use crate::mode::Discrete;

/// The tether between the forebody and one decelerator.
#[derive(Clone, Copy, Debug, Default)]
pub struct TetherEval {
    /// Confluence points P1 (forebody) and P2 (decelerator) in I.
    pub p1: Vec3,
    pub p2: Vec3,
    /// Unit vector from P2 to P1.
    pub direction: Vec3,
    /// [LT], m, and its rate, m/s.
    pub length: f64,
    pub length_rate: f64,
    /// LT − LTO, m.
    pub elongation: f64,
    pub spring: SpringState,
    /// cos σ of the suspension lines' cone [CSIGP].
    pub cos_sigma: f64,
    /// [CS], N·s/m.
    pub damping: f64,
    /// m·m_p'/(m + m_p'), kg.
    pub reduced_mass: f64,
    /// [TENS], N.
    pub tension: f64,
}

/// Added (apparent) mass of a decelerator in its axes [MPAL, MPAS, IXPB, IYPB] and rates.
#[derive(Clone, Copy, Debug, Default)]
pub struct AddedMass {
    pub longitudinal: f64,
    pub lateral: f64,
    pub inertia: f64,
    pub longitudinal_rate: f64,
    pub lateral_rate: f64,
    pub inertia_rate: f64,
}

/// Everything computed for one decelerator.
#[derive(Clone, Copy, Debug, Default)]
pub struct DeceleratorEval {
    pub body: Option<Body>,
    pub geometry: CanopyGeometry,
    pub air: Option<AirState>,
    /// Air-relative velocity in P, m/s.
    pub air_velocity: Vec3,
    pub loads: DeceleratorLoads,
    pub added_mass: AddedMass,
    pub tether: TetherEval,
    /// Real external forces (aerodynamic, tether, gravity), inertial, N [FXP, FYP, FZP];
    /// the added air's reaction is in the acceleration, not here.
    pub force: Vec3,
    /// Inertial acceleration of Op, m/s².
    pub acceleration: Vec3,
    pub angular_acceleration: Vec3,
}

/// Everything computed for the forebody.
#[derive(Clone, Copy, Debug, Default)]
pub struct ForebodyEval {
    pub body: Body,
    pub air: AirState,
    pub loads: ForebodyLoads,
    /// Tether force on the forebody, inertial, N.
    pub tether_force: Vec3,
    /// Every external force (aerodynamic, tether, gravity), inertial, N [FX, FY, FZ].
    pub force: Vec3,
    /// Inertial acceleration of O, m/s².
    pub acceleration: Vec3,
    pub angular_acceleration: Vec3,
}

/// One state, fully evaluated.
#[derive(Clone, Copy, Debug, Default)]
pub struct Snapshot {
    pub t: f64,
    pub forebody: ForebodyEval,
    pub decelerators: [DeceleratorEval; MAX_DECELERATORS],
    pub count: usize,
}

#[inline]
fn gravity_at(model: &Model, z: f64) -> f64 {
    if model.gravity {
        gravity(model.air_altitude(z))
    } else {
        0.0
    }
}

#[inline(always)]
fn air_at(model: &Model, z: f64, t: f64, who: &str) -> Result<AirState, RunError> {
    match us1962(model.air_altitude(z)) {
        Some(air) => Ok(air),
        None => Err(outside_atmosphere(z, t, who)),
    }
}

/// The error of a body outside the atmosphere model: out of line, so the derivative's
/// hot path carries none of its formatting.
#[cold]
#[inline(never)]
fn outside_atmosphere(z: f64, t: f64, who: &str) -> RunError {
    RunError::OutOfDomain {
        t,
        what: format!("the {who} is at altitude {{z:.1}}, outside the atmosphere model ({{low:.0}} to {{high:.0}})"),
        values: vec![
            Quantity::new("z", z, Dimension::Length),
            Quantity::new("low", MIN_ALTITUDE, Dimension::Length),
            Quantity::new("high", MAX_ALTITUDE, Dimension::Length),
        ],
    }
}

/// The tether geometry and tension of a decelerator in tether mode `mode` on a forebody
/// of mass `forebody_mass`.
#[inline(always)]
pub fn tether_eval(
    d: &DeceleratorModel,
    forebody_mass: f64,
    mode: TetherMode,
    fore: &Body,
    dec: &Body,
    geometry: &CanopyGeometry,
    m_p_long: f64,
) -> TetherEval {
    let arm = fore.attitude.transpose() * d.attach;
    let p1 = fore.position + arm;
    let v1 = fore.velocity + fore.attitude.transpose() * fore.rates.cross(&d.attach);
    let axis = Vec3::new(dec.attitude[(0, 0)], dec.attitude[(0, 1)], dec.attitude[(0, 2)]);
    let ap = geometry.confluence_distance;
    let p2 = dec.position + ap * axis;
    let v2 = dec.velocity
        + dec.attitude.transpose() * dec.rates.cross(&Vec3::new(ap, 0.0, 0.0))
        + geometry.confluence_rate * axis;
    let sep = p1 - p2;
    let length = sep.norm();
    let direction = if length > 0.0 { sep * (1.0 / length) } else { axis };
    let length_rate = direction.dot(&(v1 - v2));
    let elongation = length - d.spring.tether_length;
    let cos_sigma = geometry.cos_sigma;
    let reduced_mass = forebody_mass * m_p_long / (forebody_mass + m_p_long);
    let (spring, taut) = match mode {
        TetherMode::Taut { line, tether } => {
            (d.spring.segment_spring(line as usize, tether as usize, cos_sigma, elongation), true)
        }
        TetherMode::Slack => {
            // What line stretch meets: the first segment's stiffness, for KS and CS.
            let first = d.spring.segment_spring(0, 0, cos_sigma, 0.0);
            (SpringState { force: 0.0, stiffness: first.stiffness }, false)
        }
    };
    let damping = damping_coefficient(spring.stiffness, d.damping_ratio, reduced_mass);
    let tension = if taut { taut_tension(spring, damping, length_rate) } else { 0.0 };
    TetherEval { p1, p2, direction, length, length_rate, elongation, spring, cos_sigma, damping, reduced_mass, tension }
}

/// The paid-out lines of a pack in flight: from the attachment point P1 to the pack, the
/// restraint force as their tension; `elongation` is the paid-out length less LS + LTO.
#[inline]
pub fn pack_tether(d: &DeceleratorModel, restraint_force: f64, fore: &Body, pack: &Body) -> TetherEval {
    let p1 = fore.position + fore.attitude.transpose() * d.attach;
    let v1 = fore.velocity + fore.attitude.transpose() * fore.rates.cross(&d.attach);
    let sep = p1 - pack.position;
    let length = sep.norm();
    let direction = if length > 0.0 { sep / length } else { Vec3::z() };
    TetherEval {
        p1,
        p2: pack.position,
        direction,
        length,
        length_rate: direction.dot(&(v1 - pack.velocity)),
        elongation: length - (d.line_length() + d.spring.tether_length),
        tension: restraint_force,
        ..Default::default()
    }
}

/// Evaluate the decelerators (handing each to `each`) and then the forebody, which
/// carries the sum of their tether loads. Shared by [`evaluate`] (`full`) and
/// [`derivative`], which has no use for what only the outputs read (the roll angle
/// when no coefficient depends on it). Inlined into both, so the derivative builds no
/// [`ForebodyEval`] to copy out and the fields it does not read are never stored.
#[inline(always)]
fn evaluate_with(
    model: &Model,
    disc: &Discrete,
    t: f64,
    y: &[f64],
    full: bool,
    mut each: impl FnMut(usize, &DeceleratorEval),
) -> Result<ForebodyEval, RunError> {
    let fore = Body::read(y, state::FOREBODY);
    let cg = disc.forebody.cg_offset;
    let fore_air = us1962(model.air_altitude(fore.position.z));
    // Contact forces only in a cluster (no array to clear otherwise).
    let contact = (model.clusters > 0).then(|| {
        let mut c = [Vec3::zeros(); MAX_DECELERATORS];
        contact_forces(model, disc, t, y, &mut c);
        c
    });
    let mut tether_force = Vec3::zeros();
    let mut tether_moment_cg = Vec3::zeros();
    for (k, d) in model.decelerators.iter().enumerate() {
        let e = match disc.decelerators[k].lifecycle {
            Lifecycle::Attached | Lifecycle::Free => {
                decelerator_eval(model, d, disc, t, y, &fore, k, contact.as_ref().map(|c| &c[k]))?
            }
            Lifecycle::Deploying => pack_eval(model, d, disc, t, y, &fore, k)?,
            Lifecycle::Stowed | Lifecycle::Released => DeceleratorEval::default(),
        };
        let f = -e.tether.tension * e.tether.direction;
        tether_force += f;
        tether_moment_cg += (d.attach - cg).cross(&(fore.attitude * f));
        each(k, &e);
    }
    forebody_eval(model, &disc.forebody, t, &fore, fore_air, tether_force, tether_moment_cg, full)
}

/// Evaluate one state completely (for outputs).
pub fn evaluate(model: &Model, disc: &Discrete, t: f64, y: &[f64]) -> Result<Snapshot, RunError> {
    let mut s = Snapshot::default();
    evaluate_into(model, disc, t, y, &mut s)?;
    Ok(s)
}

/// [`evaluate`] in place: only the model's decelerators are written (the rest of `out`
/// is left as it was). On an error `out` is partly written.
pub fn evaluate_into(model: &Model, disc: &Discrete, t: f64, y: &[f64], out: &mut Snapshot) -> Result<(), RunError> {
    out.forebody = evaluate_with(model, disc, t, y, true, |k, e| out.decelerators[k] = *e)?;
    out.t = t;
    out.count = model.decelerators.len();
    Ok(())
}

/// Overlap of two canopies' inflated radii along the line of their centres Op (positive in
/// contact), its rate, and the unit vector from b to a.
#[inline]
pub fn canopy_overlap(model: &Model, disc: &Discrete, t: f64, y: &[f64], a: usize, b: usize) -> (f64, f64, Vec3) {
    let (da, db) = (&model.decelerators[a], &model.decelerators[b]);
    let (ba, bb) = (Body::read(y, state::decelerator(a)), Body::read(y, state::decelerator(b)));
    let ra = 0.5 * da.geometry(disc.area(da, a, t)).projected_diameter;
    let rb = 0.5 * db.geometry(disc.area(db, b, t)).projected_diameter;
    let sep = ba.position - bb.position;
    let dist = sep.norm();
    let n = if dist > 0.0 { sep / dist } else { Vec3::x() };
    (ra + rb - dist, -n.dot(&(ba.velocity - bb.velocity)), n)
}

/// The pairs of one cluster that touch, in a fixed order: (a, b) with a < b.
#[inline]
pub fn contact_pairs(model: &Model) -> impl Iterator<Item = (usize, usize)> + '_ {
    let d = &model.decelerators;
    (0..d.len()).flat_map(move |a| {
        (a + 1..d.len())
            .filter(move |&b| {
                d[a].cluster.is_some()
                    && d[a].cluster == d[b].cluster
                    && (d[a].contact.is_some() || d[b].contact.is_some())
            })
            .map(move |b| (a, b))
    })
}

/// Contact forces between the canopies of each cluster, inertial, N: a spring-damper on
/// the overlap along the line of centres, never pulling (model.md 13).
fn contact_forces(model: &Model, disc: &Discrete, t: f64, y: &[f64], out: &mut [Vec3; MAX_DECELERATORS]) {
    for (a, b) in contact_pairs(model) {
        if !disc.is_body(a) || !disc.is_body(b) {
            continue;
        }
        let (overlap, rate, n) = canopy_overlap(model, disc, t, y, a, b);
        if overlap <= 0.0 {
            continue;
        }
        let (da, db) = (&model.decelerators[a], &model.decelerators[b]);
        let c = da.contact.or(db.contact).expect("a contact pair");
        let m_r = da.mass() * db.mass() / (da.mass() + db.mass());
        let damping = 2.0 * c.damping_ratio * (c.stiffness * m_r).sqrt();
        let f = (c.stiffness * overlap + damping * rate).max(0.0) * n;
        out[a] += f;
        out[b] -= f;
    }
}

/// The pack in flight: a point mass under its drag, gravity and the restraint of the
/// lines it pays out; the forebody feels the restraint at the attachment point.
fn pack_eval(
    model: &Model,
    d: &DeceleratorModel,
    _disc: &Discrete,
    t: f64,
    y: &[f64],
    fore: &Body,
    k: usize,
) -> Result<DeceleratorEval, RunError> {
    let pack = Body::read(y, state::decelerator(k));
    let dep = d.deployment.expect("a deploying decelerator has a pack model");
    let z = pack.position.z;
    let air = air_at(model, z, t, "decelerator pack")?;
    let (wind, _) = model.wind_at(z);
    let v_r = pack.velocity - wind;
    let drag = -0.5 * air.density * dep.pack_drag_area * v_r.norm() * v_r;
    let tether = pack_tether(d, dep.restraint_force, fore, &pack);
    let m_p = d.mass();
    let force = drag + tether.tension * tether.direction - Vec3::new(0.0, 0.0, m_p * gravity_at(model, z));
    Ok(DeceleratorEval {
        body: Some(pack),
        air: Some(air),
        air_velocity: v_r,
        tether,
        force,
        acceleration: force / m_p,
        ..Default::default()
    })
}

/// Newton–Euler about the forebody's centre of mass, then the acceleration of O.
#[inline(always)]
fn forebody_eval(
    model: &Model,
    mp: &MassProperties,
    t: f64,
    fore: &Body,
    air: Option<AirState>,
    tether_force: Vec3,
    tether_moment_cg: Vec3,
    full: bool,
) -> Result<ForebodyEval, RunError> {
    let fb = &model.forebody;
    let c = &fore.attitude;
    let z = fore.position.z;
    let air = air.ok_or_else(|| outside_atmosphere(z, t, "forebody"))?;
    let (wind, _) = model.wind_at(z);
    let v_air = c * (fore.velocity - wind);
    let loads = forebody_loads_with(
        &fb.aero,
        &v_air,
        &fore.rates,
        air.density,
        air.speed_of_sound,
        fb.reference_area,
        fb.reference_length,
        full,
    );
    let w = fore.rates;
    let r_cg = mp.cg_offset;
    let z_cg = z + (c.transpose() * r_cg).z;
    // Aero acts at O: its moment about the c.g. adds (O − cg) × F.
    let moment_cg = loads.moment + (-r_cg).cross(&loads.force) + tether_moment_cg;
    let angular_acceleration = mp.inertia_inv * (moment_cg - w.cross(&(mp.inertia * w)));
    let force = c.transpose() * loads.force + tether_force - Vec3::new(0.0, 0.0, mp.mass * gravity_at(model, z_cg));
    let a_cg = force / mp.mass;
    // a_O = a_cg − (ω̇ × r + ω × (ω × r)), the lever from O to the c.g. in body axes.
    let acceleration = a_cg - c.transpose() * (angular_acceleration.cross(&r_cg) + w.cross(&w.cross(&r_cg)));
    Ok(ForebodyEval { body: *fore, air, loads, tether_force, force, acceleration, angular_acceleration })
}

/// The decelerator in the Kirchhoff form with added mass M_a = diag(m_al, m_as, m_as):
/// (m_p 1 + M_a) a = F − Ṁ_a v_r + M_a (C ẇ + ω × v_r) − ω × (M_a v_r), in P;
/// (J + J_a) ω̇ = M − (J̇ + J̇_a) ω − ω × ((J + J_a) ω) − v_r × (M_a v_r).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn decelerator_eval(
    model: &Model,
    d: &DeceleratorModel,
    disc: &Discrete,
    t: f64,
    y: &[f64],
    fore: &Body,
    k: usize,
    contact: Option<&Vec3>,
) -> Result<DeceleratorEval, RunError> {
    // The calls into libm first (the atmosphere's ln and exp, the added mass's, the loads'
    // atan2), before the attitude and the tether: fewer computed values live across them.
    let z = y[state::decelerator(k) + state::POSITION + 2];
    let air = air_at(model, z, t, "decelerator")?;
    let area = disc.area(d, k, t);
    let geometry = d.geometry(area);
    let dec = Body::read(y, state::decelerator(k));
    let cp = &dec.attitude;
    let added_mass = added_mass(model, d, &geometry, &air, z, dec.velocity.z);
    let (wind, wind_gradient) = model.wind_at(z);
    let v_r = cp * (dec.velocity - wind);
    // A cluster's drag efficiency scales the aerodynamic drag area, not the geometry.
    let drag_area = area.area * d.drag_efficiency;
    let loads = decelerator_loads(&d.aero, &v_r, air.density, air.speed_of_sound, drag_area, d.nominal_diameter);
    let m_p = d.mass();
    let mut tether = tether_eval(
        d,
        disc.forebody.mass,
        disc.decelerators[k].tether,
        fore,
        &dec,
        &geometry,
        m_p + added_mass.longitudinal,
    );
    if disc.decelerators[k].lifecycle == Lifecycle::Free {
        tether.tension = 0.0;
    }
    let w = dec.rates;
    let f_tether = cp * (tether.tension * tether.direction);
    let mut f_body = cp * Vec3::new(0.0, 0.0, -m_p * gravity_at(model, z));
    if let Some(contact) = contact {
        // Contact acts at Op, along the line of centres: no moment.
        f_body += cp * contact;
    }
    let m_a = Vec3::new(added_mass.longitudinal, added_mass.lateral, added_mass.lateral);
    let m_a_rate = Vec3::new(added_mass.longitudinal_rate, added_mass.lateral_rate, added_mass.lateral_rate);
    let impulse = m_a.component_mul(&v_r);
    // The air's acceleration seen along the path (none without a wind profile).
    let turning = match model.wind {
        Some(_) => cp * (wind_gradient * dec.velocity.z) + w.cross(&v_r),
        None => w.cross(&v_r),
    };
    let rhs = loads.force + f_tether + f_body - m_a_rate.component_mul(&v_r) + m_a.component_mul(&turning)
        - w.cross(&impulse);
    let a_body = rhs.component_div(&(Vec3::repeat(m_p) + m_a));
    let acceleration = cp.transpose() * a_body;
    // The tether acts at P2 = Op + AP·x: its moment about Op has no axial part (the swivel).
    let m_tether = Vec3::new(geometry.confluence_distance, 0.0, 0.0).cross(&f_tether);
    let j = Vec3::new(geometry.ixx, geometry.iyy + added_mass.inertia, geometry.iyy + added_mass.inertia);
    let j_rate = Vec3::new(
        geometry.ixx_rate,
        geometry.iyy_rate + added_mass.inertia_rate,
        geometry.iyy_rate + added_mass.inertia_rate,
    );
    let munk = v_r.cross(&impulse);
    let moment = loads.moment + m_tether - j_rate.component_mul(&w) - w.cross(&j.component_mul(&w)) - munk;
    let angular_acceleration = moment.component_div(&j);
    Ok(DeceleratorEval {
        body: Some(dec),
        geometry,
        air: Some(air),
        air_velocity: v_r,
        loads,
        added_mass,
        tether,
        force: cp.transpose() * (loads.force + f_tether + f_body),
        acceleration,
        angular_acceleration,
    })
}

/// Added mass and its rate (growth of the canopy and change of density along the path).
#[inline(always)]
fn added_mass(model: &Model, d: &DeceleratorModel, g: &CanopyGeometry, air: &AirState, z: f64, vz: f64) -> AddedMass {
    let Some(laws) = &d.added_mass else {
        return AddedMass::default();
    };
    // dσ/dt = (dρ/dz)·ż/ρ0, from the atmosphere's hydrostatic gradient (none when frozen;
    // at the atmosphere's own altitude otherwise, so its geopotential H is computed once).
    let sigma = air.density / RHO_SEA_LEVEL;
    let frozen = model.run.frozen_altitude.is_some();
    let sigma_rate = if frozen { 0.0 } else { density_gradient(model.air_altitude(z), air) * vz / RHO_SEA_LEVEL };
    let (dp2, dp2_rate) = laws.diameter_squared(d, g);
    let ln_dp2 = math::ln(dp2);
    let (ml, ml_rate) = laws.longitudinal.at_log(dp2, ln_dp2, dp2_rate);
    let (ms, ms_rate) = laws.lateral.at_log(dp2, ln_dp2, dp2_rate);
    // Apparent inertia: the lateral added mass as a solid sphere of diameter Dp (Choice 7.3-b).
    let (ia, ia_rate) = (ms * dp2 / 10.0, (ms_rate * dp2 + ms * dp2_rate) / 10.0);
    AddedMass {
        longitudinal: sigma * ml,
        lateral: sigma * ms,
        inertia: sigma * ia,
        longitudinal_rate: sigma * ml_rate + sigma_rate * ml,
        lateral_rate: sigma * ms_rate + sigma_rate * ms,
        inertia_rate: sigma * ia_rate + sigma_rate * ia,
    }
}

#[inline]
fn write_body_rate(dy: &mut [f64], offset: usize, body: &Body, acceleration: &Vec3, angular_acceleration: &Vec3) {
    let s = &mut dy[offset..offset + state::BODY_LEN];
    s[state::POSITION..state::POSITION + 3].copy_from_slice(body.velocity.as_slice());
    s[state::VELOCITY..state::VELOCITY + 3].copy_from_slice(acceleration.as_slice());
    s[state::QUATERNION..state::QUATERNION + 4].copy_from_slice(&quat_derivative(&body.quaternion, &body.rates));
    s[state::RATES..state::RATES + 3].copy_from_slice(angular_acceleration.as_slice());
}

/// The state derivative: the evaluations of [`evaluate`], each decelerator's block written
/// as soon as it is known, so no snapshot is built or copied on the hot path.
#[inline]
pub fn derivative(model: &Model, disc: &Discrete, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), RunError> {
    derivative_into(model, disc, t, y, dy, None)
}

/// What the run reads from one derivative evaluation: the last of an accepted step is at
/// its end, so the step's event functions, peak-tension bracket and flight figures cost
/// no evaluation of their own.
#[derive(Clone, Copy, Debug, Default)]
pub struct Probe {
    pub t: f64,
    /// The forebody's position, naming the state evaluated.
    pub key: [f64; 3],
    /// The forebody's angle of attack, rad.
    pub alpha: f64,
    /// Clamp flags of every table read.
    pub clamped: u32,
    pub tethers: [TetherEval; MAX_DECELERATORS],
}

impl Probe {
    /// Whether this probe was taken at (t, y).
    #[inline]
    pub fn is_at(&self, t: f64, y: &[f64]) -> bool {
        let o = state::FOREBODY + state::POSITION;
        self.t == t && self.key == [y[o], y[o + 1], y[o + 2]]
    }
}

/// [`derivative`], leaving what the run reads in `probe`.
#[inline]
pub fn derivative_probed(
    model: &Model,
    disc: &Discrete,
    t: f64,
    y: &[f64],
    dy: &mut [f64],
    probe: &mut Probe,
) -> Result<(), RunError> {
    derivative_into(model, disc, t, y, dy, Some(probe))
}

/// The derivative, filling `probe` when there is one.
#[inline(always)]
fn derivative_into(
    model: &Model,
    disc: &Discrete,
    t: f64,
    y: &[f64],
    dy: &mut [f64],
    mut probe: Option<&mut Probe>,
) -> Result<(), RunError> {
    let mut clamped = 0;
    let f = evaluate_with(model, disc, t, y, false, |k, e| {
        let o = state::decelerator(k);
        match &e.body {
            Some(body) => write_body_rate(dy, o, body, &e.acceleration, &e.angular_acceleration),
            // Stowed or dropped: the block is frozen.
            None => dy[o..o + state::BODY_LEN].fill(0.0),
        }
        clamped |= e.loads.clamped;
        if let Some(p) = probe.as_deref_mut() {
            p.tethers[k] = e.tether;
        }
    })?;
    write_body_rate(dy, state::FOREBODY, &f.body, &f.acceleration, &f.angular_acceleration);
    if let Some(p) = probe {
        p.t = t;
        p.key = [f.body.position.x, f.body.position.y, f.body.position.z];
        p.alpha = f.loads.alpha;
        p.clamped = clamped | f.loads.coefficients.clamped;
    }
    Ok(())
}

/// The rate of the tension of tether `k` at (t, y) from the state's derivative and its
/// tether evaluation, for the peak search's bracket (which then reads the exact tension on
/// the dense output): KS·L̇T + CS·L̈T when taut (0 slack), with
/// L̈T = e·(a_P1 − a_P2) + (|v_P1 − v_P2|² − L̇T²)/LT, plus [`area_tension_rate`] while
/// the canopy's area changes.
pub fn tension_rate(model: &Model, disc: &Discrete, k: usize, t: f64, y: &[f64], dydt: &[f64], e: &TetherEval) -> f64 {
    if e.tension == 0.0 && e.spring.force == 0.0 {
        return 0.0;
    }
    motion_tension_rate(model, k, y, dydt, e) + area_tension_rate(model, disc, k, t, y, e)
}

/// KS·L̇T + CS·L̈T: the tension's rate from the bodies' motion, KS, CS and the confluence
/// distance held.
fn motion_tension_rate(model: &Model, k: usize, y: &[f64], dydt: &[f64], e: &TetherEval) -> f64 {
    let attach = model.decelerators[k].attach;
    let fore = Body::read(y, state::FOREBODY);
    let dec = Body::read(y, state::decelerator(k));
    let ap = Vec3::new((e.p2 - dec.position).norm(), 0.0, 0.0);
    let (v1, a1) = point_motion(&fore, &attach, dydt, state::FOREBODY);
    let (v2, a2) = point_motion(&dec, &ap, dydt, state::decelerator(k));
    let rel = v1 - v2;
    let accel = e.direction.dot(&(a1 - a2)) + (rel.norm_squared() - e.length_rate * e.length_rate) / e.length;
    e.spring.stiffness * e.length_rate + e.damping * accel
}

/// The velocity and acceleration in I of the point at `arm` (body axes) of body `b`, whose
/// state's derivative starts at `dydt[o]`: the centre's plus ω×r and ω̇×r + ω×(ω×r).
/// Inlined: out of line (a closure), its bodies went through memory, ~100 instructions a
/// call.
#[inline(always)]
fn point_motion(b: &Body, arm: &Vec3, dydt: &[f64], o: usize) -> (Vec3, Vec3) {
    let vec = |o: usize| Vec3::new(dydt[o], dydt[o + 1], dydt[o + 2]);
    let (w, wd) = (b.rates, vec(o + state::RATES));
    let ct = b.attitude.transpose();
    let v = b.velocity + ct * w.cross(arm);
    let a = vec(o + state::VELOCITY) + ct * (wd.cross(arm) + w.cross(&w.cross(arm)));
    (v, a)
}

/// The part of the tension's rate that [`motion_tension_rate`] holds fixed: while the
/// canopy's area changes it moves KS and CS (through σ and the added mass) and the
/// confluence point's acceleration. Near a peak it decides the rate's sign (the sample's
/// over-inflation returning: +6,600 N/s on an 886 kN peak, where the rest reads −4,400
/// against a true +2,200). ∂T/∂t at a fixed state by central difference of the tether
/// alone, in the mode in force (its law is smooth across t ± ε), less the confluence's
/// speed KS·(e·x_p)·ȦP that L̇T already holds. Nothing while the area holds.
fn area_tension_rate(model: &Model, disc: &Discrete, k: usize, t: f64, y: &[f64], e: &TetherEval) -> f64 {
    let d = &model.decelerators[k];
    let area = disc.area(d, k, t);
    if disc.decelerators[k].lifecycle != Lifecycle::Attached || area.rate == 0.0 || e.tension == 0.0 {
        return 0.0;
    }
    let c = Body::read(y, state::decelerator(k)).attitude;
    let axis = Vec3::new(c[(0, 0)], c[(0, 1)], c[(0, 2)]);
    explicit_tension_rate(model, disc, k, t, y)
        + e.spring.stiffness * e.direction.dot(&axis) * d.geometry(area).confluence_rate
}

/// ∂T/∂t at a fixed state for [`area_tension_rate`]: a central difference whose two
/// evaluations share the bodies and the air at the canopy (the state is the same); out
/// of line, so the steps whose area holds carry none of it.
#[inline(never)]
fn explicit_tension_rate(model: &Model, disc: &Discrete, k: usize, t: f64, y: &[f64]) -> f64 {
    let eps = 1e-6 * (1.0 + t.abs());
    let (fore, dec) = (Body::read(y, state::FOREBODY), Body::read(y, state::decelerator(k)));
    let air = us1962(model.air_altitude(dec.position.z));
    let tension = |s: f64| attached_tether(model, disc, s, &fore, &dec, air, k).tension;
    (tension(t + eps) - tension(t - eps)) / (2.0 * eps)
}

#[inline]
/// Only the tether of decelerator `k` (no aerodynamics), for events and the peak search;
/// the same tension as the derivative's, added mass included in the damping's reduced mass.
/// A pack in flight gives its paid-out lines; a stowed or dropped decelerator, no tether.
pub fn tether_only(model: &Model, disc: &Discrete, t: f64, y: &[f64], k: usize) -> TetherEval {
    let d = &model.decelerators[k];
    let fore = Body::read(y, state::FOREBODY);
    let dec = Body::read(y, state::decelerator(k));
    match disc.decelerators[k].lifecycle {
        Lifecycle::Stowed | Lifecycle::Released => return TetherEval::default(),
        Lifecycle::Deploying => {
            let force = d.deployment.map_or(0.0, |p| p.restraint_force);
            return pack_tether(d, force, &fore, &dec);
        }
        Lifecycle::Attached | Lifecycle::Free => {}
    }
    // The air only for the added mass (without its laws, the atmosphere's exp and ln were
    // a sixth of an event location's tether evaluations).
    let air = d.added_mass.as_ref().and_then(|_| us1962(model.air_altitude(dec.position.z)));
    let mut te = attached_tether(model, disc, t, &fore, &dec, air, k);
    if disc.decelerators[k].lifecycle == Lifecycle::Free {
        te.tension = 0.0;
    }
    te
}

/// [`tether_only`] of a decelerator that is a body, from its bodies and the air at its
/// altitude (None outside the atmosphere, where the derivative fails anyway, or when it
/// has no added mass: the real mass then stands alone).
#[inline(always)]
fn attached_tether(
    model: &Model,
    disc: &Discrete,
    t: f64,
    fore: &Body,
    dec: &Body,
    air: Option<AirState>,
    k: usize,
) -> TetherEval {
    let d = &model.decelerators[k];
    let geometry = d.geometry(disc.area(d, k, t));
    let z = dec.position.z;
    let m_long =
        air.map(|air| added_mass(model, d, &geometry, &air, z, dec.velocity.z)).map_or(0.0, |a| a.longitudinal);
    tether_eval(d, disc.forebody.mass, disc.decelerators[k].tether, fore, dec, &geometry, d.mass() + m_long)
}

/// Total mechanical energy: kinetic (every body, translation about the c.g. and rotation),
/// gravitational in the inverse-square field of the report's Earth radius, and the springs'.
/// Conserved when aerodynamics, tether damping and every time dependence are off.
pub fn mechanical_energy(model: &Model, disc: &Discrete, t: f64, y: &[f64]) -> f64 {
    mechanical_energy_with(model, disc, t, y, None)
}

/// [`mechanical_energy`], each attached tether's elongation read from `tethers` (its
/// evaluation at (t, y), a run's probe) instead of evaluated anew.
pub fn mechanical_energy_with(
    model: &Model,
    disc: &Discrete,
    t: f64,
    y: &[f64],
    tethers: Option<&[TetherEval]>,
) -> f64 {
    use crate::atmosphere::{EARTH_RADIUS_REPORT as RE, G0};
    let fb = &disc.forebody;
    let fore = Body::read(y, state::FOREBODY);
    let c = &fore.attitude;
    let v_cg = fore.velocity + c.transpose() * fore.rates.cross(&fb.cg_offset);
    let z_cg = fore.position.z + (c.transpose() * fb.cg_offset).z;
    let on = if model.gravity { 1.0 } else { 0.0 };
    let potential = |m: f64, z: f64| -on * m * G0 * RE * RE / (RE + z);
    let w = fore.rates;
    let mut e = 0.5 * fb.mass * v_cg.norm_squared() + 0.5 * w.dot(&(fb.inertia * w)) + potential(fb.mass, z_cg);
    for (k, d) in model.decelerators.iter().enumerate() {
        if matches!(disc.decelerators[k].lifecycle, Lifecycle::Stowed | Lifecycle::Released) {
            continue;
        }
        let dec = Body::read(y, state::decelerator(k));
        e += 0.5 * d.mass() * dec.velocity.norm_squared() + potential(d.mass(), dec.position.z);
        if !disc.is_body(k) {
            continue;
        }
        // One geometry for the rotation and (attached) the spring.
        let g = d.geometry(disc.area(d, k, t));
        let jw = Vec3::new(g.ixx, g.iyy, g.iyy).component_mul(&dec.rates);
        e += 0.5 * dec.rates.dot(&jw);
        if disc.decelerators[k].lifecycle == Lifecycle::Attached {
            let elongation = tethers.map_or_else(|| tether_only(model, disc, t, y, k).elongation, |e| e[k].elongation);
            e += d.spring.energy(elongation, g.cos_sigma);
        }
    }
    e
}

/// Total linear momentum of the forebody (stowed decelerators included) and the
/// decelerators in flight, N·s.
pub fn linear_momentum(model: &Model, disc: &Discrete, y: &[f64]) -> Vec3 {
    let fb = &disc.forebody;
    let fore = Body::read(y, state::FOREBODY);
    let v_cg = fore.velocity + fore.attitude.transpose() * fore.rates.cross(&fb.cg_offset);
    let mut p = fb.mass * v_cg;
    for (k, d) in model.decelerators.iter().enumerate() {
        if !matches!(disc.decelerators[k].lifecycle, Lifecycle::Stowed | Lifecycle::Released) {
            p += d.mass() * Body::read(y, state::decelerator(k)).velocity;
        }
    }
    p
}

/// Total angular momentum about the inertial origin, N·m·s.
pub fn angular_momentum(model: &Model, disc: &Discrete, t: f64, y: &[f64]) -> Vec3 {
    let fb = &disc.forebody;
    let fore = Body::read(y, state::FOREBODY);
    let ct: Mat3 = fore.attitude.transpose();
    let r_cg = fore.position + ct * fb.cg_offset;
    let v_cg = fore.velocity + ct * fore.rates.cross(&fb.cg_offset);
    let mut h = fb.mass * r_cg.cross(&v_cg) + ct * (fb.inertia * fore.rates);
    for (k, d) in model.decelerators.iter().enumerate() {
        if matches!(disc.decelerators[k].lifecycle, Lifecycle::Stowed | Lifecycle::Released) {
            continue;
        }
        let dec = Body::read(y, state::decelerator(k));
        h += d.mass() * dec.position.cross(&dec.velocity);
        if disc.is_body(k) {
            let g = d.geometry(disc.area(d, k, t));
            h += dec.attitude.transpose() * Vec3::new(g.ixx, g.iyy, g.iyy).component_mul(&dec.rates);
        }
    }
    h
}
