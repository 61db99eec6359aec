"""Schäfer & Turek (1996) 2D-1 by finite elements: a reference for c_D, c_L, their pressure and viscous parts,
and how they respond to the geometry, the inflow and the Reynolds number.

    pip install scikit-fem gmsh          # the optional extra ``sphframe[reference]``
    python benchmarks/cylinder_channel_2d_fem.py [--h 0.004] [--hfar 0.03] [--order 2] \
        [--radius 0.05] [--yc 0.2] [--height 0.41] [--nu 1e-3] [--um 0.3] [--cx 0.2]

Steady incompressible Navier-Stokes, Taylor-Hood P2-P1 on a gmsh triangulation (element size ``--h`` on the
cylinder, ``--hfar`` far from it; the circle's segments of length ``--h``; with ``--order 2`` the mesh is
quadratic, curved on the circle), Newton's method to a relative update 1e-11, the channel [0, 2.2] x [0, H],
the cylinder of radius R at (cx, yc), no slip on the walls and the cylinder, the parabolic inflow
u = 4 U_m y (H - y) / H^2 at x = 0, the do-nothing outflow at x = 2.2.  The force on the cylinder:

* ``cD, cL`` from the volume integral of the residual (John 2004, "Reference values for drag and lift of a
  two-dimensional time-dependent flow around a cylinder", IJNMF 44: 777):
  :math:`F \\cdot e = -\\int_\\Omega [\\nu \\nabla u : \\nabla \\phi + (u \\cdot \\nabla u) \\cdot \\phi - p\\,
  \\nabla \\cdot \\phi]\\,dx` with :math:`\\phi = e` on the cylinder, 0 on the rest of the boundary;
* ``cDp, cLp``: the pressure part :math:`\\oint p\\, n\\, ds` (n out of the fluid, into the body) and
  ``cDv, cLv`` the viscous part :math:`-\\oint \\rho\\nu (\\nabla u + \\nabla u^T) n\\, ds`, by surface
  integrals; ``cDv1, cLv1`` the viscous part with :math:`\\nabla u` alone (the two agree on a no-slip body).

Coefficients c = 2 F / (rho U^2 D) with U = 2/3 U_m and D = 2 R as given (rho = 1).  The reference (Schäfer &
Turek 1996; John 2004): c_D = 5.57953523384, c_L = 0.010618948146.  One line of output, ``key=value``.
"""
from __future__ import annotations

import argparse
import time

import numpy as np


def mesh(h, hfar, R, cx, yc, H, L=2.2, order=2):
    import gmsh
    from skfem import MeshTri, MeshTri2

    gmsh.initialize()
    gmsh.option.setNumber("General.Terminal", 0)
    gmsh.model.add("st")
    occ = gmsh.model.occ
    box = occ.addRectangle(0, 0, 0, L, H)
    disc = occ.addDisk(cx, yc, 0, R, R)
    out, _ = occ.cut([(2, box)], [(2, disc)])
    occ.synchronize()
    curves = [c for _, c in gmsh.model.getBoundary(out, oriented=False)]
    circle = [c for c in curves if abs(gmsh.model.occ.getMass(1, c) - 2 * np.pi * R) < 1e-9]
    f = gmsh.model.mesh.field
    dist = f.add("Distance")
    f.setNumbers(dist, "CurvesList", circle)
    f.setNumber(dist, "Sampling", 400)
    th = f.add("Threshold")
    f.setNumber(th, "InField", dist)
    f.setNumber(th, "SizeMin", h)
    f.setNumber(th, "SizeMax", hfar)
    f.setNumber(th, "DistMin", 0.0)
    f.setNumber(th, "DistMax", 0.3)
    f.setAsBackgroundMesh(th)
    # the walls and the gap below and above the cylinder also fine: a box field
    bx = f.add("Box")
    f.setNumber(bx, "VIn", 2.0 * h)
    f.setNumber(bx, "VOut", hfar)
    f.setNumber(bx, "XMin", cx - 3 * R)
    f.setNumber(bx, "XMax", cx + 8 * R)
    f.setNumber(bx, "YMin", 0.0)
    f.setNumber(bx, "YMax", H)
    mn = f.add("Min")
    f.setNumbers(mn, "FieldsList", [th, bx])
    f.setAsBackgroundMesh(mn)
    gmsh.option.setNumber("Mesh.MeshSizeExtendFromBoundary", 0)
    gmsh.option.setNumber("Mesh.MeshSizeFromPoints", 0)
    gmsh.option.setNumber("Mesh.MeshSizeFromCurvature", 0)
    gmsh.model.mesh.generate(2)
    tags, coords, _ = gmsh.model.mesh.getNodes()
    idx = {t: i for i, t in enumerate(tags)}
    p = coords.reshape(-1, 3)[:, :2].T
    _, enodes = gmsh.model.mesh.getElementsByType(2)
    t = np.vectorize(idx.get)(enodes.reshape(-1, 3)).T
    gmsh.finalize()
    used = np.unique(t)
    ren = -np.ones(p.shape[1], dtype=np.int64)
    ren[used] = np.arange(used.size)
    m1 = MeshTri(p[:, used], ren[t])
    if order == 1:
        return m1
    # quadratic geometry: the midpoints of the circle's edges moved onto the circle
    m2 = MeshTri2.from_mesh(m1)
    nv = m1.p.shape[1]
    r = np.hypot(m1.p[0] - cx, m1.p[1] - yc)
    onc = np.abs(r - R) < 1e-9 + 1e-6 * R
    fac = np.nonzero(onc[m1.facets[0]] & onc[m1.facets[1]])[0]
    q = m2.doflocs[:, nv + fac] - np.array([[cx], [yc]])
    m2.doflocs[:, nv + fac] = np.array([[cx], [yc]]) + R * q / np.hypot(q[0], q[1])
    return m2


