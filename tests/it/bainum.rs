//! Bainum, Harkness and Stuiver's rotating station–cable–counterweight, derived from its
//! energies (`models/src/station.rs`) and checked against the paper's Appendix and against
//! `shared/reference/bainum-coefficients.md`, which re-derives the paper and lists its errors.
//!
//! The paper's printed a2 = Ī1 and a3 = Ī2 are wrong (reference §3, §6 B2): the derivation gives
//! a2 = Ī1 + ρ̄1 L̄ = a10 and a3 = Ī2 + ρ̄2 L̄ = a16. We trust the derivation over the printed
//! line because it can be checked: the mass matrix is symmetric only with the derived values,
//! and the full 4-DOF and reduced systems then have the same non-zero roots.

use lagrange_codegen::{analyze, derive_equations, linearize, symbolically_equal, LinearAnalysis};
use lagrange_models::StationCableCounterweight;
use lagrange_runtime::linear::state_space;
use lagrange_runtime::modal::eigenvalues;
use lagrange_runtime::nalgebra::{Complex, SMatrix};
use lagrange_runtime::polynomial::{characteristic_polynomial_of, routh_hurwitz};
use lagrange_runtime::traits::Linearized;
use lagrange_syntax::{models_in_source, Expr, Model, Symbol};

fn station_model() -> Model {
    let found = models_in_source(include_str!("../../models/src/station.rs")).unwrap();
    found.into_iter().next().unwrap().models.unwrap().remove(0)
}

fn analysed(model: &Model) -> LinearAnalysis {
    let equations = derive_equations(model).unwrap();
    let linear = linearize(model, &equations).unwrap();
    analyze(model, &equations, &linear).unwrap()
}

fn group(model: &Model, name: &str) -> Expr {
    let index = model.analysis.groups.iter().position(|group| group.name == name).unwrap();
    Expr::Symbol(Symbol::Group(index))
}

/// The expression with the derived group L̄ = 1 + ρ̄1 + ρ̄2 written out, so that it compares
/// with the paper's forms that spell the bracket out.
fn in_base_groups(model: &Model, expr: &Expr) -> Expr {
    expr.map_symbols(&mut |symbol| match symbol {
        Symbol::Group(index)
            if model.analysis.groups[index].value.symbols().iter().any(|inner| matches!(inner, Symbol::Group(_))) =>
        {
            in_base_groups(model, &model.analysis.groups[index].value)
        }
        other => Expr::Symbol(other),
    })
}

/// Equality as rational functions of the base groups.
fn equal(model: &Model, left: &Expr, right: &Expr) -> bool {
    symbolically_equal(&in_base_groups(model, left), &in_base_groups(model, right)).unwrap()
}

fn coefficient_index(model: &Model, name: &str) -> usize {
    model.analysis.coefficients.iter().position(|coefficient| coefficient.name == name).unwrap()
}

/// The paper's Appendix a1–a18 as printed, in the model's groups, with "ω/8" read as ω/s
/// (reference §6 A3: every other a_i uses ω/s), so Γ = ω/s + 1 throughout. a5 = k̄3 is the
/// cable damping group the Appendix omits (reference §2).
fn printed_coefficients(model: &Model) -> Vec<(&'static str, Expr)> {
    let g = |name| group(model, name);
    let one = Expr::one();
    let two = Expr::integer(2);
    let bracket = one.clone() + g("rho1_bar") + g("rho2_bar");
    let gamma_squared = g("gamma").pow(two.clone());
    vec![
        ("a1", g("i1_bar") + g("i2_bar") + bracket.clone().pow(two.clone())),
        ("a2", g("i1_bar")),
        ("a3", g("i2_bar")),
        ("a4", two.clone() * g("gamma") * bracket.clone()),
        ("a5", g("k3_bar")),
        ("a6", -gamma_squared.clone()),
        ("a7", g("i1_bar") + g("rho1_bar").pow(two.clone())),
        ("a8", g("k1_bar")),
        ("a9", g("rho1_bar") * gamma_squared.clone() * (one.clone() + g("rho2_bar")) + g("c1_bar")),
        ("a10", g("i1_bar") + g("rho1_bar") * bracket.clone()),
        ("a11", two.clone() * g("gamma") * g("rho1_bar")),
        ("a12", g("rho1_bar") * g("rho2_bar")),
        ("a13", g("i2_bar") + g("rho2_bar").pow(two.clone())),
        ("a14", g("k2_bar")),
        ("a15", g("rho2_bar") * gamma_squared * (one + g("rho1_bar")) + g("c2_bar")),
        ("a16", g("i2_bar") + g("rho2_bar") * bracket),
        ("a17", two * g("gamma") * g("rho2_bar")),
        ("a18", g("k_bar")),
    ]
}

