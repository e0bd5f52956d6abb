// Unit tests of the refinement panel (no browser): node --test web/tests/refine.test.mjs
import test from "node:test";
import assert from "node:assert/strict";
import { addedRunReasons, refinePanel, targetLabel } from "../refine.js";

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
