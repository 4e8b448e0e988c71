//! Each learner against a closed-form or brute-force answer, and its refusals of bad input.

use imitation::{
    Action, ActionSpace, Actor, Dataset, FeatureRow, FeatureSpace, Learner, Policy, Provenance,
};
use learners::model_file::{self, SavedModel};
use learners::multiclass::pairs;
use learners::svm::{train_binary, train_binary_dual, BinarySvm};
use learners::{
    synthetic, LinearSvm, Multiclass, MulticlassModel, MulticlassWarm, Reduction, Ridge,
    RidgeStats, Solver, SvmParams,
};

const P: Provenance = Provenance {
    iteration: 1,
    beta: 1.0,
    actor: Actor::Expert,
    episode: 0,
    step: 0,
};

/// Ridge by the book, in f64: centre, form `(Xc^T Xc / n + lambda/2 I) w = Xc^T yc / n`, and solve
/// by Gaussian elimination with partial pivoting.
fn ridge_by_the_book(data: &Dataset, lambda: f64) -> (Vec<f64>, f64) {
    let (n, d) = (data.len(), data.feature_space().dim());
    let x: Vec<Vec<f64>> = (0..n)
        .map(|i| match data.row(i) {
            FeatureRow::Dense(v) => v.iter().map(|&a| f64::from(a)).collect(),
            FeatureRow::Sparse(_) => unreachable!(),
        })
        .collect();
    let y: Vec<f64> = data
        .labels()
        .iter()
        .map(|a| a.as_continuous().map_or(0.0, f64::from))
        .collect();
    let mx: Vec<f64> = (0..d)
        .map(|j| x.iter().map(|r| r[j]).sum::<f64>() / n as f64)
        .collect();
    let my = y.iter().sum::<f64>() / n as f64;
    let mut a = vec![vec![0.0; d + 1]; d];
    for j in 0..d {
        for k in 0..d {
            a[j][k] = (0..n)
                .map(|i| (x[i][j] - mx[j]) * (x[i][k] - mx[k]))
                .sum::<f64>()
                / n as f64;
        }
        a[j][j] += lambda / 2.0;
        a[j][d] = (0..n).map(|i| (x[i][j] - mx[j]) * (y[i] - my)).sum::<f64>() / n as f64;
    }
    for col in 0..d {
        let pivot = (col..d)
            .max_by(|&p, &q| a[p][col].abs().total_cmp(&a[q][col].abs()))
            .unwrap();
        a.swap(col, pivot);
        for row in 0..d {
            if row != col {
                let f = a[row][col] / a[col][col];
                let pivot_row = a[col].clone();
                for (x, p) in a[row][col..=d].iter_mut().zip(&pivot_row[col..=d]) {
                    *x -= f * p;
                }
            }
        }
    }
    let w: Vec<f64> = (0..d).map(|j| a[j][d] / a[j][j]).collect();
    let b = my - w.iter().zip(&mx).map(|(w, m)| w * m).sum::<f64>();
    (w, b)
}

fn assert_close(a: &[f64], b: &[f64], tol: f64, what: &str) {
    assert_eq!(a.len(), b.len());
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        assert!(
            (x - y).abs() <= tol * (1.0 + y.abs()),
            "{what}[{i}]: {x} vs {y}"
        );
    }
}

#[test]
fn ridge_matches_the_normal_equations() {
    // d = 300 spans two column blocks of the Gram accumulation.
    for (n, d, lambda) in [(60, 5, 1e-3), (40, 8, 0.5), (500, 300, 1e-3)] {
        let (data, _, _) = synthetic::regression(n, d, 0.3, n as u64);
        let model = Ridge { lambda }.fit(&data).unwrap();
        let (w, b) = ridge_by_the_book(&data, lambda);
        assert_close(&model.weights, &w, 1e-8, "weights");
        assert_close(&[model.bias], &[b], 1e-8, "bias");
    }
}

#[test]
fn ridge_recovers_a_planted_model() {
    let (data, w, b) = synthetic::regression(3_000, 20, 0.01, 5);
    let model = Ridge::default().fit(&data).unwrap();
    assert_close(&model.weights, &w, 2e-3, "planted weights");
    assert!((model.bias - b).abs() < 2e-3);
    assert!(synthetic::r2(&data, |x| model.predict(x)) > 0.999);
}

/// The same rows with each label's numbers: output `m` of row `i` is output 0's data with its
/// label scaled and shifted by `m`, so each output is a regression of its own.
fn several_outputs(one: &Dataset, outputs: usize) -> Dataset {
    let space = ActionSpace::Reals(outputs as u8);
    let mut data = Dataset::new(one.feature_space(), space);
    for i in 0..one.len() {
        let y = one.label(i).as_continuous().unwrap();
        let values: Vec<f32> = (0..outputs)
            .map(|m| y * (m as f32 + 1.0) - m as f32)
            .collect();
        data.push(
            one.row(i),
            Action::Reals(imitation::Reals::new(&values).unwrap()),
            P,
        );
    }
    data
}

