//! Screenshot tests: fixed scenes rendered headless (real GPU or lavapipe).
//!
//! * Reference images in `screenshots/` at the workspace root are compared
//!   under a tolerance: a pixel counts as different when any channel differs
//!   by more than [`CHANNEL_TOLERANCE`], and at most [`MAX_DIFFERENT_FRACTION`]
//!   of the pixels may differ. Two rasterisers (lavapipe, a real GPU) place
//!   MSAA samples and round shading slightly differently, which moves edge
//!   pixels and gradients by a few levels; a real regression (a part missing,
//!   moved, recoloured, a label changed) touches far more than 0.5 % of a
//!   640x360 frame (1152 pixels). On failure `<name>.actual.png` and
//!   `<name>.diff.png` are written next to the reference.
//!   `UPDATE_SCREENSHOTS=1` rewrites the references (also needed after an
//!   intended change of the simulation, whose output the scenes show).
//! * Checks that need no reference: the image is not uniform, the field's
//!   peak colour shows where the peak projects, a contour line lies at every
//!   JND level of the relief, the map inset shows the field and the
//!   fingertip (and is gone with `--no-map`), the platform moves on screen
//!   when its height changes, rendering is deterministic, faults show in red.
//!
//! Without any GPU adapter the tests fail, unless `ALLOW_NO_GPU=1` says
//! that skipping them (with a warning) is meant.

use std::path::PathBuf;
use std::sync::OnceLock;

use compliance_render::colormap::{self, viridis_u8};
use compliance_render::map_inset::MapFrame;
use compliance_render::relief::{Relief, stiffness_at};
use compliance_render::{Gpu, OrbitCamera, RenderError, View, field_mesh};
use compliance_sim::{Scenario, Simulation, Snapshot};
use glam::{Mat4, Vec2, Vec3};
use image::{Rgba, RgbaImage};

/// Largest per-channel difference (0..255) that still counts as equal.
const CHANNEL_TOLERANCE: u8 = 8;
/// Largest share of pixels allowed to differ by more than that.
const MAX_DIFFERENT_FRACTION: f64 = 0.005;
const WIDTH: u32 = 640;
const HEIGHT: u32 = 360;

fn gpu() -> Option<&'static Gpu> {
    static GPU: OnceLock<Result<Gpu, String>> = OnceLock::new();
    let gpu = GPU.get_or_init(|| {
        let gpu = Gpu::headless().map_err(|e| e.to_string());
        match &gpu {
            // Straight to the process's stderr: the test harness captures
            // `eprintln!` of passing tests, and this must be seen.
            Err(e) => {
                use std::io::Write;
                let _ = writeln!(
                    std::io::stderr(),
                    "\nWARNING: screenshot tests SKIPPED: no GPU adapter ({e})\n"
                );
            }
            Ok(gpu) => {
                use std::io::Write;
                let _ = writeln!(std::io::stderr(), "screenshot tests on {}", gpu.describe());
            }
        }
        gpu
    });
    match gpu {
        Ok(gpu) => Some(gpu),
        Err(e) => {
            if !std::env::var("ALLOW_NO_GPU").is_ok_and(|v| v == "1") {
                panic!("no GPU adapter could be opened ({e}); set ALLOW_NO_GPU=1 to skip");
            }
            eprintln!("WARNING: screenshot tests SKIPPED: no GPU adapter ({e})");
            None
        }
    }
}

/// The camera of every screenshot, fixed here so that a change of
/// `OrbitCamera::default()` does not invalidate the references.
fn camera() -> OrbitCamera {
    OrbitCamera {
        target: Vec3::new(0.0, 0.0, 0.036),
        yaw_rad: -0.62,
        pitch_rad: 0.55,
        distance_m: 0.29,
        fov_y_rad: 30f32.to_radians(),
    }
}

fn snapshot(scenario: &str, t_s: f64) -> Snapshot {
    let mut sim = Simulation::new(Scenario::load(scenario).expect("built-in scenario"));
    sim.run_until(t_s);
    sim.snapshot()
}

fn render(gpu: &Gpu, snapshot: &Snapshot, camera: &OrbitCamera) -> RgbaImage {
    let mut renderer = gpu.renderer(4).expect("renderer");
    gpu.render_rgba(&mut renderer, snapshot, camera, WIDTH, HEIGHT)
        .expect("render")
}

fn screenshots_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../screenshots")
}

