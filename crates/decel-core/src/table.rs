//! Gridded tables with multilinear interpolation, clamped at the edges (model.md
//! section 6: aerodynamic coefficients over roll, angle of attack and Mach).
//!
//! Conventions:
//!
//! - A [`Grid`] is a non-empty, finite, strictly increasing list of points. A
//!   one-point grid means "no dependence on this variable": any x gives that point's
//!   value, and it never counts as a clamp.
//! - [`Grid::locate`] finds the interval and fraction once; the `eval_loc` methods take
//!   those [`Loc`]s, so several tables on the same grids (the six coefficients) share
//!   one lookup. A `Loc` must come from the grid of the same dimension of the table
//!   it is used with.
//! - Outside the grid the value is held at the edge (no extrapolation) and the `Loc`
//!   says `clamped`, so the caller can report it; x exactly on an edge is not a clamp.
//!   A NaN coordinate gives a NaN value (it is not silently clamped).
//! - Values are row-major: `Table2` index `[i0][i1]` is `i0*n1 + i1`, `Table3`
//!   `[i0][i1][i2]` is `(i0*n1 + i1)*n2 + i2`.
//! - Interpolation uses `(1 − t)·a + t·b`, exact at both nodes, so node values are
//!   reproduced exactly and a clamp returns exactly the edge value.
//!
//! Construction allocates; `locate` and every `eval` do not.

use std::fmt;

/// Why a grid or table could not be built. The messages are meant to follow a key
/// path given by the caller (e.g. `aero.ca: expected 5 x 11 x 7 values, got 5 x 11 x 6`).
#[derive(Clone, Debug, PartialEq)]
pub enum TableError {
    /// A grid with no points.
    EmptyGrid,
    /// A grid point that is NaN or infinite.
    GridNotFinite {
        /// Index of the offending point.
        index: usize,
    },
    /// A grid point not greater than its predecessor.
    GridNotIncreasing {
        /// Index of the offending point.
        index: usize,
        /// Its value.
        value: f64,
        /// The previous point's value.
        previous: f64,
    },
    /// Values of the wrong shape. `expected` is the grid dimensions; `got` is the
    /// length of a flat vector, or for nested vectors the lengths found along the first
    /// level that disagrees (`at` gives that sub-vector's indices, empty when the
    /// outermost length is wrong or the input was flat).
    Shape {
        /// Dimensions the grids require.
        expected: Vec<usize>,
        /// Dimensions (or flat length) found.
        got: Vec<usize>,
        /// Index path of the first sub-vector of the wrong length.
        at: Vec<usize>,
    },
    /// A value that is NaN or infinite, at this index path.
    NotFinite {
        /// Index path of the value.
        index: Vec<usize>,
    },
}

fn write_dims(f: &mut fmt::Formatter<'_>, dims: &[usize]) -> fmt::Result {
    for (k, d) in dims.iter().enumerate() {
        if k > 0 {
            f.write_str(" x ")?;
        }
        write!(f, "{d}")?;
    }
    Ok(())
}

fn write_index(f: &mut fmt::Formatter<'_>, index: &[usize]) -> fmt::Result {
    for i in index {
        write!(f, "[{i}]")?;
    }
    Ok(())
}

impl fmt::Display for TableError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            TableError::EmptyGrid => f.write_str("grid has no points"),
            TableError::GridNotFinite { index } => {
                write!(f, "grid point [{index}] is not finite")
            }
            TableError::GridNotIncreasing { index, value, previous } => {
                write!(f, "grid points must increase strictly: point [{index}] = {value} follows {previous}")
            }
            TableError::Shape { expected, got, at } => {
                f.write_str("expected ")?;
                write_dims(f, expected)?;
                f.write_str(" values, got ")?;
                write_dims(f, got)?;
                if !at.is_empty() {
                    f.write_str(" (at ")?;
                    write_index(f, at)?;
                    f.write_str(")")?;
                }
                Ok(())
            }
            TableError::NotFinite { index } => {
                f.write_str("value at ")?;
                write_index(f, index)?;
                f.write_str(" is not finite")
            }
        }
    }
}

impl std::error::Error for TableError {}

/// Where a coordinate falls on a grid.
#[derive(Clone, Copy, Debug)]
pub struct Loc {
    /// Interval index: the value lies between points `i` and `i + 1` (0 for a one-point
    /// grid).
    pub i: usize,
    /// Fraction of the way from point `i` to `i + 1`, in [0, 1] (NaN for a NaN input).
    pub frac: f64,
    /// The coordinate was outside the grid and has been held at the edge.
    pub clamped: bool,
}

/// Strictly increasing interpolation points of one dimension.
#[derive(Clone, Debug)]
pub struct Grid {
    points: Vec<f64>,
    /// Where [`Grid::locate`] starts its search: the range split into equal buckets no
    /// wider than the narrowest interval (at most [`MAX_BUCKETS`]); `start[b]` is an
    /// interval at or below every coordinate of bucket b, so a step or two forward finds
    /// the interval (the binary search's answer, bit for bit, at a fraction of its cost).
    start: Vec<u32>,
    inv_width: f64,
    /// (p[i], 1/(p[i+1] − p[i])) per point (the last's reciprocal 0): [`Grid::locate`]'s
    /// fraction is a product, not a division (model.md 6), and the scan, the lower node
    /// and its reciprocal read one array (one bounds check, not two).
    nodes: Vec<[f64; 2]>,
    /// The first and last points, for the clamps' tests (no array read).
    first: f64,
    last: f64,
}

/// At most this many buckets per grid (a few kB); a grid with a finer interval scans on.
const MAX_BUCKETS: usize = 512;

