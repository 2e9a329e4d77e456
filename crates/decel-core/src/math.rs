//! decel's own `atan2`: the aerodynamic angles of attack and roll come from it, one
//! function wherever they are computed (the derivative, the rows, the evaluations).
//!
//! Why: glibc's atan2 (a multi-stage algorithm behind an errno wrapper) costs some 95
//! instructions a call at the sample's start and 165 on its path, and the derivative
//! makes two. This one inlines: one division, no call, and the same bits on every
//! platform (glibc, macOS and musl differ). decel keeps the platform's `exp` and `ln`:
//! its own (table-driven, 0.51 ulp) made the derivative slower, glibc's FMA variants
//! having the shorter latency (model.md section 10, "Elementary functions").
//!
//! Accuracy: below one ulp (0.65 at most against 50-digit mpmath) over all finite
//! arguments, special cases as C99's atan2 (tests: within an ulp of std on millions of
//! deterministic arguments, and equal to it in nearly all). Algorithm: t = min(|x|, |y|)
//! / max(|x|, |y|) in [0, 1], carried as t + t_lo (a Dekker product gives the quotient's
//! rounding error); atan t by its Taylor series at 0 for t < 5/64 and at the nearest
//! c = i/32 (|t − c| ≤ 1/64) otherwise, whose coefficients (atan c as a leading double
//! and the rest) were computed with 60-digit mpmath (`mp.taylor(mp.atan, c, 9)`, each
//! rounded to nearest; the truncation is below 2⁻⁶⁰ relative); then
//! atan2 = ±(B ± atan t) with B = 0, π/2 or π by the quadrant, B + lead summed with its
//! rounding error kept before the last rounding.

/// π and π/2 as the nearest double and the rest.
const PI_HI: f64 = f64::from_bits(0x400921fb54442d18);
const PI_LO: f64 = f64::from_bits(0x3ca1a62633145c07);
const PIO2_HI: f64 = f64::from_bits(0x3ff921fb54442d18);
const PIO2_LO: f64 = f64::from_bits(0x3c91a62633145c07);
/// 3π/4, the nearest double.
const THREE_PI_4: f64 = f64::from_bits(0x4002d97c7f3321d2);
/// 1.5·2⁵²: adding it rounds a double below 2⁵¹ in magnitude to an integer (to nearest).
const SHIFT: f64 = 6_755_399_441_055_744.0;

/// The angle of (x, y) from the +x axis in (−π, π], as C99's atan2(y, x): below one ulp;
/// atan2(±0, +0 or x > 0) = ±0, atan2(±0, −0 or x < 0) = ±π, ±π/2 on the y axis, ±π/4
/// and ±3π/4 for infinite pairs, NaN for a NaN argument.
#[inline(always)]
pub fn atan2(y: f64, x: f64) -> f64 {
    // Both magnitudes in [2⁻⁵⁰⁰, 2⁵⁰⁰): 1/den and the Dekker product stay normal.
    let (ex, ey) = ((x.to_bits() >> 52) & 0x7ff, (y.to_bits() >> 52) & 0x7ff);
    if ex.wrapping_sub(1023 - 500) < 1000 && ey.wrapping_sub(1023 - 500) < 1000 {
        atan2_normal(y, x)
    } else if y == 0.0 && !x.is_nan() {
        // On the x axis (a cross flow of zero): inline, as it is common.
        (if x.is_sign_negative() { PI_HI } else { 0.0 }).copysign(y)
    } else {
        atan2_special(y, x)
    }
}

