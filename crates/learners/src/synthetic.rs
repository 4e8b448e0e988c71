//! Synthetic data with a planted linear model, for tests and benchmarks.

use imitation::seed::normal;
use imitation::{seed, Action, ActionSpace, Actor, Dataset, FeatureRow, FeatureSpace, Provenance};
use rand::Rng as _;

const PROVENANCE: Provenance = Provenance {
    iteration: 1,
    beta: 1.0,
    actor: Actor::Expert,
    episode: 0,
    step: 0,
};

/// Dense rows `x ~ N(0, 1)^d`, `y = w.x + b + noise`; returns the data and the planted `(w, b)`.
pub fn regression(n: usize, d: usize, noise: f64, seed: u64) -> (Dataset, Vec<f64>, f64) {
    let mut rng = seed::rng(seed, &[seed::salt::SYNTHETIC[0]]);
    let w: Vec<f64> = (0..d).map(|_| normal(&mut rng)).collect();
    let b = 0.5;
    let mut data = Dataset::new(FeatureSpace::Dense { dim: d }, ActionSpace::Continuous);
    let mut x = vec![0f32; d];
    for _ in 0..n {
        x.iter_mut().for_each(|v| *v = normal(&mut rng) as f32);
        let y: f64 = FeatureRow::Dense(&x).dot(&w) + b + noise * normal(&mut rng);
        data.push(
            FeatureRow::Dense(&x),
            Action::Continuous(y as f32),
            PROVENANCE,
        );
    }
    (data, w, b)
}

fn sparse_row(rng: &mut seed::Rng, d: usize, ones: usize, row: &mut Vec<u32>) {
    row.clear();
    row.extend(
        rand::seq::index::sample(rng, d, ones)
            .into_iter()
            .map(|j| j as u32),
    );
    row.sort_unstable();
}

/// Sparse binary rows with `ones` set features; output bit `k` is `w_k.x > 0` for planted
/// normal `w_k` (centred so that both answers are common).
pub fn buttons(n: usize, d: usize, ones: usize, outputs: u8, seed: u64) -> Dataset {
    let mut rng = seed::rng(seed, &[seed::salt::SYNTHETIC[1]]);
    let planted: Vec<Vec<f64>> = (0..outputs)
        .map(|_| (0..d).map(|_| normal(&mut rng)).collect())
        .collect();
    let centres: Vec<f64> = planted
        .iter()
        .map(|w| w.iter().sum::<f64>() / d as f64 * ones as f64)
        .collect();
    let mut data = Dataset::new(
        FeatureSpace::SparseBinary { dim: d },
        ActionSpace::Buttons(outputs),
    );
    let mut row = Vec::with_capacity(ones);
    for _ in 0..n {
        sparse_row(&mut rng, d, ones, &mut row);
        let x = FeatureRow::Sparse(&row);
        let bits = planted
            .iter()
            .zip(&centres)
            .enumerate()
            .fold(
                0u32,
                |bits, (k, (w, c))| if x.dot(w) > *c { bits | 1 << k } else { bits },
            );
        data.push(x, Action::Buttons(bits), PROVENANCE);
    }
    data
}

/// Binary rows (each feature set with probability `density`); the class is
/// `argmax_k W_k.x` for planted normal `W`.
pub fn classes(n: usize, d: usize, classes: u32, density: f64, seed: u64) -> Dataset {
    let mut rng = seed::rng(seed, &[seed::salt::SYNTHETIC[2]]);
    let planted: Vec<Vec<f64>> = (0..classes)
        .map(|_| (0..d).map(|_| normal(&mut rng)).collect())
        .collect();
    let mut data = Dataset::new(
        FeatureSpace::SparseBinary { dim: d },
        ActionSpace::Classes(classes),
    );
    let mut row: Vec<u32> = Vec::new();
    for _ in 0..n {
        row.clear();
        row.extend((0..d as u32).filter(|_| rng.random::<f64>() < density));
        let x = FeatureRow::Sparse(&row);
        let scores: Vec<f64> = planted.iter().map(|w| x.dot(w)).collect();
        let best = (0..classes as usize).fold(0, |b, k| if scores[k] > scores[b] { k } else { b });
        data.push(x, Action::Class(best as u32), PROVENANCE);
    }
    data
}

/// Fraction of rows of `data` on which `predict` gives the stored label.
pub fn accuracy(data: &Dataset, predict: impl Fn(FeatureRow<'_>) -> Action) -> f64 {
    let right = (0..data.len())
        .filter(|&i| predict(data.row(i)) == data.label(i))
        .count();
    right as f64 / data.len() as f64
}

/// Mean per-output accuracy of button predictions.
pub fn bit_accuracy(data: &Dataset, outputs: u8, predict: impl Fn(FeatureRow<'_>) -> u32) -> f64 {
    let mut right = 0usize;
    for i in 0..data.len() {
        let Action::Buttons(truth) = data.label(i) else {
            continue;
        };
        let same = !(predict(data.row(i)) ^ truth);
        right += (0..outputs).filter(|k| same >> k & 1 == 1).count();
    }
    right as f64 / (data.len() * usize::from(outputs)) as f64
}

/// Coefficient of determination of `predict` on `data`.
pub fn r2(data: &Dataset, predict: impl Fn(FeatureRow<'_>) -> f64) -> f64 {
    let ys: Vec<f64> = data
        .labels()
        .iter()
        .map(|a| a.as_continuous().map_or(f64::NAN, f64::from))
        .collect();
    let mean = ys.iter().sum::<f64>() / ys.len() as f64;
    let total: f64 = ys.iter().map(|y| (y - mean).powi(2)).sum();
    let residual: f64 = ys
        .iter()
        .enumerate()
        .map(|(i, y)| (y - predict(data.row(i))).powi(2))
        .sum();
    1.0 - residual / total
}
