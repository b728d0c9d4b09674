"""Fig 2's zoom panel keeps at least one point of every variant, even a variant whose whole front
lies beyond the median box of all points."""
import numpy as np

from motorde.analysis.figures import zoom_box


def test_every_front_has_a_point_in_the_zoom():
    crowd = [np.column_stack([np.linspace(1, 2, 20), np.linspace(2, 1, 20)]) for _ in range(4)]
    far = np.array([[50.0, 40.0], [80.0, 30.0]])          # one variant far from the others
    x_hi, y_hi = zoom_box(crowd + [far])
    for J in crowd + [far]:
        assert ((J[:, 0] <= x_hi) & (J[:, 1] <= y_hi)).any()
    assert x_hi == 50.0 and y_hi == 40.0                 # widened just enough for the far front


def test_zoom_is_the_median_box_when_every_front_is_inside():
    fronts = [np.column_stack([np.linspace(1, 3, 11), np.linspace(3, 1, 11)]) for _ in range(3)]
    allJ = np.concatenate(fronts)
    assert zoom_box(fronts) == (np.quantile(allJ[:, 0], 0.5), np.quantile(allJ[:, 1], 0.5))
