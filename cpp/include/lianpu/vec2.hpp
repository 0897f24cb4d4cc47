// The 2-D point and vector type of the core, shared by every header.
#pragma once

#include <glm/vec2.hpp>

namespace lianpu {

using Vec2 = glm::dvec2;

}  // namespace lianpu