impl Grid {
    /// A grid from its points: non-empty, finite, strictly increasing.
    pub fn new(points: Vec<f64>) -> Result<Grid, TableError> {
        if points.is_empty() {
            return Err(TableError::EmptyGrid);
        }
        for (index, &p) in points.iter().enumerate() {
            if !p.is_finite() {
                return Err(TableError::GridNotFinite { index });
            }
            if index > 0 && p <= points[index - 1] {
                return Err(TableError::GridNotIncreasing { index, value: p, previous: points[index - 1] });
            }
        }
        let (start, inv_width) = Grid::buckets(&points);
        let inv_step = |i: usize| points.get(i + 1).map_or(0.0, |&q| 1.0 / (q - points[i]));
        let nodes = (0..points.len()).map(|i| [points[i], inv_step(i)]).collect();
        let (first, last) = (points[0], points[points.len() - 1]);
        Ok(Grid { points, start, inv_width, nodes, first, last })
    }

    /// The search's starting intervals: for each bucket the interval holding a point a
    /// millionth of its width below its lower edge (far more than the rounding of
    /// (x − p0)/width, some 1e-13 of a width), so it is at or below any x put in it.
    fn buckets(p: &[f64]) -> (Vec<u32>, f64) {
        let n = p.len();
        if n < 3 {
            return (vec![0], 0.0);
        }
        let range = p[n - 1] - p[0];
        let narrowest = p.windows(2).map(|w| w[1] - w[0]).fold(f64::INFINITY, f64::min);
        let count = ((range / narrowest).ceil() as usize).clamp(1, MAX_BUCKETS);
        let width = range / count as f64;
        let start = (0..count)
            .map(|b| {
                let edge = p[0] + (b as f64 - 1e-6) * width;
                p.partition_point(|&v| v <= edge).saturating_sub(1).min(n - 2) as u32
            })
            .collect();
        (start, 1.0 / width)
    }

    /// Number of points.
    #[inline]
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// Always false (a grid has at least one point); for API symmetry with `len`.
    #[inline]
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// The points.
    #[inline]
    pub fn points(&self) -> &[f64] {
        &self.points
    }

    /// Interval and fraction of `x`, clamped to the grid (binary search, no allocation).
    #[inline(always)]
    pub fn locate(&self, x: f64) -> Loc {
        let p = &self.nodes;
        let n = p.len();
        if n == 1 {
            return Loc { i: 0, frac: 0.0, clamped: false };
        }
        if x <= self.first {
            return Loc { i: 0, frac: 0.0, clamped: x < self.first };
        }
        if x >= self.last {
            return Loc { i: n - 2, frac: 1.0, clamped: x > self.last };
        }
        // p[0] < x < p[n-1]: the interval is the last i with p[i] ≤ x, at or after the
        // bucket's start, and before n − 1 (p[n-1] > x ends the scan).
        // (As u32: the bucket is below MAX_BUCKETS + 1, and a 32-bit conversion is cheaper.)
        // A NaN x passed both tests above and lands here without a test of its own: it
        // converts to bucket 0, whose start is interval 0, the scan stops at once
        // (p[1] ≤ NaN is false) and the fraction is NaN: Loc { i: 0, frac: NaN }.
        let b = ((x - self.first) * self.inv_width) as u32 as usize;
        let mut i = *self.start.get(b).or(self.start.last()).expect("a grid has a bucket") as usize;
        while p[i + 1][0] <= x {
            i += 1;
        }
        let [lower, inv_step] = p[i];
        Loc { i, frac: (x - lower) * inv_step, clamped: false }
    }
}

/// From a node to the next along a dimension of `n` points whose nodes are `stride` apart
/// in the values: 0 on a one-point grid (the upper node is the only one).
fn step(n: usize, stride: usize) -> usize {
    if n > 1 {
        stride
    } else {
        0
    }
}

/// `(1 − t)·a + t·b`: exact at t = 0 and t = 1.
#[inline]
fn lerp(a: f64, b: f64, t: f64) -> f64 {
    (1.0 - t) * a + t * b
}

/// The upper node of an interval, staying on the only node of a one-point grid.
#[inline]
fn upper(i: usize, n: usize) -> usize {
    if n > 1 {
        i + 1
    } else {
        i
    }
}

fn check_finite(values: &[f64], dims: &[usize]) -> Result<(), TableError> {
    match values.iter().position(|v| !v.is_finite()) {
        None => Ok(()),
        Some(flat) => {
            // Unravel the row-major index.
            let mut index = vec![0; dims.len()];
            let mut rest = flat;
            for k in (0..dims.len()).rev() {
                index[k] = rest % dims[k];
                rest /= dims[k];
            }
            Err(TableError::NotFinite { index })
        }
    }
}

fn check_len(values: &[f64], dims: &[usize]) -> Result<(), TableError> {
    let expected: usize = dims.iter().product();
    if values.len() != expected {
        return Err(TableError::Shape { expected: dims.to_vec(), got: vec![values.len()], at: Vec::new() });
    }
    Ok(())
}

/// A table of one variable.
#[derive(Clone, Debug)]
pub struct Table1 {
    grid: Grid,
    values: Vec<f64>,
}

impl Table1 {
    /// A table from its grid and one value per point.
    pub fn new(grid: Grid, values: Vec<f64>) -> Result<Table1, TableError> {
        let dims = [grid.len()];
        check_len(&values, &dims)?;
        check_finite(&values, &dims)?;
        Ok(Table1 { grid, values })
    }

    /// The grid.
    #[inline]
    pub fn grid(&self) -> &Grid {
        &self.grid
    }

