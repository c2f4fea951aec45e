// Reads KTX2 files with three.js's own KTX2 parser (ktx-parse, as KTX2Loader uses it) and
// prints one JSON line per file: the format, sizes, supercompression, transfer function,
// the writer key and each level's byte length, or the parser's error.
//   node ktx2.mjs FILE.ktx2...
import { readFile } from "node:fs/promises";
import { dirname, join } from "node:path";
import { fileURLToPath } from "node:url";

const here = dirname(fileURLToPath(import.meta.url));
const { read } = await import(join(here, "node_modules/three/examples/jsm/libs/ktx-parse.module.js"));
for (const file of process.argv.slice(2)) {
  try {
    const c = read(new Uint8Array(await readFile(file)));
    const dfd = c.dataFormatDescriptor[0];
    console.log(JSON.stringify({
      file, vkFormat: c.vkFormat, width: c.pixelWidth, height: c.pixelHeight, depth: c.pixelDepth,
      layers: c.layerCount, faces: c.faceCount, supercompression: c.supercompressionScheme,
      transfer: dfd.transferFunction, colorModel: dfd.colorModel, samples: dfd.samples.length,
      writer: typeof c.keyValue.KTXwriter === "string" ? c.keyValue.KTXwriter : new TextDecoder().decode(c.keyValue.KTXwriter ?? new Uint8Array()).replace(/\0$/, ""),
      levels: c.levels.map((l) => l.levelData.byteLength),
      // The first texel of the smallest level, to check that levels are where the index says.
      last: Array.from(c.levels[c.levels.length - 1].levelData.slice(0, 4)),
    }));
  } catch (e) {
    console.log(JSON.stringify({ file, error: String(e) }));
  }
}
