//! Conversions between the NumPy arrays the Python layer hands over and core types, and the
//! one sample loop every vectorised function runs (with the GIL released).
//!
//! The Python layer (`accalign/_args.py`) validates and broadcasts the arguments of a public
//! function and hands them over as [`Columns`]: one `(N, w)` float64 array per argument
//! (usually zero-copy `numpy.broadcast_to` views), in the documented order of the native
//! function. [`map_rows`] gathers the `I` values of each sample ([`Samples`]: contiguous and
//! broadcast arguments are read as plain slices) and turns them into `O` output values with a
//! closure that builds core types and delegates to the core, on every core for large inputs
//! ([`map_samples`]), into one preallocated column-major result. A kernel that takes eight
//! samples at once (`d_terms`, [`map_rows_in_lanes_into`]) gets them side by side
//! ([`map_lanes_into`]), in a loop compiled for the widest SIMD of the CPU, and writes into an
//! array the caller made.

use accalign_core::compensate::Compensator;
use accalign_core::frames::{Body, Ned, Rotation, Vector};
use accalign_core::motion::NavState;
pub use accalign_core::motion::lanes::LANES;
use accalign_core::names::Named;
use accalign_core::{Ellipsoid, GRS80, WGS84};
use core::ops::Range;
use nalgebra::Matrix3;
use numpy::ndarray::{Array2, ArrayView2, Axis, ShapeBuilder};
use numpy::{IntoPyArray, PyArray2, PyReadonlyArray2, PyReadwriteArray2};
use pyo3::prelude::*;
use std::sync::OnceLock;

use crate::error::CoreError;
use crate::simd::{self, Isa};

/// Largest accepted `max |Cᵀ C − I|` of an attitude matrix and `| |q| − 1 |` of a quaternion.
pub const ROTATION_TOL: f64 = 1e-6;

/// The option of `options` named `value` (ASCII case-insensitive), for argument `arg`; the
/// error lists the accepted names.
pub fn choice<T: Copy>(arg: &str, value: &str, options: &[(&str, T)]) -> Result<T, CoreError> {
    options
        .iter()
        .find(|(name, _)| name.eq_ignore_ascii_case(value))
        .map(|&(_, t)| t)
        .ok_or_else(|| {
            let names: Vec<String> = options.iter().map(|(n, _)| format!("'{n}'")).collect();
            CoreError::invalid(
                arg,
                format_args!("must be one of {}, got '{value}'", names.join(", ")),
            )
        })
}

/// The choice named `value` (any case; the names are the core's, [`Named`]), else an error
/// naming `arg` and listing the names.
pub fn named<T: Named>(arg: &str, value: &str) -> Result<T, CoreError> {
    let options: Vec<(&str, T)> = T::ALL.iter().map(|&c| (c.name(), c)).collect();
    choice(arg, value, &options)
}

/// The names of every choice of `T`, for the module's constants.
pub fn names<T: Named>() -> Vec<&'static str> {
    T::ALL.iter().map(|c| c.name()).collect()
}

/// The reference ellipsoid named `value`: `"WGS84"` or `"GRS80"` (conventions §2).
pub fn ellipsoid_named(value: &str) -> Result<Ellipsoid, CoreError> {
    choice("ellipsoid", value, &[("WGS84", WGS84), ("GRS80", GRS80)])
}

/// `value` if it is finite, else an error naming `arg`.
pub fn finite(arg: &str, value: f64) -> Result<f64, CoreError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(CoreError::invalid(
            arg,
            format_args!("must be finite, got {value}"),
        ))
    }
}

/// Every element of `values` finite, else an error naming `arg` and the element.
pub fn all_finite(arg: &str, values: &[f64]) -> Result<(), CoreError> {
    match values.iter().position(|v| !v.is_finite()) {
        None => Ok(()),
        Some(i) => Err(CoreError::invalid(
            &format!("{arg}[{i}]"),
            format_args!("must be finite, got {}", values[i]),
        )),
    }
}

/// Three consecutive values as a vector of frame `F`.
pub fn vec3<F: accalign_core::Frame>(v: &[f64]) -> Vector<F> {
    Vector::new(v[0], v[1], v[2])
}

/// `C_b^n` from a row-major 3×3 direction cosine matrix, checked to be a rotation:
/// `max |Cᵀ C − I| ≤` [`ROTATION_TOL`] and `det C > 0`.
pub fn rotation_from_dcm(arg: &str, m: &[f64]) -> Result<Rotation<Body, Ned>, CoreError> {
    Rotation::from_matrix(Matrix3::from_row_slice(&m[..9]), ROTATION_TOL).map_err(|e| {
        CoreError::invalid(
            arg,
            format_args!(
                "must be a rotation matrix C_b^n (orthonormal, det +1): max|C^T C - I| = {:e}, det = {}",
                e.orthonormality_error, e.determinant
            ),
        )
    })
}

