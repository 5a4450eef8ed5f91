// The app's copy of the core's parameter table: Pipeline.schema() as written by `hairtubes params --json` into
// build/generated/params.schema.json at build time (scripts/setup.sh), so the page has it before any worker
// starts (a link is validated before the first groom). setup.sh rewrites it whenever the wasm is rebuilt, and
// tests/unit/params-schema.test.ts checks it against the built core's Pipeline.schema().
import schemaJson from '../../build/generated/params.schema.json';
import { parseSchema, schemaDefaults, type GroomParams, type ParamSchema } from './params';

export const CORE_SCHEMA: ParamSchema = parseSchema(schemaJson);

/** The core's defaults, a fresh object each call. */
export function coreDefaults(): GroomParams {
  return schemaDefaults(CORE_SCHEMA);
}
