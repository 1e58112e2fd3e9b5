// `bmd merge`: the whole mesh from the results of a tiled run (`bmd tile`):
// each tile's core vertices, in the source's vertex and face order, written
// as `bmd denoise -o` writes the whole-mesh run.
#include "common.h"

#include "core/tile/tile.h"

#include <iostream>

namespace bmd::cli {
namespace {

struct MergeArgs {
  std::string dir, out;
  bool ascii = false, overwrite = false;
};

int run_merge(const MergeArgs& a) {
  check_output(a.out, a.overwrite);
  TileMergeReport rep;
  SaveOptions so;
  so.overwrite = a.overwrite;
  so.encoding = a.ascii ? Encoding::Ascii : Encoding::Binary;
  // Straight from the tiles' arrays to the file: the whole Mesh is never built.
  with_overwrite_hint([&] { rep = merge_tiles_to_file(a.dir, a.out, so); });
  if (!rep.attributes_note.empty()) std::cerr << "note: " << rep.attributes_note << "\n";
  for (const auto& n : rep.notes) std::cerr << "note: " << a.out << ": " << n << "\n";
  std::cout << "merged " << rep.tiles << " tiles of " << rep.source.string() << " (options \"" << rep.options_text
            << "\"): " << rep.vertices << " vertices, " << rep.faces << " faces\nwrote " << a.out << "\n";
  return 0;
}

}  // namespace

Subcommand add_merge(CLI::App& app) {
  auto args = std::make_shared<MergeArgs>();
  auto* m = app.add_subcommand("merge", "Rebuild the whole mesh from a tiled run's results (after `bmd tile`)");
  m->add_option("DIR", args->dir, "The cut's directory (manifest.json)")->required();
  m->add_option("-o,--output", args->out, "Output mesh; format from the extension")->required();
  m->add_flag("--ascii", args->ascii, "Write PLY or STL as text (default binary)");
  m->add_flag("--overwrite", args->overwrite, "Replace the output file if it exists");
  return {m, [args] { return run_merge(*args); }};
}

}  // namespace bmd::cli
