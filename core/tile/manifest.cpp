// The cut's files: manifest.json (nlohmann/json; doubles are printed in the
// shortest form that reads back exactly, so the options keep every bit) and
// the binary ids, faces and results, each with a magic and the cut id.
#include "core/tile/tile_files.h"

#include "core/atomic_file.h"
#include "core/errors.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>

namespace bmd::tile {

using nlohmann::json;

std::string tile_name(int index, const char* suffix) {
  char b[32];
  std::snprintf(b, sizeof b, "tile-%03d", index);
  return std::string(b) + suffix;
}

std::string hex(std::uint64_t x) {
  char b[24];
  std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(x));
  return b;
}

namespace {

std::uint64_t parse_hex(const std::string& s) { return std::stoull(s, nullptr, 16); }

json job_json(const TiledDenoise& j) {
  const BilateralParams& p = j.params;
  return {{"text", j.options_text},
          {"iterations", j.iterations},
          {"sigma_c", p.sigma_c},
          {"sigma_s", p.sigma_s},
          {"rho", p.rho},
          {"normal_rings", p.normal_rings},
          {"normal_weighting", p.normal_weighting == NormalWeighting::UnitSum ? "unit-sum" : "area"},
          {"include_self", p.include_self},
          {"threads", p.threads}};
}

// With a region, its hash joins the job (and so the cut id); without one
// the job is as before regions could be cut, so older cuts keep their ids.
json job_json_with_region(const TiledDenoise& j) {
  json o = job_json(j);
  if (j.region_hash) o["region"] = hex(j.region_hash);
  return o;
}

TiledDenoise job_of(const json& o) {
  TiledDenoise j;
  if (o.contains("region")) j.region_hash = parse_hex(o.at("region").get<std::string>());
  j.options_text = o.at("text").get<std::string>();
  j.iterations = o.at("iterations").get<int>();
  j.params.sigma_c = o.at("sigma_c").get<double>();
  j.params.sigma_s = o.at("sigma_s").get<double>();
  j.params.rho = o.at("rho").get<double>();
  j.params.normal_rings = o.at("normal_rings").get<int>();
  j.params.normal_weighting =
      o.at("normal_weighting").get<std::string>() == "unit-sum" ? NormalWeighting::UnitSum : NormalWeighting::Area;
  j.params.include_self = o.at("include_self").get<bool>();
  j.params.threads = o.at("threads").get<int>();
  return j;
}

// JSON has no infinity: the outer cells' open sides are null.
json box_json(const std::array<double, 6>& b) {
  json a = json::array();
  for (double x : b) a.push_back(std::isfinite(x) ? json(x) : json(nullptr));
  return a;
}

std::array<double, 6> box_of(const json& a) {
  std::array<double, 6> b{};
  for (int k = 0; k < 6; ++k)
    b[k] = a.at(k).is_null() ? (k < 3 ? -1 : 1) * std::numeric_limits<double>::infinity() : a.at(k).get<double>();
  return b;
}

// Binary files: magic, cut id, then the payload; read whole.
std::string read_all(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw IoError(file, "cannot open: does not exist or is not readable");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

struct Reader {
  const fs::path& file;
  const std::string& bytes;
  std::size_t at = 0;
  template <class T>
  T get() {
    T v;
    need(sizeof v);
    std::memcpy(&v, bytes.data() + at, sizeof v);
    at += sizeof v;
    return v;
  }
  void need(std::size_t n) {
    if (bytes.size() - at < n) throw IoError(file, "truncated (" + std::to_string(bytes.size()) + " bytes)");
  }
  template <class T>
  void array(T* out, std::size_t n) {
    need(n * sizeof(T));
    std::memcpy(out, bytes.data() + at, n * sizeof(T));
    at += n * sizeof(T);
  }
  void done() {
    if (at != bytes.size()) throw IoError(file, "has " + std::to_string(bytes.size() - at) + " bytes past its end");
  }
};

Reader open_binary(const fs::path& file, const std::string& bytes, const char magic[8], std::uint64_t cut_id) {
  Reader r{file, bytes};
  r.need(16);
  if (std::memcmp(bytes.data(), magic, 8) != 0)
    throw IoError(file, std::string("not a ") + std::string(magic, 7) + " file of bmd tile");
  r.at = 8;
  const auto id = r.get<std::uint64_t>();
  if (id != cut_id)
    throw IoError(file, "belongs to another cut (id " + hex(id) + ", the manifest's is " + hex(cut_id) + ")");
  return r;
}

// FNV-1a over bytes, continued from h: the checksum that ends every binary
// tile file (over all its bytes before it), so a flipped byte is found.
std::uint64_t fnv(std::uint64_t h, const void* data, std::size_t n) {
  const auto* b = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < n; ++i) h = (h ^ b[i]) * 1099511628211ull;
  return h;
}
constexpr std::uint64_t kFnvBasis = 14695981039346656037ull;

// Writes through an AtomicFile and keeps the checksum of what it wrote.
struct SumWriter {
  AtomicFile f;
  std::uint64_t sum = kFnvBasis;
  void write(const void* p, std::size_t n) {
    f.write(p, n);
    sum = fnv(sum, p, n);
  }
  template <class T>
  void put(const T& v) {
    write(&v, sizeof v);
  }
  void commit() {
    const std::uint64_t s = sum;
    f.write(&s, sizeof s);
    f.commit();
  }
};

// The last 8 bytes against the checksum of the rest; the bytes without them.
std::string verified(const fs::path& file, std::string bytes) {
  if (bytes.size() < 8) throw IoError(file, "truncated (" + std::to_string(bytes.size()) + " bytes)");
  std::uint64_t stored;
  std::memcpy(&stored, bytes.data() + bytes.size() - 8, 8);
  bytes.resize(bytes.size() - 8);
  if (fnv(kFnvBasis, bytes.data(), bytes.size()) != stored)
    throw IoError(file, "is damaged: its checksum does not match its contents (run that tile's job again)");
  return bytes;
}

// Version 2 of each file: v1 files had no tile index in the ids and no checksums.
constexpr char kIdsMagic[8] = {'B', 'M', 'D', 'T', 'I', 'D', 'S', '2'};
constexpr char kFacesMagic[8] = {'B', 'M', 'D', 'T', 'F', 'A', 'C', '2'};
constexpr char kResultMagic[8] = {'B', 'M', 'D', 'T', 'R', 'E', 'S', '2'};

// A file of the first version: say so rather than "not a ... file".
void refuse_old_version(const fs::path& file, const std::string& bytes, const char magic[8]) {
  if (bytes.size() >= 8 && std::memcmp(bytes.data(), magic, 7) == 0 && bytes[7] == '1')
    throw IoError(file, "was written by an older bmd (no tile index or checksum): cut the mesh again");
}

}  // namespace

