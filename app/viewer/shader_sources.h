// GLSL sources embedded at build time from shaders/ (see embed_shaders.cmake).
#pragma once

#include <string_view>

namespace bmd::viewer {

// Source of shaders/<name>, e.g. "mesh.vert"; empty if there is no such shader.
std::string_view shader_source(std::string_view name);

}  // namespace bmd::viewer
