#pragma once
// The legend of a top-down frame: what each colour, line and marker in it means. Computed
// from the SceneDrawing alone (no GL), so what it lists and where it goes are unit-tested
// without a context; render/legend_mesh.h draws it.
#include <string>
#include <string_view>
#include <vector>

#include "env/draw/scene_drawing.h"
#include "render/render_options.h"
#include "render/style.h"

namespace imapsim {

enum class LegendSwatch : std::uint8_t {
  kAgent,         // a box in `colour`
  kOverlay,       // a line sample in overlay_style(overlay)
  kTrafficLight,  // the marker of `signal`
  kAgentMark,     // a neutral box with the collided / offroad ring in `colour`
  kNote,          // text only ("+3 more")
};

struct LegendEntry {
  LegendSwatch swatch = LegendSwatch::kNote;
  std::string label;
  Rgb colour;                                 // kAgent, kAgentMark
  OverlayKind overlay = OverlayKind::kEgoPlan;  // kOverlay
  SignalState signal = SignalState::kUnknown;   // kTrafficLight
  friend bool operator==(const LegendEntry&, const LegendEntry&) = default;
};

// Readable names: "ego", "IMAP policy", "log replay", "constant velocity", "IDM", "SAMPP",
// "hard brake"; any other role by its name with '_' read as a space.
std::string role_label(std::string_view role);
std::string_view overlay_label(OverlayKind kind);  // "ego plan", "predictions", ...
std::string_view signal_label(SignalState state);  // "red light", "green arrow", ...

// One entry per thing the frame shows inside `view`, and only those, so the legend stays
// small: the ego, then each other agent role (IMAP policy, SAMPP, IDM, constant velocity,
// hard brake, log replay, then others in order of appearance), each overlay kind with a
// drawable line (ego plan, predictions, CEM samples, logged future), each traffic-light state
// (red, amber, green, the arrows, flashing, unknown), then the collided and offroad rings. A
// fixed order keeps rows from jumping between the frames of a video.
std::vector<LegendEntry> legend_entries(const SceneDrawing& scene, const ViewTransform& view);

// Pixel rectangle [left, right) x [top, bottom).
struct LegendRect {
  int left = 0, top = 0, right = 0, bottom = 0;
  bool contains(int col, int row) const { return col >= left && col < right && row >= top && row < bottom; }
  int centre_col() const { return (left + right) / 2; }
  int centre_row() const { return (top + bottom) / 2; }
};

struct LegendRow {
  LegendEntry entry;   // label possibly shortened to fit ("constant vel.")
  LegendRect swatch;   // empty for kNote
  int text_col = 0, text_row = 0;  // top-left of the label
};

struct LegendLayout {
  bool visible = false;  // false when there is nothing to list or no room for it
  LegendRect box;
  int text_scale = 1;    // font pixels per glyph pixel
  std::vector<LegendRow> rows;
  int dropped = 0;       // entries replaced by the "+N more" note for lack of height
};

// Where the legend of `entries` goes in a width x height frame: the top-right corner, text at
// a whole multiple of the 5x7 font that grows with the frame like the other labels. Never
// wider or taller than the frame less its margins: labels are shortened (ending in '.'), rows
// that do not fit are dropped behind a "+N more" note, and with no room for a row or for a
// few letters the legend is not shown at all.
LegendLayout layout_legend(const std::vector<LegendEntry>& entries, int width, int height);

}  // namespace imapsim
