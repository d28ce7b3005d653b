#include "io/lif_image.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.h"
#include "core/text.h"
#include "io/samples.h"

namespace fluoray::lif {

namespace {

double Attr(const pugi::xml_node &n, const char *name) {
    double d = 0.0;
    return ParseDouble(n.attribute(name).as_string(), &d) && std::isfinite(d) ? d : 0.0;
}

}  // namespace

uint64_t AttrU64(const std::string &path, const pugi::xml_node &n, const char *name) {
    int64_t i = 0;
    if (!ParseInt64(n.attribute(name).as_string(), &i) || i < 0)
        throw FileError(path, std::string("XML: ") + n.name() + " has a bad " + name + " \"" +
                                  n.attribute(name).as_string() + "\"");
    return uint64_t(i);
}

namespace {

std::string DimName(int id) {
    switch (id) {
        case 1:
            return "X";
        case 2:
            return "Y";
        case 3:
            return "Z";
        case 4:
            return "T";
        case 5:
            return "lambda";
        case 9:
            return "excitation lambda";
        case 10:
            return "M";
        default:
            return "dimension " + std::to_string(id);
    }
}

SampleType TypeOf(const Channel &c) {
    if (c.dataType == 1) return SampleType::F32;
    return c.resolution <= 8 ? SampleType::U8 : SampleType::U16;
}

glm::vec3 LutColor(const std::string &lut, bool *known) {
    const std::string l = Lower(lut);
    *known = true;
    if (l == "red") return {1, 0, 0};
    if (l == "green") return {0, 1, 0};
    if (l == "blue") return {0, 0, 1};
    if (l == "cyan") return {0, 1, 1};
    if (l == "magenta") return {1, 0, 1};
    if (l == "yellow") return {1, 1, 0};
    if (l == "gray" || l == "grey") return {1, 1, 1};
    *known = false;
    return {0, 0, 0};
}

// Pixel offsets of the tiles on the canvas (see lif.h for the rule).
std::vector<glm::ivec2> PlaceTiles(const Image &im, glm::dvec2 pixelMetres) {
    const int64_t m = im.N(10), nx = im.N(1), ny = im.N(2);
    std::vector<glm::ivec2> at(size_t(m), glm::ivec2(0));
    if (m == 1) return at;
    const bool listed = int64_t(im.tiles.size()) == m;
    auto fits = [&](const std::vector<glm::ivec2> &p) {
        int64_t w = 0, h = 0;
        for (const glm::ivec2 &q : p) {
            if (q.x < 0 || q.y < 0) return false;
            w = std::max<int64_t>(w, q.x + nx), h = std::max<int64_t>(h, q.y + ny);
        }
        // Gaps are not in the file: a canvas beyond 4x the tiles' area is a bad position.
        return w * h <= 4 * m * nx * ny;
    };
    bool positions = listed && pixelMetres.x > 0 && pixelMetres.y > 0;
    for (const Tile &t : im.tiles) positions = positions && t.hasPos;
    if (positions) {
        std::vector<glm::dvec2> p;
        for (const Tile &t : im.tiles)
            p.push_back(im.swapXY ? glm::dvec2(t.posY, t.posX) : glm::dvec2(t.posX, t.posY));
        glm::dvec2 lo(std::numeric_limits<double>::max()), hi(-lo);
        for (const glm::dvec2 &q : p) lo = glm::min(lo, q), hi = glm::max(hi, q);
        std::vector<glm::ivec2> px;
        for (const glm::dvec2 &q : p) {
            const double x = (im.flipX ? hi.x - q.x : q.x - lo.x) / pixelMetres.x;
            const double y = (im.flipY ? hi.y - q.y : q.y - lo.y) / pixelMetres.y;
            if (!(x < 1e9 && y < 1e9)) return {};
            px.push_back({int(std::lround(x)), int(std::lround(y))});
        }
        if (fits(px)) return px;
    }
    if (listed) {
        std::vector<glm::ivec2> grid;
        for (const Tile &t : im.tiles) {
            const int64_t x = int64_t(t.fieldX) * nx, y = int64_t(t.fieldY) * ny;
            if (x < 0 || y < 0 || x > (1 << 30) || y > (1 << 30)) break;
            grid.push_back({int(x), int(y)});
        }
        if (int64_t(grid.size()) == m && fits(grid)) return grid;
    }
    for (int64_t i = 0; i < m; ++i) at[size_t(i)] = {int(i * nx), 0};
    return at;
}

}  // namespace

Image ParseImage(const std::string &path, const pugi::xml_node &image, const std::string &name) {
    Image im;
    im.name = name;
    const pugi::xml_node desc = image.child("ImageDescription");
    for (pugi::xml_node c : desc.child("Channels").children("ChannelDescription")) {
        Channel ch;
        ch.dataType = c.attribute("DataType").as_int(0);
        ch.resolution = c.attribute("Resolution").as_int(0);
        ch.inc = AttrU64(path, c, "BytesInc");
        ch.lut = c.attribute("LUTName").as_string();
        im.channels.push_back(ch);
    }
    for (pugi::xml_node d : desc.child("Dimensions").children("DimensionDescription")) {
        Dim dim;
        dim.id = d.attribute("DimID").as_int(0);
        dim.n = int64_t(AttrU64(path, d, "NumberOfElements"));
        dim.length = Attr(d, "Length");
        dim.unit = d.attribute("Unit").as_string();
        dim.inc = AttrU64(path, d, "BytesInc");
        im.dims.push_back(dim);
    }
    for (pugi::xml_node a : image.children("Attachment")) {
        if (std::string(a.attribute("Name").as_string()) != "TileScanInfo") continue;
        im.flipX = a.attribute("FlipX").as_int(0) != 0;
        im.flipY = a.attribute("FlipY").as_int(0) != 0;
        im.swapXY = a.attribute("SwapXY").as_int(0) != 0;
        for (pugi::xml_node t : a.children("Tile")) {
            Tile tile;
            tile.fieldX = t.attribute("FieldX").as_int(0);
            tile.fieldY = t.attribute("FieldY").as_int(0);
            double x = 0, y = 0;
            tile.hasPos = ParseDouble(t.attribute("PosX").as_string(), &x) &&
                          ParseDouble(t.attribute("PosY").as_string(), &y) && std::isfinite(x) &&
                          std::isfinite(y);
            tile.posX = x, tile.posY = y;
            im.tiles.push_back(tile);
        }
    }

    // What fluoray cannot render.
    std::vector<int> seen;
    for (const Dim &d : im.dims) {
        if (std::find(seen.begin(), seen.end(), d.id) != seen.end())
            im.refusal = "dimension " + DimName(d.id) + " given twice";
        seen.push_back(d.id);
        if (d.n < 1 || d.n > (int64_t(1) << 30))
            im.refusal = DimName(d.id) + " has " + std::to_string(d.n) + " elements";
    }
    for (const Dim &d : im.dims)
        if (d.id != 1 && d.id != 2 && d.id != 3 && d.id != 4 && d.id != 10 && im.refusal.empty())
            im.refusal = d.id == 5 || d.id == 9
                             ? "a lambda sweep (" + DimName(d.id) + " dimension) is not a volume"
                             : "its " + DimName(d.id) + " is not rendered";
    if (im.refusal.empty() && (!im.D(1) || !im.D(2))) {
        std::string axes;
        for (const Dim &d : im.dims) axes += DimName(d.id);
        im.refusal =
            "an " + axes + " scan (no " + (im.D(1) ? "Y" : "X") + " dimension) is not a volume";
    }
    if (im.refusal.empty() && im.channels.empty()) im.refusal = "it has no channels";
    for (const Channel &c : im.channels)
        if (im.refusal.empty() &&
            (c.dataType != im.channels[0].dataType || c.resolution != im.channels[0].resolution))
            im.refusal = "its channels differ in sample type";
    if (im.refusal.empty()) {
        const Channel &c = im.channels[0];
        if (c.dataType == 1 ? c.resolution != 32 : (c.resolution < 1 || c.resolution > 16))
            im.refusal = "samples of " + std::to_string(c.resolution) + " bits (data type " +
                         std::to_string(c.dataType) + ") are not read";
    }
    return im;
}

std::string Shape(const Image &im) {
    std::string s = std::to_string(im.N(1)) + "x" + std::to_string(im.N(2)) + "x" +
                    std::to_string(im.N(3)) + ", " + std::to_string(im.channels.size()) + "c, " +
                    std::to_string(im.N(4)) + "t";
    if (im.N(10) > 1) s += ", " + std::to_string(im.N(10)) + " tiles";
    for (const Dim &d : im.dims)
        if (d.id != 1 && d.id != 2 && d.id != 3 && d.id != 4 && d.id != 10)
            s += ", " + DimName(d.id) + " " + std::to_string(d.n);
    if (!im.refusal.empty()) s += " (not readable: " + im.refusal + ")";
    return s;
}

void ReadImage(const std::string &path, const Image &im, const uint8_t *data,
               const std::string &which, Dataset *dataset) {
    if (!im.refusal.empty()) throw FileError(path, which + " cannot be read: " + im.refusal);

    // Step 1: every sample address checked against the memory block.
    const SampleType type = TypeOf(im.channels[0]);
    const uint64_t sb = SampleBytes(type);
    uint64_t last = 0;  // the last byte any sample touches, plus one
    for (const Channel &c : im.channels) last = std::max(last, c.inc);
    for (const Dim &d : im.dims) {
        uint64_t span = 0;
        if (!CheckedBytes({uint64_t(d.n - 1), d.inc}, &span) || last + span < last)
            throw FileError(path, which + ": dimensions overflow");
        last += span;
    }
    last += sb;
    if (last > im.memorySize)
        throw FileError(path, which + ": its dimensions and channels address " +
                                  std::to_string(last) + " bytes, its memory holds " +
                                  std::to_string(im.memorySize));

    // Step 2: spacing, tiles and the canvas.
    DatasetInfo &info = dataset->info;
    info.path = path;
    glm::dvec3 spacing(1.0);
    glm::dvec2 pixelMetres(0.0);
    std::string calibrated;
    for (int a = 0; a < 3; ++a) {
        const Dim *d = im.D(a + 1);
        double scale = 0.0;
        if (!d || d->n < 2 || d->length == 0.0 || !ToMicrons(d->unit, &scale)) continue;
        spacing[a] = std::fabs(d->length) * scale / double(d->n - 1);
        if (a < 2) pixelMetres[a] = spacing[a] * 1e-6;
        calibrated += "xyz"[a];
    }
    info.spacing = spacing;
    info.spacingFromFile = calibrated == "xyz" || (calibrated == "xy" && im.N(3) == 1);
    info.extra.emplace_back("calibrated", calibrated);
    const std::vector<glm::ivec2> tileAt = PlaceTiles(im, pixelMetres);
    const int64_t nx = im.N(1), ny = im.N(2), nz = im.N(3), nt = im.N(4), nm = im.N(10);
    int64_t width = 0, height = 0;
    for (const glm::ivec2 &p : tileAt)
        width = std::max(width, p.x + nx), height = std::max(height, p.y + ny);
    if (width > (1 << 30) || height > (1 << 30) || nz > (1 << 30))
        throw FileError(path, which + ": canvas of " + std::to_string(width) + "x" +
                                  std::to_string(height) + " is too large");
    const int channels = int(im.channels.size());
    AllocateDataset(path, {int(width), int(height), int(nz)}, channels, int(nt), type,
                    im.memorySize * (nm > 1 ? 4 : 1), dataset);

    // Step 3: every row of every tile, plane, channel and time point, by the strides.
    const Dim zero;
    const Dim &dx = *im.D(1), &dy = *im.D(2);
    const Dim &dz = im.D(3) ? *im.D(3) : zero, &dt = im.D(4) ? *im.D(4) : zero;
    const Dim &dm = im.D(10) ? *im.D(10) : zero;
    for (int64_t t = 0; t < nt; ++t)
        for (int c = 0; c < channels; ++c) {
            Volume &vol = dataset->At(c, int(t));
            for (int64_t m = 0; m < nm; ++m)
                for (int64_t z = 0; z < nz; ++z)
                    for (int64_t y = 0; y < ny; ++y) {
                        const uint64_t o = im.channels[size_t(c)].inc + uint64_t(t) * dt.inc +
                                           uint64_t(m) * dm.inc + uint64_t(z) * dz.inc +
                                           uint64_t(y) * dy.inc;
                        ConvertSamples(
                            data + o, type, false, size_t(nx), size_t(dx.inc), &vol,
                            vol.Index(tileAt[size_t(m)].x, tileAt[size_t(m)].y + int(y), int(z)));
                    }
        }

    // Step 4: channels, and what `info` shows.
    info.channelInfo.resize(size_t(channels));
    for (int c = 0; c < channels; ++c) {
        ChannelInfo &ci = info.channelInfo[size_t(c)];
        bool known = false;
        ci.color = LutColor(im.channels[size_t(c)].lut, &known);
        ci.hasColor = known;
        ci.name = im.channels[size_t(c)].lut;
    }
    const int bits = im.channels[0].resolution;
    if (type == SampleType::U16 && bits > 8 && bits < 16) info.bitsUsed = bits;
    if (nm > 1) info.extra.emplace_back("tiles", std::to_string(nm));
}

}  // namespace fluoray::lif
