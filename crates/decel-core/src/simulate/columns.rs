//! The history's column catalogue: every output column, its unit and meaning, and how a
//! row is read from an evaluated state. A new output is one line here.

use crate::dynamics::{self, Discrete, Snapshot};
use crate::frames::{decelerator_euler_from_dcm, euler_from_dcm, euler_rates, Vec3};
use crate::math;
use crate::mode::Lifecycle;
use crate::model::Model;
use crate::units::Dimension;

/// One column of the history: its name, physical dimension, what it belongs to and meaning.
#[derive(Clone, Copy, Debug)]
pub struct Column {
    pub name: &'static str,
    pub dimension: Dimension,
    pub scope: Scope,
    pub doc: &'static str,
}

/// What a column describes: in a case of several decelerators, each decelerator's
/// columns appear once per decelerator, prefixed by its name.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Scope {
    Forebody,
    /// The decelerator on its tether: blank while stowed, deploying or dropped.
    Decelerator,
    /// The decelerator or its pack in flight (position, motion, the lines' tension).
    Pack,
}

macro_rules! history_columns {
    ($s:ident; $( $name:literal, $dim:ident, $scope:ident, $doc:literal => $e:expr; )*) => {
        /// Every history column of a one-decelerator case, in order.
        pub const COLUMNS: &[Column] = &[ $( Column { name: $name, dimension: Dimension::$dim, scope: Scope::$scope, doc: $doc } ),* ];

        /// One output row from a snapshot (SI; angles in radians).
        pub(crate) fn fill_row($s: &Row, out: &mut [f64]) {
            let values = [ $( $e ),* ];
            out.copy_from_slice(&values);
        }
    };
}

/// What an output row reads: the snapshot and a few quantities derived for output only,
/// for decelerator `k`.
pub(crate) struct Row<'a> {
    s: &'a Snapshot,
    k: usize,
    /// The stages started, for the current stage's fill time and speed.
    disc: &'a Discrete,
    euler: (f64, f64, f64),
    euler_p: (f64, f64),
    /// Euler-angle rates and accelerations of the forebody and the decelerator.
    euler_rates: ([f64; 3], [f64; 3]),
    euler_rates_p: ([f64; 3], [f64; 3]),
    tension_body: Vec3,
    tether_angle: f64,
    frequency: f64,
    /// Flight-path angle and heading of the forebody and of the decelerator.
    path: (f64, f64),
    path_p: (f64, f64),
    /// The forebody's tables are mirror symmetric in roll.
    mirror: bool,
    /// Signed angles from trailing of the forebody and the first canopy (simulate/stabilised.rs).
    signed: [f64; 2],
}

