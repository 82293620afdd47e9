//! The general studies (`lagrange_study`, behind `cargo lagrange study`) against closed forms:
//! a damped oscillator's modes and frequency response, an equal double pendulum's mode shapes,
//! and the gravity-gradient satellite's DeBra–Delp stability chart.

use lagrange_models::{
    CartesianPendulum, DoublePendulum, GravityGradientAttitude, SpringMassDamper, StationCableCounterweight,
};
use lagrange_runtime::model::Model;
use lagrange_runtime::nalgebra::Complex;
use lagrange_study::{run, StudyArgs};

fn arguments(model: &str, set: &[&str], vary: &[&str], out: &str) -> StudyArgs {
    let out = std::env::temp_dir().join(format!("lagrange-study-{out}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    StudyArgs {
        model: model.to_string(),
        set: set.iter().map(|text| text.to_string()).collect(),
        parameters: None,
        vary: vary.iter().map(|text| text.to_string()).collect(),
        frequencies: None,
        shard: None,
        out,
    }
}

fn csv(path: &std::path::Path) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(str::to_string).collect();
    (header, lines.map(|line| line.split(',').map(str::to_string).collect()).collect())
}

/// `m ẍ + c ẋ + k x = F`: ω_n = √(k/m) and ζ = c/(2√(km)) over a sweep of k, in the columns
/// the issue names; H(iω) = 1/(k − mω² + icω).
#[test]
fn a_damped_oscillator_sweep_has_the_closed_form_modes_and_response() {
    let args = arguments("SpringMassDamper", &["m=2", "c=4"], &["k=10:90:5"], "oscillator");
    let study = run::<SpringMassDamper>(&args).unwrap();
    let (header, rows) = csv(&args.out.join("modes.csv"));
    assert_eq!(header, ["k", "mode", "eigenvalue_re", "eigenvalue_im", "natural_frequency", "damping_ratio"]);
    assert_eq!(rows.len(), 5, "one mode per point");
    for row in &rows {
        let number = |index: usize| row[index].parse::<f64>().unwrap();
        let (k, m, c) = (number(0), 2.0, 4.0);
        assert!((number(4) - (k / m).sqrt()).abs() < 1e-12, "{row:?}");
        assert!((number(5) - c / (2.0 * (k * m).sqrt())).abs() < 1e-12, "{row:?}");
        assert!((number(2) + c / (2.0 * m)).abs() < 1e-12, "σ = −c/2m: {row:?}");
    }
    for file in [
        "modes.json",
        "mode_shapes.csv",
        "frequency.png",
        "frequency.svg",
        "damping.png",
        "root_locus.svg",
        "frequency_response.csv",
        "frequency_response.png",
    ] {
        assert!(args.out.join(file).is_file(), "{file} written");
        assert!(study.files.iter().any(|written| written == file), "{file} listed");
    }
    // The frequency response at the first point, k = 10.
    let (header, rows) = csv(&args.out.join("frequency_response.csv"));
    assert_eq!(header, ["angular_frequency", "input", "output", "magnitude", "magnitude_db", "phase_deg"]);
    assert!(rows.len() > 100);
    for row in rows.iter().step_by(37) {
        let omega: f64 = row[0].parse().unwrap();
        let expected = Complex::new(1.0, 0.0) / Complex::new(10.0 - 2.0 * omega * omega, 4.0 * omega);
        let magnitude: f64 = row[3].parse().unwrap();
        let phase: f64 = row[5].parse().unwrap();
        assert!((magnitude - expected.norm()).abs() < 1e-12 * expected.norm().max(1e-300), "{row:?}");
        assert!((phase - expected.arg().to_degrees()).abs() < 1e-9, "{row:?}: {}", expected.arg().to_degrees());
    }
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(args.out.join("modes.json")).unwrap()).unwrap();
    assert_eq!(json["model"], "SpringMassDamper");
    assert_eq!(json["points"].as_array().unwrap().len(), 5);
    assert_eq!(json["points"][0]["parameters"]["k"], 10.0);
    assert_eq!(json["points"][0]["modes"][0]["shape"]["x"]["amplitude"], 1.0);
    // Each point's matrices: M = m, C = c, K = k and B₀ = 1; A = [[0, 1], [−k/m, −c/m]].
    let matrices: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(args.out.join("matrices.json")).unwrap()).unwrap();
    let point = &matrices["points"][1];
    assert_eq!(point["parameters"]["k"], 30.0);
    assert_eq!((point["M"][0][0].as_f64(), point["C"][0][0].as_f64()), (Some(2.0), Some(4.0)));
    assert_eq!((point["K"][0][0].as_f64(), point["B0"][0][0].as_f64()), (Some(30.0), Some(1.0)));
    assert_eq!(point["A"][1], serde_json::json!([-15.0, -2.0]));
}

