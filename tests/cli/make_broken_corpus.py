#!/usr/bin/env python3
"""Writes the broken-file corpus of tests/cli/broken_corpus_test.cpp and the valid seeds of
the fuzz targets.

    python3 tests/cli/make_broken_corpus.py

First a tiny valid file of every format fluoray reads is built here from its
specification (TIFF, BigTIFF, ImageJ hyperstack, OME-TIFF, LSM, NRRD, CZI, ND2, OIB, OIF,
Leica LIF and LOF, MRC, PNG, PrairieView XML, FluoRender .vrp, scene JSON with keyframes,
OBJ, PLY, STL). Each is then broken in the ways
real files break: truncated at many points, offsets past the end, zero and overflowing
dimensions, declared sizes far beyond the file, cyclic IFD chains, bad XML and JSON,
wrong magic. The broken files go to tests/cli/broken/ (each must make `fluoray info` and
`fluoray render` exit non-zero with a message naming it); the valid ones to
tests/fuzz/corpus/<target>/ as seeds. Deterministic: running it again writes the same bytes.
"""
import os
import shutil
import struct
import zlib

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BROKEN = os.path.join(ROOT, "tests", "cli", "broken")
SEEDS = os.path.join(ROOT, "tests", "fuzz", "corpus")

corpus = {}  # name -> bytes (a folder when the value is a dict: name -> bytes)
seeds = {}  # (target, name) -> bytes


def le(v, n):
    return int(v).to_bytes(n, "little")


# ---------------------------------------------------------------------------- TIFF
def tiff(pages, big=False, cyclic=False, first_ifd=None):
    """pages: dicts with width, height, bits, samples, pixels, description, tags
    ({tag: (type, count, bytes)}). Little endian, uncompressed, one strip per page."""
    if big:
        f = bytearray(b"II+\x00" + le(8, 2) + le(0, 2) + le(0, 8))
        next_ptr, off_size = 8, 8
    else:
        f = bytearray(b"II*\x00" + le(0, 4))
        next_ptr, off_size = 4, 4
    ifds = []
    for p in pages:
        pix = p["pixels"]
        pix_pos = len(f)
        f += pix
        samples = p.get("samples", 1)
        bits = p.get("bits", 16)
        es = []

        def short(*vs):
            return b"".join(le(v, 2) for v in vs)

        es.append((256, 4, 1, le(p["width"], 4)))
        es.append((257, 4, 1, le(p["height"], 4)))
        es.append((258, 3, samples, short(*([bits] * samples))))
        es.append((259, 3, 1, short(1)))
        es.append((262, 3, 1, short(2 if samples == 3 else 1)))
        if p.get("description"):
            d = p["description"].encode() + b"\x00"
            es.append((270, 2, len(d), d))
        pix_at = p.get("strip_offset", pix_pos)
        if big:
            es.append((273, 16, 1, le(pix_at, 8)))
        else:
            es.append((273, 4, 1, le(pix_at, 4)))
        es.append((277, 3, 1, short(samples)))
        es.append((278, 4, 1, le(p["height"], 4)))
        es.append((279, 4, 1, le(p.get("strip_bytes", len(pix)), 4)))
        es.append((284, 3, 1, short(1)))
        for tag, (typ, count, value) in sorted(p.get("tags", {}).items()):
            es.append((tag, typ, count, value))
        es.sort(key=lambda e: e[0])
        where = {}
        for i, e in enumerate(es):
            if len(e[3]) > off_size:
                if len(f) % 2:
                    f += b"\x00"
                where[i] = len(f)
                f += e[3]
        if len(f) % 2:
            f += b"\x00"
        ifd_pos = len(f)
        ifds.append(ifd_pos)
        f[next_ptr:next_ptr + off_size] = le(ifd_pos, off_size)
        f += le(len(es), 8 if big else 2)
        for i, (tag, typ, count, value) in enumerate(es):
            f += le(tag, 2) + le(typ, 2) + le(count, 8 if big else 4)
            v = le(where[i], off_size) if i in where else value
            f += v + b"\x00" * (off_size - len(v))
        next_ptr = len(f)
        f += le(0, off_size)
    if cyclic:  # the last IFD points back at the first
        f[next_ptr:next_ptr + off_size] = le(ifds[0], off_size)
    if first_ifd is not None:
        f[(8 if big else 4):(16 if big else 8)] = le(first_ifd, off_size)
    return bytes(f)


def plane16(w, h, base):
    return b"".join(le(base + 10 * y + x, 2) for y in range(h) for x in range(w))


def stack(n=3, w=4, h=3, bits=16, description=None, **kw):
    pages = []
    for z in range(n):
        pix = plane16(w, h, 100 * z) if bits == 16 else bytes((z * 20 + i) % 256 for i in range(w * h))
        pages.append({"width": w, "height": h, "bits": bits, "pixels": pix})
    if description:
        pages[0]["description"] = description
    return tiff(pages, **kw)


IMAGEJ = "ImageJ=1.54f\nimages=8\nchannels=2\nslices=2\nframes=2\nhyperstack=true\nspacing=2.5\nunit=micron\n"


def ome_xml(sizes="SizeX=\"3\" SizeY=\"2\" SizeZ=\"2\" SizeC=\"2\" SizeT=\"1\"", tiffdata="<TiffData/>"):
    return ('<?xml version="1.0"?><OME xmlns="http://www.openmicroscopy.org/Schemas/OME/2016-06" '
            'UUID="urn:uuid:self"><Image ID="Image:0"><Pixels ID="Pixels:0" DimensionOrder="XYCZT" '
            'Type="uint16" ' + sizes + ' PhysicalSizeX="0.5" PhysicalSizeY="0.5" PhysicalSizeZ="2">'
            '<Channel ID="Channel:0:0" Name="DAPI"/><Channel ID="Channel:0:1" Name="GFP"/>' + tiffdata +
            "</Pixels></Image></OME>")


def ome(xml):
    pages = [{"width": 3, "height": 2, "pixels": plane16(3, 2, 100 * k)} for k in range(4)]
    pages[0]["description"] = xml
    return tiff(pages)


def lsm_info(nx=3, ny=2, nz=2, nc=2, nt=1, magic=0x0400494C):
    b = le(magic, 4) + le(224, 4)
    for v in (nx, ny, nz, nc, nt, 2):
        b += le(v, 4)
    b += le(0, 4) + le(0, 4)
    for m in (0.25e-6, 0.25e-6, 1.5e-6):
        b += struct.pack("<d", m)
    return b + b"\x00" * (224 - len(b))


def lsm(info):
    pages = []
    for z in range(2):
        pix = b"".join(le(1000 * c + 100 * z + i, 2) for i in range(6) for c in range(2))
        pages.append({"width": 3, "height": 2, "samples": 2, "pixels": pix})
    pages[0]["tags"] = {34412: (1, len(info), info)}
    return tiff(pages)


# ---------------------------------------------------------------------------- NRRD
def nrrd(header, data):
    return header.encode() + b"\n" + data


NRRD_HEAD = "NRRD0004\ntype: unsigned short\ndimension: 3\nsizes: 4 3 2\nendian: little\nencoding: raw\nspacings: 0.5 0.5 2"
NRRD_DATA = b"".join(le(i, 2) for i in range(24))


# ---------------------------------------------------------------------------- CZI
def segment(ident, data):
    return ident.encode().ljust(16, b"\x00") + le(len(data), 8) + le(len(data), 8) + data


