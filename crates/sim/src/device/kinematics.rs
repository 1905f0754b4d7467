//! Kinematics and statics of the 6-6 Stewart platform.
//!
//! Frames: the *world* (base) frame has its origin at the centre of the base
//! joint circle, z up. The *hand* vector `h = [x, y, z, phi, theta, psi]` (metres
//! and radians, roll-pitch-yaw, `R = Rz(psi) Ry(theta) Rx(phi)`) is the pose of the
//! platform centre relative to the standard posture, so `h = 0` is the standard
//! posture. The *link* vector `l` holds each rod's displacement from its length in
//! the standard posture (metres).
//!
//! Eq. (2) of the paper, `dl/dt = J dh/dt`, uses the roll-pitch-yaw *rates*; the
//! analytic Jacobian here is exactly `∂l/∂h`, so it serves both the velocity map
//! and Newton's method. Eq. (1), statics, follows by virtual work: a wrench `w`
//! (force, and torques conjugate to the angle rates) and link forces `f` are
//! related by `w = J^T f`.

use nalgebra::{Matrix3, Matrix6, Rotation3, Vector3, Vector6};
use thiserror::Error;

/// Six-vector in hand coordinates: `[x, y, z, phi, theta, psi]` (m, rad).
pub type Hand = Vector6<f64>;
/// Six-vector over the links, one entry per cylinder (m, or N for forces).
pub type Links = Vector6<f64>;

/// Geometry of the manipulator, SI units.
#[derive(Debug, Clone, PartialEq)]
pub struct Geometry {
    /// Base joints in the world frame (m).
    pub base_joints_m: [Vector3<f64>; 6],
    /// Platform joints in the platform frame, whose origin is the platform centre (m).
    pub platform_joints_m: [Vector3<f64>; 6],
    /// Height of the platform centre above the base plane in the standard posture (m).
    pub standard_height_m: f64,
    /// Joint-to-joint length of each leg in the standard posture (m).
    pub standard_leg_length_m: [f64; 6],
    /// Lowest allowed link displacement (m, negative: shorter than standard).
    pub stroke_min_m: f64,
    /// Highest allowed link displacement (m).
    pub stroke_max_m: f64,
}

/// Parameters from which [`Geometry`] is built (the classic 6-6 layout).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GeometryParams {
    /// Radius of the base joint circle (m).
    pub base_radius_m: f64,
    /// Half the angular spacing of a base joint pair around 120 i degrees (rad).
    pub base_half_angle_rad: f64,
    /// Radius of the platform joint circle (m).
    pub platform_radius_m: f64,
    /// Half the angular spacing of a platform joint pair around 120 i degrees (rad).
    pub platform_half_angle_rad: f64,
    /// Standard height of the platform centre above the base plane (m).
    pub standard_height_m: f64,
    /// Usable stroke of each cylinder (m), centred on the standard posture.
    pub stroke_m: f64,
}

impl Default for GeometryParams {
    fn default() -> Self {
        Self {
            base_radius_m: 0.050,
            base_half_angle_rad: 15f64.to_radians(),
            platform_radius_m: 0.030,
            platform_half_angle_rad: 45f64.to_radians(),
            standard_height_m: 0.060,
            stroke_m: 0.050,
        }
    }
}

/// Why a kinematic computation failed.
#[derive(Debug, Clone, Error, PartialEq)]
pub enum KinematicsError {
    /// Forward kinematics did not converge within the iteration cap.
    #[error(
        "forward kinematics did not converge in {iterations} iterations (residual {residual_m:.3e} m)"
    )]
    NoConvergence {
        /// Iterations spent.
        iterations: usize,
        /// Final max-norm of the leg-length residual (m).
        residual_m: f64,
    },
    /// The Jacobian is singular (or nearly so) at this pose.
    #[error("Jacobian is singular at this pose (condition estimate {condition:.3e})")]
    Singular {
        /// Ratio of largest to smallest pivot magnitude found.
        condition: f64,
    },
    /// A link displacement lies outside the stroke.
    #[error(
        "leg {leg} needs displacement {displacement_mm:.3} mm, outside the stroke [{min_mm:.1}, {max_mm:.1}] mm"
    )]
    OutOfStroke {
        /// Leg index 0..6.
        leg: usize,
        /// Needed displacement (mm).
        displacement_mm: f64,
        /// Stroke minimum (mm).
        min_mm: f64,
        /// Stroke maximum (mm).
        max_mm: f64,
    },
    /// A non-finite number entered the computation.
    #[error("non-finite value in kinematics input")]
    NonFinite,
}

