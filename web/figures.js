// The paper's figures (Favier de Coulomb et al. 2017) built from a campaign's runs, fits and
// crossovers. Each builder returns {traces, x, y, notes, emptyReason} for plot.js.
import { stiffnessColour, frictionSymbol, CROSSOVER_STYLE } from "./colors.js";
import { isNumber, withError, plain } from "./format.js";
import { bracketTraces } from "./refine.js";
import { isMeasured, statusKind } from "./schema.js";

// Runs with statistics: those whose status the server's table marks measured (a run stopped at
// the contact law's validity bound keeps what it measured before).
export function hasStatistics(run) {
  return isMeasured(run.status);
}
const FIT_DASHES = ["solid", "dash", "dot", "dashdot", "longdash"];

// The part of the data every figure needs: finished runs grouped by μp and S.
export function campaignData(runs, fits, crossovers) {
  const finished = runs.filter((r) => hasStatistics(r) && isNumber(r.mu));
  const allS = [...new Set(runs.map((r) => r.S))].sort((a, b) => a - b);
  const allMuP = [...new Set(runs.map((r) => r.mu_p))].sort((a, b) => a - b);
  const fitsByMuP = new Map((fits?.by_mu_p ?? []).map((f) => [f.mu_p, f]));
  const crossoversByMuP = new Map((crossovers?.by_mu_p ?? []).map((c) => [c.mu_p, c]));
  // The finished runs the fits and crossovers left out (not simple shear, or no statistics).
  const excludedRuns = fits?.excluded ?? crossovers?.excluded ?? [];
  const excluded = new Map(excludedRuns.map((e) => [e.run_id, e]));
  return { runs, finished, allS, allMuP, fitsByMuP, crossoversByMuP, excluded, excludedRuns };
}

// The lines of Fig. 5 that were not found or not fitted, with the server's reasons, per μp:
// [{muP, label, shape, reason, missing: [{S, reason}]}].
export function linesNotFound(data) {
  const out = [];
  for (const muP of data.allMuP) {
    for (const line of data.crossoversByMuP.get(muP)?.lines ?? []) {
      const found = (line.points ?? []).length > 0;
      const fitted = usable(line.fit);
      if (found && fitted) continue;
      const label = CROSSOVER_STYLE[line.name]?.label ?? line.name;
      const reason = !found ? line.not_found_reason || "no sign change on the grid"
        : line.not_found_reason || `found (${line.points.length} point${line.points.length === 1 ? "" : "s"}) but no power law${why(line.fit)}`;
      out.push({ muP, label, shape: line.shape, reason, runs: line.runs, missing: line.missing ?? [] });
    }
  }
  return out;
}

function measuredI(run) {
  return isNumber(run.I) && run.I > 0 ? run.I : run.I_target;
}

function runsAt(data, muP, S) {
  return data.finished.filter((r) => r.mu_p === muP && r.S === S).sort((a, b) => measuredI(a) - measuredI(b));
}

function usable(fit) {
  return fit && !fit.insufficient_data;
}

function why(fit) {
  return fit?.reason ? ` (${fit.reason})` : "";
}

function muPLabel(muP) {
  return `μp=${plain(muP)}`;
}

// A data trace: one marker per run, error bars, open markers for runs that ended short of the
// tolerance (unconverged), click = run page.
function runTrace(data, muP, S, rows, y, yErr, extra = {}) {
  const symbol = frictionSymbol(muP, data.allMuP);
  const colour = stiffnessColour(S, data.allS);
  return {
    type: "scatter",
    mode: "markers",
    name: `S=${plain(S)}, ${muPLabel(muP)}`,
    showlegend: false, // the shared S colour / μp symbol legend above the figures names them
    x: rows.map(extra.x ?? measuredI),
    y: rows.map(y),
    error_y: { type: "data", array: rows.map((r) => (yErr ? (yErr(r) ?? 0) : 0)), visible: Boolean(yErr), thickness: 1, width: 2 },
    marker: {
      color: colour,
      size: 8,
      symbol: rows.map((r) => (statusKind(r.status) === "short_of_tolerance" ? `${symbol}-open` : symbol)),
      // Faded: left out of the fits (listed under "Left out of the fits" with the reason).
      opacity: rows.map((r) => (data.excluded?.has(r.run_id) ? 0.25 : 1)),
      line: { color: colour, width: 1.5 },
    },
    customdata: rows.map((r) => r.run_id),
    text: rows.map((r) => `run ${r.run_id} · ${r.status}<br>S=${plain(r.S)} I=${plain(measuredI(r))} ${muPLabel(r.mu_p)}` +
      (data.excluded?.has(r.run_id) ? `<br>left out of the fits: ${data.excluded.get(r.run_id).rule}` : "")),
    hovertemplate: "%{text}<br>y=%{y:.4g}<extra></extra>",
  };
}

