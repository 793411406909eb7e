#!/usr/bin/env python3
"""Writes the seed corpora of tests/fuzz/corpus/ (small, made-up inputs of each
format; nothing copied from a real model). Deterministic: rerunning it gives the
same files. Needs only python3; run from anywhere:
    python3 tests/fuzz/make_seeds.py
Inputs the fuzzers found are kept beside the seeds as regression-*."""
import base64
import json
import math
import os
import struct
import zlib

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "corpus")


def put(target, name, data):
    d = os.path.join(ROOT, target)
    os.makedirs(d, exist_ok=True)
    if isinstance(data, str):
        data = data.encode()
    with open(os.path.join(d, name), "wb") as f:
        f.write(data)


# ---- box files -------------------------------------------------------------
def box_seeds():
    put("fuzz_box_file", "otb", "".join(f"{198 + i},{214 - i},34,81\n" for i in range(8)))
    put("fuzz_box_file", "tabs_crlf", "23\t88\t66\t55\r\n24\t87\t66\t55\r\n")
    put("fuzz_box_file", "spaces_decimals", "  1.5 2.25 3e1 4.0E+1 \n-3 -4 10 10\n\n")
    put("fuzz_box_file", "vot_polygon", "10,20,30,10,40,30,20,40\n1.5,2.5,11.5,2.5,11.5,7.5,1.5,7.5\n")
    put("fuzz_box_file", "results_nan", "1,2,3,4\nNaN,NaN,NaN,NaN\nnan;nan;nan;nan\n")
    put("fuzz_box_file", "bom", b"\xef\xbb\xbf160,120,20,30\n161,121,20,30\n")


# ---- sequence metadata -----------------------------------------------------
def meta_seeds():
    put("fuzz_otb_meta", "range", json.dumps({"startFrame": 1, "endFrame": 5, "gt_skip": 0,
                                              "attributes": ["IV", "SV", "OCC"]}))
    put("fuzz_otb_meta", "cut", json.dumps({"startFrame": 2, "endFrame": 4, "gt_skip": 1,
                                            "attributes": "IV, SV OCC"}))
    put("fuzz_otb_meta", "float_frames", '{"startFrame": 1.0, "endFrame": 3e0}')
    put("fuzz_otb_meta", "attrs_txt", "\n--attrs--\nIV, SV\nOCC\tDEF\n")
    put("fuzz_toolkit_annotations", "two", json.dumps({
        "A": {"startFrame": 1, "endFrame": 4, "attributes": ["IV", "SV"]},
        "B": {"gt_skip": 1, "attributes": "OCC FM"}}))
    put("fuzz_toolkit_annotations", "with_gt", json.dumps({"A": {"startFrame": 3, "endFrame": 5}}) +
        "\n--A--\n1,1,10,10\n2,2,10,10\n3,3,10,10\n4,4,10,10\n5,5,10,10\n6,6,10,10\n")


# ---- tfjs --------------------------------------------------------------------
def b64(s):
    return base64.b64encode(s.encode()).decode()


def tfjs_model(nodes, weights):
    """weights: list of (name, shape, dtype, stored, values, quant) -> (json, shard bytes)"""
    manifest, shard = [], b""
    for name, shape, dtype, stored, values, quant in weights:
        entry = {"name": name, "shape": shape, "dtype": dtype}
        if stored == "float32":
            shard += struct.pack(f"<{len(values)}f", *values)
        elif stored == "int32":
            shard += struct.pack(f"<{len(values)}i", *values)
        elif stored == "float16":
            shard += struct.pack(f"<{len(values)}e", *values)
        elif stored in ("uint8", "uint16"):
            scale, lo = quant
            fmt = "B" if stored == "uint8" else "H"
            shard += struct.pack(f"<{len(values)}{fmt}", *[max(0, round((v - lo) / scale)) for v in values])
            entry["quantization"] = {"dtype": stored, "scale": scale, "min": lo}
        if stored == "float16":
            entry["quantization"] = {"dtype": "float16"}
        manifest.append(entry)
        nodes.insert(0, {"name": name, "op": "Const", "attr": {"dtype": {"type": "DT_FLOAT"}}})
    model = {"format": "graph-model", "generatedBy": "ilnet make_seeds.py",
             "modelTopology": {"node": nodes, "versions": {"producer": 1}},
             "weightsManifest": [{"paths": ["weights.bin"], "weights": manifest}]}
    return json.dumps(model, separators=(",", ":")), shard