/// `C_b^n` from a Hamilton unit quaternion `q_nb` given as `(x, y, z, w)` (scalar last, as in
/// the project's JSON schemas and ROS), checked to be unit within [`ROTATION_TOL`].
pub fn rotation_from_quat_xyzw(arg: &str, q: &[f64]) -> Result<Rotation<Body, Ned>, CoreError> {
    let (x, y, z, w) = (q[0], q[1], q[2], q[3]);
    let norm = (x * x + y * y + z * z + w * w).sqrt();
    let unit = (norm - 1.0).abs() <= ROTATION_TOL; // false for NaN
    if !unit {
        return Err(CoreError::invalid(
            arg,
            format_args!("must be a unit quaternion (x, y, z, w), got norm {norm}"),
        ));
    }
    Rotation::from_quaternion_wxyz(w, x, y, z)
        .ok_or_else(|| CoreError::invalid(arg, "must be a unit quaternion (x, y, z, w)"))
}

/// How an attitude is passed: a row-major DCM (9 columns) or a quaternion `(x, y, z, w)` (4).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Attitude {
    /// Row-major `C_b^n`, 9 columns.
    Dcm,
    /// `q_nb` as `(x, y, z, w)`, 4 columns.
    QuatXyzw,
}

impl Attitude {
    /// From the native argument `attitude`: `"dcm"` or `"quat"`.
    pub fn parse(value: &str) -> Result<Self, CoreError> {
        choice(
            "attitude",
            value,
            &[("dcm", Self::Dcm), ("quat", Self::QuatXyzw)],
        )
    }

    /// Number of columns.
    pub fn width(self) -> usize {
        match self {
            Self::Dcm => 9,
            Self::QuatXyzw => 4,
        }
    }

    /// The rotation held in the first [`Self::width`] values of `v`.
    pub fn rotation(self, v: &[f64]) -> Result<Rotation<Body, Ned>, CoreError> {
        match self {
            Self::Dcm => rotation_from_dcm("c_bn", v),
            Self::QuatXyzw => rotation_from_quat_xyzw("c_bn", v),
        }
    }
}

/// A navigation state from geodetic latitude `lat` (rad), height `h` (m), NED velocity `v`
/// (m/s) and `dv^n/dt` `a` (m/s²); the longitude, which no formula uses, is 0.
pub fn nav_state(lat: f64, h: f64, v: &[f64], a: &[f64]) -> NavState {
    NavState {
        lat_rad: lat,
        lon_rad: 0.0,
        h_m: h,
        v_ned_mps: vec3(v),
        a_ned_mps2: vec3(a),
    }
}

/// A compensator from the names the Python API uses.
pub fn compensator(
    ellipsoid_name: &str,
    zeta: f64,
    eta: f64,
    gravity_model: &str,
    d_model: &str,
) -> Result<Compensator, CoreError> {
    Ok(Compensator {
        ellipsoid: ellipsoid_named(ellipsoid_name)?,
        deflection: accalign_core::gravity::Deflection {
            zeta_rad: finite("zeta", zeta)?,
            eta_rad: finite("eta", eta)?,
        },
        gravity_model: crate::functions::parse_gravity_model("gravity_model", gravity_model)?,
        model: crate::functions::parse_d_model("d_model", d_model)?,
    })
}

/// The arguments of a vectorised native call: one `(N, w_k)` float64 array per argument (any
/// strides, including the zero strides of `numpy.broadcast_to`), `Σ w_k = I` columns in all.
pub type Columns<'py> = Vec<PyReadonlyArray2<'py, f64>>;

/// Where one argument's values of each sample come from, chosen once per call so that the
/// common layouts are read as plain slices.
enum Source<'a> {
    /// Sample `i` is `data[i·stride .. i·stride + width]`: a C-contiguous `(N, w)` array
    /// (`stride` = `width`) or a zero-stride broadcast of one contiguous row (`stride` = 0).
    Rows {
        data: &'a [f64],
        stride: usize,
        width: usize,
    },
    /// Any other strides: row `i` of the view.
    Strided(ArrayView2<'a, f64>),
}

impl<'a> Source<'a> {
    fn new(view: &ArrayView2<'a, f64>) -> Self {
        let width = view.ncols();
        if let Some(data) = view.to_slice() {
            return Self::Rows {
                data,
                stride: width,
                width,
            };
        }
        if view.strides()[0] == 0
            && view.nrows() > 0
            && let Some(data) = (*view).index_axis_move(Axis(0), 0).to_slice()
        {
            return Self::Rows {
                data,
                stride: 0,
                width,
            };
        }
        Self::Strided(*view)
    }

