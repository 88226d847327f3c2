//! Atomic output: a file is written under a temporary name and renamed when complete,
//! so a file that exists under its final name is whole.

use crate::error::{Error, Result};
use std::io::Write;
use std::path::Path;

fn io_error(path: &Path) -> impl Fn(std::io::Error) -> Error + '_ {
    move |source| Error::Io {
        path: path.display().to_string(),
        source,
    }
}

/// Write a file through `<path>.partial` and a rename, so no partial file looks complete.
pub fn write_atomic(
    path: &Path,
    f: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> Result<()> {
    let tmp = path.with_extension("partial");
    {
        let file = std::fs::File::create(&tmp).map_err(io_error(path))?;
        let mut w = std::io::BufWriter::new(file);
        f(&mut w).map_err(io_error(path))?;
        w.flush().map_err(io_error(path))?;
    }
    std::fs::rename(&tmp, path).map_err(io_error(path))
}

/// Write `text` to `path` atomically (`<path>.<ext>.partial`, then a rename).
pub fn write_text_atomic(path: &Path, text: &str) -> Result<()> {
    let tmp = path.with_extension(format!(
        "{}.partial",
        path.extension().and_then(|e| e.to_str()).unwrap_or("")
    ));
    std::fs::write(&tmp, text).map_err(io_error(&tmp))?;
    std::fs::rename(&tmp, path).map_err(io_error(path))
}

/// Draw a plot into `<path>.partial.png` and rename it into place.
pub fn plot_atomic(path: &Path, f: impl FnOnce(&Path) -> Result<()>) -> Result<()> {
    let tmp = path.with_extension("partial.png");
    f(&tmp)?;
    std::fs::rename(&tmp, path).map_err(io_error(path))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_failed_writer_leaves_no_file_under_the_final_name() {
        let dir = std::env::temp_dir().join(format!("gearflex_atomic_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("out.csv");
        let r = write_atomic(&path, |w| {
            writeln!(w, "a,b")?;
            Err(std::io::Error::other("disk full"))
        });
        assert!(r.is_err());
        assert!(!path.exists());
        write_text_atomic(&path, "a,b\n1,2\n").unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "a,b\n1,2\n");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
