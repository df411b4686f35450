// Render passes through the C ABI (illum.h "passes") and the CLI's
// multi-layer EXR (issue 15, part 1): the ABI's buffers add up to its image,
// follow its row order, and are refused with messages naming the buffer;
// the CLI writes the same values, bit for bit, as channels "diffuse.R" ...,
// read back here with OpenEXR (not the writer under test: its reader).
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>
#include <gtest/gtest.h>

#include "illum/illum.h"

namespace {

const std::string kScene = std::string(ILLUM_SOURCE_DIR) + "/tests/scenes/raytrace_mirror.json";

struct Scene {
  IllumScene handle = nullptr;
  Scene() { EXPECT_EQ(illum_load_scene(kScene.c_str(), &handle), ILLUM_STATUS_OK) << illum_get_last_error(); }
  ~Scene() { illum_release_scene(handle); }
};

IllumRenderOptions one_sample(int32_t method = ILLUM_METHOD_RAYTRACE) {
  IllumRenderOptions o;
  illum_init_render_options(&o);
  o.method = method;
  o.samples = 1;
  return o;
}

IllumPassInfo pass_info(int32_t pass) {
  IllumPassInfo info{};
  info.struct_size = sizeof info;
  EXPECT_EQ(illum_get_pass_info(pass, &info), ILLUM_STATUS_OK) << illum_get_last_error();
  return info;
}

uint32_t channels(int32_t pass) { return pass_info(pass).channels; }

// Every pass o.method makes of the scene (320 x 240 at its camera).
struct Rendered {
  int width = 0, height = 0;
  std::vector<float> rgba;
  std::map<int32_t, std::vector<float>> passes;
};

Rendered render_all(const IllumRenderOptions& o) {
  Scene scene;
  IllumSceneInfo info;
  illum_init_scene_info(&info);
  IllumCameraDesc camera;
  illum_init_camera_desc(&camera);
  EXPECT_EQ(illum_get_camera(scene.handle, &camera), ILLUM_STATUS_OK);
  Rendered r;
  r.width = static_cast<int>(camera.width);
  r.height = static_cast<int>(camera.height);
  const std::size_t pixels = static_cast<std::size_t>(r.width) * r.height;
  r.rgba.resize(pixels * 4);
  std::vector<IllumPassBuffer> buffers;
  for (int32_t p = 0; p < ILLUM_PASS_COUNT; ++p) {
    if ((pass_info(p).methods & (1u << o.method)) == 0) continue;
    r.passes[p].resize(pixels * channels(p));
  }
  for (auto& [pass, values] : r.passes) {
    IllumPassBuffer b;
    illum_init_pass_buffer(&b);
    b.pass = pass;
    b.values = values.data();
    b.float_count = values.size();
    buffers.push_back(b);
  }
  EXPECT_EQ(illum_render_passes(scene.handle, &o, r.rgba.data(), r.rgba.size(), buffers.data(),
                                static_cast<uint32_t>(buffers.size())),
            ILLUM_STATUS_OK)
      << illum_get_last_error();
  return r;
}

TEST(PassesAbi, PassBuffersAddUpToTheImage) {
  const Rendered r = render_all(one_sample());
  const std::size_t pixels = static_cast<std::size_t>(r.width) * r.height;
  float worst = 0.0f, reflection = 0.0f;
  for (std::size_t i = 0; i < pixels; ++i)
    for (int c = 0; c < 3; ++c) {
      float sum = 0.0f;
      for (int32_t p = ILLUM_PASS_EMISSION; p <= ILLUM_PASS_BACKGROUND; ++p) sum += r.passes.at(p)[i * 3 + c];
      worst = std::max(worst, std::fabs(std::clamp(sum, 0.0f, 1.0f) - r.rgba[i * 4 + c]));
      reflection = std::max(reflection, r.passes.at(ILLUM_PASS_REFLECTION)[i * 3 + c]);
    }
  EXPECT_LE(worst, 1e-6f);
  EXPECT_GT(reflection, 0.05f) << "the mirror shows nothing in the reflection pass";
}

TEST(PassesAbi, RasterPassBuffersAddUpToTheImage) {
  const Rendered r = render_all(one_sample(ILLUM_METHOD_RASTER));
  EXPECT_EQ(r.passes.count(ILLUM_PASS_REFLECTION), 0u);
  ASSERT_EQ(r.passes.size(), 9u);  // emission ambient diffuse specular background + 4 utility passes
  const std::size_t pixels = static_cast<std::size_t>(r.width) * r.height;
  float worst = 0.0f, diffuse = 0.0f;
  for (std::size_t i = 0; i < pixels; ++i)
    for (int c = 0; c < 3; ++c) {
      float sum = 0.0f;
      for (int32_t p : {ILLUM_PASS_EMISSION, ILLUM_PASS_AMBIENT, ILLUM_PASS_DIFFUSE, ILLUM_PASS_SPECULAR,
                        ILLUM_PASS_BACKGROUND})
        sum += r.passes.at(p)[i * 3 + c];
      worst = std::max(worst, std::fabs(std::clamp(sum, 0.0f, 1.0f) - r.rgba[i * 4 + c]));
      diffuse = std::max(diffuse, r.passes.at(ILLUM_PASS_DIFFUSE)[i * 3 + c]);
    }
  EXPECT_LE(worst, 1e-6f);
  EXPECT_GT(diffuse, 0.05f) << "the diffuse pass is empty";
}

TEST(PassesAbi, BuffersFollowTheRowOrder) {
  const Rendered down = render_all(one_sample());
  IllumRenderOptions o = one_sample();
  o.row_order = ILLUM_ROWS_BOTTOM_UP;
  const Rendered up = render_all(o);
  const std::size_t row = static_cast<std::size_t>(down.width);
  for (int32_t pass : {ILLUM_PASS_DIFFUSE, ILLUM_PASS_DEPTH, ILLUM_PASS_NORMAL}) {
    const std::size_t c = channels(pass);
    const std::vector<float>& a = down.passes.at(pass);
    const std::vector<float>& b = up.passes.at(pass);
    for (int y = 0; y < down.height; ++y)
      ASSERT_TRUE(std::equal(a.begin() + static_cast<std::ptrdiff_t>(y * row * c),
                             a.begin() + static_cast<std::ptrdiff_t>((y + 1) * row * c),
                             b.begin() + static_cast<std::ptrdiff_t>((down.height - 1 - y) * row * c)))
          << "pass " << pass << " row " << y;
  }
}

TEST(PassesAbi, PassInfoNamesChannelsAndMethods) {
  IllumPassInfo info{};
  info.struct_size = sizeof info;
  ASSERT_EQ(illum_get_pass_info(ILLUM_PASS_REFLECTION, &info), ILLUM_STATUS_OK);
  EXPECT_STREQ(info.name, "reflection");
  EXPECT_EQ(info.channels, 3u);
  EXPECT_EQ(info.methods, 1u << ILLUM_METHOD_RAYTRACE);
  ASSERT_EQ(illum_get_pass_info(ILLUM_PASS_DEPTH, &info), ILLUM_STATUS_OK);
  EXPECT_STREQ(info.name, "depth");
  EXPECT_EQ(info.channels, 1u);
  EXPECT_EQ(info.methods, (1u << ILLUM_METHOD_RAYTRACE) | (1u << ILLUM_METHOD_RASTER));  // radiosity has none
  EXPECT_EQ(illum_get_pass_info(ILLUM_PASS_COUNT, &info), ILLUM_STATUS_INVALID_ARGUMENT);
  EXPECT_EQ(illum_get_pass_info(ILLUM_PASS_DEPTH, nullptr), ILLUM_STATUS_INVALID_ARGUMENT);
}

// A render with one pass buffer `b`: its status and the last error.
std::pair<IllumStatus, std::string> render_one(IllumPassBuffer b, int32_t method = ILLUM_METHOD_RAYTRACE) {
  Scene scene;
  std::vector<float> rgba(320 * 240 * 4);
  const IllumRenderOptions o = one_sample(method);
  const IllumStatus status = illum_render_passes(scene.handle, &o, rgba.data(), rgba.size(), &b, 1);
  return {status, illum_get_last_error()};
}

TEST(PassesAbi, BadBuffersAreRefusedNamingThem) {
  std::vector<float> values(320 * 240 * 3);
  IllumPassBuffer b;
  illum_init_pass_buffer(&b);
  b.values = values.data();
  b.float_count = values.size();
  b.pass = 42;
  auto [status, message] = render_one(b);
  EXPECT_EQ(status, ILLUM_STATUS_INVALID_ARGUMENT);
  EXPECT_NE(message.find("passes[0].pass"), std::string::npos) << message;
  b.pass = ILLUM_PASS_DIFFUSE;
  b.float_count = values.size() - 1;
  std::tie(status, message) = render_one(b);
  EXPECT_EQ(status, ILLUM_STATUS_INVALID_ARGUMENT);
  EXPECT_NE(message.find("passes[0].float_count"), std::string::npos) << message;
  b.float_count = values.size();
  b.pass = ILLUM_PASS_DIRECT;  // radiosity's
  std::tie(status, message) = render_one(b);
  EXPECT_EQ(status, ILLUM_STATUS_INVALID_ARGUMENT);
  EXPECT_NE(message.find("'direct' is not a pass of the raytrace method"), std::string::npos) << message;
  b.pass = ILLUM_PASS_REFLECTION;  // the z-buffer has no reflection term
  std::tie(status, message) = render_one(b, ILLUM_METHOD_RASTER);
  EXPECT_EQ(status, ILLUM_STATUS_INVALID_ARGUMENT);
  EXPECT_NE(message.find("'reflection' is not a pass of the raster method"), std::string::npos) << message;
  b.pass = ILLUM_PASS_DIFFUSE;
  b.struct_size = 4;
  std::tie(status, message) = render_one(b);
  EXPECT_EQ(status, ILLUM_STATUS_INVALID_ARGUMENT);
  EXPECT_NE(message.find("IllumPassBuffer"), std::string::npos) << message;
}

// The channels of an EXR file, by name, as floats.
std::map<std::string, std::vector<float>> read_exr(const std::string& path, int& width, int& height) {
  Imf::InputFile file(path.c_str());
  const Imath::Box2i dw = file.header().dataWindow();
  width = dw.max.x - dw.min.x + 1;
  height = dw.max.y - dw.min.y + 1;
  std::map<std::string, std::vector<float>> out;
  Imf::FrameBuffer frame;
  for (auto it = file.header().channels().begin(); it != file.header().channels().end(); ++it) {
    std::vector<float>& v = out[it.name()];
    v.resize(static_cast<std::size_t>(width) * height);
    frame.insert(it.name(), Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(v.data()), sizeof(float),
                                       sizeof(float) * static_cast<std::size_t>(width)));
  }
  file.setFrameBuffer(frame);
  file.readPixels(dw.min.y, dw.max.y);
  return out;
}

