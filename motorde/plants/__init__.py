"""Plant models as plain ``rhs(t, x, u, params)`` functions (python-control style)."""
