#include "scrim/app/embedded_render.hpp"

#include <CLI/CLI.hpp>

#include <algorithm>

#include "frame.hpp"
#include "render_flags.hpp"
#include "render_session.hpp"
#include "scrim/base/error.hpp"
#include "scrim/base/strings.hpp"
#include "scrim/base/timer.hpp"
#include "scrim/comm/collective_error.hpp"
#include "scrim/image/image_io.hpp"
#include "time_movie.hpp"  // time series

namespace scrim::app {

image::Image render_embedded(const EmbeddedOptions& options, std::unique_ptr<volume::VolumeSource> source,
                             const comm::Communicator& world) {
  Stopwatch total;
  RenderFlags f;
  CLI::App cli{"scrim.render", "scrim.render"};
  add_render_options(cli, f);
  TimeFlags time;  // scrim.render(SERIES, time=T): one step of a time series (time_movie.hpp)
  add_time_options(cli, time);
  comm::collectively(world, [&] {
    std::vector<std::string> reversed(options.args.rbegin(), options.args.rend());  // CLI11's order
    try {
      cli.parse(reversed);
    } catch (const CLI::ParseError& e) {
      throw Error(e.what());
    }
    if (source && !f.volume.empty())
      throw Error(cat("give the volume as an array or as a file ('", f.volume, "'), not both"));
    if (f.print_scene || f.list_presets || f.list_compositors)
      throw Error("print_scene is the command's (scrim render … --print-scene); list_presets and list_compositors have "
                  "Python functions of their own: scrim.presets() and scrim.compositors()");
    // No --output: nothing written, alpha kept (as `scrim render -o FILE.npy` gives it).
    if (!f.given("--output")) f.output.clear();
    else if (!image::is_image_extension(f.output))
      throw Error(cat("output '", f.output, "': unknown image extension; use .png (8-bit) or .npy (float32 RGBA)"));
  });
  if (!source && renders_series(f, time)) {  // a time series: its step, over the series' range
    SeriesChoice choice = choose_series(f, time, world);
    comm::collectively(world, [&] {
      if (choice.movie) throw Error("times= renders a movie: use `scrim render SERIES --times A:B -o DIR|FILE.mp4`");
      source = choice.series->open_step(choice.steps.front());
    });
  }
  RenderSession session(f, world, {{"output", f.output}, {"--timings", f.timings}, {"--trace", f.trace}}, std::move(source));
  session.set_quiet(!options.verbose);
  Stopwatch frame_clock;
  image::Image image = render_frame(session, !options.verbose);
  session.record().frame_s = frame_clock.seconds();
  if (!f.output.empty()) session.write(f.output, image);
  session.report(f, f.output.empty() ? std::string("an array") : f.output, total.seconds());
  return image;
}

}  // namespace scrim::app
