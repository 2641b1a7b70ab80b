//! Reference traces and validation figures pinned as snapshots, so a change shows in
//! review. They pin; the checks in `negative_controls.rs` are what prove correctness.

use jounce_testkit::snapshot::{round_sig, snapshot_text};
use jounce_validation::{reference_trace, validate};
use jounce_vehicles::{build, reference_case, Layout};

/// Channels of the paper's figures 3–10 that a reader compares.
const CHANNELS: [&str; 8] = [
    "t",
    "body.z",
    "body.pitch",
    "wheel.front.z",
    "wheel.rear.z",
    "tire.front.load",
    "damper.front.force",
    "damper.rear.rate",
];

#[test]
fn reference_trace_of_the_bicycle() {
    // Every 100 ms, 4 significant digits: the RK4 error at 1 ms is ~1e-8 m on ~1e-2 m
    // signals (6 digits), so round-off and solver changes within that do not show.
    let m = build(&reference_case(), Layout::Bicycle).unwrap();
    insta::assert_snapshot!(snapshot_text(&reference_trace(&m).unwrap(), &CHANNELS, 100, 4));
}

#[test]
fn reference_trace_of_the_full_car() {
    let m = build(&reference_case(), Layout::Full).unwrap();
    // No roll: the symmetric car's roll is round-off (~1e-17 rad, its digits are noise);
    // tests/equivalence.rs bounds it instead.
    let channels = ["t", "body.z", "body.pitch", "wheel.front_left.z", "wheel.rear_right.z", "tire.front_left.load"];
    insta::assert_snapshot!(snapshot_text(&reference_trace(&m).unwrap(), &channels, 100, 4));
}

#[test]
fn validation_figures_of_the_reference_case() {
    // Ids, verdicts, references and tolerances; the measured figure to 4 digits where it
    // is a physical quantity (orders, ratios, growth rates, loads), and not at all where
    // it is a residual at round-off level, whose digits are noise.
    let r = validate(&reference_case(), Layout::Bicycle, "reference").unwrap();
    let text: String = r
        .results
        .iter()
        .map(|c| {
            let measured = match c.comparison {
                jounce_validation::Comparison::AtMost => "residual".to_string(),
                _ => round_sig(c.measured, 4),
            };
            format!(
                "{} {} measured={} reference={} tol={}\n",
                c.id,
                if c.passed { "pass" } else { "FAIL" },
                measured,
                round_sig(c.reference, 4),
                round_sig(c.tolerance, 2)
            )
        })
        .collect();
    insta::assert_snapshot!(text);
}

#[test]
fn rounding_is_stable() {
    assert_eq!(round_sig(0.012345678, 4), "1.235e-2");
    assert_eq!(round_sig(-0.0, 3), "0");
    assert_eq!(round_sig(1e-20, 2), "1.0e-20");
}

/// The names Python gets for a check's comparison and status are the JSON report's.
#[test]
fn comparison_and_status_names_are_the_json_report_s() {
    use jounce_validation::{Comparison, Status};
    for c in [Comparison::Near, Comparison::AtMost, Comparison::Above] {
        assert_eq!(serde_json::to_value(c).unwrap(), c.name());
    }
    for s in [Status::Pass, Status::Fail, Status::NotApplicable, Status::Error] {
        assert_eq!(serde_json::to_value(s).unwrap(), s.name());
    }
}
