#include "shell_quote.h"

#include <cctype>

namespace bmd::app {

std::string shell_quote(const std::string& w) {
  bool safe = !w.empty();
  for (char c : w)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '/' || c == '.' || c == '_' || c == '-' || c == '+' ||
          c == ',' || c == ':' || c == '='))
      safe = false;
  if (safe) return w;
  std::string q = "'";
  for (char c : w) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

}  // namespace bmd::app
