// The command-line groomer: the same wasm core and exporters as the app, in Node (launched by cli/bin.mjs).
// Exit codes: 0 success; 1 `info` could not parse the file; 2 usage, unreadable file or invalid params;
// 3 some tubes failed (the others are still written). User errors print one message, never a stack trace.
import { closeSync, openSync, readFileSync, writeFileSync, writeSync } from 'node:fs';
import { extname } from 'node:path';
import { HairtubesError } from '../web/core/errors';
import { loadCoreNode } from '../web/core/loadCoreNode';
import type { HairtubesCore } from '../web/core/loadCoreNode';
import { nestsDeeperThan, PARAMS_TOO_DEEP, type ParamSchema } from '../web/core/params';
import { paramsMarkdownTable, paramsText } from '../web/core/paramsDoc';
import { CoreSession, type GroomParamsPatch, type GroomStats, type MeshFormat } from '../web/core/session';
import { type ExportParts, exportParts, strandsKindOfPath, type StrandsKind, tubeSourcesOfRun } from '../web/io/exports';
import { booleanFlag, expectPositionals, type FlagSpecs, parseArgs, type ParsedArgs, stringFlag, UsageError } from './args';
import { paramFlagSpecs, paramFlagsHelp, patchFromFlags } from './paramFlags';

/** A failure with a message for the user and the exit code it maps to. */
class CliError extends Error {
  constructor(message: string, readonly exitCode: number) {
    super(message);
    this.name = 'CliError';
  }
}

const EXIT_OK = 0;
const EXIT_UNPARSED = 1; // info only
const EXIT_INPUT = 2;
const EXIT_TUBES_FAILED = 3;

// --- help ------------------------------------------------------------------------------------------------------------

const usage: Record<string, string> = {
  info: 'hairtubes info MESH',
  groom:
    'hairtubes groom MESH [--PARAMETER VALUE …] [--style FILE.json] [-o OUT.json|.obj|.usda|.hair] ' +
    '[--guides GUIDES.obj] [--subtubes SUB.obj] [--stats]',
  field: 'hairtubes field MESH [-o FIELD.json]',
  laplacian: 'hairtubes laplacian MESH [--lambda L] -o L.mtx [--mass M.mtx]',
  params: 'hairtubes params [--json | --markdown]',
};

/** The flags of the parameters that shape the operators (the laplacian command's only parameters). */
const isOperatorParam = (spec: { stage: string }): boolean => spec.stage === 'operators';

const meshNote =
  'MESH is an .obj or .ply file (any other extension is sniffed: PLY magic, else OBJ). glTF/GLB is not supported ' +
  'by the CLI yet.';