/// Rotation matrix for roll-pitch-yaw angles: `Rz(psi) Ry(theta) Rx(phi)`.
pub fn rotation_from_rpy(phi: f64, theta: f64, psi: f64) -> Matrix3<f64> {
    *Rotation3::from_euler_angles(phi, theta, psi).matrix()
}

/// Matrix `E` with `omega = E [phi', theta', psi']` for roll-pitch-yaw angles.
pub fn angular_velocity_from_rpy_rates(theta: f64, psi: f64) -> Matrix3<f64> {
    let (st, ct) = theta.sin_cos();
    let (sp, cp) = psi.sin_cos();
    Matrix3::new(cp * ct, -sp, 0.0, sp * ct, cp, 0.0, -st, 0.0, 1.0)
}

impl Geometry {
    /// Builds the 6-6 layout: leg `(i, +)` joins base angle `120 i + base_half` to
    /// platform angle `120 i + platform_half`, leg `(i, -)` the mirrored pair.
    /// The same platform with each joint moved by the offsets given (m; base
    /// joints, then platform joints in the platform frame): a built device's
    /// calibration error. The rods keep the standard lengths of `self`
    /// (the cylinders are the same parts), so with the rods at mid-stroke
    /// the real platform sits slightly off the nominal standard posture.
    pub fn with_joint_offsets(
        &self,
        base_m: &[Vector3<f64>; 6],
        platform_m: &[Vector3<f64>; 6],
    ) -> Self {
        let mut g = self.clone();
        for i in 0..6 {
            g.base_joints_m[i] += base_m[i];
            g.platform_joints_m[i] += platform_m[i];
        }
        g
    }

    /// Builds the geometry of the classic 6-6 layout.
    pub fn new(p: &GeometryParams) -> Self {
        let mut base = [Vector3::zeros(); 6];
        let mut plat = [Vector3::zeros(); 6];
        for i in 0..3 {
            let c = (120.0 * i as f64).to_radians();
            for (k, sign) in [(0usize, 1.0), (1, -1.0)] {
                let leg = 2 * i + k;
                let ab = c + sign * p.base_half_angle_rad;
                let ap = c + sign * p.platform_half_angle_rad;
                base[leg] =
                    Vector3::new(p.base_radius_m * ab.cos(), p.base_radius_m * ab.sin(), 0.0);
                plat[leg] = Vector3::new(
                    p.platform_radius_m * ap.cos(),
                    p.platform_radius_m * ap.sin(),
                    0.0,
                );
            }
        }
        let mut g = Self {
            base_joints_m: base,
            platform_joints_m: plat,
            standard_height_m: p.standard_height_m,
            standard_leg_length_m: [0.0; 6],
            stroke_min_m: -0.5 * p.stroke_m,
            stroke_max_m: 0.5 * p.stroke_m,
        };
        let h0 = Hand::zeros();
        for i in 0..6 {
            g.standard_leg_length_m[i] = g.leg_vector(&h0, i).norm();
        }
        g
    }

    /// World position of the platform centre for hand vector `h` (m).
    pub fn platform_centre_world(&self, h: &Hand) -> Vector3<f64> {
        Vector3::new(h[0], h[1], h[2] + self.standard_height_m)
    }

    /// World position of platform joint `i` for hand vector `h` (m).
    pub fn platform_joint_world(&self, h: &Hand, i: usize) -> Vector3<f64> {
        let r = rotation_from_rpy(h[3], h[4], h[5]);
        self.platform_centre_world(h) + r * self.platform_joints_m[i]
    }

    /// Vector from base joint `i` to platform joint `i` (m).
    fn leg_vector(&self, h: &Hand, i: usize) -> Vector3<f64> {
        self.platform_joint_world(h, i) - self.base_joints_m[i]
    }

    /// Joint-to-joint leg lengths (m).
    pub fn leg_lengths(&self, h: &Hand) -> [f64; 6] {
        std::array::from_fn(|i| self.leg_vector(h, i).norm())
    }

