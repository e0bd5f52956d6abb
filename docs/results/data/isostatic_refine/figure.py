"""The page's figure: the located crossings I*(S) of the refined lines, with their brackets and
fitted power laws, on log axes, as a plain SVG (no plotting library: the page's generator runs on a
fresh machine with nothing but Python)."""
import math

from stores import by_mu_p, finite

WIDTH, HEIGHT = 640, 440
LEFT, RIGHT, TOP, BOTTOM = 70, 170, 20, 50
S_RANGE = (10.0, 3500.0)
I_RANGE = (1e-5, 1.0)
COLOURS = {0.0: "#1f77b4", 0.4: "#d62728"}
LINES = (("isostatic", "isostatic", "none"), ("gamma_tails", "Γ̇ tails", "4 3"))


def x_of(S):
    lo, hi = (math.log10(v) for v in S_RANGE)
    return LEFT + (math.log10(S) - lo) / (hi - lo) * (WIDTH - LEFT - RIGHT)


def y_of(I):
    lo, hi = (math.log10(v) for v in I_RANGE)
    I = min(max(I, I_RANGE[0]), I_RANGE[1])
    return TOP + (hi - math.log10(I)) / (hi - lo) * (HEIGHT - TOP - BOTTOM)


def axes():
    out = [f'<rect x="{LEFT}" y="{TOP}" width="{WIDTH - LEFT - RIGHT}" height="{HEIGHT - TOP - BOTTOM}" '
           'fill="none" stroke="#333"/>']
    for S in (10, 20, 50, 100, 200, 500, 1000, 2000):
        x = x_of(S)
        out.append(f'<line x1="{x:.1f}" y1="{HEIGHT - BOTTOM}" x2="{x:.1f}" y2="{HEIGHT - BOTTOM + 5}" stroke="#333"/>')
        out.append(f'<text x="{x:.1f}" y="{HEIGHT - BOTTOM + 18}" text-anchor="middle" font-size="11">{S}</text>')
    for e in range(-5, 1):
        y = y_of(10.0 ** e)
        out.append(f'<line x1="{LEFT - 5}" y1="{y:.1f}" x2="{LEFT}" y2="{y:.1f}" stroke="#333"/>')
        out.append(f'<line x1="{LEFT}" y1="{y:.1f}" x2="{WIDTH - RIGHT}" y2="{y:.1f}" stroke="#ddd"/>')
        out.append(f'<text x="{LEFT - 8}" y="{y + 4:.1f}" text-anchor="end" font-size="11">1e{e}</text>')
    out.append(f'<text x="{(LEFT + WIDTH - RIGHT) / 2:.0f}" y="{HEIGHT - 12}" text-anchor="middle" font-size="12">'
               'stiffness S</text>')
    out.append(f'<text x="16" y="{(TOP + HEIGHT - BOTTOM) / 2:.0f}" text-anchor="middle" font-size="12" '
               f'transform="rotate(-90 16 {(TOP + HEIGHT - BOTTOM) / 2:.0f})">inertial number I*</text>')
    return out


def line_marks(analysis, refine, name, dash, mu_p):
    colour = COLOURS[mu_p]
    out = []
    group = by_mu_p(analysis, "crossovers", mu_p)
    line = next((l for l in group["lines"] if l["name"] == name), None) if group else None
    target = next((t for t in refine["targets"] if t.get("line") == name), None) if refine else None
    for c in (target["columns"] if target else []):
        if c["mu_p"] != mu_p or not (finite(c.get("I_low")) and finite(c.get("I_high"))):
            continue
        x = x_of(c["S"])
        out.append(f'<line x1="{x:.1f}" y1="{y_of(c["I_low"]):.1f}" x2="{x:.1f}" y2="{y_of(c["I_high"]):.1f}" '
                   f'stroke="{colour}" stroke-width="6" stroke-opacity="0.25"/>')
    if not line:
        return out
    curve = line["fit"].get("curve") or {}
    xs, ys = curve.get("x", []), curve.get("y", [])
    if xs and not line["fit"].get("insufficient_data"):
        path = " ".join(f"{x_of(S):.1f},{y_of(I):.1f}" for S, I in zip(xs, ys) if S > 0 and I > 0)
        out.append(f'<polyline points="{path}" fill="none" stroke="{colour}" stroke-dasharray="{dash}"/>')
    for p in line["points"]:
        if p["along"] != "I" or not finite(p["I"]):
            continue
        x, y = x_of(p["S"]), y_of(p["I"])
        error = p["I_err"] if finite(p.get("I_err")) else 0
        if error > 0:
            out.append(f'<line x1="{x:.1f}" y1="{y_of(p["I"] + error):.1f}" x2="{x:.1f}" '
                       f'y2="{y_of(max(p["I"] - error, 1e-12)):.1f}" stroke="{colour}"/>')
        fill = colour if name == "isostatic" else "white"
        out.append(f'<circle cx="{x:.1f}" cy="{y:.1f}" r="4" fill="{fill}" stroke="{colour}"/>')
    return out


def below_marks(below):
    """Where every run of a column is above zero down to its lowest (S, I, μp): I* lies below that
    I, drawn as a triangle pointing down."""
    out = []
    for S, I, mu_p in below:
        x, y = x_of(S), y_of(I)
        out.append(f'<path d="M {x - 5:.1f} {y - 4:.1f} L {x + 5:.1f} {y - 4:.1f} L {x:.1f} {y + 5:.1f} Z" '
                   f'fill="white" stroke="{COLOURS[mu_p]}"/>')
    return out


def legend(lines=LINES, below=False):
    out, y = [], TOP + 10
    for mu_p, colour in COLOURS.items():
        for name, label, dash in lines:
            fill = colour if name == "isostatic" else "white"
            x = WIDTH - RIGHT + 12
            out.append(f'<line x1="{x}" y1="{y}" x2="{x + 22}" y2="{y}" stroke="{colour}" stroke-dasharray="{dash}"/>')
            out.append(f'<circle cx="{x + 11}" cy="{y}" r="4" fill="{fill}" stroke="{colour}"/>')
            out.append(f'<text x="{x + 28}" y="{y + 4}" font-size="11">{label}, μp {mu_p:g}</text>')
            y += 18
    x = WIDTH - RIGHT + 12
    out.append(f'<line x1="{x + 11}" y1="{y - 6}" x2="{x + 11}" y2="{y + 8}" stroke="#888" stroke-width="6" '
               'stroke-opacity="0.35"/>')
    out.append(f'<text x="{x + 28}" y="{y + 4}" font-size="11">bracket now</text>')
    if below:
        y += 18
        out.append(f'<path d="M {x + 6} {y - 4} L {x + 16} {y - 4} L {x + 11} {y + 5} Z" fill="white" '
                   'stroke="#333"/>')
        out.append(f'<text x="{x + 28}" y="{y + 4}" font-size="11">I* below (g &gt; 0 to here)</text>')
    return out


def crossing_figure(analysis, refine, lines=LINES, below=()):
    """`lines`: the lines drawn, (name, label, dash); `below`: (S, I, μp) of the columns not yet
    bracketed whose runs are all above zero down to that I."""
    body = axes()
    for mu_p in COLOURS:
        for name, _, dash in lines:
            body += line_marks(analysis, refine, name, dash, mu_p)
    body += below_marks(below)
    body += legend(lines, bool(below))
    return (f'<svg xmlns="http://www.w3.org/2000/svg" width="{WIDTH}" height="{HEIGHT}" '
            f'font-family="sans-serif">\n<rect width="100%" height="100%" fill="white"/>\n' +
            "\n".join(body) + "\n</svg>\n")
