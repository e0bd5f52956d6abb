"""The committed stores the results pages are computed from, and what the product computes from
them: `granular analyse` (the fits and crossovers of the service, with the seed's readings) and
`granular export` (each run's statistics). Nothing here fits or estimates on its own; the few
numbers the product does not compute (slopes of a statistic across S, where a per-run ratio
crosses 1) are in laws.py, each with its definition."""
import argparse
import gzip
import json
import math
import pathlib
import shutil
import subprocess
import sys
import tempfile

HERE = pathlib.Path(__file__).resolve().parent

# name -> (committed archive next to this file, the campaign in it, what it is)
STORES = {
    "validation": ("validation_e11.db.gz", "validation_e11",
                   "sweeps/examples/validation_e11.json: the validation grid, engine 11, every seed reading"),
    "corner": ("stiff_corner.db.gz", "stiff_corner",
               "sweeps/examples/stiff_corner.json: μp 0 at S 500, 1000 with I 3·10⁻⁴, 10⁻⁴; μp 0.4 at S 1000, I 3·10⁻⁴"),
    "low_I": ("validation_e11_low_I.db.gz", "validation_e11_low_I",
              "sweeps/examples/validation_e11_low_I.json: S 10⁴ at I 10⁻³ (both μp) and 3·10⁻⁴ (μp 0); μp 0.4 at "
              "S 200, 500 with I 3·10⁻⁴"),
    "plateau": ("dZ_plateau.db.gz", "dZ_plateau",
                "sweeps/examples/dZ_plateau.json: I 10⁻⁴ where the others stop above it at S 200 and 500 (μp 0 at S "
                "200 with I 3·10⁻⁴ and 10⁻⁴; μp 0.4 at S 200 and 500), so every S to 500 reaches its plateau δZ₀"),
    "seed2": ("dZ_frictional_seed2.db.gz", "dZ_frictional_seed2",
              "sweeps/examples/dZ_frictional_seed2.json: a second realization (seed 2) of the S 20-100 lines of μp 0.4, "
              "I 3·10⁻⁴–0.2 (read by the row of δZ's exponent with friction only)"),
    # One store, three campaigns: the same runs' Γ̇ from displacements between snapshots every 0.01,
    # 0.03 and 0.1 strain (read by the tails row only).
    "disp_w0p01": ("gamma_displacement.db.gz", "gamma_displacement",
                   "sweeps/examples/gamma_displacement.json: Γ̇ with u_i from each grain's displacement between "
                   "snapshots 0.01 strain apart (`dGamma_displacement_mean_rate`) beside the instantaneous one, μp 0, S 100 "
                   "and 1000, I 10⁻³–0.03, `max_strain` 6; the same store holds the windows 0.03 and 0.1 "
                   "(`gamma_displacement_w0p03.json`, `gamma_displacement_w0p1.json`)"),
    "disp_w0p03": ("gamma_displacement.db.gz", "gamma_displacement_w0p03", "the window 0.03 strain"),
    "disp_w0p1": ("gamma_displacement.db.gz", "gamma_displacement_w0p1", "the window 0.1 strain"),
    "size": ("size_N2000_e11.db.gz", "size_N2000_e11",
             "sweeps/examples/size_N2000_e11.json: the S 20 and 100 lines of μp 0 at N 2000, H 50"),
    "size_stiff": ("size_N2000_e11_stiff.db.gz", "size_N2000_e11_stiff",
                   "sweeps/examples/size_N2000_e11_stiff.json: N 2000, H 50 at S 200 and 500, I 10⁻³, μp 0"),
    "mean_rate": ("gamma_mean_rate.db.gz", "gamma_mean_rate",
                  "sweeps/examples/gamma_mean_rate.json: Γ̇ over the flow's mean rate (`dGamma_mean_rate`) beside ours, "
                  "μp 0, S 100 and 1000, I 10⁻³–0.03, `max_strain` 6 (read by the tails row only)"),
    "wall_control": ("dH_wall_control.db.gz", "dH_wall_control",
                     "sweeps/examples/dH_wall_control.json: S 100, μp 0, I 0.003–0.1 under the seed's top wall "
                     "(`wall_control` pressure_feedback), with its seeds 2 and 3, the gains τ_w 0.2 and 5 and S 1000 as "
                     "campaigns of the same store ([dH_wall_control.md](dH_wall_control.md))"),
    "rotation": ("dEk_rotation.db.gz", "dEk_rotation",
                 "sweeps/examples/dEk_rotation.json: the S 100 line of μp 0.4 again with each grain's rotational "
                 "kinetic energy (`dEk_rot`; the same trajectories, `dEk` bit for bit; read by the δE_k row only)"),
    "size_frictional": ("size_N2000_e11_frictional.db.gz", "size_N2000_e11_frictional",
                        "sweeps/examples/size_N2000_e11_frictional.json: the S 100 line of μp 0.4 at I ≤ 0.03 in the "
                        "N 2000, H 50 cell, with `dEk_rot` (read by the δE_k row only)"),
    # The refined campaigns of issue 25: the isostatic line located by refinement, each crossing
    # narrowed toward ±10 % in I* (read by the isostatic row only). The stiff store began as a copy of the refined
    # one, so its S 1000 runs are the same runs (analyse counts each once).
    "refined": ("../isostatic_refine/isostatic_refine.db.gz", "isostatic_refine",
                "sweeps/examples/isostatic_refine.json: the isostatic line (with μc and the tails line) by "
                "refinement, S 20–1000, μp 0 and 0.4 ([isostatic_refine.md](isostatic_refine.md))"),
    "refined_stiff": ("../isostatic_stiff/isostatic_stiff.db.gz", "isostatic_stiff",
                      "sweeps/examples/isostatic_stiff.json: its stiff end by refinement, S 1000 and 2000 "
                      "([isostatic_stiff.md](isostatic_stiff.md))"),
}
# The campaigns of the wall_control store beside its own: the realizations at the default gain, and
# the gains (docs/results/dH_wall_control.md).
WALL_CONTROL_SEEDS = ("dH_wall_control", "dH_wall_control_seed2", "dH_wall_control_seed3")
WALL_CONTROL_GAINS = {0.2: "dH_wall_control_tau0p2", 5.0: "dH_wall_control_tau5"}
WALL_CONTROL_STIFF = "dH_wall_control_S1000"  # the default gain at S 1000, seed 1
# The N 500 campaigns analysed together (the page's default), and the N 2000 ones.
N500 = ("validation", "corner", "low_I", "plateau")
N2000 = ("size", "size_stiff")

