"""``analysis.figures``: Fig 2's zoom box, and the save that draws a laid-out figure once per file."""
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from motorde.analysis import figures  # noqa: E402
from motorde.analysis.figures import zoom_box  # noqa: E402


# --- Fig 2's zoom panel ---
# Fig 2's zoom panel zooms: the median box of all points, widened for a front just outside it but
# not for a front far away (which the panel names instead).
def test_a_near_front_widens_the_zoom_a_far_one_does_not():
    crowd = [np.column_stack([np.linspace(1, 2, 20), np.linspace(2, 1, 20)]) for _ in range(4)]
    near = np.array([[2.5, 2.0], [3.0, 1.8]])             # just outside the median box
    far = np.array([[50.0, 40.0], [80.0, 30.0]])          # one variant far from the others
    x_med = np.quantile(np.concatenate(crowd + [near, far])[:, 0], 0.5)
    x_hi, y_hi = zoom_box(crowd + [near, far])
    for J in crowd + [near]:
        assert ((J[:, 0] <= x_hi) & (J[:, 1] <= y_hi)).any()
    assert (x_hi, y_hi) == (2.5, 2.0) and x_hi > x_med  # widened just enough for the near front
    assert not ((far[:, 0] <= x_hi) & (far[:, 1] <= y_hi)).any()  # the far one would undo the zoom


def test_zoom_is_the_median_box_when_every_front_is_inside():
    fronts = [np.column_stack([np.linspace(1, 3, 11), np.linspace(3, 1, 11)]) for _ in range(3)]
    allJ = np.concatenate(fronts)
    assert zoom_box(fronts) == (np.quantile(allJ[:, 0], 0.5), np.quantile(allJ[:, 1], 0.5))


# --- regression: figures.save draws once per file ---
# figures.save draws a laid-out figure once per file: tight_layout's leftover placeholder layout
# engine made savefig draw it a second time before each of the PNG and the PDF.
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
