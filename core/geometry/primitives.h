#pragma once
// The primitives are scene data generators; they live in core/scene.
#include "core/scene/primitives.h"