# The seed's readings the pages put beside ours (analysis/readings.hpp).
READINGS = ["dZ_bulk=dZ_bulk_zeta_fraction", "phi=phi_cell", "phi=phi_overlap_corrected",
            "dEp=dEp_grains", "dEp=dEp_blocks"]


def peer_points():
    """LAMMPS against ours on the same scene (docs/results/data/mu_peer/mu_peer.json; its page
    docs/results/mu_c_peer.md): code -> {(S, I): (μ, error)}."""
    path = HERE.parent / "mu_peer" / "mu_peer.json"
    points = {}
    if path.exists():
        for p in json.loads(path.read_text())["points"]:
            points.setdefault(p["code"], {})[(p["S"], p["I"])] = (p["mu"], p["mu_err"])
    return points


def finite(value):
    return value is not None and isinstance(value, (int, float)) and math.isfinite(value)


class Stores:
    """The committed archives gunzipped into a temporary folder, read by the given binary: the
    table STORES next to this file, or another page's (name -> (archive, campaign, what it is))
    in the folder `here`."""

    def __init__(self, binary, table=None, here=None):
        self.binary = binary
        self.table = table if table is not None else STORES
        self.here = here if here is not None else HERE
        self.folder = pathlib.Path(tempfile.mkdtemp(prefix="granular_pages_"))
        self.paths = {}
        for name, (archive, _, _) in self.table.items():
            source = self.here / archive
            if not source.exists():
                continue
            target = self.folder / pathlib.Path(archive).name[:-3]
            if not target.exists():  # one archive may hold several campaigns of the table
                with gzip.open(source, "rb") as packed, open(target, "wb") as out:
                    shutil.copyfileobj(packed, out)
            self.paths[name] = str(target)
        self._analyses = {}
        self._exports = {}

    def close(self):
        shutil.rmtree(self.folder, ignore_errors=True)

    def has(self, name):
        return name in self.paths

    def archive_size(self, name):
        return (self.here / self.table[name][0]).stat().st_size

    def _granular(self, *arguments):
        return subprocess.run([self.binary, *arguments], check=True, capture_output=True, text=True).stdout

    def analysis(self, joined=N500, reading=None, I_range=None, gamma=None):
        """`granular analyse` over the runs of the joined stores' campaigns, with one reading
        and over one range of target I (low, high) when given. `gamma`: with the runs' Γ̇
        p.d.f.s (their fits and the tails line), by default only for the analysis of every I
        with our readings (the pages read Γ̇ only there; leaving them out is most of the time
        of the other analyses)."""
        joined = tuple(name for name in joined if self.has(name))
        if gamma is None:
            gamma = reading is None and I_range is None
        key = (joined, reading, I_range, gamma)
        if key not in self._analyses:
            first, *rest = joined
            arguments = ["analyse", "--db", self.paths[first], "--campaign", self.table[first][1]]
            if rest:
                arguments += ["--with", ",".join(f"{self.paths[n]}:{self.table[n][1]}" for n in rest)]
            if reading:
                arguments += ["--reading", reading]
            if I_range:
                arguments += ["--I-range", f"{I_range[0]:g}:{I_range[1]:g}"]
            if not gamma:
                arguments += ["--no-gamma-pdf"]
            self._analyses[key] = json.loads(self._granular(*arguments))
        return self._analyses[key]

    def plan(self, points, grains=500, height=25, max_strain=20):
        """Core-hours `granular plan` predicts for runs at these (S, I, μp) in the validation
        campaign's set-up (its compiled-in calibration, so that the page does not depend on the
        machine that regenerates it)."""
        sweep = {"name": "cost", "points": [{"S": S, "I": I, "mu_p": mu_p} for S, I, mu_p in points],
                 "system": {"grains": grains, "height": height, "polydispersity": 0.2, "restitution": 0.5,
                            "kt_over_kn": 0.5, "seed": 1},
                 "convergence": {"transient_strain": 1, "min_strain": 2, "max_strain": max_strain, "rel_tol": 0.02}}
        return self.plan_sweep(sweep)

    def plan_sweep(self, sweep):
        """Core-hours `granular plan` predicts for a whole sweep (a dict), on its compiled-in
        calibration."""
        path = self.folder / "cost.json"
        path.write_text(json.dumps(sweep))
        return json.loads(self._granular("plan", str(path), "--json"))["core_hours"]

    def decisions(self, name):
        """The refinement's decisions log of the store's campaign (`granular export --decisions`)."""
        return json.loads(self._granular("export", "--db", self.paths[name], "--campaign", self.table[name][1],
                                         "--decisions"))

    def campaign_runs(self, name, campaign):
        """Every run of another campaign of the store `name`, as `granular export` gives it."""
        key = (name, campaign)
        if key not in self._exports:
            self._exports[key] = json.loads(self._granular(
                "export", "--db", self.paths[name], "--campaign", campaign, "--format", "json")) \
                if self.has(name) else []
        return self._exports[key]

    def runs(self, name):
        """Every run of the store's campaign that has a result, as `granular export` gives it."""
        if name not in self._exports:
            self._exports[name] = json.loads(self._granular(
                "export", "--db", self.paths[name], "--campaign", self.table[name][1], "--format", "json")) \
                if self.has(name) else []
        return self._exports[name]


