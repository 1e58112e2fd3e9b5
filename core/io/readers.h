// Internal to core/io: one reader per format, each turning the file's bytes
// into a Soup and filling the format's part of the LoadReport. Every problem
// is an IoError naming `path` and the line or element.
#pragma once

#include "core/errors.h"
#include "core/io/io.h"
#include "core/io/load_progress.h"
#include "core/io/mesh_build.h"

#include <climits>
#include <cstdint>
#include <filesystem>
#include <string>

namespace bmd::io {

Soup read_off(const std::filesystem::path& path, const std::string& data, LoadReport& rep, Progress& progress);
Soup read_ply(const std::filesystem::path& path, const std::string& data, LoadReport& rep, Progress& progress);
Soup read_stl(const std::filesystem::path& path, const std::string& data, LoadReport& rep, Progress& progress);

// OBJ builds the mesh itself (one parse: the scan of obj_scan.h).
// `data` may be moved from (into the attributes).
Mesh load_obj(const std::filesystem::path& path, std::string& data, LoadReport& rep, Progress& progress,
              FileAttributes* attrs);
// The same reading as a soup (no mesh).
Soup read_obj(const std::filesystem::path& path, const std::string& data, LoadReport& rep, Progress& progress);

// Throws IoError("internal: tinyobjloader ...") unless tinyobjloader reads
// the same vertex count and face corners from `data` as the scan does; the
// scan's own IoError for a file it refuses. For the tests and the fuzzer: not
// part of a load (obj_agreement.cpp says why).
void check_obj_agreement(const std::filesystem::path& path, const std::string& data);

// load_mesh short of the mesh build: the file's soup, exactly what
// build_mesh would be given, after the same checks (check_buildable
// included). For callers that need only arrays (bmd tile); they must ask
// builds_directly before taking it for the mesh load_mesh would give.
Soup load_soup(const std::filesystem::path& path, LoadReport& rep, const LoadOptions& options = {});

// The whole file in memory; IoError for a missing, unreadable or empty file.
std::string read_whole_file(const std::filesystem::path& path);

// "header declares N vertices but ..." unless N elements of at least
// `min_bytes` each fit into what is left; keeps reserve() honest.
inline void check_fits(const std::filesystem::path& path, std::uint64_t count, std::uint64_t min_bytes,
                       const std::string& what, std::uint64_t& budget, std::size_t data_bytes) {
  if (min_bytes && count > budget / min_bytes)
    throw IoError(path, "header declares " + std::to_string(count) + " " + what + " but the file has only " +
                            std::to_string(data_bytes) + " bytes of data");
  budget -= count * min_bytes;
}

// Vertex indices are int: a header count beyond INT_MAX cannot be loaded.
inline void check_int_range(const std::filesystem::path& path, std::uint64_t count, const std::string& what) {
  if (count > static_cast<std::uint64_t>(INT_MAX))
    throw IoError(path, "header declares " + std::to_string(count) + " " + what + ", more than the " +
                            std::to_string(INT_MAX) + " supported");
}

}  // namespace bmd::io