def czi_entry(pixel_type, pos, compression, dims):
    b = b"DV" + le(pixel_type, 4) + le(pos, 8) + le(0, 4) + le(compression, 4) + b"\x00" * 6
    b += le(len(dims), 4)
    for name, start, size in dims:
        b += name.encode() + b"\x00" * 3 + le(start, 4) + le(size, 4) + le(0, 4) + le(size, 4)
    return b


CZI_XML = ("<ImageDocument><Metadata><Information><Image><PixelType>Gray16</PixelType>"
           "</Image></Information><Scaling><Items><Distance Id=\"X\"><Value>2.5e-007</Value></Distance>"
           "<Distance Id=\"Y\"><Value>2.5e-007</Value></Distance><Distance Id=\"Z\"><Value>1.5e-006"
           "</Value></Distance></Items></Scaling></Metadata></ImageDocument>")


def czi(blocks=None, xml=CZI_XML, count=None, dir_pos=None, magic="ZISRAWFILE"):
    if blocks is None:
        blocks = [([("X", 0, 4), ("Y", 0, 3), ("C", c, 1), ("Z", z, 1)], plane16(4, 3, 1000 * c + 100 * z))
                  for c in range(2) for z in range(2)]
    f = bytearray(segment(magic, b"\x01" + b"\x00" * 79))
    meta_pos = 0
    if xml:
        meta_pos = len(f)
        m = le(len(xml), 4) + le(0, 4)
        m = m.ljust(256, b"\x00") + xml.encode()
        f += segment("ZISRAWMETADATA", m)
    entries = b""
    for dims, data in blocks:
        e = czi_entry(1, len(f), 0, dims)
        entries += e
        d = le(0, 4) + le(0, 4) + le(len(data), 8) + e
        d = d.ljust(256, b"\x00") + data
        f += segment("ZISRAWSUBBLOCK", d)
    pos = len(f)
    d = le(len(blocks) if count is None else count, 4).ljust(128, b"\x00") + entries
    f += segment("ZISRAWDIRECTORY", d)
    f[32 + 52:32 + 60] = le(pos if dir_pos is None else dir_pos, 8)
    f[32 + 60:32 + 68] = le(meta_pos, 8)
    return bytes(f)


# ---------------------------------------------------------------------------- ND2
def lv_head(typ, name):
    return bytes([typ, len(name) + 1]) + name.encode("utf-16-le") + b"\x00\x00"


def lv_u32(name, v):
    return lv_head(3, name) + le(v, 4)


def lv_f64(name, v):
    return lv_head(6, name) + struct.pack("<d", v)


def lv_level(name, items):
    head = lv_head(11, name)
    body = b"".join(items)
    return head + le(len(items), 4) + le(len(head) + 12 + len(body), 8) + body + b"\x00" * (8 * len(items))


def nd2_chunk(name, data):
    return le(0x0ABECEDA, 4) + le(len(name), 4) + le(len(data), 8) + name.encode() + data


def nd2(w=3, h=2, comps=1, seq=2, width_bytes=None, map_pos=None, frame_bytes=None):
    width_bytes = width_bytes or w * comps * 2
    chunks = [("ImageAttributesLV!", lv_level("SLxImageAttributes", [
        lv_u32("uiWidth", w), lv_u32("uiWidthBytes", width_bytes), lv_u32("uiHeight", h),
        lv_u32("uiComp", comps), lv_u32("uiBpcInMemory", 16), lv_u32("uiBpcSignificant", 12),
        lv_u32("uiSequenceCount", seq), lv_u32("eCompression", 2)])),
        ("ImageMetadataLV!", lv_level("SLxExperiment", [
            lv_u32("eType", 4), lv_level("uLoopPars", [lv_u32("uiCount", seq), lv_f64("dZStep", 0.75)])])),
        ("ImageMetadataSeqLV|0!", lv_level("SLxPictureMetadata", [lv_f64("dCalibration", 0.125)]))]
    for z in range(seq):
        # The pixels of a 3x2 frame whatever the attributes declare (the broken ones lie).
        px = b"".join(le(100 * z + 10 * y + x, 2) for y in range(2) for x in range(3 * max(comps, 1)))
        px = px if frame_bytes is None else px[:frame_bytes]
        chunks.append(("ImageDataSeq|%d!" % z, struct.pack("<d", 1.5) + px))
    f = bytearray(nd2_chunk("ND2 FILE SIGNATURE CHUNK NAME01!", b"Ver3.0".ljust(64, b"\x00")))
    m = b""
    for name, data in chunks:
        m += name.encode() + le(len(f), 8) + le(0, 8)
        f += nd2_chunk(name, data)
    end = b"ND2 CHUNK MAP SIGNATURE 0000001!"
    m += end + le(0, 8) + le(0, 8)
    pos = len(f)
    f += nd2_chunk("ND2 FILEMAP SIGNATURE NAME 0001!", m)
    f += end + le(pos if map_pos is None else map_pos, 8)
    return bytes(f)


# ---------------------------------------------------------------------------- OIB / OIF
def utf16(s):
    return b"\xff\xfe" + s.encode("utf-16-le")


OIF_SETTINGS = (
    "[Axis 0 Parameters Common]\r\nAxisCode=\"X\"\r\nMaxSize=3\r\nStartPosition=0.0\r\n"
    "EndPosition=1.5\r\nUnitName=\"um\"\r\n[Axis 1 Parameters Common]\r\nAxisCode=\"Y\"\r\n"
    "MaxSize=2\r\nStartPosition=0.0\r\nEndPosition=1.0\r\nUnitName=\"um\"\r\n"
    "[Axis 3 Parameters Common]\r\nAxisCode=\"Z\"\r\nMaxSize=2\r\nInterval=750\r\n"
    "UnitName=\"nm\"\r\n[Reference Image Parameter]\r\nValidBitCounts=12\r\n"
    "[Channel 1 Parameters]\r\nCH Name=\"CH1\"\r\n[Channel 2 Parameters]\r\nCH Name=\"CH2\"\r\n")


def plane_tiff(c, z):
    return tiff([{"width": 3, "height": 2, "pixels": plane16(3, 2, 1000 * c + 100 * z)}])


