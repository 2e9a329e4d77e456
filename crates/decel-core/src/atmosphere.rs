//! The 1962 U.S. Standard Atmosphere [RHO, VS], from −5 km to 90 km geometric altitude.
//!
//! Conventions (model.md section 5):
//!
//! - Input is the geometric altitude Z above mean sea level, in metres. It is converted
//!   to geopotential altitude H = r0·Z/(r0 + Z) with the standard's own radius
//!   r0 = 6 356 766 m ([`R0_EARTH_STD`]), which is *not* the report's Earth radius used
//!   for gravity ([`EARTH_RADIUS_REPORT`]).
//! - Up to 90 km geometric (H = 88.743 km) the 1962 standard defines the temperature as
//!   piecewise linear in H (molecular-scale temperature equals kinetic temperature
//!   there, the molecular weight being constant). The layers, in geopotential km and
//!   K/km: 0–11 −6.5, 11–20 0, 20–32 +1.0, 32–47 +2.8, 47–52 0, 52–61 −2.0, 61–79 −4.0,
//!   79–88.743 0. Above 90 km the standard switches to segments linear in geometric
//!   altitude; that region is not supported. Below sea level the first layer is
//!   extended down to −5 km.
//! - Below 51 km the 1962 and 1976 standards coincide; above, they differ (the 1976
//!   mesosphere is warmer), so this is not a 1976 atmosphere.
//! - Pressure follows from the hydrostatic equation integrated exactly per layer:
//!   exponential in an isothermal layer, a power law otherwise. The layer-base values
//!   are precomputed constants (checked against the chain of layer formulas by a unit
//!   test), so an evaluation costs one `exp` or `powf` and does not allocate.
//! - Density from the perfect-gas law with R = R*/M0 = 8314.32/28.9644 J/(kg K), speed
//!   of sound a = √(γ R T) with γ = 1.4.

use crate::math;

/// Earth radius of the standard, used only for the geopotential conversion, m.
pub const R0_EARTH_STD: f64 = 6_356_766.0;
/// Sea-level standard density [RHOOO], kg/m³; the reference of the density ratio σ.
pub const RHO_SEA_LEVEL: f64 = 1.225;
/// Standard acceleration of gravity, m/s² (also the standard's g0' in m²/(s² m')).
pub const G0: f64 = 9.80665;
/// The report's Earth radius, 20 926 435 ft, in m; used for gravity, not for geopotential.
pub const EARTH_RADIUS_REPORT: f64 = 20_926_435.0 * 0.3048;
/// Sea-level temperature, K.
pub const T_SEA_LEVEL: f64 = 288.15;
/// Sea-level pressure, Pa.
pub const P_SEA_LEVEL: f64 = 101_325.0;
/// Gas constant of air, R*/M0 with the 1962 values R* = 8314.32 J/(kmol K) and
/// M0 = 28.9644 kg/kmol (= 287.053 J/(kg K)).
pub const R_AIR: f64 = 8314.32 / 28.9644;
/// Ratio of specific heats of air.
pub const GAMMA_AIR: f64 = 1.4;
/// Lowest geometric altitude supported, m.
pub const MIN_ALTITUDE: f64 = -5_000.0;
/// Highest geometric altitude supported, m (where the 1962 standard leaves the
/// geopotential layers).
pub const MAX_ALTITUDE: f64 = 90_000.0;

/// Air properties at one altitude.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct AirState {
    /// Temperature, K.
    pub temperature: f64,
    /// Pressure, Pa.
    pub pressure: f64,
    /// Density, kg/m³.
    pub density: f64,
    /// Speed of sound, m/s.
    pub speed_of_sound: f64,
    /// The layer's g0/R + L, K/m', for [`density_gradient`]: read here, not searched for
    /// again from a second geopotential altitude (a division and the layer search).
    hydrostatic: f64,
}

impl AirState {
    /// Density ratio σ = ρ / ρ0 with ρ0 = [`RHO_SEA_LEVEL`] (the report's RHOOO, not the
    /// computed sea-level density, which differs from 1.225 by 7e-7 relative).
    #[inline]
    pub fn density_ratio(&self) -> f64 {
        self.density / RHO_SEA_LEVEL
    }
}