/// Pixels whose largest channel difference exceeds the tolerance, and a
/// visualisation: differences amplified, offending pixels in red.
fn compare(actual: &RgbaImage, reference: &RgbaImage) -> (usize, RgbaImage) {
    let mut diff = RgbaImage::new(actual.width(), actual.height());
    let mut count = 0;
    for (x, y, a) in actual.enumerate_pixels() {
        let r = reference.get_pixel(x, y);
        let d = (0..4).map(|c| a[c].abs_diff(r[c])).max().unwrap_or(0);
        if d > CHANNEL_TOLERANCE {
            count += 1;
            diff.put_pixel(x, y, Rgba([255, 0, 0, 255]));
        } else {
            let v = d.saturating_mul(16);
            diff.put_pixel(x, y, Rgba([v, v, v, 255]));
        }
    }
    (count, diff)
}

/// Pixels differing by more than [`CHANNEL_TOLERANCE`] inside `rect`.
fn differing_in(actual: &RgbaImage, reference: &RgbaImage, rect: ([f32; 2], [f32; 2])) -> usize {
    let (min, max) = rect;
    let mut n = 0;
    for y in (min[1].floor().max(0.0) as u32)..(max[1].ceil() as u32).min(actual.height()) {
        for x in (min[0].floor().max(0.0) as u32)..(max[0].ceil() as u32).min(actual.width()) {
            let (a, r) = (actual.get_pixel(x, y), reference.get_pixel(x, y));
            if (0..4).any(|c| a[c].abs_diff(r[c]) > CHANNEL_TOLERANCE) {
                n += 1;
            }
        }
    }
    n
}

/// The status block of `snapshot` on a `WIDTH` x `HEIGHT` frame: the
/// numbers, where no pixel may differ (0.5 % of the frame is more than a
/// whole line of text, so a wrong force or stiffness would pass the global
/// tolerance).
fn status_rect(snapshot: &Snapshot) -> ([f32; 2], [f32; 2]) {
    let atlas =
        compliance_render::text::GlyphAtlas::new(compliance_render::hud::text_size_px(HEIGHT))
            .expect("font");
    compliance_render::hud::status_box_rect(snapshot, &atlas, HEIGHT)
}

fn check_reference(name: &str, actual: &RgbaImage, status: ([f32; 2], [f32; 2])) {
    let dir = screenshots_dir();
    let reference_path = dir.join(format!("{name}.png"));
    if std::env::var("UPDATE_SCREENSHOTS").is_ok_and(|v| v == "1") {
        std::fs::create_dir_all(&dir).expect("screenshots folder");
        actual.save(&reference_path).expect("write reference");
        eprintln!("updated {}", reference_path.display());
        return;
    }
    let reference = match image::open(&reference_path) {
        Ok(img) => img.to_rgba8(),
        Err(e) => {
            let actual_path = dir.join(format!("{name}.actual.png"));
            let _ = actual.save(&actual_path);
            panic!(
                "no usable reference {} ({e}); wrote {}; run with UPDATE_SCREENSHOTS=1 to create it",
                reference_path.display(),
                actual_path.display()
            );
        }
    };
    assert_eq!(
        reference.dimensions(),
        actual.dimensions(),
        "{name}: reference has another size"
    );
    let in_status = differing_in(actual, &reference, status);
    if in_status > 0 {
        let actual_path = dir.join(format!("{name}.actual.png"));
        let _ = actual.save(&actual_path);
        panic!(
            "{name}: {in_status} pixels of the status block (its numbers) differ; see {}",
            actual_path.display()
        );
    }
    let (count, diff) = compare(actual, &reference);
    let allowed = (MAX_DIFFERENT_FRACTION * (actual.width() * actual.height()) as f64) as usize;
    if count > allowed {
        let actual_path = dir.join(format!("{name}.actual.png"));
        let diff_path = dir.join(format!("{name}.diff.png"));
        let _ = actual.save(&actual_path);
        let _ = diff.save(&diff_path);
        panic!(
            "{name}: {count} pixels differ by more than {CHANNEL_TOLERANCE} (allowed {allowed}); see {} and {}",
            actual_path.display(),
            diff_path.display()
        );
    }
}

/// The references show the product's default view (`--view iso`), relief
/// and map inset included, with 4x MSAA (the GPU default) or 1x (llvmpipe's
/// default for every command).
fn check_scene(gpu: &Gpu, name: &str, scenario: &str, t_s: f64, samples: u32) {
    let s = snapshot(scenario, t_s);
    let mut renderer = gpu.renderer(samples).expect("renderer");
    let img = gpu
        .render_rgba(&mut renderer, &s, &View::Iso.camera(&s), WIDTH, HEIGHT)
        .expect("render");
    check_reference(name, &img, status_rect(&s));
}

