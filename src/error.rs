//! One error type for the crate. Every variant names what is at fault.

/// Errors returned by gearflex. Messages name the file, parameter, node or DOF at fault.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A model parameter is out of range or inconsistent.
    #[error("invalid parameter `{name}`: {reason}")]
    Parameter {
        /// Dotted path of the parameter (for example `shaft[0].segments[1].outer_diameter_m`).
        name: String,
        /// What is wrong with it.
        reason: String,
    },
    /// A model file could not be read or parsed.
    #[error("{file}: {reason}")]
    ModelFile {
        /// The file at fault.
        file: String,
        /// Parser message (with line and column where known).
        reason: String,
    },
    /// A name (node, shaft, material, gear pair) is referenced but not defined.
    #[error("unknown {kind} `{name}` referenced by {by}")]
    UnknownName {
        /// What kind of thing was looked up.
        kind: &'static str,
        /// The name that was not found.
        name: String,
        /// Where it was referenced.
        by: String,
    },
    /// The assembled system can move without straining anything.
    #[error("unrestrained mechanism: the system has a zero-stiffness mode dominated by {dof}; add a support or a connection there")]
    Mechanism {
        /// The free DOF, as `node.dof` (for example `O2.rz`).
        dof: String,
    },
    /// A numerical failure (factorisation, eigen-solver).
    #[error("numerical failure: {0}")]
    Numerical(String),
    /// The integration diverged (non-finite state).
    #[error("integration diverged at t = {time_s} s (step {step}): {reason}")]
    Diverged {
        /// Time of failure [s].
        time_s: f64,
        /// Step index.
        step: usize,
        /// What was seen.
        reason: String,
    },
    /// I/O on an output or input file.
    #[error("{path}: {source}")]
    Io {
        /// The path at fault.
        path: String,
        /// Underlying error.
        source: std::io::Error,
    },
    /// A mesh file or mesh entity is malformed (file and line, or element id).
    #[error("{location}: {reason}")]
    Mesh {
        /// `file:line`, `element <id>`, `node set <name>`, ...
        location: String,
        /// What is wrong.
        reason: String,
    },
    /// A plot could not be drawn.
    #[error("plot {path}: {reason}")]
    Plot {
        /// Output file.
        path: String,
        /// Backend message.
        reason: String,
    },
}

/// Crate result type.
pub type Result<T> = std::result::Result<T, Error>;

impl Error {
    /// Shorthand for [`Error::Mesh`].
    pub fn mesh(location: impl Into<String>, reason: impl Into<String>) -> Self {
        Error::Mesh {
            location: location.into(),
            reason: reason.into(),
        }
    }

    /// Shorthand for [`Error::Parameter`].
    pub fn param(name: impl Into<String>, reason: impl Into<String>) -> Self {
        Error::Parameter {
            name: name.into(),
            reason: reason.into(),
        }
    }
}
