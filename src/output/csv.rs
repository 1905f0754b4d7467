//! The per-tick CSV of a run (columns and their text form: `compliance_sim::run::columns`).

use compliance_sim::{Sample, run::columns};

/// A CSV being written one row at a time (a long run streams its samples
/// here instead of holding them).
pub struct CsvSink<W: std::io::Write> {
    out: csv::Writer<W>,
    row: Vec<String>,
}

impl<W: std::io::Write> CsvSink<W> {
    /// Starts the CSV in `w` with its header row.
    pub fn new(w: W) -> anyhow::Result<Self> {
        let mut out = csv::Writer::from_writer(w);
        out.write_record(columns::COLUMNS)?;
        Ok(Self {
            out,
            row: Vec::with_capacity(columns::COLUMNS.len()),
        })
    }

    /// Appends one sample's row.
    pub fn push(&mut self, s: &Sample) -> anyhow::Result<()> {
        columns::format_row(s, &mut self.row);
        self.out.write_record(&self.row)?;
        Ok(())
    }

    /// Flushes what is buffered.
    pub fn finish(mut self) -> anyhow::Result<()> {
        self.out.flush()?;
        Ok(())
    }
}

/// Writes samples as CSV into `w` (one row per control tick).
pub fn write_samples<W: std::io::Write>(w: W, samples: &[Sample]) -> anyhow::Result<()> {
    let mut sink = CsvSink::new(w)?;
    for s in samples {
        sink.push(s)?;
    }
    sink.finish()
}
