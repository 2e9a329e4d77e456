//! Hairer's DOP853: the explicit Runge–Kutta pair of order 8 with embedded error estimates
//! of orders 5 and 3 (Dormand & Prince 1980; Hairer, Nørsett & Wanner, Solving ODEs I,
//! II.10), FSAL, and its 7th-order continuous extension from three extra stages.
//!
//! Step control: Hairer's error norm `h·E5/√(n(E5 + 0.01·E3))` from the two estimates (E5,
//! E3 the squared scaled sums), and his controller `h_new = h·clamp(0.9·err^(−1/8), 1/3, 6)`
//! with no step increase right after a rejection and the initial step of
//! [`Core::initial_step`] for order 8 (also the first step after a restart on a new law met
//! for the first time), with four changes (docs/model.md 10): a rejected step may shrink by
//! 10 (not 3), a step grows only as far as the larger of its own and the previous step's
//! estimate allows, the ramp-up after init or a restart is not capped at 6 while the
//! estimate asks for more, and a law met before (the caller's key) starts from the step its
//! kind of phase settled at last time.

// The published coefficients keep all their digits (the compiler rounds them).
#![allow(clippy::excessive_precision)]

use super::{
    eval, eval_end, first_non_finite, h_min, hermite_terms, hermite_value, plan, Core, IntegrateError, OdeSystem,
    StepReport, Stepper,
};

// The nodes c_i (c12 = c13 = 1) and, below, the tableau a_ij, weights b_i, error weights
// (b − b̂₃: `BHH`, b − b̂₅: `ER`) and dense-output weights d_ij, as published by Hairer.
const C2: f64 = 0.526001519587677318785587544488e-01;
const C3: f64 = 0.789002279381515978178381316732e-01;
const C4: f64 = 0.118350341907227396726757197510e+00;
const C5: f64 = 0.281649658092772603273242802490e+00;
const C6: f64 = 0.333333333333333333333333333333e+00;
const C7: f64 = 0.25e+00;
const C8: f64 = 0.307692307692307692307692307692e+00;
const C9: f64 = 0.651282051282051282051282051282e+00;
const C10: f64 = 0.6e+00;
const C11: f64 = 0.857142857142857142857142857142e+00;
const C14: f64 = 0.1e+00;
const C15: f64 = 0.2e+00;
const C16: f64 = 0.777777777777777777777777777778e+00;

const B1: f64 = 5.42937341165687622380535766363e-2;
const B6: f64 = 4.45031289275240888144113950566e0;
const B7: f64 = 1.89151789931450038304281599044e0;
const B8: f64 = -5.8012039600105847814672114227e0;
const B9: f64 = 3.1116436695781989440891606237e-1;
const B10: f64 = -1.52160949662516078556178806805e-1;
const B11: f64 = 2.01365400804030348374776537501e-1;
const B12: f64 = 4.47106157277725905176885569043e-2;

const BHH1: f64 = 0.244094488188976377952755905512e+00;
const BHH2: f64 = 0.733846688281611857341361741547e+00;
const BHH3: f64 = 0.220588235294117647058823529412e-01;

const ER1: f64 = 0.1312004499419488073250102996e-01;
const ER6: f64 = -0.1225156446376204440720569753e+01;
const ER7: f64 = -0.4957589496572501915214079952e+00;
const ER8: f64 = 0.1664377182454986536961530415e+01;
const ER9: f64 = -0.3503288487499736816886487290e+00;
const ER10: f64 = 0.3341791187130174790297318841e+00;
const ER11: f64 = 0.8192320648511571246570742613e-01;
const ER12: f64 = -0.2235530786388629525884427845e-01;

const A21: f64 = 5.26001519587677318785587544488e-2;
const A31: f64 = 1.97250569845378994544595329183e-2;
const A32: f64 = 5.91751709536136983633785987549e-2;
const A41: f64 = 2.95875854768068491816892993775e-2;
const A43: f64 = 8.87627564304205475450678981324e-2;
const A51: f64 = 2.41365134159266685502369798665e-1;
const A53: f64 = -8.84549479328286085344864962717e-1;
const A54: f64 = 9.24834003261792003115737966543e-1;
const A61: f64 = 3.7037037037037037037037037037e-2;
const A64: f64 = 1.70828608729473871279604482173e-1;
const A65: f64 = 1.25467687566822425016691814123e-1;
const A71: f64 = 3.7109375e-2;
const A74: f64 = 1.70252211019544039314978060272e-1;
const A75: f64 = 6.02165389804559606850219397283e-2;
const A76: f64 = -1.7578125e-2;
const A81: f64 = 3.70920001185047927108779319836e-2;
const A84: f64 = 1.70383925712239993810214054705e-1;
const A85: f64 = 1.07262030446373284651809199168e-1;
const A86: f64 = -1.53194377486244017527936158236e-2;
const A87: f64 = 8.27378916381402288758473766002e-3;
const A91: f64 = 6.24110958716075717114429577812e-1;
const A94: f64 = -3.36089262944694129406857109825e0;
const A95: f64 = -8.68219346841726006818189891453e-1;
const A96: f64 = 2.75920996994467083049415600797e1;
const A97: f64 = 2.01540675504778934086186788979e1;
const A98: f64 = -4.34898841810699588477366255144e1;
const A101: f64 = 4.77662536438264365890433908527e-1;
const A104: f64 = -2.48811461997166764192642586468e0;
const A105: f64 = -5.90290826836842996371446475743e-1;
const A106: f64 = 2.12300514481811942347288949897e1;
const A107: f64 = 1.52792336328824235832596922938e1;
const A108: f64 = -3.32882109689848629194453265587e1;
const A109: f64 = -2.03312017085086261358222928593e-2;
const A111: f64 = -9.3714243008598732571704021658e-1;
const A114: f64 = 5.18637242884406370830023853209e0;
const A115: f64 = 1.09143734899672957818500254654e0;
const A116: f64 = -8.14978701074692612513997267357e0;
const A117: f64 = -1.85200656599969598641566180701e1;
const A118: f64 = 2.27394870993505042818970056734e1;
const A119: f64 = 2.49360555267965238987089396762e0;
const A1110: f64 = -3.0467644718982195003823669022e0;
const A121: f64 = 2.27331014751653820792359768449e0;
const A124: f64 = -1.05344954667372501984066689879e1;
const A125: f64 = -2.00087205822486249909675718444e0;
const A126: f64 = -1.79589318631187989172765950534e1;
const A127: f64 = 2.79488845294199600508499808837e1;
const A128: f64 = -2.85899827713502369474065508674e0;
const A129: f64 = -8.87285693353062954433549289258e0;
const A1210: f64 = 1.23605671757943030647266201528e1;
const A1211: f64 = 6.43392746015763530355970484046e-1;
const A141: f64 = 5.61675022830479523392909219681e-2;
const A147: f64 = 2.53500210216624811088794765333e-1;
const A148: f64 = -2.46239037470802489917441475441e-1;
const A149: f64 = -1.24191423263816360469010140626e-1;
const A1410: f64 = 1.5329179827876569731206322685e-1;
const A1411: f64 = 8.20105229563468988491666602057e-3;
const A1412: f64 = 7.56789766054569976138603589584e-3;
const A1413: f64 = -8.298e-3;
const A151: f64 = 3.18346481635021405060768473261e-2;
const A156: f64 = 2.83009096723667755288322961402e-2;
const A157: f64 = 5.35419883074385676223797384372e-2;
const A158: f64 = -5.49237485713909884646569340306e-2;
const A1511: f64 = -1.08347328697249322858509316994e-4;
const A1512: f64 = 3.82571090835658412954920192323e-4;
const A1513: f64 = -3.40465008687404560802977114492e-4;
const A1514: f64 = 1.41312443674632500278074618366e-1;
const A161: f64 = -4.28896301583791923408573538692e-1;
const A166: f64 = -4.69762141536116384314449447206e0;
const A167: f64 = 7.68342119606259904184240953878e0;
const A168: f64 = 4.06898981839711007970213554331e0;
const A169: f64 = 3.56727187455281109270669543021e-1;
const A1613: f64 = -1.39902416515901462129418009734e-3;
const A1614: f64 = 2.9475147891527723389556272149e0;
const A1615: f64 = -9.15095847217987001081870187138e0;

