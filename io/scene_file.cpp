#include "io/scene_file.h"

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/text.h"
#include "io/json_text.h"

namespace fluoray {

namespace {

using nlohmann::json;

// A JSON object being read: remembers its path for messages and which keys were used,
// so that unknown keys can be reported.
class Reader {
  public:
    Reader(const json &j, std::string path, const std::string &file)
        : j_(j), path_(std::move(path)), file_(file) {
        if (!j_.is_object()) Fail(path_, "expected an object");
    }

    [[noreturn]] void Fail(const std::string &where, const std::string &what) const {
        throw Error(file_ + ": " + (where.empty() ? "/" : where) + ": " + what);
    }
    std::string At(const std::string &key) const { return path_ + "/" + key; }
    bool Has(const std::string &key) {
        used_.insert(key);
        return j_.contains(key);
    }
    const json &Get(const std::string &key) {
        used_.insert(key);
        return j_.at(key);
    }

    void Number(const std::string &key, float *v, float lo, float hi) {
        double d = *v;
        NumberD(key, &d, lo, hi);
        *v = float(d);
    }
    void NumberD(const std::string &key, double *v, double lo, double hi) {
        if (!Has(key)) return;
        const json &x = Get(key);
        if (!x.is_number()) Fail(At(key), "expected a number, got " + std::string(x.type_name()));
        double d = x.get<double>();
        if (!(d >= lo && d <= hi))
            Fail(At(key), Format(d) + " is outside " + Format(lo) + " to " + Format(hi));
        *v = d;
    }
    void Int(const std::string &key, int *v, int lo, int hi) {
        if (!Has(key)) return;
        const json &x = Get(key);
        if (!x.is_number_integer())
            Fail(At(key), "expected an integer, got " + std::string(x.type_name()));
        long long d = x.get<long long>();
        if (d < lo || d > hi)
            Fail(At(key), std::to_string(d) + " is outside " + std::to_string(lo) + " to " +
                              std::to_string(hi));
        *v = int(d);
    }
    void Bool(const std::string &key, bool *v) {
        if (!Has(key)) return;
        const json &x = Get(key);
        if (!x.is_boolean())
            Fail(At(key), "expected true or false, got " + std::string(x.type_name()));
        *v = x.get<bool>();
    }
    void String(const std::string &key, std::string *v) {
        if (!Has(key)) return;
        const json &x = Get(key);
        if (!x.is_string()) Fail(At(key), "expected a string, got " + std::string(x.type_name()));
        *v = x.get<std::string>();
    }
    // A fixed-length array of numbers; a single number is accepted for every component
    // when `synced` (the synced form of per-RGB parameters).
    template <int N, typename V>
    void Vector(const std::string &key, V *v, double lo, double hi, bool synced = false) {
        if (!Has(key)) return;
        const json &x = Get(key);
        if (synced && x.is_number()) {
            double d = x.get<double>();
            if (!(d >= lo && d <= hi))
                Fail(At(key), Format(d) + " is outside " + Format(lo) + " to " + Format(hi));
            for (int i = 0; i < N; ++i) (*v)[i] = typename V::value_type(d);
            return;
        }
        if (!x.is_array() || x.size() != N)
            Fail(At(key), "expected an array of " + std::to_string(N) + " numbers" +
                              (synced ? " or one number" : ""));
        for (int i = 0; i < N; ++i) {
            if (!x[i].is_number()) Fail(At(key) + "/" + std::to_string(i), "expected a number");
            double d = x[i].get<double>();
            if (!(d >= lo && d <= hi))
                Fail(At(key) + "/" + std::to_string(i),
                     Format(d) + " is outside " + Format(lo) + " to " + Format(hi));
            (*v)[i] = typename V::value_type(d);
        }
    }
    template <typename E>
    void Enum(const std::string &key, E *v, bool (*parse)(const char *, E *), const char *choices) {
        if (!Has(key)) return;
        const json &x = Get(key);
        if (!x.is_string()) Fail(At(key), std::string("expected one of ") + choices);
        if (!parse(x.get<std::string>().c_str(), v))
            Fail(At(key), "\"" + x.get<std::string>() + "\" is not one of " + choices);
    }
    Reader Object(const std::string &key) { return Reader(Get(key), At(key), file_); }

    // Call last: every key must have been read.
    void Done() const {
        for (auto it = j_.begin(); it != j_.end(); ++it)
            if (!used_.count(it.key())) Fail(At(it.key()), "unknown key");
    }
    const std::string &File() const { return file_; }

