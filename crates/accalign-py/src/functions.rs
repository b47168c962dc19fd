//! The vectorised native functions. Each takes its arguments as [`Columns`] — one `(N, w)`
//! float64 array per argument, in the order its doc gives — plus option names, and returns an
//! `(N, O)` array; each sample is turned into core types and handed to the core by
//! [`map_rows`]. Units are SI and radians, frames NED (navigation) and FRD (body), as in the
//! core and conventions §1–§2.

use accalign_core::Ellipsoid;
use accalign_core::budget::allocation::{
    Envelope, GridRange, Rule, allocate as core_allocate, worst_case,
};
use accalign_core::budget::triad::{
    DirectionErrorModel, TriadSigmas, direction_error_rad, orientation_function as core_f,
};
use accalign_core::calibration::{
    two_position as core_two_position, two_position_sigma as core_tps,
};
use accalign_core::compensate::Compensator;
use accalign_core::frames::{Body, Ned, Rotation, Vector};
use accalign_core::gravity::{Deflection, GravityModel};
use accalign_core::motion::lanes::{self, NavLanes};
use accalign_core::motion::{
    DModel, DTerms, NavState, PaperMotion, eotvos_classic_mps2, eotvos_exact_mps2,
    eotvos_harlan_mps2,
};
use accalign_core::sensitivity::{
    HeightTerm, PerParameter, Sensitivities, d_motion_exact, d_paper_spherical, d_total, d1_exact,
    d2_exact, height_term as core_height_term,
};
use accalign_core::vertical::{
    VerticalError, apparent_vertical_angle_rad, apparent_vertical_angle_small_over_g_rad,
    apparent_vertical_angle_small_rad, gamma_great_circle_mps2, gamma_mps2,
    gamma_second_order_mps2, max_tilt_rad, paper_eq1_angle_legacy_rad, tilt_ned,
};
use numpy::{PyArray2, PyReadwriteArray2};
use pyo3::prelude::*;

use crate::convert::{
    Columns, choice, ellipsoid_named, map_rows, map_rows_in_lanes_into, map_rows_into, named,
    nav_state, vec3,
};
use crate::error::CoreError;

type Out<'py> = PyResult<Bound<'py, PyArray2<f64>>>;

/// `model` of normal gravity, by the core's names ([`GravityModel`]'s [`Named`]).
pub fn parse_gravity_model(arg: &str, value: &str) -> Result<GravityModel, CoreError> {
    named(arg, value)
}

/// `model` of the motion term, by the core's names ([`DModel`]'s [`Named`]).
pub fn parse_d_model(arg: &str, value: &str) -> Result<DModel, CoreError> {
    named(arg, value)
}

/// `D^n` under `model` as the compensator forms it: for Harlan, which has a vertical channel
/// only, the exact horizontal terms with Harlan's vertical one.
fn d_ned_of(ell: Ellipsoid, model: DModel, state: &NavState) -> Vector<Ned> {
    Compensator {
        ellipsoid: ell,
        model,
        ..Compensator::default()
    }
    .d_ned(state)
}

/// Normal gravity γ (m/s²). Columns: `lat` (rad), `h` (m) → `γ`.
#[pyfunction]
pub fn normal_gravity<'py>(
    py: Python<'py>,
    columns: Columns<'py>,
    model: &str,
    ellipsoid: &str,
) -> Out<'py> {
    let (m, ell) = (
        parse_gravity_model("model", model)?,
        ellipsoid_named(ellipsoid)?,
    );
    map_rows(py, &columns, |&[lat, h]: &[f64; 2]| {
        Ok([m.magnitude_mps2(&ell, lat, h)])
    })
}

/// Gravity vector `g^n` (m/s², NED). Columns: `lat`, `h`, `zeta`, `eta` (rad) → `g_N, g_E, g_D`.
#[pyfunction]
pub fn gravity_vector<'py>(
    py: Python<'py>,
    columns: Columns<'py>,
    model: &str,
    ellipsoid: &str,
) -> Out<'py> {
    let (m, ell) = (
        parse_gravity_model("model", model)?,
        ellipsoid_named(ellipsoid)?,
    );
    map_rows(py, &columns, |&[lat, h, zeta_rad, eta_rad]: &[f64; 4]| {
        let d = Deflection { zeta_rad, eta_rad };
        Ok(m.gravity_ned(&ell, lat, h, d).to_array())
    })
}