#[test]
fn ridge_of_several_outputs_fits_each_as_ridge_of_one_does() {
    let (one, _, _) = synthetic::regression(2_000, 30, 0.1, 4);
    let several = several_outputs(&one, 3);
    let model = Ridge::default().fit(&several).unwrap();
    assert_eq!(model.outputs(), 3);
    assert_eq!(model.action_space(), ActionSpace::Reals(3));
    for m in 0..3 {
        let mut alone = Dataset::new(several.feature_space(), ActionSpace::Continuous);
        for i in 0..several.len() {
            let Action::Reals(r) = several.label(i) else {
                panic!("a label of several numbers")
            };
            alone.push(several.row(i), Action::Continuous(r.as_slice()[m]), P);
        }
        let single = Ridge::default().fit(&alone).unwrap();
        let (weights, bias) = match m {
            0 => (&model.weights, model.bias),
            _ => (&model.further[m - 1].weights, model.further[m - 1].bias),
        };
        assert_close(weights, &single.weights, 1e-12, "output weights");
        assert_close(&[bias], &[single.bias], 1e-12, "output bias");
    }
    let first = Ridge::default().fit(&one).unwrap();
    // It acts with all its numbers, and its file reads back as it was.
    match model.act(several.row(0)) {
        Action::Reals(r) => assert_eq!(r.as_slice().len(), 3),
        other => panic!("acted {other:?}"),
    }
    let saved = SavedModel::Ridge(model.clone());
    let dir = std::env::temp_dir().join(format!("ridge-several-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("model.json");
    model_file::save(&path, &saved).unwrap();
    assert_eq!(model_file::load(&path).unwrap(), saved);
    assert_eq!(saved.action_space(), ActionSpace::Reals(3));
    // A one-output model's file does not name the further outputs.
    model_file::save(&path, &SavedModel::Ridge(first)).unwrap();
    assert!(!std::fs::read_to_string(&path).unwrap().contains("further"));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn incremental_ridge_equals_a_fit_from_scratch() {
    let (all, _, _) = synthetic::regression(5_000, 250, 0.5, 9);
    let mut growing = Dataset::new(all.feature_space(), all.action_space());
    let mut stats = RidgeStats::default();
    let mut last = None;
    for range in [0..700, 700..3_100, 3_100..5_000] {
        growing.append(&all.select(range));
        last = Some(
            Ridge::default()
                .fit_incremental(&growing, &mut stats)
                .unwrap(),
        );
    }
    let scratch = Ridge::default().fit(&all).unwrap();
    let last = last.unwrap();
    assert_close(&last.weights, &scratch.weights, 1e-9, "weights");
    assert_close(&[last.bias], &[scratch.bias], 1e-9, "bias");
}

#[test]
fn svm_reaches_a_planted_separator() {
    let train = synthetic::buttons(20_000, 2_000, 40, 3, 1);
    let (fit, held) = (train.select(0..16_000), train.select(16_000..20_000));
    let model = LinearSvm::default().fit_warm(&fit, &mut None, 7).unwrap();
    let on_train = synthetic::bit_accuracy(&fit, 3, |x| model.predict_bits(x));
    let on_held = synthetic::bit_accuracy(&held, 3, |x| model.predict_bits(x));
    assert!(on_train > 0.95, "training accuracy {on_train}");
    assert!(on_held > 0.9, "held-out accuracy {on_held}");
}

#[test]
fn svm_separates_a_separable_toy_problem_exactly() {
    // Points with x0 set are positive; x1-only points are negative.
    let mut d = Dataset::new(
        FeatureSpace::SparseBinary { dim: 3 },
        ActionSpace::Buttons(1),
    );
    for k in 0..200 {
        let row: &[u32] = if k % 2 == 0 { &[0, 2] } else { &[1, 2] };
        d.push(
            FeatureRow::Sparse(row),
            Action::Buttons(u32::from(k % 2 == 0)),
            P,
        );
    }
    let model = LinearSvm::default().fit_warm(&d, &mut None, 1).unwrap();
    assert_eq!(
        synthetic::bit_accuracy(&d, 1, |x| model.predict_bits(x)),
        1.0
    );
    let w = &model.outputs[0].weights;
    assert!(w[0] > 0.0 && w[1] < 0.0, "{w:?}");
}

/// The primal objective `(lambda/2)|w|^2 + mean hinge` of one output of a button model.
fn button_objective(data: &Dataset, svm: &BinarySvm, k: usize, lambda: f64) -> f64 {
    let hinge: f64 = (0..data.len())
        .map(|i| {
            let y = match data.label(i) {
                Action::Buttons(bits) if bits >> k & 1 == 1 => 1.0,
                _ => -1.0,
            };
            (1.0 - y * svm.decision(data.row(i))).max(0.0)
        })
        .sum();
    let norm2: f64 = svm.weights.iter().map(|w| w * w).sum();
    0.5 * lambda * norm2 + hinge / data.len() as f64
}

#[test]
fn the_dual_button_solver_reaches_the_optimum_and_warm_starts_on_a_grown_aggregate() {
    let data = synthetic::buttons(6_000, 600, 20, 3, 21);
    let lambda = 1e-3;
    let dual = LinearSvm {
        params: SvmParams {
            lambda,
            ..SvmParams::default()
        },
        solver: Solver::DUAL,
        ..LinearSvm::default()
    };
    let sgd = LinearSvm {
        solver: Solver::Sgd,
        ..dual
    };
    let exact = dual.fit(&data, &mut Default::default(), 1).unwrap();
    let approximate = sgd.fit(&data, &mut Default::default(), 1).unwrap();
    for k in 0..3 {
        let (e, a) = (
            button_objective(&data, &exact.outputs[k], k, lambda),
            button_objective(&data, &approximate.outputs[k], k, lambda),
        );
        assert!(e <= a * 1.001, "output {k}: dual {e}, SGD {a}");
    }
    // A fit on the first half, then on the whole: the same optimum as a cold fit on the whole.
    let mut warm = Default::default();
    dual.fit(&data.select(0..3_000), &mut warm, 1).unwrap();
    let grown = dual.fit(&data, &mut warm, 1).unwrap();
    for k in 0..3 {
        let (g, e) = (
            button_objective(&data, &grown.outputs[k], k, lambda),
            button_objective(&data, &exact.outputs[k], k, lambda),
        );
        assert!((g - e).abs() <= 0.01 * e, "output {k}: warm {g}, cold {e}");
    }
    let classes = synthetic::classes(100, 10, 3, 0.3, 1);
    assert!(dual.fit(&classes, &mut Default::default(), 1).is_err());
}

#[test]
fn a_weighted_button_is_pressed_more_often_and_the_others_do_not_change() {
    let data = synthetic::buttons(4_000, 400, 20, 3, 5);
    let plain = LinearSvm {
        solver: Solver::DUAL,
        ..LinearSvm::default()
    };
    let mut weights = plain.positive_weights;
    weights[1] = 4.0;
    let weighted = LinearSvm {
        positive_weights: weights,
        ..plain
    };
    let (a, b) = (
        plain.fit(&data, &mut Default::default(), 1).unwrap(),
        weighted.fit(&data, &mut Default::default(), 1).unwrap(),
    );
    let presses = |model: &learners::LinearSvmModel, k: u32| {
        (0..data.len())
            .filter(|&r| model.predict_bits(data.row(r)) >> k & 1 == 1)
            .count()
    };
    assert!(
        presses(&b, 1) > presses(&a, 1),
        "weighted {} against plain {}",
        presses(&b, 1),
        presses(&a, 1)
    );
    assert_eq!(
        a.outputs[0], b.outputs[0],
        "an unweighted button is untouched"
    );
    // SGD weighs them too.
    let (sgd_plain, sgd_weighted) = (
        LinearSvm {
            solver: Solver::Sgd,
            ..plain
        },
        LinearSvm {
            solver: Solver::Sgd,
            ..weighted
        },
    );
    let (c, d) = (
        sgd_plain.fit(&data, &mut Default::default(), 1).unwrap(),
        sgd_weighted.fit(&data, &mut Default::default(), 1).unwrap(),
    );
    assert!(presses(&d, 1) > presses(&c, 1));
    assert_eq!(c.outputs[0], d.outputs[0]);
    // Weights must be positive.
    weights[1] = 0.0;
    let zero = LinearSvm {
        positive_weights: weights,
        ..plain
    };
    let message = zero.check().unwrap_err().to_string();
    assert!(message.contains("positive_weights"), "{message}");
}

#[test]
fn svm_warm_start_continues_from_the_previous_weights() {
    let data = synthetic::buttons(4_000, 500, 20, 2, 3);
    let learner = LinearSvm {
        params: SvmParams {
            warm_start: true,
            ..SvmParams::default()
        },
        solver: Solver::Sgd,
        ..LinearSvm::default()
    };
    let mut warm = None;
    let first = learner
        .fit_warm(&data.select(0..2_000), &mut warm, 1)
        .unwrap();
    let second = learner.fit_warm(&data, &mut warm, 2).unwrap();
    assert!(
        second.outputs[0].steps > first.outputs[0].steps,
        "steps carry on"
    );
    let cold = LinearSvm::default().fit_warm(&data, &mut None, 2).unwrap();
    assert_ne!(second, cold);
}

#[test]
fn fits_are_deterministic_whatever_the_thread_count() {
    let buttons = synthetic::buttons(3_000, 800, 30, 4, 11);
    let letters = synthetic::classes(3_000, 60, 6, 0.3, 12);
    let (dense, _, _) = synthetic::regression(3_000, 400, 0.1, 13);
    let fit_all = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            (
                LinearSvm::default()
                    .fit_warm(&buttons, &mut None, 5)
                    .unwrap(),
                Multiclass::default().fit(&letters, 5).unwrap(),
                Multiclass {
                    solver: DUAL,
                    ..Multiclass::default()
                }
                .fit(&letters, 5)
                .unwrap(),
                Ridge::default().fit(&dense).unwrap(),
            )
        })
    };
    let one = fit_all(1);
    assert!(one == fit_all(2), "1 vs 2 threads");
    assert!(one == fit_all(1), "twice");
}

