//! Perceivability of a stiffness field: the just-noticeable difference (JND)
//! of stiffness is about 15 % (a Weber fraction), so two stiffnesses feel
//! different when their ratio exceeds 1.15.

/// Weber fraction of stiffness discrimination.
pub const STIFFNESS_WEBER_FRACTION: f64 = 0.15;

/// Number of distinguishable levels between `lo` and `hi` (same unit, both
/// positive): the JND steps that fit, plus one. 1 for an even field, 0 for
/// invalid input.
pub fn distinguishable_levels(lo: f64, hi: f64, weber: f64) -> u32 {
    if !(lo > 0.0 && hi >= lo && weber > 0.0 && hi.is_finite()) {
        return 0;
    }
    ((hi / lo).ln() / (1.0 + weber).ln()).floor() as u32 + 1
}

/// The JND levels from `lo` upwards, `lo * (1 + weber)^n <= hi`.
pub fn jnd_levels(lo: f64, hi: f64, weber: f64) -> Vec<f64> {
    let n = distinguishable_levels(lo, hi, weber);
    (0..n).map(|k| lo * (1.0 + weber).powi(k as i32)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fig7_and_fig8_levels() {
        // ln 3 / ln 1.15 = 7.86 -> 7 steps, 8 levels.
        assert_eq!(
            distinguishable_levels(0.5, 1.5, STIFFNESS_WEBER_FRACTION),
            8
        );
        // ln 4 / ln 1.15 = 9.92 -> 10 levels.
        assert_eq!(
            distinguishable_levels(0.5, 2.0, STIFFNESS_WEBER_FRACTION),
            10
        );
        assert_eq!(distinguishable_levels(1.0, 1.0, 0.15), 1);
        assert_eq!(distinguishable_levels(0.0, 1.0, 0.15), 0);
        let levels = jnd_levels(0.5, 1.5, 0.15);
        assert_eq!(levels.len(), 8);
        assert!(levels.iter().all(|k| *k <= 1.5) && (levels[1] / levels[0] - 1.15).abs() < 1e-12);
    }
}