    /// The values.
    #[inline]
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// Value at a precomputed location on [`Table1::grid`].
    #[inline]
    pub fn eval_loc(&self, l: Loc) -> f64 {
        let n = self.values.len();
        lerp(self.values[l.i], self.values[upper(l.i, n)], l.frac)
    }

    /// Value at `x` and whether `x` was clamped.
    #[inline]
    pub fn eval(&self, x: f64) -> (f64, bool) {
        let l = self.grid.locate(x);
        (self.eval_loc(l), l.clamped)
    }

    /// Multiplies every value by `factor` (Monte Carlo dispersions).
    pub fn scale(&mut self, factor: f64) {
        self.values.iter_mut().for_each(|v| *v *= factor);
    }
}

/// Where a lookup falls in a [`Table2`]: the lower corner's offset, the steps to the
/// others and the fractions; the same for every table on the same grids.
#[derive(Clone, Copy, Debug)]
pub struct Corners2 {
    base: usize,
    n1: usize,
    len: usize,
    steps: [usize; 2],
    f0: f64,
    f1: f64,
}

/// A table of two variables, values row-major `[i0][i1]`.
#[derive(Clone, Debug)]
pub struct Table2 {
    g0: Grid,
    g1: Grid,
    values: Vec<f64>,
    /// From a node to the next along each dimension in `values` (0 on a one-point grid).
    steps: [usize; 2],
}

impl Table2 {
    /// A table from its grids and the flat row-major values.
    pub fn new(g0: Grid, g1: Grid, values: Vec<f64>) -> Result<Table2, TableError> {
        let dims = [g0.len(), g1.len()];
        check_len(&values, &dims)?;
        check_finite(&values, &dims)?;
        let steps = [step(dims[0], dims[1]), step(dims[1], 1)];
        Ok(Table2 { g0, g1, values, steps })
    }

    /// A table from nested rows, `values[i0][i1]`.
    pub fn from_nested(g0: Grid, g1: Grid, values: Vec<Vec<f64>>) -> Result<Table2, TableError> {
        let expected = vec![g0.len(), g1.len()];
        if values.len() != expected[0] {
            let got = vec![values.len(), values.first().map_or(0, Vec::len)];
            return Err(TableError::Shape { expected, got, at: Vec::new() });
        }
        if let Some(i) = values.iter().position(|r| r.len() != expected[1]) {
            let got = vec![values.len(), values[i].len()];
            return Err(TableError::Shape { expected, got, at: vec![i] });
        }
        Table2::new(g0, g1, values.concat())
    }

    /// The first grid.
    #[inline]
    pub fn g0(&self) -> &Grid {
        &self.g0
    }

    /// The second grid.
    #[inline]
    pub fn g1(&self) -> &Grid {
        &self.g1
    }

    /// The flat values.
    #[inline]
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// Value at precomputed locations on [`Table2::g0`], [`Table2::g1`].
    #[inline]
    pub fn eval_loc(&self, l0: Loc, l1: Loc) -> f64 {
        self.eval_corners(&self.corners(l0, l1))
    }

    /// The corners of a lookup at these locations, shared by every table on the same
    /// grids ([`Table2::eval_corners`]).
    #[inline(always)]
    pub fn corners(&self, l0: Loc, l1: Loc) -> Corners2 {
        let n1 = self.g1.len();
        Corners2 { base: l0.i * n1 + l1.i, n1, len: self.values.len(), steps: self.steps, f0: l0.frac, f1: l1.frac }
    }

    /// [`Table2::eval_loc`] bit for bit at corners from a table on the same grids (checked in
    /// debug builds: the same row length and number of values; every index is checked always).
    #[inline(always)]
    pub fn eval_corners(&self, c: &Corners2) -> f64 {
        debug_assert!(c.n1 == self.g1.len() && c.len == self.values.len(), "corners of a table on other grids");
        let [s0, s1] = c.steps;
        let v = &self.values;
        let lo = lerp(v[c.base], v[c.base + s1], c.f1);
        let hi = lerp(v[c.base + s0], v[c.base + s0 + s1], c.f1);
        lerp(lo, hi, c.f0)
    }

    /// Value at `(x0, x1)` and whether either coordinate was clamped.
    #[inline]
    pub fn eval(&self, x0: f64, x1: f64) -> (f64, bool) {
        let (l0, l1) = (self.g0.locate(x0), self.g1.locate(x1));
        (self.eval_loc(l0, l1), l0.clamped || l1.clamped)
    }

    /// Multiplies every value by `factor` (Monte Carlo dispersions).
    pub fn scale(&mut self, factor: f64) {
        self.values.iter_mut().for_each(|v| *v *= factor);
    }
}

/// Where a lookup falls in a two-dimensional kernel: the lower corner's offset in its
/// reduced values, its rows' length and the fractions along the kept dimensions.
#[derive(Clone, Copy, Debug)]
pub struct Corners {
    lo: usize,
    n: usize,
    fa: f64,
    fb: f64,
    /// For the debug check that a table shares the layout.
    layout: ([usize; 2], usize),
}

impl Corners {
    #[inline(always)]
    fn of(a: Loc, b: Loc, kernel: Kernel) -> Corners {
        let Kernel::Two { dims, n } = kernel else { unreachable!("a two-dimensional kernel") };
        Corners { lo: a.i * n + b.i, n, fa: a.frac, fb: b.frac, layout: (dims, n) }
    }
}

/// A table of three variables, values row-major `[i0][i1][i2]`.
#[derive(Clone, Debug)]
pub struct Table3 {
    g0: Grid,
    g1: Grid,
    g2: Grid,
    values: Vec<f64>,
    /// From a node to the next along each dimension in `values` (0 on a one-point grid).
    steps: [usize; 3],
    /// The interpolation actually done: the dimensions the values depend on.
    kernel: Kernel,
    /// The values over the kept dimensions of a reduced kernel (empty for `Full`).
    reduced: Vec<f64>,
}

