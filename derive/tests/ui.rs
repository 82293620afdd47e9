//! Macro ui tests: every error the model language can see is a compile error on the offending
//! token. The cases live in the workspace's `tests/ui/<error-kind>/`; this test sits in `derive`
//! so that trybuild's project depends on the macro alone: it builds neither the CAS nor the
//! numeric runtime.

#[test]
fn ui() {
    let cases = trybuild::TestCases::new();
    cases.compile_fail("../tests/ui/*/*.rs");
}
