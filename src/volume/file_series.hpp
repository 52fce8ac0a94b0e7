// The steps of a series of files: a printf pattern or a glob (file_series.cpp), ParaView's
// .series JSON and .pvd collections (collection_series.cpp). Internal to open_series.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace scrim::volume {

struct FileStep {
  std::filesystem::path path;
  std::optional<double> time;
};

// Whether the last component of `file` holds a printf number (%d, %04d) or a glob (*, ?).
bool is_file_pattern(const std::string& file);
// The files `pattern` matches, in numeric order; a %d pattern with a gap in its numbers is
// refused, naming the missing file. Throws Error when none matches.
std::vector<FileStep> match_file_pattern(const std::string& pattern);

// The names among `names` that `pattern` matches, sorted and gap-checked as match_file_pattern
// does; `where` says where they were looked for (messages).
std::vector<std::string> match_names(const std::string& pattern, const std::vector<std::string>& names,
                                     const std::string& where);

bool is_collection(const std::string& file);  // .series or .pvd
// A collection's steps in time order, their paths relative to the collection's folder; each
// must exist.
std::vector<FileStep> read_collection(const std::filesystem::path& file);

}  // namespace scrim::volume
