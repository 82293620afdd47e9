//! Macro ui tests: every error the model language can see is a compile error on the offending
//! token. The cases live in the workspace's `tests/ui/<error-kind>/`; this test sits in `derive`
//! so that trybuild's projects depend on the runtime only and never build the CAS.

#[test]
fn ui() {
    let cases = trybuild::TestCases::new();
    cases.compile_fail("../tests/ui/*/*.rs");
}
