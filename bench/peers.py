"""Running the two codes of the side-by-side benchmark: LAMMPS on bench/lammps/shear_cell.in and
our `granular simulate --json`. Standard library only."""
import json
import math
import os
import re
import resource
import subprocess
import tempfile
import time

BENCH = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(BENCH)
DECK = os.path.join(BENCH, "lammps", "shear_cell.in")
MAKE_PACKING = os.path.join(BENCH, "lammps", "make_packing.py")
LAMMPS = os.environ.get("LAMMPS", "lmp")
# $GRANULAR, else the README's build/, else the benchmark helper's own build directory
GRANULAR = os.environ.get("GRANULAR") or next(
    (p for p in (os.path.join(ROOT, d, "bin", "granular") for d in ("build", "build-bench")) if os.path.exists(p)),
    os.path.join(ROOT, "build", "bin", "granular"))

ONE_CORE = dict(os.environ, OMP_NUM_THREADS="1", OMPI_MCA_hwloc_base_binding_policy="none")


def children_cpu_seconds():
    """User + system CPU seconds of all waited-for child processes so far."""
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def time_step(S, dt_fraction=0.02, e=0.5, w=0.2):
    """Our dt: dt_fraction * t_c of the lightest free pair with the e-consistent dashpot."""
    zeta = -math.log(e) / math.sqrt(math.pi ** 2 + math.log(e) ** 2)
    m_r = (1 - w) ** 2 / (1 + w * w / 3) / 2
    return dt_fraction * math.pi * math.sqrt(m_r / S) / math.sqrt(1 - zeta * zeta)


def lammps_vars(**values):
    args = []
    for key, value in values.items():
        args += ["-var", key, str(value)]
    return args


def lammps_run(workdir, variables, log_name):
    """Runs the deck; returns (wall seconds of the process, log text)."""
    log = os.path.join(workdir, log_name)
    command = [LAMMPS, "-in", DECK, "-log", log, "-screen", "none", "-nocite"] + lammps_vars(**variables)
    start = time.perf_counter()
    result = subprocess.run(command, cwd=workdir, env=ONE_CORE, capture_output=True, text=True)
    seconds = time.perf_counter() - start
    text = open(log).read() if os.path.exists(log) else ""
    if result.returncode != 0 or "ERROR" in text:
        tail = "\n".join((text or result.stdout + result.stderr).splitlines()[-15:])
        raise RuntimeError(f"LAMMPS failed ({' '.join(command)}):\n{tail}")
    return seconds, text


def loop_times(log_text):
    """[(seconds, steps, atoms)] for each 'Loop time' line of a LAMMPS log."""
    pattern = r"Loop time of ([0-9.eE+-]+) on \d+ procs for (\d+) steps with (\d+) atoms"
    return [(float(s), int(n), int(a)) for s, n, a in re.findall(pattern, log_text)]


def make_data(workdir, grains, seed=1, height=50.0, width=None):
    """The loose initial configuration; returns the data file's name (in workdir) and the
    sample's mean squared diameter (for the deck's mass normalisation)."""
    name = f"cell_N{grains}_s{seed}.data"
    command = ["python3", MAKE_PACKING, "--grains", str(grains), "--seed", str(seed),
               "--height", str(height), "--out", os.path.join(workdir, name)]
    if width:
        command += ["--width", str(width)]
    subprocess.run(command, check=True, capture_output=True)
    with open(os.path.join(workdir, name)) as f:
        mean_d2 = float(re.search(r"mean_d2=([0-9.eE+-]+)", f.readline()).group(1))
    return name, mean_d2


