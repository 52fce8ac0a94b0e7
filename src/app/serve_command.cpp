// scrim serve [VOLUME] [render options] [--port P] [--bind ADDR]: explore a volume from a web
// browser. Every rank opens one warm RenderSession; rank 0 also serves the page and its requests
// (http_server.cpp) and, whenever a new view is asked for, broadcasts it: all ranks change their
// session to it (only what the change needs) and render together, and rank 0 encodes the frame
// for the clients. The newest view wins, frames nobody took are dropped, frames while the user
// drags are half size (JPEG where libjpeg is built in); a still frame is the PNG `scrim render`
// writes for the same view. On a time series the view names a step; only its bricks are read.
//
// Security: it listens on 127.0.0.1 unless --bind says otherwise; every request needs the random
// token printed in the URL (401 without, 403 with another); requests naming another Host or
// coming from another Origin are refused (DNS rebinding, cross-site requests); a client names no
// file — only views of the data the server was started with; sizes and rates are bounded.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <memory>
#include <random>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "frame.hpp"
#include "frame_exchange.hpp"
#include "http_server.hpp"
#include "jpeg_encoding.hpp"
#include "render_flags.hpp"
#include "render_session.hpp"
#include "serve_page.hpp"
#include "served_volume.hpp"
#include "time_movie.hpp"
#include "view_request.hpp"
#include "scrim/base/error.hpp"
#include "scrim/base/strings.hpp"
#include "scrim/base/timer.hpp"
#include "scrim/comm/collective_error.hpp"
#include "scrim/composite/compositor.hpp"
#include "scrim/image/image_io.hpp"
#include "scrim/scene/presets.hpp"

namespace scrim::app {

namespace {

// Reduced frames while dragging: JPEG at this quality (libjpeg's default; trame's interactive
// frames use about the same).
constexpr int kDragJpegQuality = 75;

struct ServeFlags {
  RenderFlags render;
  TimeFlags time;  // --time: the step of a series shown first
  int port = 8765;
  std::string bind = "127.0.0.1";
  std::string url_file;  // where the URL is written too (scripts and tests wait for it)
};

std::string random_token() {
  std::random_device device;  // the kernel's entropy
  static const char digits[] = "0123456789abcdef";
  std::string t;
  for (int i = 0; i < 32; ++i) t += digits[device() % 16];
  return t;
}

bool same_token(const std::string& a, const std::string& b) {
  if (a.size() != b.size()) return false;
  unsigned char diff = 0;  // every byte compared: no timing hint
  for (std::size_t i = 0; i < a.size(); ++i) diff |= static_cast<unsigned char>(a[i] ^ b[i]);
  return diff == 0;
}

// The `scrim render` options that give the same frame as a served view (with the server's own).
nlohmann::json equivalent_options(const scene::Scene& s, const ServedVolume& volume) {
  nlohmann::json a = nlohmann::json::array({"--azimuth", precise(s.camera.azimuth), "--elevation",
                                            precise(s.camera.elevation), "--zoom", precise(s.camera.zoom), "--size",
                                            cat(s.width, "x", s.height), "--tf", s.transfer_function.preset,
                                            "--compositor", s.compositing.compositor});
  if (s.transfer_function.opacity) a.insert(a.end(), {"--opacity", *s.transfer_function.opacity});
  if (s.depth_of_field.focus_pixel)
    a.insert(a.end(), {"--dof", "--focus-pixel",
                       cat(precise((*s.depth_of_field.focus_pixel)[0]), ",", precise((*s.depth_of_field.focus_pixel)[1]))});
  for (const std::string& t : volume.time_options()) a.push_back(t);
  return a;
}

class Server {
 public:
  Server(const ServeFlags& f, RenderSession& session, ServedVolume& volume, const std::string& token)
      : flags_(f), session_(session), volume_(volume), token_(token) {}

