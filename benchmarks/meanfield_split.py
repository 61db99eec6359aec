"""Split the mean-field surface tension of physics.md sec. 2.2 (/work/shared/reference/
planar_interface_meanfield.py) into the interface's part and the part that comes from the end of
its array.

That script minimises Omega = int [rho f_rep(rho_h) - a rho rho_H - mu rho + p] dz over an array
padded with bulk liquid on one end and vapour on the other, with kernels applied by
np.convolve(mode='same'), i.e. with ZERO density beyond the array.  The liquid end of the array
is therefore a second, fixed liquid|vacuum step, and its excess is summed into sigma with the real
interface's.  This prints the excess of Omega in three zones: |z| < 20 (the interface), z < -20
(the liquid end of the array) and z > 20 (the vapour end), for the step profile and for the
relaxed profile the script returns.  Needs scipy (the reference's minimiser).

    python3 benchmarks/meanfield_split.py /work/shared/reference 0.3 0.2
"""
import sys

import numpy as np

sys.path.insert(0, sys.argv[1])
import planar_interface_meanfield as M  # noqa: E402

for T in [float(a) for a in sys.argv[2:]]:
    h, H, dz, L = 3.0, 6.0, 0.05, 60.0
    z, rv, rl, pco, muc, fg, full, npad = M.make_problem(T, h, H, dz, L)
    wh, wH = M.projected_kernel(h, dz), M.projected_kernel(H, dz)

    def pieces(rho_i):
        rho = full(rho_i)
        rh, rH = (np.convolve(rho, w, mode="same") * dz for w in (wh, wH))
        frep = lambda x: T * np.log(x / (1 - 0.5 * x))  # noqa: E731
        om = rho * frep(rh) - 2.0 * rho * rH - muc * rho + pco
        zz = np.concatenate([z[0] - dz * np.arange(npad, 0, -1), z, z[-1] + dz * np.arange(1, npad + 1)])
        ref = np.where(zz < 0, rl * frep(rl) - 2 * rl * rl - muc * rl + pco, rv * frep(rv) - 2 * rv * rv - muc * rv + pco)
        ex = (om - ref) * dz
        return [round(float(v), 4) for v in (ex.sum(), ex[np.abs(zz) < 20].sum(), ex[zz < -20].sum(), ex[zz > 20].sum())]

    print(T, "step: total, interface (|z| < 20), liquid end of the array, vapour end:", pieces(np.where(z < 0, rl, rv)), flush=True)
    r, zr, rho = M.solve(T, h, H)
    print(T, "relaxed: the reference's sigma", round(r["sigma"], 4), "= total; interface, liquid end, vapour end:",
          pieces(rho), flush=True)