def ramp(n, k=0.01):
    return [((i * 7) % 13 - 6) * k for i in range(n)]


def window_attrs(strides, padding):
    return {"strides": {"list": {"i": [str(s) for s in strides]}}, "padding": {"s": b64(padding)},
            "data_format": {"s": b64("NHWC")}, "dilations": {"list": {"i": ["1", "1", "1", "1"]}}}


def tfjs_seeds():
    fused = lambda ops: {"fused_ops": {"list": {"s": [b64(o) for o in ops]}}}
    nodes = [
        {"name": "input", "op": "Placeholder", "attr": {"shape": {"shape": {"dim": [{"size": "-1"}] * 4}}}},
        {"name": "net/conv1", "op": "_FusedConv2D", "input": ["input", "w1", "b1"],
         "attr": {**window_attrs([1, 2, 2, 1], "SAME"), **fused(["BiasAdd", "Relu"])}},
        {"name": "net/dw", "op": "FusedDepthwiseConv2dNative", "input": ["net/conv1", "dw", "dwb"],
         "attr": {**window_attrs([1, 1, 1, 1], "SAME"), **fused(["BiasAdd"])}},
        {"name": "net/add3", "op": "AddV2", "input": ["net/dw", "three"]},
        {"name": "net/relu6", "op": "Relu6", "input": ["net/add3"]},
        {"name": "net/mul6", "op": "Mul", "input": ["net/dw", "sixth"]},
        {"name": "net/hswish", "op": "Mul", "input": ["net/mul6", "net/relu6"]},
        {"name": "net/pool", "op": "AvgPool", "input": ["net/hswish"],
         "attr": {"ksize": {"list": {"i": ["1", "2", "2", "1"]}}, **window_attrs([1, 2, 2, 1], "VALID")}},
        {"name": "net/res", "op": "AddV2", "input": ["net/pool", "net/pool"]},
        {"name": "net/mean", "op": "Mean", "input": ["net/res", "axes"]},
        {"name": "net/fc", "op": "MatMul", "input": ["net/mean", "fcw", "^net/pool"]},
        {"name": "net/out", "op": "Softmax", "input": ["net/fc"]},
    ]
    weights = [
        ("w1", [3, 3, 3, 4], "float32", "float32", ramp(108), None),
        ("b1", [4], "float32", "float32", [0.1, -0.1, 0.2, 0.0], None),
        ("dw", [3, 3, 4, 1], "float32", "uint8", ramp(36), (0.01, -0.06)),
        ("dwb", [4], "float32", "float16", [0.5, 0.25, -0.5, 1.0], None),
        ("three", [], "float32", "float32", [3.0], None),
        ("sixth", [], "float32", "float16", [1 / 6], None),
        ("axes", [2], "int32", "int32", [1, 2], None),
        ("fcw", [4, 5], "float32", "uint16", ramp(20), (0.001, -0.06)),
    ]
    model, shard = tfjs_model(nodes, weights)
    put("fuzz_tfjs", "mobile_block", model.encode() + b"\n--shard--\n" + shard)

    nodes = [
        {"name": "image", "op": "Placeholder"},
        {"name": "pre/sub", "op": "Sub", "input": ["image", "mean"]},
        {"name": "pre/div", "op": "RealDiv", "input": ["pre/sub", "std"]},
        {"name": "c/conv", "op": "Conv2D", "input": ["pre/div:0", "w"], "attr": window_attrs([1, 1, 1, 1], "VALID")},
        {"name": "c/relu", "op": "Relu", "input": ["c/conv"]},
        {"name": "c/id", "op": "Identity", "input": ["c/relu"]},
        {"name": "c/max", "op": "MaxPool", "input": ["c/id"],
         "attr": {"ksize": {"list": {"i": ["1", "3", "3", "1"]}}, **window_attrs([1, 2, 2, 1], "SAME")}},
        {"name": "c/out", "op": "Mul", "input": ["two", "c/max"]},
    ]
    weights = [
        ("mean", [], "float32", "float32", [127.5], None),
        ("std", [], "float32", "float32", [127.5], None),
        ("w", [2, 2, 3, 2], "float32", "float32", ramp(24), None),
        ("two", [], "float32", "float32", [2.0], None),
    ]
    model, shard = tfjs_model(nodes, weights)
    put("fuzz_tfjs", "plain_conv", model.encode() + b"\n--shard--\n" + shard)


