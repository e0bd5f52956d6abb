import sqlite3, sys, statistics as st
db = sqlite3.connect(sys.argv[1]); block = float(sys.argv[2]) if len(sys.argv) > 2 else 2
for name, run_id in db.execute("select c.name, r.run_id from runs r join campaign_runs cr using(run_id) join campaigns c on c.id=cr.campaign_id order by c.id"):
    rows = db.execute("select strain, H, phi, mu, Z from run_series where run_id=? order by idx", (run_id,)).fetchall()
    out = {}
    for s, H, phi, mu, Z in rows:
        out.setdefault(int(s // block), []).append((H, phi, mu))
    print(f"{name:8s} H:", " ".join(f"{st.mean(x[0] for x in v):5.2f}" for v in out.values()))
    print(f"{'':8s} phi:", " ".join(f"{st.mean(x[1] for x in v):.3f}" for v in out.values()))
    print(f"{'':8s} mu:", " ".join(f"{st.mean(x[2] for x in v):.3f}" for v in out.values()))
    r = db.execute("select mu_top, mu_bot, slip_top, slip_bottom, I, I_lower, I_upper from run_statistics where run_id=?", (run_id,)).fetchone()
    print(f"{'':8s} mu_top/bot {r[0]:.3f}/{r[1]:.3f} slip {r[2]:.3f}/{r[3]:.3f} I {r[4]:.4f} ({r[5]:.4f}/{r[6]:.4f})")
