// File helpers: whole-file reads with errors that name the file, atomic writes (a failed run
// never leaves a partial output file behind), and the checks of a command's outputs against
// each other and against its inputs, made before any work.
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
// temporary file beside it, renamed into place on commit, removed if the object dies first —
// or if the process is ended by a signal (remove_temporaries_on_signals).
class AtomicFile {
 public:
  explicit AtomicFile(std::filesystem::path path);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  const std::filesystem::path& path() const { return path_; }
  // Where the bytes go until commit (another program may write there, e.g. ffmpeg).
  const std::filesystem::path& temp_path() const { return temp_; }
  std::FILE* stream() { return file_; }
  void write(const void* data, std::size_t bytes);
  // Flushes and closes the temporary file (which stays until commit or destruction): a command
  // holding many uncommitted outputs need not hold as many open files. Throws Error on failure.
  void close();
  void commit();

 private:
  std::filesystem::path path_, temp_;
  std::FILE* file_ = nullptr;
  bool pending_ = true;  // the temporary exists and is not renamed yet
  int slot_ = -1;  // in the registry of temporaries that a signal removes
};

// A directory removed with the files in it (one level deep) when the object dies, or when a
// signal ends the process (remove_temporaries_on_signals) — unless kept.
class ScratchDirectory {
 public:
  explicit ScratchDirectory(std::filesystem::path path);  // registers an existing directory
  ~ScratchDirectory();
  ScratchDirectory(const ScratchDirectory&) = delete;
  ScratchDirectory& operator=(const ScratchDirectory&) = delete;
  const std::filesystem::path& path() const { return path_; }
  // Keeps the directory: the run succeeded and it holds its output.
  void keep();

 private:
  std::filesystem::path path_;
  int slot_ = -1;
  bool keep_ = false;
};

// For a command-line program: SIGINT, SIGTERM and SIGHUP remove the temporaries of every live
// AtomicFile and ScratchDirectory before the process ends as the signal would end it, and
// SIGXFSZ (a file-size limit) is ignored, so that the write fails with an error instead.
void remove_temporaries_on_signals();

// A file a command reads or writes, and the option that names it ("--timings", "output").
struct NamedPath {
  std::string option;
  std::filesystem::path path;
};

// The checks of a command's output files before any work is done, so that all of them can be
// written or none: each lies in an existing, writable directory and is not itself a directory;
// no two name the same file; none is one of `inputs` (scrim never overwrites what it reads).
// Empty paths are skipped. Throws Error naming the option and the fix.
void check_outputs(const std::vector<NamedPath>& outputs, const std::vector<std::filesystem::path>& inputs);

// Throws Error when `output` names the same file as one of `inputs` (scrim never overwrites
// what it was given to read); `option` names the output in the message.
void refuse_overwriting_inputs(const std::filesystem::path& output, const std::vector<std::filesystem::path>& inputs,
                               const std::string& option = "output");

}  // namespace scrim
