// Independent reference for imported tfjs models: runs a graph model with
// TensorFlow.js's pure-JS CPU backend.
//
//   node tfjs_reference.js MODEL_JSON INPUT_BIN N H W C OUT_PREFIX NODE [NODE...]
//
// INPUT_BIN holds N*H*W*C float32 (NHWC). For each NODE (a graph node name,
// matched by suffix), writes OUT_PREFIX<i>.bin (float32) and prints one line
// of JSON per output: {"node": ..., "shape": [...]}.
'use strict';
const fs = require('fs');
const path = require('path');
const tf = require('@tensorflow/tfjs');

async function main() {
  const [modelJson, inputBin, n, h, w, c, outPrefix, ...wanted] = process.argv.slice(2);
  if (!wanted.length) {
    console.error('usage: node tfjs_reference.js MODEL_JSON INPUT_BIN N H W C OUT_PREFIX NODE...');
    process.exit(2);
  }
  await tf.setBackend('cpu');
  const model = JSON.parse(fs.readFileSync(modelJson, 'utf8'));
  const dir = path.dirname(modelJson);
  // The trunks are fully convolutional: let the input take any size (the
  // CenterNet graph pins it to 512x512).
  for (const node of model.modelTopology.node) {
    if (node.op === 'Placeholder' && node.attr && node.attr.shape) {
      node.attr.shape.shape = { dim: [{ size: '-1' }, { size: '-1' }, { size: '-1' }, { size: '3' }] };
    }
  }
  const specs = [];
  const chunks = [];
  for (const group of model.weightsManifest) {
    specs.push(...group.weights);
    for (const p of group.paths) chunks.push(fs.readFileSync(path.join(dir, p)));
  }
  const all = Buffer.concat(chunks);
  const weightData = all.buffer.slice(all.byteOffset, all.byteOffset + all.byteLength);
  const graph = await tf.loadGraphModel(tf.io.fromMemory({
    modelTopology: model.modelTopology, weightSpecs: specs, weightData,
    format: model.format, generatedBy: model.generatedBy, convertedBy: model.convertedBy,
  }));
  const names = model.modelTopology.node.map((x) => x.name);
  const outputs = wanted.map((suffix) => {
    const match = names.filter((x) => x === suffix || x.endsWith('/' + suffix));
    if (!match.length) throw new Error(`no node ending in ${suffix}`);
    return match[match.length - 1];
  });
  const raw = fs.readFileSync(inputBin);
  const data = new Float32Array(raw.buffer.slice(raw.byteOffset, raw.byteOffset + raw.byteLength));
  const input = tf.tensor4d(data, [+n, +h, +w, +c]);
  const inputName = model.modelTopology.node.find((x) => x.op === 'Placeholder').name;
  let results = graph.execute({ [inputName]: input }, outputs);
  if (!Array.isArray(results)) results = [results];
  results.forEach((t, i) => {
    fs.writeFileSync(`${outPrefix}${i}.bin`, Buffer.from(t.dataSync().buffer));
    console.log(JSON.stringify({ node: outputs[i], shape: t.shape }));
  });
}

main().catch((e) => {
  console.error(`tfjs_reference: ${e.message}`);
  process.exit(1);
});
