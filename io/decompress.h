// Decompression with an output bound, for the readers' compressed blocks: the exact
// output size is known from the file's header, and no buffer grows past what the
// compressed bytes can justify, so a lying header cannot make a reader allocate.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace fluoray {

// Decompresses a zlib or gzip stream (header auto-detected, concatenated gzip members
// accepted) into exactly dstBytes bytes; throws naming `name` when the stream is corrupt
// or its length differs.
void InflateExact(const std::string &name, const uint8_t *src, size_t srcBytes, void *dst,
                  size_t dstBytes);
// Decompresses bzip2 into exactly `expected` bytes; the buffer grows only as the stream
// produces output, so a lying header cannot make it allocate more than the data hold.
void Bunzip2(const std::string &name, const uint8_t *src, size_t srcBytes, size_t expected,
             std::vector<uint8_t> *dst);
// A zstd frame, as stored in CZI subblocks.
void ZstdExact(const std::string &name, const uint8_t *src, size_t srcBytes, void *dst,
               size_t dstBytes);

// The largest decompressed size a compressed input of srcBytes can justify for
// allocation: deflate's own limit is 1032:1; other codecs get the same generous ratio
// plus a megabyte.
uint64_t MaxInflatedBytes(uint64_t srcBytes);

}  // namespace fluoray
