"""The exact stationary mean energy of the linear impact oscillator at off-node
points, the independent check of the `linear-exact` theory and of the exact solver
(tests/reference/linear_fpk.txt). The table itself comes from the exact solver:
`cargo run --release -p vibro --example fpk_tables -- linear`.

    x'' + b x' + x = xi(t)   (x > 0),    v -> -r v  at x = 0     (a = f = 1)

Any linear case scales to this one: <H> = (f^2 / sqrt(a)) g(r, b / sqrt(a)). We solve
the stationary Fokker-Planck equation on (x, v) by finite volumes on a tensor grid
graded towards the stop and towards v = 0 (where the rebound map v -> -r v
concentrates the density): second-order upwind transport in x, central drift and
diffusion in v, zero flux on the outer edges, and the outflow through x = 0 at
velocity -w fed back, conservatively, into the cells of velocity r w. The mean energy
of two grids (n and 2n cells per half axis) is extrapolated as of second order.

Checks: at r = 1 the solver must reproduce the Gibbs value <H> = 1/(2b) (printed);
the Monte Carlo of docs/fidelity.md agrees with it within its 0.1 % standard error.

Run from the repository root (about a minute on two cores):
    python3 tests/reference/gen_linear_fpk.py
Needs numpy and scipy.
"""
import os
import sys
import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from multiprocessing import Pool

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))

# Off-node points for the interpolation test.
CHECKS = [(0.7, 0.02), (0.42, 0.2), (0.33, 0.005), (0.85, 0.5), (0.55, 2.0), (0.93, 0.0015)]


def kappa_jump(r, beta):
    if beta < 1e-8:
        p1, p2 = 1.0, 0.5
    else:
        p1 = -np.expm1(-beta) / beta
        p2 = (np.exp(-beta) - 1.0 + beta) / beta ** 2
    return (1 - r * r) * p1 / (2 * ((1 - r * r) * p2 + r * r * p1))


def g_jump(r, b):
    return 1.0 / (2.0 * (b + 2.0 * kappa_jump(r, np.pi * b) / np.pi))


def graded(n, length, gamma=1.6):
    return length * np.linspace(0.0, 1.0, n + 1) ** gamma