const help: Record<string, (schema: ParamSchema) => string> = {
  info: () => `Usage: ${usage.info}

Prints the validation report of MESH as JSON: what cleaning did (welded vertices, dropped faces, non-finite
vertices) and per tube its counts, face sizes, boundary loops, non-manifold edges/vertices, Euler characteristic,
genus, warnings and class; and the mesh's own warnings (lines the reader ignored, UVs or colours dropped).
${meshNote}
Exit: 0 the file parsed; 1 it did not (the reason on stderr); 2 usage error.`,

  groom: (schema) => `Usage: ${usage.groom}

Grooms every tube of MESH into strands. Every parameter of the params JSON is a flag ('hairtubes params' lists
them; ramps and lists take JSON):
${paramFlagsHelp(schema)}
Other options:
  --style FILE.json        a params object (any keys of the params JSON, style and fracture included), or the
                           app's "Export style" document ({"format": "hairtubes-style", "params": {…}}), applied
                           first; the parameter flags win
  -o, --output OUT         write the strands, by extension: OUT.json (hairtubes-strands v1), OUT.obj (one 'l'
                           per strand), OUT.usda (USD BasisCurves, one prim per tube, Unreal groom primvars) or
                           OUT.hair (Cem Yuksel's binary .hair)
  --guides GUIDES.obj      write the medial axes (one 'l' per tube) as guide curves
  --subtubes SUB.obj       write the voronoi-fracture sub-tubes as meshes (one object per sub-tube)
  --stats                  print the stats JSON (per tube, totals, checksum, stage counters) on stdout
A summary line goes to stderr, after the mesh's own warnings (lines the reader ignored, UVs or colours dropped).
${meshNote}
Exit: 0 all tubes groomed; 2 the file could not be read or parsed, or the params are invalid; 3 some tubes
failed (each named on stderr; the other tubes are still written and counted in the stats).`,

  field: () => `Usage: ${usage.field}

Computes the field along each tube and writes JSON {"tubes": [{id, vertices, values, eigenvalues, source}]}:
vertices are file vertex indices (0-based), values the oriented field (root = 0), eigenvalues the smallest μ
(empty when the harmonic field needed no eigen solve), source "harmonic" or "fiedler xk". Without -o it goes to
stdout.
${meshNote}
Exit: 0 every tube has a field; 2 the file could not be read or parsed; 3 some tubes failed (named on stderr).`,

  laplacian: (schema) => `Usage: ${usage.laplacian}

Writes the polygon Laplace–Beltrami matrix L (positive semi-definite, docs/method.md §2) of the cleaned, welded mesh as a
Matrix Market file, optionally the lumped mass matrix M with --mass, and L.mtx.map.json holding
{"fileToRow": [...]}: the row of each file vertex (-1 for vertices dropped by cleaning).
${paramFlagsHelp(schema, isOperatorParam)}
  -o, --output L.mtx       where to write L (required)
  --mass M.mtx             also write M
${meshNote}
Exit: 0 written; 2 the file could not be read or parsed, or usage error.`,

  params: () => `Usage: ${usage.params}

Prints the parameter schema of the core: every key of the params JSON with its type, default, accepted values,
the stage its change invalidates and what it does. --json prints Pipeline.schema()'s record
({"params": [{key, type, default, min?, max?, options?, maxItems?, stage, description}]}); --markdown the
README's table.
Exit: 0; 2 usage error.`,
};

const mainHelp = `hairtubes: turn polygon hair-tube meshes into hair strands.

Usage:
  ${usage.info}
  ${usage.groom}
  ${usage.field}
  ${usage.laplacian}
  ${usage.params}

Run 'hairtubes COMMAND --help' for a command's options and exit codes; 'hairtubes --version' prints the version.`;

// --- shared steps ------------------------------------------------------------------------------------------------------

/** The core's format name from the file extension. */
function meshFormat(path: string, exitCode: number): MeshFormat {
  const ext = extname(path).toLowerCase();
  if (ext === '.obj') return 'obj';
  if (ext === '.ply') return 'ply';
  if (ext === '.gltf' || ext === '.glb') {
    throw new CliError(`${path}: glTF/GLB is not supported by the CLI yet (export OBJ or PLY, or open it in the app)`, exitCode);
  }
  return 'auto';
}

function readInput(path: string, exitCode: number): Uint8Array {
  try {
    return readFileSync(path);
  } catch (error) {
    throw new CliError(`${path}: cannot read the file (${describe(error)})`, exitCode);
  }
}

let corePromise: Promise<HairtubesCore> | null = null;
/** One core per run: the schema (for the flags) and the groom share it. */
function core(): Promise<HairtubesCore> {
  corePromise ??= loadCoreNode();
  return corePromise;
}

async function coreSchema(): Promise<ParamSchema> {
  const session = new CoreSession(await core());
  try {
    return session.schema();
  } finally {
    session.dispose();
  }
}

/** A session with MESH loaded; any failure to read or parse maps to `exitCode`. */
async function openMesh(path: string, exitCode: number): Promise<CoreSession> {
  const format = meshFormat(path, exitCode);
  const bytes = readInput(path, exitCode);
  const session = new CoreSession(await core());
  try {
    session.loadMesh(bytes, format);
  } catch (error) {
    session.dispose();
    if (error instanceof HairtubesError) throw new CliError(`${path}: ${error.message}`, exitCode);
    throw error;
  }
  return session;
}

function applyParams(session: CoreSession, patch: GroomParamsPatch | Record<string, unknown>, what: string): void {
  try {
    session.setParams(patch);
  } catch (error) {
    if (error instanceof HairtubesError) throw new CliError(`${what}: ${error.message}`, EXIT_INPUT);
    throw error;
  }
}

