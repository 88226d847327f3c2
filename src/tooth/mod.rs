//! Gear tooth geometry and mesh stiffness tables.
pub mod geometry;
pub mod iso6336;
pub mod tvms;
