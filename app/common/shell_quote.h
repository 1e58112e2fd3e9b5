// A word for a POSIX shell: as it is when it holds only safe characters,
// else in single quotes (a quote inside as '\\''). Both programs print
// commands a user copies: "Copy as command", `bmd denoise --auto`.
#pragma once

#include <string>

namespace bmd::app {

std::string shell_quote(const std::string& word);

}  // namespace bmd::app