#[test]
fn derived_coefficients_match_the_appendix_except_a2_and_a3() {
    let model = station_model();
    let analysis = analysed(&model);
    let mut table = String::from("a    derived | printed (paper's Appendix) | equal\n");
    let mut differing = Vec::new();
    for (name, printed) in printed_coefficients(&model) {
        let derived = &analysis.coefficients[coefficient_index(&model, name)];
        let equal = equal(&model, derived, &printed);
        if !equal {
            differing.push(name);
        }
        table.push_str(&format!(
            "{name:4} {} | {} | {}\n",
            model.display(derived),
            model.display(&printed),
            if equal { "yes" } else { "NO" }
        ));
    }
    insta::assert_snapshot!("station_cable_counterweight__coefficients", table);
    assert_eq!(differing, ["a2", "a3"], "reference §3: 16 of 18 equal, a2 and a3 differ");
    // The reference's corrected values: a2 = a10 and a3 = a16.
    let value = |name| analysis.coefficients[coefficient_index(&model, name)].clone();
    assert!(equal(&model, &value("a2"), &value("a10")));
    assert!(equal(&model, &value("a3"), &value("a16")));
}

#[test]
fn the_mass_matrix_is_symmetric_only_with_the_derived_a2_a3() {
    let model = station_model();
    let analysis = analysed(&model);
    let (theta, phi1, phi2) = (1, 2, 3);
    let mass = &analysis.system.mass;
    for i in 0..4 {
        for j in 0..4 {
            assert!(equal(&model, &mass[i][j], &mass[j][i]), "M[{i}][{j}]");
        }
    }
    // The printed a2 = Ī1 as the β-row φ1'' entry against the φ1-row β'' entry a10 (paper's (24)).
    let printed = printed_coefficients(&model);
    let printed_a2 = &printed[1].1;
    let printed_a3 = &printed[2].1;
    assert!(!equal(&model, printed_a2, &mass[phi1][theta]));
    assert!(!equal(&model, printed_a3, &mass[phi2][theta]));
    // Reference §3: det M̄ = Ī1 Ī2.
    let product = group(&model, "i1_bar") * group(&model, "i2_bar");
    let leading = analysis.characteristic_polynomial.last().unwrap();
    assert!(equal(&model, leading, &product), "λ⁶ coefficient {}", model.display(leading));
}

#[test]
fn first_integral_is_the_papers_eq_26() {
    let model = station_model();
    let analysis = analysed(&model);
    let [integral] = &analysis.first_integrals[..] else { panic!("one first integral") };
    assert_eq!(model.coordinates[integral.coordinate].name, "theta");
    // Eq. (26): the steady p_θ/(μ l_eq² s) = Γ(Ī1 + Ī2 + L̄²) = Γ a1.
    let a1 = analysis.coefficients[coefficient_index(&model, "a1")].clone();
    assert!(
        equal(&model, &integral.steady, &(group(&model, "gamma") * a1.clone())),
        "{}",
        model.display(&integral.steady)
    );
    // Reference §3: δp_θ/(μ l_eq² s) = a1 β' + a10 φ1' + a16 φ2' + a4 l̄.
    let a = |name: &str| analysis.coefficients[coefficient_index(&model, name)].clone();
    let (l, theta, phi1, phi2) = (0, 1, 2, 3);
    assert!(equal(&model, &integral.rates[theta], &a1));
    assert!(equal(&model, &integral.rates[phi1], &a("a10")));
    assert!(equal(&model, &integral.rates[phi2], &a("a16")));
    assert!(integral.rates[l].is_zero());
    assert!(equal(&model, &integral.coordinates[l], &a("a4")));
}

