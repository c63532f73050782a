// The Foxglove WebSocket protocol's reference client (@foxglove/ws-protocol's
// FoxgloveClient over the `ws` package) against `tandem serve --foxglove`:
// the end-to-end check of tests/e2e/server/foxglove.rs.
//
//   node client.cjs WS_URL HTTP_URL TOKEN SUBPROTOCOL MODE SECONDS
//
// MODE is `control` or `readonly`. It subscribes to every channel, receives
// for SECONDS, checks each message against its channel's advertised JSON
// Schema (ajv, draft 2020-12) and the 500 Hz record channels for gaps (grid
// index `seq` against `skipped`), reads the parameters, sets one and an
// invalid one (control) or is refused (readonly), calls services, and
// checks the effect over REST. It prints one JSON report on stdout and
// exits 1 with the failures on stderr if any check failed.
"use strict";
const { FoxgloveClient } = require("@foxglove/ws-protocol");
const { WebSocket } = require("ws");
const Ajv2020 = require("ajv/dist/2020").default;

const [wsUrl, httpUrl, token, subprotocol, mode, secondsText] = process.argv.slice(2);
const seconds = Number(secondsText);
const failures = [];
const fail = (what) => failures.push(what);
const report = { subprotocol, mode, counts: {}, gaps: {}, invalid: {}, checks: [] };
const ok = (what) => report.checks.push(what);

const rest = async (method, path, body) => {
  const r = await fetch(`${httpUrl}${path}`, {
    method,
    headers: { authorization: `Bearer ${token}`, "content-type": "application/json" },
    body: body === undefined ? undefined : JSON.stringify(body),
  });
  return { status: r.status, body: await r.json() };
};
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
const within = (ms, what, until) =>
  new Promise((resolve, reject) => {
    const t0 = Date.now();
    const poll = () => {
      const got = until();
      if (got) return resolve(got);
      if (Date.now() - t0 > ms) return reject(new Error(`timed out: ${what}`));
      setTimeout(poll, 5);
    };
    poll();
  });