def tfjs_regressions():
    """Inputs that crashed or misled the importer before its checks; each has a
    test in tests/test_models.cpp."""
    def put_model(name, nodes, weights, shard_extra=b""):
        model, shard = tfjs_model(nodes, weights)
        put("fuzz_tfjs", name, model.encode() + b"\n--shard--\n" + shard + shard_extra)

    inp = {"name": "input", "op": "Placeholder"}
    # A node without a name: a json::out_of_range escaped instead of an ilnet::Error.
    put("fuzz_tfjs", "regression-node-without-name",
        '{"modelTopology":{"node":[{"op":"Placeholder"}]},"weightsManifest":[]}\n--shard--\n')
    # Dimensions whose product wraps to 0: the weights were empty and the
    # conversion wrote far past them.
    put_model("regression-shape-product-wraps",
              [inp, {"name": "out", "op": "Conv2D", "input": ["input", "w"], "attr": window_attrs([1, 1, 1, 1], "VALID")}],
              [("w", [65536, 65536, 65536, 65536], "float32", "float32", [], None)])
    # A node that reads itself: unbounded recursion.
    put_model("regression-cycle", [inp, {"name": "out", "op": "Identity", "input": ["out"]}], [])
    # Stride 0: imported, then a division by zero when shapes were inferred.
    put_model("regression-stride-zero",
              [inp, {"name": "out", "op": "AvgPool", "input": ["input"],
                     "attr": {"ksize": {"list": {"i": ["1", "2", "2", "1"]}}, **window_attrs([1, 0, 0, 1], "VALID")}}],
              [])
    # A strides entry that is no number: std::invalid_argument from stoi.
    put_model("regression-stride-not-a-number",
              [inp, {"name": "out", "op": "AvgPool", "input": ["input"],
                     "attr": {"ksize": {"list": {"i": ["1", "2", "2", "1"]}},
                              "strides": {"list": {"i": ["1", "x", "1", "1"]}}, "padding": {"s": b64("VALID")}}}],
              [])
    # A quantization scale beyond float: the weights silently became infinite.
    put_model("regression-scale-beyond-float",
              [inp, {"name": "out", "op": "Conv2D", "input": ["input", "w"], "attr": window_attrs([1, 1, 1, 1], "VALID")}],
              [("w", [1, 1, 3, 1], "float32", "uint8", [1.0, 1.0, 1.0], (1.0, 1e300))])
    # A conv with fewer inputs than it needs: std::out_of_range from vector::at.
    put_model("regression-missing-input", [inp, {"name": "out", "op": "Conv2D", "input": ["input"]}], [])


# ---- TFLite: a tiny flatbuffer writer ----------------------------------------
class Table:
    def __init__(self, fields):
        self.fields = fields  # {field id: (kind, value)}


class Vec:
    def __init__(self, kind, items):
        self.kind, self.items = kind, items


class Str:
    def __init__(self, s):
        self.s = s.encode()


SCALAR = {"u8": "B", "i8": "b", "u16": "H", "i32": "i", "u32": "I", "f32": "f", "i64": "q"}


class Writer:
    """Lays objects out front to back: every offset points forward, as the
    reader requires (uoffset_t is unsigned)."""

    def __init__(self):
        self.buf = bytearray()

    def align(self, n):
        while len(self.buf) % n:
            self.buf += b"\0"

    def patch(self, at, target):
        struct.pack_into("<I", self.buf, at, target - at)

    def write(self, obj):
        if isinstance(obj, Str):
            self.align(4)
            pos = len(self.buf)
            self.buf += struct.pack("<I", len(obj.s)) + obj.s + b"\0"
            return pos
        if isinstance(obj, Vec):
            self.align(8)
            pos = len(self.buf)
            self.buf += struct.pack("<I", len(obj.items))
            if obj.kind == "obj":
                slots = []
                for _ in obj.items:
                    slots.append(len(self.buf))
                    self.buf += b"\0\0\0\0"
                for slot, item in zip(slots, obj.items):
                    self.patch(slot, self.write(item))
            else:
                for v in obj.items:
                    self.buf += struct.pack("<" + SCALAR[obj.kind], v)
            return pos
        # a table: vtable, then the table
        self.align(4)
        n = max(obj.fields) + 1 if obj.fields else 0
        layout, size = {}, 4
        for fid in sorted(obj.fields):
            kind, _ = obj.fields[fid]
            width = 4 if kind == "obj" else struct.calcsize(SCALAR[kind])
            while size % width:
                size += 1
            layout[fid] = size
            size += width
        vt = len(self.buf)
        vtable = struct.pack("<HH", 4 + 2 * n, size) + b"".join(
            struct.pack("<H", layout.get(i, 0)) for i in range(n))
        self.buf += vtable
        self.align(4)
        pos = len(self.buf)
        body = bytearray(size)
        struct.pack_into("<i", body, 0, pos - vt)
        for fid, (kind, v) in obj.fields.items():
            if kind != "obj":
                struct.pack_into("<" + SCALAR[kind], body, layout[fid], v)
        self.buf += body
        for fid, (kind, v) in sorted(obj.fields.items()):
            if kind == "obj":
                self.patch(pos + layout[fid], self.write(v))
        return pos

    def finish(self, root):
        self.buf += b"\0\0\0\0TFL3"
        self.patch(0, self.write(root))
        return bytes(self.buf)


