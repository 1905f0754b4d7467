//! The per-tick CSV of a run.

use compliance_sim::Sample;

/// Column headers, fixed: tools downstream read them by name.
pub const HEADERS: [&str; 16] = [
    "t_s",
    "x_mm",
    "y_mm",
    "z_mm",
    "phi_rad",
    "theta_rad",
    "psi_rad",
    "fx_true_n",
    "fy_true_n",
    "fz_true_n",
    "fx_est_n",
    "fy_est_n",
    "fz_est_n",
    "k_model_n_per_mm",
    "k_realized_true_n_per_mm",
    "k_realized_est_n_per_mm",
];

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
        out.write_record(HEADERS)?;
        Ok(Self {
            out,
            row: Vec::with_capacity(HEADERS.len()),
        })
    }

    /// Appends one sample's row.
    pub fn push(&mut self, s: &Sample) -> anyhow::Result<()> {
        let row = &mut self.row;
        row.clear();
        row.push(format!("{:.3}", s.t_s));
        for k in 0..3 {
            row.push(format!("{:.6}", s.pose[k] * 1e3));
        }
        for k in 3..6 {
            row.push(format!("{:.8}", s.pose[k]));
        }
        for v in s.force_true_n.iter().chain(s.force_est_n.iter()) {
            row.push(format!("{v:.6}"));
        }
        for v in [
            s.k_model_n_per_mm,
            s.k_realized_true_n_per_mm,
            s.k_realized_est_n_per_mm,
        ] {
            row.push(if v.is_finite() {
                format!("{v:.6}")
            } else {
                "NaN".into()
            });
        }
        self.out.write_record(&*row)?;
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
