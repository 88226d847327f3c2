//! Time integration: Newmark-family schemes and the gear-system run-up.
pub mod newmark;
pub mod runup;
pub mod sparse_runup;