#[test]
fn constant_term_is_the_papers_product() {
    let model = station_model();
    let analysis = analysed(&model);
    // The paper's constant term (a9 a15 − a6² a12²)(a4² + a1 a6 + a1 a18), in derived a_i.
    let a = |name: &str| analysis.coefficients[coefficient_index(&model, name)].clone();
    let two = || Expr::integer(2);
    let papers = (a("a9") * a("a15") - a("a6").pow(two()) * a("a12").pow(two()))
        * (a("a4").pow(two()) + a("a1") * a("a6") + a("a1") * a("a18"));
    assert!(equal(&model, &analysis.characteristic_polynomial[0], &papers));
    // Reference §4: with c1 = c2 = 0 the first factor is Γ⁴ ρ̄1 ρ̄2 L̄.
    let no_restoring = |expr: &Expr| {
        let c1 = model.analysis.groups.iter().position(|group| group.name == "c1_bar").unwrap();
        let c2 = model.analysis.groups.iter().position(|group| group.name == "c2_bar").unwrap();
        expr.map_symbols(&mut |symbol| match symbol {
            Symbol::Group(index) if index == c1 || index == c2 => Expr::zero(),
            other => Expr::Symbol(other),
        })
    };
    let first_factor = no_restoring(&(a("a9") * a("a15") - a("a6").pow(two()) * a("a12").pow(two())));
    let expected = group(&model, "gamma").pow(Expr::integer(4))
        * group(&model, "rho1_bar")
        * group(&model, "rho2_bar")
        * group(&model, "l_bar");
    assert!(equal(&model, &first_factor, &expected));
}

#[test]
fn analysis_snapshot() {
    let model = station_model();
    insta::assert_snapshot!(
        "station_cable_counterweight__analysis",
        lagrange_codegen::analysis_text(&model, &analysed(&model))
    );
}

const DEGREE: f64 = std::f64::consts::PI / 180.0;

/// The paper's nominal nonsymmetric case ("Numerical Results").
fn nonsymmetric() -> StationCableCounterweight {
    StationCableCounterweight {
        omega: 0.055 * DEGREE,
        s: 32.0 * DEGREE,
        m1: 770.0,
        m2: 430.0,
        rho1: 15.0,
        rho2: 9.0,
        i1: 173_250.0,
        i2: 34_830.0,
        k: 1000.0,
        l0: 230.0,
        c1: 5000.0,
        c2: 5000.0,
        k1: 12_000.0,
        k2: 12_000.0,
        k3: 57.0,
    }
}

/// The paper's symmetric case ("Optimization of the Damping System").
fn symmetric() -> StationCableCounterweight {
    StationCableCounterweight {
        m1: 600.0,
        m2: 600.0,
        rho1: 12.0,
        rho2: 12.0,
        i1: 86_400.0,
        i2: 86_400.0,
        k1: 13_000.0,
        k2: 13_000.0,
        k3: 56.7,
        ..nonsymmetric()
    }
}

fn reduced_roots(station: &StationCableCounterweight) -> Vec<Complex<f64>> {
    let (mass, damping, stiffness) = station.reduced_linear();
    let (a, _) = state_space::<3, 6, 0>(&mass, &damping, &stiffness, &SMatrix::<f64, 3, 0>::zeros()).unwrap();
    eigenvalues(&a).unwrap()
}

/// Each of `expected` has a distinct match in `actual` within `tolerance` (relative to the
/// largest magnitude).
fn assert_same_roots(actual: &[Complex<f64>], expected: &[Complex<f64>], tolerance: f64) {
    assert_eq!(actual.len(), expected.len(), "{actual:?} vs {expected:?}");
    let scale = expected.iter().map(|root| root.norm()).fold(0.0, f64::max);
    let mut unused: Vec<Complex<f64>> = actual.to_vec();
    for root in expected {
        let (position, distance) = unused
            .iter()
            .enumerate()
            .map(|(index, candidate)| (index, (candidate - root).norm()))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .unwrap();
        assert!(distance <= tolerance * scale, "root {root} unmatched in {actual:?}");
        unused.remove(position);
    }
}

