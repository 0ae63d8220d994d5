// The `imapsim._core` extension: the C++ engine as the pure-Python package (python/imapsim) uses
// it. Agent names are the decimal track ids as strings (PettingZoo's convention: names are str).
// imapsim::Error becomes ValueError with the C++ message (file, field, agent); unknown agent
// names are KeyError; broken contracts (bugs) are RuntimeError.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <charconv>
#include <chrono>
#include <optional>
#include <string>

#include "agents/imap/imap_registration.h"
#include "agents/registry.h"
#include "apps/metrics_report.h"
#include "env/core/error.h"
#include "planners/planner_registration.h"
#include "python/src/batched_envs.h"
#include "python/src/driven_env.h"
#include "python/src/scenario_config.h"
#include "render/mp4_writer.h"
#include "render/output_path.h"

namespace py = pybind11;
using namespace imapsim;
using namespace imapsim::python;

namespace {

py::str name_of(AgentId id) { return py::str(std::to_string(id)); }

// Every agent shares one observation and one action space (Env::observation_space).
AgentId ego_id(const DrivenEnv& e) { return e.env().scenario().tracks[e.env().ego_index()].id; }

AgentId id_of(const py::handle& key) {
  const std::string name = py::cast<std::string>(py::str(key));
  AgentId id = 0;
  const auto [end, ec] = std::from_chars(name.data(), name.data() + name.size(), id);
  if (ec != std::errc{} || end != name.data() + name.size())
    throw py::key_error("unknown agent '" + name + "' (agent names are track ids, e.g. '" + "1523')");
  return id;
}

template <typename T>
py::array_t<T> to_array(const std::vector<T>& v) {
  py::array_t<T> out(static_cast<py::ssize_t>(v.size()));
  std::copy(v.begin(), v.end(), out.mutable_data());
  return out;
}

py::array_t<float> box_bound(const BoxSpace& box, bool high) { return to_array(high ? box.high : box.low); }

py::dict info_dict(const AgentInfo& info) {
  py::dict d;
  d["step"] = info.step;
  d["action_clipped"] = info.action_clipped;
  d["applied_action"] = py::make_tuple(info.applied_action.accel_mps2, info.applied_action.yaw_rate_radps);
  d["collided"] = info.collided;
  d["offroad"] = info.offroad;
  py::list with;
  for (AgentId id : info.collided_with) with.append(name_of(id));
  d["collided_with"] = with;
  d["end_reason"] = info.end_reason;
  for (const auto& [k, v] : info.extra) d[py::str(k)] = v;
  return d;
}

// The entries of `m` for `ids` (the env's controlled agents), converted by `convert`.
template <typename T, typename Convert>
py::dict dict_of(const AgentMap<T>& m, const std::vector<AgentId>& ids, Convert convert) {
  py::dict d;
  for (AgentId id : ids)
    if (auto it = m.find(id); it != m.end()) d[name_of(id)] = convert(it->second);
  return d;
}

py::dict obs_dict(const AgentMap<Observation>& m, const std::vector<AgentId>& ids) {
  return dict_of(m, ids, [](const Observation& o) { return to_array(o); });
}

template <typename T>
py::dict value_dict(const AgentMap<T>& m, const std::vector<AgentId>& ids) {
  return dict_of(m, ids, [](const T& v) { return py::cast(v); });
}

py::dict infos_dict(const AgentMap<AgentInfo>& m, const std::vector<AgentId>& ids) {
  return dict_of(m, ids, [](const AgentInfo& info) { return info_dict(info); });
}

ControlSpec control_spec(const std::string& mode, const std::vector<py::object>& names) {
  ControlSpec c;
  if (mode == "all") {
    c.mode = ControlMode::kAll;
  } else if (mode == "ego") {
    c.mode = ControlMode::kEgo;
  } else if (mode == "ids") {
    c.mode = ControlMode::kIds;
    for (const auto& n : names) c.ids.push_back(id_of(n));
  } else {
    throw py::value_error("controlled must be 'all', 'ego' or a list of agent names, got '" + mode + "'");
  }
  return c;
}

std::optional<RenderOptions> render_options(const py::object& spec) {
  if (spec.is_none()) return std::nullopt;
  const py::dict d = spec.cast<py::dict>();
  RenderOptions r;
  for (const auto& [key, value] : d) {
    const std::string k = py::cast<std::string>(key);
    if (k == "width") r.width = value.cast<int>();
    else if (k == "height") r.height = value.cast<int>();
    else if (k == "view_radius_m") r.view_radius_m = value.cast<double>();
    else if (k == "whole_scene") r.camera = value.cast<bool>() ? CameraMode::kWholeScene : CameraMode::kFollowEgo;
    else if (k == "rotate_with_ego") r.rotate_with_ego = value.cast<bool>();
    else if (k == "show_ids") r.show_ids = value.cast<bool>();
    else if (k == "show_legend") r.show_legend = value.cast<bool>();
    else throw py::value_error("render_options: unknown key '" + k +
                               "' (known: width, height, view_radius_m, whole_scene, rotate_with_ego, show_ids, show_legend)");
  }
  validate(r);
  return r;
}

AgentMap<Action> actions_of(DrivenEnv& env, const py::dict& actions) {
  const std::vector<AgentId> live = env.agents();
  AgentMap<Action> out;
  for (const auto& [key, value] : actions) {
    const AgentId id = id_of(key);
    if (!std::binary_search(live.begin(), live.end(), id)) {
      const auto& possible = env.possible_agents();
      throw py::key_error("step: agent '" + std::to_string(id) + "' is " +
                          (std::binary_search(possible.begin(), possible.end(), id)
                               ? "done (it terminated or was truncated)"
                               : "not one of this env's agents"));
    }
    py::array_t<double, py::array::c_style | py::array::forcecast> a;
    try {
      a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(value);
    } catch (const py::error_already_set&) {
    }
    if (!a || a.size() != 2)
      throw py::value_error("step: agent '" + std::to_string(id) +
                            "': an action is 2 numbers (acceleration m/s^2, yaw rate rad/s)");
    out[id] = Action{a.data()[0], a.data()[1]};
  }
  return out;
}

py::array_t<std::uint8_t> image_array(const RgbImage& img) {
  py::array_t<std::uint8_t> out({img.height, img.width, 3});
  std::copy(img.rgb.begin(), img.rgb.end(), out.mutable_data());
  return out;
}

// A numpy view of a BatchedEnvs buffer, kept alive by the Python object that owns it.
template <typename T>
py::array_t<T> view(T* data, std::vector<py::ssize_t> shape, const py::object& owner) {
  return py::array_t<T>(shape, data, owner);
}

}  // namespace

