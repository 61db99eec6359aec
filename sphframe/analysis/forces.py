"""The force of the fluid on a solid wall (``solid_wall``) from the pair forces on its particles.

For a wall body :math:`B` made of particles :math:`w` with pair accelerations :math:`\\dot v_w`
(everything the scene's terms give it, less the body acceleration :math:`g`),

.. math:: F_B = \\sum_{w \\in B} m_w (\\dot v_w - g) = -\\sum_{f} m_f \\dot v_f\\big|_{B},

the second form because every pair term is antisymmetric (momentum conserving): what the wall
particles receive is what the fluid gives up (pair forces between particles of one body cancel).
The wall records it at every evaluation (``SolidWall.force``) before its rates are zeroed.  With
leapfrog the fluid's momentum changes by exactly the trapezoidal impulse of the wall forces
(tested).  Drag and lift coefficients :math:`c_{D,L} = 2 F_{x,y} / (\\rho U^2 D)` (per unit length in
2D; Schäfer & Turek 1996).

This is the small API the force probes of the analysis build on: :func:`wall_force`,
:func:`record_forces`, :func:`coefficients`.
Reference: Adami, Hu & Adams (2012) JCP 231, 7057; M. Schäfer, S. Turek, Notes Numer. Fluid Mech.
52, 547-566 (1996) (the coefficients).
"""
from __future__ import annotations

import numpy as np


def solid_walls(sim) -> dict:
    """Group name -> the ``solid_wall`` boundary that made it."""
    return {b.group: b for b in sim.boundaries if getattr(b, "name", "") == "solid_wall"}


def wall_force(sim, group: str) -> np.ndarray:
    """The force of the fluid on the solid wall of ``group`` at the last evaluation."""
    walls = solid_walls(sim)
    if group not in walls:
        raise KeyError(f"no solid_wall has the group {group!r}; solid walls: {sorted(walls) or 'none'}")
    f = walls[group].force
    return np.zeros(sim.dim) if f is None else np.asarray(f, float).copy()


def record_forces(sim, end_time: float, groups=None, every_steps: int = 1):
    """Run ``sim`` to ``end_time`` and return ``(times, {group: forces (n, dim)})``, sampled at the
    start and after every ``every_steps`` steps."""
    groups = list(solid_walls(sim)) if groups is None else list(groups)
    if sim.step == 0 and sim.stats.evaluations == 0:
        sim.initialise()
    times, out = [sim.time], {g: [wall_force(sim, g)] for g in groups}
    while sim.time < end_time * (1 - 1e-12):
        sim.run(end_time=end_time, max_steps=every_steps)
        times.append(sim.time)
        for g in groups:
            out[g].append(wall_force(sim, g))
    return np.asarray(times), {g: np.asarray(v) for g, v in out.items()}


def coefficients(force, rho: float, U: float, D: float) -> np.ndarray:
    """Force coefficients 2 F / (rho U^2 D) (drag along x, lift along y in 2D)."""
    return 2.0 * np.asarray(force, float) / (rho * U**2 * D)