// A fitted model as the server sampled it over the fitted range (a fit's `curve` or
// `excess_curve`, {x, y}; API_SHAPES.md): drawn as given, no model is evaluated here.
function hasCurve(curve) {
  return Array.isArray(curve?.x) && curve.x.length > 0 && curve.x.length === curve.y?.length;
}

function fitTrace(name, curve, colour, dash) {
  return {
    type: "scatter",
    mode: "lines",
    name,
    isFit: true,
    x: curve.x,
    y: curve.y,
    line: { color: colour, width: 1.5, dash },
    hoverinfo: "name",
  };
}

function rangeOf(values) {
  const v = values.filter((x) => isNumber(x) && x > 0);
  return v.length ? [Math.min(...v), Math.max(...v)] : null;
}

// The μ(I) law that reduces the data of one μp: the collapse (one μc per S, shared a and α, as
// in the paper's Fig. 1a) when the server has it, otherwise the global fit (one μc for all S).
function muReduction(data, muP) {
  const muI = data.fitsByMuP.get(muP)?.mu_I;
  const collapse = muI?.collapse;
  const collapseMuC = (collapse?.mu_c_by_S ?? collapse?.per_S ?? []).filter((f) => isNumber(f.mu_c));
  if (usable(collapse) && isNumber(collapse.alpha) && collapseMuC.length) {
    const muC = new Map(collapseMuC.map((f) => [f.S, f.mu_c]));
    return { law: collapse, muCAt: (S) => muC.get(S), kind: "μc(S) from the collapse fit" };
  }
  const global = muI?.global;
  if (usable(global) && isNumber(global.mu_c)) return { law: global, muCAt: () => global.mu_c, kind: "global μc" };
  return { law: collapse ?? global, muCAt: null };
}

// Fig. 1a: μ − μc against I with the fitted a·I^α per μp.
export function figMuI(data) {
  const traces = [];
  const notes = [];
  const reductions = new Map(data.allMuP.map((m) => [m, muReduction(data, m)]));
  const raw = [...reductions.values()].every((r) => !r.muCAt);
  data.allMuP.forEach((muP, k) => {
    const { law, muCAt, kind } = reductions.get(muP);
    if (!raw && !muCAt) {
      notes.push(`${muPLabel(muP)}: μc not fitted yet${why(law)}.`);
      return;
    }
    for (const S of data.allS) {
      const muC = raw ? 0 : muCAt(S);
      const rows = runsAt(data, muP, S);
      if (rows.length && isNumber(muC)) traces.push(runTrace(data, muP, S, rows, (r) => r.mu - muC, (r) => r.mu_err));
    }
    if (!raw && hasCurve(law.excess_curve)) {
      traces.push(fitTrace(`${muPLabel(muP)}: a·I^α, α=${withError(law.alpha, law.alpha_err)} (${kind})`,
        law.excess_curve, "#222", FIT_DASHES[k % FIT_DASHES.length]));
    }
  });
  if (raw) notes.unshift("μc not fitted yet: showing μ itself.");
  return { traces, x: { title: "I", log: true }, y: { title: raw ? "μ" : "μ − μc", log: !raw }, notes, emptyReason: "no finished run yet" };
}

