//! Analyses of an assembled gear system, above the system and the time integrators:
//! the modal Sherman-Morrison-Woodbury run-up ([`runup`]), its refactorise-every-step
//! reference ([`runup_reference`]) and the factor-once sparse
//! run-up of a full, unreduced model ([`sparse_runup`]).

mod flanks;
pub mod runup;
pub mod runup_reference;
pub mod sparse_runup;
