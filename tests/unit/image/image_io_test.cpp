// Image files: round trips, the sRGB curve, metadata, atomic writes.
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <unistd.h>

#include <gtest/gtest.h>

#include <OpenImageIO/imageio.h>

#include "core/image/image.h"
#include "core/util/error.h"

namespace fs = std::filesystem;
using illum::Image;
using illum::ImageWriteOptions;
using illum::PngEncoding;
using illum::Status;

namespace {

// A fresh, empty folder per test.
fs::path scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("illum_image_io_test_" + std::to_string(::getpid())) / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// The sRGB curves written out here from IEC 61966-2-1, independently of the code.
double srgb_encode(double l) { return l <= 0.0031308 ? 12.92 * l : 1.055 * std::pow(l, 1.0 / 2.4) - 0.055; }
double srgb_decode(double e) { return e <= 0.04045 ? e / 12.92 : std::pow((e + 0.055) / 1.055, 2.4); }

// Every value of a 16-bit ramp appears, plus the toe/knee and the ends.
Image ramp_image() {
  Image image(17, 5);
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) {
      const float t = static_cast<float>(x) / (image.width - 1);
      image.at(x, y) = glm::vec4(t, t * t, 1.0f - t, y == 0 ? 0.0f : 0.25f * y);
    }
  image.at(1, 1) = glm::vec4(0.0031308f, 0.002f, 0.5f, 1.0f);
  return image;
}

std::vector<fs::path> files_in(const fs::path& dir) {
  std::vector<fs::path> out;
  for (const auto& e : fs::directory_iterator(dir)) out.push_back(e.path());
  return out;
}

std::string read_metadata(const fs::path& path, const char* name) {
  auto in = OIIO::ImageInput::open(path.string());
  EXPECT_TRUE(in) << OIIO::geterror();
  return in ? std::string(in->spec().get_string_attribute(name)) : std::string();
}

// The raw 16-bit values of a PNG, bypassing read_image's decoding.
std::vector<std::uint16_t> raw_png(const fs::path& path, int& channels) {
  OIIO::ImageSpec config;
  config.attribute("oiio:UnassociatedAlpha", 1);
  auto in = OIIO::ImageInput::open(path.string(), &config);
  EXPECT_TRUE(in);
  channels = in->spec().nchannels;
  std::vector<std::uint16_t> data(static_cast<std::size_t>(in->spec().image_pixels()) * channels);
  EXPECT_TRUE(in->read_image(0, 0, 0, channels, OIIO::TypeDesc::UINT16, data.data()));
  EXPECT_EQ(in->spec().format, OIIO::TypeDesc::UINT16);
  return data;
}

}  // namespace

TEST(Srgb, EncodeMatchesTheIecFormula) {
  for (int i = 0; i <= 1000; ++i) {
    const double l = i / 1000.0;
    EXPECT_NEAR(illum::srgb_from_linear(static_cast<float>(l)), srgb_encode(l), 2e-6) << l;
  }
  // The linear toe and the knee.
  EXPECT_FLOAT_EQ(illum::srgb_from_linear(0.002f), 12.92f * 0.002f);
  EXPECT_NEAR(illum::srgb_from_linear(0.0031308f), 0.04045f, 1e-5);
  EXPECT_FLOAT_EQ(illum::srgb_from_linear(0.0f), 0.0f);
  EXPECT_FLOAT_EQ(illum::srgb_from_linear(1.0f), 1.0f);
  EXPECT_FLOAT_EQ(illum::srgb_from_linear(2.0f), 1.0f);
  EXPECT_FLOAT_EQ(illum::srgb_from_linear(-1.0f), 0.0f);
}

TEST(Srgb, DecodeMatchesTheIecFormulaAndInvertsEncode) {
  for (int i = 0; i <= 1000; ++i) {
    const double e = i / 1000.0;
    EXPECT_NEAR(illum::linear_from_srgb(static_cast<float>(e)), srgb_decode(e), 2e-6) << e;
    EXPECT_NEAR(illum::linear_from_srgb(illum::srgb_from_linear(static_cast<float>(e))), e, 2e-6) << e;
  }
}

TEST(ImageIo, ExrFloatRoundTripIsExact) {
  const fs::path dir = scratch("exr_float");
  Image image = ramp_image();
  image.at(3, 2) = glm::vec4(1e-7f, 0.123456789f, 0.999999f, 0.5f);
  illum::write_image(dir / "a.exr", image);
  const Image back = illum::read_image(dir / "a.exr");
  ASSERT_EQ(back.width, image.width);
  ASSERT_EQ(back.height, image.height);
  for (std::size_t i = 0; i < image.pixels.size(); ++i)
    for (int c = 0; c < 4; ++c) EXPECT_EQ(back.pixels[i][c], image.pixels[i][c]) << i << " " << c;
}

