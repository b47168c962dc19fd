//! Per-sample cost of the compensation (issue "Benchmarks"): `Compensator::compensate` (every
//! output: D terms, Eötvös, gravity, f_comp, a_rel, expected reading, both tilts, Γ) and the
//! minimal path `d_exact` + normal gravity + rotation + subtraction (f_comp and the expected
//! reading, what the alignment needs), each against a **memory floor**: a loop that reads the
//! same inputs and writes outputs of the same size without computing anything.
//!
//! The inputs are a 200 Hz flight (1 Mi samples, ≈ 87 min: 70 m/s, slow turns and climbs,
//! ±10° roll and ±5° pitch swings), streamed from memory as a real batch would be; a second
//! set of runs uses 4096 samples, which stay in the cache.
//!
//! Run: `cargo bench -p accalign-core --bench compensate` (criterion; add `-- --quick` for a
//! short run). After criterion, the bench measures the same loops again in interleaved rounds
//! (floor, path, floor, path, …, so that a busy machine slows both alike) and prints the median
//! ns per sample and the median ratio to the floor as `RESULT` lines, read by `bench/run.sh`.
//! `ACCALIGN_BENCH_ROUNDS` sets the rounds (default 15); `ACCALIGN_BENCH_SUMMARY_ONLY=1`
//! skips criterion. Beside them, the exact motion term alone: `d_exact` one sample at a time
//! and `motion::lanes::d_exact` eight at a time (baseline SSE2 build, and AVX2 where the CPU
//! has it, chosen at run time), with the lanes' speed-up over the scalar.
#![allow(clippy::unwrap_used)] // a test may panic on what it does not expect

use std::hint::black_box;
use std::rc::Rc;
use std::time::{Duration, Instant};

use accalign_core::compensate::{Compensated, Compensator};
use accalign_core::frames::{Body, Ned, RollPitchYaw, Rotation, Vector};
use accalign_core::gravity::{GravityCache, GravityModel, normal_gravity_mps2};
use accalign_core::motion::lanes::{self, LANES, NavLanes};
use accalign_core::motion::{NavState, PaperMotion, d_exact};
use accalign_core::{Ellipsoid, WGS84};
use criterion::{Criterion, Throughput};

/// Samples of the streamed set (176 MB of inputs; outputs of 50 MB to 210 MB per loop).
const N_STREAM: usize = 1 << 20;
/// Samples of the in-cache set.
const N_CACHE: usize = 4096;
/// IMU rate of the synthetic flight (Hz).
const RATE_HZ: f64 = 200.0;

/// One input sample: attitude `C_b^n`, navigation state, raw reading.
#[derive(Clone, Copy)]
struct Input {
    c_bn: Rotation<Body, Ned>,
    state: NavState,
    f: Vector<Body>,
}

/// What the minimal path writes: the compensated reading and the expected one (read only
/// through `black_box`).
#[derive(Clone, Copy, Default)]
#[allow(dead_code)]
struct MinimalOut {
    f_comp: Vector<Body>,
    expected: Vector<Body>,
}

/// A deterministic 200 Hz flight with a reading of a slightly biased triad.
fn flight(n: usize) -> Vec<Input> {
    let comp = Compensator::default();
    let mut lat = 46.8f64.to_radians();
    let mut lon = 8.2f64.to_radians();
    let dt = 1.0 / RATE_HZ;
    (0..n)
        .map(|k| {
            let t = k as f64 * dt;
            let course = 1.5 + 0.8 * (t / 300.0).sin();
            let m = PaperMotion {
                speed_mps: 70.0 + 2.0 * (t / 40.0).sin(),
                course_rad: course,
                hdot_mps: 3.0 * (t / 60.0).sin(),
                speed_rate_mps2: 0.05 * (t / 40.0).cos(),
                course_rate_radps: 0.8 / 300.0 * (t / 300.0).cos(),
                hddot_mps2: 0.05 * (t / 60.0).cos(),
            };
            let h = 1500.0 - 180.0 * (t / 60.0).cos();
            let state = NavState::from_paper(lat, lon, h, &m);
            let ell = &comp.ellipsoid;
            let r = ell.radii(lat);
            lat += state.v_ned_mps.north() / (r.meridian_m + h) * dt;
            lon += state.v_ned_mps.east() / ((r.prime_vertical_m + h) * lat.cos()) * dt;
            let c_bn = Rotation::from_roll_pitch_yaw(RollPitchYaw {
                roll_rad: 10f64.to_radians() * (t / 10.0 * std::f64::consts::TAU).sin(),
                pitch_rad: 5f64.to_radians() * (t / 7.0 * std::f64::consts::TAU).sin(),
                yaw_rad: course,
            });
            let bias = Vector::new(0.02, -0.015, 0.03);
            Input {
                c_bn,
                state,
                f: comp.expected_reading(&c_bn, &state) + bias,
            }
        })
        .collect()
}