history_columns! { r;
    "t", Time, Forebody, "time" => r.s.t;
    "x", Length, Forebody, "forebody reference point O, downrange [X]" => r.s.forebody.body.position.x;
    "y", Length, Forebody, "O, crossrange [Y]" => r.s.forebody.body.position.y;
    "z", Length, Forebody, "O, altitude [Z]" => r.s.forebody.body.position.z;
    "vx", Velocity, Forebody, "velocity of O [XD]" => r.s.forebody.body.velocity.x;
    "vy", Velocity, Forebody, "[YD]" => r.s.forebody.body.velocity.y;
    "vz", Velocity, Forebody, "[ZD]" => r.s.forebody.body.velocity.z;
    "ax", Acceleration, Forebody, "acceleration of O [XDD]" => r.s.forebody.acceleration.x;
    "ay", Acceleration, Forebody, "[YDD]" => r.s.forebody.acceleration.y;
    "az", Acceleration, Forebody, "[ZDD]" => r.s.forebody.acceleration.z;
    "psi", Angle, Forebody, "yaw [PSIE]" => r.euler.0;
    "theta", Angle, Forebody, "pitch [THEE]" => r.euler.1;
    "phi", Angle, Forebody, "roll [PHIE]" => r.euler.2;
    "p", AngularRate, Forebody, "roll rate [OMXBE]" => r.s.forebody.body.rates.x;
    "q", AngularRate, Forebody, "pitch rate [OMYBE]" => r.s.forebody.body.rates.y;
    "r", AngularRate, Forebody, "yaw rate [OMZBE]" => r.s.forebody.body.rates.z;
    "speed", Velocity, Forebody, "air-relative speed of O [V]" => r.s.forebody.loads.mach * r.s.forebody.air.speed_of_sound;
    "alpha", Angle, Forebody, "total angle of attack [ALPE]" => r.s.forebody.loads.alpha;
    "alpha_trail", Angle, Forebody, "forebody's signed angle from trailing, in its plane of oscillation" => r.signed[0];
    "roll_aero", Angle, Forebody, "aerodynamic roll angle [PHIIE]" => r.s.forebody.loads.roll;
    "mach", None, Forebody, "[AM]" => r.s.forebody.loads.mach;
    "qbar", Pressure, Forebody, "dynamic pressure [DYPR]" => r.s.forebody.loads.qbar;
    "CA", None, Forebody, "axial-force coefficient" => r.s.forebody.loads.coefficients.ca;
    "CN", None, Forebody, "normal-force coefficient" => r.s.forebody.loads.coefficients.cn;
    "CY", None, Forebody, "side-force coefficient" => r.s.forebody.loads.coefficients.cy;
    "Cl", None, Forebody, "rolling-moment coefficient [CLL]" => r.s.forebody.loads.coefficients.cl;
    "Cm", None, Forebody, "pitching-moment coefficient [CLM]" => r.s.forebody.loads.coefficients.cm;
    "Cn", None, Forebody, "yawing-moment coefficient [CLN]" => r.s.forebody.loads.coefficients.cn_yaw;
    "xp", Length, Pack, "decelerator c.g. Op [XP]" => dec(r).body.map_or(0.0, |b| b.position.x);
    "yp", Length, Pack, "[YP]" => dec(r).body.map_or(0.0, |b| b.position.y);
    "zp", Length, Pack, "[ZP]" => dec(r).body.map_or(0.0, |b| b.position.z);
    "vxp", Velocity, Pack, "[XPD]" => dec(r).body.map_or(0.0, |b| b.velocity.x);
    "vyp", Velocity, Pack, "[YPD]" => dec(r).body.map_or(0.0, |b| b.velocity.y);
    "vzp", Velocity, Pack, "[ZPD]" => dec(r).body.map_or(0.0, |b| b.velocity.z);
    "axp", Acceleration, Pack, "[XPDD]" => dec(r).acceleration.x;
    "ayp", Acceleration, Pack, "[YPDD]" => dec(r).acceleration.y;
    "azp", Acceleration, Pack, "[ZPDD]" => dec(r).acceleration.z;
    "pp", AngularRate, Decelerator, "decelerator spin rate about Xpb" => dec(r).body.map_or(0.0, |b| b.rates.x);
    "qp", AngularRate, Decelerator, "decelerator rate about Ypb" => dec(r).body.map_or(0.0, |b| b.rates.y);
    "rp", AngularRate, Decelerator, "decelerator rate about Zpb" => dec(r).body.map_or(0.0, |b| b.rates.z);
    "psip", Angle, Decelerator, "decelerator yaw [PSIPE]" => r.euler_p.0;
    "thetap", Angle, Decelerator, "decelerator pitch [THEPE]" => r.euler_p.1;
    "alphap", Angle, Decelerator, "decelerator angle of attack [ALPPE]" => dec(r).loads.alpha;
    "alphap_signed", Angle, Decelerator, "canopy's signed angle of attack, in its plane of oscillation (the first canopy)" => if r.k == 0 { r.signed[1] } else { f64::NAN };
    "machp", None, Decelerator, "[AMP]" => dec(r).loads.mach;
    "qbarp", Pressure, Decelerator, "[DYPRP]" => dec(r).loads.qbar;
    "CAP", None, Decelerator, "decelerator axial-force coefficient" => dec(r).loads.ca;
    "CNP", None, Decelerator, "decelerator normal-force coefficient" => dec(r).loads.cn;
    "CMP", None, Decelerator, "decelerator pitching-moment coefficient" => dec(r).loads.cm;
    "drag_area", Area, Decelerator, "[SP]" => dec(r).geometry.area.area;
    "drag_area_rate", AreaRate, Decelerator, "[SPD]" => dec(r).geometry.area.rate;
    "projected_diameter", Length, Decelerator, "[DSP]" => dec(r).geometry.projected_diameter;
    "confluence_distance", Length, Decelerator, "[AP]" => dec(r).geometry.confluence_distance;
    "added_mass_long", Mass, Decelerator, "[MPAL]" => dec(r).added_mass.longitudinal;
    "added_mass_lat", Mass, Decelerator, "[MPAS]" => dec(r).added_mass.lateral;
    "tension", Force, Pack, "[TENS]" => dec(r).tether.tension;
    "tension_xb", Force, Pack, "tether force on the forebody along Xb [TPDXB]" => r.tension_body.x;
    "tension_yb", Force, Pack, "tether force along Yb [TPDYB]" => r.tension_body.y;
    "tension_zb", Force, Pack, "tether force along Zb [TPDZB]" => r.tension_body.z;
    "tension_normal", Force, Pack, "part normal to the forebody centreline [TPDRB]" => r.tension_body.y.hypot(r.tension_body.z);
    "tether_length", Length, Pack, "[LT]" => dec(r).tether.length;
    "tether_rate", Velocity, Pack, "[LTD]" => dec(r).tether.length_rate;
    "elongation", Length, Pack, "LT − LTO" => dec(r).tether.elongation;
    "tether_angle", Angle, Pack, "between the tether and the forebody centreline [PULAN]" => r.tether_angle;
    "spring_constant", Stiffness, Decelerator, "[KS]" => dec(r).tether.spring.stiffness;
    "damping_constant", Damping, Decelerator, "[CS]" => dec(r).tether.damping;
    "frequency", Frequency, Decelerator, "estimated system frequency √(KS/m_r)/2π [FREQP]" => r.frequency;
    "stage", None, Decelerator, "inflation stage" => dec(r).geometry.area.stage as f64;
    "fill_time", Time, Decelerator, "fill time of the current stage [TFI]" => current_stage(r).map_or(0.0, |s| s.fill_time);
    "stage_speed", Velocity, Decelerator, "decelerator speed when the current stage started [XPBDI]" => current_stage(r).map_or(0.0, |s| s.speed);
    "stage_start", Time, Decelerator, "start of the current stage [TINT]" => current_stage(r).map_or(0.0, |s| s.start);
    "stage_from", Area, Decelerator, "area the current stage opens from [SPRL]" => current_stage(r).map_or(0.0, |s| s.from);
    "stage_to", Area, Decelerator, "area the current stage opens to [SPRU]" => current_stage(r).map_or(0.0, |s| s.to);
    "force_x", Force, Forebody, "external force on the forebody, aerodynamic + tether + gravity [FX]" => r.s.forebody.force.x;
    "force_y", Force, Forebody, "[FY]" => r.s.forebody.force.y;
    "force_z", Force, Forebody, "[FZ]" => r.s.forebody.force.z;
    "force_xp", Force, Pack, "real external force on the decelerator [FXP]" => dec(r).force.x;
    "force_yp", Force, Pack, "[FYP]" => dec(r).force.y;
    "force_zp", Force, Pack, "[FZP]" => dec(r).force.z;
    "aero_moment_xb", Moment, Forebody, "aerodynamic moment about O along Xb, damping included [TXB]" => r.s.forebody.loads.moment.x;
    "aero_moment_yb", Moment, Forebody, "[TYB]" => r.s.forebody.loads.moment.y;
    "aero_moment_zb", Moment, Forebody, "[TZB]" => r.s.forebody.loads.moment.z;
    "aero_moment_ypb", Moment, Decelerator, "decelerator aerodynamic moment about Ypb [TYPB]" => dec(r).loads.moment.y;
    "aero_moment_zpb", Moment, Decelerator, "[TZPB]" => dec(r).loads.moment.z;
    "drag_area_axial", Area, Decelerator, "CAP times the drag area [CDAP]" => dec(r).loads.ca * dec(r).geometry.area.area;
    "psi_dot", AngularRate, Forebody, "yaw rate [PSIDE] (undefined at theta = ±90°)" => r.euler_rates.0[0];
    "theta_dot", AngularRate, Forebody, "[THEDE]" => r.euler_rates.0[1];
    "phi_dot", AngularRate, Forebody, "[PHIDE]" => r.euler_rates.0[2];
    "psi_ddot", AngularAcceleration, Forebody, "[PSIDDE]" => r.euler_rates.1[0];
    "theta_ddot", AngularAcceleration, Forebody, "[THEDDE]" => r.euler_rates.1[1];
    "phi_ddot", AngularAcceleration, Forebody, "[PHIDDE]" => r.euler_rates.1[2];
    "psip_dot", AngularRate, Decelerator, "[PSIPDE]" => r.euler_rates_p.0[0];
    "thetap_dot", AngularRate, Decelerator, "[THEPDE]" => r.euler_rates_p.0[1];
    "psip_ddot", AngularAcceleration, Decelerator, "[PSPDDE]" => r.euler_rates_p.1[0];
    "thetap_ddot", AngularAcceleration, Decelerator, "[THPDDE]" => r.euler_rates_p.1[1];
    "flight_path_angle", Angle, Forebody, "of O's velocity [GAME]" => r.path.0;
    "heading", Angle, Forebody, "[CHIE]" => r.path.1;
    "flight_path_anglep", Angle, Pack, "of Op's velocity [GAMPE]" => r.path_p.0;
    "headingp", Angle, Pack, "[CHIPE]" => r.path_p.1;
    "roll_lookup", Angle, Forebody, "roll angle of the table look-up [PHIAE]" => roll_lookup(r);
    "added_mass_long_rate", MassRate, Decelerator, "[DMD]" => dec(r).added_mass.longitudinal_rate;
    "added_inertia", Inertia, Decelerator, "apparent moment of inertia about Ypb, Zpb [IYPB]; none about Xpb [IXPB]" => dec(r).added_mass.inertia;
    "Clp", None, Forebody, "roll damping in use [CLLP]" => r.s.forebody.loads.coefficients.clp;
    "Cmq", None, Forebody, "pitch damping in use [CLMQ]" => r.s.forebody.loads.coefficients.cmq;
    "Cnr", None, Forebody, "yaw damping in use [CLNR]" => r.s.forebody.loads.coefficients.cnr;
}

