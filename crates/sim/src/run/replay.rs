//! Reading a logged run back: the per-tick CSV that `experiment` and the
//! app's export write (columns of [`crate::run::columns`]) into a [`Timeline`]
//! that redraws any instant as the live run drew it.
//!
//! Columns are read by name. The header must start with today's
//! [`COLUMNS`] in order; further columns (appended by later versions) are
//! allowed and ignored. A file that is not ours, a truncated row or a bad
//! number is an error naming the file and the line. What the CSV does not
//! hold is rebuilt from the scenario: the legs (inverse kinematics of the
//! logged pose), the field grid at the logged pose, the operator's target
//! (the scenario's motion at the logged time) and the trail (logged poses);
//! pressures and valve commands are not logged and replay as zero.

use std::path::{Path, PathBuf};

use crate::run::columns::COLUMNS;
use crate::run::simulation::{Channels, Sample, Simulation, grid_offset_bucket, target_world_m};
use crate::run::timeline::Timeline;
use crate::scenario::Scenario;

/// Columns that may be `NaN` in a valid log (a realised stiffness is
/// undefined while the displacement is too small to tell).
const MAY_BE_NAN: [&str; 2] = ["k_realized_true_n_per_mm", "k_realized_est_n_per_mm"];

/// Largest logged run read back (bytes): about 3.5 hours of fig7 at its
/// 10 ms period; the rows are held in memory while it is shown.
pub const MAX_REPLAY_BYTES: u64 = 256 << 20;

/// Why a logged run cannot be read.
#[derive(Debug, thiserror::Error)]
pub enum ReplayError {
    /// The file cannot be opened or read.
    #[error("{path}: cannot read: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// The file is not a run CSV of this program, or a row is bad.
    #[error("{path}: line {line}: {reason}")]
    Bad {
        /// The file.
        path: PathBuf,
        /// 1-based line in the file.
        line: u64,
        /// What is wrong.
        reason: String,
    },
    /// The scenario to draw it with cannot be found or loaded.
    #[error("{path}: {reason}")]
    Scenario {
        /// The log.
        path: PathBuf,
        /// Why.
        reason: String,
    },
}

/// The scenario a log at `path` is drawn with: `scenario` (a built-in name
/// or TOML path) when given, else the built-in named like the file
/// (`experiment` writes `fig7.csv` for `fig7`).
pub fn scenario_for(path: &Path, scenario: Option<&str>) -> Result<Scenario, ReplayError> {
    let err = |reason: String| ReplayError::Scenario {
        path: path.to_path_buf(),
        reason,
    };
    match scenario {
        Some(name) => Scenario::load(name).map_err(|e| err(e.to_string())),
        None => {
            let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or("");
            if Scenario::built_in_names().contains(&stem) {
                Scenario::load(stem).map_err(|e| err(e.to_string()))
            } else {
                Err(err(format!(
                    "'{stem}' is not a built-in scenario; name the scenario the run was made \
                     with (--scenario NAME or FILE.toml)"
                )))
            }
        }
    }
}

/// A logged run: its scenario and every row as a timeline.
#[derive(Debug, Clone)]
pub struct LoggedRun {
    /// The file it was read from.
    pub path: PathBuf,
    /// The scenario it is drawn with (device, field, operator).
    pub scenario: Scenario,
    /// Every row, as stored ticks.
    pub timeline: Timeline,
}

impl LoggedRun {
    /// Reads `path`, drawn with `scenario`.
    pub fn load(path: &Path, scenario: Scenario) -> Result<Self, ReplayError> {
        let file =
            crate::input::open_bounded(path, MAX_REPLAY_BYTES).map_err(|e| ReplayError::Io {
                path: path.to_path_buf(),
                source: match e {
                    crate::input::ReadError::Io(e) => e,
                    e => std::io::Error::other(e.to_string()),
                },
            })?;
        Self::read(std::io::BufReader::new(file), path, scenario)
    }