def compound(streams, fat_sector_override=None, dir_start_override=None, cyclic_fat=False):
    ss = 512
    fat, sectors = [], []

    def add_chain(data):
        start = len(sectors)
        n = max(1, (len(data) + ss - 1) // ss)
        for i in range(n):
            sectors.append(data[i * ss:(i + 1) * ss].ljust(ss, b"\x00"))
            fat.append(start + i + 1 if i + 1 < n else 0xFFFFFFFE)
        return start

    starts = [add_chain(d) for _, d in streams]
    dir_ = b""

    def entry(name, typ, right, child, start, size):
        e = bytearray(128)
        enc = name.encode("utf-16-le")
        e[0:len(enc)] = enc
        e[64] = 2 * (len(name) + 1)
        e[66] = typ
        e[68:72] = b"\xff" * 4
        e[72:76] = le(right, 4)
        e[76:80] = le(child, 4)
        e[116:120] = le(start, 4)
        e[120:128] = le(size, 8)
        return bytes(e)

    dir_ += entry("Root Entry", 5, 0xFFFFFFFF, 1, 0xFFFFFFFE, 0)
    for i, (name, data) in enumerate(streams):
        dir_ += entry(name, 2, i + 2 if i + 1 < len(streams) else 0xFFFFFFFF, 0xFFFFFFFF, starts[i], len(data))
    dir_start = add_chain(dir_)
    fat_sector = len(sectors)
    fat.append(0xFFFFFFFD)
    if cyclic_fat:  # the directory's chain loops on itself
        fat[dir_start] = dir_start
    fat_bytes = b"".join(le(v, 4) for v in fat).ljust(ss, b"\xff")
    sectors.append(fat_bytes)
    h = bytearray(b"\xD0\xCF\x11\xE0\xA1\xB1\x1A\xE1".ljust(0x18, b"\x00"))
    h += le(0x3E, 2) + le(3, 2) + le(0xFFFE, 2) + le(9, 2) + le(6, 2)
    h = h.ljust(0x2C, b"\x00")
    h += le(1, 4) + le(dir_start if dir_start_override is None else dir_start_override, 4) + le(0, 4) + le(0, 4)
    h += le(0xFFFFFFFE, 4) + le(0, 4) + le(0xFFFFFFFE, 4) + le(0, 4)
    h += le(fat_sector if fat_sector_override is None else fat_sector_override, 4)
    h = h.ljust(512, b"\xff")
    return bytes(h) + b"".join(sectors)


OIB_INFO = ("[OibSaveInfo]\r\nMainFileName=Stream00001\r\nStream00001=a.oif\r\n"
            "Stream00002=Storage00001/s_C001Z001.tif\r\nStream00003=Storage00001/s_C001Z002.tif\r\n"
            "Stream00004=Storage00001/s_C002Z001.tif\r\nStream00005=Storage00001/s_C002Z002.tif\r\n")


def oib(settings=OIF_SETTINGS, info=OIB_INFO, planes=None, **kw):
    planes = planes or [plane_tiff(c, z) for c in range(2) for z in range(2)]
    streams = [("OibInfo.txt", utf16(info)), ("Stream00001", utf16(settings))]
    streams += [("Stream%05d" % (i + 2), p) for i, p in enumerate(planes)]
    return compound(streams, **kw)


def oif_folder(settings=OIF_SETTINGS, planes=None, drop=None):
    """An .oif and its .oif.files folder (returned as {name: bytes})."""
    files = {}
    for c in range(2):
        for z in range(2):
            name = "s_C%03dZ%03d.tif" % (c + 1, z + 1)
            if name != drop:
                files[name] = (planes or {}).get(name, plane_tiff(c, z))
    return utf16(settings), files


# ---------------------------------------------------------------------------- scenes, projects
def vrp(path="tiny.tif", props="", extra=""):
    return ("ver_major=2\nver_minor=26\n[data/volume]\nnum=1\n[data/volume/0]\nname=v\npath=" + path +
            "\n[data/volume/0/properties]\n" + props +
            "[views]\nnum=1\n[views/0/layers]\nnum=1\n[views/0/layers/0]\ntype=5\nname=G\n"
            "[views/0/layers/0/volumes]\nnum=1\nvol_0=v\n[views/0/properties]\npersp=0\n" + extra).encode()


def scene(channel='{"file": "tiny.tif", "channel": 0}', view='{"size": [16, 16]}', extra=""):
    return ('{"version": 1, "view": ' + view + ', "layers": [{"channel": ' + channel + '}]' + extra +
            "}\n").encode()


KEYS = ', "keyframes": [{"frame": 0, "camera": {"azimuth": 0}}, {"frame": 10, "camera": {"azimuth": 90}}]'

OBJ = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 3 4\nf 1 2 4\n"


def ply_ascii(nv=3, nf=1, body="0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"):
    return ("ply\nformat ascii 1.0\nelement vertex %d\nproperty float x\nproperty float y\nproperty float z\n"
            "element face %d\nproperty list uchar int vertex_indices\nend_header\n%s" % (nv, nf, body)).encode()


def ply_binary(nv=3, nf=1, faces=((0, 1, 2),)):
    head = ("ply\nformat binary_little_endian 1.0\nelement vertex %d\nproperty float x\nproperty float y\n"
            "property float z\nelement face %d\nproperty list uchar int vertex_indices\nend_header\n" % (nv, nf)).encode()
    body = b"".join(struct.pack("<3f", *v) for v in ((0, 0, 0), (1, 0, 0), (0, 1, 0)))
    body += b"".join(bytes([len(f)]) + b"".join(le(i, 4) for i in f) for f in faces)
    return head + body


def stl_binary(n=1, triangles=None):
    tri = struct.pack("<12f", 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0) + b"\x00\x00"
    body = tri * (n if triangles is None else triangles)
    return b"\x00" * 80 + le(n, 4) + body


STL_ASCII = (b"solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\n"
             b"endloop\nendfacet\nendsolid t\n")


# ---------------------------------------------------------------------- Leica LIF / LOF
def u16le(s):
    return s.encode("utf-16-le")


def leica_image(dims=((1, 4, 3e-6, 1), (2, 3, 2e-6, 4)), channels=((8, 0, "Green"),)):
    """An <Image> element: dims (DimID, N, length in m, BytesInc), channels (bits, BytesInc,
    LUT)."""
    ch = "".join('<ChannelDescription DataType="0" Resolution="%d" LUTName="%s" BytesInc="%d"/>'
                 % (b, lut, inc) for b, inc, lut in channels)
    dm = "".join('<DimensionDescription DimID="%d" NumberOfElements="%d" Origin="0" Length="%g" '
                 'Unit="m" BytesInc="%d"/>' % d for d in dims)
    return ("<Image><ImageDescription><Channels>%s</Channels><Dimensions>%s</Dimensions>"
            "</ImageDescription></Image>" % (ch, dm))


def lif(images, xml=None, header_magic=0x70):
    """A LIF file: images [(name, image XML, data, stated size)], one version 2 memory block
    each (MemBlock_1, ...) after the root's empty block."""
    if xml is None:
        xml = ('<LMSDataContainerHeader Version="2"><Element Name="t.lif"><Memory Size="0" '
               'MemoryBlockID="MemBlock_0"/><Children>')
        for i, (name, image, data, size) in enumerate(images):
            xml += ('<Element Name="%s"><Data>%s</Data><Memory Size="%d" MemoryBlockID="MemBlock_%d"/>'
                    '</Element>' % (name, image, len(data) if size is None else size, i + 1))
        xml += "</Children></Element></LMSDataContainerHeader>"
    b = le(header_magic, 4) + le(5 + 2 * len(xml), 4) + b"\x2a" + le(len(xml), 4) + u16le(xml)
    for i, data in enumerate([b""] + [im[2] for im in images]):
        name = "MemBlock_%d" % i
        b += le(0x70, 4) + le(0, 4) + b"\x2a" + le(len(data), 8) + b"\x2a" + le(len(name), 4)
        b += u16le(name) + data
    return b


def lof(image, data, type_name="LMS_Object_File", size=None, bare=False):
    """A LOF file: header block (type name, versions 2.0, memory size), memory, XML block."""
    xml = "<Data>%s</Data>" % image
    if not bare:
        xml = ('<LMSDataContainerHeader Version="2"><Element Name="one">%s</Element>'
               '</LMSDataContainerHeader>' % xml)
    b = le(0x70, 4) + le(1 + 4 + 2 * len(type_name) + 19, 4) + b"\x2a" + le(len(type_name), 4)
    b += u16le(type_name) + b"\x2a" + le(2, 4) + b"\x2a" + le(0, 4)
    b += b"\x2a" + le(len(data) if size is None else size, 8) + data
    return b + le(0x70, 4) + le(5 + 2 * len(xml), 4) + b"\x2a" + le(len(xml), 4) + u16le(xml)


# -------------------------------------------------------------------------------- MRC
def mrc(nx=3, ny=2, nz=2, mode=1, mapcrs=(1, 2, 3), nsymbt=0, data=None):
    """An MRC2014 map (little endian): int16 ramp data unless given."""
    h = bytearray(1024)
    struct.pack_into("<4i", h, 0, nx, ny, nz, mode)
    struct.pack_into("<3i", h, 28, nx, ny, nz)
    struct.pack_into("<3f", h, 40, 1.5 * nx, 1.5 * ny, 3.0 * nz)
    struct.pack_into("<3f", h, 52, 90.0, 90.0, 90.0)
    struct.pack_into("<3i", h, 64, *mapcrs)
    struct.pack_into("<i", h, 92, nsymbt)
    h[208:212] = b"MAP "
    h[212:216] = b"\x44\x44\x00\x00"
    if data is None:
        n = max(nx * ny * nz, 0)
        data = struct.pack("<%dh" % n, *range(n)) if n < 4096 else b""
    return bytes(h) + bytes(max(nsymbt, 0) if nsymbt < 4096 else 0) + data


# -------------------------------------------------------------------------- PNG, PVXML
def png(w=4, h=3, bits=8, colour=0, rows=None):
    def chunk(t, d):
        return le(len(d), 4)[::-1] + t + d + le(zlib.crc32(t + d), 4)[::-1]
    rows = rows if rows is not None else b"".join(b"\0" + bytes((x + 4 * y) % 256 for x in range(w))
                                                   for y in range(h))
    ihdr = struct.pack(">IIBBBBB", w, h, bits, colour, 0, 0, 0)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", zlib.compress(rows, 9))
            + chunk(b"IEND", b""))


