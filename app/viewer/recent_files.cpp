// The recent-files list, kept in $XDG_CONFIG_HOME/bmd-studio/recent.txt.
#include "viewer.h"

#include "state_dump.h"

#include <algorithm>
#include <cstdlib>
#include <fstream>

namespace bmd::viewer {

namespace {

std::filesystem::path recent_file() {
  const char* xdg = std::getenv("XDG_CONFIG_HOME");
  const char* home = std::getenv("HOME");
  std::filesystem::path base = xdg && *xdg ? xdg : (home ? std::filesystem::path(home) / ".config" : "");
  if (base.empty()) return {};
  return base / "bmd-studio" / "recent.txt";
}

}  // namespace

void Viewer::load_recent() {
  std::ifstream f(recent_file());
  std::string line;
  while (std::getline(f, line) && s_.dialog.recent.size() < 10)
    if (!line.empty()) s_.dialog.recent.push_back(line);
}

void Viewer::store_recent() const {
  std::filesystem::path p = recent_file();
  if (p.empty()) return;
  std::error_code ec;
  std::filesystem::create_directories(p.parent_path(), ec);
  std::string text;
  for (const auto& r : s_.dialog.recent) text += r + "\n";
  std::string err;
  write_file_atomically(p, text, err);  // best effort: recent files are a convenience
}

void Viewer::add_recent(const std::string& path) {
  auto it = std::find(s_.dialog.recent.begin(), s_.dialog.recent.end(), path);
  if (it != s_.dialog.recent.end()) s_.dialog.recent.erase(it);
  s_.dialog.recent.insert(s_.dialog.recent.begin(), path);
  if (s_.dialog.recent.size() > 10) s_.dialog.recent.resize(10);
  if (!scripted_ && !opt_.no_confirm) store_recent();  // tests leave the user's list alone
}

}  // namespace bmd::viewer