    static std::string Format(double d) {
        std::ostringstream s;
        s << d;
        return s.str();
    }

  private:
    const json &j_;
    std::string path_;
    const std::string &file_;
    std::set<std::string> used_;
};

bool ParseColormapNameC(const char *s, ColormapName *n) {
    return ParseColormapName(s, n);
}

void ReadTone(Reader r, ToneParams *t) {
    r.Vector<3>("gamma", &t->gamma, 0.01, 100.0, true);
    r.Vector<3>("brightness", &t->brightness, 0.0, 256.0, true);
    r.Vector<3>("equalize", &t->equalize, 0.0, 1.0, true);
    r.Done();
}

void ReadTransferFunction(Reader &r, TransferFunction *tf) {
    r.Number("gamma3d", &tf->gamma3d, 0.01f, 10.0f);
    r.Number("offset", &tf->offset, 1e-4f, 100.0f);
    r.Number("boundary", &tf->boundary, 0.0f, 1.0f);
    r.Number("low", &tf->low, 0.0f, 1.0f);
    r.Number("high", &tf->high, 0.0f, 1.0f);
    r.Number("softness", &tf->softness, 0.0f, 1.0f);
    r.Vector<3>("color", &tf->color, 0.0, 1.0);
    r.Number("luminance", &tf->luminance, 0.0f, 10.0f);
    r.Number("alpha", &tf->alpha, 0.0f, 1.0f);
    r.Bool("transparent", &tf->transparent);
    r.Bool("alpha_enabled", &tf->alphaEnabled);
    r.Bool("invert", &tf->invert);
    r.Number("sample_rate", &tf->sampleRate, 0.01f, 16.0f);
    r.Bool("shading", &tf->shading);
    r.Number("low_shading", &tf->lowShading, 0.0f, 2.0f);
    r.Number("high_shading", &tf->highShading, 0.0f, 100.0f);
}

std::string Resolve(const std::string &file, const std::string &baseDir) {
    if (baseDir.empty() || file.empty()) return file;
    std::filesystem::path p(file);
    if (p.is_absolute()) return file;
    return (std::filesystem::path(baseDir) / p).lexically_normal().string();
}

Channel ReadChannel(Reader r, const std::string &baseDir) {
    Channel c;
    r.String("name", &c.name);
    r.String("file", &c.source.file);
    if (c.source.file.empty()) r.Fail(r.At("file"), "every channel needs a data file");
    c.source.file = Resolve(c.source.file, baseDir);
    if (r.Has("series")) {  // an index or a name (VolumeRef::series)
        const json &s = r.Get("series");
        if (s.is_number_integer() && s.get<long long>() >= 0 && s.get<long long>() <= (1 << 30))
            c.source.series = std::to_string(s.get<long long>());
        else if (s.is_string() && !Trim(s.get<std::string>()).empty())
            c.source.series = s.get<std::string>();
        else
            r.Fail(r.At("series"), "expected a series index (0 or more) or a series name");
    }
    r.Int("channel", &c.source.channel, 0, 1 << 20);
    r.Int("frame", &c.source.frame, -1, 1 << 24);
    r.Vector<3>("spacing", &c.source.spacing, 0.0, 1e9);  // 0: the file's own
    r.Enum("mode", &c.mode, ParseRenderMode, "dvr, mip, cmip");
    r.Enum("interpolation", &c.interpolation, ParseInterpolation, "linear, nearest");
    ReadTransferFunction(r, &c.tf);
    if (r.Has("colormap")) {
        Reader m = r.Object("colormap");
        m.Enum("name", &c.colormap.name, ParseColormapNameC,
               "rainbow, hot, cool, diverging, monochrome, primary-secondary, high-key, low-key, "
               "increased-transparency");
        m.Bool("inverse", &c.colormap.inverse);
        glm::vec2 range(c.colormap.low, c.colormap.high);
        m.Vector<2>("range", &range, -1e30, 1e30);
        c.colormap.low = range[0], c.colormap.high = range[1];
        if (c.colormap.low == c.colormap.high) m.Fail(m.At("range"), "LO and HI must differ");
        m.Enum("source", &c.colormap.source, ParseColormapSource, "intensity, x, y, z, gradient");
        m.Bool("transfer_function", &c.colormap.transferFunction);
        m.Done();
    }
    r.Bool("shading_overlay", &c.shadingOverlay);
    if (r.Has("shadow")) {
        Reader s = r.Object("shadow");
        s.Bool("enabled", &c.shadow.enabled);
        s.Number("intensity", &c.shadow.intensity, 0.0f, 1.0f);
        s.Done();
    }
    if (r.Has("clip")) {
        Reader s = r.Object("clip");
        s.Vector<3>("lo", &c.clip.lo, 0.0, 1.0);
        s.Vector<3>("hi", &c.clip.hi, 0.0, 1.0);
        s.Done();
    }
    r.Bool("visible", &c.visible);
    r.Done();
    return c;
}

Group ReadGroup(Reader r, const std::string &baseDir) {
    Group g;
    r.String("name", &g.name);
    r.Enum("mode", &g.mode, ParseGroupMode, "depth, layered, composite");
    if (r.Has("tone")) ReadTone(r.Object("tone"), &g.tone);
    if (r.Has("link")) {
        const json &l = r.Get("link");
        if (!l.is_array()) r.Fail(r.At("link"), "expected an array of parameter names");
        for (size_t i = 0; i < l.size(); ++i) {
            std::string where = r.At("link") + "/" + std::to_string(i);
            if (!l[i].is_string()) r.Fail(where, "expected a parameter name");
            std::string name = l[i].get<std::string>();
            if (!IsLinkableParameter(name)) r.Fail(where, "\"" + name + "\" cannot be linked");
            g.links.push_back(name);
        }
    }
    r.Bool("visible", &g.visible);
    if (!r.Has("channels")) r.Fail(r.At("channels"), "a group needs a \"channels\" array");
    const json &ch = r.Get("channels");
    if (!ch.is_array()) r.Fail(r.At("channels"), "expected an array");
    for (size_t i = 0; i < ch.size(); ++i)
        g.channels.push_back(ReadChannel(
            Reader(ch[i], r.At("channels") + "/" + std::to_string(i), r.File()), baseDir));
    r.Done();
    return g;
}

void ReadCamera(Reader r, SceneCamera *c) {
    std::string proj =
        c->settings.projection == Projection::Perspective ? "perspective" : "orthographic";
    r.String("projection", &proj);
    if (proj == "perspective")
        c->settings.projection = Projection::Perspective;
    else if (proj == "orthographic")
        c->settings.projection = Projection::Orthographic;
    else
        r.Fail(r.At("projection"), "\"" + proj + "\" is not one of orthographic, perspective");
    r.NumberD("fov", &c->settings.fovYDeg, 0.1, 170.0);
    r.NumberD("azimuth", &c->settings.angles.azimuth, -1e6, 1e6);
    r.NumberD("elevation", &c->settings.angles.elevation, -1e6, 1e6);
    r.NumberD("roll", &c->settings.angles.roll, -1e6, 1e6);
    r.NumberD("zoom", &c->settings.zoom, 1e-4, 1e4);
    if (r.Has("look_at")) {
        Reader l = r.Object("look_at");
        c->lookAt = true;
        l.Vector<3>("eye", &c->eye, -1e12, 1e12);
        l.Vector<3>("target", &c->target, -1e12, 1e12);
        l.Vector<3>("up", &c->up, -1e12, 1e12);
        l.NumberD("ortho_height", &c->orthoHeight, 0.0, 1e12);
        if (glm::length(c->target - c->eye) == 0.0) l.Fail(l.At("target"), "equals the eye");
        l.Done();
    }
    r.Done();
}

json ToneJson(const ToneParams &t) {
    auto v = [](glm::vec3 x) -> json {
        if (x.r == x.g && x.g == x.b) return x.r;
        return json::array({x.r, x.g, x.b});
    };
    return {{"gamma", v(t.gamma)}, {"brightness", v(t.brightness)}, {"equalize", v(t.equalize)}};
}

json ChannelJson(const Channel &c) {
    const TransferFunction &tf = c.tf;
    json j;
    j["name"] = c.name;
    j["file"] = c.source.file;
    if (!c.source.series.empty()) {
        int64_t index = 0;
        if (ParseInt64(c.source.series, &index))
            j["series"] = index;
        else
            j["series"] = c.source.series;
    }
    j["channel"] = c.source.channel;
    j["frame"] = c.source.frame;
    j["spacing"] = {c.source.spacing.x, c.source.spacing.y, c.source.spacing.z};
    j["mode"] = RenderModeName(c.mode);
    j["interpolation"] = InterpolationName(c.interpolation);
    j["gamma3d"] = tf.gamma3d;
    j["offset"] = tf.offset;
    j["boundary"] = tf.boundary;
    j["low"] = tf.low;
    j["high"] = tf.high;
    j["softness"] = tf.softness;
    j["color"] = {tf.color.r, tf.color.g, tf.color.b};
    j["luminance"] = tf.luminance;
    j["alpha"] = tf.alpha;
    j["transparent"] = tf.transparent;
    j["alpha_enabled"] = tf.alphaEnabled;
    j["invert"] = tf.invert;
    j["sample_rate"] = tf.sampleRate;
    j["shading"] = tf.shading;
    j["low_shading"] = tf.lowShading;
    j["high_shading"] = tf.highShading;
    j["colormap"] = {{"name", std::string(ColormapNameString(c.colormap.name))},
                     {"inverse", c.colormap.inverse},
                     {"range", {c.colormap.low, c.colormap.high}},
                     {"source", ColormapSourceName(c.colormap.source)},
                     {"transfer_function", c.colormap.transferFunction}};
    j["shading_overlay"] = c.shadingOverlay;
    j["shadow"] = {{"enabled", c.shadow.enabled}, {"intensity", c.shadow.intensity}};
    j["clip"] = {{"lo", {c.clip.lo.x, c.clip.lo.y, c.clip.lo.z}},
                 {"hi", {c.clip.hi.x, c.clip.hi.y, c.clip.hi.z}}};
    j["visible"] = c.visible;
    return j;
}

// A mesh layer (spec section 9). Without "color" the file's materials show where it has
// them; an explicit colour replaces them unless "file_materials" says otherwise.
MeshLayer ReadMeshLayer(Reader r, const std::string &baseDir) {
    MeshLayer m;
    r.String("name", &m.name);
    r.String("file", &m.file);
    if (m.file.empty()) r.Fail(r.At("file"), "every mesh needs a file (OBJ, PLY or STL)");
    m.file = Resolve(m.file, baseDir);
    if (r.Has("color")) m.look.fileMaterials = false;
    r.Vector<3>("color", &m.look.color, 0.0, 1.0);
    r.Bool("file_materials", &m.look.fileMaterials);
    r.Number("alpha", &m.look.alpha, 0.0f, 1.0f);
    r.Number("ambient", &m.look.ambient, 0.0f, 1.0f);
    r.Number("specular", &m.look.specular, 0.0f, 1.0f);
    r.Number("shininess", &m.look.shininess, 0.0f, 1000.0f);
    if (r.Has("transform")) {
        Reader t = r.Object("transform");
        t.Vector<3>("translate", &m.transform.translate, -1e12, 1e12);
        t.Vector<3>("rotate", &m.transform.rotateDeg, -1e6, 1e6);
        t.Vector<3>("scale", &m.transform.scale, -1e12, 1e12);
        for (int i = 0; i < 3; ++i)
            if (m.transform.scale[i] == 0.0)
                t.Fail(t.At("scale") + "/" + std::to_string(i), "a scale of 0 flattens the mesh");
        t.Vector<3>("pivot", &m.transform.pivot, -1e12, 1e12);
        t.Done();
    }
    r.Bool("visible", &m.visible);
    r.Done();
    return m;
}

json MeshLayerJson(const MeshLayer &m) {
    const MeshTransform &t = m.transform;
    auto v3 = [](glm::dvec3 v) { return json::array({v.x, v.y, v.z}); };
    return {{"name", m.name},
            {"file", m.file},
            {"color", {m.look.color.r, m.look.color.g, m.look.color.b}},
            {"file_materials", m.look.fileMaterials},
            {"alpha", m.look.alpha},
            {"ambient", m.look.ambient},
            {"specular", m.look.specular},
            {"shininess", m.look.shininess},
            {"transform",
             {{"translate", v3(t.translate)},
              {"rotate", v3(t.rotateDeg)},
              {"scale", v3(t.scale)},
              {"pivot", v3(t.pivot)}}},
            {"visible", m.visible}};
}

}  // namespace

Scene ParseScene(const std::string &text, const std::string &name, const std::string &baseDir) {
    json root = ParseJsonText(text, name);
    Reader r(root, "", name);
    Scene s;
    if (!r.Has("version")) r.Fail("/version", "missing (this fluoray writes version 1)");
    r.Int("version", &s.version, 1, 1000);
    if (s.version > kSceneVersion)
        r.Fail("/version", "version " + std::to_string(s.version) +
                               " is newer than this fluoray (" + std::to_string(kSceneVersion) +
                               ")");
    if (r.Has("view")) {
        Reader v = r.Object("view");
        glm::ivec2 size(s.width, s.height);
        v.Vector<2>("size", &size, 1, 16384);
        s.width = size.x, s.height = size.y;
        v.Int("frame", &s.frame, 0, 1 << 24);
        if (v.Has("camera")) ReadCamera(v.Object("camera"), &s.camera);
        v.Vector<3>("background", &s.background, 0.0, 1.0);
        v.Enum("mode", &s.mode, ParseGroupMode, "depth, layered, composite");
        if (v.Has("tone")) ReadTone(v.Object("tone"), &s.viewTone);
        v.Number("fog", &s.fog, 0.0f, 1.0f);
        v.Done();
    }
    if (!r.Has("layers")) r.Fail("/layers", "missing: a scene needs at least one layer");
    const json &layers = r.Get("layers");
    if (!layers.is_array() || layers.empty()) r.Fail("/layers", "expected a non-empty array");
    for (size_t i = 0; i < layers.size(); ++i) {
        std::string at = "/layers/" + std::to_string(i);
        Reader l(layers[i], at, name);
        bool group = l.Has("group"), channel = l.Has("channel");
        if (group == channel) l.Fail(at, "a layer holds exactly one of \"group\" or \"channel\"");
        if (group) {
            s.layers.push_back(ReadGroup(l.Object("group"), baseDir));
        } else {
            Group g;
            g.bareChannel = true;
            g.channels.push_back(ReadChannel(l.Object("channel"), baseDir));
            s.layers.push_back(g);
        }
        l.Done();
    }
    if (r.Has("meshes")) {
        const json &meshes = r.Get("meshes");
        if (!meshes.is_array()) r.Fail("/meshes", "expected an array");
        for (size_t i = 0; i < meshes.size(); ++i)
            s.meshes.push_back(
                ReadMeshLayer(Reader(meshes[i], "/meshes/" + std::to_string(i), name), baseDir));
    }
    // Key frames animate a scene in `fluoray movie` (io/keyframes.h, which checks them);
    // a still render shows the scene as it stands.
    r.Has("keyframes");
    r.Done();
    return s;
}

Scene ReadSceneFile(const std::string &path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw FileError(path, "cannot open scene file");
    std::stringstream ss;
    ss << in.rdbuf();
    std::string dir = std::filesystem::path(path).parent_path().string();
    if (dir.empty()) dir = ".";
    return ParseScene(ss.str(), path, dir);
}

std::string SceneToJson(const Scene &s) {
    json j;
    j["version"] = s.version;
    json cam = {
        {"projection",
         s.camera.settings.projection == Projection::Perspective ? "perspective" : "orthographic"},
        {"fov", s.camera.settings.fovYDeg},
        {"azimuth", s.camera.settings.angles.azimuth},
        {"elevation", s.camera.settings.angles.elevation},
        {"roll", s.camera.settings.angles.roll},
        {"zoom", s.camera.settings.zoom}};
    if (s.camera.lookAt)
        cam["look_at"] = {{"eye", {s.camera.eye.x, s.camera.eye.y, s.camera.eye.z}},
                          {"target", {s.camera.target.x, s.camera.target.y, s.camera.target.z}},
                          {"up", {s.camera.up.x, s.camera.up.y, s.camera.up.z}},
                          {"ortho_height", s.camera.orthoHeight}};
    j["view"] = {{"size", {s.width, s.height}},
                 {"frame", s.frame},
                 {"camera", cam},
                 {"background", {s.background.r, s.background.g, s.background.b}},
                 {"mode", GroupModeName(s.mode)},
                 {"tone", ToneJson(s.viewTone)},
                 {"fog", s.fog}};
    json layers = json::array();
    for (const Group &g : s.layers) {
        if (g.bareChannel && g.channels.size() == 1) {
            layers.push_back({{"channel", ChannelJson(g.channels[0])}});
            continue;
        }
        json gj = {{"name", g.name},
                   {"mode", GroupModeName(g.mode)},
                   {"tone", ToneJson(g.tone)},
                   {"link", g.links},
                   {"visible", g.visible}};
        json ch = json::array();
        for (const Channel &c : g.channels) ch.push_back(ChannelJson(c));
        gj["channels"] = ch;
        layers.push_back({{"group", gj}});
    }
    j["layers"] = layers;
    if (!s.meshes.empty()) {
        json meshes = json::array();
        for (const MeshLayer &m : s.meshes) meshes.push_back(MeshLayerJson(m));
        j["meshes"] = meshes;
    }
    return j.dump(2) + "\n";
}

}  // namespace fluoray
