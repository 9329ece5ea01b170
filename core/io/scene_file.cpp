#include "io/scene_file.h"

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <type_traits>
#include <utility>

namespace fenestra {
namespace {

namespace fs = std::filesystem;
// Insertion order keeps the written file in the order a person reads it.
using Json = nlohmann::ordered_json;

constexpr const char* kFormatName = "fenestra-scene";
constexpr std::size_t kAlignment = 8;  // every array starts on a multiple of 8 bytes

template <class T>
const char* dtype_of() {
    if constexpr (std::is_same_v<T, float>) return "<f4";
    if constexpr (std::is_same_v<T, double>) return "<f8";
    if constexpr (std::is_same_v<T, uint32_t>) return "<u4";
    if constexpr (std::is_same_v<T, int32_t>) return "<i4";
}

// The sidecar is little-endian whatever the host, since numpy reads it by the dtype string.
bool host_is_little_endian() {
    const uint16_t one = 1;
    unsigned char first;
    std::memcpy(&first, &one, 1);
    return first == 1;
}

template <class T>
void swap_to_little_endian(T* data, std::size_t count) {
    if (host_is_little_endian()) return;
    for (std::size_t i = 0; i < count; ++i) {
        unsigned char* b = reinterpret_cast<unsigned char*>(data + i);
        for (std::size_t k = 0; k < sizeof(T) / 2; ++k) std::swap(b[k], b[sizeof(T) - 1 - k]);
    }
}

std::string in_quotes(const std::string& s) {
    return "'" + s + "'";
}

std::string sidecar_path(const std::string& path) {
    const std::string ext = ".json";
    if (path.size() >= ext.size() && path.compare(path.size() - ext.size(), ext.size(), ext) == 0)
        return path.substr(0, path.size() - ext.size()) + ".bin";
    return path + ".bin";
}

std::vector<double> flatten(const std::vector<Vec3>& v) {
    std::vector<double> flat;
    flat.reserve(3 * v.size());
    for (const Vec3& p : v) flat.insert(flat.end(), {p.x, p.y, p.z});
    return flat;
}

Json to_json(Vec3 v) {
    return Json::array({v.x, v.y, v.z});
}
Json to_json(Rgb c) {
    return Json::array({c.r, c.g, c.b});
}

const char* kind_name(Material::Kind kind) {
    switch (kind) {
        case Material::Kind::Diffuse:
            return "diffuse";
        case Material::Kind::Black:
            return "black";
        case Material::Kind::Glass:
            return "glass";
        case Material::Kind::Emitter:
            return "emitter";
    }
    return "black";
}

// ---- writing ----------------------------------------------------------------------------

// Accumulates the sidecar bytes and the matching "arrays" table of the JSON.
class BufferWriter {
  public:
    template <class T>
    std::string add(const std::string& name, std::vector<T> data, std::vector<std::size_t> shape) {
        while (bytes_.size() % kAlignment) bytes_.push_back(0);
        swap_to_little_endian(data.data(), data.size());
        const std::size_t offset = bytes_.size();
        bytes_.resize(offset + data.size() * sizeof(T));
        if (!data.empty())
            std::memcpy(bytes_.data() + offset, data.data(), data.size() * sizeof(T));
        arrays_[name] = {
            {"dtype", dtype_of<T>()}, {"shape", shape}, {"offset", offset}, {"count", data.size()}};
        return name;
    }
    const std::vector<char>& bytes() const { return bytes_; }
    const Json& arrays() const { return arrays_; }

  private:
    std::vector<char> bytes_;
    Json arrays_ = Json::object();
};

void write_file(const std::string& path, const char* data, std::size_t size, const char* what) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    if (out) out.write(data, static_cast<std::streamsize>(size));
    if (out) out.close();
    if (!out) throw std::runtime_error(std::string("cannot write ") + what + " " + in_quotes(path));
}

// ---- reading ----------------------------------------------------------------------------

// Everything that reads one file, so every message names that file.
class SceneReader {
  public:
    explicit SceneReader(std::string path) : path_(std::move(path)) {}