/// atan2 for finite, nonzero arguments whose quotient's Dekker product stays normal.
#[inline(always)]
fn atan2_normal(y: f64, x: f64) -> f64 {
    let (ax, ay) = (x.abs(), y.abs());
    let swap = ay > ax;
    let (num, den) = if swap { (ax, ay) } else { (ay, ax) };
    // t = num/den as t + t_lo: t·den exactly as p + e (Dekker, 26-bit halves), so
    // num − t·den = (num − p) − e, exact.
    let inv = 1.0 / den;
    let t = num * inv;
    let split = |v: f64| {
        let h = f64::from_bits(v.to_bits() & !((1 << 27) - 1));
        (h, v - h)
    };
    let ((th, tl), (dh, dl)) = (split(t), split(den));
    let p = t * den;
    let e = ((th * dh - p) + th * dl + tl * dh) + tl * dl;
    let t_lo = ((num - p) - e) * inv;
    let (lead, rest) = atan_split(t, t_lo);
    // atan2 = sign(y)·(B + s·atan t) by the quadrant; B + s·lead with its rounding error
    // (Fast2Sum: |B| ≥ |lead| unless B = 0).
    let (b_hi, b_lo, s) = QUADRANT[((x < 0.0) as usize) << 1 | swap as usize];
    let hi = b_hi + s * lead;
    let err = (b_hi - hi) + s * lead;
    (hi + (err + (b_lo + s * rest))).copysign(y)
}

/// atan(t + t_lo) for t in [0, 1] as lead + rest, lead the leading double.
#[inline(always)]
fn atan_split(t: f64, t_lo: f64) -> (f64, f64) {
    let z = t * 32.0 + SHIFT;
    let i = (z.to_bits() - SHIFT.to_bits()) as usize;
    if i < 3 {
        // t < 5/64: t − t³/3 + … − t¹⁵/15, the rest below 2⁻⁶³·t.
        let t2 = t * t;
        let t4 = t2 * t2;
        let q = t2
            * ((-1.0 / 3.0 + t2 * (1.0 / 5.0))
                + t4 * ((-1.0 / 7.0 + t2 * (1.0 / 9.0))
                    + t4 * ((-1.0 / 11.0 + t2 * (1.0 / 13.0)) + t4 * (-1.0 / 15.0))));
        (t, t_lo + t * q)
    } else {
        // |d| ≤ 1/64 about c = i/32: atan c + a1 d + … + a9 d⁹, the rest below 2⁻⁶⁰.
        let a = &ATAN_TAYLOR[(i - 3).min(29)];
        // c = i/32 from the float (an integer-to-float conversion costs more).
        let d = t - (z - SHIFT) * (1.0 / 32.0);
        let (d2, d4) = (d * d, d * d * d * d);
        let p = d2 * ((a[3] + d * a[4]) + d2 * (a[5] + d * a[6]) + d4 * ((a[7] + d * a[8]) + d2 * (a[9] + d * a[10])));
        (a[0], a[2] * d + (a[1] + a[2] * t_lo + p))
    }
}

/// (B, its rest, s) by (x < 0, |y| > |x|): atan2 = sign(y)·(B + s·atan t).
const QUADRANT: [(f64, f64, f64); 4] =
    [(0.0, 0.0, 1.0), (PIO2_HI, PIO2_LO, -1.0), (PI_HI, PI_LO, -1.0), (PIO2_HI, PIO2_LO, 1.0)];

/// atan2 for a zero, infinite, NaN, huge or tiny argument (C99 F.9.1.4 for the special
/// values; otherwise both scaled by one power of two into the normal path's range).
#[cold]
#[inline(never)]
fn atan2_special(y: f64, x: f64) -> f64 {
    if x.is_nan() || y.is_nan() {
        return x + y;
    }
    let (ax, ay) = (x.abs(), y.abs());
    let angle = if ay == 0.0 {
        if x.is_sign_negative() {
            PI_HI
        } else {
            0.0
        }
    } else if ax == 0.0 || (ay.is_infinite() && ax.is_finite()) {
        PIO2_HI
    } else if ax.is_infinite() {
        match (ay.is_infinite(), x < 0.0) {
            (true, false) => PIO2_HI * 0.5,
            (true, true) => THREE_PI_4,
            (false, false) => 0.0,
            (false, true) => PI_HI,
        }
    } else {
        return atan2_scaled(y, x);
    };
    angle.copysign(y)
}

