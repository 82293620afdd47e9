//! Empty: the tests are in `it/`, one test binary for the whole workspace.