/// Radii of curvature (m). Columns: `lat` → `M` (meridian), `N` (prime vertical).
#[pyfunction]
pub fn radii<'py>(py: Python<'py>, columns: Columns<'py>, ellipsoid: &str) -> Out<'py> {
    let ell = ellipsoid_named(ellipsoid)?;
    map_rows(py, &columns, |&[lat]: &[f64; 1]| {
        let r = ell.radii(lat);
        Ok([r.meridian_m, r.prime_vertical_m])
    })
}

/// Geodetic → ECEF (m), theory §0, §5.3. Columns: `lat`, `lon` (rad), `h` (m) → `x, y, z`.
#[pyfunction]
pub fn geodetic_to_ecef<'py>(py: Python<'py>, columns: Columns<'py>, ellipsoid: &str) -> Out<'py> {
    let ell = ellipsoid_named(ellipsoid)?;
    map_rows(py, &columns, |&[lat, lon, h]: &[f64; 3]| {
        Ok(ell.ecef(lat, lon, h).to_array())
    })
}

/// ECEF → geodetic, theory §0, §5.3. Columns: `r_ecef` (3, m) → `lat`, `lon` (rad), `h` (m).
#[pyfunction]
pub fn ecef_to_geodetic<'py>(py: Python<'py>, columns: Columns<'py>, ellipsoid: &str) -> Out<'py> {
    let ell = ellipsoid_named(ellipsoid)?;
    map_rows(py, &columns, |r: &[f64; 3]| {
        let (lat, lon, h) = ell.geodetic(&vec3(r));
        Ok([lat, lon, h])
    })
}

fn paper_motion(r: &[f64]) -> PaperMotion {
    PaperMotion {
        speed_mps: r[0],
        course_rad: r[1],
        hdot_mps: r[2],
        speed_rate_mps2: r[3],
        course_rate_radps: r[4],
        hddot_mps2: r[5],
    }
}

/// The paper's parameters as NED velocity and `dv^n/dt`. Columns: `V`, `k`, `hdot`, `Vdot`,
/// `kdot`, `hddot` → `v_N, v_E, v_D, a_N, a_E, a_D`.
#[pyfunction]
pub fn paper_to_ned<'py>(py: Python<'py>, columns: Columns<'py>) -> Out<'py> {
    map_rows(py, &columns, |r: &[f64; 6]| {
        let s = NavState::from_paper(0.0, 0.0, 0.0, &paper_motion(r));
        let (v, a) = (s.v_ned_mps.to_array(), s.a_ned_mps2.to_array());
        Ok([v[0], v[1], v[2], a[0], a[1], a[2]])
    })
}

/// Inverse of [`paper_to_ned`]. Columns: `v_N, v_E, v_D, a_N, a_E, a_D` → `V`, `k` (in
/// [0, 2π), 0 at V = 0), `hdot`, `Vdot`, `kdot`, `hddot`.
#[pyfunction]
pub fn ned_to_paper<'py>(py: Python<'py>, columns: Columns<'py>) -> Out<'py> {
    map_rows(py, &columns, |r: &[f64; 6]| {
        let m = nav_state(0.0, 0.0, &r[0..3], &r[3..6]).to_paper();
        Ok([
            m.speed_mps,
            m.course_rad,
            m.hdot_mps,
            m.speed_rate_mps2,
            m.course_rate_radps,
            m.hddot_mps2,
        ])
    })
}