#[test]
fn multiclass_reductions_learn_planted_classes() {
    let data = synthetic::classes(12_000, 100, 8, 0.3, 21);
    let (fit, held) = (data.select(0..10_000), data.select(10_000..12_000));
    for reduction in [Reduction::OneVsOne, Reduction::OneVsRest] {
        for solver in [Solver::Sgd, DUAL] {
            let model = Multiclass {
                reduction,
                params: SvmParams::default(),
                solver,
            }
            .fit(&fit, 3)
            .unwrap();
            let acc = synthetic::accuracy(&held, |x| Action::Class(model.predict(x)));
            assert!(
                acc > 0.8,
                "{reduction:?} {solver:?}: held-out accuracy {acc}"
            );
        }
    }
}

const DUAL: Solver = Solver::Dual {
    max_passes: 1_000,
    eps: 0.1,
};

/// The primal objective `(lambda/2)|w|^2 + mean hinge` (bias unregularised) of a binary model.
fn objective(data: &Dataset, targets: &[f64], svm: &BinarySvm, lambda: f64) -> f64 {
    let hinge: f64 = (0..data.len())
        .map(|i| (1.0 - targets[i] * svm.decision(data.row(i))).max(0.0))
        .sum();
    0.5 * lambda * svm.weights.iter().map(|w| w * w).sum::<f64>() + hinge / data.len() as f64
}

