#pragma once
// The Renderer interface and SceneChange live in core/base/renderer.h (below
// the methods that implement them); this forwarding header goes once nothing
// includes it.
#include "core/base/renderer.h"