#[test]
fn reference_fig7_at_20_s() {
    let Some(gpu) = gpu() else { return };
    check_scene(gpu, "fig7_t20", "fig7", 20.0, 4);
}

#[test]
fn reference_fig7_at_20_s_single_sampled() {
    let Some(gpu) = gpu() else { return };
    check_scene(gpu, "fig7_t20_1x", "fig7", 20.0, 1);
}

#[test]
fn reference_fig8_at_30_s() {
    let Some(gpu) = gpu() else { return };
    check_scene(gpu, "fig8_t30", "fig8", 30.0, 4);
}

#[test]
fn a_wrong_number_in_the_status_block_is_caught() {
    let Some(gpu) = gpu() else { return };
    // The reference's snapshot with the estimated force changed in its
    // second decimal: one glyph differs, far below the global 0.5 %.
    let s = snapshot("fig7", 20.0);
    let mut wrong = s.clone();
    wrong.force_est_n[2] += 0.03;
    let reference = image::open(screenshots_dir().join("fig7_t20.png"))
        .expect("reference")
        .to_rgba8();
    let img = render(gpu, &wrong, &View::Iso.camera(&s));
    let (count, _) = compare(&img, &reference);
    assert!(
        count <= (MAX_DIFFERENT_FRACTION * (WIDTH * HEIGHT) as f64) as usize,
        "the global tolerance alone would catch it ({count} px): the check below proves nothing"
    );
    assert!(differing_in(&img, &reference, status_rect(&s)) > 0);
}

fn luminance(p: &Rgba<u8>) -> f64 {
    0.2126 * p[0] as f64 + 0.7152 * p[1] as f64 + 0.0722 * p[2] as f64
}

#[test]
fn image_is_not_uniform() {
    let Some(gpu) = gpu() else { return };
    let img = render(gpu, &snapshot("fig7", 20.0), &camera());
    let distinct: std::collections::HashSet<[u8; 4]> = img.pixels().map(|p| p.0).collect();
    let n = (WIDTH * HEIGHT) as f64;
    let mean = img.pixels().map(luminance).sum::<f64>() / n;
    let std = (img
        .pixels()
        .map(|p| (luminance(p) - mean).powi(2))
        .sum::<f64>()
        / n)
        .sqrt();
    assert!(
        distinct.len() > 2000,
        "only {} distinct colours",
        distinct.len()
    );
    assert!(std > 15.0, "luminance standard deviation {std:.1}");
    assert!(
        mean > 30.0 && mean < 200.0,
        "mean luminance {mean:.1}: too dark or washed out"
    );
}

fn colour_distance(p: &Rgba<u8>, c: [u8; 3]) -> f32 {
    (0..3)
        .map(|k| (p[k] as f32 - c[k] as f32).powi(2))
        .sum::<f32>()
        .sqrt()
}

/// Smallest distance to `colour` within `radius` pixels of `centre`.
fn nearest_colour(img: &RgbaImage, centre: Vec2, radius: i32, colour: [u8; 3]) -> f32 {
    let mut best = f32::MAX;
    for dy in -radius..=radius {
        for dx in -radius..=radius {
            let (x, y) = (centre.x as i32 + dx, centre.y as i32 + dy);
            if x >= 0 && y >= 0 && (x as u32) < img.width() && (y as u32) < img.height() {
                best = best.min(colour_distance(img.get_pixel(x as u32, y as u32), colour));
            }
        }
    }
    best
}

/// The pixel within `radius` of `centre` closest to `colour`.
fn best_pixel(img: &RgbaImage, centre: Vec2, radius: i32, colour: [u8; 3]) -> Rgba<u8> {
    let mut best = (f32::MAX, Rgba([0, 0, 0, 0]));
    for dy in -radius..=radius {
        for dx in -radius..=radius {
            let (x, y) = (centre.x as i32 + dx, centre.y as i32 + dy);
            if x >= 0 && y >= 0 && (x as u32) < img.width() && (y as u32) < img.height() {
                let p = *img.get_pixel(x as u32, y as u32);
                let d = colour_distance(&p, colour);
                if d < best.0 {
                    best = (d, p);
                }
            }
        }
    }
    best.1
}

/// Where in 0..1 the colour map comes closest to `p`.
fn decode_colour(p: &Rgba<u8>) -> f32 {
    (0..=100)
        .map(|i| i as f32 / 100.0)
        .min_by(|a, b| {
            colour_distance(p, viridis_u8(*a)).total_cmp(&colour_distance(p, viridis_u8(*b)))
        })
        .unwrap_or(0.0)
}

