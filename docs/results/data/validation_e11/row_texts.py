"""What every row of the law table shares: the seed quoted, a cost by `granular plan`."""
import math

from values import g


def q(text):
    """The seed's words, quoted."""
    return f"“{text}”"


def cost(laws, points, grains=500, height=25, max_strain=20):
    return f"{g(laws.stores.plan(points, grains, height, max_strain), 2)} core-hours by `granular plan`"


def capitalized(text):
    return text[:1].upper() + text[1:]


def statistics_median(values):
    """The upper median (a value of the list), NaN for none."""
    ordered = sorted(values)
    return ordered[len(ordered) // 2] if ordered else math.nan