def mean_energy(r, b, n, rho_max, cubic=0.0):
    """<H> of the finite-volume solution with n cells per half axis: v on
    [-rho_max, rho_max], x on [0, A] with A the amplitude of energy rho_max^2 / 2
    (rho_max itself for the linear force). `cubic` adds the force -cubic x^3 (used by
    gen_cubic_fpk.py)."""
    energy_max = 0.5 * rho_max ** 2
    x_max = np.sqrt(4.0 * energy_max / (1.0 + np.sqrt(1.0 + 4.0 * cubic * energy_max)))
    xf = graded(n, x_max)
    vf = graded(n, rho_max)
    vf = np.concatenate([-vf[::-1], vf[1:]])
    xc, dx = 0.5 * (xf[1:] + xf[:-1]), np.diff(xf)
    vc, dv = 0.5 * (vf[1:] + vf[:-1]), np.diff(vf)
    nx, nv = len(xc), len(vc)
    J = np.arange(nv)
    rows, cols, vals = [], [], []

    def add(r_, c_, w):
        w = np.ravel(w)
        rows.append(np.broadcast_to(r_, w.shape).ravel())
        cols.append(np.broadcast_to(c_, w.shape).ravel())
        vals.append(w)

    cell = lambda i, j: i * nv + j

    def extrapolate(i_face, a, b_):
        # value at x-face i_face from the cell centres a and b_ (linear)
        if b_ < 0 or b_ >= nx:
            return [(a, 1.0)]
        t = (xf[i_face] - xc[a]) / (xc[b_] - xc[a])
        return [(a, 1.0 - t), (b_, t)]

    # Transport in x: mass flux v p dv through face i from cell i-1 into cell i.
    pos = vc > 0
    for i in range(1, nx):
        for side, weights in ((pos, extrapolate(i, i - 1, i - 2)), (~pos, extrapolate(i, i, i + 1))):
            for k, w in weights:
                flux = np.where(side, vc * w * dv, 0.0)
                add(cell(i - 1, J), cell(k, J), -flux)
                add(cell(i, J), cell(k, J), flux)
    # Outflow through x = 0 (v < 0) and the impact map into v > 0.
    at_stop = extrapolate(0, 0, 1)
    for k in np.nonzero(vc < 0)[0]:
        out = -vc[k] * dv[k]
        lo_u, hi_u = r * (-vf[k + 1]), r * (-vf[k])
        overlap = np.clip(np.minimum(vf[1:], hi_u) - np.maximum(vf[:-1], lo_u), 0.0, None)
        tgt = np.nonzero(overlap > 0)[0]
        share = overlap[tgt] / (hi_u - lo_u)
        for i, w in at_stop:
            add(np.array([cell(0, k)]), np.array([cell(i, k)]), np.array([-out * w]))
            add(cell(0, tgt), np.full(len(tgt), cell(i, k)), out * w * share)
    # Drift (-x - b v) and diffusion 1/2 in v, central, through face j from j-1 into j.
    I = np.arange(nx)
    for j in range(1, nv):
        drift = -xc - cubic * xc ** 3 - b * vf[j]
        t = (vf[j] - vc[j - 1]) / (vc[j] - vc[j - 1])
        g = 1.0 / (vc[j] - vc[j - 1])
        w_lo = (drift * (1.0 - t) + 0.5 * g) * dx
        w_hi = (drift * t - 0.5 * g) * dx
        add(cell(I, j - 1), cell(I, j - 1), -w_lo)
        add(cell(I, j), cell(I, j - 1), w_lo)
        add(cell(I, j - 1), cell(I, j), -w_hi)
        add(cell(I, j), cell(I, j), w_hi)
    size = nx * nv
    m = sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(size, size)).tolil()
    m[0, :] = (dx[:, None] * dv[None, :]).ravel()  # normalisation replaces one balance
    rhs = np.zeros(size)
    rhs[0] = 1.0
    p = spla.spsolve(m.tocsc(), rhs).reshape(nx, nv)
    potential = 0.5 * xc ** 2 + 0.25 * cubic * xc ** 4
    energy = potential[:, None] + 0.5 * vc[None, :] ** 2 + (dx[:, None] ** 2 + dv[None, :] ** 2) / 24.0
    return float((p * dx[:, None] * dv[None, :] * energy).sum())


def g_exact(args):
    """(g, error estimate): Richardson from n = 100 and 200, domain 25 energy scales.
    args = (r, b) or (r, b, cubic)."""
    r, b = args[0], args[1]
    cubic = args[2] if len(args) > 2 else 0.0
    rho = np.sqrt(2.0 * 25.0 * g_jump(r, b))
    coarse = mean_energy(r, b, 100, rho, cubic)
    fine = mean_energy(r, b, 200, rho, cubic)
    return fine + (fine - coarse) / 3.0, abs(fine - coarse) / 3.0


def main():
    with Pool(2) as pool:
        gibbs = pool.map(g_exact, [(1.0, 0.5), (1.0, 0.1)])
        for (b, (g, err)) in zip((0.5, 0.1), gibbs):
            print(f"check r = 1, b = {b}: g = {g:.7f}, Gibbs 1/(2b) = {1 / (2 * b):.7f}, est. error {err:.1e}")
        checks = pool.map(g_exact, CHECKS)
    with open(os.path.join(HERE, "linear_fpk.txt"), "w") as out:
        out.write("# generated by tests/reference/gen_linear_fpk.py; do not edit\n")
        out.write("# exact mean energy of x'' + b x' + x = xi, x > 0, v -> -r v (a = f = 1), off the table's nodes\n")
        out.write("# r b g estimated_error\n")
        for (r, b), (g, err) in zip(CHECKS, checks):
            out.write(f"{r!r} {b!r} {g!r} {err!r}\n")
    print("wrote", os.path.join(HERE, "linear_fpk.txt"))


if __name__ == "__main__":
    sys.exit(main())
