"""Gauss-Kronrod nodes and weights for core/src/special/quadrature.rs.

The Kronrod extension of the n-point Gauss-Legendre rule adds the n+1 roots of
the Stieltjes polynomial E_{n+1}, which is orthogonal to every polynomial of
degree <= n under the weight P_n(x) on [-1, 1]. The weights then follow from
exactness on monomials. Everything runs in mpmath at 60 digits; the printed
values are rounded to binary64 by Rust's parser (all 30 printed digits are
trusted). Run: python3 tests/reference/gen_gauss_kronrod.py
"""
import mpmath as mp

mp.mp.dps = 60


def legendre_coeffs(n):
    # coefficients of P_n, lowest power first
    p0, p1 = [mp.mpf(1)], [mp.mpf(0), mp.mpf(1)]
    if n == 0:
        return p0
    for k in range(1, n):
        nxt = [mp.mpf(0)] * (k + 2)
        for i, c in enumerate(p1):
            nxt[i + 1] += (2 * k + 1) * c / (k + 1)
        for i, c in enumerate(p0):
            nxt[i] -= k * c / (k + 1)
        p0, p1 = p1, nxt
    return p1


def integral_monomial(k):
    return mp.mpf(0) if k % 2 else mp.mpf(2) / (k + 1)


def kronrod(n):
    pn = legendre_coeffs(n)
    deg = n + 1
    free = [j for j in range(deg - 2, -1, -2)]  # powers sharing parity with deg
    ks = [k for k in range(n + 1) if (k + n + deg) % 2 == 0][: len(free)]
    A = mp.matrix(len(ks), len(free))
    rhs = mp.matrix(len(ks), 1)
    for row, k in enumerate(ks):
        def moment(j):
            return sum(c * integral_monomial(i + j + k) for i, c in enumerate(pn))
        rhs[row] = -moment(deg)
        for col, j in enumerate(free):
            A[row, col] = moment(j)
    sol = mp.lu_solve(A, rhs)
    e = [mp.mpf(0)] * (deg + 1)
    e[deg] = mp.mpf(1)
    for col, j in enumerate(free):
        e[j] = sol[col]
    kron = mp.polyroots(list(reversed(e)), maxsteps=200, extraprec=200)
    gauss = mp.polyroots(list(reversed(pn)), maxsteps=200, extraprec=200)
    nodes = sorted([mp.re(x) for x in kron] + [mp.re(x) for x in gauss])
    m = len(nodes)
    V = mp.matrix(m, m)
    b = mp.matrix(m, 1)
    for i in range(m):
        b[i] = integral_monomial(i)
        for j in range(m):
            V[i, j] = nodes[j] ** i
    w = mp.lu_solve(V, b)
    gw = []
    for g in sorted(mp.re(x) for x in gauss):
        d = sum(i * c * g ** (i - 1) for i, c in enumerate(pn) if i > 0)
        gw.append(2 / ((1 - g * g) * d * d))
    return nodes, list(w), sorted(mp.re(x) for x in gauss), gw


for n in (7, 10):
    nodes, w, gnodes, gw = kronrod(n)
    print(f"// G{n}K{2*n+1}: Kronrod nodes x >= 0 (descending), weights, and Gauss weights")
    half = [(x, wi) for x, wi in zip(nodes, w) if x >= -mp.mpf(10) ** -50]
    half.sort(key=lambda t: -t[0])
    print("nodes:", ", ".join(mp.nstr(abs(x) if abs(x) > 1e-40 else 0, 30) for x, _ in half))
    print("kronrod weights:", ", ".join(mp.nstr(wi, 30) for _, wi in half))
    gh = sorted([(x, wi) for x, wi in zip(gnodes, gw) if x >= -mp.mpf(10) ** -50], key=lambda t: -t[0])
    print("gauss weights:", ", ".join(mp.nstr(wi, 30) for _, wi in gh))
