//! Memory checks before large allocations: a run that keeps every step, or a mesh of
//! a billion elements, is refused with what it would need and what the machine has,
//! instead of aborting on a failed allocation (exit 134) or being killed later.

use crate::error::{Error, Result};

/// Memory the kernel reports available [bytes] (`MemAvailable` of `/proc/meminfo`),
/// None where it cannot be read.
pub fn available_bytes() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024.0)
}

/// Refuse `bytes` of working memory for `what` when it exceeds what is available (or
/// 1 TB where that cannot be read); `fix` says what to change, naming the parameter.
pub fn ensure_fits(what: &str, bytes: f64, fix: &str) -> Result<()> {
    let limit = available_bytes().unwrap_or(1e12);
    if bytes.is_finite() && bytes <= limit {
        return Ok(());
    }
    Err(Error::param(
        what,
        format!(
            "needs {:.3} GB of memory, and {:.1} GB are available: {fix}",
            bytes / 1e9,
            limit / 1e9
        ),
    ))
}

#[cfg(test)]
mod tests {
    #[test]
    fn an_absurd_size_is_refused_by_name() {
        let e = super::ensure_fits("run", 1e20, "shorten run.duration_s")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("run") && e.contains("GB") && e.contains("run.duration_s"),
            "{e}"
        );
        assert!(super::ensure_fits("run", 1e3, "").is_ok());
        assert!(super::ensure_fits("run", f64::NAN, "").is_err());
    }
}
