#include "render/style.h"

#include <array>

namespace imapsim {

Rgb role_colour(std::string_view role) {
  if (role == "imap") return {31, 119, 180};
  if (role == "log_replay") return {120, 132, 150};
  if (role == "constant_velocity") return {255, 127, 14};
  if (role == "idm") return {44, 160, 44};
  if (role == "sampp") return {148, 103, 189};
  // Unknown roles still get a stable colour: FNV-1a of the name picks from a palette that
  // avoids the ego red.
  constexpr std::array<Rgb, 5> kPalette = {
      Rgb{140, 86, 75}, Rgb{227, 119, 194}, Rgb{23, 190, 207}, Rgb{188, 189, 34}, Rgb{90, 90, 90}};
  std::uint32_t h = 2166136261u;
  for (char c : role) h = (h ^ static_cast<unsigned char>(c)) * 16777619u;
  return kPalette[h % kPalette.size()];
}

Rgb agent_colour(const AgentDrawing& agent) {
  return agent.is_ego ? kEgoColour : role_colour(agent.role);
}

LineStyle road_style(RoadType type) {
  switch (type) {
    case RoadType::kLane: return {{196, 204, 214}, 1.0f, 1.0f, false};
    case RoadType::kRoadLine: return {{150, 150, 150}, 1.0f, 1.2f, false};
    case RoadType::kRoadEdge: return {{45, 45, 50}, 1.0f, 2.0f, false};
    case RoadType::kCrosswalk: return {{175, 175, 165}, 1.0f, 1.0f, false};
    case RoadType::kStopSign: return {{200, 30, 30}, 1.0f, 1.0f, false};
    case RoadType::kSpeedBump: return {{220, 170, 90}, 1.0f, 1.0f, false};
    case RoadType::kDriveway: return {{205, 205, 190}, 1.0f, 1.0f, false};
  }
  return {{150, 150, 150}, 1.0f, 1.0f, false};
}

bool road_fill(RoadType type, Rgb& fill) {
  if (type == RoadType::kCrosswalk) return fill = {228, 228, 218}, true;
  if (type == RoadType::kSpeedBump) return fill = {245, 222, 170}, true;
  return false;
}

LineStyle overlay_style(OverlayKind kind) {
  switch (kind) {
    case OverlayKind::kEgoPlan: return {kEgoColour, 0.9f, 3.0f, false};
    case OverlayKind::kPrediction: return {{31, 119, 180}, 0.8f, 2.0f, false};
    case OverlayKind::kCemSample: return {{90, 90, 170}, 0.15f, 1.0f, false};
    case OverlayKind::kGroundTruth: return {{40, 40, 40}, 0.7f, 1.5f, true};
  }
  return {{0, 0, 0}, 1.0f, 1.0f, false};
}

SignalStyle signal_style(SignalState state) {
  switch (state) {
    case SignalState::kStop: return {kSignalRed, SignalShape::kDisc, false};
    case SignalState::kCaution: return {kSignalAmber, SignalShape::kDisc, false};
    case SignalState::kGo: return {kSignalGreen, SignalShape::kDisc, false};
    case SignalState::kArrowStop: return {kSignalRed, SignalShape::kArrow, false};
    case SignalState::kArrowCaution: return {kSignalAmber, SignalShape::kArrow, false};
    case SignalState::kArrowGo: return {kSignalGreen, SignalShape::kArrow, false};
    case SignalState::kFlashingStop: return {kSignalRed, SignalShape::kDisc, true};
    case SignalState::kFlashingCaution: return {kSignalAmber, SignalShape::kDisc, true};
    case SignalState::kUnknown: break;
  }
  return {kSignalUnknown, SignalShape::kDisc, false};
}

}  // namespace imapsim
