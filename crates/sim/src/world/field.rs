//! Stiffness fields: the displayed stiffness `K(h)` as a function of position.
//!
//! A field is a base stiffness (a diagonal or a full symmetric positive-definite
//! 6x6 matrix) plus Gaussian bumps on single axes. Eq. (6) and Eq. (7) of the
//! paper are one bump each. Internally SI: N/m on translations, N m/rad on
//! rotations.

use nalgebra::{Matrix6, Vector3};

use crate::device::kinematics::Hand;

/// One of the six hand axes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Axis {
    /// Translation along x.
    X,
    /// Translation along y.
    Y,
    /// Translation along z.
    Z,
    /// Roll.
    Phi,
    /// Pitch.
    Theta,
    /// Yaw.
    Psi,
}

impl Axis {
    /// All six axes in hand-vector order.
    pub const ALL: [Axis; 6] = [Axis::X, Axis::Y, Axis::Z, Axis::Phi, Axis::Theta, Axis::Psi];

    /// Index into the hand vector.
    pub fn index(self) -> usize {
        self as usize
    }

    /// True for x, y, z.
    pub fn is_translation(self) -> bool {
        self.index() < 3
    }

    /// Lower-case name as used in scenario files.
    pub fn name(self) -> &'static str {
        ["x", "y", "z", "phi", "theta", "psi"][self.index()]
    }
}

/// A plane of two translation axes over which a bump varies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Plane {
    /// The x-y plane (Eq. 6).
    Xy,
    /// The y-z plane (Eq. 7).
    Yz,
    /// The x-z plane.
    Xz,
    /// All three coordinates (a spherical bump).
    Xyz,
}

impl Plane {
    /// Mask of the coordinates the plane spans.
    pub fn mask(self) -> [bool; 3] {
        match self {
            Plane::Xy => [true, true, false],
            Plane::Yz => [false, true, true],
            Plane::Xz => [true, false, true],
            Plane::Xyz => [true, true, true],
        }
    }

    /// The two in-plane axes (for two-axis planes), in order.
    pub fn axes(self) -> (Axis, Axis) {
        match self {
            Plane::Xy | Plane::Xyz => (Axis::X, Axis::Y),
            Plane::Yz => (Axis::Y, Axis::Z),
            Plane::Xz => (Axis::X, Axis::Z),
        }
    }

    /// Lower-case name.
    pub fn name(self) -> &'static str {
        match self {
            Plane::Xy => "xy",
            Plane::Yz => "yz",
            Plane::Xz => "xz",
            Plane::Xyz => "xyz",
        }
    }
}

/// A Gaussian bump `amplitude * exp(-|p - centre|^2 / width)` over a plane,
/// added to one axis' stiffness. With millimetres and `width_mm2 = 10` this is
/// exactly the paper's form.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bump {
    /// Which stiffness entry the bump adds to.
    pub axis: Axis,
    /// Peak added stiffness (N/m for translations, N m/rad for rotations).
    pub amplitude_si: f64,
    /// Centre of the bump in hand coordinates (m).
    pub centre_m: Vector3<f64>,
    /// The denominator of the exponent (m^2).
    pub width_m2: f64,
    /// Coordinates the distance is measured over.
    pub plane: Plane,
}

impl Bump {
    /// Value of the bump at hand position `p` (m).
    pub fn value(&self, p: &Vector3<f64>) -> f64 {
        let mask = self.plane.mask();
        let mut d2 = 0.0;
        for k in 0..3 {
            if mask[k] {
                let d = p[k] - self.centre_m[k];
                d2 += d * d;
            }
        }
        self.amplitude_si * (-d2 / self.width_m2).exp()
    }
}

/// The displayed stiffness as a function of the hand pose.
#[derive(Debug, Clone, PartialEq)]
pub struct StiffnessField {
    /// Base stiffness, symmetric positive definite (SI).
    pub base_si: Matrix6<f64>,
    /// Bumps added on the diagonal.
    pub bumps: Vec<Bump>,
}

impl StiffnessField {
    /// A diagonal field with the given per-axis stiffness (SI).
    pub fn diagonal(values_si: [f64; 6]) -> Self {
        Self {
            base_si: Matrix6::from_diagonal(&values_si.into()),
            bumps: Vec::new(),
        }
    }

