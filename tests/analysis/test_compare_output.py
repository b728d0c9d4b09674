"""``analysis.compare_output``: the LaTeX table that `motorde compare` writes, marked against a reference."""
import numpy as np
import pandas as pd
import pytest

from motorde.analysis import compare, compare_output
from tests.helpers import compare_runs


def test_latex_table_marks_against_the_reference():
    rng = np.random.default_rng(9)
    frame = pd.concat([compare_runs("E", range(12), rng.normal(m, 0.01, 12)).assign(variant=g, point=pt)
                       for pt in ("x=1", "x=2") for g, m in (("A", 1.0), ("B", 1.2), ("C", 1.0 + 1e-4))],
                      ignore_index=True)
    res = compare.compare(frame, by="variant", n_boot=100, test="nonparametric")
    tex, table = compare_output.latex_table(res, reference="B")
    assert "\\mathbf{" in tex and "signed-rank" in tex.split("\\caption{")[1].split("}\n")[0]
    assert table.set_index("stratum").loc["+/-/=", "A"] == "2/0/0"   # A beats B at both points
    assert "*" in table.set_index("stratum").loc["x=1", "A"] or "*" in table.set_index("stratum").loc["x=1", "C"]
    with pytest.raises(compare.UserError):
        compare_output.latex_table(res, reference="Z")
