// The CLI's parameter flags, derived from the core's schema: every key is a flag (paramsDoc.flagName), so a new
// parameter needs no CLI code. Values are read by the key's type; ranges are checked by the core, which names
// the key.
import type { ParamSchema, ParamSpec } from '../web/core/params';
import { flagName, formatDefault, formatRange } from '../web/core/paramsDoc';
import { type FlagSpecs, type ParsedArgs, stringFlag, UsageError } from './args';

/** The flags of the schema's keys (all of them, or those passing `accept`). */
export function paramFlagSpecs(schema: ParamSchema, accept: (spec: ParamSpec) => boolean = () => true): FlagSpecs {
  const specs: FlagSpecs = {};
  for (const spec of schema.params) {
    if (!accept(spec)) continue;
    specs[flagName(spec.key)] = spec.type === 'boolean' ? { value: false, optionalValue: true } : { value: true };
  }
  return specs;
}

const WORDS: Record<string, boolean> = { true: true, yes: true, on: true, 1: true, false: false, no: false, off: false, 0: false };

function flagValue(spec: ParamSpec, flag: string, given: string | true, command: string): unknown {
  const text = given === true ? 'true' : given;
  const fail = (what: string): never => { throw new UsageError(`--${flag} expects ${what}, got '${text}'`, command); };
  switch (spec.type) {
    case 'boolean':
      if (!(text.toLowerCase() in WORDS)) fail('true or false');
      return WORDS[text.toLowerCase()];
    case 'number': {
      const value = Number(text);
      if (text.trim() === '' || !Number.isFinite(value)) fail('a number');
      return value;
    }
    case 'integer':
      if (!/^[+-]?\d+$/.test(text)) fail('an integer');
      return Number(text);
    case 'integerOrAuto':
      if (text === 'auto') return 'auto';
      if (!/^[+-]?\d+$/.test(text)) fail("an integer or 'auto'");
      return Number(text);
    case 'enum':
      if (!(spec.options ?? []).includes(text)) fail(`one of ${(spec.options ?? []).join(', ')}`);
      return text;
    default:  // ramps and lists: JSON
      try {
        return JSON.parse(text) as unknown;
      } catch {
        return fail(spec.type === 'ramp' ? 'a ramp as JSON, e.g. \'{"keys": [[0, 1], [1, 0.5]]}\'' : 'a JSON list');
      }
  }
}

/** The params given as flags (only those given), nested like the params JSON. */
export function patchFromFlags(schema: ParamSchema, args: ParsedArgs, command: string): Record<string, unknown> {
  const patch: Record<string, unknown> = {};
  for (const spec of schema.params) {
    const flag = flagName(spec.key);
    const given = args.flags.get(flag) ?? stringFlag(args, flag);
    if (given === undefined) continue;
    const value = flagValue(spec, flag, given, command);
    const [head, tail] = spec.key.split('.');
    if (tail === undefined) patch[head] = value;
    else ((patch[head] ??= {}) as Record<string, unknown>)[tail] = value;
  }
  return patch;
}

/** Help lines for the flags of `schema` (those passing `accept`). */
export function paramFlagsHelp(schema: ParamSchema, accept: (spec: ParamSpec) => boolean = () => true): string {
  return schema.params.filter(accept).map((s) => {
    const left = `  --${flagName(s.key)}${s.type === 'boolean' ? '[=false]' : ` ${metavar(s)}`}`;
    return `${left.padEnd(34)} ${s.description} (${s.key}; default ${formatDefault(s)}; ${formatRange(s)})`;
  }).join('\n');
}

function metavar(spec: ParamSpec): string {
  switch (spec.type) {
    case 'integerOrAuto': return 'N|auto';
    case 'integer': return 'N';
    case 'number': return 'X';
    case 'enum': return (spec.options ?? []).join('|');
    case 'ramp': return 'RAMP.json';
    default: return 'LIST.json';
  }
}
