import sqlite3, sys
rows = {}
for v in sys.argv[1:]:
    db = sqlite3.connect(f"file:{v}.db?mode=ro", uri=True)
    for S, I, mu_p, status, strain, start, wall in db.execute(
        """select r.S, r.I, r.mu_p, r.status, s.strain, s.measuring_start_strain,
                  (r.finished_at - r.started_at)/1000.0 from runs r left join run_statistics s using(run_id)"""):
        rows.setdefault((S, I, mu_p), {})[v] = (status, strain, start, wall)
def f(x, spec):
    return "—" if not isinstance(x, (int, float)) else format(x, spec)
print("| S | I | μp | " + " | ".join(f"{v}: status, strain (steady from), wall s" for v in sys.argv[1:]) + " |")
print("|---:|---:|---:|" + "---|" * len(sys.argv[1:]))
tot = {v: [0, 0] for v in sys.argv[1:]}
measured = {v: 0 for v in sys.argv[1:]}
for k in sorted(rows):
    cells = []
    for v in sys.argv[1:]:
        st, strain, start, wall = rows[k].get(v, ("—", None, None, None))
        cells.append(f"{st}, {f(strain, '.1f')} ({f(start, '.1f')}), {f(wall, '.0f')}")
        if isinstance(strain, float): tot[v][0] += strain
        if isinstance(wall, float): tot[v][1] += wall
        if isinstance(start, float): measured[v] += 1
    print(f"| {k[0]:g} | {k[1]:.3g} | {k[2]:g} | " + " | ".join(cells) + " |")
print("| total | | | " + " | ".join(f"{measured[v]} measuring, {tot[v][0]:.0f} strain, {tot[v][1]:.0f} s" for v in sys.argv[1:]) + " |")
