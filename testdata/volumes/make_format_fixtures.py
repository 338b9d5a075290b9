"""Writes the small MRC, VTK and TIFF fixtures in this folder with
independent writers (mrcfile, vtk, tifffile), for dsr's loader tests.

Every fixture holds the field f(i, j, k) = i + 10 j + 100 k (i along x,
j along y, k along z, world axes), shifted or scaled per file as the
table below says, so a test can check each sample and the axis order.

    python3 -m venv venv && venv/bin/pip install mrcfile numpy tifffile imagecodecs vtk
    venv/bin/python testdata/volumes/make_format_fixtures.py

Versions used: mrcfile 1.5.4, numpy 2.4.6, tifffile 2026.3.3, vtk 9.7.2.
"""

import os
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
NX, NY, NZ = 5, 4, 3


def field(dtype, offset=0.0, scale=1.0):
    """f as a C-order (nz, ny, nx) array: x fastest."""
    k, j, i = np.meshgrid(np.arange(NZ), np.arange(NY), np.arange(NX), indexing="ij")
    return ((i + 10 * j + 100 * k) * scale + offset).astype(dtype)


def mrc():
    import mrcfile

    def new(name, data, voxel=(1.0, 1.0, 1.0), **header):
        with mrcfile.new(os.path.join(HERE, name), overwrite=True) as m:
            m.set_data(data)
            m.voxel_size = voxel
            for key, value in header.items():
                if key in ("origin", "cella"):
                    setattr(m.header, key, value)
                else:
                    m.header[key] = value
            m.update_header_stats()

    # mode 0 (int8), mode 1 (int16), mode 2 (float32), mode 6 (uint16), mode 12 (float16)
    new("mrc_mode0.mrc", field(np.int8, offset=-117))
    new("mrc_mode1.mrc", field(np.int16, offset=-1000), voxel=(0.5, 0.75, 1.25), origin=(10.0, 20.0, 30.0))
    new("mrc_mode2_big.map", field(">f4", scale=0.5))
    new("mrc_mode6.ccp4", field(np.uint16, offset=1000), voxel=(2.0, 2.0, 2.0), nxstart=1, nystart=2, nzstart=3)
    new("mrc_mode12.mrc", field(np.float16, scale=0.25))
    # Axes stored as (sections, rows, columns) = (x, z, y): columns run along y
    # (mapc = 2), rows along z (mapr = 3), sections along x (maps = 1).
    permuted = np.ascontiguousarray(field(np.float32).transpose(2, 0, 1))  # (nx, nz, ny)
    # mx, my, mz count samples along x, y, z; the cell (5, 8, 9) gives voxel (1, 2, 3).
    new("mrc_axes_yzx.mrc", permuted, mapc=2, mapr=3, maps=1, mx=NX, my=NY, mz=NZ, cella=(5.0, 8.0, 9.0))
    # An extended header of 160 bytes (nsymbt) before the samples.
    with mrcfile.new(os.path.join(HERE, "mrc_exthdr.rec"), overwrite=True) as m:
        m.set_data(field(np.float32))
        m.set_extended_header(np.arange(40, dtype=np.float32))
        m.header.exttyp = b"FEI1"


