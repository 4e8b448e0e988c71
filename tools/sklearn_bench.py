#!/usr/bin/env python3
"""scikit-learn on the shapes of `dagger-lab bench learners`, for a side-by-side comparison.

Prints one JSON object a line with the same keys (name, n, d, seconds, r2 / accuracy). Data are
drawn the same way (planted linear models) with numpy; fit times are medians of --repeats fits.
Needs: pip install scikit-learn (numpy, scipy come with it).
"""
import argparse
import json
import statistics
import time

import numpy as np
import scipy.sparse as sp
from sklearn.linear_model import Ridge, SGDClassifier
from sklearn.multiclass import OneVsOneClassifier


def timed(repeats, fit):
    times, model = [], None
    for _ in range(repeats):
        start = time.perf_counter()
        model = fit()
        times.append(time.perf_counter() - start)
    return statistics.median(times), model


def sparse_rows(rng, n, d, ones):
    cols = np.empty((n, ones), dtype=np.int64)
    for i in range(n):
        cols[i] = np.sort(rng.choice(d, ones, replace=False))
    indptr = np.arange(0, n * ones + 1, ones)
    return sp.csr_matrix((np.ones(n * ones), cols.ravel(), indptr), shape=(n, d))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--only", default="ridge,svm-sparse-4,ovo-26")
    args = ap.parse_args()
    only = args.only.split(",")

    # Each shape draws from its own stream, so that its data do not depend on --only.
    if "ridge" in only:
        rng = np.random.default_rng(1)
        n, d = 20_000, 1_425
        w = rng.standard_normal(d)
        x = rng.standard_normal((n + 2_000, d))
        y = x @ w + 0.5 + rng.standard_normal(n + 2_000)
        secs, m = timed(args.repeats, lambda: Ridge(alpha=1e-3 * n / 2, solver="cholesky").fit(x[:n], y[:n]))
        print(json.dumps({"name": "ridge", "n": n, "d": d, "seconds": secs, "r2": m.score(x[n:], y[n:])}), flush=True)

    if "svm-sparse-4" in only:
        rng = np.random.default_rng(2)
        n, d, ones = 100_000, 27_152, 200
        x = sparse_rows(rng, n + 10_000, d, ones)
        w = rng.standard_normal((d, 4))
        scores = x @ w
        labels = scores > (w.mean(axis=0) * ones)

        def fit_all():
            return [SGDClassifier(loss="hinge", alpha=1e-4, random_state=k).fit(x[:n], labels[:n, k]) for k in range(4)]

        secs, models = timed(args.repeats, fit_all)
        acc = np.mean([np.mean(m.predict(x[n:]) == labels[n:, k]) for k, m in enumerate(models)])
        print(json.dumps({"name": "svm-sparse-4", "n": n, "d": d, "seconds": secs, "accuracy": float(acc)}), flush=True)

    if "ovo-26" in only:
        rng = np.random.default_rng(3)
        n, d, classes = 47_000, 154, 26
        x = (rng.random((n + 5_000, d)) < 0.3).astype(np.float64)
        w = rng.standard_normal((d, classes))
        y = np.argmax(x @ w, axis=1)
        fit = lambda: OneVsOneClassifier(SGDClassifier(loss="hinge", alpha=1e-4, random_state=0)).fit(x[:n], y[:n])
        secs, m = timed(args.repeats, fit)
        print(json.dumps({"name": "ovo-26", "n": n, "d": d, "seconds": secs, "accuracy": float(np.mean(m.predict(x[n:]) == y[n:]))}), flush=True)


if __name__ == "__main__":
    main()
