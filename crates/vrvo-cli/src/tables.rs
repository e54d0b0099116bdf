//! The CSV writers.

use std::io::Write;
use std::path::Path;

use crate::atomic::AtomicFile;
use crate::error::{Failure, OutputError};
use crate::event::{Event, EventKind};
use crate::recording::{Frame, Recording};

/// The header of the trajectory CSV.
pub const TRAJECTORY_HEADER: [&str; 8] = ["step", "time", "agent", "x", "y", "vx", "vy", "heading"];

/// The header of the events CSV.
pub const EVENTS_HEADER: [&str; 6] = ["step", "time", "kind", "agent", "other", "detail"];

/// Formats a number as the CSV files do: the shortest decimal that reads back as the same `f64`,
/// without a trailing `.0` (`2`, `0.5`, `-0.25`), in exponent notation below 1e-4 and from 1e16 on
/// (`1e-5`, `1.2246467991473532e-16`), `NaN`, `inf` and `-inf` for the non-finite ones: Rust's
/// `{:?}` of an `f64` without its `.0`.
///
/// ```
/// use vrvo_cli::format_number;
/// assert_eq!(format_number(2.0), "2");
/// assert_eq!(format_number(-0.25), "-0.25");
/// assert_eq!(format_number(2.0_f64.sqrt()), "1.4142135623730951");
/// assert_eq!(format_number(1e-7), "1e-7");
/// ```
pub fn format_number(x: f64) -> String {
    let mut out = Vec::with_capacity(24);
    push_number(&mut out, x);
    // Only ASCII is pushed.
    String::from_utf8_lossy(&out).into_owned()
}

/// Appends [`format_number`]'s text of `x` to `out`, without allocating. `ryu` prints the same
/// shortest digits as Rust's `{:?}`, in the same layout but for one range: from 1e-5 to 1e-4 it
/// writes a plain decimal (`0.00001234`) where Rust writes an exponent (`1.234e-5`), so there the
/// digits are moved into Rust's layout. And when `x` lies exactly halfway between two shortest
/// decimals (`183559106226137.125`: `...137.12` and `...137.13` both read back), `ryu` takes the
/// even one and Rust the upper, so where such a tie can happen ([`may_tie`]) Rust writes it.
pub(crate) fn push_number(out: &mut Vec<u8>, x: f64) {
    if may_tie(x) {
        // Writing into a Vec cannot fail.
        let _ = write!(out, "{x:?}");
        if out.ends_with(b".0") {
            out.truncate(out.len() - 2);
        }
        return;
    }
    let mut buffer = ryu::Buffer::new();
    let text = buffer.format(x).as_bytes();
    if (1e-5..1e-4).contains(&x.abs()) {
        let (sign, digits) = match text.split_first() {
            Some((b'-', rest)) => (&b"-"[..], rest),
            _ => (&b""[..], text),
        };
        // `0.0000ddd`: the digits after the zeros, the exponent from the zeros' count.
        let fraction = digits.strip_prefix(b"0.").unwrap_or(digits);
        let zeros = fraction.iter().take_while(|&&d| d == b'0').count();
        let significant = &fraction[zeros..];
        out.extend_from_slice(sign);
        if let Some((first, rest)) = significant.split_first() {
            out.push(*first);
            if !rest.is_empty() {
                out.push(b'.');
                out.extend_from_slice(rest);
            }
        }
        out.extend_from_slice(b"e-");
        let mut exponent = itoa::Buffer::new();
        out.extend_from_slice(exponent.format(zeros + 1).as_bytes());
    } else {
        out.extend_from_slice(text.strip_suffix(b".0").unwrap_or(text));
    }
}

/// Whether `x` may lie exactly halfway between two shortest decimals that read back as it. A tie
/// needs `x`'s exact decimal expansion to have one digit more than the shortest, so at most 18
/// significant digits: with `x = m 2^e` (`m` odd), an integer of 2^53 or more (`e > 0`, the
/// integers below are written exactly), or for `e < 0` an expansion `m 5^-e / 10^-e` of at most
/// 18 digits. Typical coordinates have about 50 and never take this path.
fn may_tie(x: f64) -> bool {
    if !x.is_finite() || x == 0.0 {
        return false;
    }
    let bits = x.to_bits();
    let field = ((bits >> 52) & 0x7ff) as i64;
    let fraction = bits & ((1 << 52) - 1);
    let (mut m, mut e) = if field == 0 {
        (fraction, -1074)
    } else {
        (fraction | (1 << 52), field - 1075)
    };
    let zeros = m.trailing_zeros();
    m >>= zeros;
    e += i64::from(zeros);
    if e >= 0 {
        return x.abs() >= 9_007_199_254_740_992.0;
    }
    // Digits of m 5^-e, at least -e log10(5): more than 18 from -e = 28 on, whatever m.
    if e < -27 {
        return false;
    }
    // Estimated with a margin of one for rounding.
    let digits = (m as f64).log10() + (-e) as f64 * 5.0_f64.log10();
    digits < 19.0
}

