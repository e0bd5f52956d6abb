"""Flyvbjerg-Petersen blocking with Jonsson's automatic level, and the convergence rule of
engine/statistics/convergence.hpp, in Python (standard library) so that the LAMMPS peer's
time series is judged by exactly the rule our engine applies to its own."""
import math

MIN_INDEPENDENT_SAMPLES = 20.0
HALVES_AGREEMENT = 2.0


def _levels(samples):
    """(n_k, c0_k, c1_k, error_k) for every blocking level down to 2 blocks."""
    levels, x = [], list(samples)
    while len(x) >= 2:
        n = len(x)
        mean = sum(x) / n
        c0 = sum((v - mean) ** 2 for v in x) / n
        c1 = sum((x[t] - mean) * (x[t + 1] - mean) for t in range(n - 1)) / n
        levels.append((n, c0, c1, math.sqrt(c0 / (n - 1))))
        x = [0.5 * (x[2 * t] + x[2 * t + 1]) for t in range(n // 2)]
    return levels


def _chi2_99(nu):
    # Wilson-Hilferty: chi2_nu(0.99) ~ nu (1 - 2/(9 nu) + z sqrt(2/(9 nu)))^3, z = 2.3263
    a = 2.0 / (9.0 * nu)
    return nu * (1.0 - a + 2.3263478740408408 * math.sqrt(a)) ** 3


def block_average(samples):
    """(mean, error, independent_samples); error NaN with fewer than 2 samples."""
    if not samples:
        return math.nan, math.nan, 0.0
    mean = sum(samples) / len(samples)
    levels = _levels(samples)
    if not levels:
        return mean, math.nan, 0.0
    d = len(levels)
    tail = [0.0] * (d + 1)
    for j in range(d - 1, -1, -1):
        n, c0, c1, _ = levels[j]
        rho = c1 / c0 if c0 > 0 else 0.0
        tail[j] = tail[j + 1] + n * rho * rho
    chosen = d - 1
    for k in range(d):
        if tail[k] < _chi2_99(d - k):
            chosen = k
            break
    error = levels[chosen][3]
    n_eff = levels[0][1] / error ** 2 if error > 0 else float(len(samples))
    return mean, error, n_eff


def converged(mu_samples, measured_strain, min_strain, rel_tol):
    """The engine's rule: min strain, rel. error <= rel_tol, n_eff >= 20, halves agree."""
    if measured_strain < min_strain or rel_tol <= 0 or len(mu_samples) < 4:
        return False
    mean, error, n_eff = block_average(mu_samples)
    if not (abs(error / mean) <= rel_tol) or n_eff < MIN_INDEPENDENT_SAMPLES:
        return False
    half = len(mu_samples) // 2
    m1, e1, _ = block_average(mu_samples[:half])
    m2, e2, _ = block_average(mu_samples[half:])
    return abs(m1 - m2) <= HALVES_AGREEMENT * math.sqrt(e1 * e1 + e2 * e2)


def median(values):
    v = sorted(values)
    n = len(v)
    if n == 0:
        return math.nan
    return v[n // 2] if n % 2 else 0.5 * (v[n // 2 - 1] + v[n // 2])
