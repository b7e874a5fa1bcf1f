#!/usr/bin/env python3
"""Synthetic "measurements" for `swarf fit`: quantities of swarf's own runs, each given a
relative standard deviation and perturbed by Gaussian noise of that size from a fixed
seed, written as a measured file.

    synthetic.py --seed 1 --sd-rel 0.02 --keys fc_mean_n_per_mm,ft_mean_n_per_mm \
        --condition default "" RUN/summary.json \
        [--condition CASE "KEY=VALUE;KEY=VALUE" RUN2/summary.json ...] > measured.toml

Each --condition names the case the run was made with ("default" or a case file), its
settings without the parameters to be identified (separated by ';'), and the run's
summary.json. The noise is drawn in the order of the conditions and keys.
"""

import argparse
import json
import random


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seed", type=int, required=True)
    ap.add_argument("--sd-rel", type=float, required=True, help="standard deviation over the value")
    ap.add_argument("--keys", required=True, help="summary.json keys, comma-separated")
    ap.add_argument("--condition", nargs=3, action="append", required=True, metavar=("CASE", "SETS", "SUMMARY"))
    a = ap.parse_args()
    rng = random.Random(a.seed)
    keys = a.keys.split(",")
    print(f"# Synthetic measurements: swarf's own runs, sd = {a.sd_rel} of each value, Gaussian noise of")
    print(f"# that size from seed {a.seed} (examples/fit/synthetic.py).")
    for case, sets, path in a.condition:
        summary = json.load(open(path))
        print("\n[[condition]]")
        print(f'case = "{case}"')
        items = [s for s in sets.split(";") if s.strip()]
        if items:
            print("set = [" + ", ".join(f'"{s.strip()}"' for s in items) + "]")
        print("[condition.measured]")
        for k in keys:
            v = summary[k]
            sd = a.sd_rel * abs(v)
            print(f"{k} = {{ value = {v + rng.gauss(0.0, sd)!r}, sd = {sd!r} }}  # the run gave {v!r}")


if __name__ == "__main__":
    main()