/// A constrained model's study writes its second-order form in its independent coordinates:
/// the Cartesian pendulum's, in x at the bottom of its arc, is m ẍ + (m g / l) x = 0.
#[test]
fn a_constrained_study_writes_the_second_order_form_in_the_independent_coordinates() {
    let args = arguments("CartesianPendulum", &["m=1.3", "l=0.8", "g=9.81"], &[], "constrained-matrices");
    let study = run::<CartesianPendulum>(&args).unwrap();
    assert!(study.files.iter().any(|file| file == "matrices.json"));
    let matrices: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(args.out.join("matrices.json")).unwrap()).unwrap();
    assert_eq!(matrices["coordinates"], serde_json::json!(["x"]));
    let point = &matrices["points"][0];
    let entry = |name: &str| point[name][0][0].as_f64().unwrap();
    assert!((entry("M") - 1.3).abs() < 1e-12 && entry("C").abs() < 1e-12, "{point}");
    assert!((entry("K") - 1.3 * 9.81 / 0.8).abs() < 1e-9, "{point}");
}

/// Equal masses and lengths: the normal modes of the double pendulum are θ₂/θ₁ = ±√2 at
/// ω² = (2 ∓ √2) g/l (any mechanics text, e.g. Goldstein §6.4's problem; from det(K − ω²M) = 0
/// with M = ml²[[2, 1], [1, 1]], K = mgl[[2, 0], [0, 1]]).
#[test]
fn the_equal_double_pendulum_has_the_textbook_mode_shapes() {
    let args = arguments("DoublePendulum", &["m1=1.5", "m2=1.5", "l1=0.8", "l2=0.8", "g=9.81"], &[], "double");
    run::<DoublePendulum>(&args).unwrap();
    let (header, rows) = csv(&args.out.join("mode_shapes.csv"));
    assert_eq!(header, ["mode", "coordinate", "amplitude", "phase_deg"]);
    let system = DoublePendulum { m1: 1.5, m2: 1.5, l1: 0.8, l2: 0.8, g: 9.81 }.linear_system().unwrap();
    let modes = system.modes().unwrap();
    let root2 = 2f64.sqrt();
    for (mode, (ratio, frequency_squared)) in modes.iter().zip([(root2, 2.0 - root2), (-root2, 2.0 + root2)]) {
        assert!((mode.mode.natural_frequency.powi(2) - frequency_squared * 9.81 / 0.8).abs() < 1e-9, "{mode:?}");
        // The larger amplitude, θ₂, is 1; θ₁ is 1/ratio.
        assert_eq!(mode.shape[1], Complex::new(1.0, 0.0));
        assert!((mode.shape[0] - Complex::new(1.0 / ratio, 0.0)).norm() < 1e-9, "{mode:?}");
    }
    let theta1 =
        rows.iter().filter(|row| row[1] == "theta1").map(|row| row[2].parse::<f64>().unwrap()).collect::<Vec<_>>();
    assert!(theta1.iter().all(|amplitude| (amplitude - 1.0 / root2).abs() < 1e-9), "{theta1:?}");
}