  HttpResponse handle(const HttpRequest& q) {
    const std::string host = q.header("host");
    if (!host_allowed(host)) return {403, "text/plain", "unknown Host (scrim serve answers its own address only)\n", {}};
    if (const std::string origin = q.header("origin"); !origin.empty() && origin != "http://" + host)
      return {403, "text/plain", "requests from other origins are refused\n", {}};
    const auto token = q.query.find("token");
    if (token == q.query.end())
      return {401, "text/plain", "a token is required: open the URL that scrim serve printed\n", {}};
    if (!same_token(token->second, token_)) return {403, "text/plain", "wrong token\n", {}};
    if (q.path == "/" && q.method == "GET")
      return {200, "text/html; charset=utf-8", kServePage,
              {{"Content-Security-Policy", "default-src 'none'; script-src 'unsafe-inline'; style-src 'unsafe-inline'; "
                                           "img-src blob:; connect-src 'self'; base-uri 'none'; form-action 'none'; "
                                           "frame-ancestors 'none'"}}};
    if (q.path == "/info" && q.method == "GET") return {200, "application/json", info_, {}};
    if (q.path == "/view" && q.method == "POST") {
      try {
        (void)parse_view_request(q.body, volume_.steps());
      } catch (const Error& e) {
        return {422, "text/plain", cat(e.what(), "\n"), {}};
      }
      const uint64_t n = exchange_.submit(q.body);
      if (n == 0) return {429, "text/plain", "too many view requests; slow down\n", {}};
      return {200, "application/json", cat("{\"request\":", n, "}"), {}};
    }
    if (q.path == "/frame" && q.method == "GET") {
      uint64_t after = 0;
      if (auto a = q.query.find("after"); a != q.query.end()) {
        if (a->second.empty() || a->second.size() > 18 || a->second.find_first_not_of("0123456789") != std::string::npos)
          return {400, "text/plain", "after= takes a frame number\n", {}};
        after = std::stoull(a->second);
      }
      const std::optional<ServedFrame> frame = exchange_.frame_after(after, std::chrono::seconds(10));
      if (!frame) return {204, "text/plain", "", {}};
      return {frame->image.empty() ? 422 : 200, frame->image.empty() ? "application/json" : frame->type,
              frame->image.empty() ? frame->meta_json : frame->image,
              {{"X-Scrim-Frame", cat(frame->id)}, {"X-Scrim-Meta", frame->meta_json}}};
    }
    if (q.path == "/" || q.path == "/info" || q.path == "/view" || q.path == "/frame")
      return {405, "text/plain", "method not allowed\n", {}};
    return {404, "text/plain", "not found\n", {}};
  }

  // Every rank: renders each view rank 0 broadcasts, until the process is stopped.
  void run() {
    const comm::Communicator& world = session_.world();
    const bool display = session_.display();
    const scene::Scene base = session_.scene();
    std::unique_ptr<HttpServer> http;
    if (display) {
      nlohmann::json compositors = nlohmann::json::array();
      for (const composite::CompositorInfo& c : composite::registry())
        if (c.ordered && c.name.rfind("icet:", 0) != 0) compositors.push_back(c.name);
      nlohmann::json view = nlohmann::json::parse(view_of(base));
      if (volume_.is_series()) view["time_step"] = volume_.first_step();
      info_ = nlohmann::json{{"presets", scene::builtin_preset_names()},
                             {"compositors", compositors},
                             {"view", view},
                             {"volume", base.volume.path},
                             {"series", volume_.info()},
                             {"ranks", world.size()}}
                  .dump();
      exchange_.submit(view.dump());  // the first frame: the view the server was started with
    }
    comm::collectively(world, [&] {
      if (!display) return;
      http = std::make_unique<HttpServer>(flags_.bind, flags_.port, [this](const HttpRequest& q) { return handle(q); });
      const std::string shown = flags_.bind == "0.0.0.0" ? "127.0.0.1" : flags_.bind;
      const std::string url = cat("http://", shown, ":", http->port(), "/?token=", token_);
      port_ = http->port();
      std::printf("scrim serve: %s on %d rank%s — open %s\n", base.volume.path.c_str(), world.size(),
                  world.size() > 1 ? "s" : "", url.c_str());
      std::fflush(stdout);
      if (!flags_.url_file.empty()) {
        std::ofstream(flags_.url_file + ".part") << url << "\n";
        std::rename((flags_.url_file + ".part").c_str(), flags_.url_file.c_str());
      }
    });
    uint64_t seen = 0;
    for (;;) {
      std::string message;
      uint64_t request = 0;
      if (display) {
        while (message.empty()) {
          if (auto next = exchange_.newest_after(seen, std::chrono::milliseconds(250))) {
            std::tie(request, message) = *next;
            seen = request;
          }
        }
      }
      message = world.broadcast(message, kDisplayRank);
      render(message, request, base);
    }
  }

 private:
  bool host_allowed(const std::string& host) const {
    if (flags_.bind == "0.0.0.0") return !host.empty();  // any name: the token guards it
    for (const std::string& name : {std::string("127.0.0.1"), std::string("localhost"), flags_.bind})
      if (host == cat(name, ":", port_)) return true;
    return false;
  }

