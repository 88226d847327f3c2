//! Time integration: Newmark-family schemes, the gear-system run-up, and adaptive
//! Dormand-Prince with events for lumped systems.
pub mod dopri;
pub mod events;
pub mod implicit;
pub mod newmark;
pub mod runup;
pub mod sparse_runup;
