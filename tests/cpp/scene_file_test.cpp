#include "io/scene_file.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace fenestra {
namespace {

namespace fs = std::filesystem;

// Bit patterns, not ==, so that -0.0 against 0.0 or a last-bit drift would fail.
template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
    return a.size() == b.size() &&
           (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}
bool same_bits(double a, double b) {
    return std::memcmp(&a, &b, sizeof a) == 0;
}
bool same_bits(Vec3 a, Vec3 b) {
    return same_bits(a.x, b.x) && same_bits(a.y, b.y) && same_bits(a.z, b.z);
}
bool same_bits(Rgb a, Rgb b) {
    return same_bits(a.r, b.r) && same_bits(a.g, b.g) && same_bits(a.b, b.b);
}

SceneDesc make_scene() {
    SceneDesc s;
    // A floor and a wall, with a degenerate triangle that add_mesh drops (and warns about),
    // -0.0 and values that are not exact in float to exercise the bit-exact round trip.
    s.add_mesh("walls", {0, 0, -0.0, 4.1, 0, 0, 4.1, 3.3, 0, 0, 3.3, 0, 0, 3.3, 2.7, 4.1, 3.3, 2.7},
               {0, 1, 2, 0, 2, 3, 3, 2, 4, 0, 0, 1}, Material::diffuse(Rgb(0.5, 0.45, 1.0 / 3)),
               {0, 3, 3, 0});
    s.add_mesh("window", {1, 0, 0.9, 3, 0, 0.9, 3, 0, 2.1, 1, 0, 2.1}, {0, 1, 2, 0, 2, 3},
               Material::glass(1.52, 0.96), {1, 1});
    s.add_mesh("lamp", {2, 2, 2.6, 2.2, 2, 2.6, 2.2, 2.2, 2.6}, {0, 1, 2},
               Material::emitter(Rgb(1200, 1100.5, 900.25), Rgb(0.1)), {});
    s.add_mesh("door", {4.1, 1, 0, 4.1, 2, 0, 4.1, 2, 2.1}, {0, 1, 2}, Material::black(), {2});
    s.sky = Sky::cie(12, 60, 180, 10000, 0);
    s.sun = Sun(60, 180, 80000.125, 0.53);
    s.camera = Camera({1.5, -0.2, 1.6}, {1.7, 3.0, 1.2}, {0, 0, 1}, 55.5, 64, 48);
    // Non-unit normals: the constructor normalizes them, the file must keep those bits.
    s.sensors = Sensors({{1, 1, 0.85}, {2.5, 1.7, 0.85}, {0.1, 0.2, 0.3}},
                        {{0, 0, 2}, {0.3, 0.4, 1}, {1, 1e-3, -0.7}});
    s.region = Region{4, 6, 40, 30};
    return s;
}

class SceneFileTest : public ::testing::Test {
  protected:
    void SetUp() override {
        dir_ = fs::temp_directory_path() /
               ("fenestra_scene_file_" + std::to_string(::getpid()) + "_" +
                ::testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::remove_all(dir_);
        fs::create_directories(dir_);
    }
    void TearDown() override { fs::remove_all(dir_); }

    std::string path(const std::string& name) const { return (dir_ / name).string(); }
    static nlohmann::json read_json(const std::string& p) {
        std::ifstream in(p);
        return nlohmann::json::parse(in);
    }
    static void write_text(const std::string& p, const std::string& text) {
        std::ofstream(p, std::ios::binary | std::ios::trunc) << text;
    }
    // load_scene's message, or "" when it did not throw std::runtime_error.
    static std::string load_error(const std::string& p) {
        try {
            load_scene(p);
        } catch (const std::runtime_error& e) {
            return e.what();
        }
        return "";
    }

    fs::path dir_;
};

TEST_F(SceneFileTest, RoundTripIsExact) {
    const SceneDesc a = make_scene();
    ASSERT_FALSE(a.warnings.empty());  // the degenerate triangle
    const std::string p = path("room.fenestra.json");
    save_scene(a, p);
    EXPECT_TRUE(fs::exists(path("room.fenestra.bin")));
    const SceneDesc b = load_scene(p);

    EXPECT_TRUE(same_bits(a.vertices, b.vertices));
    EXPECT_EQ(a.triangles, b.triangles);
    EXPECT_EQ(a.material_ids, b.material_ids);
    EXPECT_EQ(a.portal_tags, b.portal_tags);
    EXPECT_TRUE(b.warnings.empty());  // warnings are not saved

    ASSERT_EQ(a.materials.size(), b.materials.size());
    for (std::size_t i = 0; i < a.materials.size(); ++i) {
        SCOPED_TRACE(a.materials[i].describe());
        EXPECT_EQ(a.materials[i].kind, b.materials[i].kind);
        EXPECT_TRUE(same_bits(a.materials[i].reflectance, b.materials[i].reflectance));
        EXPECT_TRUE(same_bits(a.materials[i].ior, b.materials[i].ior));
        EXPECT_TRUE(same_bits(a.materials[i].transmissivity, b.materials[i].transmissivity));
        EXPECT_TRUE(same_bits(a.materials[i].luminance, b.materials[i].luminance));
    }
    ASSERT_EQ(a.meshes.size(), b.meshes.size());
    for (std::size_t i = 0; i < a.meshes.size(); ++i) {
        EXPECT_EQ(a.meshes[i].name, b.meshes[i].name);
        EXPECT_EQ(a.meshes[i].first_triangle, b.meshes[i].first_triangle);
        EXPECT_EQ(a.meshes[i].triangle_count, b.meshes[i].triangle_count);
    }

    ASSERT_TRUE(b.sky);
    EXPECT_TRUE(same_bits(a.sky->theta_deg(), b.sky->theta_deg()));
    EXPECT_TRUE(same_bits(a.sky->phi_deg(), b.sky->phi_deg()));
    EXPECT_TRUE(same_bits(a.sky->values(), b.sky->values()));
    EXPECT_EQ(b.sky->description(), a.sky->description());
    EXPECT_NEAR(b.sky->horizontal_illuminance(), 10000, 1e-6);

    ASSERT_TRUE(b.sun);
    EXPECT_TRUE(same_bits(a.sun->elevation_deg(), b.sun->elevation_deg()));
    EXPECT_TRUE(same_bits(a.sun->azimuth_deg(), b.sun->azimuth_deg()));
    EXPECT_TRUE(same_bits(a.sun->normal_illuminance(), b.sun->normal_illuminance()));
    EXPECT_TRUE(same_bits(a.sun->angular_diameter_deg(), b.sun->angular_diameter_deg()));

    ASSERT_TRUE(b.camera);
    EXPECT_TRUE(same_bits(a.camera->position, b.camera->position));
    EXPECT_TRUE(same_bits(a.camera->look_at, b.camera->look_at));
    EXPECT_TRUE(same_bits(a.camera->up, b.camera->up));
    EXPECT_TRUE(same_bits(a.camera->fov_deg, b.camera->fov_deg));
    EXPECT_EQ(a.camera->width, b.camera->width);
    EXPECT_EQ(a.camera->height, b.camera->height);
    EXPECT_TRUE(same_bits(a.camera->direction(10.5, 7.25), b.camera->direction(10.5, 7.25)));

    ASSERT_TRUE(b.sensors);
    ASSERT_EQ(a.sensors->size(), b.sensors->size());
    for (std::size_t i = 0; i < a.sensors->size(); ++i) {
        EXPECT_TRUE(same_bits(a.sensors->points[i], b.sensors->points[i])) << i;
        EXPECT_TRUE(same_bits(a.sensors->normals[i], b.sensors->normals[i])) << i;
    }

    ASSERT_TRUE(b.region);
    EXPECT_EQ(a.region->x0, b.region->x0);
    EXPECT_EQ(a.region->y0, b.region->y0);
    EXPECT_EQ(a.region->x1, b.region->x1);
    EXPECT_EQ(a.region->y1, b.region->y1);
}

TEST_F(SceneFileTest, EmptySectionsAreNull) {
    SceneDesc a;
    a.add_mesh("quad", {0, 0, 0, 1, 0, 0, 1, 1, 0}, {0, 1, 2}, Material::diffuse(Rgb(0.2)), {});
    const std::string p = path("bare.fenestra.json");
    save_scene(a, p);
    const nlohmann::json j = read_json(p);
    for (const char* key : {"sky", "sun", "camera", "sensors", "region"})
        EXPECT_TRUE(j[key].is_null()) << key;
    const SceneDesc b = load_scene(p);
    EXPECT_FALSE(b.sky || b.sun || b.camera || b.sensors || b.region);
    EXPECT_TRUE(same_bits(a.vertices, b.vertices));
}

TEST_F(SceneFileTest, SidecarIsReadableAtTheJsonOffsets) {
    const SceneDesc a = make_scene();
    const std::string p = path("room.fenestra.json");
    save_scene(a, p);
    const nlohmann::json j = read_json(p);
    EXPECT_EQ(j["format"], "fenestra-scene");
    EXPECT_EQ(j["version"], 1);
    ASSERT_EQ(j["buffer"], "room.fenestra.bin");
    for (const auto& [name, entry] : j["arrays"].items())
        EXPECT_EQ(entry["offset"].get<std::size_t>() % 8, 0u) << name;

    const nlohmann::json& v = j["arrays"]["vertices"];
    EXPECT_EQ(v["dtype"], "<f4");
    EXPECT_EQ(v["shape"], nlohmann::json::array({a.vertex_count(), 3}));
    ASSERT_EQ(v["count"], a.vertices.size());
    std::ifstream bin(path("room.fenestra.bin"), std::ios::binary);
    bin.seekg(v["offset"].get<std::streamoff>());
    std::vector<float> raw(a.vertices.size());
    bin.read(reinterpret_cast<char*>(raw.data()), static_cast<std::streamsize>(raw.size() * 4));
    ASSERT_TRUE(bin);
    EXPECT_TRUE(same_bits(raw, a.vertices));

    EXPECT_EQ(j["arrays"]["triangles"]["dtype"], "<u4");
    EXPECT_EQ(j["arrays"]["portal_tags"]["dtype"], "<i4");
    EXPECT_EQ(j["arrays"][j["sky"]["luminance"].get<std::string>()]["shape"],
              nlohmann::json::array({a.sky->theta_deg().size(), a.sky->phi_deg().size()}));
    EXPECT_EQ(j["arrays"][j["sensors"]["normals"].get<std::string>()]["dtype"], "<f8");
}

TEST_F(SceneFileTest, SidecarNameWithoutJsonExtension) {
    const std::string p = path("room.scene");
    save_scene(make_scene(), p);
    EXPECT_TRUE(fs::exists(path("room.scene.bin")));
    EXPECT_EQ(read_json(p)["buffer"], "room.scene.bin");
    EXPECT_EQ(load_scene(p).triangle_count(), make_scene().triangle_count());
}

TEST_F(SceneFileTest, MissingFile) {
    const std::string p = path("nowhere.fenestra.json");
    const std::string msg = load_error(p);
    EXPECT_NE(msg.find(p), std::string::npos) << msg;
    EXPECT_NE(msg.find("does not exist"), std::string::npos) << msg;
}

TEST_F(SceneFileTest, GarbageJson) {
    const std::string p = path("garbage.fenestra.json");
    write_text(p, "this is { not json");
    const std::string msg = load_error(p);
    EXPECT_NE(msg.find(p), std::string::npos) << msg;
    EXPECT_NE(msg.find("not valid JSON"), std::string::npos) << msg;
}

TEST_F(SceneFileTest, WrongFormat) {
    const std::string p = path("other.json");
    write_text(p, R"({"format": "gltf", "version": 1})");
    const std::string msg = load_error(p);
    EXPECT_NE(msg.find(p), std::string::npos) << msg;
    EXPECT_NE(msg.find("fenestra-scene"), std::string::npos) << msg;
}

TEST_F(SceneFileTest, UnsupportedVersion) {
    const std::string p = path("room.fenestra.json");
    save_scene(make_scene(), p);
    nlohmann::json j = read_json(p);
    j["version"] = 2;
    write_text(p, j.dump());
    const std::string msg = load_error(p);
    EXPECT_NE(msg.find(p), std::string::npos) << msg;
    EXPECT_NE(msg.find("version 2"), std::string::npos) << msg;
    EXPECT_NE(msg.find("supports version 1"), std::string::npos) << msg;

    j.erase("version");
    write_text(p, j.dump());
    EXPECT_NE(load_error(p).find("\"version\""), std::string::npos) << load_error(p);
}

TEST_F(SceneFileTest, TruncatedSidecar) {
    const std::string p = path("room.fenestra.json"), bin = path("room.fenestra.bin");
    save_scene(make_scene(), p);
    fs::resize_file(bin, fs::file_size(bin) - 8);
    const std::string msg = load_error(p);
    EXPECT_NE(msg.find(p), std::string::npos) << msg;
    EXPECT_NE(msg.find(bin), std::string::npos) << msg;
    EXPECT_NE(msg.find("too short"), std::string::npos) << msg;

    fs::remove(bin);
    EXPECT_NE(load_error(p).find("missing"), std::string::npos) << load_error(p);
}

TEST_F(SceneFileTest, WrongDtypeAndShape) {
    const std::string p = path("room.fenestra.json");
    save_scene(make_scene(), p);
    nlohmann::json j = read_json(p);
    j["arrays"]["vertices"]["dtype"] = "<f8";
    write_text(p, j.dump());
    std::string msg = load_error(p);
    EXPECT_NE(msg.find("dtype"), std::string::npos) << msg;
    EXPECT_NE(msg.find("vertices"), std::string::npos) << msg;

    j = read_json(p);
    j["arrays"]["vertices"]["dtype"] = "<f4";
    j["arrays"]["material_ids"]["shape"] = {1};
    j["arrays"]["material_ids"]["count"] = 1;
    write_text(p, j.dump());
    msg = load_error(p);
    EXPECT_NE(msg.find("material_ids"), std::string::npos) << msg;
    EXPECT_NE(msg.find("shape"), std::string::npos) << msg;
}

TEST_F(SceneFileTest, IndexOutOfRange) {
    const std::string p = path("room.fenestra.json"), bin = path("room.fenestra.bin");
    const SceneDesc a = make_scene();
    save_scene(a, p);
    const nlohmann::json j = read_json(p);
    const uint32_t bad = static_cast<uint32_t>(a.vertex_count());  // one past the last vertex
    std::fstream f(bin, std::ios::binary | std::ios::in | std::ios::out);
    f.seekp(j["arrays"]["triangles"]["offset"].get<std::streamoff>() + 4);
    f.write(reinterpret_cast<const char*>(&bad), 4);
    f.close();
    const std::string msg = load_error(p);
    EXPECT_NE(msg.find(p), std::string::npos) << msg;
    EXPECT_NE(msg.find("out of range"), std::string::npos) << msg;
}

TEST_F(SceneFileTest, BadValuesGiveTheConstructorsMessages) {
    const std::string p = path("room.fenestra.json");
    save_scene(make_scene(), p);
    nlohmann::json j = read_json(p);
    j["sun"]["elevation_deg"] = -5;
    write_text(p, j.dump());
    std::string msg = load_error(p);
    EXPECT_NE(msg.find(p), std::string::npos) << msg;
    EXPECT_NE(msg.find("sun is below the horizon"), std::string::npos) << msg;

    j = read_json(p);
    j["sun"]["elevation_deg"] = 60;
    j["materials"][1]["ior"] = 0.5;
    write_text(p, j.dump());
    msg = load_error(p);
    EXPECT_NE(msg.find("materials[1]"), std::string::npos) << msg;
    EXPECT_NE(msg.find("glass ior must be at least 1"), std::string::npos) << msg;
}

}  // namespace
}  // namespace fenestra