#[inline]
fn dec<'a>(r: &'a Row) -> &'a dynamics::DeceleratorEval {
    &r.s.decelerators[r.k]
}

/// The stage in force, if one has started.
fn current_stage<'a>(r: &'a Row) -> Option<&'a crate::inflation::StageRun> {
    let stage = dec(r).geometry.area.stage as usize;
    (stage > 0).then(|| &r.disc.decelerators[r.k].inflation.stages[stage - 1])
}

/// Flight-path angle and heading of a velocity (0 at rest), with the evaluation's atan2.
fn flight_path(v: &Vec3) -> (f64, f64) {
    (math::atan2(v.z, v.x.hypot(v.y)), math::atan2(v.y, v.x))
}

/// The roll angle the forebody's tables were read at: |φi| for a mirror-symmetric body.
fn roll_lookup(r: &Row) -> f64 {
    let roll = r.s.forebody.loads.roll;
    if r.mirror {
        roll.abs()
    } else {
        roll
    }
}

pub(crate) fn make_row<'a>(s: &'a Snapshot, disc: &'a Discrete, mirror: bool, k: usize, signed: [f64; 2]) -> Row<'a> {
    let c = &s.forebody.body.attitude;
    let d = &s.decelerators[k];
    let euler_p = d.body.map_or((0.0, 0.0), |b| decelerator_euler_from_dcm(&b.attitude));
    let euler = euler_from_dcm(c);
    let f = &s.forebody;
    let rates = euler_rates(euler.1, euler.2, &f.body.rates, &f.angular_acceleration);
    // The decelerator's frame is the report's Cp turned by its free spin angle about Xpb.
    let rates_p = d.body.map_or(([0.0; 3], [0.0; 3]), |b| {
        let (_, theta, spin) = euler_from_dcm(&b.attitude);
        euler_rates(theta, spin, &b.rates, &d.angular_acceleration)
    });
    let tension_body = c * (-d.tether.tension * d.tether.direction);
    // The tether leaves P1 toward P2, that is along −direction.
    let tether_angle = (c * -d.tether.direction).x.clamp(-1.0, 1.0).acos();
    let frequency = (d.tether.spring.stiffness / d.tether.reduced_mass).sqrt() / std::f64::consts::TAU;
    Row {
        s,
        k,
        disc,
        euler,
        euler_p,
        euler_rates: rates,
        euler_rates_p: rates_p,
        tension_body,
        tether_angle,
        frequency,
        path: flight_path(&s.forebody.body.velocity),
        path_p: d.body.map_or((0.0, 0.0), |b| flight_path(&b.velocity)),
        mirror,
        signed,
    }
}