/// One layer of the standard: base geopotential altitude (m'), lapse rate (K/m'),
/// base temperature (K) and base pressure (Pa), with the factors its formulas use, computed
/// once at compile time so that an evaluation has no division but the geopotential's and
/// the density's.
#[derive(Clone, Copy, Debug)]
struct Layer {
    h_base: f64,
    lapse: f64,
    t_base: f64,
    p_base: f64,
    /// The power law's exponent −g0/(R·L) (0 in an isothermal layer).
    power: f64,
    /// L/Tb, 1/m': T/Tb = 1 + (L/Tb)·(H − Hb), no division on the way to the pressure.
    lapse_rel: f64,
    /// −g0/(R·Tb), 1/m': the isothermal exponent's factor.
    iso_rate: f64,
    /// g0/R + L, K/m': −(dρ/dH)/ρ = (g0/R + L)/T.
    hydrostatic: f64,
}

const fn layer(h_base: f64, lapse: f64, t_base: f64, p_base: f64) -> Layer {
    let power = if lapse == 0.0 { 0.0 } else { -G0 / (R_AIR * lapse) };
    Layer {
        h_base,
        lapse,
        t_base,
        p_base,
        power,
        lapse_rel: lapse / t_base,
        iso_rate: -G0 / (R_AIR * t_base),
        hydrostatic: G0 / R_AIR + lapse,
    }
}

/// The eight layers below 90 km. Base temperatures are the standard's defined values;
/// base pressures were computed once from sea level with the layer formulas below (in
/// f64), and the test `layer_bases_match_the_hydrostatic_chain` recomputes them.
#[rustfmt::skip]
const LAYERS: [Layer; 8] = [
    layer(0.0, -0.0065, 288.15, 101_325.0),
    layer(11_000.0, 0.0, 216.65, 22_632.063_973_462_922),
    layer(20_000.0, 0.001, 216.65, 5_474.888_669_677_776),
    layer(32_000.0, 0.0028, 228.65, 868.018_684_755_228_6),
    layer(47_000.0, 0.0, 270.65, 110.906_305_554_966_02),
    layer(52_000.0, -0.002, 270.65, 59.000_940_774_628_96),
    layer(61_000.0, -0.004, 252.65, 18.210_073_740_558_613),
    layer(79_000.0, 0.0, 180.65, 1.037_711_753_931_311_2),
];

/// Geopotential altitude H (m') from geometric altitude Z (m), with the standard's r0.
#[inline]
pub fn geopotential_altitude(geometric_altitude_m: f64) -> f64 {
    R0_EARTH_STD * geometric_altitude_m / (R0_EARTH_STD + geometric_altitude_m)
}

/// Temperature and pressure from layer `layer`'s formulas at geopotential altitude `h`
/// (not limited to the layer, so the tests can check continuity at its top).
#[inline(always)]
fn layer_t_p(layer: &Layer, h: f64) -> (f64, f64) {
    let dh = h - layer.h_base;
    if layer.lapse == 0.0 {
        let p = layer.p_base * math::exp(layer.iso_rate * dh);
        (layer.t_base, p)
    } else {
        let t = layer.t_base + layer.lapse * dh;
        // (T/Tb)^k as exp(k ln(T/Tb)): |k ln(T/Tb)| < 2 over the model's range, so this is
        // within a few ulps of powf at half its cost. T/Tb as 1 + (L/Tb)·dh: as accurate
        // as the quotient (T itself is rounded), without a division in the chain.
        let p = layer.p_base * math::exp(layer.power * math::ln(layer.lapse_rel * dh + 1.0));
        (t, p)
    }
}