/// The paper's D terms (m/s²). Columns: `lat`, `h`, `v_N, v_E, v_D`, `a_N, a_E, a_D` →
/// `D1, D2, D` into the rows of `out` (a C-contiguous `(3, N)` float64 array, e.g.
/// `numpy.empty`). The exact model runs in lanes ([`lanes::d_exact`], within 2⁻⁵⁰ of the
/// scalar path); every model refuses a value that is not finite, so that the Python side
/// need not read the arguments first (`pack(..., finite=False)`).
#[pyfunction]
pub fn d_terms<'py>(
    py: Python<'py>,
    columns: Columns<'py>,
    mut out: PyReadwriteArray2<'py, f64>,
    model: &str,
    ellipsoid: &str,
) -> PyResult<()> {
    let (m, ell) = (parse_d_model("model", model)?, ellipsoid_named(ellipsoid)?);
    if m == DModel::Exact {
        return map_rows_in_lanes_into(
            py,
            &columns,
            &mut out,
            #[inline(always)]
            |x: &NavLanes| {
                let [d_n, d_e, d_d] = lanes::d_exact(&ell, x);
                [d_n, d_e, d_d.map(|d| -d)]
            },
        );
    }
    map_rows_into(py, &columns, &mut out, |r: &[f64; 8]| {
        if !r.iter().all(|x| x.is_finite()) {
            return Err(CoreError::invalid("every argument", "must be finite"));
        }
        let s = nav_state(r[0], r[1], &r[2..5], &r[5..8]);
        let d = DTerms::from_ned(&d_ned_of(ell, m, &s));
        Ok([d.d1_mps2, d.d2_mps2, d.d_mps2])
    })
}

/// Eötvös correction E (m/s²). Columns: `lat`, `h`, `v_N, v_E, v_D`, `radius` (m, used by
/// `"classic"` only) → `E`. `model`: `"exact"`, `"harlan"`, `"classic"`.
#[pyfunction]
pub fn eotvos<'py>(
    py: Python<'py>,
    columns: Columns<'py>,
    model: &str,
    ellipsoid: &str,
) -> Out<'py> {
    #[derive(Clone, Copy)]
    enum Model {
        Exact,
        Harlan,
        Classic,
    }
    let options = [
        ("exact", Model::Exact),
        ("harlan", Model::Harlan),
        ("classic", Model::Classic),
    ];
    let (m, ell) = (
        choice("model", model, &options)?,
        ellipsoid_named(ellipsoid)?,
    );
    map_rows(py, &columns, |r: &[f64; 6]| {
        let s = nav_state(r[0], r[1], &r[2..5], &[0.0; 3]);
        Ok([match m {
            Model::Exact => eotvos_exact_mps2(&ell, &s),
            Model::Harlan => eotvos_harlan_mps2(&ell, &s),
            Model::Classic => eotvos_classic_mps2(&ell, &s, r[5]),
        }])
    })
}

/// Specific force `f^n = D^n − g^n` (m/s², NED). Columns: `lat`, `h`, `v` (3), `a` (3),
/// `zeta`, `eta` → `f_N, f_E, f_D`.
#[pyfunction]
pub fn specific_force<'py>(
    py: Python<'py>,
    columns: Columns<'py>,
    gravity_model: &str,
    d_model: &str,
    ellipsoid: &str,
) -> Out<'py> {
    let base = Compensator {
        ellipsoid: ellipsoid_named(ellipsoid)?,
        gravity_model: parse_gravity_model("gravity_model", gravity_model)?,
        model: parse_d_model("d_model", d_model)?,
        ..Compensator::default()
    };
    map_rows(py, &columns, |r: &[f64; 10]| {
        let comp = Compensator {
            deflection: Deflection {
                zeta_rad: r[8],
                eta_rad: r[9],
            },
            ..base
        };
        let s = nav_state(r[0], r[1], &r[2..5], &r[5..8]);
        // A body frame that coincides with NED reads f^n itself.
        Ok(comp.expected_reading(&Rotation::identity(), &s).to_array())
    })
}

/// Which D's sensitivities are wanted (theory §8).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Term {
    Motion,
    Height,
    Total,
    PaperSpherical,
    D1,
    D2,
}

fn parse_term(value: &str) -> Result<Term, CoreError> {
    choice(
        "term",
        value,
        &[
            ("D", Term::Motion),
            ("height", Term::Height),
            ("D_total", Term::Total),
            ("D_paper_spherical", Term::PaperSpherical),
            ("D1", Term::D1),
            ("D2", Term::D2),
        ],
    )
}

fn parse_height_term(value: &str) -> Result<HeightTerm, CoreError> {
    named("height_term", value)
}

fn sensitivities_of(
    t: Term,
    ht: HeightTerm,
    ell: &Ellipsoid,
    lat: f64,
    h: f64,
    m: &PaperMotion,
) -> Sensitivities {
    match t {
        Term::Motion => d_motion_exact(ell, lat, h, m),
        Term::Height => core_height_term(ell, lat, h, ht),
        Term::Total => d_total(ell, lat, h, m, ht),
        Term::PaperSpherical => d_paper_spherical(ell, lat, h, m),
        Term::D1 => d1_exact(ell, lat, h, m),
        Term::D2 => d2_exact(ell, lat, h, m),
    }
}