/// Dense-output weights: row r (r = 0…3 for Hairer's d4…d7) over the stages
/// 1, 6, 7, …, 16 (stages 2…5 have weight zero).
const D: [[f64; 12]; 4] = [
    [
        -0.84289382761090128651353491142e+01,
        0.56671495351937776962531783590e+00,
        -0.30689499459498916912797304727e+01,
        0.23846676565120698287728149680e+01,
        0.21170345824450282767155149946e+01,
        -0.87139158377797299206789907490e+00,
        0.22404374302607882758541771650e+01,
        0.63157877876946881815570249290e+00,
        -0.88990336451333310820698117400e-01,
        0.18148505520854727256656404962e+02,
        -0.91946323924783554000451984436e+01,
        -0.44360363875948939664310572000e+01,
    ],
    [
        0.10427508642579134603413151009e+02,
        0.24228349177525818288430175319e+03,
        0.16520045171727028198505394887e+03,
        -0.37454675472269020279518312152e+03,
        -0.22113666853125306036270938578e+02,
        0.77334326684722638389603898808e+01,
        -0.30674084731089398182061213626e+02,
        -0.93321305264302278729567221706e+01,
        0.15697238121770843886131091075e+02,
        -0.31139403219565177677282850411e+02,
        -0.93529243588444783865713862664e+01,
        0.35816841486394083752465898540e+02,
    ],
    [
        0.19985053242002433820987653617e+02,
        -0.38703730874935176555105901742e+03,
        -0.18917813819516756882830838328e+03,
        0.52780815920542364900561016686e+03,
        -0.11573902539959630126141871134e+02,
        0.68812326946963000169666922661e+01,
        -0.10006050966910838403183860980e+01,
        0.77771377980534432092869265740e+00,
        -0.27782057523535084065932004339e+01,
        -0.60196695231264120758267380846e+02,
        0.84320405506677161018159903784e+02,
        0.11992291136182789328035130030e+02,
    ],
    [
        -0.25693933462703749003312586129e+02,
        -0.15418974869023643374053993627e+03,
        -0.23152937917604549567536039109e+03,
        0.35763911791061412378285349910e+03,
        0.93405324183624310003907691704e+02,
        -0.37458323136451633156875139351e+02,
        0.10409964950896230045147246184e+03,
        0.29840293426660503123344363579e+02,
        -0.43533456590011143754432175058e+02,
        0.96324553959188282948394950600e+02,
        -0.39177261675615439165231486172e+02,
        -0.14972683625798562581422125276e+03,
    ],
];

// Step-size control as in Hairer's DOP853 (β = 0: no PI memory), with the changes of the
// module documentation.
const SAFETY: f64 = 0.9;
/// Largest decrease of an accepted step and of a trial that left the model's domain
/// (h_new ≥ h/3: there is no estimate to go by), and largest increase (h_new ≤ 6h).
const FAC_MIN: f64 = 1.0 / 3.0;
const FAC_MAX: f64 = 6.0;
/// Largest decrease after an error-test failure (CVODE's η_min = 0.1): a trial whose
/// estimate is 10⁴–10⁸ (a slack phase's step on a taut tether) predicts the step that
/// passes, where Hairer's 1/3 takes three rejections to get there.
const FAC_MIN_REJECTED: f64 = 0.1;
/// Largest increase while ramping up after init or a restart, whose step was a guess
/// (CVODE's first-step bound, 10⁴).
const FAC_MAX_FIRST: f64 = 1e4;
const EXPO: f64 = 1.0 / 8.0;

/// Number of stage buffers: stages 2…12 and 14…16 (1 and 13 are the FSAL derivatives
/// `core.f`, `core.f_new`), kept at index stage − 1.
const STAGES: usize = 16;