/// The 1962 U.S. Standard Atmosphere at a geometric altitude in metres.
///
/// Returns `None` outside [`MIN_ALTITUDE`, `MAX_ALTITUDE`] (−5 km to 90 km) or for a
/// NaN altitude: the caller decides what leaving the atmosphere means.
#[inline(always)]
pub fn us1962(geometric_altitude_m: f64) -> Option<AirState> {
    // Written so that NaN also fails the test.
    if !(MIN_ALTITUDE..=MAX_ALTITUDE).contains(&geometric_altitude_m) {
        return None;
    }
    let h = geopotential_altitude(geometric_altitude_m);
    let layer = layer_at(h);
    let (temperature, pressure) = layer_t_p(layer, h);
    Some(AirState {
        temperature,
        pressure,
        density: pressure / (R_AIR * temperature),
        speed_of_sound: (GAMMA_AIR * R_AIR * temperature).sqrt(),
        hydrostatic: layer.hydrostatic,
    })
}

/// The highest layer whose base is at or below geopotential altitude `h` (layer 0 also
/// covers h < 0), searched from the ground up, where flights are.
#[inline]
fn layer_at(h: f64) -> &'static Layer {
    let mut k = 0;
    while k + 1 < LAYERS.len() && h >= LAYERS[k + 1].h_base {
        k += 1;
    }
    &LAYERS[k]
}

/// dρ/dZ, kg/m⁴, at a geometric altitude inside the model's range, from the hydrostatic
/// equation of the layer: dρ/dH = −ρ (g0/R + L)/T, and dH/dZ = (r0/(r0 + Z))². `air` is
/// [`us1962`] at that altitude (it carries its layer's g0/R + L).
#[inline]
pub fn density_gradient(geometric_altitude_m: f64, air: &AirState) -> f64 {
    let k = R0_EARTH_STD / (R0_EARTH_STD + geometric_altitude_m);
    -air.density * (air.hydrostatic / air.temperature) * (k * k)
}

