//! System assembly: Timoshenko shafts, rigid discs, RBE and rigid-joint transforms,
//! mesh springs along the line of action, supports and loads.
pub mod bearing;
pub mod body_compliance;
pub mod builder;
pub mod checks;
pub mod fe_body;
pub mod full_body;
pub mod mesh_spring;
pub mod model;
pub mod rbe;
pub mod shaft;
pub mod sparse;
pub mod structure;
pub mod timoshenko;
pub mod tvms_source;
