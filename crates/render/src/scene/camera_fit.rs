//! [`fit`]: the camera that frames the whole device, base plate to relief
//! (the app's "fit view"), from the direction the view looks now.

use compliance_sim::Snapshot;
use glam::Vec3;

use crate::OrbitCamera;
use crate::scene::camera::{GROUND_Z_M, ZOOM_RANGE_M};
use crate::scene::relief::Relief;

/// Corners of the box around the device, its fingertip and its relief (world, m).
fn device_bounds(s: &Snapshot) -> (Vec3, Vec3) {
    let base_r = s.base_radius_m.max(0.01) + 0.012;
    let mut lo = Vec3::new(-base_r, -base_r, GROUND_Z_M);
    let mut hi = Vec3::new(base_r, base_r, GROUND_Z_M);
    let mut add = |p: Vec3| {
        if p.is_finite() {
            lo = lo.min(p);
            hi = hi.max(p);
        }
    };
    let tip = Vec3::from_array(s.fingertip_world_m);
    add(tip + Vec3::splat(0.01));
    add(tip - Vec3::splat(0.01));
    let g = &s.field;
    let relief = Relief::of(g);
    let sh = s.standard_height_m;
    for u in g.u_range_m {
        for v in g.v_range_m {
            let p = relief.point(g, sh, u, v, g.min);
            add(p);
            add(p + relief.up * relief.max_height_m());
        }
    }
    (lo, hi)
}

/// Fraction of the view's width and height the fitted device may fill.
const FIT_FILL: f32 = 0.9;

/// A camera looking from `from`'s direction (its yaw, and its elevation
/// kept within the limits) at the whole device, base plate to relief, in a
/// view of `aspect` (width / height): the nearest distance at which every
/// corner of the device's box lies within [`FIT_FILL`] of the view.
pub fn fit(s: &Snapshot, from: &OrbitCamera, aspect: f32) -> OrbitCamera {
    let (lo, hi) = device_bounds(s);
    let aspect = if aspect.is_finite() && aspect > 0.0 {
        aspect
    } else {
        1.0
    };
    let mut cam = OrbitCamera {
        target: 0.5 * (lo + hi),
        ..*from
    };
    cam.keep_in_scene();
    let (w, h) = ((1000.0 * aspect).round().max(1.0) as u32, 1000);
    let margin = 0.5 * (1.0 - FIT_FILL);
    let fits = |c: &OrbitCamera| {
        (0..8).all(|k| {
            let corner = Vec3::new(
                if k & 1 == 0 { lo.x } else { hi.x },
                if k & 2 == 0 { lo.y } else { hi.y },
                if k & 4 == 0 { lo.z } else { hi.z },
            );
            c.project(corner, w, h).is_some_and(|p| {
                let (x, y) = (p.x / w as f32, p.y / h as f32);
                (margin..=1.0 - margin).contains(&x) && (margin..=1.0 - margin).contains(&y)
            })
        })
    };
    // Bisection between the nearest and the farthest distance allowed.
    let (mut near, mut far) = ZOOM_RANGE_M;
    for _ in 0..24 {
        let mid = 0.5 * (near + far);
        cam.distance_m = mid;
        if fits(&cam) {
            far = mid;
        } else {
            near = mid;
        }
    }
    cam.distance_m = far;
    cam
}

#[cfg(test)]
mod tests {
    use super::*;

    fn snapshot(name: &str) -> Snapshot {
        let mut sim = compliance_sim::Simulation::new(
            compliance_sim::Scenario::load(name).expect("built-in"),
        );
        sim.run_until(2.0);
        sim.snapshot()
    }

    #[test]
    fn fit_frames_the_whole_device() {
        for name in ["fig7", "fig8", "free"] {
            let s = snapshot(name);
            let lost = OrbitCamera {
                target: Vec3::new(0.09, 0.09, 0.12),
                distance_m: 0.6,
                ..OrbitCamera::default()
            };
            let cam = fit(&s, &lost, 16.0 / 9.0);
            let (lo, hi) = device_bounds(&s);
            for x in [lo.x, hi.x] {
                for y in [lo.y, hi.y] {
                    for z in [lo.z, hi.z] {
                        let p = cam
                            .project(Vec3::new(x, y, z), 1280, 720)
                            .expect("in front");
                        assert!(
                            (0.0..=1280.0).contains(&p.x) && (0.0..=720.0).contains(&p.y),
                            "{name}: corner ({x}, {y}, {z}) at {p}"
                        );
                    }
                }
            }
            // Framed, not a speck: the device spans a good part of the view.
            let a = cam
                .project(Vec3::new(lo.x, 0.0, lo.z), 1280, 720)
                .expect("visible");
            let b = cam
                .project(Vec3::new(hi.x, 0.0, lo.z), 1280, 720)
                .expect("visible");
            assert!((a - b).length() > 250.0, "{name}: {a} {b}");
        }
    }
}