/// Gravity at a geometric altitude, m/s²: g0·(Re/(Re + h))² with the report's Earth
/// radius [`EARTH_RADIUS_REPORT`]. Acts along −Z (flat Earth, model.md section 4).
#[inline]
pub fn gravity(geometric_altitude_m: f64) -> f64 {
    let k = EARTH_RADIUS_REPORT / (EARTH_RADIUS_REPORT + geometric_altitude_m);
    G0 * k * k
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Geometric altitude of a geopotential altitude (the inverse of the conversion).
    fn geometric_of(h: f64) -> f64 {
        R0_EARTH_STD * h / (R0_EARTH_STD - h)
    }

    /// A tabulated value and the unit of its last printed digit.
    type Printed = Option<(f64, f64)>;

    struct Row {
        z: f64,
        t: Printed,
        p: Printed,
        rho: Printed,
        a: Printed,
    }

    fn check(what: &str, z: f64, got: f64, want: Printed) {
        if let Some((v, unit)) = want {
            // Two units in the last printed digit: half a unit is the print's rounding,
            // the rest covers the tables' own arithmetic (the 1962 six-digit base
            // pressures differ from a recomputation with the standard's defining
            // constants by up to 1.2e-5 relative, e.g. 110.9050 vs 110.9063 Pa at
            // 47 km', so for those the 2e-5 relative floor applies instead).
            let tol = (2.0 * unit).max(2e-5 * v.abs());
            assert!((got - v).abs() <= tol, "{what} at Z = {z} m: got {got}, table {v}, tolerance {tol}");
        }
    }

    #[test]
    fn matches_the_standard_tables() {
        let s = |v: f64, u: f64| Some((v, u));
        #[rustfmt::skip]
        let rows = [
            // 1976 tables (identical to 1962 below 51 km), geometric altitudes.
            Row { z: -5000.0, t: s(320.676, 1e-3), p: s(1.7776e5, 10.0), rho: s(1.9311, 1e-4), a: s(358.99, 1e-2) },
            Row { z: 0.0, t: s(288.150, 1e-3), p: s(101_325.0, 1.0), rho: s(1.2250, 1e-4), a: s(340.29, 1e-2) },
            Row { z: 1000.0, t: s(281.651, 1e-3), p: s(8.9876e4, 1.0e1), rho: None, a: None },
            Row { z: 5000.0, t: s(255.676, 1e-3), p: s(5.4048e4, 10.0), rho: s(7.3643e-1, 1e-5), a: s(320.55, 1e-2) },
            Row { z: 11_000.0, t: s(216.774, 1e-3), p: s(2.2699e4, 10.0), rho: None, a: None },
            Row { z: 15_000.0, t: s(216.650, 1e-3), p: s(1.2111e4, 1.0), rho: s(1.9476e-1, 1e-5), a: s(295.07, 1e-2) },
            Row { z: 20_000.0, t: s(216.650, 1e-3), p: s(5.5293e3, 0.1), rho: None, a: None },
            Row { z: 25_000.0, t: s(221.552, 1e-3), p: s(2.5492e3, 0.1), rho: s(4.0084e-2, 1e-6), a: s(298.39, 1e-2) },
            Row { z: 32_000.0, t: s(228.490, 1e-3), p: s(8.8906e2, 1e-2), rho: None, a: None },
            Row { z: 40_000.0, t: s(250.350, 1e-3), p: s(2.8714e2, 1e-2), rho: s(3.9957e-3, 1e-7), a: s(317.19, 1e-2) },
            Row { z: 47_000.0, t: s(269.684, 1e-3), p: s(1.1585e2, 1e-2), rho: None, a: None },
            Row { z: 50_000.0, t: s(270.650, 1e-3), p: s(7.9779e1, 1e-3), rho: s(1.0269e-3, 1e-7), a: s(329.80, 1e-2) },
            // 1962 tables (Table I: p in mb converted to Pa; Table III: sound speed).
            Row { z: 500.0, t: s(284.900, 1e-3), p: s(95_461.2, 0.1), rho: s(1.1673, 1e-4), a: s(338.37, 1e-2) },
            Row { z: 1000.0, t: None, p: s(89_876.2, 0.1), rho: s(1.1117, 1e-4), a: None },
            Row { z: 10_000.0, t: s(223.252, 1e-3), p: s(26_499.9, 0.1), rho: s(4.1351e-1, 1e-5), a: s(299.532, 1e-3) },
            Row { z: 24_000.0, t: None, p: None, rho: None, a: s(297.72, 1e-2) },
            Row { z: 41_000.0, t: None, p: None, rho: None, a: s(318.936, 1e-3) },
            Row { z: 50_000.0, t: None, p: None, rho: None, a: s(329.799, 1e-3) },
            // 1962 layer bases, at their geopotential altitudes.
            Row { z: geometric_of(11_000.0), t: s(216.650, 1e-3), p: s(22_632.0, 1.0), rho: s(3.6392e-1, 1e-5), a: None },
            Row { z: geometric_of(20_000.0), t: s(216.650, 1e-3), p: s(5_474.9, 0.1), rho: s(8.8035e-2, 1e-6), a: None },
            Row { z: geometric_of(32_000.0), t: s(228.650, 1e-3), p: s(868.014, 1e-3), rho: s(1.3225e-2, 1e-6), a: None },
            Row { z: geometric_of(47_000.0), t: s(270.650, 1e-3), p: s(110.9050, 1e-4), rho: s(1.4275e-3, 1e-7), a: None },
            Row { z: geometric_of(52_000.0), t: s(270.650, 1e-3), p: s(59.0005, 1e-4), rho: s(7.5943e-4, 1e-8), a: None },
            Row { z: geometric_of(61_000.0), t: s(252.650, 1e-3), p: s(18.2099, 1e-4), rho: s(2.5109e-4, 1e-8), a: None },
            Row { z: geometric_of(79_000.0), t: s(180.650, 1e-3), p: s(1.0377, 1e-4), rho: s(2.001e-5, 1e-8), a: None },
            // 1962 above 51 km, where it differs from 1976. The quoted 77 km temperature
            // (192.340 K) is left out: T is linear in H between the 61 and 79 km' bases,
            // which are reproduced exactly, and that line gives 192.336 K at 77 km, so
            // the quoted figure is 4 units off in its last digit (2e-5 relative);
            // its pressure and density agree.
            Row { z: 67_000.0, t: None, p: None, rho: None, a: s(304.979, 1e-3) },
            Row { z: 77_000.0, t: None, p: s(1.7725, 1e-4), rho: s(3.210e-5, 1e-8), a: None },
            Row { z: 86_000.0, t: s(180.65, 1e-2), p: s(0.34313, 1e-5), rho: s(6.617e-6, 1e-9), a: None },
            Row { z: 89_000.0, t: None, p: None, rho: None, a: s(269.44, 1e-2) },
            Row { z: 90_000.0, t: s(180.650, 1e-3), p: s(0.16438, 1e-5), rho: s(3.170e-6, 1e-9), a: None },
        ];
        for r in &rows {
            let air = us1962(r.z).expect("inside the range");
            check("temperature", r.z, air.temperature, r.t);
            check("pressure", r.z, air.pressure, r.p);
            check("density", r.z, air.density, r.rho);
            check("speed of sound", r.z, air.speed_of_sound, r.a);
        }
    }

    #[test]
    fn layer_bases_match_the_hydrostatic_chain() {
        // Each layer's formulas at its top give the next layer's base (continuity at
        // every boundary). 1e-13 relative: a few ulps from one exp or powf per layer
        // and from the 17-digit constants.
        for k in 0..LAYERS.len() - 1 {
            let (t, p) = layer_t_p(&LAYERS[k], LAYERS[k + 1].h_base);
            let next = &LAYERS[k + 1];
            assert!((t - next.t_base).abs() <= 1e-13 * next.t_base, "T at base {k}+1");
            assert!((p - next.p_base).abs() <= 1e-13 * next.p_base, "p at base {k}+1");
        }
        assert_eq!(LAYERS[0].t_base, T_SEA_LEVEL);
        assert_eq!(LAYERS[0].p_base, P_SEA_LEVEL);
    }

    #[test]
    fn continuous_across_boundaries_seen_from_outside() {
        // 1 mm either side of each boundary. Across 2 mm the smooth profile changes p
        // and ρ by at most g/(R T)·2e-3 ≈ 4e-7 relative (T ≥ 180 K) and T by
        // 6.5e-3·2e-3 K; a jump between layers would be far larger. Tolerance 1e-6.
        for layer in &LAYERS[1..] {
            let z = geometric_of(layer.h_base);
            let below = us1962(z - 1e-3).unwrap();
            let above = us1962(z + 1e-3).unwrap();
            let rel = |a: f64, b: f64| ((a - b) / b).abs();
            assert!(rel(below.temperature, above.temperature) < 1e-6, "T at {z}");
            assert!(rel(below.pressure, above.pressure) < 1e-6, "p at {z}");
            assert!(rel(below.density, above.density) < 1e-6, "rho at {z}");
        }
    }

    #[test]
    fn pressure_decreases_monotonically() {
        // Every 10 m over the whole range: strictly decreasing (exact comparison; the
        // smallest step, 10 m near 90 km, lowers p by 1.9e-3 relative).
        let mut prev = f64::INFINITY;
        let mut z = MIN_ALTITUDE;
        while z <= MAX_ALTITUDE {
            let p = us1962(z).unwrap().pressure;
            assert!(p < prev, "pressure not decreasing at {z} m");
            prev = p;
            z += 10.0;
        }
    }

    #[test]
    fn agrees_with_independent_hydrostatic_integration() {
        // Independent check of the closed forms (and of the geopotential conversion):
        // RK4 on dp/dZ = −p g(Z)/(R T(Z)) in geometric altitude, with g(Z) =
        // g0 (r0/(r0+Z))² and T written afresh here from the layer definition.
        // Steps end exactly on layer boundaries (T has kinks there); 1 m steps give a
        // local error ~(h/H_scale)^5 per step, so the global error is far below the
        // tolerance of 1e-9 relative, which is set by accumulated rounding over
        // ~1e5 steps.
        let bases_h = [0.0, 11e3, 20e3, 32e3, 47e3, 52e3, 61e3, 79e3];
        let lapses = [-6.5e-3, 0.0, 1e-3, 2.8e-3, 0.0, -2e-3, -4e-3, 0.0];
        let temp = |z: f64| {
            let h = R0_EARTH_STD * z / (R0_EARTH_STD + z);
            let mut t = 288.15;
            for k in 0..8 {
                let top = if k + 1 < 8 { bases_h[k + 1] } else { f64::INFINITY };
                if h <= top {
                    return t + lapses[k] * (h - bases_h[k]);
                }
                t += lapses[k] * (top - bases_h[k]);
            }
            unreachable!()
        };
        let f = |z: f64, p: f64| {
            let g = G0 * (R0_EARTH_STD / (R0_EARTH_STD + z)).powi(2);
            -p * g / (R_AIR * temp(z))
        };
        // Segment ends: layer boundaries (geometric) and check altitudes.
        let mut marks: Vec<f64> = bases_h[1..].iter().map(|&h| geometric_of(h)).collect();
        let checks = [5e3, 25e3, 40e3, 55e3, 60e3, 65e3, 70e3, 75e3, 80e3, 85e3, 90e3];
        marks.extend_from_slice(&checks);
        marks.sort_by(|a, b| a.partial_cmp(b).unwrap());
        let (mut z, mut p) = (0.0_f64, P_SEA_LEVEL);
        for &end in &marks {
            let n = ((end - z) / 1.0).ceil().max(1.0) as usize;
            let h = (end - z) / n as f64;
            for _ in 0..n {
                let k1 = f(z, p);
                let k2 = f(z + h / 2.0, p + h / 2.0 * k1);
                let k3 = f(z + h / 2.0, p + h / 2.0 * k2);
                let k4 = f(z + h, p + h * k3);
                p += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
                z += h;
            }
            z = end;
            let air = us1962(end).unwrap();
            assert!(((air.pressure - p) / p).abs() < 1e-9, "Z = {end}: closed form {}, integrated {p}", air.pressure);
            assert!((air.temperature - temp(end)).abs() < 1e-9);
        }
    }

    #[test]
    fn range_limits() {
        assert!(us1962(MIN_ALTITUDE).is_some());
        assert!(us1962(MAX_ALTITUDE).is_some());
        assert!(us1962(MIN_ALTITUDE - 1e-6).is_none());
        assert!(us1962(MAX_ALTITUDE + 1e-6).is_none());
        assert!(us1962(f64::NAN).is_none());
        // Below sea level the first layer continues: warmer and denser than sea level.
        let low = us1962(-1000.0).unwrap();
        assert!(low.temperature > T_SEA_LEVEL && low.pressure > P_SEA_LEVEL);
    }

    #[test]
    fn density_ratio_and_sea_level() {
        // The computed sea-level density is 1.2249992 kg/m³; σ uses the report's 1.225,
        // so σ(0) = 1 within 1e-6.
        let sl = us1962(0.0).unwrap();
        assert!((sl.density_ratio() - 1.0).abs() < 1e-6);
        assert_eq!(sl.density_ratio(), sl.density / 1.225);
        // R_AIR is the 1962 value 287.053 to its printed digits (exact ratio 287.05307).
        assert!((R_AIR - 287.053).abs() < 1e-4);
    }

    #[test]
    fn gravity_law() {
        // Exact at sea level; at 100 km the inverse square gives
        // 9.80665·(6378377.388/6478377.388)² = 9.506236 m/s² (computed separately;
        // 1e-6 covers its last printed digit).
        assert_eq!(gravity(0.0), G0);
        assert!((gravity(100_000.0) - 9.506236).abs() < 1e-6);
        // 20 926 435 ft × 0.3048 m/ft exactly; 1e-6 m is rounding of the product.
        assert!((EARTH_RADIUS_REPORT - 6_378_377.388).abs() < 1e-6);
    }

    #[test]
    fn density_gradient_matches_a_central_difference() {
        // Inside each layer (away from its boundaries, where dρ/dz jumps), a ±0.1 m central
        // difference agrees to better than 1e-6 relative (truncation ~1e-10, rounding ~1e-9).
        for z in [500.0, 5_000.0, 15_000.0, 25_000.0, 40_000.0, 50_000.0, 56_000.0, 70_000.0, 85_000.0] {
            let air = us1962(z).unwrap();
            let h = 0.1;
            let fd = (us1962(z + h).unwrap().density - us1962(z - h).unwrap().density) / (2.0 * h);
            let g = density_gradient(z, &air);
            assert!((g / fd - 1.0).abs() < 1e-6, "z = {z}: {g:e} vs {fd:e}");
        }
    }
}
