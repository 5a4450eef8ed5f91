// Command-line parsing for the hairtubes CLI: a tiny, strict parser (unknown flags and missing values are usage
// errors, exit 2) and the typed conversions of flag values. No dependency: the grammar is four commands deep.

/** A mistake in the command line: main prints the message and the command's usage line, exits 2. */
export class UsageError extends Error {
  constructor(message: string, readonly command?: string) {
    super(message);
    this.name = 'UsageError';
  }
}

export interface FlagSpec {
  /** Takes a value (`--flag V` or `--flag=V`); otherwise a boolean switch. */
  value: boolean;
  /** Other spellings, e.g. '-o' for '--output'. */
  aliases?: string[];
  /** A switch that may also be given a value as `--flag=V` (booleans: `--project`, `--project=false`). */
  optionalValue?: boolean;
}

export type FlagSpecs = Record<string, FlagSpec>;

export interface ParsedArgs {
  positionals: string[];
  /** Keyed by the canonical flag name (the key of FlagSpecs). A repeated flag keeps its last value. */
  flags: Map<string, string | true>;
  help: boolean;
}

/**
 * Parse argv (after the command name). `--` ends the flags. A value may not start with `--` (so `--isolines
 * --stats` reports the missing value instead of swallowing the next flag); single-dash values such as `-1` are fine.
 */
export function parseArgs(argv: readonly string[], specs: FlagSpecs, command: string): ParsedArgs {
  const byName = new Map<string, string>();
  for (const [name, spec] of Object.entries(specs)) {
    byName.set(`--${name}`, name);
    for (const alias of spec.aliases ?? []) byName.set(alias, name);
  }
  const positionals: string[] = [];
  const flags = new Map<string, string | true>();
  let help = false;
  for (let i = 0; i < argv.length; i++) {
    const arg = argv[i];
    if (arg === '--') {
      positionals.push(...argv.slice(i + 1));
      break;
    }
    if (arg === '-h' || arg === '--help') {
      help = true;
      continue;
    }
    if (!arg.startsWith('-') || arg === '-' || /^-\d/.test(arg)) {
      positionals.push(arg);
      continue;
    }
    const eq = arg.indexOf('=');
    const written = eq > 0 && arg.startsWith('--') ? arg.slice(0, eq) : arg;
    const name = byName.get(written);
    if (name === undefined) throw new UsageError(`unknown option '${written}'`, command);
    const spec = specs[name];
    if (!spec.value) {
      if (eq > 0 && arg.startsWith('--')) {
        if (!spec.optionalValue) throw new UsageError(`option '${written}' takes no value`, command);
        flags.set(name, arg.slice(eq + 1));
      } else {
        flags.set(name, true);
      }
      continue;
    }
    let value: string | undefined;
    if (eq > 0 && arg.startsWith('--')) value = arg.slice(eq + 1);
    else if (i + 1 < argv.length && !argv[i + 1].startsWith('--')) value = argv[++i];
    if (value === undefined || value === '') throw new UsageError(`option '${written}' needs a value`, command);
    flags.set(name, value);
  }
  return { positionals, flags, help };
}

/** The value of a value flag, if given. */
export function stringFlag(args: ParsedArgs, name: string): string | undefined {
  const value = args.flags.get(name);
  return typeof value === 'string' ? value : undefined;
}

export function booleanFlag(args: ParsedArgs, name: string): boolean {
  return args.flags.get(name) === true;
}

/** An integer flag (ranges are checked by the core's parseParams, which names the key). */
export function integerFlag(args: ParsedArgs, name: string, command: string): number | undefined {
  const text = stringFlag(args, name);
  if (text === undefined) return undefined;
  if (!/^[+-]?\d+$/.test(text)) throw new UsageError(`--${name} expects an integer, got '${text}'`, command);
  return Number(text);
}

/** A finite number flag. */
export function numberFlag(args: ParsedArgs, name: string, command: string): number | undefined {
  const text = stringFlag(args, name);
  if (text === undefined) return undefined;
  const value = Number(text);
  if (text.trim() === '' || !Number.isFinite(value)) throw new UsageError(`--${name} expects a number, got '${text}'`, command);
  return value;
}

/** One of a fixed set of words. */
export function choiceFlag<T extends string>(args: ParsedArgs, name: string, choices: readonly T[], command: string): T | undefined {
  const text = stringFlag(args, name);
  if (text === undefined) return undefined;
  if (!(choices as readonly string[]).includes(text)) {
    throw new UsageError(`--${name} expects one of ${choices.join(', ')}, got '${text}'`, command);
  }
  return text as T;
}

/** Exactly `count` positional arguments, named in the error. */
export function expectPositionals(args: ParsedArgs, names: readonly string[], command: string): string[] {
  if (args.positionals.length < names.length) throw new UsageError(`missing ${names[args.positionals.length]}`, command);
  if (args.positionals.length > names.length) {
    throw new UsageError(`unexpected argument '${args.positionals[names.length]}'`, command);
  }
  return args.positionals;
}
