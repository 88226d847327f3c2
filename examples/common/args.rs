#![allow(dead_code)] // each example that includes this file uses part of it
//! The examples' shared command-line convention: positional arguments as each
//! example documents them, plus `--quick`, a small size of the same job that
//! `tests/examples.rs` runs in `cargo test` (it exercises every stage the full run
//! does; its numbers are not the README's, which come from the full runs). Quick runs
//! write under `out/quick/` so that they never overwrite a full run's files.

use std::path::PathBuf;

/// The parsed command line of an example.
pub struct ExampleArgs {
    /// `--quick` was given.
    pub quick: bool,
    /// The arguments that are not flags, in order.
    pub positional: Vec<String>,
}

impl ExampleArgs {
    /// Parse `std::env::args()`; an unknown flag is an error (exit 2), not ignored.
    /// Called first in `main`: it also lets a closed pipe (`... | head`) end the
    /// example quietly, as it ends the CLI, instead of panicking in `println!`.
    pub fn parse() -> ExampleArgs {
        #[cfg(unix)]
        // SAFETY: called first in main, before any thread exists; SIG_DFL is a valid
        // action.
        unsafe {
            libc::signal(libc::SIGPIPE, libc::SIG_DFL);
        }
        let mut quick = false;
        let mut positional = Vec::new();
        for a in std::env::args().skip(1) {
            if a == "--quick" {
                quick = true;
            } else if a.starts_with("--") {
                eprintln!("error: unknown flag `{a}` (the examples take `--quick` and the positional arguments in their header)");
                std::process::exit(2);
            } else {
                positional.push(a);
            }
        }
        ExampleArgs { quick, positional }
    }

    /// The `i`-th positional argument (0-based).
    pub fn nth(&self, i: usize) -> Option<String> {
        self.positional.get(i).cloned()
    }

    /// The example's output folder: `out/<name>`, or `out/quick/<name>` for `--quick`.
    pub fn out_dir(&self, name: &str) -> PathBuf {
        if self.quick {
            PathBuf::from("out/quick").join(name)
        } else {
            PathBuf::from("out").join(name)
        }
    }
}