/// Sensitivities ∂D/∂p (units per parameter, theory §8). Columns: `lat`, `h`, `V`, `k`,
/// `hdot`, `Vdot`, `kdot`, `hddot` → one column per parameter of [`accalign_core::sensitivity::Parameter`].
#[pyfunction]
pub fn sensitivities<'py>(
    py: Python<'py>,
    columns: Columns<'py>,
    term: &str,
    height_term: &str,
    ellipsoid: &str,
) -> Out<'py> {
    let (t, ht) = (parse_term(term)?, parse_height_term(height_term)?);
    let ell = ellipsoid_named(ellipsoid)?;
    map_rows(py, &columns, |r: &[f64; 8]| {
        let m = paper_motion(&r[2..8]);
        Ok(sensitivities_of(t, ht, &ell, r[0], r[1], &m).to_array())
    })
}

fn grid(arg: &str, (min, max, steps): (f64, f64, usize)) -> Result<GridRange, CoreError> {
    crate::convert::finite(&format!("{arg} min"), min)?;
    crate::convert::finite(&format!("{arg} max"), max)?;
    if steps == 0 {
        return Err(CoreError::invalid(arg, "must have at least 1 step"));
    }
    Ok(GridRange { min, max, steps })
}

/// Largest |∂D/∂p| over a grid of courses and latitudes (theory §8). Columns: `h`, `V`,
/// `hdot`, `Vdot`, `kdot`, `hddot` → one column per parameter; `course` and `lat` are
/// `(min, max, steps)` grids in rad.
#[pyfunction]
#[allow(clippy::too_many_arguments)]
pub fn worst_case_sensitivities<'py>(
    py: Python<'py>,
    columns: Columns<'py>,
    course: (f64, f64, usize),
    lat: (f64, f64, usize),
    term: &str,
    height_term: &str,
    ellipsoid: &str,
) -> Out<'py> {
    let (t, ht) = (parse_term(term)?, parse_height_term(height_term)?);
    let ell = ellipsoid_named(ellipsoid)?;
    let envelope = Envelope {
        course_rad: grid("course", course)?,
        lat_rad: grid("lat", lat)?,
    };
    map_rows(py, &columns, |r: &[f64; 6]| {
        let (h, m) = (r[0], paper_motion(&[r[1], 0.0, r[2], r[3], r[4], r[5]]));
        let worst = worst_case(&envelope, |lat_rad, course_rad| {
            let at = PaperMotion { course_rad, ..m };
            sensitivities_of(t, ht, &ell, lat_rad, h, &at)
        });
        Ok(worst.to_array())
    })
}

/// Allowed parameter errors for |δD| ≤ Δ (theory §8). Columns: `delta` (m/s²), 8
/// sensitivities, 8 weights (used by the weighted rules) → 8 allowed errors (NaN where
/// unconstrained), `n_constrained`. `rule`: `"single"`, `"equal_worst_case"`, `"equal_rss"`,
/// `"weighted_linear"`, `"weighted_rss"`.
#[pyfunction]
pub fn allocate<'py>(py: Python<'py>, columns: Columns<'py>, rule: &str) -> Out<'py> {
    #[derive(Clone, Copy)]
    enum Name {
        Single,
        EqualWorstCase,
        EqualRss,
        WeightedLinear,
        WeightedRss,
    }
    let name = choice(
        "rule",
        rule,
        &[
            ("single", Name::Single),
            ("equal_worst_case", Name::EqualWorstCase),
            ("equal_rss", Name::EqualRss),
            ("weighted_linear", Name::WeightedLinear),
            ("weighted_rss", Name::WeightedRss),
        ],
    )?;
    map_rows(py, &columns, |r: &[f64; 17]| {
        let s = PerParameter::from_array(core::array::from_fn(|i| r[1 + i]));
        let w = PerParameter::from_array(core::array::from_fn(|i| r[9 + i]));
        let rule = match name {
            Name::Single => Rule::Single,
            Name::EqualWorstCase => Rule::EqualWorstCase,
            Name::EqualRss => Rule::EqualRss,
            Name::WeightedLinear => Rule::WeightedLinear(w),
            Name::WeightedRss => Rule::WeightedRss(w),
        };
        let a = core_allocate(r[0], &s, &rule)?;
        let allowed = a.allowed.to_array().map(|x| x.unwrap_or(f64::NAN));
        let mut out = [0.0; 9];
        out[..8].copy_from_slice(&allowed);
        out[8] = a.n_constrained as f64;
        Ok(out)
    })
}

