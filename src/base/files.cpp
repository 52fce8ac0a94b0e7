#include "scrim/base/files.hpp"

#include <fcntl.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <fstream>
#include <sstream>

#include "scrim/base/error.hpp"

namespace scrim {

namespace fs = std::filesystem;

namespace {

// The temporaries that a signal must remove: fixed slots of plain bytes, so that the handler
// reads them without allocating or locking (async-signal-safe).
constexpr int kSlots = 256;
constexpr std::size_t kPathBytes = 4096;
struct Slot {
  std::atomic<int> state{0};  // 0 free, 1 being filled, 2 registered
  bool directory = false;
  char path[kPathBytes];
};
Slot g_slots[kSlots];

int register_temporary(const fs::path& path, bool directory) {
  const std::string& s = path.native();
  if (s.size() >= kPathBytes) return -1;  // not removed by a signal; still by the destructor
  for (int i = 0; i < kSlots; ++i) {
    int expected = 0;
    if (!g_slots[i].state.compare_exchange_strong(expected, 1)) continue;
    std::memcpy(g_slots[i].path, s.c_str(), s.size() + 1);
    g_slots[i].directory = directory;
    g_slots[i].state.store(2);
    return i;
  }
  return -1;
}

void unregister_temporary(int slot) {
  if (slot >= 0) g_slots[slot].state.store(0);
}

// A directory and the files in it, with system calls only (getdents64: no allocation).
void remove_directory_now(const char* path) {
  const int fd = ::open(path, O_RDONLY | O_DIRECTORY);
  if (fd >= 0) {
    alignas(8) char buf[8192];
    for (;;) {
      const long n = ::syscall(SYS_getdents64, fd, buf, sizeof buf);
      if (n <= 0) break;
      for (long at = 0; at < n;) {
        // struct linux_dirent64: d_ino (8), d_off (8), d_reclen (2), d_type (1), d_name.
        unsigned short reclen;
        std::memcpy(&reclen, buf + at + 16, sizeof reclen);
        const char* name = buf + at + 19;
        if (std::strcmp(name, ".") != 0 && std::strcmp(name, "..") != 0) ::unlinkat(fd, name, 0);
        at += reclen;
      }
    }
    ::close(fd);
  }
  ::rmdir(path);
}

extern "C" void remove_temporaries_and_end(int sig) {
  for (Slot& s : g_slots)
    if (s.state.load() == 2) {
      if (s.directory) remove_directory_now(s.path);
      else ::unlink(s.path);
    }
  // SA_RESETHAND restored the default action: the process ends as the signal would end it.
  ::raise(sig);
}

std::string flag_of(const std::string& option) { return option.rfind('-', 0) == 0 ? option : "--" + option; }

bool same_file(const fs::path& a, const fs::path& b) {
  std::error_code ec;
  if (fs::exists(a, ec) && fs::exists(b, ec)) return fs::equivalent(a, b, ec);
  const fs::path ca = fs::weakly_canonical(a, ec), cb = fs::weakly_canonical(b, ec);
  return !ec && ca == cb;
}

}  // namespace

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
  check_outputs({{"output", path_}}, {});
  fs::path dir = path_.parent_path().empty() ? fs::path(".") : path_.parent_path();
  std::string temp_name = ".";
  temp_name += path_.filename().string();
  temp_name += ".scrim-";
  temp_name += std::to_string(::getpid());
  temp_name += ".tmp";
  temp_ = dir / temp_name;
  slot_ = register_temporary(temp_, false);
  file_ = std::fopen(temp_.c_str(), "wb");
  if (!file_) {
    const int error = errno;
    unregister_temporary(slot_);
    throw Error(cat("cannot write '", path_.string(), "': ", std::strerror(error), "; choose a writable output path"));
  }
}

AtomicFile::~AtomicFile() {
  if (file_) std::fclose(file_);
  if (pending_) {
    std::error_code ignored;
    fs::remove(temp_, ignored);
  }
  unregister_temporary(slot_);
}

void AtomicFile::write(const void* data, std::size_t bytes) {
  SCRIM_CHECK(file_ != nullptr);
  if (bytes && std::fwrite(data, 1, bytes, file_) != bytes)
    throw Error(cat("writing '", path_.string(), "' failed: ", std::strerror(errno)));
}

