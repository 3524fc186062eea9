//! Reading a recording back with rerun's own decoder: rows per entity path, for tests and
//! checks of what a run recorded.

use std::collections::{BTreeMap, BTreeSet};
use std::io::BufReader;
use std::path::Path;

use rerun::StoreKind;
use rerun::log::{Chunk, LogMsg};

use crate::VizError;

/// Rows one entity path got, split by kind.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct EntityRows {
    /// Static rows (timeless: shapes, styles).
    pub static_rows: usize,
    /// Rows on the timelines.
    pub temporal_rows: usize,
}

impl EntityRows {
    /// All rows.
    pub fn total(&self) -> usize {
        self.static_rows + self.temporal_rows
    }
}

/// What a recording holds: rows per entity path (without the leading `/`) and the timelines.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct RecordingSummary {
    /// Rows per entity path.
    pub entities: BTreeMap<String, EntityRows>,
    /// Names of the timelines any row is on.
    pub timelines: BTreeSet<String>,
}

impl RecordingSummary {
    /// Temporal rows of `entity` (0 when absent).
    pub fn temporal(&self, entity: &str) -> usize {
        self.entities.get(entity).map_or(0, |r| r.temporal_rows)
    }

    /// Static rows of `entity` (0 when absent).
    pub fn static_rows(&self, entity: &str) -> usize {
        self.entities.get(entity).map_or(0, |r| r.static_rows)
    }

    /// Entity paths starting with `prefix`.
    pub fn entities_under<'a>(&'a self, prefix: &'a str) -> impl Iterator<Item = &'a str> + 'a {
        self.entities
            .keys()
            .filter(move |k| k.starts_with(prefix))
            .map(String::as_str)
    }
}

/// Decodes the `.rrd` file `path` and counts the rows of each entity of its recording store
/// (blueprint stores are skipped).
pub fn summarize(path: impl AsRef<Path>) -> Result<RecordingSummary, VizError> {
    let path = path.as_ref();
    let file = std::fs::File::open(path).map_err(|source| VizError::Open {
        path: path.to_owned(),
        source,
    })?;
    let decode_error = |message: String| VizError::Decode {
        path: path.to_owned(),
        message,
    };
    let decoder = re_log_encoding::DecoderApp::decode_eager(BufReader::new(file))
        .map_err(|e| decode_error(e.to_string()))?;
    let mut summary = RecordingSummary::default();
    for msg in decoder {
        let msg = msg.map_err(|e| decode_error(e.to_string()))?;
        let LogMsg::ArrowMsg(store_id, arrow_msg) = msg else {
            continue;
        };
        if store_id.kind() != StoreKind::Recording {
            continue;
        }
        let chunk = Chunk::from_arrow_msg(&arrow_msg).map_err(|e| decode_error(e.to_string()))?;
        let name = chunk.entity_path().to_string();
        let name = name.strip_prefix('/').unwrap_or(&name).to_owned();
        let rows = summary.entities.entry(name).or_default();
        if chunk.is_static() {
            rows.static_rows += chunk.num_rows();
        } else {
            rows.temporal_rows += chunk.num_rows();
        }
        for timeline in chunk.timelines().keys() {
            summary.timelines.insert(timeline.to_string());
        }
    }
    Ok(summary)
}

/// How many rows (static and temporal) each entity path of the recording in `path` got.
pub fn entity_counts(path: impl AsRef<Path>) -> Result<BTreeMap<String, usize>, VizError> {
    Ok(summarize(path)?
        .entities
        .into_iter()
        .map(|(k, v)| (k, v.total()))
        .collect())
}
