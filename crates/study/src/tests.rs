//! Unit tests of the studies against closed forms (the end-to-end studies of the workspace's
//! models are in `tests/it/study.rs`).

use crate::{run, StudyArgs};

/// A scratch directory for one test's files, removed by the test.
fn scratch(name: &str) -> std::path::PathBuf {
    std::env::temp_dir().join(format!("lagrange-study-{name}-{}", std::process::id()))
}

/// A two-parameter chart of a model with periodic coefficients is a Floquet chart: the Mathieu
/// equation `y'' + (a − 2q cos 2t) y = 0` at `q = 0` is `y'' + a y = 0`, whose multipliers over
/// the period π are `exp(±π√−a)` for `a < 0` (largest `e^π` at `a = −1`) and of modulus 1 for
/// `a > 0`, so the boundary bisected between `a = −1` and `a = 0.5` is `a = 0`.
#[test]
fn a_periodic_chart_has_the_floquet_multipliers_and_boundary_of_the_closed_form() {
    let out = scratch("mathieu-chart");
    let arguments = StudyArgs {
        model: "Mathieu".into(),
        set: Vec::new(),
        parameters: None,
        vary: vec!["a=-1:0.5:2".into(), "q=0:0:1".into()],
        frequencies: None,
        out: out.clone(),
    };
    let study = run::<lagrange_models::Mathieu>(&arguments).unwrap();
    std::fs::remove_dir_all(&out).unwrap();
    let outcome = |index: usize| study.points[index].outcome.as_ref().unwrap();
    let (unstable, stable) = (outcome(0), outcome(1));
    let expected = std::f64::consts::PI.exp();
    let largest = unstable.largest_multiplier.unwrap();
    assert!(!unstable.stable && (largest - expected).abs() < 1e-6 * expected);
    assert!(stable.stable && (stable.largest_multiplier.unwrap() - 1.0).abs() < 1e-8);
    assert_eq!(study.boundary.len(), 1, "{:?}", study.boundary);
    assert!(study.boundary[0].first.abs() < 2e-6, "{:?}", study.boundary);
    assert!(!study.boundary[0].stable_below);
}

/// A figure of panels is written as SVG and PNG, labelled, and a curve crossing the top of its
/// panel's range is clipped there: `y = x` on `0 … 2` under a range topped at 1 ends at (1, 1).
#[test]
fn panels_are_written_labelled_and_clipped_at_the_top() {
    use crate::{colour, write_panels, Curve, Panel, Stroke};
    let out = scratch("panels");
    std::fs::create_dir_all(&out).unwrap();
    let line = Curve::new("y = x", [(0.0, Some(0.0)), (2.0, Some(2.0))], colour(0));
    let marks = Curve::new("marks", [(0.5, Some(0.0))], colour(1)).stroked(Stroke::Crosses);
    let limits = Curve::verticals("", &[0.25], (0.0, 1.0));
    let mut panel = Panel::new("a panel", "x axis", "y axis", vec![line, marks, limits]);
    panel.y_range = Some((0.0, 1.0));
    let second = Panel::new("another", "x", "y", Vec::new());
    write_panels(
        &out.join("figure.svg"),
        "the figure",
        2,
        (300, 200),
        &[panel, second],
    )
    .unwrap();
    let svg = std::fs::read_to_string(out.join("figure.svg")).unwrap();
    assert!(out.join("figure.png").is_file());
    std::fs::remove_dir_all(&out).unwrap();
    for text in [
        "the figure",
        "a panel",
        "x axis",
        "y axis",
        "y = x",
        "marks",
        "another",
    ] {
        assert!(svg.contains(text), "{text}");
    }
    let clipped = crate::clipped_segments(&[(0.0, Some(0.0), 0), (2.0, Some(2.0), 0)], 1.0);
    assert_eq!(clipped, [vec![(0.0, 0.0), (1.0, 1.0)]]);
}
