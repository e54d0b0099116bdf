//! `--format parquet` (cargo feature `parquet`): `trajectory.parquet`, read back with the parquet
//! crate, holds exactly the rows of `trajectory.csv`.
//!
//! `cargo test -p vrvo-cli --features parquet --test parquet`
#![cfg(feature = "parquet")]
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

use parquet::file::reader::{FileReader, SerializedFileReader};
use parquet::record::RowAccessor;
use vrvo_cli::{
    format_number, format_time, DVec2, Frame, TrajectoryCsvWriter, TrajectoryParquetWriter,
    PARQUET_ROW_GROUP_ROWS,
};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn vrvo(args: &[&str]) {
    let o = Command::new(env!("CARGO_BIN_EXE_vrvo"))
        .args(args)
        .current_dir(root())
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

/// The rows of a trajectory.parquet as the CSV writes them (`step,time,agent,x,y,vx,vy,heading`).
fn parquet_rows_as_csv(path: &Path) -> Vec<String> {
    let reader = SerializedFileReader::new(std::fs::File::open(path).unwrap()).unwrap();
    let names: Vec<String> = reader
        .metadata()
        .file_metadata()
        .schema_descr()
        .columns()
        .iter()
        .map(|c| c.name().to_owned())
        .collect();
    assert_eq!(names, vrvo_cli::TRAJECTORY_HEADER);
    reader
        .into_iter()
        .map(|row| {
            let row = row.unwrap();
            let mut fields = vec![
                row.get_ulong(0).unwrap().to_string(),
                format_time(row.get_double(1).unwrap()),
                row.get_ulong(2).unwrap().to_string(),
            ];
            fields.extend((3..8).map(|k| format_number(row.get_double(k).unwrap())));
            fields.join(",")
        })
        .collect()
}

fn csv_rows(path: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("step,time,agent,x,y,vx,vy,heading"));
    lines.map(str::to_owned).collect()
}

#[test]
fn parquet_trajectory_of_a_run_has_the_rows_of_its_csv() {
    let dir = common::fresh_dir("parquet-run");
    for every in ["1", "7"] {
        let csv_dir = dir.join(format!("csv-{every}"));
        let parquet_dir = dir.join(format!("parquet-{every}"));
        // 200 agents with random starts and goals between walls.
        let scenario = "scenarios/crowd/random-swap-200.toml";
        let common = ["--max-steps", "60", "--record-every", every, "--quiet"];
        vrvo(
            &[
                &["run", scenario, "--out", csv_dir.to_str().unwrap()],
                &common[..],
            ]
            .concat(),
        );
        // A stale CSV in the Parquet run's directory is removed, so it cannot be taken for its.
        std::fs::create_dir_all(&parquet_dir).unwrap();
        std::fs::write(parquet_dir.join("trajectory.csv"), "stale").unwrap();
        vrvo(
            &[
                &[
                    "run",
                    scenario,
                    "--format",
                    "parquet",
                    "--out",
                    parquet_dir.to_str().unwrap(),
                ],
                &common[..],
            ]
            .concat(),
        );
        assert!(!parquet_dir.join("trajectory.csv").exists());
        let expected = csv_rows(&csv_dir.join("trajectory.csv"));
        assert!(expected.len() > 200, "{} rows", expected.len());
        assert_eq!(
            parquet_rows_as_csv(&parquet_dir.join("trajectory.parquet")),
            expected,
            "--record-every {every}"
        );
        // Everything else is the same run.
        for file in ["events.csv", "plot.svg", "replay.html"] {
            assert_eq!(
                std::fs::read(csv_dir.join(file)).unwrap(),
                std::fs::read(parquet_dir.join(file)).unwrap(),
                "{file}"
            );
        }
    }
}

#[test]
fn parquet_writer_splits_long_runs_into_row_groups_and_keeps_every_row() {
    let dir = common::fresh_dir("parquet-groups");
    let agents = 1000;
    let frames = PARQUET_ROW_GROUP_ROWS / agents + 50;
    let mut parquet = TrajectoryParquetWriter::create(dir.join("t.parquet")).unwrap();
    let mut csv = TrajectoryCsvWriter::create(dir.join("t.csv")).unwrap();
    for step in 0..frames as u64 {
        let frame = Frame {
            step,
            time: step as f64 * 0.1,
            agents: (0..agents)
                .map(|id| {
                    let s = step as f64;
                    common::at(
                        id,
                        DVec2::new(id as f64 * 0.3 + s * 1e-3, (s * 0.7).sin() / 3.0),
                        DVec2::new(1e-5 * id as f64, -1.0 / (1.0 + s)),
                    )
                })
                .collect(),
            moving_obstacles: vec![],
        };
        parquet.write_frame(&frame).unwrap();
        csv.write_frame(&frame).unwrap();
    }
    parquet.finish().unwrap();
    csv.finish().unwrap();
    let path = dir.join("t.parquet");
    let groups = SerializedFileReader::new(std::fs::File::open(&path).unwrap())
        .unwrap()
        .metadata()
        .num_row_groups();
    assert_eq!(groups, 2);
    assert_eq!(parquet_rows_as_csv(&path), csv_rows(&dir.join("t.csv")));
    // Only the two files: the temporary ones were renamed into place.
    assert_eq!(common::file_names(&dir), ["t.csv", "t.parquet"]);
}
