# Prints the counting table of docs/results/counting.md from docs/results/data/count_*.json.
import glob, json, re
rows = []
for f in glob.glob('docs/results/data/count_*.json'):
    try:
        d = json.load(open(f))
    except Exception:
        continue
    rows.append(d)
rows.sort(key=lambda d: (d['mu_p'], d['S']))
def e(d, k):
    v, s = d.get(k), d.get(k + '_err')
    return '—' if v is None else ('%.3f ± %.3f' % (v, s or 0))
print('| μp | S | I (measured) | strain | status | dZ (all grains) | dZ_bulk | dZ_backbone | backbone_fraction | non_rattler_fraction |')
print('|---|---|---|---|---|---|---|---|---|---|')
for d in rows:
    print('| %g | %g | %.2g | %g | %s | %s | %s | %s | %s | %s |' % (d['mu_p'], d['S'], d['I'], d['strain'], d['status'],
          e(d, 'dZ'), e(d, 'dZ_bulk'), e(d, 'dZ_backbone'), e(d, 'backbone_fraction'), e(d, 'non_rattler_fraction')))
