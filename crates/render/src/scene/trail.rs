//! Simplification of the contact-point trail before it is drawn.
//!
//! The trail is drawn as one thin tube per segment, and on a software
//! rasteriser every tube costs its triangles whether or not it is seen to
//! bend. Most of a trail lies along straight raster lines, so
//! Douglas-Peucker simplification (points dropped while they stay within a
//! world-space tolerance of the kept polyline) removes most segments. The
//! tolerance is a small fraction of the tube's radius, so the simplified tube
//! covers the same pixels at any zoom. A cap on how many original points one
//! kept segment may span keeps enough segments for the old-to-new colour fade
//! along the trail to stay smooth.

use glam::Vec3;

/// Distance from `p` to the segment from `a` to `b` (to `a` when the segment
/// has no length).
pub fn distance_to_segment(p: Vec3, a: Vec3, b: Vec3) -> f32 {
    let ab = b - a;
    let len2 = ab.length_squared();
    let t = if len2 > 0.0 {
        ((p - a).dot(ab) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (a + ab * t - p).length()
}

/// The indices (ascending) of the points of the polyline `points` that its
/// simplification keeps: always the first and the last (the newest point of
/// a trail stays exact), and enough of the others that
///
/// * every dropped point lies within `tolerance` of the kept segment that
///   replaces it (Douglas-Peucker, splitting at the farthest point), and
/// * no kept segment spans more than `max_span` original segments (runs
///   within tolerance but longer than that are split evenly).
///
/// Iterative (an explicit stack, no recursion), O(n log n) for typical
/// input and O(n^2) at worst. `points` should be finite: a non-finite
/// distance never counts as over the tolerance. A `max_span` of 0 counts as 1
/// (every point kept).
pub fn simplify(points: &[Vec3], tolerance: f32, max_span: usize) -> Vec<usize> {
    let n = points.len();
    if n <= 2 {
        return (0..n).collect();
    }
    let max_span = max_span.max(1);
    let mut keep = vec![false; n];
    keep[0] = true;
    keep[n - 1] = true;
    let mut stack = vec![(0, n - 1)];
    while let Some((first, last)) = stack.pop() {
        let span = last - first;
        if span < 2 {
            continue;
        }
        let (a, b) = (points[first], points[last]);
        let (mut farthest, mut farthest_d) = (first, f32::NEG_INFINITY);
        for (k, p) in points[first + 1..last].iter().enumerate() {
            let d = distance_to_segment(*p, a, b);
            if d > farthest_d {
                (farthest, farthest_d) = (first + 1 + k, d);
            }
        }
        let split = if farthest_d > tolerance {
            farthest
        } else if span > max_span {
            // Within tolerance but too long: split so that both halves can
            // end up in pieces of nearly equal span.
            let pieces = span.div_ceil(max_span);
            first + span * (pieces / 2) / pieces
        } else {
            continue;
        };
        keep[split] = true;
        stack.push((split, last));
        stack.push((first, split));
    }
    keep.iter()
        .enumerate()
        .filter_map(|(i, &k)| k.then_some(i))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Deterministic pseudo-random numbers in [0, 1) (xorshift64*).
    struct Rng(u64);

    impl Rng {
        fn next(&mut self) -> f32 {
            self.0 ^= self.0 >> 12;
            self.0 ^= self.0 << 25;
            self.0 ^= self.0 >> 27;
            (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 40) as f32 / (1u64 << 24) as f32
        }
    }

    /// Every kept index is an original point, in order, first and last kept,
    /// spans within `max_span`, and every dropped point within `tolerance`
    /// of its kept segment.
    fn check(points: &[Vec3], kept: &[usize], tolerance: f32, max_span: usize) {
        if points.is_empty() {
            assert!(kept.is_empty());
            return;
        }
        assert_eq!(kept.first(), Some(&0));
        assert_eq!(kept.last(), Some(&(points.len() - 1)));
        for w in kept.windows(2) {
            assert!(w[0] < w[1], "kept points in order: {kept:?}");
            assert!(w[1] - w[0] <= max_span.max(1), "span {w:?} over {max_span}");
            for i in w[0] + 1..w[1] {
                let d = distance_to_segment(points[i], points[w[0]], points[w[1]]);
                assert!(d <= tolerance, "point {i} is {d} from its segment {w:?}");
            }
        }
    }

    #[test]
    fn collinear_points_collapse_to_the_ends() {
        let points: Vec<Vec3> = (0..100)
            .map(|i| Vec3::new(0.001, -0.002, 0.03) + Vec3::new(1.0, 2.0, 0.5) * i as f32 * 1e-4)
            .collect();
        let kept = simplify(&points, 1e-6, usize::MAX);
        assert_eq!(kept, [0, 99]);
        check(&points, &kept, 1e-6, usize::MAX);
        // Doubling back along the line inside the chord's extent: the chord
        // covers it. Past the chord's end: the turning point stays.
        let back: Vec<Vec3> = [0.0, 0.1, 0.5, 0.2, 0.9, 1.0].map(|t| Vec3::X * t).to_vec();
        let kept = simplify(&back, 1e-6, usize::MAX);
        assert_eq!(kept, [0, 5], "covered by one segment");
        let turn: Vec<Vec3> = [0.0, 0.5, 1.0, 0.5, 0.2].map(|t| Vec3::X * t).to_vec();
        let kept = simplify(&turn, 1e-6, usize::MAX);
        assert_eq!(kept, [0, 2, 4], "the turning point stays");
    }

    #[test]
    fn zig_zag_above_the_tolerance_is_kept_below_it_dropped() {
        let zig = |amplitude: f32| -> Vec<Vec3> {
            (0..21)
                .map(|i| {
                    let y = if i % 2 == 0 { 0.0 } else { amplitude };
                    Vec3::new(i as f32 * 1e-3, y, 0.0)
                })
                .collect()
        };
        let tolerance = 1e-4;
        let above = zig(2.0 * tolerance);
        let kept = simplify(&above, tolerance, usize::MAX);
        assert_eq!(kept, (0..21).collect::<Vec<_>>(), "every corner stays");
        check(&above, &kept, tolerance, usize::MAX);
        let below = zig(0.5 * tolerance);
        let kept = simplify(&below, tolerance, usize::MAX);
        assert!(kept.len() < 5, "{kept:?}");
        check(&below, &kept, tolerance, usize::MAX);
    }

    #[test]
    fn span_cap_splits_long_straight_runs_evenly() {
        let points: Vec<Vec3> = (0..=600).map(|i| Vec3::X * i as f32).collect();
        for max_span in [1, 7, 9, 10, 64, 599, 600, 1000] {
            let kept = simplify(&points, 0.1, max_span);
            check(&points, &kept, 0.1, max_span);
            let segments = kept.len() - 1;
            let fewest = 600usize.div_ceil(max_span);
            assert!(
                segments <= fewest + fewest / 4 + 1,
                "{segments} segments for span {max_span}"
            );
        }
        assert_eq!(simplify(&points, 0.1, 0).len(), 601, "0 counts as 1");
    }

    #[test]
    fn random_walks_stay_within_tolerance() {
        let mut rng = Rng(0x5eed_1234_abcd_9876);
        for walk in 0..200 {
            let n = 2 + (rng.next() * 700.0) as usize;
            let step = 1e-4 * (0.2 + 3.0 * rng.next());
            // Some walks mostly straight (raster lines), some wandering.
            let wander = if walk % 2 == 0 { 0.05 } else { 1.0 };
            let mut dir = Vec3::X;
            let mut p = Vec3::new(rng.next(), rng.next(), rng.next()) * 0.01;
            let points: Vec<Vec3> = (0..n)
                .map(|_| {
                    let jitter = Vec3::new(rng.next(), rng.next(), rng.next()) - 0.5;
                    dir = (dir + jitter * wander).normalize_or(Vec3::X);
                    p += dir * step;
                    p
                })
                .collect();
            let tolerance = 1e-4 * rng.next();
            let max_span = 1 + (rng.next() * 40.0) as usize;
            let kept = simplify(&points, tolerance, max_span);
            check(&points, &kept, tolerance, max_span);
            // Without tolerance or cap only the ends stay.
            let loose = simplify(&points, f32::INFINITY, usize::MAX);
            assert_eq!(loose, [0, n - 1]);
        }
    }

    #[test]
    fn short_and_degenerate_input() {
        assert!(simplify(&[], 1.0, 4).is_empty());
        assert_eq!(simplify(&[Vec3::ONE], 1.0, 4), [0]);
        assert_eq!(simplify(&[Vec3::ONE, Vec3::ZERO], 1.0, 4), [0, 1]);
        // Repeated points (a fingertip at rest) collapse.
        let still = vec![Vec3::splat(0.01); 50];
        assert_eq!(simplify(&still, 1e-6, usize::MAX), [0, 49]);
        // The newest point is kept exactly even when it barely moved.
        let mut nudge = still.clone();
        nudge.push(Vec3::splat(0.01) + Vec3::X * 1e-9);
        let kept = simplify(&nudge, 1e-6, usize::MAX);
        assert_eq!(kept.last(), Some(&50));
        assert_eq!(nudge[*kept.last().unwrap()], nudge[50]);
    }
}
