// The pybind11 module `fenestra._core`: the C++ core as Python sees it. Array shapes and
// dtypes are checked in the pure-Python layer; here arrays arrive as contiguous buffers.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <chrono>
#include <future>

#include "io/image_output.h"
#include "io/scene_file.h"
#include "session/session.h"

namespace py = pybind11;
using namespace fenestra;

namespace {

using DoubleArray = py::array_t<double, py::array::c_style | py::array::forcecast>;
using IntArray = py::array_t<int64_t, py::array::c_style | py::array::forcecast>;

// Any array-like (numpy array, nested lists) as an array, or a TypeError naming `what`.
py::array as_array(const py::object& obj, const std::string& what) {
    py::array a = py::array::ensure(obj);
    if (!a) {
        PyErr_Clear();
        throw py::type_error(what + " must be an array or nested sequence of numbers");
    }
    return a;
}

// numpy's dtype kind: b bool, i/u integer, f float, c complex, O object, U/S text.
void check_kind(const py::array& a, const std::string& what, const std::string& allowed) {
    char kind = a.dtype().kind();
    if (allowed.find(kind) == std::string::npos)
        throw py::type_error(what + " must be " + (allowed == "iu" ? "an integer" : "a numeric") +
                             " array, got dtype " + std::string(py::str(a.dtype())));
}

std::string shape_of(const py::array& a) {
    std::string s = "(";
    for (py::ssize_t i = 0; i < a.ndim(); ++i) s += (i ? ", " : "") + std::to_string(a.shape(i));
    return s + (a.ndim() == 1 ? ",)" : ")");
}

// A (N, 3) numeric array as contiguous float64, or a ValueError naming `what`.
DoubleArray rows_of_3(const py::object& obj, const std::string& what) {
    py::array a = as_array(obj, what);
    check_kind(a, what, "iuf");
    if (a.ndim() != 2 || a.shape(1) != 3)
        throw py::value_error(what + " must have shape (N, 3), got " + shape_of(a));
    return DoubleArray::ensure(a);
}

std::vector<double> to_vector(const DoubleArray& a) {
    return {a.data(), a.data() + a.size()};
}
std::vector<int64_t> to_vector(const IntArray& a) {
    return {a.data(), a.data() + a.size()};
}

Vec3 to_vec3(const std::array<double, 3>& v) {
    return {v[0], v[1], v[2]};
}
std::array<double, 3> from_vec3(Vec3 v) {
    return {v.x, v.y, v.z};
}
Rgb to_rgb(const std::array<double, 3>& v) {
    return {v[0], v[1], v[2]};
}
std::array<double, 3> from_rgb(Rgb c) {
    return {c.r, c.g, c.b};
}

std::vector<Vec3> to_points(const DoubleArray& a) {
    std::vector<Vec3> v(a.size() / 3);
    for (std::size_t i = 0; i < v.size(); ++i)
        v[i] = {a.data()[3 * i], a.data()[3 * i + 1], a.data()[3 * i + 2]};
    return v;
}

py::array_t<double> points_array(const std::vector<Vec3>& v) {
    py::array_t<double> a({static_cast<py::ssize_t>(v.size()), py::ssize_t(3)});
    auto m = a.mutable_unchecked<2>();
    for (std::size_t i = 0; i < v.size(); ++i) {
        m(i, 0) = v[i].x;
        m(i, 1) = v[i].y;
        m(i, 2) = v[i].z;
    }
    return a;
}

py::dict stats_dict(const SessionStats& st) {
    py::dict d;
    d["passes"] = st.passes;
    d["rays_emitted"] = st.rays_emitted;
    d["rays_traced"] = st.rays_traced;
    d["seconds"] = st.seconds;
    d["rays_per_second"] = st.rays_per_second;
    d["useful_fraction"] = st.useful_fraction;
    d["useful_fraction_per_pass"] = st.useful_fraction_per_pass;
    d["threads"] = st.threads;
    d["emission"] = st.emission;
    d["warnings"] = st.warnings;
    py::dict state;
    for (const auto& [k, v] : st.emission_state) state[k.c_str()] = v;
    d["emission_state"] = state;
    return d;
}

template <class T>
py::array_t<T> image_array(const std::vector<T>& data, int height, int width, int channels) {
    std::vector<py::ssize_t> shape{height, width};
    if (channels > 1) shape.push_back(channels);
    py::array_t<T> a(shape);
    std::copy(data.begin(), data.end(), a.mutable_data());
    return a;
}

// Runs the session off the Python thread, polling for Ctrl-C so a long render stays
// interruptible while the GIL is released.
bool run_interruptible(Session& session, int passes, double seconds) {
    py::gil_scoped_release release;
    auto result = std::async(std::launch::async, [&] { return session.run(passes, seconds); });
    while (result.wait_for(std::chrono::milliseconds(50)) != std::future_status::ready) {
        py::gil_scoped_acquire acquire;
        if (PyErr_CheckSignals() != 0) {
            session.cancel();
            result.wait();
            throw py::error_already_set();
        }
    }
    return result.get();
}

}  // namespace