#[test]
fn dual_coordinate_descent_reaches_a_lower_objective_than_sgd() {
    let data = synthetic::buttons(3_000, 300, 20, 1, 4);
    let targets: Vec<f64> = data
        .labels()
        .iter()
        .map(|a| if *a == Action::Buttons(1) { 1.0 } else { -1.0 })
        .collect();
    let rows: Vec<usize> = (0..data.len()).collect();
    let lambda = 1e-3;
    let sgd = train_binary(
        &data,
        &rows,
        &targets,
        &SvmParams {
            lambda,
            ..SvmParams::default()
        },
        BinarySvm::zeros(300),
        1,
    );
    let dual = train_binary_dual(
        &data,
        &rows,
        &targets,
        &vec![1.0; rows.len()],
        lambda,
        10_000,
        1e-3,
        1,
        &mut Vec::new(),
    );
    let (o_sgd, o_dual) = (
        objective(&data, &targets, &sgd, lambda),
        objective(&data, &targets, &dual, lambda),
    );
    // The dual solver also regularises its bias a little, so allow a hair above.
    assert!(o_dual <= o_sgd * 1.01, "dual {o_dual} vs sgd {o_sgd}");
}

#[test]
fn a_weighted_row_counts_as_that_many_copies() {
    let data = synthetic::classes(600, 30, 2, 0.3, 6);
    let targets: Vec<f64> = data
        .labels()
        .iter()
        .map(|a| if *a == Action::Class(0) { 1.0 } else { -1.0 })
        .collect();
    // Rows 0..600 plus rows 0..100 twice more, against rows 0..600 with weight 3 on the first 100.
    let copies: Vec<usize> = (0..600).chain(0..100).chain(0..100).collect();
    let copy_targets: Vec<f64> = copies.iter().map(|&r| targets[r]).collect();
    let weights: Vec<f64> = (0..600).map(|r| if r < 100 { 3.0 } else { 1.0 }).collect();
    let all: Vec<usize> = (0..600).collect();
    let a = train_binary_dual(
        &data,
        &copies,
        &copy_targets,
        &vec![1.0; copies.len()],
        1e-2,
        100_000,
        1e-6,
        1,
        &mut Vec::new(),
    );
    let b = train_binary_dual(
        &data,
        &all,
        &targets,
        &weights,
        1e-2,
        100_000,
        1e-6,
        1,
        &mut Vec::new(),
    );
    let (oa, ob) = (
        objective(&data.select(copies.clone()), &copy_targets, &a, 1e-2),
        objective(&data.select(copies), &copy_targets, &b, 1e-2),
    );
    assert!((oa - ob).abs() < 1e-4 * oa.abs().max(1.0), "{oa} vs {ob}");
}