    /// Copies sample `i` into `out` (its width of values).
    #[inline(always)]
    fn copy_row(&self, i: usize, out: &mut [f64]) {
        match self {
            Self::Rows {
                data,
                stride,
                width,
            } => copy_values(out, &data[i * stride..i * stride + width]),
            Self::Strided(view) => {
                for (o, v) in out.iter_mut().zip(view.row(i)) {
                    *o = *v;
                }
            }
        }
    }
}

impl Source<'_> {
    /// This argument's values of samples `first .. first + len` (`len ≤ TILE`) into `tile`
    /// from value `j` on: value `c` of sample `first + g·LANES + l` at `tile[g][j + c][l]`;
    /// places past `len` are left as they are. A contiguous argument of width 1 is copied a
    /// group at a time.
    #[inline(always)]
    fn fill_tile<const I: usize>(
        &self,
        isa: Isa,
        first: usize,
        len: usize,
        j: usize,
        tile: &mut Tile<I>,
    ) {
        match self {
            Self::Rows {
                data,
                stride: 1,
                width: 1,
            } => {
                let (groups, rest) = data[first..first + len].as_chunks::<LANES>();
                for (t, g) in tile.iter_mut().zip(groups) {
                    t[j] = *g;
                }
                if let Some(t) = tile.get_mut(groups.len()) {
                    t[j][..rest.len()].copy_from_slice(rest);
                }
            }
            Self::Rows {
                data,
                stride: 3,
                width: 3,
            } => {
                let (groups, rest) =
                    data[3 * first..3 * (first + len)].as_chunks::<{ 3 * LANES }>();
                for (t, g) in tile.iter_mut().zip(groups) {
                    if let Some(t) = t[j..].first_chunk_mut::<3>() {
                        isa.transpose3(g, t);
                    }
                }
                self.fill_tile_by_value(first, len - rest.len() / 3..len, j, tile);
            }
            _ => self.fill_tile_by_value(first, 0..len, j, tile),
        }
    }

    /// [`Source::fill_tile`] of the samples `first + l` for `l` in `lanes`, value by value.
    #[inline(always)]
    fn fill_tile_by_value<const I: usize>(
        &self,
        first: usize,
        lanes: Range<usize>,
        j: usize,
        tile: &mut Tile<I>,
    ) {
        for l in lanes {
            for c in 0..self.width() {
                tile[l / LANES][j + c][l % LANES] = self.value(first + l, c);
            }
        }
    }

    /// Asks the caches for the values of samples `first .. first + len` ([`simd::prefetch`]);
    /// samples past the end are left out.
    #[inline(always)]
    fn prefetch(&self, first: usize, len: usize) {
        if let Self::Rows { data, stride, .. } = self
            && let Some(values) = data.get(first * stride..(first + len) * stride)
        {
            simd::prefetch(values);
        }
    }

    /// The number of values per sample.
    fn width(&self) -> usize {
        match self {
            Self::Rows { width, .. } => *width,
            Self::Strided(view) => view.ncols(),
        }
    }

    /// Value `c` of sample `i`.
    #[inline(always)]
    fn value(&self, i: usize, c: usize) -> f64 {
        match self {
            Self::Rows { data, stride, .. } => data[i * stride + c],
            Self::Strided(view) => view[[i, c]],
        }
    }
}

/// `out.copy_from_slice(values)` as plain 8-byte moves for the usual widths (a scalar, a
/// vector): `copy_from_slice` of a run-time width is a `memmove` call, once per argument and
/// sample (8 % of `d_terms` on 1e6 samples).
#[inline]
fn copy_values(out: &mut [f64], values: &[f64]) {
    match (out, values) {
        ([o], [v]) => *o = *v,
        ([o0, o1, o2], [v0, v1, v2]) => (*o0, *o1, *o2) = (*v0, *v1, *v2),
        (out, values) => out.copy_from_slice(values),
    }
}

/// The `I` values of each of N samples, read side by side from the argument arrays of a
/// vectorised call (any strides; contiguous and broadcast arguments without per-value
/// indexing).
pub struct Samples<'a, const I: usize> {
    sources: Vec<(Source<'a>, usize)>,
    n: usize,
}