async function main() {
  const ws = new WebSocket(wsUrl, [subprotocol]);
  const client = new FoxgloveClient({ ws });
  const ajv = new Ajv2020({ strict: false, allErrors: true, validateFormats: false });
  let info, channels, services;
  const byChannel = new Map(); // channel id -> { topic, validate }
  const bySub = new Map(); // subscription id -> channel id
  const lastSeq = new Map();
  const statuses = [];
  const paramValues = [];
  const responses = new Map();
  let receiving = false;
  const decoder = new TextDecoder();

  client.on("error", (e) => fail(`client error: ${e && e.message}`));
  client.on("serverInfo", (m) => (info = m));
  client.on("status", (m) => statuses.push(m));
  client.on("parameterValues", (m) => paramValues.push(m));
  client.on("advertiseServices", (s) => (services = s));
  client.on("serviceCallResponse", (m) => responses.set(m.callId, { ok: true, data: JSON.parse(decoder.decode(m.data)) }));
  client.on("serviceCallFailure", (m) => responses.set(m.callId, { ok: false, message: m.message }));
  client.on("advertise", (list) => {
    channels = list;
    for (const c of list) {
      if (c.encoding !== "json" || c.schemaEncoding !== "jsonschema") fail(`${c.topic}: encoding ${c.encoding}/${c.schemaEncoding}`);
      byChannel.set(c.id, { topic: c.topic, validate: ajv.compile(JSON.parse(c.schema)) });
      bySub.set(client.subscribe(c.id), c.id);
    }
  });
  client.on("message", ({ subscriptionId, data }) => {
    if (!receiving) return;
    const c = byChannel.get(bySub.get(subscriptionId));
    if (!c) return fail(`a message on unknown subscription ${subscriptionId}`);
    report.counts[c.topic] = (report.counts[c.topic] || 0) + 1;
    let msg;
    try {
      msg = JSON.parse(decoder.decode(data));
    } catch (e) {
      return fail(`${c.topic}: not JSON`);
    }
    if (!c.validate(msg)) {
      report.invalid[c.topic] = (report.invalid[c.topic] || 0) + 1;
      if (report.invalid[c.topic] === 1) fail(`${c.topic}: ${ajv.errorsText(c.validate.errors)} in ${JSON.stringify(msg).slice(0, 300)}`);
    }
    if (c.topic === "/control/command") {
      const prev = lastSeq.get(c.topic);
      if (prev !== undefined && msg.seq !== prev + 1 + msg.skipped) {
        report.gaps[c.topic] = (report.gaps[c.topic] || 0) + 1;
      }
      lastSeq.set(c.topic, msg.seq);
    }
  });

  await within(10000, "serverInfo, advertise, advertiseServices", () => info && channels && services);
  report.capabilities = info.capabilities;
  report.topics = channels.map((c) => c.topic);
  report.services = services.map((s) => s.name);
  if (ws.protocol !== subprotocol) fail(`negotiated ${ws.protocol}, offered ${subprotocol}`);
  await sleep(300); // subscriptions in effect
  receiving = true;
  await sleep(seconds * 1000);
  for (const c of channels) if (!report.counts[c.topic] && c.topic !== "/events" && c.topic !== "/log") fail(`${c.topic}: no message`);
  const commands = report.counts["/control/command"] || 0;
  if (commands < seconds * 500 * 0.9) fail(`/control/command: ${commands} messages in ${seconds} s (500 Hz expected)`);
  for (const topic of ["/sensor/chambers", "/barrier", "/pose", "/links"]) {
    if (Math.abs((report.counts[topic] || 0) - commands) > 5) fail(`${topic}: ${report.counts[topic]} messages against ${commands} commands`);
  }
  if (Object.keys(report.gaps).length) fail(`gaps: ${JSON.stringify(report.gaps)}`);
  ok("stream");

  // Parameters: every one, with the values the REST API has.
  const before = (await rest("GET", "/api/params")).body;
  client.subscribeParameterUpdates([]);
  client.getParameters([], "get-all");
  const all = await within(3000, "getParameters answer", () => paramValues.find((m) => m.id === "get-all"));
  for (const [name, value] of Object.entries(before)) {
    const p = all.parameters.find((q) => q.name === name);
    if (!p) fail(`parameter ${name} not listed`);
    else if (JSON.stringify(p.value) !== JSON.stringify(value)) fail(`parameter ${name}: ${p.value} against REST ${value}`);
  }
  report.parameters = all.parameters.length;
  ok("parameters read");

  const k1 = before.k1 + 1;
  client.setParameters([{ name: "k1", value: k1, type: "float64" }], "set-k1");
  const answer = await within(3000, "setParameters answer", () => paramValues.find((m) => m.id === "set-k1"));
  const after = (await rest("GET", "/api/state")).body;
  if (mode === "control") {
    if (after.params.k1 !== k1) fail(`after a set of k1=${k1}: GET /api/state has ${after.params.k1}`);
    if (answer.parameters[0].value !== k1) fail(`the set's answer: ${JSON.stringify(answer)}`);
    await within(3000, "a parameter update for k1", () =>
      paramValues.find((m) => m.id === undefined && m.parameters.some((p) => p.name === "k1" && p.value === k1)));
    ok("set applied");
    const held = (await rest("GET", "/api/params")).body;
    client.setParameters([{ name: "v_max_xy", value: 1000, type: "float64" }], "set-bad");
    const refused = await within(3000, "a refusal", () => statuses.find((s) => s.level === 2 && s.message.includes("v_max_xy")));
    const unchanged = (await rest("GET", "/api/params")).body;
    if (JSON.stringify(unchanged) !== JSON.stringify(held)) fail(`an invalid set changed the parameters: ${JSON.stringify(unchanged)}`);
    report.refusal = refused.message;
    ok("invalid set refused");
  } else {
    if (after.params.k1 !== before.k1) fail(`a read-only port applied a set: k1 ${after.params.k1}`);
    const refused = await within(3000, "a read-only refusal", () => statuses.find((s) => s.level === 2 && s.message.includes("read-only")));
    report.refusal = refused.message;
    ok("read-only set refused");
  }

  // A change made elsewhere (REST) reaches the subscribed panel.
  const k2 = before.k2 + 0.5;
  const patched = await rest("PATCH", "/api/params", { k2 });
  if (patched.status !== 200) fail(`PATCH k2: ${JSON.stringify(patched)}`);
  await within(3000, "a parameter update for a change made over REST", () =>
    paramValues.find((m) => m.id === undefined && m.parameters.some((p) => p.name === "k2" && p.value === k2)));
  ok("sees changes made elsewhere");

  // Services, with the transition table's answers.
  const id = (name) => services.find((s) => s.name === name).id;
  let callId = 100;
  const call = async (name, body) => {
    const c = ++callId;
    client.sendServiceCallRequest({ serviceId: id(name), callId: c, encoding: "json", data: new TextEncoder().encode(JSON.stringify(body)) });
    return within(3000, `${name} answer`, () => responses.get(c));
  };
  if (mode === "control") {
    const start = await call("/tandem/start", {});
    if (!start.ok || start.data.control !== "running") fail(`start: ${JSON.stringify(start)}`);
    // The transition table: a start while running is idempotent, a reset
    // while running is refused with its rule.
    const again = await call("/tandem/start", {});
    if (!again.ok || again.data.control !== "running") fail(`a second start: ${JSON.stringify(again)}`);
    const resetRunning = await call("/tandem/reset", {});
    if (resetRunning.ok || !resetRunning.message.includes("rule")) fail(`a reset while running: ${JSON.stringify(resetRunning)}`);
    report.reset_while_running = resetRunning.message;
  } else {
    const start = await call("/tandem/start", {});
    if (start.ok || !start.message.includes("read-only")) fail(`start on a read-only port: ${JSON.stringify(start)}`);
    report.start_refused = start.message;
  }
  const estop = await call("/tandem/estop", {});
  if (!estop.ok || estop.data.control !== "estopped") fail(`estop: ${JSON.stringify(estop)}`);
  const state = (await rest("GET", "/api/state")).body;
  if (state.control !== "estopped" || !state.estop || !state.estop.latched || state.estop.source !== "foxglove") {
    fail(`after the e-stop service: ${JSON.stringify({ control: state.control, estop: state.estop })}`);
  }
  ok("estop latched");
  if (mode === "control") {
    const reset = await call("/tandem/reset", {});
    if (reset.ok) fail(`a reset naming no e-stop cleared it: ${JSON.stringify(reset)}`);
    report.reset_refused = reset.message;
    const named = await call("/tandem/reset", { estop: state.estop.seq });
    if (!named.ok || named.data.control !== "idle") fail(`a reset naming the e-stop: ${JSON.stringify(named)}`);
    ok("reset by its number");
  } else {
    const reset = await call("/tandem/reset", { estop: state.estop.seq });
    if (reset.ok || !reset.message.includes("read-only")) fail(`a reset on a read-only port: ${JSON.stringify(reset)}`);
    const still = (await rest("GET", "/api/state")).body;
    if (still.control !== "estopped") fail(`a read-only reset cleared the e-stop: ${still.control}`);
  }
  // The e-stop and the mode changes reached /events and /log.
  await within(3000, "the e-stop on /events and /log", () => report.counts["/events"] && report.counts["/log"]);
  report.foxglove_state = state.foxglove;
  receiving = false;
  client.close();
}

main()
  .catch((e) => fail(`${e && e.stack}`))
  .finally(() => {
    report.failures = failures;
    process.stdout.write(JSON.stringify(report) + "\n");
    process.exit(failures.length ? 1 : 0);
  });