// Fig. 1b: μc(S) per μp from the per-S fits, with the global μc as a dotted line.
export function figMuC(data) {
  const traces = [];
  const notes = [];
  data.allMuP.forEach((muP, k) => {
    const muI = data.fitsByMuP.get(muP)?.mu_I;
    const perS = (muI?.per_S ?? []).filter((f) => usable(f) && isNumber(f.mu_c));
    if (perS.length) {
      traces.push(seriesTrace(`${muPLabel(muP)}`, perS.map((f) => f.S), perS.map((f) => f.mu_c), perS.map((f) => f.mu_c_err),
        frictionSymbol(muP, data.allMuP), perS.map((f) => stiffnessColour(f.S, data.allS))));
    }
    const global = muI?.global;
    const range = rangeOf(data.allS);
    if (usable(global) && isNumber(global.mu_c) && range && perS.length) {
      traces.push(fitTrace(`${muPLabel(muP)} global μc=${withError(global.mu_c, global.mu_c_err)}`,
        { x: [range[0], range[1]], y: [global.mu_c, global.mu_c] }, "#555", FIT_DASHES[(k + 2) % FIT_DASHES.length]));
    }
    const missing = (muI?.per_S ?? []).filter((f) => !usable(f));
    if (missing.length) notes.push(`${muPLabel(muP)}: no μc for S=${missing.map((f) => plain(f.S)).join(", ")}${why(missing[0])}.`);
  });
  return { traces, x: { title: "S", log: true }, y: { title: "μc" }, notes, emptyReason: "no per-S μ(I) fit yet" };
}

// A trace of fitted quantities (not runs): markers coloured per point, with error bars.
function seriesTrace(name, x, y, err, symbol, colours) {
  return {
    type: "scatter",
    mode: "markers",
    name,
    showlegend: false,
    x,
    y,
    // error_y.color is explicit: Plotly defaults it to marker.color, here one colour per point, which it rejects.
    error_y: { type: "data", array: err.map((e) => (isNumber(e) ? e : 0)), visible: true, thickness: 1, width: 3, color: "#555" },
    marker: { color: colours, size: 9, symbol, line: { color: "#333", width: 0.5 } },
    hovertemplate: "x=%{x:.4g}<br>y=%{y:.4g}<extra>" + name + "</extra>",
  };
}

// Fig. 1c: the exponent α of μ(I) = μc + a·I^α against μp.
export function figAlpha(data) {
  const points = data.allMuP
    .map((muP) => ({ muP, g: muReduction(data, muP).law }))
    .filter(({ g }) => usable(g) && isNumber(g.alpha));
  const notes = data.allMuP
    .filter((m) => !points.some((p) => p.muP === m))
    .map((m) => `${muPLabel(m)}: α not fitted${why(data.fitsByMuP.get(m)?.mu_I?.global)}.`);
  const traces = points.length
    ? [seriesTrace("α", points.map((p) => p.muP), points.map((p) => p.g.alpha), points.map((p) => p.g.alpha_err), "circle", "#333")]
    : [];
  return { traces, x: { title: "μp" }, y: { title: "α" }, notes, showlegend: false, emptyReason: "no global μ(I) fit yet" };
}

// Fig. 2a: φc − φ against I, φc per S, with the fitted b·I^β per S.
export function figPhiI(data) {
  const traces = [];
  const notes = [];
  for (const muP of data.allMuP) {
    const perS = new Map((data.fitsByMuP.get(muP)?.phi_I?.per_S ?? []).map((f) => [f.S, f]));
    const unfitted = [];
    for (const S of data.allS) {
      const rows = runsAt(data, muP, S).filter((r) => isNumber(r.phi));
      const fit = perS.get(S);
      if (!rows.length) continue;
      if (!usable(fit) || !isNumber(fit.phi_c)) {
        unfitted.push(plain(S));
        continue;
      }
      traces.push(runTrace(data, muP, S, rows, (r) => fit.phi_c - r.phi, (r) => r.phi_err));
      if (hasCurve(fit.excess_curve)) {
        traces.push({ ...fitTrace(`fit S=${plain(S)}, β=${withError(fit.beta, fit.beta_err)}`, fit.excess_curve,
          stiffnessColour(S, data.allS), "solid"), showlegend: false });
      }
    }
    if (unfitted.length) notes.push(`${muPLabel(muP)}: φc not fitted for S=${unfitted.join(", ")}.`);
  }
  return { traces, x: { title: "I", log: true }, y: { title: "φc − φ", log: true }, notes, emptyReason: "no φ(I) fit yet" };
}

