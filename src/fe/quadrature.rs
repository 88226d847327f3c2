//! Quadrature rules on the reference hexahedron and tetrahedron (defined with the
//! element geometry in [`crate::mesh::quadrature`], re-exported here).

pub use crate::mesh::quadrature::*;
