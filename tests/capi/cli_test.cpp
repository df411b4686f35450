// The `illum` binary, run as a user would: exit status, the one-line error
// message on stderr, and no output file after any failure.
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "tests/support/skip_or_fail.h"

namespace fs = std::filesystem;

namespace {

struct Outcome {
  int status = -1;
  std::string out, err;
};

std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / ("illum_cli_test_" + std::to_string(::getpid())) / info->name();
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "work");
  }

  // Runs `illum <args>` in the shell with stdin closed; output files go in
  // work/, which the test then inspects.
  Outcome illum(const std::string& args) {
    const fs::path out = dir_ / "stdout.txt", err = dir_ / "stderr.txt";
    const std::string command = "cd '" + work().string() + "' && '" + std::string(ILLUM_CLI) + "' " + args +
                                " >'" + out.string() + "' 2>'" + err.string() + "' </dev/null";
    const int rc = std::system(command.c_str());
    Outcome r;
    r.status = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
    r.out = slurp(out);
    r.err = slurp(err);
    return r;
  }

  fs::path work() const { return dir_ / "work"; }

  fs::path write(const std::string& name, const std::string& text) {
    const fs::path p = work() / name;
    std::ofstream(p) << text;
    return p;
  }

  std::size_t files_in_work() const {
    std::size_t n = 0;
    for (const auto& e : fs::directory_iterator(work())) n += e.is_regular_file() ? 1 : 0;
    return n;
  }

  // The failure shape every bad input must have: the given exit status, one
  // line "illum: error: ..." naming each of `parts`, and no new file.
  void expect_failure(const Outcome& r, int status, std::initializer_list<const char*> parts, std::size_t files_before) {
    EXPECT_EQ(r.status, status) << r.err;
    EXPECT_EQ(r.err.rfind("illum: error: ", 0), 0u) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    for (const char* part : parts) EXPECT_NE(r.err.find(part), std::string::npos) << "\"" << r.err << "\" lacks " << part;
    EXPECT_EQ(files_in_work(), files_before) << "a failed command left a file behind";
  }

  fs::path dir_;
};

// A small valid scene (format version 1): two triangles and a degenerate one.
const char* small_scene = R"({
  "illum": 1,
  "camera": {"position": [0, 0, 3], "look_at": [0, 0, 0], "up": [0, 1, 0], "resolution": [32, 24]},
  "materials": [{"name": "grey", "kd": [0.5, 0.5, 0.5]}],
  "lights": [{"type": "point", "position": [1, 1, 2]}],
  "objects": [{
    "name": "quad", "material": "grey",
    "mesh": {"positions": [-1, -1, 0, 1, -1, 0, 1, 1, 0, -1, 1, 0],
             "triangles": [0, 1, 2, 0, 2, 3, 1, 1, 1]}
  }]
})";

// Exit statuses, as `illum --help` documents them (the C ABI's numbers).
constexpr int invalid_argument = 1, parse_error = 2, io_error = 3, out_of_memory = 4;

}  // namespace