/// atan2 of finite nonzero arguments, one of them huge or tiny: scale the larger into
/// [1, 2) (a power of two: the angle is unchanged); a quotient below 2⁻⁶⁰ is atan t = t.
fn atan2_scaled(y: f64, x: f64) -> f64 {
    let pow2 = |k: i64| f64::from_bits(((k + 1023) as u64) << 52);
    let e = ((x.abs().max(y.abs()).to_bits() >> 52) & 0x7ff) as i64 - 1023;
    let (h1, h2) = (pow2(-e / 2), pow2(-e + e / 2));
    let (x, y) = (x * h1 * h2, y * h1 * h2);
    let small = x.abs().min(y.abs());
    if small >= f64::from_bits((1023 - 500) << 52) {
        return atan2_normal(y, x);
    }
    // t < 2⁻⁴⁹⁹: atan t = t to far below an ulp (t³/3 is beyond the last bit).
    let swap = y.abs() > x.abs();
    let t = small / x.abs().max(y.abs());
    let (b_hi, b_lo, s) = QUADRANT[((x < 0.0) as usize) << 1 | swap as usize];
    (b_hi + (b_lo + s * t)).copysign(y)
}

/// Taylor coefficients of atan at c = i/32, i = 3..=32: [atan c leading, its rest, a1, …, a9].
#[rustfmt::skip]
static ATAN_TAYLOR: [[f64; 11]; 30] = [
    [f64::from_bits(0x3fb7ee182602f10f), f64::from_bits(0xbc5cfb654c0c3d98), f64::from_bits(0x3fefb8a096acfacc), f64::from_bits(0xbfb7956846635c89), f64::from_bits(0xbfd43b8f2037b997), f64::from_bits(0x3fb6f8857900c4ee), f64::from_bits(0x3fc65c1f4409ba0e), f64::from_bits(0xbfb61b651d176e0c), f64::from_bits(0xbfbc24738ad65152), f64::from_bits(0x3fb5033f7bc246c1), f64::from_bits(0x3fb239e96db30b46)],
    [f64::from_bits(0x3fbfd5ba9aac2f6e), f64::from_bits(0xbc4cd37686760c17), f64::from_bits(0x3fef81f81f81f820), f64::from_bits(0xbfbf05e09d0dc11b), f64::from_bits(0xbfd368c3aa76e1d7), f64::from_bits(0x3fbd9b16b391c2e3), f64::from_bits(0x3fc4048994488c86), f64::from_bits(0xbfbba55da98401c8), f64::from_bits(0xbfb652e4e5127e64), f64::from_bits(0x3fb93943442e53ae), f64::from_bits(0x3fa7275386286f75)],
    [f64::from_bits(0x3fc3d6eee8c6626c), f64::from_bits(0x3c661a3b0ce9281b), f64::from_bits(0x3fef3cc435b0713c), f64::from_bits(0xbfc30eddb7d169f0), f64::from_bits(0xbfd264053fd62b3c), f64::from_bits(0x3fc1b795e8e57ee3), f64::from_bits(0x3fc1381bbe93b8e5), f64::from_bits(0xbfbfd07f394e1bf7), f64::from_bits(0xbfaf634c37bb5315), f64::from_bits(0x3fbb7b30e501e57b), f64::from_bits(0x3f91dae120503792)],
    [f64::from_bits(0x3fc7b97b4bce5b02), f64::from_bits(0x3c5347b0b4f881ca), f64::from_bits(0x3feee9c7f8458e02), f64::from_bits(0xbfc665c226d69eeb), f64::from_bits(0xbfd1344bb737e8f3), f64::from_bits(0x3fc42aca8b929b0b), f64::from_bits(0x3fbc32d8f683981c), f64::from_bits(0xbfc13e9ad22d5ecc), f64::from_bits(0xbfa17f3ed35c8c33), f64::from_bits(0x3fbbc2ee2a73307e), f64::from_bits(0xbf82ee042bddc834)],
    [f64::from_bits(0x3fcb90d7529260a2), f64::from_bits(0x3c217b10d2e0e5ab), f64::from_bits(0x3fee89e6b5ccf172), f64::from_bits(0xbfc980467f79bfd6), f64::from_bits(0xbfcfc2b8650d32f4), f64::from_bits(0x3fc61d22d625e475), f64::from_bits(0x3fb599799e54f300), f64::from_bits(0xbfc1d3b0365c2b85), f64::from_bits(0xbf7f6cc90afb6b97), f64::from_bits(0x3fba3c9c28035c12), f64::from_bits(0xbfa08f0d8331488a)],
    [f64::from_bits(0x3fcf5b75f92c80dd), f64::from_bits(0x3c68ab6e3cf7afbd), f64::from_bits(0x3fee1e1e1e1e1e1e), f64::from_bits(0xbfcc5894d10d4986), f64::from_bits(0xbfcce6de0253d27e), f64::from_bits(0x3fc78a3a08d88b02), f64::from_bits(0x3fadd5f26a622b44), f64::from_bits(0xbfc1b1faecd7c4e0), f64::from_bits(0x3f90fc3e1fc8b549), f64::from_bits(0x3fb73ba725728acf), f64::from_bits(0xbfa9a753eeba051f)],
    [f64::from_bits(0x3fd18bf5a30bf178), f64::from_bits(0x3c630ca4748b1bf9), f64::from_bits(0x3feda7801da7801e), f64::from_bits(0xbfceea659814cb11), f64::from_bits(0xbfc9e5aef76f9fa1), f64::from_bits(0x3fc872ffdf090624), f64::from_bits(0x3fa0d08b83fe02bc), f64::from_bits(0xbfc0ee4231b98637), f64::from_bits(0x3fa320e65b309f28), f64::from_bits(0x3fb32c0e755cbc43), f64::from_bits(0xbfaf8dca5dea1ddb)],
    [f64::from_bits(0x3fd362773707ebcc), f64::from_bits(0xbc6963a544b672d8), f64::from_bits(0x3fed272ca3fc5b1a), f64::from_bits(0xbfd0997e8aec9d8e), f64::from_bits(0xbfc6cf6666d5c0ff), f64::from_bits(0x3fc8dd1e8f2617b5), f64::from_bits(0x3f82483b33966883), f64::from_bits(0xbfbf495d2b05b16b), f64::from_bits(0x3fab9096074fdeaf), f64::from_bits(0x3fad05719c4605c9), f64::from_bits(0xbfb11c35280318fd)],
    [f64::from_bits(0x3fd530ad9951cd4a), f64::from_bits(0xbc62566480884082), f64::from_bits(0x3fec9e4b91ff8d87), f64::from_bits(0xbfd1988d432f5908), f64::from_bits(0xbfc3b3493403e07c), f64::from_bits(0x3fc8d22997d0e938), f64::from_bits(0xbf8a3464c2fe9cde), f64::from_bits(0xbfbbeb3fefb6f244), f64::from_bits(0x3fb0ce5a39e67c0b), f64::from_bits(0x3fa35eab93b4fb73), f64::from_bits(0xbfb0fbaef4d86f78)],
    [f64::from_bits(0x3fd6f61941e4def1), f64::from_bits(0xbc7c63aae6f6e918), f64::from_bits(0x3fec0e070381c0e0), f64::from_bits(0xbfd2726dd135c174), f64::from_bits(0xbfc09f37b38cc8cf), f64::from_bits(0x3fc85eacd7da413c), f64::from_bits(0xbfa04d6980fcc815), f64::from_bits(0xbfb8054c1df326f9), f64::from_bits(0x3fb2a47e082bda60), f64::from_bits(0x3f9446397091d5a4), f64::from_bits(0xbfaf5961e072e48c)],
    [f64::from_bits(0x3fd8b24d394a1b25), f64::from_bits(0x3c7b6d0ba3748fa8), f64::from_bits(0x3feb77861d9cdc98), f64::from_bits(0xbfd327cb9d57b8f5), f64::from_bits(0xbfbb3ebc8761b154), f64::from_bits(0x3fc7913279f68c54), f64::from_bits(0xbfa888285872d73c), f64::from_bits(0xbfb3d7cd567be750), f64::from_bits(0x3fb361c00a24fc71), f64::from_bits(0x3f6e4b7a46aa98b6), f64::from_bits(0xbfab0d643bad3a76)],
    [f64::from_bits(0x3fda64eec3cc23fd), f64::from_bits(0xbc724dec1b50b7ff), f64::from_bits(0x3feadbe87f94905e), f64::from_bits(0xbfd3b9d8eab54af9), f64::from_bits(0xbfb57c09645a7f9e), f64::from_bits(0x3fc67953180938f2), f64::from_bits(0xbfaf2d8bff0ea012), f64::from_bits(0xbfaf388166c7250c), f64::from_bits(0x3fb32c44c95ff694), f64::from_bits(0xbf83f3f025d7ff49), f64::from_bits(0xbfa5c6d1b848e1d1)],
    [f64::from_bits(0x3fdc0db4c94ec9f0), f64::from_bits(0xbc7cc1ce70934c34), f64::from_bits(0x3fea3c4268881898), f64::from_bits(0xbfd42a378d38076d), f64::from_bits(0xbfb006f45a36f1bd), f64::from_bits(0x3fc526def7221a2a), f64::from_bits(0xbfb220d267b0229a), f64::from_bits(0xbfa7056dc74d0c66), f64::from_bits(0x3fb2330d0ff472e2), f64::from_bits(0xbf94a5e99cb74216), f64::from_bits(0xbfa02821992b9e1f)],
    [f64::from_bits(0x3fddac670561bb4f), f64::from_bits(0x3c7a2b7f222f65e2), f64::from_bits(0x3fe999999999999a), f64::from_bits(0xbfd47ae147ae147b), f64::from_bits(0xbfa5d867c3ece2a5), f64::from_bits(0x3fc3a92a30553261), f64::from_bits(0xbfb3ec460ed80a18), f64::from_bits(0xbf9ec21b514d88d8), f64::from_bits(0x3fb0a849f929a833), f64::from_bits(0xbf9c2f8b88dfb80c), f64::from_bits(0xbf956a498245bf09)],
    [f64::from_bits(0x3fdf40dd0b541418), f64::from_bits(0xbc6a3992dc382a23), f64::from_bits(0x3fe8f4e2f2efd135), f64::from_bits(0xbfd4ae10df24b2d1), f64::from_bits(0xbf98d31fd7365f3f), f64::from_bits(0x3fc20e80b7567664), f64::from_bits(0xbfb5092724d80ddd), f64::from_bits(0xbf9100881b0516ab), f64::from_bits(0x3fad797e4a356567), f64::from_bits(0xbfa065f8e14758ed), f64::from_bits(0xbf87338f73d2f6bb)],
    [f64::from_bits(0x3fe0657e94db30d0), f64::from_bits(0xbc7d5b495f6349e6), f64::from_bits(0x3fe84f00c2780614), f64::from_bits(0xbfd4c62cb562c625), f64::from_bits(0xbf7e6495b3a4bcb7), f64::from_bits(0x3fc063c2f78c0dc4), f64::from_bits(0xbfb58b78459eb443), f64::from_bits(0xbf741c831386e6b4), f64::from_bits(0x3fa938d6944ff706), f64::from_bits(0xbfa16d9966ad4037), f64::from_bits(0xbf6a9b1a01fc736a)],
    [f64::from_bits(0x3fe1255d9bfbd2a9), f64::from_bits(0xbc52bdaee1c0ee35), f64::from_bits(0x3fe7a8c1b5b1ffa1), f64::from_bits(0xbfd4c5b37fead5b8), f64::from_bits(0x3f7fcb3101e4c970), f64::from_bits(0x3fbd6850f983ecf1), f64::from_bits(0xbfb5896c532f49b6), f64::from_bits(0x3f7432e2eaefcf7f), f64::from_bits(0x3fa4d8efe1db38f0), f64::from_bits(0xbfa16a6a7c5c9def), f64::from_bits(0x3f69a7427b6fe5d0)],
    [f64::from_bits(0x3fe1e00babdefeb4), f64::from_bits(0xbc5928df287a668f), f64::from_bits(0x3fe702e05c0b8170), f64::from_bits(0xbfd4af2b78215a76), f64::from_bits(0x3f95d0b7e9e4a9d0), f64::from_bits(0x3fba1247ca629942), f64::from_bits(0xbfb519e1100385b4), f64::from_bits(0x3f8a759232616ed8), f64::from_bits(0x3fa09494cda1223a), f64::from_bits(0xbfa09bb9a5a5c251), f64::from_bits(0x3f7ff915f489d8ba)],
    [f64::from_bits(0x3fe2958e59308e31), f64::from_bits(0xbc709e73b0c6c087), f64::from_bits(0x3fe65e032538713c), f64::from_bits(0xbfd485142f6d4575), f64::from_bits(0x3fa104979386fd1d), f64::from_bits(0x3fb6d4c43fc6c180), f64::from_bits(0xbfb4532a7ca4cfd0), f64::from_bits(0x3f93991d90eb1d30), f64::from_bits(0x3f992de946163051), f64::from_bits(0xbf9e7c762de874ff), f64::from_bits(0x3f865806fc0c1cb2)],
    [f64::from_bits(0x3fe345f01cce37bb), f64::from_bits(0x3c81021137c71102), f64::from_bits(0x3fe5babcc647fa91), f64::from_bits(0xbfd449db094286d0), f64::from_bits(0x3fa655caac4cf102), f64::from_bits(0x3fb3bbbd2933dd9c), f64::from_bits(0xbfb34a2f9636afc9), f64::from_bits(0x3f984d71a2400f6f), f64::from_bits(0x3f91f9acfcc53cab), f64::from_bits(0xbf9b0ff09ec31ef1), f64::from_bits(0x3f89eee3b1615b05)],
    [f64::from_bits(0x3fe3f13fb89e96f4), f64::from_bits(0x3c7ecf8b492644f0), f64::from_bits(0x3fe5198cf0ab6f99), f64::from_bits(0xbfd3ffd23da059f4), f64::from_bits(0x3faae63f4c5d36dc), f64::from_bits(0x3fb0d00c1b178ada), f64::from_bits(0xbfb211d261093929), f64::from_bits(0x3f9b874b30c5dd59), f64::from_bits(0x3f875a50b0b899ed), f64::from_bits(0xbf974c2b9c404912), f64::from_bits(0x3f8b4803d3249a4d)],
    [f64::from_bits(0x3fe4978fa3269ee1), f64::from_bits(0x3c72419a87f2a458), f64::from_bits(0x3fe47ae147ae147b), f64::from_bits(0xbfd3a92a30553261), f64::from_bits(0x3faec21b514d88d8), f64::from_bits(0x3fac2f8b88dfb80c), f64::from_bits(0xbfb0ba9908c71945), f64::from_bits(0x3f9d7b0c3d79f13f), f64::from_bits(0x3f795393357dfc67), f64::from_bits(0xbf9378223aa97829), f64::from_bits(0x3f8aec90a8b90db0)],
    [f64::from_bits(0x3fe538f57b89061f), f64::from_bits(0xbc81bb74abda520c), f64::from_bits(0x3fe3df1682b78014), f64::from_bits(0xbfd347ecdb5be2e4), f64::from_bits(0x3fb0fb5da3a11be4), f64::from_bits(0x3fa72d3716778170), f64::from_bits(0xbfaea517d4cdbd49), f64::from_bits(0x3f9e5e106bc61b6f), f64::from_bits(0x3f5ee0afd0517524), f64::from_bits(0xbf8f90384f2ec799), f64::from_bits(0x3f895bc2a9aaa5bb)],
    [f64::from_bits(0x3fe5d58987169b18), f64::from_bits(0x3c60028e4bc5e7ca), f64::from_bits(0x3fe34679ace01346), f64::from_bits(0xbfd2ddfb03913da2), f64::from_bits(0x3fb2491307b46905), f64::from_bits(0x3fa29c7e4b96b773), f64::from_bits(0xbfabca781f071f44), f64::from_bits(0x3f9e63cec4b7b7c4), f64::from_bits(0xbf59529a125f35b0), f64::from_bits(0xbf88bf43ed369b2b), f64::from_bits(0x3f8703bac97185cd)],
    [f64::from_bits(0x3fe66d663923e087), f64::from_bits(0xbc76ea6febe8bbba), f64::from_bits(0x3fe2b14974aea886), f64::from_bits(0xbfd26d0aed65571e), f64::from_bits(0x3fb3514c8be1339f), f64::from_bits(0x3f9cfb0b300f8f9b), f64::from_bits(0xbfa8f7ccf34b004f), f64::from_bits(0x3f9dbbe51bd3bde0), f64::from_bits(0xbf7126379bf7dceb), f64::from_bits(0xbf82a84ea146e5b2), f64::from_bits(0x3f843e5e05f2718e)],
    [f64::from_bits(0x3fe700a7c5784634), f64::from_bits(0xbc78c34d25aadef6), f64::from_bits(0x3fe21fb78121fb78), f64::from_bits(0xbfd1f6a8499e4889), f64::from_bits(0x3fb41b15e5decb17), f64::from_bits(0x3f959bc940a374b5), f64::from_bits(0xbfa63b54400d3c9a), f64::from_bits(0x3f9c90e857717232), f64::from_bits(0xbf791f786bfa704e), f64::from_bits(0xbf7abfbc643da6dd), f64::from_bits(0x3f815112a418ed31)],
    [f64::from_bits(0x3fe78f6bbd5d315e), f64::from_bits(0x3c8406a089803740), f64::from_bits(0x3fe191e9c35424ca), f64::from_bits(0xbfd17c35177d9a85), f64::from_bits(0x3fb4ad44144fffae), f64::from_bits(0x3f8e2516fb2b5523), f64::from_bits(0xbfa39f90aa1cc641), f64::from_bits(0x3f9b07d185304289), f64::from_bits(0xbf7ea930756fd193), f64::from_bits(0xbf71d352e2a9a0de), f64::from_bits(0x3f7cdcb1886fc912)],
    [f64::from_bits(0x3fe819d0b7158a4d), f64::from_bits(0xbc7bf76229d3b917), f64::from_bits(0x3fe107fbbe011080), f64::from_bits(0xbfd0feeb40894fcd), f64::from_bits(0x3fb50e5afb9125f7), f64::from_bits(0x3f82a7c2843ba55a), f64::from_bits(0xbfa12bd24b4ae875), f64::from_bits(0x3f993fe0f3b1b1ee), f64::from_bits(0xbf81156dd4c2083b), f64::from_bits(0xbf64f63b0c35aa9c), f64::from_bits(0x3f7770d0e5d0462f)],
    [f64::from_bits(0x3fe89ff5ff57f1f8), f64::from_bits(0xbc855b9a5e177a1b), f64::from_bits(0x3fe081ffbdf80108), f64::from_bits(0xbfd07fdeba010928), f64::from_bits(0x3fb5447b0136e69f), f64::from_bits(0x3f7149fc55103947), f64::from_bits(0xbf9dc97bfbe9a2ee), f64::from_bits(0x3f9752d4b08adda9), f64::from_bits(0xbf8202e8b540d106), f64::from_bits(0xbf525de5859de3e9), f64::from_bits(0x3f72886c4afd9f21)],
    [f64::from_bits(0x3fe921fb54442d18), f64::from_bits(0x3c81a62633145c07), f64::from_bits(0x3fe0000000000000), f64::from_bits(0xbfd0000000000000), f64::from_bits(0x3fb5555555555555), f64::from_bits(0x0000000000000000), f64::from_bits(0xbf9999999999999a), f64::from_bits(0x3f95555555555555), f64::from_bits(0xbf82492492492492), f64::from_bits(0x0000000000000000), f64::from_bits(0x3f6c71c71c71c71c)],
];