/// DOP853 with its stages, dense-output coefficients and controller state.
pub(super) struct Dop853 {
    rtol: f64,
    h_init: f64,
    /// `k[s − 1]` is stage s's derivative (indices 0 and 12 unused).
    k: Vec<Box<[f64]>>,
    y_stage: Box<[f64]>,
    /// Hairer's cont4…cont7 of the last step (the first four are the Hermite data).
    cont: [Box<[f64]>; 4],
    h: f64,
    last_rejected: bool,
    /// Compute the three dense-output stages only when [`Stepper::prepare_dense`] asks.
    lazy: bool,
    /// The dense-output coefficients `cont` belong to the last accepted step.
    dense_ready: bool,
    /// The length of the last accepted step as the stages used it (t − t_prev is rounded).
    h_step: f64,
    /// Ramping up since init or a restart: growth is not capped at 6 until an estimate
    /// asks for less.
    first: bool,
    /// The error estimate of the last accepted step (0 after init or a restart: none).
    err_prev: f64,
    /// The law in force since the last [`Stepper::new_law`] (the caller's key), Hairer's
    /// estimate at its start, the kind it started from, whether its phase's settled step
    /// is still to be learnt, whether no step of the phase was accepted yet, and whether its
    /// first trial was rejected (the kind missed: the phase is of a new kind).
    law: u64,
    estimate: f64,
    kind: Option<usize>,
    learning: bool,
    fresh: bool,
    missed: bool,
    /// The kinds of phase met (oldest replaced first).
    kinds: [Option<Kind>; KINDS],
    kinds_next: usize,
}

/// A kind of phase of a law: its key, Hairer's estimate at the phase's start (the kinds of
/// one law are told apart by it) and the step its last phase settled at.
#[derive(Clone, Copy)]
struct Kind {
    law: u64,
    estimate: f64,
    step: f64,
}

/// How many kinds of phase are remembered.
const KINDS: usize = 8;

/// `out = y + h·Σ aⱼ·kⱼ` over the given terms.
#[inline]
fn combine(out: &mut [f64], y: &[f64], h: f64, terms: &[(&[f64], f64)]) {
    for (i, o) in out.iter_mut().enumerate() {
        let mut s = 0.0;
        for (k, a) in terms {
            s += a * k[i];
        }
        *o = y[i] + h * s;
    }
}

impl Dop853 {
    pub(super) fn new(dim: usize, rtol: f64, h_init: f64) -> Dop853 {
        let buf = || vec![0.0; dim].into_boxed_slice();
        Dop853 {
            rtol,
            h_init,
            k: (0..STAGES).map(|_| buf()).collect(),
            y_stage: buf(),
            cont: [buf(), buf(), buf(), buf()],
            h: h_init,
            last_rejected: false,
            lazy: false,
            dense_ready: true,
            h_step: 0.0,
            first: true,
            err_prev: 0.0,
            law: 0,
            estimate: 0.0,
            kind: None,
            learning: false,
            fresh: false,
            missed: false,
            kinds: [None; KINDS],
            kinds_next: 0,
        }
    }