/// The memory floor of `compensate`: reads every input, writes a full [`Compensated`]
/// (all fields copied from the inputs, no arithmetic beyond moving values).
fn floor_full(inp: &[Input], out: &mut [Compensated]) {
    for (i, o) in inp.iter().zip(out.iter_mut()) {
        let m = i.c_bn.matrix();
        let s = &i.state;
        *o = Compensated {
            f_comp_mps2: i.f,
            motion_accel_mps2: Vector::new(m[(0, 0)], m[(1, 0)], m[(2, 0)]),
            expected_mps2: Vector::new(m[(0, 1)], m[(1, 1)], m[(2, 1)]),
            d_ned_mps2: s.a_ned_mps2,
            d_terms: Default::default(),
            eotvos_mps2: s.lat_rad,
            gravity_ned_mps2: s.v_ned_mps,
            normal_gravity_mps2: s.h_m,
            tilt_raw: Default::default(),
            tilt_compensated: Default::default(),
            gamma_mps2: s.lon_rad + m[(0, 2)] + m[(1, 2)] + m[(2, 2)],
        };
    }
}

fn compensate_full(comp: &Compensator, inp: &[Input], out: &mut [Compensated]) {
    for (i, o) in inp.iter().zip(out.iter_mut()) {
        *o = comp.compensate(&i.c_bn, &i.state, &i.f);
    }
}

fn compensate_full_cached(
    comp: &Compensator,
    cache: &mut GravityCache,
    inp: &[Input],
    out: &mut [Compensated],
) {
    for (i, o) in inp.iter().zip(out.iter_mut()) {
        *o = comp.compensate_cached(cache, &i.c_bn, &i.state, &i.f);
    }
}

/// The memory floor of the minimal path: reads every input, writes the two vectors.
fn floor_minimal(inp: &[Input], out: &mut [MinimalOut]) {
    for (i, o) in inp.iter().zip(out.iter_mut()) {
        let m = i.c_bn.matrix();
        let s = &i.state;
        let touch = m[(0, 0)] + m[(1, 1)] + m[(2, 2)] + s.lat_rad + s.h_m + s.a_ned_mps2.down();
        *o = MinimalOut {
            f_comp: i.f,
            expected: Vector::new(touch, s.v_ned_mps.north(), s.v_ned_mps.east()),
        };
    }
}

/// `f_comp = f − C_n^b D^n` and `f_expected = C_n^b (D^n − g^n)` with the exact D and the
/// closed-form normal gravity (no deflection).
#[inline]
fn minimal_one(ell: &Ellipsoid, gamma: f64, i: &Input) -> MinimalOut {
    let c_nb = i.c_bn.inverse();
    let d = d_exact(ell, &i.state);
    let g = Vector::<Ned>::new(0.0, 0.0, gamma);
    MinimalOut {
        f_comp: i.f - c_nb * d,
        expected: c_nb * (d - g),
    }
}

fn minimal(ell: &Ellipsoid, inp: &[Input], out: &mut [MinimalOut]) {
    for (i, o) in inp.iter().zip(out.iter_mut()) {
        let gamma = normal_gravity_mps2(ell, i.state.lat_rad, i.state.h_m);
        *o = minimal_one(ell, gamma, i);
    }
}

fn minimal_cached(
    ell: &Ellipsoid,
    cache: &mut GravityCache,
    inp: &[Input],
    out: &mut [MinimalOut],
) {
    for (i, o) in inp.iter().zip(out.iter_mut()) {
        let gamma =
            cache.magnitude_mps2(GravityModel::ClosedForm, ell, i.state.lat_rad, i.state.h_m);
        *o = minimal_one(ell, gamma, i);
    }
}

