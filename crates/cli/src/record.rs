//! Recordings: the rerun observer behind `--record OUT.rrd`.

use std::path::Path;

use pintwin_core::Observer;

/// Opens a recording to `path` for a run named `name`.
pub(crate) fn open(path: &Path, name: &str) -> anyhow::Result<Box<dyn Observer>> {
    let _ = name;
    anyhow::bail!(
        "cannot record to {}: recordings (pintwin-viz) are not built into this binary yet",
        path.display()
    )
}

/// Flushes and closes a recording opened by `open` (no-op for other observers).
pub(crate) fn finish(observer: Box<dyn Observer>) -> anyhow::Result<()> {
    drop(observer);
    Ok(())
}
