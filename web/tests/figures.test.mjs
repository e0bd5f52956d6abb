// Unit tests of the dashboard's data reduction (no browser): node --test web/tests/figures.test.mjs
import test from "node:test";
import assert from "node:assert/strict";
import { campaignData, figMuI, figAlpha, figCrossovers, figDEk, figDZ, figDZ0, linesNotFound } from "../figures.js";
import { stiffnessColour } from "../colors.js";
import { execFileSync } from "node:child_process";
import path from "node:path";
import { fileURLToPath } from "node:url";
import { useSchema } from "../schema.js";

// The server's tables, as `granular schema --json` prints them (GET /api/schema's body): the
// figures read the run statuses from them. GRANULAR: the binary (default build/bin/granular).
const here = path.dirname(fileURLToPath(import.meta.url));
const granular = process.env.GRANULAR ?? path.join(here, "..", "..", "build", "bin", "granular");
useSchema(JSON.parse(execFileSync(granular, ["schema", "--json"], { encoding: "utf8" })));

// The block-averaged error and the running mean are the server's (engine::statistics::
// block_average; tests/engine/statistics_block_average_test.cpp checks the AR(1) case,
// tests/server/api_json_test.cpp the served running mean): no statistics are computed here.

function run(id, S, I, mu, status = "converged") {
  return { run_id: String(id), status, S, I_target: I, I, mu_p: 0, mu, mu_err: 0.001, dZ: -0.1, dEk: I };
}

const RUNS = [run(1, 100, 0.001, 0.30), run(2, 100, 0.01, 0.33), run(3, 1000, 0.001, 0.29), run(4, 1000, 0.01, 0.32, "unconverged"),
  { run_id: "5", status: "pending", S: 1000, I_target: 0.1, mu_p: 0 }];

test("Fig. 1a without fits shows μ itself and says so", () => {
  const figure = figMuI(campaignData(RUNS, null, null));
  const points = figure.traces.filter((t) => !t.isFit).flatMap((t) => t.y);
  assert.deepEqual(points.sort(), [0.29, 0.3, 0.32, 0.33]);
  assert.equal(figure.y.log, false);
  assert.match(figure.notes.join(" "), /μc not fitted/);
});

test("Fig. 1a subtracts μc(S) of the collapse fit, else the global μc", () => {
  const collapse = { insufficient_data: false, a: 1, alpha: 0.5, mu_c_by_S: [{ S: 100, mu_c: 0.28 }, { S: 1000, mu_c: 0.27 }] };
  const global = { insufficient_data: false, mu_c: 0.25, a: 1, alpha: 0.5 };
  const withCollapse = figMuI(campaignData(RUNS, { by_mu_p: [{ mu_p: 0, mu_I: { global, collapse } }] }, null));
  const reduced = Object.fromEntries(withCollapse.traces.filter((t) => !t.isFit).map((t) => [t.name, t.y.map((v) => +v.toFixed(6))]));
  assert.deepEqual(reduced["S=100, μp=0"], [0.02, 0.05]);
  assert.deepEqual(reduced["S=1000, μp=0"], [0.02, 0.05]);
  const globalOnly = figMuI(campaignData(RUNS, { by_mu_p: [{ mu_p: 0, mu_I: { global } }] }, null));
  const y = globalOnly.traces.filter((t) => !t.isFit).flatMap((t) => t.y.map((v) => +v.toFixed(6)));
  assert.deepEqual(y.sort(), [0.04, 0.05, 0.07, 0.08]);
  // The unconverged run is drawn with an open marker.
  const s1000 = globalOnly.traces.find((t) => t.name === "S=1000, μp=0");
  assert.deepEqual(s1000.marker.symbol, ["circle", "circle-open"]);
});

test("insufficient fits give notes and no points, never a broken figure", () => {
  const insufficient = { insufficient_data: true, reason: "2 runs, need 4" };
  const fits = { by_mu_p: [{ mu_p: 0, mu_I: { global: insufficient }, dZ_I: { per_S: [], dZ0_vs_S: insufficient } }] };
  const alpha = figAlpha(campaignData(RUNS, fits, null));
  assert.equal(alpha.traces.length, 0);
  assert.match(alpha.notes.join(" "), /2 runs, need 4/);
  assert.equal(figDZ0(campaignData(RUNS, fits, null)).traces.length, 0);
});

