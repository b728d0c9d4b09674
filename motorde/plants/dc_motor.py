"""Permanent-magnet DC motor of Villarreal-Cervantes et al., IEEE Access 2017 (DC eq. 1).

State x = [q_m, dq_m/dt, i_a] (rad, rad/s, A); input u = V_in (V).
Parameter vector p = [b0/J0, km/J0, ke/La, Ra/La, 1/La, tauL/J0] (the paper's p1..p6).

    dx1/dt = x2
    dx2/dt = -p1 x2 + p2 x3 - p6
    dx3/dt = -p3 x2 - p4 x3 + p5 u

The time-varying physical parameters are Table 1 as read in reading note 1 (the extracted
table is garbled; ``ke``'s "2/3tt" is read as 2*pi*t/3).
"""
from __future__ import annotations

import numpy as np

# Nominal physical parameters of Table 1 (SI units).
J0_NOM = 3.45e-4   # N m s^2, rotor inertia
KM_NOM = 0.3946    # N m / A, torque constant
B0_NOM = 5.85e-4   # N m s, viscous friction
RA_NOM = 9.665     # Ohm, armature resistance
KE_NOM = 0.4133    # V s / rad, back-emf constant
LA_NOM = 0.10244   # H, armature inductance
TAU_LOAD = 0.05    # N m, load step on t in [1, 2] s

# Angular frequency (rad/s) of each 10 % sinusoidal drift, Table 1.
_W_J0 = 2.0 * np.pi / 3.0
_W_KM = 2.0 * np.pi
_W_B0 = np.pi
_W_RA = 2.0 * np.pi / 3.0
_W_KE = 2.0 * np.pi / 3.0
_W_LA = np.pi
DRIFT = 0.1

PARAM_NAMES = ("p1=b0/J0", "p2=km/J0", "p3=ke/La", "p4=Ra/La", "p5=1/La", "p6=tauL/J0")


def physical_parameters(t: np.ndarray | float, drift: float = DRIFT, load: float = TAU_LOAD,
                        load_window: tuple[float, float] = (1.0, 2.0)) -> dict[str, np.ndarray]:
    """Table 1: J0, km, b0, Ra, ke, La and tau_L at time(s) ``t`` (any shape). The sines are the C
    library's (``kernels.libm``), not a CPU-dispatched numpy loop (``core.portable``)."""
    t = np.asarray(t, dtype=float)

    def factor(w: float) -> np.ndarray:
        """1 + drift sin(w t). Without drift it is exactly 1 (1 + 0 sin = 1), and the sines are not
        computed: they start numba (~1 s of CPU, ``kernels.libm``), which the nominal p, a
        process that only plans runs, and one that finds them all finished do not need."""
        if drift == 0.0:
            return np.ones(t.shape)
        from motorde.kernels import libm

        return 1.0 + drift * libm.sin(w * t)

    return {
        "J0": J0_NOM * factor(_W_J0),
        "km": KM_NOM * factor(_W_KM),
        "b0": B0_NOM * factor(_W_B0),
        "Ra": RA_NOM * factor(_W_RA),
        "ke": KE_NOM * factor(_W_KE),
        "La": LA_NOM * factor(_W_LA),
        "tauL": np.where((t >= load_window[0]) & (t <= load_window[1]), load, 0.0),
    }


def to_p(phys: dict[str, np.ndarray]) -> np.ndarray:
    """Map physical parameters to the paper's p vector; shape ``t.shape + (6,)``."""
    J0, La = phys["J0"], phys["La"]
    return np.stack([phys["b0"] / J0, phys["km"] / J0, phys["ke"] / La, phys["Ra"] / La,
                     1.0 / La, phys["tauL"] / J0], axis=-1)


def true_parameters(t: np.ndarray | float, drift: float = DRIFT, load: float = TAU_LOAD,
                    load_window: tuple[float, float] = (1.0, 2.0)) -> np.ndarray:
    """The true p(t), shape ``np.shape(t) + (6,)``."""
    return to_p(physical_parameters(t, drift, load, load_window))


def nominal_parameters() -> np.ndarray:
    """p with every drift at zero and no load, shape (6,)."""
    return true_parameters(0.0, drift=0.0, load=0.0)


def rhs(t: float, x: np.ndarray, u: np.ndarray | float, params: np.ndarray) -> np.ndarray:
    """DC eq. 1. ``x``: (..., 3), ``u``: (...) or scalar, ``params``: (..., 6). Returns (..., 3)."""
    x = np.asarray(x, dtype=float)
    p = np.asarray(params, dtype=float)
    dx = np.empty(np.broadcast_shapes(x.shape, p.shape[:-1] + (3,)))
    dx[..., 0] = x[..., 1]
    dx[..., 1] = -p[..., 0] * x[..., 1] + p[..., 1] * x[..., 2] - p[..., 5]
    dx[..., 2] = -p[..., 2] * x[..., 1] - p[..., 3] * x[..., 2] + p[..., 4] * u
    return dx


def euler_step(x: np.ndarray, u: np.ndarray | float, params: np.ndarray, dt: float) -> np.ndarray:
    """One explicit Euler step of DC eq. 1, as Algorithm 1 line 3."""
    return x + rhs(0.0, x, u, params) * dt
