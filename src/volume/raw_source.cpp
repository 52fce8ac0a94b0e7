// Headerless raw volumes: VOLUME.raw --dims X,Y,Z --type T [--endian little|big]
// [--spacing sx,sy,sz] [--header-skip BYTES], and the same gzip-compressed (.raw.gz).
#include "data_layout.hpp"
#include "scrim/base/strings.hpp"
#include "volume_sources.hpp"

namespace scrim::volume {

namespace {

class RawSource final : public VolumeSource {
 public:
  RawSource(const std::filesystem::path& path, const RawOptions& o) {
    std::string name = path.string();
    if (!o.dims || !o.type)
      throw Error(cat("raw volume '", name, "' has no header: give its size and voxel type, e.g. ",
                      "--dims 256,256,128 --type uint8"));
    if (o.endian != "little" && o.endian != "big")
      throw Error(cat("--endian '", o.endian, "' must be little or big"));
    if (o.header_skip < 0) throw Error(cat("--header-skip ", o.header_skip, " must not be negative"));
    Grid grid{*o.dims, o.spacing, o.origin};
    validate(grid, name);
    layout_.files = {path};
    layout_.encoding = ends_with_gz(name) ? Encoding::Gzip : Encoding::Raw;
    layout_.endian = o.endian == "big" ? std::endian::big : std::endian::little;
    layout_.type = *o.type;
    layout_.dims = grid.dims;
    layout_.elements_per_file = grid.voxel_count();
    layout_.byte_skip = o.header_skip;
    layout_.source = name;
    layout_.byte_skip_name = "--header-skip";
    info_ = {grid, *o.type, name, "raw"};
    check_layout(layout_);
  }
  const VolumeInfo& info() const override { return info_; }
  Volume read_region(const Box3i& box) const override {
    return read_layout_region(layout_, info_.grid, intersect(box, info_.grid.index_box()));
  }
  std::vector<std::filesystem::path> files() const override { return layout_.files; }

 private:
  static bool ends_with_gz(const std::string& name) {
    return name.size() > 3 && to_lower(name.substr(name.size() - 3)) == ".gz";
  }
  DataLayout layout_;
  VolumeInfo info_;
};

}  // namespace

std::unique_ptr<VolumeSource> open_raw(const std::filesystem::path& path, const RawOptions& options) {
  return std::make_unique<RawSource>(path, options);
}

}  // namespace scrim::volume