/// Rms direction error σ (rad) of a triad (theory §4). Columns: `sigma_sa` (rad), `sigma_a0`
/// (g), `sigma_a1`, direction (3, body) → `σ`. `model`: `"physical_total_angle"`,
/// `"physical_per_component"`, `"paper_p1"`, `"paper_p2"`, `"paper_p3"`.
#[pyfunction]
pub fn sigma_triad<'py>(py: Python<'py>, columns: Columns<'py>, model: &str) -> Out<'py> {
    let m = choice(
        "model",
        model,
        &[
            (
                "physical_total_angle",
                DirectionErrorModel::PhysicalTotalAngle,
            ),
            (
                "physical_per_component",
                DirectionErrorModel::PhysicalPerComponent,
            ),
            ("paper_p1", DirectionErrorModel::PaperP1),
            ("paper_p2", DirectionErrorModel::PaperP2),
            ("paper_p3", DirectionErrorModel::PaperP3),
        ],
    )?;
    map_rows(py, &columns, |r: &[f64; 6]| {
        let s = TriadSigmas {
            sigma_sa_rad: r[0],
            sigma_a0_g: r[1],
            sigma_a1: r[2],
        };
        Ok([direction_error_rad(&s, &vec3::<Body>(&r[3..6]), m)?])
    })
}

/// Orientation function F(γ) (theory §4.1). Columns: direction (3, body) → `F`.
#[pyfunction]
pub fn orientation_function<'py>(py: Python<'py>, columns: Columns<'py>) -> Out<'py> {
    map_rows(py, &columns, |r: &[f64; 3]| Ok([core_f(&vec3::<Body>(r))?]))
}

/// Apparent-vertical angle θ (rad) (theory §3). Columns: `f` (3, NED), `g` (3, NED) → `θ`.
/// `method`: `"exact"`, `"small"`, `"small_over_g"`, `"legacy_eq1"` (NaN where arccos is
/// undefined).
#[pyfunction]
pub fn theta<'py>(py: Python<'py>, columns: Columns<'py>, method: &str) -> Out<'py> {
    #[derive(Clone, Copy)]
    enum Method {
        Exact,
        Small,
        SmallOverG,
        LegacyEq1,
    }
    let m = choice(
        "method",
        method,
        &[
            ("exact", Method::Exact),
            ("small", Method::Small),
            ("small_over_g", Method::SmallOverG),
            ("legacy_eq1", Method::LegacyEq1),
        ],
    )?;
    map_rows(py, &columns, |r: &[f64; 6]| {
        let (f, g) = (vec3::<Ned>(&r[0..3]), vec3::<Ned>(&r[3..6]));
        Ok([match m {
            Method::Exact => apparent_vertical_angle_rad(&f, &g)?,
            Method::Small => apparent_vertical_angle_small_rad(&f)?,
            Method::SmallOverG => apparent_vertical_angle_small_over_g_rad(&f, g.norm())?,
            Method::LegacyEq1 => match paper_eq1_angle_legacy_rad(&f, g.norm()) {
                Err(VerticalError::OutsideArccosDomain { .. }) => f64::NAN,
                other => other?,
            },
        }])
    })
}

/// Tilt of `f` from the ellipsoid normal (rad) (theory §3). Columns: `f` (3, NED) → north,
/// east, total angle.
#[pyfunction]
pub fn tilt<'py>(py: Python<'py>, columns: Columns<'py>) -> Out<'py> {
    map_rows(py, &columns, |r: &[f64; 3]| {
        let t = tilt_ned(&vec3(r))?;
        Ok([t.north_rad, t.east_rad, t.angle_rad()])
    })
}

