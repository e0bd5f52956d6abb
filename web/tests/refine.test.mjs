// Unit tests of the refinement panel (no browser): node --test web/tests/refine.test.mjs
import test from "node:test";
import assert from "node:assert/strict";
import { addedRunReasons, addedRunsCaption, bracketTraces, crossingBrackets, refinedRunMark, refinePanel, targetLabel } from "../refine.js";

// The shape of GET /api/campaigns/{id} "refine" (web/API_SHAPES.md).
const REFINE = {
  budget_core_hours: 1, spent_core_hours: 0.0006, committed_core_hours: 0.0009, left_core_hours: 0.9991,
  targets: [
    { fit: "mu_c", error: 1e-6, met: false, precision_now: null, error_now: null,
      columns: [{ mu_p: 0.4, S: 1000, met: false, precision_now: null, error_now: null, I_star: null, state: "stalled",
                  reason: "error inf with a run at the lower I bound already" }] },
    { line: "isostatic", precision: 0.1, met: true, precision_now: 0.06,
      columns: [{ mu_p: 0.4, S: 1000, met: true, precision_now: 0.06, I_star: 0.0031, state: "met", reason: "I* 0.0031 +- 6 %" }] },
  ],
  added_runs: [{ run_id: "f62374bbcfec0757", why: "target mu_c; mu_p 0.4 S 1000; I 0.0158; <b>" }],
};

test("no refine section, no panel", () => {
  assert.equal(refinePanel(undefined), "");
});

test("the panel shows the budget, every target's state and the added runs with why", () => {
  const html = refinePanel(REFINE);
  assert.match(html, /0\.00060 spent, 0\.00090 committed of the budget 1\.0/);
  assert.match(html, /line isostatic to 10 % in I\*: <span class="badge">met<\/span>/);
  assert.match(html, /fit mu_c to ±1\.00e−6: <span class="badge">not met<\/span>/);
  assert.match(html, /class="refine-column state-stalled" data-met="false"/);
  assert.match(html, /6\.0 %/);
  assert.match(html, /href="#\/run\/f62374bbcfec0757"/);
  // The server's words are text, not markup.
  assert.match(html, /I 0\.0158; &lt;b&gt;/);
  assert.match(html, /1 run added by the planner/);
});

test("a campaign before its first decision says so", () => {
  assert.match(refinePanel({ ...REFINE, added_runs: [] }), /No run added yet/);
});

test("labels and the added runs' reasons by id", () => {
  assert.equal(targetLabel({ line: "gamma_tails", precision: 0.05 }), "line gamma_tails to 5.0 % in I*");
  assert.equal(addedRunReasons(REFINE).get("f62374bbcfec0757"), "target mu_c; mu_p 0.4 S 1000; I 0.0158; <b>");
  assert.equal(addedRunReasons(undefined).size, 0);
});

// A refined campaign with two crossing columns at μp 0.4 (one bracketed, one not yet) and one at
// μp 0, and its added runs as the server reads them back from their provenance.
const REFINED = {
  ...REFINE,
  targets: [
    REFINE.targets[0],
    { line: "isostatic", precision: 0.1, met: false, precision_now: 0.3,
      columns: [
        { mu_p: 0.4, S: 1000, met: false, precision_now: 0.3, I_star: 0.0031, I_low: 0.001, I_high: 0.01, I_err: 0.00093, state: "add" },
        { mu_p: 0.4, S: 100, met: true, precision_now: 0.05, I_star: 0.02, I_low: 0.0178, I_high: 0.0316, I_err: 0.001, state: "met" },
        { mu_p: 0.4, S: 20, met: false, precision_now: null, I_star: null, I_low: null, I_high: null, I_err: null, state: "add" },
        { mu_p: 0, S: 1000, met: true, precision_now: 0.05, I_star: 0.004, I_low: 0.003, I_high: 0.005, I_err: 0.0002, state: "met" },
      ] },
  ],
  added_runs: [
    { run_id: "a1", target: "isostatic", mu_p: 0.4, S: 1000, I: 0.00316, I_low: 0.001, I_high: 0.01, predicted_core_hours: 0.0123, reason: "bisect the bracket", why: "…" },
    { run_id: "a2", target: "mu_c", mu_p: 0.4, S: 100, I: 0.02, I_low: 0.05, I_high: 0.05, predicted_core_hours: 0.004, reason: "a lower I", why: "…" },
    { run_id: "a3", target: "isostatic", mu_p: 0, S: 1000, I: 0.004, I_low: 0.001, I_high: 0.01, predicted_core_hours: 0.01, reason: "", why: "…" },
    { run_id: "old", why: "a note of another form" },
  ],
};
const STYLE = () => ({ label: "isostatic δZ = 0", colour: "#2e9b3e", symbol: "triangle-up" });

