//! Standard normal variates from a ChaCha8 stream (Box-Muller), so the crate needs no
//! distribution library and every run is reproducible from its seed.

use rand::Rng;
use rand_chacha::ChaCha8Rng;

/// A Box-Muller sampler that keeps the second variate of each pair.
#[derive(Debug, Clone)]
pub(crate) struct NormalSampler {
    rng: ChaCha8Rng,
    spare: Option<f64>,
}

impl NormalSampler {
    pub(crate) fn new(rng: ChaCha8Rng) -> Self {
        Self { rng, spare: None }
    }

    /// One N(0, 1) variate.
    pub(crate) fn sample(&mut self) -> f64 {
        if let Some(z) = self.spare.take() {
            return z;
        }
        // u1 in (0, 1] keeps ln finite.
        let u1: f64 = 1.0 - self.rng.random::<f64>();
        let u2: f64 = self.rng.random::<f64>();
        let r = (-2.0 * u1.ln()).sqrt();
        let (s, c) = (std::f64::consts::TAU * u2).sin_cos();
        self.spare = Some(r * s);
        r * c
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn moments_match_standard_normal() {
        let mut s = NormalSampler::new(ChaCha8Rng::seed_from_u64(7));
        let n = 200_000;
        let xs: Vec<f64> = (0..n).map(|_| s.sample()).collect();
        let mean = xs.iter().sum::<f64>() / n as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64;
        let within_1 = xs.iter().filter(|x| x.abs() < 1.0).count() as f64 / n as f64;
        assert!(mean.abs() < 0.01, "mean {mean}");
        assert!((var - 1.0).abs() < 0.01, "var {var}");
        assert!((within_1 - 0.6827).abs() < 0.005, "P(|z|<1) {within_1}");
    }
}
