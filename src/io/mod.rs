//! Plumbing shared by every stage: files written atomically, TOML loading with line
//! and column in its errors, and progress reporting through a callback.
//!
//! Domain code never talks to a terminal: a long computation takes a
//! [`progress::Reporter`] and tells it what it is doing; the terminal bar (indicatif on
//! a TTY, one line every few seconds otherwise) lives here and only here.

pub mod atomic;
pub mod memory;
pub mod progress;
pub mod toml_file;

pub use atomic::{plot_atomic, write_atomic, write_text_atomic};
pub use progress::{Progress, Reporter};
pub use toml_file::{load_toml, parse_toml};