// Fig. 2b: φc(S) per μp.
export function figPhiC(data) {
  const traces = [];
  for (const muP of data.allMuP) {
    const perS = (data.fitsByMuP.get(muP)?.phi_I?.per_S ?? []).filter((f) => usable(f) && isNumber(f.phi_c));
    if (perS.length) {
      traces.push(seriesTrace(muPLabel(muP), perS.map((f) => f.S), perS.map((f) => f.phi_c), perS.map((f) => f.phi_c_err),
        frictionSymbol(muP, data.allMuP), perS.map((f) => stiffnessColour(f.S, data.allS))));
    }
  }
  return { traces, x: { title: "S", log: true }, y: { title: "φc" }, emptyReason: "no φ(I) fit yet" };
}

// Fig. 3: p.d.f. of |Γ̇ − γ̇|/γ̇ per run (log bins), with the appendix fit when the server gives it
// (its `curve`, sampled by the server: f(x) = A·exp(−B·x²)/(1 + C·x^(a/b))^b, x = ln(|Γ̇ − γ̇|/γ̇)).
// A large campaign draws at most MAX_PDF_CURVES of them, spread evenly over (μp, S, I).
export const MAX_PDF_CURVES = 60;
export function figGammaPdf(data) {
  const traces = [];
  const all = data.finished.filter((r) => r.gamma_pdf?.density?.length && r.gamma_pdf?.edges?.length > 1);
  let rows = all;
  if (all.length > MAX_PDF_CURVES) {
    const ordered = [...all].sort((a, b) => a.mu_p - b.mu_p || a.S - b.S || measuredI(a) - measuredI(b));
    const step = ordered.length / MAX_PDF_CURVES;
    rows = Array.from({ length: MAX_PDF_CURVES }, (_, k) => ordered[Math.floor(k * step)]);
  }
  for (const r of rows) {
    const { edges, density } = r.gamma_pdf;
    const fit = r.gamma_pdf.fit ?? gammaPdfFitOf(data, r);
    const x = [];
    const y = [];
    for (let i = 0; i < density.length && i + 1 < edges.length; ++i) {
      if (!(density[i] > 0)) continue;
      const lo = edges[i];
      const hi = edges[i + 1];
      x.push(lo > 0 ? Math.sqrt(lo * hi) : (lo + hi) / 2);
      y.push(density[i]);
    }
    if (!x.length) continue;
    const colour = stiffnessColour(r.S, data.allS);
    traces.push({
      type: "scatter",
      mode: "markers+lines",
      name: `S=${plain(r.S)}, I=${plain(measuredI(r))}, ${muPLabel(r.mu_p)}`,
      showlegend: false,
      x,
      y,
      line: { color: colour, width: 1 },
      marker: { color: colour, size: 5, symbol: frictionSymbol(r.mu_p, data.allMuP) },
      customdata: x.map(() => r.run_id),
      hovertemplate: `run ${r.run_id}: S=${plain(r.S)} I=${plain(measuredI(r))}<br>x=%{x:.3g} p=%{y:.3g}<extra></extra>`,
    });
    if (usable(fit) && hasCurve(fit.curve)) {
      traces.push({ ...fitTrace("fit", fit.curve, colour, "dot"), showlegend: false });
    }
  }
  return {
    traces,
    x: { title: "|Γ̇ − γ̇| / γ̇", log: true },
    y: { title: "p.d.f.", log: true },
    emptyReason: "no finished run with a Γ̇ histogram (measure.gamma_pdf)",
    notes: rows.length < all.length ? [`${rows.length} of ${all.length} runs drawn, spread evenly over μp, S and I`] : undefined,
  };
}

