//! The public one-liners users write their own certified tests with.

#[test]
fn assert_certified_accepts_a_certified_world() {
    vcz::assert_certified!(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/worlds/paper_rigid.toml"
    ));
}

/// The negative twin: a world whose VCZ run loses confinement must make the assertion fail.
#[test]
#[should_panic(expected = "is not certified")]
fn assert_certified_rejects_a_world_that_is_not() {
    vcz::assert_certified!(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/fixtures/judge/heavy_straight.toml"
    ));
}

#[test]
fn check_certified_lists_the_reasons() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/fixtures/judge/heavy_straight.toml"
    );
    let summary = vcz::certify_world(path).expect("runs");
    let why = vcz::check_certified(&summary).expect_err("not certified");
    assert!(why.contains("confinement lost"), "{why}");
}
