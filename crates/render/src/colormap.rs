//! The colour map of the stiffness field: viridis (perceptually uniform,
//! readable in greyscale and by most colour-blind viewers).
//!
//! The GPU samples a 256-entry look-up texture built from [`viridis`], so the
//! field surface, the colour bar and tests all use the same colours.
//!
//! Also the sRGB decoding every other colour of the crate, written as an
//! sRGB hex number, goes through ([`srgb_hex`]).

/// Number of entries of the look-up texture.
pub const LUT_SIZE: usize = 256;

/// Viridis at `t` in 0..1 (clamped; NaN gives the low end) as sRGB-encoded
/// components in 0..1.
///
/// Matt Zucker's degree-6 polynomial fit of matplotlib's viridis (CC0),
/// within about 3/255 of the table.
pub fn viridis(t: f32) -> [f32; 3] {
    let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) } as f64;
    const C: [[f64; 3]; 7] = [
        [
            0.277_727_327_223_417_7,
            0.005_407_344_544_966_578,
            0.334_099_805_335_306_1,
        ],
        [
            0.105_093_043_108_577_4,
            1.404_613_529_898_575,
            1.384_590_162_594_685,
        ],
        [
            -0.330_861_828_725_556_3,
            0.214_847_559_468_213,
            0.095_095_163_028_236_59,
        ],
        [
            -4.634_230_498_983_486,
            -5.799_100_973_351_585,
            -19.332_440_956_279_87,
        ],
        [
            6.228_269_936_347_081,
            14.179_933_366_805_09,
            56.690_552_600_681_05,
        ],
        [
            4.776_384_997_670_288,
            -13.745_145_377_746_01,
            -65.353_032_633_372_34,
        ],
        [
            -5.435_455_855_934_631,
            4.645_852_612_178_535,
            26.312_435_249_583_2,
        ],
    ];
    let mut out = [0.0f32; 3];
    for (ch, o) in out.iter_mut().enumerate() {
        let v = C.iter().rev().fold(0.0, |acc, c| acc * t + c[ch]);
        *o = v.clamp(0.0, 1.0) as f32;
    }
    out
}

/// Viridis at `t` as 8-bit sRGB.
pub fn viridis_u8(t: f32) -> [u8; 3] {
    viridis(t).map(|c| (c * 255.0).round() as u8)
}

/// The colour of the top of the range (the field's maximum), 8-bit sRGB.
pub fn top_colour_u8() -> [u8; 3] {
    viridis_u8(1.0)
}

/// `LUT_SIZE` RGBA8 sRGB texels, entry `i` = viridis(i / (LUT_SIZE - 1)).
pub fn lut_rgba8() -> Vec<u8> {
    (0..LUT_SIZE)
        .flat_map(|i| {
            let [r, g, b] = viridis_u8(i as f32 / (LUT_SIZE - 1) as f32);
            [r, g, b, 255]
        })
        .collect()
}

/// Where `value` lies in `min..max`, clamped to 0..1 (0 for an invalid range
/// or a non-finite value). A uniform field (`min == max`, see
/// [`is_uniform`]) maps to the middle of the map, 0.5: its one colour is then
/// a clearly visible teal, not the near-black low end.
pub fn normalise(value: f32, min: f32, max: f32) -> f32 {
    let span = max - min;
    if !value.is_finite() || !span.is_finite() || span < 0.0 {
        return 0.0;
    }
    if is_uniform(min, max) {
        return 0.5;
    }
    ((value - min) / span).clamp(0.0, 1.0)
}

/// True when the range `min..max` is one value (to 1e-6 of its size): the
/// field is uniform along the shown axis and has one colour.
pub fn is_uniform(min: f32, max: f32) -> bool {
    min.is_finite() && max.is_finite() && (max - min).abs() <= 1e-6 * max.abs().max(min.abs())
}

/// Converts an sRGB hex colour (0xRRGGBB) and an opacity to linear RGBA.
pub fn srgb_hex(hex: u32, alpha: f32) -> [f32; 4] {
    let ch = |shift: u32| srgb_to_linear(((hex >> shift) & 0xff) as f32 / 255.0);
    [ch(16), ch(8), ch(0), alpha]
}

/// Decodes one sRGB component (0..1) to linear.
pub fn srgb_to_linear(c: f32) -> f32 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn endpoints_match_matplotlib() {
        // matplotlib viridis: #440154 at 0, #fde725 at 1.
        let lo = viridis_u8(0.0);
        let hi = viridis_u8(1.0);
        for (got, want) in lo
            .iter()
            .zip([0x44u8, 0x01, 0x54])
            .chain(hi.iter().zip([0xfdu8, 0xe7, 0x25]))
        {
            assert!((*got as i32 - want as i32).abs() <= 4, "{lo:?} {hi:?}");
        }
    }

    #[test]
    fn luminance_rises_monotonically() {
        let lum = |t: f32| {
            let [r, g, b] = viridis(t);
            0.2126 * r + 0.7152 * g + 0.0722 * b
        };
        for i in 0..100 {
            assert!(lum((i + 1) as f32 / 100.0) > lum(i as f32 / 100.0));
        }
    }

    #[test]
    fn lut_and_normalise() {
        let lut = lut_rgba8();
        assert_eq!(lut.len(), LUT_SIZE * 4);
        assert_eq!(&lut[lut.len() - 4..lut.len() - 1], &top_colour_u8());
        assert_eq!(normalise(1.0, 0.5, 1.5), 0.5);
        // The range starts at `min`, not 0: a map over [0, max] would give
        // 2/3 above, 1/3 here and 0.625 for 1.25 in [1, 2] (all exact in f32).
        assert_eq!(normalise(0.5, 0.5, 1.5), 0.0);
        assert_eq!(normalise(1.5, 0.5, 1.5), 1.0);
        assert_eq!(normalise(1.25, 1.0, 2.0), 0.25);
        assert_eq!(normalise(0.2, 0.5, 1.5), 0.0);
        assert_eq!(normalise(9.0, 0.5, 1.5), 1.0);
        assert_eq!(normalise(f32::NAN, 0.5, 1.5), 0.0);
        // A uniform field: the middle of the map, whatever the value.
        assert_eq!(normalise(1.0, 1.0, 1.0), 0.5);
        assert_eq!(normalise(0.25, 0.25, 0.25 * (1.0 + 1e-7)), 0.5);
        assert!(is_uniform(0.25, 0.25) && !is_uniform(0.25, 0.2501));
        assert!(!is_uniform(0.0, f32::NAN));
        // An inverted or invalid range: the low end.
        assert_eq!(normalise(1.0, 2.0, 1.0), 0.0);
        assert_eq!(normalise(1.0, 0.0, f32::INFINITY), 0.0);
    }

    #[test]
    fn srgb_decoding() {
        assert_eq!(srgb_hex(0xffffff, 1.0), [1.0, 1.0, 1.0, 1.0]);
        assert_eq!(srgb_hex(0x000000, 0.5), [0.0, 0.0, 0.0, 0.5]);
        let mid = srgb_hex(0x808080, 1.0)[0];
        assert!((mid - 0.2158).abs() < 1e-3, "{mid}");
    }
}
