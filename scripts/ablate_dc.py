"""Ablation of the DC-motor reading options: one option changed at a time from a base config.

    python scripts/ablate_dc.py --base configs/exp1.yaml --seeds 3 --variant current-to-rand/1 \
        --option controller.timing=delayed --option memory.reevaluate=false ... --out results/ablations

Each option value becomes its own experiment (``<base>__<key>=<value>``) under ``--out``, run
through the normal runner (so runs are cached and seeded exactly like the experiments), and a
markdown table of mean_abs_error per option is printed and written to ``<out>/<base>_ablation.md``.
"""
from __future__ import annotations

import argparse
import copy
from pathlib import Path

import numpy as np
import pandas as pd
import yaml

from motorde.runner.config import load_yaml
from motorde.runner.runner import run_experiment


def set_dotted(cfg: dict, dotted: str, value) -> None:
    *path, last = dotted.split(".")
    node = cfg
    for p in path:
        node = node.setdefault(p, {})
    node[last] = value


def markdown(df: pd.DataFrame) -> str:
    def fmt(v):
        return f"{v:.4g}" if isinstance(v, float) else str(v)
    lines = ["| " + " | ".join(df.columns) + " |", "|" + "---|" * len(df.columns)]
    lines += ["| " + " | ".join(fmt(v) for v in row) + " |" for row in df.itertuples(index=False)]
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--base", required=True)
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--variant", action="append", default=None)
    ap.add_argument("--option", action="append", default=[], help="dotted.key=yaml_value (repeatable)")
    ap.add_argument("--set", action="append", default=[], help="dotted.key=value applied to every point")
    ap.add_argument("--out", default="results/ablations")
    ap.add_argument("--jobs", type=int, default=1)
    ap.add_argument("--keep-oracle", action="store_true")
    args = ap.parse_args()

    base = load_yaml(args.base)
    for s in args.set:
        k, v = s.split("=", 1)
        set_dotted(base, k, yaml.safe_load(v))
    if not args.keep_oracle:
        base["algorithms"] = [a for a in base["algorithms"] if a.get("name") != "oracle"] or base["algorithms"]
    points = [("default", None, None)] + [(o,) + tuple(o.split("=", 1)) for o in args.option]
    rows = []
    for label, key, val in points:
        cfg = copy.deepcopy(base)
        name = base["experiment"] + ("" if key is None else "__" + "".join(c if c.isalnum() or c in "-_." else "-" for c in label))
        cfg["experiment"] = name
        if key is not None:
            set_dotted(cfg, key, yaml.safe_load(val))
        rep = run_experiment(cfg, out=args.out, seeds=args.seeds, variants=args.variant, jobs=args.jobs)
        df = rep.frame
        for (alg, var), g in df.groupby(["algorithm", "variant"], sort=False):
            e = g["mean_abs_error"].to_numpy(float)
            fin = e[np.isfinite(e)]
            rows.append({"option": label, "algorithm": alg, "variant": var, "runs": len(g),
                         "diverged": int(g["diverged"].astype(bool).sum()),
                         "mean_abs_error": float(fin.mean()) if fin.size else float("inf"),
                         "min": float(fin.min()) if fin.size else float("inf"),
                         "max": float(fin.max()) if fin.size else float("inf"),
                         "u_violations": int(g["u_violations"].sum()),
                         "u_range": f"[{g['u_min'].min():.1f}, {g['u_max'].max():.1f}]"})
        print(pd.DataFrame(rows[-len(df.groupby(['algorithm', 'variant'])):]).to_string(index=False), flush=True)
    table = pd.DataFrame(rows)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    md = markdown(table)
    (out / f"{base['experiment']}_ablation.md").write_text(md + "\n")
    table.to_csv(out / f"{base['experiment']}_ablation.csv", index=False)
    print(table.to_string(index=False))


if __name__ == "__main__":
    main()