/// Normal gravity alone (closed form), to show its share.
fn gravity_only(ell: &Ellipsoid, inp: &[Input], out: &mut [f64]) {
    for (i, o) in inp.iter().zip(out.iter_mut()) {
        *o = normal_gravity_mps2(ell, i.state.lat_rad, i.state.h_m);
    }
}

/// One loop measured: its name and a pass over all `n` samples.
struct Case {
    name: &'static str,
    run: Box<dyn FnMut()>,
}

fn cases(n: usize) -> Vec<Case> {
    let inp: Rc<[Input]> = flight(n).into();
    let comp = Compensator::default();
    let ell = WGS84;
    let full = || vec![Compensated::default(); n];
    let min = || vec![MinimalOut::default(); n];
    let case = |name, run: Box<dyn FnMut()>| Case { name, run };
    let mut d1 = vec![[0.0; 3]; n];
    let mut d2 = vec![[[0.0; LANES]; 3]; n / LANES];
    let mut d3 = d2.clone();
    let (i8, l1) = (inp.clone(), Rc::<[NavLanes]>::from(in_lanes(&inp)));
    let l2 = l1.clone();
    let (i1, i2, i3, i4, i5, i6, i7) = (
        inp.clone(),
        inp.clone(),
        inp.clone(),
        inp.clone(),
        inp.clone(),
        inp.clone(),
        inp,
    );
    let (mut o1, mut o2, mut o3) = (full(), full(), full());
    let (mut m1, mut m2, mut m3) = (min(), min(), min());
    let mut g1 = vec![0.0; n];
    let mut cache1 = GravityCache::new();
    let mut cache2 = GravityCache::new();
    vec![
        case(
            "floor_full",
            Box::new(move || floor_full(black_box(&i1), black_box(&mut o1))),
        ),
        case(
            "compensate",
            Box::new(move || compensate_full(&comp, black_box(&i2), black_box(&mut o2))),
        ),
        case(
            "compensate_cached",
            Box::new(move || {
                compensate_full_cached(&comp, &mut cache1, black_box(&i3), black_box(&mut o3))
            }),
        ),
        case(
            "floor_minimal",
            Box::new(move || floor_minimal(black_box(&i4), black_box(&mut m1))),
        ),
        case(
            "minimal",
            Box::new(move || minimal(&ell, black_box(&i5), black_box(&mut m2))),
        ),
        case(
            "minimal_cached",
            Box::new(move || minimal_cached(&ell, &mut cache2, black_box(&i6), black_box(&mut m3))),
        ),
        case(
            "gravity_only",
            Box::new(move || gravity_only(&ell, black_box(&i7), black_box(&mut g1))),
        ),
        case(
            "d_exact",
            Box::new(move || d_scalar(&ell, black_box(&i8), black_box(&mut d1))),
        ),
        case(
            "d_exact_lanes",
            Box::new(move || d_lanes(&ell, black_box(&l1), black_box(&mut d2))),
        ),
        case(
            "d_exact_lanes_avx2",
            Box::new(move || d_lanes_widest(&ell, black_box(&l2), black_box(&mut d3))),
        ),
    ]
}

/// The samples' navigation states eight at a time (`n` is a multiple of [`LANES`]).
fn in_lanes(inp: &[Input]) -> Vec<NavLanes> {
    inp.chunks_exact(LANES)
        .map(|g| lanes::from_states(&core::array::from_fn(|l| g[l].state)))
        .collect()
}

/// `d_exact` of every sample, one at a time.
fn d_scalar(ell: &Ellipsoid, inp: &[Input], out: &mut [[f64; 3]]) {
    for (o, i) in out.iter_mut().zip(inp) {
        *o = d_exact(ell, &i.state).to_array();
    }
}

/// `lanes::d_exact` of every group of eight samples (baseline x86-64 build: SSE2, two lanes
/// per register).
#[inline(always)]
fn d_lanes(ell: &Ellipsoid, inp: &[NavLanes], out: &mut [[[f64; LANES]; 3]]) {
    for (o, l) in out.iter_mut().zip(inp) {
        *o = lanes::d_exact(ell, l);
    }
}