// The appendix fit of a run's histogram from /fits (by_mu_p[].gamma_pdf, matched by S and I).
function gammaPdfFitOf(data, run) {
  const close = (u, v) => Math.abs(u - v) <= 1e-9 * Math.max(Math.abs(u), Math.abs(v));
  const list = data.fitsByMuP.get(run.mu_p)?.gamma_pdf ?? [];
  return list.find((f) => (f.run_id !== undefined && f.run_id === run.run_id) ||
    (close(f.S, run.S) && (close(f.I, measuredI(run)) || close(f.I, run.I_target))));
}

// Fig. 3 inset: fluctuating kinetic energy δE_k against I; the paper predicts δE_k ∝ I.
export function figDEk(data) {
  const traces = [];
  data.allMuP.forEach((muP, k) => {
    for (const S of data.allS) {
      const rows = runsAt(data, muP, S).filter((r) => isNumber(r.dEk) && r.dEk > 0);
      if (rows.length) traces.push(runTrace(data, muP, S, rows, (r) => r.dEk, (r) => r.dEk_err));
    }
    const fit = data.fitsByMuP.get(muP)?.dEk_I?.global;
    if (usable(fit) && hasCurve(fit.curve)) {
      traces.push(fitTrace(`${muPLabel(muP)}: δE_k ∝ I^(${withError(fit.exponent, fit.exponent_err)})`, fit.curve,
        "#222", FIT_DASHES[k % FIT_DASHES.length]));
    }
  });
  return { traces, x: { title: "I", log: true }, y: { title: "δE_k", log: true }, emptyReason: "no finished run yet" };
}

// The counting the δZ fits and the isostatic line use: /fits names it (dZ_I.count, one for every
// μp); the other counts are per run and in dZ_I.by_count.
function countingOf(data) {
  const dZI = data.allMuP.map((muP) => data.fitsByMuP.get(muP)?.dZ_I).find((f) => f?.count);
  const key = dZI?.count ?? "dZ";
  const meaning = dZI?.count_meaning ? `: ${dZI.count_meaning}` : "";
  return { key, note: `δZ is the count ${key}${meaning} (4 − Z or 3 + ζ − Z); the fits and the isostatic line use it.` };
}

// Fig. 4a: distance to isostaticity δZ against I, with δZ0 + c·I^γ per S; δZ = 0 marked.
export function figDZ(data) {
  const traces = [];
  const counting = countingOf(data);
  const key = counting.key;
  for (const muP of data.allMuP) {
    const perS = new Map((data.fitsByMuP.get(muP)?.dZ_I?.per_S ?? []).map((f) => [f.S, f]));
    for (const S of data.allS) {
      const rows = runsAt(data, muP, S).filter((r) => isNumber(r[key]));
      if (!rows.length) continue;
      traces.push(runTrace(data, muP, S, rows, (r) => r[key], (r) => r[`${key}_err`]));
      const fit = perS.get(S);
      if (usable(fit) && hasCurve(fit.curve)) {
        traces.push({ ...fitTrace(`fit S=${plain(S)}: γ=${withError(fit.gamma, fit.gamma_err)}`, fit.curve,
          stiffnessColour(S, data.allS), "solid"), showlegend: false });
      }
    }
  }
  const shapes = [{ type: "line", xref: "paper", x0: 0, x1: 1, y0: 0, y1: 0, line: { color: "#000", width: 1, dash: "dot" } }];
  const notes = [counting.note];
  return { traces, shapes, notes, x: { title: "I", log: true }, y: { title: `δZ (${key})` }, emptyReason: "no finished run yet" };
}