#[test]
fn warm_started_refits_on_a_growing_aggregate_match_fresh_fits() {
    let data = synthetic::classes(6_000, 50, 5, 0.3, 8);
    let mut doubled = data.clone();
    doubled.append(&data.select(0..3_000));
    let learner = Multiclass {
        solver: DUAL,
        ..Multiclass::default()
    };
    let mut warm = MulticlassWarm::default();
    learner.fit_warm(&data, &mut warm, 1).unwrap();
    let warm_model = learner.fit_warm(&doubled, &mut warm, 1).unwrap();
    let fresh_model = learner.fit(&doubled, 1).unwrap();
    let agree = (0..data.len())
        .filter(|&i| warm_model.predict(data.row(i)) == fresh_model.predict(data.row(i)))
        .count();
    assert!(
        agree as f64 / data.len() as f64 > 0.99,
        "warm and fresh fits agree on {agree} of {}",
        data.len()
    );
    // Hinted fresh fits (SMILe, SEARN) fit the new data alone.
    let mut hint = MulticlassWarm::default();
    learner.fit_hinted(&data, &mut hint, 1).unwrap();
    let other = synthetic::classes(6_000, 50, 5, 0.3, 9);
    let hinted = learner.fit_hinted(&other, &mut hint, 1).unwrap();
    let fresh = learner.fit(&other, 1).unwrap();
    let agree = (0..other.len())
        .filter(|&i| hinted.predict(other.row(i)) == fresh.predict(other.row(i)))
        .count();
    assert!(
        agree as f64 / other.len() as f64 > 0.99,
        "hinted and fresh fits agree on {agree}"
    );
}

#[test]
fn all_pairs_voting_breaks_ties_deterministically() {
    // Three classes, no features; pair decisions given by the biases alone.
    let model = |bias: [f64; 3]| MulticlassModel {
        reduction: Reduction::OneVsOne,
        classes: 3,
        dim: 0,
        weights: vec![],
        bias: bias.to_vec(),
    };
    assert_eq!(pairs(3), vec![(0, 1), (0, 2), (1, 2)]);
    // 0 beats 1, 2 beats 0, 1 beats 2: one vote each. Summed margins: 0: 1-1=0, 1: -1+1=0, 2: 1-1=0.
    let x = FeatureRow::Sparse(&[]);
    assert_eq!(
        model([1.0, -1.0, 1.0]).predict(x),
        0,
        "all equal: the smallest class"
    );
    // Same votes, but 1 beats 2 by more: 1 has the larger summed margin.
    assert_eq!(model([1.0, -1.0, 3.0]).predict(x), 1);
    // A clear winner by votes.
    assert_eq!(model([-1.0, -1.0, -1.0]).predict(x), 2);
}

#[test]
fn classes_absent_from_training_are_never_predicted_over_present_ones() {
    let mut d = Dataset::new(
        FeatureSpace::SparseBinary { dim: 2 },
        ActionSpace::Classes(4),
    );
    for k in 0..100 {
        let (row, c): (&[u32], u32) = if k % 2 == 0 { (&[0], 1) } else { (&[1], 3) };
        d.push(FeatureRow::Sparse(row), Action::Class(c), P);
    }
    let model = Multiclass::default().fit(&d, 1).unwrap();
    assert_eq!(model.predict(FeatureRow::Sparse(&[0])), 1);
    assert_eq!(model.predict(FeatureRow::Sparse(&[1])), 3);
}