PYBIND11_MODULE(_core, m) {
    m.doc() = "Fenestra's C++ core: forward Monte Carlo daylight transport.";
    py::register_exception_translator([](std::exception_ptr p) {
        try {
            if (p) std::rethrow_exception(p);
        } catch (const std::invalid_argument& e) {
            PyErr_SetString(PyExc_ValueError, e.what());
        }
    });
    m.attr("SCENE_FILE_VERSION") = kSceneFileVersion;

    py::class_<Material>(m, "Material")
        .def_static("diffuse", [](std::array<double, 3> r) { return Material::diffuse(to_rgb(r)); })
        .def_static("black", &Material::black)
        .def_static("glass", &Material::glass, py::arg("ior"), py::arg("transmissivity"))
        .def_static("emitter",
                    [](std::array<double, 3> l, std::array<double, 3> r) {
                        return Material::emitter(to_rgb(l), to_rgb(r));
                    })
        .def_property_readonly("kind",
                               [](const Material& m) {
                                   const char* names[] = {"diffuse", "black", "glass", "emitter"};
                                   return std::string(names[static_cast<int>(m.kind)]);
                               })
        .def_property_readonly("reflectance",
                               [](const Material& m) { return from_rgb(m.reflectance); })
        .def_property_readonly("luminance", [](const Material& m) { return from_rgb(m.luminance); })
        .def_readonly("ior", &Material::ior)
        .def_readonly("transmissivity", &Material::transmissivity)
        .def("__repr__", &Material::describe);

    py::class_<Sky>(m, "Sky")
        .def_static(
            "cie",
            [](int type, double elevation, double azimuth, std::optional<double> e_hz,
               std::optional<double> lz) {
                return Sky::cie(type, elevation, azimuth, e_hz.value_or(0.0), lz.value_or(0.0));
            },
            py::arg("sky_type"), py::arg("sun_elevation"), py::arg("sun_azimuth"),
            py::arg("horizontal_illuminance") = py::none(),
            py::arg("zenith_luminance") = py::none())
        .def_static("uniform", &Sky::uniform, py::arg("luminance"))
        .def_static(
            "table",
            [](const py::object& theta_obj, const py::object& phi_obj, const py::object& l_obj) {
                py::array theta = as_array(theta_obj, "sky table theta"),
                          phi = as_array(phi_obj, "sky table phi"),
                          l = as_array(l_obj, "sky table luminance");
                check_kind(theta, "sky table theta", "iuf");
                check_kind(phi, "sky table phi", "iuf");
                check_kind(l, "sky table luminance", "iuf");
                if (theta.ndim() != 1 || phi.ndim() != 1)
                    throw py::value_error("sky table theta and phi must be 1-D arrays");
                if (l.ndim() != 2 || l.shape(0) != theta.shape(0) || l.shape(1) != phi.shape(0))
                    throw py::value_error(
                        "sky table luminance must have shape (len(theta), len(phi)) = (" +
                        std::to_string(theta.shape(0)) + ", " + std::to_string(phi.shape(0)) +
                        "), got " + shape_of(l));
                return Sky::table(to_vector(DoubleArray::ensure(theta)),
                                  to_vector(DoubleArray::ensure(phi)),
                                  to_vector(DoubleArray::ensure(l)));
            },
            py::arg("theta_deg"), py::arg("phi_deg"), py::arg("luminance"))
        .def("luminance",
             [](const Sky& s, std::array<double, 3> v) {
                 return s.luminance(normalize(to_vec3(v)));
             })
        .def("illuminance",
             [](const Sky& s, std::array<double, 3> n) {
                 return s.illuminance(normalize(to_vec3(n)));
             })
        .def_property_readonly("horizontal_illuminance", &Sky::horizontal_illuminance)
        .def_property_readonly("theta_deg", &Sky::theta_deg)
        .def_property_readonly("phi_deg", &Sky::phi_deg)
        .def_property_readonly("values",
                               [](const Sky& s) {
                                   return image_array(s.values(), int(s.theta_deg().size()),
                                                      int(s.phi_deg().size()), 1);
                               })
        .def("__repr__", [](const Sky& s) { return "Sky(" + s.description() + ")"; });

    py::class_<Sun>(m, "Sun")
        .def(py::init<double, double, double, double>(), py::arg("elevation"), py::arg("azimuth"),
             py::arg("normal_illuminance"), py::arg("angular_diameter") = 0.53)
        .def_property_readonly("elevation", &Sun::elevation_deg)
        .def_property_readonly("azimuth", &Sun::azimuth_deg)
        .def_property_readonly("normal_illuminance", &Sun::normal_illuminance)
        .def_property_readonly("angular_diameter", &Sun::angular_diameter_deg)
        .def_property_readonly("direction", [](const Sun& s) { return from_vec3(s.direction()); })
        .def("__repr__", [](const Sun& s) {
            return "Sun(elevation=" + std::to_string(s.elevation_deg()) +
                   ", azimuth=" + std::to_string(s.azimuth_deg()) +
                   ", normal_illuminance=" + std::to_string(s.normal_illuminance()) + ")";
        });

    py::class_<Camera>(m, "Camera")
        .def(py::init([](std::array<double, 3> pos, std::array<double, 3> at,
                         std::array<double, 3> up, double fov, int w, int h) {
                 return Camera(to_vec3(pos), to_vec3(at), to_vec3(up), fov, w, h);
             }),
             py::arg("position"), py::arg("look_at"),
             py::arg("up") = std::array<double, 3>{0, 0, 1}, py::arg("fov") = 60.0,
             py::arg("width") = 640, py::arg("height") = 480)
        .def_property_readonly("position", [](const Camera& c) { return from_vec3(c.position); })
        .def_property_readonly("look_at", [](const Camera& c) { return from_vec3(c.look_at); })
        .def_property_readonly("up", [](const Camera& c) { return from_vec3(c.up); })
        .def_readonly("fov", &Camera::fov_deg)
        .def_readonly("width", &Camera::width)
        .def_readonly("height", &Camera::height);

    py::class_<Sensors>(m, "Sensors")
        .def(py::init([](const py::object& p, const py::object& n) {
                 return Sensors(to_points(rows_of_3(p, "sensor points")),
                                to_points(rows_of_3(n, "sensor normals")));
             }),
             py::arg("points"), py::arg("normals"))
        .def_property_readonly("points", [](const Sensors& s) { return points_array(s.points); })
        .def_property_readonly("normals", [](const Sensors& s) { return points_array(s.normals); })
        .def("__len__", &Sensors::size);

    py::class_<SceneDesc>(m, "Scene")
        .def(py::init<>())
        .def(
            "add_mesh",
            [](SceneDesc& s, const py::object& v, const py::object& t_obj, const Material& mat,
               const py::object& portal, std::optional<std::string> name) {
                std::string n = name.value_or("mesh" + std::to_string(s.meshes.size()));
                DoubleArray verts = rows_of_3(v, "mesh '" + n + "': vertices");
                py::array t = as_array(t_obj, "mesh '" + n + "': triangles");
                check_kind(t, "mesh '" + n + "': triangles", "iu");
                if (t.ndim() != 2 || t.shape(1) != 3)
                    throw py::value_error(
                        "mesh '" + n + "': triangles must have shape (M, 3), got " + shape_of(t));
                std::vector<int64_t> tags;
                if (!portal.is_none()) {
                    py::array p = py::array::ensure(portal);
                    if (!p)
                        throw py::type_error("mesh '" + n +
                                             "': portal must be None or an array of face tags");
                    check_kind(p, "mesh '" + n + "': portal", "iu");
                    if (p.ndim() != 1 || p.shape(0) != t.shape(0))
                        throw py::value_error("mesh '" + n + "': portal must have shape (M,) = (" +
                                              std::to_string(t.shape(0)) + ",), got " +
                                              shape_of(p));
                    tags = to_vector(IntArray::ensure(p));
                }
                std::size_t before = s.warnings.size();
                s.add_mesh(n, to_vector(verts), to_vector(IntArray::ensure(t)), mat, tags);
                for (std::size_t w = before; w < s.warnings.size(); ++w)
                    if (PyErr_WarnEx(PyExc_UserWarning, s.warnings[w].c_str(), 1) != 0)
                        throw py::error_already_set();
            },
            py::arg("vertices"), py::arg("triangles"),
            py::arg("material") = Material::diffuse(Rgb(0.5)), py::arg("portal") = py::none(),
            py::arg("name") = py::none())
        .def_readwrite("sky", &SceneDesc::sky)
        .def_readwrite("sun", &SceneDesc::sun)
        .def_property(
            "camera", [](const SceneDesc& s) { return s.camera; },
            [](SceneDesc& s, std::optional<Camera> c) {
                auto old = s.camera;
                s.camera = std::move(c);
                try {
                    s.check_region();
                } catch (...) {
                    s.camera = old;
                    throw;
                }
            })
        .def_readwrite("sensors", &SceneDesc::sensors)
        .def_property(
            "region",
            [](const SceneDesc& s) -> std::optional<std::array<int, 4>> {
                if (!s.region) return std::nullopt;
                return std::array<int, 4>{s.region->x0, s.region->y0, s.region->x1, s.region->y1};
            },
            [](SceneDesc& s, std::optional<std::array<int, 4>> r) {
                if (!r) {
                    s.region.reset();
                    return;
                }
                auto old = s.region;
                s.region = Region{(*r)[0], (*r)[1], (*r)[2], (*r)[3]};
                try {
                    s.check_region();
                } catch (...) {
                    s.region = old;
                    throw;
                }
            })
        .def_readonly("warnings", &SceneDesc::warnings)
        .def_property_readonly("triangle_count", &SceneDesc::triangle_count)
        .def_property_readonly("vertex_count", &SceneDesc::vertex_count)
        .def_property_readonly("materials", [](const SceneDesc& s) { return s.materials; })
        .def_property_readonly(
            "meshes",
            [](const SceneDesc& s) {
                py::list out;
                for (const auto& r : s.meshes)
                    out.append(py::make_tuple(r.name, r.first_triangle, r.triangle_count));
                return out;
            })
        .def_property_readonly(
            "vertices",
            [](const SceneDesc& s) { return image_array(s.vertices, int(s.vertex_count()), 3, 1); })
        .def_property_readonly("triangles",
                               [](const SceneDesc& s) {
                                   return image_array(s.triangles, int(s.triangle_count()), 3, 1);
                               })
        .def_property_readonly("material_ids",
                               [](const SceneDesc& s) {
                                   return py::array_t<uint32_t>(s.material_ids.size(),
                                                                s.material_ids.data());
                               })
        .def_property_readonly("portal_tags",
                               [](const SceneDesc& s) {
                                   return py::array_t<int32_t>(s.portal_tags.size(),
                                                               s.portal_tags.data());
                               })
        .def("save", [](const SceneDesc& s, const std::string& path) { save_scene(s, path); });
    m.def(
        "load_scene", [](const std::string& path) { return load_scene(path); }, py::arg("path"));
    m.def(
        "auto_exposure",
        [](const py::object& luminance) {
            py::array a = as_array(luminance, "luminance");
            check_kind(a, "luminance", "fiu");
            if (a.ndim() != 2)
                throw py::value_error("luminance must have shape (height, width), got " +
                                      shape_of(a));
            auto y = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(a);
            const int h = static_cast<int>(a.shape(0)), w = static_cast<int>(a.shape(1));
            return auto_exposure(std::vector<float>(y.data(), y.data() + y.size()), w, h);
        },
        py::arg("luminance"),
        "The exposure save() picks for a PNG: maps the log-average luminance, over blocks of "
        "pixels, to middle grey 0.18.");

    py::class_<Session>(m, "Session")
        .def(py::init([](const SceneDesc& scene, std::optional<Camera> camera,
                         std::optional<Sensors> sensors, std::string emission,
                         std::optional<double> defensive, uint64_t seed, int threads,
                         uint64_t rays_per_pass, int sky_samples, int direct_passes, bool guiding,
                         bool learned_roulette, bool aim_at_glass) {
                 SessionOptions o;
                 o.emission = std::move(emission);
                 o.defensive = defensive;
                 o.seed = seed;
                 o.threads = threads;
                 o.rays_per_pass = rays_per_pass;
                 o.sky_samples = sky_samples;
                 o.direct_passes = direct_passes;
                 o.guiding = guiding;
                 o.learned_roulette = learned_roulette;
                 o.aim_at_glass = aim_at_glass;
                 py::gil_scoped_release release;  // building the BVH and tables can take a while
                 return std::make_unique<Session>(scene, std::move(camera), std::move(sensors), o);
             }),
             py::arg("scene"), py::arg("camera") = py::none(), py::arg("sensors") = py::none(),
             py::arg("emission") = "uniform", py::arg("defensive") = py::none(),
             py::arg("seed") = 0, py::arg("threads") = 0,
             py::arg("rays_per_pass") = SessionOptions{}.rays_per_pass,
             py::arg("sky_samples") = SessionOptions{}.sky_samples,
             py::arg("direct_passes") = SessionOptions{}.direct_passes,
             py::arg("guiding") = SessionOptions{}.guiding,
             py::arg("learned_roulette") = SessionOptions{}.learned_roulette,
             py::arg("aim_at_glass") = SessionOptions{}.aim_at_glass)
        .def(
            "run",
            [](Session& s, std::optional<int> passes, std::optional<double> seconds) {
                if (passes && *passes < 0) throw py::value_error("passes must be >= 0");
                if (seconds && !(*seconds >= 0)) throw py::value_error("seconds must be >= 0");
                return run_interruptible(s, passes.value_or(-1), seconds.value_or(-1.0));
            },
            py::arg("passes") = py::none(), py::arg("seconds") = py::none(),
            "Blocking; releases the GIL. Runs `passes` more passes or for `seconds` (one pass "
            "with neither); a pass under way at the deadline is dropped. Returns False when "
            "cancelled.")
        .def("cancel", &Session::cancel)
        .def("restart", &Session::restart, py::arg("camera") = py::none(),
             "Start over (with a new camera when given), keeping the traced scene and what the "
             "emission strategy learned. Not while run() is under way.")
        .def_property_readonly("width", &Session::width)
        .def_property_readonly("height", &Session::height)
        .def("luminance",
             [](const Session& s) {
                 return image_array(s.frame().luminance, s.height(), s.width(), 1);
             })
        .def("image",
             [](const Session& s) { return image_array(s.frame().rgb, s.height(), s.width(), 3); })
        .def("luminance_error",
             [](const Session& s) {
                 return image_array(s.luminance_error(), s.height(), s.width(), 1);
             })
        .def(
            "ray_entries",
            [](const Session& s) { return image_array(s.ray_entries(), s.height(), s.width(), 1); },
            "(H, W) float32: per pixel, the fraction of emitted rays whose first diffuse "
            "vertex (past any glass) the camera sees there; where rays enter the visible scene.")
        .def("illuminance",
             [](const Session& s) {
                 auto e = s.illuminance();
                 return py::array_t<double>(e.size(), e.data());
             })
        .def("illuminance_error",
             [](const Session& s) {
                 auto e = s.illuminance_error();
                 return py::array_t<double>(e.size(), e.data());
             })
        .def("stats", [](const Session& s) { return stats_dict(s.stats()); })
        .def(
            "snapshot",
            [](const Session& s) {
                SessionSnapshot snap;
                {
                    // Waiting for a pass's end and reading the film need no GIL: other Python
                    // threads go on meanwhile.
                    py::gil_scoped_release release;
                    snap = s.snapshot();
                }
                py::dict d;
                d["image"] = image_array(snap.frame.rgb, snap.frame.height, snap.frame.width, 3);
                d["luminance"] =
                    image_array(snap.frame.luminance, snap.frame.height, snap.frame.width, 1);
                d["luminance_error"] =
                    image_array(snap.luminance_error, snap.frame.height, snap.frame.width, 1);
                d["ray_entries"] =
                    image_array(snap.ray_entries, snap.frame.height, snap.frame.width, 1);
                d["stats"] = stats_dict(snap.stats);
                return d;
            },
            "{'image', 'luminance', 'luminance_error', 'ray_entries', 'stats'}: what those "
            "methods return, read together, so of the same passes while another thread runs "
            "the session.")
        .def(
            "save",
            [](const Session& s, const std::string& path, double exposure) {
                FrameImage f = s.frame();
                py::gil_scoped_release release;
                write_image(f, path, exposure);
            },
            py::arg("path"), py::arg("exposure") = 0.0)
        .def(
            "save_false_colour",
            [](const Session& s, const std::string& path, double lo, double hi) {
                FrameImage f = s.frame();
                py::gil_scoped_release release;
                write_false_colour(f, path, lo, hi);
            },
            py::arg("path"), py::arg("min_cdm2") = 0.0, py::arg("max_cdm2") = 0.0);
}
