// Hardening of the `illum` binary: flags and files tests/capi/cli_test.cpp
// does not already try. Each must end with its documented exit status, one
// line "illum: error: ..." naming what is wrong, and no file left behind.
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

namespace fs = std::filesystem;

namespace {

struct Outcome {
  int status = -1;
  std::string err;
};

std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

constexpr int invalid_argument = 1, parse_error = 2, io_error = 3, out_of_memory = 4;

class HardeningCli : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / ("illum_hardening_cli_" + std::to_string(::getpid())) / info->name();
    fs::remove_all(dir_);
    fs::create_directories(work());
  }

  fs::path work() const { return dir_ / "work"; }

  Outcome illum(const std::string& args) {
    const fs::path err = dir_ / "stderr.txt";
    const std::string command = "cd '" + work().string() + "' && '" + std::string(ILLUM_CLI) + "' " + args +
                                " >/dev/null 2>'" + err.string() + "' </dev/null";
    const int rc = std::system(command.c_str());
    Outcome r;
    r.status = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
    r.err = slurp(err);
    return r;
  }

  std::size_t entries() const {
    std::size_t n = 0;
    for (const auto& e : fs::recursive_directory_iterator(work())) {
      (void)e;
      ++n;
    }
    return n;
  }

  void expect_failure(const std::string& args, int status, std::initializer_list<const char*> parts) {
    const std::size_t before = entries();
    const Outcome r = illum(args);
    EXPECT_EQ(r.status, status) << args << ": " << r.err;
    EXPECT_EQ(r.err.rfind("illum: error: ", 0), 0u) << args << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << args << ": " << r.err;
    for (const char* part : parts)
      EXPECT_NE(r.err.find(part), std::string::npos) << args << ": \"" << r.err << "\" lacks " << part;
    EXPECT_EQ(entries(), before) << args << ": a failed command left something behind";
  }

  void write(const std::string& name, const std::string& text) { std::ofstream(work() / name, std::ios::binary) << text; }

  fs::path dir_;
};

const char* scene_text = R"({"illum": 1,
  "camera": {"position": [0, 0, 3], "look_at": [0, 0, 0], "up": [0, 1, 0], "resolution": [16, 12]},
  "materials": [{"name": "grey"}],
  "objects": [{"name": "q", "material": "grey",
               "mesh": {"positions": [-1,-1,0, 1,-1,0, 1,1,0], "triangles": [0, 1, 2]}}]})";

}  // namespace

TEST_F(HardeningCli, ASceneThatIsADirectoryIsAnIoError) {
  fs::create_directories(work() / "scene.json");
  expect_failure("render scene.json -o out.png", io_error, {"scene.json"});
}

TEST_F(HardeningCli, AnOutputThatIsADirectoryIsRefused) {
  write("scene.json", scene_text);
  fs::create_directories(work() / "out.png");
  const Outcome r = illum("render scene.json -o out.png");
  EXPECT_NE(r.status, 0);
  EXPECT_EQ(r.err.rfind("illum: error: ", 0), 0u) << r.err;
  EXPECT_NE(r.err.find("out.png"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::is_directory(work() / "out.png"));
}

TEST_F(HardeningCli, BinaryGarbageAsASceneIsAParseError) {
  std::string garbage;
  for (int i = 0; i < 300; ++i) garbage += static_cast<char>((i * 131 + 7) & 0xff);
  write("scene.json", garbage);
  expect_failure("render scene.json -o out.png", parse_error, {"scene.json"});
}

TEST_F(HardeningCli, AWidthBeyondIntIsRefusedNamingTheFlag) {
  expect_failure("render -o out.png --width 99999999999999", invalid_argument, {"--width"});
}

TEST_F(HardeningCli, AZeroHeightIsRefusedNamingTheFlag) {
  expect_failure("render -o out.png --height 0", invalid_argument, {"--height"});
}

TEST_F(HardeningCli, AFractionalSampleCountIsRefusedNamingTheFlag) {
  expect_failure("render -o out.png --samples 2.5", invalid_argument, {"--samples", "2.5"});
}

TEST_F(HardeningCli, AFlagWithoutItsValueIsRefusedNamingTheFlag) {
  expect_failure("render -o out.png --method", invalid_argument, {"--method"});
}

TEST_F(HardeningCli, ANegativeMemoryLimitIsRefusedNamingTheFlag) {
  expect_failure("render -o out.png --memory-limit -5", invalid_argument, {"--memory-limit"});
}

// CLI11 reports a word that is no subcommand as a missing subcommand; the
// message does not repeat the word.
TEST_F(HardeningCli, AnUnknownSubcommandIsRefused) {
  expect_failure("frobnicate", invalid_argument, {"unknown command", "frobnicate", "render"});
}

TEST_F(HardeningCli, InfoWithoutASceneIsRefused) { expect_failure("info", invalid_argument, {"scene"}); }

TEST_F(HardeningCli, InfoOfAMissingFileIsAnIoError) {
  expect_failure("info missing.json", io_error, {"missing.json"});
}

TEST_F(HardeningCli, AnEmptyOutputNameIsRefused) { expect_failure("render -o ''", invalid_argument, {"image path", "is empty"}); }

TEST_F(HardeningCli, SamplesThatMakeTheImageHugeAreOutOfMemory) {
  write("scene.json", scene_text);
  expect_failure("render scene.json -o out.png --width 8000 --height 8000 --samples 64", out_of_memory,
                 {"memory limit"});
}

TEST_F(HardeningCli, ABufferLeavingTheSceneFolderIsRefusedWithItsPath) {
  fs::create_directories(work() / "scenes");
  std::ofstream(work() / "secret.bin", std::ios::binary) << std::string(36, '\0');
  write("scenes/scene.json", R"({"illum": 1,
  "camera": {"position": [0, 0, 3], "look_at": [0, 0, 0], "up": [0, 1, 0], "resolution": [16, 12]},
  "materials": [{"name": "grey"}],
  "objects": [{"name": "q", "material": "grey",
               "mesh": {"positions": {"uri": "../secret.bin", "byte_offset": 0, "count": 9},
                        "triangles": [0, 1, 2]}}]})");
  expect_failure("render scenes/scene.json -o out.png", parse_error, {"objects[0].mesh.positions", "secret.bin"});
}