/// A table's values over only the dimensions they depend on. A dimension is *degenerate*
/// when every line of values along it holds one value (bit for bit), as the roll grid of
/// an axisymmetric body's tables: interpolating along it is `(1 − t)·a + t·a`, which is `a`
/// to rounding, so it is dropped once at construction and the lookup interpolates the
/// others in the same order. The results are those of the full interpolation to at most
/// an ulp or two; a clamp is still flagged by the caller's [`Loc`], and a NaN coordinate on
/// a dropped dimension still gives NaN.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Kernel {
    /// Every dimension counts: the full trilinear lookup.
    Full,
    /// No dimension counts: one value.
    Zero(f64),
    /// Along dimension `dim` only.
    One { dim: usize },
    /// Over dimensions `dims` (in order), the second of `n` points, row-major.
    Two { dims: [usize; 2], n: usize },
}

/// Whether dimension `k` of row-major values of dimensions `dims` is degenerate.
fn degenerate(values: &[f64], dims: [usize; 3], k: usize) -> bool {
    let stride: usize = dims[k + 1..].iter().product();
    values.iter().enumerate().all(|(flat, v)| {
        let i = flat / stride % dims[k];
        i == 0 || v.to_bits() == values[flat - i * stride].to_bits()
    })
}

impl Kernel {
    /// The kernel of row-major values of dimensions `dims`, with its reduced values.
    fn of(values: &[f64], dims: [usize; 3]) -> (Kernel, Vec<f64>) {
        let keep: Vec<usize> = (0..3).filter(|&k| dims[k] > 1 && !degenerate(values, dims, k)).collect();
        if keep.len() == 3 {
            return (Kernel::Full, Vec::new());
        }
        let strides = [dims[1] * dims[2], dims[2], 1];
        let kept = keep.len();
        let mut d = [0; 2];
        let mut lens = [1; 2];
        for (j, &k) in keep.iter().enumerate() {
            d[j] = k;
            lens[j] = dims[k];
        }
        // Index 0 along every dropped dimension.
        let mut reduced = Vec::with_capacity(lens[0] * lens[1]);
        for i in 0..lens[0] {
            for j in 0..lens[1] {
                let at = |jj: usize, idx: usize| if kept > jj { idx * strides[d[jj]] } else { 0 };
                reduced.push(values[at(0, i) + at(1, j)]);
            }
        }
        let kernel = match kept {
            0 => Kernel::Zero(reduced[0]),
            1 => Kernel::One { dim: d[0] },
            _ => Kernel::Two { dims: d, n: lens[1] },
        };
        (kernel, reduced)
    }
}

impl Table3 {
    /// A table from its grids and the flat row-major values.
    pub fn new(g0: Grid, g1: Grid, g2: Grid, values: Vec<f64>) -> Result<Table3, TableError> {
        let dims = [g0.len(), g1.len(), g2.len()];
        check_len(&values, &dims)?;
        check_finite(&values, &dims)?;
        let (kernel, reduced) = Kernel::of(&values, dims);
        let steps = [step(dims[0], dims[1] * dims[2]), step(dims[1], dims[2]), step(dims[2], 1)];
        Ok(Table3 { g0, g1, g2, values, steps, kernel, reduced })
    }

    /// A table from nested vectors, `values[i0][i1][i2]`. A wrong length is reported at
    /// the outermost level where it occurs, e.g. "expected 5 x 11 x 7 values, got
    /// 5 x 11 x 6 (at [2][3])".
    pub fn from_nested(g0: Grid, g1: Grid, g2: Grid, values: Vec<Vec<Vec<f64>>>) -> Result<Table3, TableError> {
        let expected = vec![g0.len(), g1.len(), g2.len()];
        let first_len = |v: &Vec<Vec<f64>>| v.first().map_or(0, Vec::len);
        if values.len() != expected[0] {
            let got = vec![values.len(), values.first().map_or(0, Vec::len), values.first().map_or(0, first_len)];
            return Err(TableError::Shape { expected, got, at: Vec::new() });
        }
        if let Some(i) = values.iter().position(|m| m.len() != expected[1]) {
            let got = vec![values.len(), values[i].len(), first_len(&values[i])];
            return Err(TableError::Shape { expected, got, at: vec![i] });
        }
        for (i, m) in values.iter().enumerate() {
            if let Some(j) = m.iter().position(|r| r.len() != expected[2]) {
                let got = vec![values.len(), m.len(), m[j].len()];
                return Err(TableError::Shape { expected, got, at: vec![i, j] });
            }
        }
        let flat: Vec<f64> = values.into_iter().flatten().flatten().collect();
        Table3::new(g0, g1, g2, flat)
    }

    /// The first grid.
    #[inline]
    pub fn g0(&self) -> &Grid {
        &self.g0
    }

    /// The second grid.
    #[inline]
    pub fn g1(&self) -> &Grid {
        &self.g1
    }

    /// The third grid.
    #[inline]
    pub fn g2(&self) -> &Grid {
        &self.g2
    }

    /// The flat values.
    #[inline]
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// Value at precomputed locations on [`Table3::g0`], [`Table3::g1`], [`Table3::g2`].
    #[inline(always)]
    pub fn eval_loc(&self, l0: Loc, l1: Loc, l2: Loc) -> f64 {
        let pick = |d: usize| match d {
            0 => l0,
            1 => l1,
            _ => l2,
        };
        let values = &self.reduced;
        match self.kernel {
            Kernel::Full => self.eval_loc_full(l0, l1, l2),
            // A dropped dimension's NaN coordinate still poisons the value (a one-point
            // grid's never does: its fraction is 0); fractions are in [0, 1] otherwise.
            _ if (l0.frac + l1.frac + l2.frac).is_nan() => f64::NAN,
            Kernel::Zero(v) => v,
            Kernel::One { dim } => {
                let a = pick(dim);
                lerp(values[a.i], values[a.i + 1], a.frac)
            }
            Kernel::Two { dims, .. } => self.eval_corners(&Corners::of(pick(dims[0]), pick(dims[1]), self.kernel)),
        }
    }