def solve(args):
    from scipy.sparse.linalg import splu
    from skfem import Basis, BilinearForm, ElementTriP1, ElementTriP2, ElementVector, LinearForm, bmat
    from skfem.helpers import ddot, div, dot, grad

    R, cx, yc, H, L, nu, um = args.radius, args.cx, args.yc, args.height, 2.2, args.nu, args.um
    U, D = 2.0 / 3.0 * um, 2.0 * R
    m = mesh(args.h, args.hfar, R, cx, yc, H, L, args.order)
    eu, ep = ElementVector(ElementTriP2()), ElementTriP1()
    bu = Basis(m, eu, intorder=6)
    bp = Basis(m, ep, intorder=6)
    nu_dofs, np_dofs = bu.N, bp.N

    @BilinearForm
    def visc(u, v, w):
        return nu * ddot(grad(u), grad(v))

    @BilinearForm
    def bdiv(u, q, w):
        return -div(u) * q

    @BilinearForm
    def newton(u, v, w):
        z = w["z"]
        return dot(_gdot(grad(u), z) + _gdot(grad(z), u), v)

    @LinearForm
    def conv(v, w):
        z = w["z"]
        return dot(_gdot(grad(z), z), v)

    A = visc.assemble(bu)
    B = bdiv.assemble(bu, bp)
    A_visc = A

    tol = 1e-7
    inlet = bu.get_dofs(lambda X: np.abs(X[0]) < tol)
    walls = bu.get_dofs(lambda X: (np.abs(X[1]) < tol) | (np.abs(X[1] - H) < tol))
    cyl_facets = m.facets_satisfying(lambda X: np.hypot(X[0] - cx, X[1] - yc) < R + 0.01 * R, boundaries_only=True)
    cyl = bu.get_dofs(facets=cyl_facets)
    slip = getattr(args, "slip", 0.0) or 0.0
    if slip > 0:  # Navier slip on the cylinder: no Dirichlet rows there, the boundary form instead
        A = A + _slip_form(m, eu, cyl_facets, nu, slip, args.h)
        D_dofs = np.unique(np.concatenate([inlet.all(), walls.all()]))
    else:
        D_dofs = np.unique(np.concatenate([inlet.all(), walls.all(), cyl.all()]))
    bc = np.zeros(nu_dofs + np_dofs)  # the Dirichlet values: the parabola on the inlet, zero elsewhere
    ix = np.concatenate([inlet.nodal["u^1"], inlet.facet["u^1"]])
    y = bu.doflocs[1, ix]
    bc[ix] = 4 * um * y * (H - y) / H**2
    t0 = time.perf_counter()
    # Stokes start
    K = bmat([[A, B.T], [B, None]], "csr")
    rhs = np.zeros(nu_dofs + np_dofs)
    sol = _solve_condensed(K, rhs, bc, D_dofs, splu)
    for it in range(30):
        z = bu.interpolate(sol[:nu_dofs])
        N = newton.assemble(bu, z=z)
        K = bmat([[A + N, B.T], [B, None]], "csr")
        c = conv.assemble(bu, z=z)
        # Newton for F(u) = A u + c(u) + B^T p: J du = -F ; written as J u_new = J u - F = N u - c
        rhs = np.zeros(nu_dofs + np_dofs)
        rhs[:nu_dofs] = N @ sol[:nu_dofs] - c
        new = _solve_condensed(K, rhs, bc, D_dofs, splu)
        d = np.linalg.norm(new - sol) / np.linalg.norm(new)
        sol = new
        if d < 1e-11:
            break
    t_solve = time.perf_counter() - t0
    u, p = sol[:nu_dofs], sol[nu_dofs:]
    # p is fixed by the do-nothing outflow; the force from the residual with phi = e on the cylinder
    z = bu.interpolate(u)
    residual = A_visc @ u + conv.assemble(bu, z=z) + B.T @ p
    res = {}
    for name, comp in (("cD", 0), ("cL", 1)):
        phi = np.zeros(nu_dofs)
        phi[cyl.nodal[f"u^{comp + 1}"]] = 1.0
        phi[cyl.facet[f"u^{comp + 1}"]] = 1.0
        res[name] = -2.0 * (phi @ residual) / (U**2 * D)
    # the parts on the cylinder, by surface integrals
    th, Fp, Fv, Fv1 = surface_forces(m, eu, ep, u, p, cyl_facets, args, U, D)
    for comp, c in ((0, "D"), (1, "L")):
        res[f"c{c}p"], res[f"c{c}v"], res[f"c{c}v1"] = Fp[comp].sum(), Fv[comp].sum(), Fv1[comp].sum()
    res.update(n_u=nu_dofs, n_p=np_dofs, newton=it + 1, solve_s=round(t_solve, 1))
    if args.profile:
        _profile(args, m, u, p, th, Fp, Fv)
    if getattr(args, "keep", False):
        res["evaluator"] = evaluator(m, u, p)
    return res