/// Formats a time (s) as the CSV files do: with 4 decimals, as RVO2's reference data.
pub fn format_time(t: f64) -> String {
    format!("{t:.4}")
}

/// Appends [`format_time`]'s text of `t` to `out`.
fn push_time(out: &mut Vec<u8>, t: f64) {
    // Writing into a Vec cannot fail.
    let _ = write!(out, "{t:.4}");
}

/// Writes the trajectories of a recording as CSV, atomically (see [`crate::write_json`]).
///
/// The header is `step,time,agent,x,y,vx,vy,heading`; then one row per agent per frame, frames in
/// order and within a frame the agents in the frame's order: the step, the time (s) with 4
/// decimals, the agent's id, its position (m), its velocity (m/s) and its heading (rad, in
/// `(-π, π]`, [`AgentFrame::heading`](crate::AgentFrame::heading)), numbers as [`format_number`]
/// writes them. The first seven columns are the layout of RVO2's reference trajectories. An agent
/// absent from a frame has no row for it. [`TrajectoryCsvWriter`] writes the same file a frame at a time.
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
    let mut writer = TrajectoryCsvWriter::create(path)?;
    for frame in &recording.frames {
        writer.write_frame(frame)?;
    }
    writer.finish()
}

/// The trajectory CSV of [`write_trajectory_csv`], written while a run goes: one
/// [`write_frame`](Self::write_frame) per frame, then [`finish`](Self::finish). The rows go through
/// a buffer into a temporary file that `finish` renames into place, so the file appears complete or
/// not at all; dropped without `finish` (after an error), the writer removes its temporary file.
///
/// The writer does not check a recording's agents (it sees no [`Recording`]): give each frame's
/// agents once each.
pub struct TrajectoryCsvWriter {
    file: AtomicFile,
    row: Vec<u8>,
}

impl TrajectoryCsvWriter {
    /// Creates the temporary file for `path` and writes the header. The directory must exist.
    ///
    /// # Errors
    /// An I/O error naming `path`.
    pub fn create(path: impl AsRef<Path>) -> Result<Self, OutputError> {
        let mut writer = TrajectoryCsvWriter {
            file: AtomicFile::create(path.as_ref())?,
            row: Vec::with_capacity(1 << 16),
        };
        writer
            .row
            .extend_from_slice(TRAJECTORY_HEADER.join(",").as_bytes());
        writer.row.push(b'\n');
        writer.flush_row()?;
        Ok(writer)
    }

    /// Writes one row per agent of `frame`, in the frame's order.
    ///
    /// # Errors
    /// An I/O error naming the file.
    pub fn write_frame(&mut self, frame: &Frame) -> Result<(), OutputError> {
        let mut step = itoa::Buffer::new();
        let step = step.format(frame.step).as_bytes();
        let mut time = Vec::with_capacity(16);
        push_time(&mut time, frame.time);
        let mut id = itoa::Buffer::new();
        for state in &frame.agents {
            let row = &mut self.row;
            row.extend_from_slice(step);
            row.push(b',');
            row.extend_from_slice(&time);
            row.push(b',');
            row.extend_from_slice(id.format(state.id).as_bytes());
            for x in [
                state.position.x,
                state.position.y,
                state.velocity.x,
                state.velocity.y,
                state.heading,
            ] {
                row.push(b',');
                push_number(row, x);
            }
            row.push(b'\n');
            if self.row.len() >= 1 << 15 {
                self.flush_row()?;
            }
        }
        self.flush_row()
    }

    /// Writes the rows gathered so far into the file's buffer.
    fn flush_row(&mut self) -> Result<(), OutputError> {
        let result = self.file.writer().write_all(&self.row);
        self.row.clear();
        result.map_err(|source| OutputError::Io {
            path: self.file.path().to_owned(),
            source,
        })
    }

    /// Flushes, syncs and renames the file into place.
    ///
    /// # Errors
    /// An I/O error naming the file.
    pub fn finish(mut self) -> Result<(), OutputError> {
        self.flush_row()?;
        self.file.commit()
    }
}

