// `imapsim run SCENARIO`: one episode of a scenario YAML or a WOMD data file, metrics table,
// optionally its video (MP4) and frames (PNG per step).
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "apps/commands.h"
#include "agents/episode_runner.h"
#include "apps/metrics_report.h"
#include "apps/progress_bar.h"
#include "env/core/error.h"
#include "env/env.h"
#include "env/state_hash.h"
#include "render/frame_outputs.h"
#include "render/osmesa_renderer.h"
#include "render/output_path.h"

namespace imapsim::apps {

namespace {

struct RunOptions {
  std::string scenario;
  std::uint64_t seed = 0;
  bool seed_given = false;
  int steps = -1;
  std::string metrics_json;
  std::string trace_json;
  std::string video;
  std::string frames_dir;
  std::string size = "512x512";
  double view_radius_m = 40.0;
  bool whole_scene = false;
  bool ids = false;
  bool force = false;
  bool quiet = false;
};

RenderOptions render_options(const RunOptions& o) {
  RenderOptions r;
  if (std::sscanf(o.size.c_str(), "%dx%d", &r.width, &r.height) != 2)
    IMAPSIM_FAIL("--size must look like 512x512, got '", o.size, "'");
  r.view_radius_m = o.view_radius_m;
  r.camera = o.whole_scene ? CameraMode::kWholeScene : CameraMode::kFollowEgo;
  r.show_ids = o.ids;
  validate(r);
  return r;
}

int run(const RunOptions& o) {
  EnvConfig config = is_scenario_yaml(o.scenario) ? EnvConfig::from_file(o.scenario) : EnvConfig::for_data_file(o.scenario);
  if (o.steps > 0) config.episode_steps = o.steps;
  // Every output is checked before the episode runs, so no run fails at its end.
  if (!o.metrics_json.empty()) prepare_output_file(o.metrics_json, o.force);
  if (!o.trace_json.empty()) prepare_output_file(o.trace_json, o.force);
  Env env(load_scene_model(config));
  EpisodeRunner runner(env);

  std::unique_ptr<FrameOutputs> outputs;
  if (!o.video.empty() || !o.frames_dir.empty()) {
    auto renderer = std::make_unique<OsmesaRenderer>(render_options(o));
    FrameOutputOptions fo;
    if (!o.video.empty()) fo.video = o.video;
    if (!o.frames_dir.empty()) fo.frames_dir = o.frames_dir;
    fo.force = o.force;
    fo.video_options.fps = env.render_fps();
    outputs = std::make_unique<FrameOutputs>(fo, renderer->width(), renderer->height());
    env.set_renderer(std::move(renderer));
  }

  const std::uint64_t seed = o.seed_given ? o.seed : config.seed;
  ProgressBar progress("episode", config.episode_steps);
  // One line per state: its log step, the state's fingerprint and (after a step) the step
  // result's, so two runs can be compared step by step (bit-identical iff all lines agree).
  std::string trace;
  const EpisodeResult result = runner.run(seed, -1, [&](Env& e) {
    progress.update(static_cast<int>(e.history().size()) - 1);
    if (!o.trace_json.empty()) {
      const bool stepped = e.history().size() > 1;
      trace += detail::concat(trace.empty() ? "" : ",\n", "  {\"step\": ", e.state().step, ", \"state\": \"",
                              hash_hex(state_hash(e.state())), "\", \"result\": \"",
                              stepped ? hash_hex(step_result_hash(runner.last_step())) : std::string(), "\"}");
    }
    if (outputs) outputs->write(e.render(runner.overlays()));
  });
  progress.finish();
  if (outputs) outputs->close();
  if (!o.quiet) {
    print_metrics_table(std::cout, result.metrics);
    std::cout << "  wall time (s)" << std::string(21, ' ') << result.wall_s << "\n";
    if (!o.video.empty()) std::cout << "video: " << o.video << " (" << outputs->frames_written() << " frames)\n";
    if (!o.frames_dir.empty()) std::cout << "frames: " << o.frames_dir << "/\n";
  }
  if (!o.metrics_json.empty()) {
    std::ofstream out(o.metrics_json);
    out << metrics_json(result.metrics) << "\n";
    if (!out) IMAPSIM_FAIL(o.metrics_json, ": cannot write");
  }
  if (!o.trace_json.empty()) {
    std::ofstream out(o.trace_json);
    out << "[\n" << trace << "\n]\n";
    if (!out) IMAPSIM_FAIL(o.trace_json, ": cannot write");
  }
  return 0;
}

}  // namespace

Handler register_run(CLI::App& sub) {
  auto o = std::make_shared<RunOptions>();
  sub.add_option("scenario", o->scenario, "Scenario YAML (scenarios/*.yaml) or WOMD data file (all agents log-replay)")
      ->required();
  sub.add_option("--seed", o->seed, "Episode seed (default: the scenario's)")->each([o](const std::string&) { o->seed_given = true; });
  sub.add_option("--steps", o->steps, "Episode length in steps (default: the scenario's)")->check(CLI::PositiveNumber);
  sub.add_option("--metrics-json", o->metrics_json, "Write the metrics as JSON to this file");
  sub.add_option("--trace-json", o->trace_json,
                 "Write per-step fingerprints (state and step result hashes) as JSON, to compare runs bit for bit");
  sub.add_option("--video", o->video, "Write the episode as an H.264 MP4 at the simulation rate");
  sub.add_option("--frames", o->frames_dir, "Write one PNG per step into this folder");
  sub.add_option("--size", o->size, "Frame size WxH (default 512x512)");
  sub.add_option("--radius", o->view_radius_m, "Half-width of the view around the ego in metres (default 40)");
  sub.add_flag("--whole-scene", o->whole_scene, "Frame the whole scene instead of following the ego");
  sub.add_flag("--ids", o->ids, "Draw agent ids");
  sub.add_flag("--force", o->force, "Overwrite existing output files");
  sub.add_flag("--quiet", o->quiet, "Do not print the metrics table");
  return [o] { return run(*o); };
}

}  // namespace imapsim::apps
