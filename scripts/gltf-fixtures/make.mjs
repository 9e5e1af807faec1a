// Builds the glTF test files in tests/fixtures/gltf/ with the pinned tools of package.json:
// glTF Transform writes every file, Google's Draco (draco3dgltf) and meshoptimizer compress them.
// Run through scripts/make-gltf-fixtures.sh; the output is committed, the tests need no npm.
// Every mesh is built here from numbers, so a test can say where each vertex must land.
import { writeFileSync, mkdirSync } from 'node:fs';
import { join } from 'node:path';
import { Document, NodeIO } from '@gltf-transform/core';
import {
  ALL_EXTENSIONS,
  EXTMeshGPUInstancing,
  KHRMaterialsClearcoat,
} from '@gltf-transform/extensions';
import { draco, meshopt, quantize } from '@gltf-transform/functions';
import draco3d from 'draco3dgltf';
import { MeshoptDecoder, MeshoptEncoder } from 'meshoptimizer';

const OUT = process.argv[2];
if (!OUT) throw new Error('usage: node make.mjs OUTDIR');
mkdirSync(OUT, { recursive: true });

await MeshoptEncoder.ready;
await MeshoptDecoder.ready;
const io = new NodeIO().registerExtensions(ALL_EXTENSIONS).registerDependencies({
  'draco3d.decoder': await draco3d.createDecoderModule(),
  'draco3d.encoder': await draco3d.createEncoderModule(),
  'meshopt.decoder': MeshoptDecoder,
  'meshopt.encoder': MeshoptEncoder,
});

function accessor(doc, buffer, type, array) {
  return doc.createAccessor().setType(type).setArray(array).setBuffer(buffer);
}

// A torus about +Y (ring radius 1, tube 0.4), SEG x RING quads, split into two primitives by
// segment: the first half "red", the second "blue". Each primitive has its own vertices, so the
// seam between them is welded by position on reading and becomes the material edges.
const SEG = 32;
const RING = 16;
function torusHalf(doc, buffer, material, first, count) {
  const pos = [];
  const nrm = [];
  for (let i = first; i <= first + count; i++) {
    const u = (2 * Math.PI * (i % SEG)) / SEG;
    for (let j = 0; j < RING; j++) {
      const v = (2 * Math.PI * j) / RING;
      const cx = Math.cos(u);
      const cz = Math.sin(u);
      const nx = Math.cos(v) * cx;
      const ny = Math.sin(v);
      const nz = Math.cos(v) * cz;
      pos.push(cx + 0.4 * nx, 0.4 * ny, cz + 0.4 * nz);
      nrm.push(nx, ny, nz);
    }
  }
  const idx = [];
  for (let i = 0; i < count; i++) {
    for (let j = 0; j < RING; j++) {
      const a = i * RING + j;
      const b = (i + 1) * RING + j;
      const c = (i + 1) * RING + ((j + 1) % RING);
      const d = i * RING + ((j + 1) % RING);
      idx.push(a, d, b, b, d, c); // counter-clockwise seen from outside
    }
  }
  return doc
    .createPrimitive()
    .setAttribute('POSITION', accessor(doc, buffer, 'VEC3', new Float32Array(pos)))
    .setAttribute('NORMAL', accessor(doc, buffer, 'VEC3', new Float32Array(nrm)))
    .setIndices(accessor(doc, buffer, 'SCALAR', new Uint16Array(idx)))
    .setMaterial(material);
}

function torusDocument() {
  const doc = new Document();
  const buffer = doc.createBuffer();
  const red = doc.createMaterial('red').setBaseColorFactor([0.8, 0.1, 0.1, 1]);
  const blue = doc.createMaterial('blue').setBaseColorFactor([0.1, 0.1, 0.8, 1]);
  const mesh = doc
    .createMesh('torus')
    .addPrimitive(torusHalf(doc, buffer, red, 0, SEG / 2))
    .addPrimitive(torusHalf(doc, buffer, blue, SEG / 2, SEG / 2));
  const node = doc.createNode('torus').setMesh(mesh);
  doc.createScene('scene').addChild(node);
  return doc;
}