TEST(ImageIo, ExrHalfRoundTripWithinHalfPrecision) {
  const fs::path dir = scratch("exr_half");
  const Image image = ramp_image();
  ImageWriteOptions options;
  options.exr_half = true;
  illum::write_image(dir / "a.exr", image, options);
  auto in = OIIO::ImageInput::open((dir / "a.exr").string());
  ASSERT_TRUE(in);
  EXPECT_EQ(in->spec().format, OIIO::TypeDesc::HALF);
  const Image back = illum::read_image(dir / "a.exr");
  for (std::size_t i = 0; i < image.pixels.size(); ++i)
    for (int c = 0; c < 4; ++c)
      EXPECT_NEAR(back.pixels[i][c], image.pixels[i][c], std::abs(image.pixels[i][c]) / 1024.0 + 1e-7);
}

TEST(ImageIo, PngSrgbStoresTheEncodedValuesIn16Bits) {
  const fs::path dir = scratch("png_srgb");
  const Image image = ramp_image();
  illum::write_image(dir / "a.png", image);
  int channels = 0;
  const std::vector<std::uint16_t> raw = raw_png(dir / "a.png", channels);
  ASSERT_EQ(channels, 4);
  for (std::size_t i = 0; i < image.pixels.size(); ++i) {
    for (int c = 0; c < 3; ++c)
      EXPECT_EQ(raw[i * 4 + c], std::lround(srgb_encode(image.pixels[i][c]) * 65535.0)) << i << " " << c;
    // Alpha is coverage: stored linearly.
    EXPECT_EQ(raw[i * 4 + 3], std::lround(image.pixels[i].a * 65535.0)) << i;
  }
}

TEST(ImageIo, PngSrgbReadsBackLinear) {
  const fs::path dir = scratch("png_srgb_back");
  const Image image = ramp_image();
  illum::write_image(dir / "a.png", image);
  const Image back = illum::read_image(dir / "a.png");
  ASSERT_EQ(back.width, image.width);
  for (std::size_t i = 0; i < image.pixels.size(); ++i)
    for (int c = 0; c < 4; ++c) {
      // Half a 16-bit step in the encoded domain, through the decode slope.
      const double e = srgb_encode(image.pixels[i][c]);
      const double slope = e <= 0.04045 ? 1.0 / 12.92 : 2.4 / 1.055 * std::pow((e + 0.055) / 1.055, 1.4);
      const double tolerance = c == 3 ? 0.5 / 65535.0 + 1e-7 : slope * 0.5 / 65535.0 + 1e-6;
      EXPECT_NEAR(back.pixels[i][c], image.pixels[i][c], tolerance) << i << " " << c;
    }
}

TEST(ImageIo, PngLinearStoresTheValuesAsTheyAre) {
  const fs::path dir = scratch("png_linear");
  const Image image = ramp_image();
  ImageWriteOptions options;
  options.png_encoding = PngEncoding::linear;
  illum::write_image(dir / "a.png", image, options);
  int channels = 0;
  const std::vector<std::uint16_t> raw = raw_png(dir / "a.png", channels);
  for (std::size_t i = 0; i < image.pixels.size(); ++i)
    for (int c = 0; c < 4; ++c) EXPECT_EQ(raw[i * 4 + c], std::lround(image.pixels[i][c] * 65535.0));
  const Image back = illum::read_image(dir / "a.png");
  for (std::size_t i = 0; i < image.pixels.size(); ++i)
    for (int c = 0; c < 4; ++c) EXPECT_NEAR(back.pixels[i][c], image.pixels[i][c], 0.5 / 65535.0 + 1e-7);
}