PVXML = (b'<?xml version="1.0"?>\n<PVScan version="5.4"><PVStateShard>'
         b'<PVStateValue key="micronsPerPixel"><IndexedValue index="XAxis" value="0.4"/>'
         b'<IndexedValue index="YAxis" value="0.5"/><IndexedValue index="ZAxis" value="2"/>'
         b'</PVStateValue></PVStateShard><Sequence type="ZSeries">'
         b'<Frame index="1"><File channel="1" filename="p_Ch1_000001.ome.tif"/>'
         b'<File channel="2" filename="p_Ch2_000001.ome.tif"/><PVStateShard>'
         b'<PVStateValue key="positionCurrent"><SubindexedValues index="ZAxis">'
         b'<SubindexedValue subindex="0" value="10"/><SubindexedValue subindex="1" value="0.5"/>'
         b'</SubindexedValues></PVStateValue></PVStateShard></Frame>'
         b'<Frame index="2"><File channel="1" filename="p_Ch1_000002.ome.tif"/>'
         b'<File channel="2" filename="p_Ch2_000002.ome.tif"/></Frame></Sequence></PVScan>\n')


# ---------------------------------------------------------------------------- the corpus
def truncations(name, data, points):
    """`data` cut at each fraction of its length (and a few fixed small lengths)."""
    base, ext = name.rsplit(".", 1) if "." in name else (name, "")
    cuts = sorted({max(1, int(len(data) * p)) for p in points} | {1, 7})
    for n in cuts:
        if n < len(data):
            corpus["%s_trunc%05d.%s" % (base, n, ext)] = data[:n]


def patch(data, at, new):
    b = bytearray(data)
    b[at:at + len(new)] = new
    return bytes(b)


