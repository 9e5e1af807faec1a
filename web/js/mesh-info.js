// What an upload's answer (POST /api/meshes) says was read of the file, as one line for the page:
// triangles, materials, the glTF extensions decoded and ignored, and the size as the file places
// it (its bounding box before normalising to the unit sphere).

const size = (b) =>
  b.max.map((hi, i) => hi - b.min[i]).map((d) => Number(d.toPrecision(4)).toString()).join(" × ");

export function describeUpload(name, info) {
  const parts = [`${info.triangles.toLocaleString()} triangles`];
  const materials = info.materials || [];
  parts.push(materials.length === 1 ? "1 material" : `${materials.length} materials`);
  const ext = info.extensions || {};
  if (ext.decoded?.length) parts.push(`decoded ${ext.decoded.join(", ")}`);
  if (ext.ignored?.length) parts.push(`ignored ${ext.ignored.join(", ")}`);
  if (info.bounds) parts.push(`size ${size(info.bounds)} as the file places it`);
  return `${name}: ${parts.join(" · ")}`;
}