PYBIND11_MODULE(_core, m) {
  m.doc() = "imapsim engine bindings (use the imapsim package, not this module)";
  imap::register_imap_controller();
  planners::register_planner_controllers();

  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const Error& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const ContractError& e) {
      PyErr_SetString(PyExc_RuntimeError, e.what());
    }
  });

  m.def("known_controllers", &known_controllers);
  m.def("data_root", [] { return data_root().string(); });
  // The checkout the extension was built from: its scenarios/ are the shipped scenarios.
  m.def("source_dir", [] { return std::string(IMAPSIM_SOURCE_DIR); });

  py::class_<EnvConfig>(m, "Config")
      .def_readonly("name", &EnvConfig::name)
      .def_readonly("scene", &EnvConfig::scene)
      .def_readonly("start_step", &EnvConfig::start_step)
      .def_readonly("episode_steps", &EnvConfig::episode_steps)
      .def_readonly("seed", &EnvConfig::seed)
      .def_property_readonly("dt_s", [](const EnvConfig& c) { return c.dynamics.dt_s; });
  m.def("load_config", &load_config, py::arg("scenario"), py::arg("overrides_json") = "");

  py::class_<DrivenEnv>(m, "DrivenEnv")
      .def(py::init([](const EnvConfig& config, const std::string& mode, const std::vector<py::object>& names,
                       const py::object& render) {
             return std::make_unique<DrivenEnv>(config, nullptr, control_spec(mode, names), render_options(render));
           }),
           py::arg("config"), py::arg("mode"), py::arg("names"), py::arg("render_options"))
      .def_property_readonly("possible_agents",
                             [](const DrivenEnv& e) {
                               py::list l;
                               for (AgentId id : e.possible_agents()) l.append(name_of(id));
                               return l;
                             })
      .def_property_readonly("agents",
                             [](const DrivenEnv& e) {
                               py::list l;
                               for (AgentId id : e.agents()) l.append(name_of(id));
                               return l;
                             })
      .def_property_readonly("obs_dim", &DrivenEnv::obs_dim)
      .def_property_readonly("observation_low", [](const DrivenEnv& e) { return box_bound(e.env().observation_space(ego_id(e)), false); })
      .def_property_readonly("observation_high", [](const DrivenEnv& e) { return box_bound(e.env().observation_space(ego_id(e)), true); })
      .def_property_readonly("action_low", [](const DrivenEnv& e) { return box_bound(e.env().action_space(ego_id(e)), false); })
      .def_property_readonly("action_high", [](const DrivenEnv& e) { return box_bound(e.env().action_space(ego_id(e)), true); })
      .def_property_readonly("render_fps", [](const DrivenEnv& e) { return e.env().render_fps(); })
      .def_property_readonly("ego", [](const DrivenEnv& e) { return name_of(e.env().scenario().tracks[e.env().ego_index()].id); })
      .def_property_readonly("episode_seed", &DrivenEnv::episode_seed)
      .def_property_readonly("done", &DrivenEnv::done)
      .def_property_readonly("roles",
                             [](const DrivenEnv& e) {
                               py::dict d;
                               const auto& tracks = e.env().scenario().tracks;
                               for (std::size_t i = 0; i < tracks.size(); ++i)
                                 d[name_of(tracks[i].id)] = e.env().assignment()[i].name;
                               return d;
                             })
      .def("reset",
           [](DrivenEnv& e, std::optional<std::uint64_t> seed, double initial_position_noise_m) {
             ResetOptions options;
             options.initial_position_noise_m = initial_position_noise_m;
             const ResetResult r = e.reset(seed, options);
             const auto& ids = e.possible_agents();
             return py::make_tuple(obs_dict(r.observations, ids), infos_dict(r.infos, ids));
           },
           py::arg("seed") = py::none(), py::arg("initial_position_noise_m") = 0.0)
      .def("step",
           [](DrivenEnv& e, const py::dict& actions) {
             const AgentMap<Action> a = actions_of(e, actions);
             const StepResult* r = nullptr;
             {
               py::gil_scoped_release release;
               r = &e.step(a);
             }
             const auto& ids = e.possible_agents();
             return py::make_tuple(obs_dict(r->observations, ids), value_dict(r->rewards, ids),
                                   value_dict(r->terminated, ids), value_dict(r->truncated, ids),
                                   infos_dict(r->infos, ids));
           })
      .def("render", [](DrivenEnv& e) { return image_array(e.render()); })
      .def("metrics_json", [](DrivenEnv& e) { return apps::metrics_json(e.env().metrics(), -1); })
      .def("returns", [](DrivenEnv& e) { return value_dict(e.runner().returns(), e.possible_agents()); })
      .def("state",
           [](const DrivenEnv& e) {
             // Every track now: x, y, cos, sin, speed (scene frame), present flag.
             const EnvState& s = e.env().state();
             py::array_t<double> out({static_cast<py::ssize_t>(s.agents.size()), py::ssize_t{6}});
             auto w = out.mutable_unchecked<2>();
             for (std::size_t i = 0; i < s.agents.size(); ++i) {
               const AgentState& a = s.agents[i];
               w(i, 0) = a.x_m, w(i, 1) = a.y_m, w(i, 2) = a.cos_heading, w(i, 3) = a.sin_heading;
               w(i, 4) = a.speed_mps, w(i, 5) = s.present[i];
             }
             return out;
           })
      .def("close", [](DrivenEnv& e) { e.env().close(); });

  py::class_<BatchedEnvs>(m, "BatchedEnvs")
      .def(py::init([](const std::vector<EnvConfig>& configs, const std::string& mode,
                       const std::vector<py::object>& names, int threads) {
             const ControlSpec control = control_spec(mode, names);
             py::gil_scoped_release release;
             return std::make_unique<BatchedEnvs>(configs, control, threads);
           }),
           py::arg("configs"), py::arg("mode"), py::arg("names"), py::arg("threads"))
      .def_property_readonly("num_envs", &BatchedEnvs::num_envs)
      .def_property_readonly("max_agents", &BatchedEnvs::max_agents)
      .def_property_readonly("num_scene_models", &BatchedEnvs::num_scene_models)
      .def_property_readonly("obs_dim", &BatchedEnvs::obs_dim)
      .def_property_readonly("threads", &BatchedEnvs::threads)
      .def_property_readonly("observation_low", [](BatchedEnvs& b) { return box_bound(b.env(0).env().observation_space(ego_id(b.env(0))), false); })
      .def_property_readonly("observation_high", [](BatchedEnvs& b) { return box_bound(b.env(0).env().observation_space(ego_id(b.env(0))), true); })
      .def_property_readonly("action_low", [](BatchedEnvs& b) { return box_bound(b.env(0).env().action_space(ego_id(b.env(0))), false); })
      .def_property_readonly("action_high", [](BatchedEnvs& b) { return box_bound(b.env(0).env().action_space(ego_id(b.env(0))), true); })
      .def("reset",
           [](BatchedEnvs& b, const std::vector<std::uint64_t>& seeds) {
             py::gil_scoped_release release;
             b.reset(seeds);
           })
      .def("step",
           [](BatchedEnvs& b, const py::array& actions) {
             const auto a = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(actions);
             if (!a || a.ndim() != 3 || a.shape(0) != b.num_envs() || a.shape(1) != b.max_agents() || a.shape(2) != 2)
               throw py::value_error("VectorEnv.step: actions must have shape (" + std::to_string(b.num_envs()) + ", " +
                                     std::to_string(b.max_agents()) + ", 2)");
             py::gil_scoped_release release;
             b.step(a.data());
           })
      .def("arrays",
           [](py::object self) {
             BatchedEnvs& b = self.cast<BatchedEnvs&>();
             const py::ssize_t n = b.num_envs(), k = b.max_agents(), d = b.obs_dim();
             py::dict out;
             out["observations"] = view(b.observations(), {n, k, d}, self);
             out["alive"] = view(b.alive(), {n, k}, self).attr("view")("bool");
             out["rewards"] = view(b.rewards(), {n, k}, self);
             out["terminated"] = view(b.terminated(), {n, k}, self).attr("view")("bool");
             out["truncated"] = view(b.truncated(), {n, k}, self).attr("view")("bool");
             out["episode_done"] = view(b.episode_done(), {n}, self).attr("view")("bool");
             out["episode_return"] = view(b.episode_return(), {n}, self);
             out["episode_length"] = view(b.episode_length(), {n}, self);
             out["agent_ids"] = view(b.agent_ids(), {n, k}, self);
             return out;
           })
      .def("episode_seeds",
           [](BatchedEnvs& b) {
             std::vector<std::uint64_t> seeds;
             for (int i = 0; i < b.num_envs(); ++i) seeds.push_back(b.env(i).episode_seed());
             return seeds;
           })
      .def("metrics_json", [](BatchedEnvs& b, int i) {
        if (i < 0 || i >= b.num_envs()) throw py::index_error("env index " + std::to_string(i));
        return apps::metrics_json(b.env(i).env().metrics(), -1);
      });

  // The engine's own rate on `config` for the Python benchmark's reference column: one DrivenEnv
  // stepped in a C++ loop (constant action, auto-reset), no Python per step. Returns
  // (agent_steps, seconds).
  m.def(
      "bench_cpp_loop",
      [](const EnvConfig& config, const std::string& mode, int steps) {
        const ControlSpec control = control_spec(mode, {});
        std::int64_t agent_steps = 0;
        double s = 0;
        {
          py::gil_scoped_release release;
          DrivenEnv env(config, nullptr, control, std::nullopt);
          env.reset(0);
          AgentMap<Action> actions;
          const auto t0 = std::chrono::steady_clock::now();
          for (int k = 0; k < steps; ++k) {
            if (env.done() || env.agents().empty()) env.reset(std::nullopt);
            actions.clear();
            for (AgentId id : env.agents()) actions[id] = Action{0.2, 0.0};
            env.step(actions);
            agent_steps += static_cast<std::int64_t>(actions.size());
          }
          s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        }
        return py::make_tuple(agent_steps, s);
      },
      py::arg("config"), py::arg("mode"), py::arg("steps"));

  py::class_<Mp4Writer>(m, "Mp4Writer")
      .def(py::init([](const std::string& path, int width, int height, double fps, bool force) {
             prepare_output_file(path, force);
             VideoOptions o;
             o.fps = fps;
             return std::make_unique<Mp4Writer>(path, width, height, o);
           }),
           py::arg("path"), py::arg("width"), py::arg("height"), py::arg("fps"), py::arg("force") = false)
      .def("write",
           [](Mp4Writer& w, const py::array& frame) {
             const auto a = py::array_t<std::uint8_t, py::array::c_style | py::array::forcecast>::ensure(frame);
             if (!a || a.ndim() != 3 || a.shape(2) != 3) throw py::value_error("write: a frame is an (H, W, 3) uint8 array");
             RgbImage img;
             img.height = static_cast<int>(a.shape(0));
             img.width = static_cast<int>(a.shape(1));
             img.rgb.assign(a.data(), a.data() + a.size());
             w.write(img);
           })
      .def("close", &Mp4Writer::close)
      .def_property_readonly("frames_written", &Mp4Writer::frames_written);
}