    /// The kind of `law` whose estimate is nearest `estimate` (by ratio), if any was met.
    fn nearest_kind(&self, law: u64, estimate: f64) -> Option<usize> {
        let distance = |k: &Kind| (k.estimate / estimate).ln().abs();
        (0..KINDS)
            .filter_map(|i| self.kinds[i].filter(|k| k.law == law).map(|k| (i, distance(&k))))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(i, _)| i)
    }

    /// A new phase on `law` from Hairer's `estimate` for it: learn its settled step.
    fn start_phase(&mut self, law: u64, estimate: f64) {
        self.law = law;
        self.estimate = estimate;
        self.kind = self.nearest_kind(law, estimate);
        self.learning = true;
        self.fresh = true;
        self.missed = false;
    }

    /// Learn from an accepted step `h` of estimate `err`, grown to `h_new`: once the
    /// ramp-up has ended, the law's settled step is `h`, shortened if `err` asks for less
    /// (not grown: the next phase may ask a little less) and learning ends; while ramping
    /// up, the controller's prediction `h_new` stands in until then (a phase may end first).
    /// The phase's kind is the one it started from unless that kind missed (its first
    /// trial was rejected) or none was known: then it is a new kind, with this estimate.
    fn learn(&mut self, h: f64, err: f64, h_new: f64) {
        self.fresh = false;
        let step = if self.first {
            h_new
        } else {
            self.learning = false;
            h * (SAFETY / err.powf(EXPO)).min(1.0)
        };
        match self.kind {
            Some(i) if !self.missed => {
                if let Some(kind) = self.kinds[i].as_mut() {
                    kind.step = step;
                }
            }
            _ => {
                let i = self.kinds_next;
                self.kinds[i] = Some(Kind { law: self.law, estimate: self.estimate, step });
                self.kinds_next = (i + 1) % KINDS;
                self.kind = Some(i);
                self.missed = false;
            }
        }
    }

    fn reject(&mut self, core: &mut Core, rejected: &mut u32, h_new: f64) {
        *rejected += 1;
        core.counters.rejected += 1;
        self.missed |= self.fresh;
        self.last_rejected = true;
        self.h = h_new;
    }

    /// The factor h_new/h after an accepted step with estimate `err`. The step grows only as
    /// far as the larger of this and the previous estimate allows: the estimate is the 5th-
    /// order error squared over the 3rd-order one, which dips by 10–100 in one step as a
    /// component of the 5th-order error passes through zero, and a step grown on a dip is
    /// rejected next. It shrinks on this estimate alone. A step `clipped` short to meet
    /// t_limit neither uses nor sets the memory (its estimate is of a shorter step). While
    /// ramping up after init or a restart the growth is not capped.
    fn growth(&mut self, err: f64, clipped: bool) -> f64 {
        let asked = if clipped {
            SAFETY / err.powf(EXPO)
        } else {
            let asked = SAFETY / err.max(self.err_prev).powf(EXPO);
            self.err_prev = err;
            asked
        };
        let fac_max = if self.first { FAC_MAX_FIRST } else { FAC_MAX };
        // The ramp-up ends at the first estimate that asks for an ordinary growth.
        self.first &= asked > FAC_MAX;
        asked.clamp(FAC_MIN, fac_max)
    }

    /// Stages 2…12 and the 8th-order solution into `core.y_new`, its derivative (stage
    /// 13) into `core.f_new`; returns the scaled error.
    fn trial<S: OdeSystem>(
        &mut self,
        core: &mut Core,
        sys: &S,
        h: f64,
        t_new: f64,
    ) -> Result<f64, IntegrateError<S::Error>> {
        let t = core.t;
        let (y, k1, c) = (&core.y, &core.f, &mut core.counters);
        let rows: [(f64, &[(usize, f64)]); 11] = [
            (C2, &[(1, A21)]),
            (C3, &[(1, A31), (2, A32)]),
            (C4, &[(1, A41), (3, A43)]),
            (C5, &[(1, A51), (3, A53), (4, A54)]),
            (C6, &[(1, A61), (4, A64), (5, A65)]),
            (C7, &[(1, A71), (4, A74), (5, A75), (6, A76)]),
            (C8, &[(1, A81), (4, A84), (5, A85), (6, A86), (7, A87)]),
            (C9, &[(1, A91), (4, A94), (5, A95), (6, A96), (7, A97), (8, A98)]),
            (C10, &[(1, A101), (4, A104), (5, A105), (6, A106), (7, A107), (8, A108), (9, A109)]),
            (C11, &[(1, A111), (4, A114), (5, A115), (6, A116), (7, A117), (8, A118), (9, A119), (10, A1110)]),
            (
                1.0,
                &[
                    (1, A121),
                    (4, A124),
                    (5, A125),
                    (6, A126),
                    (7, A127),
                    (8, A128),
                    (9, A129),
                    (10, A1210),
                    (11, A1211),
                ],
            ),
        ];
        for (row, (ci, coeffs)) in rows.iter().enumerate() {
            let stage = row + 2;
            stage_values(&mut self.y_stage, y, h, k1, &self.k, coeffs);
            // c12 = 1: use t_new itself so a step clipped to t_limit sees exactly t_limit.
            let ts = if stage == 12 { t_new } else { t + ci * h };
            eval(sys, c, ts, &self.y_stage, &mut self.k[stage - 1])?;
        }
        let k = &self.k;
        let n = core.dim;
        let (mut e5, mut e3) = (0.0, 0.0);
        for i in 0..n {
            let bk = B1 * k1[i]
                + B6 * k[5][i]
                + B7 * k[6][i]
                + B8 * k[7][i]
                + B9 * k[8][i]
                + B10 * k[9][i]
                + B11 * k[10][i]
                + B12 * k[11][i];
            core.y_new[i] = y[i] + h * bk;
            let sk = core.atol[i] + self.rtol * y[i].abs().max(core.y_new[i].abs());
            let err3 = bk - BHH1 * k1[i] - BHH2 * k[8][i] - BHH3 * k[11][i];
            let err5 = ER1 * k1[i]
                + ER6 * k[5][i]
                + ER7 * k[6][i]
                + ER8 * k[7][i]
                + ER9 * k[8][i]
                + ER10 * k[9][i]
                + ER11 * k[10][i]
                + ER12 * k[11][i];
            e3 += (err3 / sk).powi(2);
            e5 += (err5 / sk).powi(2);
        }
        let deno = if e5 + 0.01 * e3 > 0.0 { e5 + 0.01 * e3 } else { 1.0 };
        let err = h * e5 / (n as f64 * deno).sqrt();
        eval_end(sys, c, t_new, &core.y_new, &mut core.f_new)?;
        Ok(err)
    }

    /// The three extra stages 14…16 and the dense-output coefficients of a step of `h`
    /// from (t, y) with first stage `k1` and last stage `k13` (stages 2…12 in `self.k`).
    #[allow(clippy::too_many_arguments)]
    fn dense_stages<S: OdeSystem>(
        &mut self,
        sys: &S,
        counters: &mut super::Counters,
        t: f64,
        y: &[f64],
        k1: &[f64],
        k13: &[f64],
        h: f64,
    ) -> Result<(), IntegrateError<S::Error>> {
        // Stage 13 is the FSAL derivative: put it in the table for the rows below.
        self.k[12].copy_from_slice(k13);
        let rows: [(f64, &[(usize, f64)]); 3] = [
            (C14, &[(1, A141), (7, A147), (8, A148), (9, A149), (10, A1410), (11, A1411), (12, A1412), (13, A1413)]),
            (C15, &[(1, A151), (6, A156), (7, A157), (8, A158), (11, A1511), (12, A1512), (13, A1513), (14, A1514)]),
            (C16, &[(1, A161), (6, A166), (7, A167), (8, A168), (9, A169), (13, A1613), (14, A1614), (15, A1615)]),
        ];
        for (row, (ci, coeffs)) in rows.iter().enumerate() {
            stage_values(&mut self.y_stage, y, h, k1, &self.k, coeffs);
            eval(sys, counters, t + ci * h, &self.y_stage, &mut self.k[row + 13])?;
        }
        let k = &self.k;
        for (r, cont) in self.cont.iter_mut().enumerate() {
            let d = &D[r];
            for (i, ci) in cont.iter_mut().enumerate() {
                let mut s = d[0] * k1[i];
                for (j, dj) in d[1..].iter().enumerate() {
                    s += dj * k[j + 5][i];
                }
                *ci = h * s;
            }
        }
        self.dense_ready = true;
        Ok(())
    }
}

/// Stage values `y + h·Σ a_sj k_j` for the given (stage j, a) pairs, stage 1 being `k1`.
#[inline]
fn stage_values(out: &mut [f64], y: &[f64], h: f64, k1: &[f64], k: &[Box<[f64]>], coeffs: &[(usize, f64)]) {
    let mut terms: [(&[f64], f64); 9] = [(k1, 0.0); 9];
    for (slot, &(j, a)) in terms.iter_mut().zip(coeffs) {
        *slot = (if j == 1 { k1 } else { &k[j - 1] }, a);
    }
    combine(out, y, h, &terms[..coeffs.len()]);
}

impl Stepper for Dop853 {
    fn init<S: OdeSystem>(&mut self, core: &mut Core, sys: &S) -> Result<(), IntegrateError<S::Error>> {
        self.h = if self.h_init > 0.0 {
            self.h_init.min(core.h_max)
        } else {
            core.initial_step(sys, self.rtol, 8, &mut self.y_stage, &mut self.k[1])?
        };
        self.last_rejected = false;
        self.dense_ready = true;
        self.first = true;
        self.err_prev = 0.0;
        self.learning = false;
        self.fresh = false;
        self.kinds = [None; KINDS];
        Ok(())
    }