function runGroom(session: CoreSession, path: string, debug = false) {
  try {
    return session.run({ debug });
  } catch (error) {
    if (error instanceof HairtubesError) throw new CliError(`${path}: ${error.message}`, EXIT_INPUT);
    throw error;
  }
}

/** The mesh's own warnings (the reader's: ignored lines, dropped UVs) on stderr, one a line. */
function reportMeshWarnings(path: string, stats: GroomStats): void {
  for (const w of stats.warnings ?? []) process.stderr.write(`hairtubes: ${path}: warning: ${w}\n`);
}

/** Name every failed tube on stderr; returns how many failed. */
function reportFailedTubes(stats: GroomStats): number {
  let failed = 0;
  for (const tube of stats.tubes) {
    if (tube.status === 'ok') continue;
    failed++;
    // The core's messages already name the tube ("tube 3: …"); name it here only when one does not.
    const message = tube.message ?? '(no message)';
    const named = message.startsWith(`tube ${tube.id}:`) ? message : `tube ${tube.id}: ${message}`;
    process.stderr.write(`hairtubes: ${named} [${tube.status}]\n`);
  }
  return failed;
}

function writeChunks(path: string, chunks: Iterable<string>): void {
  let fd: number;
  try {
    fd = openSync(path, 'w');
  } catch (error) {
    throw new CliError(`${path}: cannot write (${describe(error)})`, EXIT_INPUT);
  }
  try {
    for (const chunk of chunks) writeSync(fd, chunk);
  } finally {
    closeSync(fd);
  }
}

function writeText(path: string, text: string): void {
  try {
    writeFileSync(path, text);
  } catch (error) {
    throw new CliError(`${path}: cannot write (${describe(error)})`, EXIT_INPUT);
  }
}

function describe(error: unknown): string {
  if (error && typeof error === 'object' && 'code' in error && typeof error.code === 'string') return error.code;
  return error instanceof Error ? error.message : String(error);
}

// --- commands ----------------------------------------------------------------------------------------------------------

async function info(args: ParsedArgs): Promise<number> {
  const [mesh] = expectPositionals(args, ['MESH'], 'info');
  const session = await openMesh(mesh, EXIT_UNPARSED);
  try {
    process.stdout.write(`${JSON.stringify(session.report(), null, 2)}\n`);
  } finally {
    session.dispose();
  }
  return EXIT_OK;
}

const groomFlags = (schema: ParamSchema): FlagSpecs => ({
  ...paramFlagSpecs(schema),
  style: { value: true },
  output: { value: true, aliases: ['-o'] },
  guides: { value: true },
  subtubes: { value: true },
  stats: { value: false },
});

/** The strands kind for -o, chosen by extension before any work is done. */
function strandsKindFor(path: string): StrandsKind {
  const kind = strandsKindOfPath(path);
  if (kind) return kind;
  const ext = extname(path).toLowerCase();
  throw new UsageError(
    `cannot write '${ext || '(no extension)'}' files: -o takes OUT.json, OUT.obj, OUT.usda or OUT.hair`,
    'groom',
  );
}

/** Text chunks are written as they come (no whole-file string); bytes in one write. */
function writeParts(path: string, parts: ExportParts): void {
  if ('bytes' in parts) writeBytes(path, parts.bytes);
  else writeChunks(path, parts.text);
}

function objPath(args: ParsedArgs, flag: 'guides' | 'subtubes'): string | undefined {
  const path = stringFlag(args, flag);
  if (path !== undefined && extname(path).toLowerCase() !== '.obj') {
    throw new UsageError(`--${flag} writes an OBJ file: give it a name ending in .obj`, 'groom');
  }
  return path;
}

function writeBytes(path: string, bytes: Uint8Array): void {
  try {
    writeFileSync(path, bytes);
  } catch (error) {
    throw new CliError(`${path}: cannot write (${describe(error)})`, EXIT_INPUT);
  }
}

