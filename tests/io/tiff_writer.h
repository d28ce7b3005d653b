// A minimal TIFF writer for the reader tests (little endian, uncompressed, one strip per
// page, samples interleaved): enough to build OME-TIFF, LSM and OIB test files with the
// tags those formats add.
#pragma once

#include <map>
#include <string>

#include "io/io_test_util.h"

namespace fluoray::testing {

struct TiffPageSpec {
    int width = 1, height = 1, samples = 1, bits = 16;
    Bytes pixels;  // width·height·samples samples, little endian
    std::string description;
    int subfileType = 0;
    std::map<uint16_t, Bytes> byteTags;  // extra tags of type BYTE (e.g. 34412)
};

inline Bytes WriteTiffBytes(const std::vector<TiffPageSpec> &pages) {
    Bytes f = {'I', 'I', 42, 0, 0, 0, 0, 0};
    size_t nextPtr = 4;  // where the offset of the next IFD goes
    auto patch32 = [&](size_t at, uint32_t v) {
        for (int i = 0; i < 4; ++i) f[at + size_t(i)] = uint8_t(v >> (8 * i));
    };
    for (const TiffPageSpec &p : pages) {
        // Pixels and out-of-line values first, then the IFD.
        uint32_t pixelPos = uint32_t(f.size());
        f.insert(f.end(), p.pixels.begin(), p.pixels.end());
        struct E {
            uint16_t tag, type;
            uint32_t count;
            Bytes value;
        };
        std::vector<E> es;
        auto shorts = [](int n, int v) {
            Bytes b;
            for (int i = 0; i < n; ++i) PutLe(&b, uint32_t(v), 2);
            return b;
        };
        auto lng = [](uint32_t v) {
            Bytes b;
            PutLe(&b, v, 4);
            return b;
        };
        if (p.subfileType) es.push_back({254, 4, 1, lng(uint32_t(p.subfileType))});
        es.push_back({256, 4, 1, lng(uint32_t(p.width))});
        es.push_back({257, 4, 1, lng(uint32_t(p.height))});
        es.push_back({258, 3, uint32_t(p.samples), shorts(p.samples, p.bits)});
        es.push_back({259, 3, 1, shorts(1, 1)});
        es.push_back({262, 3, 1, shorts(1, p.samples == 3 ? 2 : 1)});
        if (!p.description.empty()) {
            Bytes d(p.description.begin(), p.description.end());
            d.push_back(0);
            es.push_back({270, 2, uint32_t(d.size()), d});
        }
        es.push_back({273, 4, 1, lng(pixelPos)});
        es.push_back({277, 3, 1, shorts(1, p.samples)});
        es.push_back({278, 4, 1, lng(uint32_t(p.height))});
        es.push_back({279, 4, 1, lng(uint32_t(p.pixels.size()))});
        es.push_back({284, 3, 1, shorts(1, 1)});
        es.push_back({339, 3, uint32_t(p.samples), shorts(p.samples, 1)});
        for (const auto &[tag, bytes] : p.byteTags)
            es.push_back({tag, 1, uint32_t(bytes.size()), bytes});
        std::vector<uint32_t> where(es.size(), 0);
        for (size_t i = 0; i < es.size(); ++i)
            if (es[i].value.size() > 4) {
                if (f.size() % 2) f.push_back(0);
                where[i] = uint32_t(f.size());
                f.insert(f.end(), es[i].value.begin(), es[i].value.end());
            }
        if (f.size() % 2) f.push_back(0);
        patch32(nextPtr, uint32_t(f.size()));
        PutLe(&f, es.size(), 2);
        for (size_t i = 0; i < es.size(); ++i) {
            PutLe(&f, es[i].tag, 2);
            PutLe(&f, es[i].type, 2);
            PutLe(&f, es[i].count, 4);
            Bytes v = es[i].value.size() > 4 ? Bytes() : es[i].value;
            if (es[i].value.size() > 4) PutLe(&v, where[i], 4);
            v.resize(4, 0);
            f.insert(f.end(), v.begin(), v.end());
        }
        nextPtr = f.size();
        PutLe(&f, 0, 4);
    }
    return f;
}

}  // namespace fluoray::testing
