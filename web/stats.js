// Running mean of a sampled series with its block-averaged standard error (Flyvbjerg–Petersen),
// for the run page's convergence plot when the server does not send one.

// Standard error of the mean of xs: halve the series repeatedly (pairwise averages) and take the
// largest estimate among the levels that still have at least MIN_BLOCKS blocks, since correlated
// samples make the naive (level 0) estimate too small.
const MIN_BLOCKS = 8;

export function blockedStandardError(xs) {
  let blocks = xs.slice();
  let best = 0;
  while (blocks.length >= MIN_BLOCKS) {
    const n = blocks.length;
    const mean = blocks.reduce((s, v) => s + v, 0) / n;
    // σ²_mean = Σ(x − x̄)² / (n (n − 1))
    const variance = blocks.reduce((s, v) => s + (v - mean) ** 2, 0) / (n * (n - 1));
    best = Math.max(best, Math.sqrt(variance));
    const halved = [];
    for (let i = 0; i + 1 < n; i += 2) halved.push((blocks[i] + blocks[i + 1]) / 2);
    blocks = halved;
  }
  return best;
}

// {strain, mean, error} at up to `points` prefixes of the series.
export function runningMean(strain, values, points = 120) {
  const out = { strain: [], mean: [], error: [] };
  const n = Math.min(strain.length, values.length);
  const step = Math.max(1, Math.floor(n / points));
  let sum = 0;
  let counted = 0;
  for (let i = 0; i < n; ++i) {
    sum += values[i];
    counted += 1;
    if ((i + 1) % step !== 0 && i !== n - 1) continue;
    if (counted < MIN_BLOCKS) continue;
    out.strain.push(strain[i]);
    out.mean.push(sum / counted);
    out.error.push(blockedStandardError(values.slice(0, i + 1)));
  }
  return out;
}
