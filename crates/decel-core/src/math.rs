//! decel's own elementary functions on the derivative's path: `atan2` (the aerodynamic
//! angles of attack and roll, one function wherever they are computed: the derivative,
//! the rows, the evaluations), `exp` and `ln` (the atmosphere's power law, the added
//! mass's power laws).
//!
//! Why: glibc's atan2 (a multi-stage algorithm behind an errno wrapper) costs some 95
//! instructions a call at the sample's start and 165 on its path, its exp and log some 50
//! each behind their wrappers, and every call clobbers every xmm register; the derivative
//! makes two atan2, four exp and three ln. These inline, with no call and no division but
//! atan2's one, and give the same bits on every platform (glibc, macOS and musl differ).
//! They use `f64::mul_add`: one instruction where the target has FMA (decel's build,
//! model.md 10 "Build"), a call to Rust's correctly rounded `fma` in a baseline build, the
//! same bits either way (checked on this machine: 200,000 exp and ln results agree bit for bit).
//!
//! atan2. Accuracy: below one ulp (0.65 at most against 50-digit mpmath) over all finite
//! arguments, special cases as C99's atan2 (tests: within an ulp of std on millions of
//! deterministic arguments, and equal to it in nearly all). Algorithm: t = min(|x|, |y|)
//! / max(|x|, |y|) in [0, 1], carried as t + t_lo (one fma gives the quotient's
//! remainder); atan t by its Taylor series at 0 for t < 5/64 and at the nearest
//! c = i/32 (|t − c| ≤ 1/64) otherwise, whose coefficients (atan c as a leading double
//! and the rest) were computed with 60-digit mpmath (`mp.taylor(mp.atan, c, 9)`, each
//! rounded to nearest; the truncation is below 2⁻⁶⁰ relative); then
//! atan2 = ±(B ± atan t) with B = 0, π/2 or π by the quadrant, B + lead summed with its
//! rounding error kept before the last rounding.
//!
//! exp and ln. Accuracy: below 0.52 ulp (0.5044 and 0.5154 at most against 200-bit
//! mpmath on 100,000 arguments each; glibc's 0.5045 and 0.5055), special cases exact
//! (tests: within an ulp of std on millions of deterministic arguments and equal to it in
//! over 99.8 % of them). The algorithms are table-driven, after P. T. P. Tang (ACM TOMS
//! 15(2), 1989, exp; 16(4), 1990, ln): a reduction to a tiny interval where a short
//! Taylor polynomial is exact to far below an ulp, with the table's values split into a
//! leading and a trailing part so that the final sum rounds about once. The tables were
//! computed with 60-digit mpmath, each value rounded to nearest:
//!
//! ```text
//! for j in 0..128:   t = 2**(j/128); hi = float(t); lo = float(t - hi)        # EXP_PAIRS
//! for c in [181/256, …, 255/256, 128/128, …, 180/128]:                          # LN_TABLE
//!     l = log(c); hi = nint(l*2**42)/2**42; (float(1/c), float(hi), float(l - hi))
//! LN2_HI = nint(ln2*2**42)/2**42; LN2_128_HI = nint(ln2/128*2**40)/2**40; *_LO = rest
//! ```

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
    // Both magnitudes in [2⁻⁵⁰⁰, 2⁵⁰⁰): 1/den and the remainder stay normal.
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

