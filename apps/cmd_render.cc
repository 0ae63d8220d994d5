// `imapsim render FILE --png out.png`: a top-down snapshot of a data file's scene at one step
// (its current step by default), every agent as logged.
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>

#include "apps/commands.h"
#include "env/core/error.h"
#include "env/draw/scene_drawing.h"
#include "env/io/scenario_loader.h"
#include "render/osmesa_renderer.h"
#include "render/output_path.h"
#include "render/png_io.h"

namespace imapsim::apps {

namespace {

struct RenderCliOptions {
  std::string file;
  std::string png;
  int step = -1;
  std::string size = "1024x1024";
  bool ids = false;
  bool whole_scene = false;
  double radius_m = 50.0;
  double future_s = 0.0;
  bool force = false;
};

// "WxH" -> (W, H); Error naming the text otherwise.
std::pair<int, int> parse_size(const std::string& text) {
  int w = 0, h = 0;
  char x = 0, extra = 0;
  if (std::sscanf(text.c_str(), "%d%c%d%c", &w, &x, &h, &extra) != 3 || (x != 'x' && x != 'X'))
    IMAPSIM_FAIL("--size '", text, "': expected WIDTHxHEIGHT, e.g. 1024x768");
  return {w, h};
}

int run_render(const RenderCliOptions& o) {
  const auto [width, height] = parse_size(o.size);
  RenderOptions ro;
  ro.width = width;
  ro.height = height;
  ro.show_ids = o.ids;
  ro.camera = o.whole_scene ? CameraMode::kWholeScene : CameraMode::kFollowEgo;
  ro.view_radius_m = o.radius_m;
  ro.msaa_samples = 4;  // one still: smooth box edges are worth the extra milliseconds
  validate(ro);  // before loading: a bad option should not cost a file read
  if (o.future_s < 0.0) IMAPSIM_FAIL("--future ", o.future_s, " must not be negative");
  prepare_output_file(o.png, o.force);

  const Scenario scenario = load_scenario(o.file);
  const int step = o.step >= 0 ? o.step : scenario.current_step;
  SceneDrawing scene = describe_log_step(scenario, step);
  if (o.future_s > 0.0) {
    const int n = static_cast<int>(o.future_s / scenario.dt_s + 0.5) + 1;
    for (int i = 0; i < static_cast<int>(scenario.tracks.size()); ++i)
      if (scenario.tracks[i].valid_at(step)) {
        TrajectoryOverlay gt = log_future_overlay(scenario, i, step, n);
        if (gt.points_m.size() >= 2 && (gt.points_m.back() - gt.points_m.front()).norm() > 1.0)
          scene.overlays.push_back(std::move(gt));
      }
  }
  OsmesaRenderer renderer(ro);
  write_png(o.png, renderer.render(scene));
  std::cout << o.png << ": " << scenario.name << " step " << step << ", " << scene.agents.size()
            << " agents, " << width << "x" << height << "\n";
  return 0;
}

}  // namespace

Handler register_render(CLI::App& sub) {
  auto o = std::make_shared<RenderCliOptions>();
  sub.add_option("file", o->file, "Scene data file (WOMD JSON, plain or .gz; any format the loader knows)")->required();
  sub.add_option("--png", o->png, "Output PNG file")->required();
  sub.add_option("--step", o->step, "Log step to draw (default: the file's current step)")->check(CLI::NonNegativeNumber);
  sub.add_option("--size", o->size, "Image size WIDTHxHEIGHT")->capture_default_str();
  sub.add_option("--radius", o->radius_m, "Metres from the ego to the nearer image edge")->capture_default_str();
  sub.add_option("--future", o->future_s, "Also draw each moving agent's logged future over this many seconds (dashed)");
  sub.add_flag("--ids", o->ids, "Label agents with their track ids");
  sub.add_flag("--whole-scene", o->whole_scene, "Frame the whole scene instead of following the ego");
  sub.add_flag("--force", o->force, "Overwrite an existing output file");
  return [o] { return run_render(*o); };
}

}  // namespace imapsim::apps
