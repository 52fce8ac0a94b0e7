#include "scrim/base/files.hpp"

#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include "scrim/base/error.hpp"

namespace scrim {

namespace fs = std::filesystem;

std::string read_text_file(const fs::path& path, const std::string& what) {
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw Error(cat("cannot open ", what, " '", path.string(), "': ", std::strerror(errno)));
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

AtomicFile::AtomicFile(fs::path path) : path_(std::move(path)) {
  if (path_.empty()) throw Error("output path is empty; give a file name such as out.png");
  fs::path dir = path_.parent_path().empty() ? fs::path(".") : path_.parent_path();
  if (!fs::is_directory(dir))
    throw Error(cat("cannot write '", path_.string(), "': directory '", dir.string(),
                    "' does not exist; create it first or choose another output path"));
  if (fs::is_directory(path_))
    throw Error(cat("cannot write '", path_.string(), "': it is a directory; give a file name"));
  std::string temp_name = ".";
  temp_name += path_.filename().string();
  temp_name += ".scrim-";
  temp_name += std::to_string(::getpid());
  temp_name += ".tmp";
  temp_ = dir / temp_name;
  file_ = std::fopen(temp_.c_str(), "wb");
  if (!file_)
    throw Error(cat("cannot write '", path_.string(), "': ", std::strerror(errno),
                    "; choose a writable output path"));
}

AtomicFile::~AtomicFile() {
  if (file_) {
    std::fclose(file_);
    std::error_code ignored;
    fs::remove(temp_, ignored);
  }
}

void AtomicFile::write(const void* data, std::size_t bytes) {
  if (bytes && std::fwrite(data, 1, bytes, file_) != bytes)
    throw Error(cat("writing '", path_.string(), "' failed: ", std::strerror(errno)));
}

void AtomicFile::commit() {
  SCRIM_CHECK(file_ != nullptr);
  bool ok = std::fflush(file_) == 0;
  ok = (std::fclose(file_) == 0) && ok;
  file_ = nullptr;
  std::error_code ec;
  if (ok) fs::rename(temp_, path_, ec);
  if (!ok || ec) {
    std::string reason = ok ? ec.message() : std::strerror(errno);
    fs::remove(temp_, ec);
    throw Error(cat("writing '", path_.string(), "' failed: ", reason));
  }
}

void refuse_overwriting_inputs(const fs::path& output, const std::vector<fs::path>& inputs) {
  std::error_code ec;
  for (const fs::path& input : inputs) {
    if (input.empty() || !fs::exists(input, ec)) continue;
    if (fs::exists(output, ec) && fs::equivalent(output, input, ec))
      throw Error(cat("output '", output.string(), "' is the input file '", input.string(),
                      "'; scrim never overwrites its inputs, choose another output path"));
  }
}

}  // namespace scrim
