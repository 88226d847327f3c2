//! gearflex: dynamics of gear transmissions.
#![warn(missing_docs)]
pub mod error;
pub mod integrate;
pub mod job;
pub mod linalg;
pub mod signal;
pub mod system;
pub mod tooth;