    [[noreturn]] void fail(const std::string& problem) const {
        throw std::runtime_error("scene file " + in_quotes(path_) + ": " + problem);
    }

    Json parse_document() const {
        std::error_code ec;
        if (!fs::exists(path_, ec)) fail("file does not exist");
        if (fs::is_directory(path_, ec)) fail("is a directory, not a file");
        std::ifstream in(path_, std::ios::binary);
        if (!in) fail("cannot be opened for reading");
        Json doc;
        try {
            doc = Json::parse(in);
        } catch (const Json::parse_error& e) {
            fail(std::string("not valid JSON: ") + e.what());
        }
        if (!doc.is_object()) fail("not a Fenestra scene: the top level is not a JSON object");
        const Json* format = find(doc, "format");
        if (!format || !format->is_string() || *format != kFormatName)
            fail(std::string("not a Fenestra scene: \"format\" is ") +
                 (format ? format->dump() : "missing") + ", expected \"" + kFormatName + "\"");
        const Json* version = find(doc, "version");
        if (!version)
            fail("no \"version\" field; this build supports version " +
                 std::to_string(kSceneFileVersion));
        if (!version->is_number_integer() || *version != kSceneFileVersion)
            fail("scene file version " + version->dump() +
                 " is not supported; this build supports version " +
                 std::to_string(kSceneFileVersion) + " only");
        return doc;
    }

    void open_buffer(const Json& doc) {
        const std::string name = string(member(doc, "buffer", ""), "buffer");
        // The sidecar sits next to the JSON, wherever the pair was moved.
        buffer_path_ = (fs::path(path_).parent_path() / name).string();
        std::error_code ec;
        if (!fs::is_regular_file(buffer_path_, ec))
            fail("binary sidecar " + in_quotes(buffer_path_) + " is missing");
        buffer_size_ = fs::file_size(buffer_path_, ec);
        if (ec) fail("cannot read the size of sidecar " + in_quotes(buffer_path_));
        buffer_.open(buffer_path_, std::ios::binary);
        if (!buffer_) fail("binary sidecar " + in_quotes(buffer_path_) + " cannot be opened");
        arrays_ = &member(doc, "arrays", "");
        if (!arrays_->is_object()) fail("\"arrays\" must be an object");
    }

    // The name of an "arrays" entry, as a section refers to it.
    std::string ref(const Json& section, const std::string& key, const std::string& where) const {
        return string(member(section, key, where), where + "." + key);
    }

    // Reads array `name` from the sidecar. `shape` gives the expected extents, -1 for free
    // ones, which are filled in from the file.
    template <class T>
    std::vector<T> array(const std::string& name, std::vector<int64_t>& shape) {
        const std::string at = "array " + in_quotes(name);
        const Json* entry = find(*arrays_, name);
        if (!entry) fail(at + " is missing from \"arrays\"");
        const std::string dtype = string(member(*entry, "dtype", at), at + " dtype");
        if (dtype != dtype_of<T>())
            fail(at + " has dtype " + dtype + ", expected " + dtype_of<T>());
        const Json& file_shape = member(*entry, "shape", at);
        if (!file_shape.is_array() || file_shape.size() != shape.size())
            fail(at + " has shape " + file_shape.dump() + ", expected " + describe(shape));
        uint64_t count = 1;
        for (std::size_t d = 0; d < shape.size(); ++d) {
            const uint64_t extent = unsigned_integer(file_shape[d], at + " shape");
            if (shape[d] >= 0 && extent != static_cast<uint64_t>(shape[d]))
                fail(at + " has shape " + file_shape.dump() + ", expected " + describe(shape));
            if (extent && count > std::numeric_limits<uint64_t>::max() / extent)
                fail(at + " shape is too large");
            count *= extent;
            shape[d] = static_cast<int64_t>(extent);
        }
        const Json& file_count = member(*entry, "count", at);
        if (unsigned_integer(file_count, at + " count") != count)
            fail(at + " count " + file_count.dump() + " does not match its shape " +
                 file_shape.dump());
        const uint64_t offset = unsigned_integer(member(*entry, "offset", at), at + " offset");
        if (offset > buffer_size_ || count > (buffer_size_ - offset) / sizeof(T))
            fail("binary sidecar " + in_quotes(buffer_path_) + " is too short for " + at +
                 ": needs " + std::to_string(count * sizeof(T)) + " bytes at offset " +
                 std::to_string(offset) + ", the file has " + std::to_string(buffer_size_) +
                 " bytes");
        std::vector<T> data(count);
        buffer_.seekg(static_cast<std::streamoff>(offset));
        buffer_.read(reinterpret_cast<char*>(data.data()),
                     static_cast<std::streamsize>(count * sizeof(T)));
        if (!buffer_) fail("cannot read " + at + " from sidecar " + in_quotes(buffer_path_));
        swap_to_little_endian(data.data(), data.size());
        return data;
    }