TEST(ImageIo, PngRecordsItsEncodingInMetadata) {
  const fs::path dir = scratch("png_meta");
  const Image image = ramp_image();
  illum::write_image(dir / "s.png", image);
  ImageWriteOptions options;
  options.png_encoding = PngEncoding::linear;
  illum::write_image(dir / "l.png", image, options);

  EXPECT_EQ(read_metadata(dir / "s.png", "illum:encoding"), "sRGB");
  EXPECT_EQ(read_metadata(dir / "l.png", "illum:encoding"), "linear");
  EXPECT_EQ(read_metadata(dir / "s.png", "oiio:ColorSpace"), "sRGB");
  const std::string linear_space = read_metadata(dir / "l.png", "oiio:ColorSpace");
  EXPECT_TRUE(linear_space == "linear" || linear_space == "Linear") << linear_space;

  // The text chunk is in the file itself, readable by any PNG tool.
  std::ifstream file(dir / "l.png", std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  EXPECT_NE(bytes.find("tEXtillum:encoding"), std::string::npos);
}

TEST(ImageIo, ClampsOutOfRangeAndNanWhenQuantizing) {
  const fs::path dir = scratch("png_clamp");
  Image image(2, 1);
  image.at(0, 0) = glm::vec4(-1.0f, 2.0f, std::nanf(""), 1.0f);
  image.at(1, 0) = glm::vec4(INFINITY, 0.0f, 1.0f, 1.0f);
  illum::write_image(dir / "a.png", image);
  int channels = 0;
  const auto raw = raw_png(dir / "a.png", channels);
  EXPECT_EQ(raw[0], 0);
  EXPECT_EQ(raw[1], 65535);
  EXPECT_EQ(raw[2], 0);
  EXPECT_EQ(raw[4], 65535);
}

TEST(ImageIo, OverwritesAtomicallyAndLeavesNoTemporaryFile) {
  const fs::path dir = scratch("overwrite");
  illum::write_image(dir / "a.png", Image(4, 4, glm::vec4(1.0f)));
  illum::write_image(dir / "a.png", Image(3, 2, glm::vec4(0.0f, 0.0f, 0.0f, 1.0f)));
  const Image back = illum::read_image(dir / "a.png");
  EXPECT_EQ(back.width, 3);
  EXPECT_EQ(back.height, 2);
  EXPECT_EQ(back.at(2, 1).r, 0.0f);
  EXPECT_EQ(files_in(dir).size(), 1u);
}

TEST(ImageIo, MissingFolderIsAnIoErrorNamingThePathAndLeavesNothing) {
  const fs::path dir = scratch("missing_folder");
  const fs::path target = dir / "no" / "such" / "folder" / "a.png";
  try {
    illum::write_image(target, Image(2, 2));
    FAIL() << "no error";
  } catch (const illum::Error& e) {
    EXPECT_EQ(e.status(), Status::io_error);
    EXPECT_NE(std::string(e.what()).find(target.string()), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("does not exist"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(target));
  EXPECT_TRUE(files_in(dir).empty());
}

TEST(ImageIo, UnwritableFolderIsAnIoErrorNamingThePathAndLeavesNothing) {
  const fs::path dir = scratch("unwritable");
  const fs::path locked = dir / "locked";
  fs::create_directories(locked);
  fs::permissions(locked, fs::perms::owner_read | fs::perms::owner_exec);
  const fs::path target = locked / "a.exr";
  // root ignores permission bits: make the path unwritable another way too.
  std::ofstream probe(locked / "probe");
  const bool root = probe.good();
  probe.close();
  fs::remove(locked / "probe");
  const fs::path really_unwritable = root ? fs::path("/proc/illum_image_io_test.exr") : target;
  try {
    illum::write_image(really_unwritable, Image(2, 2));
    FAIL() << "no error";
  } catch (const illum::Error& e) {
    EXPECT_EQ(e.status(), Status::io_error);
    EXPECT_NE(std::string(e.what()).find(really_unwritable.string()), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(really_unwritable));
  fs::permissions(locked, fs::perms::owner_all);
  EXPECT_TRUE(files_in(locked).empty());
}

TEST(ImageIo, ATargetThatIsAFolderIsAnIoError) {
  const fs::path dir = scratch("is_folder");
  fs::create_directories(dir / "x.png");
  try {
    illum::write_image(dir / "x.png", Image(2, 2));
    FAIL() << "no error";
  } catch (const illum::Error& e) {
    EXPECT_EQ(e.status(), Status::io_error);
  }
  EXPECT_EQ(files_in(dir).size(), 1u);
}

TEST(ImageIo, UnknownExtensionIsRejectedAndLeavesNothing) {
  const fs::path dir = scratch("bad_ext");
  try {
    illum::write_image(dir / "a.notanimage", Image(2, 2));
    FAIL() << "no error";
  } catch (const illum::Error& e) {
    EXPECT_EQ(e.status(), Status::invalid_argument);
    EXPECT_NE(std::string(e.what()).find(".notanimage"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(files_in(dir).empty());
}

TEST(ImageIo, EmptyImageIsRejected) {
  const fs::path dir = scratch("empty");
  EXPECT_THROW(illum::write_image(dir / "a.png", Image()), illum::Error);
  EXPECT_TRUE(files_in(dir).empty());
}

TEST(ImageIo, ReadingAMissingOrCorruptFileIsAnIoError) {
  const fs::path dir = scratch("read_errors");
  try {
    illum::read_image(dir / "none.png");
    FAIL() << "no error";
  } catch (const illum::Error& e) {
    EXPECT_EQ(e.status(), Status::io_error);
    EXPECT_NE(std::string(e.what()).find("none.png"), std::string::npos);
  }
  std::ofstream(dir / "junk.png") << "this is not a png";
  try {
    illum::read_image(dir / "junk.png");
    FAIL() << "no error";
  } catch (const illum::Error& e) {
    EXPECT_EQ(e.status(), Status::io_error);
    EXPECT_NE(std::string(e.what()).find("junk.png"), std::string::npos);
  }
}

TEST(ImageIo, ImageConstructorChecksTheMemoryCap) {
  try {
    Image huge(1 << 20, 1 << 20);
    FAIL() << "no error";
  } catch (const illum::Error& e) {
    EXPECT_EQ(e.status(), Status::out_of_memory);
  }
}