// A unit cube (-0.5..0.5), 24 vertices (a face each), 12 triangles.
function cubeMesh(doc, buffer, material, name = 'cube') {
  const pos = [];
  const idx = [];
  const faces = [
    [0, 1], [0, -1], [1, 1], [1, -1], [2, 1], [2, -1],
  ];
  for (const [axis, sign] of faces) {
    const u = (axis + 1) % 3;
    const v = (axis + 2) % 3;
    const base = pos.length / 3;
    for (const [a, b] of [[-1, -1], [1, -1], [1, 1], [-1, 1]]) {
      const p = [0, 0, 0];
      p[axis] = 0.5 * sign;
      p[u] = 0.5 * a * sign;
      p[v] = 0.5 * b;
      pos.push(...p);
    }
    idx.push(base, base + 1, base + 2, base, base + 2, base + 3);
  }
  const prim = doc
    .createPrimitive()
    .setAttribute('POSITION', accessor(doc, buffer, 'VEC3', new Float32Array(pos)))
    .setIndices(accessor(doc, buffer, 'SCALAR', new Uint16Array(idx)));
  if (material) prim.setMaterial(material);
  return doc.createMesh(name).addPrimitive(prim);
}

async function glb(name, doc) {
  writeFileSync(join(OUT, name), await io.writeBinary(doc));
}

// A .gltf: JSON with its buffers as data URIs, or as the external files it names.
async function gltf(name, doc, { external = false, edit = (json) => json } = {}) {
  const { json, resources } = await io.writeJSON(doc, { format: 'gltf' });
  for (const buffer of json.buffers ?? []) {
    const bytes = resources[buffer.uri];
    if (external) {
      buffer.uri = name.replace(/\.gltf$/, '.bin');
      writeFileSync(join(OUT, buffer.uri), bytes);
    } else {
      buffer.uri = `data:application/octet-stream;base64,${Buffer.from(bytes).toString('base64')}`;
    }
  }
  writeFileSync(join(OUT, name), `${JSON.stringify(edit(json), null, 1)}\n`);
}

// 1. The plain twin and its compressed forms. Draco quantizes on one grid for the scene in the
//    first two; with its default, a grid a primitive ('mesh', the third), the seam between the
//    two halves is stored as two rows of points up to a grid step apart, not one.
await glb('torus-plain.glb', torusDocument());
{
  const doc = torusDocument();
  await doc.transform(draco({ method: 'edgebreaker', quantizationVolume: 'scene' }));
  await glb('torus-draco.glb', doc);
}
{
  const doc = torusDocument();
  await doc.transform(draco({ method: 'sequential', quantizationVolume: 'scene' }));
  await glb('torus-draco-sequential.glb', doc);
}
{
  const doc = torusDocument();
  await doc.transform(draco());
  await glb('torus-draco-per-primitive.glb', doc);
}
{
  const doc = torusDocument();
  await doc.transform(meshopt({ encoder: MeshoptEncoder, level: 'high' }));
  await glb('torus-meshopt.glb', doc);
}
{
  const doc = torusDocument();
  await doc.transform(quantize());
  await glb('torus-quantized.glb', doc);
}
await gltf('torus-data-uri.gltf', torusDocument());
await gltf('torus-external.gltf', torusDocument(), { external: true });

// 2. Nested nodes: the cube placed three times.
//    root "group": translation (10, 0, 0), scale 2
//      child "turned": translation (0, 3, 0), rotation 90° about +Z, scale (1, 3, 1): its long
//        axis turned from y to x  -> a box at (10, 6, 0), 6 along x, 2 along y and z
//      child "moved": a matrix (translation (0, 0, -4), scale (1, 1, 3))  -> at (10, 0, -8), 2x2x6
//    top-level "alone": no transform  -> at the origin, size 1
{
  const doc = new Document();
  const buffer = doc.createBuffer();
  const mesh = cubeMesh(doc, buffer, doc.createMaterial('grey'));
  const s = Math.SQRT1_2;
  const turned = doc.createNode('turned').setMesh(mesh).setRotation([0, 0, s, s]).setTranslation([0, 3, 0]).setScale([1, 3, 1]);
  const moved = doc.createNode('moved').setMesh(mesh);
  const group = doc.createNode('group').setTranslation([10, 0, 0]).setScale([2, 2, 2]);
  group.addChild(turned).addChild(moved);
  const alone = doc.createNode('alone').setMesh(mesh);
  doc.createScene('scene').addChild(group).addChild(alone);
  // glTF Transform writes TRS; the file's "moved" node is given as a column-major matrix.
  await gltf('nested-nodes.gltf', doc, {
    edit: (json) => {
      const node = json.nodes.find((n) => n.name === 'moved');
      node.matrix = [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 3, 0, 0, 0, -4, 1];
      return json;
    },
  });
}