    fn step<S: OdeSystem>(
        &mut self,
        core: &mut Core,
        sys: &S,
        t_limit: f64,
    ) -> Result<StepReport, IntegrateError<S::Error>> {
        let t = core.t;
        let mut rejected = 0u32;
        loop {
            let h_plan = self.h.min(core.h_max);
            if h_plan < h_min(t) {
                return Err(IntegrateError::StepTooSmall { t, h: h_plan });
            }
            let (h, t_new) = plan(t, h_plan, core.h_max, t_limit);
            if !(t_new > t) {
                return Err(IntegrateError::StepTooSmall { t, h });
            }
            let err = match self.trial(core, sys, h, t_new) {
                Ok(err) => err,
                // A stage outside the model's domain: the high-order stages reach far from
                // the solution on a step too large; a smaller one may stay inside.
                Err(_) if h * FAC_MIN >= h_min(t) => {
                    self.reject(core, &mut rejected, h * FAC_MIN);
                    continue;
                }
                Err(e) => return Err(e),
            };
            let bad = first_non_finite(&core.y_new).or_else(|| first_non_finite(&core.f_new));
            if bad.is_some() || !err.is_finite() {
                // As in Dormand–Prince: shrink hard, report once the step cannot shrink.
                let h_new = h * FAC_MIN;
                self.reject(core, &mut rejected, h_new);
                if h_new < h_min(t) {
                    let index = bad.or_else(|| self.k.iter().find_map(|k| first_non_finite(k))).unwrap_or(0);
                    return Err(IntegrateError::NonFinite { t: t_new, index });
                }
                continue;
            }
            if err <= 1.0 {
                if self.lazy {
                    self.dense_ready = false;
                } else {
                    let (y, k1, k13, c) = (&core.y, &core.f, &core.f_new, &mut core.counters);
                    self.dense_stages(sys, c, t, y, k1, k13, h)?;
                }
                self.h_step = h;
                let clipped = h < h_plan;
                let mut h_new = h * self.growth(err, clipped);
                if self.learning && !clipped {
                    self.learn(h, err, h_new);
                }
                if self.last_rejected {
                    h_new = h_new.min(h);
                }
                if h < h_plan && h_new >= h {
                    // Shortened only to meet t_limit: keep the planned size.
                    h_new = h_new.max(h_plan);
                }
                self.last_rejected = false;
                self.h = h_new.min(core.h_max);
                core.accept(t_new);
                return Ok(StepReport { t_prev: t, t: t_new, rejected });
            }
            let h_new = h * (SAFETY / err.powf(EXPO)).max(FAC_MIN_REJECTED);
            self.reject(core, &mut rejected, h_new);
            if h_new < h_min(t) {
                return Err(IntegrateError::StepTooSmall { t, h: h_new });
            }
        }
    }

    /// The 7th-order continuous extension: Hairer's nested form
    /// y0 + θ(Δ + (1−θ)(r3 + θ(r4 + (1−θ)(c4 + θ(c5 + (1−θ)(c6 + θ c7)))))).
    fn dense(&self, core: &Core, th: f64, out: &mut [f64]) {
        assert!(self.dense_ready, "dop853: dense output of a lazy step before prepare_dense");
        let h = core.t - core.t_prev;
        let th1 = 1.0 - th;
        let [c4, c5, c6, c7] = &self.cont;
        for (i, o) in out.iter_mut().enumerate() {
            let d = core.y[i] - core.y_prev[i];
            let (r3, r4) = hermite_terms(d, core.f_prev[i], core.f[i], h);
            let tail = c4[i] + th * (c5[i] + th1 * (c6[i] + th * c7[i]));
            *o = hermite_value(core.y_prev[i], d, r3, r4, tail, th, th1);
        }
    }

    fn restart(&mut self, core: &Core, last_step: f64) {
        if last_step > 0.0 {
            self.h = self.h.min(last_step.max(100.0 * h_min(core.t)));
        }
        self.last_rejected = false;
        self.dense_ready = true;
        self.first = true;
        self.err_prev = 0.0;
    }

    /// The first step on the new law is the step its kind of phase settled at last time
    /// (the kind of that law whose estimate is nearest this one), else Hairer's estimate for
    /// it, as at init: longer or shorter than the step in use, which was the old law's
    /// (after a slack event the taut tether's 1e-3 s, where the slack law's estimate is
    /// 4e-2 s and its steps 0.5 s). The estimate misses by 3–35 times either way on the
    /// snatch cycles (a rejection at each line stretch, a ramp-up step in each slack
    /// phase); the kind's last phase misses by less.
    fn new_law<S: OdeSystem>(&mut self, core: &mut Core, sys: &S, law: u64) -> Result<(), IntegrateError<S::Error>> {
        let estimate = core.initial_step(sys, self.rtol, 8, &mut self.y_stage, &mut self.k[1])?;
        self.start_phase(law, estimate);
        self.h = self.kind.and_then(|i| self.kinds[i]).map_or(estimate, |k| k.step);
        Ok(())
    }

    fn set_lazy_dense(&mut self, lazy: bool) {
        self.lazy = lazy;
    }

    fn set_law(&mut self, law: u64) {
        // The first step is init's: Hairer's estimate unless the caller gave one.
        self.start_phase(law, self.h);
    }

    fn prepare_dense<S: OdeSystem>(&mut self, core: &mut Core, sys: &S) -> Result<(), IntegrateError<S::Error>> {
        if self.dense_ready {
            return Ok(());
        }
        let (y, k1, k13, c) = (&core.y_prev, &core.f_prev, &core.f, &mut core.counters);
        self.dense_stages(sys, c, core.t_prev, y, k1, k13, self.h_step)
    }

    fn h_next(&self) -> f64 {
        self.h
    }
}

#[cfg(test)]
mod tests {
    use super::super::testkit::*;
    use super::super::{Integrator, Method};
    use std::f64::consts::PI;

    fn dop853(rtol: f64, atol: f64, dim: usize) -> Integrator {
        Integrator::new(Method::Dop853 { rtol, h_max: f64::INFINITY, h_init: 0.0 }, vec![atol; dim])
    }