#[test]
fn models_save_and_load_exactly() {
    let dir = std::env::temp_dir().join(format!("learners-models-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (dense, _, _) = synthetic::regression(200, 7, 0.1, 1);
    let models = [
        SavedModel::Ridge(Ridge::default().fit(&dense).unwrap()),
        SavedModel::LinearSvm(
            LinearSvm::default()
                .fit_warm(&synthetic::buttons(500, 50, 5, 4, 2), &mut None, 1)
                .unwrap(),
        ),
        SavedModel::Multiclass(
            Multiclass::default()
                .fit(&synthetic::classes(500, 20, 5, 0.3, 3), 1)
                .unwrap(),
        ),
    ];
    for (k, model) in models.iter().enumerate() {
        let path = dir.join(format!("m{k}.json"));
        model_file::save(&path, model).unwrap();
        assert_eq!(&model_file::load(&path).unwrap(), model);
    }
}

#[test]
fn bad_model_files_get_clear_errors() {
    let err = |text: &str| model_file::parse(text).unwrap_err();
    assert!(
        err("{\"format\": \"dagger-lab model\",\n \"version\": ").contains("line 2"),
        "{}",
        err("{\"format\": \"dagger-lab model\",\n \"version\": ")
    );
    assert!(err("[1, 2]").contains("not a dagger-lab model file"));
    assert!(err(r#"{"format":"something else","version":1,"model":{}}"#).contains("field `format`"));
    assert!(
        err(r#"{"format":"dagger-lab model","version":7,"model":{}}"#)
            .contains("field `version` is 7")
    );
    let bad = r#"{"format":"dagger-lab model","version":1,"model":{"kind":"multiclass","reduction":"OneVsOne","classes":3,"dim":2,"weights":[1,2],"bias":[0,0,0]}}"#;
    assert!(
        err(bad).contains("field `weights`: 2 values, expected 6"),
        "{}",
        err(bad)
    );
    let path = std::path::Path::new("/nonexistent/model.json");
    let e = model_file::load(path).unwrap_err().to_string();
    assert!(
        e.contains("/nonexistent/model.json") && e.contains("cannot read"),
        "{e}"
    );
}

#[test]
fn bad_inputs_are_errors() {
    let empty = Dataset::new(FeatureSpace::Dense { dim: 3 }, ActionSpace::Continuous);
    assert!(Ridge::default()
        .fit(&empty)
        .unwrap_err()
        .to_string()
        .contains("empty"));
    let mut nan = Dataset::new(FeatureSpace::Dense { dim: 2 }, ActionSpace::Continuous);
    nan.push(FeatureRow::Dense(&[1.0, 2.0]), Action::Continuous(1.0), P);
    nan.push(
        FeatureRow::Dense(&[f32::NAN, 2.0]),
        Action::Continuous(1.0),
        P,
    );
    let e = Ridge::default().fit(&nan).unwrap_err().to_string();
    assert!(e.contains("row 1, feature 0 is NaN"), "{e}");
    let mut inf_label = Dataset::new(FeatureSpace::Dense { dim: 1 }, ActionSpace::Continuous);
    inf_label.push(
        FeatureRow::Dense(&[1.0]),
        Action::Continuous(f32::INFINITY),
        P,
    );
    assert!(Ridge::default()
        .fit(&inf_label)
        .unwrap_err()
        .to_string()
        .contains("row 0 has label inf"));
    assert!(Ridge { lambda: -1.0 }
        .fit(&nan)
        .unwrap_err()
        .to_string()
        .contains("lambda must be > 0"));
    let classes = synthetic::classes(10, 4, 3, 0.5, 1);
    assert!(LinearSvm::default()
        .fit_warm(&classes, &mut None, 1)
        .unwrap_err()
        .to_string()
        .contains("needs button actions"));
    assert!(Ridge::default()
        .fit(&classes)
        .unwrap_err()
        .to_string()
        .contains("needs dense features"));
    let bad_dual = Multiclass {
        solver: Solver::Dual {
            max_passes: 0,
            eps: 0.1,
        },
        ..Multiclass::default()
    };
    assert!(bad_dual
        .fit(&classes, 1)
        .unwrap_err()
        .to_string()
        .contains("max_passes must be >= 1"));
    let bad = Multiclass {
        params: SvmParams {
            lambda: 0.0,
            ..SvmParams::default()
        },
        ..Multiclass::default()
    };
    assert!(bad
        .fit(&classes, 1)
        .unwrap_err()
        .to_string()
        .contains("lambda must be > 0"));
    // Through the Learner trait the same errors come back boxed.
    let boxed = <Ridge as Learner>::fit(&Ridge::default(), &empty, &mut RidgeStats::default(), 0)
        .unwrap_err();
    assert!(boxed.to_string().contains("ridge: the dataset is empty"));
}

/// The kart's width: faer's Cholesky factorisation splits its work by the thread count when
/// left to the global parallelism, and its sums then come out in another order.
#[test]
fn ridge_weights_are_bit_identical_at_1_2_and_3_threads() {
    let (data, _, _) = synthetic::regression(1_600, 1_425, 0.1, 5);
    let fit = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| Ridge { lambda: 1e-3 }.fit(&data).unwrap())
    };
    let one = fit(1);
    for threads in [2, 3] {
        let other = fit(threads);
        let bits = |m: &learners::RidgeModel| -> Vec<u64> {
            m.weights
                .iter()
                .chain([&m.bias])
                .map(|w| w.to_bits())
                .collect()
        };
        assert!(
            bits(&one) == bits(&other),
            "{threads} threads differ from 1"
        );
    }
}

#[test]
fn ridge_updated_online_is_its_incremental_refit_bit_for_bit() {
    let (all, _, _) = synthetic::regression(4_000, 200, 0.5, 31);
    let (mut refit, mut online) = (RidgeStats::default(), RidgeStats::default());
    let mut growing = Dataset::new(all.feature_space(), all.action_space());
    for range in [0..900, 900..2_500, 2_500..4_000] {
        let batch = all.select(range);
        growing.append(&batch);
        let a = Ridge::default()
            .fit_incremental(&growing, &mut refit)
            .unwrap();
        let b = Ridge::default().update_online(&batch, &mut online).unwrap();
        assert_eq!(a, b);
    }
}

/// Updates `learner` online with `data` in `batches` equal parts; the last model.
fn updated_online<L: Learner>(learner: &L, data: &Dataset, batches: usize) -> L::Model {
    let mut warm = L::Warm::default();
    let size = data.len().div_ceil(batches);
    let mut last = None;
    for start in (0..data.len()).step_by(size) {
        let batch = data.select(start..(start + size).min(data.len()));
        last = Some(learner.update(&batch, &mut warm, 3).unwrap());
    }
    last.unwrap()
}

#[test]
fn svms_updated_online_come_near_the_refit_in_accuracy_and_objective() {
    let data = synthetic::buttons(12_000, 800, 30, 3, 41);
    let (fit, held) = (data.select(0..10_000), data.select(10_000..12_000));
    let lambda = 1e-3;
    for solver in [Solver::Sgd, DUAL] {
        for replay in [0, 2] {
            let learner = LinearSvm {
                params: SvmParams {
                    lambda,
                    online_replay: replay,
                    ..SvmParams::default()
                },
                solver,
                ..LinearSvm::default()
            };
            let refit = learner.fit(&fit, &mut Default::default(), 3).unwrap();
            let online = updated_online(&learner, &fit, 5);
            let acc = |m: &learners::LinearSvmModel| {
                synthetic::bit_accuracy(&held, 3, |x| m.predict_bits(x))
            };
            let (a, b) = (acc(&refit), acc(&online));
            // Measured: SGD 0.894 against 0.944 (its step size has decayed by the later
            // batches), the dual solver 0.896 without revisiting old rows and 0.933 with.
            let within = if solver == DUAL && replay > 0 {
                0.025
            } else {
                0.07
            };
            assert!(
                b > a - within,
                "{solver:?}, replay {replay}: online {b}, refit {a}"
            );
            if solver == DUAL {
                for k in 0..3 {
                    let (r, o) = (
                        button_objective(&fit, &refit.outputs[k], k, lambda),
                        button_objective(&fit, &online.outputs[k], k, lambda),
                    );
                    // Revisiting old rows brings the objective closer to the optimum (measured:
                    // 27-36% above it without, 5% with).
                    let slack = if replay == 0 { 0.5 } else { 0.1 };
                    assert!(
                        o <= r * (1.0 + slack),
                        "replay {replay}, output {k}: {o} vs {r}"
                    );
                }
            }
        }
    }
}

#[test]
fn multiclass_updated_online_comes_near_the_refit() {
    let data = synthetic::classes(12_000, 100, 8, 0.3, 51);
    let (fit, held) = (data.select(0..10_000), data.select(10_000..12_000));
    for solver in [Solver::Sgd, DUAL] {
        let learner = Multiclass {
            solver,
            ..Multiclass::default()
        };
        let refit = learner.fit(&fit, 3).unwrap();
        let online = updated_online(&learner, &fit, 5);
        let acc = |m: &MulticlassModel| synthetic::accuracy(&held, |x| Action::Class(m.predict(x)));
        let (a, b) = (acc(&refit), acc(&online));
        // Measured: SGD 0.856 against 0.917, the dual solver 0.896 against 0.916.
        let within = if solver == DUAL { 0.025 } else { 0.08 };
        assert!(b > a - within, "{solver:?}: online {b}, refit {a}");
    }
    // A class no batch has shown is never predicted over one that was shown.
    let two: Dataset = {
        let mut d = Dataset::new(
            FeatureSpace::SparseBinary { dim: 4 },
            ActionSpace::Classes(3),
        );
        d.push(FeatureRow::Sparse(&[0]), Action::Class(0), P);
        d.push(FeatureRow::Sparse(&[1]), Action::Class(2), P);
        d
    };
    let model = updated_online(&Multiclass::default(), &two, 2);
    for x in [&[0u32][..], &[1], &[2, 3]] {
        assert_ne!(model.predict(FeatureRow::Sparse(x)), 1);
    }
}

#[test]
fn online_updates_are_deterministic_whatever_the_thread_count() {
    let buttons = synthetic::buttons(3_000, 500, 20, 4, 61);
    let letters = synthetic::classes(3_000, 60, 6, 0.3, 62);
    let update_all = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let svm = LinearSvm {
                solver: DUAL,
                ..LinearSvm::default()
            };
            let multiclass = Multiclass {
                solver: DUAL,
                ..Multiclass::default()
            };
            (
                updated_online(&svm, &buttons, 3),
                updated_online(&multiclass, &letters, 3),
            )
        })
    };
    let one = update_all(1);
    for threads in [2, 3] {
        assert!(one == update_all(threads), "1 vs {threads} threads");
    }
}

