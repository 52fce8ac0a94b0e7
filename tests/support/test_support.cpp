#include "test_support.hpp"

#include <png.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <random>
#include <sstream>
#include <stdexcept>
#include <sys/wait.h>

namespace scrim::testing {

namespace fs = std::filesystem;

fs::path data_path(std::string_view relative) { return fs::path(SCRIM_DATA_DIR) / relative; }

TempDir::TempDir() {
  std::random_device rd;
  for (int attempt = 0; attempt < 100; ++attempt) {
    std::string name = "scrim-test-";
    name += std::to_string(::getpid());
    name += '-';
    name += std::to_string(rd());
    fs::path p = fs::temp_directory_path() / name;
    if (fs::create_directory(p)) {
      path_ = p;
      return;
    }
  }
  throw std::runtime_error("cannot create a temporary directory");
}

TempDir::~TempDir() {
  std::error_code ec;
  fs::remove_all(path_, ec);
}

void write_file(const fs::path& path, std::string_view bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!out) throw std::runtime_error("cannot write " + path.string());
}

std::string read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

namespace {

CommandResult run_shell(const std::string& command) {
  CommandResult result;
  FILE* pipe = ::popen((command + " 2>&1").c_str(), "r");
  if (!pipe) throw std::runtime_error("popen failed");
  std::array<char, 4096> buf;
  std::size_t n;
  while ((n = std::fread(buf.data(), 1, buf.size(), pipe)) > 0) result.output.append(buf.data(), n);
  int status = ::pclose(pipe);
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

// Open MPI's session directory under a base of this test process's own: mpiruns that start and
// end side by side (ctest -j) under one shared base race to create and remove it, and the loser
// fails with "A call to mkdir was unable to create the desired directory ... File exists".
const std::string& session_base() {
  static const TempDir base;
  static const std::string path = base.path().string();
  return path;
}

std::string mpirun(int ranks, int timeout_s) {
  return "OMP_NUM_THREADS=1 OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_orte_tmpdir_base=" +
         shell_quote(session_base()) + " timeout " + std::to_string(timeout_s) + " " + shell_quote(SCRIM_MPIEXEC) +
         " --oversubscribe --bind-to none -np " + std::to_string(ranks) + " ";
}

}  // namespace

CommandResult run_scrim_mpi(int ranks, const std::vector<std::string>& args, int timeout_s) {
  std::string cmd = mpirun(ranks, timeout_s) + shell_quote(SCRIM_BINARY);
  for (const std::string& a : args) {
    cmd += ' ';
    cmd += shell_quote(a);
  }
  return run_shell(cmd);
}

CommandResult run_mpi_script(int ranks, const std::string& script, int timeout_s) {
  return run_shell("SCRIM=" + shell_quote(SCRIM_BINARY) + " " + mpirun(ranks, timeout_s) + "sh -c " +
                   shell_quote(script));
}

CommandResult run_script(const std::string& script, int timeout_s) {
  return run_shell("SCRIM=" + shell_quote(SCRIM_BINARY) + " OMP_NUM_THREADS=1 timeout " + std::to_string(timeout_s) +
                   " sh -c " + shell_quote(script));
}

CommandResult run_scrim(const std::vector<std::string>& args, const fs::path& cwd, int timeout_s) {
  std::string cmd;
  if (!cwd.empty()) cmd += "cd " + shell_quote(cwd.string()) + " && ";
  cmd += "timeout " + std::to_string(timeout_s) + " " + shell_quote(SCRIM_BINARY);
  for (const std::string& a : args) {
    cmd += ' ';
    cmd += shell_quote(a);
  }
  return run_shell(cmd);
}

Png read_png(const fs::path& path) {
  Png out;
  FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) throw std::runtime_error("cannot open " + path.string());
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  png_init_io(png, f);
  png_read_info(png, info);
  out.width = static_cast<int>(png_get_image_width(png, info));
  out.height = static_cast<int>(png_get_image_height(png, info));
  out.channels = png_get_channels(png, info);
  out.pixels.resize(static_cast<std::size_t>(out.width) * out.height * out.channels);
  for (int y = 0; y < out.height; ++y)
    png_read_row(png, out.pixels.data() + static_cast<std::size_t>(y) * out.width * out.channels, nullptr);
  png_destroy_read_struct(&png, &info, nullptr);
  std::fclose(f);
  return out;
}

}  // namespace scrim::testing