TEST_F(Cli, HelpDocumentsTheSubcommandsAndExitCodes) {
  const Outcome r = illum("--help");
  EXPECT_EQ(r.status, 0);
  EXPECT_NE(r.out.find("render"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("info"), std::string::npos);
  EXPECT_NE(r.out.find("Exit status"), std::string::npos);
  EXPECT_NE(r.out.find("2  parse error"), std::string::npos) << r.out;
  const Outcome render_help = illum("render --help");
  EXPECT_EQ(render_help.status, 0);
  EXPECT_NE(render_help.out.find("--samples"), std::string::npos) << render_help.out;
  EXPECT_NE(render_help.out.find("--png-encoding"), std::string::npos);
}

TEST_F(Cli, NoSubcommandIsAnError) {
  const Outcome r = illum("");
  expect_failure(r, invalid_argument, {}, 0);
}

TEST_F(Cli, RenderWithoutASceneWritesTheDefaultSceneAsPng) {
  const Outcome r = illum("render -o out.png --width 64 --height 48");
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string png = slurp(work() / "out.png");
  ASSERT_GT(png.size(), 24u);
  EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  // IHDR: width and height big-endian at bytes 16 and 20, then 16-bit depth.
  auto be32 = [&](std::size_t at) {
    return (static_cast<unsigned char>(png[at]) << 24) | (static_cast<unsigned char>(png[at + 1]) << 16) |
           (static_cast<unsigned char>(png[at + 2]) << 8) | static_cast<unsigned char>(png[at + 3]);
  };
  EXPECT_EQ(be32(16), 64u);
  EXPECT_EQ(be32(20), 48u);
  EXPECT_EQ(static_cast<int>(png[24]), 16);
  EXPECT_NE(png.find("illum:encoding"), std::string::npos);
  EXPECT_EQ(files_in_work(), 1u);  // no temporary left
  EXPECT_EQ(r.err.find('\r'), std::string::npos) << "progress bar drawn although stderr is not a terminal";
}

TEST_F(Cli, RenderWritesExrAndQuietPrintsNothing) {
  const Outcome r = illum("render -o out.exr --width 16 --height 16 --quiet");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(fs::exists(work() / "out.exr"));
  EXPECT_EQ(r.err, "");
  EXPECT_EQ(r.out, "");
}

TEST_F(Cli, RenderASceneFileWarnsAboutDegenerateTriangles) {
  write("scene.json", small_scene);
  const Outcome r = illum("render scene.json -o out.png --shading phong --samples 2 --threads 1");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(fs::exists(work() / "out.png"));
  EXPECT_NE(r.err.find("illum: warning: skipped 1 degenerate"), std::string::npos) << r.err;
  const Outcome quiet = illum("render scene.json -o quiet.png --quiet");
  ASSERT_EQ(quiet.status, 0) << quiet.err;
  EXPECT_EQ(quiet.err, "");
}

TEST_F(Cli, InfoPrintsTheSummary) {
  write("scene.json", small_scene);
  const Outcome r = illum("info scene.json");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("3"), std::string::npos) << r.out;  // triangles
  EXPECT_NE(r.out.find("triangle"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("light"), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("degenerate"), std::string::npos) << r.err;
}

TEST_F(Cli, MalformedJsonIsAParseError) {
  write("bad.json", "{\"illum\": 1, \"camera\": {");
  expect_failure(illum("render bad.json -o out.png"), parse_error, {"bad.json"}, 1);
  expect_failure(illum("info bad.json"), parse_error, {"bad.json"}, 1);
}

TEST_F(Cli, WrongFieldIsAParseErrorNamingItsPath) {
  std::string text = small_scene;
  text.replace(text.find("[0.5, 0.5, 0.5]"), 15, "\"grey\"");
  write("typo.json", text);
  expect_failure(illum("render typo.json -o out.png"), parse_error, {"materials[0].kd"}, 1);
}

TEST_F(Cli, MissingSceneFileIsAnIoError) {
  expect_failure(illum("render nothere.json -o out.png"), io_error, {"nothere.json"}, 0);
  expect_failure(illum("info nothere.json"), io_error, {"nothere.json"}, 0);
}

TEST_F(Cli, BadFlagValuesNameTheFlag) {
  expect_failure(illum("render -o out.png --samples 0"), invalid_argument, {"--samples", "0"}, 0);
  expect_failure(illum("render -o out.png --samples many"), invalid_argument, {"--samples", "many"}, 0);
  expect_failure(illum("render -o out.png --method foo"), invalid_argument,
                 {"--method", "foo", "raster, raytrace, radiosity"}, 0);
  expect_failure(illum("render -o out.png --model blinn"), invalid_argument, {"--model", "blinn"}, 0);
  expect_failure(illum("render -o out.png --shading smooth"), invalid_argument, {"--shading", "smooth"}, 0);
  expect_failure(illum("render -o out.png --png-encoding gamma"), invalid_argument, {"--png-encoding"}, 0);
  expect_failure(illum("render -o out.png --width -5"), invalid_argument, {"--width"}, 0);
  expect_failure(illum("render -o out.png --threads -1"), invalid_argument, {"--threads"}, 0);
  expect_failure(illum("render -o out.png --memory-limit 0"), invalid_argument, {"--memory-limit"}, 0);
  expect_failure(illum("render -o out.png --frobnicate"), invalid_argument, {"frobnicate"}, 0);
  expect_failure(illum("render"), invalid_argument, {"--output"}, 0);
}

TEST_F(Cli, OutputIntoAMissingFolderFailsBeforeRendering) {
  expect_failure(illum("render -o no/such/folder/out.png"), io_error, {"no/such/folder", "does not exist"}, 0);
  EXPECT_FALSE(fs::exists(work() / "no"));
}

TEST_F(Cli, UnknownOutputExtensionIsRejected) {
  expect_failure(illum("render -o out.xyz"), invalid_argument, {"out.xyz", ".xyz"}, 0);
}

TEST_F(Cli, OverTheMemoryLimitIsOutOfMemoryWithNoFile) {
  expect_failure(illum("render -o out.png --width 4000 --height 4000 --memory-limit 1"), out_of_memory,
                 {"memory limit"}, 0);
}

TEST_F(Cli, ProgressBarOnlyOnATerminal) {
  if (std::system("command -v script >/dev/null 2>&1") != 0) ILLUM_SKIP_OR_FAIL() << "no script(1) to fake a terminal";
  // script(1) gives the command a pseudo-terminal for stdout and stderr.
  const std::string inner = "'" + std::string(ILLUM_CLI) + "' render -o tty.png --width 256 --height 256 --samples 4";
  const Outcome r = illum("--version && script -qec \"" + inner + "\" /dev/null");
  EXPECT_EQ(r.status, 0) << r.err;
  // stdout of script carries the terminal's output (stderr included).
  EXPECT_NE(r.out.find("rendering ["), std::string::npos) << r.out;
  const Outcome quiet = illum("--version && script -qec \"" + inner + " --quiet\" /dev/null");
  EXPECT_EQ(quiet.out.find("rendering ["), std::string::npos) << quiet.out;
}

TEST_F(Cli, TerminationSignalCancelsTheRenderAndLeavesNoFile) {
  // SIGTERM (SIGINT is ignored by background jobs of a non-interactive shell)
  // reaches the same handler as Ctrl-C.
  // The render takes many seconds (a ray-traced 4000 x 4000 image at 16
  // samples: the raster one at 2 samples now ends within the 3 s, since
  // start-up and the PNG write became fast); the signal comes once it is
  // under way.
  // (The shell's own redirections apply to `wait`, so the render's stderr
  // goes to a file of its own, outside work/.)
  const Outcome r = illum("render -o big.png --method raytrace --width 4000 --height 4000 --samples 16 --quiet "
                          "2>../render_err.txt & pid=$!; "
                          "sleep 3; kill -TERM $pid; wait $pid");
  const std::string err = slurp(dir_ / "render_err.txt");
  EXPECT_EQ(r.status, 5) << err;
  EXPECT_EQ(err.rfind("illum: error: ", 0), 0u) << err;
  EXPECT_NE(err.find("cancel"), std::string::npos) << err;
  EXPECT_EQ(files_in_work(), 0u);
}
