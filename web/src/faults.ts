// What a widget shows when it cannot do its job: a short message over its drawing that
// says what went wrong and what the reader can do, and for developers the detail (on the
// console, and in the host's `data-error`).

import type { FaultKind } from './api-types';

export type { FaultKind };

export interface Fault {
  kind: FaultKind;
  /** One sentence: what does not work. */
  what: string;
  /** What the reader can do about it. */
  todo: string;
  /** The technical detail (URL, HTTP status, the error's message). */
  detail: string;
}

/** An error that carries the fault to show for it. */
export class FaultError extends Error {
  constructor(
    readonly fault: Fault,
    cause?: unknown,
  ) {
    super(`${fault.what} ${fault.detail}`, cause === undefined ? undefined : { cause });
    this.name = 'FaultError';
  }
}

/** An error's message, or the thrown value as text. */
export const errorMessage = (e: unknown) => (e instanceof Error ? e.message : String(e));

/** The fault for `err`: its own when it carries one, otherwise the filter stopped on
 * something it refused (`lab`), with `todo` as the way out. */
export function explain(err: unknown, todo = 'Press Reset to start again.'): Fault {
  if (err instanceof FaultError) return err.fault;
  return { kind: 'lab', what: 'The filter stopped on an error.', todo, detail: errorMessage(err) };
}

/** Fetches a file a widget needs, refusing what is not the file: a request that fails, an
 * HTTP error, or a web page sent in its place (a server that answers every unknown path
 * with its front page). Each refusal is `fault(detail)`, the caller's words for it. */
export async function fetchFile(url: string | URL, fault: (detail: string, cause?: unknown) => FaultError): Promise<Response> {
  let res: Response;
  try {
    res = await fetch(url);
  } catch (e) {
    throw fault(`the request failed (${errorMessage(e)})`, e);
  }
  if (!res.ok) throw fault(`the server answered HTTP ${res.status}`);
  if (res.headers.get('Content-Type')?.startsWith('text/html')) throw fault('the server answered with a web page, not the file');
  return res;
}