    /// Eq. (6): `K_z = 1.0 exp(-(x^2 + y^2)/10) + 0.5` N/mm, `K_x = K_y = 0.1` N/mm.
    pub fn eq6(rotational_n_m_per_rad: f64) -> Self {
        let r = rotational_n_m_per_rad;
        let mut f = Self::diagonal([100.0, 100.0, 500.0, r, r, r]);
        f.bumps.push(Bump {
            axis: Axis::Z,
            amplitude_si: 1000.0,
            centre_m: Vector3::zeros(),
            width_m2: 10e-6,
            plane: Plane::Xy,
        });
        f
    }

    /// Eq. (7): `K_x = 1.5 exp(-(y^2 + (z + 10)^2)/10) + 0.5` N/mm; `K_y = 0.1`,
    /// `K_z = k_z_n_per_mm` so a pressing force can hold the platform down.
    pub fn eq7(k_z_n_per_mm: f64, rotational_n_m_per_rad: f64) -> Self {
        let r = rotational_n_m_per_rad;
        let mut f = Self::diagonal([500.0, 100.0, k_z_n_per_mm * 1e3, r, r, r]);
        f.bumps.push(Bump {
            axis: Axis::X,
            amplitude_si: 1500.0,
            centre_m: Vector3::new(0.0, 0.0, -0.010),
            width_m2: 10e-6,
            plane: Plane::Yz,
        });
        f
    }

    /// The stiffness matrix at hand pose `h` (SI).
    pub fn matrix_at(&self, h: &Hand) -> Matrix6<f64> {
        let p = Vector3::new(h[0], h[1], h[2]);
        let mut k = self.base_si;
        for b in &self.bumps {
            let i = b.axis.index();
            k[(i, i)] += b.value(&p);
        }
        k
    }

    /// Whether the base matrix couples `axis` to another axis (an
    /// off-diagonal entry in its row). Bumps only add to the diagonal.
    pub fn is_coupled(&self, axis: Axis) -> bool {
        let i = axis.index();
        (0..6).any(|k| k != i && self.base_si[(i, k)] != 0.0)
    }

    /// The stiffness felt pushing along `axis` at hand position `p` with
    /// the other five axes free (SI): `1 / (K^-1)_aa`, the ratio of a force
    /// along the axis alone to the displacement along it. Exactly the
    /// diagonal entry ([`Self::axis_value_at`]) where K does not couple the
    /// axis; below it where it does.
    pub fn felt_at(&self, axis: Axis, p: &Vector3<f64>) -> f64 {
        if !self.is_coupled(axis) {
            return self.axis_value_at(axis, p);
        }
        let h = Hand::new(p.x, p.y, p.z, 0.0, 0.0, 0.0);
        felt(&self.matrix_at(&h), axis)
    }

    /// Smallest and largest value [`Self::felt_at`] can take (SI): the
    /// felt stiffness grows with every diagonal entry (a Schur complement),
    /// so the bounds are those with the negative bumps, or the positive
    /// ones, all at their peaks. [`Self::axis_range`] where K does not
    /// couple the axis.
    pub fn felt_range(&self, axis: Axis) -> (f64, f64) {
        if !self.is_coupled(axis) {
            return self.axis_range(axis);
        }
        let (mut lo, mut hi) = (self.base_si, self.base_si);
        for b in &self.bumps {
            let i = b.axis.index();
            if b.amplitude_si >= 0.0 {
                hi[(i, i)] += b.amplitude_si;
            } else {
                lo[(i, i)] += b.amplitude_si;
            }
        }
        (felt(&lo, axis), felt(&hi, axis))
    }

    /// Diagonal entry for `axis` at hand position `p` (SI).
    pub fn axis_value_at(&self, axis: Axis, p: &Vector3<f64>) -> f64 {
        let i = axis.index();
        let mut v = self.base_si[(i, i)];
        for b in self.bumps.iter().filter(|b| b.axis == axis) {
            v += b.value(p);
        }
        v
    }

    /// Smallest and largest value the diagonal entry of `axis` takes (SI).
    pub fn axis_range(&self, axis: Axis) -> (f64, f64) {
        let i = axis.index();
        let base = self.base_si[(i, i)];
        let (mut lo, mut hi) = (base, base);
        for b in self.bumps.iter().filter(|b| b.axis == axis) {
            if b.amplitude_si >= 0.0 {
                hi += b.amplitude_si;
            } else {
                lo += b.amplitude_si;
            }
        }
        (lo, hi)
    }