def tensor(shape, ttype, buffer, name, scale=None, zero=None):
    f = {0: ("obj", Vec("i32", shape)), 1: ("i8", ttype), 2: ("u32", buffer), 3: ("obj", Str(name))}
    if scale is not None:
        f[4] = ("obj", Table({2: ("obj", Vec("f32", scale)), 3: ("obj", Vec("i64", zero))}))
    return Table(f)


def buffer(data=None):
    return Table({} if data is None else {0: ("obj", Vec("u8", list(data)))})


def op(index, ins, outs, options=None):
    f = {0: ("u32", index), 1: ("obj", Vec("i32", ins)), 2: ("obj", Vec("i32", outs))}
    if options is not None:
        f[4] = ("obj", options)
    return Table(f)


def tflite_model(ops_codes, tensors, inputs, outputs, operators, buffers):
    codes = [Table({0: ("i8", min(c, 127)), 3: ("i32", c), 2: ("i32", 1)}) for c in ops_codes]
    sg = Table({0: ("obj", Vec("obj", tensors)), 1: ("obj", Vec("i32", inputs)), 2: ("obj", Vec("i32", outputs)),
                3: ("obj", Vec("obj", operators)), 4: ("obj", Str("main"))})
    model = Table({0: ("u32", 3), 1: ("obj", Vec("obj", codes)), 2: ("obj", Vec("obj", [sg])),
                   3: ("obj", Str("ilnet fuzz seed")), 4: ("obj", Vec("obj", buffers))})
    return Writer().finish(model)


