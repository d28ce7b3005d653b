// _fluoray: the C++ half of `import fluoray` (pybind11). It wraps the library's own
// path — io/ReadDataset, api/DefaultScene, io/scene_file, render/RenderScene,
// imagespace/ToneMap, render/compare, io/image_io — and adds nothing to it but the
// conversions between NumPy arrays and Volume/Image. The Python package (fluoray/)
// holds the user-facing classes. The GIL is released around every read and render.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "api/dataset_json.h"
#include "api/default_scene.h"
#include "api/movie.h"
#include "api/open_scene.h"
#include "core/allocation.h"
#include "core/error.h"
#include "core/parallel.h"
#include "imagespace/tone_map.h"
#include "io/format.h"
#include "io/image_io.h"
#include "io/mesh_file.h"
#include "io/samples.h"
#include "io/scene_file.h"
#include "python/held_provider.h"
#include "render/compare.h"
#include "render/scene_renderer.h"

namespace py = pybind11;

namespace fluoray::python {
namespace {

// Arrays and volumes -------------------------------------------------------------------

// Keeps a Python object alive from C++: the owner handle of borrowed voxels. The last
// reference may go on any thread, with or without the GIL.
std::shared_ptr<const void> HoldObject(py::object object) {
    return std::shared_ptr<const void>(new py::object(std::move(object)), [](const void *p) {
        auto *o = static_cast<py::object *>(const_cast<void *>(p));
        if (!Py_IsInitialized()) return;  // the interpreter is gone: nothing to release
        py::gil_scoped_acquire gil;
        delete o;
    });
}

bool VoxelTypeOf(const py::array &a, VoxelType *type) {
    const py::dtype d = a.dtype();
    if (!d.attr("isnative").cast<bool>()) return false;
    if (d.kind() == 'u' && d.itemsize() == 1) return *type = VoxelType::U8, true;
    if (d.kind() == 'u' && d.itemsize() == 2) return *type = VoxelType::U16, true;
    if (d.kind() == 'f' && d.itemsize() == 4) return *type = VoxelType::F32, true;
    return false;
}

// A dataset whose volumes borrow the given arrays, frames × channels, each (z, y, x),
// C-contiguous, aligned, native uint8/uint16/float32, all of one shape and type (the
// Python side makes them so, copying once where needed). `spacing` is (x, y, z).
std::shared_ptr<Dataset> DatasetFromArrays(const std::vector<std::vector<py::array>> &frames,
                                           std::array<double, 3> spacingXyz,
                                           const std::string &name,
                                           const std::vector<std::string> &channelNames) {
    if (frames.empty() || frames[0].empty()) throw Error(name + ": no volumes");
    const glm::dvec3 spacing{spacingXyz[0], spacingXyz[1], spacingXyz[2]};
    for (int k = 0; k < 3; ++k)
        if (!std::isfinite(spacing[k]) || spacing[k] <= 0.0)
            throw Error(name + ": spacing must be positive and finite");
    auto ds = std::make_shared<Dataset>();
    DatasetInfo &info = ds->info;
    info.path = name;
    info.format = "numpy";
    info.frames = int(frames.size());
    info.channels = int(frames[0].size());
    info.spacing = spacing;
    info.spacingFromFile = true;
    for (const auto &f : frames) {
        if (int(f.size()) != info.channels)
            throw Error(name + ": every time point needs the same number of channels");
        for (const py::array &a : f) {
            VoxelType type;
            if (a.ndim() != 3) throw Error(name + ": a volume must have 3 axes (z, y, x)");
            if (!VoxelTypeOf(a, &type))
                throw Error(name + ": voxels must be native uint8, uint16 or float32");
            if (!(a.flags() & py::array::c_style) ||
                !(a.flags() & py::detail::npy_api::NPY_ARRAY_ALIGNED_))
                throw Error(name + ": a volume's array must be C-contiguous and aligned");
            for (int k = 0; k < 3; ++k)
                if (a.shape(k) <= 0 || a.shape(k) > (py::ssize_t(1) << 30))
                    throw Error(name + ": every axis needs 1 to 2^30 voxels");
            const glm::ivec3 size{int(a.shape(2)), int(a.shape(1)), int(a.shape(0))};
            if (ds->volumes.empty()) {
                info.size = size, info.type = type;
            } else if (size != info.size || type != info.type) {
                throw Error(name + ": every channel and time point needs the same shape and type");
            }
            Volume v;
            v.size = size, v.type = type, v.spacing = spacing;
            v.bytes = VoxelBuffer::Borrow(const_cast<void *>(a.data()), size_t(a.nbytes()),
                                          HoldObject(a));
            ds->volumes.push_back(std::move(v));
        }
    }
    info.channelInfo.resize(size_t(info.channels));
    for (size_t c = 0; c < channelNames.size() && c < info.channelInfo.size(); ++c)
        info.channelInfo[c].name = channelNames[c];
    // The readers' last step, so an array and the same voxels read from a file carry
    // the same ranges (and so render alike).
    py::gil_scoped_release nogil;
    FinishDataset(ds.get(), ReadOptions{}, true);
    return ds;
}

// A view of one volume of a dataset, (z, y, x), sharing its voxels; the dataset lives
// as long as any view of it.
py::array VolumeArray(const std::shared_ptr<Dataset> &ds, int channel, int frame) {
    const DatasetInfo &info = ds->info;
    if (channel < 0 || channel >= info.channels)
        throw py::index_error("channel " + std::to_string(channel) + " is outside 0 to " +
                              std::to_string(info.channels - 1));
    if (frame < 0 || frame >= info.frames)
        throw py::index_error("time point " + std::to_string(frame) + " is outside 0 to " +
                              std::to_string(info.frames - 1));
    Volume &v = ds->At(channel, frame);
    const size_t item = VoxelBytes(v.type);
    const std::vector<py::ssize_t> shape{v.size.z, v.size.y, v.size.x};
    const std::vector<py::ssize_t> strides{py::ssize_t(item) * v.size.x * v.size.y,
                                           py::ssize_t(item) * v.size.x, py::ssize_t(item)};
    py::capsule keep(new std::shared_ptr<Dataset>(ds),
                     [](void *p) { delete static_cast<std::shared_ptr<Dataset> *>(p); });
    py::dtype dt = v.type == VoxelType::U8    ? py::dtype::of<uint8_t>()
                   : v.type == VoxelType::U16 ? py::dtype::of<uint16_t>()
                                              : py::dtype::of<float>();
    return py::array(dt, shape, strides, v.bytes.data(), keep);
}

// Images --------------------------------------------------------------------------------

// The colour (H, W, 4) and depth (H, W) of an image as arrays sharing its memory.
py::tuple ImageArrays(Image image) {
    auto held = std::make_shared<Image>(std::move(image));
    auto keep = [&] {
        return py::capsule(new std::shared_ptr<Image>(held),
                           [](void *p) { delete static_cast<std::shared_ptr<Image> *>(p); });
    };
    const py::ssize_t w = held->width, h = held->height, f = sizeof(float);
    py::array rgba(py::dtype::of<float>(), {h, w, py::ssize_t(4)}, {w * 4 * f, 4 * f, f},
                   held->rgba.data(), keep());
    py::array depth(py::dtype::of<float>(), {h, w}, {w * f, f}, held->depth.data(), keep());
    return py::make_tuple(rgba, depth);
}

// An Image from a colour array (H, W, 4) or (H, W, 3) and an optional depth (H, W).
Image ImageFromArrays(const py::array &colorIn, const py::object &depthIn) {
    auto color = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(colorIn);
    if (!color || color.ndim() != 3 || (color.shape(2) != 4 && color.shape(2) != 3))
        throw Error("image: expected an array of shape (height, width, 4) or (height, width, 3)");
    const py::ssize_t h = color.shape(0), w = color.shape(1), n = color.shape(2);
    if (h <= 0 || w <= 0 || size_t(h) * size_t(w) > kMaxImagePixels)
        throw Error("image: " + std::to_string(w) + "x" + std::to_string(h) +
                    " is not a size an image can have");
    Image img{int(w), int(h)};
    const float *src = color.data();
    for (size_t i = 0, count = size_t(w) * size_t(h); i < count; ++i)
        for (py::ssize_t k = 0; k < 4; ++k)
            img.rgba[i * 4 + size_t(k)] = k < n ? src[i * size_t(n) + size_t(k)] : 1.0f;
    if (!depthIn.is_none()) {
        auto depth = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(depthIn);
        if (!depth || depth.ndim() != 2 || depth.shape(0) != h || depth.shape(1) != w)
            throw Error("image: depth must have shape (height, width) like the colour");
        std::memcpy(img.depth.data(), depth.data(), img.depth.size() * sizeof(float));
    }
    return img;
}

// Rendering -----------------------------------------------------------------------------

// Threads are process-wide (core/parallel.h): set only when a render asks for another
// count, so concurrent renders with the same request never reset each other's pool.
std::atomic<int> gThreadsSet{0};

// A channel_colors argument: "file" or "spec" (api/default_scene.h).
ChannelColors ChannelColorsArg(const std::string &text) {
    ChannelColors colors = ChannelColors::File;
    if (!ParseChannelColors(text, &colors))
        throw Error("channel_colors: expected \"file\" or \"spec\", got \"" + text + "\"");
    return colors;
}

void UseThreads(int threads) {
    if (threads < 0) throw Error("threads: must be positive (or None for every core)");
    if (gThreadsSet.exchange(threads) != threads) SetThreadCount(threads);
}

Scene ParseSceneJson(const std::string &json) {
    return ParseScene(json, "scene", "");
}

py::tuple Render(HeldProvider &provider, const std::string &sceneJson, const std::string &engine,
                 int threads, int rangeFrame) {
    Scene scene = ParseSceneJson(sceneJson);
    if (provider.compat) scene.fluorender = *provider.compat;
    RenderOptions options;
    if (!ParseEngine(engine, &options.engine))
        throw Error("engine: \"" + engine + "\" is not one of fast, reference");
    UseThreads(threads);
    Image image;
    double seconds;
    {
        py::gil_scoped_release nogil;
        std::lock_guard<std::mutex> lock(provider.RenderMutex());
        provider.rangeFrame = rangeFrame;
        const auto start = std::chrono::steady_clock::now();
        image = RenderScene(scene, provider, options);
        seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    }
    // RenderScene's own time, so that bench/python_bench.py can measure what the module
    // adds around it.
    py::tuple arrays = ImageArrays(std::move(image));
    return py::make_tuple(arrays[0], arrays[1], seconds);
}

py::dict MetricsDict(const ImageMetrics &m) {
    py::dict d;
    d["ssim"] = m.ssim, d["ssim_rgb"] = m.ssimRgb, d["psnr"] = m.psnr, d["nrmse"] = m.nrmse;
    d["p99"] = m.p99;
    return d;
}

std::shared_ptr<Mesh> MeshFromArrays(const std::string &name, const py::array &verticesIn,
                                     const py::array &trianglesIn, const py::object &normalsIn) {
    auto v = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(verticesIn);
    if (!v || v.ndim() != 2 || v.shape(1) != 3 || v.shape(0) == 0)
        throw Error(name + ": vertices must be an array of shape (n, 3), n > 0");
    py::array_t<int64_t, py::array::c_style | py::array::forcecast> t =
        py::array_t<int64_t, py::array::c_style | py::array::forcecast>::ensure(trianglesIn);
    if (!t || t.ndim() != 2 || t.shape(1) != 3 || t.shape(0) == 0)
        throw Error(name + ": triangles must be an integer array of shape (m, 3), m > 0");
    auto mesh = std::make_shared<Mesh>();
    mesh->name = name;
    const float *pv = v.data();
    mesh->positions.resize(size_t(v.shape(0)));
    for (size_t i = 0; i < mesh->positions.size(); ++i) {
        mesh->positions[i] = {pv[3 * i], pv[3 * i + 1], pv[3 * i + 2]};
        if (!std::isfinite(pv[3 * i]) || !std::isfinite(pv[3 * i + 1]) ||
            !std::isfinite(pv[3 * i + 2]))
            throw Error(name + ": vertex " + std::to_string(i) + " is not finite");
    }
    const int64_t *pt = t.data();
    mesh->triangles.resize(size_t(t.shape(0)));
    for (size_t i = 0; i < mesh->triangles.size(); ++i)
        for (int k = 0; k < 3; ++k) {
            const int64_t idx = pt[3 * i + size_t(k)];
            if (idx < 0 || idx >= int64_t(mesh->positions.size()))
                throw Error(name + ": triangle " + std::to_string(i) + " indexes vertex " +
                            std::to_string(idx) + ", outside 0 to " +
                            std::to_string(mesh->positions.size() - 1));
            mesh->triangles[i][k] = uint32_t(idx);
        }
    if (!normalsIn.is_none()) {
        auto n = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(normalsIn);
        if (!n || n.ndim() != 2 || n.shape(1) != 3 || n.shape(0) != v.shape(0))
            throw Error(name + ": normals must have the vertices' shape (n, 3)");
        mesh->normals.resize(mesh->positions.size());
        std::memcpy(mesh->normals.data(), n.data(), mesh->normals.size() * sizeof(glm::vec3));
    } else {
        ComputeVertexNormals(mesh.get());
    }
    return mesh;
}

}  // namespace
}  // namespace fluoray::python