impl<'a, const I: usize> Samples<'a, I> {
    /// The samples of `views`, checked by [`check_columns`] to hold `I` columns of equal length.
    pub fn new(views: &[ArrayView2<'a, f64>]) -> Result<Self, CoreError> {
        let n = check_columns(views, I)?;
        let sources = views.iter().map(|v| (Source::new(v), v.ncols())).collect();
        Ok(Self { sources, n })
    }

    /// N, the number of samples.
    pub(crate) fn len(&self) -> usize {
        self.n
    }

    /// Copies the `I` values of sample `i` (< N) into `r`.
    #[inline(always)]
    fn fill_row(&self, i: usize, r: &mut [f64; I]) {
        let mut j = 0;
        for (source, width) in &self.sources {
            source.copy_row(i, &mut r[j..j + width]);
            j += width;
        }
    }

    /// Samples `first .. first + len` (`1 ≤ len ≤ TILE`) side by side in groups of
    /// [`LANES`]: value `k` of sample `first + g·LANES + l` in `tile[g][k][l]`; the lanes of
    /// the last group past `len` repeat the last sample.
    #[inline(always)]
    fn fill_tile(&self, isa: Isa, first: usize, len: usize, tile: &mut Tile<I>) {
        let mut j = 0;
        for (source, width) in &self.sources {
            source.fill_tile(isa, first, len, j, tile);
            j += width;
        }
        let (g, l) = ((len - 1) / LANES, (len - 1) % LANES);
        for x in &mut tile[g] {
            let last = x[l];
            x[l + 1..].fill(last);
        }
    }

    /// [`Source::prefetch`] of every argument.
    #[inline(always)]
    fn prefetch(&self, first: usize, len: usize) {
        for (source, _) in &self.sources {
            source.prefetch(first, len);
        }
    }

    /// Calls `f` with the values of every sample of `rows` in order; the first failing sample
    /// stops the loop and its error carries the sample number.
    pub fn try_for_each<F>(&self, rows: Range<usize>, mut f: F) -> Result<(), CoreError>
    where
        F: FnMut(usize, &[f64; I]) -> Result<(), CoreError>,
    {
        // One buffer filled in place: no copy of the row per sample.
        let mut r = [0.0; I];
        for i in rows {
            self.fill_row(i, &mut r);
            f(i, &r).map_err(|e| e.at_row(i))?;
        }
        Ok(())
    }
}

/// Samples per thread below which [`map_samples`] stays on the calling thread (a thread costs
/// tens of µs to start, a sample tens of ns).
pub const MIN_SAMPLES_PER_THREAD: usize = 16_384;

/// How many threads map `n` samples: one per available core, each with at least
/// [`MIN_SAMPLES_PER_THREAD`] samples, at least one.
fn thread_count(n: usize) -> usize {
    // Asked once: on Linux the answer reads the cgroup's CPU quota files, 50 µs a call.
    static CORES: OnceLock<usize> = OnceLock::new();
    let cores = *CORES.get_or_init(|| std::thread::available_parallelism().map_or(1, |c| c.get()));
    cores.min(n / MIN_SAMPLES_PER_THREAD).max(1)
}

/// Maps every sample of `samples` to `O` values with `f`, column-major: value `k` of sample
/// `i` at `k·N + i` (the `(N, O)` result in Fortran order, so that each output column is
/// contiguous). Large inputs are split into contiguous blocks of samples over the available
/// cores; the result does not depend on the split, and of several failing samples the first
/// one's error is returned.
pub fn map_samples<const I: usize, const O: usize, F>(
    samples: &Samples<'_, I>,
    f: &F,
) -> Result<Vec<f64>, CoreError>
where
    F: Fn(&[f64; I]) -> Result<[f64; O], CoreError> + Sync,
{
    let mut data = vec![0.0; samples.len() * O];
    map_samples_into(samples, &mut data, f)?;
    Ok(data)
}

/// [`map_samples`] into `data`, of `O · N` values.
pub fn map_samples_into<const I: usize, const O: usize, F>(
    samples: &Samples<'_, I>,
    data: &mut [f64],
    f: &F,
) -> Result<(), CoreError>
where
    F: Fn(&[f64; I]) -> Result<[f64; O], CoreError> + Sync,
{
    map_blocks_into(
        data,
        samples.len(),
        &|rows: Range<usize>, out: &mut [&mut [f64]]| {
            let start = rows.start;
            samples.try_for_each(rows, |i, r| {
                for (column, value) in out.iter_mut().zip(f(r)?) {
                    column[i - start] = value;
                }
                Ok(())
            })
        },
    )
}

/// [`map_samples`] into `data` (`O` columns of N, as [`map_samples`] returns them) for a
/// kernel that takes [`LANES`] samples at once, one array per input value, and cannot fail:
/// every full group of samples goes to `f` as it is; the last group of a block is padded with
/// copies of its last sample, whose results are dropped. The loop runs with the widest SIMD
/// instructions of the CPU ([`crate::simd::widest`]) and proves every input value finite as
/// it reads it (the caller need not read them before): an error if one is not, without
/// saying which (the Python side looks for it then).
pub fn map_lanes_into<const I: usize, const O: usize, F>(
    samples: &Samples<'_, I>,
    data: &mut [f64],
    f: &F,
) -> Result<(), CoreError>
where
    F: Fn(&[[f64; LANES]; I]) -> [[f64; LANES]; O] + Sync,
{
    map_blocks_into(
        data,
        samples.len(),
        &|rows: Range<usize>, out: &mut [&mut [f64]]| {
            let finite = crate::simd::widest(
                #[inline(always)]
                |isa| lanes_block(isa, samples, f, rows, out),
            );
            if finite {
                Ok(())
            } else {
                Err(CoreError::invalid("every argument", "must be finite"))
            }
        },
    )
}

/// Groups of [`LANES`] samples per tile of [`lanes_block`].
const GROUPS: usize = 32;

/// Samples per tile of [`lanes_block`]: 256, whose values (16 KiB for `d_terms`) stay in the
/// L1 cache from the pass that gathers them to the kernel's.
const TILE: usize = GROUPS * LANES;

/// [`TILE`] samples side by side, in groups of [`LANES`]: value `k` of lane `l` of group `g`
/// at `[g][k][l]`, each group as the kernel of [`map_lanes_into`] takes it.
type Tile<const I: usize> = [[[f64; LANES]; I]; GROUPS];

/// One block of [`map_lanes_into`]: the samples of `rows` through `f`, into `out` (the
/// block's part of each output column), a tile at a time; whether every input value was
/// finite (`x · 0` is 0 for a finite `x`, NaN for an infinity or a NaN).
///
/// Gathering a whole tile before the kernel runs on it looks at the arguments' layouts once
/// per tile, not per group, and leaves the stores of the transposition long retired when the
/// kernel loads the same bytes 32 at a time (a load right after narrower stores cannot be
/// forwarded from the store buffer and stalls); the kernel reads each group in place. The
/// 3-vectors are transposed by [`Isa::transpose3`], with AVX2 shuffles where the CPU has
/// them. While the kernel runs on a tile, the lines of the tile after next are asked for a
/// group at a time ([`Samples::prefetch`]): the kernel does not touch memory and fills the
/// reorder window, so without the hint the next tile's loads would wait for memory only once
/// it is done (1e6 samples on two cores: 7.3 → 6.5 ms).
#[inline(always)]
fn lanes_block<const I: usize, const O: usize, F>(
    isa: Isa,
    samples: &Samples<'_, I>,
    f: &F,
    rows: Range<usize>,
    out: &mut [&mut [f64]],
) -> bool
where
    F: Fn(&[[f64; LANES]; I]) -> [[f64; LANES]; O],
{
    let mut tile: Tile<I> = [[[0.0; LANES]; I]; GROUPS];
    let mut zero = [0.0; LANES];
    for first in rows.clone().step_by(TILE) {
        let len = TILE.min(rows.end - first);
        samples.fill_tile(isa, first, len, &mut tile);
        let groups = &tile[..len.div_ceil(LANES)];
        for (g, x) in groups.iter().enumerate() {
            samples.prefetch(first + 2 * TILE + g * LANES, LANES);
            for values in x {
                for (z, v) in zero.iter_mut().zip(values) {
                    *z += v * 0.0;
                }
            }
            let at = first - rows.start + g * LANES;
            let n = LANES.min(len - g * LANES);
            for (column, y) in out.iter_mut().zip(f(x)) {
                match column[at..].first_chunk_mut::<LANES>() {
                    Some(c) if n == LANES => *c = y,
                    _ => column[at..at + n].copy_from_slice(&y[..n]),
                }
            }
        }
    }
    zero.iter().all(|z| *z == 0.0)
}

/// Fills `data`, the column-major values of `n` samples (`data.len() / n` columns of `n`), by
/// `block(rows, out)` for contiguous blocks of rows (a multiple of [`LANES`] long but the
/// last), `out` being the block's part of each column; the blocks run on the available cores.
fn map_blocks_into<F>(data: &mut [f64], n: usize, block: &F) -> Result<(), CoreError>
where
    F: Fn(Range<usize>, &mut [&mut [f64]]) -> Result<(), CoreError> + Sync,
{
    if n == 0 || data.is_empty() {
        return Ok(());
    }
    let size = n.div_ceil(thread_count(n)).next_multiple_of(LANES);
    let mut columns: Vec<&mut [f64]> = data.chunks_mut(n).collect();
    let blocks: Vec<(Range<usize>, Vec<&mut [f64]>)> = (0..n)
        .step_by(size)
        .map(|start| {
            let end = (start + size).min(n);
            (start..end, split_off_front(&mut columns, end - start))
        })
        .collect();
    let run = |(rows, mut out): (Range<usize>, Vec<&mut [f64]>)| block(rows, &mut out);
    let mut blocks = blocks.into_iter();
    let Some(first) = blocks.next() else {
        return Ok(());
    };
    // The calling thread maps the first block itself and threads are spawned for the others
    // only: two threads spawned by a caller that then waits were seen sharing one core for
    // milliseconds while the other core idled.
    let results: Vec<Result<(), CoreError>> = std::thread::scope(|scope| {
        let others: Vec<_> = blocks.map(|b| scope.spawn(move || run(b))).collect();
        let mine = run(first);
        std::iter::once(mine)
            .chain(others.into_iter().map(join_block))
            .collect()
    });
    results.into_iter().collect()
}

/// The result of a block's thread; a panic in the closure (a bug, not an input error) is
/// passed on.
fn join_block(
    handle: std::thread::ScopedJoinHandle<'_, Result<(), CoreError>>,
) -> Result<(), CoreError> {
    handle
        .join()
        .unwrap_or_else(|panic| std::panic::resume_unwind(panic))
}

/// The first `len` values of every slice of `columns`, which keep the rest.
fn split_off_front<'a>(columns: &mut [&'a mut [f64]], len: usize) -> Vec<&'a mut [f64]> {
    columns
        .iter_mut()
        .map(|column| {
            let (front, rest) = std::mem::take(column).split_at_mut(len);
            *column = rest;
            front
        })
        .collect()
}

