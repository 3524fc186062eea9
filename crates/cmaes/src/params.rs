//! Strategy parameters derived from the dimension, lambda and mu (Hansen's tutorial,
//! arXiv:1604.00772, Table 1, with pycma's rank-mu learning rate).

/// Learning rates, weights and constants of one configuration.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct StrategyParameters {
    pub(crate) lambda: usize,
    pub(crate) mu: usize,
    /// Recombination weights, best first: `mu` positive (sum 1), then `lambda - mu` non-positive.
    pub(crate) weights: Vec<f64>,
    pub(crate) mu_eff: f64,
    pub(crate) c_sigma: f64,
    pub(crate) d_sigma: f64,
    pub(crate) c_c: f64,
    pub(crate) c_1: f64,
    pub(crate) c_mu: f64,
    /// E||N(0, I)||.
    pub(crate) chi_n: f64,
}

impl StrategyParameters {
    pub(crate) fn new(n: usize, lambda: usize, mu: usize, active: bool) -> Self {
        let nf = n as f64;
        let raw: Vec<f64> = (1..=lambda)
            .map(|i| (mu as f64 + 0.5).ln() - (i as f64).ln())
            .collect();
        let (pos, neg) = raw.split_at(mu);
        let sum_pos: f64 = pos.iter().sum();
        let mu_eff = sum_pos.powi(2) / pos.iter().map(|w| w * w).sum::<f64>();
        let c_sigma = (mu_eff + 2.0) / (nf + mu_eff + 5.0);
        let d_sigma = 1.0 + 2.0 * (((mu_eff - 1.0) / (nf + 1.0)).sqrt() - 1.0).max(0.0) + c_sigma;
        let c_c = (4.0 + mu_eff / nf) / (nf + 4.0 + 2.0 * mu_eff / nf);
        let alpha_cov = 2.0;
        let c_1 = alpha_cov / ((nf + 1.3).powi(2) + mu_eff);
        let c_mu = (1.0 - c_1).min(
            alpha_cov * (0.25 + mu_eff + 1.0 / mu_eff - 2.0)
                / ((nf + 2.0).powi(2) + alpha_cov * mu_eff / 2.0),
        );
        let mut weights: Vec<f64> = pos.iter().map(|w| w / sum_pos).collect();
        let sum_neg: f64 = neg.iter().map(|w| w.abs()).sum();
        if active && sum_neg > 0.0 {
            let mu_eff_neg = sum_neg.powi(2) / neg.iter().map(|w| w * w).sum::<f64>();
            let alpha_mu = 1.0 + c_1 / c_mu;
            let alpha_mu_eff = 1.0 + 2.0 * mu_eff_neg / (mu_eff + 2.0);
            let alpha_posdef = (1.0 - c_1 - c_mu) / (nf * c_mu);
            let scale = alpha_mu.min(alpha_mu_eff).min(alpha_posdef) / sum_neg;
            weights.extend(neg.iter().map(|w| w * scale));
        } else {
            weights.extend(std::iter::repeat_n(0.0, neg.len()));
        }
        let chi_n = nf.sqrt() * (1.0 - 1.0 / (4.0 * nf) + 1.0 / (21.0 * nf * nf));
        Self {
            lambda,
            mu,
            weights,
            mu_eff,
            c_sigma,
            d_sigma,
            c_c,
            c_1,
            c_mu,
            chi_n,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ten_d_defaults_match_the_tutorial() {
        let p = StrategyParameters::new(10, 10, 5, true);
        let pos: f64 = p.weights[..5].iter().sum();
        assert!((pos - 1.0).abs() < 1e-12);
        assert!(p.weights[..5].windows(2).all(|w| w[0] > w[1]));
        assert!(p.weights[5..].iter().all(|w| *w < 0.0));
        // mu_eff for lambda = 10, mu = 5 is about 3.17.
        assert!((p.mu_eff - 3.1672).abs() < 1e-3, "mu_eff {}", p.mu_eff);
        // The negative weights never make C indefinite: c_mu * sum|w-| <= 1 - c_1 - c_mu (times n).
        let neg: f64 = p.weights[5..].iter().map(|w| w.abs()).sum();
        assert!(neg * p.c_mu * 10.0 <= 1.0 - p.c_1 - p.c_mu + 1e-12);
    }

    #[test]
    fn passive_weights_are_zero_beyond_mu() {
        let p = StrategyParameters::new(3, 50, 15, false);
        assert!(p.weights[15..].iter().all(|w| *w == 0.0));
        assert_eq!(p.weights.len(), 50);
    }
}
