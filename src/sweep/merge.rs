//! `sweep-merge`: the shards' directories (`sweep --shard I/N`, each with its `sweep.json` and `sweep.csv`)
//! joined into one sweep's files. Every shard must record the same sweep (format, program, scenario and its
//! hash, duration, parameters, metrics), each of 1..N exactly once, and hold exactly its own rows; the merged
//! `sweep.csv` is the rows in grid order, byte for byte what one unsharded run writes (its numbers are written in
//! the shortest form that reads back exactly, so reading and writing a row again gives the same text).

use super::{PointResult, SweepError, SweepOutcome, SweepRecord, SweepSpec, csv_header, parse_csv_row};
use std::path::{Path, PathBuf};

/// The largest `sweep.json` read (a record of 6 axes of 1000 values is about 150 kB).
pub const MAX_JSON_BYTES: u64 = 4 << 20;
/// The largest `sweep.csv` read (10,000 rows of a few hundred characters).
pub const MAX_CSV_BYTES: u64 = 64 << 20;
/// The most shard directories one merge takes.
pub const MAX_SHARDS: usize = super::spec::MAX_POINTS;

fn merge_err(dir: &Path, message: impl Into<String>) -> SweepError {
    SweepError::Merge {
        dir: dir.display().to_string(),
        message: message.into(),
    }
}

/// A regular file of at most `limit` bytes, as UTF-8.
fn read_capped(dir: &Path, name: &str, limit: u64) -> Result<String, SweepError> {
    let path = dir.join(name);
    let meta = std::fs::metadata(&path).map_err(|e| merge_err(dir, format!("{name}: cannot read: {e}")))?;
    if !meta.is_file() {
        return Err(merge_err(dir, format!("{name} is not a regular file")));
    }
    if meta.len() > limit {
        return Err(merge_err(
            dir,
            format!("{name} is {} bytes, more than the limit of {limit}", meta.len()),
        ));
    }
    let bytes = std::fs::read(&path).map_err(|e| merge_err(dir, format!("{name}: cannot read: {e}")))?;
    String::from_utf8(bytes).map_err(|_| merge_err(dir, format!("{name} is not UTF-8")))
}

/// One shard directory read and checked on its own.
struct ShardDir {
    dir: PathBuf,
    record: SweepRecord,
    /// Its rows as read.
    rows: Vec<PointResult>,
}

fn read_shard(dir: &Path) -> Result<ShardDir, SweepError> {
    let json = read_capped(dir, "sweep.json", MAX_JSON_BYTES)?;
    let record: SweepRecord =
        serde_json::from_str(&json).map_err(|e| merge_err(dir, format!("sweep.json: not a sweep record: {e}")))?;
    if record.format != super::FORMAT {
        return Err(merge_err(
            dir,
            format!(
                "sweep.json: format `{}`, this program reads `{}`",
                record.format,
                super::FORMAT
            ),
        ));
    }
    let Some(shard) = record.shard else {
        return Err(merge_err(
            dir,
            "not a shard (its sweep.json has no shard: it is a whole sweep already)",
        ));
    };
    let spec = SweepSpec::from_record(&record).map_err(|e| merge_err(dir, format!("sweep.json: {e}")))?;
    if spec.grid.len() != record.points || spec.columns() != record.columns {
        return Err(merge_err(
            dir,
            "sweep.json: its points or columns do not match its parameters",
        ));
    }
    if shard.index == 0 || shard.index > shard.count || shard.count > spec.grid.len() {
        return Err(merge_err(
            dir,
            format!("sweep.json: shard {shard} of a {}-point grid", spec.grid.len()),
        ));
    }
    let csv = read_capped(dir, "sweep.csv", MAX_CSV_BYTES)?;
    let header = csv_header(&spec);
    let Some(body) = csv.strip_prefix(header.as_str()) else {
        return Err(merge_err(
            dir,
            format!("sweep.csv: the header is not `{}`", header.trim_end()),
        ));
    };
    let mut rows: Vec<PointResult> = Vec::new();
    let mut expected = shard.indices(spec.grid.len());
    for (n, line) in body.split_inclusive('\n').enumerate() {
        let Some(text) = line.strip_suffix('\n') else {
            return Err(merge_err(
                dir,
                format!("sweep.csv: line {} is cut short (no newline)", n + 2),
            ));
        };
        let row = parse_csv_row(text, &spec).map_err(|e| merge_err(dir, format!("sweep.csv line {}: {e}", n + 2)))?;
        match expected.next() {
            Some(i) if i == row.index => {}
            Some(i) => {
                return Err(merge_err(
                    dir,
                    format!(
                        "sweep.csv line {}: point {}, expected point {i} (shard {shard} holds points {}, {}, …)",
                        n + 2,
                        row.index,
                        shard.index - 1,
                        shard.index - 1 + shard.count
                    ),
                ));
            }
            None => {
                return Err(merge_err(
                    dir,
                    format!(
                        "sweep.csv line {}: point {}, more rows than shard {shard} has",
                        n + 2,
                        row.index
                    ),
                ));
            }
        }
        rows.push(row);
    }
    if let Some(i) = expected.next() {
        return Err(merge_err(
            dir,
            format!(
                "sweep.csv: point {i} is missing (the shard stops after {} rows)",
                rows.len()
            ),
        ));
    }
    Ok(ShardDir {
        dir: dir.to_path_buf(),
        record,
        rows,
    })
}