std::uint64_t region_hash_of(const std::vector<float>& weights) {
  if (weights.empty()) return 0;
  const std::uint64_t h = fnv(kFnvBasis, weights.data(), weights.size() * sizeof(float));
  return h ? h : 1;  // 0 means no region
}

std::uint64_t cut_id_of(const Manifest& m) {
  // The source's identity and the options that change bits (not threads, not
  // the user's wording): two cuts agree on these or their tiles never mix.
  json key = {{"source", m.source_path},    {"bytes", m.source_bytes}, {"hash", m.source_positions_hash},
              {"vertices", m.vertices},     {"faces", m.faces},        {"job", job_json_with_region(m.job)},
              {"halo", m.halo},             {"tiles", m.tiles.size()}};
  key["job"].erase("threads");
  key["job"].erase("text");
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : key.dump()) h = (h ^ c) * 1099511628211ull;
  return h;
}

void write_manifest(const fs::path& dir, const Manifest& m, bool overwrite) {
  json tiles = json::array();
  for (const auto& t : m.tiles)
    tiles.push_back({{"core", t.core}, {"vertices", t.vertices}, {"faces", t.faces}, {"cell", box_json(t.box)}});
  json j = {{"format", "bmd-tiles"},
            {"version", 1},
            {"cut_id", hex(m.cut_id)},
            {"source",
             {{"path", m.source_path},
              {"bytes", m.source_bytes},
              {"positions_hash", hex(m.source_positions_hash)},
              {"vertices", m.vertices},
              {"faces", m.faces}}},
            {"options", job_json_with_region(m.job)},
            {"halo", m.halo},
            {"reach", m.reach},
            {"longest_edge", m.longest_edge},
            {"mean_edge", m.mean_edge},
            {"tiles", tiles}};
  write_file_atomically(dir / "manifest.json", j.dump(2) + "\n", overwrite);
}