/// The vectorised call of every native function: checks that `columns` hold `I` columns of
/// equal length N, maps the samples with `f` while the GIL is released ([`map_samples`]), and
/// returns the `(N, O)` result (Fortran order: each column contiguous).
pub fn map_rows<'py, const I: usize, const O: usize, F>(
    py: Python<'py>,
    columns: &[PyReadonlyArray2<'py, f64>],
    f: F,
) -> PyResult<Bound<'py, PyArray2<f64>>>
where
    F: Fn(&[f64; I]) -> Result<[f64; O], CoreError> + Sync,
{
    let views: Vec<ArrayView2<'_, f64>> = columns.iter().map(|c| c.as_array()).collect();
    let samples = Samples::<I>::new(&views)?;
    let data = py.detach(|| map_samples(&samples, &f))?;
    let out = Array2::from_shape_vec((samples.len(), O).f(), data)
        .map_err(|e| CoreError::invalid("result", format_args!("has a bad shape: {e}")))?;
    Ok(out.into_pyarray(py))
}

/// [`map_rows`] into `out`, an `(O, N)` C-contiguous float64 array the caller made
/// (`numpy.empty`, whose memory is then written once, not zero-filled first), row `k` for
/// output `k`.
pub fn map_rows_into<'py, const I: usize, const O: usize, F>(
    py: Python<'py>,
    columns: &[PyReadonlyArray2<'py, f64>],
    out: &mut PyReadwriteArray2<'py, f64>,
    f: F,
) -> PyResult<()>
where
    F: Fn(&[f64; I]) -> Result<[f64; O], CoreError> + Sync,
{
    map_into::<I>(py, columns, out, O, |samples, data| {
        map_samples_into(samples, data, &f)
    })
}