#[cfg(test)]
mod tests {
    use super::*;

    /// Distance in ulps between two finite doubles of the same sign (adjacent doubles have
    /// adjacent bit patterns).
    fn ulps(a: f64, b: f64) -> u64 {
        assert_eq!(a.is_sign_negative(), b.is_sign_negative(), "{a:e} vs {b:e}");
        a.to_bits().abs_diff(b.to_bits())
    }

    /// Deterministic uniform bits and doubles in [0, 1) (SplitMix64).
    struct Uniform(u64);
    impl Uniform {
        fn bits(&mut self) -> u64 {
            self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
            let mut z = self.0;
            z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
            z ^ (z >> 31)
        }
        fn next(&mut self) -> f64 {
            (self.bits() >> 11) as f64 / (1u64 << 53) as f64
        }
        fn sign(&mut self) -> f64 {
            if self.bits() & 1 == 0 {
                1.0
            } else {
                -1.0
            }
        }
    }

    /// atan2 against std on `n` pairs from `arg`: never more than one ulp apart, and equal
    /// in at least `agree` of the cases. glibc's atan2 is within about half an ulp, so a
    /// disagreement is a value near a rounding boundary (0.3 % of them; 50-digit mpmath
    /// put ours at 0.65 ulp at most); an error of an ulp anywhere systematic would fail
    /// `agree`.
    fn compare(n: usize, agree: f64, mut arg: impl FnMut(&mut Uniform) -> (f64, f64)) {
        let mut u = Uniform(0x5eed ^ n as u64 ^ (agree.to_bits() << 7));
        let mut differ = 0;
        for _ in 0..n {
            let (y, x) = arg(&mut u);
            let (a, b) = (atan2(y, x), y.atan2(x));
            let d = ulps(a, b);
            assert!(d <= 1, "atan2({y:e}, {x:e}) = {a:e}, std {b:e}: {d} ulps");
            differ += (d != 0) as usize;
        }
        let share = 1.0 - differ as f64 / n as f64;
        assert!(share >= agree, "atan2 agrees with std in {share} of cases, want ≥ {agree}");
    }

