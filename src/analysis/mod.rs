//! Analyses of an assembled gear system, above the system and the time integrators:
//! the modal Sherman-Morrison-Woodbury run-up ([`runup`]), its refactorise-every-step
//! reference ([`runup_reference`]) and the factor-once sparse
//! run-up of a full, unreduced model ([`sparse_runup`]). All three apply the mesh
//! force law of [`crate::parts::gear_mesh`] to each flank: spring, a pair's
//! `damping_n_s_per_m` (fading in over the first 0.1 um of contact), no tension.

mod flanks;
pub mod runup;
pub mod runup_reference;
pub mod sparse_runup;