Manifest read_manifest(const fs::path& dir) {
  const fs::path file = dir / "manifest.json";
  if (!fs::exists(file)) throw IoError(file, "no manifest here: not a directory written by `bmd tile`");
  Manifest m;
  try {
    json j = json::parse(read_all(file));
    if (j.at("format") != "bmd-tiles" || j.at("version") != 1)
      throw IoError(file, "not a bmd-tiles manifest of version 1");
    m.cut_id = parse_hex(j.at("cut_id").get<std::string>());
    const json& s = j.at("source");
    m.source_path = s.at("path").get<std::string>();
    m.source_bytes = s.at("bytes").get<std::uint64_t>();
    m.source_positions_hash = parse_hex(s.at("positions_hash").get<std::string>());
    m.vertices = s.at("vertices").get<std::size_t>();
    m.faces = s.at("faces").get<std::size_t>();
    m.job = job_of(j.at("options"));
    m.halo = j.at("halo").get<double>();
    m.reach = j.at("reach").get<double>();
    m.longest_edge = j.at("longest_edge").get<double>();
    m.mean_edge = j.at("mean_edge").get<double>();
    for (const json& t : j.at("tiles"))
      m.tiles.push_back({t.at("core").get<std::size_t>(), t.at("vertices").get<std::size_t>(),
                         t.at("faces").get<std::size_t>(), box_of(t.at("cell"))});
  } catch (const json::exception& e) {
    throw IoError(file, std::string("malformed manifest: ") + e.what());
  } catch (const std::invalid_argument&) {
    throw IoError(file, "malformed manifest: a hash is not hexadecimal");
  }
  if (m.tiles.empty()) throw IoError(file, "malformed manifest: no tiles");
  if (cut_id_of(m) != m.cut_id)
    throw IoError(file, "the cut id " + hex(m.cut_id) + " does not match its source and options (edited by hand?)");
  return m;
}

void write_ids(const fs::path& file, const TileIds& ids, bool overwrite) {
  SumWriter f{AtomicFile(file, overwrite)};
  f.write(kIdsMagic, 8);
  f.put(ids.cut_id);
  f.put<std::uint64_t>(static_cast<std::uint64_t>(ids.index));
  f.put<std::uint64_t>(ids.global.size());
  f.put<std::uint64_t>(ids.core);
  f.write(ids.global.data(), ids.global.size() * 4);
  f.write(ids.degree.data(), ids.degree.size() * 4);
  // The region's weights, only with a region: ids files without them are
  // byte for byte those of a cut without one.
  if (!ids.weight.empty()) {
    f.put<std::uint64_t>(ids.weight.size());
    f.write(ids.weight.data(), ids.weight.size() * 4);
  }
  f.commit();
}

TileIds read_ids(const fs::path& file) {
  const std::string raw = read_all(file);
  refuse_old_version(file, raw, kIdsMagic);
  if (raw.size() < 8 || std::memcmp(raw.data(), kIdsMagic, 8) != 0) throw IoError(file, "not a tile ids file of bmd tile");
  const std::string bytes = verified(file, raw);
  Reader r{file, bytes};
  r.at = 8;
  TileIds ids;
  ids.cut_id = r.get<std::uint64_t>();
  ids.index = static_cast<int>(r.get<std::uint64_t>());
  const auto n = r.get<std::uint64_t>();
  ids.core = r.get<std::uint64_t>();
  r.need(n * 8);  // before allocating: a corrupt count must not ask for terabytes
  if (ids.core > n) throw IoError(file, "more core vertices than vertices");
  ids.global.resize(n);
  ids.degree.resize(n);
  r.array(ids.global.data(), n);
  r.array(ids.degree.data(), n);
  if (r.at < r.bytes.size()) {
    if (r.get<std::uint64_t>() != n) throw IoError(file, "holds region weights for another vertex count");
    r.need(n * 4);
    ids.weight.resize(n);
    r.array(ids.weight.data(), n);
  }
  r.done();
  return ids;
}

