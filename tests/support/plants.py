"""Known plants the observer tests drive (pure numpy)."""
import math

import numpy as np


def stabilised_double_integrator(f, b, dt, n, x0=(0.0, 0.0), amplitude=0.3, sub=10):
    """
    Yield ``(t, y, y_rate, u)`` after each of ``n`` steps of ``dt`` of ``y'' = f(t) + b u``.

    ``u = amplitude sin(0.7 t) - (4 y + 4 y') / b`` is a known excitation plus a state feedback
    that keeps ``y`` bounded, held over ``[t, t + dt)`` as a sampled controller's output is; the
    plant is integrated with ``sub`` Euler substeps per step.
    """
    x = np.array(x0, dtype=float)
    for k in range(n):
        t = k * dt
        u = amplitude * math.sin(0.7 * t) - (4.0 * x[0] + 4.0 * x[1]) / b
        for j in range(sub):
            x = x + dt / sub * np.array([x[1], f(t + j * dt / sub) + b * u])
        yield t + dt, x[0], x[1], u
