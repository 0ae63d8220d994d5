#pragma once
// Colours and pixel widths of the top-down frames. Kept apart from the GL code so tests and
// other front ends agree with the renderer on what colour an agent or road has.
#include <cstdint>
#include <string_view>

#include "env/draw/scene_drawing.h"

namespace imapsim {

struct Rgb {
  std::uint8_t r = 0, g = 0, b = 0;
  friend bool operator==(Rgb, Rgb) = default;
};

// Fill colour of an agent's box: the ego colour when is_ego, else its role's colour
// ("imap" blue, "log_replay" slate, "constant_velocity" orange, "idm" green, "sampp" purple;
// any other role a fixed colour chosen from its name).
Rgb agent_colour(const AgentDrawing& agent);
Rgb role_colour(std::string_view role);
inline constexpr Rgb kEgoColour{214, 39, 40};
inline constexpr Rgb kDefaultBackground{250, 250, 247};

struct LineStyle {
  Rgb colour;
  float alpha = 1.0f;
  float width_px = 1.0f;  // at 512 pixels on the shorter side; scaled with the frame
  bool dashed = false;
};

// How a road type is drawn as lines; crosswalks and speed bumps are also filled (road_fill).
LineStyle road_style(RoadType type);
bool road_fill(RoadType type, Rgb& fill);
LineStyle overlay_style(OverlayKind kind);

}  // namespace imapsim
