"""CVT tables (I-IV, published designs), figures and claims for `motorde stats`.

``write_cvt_report(results_dir, out_dir)`` looks for experiments of family ``cvt`` under
``results_dir`` (``<exp>/resolved_config.yaml`` + ``runs.csv``), writes
``out_dir/tables/cvt_*.{csv,md,tex}`` and ``out_dir/figures/cvt_*.{png,pdf}`` and returns the
claims rows ``{claim, description, paper, reproduced, verdict, evidence}``; the files it wrote
are appended to ``written`` (as stems, without suffix) for the report to list.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd

from motorde.analysis.tables import Table, write_table
from motorde.core.errors import UserError
from motorde.core.indicators import hypervolume_2d
from motorde.core.loading import bytes_io, load_yaml_file, open_regular
from motorde.families.cvt.family import DESIGN_COLUMNS, make_problem, published, resolve_config_defaults
from motorde.optimisers.pareto import dominates, nondominated_mask


def _configs(results_dir: Path, warnings: list[str], experiments: dict | None):
    """(folder, resolved cfg) of every experiment: the loader's (which stands the shipped config in
    for a git-ignored resolved_config.yaml) when given, else each resolved_config.yaml."""
    if experiments is not None:
        return [(e.dir, e.config) for e in experiments.values()]
    out = []
    for cfg_path in sorted(Path(results_dir).glob("*/resolved_config.yaml")):
        try:
            out.append((cfg_path.parent, load_yaml_file(cfg_path, "resolved config")))
        except UserError as exc:  # the bounded loader: a FIFO, a huge or broken file
            warnings.append(f"{cfg_path.parent.name}: resolved_config.yaml unreadable ({str(exc).split(': ', 1)[-1]}); "
                            "not used for the CVT tables")
    return out


def _find(results_dir: Path, warnings: list[str], experiments: dict | None = None
          ) -> dict[str, tuple[dict, pd.DataFrame, Path]]:
    """{'ga': ..., 'mde': ...}: (resolved cfg, runs frame, experiment folder) of CVT experiments.

    An unreadable resolved_config.yaml or runs.csv is named in ``warnings`` and skipped."""
    found: dict = {}
    for folder, cfg in _configs(results_dir, warnings, experiments):
        cfg_path = folder / "resolved_config.yaml"
        if not isinstance(cfg, dict) or cfg.get("family") != "cvt":
            continue
        runs = cfg_path.parent / "runs.csv"
        if not runs.exists():
            continue
        try:
            df = pd.read_csv(bytes_io(runs, "table"))
        except UserError as exc:
            warnings.append(f"{cfg_path.parent.name}: runs.csv unreadable ({str(exc).split(': ', 1)[-1]}); "
                            "not used for the CVT tables")
            continue
        except (OSError, UnicodeDecodeError, pd.errors.ParserError, pd.errors.EmptyDataError) as exc:
            warnings.append(f"{cfg_path.parent.name}: runs.csv unreadable ({type(exc).__name__}); "
                            "not used for the CVT tables")
            continue
        if df.empty or "algorithm" not in df:
            continue
        for alg, key in (("goal_attainment", "ga"), ("mde", "mde")):
            sub = df[df["algorithm"] == alg]
            if len(sub) and key not in found:
                found[key] = (cfg, sub.reset_index(drop=True), cfg_path.parent)
    return found


def _save(fig, stem: Path) -> None:
    stem.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(stem.with_suffix(".png"), dpi=130, bbox_inches="tight")
    from motorde.analysis.figures import PDF_METADATA

    fig.savefig(stem.with_suffix(".pdf"), bbox_inches="tight", metadata=PDF_METADATA)


def _mde_fronts(exp_dir: Path, df: pd.DataFrame, experiment=None) -> list[tuple[int, np.ndarray, np.ndarray]]:
    """(seed, front_J, front_X) of each MDE run with per-run arrays, by seed. Through the
    loader's ``experiment.load_arrays`` when given (npz, else the report's figure cache)."""
    out = []
    if experiment is not None:
        for _, row in df.iterrows():
            arr = experiment.load_arrays(row)
            if arr is not None and "front_J" in arr:
                out.append((int(row["seed"]), arr["front_J"], arr["front_X"]))
        return sorted(out, key=lambda t: t[0])
    for path in sorted((exp_dir / "runs").glob("mde__*.npz")):
        key = path.stem.split("__")[-1]
        match = df[df["run_key"].astype(str).str.startswith(key)] if "run_key" in df else df.iloc[:0]
        if match.empty:
            continue
        try:
            with open_regular(path, "arrays") as fh, np.load(fh) as z:
                out.append((int(match["seed"].iloc[0]), z["front_J"], z["front_X"]))
        except Exception:  # noqa: BLE001 - a damaged npz (cut, bit-flipped, not an npz, no front): no front
            continue
    return sorted(out, key=lambda t: t[0])


def write_cvt_report(results_dir: Path, out_dir: Path, written: list[Path] | None = None,
                     warnings: list[str] | None = None, experiments: dict | None = None,
                     tables_out: list | None = None) -> list[dict]:
    """Write the CVT tables and figures; return the claims rows (empty if no CVT results).

    ``written``, when given, receives the stem of every table (``tables/cvt_*``) and figure
    (``figures/cvt_*``) written, in order; ``warnings`` receives the unreadable inputs skipped."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    found = _find(Path(results_dir), [] if warnings is None else warnings, experiments)
    if not found:
        return []
    out_dir = Path(out_dir)
    tables, figures = out_dir / "tables", out_dir / "figures"
    written = [] if written is None else written

    def table(df: pd.DataFrame, name: str, caption: str = "") -> None:
        # 6 digits: Table IV's designs and objectives differ from row to row in the 4th digit
        t = Table(name, caption, df, digits=6)
        write_table(t, tables)
        written.append(tables / name)
        if tables_out is not None:
            tables_out.append(t)

    def save(fig, name: str) -> None:
        _save(fig, figures / name)
        written.append(figures / name)
    pub = published()
    cfg = (found.get("mde") or found.get("ga"))[0]
    cfg = resolve_config_defaults(cfg)
    problem = make_problem(cfg)
    claims: list[dict] = []

    # --- published designs re-evaluated under our model ---------------------------------
    rows = [("I", r["name"], r["p"], r["phi"]) for r in pub["table_I"]] + \
           [("IV", str(k + 1), r["p"], r["phi"]) for k, r in enumerate(pub["table_IV"])]
    Xp = np.array([r[2] for r in rows], float)
    ev = problem.evaluate(Xp)
    feas = (ev.G <= 0).all(axis=1)
    pubdf = pd.DataFrame({"table": [r[0] for r in rows], "N": Xp[:, 0], "m": Xp[:, 1], "h": Xp[:, 2],
                          "e_max": Xp[:, 3], "Kp": Xp[:, 4], "Ki": Xp[:, 5],
                          "phi1_paper": [r[3][0] for r in rows], "phi2_paper": [r[3][1] for r in rows],
                          "phi1_model": ev.J[:, 0], "phi2_model": ev.J[:, 1], "feasible": feas})
    pubdf["violated"] = [",".join(f"g{j + 1}" for j in np.flatnonzero(g > 0)) for g in ev.G]
    pubdf["row"] = [r[1] for r in rows]
    table(pubdf, "cvt_published_designs",
                "Published designs (Tables I, IV) re-evaluated under the calibrated model")
    iv = pubdf["table"] == "IV"
    rel = (pubdf[["phi1_model", "phi2_model"]].to_numpy() / pubdf[["phi1_paper", "phi2_paper"]].to_numpy() - 1)
    held = iv.to_numpy() & ((np.arange(len(pubdf)) - len(pub['table_I'])) % 2 == 1)  # Table IV rows 2, 4, ...
    claims.append({"claim": "cvt_model_calibration", "description": "Calibrated model reproduces Table IV's "
                   "held-out objectives (median |rel err| <= 1 % Phi1, <= 3 % Phi2) and all 28 are feasible",
                   "paper": "Table IV, 'All solutions are feasible'",
                   "reproduced": f"median Phi1 {100 * np.median(np.abs(rel[held, 0])):.2f} %, Phi2 "
                                 f"{100 * np.median(np.abs(rel[held, 1])):.2f} %; feasible {int(feas[iv].sum())}/28; "
                                 f"Table I infeasible: {', '.join(pubdf.loc[~pubdf.feasible, 'row'] + ':' + pubdf.loc[~pubdf.feasible, 'violated'])}",
                   "verdict": "reproduced" if (np.median(np.abs(rel[held, 0])) <= 0.01 and
                                               np.median(np.abs(rel[held, 1])) <= 0.03 and feas[iv].all())
                   else "not reproduced",
                   "evidence": "tables/cvt_published_designs.csv"})

    ga_pts = np.zeros((0, 2))
    mde_merged = None
    # --- goal attainment: Tables I and II -----------------------------------------------
    if "ga" in found:
        _, ga, _ = found["ga"]
        t2 = ga[ga["variant"].str.startswith("table_II/")].copy()
        paper_t2 = {f"table_II/run{r['run']:02d}": r for r in pub["table_II"]}
        t2df = pd.DataFrame({
            "run": [int(v.split("run")[-1]) for v in t2["variant"]], "start": t2["start"], "weights": t2["weights"],
            "paper_outcome": [("converged" if paper_t2[v]["minutes"] else "diverged") for v in t2["variant"]],
            "paper_minutes": [paper_t2[v]["minutes"] for v in t2["variant"]],
            "converged": t2["converged"], "iterations": t2["iterations"], "wall_seconds": t2["wall_seconds"],
            "phi1": t2["phi1"], "phi2": t2["phi2"], **{c: t2[c] for c in DESIGN_COLUMNS}})
        if len(t2df):  # with no Table II runs there is nothing to judge claim D1 on (0 of 0 is no verdict)
            table(t2df, "cvt_table_II", "Table II: goal-attainment runs (ours vs paper)")
            n_conv = int(t2df["converged"].sum())
            claims.append({"claim": "cvt_ga_start_sensitivity", "description": "Goal attainment is sensitive to "
                           "its start point", "paper": "2 of 10 Table II runs converge",
                           "reproduced": f"{n_conv} of {len(t2df)} converge",
                           "verdict": "reproduced" if n_conv <= 3 else "not reproduced",
                           "evidence": "tables/cvt_table_II.csv"})
        rnd = ga[ga["variant"].str.startswith("random/")]
        if len(rnd):
            claims.append({"claim": "cvt_ga_random_starts", "description": "Fraction of random feasible starts "
                           "that converge (beyond the paper)", "paper": "n/a",
                           "reproduced": f"{int(rnd['converged'].sum())}/{len(rnd)} converge",
                           "verdict": "extension", "evidence": "runs.csv variants random/*"})
        warm = ga[ga["variant"].str.startswith("warm/")]
        if len(warm):
            W = np.asarray(cfg["W"])
            starts = np.array([json.loads(s) for s in warm["start"]])
            lam_start = np.max(problem.evaluate(starts).J / W - 1.0, axis=1) / 0.5
            improved = int((warm["lambda"].to_numpy() < lam_start - 1e-9).sum())
            claims.append({"claim": "cvt_ga_warm_start", "description": "SQP warm-started from 10 MDE solutions "
                           "cannot improve them", "paper": "unable to improve in all 10 cases",
                           "reproduced": f"{improved}/10 end with a lower goal-attainment lambda than their start; "
                                         f"{int(warm['converged'].sum())}/10 converge",
                           "verdict": "reproduced" if improved == 0 else "not reproduced",
                           "evidence": "runs.csv variants warm/*"})
        # Table I: single-objective optima (best converged of each) and p_A, p_B (runs 1 and 6)
        # W (and so Table I's normalised columns) needs a single-objective optimum of each objective;
        # a config without the single_objective protocol has none: say so instead of failing
        have_so = all((ga["objective"] == obj).any() for obj in ("phi1", "phi2"))
        if not have_so and warnings is not None:
            warnings.append("CVT Table I and W not computed: the goal-attainment runs hold no single_objective "
                            "protocol (one optimum per objective is needed)")
        if have_so:
            t1 = []
            W_ours = []
            for obj, name in (("phi1", "p1"), ("phi2", "p2")):
                s = ga[(ga["objective"] == obj)]
                s = s[s["converged"].astype(bool)] if s["converged"].astype(bool).any() else s
                b = s.loc[s[obj].idxmin()]
                W_ours.append(float(b[obj]))
                t1.append({"design": name, **{c: b[c] for c in DESIGN_COLUMNS}, "phi1": b["phi1"], "phi2": b["phi2"]})
            for run, name in ((1, "pA"), (6, "pB")):
                b = t2[t2["variant"] == f"table_II/run{run:02d}"]
                if len(b):
                    b = b.iloc[0]
                    t1.append({"design": name, **{c: b[c] for c in DESIGN_COLUMNS}, "phi1": b["phi1"], "phi2": b["phi2"]})
            t1df = pd.DataFrame(t1)
            paper_t1 = {r["name"]: r for r in pub["table_I"]}
            t1df["phi1_paper"] = [paper_t1[d]["phi"][0] for d in t1df["design"]]
            t1df["phi2_paper"] = [paper_t1[d]["phi"][1] for d in t1df["design"]]
            t1df["p_paper"] = [json.dumps(paper_t1[d]["p"]) for d in t1df["design"]]
            t1df["phi1_N"] = t1df["phi1"] / W_ours[0]
            t1df["phi2_N"] = t1df["phi2"] / W_ours[1]
            table(t1df, "cvt_table_I", "Table I: single-objective optima and goal-attainment solutions")
            Wp = np.array(pub["W"])
            claims.append({"claim": "cvt_W", "description": "Normalisation W from the two single-objective optima",
                           "paper": f"W = {Wp.tolist()}",
                           "reproduced": f"W = [{W_ours[0]:.4f}, {W_ours[1]:.4f}] (rel. diff "
                                         f"{100 * (W_ours[0] / Wp[0] - 1):+.1f} %, {100 * (W_ours[1] / Wp[1] - 1):+.2f} %)",
                           "verdict": "reproduced" if abs(W_ours[1] / Wp[1] - 1) < 0.03 and abs(W_ours[0] / Wp[0] - 1) < 0.03
                           else "partly reproduced", "evidence": "tables/cvt_table_I.csv"})
        conv = ga[(ga["objective"] == "goal") & ga["converged"].astype(bool)]
        ga_pts = np.unique(np.round(conv[["phi1", "phi2"]].to_numpy(float) / [1e-5, 1e-2]) * [1e-5, 1e-2], axis=0)

    # --- MDE: Tables III and IV, fronts -----------------------------------------------
    if "mde" in found:
        mcfg, mde, exp_dir = found["mde"]
        pt3 = pub["table_III"]
        t3 = pd.DataFrame({"seed": mde["seed"], "n_nondominated": mde["n_nondominated"],
                           "hypervolume": mde["hypervolume"], "CR": mde["CR"], "wall_seconds": mde["wall_seconds"]})
        table(t3, "cvt_table_III", f"Table III: non-dominated solutions per MDE run (paper mean "
                    f"{np.mean(pt3['n_nondominated']):.1f} in {np.mean(pt3['hours']):.2f} h)")
        fronts = _mde_fronts(exp_dir, mde, next((e for e in (experiments or {}).values() if e.dir == exp_dir), None))
        ref = np.asarray(mcfg.get("hypervolume_ref", [1.3, 1400.0]), float)
        if fronts:
            J = np.concatenate([f[1] for f in fronts])
            X = np.concatenate([f[2] for f in fronts])
            nd = nondominated_mask(J)
            order = np.argsort(J[nd, 0])
            mde_merged = J[nd][order]
            t4 = pd.DataFrame(X[nd][order], columns=list(DESIGN_COLUMNS))
            t4["phi1"], t4["phi2"] = mde_merged[:, 0], mde_merged[:, 1]
            table(t4, "cvt_table_IV", "Table IV: merged non-dominated set of all MDE runs")
            fig, ax = plt.subplots(figsize=(6, 4.5))
            for seed, Jf, _ in fronts:
                ax.plot(*Jf[np.argsort(Jf[:, 0])].T, ".", ms=4, label=f"seed {seed}")
            ax.set_xlabel(r"$\Phi_1$ (s)"), ax.set_ylabel(r"$\Phi_2$ (V$^2$ s)"), ax.set_title("MDE fronts per run (cf. Fig. 4)")
            ax.legend(fontsize=6, ncol=2)
            save(fig, "cvt_fronts")
            plt.close(fig)
            fig, ax = plt.subplots(figsize=(6, 4.5))
            ax.plot(*mde_merged.T, "o-", ms=4, label="merged MDE front (ours)")
            pj = pubdf.loc[iv, ["phi1_model", "phi2_model"]].to_numpy()
            ax.plot(*pj.T, "s", mfc="none", label="Table IV designs, our model")
            ax.plot(*pubdf.loc[iv, ["phi1_paper", "phi2_paper"]].to_numpy().T, "x", label="Table IV, as printed")
            if len(ga_pts):
                ax.plot(*ga_pts.T, "*", ms=12, label="goal attainment (ours)")
            ax.set_xlabel(r"$\Phi_1$ (s)"), ax.set_ylabel(r"$\Phi_2$ (V$^2$ s)"), ax.set_title("Merged front (cf. Fig. 5)")
            ax.legend(fontsize=7)
            save(fig, "cvt_merged_front")
            plt.close(fig)
            hv_ours = hypervolume_2d(mde_merged, ref)
            hv_pub = hypervolume_2d(pj[feas[iv.to_numpy()]], ref)
            table(pd.DataFrame([{"set": "merged MDE front (ours)", "hypervolume": hv_ours, "ref": json.dumps(ref.tolist())},
                                {"set": "Table IV re-evaluated", "hypervolume": hv_pub, "ref": json.dumps(ref.tolist())}]),
                  "cvt_hypervolume", "Hypervolume, same reference point")
            claims.append({"claim": "cvt_mde_hypervolume", "description": "Our merged MDE front vs the published "
                           "Table IV designs re-evaluated under our model (same reference point)", "paper": "n/a",
                           "reproduced": f"HV ours {hv_ours:.2f} vs published {hv_pub:.2f}",
                           "verdict": "extension", "evidence": "tables/cvt_hypervolume.csv"})
            if len(ga_pts):
                dominated = [bool(dominates(mde_merged, g[None, :]).any()) for g in ga_pts]
                claims.append({"claim": "cvt_ga_nondominated", "description": "Goal-attainment solutions are "
                               "non-dominated with respect to the MDE front", "paper": "they are part of the front",
                               "reproduced": f"{len(ga_pts) - sum(dominated)}/{len(ga_pts)} distinct GA solutions "
                                             "non-dominated by the merged MDE front",
                               "verdict": "reproduced" if not any(dominated) else "not reproduced",
                               "evidence": "figures/cvt_merged_front.png"})
        n_ok = int((mde["n_nondominated"] > 0).sum())
        claims.append({"claim": "cvt_mde_feasible_front", "description": "MDE reaches a feasible front in every run",
                       "paper": "10/10 runs, 18.5 solutions per run",
                       "reproduced": f"{n_ok}/{len(mde)} runs, {mde['n_nondominated'].mean():.1f} solutions per run, "
                                     f"{mde['wall_seconds'].mean():.1f} s per run",
                       "verdict": "reproduced" if n_ok == len(mde) else "not reproduced",
                       "evidence": "tables/cvt_table_III.csv"})
    return claims
