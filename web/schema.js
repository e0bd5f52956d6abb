// The server's tables (GET /api/schema, web/API_SHAPES.md): the run and campaign statuses, the
// statistics with their units and meanings, the parameters with their sweep defaults and the
// sweep file's example. Fetched once per page load (app.js waits for it before the first view);
// the dashboard reads status names, kinds, units, meanings and defaults from here instead of
// spelling them, so a new status or statistic needs no change in web/.
import { api } from "./api.js";

let schema = null;
let loading = null;
let statusByName = new Map();
let statisticByKey = new Map();

// Sets the tables: loadSchema() does it with the server's answer; the node tests give the JSON
// of `granular schema --json`.
export function useSchema(tables) {
  schema = tables;
  statusByName = new Map((tables.run_statuses ?? []).map((row) => [row.name, row]));
  statisticByKey = new Map((tables.statistics ?? []).map((row) => [row.key, row]));
  return tables;
}

// The tables, fetched on the first call and kept (they are compiled into the server: they do
// not change while it runs). A failed fetch is tried again on the next call.
export function loadSchema() {
  if (schema) return Promise.resolve(schema);
  loading ??= api.get("/api/schema").then(useSchema, (error) => {
    loading = null;
    throw error;
  });
  return loading;
}

function tables() {
  if (!schema) throw new Error("the server's schema (GET /api/schema) is not loaded yet");
  return schema;
}

// Run statuses, in the server's table order.
export function runStatuses() {
  return tables().run_statuses;
}

// The row of a run status name ({name, meaning, terminal, finished, measured, failure,
// counted_as, kind}), undefined for a name the server does not have.
export function runStatus(name) {
  tables();
  return statusByName.get(name);
}

// The kind of a run status (waiting, working, within_tolerance, short_of_tolerance, at_bound,
// failure, withdrawn): what the dashboard styles by.
export function statusKind(name) {
  return runStatus(name)?.kind;
}

// Whether a run of this status has measured statistics that may enter the figures and fits.
export function isMeasured(name) {
  return runStatus(name)?.measured === true;
}

// The keys of a campaign's `progress` counts (each a status name: the statuses counted as it),
// in the order of the progress bar: the ended ones first (measured, then failures, then the
// rest), then the open ones from the nearest to done: the one a worker holds before the one waiting for one.
export function progressKeys() {
  const keys = [...new Set(runStatuses().map((row) => row.counted_as))].map((name) => runStatus(name));
  const rank = (row) => (!row.terminal ? 3 : row.measured ? 0 : row.failure ? 1 : 2);
  const ended = keys.filter((row) => row.terminal).sort((a, b) => rank(a) - rank(b));
  const open = keys.filter((row) => !row.terminal).reverse();
  return [...ended, ...open].map((row) => row.name);
}

// The row of a campaign status name ({name, meaning, open, follows_runs, actions}), undefined
// for a name the server does not have.
export function campaignStatus(name) {
  return (tables().campaign_statuses ?? []).find((row) => row.name === name);
}

// Statistics ({key, unit, meaning, reducer, series, with_error}) in the server's table order, and one by key.
export function statistics() {
  return tables().statistics;
}

export function statistic(key) {
  tables();
  return statisticByKey.get(key);
}

// The key of a statistic's error in a run's JSON, or null: an estimate's block-averaged error is
// key + "_err"; a scalar with an error has that key as a row of its own.
export function errorKeyOf(key) {
  const row = statistic(key);
  if (!row) return null;
  const errorKey = `${key}_err`;
  return row.with_error || statisticByKey.has(errorKey) ? errorKey : null;
}

// Run parameters ({name, section, unit, help, default, ...}) in the server's table order.
export function parameters() {
  return tables().parameters;
}

// A sweep file with every section at the server's defaults (its example grid of S, I, μp),
// keys in the order of the sweep file's table and, inside a section, of the parameter table
// (the served JSON object's keys are sorted).
export function exampleSweep() {
  const { keys, example } = tables().sweep_file;
  const rank = new Map(parameters().map((p, k) => [p.name, k]));
  const byTable = (value) => Object.fromEntries(Object.entries(value).sort(([a], [b]) => (rank.get(a) ?? rank.size) - (rank.get(b) ?? rank.size)));
  const sweep = {};
  for (const { key, parameters: section } of keys)
    if (example[key] !== undefined) sweep[key] = section ? byTable(example[key]) : example[key];
  return structuredClone(sweep);
}
