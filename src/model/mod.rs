//! The model schema: what a model file says, as typed sections, before anything is
//! assembled. Sections that every analysis shares live here, so that no analysis has
//! to import another to read a file (today: the `[identify]` section, read by the
//! torsional model files and used by the closed loop).

pub mod identify;
pub mod kind;
pub mod path;

/// Names of the six DOFs of a structural node, in their order: translations `ux`,
/// `uy`, `uz` [m] and rotations `rx`, `ry`, `rz` [rad] (the names model files use in
/// `fixed`, `dof` and parameter paths).
pub const DOF_NAMES: [&str; 6] = ["ux", "uy", "uz", "rx", "ry", "rz"];
