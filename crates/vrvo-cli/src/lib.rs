#![doc = include_str!("../README.md")]
#![cfg_attr(docsrs, feature(doc_cfg))]

pub mod app;
mod atomic;
mod chart;
mod error;
mod event;
pub mod fleet;
mod palette;
#[cfg(feature = "parquet")]
mod parquet;
mod plot;
mod recording;
mod replay;
pub mod report;
pub mod suite;
mod tables;
mod trajectory;

use std::io::Write;
use std::path::Path;

use serde::Serialize;

pub use chart::{write_line_chart, Series};
pub use error::OutputError;
pub use event::{Event, EventKind};
pub use palette::{agent_colour, heading_colour, COLLISION_COLOUR, OBSTACLE_COLOUR, PALETTE};
#[cfg(feature = "parquet")]
#[cfg_attr(docsrs, doc(cfg(feature = "parquet")))]
pub use parquet::{TrajectoryParquetWriter, PARQUET_ROW_GROUP_ROWS};
pub use plot::{write_svg_plot, write_svg_plot_within, PLOT_MAX_BYTES};
pub use recording::{
    AgentFrame, AgentId, AgentInfo, Collision, Frame, FrameKeeper, Mode, MovingObstacleFrame,
    Other, Recording, RecordingError, MIN_EXTENT,
};
pub use replay::{
    write_replay_html, write_replay_html_within, REPLAY_FLASH_SECONDS, REPLAY_MARGIN_PX,
    REPLAY_MAX_BYTES, REPLAY_TOOLBAR_PX, REPLAY_TRAIL_FRAMES,
};
pub use tables::{
    format_number, format_time, write_events_csv, write_trajectory_csv, EventsCsvWriter,
    TrajectoryCsvWriter, EVENTS_HEADER, TRAJECTORY_HEADER,
};
pub use trajectory::{TrajectoryFormat, UnknownFormat};

/// `glam`'s double-precision vector, re-exported so users need not depend on the same glam.
pub use glam::DVec2;

/// Writes `value` as pretty-printed JSON (two-space indents, a final newline), for `metrics.json`
/// and `compare.json`.
///
/// Like every writer of this crate it writes atomically: the text goes to a temporary file in the
/// same directory, which is synced and then renamed over `path`, so an interrupted run leaves the
/// old file or none, never half a file. The directory must exist. Non-finite numbers are written as
/// `null`, as `serde_json` does.
///
/// # Errors
/// [`OutputError::Json`] if `value` cannot be encoded, otherwise an I/O error.
pub fn write_json(path: impl AsRef<Path>, value: &impl Serialize) -> Result<(), OutputError> {
    let path = path.as_ref();
    let mut text = serde_json::to_string_pretty(value).map_err(|source| OutputError::Json {
        path: path.to_owned(),
        source,
    })?;
    text.push('\n');
    atomic::write_atomically(path, |out| Ok(out.write_all(text.as_bytes())?))
}
