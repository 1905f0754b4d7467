//! Sensors and the D/A converter: quantisation, seeded noise and sensor faults.

use rand::SeedableRng;
use rand_distr::{Distribution, Normal};
use rand_pcg::Pcg64Mcg;

/// A linear A/D or D/A converter over `[min, max]` with `bits` of resolution.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Quantizer {
    /// Lowest representable value.
    pub min: f64,
    /// Highest representable value.
    pub max: f64,
    /// Resolution in bits (0 disables quantisation, keeping the clamp).
    pub bits: u32,
}

impl Quantizer {
    /// Size of one code step.
    pub fn step(&self) -> f64 {
        if self.bits == 0 {
            0.0
        } else {
            (self.max - self.min) / ((1u64 << self.bits) - 1) as f64
        }
    }

    /// Clamps to the range and rounds to the nearest code. NaN maps to `min`.
    pub fn quantize(&self, v: f64) -> f64 {
        let v = if v.is_nan() {
            self.min
        } else {
            v.clamp(self.min, self.max)
        };
        let step = self.step();
        if step == 0.0 {
            v
        } else {
            self.min + ((v - self.min) / step).round() * step
        }
    }

    /// True when `v` lies outside the range (it would saturate).
    pub fn saturates(&self, v: f64) -> bool {
        v < self.min || v > self.max
    }
}

/// What can go wrong with one sensor channel.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum SensorFault {
    /// Works.
    #[default]
    None,
    /// Reads NaN (a disconnected channel).
    Dropout,
    /// Holds the value it had when the fault began.
    Stuck,
    /// Extra Gaussian noise with this standard deviation (sensor units, SI).
    Noisy(f64),
}

/// One sensor channel: noise, fault, A/D.
#[derive(Debug, Clone)]
pub struct SensorChannel {
    /// The converter.
    pub adc: Quantizer,
    /// Standard deviation of the always-present noise (SI).
    pub noise_std: f64,
    /// Injected fault.
    pub fault: SensorFault,
    stuck_value: Option<f64>,
}

impl SensorChannel {
    /// A healthy channel.
    pub fn new(adc: Quantizer, noise_std: f64) -> Self {
        Self {
            adc,
            noise_std,
            fault: SensorFault::None,
            stuck_value: None,
        }
    }

    /// Reads the true value `v`; may return NaN for a dropped-out channel.
    pub fn read(&mut self, v: f64, rng: &mut SensorRng) -> f64 {
        let mut x = v;
        if self.noise_std > 0.0 {
            x += self.noise_std * rng.standard_normal();
        }
        match self.fault {
            SensorFault::None => self.stuck_value = None,
            SensorFault::Dropout => return f64::NAN,
            SensorFault::Stuck => {
                let q = self.adc.quantize(x);
                return *self.stuck_value.get_or_insert(q);
            }
            SensorFault::Noisy(std) => x += std * rng.standard_normal(),
        }
        self.adc.quantize(x)
    }
}

/// Seeded random numbers for sensor noise and scripted operators.
#[derive(Debug, Clone)]
pub struct SensorRng {
    rng: Pcg64Mcg,
    normal: Normal<f64>,
}

impl SensorRng {
    /// A generator with a fixed seed: same seed, same stream.
    pub fn new(seed: u64) -> Self {
        Self {
            rng: Pcg64Mcg::seed_from_u64(seed),
            normal: Normal::new(0.0, 1.0).expect("unit normal"),
        }
    }

    /// One standard normal sample.
    pub fn standard_normal(&mut self) -> f64 {
        self.normal.sample(&mut self.rng)
    }

    /// One uniform sample in `[0, 1)`.
    pub fn uniform(&mut self) -> f64 {
        use rand::Rng;
        self.rng.random::<f64>()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn twelve_bit_step_and_clamp() {
        let q = Quantizer {
            min: -10.0,
            max: 10.0,
            bits: 12,
        };
        assert!((q.step() - 20.0 / 4095.0).abs() < 1e-15);
        assert_eq!(q.quantize(100.0), 10.0);
        assert_eq!(q.quantize(-100.0), -10.0);
        assert!((q.quantize(0.001) - 0.001).abs() <= q.step() / 2.0);
        assert_eq!(q.quantize(f64::NAN), -10.0);
    }

    #[test]
    fn faults_behave() {
        let mut rng = SensorRng::new(1);
        let mut ch = SensorChannel::new(
            Quantizer {
                min: -1.0,
                max: 1.0,
                bits: 12,
            },
            0.0,
        );
        ch.fault = SensorFault::Dropout;
        assert!(ch.read(0.5, &mut rng).is_nan());
        ch.fault = SensorFault::Stuck;
        let a = ch.read(0.5, &mut rng);
        let b = ch.read(-0.5, &mut rng);
        assert_eq!(a, b);
        ch.fault = SensorFault::None;
        assert!((ch.read(-0.5, &mut rng) + 0.5).abs() < 1e-3);
    }

    #[test]
    fn seeded_noise_reproduces() {
        let mut a = SensorRng::new(7);
        let mut b = SensorRng::new(7);
        for _ in 0..10 {
            assert_eq!(a.standard_normal().to_bits(), b.standard_normal().to_bits());
        }
    }
}