    /// Every step exactly `h` (a tolerance no step can fail).
    fn dop853_fixed(h: f64, dim: usize) -> Integrator {
        Integrator::new(Method::Dop853 { rtol: 1e30, h_max: h, h_init: h }, vec![1e30; dim])
    }

    #[test]
    fn dop853_fixed_step_is_order_8_and_so_is_its_dense_output() {
        // Oscillator over three periods, 16 … 64 steps: errors 4e-6 … 7e-11, far above
        // rounding. Measured final orders 7.86, 7.99 and dense orders (worst of θ = 0.3,
        // 0.5, 0.8) 7.90, 7.93: the 7th-order extension errs by O(h⁸) per step, like the
        // solution, so both are 8th order; a wrong coefficient costs at least one order.
        let t_end = 6.0 * PI;
        let mut finals = Vec::new();
        let mut dense = Vec::new();
        for n in [16, 32, 64] {
            let mut it = dop853_fixed(t_end / n as f64, 2);
            let (last, worst) = oscillator_errors(&mut it, t_end, &[0.3, 0.5, 0.8]);
            let c = it.counters();
            assert!(c.accepted.abs_diff(n as u64) <= 1 && c.rejected == 0, "{c:?}");
            // FSAL: one evaluation in init, 12 per step and 3 for the dense output.
            assert_eq!(c.rhs_evaluations, 1 + 15 * c.accepted);
            finals.push(last);
            dense.push(worst);
        }
        eprintln!(
            "DOP853 fixed: final {finals:?} orders {:?}; dense {dense:?} orders {:?}",
            orders(&finals),
            orders(&dense)
        );
        for p in orders(&finals) {
            assert!((p - 8.0).abs() <= 0.15, "DOP853 order {p}, errors {finals:?}");
        }
        for p in orders(&dense) {
            assert!((p - 8.0).abs() <= 0.3, "DOP853 dense order {p}, errors {dense:?}");
        }
    }

    #[test]
    fn dop853_global_error_tracks_tolerance() {
        // Kepler, e = 0.5, two periods; as for Dormand–Prince, the worst error over the
        // accepted points divided by rtol should stay roughly constant: measured 33,
        // 103, 266, 183, 263, 210, 134, 101, 76 for rtol 1e-5 … 1e-11 (spread 8.0; 302, 347,
        // 266, 199, 213, 90, 70, 87, 51 with Hairer's controller). Bound 30.
        let (mut rtols, mut errors) = (Vec::new(), Vec::new());
        for k in 0..=8 {
            let rtol = 10f64.powf(-5.0 - 0.75 * k as f64);
            let mut it = dop853(rtol, rtol, 4);
            errors.push(kepler_worst_error(&mut it));
            let c = it.counters();
            // 2 in init (f0 and the h0 heuristic), 12 per trial step, 3 per accepted one.
            assert_eq!(c.rhs_evaluations, 2 + 12 * (c.accepted + c.rejected) + 3 * c.accepted);
            rtols.push(rtol);
        }
        eprintln!("DOP853 Kepler errors {errors:?} at rtol {rtols:?}");
        assert_error_tracks_tolerance(&errors, &rtols, 30.0);
    }

    #[test]
    fn dop853_dense_output_is_as_accurate_as_the_step() {
        // The dense output against a tight solution from the step's own start (the step's
        // local error and the interpolant's together), in the error test's scaled norm.
        // Measured worst 8.23, 5.43, 10.83 tolerance units at rtol 1e-6, 1e-9, 1e-11, each
        // in a step across the pericentre whose estimate passed (θ = 0.9: the step's own
        // error); 1.19, 5.10, 6.14 with Hairer's controller, whose rejections happened to
        // place those steps elsewhere. Bound 15: the interpolant stays within a small
        // multiple of the tolerance everywhere (a wrong coefficient costs orders).
        for rtol in [1e-6, 1e-9, 1e-11] {
            let (steps, worst) = kepler_dense_error(dop853(rtol, rtol, 4), rtol, || dop853(1e-14, 1e-14, 4));
            eprintln!("DOP853 rtol {rtol}: {steps} steps, worst dense error {worst} tolerance units");
            assert!(steps > 10, "the test needs several steps per orbit");
            assert!(worst <= 15.0, "rtol {rtol}: dense error {worst} tolerance units");
        }
    }

    #[test]
    fn lazy_dense_output_is_the_eager_one_and_costs_only_where_asked() {
        // Kepler at rtol 1e-9, dense output asked in every third step only: the same steps
        // and bitwise the same dense values as the eager integrator, and three evaluations
        // fewer for each step whose dense output was not asked for.
        let e = 0.5;
        let mut eager = dop853(1e-9, 1e-9, 4);
        let mut lazy = dop853(1e-9, 1e-9, 4);
        lazy.set_lazy_dense(true);
        eager.init(&Kepler, 0.0, &kepler_exact(e, 0.0)).unwrap();
        lazy.init(&Kepler, 0.0, &kepler_exact(e, 0.0)).unwrap();
        let (mut a, mut b) = ([0.0; 4], [0.0; 4]);
        let mut skipped = 0;
        for n in 0.. {
            let r = eager.step(&Kepler, 4.0 * PI).unwrap();
            let s = lazy.step(&Kepler, 4.0 * PI).unwrap();
            assert_eq!((r.t, r.rejected), (s.t, s.rejected));
            assert_eq!(eager.y(), lazy.y());
            if n % 3 == 0 {
                lazy.prepare_dense(&Kepler).unwrap();
                lazy.prepare_dense(&Kepler).unwrap(); // the second call costs nothing
                for th in [0.2, 0.5, 0.9] {
                    let tm = r.t_prev + th * (r.t - r.t_prev);
                    eager.dense(tm, &mut a);
                    lazy.dense(tm, &mut b);
                    assert_eq!(a, b, "step {n}, θ = {th}");
                }
            } else {
                skipped += 1;
            }
            if r.t >= 4.0 * PI {
                break;
            }
        }
        let (ce, cl) = (eager.counters(), lazy.counters());
        assert!(skipped > 10, "{skipped}");
        assert_eq!(cl.rhs_evaluations + 3 * skipped, ce.rhs_evaluations);
    }

