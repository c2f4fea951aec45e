// Renders a GLB with three.js in headless Chromium (Debian's, driven by playwright-core)
// and writes the frame as PNG: the browser half of tests/gltf/gltf_browser_test.cpp.
//   node render.mjs SCENE.json OUT.png
// SCENE.json: {glb, lod, width, height, frame, x0, y0, eye, forward, up, light} in glTF's
// frame (+Y up): a 30-degree vertical field of view over a square frame `frame` pixels
// high, of which the window (x0, y0, width, height) is rendered, as aplod's sweep camera;
// one directional light of unit irradiance from `light`; no environment, no tone mapping.
// Optional: ktx2 {texture name: file} (the shown level's textures replaced by those KTX2
// files through KTX2Loader), no_geometry_roughness (three.js's screen-space specular
// anti-aliasing taken out of the shader).
// The page loads the GLB with GLTFLoader, resolves MSFT_lod itself (GLTFLoader ignores
// it) into a THREE.LOD through parser.getDependency('node', id), shows level `lod`, and
// sets window.rendered (or window.failed) when the frame is drawn. Prints {levels,
// material, ktx2} (what three.js made of the shown level's material, the texture slots
// the KTX2 files took) as one JSON line.
import { createServer } from "node:http";
import { readFile, writeFile } from "node:fs/promises";
import { dirname, join } from "node:path";
import { fileURLToPath } from "node:url";
import { createRequire } from "node:module";

const here = dirname(fileURLToPath(import.meta.url));
const require = createRequire(import.meta.url);
const { chromium } = require("playwright-core");
const [sceneFile, outFile] = process.argv.slice(2);
const scene = JSON.parse(await readFile(sceneFile, "utf8"));

const page = `<!doctype html><html><body style="margin:0">
<script type="importmap">{"imports": {"three": "/three/build/three.module.js", "three/addons/": "/three/examples/jsm/"}}</script>
<script type="module">
import * as THREE from "three";
import { GLTFLoader } from "three/addons/loaders/GLTFLoader.js";
import { KTX2Loader } from "three/addons/loaders/KTX2Loader.js";
const s = ${JSON.stringify(scene)};
// The shown level's textures replaced by the KTX2 files (texture name -> file), each with
// its own MIP levels, sampled as GLTFLoader samples the GLB's (trilinear, clamped).
async function useKtx2(node, renderer, files) {
  const loader = new KTX2Loader().detectSupport(renderer);
  const slots = { map: "base_color", normalMap: "normal", roughnessMap: "occlusion_roughness_metallic",
                  metalnessMap: "occlusion_roughness_metallic", aoMap: "occlusion_roughness_metallic",
                  anisotropyMap: "anisotropy" };
  const textures = {};
  for (const name of Object.keys(files)) {
    const t = await loader.loadAsync("/ktx2/" + name);
    t.minFilter = THREE.LinearMipmapLinearFilter;
    t.magFilter = THREE.LinearFilter;
    t.wrapS = t.wrapT = THREE.ClampToEdgeWrapping;
    t.flipY = false;
    t.needsUpdate = true;
    textures[name] = t;
  }
  window.ktx2 = [];
  node.traverse((o) => {
    if (!o.isMesh) return;
    for (const [slot, name] of Object.entries(slots))
      if (o.material[slot] && textures[name]) {
        o.material[slot] = textures[name];
        window.ktx2.push(slot);
      }
    o.material.needsUpdate = true;
  });
}

try {
  const renderer = new THREE.WebGLRenderer({ antialias: false, preserveDrawingBuffer: true });
  renderer.setPixelRatio(1);
  renderer.setSize(s.width, s.height);
  renderer.outputColorSpace = THREE.SRGBColorSpace;
  renderer.toneMapping = THREE.NoToneMapping;
  renderer.setClearColor(0x000000, 1);
  document.body.appendChild(renderer.domElement);
  const camera = new THREE.PerspectiveCamera(30, 1, 0.001 * s.distance, 100 * s.distance);
  camera.setViewOffset(s.frame, s.frame, s.x0, s.y0, s.width, s.height);
  camera.position.fromArray(s.eye);
  camera.up.fromArray(s.up);
  camera.lookAt(new THREE.Vector3().fromArray(s.eye).add(new THREE.Vector3().fromArray(s.forward)));
  const world = new THREE.Scene();
  const light = new THREE.DirectionalLight(0xffffff, 1.0);
  light.position.fromArray(s.light);
  world.add(light);
  const gltf = await new GLTFLoader().loadAsync("/model.glb");
  const json = gltf.parser.json;
  const root = json.scenes[json.scene ?? 0].nodes[0];
  const ids = json.nodes[root].extensions?.MSFT_lod?.ids ?? [];
  const lod = new THREE.LOD();
  const levels = [await gltf.parser.getDependency("node", root)];
  for (const id of ids) levels.push(await gltf.parser.getDependency("node", id));
  levels.forEach((node, i) => lod.addLevel(node, i));
  window.levels = levels.length;
  world.add(levels[s.lod]);
  if (s.ktx2) await useKtx2(levels[s.lod], renderer, s.ktx2);
  if (s.no_geometry_roughness)  // three.js's screen-space specular anti-aliasing off (a diagnosis)
    levels[s.lod].traverse((o) => {
      if (o.isMesh) o.material.onBeforeCompile = (shader) => {
        shader.fragmentShader = shader.fragmentShader.replace("#include <lights_physical_fragment>",
          THREE.ShaderChunk.lights_physical_fragment.replace("material.roughness += geometryRoughness;", ""));
      };
    });
  // What three.js made of the shown level's material (the test checks the anisotropy).
  window.material = {};
  levels[s.lod].traverse((o) => {
    if (!o.isMesh) return;
    window.material = { type: o.material.type, anisotropy: o.material.anisotropy ?? 0,
                        anisotropyMap: !!o.material.anisotropyMap, roughnessMap: !!o.material.roughnessMap,
                        normalMap: !!o.material.normalMap };
  });
  renderer.render(world, camera);
  window.rendered = true;
} catch (e) {
  window.failed = String(e && e.stack || e);
}
</script></body></html>`;

