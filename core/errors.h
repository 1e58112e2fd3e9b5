// Typed errors of bmd_core. Core throws; the CLI and the viewer catch where the
// action happens and show what() to the user.
#pragma once

#include <filesystem>
#include <stdexcept>
#include <string>

namespace bmd {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A file could not be read or written. what() = "<path>: <reason>".
class IoError : public Error {
 public:
  IoError(const std::filesystem::path& path, const std::string& reason)
      : Error(path.string() + ": " + reason), path_(path), reason_(reason) {}
  const std::filesystem::path& path() const { return path_; }
  const std::string& reason() const { return reason_; }

 private:
  std::filesystem::path path_;
  std::string reason_;
};

// The mesh (or a request on it) cannot be processed as it stands.
class InvalidMesh : public Error {
 public:
  using Error::Error;
};

// The caller's progress callback returned false: the operation stopped and
// changed nothing (a load returns no mesh, a step moves no vertex).
class Cancelled : public Error {
 public:
  Cancelled() : Error("cancelled") {}
};

// A parameter is out of its documented range.
class InvalidArgument : public Error {
 public:
  using Error::Error;
};

}  // namespace bmd
