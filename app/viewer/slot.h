// Which of the document's two meshes a view shows: the mesh as loaded
// ("before") or after the filter steps ("after").
#pragma once

namespace bmd::viewer {

enum class Slot { Before = 0, After = 1 };

}  // namespace bmd::viewer
