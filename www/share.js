// Links that carry a trial: the map (JSON map format), the models it is like and the planners,
// deflated and base64url-encoded in the URL fragment (never sent to a server).

const PREFIX = '#share=';

async function deflate(text) {
  const stream = new Blob([text]).stream().pipeThrough(new CompressionStream('deflate-raw'));
  return new Uint8Array(await new Response(stream).arrayBuffer());
}

async function inflate(bytes) {
  const stream = new Blob([bytes]).stream().pipeThrough(new DecompressionStream('deflate-raw'));
  return new Response(stream).text();
}

function toBase64Url(bytes) {
  let binary = '';
  for (let i = 0; i < bytes.length; i += 0x8000) binary += String.fromCharCode(...bytes.subarray(i, i + 0x8000));
  return btoa(binary).replaceAll('+', '-').replaceAll('/', '_').replace(/=+$/, '');
}

function fromBase64Url(text) {
  const binary = atob(text.replaceAll('-', '+').replaceAll('_', '/'));
  return Uint8Array.from(binary, (c) => c.charCodeAt(0));
}

/** The link (on `base`, the page's address) that opens `{ map, like, planners }`. */
export async function shareLink(base, trial) {
  const payload = JSON.stringify({ v: 1, map: trial.map, like: trial.like, planners: trial.planners });
  return `${base.split('#')[0]}${PREFIX}${toBase64Url(await deflate(payload))}`;
}

/** The trial in a link's fragment, null when it carries none, an error naming what is wrong. */
export async function sharedTrial(hash) {
  if (!hash.startsWith(PREFIX)) return null;
  let doc;
  try {
    doc = JSON.parse(await inflate(fromBase64Url(hash.slice(PREFIX.length))));
  } catch {
    throw new Error('the link is damaged: its map could not be decoded (was it cut short when copied?)');
  }
  if (doc?.v !== 1 || typeof doc.map !== 'string' || !Array.isArray(doc.planners)) {
    throw new Error('the link does not hold an lsp-gnn trial (version 1)');
  }
  return { map: doc.map, like: doc.like, planners: doc.planners };
}
