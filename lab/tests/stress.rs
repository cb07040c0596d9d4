//! The numerical-stability matrix on lavapipe with validation on: every row must pass (rows
//! with no limit only report a documented precision loss, and must still be finite, in
//! [0, 1] and exactly 1 on background).

#[path = "../../tests/common/mod.rs"]
mod common;

use common::*;
use vkao_lab::stress::run_matrix;

#[test]
fn every_case_of_the_stress_matrix_passes() {
    let ctx = context();
    let rows = run_matrix(&ctx).expect("the matrix runs");
    assert_no_validation_messages(&ctx);
    let failed: Vec<String> = rows
        .iter()
        .filter(|r| !r.pass)
        .map(|r| {
            format!(
                "{} / {}: worst {:e} (limit {:?}), range [{}, {}], {} non-finite",
                r.case, r.method, r.worst, r.limit, r.min, r.max, r.non_finite
            )
        })
        .collect();
    assert!(
        failed.is_empty(),
        "{} of {} rows failed:\n{}",
        failed.len(),
        rows.len(),
        failed.join("\n")
    );
    // Every case of the issue is in the matrix.
    for case in [
        "scale 1e-4",
        "scale 1e4",
        "translated 1e5",
        "reversed near 1e-5 far inf",
        "grazing 0.5 deg",
        "stiff: pebble",
        "radius under a pixel",
        "radius 1e6",
        "zero-area",
        "coincident",
        "single triangle",
        "a million tiny triangles",
        "camera inside",
        "size 1x1",
        "size 7x3",
        "fewest samples",
        "most samples",
        "non-finite depth input",
        // The limits of vkao::view::precision::check, measured on both sides: what it lets
        // through silently holds the matrix's 2e-3; what it refuses is broken.
        "precision: standard near 1e-3 [ok]",
        "precision: standard near 1e-4 [warns]",
        "precision: standard near 1e-7 [refused]",
        "precision: reversed fov 0.005 deg [ok]",
        "precision: standard fov 0.1 deg [warns]",
        "precision: standard fov 0.005 deg [refused]",
        "precision: scale 1e-9 [ok]",
        "precision: scale 1e-10 [refused]",
        "precision: scale 1e9 [ok]",
        "precision: scale 1e11 [refused]",
        // R beyond 1e18 is refused by the library's settings (before any image), in its
        // own tests.
        "precision: radius 1e18 [ok]",
    ] {
        assert!(
            rows.iter().any(|r| r.case.starts_with(case)),
            "no row for {case}"
        );
    }
    // Every method is in every case.
    for method in vkao::Method::ALL.map(vkao::Method::name) {
        assert!(
            rows.iter().filter(|r| r.method == method).count() > 30,
            "{method}"
        );
    }
}