    static const Json* find(const Json& obj, const std::string& key) {
        auto it = obj.find(key);
        return it == obj.end() ? nullptr : &*it;
    }
    const Json& member(const Json& obj, const std::string& key, const std::string& where) const {
        const std::string name = where.empty() ? key : where + "." + key;
        if (!obj.is_object()) fail((where.empty() ? "document" : where) + " must be an object");
        const Json* j = find(obj, key);
        if (!j) fail("\"" + name + "\" is missing");
        return *j;
    }
    std::string string(const Json& j, const std::string& where) const {
        if (!j.is_string()) fail(where + " must be a string, got " + j.dump());
        return j.get<std::string>();
    }
    double number(const Json& j, const std::string& where) const {
        if (!j.is_number()) fail(where + " must be a number, got " + j.dump());
        return j.get<double>();
    }
    uint64_t unsigned_integer(const Json& j, const std::string& where) const {
        // nlohmann stores non-negative literals as unsigned, negative ones as signed.
        if (!j.is_number_unsigned())
            fail(where + " must be a non-negative integer, got " + j.dump());
        return j.get<uint64_t>();
    }
    int integer(const Json& j, const std::string& where) const {
        const bool fits =
            j.is_number_unsigned()
                ? j.get<uint64_t>() <= static_cast<uint64_t>(std::numeric_limits<int>::max())
                : j.is_number_integer() && j.get<int64_t>() >= std::numeric_limits<int>::min();
        if (!fits) fail(where + " must be an integer, got " + j.dump());
        return static_cast<int>(j.get<int64_t>());
    }
    Vec3 vec3(const Json& j, const std::string& where) const {
        if (!j.is_array() || j.size() != 3) fail(where + " must be [x, y, z], got " + j.dump());
        return {number(j[0], where), number(j[1], where), number(j[2], where)};
    }
    Rgb rgb(const Json& j, const std::string& where) const {
        if (!j.is_array() || j.size() != 3) fail(where + " must be [r, g, b], got " + j.dump());
        return {number(j[0], where), number(j[1], where), number(j[2], where)};
    }

    // Runs a constructor that validates, so hand-built and loaded scenes share one message.
    template <class F>
    auto validated(const std::string& where, F&& make) const {
        try {
            return make();
        } catch (const std::invalid_argument& e) {
            fail(where + ": " + e.what());
        }
    }

  private:
    static std::string describe(const std::vector<int64_t>& shape) {
        std::string s = "[";
        for (std::size_t d = 0; d < shape.size(); ++d)
            s += (d ? ", " : "") + (shape[d] < 0 ? std::string("any") : std::to_string(shape[d]));
        return s + "]";
    }

