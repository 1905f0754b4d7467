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

/// Writes samples as CSV into `w` (one row per control tick).
pub fn write_samples<W: std::io::Write>(w: W, samples: &[Sample]) -> anyhow::Result<()> {
    let mut out = csv::Writer::from_writer(w);
    out.write_record(HEADERS)?;
    let mut row: Vec<String> = Vec::with_capacity(HEADERS.len());
    for s in samples {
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
        out.write_record(&row)?;
    }
    out.flush()?;
    Ok(())
}
