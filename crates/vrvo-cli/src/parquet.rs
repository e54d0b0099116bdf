//! The trajectory as Parquet (cargo feature `parquet`): the columns of the trajectory CSV, typed.

use std::path::Path;
use std::sync::Arc;

use parquet::basic::{Compression, LogicalType, Repetition, Type as PhysicalType};
use parquet::data_type::{DoubleType, Int64Type};
use parquet::errors::ParquetError;
use parquet::file::properties::WriterProperties;
use parquet::file::writer::SerializedFileWriter;
use parquet::schema::types::Type;

use crate::atomic::AtomicFile;
use crate::error::OutputError;
use crate::recording::Frame;
use crate::tables::TRAJECTORY_HEADER;

/// Rows per row group of [`TrajectoryParquetWriter`]: the rows it buffers before writing them
/// (64 bytes a row, about 8 MB), so the memory it holds does not grow with the run. A group of
/// 2^20 rows added 61 MB to the peak of a 2,000-agent run (`docs/performance.md`).
pub const PARQUET_ROW_GROUP_ROWS: usize = 1 << 17;

/// The trajectory of a run as Parquet, written while the run goes, as [`crate::TrajectoryCsvWriter`]
/// writes the CSV: one [`write_frame`](Self::write_frame) per frame, then
/// [`finish`](Self::finish), which renames the temporary file into place.
///
/// The columns are those of the CSV, `step, time, agent, x, y, vx, vy, heading`, one row per agent
/// per frame in the same order: `step` and `agent` unsigned 64-bit integers, `time` (s), `x`, `y`
/// (m), `vx`, `vy` (m/s), `heading` (rad) doubles, exact (the CSV rounds the time to 4 decimals). Rows go out in row
/// groups of [`PARQUET_ROW_GROUP_ROWS`], Snappy-compressed.
pub struct TrajectoryParquetWriter {
    writer: SerializedFileWriter<AtomicFile>,
    path: std::path::PathBuf,
    columns: Columns,
}

/// The buffered rows of the open row group, a vector per column.
#[derive(Default)]
struct Columns {
    step: Vec<i64>,
    time: Vec<f64>,
    agent: Vec<i64>,
    x: Vec<f64>,
    y: Vec<f64>,
    vx: Vec<f64>,
    vy: Vec<f64>,
    heading: Vec<f64>,
}

impl Columns {
    fn clear(&mut self) {
        let Columns {
            step,
            time,
            agent,
            x,
            y,
            vx,
            vy,
            heading,
        } = self;
        step.clear();
        agent.clear();
        for v in [time, x, y, vx, vy, heading] {
            v.clear();
        }
    }
}

/// The file's schema: the CSV's header as columns.
fn schema() -> Result<Type, ParquetError> {
    let [step, time, agent, x, y, vx, vy, heading] = TRAJECTORY_HEADER;
    let unsigned = |name: &str| {
        Type::primitive_type_builder(name, PhysicalType::INT64)
            .with_repetition(Repetition::REQUIRED)
            .with_logical_type(Some(LogicalType::integer(64, false)))
            .build()
    };
    let double = |name: &str| {
        Type::primitive_type_builder(name, PhysicalType::DOUBLE)
            .with_repetition(Repetition::REQUIRED)
            .build()
    };
    let fields = [
        unsigned(step)?,
        double(time)?,
        unsigned(agent)?,
        double(x)?,
        double(y)?,
        double(vx)?,
        double(vy)?,
        double(heading)?,
    ];
    Type::group_type_builder("trajectory")
        .with_fields(fields.into_iter().map(Arc::new).collect())
        .build()
}

impl TrajectoryParquetWriter {
    /// Creates the temporary file for `path` and starts the file. The directory must exist.
    ///
    /// # Errors
    /// An I/O or Parquet error naming `path`.
    pub fn create(path: impl AsRef<Path>) -> Result<Self, OutputError> {
        let path = path.as_ref().to_owned();
        let file = AtomicFile::create(&path)?;
        let fail = |source| OutputError::Parquet {
            path: path.clone(),
            source,
        };
        let properties = WriterProperties::builder()
            .set_compression(Compression::SNAPPY)
            .set_max_row_group_row_count(Some(PARQUET_ROW_GROUP_ROWS))
            .build();
        let writer =
            SerializedFileWriter::new(file, Arc::new(schema().map_err(fail)?), properties.into())
                .map_err(fail)?;
        Ok(TrajectoryParquetWriter {
            writer,
            path,
            columns: Columns::default(),
        })
    }

    /// Adds one row per agent of `frame`, in the frame's order; writes a row group when
    /// [`PARQUET_ROW_GROUP_ROWS`] rows are buffered.
    ///
    /// # Errors
    /// An I/O or Parquet error naming the file.
    pub fn write_frame(&mut self, frame: &Frame) -> Result<(), OutputError> {
        for state in &frame.agents {
            let c = &mut self.columns;
            // Steps and ids are far below 2^63: the cast keeps their bits, read back unsigned.
            c.step.push(frame.step as i64);
            c.time.push(frame.time);
            c.agent.push(state.id as i64);
            c.x.push(state.position.x);
            c.y.push(state.position.y);
            c.vx.push(state.velocity.x);
            c.vy.push(state.velocity.y);
            c.heading.push(state.heading);
            if c.step.len() >= PARQUET_ROW_GROUP_ROWS {
                self.write_row_group()?;
            }
        }
        Ok(())
    }

    /// Writes the buffered rows as one row group.
    fn write_row_group(&mut self) -> Result<(), OutputError> {
        if self.columns.step.is_empty() {
            return Ok(());
        }
        let c = &mut self.columns;
        let result = (|| {
            let mut group = self.writer.next_row_group()?;
            write_column::<Int64Type>(&mut group, &c.step)?;
            write_column::<DoubleType>(&mut group, &c.time)?;
            write_column::<Int64Type>(&mut group, &c.agent)?;
            for doubles in [&c.x, &c.y, &c.vx, &c.vy, &c.heading] {
                write_column::<DoubleType>(&mut group, doubles)?;
            }
            group.close().map(|_| ())
        })();
        c.clear();
        result.map_err(|source| OutputError::Parquet {
            path: self.path.clone(),
            source,
        })
    }

    /// Writes the last row group and the footer, then flushes, syncs and renames the file into
    /// place.
    ///
    /// # Errors
    /// An I/O or Parquet error naming the file.
    pub fn finish(mut self) -> Result<(), OutputError> {
        self.write_row_group()?;
        let file = self
            .writer
            .into_inner()
            .map_err(|source| OutputError::Parquet {
                path: self.path.clone(),
                source,
            })?;
        file.commit()
    }
}

/// Writes `values` as the next column of `group`, whose type must be `T`.
fn write_column<T: parquet::data_type::DataType>(
    group: &mut parquet::file::writer::SerializedRowGroupWriter<'_, AtomicFile>,
    values: &[T::T],
) -> Result<(), ParquetError> {
    let mut column = group.next_column()?.ok_or_else(|| {
        ParquetError::General("the trajectory schema has fewer columns than are written".into())
    })?;
    column.typed::<T>().write_batch(values, None, None)?;
    column.close()
}
