//! Element physics shared by every analysis: one force law per element kind, written
//! once and called by every model world (lumped trains, torsional simulations, the
//! contact path's spring cross-check).

pub mod gear_mesh;
pub mod impact;