#[test]
fn field_peak_colour_shows_where_the_peak_projects() {
    let Some(gpu) = gpu() else { return };
    // At 10 s the fingertip is 12 mm off the ridge, so nothing covers the
    // peak. The peak (K > 95 % of the range) is only ~1.4 mm wide, so the
    // camera looks down at it from 9 cm to give it a few pixels.
    let s = snapshot("fig7", 10.0);
    let (iu, iv) = field_mesh::peak_sample(&s.field).expect("peak");
    let peak_world = field_mesh::sample_world(&s.field, s.standard_height_m, iu, iv);
    let cam = OrbitCamera {
        target: peak_world,
        pitch_rad: 1.1,
        distance_m: 0.09,
        ..camera()
    };
    let img = render(gpu, &s, &cam);
    let peak_px = cam
        .project(peak_world, WIDTH, HEIGHT)
        .expect("peak in front of the camera");
    // The sheet is 92 % opaque and gently lit, so its colours sit within
    // ~55 (RGB distance) of the colour map over the white platform; map
    // entries a tenth of the range apart are ~70 apart near the top.
    let top = colormap::top_colour_u8();
    let near = nearest_colour(&img, peak_px, 3, top);
    assert!(
        near < 70.0,
        "no pixel near {peak_px} is close to the top colour {top:?} (best distance {near:.0})"
    );
    let best = best_pixel(&img, peak_px, 3, top);
    let decoded = decode_colour(&best);
    assert!(
        decoded >= 0.9,
        "the peak's colour {best:?} decodes to {decoded:.2} of the range, not the top"
    );
    // Control: a corner of the grid, at the field's minimum, is far from it.
    let corner_world = field_mesh::sample_world(&s.field, s.standard_height_m, 0, s.field.nv - 1);
    let corner_px = cam
        .project(corner_world, WIDTH, HEIGHT)
        .expect("corner visible");
    let corner_px = corner_px + (peak_px - corner_px).normalize() * 4.0;
    let far = nearest_colour(&img, corner_px, 1, top);
    eprintln!(
        "distance to the top colour: {near:.0} at the peak {peak_px}, {far:.0} at the minimum {corner_px}"
    );
    assert!(
        far > 150.0,
        "the field's minimum at {corner_px} looks like its maximum ({far:.0})"
    );
    let bottom = viridis_u8(0.0);
    assert!(
        nearest_colour(&img, corner_px, 1, bottom) < far,
        "the minimum is not closest to the bottom colour"
    );
}

/// Copy of `s` with the platform (and what rides on it) lowered by `dz` metres.
fn lowered(s: &Snapshot, dz: f32) -> Snapshot {
    let mut out = s.clone();
    out.world_from_platform[3][2] -= dz;
    for j in &mut out.platform_joints_world_m {
        j[2] -= dz;
    }
    out.fingertip_world_m[2] -= dz;
    out
}

/// Centroid of near-white, unsaturated pixels (the platform's top) inside `bbox`.
fn white_centroid(img: &RgbaImage, bbox: (Vec2, Vec2)) -> Option<Vec2> {
    let (mut sum, mut n) = (Vec2::ZERO, 0.0);
    for (x, y, p) in img.enumerate_pixels() {
        let q = Vec2::new(x as f32, y as f32);
        if q.cmplt(bbox.0).any() || q.cmpgt(bbox.1).any() {
            continue;
        }
        let (lo, hi) = (p[0].min(p[1]).min(p[2]), p[0].max(p[1]).max(p[2]));
        if lo > 195 && hi - lo < 25 {
            sum += q;
            n += 1.0;
        }
    }
    (n > 200.0).then(|| sum / n)
}

