//! Principal axes of the translational stiffness: the 3x3 block of K as
//! three principal stiffnesses and the rotation of their axes, and back.
//!
//! `K_t = R diag(k) R^T`, with `R = R_z(yaw) R_y(pitch) R_x(roll)` (the
//! hand's own angle convention). A coupled K (fig7-rotated) is then three
//! numbers and three angles a person can read and edit; a diagonal one has
//! all angles zero and its diagonal as the stiffnesses, in x, y, z order.

use nalgebra::{Matrix3, Matrix6, Rotation3, SymmetricEigen};

/// The translational block of a stiffness matrix as principal values and
/// the rotation of their axes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PrincipalTranslation {
    /// Stiffness along each principal axis (N/m), the axes that `R` maps x,
    /// y and z to.
    pub stiffness_n_per_m: [f64; 3],
    /// Roll, pitch, yaw of `R` (rad).
    pub rpy_rad: [f64; 3],
}

impl PrincipalTranslation {
    /// The principal axes of `k`'s translational block. Each eigenvector is
    /// matched to the hand axis it lies closest to (so a small rotation
    /// keeps x, y, z in place) and turned to point along it; `R` is made a
    /// rotation. Where two stiffnesses are equal any axes in their plane
    /// are principal; these are the ones closest to the hand axes.
    pub fn of(k: &Matrix6<f64>) -> Self {
        let kt: Matrix3<f64> = k.fixed_view::<3, 3>(0, 0).into_owned();
        let kt = (kt + kt.transpose()) * 0.5;
        let off = (0..3).any(|r| (0..3).any(|c| r != c && kt[(r, c)] != 0.0));
        if !off {
            return Self {
                stiffness_n_per_m: [kt[(0, 0)], kt[(1, 1)], kt[(2, 2)]],
                rpy_rad: [0.0; 3],
            };
        }
        let e = SymmetricEigen::new(kt);
        // Greedy: the largest |component| of all picks first.
        let mut pairs: Vec<(f64, usize, usize)> = (0..3)
            .flat_map(|v| (0..3).map(move |a| (v, a)))
            .map(|(v, a)| (e.eigenvectors[(a, v)].abs(), v, a))
            .collect();
        pairs.sort_by(|x, y| y.0.total_cmp(&x.0));
        let (mut axis_of, mut used_v, mut used_a) = ([0usize; 3], [false; 3], [false; 3]);
        for (_, v, a) in pairs {
            if !used_v[v] && !used_a[a] {
                axis_of[a] = v;
                used_v[v] = true;
                used_a[a] = true;
            }
        }
        let mut r = Matrix3::zeros();
        let mut stiffness = [0.0; 3];
        for a in 0..3 {
            let v = axis_of[a];
            let mut col = e.eigenvectors.column(v).into_owned();
            if col[a] < 0.0 {
                col = -col;
            }
            r.set_column(a, &col);
            stiffness[a] = e.eigenvalues[v];
        }
        if r.determinant() < 0.0 {
            // Flip the axis least aligned with its hand axis.
            let a = (0..3)
                .min_by(|x, y| r[(*x, *x)].total_cmp(&r[(*y, *y)]))
                .unwrap_or(2);
            let col = -r.column(a).into_owned();
            r.set_column(a, &col);
        }
        let (roll, pitch, yaw) = Rotation3::from_matrix(&r).euler_angles();
        Self {
            stiffness_n_per_m: stiffness,
            rpy_rad: [roll, pitch, yaw],
        }
    }

    /// `R diag(k) R^T` (N/m).
    pub fn matrix(&self) -> Matrix3<f64> {
        let [roll, pitch, yaw] = self.rpy_rad;
        let r = Rotation3::from_euler_angles(roll, pitch, yaw);
        r.matrix() * Matrix3::from_diagonal(&self.stiffness_n_per_m.into()) * r.matrix().transpose()
    }

    /// `k` with its translational block replaced by [`Self::matrix`]; the
    /// rotational block and the translation-rotation coupling are kept.
    pub fn apply_to(&self, k: &Matrix6<f64>) -> Matrix6<f64> {
        let mut out = *k;
        out.fixed_view_mut::<3, 3>(0, 0).copy_from(&self.matrix());
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn with_block(kt: Matrix3<f64>) -> Matrix6<f64> {
        let mut k = Matrix6::from_diagonal(&[0.0, 0.0, 0.0, 50.0, 50.0, 50.0].into());
        k.fixed_view_mut::<3, 3>(0, 0).copy_from(&kt);
        k
    }

    #[test]
    fn a_diagonal_block_is_its_own_principal_axes() {
        let k = with_block(Matrix3::from_diagonal(&[100.0, 200.0, 500.0].into()));
        let p = PrincipalTranslation::of(&k);
        assert_eq!(p.stiffness_n_per_m, [100.0, 200.0, 500.0]);
        assert_eq!(p.rpy_rad, [0.0; 3]);
        assert_eq!(p.apply_to(&k), k);
    }

    #[test]
    fn rotations_are_recovered_and_round_trip() {
        for (k3, rpy) in [
            ([100.0, 200.0, 500.0], [0.0, 30f64.to_radians(), 0.0]),
            ([100.0, 100.0, 500.0], [0.0, -30f64.to_radians(), 0.0]),
            ([150.0, 300.0, 600.0], [0.2, -0.3, 0.4]),
            ([800.0, 120.0, 300.0], [-0.5, 0.1, -0.25]),
        ] {
            let given = PrincipalTranslation {
                stiffness_n_per_m: k3,
                rpy_rad: rpy,
            };
            let k = with_block(given.matrix());
            let found = PrincipalTranslation::of(&k);
            let back = found.apply_to(&k);
            assert!((back - k).amax() < 1e-9, "{k3:?} {rpy:?}: {found:?}");
            // Distinct stiffnesses: the same axes and angles come back.
            if k3[0] != k3[1] {
                for i in 0..3 {
                    assert!(
                        (found.stiffness_n_per_m[i] - k3[i]).abs() < 1e-9,
                        "{found:?}"
                    );
                    assert!((found.rpy_rad[i] - rpy[i]).abs() < 1e-9, "{found:?}");
                }
            }
        }
    }
}
