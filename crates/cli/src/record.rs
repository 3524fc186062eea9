//! Recordings: the rerun observer behind `--record OUT.rrd` and `--connect URL`. Without
//! either, rerun is not touched.

use std::path::Path;

use anyhow::Context;
use pintwin_core::{Event, NullObserver, Observer};
use pintwin_viz::{RrdObserver, RrdOptions};

/// The run's observer: nothing, or a rerun recording.
pub(crate) enum Recorder {
    /// No recording.
    Off(NullObserver),
    /// A rerun recording (file or live viewer).
    Rrd(Box<RrdObserver>),
}

impl Observer for Recorder {
    fn observe(&mut self, event: &Event) {
        match self {
            Self::Off(o) => o.observe(event),
            Self::Rrd(o) => o.observe(event),
        }
    }
    fn wants_ticks(&self) -> bool {
        match self {
            Self::Off(o) => o.wants_ticks(),
            Self::Rrd(o) => o.wants_ticks(),
        }
    }
}

/// Opens a recording to `path` or to the viewer at `url` for a run named `name`.
pub(crate) fn open(path: Option<&Path>, url: Option<&str>, name: &str) -> anyhow::Result<Recorder> {
    let options = RrdOptions {
        recording_name: Some(name.to_owned()),
        ..RrdOptions::default()
    };
    Ok(match (path, url) {
        (Some(_), Some(_)) => anyhow::bail!("give --record or --connect, not both"),
        (Some(p), None) => Recorder::Rrd(Box::new(
            RrdObserver::save(p, options)
                .with_context(|| format!("opening the recording {}", p.display()))?,
        )),
        (None, Some(u)) => Recorder::Rrd(Box::new(
            RrdObserver::connect(u, options)
                .with_context(|| format!("connecting to the rerun viewer at {u}"))?,
        )),
        (None, None) => Recorder::Off(NullObserver),
    })
}

/// Flushes and closes the recording.
pub(crate) fn finish(recorder: Recorder) -> anyhow::Result<()> {
    match recorder {
        Recorder::Off(_) => Ok(()),
        Recorder::Rrd(o) => o.finish().context("finishing the recording"),
    }
}
