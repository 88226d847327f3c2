//! gearflex: dynamics of gear transmissions.
#![warn(missing_docs)]
pub mod analysis;
pub mod api;
pub mod calibrate;
pub mod contact;
pub mod error;
pub mod fe;
pub mod housing;
pub mod identify;
pub mod integrate;
pub mod io;
pub mod job;
pub mod linalg;
pub mod mesh;
pub mod model;
pub mod parts;
pub mod reduction;
pub mod signal;
pub mod study;
pub mod sweep;
pub mod system;
pub mod tooth;
pub mod torsional;
pub mod train;
