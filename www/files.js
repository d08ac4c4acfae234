// Map files in and out: the JSON map format, PNG floor plans, ROS map_server PGM + YAML and amrl
// vector maps go in (floor plans through the package's importers, as the University Building
// environment reads them); JSON, PNG and PGM + YAML come out.
import { MapModel, CODES } from './map.js';

const extension = (name) => name.toLowerCase().split('.').pop();

/**
 * The map in `files` (a FileList or array of File). `seed` draws the start, goal and clutter of
 * imported floor plans; `pixelM` is the PNG scale. Throws an Error naming the problem.
 */
export async function importFiles(files, lsp, { seed = 0, pixelM = 0.05 } = {}) {
  const list = [...files];
  if (list.length === 0) throw new Error('no file was given');
  const byType = (...types) => list.find((f) => types.includes(extension(f.name)));
  const pgm = byType('pgm');
  const yaml = byType('yaml', 'yml');
  if (pgm || yaml) {
    if (!pgm) throw new Error(`${yaml.name}: a ROS map needs its PGM image too — drop or choose both files together`);
    if (!yaml) throw new Error(`${pgm.name}: a ROS map needs its YAML file too — drop or choose both files together`);
    const [bytes, text] = [new Uint8Array(await pgm.arrayBuffer()), await yaml.text()];
    const json = floor(pgm.name, () => lsp.World.fromRos(bytes, text, { seed }));
    return MapModel.fromJson(json, lsp, 'university');
  }
  if (list.length > 1) throw new Error(`give one map file (or a PGM with its YAML), not ${list.length} files`);
  const file = list[0];
  const type = extension(file.name);
  if (type === 'png') {
    const bytes = new Uint8Array(await file.arrayBuffer());
    const json = floor(file.name, () => lsp.World.fromPng(bytes, { seed, pixelM }));
    return MapModel.fromJson(json, lsp, 'university');
  }
  if (type === 'json') {
    const text = await file.text();
    let doc;
    try {
      doc = JSON.parse(text);
    } catch (error) {
      throw new Error(`${file.name}: not valid JSON (${error.message})`);
    }
    if (doc && typeof doc === 'object' && !Array.isArray(doc) && ('rows' in doc || doc.format === 'lsp-gnn-map')) {
      try {
        return MapModel.fromJson(text, lsp, 'hallway');
      } catch (error) {
        throw new Error(`${file.name}: ${error.message}`);
      }
    }
    const json = floor(file.name, () => lsp.World.fromVectorMap(text, { seed }));
    return MapModel.fromJson(json, lsp, 'university');
  }
  throw new Error(`${file.name}: unsupported file type .${type} (use .json, .png, or .pgm with .yaml)`);
}

/** The JSON map of the floor plan world `read()` makes, errors named after the file. */
function floor(name, read) {
  try {
    return read().toJson();
  } catch (error) {
    throw new Error(`${name}: ${error.message}`);
  }
}

/** Offers `data` (string, bytes or Blob) as a download called `name`. */
export function download(name, data, type = 'application/octet-stream') {
  const blob = data instanceof Blob ? data : new Blob([data], { type });
  const url = URL.createObjectURL(blob);
  const a = document.createElement('a');
  a.href = url;
  a.download = name;
  document.body.append(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(url), 10_000);
}

/** The map as a PNG floor plan, one pixel per cell: free white, walls and the outside black. */
export function mapPng(map) {
  const canvas = document.createElement('canvas');
  canvas.width = map.width;
  canvas.height = map.height;
  const ctx = canvas.getContext('2d');
  const image = ctx.createImageData(map.width, map.height);
  for (let i = 0; i < map.cells.length; i++) {
    const c = map.cells[i];
    const v = c === CODES.wall || c === CODES.unknown ? 0 : 255;
    image.data.set([v, v, v, 255], 4 * i);
  }
  ctx.putImageData(image, 0, 0);
  return new Promise((resolve) => canvas.toBlob(resolve, 'image/png'));
}
