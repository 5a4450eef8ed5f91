// The parameter table as text for people: the README's "Parameters" table (generated: `npm run docs:params`;
// tests/unit/params-schema.test.ts fails when the README and the core's schema disagree) and the CLI's
// `hairtubes params`.
import type { ParamSchema, ParamSpec } from './params';

/** "hairsPerTube" → "hairs-per-tube", "frizz.amplitude" → "frizz-amplitude": the CLI flag of a key. */
export function flagName(key: string): string {
  return key.replace(/\./g, '-').replace(/[A-Z]/g, (c) => `-${c.toLowerCase()}`);
}

export function formatDefault(spec: ParamSpec): string {
  const d = spec.default;
  if (spec.type === 'ramp') {
    const r = d as { keys: Array<[number, number]>; interp: string };
    return `${r.interp} ${r.keys.map(([x, y]) => `(${x}, ${y})`).join(' ')}`;
  }
  return typeof d === 'string' ? `"${d}"` : JSON.stringify(d);
}

/** The accepted values of a key, in words ("1 to 200000", "auto or 3 to 512", …). */
export function formatRange(spec: ParamSpec): string {
  const span = `${spec.min} to ${spec.max}`;
  switch (spec.type) {
    case 'number': return span;
    case 'integer': return `integer ${span}`;
    case 'integerOrAuto': return `"auto" or integer ${span}`;
    case 'boolean': return 'true, false';
    case 'enum': return (spec.options ?? []).map((o) => `"${o}"`).join(', ');
    case 'ramp': return `1–64 keys [x, y], x in 0..1, y in 0..1e6${spec.nonZero ? ', some y > 0' : ''}; linear or smooth`;
    case 'tubeIds': return `up to ${spec.maxItems} tube ids`;
    case 'tubeCells': return `up to ${spec.maxItems} [tube id, cells ${span}]`;
    case 'sites': return `up to ${spec.maxItems} [x, y] in the unit disc`;
  }
}

const cell = (text: string): string => text.replace(/\|/g, '\\|');

/** The README table: one row per key, in the core's order. */
export function paramsMarkdownTable(schema: ParamSchema): string {
  const rows = [
    '| key | type | default | accepted | invalidates | what it does |',
    '| --- | --- | --- | --- | --- | --- |',
    ...schema.params.map((s) => `| \`${s.key}\` | ${s.type} | ${cell(formatDefault(s))} | ${cell(formatRange(s))} | ${s.stage} | ${cell(s.description)} |`),
  ];
  return `${rows.join('\n')}\n`;
}

/** `hairtubes params`: one block per key, its flag first. */
export function paramsText(schema: ParamSchema): string {
  return schema.params.map((s) =>
    `--${flagName(s.key)}  (${s.key}, ${s.type})\n    ${s.description}\n    default ${formatDefault(s)}; ${formatRange(s)}; invalidates ${s.stage}\n`,
  ).join('');
}