    /// Inverse kinematics without stroke check: link displacements `l(h)` (m).
    pub fn inverse_unchecked(&self, h: &Hand) -> Links {
        let lens = self.leg_lengths(h);
        Links::from_fn(|i, _| lens[i] - self.standard_leg_length_m[i])
    }

    /// Inverse kinematics with a stroke check.
    pub fn inverse(&self, h: &Hand) -> Result<Links, KinematicsError> {
        if h.iter().any(|v| !v.is_finite()) {
            return Err(KinematicsError::NonFinite);
        }
        let l = self.inverse_unchecked(h);
        self.check_stroke(&l)?;
        Ok(l)
    }

    /// Errors when any displacement lies outside the stroke.
    pub fn check_stroke(&self, l: &Links) -> Result<(), KinematicsError> {
        for (leg, &d) in l.iter().enumerate() {
            if d < self.stroke_min_m - 1e-12 || d > self.stroke_max_m + 1e-12 {
                return Err(KinematicsError::OutOfStroke {
                    leg,
                    displacement_mm: d * 1e3,
                    min_mm: self.stroke_min_m * 1e3,
                    max_mm: self.stroke_max_m * 1e3,
                });
            }
        }
        Ok(())
    }

    /// Analytic Jacobian `J = ∂l/∂h` (Eq. 2), rows = legs.
    pub fn jacobian(&self, h: &Hand) -> Matrix6<f64> {
        let r = rotation_from_rpy(h[3], h[4], h[5]);
        let e = angular_velocity_from_rpy_rates(h[4], h[5]);
        let centre = self.platform_centre_world(h);
        let mut j = Matrix6::zeros();
        for i in 0..6 {
            let ri = r * self.platform_joints_m[i];
            let v = centre + ri - self.base_joints_m[i];
            let n = v / v.norm();
            let m = ri.cross(&n);
            let ang = e.transpose() * m;
            for k in 0..3 {
                j[(i, k)] = n[k];
                j[(i, k + 3)] = ang[k];
            }
        }
        j
    }

    /// Forward kinematics by Newton-Raphson from `guess` (warm start).
    ///
    /// Stops when the leg residual is below `tolerance_m` (max-norm); fails after
    /// `max_iterations`, on a singular Jacobian, or on non-finite input.
    pub fn forward(
        &self,
        l: &Links,
        guess: &Hand,
        tolerance_m: f64,
        max_iterations: usize,
    ) -> Result<Hand, KinematicsError> {
        if l.iter().chain(guess.iter()).any(|v| !v.is_finite()) {
            return Err(KinematicsError::NonFinite);
        }
        let mut h = *guess;
        let mut residual_m = f64::INFINITY;
        for _ in 0..=max_iterations {
            let r = self.inverse_unchecked(&h) - l;
            residual_m = r.amax();
            if residual_m <= tolerance_m {
                // Converged, but near a singularity the leg lengths pin the
                // pose down only loosely: refuse a pose the readings cannot
                // resolve instead of returning it as if it were exact.
                let condition = jacobian_condition(&self.jacobian(&h));
                if !(condition <= FK_MAX_CONDITION) {
                    return Err(KinematicsError::Singular { condition });
                }
                return Ok(h);
            }
            let j = self.jacobian(&h);
            let step = solve6(&j, &r)?;
            h -= step;
            if h.iter().any(|v| !v.is_finite()) {
                return Err(KinematicsError::NonFinite);
            }
        }
        Err(KinematicsError::NoConvergence {
            iterations: max_iterations,
            residual_m,
        })
    }

    /// Link velocities for hand velocity `h_dot` at pose `h` (Eq. 2).
    pub fn link_velocity(&self, h: &Hand, h_dot: &Hand) -> Links {
        self.jacobian(h) * h_dot
    }
}

/// Largest 2-norm condition number of the Jacobian at which
/// [`Geometry::forward`] accepts its solution. In the device's working region
/// cond(J) is 50-120 (standard posture: 80); it passes 1e3 only within about
/// 3 deg of the yaw-90-deg singularity, where one 12-bit step of a leg reading
/// (12 um) can move the solved pose by millimetres.
pub const FK_MAX_CONDITION: f64 = 1e3;

