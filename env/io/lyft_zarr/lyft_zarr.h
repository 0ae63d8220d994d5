#pragma once
// Native reader for Lyft Level 5 prediction datasets (l5kit zarr v2: scenes, frames, agents,
// traffic_light_faces arrays of structured records, blosc-compressed). One Scenario per scene.
//
// Spec syntax: DIR.zarr (every scene) or DIR.zarr:SCENE (scene SCENE, from 0).
//
// Interpretation (l5kit's conventions; everything in the dataset's world frame):
// - time: one step per frame of the scene (num_steps = frames in the scene), dt_s from the
//   frame timestamps (nanoseconds; 0.1 s at l5kit's 10 Hz); current_step =
//   min(options.current_step, num_steps - 1), 10 by default as in WOMD.
// - the ego is track 0 with id kLyftEgoTrackId, type vehicle, valid at every frame: position
//   = ego_translation[0..1], heading = atan2(R[1][0], R[0][0]) of ego_rotation (l5kit's
//   rotation33_as_yaw), velocity by central differences of the positions (one-sided at the
//   ends), size l5kit's EGO_EXTENT (4.87 m x 1.85 m). metadata.sdc_track_index = 0.
// - other tracks follow in order of first appearance, one per track_id, valid in the frames
//   that list them: position = centroid, heading = yaw, velocity = velocity,
//   length/width = extent[0]/extent[1] (median over the track's frames, Track holds one size),
//   type = argmax of label_probabilities summed over the track's frames, mapped from l5kit's
//   labels (.zattrs "labels", else PERCEPTION_LABELS): CAR, VAN, TRAM, BUS, TRUCK,
//   EMERGENCY_VEHICLE, OTHER_VEHICLE -> vehicle; BICYCLE, MOTORCYCLE, CYCLIST, MOTORCYCLIST ->
//   cyclist; PEDESTRIAN -> pedestrian; the rest -> other. Goal = last valid position.
// - no semantic map ships with the dataset: the road graph is empty (downstream code must
//   treat map features and offroad as undefined), and traffic_light_faces, which refer to map
//   elements, give no TrafficLight.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "env/scenario.h"

namespace imapsim {

inline constexpr std::int64_t kLyftEgoTrackId = -1;
inline constexpr double kLyftEgoLengthM = 4.87;  // l5kit EGO_EXTENT_LENGTH
inline constexpr double kLyftEgoWidthM = 1.85;   // l5kit EGO_EXTENT_WIDTH

struct LyftZarrOptions {
  int current_step = 10;
};

struct LyftZarrSpec {
  std::filesystem::path path;
  std::optional<std::int64_t> scene;
};

// Splits "DIR" / "DIR:SCENE" (the spec itself when such a directory exists). Throws Error on a
// malformed scene index.
LyftZarrSpec parse_lyft_zarr_spec(std::string_view spec);

// Registry probe: true when `path` is a directory holding l5kit's arrays (scenes, frames or
// agents with a .zarray). Never throws.
bool probe_lyft_zarr(const std::filesystem::path& path, std::string_view first_bytes);

// Loads what the spec names. Throws Error naming the array, chunk file, record and field on
// missing arrays or fields, corrupt chunks, out-of-range intervals, duplicate track ids within
// a frame and non-finite values.
std::vector<Scenario> load_lyft_zarr(std::string_view spec, const LyftZarrOptions& options = {});

// Number of scenes in the dataset at `path`.
std::int64_t lyft_zarr_scene_count(const std::filesystem::path& path);

}  // namespace imapsim
