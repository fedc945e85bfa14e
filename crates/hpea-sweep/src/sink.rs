//! Consumers of a sweep's rows ([`crate::evaluate_into`] hands them each chunk in index
//! order): the `results.csv` writer ([`CsvSink`]), the `summary.json` accumulator
//! ([`SummarySink`]) and a plain `Vec`.

use std::collections::BTreeMap;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use hpea_iso15066::Outcome;

use crate::{io_err, Hashing, PointResult, Summary, SweepError};

/// Takes the rows of a sweep, a chunk at a time, in index order.
pub trait Sink {
    /// Takes the next rows.
    fn add(&mut self, rows: &[PointResult]) -> Result<(), SweepError>;
}

impl Sink for Vec<PointResult> {
    fn add(&mut self, rows: &[PointResult]) -> Result<(), SweepError> {
        self.extend_from_slice(rows);
        Ok(())
    }
}

/// Writes rows to a `results.csv` (a header, then one row per point, `csv`'s serialisation
/// of [`PointResult`]) and hashes what it writes (SHA-256, for the [`crate::Manifest`]).
pub struct CsvSink {
    path: PathBuf,
    writer: csv::Writer<Hashing<BufWriter<std::fs::File>>>,
}

impl CsvSink {
    /// Creates (or truncates) the file.
    pub fn create(path: &Path) -> Result<CsvSink, SweepError> {
        let file = std::fs::File::create(path).map_err(|e| io_err(path, e))?;
        Ok(CsvSink {
            path: path.to_path_buf(),
            writer: csv::Writer::from_writer(Hashing::new(BufWriter::new(file))),
        })
    }

    /// Writes one row.
    pub fn write(&mut self, row: &PointResult) -> Result<(), SweepError> {
        self.writer
            .serialize(row)
            .map_err(|e| io_err(&self.path, e))
    }

    /// Flushes and syncs the file; the SHA-256 (hex) of everything written.
    pub fn finish(self) -> Result<String, SweepError> {
        let path = self.path;
        let hashing = self
            .writer
            .into_inner()
            .map_err(|e| io_err(&path, e.into_error()))?;
        let sha = hashing.hex();
        hashing
            .inner
            .into_inner()
            .map_err(|e| io_err(&path, e.into_error()))?
            .sync_all()
            .map_err(|e| io_err(&path, e))?;
        Ok(sha)
    }
}

impl Sink for CsvSink {
    fn add(&mut self, rows: &[PointResult]) -> Result<(), SweepError> {
        rows.iter().try_for_each(|r| self.write(r))
    }
}

impl Sink for SummarySink {
    fn add(&mut self, rows: &[PointResult]) -> Result<(), SweepError> {
        rows.iter().for_each(|r| SummarySink::add(self, r));
        Ok(())
    }
}

/// The summary of a sweep's rows ([`Summary`]'s counts, worst cases, "all pass up to"
/// speeds and overall verdict), accumulated row by row; [`SummarySink::finish`] gives it.
#[derive(Debug, Default)]
pub struct SummarySink {
    summary: Summary,
    // Per group: speeds seen and whether every point at that speed passed.
    speeds: BTreeMap<String, BTreeMap<u64, bool>>,
    // The worst verdict of every row added.
    worst: Option<Outcome>,
}

impl SummarySink {
    /// Adds one row.
    pub fn add(&mut self, r: &PointResult) {
        let key = format!("{}/{}", r.actuator, r.body_region);
        let g = self.summary.groups.entry(key.clone()).or_default();
        g.points += 1;
        match r.verdict {
            Outcome::Pass => g.pass += 1,
            Outcome::Fail => g.fail += 1,
            Outcome::NotPermissible => g.not_permissible += 1,
            Outcome::Inconclusive => g.inconclusive += 1,
            Outcome::Error => g.error += 1,
        }
        self.worst = Some(self.worst.map_or(r.verdict, |w| w.worse(r.verdict)));
        if r.peak_force_n.is_some() && r.pressure_verdict.is_none() {
            self.summary.pressure_not_assessed_points += 1;
        }
        if let Some(f) = r.peak_force_n {
            g.max_peak_force_n = Some(g.max_peak_force_n.map_or(f, |m| m.max(f)));
        }
        if let Some(m) = r.margin_n {
            g.min_margin_n = Some(g.min_margin_n.map_or(m, |x| x.min(m)));
        }
        let s = self.speeds.entry(key).or_default();
        let ok = r.verdict.is_pass();
        s.entry(r.speed_m_per_s.to_bits())
            .and_modify(|v| *v &= ok)
            .or_insert(ok);
        self.summary.points += 1;
    }

    /// The summary of every row added (its manifest, shards and limits still to be set).
    pub fn finish(mut self) -> Summary {
        for (key, speeds) in &self.speeds {
            let mut sorted: Vec<(f64, bool)> = speeds
                .iter()
                .map(|(b, ok)| (f64::from_bits(*b), *ok))
                .collect();
            sorted.sort_by(|a, b| a.0.total_cmp(&b.0));
            // The fastest speed below which every tested speed passed.
            let mut best = None;
            for (v, ok) in sorted {
                if ok {
                    best = Some(v);
                } else {
                    break;
                }
            }
            if let Some(g) = self.summary.groups.get_mut(key) {
                g.max_all_pass_speed_m_per_s = best;
            }
        }
        // The worst verdict of every point (the one rule of `Outcome`); no points at all is
        // not a pass.
        self.summary.overall_verdict = self.worst.unwrap_or(Outcome::Inconclusive);
        self.summary
    }
}