    /// The corners of a lookup at these locations when the kernel is two-dimensional and
    /// no dropped coordinate is NaN (else None): what [`Table3::eval_corners`] needs, the
    /// same for every table of the same [`Table3::layout`].
    #[inline(always)]
    pub fn corners(&self, l0: Loc, l1: Loc, l2: Loc) -> Option<Corners> {
        let Kernel::Two { dims, .. } = self.kernel else { return None };
        if (l0.frac + l1.frac + l2.frac).is_nan() {
            return None;
        }
        let pick = |d: usize| match d {
            0 => l0,
            1 => l1,
            _ => l2,
        };
        Some(Corners::of(pick(dims[0]), pick(dims[1]), self.kernel))
    }

    /// The value at corners found by [`Table3::corners`] on a table of this one's layout:
    /// [`Table3::eval_loc`] bit for bit, with the index work done once for all.
    #[inline(always)]
    pub fn eval_corners(&self, c: &Corners) -> f64 {
        debug_assert_eq!(self.layout(), Some(c.layout));
        let v = &self.reduced[c.lo..c.lo + c.n + 2];
        lerp(lerp(v[0], v[1], c.fb), lerp(v[c.n], v[c.n + 1], c.fb), c.fa)
    }

    /// The kept dimensions and row length of a two-dimensional kernel (None otherwise):
    /// tables of one layout share [`Corners`].
    pub fn layout(&self) -> Option<([usize; 2], usize)> {
        match self.kernel {
            Kernel::Two { dims, n } => Some((dims, n)),
            _ => None,
        }
    }

    /// [`Table3::eval_loc`] over every dimension, degenerate or not.
    #[inline]
    fn eval_loc_full(&self, l0: Loc, l1: Loc, l2: Loc) -> f64 {
        let [s0, s1, s2] = self.steps;
        let v = &self.values;
        let base = (l0.i * self.g1.len() + l1.i) * self.g2.len() + l2.i;
        let plane = |o: usize| {
            let lo = lerp(v[o], v[o + s2], l2.frac);
            let hi = lerp(v[o + s1], v[o + s1 + s2], l2.frac);
            lerp(lo, hi, l1.frac)
        };
        lerp(plane(base), plane(base + s0), l0.frac)
    }

    /// Value at `(x0, x1, x2)` and whether any coordinate was clamped.
    #[inline]
    pub fn eval(&self, x0: f64, x1: f64, x2: f64) -> (f64, bool) {
        let (l0, l1, l2) = (self.g0.locate(x0), self.g1.locate(x1), self.g2.locate(x2));
        (self.eval_loc(l0, l1, l2), l0.clamped || l1.clamped || l2.clamped)
    }

    /// Whether the values depend on dimension `k` (0, 1 or 2): it has two points or more
    /// and is not degenerate.
    pub fn depends_on(&self, k: usize) -> bool {
        match self.kernel {
            Kernel::Full => true,
            Kernel::Zero(_) => false,
            Kernel::One { dim } => dim == k,
            Kernel::Two { dims, .. } => dims.contains(&k),
        }
    }

