//! `accalign budget triad|motion|horizontal` against the paper's numbers (theory §4, §7, §8),
//! the optimal allocation's guarantees, and the unit parser's errors.
#![allow(clippy::unwrap_used)] // a test may panic on what it does not expect

mod common;

use common::*;
use serde_json::Value;

fn run(args: &[&str]) -> (Option<i32>, String, String) {
    let out = accalign().args(args).output().expect("run accalign");
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn json(args: &[&str]) -> Value {
    let mut all = vec!["budget"];
    all.extend_from_slice(args);
    all.extend_from_slice(&["--format", "json"]);
    let (code, stdout, stderr) = run(&all);
    assert_eq!(code, Some(0), "{all:?}: {stderr}");
    serde_json::from_str(&stdout).unwrap_or_else(|e| panic!("JSON: {e}: {stdout}"))
}

fn num(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

fn close(what: &str, got: f64, want: f64, rel: f64) {
    assert!(
        (got - want).abs() <= rel * want.abs(),
        "{what}: {got} vs {want}"
    );
}

/// Exit 2 with exactly one `error:` line containing `needle`.
fn usage_error(args: &[&str], needle: &str) {
    let (code, _, stderr) = run(args);
    assert_eq!(code, Some(2), "{args:?}: {stderr}");
    let lines: Vec<&str> = stderr.lines().collect();
    assert_eq!(lines.len(), 1, "{stderr:?}");
    assert!(
        lines[0].starts_with("error: ") && lines[0].contains(needle),
        "{stderr}"
    );
}

const PAPER_TRIAD: [&str; 7] = [
    "triad",
    "--sigma-sa",
    "0.1mrad",
    "--sigma-a0",
    "5e-5g",
    "--sigma-a1",
    "1e-4",
];

#[test]
fn triad_reproduces_the_paper_with_p1_and_gives_the_physical_values() {
    let mut args = PAPER_TRIAD.to_vec();
    args.extend(["--paper", "--direction", "0.3,-0.5,0.812404"]);
    let r = json(&args);
    let models = r["models"].as_array().unwrap();
    let (phys, p1) = (&models[0], &models[1]);
    assert_eq!(phys["model"], "physical_total_angle");
    assert_eq!(p1["model"], "paper_p1");
    // theory §4.2: P1 0.141421 / 0.173205 mrad; physical 0.122474 / 0.135401 mrad.
    close("P1 min", num(&p1["min"]["sigma_rad"]), 1.41421356e-4, 1e-6);
    close("P1 max", num(&p1["max"]["sigma_rad"]), 1.73205081e-4, 1e-6);
    assert!((num(&p1["min"]["sigma_rad"]) * 1e3 - 0.141).abs() < 5e-4);
    assert!((num(&p1["max"]["sigma_rad"]) * 1e3 - 0.173).abs() < 5e-4);
    close(
        "physical min",
        num(&phys["min"]["sigma_rad"]),
        1.22474487e-4,
        1e-6,
    );
    close(
        "physical max",
        num(&phys["max"]["sigma_rad"]),
        1.35400640e-4,
        1e-6,
    );
    assert_eq!(phys["min"]["location"], "axis");
    assert_eq!(phys["max"]["location"], "cube_diagonal");
    // theory §4: u = (0.3, −0.5, 0.812404): F = 0.7407, physical 0.132170, P1 0.165551 mrad.
    close(
        "F",
        num(&phys["at_direction"]["orientation_function"]),
        0.7407,
        1e-4,
    );
    close(
        "physical at u",
        num(&phys["at_direction"]["sigma_rad"]),
        1.32170e-4,
        1e-5,
    );
    close(
        "P1 at u",
        num(&p1["at_direction"]["sigma_rad"]),
        1.65551e-4,
        1e-5,
    );
    // The same in other units: 20.6265 arcsec = 0.1 mrad, 4.903325e-4 m/s² = 5e-5 g, 100 ppm.
    let same = json(&[
        "triad",
        "--sigma-sa",
        "20.6264806arcsec",
        "--sigma-a0",
        "4.903325e-4m/s2",
        "--sigma-a1",
        "100ppm",
        "--paper",
    ]);
    close(
        "units",
        num(&same["models"][1]["max"]["sigma_rad"]),
        1.73205081e-4,
        1e-6,
    );
}

#[test]
fn triad_text_table_names_where_the_extremes_are() {
    let (code, out, _) = run(&[
        "budget",
        PAPER_TRIAD[0],
        PAPER_TRIAD[1],
        PAPER_TRIAD[2],
        PAPER_TRIAD[3],
        PAPER_TRIAD[4],
        PAPER_TRIAD[5],
        PAPER_TRIAD[6],
        "--paper",
    ]);
    assert_eq!(code, Some(0));
    assert!(
        out.contains("0.141421") && out.contains("0.173205"),
        "{out}"
    );
    assert!(
        out.contains("cube diagonal") && out.contains("instrument axis"),
        "{out}"
    );
}

#[test]
fn horizontal_reproduces_the_papers_gamma_and_tilt_limit() {
    // theory §7: Ω = 7.3e-5, pole, 78 m/s, ε = 2.9e-4 rad → Γ = 3.30252e-6 m/s² ≈ 0.33 mGal.
    let r = json(&[
        "horizontal",
        "--speed",
        "78",
        "--lat",
        "90",
        "--tilt",
        "2.9e-4rad",
        "--earth-rate",
        "7.3e-5",
    ]);
    close("f_h", num(&r["horizontal_force_mps2"]), 1.1388e-2, 1e-12);
    close("Γ", num(&r["at_tilt"]["gamma_mps2"]), 3.30252e-6, 1e-9);
    assert!((num(&r["at_tilt"]["gamma_mps2"]) * 1e5 - 0.33).abs() < 0.005);
    assert_eq!(r["at_tilt"]["negligible"], true);
    close(
        "gε²/2",
        num(&r["at_tilt"]["second_order_mps2"]),
        4.1e-7,
        0.02,
    );
    // WGS-84 Ω and ε = 1′: Γ = 3.30906e-6; 1 mGal at 78 m/s at the pole allows ≈ 3.0′.
    let r = json(&[
        "horizontal",
        "--speed",
        "78",
        "--lat",
        "90",
        "--tilt",
        "1arcmin",
    ]);
    close("Γ(1′)", num(&r["at_tilt"]["gamma_mps2"]), 3.30906e-6, 1e-5);
    let eps_arcmin = num(&r["max_tilt_rad"]).to_degrees() * 60.0;
    assert!((eps_arcmin - 3.0).abs() < 0.05, "{eps_arcmin}′");
    // At 250 m/s and 45°, Γ = 0.75 mGal for ε = 1′; 900 km/h is 250 m/s.
    let r = json(&[
        "horizontal",
        "--speed",
        "900km/h",
        "--lat",
        "45deg",
        "--tilt",
        "1arcmin",
    ]);
    assert!((num(&r["at_tilt"]["gamma_mps2"]) * 1e5 - 0.75).abs() < 0.01);
    // On the equator nothing limits the tilt.
    let r = json(&["horizontal", "--speed", "78", "--lat", "0"]);
    assert!(r["max_tilt_rad"].is_null());
}

fn allowed(r: &Value, rule: usize, p: &str) -> Option<f64> {
    r["allocations"][rule]["allowed"][p].as_f64()
}

#[test]
fn motion_reproduces_the_allowed_error_table() {
    // theory §8: east, 78 m/s, φ = 45°, h = 0, height term included, Δ = 1 mGal.
    let r = json(&[
        "motion",
        "--speed",
        "78",
        "--heading",
        "90",
        "--lat",
        "45",
        "--alt",
        "0",
        "--allowed",
        "1mGal",
    ]);
    let s = &r["sensitivities"]["d"];
    close("∂D/∂V", num(&s["v"]), -1.27543664e-4, 1e-8);
    close("∂D/∂φ", num(&s["phi"]), 8.04703237e-3, 1e-8);
    close("∂D/∂h", num(&s["h"]), -3.08793681e-6, 1e-8);
    assert_eq!(num(&s["hddot"]), 1.0);
    // single
    close("δV single", allowed(&r, 0, "v").unwrap(), 0.0784, 1e-3);
    close("δφ single", allowed(&r, 0, "phi").unwrap(), 1.2427e-3, 1e-4);
    close("δh single", allowed(&r, 0, "h").unwrap(), 3.238, 1e-3);
    close("δḧ single", allowed(&r, 0, "hddot").unwrap(), 1e-5, 1e-12);
    // equal worst-case, n = 4
    assert_eq!(r["allocations"][1]["n_constrained"], 4);
    close("δV equal", allowed(&r, 1, "v").unwrap(), 0.0196, 2e-3);
    close("δφ equal", allowed(&r, 1, "phi").unwrap(), 3.107e-4, 1e-3);
    close("δh equal", allowed(&r, 1, "h").unwrap(), 0.810, 1e-3);
    close("δḧ equal", allowed(&r, 1, "hddot").unwrap(), 2.5e-6, 1e-12);
    // equal RSS
    close("δV RSS", allowed(&r, 2, "v").unwrap(), 0.0392, 1e-3);
    // k has zero sensitivity on an east course: not constrained by D.
    assert!(allowed(&r, 0, "k").is_none() && allowed(&r, 1, "hdot").is_none());
    // Northward: ∂D/∂k = −8.04383419e-3, δk = 1.243e-3 rad = 0.071° for 1 mGal.
    let r = json(&["motion", "--speed", "78", "--heading", "0", "--lat", "45"]);
    close(
        "∂D/∂k north",
        num(&r["sensitivities"]["d"]["k"]),
        -8.04383419e-3,
        1e-8,
    );
    close("δk north", allowed(&r, 0, "k").unwrap(), 1.243e-3, 1e-3);
    // D1 and D2 sensitivities are printed too (east: ∂D2/∂k = 2ΩV sin φ + V² tan φ/(N+h)).
    assert!(num(&r["sensitivities"]["d1"]["vdot"]) == 1.0);
}

#[test]
fn the_optimal_allocation_meets_its_bound_and_beats_equal_allocation() {
    let base = [
        "motion",
        "--speed",
        "78",
        "--heading",
        "90",
        "--lat",
        "45",
        "--allowed",
        "1mGal",
    ];
    let envelope = ["--envelope", "heading=0:360:5,lat=30:60:5"];
    for extra in [
        vec![],
        vec!["--rss"],
        envelope.to_vec(),
        [envelope.as_slice(), &["--rss"]].concat(),
        vec!["--weights", "hddot=5,phi=0.1"],
    ] {
        let mut args = base.to_vec();
        args.extend(extra.iter().copied());
        let r = json(&args);
        let o = &r["optimal"];
        let delta = num(&r["allowed_mps2"]);
        assert!(
            num(&o["worst_error_mps2"]) <= delta * (1.0 + 1e-6),
            "{extra:?}: {o}"
        );
        assert!(
            num(&o["objective"]) >= num(&o["equal_objective"]) - 1e-6,
            "{extra:?}: {o}"
        );
        // Equal worst-case allocation at the worst sensitivities also holds (by construction).
        let worst = &r["worst_sensitivities"];
        let sum: f64 = r["allocations"][1]["allowed"]
            .as_object()
            .unwrap()
            .iter()
            .filter_map(|(k, v)| v.as_f64().map(|d| d * num(&worst[k]).abs()))
            .sum();
        assert!(sum <= delta * (1.0 + 1e-12), "{extra:?}: {sum}");
    }
}

#[test]
fn the_envelope_takes_the_worst_case_and_weights_move_the_optimum() {
    let r = json(&[
        "motion",
        "--speed",
        "78",
        "--heading",
        "90",
        "--lat",
        "45",
        "--envelope",
        "heading=0:360,lat=30:60",
    ]);
    assert_eq!(r["envelope_points"], 361 * 31);
    // Over all headings the course matters: k is constrained, n = 5.
    assert_eq!(r["allocations"][1]["n_constrained"], 5);
    let w = num(&r["worst_sensitivities"]["v"]);
    assert!(
        w > 1.27543664e-4,
        "the envelope's worst |∂D/∂V| exceeds the east value: {w}"
    );
    let low = json(&["motion", "--speed", "78", "--heading", "90", "--lat", "45"]);
    let high = json(&[
        "motion",
        "--speed",
        "78",
        "--heading",
        "90",
        "--lat",
        "45",
        "--weights",
        "hddot=6",
    ]);
    let d = |r: &Value| num(&r["optimal"]["allowed"]["hddot"]);
    assert!(
        d(&high) > d(&low),
        "a larger weight loosens δḧ: {} vs {}",
        d(&high),
        d(&low)
    );
    assert_eq!(num(&high["optimal"]["weights"]["hddot"]), 6.0);
    assert_eq!(
        num(&high["optimal"]["weights"]["phi"]),
        0.5,
        "others keep DEFAULT_WEIGHTS"
    );
}

#[test]
fn quantities_with_unknown_or_wrong_units_are_usage_errors() {
    usage_error(
        &[
            "budget",
            "motion",
            "--speed",
            "78furlongs/fortnight",
            "--lat",
            "45",
        ],
        "unknown unit",
    );
    usage_error(
        &["budget", "motion", "--speed", "78mrad", "--lat", "45"],
        "is a unit of an angle",
    );
    usage_error(
        &[
            "budget",
            "motion",
            "--speed",
            "78",
            "--lat",
            "45",
            "--allowed",
            "1mgal/s",
        ],
        "--allowed",
    );
    usage_error(
        &[
            "budget",
            "motion",
            "--speed",
            "78",
            "--lat",
            "45",
            "--weights",
            "speed=2",
        ],
        "unknown parameter 'speed'",
    );
    usage_error(
        &[
            "budget",
            "motion",
            "--speed",
            "78",
            "--lat",
            "45",
            "--envelope",
            "alt=0:10",
        ],
        "unknown envelope key",
    );
    usage_error(
        &[
            "budget",
            "triad",
            "--sigma-sa",
            "-1mrad",
            "--sigma-a0",
            "1",
            "--sigma-a1",
            "1",
        ],
        "negative",
    );
    usage_error(
        &[
            "budget",
            "triad",
            "--sigma-sa",
            "1mrad",
            "--sigma-a0",
            "1",
            "--sigma-a1",
            "1",
            "--direction",
            "0,0,0",
        ],
        "direction",
    );
    usage_error(
        &["budget", "horizontal", "--speed", "78", "--lat", "95"],
        "outside",
    );
}

#[test]
fn help_teaches_every_flag_with_its_unit() {
    for (sub, needles) in [
        (
            "triad",
            vec![
                "--sigma-sa",
                "mrad",
                "arcsec",
                "--sigma-a0",
                "5e-5g",
                "ug",
                "--sigma-a1",
                "ppm",
                "--direction",
                "--paper",
                "0.141",
            ],
        ),
        (
            "motion",
            vec![
                "--speed",
                "km/h",
                "kn",
                "--heading",
                "deg",
                "--lat",
                "--alt",
                "km",
                "--allowed",
                "mGal",
                "--envelope",
                "--weights",
                "hddot=2",
                "--rss",
                "DEFAULT_WEIGHTS",
            ],
        ),
        (
            "horizontal",
            vec![
                "--speed",
                "--lat",
                "--allowed",
                "--tilt",
                "arcmin",
                "--earth-rate",
                "deg/h",
            ],
        ),
    ] {
        let (code, help, _) = run(&["budget", sub, "--help"]);
        assert_eq!(code, Some(0));
        for n in needles {
            assert!(help.contains(n), "budget {sub} --help lacks {n:?}");
        }
    }
}