    const N: usize = 1_000_000;

    #[test]
    fn within_an_ulp_of_std_at_every_angle() {
        // Directions uniform in angle (every quadrant and octant, both table regions),
        // at magnitudes from 1e-3 to 1e3.
        compare(N, 0.995, |u| {
            let (th, r) = (std::f64::consts::PI * (2.0 * u.next() - 1.0), 10f64.powf(6.0 * u.next() - 3.0));
            (r * th.sin(), r * th.cos())
        });
        // The cross flow's arguments: atan2(√(v²+w²) ≥ 0, u), u of either sign.
        compare(N, 0.995, |u| (500.0 * u.next(), u.sign() * 500.0 * u.next()));
    }

    #[test]
    fn within_an_ulp_of_std_near_the_axes_and_across_exponents() {
        // |y/x| or |x/y| from 1e-20 to 1 (the polynomial at 0 and the first intervals).
        compare(N, 0.995, |u| {
            let (a, b) = (u.sign() * (1.0 + u.next()), u.sign() * (1.0 + u.next()) * 10f64.powf(-20.0 * u.next()));
            if u.bits() & 1 == 0 {
                (a, b)
            } else {
                (b, a)
            }
        });
        // Any two finite doubles (uniform bit patterns: the scaled path and its tiny
        // quotients included).
        compare(N, 0.995, |u| {
            let finite = |u: &mut Uniform| f64::from_bits(u.bits() % 0x7ff0_0000_0000_0000) * u.sign();
            (finite(u), finite(u))
        });
    }

