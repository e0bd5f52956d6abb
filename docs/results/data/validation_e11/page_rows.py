"""The law table of docs/results/validation.md: one row per law of the seed (laws.Row), from
rows_rheology.py and rows_fluctuations.py. Each "differs" names the experiment that shows why, with
a guard: when the committed data stop showing it, the row turns "open" and says so, instead of
keeping an explanation the data no longer give."""
from rows_fluctuations import dEk_row, dEp_rows, dH_row, doubling_row, energy_rows, tails_row
from rows_rheology import alpha_rows, dZ0_row, dZ_exponent_rows, isostatic_row, mu_c_rows, phi_rows


def law_rows(laws):
    return (alpha_rows(laws) + mu_c_rows(laws) + phi_rows(laws) + dZ_exponent_rows(laws) + [dZ0_row(laws),
            isostatic_row(laws)] + dEk_row(laws) + energy_rows(laws) + dEp_rows(laws) + [dH_row(laws),
            tails_row(laws), doubling_row(laws)])


def open_rows(rows):
    still = [r for r in rows if r.verdict == "open"]
    if not still:
        return "No row is open."
    lines = [f"## The open rows ({len(still)}) and what would settle each", ""]
    for r in still:
        lines.append(f"- **{r.law}**: {r.settle}.")
    return "\n".join(lines)
