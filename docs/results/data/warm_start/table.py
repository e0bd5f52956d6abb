# Prints the tables of docs/results/warm_start.md from the exports of the three line campaigns:
#   python3 docs/results/data/warm_start/table.py docs/results/data/warm_start/line_*.export.json
# Wall time to measuring start is wall_seconds x measuring_start_strain / strain: the steps per
# unit strain of a run are fixed by its I, H and dt (V only moves by the slip correction).
import json, sys
runs = {}
for path in sys.argv[1:]:
    mode = path.split('line_')[-1].split('.export')[0]
    runs[mode] = sorted(json.load(open(path)), key=lambda r: -r['I_target'])
def est(r, k, digits=4):
    v, e = r.get(k), r.get(k + '_err')
    return '—' if v is None else f'{v:.{digits}f} ± {e:.{digits}f}' if e is not None else f'{v:.{digits}f}'
def start(r):
    s = r.get('measuring_start_strain')
    return None if s is None else s
print('| start | I | status | strain to measuring start | total strain | particle-steps to measuring start [1e9] | particle-steps total [1e9] | wall s to measuring start | wall s total |')
print('|---|---|---|---:|---:|---:|---:|---:|---:|')
totals = {}
for mode, rs in runs.items():
    t = totals.setdefault(mode, [0, 0, 0, 0, 0, 0])
    for r in rs:
        s = start(r)
        w = r.get('wall_seconds') or 0
        ws = None if s is None else w * s / r['strain']
        ps = r['grains'] * r['steps'] / 1e9
        pss = None if s is None else ps * s / r['strain']
        t[0] += s or r['strain']; t[1] += r['strain']; t[2] += ws if ws is not None else w; t[3] += w
        t[4] += pss if pss is not None else ps; t[5] += ps
        print(f"| {mode} | {r['I_target']:g} | {r['status']} | {'—' if s is None else f'{s:.2f}'} | {r['strain']:.2f} | "
              f"{'—' if pss is None else f'{pss:.2f}'} | {ps:.2f} | {'—' if ws is None else f'{ws:.0f}'} | {w:.0f} |")
    print(f"| **{mode}, line** | | | **{t[0]:.2f}** | **{t[1]:.2f}** | **{t[4]:.2f}** | **{t[5]:.2f}** | **{t[2]:.0f}** | **{t[3]:.0f}** |")
print()
print('| I | start | μ | φ | Z | measured I | walls μ_top − μ_bot |')
print('|---|---|---|---|---|---|---|')
for I in sorted({r['I_target'] for rs in runs.values() for r in rs}, reverse=True):
    for mode, rs in runs.items():
        for r in rs:
            if r['I_target'] != I: continue
            print(f"| {I:g} | {mode} | {est(r, 'mu')} | {est(r, 'phi')} | {est(r, 'Z', 3)} | {est(r, 'I', 5)} | "
                  f"{est(r, 'wall_imbalance', 3)} |")
print()
# z = (warm − cold)/sqrt(e_w² + e_c²) per statistic.
if 'cold' in runs:
    print('| I | start | z(μ) | z(φ) | z(Z) |')
    print('|---|---|---:|---:|---:|')
    cold = {r['I_target']: r for r in runs['cold']}
    for mode, rs in runs.items():
        if mode == 'cold': continue
        for r in rs:
            c = cold.get(r['I_target'])
            if c is None: continue
            zs = []
            for k in ('mu', 'phi', 'Z'):
                if r.get(k) is None or c.get(k) is None: zs.append('—'); continue
                zs.append(f"{(r[k] - c[k]) / (r[k + '_err'] ** 2 + c[k + '_err'] ** 2) ** 0.5:+.2f}")
            print(f"| {r['I_target']:g} | {mode} | {' | '.join(zs)} |")