#[test]
fn equilibrium_of_the_nominal_cases() {
    // Reference §7 (from the paper's data): μ(ω+s)² = 86.36 lb/ft, l_eq = 254.01 ft, tension
    // 24,010 lb, L = 278.0 ft; symmetric 93.90 lb/ft, 256.32 ft, 26,322 lb.
    for (station, centrifugal, length, tension) in
        [(nonsymmetric(), 86.36, 254.01, 24_010.0), (symmetric(), 93.90, 256.32, 26_322.0)]
    {
        let mu = station.m1 * station.m2 / (station.m1 + station.m2);
        let spring = mu * (station.omega + station.s).powi(2);
        let [l_eq] = station.unknowns();
        assert!((spring - centrifugal).abs() < 0.005, "{spring}");
        assert!((l_eq - length).abs() < 0.005, "{l_eq}");
        assert!((station.k * (l_eq - station.l0) - tension).abs() < 5.0, "{}", station.k * (l_eq - station.l0));
        // Eq. (21): the cable tension balances the centrifugal force of the reduced mass.
        assert!(
            (station.k * (l_eq - station.l0) - spring * (l_eq + station.rho1 + station.rho2)).abs()
                < 1e-9 * station.k * l_eq
        );
        let (q, q_dot, _) = station.operating_point();
        assert_eq!((q[0], q_dot[1]), (l_eq, station.s));
    }
    // Where the paper's printed numbers differ from what its own data give:
    let station = nonsymmetric();
    let mu = station.m1 * station.m2 / (station.m1 + station.m2);
    let spring = mu * (station.omega + station.s).powi(2);
    let [l_eq] = station.unknowns();
    // "k > 86.94 lb/ft": the data give 86.36, 0.67 % lower.
    assert!(((86.94 - spring) / spring - 0.0067).abs() < 0.0005);
    // "a tensile force of 25,000 lb": the data give 24,010 lb; the paper is 4.1 % higher.
    let tension = station.k * (l_eq - station.l0);
    assert!(((25_000.0 - tension) / tension - 0.041).abs() < 0.001);
    // "275 ft is the separation distance": the data give L = l_eq + ρ1 + ρ2 = 278.0 ft, 1.1 % more.
    let separation = l_eq + station.rho1 + station.rho2;
    assert!(((separation - 275.0) / 275.0 - 0.011).abs() < 0.001);
}

#[test]
fn reduced_roots_are_the_full_systems_non_zero_roots() {
    for station in [nonsymmetric(), symmetric()] {
        let full = eigenvalues(&station.state_matrix().unwrap()).unwrap();
        let scale = full.iter().map(|root| root.norm()).fold(0.0, f64::max);
        // In τ = s t units; the full system has two extra zero roots (θ and its rate).
        let (zeros, non_zero): (Vec<Complex<f64>>, Vec<Complex<f64>>) =
            full.iter().map(|root| root / station.s).partition(|root| root.norm() < 1e-6 * scale / station.s);
        // (A double zero root of a defective matrix comes out as ±√ε·scale.)
        assert_eq!(zeros.len(), 2, "{full:?}");
        let reduced = reduced_roots(&station);
        assert_same_roots(&reduced, &non_zero, 1e-7);
        // The characteristic polynomial's roots are the reduced roots: its coefficients over the
        // leading one are those of the monic polynomial of the reduced state matrix.
        let (mass, damping, stiffness) = station.reduced_linear();
        let (a, _) = state_space::<3, 6, 0>(&mass, &damping, &stiffness, &SMatrix::<f64, 3, 0>::zeros()).unwrap();
        // Highest degree first; reversed to ascending like the generated coefficients.
        let monic: Vec<f64> = characteristic_polynomial_of(&a).unwrap().into_iter().rev().collect();
        let polynomial = station.characteristic_polynomial();
        for (power, value) in polynomial.iter().enumerate() {
            let relative = value / polynomial[6];
            assert!(
                (relative - monic[power]).abs() <= 1e-8 * monic[power].abs().max(1.0),
                "λ^{power}: {relative} vs {}",
                monic[power]
            );
        }
        // Both nominal designs are stable (the paper's conclusion), and Routh–Hurwitz agrees.
        assert!(reduced.iter().all(|root| root.re < 0.0));
        assert!(routh_hurwitz(&polynomial.iter().rev().copied().collect::<Vec<_>>()).unwrap().stable);
    }
}

