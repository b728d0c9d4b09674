"""`motorde calibrate CONFIG`: refit the CVT constants the paper leaves out (docs/reproduction-cvt.md)."""
from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer


def calibrate(
    config: Path = typer.Argument(..., metavar="CONFIG", help="Calibration config (YAML), e.g. configs/cvt_calibration.yaml."),
    out: Optional[Path] = typer.Option(None, "--out", metavar="PATH", help="Folder for calibration.csv / calibration.yaml "
                                       "(default: the config's out)."),
) -> None:
    """Fit rho, r_c, r_s, mu, J_eq and the Phi2 convention on Table IV's odd rows; validate on the rest."""
    import pandas as pd
    import yaml
    from rich.console import Console

    from motorde.core.errors import UserError
    from motorde_cli.errors import print_error
    from motorde.runner.config import load_yaml
    from motorde.families.cvt.calibration import calibrate as run_calibration, resolve_calibration_config
    from motorde.families.cvt.family import published

    console = Console(stderr=True)
    try:
        cfg = resolve_calibration_config(load_yaml(config))
    except UserError as exc:
        print_error(console, str(exc))
        raise typer.Exit(2)
    folder = Path(out) if out else Path(cfg["out"]) / cfg["experiment"]
    for name in ("calibration.csv", "calibration.yaml"):  # never written over the config being read
        if (folder / name).resolve() == Path(config).resolve():
            print_error(console, f"--out {folder}: {name} there is the config {config}; allowed: a folder that "
                        "does not hold it")
            raise typer.Exit(2)
    res = run_calibration(published(), cfg["calibration"])
    folder.mkdir(parents=True, exist_ok=True)
    pd.DataFrame(res.rows).to_csv(folder / "calibration.csv", index=False)
    (folder / "calibration.yaml").write_text(yaml.safe_dump(
        {"model": {**res.values, "phi2_half": res.phi2_half}, "cost": res.cost, "summary": res.summary},
        sort_keys=False))
    s = res.summary
    console.print(f"calibrated: {res.values}, phi2_half={res.phi2_half}; held-out median |rel err| "
                  f"Phi1 {100 * s['median_abs_rel_err_phi1_held_out']:.2f} %, Phi2 "
                  f"{100 * s['median_abs_rel_err_phi2_held_out']:.2f} %; Table IV all feasible: "
                  f"{s['table_IV_all_feasible']}; at bounds: {s['at_bounds']} -> {folder}", highlight=False, markup=False)
