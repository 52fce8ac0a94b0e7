// Helpers shared by the tests: a temporary directory, file writing, running the scrim binary.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace scrim::testing {

// The repository's data/ folder.
std::filesystem::path data_path(std::string_view relative);

// A fresh directory under the system temp dir, removed with everything in it on destruction.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(std::string_view name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

void write_file(const std::filesystem::path& path, std::string_view bytes);
std::string read_file(const std::filesystem::path& path);

struct CommandResult {
  int exit_code = -1;
  std::string output;  // stdout and stderr together
};

// Runs the scrim executable with `args` (each passed as one argument), in `cwd` if given,
// killed after `timeout_s` seconds.
CommandResult run_scrim(const std::vector<std::string>& args, const std::filesystem::path& cwd = {},
                        int timeout_s = 120);

// Runs `ranks` copies of scrim under mpirun (oversubscribed, one OpenMP thread each).
CommandResult run_scrim_mpi(int ranks, const std::vector<std::string>& args, int timeout_s = 120);
// The same with a shell command line per rank: `script` may use $OMPI_COMM_WORLD_RANK and
// $SCRIM (the scrim executable).
CommandResult run_mpi_script(int ranks, const std::string& script, int timeout_s = 120);
// The same in one process, without a launcher (one OpenMP thread).
CommandResult run_script(const std::string& script, int timeout_s = 120);

std::string shell_quote(const std::string& s);

// An 8-bit PNG's pixels (RGB or RGBA, row 0 = top) and its size and channel count.
struct Png {
  int width = 0, height = 0, channels = 0;
  std::vector<unsigned char> pixels;
};
Png read_png(const std::filesystem::path& path);

}  // namespace scrim::testing