    /// Reads a run CSV from `r` (`path` names it in errors).
    pub fn read(
        r: impl std::io::Read,
        path: &Path,
        scenario: Scenario,
    ) -> Result<Self, ReplayError> {
        let bad = |line: u64, reason: String| ReplayError::Bad {
            path: path.to_path_buf(),
            line,
            reason,
        };
        let mut reader = csv::ReaderBuilder::new()
            .has_headers(true)
            .flexible(true)
            .from_reader(r);
        let header = reader
            .headers()
            .map_err(|e| bad(1, format!("not a readable CSV ({e})")))?
            .clone();
        check_header(&header).map_err(|reason| bad(1, reason))?;
        let mut sim = Simulation::new(scenario.clone());
        let mut operator = sim.operator.clone();
        let mut timeline = Timeline::new(&sim, usize::MAX);
        let (ua, va) = scenario.field_plane.axes();
        let out_axis = 3 - ua.index() - va.index();
        let mut record = csv::StringRecord::new();
        let mut last_t = f64::NEG_INFINITY;
        loop {
            let line = reader.position().line();
            match reader.read_record(&mut record) {
                Ok(false) => break,
                Ok(true) => {}
                Err(e) => return Err(bad(line, format!("not a readable CSV row ({e})"))),
            }
            let line = record.position().map_or(line, |p| p.line());
            let sample = parse_row(&header, &record).map_err(|reason| bad(line, reason))?;
            check_row(&sim, &sample).map_err(|reason| bad(line, reason))?;
            if !(sample.t_s > last_t) {
                return Err(bad(
                    line,
                    format!(
                        "t_s = {} does not come after the previous row's {last_t}",
                        sample.t_s
                    ),
                ));
            }
            last_t = sample.t_s;
            operator.advance(sample.t_s);
            let target = target_world_m(&sim.geometry, &operator, sample.t_s);
            let offset = sample.pose[out_axis];
            let key = (sim.field_grid_key().0, grid_offset_bucket(offset));
            // Pressures and valves as logged (deviations from the operating
            // pressure, as the live run keeps them; a dropped-out reading as 0).
            let p0_kpa = scenario.plant.operating_pressure_pa * 1e-3;
            let c = sample.channels;
            let dev = |kpa: f32| {
                if kpa.is_finite() {
                    ((kpa as f64 - p0_kpa) * 1e3) as f32
                } else {
                    0.0
                }
            };
            let pressures = std::array::from_fn(|i| [dev(c.p1_abs_kpa[i]), dev(c.p2_abs_kpa[i])]);
            timeline.push(sample, pressures, c.u_v, target, Vec::new(), key, || {
                sim.field_grid_at(offset)
            });
        }
        if timeline.is_empty() {
            return Err(bad(
                reader.position().line(),
                "no rows after the header".into(),
            ));
        }
        Ok(Self {
            path: path.to_path_buf(),
            scenario,
            timeline,
        })
    }

    /// Reads `path` with the scenario [`scenario_for`] finds.
    pub fn open(path: &Path, scenario: Option<&str>) -> Result<Self, ReplayError> {
        let scenario = scenario_for(path, scenario)?;
        Self::load(path, scenario)
    }

    /// The logged time span `[first, last]` (s).
    pub fn span_s(&self) -> (f64, f64) {
        self.timeline.span_s().unwrap_or((0.0, 0.0))
    }

    /// The snapshot of the row nearest to `t_s`.
    pub fn snapshot_at(&self, t_s: f64) -> Option<crate::run::snapshot::Snapshot> {
        self.timeline.snapshot(self.timeline.index_at(t_s)?)
    }
}

/// How far (m) a logged leg may lie beyond its stroke (rounding, the
/// plant's calibration error); beyond it the pose is not the device's.
const STROKE_MARGIN_M: f64 = 1e-3;

