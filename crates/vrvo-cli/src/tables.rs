//! The CSV writers.

use std::path::Path;

use crate::atomic::write_atomically;
use crate::error::OutputError;
use crate::event::{Event, EventKind};
use crate::recording::Recording;

/// The header of the trajectory CSV.
pub const TRAJECTORY_HEADER: [&str; 7] = ["step", "time", "agent", "x", "y", "vx", "vy"];

/// The header of the events CSV.
pub const EVENTS_HEADER: [&str; 6] = ["step", "time", "kind", "agent", "other", "detail"];

/// Formats a number as the CSV files do: the shortest decimal that reads back as the same `f64`,
/// without a trailing `.0` (`2`, `0.5`, `-0.25`), in exponent notation below 1e-5 and from 1e16 on
/// (`1.2246467991473532e-16`), `NaN`, `inf` and `-inf` for the non-finite ones.
///
/// ```
/// use vrvo_cli::format_number;
/// assert_eq!(format_number(2.0), "2");
/// assert_eq!(format_number(-0.25), "-0.25");
/// assert_eq!(format_number(2.0_f64.sqrt()), "1.4142135623730951");
/// assert_eq!(format_number(1e-7), "1e-7");
/// ```
pub fn format_number(x: f64) -> String {
    let s = format!("{x:?}");
    match s.strip_suffix(".0") {
        Some(integer) => integer.to_owned(),
        None => s,
    }
}

/// Formats a time (s) as the CSV files do: with 4 decimals, as RVO2's reference data.
pub fn format_time(t: f64) -> String {
    format!("{t:.4}")
}

/// Writes the trajectories of a recording as CSV, atomically (see [`crate::write_json`]).
///
/// The header is `step,time,agent,x,y,vx,vy`; then one row per agent per frame, frames in order
/// and within a frame the agents in the frame's order: the step, the time (s) with 4 decimals, the
/// agent's id, its position (m) and its velocity (m/s), numbers as [`format_number`] writes them.
/// This is the layout of RVO2's reference trajectories. An agent absent from a frame has no row for
/// it.
///
/// # Errors
/// [`OutputError::InvalidRecording`] if [`Recording::validate`] fails, otherwise an I/O error.
pub fn write_trajectory_csv(
    path: impl AsRef<Path>,
    recording: &Recording,
) -> Result<(), OutputError> {
    let path = path.as_ref();
    recording
        .validate()
        .map_err(|source| OutputError::InvalidRecording {
            path: path.to_owned(),
            source,
        })?;
    write_atomically(path, |out| {
        let mut csv = csv::Writer::from_writer(out);
        csv.write_record(TRAJECTORY_HEADER)?;
        for frame in &recording.frames {
            let step = frame.step.to_string();
            let time = format_time(frame.time);
            for state in &frame.agents {
                csv.write_record([
                    step.as_str(),
                    &time,
                    &state.id.to_string(),
                    &format_number(state.position.x),
                    &format_number(state.position.y),
                    &format_number(state.velocity.x),
                    &format_number(state.velocity.y),
                ])?;
            }
        }
        csv.flush()?;
        Ok(())
    })
}

/// Writes events as CSV, atomically (see [`crate::write_json`]), in the order given.
///
/// The header is `step,time,kind,agent,other,detail`; each event is one row with its step, its time
/// (s, 4 decimals), its kind and the agent it is about, then:
///
/// | kind        | other                                     | detail                                |
/// |-------------|-------------------------------------------|---------------------------------------|
/// | `mode`      | the partner's id, or empty                | `from->to`, for example `default->hold` |
/// | `fallback`  | empty                                     | the fallback's name                   |
/// | `collision` | the other agent's id, `static:I` or `moving:I` | `clearance=C;at_fault=B`, C in m   |
///
/// Fields are quoted only when they must be (a fallback name with a comma).
///
/// # Errors
/// An I/O error.
pub fn write_events_csv(path: impl AsRef<Path>, events: &[Event]) -> Result<(), OutputError> {
    write_atomically(path.as_ref(), |out| {
        let mut csv = csv::Writer::from_writer(out);
        csv.write_record(EVENTS_HEADER)?;
        for event in events {
            let (other, detail) = match &event.kind {
                EventKind::ModeChange {
                    from, to, partner, ..
                } => (
                    partner.map(|p| p.to_string()).unwrap_or_default(),
                    format!("{from}->{to}"),
                ),
                EventKind::Fallback { kind, .. } => (String::new(), kind.clone()),
                EventKind::Collision {
                    b,
                    clearance,
                    at_fault,
                    ..
                } => (
                    b.to_string(),
                    format!(
                        "clearance={};at_fault={at_fault}",
                        format_number(*clearance)
                    ),
                ),
            };
            csv.write_record([
                event.step.to_string().as_str(),
                &format_time(event.time),
                event.kind.name(),
                &event.kind.agent().to_string(),
                &other,
                &detail,
            ])?;
        }
        csv.flush()?;
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn numbers_are_written_like_the_reference_data() {
        assert_eq!(format_number(2.0), "2");
        assert_eq!(format_number(0.0), "0");
        assert_eq!(format_number(-0.25), "-0.25");
        assert_eq!(format_number(0.1 + 0.2), "0.30000000000000004");
        assert_eq!(
            format_number(1.2246467991473532e-16),
            "1.2246467991473532e-16"
        );
        assert_eq!(format_number(1e16), "1e16");
        assert_eq!(format_number(f64::NAN), "NaN");
        assert_eq!(format_number(f64::NEG_INFINITY), "-inf");
    }

    #[test]
    fn times_have_four_decimals() {
        assert_eq!(format_time(0.0), "0.0000");
        assert_eq!(format_time(0.25), "0.2500");
        assert_eq!(format_time(12.34567), "12.3457");
    }

    proptest! {
        #[test]
        fn numbers_read_back_exactly(x in any::<f64>().prop_filter("finite", |x| x.is_finite())) {
            let back: f64 = format_number(x).parse().unwrap();
            prop_assert_eq!(back.to_bits(), x.to_bits());
        }
    }
}
