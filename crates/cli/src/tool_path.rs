//! `pintwin train --tool-path FILE`: the tool path of a whole training on the robot as CSV,
//! every state the cell read, inside rollouts and in the transfers between them, so that a
//! reviewer (and a test) can check where the socket went.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;

use anyhow::Context;
use pintwin_core::{ArmState, Event, Observer};

/// Iteration (from 0; `usize::MAX`: the held-out evaluation), candidate, episode.
pub(crate) type Tag = (usize, usize, usize);

/// The CSV writer (nothing when no file was asked for).
#[derive(Debug, Default)]
pub(crate) struct ToolPath {
    out: Option<BufWriter<File>>,
    error: Option<std::io::Error>,
    /// Height of the perceived insertion pose (world z, m).
    insertion_z_m: f64,
    /// The transfers' lift height above it (m).
    lift_height_m: f64,
}

impl ToolPath {
    /// Writes to `path`, or nowhere; heights are given above `insertion_z_m` (world z of the
    /// perceived insertion pose), beside the transfers' `lift_height_m`.
    pub(crate) fn create(
        path: Option<&Path>,
        insertion_z_m: f64,
        lift_height_m: f64,
    ) -> anyhow::Result<Self> {
        let Some(path) = path else {
            return Ok(Self::default());
        };
        let file = File::create(path).with_context(|| format!("creating {}", path.display()))?;
        let mut out = BufWriter::new(file);
        writeln!(
            out,
            "phase,iteration,candidate,episode,time_s,x_m,y_m,z_m,height_m,lift_height_m"
        )?;
        Ok(Self {
            out: Some(out),
            error: None,
            insertion_z_m,
            lift_height_m,
        })
    }

    /// Whether states are written.
    pub(crate) fn enabled(&self) -> bool {
        self.out.is_some()
    }

    fn row(&mut self, phase: &str, (i, c, e): Tag, s: &ArmState) {
        let Some(out) = self.out.as_mut() else { return };
        if self.error.is_some() {
            return;
        }
        let p = s.world_from_tool.translation.vector;
        let iteration = if i == usize::MAX {
            "evaluation".to_owned()
        } else {
            (i + 1).to_string()
        };
        if let Err(e) = writeln!(
            out,
            "{phase},{iteration},{c},{e},{},{},{},{},{},{}",
            s.time_s,
            p.x,
            p.y,
            p.z,
            p.z - self.insertion_z_m,
            self.lift_height_m
        ) {
            self.error = Some(e);
        }
    }

    /// A state in the transfer before or after rollout `tag`.
    pub(crate) fn transfer(&mut self, tag: Tag, s: &ArmState) {
        self.row("transfer", tag, s);
    }

    /// Flushes the file; the first write error, if any.
    pub(crate) fn finish(mut self) -> anyhow::Result<()> {
        if let Some(e) = self.error.take() {
            return Err(e).context("writing the tool path");
        }
        if let Some(mut out) = self.out.take() {
            out.flush().context("writing the tool path")?;
        }
        Ok(())
    }
}

/// Passes a rollout's events to `inner` and writes its arm states to the tool path.
pub(crate) struct Tee<'a> {
    /// The trainer's observer.
    pub(crate) inner: &'a mut dyn Observer,
    /// The tool path.
    pub(crate) path: &'a mut ToolPath,
    /// The rollout.
    pub(crate) tag: Tag,
}

impl Observer for Tee<'_> {
    fn observe(&mut self, event: &Event) {
        if let Event::ArmState { state, .. } = event {
            self.path.row("rollout", self.tag, state);
        }
        if self.inner.wants_ticks()
            || !matches!(event, Event::ArmState { .. } | Event::Wrench { .. })
        {
            self.inner.observe(event);
        }
    }
    fn wants_ticks(&self) -> bool {
        self.path.enabled() || self.inner.wants_ticks()
    }
}
