"""AprilTag tag36h11 bitmaps rendered by libapriltag itself (tag36h11_create + apriltag_to_image).

The image is the family's full tag: 10 x 10 cells, the outer ring white, the next ring black, the
6 x 6 data bits inside. A detector reports the black square, whose side is 8/10 of the image's.
"""

import ctypes
import ctypes.util
import functools
import struct
import zlib

import numpy as np

TAG36H11_CELLS = 10  # total_width of tag36h11, white border included
TAG36H11_BLACK_CELLS = 8  # width_at_border: the black square a detector measures


class _ImageU8(ctypes.Structure):
    _fields_ = [
        ("width", ctypes.c_int32),
        ("height", ctypes.c_int32),
        ("stride", ctypes.c_int32),
        ("buf", ctypes.POINTER(ctypes.c_uint8)),
    ]


@functools.lru_cache(maxsize=1)
def _library():
    path = ctypes.util.find_library("apriltag") or "libapriltag.so.3"
    lib = ctypes.CDLL(path)
    lib.tag36h11_create.restype = ctypes.c_void_p
    lib.tag36h11_destroy.argtypes = [ctypes.c_void_p]
    lib.apriltag_to_image.restype = ctypes.POINTER(_ImageU8)
    lib.apriltag_to_image.argtypes = [ctypes.c_void_p, ctypes.c_uint32]
    return lib


@functools.lru_cache(maxsize=1)
def _libc():
    libc = ctypes.CDLL(ctypes.util.find_library("c"))
    libc.free.argtypes = [ctypes.c_void_p]
    return libc


@functools.lru_cache(maxsize=64)
def _tag_cells(tag_id):
    lib = _library()
    family = lib.tag36h11_create()
    try:
        ncodes = ctypes.cast(family, ctypes.POINTER(ctypes.c_uint32))[0]
        if not 0 <= tag_id < ncodes:
            raise ValueError("tag36h11 has ids 0..%d, got %d" % (ncodes - 1, tag_id))
        image = lib.apriltag_to_image(family, tag_id)
        try:
            im = image.contents
            rows = np.ctypeslib.as_array(im.buf, shape=(im.height * im.stride,))
            cells = rows.reshape(im.height, im.stride)[:, : im.width].copy()
        finally:
            # image_u8_destroy lives in libapriltag-utils; the image is two calloc'd blocks
            _libc().free(ctypes.cast(image.contents.buf, ctypes.c_void_p))
            _libc().free(ctypes.cast(image, ctypes.c_void_p))
    finally:
        lib.tag36h11_destroy(family)
    return cells


def render_tag36h11(tag_id, pixels_per_cell=1):
    """Grey image (uint8, 0 black / 255 white) of tag36h11 id tag_id, each cell pixels_per_cell wide."""
    cells = _tag_cells(int(tag_id))
    return np.kron(cells, np.ones((pixels_per_cell, pixels_per_cell), dtype=np.uint8))


def tag_black_side(image_side):
    """Side of the black square (what a detector's tag_size means) of a tag printed image_side wide."""
    return image_side * TAG36H11_BLACK_CELLS / TAG36H11_CELLS


def write_png(path, image):
    """Writes a grey (H, W) or RGB (H, W, 3) uint8 image as PNG (no imaging library needed)."""
    image = np.ascontiguousarray(image, dtype=np.uint8)
    height, width = image.shape[:2]
    colour = 2 if image.ndim == 3 else 0
    raw = b"".join(b"\x00" + image[r].tobytes() for r in range(height))

    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)

    header = struct.pack(">IIBBBBB", width, height, 8, colour, 0, 0, 0)
    with open(path, "wb") as f:
        f.write(
            b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header) + chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b"")
        )