test("Fig. 4a draws the count /fits names, and says which it is", () => {
  const runs = RUNS.map((r, k) => ({ ...r, dZ_bulk: [-0.2, -0.21, -0.22, -0.23][k], dZ_bulk_err: 0.001 }));
  const meaning = "the bulk grains (wall layers excluded), rattlers included";
  const fits = { by_mu_p: [{ mu_p: 0, dZ_I: { count: "dZ_bulk", count_meaning: meaning, per_S: [] } }] };
  const figure = figDZ(campaignData(runs, fits, null));
  const points = figure.traces.filter((t) => !t.isFit).flatMap((t) => t.y);
  assert.deepEqual(points.sort(), [-0.2, -0.21, -0.22, -0.23].sort());
  assert.match(figure.notes.join(" "), /dZ_bulk: the bulk grains/);
  assert.match(figure.y.title, /dZ_bulk/);
  // Without a named count (an older server) it draws the all-grain dZ.
  const old = figDZ(campaignData(runs, null, null));
  assert.deepEqual(old.traces.flatMap((t) => t.y), [-0.1, -0.1, -0.1, -0.1]);
});

test("Fig. 5 draws the crossover points and the power law I = K·S^p", () => {
  const crossovers = { by_mu_p: [{ mu_p: 0, lines: [{ name: "isostatic", points: [{ S: 100, I: 0.01, I_err: 0.001 }, { S: 1000, I: 0.0002, I_err: 0.00002 }],
    fit: { insufficient_data: false, prefactor: 25, exponent: -1.7, exponent_err: 0.1,
      // The server's samples of its fitted model (api_json.cpp, fit_curves.hpp).
      curve: { x: [100, 300, 1000], y: [100, 300, 1000].map((S) => 25 * S ** -1.7) } } }] }] };
  const figure = figCrossovers(campaignData(RUNS, null, crossovers), 0);
  const points = figure.traces.find((t) => !t.isFit);
  const line = figure.traces.find((t) => t.isFit);
  assert.deepEqual(points.y, [0.01, 0.0002]);
  assert.ok(Math.abs(line.y[0] - 25 * line.x[0] ** -1.7) < 1e-12);
  assert.match(line.name, /S\^\(−1\.70 ± 0\.10\)/);
});

test("Fig. 5 of a refined campaign adds each target crossing's bracket and located I*, in the line's colour", () => {
  const brackets = [{ line: "isostatic", S: 100, I_low: 0.005, I_high: 0.02, I_star: 0.01, I_err: 0.001, met: true, state: "met" }];
  const plainFigure = figCrossovers(campaignData(RUNS, null, null), 0);
  assert.equal(plainFigure.traces.length, 0);
  const figure = figCrossovers(campaignData(RUNS, null, null), 0, brackets);
  assert.deepEqual(figure.traces.map((t) => t.refinement), ["bracket", "located"]);
  assert.deepEqual(figure.traces[0].y, [0.005, 0.02, null]);
  assert.equal(figure.traces[0].line.color, "#2e9b3e"); // colors.js CROSSOVER_STYLE.isostatic
  assert.match(figure.traces[1].name, /isostatic δZ = 0: I\* located/);
});

test("fitted curves are the server's points, drawn as given; a fit without them draws no line", () => {
  const curve = { x: [0.001, 0.003, 0.01], y: [0.0011, 0.0029, 0.0102] };
  const excess = { x: [0.001, 0.01], y: [0.01, 0.05] };
  const global = { insufficient_data: false, mu_c: 0.25, a: 1, alpha: 0.5, excess_curve: excess };
  const fits = { by_mu_p: [{ mu_p: 0, mu_I: { global }, dEk_I: { global: { insufficient_data: false, prefactor: 1, exponent: 1, curve } } }] };
  const data = campaignData(RUNS, fits, null);
  const dEk = figDEk(data).traces.find((t) => t.isFit);
  assert.deepEqual([dEk.x, dEk.y], [curve.x, curve.y]);
  const mu = figMuI(data).traces.find((t) => t.isFit);
  assert.deepEqual([mu.x, mu.y], [excess.x, excess.y]);
  // Parameters alone (an older server): nothing is evaluated here, so no line.
  const bare = { by_mu_p: [{ mu_p: 0, dEk_I: { global: { insufficient_data: false, prefactor: 1, exponent: 1 } } }] };
  assert.equal(figDEk(campaignData(RUNS, bare, null)).traces.filter((t) => t.isFit).length, 0);
});

