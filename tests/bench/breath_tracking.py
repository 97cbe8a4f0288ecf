#!/usr/bin/env python3
"""Tracking error per breath, for docs/performance.md (tests/bench/breath-tracking.sh).

generate OUT_DIR: a flow trace of irregular breaths with its truth: 3 minutes
  at about 100 Hz (spacing +-20%), tidal volumes 350-650 ml, 10-20 breaths a
  minute, I:E 1:1.2 to 1:2.3, a sigh and a 2 s end-expiratory pause, a leak
  of 60 ml/s and white noise of 15 ml/s. Writes trace.csv (time_s,flow_ml_s)
  and truth.csv (start_s,inhale_s,exhale_s,tidal_ml).
track OUT_DIR BREATHS.csv: lungstream-pv track's breaths against the truth.
stream OUT_DIR CLIENT_TRACE.csv SERVER_STATS.json FRC_ML: the frames a client
  verified (lungstream-client --trace-csv) against the true volume at the
  instant each depicts, per breath.
Prints one JSON object of p50/p95/max errors.
"""
import csv
import json
import math
import random
import sys


def breaths(seed=7):
    rng = random.Random(seed)
    out, t = [], 0.0
    while t < 180.0:
        rate = rng.uniform(10, 20)
        ie = rng.uniform(1.2, 2.3)
        period = 60.0 / rate
        ti = period / (1 + ie)
        tv = rng.uniform(350, 650)
        n = len(out)
        if n == 20:
            tv *= 2.2  # a sigh
        te = period - ti + (2.0 if n == 30 else 0.0)  # an end-expiratory pause
        out.append((t, ti, te, tv))
        t += ti + te
    return out


def volume(b, t):
    """Volume above end-expiration of breath b at time t (inside it)."""
    start, ti, te, tv = b
    x = t - start
    if x < ti:
        return tv * 0.5 * (1 - math.cos(math.pi * x / ti))
    tau = min(te, 3.0) / 4.0
    y = x - ti
    end = math.exp(-te / tau)
    return tv * (math.exp(-y / tau) - end) / (1 - end)


def truth_at(bs, t):
    for b in bs:
        if b[0] <= t < b[0] + b[1] + b[2]:
            return b, volume(b, t)
    return None, None


def generate(out_dir):
    bs = breaths()
    rng = random.Random(11)
    with open(f"{out_dir}/truth.csv", "w") as f:
        f.write("start_s,inhale_s,exhale_s,tidal_ml\n")
        for b in bs:
            f.write("%.6f,%.6f,%.6f,%.3f\n" % b)
    end = bs[-1][0] + bs[-1][1] + bs[-1][2]
    with open(f"{out_dir}/trace.csv", "w") as f:
        f.write("time_s,flow_ml_s\n")
        t, h = 0.0, 1e-4
        while t < end - 0.02:
            _, v0 = truth_at(bs, t)
            _, v1 = truth_at(bs, t + h)
            flow = (v1 - v0) / h if v0 is not None and v1 is not None else 0.0
            f.write("%.5f,%.3f\n" % (t, flow + 60.0 + rng.gauss(0, 15)))
            t += 0.01 * rng.uniform(0.8, 1.2)


def stats(values):
    v = sorted(values)
    if not v:
        return {"p50": None, "p95": None, "max": None}
    pick = lambda q: v[min(len(v) - 1, int(q * (len(v) - 1) + 0.5))]
    return {"p50": round(pick(0.5), 3), "p95": round(pick(0.95), 3), "max": round(v[-1], 3)}


def track(out_dir, breaths_csv):
    bs = breaths()
    found = list(csv.DictReader(open(breaths_csv)))
    # The tracker learns the leak over the first breaths (docs/pv-model.md, "Limits").
    whole = [b for b in bs if b[0] >= 12.0 and b[0] + b[1] + b[2] < bs[-1][0]]
    tv, start, rate, missed = [], [], [], 0
    for b in whole:
        near = [r for r in found if abs(float(r["start_s"]) - b[0]) < 0.5]
        if not near:
            missed += 1
            continue
        r = near[0]
        tv.append(100 * abs(float(r["tidal_ml"]) - b[3]) / b[3])
        start.append(abs(float(r["start_s"]) - b[0]))
        true_rate = 60.0 / (b[1] + b[2])
        rate.append(100 * abs(float(r["rate_bpm"]) - true_rate) / true_rate)
    print(json.dumps({"breaths": len(whole), "missed": missed,
                      "found_in_all": len(found), "in_truth": len(bs),
                      "tidal_error_percent": stats(tv), "start_error_s": stats(start),
                      "rate_error_percent": stats(rate)}, indent=2))


def stream(out_dir, trace_csv, server_json, frc_ml):
    bs = breaths()
    offset = json.load(open(server_json))["breathing"]["sensor_clock_offset_s"]
    per_breath = {}
    for r in csv.DictReader(open(trace_csv)):
        t = float(r["depicts_time_s"]) - offset
        b, v = truth_at(bs, t)
        if b is None or b[0] < 12.0:
            continue
        per_breath.setdefault(b[0], []).append(float(r["volume_ml"]) - frc_ml - v)
    rows = []
    for b in bs:
        ds = per_breath.get(b[0], [])
        if len(ds) > 30:
            rms = math.sqrt(sum(d * d for d in ds) / len(ds))
            rows.append({"start_s": round(b[0], 2), "tidal_ml": round(b[3], 1),
                         "frames": len(ds), "rms_ml": round(rms, 2)})
    print(json.dumps({"breaths": len(rows),
                      "rms_ml_per_breath": stats([r["rms_ml"] for r in rows]),
                      "rms_percent_tv_per_breath":
                          stats([100 * r["rms_ml"] / r["tidal_ml"] for r in rows]),
                      "per_breath": rows}, indent=2))


if __name__ == "__main__":
    mode = sys.argv[1]
    if mode == "generate":
        generate(sys.argv[2])
    elif mode == "track":
        track(sys.argv[2], sys.argv[3])
    elif mode == "stream":
        stream(sys.argv[2], sys.argv[3], sys.argv[4], float(sys.argv[5]))
    else:
        sys.exit(f"breath_tracking.py: unknown mode {mode!r} (generate, track, stream)")