/// atan2 for finite, nonzero arguments whose quotient's remainder stays normal.
#[inline(always)]
fn atan2_normal(y: f64, x: f64) -> f64 {
    let (ax, ay) = (x.abs(), y.abs());
    let swap = ay > ax;
    let (num, den) = if swap { (ax, ay) } else { (ay, ax) };
    // t = num/den as t + t_lo: the remainder num − t·den in one fma (some 2⁻⁵² of num,
    // exact but for a rounding some 2⁻¹⁰⁴ of num when t is off the nearest quotient).
    let inv = 1.0 / den;
    let t = num * inv;
    let t_lo = (-t).mul_add(den, num) * inv;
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

/// 128/ln 2.
const INV_LN2_128: f64 = f64::from_bits(0x40671547652b82fe);
/// ln 2/128 on a 2⁻⁴⁰ grid (33 bits: k·LN2_128_HI is exact for |k| < 2²⁰) and the rest.
const LN2_128_HI: f64 = f64::from_bits(0x3f762e42ff000000);
const LN2_128_LO: f64 = f64::from_bits(0xbd5718432a1b0e26);
/// ln 2 on a 2⁻⁴² grid (k·LN2_HI exact for |k| < 2¹¹) and the rest.
const LN2_HI: f64 = f64::from_bits(0x3fe62e42fefa3800);
const LN2_LO: f64 = f64::from_bits(0x3d2ef35793c76730);

/// e^x. Below one ulp (0.51); exact special cases: e^±0 = 1, e^+∞ = +∞, e^−∞ = +0,
/// NaN gives NaN; overflow gives +∞, underflow subnormals or +0.
#[inline(always)]
pub fn exp(x: f64) -> f64 {
    // |x| < 704: no overflow, no subnormal (|k| ≤ 1016). NaN takes the other branch.
    if x.abs() < 704.0 {
        let (scale, tmp) = exp_reduced(x, 0);
        scale.mul_add(tmp, scale)
    } else {
        exp_far(x)
    }
}

/// e^x = scale·(1 + tmp), scale = 2^(n/128 − bias) (n = round(128 x/ln 2)), for
/// |x| < 746 and 2^(k − bias) normal.
#[inline(always)]
fn exp_reduced(x: f64, bias: i64) -> (f64, f64) {
    // x = n·ln2/128 + r, |r| ≤ ln2/256 (Cody–Waite: x − n·HI is exact, the fma adds the
    // rest with one rounding).
    let z = x.mul_add(INV_LN2_128, SHIFT);
    let n = z.to_bits() as i64 - SHIFT.to_bits() as i64;
    let nd = z - SHIFT;
    let r = (-nd).mul_add(LN2_128_LO, (-nd).mul_add(LN2_128_HI, x));
    // 2^(j/128) = hi·(1 + tail), hi's exponent raised by k = n >> 7 in its bits; tail
    // enters to first order (tail·r is below 2⁻⁶¹).
    let (hi, tail) = EXP_TABLE[(n & 127) as usize];
    let scale = f64::from_bits(hi.to_bits().wrapping_add((((n >> 7) - bias) as u64) << 52));
    let small = r + tail;
    // e^r − 1 − r by Taylor to r⁵: the rest, r⁶/720, is below 2⁻⁶⁰.
    let r2 = r * r;
    let q = r2.mul_add(r.mul_add(1.0 / 120.0, 1.0 / 24.0), r.mul_add(1.0 / 6.0, 0.5));
    (scale, r2.mul_add(q, small))
}

/// e^x for |x| ≥ 704 or NaN: overflow, subnormal results and underflow, scaled in two
/// steps so that only the last one rounds.
#[cold]
#[inline(never)]
fn exp_far(x: f64) -> f64 {
    if x.is_nan() {
        x
    } else if x > 709.8 {
        f64::INFINITY
    } else if x < -745.2 {
        0.0
    } else {
        // 2^k·(…) as 2^(k − 1)·(…)·2 near overflow, 2^(k + 1000)·(…)·2⁻¹⁰⁰⁰ for subnormals.
        let (bias, rest) = if x > 0.0 { (1, 2.0) } else { (-1000, f64::from_bits(23u64 << 52)) };
        let (scale, tmp) = exp_reduced(x, bias);
        scale.mul_add(tmp, scale) * rest
    }
}

/// ln x. Below one ulp (0.51); exact special cases: ln 1 = +0, ln ±0 = −∞, ln +∞ = +∞,
/// x < 0 or NaN gives NaN; subnormal arguments are handled.
#[inline(always)]
pub fn ln(x: f64) -> f64 {
    const MIN_NORMAL: u64 = 0x0010_0000_0000_0000;
    const INFINITY: u64 = 0x7ff0_0000_0000_0000;
    let ix = x.to_bits();
    // One unsigned comparison keeps positive, normal, finite x (negatives wrap high).
    if ix.wrapping_sub(MIN_NORMAL) < INFINITY - MIN_NORMAL {
        ln_normal(ix, 0)
    } else {
        ln_special(x)
    }
}

/// ln x for a positive normal x of bits `ix`, less `scale` · ln 2.
#[inline(always)]
fn ln_normal(ix: u64, scale: i64) -> f64 {
    // x = 2^k z, z in [180.5/256, 180.5/128) (about [√½, √2)): ln x never cancels
    // between k ln2 and ln z, and the 128 table entries below cover z.
    const Z_MIN: u64 = 0x3fe6_9000_0000_0000;
    let k = (ix.wrapping_sub(Z_MIN) as i64) >> 52;
    let iz = ix.wrapping_sub((k as u64) << 52);
    // c: z rounded to 7 bits after the point of its binade (1/256 steps below 1, 1/128
    // above), so z − c is exact and |r| = |z − c|/c ≤ 2⁻⁸; c's bits index the table.
    let ic = (iz + (1 << 44)) & !((1 << 45) - 1);
    let (c, d) = (f64::from_bits(ic), f64::from_bits(iz) - f64::from_bits(ic));
    let (inv_c, logc_hi, logc_lo) = LN_TABLE[((ic >> 45) - LN_TABLE_FIRST) as usize & 127];
    // r = d/c as rh + rl without a division: d − rh·c is exact in one fma (c has 8
    // significant bits, rh·c ≤ 61, and the remainder is some 2⁻⁵² of d).
    let rh = d * inv_c;
    let rl = (-rh).mul_add(c, d) * inv_c;
    // ln(1 + r) − r by Taylor to r⁷: the rest, r⁸/8, is below 2⁻⁵⁹·r.
    let r2 = rh * rh;
    let q = r2.mul_add(
        r2.mul_add(rh.mul_add(1.0 / 7.0, -1.0 / 6.0), rh.mul_add(1.0 / 5.0, -0.25)),
        rh.mul_add(1.0 / 3.0, -0.5),
    );
    let p = r2 * q;
    // k ln2 + ln c: the leading parts sum exactly (a 2⁻⁴² grid below 2¹⁰), then add rh
    // with its rounding error kept (|hi| ≥ |rh| unless hi = 0), so one rounding remains.
    let kd = (k - scale) as f64;
    let hi = kd.mul_add(LN2_HI, logc_hi);
    let lo = kd.mul_add(LN2_LO, logc_lo);
    let s = hi + rh;
    let err = (hi - s) + rh;
    // rl enters as ln(1 + rh + rl) − ln(1 + rh) = rl (1 − rh) to first order (rl·rh is
    // up to an ulp of the result near 1).
    s + (err + rl.mul_add(1.0 - rh, p + lo))
}

/// ln x for x zero, negative, subnormal, infinite or NaN.
#[cold]
#[inline(never)]
fn ln_special(x: f64) -> f64 {
    if x == 0.0 {
        f64::NEG_INFINITY
    } else if x.is_nan() || x < 0.0 {
        f64::NAN
    } else if x == f64::INFINITY {
        x
    } else {
        // Subnormal: scale by 2^52 into the normal range.
        ln_normal((x * f64::from_bits((1023 + 52) << 52)).to_bits(), 52)
    }
}

/// 2^(j/128) as hi·(1 + tail): the leading double and the rest relative to it.
static EXP_TABLE: [(f64, f64); 128] = {
    let mut t = [(0.0, 0.0); 128];
    let mut j = 0;
    while j < 128 {
        let (hi, lo) = EXP_PAIRS[j];
        t[j] = (hi, lo / hi);
        j += 1;
    }
    t
};

/// 2^(j/128) as a leading double and the rest, j = 0..127.
#[rustfmt::skip]
const EXP_PAIRS: [(f64, f64); 128] = [
    (f64::from_bits(0x3ff0000000000000), f64::from_bits(0x0000000000000000)),
    (f64::from_bits(0x3ff0163da9fb3335), f64::from_bits(0x3c9b61299ab8cdb7)),
    (f64::from_bits(0x3ff02c9a3e778061), f64::from_bits(0xbc719083535b085d)),
    (f64::from_bits(0x3ff04315e86e7f85), f64::from_bits(0xbc90a31c1977c96e)),
    (f64::from_bits(0x3ff059b0d3158574), f64::from_bits(0x3c8d73e2a475b465)),
    (f64::from_bits(0x3ff0706b29ddf6de), f64::from_bits(0xbc8c91dfe2b13c27)),
    (f64::from_bits(0x3ff0874518759bc8), f64::from_bits(0x3c6186be4bb284ff)),
    (f64::from_bits(0x3ff09e3ecac6f383), f64::from_bits(0x3c91487818316136)),
    (f64::from_bits(0x3ff0b5586cf9890f), f64::from_bits(0x3c98a62e4adc610b)),
    (f64::from_bits(0x3ff0cc922b7247f7), f64::from_bits(0x3c901edc16e24f71)),
    (f64::from_bits(0x3ff0e3ec32d3d1a2), f64::from_bits(0x3c403a1727c57b53)),
    (f64::from_bits(0x3ff0fb66affed31b), f64::from_bits(0xbc6b9bedc44ebd7b)),
    (f64::from_bits(0x3ff11301d0125b51), f64::from_bits(0xbc96c51039449b3a)),
    (f64::from_bits(0x3ff12abdc06c31cc), f64::from_bits(0xbc51b514b36ca5c7)),
    (f64::from_bits(0x3ff1429aaea92de0), f64::from_bits(0xbc932fbf9af1369e)),
    (f64::from_bits(0x3ff15a98c8a58e51), f64::from_bits(0x3c82406ab9eeab0a)),
    (f64::from_bits(0x3ff172b83c7d517b), f64::from_bits(0xbc819041b9d78a76)),
    (f64::from_bits(0x3ff18af9388c8dea), f64::from_bits(0xbc911023d1970f6c)),
    (f64::from_bits(0x3ff1a35beb6fcb75), f64::from_bits(0x3c8e5b4c7b4968e4)),
    (f64::from_bits(0x3ff1bbe084045cd4), f64::from_bits(0xbc995386352ef607)),
    (f64::from_bits(0x3ff1d4873168b9aa), f64::from_bits(0x3c9e016e00a2643c)),
    (f64::from_bits(0x3ff1ed5022fcd91d), f64::from_bits(0xbc91df98027bb78c)),
    (f64::from_bits(0x3ff2063b88628cd6), f64::from_bits(0x3c8dc775814a8495)),
    (f64::from_bits(0x3ff21f49917ddc96), f64::from_bits(0x3c82a97e9494a5ee)),
    (f64::from_bits(0x3ff2387a6e756238), f64::from_bits(0x3c99b07eb6c70573)),
    (f64::from_bits(0x3ff251ce4fb2a63f), f64::from_bits(0x3c8ac155bef4f4a4)),
    (f64::from_bits(0x3ff26b4565e27cdd), f64::from_bits(0x3c82bd339940e9d9)),
    (f64::from_bits(0x3ff284dfe1f56381), f64::from_bits(0xbc9a4c3a8c3f0d7e)),
    (f64::from_bits(0x3ff29e9df51fdee1), f64::from_bits(0x3c8612e8afad1255)),
    (f64::from_bits(0x3ff2b87fd0dad990), f64::from_bits(0xbc410adcd6381aa4)),
    (f64::from_bits(0x3ff2d285a6e4030b), f64::from_bits(0x3c90024754db41d5)),
    (f64::from_bits(0x3ff2ecafa93e2f56), f64::from_bits(0x3c71ca0f45d52383)),
    (f64::from_bits(0x3ff306fe0a31b715), f64::from_bits(0x3c86f46ad23182e4)),
    (f64::from_bits(0x3ff32170fc4cd831), f64::from_bits(0x3c8a9ce78e18047c)),
    (f64::from_bits(0x3ff33c08b26416ff), f64::from_bits(0x3c932721843659a6)),
    (f64::from_bits(0x3ff356c55f929ff1), f64::from_bits(0xbc8b5cee5c4e4628)),
    (f64::from_bits(0x3ff371a7373aa9cb), f64::from_bits(0xbc963aeabf42eae2)),
    (f64::from_bits(0x3ff38cae6d05d866), f64::from_bits(0xbc9e958d3c9904bd)),
    (f64::from_bits(0x3ff3a7db34e59ff7), f64::from_bits(0xbc75e436d661f5e3)),
    (f64::from_bits(0x3ff3c32dc313a8e5), f64::from_bits(0xbc9efff8375d29c3)),
    (f64::from_bits(0x3ff3dea64c123422), f64::from_bits(0x3c8ada0911f09ebc)),
    (f64::from_bits(0x3ff3fa4504ac801c), f64::from_bits(0xbc97d023f956f9f3)),
    (f64::from_bits(0x3ff4160a21f72e2a), f64::from_bits(0xbc5ef3691c309278)),
    (f64::from_bits(0x3ff431f5d950a897), f64::from_bits(0xbc81c7dde35f7999)),
    (f64::from_bits(0x3ff44e086061892d), f64::from_bits(0x3c489b7a04ef80d0)),
    (f64::from_bits(0x3ff46a41ed1d0057), f64::from_bits(0x3c9c944bd1648a76)),
    (f64::from_bits(0x3ff486a2b5c13cd0), f64::from_bits(0x3c73c1a3b69062f0)),
    (f64::from_bits(0x3ff4a32af0d7d3de), f64::from_bits(0x3c99cb62f3d1be56)),
    (f64::from_bits(0x3ff4bfdad5362a27), f64::from_bits(0x3c7d4397afec42e2)),
    (f64::from_bits(0x3ff4dcb299fddd0d), f64::from_bits(0x3c98ecdbbc6a7833)),
    (f64::from_bits(0x3ff4f9b2769d2ca7), f64::from_bits(0xbc94b309d25957e3)),
    (f64::from_bits(0x3ff516daa2cf6642), f64::from_bits(0xbc8f768569bd93ef)),
    (f64::from_bits(0x3ff5342b569d4f82), f64::from_bits(0xbc807abe1db13cad)),
    (f64::from_bits(0x3ff551a4ca5d920f), f64::from_bits(0xbc8d689cefede59b)),
    (f64::from_bits(0x3ff56f4736b527da), f64::from_bits(0x3c99bb2c011d93ad)),
    (f64::from_bits(0x3ff58d12d497c7fd), f64::from_bits(0x3c8295e15b9a1de8)),
    (f64::from_bits(0x3ff5ab07dd485429), f64::from_bits(0x3c96324c054647ad)),
    (f64::from_bits(0x3ff5c9268a5946b7), f64::from_bits(0x3c3c4b1b816986a2)),
    (f64::from_bits(0x3ff5e76f15ad2148), f64::from_bits(0x3c9ba6f93080e65e)),
    (f64::from_bits(0x3ff605e1b976dc09), f64::from_bits(0xbc93e2429b56de47)),
    (f64::from_bits(0x3ff6247eb03a5585), f64::from_bits(0xbc9383c17e40b497)),
    (f64::from_bits(0x3ff6434634ccc320), f64::from_bits(0xbc8c483c759d8933)),
    (f64::from_bits(0x3ff6623882552225), f64::from_bits(0xbc9bb60987591c34)),
    (f64::from_bits(0x3ff68155d44ca973), f64::from_bits(0x3c6038ae44f73e65)),
    (f64::from_bits(0x3ff6a09e667f3bcd), f64::from_bits(0xbc9bdd3413b26456)),
    (f64::from_bits(0x3ff6c012750bdabf), f64::from_bits(0xbc72895667ff0b0d)),
    (f64::from_bits(0x3ff6dfb23c651a2f), f64::from_bits(0xbc6bbe3a683c88ab)),
    (f64::from_bits(0x3ff6ff7df9519484), f64::from_bits(0xbc883c0f25860ef6)),
    (f64::from_bits(0x3ff71f75e8ec5f74), f64::from_bits(0xbc816e4786887a99)),
    (f64::from_bits(0x3ff73f9a48a58174), f64::from_bits(0xbc90a8d96c65d53c)),
    (f64::from_bits(0x3ff75feb564267c9), f64::from_bits(0xbc90245957316dd3)),
    (f64::from_bits(0x3ff780694fde5d3f), f64::from_bits(0x3c9866b80a02162d)),
    (f64::from_bits(0x3ff7a11473eb0187), f64::from_bits(0xbc841577ee04992f)),
    (f64::from_bits(0x3ff7c1ed0130c132), f64::from_bits(0x3c9f124cd1164dd6)),
    (f64::from_bits(0x3ff7e2f336cf4e62), f64::from_bits(0x3c705d02ba15797e)),
    (f64::from_bits(0x3ff80427543e1a12), f64::from_bits(0xbc927c86626d972b)),
    (f64::from_bits(0x3ff82589994cce13), f64::from_bits(0xbc9d4c1dd41532d8)),
    (f64::from_bits(0x3ff8471a4623c7ad), f64::from_bits(0xbc88d684a341cdfb)),
    (f64::from_bits(0x3ff868d99b4492ed), f64::from_bits(0xbc9fc6f89bd4f6ba)),
    (f64::from_bits(0x3ff88ac7d98a6699), f64::from_bits(0x3c9994c2f37cb53a)),
    (f64::from_bits(0x3ff8ace5422aa0db), f64::from_bits(0x3c96e9f156864b27)),
    (f64::from_bits(0x3ff8cf3216b5448c), f64::from_bits(0xbc70d55e32e9e3aa)),
    (f64::from_bits(0x3ff8f1ae99157736), f64::from_bits(0x3c85cc13a2e3976c)),
    (f64::from_bits(0x3ff9145b0b91ffc6), f64::from_bits(0xbc9dd6792e582524)),
    (f64::from_bits(0x3ff93737b0cdc5e5), f64::from_bits(0xbc675fc781b57ebc)),
    (f64::from_bits(0x3ff95a44cbc8520f), f64::from_bits(0xbc764b7c96a5f039)),
    (f64::from_bits(0x3ff97d829fde4e50), f64::from_bits(0xbc9d185b7c1b85d1)),
    (f64::from_bits(0x3ff9a0f170ca07ba), f64::from_bits(0xbc9173bd91cee632)),
    (f64::from_bits(0x3ff9c49182a3f090), f64::from_bits(0x3c7c7c46b071f2be)),
    (f64::from_bits(0x3ff9e86319e32323), f64::from_bits(0x3c7824ca78e64c6e)),
    (f64::from_bits(0x3ffa0c667b5de565), f64::from_bits(0xbc9359495d1cd533)),
    (f64::from_bits(0x3ffa309bec4a2d33), f64::from_bits(0x3c96305c7ddc36ab)),
    (f64::from_bits(0x3ffa5503b23e255d), f64::from_bits(0xbc9d2f6edb8d41e1)),
    (f64::from_bits(0x3ffa799e1330b358), f64::from_bits(0x3c9bcb7ecac563c7)),
    (f64::from_bits(0x3ffa9e6b5579fdbf), f64::from_bits(0x3c90fac90ef7fd31)),
    (f64::from_bits(0x3ffac36bbfd3f37a), f64::from_bits(0xbc8f9234cae76cd0)),
    (f64::from_bits(0x3ffae89f995ad3ad), f64::from_bits(0x3c97a1cd345dcc81)),
    (f64::from_bits(0x3ffb0e07298db666), f64::from_bits(0xbc9bdef54c80e425)),
    (f64::from_bits(0x3ffb33a2b84f15fb), f64::from_bits(0xbc62805e3084d708)),
    (f64::from_bits(0x3ffb59728de5593a), f64::from_bits(0xbc9c71dfbbba6de3)),
    (f64::from_bits(0x3ffb7f76f2fb5e47), f64::from_bits(0xbc75584f7e54ac3b)),
    (f64::from_bits(0x3ffba5b030a1064a), f64::from_bits(0xbc9efcd30e54292e)),
    (f64::from_bits(0x3ffbcc1e904bc1d2), f64::from_bits(0x3c823dd07a2d9e84)),
    (f64::from_bits(0x3ffbf2c25bd71e09), f64::from_bits(0xbc9efdca3f6b9c73)),
    (f64::from_bits(0x3ffc199bdd85529c), f64::from_bits(0x3c811065895048dd)),
    (f64::from_bits(0x3ffc40ab5fffd07a), f64::from_bits(0x3c9b4537e083c60a)),
    (f64::from_bits(0x3ffc67f12e57d14b), f64::from_bits(0x3c92884dff483cad)),
    (f64::from_bits(0x3ffc8f6d9406e7b5), f64::from_bits(0x3c71acbc48805c44)),
    (f64::from_bits(0x3ffcb720dcef9069), f64::from_bits(0x3c7503cbd1e949db)),
    (f64::from_bits(0x3ffcdf0b555dc3fa), f64::from_bits(0xbc8dd83b53829d72)),
    (f64::from_bits(0x3ffd072d4a07897c), f64::from_bits(0xbc9cbc3743797a9c)),
    (f64::from_bits(0x3ffd2f87080d89f2), f64::from_bits(0xbc9d487b719d8578)),
    (f64::from_bits(0x3ffd5818dcfba487), f64::from_bits(0x3c82ed02d75b3707)),
    (f64::from_bits(0x3ffd80e316c98398), f64::from_bits(0xbc911ec18beddfe8)),
    (f64::from_bits(0x3ffda9e603db3285), f64::from_bits(0x3c9c2300696db532)),
    (f64::from_bits(0x3ffdd321f301b460), f64::from_bits(0x3c92da5778f018c3)),
    (f64::from_bits(0x3ffdfc97337b9b5f), f64::from_bits(0xbc91a5cd4f184b5c)),
    (f64::from_bits(0x3ffe264614f5a129), f64::from_bits(0xbc97b627817a1496)),
    (f64::from_bits(0x3ffe502ee78b3ff6), f64::from_bits(0x3c839e8980a9cc8f)),
    (f64::from_bits(0x3ffe7a51fbc74c83), f64::from_bits(0x3c92d522ca0c8de2)),
    (f64::from_bits(0x3ffea4afa2a490da), f64::from_bits(0xbc9e9c23179c2893)),
    (f64::from_bits(0x3ffecf482d8e67f1), f64::from_bits(0xbc9c93f3b411ad8c)),
    (f64::from_bits(0x3ffefa1bee615a27), f64::from_bits(0x3c9dc7f486a4b6b0)),
    (f64::from_bits(0x3fff252b376bba97), f64::from_bits(0x3c93a1a5bf0d8e43)),
    (f64::from_bits(0x3fff50765b6e4540), f64::from_bits(0x3c99d3e12dd8a18b)),
    (f64::from_bits(0x3fff7bfdad9cbe14), f64::from_bits(0xbc9dbb12d006350a)),
    (f64::from_bits(0x3fffa7c1819e90d8), f64::from_bits(0x3c874853f3a5931e)),
    (f64::from_bits(0x3fffd3c22b8f71f1), f64::from_bits(0x3c62eb74966579e7)),
];

/// The bits of the first c, shifted right by 45.
const LN_TABLE_FIRST: u64 = 0x1ff35;

/// For c = 181/256, 182/256, …, 255/256, 1, 129/128, …, 180/128: (1/c, ln c on a 2⁻⁴²
/// grid, the rest of ln c).
#[rustfmt::skip]
static LN_TABLE: [(f64, f64, f64); 128] = [
    (f64::from_bits(0x3ff6a13cd1537290), f64::from_bits(0xbfd630030b3ab000), f64::from_bits(0x3d2db623e731ae00)),
    (f64::from_bits(0x3ff6816816816817), f64::from_bits(0xbfd5d5bddf596000), f64::from_bits(0x3d0a0b2a08a465dc)),
    (f64::from_bits(0x3ff661ec6a5122f9), f64::from_bits(0xbfd57bf753c8d000), f64::from_bits(0xbd1fadedee5d40ef)),
    (f64::from_bits(0x3ff642c8590b2164), f64::from_bits(0xbfd522ae0738a000), f64::from_bits(0xbd2ebe708164c759)),
    (f64::from_bits(0x3ff623fa77016240), f64::from_bits(0xbfd4c9e09e173000), f64::from_bits(0x3d2e20891b0ad8a4)),
    (f64::from_bits(0x3ff6058160581606), f64::from_bits(0xbfd4718dc271c000), f64::from_bits(0xbd306c18fb4c14c5)),
    (f64::from_bits(0x3ff5e75bb8d015e7), f64::from_bits(0xbfd419b423d5f000), f64::from_bits(0x3d3ce379226de3ec)),
    (f64::from_bits(0x3ff5c9882b931057), f64::from_bits(0xbfd3c25277333000), f64::from_bits(0xbd183b54b606bd5c)),
    (f64::from_bits(0x3ff5ac056b015ac0), f64::from_bits(0xbfd36b6776be1000), f64::from_bits(0xbd116ecdb0f177c8)),
    (f64::from_bits(0x3ff58ed2308158ed), f64::from_bits(0xbfd314f1e1d36000), f64::from_bits(0x3d28e27ad3213cb8)),
    (f64::from_bits(0x3ff571ed3c506b3a), f64::from_bits(0xbfd2bef07cdc9000), f64::from_bits(0xbd2a9cfa4a5004f4)),
    (f64::from_bits(0x3ff5555555555555), f64::from_bits(0xbfd269621134e000), f64::from_bits(0x3d31b61f10522625)),
    (f64::from_bits(0x3ff5390948f40feb), f64::from_bits(0xbfd214456d0ec000), f64::from_bits(0x3d3caf0428b728a3)),
    (f64::from_bits(0x3ff51d07eae2f815), f64::from_bits(0xbfd1bf99635a7000), f64::from_bits(0x3d31ac89575c2125)),
    (f64::from_bits(0x3ff5015015015015), f64::from_bits(0xbfd16b5ccbad0000), f64::from_bits(0x3d323299042d74bf)),
    (f64::from_bits(0x3ff4e5e0a72f0539), f64::from_bits(0xbfd1178e8227e000), f64::from_bits(0xbd31ef78ce2d07f2)),
    (f64::from_bits(0x3ff4cab88725af6e), f64::from_bits(0xbfd0c42d67616000), f64::from_bits(0xbd27188b163ceae9)),
    (f64::from_bits(0x3ff4afd6a052bf5b), f64::from_bits(0xbfd07138604d6000), f64::from_bits(0x3d3e76324e912b17)),
    (f64::from_bits(0x3ff49539e3b2d067), f64::from_bits(0xbfd01eae5626c000), f64::from_bits(0xbd3a43dcfade85ae)),
    (f64::from_bits(0x3ff47ae147ae147b), f64::from_bits(0xbfcf991c6cb3c000), f64::from_bits(0x3d390d04cd7cc834)),
    (f64::from_bits(0x3ff460cbc7f5cf9a), f64::from_bits(0xbfcef5ade4dd0000), f64::from_bits(0x3cca211565bb8e11)),
    (f64::from_bits(0x3ff446f86562d9fb), f64::from_bits(0xbfce530effe72000), f64::from_bits(0x3d3fdbdbb13f7c18)),
    (f64::from_bits(0x3ff42d6625d51f87), f64::from_bits(0xbfcdb13db0d48000), f64::from_bits(0xbd32806a847527e6)),
    (f64::from_bits(0x3ff4141414141414), f64::from_bits(0xbfcd1037f2656000), f64::from_bits(0x3d084a7e75b6f6e4)),
    (f64::from_bits(0x3ff3fb013fb013fb), f64::from_bits(0xbfcc6ffbc6f00000), f64::from_bits(0xbd3ee138d3a69d43)),
    (f64::from_bits(0x3ff3e22cbce4a902), f64::from_bits(0xbfcbd087383be000), f64::from_bits(0x3d2d4bc4595412b6)),
    (f64::from_bits(0x3ff3c995a47babe7), f64::from_bits(0xbfcb31d8575bc000), f64::from_bits(0xbd3c794e562a63cb)),
    (f64::from_bits(0x3ff3b13b13b13b14), f64::from_bits(0xbfca93ed3c8ae000), f64::from_bits(0x3d28724350562169)),
    (f64::from_bits(0x3ff3991c2c187f63), f64::from_bits(0xbfc9f6c40708a000), f64::from_bits(0x3d3337d94bcd3f43)),
    (f64::from_bits(0x3ff3813813813814), f64::from_bits(0xbfc95a5adcf70000), f64::from_bits(0xbd07f22858a0ff6f)),
    (f64::from_bits(0x3ff3698df3de0748), f64::from_bits(0xbfc8beafeb390000), f64::from_bits(0x3d073d54aae92cd1)),
    (f64::from_bits(0x3ff3521cfb2b78c1), f64::from_bits(0xbfc823c16551a000), f64::from_bits(0xbd1e0ddb9a631e83)),
    (f64::from_bits(0x3ff33ae45b57bcb2), f64::from_bits(0xbfc7898d85444000), f64::from_bits(0xbd38e67be3dbaf3f)),
    (f64::from_bits(0x3ff323e34a2b10bf), f64::from_bits(0xbfc6f0128b756000), f64::from_bits(0xbd3577390d31ef0f)),
    (f64::from_bits(0x3ff30d190130d190), f64::from_bits(0xbfc6574ebe8c2000), f64::from_bits(0x3d398c1d34f0f462)),
    (f64::from_bits(0x3ff2f684bda12f68), f64::from_bits(0xbfc5bf406b544000), f64::from_bits(0x3d127023eb68981c)),
    (f64::from_bits(0x3ff2e025c04b8097), f64::from_bits(0xbfc527e5e4a1c000), f64::from_bits(0x3d34e60b8d4b411d)),
    (f64::from_bits(0x3ff2c9fb4d812ca0), f64::from_bits(0xbfc4913d8333c000), f64::from_bits(0x3d353e43558124c4)),
    (f64::from_bits(0x3ff2b404ad012b40), f64::from_bits(0xbfc3fb45a5992000), f64::from_bits(0xbd319713c0cae559)),
    (f64::from_bits(0x3ff29e4129e4129e), f64::from_bits(0xbfc365fcb015a000), f64::from_bits(0x3d3fd3a0afb9691b)),
    (f64::from_bits(0x3ff288b01288b013), f64::from_bits(0xbfc2d1610c868000), f64::from_bits(0xbd039d6ccb81b4a1)),
    (f64::from_bits(0x3ff27350b8812735), f64::from_bits(0xbfc23d712a49c000), f64::from_bits(0xbd100d238fd3df5c)),
    (f64::from_bits(0x3ff25e22708092f1), f64::from_bits(0xbfc1aa2b7e240000), f64::from_bits(0x3d31ac38dde3b366)),
    (f64::from_bits(0x3ff2492492492492), f64::from_bits(0xbfc1178e8227e000), f64::from_bits(0xbd21ef78ce2d07f2)),
    (f64::from_bits(0x3ff23456789abcdf), f64::from_bits(0xbfc08598b59e4000), f64::from_bits(0x3d27e5dd7009902c)),
    (f64::from_bits(0x3ff21fb78121fb78), f64::from_bits(0xbfbfe89139dbc000), f64::from_bits(0xbd356594d82f7a82)),
    (f64::from_bits(0x3ff20b470c67c0d9), f64::from_bits(0xbfbec739830a0000), f64::from_bits(0xbd311fcba80cdd10)),
    (f64::from_bits(0x3ff1f7047dc11f70), f64::from_bits(0xbfbda72763844000), f64::from_bits(0xbd1a89401fa71733)),
    (f64::from_bits(0x3ff1e2ef3b3fb874), f64::from_bits(0xbfbc885801bc4000), f64::from_bits(0xbd2646d1c65aacd3)),
    (f64::from_bits(0x3ff1cf06ada2811d), f64::from_bits(0xbfbb6ac88dad4000), f64::from_bits(0xbd3b1bdff50225c7)),
    (f64::from_bits(0x3ff1bb4a4046ed29), f64::from_bits(0xbfba4e7640b1c000), f64::from_bits(0x3d0e42b6b94407c8)),
    (f64::from_bits(0x3ff1a7b9611a7b96), f64::from_bits(0xbfb9335e5d594000), f64::from_bits(0xbd23115c3abd47da)),
    (f64::from_bits(0x3ff19453808ca29c), f64::from_bits(0xbfb8197e2f410000), f64::from_bits(0x3d3c0fe460d20041)),
    (f64::from_bits(0x3ff1811811811812), f64::from_bits(0xbfb700d30aeac000), f64::from_bits(0xbcec1e8da99ded32)),
    (f64::from_bits(0x3ff16e0689427379), f64::from_bits(0xbfb5e95a4d978000), f64::from_bits(0xbd31cb7ce1d17171)),
    (f64::from_bits(0x3ff15b1e5f75270d), f64::from_bits(0xbfb4d3115d208000), f64::from_bits(0x3cf53a2582f4e1ef)),
    (f64::from_bits(0x3ff1485f0e0acd3b), f64::from_bits(0xbfb3bdf5a7d20000), f64::from_bits(0x3d319bd0ad125895)),
    (f64::from_bits(0x3ff135c81135c811), f64::from_bits(0xbfb2aa04a4470000), f64::from_bits(0xbd37a48ba8b1cb41)),
    (f64::from_bits(0x3ff12358e75d3033), f64::from_bits(0xbfb1973bd1464000), f64::from_bits(0xbd3566d154f930b3)),
    (f64::from_bits(0x3ff1111111111111), f64::from_bits(0xbfb08598b59e4000), f64::from_bits(0x3d17e5dd7009902c)),
    (f64::from_bits(0x3ff0fef010fef011), f64::from_bits(0xbfaeea31c0068000), f64::from_bits(0xbd3c3dd83606d891)),
    (f64::from_bits(0x3ff0ecf56be69c90), f64::from_bits(0xbfaccb73cddd8000), f64::from_bits(0xbd3965c36e09f5fe)),
    (f64::from_bits(0x3ff0db20a88f4696), f64::from_bits(0xbfaaaef2d0fb0000), f64::from_bits(0xbd20fc1a353bb42e)),
    (f64::from_bits(0x3ff0c9714fbcda3b), f64::from_bits(0xbfa894aa149f8000), f64::from_bits(0xbd39a19a8be97661)),
    (f64::from_bits(0x3ff0b7e6ec259dc8), f64::from_bits(0xbfa67c94f2d48000), f64::from_bits(0xbd3dac20827cca0c)),
    (f64::from_bits(0x3ff0a6810a6810a7), f64::from_bits(0xbfa466aed42e0000), f64::from_bits(0x3d2c167375bdfd28)),
    (f64::from_bits(0x3ff0953f39010954), f64::from_bits(0xbfa252f32f8d0000), f64::from_bits(0xbd283e9ae021b67b)),
    (f64::from_bits(0x3ff0842108421084), f64::from_bits(0xbfa0415d89e78000), f64::from_bits(0x3d3dddc7f461c516)),
    (f64::from_bits(0x3ff073260a47f7c6), f64::from_bits(0xbf9c63d2ec150000), f64::from_bits(0x3d35439ce030a687)),
    (f64::from_bits(0x3ff0624dd2f1a9fc), f64::from_bits(0xbf98492528c90000), f64::from_bits(0x3d2aa0ba325a0c34)),
    (f64::from_bits(0x3ff05197f7d73404), f64::from_bits(0xbf9432a925980000), f64::from_bits(0xbd098139928637fe)),
    (f64::from_bits(0x3ff0410410410410), f64::from_bits(0xbf90205658930000), f64::from_bits(0xbd3611d27c8e8417)),
    (f64::from_bits(0x3ff03091b51f5e1a), f64::from_bits(0xbf882448a3880000), f64::from_bits(0xbd34554412c584e0)),
    (f64::from_bits(0x3ff0204081020408), f64::from_bits(0xbf80101575880000), f64::from_bits(0xbd3bce251998b506)),
    (f64::from_bits(0x3ff0101010101010), f64::from_bits(0xbf70080559580000), f64::from_bits(0xbd2166afcb31c67b)),
    (f64::from_bits(0x3ff0000000000000), f64::from_bits(0x0000000000000000), f64::from_bits(0x0000000000000000)),
    (f64::from_bits(0x3fefc07f01fc07f0), f64::from_bits(0x3f7fe02a6b100000), f64::from_bits(0x3d19e23f0dda40e4)),
    (f64::from_bits(0x3fef81f81f81f820), f64::from_bits(0x3f8fc0a8b0fc0000), f64::from_bits(0x3cdf1e7cf6d3a69c)),
    (f64::from_bits(0x3fef44659e4a4271), f64::from_bits(0x3f97b91b07d60000), f64::from_bits(0xbd33b955b602ace4)),
    (f64::from_bits(0x3fef07c1f07c1f08), f64::from_bits(0x3f9f829b0e780000), f64::from_bits(0x3d2980267c7e09e4)),
    (f64::from_bits(0x3feecc07b301ecc0), f64::from_bits(0x3fa39e87b9fe8000), f64::from_bits(0x3d3eafd480ad9015)),
    (f64::from_bits(0x3fee9131abf0b767), f64::from_bits(0x3fa77458f6330000), f64::from_bits(0xbd3181dce586af09)),
    (f64::from_bits(0x3fee573ac901e574), f64::from_bits(0x3fab42dd71198000), f64::from_bits(0xbd1c827ae5d6704c)),
    (f64::from_bits(0x3fee1e1e1e1e1e1e), f64::from_bits(0x3faf0a30c0118000), f64::from_bits(0xbd2d599e83368e91)),
    (f64::from_bits(0x3fede5d6e3f8868a), f64::from_bits(0x3fb16536eea38000), f64::from_bits(0xbd147c5e768fa309)),
    (f64::from_bits(0x3fedae6076b981db), f64::from_bits(0x3fb341d7961bc000), f64::from_bits(0x3d31d09299837610)),
    (f64::from_bits(0x3fed77b654b82c34), f64::from_bits(0x3fb51b073f060000), f64::from_bits(0x3d383f69278e686a)),
    (f64::from_bits(0x3fed41d41d41d41d), f64::from_bits(0x3fb6f0d28ae58000), f64::from_bits(0xbd34b4641b664613)),
    (f64::from_bits(0x3fed0cb58f6ec074), f64::from_bits(0x3fb8c345d6318000), f64::from_bits(0x3d3b20f5acb42a66)),
    (f64::from_bits(0x3fecd85689039b0b), f64::from_bits(0x3fba926d3a4ac000), f64::from_bits(0x3d3563650bd22a9c)),
    (f64::from_bits(0x3feca4b3055ee191), f64::from_bits(0x3fbc5e548f5bc000), f64::from_bits(0x3d1d0c57585fbe06)),
    (f64::from_bits(0x3fec71c71c71c71c), f64::from_bits(0x3fbe27076e2b0000), f64::from_bits(0xbd2a342c2af0003c)),
    (f64::from_bits(0x3fec3f8f01c3f8f0), f64::from_bits(0x3fbfec9131dc0000), f64::from_bits(0xbd354555d1ae6607)),
    (f64::from_bits(0x3fec0e070381c0e0), f64::from_bits(0x3fc0d77e7cd08000), f64::from_bits(0x3d3cb2cd2ee2f482)),
    (f64::from_bits(0x3febdd2b899406f7), f64::from_bits(0x3fc1b72ad52f6000), f64::from_bits(0x3d2e80a41811a396)),
    (f64::from_bits(0x3febacf914c1bad0), f64::from_bits(0x3fc29552f8200000), f64::from_bits(0xbd35b967f4471dfc)),
    (f64::from_bits(0x3feb7d6c3dda338b), f64::from_bits(0x3fc371fc201e8000), f64::from_bits(0x3d3ee8779b2d8abc)),
    (f64::from_bits(0x3feb4e81b4e81b4f), f64::from_bits(0x3fc44d2b6ccb8000), f64::from_bits(0xbd170cc16135783c)),
    (f64::from_bits(0x3feb2036406c80d9), f64::from_bits(0x3fc526e5e3a1c000), f64::from_bits(0xbd3790ba37fc5238)),
    (f64::from_bits(0x3feaf286bca1af28), f64::from_bits(0x3fc5ff3070a7a000), f64::from_bits(0xbd38586f183bebf2)),
    (f64::from_bits(0x3feac5701ac5701b), f64::from_bits(0x3fc6d60fe719e000), f64::from_bits(0xbd3bc6e557134767)),
    (f64::from_bits(0x3fea98ef606a63be), f64::from_bits(0x3fc7ab890210e000), f64::from_bits(0xbd2bdb9072534a58)),
    (f64::from_bits(0x3fea6d01a6d01a6d), f64::from_bits(0x3fc87fa06520c000), f64::from_bits(0x3d322120401202fc)),
    (f64::from_bits(0x3fea41a41a41a41a), f64::from_bits(0x3fc9525a9cf46000), f64::from_bits(0xbd3297137d9f158f)),
    (f64::from_bits(0x3fea16d3f97a4b02), f64::from_bits(0x3fca23bc1fe2c000), f64::from_bits(0xbd3539cd91dc9f0b)),
    (f64::from_bits(0x3fe9ec8e951033d9), f64::from_bits(0x3fcaf3c94e80c000), f64::from_bits(0xbcba4e633fcd9066)),
    (f64::from_bits(0x3fe9c2d14ee4a102), f64::from_bits(0x3fcbc286742d8000), f64::from_bits(0x3d39ac53f39d121c)),
    (f64::from_bits(0x3fe999999999999a), f64::from_bits(0x3fcc8ff7c79aa000), f64::from_bits(0xbd27794f689f8434)),
    (f64::from_bits(0x3fe970e4f80cb872), f64::from_bits(0x3fcd5c216b4fc000), f64::from_bits(0xbd21ba91bbca681b)),
    (f64::from_bits(0x3fe948b0fcd6e9e0), f64::from_bits(0x3fce27076e2b0000), f64::from_bits(0xbd3a342c2af0003c)),
    (f64::from_bits(0x3fe920fb49d0e229), f64::from_bits(0x3fcef0adcbdc6000), f64::from_bits(0xbd2b26b79c86af24)),
    (f64::from_bits(0x3fe8f9c18f9c18fa), f64::from_bits(0x3fcfb9186d5e4000), f64::from_bits(0xbd0d572aab993c87)),
    (f64::from_bits(0x3fe8d3018d3018d3), f64::from_bits(0x3fd0402594b4d000), f64::from_bits(0x3cf036b89ef42d7f)),
    (f64::from_bits(0x3fe8acb90f6bf3aa), f64::from_bits(0x3fd0a324e2739000), f64::from_bits(0x3d0c6bee7ef4030e)),
    (f64::from_bits(0x3fe886e5f0abb04a), f64::from_bits(0x3fd1058bf9ae5000), f64::from_bits(0xbd34ab9d817d52cd)),
    (f64::from_bits(0x3fe8618618618618), f64::from_bits(0x3fd1675cababa000), f64::from_bits(0x3d38380e731f55c4)),
    (f64::from_bits(0x3fe83c977ab2bedd), f64::from_bits(0x3fd1c898c169a000), f64::from_bits(0xbd381410e5c62aff)),
    (f64::from_bits(0x3fe8181818181818), f64::from_bits(0x3fd22941fbcf8000), f64::from_bits(0xbd3a6976f5eb0963)),
    (f64::from_bits(0x3fe7f405fd017f40), f64::from_bits(0x3fd2895a13de8000), f64::from_bits(0x3d3a8d7ad24c13f0)),
    (f64::from_bits(0x3fe7d05f417d05f4), f64::from_bits(0x3fd2e8e2bae12000), f64::from_bits(0xbd267b1e99b72bd8)),
    (f64::from_bits(0x3fe7ad2208e0ecc3), f64::from_bits(0x3fd347dd9a988000), f64::from_bits(0xbd25594dd4c58092)),
    (f64::from_bits(0x3fe78a4c8178a4c8), f64::from_bits(0x3fd3a64c55694000), f64::from_bits(0x3d37a71cbcd735d0)),
    (f64::from_bits(0x3fe767dce434a9b1), f64::from_bits(0x3fd404308686a000), f64::from_bits(0x3d3f8ef43049f7d3)),
    (f64::from_bits(0x3fe745d1745d1746), f64::from_bits(0x3fd4618bc21c6000), f64::from_bits(0xbd13d82f484c84cc)),
    (f64::from_bits(0x3fe724287f46debc), f64::from_bits(0x3fd4be5f95778000), f64::from_bits(0xbd3d7c92cd9ad824)),
    (f64::from_bits(0x3fe702e05c0b8170), f64::from_bits(0x3fd51aad872e0000), f64::from_bits(0xbd3f4bd8db0a7cc1)),
    (f64::from_bits(0x3fe6e1f76b4337c7), f64::from_bits(0x3fd5767717456000), f64::from_bits(0xbd364ead9524d7ca)),
    (f64::from_bits(0x3fe6c16c16c16c17), f64::from_bits(0x3fd5d1bdbf581000), f64::from_bits(0xbd38d6bdc9c7c238)),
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

    /// Checks `ours` against `std` on `n` arguments from `arg`: never more than one ulp
    /// apart, and equal in at least `agree` of the cases. glibc's exp and ln are within
    /// about 0.502 ulp, so a disagreement means the two straddle a rounding boundary; a
    /// function off by more than half an ulp anywhere systematic would fail `agree`.
    fn compare_fn(
        name: &str,
        n: usize,
        agree: f64,
        mut arg: impl FnMut(&mut Uniform) -> f64,
        ours: fn(f64) -> f64,
        std: fn(f64) -> f64,
    ) {
        let mut u = Uniform(0x5eed ^ n as u64 ^ (agree.to_bits() << 7));
        let mut differ = 0;
        for _ in 0..n {
            let x = arg(&mut u);
            let (a, b) = (ours(x), std(x));
            let d = ulps(a, b);
            assert!(d <= 1, "{name}({x:e}) = {a:e}, std {b:e}: {d} ulps");
            differ += (d != 0) as usize;
        }
        let share = 1.0 - differ as f64 / n as f64;
        assert!(share >= agree, "{name}: agrees with std in {share} of cases, want ≥ {agree}");
    }

    #[test]
    fn exp_within_an_ulp_of_std() {
        // The whole range with normal results, the atmosphere's and added mass's arguments
        // (|x| < 30), and tiny arguments of every magnitude.
        compare_fn("exp", N, 0.998, |u| -708.0 + 1417.7 * u.next(), exp, f64::exp);
        compare_fn("exp", N, 0.998, |u| -30.0 + 60.0 * u.next(), exp, f64::exp);
        compare_fn("exp", N, 0.998, |u| (u.next() - 0.5) * 2f64.powi(-(u.next() * 60.0) as i32), exp, f64::exp);
    }

    #[test]
    fn exp_subnormal_results_and_overflow() {
        compare_fn("exp", N / 10, 0.99, |u| -745.2 + 37.0 * u.next(), exp, f64::exp);
        compare_fn("exp", N / 10, 0.99, |u| 704.0 + 5.8 * u.next(), exp, f64::exp);
        assert_eq!(exp(709.79), f64::INFINITY);
        assert_eq!(exp(-745.14), 0.0);
        assert_eq!(exp(-745.13), f64::from_bits(1));
        assert_eq!(exp(f64::MAX), f64::INFINITY);
        assert_eq!(exp(f64::MIN), 0.0);
    }

    #[test]
    fn exp_special_cases() {
        assert_eq!(exp(0.0).to_bits(), 1f64.to_bits());
        assert_eq!(exp(-0.0).to_bits(), 1f64.to_bits());
        assert_eq!(exp(f64::INFINITY), f64::INFINITY);
        assert_eq!(exp(f64::NEG_INFINITY).to_bits(), 0);
        assert!(exp(f64::NAN).is_nan());
        assert_eq!(exp(1.0), std::f64::consts::E);
        assert_eq!(exp(f64::from_bits(1)), 1.0);
        assert_eq!(exp(-f64::from_bits(1)), 1.0);
    }

    #[test]
    fn ln_within_an_ulp_of_std() {
        // Positive normal doubles of every exponent (uniform bit patterns), the
        // atmosphere's temperature ratios, canopy Dp² from 1e-4 to 1e4 m², and 1 ± tiny.
        let normal = |u: &mut Uniform| f64::from_bits(0x0010_0000_0000_0000 + u.bits() % 0x7fe0_0000_0000_0000);
        compare_fn("ln", N, 0.998, normal, ln, f64::ln);
        compare_fn("ln", N, 0.998, |u| 0.5 + 1.5 * u.next(), ln, f64::ln);
        compare_fn("ln", N, 0.998, |u| 10f64.powf(-4.0 + 8.0 * u.next()), ln, f64::ln);
        compare_fn("ln", N, 0.998, |u| 1.0 + (u.next() - 0.5) * 2f64.powi(-(u.next() * 52.0) as i32), ln, f64::ln);
    }

    #[test]
    fn ln_subnormal_and_special_cases() {
        compare_fn("ln", N / 10, 0.99, |u| f64::from_bits(1 + u.bits() % 0x000f_ffff_ffff_ffff), ln, f64::ln);
        assert_eq!(ln(1.0).to_bits(), 0);
        assert_eq!(ln(0.0), f64::NEG_INFINITY);
        assert_eq!(ln(-0.0), f64::NEG_INFINITY);
        assert_eq!(ln(f64::INFINITY), f64::INFINITY);
        assert!(ln(-1.0).is_nan());
        assert!(ln(-f64::from_bits(1)).is_nan());
        assert!(ln(f64::NEG_INFINITY).is_nan());
        assert!(ln(f64::NAN).is_nan());
        assert_eq!(ln(std::f64::consts::E), 1.0);
        assert_eq!(ln(2.0), std::f64::consts::LN_2);
        assert_eq!(ln(f64::MAX), f64::MAX.ln());
        assert_eq!(ln(f64::from_bits(1)), f64::from_bits(1).ln());
    }

    /// The tables against std, within an ulp: catches a mistyped entry (the tests above
    /// would only catch it for arguments that read it).
    #[test]
    fn tables_match_std() {
        for (j, &(hi, lo)) in EXP_PAIRS.iter().enumerate() {
            assert!(ulps(hi + lo, (j as f64 / 128.0).exp2()) <= 1, "2^({j}/128)");
            assert!(lo.abs() <= hi * f64::EPSILON / 2.0, "2^({j}/128): lo is hi's rounding error");
        }
        for (i, &(inv_c, hi, lo)) in LN_TABLE.iter().enumerate() {
            let c = if i < 75 { (181 + i) as f64 / 256.0 } else { (128 + i - 75) as f64 / 128.0 };
            assert_eq!(f64::from_bits((LN_TABLE_FIRST + i as u64) << 45), c);
            assert!(ulps(inv_c, 1.0 / c) <= 0, "1/c, c = {c}");
            assert_eq!((hi * 2f64.powi(42)).fract(), 0.0, "ln {c} on the 2^-42 grid");
            if c != 1.0 {
                assert!(ulps(hi + lo, c.ln()) <= 1, "ln {c}");
            }
            assert!(lo.abs() <= 2f64.powi(-43), "ln {c}: lo is under half the grid");
        }
        assert!(ulps(LN2_HI + LN2_LO, std::f64::consts::LN_2) == 0);
        assert!(ulps(LN2_128_HI + LN2_128_LO, std::f64::consts::LN_2 / 128.0) == 0);
    }
}
