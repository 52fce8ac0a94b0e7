// scrim.Session for the Python module (and any program that embeds scrim): a render session
// that stays loaded — set up, decomposed and classified once from `scrim render`'s options, then
// rendered again after each change of options, re-doing only what the change needs (see
// RenderSession::change_scene). Every call is collective over the communicator: every rank
// holds its session and makes the same calls in the same order.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "scrim/app/embedded_render.hpp"
#include "scrim/comm/communicator.hpp"
#include "scrim/image/image.hpp"
#include "scrim/volume/volume_series.hpp"
#include "scrim/volume/volume_source.hpp"

namespace scrim::app {

class RenderSession;

class EmbeddedSession {
 public:
  // `world` must outlive the session. --output, --timings and --trace are refused (a session
  // hands its frames back; write them from the array).
  EmbeddedSession(const EmbeddedOptions& options, std::unique_ptr<volume::VolumeSource> source,
                  const comm::Communicator& world);
  ~EmbeddedSession();

  // The whole option list from now on (the volume's name first when it is a file, as opened).
  // Returns what was set up again ("camera", "classification", "caster", ...; "time step" when
  // --time names another step of a time series, whose brick is then read: RenderSession's
  // replace_volume, the transfer function staying on the series' range).
  std::vector<std::string> configure(const std::vector<std::string>& args);
  // The frame on rank 0 (an empty image elsewhere), as scrim.render with the same options gives it.
  image::Image render();
  // New voxels on the same grid (update(piece)); a ScatteredVolume is redistributed again.
  void replace_volume(std::unique_ptr<volume::VolumeSource> source);

 private:
  const comm::Communicator& world_;
  bool verbose_ = false;
  bool from_array_ = false;
  std::unique_ptr<RenderSession> session_;
  std::unique_ptr<volume::VolumeSeries> series_;  // a time series the session steps through
  std::pair<double, double> series_range_{0, 0};
  int64_t step_ = 0;         // the step the session holds
  int64_t opened_step_ = 0;  // the step of its source: what a re-read of its brick reads
};

}  // namespace scrim::app