function readStyle(path: string): Record<string, unknown> {
  let value: unknown;
  try {
    value = JSON.parse(readFileSync(path, 'utf8'));
  } catch (error) {
    const reason = error instanceof SyntaxError ? `not valid JSON: ${error.message}` : `cannot read the file (${describe(error)})`;
    throw new CliError(`--style ${path}: ${reason}`, EXIT_INPUT);
  }
  // Before anything walks it recursively (a 10,000-deep document overflowed JSON.stringify's stack).
  if (nestsDeeperThan(value)) throw new CliError(`--style ${path}: ${PARAMS_TOO_DEEP}`, EXIT_INPUT);
  if (typeof value !== 'object' || value === null || Array.isArray(value)) {
    throw new CliError(`--style ${path}: expected a params object`, EXIT_INPUT);
  }
  // The app's "Export style" document wraps the params: {"format": "hairtubes-style", "version": 1, "params": {…}}.
  const doc = value as Record<string, unknown>;
  if (doc.format === 'hairtubes-style') {
    const params = doc.params;
    if (typeof params !== 'object' || params === null || Array.isArray(params)) {
      throw new CliError(`--style ${path}: a hairtubes-style document needs a "params" object`, EXIT_INPUT);
    }
    return params as Record<string, unknown>;
  }
  return doc;
}

async function groom(args: ParsedArgs, schema: ParamSchema): Promise<number> {
  const [mesh] = expectPositionals(args, ['MESH'], 'groom');
  const patch = patchFromFlags(schema, args, 'groom');
  const output = stringFlag(args, 'output');
  const outputKind = output === undefined ? undefined : strandsKindFor(output);
  const guidesPath = objPath(args, 'guides');
  const subTubesPath = objPath(args, 'subtubes');
  const stylePath = stringFlag(args, 'style');
  const style = stylePath === undefined ? undefined : readStyle(stylePath);

  const session = await openMesh(mesh, EXIT_INPUT);
  try {
    if (style) applyParams(session, style, `--style ${stylePath}`);
    applyParams(session, patch, 'params');
    const needDebug = guidesPath !== undefined || subTubesPath !== undefined;
    const { stats, buffers, debug } = runGroom(session, mesh, needDebug);
    reportMeshWarnings(mesh, stats);
    const failed = reportFailedTubes(stats);
    if (output !== undefined && outputKind) writeParts(output, exportParts(outputKind, { buffers, frame: stats.frame }));
    const tubes = needDebug ? tubeSourcesOfRun(stats, debug) : [];
    if (guidesPath !== undefined) writeParts(guidesPath, exportParts('guides', { tubes, frame: stats.frame }));
    if (subTubesPath !== undefined) {
      if (debug.subTubeInfo.length === 0) {
        process.stderr.write('hairtubes: --subtubes: no sub-tubes (fracture is off: set {"fracture": {"enabled": true}} with --style)\n');
      }
      writeParts(subTubesPath, exportParts('subtubes', { tubes, frame: stats.frame }));
    }
    const t = stats.totals;
    process.stderr.write(
      `hairtubes: ${mesh}: groomed ${t.groomed}/${t.tubes} tubes, ${t.strands} strands, ${t.points} points` +
        `${output ? ` -> ${output}` : ''}\n`,
    );
    if (booleanFlag(args, 'stats')) process.stdout.write(`${JSON.stringify(stats, null, 2)}\n`);
    return failed > 0 ? EXIT_TUBES_FAILED : EXIT_OK;
  } finally {
    session.dispose();
  }
}

const fieldFlags = (): FlagSpecs => ({ output: { value: true, aliases: ['-o'] } });

async function field(args: ParsedArgs): Promise<number> {
  const [mesh] = expectPositionals(args, ['MESH'], 'field');
  const output = stringFlag(args, 'output');
  const session = await openMesh(mesh, EXIT_INPUT);
  try {
    const { stats } = runGroom(session, mesh);
    reportMeshWarnings(mesh, stats);
    const failed = reportFailedTubes(stats);
    const text = `${JSON.stringify(session.field())}\n`;
    if (output === undefined) process.stdout.write(text);
    else writeText(output, text);
    return failed > 0 ? EXIT_TUBES_FAILED : EXIT_OK;
  } finally {
    session.dispose();
  }
}