/// The first field in which two records differ (the shard apart).
fn difference(a: &SweepRecord, b: &SweepRecord) -> Option<String> {
    let field = |name: &str, x: &dyn std::fmt::Debug, y: &dyn std::fmt::Debug| {
        Some(format!("{name} is {y:?}, the first shard's is {x:?}"))
    };
    if a.format != b.format {
        return field("format", &a.format, &b.format);
    }
    if a.program != b.program {
        return field("program", &a.program, &b.program);
    }
    if a.scenario != b.scenario {
        return field("scenario", &a.scenario, &b.scenario);
    }
    if a.scenario_sha256 != b.scenario_sha256 {
        return field(
            "scenario_sha256 (another scenario file)",
            &a.scenario_sha256,
            &b.scenario_sha256,
        );
    }
    if a.duration_s != b.duration_s {
        return field("duration_s", &a.duration_s, &b.duration_s);
    }
    let specs = |r: &SweepRecord| r.vary.iter().map(|v| v.spec.clone()).collect::<Vec<_>>();
    if specs(a) != specs(b) {
        return field("vary", &specs(a), &specs(b));
    }
    if a.metrics != b.metrics {
        return field("metrics", &a.metrics, &b.metrics);
    }
    let count = |r: &SweepRecord| r.shard.map(|s| s.count);
    if count(a) != count(b) {
        return field("the shard count", &count(a), &count(b));
    }
    if a.scenario_source != b.scenario_source {
        return field("scenario_source", &a.scenario_source, &b.scenario_source);
    }
    None
}

/// Check `dirs` are the N shards of one sweep and write the whole sweep into `out` (which must not be one of
/// them): `sweep.json` (without a shard), `sweep.csv`, the heatmaps, the manifest.
pub fn merge_to_dir(dirs: &[PathBuf], out: &Path) -> Result<SweepOutcome, SweepError> {
    if dirs.is_empty() {
        return Err(SweepError::Spec("sweep-merge: name the shards' directories".into()));
    }
    if dirs.len() > MAX_SHARDS {
        return Err(SweepError::Spec(format!(
            "sweep-merge: {} directories, more than the limit of {MAX_SHARDS}",
            dirs.len()
        )));
    }
    let out_real = std::fs::canonicalize(out).ok();
    let mut shards = Vec::with_capacity(dirs.len());
    for dir in dirs {
        if out_real.is_some() && std::fs::canonicalize(dir).ok() == out_real {
            return Err(merge_err(dir, "is also --out: write the merged sweep elsewhere"));
        }
        shards.push(read_shard(dir)?);
    }
    // the shards in order of their index: each once, all of them
    shards.sort_by_key(|s| s.record.shard.map_or(0, |s| s.index));
    let first = &shards[0];
    for s in &shards[1..] {
        if let Some(d) = difference(&first.record, &s.record) {
            return Err(merge_err(
                &s.dir,
                format!("not a shard of the same sweep as {}: {d}", first.dir.display()),
            ));
        }
    }
    for w in shards.windows(2) {
        if w[0].record.shard == w[1].record.shard {
            return Err(merge_err(
                &w[1].dir,
                format!(
                    "is shard {} as {} is (a shard given twice)",
                    w[1].record.shard.map_or(String::new(), |s| s.to_string()),
                    w[0].dir.display()
                ),
            ));
        }
    }
    let count = first.record.shard.map_or(0, |s| s.count);
    if shards.len() != count {
        let have: Vec<usize> = shards.iter().filter_map(|s| s.record.shard.map(|s| s.index)).collect();
        let missing: Vec<String> = (1..=count)
            .filter(|i| !have.contains(i))
            .map(|i| format!("{i}/{count}"))
            .collect();
        return Err(merge_err(
            &first.dir,
            format!("its sweep has {count} shards; missing: {}", missing.join(", ")),
        ));
    }
    let spec = SweepSpec::from_record(&first.record).map_err(|e| merge_err(&first.dir, e))?;
    let mut record = first.record.clone();
    record.shard = None;
    let out_dir = crate::output::OutputDir::open(out)?;
    // grid order: shard k holds k − 1, k − 1 + N, …, so point i is row i / N of shard i mod N
    let total = spec.grid.len();
    let rows: Vec<PointResult> = (0..total).map(|i| shards[i % count].rows[i / count].clone()).collect();
    // written by the same function as an unsharded run's; each number re-reads exactly and so writes back the
    // same text
    super::write_outputs(out_dir, &record, &spec, &rows)
}
