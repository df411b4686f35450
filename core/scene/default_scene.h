#pragma once
#include "core/scene/scene.h"

namespace illum {

// The scene `illum render` draws when given no scene file: a shiny sphere, a
// matte torus-like ring and a box on a floor, under a point light and a
// spotlight, so every shading method and both models have something to show.
Scene make_default_scene();

}  // namespace illum