#[test]
fn a_dual_update_with_arguments_out_of_range_is_refused_and_leaves_the_state_as_it_was() {
    use learners::svm::OnlineBinary;
    let data = synthetic::buttons(200, 50, 5, 1, 3);
    let targets: Vec<f64> = (0..100)
        .map(|k| if k % 3 == 0 { 1.0 } else { -1.0 })
        .collect();
    let first: Vec<usize> = (0..100).collect();
    let ones = vec![1.0; 100];
    let mut state = OnlineBinary::new(50);
    state
        .update_dual(&data, &first, &targets, &ones, 0, 1e-3, 50, 0.1, 1)
        .unwrap();
    let before = state.model().clone();
    let next: Vec<usize> = (100..200).collect();
    let refused = |state: &mut OnlineBinary, rows: &[usize], t: &[f64], w: &[f64], lambda, eps| {
        state
            .update_dual(&data, rows, t, w, 10, lambda, 50, eps, 2)
            .map(|_| ())
            .unwrap_err()
            .to_string()
    };
    let mut bad_target = targets.clone();
    bad_target[7] = 0.5;
    let mut bad_weight = ones.clone();
    bad_weight[3] = f64::NAN;
    let past_the_data: Vec<usize> = (150..250).collect();
    for (err, what) in [
        (
            refused(&mut state, &next, &targets[..99], &ones, 1e-3, 0.1),
            "new_targets",
        ),
        (
            refused(&mut state, &next, &targets, &ones[..50], 1e-3, 0.1),
            "new_weights",
        ),
        (
            refused(&mut state, &past_the_data, &targets, &ones, 1e-3, 0.1),
            "new_rows",
        ),
        (
            refused(&mut state, &next, &bad_target, &ones, 1e-3, 0.1),
            "new_targets",
        ),
        (
            refused(&mut state, &next, &targets, &bad_weight, 1e-3, 0.1),
            "new_weights",
        ),
        (
            refused(&mut state, &next, &targets, &ones, 0.0, 0.1),
            "lambda",
        ),
        (
            refused(&mut state, &next, &targets, &ones, 1e-3, -1.0),
            "eps",
        ),
    ] {
        assert!(err.contains(what), "{what}: {err}");
    }
    assert_eq!(state.model(), &before, "a refused update changed the model");
    // And the state still takes a good update, as if the refused ones had not been asked.
    let mut fresh = OnlineBinary::new(50);
    fresh
        .update_dual(&data, &first, &targets, &ones, 0, 1e-3, 50, 0.1, 1)
        .unwrap();
    let a = state
        .update_dual(&data, &next, &targets, &ones, 10, 1e-3, 50, 0.1, 2)
        .unwrap()
        .clone();
    let b = fresh
        .update_dual(&data, &next, &targets, &ones, 10, 1e-3, 50, 0.1, 2)
        .unwrap()
        .clone();
    assert_eq!(a, b);
}

