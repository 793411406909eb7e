// Turns a tfjs graph model shipped as JS modules (nsfwjs: model.min.js exports
// the topology and weights manifest, group1-shardNofM.min.js export base64
// strings of the weight shards) into a standard tfjs model folder:
// model.json + the binary shards named as the manifest names them.
//
//   node scripts/tfjs_unwrap.js SRC_DIR OUT_DIR
'use strict';
const fs = require('fs');
const path = require('path');

const [src, out] = process.argv.slice(2);
if (!src || !out) {
  console.error('usage: node tfjs_unwrap.js SRC_DIR OUT_DIR');
  process.exit(2);
}
const model = require(path.resolve(src, 'model.min.js'));
if (!model || !model.modelTopology || !model.weightsManifest) {
  console.error(`${src}/model.min.js: not a tfjs graph model module`);
  process.exit(1);
}
fs.mkdirSync(out, { recursive: true });
for (const group of model.weightsManifest) {
  for (const shard of group.paths) {
    const text = require(path.resolve(src, `${shard}.min.js`));
    if (typeof text !== 'string') {
      console.error(`${src}/${shard}.min.js: does not export a base64 string`);
      process.exit(1);
    }
    fs.writeFileSync(path.join(out, shard), Buffer.from(text, 'base64'));
  }
}
fs.writeFileSync(path.join(out, 'model.json'), JSON.stringify(model));