    /// y'' = −ω²y with ω switched at t = 1 (a tether going taut, ω 1 → 300, or slack,
    /// 300 → 1); integrated to t = 1 with the first law, restarted there with the second.
    struct Switched(std::cell::Cell<f64>);
    impl super::super::OdeSystem for Switched {
        type Error = std::convert::Infallible;
        fn rhs(&self, _t: f64, y: &[f64], d: &mut [f64]) -> Result<(), Self::Error> {
            d[0] = y[1];
            d[1] = -self.0.get().powi(2) * y[0];
            Ok(())
        }
    }

    /// An integrator at rtol 1e-10 run on ω = `before` to t = 1, then restarted there on
    /// ω = `after` (with the new-law bound when `bound`), and its first step after.
    fn switch(before: f64, after: f64, bound: bool) -> (Integrator, Switched, super::super::StepReport) {
        let sys = Switched(std::cell::Cell::new(before));
        let mut it = dop853(1e-10, 1e-10, 2);
        it.init(&sys, 0.0, &[1.0, 0.0]).unwrap();
        while it.t() < 1.0 {
            it.step(&sys, 1.0).unwrap();
        }
        sys.0.set(after);
        let y = it.y().to_vec();
        it.restart(&sys, 1.0, &y).unwrap();
        if bound {
            it.new_law(&sys, 1).unwrap();
        }
        let r = it.step(&sys, 20.0).unwrap();
        (it, sys, r)
    }

    #[test]
    fn a_restart_on_a_new_law_bounds_the_step_by_the_new_law() {
        // ω 1 → 300 at t = 1 (a tether going taut): the step in use (0.36 at rtol 1e-10) is
        // far too long for the new law. Measured: without the bound 3 trials are rejected (5
        // when a rejection cut the step by at most 3, Hairer's factor; with 10 the estimate's
        // prediction is taken sooner), 12 evaluations lost each; with it the first step
        // (2.2e-5, Hairer's guess for the new law) passes and the ramp-up takes the next
        // ones up to the new law's scale.
        for bound in [false, true] {
            let (_, _, r) = switch(1.0, 300.0, bound);
            eprintln!("bound {bound}: first step after {:.3e}, {} rejected", r.t - r.t_prev, r.rejected);
            if bound {
                assert_eq!(r.rejected, 0, "{r:?}");
            } else {
                assert!((2..=3).contains(&r.rejected), "the case must need the bound: {r:?}");
            }
        }
    }

    #[test]
    fn after_a_restart_on_a_new_law_the_step_starts_from_its_estimate_and_grows_as_asked() {
        // ω 300 → 1 at t = 1 (a tether going slack): the taut law's step in use, 5.3e-4, is
        // 660 times short of the new law's scale at rtol 1e-10, 0.35. Measured: the first
        // step is Hairer's estimate for the new law, 3.4e-3, the next ones 8.6e-2 (grown 25
        // times, past Hairer's cap of 6) and 0.334: at the scale in 3 steps. Kept (the
        // restart without `new_law`, as a new-law restart did before): 5.3e-4 grown 6.8,
        // 6.8, 13.8 times (7.5, 6, 6 with Hairer's cap), the scale in 4 steps. Bounds: the
        // first step at least twice the kept one, its growth more than 6, the scale (0.3)
        // within 3 steps, no rejection.
        let steps = |bound: bool| {
            let (mut it, sys, first) = switch(300.0, 1.0, bound);
            let mut h = vec![first.t - first.t_prev];
            while *h.last().unwrap() < 0.3 && h.len() < 10 {
                let r = it.step(&sys, 20.0).unwrap();
                h.push(r.t - r.t_prev);
            }
            let shown: Vec<String> = h.iter().map(|x| format!("{x:.3e}")).collect();
            eprintln!("new law {bound}: steps {shown:?}, {} rejected", it.counters().rejected);
            (h, it.counters().rejected)
        };
        let (kept, _) = steps(false);
        let (h, rejected) = steps(true);
        assert!(h[0] >= 2.0 * kept[0] && h[1] > 6.0 * h[0], "{h:?} against {kept:?}");
        assert!(h.len() <= 3 && rejected == 0, "{h:?}, {rejected} rejected");
    }

    /// Laws switched ω = 1, 300, 1, 300, 1 at t = 1, 1.2, 2, 2.2 (to 3), each a restart on a
    /// new law keyed by ω when `remember`, by the visit otherwise (no law met twice, the
    /// behaviour before laws were remembered). Per visit: evaluations, rejections, first step.
    fn visits(remember: bool) -> Vec<(u64, u64, f64)> {
        let key = |visit: usize, omega: f64| if remember { omega as u64 } else { 100 + visit as u64 };
        switched_visits(&[1.0, 300.0, 1.0, 300.0, 1.0], &[1.0, 1.2, 2.0, 2.2, 3.0], key)
    }

    /// Laws switched to ω = `laws[v]` until `ends[v]`, the law of visit v keyed `key(v, ω)`
    /// (visit 0 from init); per visit: evaluations, rejections, first step.
    fn switched_visits(laws: &[f64], ends: &[f64], key: impl Fn(usize, f64) -> u64) -> Vec<(u64, u64, f64)> {
        let sys = Switched(std::cell::Cell::new(laws[0]));
        let mut it = dop853(1e-10, 1e-10, 2);
        it.init(&sys, 0.0, &[1.0, 0.0]).unwrap();
        it.set_law(key(0, laws[0]));
        let mut out = Vec::new();
        for (visit, (&omega, &end)) in laws.iter().zip(ends).enumerate() {
            let c0 = it.counters();
            if visit > 0 {
                sys.0.set(omega);
                let (t, y) = (it.t(), it.y().to_vec());
                it.restart(&sys, t, &y).unwrap();
                it.new_law(&sys, key(visit, omega)).unwrap();
            }
            let first = it.step(&sys, end).unwrap();
            while it.t() < end {
                it.step(&sys, end).unwrap();
            }
            let c = it.counters();
            out.push((c.rhs_evaluations - c0.rhs_evaluations, c.rejected - c0.rejected, first.t - first.t_prev));
        }
        out
    }

