// Textures in the scene format (extension, issue 14): per-corner UVs inline
// and in buffers, texture references in materials, their round trip through
// the writer (uris relative to the written file's folder), their (u, v)
// transforms, and the errors a bad one gets.
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <string>

#include <gtest/gtest.h>

#include "core/scene/scene_io.h"
#include "tests/unit/scene/scene_test_util.h"

namespace illum {
namespace {

using scene_test::expect_error;
using scene_test::json;
using scene_test::minimal_scene;
using scene_test::TempDir;
using scene_test::text_of;

// The minimal scene with a kd texture "checker.png" (an empty file: the
// reader checks that it exists; decoding it is the renderer's business).
json textured_scene(const TempDir& dir) {
  scene_test::write_text(dir / "checker.png", "");
  json j = minimal_scene();
  j["materials"][0]["kd_texture"] = {{"uri", "checker.png"}, {"color_space", "srgb"}, {"wrap", "clamp"}};
  j["objects"][0]["mesh"]["uvs"] = {0, 0, 1, 0, 0, 1};
  return j;
}

Scene parse_in(const TempDir& dir, const json& j) { return parse_scene(text_of(j), dir.path(), "scene.json"); }

TEST(SceneTextures, ReaderResolvesTheUriAgainstTheSceneFolder) {
  TempDir dir;
  const Scene s = parse_in(dir, textured_scene(dir));
  ASSERT_TRUE(s.materials[0].kd_texture.has_value());
  const TextureRef& t = *s.materials[0].kd_texture;
  EXPECT_EQ(std::filesystem::path(t.file), (std::filesystem::absolute(dir.path()) / "checker.png").lexically_normal());
  EXPECT_EQ(t.color_space, TextureRef::ColorSpace::srgb);
  EXPECT_EQ(t.wrap, TextureRef::Wrap::clamp);
  EXPECT_FALSE(s.materials[0].ks_texture.has_value());
  ASSERT_EQ(s.objects[0].mesh.uvs.size(), 3u);
  EXPECT_EQ(s.objects[0].mesh.uvs[1], glm::vec2(1.0f, 0.0f));
}

TEST(SceneTextures, DefaultsAreSrgbAndRepeat) {
  TempDir dir;
  json j = textured_scene(dir);
  j["materials"][0]["kd_texture"] = {{"uri", "checker.png"}};
  const TextureRef t = *parse_in(dir, j).materials[0].kd_texture;
  EXPECT_EQ(t.color_space, TextureRef::ColorSpace::srgb);
  EXPECT_EQ(t.wrap, TextureRef::Wrap::repeat);
}

TEST(SceneTextures, InlineAndBinaryRoundTripsAreExact) {
  TempDir dir;
  json j = textured_scene(dir);
  j["materials"][0]["n_texture"] = {{"uri", "checker.png"}, {"color_space", "raw"}, {"wrap", "mirror"}};
  j["objects"][0]["mesh"]["uvs"] = {0.1, 1.0 / 3.0, -2.5, 0, 7, 1e-3};
  const Scene original = parse_in(dir, j);
  write_scene_file(original, dir / "inline.json");
  scene_test::expect_same_scene(original, read_scene_file(dir / "inline.json"));
  write_scene_file(original, dir / "buffers.json", {.binary_buffers = true});
  // positions 9 + triangles 3 + uvs 6 values, 4 bytes each
  EXPECT_EQ(std::filesystem::file_size(dir / "buffers.bin"), 18u * 4u);
  scene_test::expect_same_scene(original, read_scene_file(dir / "buffers.json"));
}

TEST(SceneTextures, WriterWritesTheUriRelativeToTheWrittenFile) {
  TempDir dir;
  const Scene original = parse_in(dir, textured_scene(dir));
  std::filesystem::create_directories(dir / "export");
  write_scene_file(original, dir / "export" / "s.json");
  const std::string text = scene_test::read_text(dir / "export" / "s.json");
  EXPECT_NE(text.find("\"kd_texture\": {\"uri\": \"../checker.png\", \"color_space\": \"srgb\", \"wrap\": \"clamp\"}"),
            std::string::npos)
      << text;
  // "../" is allowed for textures (a project's shared texture folder).
  EXPECT_EQ(read_scene_file(dir / "export" / "s.json").scene().materials[0].kd_texture, original.materials[0].kd_texture);
}

TEST(SceneTextures, MissingImageIsAnIoErrorNamingTheMaterialAndFile) {
  TempDir dir;
  json j = textured_scene(dir);
  j["materials"][0]["kd_texture"]["uri"] = "wood.jpg";
  const Error e = expect_error([&] { parse_in(dir, j); });
  EXPECT_EQ(e.status(), Status::io_error);
  EXPECT_EQ(std::string(e.what()).rfind("materials[0].kd_texture.uri: \"wood.jpg\" does not exist (looked for ", 0), 0u)
      << e.what();
}

TEST(SceneTextures, AbsoluteUriIsAnError) {
  TempDir dir;
  json j = textured_scene(dir);
  j["materials"][0]["kd_texture"]["uri"] = (dir / "checker.png").string();
  const Error e = expect_error([&] { parse_in(dir, j); });
  EXPECT_EQ(e.status(), Status::parse_error);
  EXPECT_NE(std::string(e.what()).find("materials[0].kd_texture.uri: "), std::string::npos);
  EXPECT_NE(std::string(e.what()).find("is an absolute path"), std::string::npos);
}

TEST(SceneTextures, UnknownColorSpaceAndWrapAreNamed) {
  TempDir dir;
  json j = textured_scene(dir);
  j["materials"][0]["kd_texture"]["color_space"] = "linear";
  EXPECT_STREQ(expect_error([&] { parse_in(dir, j); }).what(),
               "materials[0].kd_texture.color_space: \"linear\" is not one of \"srgb\", \"raw\"");
  j = textured_scene(dir);
  j["materials"][0]["ks_texture"] = {{"uri", "checker.png"}, {"wrap", "tile"}};
  EXPECT_STREQ(expect_error([&] { parse_in(dir, j); }).what(),
               "materials[0].ks_texture.wrap: \"tile\" is not one of \"repeat\", \"clamp\", \"mirror\"");
  j = textured_scene(dir);
  j["materials"][0]["kd_texture"]["scale"] = 2;
  EXPECT_NE(std::string(expect_error([&] { parse_in(dir, j); }).what()).find("materials[0].kd_texture.scale: unknown key"),
            std::string::npos);
}

TEST(SceneTextures, WrongUvCountNamesTheArray) {
  TempDir dir;
  json j = textured_scene(dir);
  j["objects"][0]["mesh"]["uvs"] = {0, 0, 1, 0};  // two corners of three
  EXPECT_STREQ(expect_error([&] { parse_in(dir, j); }).what(),
               "objects[0].mesh.uvs: 4 values for 1 triangles (give u, v for each of a triangle's three corners: 6 "
               "values, or none)");
  j["objects"][0]["mesh"]["uvs"] = {0, 0, 1, 0, 0};
  EXPECT_STREQ(expect_error([&] { parse_in(dir, j); }).what(),
               "objects[0].mesh.uvs: 5 values is not a multiple of 2 (each corner has u, v)");
}

TEST(SceneTextures, TexturedMaterialWithoutUvsIsAnError) {
  TempDir dir;
  json j = textured_scene(dir);
  j["objects"][0]["mesh"].erase("uvs");
  EXPECT_STREQ(expect_error([&] { parse_in(dir, j); }).what(),
               "objects[0].mesh.uvs: required but missing: material \"red\" has a texture, which needs per-corner UV "
               "coordinates");
}

TEST(SceneTextures, InfiniteUvIsAnError) {
  TempDir dir;
  json j = textured_scene(dir);
  j["objects"][0]["mesh"]["uvs"][3] = "@INF@";
  const Error e = expect_error([&] { parse_in(dir, j); });
  EXPECT_NE(std::string(e.what()).find("objects[0].mesh.uvs"), std::string::npos) << e.what();
}

TEST(SceneTextures, ValidateSceneChecksTexturesBuiltInCode) {
  TempDir dir;
  Scene s = parse_in(dir, textured_scene(dir));
  s.materials[0].emission_texture = TextureRef{};
  const Error e = expect_error([&] { validate_scene(s); });
  EXPECT_EQ(e.status(), Status::invalid_argument);
  EXPECT_STREQ(e.what(), "materials[0].emission_texture.uri: is empty (a texture needs an image file)");
}

TEST(SceneTextures, UvTransformIsReadWrittenAndDefaultsToTheIdentity) {
  TempDir dir;
  json j = textured_scene(dir);
  EXPECT_FALSE(parse_in(dir, j).materials[0].kd_texture->has_uv_transform());
  j["materials"][0]["kd_texture"]["uv_transform"] = {{0.0, -3.0, 0.5}, {2.0, 0.0, 0.25}};
  const Scene original = parse_in(dir, j);
  const TextureRef& t = *original.materials[0].kd_texture;
  EXPECT_EQ(t.uv_rows[0], glm::vec3(0.0f, -3.0f, 0.5f));
  EXPECT_EQ(t.uv_rows[1], glm::vec3(2.0f, 0.0f, 0.25f));
  write_scene_file(original, dir / "written.json");
  scene_test::expect_same_scene(original, read_scene_file(dir / "written.json"));
  // The identity is not written (scenes without transforms stay as they were).
  write_scene_file(parse_in(dir, textured_scene(dir)), dir / "plain.json");
  std::ifstream in(dir / "plain.json");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(text.find("uv_transform"), std::string::npos);
}

TEST(SceneTextures, BadUvTransformIsNamed) {
  TempDir dir;
  json j = textured_scene(dir);
  j["materials"][0]["kd_texture"]["uv_transform"] = {{1.0, 0.0, 0.0}};
  EXPECT_NE(std::string(expect_error([&] { parse_in(dir, j); }).what())
                .find("materials[0].kd_texture.uv_transform: expected a 2x3 matrix"),
            std::string::npos);
  j["materials"][0]["kd_texture"]["uv_transform"] = {{1.0, 0.0, 0.0}, {0.0, 1.0}};
  EXPECT_NE(std::string(expect_error([&] { parse_in(dir, j); }).what())
                .find("materials[0].kd_texture.uv_transform[1]: expected a row of three numbers"),
            std::string::npos);
  // Scale 0 along v (Blender's Mapping node can make it): the image would
  // collapse onto a line, with no footprint to filter over.
  j["materials"][0]["kd_texture"]["uv_transform"] = {{2.0, 1.0, 0.0}, {4.0, 2.0, 1.0}};
  EXPECT_STREQ(expect_error([&] { parse_in(dir, j); }).what(),
               "materials[0].kd_texture.uv_transform: is singular (a e - b d = 0): it maps the whole surface onto a "
               "line or a point of the image");
  Scene s = parse_in(dir, textured_scene(dir));
  s.materials[0].kd_texture->uv_rows[1].z = std::numeric_limits<float>::quiet_NaN();
  EXPECT_NE(std::string(expect_error([&] { validate_scene(s); }).what())
                .find("materials[0].kd_texture.uv_transform[1][2]"),
            std::string::npos);
}

}  // namespace
}  // namespace illum