/// 2-norm condition number of `j` (ratio of its extreme singular values;
/// infinite when singular or not finite).
pub fn jacobian_condition(j: &Matrix6<f64>) -> f64 {
    if j.iter().any(|v| !v.is_finite()) {
        return f64::INFINITY;
    }
    let s = j.singular_values();
    let (max, min) = (s.max(), s.min());
    if min > 0.0 { max / min } else { f64::INFINITY }
}

/// Solves `a x = b` by LU with partial pivoting; errors on a (near-)singular `a`.
pub fn solve6(a: &Matrix6<f64>, b: &Vector6<f64>) -> Result<Vector6<f64>, KinematicsError> {
    let lu = a.lu();
    let u = lu.u();
    let diag = u.diagonal();
    let max = diag.amax();
    let min = diag.iter().fold(f64::INFINITY, |m, v| m.min(v.abs()));
    let condition = if min > 0.0 { max / min } else { f64::INFINITY };
    if !(condition < 1e10) {
        return Err(KinematicsError::Singular { condition });
    }
    lu.solve(b).ok_or(KinematicsError::Singular { condition })
}

/// Eq. (1): wrench at the hand origin from link forces, `w = J^T f`.
pub fn wrench_from_link_forces(j: &Matrix6<f64>, link_forces_n: &Links) -> Hand {
    j.transpose() * link_forces_n
}