test("runs the fits left out are drawn faded, overlap_bound runs are drawn, and unfound lines are listed with their reasons", () => {
  const runs = [...RUNS, run(6, 100, 0.1, 0.9), run(7, 100, 0.05, 0.31, "overlap_bound")];
  const fits = { by_mu_p: [], excluded: [{ run_id: "6", S: 100, I: 0.1, I_target: 0.1, mu_p: 0, status: "converged",
    rule: "walls_disagree", reason: "walls disagree: mu_top - mu_bot = 0.23 +- 0.011" }] };
  const crossovers = { by_mu_p: [{ mu_p: 0, lines: [
    { name: "isostatic", shape: "not found", not_found_reason: "no edge of the grid changes sign", points: [], runs: 5,
      missing: [{ S: 100, reason: "no sign change of dZ over the grid's I" }], fit: { insufficient_data: true, reason: "not fitted" } },
    { name: "dEk_eq_dEp", shape: "function of S", points: [{ S: 100, I: 0.01, I_err: 0.001 }], runs: 5,
      fit: { insufficient_data: true, reason: "1 crossing, need 3" } },
    { name: "dEp_eq_dEg", shape: "function of S", points: [{ S: 100, I: 0.01 }, { S: 1000, I: 0.001 }, { S: 10, I: 0.1 }], runs: 5,
      fit: { insufficient_data: false, prefactor: 1, exponent: -1 } }] }] };
  const data = campaignData(runs, fits, crossovers);
  assert.equal(data.excludedRuns.length, 1);
  const s100 = figMuI(data).traces.find((t) => t.name === "S=100, μp=0");
  // By measured I: 0.001, 0.01, 0.05 (overlap_bound), 0.1 (excluded).
  assert.deepEqual(s100.marker.opacity, [1, 1, 1, 0.25]);
  assert.match(s100.text[3], /left out of the fits: walls_disagree/);
  const lines = linesNotFound(data);
  assert.deepEqual(lines.map((l) => l.label), ["isostatic δZ = 0", "δE_k = δE_p"]);
  assert.equal(lines[0].reason, "no edge of the grid changes sign");
  assert.equal(lines[0].missing.length, 1);
  assert.match(lines[1].reason, /found \(1 point\) but no power law \(1 crossing, need 3\)/);
});

test("Fig. 5 lists a vertical line with its S* and why it has no power law", () => {
  const crossovers = { by_mu_p: [{ mu_p: 0, lines: [{ name: "dEp_eq_dEg", shape: "vertical",
    not_found_reason: "the line crosses no S value (it runs between S values at every I): no power law in S",
    vertical_part: { S: 30, S_err: 3, points: 2, I_min: 0.001, I_max: 0.01 },
    points: [{ S: 30, I: 0.001, I_err: 0, S_err: 3, along: "S" }, { S: 30, I: 0.01, I_err: 0, S_err: 3, along: "S" }],
    fit: { insufficient_data: true, reason: "not fitted" } }] }] };
  const figure = figCrossovers(campaignData(RUNS, null, crossovers), 0);
  const points = figure.traces.find((t) => !t.isFit);
  assert.deepEqual(points.error_x.array, [3, 3]);
  const notes = figure.notes.join(" ");
  assert.match(notes, /Shape: vertical \(the line crosses no S value/);
  assert.match(notes, /Vertical part at S = 30/);
});

test("S colours run from red at the smallest S to pink at the largest", () => {
  const all = [20, 200, 2000, 20000];
  assert.equal(stiffnessColour(20, all), "hsl(0, 85%, 48%)");
  assert.equal(stiffnessColour(20000, all), "hsl(320, 85%, 48%)");
});