/// A logged row must be one the scenario's device could have made: its
/// pose within the legs' stroke, its model stiffness the scenario's field
/// at that pose (a log drawn with another scenario's field is refused).
fn check_row(sim: &Simulation, s: &Sample) -> Result<(), String> {
    let p = s.pose;
    let shown = || {
        format!(
            "({} mm, {} mm, {} mm, {} rad, {} rad, {} rad)",
            crate::text::num(p[0] * 1e3),
            crate::text::num(p[1] * 1e3),
            crate::text::num(p[2] * 1e3),
            crate::text::num(p[3]),
            crate::text::num(p[4]),
            crate::text::num(p[5])
        )
    };
    if p[3..].iter().any(|a| a.abs() > std::f64::consts::FRAC_PI_2) {
        return Err(format!(
            "the logged pose {} turns beyond 90 degrees: no pose of this device",
            shown()
        ));
    }
    let h = crate::device::kinematics::Hand::new(p[0], p[1], p[2], p[3], p[4], p[5]);
    let links = sim.geometry.inverse_unchecked(&h);
    let (lo, hi) = (sim.geometry.stroke_min_m, sim.geometry.stroke_max_m);
    let outside = links
        .iter()
        .any(|d| !d.is_finite() || *d < lo - STROKE_MARGIN_M || *d > hi + STROKE_MARGIN_M);
    if outside {
        return Err(format!(
            "the logged pose {} puts a leg outside the stroke [{}, {}] mm of the scenario's device",
            shown(),
            crate::text::num(lo * 1e3),
            crate::text::num(hi * 1e3)
        ));
    }
    let axis = sim.scenario.displayed_axis;
    let k = sim
        .scenario
        .field
        .felt_at(axis, &nalgebra::Vector3::new(p[0], p[1], p[2]));
    let k = if axis.is_translation() { k * 1e-3 } else { k };
    if (s.k_model_n_per_mm - k).abs() > 1e-4 + 1e-3 * k.abs() {
        return Err(format!(
            "k_model_n_per_mm = {} but the scenario's field gives {} at this pose: the run \
             was made with another scenario (name it with --scenario)",
            crate::text::num(s.k_model_n_per_mm),
            crate::text::num(k)
        ));
    }
    Ok(())
}

/// Columns a run CSV must start with, in order: the 16 every version of the
/// program wrote. Columns appended later (the torques) are read by name
/// where the file has them.
const REQUIRED_COLUMNS: usize = 16;

/// Checks that the header starts with the first [`REQUIRED_COLUMNS`] of
/// [`COLUMNS`] in order.
fn check_header(header: &csv::StringRecord) -> Result<(), String> {
    for (k, want) in COLUMNS.iter().take(REQUIRED_COLUMNS).enumerate() {
        match header.get(k) {
            Some(got) if got.trim() == *want => {}
            Some(got) => {
                return Err(format!(
                    "not a compliance-display run CSV: column {} is '{got}', expected '{want}' \
                     (the header must start with {})",
                    k + 1,
                    COLUMNS.join(",")
                ));
            }
            None => {
                return Err(format!(
                    "not a compliance-display run CSV: {} columns, expected at least {} ({})",
                    header.len(),
                    REQUIRED_COLUMNS,
                    COLUMNS[..REQUIRED_COLUMNS].join(",")
                ));
            }
        }
    }
    Ok(())
}