// Fig. 4b: −δZ0 against S per μp, with the power-law fit (the paper finds S^(−1/2)).
export function figDZ0(data) {
  const traces = [];
  const notes = [];
  data.allMuP.forEach((muP, k) => {
    const dZI = data.fitsByMuP.get(muP)?.dZ_I;
    const perS = (dZI?.per_S ?? []).filter((f) => usable(f) && isNumber(f.dZ0) && f.dZ0 < 0);
    if (!perS.length) return;
    traces.push(seriesTrace(muPLabel(muP), perS.map((f) => f.S), perS.map((f) => -f.dZ0), perS.map((f) => f.dZ0_err),
      frictionSymbol(muP, data.allMuP), perS.map((f) => stiffnessColour(f.S, data.allS))));
    const law = dZI?.dZ0_vs_S;
    if (usable(law) && hasCurve(law.curve)) {
      traces.push(fitTrace(`${muPLabel(muP)}: −δZ0 ∝ S^(${withError(law.exponent, law.exponent_err)})`, law.curve,
        "#222", FIT_DASHES[k % FIT_DASHES.length]));
    } else if (law) {
      notes.push(`${muPLabel(muP)}: δZ0(S) law not fitted${why(law)}.`);
    }
  });
  notes.unshift(countingOf(data).note);
  return { traces, x: { title: "S", log: true }, y: { title: "−δZ0", log: true }, notes, emptyReason: "no δZ(I) fit with δZ0 < 0 yet" };
}

// Fig. 5: crossover lines in the (S, I) plane for one μp, each with its fit I = prefactor·S^exponent;
// with `brackets` (refine.js crossingBrackets: a refined campaign's), each target crossing's
// bracket now and its located I*.
export function figCrossovers(data, muP, brackets = []) {
  const traces = [];
  const notes = [];
  for (const line of data.crossoversByMuP.get(muP)?.lines ?? []) {
    const style = CROSSOVER_STYLE[line.name] ?? { label: line.name, colour: "#444", symbol: "x" };
    const points = (line.points ?? []).filter((p) => isNumber(p.S) && isNumber(p.I) && p.I > 0);
    const fit = line.fit;
    const fitted = usable(fit) && hasCurve(fit.curve);
    const name = fitted ? `${style.label}: I ∝ S^(${withError(fit.exponent, fit.exponent_err)})` : style.label;
    if (points.length) {
      traces.push({
        type: "scatter",
        mode: "markers",
        name,
        legendgroup: line.name,
        x: points.map((p) => p.S),
        y: points.map((p) => p.I),
        error_y: { type: "data", array: points.map((p) => (isNumber(p.I_err) ? p.I_err : 0)), visible: true, thickness: 1, width: 3 },
        error_x: { type: "data", array: points.map((p) => (isNumber(p.S_err) ? p.S_err : 0)), visible: true, thickness: 1, width: 3 },
        marker: { color: style.colour, symbol: style.symbol, size: 10, line: { color: "#222", width: 0.5 } },
        hovertemplate: `${style.label}<br>S=%{x:.4g} I=%{y:.3g}<extra></extra>`,
      });
    }
    if (fitted) {
      traces.push({ ...fitTrace(name, fit.curve, style.colour, "solid"),
        legendgroup: line.name, showlegend: !points.length });
    }
    const missing = line.missing ?? [];
    const unfitted = fitted ? "" : ` ${points.length} point${points.length === 1 ? "" : "s"}, no fit${why(fit)}.`;
    const misses = missing.length ? ` No crossing at ${missing.map((m) => `S=${plain(m.S)}${m.reason ? ` (${m.reason})` : ""}`).join("; ")}.` : "";
    const shape = line.shape && line.shape !== "function of S" ? ` Shape: ${line.shape}${line.not_found_reason ? ` (${line.not_found_reason})` : ""}.` : "";
    const vertical = line.vertical_part && isNumber(line.vertical_part.S)
      ? ` Vertical part at S = ${withError(line.vertical_part.S, line.vertical_part.S_err)} for I in [${plain(line.vertical_part.I_min)}, ${plain(line.vertical_part.I_max)}].`
      : "";
    if (unfitted || misses || shape || vertical) notes.push(`${style.label}:${shape}${vertical}${unfitted}${misses}`);
  }
  traces.push(...bracketTraces(brackets, (name) => CROSSOVER_STYLE[name] ?? { label: name, colour: "#444", symbol: "x" }));
  return {
    traces, notes, emptyReason: "no crossover located yet",
    x: { title: "S", log: true }, y: { title: "I", log: true },
    legend: { orientation: "v", x: 1.02, xanchor: "left", y: 1, yanchor: "top" },
  };
}
