//! Mean and 95% confidence interval of a per-episode metric.

use serde::Serialize;
use statrs::distribution::{ContinuousCDF, StudentsT};

/// Mean of a metric with a two-sided 95% Student-t confidence interval.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Summary {
    /// The (weighted) mean.
    pub mean: f64,
    /// The 95% confidence interval's lower end.
    pub ci_low: f64,
    /// Its upper end.
    pub ci_high: f64,
    /// Number of values (episodes, folds) behind the mean.
    pub n: usize,
}

/// The 97.5% quantile of Student's t with `dof` degrees of freedom.
pub fn t_quantile_975(dof: usize) -> f64 {
    StudentsT::new(0.0, 1.0, dof as f64)
        .expect("dof >= 1 is a valid Student t")
        .inverse_cdf(0.975)
}

impl Summary {
    /// Mean and CI of equally weighted values. With one value the interval is that value.
    pub fn of(values: &[f64]) -> Summary {
        let ones = vec![1.0; values.len()];
        Summary::weighted(values, &ones)
    }

    /// Weighted mean `sum w v / sum w` and its CI, from the ratio estimator's standard error
    /// `sqrt(n/(n-1) * sum w^2 (v - mean)^2) / sum w` (equal weights give the textbook `s/sqrt(n)`).
    pub fn weighted(values: &[f64], weights: &[f64]) -> Summary {
        assert_eq!(values.len(), weights.len());
        let n = values.len();
        if n == 0 {
            return Summary {
                mean: f64::NAN,
                ci_low: f64::NAN,
                ci_high: f64::NAN,
                n,
            };
        }
        let total: f64 = weights.iter().sum();
        let mean = values.iter().zip(weights).map(|(v, w)| v * w).sum::<f64>() / total;
        if n == 1 {
            return Summary {
                mean,
                ci_low: mean,
                ci_high: mean,
                n,
            };
        }
        let spread: f64 = values
            .iter()
            .zip(weights)
            .map(|(v, w)| (w * (v - mean)).powi(2))
            .sum();
        let se = (spread * n as f64 / (n - 1) as f64).sqrt() / total;
        let half = t_quantile_975(n - 1) * se;
        Summary {
            mean,
            ci_low: mean - half,
            ci_high: mean + half,
            n,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn t_quantiles_match_tables() {
        // Values from any Student t table.
        assert!((t_quantile_975(1) - 12.706).abs() < 1e-3);
        assert!((t_quantile_975(9) - 2.262).abs() < 1e-3);
        assert!((t_quantile_975(30) - 2.042).abs() < 1e-3);
    }

    #[test]
    fn interval_is_mean_plus_minus_t_times_standard_error() {
        let values = [2.0, 4.0, 4.0, 4.0, 5.0, 5.0, 7.0, 9.0];
        let s = Summary::of(&values);
        assert_eq!(s.mean, 5.0);
        // sample sd = sqrt(32/7); se = sd / sqrt(8); t(7) = 2.3646
        let half = 2.364_624 * (32.0f64 / 7.0).sqrt() / 8f64.sqrt();
        assert!((s.ci_high - 5.0 - half).abs() < 1e-5, "{s:?}");
        assert!((5.0 - s.ci_low - half).abs() < 1e-5);
        assert_eq!(s.n, 8);
    }

    #[test]
    fn weighted_mean_is_ratio_of_sums() {
        // Two words: 3 of 4 letters right, 1 of 2 right: 4/6 letters.
        let s = Summary::weighted(&[0.75, 0.5], &[4.0, 2.0]);
        assert!((s.mean - 4.0 / 6.0).abs() < 1e-12);
        assert!(s.ci_low < s.mean && s.mean < s.ci_high);
    }

    #[test]
    fn degenerate_inputs() {
        let one = Summary::of(&[3.0]);
        assert_eq!(
            (one.mean, one.ci_low, one.ci_high, one.n),
            (3.0, 3.0, 3.0, 1)
        );
        let same = Summary::of(&[1.0, 1.0, 1.0]);
        assert_eq!((same.ci_low, same.ci_high), (1.0, 1.0));
        assert!(Summary::of(&[]).mean.is_nan());
    }
}
