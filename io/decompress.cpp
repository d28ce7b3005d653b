#include "io/decompress.h"

#include <bzlib.h>
#include <zlib.h>
#include <zstd.h>

#include <algorithm>
#include <cstring>

#include "core/error.h"

namespace fluoray {

uint64_t MaxInflatedBytes(uint64_t srcBytes) {
    uint64_t m = (uint64_t(1) << 40);
    if (srcBytes > m / 1032) return m;
    return srcBytes * 1032 + (1u << 20);
}

void InflateExact(const std::string &name, const uint8_t *src, size_t srcBytes, void *dst,
                  size_t dstBytes) {
    z_stream zs{};
    if (inflateInit2(&zs, 15 + 32) != Z_OK) throw FileError(name, "zlib: cannot initialise");
    uint8_t *out = static_cast<uint8_t *>(dst);
    // zlib counts in uInt: feed and drain in pieces of at most 1 GiB. Once the output is
    // full, a one-byte probe tells a stream that ends from one that holds more.
    const size_t kStep = size_t(1) << 30;
    size_t inPos = 0, outPos = 0;
    uint8_t probe;
    bool probing = false;
    int ret = Z_OK;
    while (true) {
        if (zs.avail_in == 0 && inPos < srcBytes) {
            zs.next_in = const_cast<Bytef *>(src + inPos);
            zs.avail_in = uInt(std::min(srcBytes - inPos, kStep));
            inPos += zs.avail_in;
        }
        if (zs.avail_out == 0) {
            probing = outPos == dstBytes;
            size_t n = probing ? 1 : std::min(dstBytes - outPos, kStep);
            zs.next_out = probing ? &probe : out + outPos;
            zs.avail_out = uInt(n);
            if (!probing) outPos += n;
        }
        ret = inflate(&zs, Z_NO_FLUSH);
        if (probing && zs.avail_out == 0) {
            inflateEnd(&zs);
            throw FileError(name, "compressed data hold more than the expected " +
                                      std::to_string(dstBytes) + " bytes");
        }
        if (ret == Z_STREAM_END) {
            // Concatenated gzip members: go on when another member header follows.
            size_t left = zs.avail_in + (srcBytes - inPos);
            const uint8_t *next = zs.next_in;
            if (left >= 2 && zs.avail_in >= 2 && next[0] == 0x1f && next[1] == 0x8b &&
                !(outPos == dstBytes && zs.avail_out == 0) && inflateReset(&zs) == Z_OK)
                continue;
            break;
        }
        if (ret != Z_OK) break;
    }
    size_t produced = probing ? dstBytes : outPos - zs.avail_out;
    std::string msg = zs.msg ? zs.msg : "";
    inflateEnd(&zs);
    if (ret != Z_STREAM_END && ret != Z_BUF_ERROR)
        throw FileError(name, "corrupt zlib/gzip data" + (msg.empty() ? "" : ": " + msg));
    if (produced != dstBytes)
        throw FileError(name, "truncated: compressed data hold " + std::to_string(produced) +
                                  " bytes, expected " + std::to_string(dstBytes));
}

void Bunzip2(const std::string &name, const uint8_t *src, size_t srcBytes, size_t expected,
             std::vector<uint8_t> *dst) {
    bz_stream bs{};
    if (BZ2_bzDecompressInit(&bs, 0, 0) != BZ_OK) throw FileError(name, "bzip2: cannot initialise");
    // The output grows only as the stream produces bytes (bzip2's ratio has no useful
    // bound), up to `expected`; one byte of slack tells "more than expected".
    const size_t kStep = size_t(1) << 30;
    dst->assign(std::min<size_t>(expected + 1, size_t(16) << 20), 0);
    size_t inPos = 0, outPos = 0;
    int ret = BZ_OK;
    while (true) {
        if (outPos == dst->size()) {
            if (dst->size() > expected) break;
            dst->resize(std::min<size_t>(expected + 1, std::max<size_t>(dst->size() * 2, 1)));
        }
        size_t inChunk = std::min(srcBytes - inPos, kStep);
        size_t outChunk = std::min(dst->size() - outPos, kStep);
        bs.next_in = reinterpret_cast<char *>(const_cast<uint8_t *>(src + inPos));
        bs.avail_in = unsigned(inChunk);
        bs.next_out = reinterpret_cast<char *>(dst->data() + outPos);
        bs.avail_out = unsigned(outChunk);
        ret = BZ2_bzDecompress(&bs);
        size_t produced = outChunk - bs.avail_out, consumed = inChunk - bs.avail_in;
        inPos += consumed;
        outPos += produced;
        if (ret == BZ_STREAM_END) {
            // Concatenated bzip2 streams (as pbzip2 writes them).
            if (srcBytes - inPos >= 3 && std::memcmp(src + inPos, "BZh", 3) == 0) {
                BZ2_bzDecompressEnd(&bs);
                bs = bz_stream{};
                if (BZ2_bzDecompressInit(&bs, 0, 0) != BZ_OK) break;
                continue;
            }
            break;
        }
        if (ret != BZ_OK) break;
        if (produced == 0 && consumed == 0) break;  // the input ended mid-stream
    }
    BZ2_bzDecompressEnd(&bs);
    if (outPos > expected)
        throw FileError(name, "compressed data hold more than the expected " +
                                  std::to_string(expected) + " bytes");
    if (ret != BZ_STREAM_END && ret != BZ_OK)
        throw FileError(name, "corrupt bzip2 data (code " + std::to_string(ret) + ")");
    if (outPos != expected)
        throw FileError(name, "truncated: compressed data hold " + std::to_string(outPos) +
                                  " bytes, expected " + std::to_string(expected));
    dst->resize(expected);
}

void ZstdExact(const std::string &name, const uint8_t *src, size_t srcBytes, void *dst,
               size_t dstBytes) {
    size_t r = ZSTD_decompress(dst, dstBytes, src, srcBytes);
    if (ZSTD_isError(r))
        throw FileError(name, std::string("corrupt zstd data: ") + ZSTD_getErrorName(r));
    if (r != dstBytes)
        throw FileError(name, "truncated: zstd data hold " + std::to_string(r) +
                                  " bytes, expected " + std::to_string(dstBytes));
}

}  // namespace fluoray
