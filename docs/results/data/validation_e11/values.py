"""Formatting and the two small estimators the pages use beside the product's fits: a weighted
straight line (a statistic's log-slope across S, the trend of an exponent with ln S) and the
weighted mean of per-S values. Both scale their errors by max(1, χ²/dof) as analysis/fit_types.hpp
does for the product's own fits."""
import math

from stores import finite

# The rule every row is judged by: ours within TWO_SIGMA of the seed's number (σ our error), or the
# seed's qualitative sentence tested as it is written.
TWO_SIGMA = 2.0
SUPERSCRIPTS = str.maketrans("-0123456789", "⁻⁰¹²³⁴⁵⁶⁷⁸⁹")


def g(value, digits=3):
    """A number to `digits` significant digits, "—" when there is none."""
    if not finite(value):
        return "—"
    if value != 0 and (abs(value) >= 1e4 or abs(value) < 1e-3):
        mantissa, exponent = f"{value:.{digits - 1}e}".split("e")
        return f"{mantissa}·10" + str(int(exponent)).translate(SUPERSCRIPTS)
    magnitude = math.floor(math.log10(abs(value))) if value != 0 else 0
    if magnitude >= digits - 1:  # 1000 to 2 digits: 1000, not 1e+03
        return f"{round(value, digits - 1 - magnitude):.0f}"
    return f"{value:.{digits}g}"


def pm(value, error, digits=3):
    if not finite(value):
        return "—"
    if not finite(error):
        return g(value, digits)
    return f"{g(value, digits)} ± {g(error, 2)}"


def sigmas(value, error, reference):
    """How many of our σ the value is from the reference (inf without an error)."""
    if not (finite(value) and finite(error)) or error <= 0:
        return math.inf
    return abs(value - reference) / error


def within(value, error, reference, k=TWO_SIGMA):
    return sigmas(value, error, reference) <= k


def weighted_mean(values, errors):
    """Σ v/σ² / Σ 1/σ² and its error; None with no usable point."""
    pairs = [(v, e) for v, e in zip(values, errors) if finite(v) and finite(e) and e > 0]
    if not pairs:
        return None
    weights = [1 / e**2 for _, e in pairs]
    total = sum(weights)
    mean = sum(w * v for w, (v, _) in zip(weights, pairs)) / total
    error = math.sqrt(1 / total)
    if len(pairs) > 1:
        chi2_dof = sum(w * (v - mean) ** 2 for w, (v, _) in zip(weights, pairs)) / (len(pairs) - 1)
        error *= math.sqrt(max(1.0, chi2_dof))
    return mean, error, len(pairs)


def line_fit(x, y, y_errors=None):
    """y = a + b x by weighted least squares (unit weights without errors: then the scatter is
    the noise); returns (b, b_error, n) or None with fewer than 3 points."""
    rows = [(xi, yi, ei if y_errors else 1.0) for xi, yi, ei in
            zip(x, y, y_errors or [1.0] * len(x)) if finite(xi) and finite(yi) and finite(ei) and ei > 0]
    if len(rows) < 3:
        return None
    # The normal equations of a straight line, weights w = 1/σ².
    w = [1 / r[2] ** 2 for r in rows]
    sw = sum(w)
    sx = sum(wi * r[0] for wi, r in zip(w, rows))
    sy = sum(wi * r[1] for wi, r in zip(w, rows))
    sxx = sum(wi * r[0] ** 2 for wi, r in zip(w, rows))
    sxy = sum(wi * r[0] * r[1] for wi, r in zip(w, rows))
    determinant = sw * sxx - sx * sx
    if determinant <= 0:
        return None
    slope = (sw * sxy - sx * sy) / determinant
    intercept = (sy - slope * sx) / sw
    chi2_dof = sum(wi * (r[1] - intercept - slope * r[0]) ** 2 for wi, r in zip(w, rows)) / (len(rows) - 2)
    scale = max(1.0, chi2_dof) if y_errors else chi2_dof
    return slope, math.sqrt(sw / determinant * scale), len(rows)


def log_slope(points):
    """d ln y / d ln x over (x, y, y_error) points with y > 0 (errors of ln y = σ/y)."""
    points = [(x, y, e) for x, y, e in points if finite(x) and finite(y) and y > 0 and x > 0]
    has_errors = all(finite(e) and e > 0 for _, _, e in points)
    return line_fit([math.log(x) for x, _, _ in points], [math.log(y) for _, y, _ in points],
                    [e / y for _, y, e in points] if has_errors else None)


def crossing_of_one(points):
    """Where y(x) crosses 1, interpolated linearly in (ln x, ln y) between the two measured points
    that bracket it, scanning x upwards; None when y does not cross 1 in range."""
    points = sorted((x, y) for x, y in points if finite(x) and finite(y) and x > 0 and y > 0)
    for (x0, y0), (x1, y1) in zip(points, points[1:]):
        if (y0 - 1) * (y1 - 1) <= 0 and y0 != y1:
            t = (0 - math.log(y0)) / (math.log(y1) - math.log(y0))
            return math.exp(math.log(x0) + t * (math.log(x1) - math.log(x0)))
    return None