/// One row's sample, its values read by column name.
fn parse_row(header: &csv::StringRecord, record: &csv::StringRecord) -> Result<Sample, String> {
    if record.len() < header.len() {
        return Err(format!(
            "{} values, expected {} (truncated?)",
            record.len(),
            header.len()
        ));
    }
    let position = |name: &str| header.iter().position(|c| c.trim() == name);
    let get = |name: &str| -> Result<f64, String> {
        let k = position(name).ok_or_else(|| format!("no column {name}"))?;
        let text = record.get(k).unwrap_or("").trim();
        let v: f64 = text.parse().map_err(|_| {
            format!(
                "{name} = '{}' is not a number",
                crate::text::quoted(text, 40)
            )
        })?;
        let allowed_nan = v.is_nan() && MAY_BE_NAN.contains(&name);
        if !(v.is_finite() || allowed_nan) {
            return Err(format!(
                "{name} = {}: must be a finite number",
                crate::text::quoted(text, 40)
            ));
        }
        Ok(v)
    };
    let mm = |name: &str| get(name).map(|v| v * 1e-3);
    // Pressures and valve commands, per leg: zero in a CSV written before
    // they were logged; a pressure may be NaN (a dropped-out sensor).
    let channel = |prefix: &str| -> Result<[f32; 6], String> {
        let mut out = [0.0f32; 6];
        for (leg, o) in out.iter_mut().enumerate() {
            let name = format!("{prefix}_{}", leg + 1);
            let Some(k) = position(&name) else {
                continue;
            };
            let text = record.get(k).unwrap_or("").trim();
            let v: f64 = text.parse().map_err(|_| {
                format!(
                    "{name} = '{}' is not a number",
                    crate::text::quoted(text, 40)
                )
            })?;
            if !(v.is_finite() || (v.is_nan() && prefix != "u_v")) || v.abs() > 1e4 {
                return Err(format!(
                    "{name} = {}: out of range",
                    crate::text::quoted(text, 40)
                ));
            }
            *o = v as f32;
        }
        Ok(out)
    };
    // Torques: zero in a CSV written before they were logged.
    let optional = |names: [&str; 3]| -> Result<[f64; 3], String> {
        let mut out = [0.0; 3];
        for (o, name) in out.iter_mut().zip(names) {
            if position(name).is_some() {
                *o = get(name)?;
            }
        }
        Ok(out)
    };
    Ok(Sample {
        t_s: get("t_s")?,
        pose: [
            mm("x_mm")?,
            mm("y_mm")?,
            mm("z_mm")?,
            get("phi_rad")?,
            get("theta_rad")?,
            get("psi_rad")?,
        ],
        force_true_n: [get("fx_true_n")?, get("fy_true_n")?, get("fz_true_n")?],
        force_est_n: [get("fx_est_n")?, get("fy_est_n")?, get("fz_est_n")?],
        k_model_n_per_mm: get("k_model_n_per_mm")?,
        k_realized_true_n_per_mm: get("k_realized_true_n_per_mm")?,
        k_realized_est_n_per_mm: get("k_realized_est_n_per_mm")?,
        torque_true_n_m: optional(["tx_true_n_m", "ty_true_n_m", "tz_true_n_m"])?,
        torque_est_n_m: optional(["tx_est_n_m", "ty_est_n_m", "tz_est_n_m"])?,
        // Detected faults are not replayed (the 3D view shows none).
        fault_detected: None,
        channels: Channels {
            p1_abs_kpa: channel("p1_abs_kpa")?,
            p2_abs_kpa: channel("p2_abs_kpa")?,
            u_v: channel("u_v")?,
        },
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fig7() -> Scenario {
        Scenario::load("fig7").expect("built-in")
    }

    fn csv_of(ticks: usize) -> String {
        csv_of_scenario(fig7(), ticks)
    }

    fn csv_of_scenario(scenario: Scenario, ticks: usize) -> String {
        let mut sim = Simulation::new(scenario);
        let mut out = COLUMNS.join(",") + "\n";
        let mut row = Vec::new();
        for k in 0..=ticks {
            if k > 0 {
                sim.tick();
            }
            crate::run::columns::format_row(&sim.sample(), &mut row);
            out += &(row.join(",") + "\n");
        }
        out
    }

    fn read(text: &str) -> Result<LoggedRun, ReplayError> {
        LoggedRun::read(text.as_bytes(), Path::new("run.csv"), fig7())
    }

    /// `text` with the cell of `column` in data row `row` set to `value`.
    fn with_cell(text: &str, row: usize, column: &str, value: &str) -> String {
        let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
        let k = COLUMNS.iter().position(|c| *c == column).expect("column");
        let mut cells: Vec<String> = lines[row].split(',').map(str::to_string).collect();
        cells[k] = value.to_string();
        lines[row] = cells.join(",");
        lines.join("\n") + "\n"
    }

    #[test]
    fn rows_the_scenario_could_not_have_made_are_refused() {
        let good = csv_of(30);
        // Another scenario's field (fig8's K is not fig7's).
        let fig8 = csv_of_scenario(Scenario::load("fig8").expect("built-in"), 30);
        let e = read(&fig8).unwrap_err().to_string();
        assert!(e.contains("another scenario"), "{e}");
        for (column, value, needle) in [
            ("y_mm", "-4e250", "stroke"),
            ("z_mm", "95", "stroke"),
            ("theta_rad", "-7.5", "90 degrees"),
            ("k_model_n_per_mm", "-0.75", "k_model_n_per_mm"),
        ] {
            let e = read(&with_cell(&good, 12, column, value))
                .unwrap_err()
                .to_string();
            assert!(e.contains(needle) && e.contains("line 13"), "{column}: {e}");
        }
        // A control character in a cell is not echoed raw.
        let e = read(&with_cell(&good, 5, "fy_true_n", "\u{1b}[7m1"))
            .unwrap_err()
            .to_string();
        assert!(!e.contains('\u{1b}') && e.contains("\\u{1b}"), "{e}");
    }

    #[test]
    fn reads_back_what_was_logged() {
        let run = read(&csv_of(50)).expect("reads");
        assert_eq!(run.timeline.len(), 51);
        let s = run.snapshot_at(0.3).expect("row");
        assert!((s.time_s - 0.3).abs() < 1e-9);
    }

    #[test]
    fn scenario_from_the_file_name() {
        assert_eq!(
            scenario_for(Path::new("out/fig8.csv"), None)
                .expect("built-in")
                .name,
            "fig8"
        );
        let e = scenario_for(Path::new("out/run.csv"), None).expect_err("unknown");
        assert!(e.to_string().contains("--scenario"), "{e}");
        assert!(scenario_for(Path::new("run.csv"), Some("fig7")).is_ok());
    }

    #[test]
    fn extra_columns_are_ignored() {
        let text = csv_of(5);
        let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
        lines[0] += ",tx_true_n_m,fault_detected";
        for l in &mut lines[1..] {
            *l += ",0.5,\"leg 2, stuck\"";
        }
        let run = read(&(lines.join("\n") + "\n")).expect("reads");
        assert_eq!(run.timeline.len(), 6);
    }

    fn error(text: &str) -> String {
        read(text).expect_err("refused").to_string()
    }

    #[test]
    fn bad_files_name_the_file_and_line() {
        let text = csv_of(5);
        // Truncated in the middle of the last row.
        let cut = &text[..text.len() - 40];
        let e = error(cut);
        assert!(
            e.starts_with("run.csv: line 7:") && e.contains("truncated"),
            "{e}"
        );
        // A NaN where none may be.
        let lines: Vec<&str> = text.lines().collect();
        let mut cells: Vec<String> = lines[3].split(',').map(str::to_string).collect();
        cells[1] = "NaN".into();
        let mut with_nan: Vec<String> = lines.iter().map(|l| l.to_string()).collect();
        with_nan[3] = cells.join(",");
        let e = error(&with_nan.join("\n"));
        assert!(
            e.starts_with("run.csv: line 4:") && e.contains("x_mm"),
            "{e}"
        );
        // Not a number.
        with_nan[3] = with_nan[3].replacen("NaN", "abc", 1);
        assert!(error(&with_nan.join("\n")).contains("'abc' is not a number"));
        // Someone else's CSV.
        let e = error("name,age\nann,3\n");
        assert!(
            e.starts_with("run.csv: line 1: not a compliance-display run CSV"),
            "{e}"
        );
        // Only the header.
        assert!(error(&(COLUMNS.join(",") + "\n")).contains("no rows"));
        // Time going backwards.
        let mut swapped: Vec<&str> = text.lines().collect();
        swapped.swap(2, 3);
        assert!(error(&swapped.join("\n")).contains("does not come after"));
    }
}