    /// Multiplies every value by `factor` (Monte Carlo dispersions).
    pub fn scale(&mut self, factor: f64) {
        self.values.iter_mut().for_each(|v| *v *= factor);
        let dims = [self.g0.len(), self.g1.len(), self.g2.len()];
        (self.kernel, self.reduced) = Kernel::of(&self.values, dims);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid(p: &[f64]) -> Grid {
        Grid::new(p.to_vec()).unwrap()
    }

    /// A trilinear function (all products of distinct variables present).
    fn f3(x: f64, y: f64, z: f64) -> f64 {
        1.5 - 2.0 * x + 0.75 * y + 3.0 * z + 0.5 * x * y - 1.25 * x * z + 0.3 * y * z + 0.2 * x * y * z
    }

    fn table3_of(g0: &[f64], g1: &[f64], g2: &[f64], f: impl Fn(f64, f64, f64) -> f64) -> Table3 {
        let nested: Vec<Vec<Vec<f64>>> =
            g0.iter().map(|&x| g1.iter().map(|&y| g2.iter().map(|&z| f(x, y, z)).collect()).collect()).collect();
        Table3::from_nested(grid(g0), grid(g1), grid(g2), nested).unwrap()
    }

    const G0: [f64; 5] = [-180.0, -90.0, 0.0, 45.0, 180.0];
    const G1: [f64; 4] = [0.0, 10.0, 25.0, 90.0];
    const G2: [f64; 3] = [0.3, 0.9, 2.5];

    #[test]
    fn grid_validation() {
        assert_eq!(Grid::new(vec![]).unwrap_err(), TableError::EmptyGrid);
        assert_eq!(Grid::new(vec![0.0, f64::NAN]).unwrap_err(), TableError::GridNotFinite { index: 1 });
        let e = Grid::new(vec![0.0, 1.0, 1.0]).unwrap_err();
        assert_eq!(e, TableError::GridNotIncreasing { index: 2, value: 1.0, previous: 1.0 });
        assert_eq!(e.to_string(), "grid points must increase strictly: point [2] = 1 follows 1");
        assert_eq!(grid(&[1.0, 2.0]).len(), 2);
        assert_eq!(grid(&[1.0, 2.0]).points(), &[1.0, 2.0]);
    }

    #[test]
    fn bucketed_locate_is_the_binary_search() {
        // Irregular grids; one with an interval 1e-9 of its range (buckets capped at
        // MAX_BUCKETS, so a search scans on); points on, between and just beside the nodes.
        let grids = [
            vec![0.0, 5.0, 10.0, 20.0, 30.0, 45.0, 60.0, 75.0, 90.0, 105.0, 120.0, 135.0, 150.0, 165.0, 175.0, 180.0],
            vec![0.0, 0.4, 0.6, 0.8, 0.9, 1.0, 1.2, 2.0],
            vec![-3.0, -1e-9, 0.0, 1e-9, 2.0, 2.5, 1e3],
            vec![1.0, 1.5, 1.5000000000000002, 7.0],
        ];
        for p in grids {
            let g = grid(&p);
            let (lo, hi) = (p[0], p[p.len() - 1]);
            let nodes = p.iter().flat_map(|&v| [v, f64::from_bits(v.to_bits() + 1), v.next_down()]);
            let spread = (0..=20_000).map(|k| lo + (hi - lo) * k as f64 / 20_000.0);
            for x in nodes.chain(spread).filter(|&x| x > lo && x < hi) {
                let i = p.partition_point(|&v| v <= x) - 1;
                let l = g.locate(x);
                assert_eq!(l.i, i, "grid {p:?} at {x}");
                assert_eq!(l.frac.to_bits(), ((x - p[i]) * (1.0 / (p[i + 1] - p[i]))).to_bits());
                assert!((0.0..=1.0).contains(&l.frac), "grid {p:?} at {x}: fraction {}", l.frac);
            }
        }
    }

    #[test]
    fn locate_inside_on_nodes_and_outside() {
        let g = grid(&[0.0, 1.0, 3.0, 7.0]);
        // Exact values: the steps are powers of two, so each fraction is exact.
        let l = g.locate(2.0);
        assert_eq!((l.i, l.frac, l.clamped), (1, 0.5, false));
        let l = g.locate(3.0); // interior node: start of the next interval
        assert_eq!((l.i, l.frac, l.clamped), (2, 0.0, false));
        let l = g.locate(0.0);
        assert_eq!((l.i, l.frac, l.clamped), (0, 0.0, false));
        let l = g.locate(7.0); // on the upper edge: not a clamp
        assert_eq!((l.i, l.frac, l.clamped), (2, 1.0, false));
        let l = g.locate(-0.1);
        assert_eq!((l.i, l.frac, l.clamped), (0, 0.0, true));
        let l = g.locate(1e9);
        assert_eq!((l.i, l.frac, l.clamped), (2, 1.0, true));
        // NaN: interval 0, a NaN fraction, no clamp, on a bucketed grid and a two-point one.
        for g in [g, grid(&[0.0, 1.0])] {
            let l = g.locate(f64::NAN);
            assert!(l.i == 0 && l.frac.is_nan() && !l.clamped);
        }
        // One point: no dependence, never clamped.
        let one = grid(&[5.0]);
        for x in [-1e9, 5.0, 1e9] {
            let l = one.locate(x);
            assert_eq!((l.i, l.frac, l.clamped), (0, 0.0, false));
        }
    }

    #[test]
    fn reproduces_node_values() {
        // At nodes every fraction is exactly 0 or 1 and lerp is exact there, so the
        // values come back to ≤ 1e-15 relative (in fact bit for bit).
        let t = table3_of(&G0, &G1, &G2, |x, y, z| (0.01 * x).sin() * (1.0 + y) / z);
        for (i, &x) in G0.iter().enumerate() {
            for (j, &y) in G1.iter().enumerate() {
                for (k, &z) in G2.iter().enumerate() {
                    let want = t.values()[(i * G1.len() + j) * G2.len() + k];
                    let (got, clamped) = t.eval(x, y, z);
                    assert!(!clamped);
                    assert!((got - want).abs() <= 1e-15 * want.abs());
                }
            }
        }
    }

    #[test]
    fn reproduces_multilinear_functions() {
        // Multilinear interpolation is exact for multilinear functions, up to rounding:
        // three nested lerps of values as large as M = max |node value| (≈ 8e3 here),
        // and the reference formula itself, err by a few ulps of M (observed 4e-12, about
        // 4 ulps), so the tolerance is 1e-14·M (some 45 ulps).
        let t3 = table3_of(&G0, &G1, &G2, f3);
        let g2d = |x: f64, y: f64| 2.0 + 0.5 * x - 0.25 * y + 0.125 * x * y;
        let rows: Vec<Vec<f64>> = G0.iter().map(|&x| G1.iter().map(|&y| g2d(x, y)).collect()).collect();
        let t2 = Table2::from_nested(grid(&G0), grid(&G1), rows).unwrap();
        let t1 = Table1::new(grid(&G1), G1.iter().map(|&y| 4.0 - 0.5 * y).collect()).unwrap();
        let max_abs = |v: &[f64]| v.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
        let (m1, m2, m3) = (max_abs(t1.values()), max_abs(t2.values()), max_abs(t3.values()));
        let mut s = 0.1234_f64;
        for _ in 0..500 {
            // Quasi-random points inside the grids.
            s = (s * 997.0 + 0.377).fract();
            let x = -180.0 + 360.0 * s;
            s = (s * 991.0 + 0.519).fract();
            let y = 90.0 * s;
            s = (s * 983.0 + 0.733).fract();
            let z = 0.3 + 2.2 * s;
            let (v3, c3) = t3.eval(x, y, z);
            assert!(!c3 && (v3 - f3(x, y, z)).abs() <= 1e-14 * m3, "{x} {y} {z}");
            let (v2, c2) = t2.eval(x, y);
            assert!(!c2 && (v2 - g2d(x, y)).abs() <= 1e-14 * m2);
            let (v1, c1) = t1.eval(y);
            assert!(!c1 && (v1 - (4.0 - 0.5 * y)).abs() <= 1e-14 * m1);
        }
    }

    #[test]
    fn shared_locs_give_the_same_values() {
        // eval_loc with one locate per grid equals eval: identical arithmetic, exact.
        let a = table3_of(&G0, &G1, &G2, f3);
        let b = table3_of(&G0, &G1, &G2, |x, y, z| f3(y, x, z));
        let (x, y, z) = (30.0, 12.0, 1.1);
        let (l0, l1, l2) = (a.g0().locate(x), a.g1().locate(y), a.g2().locate(z));
        assert_eq!(a.eval_loc(l0, l1, l2), a.eval(x, y, z).0);
        assert_eq!(b.eval_loc(l0, l1, l2), b.eval(x, y, z).0);
    }

    #[test]
    fn clamps_at_edges_with_the_flag() {
        // Outside, the value is exactly the edge value (fractions 0 or 1, exact lerp).
        let t = table3_of(&G0, &G1, &G2, f3);
        let (v, c) = t.eval(200.0, 45.0, 5.0);
        let (edge, ce) = t.eval(180.0, 45.0, 2.5);
        assert!(c && !ce);
        assert_eq!(v, edge);
        let (v, c) = t.eval(0.0, -5.0, 0.5);
        assert!(c);
        assert_eq!(v, t.eval(0.0, 0.0, 0.5).0);
        let t1 = Table1::new(grid(&[0.0, 1.0]), vec![2.0, 3.0]).unwrap();
        assert_eq!(t1.eval(-1.0), (2.0, true));
        assert_eq!(t1.eval(1.0), (3.0, false));
        assert_eq!(t1.eval(2.0), (3.0, true));
        // NaN propagates rather than being clamped away.
        assert!(t1.eval(f64::NAN).0.is_nan());
    }

    #[test]
    fn one_point_dimensions() {
        // A one-point grid ignores its coordinate; the other dimensions interpolate
        // as usual (exact: linear data on exactly representable points).
        let t = table3_of(&[0.0], &[0.0, 10.0], &[1.0], |_, y, _| 1.0 + y);
        assert_eq!(t.eval(-50.0, 5.0, 99.0), (6.0, false));
        let t = table3_of(&[0.0], &[2.0], &[1.0], |_, _, _| 7.5);
        assert_eq!(t.eval(1e6, -1e6, 0.0), (7.5, false));
        let t1 = Table1::new(grid(&[3.0]), vec![0.25]).unwrap();
        assert_eq!(t1.eval(-4.0), (0.25, false));
        let t2 = Table2::new(grid(&[0.0, 1.0]), grid(&[4.0]), vec![1.0, 3.0]).unwrap();
        assert_eq!(t2.eval(0.5, 100.0), (2.0, false));
        assert_eq!(t2.eval(2.0, 100.0), (3.0, true));
    }

    impl Table3 {
        /// The dimensions the lookup interpolates over.
        fn kept(&self) -> Vec<usize> {
            match self.kernel {
                Kernel::Full => vec![0, 1, 2],
                Kernel::Zero(_) => vec![],
                Kernel::One { dim } => vec![dim],
                Kernel::Two { dims, .. } => dims.to_vec(),
            }
        }
    }

    /// Quasi-random points covering each grid and a margin outside it (clamps).
    fn points(n: usize) -> impl Iterator<Item = (f64, f64, f64)> {
        let mut s = 0.4321_f64;
        let mut next = move |lo: f64, hi: f64| {
            s = (s * 997.0 + 0.377).fract();
            let margin = 0.2 * (hi - lo);
            lo - margin + (hi - lo + 2.0 * margin) * s
        };
        (0..n).map(move |_| (next(-180.0, 180.0), next(0.0, 90.0), next(0.3, 2.5)))
    }

    #[test]
    fn degenerate_dimensions_are_dropped_with_the_same_values() {
        // Values that ignore one or two of the variables: each such dimension is dropped,
        // and the lookup equals the full trilinear interpolation inside and outside the
        // grids (clamped, with the same flags). The full one interpolates between equal
        // values along a dropped dimension, (1 − t)·a + t·a, which is a to within an ulp
        // of a; the tolerance is 4 ulps of the largest value, and the values are not
        // multilinear so a dropped lerp of the wrong nodes would err by far more.
        let g = |x: f64, z: f64| (0.013 * x).sin() * (1.0 + z * z) + 0.5 / z;
        let cases: [(Vec<usize>, Box<dyn Fn(f64, f64, f64) -> f64>); 5] = [
            (vec![0, 2], Box::new(move |x, _, z| g(x, z))),
            (vec![1, 2], Box::new(move |_, y, z| g(y, z))),
            (vec![0, 1], Box::new(move |x, y, _| g(x, 0.3 + 0.02 * y))),
            (vec![1], Box::new(move |_, y, _| (0.1 * y).cos())),
            (vec![], Box::new(|_, _, _| -0.75)),
        ];
        for (kept, f) in cases {
            let t = table3_of(&G0, &G1, &G2, f);
            assert_eq!(t.kept(), kept);
            let m = t.values().iter().fold(0.0_f64, |m, v| m.max(v.abs()));
            for (x, y, z) in points(2000) {
                let (l0, l1, l2) = (t.g0().locate(x), t.g1().locate(y), t.g2().locate(z));
                let (fast, full) = (t.eval_loc(l0, l1, l2), t.eval_loc_full(l0, l1, l2));
                assert!((fast - full).abs() <= 4.0 * f64::EPSILON * m, "{kept:?} at {x} {y} {z}: {fast} vs {full}");
            }
            // On the nodes, and clamped beyond them, the values come back exactly.
            assert_eq!(t.eval(200.0, 100.0, 3.0), (t.values()[t.values().len() - 1], true));
            assert_eq!(t.eval(G0[1], G1[2], G2[0]).0, t.values()[(G1.len() + 2) * G2.len()]);
            // A NaN coordinate gives NaN on a dropped dimension too.
            assert!(t.eval(f64::NAN, 5.0, 1.0).0.is_nan() && t.eval(0.0, 5.0, f64::NAN).0.is_nan());
        }
    }

    #[test]
    fn a_dimension_is_dropped_only_when_every_line_along_it_is_constant() {
        let mut v: Vec<Vec<Vec<f64>>> = vec![vec![vec![1.0, 2.0]; 2]; 2];
        let build = |v: &Vec<Vec<Vec<f64>>>| {
            Table3::from_nested(grid(&[0.0, 1.0]), grid(&[0.0, 1.0]), grid(&[0.0, 1.0]), v.clone()).unwrap()
        };
        assert_eq!(build(&v).kept(), vec![2]);
        v[1][1][0] = 1.0 + f64::EPSILON; // one value off the line
        assert_eq!(build(&v).kept(), vec![0, 1, 2]);
        v[1][1][0] = 1.0;
        for plane in &mut v {
            (plane[0][1], plane[1][1]) = (-0.0, 0.0); // equal, but not the same number
        }
        assert_eq!(build(&v).kept(), vec![1, 2]);
        // Scaling keeps the dropped form in step with the values.
        let mut t = table3_of(&G0, &G1, &G2, |x, _, z| x * z);
        t.scale(0.5);
        assert_eq!(t.eval(45.0, 10.0, 0.9).0, 0.5 * 45.0 * 0.9);
    }

    #[test]
    fn shape_errors_name_the_dimensions() {
        let (g0, g1, g2) = (
            grid(&[0.0, 1.0, 2.0, 3.0, 4.0]),
            grid(&(0..11).map(f64::from).collect::<Vec<_>>()),
            grid(&(0..7).map(f64::from).collect::<Vec<_>>()),
        );
        let good = || vec![vec![vec![0.0; 7]; 11]; 5];
        // Innermost row too short.
        let mut v = good();
        v[2][3].pop();
        let e = Table3::from_nested(g0.clone(), g1.clone(), g2.clone(), v).unwrap_err();
        assert_eq!(e.to_string(), "expected 5 x 11 x 7 values, got 5 x 11 x 6 (at [2][3])");
        // Middle level too long.
        let mut v = good();
        v[4].push(vec![0.0; 7]);
        let e = Table3::from_nested(g0.clone(), g1.clone(), g2.clone(), v).unwrap_err();
        assert_eq!(e.to_string(), "expected 5 x 11 x 7 values, got 5 x 12 x 7 (at [4])");
        // Outermost level wrong.
        let mut v = good();
        v.pop();
        let e = Table3::from_nested(g0.clone(), g1.clone(), g2.clone(), v).unwrap_err();
        assert_eq!(e.to_string(), "expected 5 x 11 x 7 values, got 4 x 11 x 7");
        // Flat constructor.
        let e = Table3::new(g0.clone(), g1.clone(), g2.clone(), vec![0.0; 384]).unwrap_err();
        assert_eq!(e.to_string(), "expected 5 x 11 x 7 values, got 384");
        let e = Table2::from_nested(g0.clone(), g1.clone(), vec![vec![0.0; 11]; 4]).unwrap_err();
        assert_eq!(e.to_string(), "expected 5 x 11 values, got 4 x 11");
        let mut rows = vec![vec![0.0; 11]; 5];
        rows[1].push(0.0);
        let e = Table2::from_nested(g0.clone(), g1.clone(), rows).unwrap_err();
        assert_eq!(e.to_string(), "expected 5 x 11 values, got 5 x 12 (at [1])");
        let e = Table1::new(g1.clone(), vec![0.0; 10]).unwrap_err();
        assert_eq!(e.to_string(), "expected 11 values, got 10");
        // Non-finite value, reported by its index path.
        let mut v = good();
        v[1][9][6] = f64::INFINITY;
        let e = Table3::from_nested(g0.clone(), g1.clone(), g2.clone(), v).unwrap_err();
        assert_eq!(e, TableError::NotFinite { index: vec![1, 9, 6] });
        assert_eq!(e.to_string(), "value at [1][9][6] is not finite");
        let e = Table1::new(grid(&[0.0, 1.0]), vec![0.0, f64::NAN]).unwrap_err();
        assert_eq!(e.to_string(), "value at [1] is not finite");
    }

    #[test]
    fn scale_multiplies_every_value() {
        // Exact: scaling by 2 is exact in binary floating point.
        let mut t = table3_of(&G0, &G1, &G2, f3);
        let before = t.eval(10.0, 20.0, 1.0).0;
        t.scale(2.0);
        assert_eq!(t.eval(10.0, 20.0, 1.0).0, 2.0 * before);
        let mut t1 = Table1::new(grid(&[0.0, 1.0]), vec![1.0, 3.0]).unwrap();
        t1.scale(0.5);
        assert_eq!(t1.values(), &[0.5, 1.5]);
        let mut t2 = Table2::new(grid(&[0.0]), grid(&[0.0]), vec![4.0]).unwrap();
        t2.scale(-1.0);
        assert_eq!(t2.values(), &[-4.0]);
    }
}