/// Γ = |ε| |f_h| (m/s²) (theory §7). Columns: `eps` (rad), `f` (3, NED) → `Γ`.
#[pyfunction]
pub fn gamma<'py>(py: Python<'py>, columns: Columns<'py>) -> Out<'py> {
    map_rows(py, &columns, |r: &[f64; 4]| {
        Ok([gamma_mps2(r[0], &vec3(&r[1..4]))])
    })
}

/// Γ of great-circle flight (m/s²) (theory §7). Columns: `eps` (rad), `V` (m/s), `lat` (rad),
/// `omega` (rad/s) → `Γ`.
#[pyfunction]
pub fn gamma_great_circle<'py>(py: Python<'py>, columns: Columns<'py>) -> Out<'py> {
    map_rows(py, &columns, |&[eps, v, lat, omega]: &[f64; 4]| {
        Ok([gamma_great_circle_mps2(eps, omega, v, lat)])
    })
}

/// Second-order tilt error g ε²/2 (m/s²) (theory §7). Columns: `eps` (rad), `g` (m/s²).
#[pyfunction]
pub fn gamma_second_order<'py>(py: Python<'py>, columns: Columns<'py>) -> Out<'py> {
    map_rows(py, &columns, |&[eps, g]: &[f64; 2]| {
        Ok([gamma_second_order_mps2(eps, g)])
    })
}

/// Largest tilt (rad) with Γ ≤ Γ_allowed (theory §7). Columns: `gamma_allowed` (m/s²), `f_h`
/// (m/s²) → ε (inf where f_h = 0).
#[pyfunction]
pub fn max_tilt<'py>(py: Python<'py>, columns: Columns<'py>) -> Out<'py> {
    map_rows(py, &columns, |&[allowed, fh]: &[f64; 2]| {
        Ok([max_tilt_rad(allowed, fh)?])
    })
}

/// Two-position calibration (theory §2). Columns: `x1`, `x2`, `g` (m/s²) → `a0` (m/s²), `a1`.
#[pyfunction]
pub fn two_position<'py>(py: Python<'py>, columns: Columns<'py>) -> Out<'py> {
    map_rows(py, &columns, |&[x1, x2, g]: &[f64; 3]| {
        let m = core_two_position(x1, x2, g)?;
        Ok([m.a0_mps2, m.a1])
    })
}

/// One-sigma of a two-position calibration (theory §2). Columns: `sigma_x` (m/s²), `g`
/// (m/s²) → `σ_a0` (m/s²), `σ_a1`.
#[pyfunction]
pub fn two_position_sigma<'py>(py: Python<'py>, columns: Columns<'py>) -> Out<'py> {
    map_rows(py, &columns, |&[sx, g]: &[f64; 2]| {
        let s = core_tps(sx, g)?;
        Ok([s.a0_mps2, s.a1])
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn option_names() {
        let gm = parse_gravity_model("model", "paper_eq9");
        assert_eq!(gm, Ok(GravityModel::PaperEq9Linear));
        assert_eq!(parse_d_model("d_model", "HARLAN"), Ok(DModel::Harlan));
        let e = parse_d_model("d_model", "spherical").unwrap_err().0;
        assert!(e.starts_with("d_model must be one of") && e.contains("'paper_spherical'"));
        assert_eq!(parse_term("D_total"), Ok(Term::Total));
        assert_eq!(parse_height_term("linear"), Ok(HeightTerm::Linear));
    }

    #[test]
    fn harlan_d_keeps_the_exact_horizontal_terms() {
        let s = nav_state(0.8, 1000.0, &[100.0, 50.0, -2.0], &[0.1, 0.2, 0.3]);
        let exact = d_ned_of(accalign_core::WGS84, DModel::Exact, &s);
        let harlan = d_ned_of(accalign_core::WGS84, DModel::Harlan, &s);
        assert_eq!(
            (exact.north(), exact.east()),
            (harlan.north(), harlan.east())
        );
        let up = DModel::Harlan.d_up_mps2(&accalign_core::WGS84, &s);
        assert_eq!(-harlan.down(), up);
    }

    #[test]
    fn grids_need_a_step() {
        assert!(grid("lat", (0.0, 1.0, 0)).is_err());
        assert!(grid("lat", (f64::NAN, 1.0, 3)).is_err());
        assert_eq!(grid("lat", (0.0, 1.0, 3)).unwrap().steps, 3);
    }
}