    /// Checks the field is symmetric positive definite everywhere: base SPD and
    /// every axis' lowest possible diagonal value positive.
    pub fn validate(&self) -> Result<(), String> {
        if self.base_si.iter().any(|v| !v.is_finite()) {
            return Err("stiffness matrix has a non-finite entry".into());
        }
        if (self.base_si - self.base_si.transpose()).amax() > 1e-9 * self.base_si.amax().max(1.0) {
            return Err("stiffness matrix is not symmetric".into());
        }
        // Negative bumps lower the diagonal; the worst case must stay PD.
        let mut worst = self.base_si;
        for b in &self.bumps {
            if b.amplitude_si < 0.0 {
                let i = b.axis.index();
                worst[(i, i)] += b.amplitude_si;
            }
        }
        if worst.cholesky().is_none() {
            return Err("stiffness is not positive definite everywhere (base too small or a negative bump too deep)".into());
        }
        Ok(())
    }
}

/// `1 / (K^-1)_aa`, NaN where K cannot be inverted.
fn felt(k: &Matrix6<f64>, axis: Axis) -> f64 {
    let i = axis.index();
    let c = k
        .cholesky()
        .map(|ch| ch.inverse())
        .or_else(|| k.try_inverse());
    c.map_or(f64::NAN, |c| 1.0 / c[(i, i)])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eq6_peak_and_valley() {
        let f = StiffnessField::eq6(50.0);
        let peak = f.axis_value_at(Axis::Z, &Vector3::zeros());
        assert!((peak - 1500.0).abs() < 1e-9);
        let far = f.axis_value_at(Axis::Z, &Vector3::new(0.0, 0.012, 0.0));
        assert!((far - 500.0).abs() < 1e-3);
        // exp(-(1 + 4)/10) at x = 1 mm, y = 2 mm
        let v = f.axis_value_at(Axis::Z, &Vector3::new(0.001, 0.002, -0.003));
        assert!((v - (1000.0 * (-0.5f64).exp() + 500.0)).abs() < 1e-9);
        assert_eq!(f.axis_range(Axis::Z), (500.0, 1500.0));
    }

    #[test]
    fn eq7_peak_at_z_minus_10() {
        let f = StiffnessField::eq7(0.2, 50.0);
        let peak = f.axis_value_at(Axis::X, &Vector3::new(0.005, 0.0, -0.010));
        assert!((peak - 2000.0).abs() < 1e-9);
        assert!(f.validate().is_ok());
        // The other diagonal entries Eq. 7 leaves constant (N/m, N m/rad).
        let k = f.matrix_at(&Hand::zeros());
        assert_eq!(k[(1, 1)], 100.0);
        assert_eq!(k[(2, 2)], 200.0, "k_z_n_per_mm = 0.2 is 200 N/m");
        assert_eq!(
            StiffnessField::eq7(3.0, 50.0).matrix_at(&Hand::zeros())[(2, 2)],
            3000.0
        );
        assert_eq!((k[(3, 3)], k[(4, 4)], k[(5, 5)]), (50.0, 50.0, 50.0));
    }

    #[test]
    fn a_dip_lowers_the_range_and_must_stay_positive() {
        let mut f = StiffnessField::diagonal([100.0, 100.0, 500.0, 50.0, 50.0, 50.0]);
        let dip = Bump {
            axis: Axis::Z,
            amplitude_si: -300.0,
            centre_m: Vector3::zeros(),
            width_m2: 10e-6,
            plane: Plane::Xy,
        };
        f.bumps.push(dip);
        f.bumps.push(Bump {
            amplitude_si: 200.0,
            centre_m: Vector3::new(0.005, 0.0, 0.0),
            ..dip
        });
        assert_eq!(f.axis_range(Axis::Z), (200.0, 700.0));
        assert_eq!(f.axis_range(Axis::X), (100.0, 100.0));
        assert!(f.validate().is_ok());
        f.bumps[0].amplitude_si = -600.0;
        assert!(f.validate().is_err(), "a dip below zero stiffness accepted");
    }

    #[test]
    fn axes_split_into_translations_and_rotations() {
        let kinds: Vec<bool> = Axis::ALL.iter().map(|a| a.is_translation()).collect();
        assert_eq!(kinds, [true, true, true, false, false, false]);
        for (i, a) in Axis::ALL.iter().enumerate() {
            assert_eq!(a.index(), i);
        }
    }

    /// The names printed to users are the ones a scenario file accepts.
    #[test]
    fn names_are_what_scenario_files_parse() {
        #[derive(serde::Deserialize)]
        struct A {
            axis: Axis,
        }
        #[derive(serde::Deserialize)]
        struct P {
            plane: Plane,
        }
        for a in Axis::ALL {
            let parsed: A = toml::from_str(&format!("axis = '{}'", a.name())).unwrap();
            assert_eq!(parsed.axis, a);
        }
        for p in [Plane::Xy, Plane::Yz, Plane::Xz, Plane::Xyz] {
            let parsed: P = toml::from_str(&format!("plane = '{}'", p.name())).unwrap();
            assert_eq!(parsed.plane, p);
        }
    }

    #[test]
    fn felt_stiffness_of_a_rotated_matrix_is_the_schur_complement() {
        // Principal stiffnesses 100 and 500 N/m rotated 30 deg in x-z.
        let (c, s) = (30f64.to_radians().cos(), 30f64.to_radians().sin());
        let mut f = StiffnessField::diagonal([0.0, 100.0, 0.0, 50.0, 50.0, 50.0]);
        f.base_si[(0, 0)] = 100.0 * c * c + 500.0 * s * s;
        f.base_si[(2, 2)] = 100.0 * s * s + 500.0 * c * c;
        f.base_si[(0, 2)] = 400.0 * s * c;
        f.base_si[(2, 0)] = 400.0 * s * c;
        assert!(f.validate().is_ok());
        assert!(f.is_coupled(Axis::Z) && !f.is_coupled(Axis::Y));
        let p = Vector3::zeros();
        // (K^-1)_zz = s^2 / 100 + c^2 / 500.
        let expected = 1.0 / (s * s / 100.0 + c * c / 500.0);
        assert!((f.felt_at(Axis::Z, &p) - expected).abs() < 1e-9);
        assert!(f.felt_at(Axis::Z, &p) < f.axis_value_at(Axis::Z, &p));
        assert_eq!(f.felt_at(Axis::Y, &p), 100.0);
        let (lo, hi) = f.felt_range(Axis::Z);
        assert!((lo - expected).abs() < 1e-9 && (hi - expected).abs() < 1e-9);
        // A bump on K_zz raises the felt stiffness, and the range bounds it.
        f.bumps.push(Bump {
            axis: Axis::Z,
            amplitude_si: 300.0,
            centre_m: Vector3::zeros(),
            width_m2: 10e-6,
            plane: Plane::Xy,
        });
        let (lo, hi) = f.felt_range(Axis::Z);
        let at = f.felt_at(Axis::Z, &p);
        assert!(at > expected + 1.0 && (at - hi).abs() < 1e-9 && (lo - expected).abs() < 1e-9);
        // A dip on K_xx (a negative bump, elsewhere) lowers the felt K_z
        // through the coupling: the range's low end is the field at the
        // dip's peak, the high end stays the bump's.
        let dip_at = Vector3::new(0.02, 0.0, 0.0);
        f.bumps.push(Bump {
            axis: Axis::X,
            amplitude_si: -150.0,
            centre_m: dip_at,
            width_m2: 10e-6,
            plane: Plane::Xy,
        });
        let (lo, hi2) = f.felt_range(Axis::Z);
        let in_dip = f.felt_at(Axis::Z, &dip_at);
        assert!(in_dip < expected - 1.0, "{in_dip} vs {expected}");
        assert!((lo - in_dip).abs() < 1e-6, "{lo} vs {in_dip}");
        assert!((hi2 - hi).abs() < 1e-9, "{hi2} vs {hi}");
    }

    #[test]
    fn validate_rejects_non_spd() {
        let mut f = StiffnessField::diagonal([100.0; 6]);
        f.base_si[(0, 1)] = 500.0;
        f.base_si[(1, 0)] = 500.0;
        assert!(f.validate().is_err());
        let mut g = StiffnessField::diagonal([100.0; 6]);
        g.base_si[(0, 1)] = 5.0;
        assert!(g.validate().is_err(), "asymmetric accepted");
        // Round-off asymmetry (1e-8 N/m on entries of 1000 N/m) is symmetric
        // enough: the tolerance scales with the largest entry.
        let mut h = StiffnessField::diagonal([1000.0; 6]);
        h.base_si[(0, 1)] = 100.0;
        h.base_si[(1, 0)] = 100.0 + 1e-8;
        assert!(h.validate().is_ok(), "{:?}", h.validate());
    }
}