/// [`d_lanes`] compiled with AVX2 (four lanes per register) when the CPU has it, as the
/// Python module's `simd::widest` runs it; the baseline build otherwise.
fn d_lanes_widest(ell: &Ellipsoid, inp: &[NavLanes], out: &mut [[[f64; LANES]; 3]]) {
    #[cfg(target_arch = "x86_64")]
    if std::is_x86_feature_detected!("avx2") {
        #[target_feature(enable = "avx2")]
        fn avx2(ell: &Ellipsoid, inp: &[NavLanes], out: &mut [[[f64; LANES]; 3]]) {
            d_lanes(ell, inp, out);
        }
        // SAFETY: the CPU has AVX2, checked just above.
        return unsafe { avx2(ell, inp, out) };
    }
    d_lanes(ell, inp, out);
}

fn criterion_benches(c: &mut Criterion) {
    for (label, n) in [("stream_1Mi", N_STREAM), ("cache_4096", N_CACHE)] {
        let mut group = c.benchmark_group(format!("compensate/{label}"));
        group.throughput(Throughput::Elements(n as u64));
        if n == N_STREAM {
            group.sample_size(20);
        }
        for mut case in cases(n) {
            group.bench_function(case.name, |b| b.iter(&mut case.run));
        }
        group.finish();
    }
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    let m = v.len() / 2;
    if v.len() % 2 == 1 {
        v[m]
    } else {
        0.5 * (v[m - 1] + v[m])
    }
}

/// Interleaved rounds: every case once per round, ns per sample per case and per round; the
/// ratios are taken within a round (same machine load), then the median over rounds.
fn summary(rounds: usize) {
    for (label, n, reps) in [("stream", N_STREAM, 1usize), ("cache", N_CACHE, 256)] {
        let mut cs = cases(n);
        for c in cs.iter_mut() {
            (c.run)(); // warm up: page in the outputs, fill the caches
        }
        let mut ns: Vec<Vec<f64>> = vec![Vec::new(); cs.len()];
        for _ in 0..rounds {
            for (k, c) in cs.iter_mut().enumerate() {
                let t0 = Instant::now();
                for _ in 0..reps {
                    (c.run)();
                }
                ns[k].push(t0.elapsed().as_secs_f64() * 1e9 / (n * reps) as f64);
            }
        }
        let idx = |name: &str| cs.iter().position(|c| c.name == name).unwrap_or(0);
        let ratio = |a: usize, b: usize| {
            let mut r: Vec<f64> = ns[a].iter().zip(&ns[b]).map(|(x, y)| x / y).collect();
            median(&mut r)
        };
        let (ff, fm) = (idx("floor_full"), idx("floor_minimal"));
        for (k, c) in cs.iter().enumerate() {
            let floor = if c.name.starts_with("compensate") {
                ff
            } else {
                fm
            };
            let med = median(&mut ns[k].clone());
            if c.name.starts_with("d_exact_lanes") {
                println!(
                    "RESULT core.{label}.{} ns_per_sample={med:.2} speedup_over_scalar={:.2}",
                    c.name,
                    ratio(idx("d_exact"), k)
                );
            } else if c.name.starts_with("floor") || c.name == "gravity_only" || c.name == "d_exact"
            {
                println!("RESULT core.{label}.{} ns_per_sample={med:.2}", c.name);
            } else {
                println!(
                    "RESULT core.{label}.{} ns_per_sample={med:.2} ratio_to_floor={:.2}",
                    c.name,
                    ratio(k, floor)
                );
            }
        }
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let listing = args.iter().any(|a| a == "--list" || a == "--test");
    let summary_only = std::env::var_os("ACCALIGN_BENCH_SUMMARY_ONLY").is_some();
    if !summary_only {
        let mut c = Criterion::default()
            .warm_up_time(Duration::from_secs(1))
            .measurement_time(Duration::from_secs(3))
            .configure_from_args();
        criterion_benches(&mut c);
        c.final_summary();
    }
    if !listing {
        let rounds = std::env::var("ACCALIGN_BENCH_ROUNDS")
            .ok()
            .and_then(|s| s.parse().ok())
            .unwrap_or(15);
        summary(rounds);
    }
}