// 3. Up along +Z: a square pyramid, base 2x2 at z = 0, apex at (0, 0, 3); 6 triangles.
{
  const doc = new Document();
  const buffer = doc.createBuffer();
  const pos = new Float32Array([-1, -1, 0, 1, -1, 0, 1, 1, 0, -1, 1, 0, 0, 0, 3]);
  const idx = new Uint16Array([0, 2, 1, 0, 3, 2, 0, 1, 4, 1, 2, 4, 2, 3, 4, 3, 0, 4]);
  const prim = doc
    .createPrimitive()
    .setAttribute('POSITION', accessor(doc, buffer, 'VEC3', pos))
    .setIndices(accessor(doc, buffer, 'SCALAR', idx));
  doc.createScene().addChild(doc.createNode('pyramid').setMesh(doc.createMesh('pyramid').addPrimitive(prim)));
  await glb('pyramid-z-up.glb', doc);
}

// 4. Extensions toonlab does not decode: one required (instancing changes where things are),
//    one only used (a clearcoat on the material, which a toon material has no use for).
{
  const doc = new Document();
  const buffer = doc.createBuffer();
  const mesh = cubeMesh(doc, buffer, doc.createMaterial('grey'));
  const instancing = doc.createExtension(EXTMeshGPUInstancing).setRequired(true);
  const batch = instancing
    .createInstancedMesh()
    .setAttribute('TRANSLATION', accessor(doc, buffer, 'VEC3', new Float32Array([0, 0, 0, 2, 0, 0])));
  const node = doc.createNode('instanced').setMesh(mesh).setExtension('EXT_mesh_gpu_instancing', batch);
  doc.createScene().addChild(node);
  await glb('cube-instancing-required.glb', doc);
}
{
  const doc = new Document();
  const buffer = doc.createBuffer();
  const material = doc.createMaterial('coated');
  const clearcoat = doc.createExtension(KHRMaterialsClearcoat);
  material.setExtension('KHR_materials_clearcoat', clearcoat.createClearcoat().setClearcoatFactor(1));
  doc.createScene().addChild(doc.createNode('cube').setMesh(cubeMesh(doc, buffer, material)));
  await glb('cube-clearcoat-used.glb', doc);
}

// 5. Morph targets and skins at rest pose.
//    A cube whose morph target moves every vertex by (0, 0, 1), default weight 0.5: at rest its
//    z runs from 0 to 1. A second cube skinned to one joint at (0, 5, 0) with an identity inverse
//    bind matrix, its own node at (100, 0, 0) (a skinned mesh's node transform does not count):
//    at rest it sits at (0, 5, 0).
{
  const doc = new Document();
  const buffer = doc.createBuffer();
  const morphed = cubeMesh(doc, buffer, null, 'morphed');
  const prim = morphed.listPrimitives()[0];
  const n = prim.getAttribute('POSITION').getCount();
  const delta = new Float32Array(3 * n);
  for (let i = 0; i < n; i++) delta[3 * i + 2] = 1;
  prim.addTarget(doc.createPrimitiveTarget().setAttribute('POSITION', accessor(doc, buffer, 'VEC3', delta)));
  morphed.setWeights([0.5]);
  const skinned = cubeMesh(doc, buffer, null, 'skinned');
  const sprim = skinned.listPrimitives()[0];
  const joints = new Uint8Array(4 * n);
  const weights = new Float32Array(4 * n);
  for (let i = 0; i < n; i++) weights[4 * i] = 1;
  sprim.setAttribute('JOINTS_0', accessor(doc, buffer, 'VEC4', joints));
  sprim.setAttribute('WEIGHTS_0', accessor(doc, buffer, 'VEC4', weights));
  const joint = doc.createNode('joint').setTranslation([0, 5, 0]);
  const ibm = new Float32Array([1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]);
  const skin = doc.createSkin('skin').addJoint(joint).setInverseBindMatrices(accessor(doc, buffer, 'MAT4', ibm));
  const skinNode = doc.createNode('skinned').setMesh(skinned).setSkin(skin).setTranslation([100, 0, 0]);
  doc.createScene().addChild(doc.createNode('morphed').setMesh(morphed)).addChild(joint).addChild(skinNode);
  await glb('morph-skin-rest.glb', doc);
}
console.log(`make.mjs: wrote the fixtures into ${OUT}`);
