//! Files appear whole or not at all: everything is written to a temporary sibling and renamed.

use anyhow::{Context, Result};
use std::io::Write;
use std::path::{Path, PathBuf};

/// The temporary sibling of `path` (`.partial-name`: hidden, same directory so the rename is
/// atomic, same extension so writers that look at it still work).
pub fn temp_path(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map_or_else(|| "out".into(), |n| n.to_string_lossy().into_owned());
    path.with_file_name(format!(".partial-{name}"))
}

/// Writes `bytes` to `path` atomically.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let tmp = temp_path(path);
    let mut f =
        std::fs::File::create(&tmp).with_context(|| format!("cannot create {}", tmp.display()))?;
    f.write_all(bytes)?;
    f.sync_all()?;
    std::fs::rename(&tmp, path)
        .with_context(|| format!("cannot rename {} to {}", tmp.display(), path.display()))
}

/// Renames a finished temporary file to its name.
pub fn commit(path: &Path) -> Result<()> {
    let tmp = temp_path(path);
    std::fs::rename(&tmp, path)
        .with_context(|| format!("cannot rename {} to {}", tmp.display(), path.display()))
}

/// The process's peak resident memory so far, MB (Linux's `VmHWM`; `None` elsewhere).
pub fn peak_memory_mb() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: f64 = line
        .trim_start_matches("VmHWM:")
        .trim()
        .trim_end_matches("kB")
        .trim()
        .parse()
        .ok()?;
    Some(kb / 1000.0)
}

#[cfg(test)]
mod tests {
    #[test]
    #[cfg(target_os = "linux")]
    fn the_peak_memory_follows_what_the_process_touched() {
        let before = super::peak_memory_mb().unwrap();
        assert!(before > 0.5, "{before}");
        // 64 MB, every page written
        let block = vec![1_u8; 64 << 20];
        let after = super::peak_memory_mb().unwrap();
        assert!(after - before > 50.0, "{before} -> {after}");
        assert_eq!(
            block.iter().map(|&b| usize::from(b)).sum::<usize>(),
            64 << 20
        );
    }
}