/// [`map_rows_into`] with a kernel of [`LANES`] samples ([`map_lanes_into`]).
pub fn map_rows_in_lanes_into<'py, const I: usize, const O: usize, F>(
    py: Python<'py>,
    columns: &[PyReadonlyArray2<'py, f64>],
    out: &mut PyReadwriteArray2<'py, f64>,
    f: F,
) -> PyResult<()>
where
    F: Fn(&[[f64; LANES]; I]) -> [[f64; LANES]; O] + Sync,
{
    map_into::<I>(py, columns, out, O, |samples, data| {
        map_lanes_into(samples, data, &f)
    })
}

/// The samples of `columns` and the values of `out` (checked by [`out_columns`] to be `o`
/// rows of N) handed to `map` without the GIL.
fn map_into<'py, const I: usize>(
    py: Python<'py>,
    columns: &[PyReadonlyArray2<'py, f64>],
    out: &mut PyReadwriteArray2<'py, f64>,
    o: usize,
    map: impl FnOnce(&Samples<'_, I>, &mut [f64]) -> Result<(), CoreError> + Send,
) -> PyResult<()> {
    let views: Vec<ArrayView2<'_, f64>> = columns.iter().map(|c| c.as_array()).collect();
    let samples = Samples::<I>::new(&views)?;
    let data = out_columns(out, o, samples.len())?;
    Ok(py.detach(|| map(&samples, data))?)
}

/// The values of `out` if it is a C-contiguous `(o, n)` array.
fn out_columns<'a>(
    out: &'a mut PyReadwriteArray2<'_, f64>,
    o: usize,
    n: usize,
) -> Result<&'a mut [f64], CoreError> {
    let shape = out.as_array().shape().to_vec();
    match out.as_slice_mut() {
        Ok(data) if shape == [o, n] => Ok(data),
        _ => Err(CoreError::invalid(
            "out",
            format_args!("must be a C-contiguous ({o}, {n}) array, got shape {shape:?}"),
        )),
    }
}