const laplacianFlags = (schema: ParamSchema): FlagSpecs => ({
  ...paramFlagSpecs(schema, isOperatorParam),
  output: { value: true, aliases: ['-o'] },
  mass: { value: true },
});

async function laplacian(args: ParsedArgs, schema: ParamSchema): Promise<number> {
  const [mesh] = expectPositionals(args, ['MESH'], 'laplacian');
  const output = stringFlag(args, 'output');
  if (output === undefined) throw new UsageError('missing -o L.mtx', 'laplacian');
  const patch = patchFromFlags(schema, args, 'laplacian');
  const massPath = stringFlag(args, 'mass');
  const session = await openMesh(mesh, EXIT_INPUT);
  try {
    applyParams(session, patch, 'params');
    writeText(output, matrix(session, false, mesh));
    if (massPath !== undefined) writeText(massPath, matrix(session, true, mesh));
    writeText(`${output}.map.json`, `${JSON.stringify(session.fileVertexMap())}\n`);
    return EXIT_OK;
  } finally {
    session.dispose();
  }
}

function matrix(session: CoreSession, mass: boolean, path: string): string {
  try {
    return session.matrixMarket(mass);
  } catch (error) {
    if (error instanceof HairtubesError) throw new CliError(`${path}: ${error.message}`, EXIT_INPUT);
    throw error;
  }
}

// --- dispatch ----------------------------------------------------------------------------------------------------------

async function params(args: ParsedArgs, schema: ParamSchema): Promise<number> {
  expectPositionals(args, [], 'params');
  if (booleanFlag(args, 'json') && booleanFlag(args, 'markdown')) throw new UsageError('give --json or --markdown, not both', 'params');
  if (booleanFlag(args, 'json')) process.stdout.write(`${JSON.stringify({ params: schema.params }, null, 2)}\n`);
  else if (booleanFlag(args, 'markdown')) process.stdout.write(paramsMarkdownTable(schema));
  else process.stdout.write(paramsText(schema));
  return EXIT_OK;
}

type Command = { flags: (schema: ParamSchema) => FlagSpecs; run: (args: ParsedArgs, schema: ParamSchema) => Promise<number> };
const commands: Record<string, Command> = {
  info: { flags: () => ({}), run: info },
  groom: { flags: groomFlags, run: groom },
  field: { flags: fieldFlags, run: field },
  laplacian: { flags: laplacianFlags, run: laplacian },
  params: { flags: () => ({ json: { value: false }, markdown: { value: false } }), run: params },
};

export async function main(argv: readonly string[]): Promise<number> {
  const [name, ...rest] = argv;
  try {
    if (name === undefined) throw new UsageError('missing command');
    if (name === '-h' || name === '--help' || name === 'help') {
      const topic = name === 'help' ? rest[0] : undefined;
      process.stdout.write(`${topic && help[topic] ? help[topic](await coreSchema()) : mainHelp}\n`);
      return EXIT_OK;
    }
    if (name === '--version' || name === 'version') {
      // The core's version (package.json's, compiled in): a stale build/wasm shows here.
      process.stdout.write(`hairtubes ${(await core()).version()}\n`);
      return EXIT_OK;
    }
    const command = commands[name];
    if (!command) throw new UsageError(`unknown command '${name}'`);
    const schema = await coreSchema();  // the parameter flags are the schema's keys
    const args = parseArgs(rest, command.flags(schema), name);
    if (args.help) {
      process.stdout.write(`${help[name](schema)}\n`);
      return EXIT_OK;
    }
    return await command.run(args, schema);
  } catch (error) {
    if (error instanceof UsageError) {
      const line = error.command ? usage[error.command] : Object.values(usage).join('\n       ');
      process.stderr.write(`hairtubes: ${error.message}\nUsage: ${line}\n`);
      return EXIT_INPUT;
    }
    if (error instanceof CliError) {
      process.stderr.write(`hairtubes: ${error.message}\n`);
      return error.exitCode;
    }
    // A bug (or a wasm abort), not a user error: the stack helps whoever reports it.
    process.stderr.write(`hairtubes: internal error: ${error instanceof Error ? error.stack ?? error.message : String(error)}\n`);
    return 70;
  }
}

process.exitCode = await main(process.argv.slice(2));