std::filesystem::path work_dir() {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "illum_passes_test";
  std::filesystem::create_directories(dir);
  return dir;
}

int run_cli(const std::string& args) {
  return std::system(("'" + std::string(ILLUM_CLI) + "' " + args + " 2>'" + (work_dir() / "stderr.txt").string() + "'").c_str());
}

std::string cli_stderr() {
  std::ifstream f(work_dir() / "stderr.txt");
  return std::string(std::istreambuf_iterator<char>(f), {});
}

TEST(PassesCli, MultiLayerExrHoldsTheAbisPassesBitForBit) {
  const std::string out = (work_dir() / "mirror.exr").string();
  ASSERT_EQ(run_cli("render '" + kScene + "' -o '" + out + "' --samples 1 --passes all -q"), 0) << cli_stderr();
  int width = 0, height = 0;
  const auto channels_read = read_exr(out, width, height);
  const Rendered r = render_all(one_sample());
  ASSERT_EQ(width, r.width);
  for (const char* name : {"diffuse.R", "diffuse.G", "specular.B", "reflection.R", "ambient.G", "background.B",
                           "emission.R", "transmission.R", "depth.Z", "normal.X", "normal.Z", "object_index.X",
                           "material_index.X"})
    ASSERT_TRUE(channels_read.count(name)) << name << " missing";
  EXPECT_FALSE(channels_read.count("direct.R")) << "radiosity's pass in a ray-traced file";
  const std::map<std::string, std::pair<int32_t, int>> check{
      {"diffuse.G", {ILLUM_PASS_DIFFUSE, 1}},  {"reflection.R", {ILLUM_PASS_REFLECTION, 0}},
      {"depth.Z", {ILLUM_PASS_DEPTH, 0}},      {"normal.Y", {ILLUM_PASS_NORMAL, 1}},
      {"object_index.X", {ILLUM_PASS_OBJECT_INDEX, 0}}};
  for (const auto& [name, which] : check) {
    const std::vector<float>& file = channels_read.at(name);
    const std::vector<float>& abi = r.passes.at(which.first);
    const std::size_t c = channels(which.first);
    for (std::size_t i = 0; i < file.size(); ++i) ASSERT_EQ(file[i], abi[i * c + which.second]) << name << " " << i;
  }
}

TEST(PassesCli, PassesNeedAnExrAndKnownNames) {
  const std::filesystem::path png = work_dir() / "mirror.png";
  std::filesystem::remove(png);
  EXPECT_NE(run_cli("render '" + kScene + "' -o '" + png.string() + "' --passes diffuse"), 0);
  EXPECT_NE(cli_stderr().find("--passes: passes are written as the layers of a multi-layer .exr file"),
            std::string::npos)
      << cli_stderr();
  EXPECT_FALSE(std::filesystem::exists(png));
  const std::filesystem::path exr = work_dir() / "bad.exr";
  std::filesystem::remove(exr);
  EXPECT_NE(run_cli("render '" + kScene + "' -o '" + exr.string() + "' --passes diffuse,glossy"), 0);
  EXPECT_NE(cli_stderr().find("--passes: 'glossy' is not a pass"), std::string::npos) << cli_stderr();
  EXPECT_NE(run_cli("render '" + kScene + "' -o '" + exr.string() + "' --passes indirect"), 0);
  EXPECT_NE(cli_stderr().find("'indirect' is not a pass of the raytrace method"), std::string::npos) << cli_stderr();
  EXPECT_FALSE(std::filesystem::exists(exr));
}

}  // namespace
