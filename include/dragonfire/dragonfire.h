// dragonfire's public C++ interface (C++17): flames animated by structural
// modeling. See docs/embedding.md.
#pragma once

#include "dragonfire/backends.h"
#include "dragonfire/error.h"
#include "dragonfire/scene.h"
#include "dragonfire/simulation.h"
#include "dragonfire/version.h"
#include "dragonfire/view.h"