/// The events CSV of [`write_events_csv`], written while a run goes: one
/// [`write_event`](Self::write_event) per event, then [`finish`](Self::finish), which renames the
/// temporary file into place (as [`TrajectoryCsvWriter`] does).
pub struct EventsCsvWriter {
    csv: csv::Writer<AtomicFile>,
}

impl EventsCsvWriter {
    /// Creates the temporary file for `path` and writes the header. The directory must exist.
    ///
    /// # Errors
    /// An I/O error naming `path`.
    pub fn create(path: impl AsRef<Path>) -> Result<Self, OutputError> {
        let file = AtomicFile::create(path.as_ref())?;
        let path = file.path().to_owned();
        let mut csv = csv::Writer::from_writer(file);
        csv.write_record(EVENTS_HEADER)
            .map_err(|e| Failure::from(e).at(path))?;
        Ok(EventsCsvWriter { csv })
    }

    fn path(&self) -> std::path::PathBuf {
        self.csv.get_ref().path().to_owned()
    }

    /// Writes one event as one row.
    ///
    /// # Errors
    /// An I/O error naming the file.
    pub fn write_event(&mut self, event: &Event) -> Result<(), OutputError> {
        let (other, detail) = match &event.kind {
            EventKind::ModeChange {
                from, to, partner, ..
            } => (
                partner.map(|p| p.to_string()).unwrap_or_default(),
                format!("{from}->{to}"),
            ),
            EventKind::Fallback { kind, .. } => (String::new(), kind.to_string()),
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
        self.csv
            .write_record([
                event.step.to_string().as_str(),
                &format_time(event.time),
                event.kind.name(),
                &event.kind.agent().to_string(),
                &other,
                &detail,
            ])
            .map_err(|e| Failure::from(e).at(self.path()))
    }

    /// Flushes, syncs and renames the file into place.
    ///
    /// # Errors
    /// An I/O error naming the file.
    pub fn finish(self) -> Result<(), OutputError> {
        let path = self.path();
        let file = self
            .csv
            .into_inner()
            .map_err(|e| Failure::from(e.into_error()).at(path))?;
        file.commit()
    }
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
    let mut writer = EventsCsvWriter::create(path)?;
    for event in events {
        writer.write_event(event)?;
    }
    writer.finish()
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

    /// Rust's `{:?}` without `.0`: what the CSV files wrote before the fast formatter.
    fn debug_text(x: f64) -> String {
        let s = format!("{x:?}");
        s.strip_suffix(".0").map(str::to_owned).unwrap_or(s)
    }

    #[test]
    fn fast_numbers_match_rust_formatting_at_the_range_edges() {
        for x in [
            0.0,
            -0.0,
            1e-4,
            0.99999e-4,
            1.00001e-4,
            1e-5,
            -1e-5,
            0.99999e-5,
            1.234e-5,
            -9.87654321e-5,
            1e-6,
            1e16,
            9.999999999999998e15,
            1e15,
            123456789012345.6,
            // 183559106226137.125 exactly, halfway between `...137.12` and `...137.13`.
            f64::from_bits(4_820_221_893_058_296_612),
            9007199254740993.0 * 2.0,
            0.125,
            5e-324,
            f64::MAX,
            f64::MIN_POSITIVE,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            0.1 + 0.2,
            -2.0,
        ] {
            assert_eq!(format_number(x), debug_text(x), "{x:e}");
        }
    }

    proptest! {
        #[test]
        fn fast_numbers_match_rust_formatting_for_any_bits(bits in any::<u64>()) {
            let x = f64::from_bits(bits);
            prop_assert_eq!(format_number(x), debug_text(x));
        }

        #[test]
        fn fast_numbers_match_rust_formatting_where_halfway_ties_can_happen(
            m in (1_u64 << 52)..(1_u64 << 53),
            e in -12_i32..12,
        ) {
            let x = m as f64 * 2.0_f64.powi(e);
            prop_assert_eq!(format_number(x), debug_text(x));
        }

        #[test]
        fn fast_numbers_match_rust_formatting_for_positions(x in -1e6..1e6_f64) {
            prop_assert_eq!(format_number(x), debug_text(x));
        }

        #[test]
        fn fast_numbers_match_rust_formatting_where_ryu_differs(x in 1e-5..1e-4_f64) {
            prop_assert_eq!(format_number(x), debug_text(x));
            prop_assert_eq!(format_number(-x), debug_text(-x));
        }

        #[test]
        fn numbers_read_back_exactly(x in any::<f64>().prop_filter("finite", |x| x.is_finite())) {
            let back: f64 = format_number(x).parse().unwrap();
            prop_assert_eq!(back.to_bits(), x.to_bits());
        }
    }
}