#[test]
fn platform_moves_down_on_screen_when_lowered() {
    let Some(gpu) = gpu() else { return };
    let cam = camera();
    let rest = snapshot("fig8", 0.5);
    let pressed = lowered(&rest, 0.010);
    let centre = |s: &Snapshot| {
        Mat4::from_cols_array_2d(&s.world_from_platform).transform_point3(Vec3::ZERO)
    };
    let a = cam.project(centre(&rest), WIDTH, HEIGHT).expect("visible");
    let b = cam
        .project(centre(&pressed), WIDTH, HEIGHT)
        .expect("visible");
    let projected = b.y - a.y;
    assert!(
        projected > 20.0,
        "10 mm should move the platform well down the screen, moved {projected}"
    );

    // The same in pixels: the white top of the plate moves with it.
    let r = rest.platform_radius_m;
    let mut lo = Vec2::splat(f32::MAX);
    let mut hi = Vec2::splat(f32::MIN);
    for s in [&rest, &pressed] {
        for k in 0..16 {
            let ang = k as f32 / 16.0 * std::f32::consts::TAU;
            let p = centre(s) + Vec3::new(r * ang.cos(), r * ang.sin(), 0.0);
            let q = cam.project(p, WIDTH, HEIGHT).expect("visible");
            lo = lo.min(q);
            hi = hi.max(q);
        }
    }
    let bbox = (lo - Vec2::splat(4.0), hi + Vec2::splat(4.0));
    let img_rest = render(gpu, &rest, &cam);
    let img_pressed = render(gpu, &pressed, &cam);
    let ca = white_centroid(&img_rest, bbox).expect("platform top visible at rest");
    let cb = white_centroid(&img_pressed, bbox).expect("platform top visible when lowered");
    let measured = cb.y - ca.y;
    assert!(
        (measured - projected).abs() < 0.35 * projected,
        "the white platform top moved {measured:.1} px, the projection says {projected:.1} px"
    );
    assert!(
        (cb.x - ca.x).abs() < 0.35 * projected,
        "sideways drift {:.1} px",
        cb.x - ca.x
    );
}

#[test]
fn same_snapshot_gives_the_same_image() {
    let Some(gpu) = gpu() else { return };
    let s = snapshot("fig8", 12.0);
    let mut renderer = gpu.renderer(4).expect("renderer");
    let first = gpu
        .render_rgba(&mut renderer, &s, &camera(), WIDTH, HEIGHT)
        .expect("render");
    // A frame of another scene and size in between must leave no trace.
    gpu.render_rgba(&mut renderer, &snapshot("fig7", 3.0), &camera(), 320, 200)
        .expect("render");
    let second = gpu
        .render_rgba(&mut renderer, &s, &camera(), WIDTH, HEIGHT)
        .expect("render");
    assert!(first == second, "two renders of one snapshot differ");
}

#[test]
fn single_sampled_rendering_matches_msaa_closely() {
    let Some(gpu) = gpu() else { return };
    let s = snapshot("fig7", 20.0);
    let msaa = render(gpu, &s, &camera());
    let mut renderer = gpu.renderer(1).expect("renderer");
    let single = gpu
        .render_rgba(&mut renderer, &s, &camera(), WIDTH, HEIGHT)
        .expect("render");
    let (count, _) = compare(&single, &msaa);
    assert!(
        count < (WIDTH * HEIGHT / 10) as usize,
        "{count} pixels differ: only edges should"
    );
}

#[test]
fn non_srgb_and_bgra_targets_look_the_same() {
    let Some(gpu) = gpu() else { return };
    let s = snapshot("fig8", 30.0);
    let reference = render(gpu, &s, &camera());
    for format in [
        wgpu::TextureFormat::Rgba8Unorm,
        wgpu::TextureFormat::Bgra8UnormSrgb,
        wgpu::TextureFormat::Bgra8Unorm,
    ] {
        let mut renderer =
            compliance_render::Renderer::new(&gpu.device, &gpu.queue, format, 4).expect("renderer");
        let img = gpu
            .render_rgba(&mut renderer, &s, &camera(), WIDTH, HEIGHT)
            .expect("render");
        // Blending and MSAA resolve happen on encoded values in non-sRGB
        // targets, which shifts translucent and edge pixels a little. Here
        // most of them are the x-ray of the vertical relief where the
        // platform hides it (55 % opaque): measured 11 817 (5.1 %) on
        // lavapipe, so the bound is 7 %.
        let (count, _) = compare(&img, &reference);
        assert!(
            count < (WIDTH * HEIGHT * 7 / 100) as usize,
            "{format:?}: {count} pixels differ"
        );
        let mean =
            |img: &RgbaImage| img.pixels().map(luminance).sum::<f64>() / (WIDTH * HEIGHT) as f64;
        assert!(
            (mean(&img) - mean(&reference)).abs() < 2.0,
            "{format:?}: brightness differs"
        );
    }
}

