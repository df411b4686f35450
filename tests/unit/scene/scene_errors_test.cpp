// Bad scene files: each gets one Error whose message starts with the JSON
// path of the offending value and says what is wrong.
#include <functional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/scene/scene_io.h"
#include "core/util/memory_limit.h"
#include "tests/unit/scene/scene_test_util.h"

namespace illum {
namespace {

using scene_test::expect_error;
using scene_test::json;
using scene_test::minimal_scene;
using scene_test::TempDir;
using scene_test::text_of;

struct BadInput {
  const char* name;
  std::function<void(json&)> mutate;
  Status status;
  std::string path;     // the message starts with "<path>: "
  std::string problem;  // and contains this
};

void PrintTo(const BadInput& c, std::ostream* os) { *os << c.name; }

json& mesh(json& j) { return j["objects"][0]["mesh"]; }
json& light(json& j, const char* kind) {
  j["lights"] = json::array({{{"type", kind}}});
  if (std::string(kind) != "directional") j["lights"][0]["position"] = {0, 0, 4};
  if (std::string(kind) != "point") j["lights"][0]["direction"] = {0, 0, -1};
  if (std::string(kind) == "spot") j["lights"][0]["cutoff"] = 30;
  return j["lights"][0];
}

constexpr Status parse = Status::parse_error;

const std::vector<BadInput> bad_inputs = {
    // ---- top level and version
    {"TopLevelArray", [](json& j) { j = json::array({1}); }, parse, "scene", "expected a JSON object at the top level"},
    {"VersionMissing", [](json& j) { j.erase("illum"); }, parse, "illum", "required but missing"},
    {"VersionNewer", [](json& j) { j["illum"] = 2; }, Status::unsupported, "illum",
     "format version 2 is newer than this build supports (1)"},
    {"VersionZero", [](json& j) { j["illum"] = 0; }, parse, "illum", "0 is not a format version"},
    {"VersionString", [](json& j) { j["illum"] = "1"; }, parse, "illum", "expected an integer, got a string"},
    {"VersionFraction", [](json& j) { j["illum"] = 1.5; }, parse, "illum", "expected an integer, got 1.5"},
    {"UnknownTopLevelKey", [](json& j) { j["colour"] = 1; }, parse, "colour", "unknown key"},
    {"UnknownKeyWithSpace", [](json& j) { j["materials"][0]["k d"] = 1; }, parse, "materials[0][\"k d\"]",
     "unknown key"},
    {"AmbientOutOfRange", [](json& j) { j["ambient"] = {0, 2, 0}; }, parse, "ambient[1]", "2 is outside [0, 1]"},
    {"BackgroundWrongType", [](json& j) { j["background"] = "black"; }, parse, "background",
     "expected an RGB triple [r, g, b], got a string"},
    // ---- camera
    {"CameraMissing", [](json& j) { j.erase("camera"); }, parse, "camera", "required but missing"},
    {"CameraNotObject", [](json& j) { j["camera"] = json::array(); }, parse, "camera", "expected an object"},
    {"CameraBothForms",
     [](json& j) { j["camera"]["matrix"] = json::parse("[[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]"); }, parse, "camera",
     "give position, look_at and up, or matrix, not both"},
    {"CameraUpMissing", [](json& j) { j["camera"].erase("up"); }, parse, "camera",
     "give position, look_at and up, or matrix (up missing)"},
    {"CameraNothing", [](json& j) { j["camera"] = json::object(); }, parse, "camera",
     "give position, look_at and up, or matrix"},
    {"CameraUpParallel", [](json& j) { j["camera"]["up"] = {0, 0, 2}; }, parse, "camera.up",
     "parallel to the viewing direction"},
    {"CameraLookAtIsPosition", [](json& j) { j["camera"]["look_at"] = {0, 0, 5}; }, parse, "camera.look_at",
     "equals camera.position"},
    {"CameraPositionInf", [](json& j) { j["camera"]["position"][2] = "@INF@"; }, parse, "camera.position[2]",
     "not a finite number (1e999 is too large for a float)"},
    {"CameraMatrixSingular",
     [](json& j) { j["camera"] = {{"matrix", json::parse("[[1,0,0,0],[0,1,0,0],[0,0,0,0],[0,0,0,1]]")}}; }, parse,
     "camera.matrix", "is singular"},
    {"CameraMatrixProjective",
     [](json& j) { j["camera"] = {{"matrix", json::parse("[[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,1,0]]")}}; }, parse,
     "camera.matrix[3]", "the last row must be [0, 0, 0, 1]"},
    {"CameraMatrixShortRow",
     [](json& j) { j["camera"] = {{"matrix", json::parse("[[1,0,0,0],[0,1,0],[0,0,1,0],[0,0,0,1]]")}}; }, parse,
     "camera.matrix[1]", "expected a row of four numbers, got an array of 3 values"},
    {"CameraMatrixElementString",
     [](json& j) { j["camera"] = {{"matrix", json::parse(R"([[1,0,0,0],[0,1,0,0],[0,0,1,"z"],[0,0,0,1]])")}}; },
     parse, "camera.matrix[2][3]", "expected a number, got a string"},
    {"CameraType", [](json& j) { j["camera"]["type"] = "fisheye"; }, parse, "camera.type",
     "\"fisheye\" is not one of \"perspective\", \"orthographic\""},
    {"CameraFov180", [](json& j) { j["camera"]["fov_y"] = 180; }, parse, "camera.fov_y", "180 is outside (0, 180)"},
    {"CameraOrthoHeightZero", [](json& j) { j["camera"]["ortho_height"] = 0; }, parse, "camera.ortho_height",
     "0 is outside (0, inf)"},
    {"CameraResolutionZero", [](json& j) { j["camera"]["resolution"] = {0, 480}; }, parse, "camera.resolution[0]",
     "0 is below the minimum 1"},
    {"CameraResolutionOneNumber", [](json& j) { j["camera"]["resolution"] = 640; }, parse, "camera.resolution",
     "expected [width, height]"},
    {"CameraResolutionHuge", [](json& j) { j["camera"]["resolution"] = {100000, 100000}; }, Status::out_of_memory,
     "camera.resolution", "over the memory limit"},
    {"SamplesMakeImageHuge", [](json& j) { j["render"]["samples"] = 100000; }, Status::out_of_memory,
     "camera.resolution", "100000 samples per pixel"},
    {"CameraFarBeforeNear", [](json& j) { j["camera"]["far"] = 0.001; }, parse, "camera.far",
     "0.001 is not greater than camera.near (0.01)"},
    {"CameraNearNegative", [](json& j) { j["camera"]["near"] = -1; }, parse, "camera.near", "-1 is outside (0, inf)"},
    // ---- materials
    {"MaterialsMissing", [](json& j) { j.erase("materials"); }, parse, "materials", "required but missing"},
    {"MaterialsNotArray", [](json& j) { j["materials"] = json::object(); }, parse, "materials",
     "expected an array of materials"},
    {"MaterialNameMissing", [](json& j) { j["materials"][0].erase("name"); }, parse, "materials[0].name",
     "required but missing"},
    {"MaterialNameEmpty",
     [](json& j) {
       j["materials"][0]["name"] = "";
       j["objects"][0]["material"] = "";
     },
     parse, "materials[0].name", "is empty"},
    {"MaterialNameDuplicate", [](json& j) { j["materials"].push_back({{"name", "red"}}); }, parse, "materials[1].name",
     "\"red\" is also the name of materials[0]"},
    {"KdAboveOne", [](json& j) { j["materials"][0]["kd"] = {1, 0, 1.5}; }, parse, "materials[0].kd[2]",
     "1.5 is outside [0, 1]"},
    {"KdTwoComponents", [](json& j) { j["materials"][0]["kd"] = {1, 0}; }, parse, "materials[0].kd",
     "expected an RGB triple [r, g, b], got an array of 2 values"},
    {"KdInf", [](json& j) { j["materials"][0]["kd"][0] = "@INF@"; }, parse, "materials[0].kd[0]",
     "not a finite number (1e999 is too large for a float)"},
    {"KsNegative", [](json& j) { j["materials"][0]["ks"] = {-0.5, 0, 0}; }, parse, "materials[0].ks[0]",
     "-0.5 is outside [0, 1]"},
    {"KaAboveOne", [](json& j) { j["materials"][0]["ka"] = {0, 0, 3}; }, parse, "materials[0].ka[2]",
     "3 is outside [0, 1]"},
    {"TintAboveOne", [](json& j) { j["materials"][0]["tint"] = {0, 1.25, 0}; }, parse, "materials[0].tint[1]",
     "1.25 is outside [0, 1]"},
    {"EmissionNegative", [](json& j) { j["materials"][0]["emission"] = {-1, 0, 0}; }, parse,
     "materials[0].emission[0]", "-1 is outside [0, inf)"},
    {"ShininessNegative", [](json& j) { j["materials"][0]["n"] = -2; }, parse, "materials[0].n",
     "-2 is outside [0, inf)"},
    {"ReflectAboveOne", [](json& j) { j["materials"][0]["reflect"] = 1.25; }, parse, "materials[0].reflect",
     "1.25 is outside [0, 1]"},
    {"TransmitNegative", [](json& j) { j["materials"][0]["transmit"] = -0.25; }, parse, "materials[0].transmit",
     "-0.25 is outside [0, 1]"},
    {"IorBelowOne", [](json& j) { j["materials"][0]["ior"] = 0.5; }, parse, "materials[0].ior",
     "0.5 is outside [1, inf)"},
    {"FresnelNotBool", [](json& j) { j["materials"][0]["fresnel"] = 1; }, parse, "materials[0].fresnel",
     "expected true or false, got the number 1"},
    {"MaterialUnknownKey", [](json& j) { j["materials"][0]["roughness"] = 0.5; }, parse, "materials[0].roughness",
     "unknown key"},
    // ---- lights
    {"LightTypeMissing", [](json& j) { j["lights"] = json::array({{{"position", {0, 0, 1}}}}); }, parse,
     "lights[0].type", "required but missing"},
    {"LightTypeUnknown", [](json& j) { light(j, "point")["type"] = "area"; }, parse, "lights[0].type",
     "\"area\" is not one of \"point\", \"directional\", \"spot\""},
    {"PointLightWithoutPosition", [](json& j) { light(j, "point").erase("position"); }, parse, "lights[0].position",
     "required but missing"},
    {"DirectionalWithoutDirection", [](json& j) { light(j, "directional").erase("direction"); }, parse,
     "lights[0].direction", "required but missing"},
    {"SpotWithoutCutoff", [](json& j) { light(j, "spot").erase("cutoff"); }, parse, "lights[0].cutoff",
     "required but missing"},
    {"SpotCutoff95", [](json& j) { light(j, "spot")["cutoff"] = 95; }, parse, "lights[0].cutoff",
     "95 is outside [0, 90]"},
    {"SpotExponentNegative", [](json& j) { light(j, "spot")["exponent"] = -1; }, parse, "lights[0].exponent",
     "-1 is outside [0, inf)"},
    {"DirectionZero", [](json& j) { light(j, "directional")["direction"] = {0, 0, 0}; }, parse,
     "lights[0].direction", "is the zero vector"},
    {"PointLightWithCutoff", [](json& j) { light(j, "point")["cutoff"] = 20; }, parse, "lights[0].cutoff",
     "a point light has no cutoff"},
    {"DirectionalWithPosition", [](json& j) { light(j, "directional")["position"] = {1, 1, 1}; }, parse,
     "lights[0].position", "a directional light has no position"},
    {"AttenuationAllZero", [](json& j) { light(j, "point")["attenuation"] = {0, 0, 0}; }, parse,
     "lights[0].attenuation", "[0, 0, 0] would divide by zero"},
    {"AttenuationNegative", [](json& j) { light(j, "point")["attenuation"] = {1, -1, 0}; }, parse,
     "lights[0].attenuation[1]", "-1 is outside [0, inf)"},
    {"FalloffUnknown", [](json& j) { light(j, "point")["falloff"] = "quadratic"; }, parse, "lights[0].falloff",
     "\"quadratic\" is not one of \"none\", \"linear\""},
    {"LightColorAboveOne", [](json& j) { light(j, "point")["color"] = {2, 0, 0}; }, parse, "lights[0].color[0]",
     "2 is outside [0, 1]"},
    {"LightSpecularAboveOne", [](json& j) { light(j, "point")["specular"] = {0, 0, 1.5}; }, parse,
     "lights[0].specular[2]", "1.5 is outside [0, 1]"},
    {"EyeSpaceNotBool", [](json& j) { light(j, "point")["eye_space"] = "yes"; }, parse, "lights[0].eye_space",
     "expected true or false, got a string"},
    {"LightsNotArray", [](json& j) { j["lights"] = 3; }, parse, "lights", "expected an array of lights"},
    // ---- objects and meshes
    {"ObjectsMissing", [](json& j) { j.erase("objects"); }, parse, "objects", "required but missing"},
    {"ObjectNameMissing", [](json& j) { j["objects"][0].erase("name"); }, parse, "objects[0].name",
     "required but missing"},
    {"ObjectNameNumber", [](json& j) { j["objects"][0]["name"] = 5; }, parse, "objects[0].name",
     "expected a string, got the number 5"},
    {"ObjectMaterialMissing", [](json& j) { j["objects"][0].erase("material"); }, parse, "objects[0].material",
     "required but missing"},
    {"ObjectMaterialUnknown", [](json& j) { j["objects"][0]["material"] = "blue"; }, parse, "objects[0].material",
     "no material is named \"blue\""},
    {"ObjectMaterialAndMaterials", [](json& j) { j["objects"][0]["materials"] = {"red"}; }, parse, "objects[0]",
     "give material or materials, not both"},
    {"ObjectMaterialsUnknown",
     [](json& j) {
       j["objects"][0].erase("material");
       j["objects"][0]["materials"] = {"red", "green"};
     },
     parse, "objects[0].materials[1]", "no material is named \"green\""},
    {"ObjectMaterialsEmpty",
     [](json& j) {
       j["objects"][0].erase("material");
       j["objects"][0]["materials"] = json::array();
     },
     parse, "objects[0].materials", "is empty"},
    {"MaterialIndicesWithoutMaterials", [](json& j) { mesh(j)["material_indices"] = {0}; }, parse,
     "objects[0].mesh.material_indices", "needs the object's list of materials"},
    {"MaterialSlotOutOfRange",
     [](json& j) {
       j["materials"].push_back({{"name", "b"}});
       j["objects"][0].erase("material");
       j["objects"][0]["materials"] = {"red", "b"};
       mesh(j)["material_indices"] = {2};
     },
     parse, "objects[0].mesh.material_indices[0]", "material slot 2 is out of range (the object lists 2 materials)"},
    {"MaterialIndicesCount",
     [](json& j) {
       j["objects"][0].erase("material");
       j["objects"][0]["materials"] = {"red"};
       mesh(j)["material_indices"] = {0, 0};
     },
     parse, "objects[0].mesh.material_indices", "2 values for 1 triangles"},
    {"TransformSingular",
     [](json& j) { j["objects"][0]["transform"] = json::parse("[[1,0,0,0],[0,0,0,0],[0,0,1,0],[0,0,0,1]]"); }, parse,
     "objects[0].transform", "is singular"},
    {"TransformInf",
     [](json& j) {
       j["objects"][0]["transform"] = json::parse("[[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]");
       j["objects"][0]["transform"][1][3] = "@INF@";
     },
     parse, "objects[0].transform[1][3]", "not a finite number (1e999 is too large for a float)"},
    {"MeshMissing", [](json& j) { j["objects"][0].erase("mesh"); }, parse, "objects[0].mesh", "required but missing"},
    {"PositionsMissing", [](json& j) { mesh(j).erase("positions"); }, parse, "objects[0].mesh.positions",
     "required but missing"},
    {"TrianglesMissing", [](json& j) { mesh(j).erase("triangles"); }, parse, "objects[0].mesh.triangles",
     "required but missing"},
    {"MeshUnknownKey", [](json& j) { mesh(j)["uv"] = {0, 1}; }, parse, "objects[0].mesh.uv", "unknown key"},
    {"PositionsNotMultipleOf3", [](json& j) { mesh(j)["positions"].erase(8); }, parse, "objects[0].mesh.positions",
     "8 values is not a multiple of 3"},
    {"PositionsString", [](json& j) { mesh(j)["positions"][4] = "1"; }, parse, "objects[0].mesh.positions[4]",
     "expected a number, got a string"},
    {"PositionsInf", [](json& j) { mesh(j)["positions"][4] = "@INF@"; }, parse, "objects[0].mesh.positions[4]",
     "not a finite number (1e999 is too large for a float)"},
    {"PositionsNotArray", [](json& j) { mesh(j)["positions"] = "0 0 0"; }, parse, "objects[0].mesh.positions",
     "expected a flat array of numbers or a buffer"},
    {"TriangleIndexOutOfRange", [](json& j) { mesh(j)["triangles"][2] = 3; }, parse, "objects[0].mesh.triangles[2]",
     "vertex index 3 is out of range (the mesh has 3 vertices)"},
    {"TriangleIndexNegative", [](json& j) { mesh(j)["triangles"][1] = -1; }, parse, "objects[0].mesh.triangles[1]",
     "expected an index"},
    {"TriangleIndexFraction", [](json& j) { mesh(j)["triangles"][0] = 0.5; }, parse, "objects[0].mesh.triangles[0]",
     "expected an index"},
    {"TrianglesNotMultipleOf3", [](json& j) { mesh(j)["triangles"] = {0, 1}; }, parse, "objects[0].mesh.triangles",
     "2 values is not a multiple of 3"},
    {"NormalsCount", [](json& j) { mesh(j)["normals"] = {0, 0, 1, 0, 0, 1}; }, parse, "objects[0].mesh.normals",
     "6 values for 9 position values"},
    {"NormalsInf",
     [](json& j) {
       mesh(j)["normals"] = {0, 0, 1, 0, 0, 1, 0, 0, 1};
       mesh(j)["normals"][7] = "@INF@";
     },
     parse, "objects[0].mesh.normals[7]", "not a finite number (1e999 is too large for a float)"},
    // ---- render
    {"RenderNotObject", [](json& j) { j["render"] = "raster"; }, parse, "render", "expected an object"},
    {"RenderMethodUnknown", [](json& j) { j["render"]["method"] = "pathtrace"; }, parse, "render.method",
     "\"pathtrace\" is not one of \"raster\", \"raytrace\", \"radiosity\""},
    {"RenderModelUnknown", [](json& j) { j["render"]["model"] = "blinn"; }, parse, "render.model", "is not one of"},
    {"RenderShadingUnknown", [](json& j) { j["render"]["shading"] = "smooth"; }, parse, "render.shading",
     "is not one of"},
    {"RenderSamplesZero", [](json& j) { j["render"]["samples"] = 0; }, parse, "render.samples",
     "0 is below the minimum 1"},
    {"RenderSamplesTooLarge", [](json& j) { j["render"]["samples"] = 3000000000LL; }, parse, "render.samples",
     "3000000000 is too large"},
    {"RenderMaxDepthNegative", [](json& j) { j["render"]["max_depth"] = -1; }, parse, "render.max_depth",
     "-1 is below the minimum 0"},
    {"RenderThreadsNegative", [](json& j) { j["render"]["threads"] = -2; }, parse, "render.threads",
     "-2 is below the minimum 0"},
    {"RenderTwoSidedString", [](json& j) { j["render"]["two_sided"] = "false"; }, parse, "render.two_sided",
     "expected true or false"},
    {"NormalWeightingUnknown", [](json& j) { j["render"]["normal_weighting"] = "random"; }, parse,
     "render.normal_weighting", "\"random\" is not one of \"equal\", \"area\", \"angle\""},
    {"RadiosityToleranceZero", [](json& j) { j["render"]["radiosity"] = {{"tolerance", 0}}; }, parse,
     "render.radiosity.tolerance", "0 is outside (0, inf)"},
    {"RadiosityPatchSizeNegative", [](json& j) { j["render"]["radiosity"] = {{"max_patch_size", -1}}; }, parse,
     "render.radiosity.max_patch_size", "-1 is outside [0, inf)"},
    {"RadiosityIterationsZero", [](json& j) { j["render"]["radiosity"] = {{"max_iterations", 0}}; }, parse,
     "render.radiosity.max_iterations", "0 is below the minimum 1"},
    {"RadiosityUnknownKey", [](json& j) { j["render"]["radiosity"] = {{"patches", 100}}; }, parse,
     "render.radiosity.patches", "unknown key"},
    // The mesh's accuracy settings (issue 16), at their ranges' edges.
    {"RadiosityLinkErrorZero", [](json& j) { j["render"]["radiosity"] = {{"link_error", 0}}; }, parse,
     "render.radiosity.link_error", "0 is outside [0.001, 1]"},
    {"RadiosityLinkErrorAboveOne", [](json& j) { j["render"]["radiosity"] = {{"link_error", 1.5}}; }, parse,
     "render.radiosity.link_error", "1.5 is outside [0.001, 1]"},
    {"RadiosityLinkErrorString", [](json& j) { j["render"]["radiosity"] = {{"link_error", "fine"}}; }, parse,
     "render.radiosity.link_error", "expected a number, got a string"},
    {"RadiosityMaxLevelsNegative", [](json& j) { j["render"]["radiosity"] = {{"max_levels", -1}}; }, parse,
     "render.radiosity.max_levels", "-1 is below the minimum 0"},
    {"RadiosityMaxLevelsTooMany", [](json& j) { j["render"]["radiosity"] = {{"max_levels", 11}}; }, parse,
     "render.radiosity.max_levels", "is 11, at most 10"},
    {"RadiosityMaxLevelsFraction", [](json& j) { j["render"]["radiosity"] = {{"max_levels", 2.5}}; }, parse,
     "render.radiosity.max_levels", "expected an integer, got 2.5"},
    {"RadiosityClusterDistanceBelowOne", [](json& j) { j["render"]["radiosity"] = {{"cluster_distance", 0.5}}; },
     parse, "render.radiosity.cluster_distance", "0.5 is outside [1, 100]"},
    {"RadiosityClusterDistanceTooFar", [](json& j) { j["render"]["radiosity"] = {{"cluster_distance", 101}}; },
     parse, "render.radiosity.cluster_distance", "101 is outside [1, 100]"},
    {"RadiosityVisibilityRaysZero", [](json& j) { j["render"]["radiosity"] = {{"visibility_rays", 0}}; }, parse,
     "render.radiosity.visibility_rays", "0 is below the minimum 1"},
    {"RadiosityVisibilityRaysTooMany", [](json& j) { j["render"]["radiosity"] = {{"visibility_rays", 65}}; },
     parse, "render.radiosity.visibility_rays", "is 65, at most 64"},
    {"RenderUnknownKey", [](json& j) { j["render"]["resolution"] = {1, 1}; }, parse, "render.resolution",
     "unknown key"},
};

class SceneBadInput : public ::testing::TestWithParam<BadInput> {};

TEST_P(SceneBadInput, NamesThePathAndTheProblem) {
  const BadInput& c = GetParam();
  json j = minimal_scene();
  c.mutate(j);
  const std::string text = text_of(j);
  const Error e = expect_error([&] { parse_scene(text, "."); });
  EXPECT_EQ(e.status(), c.status) << e.what();
  const std::string message = e.what();
  EXPECT_EQ(message.rfind(c.path + ": ", 0), 0u) << message;
  EXPECT_NE(message.find(c.problem), std::string::npos) << message;
}

INSTANTIATE_TEST_SUITE_P(Scene, SceneBadInput, ::testing::ValuesIn(bad_inputs),
                         [](const ::testing::TestParamInfo<BadInput>& info) { return std::string(info.param.name); });

TEST(SceneErrors, MalformedJsonGivesLineAndColumn) {
  // The '}' where a value should be is line 2, column 13.
  const std::string text = "{\"illum\": 1,\n  \"camera\": }";
  const Error e = expect_error([&] { parse_scene(text, ".", "room.json"); });
  EXPECT_EQ(e.status(), Status::parse_error);
  EXPECT_EQ(std::string(e.what()).rfind("room.json:2:13: malformed JSON: ", 0), 0u) << e.what();
}

TEST(SceneErrors, TruncatedFileIsMalformed) {
  const Error e = expect_error([&] { parse_scene("{\"illum\": 1, \"camera\": {", ".", "cut.json"); });
  EXPECT_EQ(e.status(), Status::parse_error);
  EXPECT_NE(std::string(e.what()).find("cut.json:1:"), std::string::npos) << e.what();
  EXPECT_NE(std::string(e.what()).find("malformed JSON"), std::string::npos);
}

TEST(SceneErrors, DuplicateKeyIsAnError) {
  const std::string text = R"({"illum": 1, "materials": [{"name": "a", "kd": [1, 1, 1], "kd": [0, 0, 0]}]})";
  const Error e = expect_error([&] { parse_scene(text, "."); });
  EXPECT_EQ(e.status(), Status::parse_error);
  EXPECT_STREQ(e.what(), "materials[0].kd: appears twice in the same object");
}

TEST(SceneErrors, FloatOverflowInsideAMeshArrayNamesTheElement) {
  // 1e39 fits a double but not a float.
  const std::string text = R"({"illum": 1, "objects": [{"mesh": {"positions": [0, 1, 1e39]}}]})";
  const Error e = expect_error([&] { parse_scene(text, "."); });
  EXPECT_EQ(std::string(e.what()).rfind("objects[0].mesh.positions[2]: not a finite number (1e39", 0), 0u) << e.what();
}

TEST(SceneErrors, EmptyTextIsMalformed) {
  const Error e = expect_error([&] { parse_scene("", "."); });
  EXPECT_EQ(e.status(), Status::parse_error);
  EXPECT_NE(std::string(e.what()).find("malformed JSON"), std::string::npos) << e.what();
}

TEST(SceneErrors, MissingSceneFileIsAnIoError) {
  TempDir dir;
  const Error e = expect_error([&] { read_scene_file(dir / "nope.json"); });
  EXPECT_EQ(e.status(), Status::io_error);
  EXPECT_NE(std::string(e.what()).find("nope.json: cannot open"), std::string::npos) << e.what();
}

TEST(SceneErrors, NewerVersionIsReportedBeforeUnknownKeys) {
  json j = minimal_scene();
  j["illum"] = 2;
  j["portals"] = json::array();
  const Error e = expect_error([&] { parse_scene(text_of(j), "."); });
  EXPECT_STREQ(e.what(), "illum: format version 2 is newer than this build supports (1)");
}

// ---- long inline arrays ------------------------------------------------------
// Long arrays of numbers take the reader's compact path (no JSON value per
// number); their errors must read exactly like those of short arrays.

json long_mesh_scene() {
  json j = minimal_scene();
  json positions = json::array(), triangles = json::array();
  for (int v = 0; v < 10; ++v) positions.insert(positions.end(), {v, v % 3, 0});
  for (int t = 0; t < 8; ++t) triangles.insert(triangles.end(), {t, t + 1, t + 2});
  mesh(j)["positions"] = positions;
  mesh(j)["triangles"] = triangles;
  return j;
}

std::string long_array_error(const std::function<void(json&)>& mutate) {
  json j = long_mesh_scene();
  mutate(j);
  const Error e = expect_error([&] { parse_scene(text_of(j), "."); });
  EXPECT_EQ(e.status(), Status::parse_error);
  return e.what();
}

TEST(SceneErrors, LongArraysReadFine) {
  const Scene s = parse_scene(text_of(long_mesh_scene()), ".");
  ASSERT_EQ(s.objects[0].mesh.positions.size(), 10u);
  EXPECT_EQ(s.objects[0].mesh.positions[7], glm::vec3(7, 1, 0));
  EXPECT_EQ(s.objects[0].mesh.triangles[7], glm::uvec3(7, 8, 9));
}

TEST(SceneErrors, LongArrayNegativeIndex) {
  EXPECT_EQ(long_array_error([](json& j) { mesh(j)["triangles"][17] = -1; }),
            "objects[0].mesh.triangles[17]: expected an index (a whole number from 0 to 4294967295), got the number -1");
}

TEST(SceneErrors, LongArrayFractionalIndex) {
  EXPECT_EQ(long_array_error([](json& j) { mesh(j)["triangles"][16] = 2.5; }),
            "objects[0].mesh.triangles[16]: expected an index (a whole number from 0 to 4294967295), got the number 2.5");
}

TEST(SceneErrors, LongArrayIndexOutOfRange) {
  EXPECT_EQ(long_array_error([](json& j) { mesh(j)["triangles"][23] = 10; }),
            "objects[0].mesh.triangles[23]: vertex index 10 is out of range (the mesh has 10 vertices)");
}

TEST(SceneErrors, LongArrayStringElement) {
  EXPECT_EQ(long_array_error([](json& j) { mesh(j)["positions"][20] = "0"; }),
            "objects[0].mesh.positions[20]: expected a number, got a string");
}

TEST(SceneErrors, LongArrayNestedArray) {
  EXPECT_EQ(long_array_error([](json& j) { mesh(j)["positions"][29] = {1}; }),
            "objects[0].mesh.positions[29]: expected a number, got an array of 1 values");
}

TEST(SceneErrors, LongArrayOverflow) {
  const std::string message = long_array_error([](json& j) { mesh(j)["positions"][20] = "@INF@"; });
  EXPECT_EQ(message.rfind("objects[0].mesh.positions[20]: not a finite number (1e999", 0), 0u) << message;
}

TEST(SceneErrors, LongArrayNotMultipleOf3) {
  EXPECT_EQ(long_array_error([](json& j) { mesh(j)["positions"].push_back(1); }),
            "objects[0].mesh.positions: 31 values is not a multiple of 3 (each vertex has x, y, z)");
}

TEST(SceneErrors, LongArrayWhereAShortOneBelongs) {
  const std::string message = long_array_error([](json& j) { j["ambient"] = json(std::vector<int>(20, 0)); });
  EXPECT_EQ(message.rfind("ambient: expected an RGB triple [r, g, b], got ", 0), 0u) << message;
}

// ---- buffers -------------------------------------------------------------

class SceneBufferErrors : public ::testing::Test {
 protected:
  void SetUp() override {
    std::filesystem::create_directories(dir / "scene");
    std::vector<unsigned char> bytes;
    scene_test::append_values(bytes, std::vector<float>{0, 0, 0, 1, 0, 0, 0, 1, 0});
    scene_test::write_bytes(dir / "scene/p.bin", bytes);
    scene_test::write_bytes(dir / "outside.bin", bytes);
  }
  // Reads the minimal scene with its positions given as `buffer`.
  Error read_with_positions(const json& buffer) {
    json j = minimal_scene();
    mesh(j)["positions"] = buffer;
    scene_test::write_text(dir / "scene/s.json", text_of(j));
    return expect_error([&] { read_scene_file(dir / "scene/s.json"); });
  }
  TempDir dir;
};

void expect_message(const Error& e, Status status, const std::string& path, const std::string& problem) {
  EXPECT_EQ(e.status(), status) << e.what();
  EXPECT_EQ(std::string(e.what()).rfind(path + ": ", 0), 0u) << e.what();
  EXPECT_NE(std::string(e.what()).find(problem), std::string::npos) << e.what();
}

TEST_F(SceneBufferErrors, MissingFile) {
  expect_message(read_with_positions({{"uri", "missing.bin"}, {"byte_offset", 0}, {"count", 9}}), Status::io_error,
                 "objects[0].mesh.positions.uri", "\"missing.bin\" does not exist");
}

TEST_F(SceneBufferErrors, TooShort) {
  expect_message(read_with_positions({{"uri", "p.bin"}, {"byte_offset", 4}, {"count", 9}}), Status::parse_error,
                 "objects[0].mesh.positions", "\"p.bin\" is too short: the buffer needs bytes 4 to 40");
}

TEST_F(SceneBufferErrors, OffsetPastTheEnd) {
  expect_message(read_with_positions({{"uri", "p.bin"}, {"byte_offset", 1000}, {"count", 0}}), Status::parse_error,
                 "objects[0].mesh.positions", "the file has 36 bytes");
}

TEST_F(SceneBufferErrors, DotDotLeavesTheFolder) {
  expect_message(read_with_positions({{"uri", "../outside.bin"}, {"byte_offset", 0}, {"count", 9}}),
                 Status::parse_error, "objects[0].mesh.positions.uri", "\"../outside.bin\" leaves the scene file's folder");
}

TEST_F(SceneBufferErrors, AbsolutePath) {
  const std::string absolute = (dir / "scene/p.bin").string();
  expect_message(read_with_positions({{"uri", absolute}, {"byte_offset", 0}, {"count", 9}}), Status::parse_error,
                 "objects[0].mesh.positions.uri", "is an absolute path");
}

TEST_F(SceneBufferErrors, SymlinkOutOfTheFolder) {
  std::filesystem::create_symlink(dir / "outside.bin", dir / "scene/link.bin");
  expect_message(read_with_positions({{"uri", "link.bin"}, {"byte_offset", 0}, {"count", 9}}), Status::parse_error,
                 "objects[0].mesh.positions.uri", "leaves the scene file's folder");
}

TEST_F(SceneBufferErrors, CountNotMultipleOf3) {
  expect_message(read_with_positions({{"uri", "p.bin"}, {"byte_offset", 0}, {"count", 7}}), Status::parse_error,
                 "objects[0].mesh.positions.count", "7 values is not a multiple of 3");
}

TEST_F(SceneBufferErrors, CountNegative) {
  expect_message(read_with_positions({{"uri", "p.bin"}, {"count", -3}}), Status::parse_error,
                 "objects[0].mesh.positions.count", "-3 is negative");
}

TEST_F(SceneBufferErrors, CountMissing) {
  expect_message(read_with_positions({{"uri", "p.bin"}}), Status::parse_error, "objects[0].mesh.positions.count",
                 "required but missing");
}

TEST_F(SceneBufferErrors, UnknownKey) {
  expect_message(read_with_positions({{"uri", "p.bin"}, {"count", 9}, {"stride", 12}}), Status::parse_error,
                 "objects[0].mesh.positions.stride", "unknown key");
}

TEST_F(SceneBufferErrors, UriNotString) {
  expect_message(read_with_positions({{"uri", 3}, {"count", 9}}), Status::parse_error,
                 "objects[0].mesh.positions.uri", "expected a string");
}

TEST_F(SceneBufferErrors, DeclaredSizeOverTheMemoryCapFailsBeforeTheFileIsOpened) {
  // The file does not exist: an out_of_memory error shows the cap was checked first.
  const std::uint64_t saved = memory_limit_bytes();
  set_memory_limit_bytes(64ull << 20);
  const Error e = read_with_positions({{"uri", "absent.bin"}, {"byte_offset", 0}, {"count", 3000000000LL}});
  set_memory_limit_bytes(saved);
  expect_message(e, Status::out_of_memory, "objects[0].mesh.positions", "over the memory limit");
}

TEST_F(SceneBufferErrors, IndexOutOfRangeInABuffer) {
  std::vector<unsigned char> bytes;
  scene_test::append_values(bytes, std::vector<std::uint32_t>{0, 1, 2, 2, 1, 912});
  scene_test::write_bytes(dir / "scene/t.bin", bytes);
  json j = minimal_scene();
  mesh(j)["triangles"] = {{"uri", "t.bin"}, {"byte_offset", 0}, {"count", 6}};
  scene_test::write_text(dir / "scene/s.json", text_of(j));
  const Error e = expect_error([&] { read_scene_file(dir / "scene/s.json"); });
  EXPECT_STREQ(e.what(), "objects[0].mesh.triangles[5]: vertex index 912 is out of range (the mesh has 3 vertices)");
}

TEST_F(SceneBufferErrors, NanInABuffer) {
  std::vector<unsigned char> bytes;
  scene_test::append_values(bytes, std::vector<float>{0, 0, 0, 1, std::nanf(""), 0, 0, 1, 0});
  scene_test::write_bytes(dir / "scene/n.bin", bytes);
  expect_message(read_with_positions({{"uri", "n.bin"}, {"byte_offset", 0}, {"count", 9}}), Status::parse_error,
                 "objects[0].mesh.positions[4]", "not a finite number (nan)");
}

}  // namespace
}  // namespace illum