const server = createServer(async (req, res) => {
  try {
    const url = decodeURIComponent(req.url.split("?")[0]);
    let body, type = "application/octet-stream";
    if (url === "/favicon.ico") { res.writeHead(204); res.end(); return; }
    if (url === "/") body = page, type = "text/html";
    else if (url === "/model.glb") body = await readFile(scene.glb), type = "model/gltf-binary";
    else if (url.startsWith("/ktx2/") && scene.ktx2?.[url.slice(6)]) body = await readFile(scene.ktx2[url.slice(6)]), type = "image/ktx2";
    else if (url.startsWith("/three/") && !url.includes("..")) body = await readFile(join(here, "node_modules", url)), type = "text/javascript";
    else throw new Error("not found");
    res.writeHead(200, { "content-type": type });
    res.end(body);
  } catch {
    res.writeHead(404);
    res.end();
  }
});
await new Promise((ok) => server.listen(0, "127.0.0.1", ok));
const browser = await chromium.launch({
  executablePath: process.env.APLOD_CHROMIUM || "/usr/bin/chromium",
  args: ["--no-sandbox", "--enable-unsafe-swiftshader", "--use-angle=swiftshader", "--disable-dev-shm-usage",
         "--disable-gpu-sandbox", "--no-first-run", "--disable-background-networking", "--disable-component-update",
         "--disable-sync"],
});
let status = 0;
try {
  const tab = await browser.newPage({ viewport: { width: scene.width, height: scene.height } });
  tab.on("console", (m) => { if (m.type() === "error") console.error("page:", m.text()); });
  await tab.goto(`http://127.0.0.1:${server.address().port}/`);
  await tab.waitForFunction(() => window.rendered || window.failed, null, { timeout: 120000 });
  const failed = await tab.evaluate(() => window.failed);
  if (failed) throw new Error(failed);
  const levels = await tab.evaluate(() => window.levels);
  const material = await tab.evaluate(() => window.material);
  const ktx2 = await tab.evaluate(() => window.ktx2 ?? []);
  const png = await tab.evaluate(() => document.querySelector("canvas").toDataURL("image/png"));
  await writeFile(outFile, Buffer.from(png.split(",")[1], "base64"));
  console.log(JSON.stringify({ levels, material, ktx2 }));
} catch (e) {
  console.error(String(e && e.stack || e));
  status = 1;
} finally {
  await browser.close();
  server.close();
}
process.exit(status);
