"""The compiled PSO of Exp 4 (``dc_kernels``) against ``optimisers.pso``: the leader choice and the
leader archive's truncation, exactly (the velocity update and the personal bests are checked in
whole runs, tests/families/dc_motor/test_exp4_whole_run.py)."""
import numpy as np
import pytest

from motorde.core.problem import Population
from motorde.kernels import dc_kernels as K
from motorde.optimisers import pso

NP = 25


def _leaders(r, n):
    """n feasible members with ties and duplicates in J (crowding ties and infinities)."""
    J = np.round(r.random((n, 2)) * 6) / 6
    return Population(r.random((n, 6)), J, np.zeros((n, 14)), np.zeros(n), np.ones(n, bool))


@pytest.mark.parametrize("n_leaders", [0, 1, 2, 3, 10, 25, 50])
def test_choose_leaders_equals_the_reference(n_leaders):
    mopt = np.zeros(K.N_MOPT)
    mopt[K.M_CAP] = NP
    ws = K.moo_workspace(NP, mopt)
    L, r1, r2, lcrowd, zeros, ab, coin = ws[6]
    r = np.random.default_rng(n_leaders)
    for s in range(30):
        leaders = _leaders(r, n_leaders)
        pv = np.where(r.random(NP) < 0.5, np.round(r.random(NP) * 3), 0.0)  # violation ties
        pbest = Population(r.random((NP, 6)), r.random((NP, 2)), np.zeros((NP, 14)), pv, pv == 0)
        g_ref, g = np.random.default_rng(s), np.random.default_rng(s)
        ref = pso.choose_leaders(leaders, pbest, g_ref)
        st = K.pcg_state(g)
        K.choose_leaders_into(st, np.ascontiguousarray(leaders.X), np.ascontiguousarray(leaders.J), n_leaders,
                              pbest.X, pbest.violation, NP, L, lcrowd, zeros, ab, coin, ws[3])
        assert np.array_equal(L, ref)
        K.set_pcg_state(g, st)
        assert g.bit_generator.state == g_ref.bit_generator.state


@pytest.mark.parametrize("cap", [1, 2, 5, 25, 60])
def test_truncation_by_crowding_equals_the_reference(cap):
    mopt = np.zeros(K.N_MOPT)
    mopt[K.M_CAP] = cap
    ws = K.moo_workspace(NP, mopt)
    lcrowd, zeros = ws[6][3], ws[6][4]
    r = np.random.default_rng(cap)
    for _ in range(40):
        n = int(r.integers(1, NP + cap + 1))
        front = _leaders(r, n)
        ref = pso.truncate_by_crowding(front, cap)
        lX, lJ = front.X.copy(), front.J.copy()
        nl = K.truncate_leaders(lX, lJ, n, cap, lcrowd, zeros, ws[3])
        assert nl == len(ref)
        assert np.array_equal(lX[:nl], ref.X) and np.array_equal(lJ[:nl], ref.J)


@pytest.mark.parametrize("ring", [False, True])
@pytest.mark.parametrize("ranking", ["lp", "j1"])
def test_best_and_ring_leaders_equal_the_reference(ring, ranking):
    """PSO's ``leader: best`` (swarm or ring) and ``topology: ring`` with archive leaders:
    ``best_leaders_into`` / ``ring_leaders_into`` against ``pso.best_leaders`` /
    ``pso.local_leaders`` on swarms with J ties and violation ties, and the same stream after."""
    r = np.random.default_rng(40 + ring)
    sec, u, lidx = np.zeros(NP), np.zeros(NP), np.zeros(NP, np.int64)
    for case in range(40):
        pv = np.where(r.random(NP) < 0.4, np.round(r.random(NP) * 3), 0.0)
        J = np.round(r.random((NP, 2)) * 4) / 4
        pbest = Population(r.random((NP, 6)), J, np.zeros((NP, 14)), pv, pv == 0)
        s = pso.PSOSettings(NP=NP, G_max=2, ranking=ranking, topology="ring" if ring else "global", leader="best")
        K.best_leaders_into(J, pv, pv == 0, NP, ring, ("lp", "j1").index(ranking), 0.8, 0.2, 2.0, sec, lidx)
        assert np.array_equal(lidx, pso.best_leaders(pbest, s)), case
        if ring:
            g_ref, g = np.random.default_rng(case), np.random.default_rng(case)
            ref = pso.local_leaders(pbest, g_ref)
            st = K.pcg_state(g)
            K.ring_leaders_into(st, J, pv, pv == 0, NP, u, lidx)
            assert np.array_equal(lidx, ref), case
            K.set_pcg_state(g, st)
            assert g.bit_generator.state == g_ref.bit_generator.state
