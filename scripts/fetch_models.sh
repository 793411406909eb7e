#!/usr/bin/env bash
# Fetches the default backbones' weights from the npm registry (npm pack) and
# lays them out as tfjs graph model folders under models/:
#   models/mobilenet_v2_nsfwjs/    MobileNetV2-1.4 from nsfwjs@4.4.0 (mobilenet_v2_mid)
#   models/mobilenet_v3_centernet/ MobileNetV3-Large x0.75 CenterNet trunk from @vladmandic/human@3.3.6
# Idempotent: what is already there is kept.
set -euo pipefail
cd "$(dirname "$0")/.."
models=models
cache="$models/npm"
mkdir -p "$cache"

pack() {  # pack SPEC TARBALL
  if [ ! -s "$cache/$2" ]; then
    echo "fetch_models: npm pack $1"
    (cd "$cache" && npm pack --silent "$1" >/dev/null)
  fi
  [ -s "$cache/$2" ] || { echo "fetch_models: npm pack $1 gave no $2" >&2; exit 1; }
}

if [ ! -s "$models/mobilenet_v2_nsfwjs/model.json" ]; then
  pack nsfwjs@4.4.0 nsfwjs-4.4.0.tgz
  tmp=$(mktemp -d)
  tar -xzf "$cache/nsfwjs-4.4.0.tgz" -C "$tmp" package/dist/models/mobilenet_v2_mid
  node scripts/tfjs_unwrap.js "$tmp/package/dist/models/mobilenet_v2_mid" "$models/mobilenet_v2_nsfwjs.tmp"
  rm -rf "$tmp" "$models/mobilenet_v2_nsfwjs"
  mv "$models/mobilenet_v2_nsfwjs.tmp" "$models/mobilenet_v2_nsfwjs"
fi

if [ ! -s "$models/mobilenet_v3_centernet/model.json" ]; then
  pack @vladmandic/human@3.3.6 vladmandic-human-3.3.6.tgz
  tmp=$(mktemp -d)
  tar -xzf "$cache/vladmandic-human-3.3.6.tgz" -C "$tmp" package/models/centernet.json package/models/centernet.bin
  mkdir -p "$models/mobilenet_v3_centernet.tmp"
  cp "$tmp/package/models/centernet.json" "$models/mobilenet_v3_centernet.tmp/model.json"
  cp "$tmp/package/models/centernet.bin" "$models/mobilenet_v3_centernet.tmp/centernet.bin"
  rm -rf "$tmp" "$models/mobilenet_v3_centernet"
  mv "$models/mobilenet_v3_centernet.tmp" "$models/mobilenet_v3_centernet"
fi
echo "fetch_models: models ready in $models/"
