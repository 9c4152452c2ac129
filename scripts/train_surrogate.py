#!/usr/bin/env python3
"""Trains a multilayer perceptron on a table of samples and writes it as an
offdyn network file (net.json, format offdyn-mlp/1: docs/surrogate.md).

    python3 scripts/train_surrogate.py samples.csv --out net.json [--inputs a,b]
        [--hidden 16,16] [--seed 1] [--validation 0.2]

samples.csv: a header row of names, then one row of numbers per sample. The
columns named by --inputs are the network's inputs (default: every column but
the last), the others its outputs. `offdyn surrogate train` writes such a
table from static runs of a scene and calls this script.

Inputs and outputs are standardised (mean 0, standard deviation 1), the
network has tanh hidden layers and a linear output layer, trained by
scikit-learn's MLPRegressor with L-BFGS on all samples but a held-out
validation fraction; the RMS error on those is printed per output, in the
output's units and relative to its range over the samples, and kept in the
file's `training` block. Exit codes: 0 success, 2 bad input, 3 sklearn missing.
"""
import argparse
import csv
import datetime
import json
import sys
import time


def fail(code, message):
    print("train_surrogate: error: " + message, file=sys.stderr)
    sys.exit(code)


def read_table(path):
    try:
        with open(path, newline="") as f:
            rows = [r for r in csv.reader(f) if r and not r[0].startswith("#")]
    except OSError as e:
        fail(2, "%s: %s" % (path, e))
    if len(rows) < 2:
        fail(2, "%s: a header and at least one row of samples are needed" % path)
    header = [h.strip() for h in rows[0]]
    data = []
    for i, r in enumerate(rows[1:], start=2):
        if len(r) != len(header):
            fail(2, "%s:%d: %d values for %d columns" % (path, i, len(r), len(header)))
        try:
            data.append([float(v) for v in r])
        except ValueError:
            fail(2, "%s:%d: not a number in %r" % (path, i, r))
    return header, data


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("samples")
    ap.add_argument("--out", required=True)
    ap.add_argument("--inputs", help="comma-separated input columns (default: all but the last column)")
    ap.add_argument("--hidden", default="16,16", help="hidden layer widths, comma-separated (default 16,16)")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--validation", type=float, default=0.2, help="held-out fraction (default 0.2)")
    ap.add_argument("--input-range", help="training box lo:hi,lo:hi,... per input (default: the samples' range)")
    ap.add_argument("--provenance", help="JSON object added to the training block")
    ap.add_argument("--max-iter", type=int, default=5000)
    a = ap.parse_args()

    try:
        import numpy as np
        import sklearn
        from sklearn.neural_network import MLPRegressor
    except ImportError as e:
        fail(3, "%s: install python3-sklearn (Debian) to train networks" % e)

    header, data = read_table(a.samples)
    names_in = a.inputs.split(",") if a.inputs else header[:-1]
    for n in names_in:
        if n not in header:
            fail(2, "--inputs: no column %r in %s (columns: %s)" % (n, a.samples, ", ".join(header)))
    names_out = [h for h in header if h not in names_in]
    if not names_out:
        fail(2, "no output columns left in %s" % a.samples)
    try:
        hidden = [int(w) for w in a.hidden.split(",") if w.strip()]
    except ValueError:
        fail(2, "--hidden: %r is not a list of widths" % a.hidden)
    if not hidden or min(hidden) < 1:
        fail(2, "--hidden: %r: widths must be >= 1" % a.hidden)
    if not 0 < a.validation < 1:
        fail(2, "--validation: %g is not in (0, 1)" % a.validation)
    D = np.array(data)
    X = D[:, [header.index(n) for n in names_in]]
    Y = D[:, [header.index(n) for n in names_out]]
    n = len(X)
    if n < 4:
        fail(2, "%d samples are too few to train and validate" % n)

    if a.input_range:
        try:
            box = [[float(v) for v in p.split(":")] for p in a.input_range.split(",")]
        except ValueError:
            fail(2, "--input-range: %r is not lo:hi,..." % a.input_range)
        if len(box) != len(names_in) or any(len(b) != 2 or not b[0] < b[1] for b in box):
            fail(2, "--input-range: one lo:hi with lo < hi per input (%d)" % len(names_in))
        lo, hi = np.array([b[0] for b in box]), np.array([b[1] for b in box])
    else:
        lo, hi = X.min(axis=0), X.max(axis=0)
    if np.any(hi <= lo):
        fail(2, "an input is constant over the samples: %s" % ", ".join(
            names_in[i] for i in range(len(names_in)) if hi[i] <= lo[i]))

    def standard(M):
        mean, std = M.mean(axis=0), M.std(axis=0)
        return mean, np.where(std > 0, std, 1.0)

    xm, xs = standard(X)
    ym, ys = standard(Y)
    # The held-out rows: a seeded random choice of round(validation * n).
    rng = np.random.RandomState(a.seed)
    order = rng.permutation(n)
    n_val = max(1, int(round(a.validation * n)))
    val, tr = order[:n_val], order[n_val:]
    net = MLPRegressor(hidden_layer_sizes=tuple(hidden), activation="tanh", solver="lbfgs", alpha=1e-6,
                       max_iter=a.max_iter, max_fun=4 * a.max_iter, tol=1e-12, random_state=a.seed)
    t0 = time.time()
    import warnings
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # lbfgs stopping at max_iter is reported below, not as a warning
        net.fit((X[tr] - xm) / xs, (Y[tr] - ym) / ys)
    seconds = time.time() - t0

    def predict(M):
        P = net.predict((M - xm) / xs)
        return P.reshape(len(M), -1) * ys + ym

    err = predict(X[val]) - Y[val]
    rms = np.sqrt((err ** 2).mean(axis=0))
    err_tr = predict(X[tr]) - Y[tr]
    rms_tr = np.sqrt((err_tr ** 2).mean(axis=0))
    span = Y.max(axis=0) - Y.min(axis=0)
    span = np.where(span > 0, span, 1.0)
    layers = []
    for i, (W, b) in enumerate(zip(net.coefs_, net.intercepts_)):
        last = i == len(net.coefs_) - 1
        layers.append({"weights": W.T.tolist(), "bias": b.tolist(), "activation": "identity" if last else "tanh"})
    training = {
        "samples": n, "training_samples": int(len(tr)), "validation_samples": int(n_val),
        "hidden": hidden, "seed": a.seed, "solver": "lbfgs", "iterations": int(net.n_iter_),
        "seconds": round(seconds, 3),
        "validation_rms": {o: float(rms[j]) for j, o in enumerate(names_out)},
        "validation_rms_relative": {o: float(rms[j] / span[j]) for j, o in enumerate(names_out)},
        "training_rms": {o: float(rms_tr[j]) for j, o in enumerate(names_out)},
        "output_range": {o: [float(Y[:, j].min()), float(Y[:, j].max())] for j, o in enumerate(names_out)},
        "samples_file": a.samples,
        "date": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ"),
        "library": "scikit-learn %s MLPRegressor" % sklearn.__version__,
    }
    if a.provenance:
        try:
            training.update(json.loads(a.provenance))
        except ValueError:
            fail(2, "--provenance: not a JSON object")
    doc = {
        "format": "offdyn-mlp/1", "inputs": names_in, "outputs": names_out,
        "input_mean": xm.tolist(), "input_scale": xs.tolist(),
        "output_mean": ym.tolist(), "output_scale": ys.tolist(),
        "input_min": lo.tolist(), "input_max": hi.tolist(),
        "layers": layers, "training": training,
    }
    with open(a.out, "w") as f:
        json.dump(doc, f, indent=1)
        f.write("\n")
    print("trained %s on %d samples (%d held out) in %.2f s, %d L-BFGS iterations%s" % (
        "x".join(str(h) for h in hidden), len(tr), n_val, seconds, net.n_iter_,
        " (stopped at --max-iter)" if net.n_iter_ >= a.max_iter else ""))
    w = max(len(o) for o in names_out)
    print("%-*s  %14s  %14s  %12s" % (w, "output", "validation RMS", "training RMS", "RMS / range"))
    for j, o in enumerate(names_out):
        print("%-*s  %14.6g  %14.6g  %11.4f%%" % (w, o, rms[j], rms_tr[j], 100 * rms[j] / span[j]))
    print("wrote " + a.out)


if __name__ == "__main__":
    main()
