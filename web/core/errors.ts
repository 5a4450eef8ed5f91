// The JS side of "errors are data" (STYLE.md): the core answers every call with a StatusRecord; a failed one
// becomes a HairtubesError carrying the same code and tube, so the UI can show the message next to that tube.
import type { StatusCode, StatusRecord } from '../../wasm/bindings/hairtubes';

export type { StatusCode, StatusRecord };

export type FailedStatus = Extract<StatusRecord, { ok: false }>;

export class HairtubesError extends Error {
  /** The core's status code ('parse-error', 'invalid-argument', …). */
  readonly code: StatusCode;
  /** The tube the error concerns, -1 for the whole groom. */
  readonly tube: number;

  constructor(code: StatusCode, message: string, tube = -1) {
    super(message);
    this.name = 'HairtubesError';
    this.code = code;
    this.tube = tube;
  }

  static fromStatus(status: FailedStatus): HairtubesError {
    return new HairtubesError(status.code, status.message, status.tube ?? -1);
  }
}

export function isHairtubesError(value: unknown): value is HairtubesError {
  return value instanceof HairtubesError;
}

/**
 * Parse a JSON reply from the core. A `{ok:false,…}` record throws a HairtubesError; anything else is returned as
 * parsed. A reply that is not JSON is a bug in the binding, reported as 'internal'.
 */
export function parseReply<T = unknown>(json: string, what: string): T {
  let value: unknown;
  try {
    value = JSON.parse(json);
  } catch {
    throw new HairtubesError('internal', `${what}: the core returned malformed JSON: ${json.slice(0, 120)}`);
  }
  if (isFailedStatus(value)) throw HairtubesError.fromStatus(value);
  return value as T;
}

/** Parse a reply that must be a StatusRecord; throws on `{ok:false}`. */
export function checkStatus(json: string, what: string): void {
  parseReply<StatusRecord>(json, what);
}

function isFailedStatus(value: unknown): value is FailedStatus {
  return (
    typeof value === 'object' &&
    value !== null &&
    (value as { ok?: unknown }).ok === false &&
    typeof (value as { code?: unknown }).code === 'string'
  );
}