// `illum info` counts the triangles a render skips without building the
// render's geometry (issue 17): the count must be the render's. Two of the
// four are degenerate: a repeated vertex and three collinear ones.
TEST_F(HardeningCli, InfoCountsTheDegenerateTrianglesTheRenderSkips) {
  write("scene.json", R"({"illum": 1,
    "camera": {"position": [0, 0, 3], "look_at": [0, 0, 0], "up": [0, 1, 0], "resolution": [16, 12]},
    "materials": [{"name": "grey"}],
    "objects": [{"name": "q", "material": "grey", "transform": [[2,0,0,0], [0,3,0,0], [0,0,1,0], [0,0,0,1]],
                 "mesh": {"positions": [-1,-1,0, 1,-1,0, 1,1,0, -1,1,0, 0,0,0, 2,2,0],
                          "triangles": [0,1,2, 0,2,3, 0,0,1, 0,4,5]}}]})");
  const Outcome info = illum("info scene.json");
  EXPECT_EQ(info.status, 0) << info.err;
  EXPECT_NE(info.err.find("illum: warning: 2 degenerate (zero-area) triangles will be skipped when rendering"),
            std::string::npos)
      << info.err;
  const Outcome render = illum("render scene.json -o out.png");
  EXPECT_EQ(render.status, 0) << render.err;
  EXPECT_NE(render.err.find("illum: warning: skipped 2 degenerate (zero-area) triangles"), std::string::npos)
      << render.err;
}

// An area light under the raster methods: a complete image and a note
// (lit from the light's centre), not the exit status of an incomplete
// radiosity solve; ray tracing samples the area and says nothing.
TEST_F(HardeningCli, AnAreaLightUnderTheRasterMethodIsANoteNotAFailure) {
  write("scene.json", R"({"illum": 1,
    "camera": {"position": [0, 0, 3], "look_at": [0, 0, 0], "up": [0, 1, 0], "resolution": [16, 12]},
    "materials": [{"name": "grey"}],
    "lights": [{"type": "point", "position": [0, 0, 2], "area": {"shape": "rectangle", "u": [1, 0, 0], "v": [0, 1, 0]}}],
    "objects": [{"name": "q", "material": "grey",
                 "mesh": {"positions": [-1,-1,0, 1,-1,0, 1,1,0], "triangles": [0, 1, 2]}}]})");
  const Outcome raster = illum("render scene.json -o raster.png --method raster");
  EXPECT_EQ(raster.status, 0) << raster.err;
  EXPECT_NE(raster.err.find("illum: warning: lights[0].area: the raster methods light from the light's centre"),
            std::string::npos)
      << raster.err;
  EXPECT_TRUE(fs::is_regular_file(work() / "raster.png"));
  const Outcome traced = illum("render scene.json -o traced.png --method raytrace");
  EXPECT_EQ(traced.status, 0) << traced.err;
  EXPECT_EQ(traced.err.find("warning"), std::string::npos) << traced.err;
}