#[test]
fn faults_are_listed_in_red() {
    let Some(gpu) = gpu() else { return };
    let mut s = snapshot("fig7", 5.0);
    s.faults.clear();
    let red = |img: &RgbaImage| {
        img.pixels()
            .filter(|p| p[0] > 200 && p[1] < 110 && p[2] < 110)
            .count()
    };
    let clean = red(&render(gpu, &s, &camera()));
    s.faults = vec![
        compliance_sim::Fault::SupplyLow,
        compliance_sim::Fault::ValveSaturated { leg: 3 },
    ];
    let faulty = red(&render(gpu, &s, &camera()));
    assert!(
        faulty > clean + 300,
        "fault text adds only {} red pixels",
        faulty.saturating_sub(clean)
    );
}

#[test]
fn bad_sizes_are_refused_with_clear_errors() {
    let Some(gpu) = gpu() else { return };
    let mut renderer = gpu.renderer(4).expect("renderer");
    let s = snapshot("fig7", 0.0);
    let zero = gpu.render_rgba(&mut renderer, &s, &camera(), 0, 100);
    assert!(
        matches!(zero, Err(RenderError::ZeroSize { .. })),
        "{zero:?}"
    );
    let max = gpu.device.limits().max_texture_dimension_2d;
    let huge = gpu.render_rgba(&mut renderer, &s, &camera(), max + 1, 16);
    assert!(
        matches!(huge, Err(RenderError::TooLarge { .. })),
        "{huge:?}"
    );
    assert!(matches!(
        gpu.renderer(2),
        Err(RenderError::UnsupportedSampleCount(2))
    ));
    // The renderer still works after refusing.
    assert!(
        gpu.render_rgba(&mut renderer, &s, &camera(), 64, 48)
            .is_ok()
    );
}

/// Reads back a `width` x `height` RGBA8 texture that allows COPY_SRC.
fn read_texture(gpu: &Gpu, texture: &wgpu::Texture) -> RgbaImage {
    let size = texture.size();
    let bytes_per_row = compliance_render::gpu::padded_bytes_per_row(size.width);
    let buffer = gpu.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("test readback"),
        size: bytes_per_row as u64 * size.height as u64,
        usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
        mapped_at_creation: false,
    });
    let mut encoder = gpu
        .device
        .create_command_encoder(&wgpu::CommandEncoderDescriptor::default());
    encoder.copy_texture_to_buffer(
        texture.as_image_copy(),
        wgpu::TexelCopyBufferInfo {
            buffer: &buffer,
            layout: wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(bytes_per_row),
                rows_per_image: Some(size.height),
            },
        },
        size,
    );
    gpu.queue.submit([encoder.finish()]);
    buffer.map_async(wgpu::MapMode::Read, .., |r| r.expect("map"));
    gpu.device
        .poll(wgpu::PollType::wait_indefinitely())
        .expect("poll");
    let mapped = buffer.get_mapped_range(..).expect("mapped");
    let mut pixels = Vec::new();
    for row in mapped.chunks_exact(bytes_per_row as usize) {
        pixels.extend_from_slice(&row[..(size.width * 4) as usize]);
    }
    RgbaImage::from_raw(size.width, size.height, pixels).expect("size")
}