  void render(const std::string& message, uint64_t request, const scene::Scene& base) {
    const comm::Communicator& world = session_.world();
    ServedFrame frame;
    frame.request = request;
    nlohmann::json meta = {{"request", request}, {"ranks", world.size()}};
    try {
      const ViewRequest view = parse_view_request(message, volume_.steps());  // checked on rank 0 already
      const scene::Scene next = apply_view_request(base, view);
      Stopwatch clock;
      const std::vector<std::string> redone = session_.change_scene(next);
      if (std::find(redone.begin(), redone.end(), "brick") != redone.end()) volume_.session_reloaded();
      const double read_s = volume_.show(session_, view.time_step.value_or(volume_.first_step()));
      const RankRecord before = session_.record();
      const image::Image image = render_frame(session_, true);
      const RankRecord after = session_.record();
      const double render_s = world.max(after.render_s - before.render_s);
      const double composite_s = world.max(after.composite_s - before.composite_s);
      session_.forget_frames();
      if (session_.display()) {
        Stopwatch encode;
        const scene::Scene& s = session_.scene();
        const image::PngOptions png{{static_cast<float>(s.background.r), static_cast<float>(s.background.g),
                                     static_cast<float>(s.background.b), 1.0f},
                                    s.transparent, /*fast=*/true};
        // JPEG has no alpha: a --transparent server sends PNGs throughout.
        const bool jpeg = view.interacting && jpeg_available() && !s.transparent;
        frame.image = jpeg ? jpeg_bytes(image, png.background, kDragJpegQuality) : image::png_bytes(image, png);
        frame.type = jpeg ? "image/jpeg" : "image/png";
        meta.update({{"frame", exchange_frame_ + 1},
                     {"width", s.width},
                     {"height", s.height},
                     {"reduced", view.interacting},
                     {"render_s", render_s},
                     {"composite_s", composite_s},
                     {"encode_s", encode.seconds()},
                     {"format", jpeg ? "jpeg" : "png"},
                     {"bytes", frame.image.size()},
                     {"read_s", read_s},
                     {"time_step", volume_.step()},
                     {"frame_s", clock.seconds()},
                     {"compositor", session_.compositor().name()},
                     {"decision", session_.last_decision()},
                     {"args", equivalent_options(s, volume_)}});
      }
    } catch (const Error& e) {  // collective: every rank has the same message
      meta["error"] = e.what();
      meta["frame"] = exchange_frame_ + 1;
    }
    if (!session_.display()) return;
    frame.meta_json = meta.dump(-1, ' ', true);  // ASCII: it travels in a header too
    ++exchange_frame_;
    exchange_.publish(std::move(frame));
  }

  const ServeFlags& flags_;
  RenderSession& session_;
  ServedVolume& volume_;
  std::string token_;
  FrameExchange exchange_;
  std::string info_;
  int port_ = 0;
  uint64_t exchange_frame_ = 0;
};

void run_serve(ServeFlags& f) {
  const comm::Communicator world = comm::Communicator::world();
  const std::string mine = cat(f.port, "|", f.bind, "|", f.url_file);
  comm::agree(world, world.broadcast(mine, kDisplayRank) == mine
                         ? std::string()
                         : "this rank was given other parameters than rank 0 (--port, --bind or --url-file differ); "
                           "every rank must run the same command line");
  RenderFlags& r = f.render;
  comm::collectively(world, [&] {
    if (r.print_scene) throw Error("--print-scene prints a scene; scrim serve serves one: drop it");
    if (!r.timings.empty() || !r.trace.empty())
      throw Error("--timings and --trace time one command's frames; scrim serve shows each frame's times on the page");
  });
  r.output = "frame.png";  // the frames are opaque PNGs (unless --transparent)
  ServedVolume volume(r, f.time, world);  // a time series: the series' range over every step
  RenderSession session(r, world, {}, volume.take_first_source());
  session.set_quiet(true);
  if (!r.given("--compositor") && r.scene_file.empty()) {  // the page starts with auto's choice
    scene::Scene automatic = session.scene();
    automatic.compositing.compositor = "auto";
    session.change_scene(automatic);
  }
  const std::string token = world.broadcast(world.rank() == kDisplayRank ? random_token() : std::string(), kDisplayRank);
  Server server(f, session, volume, token);
  server.run();
}

}  // namespace

Action add_serve_command(CLI::App& app) {
  auto f = std::make_shared<ServeFlags>();
  CLI::App* cmd = app.add_subcommand("serve", "Explore a volume from a web browser (one rank or many under mpirun)");
  add_render_options(*cmd, f->render);
  cmd->remove_option(f->render.opts.at("--output"));  // frames go to the browser
  f->render.opts.erase("--output");
  cmd->add_option("--port", f->port, "TCP port (0: any free port)")->capture_default_str();
  cmd->add_option("--bind", f->bind, "Address to listen on (0.0.0.0: every interface; the token still guards it)")
      ->capture_default_str();
  cmd->add_option("--url-file", f->url_file, "Also write the page's URL (with its token) into this file");
  f->time.time_option = cmd->add_option("--time", f->time.time,
                                        "A time series' step shown first: its time value when the series has times, "
                                        "else its index (default: the first); the page's slider picks the others");
  return [f] { run_serve(*f); };
}

}  // namespace scrim::app
