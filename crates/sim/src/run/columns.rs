//! The per-tick log's columns: names, units and text form, in one place.
//!
//! The CSV writer (`experiment`, the app's export), replay readers and the
//! Python bindings all go through this table, so a column is added or renamed
//! here once. Names carry their units; the order is fixed and new columns are
//! only ever appended (tools downstream read them by name).

use crate::run::simulation::Sample;

/// Columns holding numbers (the first ones); the rest hold text.
pub const NUMERIC_COLUMNS: usize = 22;

/// Per-leg channel columns after the text column: the measured absolute
/// chamber pressures and the valve commands.
pub const CHANNEL_COLUMNS: usize = 18;

/// Column names, in order.
pub const COLUMNS: [&str; NUMERIC_COLUMNS + 1 + CHANNEL_COLUMNS] = [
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
    "tx_true_n_m",
    "ty_true_n_m",
    "tz_true_n_m",
    "tx_est_n_m",
    "ty_est_n_m",
    "tz_est_n_m",
    // Text: empty, or the fault the controller detected from its readings
    // and reacts to, as `kind:leg` (legs 1..6), e.g. `position_stuck:3`.
    "fault_detected",
    // Per leg 1..6: the chamber pressures as measured (absolute, kPa), then
    // the valve command the controller issued (V).
    "p1_abs_kpa_1",
    "p1_abs_kpa_2",
    "p1_abs_kpa_3",
    "p1_abs_kpa_4",
    "p1_abs_kpa_5",
    "p1_abs_kpa_6",
    "p2_abs_kpa_1",
    "p2_abs_kpa_2",
    "p2_abs_kpa_3",
    "p2_abs_kpa_4",
    "p2_abs_kpa_5",
    "p2_abs_kpa_6",
    "u_v_1",
    "u_v_2",
    "u_v_3",
    "u_v_4",
    "u_v_5",
    "u_v_6",
];

/// Decimal places of the channel columns (pressures to the Pa, commands to
/// 0.1 mV: the 12-bit D/A step is 4.9 mV).
pub const CHANNEL_DECIMALS: [usize; CHANNEL_COLUMNS] =
    [3, 3, 3, 3, 3, 3, 3, 3, 3, 3, 3, 3, 4, 4, 4, 4, 4, 4];

/// One sample's channel values in the columns' units (kPa, V).
pub fn channel_values(s: &Sample) -> [f64; CHANNEL_COLUMNS] {
    let c = &s.channels;
    std::array::from_fn(|k| match k {
        0..=5 => c.p1_abs_kpa[k] as f64,
        6..=11 => c.p2_abs_kpa[k - 6] as f64,
        _ => c.u_v[k - 12] as f64,
    })
}

/// Decimal places each column is written with (time to the ms, position to
/// the nm, angles to 10 nrad, forces to the uN, stiffness to 1e-6 N/mm,
/// torques to 10 nN m).
pub const DECIMALS: [usize; NUMERIC_COLUMNS] = [
    3, 6, 6, 6, 8, 8, 8, 6, 6, 6, 6, 6, 6, 6, 6, 6, 8, 8, 8, 8, 8, 8,
];

/// One sample's numeric values in the columns' units (mm for positions; an
/// undefined realised stiffness stays NaN).
pub fn values(s: &Sample) -> [f64; NUMERIC_COLUMNS] {
    let p = &s.pose;
    let (ft, fe) = (&s.force_true_n, &s.force_est_n);
    let (tt, te) = (&s.torque_true_n_m, &s.torque_est_n_m);
    [
        s.t_s,
        p[0] * 1e3,
        p[1] * 1e3,
        p[2] * 1e3,
        p[3],
        p[4],
        p[5],
        ft[0],
        ft[1],
        ft[2],
        fe[0],
        fe[1],
        fe[2],
        s.k_model_n_per_mm,
        s.k_realized_true_n_per_mm,
        s.k_realized_est_n_per_mm,
        tt[0],
        tt[1],
        tt[2],
        te[0],
        te[1],
        te[2],
    ]
}

