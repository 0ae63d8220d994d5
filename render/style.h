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

// Rings around an agent's box: collided wins over offroad (only one ring is drawn).
inline constexpr Rgb kCollidedRing{0, 0, 0};
inline constexpr Rgb kOffroadRing{230, 0, 230};
inline constexpr float kCollidedRingPx = 3.0f;  // at 512 pixels, like LineStyle::width_px
inline constexpr float kOffroadRingPx = 2.5f;

// Traffic lights are drawn at their stop point, on top of agents so a car waiting at the line
// never hides its signal: a disc for a round signal, an upward triangle for an arrow, an extra
// ring in the signal colour around a flashing one, each with a dark housing outline. Red /
// amber / green by meaning; grey for kUnknown (the log did not observe the light then, or the
// episode ran past the log): drawn rather than skipped so one still sees where a light is.
enum class SignalShape : std::uint8_t { kDisc, kArrow };
struct SignalStyle {
  Rgb colour;
  SignalShape shape = SignalShape::kDisc;
  bool flashing = false;
};
SignalStyle signal_style(SignalState state);
inline constexpr Rgb kSignalRed{235, 28, 28};
inline constexpr Rgb kSignalAmber{255, 176, 0};
inline constexpr Rgb kSignalGreen{0, 200, 83};
inline constexpr Rgb kSignalUnknown{160, 160, 160};
inline constexpr Rgb kSignalHousing{35, 35, 35};

}  // namespace imapsim