/// The DeBra–Delp chart (Hughes, Spacecraft Attitude Dynamics, §9.3): with pitch inertia B and
/// k₁ = (B − C)/A, k₃ = (B − A)/C, the linearised attitude is (marginally) stable iff pitch is,
/// A > C (ω² = 3n²(A − C)/B > 0), and the roll–yaw quartic
/// s⁴ + (1 + 3k₁ + k₁k₃)s² + 4k₁k₃ has imaginary roots: k₁k₃ > 0, 1 + 3k₁ + k₁k₃ > 0 and
/// (1 + 3k₁ + k₁k₃)² > 16k₁k₃.
fn debra_delp_stable(a: f64, c: f64) -> bool {
    let b = 1.0;
    let (k1, k3) = ((b - c) / a, (b - a) / c);
    let middle = 1.0 + 3.0 * k1 + k1 * k3;
    a > c && k1 * k3 > 0.0 && middle > 0.0 && middle * middle > 16.0 * k1 * k3
}

#[test]
fn the_gravity_gradient_chart_is_the_debra_delp_diagram() {
    let args = arguments(
        "GravityGradientAttitude",
        &["pitch_inertia=1", "n=1"],
        &["roll_inertia=0.05:1.95:39", "yaw_inertia=0.05:1.95:39"],
        "debra",
    );
    let study = run::<GravityGradientAttitude>(&args).unwrap();
    let mut checked = 0;
    for point in &study.points {
        let (a, c) = (point.values[0], point.values[1]);
        // Points on a boundary (A = C, A = B, C = B, a quartic discriminant zero) are left out:
        // there the verdict is rounding's.
        let near = |x: f64, y: f64| (x - y).abs() < 1e-9;
        if near(a, c) || near(a, 1.0) || near(c, 1.0) {
            continue;
        }
        let analysed = point.outcome.as_ref().unwrap();
        assert_eq!(analysed.stable, debra_delp_stable(a, c), "A = {a}, C = {c}: {:?}", analysed.eigenvalues);
        checked += 1;
    }
    assert!(checked > 1000, "{checked}");
    // Each bisected boundary point separates the closed form's verdicts to its tolerance.
    assert!(study.boundary.len() > 50, "{}", study.boundary.len());
    for point in &study.boundary {
        // A grid line on a degenerate set (C = B: k₁ = 0) has no verdict to separate.
        let fixed = if point.along == 0 { point.second } else { point.first };
        if (fixed - 1.0).abs() < 1e-9 {
            continue;
        }
        let step = 2e-5;
        let (below, above) = if point.along == 0 {
            (debra_delp_stable(point.first - step, point.second), debra_delp_stable(point.first + step, point.second))
        } else {
            (debra_delp_stable(point.first, point.second - step), debra_delp_stable(point.first, point.second + step))
        };
        assert_ne!(below, above, "{point:?}");
        assert_eq!(below, point.stable_below, "{point:?}");
    }
    let (header, _) = csv(&args.out.join("boundary.csv"));
    assert_eq!(header, ["roll_inertia", "yaw_inertia", "bisected", "stable_below"]);
    assert!(args.out.join("stability.png").is_file() && args.out.join("stability.svg").is_file());
}

/// A model with a solved operating point writes its unknowns against the swept parameter, as the
/// model's own `unknowns` gives them.
#[test]
fn a_sweep_writes_the_solved_unknowns() {
    let nominal = [
        "omega=0.0009599310885968812",
        "s=0.5585053606381855",
        "m1=770",
        "m2=430",
        "rho1=15",
        "rho2=9",
        "i1=173250",
        "i2=34830",
        "l0=230",
        "c1=5000",
        "c2=5000",
        "k1=12000",
        "k2=12000",
        "k3=57",
    ];
    let args = arguments("StationCableCounterweight", &nominal, &["k=500:2000:4"], "station");
    run::<StationCableCounterweight>(&args).unwrap();
    let (header, rows) = csv(&args.out.join("unknowns.csv"));
    assert_eq!(header, ["k", "l_eq"]);
    assert_eq!(rows.len(), 4);
    let mut model = StationCableCounterweight::from_parameter_values(&[0.0; 15]).unwrap();
    for assignment in nominal {
        let (name, value) = lagrange_study::parse_assignment(assignment).unwrap();
        model.set_parameter(&name, value).unwrap();
    }
    for row in rows {
        model.set_parameter("k", row[0].parse().unwrap()).unwrap();
        assert_eq!(row[1].parse::<f64>().unwrap(), model.kind().analysis().unwrap().unknowns[0].value);
    }
    assert!(args.out.join("unknowns.png").is_file());
}

