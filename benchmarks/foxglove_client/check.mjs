// SPDX-FileCopyrightText: 2026 RIP stack maintainers
// SPDX-License-Identifier: Apache-2.0
// A Foxglove-protocol client on the live view: FoxgloveClient of @foxglove/ws-protocol over
// the subprotocol the view's server speaks. Run by ../foxglove_client.py, which says why.
//
//   node check.mjs PORT SECONDS [SUBPROTOCOL]
//
// Subscribes to every channel and to the parameter updates of PARAMS; every JSON message is
// parsed and checked against its channel's JSON Schema (type, properties, items: the
// keywords the view uses), every other message is counted. One JSON line per event on
// stdout: {"event": "serverInfo" | "parameterValues" | "status" | "close", ...}, the
// last one {"event": "summary", ...}.
import wsProtocol from "@foxglove/ws-protocol";
import WebSocket from "ws";

const { FoxgloveClient } = wsProtocol; // a CommonJS package: its exports on the default

const [port, seconds, subprotocol = "foxglove.sdk.v1"] = process.argv.slice(2);
const PARAMS = ["controller.k3", "reference.amplitude"];
const say = (event, fields) => console.log(JSON.stringify({ event, t: Date.now() / 1000, ...fields }));

const JSON_TYPES = {
  object: (v) => v !== null && typeof v === "object" && !Array.isArray(v),
  array: Array.isArray,
  string: (v) => typeof v === "string",
  null: (v) => v === null,
  integer: Number.isInteger,
  number: (v) => typeof v === "number",
};

function schemaErrors(value, schema, path = "$") {
  const kinds = schema.type === undefined ? [] : [].concat(schema.type);
  if (kinds.length && !kinds.some((k) => JSON_TYPES[k](value))) {
    return [`${path}: ${JSON.stringify(value)} is not ${kinds.join("/")}`];
  }
  const errors = [];
  for (const [key, sub] of Object.entries(schema.properties ?? {})) {
    if (JSON_TYPES.object(value) && key in value) errors.push(...schemaErrors(value[key], sub, `${path}.${key}`));
  }
  if (schema.items && Array.isArray(value)) {
    value.forEach((item, i) => errors.push(...schemaErrors(item, schema.items, `${path}[${i}]`)));
  }
  return errors;
}

const channels = new Map(); // subscription id -> {topic, encoding, schema}
const counts = {};
const mismatches = []; // the first few, as examples
let mismatchCount = 0;
let decodeErrors = 0;
let jsonMessages = 0;
let nulls = 0; // messages with a null (a float that was not finite), checked like the rest
const hasNull = (v) => v === null || (typeof v === "object" && Object.values(v).some(hasNull));
const ws = new WebSocket(`ws://127.0.0.1:${port}`, [subprotocol]);
const client = new FoxgloveClient({ ws });
const decoder = new TextDecoder();

client.on("error", (error) => say("error", { message: String(error?.message ?? error) }));
client.on("close", (event) => say("close", { code: event?.code ?? null }));
client.on("serverInfo", (info) => {
  say("serverInfo", { name: info.name, capabilities: info.capabilities });
  if (info.capabilities.includes("parameters")) client.subscribeParameterUpdates(PARAMS);
});
client.on("status", (status) => say("status", { level: status.level, message: status.message }));
client.on("parameterValues", (values) => say("parameterValues", {
  id: values.id ?? null,
  values: Object.fromEntries(values.parameters.map((p) => [p.name, p.value ?? null])),
}));
client.on("advertise", (advertised) => {
  for (const channel of advertised) {
    const id = client.subscribe(channel.id);
    const schema = channel.schemaEncoding === "jsonschema" ? JSON.parse(channel.schema) : null;
    channels.set(id, { topic: channel.topic, encoding: channel.encoding, schema });
  }
});
client.on("message", ({ subscriptionId, data }) => {
  const channel = channels.get(subscriptionId);
  if (!channel) return;
  counts[channel.topic] = (counts[channel.topic] ?? 0) + 1;
  if (channel.encoding !== "json") return;
  let message;
  try {
    message = JSON.parse(decoder.decode(data));
  } catch {
    decodeErrors += 1;
    return;
  }
  jsonMessages += 1;
  if (hasNull(message)) nulls += 1;
  if (channel.schema) {
    for (const error of schemaErrors(message, channel.schema)) {
      mismatchCount += 1;
      if (mismatches.length < 10) mismatches.push(`${channel.topic} ${error}`);
    }
  }
});

setTimeout(() => {
  say("summary", {
    subprotocol, messages: counts, json_messages: jsonMessages, with_null: nulls,
    decode_errors: decodeErrors,
    schema_mismatches: mismatchCount, mismatch_examples: mismatches,
  });
  client.close();
  process.exit(0);
}, Number(seconds) * 1000);
