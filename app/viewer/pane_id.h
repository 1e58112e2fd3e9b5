// Which of the document's two panes: A (on the left; the mesh as loaded
// until it is stepped) or B (on the right; the filter's result). Not to be
// confused with a vertex's slot, its place in the render arrays' order.
#pragma once

namespace bmd::viewer {

enum class PaneId { A = 0, B = 1 };

}  // namespace bmd::viewer
