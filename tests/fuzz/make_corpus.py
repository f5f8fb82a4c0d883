#!/usr/bin/env python3
"""Writes the fuzzers' seed corpus (tests/fuzz/corpus/<reader>/), a few tiny
valid files per reader (the PLY ones: one tetrahedron), with Python's own struct and gzip/zlib so that they
share no code with vkiso's readers or the C++ tests' writers.

Every valid-* file holds the same 4 x 3 x 2 grid: sample (i, j, k) = i + 10 j +
100 k, spacing (0.5, 2, 3), origin (-1, 5, 7) (raw files: origin 0).
tests/io_corpus_test.cpp reads them all back. Run it again after a change:
    python3 tests/fuzz/make_corpus.py
"""
import gzip
import os
import struct
import zlib

HERE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "corpus")
NX, NY, NZ = 4, 3, 2
SPACING = (0.5, 2.0, 3.0)
ORIGIN = (-1.0, 5.0, 7.0)
VALUES = [i + 10 * j + 100 * k for k in range(NZ) for j in range(NY) for i in range(NX)]


def samples(fmt, endian="<"):
    return struct.pack(endian + fmt * len(VALUES), *VALUES)


def write(reader, name, data):
    with open(os.path.join(HERE, reader, name), "wb") as f:
        f.write(data)


def nifti1(endian, code, fmt):
    h = bytearray(352)
    struct.pack_into(endian + "i", h, 0, 348)
    struct.pack_into(endian + "8h", h, 40, 3, NX, NY, NZ, 1, 1, 1, 1)
    struct.pack_into(endian + "hh", h, 70, code, 8 * struct.calcsize(fmt))
    struct.pack_into(endian + "8f", h, 76, 1, *SPACING, 1, 1, 1, 1)
    struct.pack_into(endian + "f", h, 108, 352)
    struct.pack_into(endian + "hh", h, 252, 0, 2)  # qform_code 0, sform_code 2
    struct.pack_into(endian + "12f", h, 280, SPACING[0], 0, 0, ORIGIN[0], 0, SPACING[1], 0, ORIGIN[1],
                     0, 0, SPACING[2], ORIGIN[2])
    h[344:348] = b"n+1\0"
    return bytes(h) + samples(fmt, endian)


def nifti2(endian, code, fmt):
    h = bytearray(544)
    struct.pack_into(endian + "i", h, 0, 540)
    h[4:12] = b"n+2\0\r\n\x1a\n"
    struct.pack_into(endian + "hh", h, 12, code, 8 * struct.calcsize(fmt))
    struct.pack_into(endian + "8q", h, 16, 3, NX, NY, NZ, 1, 1, 1, 1)
    struct.pack_into(endian + "8d", h, 104, 1, *SPACING, 1, 1, 1, 1)
    struct.pack_into(endian + "q", h, 168, 544)
    struct.pack_into(endian + "ii", h, 344, 0, 2)
    struct.pack_into(endian + "12d", h, 400, SPACING[0], 0, 0, ORIGIN[0], 0, SPACING[1], 0, ORIGIN[1],
                     0, 0, SPACING[2], ORIGIN[2])
    return bytes(h) + samples(fmt, endian)


def main():
    write("nifti", "valid-i16-le.nii", nifti1("<", 4, "h"))
    write("nifti", "valid-u16-be.nii", nifti1(">", 512, "H"))
    write("nifti", "valid-f32-le.nii.gz", gzip.compress(nifti1("<", 16, "f"), mtime=0))
    write("nifti", "valid-f64-be-v2.nii", nifti2(">", 64, "d"))

    head = ("NRRD0004\ntype: {t}\ndimension: 3\nsizes: 4 3 2\nendian: {e}\nencoding: {enc}\n"
            "space: right-anterior-superior\nspace directions: (0.5,0,0) (0,2,0) (0,0,3)\n"
            "space origin: (-1,5,7)\n\n")
    write("nrrd", "valid-short-raw.nrrd", head.format(t="short", e="little", enc="raw").encode() + samples("h"))
    write("nrrd", "valid-int-gzip.nrrd",
          head.format(t="int", e="big", enc="gzip").encode() + gzip.compress(samples("i", ">"), mtime=0))

    mha = ("ObjectType = Image\nNDims = 3\nBinaryDataByteOrderMSB = {msb}\nCompressedData = {c}\n"
           "TransformMatrix = 1 0 0 0 1 0 0 0 1\nOffset = -1 5 7\nElementSpacing = 0.5 2 3\nDimSize = 4 3 2\n"
           "ElementType = {t}\nElementDataFile = LOCAL\n")
    write("metaimage", "valid-ushort-raw.mha", mha.format(msb="False", c="False", t="MET_USHORT").encode() + samples("H"))
    write("metaimage", "valid-float-zlib.mha",
          mha.format(msb="True", c="True", t="MET_FLOAT").encode() + zlib.compress(samples("f", ">")))

    # The raw fuzzer's input: dims (3 bytes), type index, big-endian flag, then samples.
    write("raw", "valid-u16-le.bin", bytes([NX, NY, NZ, 2, 0]) + samples("H"))
    write("raw", "valid-i32-be.bin", bytes([NX, NY, NZ, 5, 1]) + samples("i", ">"))

    # PLY: one tetrahedron (4 vertices, 4 faces), as vkiso writes it and in the other encodings.
    verts = [(0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1)]
    faces = [(0, 2, 1), (0, 1, 3), (0, 3, 2), (1, 2, 3)]

    def ply_head(fmt, normals):
        props = "property float x\nproperty float y\nproperty float z\n"
        if normals:
            props += "property float nx\nproperty float ny\nproperty float nz\n"
        return ("ply\nformat %s 1.0\nelement vertex 4\n%selement face 4\n"
                "property list uchar uint vertex_indices\nend_header\n" % (fmt, props)).encode()

    def ply_binary(endian, normals):
        body = b"".join(struct.pack(endian + ("6f" if normals else "3f"), *(v + v if normals else v)) for v in verts)
        body += b"".join(struct.pack(endian + "B3I", 3, *f) for f in faces)
        return ply_head("binary_little_endian" if endian == "<" else "binary_big_endian", normals) + body

    os.makedirs(os.path.join(HERE, "ply"), exist_ok=True)
    write("ply", "valid-binary-le-normals.ply", ply_binary("<", True))
    write("ply", "valid-binary-be.ply", ply_binary(">", False))
    write("ply", "valid-ascii.ply", ply_head("ascii", False) + "".join(
        "%d %d %d\n" % v for v in verts).encode() + "".join("3 %d %d %d\n" % f for f in faces).encode())


if __name__ == "__main__":
    main()