void AtomicFile::close() {
  if (!file_) return;
  bool ok = std::fflush(file_) == 0;
  ok = (std::fclose(file_) == 0) && ok;
  const int error = errno;
  file_ = nullptr;
  if (!ok) throw Error(cat("writing '", path_.string(), "' failed: ", std::strerror(error)));
}

void AtomicFile::commit() {
  SCRIM_CHECK(pending_);
  close();
  std::error_code ec;
  fs::rename(temp_, path_, ec);
  if (ec) throw Error(cat("writing '", path_.string(), "' failed: ", ec.message()));
  pending_ = false;
  unregister_temporary(slot_);
  slot_ = -1;
}

ScratchDirectory::ScratchDirectory(fs::path path) : path_(std::move(path)), slot_(register_temporary(path_, true)) {}

ScratchDirectory::~ScratchDirectory() {
  std::error_code ignored;
  if (!keep_) fs::remove_all(path_, ignored);
  unregister_temporary(slot_);
}

void ScratchDirectory::keep() {
  keep_ = true;
  unregister_temporary(slot_);
  slot_ = -1;
}

void remove_temporaries_on_signals() {
  struct sigaction action {};
  action.sa_handler = remove_temporaries_and_end;
  action.sa_flags = SA_RESETHAND;
  sigemptyset(&action.sa_mask);
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) {
    struct sigaction old {};
    // A signal the parent set to be ignored (nohup's SIGHUP) stays ignored.
    if (::sigaction(sig, nullptr, &old) == 0 && old.sa_handler == SIG_IGN) continue;
    ::sigaction(sig, &action, nullptr);
  }
  std::signal(SIGXFSZ, SIG_IGN);  // writes past `ulimit -f` then fail with EFBIG, and are reported
}

void check_outputs(const std::vector<NamedPath>& outputs, const std::vector<fs::path>& inputs) {
  std::vector<const NamedPath*> checked;
  for (const NamedPath& out : outputs) {
    if (out.path.empty()) continue;
    const std::string name = out.path.string();
    const fs::path dir = out.path.parent_path().empty() ? fs::path(".") : out.path.parent_path();
    std::error_code ec;
    const fs::file_status dir_status = fs::status(dir, ec);
    if (!fs::exists(dir_status))
      throw Error(cat("cannot write '", name, "': directory '", dir.string(),
                      "' does not exist; create it first or choose another output path"));
    if (!fs::is_directory(dir_status))
      throw Error(cat("cannot write '", name, "': '", dir.string(), "' is a file, not a directory; choose another output path"));
    const fs::file_status status = fs::status(out.path, ec);
    if (fs::is_directory(status)) throw Error(cat("cannot write '", name, "': it is a directory; give a file name"));
    // The finished file is renamed into place: over a device or a FIFO (-o /dev/null as root)
    // that would replace the device itself.
    if (fs::exists(status) && !fs::is_regular_file(status))
      throw Error(cat("cannot write '", name, "': it exists and is not a regular file (a device, FIFO or socket), which ",
                      "scrim would replace; give the name of a file"));
    if (::access(dir.c_str(), W_OK | X_OK) != 0)
      throw Error(cat("cannot write '", name, "': directory '", dir.string(), "': ", std::strerror(errno),
                      "; choose a writable output path"));
    refuse_overwriting_inputs(out.path, inputs, out.option);
    for (const NamedPath* earlier : checked)
      if (same_file(earlier->path, out.path))
        throw Error(cat(flag_of(out.option), " and ", flag_of(earlier->option), " name the same file; choose two different paths"));
    checked.push_back(&out);
  }
}

void refuse_overwriting_inputs(const fs::path& output, const std::vector<fs::path>& inputs, const std::string& option) {
  std::error_code ec;
  for (const fs::path& input : inputs) {
    if (input.empty() || !fs::exists(input, ec)) continue;
    if (fs::exists(output, ec) && fs::equivalent(output, input, ec))
      throw Error(cat(option, " '", output.string(), "' is the input file '", input.string(),
                      "'; scrim never overwrites its inputs, choose another output path"));
  }
}

}  // namespace scrim