def lammps_prepare(workdir, S, mu_p, grains, seed=1, reuse=True, **extra):
    """Compresses the packing under P at rest; returns (restart name, seconds or None if reused)."""
    pair = "gran/hooke/history"
    restart = f"cell_N{grains}_s{seed}_S{S:g}_mu{mu_p:g}.restart"
    if reuse and os.path.exists(os.path.join(workdir, restart)):
        return restart, None
    data, mean_d2 = make_data(workdir, grains, seed)
    seconds, _ = lammps_run(workdir, dict(mode="prepare", data=data, restart=restart, S=S,
                                          mu_p=mu_p, pair=pair, mean_d2=mean_d2, **extra),
                            f"prepare_{restart}.log")
    return restart, seconds


def lammps_shear(workdir, restart, S, I, mu_p, steps, pair="gran/hooke/history",
                 grain_fix="nve/sphere disc", **extra):
    """Shears for a fixed number of steps. Returns free-grain particle-steps per second from
    LAMMPS's own Loop time (wall clock; start-up and file reading excluded), the same per CPU
    second (Loop time x LAMMPS's "% CPU use": what the rate would be on an idle core), and the
    free grain count."""
    _, log = lammps_run(workdir, dict(mode="shear", restart=restart, S=S, I=I, mu_p=mu_p,
                                      steps=steps, pair=pair, grain_fix=grain_fix, **extra),
                        "shear.log")
    seconds, done_steps, atoms = loop_times(log)[-1]
    cpu_share = float(re.findall(r"([0-9.]+)% CPU use with", log)[-1]) / 100.0
    free = int(re.search(r"(\d+) atoms in group free", log).group(1))
    wall_rate = free * done_steps / seconds
    return wall_rate, wall_rate / min(1.0, cpu_share), free


def ours_simulate(arguments, timeout=3600):
    """Runs `granular simulate ... --json`; returns (parsed JSON, wall seconds of the process,
    CPU seconds of the process)."""
    command = [GRANULAR, "simulate"] + [str(a) for a in arguments] + ["--json"]
    cpu_before = children_cpu_seconds()
    start = time.perf_counter()
    result = subprocess.run(command, env=ONE_CORE, capture_output=True, text=True, timeout=timeout)
    seconds = time.perf_counter() - start
    cpu = children_cpu_seconds() - cpu_before
    if result.returncode not in (0, 1):
        raise RuntimeError(f"granular simulate failed ({' '.join(command)}): {result.stderr[-2000:]}")
    return json.loads(result.stdout), seconds, cpu


def reference_rate(mu_p):
    """The cost model's calibration scene (S 1000, I 0.01, N 2000, H 50, dt t_c/50, 20000 shear
    steps, as bench/lammps_side_by_side.py): this machine's particle-steps per CPU second now, to
    set a measured time against a model calibrated on an idle core (sweeps/cost.hpp's rates)."""
    strain = 20000 * 0.01 * time_step(1000)
    result, _, _ = ours_simulate(["--S", 1000, "--I", 0.01, "--mu-p", mu_p, "--grains", 2000, "--height", 50,
                                  "--transient-strain", strain / 2, "--max-transient-strain", 0,
                                  "--min-strain", strain / 4, "--max-strain", strain, "--rel-tol", 0,
                                  "--sample-strain", strain / 40])
    return result["particle_steps_per_second"]


def lammps_version():
    """The version line of `lmp -h` (e.g. "... - 29 Sep 2021 - Update 2")."""
    return subprocess.run([LAMMPS, "-h"], capture_output=True, text=True).stdout.splitlines()[1].strip()


def granular_plan(sweep, *options):
    """`granular plan --json` on a sweep given as a dict (written to a temporary file), its JSON;
    `options` are plan's own (e.g. "--jobs", "4"). A sweep plan refuses ends the script with
    plan's message."""
    with tempfile.NamedTemporaryFile("w", suffix=".json", delete=False) as f:
        json.dump(sweep, f)
    try:
        out = subprocess.run([GRANULAR, "plan", f.name, "--json", *options], capture_output=True, text=True)
    finally:
        os.unlink(f.name)
    if out.returncode != 0:
        raise SystemExit(f"granular plan refused the sweep: {out.stderr}")
    return json.loads(out.stdout)