    std::string path_, buffer_path_;
    std::ifstream buffer_;
    uint64_t buffer_size_ = 0;
    const Json* arrays_ = nullptr;
};

bool present(const Json* j) {
    return j && !j->is_null();
}

std::vector<Vec3> unflatten(const std::vector<double>& flat) {
    std::vector<Vec3> v(flat.size() / 3);
    for (std::size_t i = 0; i < v.size(); ++i)
        v[i] = {flat[3 * i], flat[3 * i + 1], flat[3 * i + 2]};
    return v;
}

Material read_material(const SceneReader& r, const Json& j, const std::string& where) {
    const std::string kind = r.string(r.member(j, "kind", where), where + ".kind");
    // Only the fields the kind uses are read; the constructors reset the others.
    return r.validated(where, [&] {
        if (kind == "diffuse")
            return Material::diffuse(
                r.rgb(r.member(j, "reflectance", where), where + ".reflectance"));
        if (kind == "black") return Material::black();
        if (kind == "glass")
            return Material::glass(
                r.number(r.member(j, "ior", where), where + ".ior"),
                r.number(r.member(j, "transmissivity", where), where + ".transmissivity"));
        if (kind == "emitter")
            return Material::emitter(
                r.rgb(r.member(j, "luminance", where), where + ".luminance"),
                r.rgb(r.member(j, "reflectance", where), where + ".reflectance"));
        r.fail(where + ".kind must be diffuse, black, glass or emitter, got \"" + kind + "\"");
    });
}

}  // namespace

void save_scene(const SceneDesc& scene, const std::string& path) {
    const std::size_t nv = scene.vertex_count(), nt = scene.triangle_count();
    auto refuse = [&](const std::string& why) {
        throw std::runtime_error("cannot save scene " + in_quotes(path) + ": " + why);
    };
    // Refuse what load_scene would reject, rather than write a file that cannot be read back.
    try {
        scene.check_region();
    } catch (const std::invalid_argument& e) {
        refuse(e.what());
    }
    if (scene.vertices.size() % 3 || scene.triangles.size() % 3)
        refuse("vertices and triangles need 3 values per row");
    if (scene.material_ids.size() != nt || scene.portal_tags.size() != nt)
        refuse("material_ids and portal_tags need one entry per triangle");
    if (scene.sensors && scene.sensors->points.size() != scene.sensors->normals.size())
        refuse("sensors need as many normals as points");

    BufferWriter buf;
    Json doc;
    const std::string bin_path = sidecar_path(path);
    doc["format"] = kFormatName;
    doc["version"] = kSceneFileVersion;
    doc["buffer"] = fs::path(bin_path).filename().string();

    buf.add("vertices", scene.vertices, {nv, 3});
    buf.add("triangles", scene.triangles, {nt, 3});
    buf.add("material_ids", scene.material_ids, {nt});
    buf.add("portal_tags", scene.portal_tags, {nt});

    Json materials = Json::array();
    for (const Material& m : scene.materials)
        materials.push_back({{"kind", kind_name(m.kind)},
                             {"reflectance", to_json(m.reflectance)},
                             {"ior", m.ior},
                             {"transmissivity", m.transmissivity},
                             {"luminance", to_json(m.luminance)}});
    Json meshes = Json::array();
    for (const MeshRange& m : scene.meshes)
        meshes.push_back({{"name", m.name},
                          {"first_triangle", m.first_triangle},
                          {"triangle_count", m.triangle_count}});

    Json sky = nullptr;
    if (scene.sky) {
        const Sky& s = *scene.sky;
        const std::size_t nth = s.theta_deg().size(), nph = s.phi_deg().size();
        sky = {{"description", s.description()},
               {"theta_deg", buf.add("sky_theta_deg", s.theta_deg(), {nth})},
               {"phi_deg", buf.add("sky_phi_deg", s.phi_deg(), {nph})},
               {"luminance", buf.add("sky_luminance", s.values(), {nth, nph})}};
    }
    Json sun = nullptr;
    if (scene.sun)
        sun = {{"elevation_deg", scene.sun->elevation_deg()},
               {"azimuth_deg", scene.sun->azimuth_deg()},
               {"normal_illuminance", scene.sun->normal_illuminance()},
               {"angular_diameter_deg", scene.sun->angular_diameter_deg()}};
    Json camera = nullptr;
    if (scene.camera) {
        const Camera& c = *scene.camera;
        camera = {{"position", to_json(c.position)},
                  {"look_at", to_json(c.look_at)},
                  {"up", to_json(c.up)},
                  {"fov_deg", c.fov_deg},
                  {"width", c.width},
                  {"height", c.height}};
    }
    Json sensors = nullptr;
    if (scene.sensors) {
        const std::size_t k = scene.sensors->size();
        sensors = {{"points", buf.add("sensor_points", flatten(scene.sensors->points), {k, 3})},
                   {"normals", buf.add("sensor_normals", flatten(scene.sensors->normals), {k, 3})}};
    }
    Json region = nullptr;
    if (scene.region) {
        const Region& r = *scene.region;
        region = Json::array({r.x0, r.y0, r.x1, r.y1});
    }

    doc["arrays"] = buf.arrays();
    doc["materials"] = std::move(materials);
    doc["meshes"] = std::move(meshes);
    doc["sky"] = std::move(sky);
    doc["sun"] = std::move(sun);
    doc["camera"] = std::move(camera);
    doc["sensors"] = std::move(sensors);
    doc["region"] = std::move(region);

    // The sidecar first: a JSON on disk never names arrays that were not written.
    write_file(bin_path, buf.bytes().data(), buf.bytes().size(), "scene sidecar");
    const std::string text = doc.dump(2) + "\n";
    write_file(path, text.data(), text.size(), "scene file");
}

