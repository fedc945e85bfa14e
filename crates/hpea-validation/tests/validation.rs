//! Every case under validation/ must be within its tolerance: the same run as `hpea validate`.

#[test]
fn every_gated_validation_case_passes() {
    let outcomes = hpea_validation::run_all().expect("validation/cases.toml parses");
    let failed: Vec<_> = outcomes
        .iter()
        .filter(|o| o.status == hpea_validation::Status::Fail)
        .map(|o| {
            format!(
                "{}: value {:?} reference {:?} tol {} ({})",
                o.id, o.value, o.reference, o.tolerance, o.detail
            )
        })
        .collect();
    assert!(failed.is_empty(), "failed cases:\n{}", failed.join("\n"));
    // The reported (ungated) rows are computed too, not skipped.
    assert!(outcomes
        .iter()
        .filter(|o| o.status == hpea_validation::Status::Info)
        .all(|o| o.value.is_some_and(f64::is_finite)));
}