def _slip_form(m, eu, facets, nu, b, h):
    """The cylinder's Navier slip with slip length ``b`` as a boundary form: :math:`\\oint (\\nu/b)\\,(u\\cdot t)
    (v\\cdot t) + \\gamma\\,(u\\cdot n)(v\\cdot n)\\,ds`, the tangential traction :math:`-\\nu u_t / b` of the
    Laplacian form's natural condition (the curvature term :math:`u_t/R` of the symmetric stress left out, b << R)
    and u.n = 0 by the penalty :math:`\\gamma = 10^6 \\nu / h`.  For the slip study of docs/engineering.md."""
    from skfem import BilinearForm, FacetBasis

    fb = FacetBasis(m, eu, facets=facets, intorder=8)
    gamma = 1e6 * nu / h

    @BilinearForm
    def form(u, v, w):
        n = w.n
        t0, t1 = -n[1], n[0]
        ut, vt = u[0] * t0 + u[1] * t1, v[0] * t0 + v[1] * t1
        un, vn = u[0] * n[0] + u[1] * n[1], v[0] * n[0] + v[1] * n[1]
        return (nu / b) * ut * vt + gamma * un * vn

    return form.assemble(fb)


def evaluator(m, u, p):
    """A function of points (shape (2, n), in the fluid) returning the solution's u (2, n) and p (n,) there, on
    the straight-sided mesh with the same P2 / P1 dofs (as :func:`_profile`)."""
    from skfem import Basis, ElementTriP1, ElementTriP2, ElementVector, MeshTri

    lin = MeshTri(m.p, m.t)
    bl, bpl = Basis(lin, ElementVector(ElementTriP2())), Basis(lin, ElementTriP1())
    return lambda pts: ((bl.probes(pts) @ u).reshape(2, -1), bpl.probes(pts) @ p)


