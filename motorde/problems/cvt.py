"""The CVT concurrent-design problem, CVT eqs. (15)-(23), on the Problem protocol.

Decision vector p = [N, m, h, e_max, Kp, KI] (CVT eq. 14), shape (6,). Objectives are the
un-normalised [Phi1, Phi2] (what Tables I and IV print); ``normalised`` divides by W
(CVT eq. 15) for goal attainment. Constraints g1..g9 of CVT eq. (23), ``g <= 0`` satisfied; the
rotor-radius constraint g8 uses the calibrated r_c. A design whose simulation is not finite
(J2 <= 0, blow-up) gets NaN objectives: infeasible under every violation measure.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from motorde.core.problem import Evaluation
from motorde.plants.cvt import CVTParams, sensitivities, simulate

N_CON = 9
# Typical size of each g_k (units: m, ratio, ratio, m, m, teeth, m, m, m) so that the
# "magnitude" violation adds comparable quantities (Sec. 4.2: "lowest sum of violation").
CONSTRAINT_SCALE = np.array([0.01, 1.0, 1.0, 0.01, 0.01, 1.0, 0.001, 0.01, 0.001])
W_PAPER = np.array([0.4397, 563.3585])


def constraints(X: np.ndarray, r_c: float) -> np.ndarray:
    """g1..g9 of CVT eq. (23) for designs X (N, 6): (N, 9), ``g <= 0`` satisfied."""
    X = np.atleast_2d(X)
    p1, p2, p3, p4 = X[:, 0], X[:, 1], X[:, 2], X[:, 3]
    mN = p1 * p2
    return np.stack([
        0.01 - p2 * (p1 - 2.5),                    # g1 pinion rim vs bore
        6.0 - p3 / p2,                             # g2 face width >= 6 m
        p3 / p2 - 12.0,                            # g3 face width <= 12 m
        mN - p4,                                   # g4 e_max >= m N
        p4 - 2.5 * mN,                             # g5 e_max <= 2.5 m N
        12.0 - p1,                                 # g6 N >= 12
        0.020 - p3,                                # g7 h >= 20 mm
        0.020 - (r_c - np.sqrt(2.0) * (p4 + mN)),  # g8 rotor edge clearance
        0.0254 - mN,                               # g9 m N >= 25.4 mm (reading note 3)
    ], axis=1)


def constraint_jacobian(x: np.ndarray) -> np.ndarray:
    """dg/dp (9, 6) of one design x (6,), by hand from CVT eq. (23)."""
    p1, p2, p3, p4 = x[:4]
    J = np.zeros((N_CON, 6))
    J[0, :2] = [-p2, -(p1 - 2.5)]
    J[1, 1:3] = [p3 / p2**2, -1.0 / p2]
    J[2, 1:3] = [-p3 / p2**2, 1.0 / p2]
    J[3, :4] = [p2, p1, 0.0, -1.0]
    J[4, :4] = [-2.5 * p2, -2.5 * p1, 0.0, 1.0]
    J[5, 0] = -1.0
    J[6, 2] = -1.0
    s2 = np.sqrt(2.0)
    J[7, :4] = [s2 * p2, s2 * p1, 0.0, s2]
    J[8, :2] = [-p2, -p1]
    return J


@dataclass
class CVTProblem:
    """Problem protocol for the CVT (n_var 6, n_obj 2, n_con 9, one group per constraint).

    lower, upper: (6,) box of the design variables (not given by the paper, calibrated
    defaults in configs/cvt_*.yaml). ``W``: normalisation (2,) applied when ``normalised``.
    """

    params: CVTParams
    lower: np.ndarray
    upper: np.ndarray
    W: np.ndarray = field(default_factory=lambda: W_PAPER.copy())
    normalised: bool = False
    n_var: int = 6
    n_obj: int = 2

    def __post_init__(self) -> None:
        self.lower = np.asarray(self.lower, float)
        self.upper = np.asarray(self.upper, float)
        self.W = np.asarray(self.W, float)
        self.constraint_groups = np.arange(N_CON)
        self.constraint_scale = CONSTRAINT_SCALE.copy()
        self.n_evaluations = 0

    def objectives(self, X: np.ndarray) -> np.ndarray:
        """[Phi1, Phi2] (N, 2), divided by W when ``normalised``."""
        J = simulate(X, self.params)
        self.n_evaluations += J.shape[0]
        return J / self.W if self.normalised else J

    def evaluate(self, X: np.ndarray) -> Evaluation:
        X = np.atleast_2d(np.asarray(X, float))
        return Evaluation(self.objectives(X), constraints(X, self.params.r_c))

    def gradient(self, x: np.ndarray) -> np.ndarray:
        """dPhi/dp (2, 6) of one design from the sensitivity equations, CVT eqs. (28)-(29)."""
        G = sensitivities(np.asarray(x, float)[None, :], self.params)[0]
        return G / self.W[:, None] if self.normalised else G
