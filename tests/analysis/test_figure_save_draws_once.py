"""figures.save draws a laid-out figure once per file: tight_layout's leftover placeholder layout
engine made savefig draw it a second time before each of the PNG and the PDF."""
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from motorde.analysis import figures  # noqa: E402


def test_save_draws_the_figure_once_per_file(tmp_path, monkeypatch):
    fig, ax = plt.subplots(figsize=(4, 3))
    ax.plot([0, 1, 2], [1, 0, 1])
    ax.set_xlabel("t (s)")
    fig.tight_layout()
    draws = []
    real_draw = Figure.draw
    monkeypatch.setattr(Figure, "draw", lambda self, renderer: (draws.append(type(renderer).__name__),
                                                                real_draw(self, renderer))[1])
    paths = figures.save(fig, tmp_path, "one")
    assert [p.name for p in paths] == ["one.png", "one.pdf"]
    assert all(p.stat().st_size > 0 for p in paths)
    assert len(draws) == 2, draws