/// Unknown names are errors that list the known ones and suggest the nearest; a missing
/// parameter is named; a model without a linearisation says why.
#[test]
fn bad_study_arguments_are_readable_errors() {
    let typo = run::<SpringMassDamper>(&arguments("SpringMassDamper", &["m=1", "k=1", "cc=1"], &[], "typo"))
        .err()
        .unwrap()
        .to_string();
    assert!(
        typo.contains("`SpringMassDamper` has no parameter `cc` (did you mean `c`?); its parameters are: m, k, c"),
        "{typo}"
    );
    let missing =
        run::<SpringMassDamper>(&arguments("SpringMassDamper", &["m=1"], &[], "missing")).err().unwrap().to_string();
    assert!(missing.contains("missing: k, c"), "{missing}");
    let three =
        run::<SpringMassDamper>(&arguments("SpringMassDamper", &["m=1"], &["k=1:2:2", "c=1:2:2", "m=1:2:2"], "three"))
            .err()
            .unwrap()
            .to_string();
    assert!(three.contains("at most two"), "{three}");
    let singular =
        run::<SpringMassDamper>(&arguments("SpringMassDamper", &["m=0", "k=1", "c=1"], &[], "singular")).err().unwrap();
    assert!(format!("{singular:#}").contains("singular"), "{singular:#}");
    let constrained = run::<lagrange_models::FourBar>(&arguments("FourBar", &[], &[], "fourbar"));
    let message = format!("{:#}", constrained.err().unwrap());
    assert!(message.contains("missing") || message.contains("constraints"), "{message}");
}

/// A constrained model is studied in its independent coordinates and speeds at the declared
/// operating point: the upright rolling disc's one-parameter sweep over the spin finds its
/// stability boundary at the classical critical spin of a thin disc, √(g/(3r)) (e.g. Neĭmark &
/// Fufaev, Dynamics of Nonholonomic Systems, ch. II), to the bisection's tolerance.
#[test]
fn the_rolling_disc_sweep_finds_the_critical_spin() {
    let args = arguments("RollingDisc", &["m=2", "r=0.5", "g=9.81"], &["spin=0.5:6:23"], "disc");
    let study = run::<lagrange_models::RollingDisc>(&args).unwrap();
    let critical = (9.81f64 / (3.0 * 0.5)).sqrt();
    assert_eq!(study.boundary.len(), 1, "{:?}", study.boundary);
    let boundary = &study.boundary[0];
    assert!((boundary.first - critical).abs() < 1e-5 * critical, "{} against {critical}", boundary.first);
    assert!(!boundary.stable_below, "unstable below the critical spin");
    for point in &study.points {
        let analysed = point.outcome.as_ref().unwrap();
        assert_eq!(analysed.stable, point.values[0] > critical, "spin {}", point.values[0]);
        assert!(analysed.coordinates.iter().all(|name| ["x", "y", "psi", "theta", "phi"].contains(name)));
    }
    let (header, rows) = csv(&args.out.join("boundary.csv"));
    assert_eq!(header, ["spin", "stable_below"]);
    assert_eq!(rows.len(), 1);
}

/// A model with periodic coefficients is studied through its Floquet multipliers: a sweep of
/// the Mathieu equation y'' + (a − 2q cos 2t) y = 0 over a at q = 1 finds the characteristic
/// values where stability changes, Abramowitz & Stegun Table 20.1 (q = 1): a₀ = −0.455138670,
/// b₁ = −0.110248816, a₁ = 1.859108072, b₂ = 3.917024773, a₂ = 4.371300982.
#[test]
fn a_mathieu_sweep_finds_the_characteristic_values() {
    let args = arguments("Mathieu", &["q=1"], &["a=-1:4.6:57"], "mathieu");
    let study = run::<lagrange_models::Mathieu>(&args).unwrap();
    let expected =
        [(-0.455138670, false), (-0.110248816, true), (1.859108072, false), (3.917024773, true), (4.371300982, false)];
    let found: Vec<(f64, bool)> = study.boundary.iter().map(|point| (point.first, point.stable_below)).collect();
    assert_eq!(found.len(), expected.len(), "{found:?}");
    for ((at, stable_below), (value, expected_below)) in found.iter().zip(expected) {
        // The bisection's tolerance is a millionth of the range, 5.6e-6.
        assert!((at - value).abs() < 1e-5, "{at} against {value}");
        assert_eq!(*stable_below, expected_below, "at {value}");
    }
    // The modes are the characteristic exponents: at a = −1 (unstable) a real pair ±μ.
    let first = study.points[0].outcome.as_ref().unwrap();
    assert!(!first.stable && first.modes.len() == 2);
    assert!((first.modes[0].mode.eigenvalue.re + first.modes[1].mode.eigenvalue.re).abs() < 1e-8);
}