/// N, the common number of rows of `views`, if they have `width` columns in all.
pub fn check_columns(views: &[ArrayView2<'_, f64>], width: usize) -> Result<usize, CoreError> {
    let shapes: Vec<&[usize]> = views.iter().map(|v| v.shape()).collect();
    let total: usize = views.iter().map(|v| v.ncols()).sum();
    let n = views.first().map_or(0, |v| v.nrows());
    if total != width || views.iter().any(|v| v.nrows() != n) {
        return Err(CoreError::invalid(
            "columns",
            format_args!(
                "must be (N, w) arrays with {width} columns in all, got shapes {shapes:?}"
            ),
        ));
    }
    Ok(n)
}

#[cfg(test)]
mod tests {
    use super::*;
    use numpy::ndarray::{Slice, array};

    #[test]
    fn choice_is_case_insensitive_and_lists_the_options() {
        let opts = [("closed_form", 1), ("paper_eq8", 2)];
        assert_eq!(choice("model", "PAPER_EQ8", &opts), Ok(2));
        let e = choice("model", "eq7", &opts).unwrap_err();
        assert_eq!(
            e.0,
            "model must be one of 'closed_form', 'paper_eq8', got 'eq7'"
        );
        assert!(ellipsoid_named("grs80").is_ok());
        let e = ellipsoid_named("clarke1866").unwrap_err().0;
        assert!(e.starts_with("ellipsoid"));
    }

    /// Every sample of `views` through `f`, column-major, as [`map_rows`] computes it.
    fn mapped<const I: usize, const O: usize>(
        views: &[ArrayView2<'_, f64>],
        f: impl Fn(&[f64; I]) -> Result<[f64; O], CoreError> + Sync,
    ) -> Result<Vec<f64>, CoreError> {
        map_samples(&Samples::<I>::new(views)?, &f)
    }

    /// Arguments of widths 1, 2 and 3, contiguous, broadcast and strided, over two full
    /// tiles, two full groups of lanes and a short one: the lanes see exactly the samples the
    /// rows see.
    #[test]
    fn lanes_see_the_samples_that_rows_see_and_refuse_what_is_not_finite() {
        let n = 2 * TILE + 2 * LANES + 5;
        let a = Array2::from_shape_fn((n, 1), |(i, _)| i as f64);
        let b = Array2::from_shape_fn((n, 2), |(i, j)| (10 * i + j) as f64 + 0.5);
        let mut c = Array2::from_shape_fn((n, 3), |(i, j)| (100 * i + j) as f64 + 0.25);
        let one = array![[7.0, 8.0]];
        let wide = Array2::from_shape_fn((n, 6), |(i, j)| (6 * i + j) as f64);
        let every_other = wide.slice_axis(Axis(1), Slice::new(0, None, 2));
        let rows = |views: &[ArrayView2<'_, f64>]| {
            map_samples(&Samples::<11>::new(views)?, &|r: &[f64; 11]| Ok(*r))
        };
        let lanes = |views: &[ArrayView2<'_, f64>]| {
            let mut data = vec![0.0; 11 * n];
            map_lanes_into(
                &Samples::<11>::new(views)?,
                &mut data,
                &|x: &[[f64; LANES]; 11]| *x,
            )
            .map(|()| data)
        };
        let broadcast = one.broadcast((n, 2)).unwrap();
        let views = [a.view(), b.view(), c.view(), broadcast, every_other];
        assert_eq!(lanes(&views).unwrap(), rows(&views).unwrap());
        c[[n - 2, 1]] = f64::INFINITY;
        let views = [a.view(), b.view(), c.view(), broadcast, every_other];
        assert_eq!(
            lanes(&views).unwrap_err().0,
            "every argument must be finite"
        );
    }

    #[test]
    fn samples_join_columns_of_any_strides_and_name_the_failing_sample() {
        let a = array![[1.0], [3.0], [5.0]];
        let b = array![[2.0, 20.0], [4.0, 40.0], [6.0, 60.0]];
        let f = |r: &[f64; 3]| Ok([r[0] + r[1], r[2]]);
        let views = [a.view(), b.view()];
        assert_eq!(
            mapped(&views, f).unwrap(),
            vec![3.0, 7.0, 11.0, 20.0, 40.0, 60.0]
        );
        // A column-major copy, every other row, and a zero-stride broadcast of one sample.
        let fortran = b.t().to_owned();
        let every_other = b.slice_axis(Axis(0), Slice::new(0, None, 2));
        let one = array![[7.0]];
        let broadcast = one.broadcast((2, 1)).unwrap();
        let views = [broadcast, every_other];
        assert_eq!(mapped(&views, f).unwrap(), vec![9.0, 13.0, 20.0, 60.0]);
        let views = [a.view(), fortran.t()];
        assert_eq!(mapped(&views, f).unwrap()[1..5], [7.0, 11.0, 20.0, 40.0]);
        let fail = |r: &[f64; 1]| {
            if r[0] > 2.0 {
                Err(CoreError::invalid("x", "must be <= 2"))
            } else {
                Ok([r[0]])
            }
        };
        let e = mapped(&[a.view()], fail).unwrap_err();
        assert_eq!(e.0, "sample 1: x must be <= 2");
        let empty = Array2::<f64>::zeros((0, 2));
        assert_eq!(
            mapped(&[empty.view()], |r: &[f64; 2]| Ok([r[0]])),
            Ok(vec![])
        );
    }

    #[test]
    fn large_inputs_split_over_threads_give_the_single_thread_result() {
        let n = 3 * MIN_SAMPLES_PER_THREAD + 17;
        let x = Array2::from_shape_fn((n, 2), |(i, j)| (i * 2 + j) as f64);
        let broadcast = array![[0.5]];
        let views = [x.view(), broadcast.broadcast((n, 1)).unwrap()];
        let f = |r: &[f64; 3]| Ok([r[0] * r[2], r[1].sin()]);
        let out = mapped(&views, f).unwrap();
        for i in [0, 1, MIN_SAMPLES_PER_THREAD, n / 2, n - 1] {
            let expected = f(&[x[[i, 0]], x[[i, 1]], 0.5]).unwrap();
            assert_eq!([out[i], out[n + i]], expected, "sample {i}");
        }
        // Of two failing samples in different blocks, the first one is reported.
        let fail = |r: &[f64; 3]| {
            let i = r[0] / 2.0;
            if i == 5.0 || i == (n - 2) as f64 {
                Err(CoreError::invalid("x", "fails"))
            } else {
                Ok([i])
            }
        };
        assert_eq!(mapped(&views, fail).unwrap_err().0, "sample 5: x fails");
    }

    #[test]
    fn columns_must_agree() {
        let a = array![[1.0], [3.0]];
        let b = array![[2.0, 20.0], [4.0, 40.0]];
        assert_eq!(check_columns(&[a.view(), b.view()], 3), Ok(2));
        assert!(
            check_columns(&[a.view(), b.view()], 2)
                .unwrap_err()
                .0
                .starts_with("columns")
        );
        let short = array![[1.0]];
        assert!(check_columns(&[short.view(), b.view()], 3).is_err());
        assert_eq!(check_columns(&[], 0), Ok(0));
    }

    #[test]
    fn rotations_are_checked() {
        let identity = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
        assert!(rotation_from_dcm("c_bn", &identity).is_ok());
        let reflection = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, -1.0];
        assert!(
            rotation_from_dcm("c_bn", &reflection)
                .unwrap_err()
                .0
                .contains("det")
        );
        let scaled = identity.map(|v| 2.0 * v);
        assert!(rotation_from_dcm("c_bn", &scaled).is_err());
        // 90° about z, as (x, y, z, w): x_body → east.
        let h = core::f64::consts::FRAC_1_SQRT_2;
        let q = rotation_from_quat_xyzw("c_bn", &[0.0, 0.0, h, h]).unwrap();
        let east = q * Vector::<Body>::new(1.0, 0.0, 0.0);
        assert!((east - Vector::new(0.0, 1.0, 0.0)).norm() < 1e-15);
        assert!(rotation_from_quat_xyzw("c_bn", &[0.0, 0.0, 0.0, 2.0]).is_err());
        assert!(rotation_from_quat_xyzw("c_bn", &[0.0; 4]).is_err());
    }

    #[test]
    fn attitude_widths() {
        assert_eq!(Attitude::parse("dcm").unwrap().width(), 9);
        assert_eq!(Attitude::parse("quat").unwrap().width(), 4);
        assert!(Attitude::parse("euler").is_err());
    }

    #[test]
    fn finiteness_names_the_element() {
        assert!(all_finite("f", &[1.0, 2.0, 3.0]).is_ok());
        assert_eq!(
            all_finite("f", &[1.0, f64::NAN, 3.0]).unwrap_err().0,
            "f[1] must be finite, got NaN"
        );
        assert!(finite("zeta", f64::INFINITY).is_err());
    }
}
