// Reads an MCAP file with Foxglove's own reader (@mcap/core; zstd chunks through fzstd), twice:
// linearly with every CRC checked (McapStreamReader, validateCrcs) and through the summary's
// indexes (McapIndexedReader), and prints what it found as one JSON line:
//   {"profile", "library", "schemas": [{id, name, encoding}], "channels": [{id, topic, schema_id,
//    message_encoding, metadata}], "stream": {messages, bytes, sum, per_channel},
//    "indexed": {messages, bytes, sum, per_channel}, "statistics": {...}, "chunks"}
// where `sum` is the sum of every message byte (a cheap content check), plus "topics" (messages
// per topic) and "foxglove": {valid, invalid, first_error} — every JSON message on a channel
// whose schema is a foxglove.* one, validated (ajv) against Foxglove's own JSON schema of that
// name (@foxglove/schemas), and "cdr": {decoded, failed, first_error, per_topic: {topic: {messages,
// senders, payload_bytes}}} — every CDR message on a channel with an omgidl schema, decoded with
// Foxglove's IDL parser and CDR reader (@foxglove/omgidl-parser, -serialization) from the IDL
// text the file holds; senders: the distinct header.sender_id, payload_bytes: the summed length of
// bitstream/payload. A malformed file makes it print {"error": "..."} and exit 1.
//   usage: node read_mcap.mjs FILE.mcap
import foxgloveSchemasModule from "@foxglove/schemas/jsonschema.js";
import { McapIndexedReader, McapStreamReader } from "@mcap/core";
import Ajv from "ajv";
import { decompress } from "fzstd";
import omgidlParser from "@foxglove/omgidl-parser";
import omgidlSerialization from "@foxglove/omgidl-serialization";
import { open, readFile } from "node:fs/promises";

const foxgloveSchemas = foxgloveSchemasModule;  // CommonJS: its exports are the default import
const { parseIDL } = omgidlParser;
const { MessageReader } = omgidlSerialization;

const decompressHandlers = { zstd: (buffer, size) => decompress(buffer, new Uint8Array(Number(size))) };

function tally(t, m) {
  t.messages += 1;
  t.bytes += m.data.byteLength;
  for (const b of m.data) t.sum += b;
  t.per_channel[m.channelId] = (t.per_channel[m.channelId] ?? 0) + 1;
}

async function main(path) {
  const out = { schemas: [], channels: [], stream: { messages: 0, bytes: 0, sum: 0, per_channel: {} }, topics: {},
                foxglove: { valid: 0, invalid: 0, first_error: null },
                cdr: { decoded: 0, failed: 0, first_error: null, per_topic: {} } };
  const cdrReaders = new Map();  // schema id -> MessageReader (or the parse error)
  const decodeCdr = (schema, topic, data) => {
    if (!cdrReaders.has(schema.id)) {
      try {
        cdrReaders.set(schema.id, new MessageReader(schema.name, parseIDL(schema.data)));
      } catch (e) {
        cdrReaders.set(schema.id, e);
      }
    }
    const r = cdrReaders.get(schema.id);
    try {
      if (r instanceof Error) throw r;
      const m = r.readMessage(data);
      const t = (out.cdr.per_topic[topic] ??= { messages: 0, senders: [], payload_bytes: 0 });
      t.messages += 1;
      const sender = m.header?.sender_id;
      if (sender !== undefined && !t.senders.includes(sender)) t.senders.push(sender);
      t.payload_bytes += (m.bitstream ?? m.payload ?? []).length;
      out.cdr.decoded += 1;
    } catch (e) {
      out.cdr.failed += 1;
      out.cdr.first_error ??= `${topic}: ${e && e.message ? e.message : e}`;
    }
  };
  const ajv = new Ajv({ strict: false, allErrors: false });
  const validators = new Map();
  const check = (name, data) => {
    const key = name.slice("foxglove.".length);
    if (!validators.has(key)) validators.set(key, foxgloveSchemas[key] ? ajv.compile(foxgloveSchemas[key]) : null);
    const validate = validators.get(key);
    let ok = false;
    try {
      ok = validate !== null && validate(JSON.parse(new TextDecoder().decode(data)));
    } catch (e) {
      ok = false;
    }
    if (ok) out.foxglove.valid += 1;
    else {
      out.foxglove.invalid += 1;
      out.foxglove.first_error ??= `${name}: ${validate ? JSON.stringify(validate.errors) : "no such Foxglove schema"}`;
    }
  };
  const reader = new McapStreamReader({ decompressHandlers, validateCrcs: true });
  reader.append(await readFile(path));
  let sawFooter = false;
  const schemas = new Map(), channels = new Map();
  for (let r; (r = reader.nextRecord()) !== undefined; ) {
    if (r.type === "Header") Object.assign(out, { profile: r.profile, library: r.library });
    // (the summary repeats the data section's schemas and channels: one entry per id)
    if (r.type === "Schema")
      schemas.set(r.id, { id: r.id, name: r.name, encoding: r.encoding, data: new TextDecoder().decode(r.data) });
    if (r.type === "Channel")
      channels.set(r.id, { id: r.id, topic: r.topic, schema_id: r.schemaId, message_encoding: r.messageEncoding,
                           metadata: Object.fromEntries(r.metadata) });
    if (r.type === "Message") {
      tally(out.stream, r);
      const ch = channels.get(r.channelId);
      out.topics[ch.topic] = (out.topics[ch.topic] ?? 0) + 1;
      const schema = schemas.get(ch.schema_id);
      if (schema && schema.name.startsWith("foxglove.") && ch.message_encoding === "json") check(schema.name, r.data);
      if (schema && schema.encoding === "omgidl" && ch.message_encoding === "cdr") decodeCdr(schema, ch.topic, r.data);
    }
    if (r.type === "Footer") sawFooter = true;
  }
  if (!sawFooter || !reader.done()) throw new Error("the stream reader did not reach the footer");
  out.schemas = [...schemas.values()].map(({ id, name, encoding }) => ({ id, name, encoding }));
  out.channels = [...channels.values()];

  const handle = await open(path, "r");
  const readable = {
    size: async () => BigInt((await handle.stat()).size),
    read: async (offset, size) => {
      const buf = new Uint8Array(Number(size));
      await handle.read(buf, 0, Number(size), Number(offset));
      return buf;
    },
  };
  const indexed = await McapIndexedReader.Initialize({ readable, decompressHandlers });
  out.indexed = { messages: 0, bytes: 0, sum: 0, per_channel: {} };
  let last = -1n;
  for await (const m of indexed.readMessages({ validateCrcs: true })) {
    if (m.logTime < last) throw new Error("the index returned messages out of log-time order");
    last = m.logTime;
    tally(out.indexed, m);
  }
  const s = indexed.statistics;
  out.statistics = s && { message_count: Number(s.messageCount), chunk_count: s.chunkCount, channel_count: s.channelCount,
                          schema_count: s.schemaCount,
                          channel_message_counts: Object.fromEntries([...s.channelMessageCounts].map(([k, v]) => [k, Number(v)])) };
  out.chunks = indexed.chunkIndexes.length;
  out.indexed_channels = indexed.channelsById.size;
  await handle.close();
  return out;
}

main(process.argv[2]).then(
  (out) => console.log(JSON.stringify(out)),
  (e) => {
    console.log(JSON.stringify({ error: String(e && e.message ? e.message : e) }));
    process.exit(1);
  },
);