def page_arguments(description, root):
    """The command line every page generator takes: --binary (the granular to read the stores
    with) and --check (write nothing; exit 1 if a committed page differs)."""
    parser = argparse.ArgumentParser(description=description, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--binary", default=str(root / "build/bin/granular"))
    parser.add_argument("--check", action="store_true", help="write nothing; exit 1 if a committed page differs")
    return parser.parse_args()


def write_pages(pages, check, script, root):
    """Writes each page (path -> text) that differs from its committed file; with `check`, writes
    nothing and returns 1 if any differs (the CI test), naming the script that regenerates it."""
    stale = [path for path, text in pages.items() if not path.exists() or path.read_text() != text]
    if check:
        for path in stale:
            print(f"{path.relative_to(root)} differs from what the committed stores give; run {script}",
                  file=sys.stderr)
        return 1 if stale else 0
    for path in stale:
        path.write_text(pages[path])
        print(f"wrote {path.relative_to(root)}")
    return 0


def by_mu_p(analysis, part, mu_p):
    """One μp's group of /fits (part "fits") or /crossovers (part "crossovers")."""
    for group in analysis[part]["by_mu_p"]:
        if abs(group["mu_p"] - mu_p) < 1e-12:
            return group
    return None


def line(analysis, mu_p, name):
    group = by_mu_p(analysis, "crossovers", mu_p)
    return next((l for l in group["lines"] if l["name"] == name), None) if group else None


def usable_runs(stores, name, analysis):
    """The runs of a store that entered the fits: a measuring status and not in `excluded`."""
    excluded = {row["run_id"] for row in analysis["fits"]["excluded"]}
    return [r for r in stores.runs(name)
            if r["status"] in ("converged", "unconverged", "overlap_bound") and r["run_id"] not in excluded]
