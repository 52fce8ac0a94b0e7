#include "scrim/app/embedded_render.hpp"

#include <CLI/CLI.hpp>

#include <algorithm>

#include "embedded_flags.hpp"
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
  TimeFlags time;  // scrim.render(SERIES, time=T): one step of a time series (time_movie.hpp)
  comm::collectively(world, [&] { parse_embedded_flags(cli, f, options.args, source != nullptr, &time); });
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
