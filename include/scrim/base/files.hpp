// File helpers: whole-file reads with errors that name the file, and atomic writes, so that a
// failed run never leaves a partial output file behind.
#pragma once

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

namespace scrim {

// Reads a whole file; throws Error naming the path when it cannot.
std::string read_text_file(const std::filesystem::path& path, const std::string& what);

// An output file that appears under its name only when commit() is called: bytes go to a
// temporary file beside it, renamed into place on commit, removed if the object dies first.
class AtomicFile {
 public:
  explicit AtomicFile(std::filesystem::path path);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  std::FILE* stream() { return file_; }
  void write(const void* data, std::size_t bytes);
  void commit();

 private:
  std::filesystem::path path_, temp_;
  std::FILE* file_ = nullptr;
};

// Throws Error when `output` names the same file as one of `inputs` (scrim never overwrites
// what it was given to read).
void refuse_overwriting_inputs(const std::filesystem::path& output,
                               const std::vector<std::filesystem::path>& inputs);

}  // namespace scrim