    #[test]
    fn special_cases_as_std() {
        let v = [
            0.0,
            -0.0,
            1.0,
            -1.0,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::MIN_POSITIVE,
            -5e-324,
            5e-324,
            f64::MAX,
            -f64::MAX,
            1e-300,
            -1e300,
        ];
        for &y in &v {
            for &x in &v {
                let (a, b) = (atan2(y, x), y.atan2(x));
                assert_eq!(a.to_bits(), b.to_bits(), "atan2({y:e}, {x:e}) = {a:e}, std {b:e}");
            }
            assert!(atan2(y, f64::NAN).is_nan() && atan2(f64::NAN, y).is_nan());
        }
    }

    /// The table against std, within an ulp: catches a mistyped entry.
    #[test]
    fn table_matches_std() {
        for (k, a) in ATAN_TAYLOR.iter().enumerate() {
            let c = (k + 3) as f64 / 32.0;
            assert!(ulps(a[0] + a[1], c.atan()) <= 1, "atan {c}");
            assert!(a[1].abs() <= a[0] * f64::EPSILON / 2.0, "atan {c}: the rest is under half an ulp");
            assert!(ulps(a[2], 1.0 / (1.0 + c * c)) <= 1, "atan' at {c}");
            assert!(ulps(a[3], -c / ((1.0 + c * c) * (1.0 + c * c))) <= 1, "atan''/2 at {c}");
        }
    }
}