/// Inverse statics: the link forces that balance wrench `w`, `f = J^-T w`.
pub fn link_forces_from_wrench(j: &Matrix6<f64>, wrench: &Hand) -> Result<Links, KinematicsError> {
    solve6(&j.transpose(), wrench)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn geometry() -> Geometry {
        Geometry::new(&GeometryParams::default())
    }

    #[test]
    fn standard_leg_length_matches_design() {
        let g = geometry();
        for len in g.standard_leg_length_m {
            assert!((len * 1e3 - 66.35).abs() < 0.01, "leg {len}");
        }
    }

    #[test]
    fn rotation_convention_is_rz_ry_rx() {
        let (phi, theta, psi) = (0.1, -0.2, 0.3);
        let rx = Rotation3::from_axis_angle(&Vector3::x_axis(), phi);
        let ry = Rotation3::from_axis_angle(&Vector3::y_axis(), theta);
        let rz = Rotation3::from_axis_angle(&Vector3::z_axis(), psi);
        let expected = (rz * ry * rx).into_inner();
        assert!((rotation_from_rpy(phi, theta, psi) - expected).amax() < 1e-15);
    }

    /// Deterministic sample of poses across the workspace.
    fn workspace_poses() -> Vec<Hand> {
        let mut out = Vec::new();
        let mut s: u64 = 12345;
        let mut next = || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((s >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        };
        for _ in 0..500 {
            out.push(Hand::new(
                0.012 * next(),
                0.012 * next(),
                0.012 * next(),
                0.15 * next(),
                0.15 * next(),
                0.15 * next(),
            ));
        }
        out
    }

    #[test]
    fn ik_fk_round_trip_to_1e9_m_across_workspace() {
        let g = geometry();
        let mut worst = 0.0f64;
        for h in workspace_poses() {
            let l = g.inverse(&h).expect("pose in workspace");
            let h_fk = g
                .forward(&l, &Hand::zeros(), 1e-13, 50)
                .expect("fk converges");
            let pos_err = (h_fk.fixed_rows::<3>(0) - h.fixed_rows::<3>(0)).amax();
            let ang_err = (h_fk.fixed_rows::<3>(3) - h.fixed_rows::<3>(3)).amax();
            worst = worst.max(pos_err).max(ang_err * 0.03);
            assert!(pos_err < 1e-9, "position error {pos_err} at {h:?}");
            assert!(ang_err * 0.03 < 1e-9, "angle error {ang_err} rad at {h:?}");
        }
        assert!(worst < 1e-9);
    }

    #[test]
    fn jacobian_matches_finite_differences() {
        let g = geometry();
        for h in workspace_poses().into_iter().take(50) {
            let j = g.jacobian(&h);
            for k in 0..6 {
                let eps = 1e-7;
                let mut hp = h;
                hp[k] += eps;
                let mut hm = h;
                hm[k] -= eps;
                let col = (g.inverse_unchecked(&hp) - g.inverse_unchecked(&hm)) / (2.0 * eps);
                let err = (col - j.column(k)).amax();
                assert!(err < 1e-7, "column {k} differs by {err}");
            }
        }
    }

    #[test]
    fn statics_satisfy_virtual_work() {
        // Virtual work: w . dh == f . dl for any small motion dh, with w = J^T f.
        let g = geometry();
        let f = Links::new(1.0, -2.0, 0.5, 3.0, -1.5, 0.25);
        for h in workspace_poses().into_iter().take(20) {
            let j = g.jacobian(&h);
            let w = wrench_from_link_forces(&j, &f);
            let dh = Hand::new(1e-7, -2e-7, 1.5e-7, 3e-7, -1e-7, 2e-7);
            let dl = g.inverse_unchecked(&(h + dh)) - g.inverse_unchecked(&h);
            let work_hand = w.dot(&dh);
            let work_links = f.dot(&dl);
            assert!((work_hand - work_links).abs() < 1e-12 + 1e-6 * work_links.abs());
            let back = link_forces_from_wrench(&j, &w).unwrap();
            assert!((back - f).amax() < 1e-9);
        }
    }

    #[test]
    fn out_of_stroke_pose_is_an_error() {
        let g = geometry();
        let err = g
            .inverse(&Hand::new(0.0, 0.0, 0.040, 0.0, 0.0, 0.0))
            .unwrap_err();
        assert!(matches!(err, KinematicsError::OutOfStroke { .. }), "{err}");
    }

    #[test]
    fn fk_reports_non_convergence() {
        let g = geometry();
        let l = g
            .inverse(&Hand::new(0.01, 0.0, 0.0, 0.1, 0.0, 0.0))
            .unwrap();
        let err = g.forward(&l, &Hand::zeros(), 1e-15, 0).unwrap_err();
        assert!(matches!(err, KinematicsError::NoConvergence { .. }));
        assert!(
            g.forward(&Links::from_element(f64::NAN), &Hand::zeros(), 1e-12, 10)
                .is_err()
        );
    }

    /// Yaw 90 deg at z = -20 mm is a singular pose inside the stroke (links
    /// -7.2..14.3 mm): the six leg lengths no longer fix the pose.
    fn singular_pose() -> Hand {
        Hand::new(0.0, 0.0, -0.020, 0.0, 0.0, 90f64.to_radians())
    }

    #[test]
    fn fk_fails_near_a_reachable_singularity() {
        let g = geometry();
        let near_deg: [f64; 4] = [89.5, 89.9, 90.0, 90.3];
        for psi_deg in near_deg {
            let h = Hand::new(0.0, 0.0, -0.020, 0.0, 0.0, psi_deg.to_radians());
            let l = g.inverse(&h).expect("pose is inside the stroke");
            // Warm start one degree away, as the controller would have it.
            let guess = Hand::new(0.0, 0.0, -0.020, 0.0, 0.0, (psi_deg - 1.0).to_radians());
            let err = g.forward(&l, &guess, 1e-10, 20).unwrap_err();
            match err {
                KinematicsError::Singular { condition } => assert!(condition > FK_MAX_CONDITION),
                other => panic!("psi {psi_deg}: expected Singular, got {other}"),
            }
        }
        // Far enough away the same solver converges to the pose, within the
        // leg tolerance times cond(J) (1e-10 m x 645 at 85 deg).
        for psi_deg in [0.0f64, 30.0, 60.0, 85.0] {
            let h = Hand::new(0.001, -0.002, -0.020, 0.01, -0.02, psi_deg.to_radians());
            let l = g.inverse(&h).unwrap();
            let guess = Hand::new(0.0, 0.0, -0.020, 0.0, 0.0, (psi_deg - 1.0).to_radians());
            let got = g.forward(&l, &guess, 1e-10, 20).unwrap();
            assert!(
                (got - h).amax() < 1e-7,
                "psi {psi_deg}: {:?}",
                (got - h).amax()
            );
        }
        let c0 = jacobian_condition(&g.jacobian(&Hand::zeros()));
        assert!((75.0..85.0).contains(&c0), "standard posture cond {c0}");
        assert!(jacobian_condition(&g.jacobian(&singular_pose())) > 1e12);
    }

    #[test]
    fn stroke_ends_are_inside_and_beyond_them_is_reported() {
        let g = geometry();
        let at = |d: f64| {
            let mut l = Links::zeros();
            l[2] = d;
            g.check_stroke(&l)
        };
        assert!(at(g.stroke_min_m).is_ok() && at(g.stroke_max_m).is_ok());
        // The 1e-12 m allowance for round-off, up to and including its edge.
        assert!(at(g.stroke_min_m - 1e-12).is_ok() && at(g.stroke_max_m + 1e-12).is_ok());
        for (d, want_mm) in [
            (g.stroke_min_m - 1e-6, -25.001),
            (g.stroke_max_m + 1e-6, 25.001),
        ] {
            match at(d) {
                Err(KinematicsError::OutOfStroke {
                    leg,
                    displacement_mm,
                    min_mm,
                    max_mm,
                }) => {
                    assert_eq!(leg, 2);
                    assert!(
                        (displacement_mm - want_mm).abs() < 1e-9,
                        "{displacement_mm}"
                    );
                    assert!((min_mm + 25.0).abs() < 1e-9 && (max_mm - 25.0).abs() < 1e-9);
                }
                other => panic!("{d}: {other:?}"),
            }
        }
    }

    #[test]
    fn link_velocity_is_the_jacobian_times_the_hand_velocity() {
        let g = geometry();
        let h = Hand::new(0.002, -0.001, 0.003, 0.02, -0.01, 0.03);
        let h_dot = Hand::new(0.01, 0.02, -0.03, 0.1, 0.2, -0.1);
        let dt = 1e-7;
        let fd = (g.inverse_unchecked(&(h + h_dot * dt)) - g.inverse_unchecked(&h)) / dt;
        let v = g.link_velocity(&h, &h_dot);
        assert!((v - fd).amax() < 1e-6 * fd.amax(), "{v} vs {fd}");
        assert!(v.amax() > 1e-3);
    }

    #[test]
    fn singular_jacobian_is_reported() {
        let a = Matrix6::<f64>::zeros();
        assert!(matches!(
            solve6(&a, &Vector6::zeros()),
            Err(KinematicsError::Singular { .. })
        ));
    }

    /// A zero matrix is infinitely ill-conditioned (not 0/0 = NaN, which
    /// every comparison would let through).
    #[test]
    fn zero_matrix_condition_is_infinite() {
        let a = Matrix6::<f64>::zeros();
        assert_eq!(jacobian_condition(&a), f64::INFINITY);
        match solve6(&a, &Vector6::zeros()) {
            Err(KinematicsError::Singular { condition }) => {
                assert_eq!(condition, f64::INFINITY)
            }
            other => panic!("{other:?}"),
        }
        let mut nan = Matrix6::<f64>::identity();
        nan[(2, 3)] = f64::NAN;
        assert_eq!(jacobian_condition(&nan), f64::INFINITY);
    }

    /// `solve6` accepts a matrix with pivot ratio 1e9 and solves it exactly,
    /// refuses one at 1e11 and reports that ratio; the condition number is
    /// the ratio of the extreme singular values.
    #[test]
    fn solve6_refuses_pivot_ratios_beyond_1e10() {
        let b = Vector6::new(1.0, 2.0, 3.0, 4.0, 5.0, 6.0);
        let diag = |small: f64| {
            Matrix6::from_diagonal(&Vector6::new(2.0, 1.0, 1.0, 1.0, 1.0, 2.0 * small))
        };
        let x = solve6(&diag(1e-9), &b).expect("pivot ratio 1e9 is accepted");
        assert!((x[5] - 3e9).abs() < 1e-3, "{x}");
        assert!((x[0] - 0.5).abs() < 1e-15);
        match solve6(&diag(1e-11), &b) {
            Err(KinematicsError::Singular { condition }) => {
                assert!((condition / 1e11 - 1.0).abs() < 1e-9, "{condition}")
            }
            other => panic!("{other:?}"),
        }
        assert!((jacobian_condition(&diag(1e-3)) - 1e3).abs() < 1e-6);
    }
}