def vtk_fixtures():
    import vtk
    from vtk.util import numpy_support

    def image(arrays, spacing=(1.0, 1.0, 1.0), origin=(0.0, 0.0, 0.0), direction=None, extent=None):
        img = vtk.vtkImageData()
        if extent is None:
            img.SetDimensions(NX, NY, NZ)
        else:
            img.SetExtent(*extent)
        img.SetSpacing(*spacing)
        img.SetOrigin(*origin)
        if direction is not None:
            img.SetDirectionMatrix(direction)
        for name, data in arrays:
            a = numpy_support.numpy_to_vtk(data.ravel(), deep=True)
            a.SetName(name)
            img.GetPointData().AddArray(a)
        return img

    def xml(name, img, mode, compress=False, encode=True, header="UInt32"):
        w = vtk.vtkXMLImageDataWriter()
        w.SetFileName(os.path.join(HERE, name))
        w.SetInputData(img)
        {"ascii": w.SetDataModeToAscii, "binary": w.SetDataModeToBinary, "appended": w.SetDataModeToAppended}[mode]()
        w.SetEncodeAppendedData(encode)
        if compress:
            w.SetCompressorTypeToZLib()
        else:
            w.SetCompressorTypeToNone()
        w.SetHeaderTypeToUInt64() if header == "UInt64" else w.SetHeaderTypeToUInt32()
        assert w.Write() == 1

    # A rotation of 90 degrees about z (x -> y, y -> -x), row-major as VTK writes it.
    rot = (0.0, -1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0)
    xml("vtk_ascii.vti", image([("density", field(np.int16, offset=-50))], spacing=(0.5, 1.0, 2.0),
                               origin=(1.0, 2.0, 3.0)), "ascii")
    xml("vtk_binary_zlib.vti", image([("f", field(np.float32, scale=0.5))], direction=rot), "binary", compress=True)
    xml("vtk_binary_u64.vti", image([("f", field(np.uint16))]), "binary", header="UInt64")
    xml("vtk_appended_raw.vti", image([("first", field(np.uint8)), ("second", field(np.float64, scale=-2.0))],
                                      spacing=(2.0, 3.0, 4.0)), "appended", encode=False)
    xml("vtk_appended_b64_zlib.vti", image([("v", field(np.int32, offset=7))]), "appended", compress=True,
        header="UInt64")
    # Extent starting at (2, 1, 0): the first sample is at origin + 2 x + 1 y.
    xml("vtk_extent.vti", image([("v", field(np.float32))], spacing=(1.0, 1.0, 1.0), origin=(10.0, 0.0, 0.0),
                                extent=(2, 2 + NX - 1, 1, 1 + NY - 1, 0, NZ - 1)), "ascii")

    def legacy(name, img, binary):
        w = vtk.vtkStructuredPointsWriter()
        w.SetFileName(os.path.join(HERE, name))
        w.SetInputData(img)
        w.SetFileTypeToBinary() if binary else w.SetFileTypeToASCII()
        assert w.Write() == 1

    sp = image([], spacing=(0.5, 0.25, 2.0), origin=(-1.0, 0.0, 1.0))
    a = numpy_support.numpy_to_vtk(field(np.float32, scale=0.5).ravel(), deep=True)
    a.SetName("density")
    sp.GetPointData().SetScalars(a)
    legacy("vtk_legacy_ascii.vtk", sp, False)
    sp2 = image([], spacing=(0.5, 0.25, 2.0), origin=(-1.0, 0.0, 1.0))
    a = numpy_support.numpy_to_vtk(field(np.int16, offset=-100).ravel(), deep=True)
    a.SetName("density")
    sp2.GetPointData().SetScalars(a)
    legacy("vtk_legacy_binary.vtk", sp2, True)
    # A dataset type dsr refuses.
    poly = vtk.vtkPolyDataWriter()
    poly.SetFileName(os.path.join(HERE, "vtk_polydata.vtk"))
    src = vtk.vtkCubeSource()
    src.Update()
    poly.SetInputData(src.GetOutput())
    poly.SetFileTypeToASCII()
    assert poly.Write() == 1


def tiff():
    import tifffile

    def path(name):
        return os.path.join(HERE, name)

    # Pages are z slices; rows are j (the first row is j = 0), columns i.
    # minisblack: else tifffile takes a first axis of 3 for RGB planes.
    gray = {"photometric": "minisblack"}
    tifffile.imwrite(path("tiff_u8.tif"), field(np.uint8), **gray)
    tifffile.imwrite(path("tiff_ome_u16.ome.tif"), field(np.uint16, offset=3), ome=True, compression="zlib",
                     metadata={"axes": "ZYX", "PhysicalSizeX": 0.5, "PhysicalSizeY": 0.25, "PhysicalSizeZ": 2.0,
                               "PhysicalSizeZUnit": "nm"})
    # ImageJ (Fiji) metadata: x, y from the resolution (pixels per micron), z from spacing
    tifffile.imwrite(path("tiff_imagej_u16.tif"), field(np.uint16, offset=5), imagej=True, resolution=(1 / 0.5, 1 / 0.25),
                     metadata={"spacing": 2.0, "unit": "um", "axes": "ZYX"})
    # an ImageJ hyperstack of two channels: refused
    tifffile.imwrite(path("tiff_imagej_2ch.tif"), np.stack([field(np.uint8)] * 2, axis=1), imagej=True,
                     metadata={"axes": "ZCYX"})
    tifffile.imwrite(path("tiff_f32_tiled.tif"), field(np.float32, scale=0.5), tile=(16, 16), compression="zlib", **gray)
    tifffile.imwrite(path("tiff_i16_lzw.tiff"), field(np.int16, offset=-300), compression="lzw", **gray)
    tifffile.imwrite(path("tiff_i32_packbits.tif"), field(np.int32, offset=-7), compression="packbits", **gray)
    rgb = np.zeros((NY, NX, 3), np.uint8)
    tifffile.imwrite(path("tiff_rgb.tif"), rgb, photometric="rgb")
    # A folder of single pages named so that natural order (1, 2, 10) differs
    # from lexicographic order (1, 10, 2).
    os.makedirs(path("tiff_slices"), exist_ok=True)
    for k, n in enumerate([1, 2, 10]):
        tifffile.imwrite(path(f"tiff_slices/slice_{n}.tif"), field(np.uint8)[k], **gray)
    tifffile.imwrite(path("tiff_page_u16.tif"), field(np.uint16)[0], **gray)
    tifffile.imwrite(path("tiff_page_small.tif"), field(np.uint8)[0, :, :4].copy(), **gray)


def main():
    which = sys.argv[1:] or ["mrc", "vtk_fixtures", "tiff"]
    for name in which:
        globals()[name]()


if __name__ == "__main__":
    main()
