//! Reduction of solid bodies to master nodes: couplings ([`coupling`]: RBE2,
//! RBE3), [`guyan`] (static) and [`craig_bampton`] (static + fixed-interface
//! modes, the lowest ones or those of largest effective interface mass;
//! eigenpairs by [`lanczos`]), and [`export`] of reduced matrices
//! (Matrix Market, Nastran DMIG).

pub use crate::fe::coupling;
pub mod craig_bampton;
pub mod export;
pub mod guyan;
pub use crate::linalg::lanczos;

pub use coupling::{CouplingKind, Master};
pub use craig_bampton::craig_bampton;
pub use guyan::{guyan, ReducedBody};

/// Reduction method.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// Static (Guyan) reduction.
    Guyan,
    /// Craig-Bampton with this many fixed-interface modes (the lowest ones).
    CraigBampton(usize),
    /// Craig-Bampton with this many fixed-interface modes chosen by effective
    /// interface mass ([`craig_bampton::craig_bampton_eim`]).
    CraigBamptonEim(usize),
}

impl Method {
    /// Parse `guyan`, `cb:N` or `cb-eim:N`.
    pub fn from_name(s: &str) -> crate::error::Result<Self> {
        if s == "guyan" {
            return Ok(Method::Guyan);
        }
        if let Some(n) = s.strip_prefix("cb:") {
            if let Ok(n) = n.parse::<usize>() {
                if n > 0 {
                    return Ok(Method::CraigBampton(n));
                }
            }
        }
        if let Some(n) = s.strip_prefix("cb-eim:") {
            if let Ok(n) = n.parse::<usize>() {
                if n > 0 {
                    return Ok(Method::CraigBamptonEim(n));
                }
            }
        }
        Err(crate::error::Error::param(
            "method",
            format!("`{s}`: expected `guyan`, `cb:N` or `cb-eim:N` with N >= 1"),
        ))
    }
}

/// Reduce with the chosen method.
pub fn reduce(
    asm: &crate::fe::assembly::SolidAssembly,
    mesh: &crate::mesh::Mesh,
    masters: &[Master],
    method: Method,
) -> crate::error::Result<ReducedBody> {
    match method {
        Method::Guyan => guyan(asm, mesh, masters),
        Method::CraigBampton(n) => craig_bampton(asm, mesh, masters, n),
        Method::CraigBamptonEim(n) => craig_bampton::craig_bampton_eim(asm, mesh, masters, n),
    }
}