/// A model with a small parameter gets its steady forced response over the sweep: Etkin's
/// satellite with Table I's parameters at b/a = 5 has |θ0/e| = 4.212 and |α0/e| = 3.3259 at
/// r = 0.4 (the reference's §11 and its nonlinear integration, `shared/reference/etkin-model.md`),
/// and at every swept hinge friction the study's response is the Etkin report's (§11, its
/// own solve of the same matrices).
#[test]
fn a_small_parameter_sweep_has_the_steady_response_of_etkins_section11() {
    use lagrange_reports::etkin::{table_i, Convention, ConventionSystem};
    let nominal = table_i(5.0, 0.4);
    let set: Vec<String> = lagrange_models::EtkinSatellite::parameter_names()
        .iter()
        .zip(nominal.parameter_values())
        .map(|(name, value)| format!("{name}={value}"))
        .collect();
    let set: Vec<&str> = set.iter().map(String::as_str).collect();
    // c = r n0 B_b: r = 0, 0.1, …, 1 with B_b = 0.6; r = 0.4 is the fifth point.
    let args = arguments("EtkinSatellite", &set, &["c=0:0.6:11"], "etkin-response");
    let study = run::<lagrange_models::EtkinSatellite>(&args).unwrap();
    let (header, rows) = csv(&args.out.join("small_parameter_response.csv"));
    let plotted = args.out.join("small_parameter_response.png").is_file();
    std::fs::remove_dir_all(&args.out).unwrap();
    assert!(plotted);
    assert_eq!(header, ["c", "coordinate", "amplitude_re", "amplitude_im", "magnitude", "phase_deg"]);
    assert_eq!(rows.len(), 11 * 3);
    let magnitude = |row: &[String]| row[4].parse::<f64>().unwrap();
    let at_anchor: Vec<&Vec<String>> = rows.iter().filter(|row| row[0] == "0.24").collect();
    assert_eq!(at_anchor.len(), 3, "{rows:?}");
    assert_eq!(at_anchor[0][1], "theta");
    assert!((magnitude(at_anchor[0]) - 4.212).abs() < 5e-4, "{at_anchor:?}");
    assert!((magnitude(at_anchor[1]) - 3.3259).abs() < 5e-4, "{at_anchor:?}");
    for (point, rows) in study.points.iter().zip(rows.chunks(3)) {
        let mut model = nominal;
        model.c = point.values[0];
        let report = ConventionSystem::new(&model, Convention::Consistent).unwrap().response().unwrap().unwrap();
        // Etkin's amplitudes are q0 = i q̂ of q = Re(q̂ e^{iν}): the same magnitudes.
        for (row, etkin) in rows.iter().zip([report.theta, report.alpha, report.beta]) {
            assert!((magnitude(row) - etkin.norm()).abs() < 1e-10 * etkin.norm(), "{row:?}");
        }
        let response = point.outcome.as_ref().unwrap().small_parameter_response.clone();
        let response = response.unwrap();
        assert_eq!(response.coordinates, ["theta", "alpha", "beta"]);
        let amplitudes = response.amplitudes.unwrap();
        let etkin_theta = Complex::new(0.0, 1.0) * amplitudes[0];
        assert!((etkin_theta - report.theta).norm() < 1e-10 * report.theta.norm());
    }
}