#[test]
fn ridge_refuses_a_dataset_it_cannot_fit_without_losing_its_statistics() {
    let (all, _, _) = synthetic::regression(400, 20, 0.5, 4);
    let mut stats = RidgeStats::default();
    let first = all.select(0..400);
    Ridge::default()
        .fit_incremental(&first, &mut stats)
        .unwrap();
    // Fewer rows than the statistics hold, sparse features and button actions: refused, and
    // the statistics stay those of the first 400 rows.
    let buttons = synthetic::buttons(10, 20, 3, 1, 1);
    let err = Ridge::default()
        .fit_incremental(&buttons, &mut stats)
        .unwrap_err();
    assert!(err.to_string().contains("needs dense features"), "{err}");
    // Kept statistics show: grown by another dataset's last 200 rows, the model is the fit
    // on the first 400 rows and those 200 (a reset would give the other dataset's own fit).
    let (other, _, _) = synthetic::regression(600, 20, 0.5, 5);
    let grown = Ridge::default()
        .fit_incremental(&other, &mut stats)
        .unwrap();
    let mut kept_then_new = first.clone();
    kept_then_new.append(&other.select(400..600));
    let mut never_refused = RidgeStats::default();
    Ridge::default()
        .fit_incremental(&first, &mut never_refused)
        .unwrap();
    let expected = Ridge::default()
        .fit_incremental(&kept_then_new, &mut never_refused)
        .unwrap();
    assert_eq!(grown, expected);
    assert_ne!(grown, Ridge::default().fit(&other).unwrap());
}
