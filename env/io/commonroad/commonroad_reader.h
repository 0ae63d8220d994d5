#pragma once
// XML text -> RawDocument with expat (the only file that includes expat.h). Internal to
// imapsim_commonroad.
#include <string>
#include <string_view>

#include "env/io/commonroad/commonroad_document.h"

namespace imapsim::commonroad {

// Throws imapsim::Error naming `source`, the line and the enclosing lanelet/obstacle and its id
// on malformed XML, a root other than <commonRoad>, a DTD (refused: entity expansion is a
// classic denial of service), an id or number that does not parse or is not finite, an
// interval or shape where a recorded state needs an exact value or point, an unknown obstacle
// shape, and duplicate values within one state or shape.
RawDocument read_commonroad_document(std::string_view text, const std::string& source);

}  // namespace imapsim::commonroad