def tflite_seeds(variant=None):
    """The seeds, or with `variant` one broken copy of the first (a regression)."""
    U8, I32, F32 = 3, 2, 0
    q = lambda n: bytes((i * 37 + 11) % 256 for i in range(n))
    i32 = lambda vals: struct.pack(f"<{len(vals)}i", *vals)
    f32 = lambda vals: struct.pack(f"<{len(vals)}f", *vals)
    # input 1x8x8x3 -> conv 3x3/2 (4) relu6 -> depthwise 3x3 relu -> avgpool 4x4 -> fc (2) -> softmax "out"
    tensors = [
        tensor([1, 8, 8, 3], U8, 0, "input", [0.0078125], [128]),
        tensor([4, 3, 3, 3], U8, 1, "net/conv/weights", [0.02], [120]),
        tensor([4], I32, 2, "net/conv/bias", [0.0001], [0]),
        tensor([1, 4, 4, 4], U8, 0, "net/conv;net/relu6", [0.0235], [0]),
        tensor([1, 3, 3, 4], U8, 3, "net/dw/weights", [0.03], [127]),
        tensor([4], I32, 4, "net/dw/bias", [0.0007], [0]),
        tensor([1, 4, 4, 4], U8, 0, "net/dw", [0.02], [0]),
        tensor([1, 1, 1, 4], U8, 0, "net/pool", [0.02], [0]),
        tensor([2, 4], F32, 5, "net/fc/weights"),
        tensor([1, 2], F32, 0, "net/fc"),
        tensor([1, 2], F32, 0, "net/out"),
    ]
    conv_opts = Table({0: ("i8", 0), 1: ("i32", 2), 2: ("i32", 2), 3: ("i8", 3)})
    dw_opts = Table({0: ("i8", 0), 1: ("i32", 1), 2: ("i32", 1), 3: ("i32", 1), 4: ("i8", 1)})
    pool_opts = Table({0: ("i8", 1), 1: ("i32", 2), 2: ("i32", 2), 3: ("i32", 4), 4: ("i32", 4)})
    fc_opts = Table({0: ("i8", 0)})
    operators = [
        op(0, [0, 1, 2], [3], conv_opts),
        op(1, [3, 4, 5], [6], dw_opts),
        op(2, [6], [7], pool_opts),
        op(3, [7, 8, -1], [9], fc_opts),
        op(4, [9], [10]),
    ]
    buffers = [buffer(), buffer(q(108)), buffer(i32([100, -200, 300, 0])), buffer(q(36)),
               buffer(i32([10, 20, -30, 40])), buffer(f32([0.5, -0.25, 0.125, 1.0, -1.0, 0.75, 0.5, 0.25]))]
    if variant == "input-without-shape":  # shape.back() of an empty shape
        tensors[0] = tensor([], U8, 0, "input", [0.0078125], [128])
    elif variant == "conv-weights-3d":  # std::out_of_range from shape.at(3)
        tensors[1] = tensor([4, 3, 9], U8, 1, "net/conv/weights", [0.02], [120])
    elif variant == "tensor-index":  # std::out_of_range from tensors.at(99)
        operators[4] = op(4, [9], [99])
    elif variant == "pool-stride-zero":  # imported, then a division by zero
        operators[2] = op(2, [6], [7], Table({0: ("i8", 1), 1: ("i32", 0), 2: ("i32", 0), 3: ("i32", 2), 4: ("i32", 2)}))
    elif variant == "negative-dims":  # 4 x -1 x -1 x 3 wraps to the size of the data: a conv with -1 rows
        tensors[1] = tensor([4, -1, -1, 27], U8, 1, "net/conv/weights", [0.02], [120])
    if variant:
        put("fuzz_tflite", f"regression-{variant}.tflite",
            tflite_model([3, 4, 1, 9, 25], tensors, [0], [10], operators, buffers))
        return
    put("fuzz_tflite", "mobile_block.tflite", tflite_model([3, 4, 1, 9, 25], tensors, [0], [10], operators, buffers))

    # float32 input, max pool, relu, add, reshape: the other operators
    tensors = [
        tensor([1, 6, 6, 2], F32, 0, "x"),
        tensor([1, 3, 3, 2], F32, 0, "pooled"),
        tensor([1, 3, 3, 2], F32, 0, "relu"),
        tensor([1, 3, 3, 2], F32, 0, "sum"),
        tensor([1, 18], F32, 0, "out/reshape"),
        tensor([2], I32, 1, "shape"),
    ]
    pool_opts = Table({0: ("i8", 0), 1: ("i32", 2), 2: ("i32", 2), 3: ("i32", 3), 4: ("i32", 3)})
    operators = [op(0, [0], [1], pool_opts), op(1, [1], [2]), op(2, [2, 1], [3]), op(3, [3, 5], [4])]
    buffers = [buffer(), buffer(i32([1, 18]))]
    put("fuzz_tflite", "pool_add.tflite", tflite_model([17, 19, 0, 22], tensors, [0], [4], operators, buffers))


# ---- MATLAB level 5 .mat -----------------------------------------------------
MI = {"int8": 1, "uint8": 2, "int32": 5, "uint32": 6, "single": 7, "double": 9, "matrix": 14, "compressed": 15,
      "utf8": 16}
MX = {"cell": 1, "struct": 2, "char": 4, "double": 6, "single": 7}


def element(mi, payload):
    if len(payload) <= 4 and mi != MI["matrix"]:
        return struct.pack("<HH", MI_T(mi), len(payload)) + payload.ljust(4, b"\0")
    pad = (-len(payload)) % 8
    return struct.pack("<II", MI_T(mi), len(payload)) + payload + b"\0" * pad


def MI_T(mi):
    return mi


def matrix(mx, dims, name, body):
    flags = element(MI["uint32"], struct.pack("<II", mx, 0))
    d = element(MI["int32"], struct.pack(f"<{len(dims)}i", *dims))
    n = element(MI["int8"], name.encode())
    return element(MI["matrix"], flags + d + n + body)


def char(s, name=""):
    return matrix(MX["char"], [1, len(s)], name, element(MI["utf8"], s.encode()))


def single(dims, values, name=""):
    return matrix(MX["single"], dims, name, element(MI["single"], struct.pack(f"<{len(values)}f", *values)))


def double(dims, values, name=""):
    return matrix(MX["double"], dims, name, element(MI["double"], struct.pack(f"<{len(values)}d", *values)))


