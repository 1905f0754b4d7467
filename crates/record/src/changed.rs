//! [`changed_box`]: the rectangle of pixels that changed between two frames,
//! which the GIF and APNG encoders store instead of whole frames.

/// The bounding box `(x, y, w, h)` of the pixels where `a` and `b` (rows of
/// `width` items of `N` bytes) differ, or `None` when they are equal.
pub(crate) fn changed_box<const N: usize>(
    a: &[u8],
    b: &[u8],
    width: usize,
) -> Option<(usize, usize, usize, usize)> {
    let row = width * N;
    let rows = a.len() / row;
    let differs = |y: usize| a[y * row..(y + 1) * row] != b[y * row..(y + 1) * row];
    let top = (0..rows).find(|&y| differs(y))?;
    let bottom = (top..rows).rev().find(|&y| differs(y)).unwrap_or(top);
    let (mut left, mut right) = (width, 0);
    for y in top..=bottom {
        let (ra, rb) = (&a[y * row..(y + 1) * row], &b[y * row..(y + 1) * row]);
        let same = |x: &usize| ra[x * N..(x + 1) * N] == rb[x * N..(x + 1) * N];
        // Only columns outside the box so far can widen it.
        if let Some(l) = (0..left).find(|x| !same(x)) {
            left = l;
        }
        if let Some(r) = (right.max(left)..width).rev().find(|x| !same(x)) {
            right = right.max(r);
        }
    }
    Some((left, top, right - left + 1, bottom - top + 1))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn changed_boxes() {
        let w = 5;
        let a = vec![0u8; w * 4];
        assert_eq!(changed_box::<1>(&a, &a, w), None);
        let mut b = a.clone();
        b[2 * w + 3] = 1; // (3, 2)
        assert_eq!(changed_box::<1>(&a, &b, w), Some((3, 2, 1, 1)));
        b[1] = 1; // (1, 0)
        assert_eq!(changed_box::<1>(&a, &b, w), Some((1, 0, 3, 3)));
        let a4 = vec![0u8; 4 * 3 * 4];
        let mut b4 = a4.clone();
        b4[(4 + 2) * 4 + 3] = 9; // pixel (2, 1) of a 4-wide image, alpha byte
        assert_eq!(changed_box::<4>(&a4, &b4, 4), Some((2, 1, 1, 1)));
    }
}