using namespace fluoray;
using namespace fluoray::python;

PYBIND11_MODULE(_fluoray, m) {
    m.doc() = "fluoray's C++ library (use the fluoray package)";
    // As the fluoray executable: frames reuse their freed buffers instead of faulting
    // fresh pages in each frame (core/allocation.h). Process-wide; peak memory unchanged.
    KeepLargeAllocations();
    static py::exception<Error> error(m, "Error", PyExc_RuntimeError);
    py::register_exception_translator([](std::exception_ptr p) {
        try {
            if (p) std::rethrow_exception(p);
        } catch (const Error &e) {
            PyErr_SetString(error.ptr(), e.what());
        }
    });

    py::class_<Dataset, std::shared_ptr<Dataset>>(m, "_Dataset")
        .def_property_readonly("name", [](const Dataset &d) { return d.info.path; })
        .def_property_readonly("channels", [](const Dataset &d) { return d.info.channels; })
        .def_property_readonly("frames", [](const Dataset &d) { return d.info.frames; })
        .def("info_json", [](const Dataset &d) { return DatasetInfoJson(d).dump(); })
        .def("array", &VolumeArray, py::arg("channel"), py::arg("frame"))
        .def("address", [](const std::shared_ptr<Dataset> &d, int c, int t) {
            VolumeArray(d, c, t);  // checks the indices
            return reinterpret_cast<uintptr_t>(d->At(c, t).bytes.data());
        });

    m.def("dataset_from_arrays", &DatasetFromArrays, py::arg("frames"), py::arg("spacing_xyz"),
          py::arg("name"), py::arg("channel_names"));
    m.def(
        "open",
        [](const std::string &path, bool series, int sceneIndex) {
            ReadOptions o;
            o.series = series;
            o.seriesIndex = sceneIndex;  // a CZI scene or LIF image (io/format.h)
            py::gil_scoped_release nogil;
            return std::make_shared<Dataset>(ReadDataset(path, o));
        },
        py::arg("path"), py::arg("series") = true, py::arg("scene") = 0);

    py::class_<HeldProvider>(m, "_Provider")
        .def(py::init<>())
        .def("add_dataset",
             [](HeldProvider &p, const std::string &name, std::shared_ptr<Dataset> d) {
                 // Not while the provider renders (RenderMutex), and without the GIL
                 // while waiting for that render.
                 py::gil_scoped_release nogil;
                 std::lock_guard<std::mutex> lock(p.RenderMutex());
                 p.AddDataset(name, std::move(d));
             })
        .def("has_dataset", &HeldProvider::HasDataset)
        .def("has_mesh", &HeldProvider::HasMesh)
        .def("add_mesh_file",
             [](HeldProvider &p, const std::string &name, const std::string &path) {
                 py::gil_scoped_release nogil;
                 auto mesh = std::make_shared<Mesh>(ReadMesh(path));
                 std::lock_guard<std::mutex> lock(p.RenderMutex());
                 p.AddMesh(name, std::move(mesh));
             })
        .def("add_mesh_arrays",
             [](HeldProvider &p, const std::string &name, const py::array &v, const py::array &t,
                const py::object &n) {
                 auto mesh = MeshFromArrays(name, v, t, n);
                 py::gil_scoped_release nogil;
                 std::lock_guard<std::mutex> lock(p.RenderMutex());
                 p.AddMesh(name, std::move(mesh));
             })
        .def("render", &Render, py::arg("scene_json"), py::arg("engine") = "fast",
             py::arg("threads") = 0, py::arg("range_frame") = -1)
        .def(
            "default_scene",
            [](HeldProvider &p, const std::vector<std::string> &names, int channel,
               const std::string &channelColors) {
                std::vector<DatasetInfo> infos;
                for (const std::string &n : names) {
                    auto d = p.FindDataset(n);
                    if (!d) throw Error(n + ": no such dataset in the scene");
                    infos.push_back(d->info);
                }
                return SceneToJson(
                    DefaultScene(names, infos, channel, ChannelColorsArg(channelColors)));
            },
            py::arg("names"), py::arg("channel") = -1, py::arg("channel_colors") = "file")
        .def(
            "open_scene",
            [](HeldProvider &p, const std::string &path, const std::string &channelColors) {
                const ChannelColors colors = ChannelColorsArg(channelColors);
                // The scene, its data files and meshes read here, once, so that renders
                // read nothing.
                OpenedScene opened;
                {
                    py::gil_scoped_release nogil;
                    std::lock_guard<std::mutex> lock(p.RenderMutex());
                    opened = OpenScene(path, p, colors);
                    if (opened.scene.fluorender.enabled) p.compat = opened.scene.fluorender;
                    for (const std::string &f : SceneFiles(opened.scene)) p.LoadFile(f);
                    for (const MeshLayer &layer : opened.scene.meshes)
                        if (!p.HasMesh(layer.file))
                            p.AddMesh(layer.file, std::make_shared<Mesh>(ReadMesh(layer.file)));
                }
                return py::make_tuple(SceneToJson(opened.scene), opened.warnings);
            },
            py::arg("path"), py::arg("channel_colors") = "file")
        .def("load_file",
             [](HeldProvider &p, const std::string &path) {
                 py::gil_scoped_release nogil;
                 std::lock_guard<std::mutex> lock(p.RenderMutex());
                 return std::const_pointer_cast<Dataset>(p.LoadFile(path));
             })
        .def(
            "plan_movie",
            [](HeldProvider &p, const std::string &sceneJson, const std::string &keyframesJson,
               const std::string &rotate, const std::string &time, int frames,
               const std::string &easing) {
                // The movie plan of `fluoray movie` (api/movie.h): one scene per frame.
                Scene base = ParseSceneJson(sceneJson);
                if (p.compat) base.fluorender = *p.compat;
                const std::vector<Keyframe> keys = ParseKeyframes(keyframesJson, "keyframes");
                MovieSpec spec;
                if (!rotate.empty()) spec.rotation = ParseRotation(rotate, "rotate");
                const int timePoints = MovieTimePoints(base, p);
                if (!time.empty()) spec.timePoints = ParseTimePoints(time, timePoints, "time");
                if (frames < 0) throw Error("frames: must be at least 1 (or 0: from the plan)");
                spec.frames = frames;
                if (!ParseEasing(easing, &spec.easing))
                    throw Error("easing: \"" + easing + "\" is not one of linear, smoothstep");
                std::vector<std::string> out;
                for (const Scene &s : PlanMovie(base, keys, spec, timePoints))
                    out.push_back(SceneToJson(s));
                return out;
            },
            py::arg("scene_json"), py::arg("keyframes_json"), py::arg("rotate"), py::arg("time"),
            py::arg("frames"), py::arg("easing"))
        .def("dataset", [](HeldProvider &p, const std::string &name) {
            return std::const_pointer_cast<Dataset>(p.FindDataset(name));
        });

    m.def("canonical_scene",
          [](const std::string &json) { return SceneToJson(ParseSceneJson(json)); });
    m.def("tonemap", [](const py::array &color, const py::object &depth, std::array<float, 3> gamma,
                        std::array<float, 3> luminance, std::array<float, 3> equalize) {
        const Image in = ImageFromArrays(color, depth);
        const ToneParams params(glm::vec3(gamma[0], gamma[1], gamma[2]),
                                glm::vec3(luminance[0], luminance[1], luminance[2]),
                                glm::vec3(equalize[0], equalize[1], equalize[2]));
        Image out;
        {
            py::gil_scoped_release nogil;
            if (!ToneMap(out, in, params)) throw Error("tonemap: malformed image");
        }
        return ImageArrays(std::move(out));
    });
    m.def("compare", [](const py::array &render, const py::array &reference) {
        const Image a = ImageFromArrays(render, py::none());
        const Image b = ImageFromArrays(reference, py::none());
        Comparison c;
        {
            py::gil_scoped_release nogil;
            c = CompareImages(a, b);
        }
        // The keys of `fluoray compare --json`; PSNR of identical images is infinity.
        py::dict d;
        d["whole"] = MetricsDict(c.whole), d["lit"] = MetricsDict(c.lit);
        const ROI &r = c.litRegion;
        if (r.All()) {
            d["lit_region"] = py::none();
        } else {
            py::dict region;
            region["x0"] = r.x0, region["x1"] = r.x1, region["y0"] = r.y0, region["y1"] = r.y1;
            d["lit_region"] = region;
        }
        return d;
    });
    m.def(
        "write",
        [](const std::string &path, const py::array &color, const py::object &depth, int bits) {
            const Image img = ImageFromArrays(color, depth);
            WriteOptions o;
            o.bits = bits;
            py::gil_scoped_release nogil;
            WriteImage(path, img, o);
        },
        py::arg("path"), py::arg("color"), py::arg("depth") = py::none(), py::arg("bits") = 0);
    m.def("read_image", [](const std::string &path) {
        Image img;
        {
            py::gil_scoped_release nogil;
            img = ReadImage(path);
        }
        return ImageArrays(std::move(img));
    });
    m.def("thread_count", &ThreadCount);
}