#[test]
fn copied_background_matches_a_drawn_one() {
    // Single-sampled frames start from a copy of the background when the
    // target can be copied into (render_rgba's can); a target that cannot
    // gets it drawn. Both must give the same image.
    let Some(gpu) = gpu() else { return };
    let s = snapshot("fig7", 20.0);
    let mut renderer = gpu.renderer(1).expect("renderer");
    let texture = gpu.device.create_texture(&wgpu::TextureDescriptor {
        label: Some("no COPY_DST"),
        size: wgpu::Extent3d {
            width: WIDTH,
            height: HEIGHT,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: compliance_render::OFFSCREEN_FORMAT,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
        view_formats: &[],
    });
    let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
    // Pixels that differ between the two ways of drawing from `cam`.
    let copied_vs_drawn = |renderer: &mut compliance_render::Renderer, cam: &OrbitCamera| {
        let copied = gpu
            .render_rgba(renderer, &s, cam, WIDTH, HEIGHT)
            .expect("render");
        renderer
            .render(&gpu.device, &gpu.queue, &s, cam, &view, WIDTH, HEIGHT)
            .expect("render");
        let drawn = read_texture(gpu, &texture);
        drawn
            .pixels()
            .zip(copied.pixels())
            .filter(|(a, b)| a != b)
            .count()
    };
    let differ = copied_vs_drawn(&mut renderer, &camera());
    assert_eq!(differ, 0, "{differ} pixels differ");
    // And the copy follows a change of size.
    let small = gpu
        .render_rgba(&mut renderer, &s, &camera(), 320, 180)
        .expect("render");
    let mut fresh = gpu.renderer(1).expect("renderer");
    let small_fresh = gpu
        .render_rgba(&mut fresh, &s, &camera(), 320, 180)
        .expect("render");
    assert!(
        small == small_fresh,
        "a resized frame differs from a fresh renderer's"
    );
    // The cached background holds the base's shadow as the camera sees it:
    // it follows a change of camera.
    let turned = OrbitCamera {
        yaw_rad: 0.4,
        pitch_rad: 0.35,
        ..camera()
    };
    let after_turn = gpu
        .render_rgba(&mut renderer, &s, &turned, 320, 180)
        .expect("render");
    let mut fresh = gpu.renderer(1).expect("renderer");
    let turned_fresh = gpu
        .render_rgba(&mut fresh, &s, &turned, 320, 180)
        .expect("render");
    assert!(
        after_turn == turned_fresh,
        "a frame after a camera change differs from a fresh renderer's"
    );
    // From below the floor the shadow is drawn with the other translucent
    // parts, not into the background; both paths still agree.
    let below = OrbitCamera {
        pitch_rad: -0.4,
        ..camera()
    };
    let differ = copied_vs_drawn(&mut renderer, &below);
    assert_eq!(differ, 0, "from below: {differ} pixels differ");
}

fn luma(p: &Rgba<u8>) -> f32 {
    0.2126 * p[0] as f32 + 0.7152 * p[1] as f32 + 0.0722 * p[2] as f32
}

/// Runs of samples darker than 0.8 of the brightest sample within
/// `window` samples: the dark contour lines crossed along a path. Returns
/// the middle index of each run.
fn dark_runs(values: &[f32], window: usize) -> Vec<usize> {
    let mut runs = Vec::new();
    let mut start = None;
    for i in 0..values.len() {
        let lo = i.saturating_sub(window);
        let hi = (i + window).min(values.len() - 1);
        let base = values[lo..=hi].iter().copied().fold(0.0, f32::max);
        let dark = values[i] < 0.8 * base;
        match (dark, start) {
            (true, None) => start = Some(i),
            (false, Some(s0)) => {
                runs.push((s0 + i - 1) / 2);
                start = None;
            }
            _ => {}
        }
    }
    runs
}

#[test]
fn relief_shows_a_contour_line_at_every_jnd_level() {
    let Some(gpu) = gpu() else { return };
    // fig7 at 10 s: the fingertip is 12 mm along +y, its trail on x = 0.
    // Walking out from the peak along +x on the relief crosses Eq. 6's
    // K = 0.5 * 1.15^k for k = 1..7 (7 JND steps above 0.5 N/mm), at
    // r_k^2 = -10 ln(0.5 (1.15^k - 1)) mm^2: from 1.36 mm (k = 7) to
    // 5.09 mm (k = 1).
    let s = snapshot("fig7", 10.0);
    let g = &s.field;
    let relief = Relief::of(g);
    let cam = OrbitCamera {
        distance_m: 0.045,
        ..View::Top.camera(&s)
    };
    let mut renderer = gpu.renderer(4).expect("renderer");
    renderer.set_map_inset(false);
    let img = gpu
        .render_rgba(&mut renderer, &s, &cam, WIDTH, HEIGHT)
        .expect("render");
    let steps = 700;
    let radii_mm: Vec<f32> = (0..steps)
        .map(|i| 0.8 + 5.2 * i as f32 / steps as f32)
        .collect();
    let lumas: Vec<f32> = radii_mm
        .iter()
        .map(|r| {
            let u = r * 1e-3;
            let k = stiffness_at(g, u, 0.0).expect("inside");
            let px = cam
                .project(
                    relief.point(g, s.standard_height_m, u, 0.0, k),
                    WIDTH,
                    HEIGHT,
                )
                .expect("visible");
            luma(img.get_pixel(px.x as u32, px.y as u32))
        })
        .collect();
    let runs = dark_runs(&lumas, 40);
    // A line's darkening can break into two runs where the path crosses
    // it between pixel rows: runs closer than 0.25 mm (under 4 px here,
    // half the closest spacing of two levels) are one line.
    let mut found: Vec<f32> = Vec::new();
    for r in runs.iter().map(|i| radii_mm[*i]) {
        match found.last_mut() {
            Some(last) if r - *last < 0.25 => *last = 0.5 * (*last + r),
            _ => found.push(r),
        }
    }
    let expected: Vec<f32> = (1..=7)
        .rev()
        .map(|k| (-10.0 * (0.5 * (1.15f32.powi(k) - 1.0)).ln()).sqrt())
        .collect();
    assert_eq!(
        found.len(),
        7,
        "contour lines at {found:?} mm, expected {expected:?}"
    );
    for (f, e) in found.iter().zip(&expected) {
        assert!(
            (f - e).abs() < 0.2,
            "a contour at {f:.2} mm, expected {e:.2} mm"
        );
    }
}

#[test]
fn map_inset_shows_the_field_and_the_fingertip() {
    let Some(gpu) = gpu() else { return };
    let s = snapshot("fig7", 10.0);
    let g = &s.field;
    let cam = View::Iso.camera(&s);
    let mut renderer = gpu.renderer(4).expect("renderer");
    let with = gpu
        .render_rgba(&mut renderer, &s, &cam, WIDTH, HEIGHT)
        .expect("render");
    renderer.set_map_inset(false);
    let without = gpu
        .render_rgba(&mut renderer, &s, &cam, WIDTH, HEIGHT)
        .expect("render");
    let frame = MapFrame::of(g, WIDTH, HEIGHT);
    let frac = |x: f32, r: [f32; 2]| (x - r[0]) / (r[1] - r[0]);
    let at = |hand: [f32; 2]| {
        let p = frame.to_px(frac(hand[0], g.u_range_m), frac(hand[1], g.v_range_m));
        Vec2::new(p[0], p[1])
    };
    // The peak of Eq. 6 (the origin) in the map's top colour, a corner in
    // the bottom one.
    let peak = at([0.0, 0.0]);
    let best = best_pixel(&with, peak, 2, colormap::top_colour_u8());
    assert!(decode_colour(&best) >= 0.9, "map peak {best:?} at {peak}");
    let corner = at([g.u_range_m[0], g.v_range_m[0]]).clamp(
        Vec2::new(frame.min[0] + 3.0, frame.min[1] + 3.0),
        Vec2::new(frame.max[0] - 3.0, frame.max[1] - 3.0),
    );
    let c = with.get_pixel(corner.x as u32, corner.y as u32);
    assert!(decode_colour(c) <= 0.05, "map corner {c:?} at {corner}");
    // The fingertip (12 mm along y) is a white square on it.
    let f = s.world_to_hand(s.fingertip_world_m);
    let tip = at([f[0], f[1]]);
    let w = with.get_pixel(tip.x as u32, tip.y as u32);
    assert!(
        w[0] > 230 && w[1] > 230 && w[2] > 230,
        "fingertip {w:?} at {tip}"
    );
    // --no-map: the map's area shows no colour map.
    let shows_map = |img: &RgbaImage| {
        (frame.min[1] as u32..frame.max[1] as u32)
            .flat_map(|y| (frame.min[0] as u32..frame.max[0] as u32).map(move |x| (x, y)))
            .filter(|(x, y)| colour_distance(img.get_pixel(*x, *y), viridis_u8(0.0)) < 30.0)
            .count()
    };
    let area = ((frame.max[0] - frame.min[0]) * (frame.max[1] - frame.min[1])) as usize;
    assert!(
        shows_map(&with) > area / 2,
        "{} of {area}",
        shows_map(&with)
    );
    assert!(
        shows_map(&without) < area / 50,
        "{} of {area}",
        shows_map(&without)
    );
}

/// A uniform field (fig7-rotated: the same K everywhere) is one colour,
/// the map's middle (teal), on the relief, in the map inset and in the
/// colour bar: visible, and never the near-black low end it used to be.
#[test]
fn a_uniform_field_shows_in_the_maps_middle_colour() {
    let Some(gpu) = gpu() else { return };
    let s = snapshot("fig7-rotated", 30.0);
    assert!(
        colormap::is_uniform(s.field.min, s.field.max),
        "fig7-rotated's shown axis is no longer uniform: {}..{}",
        s.field.min,
        s.field.max
    );
    let img = render(gpu, &s, &camera());
    let count = |c: [u8; 3], tol: f32| img.pixels().filter(|p| colour_distance(p, c) < tol).count();
    let n = (WIDTH * HEIGHT) as f64;
    let mid = count(viridis_u8(0.5), 12.0) as f64 / n;
    let low = count(viridis_u8(0.0), 12.0) as f64 / n;
    // Measured on lavapipe (640x360): 7.3 % teal (relief, inset, bar), 0 %
    // low end; before uniform fields had their own colour: the reverse.
    assert!(
        mid > 0.04,
        "only {:.2} % of the frame in the middle colour",
        100.0 * mid
    );
    assert!(
        low < 0.001,
        "{:.2} % of the frame in the low-end colour",
        100.0 * low
    );
}