/// Writes one sample's row as text into `row` (cleared first): each value
/// with its column's decimals, a non-finite value as `NaN`.
pub fn format_row(s: &Sample, row: &mut Vec<String>) {
    row.clear();
    for (v, d) in values(s).into_iter().zip(DECIMALS) {
        row.push(if v.is_finite() {
            format!("{v:.d$}")
        } else {
            "NaN".into()
        });
    }
    row.push(s.fault_detected.map(|f| f.code()).unwrap_or_default());
    for (v, d) in channel_values(s).into_iter().zip(CHANNEL_DECIMALS) {
        row.push(if v.is_finite() {
            format!("{v:.d$}")
        } else {
            "NaN".into()
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> Sample {
        Sample {
            t_s: 1.25,
            pose: [0.001, -0.002, 0.0005, 0.1, -0.2, 0.3],
            force_true_n: [0.5, -1.0, 2.0],
            force_est_n: [0.4, -0.9, 1.9],
            torque_true_n_m: [0.01, -0.02, 0.125],
            torque_est_n_m: [0.011, -0.019, 0.12],
            k_model_n_per_mm: 1.5,
            k_realized_true_n_per_mm: f64::NAN,
            k_realized_est_n_per_mm: 1.4,
            fault_detected: Some(crate::control::fault::Fault::PositionStuck { leg: 2 }),
            channels: crate::run::simulation::Channels {
                p1_abs_kpa: [213.25, 200.0, 200.0, 200.0, 200.0, f32::NAN],
                p2_abs_kpa: [186.75, 200.0, 200.0, 200.0, 200.0, 200.0],
                u_v: [0.3418, 0.0, 0.0, 0.0, 0.0, -10.0],
            },
        }
    }

    #[test]
    fn row_has_one_cell_per_column_in_column_units() {
        let mut row = Vec::new();
        format_row(&sample(), &mut row);
        assert_eq!(row.len(), COLUMNS.len());
        let cell = |name: &str| &row[COLUMNS.iter().position(|c| *c == name).unwrap()];
        assert_eq!(cell("t_s"), "1.250");
        assert_eq!(cell("x_mm"), "1.000000");
        assert_eq!(cell("y_mm"), "-2.000000");
        assert_eq!(cell("psi_rad"), "0.30000000");
        assert_eq!(cell("fz_est_n"), "1.900000");
        assert_eq!(cell("k_realized_true_n_per_mm"), "NaN");
        assert_eq!(cell("tz_true_n_m"), "0.12500000");
        assert_eq!(cell("tx_est_n_m"), "0.01100000");
        assert_eq!(cell("fault_detected"), "position_stuck:3");
        assert_eq!(cell("p1_abs_kpa_1"), "213.250");
        assert_eq!(cell("p1_abs_kpa_6"), "NaN");
        assert_eq!(cell("p2_abs_kpa_1"), "186.750");
        assert_eq!(cell("u_v_1"), "0.3418");
        assert_eq!(cell("u_v_6"), "-10.0000");
        let mut healthy = sample();
        healthy.fault_detected = None;
        format_row(&healthy, &mut row);
        assert_eq!(row[NUMERIC_COLUMNS], "");
    }

    #[test]
    fn the_first_sixteen_columns_keep_their_order_and_torques_follow() {
        // Tools read the 16 columns of before the torques by position too.
        assert_eq!(COLUMNS[12], "fz_est_n");
        assert_eq!(COLUMNS[15], "k_realized_est_n_per_mm");
        assert_eq!(
            &COLUMNS[16..22],
            &[
                "tx_true_n_m",
                "ty_true_n_m",
                "tz_true_n_m",
                "tx_est_n_m",
                "ty_est_n_m",
                "tz_est_n_m"
            ]
        );
    }

    #[test]
    fn names_carry_units_and_are_unique() {
        for (i, c) in COLUMNS.iter().enumerate() {
            assert!(
                i == NUMERIC_COLUMNS
                    || ["_s", "_mm", "_rad", "_n", "_n_per_mm", "_n_m"]
                        .iter()
                        .any(|u| c.ends_with(u))
                    || ["_kpa_", "u_v_"].iter().any(|u| c.contains(u)),
                "{c} has no unit"
            );
            assert!(!COLUMNS[..i].contains(c), "{c} twice");
        }
    }
}
