"""The correction loop's operator on a free cube of particles, against the lattice bound that
Chebyshev semi-iteration takes as the top of its interval (docs/performance_correction.md):
    python3 scripts/correction_spectrum.py [SIDE ...] > docs/results/correction_spectrum.txt
With positions fixed, one iteration maps δp to δp − K δp, K = Ω c²δt² D G R (src/sph/
bao2009_correction.rs): D the difference-form divergence Σ_j m (v_i − v_j)·∇W_ij, G the
symmetric gradient Σ_j m (a_i + a_j) ∇W_ij, R = 1/max(ρ_i, 0.9 ρ0)². The solver's density
comes from the continuity equation and starts at ρ0, so ρ_i = ρ0 is the cube at its first step;
the summation density (light corners, lifted to the floor) is a bound for a surface that has
thinned out. In units dx = ρ0 = 1, cubic spline, h = 1.3 dx: the eigenvalues of D G R against
the lattice's λ_max = V² max_k |S(k)|² (src/sph/stability.rs), numpy only."""
import itertools
import sys

import numpy as np

H = 1.3
SIGMA = 1.0 / (np.pi * H**3)


def kernel(r):
    q = r / H
    return SIGMA * np.where(q < 1, 1 - 1.5 * q * q + 0.75 * q**3, np.where(q < 2, 0.25 * (2 - q) ** 3, 0.0))


def grad_factor(r):
    """F(r) with ∇W(r) = F(r) r."""
    q = r / H
    dw = SIGMA * np.where(q < 1, (-3 * q + 2.25 * q * q) / H, np.where(q < 2, -0.75 * (2 - q) ** 2 / H, 0.0))
    return np.where(r > 0, dw / np.maximum(r, 1e-12), 0.0)


def lattice_lambda(samples=24):
    reach = int(np.ceil(2 * H))
    offs = np.array([o for o in itertools.product(range(-reach, reach + 1), repeat=3)
                     if 0 < np.linalg.norm(o) < 2 * H], float)
    f = grad_factor(np.linalg.norm(offs, axis=1))
    ks = np.linspace(0.0, np.pi, samples + 1)
    best = 0.0
    for k in itertools.product(ks, repeat=3):
        s = ((f * np.sin(offs @ np.array(k)))[:, None] * offs).sum(0)
        best = max(best, s @ s)
    return best


def cube_spectrum(side, summation):
    x = np.array(list(itertools.product(range(side), repeat=3)), float)
    n = len(x)
    d = x[:, None, :] - x[None, :, :]
    r = np.linalg.norm(d, axis=2)
    inside = r < 2 * H
    rho = (kernel(r) * inside).sum(1) if summation else np.ones(n)
    grad = (grad_factor(r) * inside)[:, :, None] * d  # m ∇W_ij, m = 1
    own = grad.sum(1)
    g = np.transpose(grad, (0, 2, 1)).copy()  # (i, component, j)
    g[np.arange(n), :, np.arange(n)] += own
    dmat = -grad.copy()  # (i, j, component)
    dmat[np.arange(n), np.arange(n), :] += own
    r_weight = 1.0 / np.maximum(rho, 0.9) ** 2
    k = np.einsum("ijc,jcl->il", dmat, g) * r_weight[None, :]
    w, v = np.linalg.eig(k)
    top = np.argmax(w.real)
    where = np.argsort(np.abs(v[:, top]))[-4:]
    return n, w, x[where], rho[where]


if __name__ == "__main__":
    lam = lattice_lambda()
    print(f"lattice λ_max (dx = ρ0 = 1, h = {H} dx): {lam:.4f}")
    for side in [int(s) for s in sys.argv[1:]] or [6, 8, 10]:
        for summation in (False, True):
            n, w, at, rho = cube_spectrum(side, summation)
            label = "summation density, floor 0.9 ρ0" if summation else "ρ = ρ0"
            print(f"cube {side}³ = {n} particles, {label}: eigenvalues {w.real.min():.2e} .. {w.real.max():.4f}"
                  f" (largest imaginary part {np.abs(w.imag).max():.1e}); largest over the lattice's"
                  f" {w.real.max() / lam:.3f}; its mode largest at {at.astype(int).tolist()} (ρ {np.round(rho, 3).tolist()})")
