#include "embedded_flags.hpp"

#include <CLI/CLI.hpp>

#include "scrim/base/error.hpp"
#include "scrim/base/strings.hpp"
#include "scrim/image/image_io.hpp"
#include "time_movie.hpp"

namespace scrim::app {

void parse_embedded_flags(CLI::App& cli, RenderFlags& f, const std::vector<std::string>& args, bool has_source,
                          TimeFlags* time) {
  add_render_options(cli, f);
  if (time) add_time_options(cli, *time);
  std::vector<std::string> reversed(args.rbegin(), args.rend());  // CLI11's order
  try {
    cli.parse(reversed);
  } catch (const CLI::ParseError& e) {
    throw Error(e.what());
  }
  if (has_source && !f.volume.empty())
    throw Error(cat("give the volume as an array or as a file ('", f.volume, "'), not both"));
  if (f.print_scene || f.list_presets || f.list_compositors)
    throw Error("print_scene is the command's (scrim render … --print-scene); list_presets and list_compositors have "
                "Python functions of their own: scrim.presets() and scrim.compositors()");
  if (!f.given("--output")) f.output.clear();
  else if (!image::is_image_extension(f.output))
    throw Error(cat("output '", f.output, "': unknown image extension; use .png (8-bit) or .npy (float32 RGBA)"));
}

}  // namespace scrim::app
