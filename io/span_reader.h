// The fast route from an uncompressed file into volumes: every reader whose voxels lie in
// the file exactly as fluoray stores them (NRRD raw, uncompressed TIFF strips) describes
// where they are as spans and lets ReadSpans move them.
//
// Why it is not a plain read() into the volume: a fresh 1 GiB volume costs its page
// faults (the kernel zeroes every page) and, through the page cache, a second copy and a
// second gigabyte of memory. ReadSpans reads a cold file with O_DIRECT in 4 MiB aligned
// chunks into a small bounce buffer per thread, copies each piece to its volume while it
// is in cache and measures the u8/u16 range on the way; two to four threads keep the
// device busy while others fault and copy. A file that is mostly in the page cache
// already (mincore), a small read, or a file system that refuses O_DIRECT is read with
// pread() straight into the volumes instead.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/dataset.h"
#include "io/samples.h"

namespace fluoray {

// `bytes` bytes at file offset `offset` that land unchanged in volume `volume` of the
// dataset, from its byte `at` on.
struct FileSpan {
    uint64_t offset = 0, bytes = 0;
    size_t volume = 0;
    uint64_t at = 0;
};

// True when the spans cover every byte of every volume of the dataset exactly once (what
// ReadSpans requires); for readers whose files may leave gaps (CZI mosaics).
bool SpansTile(const std::vector<FileSpan> &spans, const Dataset &dataset);

// How ReadSpans moves the bytes: Auto picks as the file comment says; Direct (O_DIRECT
// and threads whatever the size or cache state, still pread where the file system
// refuses O_DIRECT), Buffered (threaded pread) and Map (below, whatever the size or cache
// state and the process setting) exist so that tests reach each.
//
// Map: where each volume is one span whose file offset is a multiple of 64 bytes, the
// volumes borrow a private mapping of the file (VoxelBuffer::Borrow; copy on write)
// instead of being read: pages already in the page cache are neither zeroed nor copied,
// and the range scan, in parallel, is the only pass over them. Auto maps a mostly cached
// file of 32 MiB or more only when MapCachedFiles(true) was called: a mapped file that
// another program shortens while the volume lives ends the process (SIGBUS), so one-shot
// commands (fluoray render, movie) opt in and a long-running server does not.
enum class SpanRoute { Auto, Direct, Buffered, Map };

// Lets ReadSpans's Auto route map cached files in this process (off by default).
void MapCachedFiles(bool on);

// Reads the spans of the file `path` into the dataset's allocated volumes. The spans must
// cover every volume exactly once (each byte of each volume by one span; spans may share
// file bytes); dataMin/dataMax of every u8/u16 volume are set from the voxels read, f32
// volumes are left to FinishDataset. Throws fluoray::Error naming `path` when the spans
// do not tile the volumes, the file ends early or a read fails.
void ReadSpans(const std::string &path, const std::vector<FileSpan> &spans, Dataset *dataset,
               SpanRoute route = SpanRoute::Auto);

}  // namespace fluoray