    #[test]
    fn a_law_met_again_starts_from_the_step_it_settled_at() {
        // Measured (evaluations, first step) per visit, remembered / not: 60, 2807 either
        // way for the first visits (nothing is known of a law before it is met), then ω = 1
        // 47 (0.36, the step it settled at) / 62 (0.021, Hairer's estimate, ramping up), ω =
        // 300 2867 (4.0e-4) / 2897 (1.6e-5), ω = 1 47 (0.33) / 62 (0.015); no rejection.
        // Bounds: the first visits the same, each later one fewer evaluations, no rejection.
        let (with, without) = (visits(true), visits(false));
        eprintln!("remembered {with:?}\nnot        {without:?}");
        assert_eq!(with[..2], without[..2]);
        for v in 2..5 {
            assert!(with[v].0 < without[v].0 && with[v].1 == 0, "visit {v}: {:?} against {:?}", with[v], without[v]);
        }
    }

    #[test]
    fn two_kinds_of_phase_of_one_law_are_told_apart_by_the_estimate() {
        // One key for ω = 300 and ω = 1500 (a taut tether's two kinds of phase on the snatch
        // cycles), another for ω = 1, alternating. A single memory per key would start each
        // 1500 phase from the 300 phase's step (rejected) and each 300 phase from 1500's
        // (short). Measured: the first 1500 phase starts from 300's 4.0e-4, is rejected once
        // and settles at 2.2e-4 (a new kind); the next 300 and 1500 phases start from 4.0e-4
        // and 2.2e-4, no rejection. Bounds: the first 1500 phase misses, the later ones not.
        let laws = [1.0, 300.0, 1.0, 1500.0, 1.0, 300.0, 1.0, 1500.0, 1.0];
        let ends = [1.0, 1.1, 2.0, 2.1, 3.0, 3.1, 4.0, 4.1, 5.0];
        let v = switched_visits(&laws, &ends, |_, omega| if omega > 1.0 { 2 } else { 1 });
        eprintln!("{v:?}");
        assert!(v[3].1 >= 1, "the first 1500 phase must miss: {v:?}");
        assert!(v[5].1 == 0 && v[7].1 == 0, "{v:?}");
    }

    #[test]
    fn the_step_grows_on_the_larger_of_its_last_two_estimates() {
        // Kepler, e = 0.9, ten periods at rtol 1e-6 … 1e-12: DOP853's estimate (the 5th-order
        // error squared over the 3rd-order one) dips by 10–100 in one step, and a step grown
        // on such a dip is rejected next. Measured rejections (evaluations) at the four
        // tolerances: 78 (4868), 169 (8330), 284 (13910), 124 (19100), 655 in all; growing on
        // this estimate alone (Hairer's controller, as before): 101 (5129), 182 (8396), 299
        // (14015), 151 (19229), 733. Bound 700 in all.
        let e = 0.9;
        let mut rejected = 0;
        for rtol in [1e-6, 1e-8, 1e-10, 1e-12] {
            let mut it = dop853(rtol, rtol, 4);
            it.init(&Kepler, 0.0, &kepler_exact(e, 0.0)).unwrap();
            run(&mut it, &Kepler, 20.0 * PI, |_, _| {});
            let c = it.counters();
            eprintln!("rtol {rtol:e}: {} rejected, {} evaluations", c.rejected, c.rhs_evaluations);
            rejected += c.rejected;
        }
        assert!(rejected <= 700, "{rejected} rejections");
    }

    #[test]
    fn on_the_oscillator_at_rtol_1e_10_dop853_takes_4_times_fewer_evaluations() {
        // The ceiling of the verification cases' ratio (tests/integrators.rs): an oscillation
        // (a taut tether's) over 20 periods, no events, at rtol 1e-10. Measured: DOP853 357
        // steps of 0.35 against Dormand–Prince's 3103 of 0.040 (8.7 times longer), 4286 against
        // 18620 evaluations (4.34 times fewer) when no dense output is read, 3.48 when it is in
        // every step (15 evaluations a step); 3.05 / 2.44 at rtol 1e-8, 6.19 / 4.95 at 1e-12.
        let t_end = 40.0 * PI;
        let count = |mut it: Integrator, lazy: bool| {
            it.set_lazy_dense(lazy);
            it.init(&Oscillator, 0.0, &[1.0, 0.0]).unwrap();
            run(&mut it, &Oscillator, t_end, |_, _| {});
            it.counters().rhs_evaluations as f64
        };
        let a = count(dp5(1e-10, 1e-10, 2), false);
        let (lazy, eager) = (a / count(dop853(1e-10, 1e-10, 2), true), a / count(dop853(1e-10, 1e-10, 2), false));
        eprintln!(
            "oscillator, rtol 1e-10: {lazy:.2} times fewer evaluations (dense output read in every step: {eager:.2})"
        );
        assert!((4.0..4.7).contains(&lazy) && (3.2..3.8).contains(&eager), "{lazy} {eager}");
    }

    #[test]
    fn dop853_takes_far_fewer_evaluations_than_dopri5_at_tight_tolerances() {
        // Kepler, e = 0.5, two periods at rtol 1e-10. Measured: DOP853 1370 evaluations
        // (error 9.6e-9), DOPRI5 2162 (error 3.9e-8): 1.6 times fewer for a quarter of the
        // error. Bound 1.5 times.
        let e = 0.5;
        let t_end = 4.0 * PI;
        let count = |mut it: Integrator| {
            it.init(&Kepler, 0.0, &kepler_exact(e, 0.0)).unwrap();
            run(&mut it, &Kepler, t_end, |_, _| {});
            (it.counters().rhs_evaluations, max_diff(it.y(), &kepler_exact(e, t_end)))
        };
        let (n8, e8) = count(dop853(1e-10, 1e-10, 4));
        let (n5, e5) = count(dp5(1e-10, 1e-10, 4));
        eprintln!("rtol 1e-10: DOP853 {n8} evaluations (error {e8:e}), DOPRI5 {n5} (error {e5:e})");
        assert!(3 * n8 <= 2 * n5 && e8 < e5, "DOP853 {n8} evaluations against DOPRI5 {n5}");
    }
}
