#include "render/legend.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "render/bitmap_font.h"

namespace imapsim {

namespace {

// Roles the project's controllers register, in legend order; others follow as they appear.
constexpr std::array<std::string_view, 6> kRoleOrder = {"imap", "sampp", "idm", "constant_velocity",
                                                        "hard_brake", "log_replay"};

constexpr std::array<OverlayKind, 4> kOverlayOrder = {OverlayKind::kEgoPlan, OverlayKind::kPrediction,
                                                      OverlayKind::kCemSample, OverlayKind::kGroundTruth};

constexpr std::array<SignalState, kNumSignalStates> kSignalOrder = {
    SignalState::kStop,        SignalState::kCaution,      SignalState::kGo,
    SignalState::kArrowStop,   SignalState::kArrowCaution, SignalState::kArrowGo,
    SignalState::kFlashingStop, SignalState::kFlashingCaution, SignalState::kUnknown};

bool inside(const ViewTransform& view, Vec2 world_m, double margin_px) {
  const Vec2 p = view.to_pixel(world_m);
  return std::isfinite(p.x) && std::isfinite(p.y) && p.x >= -margin_px && p.y >= -margin_px &&
         p.x <= view.width + margin_px && p.y <= view.height + margin_px;
}

bool agent_in_view(const AgentDrawing& a, const ViewTransform& view) {
  return inside(view, a.box.center_m, 0.5 * std::hypot(a.box.length_m, a.box.width_m) * view.pixels_per_m);
}

bool overlay_in_view(const TrajectoryOverlay& t, const ViewTransform& view) {
  if (t.points_m.size() < 2) return false;  // the frame draws no line for it
  return std::any_of(t.points_m.begin(), t.points_m.end(), [&](Vec2 p) { return inside(view, p, 0.0); });
}

int role_rank(std::string_view role) {
  const auto it = std::find(kRoleOrder.begin(), kRoleOrder.end(), role);
  return static_cast<int>(it - kRoleOrder.begin());  // kRoleOrder.size() for other roles
}

}  // namespace

std::string role_label(std::string_view role) {
  if (role == "imap") return "IMAP policy";
  if (role == "log_replay") return "log replay";
  if (role == "constant_velocity") return "constant velocity";
  if (role == "idm") return "IDM";
  if (role == "sampp") return "SAMPP";
  if (role == "hard_brake") return "hard brake";
  std::string s(role);
  std::replace(s.begin(), s.end(), '_', ' ');
  return s.empty() ? "unknown" : s;
}

std::string_view overlay_label(OverlayKind kind) {
  switch (kind) {
    case OverlayKind::kEgoPlan: return "ego plan";
    case OverlayKind::kPrediction: return "predictions";
    case OverlayKind::kCemSample: return "CEM samples";
    case OverlayKind::kGroundTruth: return "logged future";
  }
  return "overlay";
}

std::string_view signal_label(SignalState state) {
  switch (state) {
    case SignalState::kStop: return "red light";
    case SignalState::kCaution: return "amber light";
    case SignalState::kGo: return "green light";
    case SignalState::kArrowStop: return "red arrow";
    case SignalState::kArrowCaution: return "amber arrow";
    case SignalState::kArrowGo: return "green arrow";
    case SignalState::kFlashingStop: return "flashing red";
    case SignalState::kFlashingCaution: return "flashing amber";
    case SignalState::kUnknown: break;
  }
  return "unknown light";
}

std::vector<LegendEntry> legend_entries(const SceneDrawing& scene, const ViewTransform& view) {
  std::vector<LegendEntry> out;
  bool ego = false, collided = false, offroad = false;
  std::vector<std::string> roles;  // of the other agents, in order of appearance
  for (const AgentDrawing& a : scene.agents) {
    if (!agent_in_view(a, view)) continue;
    collided = collided || a.collided;
    offroad = offroad || (a.offroad && !a.collided);  // the frame rings a collided one only as such
    if (a.is_ego) ego = true;
    else if (std::find(roles.begin(), roles.end(), a.role) == roles.end()) roles.push_back(a.role);
  }
  std::stable_sort(roles.begin(), roles.end(),
                   [](const std::string& x, const std::string& y) { return role_rank(x) < role_rank(y); });
  if (ego) out.push_back({LegendSwatch::kAgent, "ego", kEgoColour});
  for (const std::string& r : roles) out.push_back({LegendSwatch::kAgent, role_label(r), role_colour(r)});

  for (OverlayKind kind : kOverlayOrder)
    if (std::any_of(scene.overlays.begin(), scene.overlays.end(),
                    [&](const TrajectoryOverlay& t) { return t.kind == kind && overlay_in_view(t, view); }))
      out.push_back({LegendSwatch::kOverlay, std::string(overlay_label(kind)), overlay_style(kind).colour, kind});

  for (SignalState state : kSignalOrder)
    if (std::any_of(scene.traffic_lights.begin(), scene.traffic_lights.end(), [&](const TrafficLightDrawing& l) {
          return l.state == state && inside(view, l.stop_point_m, 0.0);
        }))
      out.push_back({LegendSwatch::kTrafficLight, std::string(signal_label(state)), signal_style(state).colour,
                     OverlayKind::kEgoPlan, state});

  if (collided) out.push_back({LegendSwatch::kAgentMark, "collided", kCollidedRing});
  if (offroad) out.push_back({LegendSwatch::kAgentMark, "offroad", kOffroadRing});
  return out;
}

LegendLayout layout_legend(const std::vector<LegendEntry>& entries, int width, int height) {
  LegendLayout L;
  if (entries.empty() || width <= 0 || height <= 0) return L;
  // The same scale as the frame's other pixel widths (1 at 512 pixels), but text one step
  // smaller than the time label: the legend is a reference, not the headline.
  const double u = std::min(width, height) / 512.0;
  const int s = std::max(1, static_cast<int>(std::floor(u + 1e-9)));
  const int margin = static_cast<int>(std::lround(8 * u));
  const int pad = 3 * s, row_h = font::kGlyphHeight * s, row_gap = 3 * s, pitch = row_h + row_gap;
  const int swatch_w = 16 * s, swatch_gap = 4 * s;
  const int avail_w = width - 2 * margin, avail_h = height - 2 * margin;

  // Width: as many characters as fit beside the swatch; fewer than 4 would not say anything.
  const int text_room = avail_w - 2 * pad - swatch_w - swatch_gap;
  const int max_chars = text_room < 0 ? 0 : (text_room + s) / (font::kGlyphAdvance * s);
  if (max_chars < 4) return L;
  // Height: whole rows only.
  const int max_rows = avail_h - 2 * pad + row_gap < 0 ? 0 : (avail_h - 2 * pad + row_gap) / pitch;
  if (max_rows < 1) return L;

  std::vector<LegendEntry> shown;
  if (static_cast<int>(entries.size()) <= max_rows) {
    shown = entries;
  } else {
    shown.assign(entries.begin(), entries.begin() + (max_rows - 1));
    L.dropped = static_cast<int>(entries.size()) - (max_rows - 1);
    LegendEntry note{LegendSwatch::kNote, "+", Rgb{}};
    note.label += std::to_string(L.dropped);
    note.label += " more";
    shown.push_back(std::move(note));
  }
  int text_w = 0;
  for (LegendEntry& e : shown) {
    if (static_cast<int>(e.label.size()) > max_chars) {
      e.label.resize(max_chars - 1);
      e.label += '.';
    }
    text_w = std::max(text_w, font::text_width(e.label) * s);
  }
  const int box_w = 2 * pad + swatch_w + swatch_gap + text_w;
  const int box_h = 2 * pad + static_cast<int>(shown.size()) * pitch - row_gap;
  L.visible = true;
  L.text_scale = s;
  L.box = {width - margin - box_w, margin, width - margin, margin + box_h};
  for (std::size_t i = 0; i < shown.size(); ++i) {
    LegendRow row;
    const int top = L.box.top + pad + static_cast<int>(i) * pitch;
    const int left = L.box.left + pad;
    row.text_row = top;
    if (shown[i].swatch == LegendSwatch::kNote) {
      row.text_col = left;
    } else {
      row.swatch = {left, top, left + swatch_w, top + row_h};
      row.text_col = left + swatch_w + swatch_gap;
    }
    row.entry = std::move(shown[i]);
    L.rows.push_back(std::move(row));
  }
  return L;
}

}  // namespace imapsim