SceneDesc load_scene(const std::string& path) {
    SceneReader r(path);
    const Json doc = r.parse_document();
    r.open_buffer(doc);
    SceneDesc scene;

    std::vector<int64_t> vshape{-1, 3}, tshape{-1, 3};
    scene.vertices = r.array<float>("vertices", vshape);
    scene.triangles = r.array<uint32_t>("triangles", tshape);
    const uint64_t nv = static_cast<uint64_t>(vshape[0]), nt = static_cast<uint64_t>(tshape[0]);
    std::vector<int64_t> per_triangle{tshape[0]};
    scene.material_ids = r.array<uint32_t>("material_ids", per_triangle);
    scene.portal_tags = r.array<int32_t>("portal_tags", per_triangle);

    // The same checks add_mesh makes, since the arrays bypass it.
    for (float v : scene.vertices)
        if (!std::isfinite(v)) r.fail("vertices contain NaN or infinite values");
    for (std::size_t i = 0; i < scene.triangles.size(); ++i)
        if (scene.triangles[i] >= nv)
            r.fail("triangle " + std::to_string(i / 3) + " has vertex index " +
                   std::to_string(scene.triangles[i]) + " out of range [0, " + std::to_string(nv) +
                   ")");
    for (int32_t t : scene.portal_tags)
        if (t < 0 || t > 3)
            r.fail("portal tags must be 0 none, 1 window, 2 door or 3 opening, got " +
                   std::to_string(t));

    const Json& materials = r.member(doc, "materials", "");
    if (!materials.is_array()) r.fail("\"materials\" must be an array");
    for (std::size_t i = 0; i < materials.size(); ++i)
        scene.materials.push_back(
            read_material(r, materials[i], "materials[" + std::to_string(i) + "]"));
    for (std::size_t i = 0; i < scene.material_ids.size(); ++i)
        if (scene.material_ids[i] >= scene.materials.size())
            r.fail("triangle " + std::to_string(i) + " has material id " +
                   std::to_string(scene.material_ids[i]) + " out of range [0, " +
                   std::to_string(scene.materials.size()) + ")");

    const Json& meshes = r.member(doc, "meshes", "");
    if (!meshes.is_array()) r.fail("\"meshes\" must be an array");
    for (std::size_t i = 0; i < meshes.size(); ++i) {
        const std::string where = "meshes[" + std::to_string(i) + "]";
        MeshRange m;
        m.name = r.string(r.member(meshes[i], "name", where), where + ".name");
        const uint64_t first = r.unsigned_integer(r.member(meshes[i], "first_triangle", where),
                                                  where + ".first_triangle");
        const uint64_t count = r.unsigned_integer(r.member(meshes[i], "triangle_count", where),
                                                  where + ".triangle_count");
        if (first > nt || count > nt - first)
            r.fail(where + " (" + in_quotes(m.name) + ") covers triangles [" +
                   std::to_string(first) + ", " + std::to_string(first + count) + "), beyond the " +
                   std::to_string(nt) + " triangles of the scene");
        m.first_triangle = static_cast<uint32_t>(first);
        m.triangle_count = static_cast<uint32_t>(count);
        scene.meshes.push_back(std::move(m));
    }

    // Optional sections: null or absent means "not set".
    if (const Json* sky = SceneReader::find(doc, "sky"); present(sky)) {
        std::vector<int64_t> th{-1}, ph{-1};
        auto theta = r.array<double>(r.ref(*sky, "theta_deg", "sky"), th);
        auto phi = r.array<double>(r.ref(*sky, "phi_deg", "sky"), ph);
        std::vector<int64_t> lshape{th[0], ph[0]};
        auto lum = r.array<double>(r.ref(*sky, "luminance", "sky"), lshape);
        std::string description = r.string(r.member(*sky, "description", "sky"), "sky.description");
        scene.sky = r.validated("sky", [&] {
            return Sky::table(std::move(theta), std::move(phi), std::move(lum),
                              std::move(description));
        });
    }
    if (const Json* sun = SceneReader::find(doc, "sun"); present(sun)) {
        auto num = [&](const char* key) {
            return r.number(r.member(*sun, key, "sun"), std::string("sun.") + key);
        };
        const double e = num("elevation_deg"), a = num("azimuth_deg"),
                     n = num("normal_illuminance"), d = num("angular_diameter_deg");
        scene.sun = r.validated("sun", [&] { return Sun(e, a, n, d); });
    }
    if (const Json* cam = SceneReader::find(doc, "camera"); present(cam)) {
        auto vec = [&](const char* key) {
            return r.vec3(r.member(*cam, key, "camera"), std::string("camera.") + key);
        };
        auto num = [&](const char* key) {
            return r.number(r.member(*cam, key, "camera"), std::string("camera.") + key);
        };
        auto whole = [&](const char* key) {
            return r.integer(r.member(*cam, key, "camera"), std::string("camera.") + key);
        };
        const Vec3 position = vec("position"), look_at = vec("look_at"), up = vec("up");
        const double fov = num("fov_deg");
        const int width = whole("width"), height = whole("height");
        scene.camera = r.validated(
            "camera", [&] { return Camera(position, look_at, up, fov, width, height); });
    }
    if (const Json* sen = SceneReader::find(doc, "sensors"); present(sen)) {
        std::vector<int64_t> pshape{-1, 3};
        auto points = r.array<double>(r.ref(*sen, "points", "sensors"), pshape);
        std::vector<int64_t> nshape{pshape[0], 3};
        auto normals = r.array<double>(r.ref(*sen, "normals", "sensors"), nshape);
        scene.sensors =
            r.validated("sensors", [&] { return Sensors(unflatten(points), unflatten(normals)); });
        // Normals were unit when saved; normalizing again could move the last bit, so a normal
        // already unit to rounding is kept as stored and the round trip stays exact.
        const std::vector<Vec3> stored = unflatten(normals);
        for (std::size_t i = 0; i < stored.size(); ++i)
            if (std::abs(length(stored[i]) - 1.0) < 1e-12) scene.sensors->normals[i] = stored[i];
    }
    if (const Json* reg = SceneReader::find(doc, "region"); present(reg)) {
        if (!reg->is_array() || reg->size() != 4)
            r.fail("region must be [x0, y0, x1, y1] or null, got " + reg->dump());
        Region g;
        g.x0 = r.integer((*reg)[0], "region x0");
        g.y0 = r.integer((*reg)[1], "region y0");
        g.x1 = r.integer((*reg)[2], "region x1");
        g.y1 = r.integer((*reg)[3], "region y1");
        scene.region = g;
        r.validated("region", [&] {
            scene.check_region();
            return 0;
        });
    }
    return scene;
}

}  // namespace fenestra
