#!/usr/bin/env python3
"""Folds a TFLite model's float16 weights to float32 in place of their DEQUANTIZE operators.

Arm NN 20.08 (Debian's) wants constant float32 weights and refuses MediaPipe's files, whose
weights are float16 constants expanded by DEQUANTIZE. This edits the flatbuffer without a
schema: each fp16 constant becomes a float32 constant (its data appended to the file, its
buffer pointed there, its type set), every operator that read the DEQUANTIZE's output reads
that constant instead, and the DEQUANTIZE operators leave the subgraph's operator list. Field
ids as in tensorflow/lite/schema/schema.fbs. Usage: fold_fp16.py IN.tflite OUT.tflite
"""
import struct
import sys

DEQUANTIZE, FLOAT32, FLOAT16 = 6, 0, 1


def main(src, dst):
    buf = bytearray(open(src, "rb").read())
    u32 = lambda o: struct.unpack_from("<I", buf, o)[0]
    i32 = lambda o: struct.unpack_from("<i", buf, o)[0]
    u16 = lambda o: struct.unpack_from("<H", buf, o)[0]

    def field(table, i):
        """Position of field i of the table at `table`, or None if absent."""
        vt = table - i32(table)
        off = 4 + 2 * i
        if off >= u16(vt):
            return None
        fo = u16(vt + off)
        return table + fo if fo else None

    def target(pos):
        return pos + u32(pos)

    def vector(table, i):
        """(length, position of the first element) of a vector field."""
        f = field(table, i)
        if f is None:
            return 0, None
        v = target(f)
        return u32(v), v + 4

    def tables(table, i):
        n, e = vector(table, i)
        return [target(e + 4 * k) for k in range(n)]

    model = u32(0)
    codes = []
    for c in tables(model, 1):
        f0, f3 = field(c, 0), field(c, 3)
        codes.append(max(struct.unpack_from("<b", buf, f0)[0] if f0 else 0, i32(f3) if f3 else 0))
    graph = tables(model, 2)[0]
    buffers = tables(model, 4)
    tensors = tables(graph, 0)
    ops = tables(graph, 3)

    replace = {}  # DEQUANTIZE output tensor -> its (now float32) input tensor
    kept = []
    for op in ops:
        opcode = u32(field(op, 0)) if field(op, 0) else 0
        n_in, ins = vector(op, 1)
        n_out, outs = vector(op, 2)
        if codes[opcode] != DEQUANTIZE:
            kept.append(op)
            continue
        a, b = i32(ins), i32(outs)
        t = tensors[a]
        type_pos = field(t, 1)
        assert type_pos is not None and buf[type_pos] == FLOAT16, "DEQUANTIZE of a non-fp16 tensor"
        buffer = buffers[u32(field(t, 2))]
        n, data = vector(buffer, 0)
        halves = struct.unpack_from("<%de" % (n // 2), buf, data)
        floats = struct.pack("<%df" % len(halves), *halves)
        while len(buf) % 16 != 12:  # the data after the 4-byte length lands 16-aligned
            buf.append(0)
        at = len(buf)
        buf += struct.pack("<I", len(floats)) + floats
        data_field = field(buffer, 0)
        struct.pack_into("<I", buf, data_field, at - data_field)
        buf[type_pos] = FLOAT32
        replace[b] = a
    for op in kept:
        n, e = vector(op, 1)
        for k in range(n):
            t = i32(e + 4 * k)
            if t in replace:
                struct.pack_into("<i", buf, e + 4 * k, replace[t])
    n, e = vector(graph, 3)
    struct.pack_into("<I", buf, e - 4, len(kept))
    for k, op in enumerate(kept):
        struct.pack_into("<I", buf, e + 4 * k, op - (e + 4 * k))
    open(dst, "wb").write(buf)
    print(f"{src}: {len(replace)} DEQUANTIZE folded, {len(kept)} operators left -> {dst}")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
