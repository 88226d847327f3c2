//! Solid finite elements: [`element`] (tet4, tet10, hex8, hex20), [`quadrature`],
//! [`material`], sparse [`assembly`] (pattern once, values on update) and
//! [`modal`] analysis of a mesh (free or with bearing seats), and the RBE2/RBE3
//! [`coupling`] of mesh nodes to master nodes (constraint rows on the mesh's DOFs).

pub mod assembly;
pub mod coupling;
pub mod element;
pub mod material;
pub mod modal;
pub mod quadrature;