def build():
    tiny = stack()
    seeds[("tiff_fuzz", "valid_stack.tif")] = tiny
    big = stack(big=True)
    seeds[("tiff_fuzz", "valid_bigtiff.tif")] = big
    hyper = stack(n=8, w=3, h=2, description=IMAGEJ)
    seeds[("tiff_fuzz", "valid_hyperstack.tif")] = hyper
    omef = ome(ome_xml())
    seeds[("ome_tiff_fuzz", "valid.ome.tif")] = omef
    lsmf = lsm(lsm_info())
    seeds[("lsm_fuzz", "valid.lsm")] = lsmf
    nrrdf = nrrd(NRRD_HEAD, NRRD_DATA)
    seeds[("nrrd_fuzz", "valid.nrrd")] = nrrdf
    czif = czi()
    seeds[("czi_fuzz", "valid.czi")] = czif
    nd2f = nd2()
    seeds[("nd2_fuzz", "valid.nd2")] = nd2f
    oibf = oib()
    seeds[("oib_fuzz", "valid.oib")] = oibf
    seeds[("oif_fuzz", "valid_settings.txt")] = utf16(OIF_SETTINGS) + b"\nFLUORAY-TIFF\n" + plane_tiff(0, 0)
    seeds[("vrp_fuzz", "valid.vrp")] = vrp()
    seeds[("scene_fuzz", "valid.json")] = scene()
    seeds[("keyframes_fuzz", "valid.json")] = scene(extra=KEYS)
    seeds[("obj_fuzz", "valid.obj")] = OBJ
    seeds[("obj_fuzz", "valid.mtl")] = b"newmtl red\nKd 1 0 0\nd 0.5\n"
    seeds[("ply_fuzz", "valid_ascii.ply")] = ply_ascii()
    seeds[("ply_fuzz", "valid_binary.ply")] = ply_binary()
    seeds[("stl_fuzz", "valid_binary.stl")] = stl_binary()
    seeds[("stl_fuzz", "valid_ascii.stl")] = STL_ASCII
    seeds[("image_fuzz", "valid.tif")] = tiff([{"width": 2, "height": 2, "bits": 8, "samples": 3,
                                                "pixels": bytes(range(12))}])
    for i, n in enumerate(("cells_T001.tif", "volume--C00--T84.tif", "leica_stack_Series014_z000_ch00.tif",
                           "a_t0001_c2.nrrd", "x--T0010.ome.tif")):
        seeds[("series_fuzz", "valid_%d" % i)] = n.encode()
    fractions = (0.02, 0.1, 0.3, 0.5, 0.7, 0.9, 0.99)

    # TIFF, BigTIFF, ImageJ: truncations, bad offsets, dimensions, cycles, magic.
    truncations("tiff.tif", tiny, fractions)
    truncations("bigtiff.tif", big, (0.1, 0.5, 0.9))
    truncations("hyperstack.tif", hyper, (0.3, 0.6, 0.95))
    corpus["tiff_bad_magic.tif"] = b"II\x2b\x01" + tiny[4:]
    corpus["tiff_empty.tif"] = b""
    corpus["tiff_ifd_past_end.tif"] = stack(first_ifd=1 << 30)
    corpus["tiff_ifd_odd_offset_past_end.tif"] = stack(first_ifd=len(tiny) - 3)
    # An IFD loop ends the page list (the pages before it stand, io/tiff.cpp): in ImageJ
    # files declaring more images than that, the loop is an error.
    many = IMAGEJ.replace("slices=2", "slices=200").replace("images=8", "images=800")
    corpus["tiff_cyclic_ifds.tif"] = stack(n=3, w=3, h=2, description=many, cyclic=True)
    corpus["tiff_self_cyclic_ifd.tif"] = stack(n=1, w=3, h=2, description=many, cyclic=True)
    corpus["bigtiff_cyclic_ifds.tif"] = stack(n=3, w=3, h=2, description=many, big=True, cyclic=True)
    corpus["bigtiff_ifd_past_end.tif"] = stack(big=True, first_ifd=1 << 40)

    def page(**kw):
        p = {"width": 4, "height": 3, "bits": 16, "pixels": plane16(4, 3, 0)}
        p.update(kw)
        return p

    corpus["tiff_zero_width.tif"] = tiff([page(width=0)])
    corpus["tiff_zero_height.tif"] = tiff([page(height=0)])
    corpus["tiff_huge_dimensions.tif"] = tiff([page(width=0xFFFFFFFF, height=0xFFFFFFFF)])
    corpus["tiff_overflowing_plane.tif"] = tiff([page(width=1 << 20, height=1 << 20)])
    corpus["tiff_strip_past_end.tif"] = tiff([page(strip_offset=1 << 30)])
    n = len(tiff([page()]))
    corpus["tiff_strip_overlaps_end.tif"] = tiff([page(strip_offset=n - 5)])
    corpus["tiff_strip_bytes_far_beyond_file.tif"] = tiff([page(strip_offset=n - 5, strip_bytes=1 << 30)])
    corpus["tiff_bits_13.tif"] = tiff([page(bits=13)])
    corpus["tiff_bits_zero.tif"] = tiff([page(bits=0)])
    corpus["tiff_samples_zero.tif"] = tiff([page(samples=0)])
    corpus["tiff_mixed_page_sizes.tif"] = tiff([page(), page(width=3, pixels=plane16(3, 3, 0))])
    corpus["tiff_entry_count_huge.tif"] = patch(tiny, int.from_bytes(tiny[4:8], "little"), le(0xFFFF, 2))
    corpus["hyperstack_images_overflow.tif"] = stack(n=8, w=3, h=2, description=IMAGEJ.replace(
        "images=8", "images=2147483647").replace("frames=2", "frames=1073741824"))
    corpus["hyperstack_more_images_than_pages.tif"] = stack(n=8, w=3, h=2, description=IMAGEJ.replace(
        "slices=2", "slices=200").replace("images=8", "images=800"))
    corpus["hyperstack_zero_channels.tif"] = stack(n=8, w=3, h=2, description=IMAGEJ.replace(
        "channels=2", "channels=0"))
    corpus["hyperstack_negative_frames.tif"] = stack(n=8, w=3, h=2, description=IMAGEJ.replace(
        "frames=2", "frames=-2"))

    # OME-TIFF: XML broken, sizes beyond the pages.
    truncations("ome.ome.tif", omef, (0.2, 0.6, 0.97))
    xml = ome_xml()
    corpus["ome_bad_xml.ome.tif"] = ome(xml[:len(xml) // 2])
    corpus["ome_unclosed_tag.ome.tif"] = ome(xml.replace("</Pixels>", ""))
    corpus["ome_no_pixels.ome.tif"] = ome(xml.replace("<Pixels", "<Pixel").replace("</Pixels>", "</Pixel>"))
    corpus["ome_size_beyond_pages.ome.tif"] = ome(ome_xml('SizeX="3" SizeY="2" SizeZ="2000" SizeC="2" SizeT="1"'))
    corpus["ome_size_overflow.ome.tif"] = ome(ome_xml(
        'SizeX="3" SizeY="2" SizeZ="2147483647" SizeC="2147483647" SizeT="2147483647"'))
    corpus["ome_size_zero.ome.tif"] = ome(ome_xml('SizeX="3" SizeY="2" SizeZ="0" SizeC="2" SizeT="1"'))
    corpus["ome_size_mismatch.ome.tif"] = ome(ome_xml('SizeX="300" SizeY="2" SizeZ="2" SizeC="2" SizeT="1"'))
    corpus["ome_size_negative.ome.tif"] = ome(ome_xml('SizeX="3" SizeY="2" SizeZ="-2" SizeC="2" SizeT="1"'))
    corpus["ome_tiffdata_ifd_past_end.ome.tif"] = ome(ome_xml(tiffdata='<TiffData IFD="1000000" PlaneCount="4"/>'))

    # LSM: info block broken.
    corpus["lsm_bad_magic.lsm"] = lsm(lsm_info(magic=0x12345678))
    corpus["lsm_zero_planes.lsm"] = lsm(lsm_info(nz=0))
    corpus["lsm_more_planes_than_pages.lsm"] = lsm(lsm_info(nz=1000, nt=1000))
    corpus["lsm_dimensions_overflow.lsm"] = lsm(lsm_info(nx=0x7FFFFFFF, ny=0x7FFFFFFF, nz=0x7FFFFFFF))
    corpus["lsm_short_info.lsm"] = lsm(lsm_info()[:40])
    truncations("lsm.lsm", lsmf, (0.3, 0.8))

    # NRRD: header fields and data.
    truncations("nrrd.nrrd", nrrdf, (0.05, 0.3, 0.6, 0.8, 0.95))
    corpus["nrrd_bad_magic.nrrd"] = b"NRRX" + nrrdf[4:]
    corpus["nrrd_zero_size.nrrd"] = nrrd(NRRD_HEAD.replace("sizes: 4 3 2", "sizes: 4 0 2"), NRRD_DATA)
    corpus["nrrd_negative_size.nrrd"] = nrrd(NRRD_HEAD.replace("sizes: 4 3 2", "sizes: 4 -3 2"), NRRD_DATA)
    corpus["nrrd_sizes_overflow.nrrd"] = nrrd(NRRD_HEAD.replace(
        "sizes: 4 3 2", "sizes: 4294967296 4294967296 4294967296"), NRRD_DATA)
    corpus["nrrd_sizes_far_beyond_file.nrrd"] = nrrd(NRRD_HEAD.replace("sizes: 4 3 2", "sizes: 4096 4096 4096"),
                                                     NRRD_DATA)
    corpus["nrrd_dimension_9.nrrd"] = nrrd(NRRD_HEAD.replace("dimension: 3", "dimension: 9"), NRRD_DATA)
    corpus["nrrd_bad_type.nrrd"] = nrrd(NRRD_HEAD.replace("unsigned short", "quaternion"), NRRD_DATA)
    corpus["nrrd_bad_encoding.nrrd"] = nrrd(NRRD_HEAD.replace("encoding: raw", "encoding: rle"), NRRD_DATA)
    corpus["nrrd_gzip_garbage.nrrd"] = nrrd(NRRD_HEAD.replace("encoding: raw", "encoding: gzip"), b"\x1f\x8b" + NRRD_DATA)
    corpus["nrrd_gzip_short.nrrd"] = nrrd(NRRD_HEAD.replace("encoding: raw", "encoding: gzip"),
                                          zlib.compress(NRRD_DATA[:10]))
    corpus["nrrd_bzip2_garbage.nrrd"] = nrrd(NRRD_HEAD.replace("encoding: raw", "encoding: bzip2"), b"BZh9" + NRRD_DATA)
    corpus["nrrd_detached_missing.nhdr"] = (NRRD_HEAD + "\ndata file: nowhere.raw\n").encode()
    corpus["nrrd_byte_skip_past_end.nrrd"] = nrrd(NRRD_HEAD + "\nbyte skip: 1000000000", NRRD_DATA)
    corpus["nrrd_line_skip_past_end.nrrd"] = nrrd(NRRD_HEAD + "\nline skip: 1000000000", NRRD_DATA)
    corpus["nrrd_bad_spacing.nrrd"] = nrrd(NRRD_HEAD.replace("spacings: 0.5 0.5 2", "spacings: 0.5 nan -1"), NRRD_DATA)
    corpus["nrrd_header_only.nrrd"] = b"NRRD0004\n"

    # CZI: segments, directory, subblocks.
    truncations("czi.czi", czif, (0.01, 0.1, 0.25, 0.5, 0.75, 0.9, 0.99))
    corpus["czi_bad_magic.czi"] = czi(magic="ZISRAWFILX")
    corpus["czi_directory_past_end.czi"] = czi(dir_pos=1 << 40)
    corpus["czi_directory_points_at_metadata.czi"] = czi(dir_pos=32 + 80)
    corpus["czi_entry_count_huge.czi"] = czi(count=0x7FFFFFFF)
    corpus["czi_no_blocks.czi"] = czi(blocks=[])
    corpus["czi_zero_size_block.czi"] = czi(blocks=[([("X", 0, 0), ("Y", 0, 3)], b"")])
    corpus["czi_huge_block.czi"] = czi(blocks=[([("X", 0, 1 << 30), ("Y", 0, 1 << 30), ("C", 0, 1)], plane16(4, 3, 0))])
    corpus["czi_negative_start.czi"] = czi(blocks=[
        ([("X", 0, 4), ("Y", 0, 3), ("Z", 0, 1)], plane16(4, 3, 0)),
        ([("X", 0, 4), ("Y", 0, 3), ("Z", -2147483647 & 0xFFFFFFFF, 1)], plane16(4, 3, 0))])
    corpus["czi_short_block_data.czi"] = czi(blocks=[([("X", 0, 4), ("Y", 0, 3)], plane16(4, 3, 0)[:5])])
    corpus["czi_bad_xml.czi"] = czi(xml=CZI_XML[:60])
    corpus["czi_plane_index_huge.czi"] = czi(blocks=[
        ([("X", 0, 4), ("Y", 0, 3), ("Z", 0, 1)], plane16(4, 3, 0)),
        ([("X", 0, 4), ("Y", 0, 3), ("Z", 1 << 30, 1)], plane16(4, 3, 0))])

    # ND2: chunk map, attributes, frames.
    truncations("nd2.nd2", nd2f, (0.01, 0.2, 0.5, 0.8, 0.97, 0.995))
    corpus["nd2_bad_magic.nd2"] = b"\x00\x00\x00\x00" + nd2f[4:]
    corpus["nd2_map_past_end.nd2"] = nd2(map_pos=1 << 40)
    corpus["nd2_map_at_zero.nd2"] = nd2(map_pos=0)
    corpus["nd2_zero_width.nd2"] = nd2(w=0)
    corpus["nd2_huge_dimensions.nd2"] = nd2(w=1 << 20, h=1 << 20)
    corpus["nd2_short_frames.nd2"] = nd2(frame_bytes=4)
    corpus["nd2_row_bytes_too_small.nd2"] = nd2(width_bytes=2)
    corpus["nd2_sequence_count_huge.nd2"] = nd2(seq=2).replace(lv_u32("uiSequenceCount", 2),
                                                                 lv_u32("uiSequenceCount", 0xFFFFFFFF))
    corpus["nd2_zero_components.nd2"] = nd2(comps=0, width_bytes=6)

    # OIB: compound file structure, settings, streams.
    truncations("oib.oib", oibf, (0.05, 0.3, 0.6, 0.9, 0.99))
    corpus["oib_bad_signature.oib"] = b"\xD0\xCF\x11\xE0\x00\x00\x00\x00" + oibf[8:]
    corpus["oib_fat_past_end.oib"] = oib(fat_sector_override=100000)
    corpus["oib_directory_past_end.oib"] = oib(dir_start_override=100000)
    corpus["oib_cyclic_directory_chain.oib"] = oib(cyclic_fat=True)
    corpus["oib_no_info.oib"] = oib(info="[Nothing]\r\n")
    corpus["oib_plane_type_differs.oib"] = oib(planes=[plane_tiff(0, 0)] * 3 + [
        tiff([{"width": 3, "height": 2, "bits": 8, "pixels": bytes(6)}])])
    corpus["oib_plane_not_tiff.oib"] = oib(planes=[b"not a tiff at all"] * 4)
    corpus["oib_plane_size_differs.oib"] = oib(planes=[plane_tiff(0, 0)] * 3 + [
        tiff([{"width": 5, "height": 5, "pixels": plane16(5, 5, 0)}])])

    # OIF: settings text and its folder.
    settings, files = oif_folder()
    seeds[("oif_fuzz", "valid_utf8.txt")] = OIF_SETTINGS.encode() + b"\nFLUORAY-TIFF\n" + plane_tiff(1, 1)
    corpus["oif_missing_folder.oif"] = settings
    s, f = oif_folder(drop="s_C002Z002.tif")
    corpus["oif_missing_plane.oif"] = s
    corpus["oif_missing_plane.oif.files"] = f
    s, f = oif_folder(planes={"s_C001Z002.tif": b"II*\x00garbage"})
    corpus["oif_broken_plane.oif"] = s
    corpus["oif_broken_plane.oif.files"] = f
    s, f = oif_folder(planes={"s_C002Z001.tif": tiff([{"width": 5, "height": 5, "pixels": plane16(5, 5, 0)}])})
    corpus["oif_plane_size_differs.oif"] = s
    corpus["oif_plane_size_differs.oif.files"] = f
    s, f = oif_folder(planes={"s_C002Z002.tif": tiff([{"width": 3, "height": 2, "bits": 8, "pixels": bytes(6)}])})
    corpus["oif_plane_type_differs.oif"] = s
    corpus["oif_plane_type_differs.oif.files"] = f
    s, f = oif_folder(planes={"s_C001Z001.tif": b""})
    corpus["oif_empty_plane.oif"] = s
    corpus["oif_empty_plane.oif.files"] = f
    corpus["oif_empty_folder.oif"] = s
    corpus["oif_empty_folder.oif.files"] = {"notes.txt": b"no plane files here\n"}
    corpus["oif_odd_utf16.oif"] = utf16(OIF_SETTINGS)[:101]

    # FluoRender projects (.vrp): missing data, bad values and structure.
    corpus["vrp_missing_data.vrp"] = vrp(path="nowhere/missing.tif")
    corpus["vrp_broken_data.vrp"] = vrp(path="czi_directory_past_end.czi")
    corpus["vrp_bad_alpha.vrp"] = vrp(props="alpha=banana\n")
    corpus["vrp_no_equals.vrp"] = vrp(props="this line has no equals sign\n")
    corpus["vrp_unclosed_section.vrp"] = b"[views\nnum=1\n"
    corpus["vrp_huge_volume_count.vrp"] = vrp().replace(b"[data/volume]\nnum=1", b"[data/volume]\nnum=2147483647")
    corpus["vrp_layer_names_unknown_volume.vrp"] = vrp().replace(b"vol_0=v", b"vol_0=w")
    corpus["vrp_empty.vrp"] = b""
    truncations("vrp.vrp", vrp(), (0.1, 0.5, 0.8))

    # Scene JSON and keyframes.
    corpus["scene_bad_json.json"] = scene()[:40]
    corpus["scene_not_an_object.json"] = b"[1, 2, 3]\n"
    corpus["scene_missing_data.json"] = scene(channel='{"file": "nowhere/missing.tif"}')
    corpus["scene_broken_data.json"] = scene(channel='{"file": "czi_directory_past_end.czi"}')
    corpus["scene_unknown_key.json"] = scene(channel='{"file": "tiny.tif", "alhpa": 0.5}')
    corpus["scene_alpha_out_of_range.json"] = scene(channel='{"file": "tiny.tif", "alpha": 1.5}')
    corpus["scene_zero_size.json"] = scene(view='{"size": [0, 0]}')
    corpus["scene_huge_size.json"] = scene(view='{"size": [2147483647, 2147483647]}')
    corpus["scene_negative_channel.json"] = scene(channel='{"file": "tiny.tif", "channel": -5}')
    corpus["scene_channel_beyond_file.json"] = scene(channel='{"file": "tiny.tif", "channel": 1000000}')
    corpus["scene_wrong_version.json"] = scene().replace(b'"version": 1', b'"version": 99')
    corpus["scene_deep_nesting.json"] = b"[" * 5000 + b"]" * 5000
    corpus["scene_nan.json"] = scene(channel='{"file": "tiny.tif", "alpha": NaN}')
    corpus["keyframes_not_a_list.json"] = scene(extra=', "keyframes": 7')
    corpus["keyframes_bad_key.json"] = scene(extra=', "keyframes": [{"frame": 0, "camera": {"azimuht": 1}}]')
    corpus["keyframes_negative_frame.json"] = scene(extra=', "keyframes": [{"frame": -1, "camera": {"azimuth": 1}}]')
    corpus["keyframes_duplicate_frame.json"] = scene(
        extra=', "keyframes": [{"frame": 3, "camera": {"zoom": 1}}, {"frame": 3, "camera": {"zoom": 2}}]')
    corpus["keyframes_bad_easing.json"] = scene(extra=', "keyframes": [{"frame": 0, "easing": "bouncy"}]')
    corpus["keyframes_huge_frame.json"] = scene(extra=', "keyframes": [{"frame": 1e300}]')
    truncations("scene.json", scene(extra=KEYS), (0.3, 0.7, 0.98))

    # Leica LIF and LOF (io/lif.h, io/lof.h): a 4 x 3 u8 image, 2 x 3 um.
    plane = leica_image()
    pixels = bytes(range(12))
    liff = lif([("plane", plane, pixels, None)])
    loff = lof(plane, pixels)
    seeds[("lif_fuzz", "valid.lif")] = liff
    seeds[("lif_fuzz", "valid.lof")] = loff
    seeds[("lif_fuzz", "valid_bare.lof")] = lof(plane, pixels, bare=True)
    two = leica_image(dims=((1, 2, 1e-6, 2), (2, 2, 1e-6, 4), (3, 2, 2e-6, 8), (10, 2, 0, 16)),
                      channels=((12, 0, "Red"), (12, 0, "Blue")))
    seeds[("lif_fuzz", "valid_tiles.lif")] = lif([("tiles", two, bytes(32), None),
                                                  ("xz", leica_image(dims=((1, 4, 3e-6, 1), (3, 2, 1e-6, 4))), bytes(8), None)])
    truncations("lif.lif", liff, (0.3, 0.9))
    corpus["lif_bad_magic.lif"] = lif([("plane", plane, pixels, None)], header_magic=0x71)
    corpus["lif_bad_xml.lif"] = lif([], xml="<LMSDataContainerHeader><Element")
    corpus["lif_no_images.lif"] = lif([])
    corpus["lif_stated_size_beyond_block.lif"] = lif([("plane", plane, pixels, 13)])
    corpus["lif_strides_beyond_memory.lif"] = lif([("plane", leica_image(dims=((1, 4, 3e-6, 1), (2, 3000, 2e-6, 4))), pixels, None)])
    corpus["lif_zero_elements.lif"] = lif([("plane", leica_image(dims=((1, 0, 3e-6, 1), (2, 3, 2e-6, 4))), pixels, None)])
    corpus["lif_huge_elements.lif"] = lif([("plane", leica_image(dims=((1, 1 << 40, 3e-6, 1), (2, 3, 2e-6, 4))), pixels, None)])
    corpus["lif_xz_scan.lif"] = lif([("xz", leica_image(dims=((1, 4, 3e-6, 1), (3, 3, 2e-6, 4))), pixels, None)])
    corpus["lif_lambda_sweep.lif"] = lif([("lambda", leica_image(dims=((1, 2, 1e-6, 1), (2, 2, 1e-6, 2), (5, 3, 1e-7, 4))), pixels, None)])
    corpus["lif_24_bit_samples.lif"] = lif([("plane", leica_image(channels=((24, 0, "Gray"),)), pixels, None)])
    corpus["lif_missing_block.lif"] = liff.replace(u16le('MemoryBlockID="MemBlock_1"'), u16le('MemoryBlockID="MemBlock_7"'))
    # The last block's u64 size: before its 0x2a, name length, name (MemBlock_1) and data.
    at = len(liff) - 12 - 20 - 4 - 1 - 8
    corpus["lif_block_size_past_end.lif"] = liff[:at] + le(1 << 40, 8) + liff[at + 8:]
    truncations("lof.lof", loff, (0.3, 0.9))
    corpus["lof_wrong_type_name.lof"] = lof(plane, pixels, type_name="LMS_Other_File!")
    corpus["lof_memory_past_end.lof"] = lof(plane, pixels, size=1 << 40)
    corpus["lof_no_xml_block.lof"] = loff[:13 + 30 + 19 + 12]
    corpus["lof_bad_xml.lof"] = lof("<Image><ImageDescription", pixels)
    corpus["lof_no_image.lof"] = lof("<Nothing/>", pixels, bare=True)
    corpus["lof_strides_beyond_memory.lof"] = lof(leica_image(dims=((1, 4, 3e-6, 1), (2, 30, 2e-6, 4))), pixels)
    corpus["lof_xz_scan.lof"] = lof(leica_image(dims=((1, 4, 3e-6, 1), (3, 3, 2e-6, 4))), pixels)

    # MRC (io/mrc.h): a 3 x 2 x 2 int16 map.
    mrcf = mrc()
    seeds[("mrc_fuzz", "valid.mrc")] = mrcf
    seeds[("mrc_fuzz", "valid_permuted_float.mrc")] = mrc(mode=2, mapcrs=(3, 1, 2), data=struct.pack("<12f", *range(12)))
    truncations("mrc.mrc", mrcf, (0.1, 0.5, 0.99))
    corpus["mrc_complex_mode.mrc"] = mrc(mode=4, data=bytes(96))
    corpus["mrc_unknown_mode.mrc"] = mrc(mode=7)
    corpus["mrc_axes_not_permutation.mrc"] = mrc(mapcrs=(1, 1, 3))
    corpus["mrc_zero_size.mrc"] = mrc(nx=0)
    corpus["mrc_negative_size.mrc"] = mrc(ny=-2)
    corpus["mrc_huge_size.mrc"] = mrc(nx=1 << 24, ny=1 << 24, nz=1 << 24)
    corpus["mrc_extended_header_past_end.mrc"] = mrc(nsymbt=1 << 30)

    # PNG and PrairieView seeds (the broken ones are in tests/io/corpus/).
    seeds[("plane_image_fuzz", "valid.png")] = png()
    seeds[("plane_image_fuzz", "valid_rgb16.png")] = png(w=2, h=2, bits=16, colour=2, rows=b"".join(
        b"\0" + bytes(range(12)) for _ in range(2)))
    seeds[("pvxml_fuzz", "valid.xml")] = PVXML

    # Meshes (rendered with tiny.tif through --mesh).
    corpus["mesh_obj_index_out_of_range.obj"] = OBJ + b"f 1 2 99\n"
    corpus["mesh_obj_index_zero.obj"] = OBJ + b"f 0 1 2\n"
    corpus["mesh_obj_index_overflow.obj"] = OBJ + b"f 1 2 99999999999999999999\n"
    corpus["mesh_obj_negative_past_start.obj"] = OBJ + b"f -1 -2 -9\n"
    corpus["mesh_obj_bad_number.obj"] = b"v 0 0 zero\n" + OBJ
    corpus["mesh_obj_two_corners.obj"] = OBJ + b"f 1 2\n"
    corpus["mesh_obj_no_faces.obj"] = b"v 0 0 0\nv 1 0 0\n"
    corpus["mesh_obj_truncated_line.obj"] = OBJ[:-4]
    corpus["mesh_obj_bad_mtl.obj"] = b"mtllib mesh_obj_bad.mtl\nusemtl red\n" + OBJ
    corpus["mesh_obj_bad.mtl"] = None  # written beside its OBJ (not a test case: see the test)
    corpus["mesh_ply_bad_magic.ply"] = b"plx" + ply_ascii()[3:]
    corpus["mesh_ply_count_far_beyond_file.ply"] = ply_binary(nv=1 << 30)
    corpus["mesh_ply_face_count_far_beyond_file.ply"] = ply_binary(nf=0x7FFFFFFF)
    corpus["mesh_ply_index_out_of_range.ply"] = ply_binary(faces=((0, 1, 7),))
    corpus["mesh_ply_negative_index.ply"] = ply_binary(faces=((0, 1, 0xFFFFFFFF),))
    corpus["mesh_ply_list_count_zero.ply"] = ply_binary(faces=((),))
    corpus["mesh_ply_ascii_short.ply"] = ply_ascii(body="0 0 0\n1 0 0\n")
    corpus["mesh_ply_bad_format.ply"] = ply_ascii().replace(b"ascii", b"binary_middle_endian")
    corpus["mesh_ply_no_end_header.ply"] = ply_ascii().replace(b"end_header", b"end_headr")
    truncations("mesh_ply.ply", ply_binary(), (0.5, 0.9, 0.98))
    corpus["mesh_stl_count_far_beyond_file.stl"] = stl_binary(n=0x7FFFFFFF, triangles=1)
    corpus["mesh_stl_truncated.stl"] = stl_binary(n=3, triangles=2)
    corpus["mesh_stl_zero_triangles.stl"] = stl_binary(n=0)
    corpus["mesh_stl_ascii_unterminated.stl"] = STL_ASCII[:len(STL_ASCII) // 2]
    corpus["mesh_stl_ascii_bad_vertex.stl"] = STL_ASCII.replace(b"vertex 1 0 0", b"vertex 1 zero 0")
    corpus["mesh_stl_empty.stl"] = b""


# ---------------------------------------------------------------------------- OME-Zarr, IMS
ZYX = [{"name": a, "type": "space", "unit": "micrometer"} for a in "zyx"]


def zarr_store(compressor=None, chunk=None, zarray_edit=None, axes=None, levels=1, scales=None):
    """A folder {relative path: bytes}: an OME-Zarr v2 image of 2x3x4 u8 voxels, one chunk."""
    import json
    raw = bytes(range(24))
    files = {".zgroup": b'{"zarr_format": 2}'}
    datasets = []
    for l in range(levels):
        shape = [2, 3, 4] if l == 0 else [2, 3, 2]
        za = {"zarr_format": 2, "shape": shape, "chunks": [2, 3, 4], "dtype": "|u1",
              "compressor": compressor, "fill_value": 0, "order": "C", "filters": None}
        if zarray_edit:
            za.update(zarray_edit)
        files["%d/.zarray" % l] = json.dumps(za).encode()
        data = raw if chunk is None else chunk
        if compressor and compressor.get("id") == "zlib" and chunk is None:
            data = zlib.compress(raw)
        files["%d/0.0.0" % l] = data
        sc = (scales or [[1, 1, 1], [1, 1, 2]])[l]
        datasets.append({"path": str(l), "coordinateTransformations": [{"type": "scale", "scale": sc}]})
    files[".zattrs"] = json.dumps({"multiscales": [{"version": "0.4", "axes": axes or ZYX,
                                                    "datasets": datasets}]}).encode()
    return files


def multiscale_cases():
    corpus["zarr_truncated_chunk.zarr"] = zarr_store(chunk=bytes(range(20)))
    corpus["zarr_corrupt_zlib_chunk.zarr"] = zarr_store(compressor={"id": "zlib"},
                                                        chunk=zlib.compress(bytes(range(24)))[:9])
    corpus["zarr_unknown_codec.zarr"] = zarr_store(compressor={"id": "lzma"})
    corpus["zarr_rank_mismatch.zarr"] = zarr_store(axes=ZYX[1:])
    corpus["zarr_chunks_rank.zarr"] = zarr_store(zarray_edit={"chunks": [2, 3]})
    corpus["zarr_level_not_halving.zarr"] = zarr_store(levels=2, scales=[[1, 1, 1], [1, 1, 4]])
    corpus["zarr_bad_json.zarr"] = dict(zarr_store(), **{"0/.zarray": b'{"shape": [2, '})
    # IMS: the valid two-level seed (written through libhdf5 by the fuzz seeds' writer,
    # tests/io/ims_writer.h), truncated, and with its DataSet group renamed (HDF5, not Imaris).
    seed = os.path.join(SEEDS, "ims_fuzz", "two_levels_u8.ims")
    if os.path.exists(seed):
        data = open(seed, "rb").read()
        truncations("ims.ims", data, (0.3, 0.7))
        corpus["ims_not_imaris.ims"] = data.replace(b"DataSet\x00", b"DataSex\x00")


def write():
    if os.path.isdir(BROKEN):
        shutil.rmtree(BROKEN)
    os.makedirs(BROKEN)
    for name, data in corpus.items():
        path = os.path.join(BROKEN, name)
        if name == "mesh_obj_bad.mtl":
            data = b"newmtl red\nKd 1 zero 0\n"
        if isinstance(data, dict):
            os.makedirs(path)
            for n, d in data.items():
                os.makedirs(os.path.dirname(os.path.join(path, n)), exist_ok=True)
                with open(os.path.join(path, n), "wb") as f:
                    f.write(d)
        else:
            with open(path, "wb") as f:
                f.write(data)
    # The valid volume the scenes, projects and meshes refer to.
    with open(os.path.join(BROKEN, "tiny.tif"), "wb") as f:
        f.write(stack())
    for (target, name), data in seeds.items():
        d = os.path.join(SEEDS, target)
        os.makedirs(d, exist_ok=True)
        with open(os.path.join(d, name), "wb") as f:
            f.write(data)


if __name__ == "__main__":
    build()
    multiscale_cases()
    write()
    cases = [n for n, d in corpus.items() if not isinstance(d, dict) and not n.endswith(".mtl")]
    print("%d broken files in %s, %d seeds in %s" % (len(cases), BROKEN, len(seeds), SEEDS))