/// The reference's corrected linear equations (§3 table, §2 groups) evaluated by hand: an
/// independent computation of the nondimensional 4-DOF matrices in (l̄, β, φ1, φ2).
fn reference_matrices(station: &StationCableCounterweight) -> [SMatrix<f64, 4, 4>; 3] {
    let mu = station.m1 * station.m2 / (station.m1 + station.m2);
    let spin = station.omega + station.s;
    // Eq. (47) with its bracket restored (reference §6 A10).
    let l_eq =
        (station.k * station.l0 + mu * (station.rho1 + station.rho2) * spin.powi(2)) / (station.k - mu * spin.powi(2));
    let s = station.s;
    let (i1, i2) = (station.i1 / (mu * l_eq * l_eq), station.i2 / (mu * l_eq * l_eq));
    let (r1, r2) = (station.rho1 / l_eq, station.rho2 / l_eq);
    let big_l = 1.0 + r1 + r2;
    let gamma = 1.0 + station.omega / s;
    let k_bar = station.k / (mu * s * s);
    let k3 = station.k3 / (mu * s);
    let (k1, k2) = (station.k1 / (mu * l_eq * l_eq * s), station.k2 / (mu * l_eq * l_eq * s));
    let (c1, c2) = (station.c1 / (mu * l_eq * l_eq * s * s), station.c2 / (mu * l_eq * l_eq * s * s));
    let a1 = i1 + i2 + big_l * big_l;
    let a4 = 2.0 * gamma * big_l;
    let a6 = -gamma * gamma;
    let (a7, a13) = (i1 + r1 * r1, i2 + r2 * r2);
    let a9 = gamma * gamma * r1 * (1.0 + r2) + c1;
    let a15 = gamma * gamma * r2 * (1.0 + r1) + c2;
    let (a10, a16) = (i1 + r1 * big_l, i2 + r2 * big_l);
    let (a11, a17) = (2.0 * gamma * r1, 2.0 * gamma * r2);
    let a12 = r1 * r2;
    #[rustfmt::skip]
    let mass = SMatrix::<f64, 4, 4>::new(
        1.0, 0.0, 0.0, 0.0,
        0.0, a1, a10, a16,
        0.0, a10, a7, a12,
        0.0, a16, a12, a13,
    );
    #[rustfmt::skip]
    let damping = SMatrix::<f64, 4, 4>::new(
        k3, -a4, -a11, -a17,
        a4, 0.0, 0.0, 0.0,
        a11, 0.0, k1, 0.0,
        a17, 0.0, 0.0, k2,
    );
    #[rustfmt::skip]
    let stiffness = SMatrix::<f64, 4, 4>::new(
        a6 + k_bar, 0.0, 0.0, 0.0,
        0.0, 0.0, 0.0, 0.0,
        0.0, 0.0, a9, a6 * a12,
        0.0, 0.0, a6 * a12, a15,
    );
    [mass, damping, stiffness]
}

#[test]
fn generated_matrices_match_the_references_corrected_equations() {
    for station in [nonsymmetric(), symmetric()] {
        let (mass, damping, stiffness) = station.analysed_linear();
        for (generated, reference) in [mass, damping, stiffness].iter().zip(reference_matrices(&station)) {
            let scale = reference.amax();
            assert!((generated - reference).amax() <= 1e-12 * scale, "{generated} vs {reference}");
        }
    }
}

/// Figs. 2 and 3 from the general study of the generated model against the paper's Eq. (47):
/// the lengths the derivation solves agree with the closed form over the whole k and s sweeps,
/// s = −ω (spinning against the orbit) gives l_eq = l₀ exactly as the paper says, and the
/// bisected stiffness of Fig. 3 holds the nominal length by Eq. (47).
#[test]
fn bainum_figures_2_and_3_follow_the_papers_equilibrium() {
    use lagrange_reports::equilibrium::{figures, paper_length};
    use lagrange_reports::Case;
    let out = std::env::temp_dir().join(format!("lagrange-bainum-figures-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    std::fs::create_dir_all(&out).unwrap();
    let figures = figures(&out, 21).unwrap();
    let nominal = Case::Nonsymmetric.nominal();
    for &(k, length) in &figures.length_against_stiffness {
        let expected = paper_length(&lagrange_reports::Station { k, ..nominal });
        assert!((length - expected).abs() < 1e-9 * expected, "k = {k}: {length} against {expected}");
    }
    for &(s, length) in &figures.length_against_spin {
        let expected = paper_length(&lagrange_reports::Station { s, ..nominal });
        assert!((length - expected).abs() < 1e-9 * expected, "s = {s}: {length} against {expected}");
    }
    let (s, length) = figures.length_against_spin[0];
    assert_eq!(s, -nominal.omega);
    assert!((length - nominal.l0).abs() < 1e-9 * nominal.l0, "{length}");
    assert!((figures.nominal_length - paper_length(&nominal)).abs() < 1e-9 * figures.nominal_length);
    for &(s, k) in &figures.stiffness_against_spin {
        let held = paper_length(&lagrange_reports::Station { s, k, ..nominal });
        assert!((held - figures.nominal_length).abs() < 1e-6 * figures.nominal_length, "s = {s}, k = {k}: {held}");
    }
    // k grows with the spin (the paper's remark on Fig. 3).
    assert!(figures.stiffness_against_spin.windows(2).all(|pair| pair[1].1 > pair[0].1));
    for file in [
        "fig2_length_against_stiffness.png",
        "fig2_length_against_spin.svg",
        "fig3_stiffness_against_spin.csv",
        "fig2_stiffness/unknowns.csv",
        "fig2_spin/modes.csv",
    ] {
        assert!(out.join(file).is_file(), "{file}");
    }
}
