// gl_reference_render: draws a scene file with OpenGL's fixed-function
// pipeline (gl_reference.h), to put beside `illum render --model opengl`.
//   gl_reference_render scene.json out.png [--flat]
// The scene's render.model is taken as opengl; --flat uses GL_FLAT with face
// normals (else GL_SMOOTH, Gouraud). PNGs are written with linear values.
#include <cstdio>
#include <exception>
#include <string>

#include "core/image/image.h"
#include "core/scene/scene_io.h"
#include "tests/opengl/gl_reference.h"

int main(int argc, char** argv) {
  const bool flat = argc == 4 && std::string(argv[3]) == "--flat";
  if (argc != 3 && !flat) {
    std::fprintf(stderr, "usage: %s scene.json out.png|out.exr [--flat]\n", argv[0]);
    return 2;
  }
  try {
    illum::Scene scene = illum::read_scene_file(argv[1]);
    scene.render.model = illum::Model::opengl;
    const illum::Image image = illum::gl_reference::render(
        scene, flat ? illum::gl_reference::ShadeModel::flat : illum::gl_reference::ShadeModel::smooth);
    illum::write_image(argv[2], image, {illum::PngEncoding::linear, false});
    std::printf("%s: %dx%d with %s\n", argv[2], image.width, image.height,
                illum::gl_reference::renderer_description().c_str());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
}
