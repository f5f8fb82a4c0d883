#!/usr/bin/python3
"""Writes a DICOM series for io_dicom_test.cpp (issue 28) with pydicom.

python3 write_dicom.py SPEC.json, where SPEC holds:
  out          folder to write into (made if missing)
  raw          file of the samples, x fastest, then y, then z (no header)
  dims         [nx, ny, nz]: columns, rows, slices
  dtype        numpy dtype of the samples: uint8, int8, uint16, int16, uint32, int32
  iop          ImageOrientationPatient (6 numbers, LPS)
  ipp0, step   ImagePositionPatient of slice 0 and the step to the next (LPS)
  spacing      PixelSpacing [between rows, between columns]
optional:
  bits_stored  BitsStored (default: all the bits allocated)
  slope, intercept   RescaleSlope/RescaleIntercept for every slice, or
  slopes, intercepts one per slice
  series_uid, description, modality
  skip         slice indices not written (a missing slice)
  shuffle      seed: the files are named in a random order (default: in order)
  prefix       file name prefix (default "IM")
  syntax       implicit, explicit (default), big, or rle, jpeg, jpegls, j2k
               (written explicit, then converted with GDCM's gdcmconv)
  multiframe   true: one enhanced MR multi-frame file, its frames in the
               shuffled order, positions in PerFrameFunctionalGroupsSequence
"""
import json
import os
import random
import subprocess
import sys

import numpy as np
import pydicom
from pydicom.dataset import Dataset, FileDataset, FileMetaDataset
from pydicom.sequence import Sequence
from pydicom.uid import ExplicitVRLittleEndian, ImplicitVRLittleEndian, ExplicitVRBigEndian, generate_uid

MR_IMAGE = "1.2.840.10008.5.1.4.1.1.4"
ENHANCED_MR_IMAGE = "1.2.840.10008.5.1.4.1.1.4.1"


def ds_text(v):
    """A DS value: at most 16 characters, as exactly as they allow."""
    s = repr(float(v))
    if len(s) > 16:
        s = "%.10g" % v
    return s


def base_dataset(spec, sop_class, syntax):
    meta = FileMetaDataset()
    meta.MediaStorageSOPClassUID = sop_class
    meta.MediaStorageSOPInstanceUID = generate_uid()
    meta.TransferSyntaxUID = {"implicit": ImplicitVRLittleEndian, "big": ExplicitVRBigEndian}.get(
        syntax, ExplicitVRLittleEndian)
    ds = FileDataset(None, {}, file_meta=meta, preamble=b"\0" * 128)
    ds.is_little_endian = syntax != "big"
    ds.is_implicit_VR = syntax == "implicit"
    ds.SOPClassUID = sop_class
    ds.SOPInstanceUID = meta.MediaStorageSOPInstanceUID
    ds.PatientName = "vkiso^test"
    ds.PatientID = "vkiso"
    ds.StudyInstanceUID = spec.get("study_uid", "1.2.826.0.1.3680043.8.498.1")
    ds.SeriesInstanceUID = spec["series_uid"]
    ds.SeriesDescription = spec.get("description", "vkiso test")
    ds.Modality = spec.get("modality", "MR")
    ds.FrameOfReferenceUID = "1.2.826.0.1.3680043.8.498.2"
    return ds


def pixel_module(ds, spec, rows, cols, dtype):
    ds.SamplesPerPixel = 1
    ds.PhotometricInterpretation = "MONOCHROME2"
    ds.Rows, ds.Columns = rows, cols
    ds.BitsAllocated = dtype.itemsize * 8
    ds.BitsStored = spec.get("bits_stored", ds.BitsAllocated)
    ds.HighBit = ds.BitsStored - 1
    ds.PixelRepresentation = 1 if dtype.kind == "i" else 0


def main():
    spec = json.load(open(sys.argv[1]))
    nx, ny, nz = spec["dims"]
    dtype = np.dtype(spec["dtype"])
    data = np.fromfile(spec["raw"], dtype=dtype).reshape(nz, ny, nx)
    out = spec["out"]
    os.makedirs(out, exist_ok=True)
    syntax = spec.get("syntax", "explicit")
    ipp0, step = np.array(spec["ipp0"], float), np.array(spec["step"], float)
    slopes = spec.get("slopes") or [spec.get("slope")] * nz
    intercepts = spec.get("intercepts") or [spec.get("intercept")] * nz
    skip = set(spec.get("skip", []))
    order = [k for k in range(nz) if k not in skip]
    names = list(range(len(order)))
    if "shuffle" in spec:
        random.Random(spec["shuffle"]).shuffle(names)
    prefix = spec.get("prefix", "IM")
    big = syntax == "big"

    def pixels(a):
        a = np.ascontiguousarray(a)
        return (a.byteswap() if big else a).tobytes()

    if spec.get("multiframe"):
        ds = base_dataset(spec, ENHANCED_MR_IMAGE, syntax)
        pixel_module(ds, spec, ny, nx, dtype)
        frames = [order[i] for i in names]  # the frames in a shuffled order
        ds.NumberOfFrames = len(frames)
        shared = Dataset()
        pm = Dataset()
        pm.PixelSpacing = [ds_text(v) for v in spec["spacing"]]
        pm.SliceThickness = ds_text(np.linalg.norm(step))
        shared.PixelMeasuresSequence = Sequence([pm])
        po = Dataset()
        po.ImageOrientationPatient = [ds_text(v) for v in spec["iop"]]
        shared.PlaneOrientationSequence = Sequence([po])
        ds.SharedFunctionalGroupsSequence = Sequence([shared])
        per = []
        for k in frames:
            f = Dataset()
            pp = Dataset()
            pp.ImagePositionPatient = [ds_text(v) for v in ipp0 + k * step]
            f.PlanePositionSequence = Sequence([pp])
            if slopes[k] is not None:
                pv = Dataset()
                pv.RescaleSlope = ds_text(slopes[k])
                pv.RescaleIntercept = ds_text(intercepts[k] or 0)
                pv.RescaleType = "US"
                f.PixelValueTransformationSequence = Sequence([pv])
            per.append(f)
        ds.PerFrameFunctionalGroupsSequence = Sequence(per)
        ds.PixelData = pixels(data[frames])
        files = [(os.path.join(out, prefix + ".dcm"), ds)]
    else:
        files = []
        for i, k in enumerate(order):
            ds = base_dataset(spec, MR_IMAGE, syntax)
            pixel_module(ds, spec, ny, nx, dtype)
            ds.InstanceNumber = k + 1
            ds.ImageOrientationPatient = [ds_text(v) for v in spec["iop"]]
            ds.ImagePositionPatient = [ds_text(v) for v in ipp0 + k * step]
            ds.PixelSpacing = [ds_text(v) for v in spec["spacing"]]
            ds.SliceThickness = ds_text(np.linalg.norm(step))
            if slopes[k] is not None:
                ds.RescaleSlope = ds_text(slopes[k])
                ds.RescaleIntercept = ds_text(intercepts[k] or 0)
            ds.PixelData = pixels(data[k])
            files.append((os.path.join(out, "%s%05d.dcm" % (prefix, names[i])), ds))
    convert = {"rle": ["--rle"], "jpeg": ["--jpeg"], "jpegls": ["--jpegls"], "j2k": ["--j2k"]}.get(syntax)
    for path, ds in files:
        ds["PixelData"].VR = "OB" if dtype.itemsize == 1 else "OW"
        ds.save_as(path, write_like_original=False)
        if convert:
            subprocess.run(["gdcmconv"] + convert + [path, path], check=True)


if __name__ == "__main__":
    main()