def cell(items, name=""):
    return matrix(MX["cell"], [1, len(items)], name, b"".join(items))


def struct_(fields, name=""):
    width = 32
    names = b"".join(k.encode().ljust(width, b"\0") for k in fields)
    body = element(MI["int32"], struct.pack("<i", width)) + element(MI["int8"], names)
    return matrix(MX["struct"], [1, 1], name, body + b"".join(fields.values()))


def mat_file(variables, compress=False):
    text = b"MATLAB 5.0 MAT-file, Platform: GLNXA64, Created on: Thu Jan  1 00:00:00 1970 (ilnet fuzz seed)"
    header = text.ljust(116, b" ") + b"\0" * 8 + struct.pack("<H", 0x0100) + b"IM"
    body = b""
    for v in variables:
        body += struct.pack("<II", MI["compressed"], len(zlib.compress(v, 9))) + zlib.compress(v, 9) if compress else v
    return header + body


def conv_layer(name, k, cin, cout, old_style=False, fill=None):
    n = k * k * cin * cout
    w = single([k, k, cin, cout], [0.0] * n if fill is None else [fill(i) for i in range(n)])
    b = single([1, cout], [0.01 * i for i in range(cout)])
    if old_style:
        return struct_({"name": char(name), "type": char("conv"), "filters": w, "biases": b})
    return struct_({"name": char(name), "type": char("conv"), "weights": cell([w, b]), "stride": double([1, 2], [1, 1])})


def mat_seeds():
    relu = struct_({"name": char("relu1"), "type": char("relu")})
    # Right layer order, wrong (tiny) sizes: reaches the size checks.
    small = cell([conv_layer("conv1", 2, 3, 2), relu, conv_layer("conv2", 1, 2, 2), conv_layer("conv3", 1, 2, 2)],
                 "layers")
    put("fuzz_matconvnet", "small_layers.mat", mat_file([small]))
    put("fuzz_matconvnet", "small_layers_compressed.mat", mat_file([double([1, 1], [1.0], "meta"), small], True))
    old = cell([conv_layer("conv1", 7, 3, 96, True, lambda i: (i % 7) * 0.01), relu], "layers")
    put("fuzz_matconvnet", "old_style_filters.mat", mat_file([old], True))
    # The real geometry with zero weights compresses to a few KB: the success path.
    full = cell([conv_layer("conv1", 7, 3, 96), relu, conv_layer("conv2", 5, 96, 256), relu,
                 conv_layer("conv3", 3, 256, 512)], "layers")
    put("fuzz_matconvnet", "vggm_zero_weights.mat", mat_file([full], True))


def mat_regressions():
    """Files that got past the reader or made libmatio ask for gigabytes; each
    has a test in tests/test_models.cpp (found-* are the fuzzer's own finds)."""
    relu = struct_({"name": char("relu1"), "type": char("relu")})
    # 100000 x 100000 singles declared, one stored: libmatio allocated 40 GB.
    huge = struct_({"name": char("conv1"), "type": char("conv"),
                    "weights": cell([single([100000, 100000], [1.0]), single([1, 1], [0.0])])})
    put("fuzz_matconvnet", "regression-huge-dims.mat", mat_file([cell([huge, relu], "layers")]))
    # Doubles beyond float range: silently infinite weights.
    n = 7 * 7 * 3 * 96
    big = struct_({"name": char("conv1"), "type": char("conv"),
                   "weights": cell([double([7, 7, 3, 96], [1e300] * n), double([1, 96], [0.0] * 96)])})
    put("fuzz_matconvnet", "regression-double-beyond-float.mat",
        mat_file([cell([big, relu, conv_layer("conv2", 1, 1, 1), conv_layer("conv3", 1, 1, 1)], "layers")], True))


if __name__ == "__main__":
    box_seeds()
    meta_seeds()
    tfjs_seeds()
    tfjs_regressions()
    tflite_seeds()
    for v in ("input-without-shape", "conv-weights-3d", "tensor-index", "pool-stride-zero", "negative-dims"):
        tflite_seeds(v)
    mat_seeds()
    mat_regressions()
    for target in sorted(os.listdir(ROOT)):
        files = os.listdir(os.path.join(ROOT, target))
        size = sum(os.path.getsize(os.path.join(ROOT, target, f)) for f in files)
        print(f"{target}: {len(files)} files, {size} bytes")