void write_faces(const fs::path& file, std::uint64_t cut_id, std::size_t vertices,
                 const std::vector<std::array<int, 3>>& faces, bool overwrite) {
  static_assert(sizeof(faces[0]) == 12);
  SumWriter f{AtomicFile(file, overwrite)};
  f.write(kFacesMagic, 8);
  f.put(cut_id);
  f.put<std::uint64_t>(vertices);
  f.put<std::uint64_t>(faces.size());
  f.write(faces.data(), faces.size() * sizeof faces[0]);
  f.commit();
}

std::vector<std::array<int, 3>> read_faces(const fs::path& file, std::uint64_t cut_id, std::size_t vertices) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw IoError(file, "cannot open: does not exist or is not readable");
  std::error_code ec;
  const std::uint64_t size = fs::file_size(file, ec);
  if (ec) throw IoError(file, "cannot open: " + ec.message());
  // The header through the Reader (its checks and messages), the payload
  // read in place once its size is known to match the file's.
  std::string head(static_cast<std::size_t>(std::min<std::uint64_t>(size, 32)), '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  refuse_old_version(file, head, kFacesMagic);
  Reader r = open_binary(file, head, kFacesMagic, cut_id);
  if (r.get<std::uint64_t>() != vertices) throw IoError(file, "vertex count differs from the manifest's");
  const auto m = r.get<std::uint64_t>();
  if (size < 40) throw IoError(file, "truncated (" + std::to_string(size) + " bytes)");
  const std::uint64_t payload = size - 40;  // header, faces, checksum
  if (payload / 12 < m) throw IoError(file, "truncated (" + std::to_string(size) + " bytes)");
  if (payload != m * 12) throw IoError(file, "has " + std::to_string(payload - m * 12) + " bytes past its end");
  std::vector<std::array<int, 3>> faces(m);
  in.read(reinterpret_cast<char*>(faces.data()), static_cast<std::streamsize>(m * 12));
  std::uint64_t stored = 0;
  in.read(reinterpret_cast<char*>(&stored), 8);
  if (!in) throw IoError(file, "read failed");
  if (fnv(fnv(kFnvBasis, head.data(), head.size()), faces.data(), m * 12) != stored)
    throw IoError(file, "is damaged: its checksum does not match its contents (cut the mesh again)");
  for (const auto& f : faces)
    for (int v : f)
      if (static_cast<std::uint32_t>(v) >= vertices)
        throw IoError(file, "a face refers to vertex " + std::to_string(static_cast<std::uint32_t>(v)) + " of " +
                                std::to_string(vertices));
  return faces;
}

void write_result(const fs::path& file, std::uint64_t cut_id, int index, const std::vector<Vec3>& core,
                  bool overwrite) {
  SumWriter f{AtomicFile(file, overwrite)};
  f.write(kResultMagic, 8);
  f.put(cut_id);
  f.put<std::uint64_t>(static_cast<std::uint64_t>(index));
  f.put<std::uint64_t>(core.size());
  f.write(core.data(), core.size() * sizeof(Vec3));
  f.commit();
}

std::vector<Vec3> read_result(const fs::path& file, std::uint64_t cut_id, int index, std::size_t core) {
  const std::string raw = read_all(file);
  refuse_old_version(file, raw, kResultMagic);
  const std::string bytes = verified(file, raw);
  Reader r = open_binary(file, bytes, kResultMagic, cut_id);
  if (r.get<std::uint64_t>() != static_cast<std::uint64_t>(index)) throw IoError(file, "is the result of another tile");
  if (r.get<std::uint64_t>() != core) throw IoError(file, "core vertex count differs from the manifest's");
  static_assert(sizeof(Vec3) == 24);
  std::vector<Vec3> p(core);
  r.array(p.data(), core);
  r.done();
  // A checksummed result holding a NaN or an infinity is the tile job's
  // failure, not that of whatever reads it.
  for (std::size_t i = 0; i < core; ++i)
    if (!std::isfinite(p[i][0]) || !std::isfinite(p[i][1]) || !std::isfinite(p[i][2]))
      throw IoError(file, "core vertex " + std::to_string(i) + " of tile " + std::to_string(index) +
                              " is not finite: that tile's job went wrong (run `bmd tile " +
                              file.parent_path().string() + " --run " + std::to_string(index) + "` again)");
  return p;
}

}  // namespace bmd::tile