test("the brackets of one μp: bracketed columns only, with I* and its error", () => {
  const brackets = crossingBrackets(REFINED, 0.4);
  assert.deepEqual(brackets.map((b) => b.S), [1000, 100]);
  assert.deepEqual(brackets[0], { line: "isostatic", S: 1000, I_low: 0.001, I_high: 0.01, I_star: 0.0031, I_err: 0.00093, met: false, state: "add" });
  assert.equal(crossingBrackets(REFINED, 0).length, 1);
  assert.deepEqual(crossingBrackets(null, 0.4), []);
  assert.deepEqual(crossingBrackets(REFINE, 0.4), []); // an older server: no I_low / I_high
});

test("bracket geometry: one vertical segment per S from I_low to I_high, and I* ± error", () => {
  const traces = bracketTraces(crossingBrackets(REFINED, 0.4), STYLE);
  assert.deepEqual(traces.map((t) => t.refinement), ["bracket", "located"]);
  const [segments, located] = traces;
  // Sorted by S, each segment [S, S] × [I_low, I_high], split from the next by a gap.
  assert.deepEqual(segments.x, [100, 100, null, 1000, 1000, null]);
  assert.deepEqual(segments.y, [0.0178, 0.0316, null, 0.001, 0.01, null]);
  assert.equal(segments.mode, "lines");
  assert.equal(segments.line.color, "#2e9b3e");
  assert.match(segments.text[3], /S=1000: bracket \[0\.001, 0\.01\], I\* 0\.00310 ± 0\.00093 \(add\)/);
  assert.deepEqual(located.x, [100, 1000]);
  assert.deepEqual(located.y, [0.02, 0.0031]);
  assert.deepEqual(located.error_y.array, [0.001, 0.00093]);
  assert.equal(located.marker.symbol, "triangle-up-open");
  assert.deepEqual(bracketTraces([], STYLE), []);
  // A bracket without a located I* (not in the answer) draws the segment only.
  assert.deepEqual(bracketTraces([{ line: "isostatic", S: 1, I_low: 1, I_high: 2, I_star: null, I_err: null }], STYLE).map((t) => t.refinement), ["bracket"]);
});

test("Fig. 5's caption names the runs added at its μp, per target", () => {
  assert.equal(addedRunsCaption(REFINED, 0.4),
    "Added by refinement (2 runs; marked in the grid): isostatic: S=1000 I=0.00316; mu_c: S=100 I=0.02.");
  assert.equal(addedRunsCaption(REFINED, 0), "Added by refinement (1 run; marked in the grid): isostatic: S=1000 I=0.004.");
  assert.equal(addedRunsCaption(REFINED, 0.8), "");
  assert.equal(addedRunsCaption(undefined, 0.4), "");
});

test("an added run's grid mark says its target, its bracket and its predicted cost", () => {
  assert.equal(refinedRunMark(undefined), null);
  const narrowing = refinedRunMark(REFINED.added_runs[0]);
  assert.equal(narrowing.target, "isostatic");
  assert.equal(narrowing.title, "added by refinement for isostatic at S=1000: narrows the bracket [0.001, 0.01]; predicted 0.012 core-hours; bisect the bracket");
  assert.match(refinedRunMark(REFINED.added_runs[1]).title, /for mu_c at S=100: from I 0\.05; predicted 0\.0040 core-hours/);
  assert.deepEqual(refinedRunMark({ why: "a note of another form" }), { target: "", title: "added by refinement: a note of another form" });
});

test("a decision that took a run on to more strain is counted and marked as such, not as a run added", () => {
  const longer = { run_id: "76daac875a7c949a", why: "…", target: "isostatic", mu_p: 0.4, S: 1000, I: 5.33e-5,
    I_low: 5.55e-5, I_high: 5.55e-5, predicted_core_hours: 3.1, max_strain: 59,
    reason: "more strain (max_strain 59): g is at zero within its noise …" };
  const panel = refinePanel({ ...REFINE, added_runs: [...REFINE.added_runs, longer] });
  assert.match(panel, /1 run added by the planner, 1 taken on to more strain/);
  const mark = refinedRunMark(longer);
  assert.equal(mark.target, "isostatic");
  assert.match(mark.title, /^taken on to max_strain 59 by refinement for isostatic at S=1000; predicted 3\.10 core-hours; more strain/);
});
