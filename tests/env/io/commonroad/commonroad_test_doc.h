#pragma once
// A small hand-written CommonRoad 2020a scene for the reader's tests and the fuzz seed:
//   lanelets 1 and 2 side by side (2 left of 1, same direction; their shared bound written with
//   different vertices), lanelet 3 the successor of 1; lanelet 1 is 20 m long along +x.
//   dynamicObstacle 100: car 4.5 x 1.8 m on lanelet 1 at 10 m/s along +x from (2, 1.75)
//   dynamicObstacle 101: pedestrian, circle r = 0.4 m, at 1.5 m/s along +y from (30, 8)
//   dynamicObstacle 102: car 4 x 2 m on lanelet 2 at 5 m/s along +x from (2, 5.25)
//   staticObstacle 200: parkedVehicle 4 x 2 m at the vehicles' centroid at step 10
// Every obstacle has states 0 .. steps-1.
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace imapsim::testing {

inline std::string cr_point(double x, double y) {
  std::ostringstream s;
  s.precision(17);
  s << "<point><x>" << x << "</x><y>" << y << "</y></point>";
  return s.str();
}

inline std::string cr_state(const char* tag, int t, double x, double y, double heading, double speed) {
  std::ostringstream s;
  s.precision(17);
  s << "<" << tag << "><position>" << cr_point(x, y) << "</position><orientation><exact>" << heading
    << "</exact></orientation><time><exact>" << t << "</exact></time><velocity><exact>" << speed
    << "</exact></velocity><acceleration><exact>0</exact></acceleration></" << tag << ">\n";
  return s.str();
}

inline std::string cr_obstacle(int id, const char* type, const std::string& shape, double x0, double y0,
                               double heading, double speed, int steps) {
  std::string s = "  <dynamicObstacle id=\"" + std::to_string(id) + "\">\n    <type>" + type + "</type>\n    <shape>" +
                  shape + "</shape>\n    " + cr_state("initialState", 0, x0, y0, heading, speed) + "    <trajectory>\n";
  for (int t = 1; t < steps; ++t) {
    const double d = 0.1 * speed * t;
    s += "      " + cr_state("state", t, x0 + d * std::cos(heading), y0 + d * std::sin(heading), heading, speed);
  }
  return s + "    </trajectory>\n  </dynamicObstacle>\n";
}

inline std::string cr_rectangle(double length, double width) {
  return "<rectangle><length>" + std::to_string(length) + "</length><width>" + std::to_string(width) +
         "</width></rectangle>";
}

inline std::string cr_lanelet(int id, const std::string& left, const std::string& right, const std::string& links) {
  return "  <lanelet id=\"" + std::to_string(id) + "\">\n    <leftBound>" + left +
         "<lineMarking>dashed</lineMarking></leftBound>\n    <rightBound>" + right + "</rightBound>\n    " + links +
         "\n    <laneletType>urban</laneletType>\n  </lanelet>\n";
}

inline std::string commonroad_test_doc(int steps = 31) {
  std::string doc =
      "<?xml version=\"1.0\" ?>\n<commonRoad author=\"test\" benchmarkID=\"TEST_Small-1_1_T-1\" "
      "commonRoadVersion=\"2020a\" date=\"2024-01-01\" timeStepSize=\"0.1\">\n"
      "  <location><geoNameId>0</geoNameId><gpsLatitude>0</gpsLatitude><gpsLongitude>0</gpsLongitude></location>\n"
      "  <scenarioTags><highway/></scenarioTags>\n";
  doc += cr_lanelet(1, cr_point(0, 3.5) + cr_point(20, 3.5), cr_point(0, 0) + cr_point(20, 0),
                    "<successor ref=\"3\"/><adjacentLeft drivingDir=\"same\" ref=\"2\"/>");
  doc += cr_lanelet(2, cr_point(0, 7) + cr_point(20, 7), cr_point(0, 3.5) + cr_point(10, 3.5) + cr_point(20, 3.5),
                    "<adjacentRight drivingDir=\"same\" ref=\"1\"/>");
  doc += cr_lanelet(3, cr_point(20, 3.5) + cr_point(40, 3.5), cr_point(20, 0) + cr_point(40, 0),
                    "<predecessor ref=\"1\"/>");
  doc += "  <trafficSign id=\"50\"><trafficSignElement><trafficSignID>274</trafficSignID>"
         "<additionalValue>20</additionalValue></trafficSignElement><position>" + cr_point(1, 1) +
         "</position></trafficSign>\n";
  doc += cr_obstacle(100, "car", cr_rectangle(4.5, 1.8), 2, 1.75, 0.0, 10.0, steps);
  doc += cr_obstacle(101, "pedestrian", "<circle><radius>0.4</radius></circle>", 30, 8, 1.5707963267948966, 1.5, steps);
  doc += cr_obstacle(102, "car", cr_rectangle(4, 2), 2, 5.25, 0.0, 5.0, steps);
  // Centroid of the two cars at step min(10, steps - 1).
  const int now = steps - 1 < 10 ? steps - 1 : 10;
  const double cx = 0.5 * ((2 + 1.0 * now) + (2 + 0.5 * now)), cy = 0.5 * (1.75 + 5.25);
  doc += "  <staticObstacle id=\"200\">\n    <type>parkedVehicle</type>\n    <shape>" + cr_rectangle(4, 2) +
         "</shape>\n    <initialState><position>" + cr_point(cx, cy) +
         "</position><orientation><exact>0.5</exact></orientation><time><exact>0</exact></time></initialState>\n"
         "  </staticObstacle>\n";
  doc += "  <planningProblem id=\"300\"><initialState><position>" + cr_point(0, 0) +
         "</position><velocity><exact>1</exact></velocity><orientation><exact>0</exact></orientation>"
         "<time><exact>0</exact></time></initialState><goalState><time><intervalStart>0</intervalStart>"
         "<intervalEnd>9</intervalEnd></time></goalState></planningProblem>\n";
  return doc + "</commonRoad>\n";
}

// `doc` with the first `from` after the opening of `element` (e.g. "<dynamicObstacle
// id=\"101\">") replaced by `to`; throws when either is absent, so a test cannot pass by
// editing nothing.
inline std::string edit_in(std::string doc, const std::string& element, const std::string& from, const std::string& to) {
  const auto start = doc.find(element);
  if (start == std::string::npos) throw std::runtime_error("edit_in: no " + element);
  const auto at = doc.find(from, start);
  if (at == std::string::npos) throw std::runtime_error("edit_in: no " + from + " after " + element);
  return doc.replace(at, from.size(), to);
}

}  // namespace imapsim::testing