def surface_forces(m, eu, ep, u, p, cyl_facets, args, U, D):
    """The force coefficients on the cylinder by quadrature point of its facets: the angle of each point and
    2 p n ds / (U^2 D), -2 nu (grad u + grad u^T) n ds / (U^2 D) and the same with grad u alone (n out of the
    fluid, into the body), each of shape (2, points)."""
    from skfem import FacetBasis

    fb = FacetBasis(m, eu, facets=cyl_facets, intorder=8)
    uu, pp = fb.interpolate(u), fb.with_element(ep).interpolate(p)
    n, X, wts = fb.normals, fb.global_coordinates(), fb.dx
    g = uu.grad
    k = 2.0 / (U**2 * D)
    Fp = k * pp.value[None] * n * wts[None]
    Fv = -k * args.nu * _gdot(g + np.einsum("ij...->ji...", g), n) * wts[None]
    Fv1 = -k * args.nu * _gdot(g, n) * wts[None]
    th = np.arctan2(X.value[1] - args.yc, X.value[0] - args.cx)
    return th.ravel(), Fp.reshape(2, -1), Fv.reshape(2, -1), Fv1.reshape(2, -1)


def _profile(args, m, u, p, th, Fp, Fv):
    """Write the force on the cylinder by quadrature point (:func:`surface_forces`: angle, pressure and viscous
    parts) and p, u on the circles R + (1, 2, 3) dx (as the SPH profile of ``cylinder_channel_2d_budget.py
    --profile``) to an .npz."""
    from skfem import Basis, ElementTriP1, ElementTriP2, ElementVector, MeshTri

    cx, yc, R = args.cx, args.yc, args.radius
    # point values on circles: the same P2 dofs on the straight-sided mesh (the circles lie off the curved cells)
    lin = MeshTri(m.p, m.t)
    bl, bpl = Basis(lin, ElementVector(ElementTriP2())), Basis(lin, ElementTriP1())
    ang = (np.arange(720) + 0.5) * 2 * np.pi / 720 - np.pi
    rad = R + args.dx * np.array([1.0, 2.0, 3.0])
    pts = np.stack([cx + rad[:, None] * np.cos(ang)[None], yc + rad[:, None] * np.sin(ang)[None]]).reshape(2, -1)
    uv = (bl.probes(pts) @ u).reshape(2, 3, -1)
    pv = bpl.probes(pts) @ p
    np.savez(args.profile, theta=th, Fp=Fp, Fv=Fv, ang=ang, radii=rad, p_circ=pv.reshape(3, -1), u_circ=uv,
             dx=args.dx, R=R, center=np.array([cx, yc]))


def _gdot(g, z):
    """(grad u) z at the quadrature points: sum_j du_i/dx_j z_j."""
    return np.einsum("ij...,j...->i...", g, z)


def _solve_condensed(K, rhs, bc, D_dofs, splu):
    n = K.shape[0]
    I = np.setdiff1d(np.arange(n), D_dofs)
    x = bc.copy()
    b = rhs - K @ x
    lu = splu(K[I][:, I].tocsc(), permc_spec="COLAMD")
    x[I] = lu.solve(b[I])
    return x


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--h", type=float, default=0.004)
    ap.add_argument("--hfar", type=float, default=0.03)
    ap.add_argument("--order", type=int, default=2, choices=(1, 2))
    ap.add_argument("--radius", type=float, default=0.05)
    ap.add_argument("--cx", type=float, default=0.2)
    ap.add_argument("--yc", type=float, default=0.2)
    ap.add_argument("--height", type=float, default=0.41)
    ap.add_argument("--nu", type=float, default=1e-3)
    ap.add_argument("--um", type=float, default=0.3)
    ap.add_argument("--slip", type=float, default=0.0, help="a Navier slip length on the cylinder (0: no slip)")
    ap.add_argument("--profile", help="write the force by angle and p, u near the cylinder to this .npz")
    ap.add_argument("--dx", type=float, default=0.41 / 61, help="the SPH spacing whose circles --profile samples")
    args = ap.parse_args(argv)
    res = solve(args)
    print(" ".join(f"{k}={v:.8g}" if isinstance(v, float) else f"{k}={v}" for k, v in res.items()), flush=True)


if __name__ == "__main__":
    main()
