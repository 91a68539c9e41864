#!/usr/bin/python3
"""The Allan family the way allantools (the Python peer) computes it — one numpy pass per τ
(phase from the mean-removed cumulative sum of the frequency; second/third differences per τ;
MDEV by the running cumulative sum of third differences; TOTDEV by per-τ sums over the doubly
reflected record) — timed on the data and factor files `bench_allan_cost --write DIR` writes.
Written for this benchmark from allantools' published description, not copied from it.

Usage: bench/allan_peer.py DIR [--devs oadev,mdev,...] [--max-per-set K]
Prints one line per (file, set, dev): wall and CPU seconds of computation (phase conversion
included, reading the file excluded); numpy runs these on one thread. Sets
with more than K factors (default 2000) are timed on every k-th factor and scaled by k (marked
"est."); the per-τ cost is the same O(N) pass whichever τ it is.
Needs python3-numpy (Debian).
"""
import argparse
import glob
import os
import time

import numpy as np


def phase_from_freq(y, rate):
    y = y - np.mean(y)
    x = np.cumsum(y) / rate
    return np.concatenate(([0.0], x))


def oadev(x, rate, m, stride=1):
    a = x[2 * m::stride]
    b = x[m::stride]
    c = x[::stride]
    n = min(len(a), len(b), len(c))
    if n < 1:
        return float("nan")
    d = a[:n] - 2.0 * b[:n] + c[:n]
    return np.sqrt(np.dot(d, d) / (2.0 * n)) / m * rate


def ohdev(x, rate, m, stride=1):
    a = x[3 * m::stride]
    b = x[2 * m::stride]
    c = x[m::stride]
    e = x[::stride]
    n = min(len(a), len(b), len(c), len(e))
    if n < 1:
        return float("nan")
    d = a[:n] - 3.0 * b[:n] + 3.0 * c[:n] - e[:n]
    return np.sqrt(np.dot(d, d) / (6.0 * n)) / m * rate


def hdev(x, rate, m):
    return ohdev(x, rate, m, stride=m)


def mdev(x, rate, m):
    # First window: the sum of the first m third differences; later windows by a running sum
    # (cumsum) of the third differences entering and leaving the window.
    tau = m / rate
    first = np.sum(x[2 * m:3 * m] - 2.0 * x[m:2 * m] + x[0:m])
    n_rest = len(x) - 3 * m
    if n_rest < 0:
        return float("nan")
    step = x[3 * m:] - 3.0 * x[2 * m:2 * m + n_rest] + 3.0 * x[m:m + n_rest] - x[:n_rest]
    run = first + np.cumsum(step)
    s = first * first + np.dot(run, run)
    n = n_rest + 1
    return np.sqrt(s / (2.0 * m * m * tau * tau * n))


def tdev(x, rate, m):
    return (m / rate) * mdev(x, rate, m) / np.sqrt(3.0)


def totdev_setup(x):
    # Record extended by odd reflection about both ends (3N − 4 points), built once.
    N = len(x)
    before = (2.0 * x[0] - x[1:-1])[::-1]
    after = 2.0 * x[-1] - x[1:-1][::-1]
    return np.concatenate((before, x, after)), N - 2


def totdev(ext, rate, m, N):
    mid = N - 2
    centre = ext[mid + 1:mid + 1 + mid]
    d = ext[mid + 1 - m:mid + 1 - m + mid] - 2.0 * centre + ext[mid + 1 + m:mid + 1 + m + mid]
    return np.sqrt(np.dot(d, d) / (2.0 * (m / rate) ** 2 * mid))


DEVS = {"oadev": oadev, "mdev": mdev, "ohdev": ohdev, "hdev": hdev, "tdev": tdev,
        "totdev": totdev}


def time_set(x, rate, dev, factors, max_per_set):
    stride = max(1, -(-len(factors) // max_per_set))
    sample = factors[::stride]
    t0 = time.perf_counter()
    c0 = time.process_time()
    if dev == "totdev":
        ext, _ = totdev_setup(x)
        for m in sample:
            totdev(ext, rate, m, len(x))
    else:
        f = DEVS[dev]
        for m in sample:
            f(x, rate, m)
    dt = time.perf_counter() - t0
    dc = time.process_time() - c0
    scale = len(factors) / len(sample)
    return dt * scale, dc * scale, scale > 1.0


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("dir")
    ap.add_argument("--devs", default="oadev,mdev,ohdev,hdev,tdev,totdev")
    ap.add_argument("--max-per-set", type=int, default=2000)
    ap.add_argument("--only", default="", help="substring a set file's name must contain")
    args = ap.parse_args()
    print("file set dev factors wall_s cpu_s")
    for yf in sorted(glob.glob(os.path.join(args.dir, "y_*.txt"))):
        n = os.path.basename(yf)[2:-4]
        sets = sorted(glob.glob(os.path.join(args.dir, f"af_{n}_*.txt")))
        sets = [s for s in sets if args.only in os.path.basename(s)]
        if not sets:
            continue
        y = np.loadtxt(yf)
        t0 = time.perf_counter()
        c0 = time.process_time()
        x = phase_from_freq(y, 1.0)
        t_phase = time.perf_counter() - t0
        c_phase = time.process_time() - c0
        for sf in sets:
            # af_N_SET_DEV.txt: the factors bench_allan_cost used for DEV on that set.
            set_name, dev = os.path.basename(sf)[len(f"af_{n}_"):-4].rsplit("_", 1)
            if dev not in args.devs.split(","):
                continue
            factors = [int(v) for v in np.loadtxt(sf, dtype=np.int64, ndmin=1)]
            order = 3 if dev in ("ohdev", "hdev", "mdev", "tdev") else 2
            limit = len(x) - 1 if dev == "totdev" else (len(x) - 1) // order
            factors = [m for m in factors if 1 <= m <= limit]
            dt, dc, est = time_set(x, 1.0, dev, factors, args.max_per_set)
            print(f"{n} {set_name} {dev} {len(factors)} {dt + t_phase:.3f} {dc + c_phase:.3f}"
                  f"{' est.' if est else ''}", flush=True)


if __name__ == "__main__":
    main()