/// Where a column of a run's history comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Source {
    /// Catalogue column `col`, of decelerator `k` when it is a decelerator's.
    Catalogue { col: usize, k: usize },
    /// |Σ tether forces on the forebody|.
    TensionTotal,
}

/// The columns of one model's history: today's catalogue for one decelerator; for several,
/// the forebody's, `tension_total`, then each decelerator's prefixed `NAME.`.
#[derive(Clone, Debug)]
pub struct Layout {
    pub names: Vec<String>,
    pub dimensions: Vec<Dimension>,
    pub docs: Vec<&'static str>,
    sources: Vec<Source>,
    /// The forebody's tables are mirror symmetric in roll.
    mirror: bool,
    /// Scratch: one catalogue row per decelerator.
    rows: Vec<Vec<f64>>,
    /// The layout is the catalogue itself (one decelerator).
    identity: bool,
}

/// The `tension_total` column's description.
pub const TENSION_TOTAL_DOC: &str = "magnitude of the vector sum of the tether forces on the forebody";

impl Layout {
    pub fn new(model: &Model) -> Layout {
        let n = model.decelerators.len();
        // At most the catalogue per decelerator and tension_total (no regrowth).
        let room = COLUMNS.len() * n.max(1) + 1;
        let mut layout = Layout {
            names: Vec::with_capacity(room),
            dimensions: Vec::with_capacity(room),
            docs: Vec::with_capacity(room),
            sources: Vec::with_capacity(room),
            mirror: model.forebody.aero.mirror,
            rows: vec![vec![0.0; COLUMNS.len()]; n.max(1)],
            identity: n == 1,
        };
        let mut push = |name: String, dim: Dimension, doc: &'static str, src: Source| {
            layout.names.push(name);
            layout.dimensions.push(dim);
            layout.docs.push(doc);
            layout.sources.push(src);
        };
        if n == 1 {
            for (col, c) in COLUMNS.iter().enumerate() {
                push(c.name.to_string(), c.dimension, c.doc, Source::Catalogue { col, k: 0 });
            }
            return layout;
        }
        for (col, c) in COLUMNS.iter().enumerate().filter(|(_, c)| c.scope == Scope::Forebody) {
            push(c.name.to_string(), c.dimension, c.doc, Source::Catalogue { col, k: 0 });
        }
        push("tension_total".into(), Dimension::Force, TENSION_TOTAL_DOC, Source::TensionTotal);
        for (k, d) in model.decelerators.iter().enumerate() {
            for (col, c) in COLUMNS.iter().enumerate().filter(|(_, c)| c.scope != Scope::Forebody) {
                push(format!("{}.{}", d.name, c.name), c.dimension, c.doc, Source::Catalogue { col, k });
            }
        }
        layout
    }

    /// Index of a column by name.
    pub fn position(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| n == name)
    }

    /// One output row of this layout from a snapshot.
    pub(crate) fn fill(&mut self, s: &Snapshot, disc: &Discrete, signed: [f64; 2], out: &mut [f64]) {
        let single = self.identity;
        for (k, row) in self.rows.iter_mut().enumerate().take(s.count.max(1)) {
            // One decelerator: the catalogue is the layout, written in place.
            let row = if single { &mut *out } else { row.as_mut_slice() };
            fill_row(&make_row(s, disc, self.mirror, k, signed), row);
            let phase = disc.decelerators[k].lifecycle;
            if matches!(phase, Lifecycle::Attached | Lifecycle::Free) {
                // Nothing is blank.
                continue;
            }
            for (v, c) in row.iter_mut().zip(COLUMNS) {
                let blank = match c.scope {
                    Scope::Forebody => false,
                    Scope::Decelerator => !disc.is_body(k),
                    Scope::Pack => matches!(phase, Lifecycle::Stowed | Lifecycle::Released),
                };
                if blank {
                    *v = f64::NAN;
                }
            }
        }
        if single {
            return;
        }
        for (o, src) in out.iter_mut().zip(&self.sources) {
            *o = match *src {
                Source::Catalogue { col, k } => self.rows[k][col],
                Source::TensionTotal => s.forebody.tether_force.norm(),
            };
        }
    }
}
